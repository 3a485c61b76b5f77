"""The run for a UR controller: result.to_urscript and result.to_csv, read back."""

import math
import os
import re

import numpy as np
import pytest

import ur5

LIMITS = dict(max_joint_acceleration=5.0, max_joint_jerk=50.0)
SERVOJ = re.compile(r"servoj\(\[([^\]]*)\], t=([0-9.]+), lookahead_time=([0-9.]+), gain=([0-9.]+)\)")


@pytest.fixture(scope="module")
def runs():
    return {
        "rr": ur5.move_place(method="rr", **LIMITS),
        "trace ur5e": ur5.trace(method="ik", robot=ur5.Robot.ur("ur5e"), **LIMITS),
        "unlimited": ur5.move_place(
            method="ik", max_joint_acceleration=math.inf, max_joint_jerk=math.inf
        ),
    }


def servo_commands(path):
    """The joints (N, 6) and the t, lookahead_time and gain of every servoj line."""
    text = path.read_text()
    found = SERVOJ.findall(text)
    joints = np.array([[float(x) for x in q.split(",")] for q, *_ in found])
    options = {(float(t), float(look), float(gain)) for _, t, look, gain in found}
    return text, joints, options


def test_a_cb3_program_is_the_runs_joints(runs, tmp_path):
    result = runs["rr"]
    path = tmp_path / "rr.script"
    result.to_urscript(path, lookahead_time=0.05, gain=600)
    text, joints, options = servo_commands(path)
    assert text.startswith("# ur5 move-place by rr")
    assert "acceleration 5 rad/s^2, jerk 50 rad/s^3" in text
    assert text.rstrip().endswith("end\nur5_replay()")
    np.testing.assert_array_equal(joints, result.q)
    assert options == {(0.008, 0.05, 600.0)}


def test_an_e_series_program_is_resampled_within_the_limits(runs, tmp_path):
    result = runs["trace ur5e"]
    path = tmp_path / "tree.script"
    result.to_urscript(path)
    _, joints, options = servo_commands(path)
    assert options == {(0.002, 0.1, 300.0)}
    assert len(joints) == 4 * (len(result.q) + 2)
    np.testing.assert_array_equal(joints[-1], result.q[-1])
    start = np.array(result.home)
    q = np.vstack([start, start, start, joints, joints[-1], joints[-1], joints[-1]])
    v = np.diff(q, axis=0) / 0.002
    a = np.diff(v, axis=0) / 0.002
    jerk = np.diff(a, axis=0) / 0.002
    assert np.abs(v).max() <= 1.0 * (1 + 1e-9)
    assert np.abs(a).max() <= 5.0 * (1 + 1e-9)
    assert np.abs(jerk).max() <= 50.0 * (1 + 1e-9)


def test_the_csv_is_the_runs_joints(runs, tmp_path):
    result = runs["rr"]
    path = tmp_path / "rr.csv"
    result.to_csv(path)
    header = path.read_text().splitlines()[0].split(",")
    assert header == ["t"] + [f"{n}{i}" for n in ("q", "qd", "qdd") for i in range(1, 7)]
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert table.shape == (len(result.q) + 1, 19)
    np.testing.assert_array_equal(table[1:, 0], result.t)
    np.testing.assert_array_equal(table[1:, 1:7], result.q)
    assert (table[0, 7:] == 0).all()
    # qd and qdd are the differences of the joints as written.
    qd = np.diff(table[:, 1:7], axis=0) / 0.008
    np.testing.assert_allclose(table[1:, 7:13], qd, atol=1e-9)
    np.testing.assert_allclose(table[1:, 13:], np.diff(table[:, 7:13], axis=0) / 0.008, atol=1e-6)


@pytest.mark.parametrize(
    "run, options, words",
    [
        ("unlimited", {}, "no acceleration and jerk limits"),
        ("rr", dict(lookahead_time=0.5), "lookahead_time"),
        ("rr", dict(gain=50), "gain"),
    ],
)
def test_unsafe_programs_are_refused_and_nothing_is_written(runs, tmp_path, run, options, words):
    path = tmp_path / "refused.script"
    with pytest.raises(ur5.Ur5Error, match=words):
        runs[run].to_urscript(path, **options)
    assert os.listdir(tmp_path) == []


def test_a_missing_directory_raises_file_not_found(runs, tmp_path):
    for write in (runs["rr"].to_urscript, runs["rr"].to_csv):
        path = tmp_path / "missing" / "run.out"
        with pytest.raises(FileNotFoundError) as raised:
            write(path)
        assert raised.value.filename == str(path)
    assert os.listdir(tmp_path) == []
