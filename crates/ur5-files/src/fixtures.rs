//! Runs of the tasks for the tests of the log and the figure, each default run made once per
//! test binary.

use std::sync::OnceLock;

use ur5_core::control::Method;
use ur5_core::task::{MovePlace, Plan, SegmentReport, TaskStep, Trace, TracePlan, TraceReport};
use ur5_core::{Choice, Robot};

use crate::{RunLog, RunView, TraceLog};

/// A move-and-place run, with what its log and figure need.
pub(crate) struct MovePlaceRun {
    pub robot: Robot,
    pub task: MovePlace,
    pub plan: Plan,
    pub steps: Vec<TaskStep>,
    pub reports: Vec<SegmentReport>,
}

impl MovePlaceRun {
    /// Plans and runs `task` to its end.
    pub fn run(task: MovePlace) -> Self {
        let robot = Robot::ur5();
        let mut run = task.run(&robot).expect("the task plans");
        let steps: Vec<TaskStep> = run.by_ref().collect();
        Self {
            plan: *run.plan(),
            reports: run.reports().to_vec(),
            robot,
            task,
            steps,
        }
    }

    /// What the writers take.
    pub fn log(&self) -> RunLog<'_> {
        RunLog {
            robot: &self.robot,
            task: &self.task,
            plan: &self.plan,
            method: self.task.method.name(),
        }
    }

    /// What the log and the figure show.
    pub fn view(&self) -> RunView<'_> {
        self.log().view(&self.reports)
    }
}

/// A trace run, with what its log and figure need.
pub(crate) struct TraceRun {
    pub robot: Robot,
    pub trace: Trace,
    pub plan: TracePlan,
    pub steps: Vec<TaskStep>,
    pub report: TraceReport,
}

impl TraceRun {
    /// Plans and runs `trace` to its end.
    pub fn run(trace: Trace) -> Self {
        let robot = Robot::ur5();
        let mut run = trace.run(&robot).expect("the outline plans");
        let steps: Vec<TaskStep> = run.by_ref().collect();
        Self {
            plan: run.plan().clone(),
            report: run.report(),
            robot,
            trace,
            steps,
        }
    }

    /// What the writers take.
    pub fn log(&self) -> TraceLog<'_> {
        TraceLog {
            robot: &self.robot,
            trace: &self.trace,
            plan: &self.plan,
            method: self.trace.method.name(),
        }
    }

    /// What the log and the figure show.
    pub fn view(&self) -> RunView<'_> {
        self.log().view(&self.report)
    }
}

/// The default resolved-rate move-and-place task.
pub(crate) fn default_run() -> &'static MovePlaceRun {
    static RUN: OnceLock<MovePlaceRun> = OnceLock::new();
    RUN.get_or_init(|| MovePlaceRun::run(MovePlace::new(Method::ResolvedRate)))
}

/// The built-in tree traced by analytic IK.
pub(crate) fn trace_run() -> &'static TraceRun {
    static RUN: OnceLock<TraceRun> = OnceLock::new();
    RUN.get_or_init(|| TraceRun::run(Trace::tree(Method::Ik)))
}
