//! Checking a path before any motion: following its samples by IK, each from the last, and
//! naming the points where the arm would jump branches, meet the floor, come near a singularity
//! or pass the joint-speed limit, and, for a reference that `ik` commands tick by tick, the
//! acceleration or jerk limit.

use crate::control::commanded::{backward_differences, motion_limit_passed};
use crate::control::{AbortReason, Method, MotionQuantity, Reference, Trajectory, tick_times};
use crate::error::short;
use crate::safety::SafetyLimits;
use crate::{Error, Joints, ManipulabilityTracker, Pose, Result, Robot};

/// Largest joint step (rad) between two samples of a path check that still follows one IK
/// branch; a larger one is a jump to another branch, which no speed makes smooth.
pub(crate) const BRANCH_JUMP: f64 = 0.5;

/// What [`walk`] found: the points (1-based, as the samples name them) where a sample is out of
/// reach, blocked (a branch jump, below the floor, near a singularity), too fast for the speed
/// limit or past the acceleration or jerk limit, the slack min v_max·Δt / max|Δq| over
/// the samples (below 1 where a joint is too fast), and the configuration at the last sample.
#[derive(Debug, Clone)]
pub(crate) struct Walk {
    unreachable: Vec<usize>,
    blocked: Vec<usize>,
    too_fast: Vec<usize>,
    /// Where commanding each sample as a tick of its Δt, from rest, and holding the last for
    /// one tick more (to rest), passes the acceleration or jerk limit (as `ik` commands a
    /// reference's ticks: [`crate::control::IkFollower`]; an outline's samples are no ticks,
    /// and its verdict reads none of this), and the first such tick's joint (1-based),
    /// quantity and value.
    past_motion_limit: Vec<usize>,
    first_motion_limit: Option<(usize, MotionQuantity, f64)>,
    slack: f64,
    /// The configuration reached at the last sample.
    pub(crate) last: Joints,
    /// The joint velocity and acceleration at the last sample by backward differences (zero
    /// before the first: a run starts at rest).
    qd: Joints,
    qdd: Joints,
}

/// Follows `samples` (a tool0 goal, the time Δt from the last sample, the number of the point
/// it belongs to) by IK from `q0`: each sample must have a solution near the last (no jump of
/// [`BRANCH_JUMP`]), within the limits, above the floor and clear of singularities; it is too
/// fast where a joint turns by more than v_max·Δt, past a motion limit where the joints'
/// backward differences over the Δt pass the acceleration or jerk limit, there or at the tick
/// that holds the last sample's joints (the next segment starts at rest).
pub(crate) fn walk(
    robot: &Robot,
    safety: &SafetyLimits,
    q0: &Joints,
    samples: impl Iterator<Item = (Pose, f64, usize)>,
) -> Result<Walk> {
    let mut tracker = ManipulabilityTracker::new();
    let mut walk = Walk {
        unreachable: Vec::new(),
        blocked: Vec::new(),
        too_fast: Vec::new(),
        past_motion_limit: Vec::new(),
        first_motion_limit: None,
        slack: f64::INFINITY,
        last: *q0,
        qd: Joints::zeros(),
        qdd: Joints::zeros(),
    };
    let mut last_tick = None;
    for (goal, dt, point) in samples {
        last_tick = Some((dt, point));
        let q = walk.last;
        let ok = match robot.ik_nearest(&goal, &q)? {
            None => {
                walk.unreachable.push(point);
                continue;
            }
            Some(next) if (next.q - q).amax() <= BRANCH_JUMP => {
                let step = (next.q - q).amax();
                walk.slack = walk.slack.min(safety.max_joint_speed * dt / step);
                if step > safety.max_joint_speed * dt {
                    walk.too_fast.push(point);
                }
                walk.command(&next.q, dt, point, safety);
                safety
                    .checked_kinematics(robot, &next.q)
                    .is_ok_and(|(_, j)| safety.check_manipulability(&tracker.measure(&j)).is_ok())
            }
            _ => false,
        };
        if !ok {
            walk.blocked.push(point);
        }
    }
    // The run ends at the last sample and the next segment starts at rest: the tick after it
    // holds the joints.
    if let Some((dt, point)) = last_tick {
        let held = walk.last;
        walk.command(&held, dt, point, safety);
    }
    Ok(walk)
}

/// The samples of following `reference` at the ticks k·`dt` of a controller, the last at its
/// end ([`Trajectory::end_time`]), each numbered by the sample (1-based) that starts the
/// interval (tₖ, tₖ₊₁] holding it (the step to a tick on a sample's time belongs to the edge
/// that ends there). Refuses a reference longer than `cap` ticks before any is sampled
/// ([`Error::TooManySteps`], naming `segment`).
pub(crate) fn reference_samples<'a>(
    reference: &'a Trajectory,
    dt: f64,
    cap: usize,
    segment: &'static str,
) -> Result<impl Iterator<Item = (Pose, f64, usize)> + 'a> {
    let end = reference.end_time();
    if end / dt > cap as f64 {
        return Err(Error::TooManySteps {
            ticks: end / dt,
            cap,
            segment,
            segment_ticks: end / dt,
            cause: format!(
                "dt = {} s and the reference's duration of {} s",
                short(dt),
                short(end)
            ),
        });
    }
    let times = reference.times();
    let number = move |t: f64| {
        times
            .partition_point(|&tk| tk < t)
            .clamp(1, times.len().saturating_sub(1).max(1))
    };
    Ok(tick_times(end, dt).map(move |t| (reference.pose(t), dt, number(t))))
}

/// `x > 0` rounded down to `digits` significant digits, so that the printed figure still holds
/// as a bound below.
pub(crate) fn floor_to_digits(x: f64, digits: i32) -> f64 {
    let unit = 10f64.powi(x.log10().floor() as i32 - digits + 1);
    (x / unit).floor() * unit
}

/// `x > 0` rounded up to `digits` significant digits, so that the printed figure still holds
/// as a bound above.
fn ceil_to_digits(x: f64, digits: i32) -> f64 {
    let unit = 10f64.powi(x.log10().floor() as i32 - digits + 1);
    (x / unit).ceil() * unit
}

impl Walk {
    /// Commands `q` as the tick `dt` after the last: its backward differences from the last
    /// tick become the state, and `point` is noted where they pass the acceleration or jerk
    /// limit.
    fn command(&mut self, q: &Joints, dt: f64, point: usize, safety: &SafetyLimits) {
        let [qd, qdd, jerk] = backward_differences((&self.last, &self.qd, &self.qdd), q, dt);
        if let Some(AbortReason::MotionLimit {
            joint,
            quantity,
            value,
        }) = motion_limit_passed(q, [&qdd, &jerk], safety, dt)
        {
            self.past_motion_limit.push(point);
            self.first_motion_limit
                .get_or_insert((joint, quantity, value));
        }
        (self.qd, self.qdd) = (qd, qdd);
        self.last = *q;
    }

    /// `Ok` if no sample failed, else [`Error::OutlineUnreachable`] naming the points: the
    /// ones out of reach if any, else the blocked ones, else the too fast ones with
    /// `too_fast(slack)` as the reason.
    pub(crate) fn verdict(self, too_fast: impl FnOnce(f64) -> String) -> Result<Self> {
        let (mut points, reason) = if !self.unreachable.is_empty() {
            (self.unreachable, "out of reach".to_owned())
        } else if !self.blocked.is_empty() {
            (
                self.blocked,
                "the edge that starts here needs a branch jump, goes below the floor or near a singularity"
                    .to_owned(),
            )
        } else if !self.too_fast.is_empty() {
            (self.too_fast, too_fast(self.slack))
        } else {
            return Ok(self);
        };
        points.sort_unstable();
        points.dedup();
        Err(Error::OutlineUnreachable { points, reason })
    }

    /// [`Walk::verdict`] of a reference at its own timing, as
    /// [`Error::ReferenceUnreachable`] naming its samples: too fast names how many times slower
    /// it keeps the speed limit. Followed by [`Method::Ik`], which commands every tick's joints
    /// as the reference times them, the samples past the acceleration or jerk limit are refused
    /// too, with the first one's joint and need (the Jacobian methods keep to those limits by
    /// following behind).
    pub(crate) fn reference_verdict(self, safety: &SafetyLimits, method: Method) -> Result<Self> {
        let walk = self
            .verdict(|slack| {
                format!(
                    "at its timing a joint would pass the speed limit of {} rad/s ({} times slower keeps it)",
                    short(safety.max_joint_speed),
                    short(ceil_to_digits(1.0 / slack, 3)),
                )
            })
            .map_err(as_reference)?;
        let Some((joint, quantity, value)) =
            walk.first_motion_limit.filter(|_| method == Method::Ik)
        else {
            return Ok(walk);
        };
        let mut samples = walk.past_motion_limit;
        samples.dedup();
        Err(Error::ReferenceUnreachable {
            samples,
            reason: format!(
                "at its timing ik would command {quantity} {} {unit} at joint {joint}, above the \
                 limit of {} {unit} (start and end it at rest, give it more time, or follow it by \
                 rr, tj or dls, which keep to the limits)",
                short(value.abs()),
                short(safety.limit_of(quantity)),
                unit = quantity.unit(),
            ),
        })
    }
}

/// An outline's [`Error::OutlineUnreachable`] of a reference's samples as
/// [`Error::ReferenceUnreachable`]; any other error as it is.
pub(crate) fn as_reference(e: Error) -> Error {
    match e {
        Error::OutlineUnreachable { points, reason } => Error::ReferenceUnreachable {
            samples: points,
            reason,
        },
        e => e,
    }
}
