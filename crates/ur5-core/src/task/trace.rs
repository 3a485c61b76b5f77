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
//!
//! Instead of an outline the task traces a user's moving reference ([`Trace::following`]): a
//! [`Trajectory`] of gripper poses at its own timing, checked the same way at every tick and
//! approached along each end's own pen axis.

use nalgebra::{Rotation3, Vector3};

use super::outline::{Outline, Plane, tree};
use super::summary::{SegmentEnd, SegmentTable, stop_message};
use super::walk::{as_reference, floor_to_digits, reference_samples, walk};
use super::{Method, Motion, Runner, TaskRun, TaskStep, lifted_home, next_step};
use crate::control::{Finish, Polyline, Reference, Settings, Step, Trajectory};
use crate::error::short;
use crate::ik::Elbow;
use crate::se3::{log_so3, validate_pose};
use crate::{Error, Joints, Pose, Result, Robot};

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
    /// A moving reference traced instead of the outline ([`Trace::following`]): gripper poses
    /// in base over time, t = 0 where the traced segment starts. With one, `outline` holds the
    /// reference's positions (what the logs and figures draw), `closed`, `plane`, `origin`,
    /// `scale` and `orientation` are not used, and `speed` is the approach and retreat lines'.
    pub reference: Option<Trajectory>,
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
            reference: None,
        }
    }

    /// The trace of `reference`, gripper poses in base at its own timing (at least two
    /// samples, at most [`MAX_OUTLINE_POINTS`](super::MAX_OUTLINE_POINTS), which become the
    /// outline), with the default approach distance and approach speed, by `method` with its
    /// precise preset. The approach and retreat poses are backed off from its first and last
    /// poses along their own pen (z) axes; the figures of merit are the gripper's distance and
    /// angle from where the reference is at each tick.
    ///
    /// ```
    /// use ur5_core::control::{Method, Reference, StraightLine, Trajectory};
    /// use ur5_core::task::{Trace, gripper_down};
    /// use ur5_core::Robot;
    ///
    /// // A 5 cm line with the gripper turning by 0.5 rad about its pen on the way, from rest to
    /// // rest over 0.5 s ramps (as the joints' acceleration limits need), sampled 100 times.
    /// let (from, to) = (gripper_down(0.3, -0.45, 0.2, 0.0), gripper_down(0.3, -0.4, 0.2, 0.5));
    /// let line = StraightLine::new(&from, &to, 0.025, 0.25).unwrap().with_ramp(0.5);
    /// let times: Vec<f64> = (0..=100).map(|k| line.duration() * k as f64 / 100.0).collect();
    /// let poses = times.iter().map(|&t| line.pose(t)).collect();
    /// let trace = Trace::following(Trajectory::new(times, poses).unwrap(), Method::ResolvedRate)
    ///     .unwrap();
    /// let mut run = trace.run(&Robot::ur5()).unwrap();
    /// run.by_ref().count();
    /// let report = run.report();
    /// assert!(report.converged && report.max_deviation < 1e-4);
    /// ```
    pub fn following(reference: Trajectory, method: Method) -> Result<Self> {
        let poses = reference.poses();
        if poses.len() < 2 {
            return Err(Error::Reference {
                line: None,
                problem: format!(
                    "{} sample{}, a reference to trace needs at least two",
                    poses.len(),
                    if poses.len() == 1 { "" } else { "s" }
                ),
            });
        }
        let points: Vec<[f64; 3]> = poses.iter().map(|g| g.translation.vector.into()).collect();
        Ok(Self {
            reference: Some(reference),
            ..Self::new(Outline::spatial(&points)?, false, method)
        })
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

    /// Validates the inputs and plans the task, refusing an outline or reference that cannot
    /// be traced ([`Error::OutlineUnreachable`] lists the points,
    /// [`Error::ReferenceUnreachable`] a reference's samples) or unsafe approach poses or home.
    pub fn plan(&self, robot: &Robot) -> Result<TracePlan> {
        self.settings.validate()?;
        crate::error::check_positive(&[
            ("scale", self.scale),
            ("speed", self.speed),
            ("approach distance", self.approach_distance),
        ])?;
        let traced = match &self.reference {
            None => self.outline_path(robot)?,
            Some(reference) => self.reference_path(robot, reference)?,
        };
        let off = |g: &Pose| {
            let pen = g.rotation * Vector3::z();
            Pose::from_parts(
                (g.translation.vector - pen * self.approach_distance).into(),
                g.rotation,
            )
        };
        let (approach, retreat) = (off(&traced.ends[0]), off(&traced.ends[1]));
        let q_approach = self.off_plane(robot, &approach, &traced.configurations[0], "approach")?;
        let q_retreat = self.off_plane(robot, &retreat, &traced.configurations[1], "retreat")?;
        let home = self.home(robot, &q_approach, &q_retreat)?;
        let goals = [
            robot.tool0_goal(&approach),
            robot.tool0_goal(&traced.ends[0]),
            robot.tool0_goal(&traced.ends[1]),
            robot.tool0_goal(&retreat),
            robot.fk(&home),
        ];
        let [first, last] = traced.configurations;
        Ok(TracePlan {
            gripper_path: traced.gripper_path,
            tool_path: traced.tool_path,
            tool_reference: traced.tool_reference,
            approach,
            retreat,
            home,
            configurations: [q_approach, first, last, q_retreat],
            goals,
        })
    }

    /// The outline's part of the plan: its paths, checked.
    fn outline_path(&self, robot: &Robot) -> Result<Traced> {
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
        let reach = "out of reach with the fixed orientation";
        let branch = self.branch(robot, &tool_corners, &number, reach)?;
        let samples = (tool_path.length() / CHECK_SPACING).ceil().max(1.0) as usize;
        let spacing = tool_path.length() / samples as f64;
        let walk = walk(
            robot,
            &self.settings.safety,
            &branch[0],
            (1..=samples).map(|k| {
                let s = spacing * k as f64;
                let goal = Pose::from_parts(tool_path.point_at(s).into(), *tool_path.rotation());
                (goal, spacing / self.speed, number(tool_path.edge_at(s)))
            }),
        )?;
        walk.verdict(|slack| {
            format!(
                "at {} m/s a joint would pass the speed limit of {} rad/s ({} m/s or slower keeps it)",
                short(self.speed),
                short(self.settings.safety.max_joint_speed),
                short(floor_to_digits(self.speed * slack, 3)),
            )
        })?;
        let at = |p: &Vector3<f64>| Pose::from_parts((*p).into(), rotation);
        Ok(Traced {
            ends: [at(&corners[0]), at(&corners[corners.len() - 1])],
            configurations: [branch[0], branch[branch.len() - 1]],
            gripper_path,
            tool_path,
            tool_reference: None,
        })
    }

    /// The reference's part of the plan: tool0's reference, checked at every tick, and the
    /// paths through its samples.
    fn reference_path(&self, robot: &Robot, reference: &Trajectory) -> Result<Traced> {
        let gripper = reference.poses();
        let tool_reference = super::tool_reference(robot, reference)?;
        let tool_poses = tool_reference.poses();
        // The outline's branch check, on the samples.
        let branch =
            (self.branch(robot, tool_poses, &|i| i + 1, "out of reach")).map_err(as_reference)?;
        let safety = &self.settings.safety;
        let (dt, cap) = (self.settings.dt, self.settings.max_task_steps);
        let samples = reference_samples(&tool_reference, dt, cap, TRACE_SEGMENTS[OUTLINE_SEGMENT])?;
        walk(robot, safety, &branch[0], samples)?.reference_verdict(safety, self.method)?;
        let positions = |poses: &[Pose]| poses.iter().map(|g| g.translation.vector).collect();
        Ok(Traced {
            ends: [gripper[0], gripper[gripper.len() - 1]],
            configurations: [branch[0], branch[branch.len() - 1]],
            gripper_path: Polyline::new(positions(gripper), gripper[0].rotation, self.speed)?,
            tool_path: Polyline::new(positions(tool_poses), tool_poses[0].rotation, self.speed)?,
            tool_reference: Some(tool_reference),
        })
    }

    /// One IK configuration per corner, all on one branch clear of the floor and of
    /// singularities: the course selection at the first corner if it works everywhere, else
    /// the first elbow-up branch that does. Corners without IK are refused as `out_of_reach`.
    fn branch(
        &self,
        robot: &Robot,
        tool_corners: &[Pose],
        number: &impl Fn(usize) -> usize,
        out_of_reach: &str,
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
                reason: out_of_reach.into(),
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
            match &plan.tool_reference {
                Some(reference) => Motion::Trajectory(reference.clone()),
                None => Motion::Path(plan.tool_path.clone()),
            },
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

/// The traced segment's part of a plan.
struct Traced {
    /// The gripper's first and last poses.
    ends: [Pose; 2],
    /// The configurations there (one branch).
    configurations: [Joints; 2],
    gripper_path: Polyline,
    tool_path: Polyline,
    tool_reference: Option<Trajectory>,
}

/// A checked trace plan.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TracePlan {
    /// The gripper's path along the outline, in base.
    pub gripper_path: Polyline,
    /// tool0's path along the outline.
    pub tool_path: Polyline,
    /// tool0's reference on the traced segment when the trace follows one
    /// ([`Trace::following`]; then the paths above run through its samples' positions).
    pub tool_reference: Option<Trajectory>,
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
    /// The largest distance of the gripper tip from the outline (m); from where the reference
    /// is at the same tick, for a reference.
    pub max_deviation: f64,
    /// The root-mean-square distance of the gripper tip from the outline over the ticks (m);
    /// from the reference's position at each tick, for a reference.
    pub rms_deviation: f64,
    /// The largest angle between the gripper's orientation and the fixed one (rad); the
    /// reference's at the same tick, for a reference.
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
        let robot = &self.runner.robot;
        let gripper = robot.tool_pose(&step.pose);
        let (d, turn) = match &self.plan.tool_reference {
            None => (
                self.plan.gripper_path.distance(&gripper.translation.vector),
                self.plan.gripper_path.rotation().inverse() * gripper.rotation,
            ),
            Some(reference) => {
                let t = step.t - self.runner.segment_start();
                let wanted = robot.tool_pose(&reference.pose(t));
                (
                    (gripper.translation.vector - wanted.translation.vector).norm(),
                    wanted.rotation.inverse() * gripper.rotation,
                )
            }
        };
        self.max_deviation = self.max_deviation.max(d);
        self.sum_squared += d * d;
        self.samples += 1;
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
