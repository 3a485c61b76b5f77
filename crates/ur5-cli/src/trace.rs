//! `ur5 trace`: the gripper tip draws an outline (the built-in Christmas tree or a CSV file)
//! with a fixed orientation; prints how far it strayed from the outline, after writing the run's
//! MCAP log (and its figure, if asked).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};
use serde::Serialize;
use ur5_core::control::{Method, Reference};
use ur5_core::nalgebra::Vector3;
use ur5_core::task::{
    MAX_OUTLINE_BYTES, Outline, Plane, TaskStep, Trace, TraceReport, trajectory_from_csv_str, tree,
};
use ur5_core::{Choice, Robot};
use ur5_files::{Replay, TraceLog, write_mcap, write_trace_plot};

use crate::choice::choice;
use crate::control_args::SettingsArgs;
use crate::move_place::output_paths;
use crate::{Failure, Outcome, parse};

/// Arguments of `ur5 trace`.
#[derive(Debug, Args)]
#[command(after_help = "\
A CSV outline has one point per line: x,y in the drawing plane (metres, placed by --plane,
--origin and --scale) or x,y,z in the base frame; `#` starts a comment. A CSV reference
(--reference) has one timed tool pose per line, t,x,y,z,rx,ry,rz: seconds from the start, then
the pose in base as the teach pendant shows it (metres, a rotation vector in radians; the
pendant's `t, p[x, y, z, rx, ry, rz]` reads the same). The tool follows it in time, approached
and left along the pen axes of its first and last poses.

Exit codes: 0 every segment converged, 1 a segment aborted or spent its step budget (stderr names it;
the report is still printed), 2 bad input (a malformed CSV line, fewer than two points, an
outline partly out of reach, below the floor or across a singularity, a reference that ik would
command past the acceleration or jerk limit: found before any motion, nothing is printed and no
file is written).

Examples:
  ur5 trace
  ur5 trace --method ik --json --out tree.mcap --plot tree.png
  ur5 trace --path heart.csv --closed --origin 0.1,-0.4,0.2 --scale 0.5
  ur5 trace --reference weld.csv --robot ur5e --tool 0,0,0.15,0,0,0")]
pub struct TraceArgs {
    /// The robot.
    #[command(flatten)]
    robot: crate::robot_args::RobotArgs,
    /// A built-in outline: the Christmas tree (25 corners, 0.305 m tall, closed).
    #[arg(long, value_enum, conflicts_with = "path")]
    shape: Option<ShapeArg>,
    /// An outline from a CSV file instead of --shape.
    #[arg(long, value_name = "FILE.csv")]
    path: Option<PathBuf>,
    /// Join the last point of a CSV outline back to the first (the tree is always closed).
    #[arg(long)]
    closed: bool,
    /// A reference of your own from a CSV file, timed tool poses (see below), instead of an
    /// outline: its times set the speed, its poses the orientation.
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["shape", "path", "closed", "plane", "origin", "scale", "speed"])]
    reference: Option<PathBuf>,
    /// The drawing plane of a 2D outline: xz and yz are vertical (drawing y is up), xy is the
    /// table. The gripper points into the plane, away from the base.
    #[arg(long, default_value_t = Plane::Xz, value_parser = choice::<Plane>())]
    plane: Plane,
    /// Where the drawing's (0, 0) goes, in base (m). Default 0,-0.45,0.15 on the UR5; on another
    /// model x and y scaled by its reach over the UR5's (`ur5 robots` lists that scale).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    origin: Option<String>,
    /// Drawing units to metres. Default 1 on the UR5, the model's scale on another.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    scale: Option<String>,
    /// How the arm is driven: analytic IK at every sample, resolved rate, damped least squares
    /// or transpose Jacobian.
    #[arg(long, default_value_t = Method::ResolvedRate, value_parser = choice::<Method>())]
    method: Method,
    /// Tool speed along the outline (m/s). Default 0.05, 0.005 for tj (which lags a moving
    /// reference).
    #[arg(long, value_name = "M_PER_S", allow_hyphen_values = true)]
    speed: Option<String>,
    /// The controller settings.
    #[command(flatten)]
    settings: SettingsArgs,
    /// Print one JSON object {method, converged, points, steps, sim_time, max_deviation,
    /// rms_deviation, max_rot_error} (metres, seconds, radians).
    #[arg(long)]
    json: bool,
    /// Where to write the run's MCAP log for Foxglove or Lichtblick, with the desired outline
    /// and the traced path in /scene/path (written whole or not at all). Default:
    /// trace-<METHOD>.mcap in the current directory.
    #[arg(long, value_name = "FILE.mcap")]
    out: Option<PathBuf>,
    /// Also draw the run as a PNG image (1600 × 900, written whole or not at all): the desired
    /// outline and the gripper tip's path in the drawing plane (mm), beside a 3D view of the arm
    /// at home, at the first point, mid-outline and at the last point. No plot by default.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    export: crate::export_args::ExportArgs,
}

/// The built-in outlines (`--shape`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ShapeArg {
    /// The Christmas tree.
    Tree,
}

impl TraceArgs {
    /// Reads the outline and builds the task (not yet planned).
    fn validate(&self, robot: &Robot) -> Result<(Trace, String), Failure> {
        let method = self.method;
        if let Some(path) = &self.reference {
            let text = read_outline_text(path).map_err(|e| {
                Failure::Input(format!(
                    "--reference {}: cannot read it: {e}",
                    path.display()
                ))
            })?;
            let bad =
                |e: ur5_core::Error| Failure::Input(format!("--reference {}: {e}", path.display()));
            let reference = trajectory_from_csv_str(&text).map_err(bad)?;
            let trace = Trace {
                settings: self.settings.settings(method)?,
                ..Trace::following(reference, method).map_err(bad)?
            };
            return Ok((trace, path.display().to_string()));
        }
        let (outline, closed, name) = match &self.path {
            Some(path) => {
                let text = read_outline_text(path).map_err(|e| {
                    Failure::Input(format!("--path {}: cannot read it: {e}", path.display()))
                })?;
                let outline = Outline::from_csv_str(&text)
                    .map_err(|e| Failure::Input(format!("--path {}: {e}", path.display())))?;
                (outline, self.closed, path.display().to_string())
            }
            None => (tree(), true, "tree".to_owned()),
        };
        // Planned only when a default is needed (it tries the tree's placements).
        let defaults = std::cell::LazyCell::new(|| Trace::tree_for(robot, method));
        let origin = match &self.origin {
            Some(text) => Vector3::from(parse::finite_list::<3>(text, "--origin")?),
            None => defaults.origin,
        };
        let scale = match &self.scale {
            Some(text) => parse::positive(text, "--scale")?,
            None => defaults.scale,
        };
        let speed = match &self.speed {
            Some(text) => parse::positive(text, "--speed")?,
            None => Trace::default_speed(method),
        };
        let trace = Trace {
            plane: self.plane,
            origin,
            scale,
            speed,
            settings: self.settings.settings(method)?,
            ..Trace::new(outline, closed, method)
        };
        Ok((trace, name))
    }
}

/// The text of an outline file, reading at most one byte beyond [`MAX_OUTLINE_BYTES`] (so that
/// `/dev/zero` or a huge file is refused by the parser, not read until memory runs out).
fn read_outline_text(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(MAX_OUTLINE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)?;
    String::from_utf8(bytes)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()))
}

/// The answer of `trace` in JSON.
#[derive(Serialize)]
struct Figures {
    method: &'static str,
    converged: bool,
    points: usize,
    steps: usize,
    sim_time: f64,
    max_deviation: f64,
    rms_deviation: f64,
    max_rot_error: f64,
}

/// Writes the log to `path`, then the plot if asked, before anything is printed: if either
/// fails, stdout stays empty (a plot that fails leaves the log written).
fn write_files(
    log: &TraceLog,
    steps: &[TaskStep],
    report: &TraceReport,
    path: &Path,
    plot_path: Option<&Path>,
) -> Result<(), Failure> {
    write_mcap(path, &log.view(report), steps)
        .map_err(|e| Failure::Input(format!("--out {}: {e}", path.display())))?;
    if let Some(plot_path) = plot_path {
        write_trace_plot(plot_path, log, steps, report)
            .map_err(|e| Failure::Input(format!("--plot {}: {e}", plot_path.display())))?;
    }
    Ok(())
}

/// Validates, plans, runs, writes the files and prints.
pub fn run(args: &TraceArgs, out: &mut impl Write) -> Result<Outcome, Failure> {
    let robot = args.robot.robot()?;
    let (trace, name) = args.validate(&robot)?;
    let log_name = format!("trace-{}.mcap", trace.method);
    let (path, plot_path) = output_paths(
        args.out.clone().unwrap_or_else(|| log_name.into()),
        args.plot.as_ref(),
    )?;
    let mut written = vec![("--out", "the log", path.as_path())];
    written.extend(plot_path.as_deref().map(|p| ("--plot", "the figure", p)));
    let exports = args.export.validate(&trace.settings, &written)?;
    let clock = Instant::now();
    // Planning checks the whole outline before any motion.
    let mut run = trace.run(&robot)?;
    let steps: Vec<TaskStep> = run.by_ref().collect();
    let compute_time = clock.elapsed().as_secs_f64();
    let report = run.report();
    let log = TraceLog {
        robot: &robot,
        trace: &trace,
        plan: run.plan(),
        method: trace.method.name(),
    };
    write_files(&log, &steps, &report, &path, plot_path.as_deref())?;
    exports.write(&Replay {
        robot: &robot,
        task: "trace",
        method: trace.method,
        settings: &trace.settings,
        start: run.plan().home,
        steps: &steps,
        converged: report.converged,
    })?;
    let figures = Figures {
        method: trace.method.name(),
        converged: report.converged,
        points: trace.outline.len(),
        steps: report.steps,
        sim_time: report.sim_time,
        max_deviation: report.max_deviation,
        rms_deviation: report.rms_deviation,
        max_rot_error: report.max_rot_error,
    };
    if args.json {
        serde_json::to_writer(&mut *out, &figures)?;
        writeln!(out)?;
    } else {
        write_human(&trace, &name, &report, compute_time, out)?;
        writeln!(
            out,
            "log: {} (open it in Foxglove or Lichtblick)",
            path.display()
        )?;
        if let Some(plot_path) = &plot_path {
            writeln!(out, "plot: {}", plot_path.display())?;
        }
    }
    Ok(match report.stopped {
        None => Outcome::Done,
        Some(message) => Outcome::Stopped(message),
    })
}

/// The report for people: what was traced, the segments, the figures of merit.
fn write_human(
    trace: &Trace,
    name: &str,
    report: &TraceReport,
    compute_time: f64,
    out: &mut impl Write,
) -> std::io::Result<()> {
    if let Some(reference) = &trace.reference {
        let duration = reference.end_time();
        writeln!(
            out,
            "trace {name}: {} timed poses over {duration:.3} s (your reference), method {}",
            trace.outline.len(),
            trace.method
        )?;
    } else {
        write_plan_line(trace, name, out)?;
    }
    write!(out, "{}", report.segment_table())?;
    writeln!(
        out,
        "outline: max deviation {:.4} mm, rms {:.4} mm, max rotation error {:.4}°",
        report.max_deviation * 1e3,
        report.rms_deviation * 1e3,
        report.max_rot_error.to_degrees()
    )?;
    writeln!(
        out,
        "run: {} steps, {:.3} s simulated, {:.3} s compute",
        report.steps, report.sim_time, compute_time
    )
}

/// The first line of the report for an outline: what is traced, where and how fast.
fn write_plan_line(trace: &Trace, name: &str, out: &mut impl Write) -> std::io::Result<()> {
    let o = &trace.origin;
    writeln!(
        out,
        "trace {name}: {} points ({}), plane {} at ({:.3}, {:.3}, {:.3}) m, scale {}, method {}, {} m/s",
        trace.outline.len(),
        if trace.closed { "closed" } else { "open" },
        trace.plane,
        o.x,
        o.y,
        o.z,
        trace.scale,
        trace.method,
        trace.speed
    )
}
