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

/// What an update rule sees at a tick: the configuration, its body Jacobian and
/// manipulability, the error twist to the reference and the reference's motion over the tick.
#[derive(Debug, Clone, Copy)]
pub struct RuleInput<'a> {
    /// The joint angles q.
    pub q: &'a Joints,
    /// The body Jacobian J_b at q, factored for its solves and products.
    pub jacobian: &'a FactoredJacobian,
    /// The error twist ξ = (log(g_d⁻¹ g))^∨ from the reference at this tick to the tool, (v, ω).
    pub xi: &'a Vector6<f64>,
    /// The tool displacement (a body twist) that keeps up with a moving reference over the
    /// next tick, zero for a fixed goal.
    pub feedforward: &'a Vector6<f64>,
    /// The manipulability of J_b.
    pub manipulability: &'a Manipulability,
}

/// An update rule: the joint step of a tick from what the controller sees ([`RuleInput`]).
///
/// Implement it to run a control law of your own with the stepper of the built-in ones (the
/// shaping into the motion limits, the safety checks, the [`Step`]s and the [`Finish`]); build
/// the controller with [`JacobianController::with_rule`]. A rule may keep state across ticks.
///
/// ```
/// use ur5_core::control::{
///     AbortReason, Controller, JacobianController, Outcome, Rule, RuleInput, Settings,
/// };
/// use ur5_core::{Joints, Robot};
///
/// /// Resolved rate at half the gain.
/// struct Gentle;
///
/// impl Rule for Gentle {
///     fn delta(&mut self, input: &RuleInput<'_>, s: &Settings) -> Result<Joints, AbortReason> {
///         let b = input.xi * (-0.5 * s.gain * s.dt) + input.feedforward;
///         input.jacobian.solve(&b).ok_or(AbortReason::NonFinite)
///     }
/// }
///
/// let robot = Robot::ur5();
/// let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
/// let goal = robot.fk(&Joints::new(0.5, -1.0, 1.0, -1.5, -1.4, 0.4));
/// let mut c = JacobianController::with_rule(robot, &q0, goal, Settings::default(), Gentle)?;
/// c.by_ref().for_each(drop);
/// assert_eq!(c.finish().unwrap().outcome, Outcome::Converged);
/// # Ok::<(), ur5_core::Error>(())
/// ```
pub trait Rule {
    /// Δq for one tick (before it is shaped within the motion limits), or why there is none.
    fn delta(
        &mut self,
        input: &RuleInput<'_>,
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
    /// ξ as a 6-vector (v, ω), for the rule.
    xi_vector: Vector6<f64>,
    d_so3: f64,
    d_r3: f64,
}

impl State {
    /// What the rule sees at this state with its Jacobian and the feedforward of the tick.
    fn input<'a>(
        &'a self,
        jacobian: &'a FactoredJacobian,
        feedforward: &'a Vector6<f64>,
    ) -> RuleInput<'a> {
        RuleInput {
            q: &self.q,
            jacobian,
            xi: &self.xi_vector,
            feedforward,
            manipulability: &self.manipulability,
        }
    }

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
            xi_vector: xi.to_vector(),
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
    /// A controller driving the arm from `q0` towards `reference` (a [`Pose`] or any
    /// [`Reference`]) by `rule`, with the settings' limits and checks (see [`Rule`]).
    pub fn with_rule(
        robot: Robot,
        q0: &Joints,
        reference: impl Reference + 'static,
        settings: Settings,
        rule: R,
    ) -> Result<Self> {
        Self::build(robot, q0, Box::new(reference), settings, rule)
    }

    /// Validates everything and places the arm at `q0`.
    pub(crate) fn build(
        robot: Robot,
        q0: &Joints,
        reference: Box<dyn Reference>,
        settings: Settings,
        mut rule: R,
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
        let joint_step = reference.joint_step(0.0, settings.dt);
        let feedforward = feedforward(&state, &jacobian, &next_goal, 0.0 < end, joint_step);
        let command = rule.delta(&state.input(&jacobian, &feedforward), &settings);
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
/// `state`: ζ = log(g_d(t)⁻¹ g_d(t+dt)) taken to the tool by Ad_{g⁻¹g_d}, or J_b·Δq for a
/// joint path's `joint_step` Δq ([`Reference::joint_step`]); zero unless the reference is
/// `moving`.
#[inline(always)]
fn feedforward(
    state: &State,
    jacobian: &FactoredJacobian,
    next: &Pose,
    moving: bool,
    joint_step: Option<Joints>,
) -> Vector6<f64> {
    if !moving {
        return Vector6::zeros();
    }
    if let Some(dq) = joint_step {
        return jacobian.mul(&dq);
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
        let joint_step = self.reference.joint_step(t, s.dt);
        let feedforward = feedforward(&next, &jacobian, &self.next_goal, moving, joint_step);
        self.command = self.rule.delta(&next.input(&jacobian, &feedforward), s);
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
