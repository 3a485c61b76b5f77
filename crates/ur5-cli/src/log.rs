//! The MCAP log of a run (move-and-place or trace), for Foxglove (and Lichtblick, its
//! open-source fork), written from the run's [`RunView`].
//!
//! Every message is JSON (message encoding `json`) described by a JSON Schema embedded in the
//! file (schema encoding `jsonschema`). The Foxglove types keep Foxglove's names, which the 3D
//! panel picks its renderers by, and every field of Foxglove's message definitions is written
//! and listed as required. A message's MCAP log time and its `timestamp` are the simulation
//! time of the tick (ns from the start of the task): the Plot panel's x axis is log time.
//!
//! | topic | schema | when |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | at t = 0 (home, with the goal frames) and every tick |
//! | `/scene/arm` | `foxglove.SceneUpdate` | at t = 0 and at most [`ARM_RATE`] Hz of sim time, and the last tick |
//! | `/scene/path` | `foxglove.SceneUpdate` | every [`PATH_PERIOD`] s of sim time, and the last tick (and t = 0 with a desired path) |
//! | `/targets` | `foxglove.PosesInFrame` | once, at t = 0 |
//! | `/ur5/state` | `ur5.State` (this module's, flat for plotting) | every tick |
//! | `/events` | `foxglove.Log` | each segment's start and end |
//!
//! Frames in `/tf`: `base_link` → `base` (Rz(π), [`base_in_base_link`]), then the arm's chain
//! `base` → `shoulder_link` → `upper_arm_link` → `forearm_link` → `wrist_1_link` →
//! `wrist_2_link` → `wrist_3_link` → `tool0` → `gripper`, each as the pose of the child in its
//! parent. The link frames are the DH frames of [`Robot::frames`]: DH frame i (1…6) is fixed to
//! the link that joint i turns, and is published under that link's URDF name; they are **not**
//! the URDF's link origins (there are no meshes to place). DH frame 6 is the flange, so `tool0`
//! coincides with `wrist_3_link` (identity), and `gripper` is `tool0` · [`gripper_in_tool0`]. The
//! goal frames (the gripper goals of the plan: for move-and-place `above_start`, `start`,
//! `above_target`, `target` and `home`, [`GOAL_FRAMES`]; for a trace [`TRACE_GOAL_FRAMES`]) are
//! children of `base`, sent once at t = 0 (Foxglove keeps a transform until it is replaced).
//!
//! The arm is drawn in `base` with primitives, cylinders between consecutive joint origins and
//! spheres at them, as one entity replaced at each update. The gripper's path is one LINE_STRIP
//! entity whose points are at least [`PATH_SPACING`] apart, at most [`PATH_MAX_POINTS`] (the
//! strip is thinned by half when it would grow past that), resent every [`PATH_PERIOD`] s rather
//! than every tick, so the file grows linearly with the run. The desired paths of the run (a
//! trace's outline) are further LINE_STRIPs of that entity, after the gripper's, in every path
//! update, the first at t = 0.
//!
//! [`Robot::frames`]: ur5_core::Robot::frames

use std::collections::BTreeMap;
use std::fmt;
use std::io::{self, BufWriter, Seek, Write};
use std::path::Path;

use mcap::records::{MessageHeader, Metadata};
use serde::Serialize;
use serde_json::Value;
use ur5_core::Pose;
use ur5_core::control::Outcome;
use ur5_core::frames::{base_in_base_link, gripper_in_tool0, gripper_pose};
use ur5_core::nalgebra::{UnitQuaternion, Vector3};
use ur5_core::task::{SegmentReport, TaskStep, TraceReport};

use crate::atomic;
pub use crate::run::{GOAL_FRAMES, RunLog, RunView, SegmentOutcome, TRACE_GOAL_FRAMES, TraceLog};

/// Largest rate of the arm drawing, Hz of simulation time.
pub const ARM_RATE: u64 = 30;

/// Period of the path updates, s of simulation time.
pub const PATH_PERIOD: f64 = 0.25;

/// Smallest distance between consecutive points of the path (m).
pub const PATH_SPACING: f64 = 0.001;

/// Most points the path strip holds.
pub const PATH_MAX_POINTS: usize = 2000;

/// The links published in `/tf`, in chain order: DH frame i + 1 is published as `LINKS[i]`.
pub const LINKS: [&str; 6] = [
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
];

/// Foxglove's log levels (`foxglove.LogLevel`).
pub(crate) mod level {
    /// INFO.
    pub const INFO: u8 = 2;
    /// WARNING.
    pub const WARNING: u8 = 3;
    /// ERROR.
    pub const ERROR: u8 = 4;
}

/// Why a log could not be written.
#[derive(Debug)]
pub enum LogError {
    /// The file system refused (creating, writing, syncing or renaming the file).
    Io(io::Error),
    /// The MCAP writer failed.
    Mcap(mcap::McapError),
    /// A message could not be serialised.
    Json(serde_json::Error),
    /// A step's time is negative or not finite, or too large for a timestamp.
    Time(f64),
    /// The path names no file.
    Path(String),
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io(e) => write!(f, "cannot write the log: {e}"),
            Self::Mcap(e) => write!(f, "cannot write the MCAP log: {e}"),
            Self::Json(e) => write!(f, "cannot serialise a log message: {e}"),
            Self::Time(t) => write!(f, "a step's time cannot be a log time: {t} s"),
            Self::Path(p) => write!(f, "the log path names no file: {p}"),
        }
    }
}

impl std::error::Error for LogError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io(e) => Some(e),
            Self::Mcap(e) => Some(e),
            Self::Json(e) => Some(e),
            Self::Time(_) | Self::Path(_) => None,
        }
    }
}

impl From<io::Error> for LogError {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}

impl From<mcap::McapError> for LogError {
    fn from(e: mcap::McapError) -> Self {
        Self::Mcap(e)
    }
}

impl From<serde_json::Error> for LogError {
    fn from(e: serde_json::Error) -> Self {
        Self::Json(e)
    }
}

/// Writes the whole log of a move-and-place run to `path` atomically: into a temporary file in
/// the same directory, synced and renamed over `path` on success. On any error the temporary
/// file is removed and `path` is left as it was (absent, or the previous file).
pub fn write_mcap(
    path: &Path,
    log: &RunLog,
    steps: &[TaskStep],
    reports: &[SegmentReport],
) -> Result<(), LogError> {
    write_view_mcap(path, &log.view(reports), steps)
}

/// Writes the whole log of a move-and-place run into `w` and returns it (a complete MCAP file
/// from where `w` was).
pub fn write_mcap_to<W: Write + Seek>(
    w: W,
    log: &RunLog,
    steps: &[TaskStep],
    reports: &[SegmentReport],
) -> Result<W, LogError> {
    write_view_mcap_to(w, &log.view(reports), steps)
}

/// Writes the whole log of a trace to `path` atomically, as [`write_mcap`].
pub fn write_trace_mcap(
    path: &Path,
    log: &TraceLog,
    steps: &[TaskStep],
    report: &TraceReport,
) -> Result<(), LogError> {
    write_view_mcap(path, &log.view(report), steps)
}

/// Writes the whole log of a trace into `w` and returns it.
pub fn write_trace_mcap_to<W: Write + Seek>(
    w: W,
    log: &TraceLog,
    steps: &[TaskStep],
    report: &TraceReport,
) -> Result<W, LogError> {
    write_view_mcap_to(w, &log.view(report), steps)
}

/// Writes the whole log of any run to `path` atomically, as [`write_mcap`].
pub fn write_view_mcap(path: &Path, view: &RunView, steps: &[TaskStep]) -> Result<(), LogError> {
    let (dir, name) =
        atomic::split(path).ok_or_else(|| LogError::Path(path.display().to_string()))?;
    let tmp = atomic::temp_in(dir, name)?;
    // Every early return below drops the temporary file, which deletes it.
    let out = write_view_mcap_to(BufWriter::new(tmp), view, steps)?;
    let tmp = out.into_inner().map_err(io::IntoInnerError::into_error)?;
    atomic::commit(tmp, path)?;
    Ok(())
}

/// Writes the whole log of any run into `w` and returns it (a complete MCAP file from where `w`
/// was).
pub fn write_view_mcap_to<W: Write + Seek>(
    w: W,
    view: &RunView,
    steps: &[TaskStep],
) -> Result<W, LogError> {
    let mut out = Out::new(w)?;
    out.metadata(view, steps)?;

    // t = 0: home, the goal frames and the targets.
    let frames = view.robot.frames(&view.home);
    let mut tf = chain(&frames, 0);
    for &(name, ref goal) in &view.goals {
        tf.push(FrameTransform::new(0, "base", name, goal));
    }
    out.write(Topic::Tf, 0, &FrameTransforms { transforms: &tf })?;
    out.write(Topic::Targets, 0, &targets(&view.goals))?;
    out.write(Topic::Arm, 0, &arm(&frames, 0))?;

    let mut path = GripperPath::default();
    if !view.paths.is_empty() {
        // The desired paths from the start, beside the gripper at home.
        path.add(gripper_pose(&frames[5]).translation.vector);
        out.write(Topic::Path, 0, &path.message(0, &view.paths))?;
    }
    let mut events = Events::new(view);
    let mut last_ns = 0;
    let mut arm_slot = 0;
    let mut path_slot = 0;
    let arm_period = 1_000_000_000 / ARM_RATE;
    let path_period = secs_to_ns(PATH_PERIOD)?;
    for (k, s) in steps.iter().enumerate() {
        // Log times never go backwards, whatever the steps say (`t` in the state keeps theirs).
        let ns = secs_to_ns(s.step.t)?.max(last_ns);
        events.enter(&mut out, s.segment, last_ns)?;
        let frames = view.robot.frames(&s.step.q);
        let tf = chain(&frames, ns);
        out.write(Topic::Tf, ns, &FrameTransforms { transforms: &tf })?;
        out.write(
            Topic::State,
            ns,
            &state(s, ns, view.segment_name(s.segment), view.method),
        )?;
        let last = k + 1 == steps.len();
        if ns / arm_period > arm_slot || last {
            arm_slot = ns / arm_period;
            out.write(Topic::Arm, ns, &arm(&frames, ns))?;
        }
        path.add(gripper_pose(&s.step.pose).translation.vector);
        if ns / path_period > path_slot || last {
            path_slot = ns / path_period;
            out.write(Topic::Path, ns, &path.message(ns, &view.paths))?;
        }
        last_ns = ns;
    }
    events.finish(&mut out, last_ns)?;
    out.finish()
}

/// The channels, in the order they are added.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Topic {
    Tf,
    Arm,
    Path,
    Targets,
    State,
    Events,
}

impl Topic {
    const ALL: [Self; 6] = [
        Self::Tf,
        Self::Arm,
        Self::Path,
        Self::Targets,
        Self::State,
        Self::Events,
    ];

    fn name(self) -> &'static str {
        match self {
            Self::Tf => "/tf",
            Self::Arm => "/scene/arm",
            Self::Path => "/scene/path",
            Self::Targets => "/targets",
            Self::State => "/ur5/state",
            Self::Events => "/events",
        }
    }

    fn schema_name(self) -> &'static str {
        match self {
            Self::Tf => "foxglove.FrameTransforms",
            Self::Arm | Self::Path => "foxglove.SceneUpdate",
            Self::Targets => "foxglove.PosesInFrame",
            Self::State => "ur5.State",
            Self::Events => "foxglove.Log",
        }
    }

    fn schema(self) -> Value {
        match self {
            Self::Tf => schema::frame_transforms(),
            Self::Arm | Self::Path => schema::scene_update(),
            Self::Targets => schema::poses_in_frame(),
            Self::State => schema::state(),
            Self::Events => schema::log(),
        }
    }
}

/// The MCAP writer with its channels and per-channel sequence numbers.
struct Out<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: [(u16, u32); 6],
    buf: Vec<u8>,
}

impl<W: Write + Seek> Out<W> {
    fn new(w: W) -> Result<Self, LogError> {
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .create(w)?;
        let mut channels = [(0, 0); 6];
        for (slot, topic) in channels.iter_mut().zip(Topic::ALL) {
            let data = serde_json::to_vec(&topic.schema())?;
            let schema = writer.add_schema(topic.schema_name(), "jsonschema", &data)?;
            let id = writer.add_channel(schema, topic.name(), "json", &BTreeMap::new())?;
            *slot = (id, 0);
        }
        Ok(Self {
            writer,
            channels,
            buf: Vec::with_capacity(4096),
        })
    }

    fn write<T: Serialize>(&mut self, topic: Topic, ns: u64, message: &T) -> Result<(), LogError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message)?;
        let (channel_id, sequence) = &mut self.channels[topic as usize];
        let header = MessageHeader {
            channel_id: *channel_id,
            sequence: *sequence,
            log_time: ns,
            publish_time: ns,
        };
        *sequence = sequence.wrapping_add(1);
        self.writer.write_to_known_channel(&header, &self.buf)?;
        Ok(())
    }

    fn metadata(&mut self, view: &RunView, steps: &[TaskStep]) -> Result<(), LogError> {
        let metadata = [
            ("task", view.task.to_owned()),
            ("robot", view.robot.name().to_owned()),
            ("method", view.method.to_owned()),
        ]
        .into_iter()
        .chain(view.metadata.iter().cloned())
        .chain([
            ("steps", steps.len().to_string()),
            ("segments", view.outcomes.len().to_string()),
            ("converged", view.converged().to_string()),
        ]);
        self.writer.write_metadata(&Metadata {
            name: "ur5.run".into(),
            metadata: metadata.map(|(k, v)| (k.to_owned(), v)).collect(),
        })?;
        Ok(())
    }

    fn finish(mut self) -> Result<W, LogError> {
        self.writer.finish()?;
        Ok(self.writer.into_inner())
    }
}

/// The start and end events of the segments, emitted as the steps enter each segment.
struct Events<'a> {
    segments: &'static [&'static str],
    reports: &'a [SegmentOutcome],
    /// Segments below this one have had their events.
    next: usize,
    /// The segment started and not yet ended.
    open: Option<usize>,
}

impl<'a> Events<'a> {
    fn new(view: &'a RunView) -> Self {
        Self {
            segments: view.segments,
            reports: &view.outcomes,
            next: 0,
            open: None,
        }
    }

    fn report(&self, segment: usize) -> Option<&'a SegmentOutcome> {
        self.reports.iter().find(|r| r.segment == segment)
    }

    /// A step of `segment` follows at a time after `ns`: ends the open segment if it is another
    /// one, gives the reported segments skipped without steps their events, and starts `segment`.
    fn enter<W: Write + Seek>(
        &mut self,
        out: &mut Out<W>,
        segment: usize,
        ns: u64,
    ) -> Result<(), LogError> {
        if self.open == Some(segment) {
            return Ok(());
        }
        self.close(out, ns)?;
        while self.next < segment {
            if self.report(self.next).is_some() {
                self.start(out, self.next, ns)?;
                self.close(out, ns)?;
            }
            self.next += 1;
        }
        self.start(out, segment, ns)?;
        self.next = self.next.max(segment + 1);
        Ok(())
    }

    /// After the last step: ends the open segment and gives the remaining reported segments
    /// their events.
    fn finish<W: Write + Seek>(&mut self, out: &mut Out<W>, ns: u64) -> Result<(), LogError> {
        self.close(out, ns)?;
        let last = self
            .reports
            .iter()
            .map(|r| r.segment + 1)
            .max()
            .unwrap_or(0);
        while self.next < last {
            if self.report(self.next).is_some() {
                self.start(out, self.next, ns)?;
                self.close(out, ns)?;
            }
            self.next += 1;
        }
        Ok(())
    }

    fn start<W: Write + Seek>(
        &mut self,
        out: &mut Out<W>,
        segment: usize,
        ns: u64,
    ) -> Result<(), LogError> {
        self.open = Some(segment);
        let text = format!(
            "{} started: {}",
            segment_label(segment, self.segments),
            segment_name(segment, self.segments)
        );
        out.write(Topic::Events, ns, &LogMessage::new(ns, level::INFO, &text))
    }

    /// Ends the open segment with its report's outcome (no event without a report).
    fn close<W: Write + Seek>(&mut self, out: &mut Out<W>, ns: u64) -> Result<(), LogError> {
        let Some(segment) = self.open.take() else {
            return Ok(());
        };
        let Some(r) = self.report(segment) else {
            return Ok(());
        };
        let (lvl, outcome) = outcome_level(&r.finish.outcome);
        let text = format!(
            "{} {outcome}: {} in {} steps ({:.3} s); tool0 error d_SO3 = {:.3e}, d_R3 = {:.3e} m{}",
            segment_label(segment, self.segments),
            segment_name(segment, self.segments),
            r.finish.steps,
            r.sim_time,
            r.finish.d_so3,
            r.finish.d_r3,
            r.detail,
        );
        out.write(Topic::Events, ns, &LogMessage::new(ns, lvl, &text))
    }
}

/// The log level and the word for a segment's outcome: converged is INFO, a spent step budget
/// WARNING, an abort ERROR.
pub(crate) fn outcome_level(outcome: &Outcome) -> (u8, String) {
    match outcome {
        Outcome::Converged => (level::INFO, "converged".into()),
        Outcome::StepBudget => (level::WARNING, "ran out of steps".into()),
        Outcome::Aborted { reason } => (level::ERROR, format!("aborted ({reason})")),
    }
}

fn segment_name(segment: usize, segments: &[&'static str]) -> &'static str {
    segments.get(segment).copied().unwrap_or("unknown segment")
}

fn segment_label(segment: usize, segments: &[&str]) -> String {
    format!("segment {}/{}", segment + 1, segments.len())
}

/// The gripper's path so far, thinned to at most [`PATH_MAX_POINTS`].
#[derive(Default)]
struct GripperPath {
    points: Vec<Vector3<f64>>,
    /// The newest position when it is closer than [`PATH_SPACING`] to the last kept point.
    tail: Option<Vector3<f64>>,
}

impl GripperPath {
    fn add(&mut self, p: Vector3<f64>) {
        match self.points.last() {
            Some(last) if (p - last).norm() < PATH_SPACING => self.tail = Some(p),
            _ => {
                if self.points.len() >= PATH_MAX_POINTS {
                    // Keep every other point; the first stays.
                    let mut i = 0;
                    self.points.retain(|_| {
                        i += 1;
                        i % 2 == 1
                    });
                }
                self.points.push(p);
                self.tail = None;
            }
        }
    }

    /// The path so far, then each of the `desired` paths, as line strips of one entity.
    fn message(&self, ns: u64, desired: &[Vec<Vector3<f64>>]) -> SceneUpdate {
        let traced = Line {
            kind: LINE_STRIP,
            pose: PoseMsg::from(&Pose::identity()),
            thickness: 0.004,
            scale_invariant: false,
            points: self
                .points
                .iter()
                .chain(self.tail.iter())
                .map(Vec3::from)
                .collect(),
            color: PATH_COLOR,
            colors: [],
            indices: [],
        };
        let lines = std::iter::once(traced)
            .chain(desired.iter().map(|points| Line {
                kind: LINE_STRIP,
                pose: PoseMsg::from(&Pose::identity()),
                thickness: 0.002,
                scale_invariant: false,
                points: points.iter().map(Vec3::from).collect(),
                color: DESIRED_COLOR,
                colors: [],
                indices: [],
            }))
            .collect();
        SceneUpdate::one(SceneEntity::new(ns, "gripper_path", false).lines(lines))
    }
}

/// The transforms of the arm's chain at one tick: `base_link` → `base`, `base` → the links
/// (DH frames, each in its parent), `tool0` and `gripper`.
fn chain(frames: &[Pose; 6], ns: u64) -> Vec<FrameTransform> {
    let mut tf = Vec::with_capacity(9 + 5);
    tf.push(FrameTransform::new(
        ns,
        "base_link",
        "base",
        &base_in_base_link(),
    ));
    let mut parent = ("base", Pose::identity());
    for (name, frame) in LINKS.iter().zip(frames) {
        let local = parent.1.inverse() * frame;
        tf.push(FrameTransform::new(ns, parent.0, name, &local));
        parent = (name, *frame);
    }
    tf.push(FrameTransform::new(
        ns,
        "wrist_3_link",
        "tool0",
        &Pose::identity(),
    ));
    tf.push(FrameTransform::new(
        ns,
        "tool0",
        "gripper",
        &gripper_in_tool0(),
    ));
    tf
}

/// Colours of the drawing.
const LINK_COLOR: Rgba = Rgba::new(0.55, 0.65, 0.75, 1.0);
const JOINT_COLOR: Rgba = Rgba::new(0.2, 0.25, 0.3, 1.0);
const TIP_COLOR: Rgba = Rgba::new(1.0, 0.55, 0.0, 1.0);
const PATH_COLOR: Rgba = Rgba::new(1.0, 0.55, 0.0, 1.0);
const DESIRED_COLOR: Rgba = Rgba::new(0.1, 0.45, 0.85, 0.8);

/// The arm at one tick: a sphere at the base, at each DH frame's origin and at the gripper, and
/// a cylinder between each consecutive pair, in `base`.
fn arm(frames: &[Pose; 6], ns: u64) -> SceneUpdate {
    // Diameters of the segments from the base up to the gripper (m).
    const DIAMETERS: [f64; 7] = [0.10, 0.09, 0.075, 0.065, 0.06, 0.06, 0.035];
    let gripper = gripper_pose(&frames[5]);
    let points: Vec<Vector3<f64>> = std::iter::once(Vector3::zeros())
        .chain(frames.iter().map(|f| f.translation.vector))
        .chain(std::iter::once(gripper.translation.vector))
        .collect();
    let mut cylinders = Vec::with_capacity(DIAMETERS.len());
    for (i, pair) in points.windows(2).enumerate() {
        let (a, b) = (pair[0], pair[1]);
        let length = (b - a).norm();
        if length < 1e-9 {
            continue;
        }
        let axis = (b - a) / length;
        let rotation =
            UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
        let d = DIAMETERS[i.min(DIAMETERS.len() - 1)];
        cylinders.push(Cylinder {
            pose: PoseMsg {
                position: Vec3::from(&((a + b) / 2.0)),
                orientation: Quat::from(&rotation),
            },
            size: Vec3 {
                x: d,
                y: d,
                z: length,
            },
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: if i + 1 == DIAMETERS.len() {
                TIP_COLOR
            } else {
                LINK_COLOR
            },
        });
    }
    let spheres = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let last = i + 1 == points.len();
            let d = if last {
                0.04
            } else {
                1.2 * DIAMETERS[i.min(DIAMETERS.len() - 1)]
            };
            Sphere {
                pose: PoseMsg {
                    position: Vec3::from(p),
                    orientation: Quat::from(&UnitQuaternion::identity()),
                },
                size: Vec3 { x: d, y: d, z: d },
                color: if last { TIP_COLOR } else { JOINT_COLOR },
            }
        })
        .collect();
    SceneUpdate::one(
        SceneEntity::new(ns, "arm", true)
            .spheres(spheres)
            .cylinders(cylinders),
    )
}

/// The goal gripper poses in `base`, in the order of the goal frames.
fn targets(goals: &[(&'static str, Pose)]) -> PosesInFrame {
    PosesInFrame {
        timestamp: Time::of(0),
        frame_id: "base",
        poses: goals.iter().map(|(_, g)| PoseMsg::from(g)).collect(),
    }
}

/// The flat state of one tick.
fn state<'a>(s: &TaskStep, ns: u64, segment_name: &'static str, method: &'a str) -> State<'a> {
    let st = &s.step;
    let joints = |q: &ur5_core::Joints| std::array::from_fn(|i| q[i]);
    State {
        timestamp: Time::of(ns),
        t: st.t,
        q: joints(&st.q),
        qd: joints(&st.qd),
        pos_error: st.d_r3,
        rot_error: st.xi.w.norm(),
        d_so3: st.d_so3,
        d_r3: st.d_r3,
        sigma_min: st.manipulability.sigma_min,
        inverse_condition: st.manipulability.inverse_condition,
        det: st.manipulability.det,
        segment: s.segment,
        segment_name,
        method,
    }
}

// The messages. Their fields, in order, are the schemas' (see [`schema`]); lists of primitives
// this log does not use are always empty (`[(); 0]` serialises as `[]`).

/// `time` and `duration`: whole seconds and nanoseconds.
#[derive(Debug, Clone, Copy, Serialize)]
struct Time {
    sec: u64,
    nsec: u64,
}

impl Time {
    fn of(ns: u64) -> Self {
        Self {
            sec: ns / 1_000_000_000,
            nsec: ns % 1_000_000_000,
        }
    }
}

/// `foxglove.Vector3` and `foxglove.Point3`.
#[derive(Debug, Clone, Copy, Serialize)]
struct Vec3 {
    x: f64,
    y: f64,
    z: f64,
}

impl From<&Vector3<f64>> for Vec3 {
    fn from(v: &Vector3<f64>) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

/// `foxglove.Quaternion`, w always written.
#[derive(Debug, Clone, Copy, Serialize)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

impl From<&UnitQuaternion<f64>> for Quat {
    fn from(q: &UnitQuaternion<f64>) -> Self {
        Self {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

/// `foxglove.Pose`.
#[derive(Debug, Clone, Copy, Serialize)]
struct PoseMsg {
    position: Vec3,
    orientation: Quat,
}

impl From<&Pose> for PoseMsg {
    fn from(g: &Pose) -> Self {
        Self {
            position: Vec3::from(&g.translation.vector),
            orientation: Quat::from(&UnitQuaternion::from_rotation_matrix(&g.rotation)),
        }
    }
}

/// `foxglove.Color`.
#[derive(Debug, Clone, Copy, Serialize)]
struct Rgba {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

impl Rgba {
    const fn new(r: f64, g: f64, b: f64, a: f64) -> Self {
        Self { r, g, b, a }
    }
}

/// `foxglove.FrameTransform`.
#[derive(Debug, Serialize)]
struct FrameTransform {
    timestamp: Time,
    parent_frame_id: &'static str,
    child_frame_id: &'static str,
    translation: Vec3,
    rotation: Quat,
}

impl FrameTransform {
    fn new(ns: u64, parent: &'static str, child: &'static str, pose: &Pose) -> Self {
        let p = PoseMsg::from(pose);
        Self {
            timestamp: Time::of(ns),
            parent_frame_id: parent,
            child_frame_id: child,
            translation: p.position,
            rotation: p.orientation,
        }
    }
}

/// `foxglove.FrameTransforms`.
#[derive(Debug, Serialize)]
struct FrameTransforms<'a> {
    transforms: &'a [FrameTransform],
}

/// `foxglove.SpherePrimitive`.
#[derive(Debug, Serialize)]
struct Sphere {
    pose: PoseMsg,
    size: Vec3,
    color: Rgba,
}

/// `foxglove.CylinderPrimitive`.
#[derive(Debug, Serialize)]
struct Cylinder {
    pose: PoseMsg,
    size: Vec3,
    bottom_scale: f64,
    top_scale: f64,
    color: Rgba,
}

/// `foxglove.LineType` LINE_STRIP.
const LINE_STRIP: u8 = 0;

/// `foxglove.LinePrimitive`.
#[derive(Debug, Serialize)]
struct Line {
    #[serde(rename = "type")]
    kind: u8,
    pose: PoseMsg,
    thickness: f64,
    scale_invariant: bool,
    points: Vec<Vec3>,
    color: Rgba,
    colors: [(); 0],
    indices: [(); 0],
}

/// `foxglove.SceneEntity` in `base`, with spheres, cylinders and lines only.
#[derive(Debug, Serialize)]
struct SceneEntity {
    timestamp: Time,
    frame_id: &'static str,
    id: &'static str,
    lifetime: Time,
    frame_locked: bool,
    metadata: [(); 0],
    arrows: [(); 0],
    cubes: [(); 0],
    spheres: Vec<Sphere>,
    cylinders: Vec<Cylinder>,
    lines: Vec<Line>,
    triangles: [(); 0],
    texts: [(); 0],
    models: [(); 0],
}

impl SceneEntity {
    /// An empty entity shown until it is replaced (lifetime zero).
    fn new(ns: u64, id: &'static str, frame_locked: bool) -> Self {
        Self {
            timestamp: Time::of(ns),
            frame_id: "base",
            id,
            lifetime: Time::of(0),
            frame_locked,
            metadata: [],
            arrows: [],
            cubes: [],
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: [],
            texts: [],
            models: [],
        }
    }

    fn spheres(self, spheres: Vec<Sphere>) -> Self {
        Self { spheres, ..self }
    }

    fn cylinders(self, cylinders: Vec<Cylinder>) -> Self {
        Self { cylinders, ..self }
    }

    fn lines(self, lines: Vec<Line>) -> Self {
        Self { lines, ..self }
    }
}

/// `foxglove.SceneUpdate` of one entity.
#[derive(Debug, Serialize)]
struct SceneUpdate {
    deletions: [(); 0],
    entities: [SceneEntity; 1],
}

impl SceneUpdate {
    fn one(entity: SceneEntity) -> Self {
        Self {
            deletions: [],
            entities: [entity],
        }
    }
}

/// `foxglove.PosesInFrame`.
#[derive(Debug, Serialize)]
struct PosesInFrame {
    timestamp: Time,
    frame_id: &'static str,
    poses: Vec<PoseMsg>,
}

/// `ur5.State`.
#[derive(Debug, Serialize)]
struct State<'a> {
    timestamp: Time,
    t: f64,
    q: [f64; 6],
    qd: [f64; 6],
    pos_error: f64,
    rot_error: f64,
    d_so3: f64,
    d_r3: f64,
    sigma_min: f64,
    inverse_condition: f64,
    det: f64,
    segment: usize,
    segment_name: &'static str,
    method: &'a str,
}

/// `foxglove.Log`, from `ur5` with no source location (empty file, line 0).
#[derive(Debug, Serialize)]
struct LogMessage<'a> {
    timestamp: Time,
    level: u8,
    message: &'a str,
    name: &'static str,
    file: &'static str,
    line: u32,
}

impl<'a> LogMessage<'a> {
    fn new(ns: u64, level: u8, message: &'a str) -> Self {
        Self {
            timestamp: Time::of(ns),
            level,
            message,
            name: "ur5",
            file: "",
            line: 0,
        }
    }
}

/// Seconds of simulation time as nanoseconds; refuses a negative, non-finite or too large time
/// (timestamps hold u32 seconds).
fn secs_to_ns(t: f64) -> Result<u64, LogError> {
    if t.is_finite() && (0.0..f64::from(u32::MAX)).contains(&t) {
        Ok((t * 1e9).round() as u64)
    } else {
        Err(LogError::Time(t))
    }
}

/// The JSON Schemas, written from Foxglove's published message definitions: every field of a
/// definition is a property and is required.
mod schema {
    use serde_json::{Map, Value, json};

    /// An object whose every field is required.
    fn object(title: &str, description: &str, fields: Vec<(&str, Value)>) -> Value {
        let required: Vec<&str> = fields.iter().map(|(k, _)| *k).collect();
        let properties: Map<String, Value> =
            fields.into_iter().map(|(k, v)| (k.to_owned(), v)).collect();
        json!({
            "title": title,
            "description": description,
            "type": "object",
            "properties": properties,
            "required": required,
        })
    }

    fn described(mut v: Value, description: &str) -> Value {
        v["description"] = json!(description);
        v
    }

    fn number(description: &str) -> Value {
        json!({ "type": "number", "description": description })
    }

    fn string(description: &str) -> Value {
        json!({ "type": "string", "description": description })
    }

    fn boolean(description: &str) -> Value {
        json!({ "type": "boolean", "description": description })
    }

    fn array(items: Value, description: &str) -> Value {
        json!({ "type": "array", "items": items, "description": description })
    }

    fn enumeration(title: &str, description: &str, values: &[(&str, u8)]) -> Value {
        let one_of: Vec<Value> = values
            .iter()
            .map(|(name, v)| json!({ "title": name, "const": v }))
            .collect();
        json!({ "title": title, "description": description, "oneOf": one_of })
    }

    fn time(description: &str) -> Value {
        object(
            "time",
            description,
            vec![
                ("sec", json!({ "type": "integer", "minimum": 0 })),
                (
                    "nsec",
                    json!({ "type": "integer", "minimum": 0, "maximum": 999_999_999 }),
                ),
            ],
        )
    }

    fn duration(description: &str) -> Value {
        object(
            "duration",
            description,
            vec![
                ("sec", json!({ "type": "integer" })),
                (
                    "nsec",
                    json!({ "type": "integer", "minimum": 0, "maximum": 999_999_999 }),
                ),
            ],
        )
    }

    fn vector3(description: &str) -> Value {
        object(
            "foxglove.Vector3",
            description,
            vec![
                ("x", number("x coordinate length")),
                ("y", number("y coordinate length")),
                ("z", number("z coordinate length")),
            ],
        )
    }

    fn point3() -> Value {
        object(
            "foxglove.Point3",
            "A position in 3D space",
            vec![
                ("x", number("x coordinate position")),
                ("y", number("y coordinate position")),
                ("z", number("z coordinate position")),
            ],
        )
    }

    fn quaternion(description: &str) -> Value {
        object(
            "foxglove.Quaternion",
            description,
            vec![
                ("x", number("x value")),
                ("y", number("y value")),
                ("z", number("z value")),
                ("w", number("w value")),
            ],
        )
    }

    fn pose(description: &str) -> Value {
        object(
            "foxglove.Pose",
            description,
            vec![
                ("position", vector3("Position in 3D space")),
                ("orientation", quaternion("Orientation in 3D space")),
            ],
        )
    }

    fn color(description: &str) -> Value {
        object(
            "foxglove.Color",
            description,
            vec![
                ("r", number("Red, 0 to 1")),
                ("g", number("Green, 0 to 1")),
                ("b", number("Blue, 0 to 1")),
                ("a", number("Alpha, 0 to 1")),
            ],
        )
    }

    fn indices(description: &str) -> Value {
        array(json!({ "type": "integer", "minimum": 0 }), description)
    }

    /// `foxglove.FrameTransforms`.
    pub(super) fn frame_transforms() -> Value {
        let transform = object(
            "foxglove.FrameTransform",
            "The pose of a child frame in its parent frame",
            vec![
                ("timestamp", time("Time of the transform")),
                ("parent_frame_id", string("Parent frame")),
                ("child_frame_id", string("Child frame")),
                (
                    "translation",
                    vector3("Position of the child's origin in the parent"),
                ),
                (
                    "rotation",
                    quaternion("Orientation of the child in the parent"),
                ),
            ],
        );
        object(
            "foxglove.FrameTransforms",
            "Transforms between frames",
            vec![("transforms", array(transform, "The transforms"))],
        )
    }

    /// `foxglove.PosesInFrame`.
    pub(super) fn poses_in_frame() -> Value {
        object(
            "foxglove.PosesInFrame",
            "Timestamped poses in one frame",
            vec![
                ("timestamp", time("Time of the poses")),
                ("frame_id", string("Frame the poses are given in")),
                ("poses", array(pose("A pose"), "The poses")),
            ],
        )
    }

    /// `foxglove.Log`.
    pub(super) fn log() -> Value {
        object(
            "foxglove.Log",
            "A log message",
            vec![
                ("timestamp", time("Time of the message")),
                (
                    "level",
                    enumeration(
                        "foxglove.LogLevel",
                        "Log level",
                        &[
                            ("UNKNOWN", 0),
                            ("DEBUG", 1),
                            ("INFO", 2),
                            ("WARNING", 3),
                            ("ERROR", 4),
                            ("FATAL", 5),
                        ],
                    ),
                ),
                ("message", string("The message")),
                ("name", string("Process or node name")),
                ("file", string("Source file")),
                (
                    "line",
                    json!({ "type": "integer", "minimum": 0, "description": "Line in the file" }),
                ),
            ],
        )
    }

    /// `foxglove.SceneUpdate`.
    pub(super) fn scene_update() -> Value {
        let arrow = object(
            "foxglove.ArrowPrimitive",
            "An arrow",
            vec![
                (
                    "pose",
                    pose("Tail and orientation; identity points along +x"),
                ),
                ("shaft_length", number("Shaft length")),
                ("shaft_diameter", number("Shaft diameter")),
                ("head_length", number("Head length")),
                ("head_diameter", number("Head diameter")),
                ("color", color("Colour")),
            ],
        );
        let cube = object(
            "foxglove.CubePrimitive",
            "A cube or rectangular box",
            vec![
                ("pose", pose("Centre and orientation")),
                ("size", vector3("Size along each axis")),
                ("color", color("Colour")),
            ],
        );
        let sphere = object(
            "foxglove.SpherePrimitive",
            "A sphere or ellipsoid",
            vec![
                ("pose", pose("Centre and orientation")),
                ("size", vector3("Diameter along each axis")),
                ("color", color("Colour")),
            ],
        );
        let cylinder = object(
            "foxglove.CylinderPrimitive",
            "A cylinder, elliptic cylinder or truncated cone",
            vec![
                ("pose", pose("Centre and orientation; the axis is local z")),
                ("size", vector3("Size of the bounding box")),
                (
                    "bottom_scale",
                    number("Bottom face diameter over the box's, 0 to 1"),
                ),
                (
                    "top_scale",
                    number("Top face diameter over the box's, 0 to 1"),
                ),
                ("color", color("Colour")),
            ],
        );
        let line = object(
            "foxglove.LinePrimitive",
            "Points joined by lines",
            vec![
                (
                    "type",
                    enumeration(
                        "foxglove.LineType",
                        "How the points are joined",
                        &[("LINE_STRIP", 0), ("LINE_LOOP", 1), ("LINE_LIST", 2)],
                    ),
                ),
                ("pose", pose("Origin of the points")),
                ("thickness", number("Line thickness")),
                (
                    "scale_invariant",
                    boolean("Thickness in screen pixels (true) or in world units (false)"),
                ),
                ("points", array(point3(), "Points along the line")),
                (
                    "color",
                    color("Colour of the whole line, unless `colors` is given"),
                ),
                (
                    "colors",
                    array(color("A colour"), "Per-point colours, or empty"),
                ),
                ("indices", indices("Indices into `points`, or empty")),
            ],
        );
        let triangles = object(
            "foxglove.TriangleListPrimitive",
            "Triangles",
            vec![
                ("pose", pose("Origin of the points")),
                ("points", array(point3(), "Vertices, taken three at a time")),
                (
                    "color",
                    color("Colour of the whole shape, unless `colors` is given"),
                ),
                (
                    "colors",
                    array(color("A colour"), "Per-vertex colours, or empty"),
                ),
                ("indices", indices("Indices into `points`, or empty")),
            ],
        );
        let text = object(
            "foxglove.TextPrimitive",
            "A text label",
            vec![
                ("pose", pose("Centre and orientation of the text")),
                (
                    "billboard",
                    boolean("Whether the text always faces the camera"),
                ),
                ("font_size", number("Height of a line of text")),
                (
                    "scale_invariant",
                    boolean("Font size in screen pixels (true) or in world units (false)"),
                ),
                ("color", color("Colour")),
                ("text", string("The text")),
            ],
        );
        let model = object(
            "foxglove.ModelPrimitive",
            "A 3D model from a URL or embedded data",
            vec![
                ("pose", pose("Origin of the model")),
                ("scale", vector3("Scale along each axis")),
                ("color", color("Colour, used with `override_color`")),
                (
                    "override_color",
                    boolean("Whether `color` replaces the model's materials"),
                ),
                ("url", string("URL of the model file, or empty")),
                ("media_type", string("Media type of the embedded data")),
                (
                    "data",
                    json!({
                        "type": "string",
                        "contentEncoding": "base64",
                        "description": "Embedded model, or empty",
                    }),
                ),
            ],
        );
        let key_value = object(
            "foxglove.KeyValuePair",
            "A key and its value",
            vec![("key", string("Key")), ("value", string("Value"))],
        );
        let entity = object(
            "foxglove.SceneEntity",
            "A visual element of a 3D scene, made of primitives in one frame",
            vec![
                ("timestamp", time("Time of the entity")),
                ("frame_id", string("Frame of reference")),
                (
                    "id",
                    string("Identifier; an entity replaces the previous one with the same id"),
                ),
                (
                    "lifetime",
                    duration("How long the entity is shown; zero: until replaced or deleted"),
                ),
                (
                    "frame_locked",
                    boolean("Whether the entity follows its frame (true) or stays fixed (false)"),
                ),
                ("metadata", array(key_value, "User metadata")),
                ("arrows", array(arrow, "Arrows")),
                ("cubes", array(cube, "Cubes")),
                ("spheres", array(sphere, "Spheres")),
                ("cylinders", array(cylinder, "Cylinders")),
                ("lines", array(line, "Lines")),
                ("triangles", array(triangles, "Triangle lists")),
                ("texts", array(text, "Texts")),
                ("models", array(model, "Models")),
            ],
        );
        let deletion = object(
            "foxglove.SceneEntityDeletion",
            "Removes entities shown before",
            vec![
                (
                    "timestamp",
                    time("Only matching entities older than this are deleted"),
                ),
                (
                    "type",
                    enumeration(
                        "foxglove.SceneEntityDeletionType",
                        "What to delete",
                        &[("MATCHING_ID", 0), ("ALL", 1)],
                    ),
                ),
                ("id", string("The id to delete, for MATCHING_ID")),
            ],
        );
        object(
            "foxglove.SceneUpdate",
            "Entities of a 3D scene to delete, add or replace",
            vec![
                ("deletions", array(deletion, "Entities to delete")),
                ("entities", array(entity, "Entities to add or replace")),
            ],
        )
    }

    /// `ur5.State`: one control tick, flat for plotting.
    pub(super) fn state() -> Value {
        let joints = |d: &str| {
            described(
                json!({ "type": "array", "items": { "type": "number" }, "minItems": 6, "maxItems": 6 }),
                d,
            )
        };
        object(
            "ur5.State",
            "One control tick of a run",
            vec![
                ("timestamp", time("Simulation time of the tick")),
                (
                    "t",
                    number("Simulation time from the start of the task (s)"),
                ),
                ("q", joints("Joint angles (rad)")),
                ("qd", joints("Joint velocities over the tick (rad/s)")),
                (
                    "pos_error",
                    number("Position error of tool0 to the segment's goal, d_R3 (m)"),
                ),
                (
                    "rot_error",
                    number("Rotation error angle of tool0 to the segment's goal, |omega| (rad)"),
                ),
                ("d_so3", number("d_SO3 of tool0 to the segment's goal")),
                ("d_r3", number("d_R3 of tool0 to the segment's goal (m)")),
                (
                    "sigma_min",
                    number("Smallest singular value of the body Jacobian"),
                ),
                (
                    "inverse_condition",
                    number("Inverse condition number of the body Jacobian"),
                ),
                ("det", number("|det| of the body Jacobian")),
                (
                    "segment",
                    json!({ "type": "integer", "minimum": 0, "description": "Segment index" }),
                ),
                ("segment_name", string("Segment name")),
                ("method", string("How the arm is driven: ik, rr, tj or dls")),
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;
    use std::ffi::OsString;
    use std::io::Cursor;

    use serde_json::json;
    use ur5_core::control::Method;
    use ur5_core::control::{AbortReason, Finish};
    use ur5_core::nalgebra::{Quaternion, Translation3};
    use ur5_core::task::{MovePlace, OUTLINE_SEGMENT, SEGMENTS, TRACE_SEGMENTS};

    use super::*;
    use crate::fixtures::{MovePlaceRun, TraceRun, default_run, trace_run};

    impl MovePlaceRun {
        /// The log, written to memory.
        fn bytes(&self) -> Vec<u8> {
            write_mcap_to(
                Cursor::new(Vec::new()),
                &self.log(),
                &self.steps,
                &self.reports,
            )
            .expect("the log is written")
            .into_inner()
        }

        fn end_ns(&self) -> u64 {
            secs_to_ns(self.steps.last().expect("steps").step.t).expect("a time")
        }
    }

    /// One message read back.
    struct Read {
        topic: String,
        log_time: u64,
        sequence: u32,
        value: Value,
    }

    /// A channel read back: schema name, schema encoding, schema, message encoding.
    type Channel = (String, String, Value, String);

    /// Every message in file order, and each topic's channel.
    fn read(bytes: &[u8]) -> (Vec<Read>, HashMap<String, Channel>) {
        let mut messages = Vec::new();
        let mut channels = HashMap::new();
        for m in mcap::MessageStream::new(bytes).expect("an MCAP file") {
            let m = m.expect("a message");
            let schema = m
                .channel
                .schema
                .as_ref()
                .expect("every channel has a schema");
            let schema_json: Value =
                serde_json::from_slice(&schema.data).expect("the schema is JSON");
            channels.insert(
                m.channel.topic.clone(),
                (
                    schema.name.clone(),
                    schema.encoding.clone(),
                    schema_json,
                    m.channel.message_encoding.clone(),
                ),
            );
            messages.push(Read {
                topic: m.channel.topic.clone(),
                log_time: m.log_time,
                sequence: m.sequence,
                value: serde_json::from_slice(&m.data).expect("the message is JSON"),
            });
        }
        (messages, channels)
    }

    fn of<'a>(messages: &'a [Read], topic: &str) -> Vec<&'a Read> {
        messages.iter().filter(|m| m.topic == topic).collect()
    }

    /// Checks `v` against the subset of JSON Schema the schemas use: type, required,
    /// properties (no others allowed, to catch a misspelt field), items, minItems/maxItems,
    /// oneOf of consts, minimum/maximum.
    fn validate(schema: &Value, v: &Value, at: &str) -> Result<(), String> {
        if let Some(options) = schema.get("oneOf").and_then(Value::as_array) {
            let matching = options.iter().filter(|o| o.get("const") == Some(v)).count();
            if matching != 1 {
                return Err(format!("{at}: {v} is not one of the enumeration's values"));
            }
        }
        if let Some(t) = schema.get("type").and_then(Value::as_str) {
            let ok = match t {
                "object" => v.is_object(),
                "array" => v.is_array(),
                "string" => v.is_string(),
                "boolean" => v.is_boolean(),
                "integer" => v.is_u64() || v.is_i64(),
                "number" => v.as_f64().is_some_and(f64::is_finite),
                other => return Err(format!("{at}: unknown type {other} in the schema")),
            };
            if !ok {
                return Err(format!("{at}: {v} is not of type {t}"));
            }
        }
        if let Some(x) = v.as_f64() {
            if let Some(min) = schema.get("minimum").and_then(Value::as_f64)
                && x < min
            {
                return Err(format!("{at}: {x} is below {min}"));
            }
            if let Some(max) = schema.get("maximum").and_then(Value::as_f64)
                && x > max
            {
                return Err(format!("{at}: {x} is above {max}"));
            }
        }
        if let Some(object) = v.as_object() {
            let properties = schema.get("properties").and_then(Value::as_object);
            for key in schema
                .get("required")
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
            {
                let key = key.as_str().expect("required keys are strings");
                if !object.contains_key(key) {
                    return Err(format!("{at}: the required field {key} is missing"));
                }
            }
            if let Some(properties) = properties {
                for (key, value) in object {
                    let sub = properties
                        .get(key)
                        .ok_or_else(|| format!("{at}: {key} is not a field of the schema"))?;
                    validate(sub, value, &format!("{at}.{key}"))?;
                }
            }
        }
        if let Some(items) = v.as_array() {
            let len = items.len() as u64;
            if let Some(n) = schema.get("minItems").and_then(Value::as_u64)
                && len < n
            {
                return Err(format!("{at}: {len} items, fewer than {n}"));
            }
            if let Some(n) = schema.get("maxItems").and_then(Value::as_u64)
                && len > n
            {
                return Err(format!("{at}: {len} items, more than {n}"));
            }
            if let Some(item) = schema.get("items") {
                for (i, x) in items.iter().enumerate() {
                    validate(item, x, &format!("{at}[{i}]"))?;
                }
            }
        }
        Ok(())
    }

    /// Every object schema lists every one of its fields as required.
    fn every_field_required(schema: &Value, at: &str) {
        if let Some(properties) = schema.get("properties").and_then(Value::as_object) {
            let mut required: Vec<&str> = schema["required"]
                .as_array()
                .expect("a required list")
                .iter()
                .filter_map(Value::as_str)
                .collect();
            let mut fields: Vec<&str> = properties.keys().map(String::as_str).collect();
            required.sort_unstable();
            fields.sort_unstable();
            assert_eq!(required, fields, "{at}");
            for (k, sub) in properties {
                every_field_required(sub, &format!("{at}.{k}"));
            }
        }
        if let Some(items) = schema.get("items") {
            every_field_required(items, &format!("{at}[]"));
        }
    }

    /// Every `timestamp` in a message, as ns.
    fn timestamps(v: &Value, out: &mut Vec<u64>) {
        match v {
            Value::Object(map) => {
                for (k, x) in map {
                    if k == "timestamp" {
                        let sec = x["sec"].as_u64().expect("sec");
                        let nsec = x["nsec"].as_u64().expect("nsec");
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

    /// Every `rotation` and `orientation` is a unit quaternion with all four of x, y, z, w;
    /// returns how many there are.
    fn check_quaternions(v: &Value) -> usize {
        match v {
            Value::Object(map) => map
                .iter()
                .map(|(k, x)| {
                    if k == "rotation" || k == "orientation" {
                        let c: Vec<f64> = ["x", "y", "z", "w"]
                            .iter()
                            .map(|c| x[c].as_f64().unwrap_or_else(|| panic!("{k} has no {c}")))
                            .collect();
                        let norm = c.iter().map(|c| c * c).sum::<f64>().sqrt();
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
        let c = |v: &Value, k: &str| v[k].as_f64().expect("a number");
        let q = UnitQuaternion::from_quaternion(Quaternion::new(
            c(rotation, "w"),
            c(rotation, "x"),
            c(rotation, "y"),
            c(rotation, "z"),
        ));
        Pose::from_parts(
            Translation3::new(
                c(translation, "x"),
                c(translation, "y"),
                c(translation, "z"),
            ),
            q.to_rotation_matrix(),
        )
    }

    /// The pose of `frame` in `root` through a `/tf` message's transforms.
    fn lookup(tf: &Value, root: &str, frame: &str) -> Pose {
        let parents: HashMap<&str, (&str, Pose)> = tf["transforms"]
            .as_array()
            .expect("transforms")
            .iter()
            .map(|t| {
                (
                    t["child_frame_id"].as_str().expect("a child"),
                    (
                        t["parent_frame_id"].as_str().expect("a parent"),
                        pose_of(&t["translation"], &t["rotation"]),
                    ),
                )
            })
            .collect();
        let (mut g, mut at) = (Pose::identity(), frame);
        while at != root {
            let (parent, local) = parents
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

    #[test]
    fn schemas_are_named_and_encoded_for_foxglove() {
        assert_schemas(&default_run().bytes());
    }

    /// The six channels with their Foxglove schema names and JSON encodings.
    fn assert_schemas(bytes: &[u8]) {
        let (_, channels) = read(bytes);
        let expected = [
            ("/tf", "foxglove.FrameTransforms"),
            ("/scene/arm", "foxglove.SceneUpdate"),
            ("/scene/path", "foxglove.SceneUpdate"),
            ("/targets", "foxglove.PosesInFrame"),
            ("/ur5/state", "ur5.State"),
            ("/events", "foxglove.Log"),
        ];
        assert_eq!(channels.len(), expected.len());
        for (topic, name) in expected {
            let (schema_name, encoding, schema, message_encoding) =
                channels.get(topic).unwrap_or_else(|| panic!("no {topic}"));
            assert_eq!(schema_name, name, "{topic}");
            assert_eq!(encoding, "jsonschema", "{topic}");
            assert_eq!(message_encoding, "json", "{topic}");
            assert_eq!(schema["title"], *name, "{topic}");
            assert_eq!(schema["type"], "object", "{topic}");
            every_field_required(schema, name);
        }
    }

    #[test]
    fn every_message_matches_its_schema_and_times_agree() {
        let last = assert_messages(&default_run().bytes());
        assert_eq!(last, default_run().end_ns());
    }

    /// Every message matches its schema, its timestamps are its log time, the log times never
    /// go backwards, the quaternions are unit ones and the sequence numbers count up; returns the
    /// last log time.
    fn assert_messages(bytes: &[u8]) -> u64 {
        let (messages, channels) = read(bytes);
        let mut last = 0;
        let mut quaternions = 0;
        let mut sequences: HashMap<&str, u32> = HashMap::new();
        for m in &messages {
            let schema = &channels[&m.topic].2;
            if let Err(e) = validate(schema, &m.value, &m.topic) {
                panic!("{e}");
            }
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
            let seq = sequences.entry(&m.topic).or_insert(0);
            assert_eq!(m.sequence, *seq, "{}: sequence numbers", m.topic);
            *seq += 1;
        }
        assert!(quaternions > messages.len());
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
        assert_eq!(count("/tf"), run.steps.len() + 1);
        assert_eq!(count("/targets"), 1);
        assert_eq!(run.reports.len(), SEGMENTS.len());
        assert_eq!(count("/events"), 2 * SEGMENTS.len());
        let arm = count("/scene/arm") as f64;
        assert!(
            arm <= end * ARM_RATE as f64 + 2.0 && arm >= end * ARM_RATE as f64 - 1.0,
            "{arm} arm drawings over {end} s"
        );
        let path = count("/scene/path") as f64;
        assert!(
            path <= end / PATH_PERIOD + 1.0 && path >= end / PATH_PERIOD - 1.0,
            "{path} path updates over {end} s"
        );
    }

    #[test]
    fn state_is_each_step() {
        // serde_json reads floats back to within an ulp or so (it writes them exactly).
        let same = |v: &Value, x: f64| {
            let y = v.as_f64().unwrap_or(f64::NAN);
            assert!((y - x).abs() <= 4.0 * f64::EPSILON * x.abs(), "{y} != {x}");
        };
        let run = default_run();
        let (messages, _) = read(&run.bytes());
        let states = of(&messages, "/ur5/state");
        for (m, s) in states.iter().zip(&run.steps) {
            let (v, st) = (&m.value, &s.step);
            assert_eq!(m.log_time, secs_to_ns(st.t).expect("a time"));
            same(&v["t"], st.t);
            for i in 0..6 {
                same(&v["q"][i], st.q[i]);
                same(&v["qd"][i], st.qd[i]);
            }
            same(&v["pos_error"], st.d_r3);
            same(&v["rot_error"], st.xi.w.norm());
            same(&v["d_so3"], st.d_so3);
            same(&v["d_r3"], st.d_r3);
            same(&v["sigma_min"], st.manipulability.sigma_min);
            same(&v["inverse_condition"], st.manipulability.inverse_condition);
            same(&v["det"], st.manipulability.det);
            assert_eq!(v["segment"].as_u64(), Some(s.segment as u64));
            assert_eq!(v["segment_name"], SEGMENTS[s.segment]);
            assert_eq!(v["method"], "rr");
        }
    }

    #[test]
    fn tf_chain_reproduces_the_kinematics() {
        let run = default_run();
        let (messages, _) = read(&run.bytes());
        let tf = of(&messages, "/tf");
        // At t = 0: the arm at home and the goal frames.
        let first = &tf[0].value;
        let home = run.robot.fk(&run.plan.home);
        assert_pose_eq(&lookup(first, "base", "tool0"), &home, "home tool0");
        for (name, i) in GOAL_FRAMES {
            assert_pose_eq(
                &lookup(first, "base", name),
                &run.plan.gripper_goals[i],
                name,
            );
        }
        assert_pose_eq(
            &lookup(first, "base_link", "base"),
            &base_in_base_link(),
            "base in base_link",
        );
        // Each tick, every link frame and the tool.
        for k in (0..run.steps.len())
            .step_by(97)
            .chain([run.steps.len() - 1])
        {
            let (msg, step) = (&tf[k + 1].value, &run.steps[k].step);
            let frames = run.robot.frames(&step.q);
            for (name, frame) in LINKS.iter().zip(&frames) {
                assert_pose_eq(&lookup(msg, "base", name), frame, name);
            }
            assert_pose_eq(&lookup(msg, "base", "tool0"), &step.pose, "tool0");
            assert_pose_eq(
                &lookup(msg, "base", "gripper"),
                &gripper_pose(&step.pose),
                "gripper",
            );
            assert_pose_eq(
                &lookup(msg, "base_link", "gripper"),
                &(base_in_base_link() * gripper_pose(&step.pose)),
                "gripper in base_link",
            );
        }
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
        let p = Vector3::new(
            tip["x"].as_f64().unwrap_or(f64::NAN),
            tip["y"].as_f64().unwrap_or(f64::NAN),
            tip["z"].as_f64().unwrap_or(f64::NAN),
        );
        assert!((p - gripper).norm() < 1e-12);
        // A cylinder's local z spans its two joints: centre ± length/2 along it.
        let frames = run.robot.frames(&step.q);
        let c = &cylinders[2];
        let g = pose_of(&c["pose"]["position"], &c["pose"]["orientation"]);
        let half = c["size"]["z"].as_f64().expect("a length") / 2.0;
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
            assert_eq!(line["type"], 0);
            let n = line["points"].as_array().expect("points").len();
            assert!(n <= PATH_MAX_POINTS + 1);
            assert!(n >= previous, "the path grows until it is thinned");
            previous = n;
        }
        let last = path.last().expect("path updates");
        assert_eq!(last.log_time, run.end_ns());
        let points = last.value["entities"][0]["lines"][0]["points"]
            .as_array()
            .expect("points");
        let end = points.last().expect("a point");
        let gripper = gripper_pose(&run.steps.last().expect("steps").step.pose)
            .translation
            .vector;
        assert!((end["x"].as_f64().unwrap_or(f64::NAN) - gripper.x).abs() < 1e-12);
        assert!((end["z"].as_f64().unwrap_or(f64::NAN) - gripper.z).abs() < 1e-12);
    }

    #[test]
    fn a_long_path_is_thinned_to_the_cap() {
        let mut path = GripperPath::default();
        for i in 0..10 * PATH_MAX_POINTS {
            path.add(Vector3::new(i as f64 * 2.0 * PATH_SPACING, 0.0, 0.0));
            assert!(path.points.len() <= PATH_MAX_POINTS);
        }
        assert!(path.points.len() > PATH_MAX_POINTS / 2);
        assert_eq!(path.points[0], Vector3::zeros());
        // Positions closer than the spacing only move the tail.
        let mut path = GripperPath::default();
        path.add(Vector3::zeros());
        path.add(Vector3::new(PATH_SPACING / 2.0, 0.0, 0.0));
        assert_eq!(path.points.len(), 1);
        assert_eq!(
            serde_json::to_value(path.message(0, &[])).expect("JSON")["entities"][0]["lines"][0]["points"]
                .as_array()
                .map(Vec::len),
            Some(2)
        );
    }

    #[test]
    fn targets_are_the_goal_gripper_poses() {
        let run = default_run();
        let (messages, _) = read(&run.bytes());
        let targets = of(&messages, "/targets");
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
            assert!(message(open).contains("started") && message(open).contains(name));
            assert!(message(close).contains("converged") && message(close).contains(name));
            for m in pair {
                assert_eq!(m.value["level"], level::INFO);
                assert_eq!(m.value["name"], "ur5");
            }
            start = end;
        }
    }

    #[test]
    fn outcome_levels_follow_foxglove() {
        assert_eq!(outcome_level(&Outcome::Converged).0, 2);
        assert_eq!(outcome_level(&Outcome::StepBudget).0, 3);
        let aborted = Outcome::Aborted {
            reason: AbortReason::NonFinite,
        };
        assert_eq!(outcome_level(&aborted).0, 4);
        assert!(outcome_level(&aborted).1.contains("not finite"));
    }

    #[test]
    fn a_run_that_stops_early_is_logged_up_to_where_it_stopped() {
        let mut task = MovePlace::new(Method::ResolvedRate);
        task.settings.max_steps = 50;
        let run = MovePlaceRun::run(task);
        assert_eq!(run.reports.len(), 1);
        assert_eq!(run.reports[0].finish.outcome, Outcome::StepBudget);
        let (messages, channels) = read(&run.bytes());
        for m in &messages {
            validate(&channels[&m.topic].2, &m.value, &m.topic).expect("valid");
        }
        assert_eq!(of(&messages, "/ur5/state").len(), run.steps.len());
        let events = of(&messages, "/events");
        assert_eq!(events.len(), 2);
        assert_eq!(events[1].value["level"], level::WARNING);
        assert_eq!(events[1].log_time, run.end_ns());
    }

    #[test]
    fn a_reported_segment_without_steps_still_has_its_events() {
        let run = default_run();
        let mut reports = run.reports.clone();
        reports.truncate(2);
        reports[1] = SegmentReport {
            finish: Finish {
                outcome: Outcome::Aborted {
                    reason: AbortReason::NonFinite,
                },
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
        let bytes = write_mcap_to(Cursor::new(Vec::new()), &run.log(), &steps, &reports)
            .expect("written")
            .into_inner();
        let (messages, _) = read(&bytes);
        let events = of(&messages, "/events");
        let levels: Vec<&Value> = events.iter().map(|m| &m.value["level"]).collect();
        assert_eq!(levels, [&json!(2), &json!(2), &json!(2), &json!(4)]);
        let end = secs_to_ns(steps.last().expect("steps").step.t).expect("a time");
        assert!(events[1..].iter().all(|m| m.log_time == end));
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
        write_mcap(&path, &run.log(), &run.steps, &run.reports).expect("written");
        let names: Vec<OsString> = std::fs::read_dir(dir.path())
            .expect("listed")
            .map(|e| e.expect("an entry").file_name())
            .collect();
        assert_eq!(names, [OsString::from("run.mcap")]);
        assert_eq!(std::fs::read(&path).expect("read"), run.bytes());
        // Written again over the old file.
        write_mcap(&path, &run.log(), &run.steps[..10], &run.reports[..1]).expect("rewritten");
        let (messages, _) = read(&std::fs::read(&path).expect("read"));
        assert_eq!(of(&messages, "/ur5/state").len(), 10);
    }

    #[test]
    fn a_failed_write_leaves_nothing_behind() {
        let run = default_run();
        let dir = tempfile::tempdir().expect("a directory");
        // A directory that does not exist.
        let missing = dir.path().join("missing").join("run.mcap");
        let e = write_mcap(&missing, &run.log(), &run.steps, &run.reports);
        assert!(matches!(e, Err(LogError::Io(_))), "{e:?}");
        assert!(!missing.exists() && !dir.path().join("missing").exists());
        // A failure half way: a step time that is not a time, after a previous file.
        let path = dir.path().join("run.mcap");
        write_mcap(&path, &run.log(), &run.steps[..10], &run.reports[..1]).expect("written");
        let before = std::fs::read(&path).expect("read");
        let mut steps = run.steps[..100].to_vec();
        steps[50].step.t = f64::NAN;
        let e = write_mcap(&path, &run.log(), &steps, &run.reports);
        assert!(matches!(e, Err(LogError::Time(_))), "{e:?}");
        assert_eq!(std::fs::read(&path).expect("read"), before);
        let names: Vec<OsString> = std::fs::read_dir(dir.path())
            .expect("listed")
            .map(|e| e.expect("an entry").file_name())
            .collect();
        assert_eq!(names, [OsString::from("run.mcap")]);
        // A path that names no file.
        let e = write_mcap(Path::new("/"), &run.log(), &run.steps, &run.reports);
        assert!(matches!(e, Err(LogError::Path(_))), "{e:?}");
    }

    impl TraceRun {
        /// The log, written to memory.
        fn bytes(&self) -> Vec<u8> {
            write_trace_mcap_to(
                Cursor::new(Vec::new()),
                &self.log(),
                &self.steps,
                &self.report,
            )
            .expect("the log is written")
            .into_inner()
        }
    }

    /// The points of a line strip.
    fn points_of(line: &Value) -> Vec<Vector3<f64>> {
        let c = |p: &Value, k: &str| p[k].as_f64().unwrap_or(f64::NAN);
        line["points"]
            .as_array()
            .expect("points")
            .iter()
            .map(|p| Vector3::new(c(p, "x"), c(p, "y"), c(p, "z")))
            .collect()
    }

    #[test]
    fn a_trace_log_is_valid_with_the_outline_and_the_traced_path() {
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
        let tf = &of(&messages, "/tf")[0].value;
        let targets = of(&messages, "/targets");
        let poses = targets[0].value["poses"].as_array().expect("poses");
        assert_eq!(poses.len(), TRACE_GOAL_FRAMES.len());
        let first = gripper_pose(&run.plan.goals[1]);
        assert_pose_eq(&lookup(tf, "base", "first_point"), &first, "first point");
        assert_pose_eq(
            &lookup(tf, "base", "approach"),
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
        write_trace_mcap(&path, &run.log(), &run.steps, &run.report).expect("written");
        assert_eq!(std::fs::read(&path).expect("read"), run.bytes());
        let missing = dir.path().join("missing").join("trace.mcap");
        let e = write_trace_mcap(&missing, &run.log(), &run.steps, &run.report);
        assert!(matches!(e, Err(LogError::Io(_))), "{e:?}");
        assert_eq!(std::fs::read_dir(dir.path()).expect("listed").count(), 1);
    }
}
