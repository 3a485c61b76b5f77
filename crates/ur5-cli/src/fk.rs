//! `ur5 fk`: forward kinematics at given joint angles.

use std::io::Write;

use clap::Args;
use serde::Serialize;
use ur5_core::frames::Frame;
use ur5_core::{Choice, Jacobian, Joints, Manipulability, Pose, Robot, check_joints};

use crate::choice::choice_of;
use crate::{Outcome, parse};

/// Arguments of `ur5 fk`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  ur5 fk 0.1 -1.2 1.4 -1.8 -1.5708 0.3\n  ur5 fk --frame gripper --json 0 -1.57 0 -1.57 0 0"
)]
pub struct FkArgs {
    /// The robot.
    #[command(flatten)]
    robot: crate::robot_args::RobotArgs,
    /// The frame whose pose is printed: the flange or the tool centre point of `--tool`.
    #[arg(long, default_value_t = Frame::Tool0, value_parser = choice_of(&Frame::TIPS))]
    frame: Frame,
    /// Print one JSON object {frame, q, pose (4×4, rows), pose_ur ([x, y, z, rx, ry, rz] as the
    /// teach pendant shows it: metres, rotation vector in radians), body_jacobian, space_jacobian (6×6,
    /// rows (v, ω): linear first), manipulability {sigma_min, inverse_condition, det}}.
    /// The Jacobians and manipulability are those of tool0 whatever the frame.
    #[arg(long)]
    json: bool,
    /// The six joint angles q1…q6, radians (negative values as they are, e.g. -1.57).
    #[arg(
        num_args = 6,
        required = true,
        action = clap::ArgAction::Set,
        allow_negative_numbers = true,
        value_names = ["Q1", "Q2", "Q3", "Q4", "Q5", "Q6"]
    )]
    q: Vec<String>,
}

/// A validated `fk` request.
struct Request {
    frame: Frame,
    json: bool,
    q: Joints,
}

/// The answer of `fk`.
#[derive(Serialize)]
struct Report {
    frame: &'static str,
    q: [f64; 6],
    pose: [[f64; 4]; 4],
    /// The pose as the teach pendant shows it: x, y, z, rx, ry, rz.
    pose_ur: [f64; 6],
    body_jacobian: [[f64; 6]; 6],
    space_jacobian: [[f64; 6]; 6],
    manipulability: ManipulabilityReport,
}

/// [`Manipulability`] as JSON.
#[derive(Serialize)]
struct ManipulabilityReport {
    sigma_min: f64,
    inverse_condition: f64,
    det: f64,
}

impl FkArgs {
    /// Checks the arguments: six numbers, all finite.
    fn validate(&self) -> Result<Request, crate::Failure> {
        if self.q.len() != 6 {
            return Err(crate::Failure::Input(format!(
                "Q: expected 6 joint values, got {}",
                self.q.len()
            )));
        }
        let mut q = Joints::zeros();
        for (slot, (i, text)) in q.iter_mut().zip(self.q.iter().enumerate()) {
            *slot = parse::number(text, &format!("Q{}", i + 1))?;
        }
        check_joints(&q, "Q")?;
        Ok(Request {
            frame: self.frame,
            json: self.json,
            q,
        })
    }
}

/// Validates, computes and prints.
pub fn run(args: &FkArgs, out: &mut impl Write) -> Result<Outcome, crate::Failure> {
    let request = args.validate()?;
    let report = compute(&args.robot.robot()?, &request);
    if request.json {
        serde_json::to_writer(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        write_human(&report, out)?;
    }
    Ok(Outcome::Done)
}

/// The pose of the requested frame and tool0's Jacobians at `q`.
fn compute(robot: &Robot, request: &Request) -> Report {
    let q = &request.q;
    let (tool0, body) = robot.fk_and_body_jacobian(q);
    let space = robot.space_jacobian(q);
    let pose = match request.frame {
        Frame::Gripper => robot.tool_pose(&tool0),
        // --frame offers only Frame::TIPS.
        _ => tool0,
    };
    let m = Manipulability::of(&body);
    Report {
        frame: request.frame.name(),
        q: std::array::from_fn(|i| q[i]),
        pose: matrix_rows(&pose),
        pose_ur: ur5_core::se3::to_ur_pose(&pose),
        body_jacobian: jacobian_rows(&body),
        space_jacobian: jacobian_rows(&space),
        manipulability: ManipulabilityReport {
            sigma_min: m.sigma_min,
            inverse_condition: m.inverse_condition,
            det: m.det,
        },
    }
}

/// The homogeneous 4×4 matrix of a pose, row by row.
fn matrix_rows(pose: &Pose) -> [[f64; 4]; 4] {
    let m = pose.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// A Jacobian row by row.
fn jacobian_rows(j: &Jacobian) -> [[f64; 6]; 6] {
    std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)]))
}

/// The human-readable form of a report.
fn write_human(report: &Report, out: &mut impl Write) -> std::io::Result<()> {
    let m = &report.pose;
    let q = report.q.map(|x| format!("{x:.6}")).join(" ");
    writeln!(out, "q (rad):  {q}")?;
    writeln!(out, "pose of {} in base:", report.frame)?;
    for row in m {
        writeln!(out, "  {}", row.map(|x| format!("{x:>10.6}")).join(" "))?;
    }
    writeln!(
        out,
        "position (m):  x = {:.6}  y = {:.6}  z = {:.6}",
        m[0][3], m[1][3], m[2][3]
    )?;
    let r = ur5_core::nalgebra::Rotation3::from_matrix_unchecked(
        ur5_core::nalgebra::Matrix3::from_fn(|i, j| m[i][j]),
    );
    let (roll, pitch, yaw) = r.euler_angles();
    writeln!(
        out,
        "rotation (deg, R = Rz(yaw) Ry(pitch) Rx(roll)):  roll = {:.4}  pitch = {:.4}  yaw = {:.4}",
        roll.to_degrees(),
        pitch.to_degrees(),
        yaw.to_degrees()
    )?;
    let mp = &report.manipulability;
    writeln!(
        out,
        "manipulability (tool0 body Jacobian):  sigma_min = {:.6e}  inverse condition = {:.6e}  |det J| = {:.6e}",
        mp.sigma_min, mp.inverse_condition, mp.det
    )?;
    let entries: Vec<String> = m.iter().flatten().map(|x| x.to_string()).collect();
    writeln!(out, "as --pose:  {}", entries.join(","))?;
    let p = report.pose_ur.map(|x| format!("{x:.6}")).join(", ");
    writeln!(
        out,
        "as the pendant shows it (m, rotation vector in rad):  p[{p}]"
    )
}
