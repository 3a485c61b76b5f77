//! The loop shared by the Jacobian controllers: error twist, update, speed bound, safety check,
//! step.

use std::iter::FusedIterator;

use nalgebra::Vector6;

use super::{AbortReason, Finish, Outcome, Reference, Settings, Step};
use crate::lu::Lu6;
use crate::metrics::pose_distance;
use crate::se3::adjoint;
use crate::{
    Jacobian, Joints, Manipulability, ManipulabilityTracker, Pose, Result, Robot, Twist,
    check_joints,
};

/// An update rule: the joint step for the error twist ξ at a configuration with body
/// Jacobian J and its manipulability.
pub trait Rule {
    /// Δq for one tick (before the speed bound), or why there is none; `lu` factorises `j`,
    /// `feedforward` is the tool displacement (a body twist) that keeps up with a moving
    /// reference over the tick, zero for a fixed goal.
    fn delta(
        &self,
        j: &Jacobian,
        lu: &Lu6,
        xi: &Vector6<f64>,
        feedforward: &Vector6<f64>,
        m: &Manipulability,
        settings: &Settings,
    ) -> std::result::Result<Joints, AbortReason>;

    /// Whether a step below the singularity threshold aborts (it does unless the rule slows
    /// down near singularities by itself).
    fn aborts_near_singularity(&self) -> bool {
        true
    }
}

/// Where the arm is: configuration, pose, Jacobian, manipulability, and the error to the goal.
#[derive(Debug, Clone, Copy)]
struct State {
    q: Joints,
    pose: Pose,
    desired: Pose,
    jacobian: Jacobian,
    lu: Lu6,
    manipulability: Manipulability,
    xi: Twist,
    d_so3: f64,
    d_r3: f64,
}

impl State {
    /// The state at `q`, where tool0 is at `pose` with body Jacobian `jacobian`, for the goal
    /// `goal`.
    fn new(
        q: Joints,
        pose: Pose,
        jacobian: Jacobian,
        goal: &Pose,
        tracker: &mut ManipulabilityTracker,
    ) -> Self {
        let xi = Twist::log(&(goal.inverse() * pose));
        let (d_so3, d_r3) = pose_distance(&pose, goal);
        let lu = Lu6::new(&jacobian);
        Self {
            q,
            pose,
            desired: *goal,
            jacobian,
            lu,
            manipulability: tracker.measure(&jacobian, &lu),
            xi,
            d_so3,
            d_r3,
        }
    }
}

/// A controller stepping the arm by a [`Rule`] towards a [`Reference`]; the concrete
/// controllers are this type with their rule ([`super::ResolvedRate`], …).
pub struct JacobianController<R: Rule> {
    robot: Robot,
    reference: Box<dyn Reference>,
    settings: Settings,
    rule: R,
    state: State,
    tracker: ManipulabilityTracker,
    t: f64,
    steps: usize,
    /// `max_steps` beyond the ticks the reference takes.
    budget: usize,
    finish: Option<Finish>,
}

impl<R: Rule> JacobianController<R> {
    /// Validates everything and places the arm at `q0`.
    pub(crate) fn build(
        robot: Robot,
        q0: &Joints,
        reference: Box<dyn Reference>,
        settings: Settings,
        rule: R,
    ) -> Result<Self> {
        check_joints(q0, "q0")?;
        settings.validate()?;
        let end = reference.end_time();
        if !(end.is_finite() && end >= 0.0) {
            return Err(crate::Error::InvalidSetting {
                name: "reference end time",
                value: end,
                requirement: "finite and not negative",
            });
        }
        crate::se3::validate_pose(&reference.pose(0.0), "goal")?;
        crate::se3::validate_pose(&reference.pose(end), "goal")?;
        let mut tracker = ManipulabilityTracker::new();
        let (pose, jacobian) = robot.fk_and_body_jacobian(q0);
        let state = State::new(*q0, pose, jacobian, &reference.pose(0.0), &mut tracker);
        Ok(Self {
            robot,
            reference,
            settings,
            rule,
            state,
            tracker,
            t: 0.0,
            steps: 0,
            budget: settings
                .max_steps
                .saturating_add((end / settings.dt).ceil() as usize),
            finish: None,
        })
    }

    /// How the run ended, once the iterator has returned `None`.
    pub fn finish(&self) -> Option<Finish> {
        self.finish
    }

    /// The current joint angles.
    pub fn q(&self) -> &Joints {
        &self.state.q
    }

    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Ends the run with `outcome`; returns `None` for `next` to pass on.
    fn stop(&mut self, outcome: Outcome) -> Option<Step> {
        let s = &self.state;
        self.finish = Some(Finish {
            outcome,
            d_so3: s.d_so3,
            d_r3: s.d_r3,
            steps: self.steps,
        });
        None
    }

    /// The reference's motion over the next tick, to `next` = g_d(t+dt), in the tool frame:
    /// ζ = log(g_d(t)⁻¹ g_d(t+dt)) taken to the tool by Ad_{g⁻¹g_d}; zero once the reference has
    /// stopped.
    fn feedforward(&self, next: &Pose) -> Vector6<f64> {
        if self.t >= self.reference.end_time() {
            return Vector6::zeros();
        }
        let zeta = Twist::log(&(self.state.desired.inverse() * next)).to_vector();
        adjoint(&(self.state.pose.inverse() * self.state.desired)) * zeta
    }

    fn converged(&self) -> bool {
        self.t >= self.reference.end_time()
            && self.state.d_r3 <= self.settings.position_tolerance
            && self.state.xi.w.norm() <= self.settings.rotation_tolerance
    }
}

impl<R: Rule> Iterator for JacobianController<R> {
    type Item = Step;

    fn next(&mut self) -> Option<Step> {
        if self.finish.is_some() {
            return None;
        }
        if self.converged() {
            return self.stop(Outcome::Converged);
        }
        if self.steps >= self.budget {
            return self.stop(Outcome::StepBudget);
        }
        let s = &self.settings;
        let xi = self.state.xi.to_vector();
        // The reference at the next tick: the feedforward's target and the next state's goal.
        let t = self.t + s.dt;
        let goal = self.reference.pose(t);
        let feedforward = self.feedforward(&goal);
        let delta = match self.rule.delta(
            &self.state.jacobian,
            &self.state.lu,
            &xi,
            &feedforward,
            &self.state.manipulability,
            s,
        ) {
            Ok(d) => s.safety.limit_speed(&d, s.dt),
            Err(reason) => return self.stop(Outcome::Aborted { reason }),
        };
        let q = self.state.q + delta;
        let (pose, jacobian) = match s.safety.checked_kinematics(&self.robot, &q) {
            Ok(kinematics) => kinematics,
            Err(v) => return self.stop(Outcome::Aborted { reason: v.into() }),
        };
        let next = State::new(q, pose, jacobian, &goal, &mut self.tracker);
        if self.rule.aborts_near_singularity()
            && let Err(v) = s.safety.check_manipulability(&next.manipulability)
        {
            return self.stop(Outcome::Aborted { reason: v.into() });
        }
        if !(next.d_r3.is_finite() && next.d_so3.is_finite()) {
            return self.stop(Outcome::Aborted {
                reason: AbortReason::NonFinite,
            });
        }
        let qd = delta / s.dt;
        self.state = next;
        self.t = t;
        self.steps += 1;
        Some(Step {
            t,
            q,
            qd,
            pose: next.pose,
            xi: next.xi,
            d_so3: next.d_so3,
            d_r3: next.d_r3,
            manipulability: next.manipulability,
        })
    }
}

impl<R: Rule> FusedIterator for JacobianController<R> {}
