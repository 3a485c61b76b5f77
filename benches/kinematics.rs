//! Kinematics benchmarks: the UR5 closed forms, IK on other models, the generic product of
//! exponentials, and the `k` crate's forward kinematics and Jacobian on the same chain loaded
//! from the project's URDF.
//!
//! Run with `cargo bench --bench kinematics`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ur5::calibration::Calibration;
use ur5::{Joints, Robot, UrModel};

const URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/crates/ur5-core/urdf/ur5.urdf");

fn configuration() -> Joints {
    Joints::new(0.1, -1.2, 1.4, -1.8, -1.4, 0.3)
}

fn ur5(c: &mut Criterion) {
    let robot = Robot::ur5();
    let q = configuration();
    let pose = robot.fk(&q);
    c.bench_function("fk", |b| b.iter(|| robot.fk(black_box(&q))));
    c.bench_function("frames", |b| b.iter(|| robot.frames(black_box(&q))));
    c.bench_function("body_jacobian", |b| {
        b.iter(|| robot.body_jacobian(black_box(&q)))
    });
    c.bench_function("fk_and_body_jacobian", |b| {
        b.iter(|| robot.fk_and_body_jacobian(black_box(&q)))
    });
    c.bench_function("space_jacobian", |b| {
        b.iter(|| robot.space_jacobian(black_box(&q)))
    });
    c.bench_function("ik_all", |b| b.iter(|| robot.ik(black_box(&pose), 0.0)));
    c.bench_function("manipulability", |b| {
        b.iter(|| robot.manipulability(black_box(&q)))
    });
    c.bench_function("poe/fk", |b| b.iter(|| robot.fk_poe(black_box(&q))));
    c.bench_function("poe/fk_and_body_jacobian", |b| {
        b.iter(|| robot.fk_and_body_jacobian_poe(black_box(&q)))
    });
}

/// `ik_all/<model>`: every solution on other models, at the same joint angles.
fn models(c: &mut Criterion) {
    let q = configuration();
    for model in [UrModel::Ur5e, UrModel::Ur10e] {
        let robot = Robot::ur(model);
        let pose = robot.fk(&q);
        c.bench_function(&format!("ik_all/{model}"), |b| {
            b.iter(|| robot.ik(black_box(&pose), 0.0))
        });
    }
}

/// `ik_calibrated`: every solution of a calibrated UR5e (the fitted arm's analytic solutions
/// refined on the calibrated chain), at the same joint angles.
fn calibrated(c: &mut Criterion) {
    let file = include_str!("../crates/ur5-core/tests/data/ur5e_calibration.yaml");
    let calibration = Calibration::from_yaml_str(file).expect("the example calibration parses");
    let robot = Robot::ur_calibrated(UrModel::Ur5e, &calibration).expect("a UR arm");
    let pose = robot.fk(&configuration());
    c.bench_function("ik_calibrated", |b| {
        b.iter(|| robot.ik(black_box(&pose), 0.0))
    });
    // `ik_calibrated/spread`: the mean of a call over 2,000 poses of configurations spread over
    // the joints' ranges, one after another; near the chain's reach boundaries some branches
    // have no solution and are sought and reported.
    let poses: Vec<_> = (0..2000)
        .map(|m| {
            robot.fk(&Joints::from_fn(|i, _| {
                ((m * 6 + i) as f64 * 0.618_033_988_7 + 0.3).sin() * 3.1
            }))
        })
        .collect();
    let mut next = 0;
    c.bench_function("ik_calibrated/spread", |b| {
        b.iter(|| {
            next = (next + 1) % poses.len();
            robot.ik(black_box(&poses[next]), 0.0)
        })
    });
}

fn k_crate(c: &mut Criterion) {
    let chain = k::Chain::<f64>::from_urdf_file(URDF_PATH).expect("the project's URDF loads in k");
    let tip = chain
        .find("wrist_3_link-tool0_fixed_joint")
        .expect("tool0 joint in the URDF");
    let arm = k::SerialChain::from_end(tip);
    let q = configuration();
    let q = q.as_slice();
    c.bench_function("k/fk", |b| {
        b.iter(|| {
            arm.set_joint_positions_unchecked(black_box(q));
            arm.end_transform()
        })
    });
    c.bench_function("k/jacobian", |b| {
        b.iter(|| {
            arm.set_joint_positions_unchecked(black_box(q));
            k::jacobian(&arm)
        })
    });
}

criterion_group!(benches, ur5, models, calibrated, k_crate);
criterion_main!(benches);
