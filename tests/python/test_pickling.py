"""Pickling and copying: every object of ur5 that a process pool, joblib or a distributed
engine ships comes back equal (pickle round trip and copy.deepcopy), bit for bit in its arrays,
and a process pool can map a robot's methods."""

import copy
import multiprocessing
import pathlib
import pickle

import numpy as np
import pytest

import ur5

CALIBRATION = pathlib.Path(__file__).parents[2] / "crates/ur5-core/tests/data/ur5e_calibration.yaml"
Q = np.array([0.1, -1.2, 1.4, -1.8, -1.5, 0.3])


def round_trips(obj):
    """obj through pickle (every protocol) and deepcopy."""
    copies = [pickle.loads(pickle.dumps(obj, protocol=p)) for p in range(2, pickle.HIGHEST_PROTOCOL + 1)]
    return copies + [copy.deepcopy(obj), copy.copy(obj)]


ROBOTS = {
    "ur5": lambda: ur5.Robot.ur5(),
    "ur10e with a tool": lambda: ur5.Robot.ur("ur10e", tool=np.eye(4)),
    "calibrated ur5e": lambda: ur5.Robot.ur("ur5e", kinematics=CALIBRATION),
    "urdf": lambda: ur5.Robot.from_urdf_str(ur5.UR5_URDF),
    "slower": lambda: ur5.Robot.ur5().with_max_speeds(np.full(6, 0.5)),
}


@pytest.mark.parametrize("name", ROBOTS)
def test_robots_round_trip(name):
    robot = ROBOTS[name]()
    for other in round_trips(robot):
        assert other == robot and type(other) is ur5.Robot
        assert np.array_equal(other.fk(Q), robot.fk(Q))
        assert np.array_equal(other.tool, robot.tool) and other.name == robot.name
        assert other.calibration_hash == robot.calibration_hash
    assert ROBOTS["ur5"]() != ROBOTS["ur10e with a tool"]()


def test_ik_solutions_steps_and_outcomes_round_trip():
    robot = ur5.Robot.ur5()
    for s in robot.ik(robot.fk(Q)):
        for other in round_trips(s):
            assert other == s and np.array_equal(other.q, s.q)
    controller = ur5.ResolvedRate(robot, Q, robot.fk(Q + 0.05))
    steps = list(controller)
    for step in steps[:3] + steps[-1:]:
        for other in round_trips(step):
            assert other == step and np.array_equal(other.pose, step.pose)
    assert steps[0] != steps[1]
    for other in round_trips(controller.outcome):
        assert other == controller.outcome and other.message == controller.outcome.message
    assert pickle.loads(pickle.dumps(controller.settings)) == controller.settings


def test_task_results_round_trip_with_their_files(tmp_path):
    result = ur5.move_place(method="rr", max_joint_acceleration=5.0, max_joint_jerk=50.0)
    for other in round_trips(result)[:2]:
        assert repr(other) == repr(result)
        for name in ("t", "q", "segment", "d_so3", "d_r3", "home"):
            assert np.array_equal(getattr(other, name), getattr(result, name))
        assert other.errors == result.errors and other.settings == result.settings
        assert [repr(s) for s in other.segments] == [repr(s) for s in result.segments]
    other = pickle.loads(pickle.dumps(result))
    for writer in ("to_csv", "to_urscript"):
        getattr(result, writer)(tmp_path / "a")
        getattr(other, writer)(tmp_path / "b")
        assert (tmp_path / "a").read_bytes() == (tmp_path / "b").read_bytes()
    for segment in result.segments:
        assert repr(pickle.loads(pickle.dumps(segment))) == repr(segment)

    trace = ur5.trace(method="ik")
    other = pickle.loads(pickle.dumps(trace))
    assert other.to_dict() == trace.to_dict() and repr(other) == repr(trace)
    for name in ("t", "q", "tip", "outline"):
        assert np.array_equal(getattr(other, name), getattr(trace, name))
    assert [repr(s) for s in other.segments] == [repr(s) for s in trace.segments]


def test_sweep_results_round_trip():
    sweep = ur5.sweep(n=4, methods=["ik", "rr"])
    for other in round_trips(sweep):
        assert other.summary == sweep.summary and other.tasks == sweep.tasks
        assert other.infeasible == sweep.infeasible and repr(other) == repr(sweep)


def circle(t):
    g = np.eye(4)
    g[:3, 3] = [0.4 + 0.05 * np.cos(t), 0.05 * np.sin(t), 0.3]
    return g


def test_references_round_trip():
    trajectory = ur5.Trajectory([0.0, 1.0], np.array([circle(0.0), circle(1.0)]))
    waypoints = ur5.Waypoints(np.array([[0.4, 0.0, 0.3], [0.5, 0.0, 0.3]]), 0.1)
    function = ur5.PoseFunction(circle, 2.0)
    for reference in (trajectory, waypoints, function):
        for other in round_trips(reference):
            assert other.duration == reference.duration
            for t in (0.0, 0.3, 5.0):
                assert np.array_equal(other.pose(t), reference.pose(t))


def test_a_process_pool_maps_a_robots_methods():
    robot = ur5.Robot.ur("ur5e", kinematics=CALIBRATION)
    qs = np.random.default_rng(3).uniform(-3, 3, (8, 6))
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        poses = pool.map(robot.fk, list(qs))
        solutions = pool.map(robot.ik, poses[:2])
    assert all(np.array_equal(p, robot.fk(q)) for p, q in zip(poses, qs))
    assert solutions[0] == robot.ik(poses[0])


@pytest.mark.parametrize("kind", ["Robot", "Step", "MovePlaceResult", "SweepResult"])
def test_a_state_that_is_not_one_raises(kind):
    with pytest.raises(ur5.Ur5Error, match=f"^state: not a pickled ur5.{kind}"):
        getattr(ur5, kind)._from_state(b"\x05ur5")
    with pytest.raises(ur5.Ur5Error, match=f"^state: a ur5.{kind} pickled by ur5 0.0.0"):
        getattr(ur5, kind)._from_state(b"\x050.0.0")


def test_a_damaged_state_is_refused():
    state = pickle.dumps(ur5.Robot.ur5())
    kind, data = ur5.Robot.ur5().__reduce__()[1]
    for k in (len(data) // 2, len(data) - 1, len(data) - 9):
        damaged = bytearray(data)
        damaged[k] ^= 0x40
        with pytest.raises(ur5.Ur5Error, match="^state: not a pickled ur5.Robot"):
            ur5.Robot._from_state(bytes(damaged))
    with pytest.raises(ur5.Ur5Error, match="^state: not a pickled ur5.Robot"):
        ur5.Robot._from_state(data + b"\x00")
    assert pickle.loads(state) == ur5.Robot.ur5()


def test_equal_robots_hash_alike():
    robot = ur5.Robot.ur("ur5e", kinematics=CALIBRATION)
    assert hash(pickle.loads(pickle.dumps(robot))) == hash(robot)
    assert {robot: 1}[ur5.Robot.ur("ur5e", kinematics=CALIBRATION)] == 1
    assert len({ur5.Robot.ur5(), ur5.Robot.ur5(), robot}) == 2
