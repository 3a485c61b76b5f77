//! The MCAP log of a run (move-and-place or trace), for Foxglove (and Lichtblick, its
//! open-source fork), written from the run's [`RunView`] through the Foxglove SDK.
//!
//! Every message is protobuf, its schema a file descriptor set embedded in the file (schema
//! encoding `protobuf`), as the SDK writes them: the Foxglove types are the SDK's own
//! (`foxglove::messages`), whose names the 3D panel picks its renderers by, and `/ur5/state` is
//! this module's [`State`] (schema `state.State`). A message's MCAP log time and its `timestamp`
//! are the simulation time of the tick (ns from the start of the task): the Plot panel's x axis
//! is log time. Chunks are lz4-compressed.
//!
//! | topic | schema | when |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | at t = 0 the whole tree (the arm at home, the fixed frames, the goal frames), then the links with each arm drawing |
//! | `/scene/arm` | `foxglove.SceneUpdate` | at t = 0 and at most [`ARM_RATE`] Hz of sim time, and the last tick |
//! | `/scene/path` | `foxglove.SceneUpdate` | every [`PATH_PERIOD`] s of sim time, and the last tick (and t = 0 with a desired path) |
//! | `/targets` | `foxglove.PosesInFrame` | once, at t = 0 |
//! | `/ur5/state` | `state.State` ([`State`], flat for plotting) | every tick |
//! | `/joint_states` | `foxglove.JointStates` | with each arm drawing: each joint's angle and speed under the robot's joint name |
//! | `/events` | `foxglove.Log` | each segment's start and end |
//!
//! Frames in `/tf`: `base_link` → `base` (Rz(π), [`base_in_base_link`]), then the arm's chain
//! `base` → `shoulder_link` → `upper_arm_link` → `forearm_link` → `wrist_1_link` →
//! `wrist_2_link` → `wrist_3_link` → `tool0` → `gripper`, each as the pose of the child in its
//! parent. The link frames are the DH frames of [`Robot::frames`]: DH frame i (1…6) is fixed to
//! the link that joint i turns, and is published under that link's URDF name; they are **not**
//! the URDF's link origins (there are no meshes to place). DH frame 6 is the flange, so `tool0`
//! coincides with `wrist_3_link` (identity), and `gripper` is `tool0` · the robot's tool ([`Robot::tool`], by default [`gripper_in_tool0`]). The
//! goal frames (the gripper goals of the plan: for move-and-place `above_start`, `start`,
//! `above_target`, `target` and `home`, [`GOAL_FRAMES`]; for a trace [`TRACE_GOAL_FRAMES`]) are
//! children of `base`. The transforms that never move (`base_link` → `base`, `tool0`, `gripper`
//! and the goals) are sent once at t = 0 (Foxglove keeps a transform until it is replaced); the
//! six links are sent with each arm drawing, as are the joint states, so the frames, the joints
//! and the drawing move together and Foxglove interpolates between them. `/ur5/state` has every
//! tick.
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
//! [`base_in_base_link`]: ur5_core::frames::base_in_base_link
//! [`gripper_in_tool0`]: ur5_core::frames::gripper_in_tool0
//! [`Robot::tool`]: ur5_core::Robot::tool

mod events;
mod scene;
#[cfg(test)]
mod tests;

use std::collections::BTreeMap;
use std::fmt;
use std::io::{self, Seek, SeekFrom, Write};
use std::marker::PhantomData;
use std::path::Path;
use std::sync::{Arc, Mutex, PoisonError};

use foxglove::messages::{
    FrameTransforms, JointState, JointStates, Log, PosesInFrame, SceneUpdate, Timestamp,
};
use foxglove::{
    Context, Encode, FoxgloveError, McapCompression, McapWriteOptions, PartialMetadata, RawChannel,
};
use ur5_core::Joints;
use ur5_core::task::TaskStep;

use crate::atomic::{self, Output};
pub use crate::run::{GOAL_FRAMES, RunView, SegmentOutcome, TRACE_GOAL_FRAMES};
use events::Events;
use scene::{Arm, GripperPath, Tf, targets};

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

/// Why a log could not be written.
#[derive(Debug)]
pub enum LogError {
    /// The file system refused (creating, writing, syncing or renaming the file).
    Io(io::Error),
    /// The MCAP writer failed.
    Mcap(FoxgloveError),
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
            Self::Time(_) | Self::Path(_) => None,
        }
    }
}

impl From<io::Error> for LogError {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}

impl From<FoxgloveError> for LogError {
    fn from(e: FoxgloveError) -> Self {
        Self::Mcap(e)
    }
}

/// Writes the whole log of a run to `path` atomically: into a temporary file in the same
/// directory, synced and renamed over `path` on success. On any error the temporary file is
/// removed and `path` is left as it was (absent, or the previous file).
///
/// `view` is [`RunLog::view`] of a move-and-place run or [`TraceLog::view`] of a trace, `steps`
/// the steps of that run.
///
/// [`RunLog::view`]: crate::RunLog::view
/// [`TraceLog::view`]: crate::TraceLog::view
pub fn write_mcap(path: &Path, view: &RunView, steps: &[TaskStep]) -> Result<(), LogError> {
    let times = log_times(steps)?;
    if atomic::split(path).is_none() {
        return Err(LogError::Path(path.display().to_string()));
    }
    // Every early return below drops the output uncommitted, which leaves `path` as it was.
    let out = write(Output::create(path)?, view, steps, &times)?;
    out.commit()?;
    Ok(())
}

/// Writes the whole log of a run into `w` and returns it (a complete MCAP file from where `w`
/// was), as [`write_mcap`] writes it to a file.
pub fn write_mcap_to<W: Write + Seek + Send + 'static>(
    w: W,
    view: &RunView,
    steps: &[TaskStep],
) -> Result<W, LogError> {
    write(w, view, steps, &log_times(steps)?)
}

/// The log time of each step (ns): its time, or the one before where the steps go back in time
/// (`t` in the state keeps theirs).
fn log_times(steps: &[TaskStep]) -> Result<Vec<u64>, LogError> {
    let mut last = 0;
    steps
        .iter()
        .map(|s| {
            last = secs_to_ns(s.step.t)?.max(last);
            Ok(last)
        })
        .collect()
}

/// The log of `view` and `steps` with their log times into `w`; the first I/O error of `w`, if
/// any, whatever the writer made of it.
fn write<W: Write + Seek + Send + 'static>(
    w: W,
    view: &RunView,
    steps: &[TaskStep],
    times: &[u64],
) -> Result<W, LogError> {
    let first_error = Arc::new(Mutex::new(None));
    let written = write_checked(Checked::new(w, &first_error), view, steps, times);
    let first_error = first_error
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .take();
    match first_error {
        Some(e) => Err(LogError::Io(e)),
        None => written.map(|w| w.inner),
    }
}

/// The log into `w` through the SDK: a context of its own (never the global one, so that logs
/// written at once from several threads stay apart), its MCAP writer and one channel per topic.
fn write_checked<W: Write + Seek + Send + 'static>(
    w: Checked<W>,
    view: &RunView,
    steps: &[TaskStep],
    times: &[u64],
) -> Result<Checked<W>, LogError> {
    let ctx = Context::new();
    let options = McapWriteOptions::new()
        .compression(Some(McapCompression::Lz4))
        .profile("");
    let handle = ctx.mcap_writer_with_options(options).create(w)?;
    handle.write_metadata("ur5.run", metadata(view, steps))?;
    let mut out = Out::new(&ctx, view)?;

    // t = 0: the arm at home, the goal frames and the targets.
    let frames = view.robot.frames(&view.home);
    let mut tf = Tf::new();
    out.tf
        .log(&tf.at_start(&frames, view.robot.tool(), &view.goals), 0)?;
    out.targets.log(&targets(&view.goals), 0)?;
    let joints = out.joint_states.update(&view.home, &Joints::zeros(), 0);
    out.joints.log(joints, 0)?;
    let mut arm = Arm::new(*view.robot.tool());
    out.arm.log(arm.update(&frames, 0), 0)?;

    let mut path = GripperPath::new(&view.paths);
    if !view.paths.is_empty() {
        // The desired paths from the start, beside the gripper at home.
        path.add(view.robot.tool_pose(&frames[5]).translation.vector);
        out.path.log(path.message(0), 0)?;
    }
    let mut events = Events::new(view);
    let mut last_ns = 0;
    let mut arm_slot = 0;
    let mut path_slot = 0;
    let arm_period = 1_000_000_000 / ARM_RATE;
    let path_period = secs_to_ns(PATH_PERIOD)?;
    for (k, (s, &ns)) in steps.iter().zip(times).enumerate() {
        events.enter(&mut out, s.segment, last_ns)?;
        let state = out
            .state_message
            .update(s, ns, view.segment_name(s.segment));
        out.state.log(state, ns)?;
        let last = k + 1 == steps.len();
        if ns / arm_period > arm_slot || last {
            // The 3D scene: the links, the joints and the arm drawing, together.
            arm_slot = ns / arm_period;
            let frames = view.robot.frames(&s.step.q);
            out.tf.log(tf.update(&frames, ns), ns)?;
            let joints = out.joint_states.update(&s.step.q, &s.step.qd, ns);
            out.joints.log(joints, ns)?;
            out.arm.log(arm.update(&frames, ns), ns)?;
        }
        path.add(view.robot.tool_pose(&s.step.pose).translation.vector);
        if ns / path_period > path_slot || last {
            path_slot = ns / path_period;
            out.path.log(path.message(ns), ns)?;
        }
        last_ns = ns;
    }
    events.finish(&mut out, last_ns)?;
    drop(out);
    Ok(handle.close()?)
}

/// The `ur5.run` metadata record: the task, the robot and the method, the view's own entries,
/// the step and segment counts and whether the run converged.
fn metadata(view: &RunView, steps: &[TaskStep]) -> BTreeMap<String, String> {
    [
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
    ])
    .map(|(k, v)| (k.to_owned(), v))
    .collect()
}

/// The channels of a log, in the order they are added, and the per-tick messages, updated in
/// place from tick to tick.
struct Out {
    tf: Topic<FrameTransforms>,
    arm: Topic<SceneUpdate>,
    path: Topic<SceneUpdate>,
    targets: Topic<PosesInFrame>,
    state: Topic<State>,
    joints: Topic<JointStates>,
    events: Topic<Log>,
    state_message: State,
    joint_states: JointStatesMessage,
}

impl Out {
    fn new(ctx: &Arc<Context>, view: &RunView) -> Result<Self, LogError> {
        Ok(Self {
            tf: Topic::new(ctx, "/tf")?,
            arm: Topic::new(ctx, "/scene/arm")?,
            path: Topic::new(ctx, "/scene/path")?,
            targets: Topic::new(ctx, "/targets")?,
            state: Topic::new(ctx, "/ur5/state")?,
            joints: Topic::new(ctx, "/joint_states")?,
            events: Topic::new(ctx, "/events")?,
            state_message: State::new(view.method),
            joint_states: JointStatesMessage::new(view.robot.joint_names()),
        })
    }
}

/// A channel of `T` messages with their schema, each message encoded into one buffer kept from
/// message to message. (`Channel::log` encodes into a fresh stack buffer that checks its room on
/// every small write: a quarter of the log's time, see BENCHMARKS.md.)
struct Topic<T> {
    channel: Arc<RawChannel>,
    buf: Vec<u8>,
    message: PhantomData<fn(&T)>,
}

impl<T: Encode> Topic<T> {
    fn new(ctx: &Arc<Context>, topic: &str) -> Result<Self, LogError> {
        let channel = ctx
            .channel_builder(topic)
            .message_encoding(T::get_message_encoding())
            .schema(T::get_schema())
            .build_raw()?;
        Ok(Self {
            channel,
            buf: Vec::with_capacity(1 << 12),
            message: PhantomData,
        })
    }

    /// Logs `message` at log time `ns` (simulated time).
    fn log(&mut self, message: &T, ns: u64) -> Result<(), LogError> {
        self.buf.clear();
        message
            .encode(&mut self.buf)
            .map_err(|e| LogError::Mcap(FoxgloveError::EncodeError(e.to_string())))?;
        self.channel
            .log_with_meta(&self.buf, PartialMetadata::with_log_time(ns));
        Ok(())
    }
}

/// `/ur5/state`: one control tick, flat for plotting (`/ur5/state.q[0]`, `/ur5/state.d_r3`).
/// Its schema is derived from the fields by the SDK, named `state.State`.
#[derive(Debug, Default, foxglove::Encode)]
pub struct State {
    /// Simulation time of the tick.
    pub timestamp: Timestamp,
    /// Simulation time from the start of the task (s).
    pub t: f64,
    /// Joint angles (rad).
    pub q: [f64; 6],
    /// Joint velocities over the tick (rad/s).
    pub qd: [f64; 6],
    /// Position error of tool0 to the segment's goal, d_R3 (m).
    pub pos_error: f64,
    /// Rotation error angle of tool0 to the segment's goal, |ω| (rad).
    pub rot_error: f64,
    /// d_SO3 of tool0 to the segment's goal.
    pub d_so3: f64,
    /// d_R3 of tool0 to the segment's goal (m).
    pub d_r3: f64,
    /// Smallest singular value of the body Jacobian.
    pub sigma_min: f64,
    /// Inverse condition number of the body Jacobian.
    pub inverse_condition: f64,
    /// |det| of the body Jacobian.
    pub det: f64,
    /// Segment index.
    pub segment: u64,
    /// Segment name.
    pub segment_name: String,
    /// How the arm is driven: the method's name.
    pub method: String,
}

impl State {
    fn new(method: &str) -> Self {
        Self {
            method: method.to_owned(),
            ..Self::default()
        }
    }

    /// The state of step `s` at log time `ns`, in segment `segment_name`.
    fn update(&mut self, s: &TaskStep, ns: u64, segment_name: &str) -> &Self {
        let st = &s.step;
        self.timestamp = timestamp(ns);
        self.t = st.t;
        self.q = std::array::from_fn(|i| st.q[i]);
        self.qd = std::array::from_fn(|i| st.qd[i]);
        self.pos_error = st.d_r3;
        self.rot_error = st.xi.w.norm();
        self.d_so3 = st.d_so3;
        self.d_r3 = st.d_r3;
        self.sigma_min = st.manipulability.sigma_min;
        self.inverse_condition = st.manipulability.inverse_condition;
        self.det = st.manipulability.det;
        self.segment = s.segment as u64;
        if self.segment_name != segment_name {
            segment_name.clone_into(&mut self.segment_name);
        }
        self
    }
}

/// `/joint_states`: the joints under the robot's joint names, angle and speed.
struct JointStatesMessage(JointStates);

impl JointStatesMessage {
    fn new(names: &[String; 6]) -> Self {
        Self(JointStates {
            timestamp: None,
            joints: names
                .iter()
                .map(|name| JointState {
                    name: name.clone(),
                    ..JointState::default()
                })
                .collect(),
        })
    }

    /// The joints at angles `q` and speeds `qd`, at log time `ns`.
    fn update(&mut self, q: &Joints, qd: &Joints, ns: u64) -> &JointStates {
        self.0.timestamp = Some(timestamp(ns));
        for (i, joint) in self.0.joints.iter_mut().enumerate() {
            joint.position = Some(q[i]);
            joint.velocity = Some(qd[i]);
        }
        &self.0
    }
}

/// A log time (ns) as a timestamp; [`secs_to_ns`] keeps the seconds within `u32`.
fn timestamp(ns: u64) -> Timestamp {
    const NS: u64 = 1_000_000_000;
    Timestamp::new(u32::try_from(ns / NS).unwrap_or(u32::MAX), (ns % NS) as u32)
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

/// The writer under the SDK's MCAP sink, which keeps the first I/O error: the sink logs a failed
/// write rather than return it, and the MCAP writer reports later writes as refused after a
/// failure, so the error is taken back from here when the log is closed.
struct Checked<W> {
    inner: W,
    error: Arc<Mutex<Option<io::Error>>>,
}

impl<W> Checked<W> {
    fn new(inner: W, error: &Arc<Mutex<Option<io::Error>>>) -> Self {
        Self {
            inner,
            error: Arc::clone(error),
        }
    }

    /// `f` on the writer unless a write failed before; its error kept if it is the first.
    fn check<T>(&mut self, f: impl FnOnce(&mut W) -> io::Result<T>) -> io::Result<T> {
        let mut first = self.error.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(e) = first.as_ref() {
            return Err(io::Error::new(e.kind(), "an earlier write failed"));
        }
        f(&mut self.inner).map_err(|e| {
            let again = io::Error::new(e.kind(), e.to_string());
            *first = Some(e);
            again
        })
    }
}

impl<W: Write> Write for Checked<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.check(|w| w.write(buf))
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.check(|w| w.write_all(buf))
    }

    fn flush(&mut self) -> io::Result<()> {
        self.check(W::flush)
    }
}

impl<W: Seek> Seek for Checked<W> {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.check(|w| w.seek(pos))
    }
}
