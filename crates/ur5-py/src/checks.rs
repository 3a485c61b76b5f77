//! The figures of `Robot.check` and the arrays of `Robot.ik_array`.

use numpy::{PyArray1, PyArrayMethods, PyFixedUnicode};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ur5_core::control::{AbortReason, Overrides, Settings};
use ur5_core::safety::ArmPoint;
use ur5_core::{IkSolutions, Joints, Robot, SafetyLimits};

use crate::array;
use crate::real::Real;

/// The controllers' default safety limits with `floor_margin` and `singularity_threshold`
/// replaced where given, checked as any controller's settings are (Ur5Error naming the keyword).
pub(crate) fn limits(
    floor_margin: Option<Real>,
    singularity_threshold: Option<Real>,
) -> PyResult<SafetyLimits> {
    let overrides = Overrides {
        floor_margin: floor_margin.map(Real::get),
        singularity_threshold: singularity_threshold.map(Real::get),
        ..Overrides::default()
    };
    Ok(crate::control::apply(&overrides, Settings::default())?.safety)
}

/// The checks of one configuration and their figures.
pub(crate) struct Checked {
    floor_heights: [f64; 6],
    margins: [f64; 6],
    measures: [f64; 3],
    /// Why the configuration may not be executed, in the words of an abort.
    violation: Option<String>,
}

/// The points checked against the floor, in the order of their heights.
const FLOOR_POINTS: [ArmPoint; 6] = [
    ArmPoint::Elbow,
    ArmPoint::Wrist1,
    ArmPoint::Wrist2,
    ArmPoint::Wrist3,
    ArmPoint::Tool0,
    ArmPoint::Gripper,
];

impl Checked {
    /// The checks of `limits` at `q` (finite) on `robot`.
    pub(crate) fn of(robot: &Robot, limits: &SafetyLimits, q: &Joints) -> Self {
        let heights = robot.floor_heights(q);
        let m = robot.manipulability(q);
        let margins = std::array::from_fn(|i| {
            let l = robot.limits()[i];
            f64::min(q[i] - l.lower, l.upper - q[i])
        });
        let violation = limits
            .check_joint_values(robot, q)
            .and_then(|()| limits.check_floor(&heights))
            .and_then(|()| limits.check_manipulability(&m))
            .err()
            .map(|v| AbortReason::from(v).to_string());
        Self {
            floor_heights: heights.map(|(_, z)| z),
            margins,
            measures: [m.sigma_min, m.inverse_condition, m.det],
            violation,
        }
    }

    /// The dict of one configuration.
    pub(crate) fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = Self::common(py)?;
        dict.set_item(
            "floor_heights",
            array(py, vec![6], self.floor_heights.to_vec())?,
        )?;
        dict.set_item(
            "joint_limit_margins",
            array(py, vec![6], self.margins.to_vec())?,
        )?;
        for (name, value) in MEASURES.iter().zip(self.measures) {
            dict.set_item(name, value)?;
        }
        dict.set_item("ok", self.violation.is_none())?;
        dict.set_item("violation", self.violation.clone())?;
        Ok(dict)
    }

    /// The dict of a batch, arrays with a leading axis.
    pub(crate) fn batch_dict<'py>(py: Python<'py>, rows: &[Self]) -> PyResult<Bound<'py, PyDict>> {
        let n = rows.len();
        let dict = Self::common(py)?;
        let flat = |f: fn(&Self) -> &[f64; 6]| rows.iter().flat_map(|r| *f(r)).collect();
        dict.set_item(
            "floor_heights",
            array(py, vec![n, 6], flat(|r| &r.floor_heights))?,
        )?;
        dict.set_item(
            "joint_limit_margins",
            array(py, vec![n, 6], flat(|r| &r.margins))?,
        )?;
        for (k, name) in MEASURES.iter().enumerate() {
            dict.set_item(
                name,
                array(py, vec![n], rows.iter().map(|r| r.measures[k]).collect())?,
            )?;
        }
        let ok: Vec<bool> = rows.iter().map(|r| r.violation.is_none()).collect();
        dict.set_item("ok", PyArray1::from_vec(py, ok))?;
        let why: Vec<Option<String>> = rows.iter().map(|r| r.violation.clone()).collect();
        dict.set_item("violation", why)?;
        Ok(dict)
    }

    /// A dict with the entries every check has: the names of the floor points.
    fn common(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("floor_points", FLOOR_POINTS.map(|p| p.as_str()).to_vec())?;
        Ok(dict)
    }
}

/// The names of the manipulability measures, in the order of [`Checked`]'s.
const MEASURES: [&str; 3] = ["sigma_min", "inverse_condition", "det"];

/// The most solutions of one pose.
const SLOTS: usize = 8;

/// A label as a NumPy string of at most 5 characters ("" for none).
fn label(text: &str) -> PyFixedUnicode<5> {
    let mut out = [0; 5];
    for (o, c) in out.iter_mut().zip(text.chars()) {
        *o = c as u32;
    }
    PyFixedUnicode(out)
}

/// The dict of `Robot.ik_array` for the solutions of each pose.
pub(crate) fn ik_arrays<'py>(
    py: Python<'py>,
    solved: &[IkSolutions],
) -> PyResult<Bound<'py, PyDict>> {
    let n = solved.len();
    let mut q = vec![f64::NAN; n * SLOTS * 6];
    let mut valid = vec![false; n * SLOTS];
    let mut labels = [(); 3].map(|()| vec![label(""); n * SLOTS]);
    for (i, solutions) in solved.iter().enumerate() {
        for (k, s) in solutions.iter().enumerate() {
            let slot = i * SLOTS + k;
            q[slot * 6..slot * 6 + 6].copy_from_slice(s.q.as_slice());
            valid[slot] = true;
            let b = s.branch;
            for (l, text) in
                labels
                    .iter_mut()
                    .zip([b.shoulder.as_str(), b.elbow.as_str(), b.wrist.as_str()])
            {
                l[slot] = label(text);
            }
        }
    }
    let dict = PyDict::new(py);
    dict.set_item("q", array(py, vec![n, SLOTS, 6], q)?)?;
    dict.set_item("valid", PyArray1::from_vec(py, valid).reshape([n, SLOTS])?)?;
    for (name, l) in ["shoulder", "elbow", "wrist"].iter().zip(labels) {
        dict.set_item(name, PyArray1::from_vec(py, l).reshape([n, SLOTS])?)?;
    }
    Ok(dict)
}
