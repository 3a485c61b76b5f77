//! The trace task: the built-in tree traced by every method within its goal, the outline
//! checks before motion, the CSV form and its bad inputs, the polyline path, and a user's
//! reference traced instead of an outline.

mod common;

use ur5_core::Error;
use ur5_core::Robot;
use ur5_core::control::Method;
use ur5_core::control::{Polyline, Reference};
use ur5_core::nalgebra::{Rotation3, Vector3};
use ur5_core::task::{
    OUTLINE_SEGMENT, Outline, Plane, TRACE_SEGMENTS, Trace, trajectory_from_csv_str, tree,
};

/// Traces the tree by `method`; the report, and the number of steps the iterator yielded.
fn trace_tree(method: Method) -> (ur5_core::task::TraceReport, usize) {
    let mut run = Trace::tree(method)
        .run(&Robot::ur5())
        .expect("the tree plans");
    let steps = run.by_ref().count();
    (run.report(), steps)
}

#[test]
fn every_method_traces_the_tree_within_its_goal() {
    for (method, goal) in [
        (Method::Ik, 0.5e-3),
        (Method::ResolvedRate, 0.5e-3),
        (Method::DampedLeastSquares, 0.5e-3),
        // Transpose-Jacobian control at its slower default speed (Trace::default_speed).
        (Method::TransposeJacobian, 2e-3),
    ] {
        let (report, steps) = trace_tree(method);
        assert!(report.converged, "{method:?}: {:?}", report.segments);
        assert_eq!(report.segments.len(), TRACE_SEGMENTS.len());
        assert_eq!(report.steps, steps);
        assert!(
            report.max_deviation <= goal,
            "{method:?}: {:.3e} m off the outline",
            report.max_deviation
        );
        assert!(report.rms_deviation <= report.max_deviation);
        assert!(
            report.max_rot_error < 0.01,
            "{method:?}: {}",
            report.max_rot_error
        );
        assert!(report.sim_time > 0.0 && report.max_deviation.is_finite());
    }
}

#[test]
fn the_ik_trace_passes_every_corner() {
    let trace = Trace::tree(Method::Ik);
    let robot = Robot::ur5();
    let mut run = trace.run(&robot).expect("plans");
    let corners = trace.gripper_corners();
    let tips: Vec<Vector3<f64>> = run
        .by_ref()
        .filter(|s| s.segment == OUTLINE_SEGMENT)
        .map(|s| {
            ur5_core::frames::gripper_pose(&s.step.pose)
                .translation
                .vector
        })
        .collect();
    // The path is sampled every 0.4 mm: each corner has a tick within half of that.
    for (i, c) in corners.iter().enumerate() {
        let nearest = tips
            .iter()
            .map(|p| (p - c).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest <= 0.2e-3 + 1e-9, "corner {i}: {nearest}");
    }
    // The last tick is the closing corner (to rounding).
    let (last, end) = (
        tips.last().expect("ticks"),
        corners.last().expect("corners"),
    );
    assert!((last - end).norm() < 1e-9, "{last:?} vs {end:?}");
}

#[test]
fn the_tree_is_a_closed_polygon_about_0_3_m_tall() {
    let t = tree();
    assert!((15..=30).contains(&t.len()), "{}", t.len());
    assert!(t.is_planar());
    let heights: Vec<f64> = t.points().iter().map(|p| p.y).collect();
    let top = heights.iter().copied().fold(f64::MIN, f64::max);
    let bottom = heights.iter().copied().fold(f64::MAX, f64::min);
    assert!((top - bottom - 0.305).abs() < 1e-3, "{}", top - bottom);
    // Symmetric about the trunk's axis.
    for p in t.points() {
        assert!(
            t.points()
                .iter()
                .any(|q| (q.x + p.x).abs() < 1e-12 && (q.y - p.y).abs() < 1e-12),
            "{p:?} has no mirror image"
        );
    }
}

#[test]
fn an_outline_round_trips_through_csv() {
    for outline in [
        tree(),
        Outline::spatial(&[[0.1, -0.4, 0.2], [0.2, -0.4, 0.25], [1.0 / 3.0, -0.45, 0.3]])
            .expect("valid"),
    ] {
        let back = Outline::from_csv_str(&outline.to_csv()).expect("reads back");
        assert_eq!(back, outline);
    }
    let text = "# a square\n0,0\n 0.1 , 0 # right\n\n0.1,0.1\n0,0.1\n";
    let square = Outline::from_csv_str(text).expect("valid");
    assert_eq!(square.len(), 4);
    assert_eq!(square.points()[1], Vector3::new(0.1, 0.0, 0.0));
}

#[test]
fn bad_csv_is_refused_with_its_line() {
    let cases = [
        ("0,0\n0.1,abc\n", Some(2), "not a number"),
        ("0,0\n0.1\n", Some(2), "1 values"),
        ("0,0\n0.1,0.2,0.3,0.4\n", Some(2), "4 values"),
        ("0,0\n# c\n0.1,0.2,0.3\n", Some(3), "mixed"),
        ("0,0\nNaN,1\n", Some(2), "finite"),
        ("0,0\n1,inf\n", Some(2), "finite"),
        ("", None, "no points"),
        ("# only a comment\n\n", None, "no points"),
        ("0.1,0.2\n", None, "at least two"),
    ];
    for (text, line, what) in cases {
        match Outline::from_csv_str(text) {
            Err(e @ Error::Outline { line: l, .. }) => {
                assert_eq!(l, line, "{text:?}: {e}");
                assert!(e.to_string().contains(what), "{text:?}: {e}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
}

#[test]
fn malformed_references_are_refused_naming_the_line() {
    let ok = "0,0.3,-0.4,0.3,0,3.1,0\n";
    let cases = [
        (format!("{ok}1,0.3,-0.4,0.3,0,3.1\n"), Some(2), "6 values"),
        (
            format!("{ok}0,0.3,-0.4,0.3,0,3.1,0\n"),
            Some(2),
            "must increase",
        ),
        (
            "-1,0.3,-0.4,0.3,0,3.1,0\n".to_owned(),
            Some(1),
            "at least 0",
        ),
        (
            format!("{ok}1,p[0.3,-0.4,nan,0,3.1,0]\n"),
            Some(2),
            "finite",
        ),
        (
            format!("{ok}1,0.3,-0.4,0.3,1e300,1e300,0\n"),
            Some(2),
            "rotation vector",
        ),
        ("# nothing\n".to_owned(), None, "no samples"),
        (
            format!("{ok}1,p[0.3,-0.4,0.3,0,3.1,0\n"),
            Some(2),
            "without the `]`",
        ),
        (
            format!("{ok}1,0.3,-0.4,0.3,0,3.1,0]\n"),
            Some(2),
            "`0]` is not a number",
        ),
        (
            format!("{ok}1,-0.3]5,-0.4,0.3,0,3.1,0\n"),
            Some(2),
            "not a number",
        ),
        (
            format!("{ok}1,-0.p[35,-0.4,0.3,0,3.1,0\n"),
            Some(2),
            "not a number",
        ),
        (format!("{ok}p[]\n"), Some(2), "not a number"),
        (
            "1.0000001,0.3,-0.4,0.3,0,3.1,0\n1,0.3,-0.4,0.3,0,3.1,0\n".to_owned(),
            Some(2),
            "time 1 after 1.0000001",
        ),
    ];
    for (text, line, what) in cases {
        match trajectory_from_csv_str(&text) {
            Err(e @ Error::Reference { line: l, .. }) => {
                assert_eq!(l, line, "{text:?}: {e}");
                assert!(e.to_string().contains(what), "{text:?}: {e}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
    // One sample reads, but is no reference to trace.
    let one = trajectory_from_csv_str(ok).expect("one sample");
    let e = Trace::following(one, Method::ResolvedRate).expect_err("too short");
    assert!(e.to_string().contains("at least two"), "{e}");
}

#[test]
fn an_outline_out_of_reach_is_refused_before_any_motion_with_its_points() {
    let robot = Robot::ur5();
    let mut trace = Trace::tree(Method::ResolvedRate);
    trace.scale = 4.0;
    match trace.plan(&robot) {
        Err(e) => {
            let Error::OutlineUnreachable { points, .. } = &e else {
                panic!("{e}");
            };
            assert!(!points.is_empty() && points.iter().all(|&p| (1..=25).contains(&p)));
            assert!(e.to_string().contains("point"), "{e}");
            // The top of the tree (the star, points 9-19) is what leaves the workspace.
            assert!(points.iter().any(|p| (9..=19).contains(p)), "{points:?}");
        }
        Ok(_) => panic!("planned"),
    }
    assert!(trace.run(&robot).is_err());
    // Below the floor.
    let mut low = Trace::tree(Method::Ik);
    low.origin.z = -0.1;
    assert!(matches!(
        low.plan(&robot),
        Err(Error::OutlineUnreachable { .. })
    ));
}

#[test]
fn bad_settings_are_refused() {
    let robot = Robot::ur5();
    for change in [
        (|t: &mut Trace| t.speed = 0.0) as fn(&mut Trace),
        |t| t.scale = f64::NAN,
        |t| t.approach_distance = -0.01,
        |t| t.settings.gain = -1.0,
        |t| {
            t.orientation = Some(Rotation3::from_matrix_unchecked(
                ur5_core::nalgebra::Matrix3::identity() * 2.0,
            ))
        },
    ] {
        let mut t = Trace::tree(Method::Ik);
        change(&mut t);
        assert!(t.plan(&robot).is_err());
    }
}

#[test]
fn planes_place_the_drawing_axes() {
    let square = Outline::planar(&[[0.0, 0.0], [0.1, 0.0], [0.1, 0.2]]).expect("valid");
    let origin = Vector3::new(0.1, -0.4, 0.2);
    for (plane, second) in [
        (Plane::Xz, Vector3::new(0.3, -0.4, 0.2)),
        (Plane::Yz, Vector3::new(0.1, -0.2, 0.2)),
        (Plane::Xy, Vector3::new(0.3, -0.4, 0.2)),
    ] {
        let placed = square.place(plane, &origin, 2.0);
        assert_eq!(placed[0], origin);
        assert!((placed[1] - second).norm() < 1e-15, "{plane:?}");
        let [u, v, n] = plane.axes();
        assert!((u.cross(&v) - n).norm() < 1e-15 || (u.cross(&v) + n).norm() < 1e-15);
        assert_eq!(plane.to_string().parse::<Plane>().ok(), Some(plane));
    }
    assert!("zz".parse::<Plane>().is_err());
}

#[test]
fn a_polyline_runs_its_edges_at_its_speed() {
    let corners = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.3, 0.0, 0.0),
        Vector3::new(0.3, 0.4, 0.0),
    ];
    let path = Polyline::new(corners.clone(), Rotation3::identity(), 0.1).expect("valid");
    assert!((path.length() - 0.7).abs() < 1e-15);
    assert!((path.end_time() - 7.0).abs() < 1e-12);
    let at = |t: f64| path.pose(t).translation.vector;
    assert!((at(1.0) - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-15);
    assert!((at(3.0) - corners[1]).norm() < 1e-15);
    assert!((at(5.0) - Vector3::new(0.3, 0.2, 0.0)).norm() < 1e-15);
    assert_eq!(at(9.0), corners[2]);
    assert_eq!(at(-1.0), corners[0]);
    assert_eq!(path.edge_at(0.29), 0);
    assert_eq!(path.edge_at(0.31), 1);
    assert!((path.distance(&Vector3::new(0.15, 0.05, 0.0)) - 0.05).abs() < 1e-15);
    assert!((path.distance(&Vector3::new(0.4, 0.5, 0.0)) - 0.02_f64.sqrt()).abs() < 1e-15);
    assert!(Polyline::new(vec![corners[0]], Rotation3::identity(), 0.1).is_err());
    assert!(Polyline::new(corners.clone(), Rotation3::identity(), -1.0).is_err());
    let mut nan = corners;
    nan[1].y = f64::NAN;
    assert!(Polyline::new(nan, Rotation3::identity(), 0.1).is_err());
}

/// Regression: a UTF-8 byte-order mark made line 1 "not a number".
#[test]
fn a_byte_order_mark_is_skipped() {
    let plain = Outline::from_csv_str("0,0\n0.1,0\n0.1,0.1\n");
    let marked = Outline::from_csv_str("\u{feff}0,0\n0.1,0\n0.1,0.1\n");
    assert!(plain.is_ok());
    assert_eq!(marked, plain);
}

/// Regression: an outline had no size cap (`--path /dev/zero` read until memory ran out).
#[test]
fn outlines_beyond_the_caps_are_refused() {
    use ur5_core::task::{MAX_OUTLINE_BYTES, MAX_OUTLINE_POINTS};
    let many = "0,0\n".repeat(MAX_OUTLINE_POINTS + 1);
    let e = Outline::from_csv_str(&many).err().map(|e| e.to_string());
    assert!(
        e.as_deref().unwrap_or("").contains("at most 100000"),
        "{e:?}"
    );
    let at_cap = "0,0\n".repeat(MAX_OUTLINE_POINTS);
    assert_eq!(
        Outline::from_csv_str(&at_cap).map(|o| o.len()).ok(),
        Some(MAX_OUTLINE_POINTS)
    );
    let huge = "#".repeat(MAX_OUTLINE_BYTES + 1);
    let e = Outline::from_csv_str(&huge).err().map(|e| e.to_string());
    assert!(e.as_deref().unwrap_or("").contains("over 8 MiB"), "{e:?}");
    let points: Vec<[f64; 2]> = (0..=MAX_OUTLINE_POINTS).map(|i| [i as f64, 0.0]).collect();
    assert!(Outline::planar(&points).is_err());
}

/// Regression: `trace --speed 1e-6` grew until memory ran out; it is refused before any motion.
#[test]
fn a_crawling_trace_is_refused_before_it_starts() {
    let mut trace = Trace::tree(Method::ResolvedRate);
    trace.speed = 1e-6;
    match trace.run(&Robot::ur5()).err() {
        Some(e @ Error::TooManySteps { .. }) => {
            assert!(e.to_string().contains("tool speed = 1e-06 m/s"), "{e}")
        }
        other => panic!("{other:?}"),
    }
}

/// Regression: `trace --speed 0.5` blamed a branch jump, the floor or a singularity; the cause
/// is the joint-speed limit. The error names it and a speed that works, and does: at that speed
/// the tree plans, and 1.1 % faster (past the three digits' rounding) it fails again on speed.
#[test]
fn a_trace_too_fast_for_the_joints_names_the_speed_limit_and_a_speed_that_works() {
    let robot = Robot::ur5();
    let mut trace = Trace::tree(Method::Ik);
    trace.speed = 0.5;
    let message = match trace.plan(&robot).err() {
        Some(e @ Error::OutlineUnreachable { .. }) => e.to_string(),
        other => panic!("{other:?}"),
    };
    let limit = trace.settings.safety.max_joint_speed;
    assert!(
        message.contains(&format!(
            "at 0.5 m/s a joint would pass the speed limit of {limit} rad/s"
        )),
        "{message}"
    );
    let works: f64 = message
        .split_once("rad/s (")
        .and_then(|(_, rest)| rest.split_once(" m/s or slower keeps it)"))
        .and_then(|(speed, _)| speed.parse().ok())
        .unwrap_or_else(|| panic!("a speed in {message}"));
    assert!(works > 0.0 && works < 0.5, "{works}");
    trace.speed = works;
    trace.plan(&robot).expect("the suggested speed works");
    trace.speed = works * 1.011;
    let message = trace.plan(&robot).err().map(|e| e.to_string());
    assert!(
        message
            .as_deref()
            .is_some_and(|m| m.contains("speed limit")),
        "{message:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// A user's reference traced instead of an outline

/// The user's reference, in closed form (the oracle): a 3 cm circle about (0.3, −0.45, 0.25)
/// in base, the pen tilted 0.2 rad off straight down and the gripper turning 0.6 rad about it,
/// from rest to rest over `duration` seconds (the progress a smoothstep 3u² − 2u³).
fn tilted_circle(t: f64, duration: f64) -> ur5_core::Pose {
    let u = (t / duration).clamp(0.0, 1.0);
    let s = u * u * (3.0 - 2.0 * u);
    let angle = std::f64::consts::TAU * s;
    let down = ur5_core::task::gripper_down(
        0.3 + 0.03 * angle.cos(),
        -0.45 + 0.03 * angle.sin(),
        0.25,
        0.6 * s,
    );
    down * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.2)
}

#[test]
fn every_method_traces_a_reference_that_turns_and_tilts_within_its_goal() {
    let robot = Robot::ur5();
    let duration = 6.0;
    let reference = common::sampled(|t| tilted_circle(t, duration), duration, 0.002);
    for (method, goal) in [
        (Method::Ik, 1e-6),
        (Method::ResolvedRate, 1e-4),
        (Method::DampedLeastSquares, 1e-4),
        // Transpose-Jacobian control lags a moving reference in proportion to its speed
        // (Trace::default_speed), here up to 4.7 cm/s.
        (Method::TransposeJacobian, 6e-3),
    ] {
        let trace = Trace::following(reference.clone(), method).expect("a trace");
        let mut run = trace.run(&robot).expect("the reference plans");
        let steps: Vec<_> = run.by_ref().collect();
        let report = run.report();
        assert!(report.converged, "{method:?}: {:?}", report.stopped);
        // The figures again, from the steps and the closed form: the traced segment's ticks
        // are k·dt from its start.
        let traced: Vec<_> = steps
            .iter()
            .filter(|s| s.segment == OUTLINE_SEGMENT)
            .collect();
        let start = traced[0].step.t - trace.settings.dt;
        let (mut worst, mut worst_turn, mut squares) = (0.0_f64, 0.0_f64, 0.0);
        for s in &traced {
            let tip = ur5_core::frames::gripper_pose(&s.step.pose);
            let wanted = tilted_circle(s.step.t - start, duration);
            let d = (tip.translation.vector - wanted.translation.vector).norm();
            worst = worst.max(d);
            squares += d * d;
            worst_turn = worst_turn.max((wanted.rotation.inverse() * tip.rotation).angle());
        }
        let rms = (squares / traced.len() as f64).sqrt();
        // The sampled reference lies within 1e-7 m and rad of the closed form.
        assert!((report.max_deviation - worst).abs() < 1e-7, "{method:?}");
        assert!((report.rms_deviation - rms).abs() < 1e-7, "{method:?}");
        assert!(
            (report.max_rot_error - worst_turn).abs() < 1e-7,
            "{method:?}"
        );
        assert!(worst <= goal, "{method:?}: {worst:.3e} m off the reference");
        assert!(
            worst_turn <= 10.0 * goal,
            "{method:?}: {worst_turn:.3e} rad"
        );
        // The traced segment lasts the reference's duration and the few ticks that bring the
        // arm to rest within the limits.
        let last = traced[traced.len() - 1].step.t - start;
        assert!(
            last >= duration - trace.settings.dt && last <= duration + 0.1,
            "{method:?}: {last}"
        );
    }
}

#[test]
fn a_reference_is_approached_and_left_along_its_own_pen() {
    let robot = Robot::ur5();
    let duration = 4.0;
    let trace = Trace::following(
        common::sampled(|t| tilted_circle(t, duration), duration, 0.01),
        Method::ResolvedRate,
    )
    .expect("a trace");
    let plan = trace.plan(&robot).expect("plans");
    for (pose, end) in [
        (&plan.approach, tilted_circle(0.0, duration)),
        (&plan.retreat, tilted_circle(duration, duration)),
    ] {
        let backed_off = end.translation.vector - end.rotation * Vector3::z() * 0.05;
        assert!((pose.translation.vector - backed_off).norm() < 1e-12);
        assert!((pose.rotation.inverse() * end.rotation).angle() < 1e-12);
    }
    // The outline drawn is the samples' positions.
    assert_eq!(trace.outline.len(), 401);
    assert!(!trace.outline.is_planar());
}

#[test]
fn a_reference_too_fast_for_the_joints_names_a_slowdown_that_works() {
    let robot = Robot::ur5();
    // Half a turn about the pen in 0.4 s at a fixed point: joint 6 at about 7.9 rad/s.
    let turn = |t: f64| ur5_core::task::gripper_down(0.3, -0.45, 0.2, std::f64::consts::PI * t);
    let at = |duration: f64| {
        let reference = common::sampled(|t| turn(t / duration), duration, 0.01);
        Trace::following(reference, Method::ResolvedRate)
            .expect("a trace")
            .plan(&robot)
    };
    let message = match at(0.4).err() {
        Some(e @ Error::ReferenceUnreachable { .. }) => e.to_string(),
        other => panic!("{other:?}"),
    };
    let factor: f64 = message
        .split_once("rad/s (")
        .and_then(|(_, rest)| rest.split_once(" times slower keeps it)"))
        .and_then(|(f, _)| f.parse().ok())
        .unwrap_or_else(|| panic!("a factor in {message}"));
    assert!(factor > 1.0, "{message}");
    at(0.4 * factor * 1.01).expect("slowed down as named, it plans");
    let slower = at(0.4 * factor * 0.95).err().map(|e| e.to_string());
    assert!(
        slower.as_deref().is_some_and(|m| m.contains("speed limit")),
        "{slower:?}"
    );
}

#[test]
fn a_reference_partly_out_of_reach_is_refused_with_its_samples() {
    let down = |x: f64| ur5_core::task::gripper_down(x, -0.45, 0.2, 0.0);
    let poses = vec![
        down(0.3),
        down(0.31),
        down(2.0),
        down(2.1),
        down(0.33),
        down(0.34),
    ];
    let times = (0..poses.len()).map(|k| k as f64).collect();
    let reference = ur5_core::control::Trajectory::new(times, poses).unwrap();
    let trace = Trace::following(reference, Method::ResolvedRate).unwrap();
    match trace.plan(&Robot::ur5()) {
        Err(e @ Error::ReferenceUnreachable { .. }) => {
            assert!(e.to_string().ends_with("at samples 3, 4"), "{e}");
            assert!(matches!(e, Error::ReferenceUnreachable { samples, .. } if samples == [3, 4]));
        }
        other => panic!("{other:?}"),
    }
    let single = ur5_core::control::Trajectory::new(vec![0.0], vec![down(0.3)]).unwrap();
    assert!(matches!(
        Trace::following(single, Method::ResolvedRate),
        Err(Error::Reference { line: None, .. })
    ));
}

/// The number in `reason` between `before` and `after`.
fn number_between(reason: &str, before: &str, after: &str) -> f64 {
    reason
        .split_once(before)
        .and_then(|(_, rest)| rest.split_once(after))
        .and_then(|(number, _)| number.parse().ok())
        .unwrap_or_else(|| panic!("a number after {before:?} in {reason}"))
}

#[test]
fn a_reference_too_fast_between_two_samples_names_the_first_of_them() {
    // Samples a second apart, the gripper turning 3 rad about its pen between samples 3 and 4:
    // the fastest joint at a little over 3 rad/s there, three times the speed limit.
    let yaw = [0.0, 0.0, 0.0, 3.0, 3.0, 3.0];
    let poses = yaw
        .iter()
        .map(|&y| ur5_core::task::gripper_down(0.3, -0.45, 0.2, y))
        .collect();
    let times = (0..yaw.len()).map(|k| k as f64).collect();
    let reference = ur5_core::control::Trajectory::new(times, poses).unwrap();
    let trace = Trace::following(reference, Method::ResolvedRate).unwrap();
    match trace.plan(&Robot::ur5()) {
        Err(Error::ReferenceUnreachable { samples, reason }) => {
            assert_eq!(samples, vec![3], "{reason}");
            let factor = number_between(&reason, "rad/s (", " times slower keeps it)");
            assert!((3.0..3.1).contains(&factor), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

/// References that `ik` would command past the jerk limit: moving at 15 mm/s from the first
/// tick (two samples 2 s and 3 cm apart), and at rest for 2 s, then moving from one tick to the
/// next (a kink at sample 3). Each is refused before any motion, naming its sample and the
/// first tick's joint and jerk; the oracle is the run itself, `IkFollower` on the same tool
/// reference from the same configuration, which aborts there for that joint and value.
/// Resolved-rate control, which follows behind within the limits, traces both.
#[test]
fn a_reference_past_the_motion_limits_for_ik_is_refused_before_any_motion() {
    use ur5_core::control::{AbortReason, Controller, IkFollower, MotionQuantity, Outcome};
    let robot = Robot::ur5();
    let cases = [
        (vec![0.0, 2.0], vec![0.3, 0.33], 1),
        (vec![0.0, 1.0, 2.0, 4.0], vec![0.3, 0.3, 0.3, 0.33], 3),
    ];
    for (times, xs, sample) in cases {
        let poses = xs
            .iter()
            .map(|&x| ur5_core::task::gripper_down(x, -0.4, 0.3, 0.0))
            .collect();
        let reference = ur5_core::control::Trajectory::new(times, poses).unwrap();
        let ik = Trace::following(reference.clone(), Method::Ik).unwrap();
        let rr = Trace::following(reference, Method::ResolvedRate).unwrap();
        let plan = rr.plan(&robot).expect("rr plans");
        let tool = plan.tool_reference.clone().expect("a reference");
        let mut run = IkFollower::follow(robot.clone(), &plan.configurations[1], tool, ik.settings)
            .expect("a follower");
        run.by_ref().count();
        let Some(Outcome::Aborted {
            reason:
                AbortReason::MotionLimit {
                    joint,
                    quantity: MotionQuantity::Jerk,
                    value,
                },
        }) = run.finish().map(|f| f.outcome)
        else {
            panic!("{:?}", run.finish());
        };
        let (samples, need) = refusal(
            &ik,
            &robot,
            "ik would command jerk ",
            &format!(" rad/s³ at joint {joint}, above the limit of 50 rad/s³"),
        );
        assert_eq!(samples, vec![sample]);
        assert!((need - value.abs()).abs() <= 1e-5 * need, "{need} {value}");
        let mut run = rr.run(&robot).expect("rr plans");
        run.by_ref().count();
        assert!(run.report().converged, "{:?}", run.report().stopped);
    }
}

/// A reference that ends moving: x = 0.3 + 0.01 t³ m over 1 s, sampled at every tick (its
/// jerk is far within the limits), 3 cm/s at its end. The run itself, `IkFollower` from the
/// planned configuration, follows it to its last tick; stopping there, as the next segment
/// starts at rest, needs max |q̇| / dt of acceleration at that tick's fastest joint. `ik`
/// refuses it before any motion naming its last sample and that need.
#[test]
fn a_reference_that_ends_moving_is_refused_for_ik() {
    use ur5_core::control::{Controller, IkFollower, Outcome};
    let robot = Robot::ur5();
    let ticks = 125;
    let ik_dt = ur5_core::control::Settings::precise(Method::Ik).dt;
    let times: Vec<f64> = (0..=ticks).map(|k| k as f64 * ik_dt).collect();
    let poses = times
        .iter()
        .map(|&t| ur5_core::task::gripper_down(0.3 + 0.01 * t.powi(3), -0.4, 0.3, 0.0))
        .collect();
    let reference = ur5_core::control::Trajectory::new(times, poses).unwrap();
    let ik = Trace::following(reference.clone(), Method::Ik).unwrap();
    let plan = Trace::following(reference, Method::ResolvedRate)
        .unwrap()
        .plan(&robot)
        .expect("rr plans");
    let tool = plan.tool_reference.clone().expect("a reference");
    let mut run = IkFollower::follow(robot.clone(), &plan.configurations[1], tool, ik.settings)
        .expect("a follower");
    let last = run.by_ref().last().expect("ticks");
    assert_eq!(run.finish().map(|f| f.outcome), Some(Outcome::Converged));
    let joint = last.qd.iamax();
    let stop = last.qd[joint].abs() / ik_dt;
    assert!(stop > ik.settings.safety.max_joint_acceleration, "{stop}");
    let (samples, need) = refusal(
        &ik,
        &robot,
        "ik would command acceleration ",
        &format!(
            " rad/s² at joint {}, above the limit of 5 rad/s²",
            joint + 1
        ),
    );
    assert_eq!(samples, vec![ticks]);
    assert!((need - stop).abs() <= 1e-5 * stop, "{need} {stop}");
}

/// The samples `trace`'s plan refuses as a reference on `robot`, and the number its reason
/// gives between `before` and `after`.
fn refusal(trace: &Trace, robot: &Robot, before: &str, after: &str) -> (Vec<usize>, f64) {
    match trace.plan(robot) {
        Err(Error::ReferenceUnreachable { samples, reason }) => {
            (samples, number_between(&reason, before, after))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_reference_longer_than_the_task_cap_is_refused_before_it_is_sampled() {
    let still = ur5_core::task::gripper_down(0.3, -0.45, 0.2, 0.0);
    let reference = ur5_core::control::Trajectory::new(vec![0.0, 1e300], vec![still, still]);
    let trace = Trace::following(reference.unwrap(), Method::ResolvedRate).unwrap();
    assert!(matches!(
        trace.plan(&Robot::ur5()),
        Err(Error::TooManySteps {
            segment: "outline",
            ..
        })
    ));
}
