//! Resolved-rate, transpose-Jacobian and damped-least-squares control: convergence over seeded
//! start/goal pairs across the workspace, the speed bound, monotone error, every abort reason,
//! the error-twist convention, the presets and the refused settings.

mod common;

use std::f64::consts::PI;

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestRunner;
use ur5_core::control::{
    AbortReason, Controller, DampedLeastSquares, Damping, Method, Outcome, ResolvedRate, Settings,
    Step, StepSize, TransposeJacobian,
};
use ur5_core::frames::tool0_goal;
use ur5_core::nalgebra::{Rotation3, Vector3};
use ur5_core::{ArmPoint, Elbow, Error, Joints, Pose, Robot, SafetyLimits};

/// An elbow-up, wrist-down-the-table configuration that IK picks branches near.
const SEED: [f64; 6] = [0.0, -1.2, 1.4, -1.8, -1.5, 0.0];

/// A gripper-down tool0 goal over the table.
fn gripper_down(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    let down = Rotation3::from_axis_angle(&Vector3::x_axis(), PI)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
    tool0_goal(&Pose::from_parts(Vector3::new(x, y, z).into(), down))
}

/// Seeded start/goal pairs of the kind a pick-and-place task moves between: gripper-down poses
/// 0.3–0.6 m from the base axis and 0.05–0.3 m over the table, the goal within ±90° of the
/// start's azimuth; the start configuration is the safe elbow-up IK solution nearest to [`SEED`].
fn pairs(n: usize) -> Vec<(Joints, Pose)> {
    let robot = Robot::ur5();
    let pair = (
        0.3..0.6f64,
        0.3..0.6f64,
        -PI..PI,
        -PI / 2.0..PI / 2.0,
        0.05..0.3f64,
        0.05..0.3f64,
        -PI..PI,
        -PI..PI,
    );
    let mut runner = TestRunner::new(common::config(1));
    let mut out = Vec::new();
    while out.len() < n {
        let (r0, r1, a0, da, z0, z1, yaw0, yaw1) =
            pair.new_tree(&mut runner).expect("a sample").current();
        let start = gripper_down(r0 * a0.cos(), r0 * a0.sin(), z0, yaw0);
        let goal = gripper_down(r1 * (a0 + da).cos(), r1 * (a0 + da).sin(), z1, yaw1);
        let safe = |q: &Joints| SafetyLimits::default().check(&robot, q).is_ok();
        let seed = Joints::from(SEED);
        let start = robot
            .ik(&start, 0.0)
            .expect("a valid pose")
            .iter()
            .copied()
            .filter(|s| s.branch.elbow == Elbow::Up && safe(&s.q))
            .min_by(|a, b| (a.q - seed).norm().total_cmp(&(b.q - seed).norm()));
        if let Some(s) = start {
            out.push((s.q, goal));
        }
    }
    out
}

fn check_steps(steps: &[Step], settings: &Settings) {
    for s in steps {
        assert!(s.q.iter().chain(s.qd.iter()).all(|x| x.is_finite()));
        assert!(
            s.qd.amax() <= settings.safety.max_joint_speed * (1.0 + 1e-12),
            "{:?}",
            s.qd
        );
        assert!(s.d_r3.is_finite() && s.d_so3.is_finite());
    }
}

#[test]
fn resolved_rate_converges_across_the_workspace() {
    // The raw law (its error falls every tick), unshaped.
    let settings = common::unlimited(Settings::precise(Method::ResolvedRate));
    let (mut converged, mut singular, mut limit) = (0, 0, 0);
    for (q0, goal) in pairs(100) {
        let mut rr = ResolvedRate::new(Robot::ur5(), &q0, goal, settings).unwrap();
        let steps: Vec<Step> = rr.by_ref().collect();
        check_steps(&steps, &settings);
        // With K·dt ≤ 1 the error falls on every step.
        for w in steps.windows(2) {
            assert!(w[1].xi.to_vector().norm() < w[0].xi.to_vector().norm());
        }
        let finish = rr.finish().unwrap();
        match finish.outcome {
            Outcome::Converged => {
                converged += 1;
                assert!(finish.d_r3 <= settings.position_tolerance);
                assert!(finish.steps <= 2_000, "{finish:?}");
            }
            // The only acceptable failures: a singularity on the way, or the wrist turning past
            // ±2π for a large change of yaw.
            Outcome::Aborted {
                reason: AbortReason::Singular { .. },
            } => singular += 1,
            Outcome::Aborted {
                reason: AbortReason::JointLimit { .. },
            } => limit += 1,
            other => panic!("{q0:?} -> {goal:?}: {other:?}"),
        }
    }
    eprintln!("resolved-rate: {converged}/100 converged, {singular} singular, {limit} joint limit");
    assert!(converged >= 95, "{converged}");
}

#[test]
fn damped_least_squares_converges_across_the_workspace() {
    // The raw law, unshaped: within the limits a goal this near the floor can be reached
    // along a line instead (the tasks' lines).
    let settings = common::unlimited(Settings::precise(Method::DampedLeastSquares));
    let (mut converged, mut limit) = (0, 0);
    for (q0, goal) in pairs(100) {
        let mut dls =
            DampedLeastSquares::new(Robot::ur5(), &q0, goal, settings, Damping::default()).unwrap();
        let steps: Vec<Step> = dls.by_ref().collect();
        check_steps(&steps, &settings);
        let finish = dls.finish().unwrap();
        match finish.outcome {
            Outcome::Converged => {
                converged += 1;
                assert!(finish.steps <= 2_000, "{finish:?}");
            }
            // Damped least squares does not abort near singularities; only ±2π on the wrist.
            Outcome::Aborted {
                reason: AbortReason::JointLimit { .. },
            } => limit += 1,
            other => panic!("{q0:?} -> {goal:?}: {other:?}"),
        }
    }
    eprintln!("damped least squares: {converged}/100 converged, {limit} joint limit");
    assert!(converged >= 95, "{converged}");
}

#[test]
fn transpose_jacobian_converges_across_the_workspace() {
    for step in [StepSize::Fixed, StepSize::Adaptive] {
        let settings = Settings::precise(Method::TransposeJacobian);
        let mut converged = 0;
        let mut reasons = Vec::new();
        for (q0, goal) in pairs(100) {
            let mut tj = TransposeJacobian::new(Robot::ur5(), &q0, goal, settings, step).unwrap();
            let steps: Vec<Step> = tj.by_ref().collect();
            check_steps(&steps, &settings);
            let finish = tj.finish().unwrap();
            match finish.outcome {
                Outcome::Converged => converged += 1,
                other => reasons.push(other),
            }
        }
        eprintln!("transpose-Jacobian ({step:?}): {converged}/100 converged; others: {reasons:?}");
        assert!(converged >= 90, "{step:?}: {converged}");
    }
}

#[test]
fn crossing_the_wrist_singularity_aborts() {
    let robot = Robot::ur5();
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, 0.4, 0.2);
    let goal = robot.fk(&Joints::new(0.3, -1.2, 1.2, -1.6, -0.4, 0.2));
    let mut rr = ResolvedRate::new(robot, &q0, goal, Settings::default()).unwrap();
    let steps: Vec<Step> = rr.by_ref().collect();
    match rr.finish().unwrap().outcome {
        Outcome::Aborted {
            reason: AbortReason::Singular { measure, value },
        } => {
            assert!(value < 0.003, "{measure:?} {value}");
            assert!(steps.iter().all(|s| s.manipulability.smallest() >= 0.003));
        }
        other => panic!("{other:?}"),
    }
    assert!(rr.next().is_none(), "fused");
}

#[test]
fn dipping_the_elbow_through_the_floor_aborts() {
    let robot = Robot::ur5();
    // A move across the front of the base from an elbow-low start: the straight-ish Cartesian
    // path drags the elbow down to the floor (found among the seeded pairs).
    #[rustfmt::skip]
    let q0 = Joints::new(0.04308654141217723, -3.2687769345441455, 1.7971116489711922, -0.09913104122194327, -std::f64::consts::FRAC_PI_2, -0.8993985315535067);
    #[rustfmt::skip]
    let r = ur5_core::nalgebra::Matrix3::new(-0.4865156794015324, -0.873671845544118, 0.0, -0.873671845544118, 0.4865156794015324, 0.0, 0.0, 0.0, -1.0);
    let p = Vector3::new(
        0.09109841605516644,
        -0.5895188603401643,
        0.19978279688906359,
    );
    let goal = Pose::from_parts(p.into(), Rotation3::from_matrix_unchecked(r));
    let mut rr = ResolvedRate::new(robot.clone(), &q0, goal, Settings::default()).unwrap();
    let steps: Vec<Step> = rr.by_ref().collect();
    match rr.finish().unwrap().outcome {
        Outcome::Aborted {
            reason: AbortReason::Floor { point, z },
        } => {
            assert_eq!(point, ArmPoint::Elbow);
            assert!(z < 0.01);
            for s in &steps {
                assert!(robot.floor_heights(&s.q).iter().all(|(_, z)| *z >= 0.01));
            }
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn passing_a_joint_limit_aborts() {
    let robot = Robot::ur5();
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 6.1);
    let goal = robot.fk(&Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 6.1 + 0.4));
    let mut rr = ResolvedRate::new(robot, &q0, goal, Settings::default()).unwrap();
    let steps: Vec<Step> = rr.by_ref().collect();
    assert!(!steps.is_empty());
    match rr.finish().unwrap().outcome {
        Outcome::Aborted {
            reason: AbortReason::JointLimit { joint, value },
        } => {
            assert_eq!(joint, 6);
            assert!(value > 2.0 * PI);
        }
        other => panic!("{other:?}"),
    }
}

/// ξ = log(g_d⁻¹ g): with the tool 1 cm short of the goal along the goal's z axis, ξ's linear
/// part points along −z of the goal frame.
#[test]
fn error_twist_points_from_the_goal_to_the_tool() {
    let robot = Robot::ur5();
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
    let goal = robot.fk(&q0) * Pose::translation(0.0, 0.0, 0.01);
    let mut rr =
        ResolvedRate::new(robot, &q0, goal, common::unlimited(Settings::default())).unwrap();
    let first = rr.next().unwrap();
    let xi = first.xi.to_vector();
    let expected = -0.01 * (1.0 - 2.0 * 0.008);
    assert!((xi[2] - expected).abs() < 1e-6, "{xi:?}");
    assert!(
        xi.fixed_rows::<2>(0).norm() < 1e-6 && xi.fixed_rows::<3>(3).norm() < 1e-6,
        "{xi:?}"
    );
}

#[test]
fn damped_least_squares_slows_down_instead_of_aborting() {
    let robot = Robot::ur5();
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, 0.4, 0.2);
    let goal = robot.fk(&Joints::new(0.3, -1.2, 1.2, -1.6, -0.4, 0.2));
    let settings = Settings::default();
    let mut dls = DampedLeastSquares::new(robot, &q0, goal, settings, Damping::default()).unwrap();
    let steps: Vec<Step> = dls.by_ref().collect();
    check_steps(&steps, &settings);
    assert_eq!(dls.finish().unwrap().outcome, Outcome::Converged);
    assert!(
        steps.iter().any(|s| s.manipulability.det < 0.003),
        "it passed through the singular band"
    );
}

#[test]
fn presets_hold_the_documented_numbers() {
    let rr = Settings::course(Method::ResolvedRate);
    assert_eq!((rr.gain, rr.position_tolerance), (0.2, 0.02));
    assert!((rr.rotation_tolerance - 1f64.to_radians()).abs() < 1e-15);
    let tj = Settings::course(Method::TransposeJacobian);
    assert_eq!((tj.gain, tj.position_tolerance), (0.4, 0.05));
    assert!((tj.rotation_tolerance - 5f64.to_radians()).abs() < 1e-15);
    let precise = Settings::precise(Method::ResolvedRate);
    assert_eq!((precise.position_tolerance, precise.dt), (1e-4, 0.008));
    assert!((precise.rotation_tolerance - 0.01f64.to_radians()).abs() < 1e-15);
    let tj = Settings::precise(Method::TransposeJacobian);
    assert_eq!(tj.position_tolerance, 1e-3);
    assert_eq!(Settings::default(), precise);
    assert_eq!(precise.safety.singularity_threshold, 0.003);
    assert_eq!(precise.safety.floor_margin, 0.01);
    assert_eq!(precise.safety.max_joint_speed, 1.0);
}

#[test]
fn bad_settings_and_goals_are_refused() {
    let robot = Robot::ur5();
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
    let goal = robot.fk(&q0);
    let base = Settings::default();
    let mut cases = Vec::new();
    for (name, settings) in [
        ("gain", Settings { gain: -1.0, ..base }),
        (
            "gain",
            Settings {
                gain: f64::NAN,
                ..base
            },
        ),
        ("dt", Settings { dt: 0.0, ..base }),
        ("dt", Settings { dt: -0.008, ..base }),
        (
            "position tolerance",
            Settings {
                position_tolerance: f64::INFINITY,
                ..base
            },
        ),
        (
            "max steps",
            Settings {
                max_steps: 0,
                ..base
            },
        ),
    ] {
        cases.push((
            name,
            ResolvedRate::new(robot.clone(), &q0, goal, settings).err(),
        ));
    }
    let mut nan_q = q0;
    nan_q[2] = f64::NAN;
    cases.push((
        "q0",
        ResolvedRate::new(robot.clone(), &nan_q, goal, base).err(),
    ));
    let skewed = Pose::from_parts(
        goal.translation,
        Rotation3::from_matrix_unchecked(goal.rotation.matrix() * 1.1),
    );
    cases.push((
        "goal",
        ResolvedRate::new(robot.clone(), &q0, skewed, base).err(),
    ));
    for (name, err) in cases {
        let err = err.unwrap_or_else(|| panic!("{name} accepted"));
        assert!(err.to_string().contains(name), "{err}");
        assert!(matches!(
            err,
            Error::InvalidSetting { .. } | Error::NonFiniteJoint { .. } | Error::NotRotation { .. }
        ));
    }
    let bad = Damping {
        band: 0.0,
        max: 0.05,
    };
    assert!(DampedLeastSquares::new(robot, &q0, goal, base, bad).is_err());
}

#[test]
fn unreached_goal_spends_the_step_budget() {
    let robot = Robot::ur5();
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -1.5, 0.2);
    let goal = robot.fk(&Joints::new(0.6, -1.0, 1.0, -1.5, -1.4, 0.4));
    let settings = Settings {
        max_steps: 10,
        ..Settings::default()
    };
    let mut rr = ResolvedRate::new(robot, &q0, goal, settings).unwrap();
    assert_eq!(rr.by_ref().count(), 10);
    let finish = rr.finish().unwrap();
    assert_eq!((finish.outcome, finish.steps), (Outcome::StepBudget, 10));
    assert!(finish.d_r3 > 0.0);
}

/// The segments of the default move-and-place task (gripper down at (±0.30, −0.45, 0.05) m,
/// 0.10 m approach height, home = the mean of the above-pose configurations with the shoulder
/// raised by 0.3 rad): each finishes within the step budgets the precise gains were chosen
/// for, 2,000 steps for resolved-rate and damped least squares, 5,000 for transpose-Jacobian.
#[test]
fn precise_gains_meet_the_step_budgets_on_the_default_task() {
    let robot = Robot::ur5();
    let seed = Joints::from(SEED);
    let config = |x: f64, z: f64| {
        robot
            .ik(&gripper_down(x, -0.45, z, 0.0), 0.0)
            .expect("a valid pose")
            .iter()
            .filter(|s| s.branch.elbow == Elbow::Up)
            .min_by(|a, b| (a.q - seed).norm().total_cmp(&(b.q - seed).norm()))
            .expect("reachable")
            .q
    };
    let (above_start, above_target) = (config(0.3, 0.15), config(-0.3, 0.15));
    let mut home = (above_start + above_target) / 2.0;
    home[1] -= 0.3;
    let goals = [
        gripper_down(0.3, -0.45, 0.15, 0.0),
        gripper_down(0.3, -0.45, 0.05, 0.0),
        gripper_down(0.3, -0.45, 0.15, 0.0),
        gripper_down(-0.3, -0.45, 0.15, 0.0),
        gripper_down(-0.3, -0.45, 0.05, 0.0),
        gripper_down(-0.3, -0.45, 0.15, 0.0),
        robot.fk(&home),
    ];
    for method in [
        Method::ResolvedRate,
        Method::DampedLeastSquares,
        Method::TransposeJacobian,
    ] {
        let settings = Settings::precise(method);
        let budget = if method == Method::TransposeJacobian {
            5_000
        } else {
            2_000
        };
        let mut q = home;
        for (i, goal) in goals.iter().enumerate() {
            let mut c: Box<dyn Controller> = match method {
                Method::ResolvedRate => {
                    Box::new(ResolvedRate::new(robot.clone(), &q, *goal, settings).unwrap())
                }
                Method::DampedLeastSquares => Box::new(
                    DampedLeastSquares::new(robot.clone(), &q, *goal, settings, Damping::default())
                        .unwrap(),
                ),
                _ => Box::new(
                    TransposeJacobian::new(robot.clone(), &q, *goal, settings, StepSize::Fixed)
                        .unwrap(),
                ),
            };
            q = c.by_ref().last().map_or(q, |s| s.q);
            let finish = c.finish().unwrap();
            eprintln!("{method:?} segment {i}: {finish:?}");
            assert_eq!(finish.outcome, Outcome::Converged, "{method:?} segment {i}");
            assert!(
                finish.steps <= budget,
                "{method:?} segment {i}: {} steps",
                finish.steps
            );
        }
    }
}

/// Following a moving reference: resolved-rate tracking a vertical 0.1 m descent keeps the tool
/// within a millimetre of the line and ends on the goal.
#[test]
fn resolved_rate_follows_a_moving_reference() {
    let robot = Robot::ur5();
    let seed = Joints::from(SEED);
    let above = gripper_down(0.3, -0.45, 0.15, 0.0);
    let q0 = robot.ik_nearest(&above, &seed).unwrap().unwrap().q;
    let line = ur5_core::control::StraightLine::new(
        &above,
        &gripper_down(0.3, -0.45, 0.05, 0.0),
        0.05,
        1.0,
    )
    .unwrap();
    let settings = Settings {
        gain: 20.0,
        ..Settings::precise(Method::ResolvedRate)
    };
    let mut rr = ResolvedRate::new(robot, &q0, line, settings).unwrap();
    let steps: Vec<Step> = rr.by_ref().collect();
    assert_eq!(rr.finish().unwrap().outcome, Outcome::Converged);
    let axis = above.translation.vector.xy();
    let worst = steps
        .iter()
        .map(|s| (s.pose.translation.vector.xy() - axis).norm())
        .fold(0.0, f64::max);
    eprintln!(
        "largest horizontal deviation {worst:e} m over {} steps",
        steps.len()
    );
    assert!(worst < 1e-3, "{worst}");
    assert!(steps.last().unwrap().t >= line.duration());
}

/// Every step's manipulability is that of its configuration: the tracked σ_min and σ_min/σ_max
/// within 1e-7 relative of the SVD, the determinant to rounding, for each controller over the
/// seeded pairs.
#[test]
fn steps_report_the_manipulability_of_their_configuration() {
    let robot = Robot::ur5();
    let mut worst = 0.0_f64;
    for (q0, goal) in pairs(20) {
        let rr = ResolvedRate::new(
            robot.clone(),
            &q0,
            goal,
            Settings::precise(Method::ResolvedRate),
        );
        let tj = TransposeJacobian::new(
            robot.clone(),
            &q0,
            goal,
            Settings::precise(Method::TransposeJacobian),
            StepSize::Fixed,
        );
        let dls = DampedLeastSquares::new(
            robot.clone(),
            &q0,
            goal,
            Settings::precise(Method::DampedLeastSquares),
            Damping::default(),
        );
        let runs: [Box<dyn Iterator<Item = Step>>; 3] = [
            Box::new(rr.unwrap()),
            Box::new(tj.unwrap()),
            Box::new(dls.unwrap()),
        ];
        for step in runs.into_iter().flatten() {
            let (m, exact) = (step.manipulability, robot.manipulability(&step.q));
            worst = worst
                .max((m.sigma_min / exact.sigma_min - 1.0).abs())
                .max((m.inverse_condition / exact.inverse_condition - 1.0).abs());
            assert!(
                (m.det - exact.det).abs() <= 1e-12 * exact.det,
                "{:?}",
                step.q
            );
        }
    }
    assert!(worst <= 1e-7, "off by {worst:e}");
}
