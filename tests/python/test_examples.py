"""The Python examples run (each exits 0 only when what it shows holds) and pass mypy --strict,
so that they cannot rot."""

import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).parents[2] / "examples"
RUNS = {
    "kinematics.py": ["ur10e"],
    "circle.py": ["--out", "{tmp}/circle.mcap", "--plot", "{tmp}/circle.png"],
    "custom_rule.py": [],
    "sweep_on_dask.py": ["--pairs", "12", "--workers", "2", "--chunk", "3", "--methods", "ik,rr"],
    "tasks_with_your_paths.py": ["--plot", "{tmp}/eight.png"],
}


def test_every_example_is_run():
    assert sorted(RUNS) == sorted(p.name for p in EXAMPLES.glob("*.py"))


@pytest.mark.parametrize("name", RUNS)
def test_an_example_runs(name, tmp_path):
    arguments = [a.format(tmp=tmp_path) for a in RUNS[name]]
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *arguments],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip()
    if name == "circle.py":
        assert (tmp_path / "circle.mcap").stat().st_size > 0
        assert (tmp_path / "circle.png").read_bytes()[:4] == b"\x89PNG"
    if name == "tasks_with_your_paths.py":
        assert (tmp_path / "eight.png").read_bytes()[:4] == b"\x89PNG"


def test_the_examples_pass_mypy_strict(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(tmp_path), str(EXAMPLES)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "MYPYPATH": ""},
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_readme_python_example_runs(tmp_path):
    readme = (EXAMPLES.parent / "README.md").read_text()
    code = readme.split("## Python", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=600, cwd=tmp_path
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert (tmp_path / "mine.mcap").stat().st_size > 0
