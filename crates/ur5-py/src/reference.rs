//! Moving references for the controllers of the binding, and the rules a user writes in
//! Python: `Trajectory` (sampled poses), `Waypoints` (a Cartesian path at a speed),
//! `PoseFunction` (a callable t → pose) and the rule of `JacobianController`.
//!
//! A callable that raises (or returns something that is not a pose or a joint step) cannot
//! raise through the core's controller: its error is kept in the controller's [`Callbacks`],
//! the controller sees a value that is not finite and stops, and the class raises the error.

use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use ur5_core::control::{
    AbortReason, Polyline, Reference, Rule, RuleInput, Settings, Trajectory, ramp_duration,
    tick_times,
};
use ur5_core::nalgebra::{Matrix3, Rotation3, Translation3, Vector3};
use ur5_core::{Joints, Pose};

use crate::real::Real;
use crate::{array, core_error, error, joints, pose, pose_array, poses, read, wrong_shape};

/// The first error a Python callable of a controller raised, shared by the controller's
/// reference and rule and raised by the controller's class.
#[derive(Debug, Clone, Default)]
pub(crate) struct Callbacks(Arc<Mutex<Option<PyErr>>>);

impl Callbacks {
    /// Keeps `e` unless an earlier error is kept.
    fn keep(&self, e: PyErr) {
        if let Ok(mut slot) = self.0.lock()
            && slot.is_none()
        {
            *slot = Some(e);
        }
    }

    /// The error kept, if any (taken).
    pub(crate) fn take(&self) -> Option<PyErr> {
        self.0.lock().ok().and_then(|mut slot| slot.take())
    }
}

/// A pose that is not finite: what a failed callable hands the controller, which stops on it.
fn not_finite() -> Pose {
    Pose::from_parts(
        Translation3::new(f64::NAN, f64::NAN, f64::NAN),
        Rotation3::identity(),
    )
}

// ---------------------------------------------------------------------------------------------
// The reference classes

/// A trajectory of sampled tool0 poses for a controller to follow (the gripper's for the
/// tasks' `reference` and `transfer`): `poses` (N, 4, 4) at
/// `times` (N,) seconds from the start of the run (finite, at least 0, strictly increasing).
/// Between samples the pose moves along the SE(3) geodesic, g(t) = gₖ·exp(s·log(gₖ⁻¹gₖ₊₁)),
/// s = (t − tₖ)/(tₖ₊₁ − tₖ) (the screw motion at a constant body twist); the first pose is held
/// before the first time, the last from the last time on (the reference's end). Raises
/// Ur5Error naming the argument for invalid input.
#[pyclass(frozen, name = "Trajectory", module = "ur5")]
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct PyTrajectory {
    inner: Trajectory,
}

#[pymethods]
impl PyTrajectory {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "Trajectory", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("Trajectory", state)
    }

    #[new]
    fn new(times: &Bound<'_, PyAny>, poses: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (shape, times) = read(times, "times")?;
        if shape.len() != 1 {
            return Err(wrong_shape("times", "(N,)", &shape));
        }
        let poses = self::poses(poses, "poses")?;
        if poses.len() != times.len() {
            return Err(error(format!(
                "poses: {} poses for {} times, expected one per time",
                poses.len(),
                times.len()
            )));
        }
        let inner = Trajectory::new(times, poses).map_err(|e| error(format!("times: {e}")))?;
        Ok(Self { inner })
    }

    /// The trajectory in the CSV file at `path`, the form `ur5 trace --reference` reads: one
    /// timed gripper pose per line, `t,x,y,z,rx,ry,rz` (seconds from the start, then the pose
    /// in base as the teach pendant shows it, metres and a rotation vector in radians;
    /// `t, p[x, y, z, rx, ry, rz]` reads the same); `#` starts a comment. A file that cannot be
    /// read raises the OSError of its errno; one that is not UTF-8 text or not such a
    /// trajectory raises Ur5Error naming the file and the line.
    #[staticmethod]
    fn read_csv(path: crate::text::FsPath) -> PyResult<Self> {
        let path = path.0;
        let shown = path.display();
        let bytes = crate::read_capped(&path, ur5_core::task::MAX_OUTLINE_BYTES)?;
        let text = String::from_utf8(bytes)
            .map_err(|e| error(format!("path: {shown}: not UTF-8 text ({e})")))?;
        let inner = ur5_core::task::trajectory_from_csv_str(&text).map_err(|e| {
            error(format!(
                "path: {shown}: {}",
                crate::trace::outline_problem(&e)
            ))
        })?;
        Ok(Self { inner })
    }

    /// The sample times (s), shape (N,).
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        array(
            py,
            vec![self.inner.times().len()],
            self.inner.times().to_vec(),
        )
    }

    /// The sampled poses, shape (N, 4, 4).
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let poses = self.inner.poses();
        let mut data = vec![0.0; poses.len() * 16];
        for (g, out) in poses.iter().zip(data.as_chunks_mut::<16>().0) {
            crate::write_pose(out, g);
        }
        array(py, vec![poses.len(), 4, 4], data)
    }

    /// When the trajectory ends: its last time (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.end_time()
    }

    /// The pose (4, 4) at time `t` (s).
    fn pose<'py>(&self, py: Python<'py>, t: Real) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        pose_array(py, &self.inner.pose(t.get()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Trajectory({} poses, {:.3} s)",
            self.inner.times().len(),
            self.inner.end_time()
        )
    }
}

/// A Cartesian path of tool0 through `points` (N, 3) in base (at least two), at `speed` (m/s)
/// along its straight edges, turning sharply at the corners, with the fixed orientation
/// `rotation` (3, 3; default pointing down, tool0's z along −z of base); of the gripper (the
/// robot's tool) for the tasks' `reference` and `transfer`. Within acceleration or jerk limits
/// (the default) a controller or task runs it stopping at each corner over the limits' ramps,
/// which takes longer than `duration`. Raises Ur5Error
/// naming the argument for invalid input.
#[pyclass(frozen, name = "Waypoints", module = "ur5")]
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct PyWaypoints {
    inner: Polyline,
}

#[pymethods]
impl PyWaypoints {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "Waypoints", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("Waypoints", state)
    }

    #[new]
    #[pyo3(signature = (points, speed, rotation = None))]
    fn new(
        points: &Bound<'_, PyAny>,
        speed: Real,
        rotation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (shape, data) = read(points, "points")?;
        if !matches!(shape[..], [_, 3]) {
            return Err(wrong_shape("points", "(N, 3)", &shape));
        }
        let corners = data
            .chunks_exact(3)
            .map(Vector3::from_column_slice)
            .collect();
        let rotation = match rotation {
            Some(r) => Rotation3::from_matrix_unchecked(crate::rotation(r, "rotation")?),
            None => Rotation3::from_matrix_unchecked(Matrix3::from_diagonal(&Vector3::new(
                1.0, -1.0, -1.0,
            ))),
        };
        let inner = Polyline::new(corners, rotation, speed.get()).map_err(|e| {
            let message = e.to_string();
            match message.strip_prefix("outline: ") {
                Some(rest) => error(format!("points: {rest}")),
                None if message.starts_with("speed") => error(message),
                None => core_error(e),
            }
        })?;
        Ok(Self { inner })
    }

    /// The points (N, 3).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let corners = self.inner.corners();
        let data = corners.iter().flat_map(|c| [c.x, c.y, c.z]).collect();
        array(py, vec![corners.len(), 3], data)
    }

    /// The time the path takes (s): its length over the speed.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.end_time()
    }

    /// The pose (4, 4) at time `t` (s).
    fn pose<'py>(&self, py: Python<'py>, t: Real) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        pose_array(py, &self.inner.pose(t.get()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Waypoints({} points, {:.4} m, {:.3} s)",
            self.inner.corners().len(),
            self.inner.length(),
            self.inner.end_time()
        )
    }
}

/// A reference given by a Python callable: `function(t)` returns the tool0 pose (4, 4) in
/// base (the gripper's for the tasks' `reference` and `transfer`) at time t (s), called at every tick from 0 to `duration` (s, finite and at least 0;
/// the reference holds `function(duration)` from then on, where the controller converges).
/// An exception the function raises, or a value that is not a rigid transform, stops the
/// controller and is raised from its iteration (Ur5Error "goal: function(t=…): …" for a
/// wrong value), or from the controller's constructor, which asks for the poses at 0 and at
/// `duration`.
#[pyclass(frozen, name = "PoseFunction", module = "ur5")]
pub(crate) struct PyPoseFunction {
    function: Arc<Py<PyAny>>,
    duration: f64,
}

#[pymethods]
impl PyPoseFunction {
    /// Pickling and copying: the class and its arguments (the function must pickle too).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, FunctionArgs)> {
        let me = slf.get();
        let function = me.function.clone_ref(slf.py());
        Ok((slf.get_type().into_any(), (function, me.duration)))
    }

    #[new]
    fn new(function: &Bound<'_, PyAny>, duration: Real) -> PyResult<Self> {
        if !function.is_callable() {
            return Err(error("function: expected a callable t -> pose"));
        }
        let duration = duration.get();
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(error(format!(
                "duration: got {duration}, it must be finite and at least 0"
            )));
        }
        Ok(Self {
            function: Arc::new(function.clone().unbind()),
            duration,
        })
    }

    /// The time the reference moves (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.duration
    }

    /// The pose (4, 4) at time `t` (s): the function's, checked.
    fn pose<'py>(&self, py: Python<'py>, t: Real) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        pose_array(
            py,
            &call_pose(py, &self.function, t.get().min(self.duration), "goal")?,
        )
    }
}

/// The arguments of PoseFunction: the function and the duration.
type FunctionArgs = (Py<PyAny>, f64);

/// The checked pose `function(t)`, of the argument `name` (for errors).
fn call_pose(py: Python<'_>, function: &Py<PyAny>, t: f64, name: &'static str) -> PyResult<Pose> {
    let value = function.call1(py, (t,))?;
    pose(value.bind(py), name).map_err(|e| {
        let message = e.value(py).to_string();
        let rest = message
            .strip_prefix(&format!("{name}: "))
            .unwrap_or(&message);
        error(format!("{name}: function(t={t}): {rest}"))
    })
}

/// What a task traces of the `reference` argument: a Trajectory, or Waypoints' path.
pub(crate) enum Traced {
    /// Poses at their own timing.
    Trajectory(Trajectory),
    /// A path at a speed with a fixed orientation.
    Waypoints(Polyline),
}

impl Traced {
    /// The reference argument `name` of a task: a Trajectory, Waypoints, or a PoseFunction
    /// sampled at the ticks k·`dt` with the last sample at its end (the times at which the
    /// task's controller asks for it); an error the function raises is raised here, before any
    /// motion. A function of more than `cap` ticks is refused before it is called.
    pub(crate) fn from_arg(
        py: Python<'_>,
        reference: &Bound<'_, PyAny>,
        dt: f64,
        cap: usize,
        name: &'static str,
    ) -> PyResult<Self> {
        if let Ok(t) = reference.cast::<PyTrajectory>() {
            return Ok(Self::Trajectory(t.get().inner.clone()));
        }
        if let Ok(w) = reference.cast::<PyWaypoints>() {
            return Ok(Self::Waypoints(w.get().inner.clone()));
        }
        let Ok(f) = reference.cast::<PyPoseFunction>() else {
            return Err(error(format!(
                "{name}: expected a Trajectory, Waypoints or PoseFunction, got {}",
                reference.get_type().name()?
            )));
        };
        let f = f.get();
        let times = sample_times(f.duration, dt, cap, name)?;
        let poses = times
            .iter()
            .map(|&t| call_pose(py, &f.function, t, name))
            .collect::<PyResult<Vec<_>>>()?;
        Trajectory::new(times, poses)
            .map(Self::Trajectory)
            .map_err(|e| error(format!("{name}: {e}")))
    }

    /// The trajectory of the reference `name` for a task with `settings`: a Trajectory as it
    /// is, Waypoints' path (stopping at each corner over the limits' ramps, [`Goal::within`])
    /// sampled at the ticks k·dt, the last sample at its end (where the controller asks for
    /// it), at most `max_task_steps` ticks.
    pub(crate) fn into_trajectory(
        self,
        settings: &Settings,
        name: &'static str,
    ) -> PyResult<Trajectory> {
        let (dt, cap) = (settings.dt, settings.max_task_steps);
        match self {
            Self::Trajectory(t) => Ok(t),
            Self::Waypoints(path) => {
                let path = path.with_ramp(ramp_duration(&settings.safety));
                let times = sample_times(path.end_time(), dt, cap, name)?;
                let poses = times.iter().map(|&t| path.pose(t)).collect();
                Trajectory::new(times, poses).map_err(|e| error(format!("{name}: {e}")))
            }
        }
    }
}

/// The ticks 0, dt, 2·dt, … of a reference `name` of `duration` (s), the last at its end (0
/// alone for a duration of 0); an error naming `max_task_steps` when that is more than `cap`
/// ticks.
fn sample_times(duration: f64, dt: f64, cap: usize, name: &str) -> PyResult<Vec<f64>> {
    if duration / dt > cap as f64 {
        return Err(error(format!(
            "{name}: {duration} s at dt = {dt} s takes more than max_task_steps = {cap} ticks"
        )));
    }
    if duration == 0.0 {
        return Ok(vec![0.0]);
    }
    Ok(std::iter::once(0.0)
        .chain(tick_times(duration, dt))
        .collect())
}

// ---------------------------------------------------------------------------------------------
// The reference a controller follows

/// A callable reference inside a controller, its errors kept in the controller's callbacks.
#[derive(Debug, Clone)]
pub(crate) struct FunctionReference {
    function: Arc<Py<PyAny>>,
    duration: f64,
    callbacks: Callbacks,
}

impl Reference for FunctionReference {
    fn pose(&self, t: f64) -> Pose {
        Python::attach(|py| {
            call_pose(py, &self.function, t.min(self.duration), "goal").unwrap_or_else(|e| {
                self.callbacks.keep(e);
                not_finite()
            })
        })
    }

    fn end_time(&self) -> f64 {
        self.duration
    }
}

/// What a controller of the binding heads for: a fixed pose or one of the references.
#[derive(Debug, Clone)]
pub(crate) enum Goal {
    Pose(Pose),
    Trajectory(Trajectory),
    Waypoints(Polyline),
    Function(FunctionReference),
}

impl Goal {
    /// The goal argument `goal`: a pose (4, 4), a Trajectory, Waypoints or a PoseFunction
    /// (whose errors go to `callbacks`).
    pub(crate) fn from_arg(goal: &Bound<'_, PyAny>, callbacks: &Callbacks) -> PyResult<Self> {
        if let Ok(t) = goal.cast::<PyTrajectory>() {
            return Ok(Self::Trajectory(t.get().inner.clone()));
        }
        if let Ok(w) = goal.cast::<PyWaypoints>() {
            return Ok(Self::Waypoints(w.get().inner.clone()));
        }
        if let Ok(f) = goal.cast::<PyPoseFunction>() {
            let f = f.get();
            return Ok(Self::Function(FunctionReference {
                function: f.function.clone(),
                duration: f.duration,
                callbacks: callbacks.clone(),
            }));
        }
        Ok(Self::Pose(pose(goal, "goal")?))
    }
}

impl Goal {
    /// The goal as a controller with `settings` follows it: Waypoints stop at each corner
    /// over the ramps of the settings' acceleration and jerk limits ([`ramp_duration`]; none
    /// without limits), as the tasks' paths do.
    pub(crate) fn within(self, settings: &Settings) -> Self {
        match self {
            Self::Waypoints(path) => {
                Self::Waypoints(path.with_ramp(ramp_duration(&settings.safety)))
            }
            goal => goal,
        }
    }
}

impl Reference for Goal {
    fn pose(&self, t: f64) -> Pose {
        match self {
            Self::Pose(g) => *g,
            Self::Trajectory(r) => r.pose(t),
            Self::Waypoints(r) => r.pose(t),
            Self::Function(r) => r.pose(t),
        }
    }

    fn end_time(&self) -> f64 {
        match self {
            Self::Pose(_) => 0.0,
            Self::Trajectory(r) => r.end_time(),
            Self::Waypoints(r) => r.end_time(),
            Self::Function(r) => r.end_time(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// A rule in Python

/// A rule given by a Python callable `rule(q, J, xi, feedforward)` → Δq (6,): the joint
/// configuration (6,), the body Jacobian (6, 6), the error twist (6,) and the reference's
/// motion over the tick as a body twist (6,).
#[derive(Debug)]
pub(crate) struct PyRule {
    pub(crate) function: Py<PyAny>,
    pub(crate) aborts_near_singularity: bool,
    pub(crate) callbacks: Callbacks,
}

impl PyRule {
    fn call(&self, py: Python<'_>, input: &RuleInput<'_>) -> PyResult<Joints> {
        let jacobian = input.jacobian.body();
        let j = array(py, vec![6, 6], jacobian.transpose().as_slice().to_vec())?;
        let value = self.function.call1(
            py,
            (
                PyArray1::from_slice(py, input.q.as_slice()),
                j,
                PyArray1::from_slice(py, input.xi.as_slice()),
                PyArray1::from_slice(py, input.feedforward.as_slice()),
            ),
        )?;
        joints(value.bind(py), "rule").map_err(|e| {
            let message = e.value(py).to_string();
            let rest = message.strip_prefix("rule: ").unwrap_or(&message);
            error(format!("rule: the value returned: {rest}"))
        })
    }
}

impl Rule for PyRule {
    fn delta(
        &mut self,
        input: &RuleInput<'_>,
        _settings: &Settings,
    ) -> Result<Joints, AbortReason> {
        Python::attach(|py| {
            self.call(py, input).map_err(|e| {
                self.callbacks.keep(e);
                AbortReason::NonFinite
            })
        })
    }

    fn aborts_near_singularity(&self) -> bool {
        self.aborts_near_singularity
    }
}
