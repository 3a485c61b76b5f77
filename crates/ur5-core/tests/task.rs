//! The move-and-place task: every method on the default task, the vertical approaches, the
//! continuity of the segments, home, the course preset, the refused plans and a transfer of
//! the user's own.

mod common;

use ur5_core::control::{Method, Outcome, Settings};
use ur5_core::frames::gripper_pose;
use ur5_core::task::{
    GOAL_SEGMENTS, HOME_CLEARANCE, MovePlace, SEGMENTS, TaskStep, VERTICAL_SEGMENTS, gripper_down,
};
use ur5_core::{Error, Robot, SafetyLimits};

const METHODS: [Method; 4] = [
    Method::Ik,
    Method::ResolvedRate,
    Method::TransposeJacobian,
    Method::DampedLeastSquares,
];

#[test]
fn every_method_completes_the_default_task() {
    let robot = Robot::ur5();
    for method in METHODS {
        let task = MovePlace::new(method);
        let mut run = task.run(&robot).unwrap();
        let steps: Vec<TaskStep> = run.by_ref().collect();
        assert!(run.converged(), "{method:?}: {:?}", run.reports());
        assert_eq!(run.reports().len(), SEGMENTS.len());
        // Time runs forward, segments in order, each starting where the last ended.
        let max_step = task.settings.safety.max_joint_speed * task.settings.dt * (1.0 + 1e-9);
        for w in steps.windows(2) {
            assert!(w[1].step.t > w[0].step.t);
            assert!(w[1].segment == w[0].segment || w[1].segment == w[0].segment + 1);
            assert!(
                (w[1].step.q - w[0].step.q).amax() <= max_step,
                "{method:?} jumps at {}",
                w[1].step.t
            );
        }
        // Errors at the start and the target, for the gripper.
        let tolerance = match method {
            Method::TransposeJacobian => 2e-3,
            _ => 2e-4,
        };
        for i in GOAL_SEGMENTS {
            let (d_so3, d_r3) = run.reports()[i].gripper_error;
            assert!(
                d_r3 <= tolerance && d_so3 <= tolerance,
                "{method:?} {}: {d_so3:e} {d_r3:e}",
                SEGMENTS[i]
            );
        }
        // Strictly vertical approaches: 0.1 mm for ik, rr and dls, 1 mm for transpose-Jacobian.
        let deviation_goal = if method == Method::TransposeJacobian {
            1e-3
        } else {
            1e-4
        };
        for i in VERTICAL_SEGMENTS {
            let deviation = run.reports()[i].max_vertical_deviation.unwrap();
            assert!(
                deviation <= deviation_goal,
                "{method:?} {}: {deviation:e}",
                SEGMENTS[i]
            );
        }
        if method == Method::Ik {
            assert!(
                run.reports()
                    .iter()
                    .all(|r| r.max_vertical_deviation.unwrap_or(0.0) < 1e-9)
            );
        }
        assert!(
            steps
                .iter()
                .all(|s| s.step.manipulability.smallest() >= 0.003
                    || method == Method::DampedLeastSquares
                    || method == Method::Ik)
        );
    }
}

#[test]
fn home_is_high_safe_and_shared_by_every_method() {
    let robot = Robot::ur5();
    let plans: Vec<_> = METHODS
        .iter()
        .map(|m| MovePlace::new(*m).plan(&robot).unwrap())
        .collect();
    let plan = plans[0];
    assert!(plans.iter().all(|p| p.home == plan.home));
    let home_z = gripper_pose(&robot.fk(&plan.home)).translation.vector.z;
    assert!(home_z >= 0.15 + HOME_CLEARANCE, "{home_z}");
    assert!(SafetyLimits::default().check(&robot, &plan.home).is_ok());
    assert!(
        plan.home
            .iter()
            .all(|x| x.abs() <= std::f64::consts::PI + 0.5)
    );
    // The goals: above start, start, above start, above target, target, above target, home.
    let z: Vec<f64> = plan
        .gripper_goals
        .iter()
        .map(|g| g.translation.vector.z)
        .collect();
    assert!(
        (z[0] - 0.15).abs() < 1e-12 && (z[1] - 0.05).abs() < 1e-12 && (z[4] - 0.05).abs() < 1e-12
    );
    assert_eq!(plan.gripper_goals[0], plan.gripper_goals[2]);
    assert_eq!(plan.gripper_goals[3], plan.gripper_goals[5]);
}

#[test]
fn reference_preset_lands_within_the_course_tolerances() {
    let robot = Robot::ur5();
    for (method, control, position, rotation) in [
        (Method::ResolvedRate, Method::ResolvedRate, 0.02, 0.0247),
        (
            Method::TransposeJacobian,
            Method::TransposeJacobian,
            0.05,
            0.1233,
        ),
    ] {
        let task = MovePlace {
            settings: Settings::course(control),
            ..MovePlace::new(method)
        };
        let mut run = task.run(&robot).unwrap();
        run.by_ref().for_each(drop);
        assert!(run.converged(), "{method:?}: {:?}", run.reports());
        for i in GOAL_SEGMENTS {
            let (d_so3, d_r3) = run.reports()[i].gripper_error;
            // The gripper point sits 0.13 m beyond the flange, so a tool0 rotation error moves it.
            assert!(
                d_r3 <= position + 0.1303 * d_so3 && d_so3 <= rotation,
                "{method:?}: {d_so3} {d_r3}"
            );
        }
    }
}

#[test]
fn impossible_tasks_are_refused_before_any_motion() {
    let robot = Robot::ur5();
    let far = MovePlace {
        start: gripper_down(3.0, 0.0, 0.05, 0.0),
        ..MovePlace::new(Method::ResolvedRate)
    };
    let err = far.plan(&robot).unwrap_err();
    assert!(
        matches!(err, Error::Unplannable { .. }) && err.to_string().contains("above start"),
        "{err}"
    );
    let below = MovePlace {
        target: gripper_down(-0.3, -0.45, -0.2, 0.0),
        ..MovePlace::new(Method::Ik)
    };
    let err = below.run(&robot).err().expect("refused");
    assert!(
        matches!(err, Error::Unplannable { .. }) && err.to_string().contains("floor"),
        "{err}"
    );
    let flat = MovePlace {
        approach_height: 0.0,
        ..MovePlace::new(Method::Ik)
    };
    assert!(matches!(
        flat.plan(&robot),
        Err(Error::InvalidSetting {
            name: "approach height",
            ..
        })
    ));
    let nan = MovePlace {
        start: gripper_down(f64::NAN, 0.0, 0.05, 0.0),
        ..MovePlace::new(Method::Ik)
    };
    assert!(matches!(
        nan.plan(&robot),
        Err(Error::NonFinitePose { what: "start", .. })
    ));
    let bad_gain = MovePlace {
        settings: Settings {
            gain: -1.0,
            ..Settings::default()
        },
        ..MovePlace::new(Method::ResolvedRate)
    };
    assert!(matches!(
        bad_gain.plan(&robot),
        Err(Error::InvalidSetting { name: "gain", .. })
    ));
}

#[test]
fn an_abort_ends_the_run_with_its_reason() {
    let robot = Robot::ur5();
    // A step budget too small for the first segment, heading straight for a fixed goal.
    let task = MovePlace {
        settings: Settings {
            max_steps: 50,
            ..Settings::precise(Method::ResolvedRate)
        },
        free_motion: ur5_core::task::FreeMotion::Direct,
        ..MovePlace::new(Method::ResolvedRate)
    };
    let mut run = task.run(&robot).unwrap();
    assert_eq!(run.by_ref().count(), 50);
    assert!(!run.converged());
    assert_eq!(run.reports().len(), 1);
    assert_eq!(run.reports()[0].finish.outcome, Outcome::StepBudget);
    assert!(run.next().is_none());
    // Following the joint move's tool path, the budget comes on top of the path's ticks.
    let along = MovePlace {
        free_motion: ur5_core::task::FreeMotion::JointPath,
        ..task
    };
    let mut run = along.run(&robot).unwrap();
    let first = run.by_ref().take_while(|s| s.segment == 0).count();
    assert!(first > 50, "{first}");
}

/// Regression: a crawling joint-speed limit or a tiny dt grew the run until memory ran out.
/// Such a task is refused before any motion, naming the segment and the settings.
#[test]
fn a_task_longer_than_its_tick_cap_is_refused_before_it_starts() {
    let robot = Robot::ur5();
    let slow = |speed: f64, dt: f64| {
        let mut task = MovePlace::new(Method::ResolvedRate);
        task.settings.safety.max_joint_speed = speed;
        task.settings.dt = dt;
        task.run(&robot).err()
    };
    for (speed, dt, cause) in [
        (1e-5, 0.008, "max joint speed = 1e-05"),
        (1.0, 1e-7, "dt = 1e-07"),
    ] {
        match slow(speed, dt) {
            Some(e @ Error::TooManySteps { .. }) => {
                let text = e.to_string();
                assert!(text.contains(cause) && text.contains("1000000"), "{text}");
            }
            other => panic!("speed {speed}, dt {dt}: {other:?}"),
        }
    }
    // A dt beyond any controller's is refused by the settings, naming dt.
    match slow(1.0, 1e9) {
        Some(Error::InvalidSetting { name, .. }) => assert_eq!(name, "dt"),
        other => panic!("{other:?}"),
    }
    // The default task fits well within the cap.
    assert!(slow(1.0, 0.008).is_none());
}

/// A run that reaches `max_task_steps` stops there with a spent step budget: resolved rate's
/// run is longer than the estimate (each segment ends with the error's decay), so a cap at the
/// estimate passes the plan and stops the run.
#[test]
fn a_run_stops_at_its_task_tick_cap() {
    let robot = Robot::ur5();
    // Fixed goals, whose exponential convergence outlasts the estimate (along the joint paths
    // the run takes the estimated ticks exactly).
    let mut task = MovePlace::new(Method::ResolvedRate);
    task.free_motion = ur5_core::task::FreeMotion::Direct;
    let whole = task.run(&robot).unwrap().count();
    task.settings.max_task_steps = 1;
    let Err(Error::TooManySteps { ticks, .. }) = task.run(&robot) else {
        panic!("a cap of one tick is refused");
    };
    task.settings.max_task_steps = ticks.ceil() as usize;
    assert!(task.settings.max_task_steps < whole, "{ticks} of {whole}");
    let mut run = task.run(&robot).unwrap();
    let steps = run.by_ref().count();
    assert_eq!(steps, task.settings.max_task_steps);
    assert!(!run.converged());
    let last = run.reports().last().unwrap();
    assert_eq!(last.finish.outcome, Outcome::StepBudget);
    assert!(run.summary().stopped.is_some());
}

// ---------------------------------------------------------------------------------------------
// A transfer of your own

/// The user's transfer in closed form (the oracle): from above the default start to above the
/// default target (gripper down at z = 0.15 m) along a half ellipse 0.1 m higher in the middle,
/// the gripper turning 0.4 rad about its pen and back, from rest to rest over `duration`
/// seconds (the progress a smoothstep 3u² − 2u³).
fn arc_over(t: f64, duration: f64) -> ur5_core::Pose {
    let u = (t / duration).clamp(0.0, 1.0);
    let s = u * u * (3.0 - 2.0 * u);
    let half_turn = std::f64::consts::PI * s;
    gripper_down(
        0.3 * half_turn.cos(),
        -0.45,
        0.15 + 0.1 * half_turn.sin(),
        0.4 * half_turn.sin(),
    )
}

#[test]
fn every_method_follows_a_transfer_of_your_own() {
    use ur5_core::task::TRANSFER_SEGMENT;
    let robot = Robot::ur5();
    let duration = 16.0;
    let transfer = common::sampled(|t| arc_over(t, duration), duration, 0.002);
    for (method, goal) in [
        (Method::Ik, 1e-6),
        (Method::ResolvedRate, 1e-4),
        (Method::DampedLeastSquares, 1e-4),
        // Transpose-Jacobian control lags a moving reference in proportion to its speed, here
        // up to 0.09 m/s (9.1 mm behind).
        (Method::TransposeJacobian, 1e-2),
    ] {
        let task = MovePlace {
            transfer: Some(transfer.clone()),
            ..MovePlace::new(method)
        };
        let mut run = task.run(&robot).expect("the transfer plans");
        let steps: Vec<TaskStep> = run.by_ref().collect();
        assert!(run.converged(), "{method:?}: {:?}", run.reports());
        let over: Vec<&TaskStep> = steps
            .iter()
            .filter(|s| s.segment == TRANSFER_SEGMENT)
            .collect();
        let start = over[0].step.t - task.settings.dt;
        let worst = over
            .iter()
            .map(|s| {
                let wanted = arc_over(s.step.t - start, duration);
                (gripper_pose(&s.step.pose).translation.vector - wanted.translation.vector).norm()
            })
            .fold(0.0_f64, f64::max);
        assert!(worst <= goal, "{method:?}: {worst:.3e} m off the transfer");
        // The segment lasts the transfer's duration and the few ticks that bring the arm to
        // rest within the limits.
        let last = over[over.len() - 1].step.t - start;
        assert!(
            last >= duration - task.settings.dt && last <= duration + 0.1,
            "{method:?}: {last}"
        );
        // The rest of the task is unchanged: the goals reached within the default task's goals.
        let tolerance = if method == Method::TransposeJacobian {
            2e-3
        } else {
            2e-4
        };
        for i in GOAL_SEGMENTS {
            let (d_so3, d_r3) = run.reports()[i].gripper_error;
            assert!(
                d_r3 <= tolerance && d_so3 <= tolerance,
                "{method:?}: {d_r3:e}"
            );
        }
    }
}

#[test]
fn a_transfer_must_join_the_above_poses() {
    let robot = Robot::ur5();
    let duration = 8.0;
    let shifted = |t: f64| {
        let mut g = arc_over(t, duration);
        g.translation.vector.y += 1e-3;
        g
    };
    let task = MovePlace {
        transfer: Some(common::sampled(shifted, duration, 0.01)),
        ..MovePlace::new(Method::ResolvedRate)
    };
    match task.plan(&robot) {
        Err(Error::Unplannable { reason }) => assert!(
            reason.starts_with(
                "the transfer starts 1.000e-3 m and 0.000e0 rad from the above start pose"
            ),
            "{reason}"
        ),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_transfer_too_fast_names_its_samples_and_a_slowdown_that_works() {
    let robot = Robot::ur5();
    let plan = |duration: f64| {
        let task = MovePlace {
            transfer: Some(common::sampled(|t| arc_over(t, duration), duration, 0.01)),
            ..MovePlace::new(Method::DampedLeastSquares)
        };
        task.plan(&robot)
    };
    let reason = match plan(0.5) {
        Err(Error::Unplannable { reason }) => reason,
        other => panic!("{other:?}"),
    };
    assert!(
        reason.starts_with(
            "the transfer cannot be followed: at its timing a joint would pass the speed limit"
        ),
        "{reason}"
    );
    assert!(reason.contains(" at samples "), "{reason}");
    let factor: f64 = reason
        .split_once("rad/s (")
        .and_then(|(_, rest)| rest.split_once(" times slower keeps it)"))
        .and_then(|(f, _)| f.parse().ok())
        .unwrap_or_else(|| panic!("a factor in {reason}"));
    plan(0.5 * factor * 1.01).expect("slowed down as named, it plans");
    assert!(plan(0.5 * factor * 0.95).is_err());
}
