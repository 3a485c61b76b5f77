//! Move-and-place benchmarks: the whole default task for each method, planning included, no
//! logging.
//!
//! Run with `cargo bench --bench task`.

use criterion::{Criterion, criterion_group, criterion_main};
use ur5::Robot;
use ur5::task::{MovePlace, TaskMethod};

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

criterion_group!(benches, move_place);
criterion_main!(benches);
