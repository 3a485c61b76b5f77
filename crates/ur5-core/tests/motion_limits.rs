//! The joint acceleration and jerk limits, checked from the commanded joints alone: the finite
//! differences v = Δq/dt, a = Δv/dt and j = Δa/dt a user computes from `Step::q`, from rest at
//! q₀.

mod common;

use proptest::prelude::*;
use ur5_core::control::{
    AbortReason, CartesianLine, Controller, DampedLeastSquares, Damping, IkFollower, JointMove,
    Method, Outcome, Polyline, QUINTIC_PEAK_ACCELERATION, QUINTIC_PEAK_JERK, QUINTIC_PEAK_VELOCITY,
    ResolvedRate, Settings, Step, StepSize, StraightLine, TransposeJacobian, ramp_duration,
};
use ur5_core::nalgebra::Vector3;
use ur5_core::task::TaskStep;
use ur5_core::{Error, Joints, Pose, REAL_ARM_ACCELERATION, REAL_ARM_JERK, Robot};

const Q0: [f64; 6] = [0.3, -1.2, 1.2, -1.6, -1.5, 0.2];

/// Settings with the real-arm limits and the floor far away.
fn limited() -> Settings {
    let mut s = Settings::default();
    s.safety.max_joint_acceleration = REAL_ARM_ACCELERATION;
    s.safety.max_joint_jerk = REAL_ARM_JERK;
    s.safety.floor_margin = -1e3;
    s
}

/// The largest |v|, |a| and |j| of the joints `q₀, steps…` from rest before q₀ to rest after
/// the last step (its joints held for three ticks), and that each step's `qd` and `qdd` are
/// those differences.
fn peaks(q0: &Joints, steps: &[Step], dt: f64) -> [f64; 3] {
    let (mut q, mut v, mut a) = (*q0, Joints::zeros(), Joints::zeros());
    let mut peak = [0.0_f64; 3];
    let last = steps.last().map_or(*q0, |s| s.q);
    let held = std::iter::repeat_n((last, None), 3);
    for (joints, step) in steps.iter().map(|s| (s.q, Some(s))).chain(held) {
        let v1 = (joints - q) / dt;
        let a1 = (v1 - v) / dt;
        let j1 = (a1 - a) / dt;
        if let Some(step) = step {
            assert!(
                (v1 - step.qd).amax() <= 1e-9 * (1.0 + v1.amax()),
                "qd at {}",
                step.t
            );
            assert!(
                (a1 - step.qdd).amax() <= 1e-6 * (1.0 + a1.amax()),
                "qdd at {}",
                step.t
            );
        }
        peak = [
            peak[0].max(v1.amax()),
            peak[1].max(a1.amax()),
            peak[2].max(j1.amax()),
        ];
        (q, v, a) = (joints, v1, a1);
    }
    peak
}

/// Whether `peak` is within the speed, acceleration and jerk limits of `s`, to a relative 1e-9.
fn within(peak: [f64; 3], s: &Settings) -> bool {
    let l = &s.safety;
    let limits = [
        l.max_joint_speed,
        l.max_joint_acceleration,
        l.max_joint_jerk,
    ];
    (0..3).all(|i| peak[i] <= limits[i] * (1.0 + 1e-9))
}

proptest! {
    #![proptest_config(common::config(100))]

    /// Any joint move within any limits: from rest, every difference within the limits, at q₁,
    /// and T time-optimal: no shorter than a rest-to-rest move can be (D/V, 2√(D/A) for
    /// bang-bang acceleration, ∛(32·D/J) for bang-bang jerk) and no longer than the quintic
    /// within the same limits (10/√3 and 60 its peaks of s″ and s‴), to a tick.
    #[test]
    fn joint_moves_keep_the_limits(
        q0 in common::joints(),
        q1 in common::joints(),
        accel in 0.5..20.0f64,
        jerk in 2.0..400.0f64,
        dt in 0.002..0.01f64,
    ) {
        let mut s = limited();
        s.safety.max_joint_acceleration = accel;
        s.safety.max_joint_jerk = jerk;
        s.dt = dt;
        let mut mv = JointMove::new(Robot::ur5(), &q0, &q1, s).expect("valid move");
        let steps: Vec<Step> = mv.by_ref().collect();
        prop_assert_eq!(mv.finish().expect("finished").outcome, Outcome::Converged);
        prop_assert_eq!(steps.last().expect("a step").q, q1);
        let peak = peaks(&q0, &steps, dt);
        prop_assert!(within(peak, &s), "{:?}", peak);
        prop_assert!(within(peaks(&q0, &steps, dt), &s), "{:?}", peaks(&q0, &steps, dt));
        let d = (q1 - q0).amax();
        let quintic = f64::max(
            QUINTIC_PEAK_VELOCITY * d / s.safety.max_joint_speed,
            f64::max((QUINTIC_PEAK_ACCELERATION * d / accel).sqrt(), (QUINTIC_PEAK_JERK * d / jerk).cbrt()),
        );
        let fastest = f64::max(
            d / s.safety.max_joint_speed,
            f64::max(2.0 * (d / accel).sqrt(), (32.0 * d / jerk).cbrt()),
        );
        let duration = mv.duration();
        prop_assert!(duration >= fastest * (1.0 - 1e-9), "{} < {}", duration, fastest);
        prop_assert!(duration < quintic.max(dt) + dt + 1e-12, "{} > {}", duration, quintic);
    }
}

/// A jerk limit alone (no acceleration limit) and tiny limits still give a move within them.
#[test]
fn jerk_alone_and_tiny_limits() {
    let q0 = Joints::from(Q0);
    let q1 = Joints::new(1.2, -0.4, 0.3, -2.0, -1.0, 1.1);
    for (accel, jerk, dt) in [
        (f64::INFINITY, 50.0, 0.008),
        (0.05, 0.1, 0.002),
        (5.0, 0.2, 0.002),
    ] {
        let mut s = limited();
        s.safety.max_joint_acceleration = accel;
        s.safety.max_joint_jerk = jerk;
        s.dt = dt;
        s.max_steps = 10_000_000;
        let mut mv = JointMove::new(Robot::ur5(), &q0, &q1, s).expect("valid move");
        let steps: Vec<Step> = mv.by_ref().collect();
        let finish = mv.finish().expect("finished");
        assert_eq!(finish.outcome, Outcome::Converged, "{accel} {jerk}");
        assert_eq!(steps.last().expect("a step").q, q1);
        let peak = peaks(&q0, &steps, dt);
        // Rounding of the joints on top, as the run's own check allows.
        let rounding = 16.0 * f64::EPSILON * 4.0;
        assert!(
            peak[1] <= accel * (1.0 + 1e-9) + rounding / dt.powi(2),
            "{peak:?}"
        );
        assert!(
            peak[2] <= jerk * (1.0 + 1e-9) + rounding / dt.powi(3),
            "{peak:?}"
        );
    }
}

/// The quintic's peaks: s″ at τ = ½ − √3/6 and s‴ at τ = 0, by differences of `quintic`.
#[test]
fn quintic_peaks() {
    use ur5_core::control::quintic;
    let h = 1e-4;
    let tau = 0.5 - 3f64.sqrt() / 6.0;
    let second = (quintic(tau + h) - 2.0 * quintic(tau) + quintic(tau - h)) / (h * h);
    assert!(
        (second - QUINTIC_PEAK_ACCELERATION).abs() < 1e-5,
        "{second}"
    );
    let third =
        (quintic(3.0 * h) - 3.0 * quintic(2.0 * h) + 3.0 * quintic(h) - quintic(0.0)) / (h * h * h);
    // The difference is the mean of s‴ = 60 − 360τ + 360τ² over [0, 3h]: 60 − 0.054 here.
    assert!((third - QUINTIC_PEAK_JERK).abs() < 0.1, "{third}");
}

/// The Jacobian controllers keep the limits on fixed goals and on a moving reference, converge
/// and end at rest.
#[test]
fn jacobian_controllers_keep_the_limits() {
    let robot = Robot::ur5();
    let q0 = Joints::from(Q0);
    let start = robot.fk(&q0);
    let goal = Pose::translation(0.15, -0.1, -0.12) * start;
    let s = limited();
    let runs: Vec<(&str, Box<dyn Controller>)> = vec![
        (
            "rr",
            Box::new(ResolvedRate::new(robot.clone(), &q0, goal, s).expect("valid")),
        ),
        (
            "dls",
            Box::new(
                DampedLeastSquares::new(robot.clone(), &q0, goal, s, Damping::default())
                    .expect("valid"),
            ),
        ),
        (
            "tj",
            Box::new(
                TransposeJacobian::new(robot.clone(), &q0, goal, s, StepSize::Adaptive)
                    .expect("valid"),
            ),
        ),
        (
            "tj on a line",
            Box::new(
                TransposeJacobian::new(
                    robot.clone(),
                    &q0,
                    // From and to rest within the limits, as the tasks' lines: tj's capped step
                    // cannot make up for a reference that jumps to speed.
                    StraightLine::new(&start, &goal, 0.05, 0.5)
                        .expect("a line")
                        .with_ramp(ramp_duration(&s.safety)),
                    s,
                    StepSize::Adaptive,
                )
                .expect("valid"),
            ),
        ),
        (
            "rr on a line",
            Box::new(
                ResolvedRate::new(
                    robot.clone(),
                    &q0,
                    StraightLine::new(&start, &goal, 0.1, 1.0).expect("a line"),
                    s,
                )
                .expect("valid"),
            ),
        ),
    ];
    for (name, mut run) in runs {
        let steps: Vec<Step> = run.by_ref().collect();
        let finish = run.finish().expect("finished");
        assert_eq!(finish.outcome, Outcome::Converged, "{name}");
        let tolerance = if name.starts_with("tj") {
            Settings::precise(Method::TransposeJacobian).position_tolerance
        } else {
            s.position_tolerance
        };
        assert!(finish.d_r3 <= tolerance, "{name}: {}", finish.d_r3);
        let peak = peaks(&q0, &steps, s.dt);
        assert!(within(peak, &s), "{name}: {peak:?}");
        // The limits bind: the raw commands would go faster (tj hands a fixed goal to a line
        // whose ramps keep within them).
        if !name.starts_with("tj") {
            assert!(peak[1] > 0.5 * REAL_ARM_ACCELERATION, "{name}: {peak:?}");
        }
        // Braked: the last command is at rest.
        let n = steps.len();
        assert!((steps[n - 1].q - steps[n - 2].q).amax() <= 1e-12, "{name}");
    }
}

/// IK along a line ramps from and to rest within the limits and reaches the goal exactly.
#[test]
fn ik_along_a_line_keeps_the_limits() {
    let robot = Robot::ur5();
    let q0 = Joints::from(Q0);
    let goal = Pose::translation(0.0, 0.0, -0.05) * robot.fk(&q0);
    let s = limited();
    let mut line = CartesianLine::new(robot, &q0, &goal, 0.1, 1.0, s).expect("valid");
    // The ramp of the limits, slowed down with the line to a whole number of ticks.
    let ramp = ramp_duration(&s.safety);
    assert!(line.line().ramp() >= ramp && line.line().ramp() <= ramp * (1.0 + s.dt / 0.5));
    let steps: Vec<Step> = line.by_ref().collect();
    let finish = line.finish().expect("finished");
    assert_eq!(finish.outcome, Outcome::Converged);
    assert!(finish.d_r3 < 1e-9 && finish.d_so3 < 1e-9);
    assert!(within(peaks(&q0, &steps, s.dt), &s));
}

/// A path whose own timing breaks a limit (a constant speed from the first tick) is stopped
/// before the sample that would: here the first.
#[test]
fn ik_along_a_path_stops_before_breaking_a_limit() {
    let robot = Robot::ur5();
    let q0 = Joints::from(Q0);
    let start = robot.fk(&q0);
    let p = start.translation.vector;
    let corners = vec![p, p + Vector3::new(0.0, 0.0, -0.05)];
    let path = Polyline::new(corners, start.rotation, 0.1).expect("a path");
    let s = limited();
    let mut follower = IkFollower::follow(robot, &q0, path, s).expect("valid");
    let steps: Vec<Step> = follower.by_ref().collect();
    match follower.finish().expect("finished").outcome {
        Outcome::Aborted {
            reason: AbortReason::MotionLimit { quantity, .. },
        } => assert!(["acceleration", "jerk"].contains(&quantity.as_str())),
        other => panic!("{other:?}"),
    }
    assert!(steps.is_empty());
}

/// Limits that are not positive are refused by name; infinite ones mean none.
#[test]
fn limits_out_of_range_are_refused() {
    for value in [0.0, -1.0, f64::NAN, f64::NEG_INFINITY] {
        for name in ["max joint acceleration", "max joint jerk"] {
            let mut s = Settings::default();
            if name.contains("acceleration") {
                s.safety.max_joint_acceleration = value;
            } else {
                s.safety.max_joint_jerk = value;
            }
            match s.validate() {
                Err(Error::InvalidSetting { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{name} = {value}: {other:?}"),
            }
        }
    }
    let mut s = Settings::default();
    s.safety.max_joint_acceleration = f64::INFINITY;
    s.safety.max_joint_jerk = f64::INFINITY;
    assert!(s.validate().is_ok());
}

/// The largest |q̈| (rad/s²) of a tick-to-tick sign swing of a joint's acceleration (three
/// ticks of `segments` in a row alternating in sign, the smallest of the three) in a task's
/// `steps` after `q0`, the accelerations the finite differences from rest; 0 for none.
fn largest_swing(q0: &Joints, steps: &[TaskStep], segments: &[usize], dt: f64) -> f64 {
    let mut q = vec![*q0];
    q.extend(steps.iter().map(|s| s.step.q));
    let qd: Vec<Joints> = q.windows(2).map(|w| (w[1] - w[0]) / dt).collect();
    let mut qdd = vec![qd[0] / dt];
    qdd.extend(qd.windows(2).map(|w| (w[1] - w[0]) / dt));
    let mut largest = 0.0_f64;
    for (k, w) in qdd.windows(3).enumerate() {
        if !(k..k + 3).all(|t| segments.contains(&steps[t].segment)) {
            continue;
        }
        for ((a, b), c) in w[0].iter().zip(w[1].iter()).zip(w[2].iter()) {
            if a * b < 0.0 && b * c < 0.0 {
                largest = largest.max(a.abs().min(b.abs()).min(c.abs()));
            }
        }
    }
    largest
}

/// The whole default tasks of every method within the real-arm limits, across every segment
/// and boundary (the differences of the task's joints from rest to rest), with the error
/// tables' goals: move-and-place (ik 1e-9, rr and dls 0.1 mm, tj 1 mm at both goals; vertical
/// deviation 0.1 mm, tj 1 mm) and the tree (rr and dls 0.05 mm, tj 1 mm); tj's accelerations
/// on the lines without a tick-to-tick swing (none of all three ticks above 1e-3 rad/s²).
#[test]
fn default_tasks_keep_the_limits() {
    use ur5_core::task::{MovePlace, Trace};
    let robot = Robot::ur5();
    for method in [
        Method::Ik,
        Method::ResolvedRate,
        Method::TransposeJacobian,
        Method::DampedLeastSquares,
    ] {
        let tj = method == Method::TransposeJacobian;
        let mut task = MovePlace::new(method);
        task.settings.safety.max_joint_acceleration = REAL_ARM_ACCELERATION;
        task.settings.safety.max_joint_jerk = REAL_ARM_JERK;
        let q0 = task.plan(&robot).expect("plans").home;
        let mut run = task.run(&robot).expect("runs");
        let task_steps: Vec<TaskStep> = run.by_ref().collect();
        let steps: Vec<Step> = task_steps.iter().map(|s| s.step).collect();
        let summary = run.summary();
        assert!(summary.converged, "{method}: {:?}", summary.stopped);
        assert!(
            within(peaks(&q0, &steps, task.settings.dt), &task.settings),
            "{method}"
        );
        let goal = match method {
            Method::Ik => 1e-9,
            Method::TransposeJacobian => 1e-3,
            _ => 1e-4,
        };
        for end in [summary.errors.start, summary.errors.target] {
            assert!(end.expect("reached").d_r3 <= goal, "{method}");
        }
        let vertical = if tj { 1e-3 } else { 1e-4 };
        assert!(
            summary.max_vertical_deviation.expect("lines") <= vertical,
            "{method}"
        );
        if tj {
            let swing = largest_swing(&q0, &task_steps, &[1, 2, 4, 5], task.settings.dt);
            assert!(swing <= 1e-3, "tj swings by {swing} rad/s² on the lines");
        }

        let mut tree = Trace::tree(method);
        tree.settings.safety.max_joint_acceleration = REAL_ARM_ACCELERATION;
        tree.settings.safety.max_joint_jerk = REAL_ARM_JERK;
        let q0 = tree.plan(&robot).expect("plans").home;
        let mut run = tree.run(&robot).expect("runs");
        let steps: Vec<Step> = run.by_ref().map(|s| s.step).collect();
        let report = run.report();
        assert!(report.converged, "{method}: {:?}", report.stopped);
        assert!(
            within(peaks(&q0, &steps, tree.settings.dt), &tree.settings),
            "{method}"
        );
        let deviation = if tj { 1e-3 } else { 5e-5 };
        assert!(
            report.max_deviation <= deviation,
            "{method}: {}",
            report.max_deviation
        );
    }
}

/// The sweep's first 200 pairs (`UR5_LIMIT_PAIRS` for another count) by every method with the
/// real-arm limits: every feasible task converges within the default task's goals (the
/// vertical lines within 0.1 mm, 1 mm for transpose-Jacobian control; both goals within
/// 1e-4 m, 1e-3 m), and its commanded joints keep the limits from rest to rest.
#[test]
fn sweep_pairs_keep_the_limits() {
    use ur5_core::sweep::{Sweep, pair};
    use ur5_core::task::MovePlace;
    let robot = Robot::ur5();
    let pairs: usize = std::env::var("UR5_LIMIT_PAIRS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(200);
    let sweep = Sweep {
        max_joint_acceleration: REAL_ARM_ACCELERATION,
        max_joint_jerk: REAL_ARM_JERK,
        ..Sweep::default()
    };
    let mut tasks = 0;
    for index in 0..pairs {
        let p = pair(sweep.seed, index, 1.0);
        for method in [
            Method::Ik,
            Method::ResolvedRate,
            Method::TransposeJacobian,
            Method::DampedLeastSquares,
        ] {
            let task = MovePlace {
                start: p.start,
                target: p.target,
                settings: sweep.settings(method),
                home: sweep.home,
                free_motion: sweep.free_motion,
                ..MovePlace::new(method)
            };
            let Ok(plan) = task.plan(&robot) else {
                continue;
            };
            let mut run = task.run(&robot).expect("plans");
            let steps: Vec<Step> = run.by_ref().map(|s| s.step).collect();
            let summary = run.summary();
            assert!(summary.converged, "pair {index} by {method}");
            let goal = if method == Method::TransposeJacobian {
                1e-3
            } else {
                1e-4
            };
            let vertical = summary.max_vertical_deviation.expect("lines");
            assert!(vertical <= goal, "pair {index} by {method}: {vertical:e} m");
            for end in [summary.errors.start, summary.errors.target] {
                let d_r3 = end.expect("reached").d_r3;
                assert!(d_r3 <= goal, "pair {index} by {method}: {d_r3:e} m");
            }
            let peak = peaks(&plan.home, &steps, task.settings.dt);
            assert!(
                within(peak, &task.settings),
                "pair {index} by {method}: {peak:?}"
            );
            tasks += 1;
        }
    }
    assert!(tasks >= pairs * 4 * 9 / 10, "{tasks} tasks");
}
