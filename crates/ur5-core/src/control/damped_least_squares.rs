//! Damped least squares with variable damping: q ← q − K·dt·J_bᵀ(J_b J_bᵀ + λ²I)⁻¹ξ + J_b⁻¹ζ
//! (ζ the motion of a moving reference over the tick, zero for a fixed goal), with
//! λ² = 0 while σ_min ≥ ε and λ² = λ_max²(1 − (σ_min/ε)²) inside the singular band σ_min < ε
//! (Nakamura & Hanafusa; Chiaverini). Near a singularity the correction of an error slows down
//! instead of aborting. The reference's motion is fed forward undamped while J_b is regular
//! (damped where it is singular): damped, it pulled the tool off a line passing near the
//! elbow's singularity by up to 9.6 mm on the sweep's pairs, 0.27 mm undamped (BENCHMARKS.md,
//! "fourth session"). Outside the band the update is one solve of J_b, as resolved rate's.

use super::stepper::{JacobianController, Rule, RuleInput};
use super::{AbortReason, Reference, Settings};
use crate::{Error, Joints, Result, Robot};

/// The variable damping: the band ε on σ_min and the largest damping λ_max.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Damping {
    /// Width ε of the singular band on σ_min. Default 0.05.
    pub band: f64,
    /// Damping λ_max at σ_min = 0. Default 0.05.
    pub max: f64,
}

impl Default for Damping {
    fn default() -> Self {
        Self {
            band: 0.05,
            max: 0.05,
        }
    }
}

impl Damping {
    /// λ² for the smallest singular value σ_min.
    pub fn lambda_squared(&self, sigma_min: f64) -> f64 {
        if sigma_min >= self.band {
            0.0
        } else {
            let r = sigma_min / self.band;
            self.max * self.max * (1.0 - r * r)
        }
    }
}

/// The damped-least-squares rule.
#[derive(Debug, Clone, Copy, Default)]
pub struct DampedLeastSquaresRule {
    damping: Damping,
}

impl Rule for DampedLeastSquaresRule {
    fn delta(&mut self, input: &RuleInput<'_>, s: &Settings) -> Result<Joints, AbortReason> {
        let j = input.jacobian;
        let lambda_squared = self.damping.lambda_squared(input.manipulability.sigma_min);
        let correction = input.xi * (-s.gain * s.dt);
        // Undamped, Jᵀ(J Jᵀ)⁻¹ is J⁻¹ for the square regular J: one solve.
        let delta = if lambda_squared == 0.0 {
            j.solve(&(correction + input.feedforward))
        } else {
            // The correction damped, the reference's motion fed forward undamped (module docs).
            let feedback = j.damped_solve(&correction, lambda_squared);
            let feedforward = j
                .solve(input.feedforward)
                .filter(|d| d.iter().all(|x| x.is_finite()))
                .or_else(|| j.damped_solve(input.feedforward, lambda_squared));
            feedback.zip(feedforward).map(|(a, b)| a + b)
        };
        delta
            .filter(|d| d.iter().all(|x| x.is_finite()))
            .ok_or(AbortReason::NonFinite)
    }

    fn aborts_near_singularity(&self) -> bool {
        false
    }
}

/// Damped-least-squares control towards a goal or a moving reference.
pub type DampedLeastSquares = JacobianController<DampedLeastSquaresRule>;

impl DampedLeastSquares {
    /// Damped least squares from `q0` towards `reference` with `damping`.
    pub fn new(
        robot: Robot,
        q0: &Joints,
        reference: impl Reference + 'static,
        settings: Settings,
        damping: Damping,
    ) -> Result<Self, Error> {
        crate::error::check_positive(&[
            ("damping band", damping.band),
            ("damping max", damping.max),
        ])?;
        Self::build(
            robot,
            q0,
            Box::new(reference),
            settings,
            DampedLeastSquaresRule { damping },
        )
    }
}
