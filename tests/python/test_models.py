"""The Universal Robots models through Python: `Robot.ur`, `model`, `max_speeds`, and `robot=` on
the tasks and the sweep. Forward kinematics is held against the standard DH product of each
model's table, written out here from Universal Robots' published figures."""

import math
import pathlib

import numpy as np
import pytest

import ur5

TABLES = {
    "ur3": (0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819),
    "ur5": (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
    "ur10": (0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922),
    "ur3e": (0.15185, -0.24355, -0.2132, 0.13105, 0.08535, 0.0921),
    "ur5e": (0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
    "ur7e": (0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
    "ur8long": (0.2186, -0.8989, -0.7149, 0.1824, 0.1361, 0.1434),
    "ur10e": (0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655),
    "ur12e": (0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655),
    "ur15": (0.2186, -0.6475, -0.5164, 0.1824, 0.1361, 0.1434),
    "ur16e": (0.1807, -0.4784, -0.36, 0.17415, 0.11985, 0.11655),
    "ur18": (0.2186, -0.475, -0.3389, 0.1824, 0.1361, 0.1434),
    "ur20": (0.2363, -0.862, -0.7287, 0.201, 0.1593, 0.1543),
    "ur30": (0.2363, -0.637, -0.5037, 0.201, 0.1593, 0.1543),
}
ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)


def fk_dh(table, q):
    """The DH product A_1(q1) ... A_6(q6), A = Rz(q) Tz(d) Tx(a) Rx(alpha)."""
    d1, a2, a3, d4, d5, d6 = table
    d = (d1, 0.0, 0.0, d4, d5, d6)
    a = (0.0, a2, a3, 0.0, 0.0, 0.0)
    g = np.eye(4)
    for i in range(6):
        ct, st = math.cos(q[i]), math.sin(q[i])
        ca, sa = math.cos(ALPHA[i]), math.sin(ALPHA[i])
        g = g @ np.array(
            [
                [ct, -st * ca, st * sa, a[i] * ct],
                [st, ct * ca, -ct * sa, a[i] * st],
                [0.0, sa, ca, d[i]],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
    return g


@pytest.mark.parametrize("name", sorted(TABLES))
def test_fk_and_ik_of_every_model(name):
    robot = ur5.Robot.ur(name)
    assert (robot.name, robot.model) == (name, name)
    rng = np.random.default_rng(7)
    for q in rng.uniform(-math.pi, math.pi, size=(50, 6)):
        pose = robot.fk(q)
        assert np.abs(pose - fk_dh(TABLES[name], q)).max() <= 1e-12
        solutions = robot.ik(pose, q6_preferred=q[5])
        assert any(np.abs(np.angle(np.exp(1j * (s.q - q)))).max() < 1e-7 for s in solutions)
    assert robot.limits[2].tolist() == [-math.pi, math.pi]
    assert robot.max_speeds.shape == (6,) and (robot.max_speeds > 0).all()


def test_unknown_model_lists_the_names():
    with pytest.raises(ur5.Ur5Error, match=r"^model: expected 'ur3', 'ur5', .* got 'ur6'$"):
        ur5.Robot.ur("ur6")
    assert ur5.Robot.ur5().model == "ur5"
    assert ur5.Robot.from_urdf_str(ur5.UR5_URDF).model is None


def test_tasks_run_on_another_model():
    robot = ur5.Robot.ur("ur10e")
    result = ur5.move_place(method="rr", robot=robot)
    assert result.converged
    # The default start scales with the reach: (0.30, -0.45) m on the UR5 times 1.4478.
    scale = (0.6127 + 0.57155) / (0.425 + 0.39225)
    at_start = result.q[result.segment == 1][-1]
    gripper = ur5.gripper_pose(robot.fk(at_start))
    assert np.allclose(gripper[:3, 3], [0.30 * scale, -0.45 * scale, 0.05], atol=2e-4)
    small = ur5.trace(method="ik", robot=ur5.Robot.ur("ur3e"))
    assert small.converged
    # The UR3e's tree is the UR5's scaled by its reach over the UR5's.
    scale = (0.24355 + 0.2132) / (0.425 + 0.39225)
    height = np.ptp(ur5.trace(method="ik").outline[:, 2])
    assert np.ptp(small.outline[:, 2]) == pytest.approx(height * scale, rel=1e-12)


def test_a_speed_above_the_robots_maximum_is_refused():
    with pytest.raises(ur5.Ur5Error, match="above joint 1's maximum of 2.0944 rad/s"):
        ur5.move_place(robot=ur5.Robot.ur("ur10e"), max_joint_speed=3.0)


def test_sweep_pairs_scale_with_the_reach():
    big = ur5.Robot.ur("ur20")
    scale = (0.862 + 0.7287) / (0.425 + 0.39225)
    for i in range(20):
        small_pair = ur5.sweep_pair(1, i)
        big_pair = ur5.sweep_pair(1, i, robot=big)
        for a, b in zip(small_pair, big_pair):
            assert np.allclose(b[:2, 3], a[:2, 3] * scale, rtol=1e-12, atol=0)
            assert b[2, 3] == a[2, 3]
    result = ur5.sweep(n=2, robot=big, methods=("ik",))
    assert result.n == 2 and result.feasible >= 1


def test_pendant_poses_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(200):
        axis = rng.normal(size=3)
        angle = rng.uniform(0.0, 3.1)
        r = axis / np.linalg.norm(axis) * angle
        p = np.concatenate([rng.uniform(-1, 1, size=3), r])
        pose = ur5.se3.from_ur_pose(p)
        # Rodrigues' formula, written out.
        k = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]]) / angle
        rotation = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
        assert np.abs(pose[:3, :3] - rotation).max() < 1e-14
        assert (pose[:3, 3] == p[:3]).all()
        assert np.abs(ur5.se3.to_ur_pose(pose) - p).max() < 1e-12
    with pytest.raises(ur5.Ur5Error, match="^p: "):
        ur5.se3.from_ur_pose([0.0] * 5)


CALIBRATION = pathlib.Path(__file__).parents[2] / "crates/ur5-core/tests/data/ur5e_calibration.yaml"


def test_a_calibrated_arm_is_its_own_chain_and_solves_to_1e12():
    calibrated = ur5.Robot.ur("ur5e", kinematics=CALIBRATION)
    nominal = ur5.Robot.ur("ur5e")
    assert calibrated.calibration_hash == "calib_0000000000000000001"
    assert nominal.calibration_hash is None
    q = np.array([0.3, -1.2, 1.4, -1.8, -1.5, 0.2])
    # A real arm misses its published table by millimetres.
    offset = np.linalg.norm(calibrated.fk(q)[:3, 3] - nominal.fk(q)[:3, 3])
    assert 1e-4 < offset < 2e-2
    goal = calibrated.fk(q)
    solutions = calibrated.ik(goal, q6_preferred=q[5])
    assert len(solutions) == 8
    assert min(np.abs(s.q - q).max() for s in solutions) < 1e-9
    for s in solutions:
        reached = calibrated.fk(s.q)
        assert np.abs(reached - goal).max() < 1e-12


def test_unconverged_branches_are_reported():
    # Near the shoulder's reach boundary (see tests/calibration.rs in the core): six branches of
    # the fitted arm have no solution of the chain near them.
    calibrated = ur5.Robot.ur("ur5e", kinematics=CALIBRATION)
    q = np.array([-2.1865438587, -2.4396967823, 2.8720500891, -0.1220746376, -1.3953110968, -0.1297781104])
    goal = calibrated.fk(q)
    solutions = calibrated.ik(goal, q6_preferred=q[5])
    missing = calibrated.ik_unconverged(goal, q6_preferred=q[5])
    assert (len(solutions), len(missing)) == (2, 6)
    found = {(s.shoulder, s.elbow, s.wrist) for s in solutions}
    assert not found & set(missing)
    assert calibrated.ik_reason(goal, q6_preferred=q[5]).startswith("the refinement on the chain reached no solution of its own")
    assert ur5.Robot.ur5().ik_unconverged(ur5.Robot.ur5().fk(q)) == []


def test_calibration_faults(tmp_path):
    with pytest.raises(FileNotFoundError):
        ur5.Robot.ur("ur5e", kinematics=tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text(CALIBRATION.read_text().replace("    pitch: -0.0004261\n", ""))
    with pytest.raises(ur5.Ur5Error, match=r"^kinematics: calibration: kinematics\.forearm\.pitch: missing"):
        ur5.Robot.ur("ur5e", kinematics=bad)


def test_a_tool_of_ones_own():
    assert np.array_equal(ur5.Robot.ur5().tool, ur5.gripper_in_tool0())
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.03, 0.18]
    robot = ur5.Robot.ur("ur5", tool=tool)
    assert np.array_equal(robot.tool, tool)
    assert np.array_equal(ur5.Robot.ur5().with_tool(np.eye(4)).tool, np.eye(4))
    result = ur5.move_place(method="ik", robot=robot)
    assert result.converged
    # The tool, not the course gripper, reaches the default start.
    at_start = result.q[result.segment == 1][-1]
    tip = robot.fk(at_start) @ tool
    plain = ur5.move_place(method="ik")
    plain_tip = ur5.gripper_pose(ur5.Robot.ur5().fk(plain.q[plain.segment == 1][-1]))
    assert np.abs(tip[:3, 3] - plain_tip[:3, 3]).max() < 1e-3
    traced = ur5.trace(method="ik", robot=robot)
    assert traced.max_deviation < 2e-3
    assert np.abs(traced.tip[-1] - (robot.fk(traced.q[-1]) @ tool)[:3, 3]).max() < 1e-12
    goal = robot.tool_pose(robot.fk(at_start))
    assert np.abs(goal - tip).max() < 1e-15
    assert np.abs(robot.tool0_goal(goal) - robot.fk(at_start)).max() < 1e-12
    # A controller drives tool0: give it the flange goal of the tool's goal.
    steps = list(ur5.ResolvedRate(robot, result.q[0], robot.tool0_goal(goal)))
    assert np.abs(robot.tool_pose(robot.fk(steps[-1].q)) - goal)[:3, 3].max() < 1e-3
    sheared = np.eye(4)
    sheared[0, 1] = 0.5
    with pytest.raises(ur5.Ur5Error, match="^tool: "):
        ur5.Robot.ur5().with_tool(sheared)
    with pytest.raises(ur5.Ur5Error, match="^tool: "):
        ur5.Robot.ur("ur5e", tool=np.full((4, 4), np.nan))
