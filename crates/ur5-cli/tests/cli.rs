//! End-to-end tests of the `ur5` binary: run it, parse what it prints, compare with the core.

mod common;

use std::process::{Command, Stdio};

use common::{Program, stderr, stdout};
use serde_json::Value;
use ur5_core::nalgebra::{Matrix4, Rotation3, Translation3};
use ur5_core::{Joints, Pose, Robot, frames, wrap_angle};

/// The `ur5` binary, the subcommand in the arguments.
const UR5: Program = Program("");

/// A generic, non-singular configuration.
const Q: [f64; 6] = [0.1, -1.2, 1.4, -1.8, -1.4, 0.3];

/// Runs, expects exit code `code`, and parses stdout as exactly one JSON value.
fn json(args: &[&str], code: i32) -> Value {
    let o = UR5.run(args);
    assert_eq!(
        o.status.code(),
        Some(code),
        "{args:?}: stderr {}",
        stderr(&o)
    );
    serde_json::from_str(&stdout(&o)).expect("stdout is one JSON value")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn matrix(v: &Value) -> Matrix4<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(numbers).collect();
    assert_eq!(rows.len(), 4);
    assert!(rows.iter().all(|r| r.len() == 4));
    Matrix4::from_fn(|r, c| rows[r][c])
}

fn joints(v: &Value) -> Joints {
    let q = numbers(v);
    assert_eq!(q.len(), 6);
    Joints::from_column_slice(&q)
}

fn max_diff(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).amax()
}

fn strings(q: &[f64]) -> Vec<String> {
    q.iter().map(|x| x.to_string()).collect()
}

/// The 16 entries of a pose, row by row, as the value of `--pose`.
fn pose_arg(m: &Matrix4<f64>) -> String {
    let mut entries = Vec::new();
    for r in 0..4 {
        for c in 0..4 {
            entries.push(m[(r, c)].to_string());
        }
    }
    entries.join(",")
}

/// Whether the wrapped `q` is among the solutions.
fn contains(solutions: &[Value], q: &Joints) -> bool {
    let wrapped = q.map(wrap_angle);
    solutions
        .iter()
        .any(|s| (0..6).all(|i| wrap_angle(joints(&s["q"])[i] - wrapped[i]).abs() < 1e-9))
}

#[test]
fn fk_json_matches_the_core() {
    let args = strings(&Q);
    let mut argv = vec!["fk", "--json"];
    argv.extend(args.iter().map(String::as_str));
    let v = json(&argv, 0);
    let robot = Robot::ur5();
    let q = Joints::from_column_slice(&Q);
    assert_eq!(v["frame"], "tool0");
    assert_eq!(numbers(&v["q"]), Q.to_vec());
    assert!(max_diff(&matrix(&v["pose"]), &robot.fk(&q).to_homogeneous()) < 1e-12);
    for (key, expected) in [
        ("body_jacobian", robot.body_jacobian(&q)),
        ("space_jacobian", robot.space_jacobian(&q)),
    ] {
        let rows: Vec<Vec<f64>> = v[key]
            .as_array()
            .expect("rows")
            .iter()
            .map(numbers)
            .collect();
        assert_eq!(rows.len(), 6);
        for (r, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), 6);
            for (c, x) in row.iter().enumerate() {
                assert!((x - expected[(r, c)]).abs() < 1e-12, "{key} ({r}, {c})");
            }
        }
    }
    let m = robot.manipulability(&q);
    let mv = &v["manipulability"];
    for (key, expected) in [
        ("sigma_min", m.sigma_min),
        ("inverse_condition", m.inverse_condition),
        ("det", m.det),
    ] {
        let x = mv[key].as_f64().expect("a number");
        assert!((x - expected).abs() < 1e-12, "{key}: {x} vs {expected}");
    }
    assert_eq!(
        v.as_object().map(|o| o.len()),
        Some(7),
        "exactly the documented keys"
    );
}

#[test]
fn gripper_frame_is_tool0_times_the_offset() {
    let args = strings(&Q);
    let run = |frame: &str| {
        let mut argv = vec!["fk", "--json", "--frame", frame];
        argv.extend(args.iter().map(String::as_str));
        json(&argv, 0)
    };
    let (tool0, gripper) = (run("tool0"), run("gripper"));
    assert_eq!(gripper["frame"], "gripper");
    let (g_tool0, g_gripper) = (matrix(&tool0["pose"]), matrix(&gripper["pose"]));
    let offset = frames::gripper_in_tool0().to_homogeneous();
    assert!(max_diff(&g_gripper, &(g_tool0 * offset)) < 1e-12);
    let relative = g_tool0
        .try_inverse()
        .expect("a rigid transform is invertible")
        * g_gripper;
    assert!(max_diff(&relative, &offset) < 1e-12);
    assert!(max_diff(&g_gripper, &g_tool0) > 0.1, "the frames differ");
    // The Jacobians are tool0's whatever the frame.
    assert_eq!(tool0["body_jacobian"], gripper["body_jacobian"]);
    assert_eq!(tool0["space_jacobian"], gripper["space_jacobian"]);
}

/// Checks an `ik` answer: labelled solutions whose fk reproduces `goal` (in `frame`).
fn check_solutions(v: &Value, goal: &Matrix4<f64>, frame: &str) -> Vec<Value> {
    assert_eq!(v["frame"], frame);
    assert!(v.get("unreachable").is_none());
    let solutions = v["solutions"].as_array().expect("solutions").clone();
    assert!(!solutions.is_empty());
    let robot = Robot::ur5();
    for s in &solutions {
        assert!(["left", "right"].contains(&s["shoulder"].as_str().expect("shoulder")));
        assert!(["up", "down"].contains(&s["elbow"].as_str().expect("elbow")));
        assert!(["up", "down"].contains(&s["wrist"].as_str().expect("wrist")));
        let tool0 = robot.fk(&joints(&s["q"]));
        let pose = if frame == "gripper" {
            frames::gripper_pose(&tool0)
        } else {
            tool0
        };
        assert!(
            max_diff(&pose.to_homogeneous(), goal) <= 1e-9,
            "solution {s} misses the goal"
        );
    }
    solutions
}

#[test]
fn ik_json_solutions_reproduce_the_pose_and_contain_q() {
    let q = Joints::from_column_slice(&Q);
    let goal = Robot::ur5().fk(&q).to_homogeneous();
    let v = json(&["ik", "--json", "--pose", &pose_arg(&goal)], 0);
    let solutions = check_solutions(&v, &goal, "tool0");
    assert_eq!(solutions.len(), 8);
    assert!(contains(&solutions, &q));
    // Eight distinct branches.
    let mut labels: Vec<String> = solutions
        .iter()
        .map(|s| format!("{}{}{}", s["shoulder"], s["elbow"], s["wrist"]))
        .collect();
    labels.sort();
    labels.dedup();
    assert_eq!(labels.len(), 8);
}

#[test]
fn fk_to_ik_round_trip_in_both_frames() {
    // Joints outside [−π, π] come back wrapped.
    let q = [2.0, -1.0, -2.2, 4.0, 1.1, -3.5];
    let args = strings(&q);
    for frame in ["tool0", "gripper"] {
        let mut argv = vec!["fk", "--json", "--frame", frame];
        argv.extend(args.iter().map(String::as_str));
        let fk = json(&argv, 0);
        let goal = matrix(&fk["pose"]);
        let v = json(
            &["ik", "--frame", frame, "--json", "--pose", &pose_arg(&goal)],
            0,
        );
        let solutions = check_solutions(&v, &goal, frame);
        assert!(
            contains(&solutions, &Joints::from_column_slice(&q)),
            "{frame}: q not among {solutions:?}"
        );
    }
}

#[test]
fn xyz_rpy_goal_with_negative_numbers() {
    let v = json(
        &[
            "ik",
            "--xyz",
            "-0.3,0.2,-0.1",
            "--rpy",
            "-170,10.5,-90",
            "--json",
            "--q6",
            "-0.5",
        ],
        0,
    );
    let goal = Pose::from_parts(
        Translation3::new(-0.3, 0.2, -0.1),
        Rotation3::from_euler_angles(
            (-170f64).to_radians(),
            10.5f64.to_radians(),
            (-90f64).to_radians(),
        ),
    );
    check_solutions(&v, &goal.to_homogeneous(), "tool0");
    let v = json(
        &[
            "ik",
            "--frame",
            "gripper",
            "--json",
            "--xyz",
            "-0.3,0.2,0.1",
            "--rpy",
            "180,0,-90",
        ],
        0,
    );
    let goal = Pose::from_parts(
        Translation3::new(-0.3, 0.2, 0.1),
        Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, -std::f64::consts::FRAC_PI_2),
    );
    check_solutions(&v, &goal.to_homogeneous(), "gripper");
}

#[test]
fn wrist_singularity_takes_the_preferred_q6() {
    // Tool pointing straight along the wrist axis: q5 = 0 on every branch that exists.
    let q = Joints::new(0.3, -1.0, 1.2, -0.4, 0.0, 0.7);
    let goal = Robot::ur5().fk(&q).to_homogeneous();
    let v = json(
        &["ik", "--json", "--q6", "0.7", "--pose", &pose_arg(&goal)],
        0,
    );
    let solutions = check_solutions(&v, &goal, "tool0");
    assert!(contains(&solutions, &q));
}

#[test]
fn negative_positional_joints_and_flags_after_them() {
    let o = UR5.run(&["fk", "-0.5", "-1.2", "1.4", "-1.8", "-1.57", "-3e-1"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = UR5.run(&["fk", "-.5", "-1.2", "1.4", "-1.8", "-1.57", "-3e-1"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("position"), "{text}");
    assert!(text.contains("manipulability"), "{text}");
    let v = json(
        &[
            "fk", "-0.5", "-1.2", "1.4", "-1.8", "-1.57", "-3e-1", "--json", "--frame", "gripper",
        ],
        0,
    );
    assert_eq!(numbers(&v["q"]), vec![-0.5, -1.2, 1.4, -1.8, -1.57, -0.3]);
    assert_eq!(v["frame"], "gripper");
}

#[test]
fn human_ik_output_lists_labelled_solutions() {
    let o = UR5.run(&["ik", "--xyz", "-0.3,0.2,0.1", "--rpy", "180,0,-90"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.starts_with("8 solutions"), "{text}");
    assert_eq!(text.matches("shoulder").count(), 8, "{text}");
}

#[test]
fn unreachable_pose_exits_1_with_the_reason() {
    let o = UR5.run(&["ik", "--xyz", "3,0,0", "--rpy", "0,0,0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).starts_with("no solution: "), "{}", stdout(&o));
    assert!(stderr(&o).is_empty());
    let v = json(&["ik", "--json", "--xyz", "3,0,0", "--rpy", "0,0,0"], 1);
    assert_eq!(v["solutions"], Value::Array(Vec::new()));
    assert!(!v["unreachable"].as_str().expect("a reason").is_empty());
    // Too close to the base axis is another reason.
    let v = json(
        &["ik", "--json", "--xyz", "0.05,0,0.5", "--rpy", "0,0,0"],
        1,
    );
    assert!(
        v["unreachable"]
            .as_str()
            .expect("a reason")
            .contains("base axis")
    );
}

/// Bad input: exit 2, nothing on stdout, exactly one line on stderr containing `names`.
fn bad(args: &[&str], names: &str) {
    let o = UR5.run(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        o.stdout.is_empty(),
        "{args:?} wrote to stdout: {}",
        stdout(&o)
    );
    assert!(
        err.ends_with('\n') && err.lines().count() == 1,
        "{args:?}: not one line: {err:?}"
    );
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(
        err.contains(names),
        "{args:?}: {err:?} does not name {names:?}"
    );
}

const IDENTITY: &str = "1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1";

#[test]
fn bad_fk_input_exits_2_with_one_line() {
    bad(&["fk", "0", "0", "nan", "0", "0", "0"], "joint 3");
    bad(&["fk", "0", "0", "0", "inf", "0", "0"], "joint 4");
    bad(&["fk", "0", "0", "0", "0", "0", "1e999"], "joint 6");
    bad(&["fk", "0", "0", "0", "-inf", "0", "0"], "joint 4 is -inf");
    bad(&["fk", "0", "0", "abc", "0", "0", "0"], "Q3");
    bad(&["fk", "0", "0", "0", "0", "0"], "but 5 were provided");
    bad(&["fk", "0", "0", "0", "0", "0", "0", "0"], "");
    bad(&["fk"], "Q1");
    bad(
        &["fk", "--frame", "flange", "0", "0", "0", "0", "0", "0"],
        "flange",
    );
    bad(&["fk", "--bogus", "0", "0", "0", "0", "0", "0"], "--bogus");
    bad(&["fk", "0", "0", "0", "0", "0", "0", "--jsn"], "--json");
}

#[test]
fn bad_ik_input_exits_2_with_one_line() {
    let ok_xyz = ["--xyz", "0.4,0.1,0.3"];
    bad(
        &["ik", "--xyz", "0.4,0.1", "--rpy", "0,0,0"],
        "--xyz: expected 3 numbers, got 2",
    );
    bad(
        &["ik", ok_xyz[0], ok_xyz[1], "--rpy", "0,0,0,0"],
        "--rpy: expected 3 numbers, got 4",
    );
    bad(
        &["ik", "--xyz", "0.4,x,0.3", "--rpy", "0,0,0"],
        "--xyz: number 2",
    );
    bad(
        &["ik", "--xyz", "0.4,nan,0.3", "--rpy", "0,0,0"],
        "--xyz: number 2 is NaN",
    );
    bad(
        &["ik", ok_xyz[0], ok_xyz[1], "--rpy", "0,0,-inf"],
        "--rpy: number 3",
    );
    bad(&["ik", ok_xyz[0], ok_xyz[1]], "--rpy");
    bad(&["ik", "--rpy", "0,0,0"], "--xyz");
    bad(&["ik"], "--pose");
    bad(
        &["ik", "--pose", "1,0,0,0"],
        "--pose: expected 16 numbers, got 4",
    );
    bad(
        &["ik", "--pose", "1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,x"],
        "--pose: number 16",
    );
    bad(
        &["ik", "--pose", "1,0,0,nan,0,1,0,0,0,0,1,0,0,0,0,1"],
        "--pose: entry (0, 3)",
    );
    bad(
        &["ik", "--pose", "2,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1"],
        "--pose: rotation",
    );
    bad(
        &["ik", "--pose", "-1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1"],
        "--pose: rotation",
    );
    bad(
        &["ik", "--pose", "1,0,0,0,0,1,0,0,0,0,1,0,0,0.5,0,1"],
        "--pose: last row",
    );
    bad(
        &["ik", "--pose", IDENTITY, "--xyz", "0,0,0"],
        "cannot be used with",
    );
    bad(&["ik", "--pose", IDENTITY, "--q6", "nan"], "--q6");
    bad(&["ik", "--pose", IDENTITY, "--frame", "flange"], "flange");
    bad(&["ik", "--pose", IDENTITY, "--bogus"], "--bogus");
}

#[test]
fn bad_top_level_input_exits_2_with_one_line() {
    bad(&[], "subcommand");
    bad(&["frobnicate"], "frobnicate");
    bad(&["--bogus"], "--bogus");
}

#[test]
fn help_and_version_exit_0() {
    let o = UR5.run(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
    let text = stdout(&o);
    for word in [
        "fk",
        "ik",
        "Forward kinematics",
        "Inverse kinematics",
        "Exit codes",
        "bad input",
    ] {
        assert!(text.contains(word), "--help lacks {word:?}: {text}");
    }
    // The help states the gripper offset; it must follow the core's constant.
    assert!(text.contains(&frames::GRIPPER_LENGTH.to_string()), "{text}");
    for sub in ["fk", "ik"] {
        let o = UR5.run(&[sub, "--help"]);
        assert_eq!(o.status.code(), Some(0));
        assert!(stdout(&o).contains("--frame"));
        assert!(stdout(&o).contains("--json"));
    }
    assert!(stdout(&UR5.run(&["ik", "--help"])).contains("--q6"));
    assert!(stdout(&UR5.run(&["fk", "--help"])).contains("tool0"));
    let o = UR5.run(&["--version"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).starts_with("ur5 "));
}

#[test]
fn closed_stdout_is_a_clean_stop() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ur5"))
        .args(["ik", "--xyz", "-0.3,0.2,0.1", "--rpy", "180,0,-90"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the ur5 binary runs");
    // Close the reading end, most likely before the child writes.
    drop(child.stdout.take());
    let o = child.wait_with_output().expect("the child finishes");
    assert_eq!(o.status.code(), Some(0));
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
}

#[cfg(target_os = "linux")]
#[test]
fn failed_write_exits_3() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return;
    };
    let o = Command::new(env!("CARGO_BIN_EXE_ur5"))
        .args(["fk", "0", "0", "0", "0", "0", "0"])
        .stdout(full)
        .output()
        .expect("the ur5 binary runs");
    assert_eq!(o.status.code(), Some(3));
    assert_eq!(stderr(&o).lines().count(), 1);
}

/// `ur5 robots --json` lists every model with the core's table, limits and speeds; `--robot`
/// makes fk and ik answer for that model.
#[test]
fn robots_are_listed_and_chosen() {
    use ur5_core::{Choice, UrModel};
    let v = json(&["robots", "--json"], 0);
    let models = v.as_array().expect("an array");
    assert_eq!(models.len(), UrModel::ALL.len());
    for (m, &model) in models.iter().zip(UrModel::ALL) {
        let robot = Robot::ur(model);
        let g = model.geometry();
        assert_eq!(m["name"], model.name());
        let dh: Vec<f64> = ["d1", "a2", "a3", "d4", "d5", "d6"]
            .iter()
            .map(|k| m["dh"][k].as_f64().expect("a number"))
            .collect();
        // serde_json reads numbers to within an ulp.
        let close = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 1e-15 * y.abs())
        };
        assert!(close(&dh, &[g.d1, g.a2, g.a3, g.d4, g.d5, g.d6]), "{dh:?}");
        assert!(close(&numbers(&m["max_speeds"]), robot.max_speeds()));
        assert_eq!(
            numbers(&m["limits"][2]),
            [-std::f64::consts::PI, std::f64::consts::PI]
        );
    }
    let q = strings(&Q);
    let mut args = vec!["fk", "--robot", "ur10e", "--json"];
    args.extend(q.iter().map(String::as_str));
    let pose = matrix(&json(&args, 0)["pose"]);
    let expected = Robot::ur(UrModel::Ur10e)
        .fk(&Joints::from(Q))
        .to_homogeneous();
    assert!(max_diff(&pose, &expected) < 1e-12);
    let o = UR5.run(&["fk", "--robot", "ur6", "0", "0", "0", "0", "0", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("invalid value 'ur6' for '--robot <MODEL>'"));
}

/// fk prints the pose as the pendant shows it; ik takes that form back (`--pose-ur`), and so do
/// move-place's goals: the default start written as p[...] runs the same task.
#[test]
fn pendant_poses_in_and_out() {
    let q = strings(&Q);
    let mut args = vec!["fk", "--json"];
    args.extend(q.iter().map(String::as_str));
    let v = json(&args, 0);
    let p = numbers(&v["pose_ur"]);
    let pose = matrix(&v["pose"]);
    let back = ur5_core::se3::from_ur_pose(&std::array::from_fn(|i| p[i]));
    assert!(max_diff(&back.to_homogeneous(), &pose) < 1e-12);
    let text = format!("p[{}]", strings(&p).join(", "));
    let v = json(&["ik", "--json", "--pose-ur", &text], 0);
    let solutions = v["solutions"].as_array().expect("solutions");
    assert!(contains(solutions, &Joints::from(Q)), "{v}");
    let o = UR5.run(&["ik", "--pose-ur", "p[0.1, 0.2]"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: --pose-ur: expected 6 numbers"),
        "{}",
        stderr(&o)
    );

    let pi = std::f64::consts::PI.to_string();
    let start = format!("p[0.30, -0.45, 0.05, {pi}, 0, 0]");
    let dir = UR5.scratch().join("pendant");
    std::fs::create_dir_all(&dir).expect("a directory");
    let run = |extra: &[&str]| {
        let mut args = vec!["move-place", "--method", "ik", "--json"];
        args.extend(extra);
        let o = UR5.run_in(&dir, &args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let mut v: Value = serde_json::from_str(&stdout(&o)).expect("JSON");
        v["compute_time"] = Value::Null;
        v
    };
    let (pendant, default) = (run(&["--start", &start]), run(&[]));
    assert_eq!(pendant["steps"], default["steps"]);
    assert_eq!(pendant["converged"], true);
    for goal in ["start", "target"] {
        let (a, b) = (
            &pendant["errors"][goal]["d_r3"],
            &default["errors"][goal]["d_r3"],
        );
        let (a, b) = (a.as_f64().expect("a number"), b.as_f64().expect("a number"));
        assert!((a - b).abs() < 1e-9, "{goal}: {a} {b}");
    }
}

/// The example calibration file of the core's tests.
const CALIBRATION: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../ur5-core/tests/data/ur5e_calibration.yaml"
);

#[test]
fn kinematics_gives_the_calibrated_chain_and_its_inverse() {
    use ur5_core::UrModel;
    use ur5_core::calibration::Calibration;
    let calibration = Calibration::from_yaml_file(CALIBRATION).expect("the example parses");
    let robot = Robot::ur_calibrated(UrModel::Ur5e, &calibration).expect("a UR arm");
    let q = strings(&Q);
    let mut args = vec![
        "fk",
        "--robot",
        "ur5e",
        "--kinematics",
        CALIBRATION,
        "--json",
    ];
    args.extend(q.iter().map(String::as_str));
    let fk = json(&args, 0);
    let expected = robot.fk(&Joints::from(Q)).to_homogeneous();
    assert!(max_diff(&matrix(&fk["pose"]), &expected) < 1e-12);
    let goal = pose_arg(&expected);
    let ik = json(
        &[
            "ik",
            "--robot",
            "ur5e",
            "--kinematics",
            CALIBRATION,
            "--json",
            "--pose",
            &goal,
        ],
        0,
    );
    let solutions = ik["solutions"].as_array().expect("solutions");
    assert_eq!(solutions.len(), 8);
    assert!(
        solutions
            .iter()
            .any(|s| (joints(&s["q"]) - Joints::from(Q)).amax() < 1e-9)
    );
    for s in solutions {
        let reached = robot.fk(&joints(&s["q"])).to_homogeneous();
        assert!(max_diff(&reached, &expected) < 1e-11);
    }
}

#[test]
fn a_bad_kinematics_file_is_one_line_and_exit_2() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let bad = dir.path().join("bad.yaml");
    std::fs::write(&bad, "kinematics:\n  shoulder: {x: 0}\n").expect("written");
    let missing = dir.path().join("missing.yaml");
    for (path, expected) in [
        (
            bad,
            "--kinematics: calibration: kinematics.shoulder.y: missing",
        ),
        (missing, "cannot read it"),
    ] {
        let o = UR5.run(&[
            "fk",
            "--kinematics",
            path.to_str().expect("UTF-8"),
            "0",
            "0",
            "0",
            "0",
            "0",
            "0",
        ]);
        assert_eq!(o.status.code(), Some(2));
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(expected), "{err}");
    }
}

#[test]
fn tool_sets_the_tool_centre_point_of_fk_ik_and_the_tasks() {
    use ur5_core::nalgebra::Rotation3;
    let q = strings(&Q);
    let fk = |tool: &str| {
        let mut args = vec!["fk", "--frame", "gripper", "--json", "--tool", tool];
        args.extend(q.iter().map(String::as_str));
        matrix(&json(&args, 0)["pose"])
    };
    let flange = Robot::ur5().fk(&Joints::from(Q)).to_homogeneous();
    // X,Y,Z,ROLL,PITCH,YAW in metres and degrees, R = Rz(yaw)·Ry(pitch)·Rx(roll).
    let tool = Pose::from_parts(
        Translation3::new(0.01, -0.02, 0.2),
        Rotation3::from_euler_angles(10f64.to_radians(), 0.0, 90f64.to_radians()),
    )
    .to_homogeneous();
    assert!(max_diff(&fk("0.01,-0.02,0.2,10,0,90"), &(flange * tool)) < 1e-12);
    assert!(max_diff(&fk("flange"), &flange) < 1e-15);
    let gripper = flange * frames::gripper_in_tool0().to_homogeneous();
    assert!(max_diff(&fk("gripper"), &gripper) < 1e-15);
    assert!(max_diff(&fk("p[0, 0, 0.1303, 0, 0, -1.5707963267948966]"), &gripper) < 1e-12);
    // ik for the tool's pose finds the configuration again.
    let goal = pose_arg(&(flange * tool));
    let ik = json(
        &[
            "ik",
            "--frame",
            "gripper",
            "--tool",
            "0.01,-0.02,0.2,10,0,90",
            "--json",
            "--pose",
            &goal,
        ],
        0,
    );
    let solutions = ik["solutions"].as_array().expect("solutions");
    assert!(
        solutions
            .iter()
            .any(|s| (joints(&s["q"]) - Joints::from(Q)).amax() < 1e-9)
    );
    // A bad tool is one line and exit 2.
    for bad in ["0,0,0.2", "0,0,nan,0,0,0", "p[0,0,0.2", "hammer"] {
        let o = UR5.run(&["fk", "--tool", bad, "0", "0", "0", "0", "0", "0"]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(
            stderr(&o).starts_with("error: --tool: "),
            "{bad}: {}",
            stderr(&o)
        );
    }
}
