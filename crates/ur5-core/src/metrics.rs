//! Pose-error metrics and manipulability measures.

use crate::jacobian::FactoredJacobian;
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
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
/// σ_max² is the largest eigenvalue of M = J_bᵀJ_b and 1/σ_min² the largest of M⁻¹ (applied by
/// the solves with J_b, [`FactoredJacobian::gram_solve`]). Each is found by the Lanczos method
/// from the previous call's eigenvector estimate v, or from its extrapolation along the last
/// two calls' estimates while that predicts better: the Krylov basis q₁ = v, q₂ ∝ Mq₁, …
/// orthonormalised in full, the tridiagonal Tₖ = QₖᵀMQₖ, and its
/// largest eigenpair (θ, y), whose Ritz vector Qₖy is the next call's v. The residual
/// ‖M Qₖy − θ Qₖy‖ = βₖ|yₖ| bounds the error of θ by ‖r‖²/gap (gap: the distance to the next
/// eigenvalue); the iteration stops once ‖r‖ ≤ [`LANCZOS_RESIDUAL_TOL`]·θ, after one or two
/// products from the previous call's vector, at the latest after six, when Q spans the space and
/// θ is exact. The estimates agree with the SVD to about 1e-10 relative (the tests' bound is
/// 1e-9). The determinant is the factored one ([`FactoredJacobian::abs_determinant`]).
/// The first call, a singular or non-finite J, or a failed iteration use the SVD instead
/// ([`Manipulability::of`]) and restart the estimates from its singular vectors.
#[derive(Debug, Clone, Default)]
pub struct ManipulabilityTracker {
    largest: Track,
    smallest: Track,
    warm: bool,
}

/// An eigenvector followed from call to call: the last two estimates, and whether the next call
/// starts from their linear extrapolation 2v − v₋₁ (normalised) rather than from v. Along a
/// smooth path the extrapolation is a step closer; it is kept while it predicts the vector found
/// better than v did (a zigzag path, as transpose-Jacobian control can take, turns it off).
#[derive(Debug, Clone, Copy, Default)]
struct Track {
    v: Vector6<f64>,
    previous: Vector6<f64>,
    extrapolate: bool,
}

impl Track {
    /// A track restarted at `v`.
    fn seed(v: Vector6<f64>) -> Self {
        Self {
            v,
            previous: v,
            extrapolate: false,
        }
    }

    /// The extrapolation 2v − v₋₁, normalised.
    #[inline(always)]
    fn predicted(&self) -> Vector6<f64> {
        unit(self.v * 2.0 - self.previous)
    }

    /// Where the next iteration starts, given the [`predicted`](Self::predicted) vector.
    #[inline(always)]
    fn start(&self, predicted: &Vector6<f64>) -> Vector6<f64> {
        if self.extrapolate { *predicted } else { self.v }
    }

    /// Moves on to `found`, judging the prediction against it.
    #[inline(always)]
    fn advance(&mut self, predicted: &Vector6<f64>, found: Vector6<f64>) {
        self.extrapolate = found.dot(predicted).abs() > found.dot(&self.v).abs();
        self.previous = self.v;
        self.v = found;
    }
}

/// The Lanczos iteration stops when its residual is at most this times the estimate.
pub const LANCZOS_RESIDUAL_TOL: f64 = 1e-5;

impl ManipulabilityTracker {
    /// A tracker with no history.
    pub fn new() -> Self {
        Self::default()
    }

    /// The three measures of `j`.
    pub fn measure(&mut self, j: &FactoredJacobian) -> Manipulability {
        let det = j.abs_determinant();
        if self.warm
            && det > 0.0
            && det.is_finite()
            && let Some(m) = self.track(j, det)
        {
            return m;
        }
        self.seed(j, det)
    }

    /// The measures from the tracked vectors, which move on to the new estimates; `None` if the
    /// iteration fails.
    fn track(&mut self, j: &FactoredJacobian, det: f64) -> Option<Manipulability> {
        let predicted = (self.largest.predicted(), self.smallest.predicted());
        let starts = (
            self.largest.start(&predicted.0),
            self.smallest.start(&predicted.1),
        );
        let ((max, v_max), (inv_min, v_min)) = extremes(j, &starts.0, &starts.1)?;
        self.largest.advance(&predicted.0, v_max);
        self.smallest.advance(&predicted.1, v_min);
        Some(Manipulability::from_extremes(
            1.0 / inv_min.sqrt(),
            max.sqrt(),
            det,
        ))
    }

    /// The measures from the SVD, which also restarts both eigenvector estimates.
    fn seed(&mut self, j: &FactoredJacobian, det: f64) -> Manipulability {
        self.warm = false;
        let w = j.working_matrix();
        let svd = match SVD::try_new_unordered(w, false, true, f64::EPSILON, SVD_MAX_ITERATIONS) {
            Some(svd) => svd,
            None => return Manipulability::of(&w),
        };
        let (Some(v_t), sv) = (svd.v_t, svd.singular_values) else {
            return Manipulability::of(&w);
        };
        let (min, max) = (sv.imin(), sv.imax());
        self.largest = Track::seed(v_t.row(max).transpose());
        self.smallest = Track::seed(v_t.row(min).transpose());
        self.warm = true;
        Manipulability::from_extremes(sv[min], sv[max], det)
    }
}

/// The largest eigenpairs of M = JᵀJ and of M⁻¹ by [`Lanczos`] from the unit vectors `largest`
/// and `smallest`, each step taken for both side by side (the two are independent, so the
/// processor overlaps their dependency chains); `None` if either fails.
fn extremes(
    j: &FactoredJacobian,
    largest: &Vector6<f64>,
    smallest: &Vector6<f64>,
) -> Option<(Eigenpair, Eigenpair)> {
    let mul = |v: &Vector6<f64>| Some(j.gram_mul(v));
    let solve = |v: &Vector6<f64>| j.gram_solve(v);
    let (mut max, mut inv_min) = (
        Lanczos::start(largest, j.gram_mul(largest))?,
        Lanczos::start(smallest, j.gram_solve(smallest)?)?,
    );
    if let Lanczos::Going(first) = &max {
        max = first.second(j.gram_mul(&first.q1))?;
    }
    if let Lanczos::Going(first) = &inv_min {
        inv_min = first.second(j.gram_solve(&first.q1)?)?;
    }
    Some((max.finish(mul)?, inv_min.finish(solve)?))
}

/// An eigenvalue estimate and its unit eigenvector.
type Eigenpair = (f64, Vector6<f64>);

/// The Lanczos method for the largest eigenvalue of a symmetric positive definite operator M and
/// a unit eigenvector (see [`ManipulabilityTracker`]), from a unit vector q₀: its first two
/// steps are written out (most calls end there), then a general loop.
enum Lanczos {
    /// The estimate θ and its Ritz vector.
    Done(f64, Vector6<f64>),
    /// One step taken without reaching the tolerance.
    Going(FirstStep),
    /// Two steps taken: the state the general loop goes on from.
    Later(Later),
}

/// The Lanczos state after one step: q₀, q₁, α₀ and β₀.
struct FirstStep {
    q0: Vector6<f64>,
    q1: Vector6<f64>,
    a0: f64,
    b0: f64,
}

/// The Lanczos state after two steps: q₀, q₁, q₂, α₀, α₁, β₀, β₁, and the last Ritz value plus
/// its residual, where the next one is looked for.
struct Later {
    q: [Vector6<f64>; 3],
    alpha: [f64; 2],
    beta: [f64; 2],
    above: f64,
}

impl Lanczos {
    /// The first step from q₀ with w = Mq₀: the Rayleigh quotient α₀ = q₀·w, done when the
    /// residual β₀ = ‖w − α₀q₀‖ is at most [`LANCZOS_RESIDUAL_TOL`]·α₀; `None` if not finite.
    #[inline(always)]
    fn start(q0: &Vector6<f64>, mut w: Vector6<f64>) -> Option<Self> {
        let a0 = q0.dot(&w);
        w -= q0 * a0;
        let b0 = w.norm();
        if !(a0.is_finite() && b0.is_finite()) {
            return None;
        }
        if b0 <= LANCZOS_RESIDUAL_TOL * a0 {
            return Some(Self::Done(a0, *q0));
        }
        Some(Self::Going(FirstStep {
            q0: *q0,
            q1: w * b0.recip(),
            a0,
            b0,
        }))
    }

    /// The estimate, taking the remaining steps with `op` (M applied to a vector) if needed.
    fn finish(self, op: impl Fn(&Vector6<f64>) -> Option<Vector6<f64>>) -> Option<Eigenpair> {
        match self {
            Self::Done(theta, v) => Some((theta, v)),
            Self::Going(first) => first.second(op(&first.q1)?)?.finish(op),
            Self::Later(later) => later.finish(op),
        }
    }
}

impl FirstStep {
    /// The second step with w = Mq₁: the 2×2 tridiagonal's largest eigenpair, done when its
    /// residual β₁|y₁| is within the tolerance; `None` if not finite.
    #[inline(always)]
    fn second(&self, mut w: Vector6<f64>) -> Option<Lanczos> {
        let Self { q0, q1, a0, b0 } = *self;
        let a1 = q1.dot(&w);
        w -= q1 * a1;
        w -= q0 * q0.dot(&w);
        let b1 = w.norm();
        let (theta, y) = largest_tridiagonal(&[a0, a1], &[b0], f64::INFINITY);
        let residual = b1 * y[1].abs();
        if !(theta.is_finite() && residual.is_finite()) {
            return None;
        }
        if residual <= LANCZOS_RESIDUAL_TOL * theta {
            return Some(Lanczos::Done(theta, unit(q0 * y[0] + q1 * y[1])));
        }
        Some(Lanczos::Later(Later {
            q: [q0, q1, w * b1.recip()],
            alpha: [a0, a1],
            beta: [b0, b1],
            above: theta + residual,
        }))
    }
}

impl Later {
    /// Steps k = 2 … 5 until the residual is within the tolerance (at k = 5 the basis spans the
    /// space); `None` if `op` fails or a value is not finite.
    fn finish(self, op: impl Fn(&Vector6<f64>) -> Option<Vector6<f64>>) -> Option<Eigenpair> {
        let [q0, q1, q2] = self.q;
        let mut basis = [q0, q1, q2, q0, q0, q0];
        let mut alpha = [self.alpha[0], self.alpha[1], 0.0, 0.0, 0.0, 0.0];
        let mut beta = [self.beta[0], self.beta[1], 0.0, 0.0, 0.0, 0.0];
        let mut above = self.above;
        for k in 2..6 {
            let mut w = op(&basis[k])?;
            alpha[k] = basis[k].dot(&w);
            for q in &basis[..=k] {
                w -= q * q.dot(&w);
            }
            beta[k] = w.norm();
            let (theta, y) = largest_tridiagonal(&alpha[..=k], &beta[..k], above);
            let residual = beta[k] * y[k].abs();
            if !(theta.is_finite() && residual.is_finite()) {
                return None;
            }
            if residual <= LANCZOS_RESIDUAL_TOL * theta || k == 5 {
                // Oriented along q₀, as the first two steps' vectors are, for the next start.
                let sign = if y[0] < 0.0 { -1.0 } else { 1.0 };
                let ritz = (1..=k).fold(basis[0] * y[0], |acc, i| acc + basis[i] * y[i]);
                return Some((theta, unit(ritz) * sign));
            }
            above = theta + residual;
            basis[k + 1] = w * beta[k].recip();
        }
        None
    }
}

/// v/‖v‖, by one division and six products.
#[inline(always)]
fn unit(v: Vector6<f64>) -> Vector6<f64> {
    v * v.norm().recip()
}

/// The largest eigenvalue θ of the symmetric tridiagonal matrix with diagonal `alpha` and
/// off-diagonal `beta` (n = 1…6), and a unit eigenvector (its first n entries); `above` is a
/// guess at a bound above θ (infinite for none).
///
/// n = 1 is α₀; n = 2 the closed form θ = (α₀ + α₁)/2 + √(d² + β₀²), d = (α₀ − α₁)/2, with the
/// eigenvector (θ − α₁, β₀) or (β₀, θ − α₀), whichever has no cancellation. Larger n take
/// Newton's method on p(x) = det(xI − T), with p and p′ from the three-term recurrence
/// pᵢ = (x − αᵢ₋₁)pᵢ₋₁ − βᵢ₋₂²pᵢ₋₂, from `above` if every pᵢ is positive there (Sturm: then
/// x is above every eigenvalue), else from the Gershgorin bound; from above the largest root,
/// Newton falls monotonically onto it. The eigenvector comes from the rows of (T − θ)y = 0
/// taken from the bottom up, yₙ₋₁ = 1.
fn largest_tridiagonal(alpha: &[f64], beta: &[f64], above: f64) -> (f64, [f64; 6]) {
    let n = alpha.len();
    let mut y = [0.0; 6];
    match n {
        1 => {
            y[0] = 1.0;
            return (alpha[0], y);
        }
        2 => {
            let d = 0.5 * (alpha[0] - alpha[1]);
            let h = (d * d + beta[0] * beta[0]).sqrt();
            let theta = 0.5 * (alpha[0] + alpha[1]) + h;
            let (a, b) = if d >= 0.0 {
                (d + h, beta[0])
            } else {
                (beta[0], h - d)
            };
            let norm = (a * a + b * b).sqrt();
            (y[0], y[1]) = (a / norm, b / norm);
            return (theta, y);
        }
        _ => {}
    }
    // p(x) and p′(x), and whether every pᵢ(x) > 0.
    let characteristic = |x: f64| {
        let (mut p, mut p_prev, mut dp, mut dp_prev) = (x - alpha[0], 1.0, 1.0, 0.0);
        let mut positive = p > 0.0;
        for i in 1..n {
            let b2 = beta[i - 1] * beta[i - 1];
            let next = (x - alpha[i]) * p - b2 * p_prev;
            let dnext = p + (x - alpha[i]) * dp - b2 * dp_prev;
            (p_prev, p, dp_prev, dp) = (p, next, dp, dnext);
            positive &= p > 0.0;
        }
        (p, dp, positive)
    };
    let gershgorin = || {
        let off = |i: usize| if i < n - 1 { beta[i].abs() } else { 0.0 };
        (0..n)
            .map(|i| alpha[i] + off(i) + if i > 0 { off(i - 1) } else { 0.0 })
            .fold(f64::MIN, f64::max)
    };
    let mut x = above;
    let (mut p, mut dp, positive) = characteristic(x);
    if !(positive && x.is_finite()) {
        x = gershgorin();
        (p, dp, _) = characteristic(x);
    }
    for _ in 0..100 {
        let step = p / dp;
        if step.is_nan() || step <= 2.0 * f64::EPSILON * x.abs() {
            break;
        }
        x -= step;
        (p, dp, _) = characteristic(x);
    }
    y[n - 1] = 1.0;
    y[n - 2] = (x - alpha[n - 1]) / beta[n - 2];
    for i in (1..n - 1).rev() {
        y[i - 1] = ((x - alpha[i]) * y[i] - beta[i] * y[i + 1]) / beta[i - 1];
    }
    let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
    y.iter_mut().for_each(|v| *v /= norm);
    (x, y)
}
