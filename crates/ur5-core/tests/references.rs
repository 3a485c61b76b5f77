//! References of the user's own and rules of the user's own: the sampled [`Trajectory`]
//! against its defining formula (samples exact, the screw motion between them, held outside),
//! a circle tracked by resolved rate through it, and a rule run by the stepper with its
//! checks.

use std::f64::consts::{PI, TAU};

use ur5_core::control::{
    AbortReason, Controller, JacobianController, Outcome, Reference, ResolvedRate, Rule, RuleInput,
    Settings, Trajectory,
};
use ur5_core::nalgebra::{Rotation3, Translation3, Vector3};
use ur5_core::{Error, Joints, Pose, Robot};

const Q0: [f64; 6] = [0.3, -1.2, 1.2, -1.6, -1.5, 0.2];

fn rotation_about_z_through(point: Vector3<f64>, angle: f64) -> Pose {
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), angle);
    Pose::from_parts((point - r * point).into(), r)
}

#[test]
fn a_trajectory_passes_its_samples_exactly_and_holds_outside_them() {
    let a = Pose::from_parts(Translation3::new(0.1, 0.2, 0.3), Rotation3::identity());
    let b = rotation_about_z_through(Vector3::new(0.5, 0.0, 0.0), 1.0) * a;
    let c = Pose::from_parts(Translation3::new(-0.2, 0.1, 0.4), b.rotation);
    let path = Trajectory::new(vec![0.5, 1.0, 2.5], vec![a, b, c]).expect("valid");
    for (t, g) in [
        (0.5, a),
        (1.0, b),
        (2.5, c),
        (0.0, a),
        (0.3, a),
        (3.0, c),
        (1e9, c),
    ] {
        assert_eq!(path.pose(t), g, "t = {t}");
    }
    assert_eq!(path.end_time(), 2.5);
}

/// Between samples related by a rotation about a fixed axis, the screw motion is the rotation
/// by the fraction of the angle about the same axis (computed here without log or exp).
#[test]
fn between_samples_a_trajectory_follows_the_screw_motion() {
    let point = Vector3::new(0.4, -0.3, 0.2);
    let a = Pose::from_parts(
        Translation3::new(0.1, -0.5, 0.3),
        Rotation3::from_euler_angles(PI, 0.2, 0.1),
    );
    let angle = 2.0;
    let b = rotation_about_z_through(point, angle) * a;
    let path = Trajectory::new(vec![0.0, 4.0], vec![a, b]).expect("valid");
    for k in 0..=20 {
        let s = k as f64 / 20.0;
        let expected = rotation_about_z_through(point, s * angle) * a;
        let got = path.pose(4.0 * s);
        assert!((got.translation.vector - expected.translation.vector).norm() < 1e-14);
        assert!((got.rotation.matrix() - expected.rotation.matrix()).norm() < 1e-14);
    }
}

#[test]
fn bad_trajectories_are_refused() {
    let g = Pose::identity();
    let cases: Vec<(Vec<f64>, Vec<Pose>)> = vec![
        (vec![], vec![]),
        (vec![0.0, 1.0], vec![g]),
        (vec![-1.0], vec![g]),
        (vec![f64::NAN], vec![g]),
        (vec![0.0, 1.0, 1.0], vec![g, g, g]),
        (vec![0.0, 2.0, 1.0], vec![g, g, g]),
    ];
    for (times, poses) in cases {
        match Trajectory::new(times.clone(), poses) {
            Err(Error::InvalidSetting { name, .. }) => assert_eq!(name, "trajectory times"),
            other => panic!("{times:?}: {other:?}"),
        }
    }
}

/// A circle of radius 5 cm in 10 s, sampled every tick, tracked by resolved rate within
/// 1e-4 m of the circle itself (the distance to the circle's own formula at each tick).
#[test]
fn resolved_rate_tracks_a_sampled_circle() {
    let robot = Robot::ur5();
    let q0 = Joints::from(Q0);
    let start = robot.fk(&q0);
    // From rest to rest (a smoothstep of the time), as the joint limits need.
    let circle = |t: f64| {
        let u = t.clamp(0.0, 10.0) / 10.0;
        let angle = TAU * u * u * (3.0 - 2.0 * u);
        let offset = Vector3::new(angle.cos() - 1.0, angle.sin(), 0.0) * 0.05;
        start.translation.vector + offset
    };
    let s = Settings::default();
    let times: Vec<f64> = (0..=1250).map(|k| k as f64 * s.dt).collect();
    let poses = times
        .iter()
        .map(|&t| Pose::from_parts(circle(t).into(), start.rotation))
        .collect();
    let path = Trajectory::new(times, poses).expect("valid");
    let mut rr = ResolvedRate::new(robot, &q0, path, s).expect("valid");
    let steps: Vec<_> = rr.by_ref().collect();
    assert_eq!(rr.finish().expect("finished").outcome, Outcome::Converged);
    assert!(steps.len() >= 1250);
    for step in &steps {
        let off = (step.pose.translation.vector - circle(step.t)).norm();
        assert!(off < 1e-4, "t = {}: {off}", step.t);
    }
}

/// A rule of the user's own, with state: resolved rate whose gain doubles each tick up to the
/// settings' (a soft start), counting its calls.
struct SoftStart {
    scale: f64,
    calls: usize,
}

impl Rule for SoftStart {
    fn delta(&mut self, input: &RuleInput<'_>, s: &Settings) -> Result<Joints, AbortReason> {
        self.calls += 1;
        self.scale = (self.scale * 2.0).min(1.0);
        let b = input.xi * (-self.scale * s.gain * s.dt) + input.feedforward;
        assert_eq!(*input.q, input.q.map(|x| x), "q is the state's");
        input.jacobian.solve(&b).ok_or(AbortReason::NonFinite)
    }
}

#[test]
fn a_rule_of_ones_own_runs_with_the_steppers_checks() {
    let robot = Robot::ur5();
    let q0 = Joints::from(Q0);
    let goal = robot.fk(&Joints::new(0.5, -1.0, 1.0, -1.5, -1.4, 0.4));
    let rule = SoftStart {
        scale: 1.0 / 64.0,
        calls: 0,
    };
    let mut c = JacobianController::with_rule(robot.clone(), &q0, goal, Settings::default(), rule)
        .expect("valid");
    let steps: Vec<_> = c.by_ref().collect();
    let finish = c.finish().expect("finished");
    assert_eq!(finish.outcome, Outcome::Converged);
    assert!(finish.d_r3 <= Settings::default().position_tolerance);
    // Each step is checked and its pose is fk of its joints.
    for step in &steps {
        assert!(step.qd.amax() <= Settings::default().safety.max_joint_speed * (1.0 + 1e-12));
        assert_eq!(step.pose, robot.fk(&step.q));
    }
    // The floor check applies to the rule's commands too: a goal under the floor aborts.
    let mut under = goal;
    under.translation.vector.z = -0.5;
    let rule = SoftStart {
        scale: 1.0,
        calls: 0,
    };
    let mut c =
        JacobianController::with_rule(robot, &q0, under, Settings::default(), rule).expect("valid");
    c.by_ref().for_each(drop);
    match c.finish().expect("finished").outcome {
        Outcome::Aborted {
            reason: AbortReason::Floor { .. },
        } => {}
        other => panic!("{other:?}"),
    }
}
