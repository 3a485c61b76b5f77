"""Tests of write_mcap and plot of MovePlaceResult and TraceResult: the files of `ur5 move-place`
and `ur5 trace --out --plot` from Python. The logs are read back with the protobuf schemas
embedded in them (mcap-protobuf-support builds the message classes from each file's
descriptors)."""

import math
import os
import struct
import sys
import threading

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

import ur5

# The channels of the log with their schema names, as the Rust tests of ur5-files check them.
SCHEMAS = {
    "/tf": "foxglove.FrameTransforms",
    "/scene/arm": "foxglove.SceneUpdate",
    "/scene/path": "foxglove.SceneUpdate",
    "/targets": "foxglove.PosesInFrame",
    "/ur5/state": "state.State",
    "/joint_states": "foxglove.JointStates",
    "/events": "foxglove.Log",
}
# /joint_states names the joints as the robot does.
JOINTS = ur5.Robot.ur5().joint_names
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
KINDS = ["move_place", "trace"]
# foxglove.Log levels.
INFO, WARNING, ERROR = 2, 3, 4


@pytest.fixture(scope="module")
def results():
    return {"move_place": ur5.move_place(method="ik"), "trace": ur5.trace(method="ik")}


def read_log(path):
    """The channels by topic and the messages (topic, schema name, log time, decoded message) of
    an MCAP file, decoded with the schemas in it."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        channels = {
            channel.topic: (summary.schemas[channel.schema_id], channel)
            for channel in summary.channels.values()
        }
        messages = [
            (channel.topic, schema.name, message.log_time, decoded)
            for schema, channel, message, decoded in reader.iter_decoded_messages(
                log_time_order=False
            )
        ]
    return channels, messages


def nanoseconds(stamp):
    return stamp.seconds * 1_000_000_000 + stamp.nanos


def png_size(path):
    """The width and height of a PNG from its IHDR chunk, after checking the signature."""
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == PNG_SIGNATURE
    assert head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


@pytest.mark.parametrize("kind", KINDS)
def test_write_mcap_has_the_clis_channels_and_protobuf_messages(results, kind, tmp_path):
    result = results[kind]
    path = tmp_path / "run.mcap"
    assert result.write_mcap(path) is None
    channels, messages = read_log(path)
    assert set(channels) == set(SCHEMAS)
    for topic, (schema, channel) in channels.items():
        assert schema.name == SCHEMAS[topic], topic
        assert schema.encoding == "protobuf", topic
        assert channel.message_encoding == "protobuf", topic
    assert {topic for topic, *_ in messages} == set(SCHEMAS)
    for topic, schema_name, log_time, message in messages:
        assert schema_name == SCHEMAS[topic]
        assert message.DESCRIPTOR.full_name == SCHEMAS[topic], topic
        # Each message's timestamp is its log time: the simulated time in ns.
        stamps = [message.timestamp] if hasattr(message, "timestamp") else []
        stamps += [t.timestamp for t in getattr(message, "transforms", [])]
        stamps += [e.timestamp for e in getattr(message, "entities", [])]
        assert stamps, topic
        assert all(nanoseconds(s) == log_time for s in stamps), topic
    states = [m for topic, _, _, m in messages if topic == "/ur5/state"]
    assert len(states) == result.steps
    assert all(state.method == result.method for state in states)
    # Every tick, with the run's times and joints.
    assert [s.t for s in states] == list(result.t)
    assert [list(s.q) for s in states] == result.q.tolist()
    assert states[-1].segment == result.segment[-1]
    # The joints with the 3D scene, each the state of the tick at its time.
    joints = [(t, m) for topic, _, t, m in messages if topic == "/joint_states"]
    assert 10 < len(joints) < result.steps
    tick = {nanoseconds(s.timestamp): k for k, s in enumerate(states)}
    assert joints[0][0] == 0  # at home, before the first tick
    for log_time, m in joints[1:]:
        assert [j.name for j in m.joints] == JOINTS
        assert [j.position for j in m.joints] == result.q[tick[log_time]].tolist()
    assert tick[joints[-1][0]] == result.steps - 1
    for topic, _, _, m in messages:
        for t in getattr(m, "transforms", []):
            q = t.rotation
            assert math.isclose(q.x**2 + q.y**2 + q.z**2 + q.w**2, 1.0), topic


def test_write_mcap_logs_the_goal_frames_and_the_events(results, tmp_path):
    for kind, frames, segments in [
        ("move_place", {"above_start", "start", "above_target", "target", "home"}, 7),
        ("trace", {"approach", "first_point", "last_point", "retreat", "home"}, 5),
    ]:
        path = tmp_path / f"{kind}.mcap"
        results[kind].write_mcap(str(path))
        _, messages = read_log(path)
        first_tf = next(m for topic, _, _, m in messages if topic == "/tf")
        children = {t.child_frame_id for t in first_tf.transforms}
        assert frames <= children, kind
        assert {"base", "tool0", "gripper", "wrist_3_link"} <= children, kind
        targets = [m for topic, _, _, m in messages if topic == "/targets"]
        assert len(targets) == 1 and len(targets[0].poses) == len(frames)
        events = [m for topic, _, _, m in messages if topic == "/events"]
        assert len(events) == 2 * segments, kind
        assert events[0].message == f"segment 1/{segments} started: home -> " + (
            "above start" if kind == "move_place" else "approach"
        )
        assert events[1].message.startswith(f"segment 1/{segments} converged: "), kind
        assert {e.level for e in events} == {INFO}, kind
        assert all(e.name == "ur5" for e in events)


def test_the_path_carries_the_desired_outline(results, tmp_path):
    path = tmp_path / "trace.mcap"
    results["trace"].write_mcap(path)
    _, messages = read_log(path)
    updates = [m for topic, _, _, m in messages if topic == "/scene/path"]
    assert len(updates) > 10
    for update in updates:
        (entity,) = update.entities
        assert entity.id == "gripper_path" and entity.frame_id == "base"
        traced, outline = entity.lines
        # The tree's 25 corners and the first again.
        assert len(outline.points) == 26
        assert traced.type == outline.type == 0  # LINE_STRIP
    tip = results["trace"].tip[-1]
    end = updates[-1].entities[0].lines[0].points[-1]
    assert [end.x, end.y, end.z] == pytest.approx(tip.tolist(), abs=1e-9)


@pytest.mark.parametrize("kind", KINDS)
def test_plot_writes_a_png_of_1600_by_900(results, kind, tmp_path):
    path = tmp_path / "run.png"
    assert results[kind].plot(os.fspath(path)) is None
    assert png_size(path) == (1600, 900)
    assert os.listdir(tmp_path) == ["run.png"]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("method", ["write_mcap", "plot"])
def test_a_missing_directory_raises_file_not_found_and_leaves_no_file(
    results, kind, method, tmp_path
):
    path = tmp_path / "missing" / "run.out"
    with pytest.raises(FileNotFoundError) as raised:
        getattr(results[kind], method)(path)
    assert raised.value.filename == str(path)
    assert not path.exists()
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("method", ["write_mcap", "plot"])
def test_a_path_naming_a_directory_raises_os_error_and_leaves_it(results, method, tmp_path):
    target = tmp_path / "taken"
    target.mkdir()
    with pytest.raises(OSError) as raised:
        getattr(results["move_place"], method)(target)
    assert raised.value.filename == str(target)
    assert target.is_dir() and os.listdir(target) == []
    assert os.listdir(tmp_path) == ["taken"]
    with pytest.raises(IsADirectoryError):
        getattr(results["trace"], method)(tmp_path / "taken" / "..")


@pytest.mark.skipif(
    sys.platform == "win32" or (hasattr(os, "geteuid") and os.geteuid() == 0),
    reason="needs a directory the user cannot write",
)
@pytest.mark.parametrize("method", ["write_mcap", "plot"])
def test_an_unwritable_directory_raises_permission_error(results, method, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        with pytest.raises(PermissionError):
            getattr(results["trace"], method)(locked / "run.out")
        assert os.listdir(locked) == []
    finally:
        locked.chmod(0o700)


def test_a_failed_write_keeps_the_previous_file(results, tmp_path):
    path = tmp_path / "run.mcap"
    path.write_bytes(b"previous")
    # A bad path of its own fails before path is touched; a good write replaces it whole.
    with pytest.raises(OSError):
        results["move_place"].write_mcap(tmp_path / "missing" / "run.mcap")
    assert path.read_bytes() == b"previous"
    results["move_place"].write_mcap(path)
    assert path.read_bytes()[:8] == b"\x89MCAP0\r\n"


def test_bad_path_types_raise_type_error(results):
    with pytest.raises(TypeError):
        results["move_place"].write_mcap(3)
    with pytest.raises(TypeError):
        results["trace"].plot(None)


def test_writes_from_threads_release_the_gil(results, tmp_path):
    errors = []

    def write(k):
        try:
            results["trace"].write_mcap(tmp_path / f"{k}.mcap")
            results["move_place"].plot(tmp_path / f"{k}.png")
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=write, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    sizes = {(tmp_path / f"{k}.mcap").stat().st_size for k in range(3)}
    assert len(sizes) == 1
    assert all(png_size(tmp_path / f"{k}.png") == (1600, 900) for k in range(3))


# ----------------------------------------------------------------------------------------------
# Logs and figures of any trajectory: ur5.write_mcap and ur5.plot


def my_trajectory(n=200):
    """Joint configurations of one's own: a wave of every joint, 8 ms apart."""
    t = 0.008 * np.arange(n)
    q = np.array([0.1, -1.2, 1.4, -1.8, -1.5, 0.3]) + 0.2 * np.sin(np.outer(t, [1, 2, 3, 1, 2, 3]))
    return t, q


def test_a_trajectory_of_ones_own_is_logged(tmp_path):
    t, q = my_trajectory()
    robot = ur5.Robot.ur("ur10e")
    goal = robot.fk(q[100])
    path = tmp_path / "mine.mcap"
    ur5.write_mcap(path, t, q, robot=robot, goal=goal, desired=np.array([[0.0, 0.5, 0.2], [0.1, 0.5, 0.2]]))
    channels, messages = read_log(path)
    assert set(channels) == set(SCHEMAS)
    states = [m for topic, _, _, m in messages if topic == "/ur5/state"]
    # One state per configuration after the first (the start, at rest).
    assert [s.t for s in states] == list(t[1:])
    assert [list(s.q) for s in states] == q[1:].tolist()
    for k, s in enumerate(states, start=1):
        assert np.allclose(s.qd, (q[k] - q[k - 1]) / (t[k] - t[k - 1]), rtol=1e-12, atol=0)
        assert math.isclose(s.d_r3, np.linalg.norm(robot.fk(q[k])[:3, 3] - goal[:3, 3]), abs_tol=1e-12)
        assert s.method == "trajectory" and s.segment_name == "trajectory"
    assert states[99].d_r3 < 1e-12
    joints = [m for topic, _, _, m in messages if topic == "/joint_states"]
    assert [j.name for j in joints[0].joints] == robot.joint_names


def test_a_trajectory_of_ones_own_is_plotted(tmp_path):
    t, q = my_trajectory()
    path = tmp_path / "mine.png"
    ur5.plot(path, t, q)
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert struct.unpack(">II", data[16:24]) == (1600, 900)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        (dict(t=[0.0]), "t: expected shape (N,) with N >= 2"),
        (dict(t=[0.0, 0.0] + [0.1] * 198), "t: expected finite times, strictly increasing"),
        (dict(t=np.arange(200) - 1.0), "t: expected times from 0 to"),
        (dict(t=np.arange(200) * 1e8), "t: expected times from 0 to"),
        (dict(q=np.zeros(6)), "q: expected shape (N, 6)"),
        (dict(q=np.zeros((3, 6))), "q: 3 configurations for 200 times"),
        (dict(goal=np.ones((4, 4))), "goal: last row"),
        (dict(desired=np.ones((2, 2))), "desired: expected finite points (M, 3)"),
    ],
)
@pytest.mark.parametrize("writer", ["write_mcap", "plot"])
def test_bad_trajectories_raise_naming_the_argument(tmp_path, writer, kwargs, message):
    t, q = my_trajectory()
    arguments = {"t": t, "q": q, **kwargs}
    t, q = arguments.pop("t"), arguments.pop("q")
    with pytest.raises(ur5.Ur5Error) as raised:
        getattr(ur5, writer)(tmp_path / "x", t, q, **arguments)
    assert str(raised.value).startswith(message), str(raised.value)
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("writer", ["write_mcap", "plot"])
def test_a_trajectory_file_is_written_whole_or_not_at_all(tmp_path, writer):
    t, q = my_trajectory()
    with pytest.raises(FileNotFoundError):
        getattr(ur5, writer)(tmp_path / "missing" / "x", t, q)
    (tmp_path / "dir").mkdir()
    with pytest.raises(IsADirectoryError):
        getattr(ur5, writer)(tmp_path / "dir", t, q)
    assert (tmp_path / "dir").is_dir()
