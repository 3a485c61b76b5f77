//! Tests of the log, read back with the schemas embedded in the file: each channel's file
//! descriptor set decodes its messages (no field left unknown), which are then checked against
//! the run.

use std::collections::HashMap;
use std::ffi::OsString;
use std::io::Cursor;

use prost_reflect::{
    DescriptorPool, DynamicMessage, MessageDescriptor, ReflectMessage, Value as Field,
};
use serde_json::{Map, Value, json};
use ur5_core::control::{AbortReason, Finish, Method, Outcome};
use ur5_core::frames::{base_in_base_link, gripper_pose};
use ur5_core::nalgebra::{Quaternion, Translation3, UnitQuaternion, Vector3};
use ur5_core::task::{MovePlace, OUTLINE_SEGMENT, SEGMENTS, SegmentReport, TRACE_SEGMENTS};
use ur5_core::{Joints, Pose, Robot};

use super::events::outcome_level;
use super::scene::GripperPath;
use super::*;
use crate::fixtures::{MovePlaceRun, TraceRun, default_run, trace_run};

/// `foxglove.LineType` LINE_STRIP and the log levels, as numbers on the wire.
const LINE_STRIP: i64 = 0;
const INFO: i64 = 2;
const WARNING: i64 = 3;
const ERROR: i64 = 4;

impl MovePlaceRun {
    /// The log, written to memory.
    fn bytes(&self) -> Vec<u8> {
        write_mcap_to(Cursor::new(Vec::new()), &self.view(), &self.steps)
            .expect("the log is written")
            .into_inner()
    }

    fn end_ns(&self) -> u64 {
        secs_to_ns(self.steps.last().expect("steps").step.t).expect("a time")
    }
}

/// The index of the step at each log time.
fn step_indexes(run: &MovePlaceRun) -> HashMap<u64, usize> {
    run.steps
        .iter()
        .enumerate()
        .map(|(k, s)| (secs_to_ns(s.step.t).expect("a time"), k))
        .collect()
}

impl TraceRun {
    /// The log, written to memory.
    fn bytes(&self) -> Vec<u8> {
        write_mcap_to(Cursor::new(Vec::new()), &self.view(), &self.steps)
            .expect("the log is written")
            .into_inner()
    }
}

/// One message read back.
struct Read {
    topic: String,
    log_time: u64,
    sequence: u32,
    /// The message decoded with its channel's schema, every field present (unset message fields
    /// as null), enums as numbers.
    value: Value,
}

/// A channel read back: schema name, schema encoding, message encoding.
type Channel = (String, String, String);

/// Every message in file order, each decoded with the descriptors of its channel's schema, and
/// each topic's channel.
fn read(bytes: &[u8]) -> (Vec<Read>, HashMap<String, Channel>) {
    let mut messages = Vec::new();
    let mut channels = HashMap::new();
    let mut descriptors: HashMap<u16, MessageDescriptor> = HashMap::new();
    for m in mcap::MessageStream::new(bytes).expect("an MCAP file") {
        let m = m.expect("a message");
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        let descriptor = descriptors.entry(schema.id).or_insert_with(|| {
            DescriptorPool::decode(schema.data.as_ref())
                .expect("the schema is a file descriptor set")
                .get_message_by_name(&schema.name)
                .unwrap_or_else(|| panic!("the schema describes {}", schema.name))
        });
        channels.insert(
            m.channel.topic.clone(),
            (
                schema.name.clone(),
                schema.encoding.clone(),
                m.channel.message_encoding.clone(),
            ),
        );
        let decoded = DynamicMessage::decode(descriptor.clone(), m.data.as_ref())
            .unwrap_or_else(|e| panic!("{}: {e}", m.channel.topic));
        messages.push(Read {
            topic: m.channel.topic.clone(),
            log_time: m.log_time,
            sequence: m.sequence,
            value: to_json(&decoded, &m.channel.topic),
        });
    }
    (messages, channels)
}

/// A decoded message as JSON, every field of its descriptor present; panics on a field the
/// schema does not know.
fn to_json(m: &DynamicMessage, at: &str) -> Value {
    assert_eq!(
        m.unknown_fields().count(),
        0,
        "{at}: fields that the schema does not describe"
    );
    let mut object = Map::new();
    for field in m.descriptor().fields() {
        let at = format!("{at}.{}", field.name());
        let value =
            if field.kind().as_message().is_some() && !field.is_list() && !m.has_field(&field) {
                Value::Null
            } else {
                field_json(&m.get_field(&field), &at)
            };
        object.insert(field.name().to_owned(), value);
    }
    Value::Object(object)
}

fn field_json(v: &Field, at: &str) -> Value {
    match v {
        Field::Bool(b) => json!(b),
        Field::I32(x) => json!(x),
        Field::I64(x) => json!(x),
        Field::U32(x) => json!(x),
        Field::U64(x) => json!(x),
        Field::F32(x) => json!(x),
        Field::F64(x) => json!(x),
        Field::String(s) => json!(s),
        Field::EnumNumber(x) => json!(x),
        Field::Message(m) => to_json(m, at),
        Field::List(items) => Value::Array(items.iter().map(|x| field_json(x, at)).collect()),
        other => panic!("{at}: an unexpected field {other:?}"),
    }
}

fn of<'a>(messages: &'a [Read], topic: &str) -> Vec<&'a Read> {
    messages.iter().filter(|m| m.topic == topic).collect()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// Every `timestamp` in a message, as ns.
fn timestamps(v: &Value, out: &mut Vec<u64>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                if k == "timestamp" {
                    let sec = x["seconds"].as_u64().expect("seconds");
                    let nsec = x["nanos"].as_u64().expect("nanos");
                    out.push(sec * 1_000_000_000 + nsec);
                } else {
                    timestamps(x, out);
                }
            }
        }
        Value::Array(items) => items.iter().for_each(|x| timestamps(x, out)),
        _ => {}
    }
}

/// Every `rotation` and `orientation` is a unit quaternion; returns how many there are.
fn check_quaternions(v: &Value) -> usize {
    match v {
        Value::Object(map) => map
            .iter()
            .map(|(k, x)| {
                if k == "rotation" || k == "orientation" {
                    let norm = ["x", "y", "z", "w"]
                        .iter()
                        .map(|c| num(&x[c]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    assert!((norm - 1.0).abs() < 1e-9, "{k} is not a unit quaternion");
                    1
                } else {
                    check_quaternions(x)
                }
            })
            .sum(),
        Value::Array(items) => items.iter().map(check_quaternions).sum(),
        _ => 0,
    }
}

fn pose_of(translation: &Value, rotation: &Value) -> Pose {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(
        num(&rotation["w"]),
        num(&rotation["x"]),
        num(&rotation["y"]),
        num(&rotation["z"]),
    ));
    Pose::from_parts(
        Translation3::new(
            num(&translation["x"]),
            num(&translation["y"]),
            num(&translation["z"]),
        ),
        q.to_rotation_matrix(),
    )
}

/// The tree of `/tf` at one time: each child's parent and pose in it, from the `/tf` messages
/// up to then (a later transform of a frame replaces the earlier one).
fn tree<'a>(tf: impl IntoIterator<Item = &'a Value>) -> HashMap<String, (String, Pose)> {
    let mut parents = HashMap::new();
    for message in tf {
        for t in message["transforms"].as_array().expect("transforms") {
            parents.insert(
                t["child_frame_id"].as_str().expect("a child").to_owned(),
                (
                    t["parent_frame_id"].as_str().expect("a parent").to_owned(),
                    pose_of(&t["translation"], &t["rotation"]),
                ),
            );
        }
    }
    parents
}

/// The pose of `frame` in `root` through the tree.
fn lookup(tree: &HashMap<String, (String, Pose)>, root: &str, frame: &str) -> Pose {
    let (mut g, mut at) = (Pose::identity(), frame);
    while at != root {
        let (parent, local) = tree
            .get(at)
            .unwrap_or_else(|| panic!("{at} has no parent on the way to {root}"));
        g = local * g;
        at = parent;
    }
    g
}

fn assert_pose_eq(a: &Pose, b: &Pose, what: &str) {
    let d = (a.to_homogeneous() - b.to_homogeneous()).amax();
    assert!(d < 1e-9, "{what}: the poses differ by {d}");
}

/// The points of a line strip.
fn points_of(line: &Value) -> Vec<Vector3<f64>> {
    line["points"]
        .as_array()
        .expect("points")
        .iter()
        .map(|p| Vector3::new(num(&p["x"]), num(&p["y"]), num(&p["z"])))
        .collect()
}

#[test]
fn schemas_are_named_and_encoded_for_foxglove() {
    assert_schemas(&default_run().bytes());
}

/// The seven channels with their schema names and protobuf encodings.
fn assert_schemas(bytes: &[u8]) {
    let (_, channels) = read(bytes);
    let expected = [
        ("/tf", "foxglove.FrameTransforms"),
        ("/scene/arm", "foxglove.SceneUpdate"),
        ("/scene/path", "foxglove.SceneUpdate"),
        ("/targets", "foxglove.PosesInFrame"),
        ("/ur5/state", "state.State"),
        ("/joint_states", "foxglove.JointStates"),
        ("/events", "foxglove.Log"),
    ];
    assert_eq!(channels.len(), expected.len());
    for (topic, name) in expected {
        let (schema_name, encoding, message_encoding) =
            channels.get(topic).unwrap_or_else(|| panic!("no {topic}"));
        assert_eq!(schema_name, name, "{topic}");
        assert_eq!(encoding, "protobuf", "{topic}");
        assert_eq!(message_encoding, "protobuf", "{topic}");
    }
}

#[test]
fn every_message_decodes_and_times_agree() {
    let last = assert_messages(&default_run().bytes());
    assert_eq!(last, default_run().end_ns());
}

/// Every message decodes with its schema, its timestamps are its log time, the log times never
/// go backwards, the quaternions are unit ones and the sequence numbers count up; returns the
/// last log time.
fn assert_messages(bytes: &[u8]) -> u64 {
    let (messages, _) = read(bytes);
    let mut last = 0;
    let mut quaternions = 0;
    let mut sequences: HashMap<&str, u32> = HashMap::new();
    for m in &messages {
        assert!(
            m.log_time >= last,
            "{}: the log time goes backwards",
            m.topic
        );
        last = m.log_time;
        let mut stamps = Vec::new();
        timestamps(&m.value, &mut stamps);
        assert!(!stamps.is_empty(), "{}: no timestamp", m.topic);
        assert!(
            stamps.iter().all(|&t| t == m.log_time),
            "{}: a timestamp differs from the log time",
            m.topic
        );
        quaternions += check_quaternions(&m.value);
        if let Some(previous) = sequences.insert(&m.topic, m.sequence) {
            assert_eq!(m.sequence, previous + 1, "{}: sequence numbers", m.topic);
        }
    }
    assert!(quaternions > messages.len() / 2);
    last
}

#[test]
fn topics_have_the_expected_counts() {
    let run = default_run();
    assert!(run.steps.len() > 1000, "the default run has many ticks");
    let (messages, _) = read(&run.bytes());
    let count = |topic| of(&messages, topic).len();
    let end = run.end_ns() as f64 * 1e-9;
    assert_eq!(count("/ur5/state"), run.steps.len());
    assert_eq!(count("/targets"), 1);
    assert_eq!(run.reports.len(), SEGMENTS.len());
    assert_eq!(count("/events"), 2 * SEGMENTS.len());
    let arm = count("/scene/arm") as f64;
    assert!(
        arm <= end * ARM_RATE as f64 + 2.0 && arm >= end * ARM_RATE as f64 - 1.0,
        "{arm} arm drawings over {end} s"
    );
    // The links and the joints move with the drawing.
    assert_eq!(count("/tf"), count("/scene/arm"));
    assert_eq!(count("/joint_states"), count("/scene/arm"));
    let path = count("/scene/path") as f64;
    assert!(
        path <= end / PATH_PERIOD + 1.0 && path >= end / PATH_PERIOD - 1.0,
        "{path} path updates over {end} s"
    );
}

#[test]
fn state_is_each_step() {
    let run = default_run();
    let (messages, _) = read(&run.bytes());
    let states = of(&messages, "/ur5/state");
    assert_eq!(states.len(), run.steps.len());
    for (m, s) in states.iter().zip(&run.steps) {
        let (v, st) = (&m.value, &s.step);
        assert_eq!(m.log_time, secs_to_ns(st.t).expect("a time"));
        assert_eq!(num(&v["t"]), st.t);
        for i in 0..6 {
            assert_eq!(num(&v["q"][i]), st.q[i]);
            assert_eq!(num(&v["qd"][i]), st.qd[i]);
        }
        assert_eq!(num(&v["pos_error"]), st.d_r3);
        assert_eq!(num(&v["rot_error"]), st.xi.w.norm());
        assert_eq!(num(&v["d_so3"]), st.d_so3);
        assert_eq!(num(&v["d_r3"]), st.d_r3);
        assert_eq!(num(&v["sigma_min"]), st.manipulability.sigma_min);
        assert_eq!(
            num(&v["inverse_condition"]),
            st.manipulability.inverse_condition
        );
        assert_eq!(num(&v["det"]), st.manipulability.det);
        assert_eq!(v["segment"].as_u64(), Some(s.segment as u64));
        assert_eq!(v["segment_name"], SEGMENTS[s.segment]);
        assert_eq!(v["method"], "rr");
    }
}

#[test]
fn joint_states_are_the_steps_at_their_times() {
    let run = default_run();
    let (messages, _) = read(&run.bytes());
    let step_at = step_indexes(run);
    let names = Robot::ur5().joint_names().clone();
    let joints = of(&messages, "/joint_states");
    // At t = 0 the arm rests at home.
    assert_eq!(joints[0].log_time, 0);
    let home = (run.plan.home, Joints::zeros());
    for m in &joints {
        let (q, qd) = match m.log_time {
            0 => home,
            t => {
                let st = &run.steps[step_at[&t]].step;
                (st.q, st.qd)
            }
        };
        for i in 0..6 {
            let joint = &m.value["joints"][i];
            assert_eq!(joint["name"], names[i].as_str());
            assert_eq!(num(&joint["position"]), q[i]);
            assert_eq!(num(&joint["velocity"]), qd[i]);
        }
    }
    assert_eq!(joints.last().expect("joint states").log_time, run.end_ns());
}

#[test]
fn tf_chain_reproduces_the_kinematics() {
    let run = default_run();
    let (messages, _) = read(&run.bytes());
    let tf = of(&messages, "/tf");
    // At t = 0: the arm at home, the fixed frames and the goal frames.
    let first = tree([&tf[0].value]);
    let home = run.robot.fk(&run.plan.home);
    assert_pose_eq(&lookup(&first, "base", "tool0"), &home, "home tool0");
    for (name, i) in GOAL_FRAMES {
        assert_pose_eq(
            &lookup(&first, "base", name),
            &run.plan.gripper_goals[i],
            name,
        );
    }
    assert_pose_eq(
        &lookup(&first, "base_link", "base"),
        &base_in_base_link(),
        "base in base_link",
    );
    // Later messages carry the links only; with the tree of t = 0, every link frame and the
    // tool at the step of their time.
    let step_at = step_indexes(run);
    for (n, m) in tf.iter().enumerate().skip(1) {
        let links: Vec<&str> = m.value["transforms"]
            .as_array()
            .expect("transforms")
            .iter()
            .filter_map(|t| t["child_frame_id"].as_str())
            .collect();
        assert_eq!(links, LINKS);
        if n % 17 != 0 && n + 1 != tf.len() {
            continue;
        }
        let step = &run.steps[step_at[&m.log_time]].step;
        let now = tree([&tf[0].value, &m.value]);
        let frames = run.robot.frames(&step.q);
        for (name, frame) in LINKS.iter().zip(&frames) {
            assert_pose_eq(&lookup(&now, "base", name), frame, name);
        }
        assert_pose_eq(&lookup(&now, "base", "tool0"), &step.pose, "tool0");
        assert_pose_eq(
            &lookup(&now, "base", "gripper"),
            &gripper_pose(&step.pose),
            "gripper",
        );
        assert_pose_eq(
            &lookup(&now, "base_link", "gripper"),
            &(base_in_base_link() * gripper_pose(&step.pose)),
            "gripper in base_link",
        );
    }
    assert_eq!(tf.last().expect("tf").log_time, run.end_ns());
}

#[test]
fn the_arm_is_drawn_through_the_joints() {
    let run = default_run();
    let (messages, _) = read(&run.bytes());
    let arm = of(&messages, "/scene/arm");
    let last = arm.last().expect("arm drawings");
    assert_eq!(last.log_time, run.end_ns());
    let entity = &last.value["entities"][0];
    assert_eq!(entity["id"], "arm");
    assert_eq!(entity["frame_id"], "base");
    let spheres = entity["spheres"].as_array().expect("spheres");
    let cylinders = entity["cylinders"].as_array().expect("cylinders");
    assert_eq!(spheres.len(), 8);
    assert_eq!(cylinders.len(), 7);
    let step = &run.steps.last().expect("steps").step;
    let gripper = gripper_pose(&step.pose).translation.vector;
    let tip = &spheres[7]["pose"]["position"];
    let p = Vector3::new(num(&tip["x"]), num(&tip["y"]), num(&tip["z"]));
    assert!((p - gripper).norm() < 1e-12);
    // A cylinder's local z spans its two joints: centre ± length/2 along it.
    let frames = run.robot.frames(&step.q);
    let c = &cylinders[2];
    let g = pose_of(&c["pose"]["position"], &c["pose"]["orientation"]);
    let half = num(&c["size"]["z"]) / 2.0;
    let ends = [
        g * ur5_core::nalgebra::Point3::new(0.0, 0.0, -half),
        g * ur5_core::nalgebra::Point3::new(0.0, 0.0, half),
    ];
    assert!((ends[0].coords - frames[1].translation.vector).norm() < 1e-9);
    assert!((ends[1].coords - frames[2].translation.vector).norm() < 1e-9);
    // Every drawing replaces the same entity.
    assert!(arm.iter().all(|m| m.value["entities"][0]["id"] == "arm"));
}

#[test]
fn the_path_is_decimated_and_ends_at_the_gripper() {
    let run = default_run();
    let (messages, _) = read(&run.bytes());
    let path = of(&messages, "/scene/path");
    let mut previous = 0;
    for m in &path {
        let line = &m.value["entities"][0]["lines"][0];
        assert_eq!(line["type"], LINE_STRIP);
        let n = line["points"].as_array().expect("points").len();
        assert!(n <= PATH_MAX_POINTS + 1);
        assert!(n >= previous, "the path grows until it is thinned");
        previous = n;
    }
    let last = path.last().expect("path updates");
    assert_eq!(last.log_time, run.end_ns());
    let points = points_of(&last.value["entities"][0]["lines"][0]);
    let gripper = gripper_pose(&run.steps.last().expect("steps").step.pose)
        .translation
        .vector;
    assert!((points.last().expect("a point") - gripper).norm() < 1e-12);
}

#[test]
fn a_long_path_is_thinned_to_the_cap() {
    let mut path = GripperPath::new(&[]);
    for i in 0..10 * PATH_MAX_POINTS {
        path.add(Vector3::new(i as f64 * 2.0 * PATH_SPACING, 0.0, 0.0));
        assert!(path.len() <= PATH_MAX_POINTS);
    }
    assert!(path.len() > PATH_MAX_POINTS / 2);
    assert_eq!(path.first(), Some(&Vector3::zeros()));
    // Positions closer than the spacing only move the tail.
    let mut path = GripperPath::new(&[]);
    path.add(Vector3::zeros());
    path.add(Vector3::new(PATH_SPACING / 2.0, 0.0, 0.0));
    assert_eq!(path.len(), 1);
    assert_eq!(path.message(0).entities[0].lines[0].points.len(), 2);
}

#[test]
fn targets_are_the_goal_gripper_poses() {
    let run = default_run();
    let (messages, _) = read(&run.bytes());
    let targets = of(&messages, "/targets");
    assert_eq!(targets[0].value["frame_id"], "base");
    let poses = targets[0].value["poses"].as_array().expect("poses");
    assert_eq!(poses.len(), GOAL_FRAMES.len());
    for (p, (name, i)) in poses.iter().zip(GOAL_FRAMES) {
        let g = pose_of(&p["position"], &p["orientation"]);
        assert_pose_eq(&g, &run.plan.gripper_goals[i], name);
    }
}

#[test]
fn events_open_and_close_each_segment() {
    let run = default_run();
    let (messages, _) = read(&run.bytes());
    let events = of(&messages, "/events");
    let mut start = 0;
    for (i, pair) in events.chunks(2).enumerate() {
        let (open, close) = (&pair[0], &pair[1]);
        let end = run
            .steps
            .iter()
            .rfind(|s| s.segment == i)
            .map(|s| secs_to_ns(s.step.t).expect("a time"))
            .expect("a step in every segment");
        assert_eq!(
            open.log_time, start,
            "segment {i} starts where the last ended"
        );
        assert_eq!(close.log_time, end, "segment {i} ends at its last step");
        let name = SEGMENTS[i];
        let message = |m: &Read| m.value["message"].as_str().expect("a message").to_owned();
        let label = format!("segment {}/{}", i + 1, SEGMENTS.len());
        assert_eq!(message(open), format!("{label} started: {name}"));
        assert!(
            message(close).starts_with(&format!("{label} converged: {name} in ")),
            "{}",
            message(close)
        );
        for m in pair {
            assert_eq!(m.value["level"], INFO);
            assert_eq!(m.value["name"], "ur5");
        }
        start = end;
    }
}

#[test]
fn outcome_levels_follow_foxglove() {
    assert_eq!(outcome_level(&Outcome::Converged) as i64, INFO);
    assert_eq!(outcome_level(&Outcome::StepBudget) as i64, WARNING);
    let aborted = Outcome::Aborted {
        reason: AbortReason::NonFinite,
    };
    assert_eq!(outcome_level(&aborted) as i64, ERROR);
}

#[test]
fn a_run_that_stops_early_is_logged_up_to_where_it_stopped() {
    let mut task = MovePlace::new(Method::ResolvedRate);
    // A fixed goal: its step budget is `max_steps` alone (a path's adds the path's ticks).
    task.free_motion = ur5_core::task::FreeMotion::Direct;
    task.settings.max_steps = 50;
    let run = MovePlaceRun::run(task);
    assert_eq!(run.reports.len(), 1);
    assert_eq!(run.reports[0].finish.outcome, Outcome::StepBudget);
    let bytes = run.bytes();
    assert_messages(&bytes);
    let (messages, _) = read(&bytes);
    assert_eq!(of(&messages, "/ur5/state").len(), run.steps.len());
    let events = of(&messages, "/events");
    assert_eq!(events.len(), 2);
    assert_eq!(events[1].value["level"], WARNING);
    assert_eq!(events[1].log_time, run.end_ns());
    let text = events[1].value["message"].as_str().unwrap_or_default();
    assert!(
        text.starts_with(&format!(
            "segment 1/7 {}: {} in {} steps",
            Outcome::StepBudget,
            SEGMENTS[0],
            run.reports[0].finish.steps
        )),
        "{text}"
    );
}

#[test]
fn a_reported_segment_without_steps_still_has_its_events() {
    let run = default_run();
    let mut reports = run.reports.clone();
    reports.truncate(2);
    let aborted = Outcome::Aborted {
        reason: AbortReason::NonFinite,
    };
    reports[1] = SegmentReport {
        finish: Finish {
            outcome: aborted,
            d_so3: f64::NAN,
            d_r3: f64::NAN,
            steps: 0,
        },
        ..reports[1]
    };
    let steps: Vec<TaskStep> = run
        .steps
        .iter()
        .copied()
        .filter(|s| s.segment == 0)
        .collect();
    let bytes = write_mcap_to(Cursor::new(Vec::new()), &run.log().view(&reports), &steps)
        .expect("written")
        .into_inner();
    let (messages, _) = read(&bytes);
    let events = of(&messages, "/events");
    let levels: Vec<&Value> = events.iter().map(|m| &m.value["level"]).collect();
    assert_eq!(
        levels,
        [&json!(INFO), &json!(INFO), &json!(INFO), &json!(ERROR)]
    );
    let end = secs_to_ns(steps.last().expect("steps").step.t).expect("a time");
    assert!(events[1..].iter().all(|m| m.log_time == end));
    // The core words the outcome.
    let text = events[3].value["message"].as_str().unwrap_or_default();
    assert!(
        text.starts_with(&format!(
            "segment 2/7 {aborted}: {} in 0 steps",
            SEGMENTS[1]
        )),
        "{text}"
    );
}

#[test]
fn times_that_are_not_simulation_times_are_refused() {
    for t in [f64::NAN, -1.0, f64::INFINITY, 1e10] {
        assert!(matches!(secs_to_ns(t), Err(LogError::Time(_))), "{t}");
    }
    assert_eq!(secs_to_ns(0.008).ok(), Some(8_000_000));
}

#[test]
fn a_written_file_is_exactly_the_log() {
    let run = default_run();
    let dir = tempfile::tempdir().expect("a directory");
    let path = dir.path().join("run.mcap");
    write_mcap(&path, &run.view(), &run.steps).expect("written");
    let names: Vec<OsString> = std::fs::read_dir(dir.path())
        .expect("listed")
        .map(|e| e.expect("an entry").file_name())
        .collect();
    assert_eq!(names, [OsString::from("run.mcap")]);
    assert_eq!(std::fs::read(&path).expect("read"), run.bytes());
    // Written again over the old file.
    let view = run.log().view(&run.reports[..1]);
    write_mcap(&path, &view, &run.steps[..10]).expect("rewritten");
    let (messages, _) = read(&std::fs::read(&path).expect("read"));
    assert_eq!(of(&messages, "/ur5/state").len(), 10);
}

#[test]
fn a_failed_write_leaves_nothing_behind() {
    let run = default_run();
    let dir = tempfile::tempdir().expect("a directory");
    // A directory that does not exist.
    let missing = dir.path().join("missing").join("run.mcap");
    let e = write_mcap(&missing, &run.view(), &run.steps);
    assert!(matches!(e, Err(LogError::Io(_))), "{e:?}");
    assert!(!missing.exists() && !dir.path().join("missing").exists());
    // A step time that is not a time, after a previous file.
    let path = dir.path().join("run.mcap");
    let view = run.log().view(&run.reports[..1]);
    write_mcap(&path, &view, &run.steps[..10]).expect("written");
    let before = std::fs::read(&path).expect("read");
    let mut steps = run.steps[..100].to_vec();
    steps[50].step.t = f64::NAN;
    let e = write_mcap(&path, &run.view(), &steps);
    assert!(matches!(e, Err(LogError::Time(_))), "{e:?}");
    assert_eq!(std::fs::read(&path).expect("read"), before);
    let names: Vec<OsString> = std::fs::read_dir(dir.path())
        .expect("listed")
        .map(|e| e.expect("an entry").file_name())
        .collect();
    assert_eq!(names, [OsString::from("run.mcap")]);
    // A path that names no file.
    let e = write_mcap(Path::new("/"), &run.view(), &run.steps);
    assert!(matches!(e, Err(LogError::Path(_))), "{e:?}");
}

/// A writer that refuses every write past `room` bytes, as a full disk does.
struct Full {
    inner: Cursor<Vec<u8>>,
    room: usize,
}

impl Write for Full {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.inner.get_ref().len() + buf.len() > self.room {
            return Err(io::Error::new(io::ErrorKind::StorageFull, "no space left"));
        }
        self.inner.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Seek for Full {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.inner.seek(pos)
    }
}

#[test]
fn a_write_that_fails_half_way_is_an_error() {
    // The SDK's sink only logs the errors of its writes: they come back when the log closes.
    let run = default_run();
    for room in [0, 100, 300_000] {
        let full = Full {
            inner: Cursor::new(Vec::new()),
            room,
        };
        let e = write_mcap_to(full, &run.view(), &run.steps)
            .map(|_| ())
            .expect_err("the disk is full");
        // The first I/O error in the chain, however deep the writers wrapped it.
        let mut next: Option<&(dyn std::error::Error + 'static)> = Some(&e);
        let mut kind = None;
        while let Some(e) = next {
            if let Some(io) = e.downcast_ref::<io::Error>() {
                kind = Some(io.kind());
                break;
            }
            next = e.source();
        }
        assert_eq!(kind, Some(io::ErrorKind::StorageFull), "{room}: {e}");
    }
}

#[test]
fn logs_written_at_once_are_each_whole() {
    // One context per log: logs written from several threads do not mix.
    let run = default_run();
    let trace = trace_run();
    let expected = (run.bytes(), trace.bytes());
    let logs: Vec<(Vec<u8>, Vec<u8>)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..3)
            .map(|_| s.spawn(|| (run.bytes(), trace.bytes())))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a log"))
            .collect()
    });
    for log in logs {
        assert!(log == expected);
    }
}

#[test]
fn a_trace_log_has_the_outline_and_the_traced_path() {
    let run = trace_run();
    assert!(run.report.converged);
    let bytes = run.bytes();
    assert!(bytes.starts_with(mcap::MAGIC) && bytes.ends_with(mcap::MAGIC));
    assert_schemas(&bytes);
    let end = secs_to_ns(run.steps.last().expect("steps").step.t).expect("a time");
    assert_eq!(assert_messages(&bytes), end);
    let (messages, _) = read(&bytes);
    // The path: from t = 0, the traced strip then the desired outline, in every update.
    let path = of(&messages, "/scene/path");
    assert_eq!(path[0].log_time, 0);
    let corners = run.plan.gripper_path.corners();
    for m in &path {
        let lines = m.value["entities"][0]["lines"].as_array().expect("lines");
        assert_eq!(lines.len(), 2);
        assert!(lines.iter().all(|l| l["type"] == LINE_STRIP));
        let desired = points_of(&lines[1]);
        assert_eq!(desired.len(), corners.len());
        assert!(
            desired
                .iter()
                .zip(corners)
                .all(|(a, b)| (a - b).norm() < 1e-12)
        );
    }
    let traced = points_of(&path.last().expect("updates").value["entities"][0]["lines"][0]);
    let tip = gripper_pose(&run.steps.last().expect("steps").step.pose)
        .translation
        .vector;
    assert!((traced.last().expect("a point") - tip).norm() < 1e-12);
    // Along the outline the traced strip stays on it.
    let on_outline = traced
        .iter()
        .filter(|p| run.plan.gripper_path.distance(p) < 1e-3)
        .count();
    assert!(
        on_outline > traced.len() / 2,
        "{on_outline} of {}",
        traced.len()
    );
    // The goal frames and the targets.
    let tf = tree([&of(&messages, "/tf")[0].value]);
    let targets = of(&messages, "/targets");
    let poses = targets[0].value["poses"].as_array().expect("poses");
    assert_eq!(poses.len(), TRACE_GOAL_FRAMES.len());
    let first = gripper_pose(&run.plan.goals[1]);
    assert_pose_eq(&lookup(&tf, "base", "first_point"), &first, "first point");
    assert_pose_eq(
        &lookup(&tf, "base", "approach"),
        &run.plan.approach,
        "approach",
    );
    assert_pose_eq(
        &pose_of(&poses[0]["position"], &poses[0]["orientation"]),
        &run.plan.approach,
        "approach target",
    );
    // The segments' names in the states and the events.
    let states = of(&messages, "/ur5/state");
    assert_eq!(states.len(), run.steps.len());
    for (m, s) in states.iter().zip(&run.steps) {
        assert_eq!(m.value["segment_name"], TRACE_SEGMENTS[s.segment]);
        assert_eq!(m.value["method"], "ik");
    }
    let events = of(&messages, "/events");
    assert_eq!(events.len(), 2 * TRACE_SEGMENTS.len());
    let text = |i: usize| events[i].value["message"].as_str().unwrap_or_default();
    assert_eq!(text(0), "segment 1/5 started: home -> approach");
    let outline_end = text(2 * OUTLINE_SEGMENT + 1);
    assert!(
        outline_end.starts_with("segment 3/5 converged: outline in ")
            && outline_end.contains("off the outline"),
        "{outline_end}"
    );
}

#[test]
fn the_run_metadata_names_the_task() {
    let metadata = |bytes: &[u8]| -> Vec<(String, String)> {
        let summary = mcap::Summary::read(bytes)
            .expect("a summary")
            .expect("the file has one");
        let index = summary.metadata_indexes.first().expect("a metadata record");
        let record = mcap::read::metadata(bytes, index).expect("readable");
        assert_eq!(record.name, "ur5.run");
        record.metadata.into_iter().collect()
    };
    let trace = metadata(&trace_run().bytes());
    let get = |m: &[(String, String)], k: &str| {
        m.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone())
    };
    assert_eq!(get(&trace, "task").as_deref(), Some("trace"));
    assert_eq!(get(&trace, "points").as_deref(), Some("25"));
    assert_eq!(get(&trace, "converged").as_deref(), Some("true"));
    let move_place = metadata(&default_run().bytes());
    assert_eq!(get(&move_place, "task").as_deref(), Some("move-place"));
    assert_eq!(
        get(&move_place, "segments"),
        Some(SEGMENTS.len().to_string())
    );
    assert!(get(&move_place, "approach_height").is_some());
}

#[test]
fn a_trace_log_is_written_whole() {
    let run = trace_run();
    let dir = tempfile::tempdir().expect("a directory");
    let path = dir.path().join("trace.mcap");
    write_mcap(&path, &run.view(), &run.steps).expect("written");
    assert_eq!(std::fs::read(&path).expect("read"), run.bytes());
    let missing = dir.path().join("missing").join("trace.mcap");
    let e = write_mcap(&missing, &run.view(), &run.steps);
    assert!(matches!(e, Err(LogError::Io(_))), "{e:?}");
    assert_eq!(std::fs::read_dir(dir.path()).expect("listed").count(), 1);
}
