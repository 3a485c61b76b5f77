"""Tests of the Python binding `ur5` against an independent NumPy model of the UR5.

The reference is the standard DH product A_1(q1) ... A_6(q6), A = Rz(theta) Tz(d) Tx(a) Rx(alpha),
with Universal Robots' published UR5 table; Jacobians are checked against central finite
differences of it. Twists are (v, w), linear part first.
"""

import doctest
import errno
import math
import re
import threading

import numpy as np
import pytest

import ur5

D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)

BRANCH_LABELS = {"shoulder": {"left", "right"}, "elbow": {"up", "down"}, "wrist": {"up", "down"}}


# ----------------------------------------------------------------------------------------------
# Independent NumPy reference


def dh(theta, d, a, alpha):
    """Standard DH link transform Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_frames(q):
    """DH frames 1..6 in frame 0, shape (6, 4, 4)."""
    g = np.eye(4)
    out = []
    for i in range(6):
        g = g @ dh(q[i], D[i], A[i], ALPHA[i])
        out.append(g)
    return np.array(out)


def fk_dh(q):
    return dh_frames(q)[-1]


def inv(g):
    r, p = g[:3, :3], g[:3, 3]
    out = np.eye(4)
    out[:3, :3] = r.T
    out[:3, 3] = -r.T @ p
    return out


def vee(m):
    """(v, w) of a 4x4 matrix [[w^, v], [0, 0]]."""
    return np.array([m[0, 3], m[1, 3], m[2, 3], m[2, 1], m[0, 2], m[1, 0]])


def jacobians_fd(q, h=1e-6):
    """Body and space Jacobians by central differences of fk_dh."""
    g = fk_dh(q)
    g_inv = inv(g)
    body = np.empty((6, 6))
    space = np.empty((6, 6))
    for i in range(6):
        e = np.zeros(6)
        e[i] = h
        dg = (fk_dh(q + e) - fk_dh(q - e)) / (2 * h)
        body[:, i] = vee(g_inv @ dg)
        space[:, i] = vee(dg @ g_inv)
    return body, space


def rz(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def wrap(q):
    return (np.asarray(q) + math.pi) % (2 * math.pi) - math.pi


def pose_error(g, g_desired):
    """(d_SO3, d_R3) computed with NumPy."""
    return (
        np.linalg.norm(g[:3, :3] - g_desired[:3, :3]),
        np.linalg.norm(g[:3, 3] - g_desired[:3, 3]),
    )


# ----------------------------------------------------------------------------------------------
# Fixtures


@pytest.fixture(scope="module")
def robot():
    return ur5.Robot.ur5()


@pytest.fixture(scope="module")
def urdf_robot():
    return ur5.Robot.from_urdf_str(ur5.UR5_URDF)


def random_q(n, seed):
    return np.random.default_rng(seed).uniform(-math.pi, math.pi, size=(n, 6))


Q_GENERIC = np.array([0.1, -1.2, 1.4, -1.8, -1.5707963, 0.3])


# ----------------------------------------------------------------------------------------------
# Model


def test_model_properties(robot):
    assert robot.name == "ur5"
    assert robot.joint_names == [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    ]
    limits = robot.limits
    assert limits.shape == (6, 2) and limits.dtype == np.float64
    # Every joint turns ±2π but the elbow, ±π as in Universal Robots' ROS description.
    expected = np.tile([-2 * math.pi, 2 * math.pi], (6, 1))
    expected[2] = [-math.pi, math.pi]
    np.testing.assert_array_equal(limits, expected)
    assert "ur5" in repr(robot)
    assert isinstance(ur5.UR5_URDF, str) and "<robot" in ur5.UR5_URDF
    assert ur5.__version__


def test_package_docstring_example():
    assert doctest.testmod(ur5).failed == 0
    assert doctest.testmod(ur5.se3).failed == 0


def test_all_names_exist():
    for name in ur5.__all__:
        assert hasattr(ur5, name), name
    assert issubclass(ur5.Ur5Error, ValueError)


# ----------------------------------------------------------------------------------------------
# Forward kinematics and Jacobians


@pytest.mark.parametrize("seed", range(4))
def test_fk_matches_dh_product(robot, seed):
    for q in random_q(25, seed):
        g = robot.fk(q)
        assert g.shape == (4, 4) and g.dtype == np.float64
        np.testing.assert_allclose(g, fk_dh(q), rtol=0, atol=1e-12)


def test_fk_at_zero(robot):
    np.testing.assert_allclose(robot.fk(np.zeros(6)), fk_dh(np.zeros(6)), rtol=0, atol=1e-15)


@pytest.mark.parametrize("seed", range(3))
def test_frames_match_dh_frames(robot, seed):
    for q in random_q(10, seed):
        frames = robot.frames(q)
        assert frames.shape == (6, 4, 4)
        np.testing.assert_allclose(frames, dh_frames(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(frames[-1], robot.fk(q), rtol=0, atol=1e-15)


@pytest.mark.parametrize("seed", range(3))
def test_jacobians_match_finite_differences(robot, seed):
    for q in random_q(10, 100 + seed):
        body_fd, space_fd = jacobians_fd(q)
        body, space = robot.body_jacobian(q), robot.space_jacobian(q)
        assert body.shape == space.shape == (6, 6)
        assert body.dtype == space.dtype == np.float64
        np.testing.assert_allclose(body, body_fd, rtol=0, atol=1e-8)
        np.testing.assert_allclose(space, space_fd, rtol=0, atol=1e-8)


def test_space_jacobian_is_adjoint_of_body(robot):
    for q in random_q(10, 7):
        g = robot.fk(q)
        r, p = g[:3, :3], g[:3, 3]
        p_hat = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
        ad = np.block([[r, p_hat @ r], [np.zeros((3, 3)), r]])
        np.testing.assert_allclose(
            robot.space_jacobian(q), ad @ robot.body_jacobian(q), rtol=0, atol=1e-12
        )


@pytest.mark.parametrize("n", [17, 5000])  # 5000 rows run on all cores
def test_batched_equals_looped(robot, n):
    qs = random_q(n, 11)
    for method, shape in [
        (robot.fk, (4, 4)),
        (robot.body_jacobian, (6, 6)),
        (robot.space_jacobian, (6, 6)),
        (robot.frames, (6, 4, 4)),
    ]:
        batched = method(qs)
        assert batched.shape == (n, *shape) and batched.dtype == np.float64
        looped = np.array([method(q) for q in qs])
        np.testing.assert_array_equal(batched, looped)
        assert method(np.zeros((0, 6))).shape == (0, *shape)


def test_batched_calls_from_threads(robot):
    qs = random_q(2000, 12)
    expected = robot.fk(qs)
    results = [None] * 4

    def work(i):
        results[i] = robot.fk(qs)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        np.testing.assert_array_equal(r, expected)


def test_manipulability(robot):
    q = Q_GENERIC
    m = robot.manipulability(q)
    assert set(m) == {"sigma_min", "inverse_condition", "det"}
    sv = np.linalg.svd(robot.body_jacobian(q), compute_uv=False)
    assert m["sigma_min"] == pytest.approx(sv.min(), rel=1e-9)
    assert m["inverse_condition"] == pytest.approx(sv.min() / sv.max(), rel=1e-9)
    assert m["det"] == pytest.approx(abs(np.linalg.det(robot.body_jacobian(q))), rel=1e-9)
    stretched = robot.manipulability([0.0, -1.0, 0.0, -1.0, 1.0, 0.0])  # sin q3 = 0
    assert stretched["det"] < 1e-12 and stretched["sigma_min"] < 1e-9


# ----------------------------------------------------------------------------------------------
# Inverse kinematics


def check_solutions(robot, pose, solutions):
    for s in solutions:
        assert isinstance(s, ur5.IkSolution)
        assert s.q.shape == (6,) and s.q.dtype == np.float64
        assert np.all(np.abs(s.q) <= math.pi + 1e-12)
        d_so3, d_r3 = pose_error(fk_dh(s.q), pose)
        assert d_so3 <= 1e-9 and d_r3 <= 1e-9
        assert s.shoulder in BRANCH_LABELS["shoulder"]
        assert s.elbow in BRANCH_LABELS["elbow"]
        assert s.wrist in BRANCH_LABELS["wrist"]


@pytest.mark.parametrize("seed", range(4))
def test_ik_recovers_every_solution(robot, seed):
    counts = []
    for q in random_q(50, 200 + seed):
        pose = fk_dh(q)
        solutions = robot.ik(pose)
        assert isinstance(solutions, list)
        check_solutions(robot, pose, solutions)
        distance = min(np.abs(wrap(s.q - wrap(q))).max() for s in solutions)
        assert distance < 1e-8
        branches = {(s.shoulder, s.elbow, s.wrist) for s in solutions}
        assert len(branches) == len(solutions)
        # Some poses of the whole joint space are out of reach for one shoulder or elbow
        # branch; then `ik_reason` says why.
        assert len(solutions) in (2, 4, 6, 8)
        assert (robot.ik_reason(pose) is None) == (len(solutions) == 8)
        counts.append(len(solutions))
    assert counts.count(8) >= 30  # generic poses have all eight


def test_ik_generic_pose(robot):
    pose = robot.fk(Q_GENERIC)
    solutions = robot.ik(pose)
    assert len(solutions) == 8
    check_solutions(robot, pose, solutions)
    s = solutions[0]
    text = repr(s)
    assert text.startswith("IkSolution(q=[") and f"shoulder='{s.shoulder}'" in text
    q = s.q
    q[:] = 99.0
    assert np.abs(s.q).max() <= math.pi  # q is a copy
    assert s == solutions[0] and s != solutions[1]


def test_ik_wrist_singular_uses_q6_preferred(robot):
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.0, 0.7])
    pose = fk_dh(q)
    solutions = robot.ik(pose, q6_preferred=0.7)
    assert solutions
    check_solutions(robot, pose, solutions)
    # Where the wrist is singular, one wrist branch keeps the preferred q6, the flipped one adds pi.
    singular = [s for s in solutions if abs(math.sin(s.q[4])) < 1e-9]
    assert singular
    for s in singular:
        offset = abs(math.remainder(s.q[5] - 0.7, 2 * math.pi))
        assert offset == pytest.approx(0.0, abs=1e-12) or offset == pytest.approx(math.pi, abs=1e-12)
    assert any(s.q[5] == pytest.approx(0.7) for s in singular)
    assert len(solutions) == 8


def test_ik_nearest_and_reference(robot):
    pose = robot.fk(Q_GENERIC)
    nearest = robot.ik_nearest(pose, Q_GENERIC)
    assert nearest is not None
    np.testing.assert_allclose(nearest.q, Q_GENERIC, rtol=0, atol=1e-8)
    # Current values beyond ±π pick the 2π-shifted angles within the limits.
    shifted = Q_GENERIC + np.array([0, 2 * math.pi, 0, 0, 0, -2 * math.pi])
    nearest = robot.ik_nearest(pose, shifted)
    assert nearest is not None
    np.testing.assert_allclose(nearest.q, shifted, rtol=0, atol=1e-8)
    course = robot.ik_course(pose)
    assert course is not None
    assert (course.elbow, course.shoulder) == ("up", "right")
    assert course in robot.ik(pose)


@pytest.mark.parametrize("n", [9, 600])  # 600 poses run on all cores
def test_ik_batch_equals_looped(robot, n):
    poses = robot.fk(random_q(n, 300))
    poses = np.concatenate([poses, [np.array(UNREACHABLE)]])
    batched = robot.ik_batch(poses, q6_preferred=0.2)
    assert isinstance(batched, list) and len(batched) == n + 1
    looped = [robot.ik(p, q6_preferred=0.2) for p in poses]
    assert batched == looped
    assert batched[-1] == []
    assert robot.ik_batch(np.zeros((0, 4, 4))) == []


UNREACHABLE = [[1.0, 0, 0, 3.0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]]


def test_ik_unreachable(robot):
    assert robot.ik(UNREACHABLE) == []
    reason = robot.ik_reason(UNREACHABLE)
    assert isinstance(reason, str) and reason
    assert robot.ik_nearest(UNREACHABLE, Q_GENERIC) is None
    assert robot.ik_course(UNREACHABLE) is None
    # Wrist centre on the base axis.
    on_axis = np.eye(4)
    on_axis[2, 3] = 0.5
    assert robot.ik(on_axis) == []
    assert "base axis" in robot.ik_reason(on_axis)


def test_extreme_values_do_not_panic(robot):
    for value in [1e300, -1e300, 1e-300, -0.0]:
        q = np.full(6, value)
        assert robot.fk(q).shape == (4, 4)
        robot.body_jacobian(q)
        robot.manipulability(q)
        pose = np.eye(4)
        pose[:3, 3] = value
        assert isinstance(robot.ik(pose, q6_preferred=value), list)
        robot.ik_reason(pose)
        robot.ik_nearest(pose, q)


# ----------------------------------------------------------------------------------------------
# URDF model


def test_urdf_model_is_ur5_turned_about_z(robot, urdf_robot, tmp_path):
    path = tmp_path / "ur5.urdf"
    path.write_text(ur5.UR5_URDF)
    from_file = ur5.Robot.from_urdf(path)
    from_str_path = ur5.Robot.from_urdf(str(path), base_link="base_link", tip_link="tool0")
    np.testing.assert_allclose(ur5.base_in_base_link(), rz(math.pi), rtol=0, atol=1e-15)
    for model in [urdf_robot, from_file, from_str_path]:
        assert model.joint_names == robot.joint_names
        np.testing.assert_allclose(model.limits, robot.limits)
        for q in random_q(10, 400):
            np.testing.assert_allclose(model.fk(q), rz(math.pi) @ robot.fk(q), atol=1e-12)
            np.testing.assert_allclose(model.body_jacobian(q), robot.body_jacobian(q), atol=1e-12)
        qs = random_q(5, 401)
        np.testing.assert_allclose(model.fk(qs), rz(math.pi) @ robot.fk(qs), atol=1e-12)


def test_regression_urdf_chain_from_base_was_refused(robot, tmp_path):
    # `base` hangs off `base_link`: the chain runs up that fixed joint, then down to tool0, and
    # is the DH arm in the controller's base frame.
    path = tmp_path / "ur5.urdf"
    path.write_text(ur5.UR5_URDF)
    model = ur5.Robot.from_urdf(path, "base", "tool0")
    reverse = ur5.Robot.from_urdf_str(ur5.UR5_URDF, "tool0", "base")
    assert reverse.joint_names == robot.joint_names[::-1]
    for q in random_q(10, 410):
        np.testing.assert_allclose(model.fk(q), fk_dh(q), atol=1e-12)
        np.testing.assert_allclose(reverse.fk(q[::-1]), inv(fk_dh(q)), atol=1e-12)


def test_regression_deep_urdf_crashed_python(tmp_path):
    # The XML parser recurses once per level: 20,000 levels overflowed its stack (SIGSEGV).
    deep = "<a>" * 20000 + "</a>" * 20000
    with pytest.raises(ur5.Ur5Error, match=r"^xml: URDF: line 1: elements nest deeper than 64"):
        ur5.Robot.from_urdf_str(deep)
    path = tmp_path / "deep.urdf"
    path.write_text("<a>" * 40000 + "</a>" * 40000)
    assert path.stat().st_size == 280000
    with pytest.raises(ur5.Ur5Error, match=r"^path: URDF: line 1: elements nest deeper"):
        ur5.Robot.from_urdf(path)
    # One level more than the limit, one element per line: named by the line that opens it.
    with pytest.raises(ur5.Ur5Error, match=r"^xml: URDF: line 65: "):
        ur5.Robot.from_urdf_str("<a>\n" * 65 + "</a>" * 65)


def test_urdf_size_limit(tmp_path):
    limit = 8 << 20
    padded = ur5.UR5_URDF + " " * (limit + 1 - len(ur5.UR5_URDF))
    with pytest.raises(ur5.Ur5Error, match=r"^xml: URDF: the document is larger than 8 MiB"):
        ur5.Robot.from_urdf_str(padded)
    assert ur5.Robot.from_urdf_str(padded[:limit]).joint_names == ur5.Robot.ur5().joint_names
    path = tmp_path / "large.urdf"
    path.write_text(padded)
    with pytest.raises(ur5.Ur5Error, match=r"^path: URDF: the document is larger than 8 MiB"):
        ur5.Robot.from_urdf(path)


def test_poses_are_in_the_named_base_frame(urdf_robot):
    assert ur5.Robot.ur5().base_frame == "base"
    assert urdf_robot.base_frame == "base_link"
    q = np.array([0.3, -1.2, 1.4, -1.8, -1.5, 0.2])
    in_base = ur5.Robot.from_urdf_str(ur5.UR5_URDF, "base", "tool0")
    assert in_base.base_frame == "base"
    assert np.abs(in_base.fk(q) - ur5.Robot.ur5().fk(q)).max() < 1e-12
    base_in_base_link = np.diag([-1.0, -1.0, 1.0, 1.0])
    assert np.abs(urdf_robot.fk(q) - base_in_base_link @ ur5.Robot.ur5().fk(q)).max() < 1e-12


def test_a_urdf_of_a_ur_arm_has_ik(urdf_robot):
    # The URDF's chain is the UR5 in base_link: every configuration comes back by its own fk.
    q = np.array([0.3, -1.2, 1.4, -1.8, -1.5, 0.2])
    solutions = urdf_robot.ik(urdf_robot.fk(q))
    assert len(solutions) == 8
    assert min(np.abs(s.q - q).max() for s in solutions) < 1e-9


def test_a_chain_that_is_no_ur_arm_has_no_ik():
    stack = ur5.Robot.from_urdf_str(ur5.UR5_URDF.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 0 1"/>'))
    with pytest.raises(ur5.Ur5Error, match="inverse kinematics: model `ur5` is no UR arm"):
        stack.ik(np.eye(4))
    with pytest.raises(ur5.Ur5Error):
        stack.ik_batch(np.eye(4)[None])


# ----------------------------------------------------------------------------------------------
# Frames and metrics


def test_gripper_frames():
    g = ur5.gripper_in_tool0()
    expected = rz(-math.pi / 2)
    expected[2, 3] = ur5.GRIPPER_LENGTH
    np.testing.assert_allclose(g, expected, rtol=0, atol=1e-15)
    tool0 = fk_dh(Q_GENERIC)
    gripper = ur5.gripper_pose(tool0)
    np.testing.assert_allclose(gripper, tool0 @ g, atol=1e-15)
    np.testing.assert_allclose(ur5.tool0_goal(gripper), tool0, atol=1e-14)
    np.testing.assert_allclose(ur5.to_base_link(tool0), rz(math.pi) @ tool0, atol=1e-15)
    np.testing.assert_allclose(ur5.from_base_link(ur5.to_base_link(tool0)), tool0, atol=1e-15)


def test_distances():
    r = fk_dh(Q_GENERIC)[:3, :3]
    for theta in [0.0, 0.3, 2.0, math.pi]:
        rd = rz(theta)[:3, :3] @ r
        assert ur5.d_so3(r, rd) == pytest.approx(2 * math.sqrt(2) * abs(math.sin(theta / 2)))
        assert ur5.d_so3(r, rd) == pytest.approx(np.linalg.norm(r - rd), abs=1e-15)
    assert ur5.d_r3([1.0, 2.0, 3.0], [1.0, 2.0, 5.0]) == pytest.approx(2.0)


# ----------------------------------------------------------------------------------------------
# Input conversion


def test_array_likes_are_accepted(robot):
    q = Q_GENERIC
    g = robot.fk(q)
    np.testing.assert_array_equal(robot.fk(list(q)), g)
    np.testing.assert_array_equal(robot.fk(tuple(q)), g)
    q32 = q.astype(np.float32)
    np.testing.assert_array_equal(robot.fk(q32), robot.fk(q32.astype(np.float64)))
    strided = np.zeros((6, 3))
    strided[:, 1] = q
    assert not strided[:, 1].flags.c_contiguous
    np.testing.assert_array_equal(robot.fk(strided[:, 1]), g)
    np.testing.assert_array_equal(robot.fk(q[::-1].copy()[::-1]), g)  # negative stride
    np.testing.assert_array_equal(robot.fk(np.zeros(6, dtype=np.int64)), robot.fk(np.zeros(6)))
    readonly = q.copy()
    readonly.flags.writeable = False
    np.testing.assert_array_equal(robot.fk(readonly), g)
    np.testing.assert_array_equal(robot.fk(q.astype(">f8")), g)  # big-endian
    np.testing.assert_array_equal(robot.fk(np.broadcast_to(q, (3, 6))), np.stack([g] * 3))
    # Batches: nested lists, float32, strided rows and columns.
    qs = random_q(6, 500)
    np.testing.assert_array_equal(robot.fk(qs.tolist()), robot.fk(qs))
    wide = np.zeros((12, 12))
    wide[::2, ::2] = qs
    np.testing.assert_array_equal(robot.body_jacobian(wide[::2, ::2]), robot.body_jacobian(qs))
    np.testing.assert_array_equal(
        robot.fk(qs.astype(np.float32)), robot.fk(qs.astype(np.float32).astype(np.float64))
    )
    # Poses: lists, Fortran order, strided, float32 (projected onto SO(3)).
    pose = robot.fk(q)
    n = len(robot.ik(pose))
    assert len(robot.ik(pose.tolist())) == n
    assert len(robot.ik(np.asfortranarray(pose))) == n
    big = np.zeros((8, 8))
    big[::2, ::2] = pose
    assert len(robot.ik(big[::2, ::2])) == n
    assert robot.ik(pose.astype(np.float32))
    assert ur5.d_so3(pose[:3, :3].tolist(), pose[:3, :3].astype(np.float32)) < 1e-6
    poses = robot.fk(qs)
    assert robot.ik_batch(poses.tolist()) == robot.ik_batch(poses)


# ----------------------------------------------------------------------------------------------
# Errors


def _bad_row(n, row, joint, value=np.nan):
    qs = np.zeros((n, 6))
    qs[row, joint] = value
    return qs


def _pose_with(index, value):
    g = np.eye(4)
    g[index] = value
    return g


BAD_ROTATION = _pose_with((0, 0), 1.1)
REFLECTION = np.diag([1.0, 1.0, -1.0, 1.0])
BAD_LAST_ROW = _pose_with((3, 0), 0.5)
_robot = ur5.Robot.ur5()
_pose_batch = np.stack([np.eye(4)] * 4)
_pose_batch[2, 0, 3] = np.inf

BAD_INPUTS = {
    "fk short q": (lambda: _robot.fk(np.zeros(5)), "q"),
    "fk 3-D q": (lambda: _robot.fk(np.zeros((2, 6, 1))), "q"),
    "fk q (2, 3)": (lambda: _robot.fk(np.zeros((2, 3))), "q"),
    "fk scalar": (lambda: _robot.fk(1.0), "q"),
    "fk nan": (lambda: _robot.fk([0, np.nan, 0, 0, 0, 0]), "q: joint 2"),
    "fk inf": (lambda: _robot.fk([0, 0, 0, 0, 0, np.inf]), "q: joint 6"),
    "fk text": (lambda: _robot.fk("abcdef"), "q"),
    "fk ragged": (lambda: _robot.fk([[0.0] * 6, [0.0] * 5]), "q"),
    "fk None": (lambda: _robot.fk(None), "q"),
    "fk batch nan": (lambda: _robot.fk(_bad_row(5, 3, 1)), "q[3]: joint 2 is NaN"),
    "body batch inf": (lambda: _robot.body_jacobian(_bad_row(4, 1, 0, -np.inf)), "q[1]: joint 1"),
    "frames batch inf": (lambda: _robot.frames(_bad_row(2, 0, 5, np.inf)), "q[0]: joint 6"),
    "space nan": (lambda: _robot.space_jacobian(np.full(6, np.nan)), "q: joint 1"),
    "frames shape": (lambda: _robot.frames(np.zeros(7)), "q"),
    "manipulability shape": (lambda: _robot.manipulability(np.zeros((2, 5))), "q"),
    "manipulability nan": (lambda: _robot.manipulability([np.nan] * 6), "q: joint 1"),
    "ik 3x3": (lambda: _robot.ik(np.eye(3)), "pose"),
    "ik nan": (lambda: _robot.ik(_pose_with((1, 3), np.nan)), "pose"),
    "ik inf": (lambda: _robot.ik(_pose_with((0, 1), np.inf)), "pose"),
    "ik not orthonormal": (lambda: _robot.ik(BAD_ROTATION), "pose"),
    "ik reflection": (lambda: _robot.ik(REFLECTION), "pose"),
    "ik last row": (lambda: _robot.ik(BAD_LAST_ROW), "pose"),
    "ik q6_preferred nan": (lambda: _robot.ik(np.eye(4), q6_preferred=np.nan), "q6_preferred"),
    "ik_reason bad": (lambda: _robot.ik_reason(BAD_ROTATION), "pose"),
    "ik_course bad": (lambda: _robot.ik_course(np.zeros((4, 4))), "pose"),
    "ik_nearest bad pose": (lambda: _robot.ik_nearest(BAD_ROTATION, np.zeros(6)), "pose"),
    "ik_nearest current inf": (
        lambda: _robot.ik_nearest(np.eye(4), [0, 0, np.inf, 0, 0, 0]),
        "current: joint 3",
    ),
    "ik_nearest current shape": (lambda: _robot.ik_nearest(np.eye(4), np.zeros(3)), "current"),
    "ik_batch one pose": (lambda: _robot.ik_batch(np.eye(4)), "poses"),
    "ik_batch row inf": (lambda: _robot.ik_batch(_pose_batch), "poses[2]"),
    "d_so3 R": (lambda: ur5.d_so3(BAD_ROTATION[:3, :3], np.eye(3)), "R"),
    "d_so3 Rd": (lambda: ur5.d_so3(np.eye(3), REFLECTION[:3, :3]), "Rd"),
    "d_so3 shape": (lambda: ur5.d_so3(np.eye(4), np.eye(3)), "R"),
    "d_so3 nan": (lambda: ur5.d_so3(np.eye(3), np.full((3, 3), np.nan)), "Rd"),
    "d_r3 nan": (lambda: ur5.d_r3([0, np.nan, 0], [0, 0, 0]), "r"),
    "d_r3 shape": (lambda: ur5.d_r3([0, 0, 0], [0, 0]), "rd"),
    "tool0_goal": (lambda: ur5.tool0_goal(BAD_ROTATION), "gripper_goal"),
    "gripper_pose": (lambda: ur5.gripper_pose(np.eye(3)), "tool0_pose"),
    "to_base_link": (lambda: ur5.to_base_link(BAD_LAST_ROW), "pose"),
    "from_base_link": (lambda: ur5.from_base_link([[1.0]]), "pose"),
    "urdf not xml": (lambda: ur5.Robot.from_urdf_str("not a urdf"), "xml: URDF"),
    "urdf empty": (lambda: ur5.Robot.from_urdf_str(""), "xml: URDF"),
    "urdf no robot": (lambda: ur5.Robot.from_urdf_str("<robot name='x'/>"), "base_link: URDF: no link named `base_link`"),
    "urdf unknown tip": (
        lambda: ur5.Robot.from_urdf_str(ur5.UR5_URDF, tip_link="nope"),
        "tip_link: URDF: no link named `nope`",
    ),
    "urdf short chain": (
        lambda: ur5.Robot.from_urdf_str(ur5.UR5_URDF, tip_link="forearm_link"),
        "xml: URDF: the chain from `base_link` to `forearm_link`",
    ),
}


# Arrays whose dtype is not one of real numbers, each as an array and (where NumPy makes one of
# them) as a list: a cast to float64 would drop an imaginary part or turn a date into a number.
NOT_REAL = {
    "complex": np.zeros(6, dtype=complex),
    "complex64": np.ones(6, dtype=np.complex64),
    "complex list": [1j, 0, 0, 0, 0, 0],
    "datetime": np.zeros(6, dtype="datetime64[s]"),
    "timedelta": np.zeros(6, dtype="timedelta64[ms]"),
    "object": np.zeros(6, dtype=object),
    "object list": [0.0, None, 0, 0, 0, 0],
    "str": np.array(["0"] * 6),
    "str list": ["0"] * 6,
    "bytes": np.array([b"0"] * 6),
    "record": np.zeros(6, dtype=[("x", "f8")]),
}


@pytest.mark.parametrize("value", NOT_REAL.values(), ids=NOT_REAL.keys())
def test_regression_complex_and_datetime_arrays_were_accepted(robot, value):
    # They were cast to float64, the imaginary part dropped with only a NumPy warning.
    dtype = np.asarray(value).dtype
    assert dtype.kind not in "biuf"
    expected = rf"expected real numbers, got an array of dtype {re.escape(str(dtype))}$"
    batch = np.stack([np.asarray(value)] * 2)
    pose = np.zeros((4, 4), dtype=dtype)
    for call, argument in [
        (lambda: robot.fk(value), "q"),
        (lambda: robot.fk(batch), "q"),
        (lambda: robot.body_jacobian(value), "q"),
        (lambda: robot.ik_nearest(np.eye(4), value), "current"),
        (lambda: robot.ik(pose), "pose"),
        (lambda: robot.ik_batch(pose[None]), "poses"),
        (lambda: ur5.d_r3(np.asarray(value)[:3], [0, 0, 0]), "r"),
        (lambda: ur5.d_so3(np.eye(3), pose[:3, :3]), "Rd"),
    ]:
        with pytest.raises(ur5.Ur5Error, match=f"^{argument}: {expected}"):
            call()


def test_real_dtypes_are_still_accepted(robot):
    q = np.array([0.1, -0.5, 1.0, 0.2, 0.3, -0.4])
    for dtype in [np.float16, np.float32, np.float64, np.longdouble]:
        np.testing.assert_array_equal(robot.fk(q.astype(dtype)), robot.fk(q.astype(dtype).astype(float)))
    for dtype in [np.int8, np.uint16, np.int64, bool]:
        np.testing.assert_array_equal(robot.fk(np.ones(6, dtype=dtype)), robot.fk(np.ones(6)))
    np.testing.assert_array_equal(robot.fk([1, 0, True, 0.0, 0, 0]), robot.fk([1.0, 0, 1, 0, 0, 0]))


def test_regression_urdf_file_faults_were_value_errors(tmp_path):
    missing = tmp_path / "missing.urdf"
    with pytest.raises(FileNotFoundError) as info:
        ur5.Robot.from_urdf(missing)
    assert info.value.filename == str(missing)
    assert info.value.errno == errno.ENOENT
    assert not isinstance(info.value, ur5.Ur5Error)
    with pytest.raises(IsADirectoryError) as info:
        ur5.Robot.from_urdf(tmp_path)
    assert info.value.filename == str(tmp_path)
    assert info.value.errno == errno.EISDIR
    assert not isinstance(info.value, ur5.Ur5Error)
    # Not text: Ur5Error naming the file.
    binary = tmp_path / "binary.urdf"
    binary.write_bytes(b"\xff\xfe<robot/>")
    with pytest.raises(ur5.Ur5Error, match=rf"^path: URDF: {re.escape(str(binary))}: not UTF-8"):
        ur5.Robot.from_urdf(binary)


@pytest.mark.parametrize("call, prefix", BAD_INPUTS.values(), ids=BAD_INPUTS.keys())
def test_bad_input_raises_ur5_error(call, prefix):
    with pytest.raises(ur5.Ur5Error) as info:
        call()
    assert isinstance(info.value, ValueError)
    message = str(info.value)
    assert message.startswith(prefix), message
    argument = prefix.split(":")[0].split("[")[0]
    assert argument.isidentifier(), prefix
    if prefix == argument:
        # The argument's name is followed by ':' or '[row]:'.
        assert message[len(argument)] in ":[", message


def test_fast_path_inputs_and_fresh_outputs(robot):
    """A C-contiguous float64 array is read straight from its buffer; every other layout goes
    through NumPy's conversion and gives the same results, and outputs are fresh arrays."""
    qs = random_q(50, 7)
    expected = np.stack([robot.fk(q) for q in qs])
    np.testing.assert_array_equal(robot.fk(qs), expected)
    np.testing.assert_array_equal(robot.fk(np.asfortranarray(qs)), expected)
    # An unaligned float64 buffer (offset by one byte) is read by NumPy's conversion.
    raw = np.zeros(qs.size * 8 + 1, dtype=np.uint8)
    unaligned = np.frombuffer(raw.data, dtype=np.float64, count=qs.size, offset=1).reshape(qs.shape)
    unaligned[...] = qs
    assert not unaligned.flags.aligned
    np.testing.assert_array_equal(robot.fk(unaligned), expected)
    np.testing.assert_array_equal(robot.fk(unaligned[3]), expected[3])
    # Outputs own fresh, writeable, C-contiguous float64 memory, unaffected by the input.
    q = qs[0].copy()
    for out, shape in [
        (robot.fk(q), (4, 4)),
        (robot.fk(qs), (50, 4, 4)),
        (robot.body_jacobian(q), (6, 6)),
        (robot.frames(qs), (50, 6, 4, 4)),
    ]:
        assert out.shape == shape and out.dtype == np.float64
        assert out.flags.c_contiguous and out.flags.writeable
    g = robot.fk(q)
    q[0] += 1.0
    np.testing.assert_array_equal(g, expected[0])
    g[0, 0] = 42.0
    np.testing.assert_array_equal(robot.fk(qs[0]), expected[0])
    # Errors still name the row of a batch on the fast path.
    bad = qs.copy()
    bad[4, 2] = np.inf
    with pytest.raises(ur5.Ur5Error, match=r"^q\[4\]"):
        robot.fk(bad)


def test_odd_arguments_raise_type_errors_naming_them(tmp_path):
    """Regressions found by the random-input harness: a lone surrogate in text or a path raised
    UnicodeEncodeError; a NumPy complex scalar as a number only warned (dropping its imaginary
    part), an int beyond the float range raised OverflowError, a 0-d text array was read as its
    number."""
    robot = ur5.Robot.ur5()
    with pytest.raises(TypeError, match="method"):
        ur5.move_place(method="\ud800")
    with pytest.raises(TypeError, match="tip_link"):
        ur5.Robot.from_urdf_str(ur5.UR5_URDF, tip_link="\ud800")
    with pytest.raises(TypeError, match="path"):
        ur5.trace(path=str(tmp_path / "\ud800.csv"))
    for bad in (np.complex128(0.0), 10**400, np.array("0.5"), np.array("", dtype=object)):
        with pytest.raises(TypeError, match="q6_preferred"):
            robot.ik(robot.fk(np.zeros(6)), q6_preferred=bad)
    # Real numbers of every kind still work.
    for good in (0.0, 0, np.float32(0.0), np.int64(0), True):
        assert len(robot.ik(robot.fk(np.full(6, 0.3)), q6_preferred=good)) == 8
