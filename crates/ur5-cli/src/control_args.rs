//! The controller options shared by the task subcommands: the preset and the single values
//! that override it.

use clap::Args;
use ur5_core::control::{Method, Overrides, Preset, Settings};

use crate::choice::choice;
use crate::{Failure, parse};

/// `--preset` and the options that override single settings.
#[derive(Debug, Args)]
pub struct SettingsArgs {
    /// The controller settings; the options below override single values.
    #[arg(long, default_value_t = Preset::Precise, value_parser = choice::<Preset>())]
    pub preset: Preset,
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
    /// Largest joint speed commanded (rad/s).
    #[arg(long, value_name = "RAD_PER_S", allow_hyphen_values = true)]
    pub max_speed: Option<String>,
    #[command(flatten)]
    pub limits: LimitsArgs,
}

/// `--max-accel` and `--max-jerk`.
#[derive(Debug, Args)]
pub struct LimitsArgs {
    /// Largest joint acceleration commanded (rad/s²), or `none`. The default, 5, is the limit
    /// of Universal Robots' ROS 2 driver's MoveIt configuration (UR publishes torque limits, no
    /// acceleration limits). Joint moves, lines and paths start and stop at rest within it,
    /// the Jacobian controllers' commands are shaped into it; IK along a path stops where it
    /// would break it. `none` commands what the course project did, which a real arm rejects
    #[arg(
        long,
        value_name = "RAD_PER_S2",
        allow_hyphen_values = true,
        default_value = "5"
    )]
    pub max_accel: String,
    /// Largest joint jerk commanded (rad/s³), or `none`; the default, 50, reaches 5 rad/s² in
    /// 0.1 s (UR publishes no jerk limit)
    #[arg(
        long,
        value_name = "RAD_PER_S3",
        allow_hyphen_values = true,
        default_value = "50"
    )]
    pub max_jerk: String,
}

/// The acceleration and jerk limits for people: `max joint acceleration 5 rad/s², jerk 50
/// rad/s³`, or `no acceleration or jerk limit`.
pub fn limits_text(s: &ur5_core::SafetyLimits) -> String {
    let limit = |x: f64, unit: &str| {
        if x.is_finite() {
            format!("{x} {unit}")
        } else {
            "none".to_owned()
        }
    };
    let (a, j) = (s.max_joint_acceleration, s.max_joint_jerk);
    if s.limits_acceleration_or_jerk() {
        format!(
            "max joint acceleration {}, jerk {}",
            limit(a, "rad/s²"),
            limit(j, "rad/s³")
        )
    } else {
        "no acceleration or jerk limit".to_owned()
    }
}

impl LimitsArgs {
    /// The acceleration and jerk limits, infinite for `none`.
    pub fn limits(&self) -> Result<(f64, f64), Failure> {
        let limit = |text: &str, flag| match text.trim() {
            t if t.eq_ignore_ascii_case("none") => Ok(f64::INFINITY),
            t => parse::positive(t, flag),
        };
        Ok((
            limit(&self.max_accel, "--max-accel")?,
            limit(&self.max_jerk, "--max-jerk")?,
        ))
    }
}

impl SettingsArgs {
    /// The preset of `method` with the overrides, validated.
    pub fn settings(&self, method: Method) -> Result<Settings, Failure> {
        let positive = |text: &Option<String>, flag| {
            text.as_deref()
                .map(|t| parse::positive(t, flag))
                .transpose()
        };
        let (acceleration, jerk) = self.limits.limits()?;
        let overrides = Overrides {
            gain: positive(&self.gain, "--gain")?,
            dt: positive(&self.dt, "--dt")?,
            position_tolerance: positive(&self.pos_tol, "--pos-tol")?,
            rotation_tolerance: positive(&self.rot_tol, "--rot-tol")?.map(f64::to_radians),
            max_joint_speed: positive(&self.max_speed, "--max-speed")?,
            max_joint_acceleration: Some(acceleration),
            max_joint_jerk: Some(jerk),
            ..Overrides::default()
        };
        Ok(overrides.apply(Settings::preset(self.preset, method))?)
    }
}
