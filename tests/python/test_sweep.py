"""Tests of ur5.sweep and ur5.sweep_pair, the robustness sweep of `ur5 sweep` from Python."""

import _thread
import json
import math
import os
import re
import subprocess
import threading
import time

import numpy as np
import pytest

import ur5

METHODS = ("ik", "rr", "tj", "dls")
QUANTILE_KEYS = {"median", "p95", "max"}
METHOD_KEYS = {
    "success_rate",
    "tasks",
    "aborts",
    "d_r3",
    "d_so3",
    "steps",
    "compute_time",
    "max_vertical_deviation",
}
TASK_KEYS = {
    "index",
    "method",
    "outcome",
    "start_d_so3",
    "start_d_r3",
    "target_d_so3",
    "target_d_r3",
    "steps",
    "max_vertical_deviation",
    "compute_time",
    "message",
}
# The course project's settings: failures of every kind on a few pairs.
HARD = dict(preset="course", home="average", free_motion="direct")


@pytest.fixture(scope="module")
def default():
    return ur5.sweep(n=30)


@pytest.fixture(scope="module")
def hard():
    return ur5.sweep(n=30, seed=3, **HARD)


def without_compute_time(summary):
    summary = json.loads(json.dumps(summary))
    for method in summary["methods"].values():
        del method["compute_time"]
    return summary


def check_quantiles(q):
    if q is None:
        return
    assert set(q) == QUANTILE_KEYS
    assert all(type(v) is float and math.isfinite(v) for v in q.values())
    assert q["median"] <= q["p95"] <= q["max"]


@pytest.mark.parametrize("which", ["default", "hard"])
def test_summary_has_the_keys_and_types_of_the_cli_json(request, which):
    result = request.getfixturevalue(which)
    summary = result.summary
    assert list(summary) == [
        "n",
        "feasible",
        "seed",
        "preset",
        "home",
        "free_motion",
        "max_joint_acceleration",
        "max_joint_jerk",
        "methods",
    ]
    assert summary["max_joint_acceleration"] == 5.0 and summary["max_joint_jerk"] == 50.0
    assert summary["n"] == result.n == 30
    assert type(summary["feasible"]) is int and 0 <= summary["feasible"] <= summary["n"]
    assert summary["feasible"] == result.feasible == 30 - len(result.infeasible)
    assert summary["seed"] == result.seed
    if which == "default":
        assert (summary["preset"], summary["home"], summary["free_motion"]) == (
            "precise",
            "best",
            "joint-path",
        )
    else:
        assert (summary["preset"], summary["home"], summary["free_motion"]) == (
            HARD["preset"],
            HARD["home"],
            HARD["free_motion"],
        )
    assert list(summary["methods"]) == list(METHODS) == result.methods
    for m in summary["methods"].values():
        assert set(m) == METHOD_KEYS
        assert type(m["success_rate"]) is float and 0.0 <= m["success_rate"] <= 1.0
        assert m["tasks"] == summary["feasible"]
        assert all(type(k) is str and type(v) is int and v > 0 for k, v in m["aborts"].items())
        successes = m["tasks"] - sum(m["aborts"].values())
        assert m["success_rate"] == pytest.approx(successes / m["tasks"])
        for key in ["d_r3", "d_so3", "steps", "compute_time"]:
            check_quantiles(m[key])
        assert (m["d_r3"] is None) == (successes == 0)
        assert type(m["max_vertical_deviation"]) is float and m["max_vertical_deviation"] >= 0
    assert result.to_dict() == summary
    # A fresh dict each time.
    summary["n"] = 0
    assert result.summary["n"] == 30


def test_the_precise_defaults_succeed_and_the_course_settings_fail_sometimes(default, hard):
    for m in default.summary["methods"].values():
        assert m["success_rate"] == 1.0 and m["aborts"] == {}
        assert m["d_r3"]["max"] < 2e-3
    assert any(m["aborts"] for m in hard.summary["methods"].values())


@pytest.mark.parametrize("which", ["default", "hard"])
def test_tasks_list_every_task_of_the_feasible_pairs(request, which):
    result = request.getfixturevalue(which)
    tasks = result.tasks
    assert len(tasks) == result.feasible * len(result.methods)
    feasible = sorted(set(range(result.n)) - set(result.infeasible))
    assert [t["index"] for t in tasks] == [i for i in feasible for _ in result.methods]
    assert [t["method"] for t in tasks] == list(result.methods) * result.feasible
    for method, m in result.summary["methods"].items():
        mine = [t for t in tasks if t["method"] == method]
        failures = {}
        for t in mine:
            assert set(t) == TASK_KEYS
            if t["outcome"] != "converged":
                failures[t["outcome"]] = failures.get(t["outcome"], 0) + 1
        assert failures == m["aborts"]
        compute = sorted(t["compute_time"] for t in mine)
        assert compute[-1] == m["compute_time"]["max"]
        for t in mine:
            converged = t["outcome"] == "converged"
            if converged:
                assert None not in (t["start_d_r3"], t["target_d_r3"]) and t["steps"] > 0
            assert (t["message"] is not None) == (t["outcome"] == "unplannable")
        steps = [t["steps"] for t in mine if t["outcome"] == "converged"]
        if steps:
            assert max(steps) == m["steps"]["max"]


def test_repr_shows_rates_and_failures(default, hard):
    text = repr(default)
    assert text.startswith(
        "SweepResult(n=30, seed=1, feasible=30, preset='precise', home='best', "
        "free_motion='joint-path')"
    )
    for method in METHODS:
        assert re.search(rf"^  {method}: 100\.0 % \(30 of 30\); failures: none$", text, re.M)
    text = repr(hard)
    for method, m in hard.summary["methods"].items():
        failures = ", ".join(f"{k} {v}" for k, v in sorted(m["aborts"].items())) or "none"
        rate = f"{100 * m['success_rate']:.1f}"
        successes = round(m["success_rate"] * m["tasks"])
        line = f"  {method}: {rate} % ({successes} of {m['tasks']}); failures: {failures}"
        assert line in text.splitlines(), text


def test_the_same_seed_gives_the_same_summary_but_for_compute_time(default, hard):
    again = ur5.sweep(n=30)
    assert without_compute_time(again.summary) == without_compute_time(default.summary)
    again = ur5.sweep(n=30, seed=3, **HARD)
    assert without_compute_time(again.summary) == without_compute_time(hard.summary)
    strip = [{k: v for k, v in t.items() if k != "compute_time"} for t in again.tasks]
    assert strip == [{k: v for k, v in t.items() if k != "compute_time"} for t in hard.tasks]


def test_a_prefix_of_the_pairs_gives_the_same_tasks(default):
    prefix = ur5.sweep(n=10)
    first = [t for t in default.tasks if t["index"] < 10]
    drop = lambda tasks: [{k: v for k, v in t.items() if k != "compute_time"} for t in tasks]
    assert drop(prefix.tasks) == drop(first)


def test_different_seeds_differ(default):
    other = ur5.sweep(n=30, seed=2)
    assert without_compute_time(other.summary) != without_compute_time(default.summary)
    assert other.summary["seed"] == 2


def test_only_the_requested_methods_run():
    result = ur5.sweep(n=10, methods=["dls", "rr"])
    assert list(result.summary["methods"]) == ["dls", "rr"] == result.methods
    assert {t["method"] for t in result.tasks} == {"dls", "rr"}
    assert [t["method"] for t in result.tasks[:2]] == ["dls", "rr"]
    assert list(ur5.sweep(n=3, methods=("ik",)).summary["methods"]) == ["ik"]


def test_runs_from_threads_agree():
    results = [None] * 2

    def work(i):
        results[i] = ur5.sweep(n=12, seed=5, methods=("rr", "tj"))

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert without_compute_time(results[0].summary) == without_compute_time(results[1].summary)


def test_ctrl_c_stops_a_sweep():
    """KeyboardInterrupt, as Ctrl-C raises it, stops a sweep of about a minute and a half soon
    after it arrives."""
    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            ur5.sweep(n=20_000)
    finally:
        timer.cancel()
        timer.join()
    assert time.monotonic() - start < 20.0


def cli():
    """The `ur5` program of this source tree, if the environment names it (scripts/test.sh)."""
    path = os.environ.get("UR5_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("UR5_CLI does not name the ur5 program")
    return path


@pytest.mark.parametrize(
    "options, arguments",
    [
        (dict(n=3, methods=("ik", "dls")), ["--n", "3", "--methods", "ik,dls"]),
        (
            dict(n=3, seed=3, methods=("tj", "ik"), **HARD),
            ["--n", "3", "--seed", "3", "--methods", "tj,ik", "--preset", "course"]
            + ["--home", "average", "--free-motion", "direct"],
        ),
        (
            dict(n=3, methods=("ik", "rr"), max_joint_acceleration=5.0, max_joint_jerk=50.0),
            ["--n", "3", "--methods", "ik,rr", "--max-accel", "5", "--max-jerk", "50"],
        ),
    ],
)
def test_the_summary_equals_the_cli_json(options, arguments):
    program = cli()
    run = subprocess.run(
        [program, "sweep", "--json", *arguments], capture_output=True, text=True, check=True
    )
    expected = json.loads(run.stdout)
    summary = ur5.sweep(**options).summary
    assert without_compute_time(summary) == without_compute_time(expected)
    assert summary["methods"].keys() == expected["methods"].keys()
    for method in summary["methods"]:
        assert summary["methods"][method]["compute_time"].keys() == QUANTILE_KEYS


BAD_SWEEPS = {
    "n zero": (dict(n=0), "n: expected a whole number from 1"),
    "n negative": (dict(n=-3), "n: expected a whole number from 1"),
    "n float": (dict(n=2.5), "n: expected a whole number"),
    "n bool": (dict(n=True), "n: expected a whole number"),
    "n str": (dict(n="10"), "n: expected a whole number"),
    "seed negative": (dict(n=1, seed=-1), "seed: expected a whole number from 0 to"),
    "seed too large": (dict(n=1, seed=2**64), "seed: expected a whole number from 0 to"),
    "seed float": (dict(n=1, seed=1.0), "seed: expected a whole number"),
    "methods empty": (dict(n=1, methods=()), "methods: expected at least one method"),
    "methods str": (dict(n=1, methods="ik"), "methods: expected a sequence"),
    "methods not iterable": (dict(n=1, methods=3), "methods: expected a sequence"),
    "methods unknown": (dict(n=1, methods=("rr", "pid")), "methods[1]: expected 'ik', 'rr'"),
    "methods not str": (dict(n=1, methods=[1]), "methods[0]: expected 'ik', 'rr'"),
    "methods repeated": (dict(n=1, methods=("tj", "rr", "tj")), "methods[2]: 'tj' is given twice"),
    "preset": (dict(n=1, preset="exact"), "preset: expected 'precise' or 'course'"),
    "home": (dict(n=1, home="top"), "home: expected 'average', 'upright' or 'best'"),
    "free motion": (dict(n=1, free_motion="straight"), "free_motion: expected 'joint-path'"),
}


@pytest.mark.parametrize("options, prefix", BAD_SWEEPS.values(), ids=BAD_SWEEPS.keys())
def test_bad_input_raises_ur5_error(options, prefix):
    with pytest.raises(ur5.Ur5Error) as info:
        ur5.sweep(**options)
    assert str(info.value).startswith(prefix), str(info.value)


def test_options_are_keyword_only():
    with pytest.raises(TypeError):
        ur5.sweep(10)  # type: ignore[misc]


def test_sweep_pair_gives_gripper_down_poses_as_the_sweep_draws_them(default):
    for index in range(30):
        start, target = ur5.sweep_pair(1, index)
        for g in (start, target):
            assert g.shape == (4, 4) and g.dtype == np.float64
            R = g[:3, :3]
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
            assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
            np.testing.assert_array_equal(g[3], [0.0, 0.0, 0.0, 1.0])
            np.testing.assert_allclose(R[:, 2], [0.0, 0.0, -1.0], atol=1e-12)
            assert 0.3 - 1e-12 <= np.hypot(*g[:2, 3]) <= 0.75 + 1e-12
            assert 0.02 <= g[2, 3] <= 0.25
        assert np.linalg.norm(target[:3, 3] - start[:3, 3]) >= 0.2
        again = ur5.sweep_pair(1, index)
        np.testing.assert_array_equal(again[0], start)
        np.testing.assert_array_equal(again[1], target)
    assert not np.array_equal(ur5.sweep_pair(1, 0)[0], ur5.sweep_pair(2, 0)[0])
    assert not np.array_equal(ur5.sweep_pair(1, 0)[0], ur5.sweep_pair(1, 1)[0])
    ur5.sweep_pair(2**64 - 1, 10**6)


def test_sweep_pair_reproduces_a_task(hard):
    failed = next(t for t in hard.tasks if t["outcome"] not in ("converged", "unplannable"))
    start, target = ur5.sweep_pair(hard.seed, failed["index"])
    result = ur5.move_place(start, target, failed["method"], **HARD)
    assert not result.converged
    assert result.steps == failed["steps"]


@pytest.mark.parametrize(
    "args, prefix",
    [
        ((-1, 0), "seed: expected a whole number from 0 to"),
        ((1.5, 0), "seed: expected a whole number"),
        ((1, -1), "index: expected a whole number from 0 to"),
        ((1, "0"), "index: expected a whole number"),
    ],
)
def test_sweep_pair_bad_input_raises_ur5_error(args, prefix):
    with pytest.raises(ur5.Ur5Error) as info:
        ur5.sweep_pair(*args)
    assert str(info.value).startswith(prefix), str(info.value)
