//! `ur5 move-place`: the move-and-place task, from home down to the start, over to the target
//! and home again, driven by one of the controllers; prints the run's segments and the errors at
//! the two goals.

use std::io::{self, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde::Serialize;
use ur5_core::control::{Method, Preset};
use ur5_core::nalgebra::{Rotation3, Translation3};
use ur5_core::task::{
    FreeMotion, GoalError, HomeRule, MovePlace, MovePlaceRun, MovePlaceSummary, Plan, SEGMENTS,
    SegmentReport, TaskStep, gripper_down,
};
use ur5_core::{Choice, Pose, Robot};
use ur5_files::{Replay, RunLog, write_mcap, write_plot};

use crate::choice::choice;
use crate::control_args::SettingsArgs;
use crate::{Failure, Outcome, parse};

/// Arguments of `ur5 move-place`.
#[derive(Debug, Args)]
#[command(after_help = "\
Exit codes: 0 every segment converged, 1 a segment aborted or spent its step budget (stderr names it;
the report is still printed), 2 bad input (including a goal that cannot be planned: out of reach,
below the floor margin, no safe home; found before any motion, nothing is printed).

Examples:
  ur5 move-place
  ur5 move-place --method rr --preset course --json
  ur5 move-place --start 0.35,-0.3,0.1 --target -0.3,-0.45,0.05,180,0,45 --quiet")]
pub struct MovePlaceArgs {
    /// The robot.
    #[command(flatten)]
    robot: crate::robot_args::RobotArgs,
    /// How the arm is driven: analytic IK (joint moves and IK along the vertical lines),
    /// resolved rate, transpose Jacobian or damped least squares.
    #[arg(long, default_value_t = Method::TransposeJacobian, value_parser = choice::<Method>())]
    method: Method,
    /// The gripper's pose at the start, in base: X,Y,Z in metres (pointing straight down),
    /// X,Y,Z,ROLL,PITCH,YAW with the angles in degrees, R = Rz(yaw)·Ry(pitch)·Rx(roll), or as the
    /// teach pendant shows a pose, 'p[x, y, z, rx, ry, rz]' (metres, rotation vector in radians).
    /// Default 0.30,-0.45,0.05 on the UR5; on another model x and y scaled by its reach over the
    /// UR5's (`ur5 robots` lists that scale).
    #[arg(
        long,
        value_name = "X,Y,Z[,ROLL,PITCH,YAW]",
        allow_hyphen_values = true
    )]
    start: Option<String>,
    /// The gripper's pose at the target, as --start. Default -0.30,-0.45,0.05 on the UR5, scaled
    /// as --start on another model.
    #[arg(
        long,
        value_name = "X,Y,Z[,ROLL,PITCH,YAW]",
        allow_hyphen_values = true
    )]
    target: Option<String>,
    /// Height of the above-poses over the goals, along base z (m).
    #[arg(
        long,
        value_name = "M",
        default_value = "0.10",
        allow_hyphen_values = true
    )]
    approach_height: String,
    /// How home is chosen: the course project's average of the above-pose configurations
    /// lifted by joints 2 and 3, an upright posture facing the goals, or the safest of five
    /// candidates.
    #[arg(long, default_value_t = HomeRule::Average, value_parser = choice::<HomeRule>())]
    home: HomeRule,
    /// How rr, tj and dls move between configurations: along the joint move's tool path (the
    /// arm keeps its branch and the joint move's clearances), or straight for the next pose as
    /// the course project did (which may run into singularities).
    #[arg(long, default_value_t = FreeMotion::JointPath, value_parser = choice::<FreeMotion>())]
    free_motion: FreeMotion,
    /// The controller settings.
    #[command(flatten)]
    settings: SettingsArgs,
    /// Print one JSON object {method, converged, segments: [{name, steps, sim_time, outcome}],
    /// errors: {start, target: {d_so3, d_r3} or null}, max_vertical_deviation,
    /// min_manipulability, steps, sim_time, compute_time}.
    #[arg(long)]
    json: bool,
    /// Print only the error table.
    #[arg(long, conflicts_with = "json")]
    quiet: bool,
    /// Where to write the run's MCAP log for Foxglove or Lichtblick (written whole or not at
    /// all). Default: move-place-<METHOD>.mcap in the current directory.
    #[arg(long, value_name = "FILE.mcap")]
    out: Option<PathBuf>,
    /// Also draw the run as a PNG image (1600 × 900, written whole or not at all): a 3D view of
    /// the arm at home, above the start, at the start, above the target, at the target and home
    /// again, with the gripper path and the goal frames; beside it the position and rotation
    /// errors against simulated time, one colour per segment. No plot by default.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    export: crate::export_args::ExportArgs,
}

/// A validated `move-place` request.
struct Request {
    task: MovePlace,
    preset: Preset,
    json: bool,
    quiet: bool,
}

/// A gripper goal from `--start` or `--target`: X,Y,Z (pointing down), X,Y,Z,ROLL,PITCH,YAW
/// (degrees) or the pendant's p[x, y, z, rx, ry, rz].
fn gripper_goal(text: &str, what: &str) -> Result<Pose, Failure> {
    if let Some(pose) = parse::ur_pose(text, what) {
        return pose;
    }
    let v = parse::finite_list_of(text, what, &[3, 6])?;
    Ok(match v[..] {
        [x, y, z] => gripper_down(x, y, z, 0.0),
        [x, y, z, roll, pitch, yaw] => Pose::from_parts(
            Translation3::new(x, y, z),
            Rotation3::from_euler_angles(roll.to_radians(), pitch.to_radians(), yaw.to_radians()),
        ),
        _ => return Err(Failure::Input(format!("{what}: expected 3 or 6 numbers"))),
    })
}

impl MovePlaceArgs {
    /// Checks the arguments and builds the task (not yet planned).
    fn validate(&self, robot: &Robot) -> Result<Request, Failure> {
        let method = self.method;
        let settings = self.settings.settings(method)?;
        let defaults = MovePlace::for_robot(robot, method);
        let goal = |text: &Option<String>, what: &str, default: Pose| match text {
            Some(text) => gripper_goal(text, what),
            None => Ok(default),
        };
        let task = MovePlace {
            start: goal(&self.start, "--start", defaults.start)?,
            target: goal(&self.target, "--target", defaults.target)?,
            approach_height: parse::positive(&self.approach_height, "--approach-height")?,
            home: self.home,
            free_motion: self.free_motion,
            line_speed: MovePlace::default_line_speed(method, &settings.safety),
            settings,
            ..defaults
        };
        Ok(Request {
            task,
            preset: self.settings.preset,
            json: self.json,
            quiet: self.quiet,
        })
    }
}

/// The answer of `move-place` in JSON: the core's summary and the compute time.
#[derive(Serialize)]
struct Report {
    method: String,
    converged: bool,
    segments: Vec<SegmentLine>,
    errors: GoalErrors,
    /// Largest horizontal distance from the vertical line over the vertical segments run (m).
    max_vertical_deviation: Option<f64>,
    /// Smallest manipulability measure over the run.
    min_manipulability: Option<f64>,
    steps: usize,
    sim_time: f64,
    compute_time: f64,
}

/// One segment that was run.
#[derive(Serialize)]
struct SegmentLine {
    name: &'static str,
    steps: usize,
    sim_time: f64,
    outcome: String,
}

/// The gripper errors at the ends of the goal segments.
#[derive(Serialize)]
struct GoalErrors {
    start: Option<GoalErrorJson>,
    target: Option<GoalErrorJson>,
}

/// d_SO(3) and d_R3 of the gripper to its goal.
#[derive(Serialize)]
struct GoalErrorJson {
    d_so3: f64,
    d_r3: f64,
}

impl From<GoalError> for GoalErrorJson {
    fn from(e: GoalError) -> Self {
        Self {
            d_so3: e.d_so3,
            d_r3: e.d_r3,
        }
    }
}

impl Report {
    /// The JSON form of `summary`.
    fn new(summary: &MovePlaceSummary, compute_time: f64) -> Self {
        Self {
            method: summary.method.to_string(),
            converged: summary.converged,
            segments: summary
                .segments
                .iter()
                .map(|e| SegmentLine {
                    name: SEGMENTS[e.segment],
                    steps: e.finish.steps,
                    sim_time: e.sim_time,
                    outcome: e.finish.outcome.to_string(),
                })
                .collect(),
            errors: GoalErrors {
                start: summary.errors.start.map(Into::into),
                target: summary.errors.target.map(Into::into),
            },
            max_vertical_deviation: summary.max_vertical_deviation,
            min_manipulability: summary.min_manipulability,
            steps: summary.steps,
            sim_time: summary.sim_time,
            compute_time,
        }
    }
}

/// Segment names on standard error as the segments start, overwriting one line, when standard
/// error is a terminal.
struct Progress {
    on: bool,
}

impl Progress {
    fn new(on: bool) -> Self {
        Self {
            on: on && io::stderr().is_terminal(),
        }
    }

    fn segment(&self, segment: usize) {
        if self.on {
            let _ = write!(
                io::stderr().lock(),
                "\r\x1b[2K[{}/{}] {}",
                segment + 1,
                SEGMENTS.len(),
                SEGMENTS[segment]
            );
        }
    }

    fn clear(&self) {
        if self.on {
            let _ = write!(io::stderr().lock(), "\r\x1b[2K");
        }
    }
}

/// Runs the task to its end, announcing each segment as it starts.
fn drive(run: &mut MovePlaceRun, progress: &Progress) -> Vec<TaskStep> {
    let mut current = None;
    let mut steps = Vec::new();
    for step in run.by_ref() {
        if current != Some(step.segment) {
            current = Some(step.segment);
            progress.segment(step.segment);
        }
        steps.push(step);
    }
    progress.clear();
    steps
}

/// An output file of `flag`: its directory must exist and it must not be a directory, so that
/// a bad path is refused before any motion.
pub(crate) fn checked_path(path: PathBuf, flag: &str) -> Result<PathBuf, Failure> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if path.file_name().is_none() || !dir.is_dir() {
        return Err(Failure::Input(format!(
            "{flag}: {} is not a file in an existing directory",
            path.display()
        )));
    }
    if path.is_dir() {
        return Err(Failure::Input(format!(
            "{flag}: {} is a directory",
            path.display()
        )));
    }
    Ok(path)
}

/// The log path (`--out`) and the figure's (`--plot`), checked before any motion: each a file in
/// an existing directory, and not one file under two names (links followed), which would leave
/// only the figure.
pub(crate) fn output_paths(
    out: PathBuf,
    plot: Option<&PathBuf>,
) -> Result<(PathBuf, Option<PathBuf>), Failure> {
    let out = checked_path(out, "--out")?;
    let Some(plot) = plot else {
        return Ok((out, None));
    };
    let plot = checked_path(plot.clone(), "--plot")?;
    distinct_outputs(&[("--out", "the log", &out), ("--plot", "the figure", &plot)])?;
    Ok((out, Some(plot)))
}

/// Refuses two of the output files (flag, what it is, path) that are one file under two names
/// (links followed), which would leave only the last one written, naming the later one.
pub(crate) fn distinct_outputs(outputs: &[(&str, &str, &Path)]) -> Result<(), Failure> {
    for (k, (flag, what, path)) in outputs.iter().enumerate() {
        for (earlier_flag, _, earlier) in &outputs[..k] {
            let same = ur5_files::same_file(path, earlier)
                .map_err(|e| Failure::Input(format!("{flag} {}: {e}", path.display())))?;
            if same {
                return Err(Failure::Input(format!(
                    "{flag} {}: the same file as {earlier_flag} {}; give {what} another name",
                    path.display(),
                    earlier.display()
                )));
            }
        }
    }
    Ok(())
}

/// Writes the log to `path`, then the plot if asked, before anything is printed: if either
/// fails, stdout stays empty (a plot that fails leaves the log written).
fn write_files(
    log: &RunLog,
    steps: &[TaskStep],
    reports: &[SegmentReport],
    path: &Path,
    plot_path: Option<&Path>,
) -> Result<(), Failure> {
    write_mcap(path, &log.view(reports), steps)
        .map_err(|e| Failure::Input(format!("--out {}: {e}", path.display())))?;
    if let Some(plot_path) = plot_path {
        write_plot(plot_path, log, steps, reports)
            .map_err(|e| Failure::Input(format!("--plot {}: {e}", plot_path.display())))?;
    }
    Ok(())
}

/// Validates, plans, runs and prints.
pub fn run(args: &MovePlaceArgs, out: &mut impl Write) -> Result<Outcome, Failure> {
    let robot = args.robot.robot()?;
    let request = args.validate(&robot)?;
    let log_name = format!("move-place-{}.mcap", args.method);
    let (path, plot_path) = output_paths(
        args.out.clone().unwrap_or_else(|| log_name.into()),
        args.plot.as_ref(),
    )?;
    let mut written = vec![("--out", "the log", path.as_path())];
    written.extend(plot_path.as_deref().map(|p| ("--plot", "the figure", p)));
    let exports = args.export.validate(&request.task.settings, &written)?;
    let clock = Instant::now();
    // Planning refuses unreachable and unsafe goals before any motion.
    let mut run = request.task.run(&robot)?;
    let plan = *run.plan();
    let steps = drive(&mut run, &Progress::new(!request.quiet));
    let compute_time = clock.elapsed().as_secs_f64();
    let log = RunLog {
        robot: &robot,
        task: &request.task,
        plan: &plan,
        method: request.task.method.name(),
    };
    write_files(&log, &steps, run.reports(), &path, plot_path.as_deref())?;
    let summary = run.summary();
    exports.write(&Replay {
        robot: &robot,
        task: "move-place",
        method: request.task.method,
        settings: &request.task.settings,
        start: plan.home,
        steps: &steps,
        converged: summary.converged,
    })?;
    if request.json {
        serde_json::to_writer(&mut *out, &Report::new(&summary, compute_time))?;
        writeln!(out)?;
    } else if request.quiet {
        write!(out, "{}", summary.errors)?;
    } else {
        write_human(&request, &plan, &summary, compute_time, out)?;
        writeln!(
            out,
            "log: {} (open it in Foxglove or Lichtblick)",
            path.display()
        )?;
        if let Some(plot_path) = &plot_path {
            writeln!(out, "plot: {}", plot_path.display())?;
        }
    }
    Ok(match summary.stopped {
        None => Outcome::Done,
        Some(message) => Outcome::Stopped(message),
    })
}

/// `x` with `decimals` decimals, without the sign of a value that rounds to zero.
fn fixed(x: f64, decimals: usize) -> String {
    let text = format!("{x:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_owned(),
        _ => text,
    }
}

/// A gripper pose as position and roll, pitch, yaw.
fn pose_text(pose: &Pose) -> String {
    let p = pose.translation.vector;
    let (roll, pitch, yaw) = pose.rotation.euler_angles();
    format!(
        "x = {}  y = {}  z = {} m,  roll = {}  pitch = {}  yaw = {} deg",
        fixed(p.x, 4),
        fixed(p.y, 4),
        fixed(p.z, 4),
        fixed(roll.to_degrees(), 2),
        fixed(pitch.to_degrees(), 2),
        fixed(yaw.to_degrees(), 2)
    )
}

/// The human-readable form of a run.
fn write_human(
    request: &Request,
    plan: &Plan,
    summary: &MovePlaceSummary,
    compute_time: f64,
    out: &mut impl Write,
) -> io::Result<()> {
    let task = &request.task;
    let s = &task.settings;
    writeln!(
        out,
        "move-place with {}, {} preset: K = {} /s, dt = {} s, tolerances {} m and {}°, max joint speed {} rad/s, {}",
        summary.method,
        request.preset,
        s.gain,
        s.dt,
        s.position_tolerance,
        s.rotation_tolerance.to_degrees(),
        s.safety.max_joint_speed,
        crate::control_args::limits_text(&s.safety)
    )?;
    let [_, start, _, _, target, _, _] = plan.gripper_goals;
    writeln!(out, "start:   gripper at {}", pose_text(&start))?;
    writeln!(out, "target:  gripper at {}", pose_text(&target))?;
    writeln!(out, "approach height: {} m", task.approach_height)?;
    let home = plan
        .home
        .iter()
        .map(|x| format!("{x:.6}"))
        .collect::<Vec<_>>();
    writeln!(out, "home (rad):  {}", home.join(" "))?;
    writeln!(out)?;
    writeln!(out, "segments:")?;
    write!(out, "{}", summary.segment_table())?;
    writeln!(out)?;
    write!(out, "{}", summary.errors)?;
    writeln!(out)?;
    let or_none = |x: Option<f64>, unit: &str| match x {
        Some(x) => format!("{x:.4e}{unit}"),
        None => "none".to_owned(),
    };
    writeln!(
        out,
        "max vertical deviation:  {}",
        or_none(summary.max_vertical_deviation, " m")
    )?;
    writeln!(
        out,
        "min manipulability:      {}",
        or_none(summary.min_manipulability, "")
    )?;
    writeln!(
        out,
        "total: {} steps, {:.3} s simulated, {:.1} ms compute",
        summary.steps,
        summary.sim_time,
        compute_time * 1e3
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_negative_zero() {
        assert_eq!(fixed(-1e-17, 2), "0.00");
        assert_eq!(fixed(-0.004, 2), "0.00");
        assert_eq!(fixed(-0.005_1, 2), "-0.01");
        assert_eq!(fixed(-0.3, 4), "-0.3000");
    }

    #[test]
    fn goals_of_three_and_six_numbers() {
        let down = gripper_goal("0.3, -0.45,0.05", "--start").ok();
        assert_eq!(down, Some(gripper_down(0.3, -0.45, 0.05, 0.0)));
        let rpy = gripper_goal("0.3,-0.45,0.05,180,0,0", "--start").ok();
        let (Some(down), Some(rpy)) = (down, rpy) else {
            panic!("both goals parse");
        };
        assert!((down.to_homogeneous() - rpy.to_homogeneous()).amax() < 1e-12);
    }
}
