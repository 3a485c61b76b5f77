//! A run for a UR controller: a URScript program that replays it as a `servoj` stream
//! ([`urscript`]), and its commanded joints as CSV ([`csv`]).
//!
//! **The stream.** A `servoj` command holds the controller for one of its periods
//! ([`ur5_core::UrModel::controller_period`]: 0.008 s on CB3 arms, 0.002 s on the e-Series and later; the
//! run's dt for a robot of no model). Where the run's tick is the period, the stream is the
//! run's joints themselves. Elsewhere it is resampled at the period from the uniform cubic
//! B-spline whose control points are the run's joints (the first and last held for two ticks,
//! at rest): its derivatives are the B-splines of the joints' finite differences, so its speed,
//! acceleration and jerk stay within the run's, and so do the differences of its samples; it
//! passes within h²·a/6 of each joint (h the run's tick, a its acceleration there, 5.3e-5 rad
//! at 8 ms and 5 rad/s²), through it where the arm is at rest, one tick of the run earlier
//! (the spline leaves the start one tick before the run does), and ends exactly at the run's
//! last joints, one tick after the run.
//!
//! **The program.** A header of comments (task, method, robot and tool, the limits, the
//! stream), then one function: a `movej` to the run's first configuration at
//! [`APPROACH_SPEED`] and [`APPROACH_ACCELERATION`], the `servoj` stream with the
//! [`ServoOptions`], and a `stopj`. A run is exported only when it converged and states
//! acceleration and jerk limits that its stream keeps (checked on the stream's own finite
//! differences): a real arm stops on commands it cannot follow.

use std::fmt::Write as _;
use std::io;
use std::path::Path;

use ur5_core::control::{Method, Settings};
use ur5_core::task::TaskStep;
use ur5_core::{Choice, Joints, Robot};

use crate::write_whole;

/// The joint speed (rad/s) of the `movej` to the run's first configuration.
pub const APPROACH_SPEED: f64 = 0.2;

/// The joint acceleration (rad/s²) of the `movej` to the run's first configuration.
pub const APPROACH_ACCELERATION: f64 = 0.5;

/// The `lookahead_time` range (s) Universal Robots documents for `servoj`.
pub const LOOKAHEAD_RANGE: (f64, f64) = (0.03, 0.2);

/// The `gain` range Universal Robots documents for `servoj`.
pub const GAIN_RANGE: (f64, f64) = (100.0, 2000.0);

/// The `servoj` options: `lookahead_time` (s, within [`LOOKAHEAD_RANGE`], default 0.1) smooths
/// the trajectory ahead, `gain` (within [`GAIN_RANGE`], default 300) is the servo's
/// proportional gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoOptions {
    /// `lookahead_time` (s).
    pub lookahead_time: f64,
    /// `gain`.
    pub gain: f64,
}

impl Default for ServoOptions {
    fn default() -> Self {
        Self {
            lookahead_time: 0.1,
            gain: 300.0,
        }
    }
}

impl ServoOptions {
    /// Refuses a value outside Universal Robots' documented range, naming it.
    pub fn validate(&self) -> Result<(), ExportError> {
        let checks = [
            ("lookahead_time", self.lookahead_time, LOOKAHEAD_RANGE),
            ("gain", self.gain, GAIN_RANGE),
        ];
        for (name, value, (lo, hi)) in checks {
            if !(lo..=hi).contains(&value) {
                return Err(ExportError::Refused(format!(
                    "{name} {value} is outside {lo} to {hi}, the range Universal Robots \
                     documents for servoj"
                )));
            }
        }
        Ok(())
    }
}

/// A finished run to export.
pub struct Replay<'a> {
    /// The robot that ran.
    pub robot: &'a Robot,
    /// The task's name on the command line: `move-place`, `trace`.
    pub task: &'static str,
    /// The method.
    pub method: Method,
    /// The run's settings (dt, the limits).
    pub settings: &'a Settings,
    /// The joints before the first tick, where the run starts at rest.
    pub start: Joints,
    /// The run's ticks.
    pub steps: &'a [TaskStep],
    /// Whether every segment converged.
    pub converged: bool,
}

/// Why a run was not exported.
#[derive(Debug)]
pub enum ExportError {
    /// The run or the options do not make a program a real arm can run; the reason.
    Refused(String),
    /// The file system refused.
    Io(io::Error),
}

impl std::fmt::Display for ExportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Refused(reason) => f.write_str(reason),
            Self::Io(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ExportError {}

impl From<io::Error> for ExportError {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}

impl Replay<'_> {
    /// The `servoj` period (s): the model's controller period, else the run's dt.
    pub fn period(&self) -> f64 {
        self.robot
            .model()
            .map_or(self.settings.dt, |m| m.controller_period())
    }

    /// The joint stream at [`Replay::period`] (module documentation), from the first command
    /// to the last, the run's start not included.
    pub fn stream(&self) -> Vec<Joints> {
        let dt = self.settings.dt;
        let period = self.period();
        let joints: Vec<Joints> = self.steps.iter().map(|s| s.step.q).collect();
        if period == dt {
            return joints;
        }
        // Control points P₋₂ … P_{n+2} at p[0] … p[n + 4]: the start and the last joints held
        // for two ticks. The spline runs from knot −1, where it is at the start, to knot n + 1,
        // where it is at the last joints: τ = t + dt from 0 to (n + 2)·dt.
        let last = joints.last().copied().unwrap_or(self.start);
        let mut p = vec![self.start; 3];
        p.extend(&joints);
        p.extend([last, last]);
        let n = joints.len();
        let end = (n + 2) as f64 * dt;
        let samples = (end / period * (1.0 - 1e-12)).ceil() as usize;
        let mut stream: Vec<Joints> = (1..=samples)
            .map(|k| {
                let tau = (k as f64 * period).min(end);
                let j = ((tau / dt).floor() as usize).min(n + 1);
                let u = tau / dt - j as f64;
                let b = [
                    (1.0 - u).powi(3) / 6.0,
                    (3.0 * u.powi(3) - 6.0 * u * u + 4.0) / 6.0,
                    (-3.0 * u.powi(3) + 3.0 * u * u + 3.0 * u + 1.0) / 6.0,
                    u.powi(3) / 6.0,
                ];
                // The span from knot j − 1 uses P_{j−2} … P_{j+1}.
                (0..4).map(|r| p[j + r] * b[r]).sum()
            })
            .collect();
        // The spline's end is the last joints; exactly so, not to rounding.
        if let Some(end) = stream.last_mut() {
            *end = last;
        }
        stream
    }

    /// Refuses a run that did not converge, states no acceleration or jerk limit, or whose
    /// stream breaks one (by its finite differences from rest to rest, to a relative 1e-9).
    fn check(&self, stream: &[Joints]) -> Result<(), ExportError> {
        if !self.converged {
            return Err(ExportError::Refused(
                "the run did not converge; only a whole run is exported".into(),
            ));
        }
        let l = &self.settings.safety;
        if !l.limits_acceleration_and_jerk() {
            return Err(ExportError::Refused(
                "the run states no acceleration and jerk limits (--max-accel, --max-jerk: not \
                 none; 5 rad/s^2 and 50 rad/s^3 by default): a UR controller stops on commands \
                 beyond what the arm can follow"
                    .into(),
            ));
        }
        let h = self.period();
        let last = stream.last().copied().unwrap_or(self.start);
        let (before, after) = ([self.start; 3], [last; 3]);
        let mut joints = before.iter().chain(stream).chain(after.iter());
        let (mut q, mut v, mut a) = (
            *joints.next().unwrap_or(&self.start),
            Joints::zeros(),
            Joints::zeros(),
        );
        let limits = [
            ("speed", l.max_joint_speed, "rad/s"),
            ("acceleration", l.max_joint_acceleration, "rad/s^2"),
            ("jerk", l.max_joint_jerk, "rad/s^3"),
        ];
        for (k, next) in joints.enumerate() {
            let v1 = (next - q) / h;
            let a1 = (v1 - v) / h;
            let j1 = (a1 - a) / h;
            for ((quantity, limit, unit), values) in limits.iter().zip([v1, a1, j1]) {
                let joint = values.iamax();
                if values[joint].abs() > limit * (1.0 + 1e-9) {
                    return Err(ExportError::Refused(format!(
                        "the stream would command joint {} a {quantity} of {:.4} {unit} at \
                         command {k}, above the run's limit of {limit} {unit}",
                        joint + 1,
                        values[joint].abs()
                    )));
                }
            }
            (q, v, a) = (*next, v1, a1);
        }
        Ok(())
    }
}

/// The URScript program replaying `replay` (module documentation), or why there is none.
pub fn urscript(replay: &Replay, options: &ServoOptions) -> Result<String, ExportError> {
    options.validate()?;
    let stream = replay.stream();
    replay.check(&stream)?;
    let (s, period) = (replay.settings, replay.period());
    let robot = replay.robot;
    let t = robot.tool().translation.vector;
    let resampled = if period == s.dt {
        "the run's ticks".to_owned()
    } else {
        format!(
            "resampled from the run's {} s ticks by a cubic B-spline",
            s.dt
        )
    };
    let mut text = String::new();
    let mut line = |l: String| {
        text.push_str(&l);
        text.push('\n');
    };
    line(format!(
        "# ur5 {} by {} ({})",
        replay.task,
        replay.method.name(),
        replay.method.describe()
    ));
    line(format!(
        "# robot: {}; tool (TCP) in tool0: x {} y {} z {} m",
        robot.name(),
        t.x,
        t.y,
        t.z
    ));
    line(format!(
        "# limits: joint speed {} rad/s, acceleration {} rad/s^2, jerk {} rad/s^3",
        s.safety.max_joint_speed, s.safety.max_joint_acceleration, s.safety.max_joint_jerk
    ));
    line(format!(
        "# stream: {} servoj commands every {period} s ({resampled}), lookahead_time {} s, \
         gain {}",
        stream.len(),
        options.lookahead_time,
        options.gain
    ));
    line(
        "# Try it in URSim first, then on the arm with the speed slider low, clear of people."
            .into(),
    );
    line("def ur5_replay():".into());
    line(format!(
        "  movej({}, a={APPROACH_ACCELERATION}, v={APPROACH_SPEED})",
        list(&replay.start)
    ));
    for q in &stream {
        line(format!(
            "  servoj({}, t={period}, lookahead_time={}, gain={})",
            list(q),
            options.lookahead_time,
            options.gain
        ));
    }
    line(format!("  stopj({})", s.safety.max_joint_acceleration));
    line("end".into());
    line("ur5_replay()".into());
    Ok(text)
}

/// `q` as a URScript list, each angle in its shortest exact decimal form.
fn list(q: &Joints) -> String {
    let parts: Vec<String> = q.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Writes [`urscript`] to `path`, whole or not at all.
pub fn write_urscript(
    path: &Path,
    replay: &Replay,
    options: &ServoOptions,
) -> Result<(), ExportError> {
    let text = urscript(replay, options)?;
    write_whole(path, text.as_bytes())?;
    Ok(())
}

/// The run's commanded joints as CSV: a header `t,q1,…,q6,qd1,…,qd6,qdd1,…,qdd6`, then the
/// start at rest (t = 0) and one row per tick (s, rad, rad/s, rad/s²), each number in its
/// shortest exact decimal form.
pub fn csv(replay: &Replay) -> String {
    let mut text = String::from("t");
    for name in ["q", "qd", "qdd"] {
        for i in 1..=6 {
            let _ = write!(text, ",{name}{i}");
        }
    }
    text.push('\n');
    let zeros = Joints::zeros();
    let rows = std::iter::once((0.0, replay.start, zeros, zeros)).chain(
        replay
            .steps
            .iter()
            .map(|s| (s.step.t, s.step.q, s.step.qd, s.step.qdd)),
    );
    for (t, q, qd, qdd) in rows {
        let _ = write!(text, "{t}");
        for x in q.iter().chain(qd.iter()).chain(qdd.iter()) {
            let _ = write!(text, ",{x}");
        }
        text.push('\n');
    }
    text
}

/// Writes [`csv`] to `path`, whole or not at all.
pub fn write_csv(path: &Path, replay: &Replay) -> io::Result<()> {
    write_whole(path, csv(replay).as_bytes())
}
