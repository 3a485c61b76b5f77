//! A six-joint chain as a product of fixed transforms and turns about z, for the Newton steps
//! of the refined inverse kinematics ([`crate::ik::fit`]).
//!
//! g_st(q) = O₁ Rz(q₁) O₂ Rz(q₂) ··· O₆ Rz(q₆) T: joint i turns its link about the z axis of the
//! frame O₁ Rz(q₁) ··· Oᵢ, as in a URDF whose joint axes are z or a UR calibration file. Any
//! chain of screws becomes one: with Fᵢ a frame whose z axis is ξᵢ's axis through its point,
//! e^(ξ̂ᵢθ) = Fᵢ Rz(θ) Fᵢ⁻¹, so O₁ = F₁, Oᵢ = Fᵢ₋₁⁻¹ Fᵢ and T = F₆⁻¹ g_st(0). It is the product of
//! exponentials of [`crate::kinematics`] regrouped: the same pose to rounding, from six
//! `sin_cos` and matrix products instead of six exponentials.

use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

use crate::{Jacobian, Joints, Pose, Twist};

/// The fixed transforms of a chain of six joints turning about z (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct JointChain {
    /// Oᵢ: joint i's frame at qᵢ = 0 in the frame of joint i − 1 (in the base for joint 1).
    origins: [Pose; 6],
    /// T: the tip in joint 6's frame.
    tip: Pose,
}

impl JointChain {
    /// The chain of space screws `screws` (unit axes, at q = 0) with the tip at `tool_home`.
    pub(crate) fn from_screws(screws: &[Twist; 6], tool_home: &Pose) -> Self {
        let frames = screws.map(|s| {
            let (w, v) = (s.w, s.v);
            // A point on the axis: v = −ω × o, so o = ω × v for the point nearest the origin.
            let point = w.cross(&v);
            Pose::from_parts(point.into(), rotation_with_z(&w))
        });
        let mut origins = [Pose::identity(); 6];
        origins[0] = frames[0];
        for i in 1..6 {
            origins[i] = frames[i - 1].inverse() * frames[i];
        }
        Self {
            origins,
            tip: frames[5].inverse() * tool_home,
        }
    }

    /// The fixed transforms O₁…O₆ and T.
    pub(crate) fn parts(&self) -> (&[Pose; 6], &Pose) {
        (&self.origins, &self.tip)
    }

    /// g_st(q) and the hybrid Jacobian at q: column i = (ωᵢ × (p − oᵢ), ωᵢ) in base axes, the
    /// velocity of the tip's origin p and the angular velocity, both in `base`.
    pub(crate) fn fk_and_hybrid_jacobian(&self, q: &Joints) -> (Pose, Jacobian) {
        let (sin, cos) = crate::ur::joint_sin_cos(q);
        let mut g = Pose::identity();
        let mut axes = [(Vector3::zeros(), Vector3::zeros()); 6];
        for i in 0..6 {
            g *= self.origins[i];
            axes[i] = (
                g.rotation.matrix().column(2).into_owned(),
                g.translation.vector,
            );
            turn_about_z(&mut g, sin[i], cos[i]);
        }
        g *= self.tip;
        let p = g.translation.vector;
        let mut j = Jacobian::zeros();
        for (i, (w, o)) in axes.iter().enumerate() {
            let v = w.cross(&(p - o));
            j.set_column(i, &Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z));
        }
        (g, j)
    }
}

/// g ← g · Rz(θ) from sin θ and cos θ: only the first two columns of the rotation change,
/// x' = c x + s y and y' = −s x + c y (the product with Rz written out).
fn turn_about_z(g: &mut Pose, s: f64, c: f64) {
    let r = g.rotation.matrix();
    let (x, y) = (r.column(0).into_owned(), r.column(1).into_owned());
    let turned = Matrix3::from_columns(&[x * c + y * s, y * c - x * s, r.column(2).into_owned()]);
    g.rotation = Rotation3::from_matrix_unchecked(turned);
}

/// A rotation whose z axis is the unit vector `z`: x is the unit vector of the base axis least
/// aligned with z, made orthogonal to it.
fn rotation_with_z(z: &Vector3<f64>) -> Rotation3<f64> {
    let least = z.iamin();
    let x = (Vector3::ith(least, 1.0) - z * z[least]).normalize();
    let y = z.cross(&x);
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, *z]))
}
