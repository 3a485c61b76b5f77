//! `ur5 move-place`: the move-and-place task, from home down to the start, over to the target
//! and home again, driven by one of the controllers; prints the run's segments and the errors at
//! the two goals.

use std::io::{self, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde::Serialize;
use ur5_core::control::Outcome as ControlOutcome;
use ur5_core::nalgebra::{Rotation3, Translation3};
use ur5_core::task::{
    GOAL_SEGMENTS, MovePlace, MovePlaceRun, Plan, SEGMENTS, SegmentReport, TaskMethod, TaskStep,
    gripper_down,
};
use ur5_core::{Pose, Robot};
use ur5_files::{RunLog, write_mcap, write_plot};

use crate::control_args::{FreeMotionArg, HomeArg, MethodArg, PresetArg, SettingsArgs};
use crate::{Failure, Outcome, parse};

/// Arguments of `ur5 move-place`.
#[derive(Debug, Args)]
#[command(after_help = "\
Exit codes: 0 every segment converged, 1 a segment aborted or ran out of steps (stderr names it;
the report is still printed), 2 bad input (including a goal that cannot be planned: out of reach,
below the floor margin, no safe home; found before any motion, nothing is printed).

Examples:
  ur5 move-place
  ur5 move-place --method rr --preset reference --json
  ur5 move-place --start 0.35,-0.3,0.1 --target -0.3,-0.45,0.05,180,0,45 --quiet")]
pub struct MovePlaceArgs {
    /// How the arm is driven: analytic IK (joint moves and IK along the vertical lines),
    /// resolved rate, transpose Jacobian or damped least squares.
    #[arg(long, value_enum, default_value_t = MethodArg::Tj)]
    method: MethodArg,
    /// The gripper's pose at the start, in base: X,Y,Z in metres (pointing straight down), or
    /// X,Y,Z,ROLL,PITCH,YAW with the angles in degrees, R = Rz(yaw)·Ry(pitch)·Rx(roll).
    #[arg(
        long,
        value_name = "X,Y,Z[,ROLL,PITCH,YAW]",
        default_value = "0.30,-0.45,0.05",
        allow_hyphen_values = true
    )]
    start: String,
    /// The gripper's pose at the target, as --start.
    #[arg(
        long,
        value_name = "X,Y,Z[,ROLL,PITCH,YAW]",
        default_value = "-0.30,-0.45,0.05",
        allow_hyphen_values = true
    )]
    target: String,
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
    #[arg(long, value_enum, default_value_t = HomeArg::Average)]
    home: HomeArg,
    /// How rr, tj and dls move between configurations: along the joint move's tool path (the
    /// arm keeps its branch and the joint move's clearances), or straight for the next pose as
    /// the course project did (which may run into singularities).
    #[arg(long, value_enum, default_value_t = FreeMotionArg::JointPath)]
    free_motion: FreeMotionArg,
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
}

/// A validated `move-place` request.
struct Request {
    task: MovePlace,
    preset: PresetArg,
    json: bool,
    quiet: bool,
}

/// A gripper goal from `--start` or `--target`.
fn gripper_goal(text: &str, what: &str) -> Result<Pose, Failure> {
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
    fn validate(&self) -> Result<Request, Failure> {
        let method = self.method.task_method();
        let settings = self.settings.settings(method)?;
        let task = MovePlace {
            start: gripper_goal(&self.start, "--start")?,
            target: gripper_goal(&self.target, "--target")?,
            approach_height: parse::positive(&self.approach_height, "--approach-height")?,
            home: self.home.rule(),
            free_motion: self.free_motion.motion(),
            settings,
            ..MovePlace::new(method)
        };
        Ok(Request {
            task,
            preset: self.settings.preset,
            json: self.json,
            quiet: self.quiet,
        })
    }
}

/// The answer of `move-place` (also its JSON form).
#[derive(Serialize)]
struct Report {
    method: &'static str,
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
    start: Option<GoalError>,
    target: Option<GoalError>,
}

/// d_SO(3) and d_R3 of the gripper to its goal.
#[derive(Serialize, Clone, Copy)]
struct GoalError {
    d_so3: f64,
    d_r3: f64,
}

/// An outcome as text: "converged", "step budget" or "aborted: " and the reason.
fn outcome_text(outcome: &ControlOutcome) -> String {
    match outcome {
        ControlOutcome::Converged => "converged".to_owned(),
        ControlOutcome::StepBudget => "step budget".to_owned(),
        ControlOutcome::Aborted { reason } => format!("aborted: {reason}"),
    }
}

/// The run's figures from its segment reports.
fn report(
    method: TaskMethod,
    converged: bool,
    reports: &[SegmentReport],
    compute_time: f64,
) -> Report {
    let error_at = |segment: usize| {
        reports
            .iter()
            .find(|r| r.segment == segment)
            .map(|r| GoalError {
                d_so3: r.gripper_error.0,
                d_r3: r.gripper_error.1,
            })
    };
    let max_vertical_deviation = reports
        .iter()
        .filter_map(|r| r.max_vertical_deviation)
        .reduce(f64::max);
    let min_manipulability = reports
        .iter()
        .map(|r| r.min_manipulability)
        .filter(|m| m.is_finite())
        .reduce(f64::min);
    Report {
        method: method.as_str(),
        converged,
        segments: reports
            .iter()
            .map(|r| SegmentLine {
                name: SEGMENTS[r.segment],
                steps: r.finish.steps,
                sim_time: r.sim_time,
                outcome: outcome_text(&r.finish.outcome),
            })
            .collect(),
        errors: GoalErrors {
            start: error_at(GOAL_SEGMENTS[0]),
            target: error_at(GOAL_SEGMENTS[1]),
        },
        max_vertical_deviation,
        min_manipulability,
        steps: reports.iter().map(|r| r.finish.steps).sum(),
        sim_time: reports.iter().map(|r| r.sim_time).sum(),
        compute_time,
    }
}

/// Why the run did not finish, in one line naming the segment; `None` if it converged.
fn stop_message(
    reports: &[SegmentReport],
    converged: bool,
    start_error: Option<&(usize, ur5_core::Error)>,
) -> Option<String> {
    if converged {
        return None;
    }
    let name = |segment: usize| {
        format!(
            "segment {} of {} ({})",
            segment + 1,
            SEGMENTS.len(),
            SEGMENTS[segment]
        )
    };
    Some(
        match reports
            .iter()
            .find(|r| r.finish.outcome != ControlOutcome::Converged)
        {
            Some(r) => match r.finish.outcome {
                ControlOutcome::Aborted { reason } => {
                    format!("{} aborted: {reason}", name(r.segment))
                }
                _ => format!(
                    "{} ran out of steps after {} steps",
                    name(r.segment),
                    r.finish.steps
                ),
            },
            // Every segment run converged, but the next one could not be started.
            None => match start_error {
                Some((segment, e)) => format!("{} could not be started: {e}", name(*segment)),
                None => format!(
                    "{} could not be started",
                    name(reports.len().min(SEGMENTS.len() - 1))
                ),
            },
        },
    )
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

/// The log file: `--out`, or `move-place-<method>.mcap`.
fn log_path(args: &MovePlaceArgs) -> Result<PathBuf, Failure> {
    let path = args.out.clone().unwrap_or_else(|| {
        format!("move-place-{}.mcap", args.method.task_method().as_str()).into()
    });
    checked_path(path, "--out")
}

/// An output file of `flag`: its directory must exist, so that a bad path is refused before any
/// motion.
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
    Ok(path)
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
    let request = args.validate()?;
    let path = log_path(args)?;
    let plot_path = args
        .plot
        .clone()
        .map(|p| checked_path(p, "--plot"))
        .transpose()?;
    let robot = Robot::ur5();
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
        method: request.task.method.as_str(),
    };
    write_files(&log, &steps, run.reports(), &path, plot_path.as_deref())?;
    let converged = run.converged();
    let report = report(request.task.method, converged, run.reports(), compute_time);
    if request.json {
        serde_json::to_writer(&mut *out, &report)?;
        writeln!(out)?;
    } else if request.quiet {
        write_errors(&report.errors, out)?;
    } else {
        write_human(&request, &plan, &report, out)?;
        writeln!(
            out,
            "log: {} (open it in Foxglove or Lichtblick)",
            path.display()
        )?;
        if let Some(plot_path) = &plot_path {
            writeln!(out, "plot: {}", plot_path.display())?;
        }
    }
    Ok(
        match stop_message(run.reports(), converged, run.start_error()) {
            None => Outcome::Done,
            Some(message) => Outcome::Stopped(message),
        },
    )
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
    report: &Report,
    out: &mut impl Write,
) -> io::Result<()> {
    let task = &request.task;
    let s = &task.settings;
    writeln!(
        out,
        "move-place with {}, {} preset: K = {} /s, dt = {} s, tolerances {} m and {}°, max joint speed {} rad/s",
        report.method,
        request.preset.as_str(),
        s.gain,
        s.dt,
        s.position_tolerance,
        s.rotation_tolerance.to_degrees(),
        s.safety.max_joint_speed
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
    for (i, name) in SEGMENTS.iter().enumerate() {
        match report.segments.get(i) {
            Some(line) => writeln!(
                out,
                "  {}  {name:<27}  {:>6} steps  {:>8.3} s  {}",
                i + 1,
                line.steps,
                line.sim_time,
                line.outcome
            )?,
            None => writeln!(out, "  {}  {name:<27}  not run", i + 1)?,
        }
    }
    writeln!(out)?;
    write_errors(&report.errors, out)?;
    writeln!(out)?;
    let or_none = |x: Option<f64>, unit: &str| match x {
        Some(x) => format!("{x:.4e}{unit}"),
        None => "none".to_owned(),
    };
    writeln!(
        out,
        "max vertical deviation:  {}",
        or_none(report.max_vertical_deviation, " m")
    )?;
    writeln!(
        out,
        "min manipulability:      {}",
        or_none(report.min_manipulability, "")
    )?;
    writeln!(
        out,
        "total: {} steps, {:.3} s simulated, {:.1} ms compute",
        report.steps,
        report.sim_time,
        report.compute_time * 1e3
    )
}

/// The error table of the course project: the gripper errors at the start (gst_1) and at the
/// target (gst_2).
fn write_errors(errors: &GoalErrors, out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "            d_SO(3)      d_R3 (m)")?;
    for (label, error, goal) in [
        ("gst_1", errors.start, "(start)"),
        ("gst_2", errors.target, "(target)"),
    ] {
        match error {
            Some(e) => {
                let (rot, pos) = (format!("{:.4e}", e.d_so3), format!("{:.4e}", e.d_r3));
                writeln!(out, "  {label}     {rot:<13}{pos:<13}{goal}")?;
            }
            None => writeln!(out, "  {label}     {:<13}{:<13}{goal}", "-", "-")?,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_table_has_the_course_layout() {
        let errors = GoalErrors {
            start: Some(GoalError {
                d_so3: 1.2345e-4,
                d_r3: 9.87e-5,
            }),
            target: None,
        };
        let mut out = Vec::new();
        write_errors(&errors, &mut out).ok();
        assert_eq!(
            String::from_utf8(out).unwrap_or_default(),
            "            d_SO(3)      d_R3 (m)\n  \
             gst_1     1.2345e-4    9.8700e-5    (start)\n  \
             gst_2     -            -            (target)\n"
        );
    }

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
