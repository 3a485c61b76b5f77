//! Controller benchmarks: one control tick (update, speed bound, safety checks, step; within
//! the default real-arm acceleration and jerk limits, the command shaped), without them too
//! (`*_step/unlimited`), and a whole run to the precise tolerances on a fixed pose pair.
//!
//! Run with `cargo bench --bench control`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Bencher, Criterion, criterion_group, criterion_main};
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

/// Times ticks of whole runs: each batch of `iters` ticks drives controllers from `build` (built
/// outside the timing) through as many ticks of their run as it needs, so the figure is the
/// average tick of the run, from the first full-speed step to the converging tail.
fn run_ticks<C: Iterator>(b: &mut Bencher, build: impl Fn() -> C) {
    let run = build().count() as u64;
    b.iter_custom(|iters| {
        let mut total = Duration::ZERO;
        let mut left = iters;
        while left > 0 {
            let mut controller = build();
            let n = left.min(run);
            let start = Instant::now();
            for _ in 0..n {
                black_box(controller.next());
            }
            total += start.elapsed();
            left -= n;
        }
        total
    });
}

fn ticks(c: &mut Criterion) {
    let (q0, goal) = pair();
    let robot = Robot::ur5();
    let rr = Settings::precise(Method::ResolvedRate);
    let tj = Settings::precise(Method::TransposeJacobian);
    let dls = Settings::precise(Method::DampedLeastSquares);
    c.bench_function("rr_step", |b| {
        run_ticks(b, || {
            ResolvedRate::new(robot.clone(), &q0, goal, rr).expect("valid")
        })
    });
    c.bench_function("tj_step", |b| {
        run_ticks(b, || {
            TransposeJacobian::new(robot.clone(), &q0, goal, tj, StepSize::Fixed).expect("valid")
        })
    });
    c.bench_function("dls_step", |b| {
        run_ticks(b, || {
            DampedLeastSquares::new(robot.clone(), &q0, goal, dls, Damping::default())
                .expect("valid")
        })
    });
    let (rr, tj, dls) = (unlimited(rr), unlimited(tj), unlimited(dls));
    c.bench_function("rr_step/unlimited", |b| {
        run_ticks(b, || {
            ResolvedRate::new(robot.clone(), &q0, goal, rr).expect("valid")
        })
    });
    c.bench_function("tj_step/unlimited", |b| {
        run_ticks(b, || {
            TransposeJacobian::new(robot.clone(), &q0, goal, tj, StepSize::Fixed).expect("valid")
        })
    });
    c.bench_function("dls_step/unlimited", |b| {
        run_ticks(b, || {
            DampedLeastSquares::new(robot.clone(), &q0, goal, dls, Damping::default())
                .expect("valid")
        })
    });
}

/// `s` without the (default) real-arm acceleration and jerk limits.
fn unlimited(mut s: Settings) -> Settings {
    s.safety.max_joint_acceleration = f64::INFINITY;
    s.safety.max_joint_jerk = f64::INFINITY;
    s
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
