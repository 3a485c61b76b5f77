//! The trace task: `trace(...)` places an outline (the built-in tree, a CSV file or an array of
//! points), plans and runs the trace (without the GIL) and returns a `TraceResult` with the
//! trajectory as arrays, the segment reports and the figures of merit of `ur5 trace`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ur5_core::control::{Method, Overrides, Preset, Settings};
use ur5_core::nalgebra::Vector3;
use ur5_core::task::{
    MAX_OUTLINE_BYTES, Outline, Plane, SegmentEnd, TRACE_SEGMENTS, TaskStep, Trace, TracePlan,
    TraceReport, tree,
};
use ur5_core::{Choice, Error, Joints, Robot};
use ur5_files::TraceLog;

use crate::control::{PyOutcome, apply, choice, max_steps, setting_error, step_count};
use crate::real::{Real, real};
use crate::reference::Traced;
use crate::text::{FsPath, Text};
use crate::{array, error, read, read_capped, vector3, wrong_shape};

/// Where the outline came from: the argument named in errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    Shape,
    Path,
    Points,
    Reference,
}

impl Source {
    fn as_str(self) -> &'static str {
        match self {
            Self::Shape => "shape",
            Self::Path => "path",
            Self::Points => "points",
            Self::Reference => "reference",
        }
    }
}

/// The problem of a core outline or reference error, without its `outline: ` or `reference: `
/// prefix.
pub(crate) fn outline_problem(e: &Error) -> String {
    let message = e.to_string();
    let problem = ["outline: ", "reference: "]
        .iter()
        .find_map(|prefix| message.strip_prefix(prefix));
    match problem {
        Some(rest) => rest.to_owned(),
        None => message,
    }
}

/// The outline in the CSV file at `path`. A file that cannot be read raises the OSError of its
/// errno (FileNotFoundError for a missing file); one that is not UTF-8 text or not an outline
/// raises Ur5Error naming the file and the line.
fn outline_from_file(path: &Path) -> PyResult<Outline> {
    let shown = path.display();
    let bytes = read_capped(path, MAX_OUTLINE_BYTES)?;
    let text = String::from_utf8(bytes)
        .map_err(|e| error(format!("path: {shown}: not UTF-8 text ({e})")))?;
    Outline::from_csv_str(&text)
        .map_err(|e| error(format!("path: {shown}: {}", outline_problem(&e))))
}

/// The outline of an (N, 2) array of drawing-plane points or an (N, 3) array of base points.
fn outline_from_points(obj: &Bound<'_, PyAny>) -> PyResult<Outline> {
    let (shape, data) = read(obj, "points")?;
    let outline = match shape[..] {
        [_, 2] => Outline::planar(
            &data
                .chunks_exact(2)
                .map(|p| [p[0], p[1]])
                .collect::<Vec<_>>(),
        ),
        [_, 3] => Outline::spatial(
            &data
                .chunks_exact(3)
                .map(|p| [p[0], p[1], p[2]])
                .collect::<Vec<_>>(),
        ),
        _ => return Err(wrong_shape("points", "(N, 2) or (N, 3)", &shape)),
    };
    outline.map_err(|e| error(format!("points: {}", outline_problem(&e))))
}

/// The outline to trace from the one source given (the tree when none is); `None` for a
/// reference, which [`reference_task`] traces.
fn outline(
    shape: Option<&str>,
    path: Option<PathBuf>,
    points: Option<&Bound<'_, PyAny>>,
    reference: bool,
) -> PyResult<(Option<Outline>, Source)> {
    match (shape, path, points, reference) {
        (None, Some(path), None, false) => Ok((Some(outline_from_file(&path)?), Source::Path)),
        (None, None, Some(points), false) => {
            Ok((Some(outline_from_points(points)?), Source::Points))
        }
        (None, None, None, true) => Ok((None, Source::Reference)),
        (None | Some("tree"), None, None, false) => Ok((Some(tree()), Source::Shape)),
        (Some(name), None, None, false) => {
            Err(error(format!("shape: expected 'tree', got '{name}'")))
        }
        (shape, path, points, reference) => {
            let given: Vec<&str> = [
                ("shape", shape.is_some()),
                ("path", path.is_some()),
                ("points", points.is_some()),
                ("reference", reference),
            ]
            .into_iter()
            .filter_map(|(name, given)| given.then_some(name))
            .collect();
            Err(error(format!(
                "shape, path, points, reference: give at most one of them, got {}",
                given.join(" and ")
            )))
        }
    }
}

/// The trace of the `reference` argument by `method`: a Trajectory or a sampled PoseFunction
/// at its own timing ([`Trace::following`]), Waypoints as base points at their speed and
/// rotation. The placement of a planar outline does not apply to it; `speed` is the approach
/// lines' (a Trajectory's, a PoseFunction's) and is the Waypoints' own for Waypoints.
fn reference_task(
    py: Python<'_>,
    reference: &Bound<'_, PyAny>,
    method: Method,
    settings: &Settings,
    placement: [(&str, bool); 3],
    speed: Option<f64>,
) -> PyResult<Trace> {
    if let Some((name, _)) = placement.iter().find(|(_, given)| *given) {
        return Err(error(format!(
            "{name}: not used with a reference, whose poses are in base and open"
        )));
    }
    let refused = |e: Error| error(format!("reference: {}", outline_problem(&e)));
    let (dt, cap) = (settings.dt, settings.max_task_steps);
    let mut task = match Traced::from_arg(py, reference, dt, cap, "reference")? {
        Traced::Trajectory(r) => Trace::following(r, method).map_err(refused)?,
        Traced::Waypoints(path) => {
            if speed.is_some() {
                return Err(error("speed: Waypoints carry their own speed"));
            }
            let points: Vec<[f64; 3]> = path.corners().iter().map(|&p| p.into()).collect();
            let mut task = Trace::new(Outline::spatial(&points).map_err(refused)?, false, method);
            task.orientation = Some(*path.rotation());
            task.speed = path.speed();
            task
        }
    };
    if let Some(speed) = speed {
        task.speed = speed;
    }
    Ok(task)
}

/// A core error of planning or starting the trace, prefixed with the arguments at fault: the
/// outline's source (with the placement for a planar outline) for points that cannot be traced
/// or no safe home, `approach_distance` for an unsafe approach or retreat pose.
fn trace_error(e: Error, source: Source, planar: bool) -> PyErr {
    let outline = if planar {
        format!("{}, plane, origin, scale", source.as_str())
    } else {
        source.as_str().to_owned()
    };
    match &e {
        Error::OutlineUnreachable { .. } => error(format!("{outline}: {e}")),
        Error::ReferenceUnreachable { .. } => error(format!("{}: {e}", source.as_str())),
        Error::Outline { .. } => error(format!("{}: {}", source.as_str(), outline_problem(&e))),
        Error::Unplannable { reason }
            if reason.starts_with("the approach pose")
                || reason.starts_with("the retreat pose") =>
        {
            error(format!("approach_distance: {e}"))
        }
        Error::Unplannable { .. } => error(format!("{outline}: {e}")),
        _ => setting_error(e),
    }
}

/// Traces an outline with the gripper tip, its orientation held fixed: from home to an approach
/// pose backed off from the first point, straight in, along the outline at a constant speed
/// with sharp corners, straight back out from the last point, and home again. Or traces a
/// moving reference of your own the same way (`reference`).
///
/// The outline (give at most one): `path`, a CSV file of `x,y` (drawing plane) or `x,y,z`
/// (base) lines in metres (`#` comments, blank lines skipped); `points`, an (N, 2) or (N, 3)
/// array; `shape`, "tree" (the built-in Christmas tree, also when none is given). `closed`:
/// whether the last point joins the first (None: True for the tree, False otherwise). A planar
/// outline is placed by `plane` ("xz", "yz" or "xy"), `origin` (3,) and `scale` (None: the
/// tree's place and size for `robot`, (0, −0.45, 0.15) m and 1 on the UR5; `Trace::tree_for` in
/// the Rust docs gives the rule for other models); base-frame points are used as they are. The gripper's z axis (the pen) stays
/// perpendicular to the plane, pointing away from the base (along −y for base points).
///
/// `reference` (instead of an outline): gripper poses (the robot's tool, like the outline) in
/// base as a Trajectory or a PoseFunction, traced at its own timing from t = 0 at its first
/// pose (a PoseFunction is called at every tick before any motion; what it raises is raised
/// then), approached and left along the pen (z) axis of its first and last poses; or
/// Waypoints, traced like base `points` at the Waypoints' speed with their rotation. The
/// figures of merit are then the tip's distance and angle from where the reference is at each
/// tick; `outline` holds its samples' positions (at most 100,000). `plane`, `closed`, `origin`
/// and `scale` do not apply.
/// With acceleration or jerk limits a reference should start and end at rest: "ik" commands it
/// as timed and refuses it before any motion where that passes a limit (Ur5Error).
///
/// `method`: "ik", "rr" (resolved rate, the default), "tj" or "dls"; `speed` the tool speed
/// along the outline and the approach lines (m/s; None: 0.05, 0.005 for "tj");
/// `approach_distance` (m, 0.05). `preset`, `gain`, `dt`, `position_tolerance`,
/// `rotation_tolerance`, `max_steps` (per segment), `max_joint_speed`,
/// `max_joint_acceleration`, `max_joint_jerk`, `singularity_threshold`, `floor_margin`, `robot`
/// (None: the UR5) as for move_place.
///
/// Invalid inputs raise Ur5Error (a malformed CSV file naming the line, an outline partly out
/// of reach listing its 1-based points, before any motion); a file that cannot be opened raises
/// its OSError (FileNotFoundError when missing). A run that stops on the way returns normally
/// with `converged` False. The run takes place without the GIL.
#[pyfunction]
#[pyo3(signature = (
    path = None, *, shape = None, points = None, reference = None, closed = None,
    plane = Text::from("xz"),
    origin = None, scale = None, method = Text::from("rr"), speed = None,
    approach_distance = 0.05, preset = Text::from("precise"),
    gain = None, dt = None, position_tolerance = None, rotation_tolerance = None,
    max_steps = None, max_task_steps = None, max_joint_speed = None,
    max_joint_acceleration = None, max_joint_jerk = None, singularity_threshold = None,
    floor_margin = None, robot = None
), text_signature = "(path=None, *, shape=None, points=None, reference=None, closed=None, \
    plane='xz', \
    origin=None, scale=None, method='rr', speed=None, approach_distance=0.05, \
    preset='precise', gain=None, dt=None, position_tolerance=None, rotation_tolerance=None, \
    max_steps=None, max_task_steps=None, max_joint_speed=None, max_joint_acceleration=None, \
    max_joint_jerk=None, singularity_threshold=None, floor_margin=None, robot=None)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn trace(
    py: Python<'_>,
    path: Option<FsPath>,
    shape: Option<Text>,
    points: Option<&Bound<'_, PyAny>>,
    reference: Option<&Bound<'_, PyAny>>,
    closed: Option<bool>,
    plane: Text,
    origin: Option<&Bound<'_, PyAny>>,
    scale: Option<Real>,
    method: Text,
    speed: Option<Real>,
    #[pyo3(from_py_with = real)] approach_distance: f64,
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
    robot: Option<&Bound<'_, crate::PyRobot>>,
) -> PyResult<PyTraceResult> {
    let robot = robot.map_or_else(Robot::ur5, |r| r.get().inner.clone());
    let method: Method = choice(&method, "method")?;
    let plane: Plane = choice(&plane, "plane")?;
    let origin = origin.map(|o| vector3(o, "origin")).transpose()?;
    let (outline, source) = self::outline(
        shape.as_deref(),
        path.map(|p| p.0),
        points,
        reference.is_some(),
    )?;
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
    let mut task = match (outline, reference) {
        (Some(outline), _) => {
            let closed = closed.unwrap_or(source == Source::Shape);
            // Planned only when a default is needed (it tries the tree's placements).
            let defaults = std::cell::LazyCell::new(|| Trace::tree_for(&robot, method));
            let mut task = Trace::new(outline, closed, method);
            task.plane = plane;
            task.origin = origin.unwrap_or_else(|| defaults.origin);
            task.scale = scale.map_or_else(|| defaults.scale, Real::get);
            if let Some(speed) = speed {
                task.speed = speed.get();
            }
            task
        }
        (None, Some(reference)) => reference_task(
            py,
            reference,
            method,
            &settings,
            [
                ("closed", closed.is_some()),
                ("origin", origin.is_some()),
                ("scale", scale.is_some()),
            ],
            speed.map(Real::get),
        )?,
        (None, None) => return Err(error("reference: none given")),
    };
    let planar = task.outline.is_planar();
    task.approach_distance = approach_distance;
    task.settings = settings;
    let ran = py.detach(|| -> Result<PyTraceResult, Error> {
        let mut run = task.run(&robot)?;
        let steps: Vec<TaskStep> = run.by_ref().collect();
        let corners = task.outline.place(task.plane, &task.origin, task.scale);
        Ok(PyTraceResult {
            robot: robot.clone(),
            preset,
            home: run.plan().home,
            plan: run.plan().clone(),
            corners,
            steps,
            report: run.report(),
            task,
        })
    });
    ran.map_err(|e| trace_error(e, source, planar))
}

/// The built-in Christmas tree: 25 corners of a closed polygon in the drawing plane (m), x to
/// the right, y up, the trunk's foot centred on the origin, 0.305 m high; shape (25, 2).
#[pyfunction]
pub(crate) fn tree_outline(py: Python<'_>) -> PyResult<Bound<'_, PyArrayDyn<f64>>> {
    let outline = tree();
    let data = outline.points().iter().flat_map(|p| [p.x, p.y]).collect();
    array(py, vec![outline.len(), 2], data)
}

// ---------------------------------------------------------------------------------------------
// Segment reports

/// How one segment of the trace ended.
///
/// Attributes: `index` (0…4), `name` (e.g. "outline"), `outcome` (an Outcome; its errors are
/// tool0's to the segment's tool0 goal), `steps`, `sim_time` (simulated seconds).
#[pyclass(frozen, name = "TraceSegment", module = "ur5")]
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct PyTraceSegment {
    inner: SegmentEnd,
}

#[pymethods]
impl PyTraceSegment {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "TraceSegment", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("TraceSegment", state)
    }

    /// The segment's index, 0…4, as in TraceResult.segment.
    #[getter]
    fn index(&self) -> usize {
        self.inner.segment
    }

    /// The segment's name, e.g. "outline".
    #[getter]
    fn name(&self) -> &'static str {
        TRACE_SEGMENTS[self.inner.segment]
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

    fn __repr__(&self) -> String {
        format!(
            "TraceSegment(index={}, name='{}', steps={}, sim_time={:.3}, outcome='{}')",
            self.inner.segment,
            TRACE_SEGMENTS[self.inner.segment],
            self.inner.finish.steps,
            self.inner.sim_time,
            self.inner.finish.outcome
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Result

/// The result of trace: the trajectory, the segment reports and the figures of merit.
///
/// Arrays (fresh copies, one row per control tick, N in all): `t` (N,) seconds from the start
/// of the task, `q` (N, 6) joint angles, `segment` (N,) int64 index into TRACE_SEGMENTS, `tip`
/// (N, 3) the gripper tip in base; `outline` (M, 3) the outline's points placed in base. The
/// figures of merit, over the outline segment: `max_deviation` and `rms_deviation` (m, the tip's
/// distance from the outline), `max_rot_error` (rad, from the fixed orientation). Also
/// `segments` (list of TraceSegment, those that ran), `converged`, `failure`, `method`,
/// `preset`, `settings`, `plane`, `closed`, `home` (6,), `steps` (N), `sim_time`, `points` (M).
/// `to_dict()` gives the figures of merit under the JSON keys of `ur5 trace`; `write_mcap(path)`
/// and `plot(path)` write the log and the figure of `ur5 trace --out --plot`.
#[pyclass(frozen, name = "TraceResult", module = "ur5")]
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct PyTraceResult {
    robot: Robot,
    preset: Preset,
    task: Trace,
    home: Joints,
    plan: TracePlan,
    corners: Vec<Vector3<f64>>,
    steps: Vec<TaskStep>,
    report: TraceReport,
}

impl PyTraceResult {
    /// The run for a UR controller.
    fn replay(&self) -> ur5_files::Replay<'_> {
        ur5_files::Replay {
            robot: &self.robot,
            task: "trace",
            method: self.task.method,
            settings: &self.task.settings,
            start: self.home,
            steps: &self.steps,
            converged: self.report.converged,
        }
    }

    /// What the log and the figure show besides the steps, of `robot` (the UR5 that ran).
    fn trace_log<'a>(&'a self, robot: &'a Robot) -> TraceLog<'a> {
        TraceLog {
            robot,
            trace: &self.task,
            plan: &self.plan,
            method: self.task.method.name(),
        }
    }
}

/// A length in millimetres for the repr.
fn mm(x: f64) -> String {
    format!("{:.4} mm", x * 1e3)
}

#[pymethods]
impl PyTraceResult {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "TraceResult", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("TraceResult", state)
    }

    /// Time of each tick from the start of the task (s), shape (N,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        array(
            py,
            vec![self.steps.len()],
            self.steps.iter().map(|s| s.step.t).collect(),
        )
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

    /// The segment of each tick, an index into TRACE_SEGMENTS, int64 shape (N,).
    #[getter]
    fn segment<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let data: Vec<i64> = self
            .steps
            .iter()
            .map(|s| i64::try_from(s.segment).unwrap_or(i64::MAX))
            .collect();
        PyArray1::from_vec(py, data)
    }

    /// The tool tip (the robot's tool centre point, by default the gripper's) in base at each
    /// tick (m), shape (N, 3).
    #[getter]
    fn tip<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let data = self
            .steps
            .iter()
            .flat_map(|s| {
                let p = self.robot.tool_pose(&s.step.pose).translation.vector;
                [p.x, p.y, p.z]
            })
            .collect();
        array(py, vec![self.steps.len(), 3], data)
    }

    /// The outline's points placed in base (m), shape (M, 3); a closed outline joins the last
    /// back to the first.
    #[getter]
    fn outline<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let data = self.corners.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        array(py, vec![self.corners.len(), 3], data)
    }

    /// The reports of the segments that ran, in order.
    #[getter]
    fn segments(&self) -> Vec<PyTraceSegment> {
        self.report
            .segments
            .iter()
            .map(|&inner| PyTraceSegment { inner })
            .collect()
    }

    /// Whether all five segments converged.
    #[getter]
    fn converged(&self) -> bool {
        self.report.converged
    }

    /// Why the run stopped early, naming the segment ("segment 3 of 5 (outline) aborted: …");
    /// None when it converged.
    #[getter]
    fn failure(&self) -> Option<String> {
        self.report.stopped.clone()
    }

    /// The largest distance of the gripper tip from the outline over the outline segment (m).
    #[getter]
    fn max_deviation(&self) -> f64 {
        self.report.max_deviation
    }

    /// The root-mean-square distance of the gripper tip from the outline over the outline
    /// segment's ticks (m).
    #[getter]
    fn rms_deviation(&self) -> f64 {
        self.report.rms_deviation
    }

    /// The largest angle between the gripper's orientation and the fixed one over the outline
    /// segment (rad).
    #[getter]
    fn max_rot_error(&self) -> f64 {
        self.report.max_rot_error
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

    /// The controller settings in use (a fresh dict of the keyword names, rotation tolerance in
    /// radians), with "speed", "approach_distance" and "scale".
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = crate::control::settings_dict(py, &self.task.settings)?;
        dict.set_item("speed", self.task.speed)?;
        dict.set_item("approach_distance", self.task.approach_distance)?;
        dict.set_item("scale", self.task.scale)?;
        Ok(dict)
    }

    /// The drawing plane: "xz", "yz" or "xy" (unused for base-frame points).
    #[getter]
    fn plane(&self) -> &'static str {
        self.task.plane.name()
    }

    /// Whether the outline was closed (the last point joined back to the first).
    #[getter]
    fn closed(&self) -> bool {
        self.task.closed
    }

    /// The planned home configuration (rad), shape (6,), where the run starts and ends.
    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.home.as_slice())
    }

    /// Total number of ticks N.
    #[getter]
    fn steps(&self) -> usize {
        self.report.steps
    }

    /// Total simulated time (s).
    #[getter]
    fn sim_time(&self) -> f64 {
        self.report.sim_time
    }

    /// The number of points of the outline, M.
    #[getter]
    fn points(&self) -> usize {
        self.task.outline.len()
    }

    /// The figures of merit under the JSON keys of `ur5 trace`: "method", "converged",
    /// "points", "steps", "sim_time", "max_deviation", "rms_deviation", "max_rot_error"
    /// (metres and radians).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("method", self.task.method.name())?;
        dict.set_item("converged", self.report.converged)?;
        dict.set_item("points", self.task.outline.len())?;
        dict.set_item("steps", self.report.steps)?;
        dict.set_item("sim_time", self.report.sim_time)?;
        dict.set_item("max_deviation", self.report.max_deviation)?;
        dict.set_item("rms_deviation", self.report.rms_deviation)?;
        dict.set_item("max_rot_error", self.report.max_rot_error)?;
        Ok(dict)
    }

    /// Writes the trace's MCAP log for Foxglove to `path` (str or os.PathLike), as
    /// `ur5 trace --out` does: the scene, the arm and the gripper path with the desired outline
    /// on /tf, /scene/arm, /scene/path, the goal frames on /targets, the state of each tick on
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
                &self.trace_log(&self.robot).view(&self.report),
                &self.steps,
            )
        })
        .map_err(|e| crate::files::log_error(&path, &e))
    }

    /// Writes the trace's figure to `path` (str or os.PathLike) as a PNG of 1600×900 pixels, as
    /// `ur5 trace --plot` does: the desired outline and the tip's path in the drawing plane,
    /// and the arm with the outline in 3-D.
    ///
    /// Written whole or not at all, without the GIL; raises OSError as `write_mcap`.
    fn plot(&self, py: Python<'_>, path: FsPath) -> PyResult<()> {
        let path = path.0;
        py.detach(|| {
            ur5_files::write_trace_plot(
                &path,
                &self.trace_log(&self.robot),
                &self.steps,
                &self.report,
            )
        })
        .map_err(|e| crate::files::plot_error(&path, &e))
    }

    /// Writes a URScript program to `path` (str or os.PathLike) that replays the run on a UR
    /// controller, as `ur5 trace --urscript` does: a movej to the run's start at 0.2 rad/s,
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
    /// `ur5 trace --csv` does: a header t, q1…q6, qd1…qd6, qdd1…qdd6 (s, rad, rad/s,
    /// rad/s²), the start at rest, then one row per tick. Written whole or not at all; raises
    /// OSError as `write_mcap`.
    fn to_csv(&self, path: FsPath) -> PyResult<()> {
        crate::files::to_csv(&path.0, &self.replay())
    }

    fn __len__(&self) -> usize {
        self.steps.len()
    }

    fn __repr__(&self) -> String {
        let r = &self.report;
        let converged = if r.converged { "True" } else { "False" };
        let mut out = format!(
            "TraceResult(method='{}', preset='{}', converged={converged}, points={}, steps={}, \
             sim_time={:.3})\n",
            self.task.method,
            self.preset,
            self.task.outline.len(),
            r.steps,
            r.sim_time
        );
        let _ = write!(out, "segments:\n{}", r.segment_table());
        let _ = writeln!(
            out,
            "\nmax_deviation {}, rms_deviation {}, max_rot_error {:.4e} rad",
            mm(r.max_deviation),
            mm(r.rms_deviation),
            r.max_rot_error
        );
        if let Some(failure) = &r.stopped {
            let _ = write!(out, "\nstopped: {failure}\n");
        }
        out.pop();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outline_problems_drop_the_prefix() {
        let e = Outline::from_csv_str("0,0\n1,x\n").unwrap_err();
        assert_eq!(outline_problem(&e), "line 2: `x` is not a number");
        let e =
            ur5_core::task::trajectory_from_csv_str("0,0,0,0,0,0,0\n1,x,0,0,0,0,0\n").unwrap_err();
        assert_eq!(outline_problem(&e), "line 2: `x` is not a number");
    }

    #[test]
    fn lengths_show_in_millimetres() {
        assert_eq!(mm(0.000_25), "0.2500 mm");
        assert_eq!(mm(0.0024), "2.4000 mm");
    }
}
