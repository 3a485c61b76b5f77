//! Analytic inverse kinematics against forward kinematics (the product of exponentials, not the
//! closed form IK verifies itself with), branch labels against the joint positions, degenerate
//! and unreachable poses, the selection policies and the gripper offset.

mod common;

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use proptest::prelude::*;
use ur5_core::frames::{gripper_in_tool0, gripper_pose, tool0_goal};
use ur5_core::ik::DUPLICATE_TOL;
use ur5_core::metrics::pose_distance;
use ur5_core::nalgebra::{Vector2, Vector3};
use ur5_core::{
    Elbow, Error, IkSolution, Joints, Pose, Robot, Shoulder, Unreachable, Wrist, wrap_angle,
};

fn same_joints(a: &Joints, b: &Joints, tol: f64) -> bool {
    (0..6).all(|i| wrap_angle(a[i] - b[i]).abs() < tol)
}

proptest! {
    #![proptest_config(common::config(10_000))]

    #[test]
    fn every_solution_reproduces_the_pose(q in common::joints_full_range()) {
        let robot = Robot::ur5();
        let pose = robot.fk(&q);
        let solutions = robot.ik(&pose, q[5]).unwrap();
        prop_assert!(!solutions.is_empty());
        prop_assert!(solutions.len() <= 8);
        for s in &solutions {
            let (d_so3, d_r3) = pose_distance(&robot.fk_poe(&s.q), &pose);
            prop_assert!(d_so3 <= 1e-9 && d_r3 <= 1e-9, "{s:?}: {d_so3:e} {d_r3:e}");
            prop_assert!(s.q.iter().all(|x| (-PI..=PI).contains(x)));
        }
        prop_assert!(
            solutions.iter().any(|s| same_joints(&s.q, &q, 1e-7)),
            "{q:?} not among {:?}", solutions.as_slice()
        );
        // No two solutions alike, no branch twice.
        let all = solutions.as_slice();
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                prop_assert!(!same_joints(&a.q, &b.q, DUPLICATE_TOL));
                prop_assert_ne!(a.branch, b.branch);
            }
        }
    }

    #[test]
    fn labels_match_the_joint_positions(q in common::joints()) {
        let robot = Robot::ur5();
        for s in &robot.ik(&robot.fk(&q), q[5]).unwrap() {
            if let Some((shoulder, elbow, wrist)) = common::labels_from_geometry(&robot, &s.q, 1e-6) {
                prop_assert_eq!(s.branch.shoulder, shoulder, "{:?}", s);
                prop_assert_eq!(s.branch.elbow, elbow, "{:?}", s);
                prop_assert_eq!(s.branch.wrist, wrist, "{:?}", s);
            }
        }
    }
}

proptest! {
    #![proptest_config(common::config(2_000))]

    /// Gripper-down goals over the table, the main use: level wrists, labels by "out".
    #[test]
    fn gripper_down_goals(x in -0.7..0.7f64, y in -0.7..0.7f64, z in 0.0..0.4f64, yaw in -PI..PI) {
        prop_assume!(Vector2::new(x, y).norm() > 0.25);
        let robot = Robot::ur5();
        let down = ur5_core::se3::exp_so3(&Vector3::new(PI, 0.0, 0.0)) * ur5_core::se3::exp_so3(&Vector3::new(0.0, 0.0, yaw));
        let goal = Pose::from_parts(Vector3::new(x, y, z).into(), down);
        let tool = tool0_goal(&goal);
        for s in &robot.ik(&tool, 0.0).unwrap() {
            let (d_so3, d_r3) = pose_distance(&gripper_pose(&robot.fk_poe(&s.q)), &goal);
            prop_assert!(d_so3 <= 1e-9 && d_r3 <= 1e-9);
            if let Some((shoulder, elbow, wrist)) = common::labels_from_geometry(&robot, &s.q, 1e-6) {
                prop_assert_eq!((s.branch.shoulder, s.branch.elbow, s.branch.wrist), (shoulder, elbow, wrist));
            }
        }
    }
}

#[test]
fn generic_poses_have_eight_distinct_solutions() {
    let robot = Robot::ur5();
    for q in [
        Joints::new(0.1, -1.2, 1.4, -1.8, -1.4, 0.3),
        Joints::new(-2.0, -0.6, -1.0, 0.5, 2.2, -1.0),
        Joints::new(1.0, -2.0, 0.8, -0.3, 0.9, 3.0),
    ] {
        let solutions = robot.ik(&robot.fk(&q), 0.0).unwrap();
        assert_eq!(solutions.len(), 8, "{q:?}");
        let mut branches: Vec<_> = solutions.iter().map(|s| s.branch).collect();
        branches.dedup();
        assert_eq!(branches.len(), 8);
        assert_eq!(solutions.unreachable(), None);
    }
}

#[test]
fn wrist_singularity_takes_the_preferred_q6() {
    let robot = Robot::ur5();
    let q = Joints::new(0.4, -1.0, 1.2, -0.5, 0.0, 0.7);
    let pose = robot.fk(&q);
    for preferred in [0.0, 0.7, -2.5] {
        let solutions = robot.ik(&pose, preferred).unwrap();
        assert!(!solutions.is_empty());
        for s in &solutions {
            assert!(s.q.iter().all(|x| x.is_finite()));
            let (d_so3, d_r3) = pose_distance(&robot.fk_poe(&s.q), &pose);
            assert!(d_so3 <= 1e-9 && d_r3 <= 1e-9);
            // Where the wrist is singular, one wrist branch keeps the preferred q6 and the
            // flipped one has it plus π.
            if s.q[4].sin().abs() < 1e-9 {
                let offset = wrap_angle(s.q[5] - preferred).abs();
                assert!(offset < 1e-12 || (offset - PI).abs() < 1e-12, "{s:?}");
            }
        }
        assert_eq!(solutions.len(), 8, "both wrist branches at sin q5 = 0");
    }
    // With the preferred value the original configuration itself comes back.
    assert!(
        robot
            .ik(&pose, 0.7)
            .unwrap()
            .iter()
            .any(|s| same_joints(&s.q, &q, 1e-9))
    );
}

#[test]
fn unreachable_poses_give_an_empty_set_and_a_reason() {
    let robot = Robot::ur5();
    let far = Pose::translation(3.0, 0.0, 0.0);
    let solutions = robot.ik(&far, 0.0).unwrap();
    assert!(solutions.is_empty());
    assert!(matches!(
        solutions.unreachable(),
        Some(Unreachable::ElbowOutOfReach { .. })
    ));
    // Tool pointing down with the wrist centre on the joint-1 axis.
    let on_axis = tool0_goal(&Pose::from_parts(
        Vector3::new(0.0, 0.0, 0.3).into(),
        ur5_core::se3::exp_so3(&Vector3::new(PI, 0.0, 0.0)),
    ));
    let on_axis = Pose::from_parts(Vector3::new(0.0, 0.0, 0.4).into(), on_axis.rotation);
    let solutions = robot.ik(&on_axis, 0.0).unwrap();
    assert!(solutions.is_empty());
    let reason = solutions.unreachable().unwrap();
    assert!(matches!(reason, Unreachable::WristNearBaseAxis { .. }));
    assert!(reason.to_string().contains("base axis"), "{reason}");
}

/// Every solution's forward kinematics (the product of exponentials) is within 1e-9 of `pose`
/// in both metrics.
fn assert_exact(robot: &Robot, pose: &Pose, solutions: &ur5_core::IkSolutions) {
    for s in solutions {
        assert!(s.q.iter().all(|x| x.is_finite()), "{s:?}");
        let (d_so3, d_r3) = pose_distance(&robot.fk_poe(&s.q), pose);
        assert!(d_so3 <= 1e-9 && d_r3 <= 1e-9, "{s:?}: {d_so3:e} {d_r3:e}");
    }
}

#[test]
fn boundary_poses_give_finite_answers() {
    let robot = Robot::ur5();
    // Arm stretched (q3 = 0), wrist centre exactly d4 from the base axis, and both at once;
    // the second with the wrist singular too.
    for q in [
        Joints::new(0.3, -0.4, 0.0, 0.5, 1.0, 0.2),
        Joints::new(0.3, -0.4, 0.0, -0.4, 0.0, 0.2),
        Joints::new(0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0),
    ] {
        let pose = robot.fk(&q);
        for preferred in [q[5], 0.0, 2.0] {
            let solutions = robot.ik(&pose, preferred).unwrap();
            assert!(!solutions.is_empty(), "{q:?}, q6 preferred {preferred}");
            assert_exact(&robot, &pose, &solutions);
        }
    }
}

/// Regression: at the wrist singularity q₆ took the preferred value, which fixes q₂₃₄ and so
/// wrist 1; for fk(0.3, −0.4, 0, −0.4, 0, 0.2) with q₆ preferred 0 wrist 1 then lay out of reach
/// on every branch and no solution came back. Now q₆ moves where that brings wrist 1 into reach
/// (step 6 of the `ik` module docs): every pose of a configuration gets an exact solution at
/// every distance from the singularity, and near it (but not at it) no fewer than 1e-5 away.
#[test]
fn every_configuration_is_solved_near_the_wrist_singularity() {
    use rand::{RngExt, SeedableRng};
    let robot = Robot::ur5();
    let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(5);
    let levels = [0.0, 1e-13, 1e-11, 1e-9, 1e-7, 1e-5];
    for _ in 0..10_000 {
        let mut q = Joints::from_fn(|_, _| rng.random_range(-PI..PI));
        let mut counts = [0usize; 11];
        // q5 = 0, 1e-13, −1e-13, 1e-11, −1e-11, …, 1e-5 (at 9), −1e-5 (at 10).
        for (n, q5) in levels.iter().flat_map(|&l| [l, -l]).skip(1).enumerate() {
            q[4] = q5;
            let pose = robot.fk(&q);
            let solutions = robot.ik(&pose, 0.0).unwrap();
            assert!(
                !solutions.is_empty(),
                "{q:?}: {:?}",
                solutions.unreachable()
            );
            assert_exact(&robot, &pose, &solutions);
            counts[n] = solutions.len();
        }
        // Near the singularity but not at it (|sin q5| above WRIST_SINGULAR_TOL: ±1e-9, ±1e-7),
        // no fewer solutions than 1e-5 away on the same side.
        for n in 5..9 {
            assert!(counts[n] >= counts[9 + (n + 1) % 2], "{q:?}: {counts:?}");
        }
    }
}

#[test]
fn invalid_input_is_refused() {
    let robot = Robot::ur5();
    let mut m = Pose::identity().to_homogeneous();
    m[(0, 3)] = f64::NAN;
    let bad = Pose::from_parts(
        Vector3::new(f64::NAN, 0.0, 0.0).into(),
        Pose::identity().rotation,
    );
    assert!(matches!(
        robot.ik(&bad, 0.0),
        Err(Error::NonFinitePose { what: "pose", .. })
    ));
    let skewed = ur5_core::nalgebra::Rotation3::from_matrix_unchecked(
        ur5_core::nalgebra::Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
    );
    let skewed = Pose::from_parts(Vector3::new(0.3, 0.3, 0.3).into(), skewed);
    assert!(matches!(
        robot.ik(&skewed, 0.0),
        Err(Error::NotRotation { .. })
    ));
    assert!(matches!(
        robot.ik(&Pose::identity(), f64::NAN),
        Err(Error::NonFiniteJoint { .. })
    ));
    let current = Joints::new(0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        robot.ik_nearest(&Pose::identity(), &current),
        Err(Error::NonFiniteJoint { joint: 2, .. })
    ));
    // A chain that is no UR arm: every joint about z.
    let stack =
        ur5_core::urdf::UR5_URDF.replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 1"/>"#);
    let urdf = Robot::from_urdf_str(&stack, "base_link", "tool0").unwrap();
    assert!(matches!(
        urdf.ik(&Pose::identity(), 0.0),
        Err(Error::IkUnavailable { .. })
    ));
}

#[test]
fn nearest_keeps_the_current_branch_and_turn() {
    let robot = Robot::ur5();
    let q = Joints::new(0.1, -1.2, 1.4, -1.8, -1.4, 0.3);
    let pose = robot.fk(&q);
    let nearest = robot
        .ik_nearest(&pose, &(q + Joints::repeat(0.05)))
        .unwrap()
        .unwrap();
    assert!(same_joints(&nearest.q, &q, 1e-9));
    assert!((nearest.q - q).amax() < 1e-9);
    // Joint 1 a full turn away: the ±2π variant within the limits is chosen.
    let mut turned = q;
    turned[0] -= TAU;
    let nearest = robot.ik_nearest(&pose, &turned).unwrap().unwrap();
    assert!((nearest.q - turned).amax() < 1e-9, "{nearest:?}");
    // Limits that admit no variant give none.
    let tight = [ur5_core::JointLimit {
        lower: 5.0,
        upper: 6.0,
    }; 6];
    assert_eq!(robot.ik(&pose, 0.0).unwrap().nearest(&q, &tight), None);
}

/// The course project's filter read off the arm itself: the first solution whose elbow lies
/// above the shoulder–wrist line, whose shoulder offset points right of the reach, and whose
/// wrist 3 lies outside wrist 2 where the wrist centre is within 0.3 m of the base axis (inside
/// beyond), all from the joint positions of `frames`.
#[test]
fn course_policy_follows_its_filter() {
    let robot = Robot::ur5();
    let down = ur5_core::se3::exp_so3(&Vector3::new(PI, 0.0, 0.0));
    let (mut near, mut far) = (0, 0);
    for n in 0..400 {
        let (angle, radius) = (n as f64 * 0.37, 0.152 + 0.5 * (n % 20) as f64 / 20.0);
        let at = Vector3::new(
            radius * angle.cos(),
            radius * angle.sin(),
            0.05 + 0.01 * (n % 7) as f64,
        );
        let goal = tool0_goal(&Pose::from_parts(at.into(), down));
        let solutions = robot.ik(&goal, 0.0).unwrap();
        let kept = |s: &&IkSolution| {
            let wrist_centre = robot.frames(&s.q)[4].translation.vector;
            let (shoulder, elbow, wrist) = common::labels_from_geometry(&robot, &s.q, 1e-6)
                .expect("gripper-down goals off the boundaries");
            let wrist_out = wrist == Wrist::Up;
            let wanted_out = wrist_centre.xy().norm() < 0.3;
            elbow == Elbow::Up && shoulder == Shoulder::Right && wrist_out == wanted_out
        };
        let expected = solutions.iter().find(kept).copied();
        assert_eq!(solutions.course(), expected, "{at:?}");
        if expected.is_some() {
            if radius < 0.3 { near += 1 } else { far += 1 }
        }
    }
    assert!(near > 50 && far > 150, "{near} {far}");
}

/// DESIGN: a gripper goal becomes a tool0 goal by right-multiplying with the inverse offset, and
/// fk(q) · g_tool0_gripper reproduces the gripper goal.
#[test]
fn gripper_offset_reproduces_the_gripper_goal() {
    let robot = Robot::ur5();
    let gripper_goal = Pose::from_parts(
        Vector3::new(0.30, -0.45, 0.05).into(),
        ur5_core::se3::exp_so3(&Vector3::new(PI, 0.0, 0.0)),
    );
    let solutions = robot.ik(&tool0_goal(&gripper_goal), 0.0).unwrap();
    assert!(!solutions.is_empty());
    for s in &solutions {
        let reached = robot.fk(&s.q) * gripper_in_tool0();
        let (d_so3, d_r3) = pose_distance(&reached, &gripper_goal);
        assert!(d_so3 <= 1e-9 && d_r3 <= 1e-9);
        // The flange sits 0.1303 m above the gripper point when the gripper points down.
        let flange = robot.fk(&s.q).translation.vector;
        assert!((flange - Vector3::new(0.30, -0.45, 0.05 + 0.1303)).norm() < 1e-9);
    }
}

/// Regression: rounding put the wrist centre 3e-17 m inside |d₄| on the shoulder singularity and
/// every solution was refused.
#[test]
fn shoulder_singularity_is_solved() {
    let robot = Robot::ur5();
    for q1 in [0.3, 1.1, 2.0, -0.7, 0.123] {
        let q = Joints::new(q1, -2.1480205381021324, 1.0, 0.3, 0.8, 0.2);
        let solutions = robot.ik(&robot.fk(&q), q[5]).unwrap();
        assert!(
            solutions.iter().any(|s| same_joints(&s.q, &q, 1e-6)),
            "{q:?}: {:?}",
            solutions.unreachable()
        );
    }
}

/// Regression: a rotation 1e-8 off SO(3) was accepted and then every candidate failed the
/// fk check against it; IK now solves for its projection onto SO(3).
#[test]
fn nearly_orthonormal_goal_is_solved() {
    let robot = Robot::ur5();
    let q = Joints::new(0.1, -1.2, 1.4, -1.8, -1.5, 0.3);
    let mut m = robot.fk(&q).to_homogeneous();
    m[(0, 1)] += 1e-8;
    let rotation = ur5_core::nalgebra::Rotation3::from_matrix_unchecked(
        m.fixed_view::<3, 3>(0, 0).into_owned(),
    );
    let pose = Pose::from_parts(robot.fk(&q).translation, rotation);
    let solutions = robot.ik(&pose, q[5]).unwrap();
    assert_eq!(solutions.len(), 8, "{:?}", solutions.unreachable());
    assert!(solutions.iter().any(|s| same_joints(&s.q, &q, 1e-7)));
}

/// Regression: a pose at 1e308 m said "wrist 1 is NaN m from the shoulder"; it is out of reach,
/// too far to measure, and the message says so with the arm's reach (a task adds "out of
/// reach"). A far but measurable pose keeps its distance.
#[test]
fn regression_far_pose_said_wrist_1_is_nan_m_away() {
    let robot = Robot::ur5();
    for x in [1e308, -1e308, f64::MAX] {
        let pose = Pose::from_parts(Vector3::new(x, 0.0, 0.0).into(), Default::default());
        let solutions = robot.ik(&pose, 0.0).unwrap();
        assert!(solutions.is_empty());
        let reason = solutions.unreachable().expect("a reason").to_string();
        assert!(
            reason.starts_with("wrist 1 is too far from the shoulder"),
            "{reason}"
        );
        assert!(
            !reason.contains("NaN") && !reason.contains("inf"),
            "{reason}"
        );
    }
    let pose = Pose::from_parts(Vector3::new(5.0, 0.0, 0.0).into(), Default::default());
    let reason = robot
        .ik(&pose, 0.0)
        .unwrap()
        .unreachable()
        .unwrap()
        .to_string();
    assert!(reason.starts_with("wrist 1 is "), "{reason}");
}

proptest! {
    #![proptest_config(common::config(2_000))]

    /// `branch_at` reads the label the solver gives every solution, on every model.
    #[test]
    fn branch_at_reads_the_solvers_labels(q in common::joints()) {
        for &model in <ur5_core::UrModel as ur5_core::Choice>::ALL {
            let robot = Robot::ur(model);
            let ur = *robot.ur_geometry().expect("a UR arm");
            for s in &robot.ik(&robot.fk(&q), q[5]).unwrap() {
                prop_assert_eq!(ur.branch_at(&s.q), s.branch, "{} at {:?}", model, s.q);
            }
        }
    }

    /// The elbow mirror reaches the same pose (the other solution of the planar arm) and is
    /// its own inverse.
    #[test]
    fn the_elbow_mirror_keeps_the_pose(q in common::joints()) {
        let robot = Robot::ur5();
        let ur = *robot.ur_geometry().expect("a UR arm");
        let mirror = ur.elbow_mirror(&q);
        prop_assert!((mirror[2] + q[2]).abs() < 1e-15);
        let (so3, r3) = ur5_core::metrics::pose_distance(&robot.fk(&mirror), &robot.fk(&q));
        prop_assert!(so3 < 1e-12 && r3 < 1e-12, "{so3:e} {r3:e}");
        let back = ur.elbow_mirror(&mirror);
        prop_assert!((back - q).map(ur5_core::wrap_angle).amax() < 1e-12);
    }
}
