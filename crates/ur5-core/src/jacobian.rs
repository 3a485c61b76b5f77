//! The body Jacobian of one configuration, factored for the solves and products of a control
//! tick.
//!
//! For a UR arm the Jacobian is kept in frame 1's axes, J₁ = diag(R, R)·J_b with R the tool's
//! rotation in frame 1 (see [`crate::ur`]): column i is (ωᵢ × (p − oᵢ), ωᵢ) for joint axis ωᵢ
//! through oᵢ and the tool at p. Joints 2, 3 and 4 turn about z₁, so their columns have no
//! v_z, ω_x or ω_y; ordering the rows as (v_x, v_y, ω_z | v_z, ω_x, ω_y) and the joints as
//! (2, 3, 4 | 1, 5, 6) makes J₁ block upper triangular,
//!
//! ```text
//! J₁ = [X  Y]    X: the planar arm,  det X = ±a₂a₃ sin q₃
//!      [0  Z]    Z: joint 1 and the wrist
//! ```
//!
//! so that det J_b = ±det X · det Z, J₁⁻¹ = [X⁻¹  −X⁻¹YZ⁻¹; 0  Z⁻¹] takes two 3×3 inverses
//! (adjugate over determinant), and diag(R, R) is orthogonal: J_bᵀJ_b = J₁ᵀJ₁ (the same
//! singular values) and J_b x = b is J₁ x = diag(R, R) b. Other robots keep J_b with its LU
//! factors ([`Lu6`]).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::lu::Lu6;
use crate::{Jacobian, Joints};

/// The body Jacobian J_b at one configuration with the factors of its solves.
#[derive(Debug, Clone)]
pub struct FactoredJacobian {
    form: Form,
}

#[derive(Debug, Clone)]
#[expect(
    clippy::large_enum_variant,
    reason = "the UR form is the one every tick of a UR arm builds: it stays unboxed"
)]
enum Form {
    /// A UR arm: J₁'s blocks in frame 1's axes.
    Ur(Blocks),
    /// Any other chain: J_b and its LU factors (boxed, so that the UR form sets the size).
    General(Box<General>),
}

/// J_b and its LU factors.
#[derive(Debug, Clone)]
struct General {
    j: Jacobian,
    lu: Lu6,
}

/// The blocks of J₁ (see the module docs) and the tool's rotation R in frame 1.
#[derive(Debug, Clone, Copy)]
struct Blocks {
    r: Matrix3<f64>,
    x: Matrix3<f64>,
    y: Matrix3<f64>,
    z: Matrix3<f64>,
    /// X⁻¹ and Z⁻¹, zero when their determinant is.
    x_inv: Matrix3<f64>,
    z_inv: Matrix3<f64>,
    /// |det X · det Z| = |det J_b|.
    det: f64,
}

/// A 3×3 matrix's inverse as adjugate over determinant (rows c₁×c₂, c₂×c₀, c₀×c₁ for the
/// columns cᵢ, over det = c₀·(c₁×c₂)), and the determinant; the inverse is zero when the
/// determinant is zero or not finite.
#[inline(always)]
fn inverse3(m: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
    let (c0, c1, c2) = (m.column(0), m.column(1), m.column(2));
    let (r0, r1, r2) = (c1.cross(&c2), c2.cross(&c0), c0.cross(&c1));
    let det = c0.dot(&r0);
    if det == 0.0 || !det.is_finite() {
        return (Matrix3::zeros(), det);
    }
    let inv_det = 1.0 / det;
    (
        Matrix3::from_rows(&[r0.transpose(), r1.transpose(), r2.transpose()]) * inv_det,
        det,
    )
}

/// Joint-space vector (q₁…q₆) split into the blocks' column order: (q₂, q₃, q₄) and
/// (q₁, q₅, q₆).
#[inline(always)]
fn split_joints(q: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(q[1], q[2], q[3]),
        Vector3::new(q[0], q[4], q[5]),
    )
}

/// The inverse of [`split_joints`].
#[inline(always)]
fn join_joints(a: &Vector3<f64>, c: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(c[0], a[0], a[1], a[2], c[1], c[2])
}

impl Blocks {
    /// A body twist (v, ω) in frame 1's axes, split into the blocks' row order:
    /// (v_x, v_y, ω_z) and (v_z, ω_x, ω_y).
    #[inline(always)]
    fn split_twist(&self, b: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let v = self.r * b.fixed_rows::<3>(0);
        let w = self.r * b.fixed_rows::<3>(3);
        (Vector3::new(v.x, v.y, w.z), Vector3::new(v.z, w.x, w.y))
    }

    /// The inverse of [`split_twist`](Self::split_twist): back to the tool's axes.
    #[inline(always)]
    fn join_twist(&self, p: &Vector3<f64>, q: &Vector3<f64>) -> Vector6<f64> {
        let v = self.r.tr_mul(&Vector3::new(p[0], p[1], q[0]));
        let w = self.r.tr_mul(&Vector3::new(q[1], q[2], p[2]));
        Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
    }

    /// x with J₁ x = (p, q): x_C = Z⁻¹q, x_A = X⁻¹(p − Y x_C).
    #[inline(always)]
    fn solve(&self, p: &Vector3<f64>, q: &Vector3<f64>) -> Vector6<f64> {
        let c = self.z_inv * q;
        let a = self.x_inv * (p - self.y * c);
        join_joints(&a, &c)
    }

    /// y with J₁ᵀ y = v, as (y_P, y_Q): y_P = X⁻ᵀv_A, y_Q = Z⁻ᵀ(v_C − Yᵀy_P).
    #[inline(always)]
    fn solve_transpose(&self, v: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let (a, c) = split_joints(v);
        let p = self.x_inv.tr_mul(&a);
        let q = self.z_inv.tr_mul(&(c - self.y.tr_mul(&p)));
        (p, q)
    }

    /// J₁ x as (P, Q) rows: (X x_A + Y x_C, Z x_C).
    #[inline(always)]
    fn mul(&self, x: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let (a, c) = split_joints(x);
        (self.x * a + self.y * c, self.z * c)
    }

    /// J₁ᵀ (p, q) = (Xᵀp | Yᵀp + Zᵀq) in joint order.
    #[inline(always)]
    fn tr_mul(&self, p: &Vector3<f64>, q: &Vector3<f64>) -> Vector6<f64> {
        join_joints(&self.x.tr_mul(p), &(self.y.tr_mul(p) + self.z.tr_mul(q)))
    }
}

impl FactoredJacobian {
    /// From the columns of J₁ (twists (v, ω) in frame 1's axes, about the tool point) and the
    /// tool's rotation R in frame 1, for a UR arm: the columns of joints 2, 3 and 4 must have
    /// v_z = ω_x = ω_y = 0 (their axes are z₁).
    #[inline(always)]
    pub(crate) fn from_frame_one(columns: &[Vector6<f64>; 6], r: Matrix3<f64>) -> Self {
        // Rows (v_x, v_y, ω_z) and (v_z, ω_x, ω_y) of a column.
        let upper = |c: &Vector6<f64>| Vector3::new(c[0], c[1], c[5]);
        let lower = |c: &Vector6<f64>| Vector3::new(c[2], c[3], c[4]);
        let x =
            Matrix3::from_columns(&[upper(&columns[1]), upper(&columns[2]), upper(&columns[3])]);
        let y =
            Matrix3::from_columns(&[upper(&columns[0]), upper(&columns[4]), upper(&columns[5])]);
        let z =
            Matrix3::from_columns(&[lower(&columns[0]), lower(&columns[4]), lower(&columns[5])]);
        let (x_inv, det_x) = inverse3(&x);
        let (z_inv, det_z) = inverse3(&z);
        let det = (det_x * det_z).abs();
        Self {
            form: Form::Ur(Blocks {
                r,
                x,
                y,
                z,
                x_inv,
                z_inv,
                det: if det.is_finite() { det } else { f64::NAN },
            }),
        }
    }

    /// Any body Jacobian, factored by LU.
    pub fn general(j: &Jacobian) -> Self {
        Self {
            form: Form::General(Box::new(General {
                j: *j,
                lu: Lu6::new(j),
            })),
        }
    }

    /// J_b itself.
    pub fn body(&self) -> Jacobian {
        match &self.form {
            Form::Ur(b) => {
                let w = self.working_matrix();
                Jacobian::from_fn(|r, c| {
                    let (p, q) = (w.fixed_view::<3, 1>(0, c), w.fixed_view::<3, 1>(3, c));
                    b.join_twist(&p.into(), &q.into())[r]
                })
            }
            Form::General(g) => g.j,
        }
    }

    /// ‖J_b‖²_F, the sum of its squared entries (= Σσᵢ², and the same for J₁ = diag(R, R)·J_b,
    /// whose blocks hold every nonzero entry).
    pub fn frobenius_norm_squared(&self) -> f64 {
        match &self.form {
            Form::Ur(b) => b.x.norm_squared() + b.y.norm_squared() + b.z.norm_squared(),
            Form::General(g) => g.j.norm_squared(),
        }
    }

    /// |det J_b| (0 for a general J_b that LU finds singular or not finite).
    pub fn abs_determinant(&self) -> f64 {
        match &self.form {
            Form::Ur(b) => b.det,
            Form::General(g) => g.lu.determinant().abs(),
        }
    }

    /// Whether J_b is singular (its determinant zero or not a number): the solves are refused.
    fn singular(&self) -> bool {
        let det = self.abs_determinant();
        !(det > 0.0 && det.is_finite())
    }

    /// x with J_b x = b; `None` if J_b is singular.
    pub fn solve(&self, b: &Vector6<f64>) -> Option<Joints> {
        if self.singular() {
            return None;
        }
        match &self.form {
            Form::Ur(blocks) => {
                let (p, q) = blocks.split_twist(b);
                Some(blocks.solve(&p, &q))
            }
            Form::General(g) => g.lu.solve(b),
        }
    }

    /// J_b x, a body twist.
    pub fn mul(&self, x: &Joints) -> Vector6<f64> {
        match &self.form {
            Form::Ur(b) => {
                let (p, q) = b.mul(x);
                b.join_twist(&p, &q)
            }
            Form::General(g) => g.j * x,
        }
    }

    /// J_bᵀ e for a body twist e.
    pub fn tr_mul(&self, e: &Vector6<f64>) -> Joints {
        match &self.form {
            Form::Ur(b) => {
                let (p, q) = b.split_twist(e);
                b.tr_mul(&p, &q)
            }
            Form::General(g) => g.j.tr_mul(e),
        }
    }

    /// J_bᵀ(J_b J_bᵀ + λ²I)⁻¹ b, by a Cholesky factorisation of W Wᵀ + λ²I for the
    /// [working matrix](Self::working_matrix) W = O J_b (O orthogonal, so that
    /// J_bᵀ(J_b J_bᵀ + λ²I)⁻¹ = Wᵀ(W Wᵀ + λ²I)⁻¹ O); `None` if that is not positive definite.
    pub fn damped_solve(&self, b: &Vector6<f64>, lambda_squared: f64) -> Option<Joints> {
        let w = self.working_matrix();
        (w * w.transpose() + Matrix6::identity() * lambda_squared)
            .cholesky()
            .map(|c| w.tr_mul(&c.solve(&self.to_working(b))))
    }

    /// J_bᵀJ_b v.
    pub fn gram_mul(&self, v: &Joints) -> Joints {
        match &self.form {
            Form::Ur(b) => {
                let (p, q) = b.mul(v);
                b.tr_mul(&p, &q)
            }
            Form::General(g) => g.j.tr_mul(&(g.j * v)),
        }
    }

    /// (J_bᵀJ_b)⁻¹ v = J_b⁻¹J_b⁻ᵀ v; `None` if J_b is singular.
    pub fn gram_solve(&self, v: &Joints) -> Option<Joints> {
        if self.singular() {
            return None;
        }
        match &self.form {
            Form::Ur(b) => {
                let (p, q) = b.solve_transpose(v);
                Some(b.solve(&p, &q))
            }
            Form::General(g) => g.lu.solve(&g.lu.solve_transpose(v)?),
        }
    }

    /// W = O J_b with O orthogonal: for a UR arm J₁ with its rows in the blocks' order
    /// (v_x, v_y, ω_z, v_z, ω_x, ω_y) and O = diag(R, R) followed by that reordering; J_b itself
    /// otherwise. W has the singular values and right singular vectors of J_b.
    pub fn working_matrix(&self) -> Matrix6<f64> {
        match &self.form {
            Form::Ur(blocks) => {
                let mut w = Matrix6::zeros();
                w.fixed_view_mut::<3, 3>(0, 0).copy_from(&blocks.x);
                w.fixed_view_mut::<3, 3>(0, 3).copy_from(&blocks.y);
                w.fixed_view_mut::<3, 3>(3, 3).copy_from(&blocks.z);
                // Columns in joint order: (2, 3, 4, 1, 5, 6) → (1, …, 6).
                Matrix6::from_columns(&[3, 0, 1, 2, 4, 5].map(|c| w.column(c).into_owned()))
            }
            Form::General(g) => g.j,
        }
    }

    /// O b for a body twist b (see [`working_matrix`](Self::working_matrix)).
    pub fn to_working(&self, b: &Vector6<f64>) -> Vector6<f64> {
        match &self.form {
            Form::Ur(blocks) => {
                let (p, q) = blocks.split_twist(b);
                Vector6::new(p[0], p[1], p[2], q[0], q[1], q[2])
            }
            Form::General(_) => *b,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Robot;

    /// Reproducible configurations spread over the joint ranges (a linear congruential
    /// generator), including the three singular families.
    fn configurations() -> Vec<Joints> {
        let mut s = 12345_u64;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * std::f64::consts::PI
        };
        let mut qs: Vec<Joints> = (0..500).map(|_| Joints::from_fn(|_, _| next())).collect();
        qs.push(Joints::new(0.3, -1.2, 0.0, -1.6, -1.5, 0.2));
        qs.push(Joints::new(0.3, -1.2, 1.2, -1.6, 0.0, 0.2));
        qs
    }

    /// Both forms: the closed form in frame 1's blocks and the LU one on the same J_b.
    fn forms(q: &Joints) -> (Jacobian, [FactoredJacobian; 2]) {
        let robot = Robot::ur5();
        let j = robot.body_jacobian(q);
        let ur = robot.fk_jacobian_and_floor_heights(q).1;
        (j, [ur, FactoredJacobian::general(&j)])
    }

    #[test]
    fn products_and_matrices_are_those_of_the_body_jacobian() {
        let b = Vector6::new(0.3, -0.2, 0.5, 0.7, -1.1, 0.4);
        for q in configurations() {
            let (j, forms) = forms(&q);
            for f in &forms {
                assert!((f.body() - j).amax() < 1e-14, "{q:?}");
                assert!((f.mul(&b) - j * b).amax() < 1e-14);
                assert!((f.tr_mul(&b) - j.tr_mul(&b)).amax() < 1e-14);
                assert!((f.gram_mul(&b) - j.tr_mul(&(j * b))).amax() < 1e-13);
                let w = f.working_matrix();
                assert!((w.tr_mul(&w) - j.tr_mul(&j)).amax() < 1e-13);
                assert!((w * b - f.to_working(&(j * b))).amax() < 1e-14);
            }
        }
    }

    #[test]
    fn solves_invert_the_body_jacobian() {
        let b = Vector6::new(0.3, -0.2, 0.5, 0.7, -1.1, 0.4);
        let ur = Robot::ur5().ur_geometry().copied().expect("a UR arm");
        for q in configurations() {
            let (j, forms) = forms(&q);
            let det = ur.jacobian_det(&q).abs();
            for f in &forms {
                assert!((f.abs_determinant() - det).abs() <= 1e-12 * det.max(1e-3));
                if det < 1e-9 {
                    continue;
                }
                // Residuals scale with the condition number; these configurations reach 1e6.
                let x = f.solve(&b).expect("regular");
                assert!((j * x - b).amax() < 1e-9, "{q:?}");
                let g = f.gram_solve(&b).expect("regular");
                assert!((j.tr_mul(&(j * g)) - b).amax() < 1e-7, "{q:?}");
                let lambda2 = 0.01;
                let damped = f.damped_solve(&b, lambda2).expect("positive definite");
                let direct = j.tr_mul(
                    &(j * j.transpose() + Matrix6::identity() * lambda2)
                        .lu()
                        .solve(&b)
                        .expect("regular"),
                );
                assert!((damped - direct).amax() < 1e-10, "{q:?}");
            }
        }
    }

    #[test]
    fn singular_and_non_finite_jacobians_refuse_the_solves() {
        let stretched = Joints::new(0.3, -1.2, 0.0, -1.6, -1.5, 0.2);
        let (j, [ur, _]) = forms(&stretched);
        assert!(ur.abs_determinant() < 1e-15);
        let mut rank_deficient = j;
        rank_deficient.set_column(2, &Vector6::zeros());
        let mut nan = j;
        nan[(1, 1)] = f64::NAN;
        for f in [rank_deficient, nan].map(|m| FactoredJacobian::general(&m)) {
            let b = Vector6::repeat(1.0);
            assert_eq!(f.abs_determinant(), 0.0);
            assert!(f.solve(&b).is_none() && f.gram_solve(&b).is_none());
        }
    }
}
