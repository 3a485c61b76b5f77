//! Goals that may move: a fixed pose, or a straight tool path followed in time.

use crate::se3::{exp_so3, log_so3, validate_pose};
use crate::{Pose, Result};

/// A desired tool0 pose as a function of time, reached at [`end_time`](Reference::end_time).
///
/// A controller converges only at or after the end time, within its tolerances of
/// `pose(t)`; before it, it follows the moving reference.
pub trait Reference: Send + Sync {
    /// The desired pose at time `t` (s).
    fn pose(&self, t: f64) -> Pose;
    /// When the reference stops moving (s); 0 for a fixed goal.
    fn end_time(&self) -> f64 {
        0.0
    }
}

impl Reference for Pose {
    fn pose(&self, _t: f64) -> Pose {
        *self
    }
}

/// A straight tool path: position along the segment, orientation along the SO(3) geodesic,
/// both at constant rate, r(t) = r₀ + s(r₁ − r₀) and R(t) = R₀ exp(s log(R₀ᵀR₁)) with
/// s = min(t/T, 1) and T the longer of ‖r₁ − r₀‖/speed and angle/angular_speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightLine {
    from: Pose,
    to: Pose,
    duration: f64,
}

impl StraightLine {
    /// The path from `from` to `to` at `speed` (m/s) and `angular_speed` (rad/s).
    pub fn new(from: &Pose, to: &Pose, speed: f64, angular_speed: f64) -> Result<Self> {
        let from = validate_pose(from, "from")?;
        let to = validate_pose(to, "to")?;
        crate::error::check_positive(&[("speed", speed), ("angular speed", angular_speed)])?;
        let distance = (to.translation.vector - from.translation.vector).norm();
        let angle = log_so3(&(from.rotation.inverse() * to.rotation)).norm();
        Ok(Self {
            from,
            to,
            duration: (distance / speed).max(angle / angular_speed),
        })
    }

    /// The time the path takes (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }
}

impl Reference for StraightLine {
    fn pose(&self, t: f64) -> Pose {
        let s = if self.duration > 0.0 {
            (t / self.duration).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let p = self
            .from
            .translation
            .vector
            .lerp(&self.to.translation.vector, s);
        let turn = log_so3(&(self.from.rotation.inverse() * self.to.rotation));
        Pose::from_parts(p.into(), self.from.rotation * exp_so3(&(turn * s)))
    }

    fn end_time(&self) -> f64 {
        self.duration
    }
}
