//! Controllers as iterators of control ticks.
//!
//! Every controller is a value built from validated [`Settings`] (construction returns
//! `Result`), then iterated: each [`Step`] is one tick of `dt` seconds whose configuration has
//! passed the safety checks of [`crate::safety`] before it is yielded. When the iterator ends,
//! [`Finish`] says why ([`Outcome`]), with the final errors and the step count.
//!
//! The pose error is the twist ξ = (log(g_d⁻¹ g))^∨ from the desired frame g_d to the current
//! tool frame g, (v, ω) order; driving it to zero with the body velocity V_b = −Kξ gives the
//! update rules of the controllers:
//!
//! | controller | update |
//! |---|---|
//! | [`ResolvedRate`] | q ← q − K·dt·J_b⁻¹ ξ |
//! | [`TransposeJacobian`] | q ← q − K·dt·J_bᵀ ξ, or Buss's adaptive α in place of K·dt |
//! | [`DampedLeastSquares`] | q ← q − K·dt·J_bᵀ(J_b J_bᵀ + λ²I)⁻¹ ξ, λ growing near singularities |

mod cartesian_line;
pub(crate) mod commanded;
mod damped_least_squares;
mod joint_move;
mod profile;
mod reference;
mod resolved_rate;
mod shaper;
mod stepper;
mod transpose_jacobian;

pub use cartesian_line::{CartesianLine, IkFollower};
pub use commanded::tick_times;
pub(crate) use commanded::whole_ticks;
pub use damped_least_squares::{DampedLeastSquares, DampedLeastSquaresRule, Damping};
pub use joint_move::{
    JointMove, JointPath, QUINTIC_PEAK_ACCELERATION, QUINTIC_PEAK_JERK, QUINTIC_PEAK_VELOCITY,
    quintic, quintic_duration, ramp_duration,
};
pub use reference::{Polyline, Reference, StraightLine, Trajectory};
pub use resolved_rate::{ResolvedRate, ResolvedRateRule};
pub(crate) use shaper::JointShaper;
pub use stepper::{JacobianController, Rule, RuleInput};
pub use transpose_jacobian::{
    FIXED_GOAL_LINE_SPEEDS, StepSize, TransposeJacobian, TransposeJacobianRule,
};

use crate::safety::{ArmPoint, Measure, SafetyLimits, Violation};
use crate::{Error, Joints, Manipulability, Pose, Result, Robot, Twist};

/// One control tick: the configuration reached at time `t` and how far it is from the goal.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Step {
    /// Time since the controller started (s).
    pub t: f64,
    /// Joint angles (rad).
    pub q: Joints,
    /// Joint velocity over the tick, (q − q_prev)/dt (rad/s).
    pub qd: Joints,
    /// Joint acceleration over the tick, (qd − qd_prev)/dt (rad/s²), from rest before the
    /// first tick.
    pub qdd: Joints,
    /// `tool0` in `base`.
    pub pose: Pose,
    /// Error twist ξ = (log(g_d⁻¹ g))^∨ to the goal at `t`, (v, ω).
    pub xi: Twist,
    /// d_SO3 to the goal.
    pub d_so3: f64,
    /// d_R3 to the goal (m).
    pub d_r3: f64,
    /// Manipulability of J_b at `q`.
    pub manipulability: Manipulability,
}

/// Why a controller stopped before reaching its goal.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum AbortReason {
    /// The next configuration would be too close to a singularity.
    Singular {
        /// The smallest manipulability measure.
        measure: Measure,
        /// Its value.
        value: f64,
    },
    /// A point of the arm would go below the floor margin.
    Floor {
        /// The point.
        point: ArmPoint,
        /// Its height (m).
        z: f64,
    },
    /// A joint would leave its limits.
    JointLimit {
        /// Joint index, 1-based.
        joint: usize,
        /// The value it would take (rad).
        value: f64,
    },
    /// Keeping a Cartesian path would need a joint to move faster than the speed limit.
    BranchJump {
        /// Joint index, 1-based.
        joint: usize,
        /// The joint change the next sample would need (rad).
        delta: f64,
    },
    /// Keeping the path would need a joint to accelerate or jerk beyond the limit.
    MotionLimit {
        /// Joint index, 1-based.
        joint: usize,
        /// Which: acceleration or jerk.
        quantity: MotionQuantity,
        /// The value the next sample would need (rad/s² or rad/s³).
        value: f64,
    },
    /// No inverse-kinematics solution exists for the path's pose at time `t`.
    Unreachable {
        /// Time of the sample (s).
        t: f64,
    },
    /// The update produced a non-finite value.
    NonFinite,
}

/// A quantity of joint motion with a limit beyond the speed's ([`AbortReason::MotionLimit`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum MotionQuantity {
    /// The joint acceleration (rad/s²).
    Acceleration,
    /// The joint jerk (rad/s³).
    Jerk,
}

impl MotionQuantity {
    /// Its name: `acceleration` or `jerk`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Acceleration => "acceleration",
            Self::Jerk => "jerk",
        }
    }

    /// Its unit: `rad/s²` or `rad/s³`.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Acceleration => "rad/s²",
            Self::Jerk => "rad/s³",
        }
    }
}

impl std::fmt::Display for MotionQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<Violation> for AbortReason {
    fn from(v: Violation) -> Self {
        match v {
            Violation::NonFinite { .. } => Self::NonFinite,
            Violation::JointLimit { joint, value } => Self::JointLimit { joint, value },
            Violation::Floor { point, z } => Self::Floor { point, z },
            Violation::Singular { measure, value } => Self::Singular { measure, value },
        }
    }
}

impl AbortReason {
    /// Its short name: `singular`, `floor`, `joint_limit`, `branch_jump`, `motion_limit`,
    /// `unreachable`, `non_finite`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Singular { .. } => "singular",
            Self::Floor { .. } => "floor",
            Self::JointLimit { .. } => "joint_limit",
            Self::BranchJump { .. } => "branch_jump",
            Self::MotionLimit { .. } => "motion_limit",
            Self::Unreachable { .. } => "unreachable",
            Self::NonFinite => "non_finite",
        }
    }
}

impl std::fmt::Display for AbortReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Singular { measure, value } => {
                write!(
                    f,
                    "singular: {} = {value:.3e} below the threshold",
                    measure.as_str()
                )
            }
            Self::Floor { point, z } => {
                write!(f, "floor: the {} would be at z = {z:.4} m", point.as_str())
            }
            Self::JointLimit { joint, value } => {
                write!(f, "joint limit: joint {joint} would be at {value:.4} rad")
            }
            Self::BranchJump { joint, delta } => {
                write!(
                    f,
                    "branch jump: joint {joint} would need to move {delta:.4} rad in one tick"
                )
            }
            Self::MotionLimit {
                joint,
                quantity,
                value,
            } => {
                write!(
                    f,
                    "motion limit: joint {joint} would need {quantity} {value:.4} {}, above the limit",
                    quantity.unit()
                )
            }
            Self::Unreachable { t } => write!(
                f,
                "unreachable: no joint solution for the path at t = {t:.3} s"
            ),
            Self::NonFinite => write!(f, "the update is not finite"),
        }
    }
}

/// How a controller ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Outcome {
    /// Within both tolerances of the goal (at or after the reference's end).
    Converged,
    /// Stopped before a step that would have been unsafe or invalid.
    Aborted {
        /// Why.
        reason: AbortReason,
    },
    /// The step budget ran out first.
    StepBudget,
}

impl Outcome {
    /// Its kind's short name: `converged`, `aborted`, `step_budget`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::Aborted { .. } => "aborted",
            Self::StepBudget => "step_budget",
        }
    }
}

/// One line for people: `converged`, `step budget spent` or `aborted: ` and the reason.
impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Converged => f.write_str("converged"),
            Self::StepBudget => f.write_str("step budget spent"),
            Self::Aborted { reason } => write!(f, "aborted: {reason}"),
        }
    }
}

/// A controller: an iterator of control ticks that says, once it has stopped, how it ended.
///
/// Every controller of this module implements it; a task chains its segments through it.
///
/// ```
/// use ur5_core::control::{Controller, JointMove, Outcome, Settings};
/// use ur5_core::{Joints, Robot};
///
/// let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
/// let q1 = Joints::new(0.5, -1.0, 1.0, -1.5, -1.4, 0.4);
/// let mut c: Box<dyn Controller> =
///     Box::new(JointMove::new(Robot::ur5(), &q0, &q1, Settings::default()).unwrap());
/// assert!(c.finish().is_none());
/// let last = c.by_ref().last().unwrap();
/// assert_eq!(last.q, q1);
/// assert_eq!(c.finish().unwrap().outcome, Outcome::Converged);
/// ```
pub trait Controller: Iterator<Item = Step> + Send {
    /// How the run ended, once the iterator has returned `None`; `None` before.
    fn finish(&self) -> Option<Finish>;
}

/// The end of a run: its outcome, the errors at the last configuration, and the step count.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Finish {
    /// Why the controller stopped.
    pub outcome: Outcome,
    /// d_SO3 to the goal at the last configuration.
    pub d_so3: f64,
    /// d_R3 to the goal at the last configuration (m).
    pub d_r3: f64,
    /// Steps yielded.
    pub steps: usize,
}

/// Settings shared by the controllers. Defaults: the `precise` preset of resolved-rate control.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Settings {
    /// Gain K (1/s).
    pub gain: f64,
    /// Control period dt (s). Default 0.008 s, the UR5 controller's 125 Hz.
    pub dt: f64,
    /// Converged when d_R3 is at most this (m).
    pub position_tolerance: f64,
    /// Converged when the rotation error angle ‖ω‖ is at most this (rad).
    pub rotation_tolerance: f64,
    /// Largest number of steps before the run ends with [`Outcome::StepBudget`]; a Jacobian
    /// controller following a moving reference gets these on top of the ticks the reference
    /// takes (its end time over dt).
    pub max_steps: usize,
    /// Largest number of ticks of a whole task, every segment together ([`MAX_TASK_STEPS`] by
    /// default): a task whose motion is estimated to take more is refused before it starts
    /// ([`Error::TooManySteps`]), and a run that reaches it stops with [`Outcome::StepBudget`],
    /// so that what a run keeps stays bounded.
    pub max_task_steps: usize,
    /// Singularity threshold, floor margin and joint-speed limit.
    pub safety: SafetyLimits,
}

/// The default [`Settings::max_task_steps`]: 1,000,000 ticks, 2.2 hours of motion at 8 ms (the
/// default move-and-place takes 3,309, the tree traced by transpose Jacobian about 17,000), and
/// about 300 MB of kept steps.
pub const MAX_TASK_STEPS: usize = 1_000_000;

/// The largest control period accepted (s): 1 s, far beyond any arm controller's (the UR
/// controllers run at 125 or 500 Hz).
pub const MAX_DT: f64 = 1.0;

/// How the arm is driven: the controller of a run, and whose settings a preset gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Method {
    /// Analytic inverse kinematics: joint moves between IK solutions ([`JointMove`]), IK at
    /// every tick along Cartesian lines ([`CartesianLine`], [`IkFollower`]); its settings are
    /// resolved-rate's.
    Ik,
    /// [`ResolvedRate`].
    ResolvedRate,
    /// [`TransposeJacobian`].
    TransposeJacobian,
    /// [`DampedLeastSquares`].
    DampedLeastSquares,
}

impl crate::Choice for Method {
    const WHAT: &'static str = "method";
    const ALL: &'static [Self] = &[
        Self::Ik,
        Self::ResolvedRate,
        Self::TransposeJacobian,
        Self::DampedLeastSquares,
    ];

    fn name(self) -> &'static str {
        match self {
            Self::Ik => "ik",
            Self::ResolvedRate => "rr",
            Self::TransposeJacobian => "tj",
            Self::DampedLeastSquares => "dls",
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Self::Ik => "analytic inverse kinematics (joint moves, IK at every tick along lines)",
            Self::ResolvedRate => "resolved rate, q <- q - K dt J_b^-1 xi",
            Self::TransposeJacobian => "transpose Jacobian, q <- q - K dt J_b^T xi",
            Self::DampedLeastSquares => "damped least squares, J_b^T (J_b J_b^T + lambda^2 I)^-1",
        }
    }
}
crate::choice::choice_words!(Method);

/// A named set of controller settings ([`Settings::preset`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Preset {
    /// [`Settings::precise`]: tight tolerances.
    #[default]
    Precise,
    /// [`Settings::course`]: the course project's gains and tolerances.
    Course,
}

impl crate::Choice for Preset {
    const WHAT: &'static str = "preset";
    const ALL: &'static [Self] = &[Self::Precise, Self::Course];

    fn name(self) -> &'static str {
        match self {
            Self::Precise => "precise",
            Self::Course => "course",
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Self::Precise => {
                "tight tolerances (rr, dls, ik: 0.1 mm and 0.01 deg; tj: 1 mm and 0.1 deg)"
            }
            Self::Course => {
                "the course project's (rr, dls, ik: K = 0.2, 2 cm and 1 deg; tj: K = 0.4, 5 cm and 5 deg)"
            }
        }
    }
}
crate::choice::choice_words!(Preset);

/// Single settings that replace a preset's values; `None` keeps the preset's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Overrides {
    /// Gain K (1/s).
    pub gain: Option<f64>,
    /// Control period dt (s).
    pub dt: Option<f64>,
    /// Position tolerance (m).
    pub position_tolerance: Option<f64>,
    /// Rotation tolerance (rad).
    pub rotation_tolerance: Option<f64>,
    /// Step budget of a controller.
    pub max_steps: Option<usize>,
    /// Step budget of a whole task.
    pub max_task_steps: Option<usize>,
    /// Joint-speed limit (rad/s).
    pub max_joint_speed: Option<f64>,
    /// Joint-acceleration limit (rad/s²; infinite for none).
    pub max_joint_acceleration: Option<f64>,
    /// Joint-jerk limit (rad/s³; infinite for none).
    pub max_joint_jerk: Option<f64>,
    /// Singularity threshold.
    pub singularity_threshold: Option<f64>,
    /// Floor margin (m).
    pub floor_margin: Option<f64>,
}

impl Overrides {
    /// `base` with every given value replaced, validated ([`Settings::validate`]).
    pub fn apply(&self, base: Settings) -> Result<Settings> {
        let mut s = base;
        let set = |slot: &mut f64, value: Option<f64>| {
            if let Some(v) = value {
                *slot = v;
            }
        };
        set(&mut s.gain, self.gain);
        set(&mut s.dt, self.dt);
        set(&mut s.position_tolerance, self.position_tolerance);
        set(&mut s.rotation_tolerance, self.rotation_tolerance);
        set(&mut s.safety.max_joint_speed, self.max_joint_speed);
        set(
            &mut s.safety.max_joint_acceleration,
            self.max_joint_acceleration,
        );
        set(&mut s.safety.max_joint_jerk, self.max_joint_jerk);
        set(
            &mut s.safety.singularity_threshold,
            self.singularity_threshold,
        );
        set(&mut s.safety.floor_margin, self.floor_margin);
        if let Some(n) = self.max_steps {
            s.max_steps = n;
        }
        if let Some(n) = self.max_task_steps {
            s.max_task_steps = n;
        }
        s.validate()?;
        Ok(s)
    }
}

impl Default for Settings {
    fn default() -> Self {
        Self::precise(Method::ResolvedRate)
    }
}

impl Settings {
    /// The settings of `method` in `preset`.
    pub fn preset(preset: Preset, method: Method) -> Self {
        match preset {
            Preset::Precise => Self::precise(method),
            Preset::Course => Self::course(method),
        }
    }

    /// The course project's settings: resolved-rate K = 0.2 stopping at 2 cm and 1°,
    /// transpose-Jacobian K = 0.4 stopping at 5 cm and 5° (damped least squares and analytic IK
    /// as resolved-rate).
    pub fn course(method: Method) -> Self {
        let (gain, position_tolerance, degrees) = match method {
            Method::Ik | Method::ResolvedRate | Method::DampedLeastSquares => (0.2, 0.02, 1.0),
            Method::TransposeJacobian => (0.4, 0.05, 5.0),
        };
        Self {
            gain,
            dt: 0.008,
            position_tolerance,
            rotation_tolerance: f64::to_radians(degrees),
            max_steps: 200_000,
            max_task_steps: MAX_TASK_STEPS,
            safety: SafetyLimits::default(),
        }
    }

    /// Tight tolerances: resolved-rate, damped least squares and analytic IK stop at 0.1 mm and
    /// 0.01°, transpose-Jacobian at 1 mm and 0.1°.
    ///
    /// Gains: with the error decaying as (1 − K·dt)ⁿ, K = 2 /s takes a 0.5 m error to 0.1 mm in
    /// ln(5000)/(K·dt) ≈ 530 ticks (rr, dls), on top of the ticks the 1 rad/s joint-speed limit
    /// imposes on long moves. Transpose-Jacobian's rate is K·dt·σ² along each singular direction;
    /// σ_min of a UR5 over the table is around 0.1, so K = 40 /s.
    pub fn precise(method: Method) -> Self {
        let (gain, position_tolerance, degrees) = match method {
            Method::Ik | Method::ResolvedRate | Method::DampedLeastSquares => (2.0, 1e-4, 0.01),
            Method::TransposeJacobian => (40.0, 1e-3, 0.1),
        };
        Self {
            gain,
            dt: 0.008,
            position_tolerance,
            rotation_tolerance: f64::to_radians(degrees),
            max_steps: 20_000,
            max_task_steps: MAX_TASK_STEPS,
            safety: SafetyLimits::default(),
        }
    }

    /// [`Settings::validate`], and the speed limit at most every joint's maximum speed on `robot`
    /// ([`Robot::max_speeds`]).
    pub fn validate_for(&self, robot: &Robot) -> Result<()> {
        self.validate()?;
        let limit = self.safety.max_joint_speed;
        match (0..6).find(|&i| limit > robot.max_speeds()[i]) {
            Some(i) => Err(Error::AboveJointMaximum {
                setting: "max joint speed",
                value: limit,
                joint: i + 1,
                max: robot.max_speeds()[i],
            }),
            None => Ok(()),
        }
    }

    /// Refuses a setting out of range: gain, dt and tolerances must be finite and positive (dt at
    /// most [`MAX_DT`]), the step budgets positive, the speed limit finite and positive, the
    /// acceleration and jerk limits positive (infinite for none), the singularity threshold and
    /// floor margin finite (the margin may be negative to allow going below z = 0).
    pub fn validate(&self) -> Result<()> {
        crate::error::check_positive(&[
            ("gain", self.gain),
            ("dt", self.dt),
            ("position tolerance", self.position_tolerance),
            ("rotation tolerance", self.rotation_tolerance),
            ("max joint speed", self.safety.max_joint_speed),
        ])?;
        let threshold = self.safety.singularity_threshold;
        let margin = self.safety.floor_margin;
        let others = [
            (
                "singularity threshold",
                threshold,
                threshold >= 0.0 && threshold.is_finite(),
                "finite and not negative",
            ),
            ("floor margin", margin, margin.is_finite(), "finite"),
            (
                "max joint acceleration",
                self.safety.max_joint_acceleration,
                self.safety.max_joint_acceleration > 0.0,
                "positive (infinite for none)",
            ),
            (
                "max joint jerk",
                self.safety.max_joint_jerk,
                self.safety.max_joint_jerk > 0.0,
                "positive (infinite for none)",
            ),
            ("dt", self.dt, self.dt <= MAX_DT, "at most 1 s"),
            (
                "max task steps",
                self.max_task_steps as f64,
                self.max_task_steps > 0,
                "positive",
            ),
            (
                "max steps",
                self.max_steps as f64,
                self.max_steps > 0,
                "positive",
            ),
        ];
        match others.into_iter().find(|c| !c.2) {
            Some((name, value, _, requirement)) => Err(Error::InvalidSetting {
                name,
                value,
                requirement,
            }),
            None => Ok(()),
        }
    }
}
