//! The `ur5` command: forward and inverse kinematics of Universal Robots arms (the UR5 unless
//! `--robot` names another model), and runs of the move-and-place task, from the command line.
//!
//! Each subcommand lives in its own module and follows the same three steps: **parse** (clap),
//! **validate** (turn the arguments into checked values, failing with [`Failure::Input`] before
//! anything is written), **run** (compute, then write to standard output). [`main`] is the one
//! place where outcomes become exit codes.

// The arguments' doc comments are their `--help` text, where `<METHOD>` is a placeholder.
#![allow(rustdoc::invalid_html_tags)]

mod choice;
mod control_args;
mod export_args;
mod fk;
mod ik;
mod move_place;
mod parse;
mod robot_args;
mod robots;
mod sweep;
mod trace;

use std::ffi::OsString;
use std::io::{self, Write};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exit codes, shown at the end of `ur5 --help`.
const EXIT_CODES: &str = "\
Exit codes:
  0  success (for `ik`: at least one solution; for `move-place`: every segment converged)
  1  no solution: the pose is out of reach (`ik`); a segment aborted or spent its step budget
     (`move-place`, the report is printed and one line on stderr names the segment and reason)
  2  bad input: a malformed or non-finite number, a wrong count of numbers, a matrix that is not
     a rigid transform, a setting out of range, a task that cannot be planned (a goal out of
     reach or below the floor margin), an unknown frame, method, flag or subcommand; one line on
     stderr names it and nothing is printed on stdout
  3  standard output could not be written (a closed pipe is a clean stop; a closed standard
     output is /dev/null to the program, which the runtime opens in its place before it starts)
  130, 143  stopped by SIGINT (Ctrl-C) or SIGTERM: files being written are removed, older
     files under their names are kept, one line on stderr says so";

/// Forward and inverse kinematics of Universal Robots arms, and the move-and-place task.
///
/// Every command runs on the UR5 unless `--robot` names another model (`ur5 robots` lists them).
/// Units are metres and radians (`ik --rpy` and the angles of `move-place` take degrees). Poses are given in the robot's
/// `base` frame (UR's DH frame 0, z up along joint 1). `tool0` is the flange; `gripper` is the
/// tool centre point of the gripper, 0.1303 m beyond the flange along its z axis and turned by
/// −90° about it. Negative numbers can be written as they are: `ur5 fk -0.5 -1.2 1.4 -1.8 -1.57 0`.
#[derive(Debug, Parser)]
#[command(name = "ur5", version, after_help = EXIT_CODES, arg_required_else_help = false)]
struct Cli {
    /// What to compute.
    #[command(subcommand)]
    command: Command,
}

/// The subcommands; each variant's arguments are defined in its module.
#[derive(Debug, Subcommand)]
enum Command {
    /// Forward kinematics: the pose, Jacobians and manipulability at joint angles Q1…Q6.
    Fk(fk::FkArgs),
    /// Inverse kinematics: every joint solution (up to 8, with branch labels) reaching a pose.
    Ik(ik::IkArgs),
    /// Move and place: run the task's seven segments with a controller, report the goal errors.
    MovePlace(move_place::MovePlaceArgs),
    /// Trace: draw an outline (the Christmas tree or a CSV file) with the gripper tip.
    Trace(trace::TraceArgs),
    /// Sweep: the move-and-place task over many random pairs, success rates per method.
    Sweep(sweep::SweepArgs),
    /// Robots: the Universal Robots models, each with its DH table, reach and joint limits.
    Robots(robots::RobotsArgs),
}

/// How a run that was not stopped by an error ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// The answer was printed (exit code 0).
    Done,
    /// The question has no answer, e.g. an unreachable pose; that was printed (exit code 1).
    NoSolution,
    /// The run stopped before its end (a `move-place` segment aborted or spent its step budget); the
    /// report was printed, the message names the segment and the reason (exit code 1).
    Stopped(String),
}

/// Why a run stopped.
#[derive(Debug)]
pub enum Failure {
    /// Bad input; the message names the bad part (exit code 2). Raised before any output.
    Input(String),
    /// Standard output could not be written (a closed pipe is a clean stop, anything else exit
    /// code 3).
    Output(io::Error),
}

impl From<ur5_core::Error> for Failure {
    fn from(e: ur5_core::Error) -> Self {
        Self::Input(e.to_string())
    }
}

impl From<io::Error> for Failure {
    fn from(e: io::Error) -> Self {
        Self::Output(e)
    }
}

impl From<serde_json::Error> for Failure {
    fn from(e: serde_json::Error) -> Self {
        Self::Output(e.into())
    }
}

/// Runs the parsed command, writing its answer to `out`.
fn run(cli: &Cli, out: &mut impl Write) -> Result<Outcome, Failure> {
    let outcome = match &cli.command {
        Command::Fk(args) => fk::run(args, out)?,
        Command::Ik(args) => ik::run(args, out)?,
        Command::MovePlace(args) => move_place::run(args, out)?,
        Command::Trace(args) => trace::run(args, out)?,
        Command::Sweep(args) => sweep::run(args, out)?,
        Command::Robots(args) => robots::run(args, out)?,
    };
    out.flush()?;
    Ok(outcome)
}

/// A clap error as one line: its first paragraph (the `error: …` line and any indented
/// continuation, such as the list of possible values) joined by spaces, followed by a
/// "similar argument" tip if clap has one. The usage and the "to pass it as a value, use `--`"
/// tip are left out (the latter is wrong for the numeric arguments of this program).
fn one_line(e: &clap::Error) -> String {
    let rendered = e.render().to_string();
    let mut paragraphs = rendered
        .split("\n\n")
        .map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "));
    let mut line = paragraphs.next().unwrap_or_default();
    if let Some(tip) = paragraphs.find(|p| p.starts_with("tip:") && p.contains("similar")) {
        line = format!("{line} ({tip})");
    }
    if line.is_empty() {
        format!("error: {}", e.kind())
    } else {
        line
    }
}

/// Writes one line to standard error; there is nowhere left to report a failure to.
fn report(message: &str) {
    let _ = writeln!(io::stderr().lock(), "{message}");
}

/// The command line with a space put before every argument that is a negative number.
///
/// clap's `allow_negative_numbers` only knows digits, one dot and an unsigned exponent, so
/// `-1e-3`, `-.5` or `-inf` would be taken for flags; with a leading space they are plain
/// values, and the number parsers of [`parse`] trim it. An argument counts as a number when
/// Rust's `f64` parser reads it; no flag of this program does.
fn shield_negative_numbers(args: impl IntoIterator<Item = OsString>) -> Vec<OsString> {
    args.into_iter()
        .map(|arg| match arg.to_str() {
            Some(s) if s.starts_with('-') && s.parse::<f64>().is_ok() => {
                OsString::from(format!(" {s}"))
            }
            _ => arg,
        })
        .collect()
}

/// Stops the process on SIGINT or SIGTERM with one line on stderr and exit code 128 + the
/// signal's number (130, 143), removing the files being written first. Without a handler, the
/// signal would kill the process and leave the temporary files behind.
fn stop_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    // If the handler cannot be installed the signals keep their default action.
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            let name = if signal == SIGINT {
                "SIGINT"
            } else {
                "SIGTERM"
            };
            report(&format!(
                "error: stopped by {name}; files being written were removed"
            ));
            ur5_files::exit_removing_partial_files(128 + signal);
        }
    });
}

/// Parses the command line, runs it and turns the outcome into the exit code.
fn main() -> ExitCode {
    stop_on_signals();
    let cli = match Cli::try_parse_from(shield_negative_numbers(std::env::args_os())) {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help, --version: printed to stdout as usual; a closed pipe is not an error.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            report(&one_line(&e));
            return ExitCode::from(2);
        }
    };
    let mut out = io::stdout().lock();
    match run(&cli, &mut out) {
        Ok(Outcome::Done) => ExitCode::SUCCESS,
        Ok(Outcome::NoSolution) => ExitCode::from(1),
        Ok(Outcome::Stopped(message)) => {
            report(&format!("error: {message}"));
            ExitCode::from(1)
        }
        Err(Failure::Input(message)) => {
            report(&format!("error: {message}"));
            ExitCode::from(2)
        }
        Err(Failure::Output(e)) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(Failure::Output(e)) => {
            report(&format!("error: cannot write to standard output: {e}"));
            ExitCode::from(3)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_numbers_are_shielded_and_flags_are_not() {
        let args = [
            "ur5", "fk", "-1e-3", "-.5", "-inf", "-2", "--json", "-h", "-", "--", "-x1", "0",
        ];
        let shielded = shield_negative_numbers(args.map(OsString::from));
        let expected = [
            "ur5", "fk", " -1e-3", " -.5", " -inf", " -2", "--json", "-h", "-", "--", "-x1", "0",
        ];
        assert_eq!(shielded, expected.map(OsString::from));
    }

    #[test]
    fn clap_errors_become_one_line() {
        let e =
            Cli::try_parse_from(["ur5", "fk", "--frame", "x", "0", "0", "0", "0", "0", "0"]).err();
        let line = e.as_ref().map(one_line).unwrap_or_default();
        assert_eq!(
            line,
            "error: invalid value 'x' for '--frame <FRAME>' [possible values: tool0, gripper]"
        );
    }

    #[test]
    fn command_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
