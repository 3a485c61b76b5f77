//! End-to-end tests of `ur5 trace`: run the binary on the built-in tree and on CSV files,
//! parse what it prints, and check the bad inputs.

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

use serde_json::Value;

/// A scratch directory of this test process for the CSV files.
fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ur5-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn ur5(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ur5"))
        .arg("trace")
        .args(args)
        .current_dir(scratch())
        .stdin(Stdio::null())
        .output()
        .expect("the ur5 binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("UTF-8")
}

/// Runs with `--json`, expects success, and parses stdout as one JSON object.
fn json(args: &[&str]) -> Value {
    let mut all = vec!["--json"];
    all.extend_from_slice(args);
    let o = ur5(&all);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", text(&o.stderr));
    serde_json::from_str(&text(&o.stdout)).expect("stdout is one JSON value")
}

/// Writes `contents` to a scratch file and returns its path.
fn csv(name: &str, contents: &str) -> String {
    let path = scratch().join(name);
    std::fs::write(&path, contents).expect("writes");
    path.to_string_lossy().into_owned()
}

#[test]
fn the_tree_is_traced_within_the_goals() {
    for (method, goal) in [("ik", 0.5e-3), ("rr", 0.5e-3), ("dls", 0.5e-3)] {
        let v = json(&["--method", method]);
        let keys: Vec<&str> = v
            .as_object()
            .expect("an object")
            .keys()
            .map(|k| k.as_str())
            .collect();
        let mut expected = [
            "converged",
            "max_deviation",
            "max_rot_error",
            "method",
            "points",
            "rms_deviation",
            "sim_time",
            "steps",
        ];
        expected.sort_unstable();
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, expected);
        assert_eq!(v["method"], method);
        assert_eq!(v["converged"], true);
        assert_eq!(v["points"], 25);
        let deviation = v["max_deviation"].as_f64().expect("a number");
        assert!(deviation <= goal, "{method}: {deviation}");
        assert!(v["rms_deviation"].as_f64().expect("a number") <= deviation);
    }
}

#[test]
fn the_human_report_names_the_segments_and_figures() {
    let o = ur5(&[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    for needle in [
        "trace tree: 25 points (closed)",
        "outline",
        "max deviation",
        "retreat -> home",
    ] {
        assert!(out.contains(needle), "{needle:?} in {out}");
    }
}

#[test]
fn a_csv_outline_is_traced() {
    // A 10 cm square in the xz plane, open and closed.
    let path = csv(
        "square.csv",
        "# a square\n0,0\n0.1,0\n0.1,0.1\n0,0.1 # last\n",
    );
    let open = json(&["--path", &path, "--method", "ik"]);
    let closed = json(&["--path", &path, "--method", "ik", "--closed"]);
    assert_eq!(open["points"], 4);
    assert!(
        closed["steps"].as_u64() > open["steps"].as_u64(),
        "{open} {closed}"
    );
    // 3D points in the base frame.
    let spatial = csv("line.csv", "0.1,-0.45,0.2\n0.2,-0.45,0.25\n");
    assert_eq!(json(&["--path", &spatial, "--method", "ik"])["points"], 2);
}

#[test]
fn bad_input_exits_2_with_one_line_and_no_output() {
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--path".into(), csv("bad.csv", "0,0\n0.1,x\n")],
            "line 2",
        ),
        (vec!["--path".into(), csv("empty.csv", "")], "no points"),
        (
            vec!["--path".into(), csv("nan.csv", "0,0\nnan,0.1\n")],
            "finite",
        ),
        (
            vec!["--path".into(), csv("one.csv", "0,0\n")],
            "at least two",
        ),
        (
            vec!["--path".into(), csv("mixed.csv", "0,0\n0,0,0\n")],
            "mixed",
        ),
        (
            vec!["--path".into(), "no-such-file.csv".into()],
            "cannot read",
        ),
        (vec!["--scale".into(), "4".into()], "points"),
        (vec!["--speed".into(), "-1".into()], "--speed"),
        (vec!["--origin".into(), "0,1".into()], "--origin"),
        (vec!["--plane".into(), "zz".into()], "zz"),
    ];
    for (args, needle) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = ur5(&args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
