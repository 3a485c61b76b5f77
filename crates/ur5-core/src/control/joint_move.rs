//! A joint-space move: the straight line from q₀ to q₁ in joint space, time-scaled so that it
//! starts and ends at rest: by the quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, or with acceleration and
//! jerk limits by Ruckig's time-optimal profile ([`super::profile`]).

use std::iter::FusedIterator;

use super::commanded::CommandedRun;
use super::profile::TimeLaw;
use super::{Controller, Finish, Reference, Settings, Step};
use crate::metrics::pose_distance;
use crate::{Error, Joints, Pose, Result, Robot, SafetyLimits, check_joints};

/// Peak of the quintic's velocity ds/dτ = 30τ² − 60τ³ + 30τ⁴, reached at τ = ½.
pub const QUINTIC_PEAK_VELOCITY: f64 = 15.0 / 8.0;

/// Peak of the quintic's |d²s/dτ²| = |60τ − 180τ² + 120τ³|: 10/√3, at τ = ½ ∓ √3/6.
pub const QUINTIC_PEAK_ACCELERATION: f64 = 5.773_502_691_896_258;

/// Peak of the quintic's |d³s/dτ³| = |60 − 360τ + 360τ²|: 60, at τ = 0 and 1.
pub const QUINTIC_PEAK_JERK: f64 = 60.0;

/// The shortest duration (s) of a quintic move by `distance` (rad, the largest joint's) within
/// the speed V, acceleration A and jerk J of `limits`: the peaks of its derivatives are
/// 15/8·D/T, (10/√3)·D/T² and 60·D/T³, so T = max(15/8·D/V, √((10/√3)·D/A), ∛(60·D/J)).
pub fn quintic_duration(distance: f64, limits: &SafetyLimits) -> f64 {
    let d = distance.abs();
    f64::max(
        QUINTIC_PEAK_VELOCITY * d / limits.max_joint_speed,
        f64::max(
            (QUINTIC_PEAK_ACCELERATION * d / limits.max_joint_acceleration).sqrt(),
            (QUINTIC_PEAK_JERK * d / limits.max_joint_jerk).cbrt(),
        ),
    )
}

/// The quintic time scaling s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ for τ in [0, 1] (clamped outside): s and
/// ds/dτ are 0 at τ = 0 and 1 at τ = 1, ds/dτ and d²s/dτ² are 0 at both ends.
pub fn quintic(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

/// The ramp (s) of a path that starts and stops at rest ([`super::StraightLine::with_ramp`]):
/// the time for a joint to speed up from rest to the speed limit V as the quintic σ(t/τ)
/// within the acceleration A and jerk J of `limits`, whose peaks are 15/8·V/τ and
/// (10/√3)·V/τ²: τ = max(15/8·V/A, √((10/√3)·V/J)); 0 with neither limit.
pub fn ramp_duration(limits: &SafetyLimits) -> f64 {
    let v = limits.max_joint_speed;
    f64::max(
        QUINTIC_PEAK_VELOCITY * v / limits.max_joint_acceleration,
        (QUINTIC_PEAK_ACCELERATION * v / limits.max_joint_jerk).sqrt(),
    )
}

/// A point-to-point move in joint space: q(t) = q₀ + s(t)·(q₁ − q₀), sampled every dt, the last
/// sample exactly at q₁, s running from 0 to 1 at rest at both ends.
///
/// Without acceleration and jerk limits, s is the quintic s(t/T) = 10τ³ − 15τ⁴ + 6τ⁵: the joint
/// velocity q̇ = (q₁ − q₀)·s′(t/T)/T peaks at 15/8 · |Δqᵢ|/T on joint i, so the duration is the
/// shortest whole number of ticks within the speed limit v_max (to rounding, a relative
/// 1e-12): T = n·dt, n = ⌈max(15/8 · maxᵢ|Δqᵢ| / v_max, dt) / dt⌉.
///
/// With an acceleration or a jerk limit, s is Ruckig's time-optimal jerk-limited profile from
/// rest to rest within V/D, A/D and J/D for D = maxᵢ|Δqᵢ| (so that every joint keeps V, A and
/// J, all on the straight line), held at 1 from its end to the next whole tick. (Should Ruckig
/// find none, the quintic of [`quintic_duration`], within all three limits.)
///
/// The finite differences of the samples, (Δq/dt, Δ²q/dt², Δ³q/dt³), are weighted means of
/// the continuous derivatives over the ticks they span, so they stay within the same limits.
///
/// Each sample passes [`crate::SafetyLimits::check_configuration`] (finite, joint limits, floor)
/// before it is yielded; the move does **not** stop near singularities (a joint-space move
/// passes through them harmlessly), it reports the manipulability in each [`Step`]. The errors
/// of a step (`xi`, `d_so3`, `d_r3`) are relative to the final pose fk(q₁). The run ends with
/// [`Outcome::Converged`](super::Outcome::Converged) after the last sample, or earlier with
/// [`Outcome::Aborted`](super::Outcome::Aborted) (a sample failed a check) or
/// [`Outcome::StepBudget`](super::Outcome::StepBudget) (more than `max_steps` ticks).
///
/// ```
/// use ur5_core::control::{Controller, JointMove, Outcome, Settings};
/// use ur5_core::{Joints, Robot};
///
/// let robot = Robot::ur5();
/// let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
/// let q1 = Joints::new(0.8, -1.0, 1.0, -1.5, -1.4, 0.4);
/// let mut mv = JointMove::new(robot, &q0, &q1, Settings::default()).unwrap();
/// let last = mv.by_ref().last().unwrap();
/// assert_eq!(mv.finish().unwrap().outcome, Outcome::Converged);
/// assert_eq!(last.q, q1);
/// assert!(last.d_r3 == 0.0 && last.d_so3 == 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct JointMove {
    q0: Joints,
    q1: Joints,
    goal: Pose,
    law: TimeLaw,
    run: CommandedRun,
}

impl JointMove {
    /// The move from `q0` to `q1`. Errors for a non-finite `q0` or `q1`, invalid `settings`
    /// ([`Settings::validate`]), or a `q1` outside the robot's joint limits
    /// ([`Error::InvalidSetting`] named `"q1"`, with the first offending joint value).
    pub fn new(robot: Robot, q0: &Joints, q1: &Joints, settings: Settings) -> Result<Self> {
        check_joints(q0, "q0")?;
        check_joints(q1, "q1")?;
        settings.validate_for(&robot)?;
        if let Some(i) = (0..6).find(|&i| !robot.limits()[i].contains(q1[i])) {
            return Err(Error::InvalidSetting {
                name: "q1",
                value: q1[i],
                requirement: "within the joint limits",
            });
        }
        let (law, ticks) = TimeLaw::for_move((q1 - q0).amax(), &settings.safety, settings.dt);
        let goal = robot.fk(q1);
        let errors = pose_distance(&robot.fk(q0), &goal);
        Ok(Self {
            q0: *q0,
            q1: *q1,
            goal,
            law,
            run: CommandedRun::new(robot, settings, ticks, q0, errors),
        })
    }

    /// The current joint angles (q₀ before the first step).
    pub fn q(&self) -> &Joints {
        &self.run.q
    }

    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.run.settings
    }

    /// The target configuration q₁.
    pub fn target(&self) -> &Joints {
        &self.q1
    }

    /// The final pose fk(q₁), which the errors of each step refer to.
    pub fn goal(&self) -> &Pose {
        &self.goal
    }

    /// The number of ticks n of the whole move.
    pub fn ticks(&self) -> usize {
        self.run.ticks
    }

    /// The duration T = n·dt of the whole move (s).
    pub fn duration(&self) -> f64 {
        self.run.duration()
    }

    /// The tool path of the move as a [`Reference`]: fk of the move's configuration at time
    /// t, for a Jacobian controller to follow instead of heading straight for the goal pose.
    pub fn tool_path(&self) -> JointPath {
        JointPath {
            robot: self.run.robot.clone(),
            q0: self.q0,
            q1: self.q1,
            law: self.law.clone(),
            duration: self.duration(),
        }
    }

    /// The configuration of tick `k` (0 ≤ k ≤ n): exactly q₁ at k = n.
    fn sample(&self, k: usize) -> Joints {
        let n = self.run.ticks;
        if k >= n {
            self.q1
        } else {
            self.q0 + (self.q1 - self.q0) * self.law.at_tick(k, n)
        }
    }
}

/// The tool path of a [`JointMove`]: g(t) = fk(q₀ + s(t)·(q₁ − q₀)) with the move's time law s,
/// g(t) = fk(q₁) from its end T on. A Jacobian controller following it moves the arm as the joint
/// move would (the same branch, the same clearance of singularities and of the floor) while
/// closing its own errors.
#[derive(Debug, Clone)]
pub struct JointPath {
    robot: Robot,
    q0: Joints,
    q1: Joints,
    law: TimeLaw,
    duration: f64,
}

impl JointPath {
    /// The joints at time `t`: q₀ + s(t)·(q₁ − q₀).
    fn joints(&self, t: f64) -> Joints {
        self.q0 + (self.q1 - self.q0) * self.law.progress(t)
    }
}

impl Reference for JointPath {
    fn pose(&self, t: f64) -> Pose {
        self.robot.fk(&self.joints(t))
    }

    fn end_time(&self) -> f64 {
        self.duration
    }

    fn joint_step(&self, t: f64, dt: f64) -> Option<Joints> {
        Some((self.q1 - self.q0) * (self.law.progress(t + dt) - self.law.progress(t)))
    }
}

impl Iterator for JointMove {
    type Item = Step;

    fn next(&mut self) -> Option<Step> {
        let (k, t) = self.run.next_tick()?;
        let q = self.sample(k);
        self.run.advance(k, q, &self.goal, t)
    }
}

impl FusedIterator for JointMove {}

impl Controller for JointMove {
    fn finish(&self) -> Option<Finish> {
        self.run.finish
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_ends_and_peak() {
        assert_eq!(quintic(0.0), 0.0);
        assert_eq!(quintic(1.0), 1.0);
        assert_eq!(quintic(0.5), 0.5);
        assert_eq!(quintic(-1.0), 0.0);
        assert_eq!(quintic(2.0), 1.0);
        // ds/dτ at τ = ½ by a central difference.
        let h = 1e-6;
        let peak = (quintic(0.5 + h) - quintic(0.5 - h)) / (2.0 * h);
        assert!((peak - QUINTIC_PEAK_VELOCITY).abs() < 1e-8, "{peak}");
    }
}
