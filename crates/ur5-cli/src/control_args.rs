//! The controller options shared by the task subcommands: method, preset and the single values
//! that override it.

use clap::{Args, ValueEnum};
use ur5_core::control::Settings;
use ur5_core::task::{FreeMotion, HomeRule, TaskMethod};

use crate::{Failure, parse};

/// How the arm is driven (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Analytic inverse kinematics.
    Ik,
    /// Resolved-rate control.
    Rr,
    /// Transpose-Jacobian control.
    Tj,
    /// Damped least squares.
    Dls,
}

impl MethodArg {
    /// The task's method.
    pub fn task_method(self) -> TaskMethod {
        match self {
            Self::Ik => TaskMethod::Ik,
            Self::Rr => TaskMethod::ResolvedRate,
            Self::Tj => TaskMethod::TransposeJacobian,
            Self::Dls => TaskMethod::DampedLeastSquares,
        }
    }
}

/// The settings preset (`--preset`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// `Settings::precise`.
    Precise,
    /// `Settings::reference`, the course project's.
    Reference,
}

impl PresetArg {
    /// Its name on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Precise => "precise",
            Self::Reference => "reference",
        }
    }
}

/// How a task chooses home (`--home`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HomeArg {
    /// The course project's rule: the above-pose configurations averaged, then lifted.
    Average,
    /// An upright posture facing the goals.
    Upright,
    /// The safest of five candidates.
    Best,
}

impl HomeArg {
    /// The task's rule.
    pub fn rule(self) -> HomeRule {
        match self {
            Self::Average => HomeRule::Average,
            Self::Upright => HomeRule::Upright,
            Self::Best => HomeRule::Best,
        }
    }
}

/// How rr, tj and dls move between configurations (`--free-motion`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FreeMotionArg {
    /// Follow the joint move's tool path.
    JointPath,
    /// Head straight for the next pose.
    Direct,
}

impl FreeMotionArg {
    /// The task's free motion.
    pub fn motion(self) -> FreeMotion {
        match self {
            Self::JointPath => FreeMotion::JointPath,
            Self::Direct => FreeMotion::Direct,
        }
    }
}

/// `--preset` and the options that override single settings.
#[derive(Debug, Args)]
pub struct SettingsArgs {
    /// The controller settings: tight tolerances (rr, dls, ik: 0.1 mm and 0.01°; tj: 1 mm and
    /// 0.1°) or the course project's (rr, dls, ik: K = 0.2, 2 cm and 1°; tj: K = 0.4, 5 cm and
    /// 5°). The options below override single values.
    #[arg(long, value_enum, default_value_t = PresetArg::Precise)]
    pub preset: PresetArg,
    /// Gain K (1/s).
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub gain: Option<String>,
    /// Control period (s).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// Position tolerance of convergence, d_R3 (m).
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub pos_tol: Option<String>,
    /// Rotation tolerance of convergence, the error angle (degrees).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub rot_tol: Option<String>,
    /// Largest joint speed (rad/s); faster steps are scaled down.
    #[arg(long, value_name = "RAD_PER_S", allow_hyphen_values = true)]
    pub max_speed: Option<String>,
}

impl SettingsArgs {
    /// The preset of `method` with the overrides, validated.
    pub fn settings(&self, method: TaskMethod) -> Result<Settings, Failure> {
        let mut settings = match self.preset {
            PresetArg::Precise => Settings::precise(method.control_method()),
            PresetArg::Reference => Settings::reference(method.control_method()),
        };
        let positive =
            |text: &Option<String>, what| text.as_deref().map(|t| parse::positive(t, what));
        if let Some(gain) = positive(&self.gain, "--gain").transpose()? {
            settings.gain = gain;
        }
        if let Some(dt) = positive(&self.dt, "--dt").transpose()? {
            settings.dt = dt;
        }
        if let Some(tol) = positive(&self.pos_tol, "--pos-tol").transpose()? {
            settings.position_tolerance = tol;
        }
        if let Some(deg) = positive(&self.rot_tol, "--rot-tol").transpose()? {
            settings.rotation_tolerance = deg.to_radians();
        }
        if let Some(speed) = positive(&self.max_speed, "--max-speed").transpose()? {
            settings.safety.max_joint_speed = speed;
        }
        settings.validate()?;
        Ok(settings)
    }
}
