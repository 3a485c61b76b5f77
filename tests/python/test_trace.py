"""Tests of ur5.trace, the trace task of `ur5 trace` from Python."""

import math
import re
import threading

import numpy as np
import pytest

import ur5

METHODS = ["ik", "rr", "tj", "dls"]
# The largest distance of the tip from the tree's outline each method may leave (m): the
# transpose Jacobian lags behind the moving reference even at its slower default speed.
MAX_DEVIATION = {"ik": 0.5e-3, "rr": 0.5e-3, "dls": 0.5e-3, "tj": 2.5e-3}
TREE_ORIGIN = np.array([0.0, -0.45, 0.15])
ROBOT = ur5.Robot.ur5()
REPORT_KEYS = [
    "method",
    "converged",
    "points",
    "steps",
    "sim_time",
    "max_deviation",
    "rms_deviation",
    "max_rot_error",
]


@pytest.fixture(scope="module")
def runs():
    return {method: ur5.trace(method=method) for method in METHODS}


def placed_tree(origin=TREE_ORIGIN, scale=1.0):
    """The tree's corners in the xz plane at `origin`, in base."""
    xy = ur5.tree_outline()
    return origin + scale * np.column_stack([xy[:, 0], np.zeros(len(xy)), xy[:, 1]])


def write_csv(path, rows):
    path.write_text("".join(",".join(repr(float(x)) for x in row) + "\n" for row in rows))
    return path


@pytest.mark.parametrize("method", METHODS)
def test_the_tree_is_traced_within_its_deviation(runs, method):
    result = runs[method]
    assert result.converged and result.failure is None
    assert result.method == method and result.preset == "precise"
    assert [s.name for s in result.segments] == list(ur5.TRACE_SEGMENTS)
    assert [s.index for s in result.segments] == list(range(5))
    assert all(s.outcome.kind == "converged" for s in result.segments)
    assert 0.0 <= result.rms_deviation <= result.max_deviation <= MAX_DEVIATION[method]
    assert 0.0 <= result.max_rot_error < 0.01
    assert result.points == 25 and result.closed and result.plane == "xz"


@pytest.mark.parametrize("method", METHODS)
def test_arrays_are_consistent(runs, method):
    result = runs[method]
    n = result.steps
    assert len(result) == n == len(result.t) == sum(s.steps for s in result.segments)
    assert result.q.shape == (n, 6) and result.tip.shape == (n, 3)
    assert result.segment.shape == (n,) and result.segment.dtype == np.int64
    assert set(np.unique(result.segment)) <= set(range(5))
    assert np.all(np.diff(result.segment) >= 0)
    assert np.all(np.diff(result.t) > 0)
    assert math.isclose(result.sim_time, sum(s.sim_time for s in result.segments))
    assert math.isclose(result.t[-1], result.sim_time)
    for i in [0, n // 3, n // 2, n - 1]:
        tip = ur5.gripper_pose(ROBOT.fk(result.q[i]))[:3, 3]
        np.testing.assert_allclose(result.tip[i], tip, atol=1e-12)
    # The tip stays on the plane of the drawing while it draws.
    drawing = result.tip[result.segment == 2]
    assert len(drawing) == result.segments[2].steps
    assert np.max(np.abs(drawing[:, 1] - TREE_ORIGIN[1])) <= MAX_DEVIATION[method]
    np.testing.assert_allclose(result.outline, placed_tree(), atol=1e-15)
    assert result.home.shape == (6,)
    assert result.t.flags.writeable and result.q is not result.q


def test_figures_of_merit_have_the_json_keys(runs):
    result = runs["rr"]
    report = result.to_dict()
    assert list(report) == REPORT_KEYS
    assert report["method"] == "rr" and report["converged"] is True
    assert (report["points"], report["steps"]) == (25, result.steps)
    for key in ["sim_time", "max_deviation", "rms_deviation", "max_rot_error"]:
        assert report[key] == getattr(result, key)


def test_repr_shows_segments_and_figures(runs):
    text = repr(runs["rr"])
    assert text.startswith("TraceResult(method='rr', preset='precise', converged=True, points=25")
    assert re.search(r"^  3  outline +\d+ steps +\d+\.\d{3} s  converged$", text, re.M)
    assert re.search(r"^max_deviation \d\.\d{4} mm, rms_deviation \d\.\d{4} mm, ", text, re.M)
    assert "stopped" not in text
    assert repr(runs["rr"].segments[2]).startswith("TraceSegment(index=2, name='outline'")


def test_defaults_are_the_clis(runs):
    for method in METHODS:
        settings = runs[method].settings
        assert settings["speed"] == (0.005 if method == "tj" else 0.05)
        assert settings["approach_distance"] == 0.05 and settings["scale"] == 1.0
    explicit = ur5.trace(shape="tree", closed=True, plane="xz", origin=TREE_ORIGIN, method="rr")
    np.testing.assert_array_equal(explicit.q, runs["rr"].q)


def test_a_csv_file_round_trips_the_tree(runs, tmp_path):
    path = write_csv(tmp_path / "tree.csv", ur5.tree_outline())
    opened = ur5.trace(path)
    assert opened.points == 25 and not opened.closed and opened.converged
    closed = ur5.trace(str(path), closed=True)
    assert closed.points == 25 and closed.closed
    np.testing.assert_array_equal(closed.q, runs["rr"].q)
    # Base-frame points from a file trace the same path.
    spatial = write_csv(tmp_path / "base.csv", placed_tree())
    base = ur5.trace(spatial, closed=True)
    assert base.points == 25 and base.converged
    np.testing.assert_allclose(base.q, runs["rr"].q, atol=1e-9)


def test_csv_comments_and_blank_lines_are_skipped(tmp_path):
    path = tmp_path / "line.csv"
    path.write_text("# a line\n\n0.0, 0.0  # start\n   \n0.1,0.0\n")
    result = ur5.trace(path)
    assert result.points == 2 and result.converged
    np.testing.assert_allclose(result.outline, [TREE_ORIGIN, TREE_ORIGIN + [0.1, 0.0, 0.0]])


def test_points_arrays(runs):
    xy = ur5.tree_outline()
    result = ur5.trace(points=xy, closed=True)
    np.testing.assert_array_equal(result.q, runs["rr"].q)
    as_list = ur5.trace(points=xy.tolist())
    assert as_list.points == 25 and not as_list.closed
    base = ur5.trace(points=placed_tree(), closed=True)
    np.testing.assert_allclose(base.q, runs["rr"].q, atol=1e-9)
    square = ur5.trace(points=[[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]], closed=True, method="ik")
    assert square.converged and square.points == 4 and square.max_deviation < 1e-9


def test_placement_options():
    half = ur5.trace(scale=0.5, origin=[0.0, -0.45, 0.2])
    assert half.converged and half.max_deviation <= 0.5e-3
    np.testing.assert_allclose(half.outline, placed_tree([0.0, -0.45, 0.2], 0.5), atol=1e-15)
    table = ur5.trace(plane="xy")
    assert table.plane == "xy" and table.converged
    np.testing.assert_allclose(table.outline[:, 2], TREE_ORIGIN[2])
    side = ur5.trace(plane="yz", origin=[0.45, 0.0, 0.15])
    assert side.converged
    np.testing.assert_allclose(side.outline[:, 0], 0.45)


def test_options_reach_the_task():
    result = ur5.trace(method="dls", speed=0.1, approach_distance=0.08, preset="course", gain=3)
    assert result.converged and result.preset == "course"
    s = result.settings
    assert (s["speed"], s["approach_distance"], s["gain"]) == (0.1, 0.08, 3.0)
    assert result.sim_time < ur5.trace(method="dls").sim_time


def test_a_run_that_stops_reports_why():
    # IK along the approach line gets exactly max_steps ticks (a Jacobian controller following
    # a moving reference would get the reference's ticks on top); home -> approach takes one.
    result = ur5.trace(method="ik", max_steps=10)
    assert not result.converged and len(result) == 11
    assert result.failure == (
        "segment 2 of 5 (approach -> first point) step budget spent after 10 steps"
    )
    assert result.segments[-1].outcome.kind == "step_budget"
    text = repr(result)
    assert "converged=False" in text and "stopped: segment 2 of 5" in text
    assert re.search(r"^  3  outline +not run$", text, re.M)
    assert result.to_dict()["converged"] is False


def csv_error(tmp_path, text):
    path = tmp_path / "bad.csv"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return lambda: ur5.trace(path)


CSV_ERRORS = {
    "not a number": ("0,0\n0.1,0\n0.1,zero\n", r"path: .*bad\.csv: line 3: `zero` is not a number"),
    "too many values": ("0,0\n\n1,2,3,4\n", r"path: .*bad\.csv: line 3: 4 values"),
    "mixed": ("0,0\n0,-0.45,0.2\n", r"path: .*: line 2: 3 values after lines of 2"),
    "nan": ("# x,y\n0,0\nnan,0\n", r"path: .*: line 3: `nan` is NaN"),
    "empty": ("", r"path: .*: no points"),
    "only comments": ("# nothing\n\n", r"path: .*: no points"),
    "one point": ("0,0\n", r"path: .*: 1 point\(s\), an outline needs at least two"),
    "not utf-8": (b"0,0\n\xff,1\n", r"path: .*: not UTF-8 text"),
}


@pytest.mark.parametrize("text, pattern", CSV_ERRORS.values(), ids=CSV_ERRORS.keys())
def test_bad_csv_files_raise_ur5_error(tmp_path, text, pattern):
    with pytest.raises(ur5.Ur5Error, match=pattern):
        csv_error(tmp_path, text)()


def test_a_missing_file_raises_file_not_found(tmp_path):
    missing = tmp_path / "missing.csv"
    with pytest.raises(FileNotFoundError) as info:
        ur5.trace(missing)
    assert info.value.filename == str(missing)
    assert not isinstance(info.value, ur5.Ur5Error)


TRACE_ERRORS = {
    "method": (lambda: ur5.trace(method="pid"), "method: expected 'ik', 'rr', 'tj' or 'dls'"),
    "preset": (lambda: ur5.trace(preset="exact"), "preset:"),
    "plane": (lambda: ur5.trace(plane="zx"), "plane: expected 'xz', 'yz' or 'xy', got 'zx'"),
    "shape": (lambda: ur5.trace(shape="star"), "shape: expected 'tree', got 'star'"),
    "two sources": (
        lambda: ur5.trace("tree.csv", points=[[0, 0], [1, 0]]),
        "shape, path, points, reference: give at most one of them, got path and points",
    ),
    "shape and points": (
        lambda: ur5.trace(shape="tree", points=[[0, 0], [1, 0]]),
        "shape, path, points, reference: give at most one of them, got shape and points",
    ),
    "nan point": (
        lambda: ur5.trace(points=[[0, 0], [0.1, np.nan], [0, 0.1]]),
        "points: point 2 is not finite",
    ),
    "one point": (lambda: ur5.trace(points=[[0.0, 0.0]]), "points: 1 point(s), an outline"),
    "no points": (lambda: ur5.trace(points=np.empty((0, 3))), "points: 0 point(s)"),
    "points shape": (
        lambda: ur5.trace(points=[0.0, 0.1]),
        "points: expected shape (N, 2) or (N, 3), got (2,)",
    ),
    "points type": (lambda: ur5.trace(points="abc"), "points: expected real numbers, got an array of dtype <U3"),
    "origin": (lambda: ur5.trace(origin=[0, -0.45]), "origin: expected shape (3,), got (2,)"),
    "origin nan": (lambda: ur5.trace(origin=[0, np.nan, 0.1]), "origin: entry 1 is NaN"),
    "negative speed": (lambda: ur5.trace(speed=-0.05), "speed: got -0.05, it must be finite"),
    "zero scale": (lambda: ur5.trace(scale=0.0), "scale: got 0"),
    "approach distance": (lambda: ur5.trace(approach_distance=-1), "approach_distance: got -1"),
    "approach out of reach": (
        lambda: ur5.trace(approach_distance=2.0),
        "approach_distance: cannot plan the task: the approach pose is out of reach",
    ),
    "gain": (lambda: ur5.trace(gain=-1.0), "gain: got -1"),
    "max steps": (lambda: ur5.trace(max_steps=0), "max_steps:"),
    "below the floor": (
        lambda: ur5.trace(points=[[0.0, -0.45, -0.2], [0.1, -0.45, 0.2]]),
        "points: cannot trace the outline:",
    ),
}


@pytest.mark.parametrize("call, prefix", TRACE_ERRORS.values(), ids=TRACE_ERRORS.keys())
def test_bad_input_raises_ur5_error(call, prefix):
    with pytest.raises(ur5.Ur5Error) as info:
        call()
    assert str(info.value).startswith(prefix), str(info.value)


def test_an_outline_out_of_reach_lists_its_points():
    with pytest.raises(ur5.Ur5Error) as info:
        ur5.trace(scale=4)
    message = str(info.value)
    assert message.startswith(
        "shape, plane, origin, scale: cannot trace the outline: out of reach"
    ), message
    points = [int(p) for p in re.search(r"at points? ([\d, ]+)$", message).group(1).split(", ")]
    assert points and all(1 <= p <= 25 for p in points) and points == sorted(points)


def test_runs_from_threads_agree(runs):
    results = [None] * 3
    methods = ["ik", "rr", "dls"]

    def work(i):
        results[i] = ur5.trace(method=methods[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for method, result in zip(methods, results):
        np.testing.assert_array_equal(result.q, runs[method].q)


# ----------------------------------------------------------------------------------------------
# A reference of your own traced instead of an outline

REFERENCE_DURATION = 6.0


def tilted_circle(t):
    """The user's reference in closed form: a 3 cm circle about (0.3, -0.45, 0.25) in base, the
    pen tilted 0.2 rad off straight down and the gripper turning 0.6 rad about it, from rest to
    rest (the progress a smoothstep)."""
    u = min(max(t / REFERENCE_DURATION, 0.0), 1.0)
    s = u * u * (3.0 - 2.0 * u)
    angle, yaw = 2 * math.pi * s, 0.6 * s
    down = np.diag([1.0, -1.0, -1.0])  # Rx(pi)
    c, n = math.cos(-yaw), math.sin(-yaw)
    rz = np.array([[c, -n, 0.0], [n, c, 0.0], [0.0, 0.0, 1.0]])
    c, n = math.cos(0.2), math.sin(0.2)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, c, -n], [0.0, n, c]])
    g = np.eye(4)
    g[:3, :3] = down @ rz @ rx
    g[:3, 3] = [0.3 + 0.03 * math.cos(angle), -0.45 + 0.03 * math.sin(angle), 0.25]
    return g


def traced_ticks(result, dt):
    """The tip and the reference's time at each tick of the traced segment (k·dt from its start)."""
    on = result.segment == 2
    t = result.t[on]
    return result.tip[on], result.q[on], t - (t[0] - dt)


@pytest.fixture(scope="module")
def reference_run():
    return ur5.trace(reference=ur5.PoseFunction(tilted_circle, REFERENCE_DURATION))


def test_a_reference_function_is_traced_within_0_1_mm(reference_run):
    r = reference_run
    assert r.converged, r.failure
    tip, q, t = traced_ticks(r, r.settings["dt"])
    wanted = np.array([tilted_circle(x)[:3, 3] for x in t])
    off = np.linalg.norm(tip - wanted, axis=1)
    assert r.max_deviation < 1e-4
    assert r.max_deviation == pytest.approx(off.max(), abs=1e-9)
    assert r.rms_deviation == pytest.approx(np.sqrt(np.mean(off**2)), abs=1e-9)
    # The orientation follows the reference's too, from the joints alone.
    turns = []
    for qk, tk in zip(q, t):
        relative = tilted_circle(tk)[:3, :3].T @ ROBOT.tool_pose(ROBOT.fk(qk))[:3, :3]
        turns.append(math.acos(min(1.0, (np.trace(relative) - 1.0) / 2.0)))
    assert max(turns) < 1e-4
    assert r.max_rot_error == pytest.approx(max(turns), abs=1e-7)
    # The outline is the samples' positions, one per tick from 0 to the end.
    ticks = round(REFERENCE_DURATION / r.settings["dt"])
    assert len(r.outline) == r.points == ticks + 1
    assert np.allclose(r.outline[0], tilted_circle(0.0)[:3, 3], atol=1e-15)
    assert np.allclose(r.outline[-1], tilted_circle(REFERENCE_DURATION)[:3, 3], atol=1e-15)


def test_a_sampled_reference_runs_as_the_function_sampled_at_the_ticks(reference_run):
    dt = reference_run.settings["dt"]
    times = np.arange(0.0, REFERENCE_DURATION + dt / 2, dt)
    times[-1] = REFERENCE_DURATION
    poses = np.array([tilted_circle(t) for t in times])
    sampled = ur5.trace(reference=ur5.Trajectory(times, poses))
    assert np.array_equal(sampled.q, reference_run.q)
    assert sampled.max_deviation == reference_run.max_deviation


def test_waypoints_are_traced_at_their_speed_and_rotation():
    points = np.array([[0.3, -0.45, 0.2], [0.3, -0.40, 0.2], [0.25, -0.40, 0.2]])
    rotation = tilted_circle(0.0)[:3, :3]
    r = ur5.trace(reference=ur5.Waypoints(points, 0.02, rotation), method="ik")
    assert r.converged, r.failure
    assert np.array_equal(r.outline, points)
    tip, q, t = traced_ticks(r, r.settings["dt"])
    # 10 cm of edges at 2 cm/s, with its ramps.
    assert t[-1] >= 0.1 / 0.02
    for qk in q:
        tool = ROBOT.tool_pose(ROBOT.fk(qk))
        assert np.allclose(tool[:3, :3], rotation, atol=1e-9)
    assert r.max_deviation < 1e-9


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"points": [[0.3, -0.45, 0.2]] * 2}, "give at most one of them, got points and reference"),
        ({"origin": [0.0, -0.45, 0.15]}, "origin: not used with a reference"),
        ({"closed": True}, "closed: not used with a reference"),
    ],
)
def test_a_reference_refuses_the_outline_arguments(kwargs, message):
    reference = ur5.PoseFunction(tilted_circle, REFERENCE_DURATION)
    with pytest.raises(ur5.Ur5Error, match=re.escape(message)):
        ur5.trace(reference=reference, **kwargs)


def test_bad_references_raise_before_any_motion():
    with pytest.raises(ur5.Ur5Error, match="reference: expected a Trajectory, Waypoints or PoseFunction, got str"):
        ur5.trace(reference="tree")
    waypoints = ur5.Waypoints([[0.3, -0.45, 0.2], [0.3, -0.4, 0.2]], 0.02)
    with pytest.raises(ur5.Ur5Error, match="speed: Waypoints carry their own speed"):
        ur5.trace(reference=waypoints, speed=0.05)
    with pytest.raises(ur5.Ur5Error, match="needs at least two"):
        ur5.trace(reference=ur5.PoseFunction(tilted_circle, 0.0))
    with pytest.raises(ur5.Ur5Error, match=re.escape("reference: function(t=0): expected shape (4, 4), got (3, 3)")):
        ur5.trace(reference=ur5.PoseFunction(lambda t: np.eye(3), 1.0))
    calls = []

    def failing(t):
        calls.append(t)
        if t > 0.5:
            raise ZeroDivisionError("the user's bug")
        return tilted_circle(t)

    with pytest.raises(ZeroDivisionError, match="the user's bug"):
        ur5.trace(reference=ur5.PoseFunction(failing, 1.0))
    assert max(calls) > 0.5 and max(calls) < 0.52
    # Longer than the task's tick cap: refused before the function is called.
    calls.clear()
    with pytest.raises(ur5.Ur5Error, match="reference: 1000000000000 s at dt = 0.008 s takes more than max_task_steps"):
        ur5.trace(reference=ur5.PoseFunction(failing, 1e12))
    assert calls == []
    with pytest.raises(ur5.Ur5Error, match="more than max task steps = 1000000: outline alone takes"):
        ur5.trace(reference=ur5.Trajectory([0.0, 1e12], np.array([tilted_circle(0.0)] * 2)))
    # Out of reach: the samples are named.
    far = np.array([tilted_circle(0.0)] * 4)
    far[1:3, 0, 3] = 2.0
    with pytest.raises(ur5.Ur5Error, match=r"reference: cannot trace the reference: .* at samples 2, 3"):
        ur5.trace(reference=ur5.Trajectory([0.0, 1.0, 2.0, 3.0], far))
