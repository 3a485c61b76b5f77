//! The lane-by-lane solver against the plain one, and its AVX2 build against its portable one.

use std::f64::consts::PI;

use nalgebra::{Rotation3, Vector3};
use rand::{RngExt, SeedableRng};

use super::*;

/// Configurations spread over the joint space, with 8 solutions for most.
pub(super) fn configurations() -> impl Iterator<Item = Joints> {
    (0..500).map(|n| {
        let x = n as f64;
        Joints::from_fn(|i, _| {
            crate::wrap_angle(x * (0.7 + 0.37 * i as f64) + 0.3 * i as f64) * 0.999
        })
    })
}

/// Poses of every kind [`Robot::ik`] meets: generic, wrist-singular (q₅ = 0, π), stretched
/// and folded arms (q₃ = 0, π), the shoulder singularity, and random poses (mostly
/// unreachable), each also 1e-10 off SO(3).
fn poses_of_every_kind() -> Vec<Pose> {
    let ur = UrGeometry::UR5;
    let mut configurations: Vec<Joints> = configurations().collect();
    for (n, q) in configurations.clone().into_iter().take(100).enumerate() {
        let mut q = q;
        q[4] = if n % 2 == 0 { 0.0 } else { PI };
        q[2] = match n % 3 {
            0 => 0.0,
            1 => PI,
            _ => q[2],
        };
        configurations.push(q);
    }
    configurations.push(Joints::new(0.3, -2.1480205381021324, 1.0, 0.3, 0.8, 0.2));
    let mut poses: Vec<Pose> = configurations.iter().map(|q| ur.fk(q)).collect();
    let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(2);
    for _ in 0..500 {
        let axis = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let at = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
        poses.push(Pose::from_parts(
            at.into(),
            Rotation3::from_scaled_axis(axis * 3.0),
        ));
    }
    let off_so3: Vec<Pose> = poses.iter().map(|p| off_so3(p, 1e-10)).collect();
    poses.extend(off_so3);
    poses
}

/// `pose` with one entry of its rotation moved by `by`.
fn off_so3(pose: &Pose, by: f64) -> Pose {
    let mut m = pose.rotation.into_inner();
    m[(0, 1)] += by;
    Pose::from_parts(pose.translation, Rotation3::from_matrix_unchecked(m))
}

/// [`Robot::ik`] as dispatched (compiled for AVX2 where the CPU has it) answers bit for bit
/// as the portable build of the same code.
#[test]
fn dispatched_ik_is_the_portable_ik_bit_for_bit() {
    #[cfg(target_arch = "x86_64")]
    if !std::arch::is_x86_feature_detected!("avx2") {
        eprintln!("no AVX2 on this CPU: Robot::ik is the portable build, compared with itself");
    }
    let robot = Robot::ur5();
    let (mut eight, mut empty) = (0, 0);
    let poses = poses_of_every_kind()
        .into_iter()
        .flat_map(|p| [(p, 0.0), (p, 1.3)]);
    for (pose, q6) in poses.chain(oracle_poses(20_000, 3)) {
        let a = robot.ik(&pose, q6).unwrap();
        let b = robot.ik_portable(&pose, q6).unwrap();
        assert_eq!(a.len(), b.len(), "{pose:?}");
        assert_eq!(
            format!("{:?}", a.unreachable()),
            format!("{:?}", b.unreachable())
        );
        assert_eq!(a.radius.to_bits(), b.radius.to_bits());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.branch, y.branch);
            assert_eq!(x.q.map(f64::to_bits), y.q.map(f64::to_bits), "{pose:?}");
        }
        eight += usize::from(a.len() == 8);
        empty += usize::from(a.is_empty());
    }
    assert!(eight > 500 && empty > 500, "{eight} {empty}");
}

/// `n` poses with a preferred q₆ each, in equal parts: forward kinematics of random
/// configurations; of wrist-singular ones (q₅ = 0 or π) and of ones near that (|q₅| or
/// π − |q₅| from 1e-13 to 1e-5); of stretched and folded arms (q₃ = 0, π); of the shoulder
/// singularity (the wrist centre |d₄| from the base axis, p₅·x₁ = 0); poses with the wrist
/// centre on the base axis or just inside |d₄| of it; random poses in a 2 m cube (mostly out
/// of reach); and each of the reachable kinds 1e-10 off SO(3).
fn oracle_poses(n: usize, seed: u64) -> Vec<(Pose, f64)> {
    let ur = UrGeometry::UR5;
    let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    const KINDS: usize = 8;
    for m in 0..n {
        let mut q = Joints::from_fn(|_, _| rng.random_range(-PI..PI));
        let rotation =
            Rotation3::from_scaled_axis(Vector3::from_fn(|_, _| rng.random_range(-2.0..2.0)));
        let q6 = if rng.random_bool(0.5) {
            0.0
        } else {
            rng.random_range(-PI..PI)
        };
        let pose = match m % KINDS {
            0 => ur.fk(&q),
            1 => {
                q[4] = if rng.random_bool(0.5) { 0.0 } else { PI };
                ur.fk(&q)
            }
            2 => {
                let near = [1e-13, 1e-11, 1e-9, 1e-7, 1e-5][rng.random_range(0..5)];
                let near = if rng.random_bool(0.5) { near } else { -near };
                q[4] = if rng.random_bool(0.5) {
                    near
                } else {
                    PI - near
                };
                ur.fk(&q)
            }
            3 => {
                q[2] = if rng.random_bool(0.5) { 0.0 } else { PI };
                ur.fk(&q)
            }
            4 => {
                // q₄ such that p₅·x₁ = a₂c₂ + a₃c₂₃ + d₅s₂₃₄ = 0, where it exists.
                let reach = ur.a2 * q[1].cos() + ur.a3 * (q[1] + q[2]).cos();
                let s234 = (-reach / ur.d5).clamp(-1.0, 1.0);
                let q234 = if rng.random_bool(0.5) {
                    s234.asin()
                } else {
                    PI - s234.asin()
                };
                q[3] = q234 - q[1] - q[2];
                ur.fk(&q)
            }
            5 => {
                let z6 = rotation * Vector3::z();
                let rho = [0.0, 1e-9, 0.5 * ur.d4, ur.d4 - 1e-13][rng.random_range(0..4)];
                let angle: f64 = rng.random_range(-PI..PI);
                let p5 = Vector3::new(
                    rho * angle.cos(),
                    rho * angle.sin(),
                    rng.random_range(-0.5..0.8),
                );
                Pose::from_parts((p5 + z6 * ur.d6).into(), rotation)
            }
            6 => {
                let at = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
                Pose::from_parts(at.into(), rotation)
            }
            _ => off_so3(&ur.fk(&q), 1e-10),
        };
        out.push((pose, q6));
    }
    out
}

/// Whether two angles are within `tol` modulo 2π.
fn same_angle(a: f64, b: f64, tol: f64) -> bool {
    crate::wrap_angle(a - b).abs() <= tol
}

/// Why two answers differ, if they do: length, branch labels, joints (to `tol`, modulo 2π),
/// the reason for missing branches (its distances to `tol`) and the course choice.
fn difference(a: &IkSolutions, b: &IkSolutions, tol: f64) -> Option<String> {
    if a.len() != b.len() {
        return Some(format!("{} against {} solutions", a.len(), b.len()));
    }
    for (x, y) in a.iter().zip(b) {
        if x.branch != y.branch || !(0..6).all(|i| same_angle(x.q[i], y.q[i], tol)) {
            return Some(format!("{x:?} against {y:?}"));
        }
    }
    let near = |x: f64, y: f64| (x - y).abs() <= tol;
    let same_reason = match (a.unreachable(), b.unreachable()) {
        (None, None) => true,
        (
            Some(Unreachable::WristNearBaseAxis { distance: x, .. }),
            Some(Unreachable::WristNearBaseAxis { distance: y, .. }),
        ) => near(x, y),
        (
            Some(Unreachable::ElbowOutOfReach { distance: x, .. }),
            Some(Unreachable::ElbowOutOfReach { distance: y, .. }),
        ) => near(x, y),
        (
            Some(Unreachable::Inaccurate { d_so3: r, d_r3: p }),
            Some(Unreachable::Inaccurate { d_so3: s, d_r3: t }),
        ) => near(r, s) && near(p, t),
        _ => false,
    };
    if !same_reason {
        return Some(format!(
            "{:?} against {:?}",
            a.unreachable(),
            b.unreachable()
        ));
    }
    if a.course().map(|s| s.branch) != b.course().map(|s| s.branch) {
        return Some("the course choices differ".into());
    }
    None
}

/// The lane-by-lane solver [`Robot::ik`] runs answers as the plain [`scalar::solve`]: the same
/// solutions in the same order, branch labels and reasons, joints to 1e-12.
#[test]
fn lanes_answer_as_the_plain_solver() {
    let robot = Robot::ur5();
    let poses = oracle_poses(100_000, 1);
    let (mut solutions, mut empty) = (0, 0);
    for (pose, q6) in &poses {
        let fast = robot.ik(pose, *q6).unwrap();
        let plain = scalar::solve(&robot, pose, *q6).unwrap();
        if let Some(why) = difference(&fast, &plain, 1e-12) {
            {
                let show = |a: &IkSolutions| {
                    a.iter()
                        .map(|s| format!("{:?} {}\n", s.q.as_slice(), s.branch))
                        .collect::<String>()
                };
                panic!(
                    "{pose:?}, q6 preferred {q6}: {why}\nfast {:?}\n{}plain {:?}\n{}",
                    fast.unreachable(),
                    show(&fast),
                    plain.unreachable(),
                    show(&plain)
                );
            }
        }
        solutions += fast.len();
        empty += usize::from(fast.is_empty());
    }
    // Most poses of every kind but the unreachable ones have solutions.
    assert!(solutions > 500_000 && empty > 15_000, "{solutions} {empty}");
}
