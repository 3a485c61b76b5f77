//! Move-and-place benchmarks: the whole default task for each method, planning included, no
//! logging (`move_place/*`); and with the MCAP log written to memory (`log/*`).
//!
//! Run with `cargo bench --bench task`.

use std::io::Cursor;

use criterion::{Criterion, criterion_group, criterion_main};
use ur5::Robot;
use ur5::task::{MovePlace, TaskMethod, TaskStep};
use ur5_cli::{RunLog, write_mcap_to};

fn move_place(c: &mut Criterion) {
    let robot = Robot::ur5();
    let mut group = c.benchmark_group("move_place");
    group.sample_size(20);
    for method in [
        TaskMethod::Ik,
        TaskMethod::ResolvedRate,
        TaskMethod::TransposeJacobian,
        TaskMethod::DampedLeastSquares,
    ] {
        let task = MovePlace::new(method);
        group.bench_function(method.as_str(), |b| {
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
        method: task.method.as_str(),
    };
    write_mcap_to(Cursor::new(Vec::new()), &log, &steps, run.reports())
        .expect("the log is written")
        .into_inner()
        .len()
}

fn log(c: &mut Criterion) {
    let robot = Robot::ur5();
    let mut group = c.benchmark_group("log");
    group.sample_size(10);
    let task = MovePlace::new(TaskMethod::ResolvedRate);
    group.bench_function(task.method.as_str(), |b| {
        b.iter(|| run_and_log(&robot, &task))
    });
    group.finish();
}

criterion_group!(benches, move_place, log);
criterion_main!(benches);
