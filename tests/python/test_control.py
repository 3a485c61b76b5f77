"""Tests of the controllers of the Python binding: each an iterator of Step ending in an Outcome.

Reference values are computed here with the binding's kinematics (fk, manipulability) and NumPy:
the pose of each step is fk of its q, its errors are the distances to the goal, its joint speed
stays within the limit, and the run ends within the tolerances of the settings it reports.
"""

import itertools
import math

import numpy as np
import pytest

import ur5

Q0 = np.array([0.3, -1.2, 1.2, -1.6, -1.5, 0.2])
Q1 = np.array([0.8, -1.0, 1.0, -1.5, -1.4, 0.4])
ROBOT = ur5.Robot.ur5()


def shifted(q, dx=0.05, dy=-0.03, dz=0.04):
    """fk(q) moved by (dx, dy, dz) in base and turned by 0.1 rad about base z."""
    c, s = math.cos(0.1), math.sin(0.1)
    turn = np.eye(4)
    turn[:2, :2] = [[c, -s], [s, c]]
    g = turn @ ROBOT.fk(q)
    g[:3, 3] += [dx, dy, dz]
    return g


GOAL = shifted(Q0)

# name -> (constructor, goal argument for it)
# Without acceleration or jerk limits: transpose-Jacobian control heads for the fixed goal
# itself (within the limits it follows a line to it: test_motion_limits_hold_on_the_commanded_joints).
UNLIMITED = {"max_joint_acceleration": math.inf, "max_joint_jerk": math.inf}
CONTROLLERS = {
    "rr": lambda **kw: ur5.ResolvedRate(ROBOT, Q0, GOAL, **kw),
    "tj": lambda **kw: ur5.TransposeJacobian(ROBOT, Q0, GOAL, **{**UNLIMITED, **kw}),
    "tj adaptive": lambda **kw: ur5.TransposeJacobian(
        ROBOT, Q0, GOAL, step="adaptive", **{**UNLIMITED, **kw}
    ),
    "dls": lambda **kw: ur5.DampedLeastSquares(ROBOT, Q0, GOAL, **kw),
    "joint move": lambda **kw: ur5.JointMove(ROBOT, Q0, Q1, **kw),
    "cartesian line": lambda **kw: ur5.CartesianLine(ROBOT, Q0, GOAL, **kw),
}
FEEDBACK = ["rr", "tj", "tj adaptive", "dls"]


def goal_of(name):
    return ROBOT.fk(Q1) if name == "joint move" else GOAL


def rotation_angle(r):
    return math.acos(max(-1.0, min(1.0, (np.trace(r) - 1.0) / 2.0)))


# ----------------------------------------------------------------------------------------------
# Convergence and consistency


@pytest.mark.parametrize("name", CONTROLLERS)
def test_converges_on_a_reachable_goal(name):
    controller = CONTROLLERS[name]()
    assert controller.outcome is None
    np.testing.assert_array_equal(controller.q, Q0)
    assert "running" in repr(controller)
    steps = list(controller)
    outcome = controller.outcome
    assert outcome is not None
    assert outcome.kind == "converged" and outcome.converged
    assert outcome.reason is None and outcome.details == {}
    assert outcome.message == "converged"
    assert outcome.steps == len(steps) > 0
    last = steps[-1]
    assert (outcome.d_so3, outcome.d_r3) == (last.d_so3, last.d_r3)
    np.testing.assert_array_equal(controller.q, last.q)
    # Within the tolerances of the settings in use, measured here.
    goal = goal_of(name)
    settings = controller.settings
    pose = ROBOT.fk(last.q)
    position = np.linalg.norm(pose[:3, 3] - goal[:3, 3])
    angle = rotation_angle(goal[:3, :3].T @ pose[:3, :3])
    if name in FEEDBACK:
        assert position <= settings["position_tolerance"] * (1 + 1e-9)
        assert angle <= settings["rotation_tolerance"] * (1 + 1e-6)
    else:
        assert position < 1e-9 and angle < 1e-7
    # The iterator stays exhausted.
    assert list(controller) == []
    assert controller.outcome.steps == len(steps)
    assert "converged" in repr(controller) and "converged" in repr(outcome)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_steps_are_consistent(name):
    controller = CONTROLLERS[name]()
    dt = controller.settings["dt"]
    max_speed = controller.settings["max_joint_speed"]
    goal = goal_of(name)
    previous_q = Q0
    steps = list(controller)
    for k, step in enumerate(steps, start=1):
        assert step.t == pytest.approx(k * dt, rel=1e-12)
        assert step.q.shape == step.qd.shape == step.xi.shape == (6,)
        assert step.pose.shape == (4, 4) and step.pose.dtype == np.float64
        np.testing.assert_allclose(ROBOT.fk(step.q), step.pose, atol=1e-12)
        np.testing.assert_allclose(step.qd, (step.q - previous_q) / dt, atol=1e-9)
        assert np.abs(step.qd).max() <= max_speed * (1 + 1e-9)
        m = ROBOT.manipulability(step.q)
        assert step.sigma_min == pytest.approx(m["sigma_min"], rel=1e-6, abs=1e-12)
        assert step.inverse_condition == pytest.approx(m["inverse_condition"], rel=1e-6, abs=1e-12)
        assert step.det == pytest.approx(m["det"], rel=1e-6, abs=1e-12)
        previous_q = step.q
    # The errors of a fixed goal are the distances to it (the line's are to its moving pose).
    last = steps[-1]
    np.testing.assert_allclose(ROBOT.fk(last.q), last.pose, atol=1e-12)
    if name != "cartesian line":
        for step in steps[:: max(1, len(steps) // 20)] + [last]:
            assert step.d_r3 == pytest.approx(
                np.linalg.norm(step.pose[:3, 3] - goal[:3, 3]), abs=1e-12
            )
            assert step.d_so3 == pytest.approx(
                ur5.d_so3(step.pose[:3, :3], goal[:3, :3]), abs=1e-12
            )
    assert "Step(t=" in repr(last)


def test_feedback_errors_shrink():
    for name in FEEDBACK:
        d = [s.d_r3 for s in CONTROLLERS[name]()]
        assert d[-1] < 0.01 * d[0], name


def test_presets_and_options_reach_the_settings():
    rr = ur5.ResolvedRate(ROBOT, Q0, GOAL)
    assert rr.settings == {
        "gain": 2.0,
        "dt": 0.008,
        "position_tolerance": 1e-4,
        "rotation_tolerance": math.radians(0.01),
        "max_steps": 20000,
        "max_joint_speed": 1.0,
        "max_joint_acceleration": 5.0,
        "max_joint_jerk": 50.0,
        "singularity_threshold": 0.003,
        "floor_margin": 0.01,
    }
    course = ur5.TransposeJacobian(ROBOT, Q0, GOAL, preset="course").settings
    assert course["gain"] == 0.4 and course["position_tolerance"] == 0.05
    assert course["rotation_tolerance"] == pytest.approx(math.radians(5))
    assert course["max_steps"] == 200000
    assert ur5.TransposeJacobian(ROBOT, Q0, GOAL).settings["gain"] == 40.0
    custom = ur5.DampedLeastSquares(
        ROBOT, Q0, GOAL, gain=3.0, dt=0.004, rotation_tolerance=0.01, max_steps=7, floor_margin=-1.0
    ).settings
    assert (custom["gain"], custom["dt"], custom["rotation_tolerance"]) == (3.0, 0.004, 0.01)
    assert (custom["max_steps"], custom["floor_margin"]) == (7, -1.0)
    # The quintic (no acceleration limit) takes twice as long at half the speed limit.
    slow = ur5.JointMove(ROBOT, Q0, Q1, max_joint_speed=0.5, **UNLIMITED)
    fast = ur5.JointMove(ROBOT, Q0, Q1, **UNLIMITED)
    assert slow.duration == pytest.approx(2 * fast.duration, abs=0.01)
    assert len(list(fast)) == round(fast.duration / 0.008)
    line = ur5.CartesianLine(ROBOT, Q0, GOAL, speed=0.1)
    assert len(list(line)) == round(line.duration / 0.008)


def test_urdf_models_drive_the_jacobian_controllers():
    urdf = ur5.Robot.from_urdf_str(ur5.UR5_URDF)
    goal = urdf.fk(Q1)
    rr = ur5.ResolvedRate(urdf, Q0, goal)
    last = list(rr)[-1]
    assert rr.outcome.converged
    np.testing.assert_allclose(urdf.fk(last.q), last.pose, atol=1e-12)
    # A URDF of a UR arm has inverse kinematics, so a Cartesian line runs on it too.
    steps = list(ur5.CartesianLine(urdf, Q0, goal, speed=0.1))
    np.testing.assert_allclose(urdf.fk(steps[-1].q), goal, atol=1e-9)
    stack = ur5.Robot.from_urdf_str(ur5.UR5_URDF.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 0 1"/>'))
    with pytest.raises(ur5.Ur5Error, match="^robot: model 'ur5' is no UR arm"):
        ur5.CartesianLine(stack, Q0, stack.fk(Q1))


# ----------------------------------------------------------------------------------------------
# Other endings


LIMITS = dict(max_joint_acceleration=5.0, max_joint_jerk=50.0)


@pytest.mark.parametrize("name", ["rr", "tj", "tj adaptive", "dls", "joint move", "cartesian line"])
def test_motion_limits_hold_on_the_commanded_joints(name):
    """From rest at q0 to rest at the end (the last joints held), the finite differences of the
    commanded joints within the limits, each step's qd and qdd those differences."""
    controller = CONTROLLERS[name](**LIMITS)
    steps = list(controller)
    assert controller.outcome.converged, (name, controller.outcome)
    commanded = np.array([s.q for s in steps])
    q = np.vstack([Q0, Q0, Q0, commanded, commanded[-1], commanded[-1], commanded[-1]])
    v = np.diff(q, axis=0) / 0.008
    a = np.diff(v, axis=0) / 0.008
    jerk = np.diff(a, axis=0) / 0.008
    assert np.abs(v).max() <= 1.0 * (1 + 1e-9)
    assert np.abs(a).max() <= 5.0 * (1 + 1e-9), name
    assert np.abs(jerk).max() <= 50.0 * (1 + 1e-9), name
    n = len(steps)
    np.testing.assert_allclose([s.qd for s in steps], v[2 : 2 + n], atol=1e-9)
    np.testing.assert_allclose([s.qdd for s in steps], a[1 : 1 + n], atol=1e-6)


def test_step_budget():
    rr = ur5.ResolvedRate(ROBOT, Q0, GOAL, max_steps=5)
    assert len(list(rr)) == 5
    assert rr.outcome.kind == "step_budget" and not rr.outcome.converged
    assert rr.outcome.reason is None and rr.outcome.details == {}
    assert rr.outcome.message == "step budget spent"
    assert rr.outcome.d_r3 > 0.01


def test_floor_abort_names_the_point():
    below = ROBOT.fk(Q0)
    below[2, 3] = -0.2
    for controller in [
        ur5.ResolvedRate(ROBOT, Q0, below),
        ur5.TransposeJacobian(ROBOT, Q0, below),
        ur5.DampedLeastSquares(ROBOT, Q0, below),
        ur5.CartesianLine(ROBOT, Q0, below),
    ]:
        steps = list(controller)
        outcome = controller.outcome
        assert outcome.kind == "aborted" and outcome.reason == "floor", outcome
        assert set(outcome.details) == {"point", "z"}
        assert outcome.details["z"] < 0.01
        assert outcome.details["point"] in {
            "elbow", "wrist 1", "wrist 2", "wrist 3", "tool0", "gripper"
        }
        assert outcome.message.startswith("aborted: floor: the ")
        assert outcome.steps == len(steps)
        assert all(s.pose[2, 3] > 0.0 for s in steps)


def test_singular_abort_gives_the_measure():
    rr = ur5.ResolvedRate(ROBOT, Q0, GOAL, singularity_threshold=0.5)
    assert list(rr) == []
    outcome = rr.outcome
    assert (outcome.kind, outcome.reason, outcome.steps) == ("aborted", "singular", 0)
    assert outcome.details["measure"] in {"sigma_min", "inverse_condition", "det"}
    assert outcome.details["value"] < 0.5
    # Damped least squares has no threshold: it slows down instead.
    with pytest.raises(TypeError):
        ur5.DampedLeastSquares(ROBOT, Q0, GOAL, singularity_threshold=0.5)


def test_unreachable_and_branch_jump_of_a_line():
    far = ROBOT.fk(Q0)
    far[:3, 3] = [0.0, -1.5, 0.3]
    # A speed limit too high to stop it earlier with a branch jump near the edge of the reach.
    line = ur5.CartesianLine(
        ROBOT.with_max_speeds([1e6] * 6), Q0, far, max_joint_speed=1e6, **UNLIMITED
    )
    steps = list(line)
    outcome = line.outcome
    assert outcome.reason == "unreachable", outcome
    assert outcome.details["t"] == pytest.approx((len(steps) + 1) * 0.008)
    # A fast line needs a joint to move faster than the limit.
    jump = ur5.CartesianLine(ROBOT, Q0, GOAL, speed=50.0, **UNLIMITED)
    assert list(jump) == []
    assert jump.outcome.reason == "branch_jump"
    assert jump.outcome.details["joint"] in range(1, 7)
    assert abs(jump.outcome.details["delta"]) > 0.008


def test_a_controller_is_a_lazy_iterator():
    rr = ur5.ResolvedRate(ROBOT, Q0, GOAL)
    assert iter(rr) is rr
    first = list(itertools.islice(rr, 3))
    assert [s.t for s in first] == pytest.approx([0.008, 0.016, 0.024])
    assert rr.outcome is None
    np.testing.assert_array_equal(rr.q, first[-1].q)
    rest = list(rr)
    assert rr.outcome.steps == 3 + len(rest)


# ----------------------------------------------------------------------------------------------
# Input


def test_array_likes_are_accepted():
    reference = [s.q for s in ur5.ResolvedRate(ROBOT, Q0, GOAL)]
    strided = np.zeros((6, 3))
    strided[:, 2] = Q0
    big = np.zeros((8, 8))
    big[::2, ::2] = GOAL
    for q0, goal in [
        (Q0.tolist(), GOAL.tolist()),
        (tuple(Q0), np.asfortranarray(GOAL)),
        (strided[:, 2], big[::2, ::2]),
    ]:
        got = [s.q for s in ur5.ResolvedRate(ROBOT, q0, goal)]
        assert len(got) == len(reference)
        np.testing.assert_array_equal(got[-1], reference[-1])
    # float32: rounded inputs, still a valid rigid goal.
    rr = ur5.ResolvedRate(ROBOT, Q0.astype(np.float32), GOAL.astype(np.float32))
    list(rr)
    assert rr.outcome.converged
    move = ur5.JointMove(ROBOT, Q0.tolist(), Q1.astype(np.float32), max_steps=np.int64(10**6))
    assert np.allclose(list(move)[-1].q, Q1, atol=1e-6)


def _pose_with(index, value):
    g = GOAL.copy()
    g[index] = value
    return g


NOT_RIGID = GOAL.copy()
NOT_RIGID[:3, :3] *= 1.1
REFLECTION = GOAL @ np.diag([1.0, 1.0, -1.0, 1.0])
_rr = lambda **kw: ur5.ResolvedRate(ROBOT, Q0, GOAL, **kw)  # noqa: E731

BAD_INPUTS = {
    "negative gain": (lambda: _rr(gain=-1.0), "gain: got -1, it must be finite and positive"),
    # Regression: every digit of the number was printed (about 300 of them).
    "huge gain": (lambda: _rr(gain=-1e308), "gain: got -1e+308, it must be finite and positive"),
    "tiny dt": (lambda: _rr(dt=-1e-300), "dt: got -1e-300, it must be"),
    "zero gain": (lambda: ur5.TransposeJacobian(ROBOT, Q0, GOAL, gain=0.0), "gain:"),
    "nan gain": (lambda: ur5.DampedLeastSquares(ROBOT, Q0, GOAL, gain=np.nan), "gain: got NaN"),
    "zero dt": (lambda: _rr(dt=0.0), "dt: got 0"),
    "negative dt": (lambda: ur5.JointMove(ROBOT, Q0, Q1, dt=-0.008), "dt: got -0.008"),
    "inf dt": (lambda: ur5.CartesianLine(ROBOT, Q0, GOAL, dt=np.inf), "dt: got inf"),
    "position tolerance": (lambda: _rr(position_tolerance=-1e-3), "position_tolerance:"),
    "rotation tolerance": (lambda: _rr(rotation_tolerance=0.0), "rotation_tolerance:"),
    "max steps zero": (lambda: _rr(max_steps=0), "max_steps: got 0"),
    "max steps negative": (lambda: ur5.JointMove(ROBOT, Q0, Q1, max_steps=-3), "max_steps:"),
    "max steps float": (lambda: _rr(max_steps=10.5), "max_steps:"),
    "max steps huge": (lambda: _rr(max_steps=2**70), "max_steps:"),
    "max joint speed": (lambda: _rr(max_joint_speed=0.0), "max_joint_speed:"),
    "max joint acceleration": (
        lambda: _rr(max_joint_acceleration=-5.0),
        "max_joint_acceleration: got -5, it must be positive",
    ),
    "max joint jerk": (
        lambda: ur5.JointMove(ROBOT, Q0, Q1, max_joint_jerk=np.nan),
        "max_joint_jerk: got NaN",
    ),
    "sweep jerk": (lambda: ur5.sweep(n=1, max_joint_jerk=0.0), "max_joint_jerk: got 0"),
    "singularity threshold": (lambda: _rr(singularity_threshold=-0.1), "singularity_threshold:"),
    "floor margin": (lambda: _rr(floor_margin=np.nan), "floor_margin: got NaN"),
    "preset": (lambda: _rr(preset="fast"), "preset: expected 'precise' or 'course'"),
    "step": (lambda: ur5.TransposeJacobian(ROBOT, Q0, GOAL, step="buss"), "step:"),
    "damping band": (
        lambda: ur5.DampedLeastSquares(ROBOT, Q0, GOAL, damping_band=0.0),
        "damping_band:",
    ),
    "damping max": (
        lambda: ur5.DampedLeastSquares(ROBOT, Q0, GOAL, damping_max=-1.0),
        "damping_max:",
    ),
    "speed": (lambda: ur5.CartesianLine(ROBOT, Q0, GOAL, speed=0.0), "speed: got 0"),
    "angular speed": (
        lambda: ur5.CartesianLine(ROBOT, Q0, GOAL, angular_speed=np.nan),
        "angular_speed:",
    ),
    "nan goal": (lambda: ur5.ResolvedRate(ROBOT, Q0, _pose_with((0, 3), np.nan)), "goal:"),
    "inf goal": (lambda: ur5.TransposeJacobian(ROBOT, Q0, _pose_with((2, 2), np.inf)), "goal:"),
    "non-rigid goal": (lambda: ur5.DampedLeastSquares(ROBOT, Q0, NOT_RIGID), "goal: rotation"),
    "reflected goal": (lambda: ur5.CartesianLine(ROBOT, Q0, REFLECTION), "goal: rotation"),
    "goal last row": (lambda: ur5.ResolvedRate(ROBOT, Q0, _pose_with((3, 1), 0.2)), "goal:"),
    "goal shape": (lambda: ur5.ResolvedRate(ROBOT, Q0, np.eye(3)), "goal: expected shape (4, 4)"),
    "goal text": (lambda: ur5.ResolvedRate(ROBOT, Q0, "goal"), "goal:"),
    "q0 shape": (lambda: ur5.ResolvedRate(ROBOT, Q0[:5], GOAL), "q0: expected shape (6,)"),
    "q0 batch": (lambda: ur5.JointMove(ROBOT, np.zeros((2, 6)), Q1), "q0: expected shape (6,)"),
    "q0 nan": (lambda: ur5.CartesianLine(ROBOT, [0, 0, np.nan, 0, 0, 0], GOAL), "q0: joint 3"),
    "q1 inf": (lambda: ur5.JointMove(ROBOT, Q0, [np.inf] + [0] * 5), "q1: joint 1"),
    "q1 beyond limits": (
        lambda: ur5.JointMove(ROBOT, Q0, [0, 0, 7.0, 0, 0, 0]),
        "q1: joint 3 is 7 rad, outside its limits",
    ),
}


@pytest.mark.parametrize("call, prefix", BAD_INPUTS.values(), ids=BAD_INPUTS.keys())
def test_bad_input_raises_ur5_error(call, prefix):
    with pytest.raises(ur5.Ur5Error) as info:
        call()
    assert isinstance(info.value, ValueError)
    assert str(info.value).startswith(prefix), str(info.value)


def test_options_are_keyword_only():
    with pytest.raises(TypeError):
        ur5.ResolvedRate(ROBOT, Q0, GOAL, "precise")
    with pytest.raises(TypeError):
        ur5.ResolvedRate(ROBOT, Q0, GOAL, gains=1.0)


def test_extreme_values_do_not_panic():
    # Every run either refuses its input or ends on its own; none panics.
    for value in [1e300, -1e300, 1e-300, -0.0, 1e10]:
        q = np.full(6, value)
        goal = np.eye(4)
        goal[:3, 3] = value
        runs = [
            lambda: ur5.ResolvedRate(ROBOT, q, GOAL),
            lambda: ur5.TransposeJacobian(ROBOT, Q0, goal, step="adaptive"),
            lambda: ur5.DampedLeastSquares(ROBOT, q, goal),
            lambda: ur5.JointMove(ROBOT, q, Q1),
            lambda: ur5.JointMove(ROBOT, Q0, q),
            lambda: ur5.CartesianLine(ROBOT, q, GOAL),
            lambda: ur5.ResolvedRate(ROBOT, Q0, GOAL, gain=value or 1.0, max_steps=50),
            lambda: ur5.JointMove(ROBOT, Q0, Q1, dt=abs(value) or 1.0, max_steps=50),
            lambda: ur5.CartesianLine(ROBOT, Q0, GOAL, speed=abs(value) or 1.0, max_steps=50),
        ]
        for run in runs:
            try:
                controller = run()
            except ur5.Ur5Error:
                continue
            for _ in itertools.islice(controller, 3000):
                pass
