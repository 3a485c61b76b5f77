//! What the log and the figure show of a run, whatever the task: [`RunView`], made from a
//! move-and-place run ([`RunLog::view`]), a trace ([`TraceLog::view`]) or any trajectory of
//! joint configurations ([`TrajectoryLog::view`]).

use ur5_core::control::{Finish, Step};
use ur5_core::nalgebra::Vector3;
use ur5_core::task::{
    MovePlace, OUTLINE_SEGMENT, Plan, SEGMENTS, SegmentReport, TRACE_SEGMENTS, TaskStep, Trace,
    TracePlan, TraceReport,
};
use ur5_core::{Joints, Pose, Robot, Twist};

/// The goal frames of move-and-place (children of `base`) and the plan's gripper goal index of
/// each.
pub const GOAL_FRAMES: [(&str, usize); 5] = [
    ("above_start", 0),
    ("start", 1),
    ("above_target", 3),
    ("target", 4),
    ("home", 6),
];

/// The goal frames of a trace: the gripper at the approach pose, the first and last points of
/// the outline, the retreat pose and home.
pub const TRACE_GOAL_FRAMES: [&str; 5] =
    ["approach", "first_point", "last_point", "retreat", "home"];

/// What is logged besides the steps of a move-and-place run: the robot, the task and its plan,
/// and the method's name.
pub struct RunLog<'a> {
    /// The robot that ran.
    pub robot: &'a Robot,
    /// The task's inputs.
    pub task: &'a MovePlace,
    /// The task's plan (goal frames and targets).
    pub plan: &'a Plan,
    /// The method's name, written in every `/ur5/state` message.
    pub method: &'a str,
}

/// What is logged besides the steps of a trace: the robot, the task and its plan, and the
/// method's name.
pub struct TraceLog<'a> {
    /// The robot that ran.
    pub robot: &'a Robot,
    /// The task's inputs.
    pub trace: &'a Trace,
    /// The task's plan (the outline in base, the goal frames).
    pub plan: &'a TracePlan,
    /// The method's name, written in every `/ur5/state` message.
    pub method: &'a str,
}

/// The one segment of a trajectory of one's own.
pub const TRAJECTORY_SEGMENTS: [&str; 1] = ["trajectory"];

/// What is logged besides the steps of a trajectory made outside the tasks (the steps of any
/// controller, or joint configurations of one's own, [`trajectory_steps`]): the robot, the
/// method's name, the goal the steps' errors are to and the desired tool path, if any.
pub struct TrajectoryLog<'a> {
    /// The robot that ran.
    pub robot: &'a Robot,
    /// The method's name, written in every `/ur5/state` message.
    pub method: &'a str,
    /// The goal (a tool pose in `base`) drawn as a frame, if any.
    pub goal: Option<Pose>,
    /// The desired tool path in `base` (a polyline), drawn beside the one run; empty for none.
    pub path: Vec<Vector3<f64>>,
}

impl<'a> TrajectoryLog<'a> {
    /// The run's view: one segment, converged, of `steps` (from rest at `start`).
    pub fn view(&self, start: Joints, steps: &[TaskStep]) -> RunView<'a> {
        let last = steps.last().map(|s| s.step);
        let finish = Finish {
            outcome: ur5_core::control::Outcome::Converged,
            d_so3: last.map_or(0.0, |s| s.d_so3),
            d_r3: last.map_or(0.0, |s| s.d_r3),
            steps: steps.len(),
        };
        RunView {
            robot: self.robot,
            task: "trajectory",
            method: self.method,
            segments: &TRAJECTORY_SEGMENTS,
            home: start,
            goals: self.goal.map(|g| ("goal", g)).into_iter().collect(),
            paths: if self.path.is_empty() {
                Vec::new()
            } else {
                vec![self.path.clone()]
            },
            outcomes: vec![SegmentOutcome {
                segment: 0,
                finish,
                sim_time: last.map_or(0.0, |s| s.t),
                detail: String::new(),
            }],
            metadata: Vec::new(),
        }
    }
}

/// The steps of joint configurations `q` at times `t` (s, as many, finite and increasing) on
/// `robot`, from rest at `q[0]` (the first step at `t[1]`): the velocity and acceleration as
/// the finite differences (qₖ − qₖ₋₁)/(tₖ − tₖ₋₁) and of those, tool0's pose by fk, the
/// manipulability, and the errors (ξ, d_SO3, d_R3) of tool0 to `goal` (a tool0 pose), or to
/// the last configuration's pose without one. `None` when the times are not finite and
/// increasing or the lengths differ.
pub fn trajectory_steps(
    robot: &Robot,
    t: &[f64],
    q: &[Joints],
    goal: Option<&Pose>,
) -> Option<Vec<TaskStep>> {
    let increasing = t.windows(2).all(|w| w[1] > w[0]) && t.iter().all(|x| x.is_finite());
    if t.len() != q.len() || t.is_empty() || !increasing {
        return None;
    }
    let goal = goal.copied().unwrap_or_else(|| robot.fk(&q[q.len() - 1]));
    let (mut qd, mut steps) = (Joints::zeros(), Vec::with_capacity(q.len()));
    for k in 1..q.len() {
        let dt = t[k] - t[k - 1];
        let next_qd = (q[k] - q[k - 1]) / dt;
        let pose = robot.fk(&q[k]);
        let (d_so3, d_r3) = ur5_core::metrics::pose_distance(&pose, &goal);
        steps.push(TaskStep {
            segment: 0,
            step: Step {
                t: t[k],
                q: q[k],
                qd: next_qd,
                qdd: (next_qd - qd) / dt,
                pose,
                xi: Twist::log(&goal.inv_mul(&pose)),
                d_so3,
                d_r3,
                manipulability: robot.manipulability(&q[k]),
            },
        });
        qd = next_qd;
    }
    Some(steps)
}

/// How one segment ended, as the log tells it.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentOutcome {
    /// Segment index into [`RunView::segments`].
    pub segment: usize,
    /// The controller's finish.
    pub finish: Finish,
    /// Simulated time it took (s).
    pub sim_time: f64,
    /// More of the segment's figures, appended to its end event (`; …`), or empty.
    pub detail: String,
}

/// A run as the log and the figure show it, the same for every task.
pub struct RunView<'a> {
    /// The robot that ran.
    pub robot: &'a Robot,
    /// The task's name on the command line: `move-place`, `trace`.
    pub task: &'static str,
    /// The method's name.
    pub method: &'a str,
    /// The segment names, in order.
    pub segments: &'static [&'static str],
    /// The configuration at home, where the run starts.
    pub home: Joints,
    /// The goal frames (gripper poses in `base`) and their names.
    pub goals: Vec<(&'static str, Pose)>,
    /// The desired gripper paths in `base` (polylines), drawn beside the traced one.
    pub paths: Vec<Vec<Vector3<f64>>>,
    /// How the segments run ended, in order.
    pub outcomes: Vec<SegmentOutcome>,
    /// The `ur5.run` metadata of the log besides `task`, `robot`, `method`, `steps`, `segments`
    /// and `converged`, in order.
    pub metadata: Vec<(&'static str, String)>,
}

impl RunView<'_> {
    /// Whether every segment ran and converged.
    pub fn converged(&self) -> bool {
        self.outcomes.len() == self.segments.len()
            && self
                .outcomes
                .iter()
                .all(|o| o.finish.outcome == ur5_core::control::Outcome::Converged)
    }

    /// The name of `segment`.
    pub fn segment_name(&self, segment: usize) -> &'static str {
        self.segments
            .get(segment)
            .copied()
            .unwrap_or("unknown segment")
    }
}

impl<'a> RunLog<'a> {
    /// The run's view, with the segment reports of the run.
    pub fn view(&self, reports: &[SegmentReport]) -> RunView<'a> {
        let task = self.task;
        RunView {
            robot: self.robot,
            task: "move-place",
            method: self.method,
            segments: &SEGMENTS,
            home: self.plan.home,
            goals: GOAL_FRAMES
                .iter()
                .map(|&(name, i)| (name, self.plan.gripper_goals[i]))
                .collect(),
            paths: Vec::new(),
            outcomes: reports
                .iter()
                .map(|r| {
                    let mut detail = format!(
                        "; gripper error d_SO3 = {:.3e}, d_R3 = {:.3e} m; min manipulability {:.3e}",
                        r.gripper_error.0, r.gripper_error.1, r.min_manipulability,
                    );
                    if let Some(d) = r.max_vertical_deviation {
                        detail.push_str(&format!("; max deviation from the vertical {d:.3e} m"));
                    }
                    SegmentOutcome {
                        segment: r.segment,
                        finish: r.finish,
                        sim_time: r.sim_time,
                        detail,
                    }
                })
                .collect(),
            metadata: vec![
                ("dt", task.settings.dt.to_string()),
                ("approach_height", task.approach_height.to_string()),
                ("line_speed", task.line_speed.to_string()),
            ],
        }
    }
}

impl<'a> TraceLog<'a> {
    /// The run's view, with the trace's report.
    pub fn view(&self, report: &TraceReport) -> RunView<'a> {
        let (trace, plan) = (self.trace, self.plan);
        let gripper = |i: usize| self.robot.tool_pose(&plan.goals[i]);
        let poses = [
            plan.approach,
            gripper(1),
            gripper(2),
            plan.retreat,
            gripper(4),
        ];
        RunView {
            robot: self.robot,
            task: "trace",
            method: self.method,
            segments: &TRACE_SEGMENTS,
            home: plan.home,
            goals: TRACE_GOAL_FRAMES.into_iter().zip(poses).collect(),
            paths: vec![plan.gripper_path.corners().to_vec()],
            outcomes: report
                .segments
                .iter()
                .map(|s| SegmentOutcome {
                    segment: s.segment,
                    finish: s.finish,
                    sim_time: s.sim_time,
                    detail: if s.segment == OUTLINE_SEGMENT {
                        format!(
                            "; gripper tip off the outline: max {:.3e} m, rms {:.3e} m; max rotation error {:.3e} rad",
                            report.max_deviation, report.rms_deviation, report.max_rot_error
                        )
                    } else {
                        String::new()
                    },
                })
                .collect(),
            metadata: vec![
                ("dt", trace.settings.dt.to_string()),
                ("points", trace.outline.len().to_string()),
                ("closed", trace.closed.to_string()),
                ("plane", trace.plane.to_string()),
                ("scale", trace.scale.to_string()),
                ("speed", trace.speed.to_string()),
                ("max_deviation", report.max_deviation.to_string()),
                ("rms_deviation", report.rms_deviation.to_string()),
            ],
        }
    }
}
