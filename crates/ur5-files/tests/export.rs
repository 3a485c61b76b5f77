//! The URScript and CSV exports, read back: the program's joints and timing against the run's,
//! the resampled stream against the B-spline written out here, the limits on the stream's own
//! finite differences, and the refusals.

use ur5_core::control::Method;
use ur5_core::task::{MovePlace, TaskStep};
use ur5_core::{Joints, REAL_ARM_ACCELERATION, REAL_ARM_JERK, Robot, UrModel};
use ur5_files::export::{APPROACH_ACCELERATION, APPROACH_SPEED, ServoOptions, csv, urscript};
use ur5_files::{ExportError, Replay};

/// A finished move-and-place run with the real-arm limits on `robot`.
struct Run {
    robot: Robot,
    task: MovePlace,
    start: Joints,
    steps: Vec<TaskStep>,
    converged: bool,
}

impl Run {
    fn new(robot: Robot, method: Method, limited: bool) -> Self {
        let mut task = MovePlace::for_robot(&robot, method);
        let (acceleration, jerk) = if limited {
            (REAL_ARM_ACCELERATION, REAL_ARM_JERK)
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        task.settings.safety.max_joint_acceleration = acceleration;
        task.settings.safety.max_joint_jerk = jerk;
        let mut run = task.run(&robot).expect("plans");
        let steps: Vec<TaskStep> = run.by_ref().collect();
        let converged = run.summary().converged;
        let start = run.plan().home;
        Self {
            robot,
            task,
            start,
            steps,
            converged,
        }
    }

    fn replay(&self) -> Replay<'_> {
        Replay {
            robot: &self.robot,
            task: "move-place",
            method: self.task.method,
            settings: &self.task.settings,
            start: self.start,
            steps: &self.steps,
            converged: self.converged,
        }
    }
}

/// The numbers of a URScript list `[a, b, …]` that starts the text `s`.
fn list(s: &str) -> Joints {
    let inner = &s[s.find('[').expect("a list") + 1..s.find(']').expect("a list's end")];
    let values: Vec<f64> = inner
        .split(',')
        .map(|x| x.trim().parse().expect("a number"))
        .collect();
    Joints::from_column_slice(&values)
}

/// The value of `key=` in a call's text.
fn keyword(line: &str, key: &str) -> f64 {
    let from = line.find(&format!("{key}=")).expect("the keyword") + key.len() + 1;
    let rest = &line[from..];
    let end = rest.find([',', ')']).expect("the value's end");
    rest[..end].parse().expect("a number")
}

/// The program's movej joints and its servoj commands (joints and t), checking its frame.
fn parse(program: &str, options: &ServoOptions) -> (Joints, Vec<(Joints, f64)>) {
    let lines: Vec<&str> = program.lines().collect();
    let def = lines
        .iter()
        .position(|l| *l == "def ur5_replay():")
        .expect("the function");
    assert!(
        lines[..def].iter().all(|l| l.starts_with('#')),
        "a header of comments"
    );
    let movej = lines[def + 1].trim();
    assert!(movej.starts_with("movej("), "{movej}");
    assert_eq!(keyword(movej, "a"), APPROACH_ACCELERATION);
    assert_eq!(keyword(movej, "v"), APPROACH_SPEED);
    let n = lines.len();
    assert_eq!(&lines[n - 2..], ["end", "ur5_replay()"]);
    assert!(lines[n - 3].trim().starts_with("stopj("));
    let servo = lines[def + 2..n - 3]
        .iter()
        .map(|l| {
            let l = l.trim();
            assert!(l.starts_with("servoj("), "{l}");
            assert_eq!(keyword(l, "lookahead_time"), options.lookahead_time);
            assert_eq!(keyword(l, "gain"), options.gain);
            (list(l), keyword(l, "t"))
        })
        .collect();
    (list(movej), servo)
}

/// The largest |v|, |a|, |j| of `stream` at period h, from rest at `start` to rest at its end.
fn peaks(start: &Joints, stream: &[Joints], h: f64) -> [f64; 3] {
    let last = *stream.last().expect("commands");
    let all: Vec<Joints> = [*start; 3]
        .into_iter()
        .chain(stream.iter().copied())
        .chain([last; 3])
        .collect();
    let diff = |x: &[Joints]| -> Vec<Joints> { x.windows(2).map(|w| (w[1] - w[0]) / h).collect() };
    let v = diff(&all);
    let a = diff(&v);
    let j = diff(&a);
    let peak = |x: &[Joints]| x.iter().map(|q| q.amax()).fold(0.0, f64::max);
    [peak(&v), peak(&a), peak(&j)]
}

fn within(peak: [f64; 3], run: &Run) -> bool {
    let l = &run.task.settings.safety;
    let limits = [
        l.max_joint_speed,
        l.max_joint_acceleration,
        l.max_joint_jerk,
    ];
    (0..3).all(|i| peak[i] <= limits[i] * (1.0 + 1e-9))
}

/// On a CB3 arm the stream is the run itself: the same joints, bit for bit, one command per
/// tick at the run's dt, after a movej to the run's start.
#[test]
fn a_cb3_program_replays_the_run_exactly() {
    let run = Run::new(Robot::ur5(), Method::ResolvedRate, true);
    let options = ServoOptions::default();
    let program = urscript(&run.replay(), &options).expect("exported");
    for words in [
        "move-place",
        "rr",
        "ur5",
        "acceleration 5",
        "jerk 50",
        "0.1303",
    ] {
        assert!(
            program.lines().take(5).any(|l| l.contains(words)),
            "{words}"
        );
    }
    let (first, servo) = parse(&program, &options);
    assert_eq!(first, run.start);
    assert_eq!(servo.len(), run.steps.len());
    for (k, ((q, t), step)) in servo.iter().zip(&run.steps).enumerate() {
        assert_eq!(*q, step.step.q, "command {k}");
        assert_eq!(*t, 0.008);
        assert!((step.step.t - (k + 1) as f64 * 0.008).abs() < 1e-9);
    }
    let stream: Vec<Joints> = servo.iter().map(|s| s.0).collect();
    assert!(within(peaks(&run.start, &stream, 0.008), &run));
}

/// On an e-Series arm the stream is the cubic B-spline of the run's joints at 0.002 s: at the
/// run's tick m (τ = m·dt) it is (P_{m−2} + 4P_{m−1} + P_m)/6, within h²·A/6 of the run's
/// joints one tick later; it keeps the limits and ends exactly at the run's end.
#[test]
fn an_e_series_program_resamples_the_run_within_the_limits() {
    let run = Run::new(Robot::ur(UrModel::Ur5e), Method::Ik, true);
    let options = ServoOptions {
        lookahead_time: 0.05,
        gain: 500.0,
    };
    let program = urscript(&run.replay(), &options).expect("exported");
    let (first, servo) = parse(&program, &options);
    assert_eq!(first, run.start);
    assert!(servo.iter().all(|(_, t)| *t == 0.002));
    let n = run.steps.len();
    assert_eq!(servo.len(), 4 * (n + 2));
    // P₋₂ … P_{n+2}: the start three times, the run, its last joints twice.
    let last = run.steps[n - 1].step.q;
    let mut p = vec![run.start; 3];
    p.extend(run.steps.iter().map(|s| s.step.q));
    p.extend([last, last]);
    let bound = 0.008 * 0.008 * REAL_ARM_ACCELERATION / 6.0;
    for m in 1..=n + 1 {
        let q = servo[4 * m - 1].0;
        let spline = (p[m] + p[m + 1] * 4.0 + p[m + 2]) / 6.0;
        assert!((q - spline).amax() < 1e-12, "tick {m}");
        assert!((q - p[m + 1]).amax() <= bound * (1.0 + 1e-9), "tick {m}");
    }
    assert_eq!(servo[servo.len() - 1].0, last);
    let stream: Vec<Joints> = servo.iter().map(|s| s.0).collect();
    assert!(within(peaks(&run.start, &stream, 0.002), &run));
}

/// The CSV is the run's t, q, qd and qdd from the start at rest, bit for bit.
#[test]
fn the_csv_is_the_run() {
    let run = Run::new(Robot::ur5(), Method::DampedLeastSquares, true);
    let text = csv(&run.replay());
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    assert_eq!(header.len(), 19);
    assert_eq!(&header[..2], ["t", "q1"]);
    assert_eq!(header[7], "qd1");
    assert_eq!(header[18], "qdd6");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
        .collect();
    assert_eq!(rows.len(), run.steps.len() + 1);
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(Joints::from_column_slice(&rows[0][1..7]), run.start);
    assert!(rows[0][7..].iter().all(|x| *x == 0.0));
    for (row, step) in rows[1..].iter().zip(&run.steps) {
        let s = &step.step;
        assert_eq!(row[0], s.t);
        assert_eq!(Joints::from_column_slice(&row[1..7]), s.q);
        assert_eq!(Joints::from_column_slice(&row[7..13]), s.qd);
        assert_eq!(Joints::from_column_slice(&row[13..19]), s.qdd);
    }
}

/// No program for a run without acceleration and jerk limits, one that did not converge, or
/// servo options outside Universal Robots' ranges.
#[test]
fn unsafe_exports_are_refused() {
    let refused = |r: Result<String, ExportError>, words: &str| match r {
        Err(ExportError::Refused(reason)) => assert!(reason.contains(words), "{reason}"),
        other => panic!("{other:?}"),
    };
    let unlimited = Run::new(Robot::ur5(), Method::ResolvedRate, false);
    refused(
        urscript(&unlimited.replay(), &ServoOptions::default()),
        "no acceleration and jerk limits",
    );
    let run = Run::new(Robot::ur5(), Method::ResolvedRate, true);
    let mut replay = run.replay();
    replay.converged = false;
    refused(
        urscript(&replay, &ServoOptions::default()),
        "did not converge",
    );
    let replay = run.replay();
    for (options, words) in [
        (
            ServoOptions {
                lookahead_time: 0.02,
                gain: 300.0,
            },
            "lookahead_time",
        ),
        (
            ServoOptions {
                lookahead_time: 0.1,
                gain: 2500.0,
            },
            "gain",
        ),
        (
            ServoOptions {
                lookahead_time: f64::NAN,
                gain: 300.0,
            },
            "lookahead_time",
        ),
    ] {
        refused(urscript(&replay, &options), words);
    }
    // A limit the stream breaks: the run's jerk limit a quarter of what it ran with.
    let mut settings = run.task.settings;
    settings.safety.max_joint_jerk = REAL_ARM_JERK / 4.0;
    let replay = Replay {
        settings: &settings,
        ..run.replay()
    };
    refused(urscript(&replay, &ServoOptions::default()), "jerk");
}
