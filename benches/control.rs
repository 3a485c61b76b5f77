//! Controller benchmarks: one control tick (update, speed bound, safety checks, step) and a
//! whole run to the precise tolerances on a fixed pose pair.
//!
//! Run with `cargo bench --bench control`.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use ur5::control::{
    DampedLeastSquares, Damping, Method, ResolvedRate, Settings, StepSize, TransposeJacobian,
};
use ur5::{Joints, Pose, Robot};

/// A start and a goal 0.25 m and 30° apart, both elbow up over the table.
fn pair() -> (Joints, Pose) {
    let robot = Robot::ur5();
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
    let goal = robot.fk(&Joints::new(0.8, -1.0, 1.0, -1.5, -1.4, 0.5));
    (q0, goal)
}

fn ticks(c: &mut Criterion) {
    let (q0, goal) = pair();
    let robot = Robot::ur5();
    let rr = Settings::precise(Method::ResolvedRate);
    let tj = Settings::precise(Method::TransposeJacobian);
    let dls = Settings::precise(Method::DampedLeastSquares);
    c.bench_function("rr_step", |b| {
        b.iter_batched_ref(
            || ResolvedRate::new(robot.clone(), &q0, goal, rr).expect("valid"),
            |c| black_box(c.next()),
            BatchSize::SmallInput,
        )
    });
    c.bench_function("tj_step", |b| {
        b.iter_batched_ref(
            || {
                TransposeJacobian::new(robot.clone(), &q0, goal, tj, StepSize::Fixed)
                    .expect("valid")
            },
            |c| black_box(c.next()),
            BatchSize::SmallInput,
        )
    });
    c.bench_function("dls_step", |b| {
        b.iter_batched_ref(
            || {
                DampedLeastSquares::new(robot.clone(), &q0, goal, dls, Damping::default())
                    .expect("valid")
            },
            |c| black_box(c.next()),
            BatchSize::SmallInput,
        )
    });
}

fn converge(c: &mut Criterion) {
    let (q0, goal) = pair();
    let robot = Robot::ur5();
    let mut group = c.benchmark_group("converge");
    group.sample_size(20);
    group.bench_function("rr", |b| {
        b.iter(|| {
            ResolvedRate::new(
                robot.clone(),
                &q0,
                goal,
                Settings::precise(Method::ResolvedRate),
            )
            .expect("valid")
            .count()
        })
    });
    group.bench_function("tj", |b| {
        b.iter(|| {
            let s = Settings::precise(Method::TransposeJacobian);
            TransposeJacobian::new(robot.clone(), &q0, goal, s, StepSize::Fixed)
                .expect("valid")
                .count()
        })
    });
    group.bench_function("dls", |b| {
        b.iter(|| {
            let s = Settings::precise(Method::DampedLeastSquares);
            DampedLeastSquares::new(robot.clone(), &q0, goal, s, Damping::default())
                .expect("valid")
                .count()
        })
    });
    group.finish();
}

criterion_group!(benches, ticks, converge);
criterion_main!(benches);
