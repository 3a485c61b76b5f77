//! End-to-end tests of `ur5 move-place`: run the binary, parse what it prints.

mod common;

use std::path::Path;

use common::{Program, stderr, stdout};
use serde_json::Value;
use ur5_core::task::SEGMENTS;

/// `ur5 move-place`.
const MOVE_PLACE: Program = Program("move-place");

const METHODS: [&str; 4] = ["ik", "rr", "tj", "dls"];

/// Runs with `--json`, expects exit code `code`, and parses stdout as exactly one JSON value.
fn json(args: &[&str], code: i32) -> (Value, String) {
    let mut all = vec!["--json"];
    all.extend_from_slice(args);
    let o = MOVE_PLACE.run(&all);
    assert_eq!(
        o.status.code(),
        Some(code),
        "{args:?}: stderr {}",
        stderr(&o)
    );
    let v = serde_json::from_str(&stdout(&o)).expect("stdout is one JSON value");
    (v, stderr(&o))
}

fn number(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is a number in {v}"))
}

/// d_SO(3) of a rotation error of `degrees`: 2√2·sin(θ/2).
fn d_so3_of(degrees: f64) -> f64 {
    2.0 * std::f64::consts::SQRT_2 * (degrees.to_radians() / 2.0).sin()
}

/// The common checks of a converged run; returns the (d_SO3, d_R3) errors at start and target.
fn converged(v: &Value, method: &str) -> [(f64, f64); 2] {
    assert_eq!(v["method"], method);
    assert_eq!(v["converged"], true, "{v}");
    let segments = v["segments"].as_array().expect("segments");
    assert_eq!(segments.len(), SEGMENTS.len());
    for (s, name) in segments.iter().zip(SEGMENTS) {
        assert_eq!(s["name"], name);
        assert_eq!(s["outcome"], "converged");
        assert!(s["steps"].as_u64().is_some_and(|n| n > 0), "{s}");
        assert!(number(s, "sim_time") > 0.0);
    }
    let steps: u64 = segments.iter().filter_map(|s| s["steps"].as_u64()).sum();
    assert_eq!(v["steps"].as_u64(), Some(steps));
    let sim_time: f64 = segments.iter().map(|s| number(s, "sim_time")).sum();
    assert!((number(v, "sim_time") - sim_time).abs() < 1e-9);
    assert!(number(v, "compute_time") >= 0.0);
    // Every step passed the safety check, whose singularity threshold is 0.003.
    assert!(number(v, "min_manipulability") >= 0.003);
    ["start", "target"].map(|goal| {
        let e = &v["errors"][goal];
        (number(e, "d_so3"), number(e, "d_r3"))
    })
}

#[test]
fn every_method_converges_on_the_default_task_with_the_precise_preset() {
    for method in METHODS {
        let (v, err) = json(&["--method", method], 0);
        assert!(err.is_empty(), "{method}: {err}");
        let errors = converged(&v, method);
        // The preset stops tool0 within 0.1 mm and 0.01° (tj: 1 mm and 0.1°); the gripper's
        // position error can be a little larger through the lever of the gripper offset.
        let (max_r3, max_so3) = match method {
            "tj" => (2e-3, 2.0 * d_so3_of(0.1)),
            _ => (2e-4, 2.0 * d_so3_of(0.01)),
        };
        for (d_so3, d_r3) in errors {
            assert!(d_r3 <= max_r3, "{method}: d_R3 {d_r3}");
            assert!(d_so3 <= max_so3, "{method}: d_SO3 {d_so3}");
        }
        let deviation = number(&v, "max_vertical_deviation");
        // Off the vertical line: 0.1 mm for ik, rr and dls, 1 mm for transpose-Jacobian.
        let max_deviation = if method == "tj" { 1e-3 } else { 1e-4 };
        assert!(
            deviation <= max_deviation,
            "{method}: deviation {deviation}"
        );
    }
}

#[test]
fn the_default_method_is_tj() {
    let (v, _) = json(&[], 0);
    assert_eq!(v["method"], "tj");
}

#[test]
fn the_course_preset_converges_within_the_course_tolerances() {
    // rr: 2 cm and 1°; tj: 5 cm and 5°.
    for (method, max_r3, max_so3) in [("rr", 0.02, d_so3_of(1.0)), ("tj", 0.05, d_so3_of(5.0))] {
        let (v, _) = json(&["--method", method, "--preset", "course"], 0);
        for (d_so3, d_r3) in converged(&v, method) {
            assert!(d_r3 <= max_r3, "{method}: d_R3 {d_r3}");
            assert!(d_so3 <= max_so3, "{method}: d_SO3 {d_so3}");
        }
    }
    assert!((d_so3_of(1.0) - 0.0247).abs() < 1e-4);
    assert!((d_so3_of(5.0) - 0.1233).abs() < 1e-4);
}

#[test]
fn goals_with_orientations_and_negative_numbers() {
    // Six numbers, negative ones written as they are; the 3-number form points down, the same
    // as roll 180°.
    let (down, _) = json(&["--method", "rr", "--start", "0.3,-0.45,0.05,180,0,0"], 0);
    let (default, _) = json(&["--method", "rr"], 0);
    assert_eq!(down["steps"], default["steps"]);
    let (v, _) = json(
        &[
            "--method",
            "dls",
            "--start",
            "0.3,-0.4,0.08,-180,0,20",
            "--target",
            "-0.3,-0.45,0.05,180,0,-30",
            "--approach-height",
            "0.12",
            "--gain",
            "2.5",
        ],
        0,
    );
    for (d_so3, d_r3) in converged(&v, "dls") {
        assert!(d_r3 <= 2e-4 && d_so3 <= 2.0 * d_so3_of(0.01));
    }
}

/// The overrides reach the controller: on fixed goals (`--free-motion direct`, where the gain
/// and the tolerances set how long convergence takes; along the joint paths the arm keeps to
/// the reference and the path's timing sets it) a looser tolerance or a higher gain and speed
/// limit take fewer ticks, and a longer period fewer ticks for the same motion.
#[test]
fn overrides_change_the_run() {
    let run = |extra: &[&str]| {
        let mut args = vec!["--method", "rr", "--free-motion", "direct"];
        args.extend_from_slice(extra);
        json(&args, 0).0["steps"].as_u64().unwrap_or(0)
    };
    let base = run(&[]);
    assert!(run(&["--pos-tol", "1e-2", "--rot-tol", "1"]) < base);
    assert!(run(&["--gain", "4", "--max-speed", "2"]) < base);
    assert!(run(&["--dt", "0.016"]) < base);
}

/// With the real-arm limits, ik, rr and dls still converge within the error tables' goals
/// (the vertical lines ramp from and to rest), and the header states the limits.
#[test]
fn motion_limits_keep_the_error_tables() {
    let limits = ["--max-accel", "5", "--max-jerk", "50"];
    for method in ["ik", "rr", "dls"] {
        let mut args = vec!["--method", method];
        args.extend(limits);
        let (v, _) = json(&args, 0);
        assert_eq!(v["converged"], true, "{method}: {v}");
        let goal = if method == "ik" { 1e-9 } else { 1e-4 };
        for end in ["start", "target"] {
            assert!(
                number(&v["errors"][end], "d_r3") <= goal,
                "{method} {end}: {v}"
            );
        }
        assert!(
            number(&v, "max_vertical_deviation") <= 1e-4,
            "{method}: {v}"
        );
    }
    let mut args = vec!["--method", "rr"];
    args.extend(limits);
    let o = MOVE_PLACE.run(&args);
    assert!(
        stdout(&o).contains("max joint acceleration 5 rad/s², jerk 50 rad/s³"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn human_output_lists_the_plan_segments_and_the_error_table() {
    let o = MOVE_PLACE.run(&["--method", "rr"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).is_empty(),
        "no progress when stderr is not a terminal"
    );
    let text = stdout(&o);
    for part in [
        "start:",
        "target:",
        "home (rad):",
        "gst_1",
        "gst_2",
        "d_SO(3)",
        "d_R3 (m)",
        "(start)",
        "(target)",
        "max vertical deviation",
        "min manipulability",
        "steps",
    ] {
        assert!(text.contains(part), "missing {part:?} in\n{text}");
    }
    for name in SEGMENTS {
        assert!(text.contains(name), "missing {name:?} in\n{text}");
    }
    assert_eq!(text.matches("converged").count(), SEGMENTS.len());
}

#[test]
fn quiet_prints_only_the_error_table() {
    let o = MOVE_PLACE.run(&["--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert_eq!(lines[0], "            d_SO(3)      d_R3 (m)");
    assert!(lines[1].starts_with("  gst_1     ") && lines[1].ends_with("(start)"));
    assert!(lines[2].starts_with("  gst_2     ") && lines[2].ends_with("(target)"));
    let values: Vec<f64> = lines[1]
        .split_whitespace()
        .skip(1)
        .take(2)
        .map(|x| x.parse().expect("a number"))
        .collect();
    assert!(values.len() == 2 && values.iter().all(|x| x.is_finite() && *x >= 0.0));
    assert!(stderr(&o).is_empty());
}

/// Bad input: exit 2, nothing on stdout, exactly one line on stderr containing `names`.
fn bad(args: &[&str], names: &str) {
    let o = MOVE_PLACE.run(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(o.stdout.is_empty(), "{args:?}: stdout {}", stdout(&o));
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.ends_with('\n'));
    assert!(
        err.contains(names),
        "{args:?}: {err:?} does not name {names:?}"
    );
}

#[test]
fn bad_input_exits_2_with_one_line() {
    bad(&["--start", "nan,0,0.05"], "--start");
    bad(&["--target", "-0.3,inf,0.05"], "--target");
    bad(&["--start", "0.3,-0.45"], "expected 3 or 6 numbers, got 2");
    bad(&["--target", "-0.3,-0.45,0.05,180,0"], "got 5");
    bad(&["--start", "0.3,x,0.05"], "not a number");
    bad(&["--start", "3,0,0.05"], "out of reach");
    bad(&["--start", "0.3,-0.45,-0.2"], "cannot plan");
    bad(&["--json", "--start", "0.3,-0.45,-0.2"], "cannot plan");
    bad(&["--method", "foo"], "--method");
    bad(&["--preset", "fast"], "--preset");
    bad(&["--gain", "-1"], "--gain");
    bad(&["--gain", "nan"], "--gain");
    bad(&["--dt", "0"], "--dt");
    bad(&["--pos-tol", "-1e-3"], "--pos-tol");
    bad(&["--rot-tol", "0"], "--rot-tol");
    bad(&["--max-speed", "-inf"], "--max-speed");
    bad(&["--max-accel", "0"], "--max-accel");
    bad(&["--max-jerk", "inf"], "--max-jerk");
    bad(&["--approach-height", "0"], "--approach-height");
    bad(&["--json", "--quiet"], "--quiet");
}

#[test]
fn an_abort_exits_1_naming_the_segment_and_still_reports() {
    // Diagonally across the base, heading straight for the next pose: the resolved-rate move
    // between the above-poses passes the shoulder singularity and stops before it.
    let task = [
        "--free-motion",
        "direct",
        "--method",
        "rr",
        "--start",
        "0.45,-0.2,0.05",
        "--target",
        "-0.45,0.2,0.05",
    ];
    let (v, err) = json(&task, 1);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(SEGMENTS[3]) && err.contains("aborted"),
        "{err}"
    );
    assert_eq!(v["converged"], false);
    let segments = v["segments"].as_array().expect("segments");
    assert_eq!(segments.len(), 4);
    let outcome = segments[3]["outcome"].as_str().unwrap_or_default();
    assert!(outcome.starts_with("aborted: "), "{outcome}");
    assert!(err.contains(outcome.trim_start_matches("aborted: ")));
    // The start was reached, the target never.
    assert!(number(&v["errors"]["start"], "d_r3") <= 2e-4);
    assert!(v["errors"]["target"].is_null());

    let o = MOVE_PLACE.run(&task);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), err);
    let text = stdout(&o);
    assert!(text.contains("gst_1") && text.contains("gst_2") && text.contains("not run"));
}

#[test]
fn running_out_of_steps_exits_1() {
    // At 0.001 rad/s the first move straight for the goal needs far more than the preset's
    // 20 000 steps (a moving reference would get its own ticks on top).
    let (v, err) = json(
        &[
            "--method",
            "rr",
            "--max-speed",
            "0.001",
            "--free-motion",
            "direct",
        ],
        1,
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(SEGMENTS[0]) && err.contains("step budget spent"),
        "{err}"
    );
    assert_eq!(v["converged"], false);
    assert_eq!(v["segments"][0]["outcome"], "step budget spent");
    assert_eq!(v["segments"].as_array().map(Vec::len), Some(1));
    assert!(v["errors"]["start"].is_null() && v["errors"]["target"].is_null());
    assert!(v["max_vertical_deviation"].is_null());
}

/// The run's log lands at `--out` (or move-place-<method>.mcap), whole: an MCAP file with its
/// magic at both ends; bad input and a bad path leave no file.
#[test]
fn the_log_is_written_whole_or_not_at_all() {
    let dir = MOVE_PLACE.scratch().join("log");
    std::fs::create_dir_all(&dir).expect("a directory");
    let o = MOVE_PLACE.run_in(&dir, &["--method", "ik"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let bytes = std::fs::read(dir.join("move-place-ik.mcap")).expect("the default log exists");
    assert!(bytes.starts_with(b"\x89MCAP0\r\n") && bytes.ends_with(b"\x89MCAP0\r\n"));
    assert!(stdout(&o).contains("move-place-ik.mcap"));
    let named = dir.join("run.mcap");
    let o = MOVE_PLACE.run_in(
        &dir,
        &["--method", "rr", "--out", named.to_str().expect("UTF-8")],
    );
    assert_eq!(o.status.code(), Some(0));
    assert!(named.is_file());
    // Bad input: exit 2 and no file.
    let refused = dir.join("refused.mcap");
    let o = MOVE_PLACE.run_in(
        &dir,
        &[
            "--start",
            "3,0,0.05",
            "--out",
            refused.to_str().expect("UTF-8"),
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(!refused.exists());
    let o = MOVE_PLACE.run_in(&dir, &["--out", "/no/such/dir/run.mcap"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("listing")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(leftovers.len(), 2, "{leftovers:?}");
}

/// The names of the files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("listing")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// `--plot` writes a PNG of the figure's size beside the log, and says so.
#[test]
fn the_plot_is_a_png_of_the_expected_size() {
    let dir = tempfile::tempdir().expect("a directory");
    let o = MOVE_PLACE.run_in(dir.path(), &["--method", "rr", "--plot", "out.png"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("plot: out.png"), "{}", stdout(&o));
    assert_eq!(listing(dir.path()), ["move-place-rr.mcap", "out.png"]);
    let bytes = std::fs::read(dir.path().join("out.png")).expect("the plot exists");
    // The PNG signature, then the IHDR chunk: length 13, type, width and height (big-endian).
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"));
    assert_eq!(&bytes[8..16], b"\x00\x00\x00\x0dIHDR");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    assert_eq!((be(16), be(20)), ur5_files::PLOT_SIZE);
    let image = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .expect("the PNG decodes");
    assert_eq!((image.width(), image.height()), ur5_files::PLOT_SIZE);
    let mcap = std::fs::read(dir.path().join("move-place-rr.mcap")).expect("the log exists");
    assert!(mcap.starts_with(b"\x89MCAP0\r\n") && mcap.ends_with(b"\x89MCAP0\r\n"));
}

/// A plot path in a directory that does not exist is bad input, refused before the run: exit 2,
/// one line naming it, and no file at all.
#[test]
fn a_plot_in_a_missing_directory_is_refused_before_the_run() {
    let dir = tempfile::tempdir().expect("a directory");
    let o = MOVE_PLACE.run_in(dir.path(), &["--plot", "missing/out.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "{}", stdout(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("--plot") && err.contains("missing/out.png"),
        "{err}"
    );
    assert!(listing(dir.path()).is_empty());
}

/// A plot that cannot be written after the run (here a full device): exit 2, one line naming it
/// and the system's cause, nothing on stdout, the log written and no partial file left.
#[cfg(target_os = "linux")]
#[test]
fn a_plot_that_cannot_be_written_leaves_no_file_and_the_log() {
    let dir = tempfile::tempdir().expect("a directory");
    let o = MOVE_PLACE.run_in(dir.path(), &["--method", "ik", "--plot", "/dev/full"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "{}", stdout(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: --plot /dev/full: cannot write the plot: ")
            && err.contains("No space left on device"),
        "{err}"
    );
    assert_eq!(listing(dir.path()), ["move-place-ik.mcap"]);
}

/// A plot path that is a directory is refused before the run, and the directory stays.
#[test]
fn a_plot_path_that_is_a_directory_is_refused_before_the_run() {
    let dir = tempfile::tempdir().expect("a directory");
    std::fs::create_dir(dir.path().join("out.png")).expect("a directory named out.png");
    let o = MOVE_PLACE.run_in(dir.path(), &["--method", "ik", "--plot", "out.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(stderr(&o), "error: --plot: out.png is a directory\n");
    assert_eq!(listing(dir.path()), ["out.png"]);
    assert!(dir.path().join("out.png").is_dir());
}

#[test]
fn help_explains_the_plot() {
    let o = MOVE_PLACE.run(&["--help"]);
    let text = stdout(&o);
    assert!(text.contains("--plot <FILE.png>"), "{text}");
    assert!(text.contains("errors against simulated time"), "{text}");
}

/// `--urscript` and `--csv`: written for a run within stated limits (the defaults), refused
/// (exit 2, one line, no file) without them (`none`) or with servo options out of range.
#[test]
fn the_run_exports_to_urscript_and_csv() {
    let dir = MOVE_PLACE.scratch().join("export");
    std::fs::create_dir_all(&dir).expect("a directory");
    let script = dir.join("rr.script");
    let csv = dir.join("rr.csv");
    let (s, c) = (
        script.to_str().expect("UTF-8"),
        csv.to_str().expect("UTF-8"),
    );
    let unlimited = ["--max-accel", "none", "--max-jerk", "none"];
    bad(
        &[&["--method", "rr", "--urscript", s], &unlimited[..]].concat(),
        "--max-accel",
    );
    bad(
        &[
            "--max-accel",
            "5",
            "--max-jerk",
            "50",
            "--urscript",
            s,
            "--lookahead",
            "0.5",
        ],
        "--lookahead",
    );
    bad(
        &[
            "--max-accel",
            "5",
            "--max-jerk",
            "50",
            "--urscript",
            s,
            "--servo-gain",
            "50",
        ],
        "--servo-gain",
    );
    bad(&["--out", s, "--csv", s], "the same file as --out");
    assert!(!script.exists() && !csv.exists());
    let limits = ["--max-accel", "5", "--max-jerk", "50"];
    let mut args = vec!["--method", "rr", "--urscript", s, "--csv", c];
    args.extend(limits);
    let (v, _) = json(&args, 0);
    let steps = v["steps"].as_u64().expect("steps") as usize;
    let program = std::fs::read_to_string(&script).expect("the program");
    assert!(program.starts_with("# ur5 move-place by rr"), "{program}");
    assert_eq!(program.matches("servoj(").count(), steps);
    let table = std::fs::read_to_string(&csv).expect("the table");
    assert_eq!(table.lines().count(), steps + 2);
}
