"""Batched calls of the binding: Robot.check and manipulability over arrays, ik_array against
the list API, and the threads keyword (threads=1 measured to use one thread: the process's CPU
time over a call is at most its wall time)."""

import time

import numpy as np
import pytest

import ur5

ROBOT = ur5.Robot.ur5()
RNG = np.random.default_rng(11)


def configurations(n):
    return RNG.uniform(-np.pi, np.pi, (n, 6))


# ----------------------------------------------------------------------------------------------
# check and manipulability


def test_check_reports_the_heights_margins_and_measures():
    q = configurations(300)
    checked = ROBOT.check(q)
    assert checked["floor_points"] == ["elbow", "wrist 1", "wrist 2", "wrist 3", "tool0", "gripper"]
    frames = ROBOT.frames(q)
    tool0 = ROBOT.fk(q)
    tip = tool0 @ ROBOT.tool
    # frames are DH frames 1...6: the elbow (joint 3) sits at the origin of frame 2.
    expected = np.column_stack([frames[:, 1:5, 2, 3], tool0[:, 2, 3], tip[:, 2, 3]])
    assert np.allclose(checked["floor_heights"], expected, atol=1e-12)
    lower, upper = ROBOT.limits[:, 0], ROBOT.limits[:, 1]
    assert np.array_equal(checked["joint_limit_margins"], np.minimum(q - lower, upper - q))
    for k in range(len(q)):
        m = ROBOT.manipulability(q[k])
        for name in ("sigma_min", "inverse_condition", "det"):
            assert checked[name][k] == m[name]


def test_check_ok_follows_the_controllers_rules():
    q = configurations(2000)
    checked = ROBOT.check(q)
    lowest = checked["floor_heights"].min(axis=1)
    smallest = np.minimum.reduce([checked[n] for n in ("sigma_min", "inverse_condition", "det")])
    inside = (checked["joint_limit_margins"] >= 0).all(axis=1)
    expected = inside & (lowest >= 0.01) & (smallest >= 0.003)
    assert np.array_equal(checked["ok"], expected)
    assert 0 < expected.sum() < len(q)
    for ok, why in zip(checked["ok"], checked["violation"]):
        assert (why is None) == ok
    floors = [w for w in checked["violation"] if w and w.startswith("floor: ")]
    assert floors, "some random configurations go below the floor"


def test_check_of_one_configuration_and_its_options():
    home = np.array([0.0, -1.2, 1.4, -1.8, -np.pi / 2, 0.0])
    one = ROBOT.check(home)
    assert one["ok"] is True and one["violation"] is None
    assert one["floor_heights"].shape == (6,) and isinstance(one["det"], float)
    stretched = home.copy()
    stretched[2] = 0.0
    why = ROBOT.check(stretched)["violation"]
    assert why.startswith("singular: "), why
    assert ROBOT.check(stretched, singularity_threshold=0.0)["ok"]
    beyond = home.copy()
    beyond[2] = 3.5
    assert ROBOT.check(beyond)["violation"].startswith("joint limit: joint 3")
    high = ROBOT.check(home, floor_margin=10.0)
    assert high["violation"].startswith("floor: ")
    for bad in (dict(floor_margin=np.nan), dict(singularity_threshold=-1.0)):
        with pytest.raises(ur5.Ur5Error, match=next(iter(bad))):
            ROBOT.check(home, **bad)


def test_manipulability_of_a_batch_equals_each_row():
    q = configurations(50)
    batch = ROBOT.manipulability(q)
    for k in range(50):
        for name, value in ROBOT.manipulability(q[k]).items():
            assert batch[name][k] == value


# ----------------------------------------------------------------------------------------------
# ik_array


def test_ik_array_equals_the_list_api_on_10000_poses():
    poses = ROBOT.fk(configurations(10_000))
    arrays = ROBOT.ik_array(poses)
    lists = ROBOT.ik_batch(poses)
    assert arrays["q"].shape == (10_000, 8, 6) and arrays["valid"].shape == (10_000, 8)
    for i, solutions in enumerate(lists):
        n = len(solutions)
        assert arrays["valid"][i].tolist() == [True] * n + [False] * (8 - n)
        assert np.isnan(arrays["q"][i, n:]).all()
        for k, s in enumerate(solutions):
            assert np.array_equal(arrays["q"][i, k], s.q)
            labels = (arrays["shoulder"][i, k], arrays["elbow"][i, k], arrays["wrist"][i, k])
            assert labels == (s.shoulder, s.elbow, s.wrist)
        assert (arrays["shoulder"][i, n:] == "").all()


def test_ik_array_solutions_are_solutions():
    poses = ROBOT.fk(configurations(500))
    arrays = ROBOT.ik_array(poses)
    q = arrays["q"][arrays["valid"]]
    repeated = np.repeat(poses, arrays["valid"].sum(axis=1), axis=0)
    assert np.allclose(ROBOT.fk(q), repeated, atol=1e-9)


def test_ik_array_refuses_bad_poses_by_row():
    poses = np.array([np.eye(4), np.ones((4, 4))])
    with pytest.raises(ur5.Ur5Error, match=r"^poses\[1\]:"):
        ROBOT.ik_array(poses)


# ----------------------------------------------------------------------------------------------
# threads


def cpu_and_wall(call):
    wall, cpu = time.perf_counter(), time.process_time()
    result = call()
    return result, time.process_time() - cpu, time.perf_counter() - wall


BATCHED = {
    "fk": lambda q, t: ROBOT.fk(q, threads=t),
    "body_jacobian": lambda q, t: ROBOT.body_jacobian(q, threads=t),
    "space_jacobian": lambda q, t: ROBOT.space_jacobian(q, threads=t),
    "frames": lambda q, t: ROBOT.frames(q, threads=t),
    "manipulability": lambda q, t: ROBOT.manipulability(q, threads=t)["det"],
    "check": lambda q, t: ROBOT.check(q, threads=t)["floor_heights"],
    "ik_array": lambda q, t: ROBOT.ik_array(ROBOT.fk(q), threads=t)["q"],
}


@pytest.mark.parametrize("name", BATCHED)
def test_threads_do_not_change_the_results(name):
    q = configurations(5000)
    results = [BATCHED[name](q, t) for t in (None, 1, 2, 3)]
    for r in results[1:]:
        assert np.array_equal(r, results[0], equal_nan=True)


@pytest.mark.parametrize("name", ["fk", "frames", "ik_array"])
def test_one_thread_uses_one_thread(name):
    q = configurations(200_000 if name != "ik_array" else 40_000)
    # The process's CPU time over the call is at most its wall time on one thread (a margin
    # for the clocks' resolution); on every core it would be about twice as much here.
    _, cpu, wall = cpu_and_wall(lambda: BATCHED[name](q, 1))
    assert cpu <= 1.1 * wall + 0.005, (cpu, wall)


def test_a_sweep_on_one_thread_uses_one_thread_and_gives_the_same_summary():
    run = lambda t: ur5.sweep(n=12, methods=["ik", "rr"], threads=t)
    one, cpu, wall = cpu_and_wall(lambda: run(1))
    assert cpu <= 1.1 * wall + 0.01, (cpu, wall)
    every = run(None)
    strip = lambda r: [{k: v for k, v in t.items() if k != "compute_time"} for t in r.tasks]
    assert strip(one) == strip(every)


@pytest.mark.parametrize("bad", [0, -1, 1025, 1.5, True, "2"])
def test_bad_thread_counts_raise(bad):
    with pytest.raises(ur5.Ur5Error, match="^threads: expected a whole number from 1 to 1024"):
        ROBOT.fk(configurations(2), threads=bad)
