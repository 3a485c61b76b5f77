//! Forward kinematics and Jacobians: the product of exponentials against the plain DH product,
//! the closed form against the product of exponentials, both Jacobians against central finite
//! differences of fk, manipulability against its closed form.

mod common;

use approx::assert_relative_eq;
use proptest::prelude::*;
use ur5_core::nalgebra::Matrix4;
use ur5_core::{FactoredJacobian, Jacobian, Joints, Manipulability, Robot, Twist, UrGeometry};

/// Central differences of fk: column i of J_b is (g⁻¹ ∂g/∂qᵢ)^∨, of J_s is (∂g/∂qᵢ g⁻¹)^∨.
fn finite_difference_jacobians(robot: &Robot, q: &Joints) -> (Jacobian, Jacobian) {
    const H: f64 = 1e-6;
    let g_inv = robot.fk_poe(q).inverse().to_homogeneous();
    let (mut body, mut space) = (Jacobian::zeros(), Jacobian::zeros());
    for i in 0..6 {
        let mut plus = *q;
        let mut minus = *q;
        plus[i] += H;
        minus[i] -= H;
        let dg: Matrix4<f64> = (robot.fk_poe(&plus).to_homogeneous()
            - robot.fk_poe(&minus).to_homogeneous())
            / (2.0 * H);
        body.set_column(i, &Twist::vee(&(g_inv * dg)).to_vector());
        space.set_column(i, &Twist::vee(&(dg * g_inv)).to_vector());
    }
    (body, space)
}

proptest! {
    #![proptest_config(common::config(10_000))]

    #[test]
    fn poe_matches_dh_product(q in common::joints_full_range()) {
        let robot = Robot::ur5();
        prop_assert!(common::max_diff(&robot.fk_poe(&q).to_homogeneous(), &common::fk_dh(&q)) <= 1e-12);
    }

    #[test]
    fn closed_form_matches_poe(q in common::joints_full_range()) {
        let robot = Robot::ur5();
        prop_assert!(common::max_diff(&robot.fk(&q).to_homogeneous(), &robot.fk_poe(&q).to_homogeneous()) <= 1e-12);
        for (a, b) in robot.frames(&q).iter().zip(robot.frames_poe(&q).iter()) {
            prop_assert!(common::max_diff(&a.to_homogeneous(), &b.to_homogeneous()) <= 1e-12);
        }
        let (g, jb) = robot.fk_and_body_jacobian(&q);
        let (g_poe, jb_poe) = robot.fk_and_body_jacobian_poe(&q);
        prop_assert!(common::max_diff(&g.to_homogeneous(), &g_poe.to_homogeneous()) <= 1e-12);
        prop_assert!((jb - jb_poe).amax() <= 1e-12);
        prop_assert!((robot.body_jacobian(&q) - jb_poe).amax() <= 1e-12);
        prop_assert!((robot.space_jacobian(&q) - robot.space_jacobian_poe(&q)).amax() <= 1e-12);
    }
}

proptest! {
    #![proptest_config(common::config(2_000))]

    #[test]
    fn jacobians_match_finite_differences(q in common::joints_full_range()) {
        let robot = Robot::ur5();
        let (body, space) = finite_difference_jacobians(&robot, &q);
        prop_assert!((robot.body_jacobian(&q) - body).amax() <= 1e-6);
        prop_assert!((robot.space_jacobian(&q) - space).amax() <= 1e-6);
        prop_assert!((robot.fk_and_body_jacobian_poe(&q).1 - body).amax() <= 1e-6);
        prop_assert!((robot.space_jacobian_poe(&q) - space).amax() <= 1e-6);
    }

    #[test]
    fn space_jacobian_is_adjoint_of_body(q in common::joints()) {
        let robot = Robot::ur5();
        let expected = ur5_core::se3::adjoint(&robot.fk(&q)) * robot.body_jacobian(&q);
        prop_assert!((robot.space_jacobian(&q) - expected).amax() <= 1e-12);
    }

    #[test]
    fn determinant_matches_closed_form(q in common::joints()) {
        let robot = Robot::ur5();
        let numeric = robot.body_jacobian(&q).determinant().abs();
        let closed = UrGeometry::UR5.jacobian_det(&q).abs();
        prop_assert!((numeric - closed).abs() <= 1e-12);
        prop_assert!((robot.manipulability(&q).det - closed).abs() <= 1e-12);
    }
}

#[test]
fn home_pose_is_the_published_one() {
    let g = Robot::ur5().fk(&Joints::zeros());
    assert_relative_eq!(g.translation.vector.x, -0.81725, epsilon = 1e-12);
    assert_relative_eq!(g.translation.vector.y, -0.19145, epsilon = 1e-12);
    assert_relative_eq!(g.translation.vector.z, 0.089159 - 0.09465, epsilon = 1e-12);
}

#[test]
fn last_frame_is_tool0() {
    let robot = Robot::ur5();
    let q = Joints::new(0.4, -1.0, 1.2, 0.3, -0.7, 2.0);
    assert_eq!(robot.frames(&q)[5], robot.fk(&q));
}

/// Each of the three factors of det J_b vanishes at its singularity, and every measure with it.
#[test]
fn manipulability_vanishes_at_each_singularity() {
    let robot = Robot::ur5();
    let ur = UrGeometry::UR5;
    // Wrist centre on the joint-1 axis: a₂ cos q₂ + a₃ cos(q₂+q₃) + d₅ sin(q₂+q₃+q₄) = 0.
    let q2 = -1.2_f64;
    let q3 = (-(ur.a2 * q2.cos() + 0.05) / ur.a3).acos() - q2;
    let reach = ur.a2 * q2.cos() + ur.a3 * (q2 + q3).cos();
    assert!(reach.abs() < ur.d5);
    let q4 = (-reach / ur.d5).asin() - q2 - q3;
    for q in [
        Joints::new(0.3, -1.0, 0.0, -0.5, 1.0, 0.2), // elbow stretched
        Joints::new(0.3, -1.0, 1.2, -0.5, 0.0, 0.2), // wrist axes aligned
        Joints::new(0.3, q2, q3, q4, 1.0, 0.2),      // wrist centre on the base axis
    ] {
        let m = robot.manipulability(&q);
        assert!(m.det < 1e-12, "{q:?}: {m:?}");
        assert!(
            m.sigma_min < 1e-9 && m.inverse_condition < 1e-9,
            "{q:?}: {m:?}"
        );
        assert!(m.smallest() < 1e-9, "{q:?}: {m:?}");
    }
    let m = robot.manipulability(&Joints::new(0.3, -1.0, 1.2, -0.5, 1.0, 0.2));
    assert!(m.smallest() > 1e-3, "{m:?}");
}

/// Away from singularities the three measures match an independent computation: the singular
/// values as square roots of the eigenvalues of J_bᵀJ_b, the determinant from an LU
/// factorisation; the smallest measure is one of the three and below the other two.
#[test]
fn manipulability_measures_match_the_eigenvalues_of_jt_j() {
    let robot = Robot::ur5();
    for q in [
        Joints::new(0.3, -1.0, 1.2, -0.5, 1.0, 0.2),
        Joints::new(-1.1, -2.0, 0.4, 0.9, -2.2, 3.0),
        Joints::new(2.5, -0.3, -1.9, -1.2, 0.7, -0.4),
    ] {
        let j = robot.body_jacobian(&q);
        let eigen = (j.transpose() * j).symmetric_eigen().eigenvalues;
        let (low, high) = (eigen.min().sqrt(), eigen.max().sqrt());
        let det = j.lu().determinant().abs();
        let m = robot.manipulability(&q);
        assert_relative_eq!(m.sigma_min, low, max_relative = 1e-9);
        assert_relative_eq!(m.inverse_condition, low / high, max_relative = 1e-9);
        assert_relative_eq!(m.det, det, max_relative = 1e-9);
        let measures = [m.sigma_min, m.inverse_condition, m.det];
        assert!(measures.contains(&m.smallest()), "{m:?}");
        assert!(measures.iter().all(|&x| m.smallest() <= x), "{m:?}");
    }
}

#[test]
fn manipulability_of_zero_jacobian_is_zero() {
    let m = Manipulability::of(&Jacobian::zeros());
    assert_eq!((m.sigma_min, m.inverse_condition, m.det), (0.0, 0.0, 0.0));
}

#[test]
fn check_joints_names_the_bad_joint() {
    let q = Joints::new(0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0);
    let err = ur5_core::check_joints(&q, "q").unwrap_err();
    assert!(matches!(
        err,
        ur5_core::Error::NonFiniteJoint { joint: 3, .. }
    ));
    assert!(err.to_string().contains("joint 3"), "{err}");
    assert!(ur5_core::check_joints(&Joints::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0), "q").is_err());
    assert!(ur5_core::check_joints(&Joints::zeros(), "q").is_ok());
}

#[test]
fn wrap_angle_stays_in_range() {
    use std::f64::consts::PI;
    for x in [-7.0, -PI, -1e-17, 0.0, 1.0, PI, 3.5 * PI, 100.0] {
        let w = ur5_core::wrap_angle(x);
        assert!((-PI..=PI).contains(&w), "{x} -> {w}");
        assert_relative_eq!(
            (x - w) / (2.0 * PI),
            ((x - w) / (2.0 * PI)).round(),
            epsilon = 1e-12
        );
    }
}

/// The tracker agrees with the SVD to 1e-9 relative along a trajectory at the controllers' speed
/// limit and on unrelated configurations (where it takes the SVD), on the Jacobian factored in
/// frame 1 (UR arms) and by LU (other chains), and its determinant is the closed-form one.
#[test]
fn manipulability_tracker_matches_the_svd() {
    let robot = Robot::ur5();
    let mut trackers = [(); 2].map(|_| ur5_core::ManipulabilityTracker::new());
    let (a, b) = (
        Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2),
        Joints::new(-2.0, -0.6, -1.0, 0.5, 0.1, -1.0),
    );
    // 0.008 rad on the joint that moves most: 1 rad/s at 125 Hz.
    let steps = ((b - a).amax() / 0.008).ceil() as usize;
    let mut runner = proptest::test_runner::TestRunner::new(common::config(1));
    let random = common::joints();
    let (mut worst_min, mut worst_ratio) = (0.0_f64, 0.0_f64);
    for k in 0..steps + 1000 {
        let q = if k <= steps {
            a + (b - a) * (k as f64 / steps as f64)
        } else {
            use proptest::strategy::ValueTree;
            random.new_tree(&mut runner).expect("a sample").current()
        };
        let j = robot.body_jacobian(&q);
        let exact = Manipulability::of(&j);
        let factored = [
            robot.fk_jacobian_and_floor_heights(&q).1,
            FactoredJacobian::general(&j),
        ];
        for (tracker, f) in trackers.iter_mut().zip(&factored) {
            let fast = tracker.measure(f);
            worst_min = worst_min.max((fast.sigma_min / exact.sigma_min - 1.0).abs());
            worst_ratio =
                worst_ratio.max((fast.inverse_condition / exact.inverse_condition - 1.0).abs());
            let det = robot
                .ur_geometry()
                .expect("a UR arm")
                .jacobian_det(&q)
                .abs();
            assert!(
                (fast.det - det).abs() <= 1e-12 * det.max(1e-3),
                "{q:?}: {fast:?} {exact:?}"
            );
        }
    }
    assert!(worst_min <= 1e-9, "sigma_min off by {worst_min:e}");
    assert!(
        worst_ratio <= 1e-9,
        "inverse condition off by {worst_ratio:e}"
    );
    // Non-finite input neither panics nor poisons the next call.
    let mut nan = robot.body_jacobian(&a);
    nan[(2, 3)] = f64::NAN;
    let [tracker, _] = &mut trackers;
    let _ = tracker.measure(&FactoredJacobian::general(&nan));
    let j = robot.body_jacobian(&b);
    let m = tracker.measure(&FactoredJacobian::general(&j));
    assert!((m.sigma_min - Manipulability::of(&j).sigma_min).abs() < 1e-13);
}
