"""The type stubs ur5/_ur5.pyi agree with the compiled module (mypy's stubtest)."""

import os
import pathlib
import subprocess
import sys

ALLOWLIST = pathlib.Path(__file__).parents[2] / "crates" / "ur5-py" / "stubtest-allowlist.txt"


def test_stubtest(tmp_path):
    command = [sys.executable, "-m", "mypy.stubtest", "ur5", "--mypy-config-file", os.devnull]
    if ALLOWLIST.exists():
        command += ["--allowlist", str(ALLOWLIST)]
    # Run outside the source tree so that the installed package is the one checked.
    result = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
