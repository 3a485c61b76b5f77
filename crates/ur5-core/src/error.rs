//! The one error type of the core: every fallible public function returns [`Result`].
//!
//! Variants carry the context that names the bad part (which argument, which joint,
//! which URDF element) so a message can be shown to a person as it is.

/// Result alias of the core.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can be wrong with input to the core.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A joint value is NaN or infinite.
    #[error("{what}: joint {joint} is {}, joint values must be finite", short(*value))]
    NonFiniteJoint {
        /// The argument, e.g. `"q"`.
        what: &'static str,
        /// Joint index, 1-based as on the robot.
        joint: usize,
        /// The offending value.
        value: f64,
    },
    /// A per-joint setting is out of its range.
    #[error("{what}: joint {joint} is {}, it must be {requirement}", short(*value))]
    InvalidJointSetting {
        /// The setting, e.g. `"max speeds"`.
        what: &'static str,
        /// Joint index, 1-based.
        joint: usize,
        /// The value given.
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
    /// A pose entry is NaN or infinite.
    #[error("{what}: entry ({row}, {col}) is {}, pose entries must be finite", short(*value))]
    NonFinitePose {
        /// The argument, e.g. `"pose"`.
        what: &'static str,
        /// Row of the 4×4 matrix, 0-based.
        row: usize,
        /// Column of the 4×4 matrix, 0-based.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// The rotation block of a pose is not orthonormal with determinant +1.
    #[error(
        "{what}: rotation is not a proper rotation (‖RᵀR − I‖ = {deviation:.3e}, det R = {det:.6}); \
         allowed deviation is {tolerance:.0e}"
    )]
    NotRotation {
        /// The argument, e.g. `"pose"`.
        what: &'static str,
        /// Frobenius norm of RᵀR − I.
        deviation: f64,
        /// Determinant of R.
        det: f64,
        /// The largest deviation accepted.
        tolerance: f64,
    },
    /// The last row of a homogeneous matrix is not `[0, 0, 0, 1]`.
    #[error("{what}: last row is {row:?}, a rigid transform has [0, 0, 0, 1]")]
    NotHomogeneous {
        /// The argument, e.g. `"pose"`.
        what: &'static str,
        /// The row found.
        row: [f64; 4],
    },
    /// A URDF document could not be read or parsed.
    #[error("URDF: {message}")]
    UrdfParse {
        /// What the parser reported.
        message: String,
    },
    /// A URDF document is larger than [`crate::urdf::MAX_URDF_BYTES`].
    #[error("URDF: the document is larger than {} MiB ({limit} bytes), the most accepted", limit >> 20)]
    UrdfTooLarge {
        /// The limit, bytes.
        limit: usize,
    },
    /// A URDF document nests elements deeper than [`crate::urdf::MAX_URDF_DEPTH`].
    #[error("URDF: line {line}: elements nest deeper than {limit} levels, the most accepted")]
    UrdfTooDeep {
        /// The 1-based line of the first element too deep.
        line: usize,
        /// The limit, levels.
        limit: usize,
    },
    /// A link named as base or tip does not exist in the URDF.
    #[error("URDF: no link named `{link}`")]
    UnknownLink {
        /// The missing link name.
        link: String,
    },
    /// No chain of joints joins the base and tip links: they lie in separate trees.
    #[error("URDF: no chain of joints leads from `{base}` to `{tip}`, they lie in separate trees")]
    NoChain {
        /// Base link name.
        base: String,
        /// Tip link name.
        tip: String,
    },
    /// The URDF is not a tree: a link has several parent joints, or the joints form a loop.
    #[error("URDF: link `{link}` {problem}, the model is not a serial chain")]
    NotSerial {
        /// The link where the structure breaks.
        link: String,
        /// What is wrong there.
        problem: &'static str,
    },
    /// A joint on the chain has a type the model cannot represent.
    #[error(
        "URDF: joint `{joint}` is {kind}, only revolute, continuous and fixed joints are supported"
    )]
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint's numbers are unusable (non-finite origin, zero axis, inverted limits).
    #[error("URDF: joint `{joint}` has {problem}")]
    InvalidJoint {
        /// Joint name.
        joint: String,
        /// What is wrong.
        problem: String,
    },
    /// The chain does not have exactly six moving joints.
    #[error(
        "URDF: the chain from `{base}` to `{tip}` has {count} moving joints, a 6-joint arm is required"
    )]
    JointCount {
        /// Base link name.
        base: String,
        /// Tip link name.
        tip: String,
        /// Moving joints found.
        count: usize,
    },
    /// A controller or task setting is out of its range.
    #[error("{name} is {}, it must be {requirement}", short(*value))]
    InvalidSetting {
        /// The setting, e.g. `"gain"`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must be, e.g. `"finite and positive"`.
        requirement: &'static str,
    },
    /// A speed setting is above what a joint of the robot can do.
    #[error("{setting} is {} rad/s, above joint {joint}'s maximum of {} rad/s on this robot", short(*value), short(*max))]
    AboveJointMaximum {
        /// The setting, e.g. `"max joint speed"`.
        setting: &'static str,
        /// The value given (rad/s).
        value: f64,
        /// The 1-based joint.
        joint: usize,
        /// Its maximum speed (rad/s).
        max: f64,
    },
    /// A task cannot be planned: a goal out of reach or unsafe, or no safe home.
    #[error("cannot plan the task: {reason}")]
    Unplannable {
        /// What stands in the way.
        reason: String,
    },
    /// An outline or path is unusable: too few points, a non-finite value, a malformed line.
    #[error("outline: {}{problem}", line.map_or(String::new(), |l| format!("line {l}: ")))]
    Outline {
        /// The 1-based line of the text it came from, if any.
        line: Option<usize>,
        /// What is wrong.
        problem: String,
    },
    /// A reference to trace is unusable: in its CSV text a malformed line, a non-finite value,
    /// times that do not increase; fewer than two samples.
    #[error("reference: {}{problem}", line.map_or(String::new(), |l| format!("line {l}: ")))]
    Reference {
        /// The 1-based line of the text, if any.
        line: Option<usize>,
        /// What is wrong.
        problem: String,
    },
    /// Some samples of a reference to trace cannot be followed: out of reach, below the floor,
    /// near a singularity, only on another IK branch, too fast at the reference's timing, or,
    /// followed by `ik`, past the acceleration or jerk limit at it.
    #[error(
        "cannot trace the reference: {reason} at {}",
        numbered("sample", samples)
    )]
    ReferenceUnreachable {
        /// The samples concerned, 1-based in the reference's order.
        samples: Vec<usize>,
        /// What is wrong there.
        reason: String,
    },
    /// Some points of an outline cannot be traced: out of reach, below the floor, near a
    /// singularity, or only on another IK branch.
    #[error("cannot trace the outline: {reason} at {}", numbered("point", points))]
    OutlineUnreachable {
        /// The points concerned, 1-based in the outline's order.
        points: Vec<usize>,
        /// What is wrong there.
        reason: String,
    },
    /// A long run was stopped on request before its end.
    #[error("stopped on request after {done} of {total} {unit}")]
    Stopped {
        /// How many items were done.
        done: usize,
        /// How many there were to do.
        total: usize,
        /// What the items are, e.g. `"pairs"`.
        unit: &'static str,
    },
    /// A task would take more ticks than [`crate::control::Settings::max_task_steps`].
    #[error(
        "the task would take about {} ticks, more than max task steps = {cap}: {segment} alone takes {} at {cause}",
        ticks_text(*.ticks),
        ticks_text(*.segment_ticks)
    )]
    TooManySteps {
        /// The estimate for the whole task.
        ticks: f64,
        /// The cap.
        cap: usize,
        /// The longest segment.
        segment: &'static str,
        /// Its estimate.
        segment_ticks: f64,
        /// The settings that make it long, e.g. `"dt = 0.008 s and max joint speed = 1e-5 rad/s"`.
        cause: String,
    },
    /// A word is not one of the values of a named choice ([`crate::Choice`]).
    #[error("{what}: expected {expected}, got '{got}'")]
    UnknownChoice {
        /// The choice, e.g. `"method"`.
        what: &'static str,
        /// The word given.
        got: String,
        /// The words allowed, quoted: `'ik', 'rr', 'tj' or 'dls'`.
        expected: String,
    },
    /// A calibration file that cannot be used.
    #[error("calibration: {key}: {problem}")]
    Calibration {
        /// The entry at fault (`kinematics.forearm.pitch`), or the file.
        key: String,
        /// What is wrong with it.
        problem: String,
    },
    /// Inverse kinematics needs a chain that is a UR arm, exactly or nearly ([`crate::ik::fit`]).
    #[error("inverse kinematics: model `{model}` is no UR arm: {reason}")]
    IkUnavailable {
        /// Model name.
        model: String,
        /// Why its chain is not one.
        reason: String,
    },
}

/// The most significant digits [`short`] shows.
pub const SHORT_DIGITS: usize = 6;

/// A number for a message, like C's `%g`: at most [`SHORT_DIGITS`] significant digits, trailing
/// zeros dropped, in exponent notation when the exponent is below −4 or at least
/// [`SHORT_DIGITS`]: `0.1`, `123457`, `1.23457e+06`, `1e-300`, `NaN`, `inf`.
///
/// Rust's `{}` prints every digit of an `f64` (`1e308` as 309 digits); messages use this.
pub fn short(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    // Rounded to the digits first, so that 999999.5 becomes 1e+06 as it does in C.
    let scientific = format!("{x:.*e}", SHORT_DIGITS - 1);
    let Some((mantissa, exponent)) = scientific.split_once('e') else {
        return scientific;
    };
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let trim = |digits: &str| -> String {
        if digits.contains('.') {
            digits
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_owned()
        } else {
            digits.to_owned()
        }
    };
    if exponent < -4 || exponent >= SHORT_DIGITS as i32 {
        let sign = if exponent < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", trim(mantissa), exponent.abs())
    } else {
        let decimals = (SHORT_DIGITS as i32 - 1 - exponent) as usize;
        trim(&format!("{x:.decimals$}"))
    }
}

/// A number of ticks for a message: rounded up to a whole number, in exponent notation beyond
/// 10¹² (a crawling setting can ask for 10³⁰⁰).
fn ticks_text(ticks: f64) -> String {
    if ticks < 1e12 {
        format!("{}", ticks.ceil())
    } else {
        format!("{ticks:.3e}")
    }
}

/// "point 3" or "points 1, 2, 5": `item`, plural unless there is one number, then the numbers
/// separated by commas.
pub(crate) fn numbered(item: &str, numbers: &[usize]) -> String {
    let list: Vec<String> = numbers.iter().map(|n| n.to_string()).collect();
    let plural = if numbers.len() == 1 { "" } else { "s" };
    format!("{item}{plural} {}", list.join(", "))
}

/// Refuses each `(name, value)` whose value is not finite and positive, with
/// [`Error::InvalidSetting`] naming the first.
pub fn check_positive(settings: &[(&'static str, f64)]) -> Result<()> {
    match settings.iter().find(|(_, v)| !(*v > 0.0 && v.is_finite())) {
        Some(&(name, value)) => Err(Error::InvalidSetting {
            name,
            value,
            requirement: "finite and positive",
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The significant digits of a number's text: its mantissa without sign, point or leading
    /// and trailing zeros.
    fn significant(text: &str) -> usize {
        let mantissa = text.split(['e', 'E']).next().unwrap_or_default();
        let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
        digits.trim_start_matches('0').trim_end_matches('0').len()
    }

    proptest! {
        /// short(x) parses back to x within half a unit of its sixth digit, in at most six
        /// significant digits and 13 characters (`-1.23457e+100`), outside the subnormals.
        #[test]
        fn short_keeps_six_significant_digits(mantissa in -10.0f64..10.0, exponent in -300i32..309) {
            let x = mantissa * 10f64.powi(exponent);
            prop_assume!(x.is_finite() && x != 0.0);
            let text = short(x);
            let back: f64 = text.parse().unwrap();
            prop_assert!((back - x).abs() <= 5e-6 * x.abs(), "{x} -> {text}");
            prop_assert!(significant(&text) <= SHORT_DIGITS, "{x} -> {text}");
            prop_assert!(text.len() <= 13, "{x} -> {text}");
        }
    }

    /// Regression: `--approach-height 1e-300` and `--gain 1e308` printed about 300 digits in
    /// the message of an invalid setting, Rust's `{}` showing every digit of an f64.
    #[test]
    fn regression_messages_printed_every_digit_of_extreme_numbers() {
        for value in [
            1e-300,
            1e308,
            -1e308,
            f64::MIN_POSITIVE,
            5e-324,
            123456789.0,
        ] {
            let e = Error::InvalidSetting {
                name: "gain",
                value,
                requirement: "at most 10",
            };
            let message = e.to_string();
            assert!(message.len() < 50, "{message}");
            let shown: f64 = message["gain is ".len()..]
                .split(',')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            assert!((shown - value).abs() <= 5e-6 * value.abs(), "{message}");
        }
        let joint = Error::NonFiniteJoint {
            what: "q",
            joint: 2,
            value: f64::NAN,
        };
        assert_eq!(short(f64::NAN), format!("{}", f64::NAN));
        assert!(joint.to_string().contains(&format!("is {}", f64::NAN)));
    }

    /// Plain notation between 1e-4 and 1e6, as `%g`: the exponent decides, after rounding.
    #[test]
    fn short_switches_notation_where_printf_g_does() {
        for k in -6i32..9 {
            let x = 1.5 * 10f64.powi(k);
            let text = short(x);
            assert_eq!(text.contains('e'), !(-4..6).contains(&k), "{x} -> {text}");
        }
        // 999999.5 rounds to a seventh digit, so to 1e+06 in exponent notation.
        assert!(short(999_999.5).contains('e'));
        assert!(!short(999_999.4).contains('e'));
    }
}
