//! `--urscript` and `--csv` of the task subcommands: the run for a UR controller.

use std::path::{Path, PathBuf};

use clap::Args;
use ur5_core::control::Settings;
use ur5_files::{Replay, ServoOptions, write_csv, write_urscript};

use crate::move_place::{checked_path, distinct_outputs};
use crate::{Failure, parse};

/// The export options.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Write a URScript program that replays the run on a UR controller (written whole or not
    /// at all): a movej to the first configuration at 0.2 rad/s, then a servoj stream at the
    /// controller's period (0.008 s on CB3 arms, 0.002 s on the e-Series and later, resampled
    /// where the run's tick differs), then stopj. Only a converged run within --max-accel and
    /// --max-jerk is exported. Try it in URSim first, then on the arm with the speed slider low.
    #[arg(long, value_name = "FILE.script")]
    pub urscript: Option<PathBuf>,
    /// Write the commanded joints as CSV (written whole or not at all): t, q1..q6, qd1..qd6,
    /// qdd1..qdd6 (s, rad, rad/s, rad/s²), from the start at rest.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// servoj lookahead_time (s, 0.03 to 0.2): how far ahead the controller smooths.
    #[arg(
        long,
        value_name = "S",
        default_value = "0.1",
        allow_hyphen_values = true
    )]
    pub lookahead: String,
    /// servoj gain (100 to 2000): the servo's proportional gain.
    #[arg(
        long,
        value_name = "G",
        default_value = "300",
        allow_hyphen_values = true
    )]
    pub servo_gain: String,
}

/// Validated export options: the files and the servo options.
pub struct Exports {
    urscript: Option<PathBuf>,
    csv: Option<PathBuf>,
    options: ServoOptions,
}

impl ExportArgs {
    /// Checks the options before any motion: the paths (files in existing directories, none
    /// the same file as another output in `others`), the servo options, and for `--urscript`
    /// that `settings` state acceleration and jerk limits.
    pub fn validate(
        &self,
        settings: &Settings,
        others: &[(&str, &str, &Path)],
    ) -> Result<Exports, Failure> {
        let options = ServoOptions {
            lookahead_time: parse::finite(&self.lookahead, "--lookahead")?,
            gain: parse::finite(&self.servo_gain, "--servo-gain")?,
        };
        if let Err(e) = options.validate() {
            let range = ur5_files::export::LOOKAHEAD_RANGE;
            let flag = if (range.0..=range.1).contains(&options.lookahead_time) {
                "--servo-gain"
            } else {
                "--lookahead"
            };
            return Err(Failure::Input(format!("{flag}: {e}")));
        }
        let urscript = self
            .urscript
            .clone()
            .map(|p| checked_path(p, "--urscript"))
            .transpose()?;
        let csv = self
            .csv
            .clone()
            .map(|p| checked_path(p, "--csv"))
            .transpose()?;
        if urscript.is_some() && !settings.safety.limits_acceleration_and_jerk() {
            return Err(Failure::Input(
                "--urscript needs --max-accel and --max-jerk limits (not none; 5 and 50 by \
                 default): a UR controller stops on commands beyond what the arm can follow"
                    .into(),
            ));
        }
        let mut outputs: Vec<(&str, &str, &Path)> = others.to_vec();
        outputs.extend(
            urscript
                .as_deref()
                .map(|p| ("--urscript", "the program", p)),
        );
        outputs.extend(csv.as_deref().map(|p| ("--csv", "the table", p)));
        distinct_outputs(&outputs)?;
        Ok(Exports {
            urscript,
            csv,
            options,
        })
    }
}

impl Exports {
    /// Writes the files asked for; a refused export or a file fault names its option.
    pub fn write(&self, replay: &Replay) -> Result<(), Failure> {
        if let Some(path) = &self.urscript {
            write_urscript(path, replay, &self.options)
                .map_err(|e| Failure::Input(format!("--urscript {}: {e}", path.display())))?;
        }
        if let Some(path) = &self.csv {
            write_csv(path, replay)
                .map_err(|e| Failure::Input(format!("--csv {}: {e}", path.display())))?;
        }
        Ok(())
    }
}
