//! The robustness sweep: the pairs it draws, the infeasible-pair rule, determinism across
//! thread counts, and the summary figures.

use ur5_core::Robot;
use ur5_core::control::Method;
use ur5_core::sweep::{HEIGHT, MIN_SEPARATION, Pair, Quantiles, RADIUS, Sweep, TaskEnd, pair};
use ur5_core::task::{HomeRule, gripper_down};

#[test]
fn pairs_lie_in_the_sampled_region_pointing_down() {
    for i in 0..2000 {
        let p = pair(7, i, 1.0);
        for g in [p.start, p.target] {
            let r = g.translation.vector.xy().norm();
            let z = g.translation.vector.z;
            assert!((RADIUS.0..=RADIUS.1).contains(&r), "pair {i}: r = {r}");
            assert!((HEIGHT.0..=HEIGHT.1).contains(&z), "pair {i}: z = {z}");
            // The gripper's z axis points down.
            let axis = g.rotation * ur5_core::nalgebra::Vector3::z();
            assert!((axis.z + 1.0).abs() < 1e-12, "pair {i}: {axis:?}");
        }
        let apart = (p.start.translation.vector - p.target.translation.vector).norm();
        assert!(apart >= MIN_SEPARATION, "pair {i}: {apart}");
    }
    // The same seed and index give the same pair; another seed another one.
    assert_eq!(pair(7, 3, 1.0), pair(7, 3, 1.0));
    assert_ne!(pair(7, 3, 1.0), pair(8, 3, 1.0));
    assert_ne!(pair(7, 3, 1.0), pair(7, 4, 1.0));
}

#[test]
fn an_unreachable_pair_is_infeasible_for_every_method() {
    let robot = Robot::ur5();
    let sweep = Sweep::default();
    let far = Pair {
        start: gripper_down(1.5, 0.0, 0.1, 0.0),
        target: gripper_down(0.3, -0.45, 0.05, 0.0),
    };
    assert!(sweep.run_tasks(&robot, 0, &far).is_none());
    let below = Pair {
        start: gripper_down(0.3, 0.45, -0.05, 0.0),
        target: gripper_down(0.3, -0.45, 0.05, 0.0),
    };
    assert!(sweep.run_tasks(&robot, 0, &below).is_none());
    let fine = Pair {
        start: gripper_down(0.3, 0.45, 0.05, 0.0),
        target: gripper_down(0.3, -0.45, 0.05, 0.0),
    };
    let tasks = sweep.run_tasks(&robot, 0, &fine).expect("feasible");
    assert_eq!(tasks.len(), sweep.methods.len());
    assert!(
        tasks.iter().all(|t| t.end == TaskEnd::Converged),
        "{tasks:?}"
    );
}

/// The results with one thread and with several are the same, all but the compute times.
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let robot = Robot::ur5();
    let sweep = Sweep {
        n: 16,
        seed: 3,
        home: HomeRule::Average,
        ..Sweep::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        let mut result = pool.install(|| sweep.run(&robot, &|_| {})).expect("runs");
        for t in result.pairs.iter_mut().flatten().flatten() {
            t.compute_time = 0.0;
        }
        result
    };
    assert_eq!(run(1), run(3));
}

/// A sweep stopped from its progress callback skips the pairs not yet begun and says how many
/// were done.
#[test]
fn a_stopped_sweep_says_how_far_it_got() {
    let robot = Robot::ur5();
    let sweep = Sweep {
        n: 1000,
        methods: vec![Method::Ik],
        ..Sweep::default()
    };
    let stop = std::sync::atomic::AtomicBool::new(false);
    let result = sweep.run_until(
        &robot,
        &|done| {
            if done >= 5 {
                stop.store(true, std::sync::atomic::Ordering::Relaxed);
            }
        },
        &stop,
    );
    match result {
        Err(ur5_core::Error::Stopped { done, total, unit }) => {
            // Each thread finishes the pair it is on when the flag is set.
            assert!(
                (5..=5 + rayon::current_num_threads()).contains(&done),
                "{done}"
            );
            assert_eq!((total, unit), (1000, "pairs"));
        }
        other => panic!("not stopped: {other:?}"),
    }
}

#[test]
fn the_summary_counts_every_task() {
    let robot = Robot::ur5();
    let sweep = Sweep {
        n: 24,
        methods: vec![Method::Ik, Method::ResolvedRate],
        ..Sweep::default()
    };
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let result = sweep
        .run(&robot, &|_| {
            calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })
        .expect("runs");
    assert_eq!(calls.into_inner(), 24);
    assert_eq!(result.pairs.len(), 24);
    let summaries = result.summaries();
    assert_eq!(summaries.len(), 2);
    for m in &summaries {
        assert_eq!(m.tasks, result.feasible());
        let failures: usize = m.aborts.values().sum();
        assert_eq!(m.successes + failures, m.tasks, "{m:?}");
        assert!((m.success_rate - m.successes as f64 / m.tasks as f64).abs() < 1e-15);
        let d = m.d_r3.expect("some successes");
        assert!(d.median <= d.p95 && d.p95 <= d.max && d.max.is_finite());
        // Every failure is explained by a named reason.
        assert!(m.aborts.keys().all(|k| !k.is_empty()));
    }
    assert!(
        Sweep {
            n: 0,
            ..Sweep::default()
        }
        .run(&robot, &|_| {})
        .is_err()
    );
    assert!(
        Sweep {
            methods: vec![],
            ..Sweep::default()
        }
        .run(&robot, &|_| {})
        .is_err()
    );
}

#[test]
fn quantiles_by_nearest_rank() {
    assert_eq!(Quantiles::of(vec![]), None);
    let q = Quantiles::of((1..=100).rev().map(f64::from).collect()).expect("values");
    assert_eq!((q.median, q.p95, q.max), (50.0, 95.0, 100.0));
    let one = Quantiles::of(vec![2.5]).expect("a value");
    assert_eq!((one.median, one.p95, one.max), (2.5, 2.5, 2.5));
}

/// The pairs of the first 200 whose vertical lines pass nearest the elbow's singularity (61, 91
/// and 150: σ_min 0.037–0.047 on the lines, inside damped least squares' band): resolved rate
/// and damped least squares keep them within 0.1 mm of the vertical (dls 9.6 mm while it damped
/// the line's motion too; both 0.12–0.47 mm while the lines ran at full speed past the joint
/// limits there), with and without the real-arm limits, and reach both goals within their
/// tolerance.
#[test]
fn rr_and_dls_keep_their_lines_near_the_elbow_singularity() {
    use ur5_core::task::MovePlace;
    let robot = Robot::ur5();
    for limits in [false, true] {
        let mut sweep = Sweep::default();
        if !limits {
            sweep.max_joint_acceleration = f64::INFINITY;
            sweep.max_joint_jerk = f64::INFINITY;
        }
        let methods = [Method::ResolvedRate, Method::DampedLeastSquares];
        for (index, method) in [61, 91, 150]
            .into_iter()
            .flat_map(|i| methods.map(|m| (i, m)))
        {
            let p = pair(sweep.seed, index, 1.0);
            let task = MovePlace {
                start: p.start,
                target: p.target,
                settings: sweep.settings(method),
                home: sweep.home,
                free_motion: sweep.free_motion,
                ..MovePlace::new(method)
            };
            let mut run = task.run(&robot).expect("plans");
            run.by_ref().for_each(drop);
            let summary = run.summary();
            assert!(summary.converged, "pair {index}: {:?}", summary.stopped);
            let vertical = summary.max_vertical_deviation.expect("lines");
            assert!(
                vertical <= 1e-4,
                "pair {index} by {method} (limits {limits}): {vertical}"
            );
            for end in [summary.errors.start, summary.errors.target] {
                assert!(end.expect("reached").d_r3 <= 1e-4, "pair {index}");
            }
        }
    }
}

/// A line that is slowed near the elbow singularity (pair 61's target lines) counts at its
/// slowed speed in the task's estimate of its ticks: a cap a tenth below what the run takes is
/// refused before any motion, naming the slowed speed, instead of stopping the run on the way.
#[test]
fn a_slowed_line_counts_at_its_speed_before_the_run() {
    use ur5_core::Error;
    use ur5_core::task::MovePlace;
    let robot = Robot::ur5();
    let sweep = Sweep::default();
    let p = pair(sweep.seed, 61, 1.0);
    for method in [Method::Ik, Method::ResolvedRate] {
        let task = |cap: Option<usize>| {
            let mut settings = sweep.settings(method);
            settings.max_task_steps = cap.unwrap_or(settings.max_task_steps);
            MovePlace {
                start: p.start,
                target: p.target,
                settings,
                home: sweep.home,
                free_motion: sweep.free_motion,
                ..MovePlace::new(method)
            }
        };
        let mut run = task(None).run(&robot).expect("plans");
        let steps = run.by_ref().count();
        assert!(run.summary().converged, "{method}");
        match task(Some(steps * 9 / 10)).run(&robot) {
            Err(e @ Error::TooManySteps { .. }) => {
                assert!(e.to_string().contains("slowed to"), "{method}: {e}");
            }
            Err(e) => panic!("{method}: {e}"),
            Ok(_) => panic!("{method}: planned with a cap below its {steps} steps"),
        }
    }
}
