//! Pose-error metrics and manipulability measures.

use crate::{Jacobian, Joints, Pose, Robot, UrGeometry};
use nalgebra::{Matrix3, Matrix6, SVD, SymmetricEigen, Vector3, Vector6};

/// Rotation distance d_SO(3)(R, R_d) = sqrt(tr((R − R_d)(R − R_d)ᵀ)), the Frobenius norm of
/// R − R_d. A rotation error of angle θ gives 2√2·|sin(θ/2)|.
pub fn d_so3(r: &Matrix3<f64>, r_desired: &Matrix3<f64>) -> f64 {
    (r - r_desired).norm()
}

/// Position distance d_R3(r, r_d) = ‖r − r_d‖.
pub fn d_r3(r: &Vector3<f64>, r_desired: &Vector3<f64>) -> f64 {
    (r - r_desired).norm()
}

/// Both distances of a pose from a desired one, (d_SO3, d_R3).
pub fn pose_distance(g: &Pose, g_desired: &Pose) -> (f64, f64) {
    (
        d_so3(g.rotation.matrix(), g_desired.rotation.matrix()),
        d_r3(&g.translation.vector, &g_desired.translation.vector),
    )
}

/// The three manipulability measures of a Jacobian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Manipulability {
    /// The smallest singular value σ_min.
    pub sigma_min: f64,
    /// The inverse condition number σ_min / σ_max (0 when J = 0).
    pub inverse_condition: f64,
    /// |det J|.
    pub det: f64,
}

impl Manipulability {
    /// The measures of `j`, from its singular values.
    pub fn of(j: &Jacobian) -> Self {
        let sv = singular_values(j);
        let (sigma_min, sigma_max) = (sv.min(), sv.max());
        let inverse_condition = if sigma_max > 0.0 {
            sigma_min / sigma_max
        } else {
            0.0
        };
        Self {
            sigma_min,
            inverse_condition,
            det: j.determinant().abs(),
        }
    }

    /// The smallest of the three measures, the one compared with a singularity threshold.
    pub fn smallest(&self) -> f64 {
        self.sigma_min.min(self.inverse_condition).min(self.det)
    }
}

/// Iteration budget of the singular value decomposition. nalgebra's unbounded SVD can cycle
/// forever on some rank-deficient 6×6 Jacobians (seen at the elbow singularity, sin q₃ = 0).
const SVD_MAX_ITERATIONS: usize = 500;

/// The singular values of `j`: by SVD within [`SVD_MAX_ITERATIONS`], else as √λ of the
/// eigenvalues of JᵀJ; all zero if neither converges, so the Jacobian reads as singular.
fn singular_values(j: &Jacobian) -> Vector6<f64> {
    if let Some(svd) = SVD::try_new_unordered(*j, false, false, f64::EPSILON, SVD_MAX_ITERATIONS) {
        return svd.singular_values;
    }
    match SymmetricEigen::try_new(j.transpose() * j, f64::EPSILON, SVD_MAX_ITERATIONS) {
        Some(eigen) => eigen.eigenvalues.map(|x| x.max(0.0).sqrt()),
        None => Vector6::zeros(),
    }
}

impl Robot {
    /// The manipulability measures of the body Jacobian at `q`.
    pub fn manipulability(&self, q: &Joints) -> Manipulability {
        Manipulability::of(&self.body_jacobian(q))
    }
}

impl UrGeometry {
    /// det J_b in closed form: a₂a₃ sin q₃ sin q₅ (a₂ cos q₂ + a₃ cos(q₂+q₃) + d₅ sin(q₂+q₃+q₄)).
    ///
    /// Its three factors are the three singularities of a UR arm: elbow stretched (sin q₃ = 0),
    /// wrist axes aligned (sin q₅ = 0), wrist centre on the joint-1 axis (last factor).
    pub fn jacobian_det(&self, q: &Joints) -> f64 {
        let q23 = q[1] + q[2];
        self.a2
            * self.a3
            * q[2].sin()
            * q[4].sin()
            * (self.a2 * q[1].cos() + self.a3 * q23.cos() + self.d5 * (q23 + q[3]).sin())
    }
}

/// Manipulability of a sequence of Jacobians that change little from one call to the next,
/// the per-run scratch of a controller.
///
/// The singular values come from one-sided Jacobi rotations (Hestenes): the columns of W = J V
/// are rotated pairwise until orthogonal, then σᵢ = ‖wᵢ‖ and V holds the right singular
/// vectors. Starting from the previous call's V, one or two sweeps suffice where a cold
/// decomposition needs six or more. Columns left at an angle cos θ = δ from orthogonal perturb
/// the σᵢ by O(δ²), so [`JACOBI_TOL`] = 1e-9 leaves them exact to rounding; they agree with
/// [`Manipulability::of`] to about 1e-15.
#[derive(Debug, Clone)]
pub struct ManipulabilityTracker {
    v: [Vector6<f64>; 6],
    calls: u32,
}

/// Columns count as orthogonal when |wₚ·w_q| ≤ this · ‖wₚ‖‖w_q‖.
pub const JACOBI_TOL: f64 = 1e-9;

/// Sweeps before giving up on a decomposition (it then restarts cold on the next call).
const JACOBI_MAX_SWEEPS: usize = 40;

/// Calls between re-orthonormalisations of V against rounding drift.
const JACOBI_REFRESH: u32 = 4096;

impl Default for ManipulabilityTracker {
    fn default() -> Self {
        Self {
            v: identity_columns(),
            calls: 0,
        }
    }
}

fn identity_columns() -> [Vector6<f64>; 6] {
    std::array::from_fn(|i| Vector6::from_fn(|r, _| if r == i { 1.0 } else { 0.0 }))
}

impl ManipulabilityTracker {
    /// A tracker with no history.
    pub fn new() -> Self {
        Self::default()
    }

    /// The three measures of `j`.
    pub fn measure(&mut self, j: &Jacobian) -> Manipulability {
        let sv = self.singular_values(j);
        let (sigma_min, sigma_max) = (sv.min(), sv.max());
        let inverse_condition = if sigma_max > 0.0 {
            sigma_min / sigma_max
        } else {
            0.0
        };
        Manipulability {
            sigma_min,
            inverse_condition,
            det: j.determinant().abs(),
        }
    }

    /// The singular values of `j` (unordered).
    pub fn singular_values(&mut self, j: &Jacobian) -> Vector6<f64> {
        if !j.iter().all(|x| x.is_finite()) {
            self.v = identity_columns();
            return singular_values(j);
        }
        self.calls += 1;
        if self.calls.is_multiple_of(JACOBI_REFRESH) {
            let q = Matrix6::from_columns(&self.v).qr().q();
            self.v = std::array::from_fn(|i| q.column(i).into_owned());
        }
        let mut w: [Vector6<f64>; 6] = std::array::from_fn(|i| j * self.v[i]);
        let mut norm2: [f64; 6] = std::array::from_fn(|i| w[i].norm_squared());
        for _ in 0..JACOBI_MAX_SWEEPS {
            if !self.sweep(&mut w, &mut norm2) {
                return Vector6::from_fn(|i, _| w[i].norm());
            }
        }
        self.v = identity_columns();
        singular_values(j)
    }

    /// One cyclic sweep over the column pairs; whether any pair needed a rotation.
    fn sweep(&mut self, w: &mut [Vector6<f64>; 6], norm2: &mut [f64; 6]) -> bool {
        let mut rotated = false;
        for p in 0..5 {
            for q in p + 1..6 {
                let (alpha, beta) = (norm2[p], norm2[q]);
                let gamma = w[p].dot(&w[q]);
                if gamma.abs() <= JACOBI_TOL * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                // The rotation that zeroes wₚ·w_q: t = tan θ, the smaller root of t² + 2ζt − 1 = 0.
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                let (wp, wq) = (w[p], w[q]);
                w[p] = wp * c - wq * s;
                w[q] = wp * s + wq * c;
                let (vp, vq) = (self.v[p], self.v[q]);
                self.v[p] = vp * c - vq * s;
                self.v[q] = vp * s + vq * c;
                norm2[p] = alpha - t * gamma;
                norm2[q] = beta + t * gamma;
            }
        }
        rotated
    }
}
