//! Forward kinematics, joint frames, and the body and space Jacobians.
//!
//! Each quantity has two formulas: the product of exponentials (`*_poe`, any model, Murray, Li &
//! Sastry ch. 3) and, for models with a [`UrGeometry`](crate::UrGeometry), the closed form of
//! [`crate::ur`]. The plain methods pick the closed form when there is one. None of them
//! allocates or fails: non-finite joints give non-finite results, so validate input with
//! [`check_joints`](crate::check_joints) where it comes from outside.

use crate::se3::{adjoint, adjoint_inv};
use crate::{Jacobian, Joints, Pose, Robot};

impl Robot {
    /// g_st(q): `tool0` (the model's tip) in `base`.
    pub fn fk(&self, q: &Joints) -> Pose {
        match &self.ur {
            Some(ur) => ur.fk(q),
            None => self.fk_poe(q),
        }
    }

    /// The pose in `base` of each joint's link frame at `q` (for a UR arm DH frames 1…6, the
    /// last being `tool0`).
    pub fn frames(&self, q: &Joints) -> [Pose; 6] {
        match &self.ur {
            Some(ur) => ur.frames(q),
            None => self.frames_poe(q),
        }
    }

    /// The body Jacobian J_b(q): column i is the twist of joint i in the tool frame, so that the
    /// tool's body velocity is V_b = J_b q̇.
    pub fn body_jacobian(&self, q: &Joints) -> Jacobian {
        match &self.ur {
            Some(ur) => ur.body_jacobian(q),
            None => self.fk_and_body_jacobian_poe(q).1,
        }
    }

    /// The space Jacobian J_s(q) = Ad_(g_st(q)) J_b(q): the tool's spatial velocity is J_s q̇.
    pub fn space_jacobian(&self, q: &Joints) -> Jacobian {
        match &self.ur {
            Some(ur) => ur.space_jacobian(q),
            None => self.space_jacobian_poe(q),
        }
    }

    /// g_st(q) and J_b(q) together, sharing one pass over the chain.
    pub fn fk_and_body_jacobian(&self, q: &Joints) -> (Pose, Jacobian) {
        match &self.ur {
            Some(ur) => ur.fk_and_body_jacobian(q),
            None => self.fk_and_body_jacobian_poe(q),
        }
    }

    /// Product of exponentials g_st(q) = e^(ξ̂₁q₁) ··· e^(ξ̂₆q₆) g_st(0).
    pub fn fk_poe(&self, q: &Joints) -> Pose {
        self.prefixes(q)[5] * self.tool_home
    }

    /// Link frames by products of exponentials: frame i is e^(ξ̂₁q₁) ··· e^(ξ̂ᵢqᵢ) gᵢ(0).
    pub fn frames_poe(&self, q: &Joints) -> [Pose; 6] {
        let prefixes = self.prefixes(q);
        std::array::from_fn(|i| prefixes[i] * self.link_home[i])
    }

    /// The space Jacobian by products of exponentials: column i is
    /// Ad_(e^(ξ̂₁q₁) ··· e^(ξ̂ᵢ₋₁qᵢ₋₁)) ξᵢ (Murray, Li & Sastry eq. 3.54).
    pub fn space_jacobian_poe(&self, q: &Joints) -> Jacobian {
        let prefixes = self.prefixes(q);
        let mut j = Jacobian::zeros();
        for i in 0..6 {
            let column = match i {
                0 => self.screws[0].to_vector(),
                _ => adjoint(&prefixes[i - 1]) * self.screws[i].to_vector(),
            };
            j.set_column(i, &column);
        }
        j
    }

    /// g_st(q) and the body Jacobian J_b = Ad_(g_st)⁻¹ J_s by products of exponentials.
    pub fn fk_and_body_jacobian_poe(&self, q: &Joints) -> (Pose, Jacobian) {
        let g = self.fk_poe(q);
        (g, adjoint_inv(&g) * self.space_jacobian_poe(q))
    }

    /// e^(ξ̂₁q₁) ··· e^(ξ̂ᵢqᵢ) for i = 1…6.
    fn prefixes(&self, q: &Joints) -> [Pose; 6] {
        let mut out = [Pose::identity(); 6];
        let mut g = Pose::identity();
        for i in 0..6 {
            g *= self.screws[i].scale(q[i]).exp();
            out[i] = g;
        }
        out
    }
}
