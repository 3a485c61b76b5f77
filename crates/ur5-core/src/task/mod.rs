//! Tasks built from controller segments: move-and-place ([`MovePlace`]) and tracing an
//! outline ([`Trace`]).
//!
//! A task plans its goals first (every goal reachable on one IK branch, above the floor, clear
//! of singularities) and then runs as an iterator of [`TaskStep`]s, one controller per
//! segment, each segment starting where the last one ended.

mod move_place;
mod outline;
mod summary;
mod trace;
mod walk;

pub use move_place::{
    DEFAULT_GOAL, GOAL_SEGMENTS, HOME_CLEARANCE, HomeRule, MovePlace, MovePlaceRun, Plan, SEGMENTS,
    SegmentReport, TRANSFER_SEGMENT, TRANSFER_TOLERANCE, UPRIGHT_POSTURE, VERTICAL_SEGMENTS,
    gripper_down, upright_home,
};
pub use outline::{
    MAX_OUTLINE_BYTES, MAX_OUTLINE_POINTS, Outline, Plane, trajectory_from_csv_str, tree,
};
pub use summary::{
    ErrorTable, GoalError, MovePlaceSummary, SegmentEnd, SegmentTable, stop_message,
};
pub use trace::{
    APPROACH_DISTANCE, CHECK_SPACING, OUTLINE_SEGMENT, TRACE_SEGMENTS, TRACE_SPEED, TREE_ORIGIN,
    Trace, TracePlan, TraceReport, TraceRun,
};

use crate::control::{
    CartesianLine, Controller, DampedLeastSquares, Damping, Finish, IkFollower, JointMove, Method,
    Outcome, Polyline, Reference, ResolvedRate, Settings, Step, StepSize, StraightLine, Trajectory,
    TransposeJacobian, quintic_duration, ramp_duration, whole_ticks,
};
use crate::error::short;
use crate::{Error, Joints, Pose, Result, Robot, SafetyLimits, wrap_angle};

/// How the Jacobian methods move between the configurations of a task (the segments that are
/// not straight lines).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum FreeMotion {
    /// Follow the tool path of the joint move between the configurations
    /// ([`crate::control::JointPath`]): the arm keeps the goals' branch and the joint move's
    /// clearance of singularities and of the floor.
    #[default]
    JointPath,
    /// Head straight for the next pose as a fixed goal, as the course project did: the path is
    /// whatever the controller makes of the error, and may pass singularities.
    Direct,
}

impl crate::Choice for FreeMotion {
    const WHAT: &'static str = "free motion";
    const ALL: &'static [Self] = &[Self::JointPath, Self::Direct];

    fn name(self) -> &'static str {
        match self {
            Self::JointPath => "joint-path",
            Self::Direct => "direct",
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Self::JointPath => {
                "along the joint move's tool path (keeps the branch and its clearances)"
            }
            Self::Direct => "straight for the next pose, as the course project did",
        }
    }
}
crate::choice::choice_words!(FreeMotion);

/// One tick of the task: the segment it belongs to and the controller's step (time from the
/// start of the task).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TaskStep {
    /// Segment index into [`SEGMENTS`].
    pub segment: usize,
    /// The step, `t` counted from the start of the task.
    pub step: Step,
}

/// What one segment of a task does.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub(crate) enum Motion {
    /// To a configuration: a joint move for `ik`; the Jacobian methods follow the joint
    /// move's tool path ([`crate::control::JointPath`]).
    Configuration(Joints),
    /// To a configuration and its tool0 pose: a joint move for `ik`; the Jacobian methods
    /// head for the pose as a fixed goal ([`FreeMotion::Direct`]).
    Direct(Joints, Pose),
    /// Along the straight line between two tool0 poses at `speed` (m/s).
    Line {
        /// Where the line starts.
        from: Pose,
        /// Where it ends.
        to: Pose,
        /// Tool speed (m/s).
        speed: f64,
    },
    /// Along a polyline of tool0 poses.
    Path(Polyline),
    /// Along a user's trajectory of tool0 poses, at its own timing.
    Trajectory(Trajectory),
}

/// The controller of one segment.
type Segment = Box<dyn Controller>;

/// The controller that drives `motion` from `q` by `method`. Lines and paths are moving
/// references for the Jacobian methods (transpose-Jacobian with Buss's adaptive step on them),
/// analytic IK at every tick for `ik`; the angular speed on a line is ten times its speed (per
/// second, in rad per m).
pub(crate) fn start_segment(
    robot: &Robot,
    method: Method,
    settings: &Settings,
    q: &Joints,
    motion: &Motion,
) -> Result<Segment> {
    let (robot, s) = (robot.clone(), *settings);
    Ok(match motion {
        Motion::Configuration(target) => {
            let q1 = nearest_turn(target, q, &robot);
            match method {
                Method::Ik => Box::new(JointMove::new(robot, q, &q1, s)?),
                _ => {
                    let path = JointMove::new(robot.clone(), q, &q1, with_headroom(s))?;
                    moving(robot, method, s, q, path.tool_path())?
                }
            }
        }
        Motion::Direct(target, goal) => match method {
            Method::Ik => {
                let q1 = nearest_turn(target, q, &robot);
                Box::new(JointMove::new(robot, q, &q1, s)?)
            }
            Method::ResolvedRate => Box::new(ResolvedRate::new(robot, q, *goal, s)?),
            Method::TransposeJacobian => {
                Box::new(TransposeJacobian::new(robot, q, *goal, s, StepSize::Fixed)?)
            }
            Method::DampedLeastSquares => Box::new(DampedLeastSquares::new(
                robot,
                q,
                *goal,
                s,
                Damping::default(),
            )?),
        },
        Motion::Line { from, to, speed } => {
            let speed = line_speed(&robot, method, &s, q, to, *speed);
            match method {
                Method::Ik => Box::new(CartesianLine::new(robot, q, to, speed, 10.0 * speed, s)?),
                _ => {
                    let line = StraightLine::new(from, to, speed, 10.0 * speed)?
                        .with_ramp(ramp_duration(&s.safety));
                    moving(robot, method, s, q, line)?
                }
            }
        }
        Motion::Path(path) => {
            let path = path.with_ramp(ramp_duration(&s.safety));
            match method {
                Method::Ik => Box::new(IkFollower::follow(robot, q, retimed(&path, s.dt)?, s)?),
                _ => moving(robot, method, s, q, path)?,
            }
        }
        Motion::Trajectory(reference) => match method {
            Method::Ik => Box::new(IkFollower::follow(robot, q, reference.clone(), s)?),
            _ => moving(robot, method, s, q, reference.clone())?,
        },
    })
}

/// The share of the speed, acceleration and jerk limits a joint path that a Jacobian method
/// follows is timed within, when it has acceleration or jerk limits: the rest is left to the
/// method's feedback on top of it.
pub const FEEDBACK_HEADROOM: f64 = 0.8;

/// `s` with its limits scaled by [`FEEDBACK_HEADROOM`] if it has acceleration or jerk limits;
/// `s` itself if not.
fn with_headroom(mut s: Settings) -> Settings {
    if !s.safety.limits_acceleration_or_jerk() {
        return s;
    }
    s.safety.max_joint_speed *= FEEDBACK_HEADROOM;
    s.safety.max_joint_acceleration *= FEEDBACK_HEADROOM;
    s.safety.max_joint_jerk *= FEEDBACK_HEADROOM;
    s
}

/// The speed a line of `method` from `q` to `to` runs at, at most `speed`: the
/// [`followable_speed`] within the settings' limits for `ik`, within the feedback's headroom of
/// them ([`with_headroom`]) for the Jacobian methods, whose reference it times.
fn line_speed(
    robot: &Robot,
    method: Method,
    s: &Settings,
    q: &Joints,
    to: &Pose,
    speed: f64,
) -> f64 {
    let limits = match method {
        Method::Ik => s.safety,
        _ => with_headroom(*s).safety,
    };
    followable_speed(robot, q, to, speed, &limits, s.dt)
}

/// Probes of [`followable_speed`] before it settles for the speed it has.
const LINE_PROBES: usize = 6;

/// The most samples [`followable_speed`] probes a line at: a line slower than that many ticks
/// keeps the speed it has (and its step budget stops it).
const LINE_PROBE_SAMPLES: usize = 1 << 20;

/// Spacing (m) of [`followable_speed`]'s first, coarse look along a line.
const LINE_COARSE_SPACING: f64 = 0.005;

/// The tool speed, at most `speed`, at which IK can follow the straight line from fk(`q`) to
/// `to` within `limits`: no joint faster than `max_joint_speed`, nor (when they are set)
/// accelerating or jerking past `max_joint_acceleration` and `max_joint_jerk` along the line at
/// its constant speed (the ramps at its ends are [`ramp_duration`]'s). Unless a coarse look
/// (every [`LINE_COARSE_SPACING`]) finds every rate under half its limit, the line is probed at
/// the spacing of its ticks (speed·dt) by the IK solution nearest the last, the rates taken as
/// finite differences over the samples' time; where a rate passes its limit the speed is scaled
/// by 0.9 of what brings it back (the speed, acceleration and jerk grow as the speed, its square
/// and its cube) and the line is probed again at the new spacing (near a singularity the rates
/// grow as the spacing shrinks), up to [`LINE_PROBES`] times. Near a singularity (the elbow
/// nearly stretched) the line is then followed more slowly instead of breaking a limit or
/// leaving the line; a true jump (a branch change) needs more than any speed can give, and a
/// sample out of reach leaves the speed as it is, for the line to report.
fn followable_speed(
    robot: &Robot,
    q: &Joints,
    to: &Pose,
    speed: f64,
    limits: &SafetyLimits,
    dt: f64,
) -> f64 {
    let from = robot.fk(q);
    let length = (to.translation.vector - from.translation.vector).norm();
    // At unit speed (and ten radians a metre): its duration is the line's length in metres of
    // travel, or of turn over ten.
    let Ok(line) = StraightLine::new(&from, to, 1.0, 10.0) else {
        return speed;
    };
    if line.duration() == 0.0 {
        return speed;
    }
    let limit = [
        limits.max_joint_speed,
        limits.max_joint_acceleration,
        limits.max_joint_jerk,
    ];
    let mut speed = speed;
    // A coarse look first: far from any singularity the joints turn slowly enough at any
    // spacing, and the fine probes are not needed.
    let coarse = (length / LINE_COARSE_SPACING).ceil().max(1.0) as usize;
    let rates = joint_rates(robot, q, &line, coarse, speed);
    if rates.is_some_and(|r| (0..3).all(|i| r[i] <= 0.5 * limit[i])) {
        return speed;
    }
    for _ in 0..LINE_PROBES {
        let samples = (line.duration() / (speed * dt)).ceil().max(1.0);
        if samples > LINE_PROBE_SAMPLES as f64 {
            return speed;
        }
        let Some(rates) = joint_rates(robot, q, &line, samples as usize, speed) else {
            return speed;
        };
        // The rates grow as the speed to the powers 1, 2, 3.
        let scale = (0..3)
            .filter(|&i| rates[i] > limit[i])
            .map(|i| (0.9 * limit[i] / rates[i]).powf(1.0 / (i + 1) as f64))
            .fold(1.0, f64::min);
        if scale >= 1.0 {
            return speed;
        }
        speed *= scale;
    }
    speed
}

/// The largest joint speed, acceleration and jerk (rad/s, rad/s², rad/s³) of following `line`
/// (at unit speed) from `q` at `speed` by IK at `samples` evenly spaced points: the first,
/// second and third finite differences of the joints over the samples' time, `q` the first
/// sample; `None` if a point is out of reach or a step between samples is a branch jump
/// ([`BRANCH_JUMP`](walk::BRANCH_JUMP)), which no speed makes smooth.
fn joint_rates(
    robot: &Robot,
    q: &Joints,
    line: &StraightLine,
    samples: usize,
    speed: f64,
) -> Option<[f64; 3]> {
    let h = line.duration() / speed / samples as f64;
    let (mut last, mut largest) = (*q, [0.0_f64; 3]);
    let (mut velocity, mut acceleration): (Option<Joints>, Option<Joints>) = (None, None);
    for k in 1..=samples {
        let t = line.duration() * k as f64 / samples as f64;
        let next = robot.ik_nearest(&line.pose(t), &last).ok()??;
        if (next.q - last).amax() > walk::BRANCH_JUMP {
            return None;
        }
        let v = (next.q - last) / h;
        largest[0] = largest[0].max(v.amax());
        if let Some(v0) = velocity {
            let a = (v - v0) / h;
            largest[1] = largest[1].max(a.amax());
            if let Some(a0) = acceleration {
                largest[2] = largest[2].max(((a - a0) / h).amax());
            }
            acceleration = Some(a);
        }
        velocity = Some(v);
        last = next.q;
    }
    Some(largest)
}

/// tool0's reference of a gripper reference: each sample gₖ·g_tool⁻¹ ([`Robot::tool0_goal`]),
/// at the same times (the geodesic between samples carries over: gₖ·exp(sξ̂)·T⁻¹ is the geodesic
/// from gₖT⁻¹ to gₖ₊₁T⁻¹, since exp(s·Ad_T ξ) = T exp(sξ̂) T⁻¹).
pub(crate) fn tool_reference(robot: &Robot, gripper: &Trajectory) -> Result<Trajectory> {
    let poses = gripper
        .poses()
        .iter()
        .map(|g| robot.tool0_goal(g))
        .collect();
    Trajectory::new(gripper.times().to_vec(), poses)
}

/// A Jacobian controller following a moving reference.
fn moving(
    robot: Robot,
    method: Method,
    s: Settings,
    q: &Joints,
    reference: impl Reference + 'static,
) -> Result<Segment> {
    Ok(match method {
        Method::Ik | Method::ResolvedRate => Box::new(ResolvedRate::new(robot, q, reference, s)?),
        Method::TransposeJacobian => Box::new(TransposeJacobian::new(
            robot,
            q,
            reference,
            s,
            StepSize::Adaptive,
        )?),
        Method::DampedLeastSquares => Box::new(DampedLeastSquares::new(
            robot,
            q,
            reference,
            s,
            Damping::default(),
        )?),
    })
}

/// `path` slowed down uniformly so that it ends on a whole tick, as [`CartesianLine`] does.
fn retimed(path: &Polyline, dt: f64) -> Result<Polyline> {
    path.retimed(whole_ticks(path.end_time() / dt) as f64 * dt)
}

/// `target` with each joint turned by −2π, 0 or +2π, whichever lies within the limits and
/// nearest the current value (the same configuration of the arm, the shortest joint move).
fn nearest_turn(target: &Joints, current: &Joints, robot: &Robot) -> Joints {
    use std::f64::consts::TAU;
    let mut q = *target;
    for i in 0..6 {
        q[i] = [target[i], target[i] - TAU, target[i] + TAU]
            .into_iter()
            .filter(|&x| robot.limits()[i].contains(x))
            .min_by(|a, b| (a - current[i]).abs().total_cmp(&(b - current[i]).abs()))
            .unwrap_or(target[i]);
    }
    q
}

/// How much larger than the UR5 a robot's default tasks are: its reach over the UR5's
/// ([`UrGeometry::reach`](crate::UrGeometry::reach), |a₂| + |a₃|, of its own or its fitted
/// geometry, [`Robot::nominal_geometry`]), or 1 for a chain that is no UR arm.
///
/// The defaults scale by it where they are distances from the base axis: the default goals of
/// move-and-place ([`MovePlace::for_robot`]), the tree's place and size ([`Trace::tree_for`]) and
/// the sweep's radii ([`crate::sweep::pair`]). Heights over the table do not (the floor margin
/// and the gripper are the same on every arm).
pub fn size_scale(robot: &Robot) -> f64 {
    robot
        .nominal_geometry()
        .map_or(1.0, |g| g.reach() / crate::UrGeometry::UR5.reach())
}

/// How far joint 2 turns to lift the tool from an averaged configuration to a home (rad), with
/// joint 3 turned back by half as much to keep the forearm's pitch.
pub const HOME_LIFT: f64 = 0.4;

/// The wrapped mean of `a` and `b` with joint 2 turned by ±[`HOME_LIFT`] and joint 3 back by
/// half of it, the sign that puts the gripper higher.
pub(crate) fn lifted_home(robot: &Robot, a: &Joints, b: &Joints) -> Joints {
    lifted_home_by(robot, a, b, HOME_LIFT)
}

/// [`lifted_home`] with joint 2 turned by ±`lift` (rad).
pub(crate) fn lifted_home_by(robot: &Robot, a: &Joints, b: &Joints, lift: f64) -> Joints {
    let mean = ((a + b) / 2.0).map(wrap_angle);
    let raised = |sign: f64| {
        let mut h = mean;
        h[1] += sign * lift;
        h[2] -= sign * lift / 2.0;
        h
    };
    let height = |h: &Joints| robot.tool_pose(&robot.fk(h)).translation.vector.z;
    let (up, down) = (raised(1.0), raised(-1.0));
    if height(&up) >= height(&down) {
        up
    } else {
        down
    }
}

/// What happened in one call of [`Runner::next`].
// Steps travel by value on the hot path; boxing the large variant would allocate every tick.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Event {
    /// A tick of the current segment.
    Step(TaskStep),
    /// A segment ended (converged or not); the runner opens the next one only after a
    /// converged segment.
    End {
        /// Its index.
        segment: usize,
        /// How its controller ended.
        finish: Finish,
        /// Simulated time it took (s).
        sim_time: f64,
    },
}

/// A running task: its [`Runner`] and the figures it keeps of the steps and the segment ends.
pub(crate) trait TaskRun {
    /// The runner of the segments.
    fn runner(&mut self) -> &mut Runner;
    /// Takes note of a step of `segment`.
    fn track(&mut self, segment: usize, step: &Step);
    /// Takes note of how `segment` ended.
    fn close(&mut self, segment: usize, finish: Finish, sim_time: f64);
}

/// The next step of `run`, its figures told of every step and segment end on the way; `None`
/// once the run is over.
// Inlined into each task's `next`: as a call of its own it costs a sweep 1.3 % more
// instructions (BENCHMARKS.md, `move_place`).
#[inline(always)]
pub(crate) fn next_step(run: &mut impl TaskRun) -> Option<TaskStep> {
    loop {
        match run.runner().next()? {
            Event::Step(s) => {
                run.track(s.segment, &s.step);
                return Some(s);
            }
            Event::End {
                segment,
                finish,
                sim_time,
            } => run.close(segment, finish, sim_time),
        }
    }
}

/// The ticks `motion` takes from `q`, estimated, and why (the settings it depends on), by
/// the timing its controller uses: a joint move's [`quintic_duration`] of max|Δq|, a
/// line's duration at the speed `method` follows it at ([`line_speed`]), a path's at its
/// speed, over dt. A fixed goal of a Jacobian method is counted as the joint move to its
/// configuration.
fn estimated_ticks(
    robot: &Robot,
    method: Method,
    s: &Settings,
    q: &Joints,
    motion: &Motion,
) -> (f64, String) {
    let dt = s.dt;
    match motion {
        Motion::Configuration(target) | Motion::Direct(target, _) => {
            let turn = (nearest_turn(target, q, robot) - q).amax();
            let ticks = quintic_duration(turn, &s.safety) / dt;
            let l = &s.safety;
            (
                ticks,
                format!(
                    "dt = {} s, max joint speed = {} rad/s, acceleration {} rad/s² and jerk {} \
                     rad/s³",
                    short(dt),
                    short(l.max_joint_speed),
                    short(l.max_joint_acceleration),
                    short(l.max_joint_jerk)
                ),
            )
        }
        Motion::Line { from, to, speed } => {
            let followed = line_speed(robot, method, s, q, to, *speed);
            let duration = StraightLine::new(from, to, followed, 10.0 * followed)
                .map_or(f64::INFINITY, |line| {
                    line.with_ramp(ramp_duration(&s.safety)).duration()
                });
            let slowed = if followed < *speed {
                format!(", slowed to {} m/s along this line", short(followed))
            } else {
                String::new()
            };
            (
                duration / dt,
                format!(
                    "dt = {} s and tool speed = {} m/s{slowed}",
                    short(dt),
                    short(*speed)
                ),
            )
        }
        Motion::Path(path) => (
            path.with_ramp(ramp_duration(&s.safety)).end_time() / dt,
            format!(
                "dt = {} s and tool speed = {} m/s",
                short(dt),
                short(path.speed())
            ),
        ),
        Motion::Trajectory(reference) => (
            reference.end_time() / dt,
            format!(
                "dt = {} s and the reference's duration of {} s",
                short(dt),
                short(reference.end_time())
            ),
        ),
    }
}

/// Refuses `motions` from `q0` when they would take more than `settings.max_task_steps` ticks,
/// naming the longest segment; the arm is taken to reach each configuration it is sent to.
fn check_length(
    robot: &Robot,
    method: Method,
    settings: &Settings,
    q0: &Joints,
    motions: &[Motion],
    names: &'static [&'static str],
) -> Result<()> {
    let (mut q, mut total, mut longest) = (*q0, 0.0, (0.0, 0, String::new()));
    for (i, motion) in motions.iter().enumerate() {
        let (ticks, cause) = estimated_ticks(robot, method, settings, &q, motion);
        total += ticks;
        if ticks >= longest.0 {
            longest = (ticks, i, cause);
        }
        if let Motion::Configuration(target) | Motion::Direct(target, _) = motion {
            q = nearest_turn(target, &q, robot);
        }
    }
    let cap = settings.max_task_steps;
    if total <= cap as f64 {
        return Ok(());
    }
    Err(Error::TooManySteps {
        ticks: total,
        cap,
        segment: names.get(longest.1).copied().unwrap_or("a segment"),
        segment_ticks: longest.0,
        cause: longest.2,
    })
}

/// How much tighter than the settings' tolerances a free motion (to a configuration)
/// converges when a straight line or a path starts where it ends: the line then starts on
/// itself, and the arm's distance from it stays within the tolerances from the first tick
/// (not up to them plus the tracking error).
pub const LINE_ENTRY_TOLERANCE: f64 = 0.1;

/// The settings of segment `i` of `motions`: `settings`, with the position and rotation
/// tolerances scaled by [`LINE_ENTRY_TOLERANCE`] when it is a free motion and the next segment
/// is a line, a path or a trajectory, but for transpose-Jacobian control.
fn entry(method: Method, settings: &Settings, motions: &[Motion], i: usize) -> Settings {
    let mut s = *settings;
    // Transpose-Jacobian control converges too slowly near singularities to reach a tenth of
    // its tolerance within the step budget; its lines keep within 1 mm without it.
    let free = method != Method::TransposeJacobian
        && matches!(
            motions.get(i),
            Some(Motion::Configuration(_) | Motion::Direct(..))
        );
    if free
        && matches!(
            motions.get(i + 1),
            Some(Motion::Line { .. } | Motion::Path(_) | Motion::Trajectory(_))
        )
    {
        s.position_tolerance *= LINE_ENTRY_TOLERANCE;
        s.rotation_tolerance *= LINE_ENTRY_TOLERANCE;
    }
    s
}

/// The segments of a task run one after the other, each from where the last one ended.
pub(crate) struct Runner {
    pub(crate) robot: Robot,
    method: Method,
    settings: Settings,
    motions: Vec<Motion>,
    segment: usize,
    current: Option<Segment>,
    q: Joints,
    t: f64,
    segment_start: f64,
    start_error: Option<(usize, Error)>,
    /// Ticks yielded, over every segment.
    steps: usize,
    /// The errors (d_SO3, d_R3) of the last step, which a segment stopped by the task's
    /// budget ends with.
    last_errors: (f64, f64),
    /// The joint velocity of the last step (zero before the first: the task starts at rest).
    last_qd: Joints,
}

impl Runner {
    /// Starts the first of `motions` (the segments `names`) at `q0`, after checking that they
    /// fit in `settings.max_task_steps`.
    pub(crate) fn new(
        robot: &Robot,
        method: Method,
        settings: &Settings,
        q0: &Joints,
        motions: Vec<Motion>,
        names: &'static [&'static str],
    ) -> Result<Self> {
        settings.validate_for(robot)?;
        check_length(robot, method, settings, q0, &motions, names)?;
        let first = match motions.first() {
            Some(m) => start_segment(robot, method, &entry(method, settings, &motions, 0), q0, m)?,
            None => {
                return Err(Error::Unplannable {
                    reason: "a task needs at least one segment".into(),
                });
            }
        };
        Ok(Self {
            robot: robot.clone(),
            method,
            settings: *settings,
            motions,
            segment: 0,
            current: Some(first),
            q: *q0,
            t: 0.0,
            segment_start: 0.0,
            start_error: None,
            steps: 0,
            last_errors: (f64::NAN, f64::NAN),
            last_qd: Joints::zeros(),
        })
    }

    /// The configuration reached.
    pub(crate) fn q(&self) -> &Joints {
        &self.q
    }

    /// When the current segment started, in the task's time (s).
    pub(crate) fn segment_start(&self) -> f64 {
        self.segment_start
    }

    /// The segment that could not be started after its predecessor converged, and why.
    pub(crate) fn start_error(&self) -> Option<&(usize, Error)> {
        self.start_error.as_ref()
    }

    /// The next tick, or the end of a segment; `None` once the run is over.
    pub(crate) fn next(&mut self) -> Option<Event> {
        let current = self.current.as_mut()?;
        let within_budget = self.steps < self.settings.max_task_steps;
        if let Some(mut step) = current.next().filter(|_| within_budget) {
            step.t += self.segment_start;
            // Across the task: a segment's first acceleration is from the last segment's end.
            step.qdd = (step.qd - self.last_qd) / self.settings.dt;
            self.last_qd = step.qd;
            self.q = step.q;
            self.t = step.t;
            self.steps += 1;
            self.last_errors = (step.d_so3, step.d_r3);
            return Some(Event::Step(TaskStep {
                segment: self.segment,
                step,
            }));
        }
        let spent = Finish {
            outcome: Outcome::StepBudget,
            d_so3: self.last_errors.0,
            d_r3: self.last_errors.1,
            steps: 0,
        };
        let finish = match current.finish() {
            Some(f) if within_budget => f,
            _ => spent,
        };
        let end = Event::End {
            segment: self.segment,
            finish,
            sim_time: self.t - self.segment_start,
        };
        self.segment_start = self.t;
        self.current = None;
        if finish.outcome == Outcome::Converged && self.segment + 1 < self.motions.len() {
            self.segment += 1;
            let motion = &self.motions[self.segment];
            let settings = entry(self.method, &self.settings, &self.motions, self.segment);
            match start_segment(&self.robot, self.method, &settings, &self.q, motion) {
                Ok(c) => self.current = Some(c),
                Err(e) => self.start_error = Some((self.segment, e)),
            }
        }
        Some(end)
    }
}
