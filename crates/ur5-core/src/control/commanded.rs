//! What the controllers that command each tick's configuration themselves ([`JointMove`],
//! [`IkFollower`]) share: the run of ticks 1 to n, each configuration checked before it is
//! yielded; its motion-limit check is also the one a reference gets before any motion
//! (`task::walk`).
//!
//! [`JointMove`]: super::JointMove
//! [`IkFollower`]: super::IkFollower

use super::{AbortReason, Finish, MotionQuantity, Outcome, Settings, Step};
use crate::metrics::pose_distance;
use crate::{Joints, ManipulabilityTracker, Pose, Robot, SafetyLimits, Twist};

/// The whole number of ticks n ≥ 1 covering `ratio` = duration/dt: ⌈ratio⌉, less a relative
/// 1e-12 so that a ratio meant to be whole (2 s / 0.008 s = 250.00000000000003) is not
/// rounded up by one tick. The cast saturates: an absurdly long motion ends on the step budget.
pub(crate) fn whole_ticks(ratio: f64) -> usize {
    ((ratio * (1.0 - 1e-12)).ceil() as usize).max(1)
}

/// The times of a controller's ticks over a motion of `duration` (s) at the tick `dt`: k·dt for
/// k = 1 … n − 1 and `duration` itself at the last, n the whole ticks of duration/dt (at least
/// one, a ratio within 1e-12 of a whole number not rounded up): the times at which a controller
/// following a reference asks for it.
pub fn tick_times(duration: f64, dt: f64) -> impl Iterator<Item = f64> {
    let ticks = whole_ticks(duration / dt);
    (1..=ticks).map(move |k| if k == ticks { duration } else { k as f64 * dt })
}

/// A run of `ticks` commanded ticks: where the arm is, its errors at the last tick, how many
/// ticks were taken and how the run ended.
#[derive(Debug, Clone)]
pub(crate) struct CommandedRun {
    /// The arm.
    pub robot: Robot,
    /// The settings (dt, step budget, safety limits).
    pub settings: Settings,
    /// The number of ticks n of the whole run.
    pub ticks: usize,
    /// The current joint angles (q₀ before the first tick).
    pub q: Joints,
    /// The last tick's joint velocity and acceleration (zero before the first tick: the run
    /// starts at rest).
    qd: Joints,
    qdd: Joints,
    /// d_SO3 of the last tick (or the initial value).
    d_so3: f64,
    /// d_R3 of the last tick (or the initial value).
    d_r3: f64,
    /// Ticks taken.
    steps: usize,
    /// How the run ended, once it has.
    pub finish: Option<Finish>,
    /// The manipulability measures, tracked from tick to tick.
    tracker: ManipulabilityTracker,
}

impl CommandedRun {
    /// A run from `q0` of `ticks` ticks, with the errors (d_SO3, d_R3) that [`Finish`] reports
    /// before the first tick.
    pub fn new(
        robot: Robot,
        settings: Settings,
        ticks: usize,
        q0: &Joints,
        (d_so3, d_r3): (f64, f64),
    ) -> Self {
        Self {
            robot,
            settings,
            ticks,
            q: *q0,
            qd: Joints::zeros(),
            qdd: Joints::zeros(),
            d_so3,
            d_r3,
            steps: 0,
            finish: None,
            tracker: ManipulabilityTracker::new(),
        }
    }

    /// The duration n·dt of the whole run (s).
    pub fn duration(&self) -> f64 {
        self.ticks as f64 * self.settings.dt
    }

    /// The next tick k and its time k·dt, or `None` once the run has ended: after tick n
    /// ([`Outcome::Converged`]) or beyond `max_steps` ([`Outcome::StepBudget`]).
    pub fn next_tick(&mut self) -> Option<(usize, f64)> {
        if self.finish.is_some() {
            return None;
        }
        if self.steps >= self.ticks {
            return self.stop(Outcome::Converged);
        }
        if self.steps >= self.settings.max_steps {
            return self.stop(Outcome::StepBudget);
        }
        let k = self.steps + 1;
        Some((k, k as f64 * self.settings.dt))
    }

    /// Tick k, to `q` at time `t` with its errors to `desired`: the step once
    /// [`commanded_step`] has checked it, else `None` with the run aborted.
    pub fn advance(&mut self, k: usize, q: Joints, desired: &Pose, t: f64) -> Option<Step> {
        let s = &self.settings;
        let previous = (&self.q, &self.qd, &self.qdd);
        match commanded_step(&self.robot, s, &mut self.tracker, previous, q, desired, t) {
            Ok(step) => {
                self.q = q;
                self.qd = step.qd;
                self.qdd = step.qdd;
                self.d_so3 = step.d_so3;
                self.d_r3 = step.d_r3;
                self.steps = k;
                Some(step)
            }
            Err(reason) => self.abort(reason),
        }
    }

    /// Ends the run, aborted for `reason`; returns `None` for `next` to pass on.
    pub fn abort(&mut self, reason: AbortReason) -> Option<Step> {
        self.stop(Outcome::Aborted { reason })
    }

    /// Ends the run with `outcome` and the last tick's errors; returns `None`.
    fn stop<T>(&mut self, outcome: Outcome) -> Option<T> {
        self.finish = Some(Finish {
            outcome,
            d_so3: self.d_so3,
            d_r3: self.d_r3,
            steps: self.steps,
        });
        None
    }
}

/// The joint velocity, acceleration and jerk of a tick from `previous` (the joints, their
/// velocity and acceleration at the last tick) to `q`, `dt` later, by backward differences:
/// q̇ = (q − q₋)/dt, q̈ = (q̇ − q̇₋)/dt, jerk = (q̈ − q̈₋)/dt.
pub(crate) fn backward_differences(
    (previous, previous_qd, previous_qdd): (&Joints, &Joints, &Joints),
    q: &Joints,
    dt: f64,
) -> [Joints; 3] {
    let qd = (q - previous) / dt;
    let qdd = (qd - previous_qd) / dt;
    let jerk = (qdd - previous_qdd) / dt;
    [qd, qdd, jerk]
}

/// The first of the acceleration and jerk limits of `safety` that a tick of `dt` to `q` with
/// the acceleration `qdd` and `jerk` ([`backward_differences`]) passes, as the reason to stop
/// before it; `None` within both.
pub(crate) fn motion_limit_passed(
    q: &Joints,
    [qdd, jerk]: [&Joints; 2],
    safety: &SafetyLimits,
    dt: f64,
) -> Option<AbortReason> {
    // The rounding of the joints (16 ε |q| a sample) divided by dt² or dt³, on top of a
    // relative 1e-9, so that a motion at its limit is not stopped for rounding.
    let rounding = 16.0 * f64::EPSILON * (1.0 + q.amax());
    let limits = [
        (MotionQuantity::Acceleration, qdd, dt.powi(2)),
        (MotionQuantity::Jerk, jerk, dt.powi(3)),
    ];
    limits.into_iter().find_map(|(quantity, values, dt_power)| {
        let joint = values.iamax();
        let limit = safety.limit_of(quantity);
        (values[joint].abs() > limit * (1.0 + 1e-9) + rounding / dt_power).then_some(
            AbortReason::MotionLimit {
                joint: joint + 1,
                quantity,
                value: values[joint],
            },
        )
    })
}

/// The step of a controller that commands the configuration itself (a joint move, IK along a
/// path): from the `previous` joints, their velocity and acceleration to `q` at time `t`,
/// checked ([`crate::SafetyLimits::checked_kinematics`], [`motion_limit_passed`]), with the
/// errors to `desired` and the manipulability; why not, if a check fails or a value is not
/// finite.
fn commanded_step(
    robot: &Robot,
    s: &Settings,
    tracker: &mut ManipulabilityTracker,
    previous: (&Joints, &Joints, &Joints),
    q: Joints,
    desired: &Pose,
    t: f64,
) -> std::result::Result<Step, AbortReason> {
    let (pose, jacobian) = s.safety.checked_kinematics(robot, &q)?;
    let xi = Twist::log(&desired.inv_mul(&pose));
    let (d_so3, d_r3) = pose_distance(&pose, desired);
    let [qd, qdd, jerk] = backward_differences(previous, &q, s.dt);
    if let Some(reason) = motion_limit_passed(&q, [&qdd, &jerk], &s.safety, s.dt) {
        return Err(reason);
    }
    let finite = xi.to_vector().iter().all(|x| x.is_finite())
        && qdd.iter().all(|x| x.is_finite())
        && d_so3.is_finite()
        && d_r3.is_finite();
    if !finite {
        return Err(AbortReason::NonFinite);
    }
    Ok(Step {
        t,
        q,
        qd,
        qdd,
        pose,
        xi,
        d_so3,
        d_r3,
        manipulability: tracker.measure(&jacobian),
    })
}
