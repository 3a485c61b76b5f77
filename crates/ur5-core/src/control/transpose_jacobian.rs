//! Transpose-Jacobian control: q ← q − K·dt·J_bᵀ ξ, or with Buss's adaptive step
//! α = ⟨ξ, J Jᵀ ξ⟩ / ‖J Jᵀ ξ‖² in place of K·dt (the step that minimises ‖ξ − α J Jᵀ ξ‖ of the
//! linearised error).

use nalgebra::Vector6;

use super::stepper::{JacobianController, Rule};
use super::{AbortReason, Reference, Settings};
use crate::lu::Lu6;
use crate::{Jacobian, Joints, Manipulability, Result, Robot};

/// How the transpose-Jacobian step is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StepSize {
    /// K·dt.
    #[default]
    Fixed,
    /// Buss's α = ⟨ξ, J Jᵀ ξ⟩ / ‖J Jᵀ ξ‖², the gain unused.
    Adaptive,
}

/// The transpose-Jacobian rule.
#[derive(Debug, Clone, Copy, Default)]
pub struct TransposeJacobianRule {
    step: StepSize,
}

impl Rule for TransposeJacobianRule {
    fn delta(
        &self,
        j: &Jacobian,
        _lu: &Lu6,
        xi: &Vector6<f64>,
        _m: &Manipulability,
        s: &Settings,
    ) -> Result<Joints, AbortReason> {
        let jt_xi = j.transpose() * xi;
        let alpha = match self.step {
            StepSize::Fixed => s.gain * s.dt,
            StepSize::Adaptive => {
                let j_jt_xi = j * jt_xi;
                let norm2 = j_jt_xi.norm_squared();
                if norm2 > 0.0 {
                    xi.dot(&j_jt_xi) / norm2
                } else {
                    0.0
                }
            }
        };
        let delta = jt_xi * -alpha;
        if delta.iter().all(|x| x.is_finite()) {
            Ok(delta)
        } else {
            Err(AbortReason::NonFinite)
        }
    }
}

/// Transpose-Jacobian control towards a goal or a moving reference.
pub type TransposeJacobian = JacobianController<TransposeJacobianRule>;

impl TransposeJacobian {
    /// Transpose-Jacobian control from `q0` towards `reference` with step `step`.
    pub fn new(
        robot: Robot,
        q0: &Joints,
        reference: impl Reference + 'static,
        settings: Settings,
        step: StepSize,
    ) -> Result<Self, crate::Error> {
        Self::build(
            robot,
            q0,
            Box::new(reference),
            settings,
            TransposeJacobianRule { step },
        )
    }
}
