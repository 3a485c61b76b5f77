//! The robot's tool: its pose composes with the flange, it is refused when not rigid, the floor
//! check covers its point, and the tasks put it, not the flange, at their goals.

use ur5_core::Violation;
use ur5_core::control::Method;
use ur5_core::frames::gripper_in_tool0;
use ur5_core::metrics::pose_distance;
use ur5_core::nalgebra::{Matrix4, Rotation3, Translation3, Vector3};
use ur5_core::task::{MovePlace, TaskStep, Trace};
use ur5_core::{ArmPoint, Error, Joints, Pose, Robot, SafetyLimits};

/// A tool 0.25 m out along x and 0.1 m along z of the flange, turned 30° about y.
fn offset_tool() -> Pose {
    Pose::from_parts(
        Translation3::new(0.25, 0.0, 0.1),
        Rotation3::from_euler_angles(0.0, 30f64.to_radians(), 0.0),
    )
}

#[test]
fn the_tool_composes_with_the_flange() {
    let robot = Robot::ur5().with_tool(&offset_tool()).unwrap();
    assert_eq!(
        Robot::ur5().tool(),
        &gripper_in_tool0(),
        "the course gripper by default"
    );
    let q = Joints::new(0.1, -1.2, 1.4, -1.8, -1.5, 0.3);
    let flange = robot.fk(&q).to_homogeneous();
    let tip = robot.tool_pose(&robot.fk(&q)).to_homogeneous();
    // The product written out: g_base_tcp = g_base_tool0 · g_tool0_tcp.
    let expected = flange * offset_tool().to_homogeneous();
    assert!((tip - expected).amax() < 1e-15);
    let back = robot.tool0_goal(&robot.tool_pose(&robot.fk(&q)));
    let (so3, r3) = pose_distance(&back, &robot.fk(&q));
    assert!(so3 < 1e-15 && r3 < 1e-15);
}

#[test]
fn a_tool_that_is_not_rigid_is_refused() {
    let mut m = Matrix4::identity();
    m[(0, 0)] = 2.0;
    for bad in [
        Pose::from_parts(Translation3::new(f64::NAN, 0.0, 0.0), Rotation3::identity()),
        Pose::from_parts(
            Translation3::identity(),
            Rotation3::from_matrix_unchecked(m.fixed_view::<3, 3>(0, 0).into_owned()),
        ),
    ] {
        let e = Robot::ur5().with_tool(&bad).expect_err("not a rigid pose");
        assert!(e.to_string().starts_with("tool: "), "{e}");
        assert!(!matches!(e, Error::IkUnavailable { .. }));
    }
}

/// The floor check covers the tool point: with the flange at height z pointing down, a tool of
/// 0.5·z along the flange's axis passes and one of 1.5·z fails, naming the tool point at the
/// height z − 1.5·z·|down|.
#[test]
fn the_floor_check_covers_the_tool_point() {
    let robot = Robot::ur5();
    // Tool pointing straight down: q5 = π/2 with the wrist turned down from a reach pose.
    let q = Joints::new(0.0, -0.9, 1.6, -2.27, -std::f64::consts::FRAC_PI_2, 0.0);
    let flange = robot.fk(&q);
    let z = flange.translation.vector.z;
    let down = (flange.rotation * Vector3::z()).z;
    assert!(down < -0.99, "the tool points down: {down}");
    let limits = SafetyLimits {
        floor_margin: 0.0,
        ..SafetyLimits::default()
    };
    let reach = |length: f64| {
        let tool = Pose::from_parts(Translation3::new(0.0, 0.0, length), Rotation3::identity());
        let tooled = robot.clone().with_tool(&tool).unwrap();
        limits.check_floor(&tooled.floor_heights(&q))
    };
    let short = z * 0.5;
    let long = z * 1.5;
    assert!(reach(short).is_ok());
    match reach(long) {
        Err(Violation::Floor {
            point: ArmPoint::Gripper,
            z: tip,
        }) => {
            assert!(
                (tip - (z + down * long)).abs() < 1e-12,
                "{tip} vs {}",
                z + down * long
            );
        }
        other => panic!("{other:?}"),
    }
}

/// With another tool, ik and rr put that tool at the default goals of move-and-place and trace
/// the tree with it.
#[test]
fn the_tasks_put_the_tool_at_their_goals() {
    let tool = Pose::from_parts(
        Translation3::new(0.0, 0.03, 0.18),
        Rotation3::from_euler_angles(0.0, 0.0, 0.5),
    );
    let robot = Robot::ur5().with_tool(&tool).unwrap();
    for method in [Method::Ik, Method::ResolvedRate] {
        let task = MovePlace::for_robot(&robot, method);
        let mut run = task.run(&robot).unwrap();
        let steps: Vec<TaskStep> = run.by_ref().collect();
        assert!(run.converged(), "{method:?}");
        let plan = task.plan(&robot).unwrap();
        let last_at_target = steps
            .iter()
            .rev()
            .find(|s| s.segment == 4)
            .expect("segment 4");
        let (so3, r3) = pose_distance(
            &robot.tool_pose(&last_at_target.step.pose),
            &plan.gripper_goals[4],
        );
        assert!(so3 < 1e-3 && r3 < 1e-3, "{method:?}: {so3:e} {r3:e}");
        let trace = Trace::tree_for(&robot, method);
        let mut traced = trace.run(&robot).unwrap();
        traced.by_ref().for_each(drop);
        assert!(traced.report().max_deviation < 2e-3, "{method:?}");
    }
}
