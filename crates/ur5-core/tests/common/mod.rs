//! Helpers shared by the integration tests: seeded proptest settings, joint strategies and an
//! independent forward kinematics (the plain standard-DH product).
#![allow(dead_code)]

use std::f64::consts::PI;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use ur5_core::nalgebra::{Matrix4, Vector3};
use ur5_core::{Joints, Pose, Twist};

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

/// The UR5 by the plain standard-DH product A₁(q₁)···A₆(q₆), each
/// A = Rz(θ)·Tz(d)·Tx(a)·Rx(α) written out as a 4×4 matrix, with cos α and sin α evaluated
/// as they are (cos(π/2) ≈ 6e-17).
pub fn fk_dh(q: &Joints) -> Matrix4<f64> {
    let d = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823];
    let a = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0];
    let alpha = [PI / 2.0, 0.0, 0.0, PI / 2.0, -PI / 2.0, 0.0];
    (0..6).fold(Matrix4::identity(), |g, i| {
        let (st, ct) = q[i].sin_cos();
        let (sa, ca) = alpha[i].sin_cos();
        #[rustfmt::skip]
        let link = Matrix4::new(
            ct, -st * ca, st * sa, a[i] * ct,
            st, ct * ca, -ct * sa, a[i] * st,
            0.0, sa, ca, d[i],
            0.0, 0.0, 0.0, 1.0,
        );
        g * link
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
