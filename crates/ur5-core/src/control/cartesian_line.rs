//! A tool path followed by analytic inverse kinematics at every tick: any [`Reference`]
//! ([`IkFollower`]), and the straight line of the `ik` method's vertical moves
//! ([`CartesianLine`]).

use std::iter::FusedIterator;

use super::commanded::{CommandedRun, whole_ticks};
use super::{
    AbortReason, Controller, Finish, Reference, Settings, Step, StraightLine, ramp_duration,
};
use crate::se3::validate_pose;
use crate::{Error, Joints, Pose, Result, Robot, check_joints};

/// A straight tool path from fk(q₀) to a goal pose: position along the segment, orientation
/// along the SO(3) geodesic ([`StraightLine`]), solved by analytic inverse kinematics at every
/// tick, each solution the one nearest the previous joints ([`Robot::ik_nearest`]).
///
/// **Timing.** At `speed` v and `angular_speed` ω the path cruises for T = max(‖r₁ − r₀‖/v,
/// θ/ω), θ the rotation angle between the end orientations, between a start and a stop ramp
/// of τ = [`ramp_duration`] of the settings' limits (none without acceleration and jerk
/// limits), T + τ in all ([`StraightLine::with_ramp`]). It is slowed down uniformly to the next
/// whole number of ticks, n = max(⌈(T + τ)/dt⌉, 1) (less a relative 1e-12 of rounding), so the
/// tool moves at most at v (and turns at most at ω) and tick k (1 ≤ k ≤ n) commands the pose
/// of [`line`](Self::line) at t = k·dt, the last one exactly the goal.
///
/// **Stops.** Before a sample is yielded:
/// - if keeping the line would need a joint to move more than v_max·dt in one tick
///   (|Δqᵢ| > [`max_joint_speed`](crate::SafetyLimits::max_joint_speed)·dt, e.g. near the
///   shoulder or wrist singularity, where the nearest solution changes fast), the run aborts
///   with [`AbortReason::BranchJump`] naming the joint with the largest |Δqᵢ| (1-based) and
///   its Δqᵢ;
/// - the configuration must pass [`crate::SafetyLimits::check_configuration`] (finite, joint
///   limits, floor), else the run aborts with that reason;
/// - a sample with no inverse-kinematics solution within the joint limits (the wrist centre
///   too near the base axis or out of reach) aborts with [`AbortReason::Unreachable`].
///
/// The manipulability is reported, not checked: the branch-jump bound is what keeps the arm
/// away from singularities. The errors of a step (`xi`, `d_so3`, `d_r3`) are relative to the
/// line's pose at that tick (rounding-level, about 1e-12 and below), and so are those of the
/// [`Finish`] (the last yielded tick's, zero before the first). The run ends with
/// [`Outcome::Converged`](super::Outcome::Converged) after the last sample, or earlier with
/// [`Outcome::Aborted`](super::Outcome::Aborted) or
/// [`Outcome::StepBudget`](super::Outcome::StepBudget) (more than `max_steps` ticks).
///
/// ```
/// use ur5_core::control::{CartesianLine, Controller, Outcome, Settings};
/// use ur5_core::{Joints, Pose, Robot};
///
/// let robot = Robot::ur5();
/// let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
/// // 5 cm straight down at 0.1 m/s.
/// let goal = Pose::translation(0.0, 0.0, -0.05) * robot.fk(&q0);
/// let mut line = CartesianLine::new(robot, &q0, &goal, 0.1, 1.0, Settings::default()).unwrap();
/// let last = line.by_ref().last().unwrap();
/// assert_eq!(line.finish().unwrap().outcome, Outcome::Converged);
/// assert!(last.d_r3 < 1e-9 && last.d_so3 < 1e-9);
/// ```
pub type CartesianLine = IkFollower<StraightLine>;

/// A tool path given as a [`Reference`] (its pose at time t), solved by analytic inverse
/// kinematics at every tick, each solution the one nearest the previous joints
/// ([`Robot::ik_nearest`]): tick k (1 ≤ k ≤ n, n = max(⌈T/dt⌉, 1) for the path's end time T)
/// commands `path.pose(k·dt)`, the last one `path.pose(T)`. The stops, the errors and the
/// outcome are those described at [`CartesianLine`], the straight-line case.
#[derive(Debug, Clone)]
pub struct IkFollower<P: Reference> {
    path: P,
    to: Pose,
    run: CommandedRun,
}

impl CartesianLine {
    /// The path from fk(`q0`) to `to` (tool0 in base) at most at `speed` (m/s) and
    /// `angular_speed` (rad/s). Errors for a non-finite `q0`, a non-finite or non-rigid `to`,
    /// a speed that is not finite and positive, invalid `settings` ([`Settings::validate`]).
    pub fn new(
        robot: Robot,
        q0: &Joints,
        to: &Pose,
        speed: f64,
        angular_speed: f64,
        settings: Settings,
    ) -> Result<Self> {
        check_joints(q0, "q0")?;
        settings.validate_for(&robot)?;
        let to = validate_pose(to, "to")?;
        let from = robot.fk(q0);
        let line = StraightLine::new(&from, &to, speed, angular_speed)?
            .with_ramp(ramp_duration(&settings.safety));
        let dt = settings.dt;
        let line = line.retimed(whole_ticks(line.duration() / dt) as f64 * dt);
        let mut follower = Self::follow(robot, q0, line, settings)?;
        follower.to = to;
        Ok(follower)
    }

    /// The path as followed in time, retimed to the whole number of ticks: tick k commands
    /// `line().pose(k·dt)`.
    pub fn line(&self) -> &StraightLine {
        &self.path
    }
}

impl<P: Reference> IkFollower<P> {
    /// Follows `path` from `q0`. Errors for a non-finite `q0`, invalid `settings`, a path whose
    /// end time is not finite and non-negative or whose end pose is not a rigid transform.
    pub fn follow(robot: Robot, q0: &Joints, path: P, settings: Settings) -> Result<Self> {
        check_joints(q0, "q0")?;
        settings.validate_for(&robot)?;
        let end = path.end_time();
        if !(end.is_finite() && end >= 0.0) {
            return Err(Error::InvalidSetting {
                name: "path end time",
                value: end,
                requirement: "finite and not negative",
            });
        }
        let to = validate_pose(&path.pose(end), "path end")?;
        let ticks = whole_ticks(end / settings.dt);
        Ok(Self {
            path,
            to,
            run: CommandedRun::new(robot, settings, ticks, q0, (0.0, 0.0)),
        })
    }

    /// The path being followed.
    pub fn path(&self) -> &P {
        &self.path
    }

    /// The current joint angles (q₀ before the first step).
    pub fn q(&self) -> &Joints {
        &self.run.q
    }

    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.run.settings
    }

    /// The goal pose, the last sample.
    pub fn goal(&self) -> &Pose {
        &self.to
    }

    /// The number of ticks n of the whole path.
    pub fn ticks(&self) -> usize {
        self.run.ticks
    }

    /// The duration n·dt of the whole path (s).
    pub fn duration(&self) -> f64 {
        self.run.duration()
    }
}

impl<P: Reference> Iterator for IkFollower<P> {
    type Item = Step;

    fn next(&mut self) -> Option<Step> {
        let (k, t) = self.run.next_tick()?;
        let desired = if k >= self.run.ticks {
            self.to
        } else {
            self.path.pose(t)
        };
        let run = &mut self.run;
        let q = match run.robot.ik_nearest(&desired, &run.q) {
            Ok(Some(solution)) => solution.q,
            Ok(None) | Err(_) => return run.abort(AbortReason::Unreachable { t }),
        };
        let delta = q - run.q;
        let joint = delta.iamax();
        if delta[joint].abs() > run.settings.safety.max_joint_speed * run.settings.dt {
            return run.abort(AbortReason::BranchJump {
                joint: joint + 1,
                delta: delta[joint],
            });
        }
        run.advance(k, q, &desired, t)
    }
}

impl<P: Reference> FusedIterator for IkFollower<P> {}

impl<P: Reference> Controller for IkFollower<P> {
    fn finish(&self) -> Option<Finish> {
        self.run.finish
    }
}
