//! Rigid motions: hat/vee, the exponential and logarithm on SO(3) and SE(3), and the adjoint.
//!
//! Formulas follow Murray, Li & Sastry, *A Mathematical Introduction to Robotic Manipulation*
//! (1994), ch. 2. Twists are ordered **linear first**, ξ = (v, ω). Where a formula divides by a
//! small angle the code switches to its Taylor series (below [`SERIES_ANGLE`] for the
//! exponentials, [`LOG_SERIES_SINE`] for the logarithm); the logarithm has its own branch near
//! θ = π, where the skew part of R vanishes and the axis comes from R + Rᵀ.

use nalgebra::{Matrix3, Matrix4, Matrix6, Rotation3, SMatrix, SVD, Vector3, Vector6};

use crate::{Error, Pose, Result};

/// Below this rotation angle (rad) the exp/log coefficients use their Taylor series.
///
/// The series are kept to θ⁴, so their truncation error is below θ⁶ ≈ 1e-18 here.
pub const SERIES_ANGLE: f64 = 1e-3;

/// Below this sine of the rotation angle (with cos θ > 0, so θ < 0.01) the logarithm takes
/// θ/sin θ = asin(s)/s and V⁻¹'s coefficient from their series (see [`Twist::log`]): a control
/// tick's error rotation, without an arctangent or a division.
pub const LOG_SERIES_SINE: f64 = 1e-2;

/// asin(s)/s = Σ (2n)! / (4ⁿ (n!)² (2n + 1)) s²ⁿ, kept to s¹⁰: for s < [`LOG_SERIES_SINE`] the
/// next term, 231/13312 s¹², is below 2e-26.
fn asin_over(s: f64) -> f64 {
    let s2 = s * s;
    1.0 + s2
        * (1.0 / 6.0
            + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0 + s2 * (35.0 / 1152.0 + s2 * (63.0 / 2816.0)))))
}

/// Largest ‖RᵀR − I‖ (Frobenius) accepted from a caller; within it a rotation is projected
/// onto SO(3), beyond it the pose is refused with [`Error::NotRotation`].
pub const ORTHONORMAL_TOL: f64 = 1e-6;

/// Largest deviation of a homogeneous matrix's last row from `[0, 0, 0, 1]` that is accepted.
pub const HOMOGENEOUS_TOL: f64 = 1e-9;

/// A twist ξ = (v, ω): linear velocity first, then angular (Murray, Li & Sastry order).
///
/// As a 6-vector (see [`Twist::to_vector`]) the linear part is in entries 0..3.
/// Modern Robotics orders (ω, v): swap the halves when comparing with it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Twist {
    /// Linear part v.
    pub v: Vector3<f64>,
    /// Angular part ω.
    pub w: Vector3<f64>,
}

impl Twist {
    /// The twist (v, ω).
    pub const fn new(v: Vector3<f64>, w: Vector3<f64>) -> Self {
        Self { v, w }
    }

    /// The twist of a revolute joint with unit axis `w` through the point `point`:
    /// ξ = (−ω × q, ω).
    pub fn revolute(w: Vector3<f64>, point: Vector3<f64>) -> Self {
        Self::new(-w.cross(&point), w)
    }

    /// The 6-vector (v, ω).
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.v.x, self.v.y, self.v.z, self.w.x, self.w.y, self.w.z)
    }

    /// The twist of a 6-vector (v, ω).
    pub fn from_vector(x: &Vector6<f64>) -> Self {
        Self::new(
            x.fixed_rows::<3>(0).into_owned(),
            x.fixed_rows::<3>(3).into_owned(),
        )
    }

    /// ξ̂ ∈ se(3): the 4×4 matrix [[ω̂, v], [0, 0]].
    pub fn hat(&self) -> Matrix4<f64> {
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&hat(&self.w));
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.v);
        m
    }

    /// The twist of a 4×4 matrix in se(3), (ξ̂)^∨. The bottom row and the symmetric part of the
    /// upper-left block are ignored.
    pub fn vee(m: &Matrix4<f64>) -> Self {
        let w = vee(&m.fixed_view::<3, 3>(0, 0).into_owned());
        Self::new(m.fixed_view::<3, 1>(0, 3).into_owned(), w)
    }

    /// The rigid motion e^ξ̂ (Murray, Li & Sastry eq. 2.36 with θ = ‖ω‖):
    /// R = e^ω̂, p = V v with V = I + (1 − cos θ)/θ² ω̂ + (θ − sin θ)/θ³ ω̂².
    pub fn exp(&self) -> Pose {
        let theta2 = self.w.norm_squared();
        let theta = theta2.sqrt();
        let (a, b, c) = exp_coefficients(theta, theta2);
        let w_hat = hat(&self.w);
        let w_hat2 = w_hat * w_hat;
        let rotation = Matrix3::identity() + w_hat * a + w_hat2 * b;
        let v_matrix = Matrix3::identity() + w_hat * b + w_hat2 * c;
        Pose::from_parts(
            (v_matrix * self.v).into(),
            Rotation3::from_matrix_unchecked(rotation),
        )
    }

    /// The logarithm of a rigid motion, the twist ξ with e^ξ̂ = g and ‖ω‖ ∈ [0, π]:
    /// ω = log R (see [`log_so3`]), v = V⁻¹ p with
    /// V⁻¹ = I − ω̂/2 + (1 − θ sin θ / (2(1 − cos θ)))/θ² ω̂².
    ///
    /// θ sin θ / (2(1 − cos θ)) = (θ/2) cot(θ/2) is θ(1 + cos θ)/(2 sin θ) from the rotation's own
    /// sine and cosine up to θ = π/2, and from sin(θ/2), cos(θ/2) beyond, where 1 + cos θ cancels.
    pub fn log(g: &Pose) -> Self {
        let (w, theta, sin, cos) = log_so3_sin_cos(&g.rotation);
        let theta2 = theta * theta;
        let k = if theta < LOG_SERIES_SINE {
            v_inverse_series(theta2)
        } else if cos >= 0.0 {
            (1.0 - 0.5 * theta * (1.0 + cos) / sin) / theta2
        } else {
            // θ sin θ / (2(1 − cos θ)) = (θ/2) cot(θ/2), free of the cancellation in 1 − cos θ.
            let (s, c) = libm::sincos(0.5 * theta);
            (1.0 - 0.5 * theta * c / s) / theta2
        };
        // V⁻¹p = (I − ω̂/2 + k ω̂²) p, with ω̂p = ω × p.
        let p = &g.translation.vector;
        let wp = w.cross(p);
        Self::new(p - wp * 0.5 + w.cross(&wp) * k, w)
    }

    /// The twist scaled by `s`.
    pub fn scale(&self, s: f64) -> Self {
        Self::new(self.v * s, self.w * s)
    }
}

/// The coefficient of ω̂² in V⁻¹, (1 − (θ/2) cot(θ/2))/θ² = 1/12 + θ²/720 + θ⁴/30240 +
/// θ⁶/1209600 + θ⁸/47900160 + …, kept to θ⁸: for θ < [`LOG_SERIES_SINE`] the next term is
/// below 1e-29.
fn v_inverse_series(theta2: f64) -> f64 {
    1.0 / 12.0
        + theta2
            * (1.0 / 720.0
                + theta2 * (1.0 / 30240.0 + theta2 * (1.0 / 1209600.0 + theta2 / 47900160.0)))
}

/// Coefficients (sin θ/θ, (1 − cos θ)/θ², (θ − sin θ)/θ³) of the exponential maps, with their
/// series below [`SERIES_ANGLE`].
fn exp_coefficients(theta: f64, theta2: f64) -> (f64, f64, f64) {
    if theta < SERIES_ANGLE {
        (
            1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0,
            0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0,
            1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0,
        )
    } else {
        let s = theta.sin();
        // 1 − cos θ = 2 sin²(θ/2) avoids the cancellation of 1 − cos θ for small θ.
        let half = (0.5 * theta).sin();
        (
            s / theta,
            2.0 * half * half / theta2,
            (theta - s) / (theta2 * theta),
        )
    }
}

/// ω̂ ∈ so(3): the skew matrix with ω̂ x = ω × x.
pub fn hat(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

/// (ω̂)^∨: the vector of the skew part of a 3×3 matrix, ((m₃₂ − m₂₃)/2, (m₁₃ − m₃₁)/2, (m₂₁ − m₁₂)/2).
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// Rodrigues' formula e^ω̂ = I + sin θ/θ ω̂ + (1 − cos θ)/θ² ω̂² with θ = ‖ω‖ (Murray, Li & Sastry
/// eq. 2.14).
pub fn exp_so3(w: &Vector3<f64>) -> Rotation3<f64> {
    let theta2 = w.norm_squared();
    let (a, b, _) = exp_coefficients(theta2.sqrt(), theta2);
    let w_hat = hat(w);
    Rotation3::from_matrix_unchecked(Matrix3::identity() + w_hat * a + w_hat * w_hat * b)
}

/// The logarithm of a rotation: ω = θ·n with θ ∈ [0, π] and e^ω̂ = R.
///
/// θ = atan2(‖(R − Rᵀ)^∨‖, (tr R − 1)/2). For θ ≤ π/2 the axis comes from the skew part,
/// ω = θ/sin θ · (R − Rᵀ)^∨/2 (series below [`SERIES_ANGLE`]); beyond, from the symmetric part
/// (R + Rᵀ)/2 = cos θ I + (1 − cos θ) n nᵀ, whose largest column gives n to full precision up
/// to θ = π, its sign taken from the skew part.
pub fn log_so3(r: &Rotation3<f64>) -> Vector3<f64> {
    log_so3_sin_cos(r).0
}

/// [`log_so3`] with the angle θ it found, sin θ and cos θ.
fn log_so3_sin_cos(r: &Rotation3<f64>) -> (Vector3<f64>, f64, f64, f64) {
    let m = r.matrix();
    let skew = vee(m);
    let s = skew.norm();
    let c = 0.5 * (m.trace() - 1.0);
    if c >= 0.0 && s < LOG_SERIES_SINE {
        let k = asin_over(s);
        return (skew * k, s * k, s, c);
    }
    let [theta] = crate::trig::atan2(&[s], &[c]);
    if c >= 0.0 {
        return (skew * (theta / s), theta, s, c);
    }
    let sym = (m + m.transpose()) * 0.5;
    let one_minus_c = 1.0 - c;
    let (i, _) = (0..3)
        .map(|i| (i, sym[(i, i)]))
        .fold(
            (0, f64::NEG_INFINITY),
            |best, x| if x.1 > best.1 { x } else { best },
        );
    // Column i of n nᵀ is n_i n; its i-th entry n_i² fixes the scale.
    let mut col: Vector3<f64> = sym.column(i).into_owned();
    col[i] -= c;
    let mut n = col / (col[i] * one_minus_c).sqrt();
    if n.dot(&skew) < 0.0 {
        n = -n;
    }
    (n * theta, theta, s, c)
}

/// A pose as Universal Robots' controller writes it, `p[x, y, z, rx, ry, rz]`: the position in
/// metres and the rotation vector (axis times angle, radians) of the orientation, g = (e^r̂, p).
///
/// ```
/// use ur5_core::se3::{from_ur_pose, to_ur_pose};
///
/// let pose = from_ur_pose(&[0.3, -0.45, 0.2, 0.0, std::f64::consts::PI, 0.0]);
/// assert!((pose.rotation.matrix()[(2, 2)] + 1.0).abs() < 1e-15); // tool z down
/// let back = to_ur_pose(&pose);
/// assert!((back[4] - std::f64::consts::PI).abs() < 1e-15);
/// ```
pub fn from_ur_pose(p: &[f64; 6]) -> Pose {
    Pose::from_parts(
        Vector3::new(p[0], p[1], p[2]).into(),
        exp_so3(&Vector3::new(p[3], p[4], p[5])),
    )
}

/// `g` as the controller's `p[x, y, z, rx, ry, rz]` ([`from_ur_pose`]): the rotation vector of
/// [`log_so3`], its angle in [0, π].
pub fn to_ur_pose(g: &Pose) -> [f64; 6] {
    let p = g.translation.vector;
    let r = log_so3(&g.rotation);
    [p.x, p.y, p.z, r.x, r.y, r.z]
}

/// The adjoint Ad_g = [[R, p̂R], [0, R]] (Murray, Li & Sastry eq. 2.58, (v, ω) order):
/// maps twists in the frame of g to the frame g is expressed in.
pub fn adjoint(g: &Pose) -> Matrix6<f64> {
    let r = g.rotation.matrix();
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    m.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(hat(&g.translation.vector) * r));
    m
}

/// The inverse adjoint Ad_g⁻¹ = Ad_(g⁻¹) = [[Rᵀ, −Rᵀp̂], [0, Rᵀ]].
pub fn adjoint_inv(g: &Pose) -> Matrix6<f64> {
    let rt = g.rotation.matrix().transpose();
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
    m.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-rt * hat(&g.translation.vector)));
    m
}

/// A validated pose from a homogeneous 4×4 matrix.
///
/// Refuses non-finite entries, a last row other than `[0, 0, 0, 1]` (within
/// [`HOMOGENEOUS_TOL`]) and a rotation block farther than [`ORTHONORMAL_TOL`] from SO(3);
/// a rotation within that tolerance is projected onto SO(3) (the nearest rotation, U Vᵀ of
/// its SVD). `what` names the argument in the error.
pub fn pose_from_matrix(m: &Matrix4<f64>, what: &'static str) -> Result<Pose> {
    check_finite(m, what)?;
    let last = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
    let expected = [0.0, 0.0, 0.0, 1.0];
    if last
        .iter()
        .zip(expected)
        .any(|(a, b)| (a - b).abs() > HOMOGENEOUS_TOL)
    {
        return Err(Error::NotHomogeneous { what, row: last });
    }
    let rotation = rotation_from_matrix(&m.fixed_view::<3, 3>(0, 0).into_owned(), what)?;
    Ok(Pose::from_parts(
        m.fixed_view::<3, 1>(0, 3).into_owned().into(),
        rotation,
    ))
}

/// A validated rotation from a 3×3 matrix: finite, within [`ORTHONORMAL_TOL`] of SO(3), and
/// projected onto it (U Vᵀ of its SVD) unless already orthonormal to rounding.
pub fn rotation_from_matrix(r: &Matrix3<f64>, what: &'static str) -> Result<Rotation3<f64>> {
    let deviation = check_rotation(r, what)?;
    if deviation <= ROUNDING_TOL {
        return Ok(Rotation3::from_matrix_unchecked(*r));
    }
    let svd = SVD::new(*r, true, true);
    match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => Ok(Rotation3::from_matrix_unchecked(u * v_t)),
        _ => Err(Error::NotRotation {
            what,
            deviation,
            det: r.determinant(),
            tolerance: ORTHONORMAL_TOL,
        }),
    }
}

/// ‖RᵀR − I‖ below which a rotation counts as orthonormal to rounding and is not projected.
const ROUNDING_TOL: f64 = 1e-14;

/// Refuses the first non-finite entry of `m`, naming its row and column.
fn check_finite<const R: usize, const C: usize>(
    m: &SMatrix<f64, R, C>,
    what: &'static str,
) -> Result<()> {
    // Tested without branches first: finite is the common case.
    if m.iter().fold(true, |finite, x| finite & x.is_finite()) {
        return Ok(());
    }
    match m.iter().position(|x| !x.is_finite()) {
        // Entries are stored column by column.
        Some(i) => Err(Error::NonFinitePose {
            what,
            row: i % R,
            col: i / R,
            value: m[i],
        }),
        None => Ok(()),
    }
}

/// Checks that a 3×3 matrix is finite and within [`ORTHONORMAL_TOL`] of SO(3); returns its
/// deviation ‖RᵀR − I‖.
fn check_rotation(r: &Matrix3<f64>, what: &'static str) -> Result<f64> {
    check_finite(r, what)?;
    // (RᵀR − I)ᵢⱼ = cᵢ·cⱼ − δᵢⱼ for the columns cᵢ, and the Frobenius norm column by column:
    // the sums in nalgebra's order, so the value is that of
    // `(r.transpose() * r - Matrix3::identity()).norm()` to the bit.
    let gram = |i: usize, j: usize| {
        let d = (r[(0, i)] * r[(0, j)] + r[(1, i)] * r[(1, j)]) + r[(2, i)] * r[(2, j)];
        if i == j { d - 1.0 } else { d }
    };
    let column = |j: usize| {
        let (a, b, c) = (gram(0, j), gram(1, j), gram(2, j));
        (a * a + b * b) + c * c
    };
    let deviation = ((column(0) + column(1)) + column(2)).sqrt();
    let det = r.determinant();
    if deviation > ORTHONORMAL_TOL || det <= 0.0 {
        return Err(Error::NotRotation {
            what,
            deviation,
            det,
            tolerance: ORTHONORMAL_TOL,
        });
    }
    Ok(deviation)
}

/// A validated copy of a pose already built (a [`Pose`] can hold any matrix through
/// `from_matrix_unchecked`): finite, its rotation within [`ORTHONORMAL_TOL`] of SO(3) and
/// projected onto it unless orthonormal to rounding. `what` names the argument in the error.
pub fn validate_pose(g: &Pose, what: &'static str) -> Result<Pose> {
    let p = &g.translation.vector;
    if let Some(row) = (0..3).find(|&i| !p[i].is_finite()) {
        return Err(Error::NonFinitePose {
            what,
            row,
            col: 3,
            value: p[row],
        });
    }
    Ok(Pose::from_parts(
        g.translation,
        rotation_from_matrix(g.rotation.matrix(), what)?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The log's series and closed forms agree across their switch at sin θ = 0.01.
    #[test]
    fn log_series_meet_the_closed_forms() {
        for theta in [2e-3, 5e-3, 9.9e-3, 1e-2, 1.01e-2, 2e-2] {
            let (s, c) = libm::sincos(theta);
            let closed = libm::atan2(s, c) / s;
            assert!(
                (asin_over(s) / closed - 1.0).abs() <= 2.0 * f64::EPSILON,
                "{theta}"
            );
            let (sh, ch) = libm::sincos(0.5 * theta);
            let closed = (1.0 - 0.5 * theta * ch / sh) / (theta * theta);
            // The closed form loses about 12·ε/θ² relative to the cancellation in 1 − (θ/2)cot(θ/2)
            // (the series does not; at θ = 0.01 it matches a 40-digit evaluation to 1e-17).
            let tol = 64.0 * f64::EPSILON / (theta * theta);
            assert!(
                (v_inverse_series(theta * theta) / closed - 1.0).abs() <= tol,
                "{theta}"
            );
        }
        let w = Vector3::new(0.3, -0.5, 0.8).normalize();
        for theta in [9.99e-3, 1.001e-2] {
            let g = Twist::new(Vector3::new(0.1, 0.2, -0.3), w * theta).exp();
            let xi = Twist::log(&g);
            assert!((xi.w - w * theta).norm() <= 1e-17, "{theta}");
            assert!(
                (xi.v - Vector3::new(0.1, 0.2, -0.3)).norm() <= 1e-15,
                "{theta}"
            );
        }
    }

    #[test]
    fn hat_vee_round_trip() {
        let w = Vector3::new(0.3, -1.2, 2.5);
        assert_eq!(vee(&hat(&w)), w);
        assert_relative_eq!(
            hat(&w) * Vector3::new(1.0, 2.0, 3.0),
            w.cross(&Vector3::new(1.0, 2.0, 3.0))
        );
        let xi = Twist::new(Vector3::new(1.0, 2.0, 3.0), w);
        assert_eq!(Twist::vee(&xi.hat()), xi);
        assert_eq!(Twist::from_vector(&xi.to_vector()), xi);
    }

    #[test]
    fn exp_of_revolute_twist_rotates_about_its_axis() {
        // A quarter turn about z through (1, 0, 0) sends the origin to (1, -1, 0).
        let xi = Twist::revolute(Vector3::z(), Vector3::new(1.0, 0.0, 0.0));
        let g = xi.scale(std::f64::consts::FRAC_PI_2).exp();
        assert_relative_eq!(
            g.translation.vector,
            Vector3::new(1.0, -1.0, 0.0),
            epsilon = 1e-15
        );
    }

    #[test]
    fn adjoint_inverse_is_inverse() {
        let g = Twist::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(0.4, -0.5, 0.6)).exp();
        assert_relative_eq!(
            adjoint(&g) * adjoint_inv(&g),
            Matrix6::identity(),
            epsilon = 1e-14
        );
        assert_relative_eq!(adjoint(&g.inverse()), adjoint_inv(&g), epsilon = 1e-15);
    }

    #[test]
    fn pose_from_matrix_refuses_bad_input() {
        let mut m = Matrix4::identity();
        m[(1, 2)] = f64::NAN;
        assert!(matches!(
            pose_from_matrix(&m, "pose"),
            Err(Error::NonFinitePose { row: 1, col: 2, .. })
        ));
        let mut m = Matrix4::identity();
        m[(0, 0)] = 2.0;
        assert!(matches!(
            pose_from_matrix(&m, "pose"),
            Err(Error::NotRotation { .. })
        ));
        let mut m = Matrix4::identity();
        m[(2, 2)] = -1.0;
        m[(1, 1)] = -1.0;
        m[(0, 0)] = -1.0;
        assert!(matches!(
            pose_from_matrix(&m, "pose"),
            Err(Error::NotRotation { .. })
        ));
        let mut m = Matrix4::identity();
        m[(3, 0)] = 0.5;
        assert!(matches!(
            pose_from_matrix(&m, "pose"),
            Err(Error::NotHomogeneous { .. })
        ));
    }

    #[test]
    fn nearly_orthonormal_rotation_is_projected() {
        let mut m = exp_so3(&Vector3::new(0.2, 0.3, -0.1)).to_homogeneous();
        m[(0, 1)] += 1e-8;
        let g = pose_from_matrix(&m, "pose").unwrap();
        let r = g.rotation.matrix();
        assert_relative_eq!(r.transpose() * r, Matrix3::identity(), epsilon = 1e-14);
    }
}
