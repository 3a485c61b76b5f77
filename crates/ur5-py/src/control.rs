//! The controllers as Python iterators of `Step`s, each ending with an `Outcome`.
//!
//! Options are keyword-only; `None` keeps the value of the preset (`Settings::precise` or
//! `Settings::course` of the controller's method). A setting out of range raises `Ur5Error`
//! whose message starts with the keyword (`gain: got -1, it must be finite and positive`).

use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ur5_core::control::{
    AbortReason, CartesianLine, Controller, DampedLeastSquares, Damping, Finish,
    JacobianController, JointMove, Method, Outcome, Overrides, ResolvedRate, Settings, Step,
    StepSize, TransposeJacobian,
};
use ur5_core::{Choice, Error, Robot};

use crate::real::{Real, real};
use crate::reference::{Callbacks, Goal, PyRule};
use crate::text::Text;
use crate::{PyRobot, core_error, error, joints, pose, pose_array};

// ---------------------------------------------------------------------------------------------
// Settings

/// A core error with the setting it names turned into the keyword argument that carries it:
/// `max joint speed is 0, it must be …` becomes `max_joint_speed: got 0, it must be …`.
pub(crate) fn setting_error(e: Error) -> PyErr {
    match e {
        Error::InvalidSetting {
            name,
            value,
            requirement,
        } => error(format!(
            "{}: got {}, it must be {requirement}",
            name.replace(' ', "_"),
            number(value)
        )),
        other => core_error(other),
    }
}

/// A number for a message: [`ur5_core::error::short`], at most six significant digits.
pub(crate) fn number(x: f64) -> String {
    ur5_core::error::short(x)
}

/// The value of the named choice `T` whose word is `word`, the keyword argument `keyword`.
pub(crate) fn choice<T: Choice>(word: &str, keyword: &str) -> PyResult<T> {
    T::from_name(word).map_err(|e| match e {
        Error::UnknownChoice { got, expected, .. } => {
            error(format!("{keyword}: expected {expected}, got '{got}'"))
        }
        other => core_error(other),
    })
}

/// The settings preset named `name` for `method`.
pub(crate) fn preset(name: &str, method: Method) -> PyResult<Settings> {
    Ok(Settings::preset(choice(name, "preset")?, method))
}

/// `max_steps` as given: a positive integer.
pub(crate) fn max_steps(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    step_count(obj, "max_steps")
}

/// A step budget as given, the keyword argument `keyword`: a positive integer.
pub(crate) fn step_count(obj: Option<&Bound<'_, PyAny>>, keyword: &str) -> PyResult<Option<usize>> {
    let Some(obj) = obj else {
        return Ok(None);
    };
    match obj.extract::<i64>() {
        Ok(n) if n > 0 => Ok(Some(usize::try_from(n).unwrap_or(usize::MAX))),
        Ok(n) => Err(error(format!("{keyword}: got {n}, it must be positive"))),
        Err(_) => Err(error(format!(
            "{keyword}: expected a positive integer (at most 2**63 - 1), got {}",
            obj.repr()?
        ))),
    }
}

/// `base` with the keyword options given, validated; a setting out of range names its keyword.
pub(crate) fn apply(overrides: &Overrides, base: Settings) -> PyResult<Settings> {
    overrides.apply(base).map_err(setting_error)
}

/// The settings as a dict of the keyword names (rotation tolerance in radians).
pub(crate) fn settings_dict<'py>(py: Python<'py>, s: &Settings) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("gain", s.gain)?;
    dict.set_item("dt", s.dt)?;
    dict.set_item("position_tolerance", s.position_tolerance)?;
    dict.set_item("rotation_tolerance", s.rotation_tolerance)?;
    dict.set_item("max_steps", s.max_steps)?;
    dict.set_item("max_joint_speed", s.safety.max_joint_speed)?;
    dict.set_item("max_joint_acceleration", s.safety.max_joint_acceleration)?;
    dict.set_item("max_joint_jerk", s.safety.max_joint_jerk)?;
    dict.set_item("singularity_threshold", s.safety.singularity_threshold)?;
    dict.set_item("floor_margin", s.safety.floor_margin)?;
    Ok(dict)
}

// ---------------------------------------------------------------------------------------------
// Step

/// One control tick: the configuration reached at time `t` and how far it is from the goal.
///
/// Attributes: `t` (s since the controller started), `q` (joint angles, rad, (6,)), `qd` (joint
/// velocity over the tick, rad/s, (6,)), `qdd` (its change from the previous tick over dt,
/// rad/s², (6,)), `pose` (tool0 in base, (4, 4)), `xi` (error twist
/// ξ = (log(g_d⁻¹ g))^∨ to the goal at `t`, (v, ω), (6,)), `d_so3` and `d_r3` (m) to the goal,
/// and the manipulability of the body Jacobian at `q`: `sigma_min`, `inverse_condition`, `det`.
/// Arrays are fresh float64 copies.
#[pyclass(frozen, eq, name = "Step", module = "ur5")]
#[derive(PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct PyStep {
    pub(crate) inner: Step,
}

#[pymethods]
impl PyStep {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "Step", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("Step", state)
    }

    /// Time since the controller started (s).
    #[getter]
    fn t(&self) -> f64 {
        self.inner.t
    }

    /// Joint angles (rad), shape (6,).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.q.as_slice())
    }

    /// Joint velocity over the tick (rad/s), shape (6,).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.qd.as_slice())
    }

    /// Joint acceleration over the tick, (qd − qd_prev)/dt (rad/s²), shape (6,).
    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.qdd.as_slice())
    }

    /// tool0 in base, shape (4, 4).
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        pose_array(py, &self.inner.pose)
    }

    /// Error twist ξ = (log(g_d⁻¹ g))^∨ from the goal at `t` to the tool, (v, ω), shape (6,).
    #[getter]
    fn xi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.xi.to_vector().as_slice())
    }

    /// d_SO3 to the goal at `t`.
    #[getter]
    fn d_so3(&self) -> f64 {
        self.inner.d_so3
    }

    /// d_R3 to the goal at `t` (m).
    #[getter]
    fn d_r3(&self) -> f64 {
        self.inner.d_r3
    }

    /// The smallest singular value of the body Jacobian at `q`.
    #[getter]
    fn sigma_min(&self) -> f64 {
        self.inner.manipulability.sigma_min
    }

    /// The inverse condition number σ_min / σ_max of the body Jacobian at `q`.
    #[getter]
    fn inverse_condition(&self) -> f64 {
        self.inner.manipulability.inverse_condition
    }

    /// |det J_b| at `q`.
    #[getter]
    fn det(&self) -> f64 {
        self.inner.manipulability.det
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        let q: Vec<String> = s.q.iter().map(|x| format!("{x:.6}")).collect();
        format!(
            "Step(t={:.3}, q=[{}], d_so3={:.4e}, d_r3={:.4e}, sigma_min={:.4e})",
            s.t,
            q.join(", "),
            s.d_so3,
            s.d_r3,
            s.manipulability.sigma_min
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Outcome

/// The short name of an abort reason and its numbers.
fn reason_parts<'py>(
    py: Python<'py>,
    reason: &AbortReason,
) -> PyResult<(&'static str, Bound<'py, PyDict>)> {
    let details = PyDict::new(py);
    let name = match *reason {
        AbortReason::Singular { measure, value } => {
            details.set_item("measure", measure.as_str())?;
            details.set_item("value", value)?;
            "singular"
        }
        AbortReason::Floor { point, z } => {
            details.set_item("point", point.as_str())?;
            details.set_item("z", z)?;
            "floor"
        }
        AbortReason::JointLimit { joint, value } => {
            details.set_item("joint", joint)?;
            details.set_item("value", value)?;
            "joint_limit"
        }
        AbortReason::BranchJump { joint, delta } => {
            details.set_item("joint", joint)?;
            details.set_item("delta", delta)?;
            "branch_jump"
        }
        AbortReason::MotionLimit {
            joint,
            quantity,
            value,
        } => {
            details.set_item("joint", joint)?;
            details.set_item("quantity", quantity.as_str())?;
            details.set_item("value", value)?;
            "motion_limit"
        }
        AbortReason::Unreachable { t } => {
            details.set_item("t", t)?;
            "unreachable"
        }
        AbortReason::NonFinite => "non_finite",
        _ => "other",
    };
    Ok((name, details))
}

/// How a controller (or a segment of the task) ended.
///
/// Attributes: `kind` ("converged", "aborted" or "step_budget"), `reason` (for "aborted" the
/// short name of the cause: "singular", "floor", "joint_limit", "branch_jump",
/// "motion_limit", "unreachable", "non_finite", or "other" for a cause this binding does not
/// name yet; None otherwise), `details` (the numbers of the cause as a dict: singular
/// {"measure", "value"}, floor {"point", "z"}, joint_limit {"joint" (1-based), "value"},
/// branch_jump {"joint", "delta"}, motion_limit {"joint", "quantity" ("acceleration" or
/// "jerk"), "value"}, unreachable {"t"}; {} otherwise), `message` (one readable line), `steps` (steps yielded),
/// `d_so3` and `d_r3` (errors to the goal at the last configuration) and `converged`
/// (kind == "converged").
#[pyclass(frozen, eq, name = "Outcome", module = "ur5")]
#[derive(PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct PyOutcome {
    pub(crate) inner: Finish,
}

#[pymethods]
impl PyOutcome {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "Outcome", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("Outcome", state)
    }

    /// "converged", "aborted" or "step_budget".
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.outcome.kind()
    }

    /// Why the run aborted ("singular", "floor", "joint_limit", "branch_jump", "unreachable",
    /// "non_finite"), or None when it did not abort.
    #[getter]
    fn reason(&self, py: Python<'_>) -> PyResult<Option<&'static str>> {
        match &self.inner.outcome {
            Outcome::Aborted { reason } => Ok(Some(reason_parts(py, reason)?.0)),
            _ => Ok(None),
        }
    }

    /// The numbers of the abort reason (a fresh dict; {} when the run did not abort).
    #[getter]
    fn details<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &self.inner.outcome {
            Outcome::Aborted { reason } => Ok(reason_parts(py, reason)?.1),
            _ => Ok(PyDict::new(py)),
        }
    }

    /// The outcome in words: "converged", "step budget spent" or "aborted: <reason with
    /// numbers>".
    #[getter]
    fn message(&self) -> String {
        self.inner.outcome.to_string()
    }

    /// Whether the run converged.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.outcome == Outcome::Converged
    }

    /// Steps yielded.
    #[getter]
    fn steps(&self) -> usize {
        self.inner.steps
    }

    /// d_SO3 to the goal at the last configuration.
    #[getter]
    fn d_so3(&self) -> f64 {
        self.inner.d_so3
    }

    /// d_R3 to the goal at the last configuration (m).
    #[getter]
    fn d_r3(&self) -> f64 {
        self.inner.d_r3
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let reason = match self.reason(py)? {
            Some(r) => format!("'{r}'"),
            None => "None".to_owned(),
        };
        Ok(format!(
            "Outcome(kind='{}', reason={reason}, steps={}, d_so3={:.4e}, d_r3={:.4e})",
            self.kind(),
            self.inner.steps,
            self.inner.d_so3,
            self.inner.d_r3
        ))
    }
}

// ---------------------------------------------------------------------------------------------
// Controllers

/// The options of the Jacobian controllers over the preset of `method`.
#[allow(clippy::too_many_arguments)]
fn jacobian_settings(
    method: Method,
    preset_name: &str,
    gain: Option<Real>,
    dt: Option<Real>,
    position_tolerance: Option<Real>,
    rotation_tolerance: Option<Real>,
    max_steps_obj: Option<&Bound<'_, PyAny>>,
    motion: [Option<Real>; 3],
    singularity_threshold: Option<Real>,
    floor_margin: Option<Real>,
) -> PyResult<Settings> {
    let [max_joint_speed, max_joint_acceleration, max_joint_jerk] = motion;
    let base = preset(preset_name, method)?;
    let overrides = Overrides {
        gain: gain.map(Real::get),
        dt: dt.map(Real::get),
        position_tolerance: position_tolerance.map(Real::get),
        rotation_tolerance: rotation_tolerance.map(Real::get),
        max_steps: max_steps(max_steps_obj)?,
        max_task_steps: None,
        max_joint_speed: max_joint_speed.map(Real::get),
        max_joint_acceleration: max_joint_acceleration.map(Real::get),
        max_joint_jerk: max_joint_jerk.map(Real::get),
        singularity_threshold: singularity_threshold.map(Real::get),
        floor_margin: floor_margin.map(Real::get),
    };
    apply(&overrides, base)
}

/// The options of the path controllers (joint moves, Cartesian lines) over `Settings::default()`.
fn path_settings(
    dt: Option<Real>,
    max_steps_obj: Option<&Bound<'_, PyAny>>,
    motion: [Option<Real>; 3],
    floor_margin: Option<Real>,
) -> PyResult<Settings> {
    let [max_joint_speed, max_joint_acceleration, max_joint_jerk] = motion;
    let overrides = Overrides {
        dt: dt.map(Real::get),
        max_steps: max_steps(max_steps_obj)?,
        max_joint_speed: max_joint_speed.map(Real::get),
        max_joint_acceleration: max_joint_acceleration.map(Real::get),
        max_joint_jerk: max_joint_jerk.map(Real::get),
        floor_margin: floor_margin.map(Real::get),
        ..Overrides::default()
    };
    apply(&overrides, Settings::default())
}

/// The controller class of a built controller `inner` whose callables report to `callbacks`:
/// their error first (a function or rule that raised while it was built), else the core's.
fn built<C, P: From<(C, Callbacks)>>(inner: Result<C, Error>, callbacks: Callbacks) -> PyResult<P> {
    if let Some(e) = callbacks.take() {
        return Err(e);
    }
    Ok(P::from((inner.map_err(setting_error)?, callbacks)))
}

/// A class wrapping one controller type of the core, with the iterator protocol and the
/// accessors all controllers share; `$new` is its constructor.
macro_rules! controller {
    ($(#[$meta:meta])* $py:ident, $name:literal, $inner:ty, { $($new:tt)* }) => {
        $(#[$meta])*
        #[pyclass(name = $name, module = "ur5")]
        pub(crate) struct $py {
            inner: $inner,
            /// The first error of a Python callable of its reference or rule.
            callbacks: Callbacks,
            /// How the run ended when a callable failed (the core is not stepped again).
            failed: Option<Finish>,
            /// The error of a callable to raise at the next call, after its step.
            pending: Option<PyErr>,
            /// The last step yielded and the number yielded.
            last: Option<Step>,
            yielded: usize,
        }

        impl From<($inner, Callbacks)> for $py {
            fn from((inner, callbacks): ($inner, Callbacks)) -> Self {
                Self { inner, callbacks, failed: None, pending: None, last: None, yielded: 0 }
            }
        }

        impl $py {
            /// Ends the run on a callable's error `e` (an abort, `non_finite`): the error to
            /// raise.
            fn fail(&mut self, e: PyErr) -> PyErr {
                self.failed = Some(Finish {
                    outcome: Outcome::Aborted { reason: AbortReason::NonFinite },
                    d_so3: self.last.map_or(f64::NAN, |s| s.d_so3),
                    d_r3: self.last.map_or(f64::NAN, |s| s.d_r3),
                    steps: self.yielded,
                });
                e
            }
        }

        #[pymethods]
        impl $py {
            $($new)*

            fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
                slf
            }

            /// The next step. When a callable of the reference or the rule raises (while the
            /// step after this one is prepared), this step is still yielded, the error raised
            /// at the next call, and the run ends there, aborted (`non_finite`).
            fn __next__(&mut self) -> PyResult<Option<PyStep>> {
                if let Some(e) = self.pending.take() {
                    return Err(self.fail(e));
                }
                if self.failed.is_some() {
                    return Ok(None);
                }
                let step = self.inner.next();
                match (self.callbacks.take(), step) {
                    (Some(e), Some(_)) => self.pending = Some(e),
                    (Some(e), None) => return Err(self.fail(e)),
                    (None, _) => {}
                }
                if let Some(step) = step {
                    self.last = Some(step);
                    self.yielded += 1;
                }
                Ok(step.map(|inner| PyStep { inner }))
            }

            /// How the run ended (an Outcome), or None while it has steps left.
            #[getter]
            fn outcome(&self) -> Option<PyOutcome> {
                self.failed.or_else(|| self.inner.finish()).map(|inner| PyOutcome { inner })
            }

            /// The current joint angles (rad), shape (6,): q0 before the first step.
            #[getter]
            fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, self.inner.q().as_slice())
            }

            /// The settings in use (a fresh dict of the keyword names, rotation tolerance in
            /// radians).
            #[getter]
            fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                settings_dict(py, self.inner.settings())
            }

            fn __repr__(&self) -> String {
                let state = match self.inner.finish() {
                    Some(f) => f.outcome.to_string(),
                    None => "running".to_owned(),
                };
                format!("{}({state})", $name)
            }
        }
    };
}

controller!(
    /// Resolved-rate control towards a fixed goal, an iterator of Step: each tick
    /// q ← q − K·dt·J_b⁻¹ ξ, the step shaped into the joint speed (and, when given,
    /// acceleration and jerk) limits, and checked (joint limits, floor, singularity) before it
    /// is yielded; with limits it brakes to rest once within the tolerances.
    ///
    /// `robot`: a Robot; `q0`: the start (6,); `goal`: the tool0 pose (4, 4) in base, or a
    /// moving reference to follow (a Trajectory, Waypoints or a PoseFunction), its motion over
    /// each tick fed forward, converging at its end. Keyword
    /// options (None keeps the preset's value): `preset` ("precise": K = 2 /s, 0.1 mm and
    /// 0.01°; "course": K = 0.2 /s, 2 cm and 1°), `gain` K (1/s), `dt` (s, 0.008),
    /// `position_tolerance` (m), `rotation_tolerance` (rad, on the error angle ‖ω‖), `max_steps`
    /// (20000 precise, 200000 course), `max_joint_speed` (rad/s, 1), `max_joint_acceleration`
    /// (rad/s², 5, the UR ROS 2 driver's MoveIt limit; `math.inf` for none), `max_joint_jerk`
    /// (rad/s³, 50; `math.inf` for none), `singularity_threshold` (on the smallest
    /// manipulability measure, 0.003), `floor_margin` (m, 0.01).
    ///
    /// The iteration ends when both tolerances are met (`outcome.kind == "converged"`), before a
    /// step that would be unsafe ("aborted") or when the budget runs out ("step_budget").
    /// Raises Ur5Error naming the argument for invalid input.
    PyResolvedRate, "ResolvedRate", ResolvedRate, {
        #[new]
        #[pyo3(signature = (
            robot, q0, goal, *, preset = Text::from("precise"), gain = None, dt = None,
            position_tolerance = None, rotation_tolerance = None, max_steps = None,
            max_joint_speed = None, max_joint_acceleration = None, max_joint_jerk = None, singularity_threshold = None, floor_margin = None
        ), text_signature = "(robot, q0, goal, *, preset='precise', gain=None, dt=None, \
            position_tolerance=None, rotation_tolerance=None, max_steps=None, \
            max_joint_speed=None, max_joint_acceleration=None, max_joint_jerk=None, singularity_threshold=None, floor_margin=None)")]
        #[allow(clippy::too_many_arguments)]
        fn new(
            robot: &Bound<'_, PyRobot>,
            q0: &Bound<'_, PyAny>,
            goal: &Bound<'_, PyAny>,
            preset: Text,
            gain: Option<Real>,
            dt: Option<Real>,
            position_tolerance: Option<Real>,
            rotation_tolerance: Option<Real>,
            max_steps: Option<&Bound<'_, PyAny>>,
            max_joint_speed: Option<Real>,
            max_joint_acceleration: Option<Real>,
            max_joint_jerk: Option<Real>,
            singularity_threshold: Option<Real>,
            floor_margin: Option<Real>,
        ) -> PyResult<Self> {
            let q0 = joints(q0, "q0")?;
            let callbacks = Callbacks::default();
            let goal = Goal::from_arg(goal, &callbacks)?;
            let settings = jacobian_settings(
                Method::ResolvedRate, &preset, gain, dt, position_tolerance, rotation_tolerance,
                max_steps, [max_joint_speed, max_joint_acceleration, max_joint_jerk], singularity_threshold, floor_margin,
            )?;
            let inner = ResolvedRate::new(robot.get().inner.clone(), &q0, goal.within(&settings), settings);
            built(inner, callbacks)
        }
    }
);

/// The transpose-Jacobian step size from its name.
fn step_size(name: &str) -> PyResult<StepSize> {
    match name {
        "fixed" => Ok(StepSize::Fixed),
        "adaptive" => Ok(StepSize::Adaptive),
        _ => Err(error(format!(
            "step: expected 'fixed' or 'adaptive', got '{name}'"
        ))),
    }
}

controller!(
    /// Transpose-Jacobian control towards a fixed goal, an iterator of Step: each tick
    /// q ← q − α·J_bᵀ ξ with α = K·dt (`step="fixed"`) or Buss's α = ⟨ξ, J Jᵀ ξ⟩ / ‖J Jᵀ ξ‖²
    /// (`step="adaptive"`, the gain unused), shaped into the joint limits and checked before it
    /// is yielded.
    ///
    /// Arguments and options as ResolvedRate, with this method's presets ("precise": K = 40 /s,
    /// 1 mm and 0.1°; "course": K = 0.4 /s, 5 cm and 5°).
    PyTransposeJacobian, "TransposeJacobian", TransposeJacobian, {
        #[new]
        #[pyo3(signature = (
            robot, q0, goal, *, step = Text::from("fixed"), preset = Text::from("precise"), gain = None, dt = None,
            position_tolerance = None, rotation_tolerance = None, max_steps = None,
            max_joint_speed = None, max_joint_acceleration = None, max_joint_jerk = None, singularity_threshold = None, floor_margin = None
        ), text_signature = "(robot, q0, goal, *, step='fixed', preset='precise', gain=None, \
            dt=None, position_tolerance=None, rotation_tolerance=None, max_steps=None, \
            max_joint_speed=None, max_joint_acceleration=None, max_joint_jerk=None, singularity_threshold=None, floor_margin=None)")]
        #[allow(clippy::too_many_arguments)]
        fn new(
            robot: &Bound<'_, PyRobot>,
            q0: &Bound<'_, PyAny>,
            goal: &Bound<'_, PyAny>,
            step: Text,
            preset: Text,
            gain: Option<Real>,
            dt: Option<Real>,
            position_tolerance: Option<Real>,
            rotation_tolerance: Option<Real>,
            max_steps: Option<&Bound<'_, PyAny>>,
            max_joint_speed: Option<Real>,
            max_joint_acceleration: Option<Real>,
            max_joint_jerk: Option<Real>,
            singularity_threshold: Option<Real>,
            floor_margin: Option<Real>,
        ) -> PyResult<Self> {
            let q0 = joints(q0, "q0")?;
            let callbacks = Callbacks::default();
            let goal = Goal::from_arg(goal, &callbacks)?;
            let step = step_size(&step)?;
            let settings = jacobian_settings(
                Method::TransposeJacobian, &preset, gain, dt, position_tolerance,
                rotation_tolerance, max_steps, [max_joint_speed, max_joint_acceleration, max_joint_jerk], singularity_threshold,
                floor_margin,
            )?;
            let inner =
                TransposeJacobian::new(robot.get().inner.clone(), &q0, goal.within(&settings), settings, step);
            built(inner, callbacks)
        }
    }
);

controller!(
    /// Damped-least-squares control towards a fixed goal, an iterator of Step: each tick
    /// q ← q − K·dt·J_bᵀ(J_b J_bᵀ + λ²I)⁻¹ ξ with λ² = 0 while σ_min ≥ ε and
    /// λ² = λ_max²(1 − (σ_min/ε)²) below, so that the arm slows down near a singularity
    /// instead of aborting (there is no singularity threshold).
    ///
    /// Arguments and options as ResolvedRate (the same presets), without
    /// `singularity_threshold`, with `damping_band` ε (0.05) and `damping_max` λ_max (0.05).
    PyDampedLeastSquares, "DampedLeastSquares", DampedLeastSquares, {
        #[new]
        #[pyo3(signature = (
            robot, q0, goal, *, preset = Text::from("precise"), gain = None, dt = None,
            position_tolerance = None, rotation_tolerance = None, max_steps = None,
            max_joint_speed = None, max_joint_acceleration = None, max_joint_jerk = None, floor_margin = None, damping_band = 0.05, damping_max = 0.05
        ), text_signature = "(robot, q0, goal, *, preset='precise', gain=None, dt=None, \
            position_tolerance=None, rotation_tolerance=None, max_steps=None, \
            max_joint_speed=None, max_joint_acceleration=None, max_joint_jerk=None, floor_margin=None, damping_band=0.05, damping_max=0.05)")]
        #[allow(clippy::too_many_arguments)]
        fn new(
            robot: &Bound<'_, PyRobot>,
            q0: &Bound<'_, PyAny>,
            goal: &Bound<'_, PyAny>,
            preset: Text,
            gain: Option<Real>,
            dt: Option<Real>,
            position_tolerance: Option<Real>,
            rotation_tolerance: Option<Real>,
            max_steps: Option<&Bound<'_, PyAny>>,
            max_joint_speed: Option<Real>,
            max_joint_acceleration: Option<Real>,
            max_joint_jerk: Option<Real>,
            floor_margin: Option<Real>,
            #[pyo3(from_py_with = real)] damping_band: f64,
            #[pyo3(from_py_with = real)] damping_max: f64,
        ) -> PyResult<Self> {
            let q0 = joints(q0, "q0")?;
            let callbacks = Callbacks::default();
            let goal = Goal::from_arg(goal, &callbacks)?;
            let settings = jacobian_settings(
                Method::DampedLeastSquares, &preset, gain, dt, position_tolerance,
                rotation_tolerance, max_steps, [max_joint_speed, max_joint_acceleration, max_joint_jerk], None, floor_margin,
            )?;
            let damping = Damping {
                band: damping_band,
                max: damping_max,
            };
            let inner =
                DampedLeastSquares::new(robot.get().inner.clone(), &q0, goal.within(&settings), settings, damping);
            built(inner, callbacks)
        }
    }
);

controller!(
    /// A point-to-point move in joint space from q0 to q1, an iterator of Step:
    /// q(t) = q0 + s(t)·(q1 − q0), at rest at both ends: the quintic s = 10τ³ − 15τ⁴ + 6τ⁵ over
    /// the shortest whole number of ticks within the speed limit, or with acceleration and jerk
    /// limits Ruckig's time-optimal jerk-limited profile; the last step is exactly q1. Each
    /// sample is checked (finite, joint limits, floor) but not against singularities; the
    /// errors of a step are to fk(q1).
    ///
    /// `robot`; `q0` and `q1` (6,), q1 within the joint limits. Keyword options (None keeps the
    /// default): `dt` (s, 0.008), `max_steps` (20000), `max_joint_speed` (rad/s, 1),
    /// `max_joint_acceleration` (rad/s², 5) and `max_joint_jerk` (rad/s³, 50) (`math.inf`:
    /// none),
    /// `floor_margin` (m, 0.01).
    PyJointMove, "JointMove", JointMove, {
        #[new]
        #[pyo3(signature = (
            robot, q0, q1, *, dt = None, max_steps = None, max_joint_speed = None, max_joint_acceleration = None, max_joint_jerk = None,
            floor_margin = None
        ))]
        #[allow(clippy::too_many_arguments)]
        fn new(
            robot: &Bound<'_, PyRobot>,
            q0: &Bound<'_, PyAny>,
            q1: &Bound<'_, PyAny>,
            dt: Option<Real>,
            max_steps: Option<&Bound<'_, PyAny>>,
            max_joint_speed: Option<Real>,
            max_joint_acceleration: Option<Real>,
            max_joint_jerk: Option<Real>,
            floor_margin: Option<Real>,
        ) -> PyResult<Self> {
            let q0 = joints(q0, "q0")?;
            let q1 = joints(q1, "q1")?;
            let limits = robot.get().inner.limits();
            if let Some(i) = (0..6).find(|&i| !limits[i].contains(q1[i])) {
                return Err(error(format!(
                    "q1: joint {} is {} rad, outside its limits [{:.4}, {:.4}]",
                    i + 1,
                    number(q1[i]),
                    limits[i].lower,
                    limits[i].upper
                )));
            }
            let settings = path_settings(dt, max_steps, [max_joint_speed, max_joint_acceleration, max_joint_jerk], floor_margin)?;
            let inner = JointMove::new(robot.get().inner.clone(), &q0, &q1, settings);
            built(inner, Callbacks::default())
        }

        /// The duration T of the whole move (s), a whole number of ticks.
        #[getter]
        fn duration(&self) -> f64 {
            self.inner.duration()
        }
    }
);

/// The robot of a Cartesian line, which needs analytic inverse kinematics.
fn ik_robot(robot: &Bound<'_, PyRobot>) -> PyResult<Robot> {
    let robot = &robot.get().inner;
    if robot.nominal_geometry().is_none() {
        return Err(error(format!(
            "robot: model '{}' is no UR arm, a CartesianLine needs inverse kinematics \
             (Robot.ur(...), or a URDF of a UR arm)",
            robot.name()
        )));
    }
    Ok(robot.clone())
}

controller!(
    /// A straight tool path from fk(q0) to `goal`, an iterator of Step: the position along the
    /// segment and the orientation along the SO(3) geodesic at constant rates (from and to rest
    /// over ramps when acceleration or jerk limits are given), solved by analytic IK at every
    /// tick (the solution nearest the previous joints), the last step exactly at the goal. It
    /// aborts with "branch_jump" when keeping the line would need a joint faster than the speed
    /// limit, "motion_limit" when it would need one to accelerate or jerk beyond its limit, "unreachable" when a sample has no IK solution within
    /// the limits, and "floor" / "joint_limit" as the checks demand; the errors of a step are to
    /// the line's pose at that tick.
    ///
    /// `robot`: a Robot with analytic IK (Robot.ur5()); `q0` (6,); `goal`: tool0 pose (4, 4).
    /// Keyword options: `speed` (m/s, 0.05, the move-and-place task's), `angular_speed` (rad/s,
    /// None: 10 × speed), and `dt`, `max_steps`, `max_joint_speed`, `max_joint_acceleration`,
    /// `max_joint_jerk`, `floor_margin` as for JointMove.
    PyCartesianLine, "CartesianLine", CartesianLine, {
        #[new]
        #[pyo3(signature = (
            robot, q0, goal, *, speed = 0.05, angular_speed = None, dt = None,
            max_steps = None, max_joint_speed = None, max_joint_acceleration = None, max_joint_jerk = None, floor_margin = None
        ))]
        #[allow(clippy::too_many_arguments)]
        fn new(
            robot: &Bound<'_, PyRobot>,
            q0: &Bound<'_, PyAny>,
            goal: &Bound<'_, PyAny>,
            #[pyo3(from_py_with = real)] speed: f64,
            angular_speed: Option<Real>,
            dt: Option<Real>,
            max_steps: Option<&Bound<'_, PyAny>>,
            max_joint_speed: Option<Real>,
            max_joint_acceleration: Option<Real>,
            max_joint_jerk: Option<Real>,
            floor_margin: Option<Real>,
        ) -> PyResult<Self> {
            let robot = ik_robot(robot)?;
            let q0 = joints(q0, "q0")?;
            let goal = pose(goal, "goal")?;
            let settings = path_settings(dt, max_steps, [max_joint_speed, max_joint_acceleration, max_joint_jerk], floor_margin)?;
            let angular_speed = angular_speed.map_or(10.0 * speed, Real::get);
            let inner = CartesianLine::new(robot, &q0, &goal, speed, angular_speed, settings);
            built(inner, Callbacks::default())
        }

        /// The duration of the whole path (s), a whole number of ticks.
        #[getter]
        fn duration(&self) -> f64 {
            self.inner.duration()
        }
    }
);

controller!(
    /// A controller running a rule written in Python, with the stepper of the built-in ones:
    /// each tick `rule(q, J, xi, feedforward)` returns the joint step Δq (6,) (rad) for the
    /// configuration q (6,), its body Jacobian J (6, 6), the error twist xi (6,) from the goal
    /// to the tool and the goal's motion over the tick as a body twist feedforward (6,) (zeros
    /// for a fixed goal); the step is then shaped into the joint speed (and, given,
    /// acceleration and jerk) limits, checked (joint limits, floor and, unless
    /// `aborts_near_singularity=False`, singularity) and yielded as a Step. Resolved rate is
    /// `lambda q, J, xi, ff: np.linalg.solve(J, ff - gain * dt * xi)`.
    ///
    /// `goal`: a tool0 pose (4, 4), a Trajectory, Waypoints or a PoseFunction. Options as
    /// ResolvedRate (its presets). An exception the rule raises, or a return value that is not
    /// six finite numbers (Ur5Error "rule: the value returned: …"), stops the run and is raised
    /// from the iteration (or the constructor, which asks for the first step).
    PyJacobianController, "JacobianController", JacobianController<PyRule>, {
        #[new]
        #[pyo3(signature = (
            robot, q0, goal, rule, *, preset = Text::from("precise"), gain = None, dt = None,
            position_tolerance = None, rotation_tolerance = None, max_steps = None,
            max_joint_speed = None, max_joint_acceleration = None, max_joint_jerk = None,
            singularity_threshold = None, floor_margin = None, aborts_near_singularity = true
        ), text_signature = "(robot, q0, goal, rule, *, preset='precise', gain=None, dt=None, \
            position_tolerance=None, rotation_tolerance=None, max_steps=None, \
            max_joint_speed=None, max_joint_acceleration=None, max_joint_jerk=None, \
            singularity_threshold=None, floor_margin=None, aborts_near_singularity=True)")]
        #[allow(clippy::too_many_arguments)]
        fn new(
            robot: &Bound<'_, PyRobot>,
            q0: &Bound<'_, PyAny>,
            goal: &Bound<'_, PyAny>,
            rule: &Bound<'_, PyAny>,
            preset: Text,
            gain: Option<Real>,
            dt: Option<Real>,
            position_tolerance: Option<Real>,
            rotation_tolerance: Option<Real>,
            max_steps: Option<&Bound<'_, PyAny>>,
            max_joint_speed: Option<Real>,
            max_joint_acceleration: Option<Real>,
            max_joint_jerk: Option<Real>,
            singularity_threshold: Option<Real>,
            floor_margin: Option<Real>,
            aborts_near_singularity: bool,
        ) -> PyResult<Self> {
            if !rule.is_callable() {
                return Err(error("rule: expected a callable (q, J, xi, feedforward) -> dq"));
            }
            let q0 = joints(q0, "q0")?;
            let callbacks = Callbacks::default();
            let goal = Goal::from_arg(goal, &callbacks)?;
            let settings = jacobian_settings(
                Method::ResolvedRate, &preset, gain, dt, position_tolerance, rotation_tolerance,
                max_steps, [max_joint_speed, max_joint_acceleration, max_joint_jerk],
                singularity_threshold, floor_margin,
            )?;
            let rule = PyRule {
                function: rule.clone().unbind(),
                aborts_near_singularity,
                callbacks: callbacks.clone(),
            };
            let inner = JacobianController::with_rule(
                robot.get().inner.clone(), &q0, goal.within(&settings), settings, rule,
            );
            built(inner, callbacks)
        }
    }
);
