//! Safety checks: floor heights against the URDF model's link frames, each violation on a
//! configuration built to cause it, and the speed bound.

mod common;

use proptest::prelude::*;
use ur5_core::safety::Measure;
use ur5_core::{ArmPoint, Joints, Robot, SafetyLimits, Violation};

proptest! {
    #![proptest_config(common::config(2_000))]

    /// The DH frames and the URDF's link frames put the joint centres at different places along
    /// the horizontal joint axes, but at the same heights; base_link shares base's z.
    #[test]
    fn floor_heights_agree_with_the_urdf_model(q in common::joints()) {
        let urdf = Robot::from_urdf_str(ur5_core::urdf::UR5_URDF, "base_link", "tool0").expect("URDF loads");
        let a = Robot::ur5().floor_heights(&q);
        let b = urdf.floor_heights(&q);
        for ((pa, za), (pb, zb)) in a.iter().zip(b.iter()) {
            prop_assert_eq!(pa, pb);
            prop_assert!((za - zb).abs() < 1e-12, "{:?}: {} vs {}", pa, za, zb);
        }
    }

    /// The one-pass evaluation of a control tick equals fk, J_b and the floor heights taken
    /// separately, for the closed form and the URDF model.
    #[test]
    fn one_pass_kinematics_match_the_separate_ones(q in common::joints()) {
        let urdf = Robot::from_urdf_str(ur5_core::urdf::UR5_URDF, "base_link", "tool0").expect("URDF loads");
        for robot in [Robot::ur5(), urdf] {
            let (pose, jacobian, heights) = robot.fk_jacobian_and_floor_heights(&q);
            prop_assert_eq!(pose, robot.fk(&q));
            prop_assert!((jacobian.body() - robot.body_jacobian(&q)).amax() < 1e-14);
            prop_assert_eq!(heights, robot.floor_heights(&q));
        }
    }
}

#[test]
fn each_violation_is_named() {
    let robot = Robot::ur5();
    let limits = SafetyLimits::default();
    let good = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
    let m = limits.check(&robot, &good).expect("a safe configuration");
    assert!(m.smallest() >= limits.singularity_threshold);

    let mut nan = good;
    nan[3] = f64::NAN;
    assert_eq!(
        limits.check(&robot, &nan),
        Err(Violation::NonFinite { joint: 4 })
    );

    let mut beyond = good;
    beyond[0] = 7.0;
    assert_eq!(
        limits.check(&robot, &beyond),
        Err(Violation::JointLimit {
            joint: 1,
            value: 7.0
        })
    );

    // Upper arm pointing down: the elbow goes 0.115 m below the floor.
    let low = Joints::new(0.3, 0.5, -1.0, -1.6, -1.5, 0.2);
    let heights = robot.floor_heights(&low);
    assert_eq!(heights[0].0, ArmPoint::Elbow);
    assert!((heights[0].1 - (0.089159 - 0.425 * 0.5_f64.sin())).abs() < 1e-12);
    let lowest = heights
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("six points");
    assert_eq!(
        limits.check(&robot, &low),
        Err(Violation::Floor {
            point: lowest.0,
            z: lowest.1
        })
    );

    // Wrist axes aligned, q5 = 0.
    let mut singular = good;
    singular[4] = 0.0;
    match limits.check(&robot, &singular) {
        Err(Violation::Singular { measure, value }) => {
            assert!(value < 1e-9, "{measure:?} {value}");
            assert_eq!(measure, Measure::Determinant);
        }
        other => panic!("expected a singularity, got {other:?}"),
    }
    assert!(
        Violation::Singular {
            measure: Measure::SigmaMin,
            value: 1e-4
        }
        .to_string()
        .contains("sigma_min")
    );
}

#[test]
fn floor_margin_is_respected_at_the_gripper() {
    let robot = Robot::ur5();
    let heights = robot.floor_heights(&Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2));
    let gripper = heights[5].1;
    let tool0 = heights[4].1;
    // Gripper pointing roughly down: the tip is about 0.13 m below the flange.
    assert!(
        (tool0 - gripper - ur5_core::frames::GRIPPER_LENGTH).abs() < 0.02,
        "{heights:?}"
    );
    let strict = SafetyLimits {
        floor_margin: gripper + 1e-6,
        ..SafetyLimits::default()
    };
    let q = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
    assert!(matches!(
        strict.check(&robot, &q),
        Err(Violation::Floor {
            point: ArmPoint::Gripper,
            ..
        })
    ));
}
