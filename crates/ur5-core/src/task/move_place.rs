//! The move-and-place task: from home to above the start pose, straight down to it, back up,
//! over to above the target, straight down, up, and home again.
//!
//! Goals are given for the gripper and become tool0 goals through the gripper offset
//! ([`Robot::tool0_goal`](crate::Robot::tool0_goal)); above-poses are the goals raised by the approach height along
//! base z. The vertical segments follow a straight line ([`StraightLine`]) so the last motion
//! into each goal is strictly vertical; the `ik` method drives them by analytic IK at every tick
//! ([`CartesianLine`]), the Jacobian methods by following the line as a moving reference.
//! The way over from above the start to above the target may be a user's moving reference
//! ([`MovePlace::transfer`]), checked before any motion and followed by every method.

use nalgebra::{Rotation3, Vector3};

use super::summary::{MovePlaceSummary, SegmentEnd};
use super::tool_reference;
use super::walk::{BRANCH_JUMP, reference_samples, walk};
use super::{
    FreeMotion, HOME_LIFT, Method, Motion, Runner, TaskRun, TaskStep, lifted_home, lifted_home_by,
    next_step,
};
use crate::control::{Finish, Outcome, Settings, Step, Trajectory};
use crate::ik::Elbow;
use crate::metrics::pose_distance;
use crate::se3::validate_pose;
use crate::{Error, Joints, Pose, Result, Robot};

/// The segment names, in order.
pub const SEGMENTS: [&str; 7] = [
    "home -> above start",
    "above start -> start",
    "start -> above start",
    "above start -> above target",
    "above target -> target",
    "target -> above target",
    "above target -> home",
];

/// Segments that end at the start (index 1) and at the target (index 4): where the errors are
/// reported.
pub const GOAL_SEGMENTS: [usize; 2] = [1, 4];

/// The vertical segments: into and out of each goal.
pub const VERTICAL_SEGMENTS: [usize; 4] = [1, 2, 4, 5];

/// Smallest height of home's gripper above the higher above-pose (m).
pub const HOME_CLEARANCE: f64 = 0.05;

/// The gripper pointing straight down (its z axis along −z of base) at (x, y, z), its x axis
/// at angle `yaw` from base x: R = Rx(π)·Rz(−yaw).
pub fn gripper_down(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    let r = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), -yaw);
    Pose::from_parts(Vector3::new(x, y, z).into(), r)
}

/// The segment a transfer ([`MovePlace::transfer`]) replaces: above start -> above target.
pub const TRANSFER_SEGMENT: usize = 3;

/// How far a transfer's first and last poses may lie from the above-poses: in metres (d_R3)
/// and in radians (d_SO3).
pub const TRANSFER_TOLERANCE: f64 = 1e-6;

/// The task's inputs. Defaults: start gripper at (0.30, −0.45, 0.05) m and target at
/// (−0.30, −0.45, 0.05) m, both pointing down; approach height 0.10 m; tool speed on the
/// vertical lines [`MovePlace::default_line_speed`]; the precise preset of the method; no
/// transfer.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MovePlace {
    /// Gripper pose at the start, in base.
    pub start: Pose,
    /// Gripper pose at the target, in base.
    pub target: Pose,
    /// Height of the above-poses over the goals (m).
    pub approach_height: f64,
    /// Tool speed along the vertical lines (m/s).
    pub line_speed: f64,
    /// How the arm is driven.
    pub method: Method,
    /// Controller settings (gain, dt, tolerances, safety limits).
    pub settings: Settings,
    /// How home is chosen.
    pub home: HomeRule,
    /// How the Jacobian methods move between configurations.
    pub free_motion: FreeMotion,
    /// A moving reference from above start to above target followed instead of the free
    /// motion of [`TRANSFER_SEGMENT`], by every method: gripper poses in base over time,
    /// t = 0 where the segment starts, its first pose the above-start pose and its last the
    /// above-target one (within [`TRANSFER_TOLERANCE`]), at the goals' IK branch all the way;
    /// with acceleration or jerk limits, from rest to rest (`ik` commands it as timed and
    /// refuses it before any motion where that passes a limit). `None`: the free motion.
    pub transfer: Option<Trajectory>,
}

/// How a move-and-place task chooses its home configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum HomeRule {
    /// The course project's rule: the wrapped mean of the above-pose configurations, lifted by
    /// [`HOME_LIFT`](super::HOME_LIFT).
    #[default]
    Average,
    /// The upright posture facing the goals ([`upright_home`]).
    Upright,
    /// Of the average home, the upright one, the plain mean of the above-pose configurations
    /// and the mean lifted two and three times as far, the one that passes the checks farthest
    /// from a singularity (the largest smallest manipulability measure).
    Best,
}

impl crate::Choice for HomeRule {
    const WHAT: &'static str = "home";
    const ALL: &'static [Self] = &[Self::Average, Self::Upright, Self::Best];

    fn name(self) -> &'static str {
        match self {
            Self::Average => "average",
            Self::Upright => "upright",
            Self::Best => "best",
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Self::Average => {
                "the course project's: the above-pose configurations averaged, then lifted"
            }
            Self::Upright => "an upright posture facing the goals",
            Self::Best => "the safest of five candidates",
        }
    }
}
crate::choice::choice_words!(HomeRule);

/// The upright posture (rad): upper arm vertical, forearm 45° above horizontal, tool pointing
/// down; q₂ = −π/2, q₃ = ±π/4 and q₅ = ±π/2 with the signs of the goals' branch (so that the way
/// there crosses no elbow or wrist singularity), q₄ = q₅ − q₂ − q₃ (q₂ + q₃ + q₄ = q₅ puts the
/// tool axis down). The gripper is then about 0.48 m above the floor.
pub const UPRIGHT_POSTURE: [f64; 5] = [
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
    0.0,
    -std::f64::consts::FRAC_PI_2,
    0.0,
];

/// The upright home facing the goals: joint 1 at the wrapped mean of `a`'s and `b`'s, joint 6
/// likewise, the [`UPRIGHT_POSTURE`] with the signs of `a`'s elbow (q₃) and wrist (q₅).
pub fn upright_home(a: &Joints, b: &Joints) -> Joints {
    let mean = ((a + b) / 2.0).map(crate::wrap_angle);
    let elbow = if a[2] < 0.0 { -1.0 } else { 1.0 };
    let wrist = if a[4] < 0.0 { -1.0 } else { 1.0 };
    let [q2, q3, _, q5, _] = UPRIGHT_POSTURE;
    let (q3, q5) = (elbow * q3, -wrist * q5);
    Joints::new(mean[0], q2, q3, q5 - q2 - q3, q5, mean[5])
}

impl MovePlace {
    /// The default tool speed on the vertical lines (m/s) within `limits`: 0.05, and 0.02 for
    /// transpose-Jacobian control without acceleration or jerk limits, which then lags a moving
    /// reference sideways in proportion to its speed (2.1 mm at 0.05 m/s, 0.85 mm at 0.02 m/s on
    /// the default task) and must stay within 1 mm of the line; within such limits it feeds the
    /// line's motion forward exactly and keeps to it at 0.05 m/s too.
    pub fn default_line_speed(method: Method, limits: &crate::SafetyLimits) -> f64 {
        match method {
            Method::TransposeJacobian if !limits.limits_acceleration_or_jerk() => 0.02,
            _ => 0.05,
        }
    }

    /// The default task of the UR5 driven by `method` with its precise preset.
    pub fn new(method: Method) -> Self {
        Self {
            start: gripper_down(DEFAULT_GOAL[0], DEFAULT_GOAL[1], DEFAULT_GOAL[2], 0.0),
            target: gripper_down(-DEFAULT_GOAL[0], DEFAULT_GOAL[1], DEFAULT_GOAL[2], 0.0),
            approach_height: 0.10,
            line_speed: Self::default_line_speed(method, &Settings::precise(method).safety),
            method,
            settings: Settings::precise(method),
            home: HomeRule::Average,
            free_motion: FreeMotion::JointPath,
            transfer: None,
        }
    }
}

impl MovePlace {
    /// The default task of `robot`: the UR5's with the goals' distances from the base axis
    /// scaled by [`size_scale`](super::size_scale), gripper down at
    /// (±0.30·s, −0.45·s, 0.05) m.
    pub fn for_robot(robot: &Robot, method: Method) -> Self {
        let s = super::size_scale(robot);
        let [x, y, z] = DEFAULT_GOAL;
        Self {
            start: gripper_down(x * s, y * s, z, 0.0),
            target: gripper_down(-x * s, y * s, z, 0.0),
            ..Self::new(method)
        }
    }
}

/// The default start of the gripper on the UR5 (m, in base); the target is its mirror image in
/// the plane x = 0.
pub const DEFAULT_GOAL: [f64; 3] = [0.30, -0.45, 0.05];

/// A checked plan: the tool0 goal of every segment's end, the IK configurations of the
/// above-poses, and home.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Plan {
    /// tool0 goal at the end of each segment (the last is home's pose).
    pub goals: [Pose; 7],
    /// Gripper goals at the end of each segment.
    pub gripper_goals: [Pose; 7],
    /// The configuration at home.
    pub home: Joints,
    /// IK configurations at above start, start, above target, target (the chosen branch).
    pub configurations: [Joints; 4],
}

impl MovePlace {
    /// Validates the inputs and plans the task: IK of the four goal poses on one branch (the
    /// course selection where it is safe, else the safe elbow-up solution nearest the other
    /// goals), and home = the wrapped mean of the above-pose configurations with joint 2 turned
    /// by [`HOME_LIFT`](super::HOME_LIFT) (the direction that raises the tool) and joint 3 back by half of it.
    /// Refuses a goal that is unreachable or below the floor margin, and a home that is not at
    /// least [`HOME_CLEARANCE`] above the above-poses, above the floor, and clear of singularities.
    pub fn plan(&self, robot: &Robot) -> Result<Plan> {
        let gripper = self.gripper_goals()?;
        let tool = gripper.map(|g| robot.tool0_goal(&g));
        let configurations = self.branch(robot, &tool)?;
        if let Some(transfer) = &self.transfer {
            self.check_transfer(robot, transfer, &gripper, &configurations)?;
        }
        let home = self.home(robot, &configurations, &gripper)?;
        let home_gripper = robot.tool_pose(&robot.fk(&home));
        let gripper_goals = [
            gripper[0],
            gripper[1],
            gripper[0],
            gripper[2],
            gripper[3],
            gripper[2],
            home_gripper,
        ];
        Ok(Plan {
            goals: gripper_goals.map(|g| robot.tool0_goal(&g)),
            gripper_goals,
            home,
            configurations,
        })
    }

    /// The IK configurations of above start, start, above target and target on the branch the
    /// plan uses; an error if the goals are unreachable, below the floor margin or have no
    /// common safe branch (the part of [`plan`](Self::plan) that does not depend on the method
    /// or the home rule).
    pub fn goal_configurations(&self, robot: &Robot) -> Result<[Joints; 4]> {
        let gripper = self.gripper_goals()?;
        self.branch(robot, &gripper.map(|g| robot.tool0_goal(&g)))
    }

    /// The validated gripper goals above start, start, above target, target.
    fn gripper_goals(&self) -> Result<[Pose; 4]> {
        self.settings.validate()?;
        crate::error::check_positive(&[
            ("approach height", self.approach_height),
            ("line speed", self.line_speed),
        ])?;
        let start = validate_pose(&self.start, "start")?;
        let target = validate_pose(&self.target, "target")?;
        let lift = |g: &Pose| {
            Pose::from_parts(
                (g.translation.vector + Vector3::z() * self.approach_height).into(),
                g.rotation,
            )
        };
        let gripper = [lift(&start), start, lift(&target), target];
        let margin = self.settings.safety.floor_margin;
        for (g, name) in gripper
            .iter()
            .zip(["above start", "start", "above target", "target"])
        {
            let z = g.translation.vector.z;
            if z < margin {
                return Err(Error::Unplannable {
                    reason: format!(
                        "the {name} gripper pose is at z = {z:.4} m, below the floor margin {margin} m"
                    ),
                });
            }
        }
        Ok(gripper)
    }

    /// One IK configuration per goal, all on the same branch.
    fn branch(&self, robot: &Robot, tool: &[Pose; 4]) -> Result<[Joints; 4]> {
        let names = ["above start", "start", "above target", "target"];
        let safety = &self.settings.safety;
        let mut solutions = Vec::with_capacity(4);
        for (goal, name) in tool.iter().zip(names) {
            let s = robot.ik(goal, 0.0)?;
            if s.is_empty() {
                let why = s
                    .unreachable()
                    .map_or("no solution".to_owned(), |r| r.to_string());
                return Err(Error::Unplannable {
                    reason: format!("the {name} pose is out of reach: {why}"),
                });
            }
            solutions.push(s);
        }
        // The branch of the course selection at above start, if it is safe at every goal.
        let safe_on = |branch| -> Option<[Joints; 4]> {
            let mut out = [Joints::zeros(); 4];
            for (i, s) in solutions.iter().enumerate() {
                let q = s.iter().find(|x| x.branch == branch)?.q;
                safety.check(robot, &q).ok()?;
                out[i] = q;
            }
            Some(out)
        };
        let course = solutions[0].course().and_then(|s| safe_on(s.branch));
        let fallback = || {
            solutions[0]
                .iter()
                .filter(|s| s.branch.elbow == Elbow::Up)
                .find_map(|s| safe_on(s.branch))
        };
        course.or_else(fallback).ok_or_else(|| Error::Unplannable {
            reason: "no elbow-up branch reaches all four poses above the floor and clear of singularities".into(),
        })
    }

    fn home(&self, robot: &Robot, q: &[Joints; 4], gripper: &[Pose; 4]) -> Result<Joints> {
        let average = lifted_home(robot, &q[0], &q[2]);
        let upright = upright_home(&q[0], &q[2]);
        let check = |home: &Joints| self.check_home(robot, home, gripper);
        match self.home {
            HomeRule::Average => check(&average).map(|_| average),
            HomeRule::Upright => check(&upright).map(|_| upright),
            HomeRule::Best => {
                let mean = ((q[0] + q[2]) / 2.0).map(crate::wrap_angle);
                let higher = [2.0, 3.0].map(|k| lifted_home_by(robot, &q[0], &q[2], k * HOME_LIFT));
                let candidates = [average, upright, mean, higher[0], higher[1]];
                let safest = candidates
                    .iter()
                    .filter_map(|h| check(h).ok().map(|m| (*h, m)))
                    .max_by(|a, b| a.1.total_cmp(&b.1));
                match safest {
                    Some((home, _)) => Ok(home),
                    None => check(&average).map(|_| average),
                }
            }
        }
    }

    /// Refuses a transfer that does not start at above start and end at above target, or
    /// that IK cannot follow at the ticks from the above-start configuration to the
    /// above-target one (out of reach, a branch jump or a joint faster than the speed limit,
    /// below the floor, near a singularity, and for `ik` past the acceleration or jerk limit:
    /// the samples named).
    fn check_transfer(
        &self,
        robot: &Robot,
        transfer: &Trajectory,
        gripper: &[Pose; 4],
        q: &[Joints; 4],
    ) -> Result<()> {
        let unplannable = |reason: String| Error::Unplannable {
            reason: format!("the transfer {reason}"),
        };
        let poses = transfer.poses();
        let ends = [
            ("starts", &poses[0], "above start", &gripper[0]),
            ("ends", &poses[poses.len() - 1], "above target", &gripper[2]),
        ];
        for (verb, pose, name, goal) in ends {
            let (d_so3, d_r3) = pose_distance(pose, goal);
            if !(d_r3 <= TRANSFER_TOLERANCE && d_so3 <= TRANSFER_TOLERANCE) {
                return Err(unplannable(format!(
                    "{verb} {d_r3:.3e} m and {d_so3:.3e} rad from the {name} pose, not within {TRANSFER_TOLERANCE}"
                )));
            }
        }
        let tool = tool_reference(robot, transfer)?;
        let safety = &self.settings.safety;
        let (dt, cap) = (self.settings.dt, self.settings.max_task_steps);
        let samples = reference_samples(&tool, dt, cap, SEGMENTS[TRANSFER_SEGMENT])?;
        let walked = walk(robot, safety, &q[0], samples)?
            .reference_verdict(safety, self.method)
            .map_err(|e| match e {
                Error::ReferenceUnreachable { samples, reason } => unplannable(format!(
                    "cannot be followed: {reason} at {}",
                    crate::error::numbered("sample", &samples)
                )),
                e => e,
            })?;
        let off = (walked.last - q[2]).map(crate::wrap_angle).amax();
        if off > BRANCH_JUMP {
            return Err(unplannable(format!(
                "ends on another IK branch than the goals' ({off:.3} rad from it)"
            )));
        }
        Ok(())
    }

    /// Checks a home: its gripper at least [`HOME_CLEARANCE`] above the above-poses, above
    /// the floor, clear of singularities; returns its smallest manipulability measure.
    fn check_home(&self, robot: &Robot, home: &Joints, gripper: &[Pose; 4]) -> Result<f64> {
        let height = robot.tool_pose(&robot.fk(home)).translation.vector.z;
        let above = gripper[0]
            .translation
            .vector
            .z
            .max(gripper[2].translation.vector.z);
        if height < above + HOME_CLEARANCE {
            return Err(Error::Unplannable {
                reason: format!(
                    "home's gripper would be at z = {height:.3} m, not {HOME_CLEARANCE} m above the above-poses"
                ),
            });
        }
        match self.settings.safety.check(robot, home) {
            Ok(m) => Ok(m.smallest()),
            Err(v) => Err(Error::Unplannable {
                reason: format!("home is unsafe: {v}"),
            }),
        }
    }

    /// Plans the task and returns the run, an iterator of [`TaskStep`]s.
    pub fn run(&self, robot: &Robot) -> Result<MovePlaceRun> {
        let plan = self.plan(robot)?;
        let runner = Runner::new(
            robot,
            self.method,
            &self.settings,
            &plan.home,
            self.motions(robot, &plan)?,
            &SEGMENTS,
        )?;
        Ok(MovePlaceRun {
            robot: robot.clone(),
            method: self.method,
            plan,
            runner,
            reports: Vec::with_capacity(SEGMENTS.len()),
            deviation: 0.0,
            min_manipulability: f64::INFINITY,
        })
    }

    /// The seven segments: joint-space (or controller) moves between the configurations,
    /// straight lines into and out of the goals, the transfer's reference if there is one.
    fn motions(&self, robot: &Robot, plan: &Plan) -> Result<Vec<Motion>> {
        let transfer = match &self.transfer {
            Some(t) => Some(tool_reference(robot, t)?),
            None => None,
        };
        Ok((0..SEGMENTS.len())
            .map(|i| {
                let goal = plan.goals[i];
                if let (TRANSFER_SEGMENT, Some(t)) = (i, &transfer) {
                    Motion::Trajectory(t.clone())
                } else if VERTICAL_SEGMENTS.contains(&i) {
                    Motion::Line {
                        from: plan.goals[i - 1],
                        to: goal,
                        speed: self.line_speed,
                    }
                } else {
                    let target = match i {
                        0 | 2 => plan.configurations[0],
                        3 => plan.configurations[2],
                        _ => plan.home,
                    };
                    match self.free_motion {
                        FreeMotion::JointPath => Motion::Configuration(target),
                        FreeMotion::Direct => Motion::Direct(target, goal),
                    }
                }
            })
            .collect())
    }
}

/// How one segment ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SegmentReport {
    /// Segment index into [`SEGMENTS`].
    pub segment: usize,
    /// The controller's finish (outcome, final errors to the segment's tool0 goal, steps).
    pub finish: Finish,
    /// Simulated time the segment took (s).
    pub sim_time: f64,
    /// Gripper errors (d_SO3, d_R3) at the segment's end to its gripper goal.
    pub gripper_error: (f64, f64),
    /// For a vertical segment, the largest horizontal distance of the gripper from the vertical
    /// line through its goal (m); `None` for the others.
    pub max_vertical_deviation: Option<f64>,
    /// The smallest of the three manipulability measures over the segment's steps.
    pub min_manipulability: f64,
}

impl SegmentReport {
    /// Its segment, outcome and time.
    pub fn end(&self) -> SegmentEnd {
        SegmentEnd {
            segment: self.segment,
            finish: self.finish,
            sim_time: self.sim_time,
        }
    }
}

/// The running task: an iterator of [`TaskStep`]s over the seven segments, stopping after the
/// last one or at the first segment that does not converge.
pub struct MovePlaceRun {
    robot: Robot,
    method: Method,
    plan: Plan,
    runner: Runner,
    reports: Vec<SegmentReport>,
    deviation: f64,
    min_manipulability: f64,
}

impl MovePlaceRun {
    /// The plan being executed.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The reports of the segments finished so far.
    pub fn reports(&self) -> &[SegmentReport] {
        &self.reports
    }

    /// The segment that could not be started after its predecessor converged, and why (its
    /// controller refused the configuration reached, e.g. a target beyond the joint limits).
    pub fn start_error(&self) -> Option<&(usize, Error)> {
        self.runner.start_error()
    }

    /// The run's figures so far (the whole run's once the iterator has ended).
    pub fn summary(&self) -> MovePlaceSummary {
        MovePlaceSummary::new(self.method, &self.reports, self.start_error())
    }

    /// Whether every segment converged (meaningful once the iterator has ended).
    pub fn converged(&self) -> bool {
        self.reports.len() == SEGMENTS.len()
            && self
                .reports
                .iter()
                .all(|r| r.finish.outcome == Outcome::Converged)
    }
}

impl TaskRun for MovePlaceRun {
    fn runner(&mut self) -> &mut Runner {
        &mut self.runner
    }

    /// Updates the figures of merit of the current segment with a step.
    fn track(&mut self, segment: usize, step: &Step) {
        self.min_manipulability = self.min_manipulability.min(step.manipulability.smallest());
        if VERTICAL_SEGMENTS.contains(&segment) {
            // Segments 1 and 2 descend to and rise from the start, 4 and 5 the target.
            let goal = &self.plan.gripper_goals[if segment < 3 { 1 } else { 4 }];
            let gripper = self.robot.tool_pose(&step.pose).translation.vector;
            let off = (gripper.xy() - goal.translation.vector.xy()).norm();
            self.deviation = self.deviation.max(off);
        }
    }

    /// Records how a segment ended.
    fn close(&mut self, segment: usize, finish: Finish, sim_time: f64) {
        let gripper_error = pose_distance(
            &self.robot.tool_pose(&self.robot.fk(self.runner.q())),
            &self.plan.gripper_goals[segment],
        );
        let vertical = VERTICAL_SEGMENTS.contains(&segment);
        self.reports.push(SegmentReport {
            segment,
            finish,
            sim_time,
            gripper_error,
            max_vertical_deviation: vertical.then_some(self.deviation),
            min_manipulability: self.min_manipulability,
        });
        self.deviation = 0.0;
        self.min_manipulability = f64::INFINITY;
    }
}

impl Iterator for MovePlaceRun {
    type Item = TaskStep;

    fn next(&mut self) -> Option<TaskStep> {
        next_step(self)
    }
}

impl std::iter::FusedIterator for MovePlaceRun {}
