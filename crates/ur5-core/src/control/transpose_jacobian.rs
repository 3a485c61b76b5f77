//! Transpose-Jacobian control: q ← q − K·dt·J_bᵀ ξ, or with Buss's adaptive step
//! α = ⟨ξ, J Jᵀ ξ⟩ / ‖J Jᵀ ξ‖² in place of K·dt (the step that minimises ‖ξ − α J Jᵀ ξ‖ of the
//! linearised error). A moving reference adds β J_bᵀ ζ, ζ its motion over the tick and β the
//! same best step for ζ: the transpose's feedforward, which leaves a lag where J Jᵀ turns ζ.
//!
//! **Within acceleration or jerk limits** the jerk-limited shaping cannot follow a step that
//! swings from tick to tick: Buss's α, fitted to the error's direction of the moment,
//! overshoots the strong singular directions (α σᵢ² > 1) whenever the error lies along the weak
//! ones, and the shaped loop rings. So there the step is capped, α ≤ 1/‖J_b‖²_F: then
//! α σᵢ² ≤ 1 for every singular value (Σσᵢ² = ‖J_b‖²_F), each singular component of the
//! linearised error, (1 − α σᵢ²) ξᵢ, keeps its sign, and no period-2 swing can start. The weak
//! directions then converge slowly, so the reference's motion is fed forward exactly,
//! J_b⁻¹ζ (resolved rate's; the transpose's β J_bᵀζ where J_b is singular), and the transpose
//! law acts on the residual only. Without such limits the rule is the course's, unchanged.
//! Measured in BENCHMARKS.md ("fourth session").

use nalgebra::Vector6;

use super::stepper::{JacobianController, Rule, RuleInput};
use super::{AbortReason, Reference, Settings, StraightLine};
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
        let delta = if s.safety.limits_acceleration_or_jerk() {
            // Within the motion limits (module docs): the step capped, the motion fed forward.
            let alpha = alpha.min(1.0 / j.frobenius_norm_squared());
            let ff = j
                .solve(feedforward)
                .unwrap_or_else(|| transpose_feedforward(j, feedforward));
            ff - jt_xi * alpha
        } else {
            transpose_feedforward(j, feedforward) - jt_xi * alpha
        };
        if delta.iter().all(|x| x.is_finite()) {
            Ok(delta)
        } else {
            Err(AbortReason::NonFinite)
        }
    }
}

/// The transpose's feedforward of the reference's motion ζ over a tick: β J_bᵀζ with β the best
/// step for ζ ([`best_step`]).
fn transpose_feedforward(j: &FactoredJacobian, zeta: &Vector6<f64>) -> Joints {
    let jt_zeta = j.tr_mul(zeta);
    jt_zeta * best_step(j, zeta, &jt_zeta)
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

/// The tool speed (m/s) and angular speed (rad/s) of the line a fixed goal becomes within motion
/// limits ([`TransposeJacobian::new`]): the move-and-place task's line speed, its angular speed
/// ten times that, as on the task's lines.
pub const FIXED_GOAL_LINE_SPEEDS: (f64, f64) = (0.05, 0.5);

impl TransposeJacobian {
    /// Transpose-Jacobian control from `q0` towards `reference` with step `step`.
    ///
    /// Within acceleration or jerk limits a fixed goal (a reference that does not move) is
    /// reached along a moving reference instead: the straight line from fk(`q0`) to it at
    /// [`FIXED_GOAL_LINE_SPEEDS`], from and to rest over the limits' ramps
    /// ([`super::ramp_duration`]), whose motion is fed forward, the capped transpose step
    /// correcting the rest (module docs): the step alone, a large error at once, rings within
    /// the limits.
    pub fn new(
        robot: Robot,
        q0: &Joints,
        reference: impl Reference + 'static,
        settings: Settings,
        step: StepSize,
    ) -> Result<Self, crate::Error> {
        crate::check_joints(q0, "q0")?;
        let fixed = reference.end_time() == 0.0;
        let reference: Box<dyn Reference> =
            if fixed && settings.safety.limits_acceleration_or_jerk() {
                let (speed, angular_speed) = FIXED_GOAL_LINE_SPEEDS;
                let line =
                    StraightLine::new(&robot.fk(q0), &reference.pose(0.0), speed, angular_speed)?
                        .with_ramp(super::ramp_duration(&settings.safety));
                Box::new(line)
            } else {
                Box::new(reference)
            };
        Self::build(
            robot,
            q0,
            reference,
            settings,
            TransposeJacobianRule { step },
        )
    }
}
