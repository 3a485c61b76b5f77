//! Resolved-rate control: q ← q + J_b⁻¹(ζ − K·dt·ξ), by a solve of J_b Δq = ζ − K·dt·ξ
//! with ζ the motion of a moving reference over the tick (zero for a fixed goal).

use super::stepper::{JacobianController, Rule, RuleInput};
use super::{AbortReason, Reference, Settings};
use crate::safety::Measure;
use crate::{Joints, Result, Robot};

/// The resolved-rate rule.
#[derive(Debug, Clone, Copy, Default)]
pub struct ResolvedRateRule;

impl Rule for ResolvedRateRule {
    fn delta(&mut self, input: &RuleInput<'_>, s: &Settings) -> Result<Joints, AbortReason> {
        let b = input.xi * (-s.gain * s.dt) + input.feedforward;
        match input.jacobian.solve(&b) {
            Some(d) if d.iter().all(|x| x.is_finite()) => Ok(d),
            // A reference or error that is not finite, else a Jacobian too near singular.
            _ if !b.iter().all(|x| x.is_finite()) => Err(AbortReason::NonFinite),
            _ => Err(AbortReason::Singular {
                measure: Measure::Determinant,
                value: input.manipulability.det,
            }),
        }
    }
}

/// Resolved-rate control (inverse body Jacobian) towards a goal or a moving reference.
///
/// ```
/// use ur5_core::control::{Controller, Outcome, ResolvedRate, Settings};
/// use ur5_core::{Joints, Robot};
///
/// let robot = Robot::ur5();
/// let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
/// let goal = robot.fk(&Joints::new(0.5, -1.0, 1.0, -1.5, -1.4, 0.4));
/// let mut rr = ResolvedRate::new(robot, &q0, goal, Settings::default()).unwrap();
/// let last = rr.by_ref().last().unwrap();
/// assert_eq!(rr.finish().unwrap().outcome, Outcome::Converged);
/// assert!(last.d_r3 <= 1e-4);
/// ```
pub type ResolvedRate = JacobianController<ResolvedRateRule>;

impl ResolvedRate {
    /// Resolved-rate control from `q0` towards `reference` (a [`crate::Pose`] or any
    /// [`Reference`]).
    pub fn new(
        robot: Robot,
        q0: &Joints,
        reference: impl Reference + 'static,
        settings: Settings,
    ) -> Result<Self, crate::Error> {
        Self::build(robot, q0, Box::new(reference), settings, ResolvedRateRule)
    }
}
