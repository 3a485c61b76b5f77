//! The move-and-place task: `move_place(...)` plans and runs it (without the GIL) and returns a
//! `MovePlaceResult` with the trajectory as arrays, the segment reports and the error table of
//! `ur5 move-place`, built from the same defaults as the CLI.

use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ur5_core::control::{Method, Overrides, Preset, Settings};
use ur5_core::task::{
    GoalError, MovePlace, MovePlaceSummary, Plan, SEGMENTS, SegmentReport, TaskStep, gripper_down,
};
use ur5_core::{Choice, Error, Pose, Robot};
use ur5_files::RunLog;

use crate::control::{
    PyOutcome, apply, choice, max_steps, setting_error, settings_dict, step_count,
};
use crate::real::{Real, real};
use crate::reference::Traced;
use crate::text::{FsPath, Text};
use crate::{array, error, pose, read, wrong_shape};

/// A gripper goal: a pose (4, 4), or a position (3,) with the gripper pointing straight down.
fn gripper_goal(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<Pose> {
    let (shape, data) = read(obj, what)?;
    match shape[..] {
        [4, 4] => pose(obj, what),
        [3] => match data.iter().position(|x| !x.is_finite()) {
            Some(i) => Err(error(format!(
                "{what}: entry {i} is {}, entries must be finite",
                data[i]
            ))),
            None => Ok(gripper_down(data[0], data[1], data[2], 0.0)),
        },
        _ => Err(wrong_shape(what, "(4, 4) or (3,)", &shape)),
    }
}

/// A core error of planning or starting the task, prefixed with the argument at fault.
fn task_error(e: Error) -> PyErr {
    match &e {
        Error::Unplannable { reason } if reason.starts_with("the transfer") => {
            error(format!("transfer: {e}"))
        }
        Error::Unplannable { reason } => {
            let argument = match (reason.contains("start"), reason.contains("target")) {
                (true, false) => "start",
                (false, true) => "target",
                _ => "start, target",
            };
            error(format!("{argument}: {e}"))
        }
        _ => setting_error(e),
    }
}

/// Plans and runs the move-and-place task: from home to above the start, straight down to the
/// start, back up, over to above the target, straight down, up, and home again.
///
/// `start`, `target`: the gripper's poses in base, (4, 4), or positions (3,) with the gripper
/// pointing straight down; None: (0.30, −0.45, 0.05) and (−0.30, −0.45, 0.05) m pointing down
/// on the UR5, x and y scaled by another robot's reach over the UR5's.
/// `method`: "ik" (joint moves between IK solutions, Cartesian lines into the goals), "rr"
/// (resolved rate), "tj" (transpose Jacobian) or "dls" (damped least squares).
///
/// Keyword options (the CLI's defaults; None keeps the preset's value): `preset` ("precise" or
/// "course", of the method's controller, resolved-rate's for "ik"), `gain`, `dt`,
/// `position_tolerance` (m), `rotation_tolerance` (rad), `max_steps` (per segment), `max_task_steps` (the whole task, 1,000,000: a task estimated longer is refused before it starts, a run stops there),
/// `max_joint_speed`, `max_joint_acceleration`, `max_joint_jerk`, `singularity_threshold`,
/// `floor_margin` as for the controllers,
/// `approach_height` (m, 0.10) and `line_speed` (tool speed on the vertical lines, m/s; None:
/// 0.05, and 0.02 for "tj" without acceleration and jerk limits), `home` (how home is chosen: "average", the course
/// project's wrapped mean of the above-pose configurations lifted; "upright", the upright
/// posture facing the goals; "best", the safest of five candidates) and `free_motion` (how "rr",
/// "tj" and "dls" move between configurations: "joint-path" along the joint move's tool path,
/// "direct" straight for the next pose as the course project did), `robot` (a Robot with UR
/// geometry, e.g. `Robot.ur("ur10e")`; None: the UR5).
///
/// `transfer`: your own way over from above the start to above the target, followed instead
/// of the free motion by every method: gripper poses in base as a Trajectory, Waypoints or a
/// PoseFunction (both sampled at every tick before any motion; what the function raises is
/// raised then), t = 0 where the segment starts, its first pose the above-start pose (the
/// start raised by `approach_height`) and its last the above-target pose, within 1e-6 m and
/// rad. It is checked before any motion as the trace's outline is (reachable on the goals' IK
/// branch, no joint past the speed limit, above the floor, clear of singularities: the
/// failing samples named). With acceleration or jerk limits it should start and end at rest:
/// "ik" commands it as timed and refuses it where that passes a limit.
///
/// Planning refuses unreachable or unsafe goals with Ur5Error before any motion; a run that
/// stops on the way returns normally with `converged` False. The run takes place without the GIL.
#[pyfunction]
#[pyo3(signature = (
    start = None, target = None, method = Text::from("tj"), *, preset = Text::from("precise"),
    gain = None, dt = None,
    position_tolerance = None, rotation_tolerance = None, max_steps = None, max_task_steps = None,
    max_joint_speed = None, max_joint_acceleration = None, max_joint_jerk = None,
    singularity_threshold = None, floor_margin = None,
    approach_height = 0.10, line_speed = None, home = Text::from("average"),
    free_motion = Text::from("joint-path"),
    robot = None, transfer = None
), text_signature = "(start=None, target=None, method='tj', *, preset='precise', gain=None, \
    dt=None, position_tolerance=None, rotation_tolerance=None, max_steps=None, \
    max_task_steps=None, max_joint_speed=None, max_joint_acceleration=None, \
    max_joint_jerk=None, singularity_threshold=None, floor_margin=None, \
    approach_height=0.1, line_speed=None, home='average', free_motion='joint-path', robot=None, \
    transfer=None)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn move_place(
    py: Python<'_>,
    start: Option<&Bound<'_, PyAny>>,
    target: Option<&Bound<'_, PyAny>>,
    method: Text,
    preset: Text,
    gain: Option<Real>,
    dt: Option<Real>,
    position_tolerance: Option<Real>,
    rotation_tolerance: Option<Real>,
    max_steps: Option<&Bound<'_, PyAny>>,
    max_task_steps: Option<&Bound<'_, PyAny>>,
    max_joint_speed: Option<Real>,
    max_joint_acceleration: Option<Real>,
    max_joint_jerk: Option<Real>,
    singularity_threshold: Option<Real>,
    floor_margin: Option<Real>,
    #[pyo3(from_py_with = real)] approach_height: f64,
    line_speed: Option<Real>,
    home: Text,
    free_motion: Text,
    robot: Option<&Bound<'_, crate::PyRobot>>,
    transfer: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyMovePlaceResult> {
    let robot = robot.map_or_else(Robot::ur5, |r| r.get().inner.clone());
    let method: Method = choice(&method, "method")?;
    let home = choice(&home, "home")?;
    let free_motion = choice(&free_motion, "free_motion")?;
    let defaults = MovePlace::for_robot(&robot, method);
    let start = start.map_or(Ok(defaults.start), |s| gripper_goal(s, "start"))?;
    let target = target.map_or(Ok(defaults.target), |t| gripper_goal(t, "target"))?;
    let preset: Preset = choice(&preset, "preset")?;
    let overrides = Overrides {
        gain: gain.map(Real::get),
        dt: dt.map(Real::get),
        position_tolerance: position_tolerance.map(Real::get),
        rotation_tolerance: rotation_tolerance.map(Real::get),
        max_steps: self::max_steps(max_steps)?,
        max_task_steps: step_count(max_task_steps, "max_task_steps")?,
        max_joint_speed: max_joint_speed.map(Real::get),
        max_joint_acceleration: max_joint_acceleration.map(Real::get),
        max_joint_jerk: max_joint_jerk.map(Real::get),
        singularity_threshold: singularity_threshold.map(Real::get),
        floor_margin: floor_margin.map(Real::get),
    };
    let settings = apply(&overrides, Settings::preset(preset, method))?;
    let transfer = transfer
        .map(|t| {
            let (dt, cap) = (settings.dt, settings.max_task_steps);
            Traced::from_arg(py, t, dt, cap, "transfer")?.into_trajectory(&settings, "transfer")
        })
        .transpose()?;
    let task = MovePlace {
        start,
        target,
        approach_height,
        line_speed: line_speed.map_or_else(
            || MovePlace::default_line_speed(method, &settings.safety),
            Real::get,
        ),
        method,
        settings,
        home,
        free_motion,
        transfer,
    };
    let ran = py.detach(|| -> Result<PyMovePlaceResult, Error> {
        let mut run = task.run(&robot)?;
        let steps: Vec<TaskStep> = run.by_ref().collect();
        Ok(PyMovePlaceResult {
            robot: robot.clone(),
            preset,
            task,
            home: run.plan().home,
            plan: *run.plan(),
            steps,
            reports: run.reports().to_vec(),
            summary: run.summary(),
        })
    });
    ran.map_err(task_error)
}

// ---------------------------------------------------------------------------------------------
// Segment reports

/// How one segment of the task ended.
///
/// Attributes: `index` (0…6), `name` (e.g. "above start -> start"), `outcome` (an Outcome; its
/// errors are tool0's to the segment's tool0 goal), `steps`, `sim_time` (simulated seconds),
/// `gripper_error` ({"d_so3", "d_r3"} of the gripper to its goal at the segment's end),
/// `max_vertical_deviation` (for the four vertical segments the largest horizontal distance of
/// the gripper from the vertical line through its goal, m; None for the others) and
/// `min_manipulability` (the smallest of the three measures over the segment's steps).
#[pyclass(frozen, name = "SegmentReport", module = "ur5")]
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct PySegmentReport {
    inner: SegmentReport,
}

fn error_dict<'py>(py: Python<'py>, e: GoalError) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("d_so3", e.d_so3)?;
    dict.set_item("d_r3", e.d_r3)?;
    Ok(dict)
}

#[pymethods]
impl PySegmentReport {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "SegmentReport", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("SegmentReport", state)
    }

    /// The segment's index, 0…6, as in MovePlaceResult.segment.
    #[getter]
    fn index(&self) -> usize {
        self.inner.segment
    }

    /// The segment's name, e.g. "above start -> start".
    #[getter]
    fn name(&self) -> &'static str {
        SEGMENTS[self.inner.segment]
    }

    /// How the segment's controller ended.
    #[getter]
    fn outcome(&self) -> PyOutcome {
        PyOutcome {
            inner: self.inner.finish,
        }
    }

    /// Steps of the segment.
    #[getter]
    fn steps(&self) -> usize {
        self.inner.finish.steps
    }

    /// Simulated time the segment took (s).
    #[getter]
    fn sim_time(&self) -> f64 {
        self.inner.sim_time
    }

    /// {"d_so3", "d_r3"} of the gripper to the segment's gripper goal at its end.
    #[getter]
    fn gripper_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (d_so3, d_r3) = self.inner.gripper_error;
        error_dict(py, GoalError { d_so3, d_r3 })
    }

    /// For a vertical segment, the largest horizontal distance of the gripper from the vertical
    /// line through its goal (m); None for the others.
    #[getter]
    fn max_vertical_deviation(&self) -> Option<f64> {
        self.inner.max_vertical_deviation
    }

    /// The smallest manipulability measure over the segment's steps (inf without steps).
    #[getter]
    fn min_manipulability(&self) -> f64 {
        self.inner.min_manipulability
    }

    fn __repr__(&self) -> String {
        format!(
            "SegmentReport(index={}, name='{}', steps={}, sim_time={:.3}, outcome='{}')",
            self.inner.segment,
            SEGMENTS[self.inner.segment],
            self.inner.finish.steps,
            self.inner.sim_time,
            self.inner.finish.outcome
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Result

/// The result of move_place: the trajectory, the segment reports and the errors at the goals.
///
/// Arrays (fresh copies, one row per control tick, N in all): `t` (N,) seconds from the start
/// of the task, `q` (N, 6) joint angles, `segment` (N,) int64 index into MOVE_PLACE_SEGMENTS,
/// `d_so3` and `d_r3` (N,) tool0 errors to the current segment's goal. Also `errors`
/// ({"start": {"d_so3", "d_r3"}, "target": {...}}, the gripper's errors at the end of the
/// segments into the start and the target, the course project's gst_1 and gst_2; None for a
/// goal not reached), `segments` (list of SegmentReport, those that ran), `converged`, `failure`
/// (why the run stopped, None when it converged), `method`, `preset`, `settings`, `home_rule`
/// and `free_motion` (the options' names), `home` (6,),
/// `steps` (N), `sim_time`, `max_vertical_deviation`, `min_manipulability`. `repr` shows the
/// segments and the error table as `ur5 move-place` prints them. `write_mcap(path)` and
/// `plot(path)` write the log and the figure of `ur5 move-place --out --plot`.
#[pyclass(frozen, name = "MovePlaceResult", module = "ur5")]
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct PyMovePlaceResult {
    robot: Robot,
    preset: Preset,
    task: MovePlace,
    home: ur5_core::Joints,
    plan: Plan,
    steps: Vec<TaskStep>,
    reports: Vec<SegmentReport>,
    summary: MovePlaceSummary,
}

impl PyMovePlaceResult {
    /// The run for a UR controller.
    fn replay(&self) -> ur5_files::Replay<'_> {
        ur5_files::Replay {
            robot: &self.robot,
            task: "move-place",
            method: self.task.method,
            settings: &self.task.settings,
            start: self.home,
            steps: &self.steps,
            converged: self.summary.converged,
        }
    }

    fn column<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&TaskStep) -> f64,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        array(
            py,
            vec![self.steps.len()],
            self.steps.iter().map(f).collect(),
        )
    }

    /// What the log and the figure show besides the steps, of `robot` (the UR5 that ran).
    fn run_log<'a>(&'a self, robot: &'a Robot) -> RunLog<'a> {
        RunLog {
            robot,
            task: &self.task,
            plan: &self.plan,
            method: self.task.method.name(),
        }
    }
}

#[pymethods]
impl PyMovePlaceResult {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "MovePlaceResult", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("MovePlaceResult", state)
    }

    /// Time of each tick from the start of the task (s), shape (N,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.column(py, |s| s.step.t)
    }

    /// Joint angles of each tick (rad), shape (N, 6).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let data = self
            .steps
            .iter()
            .flat_map(|s| s.step.q.iter().copied())
            .collect();
        array(py, vec![self.steps.len(), 6], data)
    }

    /// The segment of each tick, an index into MOVE_PLACE_SEGMENTS, int64 shape (N,).
    #[getter]
    fn segment<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let data: Vec<i64> = self
            .steps
            .iter()
            .map(|s| i64::try_from(s.segment).unwrap_or(i64::MAX))
            .collect();
        PyArray1::from_vec(py, data)
    }

    /// d_SO3 of tool0 to the current segment's goal at each tick, shape (N,).
    #[getter]
    fn d_so3<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.column(py, |s| s.step.d_so3)
    }

    /// d_R3 of tool0 to the current segment's goal at each tick (m), shape (N,).
    #[getter]
    fn d_r3<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.column(py, |s| s.step.d_r3)
    }

    /// The gripper's errors at the start and the target, {"start": {"d_so3", "d_r3"},
    /// "target": {...}}, a goal not reached giving None (gst_1 and gst_2 of the table).
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        let errors = &self.summary.errors;
        for (key, error) in [("start", errors.start), ("target", errors.target)] {
            match error {
                Some(e) => dict.set_item(key, error_dict(py, e)?)?,
                None => dict.set_item(key, py.None())?,
            }
        }
        Ok(dict)
    }

    /// The reports of the segments that ran, in order.
    #[getter]
    fn segments(&self) -> Vec<PySegmentReport> {
        self.reports
            .iter()
            .map(|&inner| PySegmentReport { inner })
            .collect()
    }

    /// Whether all seven segments converged.
    #[getter]
    fn converged(&self) -> bool {
        self.summary.converged
    }

    /// Why the run stopped early, naming the segment ("segment 2 of 7 (above start -> start)
    /// aborted: …"); None when it converged.
    #[getter]
    fn failure(&self) -> Option<String> {
        self.summary.stopped.clone()
    }

    /// The method: "ik", "rr", "tj" or "dls".
    #[getter]
    fn method(&self) -> &'static str {
        self.task.method.name()
    }

    /// The preset the settings started from: "precise" or "course".
    #[getter]
    fn preset(&self) -> &'static str {
        self.preset.name()
    }

    /// How home was chosen: "average", "upright" or "best" (the option `home`).
    #[getter]
    fn home_rule(&self) -> &'static str {
        self.task.home.name()
    }

    /// How the Jacobian methods moved between configurations: "joint-path" or "direct".
    #[getter]
    fn free_motion(&self) -> &'static str {
        self.task.free_motion.name()
    }

    /// The controller settings in use (a fresh dict of the keyword names, rotation tolerance in
    /// radians), with "approach_height" and "line_speed".
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = settings_dict(py, &self.task.settings)?;
        dict.set_item("approach_height", self.task.approach_height)?;
        dict.set_item("line_speed", self.task.line_speed)?;
        Ok(dict)
    }

    /// The planned home configuration (rad), shape (6,), where the run starts and ends.
    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.home.as_slice())
    }

    /// Total number of ticks N.
    #[getter]
    fn steps(&self) -> usize {
        self.steps.len()
    }

    /// Total simulated time (s).
    #[getter]
    fn sim_time(&self) -> f64 {
        self.summary.sim_time
    }

    /// The largest horizontal distance of the gripper from the vertical lines over the vertical
    /// segments that ran (m), or None.
    #[getter]
    fn max_vertical_deviation(&self) -> Option<f64> {
        self.summary.max_vertical_deviation
    }

    /// The smallest manipulability measure over the run, or None without steps.
    #[getter]
    fn min_manipulability(&self) -> Option<f64> {
        self.summary.min_manipulability
    }

    /// Writes the run's MCAP log for Foxglove to `path` (str or os.PathLike), as
    /// `ur5 move-place --out` does: the scene, the arm and the gripper path on /tf,
    /// /scene/arm, /scene/path, the goal frames on /targets, the state of each tick on
    /// /ur5/state, the joints on /joint_states and the segment events on /events, protobuf
    /// messages with their schemas embedded.
    ///
    /// The file is written whole or not at all (a temporary file beside it, renamed over it),
    /// without the GIL. Raises OSError when the file cannot be written, the subclass of its
    /// errno with `filename` set to `path` (FileNotFoundError for a missing directory,
    /// PermissionError for an unwritable one, IsADirectoryError for a path naming no file);
    /// `path` is then left as it was.
    fn write_mcap(&self, py: Python<'_>, path: FsPath) -> PyResult<()> {
        let path = path.0;
        py.detach(|| {
            ur5_files::write_mcap(
                &path,
                &self.run_log(&self.robot).view(&self.reports),
                &self.steps,
            )
        })
        .map_err(|e| crate::files::log_error(&path, &e))
    }

    /// Writes the run's figure to `path` (str or os.PathLike) as a PNG of 1600×900 pixels, as
    /// `ur5 move-place --plot` does: the arm at the key moments of the task with the gripper's
    /// path and the goal frames in 3-D, and the errors of tool0 against the simulated time.
    ///
    /// Written whole or not at all, without the GIL; raises OSError as `write_mcap`.
    fn plot(&self, py: Python<'_>, path: FsPath) -> PyResult<()> {
        let path = path.0;
        py.detach(|| {
            ur5_files::write_plot(
                &path,
                &self.run_log(&self.robot),
                &self.steps,
                &self.reports,
            )
        })
        .map_err(|e| crate::files::plot_error(&path, &e))
    }

    /// Writes a URScript program to `path` (str or os.PathLike) that replays the run on a UR
    /// controller, as `ur5 move-place --urscript` does: a movej to the run's start at 0.2 rad/s,
    /// a servoj stream at the controller's period (0.008 s on CB3 arms, 0.002 s on the
    /// e-Series and later, resampled by a cubic B-spline where the run's tick differs) with
    /// `lookahead_time` (s, 0.03 to 0.2) and `gain` (100 to 2000), then stopj; a header
    /// comment states the task, method, robot, tool and limits. Try it in URSim first, then on
    /// the arm with the speed slider low.
    ///
    /// Raises Ur5Error, writing nothing, for a run that did not converge, one without
    /// acceleration and jerk limits (`max_joint_acceleration=`, `max_joint_jerk=`) or whose
    /// stream would break them, and options out of range; OSError as `write_mcap`. Written whole
    /// or not at all.
    #[pyo3(signature = (path, *, lookahead_time = 0.1, gain = 300.0))]
    fn to_urscript(
        &self,
        path: FsPath,
        #[pyo3(from_py_with = crate::real::real)] lookahead_time: f64,
        #[pyo3(from_py_with = crate::real::real)] gain: f64,
    ) -> PyResult<()> {
        crate::files::to_urscript(&path.0, &self.replay(), lookahead_time, gain)
    }

    /// Writes the commanded joints to `path` (str or os.PathLike) as CSV, as
    /// `ur5 move-place --csv` does: a header t, q1…q6, qd1…qd6, qdd1…qdd6 (s, rad, rad/s,
    /// rad/s²), the start at rest, then one row per tick. Written whole or not at all; raises
    /// OSError as `write_mcap`.
    fn to_csv(&self, path: FsPath) -> PyResult<()> {
        crate::files::to_csv(&path.0, &self.replay())
    }

    fn __len__(&self) -> usize {
        self.steps.len()
    }

    fn __repr__(&self) -> String {
        let summary = &self.summary;
        let converged = if summary.converged { "True" } else { "False" };
        let mut out = format!(
            "MovePlaceResult(method='{}', preset='{}', converged={converged}, steps={}, \
             sim_time={:.3}, home='{}', free_motion='{}')\nsegments:\n{}\n{}",
            self.task.method,
            self.preset,
            self.steps.len(),
            summary.sim_time,
            self.task.home,
            self.task.free_motion,
            summary.segment_table(),
            summary.errors
        );
        if let Some(stopped) = &summary.stopped {
            out.push_str(&format!("\nstopped: {stopped}\n"));
        }
        out.pop();
        out
    }
}
