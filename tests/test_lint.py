"""The clone is clean under the project's ruff configuration ([tool.ruff] in pyproject.toml): the
package, the tests, the benchmarks and the notebooks, as `ruff check .` sees them."""

import pathlib
import shutil
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]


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


@pytest.fixture(autouse=True)
def in_a_clone():
    if not (REPO / "pyproject.toml").is_file():
        pytest.skip("the package is installed outside its clone: no pyproject.toml with the ruff settings")


def test_ruff_check_is_clean():
    done = subprocess.run([*ruff_command(), "check", "--no-cache", "."], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr


def test_ruff_sees_the_notebooks_and_the_benchmarks():
    """`ruff check .` must look at the notebooks (ruff >= 0.6 does by default) and benchmarks/."""
    done = subprocess.run([*ruff_command(), "check", "--no-cache", "--show-files", "."], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    seen = {pathlib.Path(line.strip()).resolve() for line in done.stdout.splitlines() if line.strip()}
    for expected in (*sorted((REPO / "notebooks").glob("*.ipynb")), REPO / "benchmarks" / "loop.py",
                     REPO / "diffswerve_lite" / "classroom" / "cli.py"):
        assert expected.resolve() in seen, expected.name
