"""The code is clean under the project's ruff configuration ([tool.ruff] in pyproject.toml)."""

import shutil
import subprocess
import sys

import pytest

from diffswerve_lite.classroom import REPO


def ruff_command():
    """ruff as installed with the test extra: its module, else the executable on PATH."""
    try:
        import ruff  # noqa: F401 (only to find out whether it is installed)
    except ImportError:
        found = shutil.which("ruff")
        if found is None:
            pytest.skip("ruff is not installed (pip install 'diffswerve-lite[test]')")
        return [found]
    return [sys.executable, "-m", "ruff"]


def test_ruff_check_is_clean():
    if not (REPO / "pyproject.toml").is_file():
        pytest.skip("the package is installed outside its clone: no pyproject.toml with the ruff settings")
    done = subprocess.run([*ruff_command(), "check", "--no-cache", "diffswerve_lite", "tests"], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
