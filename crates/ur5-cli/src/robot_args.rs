//! The robot a command runs on, `--robot MODEL`, `--kinematics FILE` and `--tool TOOL`, the
//! same arguments on every command.

use std::path::PathBuf;

use clap::Args;
use ur5_core::calibration::Calibration;
use ur5_core::nalgebra::{Rotation3, Translation3};
use ur5_core::{Pose, Robot, UrModel, frames};

use crate::choice::choice;
use crate::{Failure, parse};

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
    /// The tool: its centre point (TCP) in the flange frame tool0, as X,Y,Z,ROLL,PITCH,YAW
    /// (metres and degrees, R = Rz(yaw)·Ry(pitch)·Rx(roll)), as the pendant's TCP
    /// p[x, y, z, rx, ry, rz], or by name: `gripper` (the course gripper, Rz(-90°) and 0.1303 m
    /// along z) or `flange` (no tool). The tasks' goals are the tool's, the floor check covers
    /// its point, logs and figures draw it; fk and ik use it with `--frame gripper`.
    #[arg(
        long,
        value_name = "TOOL",
        default_value = "gripper",
        allow_hyphen_values = true
    )]
    pub tool: String,
}

impl RobotArgs {
    /// The robot: the model, calibrated by `--kinematics` when given, carrying `--tool`.
    pub fn robot(&self) -> Result<Robot, Failure> {
        let tool = tool(&self.tool)?;
        let robot = match &self.kinematics {
            None => Robot::ur(self.robot),
            Some(path) => {
                let fault = |e: ur5_core::Error| Failure::Input(format!("--kinematics: {e}"));
                let calibration = Calibration::from_yaml_file(path).map_err(fault)?;
                Robot::ur_calibrated(self.robot, &calibration).map_err(fault)?
            }
        };
        robot
            .with_tool(&tool)
            .map_err(|e| Failure::Input(format!("--tool: {e}")))
    }
}

/// The value of `--tool`: a name, a pendant pose or X,Y,Z,ROLL,PITCH,YAW.
fn tool(text: &str) -> Result<Pose, Failure> {
    match text.trim() {
        "gripper" => return Ok(frames::gripper_in_tool0()),
        "flange" => return Ok(Pose::identity()),
        _ => {}
    }
    if let Some(pose) = parse::ur_pose(text, "--tool") {
        return pose;
    }
    let [x, y, z, roll, pitch, yaw] = parse::finite_list::<6>(text, "--tool")?;
    let rotation =
        Rotation3::from_euler_angles(roll.to_radians(), pitch.to_radians(), yaw.to_radians());
    Ok(Pose::from_parts(Translation3::new(x, y, z), rotation))
}
