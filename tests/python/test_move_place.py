"""Tests of ur5.move_place, the move-and-place task of `ur5 move-place` from Python."""

import math
import re
import threading

import numpy as np
import pytest

import ur5

METHODS = ["ik", "rr", "tj", "dls"]
ROBOT = ur5.Robot.ur5()


@pytest.fixture(scope="module")
def runs():
    return {method: ur5.move_place(method=method) for method in METHODS}


def gripper_down(x, y, z):
    """The gripper pointing straight down at (x, y, z): Rx(pi)."""
    g = np.diag([1.0, -1.0, -1.0, 1.0])
    g[:3, 3] = [x, y, z]
    return g


@pytest.mark.parametrize("method", METHODS)
def test_every_method_converges_within_its_tolerances(runs, method):
    result = runs[method]
    assert result.converged and result.failure is None
    assert result.method == method and result.preset == "precise"
    assert len(result.segments) == 7
    assert [s.name for s in result.segments] == list(ur5.MOVE_PLACE_SEGMENTS)
    assert all(s.outcome.kind == "converged" for s in result.segments)
    settings = result.settings
    position, rotation = settings["position_tolerance"], settings["rotation_tolerance"]
    for key, segment in [("start", 1), ("target", 4)]:
        error = result.errors[key]
        assert error == result.segments[segment].gripper_error
        # The gripper sits GRIPPER_LENGTH beyond the flange: a rotation error moves it.
        assert error["d_so3"] <= 2 * math.sqrt(2) * math.sin(rotation / 2) * (1 + 1e-6)
        assert error["d_r3"] <= position + ur5.GRIPPER_LENGTH * error["d_so3"]
        assert error["d_r3"] <= (2e-3 if method == "tj" else 2e-4)


@pytest.mark.parametrize("method", METHODS)
def test_arrays_have_matching_lengths(runs, method):
    result = runs[method]
    n = len(result)
    assert n == result.steps == sum(s.steps for s in result.segments) > 0
    t, q, segment = result.t, result.q, result.segment
    assert t.shape == (n,) and q.shape == (n, 6) and segment.shape == (n,)
    assert result.d_so3.shape == result.d_r3.shape == (n,)
    assert t.dtype == q.dtype == np.float64 and segment.dtype == np.int64
    assert np.all(np.diff(t) > 0)
    assert np.all(np.isin(np.diff(segment), [0, 1]))
    assert segment[0] == 0 and segment[-1] == 6
    assert [np.count_nonzero(segment == i) for i in range(7)] == [
        s.steps for s in result.segments
    ]
    assert result.sim_time == pytest.approx(t[-1])
    # One joint-speed bound across the segment joins, starting and ending at home.
    dt, speed = result.settings["dt"], result.settings["max_joint_speed"]
    assert np.abs(np.diff(q, axis=0)).max() <= speed * dt * (1 + 1e-9)
    home = ROBOT.fk(result.home)[:3, 3]
    assert np.linalg.norm(ROBOT.fk(q[-1])[:3, 3] - home) <= result.settings["position_tolerance"]
    # The last tick of a goal segment is the one its gripper error is measured at.
    end_of_start = np.flatnonzero(segment == 1)[-1]
    gripper = ur5.gripper_pose(ROBOT.fk(q[end_of_start]))
    assert np.linalg.norm(gripper[:3, 3] - [0.30, -0.45, 0.05]) == pytest.approx(
        result.errors["start"]["d_r3"], abs=1e-12
    )


@pytest.mark.parametrize("method", METHODS)
def test_repr_has_the_error_table(runs, method):
    result = runs[method]
    text = repr(result)
    assert text.startswith(f"MovePlaceResult(method='{method}', preset='precise', converged=True")
    assert "            d_SO(3)      d_R3 (m)\n" in text
    number = r"\d\.\d{4}e-?\d+"
    for label, key, goal in [("gst_1", "start", "(start)"), ("gst_2", "target", "(target)")]:
        match = re.search(rf"^  {label}     ({number}) +({number}) +\({goal[1:-1]}\)$", text, re.M)
        assert match, text
        error = result.errors[key]
        assert float(match.group(1)) == pytest.approx(error["d_so3"], rel=1e-4)
        assert float(match.group(2)) == pytest.approx(error["d_r3"], rel=1e-4)
    for i, name in enumerate(ur5.MOVE_PLACE_SEGMENTS):
        line = rf"^  {i + 1}  {re.escape(name)} +\d+ steps +\d+\.\d{{3}} s  converged$"
        assert re.search(line, text, re.M), text
    assert str(result) == text


def test_defaults_are_the_clis():
    default = ur5.move_place()
    assert default.method == "tj" and default.preset == "precise"
    settings = default.settings
    # 0.05 m/s on the lines within the default limits; tj unlimited lags, so 0.02 m/s there.
    assert settings["approach_height"] == 0.10 and settings["line_speed"] == 0.05
    unlimited = ur5.move_place(max_joint_acceleration=math.inf, max_joint_jerk=math.inf)
    assert unlimited.settings["line_speed"] == 0.02
    assert settings["gain"] == 40.0 and settings["position_tolerance"] == 1e-3
    # The same task spelled out as positions with the gripper pointing down.
    spelled = ur5.move_place([0.30, -0.45, 0.05], np.array([-0.30, -0.45, 0.05]), "tj")
    np.testing.assert_array_equal(spelled.q, default.q)
    # Poses: the goal reached is the one given.
    posed = ur5.move_place(gripper_down(0.35, -0.40, 0.08), gripper_down(-0.25, -0.5, 0.06))
    assert posed.converged
    assert posed.errors["start"]["d_r3"] < 2e-3 and posed.errors["target"]["d_r3"] < 2e-3
    assert ur5.move_place(method="rr").settings["line_speed"] == 0.05


def test_segment_reports():
    result = ur5.move_place(method="rr")
    for segment in result.segments:
        assert segment.index == ur5.MOVE_PLACE_SEGMENTS.index(segment.name)
        assert segment.steps == segment.outcome.steps
        assert segment.sim_time == pytest.approx(segment.steps * 0.008)
        vertical = segment.index in (1, 2, 4, 5)
        assert (segment.max_vertical_deviation is not None) == vertical
        if vertical:
            assert segment.max_vertical_deviation < 1e-4
        assert segment.min_manipulability >= 0.003
        assert segment.name in repr(segment)
    assert result.max_vertical_deviation == max(
        s.max_vertical_deviation for s in result.segments if s.max_vertical_deviation is not None
    )
    assert result.min_manipulability == min(s.min_manipulability for s in result.segments)


def test_course_preset_and_options():
    result = ur5.move_place(method="rr", preset="course")
    assert result.converged and result.preset == "course"
    assert result.settings["gain"] == 0.2 and result.settings["position_tolerance"] == 0.02
    for error in result.errors.values():
        assert error["d_so3"] <= 0.0247
        assert error["d_r3"] <= 0.02 + ur5.GRIPPER_LENGTH * error["d_so3"]
    custom = ur5.move_place(
        method="dls", approach_height=0.15, line_speed=0.1, max_joint_speed=0.8, gain=3.0
    )
    assert custom.converged
    s = custom.settings
    assert (s["approach_height"], s["line_speed"], s["max_joint_speed"], s["gain"]) == (
        0.15,
        0.1,
        0.8,
        3.0,
    )


def test_a_run_that_stops_reports_why():
    # Straight for a fixed goal, the budget is max_steps (a moving reference adds its ticks).
    result = ur5.move_place(method="rr", max_steps=10, free_motion="direct")
    assert not result.converged
    assert len(result.segments) == 1 and len(result) == 10
    assert result.segments[0].outcome.kind == "step_budget"
    assert result.failure == "segment 1 of 7 (home -> above start) step budget spent after 10 steps"
    assert result.errors == {"start": None, "target": None}
    text = repr(result)
    assert "converged=False" in text and "stopped: segment 1 of 7" in text
    assert re.search(r"^  gst_1     -            -            \(start\)$", text, re.M)
    assert re.search(r"^  2  above start -> start +not run$", text, re.M)


MOVE_PLACE_ERRORS = {
    "method": (lambda: ur5.move_place(method="pid"), "method: expected 'ik', 'rr', 'tj' or 'dls'"),
    "preset": (lambda: ur5.move_place(preset="exact"), "preset:"),
    "gain": (lambda: ur5.move_place(gain=-1.0), "gain: got -1"),
    "dt": (lambda: ur5.move_place(method="ik", dt=0.0), "dt: got 0"),
    "rotation tolerance": (
        lambda: ur5.move_place(rotation_tolerance=np.nan),
        "rotation_tolerance: got NaN",
    ),
    "max steps": (lambda: ur5.move_place(max_steps=0), "max_steps:"),
    "approach height": (lambda: ur5.move_place(approach_height=-0.1), "approach_height: got -0.1"),
    "line speed": (lambda: ur5.move_place(line_speed=0.0), "line_speed: got 0"),
    "home": (
        lambda: ur5.move_place(home="upright-ish"),
        "home: expected 'average', 'upright' or 'best', got 'upright-ish'",
    ),
    "free motion": (
        lambda: ur5.move_place(free_motion="joint_path"),
        "free_motion: expected 'joint-path' or 'direct', got 'joint_path'",
    ),
    "start nan": (lambda: ur5.move_place(start=[0.3, np.nan, 0.05]), "start: entry 1 is NaN"),
    "start shape": (
        lambda: ur5.move_place(start=[0.3, -0.45]),
        "start: expected shape (4, 4) or (3,), got (2,)",
    ),
    "start out of reach": (lambda: ur5.move_place(start=[3.0, 0.0, 0.05]), "start: cannot plan"),
    "start below floor": (lambda: ur5.move_place(start=[0.3, -0.45, -0.2]), "start: cannot plan"),
    "target not rigid": (
        lambda: ur5.move_place(target=gripper_down(-0.3, -0.45, 0.05) * 1.1),
        "target:",
    ),
    "target reflected": (
        lambda: ur5.move_place(target=np.diag([1.0, 1.0, -1.0, 1.0])),
        "target: rotation",
    ),
    "target out of reach": (
        lambda: ur5.move_place(target=[-3.0, 0.0, 0.05]),
        "target: cannot plan",
    ),
}


@pytest.mark.parametrize("call, prefix", MOVE_PLACE_ERRORS.values(), ids=MOVE_PLACE_ERRORS.keys())
def test_bad_input_raises_ur5_error(call, prefix):
    with pytest.raises(ur5.Ur5Error) as info:
        call()
    assert str(info.value).startswith(prefix), str(info.value)


def test_defaults_are_the_average_home_and_the_joint_path(runs):
    result = runs["tj"]
    assert result.home_rule == "average" and result.free_motion == "joint-path"
    assert "home='average', free_motion='joint-path')" in repr(result).splitlines()[0]


@pytest.mark.parametrize("method", METHODS)
def test_upright_home_and_direct_free_motion(runs, method):
    result = ur5.move_place(method=method, home="upright", free_motion="direct")
    assert result.converged and result.failure is None
    assert result.home_rule == "upright" and result.free_motion == "direct"
    assert repr(result).splitlines()[0].endswith("home='upright', free_motion='direct')")
    # The upright posture: upper arm vertical, forearm 45 degrees up, tool pointing down.
    home = result.home
    assert home[1] == pytest.approx(-math.pi / 2) and abs(home[2]) == pytest.approx(math.pi / 4)
    assert not np.allclose(home, runs[method].home)
    gripper = ur5.gripper_pose(ROBOT.fk(home))
    np.testing.assert_allclose(gripper[:3, 2], [0.0, 0.0, -1.0], atol=1e-9)
    for key in ["start", "target"]:
        assert result.errors[key]["d_r3"] <= (2e-3 if method == "tj" else 2e-4)


@pytest.mark.parametrize("home", ["average", "upright", "best"])
def test_every_home_rule_plans(runs, home):
    result = ur5.move_place(method="ik", home=home)
    assert result.converged and result.home_rule == home
    if home == "average":
        np.testing.assert_array_equal(result.q, runs["ik"].q)


def test_free_motion_changes_the_path_of_the_jacobian_methods(runs):
    direct = ur5.move_place(method="rr", free_motion="direct")
    assert direct.converged
    assert direct.steps != runs["rr"].steps or not np.array_equal(direct.q, runs["rr"].q)
    # IK joint moves do not depend on it.
    np.testing.assert_array_equal(ur5.move_place(method="ik", free_motion="direct").q, runs["ik"].q)


def test_runs_from_threads_agree():
    results = [None] * 4

    def work(i):
        results[i] = ur5.move_place(method=METHODS[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for method, result in zip(METHODS, results):
        np.testing.assert_array_equal(result.q, ur5.move_place(method=method).q)


def test_a_crawling_task_is_refused_before_it_starts():
    # Regression: these grew the run until memory ran out.
    with pytest.raises(ur5.Ur5Error, match="more than max task steps = 1000000"):
        ur5.move_place(max_joint_speed=1e-6, max_steps=100)
    with pytest.raises(ur5.Ur5Error, match="tool speed = 1e-06 m/s"):
        ur5.trace(speed=1e-6)
    with pytest.raises(ur5.Ur5Error, match="^max_task_steps: got 0, it must be positive"):
        ur5.move_place(max_task_steps=0)


def test_a_run_stops_at_its_task_tick_cap():
    # Fixed goals, whose exponential convergence outlasts the estimate (along the joint paths
    # the run takes the estimated ticks exactly).
    direct = {"method": "rr", "free_motion": "direct"}
    whole = ur5.move_place(**direct).steps
    with pytest.raises(ur5.Ur5Error) as info:
        ur5.move_place(**direct, max_task_steps=1)
    estimate = float(str(info.value).split("about ")[1].split(" ticks")[0])
    cap = math.ceil(estimate)
    assert cap < whole
    result = ur5.move_place(**direct, max_task_steps=cap)
    assert result.steps == cap and not result.converged
    assert result.segments[-1].outcome.kind == "step_budget"


# ----------------------------------------------------------------------------------------------
# A transfer of your own

TRANSFER_DURATION = 12.0


def arc_over(t):
    """The user's transfer in closed form: from above the default start to above the default
    target (gripper down at z = 0.15 m) along a half ellipse 0.1 m higher in the middle, the
    gripper turning 0.4 rad about its pen and back, from rest to rest (a smoothstep)."""
    u = min(max(t / TRANSFER_DURATION, 0.0), 1.0)
    half_turn = math.pi * u * u * (3.0 - 2.0 * u)
    yaw = 0.4 * math.sin(half_turn)
    c, s = math.cos(-yaw), math.sin(-yaw)
    g = np.eye(4)
    g[:3, :3] = np.diag([1.0, -1.0, -1.0]) @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    g[:3, 3] = [0.3 * math.cos(half_turn), -0.45, 0.15 + 0.1 * math.sin(half_turn)]
    return g


def transfer_ticks(result, dt):
    """The joints and the transfer's time at each tick of its segment (k·dt from its start)."""
    on = result.segment == 3
    t = result.t[on]
    return result.q[on], t - (t[0] - dt)


@pytest.mark.parametrize("method, goal", [("ik", 1e-9), ("rr", 1e-4), ("dls", 1e-4)])
def test_a_transfer_function_is_followed_by_every_method(method, goal):
    result = ur5.move_place(method=method, transfer=ur5.PoseFunction(arc_over, TRANSFER_DURATION))
    assert result.converged, result.failure
    q, t = transfer_ticks(result, result.settings["dt"])
    # Its duration and the few ticks that bring the arm to rest within the limits.
    assert TRANSFER_DURATION - result.settings["dt"] <= t[-1] <= TRANSFER_DURATION + 0.1
    worst_position = worst_turn = 0.0
    for qk, tk in zip(q, t):
        gripper, wanted = ROBOT.tool_pose(ROBOT.fk(qk)), arc_over(tk)
        worst_position = max(worst_position, np.linalg.norm(gripper[:3, 3] - wanted[:3, 3]))
        cos = (np.trace(wanted[:3, :3].T @ gripper[:3, :3]) - 1.0) / 2.0
        worst_turn = max(worst_turn, math.acos(min(1.0, cos)))
    assert worst_position <= goal
    assert worst_turn <= max(goal, 1e-7)  # acos resolves angles to about 1e-8 rad


def test_a_transfer_trajectory_runs_as_the_function_sampled_at_the_ticks():
    by_function = ur5.move_place(method="rr", transfer=ur5.PoseFunction(arc_over, TRANSFER_DURATION))
    dt = by_function.settings["dt"]
    times = np.arange(0.0, TRANSFER_DURATION + dt / 2, dt)
    times[-1] = TRANSFER_DURATION
    sampled = ur5.Trajectory(times, np.array([arc_over(t) for t in times]))
    assert np.array_equal(ur5.move_place(method="rr", transfer=sampled).q, by_function.q)


def test_a_transfer_through_waypoints_keeps_their_rotation():
    points = [[0.3, -0.45, 0.15], [0.3, -0.45, 0.25], [-0.3, -0.45, 0.25], [-0.3, -0.45, 0.15]]
    result = ur5.move_place(method="ik", transfer=ur5.Waypoints(points, 0.05))
    assert result.converged, result.failure
    q, t = transfer_ticks(result, result.settings["dt"])
    # 80 cm at 5 cm/s, stopping at the two corners within the limits.
    assert t[-1] >= 0.8 / 0.05
    for qk in q:
        gripper = ROBOT.tool_pose(ROBOT.fk(qk))
        assert np.allclose(gripper[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-9)
        # On the path: above the goals' line and between them.
        x, y, z = gripper[:3, 3]
        assert abs(y + 0.45) < 1e-9 and 0.15 - 1e-9 <= z <= 0.25 + 1e-9 and abs(x) <= 0.3 + 1e-9


def test_bad_transfers_raise_before_any_motion():
    def shifted(t):
        g = arc_over(t)
        g[1, 3] += 1e-3
        return g

    with pytest.raises(ur5.Ur5Error, match=re.escape("transfer: cannot plan the task: the transfer starts 1.000e-3 m")):
        ur5.move_place(transfer=ur5.PoseFunction(shifted, TRANSFER_DURATION))
    with pytest.raises(ur5.Ur5Error, match="transfer: expected a Trajectory, Waypoints or PoseFunction, got ndarray"):
        ur5.move_place(transfer=np.eye(4))
    with pytest.raises(ur5.Ur5Error, match=r"transfer: .*cannot be followed: at its timing a joint would pass the speed limit"):
        ur5.move_place(method="rr", transfer=ur5.PoseFunction(lambda t: arc_over(t * 24.0), 0.5))

    def failing(t):
        raise KeyError("the user's bug")

    with pytest.raises(KeyError, match="the user's bug"):
        ur5.move_place(transfer=ur5.PoseFunction(failing, 1.0))
    with pytest.raises(ur5.Ur5Error, match="transfer: the Waypoints|transfer: .*strictly increasing|transfer: cannot plan"):
        ur5.move_place(transfer=ur5.Waypoints([[0.3, -0.45, 0.15], [0.3, -0.45, 0.15]], 0.05))
    with pytest.raises(ur5.Ur5Error, match="transfer: 1000000000000 s at dt = 0.008 s takes more than max_task_steps"):
        ur5.move_place(transfer=ur5.PoseFunction(failing, 1e12))
