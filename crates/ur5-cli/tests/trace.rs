//! End-to-end tests of `ur5 trace`: run the binary on the built-in tree and on CSV files,
//! parse what it prints, check the files it writes and the bad inputs.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{Program, text};
use prost_reflect::{DescriptorPool, DynamicMessage, Value as ProtoValue};
use serde_json::Value;

/// `ur5 trace`.
const TRACE: Program = Program("trace");

/// Runs with `--json`, expects success, and parses stdout as one JSON object.
fn json(args: &[&str]) -> Value {
    let mut all = vec!["--json"];
    all.extend_from_slice(args);
    let o = TRACE.run(&all);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", text(&o.stderr));
    serde_json::from_str(&text(&o.stdout)).expect("stdout is one JSON value")
}

/// Writes `contents` to a scratch file and returns its path.
fn csv(name: &str, contents: &str) -> String {
    let path = TRACE.scratch().join(name);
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
    let o = TRACE.run(&[]);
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

/// A reference of one's own from a CSV file (a 3 cm circle in 8 s, 161 samples, from rest to
/// rest, the gripper down; half the lines in the teach pendant's form) is traced as the core
/// traces the same samples built here from their closed form.
#[test]
fn a_reference_from_a_csv_file_is_traced_as_the_core_traces_it() {
    use ur5_core::control::{Method, Trajectory};
    use ur5_core::nalgebra::{Matrix3, Rotation3, Vector3};
    use ur5_core::task::Trace;
    use ur5_core::{Pose, Robot};
    let n = 161;
    let (mut lines, mut times, mut poses) =
        (String::from("# t, x, y, z, rx, ry, rz\n"), vec![], vec![]);
    // Gripper down: Ry(π), the rotation vector (0, π, 0).
    let down = Rotation3::from_matrix_unchecked(Matrix3::new(
        -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0,
    ));
    for k in 0..n {
        let t = 8.0 * k as f64 / (n - 1) as f64;
        let u = t / 8.0;
        let angle = std::f64::consts::TAU * u * u * (3.0 - 2.0 * u);
        let p = Vector3::new(0.27 + 0.03 * angle.cos(), -0.4 + 0.03 * angle.sin(), 0.3);
        let pi = std::f64::consts::PI;
        lines += &if k % 2 == 0 {
            format!("{t:e}, p[{:e}, {:e}, {:e}, 0, {pi:e}, 0]\n", p.x, p.y, p.z)
        } else {
            format!("{t:e},{:e},{:e},{:e},0,{pi:e},0\n", p.x, p.y, p.z)
        };
        times.push(t);
        poses.push(Pose::from_parts(p.into(), down));
    }
    let path = csv("circle.csv", &lines);
    let reference = Trajectory::new(times, poses).expect("a trajectory");
    let trace = Trace::following(reference, Method::ResolvedRate).expect("a trace");
    let mut run = trace.run(&Robot::ur5()).expect("plans");
    run.by_ref().count();
    let core = run.report();
    let v = json(&["--reference", &path, "--method", "rr"]);
    assert_eq!(v["converged"], true);
    assert_eq!(v["points"], n);
    assert_eq!(v["steps"], core.steps);
    let deviation = v["max_deviation"].as_f64().expect("a number");
    assert!(
        (deviation - core.max_deviation).abs() < 1e-9,
        "{deviation} {}",
        core.max_deviation
    );
    assert!(deviation < 1e-4, "{deviation}");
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
        (
            vec![
                "--reference".into(),
                csv(
                    "back.csv",
                    "0,0.3,-0.4,0.3,0,3.1,0\n1,p[0.3,-0.4,0.3,0,3.1,0]\n1,0.3,-0.4,0.3,0,3.1,0\n",
                ),
            ],
            "line 3",
        ),
        (
            vec![
                "--reference".into(),
                csv("six.csv", "0,0.3,-0.4,0.3,0,3.1\n"),
            ],
            "a sample is t, x, y, z, rx, ry, rz",
        ),
        (
            vec![
                "--reference".into(),
                csv("single.csv", "0,0.3,-0.4,0.3,0,3.1,0\n"),
            ],
            "single.csv: reference: 1 sample, a reference to trace needs at least two",
        ),
        (
            vec![
                "--reference".into(),
                csv(
                    "far.csv",
                    "0,0.3,-0.4,0.3,0,3.1,0\n1,3,-0.4,0.3,0,3.1,0\n2,0.3,-0.4,0.3,0,3.1,0\n",
                ),
            ],
            "cannot trace the reference: out of reach at sample 2",
        ),
        (
            vec![
                "--reference".into(),
                csv(
                    "abrupt.csv",
                    "0,0.3,-0.4,0.3,0,3.1,0\n2,0.33,-0.4,0.3,0,3.1,0\n",
                ),
                "--method".into(),
                "ik".into(),
            ],
            "at its timing ik would command jerk",
        ),
        (
            vec![
                "--reference".into(),
                csv("both.csv", "0,0.3,-0.4,0.3,0,3.1,0\n"),
                "--path".into(),
                csv("both-path.csv", "0,0\n0.1,0\n"),
            ],
            "cannot be used with",
        ),
    ];
    for (args, needle) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = TRACE.run(&args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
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

/// Bad input in `dir`: exit 2, nothing on stdout, one line on stderr naming `names`.
fn refused(dir: &Path, args: &[&str], names: &str) {
    let o = TRACE.run_in(dir, args);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(o.stdout.is_empty(), "{args:?}: {}", text(&o.stdout));
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(names), "{args:?}: {err}");
}

/// The default log is trace-<method>.mcap, a valid MCAP file with the log's seven channels, whose
/// `/scene/path` updates, decoded with the schema embedded in the file, hold the traced path and
/// the desired outline as line strips.
#[test]
fn the_log_is_a_valid_mcap_with_the_outline() {
    let dir = tempfile::tempdir().expect("a directory");
    let o = TRACE.run_in(dir.path(), &["--method", "ik"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("log: trace-ik.mcap"),
        "{}",
        text(&o.stdout)
    );
    assert_eq!(listing(dir.path()), ["trace-ik.mcap"]);
    let bytes = std::fs::read(dir.path().join("trace-ik.mcap")).expect("the log exists");
    assert!(bytes.starts_with(mcap::MAGIC) && bytes.ends_with(mcap::MAGIC));
    let mut schemas = BTreeMap::new();
    let mut paths = 0;
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("a message");
        let schema = m.channel.schema.as_ref().expect("a schema");
        assert_eq!(schema.encoding, "protobuf");
        assert_eq!(m.channel.message_encoding, "protobuf");
        schemas.insert(m.channel.topic.clone(), schema.name.clone());
        if m.channel.topic == "/scene/path" {
            paths += 1;
            let descriptor = DescriptorPool::decode(schema.data.as_ref())
                .expect("a file descriptor set")
                .get_message_by_name(&schema.name)
                .expect("the schema's message");
            let update = DynamicMessage::decode(descriptor, m.data.as_ref()).expect("decodes");
            let list = |m: &DynamicMessage, field: &str| -> Vec<ProtoValue> {
                match m.get_field_by_name(field).as_deref() {
                    Some(ProtoValue::List(items)) => items.clone(),
                    other => panic!("{field}: {other:?}"),
                }
            };
            let entities = list(&update, "entities");
            let Some(ProtoValue::Message(entity)) = entities.first() else {
                panic!("an entity");
            };
            let lines = list(entity, "lines");
            assert_eq!(lines.len(), 2, "the traced path and the outline");
            for line in &lines {
                let ProtoValue::Message(line) = line else {
                    panic!("a line");
                };
                // LINE_STRIP
                assert_eq!(
                    line.get_field_by_name("type").as_deref(),
                    Some(&ProtoValue::EnumNumber(0))
                );
            }
            // The tree's 25 corners and the first again.
            let ProtoValue::Message(outline) = &lines[1] else {
                panic!("a line");
            };
            assert_eq!(list(outline, "points").len(), 26);
        }
    }
    let expected: BTreeMap<String, String> = [
        ("/tf", "foxglove.FrameTransforms"),
        ("/scene/arm", "foxglove.SceneUpdate"),
        ("/scene/path", "foxglove.SceneUpdate"),
        ("/targets", "foxglove.PosesInFrame"),
        ("/ur5/state", "state.State"),
        ("/joint_states", "foxglove.JointStates"),
        ("/events", "foxglove.Log"),
    ]
    .into_iter()
    .map(|(t, s)| (t.to_owned(), s.to_owned()))
    .collect();
    assert_eq!(schemas, expected);
    assert!(paths > 10, "{paths} path updates");
    // --out names it; --json prints only the JSON object.
    let o = TRACE.run_in(
        dir.path(),
        &["--method", "ik", "--json", "--out", "tree.mcap"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: Value = serde_json::from_str(&text(&o.stdout)).expect("one JSON value");
    assert_eq!(v["converged"], true);
    assert_eq!(listing(dir.path()), ["trace-ik.mcap", "tree.mcap"]);
}

/// A log in a missing directory, or an outline partly out of reach: exit 2 before any motion,
/// one line, and no file at all.
#[test]
fn bad_input_writes_no_file() {
    let dir = tempfile::tempdir().expect("a directory");
    refused(dir.path(), &["--out", "missing/run.mcap"], "--out");
    refused(
        dir.path(),
        &["--out", "/no/such/dir/run.mcap"],
        "/no/such/dir",
    );
    refused(dir.path(), &["--scale", "4"], "points");
    refused(
        dir.path(),
        &["--scale", "4", "--out", "far.mcap", "--plot", "far.png"],
        "points",
    );
    refused(dir.path(), &["--plot", "missing/out.png"], "--plot");
    assert!(listing(dir.path()).is_empty(), "{:?}", listing(dir.path()));
}

/// `--plot` writes a PNG of the figure's size beside the log.
#[test]
fn the_plot_is_a_png_of_the_expected_size() {
    let dir = tempfile::tempdir().expect("a directory");
    let o = TRACE.run_in(dir.path(), &["--method", "ik", "--plot", "tree.png"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("plot: tree.png"));
    assert_eq!(listing(dir.path()), ["trace-ik.mcap", "tree.png"]);
    let bytes = std::fs::read(dir.path().join("tree.png")).expect("the plot exists");
    let image = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .expect("the PNG decodes");
    assert_eq!((image.width(), image.height()), ur5_files::PLOT_SIZE);
}

/// A plot that cannot be written after the run (a full device): exit 2, one line naming it and
/// the system's cause, nothing on stdout, the log written. A directory is refused before the run.
#[cfg(target_os = "linux")]
#[test]
fn a_plot_that_cannot_be_written_exits_2() {
    let dir = tempfile::tempdir().expect("a directory");
    refused(
        dir.path(),
        &["--method", "ik", "--plot", "/dev/full"],
        "--plot /dev/full: cannot write the plot: No space left on device",
    );
    assert_eq!(listing(dir.path()), ["trace-ik.mcap"]);
    std::fs::create_dir(dir.path().join("out.png")).expect("a directory named out.png");
    refused(
        dir.path(),
        &["--method", "rr", "--plot", "out.png"],
        "--plot: out.png is a directory",
    );
    assert_eq!(listing(dir.path()), ["out.png", "trace-ik.mcap"]);
}
