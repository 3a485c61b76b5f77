//! Task benchmarks: the whole default move-and-place task for each method, planning included,
//! no logging (`move_place/*`; `move_place/*/unlimited` without the real-arm limits); with the MCAP log written to memory (`log/*`); the built-in tree
//! traced by resolved rate (`trace/rr`); and a small robustness sweep on all cores, from which
//! tasks per second follow (`sweep/100`, 100 pairs × 4 methods).
//!
//! Run with `cargo bench --bench task`.

use std::io::Cursor;

use criterion::{Criterion, criterion_group, criterion_main};
use ur5::Choice;
use ur5::Robot;
use ur5::control::Method;
use ur5::sweep::Sweep;
use ur5::task::{MovePlace, TaskStep, Trace};
use ur5_files::{RunLog, write_mcap_to};

fn move_place(c: &mut Criterion) {
    let robot = Robot::ur5();
    let mut group = c.benchmark_group("move_place");
    group.sample_size(20);
    for method in [
        Method::Ik,
        Method::ResolvedRate,
        Method::TransposeJacobian,
        Method::DampedLeastSquares,
    ] {
        let task = MovePlace::new(method);
        group.bench_function(method.name(), |b| {
            b.iter(|| task.run(&robot).expect("the default task plans").count())
        });
    }
    // Without the (default) real-arm acceleration and jerk limits: the course project's
    // unshaped commands.
    for method in [
        Method::Ik,
        Method::ResolvedRate,
        Method::TransposeJacobian,
        Method::DampedLeastSquares,
    ] {
        let mut task = MovePlace::new(method);
        task.settings.safety.max_joint_acceleration = f64::INFINITY;
        task.settings.safety.max_joint_jerk = f64::INFINITY;
        // Its line speed as the CLI's for these settings (0.02 m/s for tj).
        task.line_speed = MovePlace::default_line_speed(method, &task.settings.safety);
        group.bench_function(format!("{}/unlimited", method.name()), |b| {
            b.iter(|| task.run(&robot).expect("the default task plans").count())
        });
    }
    group.finish();
}

/// The default resolved-rate task run and logged: the steps collected, then the whole MCAP log
/// written into a buffer; returns the log's size.
fn run_and_log(robot: &Robot, task: &MovePlace) -> usize {
    let mut run = task.run(robot).expect("the default task plans");
    let steps: Vec<TaskStep> = run.by_ref().collect();
    let log = RunLog {
        robot,
        task,
        plan: run.plan(),
        method: task.method.name(),
    };
    write_mcap_to(Cursor::new(Vec::new()), &log.view(run.reports()), &steps)
        .expect("the log is written")
        .into_inner()
        .len()
}

fn log(c: &mut Criterion) {
    let robot = Robot::ur5();
    let mut group = c.benchmark_group("log");
    group.sample_size(10);
    let task = MovePlace::new(Method::ResolvedRate);
    group.bench_function(task.method.name(), |b| {
        b.iter(|| run_and_log(&robot, &task))
    });
    group.finish();
}

fn trace(c: &mut Criterion) {
    let robot = Robot::ur5();
    let mut group = c.benchmark_group("trace");
    group.sample_size(20);
    let task = Trace::tree(Method::ResolvedRate);
    group.bench_function("rr", |b| {
        b.iter(|| task.run(&robot).expect("the tree plans").count())
    });
    group.finish();
}

fn sweep(c: &mut Criterion) {
    let robot = Robot::ur5();
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    let sweep = Sweep {
        n: 100,
        ..Sweep::default()
    };
    group.bench_function("100", |b| {
        b.iter(|| sweep.run(&robot, &|_| {}).expect("runs").feasible())
    });
    group.finish();
}

criterion_group!(benches, move_place, log, trace, sweep);
criterion_main!(benches);
