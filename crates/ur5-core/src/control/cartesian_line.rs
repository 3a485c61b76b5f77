//! A tool path followed by analytic inverse kinematics at every tick: any [`Reference`]
//! ([`IkFollower`]), and the straight line of the `ik` method's vertical moves
//! ([`CartesianLine`]).

use std::iter::FusedIterator;

use super::joint_move::{commanded_step, whole_ticks};
use super::{AbortReason, Finish, Outcome, Reference, Settings, Step, StraightLine};
use crate::se3::validate_pose;
use crate::{Error, Joints, ManipulabilityTracker, Pose, Result, Robot, check_joints};

/// A straight tool path from fk(q₀) to a goal pose: position along the segment, orientation
/// along the SO(3) geodesic ([`StraightLine`]), solved by analytic inverse kinematics at every
/// tick, each solution the one nearest the previous joints ([`Robot::ik_nearest`]).
///
/// **Timing.** At `speed` v and `angular_speed` ω the path takes T = max(‖r₁ − r₀‖/v, θ/ω), θ
/// the rotation angle between the end orientations. It is slowed down uniformly to the next
/// whole number of ticks, n = max(⌈T/dt⌉, 1) (less a relative 1e-12 of rounding), so the tool
/// moves at v·T/(n·dt) ≤ v (and turns at ω·T/(n·dt) ≤ ω) and tick k (1 ≤ k ≤ n) commands the
/// pose of [`line`](Self::line) at t = k·dt, the last one exactly the goal.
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
/// [`Outcome::Converged`] after the last sample, or earlier with [`Outcome::Aborted`] or
/// [`Outcome::StepBudget`] (more than `max_steps` ticks).
///
/// ```
/// use ur5_core::control::{CartesianLine, Outcome, Settings};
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
    robot: Robot,
    path: P,
    to: Pose,
    settings: Settings,
    ticks: usize,
    q: Joints,
    d_so3: f64,
    d_r3: f64,
    steps: usize,
    finish: Option<Finish>,
    tracker: ManipulabilityTracker,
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
        settings.validate()?;
        let to = validate_pose(to, "to")?;
        let from = robot.fk(q0);
        let line = StraightLine::new(&from, &to, speed, angular_speed)?;
        let dt = settings.dt;
        let duration = line.duration();
        let ticks = whole_ticks(duration / dt);
        let slow_down = duration / (ticks as f64 * dt);
        let line = if slow_down > 0.0 && slow_down.is_finite() {
            // Retimed to `ticks` ticks; keep the given speeds if the product underflows.
            StraightLine::new(&from, &to, speed * slow_down, angular_speed * slow_down)
                .unwrap_or(line)
        } else {
            line
        };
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
        settings.validate()?;
        let end = path.end_time();
        if !(end.is_finite() && end >= 0.0) {
            return Err(Error::InvalidSetting {
                name: "path end time",
                value: end,
                requirement: "finite and not negative",
            });
        }
        let to = validate_pose(&path.pose(end), "path end")?;
        Ok(Self {
            robot,
            ticks: whole_ticks(end / settings.dt),
            path,
            to,
            settings,
            q: *q0,
            d_so3: 0.0,
            d_r3: 0.0,
            steps: 0,
            finish: None,
            tracker: ManipulabilityTracker::new(),
        })
    }

    /// The path being followed.
    pub fn path(&self) -> &P {
        &self.path
    }

    /// How the run ended, once the iterator has returned `None`.
    pub fn finish(&self) -> Option<Finish> {
        self.finish
    }

    /// The current joint angles (q₀ before the first step).
    pub fn q(&self) -> &Joints {
        &self.q
    }

    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The goal pose, the last sample.
    pub fn goal(&self) -> &Pose {
        &self.to
    }

    /// The number of ticks n of the whole path.
    pub fn ticks(&self) -> usize {
        self.ticks
    }

    /// The duration n·dt of the whole path (s).
    pub fn duration(&self) -> f64 {
        self.ticks as f64 * self.settings.dt
    }

    /// Ends the run with `outcome`; returns `None` for `next` to pass on.
    fn stop(&mut self, outcome: Outcome) -> Option<Step> {
        self.finish = Some(Finish {
            outcome,
            d_so3: self.d_so3,
            d_r3: self.d_r3,
            steps: self.steps,
        });
        None
    }

    fn abort(&mut self, reason: AbortReason) -> Option<Step> {
        self.stop(Outcome::Aborted { reason })
    }
}

impl<P: Reference> Iterator for IkFollower<P> {
    type Item = Step;

    fn next(&mut self) -> Option<Step> {
        if self.finish.is_some() {
            return None;
        }
        if self.steps >= self.ticks {
            return self.stop(Outcome::Converged);
        }
        let s = self.settings;
        if self.steps >= s.max_steps {
            return self.stop(Outcome::StepBudget);
        }
        let k = self.steps + 1;
        let t = k as f64 * s.dt;
        let desired = if k >= self.ticks {
            self.to
        } else {
            self.path.pose(t)
        };
        let q = match self.robot.ik_nearest(&desired, &self.q) {
            Ok(Some(solution)) => solution.q,
            Ok(None) | Err(_) => return self.abort(AbortReason::Unreachable { t }),
        };
        let delta = q - self.q;
        let joint = delta.iamax();
        if delta[joint].abs() > s.safety.max_joint_speed * s.dt {
            return self.abort(AbortReason::BranchJump {
                joint: joint + 1,
                delta: delta[joint],
            });
        }
        match commanded_step(
            &self.robot,
            &s,
            &mut self.tracker,
            (&self.q, q),
            &desired,
            t,
        ) {
            Ok(step) => {
                self.q = q;
                self.d_so3 = step.d_so3;
                self.d_r3 = step.d_r3;
                self.steps = k;
                Some(step)
            }
            Err(reason) => self.abort(reason),
        }
    }
}

impl<P: Reference> FusedIterator for IkFollower<P> {}
