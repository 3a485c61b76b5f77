//! Helpers shared by the integration tests: seeded proptest settings, joint strategies and an
//! independent forward kinematics (the plain standard-DH product), a closed-form reference
//! sampled into a trajectory.
#![allow(dead_code)]

use std::f64::consts::PI;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use ur5_core::nalgebra::{Matrix4, Vector2, Vector3};
use ur5_core::{Elbow, Joints, Pose, Robot, Shoulder, Twist, Wrist};

/// Seeded settings so every run checks the same cases.
pub fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(20261213),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Joint angles uniform in [−π, π]⁶.
pub fn joints() -> impl Strategy<Value = Joints> {
    proptest::array::uniform6(-PI..PI).prop_map(Joints::from)
}

/// Joint angles uniform in [−2π, 2π]⁶, the UR5's whole range.
pub fn joints_full_range() -> impl Strategy<Value = Joints> {
    proptest::array::uniform6(-2.0 * PI..2.0 * PI).prop_map(Joints::from)
}

/// The UR5's (d₁, a₂, a₃, d₄, d₅, d₆), Universal Robots' published figures.
pub const UR5_TABLE: [f64; 6] = [0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823];

/// The UR5 by the plain standard-DH product A₁(q₁)···A₆(q₆) ([`dh_frames`]).
pub fn fk_dh(q: &Joints) -> Matrix4<f64> {
    dh_frames(&UR5_TABLE, q)[5]
}

/// The DH frames 1…6 at `q` of the UR arm with (d₁, a₂, a₃, d₄, d₅, d₆) = `t`: A₁(q₁)···Aᵢ(qᵢ),
/// each A = Rz(θ)·Tz(d)·Tx(a)·Rx(α) written out as a 4×4 matrix, with cos α and sin α evaluated
/// as they are (cos(π/2) ≈ 6e-17).
pub fn dh_frames(t: &[f64; 6], q: &Joints) -> [Matrix4<f64>; 6] {
    let [d1, a2, a3, d4, d5, d6] = *t;
    let d = [d1, 0.0, 0.0, d4, d5, d6];
    let a = [0.0, a2, a3, 0.0, 0.0, 0.0];
    let alpha = [PI / 2.0, 0.0, 0.0, PI / 2.0, -PI / 2.0, 0.0];
    let mut g = Matrix4::identity();
    std::array::from_fn(|i| {
        let (st, ct) = q[i].sin_cos();
        let (sa, ca) = alpha[i].sin_cos();
        #[rustfmt::skip]
        let link = Matrix4::new(
            ct, -st * ca, st * sa, a[i] * ct,
            st, ct * ca, -ct * sa, a[i] * st,
            0.0, sa, ca, d[i],
            0.0, 0.0, 0.0, 1.0,
        );
        g *= link;
        g
    })
}

/// The largest entry of |a − b|.
pub fn max_diff(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).abs().max()
}

/// A pose from a rotation vector and a translation.
pub fn pose(w: [f64; 3], p: [f64; 3]) -> Pose {
    Pose::from_parts(
        Vector3::from(p).into(),
        ur5_core::se3::exp_so3(&Vector3::from(w)),
    )
}

/// The twist of a rigid motion's matrix logarithm, for checks on exp.
pub fn twist(v: [f64; 3], w: [f64; 3]) -> Twist {
    Twist::new(Vector3::from(v), Vector3::from(w))
}

/// The labels read off the joint positions of `frames(q)`, or `None` where a label is within
/// `margin` of its boundary. Independent of the solver's own arithmetic.
pub fn labels_from_geometry(
    robot: &Robot,
    q: &Joints,
    margin: f64,
) -> Option<(Shoulder, Elbow, Wrist)> {
    let f = robot.frames(q);
    let origin = |i: usize| f[i].translation.vector;
    // DH frame i lies on joint i + 1: shoulder, elbow, wrist 1, wrist 2, wrist 3.
    let (shoulder, elbow, wrist1, wrist2, wrist3) =
        (origin(0), origin(1), origin(2), origin(3), origin(4));
    // Shoulder: the offset from the arm plane along the wrist-1 axis, against "left" of the reach.
    let reach = wrist3.xy().normalize();
    let left = Vector2::new(-reach.y, reach.x);
    let offset = (wrist2 - wrist1).xy();
    let side = offset.dot(&left);
    // Elbow: above the shoulder–wrist line, horizontal axis pointing to the wrist's side.
    let outward = (wrist1 - shoulder).xy();
    if outward.norm() < margin {
        return None;
    }
    let h = outward.normalize();
    let plane = |p: Vector3<f64>| Vector2::new((p - shoulder).xy().dot(&h), p.z - shoulder.z);
    let (w, e) = (plane(wrist1), plane(elbow));
    let above = w.x * e.y - w.y * e.x;
    // Wrist: wrist 3 above wrist 2, or when level farther out.
    let rise = wrist3.z - wrist2.z;
    let out = (wrist3 - wrist2).xy().dot(&h);
    if side.abs() < margin || above.abs() < margin || (rise.abs() < margin && rise.abs() > 1e-9) {
        return None;
    }
    let wrist_up = if rise.abs() <= 1e-9 {
        out > 0.0
    } else {
        rise > 0.0
    };
    Some((
        if side > 0.0 {
            Shoulder::Left
        } else {
            Shoulder::Right
        },
        if above > 0.0 { Elbow::Up } else { Elbow::Down },
        if wrist_up { Wrist::Up } else { Wrist::Down },
    ))
}

/// `f` sampled every `spacing` seconds over `duration`, the last sample at the end.
pub fn sampled(
    f: impl Fn(f64) -> ur5_core::Pose,
    duration: f64,
    spacing: f64,
) -> ur5_core::control::Trajectory {
    let n = (duration / spacing).round() as usize;
    let times: Vec<f64> = (0..=n).map(|k| duration * k as f64 / n as f64).collect();
    let poses = times.iter().map(|&t| f(t)).collect();
    ur5_core::control::Trajectory::new(times, poses).expect("a trajectory")
}

/// `settings` without acceleration or jerk limits: for the tests of what the controllers do
/// unshaped (the quintic joint moves, the constant-speed lines, the raw control laws);
/// `motion_limits.rs` tests them within the limits.
pub fn unlimited(mut settings: ur5_core::control::Settings) -> ur5_core::control::Settings {
    settings.safety.max_joint_acceleration = f64::INFINITY;
    settings.safety.max_joint_jerk = f64::INFINITY;
    settings
}
