//! The trace task: the gripper tip draws an outline with its orientation held fixed.
//!
//! The outline's corners are placed in the base frame ([`Outline::place`]) and joined by
//! straight edges, followed at a constant tool speed with the corners kept sharp
//! ([`Polyline`]). Around it the task is planned like move-and-place: from home to an
//! approach pose backed off from the first point along the gripper axis, straight in to the
//! first point, along the outline, straight back out from the last point, and home again.
//! Before any motion the whole outline is checked (reachable with the fixed orientation, on
//! one IK branch without a jump, above the floor, clear of singularities); what fails is
//! reported with the points' numbers.

use nalgebra::{Rotation3, Vector3};

use super::outline::{Outline, Plane, tree};
use super::summary::{SegmentEnd, SegmentTable, stop_message};
use super::{Method, Motion, Runner, TaskRun, TaskStep, lifted_home, next_step};
use crate::control::{Finish, Polyline, Settings, Step};
use crate::error::short;
use crate::ik::Elbow;
use crate::se3::{log_so3, validate_pose};
use crate::{Error, Joints, ManipulabilityTracker, Pose, Result, Robot};

/// The segment names, in order.
pub const TRACE_SEGMENTS: [&str; 5] = [
    "home -> approach",
    "approach -> first point",
    "outline",
    "last point -> retreat",
    "retreat -> home",
];

/// The segment that draws the outline, over which the figures of merit are taken.
pub const OUTLINE_SEGMENT: usize = 2;

/// Default tool speed along the outline and the approach lines (m/s), but for
/// transpose-Jacobian control ([`Trace::default_speed`]).
pub const TRACE_SPEED: f64 = 0.05;

/// Default distance of the approach and retreat poses from the plane, along the gripper axis (m).
pub const APPROACH_DISTANCE: f64 = 0.05;

/// Where the drawing's origin goes by default (m): the built-in tree then stands 0.305 m tall
/// in the plane y = −0.45 m in front of the base, its foot 0.15 m above the table.
pub const TREE_ORIGIN: [f64; 3] = [0.0, -0.45, 0.15];

/// The factors of the default tree's distance from the base tried in turn by [`Trace::tree_for`].
pub const TREE_DISTANCE_FACTORS: [f64; 6] = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5];

/// Spacing (m) of the samples at which the path is checked before any motion.
pub const CHECK_SPACING: f64 = 0.002;

/// Largest joint step (rad) between two samples of the outline check that still follows one IK
/// branch; a larger one is a jump to another branch, which no tracing speed makes smooth.
pub const BRANCH_JUMP: f64 = 0.5;

/// `x > 0` rounded down to `digits` significant digits, so that the printed figure still holds
/// as a bound.
fn floor_to_digits(x: f64, digits: i32) -> f64 {
    let unit = 10f64.powi(x.log10().floor() as i32 - digits + 1);
    (x / unit).floor() * unit
}

/// The trace task's inputs.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Trace {
    /// The outline to draw.
    pub outline: Outline,
    /// Whether the last point joins back to the first.
    pub closed: bool,
    /// The drawing plane of a planar outline.
    pub plane: Plane,
    /// Where the drawing's (0, 0) goes in base (m).
    pub origin: Vector3<f64>,
    /// Drawing units to metres.
    pub scale: f64,
    /// The gripper's fixed orientation in base; `None` for [`Trace::default_rotation`].
    pub orientation: Option<Rotation3<f64>>,
    /// Tool speed along the outline and the approach lines (m/s).
    pub speed: f64,
    /// Distance of the approach and retreat poses from the first and last points (m).
    pub approach_distance: f64,
    /// How the arm is driven.
    pub method: Method,
    /// Controller settings.
    pub settings: Settings,
}

impl Trace {
    /// The built-in tree ([`tree`]), closed, at [`TREE_ORIGIN`] in the `xz` plane, traced by
    /// `method` with its precise preset.
    pub fn tree(method: Method) -> Self {
        Self::new(tree(), true, method)
    }

    /// The tree traced by `robot`: [`Trace::tree`] scaled by s = [`size_scale`](super::size_scale),
    /// in the plane in front of the base at the distance D = D₅ + (ℓ − ℓ₅) + (D₅ − ℓ₅)(s − 1),
    /// with D₅ = 0.45 m the UR5's and ℓ = d₆ + t_z the length of the wrist's last link and the
    /// tool along the pen (t_z the robot's tool point along tool0's z, [`Robot::tool`]; ℓ₅ with
    /// the UR5's d₆): the tool's part of the distance follows the
    /// tool, the arm's part scales with the arm. Where the tree cannot be planned there (the
    /// floor and singularity checks of the smaller arms), the first of 1.1·D, 1.2·D, …, 1.5·D at
    /// which it can. The foot stays 0.15 m above the table.
    pub fn tree_for(robot: &Robot, method: Method) -> Self {
        let s = super::size_scale(robot);
        let gripper = robot.tool().translation.vector.z;
        let ur5_d6 = crate::UrGeometry::UR5.d6;
        let d6 = robot.nominal_geometry().map_or(ur5_d6, |g| g.d6);
        let [x, y, z] = TREE_ORIGIN;
        let (ur5_distance, tool, ur5_tool) = (-y, d6 + gripper, ur5_d6 + gripper);
        let distance = ur5_distance + (tool - ur5_tool) + (ur5_distance - ur5_tool) * (s - 1.0);
        let at = |factor: f64| Self {
            origin: Vector3::new(x * s, -distance * factor, z),
            scale: s,
            ..Self::tree(method)
        };
        TREE_DISTANCE_FACTORS
            .iter()
            .map(|&f| at(f))
            .find(|t| t.plan(robot).is_ok())
            .unwrap_or_else(|| at(1.0))
    }

    /// `outline` with the default placement ([`TREE_ORIGIN`], `xz`, scale 1), speed and
    /// approach distance, traced by `method` with its precise preset.
    pub fn new(outline: Outline, closed: bool, method: Method) -> Self {
        Self {
            outline,
            closed,
            plane: Plane::Xz,
            origin: Vector3::from(TREE_ORIGIN),
            scale: 1.0,
            orientation: None,
            speed: Self::default_speed(method),
            approach_distance: APPROACH_DISTANCE,
            method,
            settings: Settings::precise(method),
        }
    }

    /// The default tool speed: [`TRACE_SPEED`], and 5 mm/s for transpose-Jacobian control,
    /// whose lag behind a moving reference turns sideways where J Jᵀ is uneven (about 12 mm
    /// off the tree's outline at 0.05 m/s, 3.7 mm at 0.02 m/s, 2.1 mm at 0.01 m/s, 1.3 mm at
    /// 5 mm/s).
    pub fn default_speed(method: Method) -> f64 {
        match method {
            Method::TransposeJacobian => 0.005,
            _ => TRACE_SPEED,
        }
    }

    /// The default gripper orientation: its z axis (the pen) perpendicular to the drawing
    /// plane and pointing away from the base (along base ∓y for `xz`, the course project's
    /// choice, ∓x for `yz`, down for `xy`; along −y for base-frame outlines), its x axis
    /// horizontal (base x unless the pen points down, then x as well).
    pub fn default_rotation(&self) -> Rotation3<f64> {
        let away = |c: f64| if c > 0.0 { 1.0_f64 } else { -1.0 };
        let z: Vector3<f64> = if !self.outline.is_planar() {
            -Vector3::y()
        } else {
            match self.plane {
                Plane::Xz => Vector3::y() * away(self.origin.y),
                Plane::Yz => Vector3::x() * away(self.origin.x),
                Plane::Xy => -Vector3::z(),
            }
        };
        let x = if z.z.abs() > 0.5 {
            Vector3::x()
        } else {
            Vector3::z().cross(&z).normalize()
        };
        Rotation3::from_basis_unchecked(&[x, z.cross(&x), z])
    }

    /// The gripper's corners in base, in order; a closed outline repeats its first point at
    /// the end.
    pub fn gripper_corners(&self) -> Vec<Vector3<f64>> {
        let mut corners = self.outline.place(self.plane, &self.origin, self.scale);
        if self.closed && corners.len() > 1 {
            corners.push(corners[0]);
        }
        corners
    }

    /// Validates the inputs and plans the task, refusing an outline that cannot be traced
    /// ([`Error::OutlineUnreachable`] lists the points) or unsafe approach poses or home.
    pub fn plan(&self, robot: &Robot) -> Result<TracePlan> {
        self.settings.validate()?;
        crate::error::check_positive(&[
            ("scale", self.scale),
            ("speed", self.speed),
            ("approach distance", self.approach_distance),
        ])?;
        let rotation = match &self.orientation {
            Some(r) => {
                validate_pose(
                    &Pose::from_parts(Vector3::zeros().into(), *r),
                    "orientation",
                )?
                .rotation
            }
            None => self.default_rotation(),
        };
        let corners = self.gripper_corners();
        let n = self.outline.len();
        // Point numbers are 1-based; a closed outline's last corner is point 1 again.
        let number = |i: usize| i % n + 1;
        let gripper_path = Polyline::new(corners.clone(), rotation, self.speed)?;
        let tool = |p: &Vector3<f64>| robot.tool0_goal(&Pose::from_parts((*p).into(), rotation));
        let tool_corners: Vec<Pose> = corners.iter().map(tool).collect();
        let tool_path = Polyline::new(
            tool_corners.iter().map(|g| g.translation.vector).collect(),
            tool_corners[0].rotation,
            self.speed,
        )?;
        let branch = self.branch(robot, &tool_corners, &number)?;
        self.check_path(robot, &tool_path, &branch[0], &number)?;
        let pen = rotation * Vector3::z();
        let off = |p: &Vector3<f64>| {
            Pose::from_parts((p - pen * self.approach_distance).into(), rotation)
        };
        let first = corners[0];
        let last = corners[corners.len() - 1];
        let (approach, retreat) = (off(&first), off(&last));
        let q_approach = self.off_plane(robot, &approach, &branch[0], "approach")?;
        let q_retreat = self.off_plane(robot, &retreat, &branch[branch.len() - 1], "retreat")?;
        let home = self.home(robot, &q_approach, &q_retreat)?;
        let goals = [
            robot.tool0_goal(&approach),
            tool_corners[0],
            tool_corners[tool_corners.len() - 1],
            robot.tool0_goal(&retreat),
            robot.fk(&home),
        ];
        Ok(TracePlan {
            gripper_path,
            tool_path,
            approach,
            retreat,
            home,
            configurations: [q_approach, branch[0], branch[branch.len() - 1], q_retreat],
            goals,
        })
    }

    /// One IK configuration per corner, all on one branch clear of the floor and of
    /// singularities: the course selection at the first corner if it works everywhere, else
    /// the first elbow-up branch that does.
    fn branch(
        &self,
        robot: &Robot,
        tool_corners: &[Pose],
        number: &impl Fn(usize) -> usize,
    ) -> Result<Vec<Joints>> {
        let mut solutions = Vec::with_capacity(tool_corners.len());
        let mut unreachable = Vec::new();
        for (i, goal) in tool_corners.iter().enumerate() {
            let s = robot.ik(goal, 0.0)?;
            if s.is_empty() {
                unreachable.push(number(i));
            }
            solutions.push(s);
        }
        if !unreachable.is_empty() {
            unreachable.dedup();
            return Err(Error::OutlineUnreachable {
                points: unreachable,
                reason: "out of reach with the fixed orientation".into(),
            });
        }
        let safety = &self.settings.safety;
        // The corners where `branch` has no safe solution.
        let failures = |branch| -> (Vec<usize>, Vec<Joints>) {
            let mut bad = Vec::new();
            let mut out = Vec::with_capacity(solutions.len());
            for (i, s) in solutions.iter().enumerate() {
                match s.iter().find(|x| x.branch == branch) {
                    Some(x) if safety.check(robot, &x.q).is_ok() => out.push(x.q),
                    _ => bad.push(number(i)),
                }
            }
            bad.sort_unstable();
            bad.dedup();
            (bad, out)
        };
        let mut candidates: Vec<_> = solutions[0]
            .course()
            .map(|s| s.branch)
            .into_iter()
            .collect();
        candidates.extend(
            solutions[0]
                .iter()
                .filter(|s| s.branch.elbow == Elbow::Up)
                .map(|s| s.branch),
        );
        let mut fewest: Option<Vec<usize>> = None;
        for branch in candidates {
            let (bad, out) = failures(branch);
            if bad.is_empty() {
                return Ok(out);
            }
            if fewest.as_ref().is_none_or(|f| bad.len() < f.len()) {
                fewest = Some(bad);
            }
        }
        Err(Error::OutlineUnreachable {
            points: fewest.unwrap_or_else(|| vec![1]),
            reason: "no elbow-up IK branch reaches every point above the floor and clear of singularities"
                .into(),
        })
    }

    /// Follows the tool path by IK every [`CHECK_SPACING`] from `q0`: each sample must have a
    /// solution near the last (no joint faster than the speed limit at the tracing speed, no
    /// jump of [`BRANCH_JUMP`] to another branch), within the limits, above the floor and clear
    /// of singularities. Errors name the points that start the failing edges; where only the
    /// speed limit fails, the error gives the fastest speed that would work.
    fn check_path(
        &self,
        robot: &Robot,
        path: &Polyline,
        q0: &Joints,
        number: &impl Fn(usize) -> usize,
    ) -> Result<()> {
        let safety = &self.settings.safety;
        let samples = (path.length() / CHECK_SPACING).ceil().max(1.0) as usize;
        let spacing = path.length() / samples as f64;
        let largest_step = safety.max_joint_speed * spacing / self.speed;
        let mut tracker = ManipulabilityTracker::new();
        let mut q = *q0;
        let (mut too_fast, mut blocked) = (Vec::new(), Vec::new());
        // The fastest tracing speed at which every sample's joint step keeps the speed limit.
        let mut fastest = f64::INFINITY;
        for k in 1..=samples {
            let s = spacing * k as f64;
            let goal = Pose::from_parts(path.point_at(s).into(), *path.rotation());
            let ok = match robot.ik_nearest(&goal, &q)? {
                Some(next) if (next.q - q).amax() <= BRANCH_JUMP => {
                    let step = (next.q - q).amax();
                    fastest = fastest.min(safety.max_joint_speed * spacing / step);
                    if step > largest_step {
                        too_fast.push(number(path.edge_at(s)));
                    }
                    q = next.q;
                    safety.checked_kinematics(robot, &q).is_ok_and(|(_, j)| {
                        safety.check_manipulability(&tracker.measure(&j)).is_ok()
                    })
                }
                _ => false,
            };
            if !ok {
                blocked.push(number(path.edge_at(s)));
            }
        }
        let (points, reason) = if !blocked.is_empty() {
            (
                blocked,
                "the edge that starts here needs a branch jump, goes below the floor or near a singularity"
                    .to_owned(),
            )
        } else if !too_fast.is_empty() {
            (
                too_fast,
                format!(
                    "at {} m/s a joint would pass the speed limit of {} rad/s ({} m/s or slower keeps it)",
                    short(self.speed),
                    short(safety.max_joint_speed),
                    short(floor_to_digits(fastest, 3)),
                ),
            )
        } else {
            return Ok(());
        };
        let mut points = points;
        points.sort_unstable();
        points.dedup();
        Err(Error::OutlineUnreachable { points, reason })
    }

    /// The configuration at an approach or retreat pose, on the branch of `near`, if safe.
    fn off_plane(
        &self,
        robot: &Robot,
        gripper: &Pose,
        near: &Joints,
        name: &str,
    ) -> Result<Joints> {
        let unsafe_pose = |why: String| Error::Unplannable {
            reason: format!("the {name} pose is {why}"),
        };
        let q = robot
            .ik_nearest(&robot.tool0_goal(gripper), near)?
            .ok_or_else(|| unsafe_pose("out of reach".into()))?
            .q;
        self.settings
            .safety
            .check(robot, &q)
            .map_err(|v| unsafe_pose(format!("unsafe: {v}")))?;
        Ok(q)
    }

    /// Home: of the move-and-place rule's lifted mean of the approach and retreat
    /// configurations ([`HOME_LIFT`](super::HOME_LIFT)) and the plain mean, the one farther
    /// from a singularity (the lift folds the elbow of some arm poses that face a wall).
    fn home(&self, robot: &Robot, approach: &Joints, retreat: &Joints) -> Result<Joints> {
        let safety = &self.settings.safety;
        let mean = ((approach + retreat) / 2.0).map(crate::wrap_angle);
        [lifted_home(robot, approach, retreat), mean]
            .into_iter()
            .filter_map(|q| safety.check(robot, &q).ok().map(|m| (q, m.smallest())))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(q, _)| q)
            .ok_or_else(|| Error::Unplannable {
                reason:
                    "no home near the approach pose is above the floor and clear of singularities"
                        .into(),
            })
    }

    /// Plans the task and returns the run, an iterator of [`TaskStep`]s.
    pub fn run(&self, robot: &Robot) -> Result<TraceRun> {
        let plan = self.plan(robot)?;
        let motions = vec![
            Motion::Configuration(plan.configurations[0]),
            Motion::Line {
                from: plan.goals[0],
                to: plan.goals[1],
                speed: self.speed,
            },
            Motion::Path(plan.tool_path.clone()),
            Motion::Line {
                from: plan.goals[2],
                to: plan.goals[3],
                speed: self.speed,
            },
            Motion::Configuration(plan.home),
        ];
        let runner = Runner::new(
            robot,
            self.method,
            &self.settings,
            &plan.home,
            motions,
            &TRACE_SEGMENTS,
        )?;
        Ok(TraceRun {
            plan,
            runner,
            segments: Vec::with_capacity(TRACE_SEGMENTS.len()),
            max_deviation: 0.0,
            sum_squared: 0.0,
            samples: 0,
            max_rot_error: 0.0,
            steps: 0,
            sim_time: 0.0,
        })
    }
}

/// A checked trace plan.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TracePlan {
    /// The gripper's path along the outline, in base.
    pub gripper_path: Polyline,
    /// tool0's path along the outline.
    pub tool_path: Polyline,
    /// The gripper pose backed off from the first point.
    pub approach: Pose,
    /// The gripper pose backed off from the last point.
    pub retreat: Pose,
    /// The configuration at home.
    pub home: Joints,
    /// The configurations at the approach pose, the first point, the last point and the
    /// retreat pose (one branch).
    pub configurations: [Joints; 4],
    /// tool0 goal at the end of each segment ([`TRACE_SEGMENTS`]).
    pub goals: [Pose; 5],
}

/// The figures of merit of a trace run, taken over the outline segment.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TraceReport {
    /// How each segment ended, in order.
    pub segments: Vec<SegmentEnd>,
    /// Whether every segment converged.
    pub converged: bool,
    /// The largest distance of the gripper tip from the outline (m).
    pub max_deviation: f64,
    /// The root-mean-square distance of the gripper tip from the outline over the ticks (m).
    pub rms_deviation: f64,
    /// The largest angle between the gripper's orientation and the fixed one (rad).
    pub max_rot_error: f64,
    /// Ticks of the whole run.
    pub steps: usize,
    /// Simulated time of the whole run (s).
    pub sim_time: f64,
    /// Why the run stopped early ([`stop_message`]); `None` if it converged.
    pub stopped: Option<String>,
}

/// The running trace: an iterator of [`TaskStep`]s over the five segments, stopping after the
/// last one or at the first segment that does not converge.
pub struct TraceRun {
    plan: TracePlan,
    runner: Runner,
    segments: Vec<SegmentEnd>,
    max_deviation: f64,
    sum_squared: f64,
    samples: usize,
    max_rot_error: f64,
    steps: usize,
    sim_time: f64,
}

impl TraceRun {
    /// The plan being executed.
    pub fn plan(&self) -> &TracePlan {
        &self.plan
    }

    /// The segment that could not be started after its predecessor converged, and why.
    pub fn start_error(&self) -> Option<&(usize, Error)> {
        self.runner.start_error()
    }

    /// The figures of merit so far (final once the iterator has ended).
    pub fn report(&self) -> TraceReport {
        let stopped = stop_message(&TRACE_SEGMENTS, &self.segments, self.start_error());
        TraceReport {
            segments: self.segments.clone(),
            converged: stopped.is_none(),
            max_deviation: self.max_deviation,
            rms_deviation: if self.samples > 0 {
                (self.sum_squared / self.samples as f64).sqrt()
            } else {
                0.0
            },
            max_rot_error: self.max_rot_error,
            steps: self.steps,
            sim_time: self.sim_time,
            stopped,
        }
    }
}

impl TraceReport {
    /// The segment lines.
    pub fn segment_table(&self) -> SegmentTable<'_> {
        SegmentTable {
            names: &TRACE_SEGMENTS,
            ended: &self.segments,
        }
    }
}

impl TaskRun for TraceRun {
    fn runner(&mut self) -> &mut Runner {
        &mut self.runner
    }

    fn track(&mut self, segment: usize, step: &Step) {
        self.steps += 1;
        self.sim_time = step.t;
        if segment != OUTLINE_SEGMENT {
            return;
        }
        let gripper = self.runner.robot.tool_pose(&step.pose);
        let d = self.plan.gripper_path.distance(&gripper.translation.vector);
        self.max_deviation = self.max_deviation.max(d);
        self.sum_squared += d * d;
        self.samples += 1;
        let turn = self.plan.gripper_path.rotation().inverse() * gripper.rotation;
        self.max_rot_error = self.max_rot_error.max(log_so3(&turn).norm());
    }

    fn close(&mut self, segment: usize, finish: Finish, sim_time: f64) {
        self.segments.push(SegmentEnd {
            segment,
            finish,
            sim_time,
        });
    }
}

impl Iterator for TraceRun {
    type Item = TaskStep;

    fn next(&mut self) -> Option<TaskStep> {
        next_step(self)
    }
}

impl std::iter::FusedIterator for TraceRun {}
