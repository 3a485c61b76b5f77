//! Joint-space moves (quintic time scaling under the joint-speed limit) and straight Cartesian
//! lines (analytic IK at every tick): exact ends, speed bounds, minimal durations, the floor, the
//! shoulder singularity, and refused input.

mod common;

use std::f64::consts::PI;

use proptest::prelude::*;
use ur5_core::control::{
    AbortReason, CartesianLine, Controller, JointMove, Outcome, QUINTIC_PEAK_VELOCITY, Settings,
    Step, quintic,
};
use ur5_core::metrics::pose_distance;
use ur5_core::nalgebra::{Rotation3, Translation3, Vector3};
use ur5_core::{ArmPoint, Elbow, Error, Joints, Pose, Robot};

/// Gripper pointing straight down, Rx(π), at `(x, y, z)`: its tool0 goal.
fn gripper_down(x: f64, y: f64, z: f64) -> Pose {
    ur5_core::frames::tool0_goal(&Pose::from_parts(
        Translation3::new(x, y, z),
        Rotation3::from_axis_angle(&Vector3::x_axis(), PI),
    ))
}

/// tool0 itself pointing straight down at `(x, y, z)`.
fn tool0_down(x: f64, y: f64, z: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        Rotation3::from_axis_angle(&Vector3::x_axis(), PI),
    )
}

/// Settings whose floor is far away, so that only the motion itself is under test.
fn no_floor() -> Settings {
    let mut s = common::unlimited(Settings::default());
    s.safety.floor_margin = -1e3;
    s
}

/// The shortest duration the speed limit allows a quintic move: 15/8 · max|Δqᵢ| / v_max.
fn shortest_move(q0: &Joints, q1: &Joints, s: &Settings) -> f64 {
    QUINTIC_PEAK_VELOCITY * (q1 - q0).amax() / s.safety.max_joint_speed
}

const Q_SAFE: [f64; 6] = [0.3, -1.2, 1.2, -1.6, -1.5, 0.2];

proptest! {
    #![proptest_config(common::config(200))]

    /// Any move: ends exactly at q1, converged after n steps one tick apart, no joint ever above
    /// the speed limit, the duration the shortest whole number of ticks (and the fastest tick
    /// close to the limit, so the bound is not met by crawling), every joint monotone.
    #[test]
    fn joint_move_is_exact_bounded_and_minimal(
        q0 in common::joints(),
        q1 in common::joints(),
        speed in 0.3..3.0f64,
        dt in 0.002..0.02f64,
    ) {
        let mut s = no_floor();
        s.safety.max_joint_speed = speed;
        s.dt = dt;
        let mut mv = JointMove::new(Robot::ur5(), &q0, &q1, s).expect("valid move");
        let n = mv.ticks();
        let steps: Vec<Step> = mv.by_ref().collect();
        let finish = mv.finish().expect("finished");
        prop_assert_eq!(finish.outcome, Outcome::Converged);
        prop_assert_eq!(steps.len(), n);
        prop_assert_eq!(finish.steps, n);
        let last = steps.last().expect("at least one step");
        prop_assert_eq!(last.q, q1);
        prop_assert_eq!(*mv.q(), q1);
        prop_assert!(last.d_r3 == 0.0 && last.d_so3 == 0.0);

        let shortest = shortest_move(&q0, &q1, &s);
        let duration = n as f64 * dt;
        prop_assert!((mv.duration() - duration).abs() <= 1e-12 * duration);
        prop_assert!(duration >= shortest * (1.0 - 1e-9), "{} < {}", duration, shortest);
        prop_assert!((n as f64 - 1.0) * dt < shortest.max(dt), "{} ticks for {} s", n, shortest);

        let mut fastest: f64 = 0.0;
        let mut prev = q0;
        for (k, step) in steps.iter().enumerate() {
            prop_assert!((step.t - (k + 1) as f64 * dt).abs() < 1e-12);
            prop_assert!(step.qd.amax() <= speed * (1.0 + 1e-9), "{} at step {}", step.qd.amax(), k);
            prop_assert!(((step.q - prev) / dt - step.qd).amax() < 1e-9);
            for i in 0..6 {
                // Never past q1, never back.
                prop_assert!((step.q[i] - prev[i]) * (q1[i] - q0[i]) >= 0.0);
                prop_assert!((step.q[i] - q0[i]).abs() <= (q1[i] - q0[i]).abs() + 1e-12);
            }
            fastest = fastest.max(step.qd.amax());
            prev = step.q;
        }
        if n >= 20 {
            prop_assert!(fastest >= 0.9 * speed, "fastest {} of {}", fastest, speed);
        }
        prop_assert!(mv.next().is_none());
    }
}

#[test]
fn quintic_scaling() {
    assert_eq!(quintic(0.0), 0.0);
    assert_eq!(quintic(1.0), 1.0);
    assert!((quintic(0.25) - (10.0 / 64.0 - 15.0 / 256.0 + 6.0 / 1024.0)).abs() < 1e-15);
    // The peak velocity 15/8 at τ = ½, and nothing faster anywhere.
    let h = 1e-5;
    let speed = |tau: f64| (quintic(tau + h) - quintic(tau - h)) / (2.0 * h);
    assert!((speed(0.5) - 15.0 / 8.0).abs() < 1e-8);
    assert!((1..100).all(|i| speed(i as f64 / 100.0) <= 15.0 / 8.0 + 1e-8));
}

#[test]
fn joint_move_errors_refer_to_the_final_pose() {
    let robot = Robot::ur5();
    let q0 = Joints::from(Q_SAFE);
    let q1 = Joints::new(1.0, -1.0, 1.0, -1.5, -1.4, 0.4);
    let goal = robot.fk(&q1);
    let mut mv = JointMove::new(
        robot.clone(),
        &q0,
        &q1,
        common::unlimited(Settings::default()),
    )
    .expect("valid");
    assert_eq!(mv.goal(), &goal);
    let steps: Vec<Step> = mv.by_ref().collect();
    assert_eq!(mv.finish().expect("finished").outcome, Outcome::Converged);
    // 15/8 · 0.7 rad at 1 rad/s = 1.3125 s = 164.06 ticks of 8 ms.
    assert_eq!(steps.len(), 165);
    for step in &steps {
        let (d_so3, d_r3) = pose_distance(&robot.fk(&step.q), &goal);
        assert_eq!(step.pose, robot.fk(&step.q));
        assert!((step.d_so3 - d_so3).abs() < 1e-15 && (step.d_r3 - d_r3).abs() < 1e-15);
        assert!((step.xi.v.norm() > 0.0) == (step.q != q1));
        let (m, exact) = (step.manipulability, robot.manipulability(&step.q));
        // Tracked measures: within 1e-9 relative of the SVD (see ManipulabilityTracker).
        assert!(
            (m.sigma_min / exact.sigma_min - 1.0).abs() < 1e-9
                && (m.inverse_condition / exact.inverse_condition - 1.0).abs() < 1e-9
                && (m.det - exact.det).abs() <= 1e-12 * exact.det,
            "{m:?} {exact:?}"
        );
    }
    // The error shrinks all the way (d_R3 of this move is monotone).
    assert!(steps.windows(2).all(|w| w[1].d_r3 <= w[0].d_r3 + 1e-12));
}

/// 15/8 · 1.36 rad / (1 rad/s) = 2.55 s is 255 ticks of 10 ms, though 2.55/0.01 rounds to
/// 255.00000000000003: no extra tick for rounding.
#[test]
fn joint_move_duration_is_not_rounded_up_by_a_tick() {
    let q0 = Joints::new(0.0, -1.2, 1.2, -1.6, -1.5, 0.2);
    let mut q1 = q0;
    q1[0] = 1.36;
    let s = Settings {
        dt: 0.01,
        ..common::unlimited(Settings::default())
    };
    let mut mv = JointMove::new(Robot::ur5(), &q0, &q1, s).expect("valid");
    assert_eq!(mv.ticks(), 255);
    let fastest = mv.by_ref().map(|st| st.qd.amax()).fold(0.0, f64::max);
    assert_eq!(mv.finish().expect("finished").steps, 255);
    assert!(fastest <= s.safety.max_joint_speed, "{fastest}");
}

#[test]
fn joint_move_of_nothing_is_one_resting_tick() {
    let q = Joints::from(Q_SAFE);
    let mut mv = JointMove::new(Robot::ur5(), &q, &q, common::unlimited(Settings::default()))
        .expect("valid");
    let steps: Vec<Step> = mv.by_ref().collect();
    assert_eq!(steps.len(), 1);
    assert_eq!(steps[0].q, q);
    assert_eq!(steps[0].qd, Joints::zeros());
    assert_eq!(mv.finish().expect("finished").outcome, Outcome::Converged);
}

/// A joint move passes through the wrist singularity (q5 = 0) without stopping.
#[test]
fn joint_move_ignores_singularities() {
    let q0 = Joints::new(0.3, -1.2, 1.2, -1.6, -0.5, 0.2);
    let q1 = Joints::new(0.3, -1.2, 1.2, -1.6, 0.5, 0.2);
    let s = common::unlimited(Settings::default());
    let mut mv = JointMove::new(Robot::ur5(), &q0, &q1, s).expect("valid");
    let smallest = mv
        .by_ref()
        .map(|step| step.manipulability.smallest())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(mv.finish().expect("finished").outcome, Outcome::Converged);
    assert!(smallest < s.safety.singularity_threshold, "{smallest}");
}

/// Both ends are safe, but folding the elbow while raising the shoulder swings the wrist
/// through the floor: the move stops before the first sample below the margin.
#[test]
fn joint_move_stops_at_the_floor() {
    let robot = Robot::ur5();
    let s = common::unlimited(Settings::default());
    let q0 = Joints::new(0.0, -1.0, 1.25, -PI / 2.0, -PI / 2.0, 0.0);
    let q1 = Joints::new(0.0, 0.0, 3.0, -PI / 2.0, -PI / 2.0, 0.0);
    assert!(s.safety.check_configuration(&robot, &q0).is_ok());
    assert!(s.safety.check_configuration(&robot, &q1).is_ok());
    let mut mv = JointMove::new(robot.clone(), &q0, &q1, s).expect("valid");
    let n = mv.ticks();
    let steps: Vec<Step> = mv.by_ref().collect();
    let finish = mv.finish().expect("finished");
    let Outcome::Aborted {
        reason: AbortReason::Floor { z, .. },
    } = finish.outcome
    else {
        panic!("expected a floor abort, got {:?}", finish.outcome);
    };
    assert!(z < s.safety.floor_margin);
    assert!(!steps.is_empty() && steps.len() < n);
    assert_eq!(finish.steps, steps.len());
    assert_eq!(*mv.q(), steps.last().expect("steps").q);
    for step in &steps {
        let lowest = robot
            .floor_heights(&step.q)
            .iter()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min);
        assert!(lowest >= s.safety.floor_margin);
    }
    // Fused: it stays ended.
    assert!(mv.next().is_none() && mv.next().is_none());
    assert_eq!(mv.finish(), Some(finish));
}

#[test]
fn joint_move_ends_on_the_step_budget() {
    let s = Settings {
        max_steps: 5,
        ..common::unlimited(Settings::default())
    };
    let q0 = Joints::from(Q_SAFE);
    let mut q1 = q0;
    q1[0] += 1.0;
    let mut mv = JointMove::new(Robot::ur5(), &q0, &q1, s).expect("valid");
    assert_eq!(mv.by_ref().count(), 5);
    assert_eq!(mv.finish().expect("finished").outcome, Outcome::StepBudget);
}

#[test]
fn joint_move_refuses_bad_input() {
    let robot = Robot::ur5();
    let q = Joints::from(Q_SAFE);
    let s = common::unlimited(Settings::default());
    let mut nan = q;
    nan[2] = f64::NAN;
    assert!(matches!(
        JointMove::new(robot.clone(), &nan, &q, s),
        Err(Error::NonFiniteJoint {
            what: "q0",
            joint: 3,
            ..
        })
    ));
    let mut inf = q;
    inf[5] = f64::INFINITY;
    assert!(matches!(
        JointMove::new(robot.clone(), &q, &inf, s),
        Err(Error::NonFiniteJoint {
            what: "q1",
            joint: 6,
            ..
        })
    ));
    let mut outside = q;
    outside[1] = 7.0;
    assert!(matches!(
        JointMove::new(robot.clone(), &q, &outside, s),
        Err(Error::InvalidSetting { name: "q1", value, .. }) if value == 7.0
    ));
    for (name, bad) in [
        ("dt", Settings { dt: 0.0, ..s }),
        ("dt", Settings { dt: f64::NAN, ..s }),
        ("max steps", Settings { max_steps: 0, ..s }),
        ("max joint speed", {
            let mut b = s;
            b.safety.max_joint_speed = -1.0;
            b
        }),
        ("floor margin", {
            let mut b = s;
            b.safety.floor_margin = f64::INFINITY;
            b
        }),
    ] {
        match JointMove::new(robot.clone(), &q, &q, bad) {
            Err(Error::InvalidSetting { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// The final approach: the gripper pointing down goes 0.1 m straight down over the table. tool0
/// stays on the vertical line to 1e-9 m, never outruns the tool speed, and ends on the goal.
#[test]
fn cartesian_line_descends_vertically() {
    let robot = Robot::ur5();
    let goal = gripper_down(0.3, -0.45, 0.15);
    let above = Pose::translation(0.0, 0.0, 0.1) * goal;
    let seed = Joints::new(-1.0, -1.2, 1.2, -1.6, -1.57, 0.0);
    let start = robot
        .ik_nearest(&above, &seed)
        .expect("valid pose")
        .expect("reachable");
    assert_eq!(start.branch.elbow, Elbow::Up);
    let s = common::unlimited(Settings::default());
    let speed = 0.05;
    let mut line =
        CartesianLine::new(robot.clone(), &start.q, &goal, speed, 0.5, s).expect("valid line");
    // 0.1 m at 0.05 m/s is 2 s, 250 ticks of 8 ms (not 251 by rounding).
    assert_eq!(line.ticks(), 250);
    let steps: Vec<Step> = line.by_ref().collect();
    let finish = line.finish().expect("finished");
    assert_eq!(finish.outcome, Outcome::Converged);
    assert_eq!(steps.len(), 250);

    let axis = goal.translation.vector.xy();
    let mut off_line: f64 = 0.0;
    let mut prev = above.translation.vector;
    for (k, step) in steps.iter().enumerate() {
        let p = step.pose.translation.vector;
        off_line = off_line.max((p.xy() - axis).norm());
        // Straight down, at most at the tool speed, never back up.
        assert!(p.z <= prev.z + 1e-12);
        assert!((p - prev).norm() <= speed * s.dt * (1.0 + 1e-6) + 1e-12);
        assert!(step.qd.amax() <= s.safety.max_joint_speed);
        // Errors relative to the line at that tick.
        assert!(step.d_r3 <= 1e-9 && step.d_so3 <= 1e-9, "{step:?}");
        let t = (k + 1) as f64 * s.dt;
        assert!((step.t - t).abs() < 1e-12);
        let reference = if k + 1 == steps.len() {
            goal
        } else {
            use ur5_core::control::Reference;
            line.line().pose(t)
        };
        let (d_so3, d_r3) = pose_distance(&step.pose, &reference);
        assert!((d_so3 - step.d_so3).abs() < 1e-15 && (d_r3 - step.d_r3).abs() < 1e-15);
        prev = p;
    }
    assert!(off_line <= 1e-9, "{off_line}");
    let (d_so3, d_r3) = pose_distance(&steps[249].pose, &goal);
    assert!(d_so3 <= 1e-9 && d_r3 <= 1e-9, "{d_so3} {d_r3}");
    assert!(finish.d_r3 <= 1e-9 && finish.d_so3 <= 1e-9);
    // The path is halfway down at half time.
    assert!(
        (steps[124].pose.translation.vector.z - (goal.translation.vector.z + 0.05)).abs() < 1e-9
    );
    // The orientation never turns.
    assert!(
        steps
            .iter()
            .all(|st| pose_distance(&st.pose, &goal).0 < 1e-12)
    );
}

/// A path whose duration is not a whole number of ticks is slowed down uniformly to the next
/// one: 0.1 m at 0.03 m/s is 416.7 ticks of 8 ms, so 417 equal ticks of 0.1/417 m.
#[test]
fn cartesian_line_is_retimed_to_whole_ticks() {
    let robot = Robot::ur5();
    let goal = gripper_down(0.3, -0.45, 0.15);
    let above = Pose::translation(0.0, 0.0, 0.1) * goal;
    let q0 = robot
        .ik_nearest(&above, &Joints::new(-1.0, -1.2, 1.2, -1.6, -1.57, 0.0))
        .expect("valid pose")
        .expect("reachable")
        .q;
    let s = common::unlimited(Settings::default());
    let mut line = CartesianLine::new(robot, &q0, &goal, 0.03, 1.0, s).expect("valid line");
    assert_eq!(line.ticks(), 417);
    assert!((line.duration() - 417.0 * s.dt).abs() < 1e-12);
    let steps: Vec<Step> = line.by_ref().collect();
    assert_eq!(line.finish().expect("finished").outcome, Outcome::Converged);
    assert_eq!(steps.len(), 417);
    let mut prev = above.translation.vector;
    for step in &steps {
        let moved = (step.pose.translation.vector - prev).norm();
        assert!((moved - 0.1 / 417.0).abs() < 1e-9, "{moved}");
        prev = step.pose.translation.vector;
    }
}

/// A turn in place is timed by the angular speed.
#[test]
fn cartesian_line_turns_in_place() {
    let robot = Robot::ur5();
    let q0 = Joints::from(Q_SAFE);
    let from = robot.fk(&q0);
    let to = from * Pose::rotation(Vector3::new(0.0, 0.0, 0.5));
    let mut line = CartesianLine::new(
        robot,
        &q0,
        &to,
        0.1,
        0.25,
        common::unlimited(Settings::default()),
    )
    .expect("valid line");
    // 0.5 rad at 0.25 rad/s: 2 s.
    assert_eq!(line.ticks(), 250);
    let steps: Vec<Step> = line.by_ref().collect();
    assert_eq!(line.finish().expect("finished").outcome, Outcome::Converged);
    for step in &steps {
        let moved = (step.pose.translation.vector - from.translation.vector).norm();
        assert!(moved < 1e-9, "{moved}");
    }
    let (d_so3, d_r3) = pose_distance(&steps.last().expect("steps").pose, &to);
    assert!(d_so3 < 1e-9 && d_r3 < 1e-9);
}

/// A horizontal line, tool0 pointing down, whose wrist centre passes 0.115 m from the base axis
/// (just outside the shoulder offset d₄ = 0.109 m): near the base axis the nearest solution
/// needs joints 1 and 6 to turn faster than 1 rad/s, and the line aborts before it. The same
/// line 0.2 m from the axis is followed to its end.
#[test]
fn cartesian_line_stops_before_the_shoulder_singularity() {
    let robot = Robot::ur5();
    let s = common::unlimited(Settings::default());
    let run = |y: f64| {
        let from = tool0_down(0.3, y, 0.3);
        let to = tool0_down(-0.3, y, 0.3);
        let q0 = robot
            .ik(&from, 0.0)
            .expect("valid pose")
            .iter()
            .find(|sol| sol.branch.elbow == Elbow::Up && s.safety.check(&robot, &sol.q).is_ok())
            .expect("a safe elbow-up solution")
            .q;
        let mut line = CartesianLine::new(robot.clone(), &q0, &to, 0.1, 1.0, s).expect("valid");
        let steps: Vec<Step> = line.by_ref().collect();
        (steps, line.finish().expect("finished"), line.ticks())
    };

    let (steps, finish, n) = run(0.115);
    let Outcome::Aborted {
        reason: AbortReason::BranchJump { joint, delta },
    } = finish.outcome
    else {
        panic!("expected a branch jump, got {:?}", finish.outcome);
    };
    assert!([1, 6].contains(&joint), "joint {joint}");
    assert!(delta.abs() > s.safety.max_joint_speed * s.dt, "{delta}");
    assert!(steps.len() < n);
    assert!(
        steps
            .iter()
            .all(|st| st.qd.amax() <= s.safety.max_joint_speed)
    );
    // Stopped while passing the base axis (x from 0.3 to −0.3), not at either end.
    let x = steps.last().expect("steps").pose.translation.vector.x;
    assert!(x.abs() < 0.15, "{x}");

    let (steps, finish, n) = run(0.2);
    assert_eq!(finish.outcome, Outcome::Converged);
    assert_eq!(steps.len(), n);
}

/// The wrist centre 0.1 m from the base axis, inside the shoulder offset d₄ = 0.10915 m: the
/// line has no solution for |x| < √(d₄² − 0.1²) ≈ 0.0437 m. With the speed limit lifted the
/// line is followed up to there and stops on the first sample without a solution; with the
/// default limit the branch jump on the way there stops it earlier.
#[test]
fn cartesian_line_stops_where_there_is_no_solution() {
    // Joints as fast as asked, so that the line goes on until it has no solution.
    let robot = Robot::ur5()
        .with_max_speeds([1e3; 6])
        .expect("positive speeds");
    let d4 = robot.ur_geometry().expect("UR geometry").d4;
    let edge = (d4 * d4 - 0.1 * 0.1).sqrt();
    let run = |max_joint_speed: f64| {
        let mut s = common::unlimited(Settings::default());
        s.safety.max_joint_speed = max_joint_speed;
        let from = tool0_down(0.3, 0.1, 0.3);
        let to = tool0_down(-0.3, 0.1, 0.3);
        let q0 = robot
            .ik(&from, 0.0)
            .expect("valid pose")
            .iter()
            .find(|sol| sol.branch.elbow == Elbow::Up && s.safety.check(&robot, &sol.q).is_ok())
            .expect("a safe elbow-up solution")
            .q;
        let mut line = CartesianLine::new(robot.clone(), &q0, &to, 0.1, 1.0, s).expect("valid");
        let steps: Vec<Step> = line.by_ref().collect();
        let x = steps.last().expect("steps").pose.translation.vector.x;
        (line.finish().expect("finished").outcome, x)
    };

    let (outcome, x) = run(1e3);
    assert!(
        matches!(
            outcome,
            Outcome::Aborted {
                reason: AbortReason::Unreachable { .. }
            }
        ),
        "{outcome:?}"
    );
    assert!(
        x >= edge && x < edge + 0.1 * 0.008 + 1e-9,
        "stopped at x = {x}, edge {edge}"
    );

    let (outcome, x_limited) = run(1.0);
    assert!(
        matches!(
            outcome,
            Outcome::Aborted {
                reason: AbortReason::BranchJump { .. }
            }
        ),
        "{outcome:?}"
    );
    assert!(x_limited > x, "{x_limited} vs {x}");
}

/// Straight down into the table: stops with the gripper at the floor margin.
#[test]
fn cartesian_line_stops_at_the_floor() {
    let robot = Robot::ur5();
    let s = common::unlimited(Settings::default());
    let from = gripper_down(0.3, -0.45, 0.15);
    let to = gripper_down(0.3, -0.45, -0.05);
    let q0 = robot
        .ik_nearest(&from, &Joints::new(-1.0, -1.2, 1.2, -1.6, -1.57, 0.0))
        .expect("valid pose")
        .expect("reachable")
        .q;
    let mut line = CartesianLine::new(robot.clone(), &q0, &to, 0.1, 1.0, s).expect("valid");
    let steps: Vec<Step> = line.by_ref().collect();
    let finish = line.finish().expect("finished");
    let Outcome::Aborted {
        reason: AbortReason::Floor { point, z },
    } = finish.outcome
    else {
        panic!("expected a floor abort, got {:?}", finish.outcome);
    };
    assert_eq!(point, ArmPoint::Gripper);
    assert!(z < s.safety.floor_margin);
    let gripper_z = ur5_core::frames::gripper_pose(&steps.last().expect("steps").pose)
        .translation
        .vector
        .z;
    assert!(gripper_z >= s.safety.floor_margin);
    assert!(gripper_z < s.safety.floor_margin + 0.1 * s.dt + 1e-9);
}

#[test]
fn cartesian_line_refuses_bad_input() {
    let robot = Robot::ur5();
    let q = Joints::from(Q_SAFE);
    let s = common::unlimited(Settings::default());
    let to = Pose::translation(0.0, 0.0, -0.05) * robot.fk(&q);
    let setting = |r: Result<CartesianLine, Error>| match r {
        Err(Error::InvalidSetting { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    assert_eq!(
        setting(CartesianLine::new(robot.clone(), &q, &to, 0.0, 1.0, s)),
        "speed"
    );
    assert_eq!(
        setting(CartesianLine::new(robot.clone(), &q, &to, 0.1, f64::NAN, s)),
        "angular speed"
    );
    assert_eq!(
        setting(CartesianLine::new(
            robot.clone(),
            &q,
            &to,
            0.1,
            1.0,
            Settings { dt: -0.01, ..s }
        )),
        "dt"
    );
    let mut nan = q;
    nan[0] = f64::NAN;
    assert!(matches!(
        CartesianLine::new(robot.clone(), &nan, &to, 0.1, 1.0, s),
        Err(Error::NonFiniteJoint {
            what: "q0",
            joint: 1,
            ..
        })
    ));
    let mut scaled = to.to_homogeneous();
    scaled.fixed_view_mut::<3, 3>(0, 0).scale_mut(1.1);
    let not_rigid = Pose::from_parts(
        to.translation,
        Rotation3::from_matrix_unchecked(scaled.fixed_view::<3, 3>(0, 0).into_owned()),
    );
    assert!(matches!(
        CartesianLine::new(robot.clone(), &q, &not_rigid, 0.1, 1.0, s),
        Err(Error::NotRotation { what: "to", .. })
    ));
    let infinite = Pose::from_parts(Translation3::new(f64::INFINITY, 0.0, 0.0), to.rotation);
    assert!(matches!(
        CartesianLine::new(robot, &q, &infinite, 0.1, 1.0, s),
        Err(Error::NonFinitePose { what: "to", .. })
    ));
}
