//! Pose-error metrics and manipulability measures.

use crate::lu::Lu6;
use crate::{Jacobian, Joints, Pose, Robot, UrGeometry};
use nalgebra::{Matrix3, SVD, SymmetricEigen, Vector3, Vector6};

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
        Self::from_extremes(sv.min(), sv.max(), j.determinant().abs())
    }

    /// The measures from σ_min, σ_max and |det|.
    fn from_extremes(sigma_min: f64, sigma_max: f64, det: f64) -> Self {
        let inverse_condition = if sigma_max > 0.0 {
            sigma_min / sigma_max
        } else {
            0.0
        };
        Self {
            sigma_min,
            inverse_condition,
            det,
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
/// σ_max² and σ_min² are the extreme eigenvalues of M = JᵀJ. The tracker keeps unit estimates
/// v_max and v_min of their eigenvectors from the previous call and refines them on the new J:
///
/// - power iteration for σ_max: u = J v, z = Jᵀu = M v, v ← z/‖z‖, with the estimate
///   σ_max = ‖z‖/‖u‖ (the square root of vᵀM²v / vᵀMv);
/// - inverse iteration for σ_min, with the LU factors of J: y = J⁻ᵀv, x = J⁻¹y = M⁻¹v,
///   v ← x/‖x‖, with the estimate σ_min = ‖y‖/‖x‖ (the square root of the Rayleigh quotient
///   xᵀMx / xᵀx).
///
/// Each iterates until an iteration turns v by at most [`TRACK_TURN_TOL`] (1 − |v·v'|) or
/// changes the estimate by at most [`TRACK_ESTIMATE_TOL`] relative; from the previous call's
/// vectors that takes two to four iterations, and the estimates agree with the SVD to about
/// 1e-8 relative (the tests' bound is 1e-7). Inverse iteration gains a factor (σ_min/σ₂)² per
/// iteration, so σ_min converges fastest near a singularity. The determinant is the LU one.
/// The first call, a non-finite or singular J, and an iteration that does not settle within
/// [`TRACK_MAX_ITERATIONS`] (the previous vectors do not fit this J, e.g. after a jump) use
/// the SVD instead ([`Manipulability::of`]) and restart the estimates from its singular
/// vectors.
#[derive(Debug, Clone)]
pub struct ManipulabilityTracker {
    largest: Vector6<f64>,
    smallest: Vector6<f64>,
    warm: bool,
}

/// An iteration has settled when it turns its unit vector v to v' by 1 − |v·v'| ≤ this.
pub const TRACK_TURN_TOL: f64 = 1e-10;

/// Or when its estimate changed by at most this, relative, from the previous iteration's.
pub const TRACK_ESTIMATE_TOL: f64 = 1e-9;

/// Iterations before the tracker gives up and takes the SVD.
pub const TRACK_MAX_ITERATIONS: usize = 8;

/// Whether the iteration from `v` to `next`, with `estimate` after the previous iteration's
/// `previous`, has settled.
fn settled(v: &Vector6<f64>, next: &Vector6<f64>, estimate: f64, previous: f64) -> bool {
    1.0 - v.dot(next).abs() <= TRACK_TURN_TOL
        || (estimate - previous).abs() <= TRACK_ESTIMATE_TOL * estimate
}

impl Default for ManipulabilityTracker {
    fn default() -> Self {
        Self {
            largest: Vector6::zeros(),
            smallest: Vector6::zeros(),
            warm: false,
        }
    }
}

impl ManipulabilityTracker {
    /// A tracker with no history.
    pub fn new() -> Self {
        Self::default()
    }

    /// The three measures of `j`, whose LU factors are `lu` ([`Lu6::new`]).
    pub fn measure(&mut self, j: &Jacobian, lu: &Lu6) -> Manipulability {
        let det = lu.determinant().abs();
        if self.warm && j.iter().all(|x| x.is_finite()) {
            let largest = self.refine_largest(j);
            let smallest = self.refine_smallest(lu);
            if let (Some(sigma_max), Some(sigma_min)) = (largest, smallest) {
                return Manipulability::from_extremes(sigma_min, sigma_max, det);
            }
        }
        self.seed(j, det)
    }

    /// The measures from the SVD, which also restarts both eigenvector estimates.
    fn seed(&mut self, j: &Jacobian, det: f64) -> Manipulability {
        SEEDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.warm = false;
        let svd = match SVD::try_new_unordered(*j, false, true, f64::EPSILON, SVD_MAX_ITERATIONS) {
            Some(svd) => svd,
            None => return Manipulability::of(j),
        };
        let (Some(v_t), sv) = (svd.v_t, svd.singular_values) else {
            return Manipulability::of(j);
        };
        let (min, max) = (sv.imin(), sv.imax());
        self.largest = v_t.row(max).transpose();
        self.smallest = v_t.row(min).transpose();
        self.warm = true;
        Manipulability::from_extremes(sv[min], sv[max], det)
    }

    /// σ_max by power iteration from the previous v_max; `None` if it does not settle.
    fn refine_largest(&mut self, j: &Jacobian) -> Option<f64> {
        let (v, sigma) = iterate(self.largest, |v| {
            let u = j * v;
            let z = j.tr_mul(&u);
            let u_norm = u.norm();
            (u_norm > 0.0).then(|| (z, z.norm() / u_norm))
        })?;
        self.largest = v;
        Some(sigma)
    }

    /// σ_min by inverse iteration from the previous v_min; `None` if J is singular or it does
    /// not settle.
    fn refine_smallest(&mut self, lu: &Lu6) -> Option<f64> {
        let (v, sigma) = iterate(self.smallest, |v| {
            let y = lu.solve_transpose(v)?;
            let x = lu.solve(&y)?;
            Some((x, y.norm() / x.norm()))
        })?;
        self.smallest = v;
        Some(sigma)
    }
}

/// Repeats `step`, which maps a unit vector v to a vector w along the improved eigenvector
/// estimate and the singular value estimate, from `v` until it has [`settled`]; the final
/// unit vector and estimate, or `None` if a step fails or it does not settle within
/// [`TRACK_MAX_ITERATIONS`].
fn iterate(
    mut v: Vector6<f64>,
    step: impl Fn(&Vector6<f64>) -> Option<(Vector6<f64>, f64)>,
) -> Option<(Vector6<f64>, f64)> {
    let mut previous = f64::NAN;
    for _ in 0..TRACK_MAX_ITERATIONS {
        let (w, estimate) = step(&v)?;
        let norm = w.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        let next = w / norm;
        let done = settled(&v, &next, estimate, previous);
        (v, previous) = (next, estimate);
        if done {
            return Some((v, estimate));
        }
    }
    None
}

#[allow(missing_docs)]
pub static SEEDS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
