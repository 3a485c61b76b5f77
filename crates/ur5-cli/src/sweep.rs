//! `ur5 sweep`: the move-and-place task over many random start/target pairs, for each method,
//! on all cores; prints how often each method succeeds, why the others stopped, and the error,
//! step and time quantiles.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{Map, Value, json};
use ur5_core::Choice;
use ur5_core::control::{Method, Preset};
use ur5_core::sweep::{
    HEIGHT, MIN_SEPARATION, MethodSummary, Quantiles, RADIUS, Sweep, SweepResult, TaskEnd,
};
use ur5_core::task::{FreeMotion, HomeRule};

use crate::choice::choice;
use crate::{Failure, Outcome};

/// Arguments of `ur5 sweep`.
#[derive(Debug, Args)]
#[command(after_help = "\
Each pair: gripper-down start and target poses with random yaw, 0.3-0.75 m from the base axis,
0.02-0.25 m above the table, at least 0.2 m apart. Pairs whose four goal poses have no common IK
branch above the floor and clear of singularities are infeasible and left out of the rates.
Results depend only on --seed, not on the number of threads (RAYON_NUM_THREADS).

Exit codes: 0 the sweep ran (whatever the success rates), 2 bad input (nothing is printed or
written), 3 standard output could not be written.

Examples:
  ur5 sweep --n 200
  ur5 sweep --methods rr,tj --home average --free-motion direct --json
  ur5 sweep --csv sweep.csv")]
pub struct SweepArgs {
    /// The robot; the pairs' distances from the base axis scale with its reach.
    #[command(flatten)]
    robot: crate::robot_args::RobotArgs,
    /// The methods to run, comma-separated: ik, rr, tj, dls.
    #[arg(long, value_name = "LIST", default_value = "ik,rr,tj,dls")]
    methods: String,
    /// The number of random start/target pairs.
    #[arg(long, value_name = "N", default_value = "1000")]
    n: String,
    /// The seed of the pairs.
    #[arg(long, value_name = "SEED", default_value = "1")]
    seed: String,
    /// The controller settings of every method.
    #[arg(long, default_value_t = Preset::Precise, value_parser = choice::<Preset>())]
    preset: Preset,
    /// How each task chooses home: the course project's average, an upright posture facing
    /// the goals, or the safest of five candidates.
    #[arg(long, default_value_t = HomeRule::Best, value_parser = choice::<HomeRule>())]
    home: HomeRule,
    /// How rr, tj and dls move between configurations: along the joint move's tool path, or
    /// straight for the next pose as the course project did.
    #[arg(long, default_value_t = FreeMotion::JointPath, value_parser = choice::<FreeMotion>())]
    free_motion: FreeMotion,
    #[command(flatten)]
    limits: crate::control_args::LimitsArgs,
    /// Write one row per task and method to this CSV file (whole or not at all).
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Print one JSON object {n, feasible, seed, home, free_motion, max_joint_acceleration,
    /// max_joint_jerk (null for none), methods: {METHOD:
    /// {success_rate, tasks, aborts, d_r3, d_so3, steps, compute_time, max_vertical_deviation}}}
    /// with quantiles as {median, p95, max}.
    #[arg(long)]
    json: bool,
}

impl SweepArgs {
    /// Checks the arguments and builds the sweep.
    fn validate(&self) -> Result<Sweep, Failure> {
        let mut methods = Vec::new();
        for name in self.methods.split(',').map(str::trim) {
            let method = Method::from_name(name).map_err(|_| {
                Failure::Input(format!(
                    "--methods: expected {}, got '{name}'",
                    Method::listed()
                ))
            })?;
            if methods.contains(&method) {
                return Err(Failure::Input(format!(
                    "--methods: `{name}` is given twice"
                )));
            }
            methods.push(method);
        }
        let n = match self.n.trim().parse::<usize>() {
            Ok(n) if n > 0 => n,
            _ => {
                return Err(Failure::Input(format!(
                    "--n: `{}` is not a whole number of pairs, at least 1",
                    self.n
                )));
            }
        };
        let seed = self.seed.trim().parse::<u64>().map_err(|_| {
            Failure::Input(format!(
                "--seed: `{}` is not a whole number from 0 to {}",
                self.seed,
                u64::MAX
            ))
        })?;
        if let Some(path) = &self.csv {
            crate::move_place::checked_path(path.clone(), "--csv")?;
        }
        let (max_joint_acceleration, max_joint_jerk) = self.limits.limits()?;
        Ok(Sweep {
            n,
            seed,
            methods,
            preset: self.preset,
            home: self.home,
            free_motion: self.free_motion,
            max_joint_acceleration,
            max_joint_jerk,
        })
    }
}

/// `x` in JSON where it is finite, else null (no limit).
fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// Quantiles in JSON: {median, p95, max}, or null.
fn quantiles(q: &Option<Quantiles>) -> Value {
    match q {
        Some(q) => json!({"median": q.median, "p95": q.p95, "max": q.max}),
        None => Value::Null,
    }
}

/// The summary of one method in JSON.
fn method_json(m: &MethodSummary) -> Value {
    json!({
        "success_rate": m.success_rate,
        "tasks": m.tasks,
        "aborts": m.aborts,
        "d_r3": quantiles(&m.d_r3),
        "d_so3": quantiles(&m.d_so3),
        "steps": quantiles(&m.steps),
        "compute_time": quantiles(&m.compute_time),
        "max_vertical_deviation": m.max_vertical_deviation,
    })
}

/// The whole result in JSON.
fn result_json(result: &SweepResult) -> Value {
    let sweep = &result.sweep;
    let mut methods = Map::new();
    for m in result.summaries() {
        methods.insert(m.method.name().to_owned(), method_json(&m));
    }
    json!({
        "n": sweep.n,
        "feasible": result.feasible(),
        "seed": sweep.seed,
        "preset": sweep.preset.name(),
        "home": sweep.home.name(),
        "free_motion": sweep.free_motion.name(),
        "max_joint_acceleration": finite_or_null(sweep.max_joint_acceleration),
        "max_joint_jerk": finite_or_null(sweep.max_joint_jerk),
        "methods": methods,
    })
}

/// The CSV text: a header, then one row per pair and method in pair order.
fn csv_text(result: &SweepResult) -> String {
    let mut text = String::from(
        "index,method,outcome,start_d_so3,start_d_r3,target_d_so3,target_d_r3,steps,max_vertical_deviation,compute_time\n",
    );
    let cell = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
    for (index, pair) in result.pairs.iter().enumerate() {
        match pair {
            None => {
                for m in &result.sweep.methods {
                    text.push_str(&format!("{index},{},infeasible,,,,,,,\n", m.name()));
                }
            }
            Some(tasks) => {
                for t in tasks {
                    let outcome = match &t.end {
                        TaskEnd::Converged => "converged".to_owned(),
                        TaskEnd::Failed(reason) => reason.clone(),
                        TaskEnd::Unplannable(_) => "unplannable".to_owned(),
                    };
                    let [start, target] = t.errors;
                    text.push_str(&format!(
                        "{index},{},{outcome},{},{},{},{},{},{},{}\n",
                        t.method.name(),
                        cell(start.map(|e| e.0)),
                        cell(start.map(|e| e.1)),
                        cell(target.map(|e| e.0)),
                        cell(target.map(|e| e.1)),
                        t.steps,
                        cell(Some(t.max_vertical_deviation)),
                        cell(Some(t.compute_time)),
                    ));
                }
            }
        }
    }
    text
}

/// A progress bar over the pairs on standard error, when it is a terminal.
fn progress_bar(n: usize) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(n as u64);
    let style = ProgressStyle::with_template("{bar:40} {pos}/{len} pairs, {per_sec}, eta {eta}")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    Some(bar)
}

/// Validates, runs and prints.
pub fn run(args: &SweepArgs, out: &mut impl Write) -> Result<Outcome, Failure> {
    let sweep = args.validate()?;
    let robot = args.robot.robot()?;
    let bar = progress_bar(sweep.n);
    let clock = Instant::now();
    let result = sweep.run(&robot, &|done| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    })?;
    let wall = clock.elapsed().as_secs_f64();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    // The CSV is written before anything is printed: if it fails, stdout stays empty.
    if let Some(path) = &args.csv {
        ur5_files::write_whole(path, csv_text(&result).as_bytes())
            .map_err(|e| Failure::Input(format!("--csv {}: {e}", path.display())))?;
    }
    if args.json {
        serde_json::to_writer(&mut *out, &result_json(&result))?;
        writeln!(out)?;
    } else {
        write_human(&result, wall, out)?;
    }
    Ok(Outcome::Done)
}

/// A quantile triple in a unit, or "-" when there are no values.
fn triple(q: &Option<Quantiles>, scale: f64, decimals: usize) -> String {
    match q {
        Some(q) => format!(
            "{:.d$} / {:.d$} / {:.d$}",
            q.median * scale,
            q.p95 * scale,
            q.max * scale,
            d = decimals
        ),
        None => "-".to_owned(),
    }
}

/// The report for people.
fn write_human(result: &SweepResult, wall: f64, out: &mut impl Write) -> std::io::Result<()> {
    let s = &result.sweep;
    let tasks: usize = result.pairs.iter().flatten().map(Vec::len).sum();
    writeln!(
        out,
        "sweep: {} pairs (seed {}), {} feasible; preset {}, home {}, free motion {}",
        s.n,
        s.seed,
        result.feasible(),
        s.preset.name(),
        s.home.name(),
        s.free_motion.name()
    )?;
    writeln!(
        out,
        "pairs: gripper down, {}-{} m from the base axis, z {}-{} m, at least {} m apart",
        RADIUS.0, RADIUS.1, HEIGHT.0, HEIGHT.1, MIN_SEPARATION
    )?;
    writeln!(
        out,
        "{tasks} tasks in {wall:.1} s ({:.0} tasks/s)",
        tasks as f64 / wall.max(1e-9)
    )?;
    for m in result.summaries() {
        writeln!(out)?;
        writeln!(out, "{m}")?;
        writeln!(out, "  median / p95 / max")?;
        writeln!(out, "  d_R3 (mm)       {}", triple(&m.d_r3, 1e3, 4))?;
        writeln!(out, "  d_SO3           {}", triple(&m.d_so3, 1.0, 6))?;
        writeln!(out, "  steps           {}", triple(&m.steps, 1.0, 0))?;
        writeln!(out, "  compute (ms)    {}", triple(&m.compute_time, 1e3, 2))?;
        writeln!(
            out,
            "  largest vertical-approach deviation {:.4} mm",
            m.max_vertical_deviation * 1e3
        )?;
    }
    Ok(())
}
