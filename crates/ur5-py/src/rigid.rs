//! Rigid motions for Python, `ur5.se3`: exp, log, adjoint, hat, vee and inv of the core's
//! [`ur5_core::se3`], one at a time or batched over a leading axis.

use numpy::PyArrayDyn;
use pyo3::prelude::*;
use ur5_core::nalgebra::{Matrix3, Matrix4, Vector3, Vector6};
use ur5_core::se3::{self, Twist};
use ur5_core::{Error, Pose};

use crate::{array, error, read, row_error, shape_text, write_pose};

/// Applies `f` to one item of shape `item` or to each item of a batch (N, *item) and returns
/// the results as an array of shape `out` or (N, *out). Every entry must be finite; `f` may
/// refuse an item with a core error about `what` (named `what[row]` in a batch).
fn map_items<'py, const OUT: usize>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    what: &'static str,
    item: &[usize],
    out: &[usize],
    f: impl Fn(&[f64]) -> Result<[f64; OUT], Error>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (shape, data) = read(obj, what)?;
    let batched = match &shape[..] {
        s if s == item => false,
        [_, rest @ ..] if rest == item => true,
        _ => {
            let many: Vec<String> = item.iter().map(usize::to_string).collect();
            return Err(error(format!(
                "{what}: expected shape {} or (N, {}), got {}",
                shape_text(item),
                many.join(", "),
                shape_text(&shape)
            )));
        }
    };
    let size: usize = item.iter().product();
    let name = |row: usize| {
        if batched {
            format!("{what}[{row}]")
        } else {
            what.to_owned()
        }
    };
    let mut results = Vec::with_capacity(data.len() / size.max(1) * OUT);
    for (row, entries) in data.chunks_exact(size).enumerate() {
        if let Some(i) = entries.iter().position(|x| !x.is_finite()) {
            return Err(error(format!(
                "{}: entry {i} is {}, entries must be finite",
                name(row),
                entries[i]
            )));
        }
        let result = f(entries).map_err(|e| {
            if batched {
                row_error(e, what, row)
            } else {
                crate::core_error(e)
            }
        })?;
        results.extend_from_slice(&result);
    }
    let shape = if batched {
        std::iter::once(shape[0])
            .chain(out.iter().copied())
            .collect()
    } else {
        out.to_vec()
    };
    array(py, shape, results)
}

/// The validated pose of the 16 C-order entries of a 4×4 matrix.
fn pose_of(entries: &[f64], what: &'static str) -> Result<Pose, Error> {
    se3::pose_from_matrix(&Matrix4::from_row_slice(entries), what)
}

/// The 16 C-order entries of a pose.
fn pose_entries(g: &Pose) -> [f64; 16] {
    let mut out = [0.0; 16];
    write_pose(&mut out, g);
    out
}

/// The C-order entries of an n×n matrix.
fn matrix_entries<const N: usize, const OUT: usize>(
    m: &ur5_core::nalgebra::SMatrix<f64, N, N>,
) -> [f64; OUT] {
    let mut out = [0.0; OUT];
    out.copy_from_slice(m.transpose().as_slice());
    out
}

/// The rigid motion e^ξ̂ of a twist ξ = (v, ω) (Murray, Li & Sastry eq. 2.36): xi (6,) → (4, 4),
/// or (N, 6) → (N, 4, 4).
#[pyfunction]
pub(crate) fn se3_exp<'py>(
    py: Python<'py>,
    xi: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    map_items::<16>(py, xi, "xi", &[6], &[4, 4], |x| {
        let g = Twist::from_vector(&Vector6::from_column_slice(x)).exp();
        // Finite entries whose squares overflow (|w| beyond 1e154) give no rotation.
        se3::validate_pose(&g, "xi").map(|g| pose_entries(&g))
    })
}

/// The twist ξ = (v, ω) with e^ξ̂ = g and ‖ω‖ ∈ [0, π]: g (4, 4) → (6,), or (N, 4, 4) → (N, 6).
#[pyfunction]
pub(crate) fn se3_log<'py>(
    py: Python<'py>,
    g: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    map_items::<6>(py, g, "g", &[4, 4], &[6], |m| {
        let xi = Twist::log(&pose_of(m, "g")?).to_vector();
        Ok(xi.into())
    })
}

/// The adjoint Ad_g = [[R, p̂R], [0, R]] (Murray, Li & Sastry eq. 2.58, (v, ω) order), which
/// maps a twist in g's frame to the frame g is expressed in: g (4, 4) → (6, 6), or
/// (N, 4, 4) → (N, 6, 6).
#[pyfunction]
pub(crate) fn se3_adjoint<'py>(
    py: Python<'py>,
    g: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    map_items::<36>(py, g, "g", &[4, 4], &[6, 6], |m| {
        Ok(matrix_entries(&se3::adjoint(&pose_of(m, "g")?)))
    })
}

/// The inverse g⁻¹ = [[Rᵀ, −Rᵀp], [0, 1]] of a rigid transform: g (4, 4) → (4, 4), or
/// (N, 4, 4) → (N, 4, 4).
#[pyfunction]
pub(crate) fn se3_inv<'py>(
    py: Python<'py>,
    g: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    map_items::<16>(py, g, "g", &[4, 4], &[4, 4], |m| {
        Ok(pose_entries(&pose_of(m, "g")?.inverse()))
    })
}

/// The hat map: a twist (v, ω) (6,) → ξ̂ = [[ω̂, v], [0, 0]] (4, 4); a vector ω (3,) → the
/// skew-symmetric ω̂ (3, 3) with ω̂x = ω × x; batched over a leading axis.
#[pyfunction]
pub(crate) fn se3_hat<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (shape, _) = read(x, "x")?;
    if !matches!(shape.last(), Some(3 | 6)) {
        return Err(error(format!(
            "x: expected shape (3,), (6,), (N, 3) or (N, 6), got {}",
            shape_text(&shape)
        )));
    }
    if shape.last() == Some(&3) {
        map_items::<9>(py, x, "x", &[3], &[3, 3], |w| {
            Ok(matrix_entries(&se3::hat(&Vector3::from_column_slice(w))))
        })
    } else {
        map_items::<16>(py, x, "x", &[6], &[4, 4], |x| {
            let xi = Twist::from_vector(&Vector6::from_column_slice(x));
            Ok(matrix_entries(&xi.hat()))
        })
    }
}

/// The inverse of hat: ξ̂ (4, 4) → (v, ω) (6,), ω̂ (3, 3) → ω (3,); batched over a leading axis.
/// The symmetric part of the rotation block and the bottom row are ignored.
#[pyfunction]
pub(crate) fn se3_vee<'py>(
    py: Python<'py>,
    m: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (shape, _) = read(m, "m")?;
    if !matches!(shape.last(), Some(3 | 4)) {
        return Err(error(format!(
            "m: expected shape (3, 3), (4, 4), (N, 3, 3) or (N, 4, 4), got {}",
            shape_text(&shape)
        )));
    }
    if shape.last() == Some(&3) {
        map_items::<3>(py, m, "m", &[3, 3], &[3], |w| {
            Ok(se3::vee(&Matrix3::from_row_slice(w)).into())
        })
    } else {
        map_items::<6>(py, m, "m", &[4, 4], &[6], |x| {
            Ok(Twist::vee(&Matrix4::from_row_slice(x)).to_vector().into())
        })
    }
}
