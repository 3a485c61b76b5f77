//! The loop shared by the Jacobian controllers: error twist, update, shaping within the motion
//! limits, safety check, step.

use std::iter::FusedIterator;

use nalgebra::Vector6;

use super::{AbortReason, Controller, Finish, JointShaper, Outcome, Reference, Settings, Step};
use crate::metrics::pose_distance;
use crate::se3::adjoint;
use crate::{
    FactoredJacobian, Joints, Manipulability, ManipulabilityTracker, Pose, Result, Robot, Twist,
    check_joints,
};

/// An update rule: the joint step for the error twist ξ at a configuration with body
/// Jacobian J and its manipulability.
pub trait Rule {
    /// Δq for one tick (before it is shaped within the motion limits), or why there is none; `feedforward` is the tool displacement (a body twist) that keeps up with a moving
    /// reference over the tick, zero for a fixed goal.
    fn delta(
        &self,
        j: &FactoredJacobian,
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

/// Where the arm is: configuration, pose, manipulability, and the error to the goal.
#[derive(Debug, Clone, Copy)]
struct State {
    q: Joints,
    pose: Pose,
    desired: Pose,
    manipulability: Manipulability,
    xi: Twist,
    d_so3: f64,
    d_r3: f64,
}

impl State {
    /// The state at `q`, where tool0 is at `pose` with body Jacobian `jacobian`, for the goal
    /// `goal`.
    #[inline(always)]
    fn new(
        q: Joints,
        pose: Pose,
        jacobian: &FactoredJacobian,
        goal: &Pose,
        tracker: &mut ManipulabilityTracker,
    ) -> Self {
        let xi = Twist::log(&goal.inv_mul(&pose));
        let (d_so3, d_r3) = pose_distance(&pose, goal);
        Self {
            q,
            pose,
            desired: *goal,
            manipulability: tracker.measure(jacobian),
            xi,
            d_so3,
            d_r3,
        }
    }
}

/// A controller stepping the arm by a [`Rule`] towards a [`Reference`]; the concrete
/// controllers are this type with their rule ([`super::ResolvedRate`], …).
///
/// The rule is applied as soon as a state is known, while its Jacobian is at hand: each tick
/// executes the command computed at the end of the previous one and computes the next. The
/// command Δq is shaped into the joint speed, acceleration and jerk limits before the safety
/// checks see it, joint by joint: the raw velocity Δq/dt itself where it is a motion within the
/// limits, else the fastest approach to it that lands on it without overshoot, always keeping a
/// way to stop within the speed limit (without acceleration and jerk limits, a step faster than
/// the speed limit is scaled down as a whole). The run starts at rest and, once within its
/// tolerances, brakes to rest before it ends [`Outcome::Converged`].
pub struct JacobianController<R: Rule> {
    robot: Robot,
    reference: Box<dyn Reference>,
    settings: Settings,
    rule: R,
    state: State,
    /// The rule's Δq from `state` (before shaping), or why there is none.
    command: std::result::Result<Joints, AbortReason>,
    /// The commanded joint velocity and acceleration.
    shaper: JointShaper,
    /// The reference at the next tick, the goal `command` steers to.
    next_goal: Pose,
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
        settings.validate_for(&robot)?;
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
        let (pose, jacobian, _) = robot.fk_jacobian_and_floor_heights(q0);
        let state = State::new(*q0, pose, &jacobian, &reference.pose(0.0), &mut tracker);
        let next_goal = reference.pose(settings.dt);
        let feedforward = feedforward(&state, &next_goal, 0.0 < end);
        let command = rule.delta(
            &jacobian,
            &state.xi.to_vector(),
            &feedforward,
            &state.manipulability,
            &settings,
        );
        Ok(Self {
            robot,
            reference,
            settings,
            rule,
            state,
            command,
            shaper: JointShaper::at_rest(),
            next_goal,
            tracker,
            t: 0.0,
            steps: 0,
            budget: settings
                .max_steps
                .saturating_add((end / settings.dt).ceil() as usize),
            finish: None,
        })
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

    fn converged(&self) -> bool {
        self.t >= self.reference.end_time()
            && self.state.d_r3 <= self.settings.position_tolerance
            && self.state.xi.w.norm() <= self.settings.rotation_tolerance
    }
}

/// The reference's motion over the next tick, to `next` = g_d(t+dt), in the tool frame of
/// `state`: ζ = log(g_d(t)⁻¹ g_d(t+dt)) taken to the tool by Ad_{g⁻¹g_d}; zero unless the
/// reference is `moving`.
#[inline(always)]
fn feedforward(state: &State, next: &Pose, moving: bool) -> Vector6<f64> {
    if !moving {
        return Vector6::zeros();
    }
    let zeta = Twist::log(&state.desired.inv_mul(next)).to_vector();
    adjoint(&state.pose.inv_mul(&state.desired)) * zeta
}

impl<R: Rule> Iterator for JacobianController<R> {
    type Item = Step;

    fn next(&mut self) -> Option<Step> {
        if self.finish.is_some() {
            return None;
        }
        let converged = self.converged();
        if converged && self.shaper.is_at_rest(&self.settings.safety) {
            return self.stop(Outcome::Converged);
        }
        if self.steps >= self.budget {
            return self.stop(Outcome::StepBudget);
        }
        let s = &self.settings;
        // Within the tolerances: brake to rest.
        let raw = match self.command {
            _ if converged => Joints::zeros(),
            Ok(d) => d,
            Err(reason) => return self.stop(Outcome::Aborted { reason }),
        };
        let delta = self.shaper.shape(&raw, &s.safety, s.dt);
        let q = self.state.q + delta;
        let (pose, jacobian) = match s.safety.checked_kinematics(&self.robot, &q) {
            Ok(kinematics) => kinematics,
            Err(v) => return self.stop(Outcome::Aborted { reason: v.into() }),
        };
        let t = self.t + s.dt;
        let next = State::new(q, pose, &jacobian, &self.next_goal, &mut self.tracker);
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
        // The command for the next tick, towards the reference one tick further on.
        self.next_goal = self.reference.pose(t + s.dt);
        let moving = t < self.reference.end_time();
        let feedforward = feedforward(&next, &self.next_goal, moving);
        self.command = self.rule.delta(
            &jacobian,
            &next.xi.to_vector(),
            &feedforward,
            &next.manipulability,
            s,
        );
        self.state = next;
        self.t = t;
        self.steps += 1;
        Some(Step {
            t,
            q,
            qd: *self.shaper.velocity(),
            qdd: *self.shaper.acceleration(),
            pose: next.pose,
            xi: next.xi,
            d_so3: next.d_so3,
            d_r3: next.d_r3,
            manipulability: next.manipulability,
        })
    }
}

impl<R: Rule> FusedIterator for JacobianController<R> {}

impl<R: Rule + Send> Controller for JacobianController<R> {
    fn finish(&self) -> Option<Finish> {
        self.finish
    }
}
