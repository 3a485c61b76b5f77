"""Moving references and rules written in Python: Trajectory, Waypoints and PoseFunction
against their defining formulas (written here), a user's circle tracked by resolved rate, and
JacobianController running a Python rule with the stepper's shaping and checks."""

import math

import numpy as np
import pytest

import ur5

ROBOT = ur5.Robot.ur5()
Q0 = np.array([0.3, -1.2, 1.2, -1.6, -1.5, 0.2])
START = ROBOT.fk(Q0)
K, DT = 2.0, 0.008  # the precise preset of resolved rate


def circle_point(t, radius=0.05, period=10.0):
    # From rest to rest (a smoothstep of time), as the joints' acceleration limits need.
    u = min(max(t, 0.0), period) / period
    angle = 2 * math.pi * u * u * (3.0 - 2.0 * u)
    return START[:3, 3] + radius * np.array([math.cos(angle) - 1.0, math.sin(angle), 0.0])


def circle_pose(t):
    g = START.copy()
    g[:3, 3] = circle_point(t)
    return g


def run(controller):
    steps = list(controller)
    return steps, controller.outcome


def largest_distance(steps, point):
    return max(np.linalg.norm(s.pose[:3, 3] - point(s.t)) for s in steps)


# ----------------------------------------------------------------------------------------------
# A user's circle


def test_a_circle_given_as_a_function_is_tracked_within_0_1_mm():
    steps, outcome = run(ur5.ResolvedRate(ROBOT, Q0, ur5.PoseFunction(circle_pose, 10.0)))
    assert outcome.converged
    assert steps[-1].t >= 10.0
    assert largest_distance(steps, circle_point) < 1e-4


def test_a_sampled_circle_is_tracked_within_0_1_mm():
    times = np.arange(0, 1251) * DT
    path = ur5.Trajectory(times, np.array([circle_pose(t) for t in times]))
    steps, outcome = run(ur5.DampedLeastSquares(ROBOT, Q0, path))
    assert outcome.converged
    assert largest_distance(steps, circle_point) < 1e-4


# ----------------------------------------------------------------------------------------------
# Trajectory, Waypoints, PoseFunction


def rotation_about_z_through(point, angle):
    c, s = math.cos(angle), math.sin(angle)
    g = np.eye(4)
    g[:2, :2] = [[c, -s], [s, c]]
    g[:3, 3] = point - g[:3, :3] @ point
    return g


def test_a_trajectory_passes_its_samples_and_follows_the_screw_motion_between():
    point = np.array([0.4, -0.3, 0.2])
    a = START
    b = rotation_about_z_through(point, 1.5) @ a
    path = ur5.Trajectory([1.0, 3.0], np.array([a, b]))
    assert path.duration == 3.0 and path.times.tolist() == [1.0, 3.0]
    assert np.array_equal(path.pose(1.0), a) and np.array_equal(path.pose(3.0), b)
    assert np.array_equal(path.pose(0.0), a) and np.array_equal(path.pose(9.0), b)
    for s in np.linspace(0, 1, 11):
        expected = rotation_about_z_through(point, 1.5 * s) @ a
        assert np.allclose(path.pose(1.0 + 2.0 * s), expected, atol=1e-14)


def test_a_trajectory_reads_from_a_csv_file_of_pendant_poses(tmp_path):
    # Rotation vectors of known rotations: (0, pi, 0) is the gripper down, diag(-1, 1, -1);
    # (0, 0, pi/2) is a quarter turn about z; (pi/2, 0, 0) one about x.
    rotations = {
        (0.0, math.pi, 0.0): np.diag([-1.0, 1.0, -1.0]),
        (0.0, 0.0, math.pi / 2): np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
        (math.pi / 2, 0.0, 0.0): np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
    }
    lines = ["# t, p[x, y, z, rx, ry, rz]"]
    for k, r in enumerate(rotations):
        pose = f"{0.3 + 0.01 * k!r}, -0.4, 0.3, {r[0]!r}, {r[1]!r}, {r[2]!r}"
        lines.append(f"{0.5 * k!r}, p[{pose}]" if k % 2 else f"{0.5 * k!r}, {pose}")
    path = tmp_path / "reference.csv"
    path.write_text("\n".join(lines) + "\n")
    reference = ur5.Trajectory.read_csv(path)
    assert reference.times.tolist() == [0.0, 0.5, 1.0]
    for k, expected in enumerate(rotations.values()):
        g = reference.poses[k]
        assert np.allclose(g[:3, :3], expected, atol=1e-15)
        assert g[:3, 3].tolist() == [0.3 + 0.01 * k, -0.4, 0.3]
    path.write_text("0, 0.3, -0.4, 0.3, 0, 3.1, 0\n0, 0.3, -0.4, 0.3, 0, 3.1, 0\n")
    with pytest.raises(ur5.Ur5Error, match="line 2: .*must increase"):
        ur5.Trajectory.read_csv(str(path))
    with pytest.raises(FileNotFoundError):
        ur5.Trajectory.read_csv(tmp_path / "missing.csv")


def test_waypoints_move_along_their_edges_at_the_speed():
    points = START[:3, 3] + np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.05, 0]])
    path = ur5.Waypoints(points, 0.05, START[:3, :3])
    assert math.isclose(path.duration, 0.15 / 0.05)
    for t in np.linspace(0, 3, 31):
        d = 0.05 * t
        expected = points[0] + [d, 0, 0] if d <= 0.1 else points[1] + [0, d - 0.1, 0]
        assert np.allclose(path.pose(t)[:3, 3], expected, atol=1e-15)
        assert np.array_equal(path.pose(t)[:3, :3], START[:3, :3])
    down = ur5.Waypoints(points, 0.05).pose(0.0)[:3, :3]
    assert np.array_equal(down, np.diag([1.0, -1.0, -1.0]))


def distance_to_polyline(p, points):
    """The distance of p from the polyline through points (a plain segment-by-segment minimum)."""
    best = math.inf
    for a, b in zip(points[:-1], points[1:]):
        s = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(p - (a + s * (b - a)))))
    return best


def test_resolved_rate_follows_waypoints():
    points = START[:3, 3] + np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.05, 0]])
    path = ur5.Waypoints(points, 0.05, START[:3, :3])
    steps, outcome = run(ur5.ResolvedRate(ROBOT, Q0, path))
    assert outcome.converged
    # Within the default limits it stops at the corner: on the path, and longer than its
    # constant-speed duration.
    assert max(distance_to_polyline(s.pose[:3, 3], points) for s in steps) < 1e-4
    assert steps[-1].t > path.duration
    np.testing.assert_allclose(steps[-1].pose[:3, 3], points[-1], atol=1e-4)
    # Without limits it keeps the constant speed of path.pose(t).
    unlimited = {"max_joint_acceleration": math.inf, "max_joint_jerk": math.inf}
    steps, outcome = run(ur5.ResolvedRate(ROBOT, Q0, path, **unlimited))
    assert outcome.converged
    assert largest_distance(steps, lambda t: path.pose(t)[:3, 3]) < 1e-4


@pytest.mark.parametrize(
    "make,message",
    [
        (lambda: ur5.Trajectory([0.0, 0.0], np.array([START, START])), "times: "),
        (lambda: ur5.Trajectory([0.0, -1.0], np.array([START, START])), "times: "),
        (lambda: ur5.Trajectory([0.0], np.array([START, START])), "poses: 2 poses for 1 times"),
        (lambda: ur5.Trajectory([[0.0]], np.array([START])), "times: expected shape (N,)"),
        (lambda: ur5.Trajectory([0.0], np.array([np.ones((4, 4))])), "poses[0]:"),
        (lambda: ur5.Waypoints(np.zeros((1, 3)), 0.1), "points: 1 points"),
        (lambda: ur5.Waypoints(np.zeros((2, 2)), 0.1), "points: expected shape (N, 3)"),
        (lambda: ur5.Waypoints(np.eye(3), -1.0), "speed"),
        (lambda: ur5.Waypoints(np.eye(3), 0.1, np.ones((3, 3))), "rotation:"),
        (lambda: ur5.PoseFunction(42, 1.0), "function: expected a callable"),
        (lambda: ur5.PoseFunction(circle_pose, math.inf), "duration: "),
    ],
)
def test_bad_references_raise_naming_the_argument(make, message):
    with pytest.raises(ur5.Ur5Error) as raised:
        make()
    assert str(raised.value).startswith(message), str(raised.value)


def test_a_function_that_raises_stops_the_run_with_its_exception():
    def fails_later(t):
        if 0.5 < t < 9.0:
            raise KeyError("no pose here")
        return circle_pose(t)

    calls = []

    def counted(t):
        calls.append(t)
        return fails_later(t)

    controller = ur5.ResolvedRate(ROBOT, Q0, ur5.PoseFunction(counted, 10.0))
    steps = []
    with pytest.raises(KeyError, match="no pose here"):
        for step in controller:
            steps.append(step)
    # Every step run was yielded; the function is not called again after it raised.
    assert controller.outcome.reason == "non_finite" and controller.outcome.steps == len(steps)
    assert np.array_equal(controller.q, steps[-1].q)
    assert calls[-1] > 0.5 and len([t for t in calls if 0.5 < t < 9.0]) == 1
    assert list(controller) == []
    with pytest.raises(ZeroDivisionError):
        ur5.ResolvedRate(ROBOT, Q0, ur5.PoseFunction(lambda t: 1 / 0, 1.0))


def test_a_function_returning_no_pose_raises_ur5_error():
    bad = ur5.PoseFunction(lambda t: START if t < 0.1 or t == 1.0 else np.ones((4, 4)), 1.0)
    controller = ur5.TransposeJacobian(ROBOT, Q0, bad)
    with pytest.raises(ur5.Ur5Error, match=r"^goal: function\(t=0\.1\d*\): last row is"):
        list(controller)
    assert controller.outcome is not None and not controller.outcome.converged


# ----------------------------------------------------------------------------------------------
# A rule in Python


def resolved_rate_rule(q, J, xi, ff):
    return np.linalg.solve(J, ff - K * DT * xi)


def test_a_python_rule_runs_as_the_built_in_one():
    goal = ROBOT.fk(np.array([0.5, -1.0, 1.0, -1.5, -1.4, 0.4]))
    mine, outcome = run(ur5.JacobianController(ROBOT, Q0, goal, resolved_rate_rule))
    theirs, reference = run(ur5.ResolvedRate(ROBOT, Q0, goal))
    assert outcome.converged and reference.converged
    assert len(mine) == len(theirs)
    for a, b in zip(mine, theirs):
        assert np.allclose(a.q, b.q, atol=1e-10)


def test_a_python_rule_sees_the_state_and_follows_a_reference():
    seen = []

    def rule(q, J, xi, ff):
        seen.append((q, J))
        return resolved_rate_rule(q, J, xi, ff)

    steps, outcome = run(ur5.JacobianController(ROBOT, Q0, ur5.PoseFunction(circle_pose, 10.0), rule))
    assert outcome.converged and largest_distance(steps, circle_point) < 1e-4
    q, J = seen[5]
    assert np.array_equal(q, steps[4].q) and np.array_equal(J, ROBOT.body_jacobian(q))


def test_a_python_rule_is_shaped_and_checked():
    goal = ROBOT.fk(np.array([0.5, -1.0, 1.0, -1.5, -1.4, 0.4]))
    # Resolved rate at K = 5 /s, the gain the jerk limit supports.
    brisk = lambda q, J, xi, ff: np.linalg.solve(J, -5.0 * DT * xi)
    steps, outcome = run(
        ur5.JacobianController(ROBOT, Q0, goal, brisk, max_joint_acceleration=5.0, max_joint_jerk=50.0)
    )
    assert outcome.converged
    q = np.array([Q0] + [s.q for s in steps])
    qd = np.diff(q, axis=0) / DT
    assert np.abs(qd).max() <= 1.0 * (1 + 1e-9)
    assert np.abs(np.diff(np.vstack([np.zeros(6), qd]), axis=0) / DT).max() <= 5.0 * (1 + 1e-9)
    under = goal.copy()
    under[2, 3] = -0.5
    steps, outcome = run(ur5.JacobianController(ROBOT, Q0, under, resolved_rate_rule))
    assert outcome.reason == "floor"


@pytest.mark.parametrize(
    "rule,error,message",
    [
        (lambda q, J, xi, ff: np.zeros(5), ur5.Ur5Error, r"^rule: the value returned: "),
        (lambda q, J, xi, ff: [np.nan] * 6, ur5.Ur5Error, r"^rule: the value returned: "),
        (lambda q, J, xi, ff: "six", ur5.Ur5Error, r"^rule: the value returned: "),
        (lambda q, J, xi, ff: 1 / 0, ZeroDivisionError, "division"),
    ],
)
def test_a_failing_rule_raises(rule, error, message):
    goal = ROBOT.fk(np.array([0.5, -1.0, 1.0, -1.5, -1.4, 0.4]))
    with pytest.raises(error, match=message):
        list(ur5.JacobianController(ROBOT, Q0, goal, rule))
    with pytest.raises(ur5.Ur5Error, match="^rule: expected a callable"):
        ur5.JacobianController(ROBOT, Q0, goal, "not a rule")
