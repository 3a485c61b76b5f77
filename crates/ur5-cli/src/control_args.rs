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
    /// Largest joint speed (rad/s); faster steps are scaled down.
    #[arg(long, value_name = "RAD_PER_S", allow_hyphen_values = true)]
    pub max_speed: Option<String>,
}

impl SettingsArgs {
    /// The preset of `method` with the overrides, validated.
    pub fn settings(&self, method: Method) -> Result<Settings, Failure> {
        let positive = |text: &Option<String>, flag| {
            text.as_deref()
                .map(|t| parse::positive(t, flag))
                .transpose()
        };
        let overrides = Overrides {
            gain: positive(&self.gain, "--gain")?,
            dt: positive(&self.dt, "--dt")?,
            position_tolerance: positive(&self.pos_tol, "--pos-tol")?,
            rotation_tolerance: positive(&self.rot_tol, "--rot-tol")?.map(f64::to_radians),
            max_joint_speed: positive(&self.max_speed, "--max-speed")?,
            ..Overrides::default()
        };
        Ok(overrides.apply(Settings::preset(self.preset, method))?)
    }
}
