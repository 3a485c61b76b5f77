//! Transpose-Jacobian control: q ← q − K·dt·J_bᵀ ξ, or with Buss's adaptive step
//! α = ⟨ξ, J Jᵀ ξ⟩ / ‖J Jᵀ ξ‖² in place of K·dt (the step that minimises ‖ξ − α J Jᵀ ξ‖ of the
//! linearised error). A moving reference adds β J_bᵀ ζ, ζ its motion over the tick and β the
//! same best step for ζ: the transpose's feedforward, which leaves a lag where J Jᵀ turns ζ.

use nalgebra::Vector6;

use super::stepper::{JacobianController, Rule, RuleInput};
use super::{AbortReason, Reference, Settings};
use crate::{FactoredJacobian, Joints, Result, Robot};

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
    fn delta(&mut self, input: &RuleInput<'_>, s: &Settings) -> Result<Joints, AbortReason> {
        let (j, xi, feedforward) = (input.jacobian, input.xi, input.feedforward);
        let jt_xi = j.tr_mul(xi);
        let alpha = match self.step {
            StepSize::Fixed => s.gain * s.dt,
            StepSize::Adaptive => best_step(j, xi, &jt_xi),
        };
        let jt_ff = j.tr_mul(feedforward);
        let delta = jt_ff * best_step(j, feedforward, &jt_ff) - jt_xi * alpha;
        if delta.iter().all(|x| x.is_finite()) {
            Ok(delta)
        } else {
            Err(AbortReason::NonFinite)
        }
    }
}

/// The scalar α minimising ‖e − α J Jᵀe‖ (Buss): ⟨e, J Jᵀe⟩ / ‖J Jᵀe‖², 0 for e = 0.
fn best_step(j: &FactoredJacobian, e: &Vector6<f64>, jt_e: &Joints) -> f64 {
    let j_jt_e = j.mul(jt_e);
    let norm2 = j_jt_e.norm_squared();
    if norm2 > 0.0 {
        e.dot(&j_jt_e) / norm2
    } else {
        0.0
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
