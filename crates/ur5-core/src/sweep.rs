//! The robustness sweep: the move-and-place task over many random start/target pairs, for each
//! method, with success rates, abort reasons and error quantiles.
//!
//! Pair i of a sweep with seed s is drawn from its own generator, seeded by (s, i), so a result
//! depends only on the seed and the index, never on how many threads share the work. A pair
//! whose four goal poses have no common IK branch above the floor and clear of singularities
//! is infeasible for every method and left out of the rates.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_xorshift::XorShiftRng;
use rayon::prelude::*;

use crate::control::{Method, Outcome, Preset, Settings};
use crate::task::{FreeMotion, GOAL_SEGMENTS, HomeRule, MovePlace, gripper_down};
use crate::{Error, Pose, Result, Robot};

/// Smallest and largest distance of a goal from the base axis (m).
pub const RADIUS: (f64, f64) = (0.3, 0.75);

/// Lowest and highest gripper height of a goal (m).
pub const HEIGHT: (f64, f64) = (0.02, 0.25);

/// Smallest distance between the start and the target (m).
pub const MIN_SEPARATION: f64 = 0.2;

/// What a sweep runs.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sweep {
    /// The number of random pairs.
    pub n: usize,
    /// The seed of the pairs.
    pub seed: u64,
    /// The methods, each run on every feasible pair.
    pub methods: Vec<Method>,
    /// The controller settings.
    pub preset: Preset,
    /// How each task chooses home.
    pub home: HomeRule,
    /// How the Jacobian methods move between configurations.
    pub free_motion: FreeMotion,
    /// The joint-acceleration limit of every method (rad/s²; infinite for none;
    /// [`crate::REAL_ARM_ACCELERATION`] by default).
    pub max_joint_acceleration: f64,
    /// The joint-jerk limit of every method (rad/s³; infinite for none; [`crate::REAL_ARM_JERK`]
    /// by default).
    pub max_joint_jerk: f64,
}

impl Default for Sweep {
    /// 1000 pairs, seed 1, every method, the precise preset, the best home, free motion along
    /// the joint path, the real-arm acceleration and jerk limits.
    fn default() -> Self {
        Self {
            n: 1000,
            seed: 1,
            methods: vec![
                Method::Ik,
                Method::ResolvedRate,
                Method::TransposeJacobian,
                Method::DampedLeastSquares,
            ],
            preset: Preset::Precise,
            home: HomeRule::Best,
            free_motion: FreeMotion::JointPath,
            max_joint_acceleration: crate::REAL_ARM_ACCELERATION,
            max_joint_jerk: crate::REAL_ARM_JERK,
        }
    }
}

/// A random start/target pair: gripper-down poses with random yaw, uniform over the annulus
/// [`RADIUS`] around the base axis and the heights [`HEIGHT`], at least [`MIN_SEPARATION`]
/// apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// The gripper's start pose.
    pub start: Pose,
    /// The gripper's target pose.
    pub target: Pose,
}

/// Pair `index` of the sweep with `seed`, for a robot of [`size_scale`] `scale` (1 for the UR5):
/// the radii and the separation are multiplied by it.
///
/// [`size_scale`]: crate::task::size_scale
pub fn pair(seed: u64, index: usize, scale: f64) -> Pair {
    // SplitMix64's increment spreads the indices over the generator's seeds.
    let mixed = seed
        ^ (index as u64)
            .wrapping_add(1)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15);
    let mut rng = XorShiftRng::seed_from_u64(mixed);
    let mut goal = || {
        let (r0, r1) = (RADIUS.0 * scale, RADIUS.1 * scale);
        // Uniform over the annulus' area: r² uniform.
        let r = rng.random_range(r0 * r0..r1 * r1).sqrt();
        let azimuth = rng.random_range(-PI..PI);
        let z = rng.random_range(HEIGHT.0..HEIGHT.1);
        let yaw = rng.random_range(-PI..PI);
        gripper_down(r * azimuth.cos(), r * azimuth.sin(), z, yaw)
    };
    let start = goal();
    loop {
        let target = goal();
        let apart = (target.translation.vector - start.translation.vector).norm();
        if apart >= MIN_SEPARATION * scale {
            return Pair { start, target };
        }
    }
}

/// How one task of a sweep ended.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum TaskEnd {
    /// Every segment converged.
    Converged,
    /// A segment aborted, spent its step budget or could not start; the reason's short name
    /// ([`crate::control::AbortReason::name`], `step_budget`, `start_error`).
    Failed(String),
    /// The plan was refused although the goals are feasible (e.g. no safe home).
    Unplannable(String),
}

/// One task of a sweep: a method on a pair.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TaskResult {
    /// The pair's index.
    pub index: usize,
    /// The method.
    pub method: Method,
    /// How it ended.
    pub end: TaskEnd,
    /// Gripper errors (d_SO3, d_R3) at the start and the target, where reached.
    pub errors: [Option<(f64, f64)>; 2],
    /// Ticks run.
    pub steps: usize,
    /// The largest horizontal distance from the vertical lines (m), over the vertical
    /// segments run.
    pub max_vertical_deviation: f64,
    /// Wall-clock time of planning and running (s); the only figure that varies between runs.
    pub compute_time: f64,
}

/// The result of a sweep: one entry per pair, the tasks of the feasible ones.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SweepResult {
    /// What was run.
    pub sweep: Sweep,
    /// Per pair, in index order: `None` if infeasible, else the result of each method in the
    /// order of [`Sweep::methods`].
    pub pairs: Vec<Option<Vec<TaskResult>>>,
}

impl Sweep {
    /// Runs the sweep on all cores; `progress` is called with the number of pairs done after
    /// each pair (from any thread). Refuses n = 0 and an empty method list.
    pub fn run(&self, robot: &Robot, progress: &(dyn Fn(usize) + Sync)) -> Result<SweepResult> {
        self.run_until(robot, progress, &AtomicBool::new(false))
    }

    /// [`Sweep::run`], stopped early once `stop` is set (from any thread): the pairs not yet
    /// begun are skipped, those under way finish, and if any was skipped the result is
    /// [`Error::Stopped`] with the number done.
    pub fn run_until(
        &self,
        robot: &Robot,
        progress: &(dyn Fn(usize) + Sync),
        stop: &AtomicBool,
    ) -> Result<SweepResult> {
        if self.n == 0 || self.methods.is_empty() {
            return Err(Error::InvalidSetting {
                name: if self.n == 0 { "n" } else { "methods" },
                value: 0.0,
                requirement: "at least one",
            });
        }
        let pairs = self.run_range(robot, 0..self.n, progress, stop)?;
        Ok(SweepResult {
            sweep: self.clone(),
            pairs,
        })
    }

    /// The pairs `range` of the sweep (in parallel, in index order), as [`Sweep::run_until`]
    /// runs them: a share of the sweep for one machine of many, each pair the same wherever it
    /// runs (its randomness comes from the seed and its index). Assemble the shares with
    /// [`SweepResult::from_shares`].
    pub fn run_range(
        &self,
        robot: &Robot,
        range: std::ops::Range<usize>,
        progress: &(dyn Fn(usize) + Sync),
        stop: &AtomicBool,
    ) -> Result<Vec<Option<Vec<TaskResult>>>> {
        let total = range.len();
        let done = AtomicUsize::new(0);
        let pairs: Option<Vec<_>> = range
            .into_par_iter()
            .map(|i| {
                if stop.load(Ordering::Relaxed) {
                    return None;
                }
                let result = self.run_pair(robot, i);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                Some(result)
            })
            .collect();
        pairs.ok_or(Error::Stopped {
            done: done.into_inner(),
            total,
            unit: "pairs",
        })
    }

    /// Pair `index` by every method, or `None` if it is infeasible.
    pub fn run_pair(&self, robot: &Robot, index: usize) -> Option<Vec<TaskResult>> {
        let scale = crate::task::size_scale(robot);
        self.run_tasks(robot, index, &pair(self.seed, index, scale))
    }

    /// The settings of `method`: the preset's with the sweep's acceleration and jerk limits.
    pub fn settings(&self, method: Method) -> Settings {
        let mut s = Settings::preset(self.preset, method);
        s.safety.max_joint_acceleration = self.max_joint_acceleration;
        s.safety.max_joint_jerk = self.max_joint_jerk;
        s
    }

    /// `pair` (numbered `index`) by every method, or `None` if it is infeasible: its four goal
    /// poses have no common IK branch above the floor and clear of singularities.
    pub fn run_tasks(&self, robot: &Robot, index: usize, pair: &Pair) -> Option<Vec<TaskResult>> {
        let Pair { start, target } = *pair;
        let task = |method| MovePlace {
            start,
            target,
            line_speed: MovePlace::default_line_speed(method, &self.settings(method).safety),
            settings: self.settings(method),
            home: self.home,
            free_motion: self.free_motion,
            ..MovePlace::new(method)
        };
        // The goals' IK does not depend on the method or the home rule.
        task(Method::Ik).goal_configurations(robot).ok()?;
        Some(
            self.methods
                .iter()
                .map(|&method| run_task(robot, &task(method), index))
                .collect(),
        )
    }
}

/// Runs one task to its end.
fn run_task(robot: &Robot, task: &MovePlace, index: usize) -> TaskResult {
    let clock = Instant::now();
    let mut result = TaskResult {
        index,
        method: task.method,
        end: TaskEnd::Converged,
        errors: [None, None],
        steps: 0,
        max_vertical_deviation: 0.0,
        compute_time: 0.0,
    };
    match task.run(robot) {
        Err(e) => result.end = TaskEnd::Unplannable(e.to_string()),
        Ok(mut run) => {
            result.steps = run.by_ref().count();
            let reports = run.reports();
            for (k, &segment) in GOAL_SEGMENTS.iter().enumerate() {
                result.errors[k] = reports
                    .iter()
                    .find(|r| r.segment == segment && r.finish.outcome == Outcome::Converged)
                    .map(|r| r.gripper_error);
            }
            result.max_vertical_deviation = reports
                .iter()
                .filter_map(|r| r.max_vertical_deviation)
                .fold(0.0, f64::max);
            if !run.converged() {
                let failed = reports
                    .iter()
                    .find(|r| r.finish.outcome != Outcome::Converged);
                let reason = match failed.map(|r| r.finish.outcome) {
                    Some(Outcome::Aborted { reason }) => reason.name(),
                    Some(_) => "step_budget",
                    None => "start_error",
                };
                result.end = TaskEnd::Failed(reason.to_owned());
            }
        }
    }
    result.compute_time = clock.elapsed().as_secs_f64();
    result
}

/// Median, 95th percentile and largest value (nearest rank), or `None` for no values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantiles {
    /// The median.
    pub median: f64,
    /// The 95th percentile.
    pub p95: f64,
    /// The largest value.
    pub max: f64,
}

impl Quantiles {
    /// The quantiles of `values` (NaN-free), by the nearest-rank rule.
    pub fn of(mut values: Vec<f64>) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        values.sort_by(f64::total_cmp);
        let rank =
            |p: f64| values[((p * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1];
        Some(Self {
            median: rank(0.5),
            p95: rank(0.95),
            max: values[values.len() - 1],
        })
    }
}

/// The figures of one method over the feasible pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodSummary {
    /// The method.
    pub method: Method,
    /// Tasks run (the feasible pairs).
    pub tasks: usize,
    /// Tasks in which every segment converged.
    pub successes: usize,
    /// successes / tasks.
    pub success_rate: f64,
    /// The failures by reason: an abort reason's name, `step_budget`, `start_error`, or
    /// `unplannable` (no safe home for this rule).
    pub aborts: BTreeMap<String, usize>,
    /// d_R3 (m) at both goals of the successful tasks.
    pub d_r3: Option<Quantiles>,
    /// d_SO3 at both goals of the successful tasks.
    pub d_so3: Option<Quantiles>,
    /// Ticks per successful task.
    pub steps: Option<Quantiles>,
    /// Compute time per task (s).
    pub compute_time: Option<Quantiles>,
    /// The largest vertical-approach deviation over the successful tasks (m).
    pub max_vertical_deviation: f64,
}

/// One line: `rr: 99.5 % (199 of 200); failures: singular 1` (or `failures: none`).
impl std::fmt::Display for MethodSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {:.1} % ({} of {}); failures: ",
            self.method,
            100.0 * self.success_rate,
            self.successes,
            self.tasks
        )?;
        if self.aborts.is_empty() {
            return f.write_str("none");
        }
        let failures: Vec<String> = self
            .aborts
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        f.write_str(&failures.join(", "))
    }
}

impl SweepResult {
    /// The result of `sweep` from the results of its pairs run in shares ([`Sweep::run_range`]),
    /// given in index order, every pair once; refused when they do not add up to its `n` pairs.
    pub fn from_shares(
        sweep: Sweep,
        shares: impl IntoIterator<Item = Vec<Option<Vec<TaskResult>>>>,
    ) -> Result<Self> {
        let pairs: Vec<_> = shares.into_iter().flatten().collect();
        let in_order = pairs.iter().enumerate().all(|(i, p)| {
            p.as_ref()
                .is_none_or(|tasks| tasks.iter().all(|t| t.index == i))
        });
        if pairs.len() != sweep.n || !in_order {
            return Err(Error::InvalidSetting {
                name: "sweep shares",
                value: pairs.len() as f64,
                requirement: "the sweep's pairs, each once, in index order",
            });
        }
        Ok(Self { sweep, pairs })
    }

    /// The number of feasible pairs.
    pub fn feasible(&self) -> usize {
        self.pairs.iter().filter(|p| p.is_some()).count()
    }

    /// Every task of `method`, in pair order.
    pub fn tasks(&self, method: Method) -> impl Iterator<Item = &TaskResult> {
        self.pairs
            .iter()
            .flatten()
            .flat_map(|tasks| tasks.iter())
            .filter(move |t| t.method == method)
    }

    /// The figures of each method, in the order of [`Sweep::methods`].
    pub fn summaries(&self) -> Vec<MethodSummary> {
        self.sweep
            .methods
            .iter()
            .map(|&m| self.summary(m))
            .collect()
    }

    fn summary(&self, method: Method) -> MethodSummary {
        let tasks: Vec<&TaskResult> = self.tasks(method).collect();
        let ok: Vec<&&TaskResult> = tasks
            .iter()
            .filter(|t| t.end == TaskEnd::Converged)
            .collect();
        let mut aborts = BTreeMap::new();
        for t in &tasks {
            let reason = match &t.end {
                TaskEnd::Converged => continue,
                TaskEnd::Failed(r) => r.clone(),
                TaskEnd::Unplannable(_) => "unplannable".to_owned(),
            };
            *aborts.entry(reason).or_insert(0) += 1;
        }
        let errors = |pick: fn(&(f64, f64)) -> f64| {
            Quantiles::of(
                ok.iter()
                    .flat_map(|t| t.errors.iter().flatten().map(pick))
                    .collect(),
            )
        };
        MethodSummary {
            method,
            tasks: tasks.len(),
            successes: ok.len(),
            success_rate: if tasks.is_empty() {
                0.0
            } else {
                ok.len() as f64 / tasks.len() as f64
            },
            aborts,
            d_r3: errors(|e| e.1),
            d_so3: errors(|e| e.0),
            steps: Quantiles::of(ok.iter().map(|t| t.steps as f64).collect()),
            compute_time: Quantiles::of(tasks.iter().map(|t| t.compute_time).collect()),
            max_vertical_deviation: ok
                .iter()
                .map(|t| t.max_vertical_deviation)
                .fold(0.0, f64::max),
        }
    }
}
