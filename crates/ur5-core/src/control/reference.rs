//! Goals that may move: a fixed pose, a straight tool path or a polyline followed in time.

use nalgebra::{Rotation3, Vector3};

use crate::se3::{exp_so3, log_so3, validate_pose};
use crate::{Error, Pose, Result};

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

/// A polyline tool path at constant speed with a fixed orientation: the position runs along
/// straight edges between the corners c₀, c₁, … at `speed`, turning sharply at each corner,
/// r = c_k + (s − s_k)(c_{k+1} − c_k)/‖c_{k+1} − c_k‖ at arc length s in edge k
/// (s_k ≤ s ≤ s_{k+1}), s = min(speed·t, L) for the total length L; the rotation is the same
/// throughout.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    corners: Vec<Vector3<f64>>,
    /// Arc length at each corner, from 0 to the total length.
    lengths: Vec<f64>,
    rotation: Rotation3<f64>,
    speed: f64,
}

impl Polyline {
    /// The path through `corners` (at least two, finite) with the fixed `rotation` at `speed`
    /// (m/s). Repeated consecutive corners are kept (a zero-length edge takes no time).
    pub fn new(corners: Vec<Vector3<f64>>, rotation: Rotation3<f64>, speed: f64) -> Result<Self> {
        crate::error::check_positive(&[("speed", speed)])?;
        if corners.len() < 2 {
            return Err(Error::Outline {
                line: None,
                problem: format!("{} points, a path needs at least two", corners.len()),
            });
        }
        if let Some(i) = corners
            .iter()
            .position(|c| !c.iter().all(|x| x.is_finite()))
        {
            return Err(Error::Outline {
                line: None,
                problem: format!("point {} is not finite: {:?}", i + 1, corners[i].as_slice()),
            });
        }
        let rotation = validate_pose(
            &Pose::from_parts(Vector3::zeros().into(), rotation),
            "rotation",
        )?
        .rotation;
        let mut lengths = Vec::with_capacity(corners.len());
        let mut total = 0.0;
        lengths.push(0.0);
        for edge in corners.windows(2) {
            total += (edge[1] - edge[0]).norm();
            lengths.push(total);
        }
        Ok(Self {
            corners,
            lengths,
            rotation,
            speed,
        })
    }

    /// The corners, in order.
    pub fn corners(&self) -> &[Vector3<f64>] {
        &self.corners
    }

    /// The fixed orientation.
    pub fn rotation(&self) -> &Rotation3<f64> {
        &self.rotation
    }

    /// The total length L (m).
    pub fn length(&self) -> f64 {
        self.lengths.last().copied().unwrap_or(0.0)
    }

    /// The tool speed (m/s).
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The same path at another speed.
    pub fn with_speed(&self, speed: f64) -> Result<Self> {
        Self::new(self.corners.clone(), self.rotation, speed)
    }

    /// The position at arc length `s` (clamped to [0, L]).
    pub fn point_at(&self, s: f64) -> Vector3<f64> {
        let s = s.clamp(0.0, self.length());
        let k = self.edge_at(s);
        let edge = self.lengths[k + 1] - self.lengths[k];
        if edge <= 0.0 {
            return self.corners[k];
        }
        let f = (s - self.lengths[k]) / edge;
        self.corners[k].lerp(&self.corners[k + 1], f)
    }

    /// The edge that arc length `s` lies on: k for s_k ≤ s < s_{k+1} (the last edge at L).
    pub fn edge_at(&self, s: f64) -> usize {
        self.lengths
            .partition_point(|&l| l <= s)
            .clamp(1, self.corners.len() - 1)
            - 1
    }

    /// The distance from `p` to the nearest point of the path (m).
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        self.corners
            .windows(2)
            .map(|e| segment_distance(p, &e[0], &e[1]))
            .fold(f64::INFINITY, f64::min)
    }
}

/// The distance from `p` to the segment from `a` to `b`.
fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let f = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * f)).norm()
}

impl Reference for Polyline {
    fn pose(&self, t: f64) -> Pose {
        Pose::from_parts(self.point_at(self.speed * t).into(), self.rotation)
    }

    fn end_time(&self) -> f64 {
        self.length() / self.speed
    }
}
