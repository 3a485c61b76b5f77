//! The robot a command runs on, `--robot MODEL` and `--kinematics FILE`, the same arguments on
//! every command.

use std::path::PathBuf;

use clap::Args;
use ur5_core::calibration::Calibration;
use ur5_core::{Robot, UrModel};

use crate::Failure;
use crate::choice::choice;

/// The robot of a command.
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// The Universal Robots model (`ur5 robots` lists each with its DH table, reach and limits).
    /// The task defaults of other models are the UR5's scaled by the model's reach.
    #[arg(
        long,
        value_name = "MODEL",
        default_value_t = UrModel::Ur5,
        value_parser = choice::<UrModel>(),
        hide_possible_values = true
    )]
    pub robot: UrModel,
    /// The arm's own factory calibration: the YAML file Universal Robots' ROS 2 driver extracts
    /// from the controller (`ros2 launch ur_calibration calibration_correction.launch.py`), of
    /// the form of the description's `config/<model>/default_kinematics.yaml`. Without it the
    /// model's published DH table is used, which real arms miss by millimetres.
    #[arg(long, value_name = "FILE.yaml")]
    pub kinematics: Option<PathBuf>,
}

impl RobotArgs {
    /// The robot: the model, calibrated by `--kinematics` when given.
    pub fn robot(&self) -> Result<Robot, Failure> {
        let Some(path) = &self.kinematics else {
            return Ok(Robot::ur(self.robot));
        };
        let fault = |e: ur5_core::Error| Failure::Input(format!("--kinematics: {e}"));
        let calibration = Calibration::from_yaml_file(path).map_err(fault)?;
        Robot::ur_calibrated(self.robot, &calibration).map_err(fault)
    }
}
