//! Python binding of [`ur5_core`]: the extension module `ur5._ur5`, re-exported by the Python
//! package `ur5` (see `python/ur5/__init__.py` and the stubs `python/ur5/_ur5.pyi`).
//!
//! Arrays come in as real numbers in anything NumPy reads as an array (lists, boolean, integer
//! and float dtypes, strided views; other dtypes are refused) and go out as fresh float64 arrays. Every invalid input raises `ur5.Ur5Error` (a
//! `ValueError`) whose message starts with the argument's name; batched calls name the row
//! (`q[3]: …`) and run without the GIL.

mod checks;
mod control;
mod files;
mod pickling;
mod real;
mod reference;
mod rigid;
mod sweep;
mod task;
mod text;
mod threads;
mod trace;

use std::borrow::Cow;
use std::path::Path;

use numpy::ndarray::{Array, ArrayView, IxDyn};
use numpy::{
    AllowTypeChange, PyArray1, PyArrayDescrMethods, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use ur5_core::calibration::{Calibration, MAX_CALIBRATION_BYTES};
use ur5_core::nalgebra::{Matrix3, Matrix4, Vector3};
use ur5_core::urdf::MAX_URDF_BYTES;

use crate::text::{FsPath, Text};
use crate::threads::Threads;
use ur5_core::{
    Error, IkSolution, IkSolutions, Joints, Pose, Robot, UrModel, check_joints, frames, se3,
};

create_exception!(
    ur5,
    Ur5Error,
    PyValueError,
    "Invalid input to ur5: a wrong shape, a NaN or infinite value, a matrix that is not a rigid \
     transform, an unreadable URDF, or inverse kinematics asked of a model without UR geometry. \
     The message starts with the name of the offending argument (`q: joint 2 is NaN, …`, \
     `poses[3]: …` for a row of a batch)."
);

// ---------------------------------------------------------------------------------------------
// Errors

fn error(message: impl Into<String>) -> PyErr {
    Ur5Error::new_err(message.into())
}

fn core_error(e: Error) -> PyErr {
    error(e.to_string())
}

/// A core error about row `row` of the batched argument `what`: the message `what: …` of the
/// core becomes `what[row]: …`.
fn row_error(e: Error, what: &str, row: usize) -> PyErr {
    let message = e.to_string();
    match message.strip_prefix(what) {
        Some(rest) if rest.starts_with(':') => error(format!("{what}[{row}]{rest}")),
        _ => error(format!("{what}[{row}]: {message}")),
    }
}

/// A core error of loading a URDF, prefixed with the argument at fault: the link argument for
/// an unknown link, else the argument holding the document (`path` or `xml`).
fn urdf_error(e: Error, document: &str, base_link: &str, tip_link: &str) -> PyErr {
    let argument = match &e {
        Error::UnknownLink { link } if link == tip_link => "tip_link",
        Error::UnknownLink { link } if link == base_link => "base_link",
        _ => document,
    };
    error(format!("{argument}: {e}"))
}

/// The OSError of a failed read of `path`: the subclass of its errno (FileNotFoundError,
/// IsADirectoryError, PermissionError, …) with `filename` set, or the error's own without one.
fn read_error(path: &Path, e: std::io::Error) -> PyErr {
    let strerror = e.to_string();
    let strerror = match strerror.find(" (os error") {
        Some(i) => strerror[..i].to_owned(),
        None => strerror,
    };
    match e.raw_os_error() {
        // OSError(errno, strerror, filename) picks the subclass of the errno.
        Some(errno) => PyOSError::new_err((errno, strerror, path.to_string_lossy().into_owned())),
        None => PyErr::from(e),
    }
}

/// The bytes of the file at `path`, at most `cap + 1` of them, so that a huge file (or
/// /dev/zero) is refused by its reader, not read whole. A failed read raises [`read_error`].
fn read_capped(path: &Path, cap: usize) -> PyResult<Vec<u8>> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(cap as u64 + 1).read_to_end(&mut bytes))
        .map_err(|e| read_error(path, e))?;
    Ok(bytes)
}

// ---------------------------------------------------------------------------------------------
// Input

/// The NumPy dtype kinds of real numbers: boolean, signed and unsigned integer, floating point.
/// Complex numbers (whose imaginary part a cast to float64 drops), datetimes, timedeltas,
/// objects, strings, bytes and structured records are refused.
const REAL_KINDS: &[u8] = b"biuf";

/// Calls `f` with the shape and the entries (in C order) of an array-like argument, converted
/// to float64. A C-contiguous, aligned float64 NumPy array is copied straight from its buffer
/// (owned); anything else (lists, other real dtypes, strided views) is converted by NumPy first
/// (borrowed when NumPy's result is contiguous). An argument whose dtype (as NumPy reads it) is
/// not one of real numbers raises Ur5Error naming the argument and the dtype.
fn read_with<R>(
    obj: &Bound<'_, PyAny>,
    what: &str,
    f: impl FnOnce(&[usize], Cow<'_, [f64]>) -> PyResult<R>,
) -> PyResult<R> {
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>()
        && array.is_c_contiguous()
        // One copy of the buffer, without NumPy's conversion or the borrow checker's
        // bookkeeping (`to_vec` refuses an unaligned array, read below).
        && let Ok(data) = array.to_vec()
    {
        return f(array.shape(), Cow::Owned(data));
    }
    let unreadable = |e: PyErr| {
        error(format!(
            "{what}: cannot be read as an array of floats ({e})"
        ))
    };
    // NumPy's own reading first, so that a list of complex numbers is refused as an array of
    // them would be.
    let converted;
    let obj = match obj.cast::<PyUntypedArray>() {
        Ok(array) => array.clone(),
        Err(_) => {
            converted = numpy_asarray(obj).map_err(unreadable)?;
            converted.clone()
        }
    };
    let dtype = obj.dtype();
    if !REAL_KINDS.contains(&dtype.kind()) {
        return Err(error(format!(
            "{what}: expected real numbers, got an array of dtype {}",
            dtype.str().map_or_else(|_| "?".into(), |s| s.to_string())
        )));
    }
    let array: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj.extract().map_err(|e: PyErr| {
        error(format!(
            "{what}: cannot be read as an array of floats ({e})"
        ))
    })?;
    let view = array.as_array();
    match view.as_slice() {
        Some(data) => f(view.shape(), Cow::Borrowed(data)),
        // `iter` walks the logical (C) order whatever the strides.
        None => f(view.shape(), Cow::Owned(view.iter().copied().collect())),
    }
}

/// `numpy.asarray(obj)`: the array NumPy reads from an array-like object, dtype as found.
fn numpy_asarray<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    let asarray = obj.py().import("numpy")?.getattr("asarray")?;
    Ok(asarray.call1((obj,))?.cast_into::<PyUntypedArray>()?)
}

/// The shape and the entries (in C order) of an array-like argument, converted to float64.
fn read(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    read_with(obj, what, |shape, data| {
        Ok((shape.to_vec(), data.into_owned()))
    })
}

/// NumPy's notation of a shape: `()`, `(6,)`, `(2, 6)`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn wrong_shape(what: &str, expected: &str, shape: &[usize]) -> PyErr {
    error(format!(
        "{what}: expected shape {expected}, got {}",
        shape_text(shape)
    ))
}

/// One configuration or a batch of them.
enum Batch {
    One(Joints),
    /// N configurations, row after row (6 N angles).
    Many(Vec<f64>),
}

/// Joint angles of shape (6,) or (N, 6), each checked finite.
fn joints_batch(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<Batch> {
    read_with(obj, what, |shape, data| match shape[..] {
        [6] => {
            let q = Joints::from_column_slice(&data);
            check_joints(&q, what).map_err(core_error)?;
            Ok(Batch::One(q))
        }
        [_, 6] => {
            for (row, q) in data.chunks_exact(6).enumerate() {
                check_joints(&Joints::from_column_slice(q), what)
                    .map_err(|e| row_error(e, what, row))?;
            }
            // The rows stay flat, one buffer (the only copy of a float64 array's).
            Ok(Batch::Many(data.into_owned()))
        }
        _ => Err(wrong_shape(what, "(6,) or (N, 6)", shape)),
    })
}

/// Joint angles of shape (6,), checked finite.
fn joints(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<Joints> {
    read_with(obj, what, |shape, data| {
        if shape[..] != [6] {
            return Err(wrong_shape(what, "(6,)", shape));
        }
        let q = Joints::from_column_slice(&data);
        check_joints(&q, what).map_err(core_error)?;
        Ok(q)
    })
}

/// A rigid transform of shape (4, 4), validated by [`se3::pose_from_matrix`].
fn pose(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<Pose> {
    read_with(obj, what, |shape, data| {
        if shape[..] != [4, 4] {
            return Err(wrong_shape(what, "(4, 4)", shape));
        }
        se3::pose_from_matrix(&Matrix4::from_row_slice(&data), what).map_err(core_error)
    })
}

/// Rigid transforms of shape (N, 4, 4), each validated by [`se3::pose_from_matrix`].
fn poses(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<Vec<Pose>> {
    let (shape, data) = read(obj, what)?;
    if !matches!(shape[..], [_, 4, 4]) {
        return Err(wrong_shape(what, "(N, 4, 4)", &shape));
    }
    data.chunks_exact(16)
        .enumerate()
        .map(|(row, m)| {
            se3::pose_from_matrix(&Matrix4::from_row_slice(m), what)
                .map_err(|e| row_error(e, what, row))
        })
        .collect()
}

/// A 3×3 matrix, checked finite and within `ur5_core::se3::ORTHONORMAL_TOL` of a rotation
/// (returned as given, not projected).
fn rotation(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<Matrix3<f64>> {
    let (shape, data) = read(obj, what)?;
    if shape[..] != [3, 3] {
        return Err(wrong_shape(what, "(3, 3)", &shape));
    }
    let r = Matrix3::from_row_slice(&data);
    se3::rotation_from_matrix(&r, what).map_err(core_error)?;
    Ok(r)
}

/// A finite 3-vector.
fn vector3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    let (shape, data) = read(obj, what)?;
    if shape[..] != [3] {
        return Err(wrong_shape(what, "(3,)", &shape));
    }
    if let Some(i) = data.iter().position(|x| !x.is_finite()) {
        return Err(error(format!(
            "{what}: entry {i} is {}, entries must be finite",
            data[i]
        )));
    }
    Ok(Vector3::from_column_slice(&data))
}

// ---------------------------------------------------------------------------------------------
// Output

/// A float64 array of `shape` over `data` (C order), which it takes without a copy.
fn array<'py>(
    py: Python<'py>,
    shape: Vec<usize>,
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let owned = Array::from_shape_vec(IxDyn(&shape), data).map_err(|e| error(e.to_string()))?;
    Ok(PyArrayDyn::from_owned_array(py, owned))
}

/// A new float64 array of `shape` holding a copy of `data` (C order), one NumPy allocation.
fn array_of<'py>(
    py: Python<'py>,
    shape: &[usize],
    data: &[f64],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let view = ArrayView::from_shape(IxDyn(shape), data).map_err(|e| error(e.to_string()))?;
    Ok(PyArrayDyn::from_array(py, &view))
}

/// Writes the 4×4 homogeneous matrix of `g` in C order into `out`.
fn write_pose(out: &mut [f64; 16], g: &Pose) {
    out.copy_from_slice(g.to_homogeneous().transpose().as_slice());
}

fn pose_array<'py>(py: Python<'py>, g: &Pose) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mut out = [0.0; 16];
    write_pose(&mut out, g);
    array_of(py, &[4, 4], &out)
}

// ---------------------------------------------------------------------------------------------
// Robot

/// A six-joint serial arm of revolute joints (immutable).
///
/// Build it with `Robot.ur5()` (the UR5 from its DH table, with analytic inverse kinematics)
/// or from a URDF with `Robot.from_urdf` / `Robot.from_urdf_str` (kinematics by products of
/// exponentials; no inverse kinematics).
///
/// Conventions: metres and radians; poses are 4×4 homogeneous matrices of `tool0` in the base
/// frame of the model (`base`, UR's DH frame 0, for `Robot.ur5()`; the URDF's base link for a
/// URDF model); twists and Jacobian columns are (v, ω), linear part first.
///
/// Forward kinematics is the product of exponentials (Murray, Li & Sastry eq. 3.3)
/// g_st(q) = exp(ξ̂₁q₁) ··· exp(ξ̂₆q₆) g_st(0).
#[pyclass(frozen, eq, name = "Robot", module = "ur5")]
#[derive(PartialEq, serde::Serialize, serde::Deserialize)]
struct PyRobot {
    inner: Robot,
}

/// Batches of at least this many rows are computed on all cores.
const PARALLEL_BATCH: usize = 4096;

/// Applies `f` to one configuration or to each row of a batch (without the GIL, on the
/// `threads` allowed) and returns the results as an array of shape `item` or (N, *item); `f`
/// writes the `SIZE` C-order entries of one result (a size known at compile time, so the copies
/// are inlined).
fn map_joints<'py, const SIZE: usize>(
    py: Python<'py>,
    robot: &Robot,
    q: &Bound<'py, PyAny>,
    threads: Threads,
    item: &[usize],
    f: fn(&Robot, &Joints, &mut [f64; SIZE]),
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    match joints_batch(q, "q")? {
        Batch::One(q) => {
            let mut out = [0.0; SIZE];
            f(robot, &q, &mut out);
            array_of(py, item, &out)
        }
        Batch::Many(qs) => {
            let n = qs.len() / 6;
            let out = py.detach(|| {
                // Zeroed by the allocator (fresh pages need no clearing), then written in place,
                // in parallel for large batches.
                let mut out = vec![[0.0; SIZE]; n];
                let one = |(q, out): (&[f64], &mut [f64; SIZE])| {
                    f(robot, &Joints::from_column_slice(q), out)
                };
                if threads.parallel(n, PARALLEL_BATCH) {
                    threads.install(|| {
                        qs.par_chunks_exact(6).zip(out.par_iter_mut()).for_each(one);
                    })?;
                } else {
                    qs.chunks_exact(6).zip(out.iter_mut()).for_each(one);
                }
                PyResult::Ok(out.into_flattened())
            })?;
            let shape = std::iter::once(n).chain(item.iter().copied()).collect();
            array(py, shape, out)
        }
    }
}

/// `f` of each row of the batch `qs` (6 N angles), without the GIL, in parallel for large
/// batches on the `threads` allowed.
fn map_rows<T: Send>(
    py: Python<'_>,
    qs: &[f64],
    threads: Threads,
    f: impl Fn(&Joints) -> T + Sync,
) -> PyResult<Vec<T>> {
    let one = |q: &[f64]| f(&Joints::from_column_slice(q));
    py.detach(|| {
        if threads.parallel(qs.len() / 6, PARALLEL_BATCH) {
            threads.install(|| qs.par_chunks_exact(6).map(one).collect())
        } else {
            Ok(qs.chunks_exact(6).map(one).collect())
        }
    })
}

/// Entry `k` of each row.
fn column<const N: usize>(rows: &[[f64; N]], k: usize) -> Vec<f64> {
    rows.iter().map(|r| r[k]).collect()
}

impl PyRobot {
    /// `ik` of each pose of the batch `poses` (N, 4, 4), without the GIL, in parallel for
    /// large batches.
    fn ik_many(
        &self,
        py: Python<'_>,
        poses: &Bound<'_, PyAny>,
        q6_preferred: f64,
        threads: Threads,
    ) -> PyResult<Vec<IkSolutions>> {
        let goals = self::poses(poses, "poses")?;
        let robot = &self.inner;
        let solve = |g: &Pose| robot.ik(g, q6_preferred);
        let solved: Result<Vec<IkSolutions>, Error> = py.detach(|| {
            if threads.parallel(goals.len(), PARALLEL_BATCH / 8) {
                threads.install(|| goals.par_iter().map(solve).collect())
            } else {
                Ok(goals.iter().map(solve).collect())
            }
        })?;
        solved.map_err(core_error)
    }

    fn ik_core(&self, pose_obj: &Bound<'_, PyAny>, q6_preferred: f64) -> PyResult<IkSolutions> {
        let g = pose(pose_obj, "pose")?;
        self.inner.ik(&g, q6_preferred).map_err(core_error)
    }
}

#[pymethods]
impl PyRobot {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "Robot", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("Robot", state)
    }

    /// The UR5 from Universal Robots' published DH table, in the `base` frame (UR's DH frame
    /// 0, z up), with closed-form kinematics and analytic inverse kinematics.
    #[staticmethod]
    fn ur5() -> Self {
        Self {
            inner: Robot::ur5(),
        }
    }

    /// A Universal Robots arm by model name ("ur3", "ur5", "ur10", "ur3e", "ur5e", "ur7e",
    /// "ur8long", "ur10e", "ur12e", "ur15", "ur16e", "ur18", "ur20", "ur30"): its published DH
    /// table, joint limits and maximum joint speeds, in `base`, with analytic inverse
    /// kinematics. Raises Ur5Error for an unknown name, listing the names.
    ///
    /// `kinematics`: the path of the arm's own factory calibration, the YAML file Universal
    /// Robots' ROS 2 driver extracts (`ur_calibration`), as the description's
    /// `config/<model>/default_kinematics.yaml`. fk and the Jacobians are then those of the
    /// calibrated chain, and ik refines the solutions of the UR arm fitted to it to 1e-12. Raises
    /// OSError when the file cannot be read, Ur5Error naming the entry when it is malformed
    /// ("kinematics.forearm.pitch: missing").
    ///
    /// `tool`: the tool centre point in the flange frame tool0, a 4×4 rigid transform (by
    /// default the course gripper, `gripper_in_tool0()`; `numpy.eye(4)` for the bare flange);
    /// see `with_tool`.
    #[staticmethod]
    #[pyo3(signature = (model, kinematics = None, tool = None))]
    fn ur(
        model: Text,
        kinematics: Option<FsPath>,
        tool: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let model: UrModel = crate::control::choice(&model, "model")?;
        let robot = match kinematics {
            None => Robot::ur(model),
            Some(FsPath(path)) => {
                let fault = |e: Error| error(format!("kinematics: {e}"));
                let bytes = read_capped(&path, MAX_CALIBRATION_BYTES)?;
                let text = String::from_utf8(bytes).map_err(|_| {
                    error(format!("kinematics: {}: not UTF-8 text", path.display()))
                })?;
                let calibration = Calibration::from_yaml_str(&text).map_err(fault)?;
                Robot::ur_calibrated(model, &calibration).map_err(fault)?
            }
        };
        let inner = match tool {
            None => robot,
            Some(tool) => robot.with_tool(&pose(tool, "tool")?).map_err(core_error)?,
        };
        Ok(Self { inner })
    }

    /// The same robot carrying another tool: `tool` is the tool centre point in the flange
    /// frame tool0, a 4×4 rigid transform. The tasks (`move_place`, `trace`, `sweep`) then put
    /// that point at their goals, the floor check covers it, logs and figures draw it. fk and
    /// ik stay those of tool0: `robot.fk(q) @ robot.tool` is the tool's pose. Raises Ur5Error
    /// for a transform that is not finite and rigid.
    fn with_tool(&self, tool: &Bound<'_, PyAny>) -> PyResult<Self> {
        let tool = pose(tool, "tool")?;
        Ok(Self {
            inner: self.inner.clone().with_tool(&tool).map_err(core_error)?,
        })
    }

    /// The tool centre point in the flange frame tool0, a 4×4 array (the course gripper unless
    /// set by `with_tool` or `Robot.ur(..., tool=...)`).
    #[getter]
    fn tool<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        pose_array(py, self.inner.tool())
    }

    /// The tool's pose (4×4) of a flange pose `tool0_pose`: tool0_pose @ tool. Raises Ur5Error
    /// for a pose that is not a rigid transform.
    fn tool_pose<'py>(
        &self,
        py: Python<'py>,
        tool0_pose: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        pose_array(py, &self.inner.tool_pose(&pose(tool0_pose, "tool0_pose")?))
    }

    /// The flange goal (4×4) that puts the robot's tool at `tool_goal`: tool_goal @ inv(tool),
    /// the goal to give `ik` and the controllers, which drive tool0 (the module's `tool0_goal`
    /// is the course gripper's). Raises Ur5Error for a pose that is not a rigid transform.
    fn tool0_goal<'py>(
        &self,
        py: Python<'py>,
        tool_goal: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        pose_array(py, &self.inner.tool0_goal(&pose(tool_goal, "tool_goal")?))
    }

    /// The `hash` of the factory calibration of a robot made by `Robot.ur(..., kinematics=…)`
    /// (str; "" when the file has none), None for any other robot.
    #[getter]
    fn calibration_hash(&self) -> Option<String> {
        self.inner
            .calibration()
            .map(|c| c.hash.clone().unwrap_or_default())
    }

    /// The Universal Robots model name ("ur5e", …) of a robot made by `Robot.ur` or
    /// `Robot.ur5`, None for a URDF chain.
    #[getter]
    fn model(&self) -> Option<&'static str> {
        self.inner.model().map(ur5_core::Choice::name)
    }

    /// This robot with other maximum joint speeds `speeds` (6,) in rad/s, e.g. the reduced
    /// speeds of an arm's safety configuration. Raises Ur5Error for a speed that is not finite
    /// and positive.
    fn with_max_speeds(&self, speeds: &Bound<'_, PyAny>) -> PyResult<Self> {
        let speeds = joints(speeds, "speeds")?;
        self.inner
            .clone()
            .with_max_speeds(speeds.into())
            .map(|inner| Self { inner })
            .map_err(core_error)
    }

    /// The maximum joint speeds (rad/s), shape (6,): the arm's own (inf where a URDF gives none).
    #[getter]
    fn max_speeds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        array(py, vec![6], self.inner.max_speeds().to_vec())
    }

    /// Loads the chain from `base_link` to `tip_link` of the URDF file at `path` (str or
    /// os.PathLike): any two links of one tree, e.g. `base` to `tool0` (up from `base` to
    /// `base_link`, then down; a joint walked upward turns the other way, its q the URDF joint
    /// value). Joints must be revolute, continuous or fixed, six of them moving.
    ///
    /// Raises the OSError of its errno when the file cannot be read, with `filename` set
    /// (FileNotFoundError when missing, IsADirectoryError for a directory); Ur5Error when it is
    /// not UTF-8 text, cannot be parsed, is over 8 MiB or nests elements deeper than 64 levels,
    /// or the chain is unusable; the message starts with `path:` (or `base_link:` /
    /// `tip_link:` for a link the file lacks).
    #[staticmethod]
    #[pyo3(
        signature = (path, base_link = Text::from("base_link"), tip_link = Text::from("tool0")),
        text_signature = "(path, base_link='base_link', tip_link='tool0')"
    )]
    fn from_urdf(path: FsPath, base_link: Text, tip_link: Text) -> PyResult<Self> {
        let (path, base_link, tip_link) = (path.0, &*base_link, &*tip_link);
        let fault = |e| urdf_error(e, "path", base_link, tip_link);
        let bytes = read_capped(&path, MAX_URDF_BYTES)?;
        if bytes.len() > MAX_URDF_BYTES {
            return Err(fault(Error::UrdfTooLarge {
                limit: MAX_URDF_BYTES,
            }));
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            error(format!(
                "path: URDF: {}: not UTF-8 text ({e})",
                path.display()
            ))
        })?;
        Robot::from_urdf_str(&text, base_link, tip_link)
            .map(|inner| Self { inner })
            .map_err(fault)
    }

    /// Loads the chain from `base_link` to `tip_link` of a URDF document given as text
    /// (e.g. `ur5.UR5_URDF`): any two links of one tree, as `from_urdf`.
    ///
    /// Raises Ur5Error when the text cannot be parsed, is over 8 MiB or nests elements deeper
    /// than 64 levels, or the chain is unusable; the message starts with `xml:` (or
    /// `base_link:` / `tip_link:` for a link the document lacks).
    #[staticmethod]
    #[pyo3(
        signature = (xml, base_link = Text::from("base_link"), tip_link = Text::from("tool0")),
        text_signature = "(xml, base_link='base_link', tip_link='tool0')"
    )]
    fn from_urdf_str(xml: Text, base_link: Text, tip_link: Text) -> PyResult<Self> {
        let (base_link, tip_link) = (&*base_link, &*tip_link);
        Robot::from_urdf_str(&xml, base_link, tip_link)
            .map(|inner| Self { inner })
            .map_err(|e| urdf_error(e, "xml", base_link, tip_link))
    }

    /// The model's name (str).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// The frame every pose of the robot is in (str): "base" for `Robot.ur`, the chain's first
    /// link for a URDF (`from_urdf(path, "base_link", ...)` answers in "base_link").
    #[getter]
    fn base_frame(&self) -> &str {
        self.inner.base_frame()
    }

    /// The joint names, base to tip (list of 6 str).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().to_vec()
    }

    /// The joint limits in radians, an array of shape (6, 2): row i is (lower, upper) of
    /// joint i + 1 (±inf for a continuous URDF joint).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let data = self
            .inner
            .limits()
            .iter()
            .flat_map(|l| [l.lower, l.upper])
            .collect();
        array(py, vec![6, 2], data)
    }

    /// Forward kinematics g_st(q): the pose of the tip (`tool0`) in the base frame as a 4×4
    /// homogeneous matrix, g_st(q) = exp(ξ̂₁q₁) ··· exp(ξ̂₆q₆) g_st(0) (product of exponentials; the UR5
    /// model evaluates the equal closed-form DH product).
    ///
    /// q: joint angles (rad), shape (6,) -> (4, 4), or a batch (N, 6) -> (N, 4, 4) computed
    /// without the GIL.
    /// threads: the threads a batch may use (None: every core; 1: the calling thread only; k: a
    /// pool of at most k threads), large batches only (4096 rows or more) in parallel.
    #[pyo3(signature = (q, *, threads = None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        threads: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let threads = Threads::from_arg(threads)?;
        map_joints::<16>(py, &self.inner, q, threads, &[4, 4], |r, q, out| {
            write_pose(out, &r.fk(q))
        })
    }

    /// The body Jacobian J_b(q), shape (6, 6): column i is the twist of joint i + 1 in the tool
    /// frame, (v, ω) with the linear part in rows 0..3, so that the tool's body velocity is
    /// V_b = J_b q̇ (the hat of V_b is g⁻¹ ġ).
    ///
    /// q: shape (6,) -> (6, 6), or a batch (N, 6) -> (N, 6, 6) computed without the GIL.
    /// threads: the threads a batch may use (None: every core; 1: the calling thread only; k: a
    /// pool of at most k threads), large batches only (4096 rows or more) in parallel.
    #[pyo3(signature = (q, *, threads = None))]
    fn body_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        threads: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let threads = Threads::from_arg(threads)?;
        map_joints::<36>(py, &self.inner, q, threads, &[6, 6], |r, q, out| {
            out.copy_from_slice(r.body_jacobian(q).transpose().as_slice());
        })
    }

    /// The space Jacobian J_s(q) = Ad_g J_b(q), shape (6, 6): column i is the twist of joint
    /// i + 1 in the base frame, (v, ω) with the linear part in rows 0..3, so that the tool's
    /// spatial velocity is V_s = J_s q̇ (the hat of V_s is ġ g⁻¹).
    ///
    /// q: shape (6,) -> (6, 6), or a batch (N, 6) -> (N, 6, 6) computed without the GIL.
    /// threads: the threads a batch may use (None: every core; 1: the calling thread only; k: a
    /// pool of at most k threads), large batches only (4096 rows or more) in parallel.
    #[pyo3(signature = (q, *, threads = None))]
    fn space_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        threads: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let threads = Threads::from_arg(threads)?;
        map_joints::<36>(py, &self.inner, q, threads, &[6, 6], |r, q, out| {
            out.copy_from_slice(r.space_jacobian(q).transpose().as_slice());
        })
    }

    /// The pose in the base frame of each joint's link frame, shape (6, 4, 4): for the UR5 DH
    /// frames 1…6, the last being `tool0`.
    ///
    /// q: shape (6,) -> (6, 4, 4), or a batch (N, 6) -> (N, 6, 4, 4) computed without the GIL.
    /// threads: the threads a batch may use (None: every core; 1: the calling thread only; k: a
    /// pool of at most k threads), large batches only (4096 rows or more) in parallel.
    #[pyo3(signature = (q, *, threads = None))]
    fn frames<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        threads: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let threads = Threads::from_arg(threads)?;
        map_joints::<96>(py, &self.inner, q, threads, &[6, 4, 4], |r, q, out| {
            for (g, out) in r.frames(q).iter().zip(out.as_chunks_mut::<16>().0) {
                write_pose(out, g);
            }
        })
    }

    /// The manipulability measures of the body Jacobian, a dict with the smallest singular
    /// value "sigma_min", the inverse condition number "inverse_condition" = σ_min / σ_max and
    /// "det" = |det J_b|: floats for q of shape (6,), arrays (N,) for a batch (N, 6) (computed
    /// without the GIL on the `threads` allowed, as `fk`).
    #[pyo3(signature = (q, *, threads = None))]
    fn manipulability<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        threads: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let threads = Threads::from_arg(threads)?;
        let measures = |q: &Joints| {
            let m = self.inner.manipulability(q);
            [m.sigma_min, m.inverse_condition, m.det]
        };
        let dict = PyDict::new(py);
        let names = ["sigma_min", "inverse_condition", "det"];
        match joints_batch(q, "q")? {
            Batch::One(q) => {
                for (name, value) in names.iter().zip(measures(&q)) {
                    dict.set_item(name, value)?;
                }
            }
            Batch::Many(qs) => {
                let rows = map_rows(py, &qs, threads, measures)?;
                for (k, name) in names.iter().enumerate() {
                    dict.set_item(name, array(py, vec![rows.len()], column(&rows, k))?)?;
                }
            }
        }
        Ok(dict)
    }

    /// The safety checks the controllers apply before they execute a configuration, and their
    /// figures, as a dict: "floor_points" (the names of the six points checked against the
    /// floor, from the elbow to the tool), "floor_heights" (their z in base, m),
    /// "joint_limit_margins" (per joint, the distance to the nearer limit, rad, negative beyond
    /// it), "sigma_min", "inverse_condition" and "det" (as `manipulability`), "ok" (whether
    /// every check passes: within the joint limits, every point at least floor_margin above
    /// z = 0, the smallest measure at least singularity_threshold) and "violation" (why not, in
    /// the words of an abort, or None). For q (6,): arrays (6,), floats, a bool and a str or
    /// None; for a batch (N, 6): arrays (N, 6), (N,), a bool array (N,) and a list of N.
    ///
    /// floor_margin (m, default 0.01) and singularity_threshold (default 0.003) are the
    /// controllers' defaults unless given. Batches run without the GIL on the `threads`
    /// allowed, as `fk`.
    #[pyo3(signature = (q, *, floor_margin = None, singularity_threshold = None, threads = None))]
    fn check<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        floor_margin: Option<real::Real>,
        singularity_threshold: Option<real::Real>,
        threads: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let threads = Threads::from_arg(threads)?;
        let limits = checks::limits(floor_margin, singularity_threshold)?;
        let one = |q: &Joints| checks::Checked::of(&self.inner, &limits, q);
        match joints_batch(q, "q")? {
            Batch::One(q) => one(&q).to_dict(py),
            Batch::Many(qs) => checks::Checked::batch_dict(py, &map_rows(py, &qs, threads, one)?),
        }
    }

    /// Every joint configuration q with fk(q) = pose (the 4×4 pose of `tool0` in the robot's
    /// `base_frame`): a list of at most 8 IkSolution, each verified by forward kinematics
    /// (d_SO3 and d_R3 at most 1e-9; on a calibrated arm or a URDF near a UR arm refined to
    /// 1e-12), angles wrapped to [-π, π], no two alike. An unreachable pose gives [];
    /// `ik_reason` says why, `ik_unconverged` which refinements reached no solution of their
    /// own.
    ///
    /// q6_preferred: the value joint 6 takes where the wrist is singular (sin q5 ≈ 0); pass
    /// the current q6. Raises Ur5Error for an invalid pose or a chain that is no UR arm.
    #[pyo3(signature = (pose, *, q6_preferred = 0.0))]
    fn ik(
        &self,
        pose: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = real::real)] q6_preferred: f64,
    ) -> PyResult<Vec<PyIkSolution>> {
        Ok(self
            .ik_core(pose, q6_preferred)?
            .iter()
            .map(|&inner| PyIkSolution { inner })
            .collect())
    }

    /// Why `ik(pose)` lacks some or all branches, as a sentence (the first obstacle met), or
    /// None when every branch was found.
    #[pyo3(signature = (pose, *, q6_preferred = 0.0))]
    fn ik_reason(
        &self,
        pose: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = real::real)] q6_preferred: f64,
    ) -> PyResult<Option<String>> {
        Ok(self
            .ik_core(pose, q6_preferred)?
            .unreachable()
            .map(|u| u.to_string()))
    }

    /// The branches of `ik(pose)` whose refinement on a calibrated chain (or a URDF near a UR
    /// arm) reached no solution of their own (stopped short, or reached a solution of another
    /// branch), as (shoulder, elbow, wrist) tuples of "left"/"right", "up"/"down"
    /// and "up"/"down"; [] for a UR arm of its own, whose solutions are analytic.
    #[pyo3(signature = (pose, *, q6_preferred = 0.0))]
    fn ik_unconverged(
        &self,
        pose: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = real::real)] q6_preferred: f64,
    ) -> PyResult<Vec<(&'static str, &'static str, &'static str)>> {
        Ok(self
            .ik_core(pose, q6_preferred)?
            .unconverged()
            .map(|b| (b.shoulder.as_str(), b.elbow.as_str(), b.wrist.as_str()))
            .collect())
    }

    /// The solution of `pose` nearest to `current` (shape (6,)) in Euclidean joint distance,
    /// each joint taken as whichever of qi, qi − 2π, qi + 2π within the joint limits is
    /// closest to its current value (so q may lie outside [-π, π]); q6 at a wrist singularity
    /// keeps its current value. None when no solution fits the limits.
    fn ik_nearest(
        &self,
        pose: &Bound<'_, PyAny>,
        current: &Bound<'_, PyAny>,
    ) -> PyResult<Option<PyIkSolution>> {
        let g = self::pose(pose, "pose")?;
        let current = joints(current, "current")?;
        let nearest = self.inner.ik_nearest(&g, &current).map_err(core_error)?;
        Ok(nearest.map(|inner| PyIkSolution { inner }))
    }

    /// The course project's choice among the solutions of `pose`: elbow up, shoulder right,
    /// and wrist down within 0.3 m of the base axis (horizontal distance of the goal), wrist
    /// up beyond. None when that branch has no solution.
    #[pyo3(signature = (pose, *, q6_preferred = 0.0))]
    fn ik_course(
        &self,
        pose: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = real::real)] q6_preferred: f64,
    ) -> PyResult<Option<PyIkSolution>> {
        Ok(self
            .ik_core(pose, q6_preferred)?
            .course()
            .map(|inner| PyIkSolution { inner }))
    }

    /// `ik` of each pose of a batch of shape (N, 4, 4), computed without the GIL on the
    /// `threads` allowed (as `fk`): a list of N lists of IkSolution.
    #[pyo3(signature = (poses, *, q6_preferred = 0.0, threads = None))]
    fn ik_batch(
        &self,
        py: Python<'_>,
        poses: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = real::real)] q6_preferred: f64,
        threads: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<Vec<PyIkSolution>>> {
        let solved = self.ik_many(py, poses, q6_preferred, Threads::from_arg(threads)?)?;
        Ok(solved
            .iter()
            .map(|s| s.iter().map(|&inner| PyIkSolution { inner }).collect())
            .collect())
    }

    /// `ik` of each pose of a batch (N, 4, 4) as arrays, computed as `ik_batch`: a dict with
    /// "q" (N, 8, 6), the k-th solution of pose i in q[i, k] in the order of `ik` (NaN where
    /// pose i has fewer than k + 1), "valid" (N, 8) (whether q[i, k] is a solution), and the
    /// branch labels "shoulder" ("left"/"right"), "elbow" and "wrist" ("up"/"down"), string
    /// arrays (N, 8), "" where no solution is.
    #[pyo3(signature = (poses, *, q6_preferred = 0.0, threads = None))]
    fn ik_array<'py>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = real::real)] q6_preferred: f64,
        threads: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let solved = self.ik_many(py, poses, q6_preferred, Threads::from_arg(threads)?)?;
        checks::ik_arrays(py, &solved)
    }

    /// A hash of the robot's whole state, so that equal robots hash alike (dict keys, sets).
    fn __hash__(&self) -> PyResult<u64> {
        Ok(crate::pickling::checksum(&crate::pickling::state(
            "Robot",
            &self.inner,
        )?))
    }

    fn __repr__(&self) -> String {
        let ik = match (self.inner.ur_geometry(), self.inner.ur_fit()) {
            (Some(_), _) => "analytic",
            (None, Some(fit)) if fit.is_exact() => "analytic",
            (None, Some(_)) => "refined",
            (None, None) => "none",
        };
        format!("Robot(name='{}', ik='{ik}')", self.inner.name())
    }
}

// ---------------------------------------------------------------------------------------------
// IkSolution

/// One inverse-kinematics solution: joint angles and the branch they lie on.
///
/// Attributes: `q` (float64 array (6,), rad), `shoulder` ("left" or "right": the side of the
/// reach the shoulder offset lies on, seen from above), `elbow` ("up" or "down": the elbow
/// above or below the shoulder–wrist line), `wrist` ("up" or "down": wrist 3, the wrist centre,
/// above or below wrist 2; when level, "up" means farther out along the reach).
#[pyclass(frozen, eq, name = "IkSolution", module = "ur5")]
#[derive(PartialEq, serde::Serialize, serde::Deserialize)]
struct PyIkSolution {
    inner: IkSolution,
}

#[pymethods]
impl PyIkSolution {
    /// Pickling and copying: `ur5._pickle.restore` of the kind and the state.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::pickling::reduce(py, "IkSolution", self)
    }

    /// The object of a pickled state (see `__reduce__`).
    #[staticmethod]
    fn _from_state(state: &[u8]) -> PyResult<Self> {
        crate::pickling::restore("IkSolution", state)
    }

    /// The joint angles, radians, a float64 array of shape (6,) (a fresh copy).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.q.as_slice())
    }

    /// "left" or "right".
    #[getter]
    fn shoulder(&self) -> &'static str {
        self.inner.branch.shoulder.as_str()
    }

    /// "up" or "down".
    #[getter]
    fn elbow(&self) -> &'static str {
        self.inner.branch.elbow.as_str()
    }

    /// "up" or "down".
    #[getter]
    fn wrist(&self) -> &'static str {
        self.inner.branch.wrist.as_str()
    }

    fn __repr__(&self) -> String {
        let q: Vec<String> = self.inner.q.iter().map(|x| format!("{x:.6}")).collect();
        format!(
            "IkSolution(q=[{}], shoulder='{}', elbow='{}', wrist='{}')",
            q.join(", "),
            self.shoulder(),
            self.elbow(),
            self.wrist()
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Functions

/// Rotation distance d_SO3(R, Rd) = ||R − Rd||_F = sqrt(tr((R − Rd)(R − Rd)ᵀ)), the Frobenius
/// norm; a rotation error of angle θ gives 2√2·|sin(θ/2)|. R and Rd: rotation matrices (3, 3).
#[pyfunction]
#[allow(non_snake_case)]
fn d_so3(R: &Bound<'_, PyAny>, Rd: &Bound<'_, PyAny>) -> PyResult<f64> {
    Ok(ur5_core::d_so3(&rotation(R, "R")?, &rotation(Rd, "Rd")?))
}

/// Position distance d_R3(r, rd) = ||r − rd||, the Euclidean norm; r and rd of shape (3,).
#[pyfunction]
fn d_r3(r: &Bound<'_, PyAny>, rd: &Bound<'_, PyAny>) -> PyResult<f64> {
    Ok(ur5_core::d_r3(&vector3(r, "r")?, &vector3(rd, "rd")?))
}

/// g_tool0_gripper, the gripper's tool centre point in `tool0` (4, 4): the rotation Rz(−π/2)
/// with the translation (0, 0, GRIPPER_LENGTH).
#[pyfunction]
fn gripper_in_tool0(py: Python<'_>) -> PyResult<Bound<'_, PyArrayDyn<f64>>> {
    pose_array(py, &frames::gripper_in_tool0())
}

/// The tool0 goal (4, 4) that puts the course gripper at `gripper_goal` (4, 4, in `base`):
/// g_base_tool0 = g_base_gripper · g_tool0_gripper⁻¹ (for a robot's own tool, the method
/// `Robot.tool0_goal`).
#[pyfunction]
fn tool0_goal<'py>(
    py: Python<'py>,
    gripper_goal: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    pose_array(
        py,
        &frames::tool0_goal(&pose(gripper_goal, "gripper_goal")?),
    )
}

/// The pose (4, 4) of the teach pendant's `p[x, y, z, rx, ry, rz]` (6,): the position in metres
/// and the rotation vector in radians, g = (e^r̂, p). Raises Ur5Error for a wrong shape or a
/// value that is not finite.
#[pyfunction]
fn from_ur_pose<'py>(
    py: Python<'py>,
    p: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let p = joints(p, "p")?;
    pose_array(py, &se3::from_ur_pose(&p.into()))
}

/// A pose (4, 4) as the teach pendant shows it, `p[x, y, z, rx, ry, rz]` (6,): the rotation
/// vector's angle in [0, π].
#[pyfunction]
fn to_ur_pose<'py>(
    py: Python<'py>,
    pose: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let g = crate::pose(pose, "pose")?;
    array(py, vec![6], se3::to_ur_pose(&g).to_vec())
}

/// The course gripper's pose (4, 4) of a tool0 pose (4, 4): g_base_gripper = g_base_tool0 ·
/// g_tool0_gripper (for a robot's own tool, the method `Robot.tool_pose`).
#[pyfunction]
fn gripper_pose<'py>(
    py: Python<'py>,
    tool0_pose: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    pose_array(py, &frames::gripper_pose(&pose(tool0_pose, "tool0_pose")?))
}

/// g_base_link_base, the pose (4, 4) of `base` (UR's DH frame 0) in a ROS URDF's `base_link`:
/// the rotation Rz(π), its own inverse.
#[pyfunction]
fn base_in_base_link(py: Python<'_>) -> PyResult<Bound<'_, PyArrayDyn<f64>>> {
    pose_array(py, &frames::base_in_base_link())
}

/// A pose (4, 4) given in `base` expressed in `base_link`: g_base_link_x = g_base_link_base ·
/// g_base_x.
#[pyfunction]
fn to_base_link<'py>(
    py: Python<'py>,
    pose: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    pose_array(py, &frames::to_base_link(&self::pose(pose, "pose")?))
}

/// A pose (4, 4) given in `base_link` expressed in `base`: g_base_x = g_base_link_base⁻¹ ·
/// g_base_link_x.
#[pyfunction]
fn from_base_link<'py>(
    py: Python<'py>,
    pose: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    pose_array(py, &frames::from_base_link(&self::pose(pose, "pose")?))
}

/// UR5 kinematics and control (ur5-core): product-of-exponentials forward kinematics, body and
/// space Jacobians with (v, ω) columns, manipulability, analytic inverse kinematics with all
/// eight branches, URDF models, the fixed frame transforms, the controllers as iterators of
/// control ticks, the move-and-place task, the trace task and the robustness sweep.
#[pymodule]
fn _ur5(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Ur5Error", py.get_type::<Ur5Error>())?;
    m.add_class::<PyRobot>()?;
    m.add_class::<PyIkSolution>()?;
    m.add_function(wrap_pyfunction!(d_so3, m)?)?;
    m.add_function(wrap_pyfunction!(d_r3, m)?)?;
    m.add_function(wrap_pyfunction!(gripper_in_tool0, m)?)?;
    m.add_function(wrap_pyfunction!(tool0_goal, m)?)?;
    m.add_function(wrap_pyfunction!(gripper_pose, m)?)?;
    m.add_function(wrap_pyfunction!(from_ur_pose, m)?)?;
    m.add_function(wrap_pyfunction!(to_ur_pose, m)?)?;
    m.add_function(wrap_pyfunction!(rigid::se3_exp, m)?)?;
    m.add_function(wrap_pyfunction!(rigid::se3_log, m)?)?;
    m.add_function(wrap_pyfunction!(rigid::se3_adjoint, m)?)?;
    m.add_function(wrap_pyfunction!(rigid::se3_inv, m)?)?;
    m.add_function(wrap_pyfunction!(rigid::se3_hat, m)?)?;
    m.add_function(wrap_pyfunction!(rigid::se3_vee, m)?)?;
    m.add_function(wrap_pyfunction!(base_in_base_link, m)?)?;
    m.add_function(wrap_pyfunction!(to_base_link, m)?)?;
    m.add_function(wrap_pyfunction!(from_base_link, m)?)?;
    m.add_class::<control::PyStep>()?;
    m.add_class::<control::PyOutcome>()?;
    m.add_class::<control::PyResolvedRate>()?;
    m.add_class::<control::PyTransposeJacobian>()?;
    m.add_class::<control::PyDampedLeastSquares>()?;
    m.add_class::<control::PyJointMove>()?;
    m.add_class::<control::PyCartesianLine>()?;
    m.add_class::<control::PyJacobianController>()?;
    m.add_class::<reference::PyTrajectory>()?;
    m.add_class::<reference::PyWaypoints>()?;
    m.add_class::<reference::PyPoseFunction>()?;
    m.add_class::<task::PySegmentReport>()?;
    m.add_class::<task::PyMovePlaceResult>()?;
    m.add_function(wrap_pyfunction!(task::move_place, m)?)?;
    m.add(
        "MOVE_PLACE_SEGMENTS",
        pyo3::types::PyTuple::new(py, ur5_core::task::SEGMENTS)?,
    )?;
    m.add_class::<trace::PyTraceSegment>()?;
    m.add_class::<trace::PyTraceResult>()?;
    m.add_function(wrap_pyfunction!(trace::trace, m)?)?;
    m.add_function(wrap_pyfunction!(trace::tree_outline, m)?)?;
    m.add(
        "TRACE_SEGMENTS",
        pyo3::types::PyTuple::new(py, ur5_core::task::TRACE_SEGMENTS)?,
    )?;
    m.add_class::<sweep::PySweepResult>()?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_pair, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_job, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_chunk, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_merge, m)?)?;
    m.add_function(wrap_pyfunction!(files::write_mcap, m)?)?;
    m.add_function(wrap_pyfunction!(files::plot, m)?)?;
    m.add("UR5_URDF", ur5_core::urdf::UR5_URDF)?;
    m.add("GRIPPER_LENGTH", frames::GRIPPER_LENGTH)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
