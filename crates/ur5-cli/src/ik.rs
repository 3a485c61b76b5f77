//! `ur5 ik`: every joint solution that puts tool0 (or the tool's centre point) at a pose.

use std::io::Write;

use clap::Args;
use serde::Serialize;
use ur5_core::frames::Frame;
use ur5_core::nalgebra::{Matrix4, Rotation3, Translation3};
use ur5_core::{Choice, IkSolutions, Pose, se3};

use crate::choice::choice_of;
use crate::{Failure, Outcome, parse};

/// Arguments of `ur5 ik`.
#[derive(Debug, Args)]
#[command(
    group = clap::ArgGroup::new("goal").required(true).args(["pose", "pose_ur", "xyz"]),
    after_help = "\
Exit codes: 0 solutions found, 1 no solution (the reason is printed), 2 bad input.

Examples:
  ur5 ik --xyz -0.3,0.2,0.1 --rpy 180,0,-90
  ur5 ik --frame gripper --json --pose 1,0,0,0.4,0,-1,0,0.1,0,0,-1,0.2,0,0,0,1"
)]
pub struct IkArgs {
    /// The robot.
    #[command(flatten)]
    robot: crate::robot_args::RobotArgs,
    /// The frame the goal pose is for: the flange, or the tool centre point of `--tool` (then
    /// the flange goal is goal · tool⁻¹).
    #[arg(long, default_value_t = Frame::Tool0, value_parser = choice_of(&Frame::TIPS))]
    frame: Frame,
    /// Print one JSON object {frame, solutions: [{q, shoulder, elbow, wrist}, …]}; with no
    /// solution, "solutions": [] and "unreachable": the reason; with `--kinematics`, the
    /// branches whose refinement reached no solution of their own as "unconverged":
    /// ["shoulder …, elbow …, wrist …", …].
    #[arg(long)]
    json: bool,
    /// The goal as a homogeneous 4×4 matrix in base, its 16 entries row by row, comma-separated
    /// (the rotation block must be orthonormal, the last row 0,0,0,1).
    #[arg(long, value_name = "M00,M01,...,M33", allow_hyphen_values = true, conflicts_with_all = ["xyz", "rpy"])]
    pose: Option<String>,
    /// The goal as the teach pendant shows a pose, 'p[x, y, z, rx, ry, rz]': position in base
    /// (metres) and rotation vector (radians), as `fk` prints it.
    #[arg(long, value_name = "p[X,Y,Z,RX,RY,RZ]", allow_hyphen_values = true, conflicts_with_all = ["pose", "xyz", "rpy"])]
    pose_ur: Option<String>,
    /// The goal's position in base, metres (with --rpy).
    #[arg(
        long,
        value_name = "X,Y,Z",
        allow_hyphen_values = true,
        requires = "rpy"
    )]
    xyz: Option<String>,
    /// The goal's orientation as roll, pitch, yaw in degrees, R = Rz(yaw)·Ry(pitch)·Rx(roll)
    /// (with --xyz).
    #[arg(
        long,
        value_name = "R,P,Y",
        allow_hyphen_values = true,
        requires = "xyz"
    )]
    rpy: Option<String>,
    /// The value q6 takes (radians) where the wrist is singular (q5 = 0 or π) and only q4 ± q6
    /// is determined.
    #[arg(
        long,
        value_name = "RAD",
        default_value = "0",
        allow_hyphen_values = true
    )]
    q6: String,
}

/// A validated `ik` request.
struct Request {
    frame: Frame,
    json: bool,
    /// The goal as given, of the frame, in base.
    goal: Pose,
    /// The value of q₆ at a wrist singularity (`--q6`).
    q6_preferred: f64,
}

/// The answer of `ik`.
#[derive(Serialize)]
struct Report {
    frame: &'static str,
    solutions: Vec<SolutionReport>,
    /// Why there is no solution; only present when there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    unreachable: Option<String>,
    /// The branches whose refinement on a calibrated chain reached no solution of their own
    /// ("shoulder left, elbow up, wrist up"); only present when there are some.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    unconverged: Vec<String>,
}

/// One solution with its branch labels.
#[derive(Serialize)]
struct SolutionReport {
    q: [f64; 6],
    shoulder: &'static str,
    elbow: &'static str,
    wrist: &'static str,
}

impl IkArgs {
    /// Checks the arguments and turns the goal into a tool0 pose.
    fn validate(&self) -> Result<Request, Failure> {
        let goal = match (&self.pose_ur, &self.pose, &self.xyz, &self.rpy) {
            (Some(text), ..) => parse::ur_pose(text, "--pose-ur").unwrap_or_else(|| {
                Err(Failure::Input(
                    "--pose-ur: expected p[x, y, z, rx, ry, rz]".into(),
                ))
            })?,
            (None, Some(pose), _, _) => {
                let entries = parse::list::<16>(pose, "--pose")?;
                se3::pose_from_matrix(&Matrix4::from_row_slice(&entries), "--pose")?
            }
            (None, None, Some(xyz), Some(rpy)) => {
                let [x, y, z] = parse::finite_list::<3>(xyz, "--xyz")?;
                let [roll, pitch, yaw] = parse::finite_list::<3>(rpy, "--rpy")?;
                let rotation = Rotation3::from_euler_angles(
                    roll.to_radians(),
                    pitch.to_radians(),
                    yaw.to_radians(),
                );
                Pose::from_parts(Translation3::new(x, y, z), rotation)
            }
            // clap enforces the goal group and the --xyz/--rpy pairing.
            _ => {
                return Err(Failure::Input(
                    "give the goal as --pose or as --xyz with --rpy".into(),
                ));
            }
        };
        let q6_preferred = parse::finite(&self.q6, "--q6")?;
        Ok(Request {
            frame: self.frame,
            json: self.json,
            goal,
            q6_preferred,
        })
    }
}

/// Validates, solves and prints.
pub fn run(args: &IkArgs, out: &mut impl Write) -> Result<Outcome, Failure> {
    let request = args.validate()?;
    let robot = args.robot.robot()?;
    let tool0_goal = match request.frame {
        Frame::Gripper => robot.tool0_goal(&request.goal),
        // --frame offers only Frame::TIPS.
        _ => request.goal,
    };
    let solutions = robot.ik(&tool0_goal, request.q6_preferred)?;
    let report = report(request.frame, &solutions);
    if request.json {
        serde_json::to_writer(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        write_human(&report, &solutions, out)?;
        let p = se3::to_ur_pose(&request.goal).map(|x| format!("{x:.6}"));
        writeln!(out, "goal as the pendant shows it:  p[{}]", p.join(", "))?;
    }
    Ok(if solutions.is_empty() {
        Outcome::NoSolution
    } else {
        Outcome::Done
    })
}

/// The report of a set of solutions.
fn report(frame: Frame, solutions: &IkSolutions) -> Report {
    let unreachable = solutions.is_empty().then(|| reason(solutions));
    Report {
        frame: frame.name(),
        solutions: solutions
            .iter()
            .map(|s| SolutionReport {
                q: std::array::from_fn(|i| s.q[i]),
                shoulder: s.branch.shoulder.as_str(),
                elbow: s.branch.elbow.as_str(),
                wrist: s.branch.wrist.as_str(),
            })
            .collect(),
        unreachable,
        unconverged: solutions.unconverged().map(|b| b.to_string()).collect(),
    }
}

/// Why branches are missing, as text.
fn reason(solutions: &IkSolutions) -> String {
    match solutions.unreachable() {
        Some(why) => why.to_string(),
        None => "no branch of the inverse kinematics reaches the pose".to_owned(),
    }
}

/// The human-readable form of a report.
fn write_human(
    report: &Report,
    solutions: &IkSolutions,
    out: &mut impl Write,
) -> std::io::Result<()> {
    if report.solutions.is_empty() {
        return writeln!(out, "no solution: {}", reason(solutions));
    }
    let count = report.solutions.len();
    let noun = if count == 1 { "solution" } else { "solutions" };
    writeln!(out, "{count} {noun} for {} (q1 … q6, rad):", report.frame)?;
    for (i, s) in report.solutions.iter().enumerate() {
        let labels = format!(
            "shoulder {:<5}  elbow {:<4}  wrist {:<4}",
            s.shoulder, s.elbow, s.wrist
        );
        let q = s.q.map(|x| format!("{x:>10.6}")).join(" ");
        writeln!(out, "  {}  {labels}  {q}", i + 1)?;
    }
    if let Some(why) = solutions.unreachable() {
        writeln!(out, "other branches are missing: {why}")?;
    }
    for branch in &report.unconverged {
        writeln!(
            out,
            "no solution of its own on the calibrated chain: {branch}"
        )?;
    }
    Ok(())
}
