//! The files of a task result, `write_mcap` and `plot` of `MovePlaceResult` and `TraceResult`:
//! the errors of [`ur5_files`]'s writers as Python exceptions.

use std::io;
use std::path::Path;

use pyo3::exceptions::{PyFileNotFoundError, PyIsADirectoryError, PyOSError};
use pyo3::prelude::*;
use ur5_files::{LogError, PlotError};

use crate::error;

/// `ENOENT` and `EISDIR`, alike on Linux, macOS, the BSDs and Windows' C runtime.
const ENOENT: i32 = 2;
const EISDIR: i32 = 21;

/// A file-system error of writing `path`: the OSError of its errno with `filename` set
/// (FileNotFoundError for a missing directory, PermissionError for an unwritable one, …), as
/// Python's own `open(path, "w")` raises it.
fn os_error(path: &Path, e: &io::Error) -> PyErr {
    let text = e.to_string();
    let filename = path.to_string_lossy().into_owned();
    // The errno, or the `(os error N)` that std writes after the message of an OS error, kept
    // in the text of tempfile's error that wraps one with the temporary file's path.
    let os_error = text.find(" (os error ").map(|i| {
        let code = text[i + " (os error ".len()..]
            .split(')')
            .next()
            .unwrap_or("");
        (&text[..i], code.parse::<i32>().ok())
    });
    match (e.raw_os_error(), os_error) {
        // OSError(errno, strerror, filename) picks the subclass of the errno.
        (Some(errno), Some((strerror, _))) => {
            PyOSError::new_err((errno, strerror.to_owned(), filename))
        }
        (Some(errno), None) => PyOSError::new_err((errno, text, filename)),
        (None, Some((strerror, Some(errno)))) => {
            PyOSError::new_err((errno, strerror.to_owned(), filename))
        }
        // No errno: the subclass of the error's kind, with the path in the message.
        _ => PyErr::from(io::Error::new(e.kind(), format!("{text}: {filename}"))),
    }
}

/// A path that names no file: "" as FileNotFoundError, "/" or "dir/.." as IsADirectoryError.
fn no_file(path: &Path, message: String) -> PyErr {
    let filename = path.to_string_lossy().into_owned();
    if path.as_os_str().is_empty() {
        PyFileNotFoundError::new_err((ENOENT, message, filename))
    } else {
        PyIsADirectoryError::new_err((EISDIR, message, filename))
    }
}

/// The first I/O error in the chain of `e`, however deep the writers wrapped it
/// (`LogError::Io`, the MCAP writer's `Io`, `PlotError::Io`).
fn io_source<'a>(e: &'a (dyn std::error::Error + 'static)) -> Option<&'a io::Error> {
    let mut next = Some(e);
    while let Some(e) = next {
        if let Some(io) = e.downcast_ref::<io::Error>() {
            return Some(io);
        }
        next = e.source();
    }
    None
}

/// A log that could not be written to `path`: OSError for the file system, Ur5Error (the
/// message starting with `path:`) for anything else.
pub(crate) fn log_error(path: &Path, e: &LogError) -> PyErr {
    match (e, io_source(e)) {
        (LogError::Path(_), _) => no_file(path, e.to_string()),
        (_, Some(io)) => os_error(path, io),
        _ => error(format!("path: {}: {e}", path.display())),
    }
}

/// An export that could not be written to `path`: OSError for the file system, Ur5Error for a
/// refused run or options (the reason).
pub(crate) fn export_error(path: &Path, e: &ur5_files::ExportError) -> PyErr {
    match e {
        ur5_files::ExportError::Io(io) => os_error(path, io),
        ur5_files::ExportError::Refused(reason) => error(reason.clone()),
    }
}

/// `result.to_urscript`: the program of `replay` written to `path`, as [`export_error`].
pub(crate) fn to_urscript(
    path: &Path,
    replay: &ur5_files::Replay,
    lookahead_time: f64,
    gain: f64,
) -> PyResult<()> {
    let options = ur5_files::ServoOptions {
        lookahead_time,
        gain,
    };
    ur5_files::write_urscript(path, replay, &options).map_err(|e| export_error(path, &e))
}

/// `result.to_csv`: the CSV of `replay` written to `path`; OSError.
pub(crate) fn to_csv(path: &Path, replay: &ur5_files::Replay) -> PyResult<()> {
    ur5_files::write_csv(path, replay).map_err(|e| os_error(path, &e))
}

/// A figure that could not be written to `path`, as [`log_error`].
pub(crate) fn plot_error(path: &Path, e: &PlotError) -> PyErr {
    match (e, io_source(e)) {
        (PlotError::Path(_), _) => no_file(path, e.to_string()),
        (_, Some(io)) => os_error(path, io),
        _ => error(format!("path: {}: {e}", path.display())),
    }
}

// ---------------------------------------------------------------------------------------------
// A trajectory of one's own

/// The latest time of a trajectory's log (s): a timestamp's whole seconds are 32 bits.
const MAX_LOG_SECONDS: f64 = u32::MAX as f64;

/// The inputs of `write_mcap` and `plot` of a trajectory of joint configurations: the robot,
/// the steps and what the log draws besides.
struct JointTrajectory {
    robot: ur5_core::Robot,
    start: ur5_core::Joints,
    steps: Vec<ur5_core::task::TaskStep>,
    goal: Option<ur5_core::Pose>,
    desired: Vec<ur5_core::nalgebra::Vector3<f64>>,
}

impl JointTrajectory {
    /// The arguments of `write_mcap` / `plot`, checked.
    fn of(
        t: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        robot: Option<&Bound<'_, crate::PyRobot>>,
        goal: Option<&Bound<'_, PyAny>>,
        desired: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let robot = robot.map_or_else(ur5_core::Robot::ur5, |r| r.get().inner.clone());
        let (shape, times) = crate::read(t, "t")?;
        if shape.len() != 1 || times.len() < 2 {
            return Err(error(format!(
                "t: expected shape (N,) with N >= 2, got {}",
                crate::shape_text(&shape)
            )));
        }
        let joints: Vec<ur5_core::Joints> = match crate::joints_batch(q, "q")? {
            crate::Batch::Many(qs) => qs
                .chunks_exact(6)
                .map(ur5_core::Joints::from_column_slice)
                .collect(),
            crate::Batch::One(_) => return Err(error("q: expected shape (N, 6), got (6,)")),
        };
        if joints.len() != times.len() {
            return Err(error(format!(
                "q: {} configurations for {} times, expected one per time",
                joints.len(),
                times.len()
            )));
        }
        let goal = goal.map(|g| crate::pose(g, "goal")).transpose()?;
        let desired = match desired {
            None => Vec::new(),
            Some(d) => {
                let (shape, data) = crate::read(d, "desired")?;
                if !matches!(shape[..], [_, 3]) || data.iter().any(|x| !x.is_finite()) {
                    return Err(error(format!(
                        "desired: expected finite points (M, 3), got shape {}",
                        crate::shape_text(&shape)
                    )));
                }
                data.chunks_exact(3)
                    .map(ur5_core::nalgebra::Vector3::from_column_slice)
                    .collect()
            }
        };
        // The log's times are nanoseconds from 0 in 64 bits, its /tf stamps seconds in 32.
        if times.iter().any(|&x| !(0.0..MAX_LOG_SECONDS).contains(&x)) {
            return Err(error(format!(
                "t: expected times from 0 to {MAX_LOG_SECONDS} s"
            )));
        }
        let steps = ur5_files::trajectory_steps(&robot, &times, &joints, goal.as_ref())
            .ok_or_else(|| error("t: expected finite times, strictly increasing"))?;
        Ok(Self {
            robot,
            start: joints[0],
            steps,
            goal,
            desired,
        })
    }

    fn log(&self) -> ur5_files::TrajectoryLog<'_> {
        ur5_files::TrajectoryLog {
            robot: &self.robot,
            method: "trajectory",
            goal: self.goal.map(|g| self.robot.tool_pose(&g)),
            path: self.desired.clone(),
        }
    }
}

/// Writes the MCAP log of a trajectory of one's own to `path`, as the tasks' logs (topics
/// /tf, /scene/arm, /scene/path, /targets, /ur5/state, /joint_states, /events): joint
/// configurations `q` (N, 6) at times `t` (N,) (s, increasing, from 0) of `robot` (the UR5 by
/// default), one step per configuration after the first; their velocities
/// qd_k = (q_k − q_k−1)/(t_k − t_k−1) and accelerations (qd_k − qd_k−1)/(t_k − t_k−1) from
/// rest at q[0] (as `Step.qdd`, exact differences for evenly spaced times); tool0's errors to
/// `goal` (a tool0 pose (4, 4); the last configuration's pose by default), whose tool frame is
/// drawn; `desired` (M, 3), a path of the tool's centre point (`robot.tool`) in base, drawn
/// beside the one the tool's point ran (as the tasks draw the gripper's). The run is logged as
/// one segment, "trajectory", that ended. Whole or not at all, without the GIL; OSError for file
/// faults, Ur5Error naming the argument for bad input.
#[pyfunction]
#[pyo3(signature = (path, t, q, *, robot = None, goal = None, desired = None))]
pub(crate) fn write_mcap(
    py: Python<'_>,
    path: crate::text::FsPath,
    t: &Bound<'_, PyAny>,
    q: &Bound<'_, PyAny>,
    robot: Option<&Bound<'_, crate::PyRobot>>,
    goal: Option<&Bound<'_, PyAny>>,
    desired: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let run = JointTrajectory::of(t, q, robot, goal, desired)?;
    let path = path.0;
    py.detach(|| {
        let view = run.log().view(run.start, &run.steps);
        ur5_files::write_mcap(&path, &view, &run.steps)
    })
    .map_err(|e| log_error(&path, &e))
}

/// Writes the figure of a trajectory of one's own to `path` as a PNG of 1600×900 pixels: the
/// arm at the start and the end with the tool's path (and `desired`, and the goal frame) in
/// 3-D, and tool0's errors to the goal against time, the tolerances of the precise preset of
/// resolved rate marked. Arguments as `write_mcap`; whole or not at all, without the GIL.
#[pyfunction]
#[pyo3(signature = (path, t, q, *, robot = None, goal = None, desired = None))]
pub(crate) fn plot(
    py: Python<'_>,
    path: crate::text::FsPath,
    t: &Bound<'_, PyAny>,
    q: &Bound<'_, PyAny>,
    robot: Option<&Bound<'_, crate::PyRobot>>,
    goal: Option<&Bound<'_, PyAny>>,
    desired: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let run = JointTrajectory::of(t, q, robot, goal, desired)?;
    let path = path.0;
    py.detach(|| {
        ur5_files::write_trajectory_plot(
            &path,
            &run.log(),
            run.start,
            &run.steps,
            &ur5_core::control::Settings::default(),
        )
    })
    .map_err(|e| plot_error(&path, &e))
}
