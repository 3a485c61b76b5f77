//! Goals that may move: a fixed pose, a straight tool path or a polyline followed in time.

use nalgebra::{Rotation3, Vector3};

use crate::se3::{Twist, exp_so3, log_so3, validate_pose};
use crate::{Error, Pose, Result};

/// A desired tool0 pose as a function of time, reached at [`end_time`](Reference::end_time).
///
/// A controller converges only at or after the end time, within its tolerances of
/// `pose(t)`; before it, it follows the moving reference, its motion over each tick fed
/// forward. Built in: a fixed [`Pose`], [`StraightLine`], [`Polyline`], [`Trajectory`] (sampled
/// poses) and [`super::JointPath`] (the tool path of a joint move); implement it for a path of
/// your own, here a circle of radius 5 cm in 10 s, from rest to rest as the joints' acceleration
/// limits need, tracked by resolved rate:
///
/// ```
/// use std::f64::consts::TAU;
/// use ur5_core::control::{Controller, Outcome, Reference, ResolvedRate, Settings};
/// use ur5_core::nalgebra::Vector3;
/// use ur5_core::{Joints, Pose, Robot};
///
/// struct Circle {
///     centre: Pose,
///     radius: f64,
///     period: f64,
/// }
///
/// impl Reference for Circle {
///     fn pose(&self, t: f64) -> Pose {
///         let u = t.clamp(0.0, self.period) / self.period;
///         let angle = TAU * u * u * (3.0 - 2.0 * u);
///         let offset = Vector3::new(angle.cos() - 1.0, angle.sin(), 0.0) * self.radius;
///         Pose::from_parts((self.centre.translation.vector + offset).into(), self.centre.rotation)
///     }
///     fn end_time(&self) -> f64 {
///         self.period
///     }
/// }
///
/// let robot = Robot::ur5();
/// let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
/// let circle = Circle { centre: robot.fk(&q0), radius: 0.05, period: 10.0 };
/// let mut rr = ResolvedRate::new(robot, &q0, circle, Settings::default())?;
/// let worst = rr.by_ref().map(|step| step.d_r3).fold(0.0, f64::max);
/// assert_eq!(rr.finish().unwrap().outcome, Outcome::Converged);
/// assert!(worst < 1e-4, "{worst}");
/// # Ok::<(), ur5_core::Error>(())
/// ```
pub trait Reference: Send + Sync {
    /// The desired pose at time `t` (s).
    fn pose(&self, t: f64) -> Pose;
    /// When the reference stops moving (s); 0 for a fixed goal.
    fn end_time(&self) -> f64 {
        0.0
    }
    /// The joints' motion q(t + dt) − q(t) over the tick from `t` of a reference that is a
    /// joint path's ([`super::JointPath`]); `None` (the default) for any other. With it the
    /// feedforward is the body twist J_b·Δq, which the rules' J_b⁻¹ turns back into Δq
    /// exactly; from the poses alone, ζ = log(g(t)⁻¹g(t+dt)), J_b⁻¹ζ misses Δq by the
    /// second-order term of the exponential, about |Δq|² a tick (BENCHMARKS.md, "fifth session").
    fn joint_step(&self, _t: f64, _dt: f64) -> Option<crate::Joints> {
        None
    }
}

impl Reference for Pose {
    fn pose(&self, _t: f64) -> Pose {
        *self
    }
}

/// The progress s(t) ∈ [0, 1] of a motion that cruises at 1/T per second between a start and
/// a stop ramp of τ seconds each (T = `cruise`, τ = `ramp`): its rate is
/// ṡ = (σ(t/τ) − σ((t − T)/τ))/T with the quintic σ ([`super::quintic`]), rising from rest
/// and falling back to it, so that s(t) = (R(t) − R(t − T))/T with R(t) = ∫₀ᵗ σ(u/τ) du
/// = τ·(5/2 x⁴ − 3x⁵ + x⁶) for x = t/τ ≤ 1 and τ/2 + (t − τ) beyond. It reaches 1 at T + τ;
/// τ = 0 is the constant rate s = min(t/T, 1).
pub(crate) fn ramped_progress(t: f64, cruise: f64, ramp: f64) -> f64 {
    if cruise <= 0.0 || t >= cruise + ramp {
        return 1.0;
    }
    let ramp_integral = |t: f64| {
        if t <= 0.0 {
            0.0
        } else if t >= ramp {
            t - 0.5 * ramp
        } else {
            let x = t / ramp;
            ramp * x * x * x * x * (2.5 + x * (-3.0 + x))
        }
    };
    ((ramp_integral(t) - ramp_integral(t - cruise)) / cruise).clamp(0.0, 1.0)
}

/// A straight tool path: position along the segment, orientation along the SO(3) geodesic,
/// both at the same rate, r(t) = r₀ + s(r₁ − r₀) and R(t) = R₀ exp(s log(R₀ᵀR₁)), where s
/// cruises at 1/T per second, T the longer of ‖r₁ − r₀‖/speed and angle/angular_speed, between
/// a start and a stop ramp of τ seconds ([`StraightLine::with_ramp`]; none by default,
/// s = min(t/T, 1)). The path takes T + τ.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StraightLine {
    from: Pose,
    to: Pose,
    cruise: f64,
    ramp: f64,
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
            cruise: (distance / speed).max(angle / angular_speed),
            ramp: 0.0,
        })
    }

    /// The same path starting from rest and stopping at rest over ramps of `ramp` seconds
    /// (0 for none; a ramp that is not finite and non-negative is taken as none): the tool
    /// speeds up as the quintic σ(t/τ) and slows down alike, its cruise unchanged.
    pub fn with_ramp(self, ramp: f64) -> Self {
        let ramp = if ramp.is_finite() && ramp > 0.0 {
            ramp
        } else {
            0.0
        };
        Self { ramp, ..self }
    }

    /// The same path, its cruise and ramps scaled to take `duration` seconds (unchanged unless
    /// `duration` is finite and positive and the path takes time).
    pub fn retimed(self, duration: f64) -> Self {
        let total = self.duration();
        let factor = duration / total;
        if !(factor.is_finite() && factor > 0.0 && total > 0.0) {
            return self;
        }
        Self {
            cruise: self.cruise * factor,
            ramp: self.ramp * factor,
            ..self
        }
    }

    /// The time the path takes, T + τ (s).
    pub fn duration(&self) -> f64 {
        self.cruise + self.ramp
    }

    /// The ramp τ (s).
    pub fn ramp(&self) -> f64 {
        self.ramp
    }
}

impl Reference for StraightLine {
    fn pose(&self, t: f64) -> Pose {
        let s = if self.ramp == 0.0 {
            // The constant rate, as it has always been computed.
            if self.cruise > 0.0 {
                (t / self.cruise).clamp(0.0, 1.0)
            } else {
                1.0
            }
        } else {
            ramped_progress(t, self.cruise, self.ramp)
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
        self.duration()
    }
}

/// A polyline tool path at constant speed with a fixed orientation: the position runs along
/// straight edges between the corners c₀, c₁, … at `speed`, turning sharply at each corner,
/// r = c_k + (s − s_k)(c_{k+1} − c_k)/‖c_{k+1} − c_k‖ at arc length s in edge k
/// (s_k ≤ s ≤ s_{k+1}), s = min(speed·t, L) for the total length L; the rotation is the same
/// throughout. With a ramp ([`Polyline::with_ramp`]) it stops instead at every corner where
/// it turns: each straight run between two such corners is a [`StraightLine`]'s timing,
/// from rest to rest.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Polyline {
    corners: Vec<Vector3<f64>>,
    /// Arc length at each corner, from 0 to the total length.
    lengths: Vec<f64>,
    rotation: Rotation3<f64>,
    speed: f64,
    ramp: f64,
    /// The arc lengths where the path turns, from 0 to the total length (the ends of its
    /// straight runs).
    turns: Vec<f64>,
}

/// Largest angle (rad) between two edges' directions at a corner the path does not stop at.
const STRAIGHT_ON: f64 = 1e-9;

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
        let turns = turns(&corners, &lengths);
        Ok(Self {
            corners,
            lengths,
            rotation,
            speed,
            ramp: 0.0,
            turns,
        })
    }

    /// The same path stopping at every corner where it turns, each straight run from rest to
    /// rest over ramps of `ramp` seconds ([`StraightLine::with_ramp`]; 0 for none, the
    /// constant speed turning sharply at the corners).
    pub fn with_ramp(&self, ramp: f64) -> Self {
        let ramp = if ramp.is_finite() && ramp > 0.0 {
            ramp
        } else {
            0.0
        };
        Self {
            ramp,
            ..self.clone()
        }
    }

    /// The same path, its speed and ramps scaled to take `duration` seconds (unchanged unless
    /// `duration` is finite and positive and the path takes time).
    pub fn retimed(&self, duration: f64) -> Result<Self> {
        let factor = self.end_time() / duration;
        if !(factor.is_finite() && factor > 0.0) {
            return Ok(self.clone());
        }
        Ok(self
            .with_speed(self.speed * factor)?
            .with_ramp(self.ramp / factor))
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

    /// The same path at another speed (its ramps kept).
    pub fn with_speed(&self, speed: f64) -> Result<Self> {
        Ok(Self::new(self.corners.clone(), self.rotation, speed)?.with_ramp(self.ramp))
    }

    /// The arc length reached at time `t`: speed·t, or with a ramp the ramped progress along
    /// the straight run that `t` falls in.
    fn arc_length_at(&self, t: f64) -> f64 {
        if self.ramp == 0.0 {
            return self.speed * t;
        }
        let mut start = 0.0;
        for run in self.turns.windows(2) {
            let cruise = (run[1] - run[0]) / self.speed;
            if t < start + cruise + self.ramp {
                return run[0] + (run[1] - run[0]) * ramped_progress(t - start, cruise, self.ramp);
            }
            start += cruise + self.ramp;
        }
        self.length()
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

/// The arc lengths of the path through `corners` (arc lengths `lengths`) where it turns by more
/// than [`STRAIGHT_ON`]: 0, every such corner, the total length.
fn turns(corners: &[Vector3<f64>], lengths: &[f64]) -> Vec<f64> {
    let mut turns = vec![0.0];
    let mut heading: Option<Vector3<f64>> = None;
    for (k, edge) in corners.windows(2).enumerate() {
        let Some(direction) = (edge[1] - edge[0]).try_normalize(0.0) else {
            continue;
        };
        if let Some(h) = heading
            && h.angle(&direction) > STRAIGHT_ON
        {
            turns.push(lengths[k]);
        }
        heading = Some(direction);
    }
    turns.push(lengths.last().copied().unwrap_or(0.0));
    turns
}

impl Reference for Polyline {
    fn pose(&self, t: f64) -> Pose {
        Pose::from_parts(self.point_at(self.arc_length_at(t)).into(), self.rotation)
    }

    fn end_time(&self) -> f64 {
        let runs = self.turns.len() - 1;
        self.length() / self.speed + runs as f64 * self.ramp
    }
}

/// A trajectory of sampled poses: the pose gₖ at time tₖ, and between two samples the SE(3)
/// geodesic g(t) = gₖ exp(s·ξ̂ₖ), ξₖ = log(gₖ⁻¹gₖ₊₁), s = (t − tₖ)/(tₖ₊₁ − tₖ) (a constant body
/// twist, the screw motion from one sample to the next); the first pose before t₀, the last
/// from the last time on, its end time.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Trajectory {
    times: Vec<f64>,
    poses: Vec<Pose>,
    /// ξₖ of each interval.
    twists: Vec<Twist>,
}

impl Trajectory {
    /// The trajectory through `poses` (at least one, rigid) at `times` (as many, finite, at
    /// least 0 and strictly increasing, in seconds from the start of the run).
    pub fn new(times: Vec<f64>, poses: Vec<Pose>) -> Result<Self> {
        let invalid = |requirement: &'static str, value: f64| Error::InvalidSetting {
            name: "trajectory times",
            value,
            requirement,
        };
        if times.len() != poses.len() || times.is_empty() {
            return Err(invalid(
                "as many as the poses, at least one",
                times.len() as f64,
            ));
        }
        if let Some(&t) = times.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
            return Err(invalid("finite and at least 0", t));
        }
        if let Some(pair) = times.windows(2).find(|w| w[1] <= w[0]) {
            return Err(invalid("strictly increasing", pair[1]));
        }
        let poses = poses
            .iter()
            .map(|g| validate_pose(g, "trajectory pose"))
            .collect::<Result<Vec<_>>>()?;
        let twists = poses
            .windows(2)
            .map(|w| Twist::log(&w[0].inv_mul(&w[1])))
            .collect();
        Ok(Self {
            times,
            poses,
            twists,
        })
    }

    /// The sample times (s).
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The sampled poses.
    pub fn poses(&self) -> &[Pose] {
        &self.poses
    }
}

impl Reference for Trajectory {
    fn pose(&self, t: f64) -> Pose {
        // The interval [tₖ, tₖ₊₁) holding t (k = 0 before t₀ is held at g₀ below).
        let k = self.times.partition_point(|&tk| tk <= t);
        if k == 0 {
            return self.poses[0];
        }
        if k == self.times.len() {
            return self.poses[k - 1];
        }
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let s = (t - t0) / (t1 - t0);
        self.poses[k - 1] * self.twists[k - 1].scale(s).exp()
    }

    fn end_time(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }
}
