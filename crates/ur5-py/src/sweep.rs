//! The robustness sweep: `sweep(...)` runs the move-and-place task over many random
//! start/target pairs for each method (on all cores, without the GIL) and returns a
//! `SweepResult` whose summary is the JSON object of `ur5 sweep --json`; `sweep_pair(seed,
//! index)` gives the gripper poses of one pair to reproduce a task.

use std::fmt::Write as _;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::{PyBool, PyBytes, PyDict, PyList, PyString};
use ur5_core::control::{Method, Overrides, Settings};
use ur5_core::sweep::{MethodSummary, Quantiles, Sweep, SweepResult, TaskEnd, TaskResult};
use ur5_core::{Choice, Robot};

use crate::control::{choice, setting_error};
use crate::real::Real;
use crate::text::Text;
use crate::threads::Threads;
use crate::{error, pose_array};

// ---------------------------------------------------------------------------------------------
// Input

/// A whole number argument (not a bool) converted to `T`, or Ur5Error naming `what` and the
/// range `range`.
pub(crate) fn whole<T: for<'a, 'py> FromPyObject<'a, 'py>>(
    obj: &Bound<'_, PyAny>,
    what: &str,
    range: &str,
) -> PyResult<T> {
    let value = if obj.is_instance_of::<PyBool>() {
        None
    } else {
        obj.extract::<T>().ok()
    };
    value.ok_or_else(|| {
        let shown = obj
            .repr()
            .map_or_else(|_| "?".to_owned(), |r| r.to_string());
        error(format!(
            "{what}: expected a whole number {range}, got {shown}"
        ))
    })
}

/// `n` as given: an int of at least 1.
fn pair_count(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    let range = format!("from 1 to {}", usize::MAX);
    match whole::<usize>(obj, "n", &range)? {
        0 => Err(error(format!("n: expected a whole number {range}, got 0"))),
        n => Ok(n),
    }
}

/// `seed` (or another u64 argument) as given: an int from 0 to 2**64 - 1.
fn seed(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<u64> {
    whole(obj, what, &format!("from 0 to {}", u64::MAX))
}

/// `methods` as given: a non-empty sequence of distinct method names.
fn methods(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Method>> {
    if obj.is_instance_of::<PyString>() {
        return Err(error(format!(
            "methods: expected a sequence of method names such as (\"ik\", \"rr\"), got the str {}",
            obj.repr()?
        )));
    }
    let items = obj.try_iter().map_err(|_| {
        let shown = obj
            .repr()
            .map_or_else(|_| "?".to_owned(), |r| r.to_string());
        error(format!(
            "methods: expected a sequence of method names, got {shown}"
        ))
    })?;
    let mut methods = Vec::new();
    for (i, item) in items.enumerate() {
        let item = item?;
        let method = item
            .extract::<String>()
            .ok()
            .and_then(|name| Method::from_name(&name).ok());
        let Some(method) = method else {
            return Err(error(format!(
                "methods[{i}]: expected {}, got {}",
                Method::listed(),
                item.repr()?
            )));
        };
        if methods.contains(&method) {
            return Err(error(format!(
                "methods[{i}]: '{}' is given twice",
                method.name()
            )));
        }
        methods.push(method);
    }
    if methods.is_empty() {
        return Err(error("methods: expected at least one method, got none"));
    }
    Ok(methods)
}

// ---------------------------------------------------------------------------------------------
// Functions

/// Runs the robustness sweep: the move-and-place task from a random start to a random target,
/// `n` pairs, each by every method of `methods`, on all cores (without the GIL). Called from the
/// main thread, Ctrl-C stops it within about one pair and raises KeyboardInterrupt.
///
/// Each pair: gripper-down start and target poses with random yaw, 0.3–0.75 m from the base
/// axis, 0.02–0.25 m above the table, at least 0.2 m apart; pair i depends only on (`seed`, i)
/// (see `sweep_pair`). Pairs whose four goal poses have no common IK branch above the floor and
/// clear of singularities are infeasible and left out of the rates.
///
/// Keyword options (the defaults of `ur5 sweep`): `n` (int ≥ 1, 1000), `seed` (int from 0 to
/// 2**64 − 1, 1), `methods` (a non-empty sequence of distinct names among "ik", "rr", "tj",
/// "dls"; all four), `preset` ("precise" or "course", the controller settings of every
/// method), `home` ("average", "upright" or "best", how each task chooses home; "best") and
/// `free_motion` ("joint-path" or "direct", how "rr", "tj" and "dls" move between
/// configurations; "joint-path"), `max_joint_acceleration` and `max_joint_jerk` (rad/s² and
/// rad/s³ for every method; None: 5 and 50, `math.inf` for none), `robot` (a Robot with UR geometry, the UR5 by
/// default; the radii and the separation scale with its reach over the UR5's), `threads` (the
/// threads the pairs run on: None, every core; k, a pool of k; the calling thread only waits
/// and watches for Ctrl-C). Bad input raises Ur5Error naming the argument.
#[pyfunction]
#[pyo3(
    signature = (
        *, n = None, seed = None, methods = None, preset = Text::from("precise"),
        home = Text::from("best"), free_motion = Text::from("joint-path"),
        max_joint_acceleration = None, max_joint_jerk = None, robot = None, threads = None
    ),
    text_signature = "(*, n=1000, seed=1, methods=('ik', 'rr', 'tj', 'dls'), preset='precise', \
                      home='best', free_motion='joint-path', max_joint_acceleration=None, \
                      max_joint_jerk=None, robot=None, threads=None)"
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep(
    py: Python<'_>,
    n: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    methods: Option<&Bound<'_, PyAny>>,
    preset: Text,
    home: Text,
    free_motion: Text,
    max_joint_acceleration: Option<Real>,
    max_joint_jerk: Option<Real>,
    robot: Option<&Bound<'_, crate::PyRobot>>,
    threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<PySweepResult> {
    let threads = Threads::from_arg(threads)?;
    let (sweep, robot) = job_of(
        n,
        seed,
        methods,
        &[preset, home, free_motion],
        [max_joint_acceleration, max_joint_jerk],
        robot,
    )?;
    let result = run_interruptible(py, &sweep, &robot, threads)?;
    Ok(PySweepResult { inner: result })
}

/// The sweep and the robot of `sweep`'s keyword arguments, validated; the words are preset,
/// home and free_motion, the limits acceleration and jerk.
fn job_of(
    n: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    methods: Option<&Bound<'_, PyAny>>,
    words: &[Text; 3],
    limits: [Option<Real>; 2],
    robot: Option<&Bound<'_, crate::PyRobot>>,
) -> PyResult<(Sweep, Robot)> {
    let [preset, home, free_motion] = words;
    let [max_joint_acceleration, max_joint_jerk] = limits;
    let robot = robot.map_or_else(Robot::ur5, |r| r.get().inner.clone());
    let defaults = Sweep::default();
    // Checked as any controller's settings are, naming the keyword.
    let overrides = Overrides {
        max_joint_acceleration: max_joint_acceleration.map(Real::get),
        max_joint_jerk: max_joint_jerk.map(Real::get),
        ..Overrides::default()
    };
    let limits = crate::control::apply(&overrides, Settings::default())?.safety;
    let sweep = Sweep {
        n: n.map_or(Ok(defaults.n), pair_count)?,
        seed: seed.map_or(Ok(defaults.seed), |s| self::seed(s, "seed"))?,
        methods: methods.map_or(Ok(defaults.methods), self::methods)?,
        preset: choice(preset, "preset")?,
        home: choice(home, "home")?,
        free_motion: choice(free_motion, "free_motion")?,
        max_joint_acceleration: limits.max_joint_acceleration,
        max_joint_jerk: limits.max_joint_jerk,
    };
    Ok((sweep, robot))
}

/// The job of a sweep shared out to an executor (`ur5.sweep(executor=...)`): the sweep and
/// its robot as bytes, from the keyword arguments of `sweep` (checked alike).
#[pyfunction]
#[pyo3(
    signature = (
        *, n = None, seed = None, methods = None, preset = Text::from("precise"),
        home = Text::from("best"), free_motion = Text::from("joint-path"),
        max_joint_acceleration = None, max_joint_jerk = None, robot = None
    ),
    text_signature = "(*, n=1000, seed=1, methods=('ik', 'rr', 'tj', 'dls'), preset='precise', \
                      home='best', free_motion='joint-path', max_joint_acceleration=None, \
                      max_joint_jerk=None, robot=None)"
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn _sweep_job<'py>(
    py: Python<'py>,
    n: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    methods: Option<&Bound<'py, PyAny>>,
    preset: Text,
    home: Text,
    free_motion: Text,
    max_joint_acceleration: Option<Real>,
    max_joint_jerk: Option<Real>,
    robot: Option<&Bound<'py, crate::PyRobot>>,
) -> PyResult<(usize, Bound<'py, PyBytes>)> {
    let job = job_of(
        n,
        seed,
        methods,
        &[preset, home, free_motion],
        [max_joint_acceleration, max_joint_jerk],
        robot,
    )?;
    let bytes = crate::pickling::state("sweep job", &job)?;
    Ok((job.0.n, PyBytes::new(py, &bytes)))
}

/// The pairs `start..stop` of a sweep job (see `_sweep_job`), run without the GIL on the
/// `threads` allowed: their results as bytes, for `_sweep_merge`.
#[pyfunction]
#[pyo3(signature = (job, start, stop, *, threads = None))]
pub(crate) fn _sweep_chunk<'py>(
    py: Python<'py>,
    job: &[u8],
    start: &Bound<'py, PyAny>,
    stop: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let threads = Threads::from_arg(threads)?;
    let (sweep, robot): (Sweep, Robot) = crate::pickling::restore("sweep job", job)?;
    let range = format!("from 0 to n = {}", sweep.n);
    let start: usize = whole(start, "start", &range)?;
    let stop: usize = whole(stop, "stop", &range)?;
    if !(start <= stop && stop <= sweep.n) {
        return Err(error(format!(
            "start, stop: {start}..{stop} is not a range of the sweep's {} pairs",
            sweep.n
        )));
    }
    let pairs = py.detach(|| {
        threads.install(|| sweep.run_range(&robot, start..stop, &|_| {}, &AtomicBool::new(false)))
    })?;
    let pairs = pairs.map_err(setting_error)?;
    let chunk = (crate::pickling::checksum(job), start, stop, pairs);
    let bytes = crate::pickling::state("sweep chunk", &chunk)?;
    Ok(PyBytes::new(py, &bytes))
}

/// What a chunk holds: its job's checksum, its range of pairs and their results.
type Chunk = (u64, usize, usize, Vec<Option<Vec<TaskResult>>>);

/// The result of a sweep job from the results of its chunks (`_sweep_chunk`), in any order:
/// chunks of this job that tile its pairs, each pair once.
#[pyfunction]
pub(crate) fn _sweep_merge(job: &[u8], chunks: Vec<PyBackedBytes>) -> PyResult<PySweepResult> {
    let (sweep, _): (Sweep, Robot) = crate::pickling::restore("sweep job", job)?;
    let mut shares = chunks
        .iter()
        .map(|c| crate::pickling::restore::<Chunk>("sweep chunk", c))
        .collect::<PyResult<Vec<_>>>()?;
    shares.sort_by_key(|&(_, start, _, _)| start);
    let ours = crate::pickling::checksum(job);
    let mut next = 0;
    for &(sum, start, stop, ref pairs) in &shares {
        if sum != ours || start != next || pairs.len() != stop - start {
            return Err(error(format!(
                "chunks: the chunk of pairs {start}..{stop} is not the next of this job's \
                 (pairs {next}.. expected)"
            )));
        }
        next = stop;
    }
    let inner = SweepResult::from_shares(sweep, shares.into_iter().map(|(.., pairs)| pairs))
        .map_err(|e| error(format!("chunks: {e}")))?;
    Ok(PySweepResult { inner })
}

/// How often a running sweep looks for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `sweep` on a worker thread without the GIL. Ctrl-C reaches Python only on the main
/// thread, so it waits for the worker in slices of [`SIGNAL_POLL`] and looks for signals in between; on
/// one (KeyboardInterrupt, or whatever a handler raises) it stops the sweep, waits for the pairs
/// under way, and raises it.
fn run_interruptible(
    py: Python<'_>,
    sweep: &Sweep,
    robot: &Robot,
    threads: Threads,
) -> PyResult<SweepResult> {
    let stop = AtomicBool::new(false);
    let waiting = std::thread::current();
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let result = threads.install(|| sweep.run_until(robot, &|_| {}, &stop));
            waiting.unpark();
            result
        });
        while !worker.is_finished() {
            py.detach(|| std::thread::park_timeout(SIGNAL_POLL));
            if let Err(signal) = py.check_signals() {
                stop.store(true, Ordering::Relaxed);
                // The pairs under way finish without the GIL; the signal is raised even if
                // the worker panicked meanwhile.
                let _ = py.detach(|| worker.join());
                return Err(signal);
            }
        }
        match worker.join() {
            Ok(result) => result.and_then(|r| r.map_err(setting_error)),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
}

/// A pose as a (4, 4) float64 array.
type PoseArray<'py> = Bound<'py, PyArrayDyn<f64>>;

/// The gripper's start and target poses (4, 4) in base of pair `index` of the sweep with
/// `seed` (both ints ≥ 0), as `sweep` draws them for `robot` (the UR5 by default): pass them to
/// `move_place` to rerun one task.
#[pyfunction]
#[pyo3(signature = (seed, index, *, robot = None))]
pub(crate) fn sweep_pair<'py>(
    py: Python<'py>,
    seed: &Bound<'py, PyAny>,
    index: &Bound<'py, PyAny>,
    robot: Option<&Bound<'py, crate::PyRobot>>,
) -> PyResult<(PoseArray<'py>, PoseArray<'py>)> {
    let scale = robot.map_or(1.0, |r| ur5_core::task::size_scale(&r.get().inner));
    let seed = self::seed(seed, "seed")?;
    let index: usize = whole(index, "index", &format!("from 0 to {}", usize::MAX))?;
    let pair = ur5_core::sweep::pair(seed, index, scale);
    Ok((pose_array(py, &pair.start)?, pose_array(py, &pair.target)?))
}

// ---------------------------------------------------------------------------------------------
// Result

/// The result of `sweep`.
///
/// `summary` (also `to_dict()`) is the JSON object of `ur5 sweep --json` as a dict: {"n",
/// "feasible", "seed", "preset", "home", "free_motion", "max_joint_acceleration",
/// "max_joint_jerk" (None for no limit), "methods": {METHOD: {"success_rate",
/// "tasks", "aborts", "d_r3", "d_so3", "steps", "compute_time", "max_vertical_deviation"}}},
/// each quantile entry {"median", "p95", "max"} or None (no values), `aborts` the failures by
/// reason. Only `compute_time` (wall-clock seconds per task) differs between runs of the same
/// sweep. `tasks` lists every task of the feasible pairs; `n`, `seed`, `feasible`, `methods`,
/// `infeasible` as named. `repr` shows each method's success rate and failures.
#[pyclass(frozen, name = "SweepResult", module = "ur5")]
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct PySweepResult {
    inner: SweepResult,
}

/// Quantiles as {"median", "p95", "max"}, or None.
fn quantiles<'py>(py: Python<'py>, q: &Option<Quantiles>) -> PyResult<Bound<'py, PyAny>> {
    match q {
        Some(q) => {
            let dict = PyDict::new(py);
            dict.set_item("median", q.median)?;
            dict.set_item("p95", q.p95)?;
            dict.set_item("max", q.max)?;
            Ok(dict.into_any())
        }
        None => Ok(py.None().into_bound(py)),
    }
}

/// The summary of one method, as `ur5 sweep --json` writes it.
fn method_dict<'py>(py: Python<'py>, m: &MethodSummary) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("success_rate", m.success_rate)?;
    dict.set_item("tasks", m.tasks)?;
    let aborts = PyDict::new(py);
    for (reason, count) in &m.aborts {
        aborts.set_item(reason, count)?;
    }
    dict.set_item("aborts", aborts)?;
    dict.set_item("d_r3", quantiles(py, &m.d_r3)?)?;
    dict.set_item("d_so3", quantiles(py, &m.d_so3)?)?;
    dict.set_item("steps", quantiles(py, &m.steps)?)?;
    dict.set_item("compute_time", quantiles(py, &m.compute_time)?)?;
    dict.set_item("max_vertical_deviation", m.max_vertical_deviation)?;
    Ok(dict)
}

/// The outcome of a task as in the CSV of `ur5 sweep`.
fn outcome(t: &TaskResult) -> &str {
    match &t.end {
        TaskEnd::Converged => "converged",
        TaskEnd::Failed(reason) => reason,
        TaskEnd::Unplannable(_) => "unplannable",
    }
}

/// One task as a dict of the CSV columns of `ur5 sweep`, with the planner's message.
fn task_dict<'py>(py: Python<'py>, t: &TaskResult) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("index", t.index)?;
    dict.set_item("method", t.method.name())?;
    dict.set_item("outcome", outcome(t))?;
    for (k, goal) in ["start", "target"].into_iter().enumerate() {
        let error = t.errors[k];
        dict.set_item(format!("{goal}_d_so3"), error.map(|e| e.0))?;
        dict.set_item(format!("{goal}_d_r3"), error.map(|e| e.1))?;
    }
    dict.set_item("steps", t.steps)?;
    dict.set_item("max_vertical_deviation", t.max_vertical_deviation)?;
    dict.set_item("compute_time", t.compute_time)?;
    let message = match &t.end {
        TaskEnd::Unplannable(message) => Some(message.as_str()),
        _ => None,
    };
    dict.set_item("message", message)?;
    Ok(dict)
}

#[pymethods]
impl PySweepResult {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "SweepResult", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("SweepResult", state)
    }

    /// The summary of `ur5 sweep --json` as a fresh dict (see the class).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.sweep;
        let dict = PyDict::new(py);
        dict.set_item("n", s.n)?;
        dict.set_item("feasible", self.inner.feasible())?;
        dict.set_item("seed", s.seed)?;
        dict.set_item("preset", s.preset.name())?;
        dict.set_item("home", s.home.name())?;
        dict.set_item("free_motion", s.free_motion.name())?;
        let limit = |x: f64| x.is_finite().then_some(x);
        dict.set_item("max_joint_acceleration", limit(s.max_joint_acceleration))?;
        dict.set_item("max_joint_jerk", limit(s.max_joint_jerk))?;
        let methods = PyDict::new(py);
        for m in self.inner.summaries() {
            methods.set_item(m.method.name(), method_dict(py, &m)?)?;
        }
        dict.set_item("methods", methods)?;
        Ok(dict)
    }

    /// The summary, as `summary`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.summary(py)
    }

    /// The number of pairs drawn.
    #[getter]
    fn n(&self) -> usize {
        self.inner.sweep.n
    }

    /// The seed of the pairs.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.sweep.seed
    }

    /// The number of feasible pairs, those the methods ran on.
    #[getter]
    fn feasible(&self) -> usize {
        self.inner.feasible()
    }

    /// The indices of the infeasible pairs, in order.
    #[getter]
    fn infeasible(&self) -> Vec<usize> {
        self.inner
            .pairs
            .iter()
            .enumerate()
            .filter_map(|(i, p)| p.is_none().then_some(i))
            .collect()
    }

    /// The methods run, in order.
    #[getter]
    fn methods(&self) -> Vec<&'static str> {
        self.inner.sweep.methods.iter().map(|m| m.name()).collect()
    }

    /// Every task of the feasible pairs, in pair order and then in the order of `methods`: a
    /// list of fresh dicts with "index" (the pair's, for `sweep_pair`), "method", "outcome"
    /// ("converged", an abort reason such as "floor", "step_budget", "start_error" or
    /// "unplannable"), "start_d_so3", "start_d_r3", "target_d_so3", "target_d_r3" (the gripper's
    /// errors at the goals, None where not reached), "steps", "max_vertical_deviation" (m),
    /// "compute_time" (s) and "message" (why the plan was refused, for "unplannable"; else None).
    #[getter]
    fn tasks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for t in self.inner.pairs.iter().flatten().flatten() {
            list.append(task_dict(py, t)?)?;
        }
        Ok(list)
    }

    fn __repr__(&self) -> String {
        let s = &self.inner.sweep;
        let mut out = format!(
            "SweepResult(n={}, seed={}, feasible={}, preset='{}', home='{}', free_motion='{}')",
            s.n,
            s.seed,
            self.inner.feasible(),
            s.preset.name(),
            s.home.name(),
            s.free_motion.name()
        );
        for m in self.inner.summaries() {
            let _ = write!(out, "\n  {m}");
        }
        out
    }
}
