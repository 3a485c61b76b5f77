//! The UR arm geometry and its closed-form kinematics.
//!
//! Every Universal Robots arm has the standard-DH twist angles α = (π/2, 0, 0, π/2, −π/2, 0):
//! joints 2, 3 and 4 are parallel to z₁, so the arm is a planar 3R chain in the plane of x₁ and
//! y₁ (= base z), carried by joint 1 and followed by a two-axis wrist. Written in frame 1's axes
//! the DH product collapses to a few sums (with c₂₃ = cos(q₂ + q₃), c₂₃₄ = cos(q₂ + q₃ + q₄)):
//!
//! ```text
//! p₂ = p₁ + a₂(c₂, s₂, 0)          x₄ = (c₂₃₄, s₂₃₄, 0), y₄ = (0, 0, 1), z₄ = (s₂₃₄, −c₂₃₄, 0)
//! p₃ = p₂ + a₃(c₂₃, s₂₃, 0)        x₅ = c₅x₄ + s₅y₄,     y₅ = −z₄,       z₅ = −s₅x₄ + c₅y₄
//! p₄ = p₃ + d₄(0, 0, 1)            x₆ = c₆x₅ + s₆y₅,     y₆ = −s₆x₅ + c₆y₅, z₆ = z₅
//! p₅ = p₄ + d₅z₄,  p₆ = p₅ + d₆z₅
//! ```
//!
//! with p₁ = (0, 0, d₁) and frame 1's axes x₁ = (c₁, s₁, 0), y₁ = (0, 0, 1), z₁ = (s₁, −c₁, 0) in
//! `base`. Six `sin_cos` calls and a few dozen products give the pose, every joint frame and
//! both Jacobians. The generic product of exponentials in [`crate::kinematics`] is the
//! reference these closed forms are tested against.

use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

use crate::jacobian::FactoredJacobian;
use crate::{ArmPoint, Jacobian, Joints, Pose};

/// The six DH lengths of a UR arm (metres); the twist angles are fixed at
/// α = (π/2, 0, 0, π/2, −π/2, 0) and the other lengths (a₁, a₄, a₅, a₆, d₂, d₃) are zero.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct UrGeometry {
    /// Height of the shoulder axis above the base, d₁.
    pub d1: f64,
    /// Upper-arm length, a₂ (negative on UR arms).
    pub a2: f64,
    /// Forearm length, a₃ (negative on UR arms).
    pub a3: f64,
    /// Offset of wrist 1 along the parallel axes, d₄.
    pub d4: f64,
    /// Offset of wrist 2, d₅.
    pub d5: f64,
    /// Offset of the flange from wrist 3, d₆.
    pub d6: f64,
}

/// One row of a standard DH table: A = Rz(θ + offset) · Tz(d) · Tx(a) · Rx(α).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DhRow {
    /// Link length a (m).
    pub a: f64,
    /// Link twist α (rad).
    pub alpha: f64,
    /// Link offset d (m).
    pub d: f64,
}

impl DhRow {
    /// The link transform A(θ) = Rz(θ) · Tz(d) · Tx(a) · Rx(α).
    pub fn transform(&self, theta: f64) -> Pose {
        let (st, ct) = theta.sin_cos();
        let (sa, ca) = self.alpha.sin_cos();
        let r = Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca);
        Pose::from_parts(
            Vector3::new(self.a * ct, self.a * st, self.d).into(),
            Rotation3::from_matrix_unchecked(r),
        )
    }
}

impl UrGeometry {
    /// The UR5, Universal Robots' published DH values.
    pub const UR5: Self = Self {
        d1: 0.089159,
        a2: -0.425,
        a3: -0.39225,
        d4: 0.10915,
        d5: 0.09465,
        d6: 0.0823,
    };

    /// The UR arms' twist angles α.
    pub const ALPHA: [f64; 6] = [
        std::f64::consts::FRAC_PI_2,
        0.0,
        0.0,
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
        0.0,
    ];

    /// The reach of wrist 1 from the shoulder, |a₂| + |a₃| (m): both arm links in line.
    pub fn reach(&self) -> f64 {
        self.a2.abs() + self.a3.abs()
    }

    /// The standard DH table of this arm.
    pub fn dh_table(&self) -> [DhRow; 6] {
        let a = [0.0, self.a2, self.a3, 0.0, 0.0, 0.0];
        let d = [self.d1, 0.0, 0.0, self.d4, self.d5, self.d6];
        std::array::from_fn(|i| DhRow {
            a: a[i],
            alpha: Self::ALPHA[i],
            d: d[i],
        })
    }

    /// Every DH frame 1…6 at `q`, in `base`; frame 6 is `tool0`.
    pub fn frames(&self, q: &Joints) -> [Pose; 6] {
        let c = Chain::new(self, q);
        let pose = |p: Vector3<f64>, x, y, z| c.pose(p, x, y, z);
        let (x2, y2) = (
            Vector3::new(c.c2, c.s2, 0.0),
            Vector3::new(-c.s2, c.c2, 0.0),
        );
        let (x3, y3) = (
            Vector3::new(c.c23, c.s23, 0.0),
            Vector3::new(-c.s23, c.c23, 0.0),
        );
        let z1 = Vector3::z();
        [
            pose(Vector3::zeros(), Vector3::x(), Vector3::y(), z1),
            pose(c.p2, x2, y2, z1),
            pose(c.p3, x3, y3, z1),
            pose(c.p4, c.x4, Vector3::z(), c.z4),
            pose(c.p5, c.x5, -c.z4, c.z5),
            pose(c.p6, c.x6, c.y6, c.z5),
        ]
    }

    /// `tool0` in `base` at `q`.
    pub fn fk(&self, q: &Joints) -> Pose {
        let c = Chain::new(self, q);
        c.pose(c.p6, c.x6, c.y6, c.z5)
    }

    /// `tool0` of N configurations in frame 1's axes about p₁: the closed form of the module
    /// docs ([`UrGeometry::fk`] before its final rotation by joint 1), evaluated lane by lane so
    /// that it vectorises, from the sines and cosines of joints 2 to 6 (`sin[i][k]` is
    /// sin qᵢ₊₂ of configuration k). The result is x₆, y₆, z₆ and p₆ − p₁ as
    /// `[vector][component][k]`, components along (x₁, y₁, z₁).
    #[inline(always)]
    pub(crate) fn tool_in_frame_one<const N: usize>(
        &self,
        sin: &[[f64; N]; 5],
        cos: &[[f64; N]; 5],
    ) -> [[[f64; N]; 3]; 4] {
        let mut out = [[[0.0; N]; 3]; 4];
        for k in 0..N {
            let (s2, s3, s4, s5, s6) = (sin[0][k], sin[1][k], sin[2][k], sin[3][k], sin[4][k]);
            let (c2, c3, c4, c5, c6) = (cos[0][k], cos[1][k], cos[2][k], cos[3][k], cos[4][k]);
            let (c23, s23) = (c2 * c3 - s2 * s3, s2 * c3 + c2 * s3);
            let (c234, s234) = (c23 * c4 - s23 * s4, s23 * c4 + c23 * s4);
            let z4 = [s234, -c234, 0.0];
            let x5 = [c5 * c234, c5 * s234, s5];
            let z5 = [-s5 * c234, -s5 * s234, c5];
            // p₅ = a₂(c₂, s₂, 0) + a₃(c₂₃, s₂₃, 0) + d₄(0, 0, 1) + d₅z₄
            let p5 = [
                self.a2 * c2 + self.a3 * c23 + self.d5 * z4[0],
                self.a2 * s2 + self.a3 * s23 + self.d5 * z4[1],
                self.d4,
            ];
            for n in 0..3 {
                // x₆ = c₆x₅ + s₆y₅, y₆ = −s₆x₅ + c₆y₅ with y₅ = −z₄; p₆ = p₅ + d₆z₅.
                out[0][n][k] = x5[n] * c6 - z4[n] * s6;
                out[1][n][k] = -x5[n] * s6 - z4[n] * c6;
                out[2][n][k] = z5[n];
                out[3][n][k] = p5[n] + self.d6 * z5[n];
            }
        }
        out
    }

    /// `tool0` in `base` and the body Jacobian at `q`, sharing one pass over the chain.
    pub fn fk_and_body_jacobian(&self, q: &Joints) -> (Pose, Jacobian) {
        let c = Chain::new(self, q);
        (c.pose(c.p6, c.x6, c.y6, c.z5), c.body_jacobian())
    }

    /// `tool0` in `base`, the body Jacobian (factored in frame 1's axes) and the floor heights
    /// at `q`, from one pass over the chain: what a control tick needs.
    #[inline(always)]
    pub fn fk_jacobian_and_floor_heights(
        &self,
        q: &Joints,
        tool_point: &Vector3<f64>,
    ) -> (Pose, FactoredJacobian, [(ArmPoint, f64); 6]) {
        let c = Chain::new(self, q);
        (
            c.pose(c.p6, c.x6, c.y6, c.z5),
            c.factored_jacobian(),
            c.floor_heights(tool_point),
        )
    }

    /// The heights above z = 0 of the arm points checked against the floor (see
    /// [`crate::Robot::floor_heights`]).
    pub fn floor_heights(&self, q: &Joints, tool_point: &Vector3<f64>) -> [(ArmPoint, f64); 6] {
        Chain::new(self, q).floor_heights(tool_point)
    }

    /// The body Jacobian J_b at `q`: column i is (Rᵀ(ωᵢ × (p − oᵢ)), Rᵀωᵢ) for joint axis ωᵢ
    /// through oᵢ and tool0 at (R, p).
    pub fn body_jacobian(&self, q: &Joints) -> Jacobian {
        Chain::new(self, q).body_jacobian()
    }

    /// The space Jacobian J_s at `q`: column i is (oᵢ × ωᵢ, ωᵢ) in `base`.
    pub fn space_jacobian(&self, q: &Joints) -> Jacobian {
        let c = Chain::new(self, q);
        let mut j = Jacobian::zeros();
        for (i, (w, o)) in c.axes().into_iter().enumerate() {
            let (w, o) = (
                c.to_base(&w),
                c.to_base(&o) + Vector3::new(0.0, 0.0, self.d1),
            );
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&o.cross(&w));
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&w);
        }
        j
    }
}

/// The chain at one configuration, every vector in frame 1's axes about p₁ (see the module
/// docs), plus the sines and cosines that map them to `base`.
struct Chain {
    d1: f64,
    c1: f64,
    s1: f64,
    c2: f64,
    s2: f64,
    c23: f64,
    s23: f64,
    p2: Vector3<f64>,
    p3: Vector3<f64>,
    p4: Vector3<f64>,
    p5: Vector3<f64>,
    p6: Vector3<f64>,
    x4: Vector3<f64>,
    z4: Vector3<f64>,
    x5: Vector3<f64>,
    z5: Vector3<f64>,
    x6: Vector3<f64>,
    y6: Vector3<f64>,
}

/// (sin qᵢ, cos qᵢ) of the six joints ([`crate::trig::sin_cos_any`]: batched, within 4e-16 of
/// `libm`, for joint values up to [`crate::trig::SIN_COS_MAX`], `libm` one by one beyond).
#[inline(always)]
pub(crate) fn joint_sin_cos(q: &Joints) -> ([f64; 6], [f64; 6]) {
    crate::trig::sin_cos_any(&(*q).into())
}

impl Chain {
    #[inline(always)]
    fn new(g: &UrGeometry, q: &Joints) -> Self {
        let ([s1, s2, s3, s4, s5, s6], [c1, c2, c3, c4, c5, c6]) = joint_sin_cos(q);
        Self::from_sin_cos(g, &[s1, s2, s3, s4, s5, s6], &[c1, c2, c3, c4, c5, c6])
    }

    /// The chain from sin qᵢ and cos qᵢ.
    #[inline(always)]
    fn from_sin_cos(g: &UrGeometry, sin: &[f64; 6], cos: &[f64; 6]) -> Self {
        let [s1, s2, s3, s4, s5, s6] = *sin;
        let [c1, c2, c3, c4, c5, c6] = *cos;
        let (c23, s23) = (c2 * c3 - s2 * s3, s2 * c3 + c2 * s3);
        let (c234, s234) = (c23 * c4 - s23 * s4, s23 * c4 + c23 * s4);
        let p2 = Vector3::new(g.a2 * c2, g.a2 * s2, 0.0);
        let p3 = p2 + Vector3::new(g.a3 * c23, g.a3 * s23, 0.0);
        let p4 = p3 + Vector3::new(0.0, 0.0, g.d4);
        let x4 = Vector3::new(c234, s234, 0.0);
        let z4 = Vector3::new(s234, -c234, 0.0);
        let p5 = p4 + z4 * g.d5;
        let x5 = Vector3::new(c5 * c234, c5 * s234, s5);
        let z5 = Vector3::new(-s5 * c234, -s5 * s234, c5);
        let p6 = p5 + z5 * g.d6;
        // y₅ = −z₄
        let x6 = x5 * c6 - z4 * s6;
        let y6 = -x5 * s6 - z4 * c6;
        Self {
            d1: g.d1,
            c1,
            s1,
            c2,
            s2,
            c23,
            s23,
            p2,
            p3,
            p4,
            p5,
            p6,
            x4,
            z4,
            x5,
            z5,
            x6,
            y6,
        }
    }

    /// A frame-1 vector (a, b, c) = a x₁ + b y₁ + c z₁ in `base` axes.
    #[inline(always)]
    fn to_base(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            v.x * self.c1 + v.z * self.s1,
            v.x * self.s1 - v.z * self.c1,
            v.y,
        )
    }

    /// The pose in `base` of a frame whose origin (about p₁) and axes are given in frame 1.
    #[inline(always)]
    fn pose(&self, p: Vector3<f64>, x: Vector3<f64>, y: Vector3<f64>, z: Vector3<f64>) -> Pose {
        let r = Matrix3::from_columns(&[self.to_base(&x), self.to_base(&y), self.to_base(&z)]);
        let mut origin = self.to_base(&p);
        origin.z += self.d1;
        Pose::from_parts(origin.into(), Rotation3::from_matrix_unchecked(r))
    }

    /// Heights of the joint centres from the elbow out, tool0 and the tool point: the base z
    /// of a frame-1 point (a, b, c) about p₁ is d₁ + b, and the tool point is p₆ + R t with t
    /// the tool point in `tool0`.
    #[inline(always)]
    fn floor_heights(&self, t: &Vector3<f64>) -> [(ArmPoint, f64); 6] {
        let z = |p: &Vector3<f64>| self.d1 + p.y;
        let gripper = z(&self.p6) + self.x6.y * t.x + self.y6.y * t.y + self.z5.y * t.z;
        [
            (ArmPoint::Elbow, z(&self.p2)),
            (ArmPoint::Wrist1, z(&self.p3)),
            (ArmPoint::Wrist2, z(&self.p4)),
            (ArmPoint::Wrist3, z(&self.p5)),
            (ArmPoint::Tool0, z(&self.p6)),
            (ArmPoint::Gripper, gripper),
        ]
    }

    /// Each joint's axis ωᵢ and a point oᵢ on it, in frame 1 about p₁.
    #[inline(always)]
    fn axes(&self) -> [(Vector3<f64>, Vector3<f64>); 6] {
        let z1 = Vector3::z();
        [
            (Vector3::y(), Vector3::new(0.0, -self.d1, 0.0)),
            (z1, Vector3::zeros()),
            (z1, self.p2),
            (z1, self.p3),
            (self.z4, self.p4),
            (self.z5, self.p5),
        ]
    }

    /// The Jacobian in frame 1's axes about the tool point, column i = (ωᵢ × (p₆ − oᵢ), ωᵢ),
    /// with the tool's rotation (x₆, y₆, z₅): [`FactoredJacobian::from_frame_one`].
    #[inline(always)]
    fn factored_jacobian(&self) -> FactoredJacobian {
        let columns = self.axes().map(|(w, o)| {
            let v = w.cross(&(self.p6 - o));
            Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
        });
        FactoredJacobian::from_frame_one(
            &columns,
            Matrix3::from_columns(&[self.x6, self.y6, self.z5]),
        )
    }

    #[inline(always)]
    fn body_jacobian(&self) -> Jacobian {
        // Rᵀu = (x₆·u, y₆·u, z₆·u); dot products do not depend on the axes they are taken in.
        let rt = |u: &Vector3<f64>| Vector3::new(self.x6.dot(u), self.y6.dot(u), self.z5.dot(u));
        let mut j = Jacobian::zeros();
        for (i, (w, o)) in self.axes().iter().enumerate() {
            j.fixed_view_mut::<3, 1>(0, i)
                .copy_from(&rt(&w.cross(&(self.p6 - o))));
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&rt(w));
        }
        j
    }
}
