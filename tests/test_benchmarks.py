"""Each benchmark in benchmarks/ runs once, at a small size, as a maintainer runs it (a script in a
fresh process); its figures are printed, and its mistakes are one line."""

import os
import pathlib
import re
import shutil
import subprocess
import sys

import nbformat
import pytest

CLONE = pathlib.Path(__file__).resolve().parents[1]
BENCHMARKS = CLONE / "benchmarks"


def run(script, *args, timeout=600):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(CLONE), os.environ.get("PYTHONPATH")])),
           "MPLBACKEND": "agg"}
    return subprocess.run([sys.executable, str(BENCHMARKS / script), *args], cwd=CLONE, env=env,
                          capture_output=True, text=True, timeout=timeout)


def figures(stdout):
    """{name: value} of the lines "  name   value" a benchmark prints."""
    found = {}
    for line in stdout.splitlines():
        name, _, value = line.strip().rpartition(" ")
        try:
            found[name.strip()] = float(value)
        except ValueError:
            continue
    return found


@pytest.mark.slow
@pytest.mark.oracle
def test_loop_bench():
    pytest.importorskip("wpimath", reason="the loop bench compares with robotpy-wpimath")
    done = run("loop.py", "--steps", "50", "--trials", "10", "--repeats", "1")
    assert done.returncode == 0, done.stderr
    shown = figures(done.stdout)
    for name in ("our loop, one trajectory [us/step]", "simulate(trials=10) [us/trial-step]",
                 "WPILib LinearSystemLoop from Python [us/step]", "our loop / WPILib (target <= 2)"):
        assert shown[name] > 0, name


@pytest.mark.parametrize("argv", [["--steps", "x"], ["--steps", "0"], ["--trials", "10000000000"],
                                  ["--repeats", "-3"], ["nonsense"], ["--steps"]])
def test_loop_bench_mistakes_are_one_line(argv):
    done = run("loop.py", *argv, timeout=120)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "error:" in done.stderr and "Traceback" not in done.stderr


@pytest.mark.slow
@pytest.mark.notebooks
def test_notebooks_bench_times_the_import_only_floor(tmp_path):
    """One small notebook against one floor notebook. The floor is the bare notebook that imports the
    libraries (bench.py once defined the browser bench's swap-only floor under the same name, which
    replaced this one)."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("import diffswerve_lite as ds\nprint(ds.fmt(2.5))")])
    nb.metadata.kernelspec = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
    nbformat.write(nb, tmp_path / "01_small.ipynb")
    done = run("notebooks.py", "--notebooks", str(tmp_path))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert "the floor's one cell: %matplotlib inline; import numpy as np; import control" in done.stdout
    assert "interactive" not in done.stdout
    shown = figures(done.stdout)
    assert shown["notebooks"] == 1 and shown["suite [s]"] > 0 and shown["floor [s]"] > 0


@pytest.mark.slow  # imports nbformat and the package in a fresh process
def test_notebooks_bench_without_notebooks_is_one_line(tmp_path):
    done = run("notebooks.py", "--notebooks", str(tmp_path), timeout=120)
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert "no notebook (*.ipynb) found in" in done.stderr


@pytest.mark.slow
def test_widgets_bench():
    done = run("widgets.py", "--repeats", "1")
    assert done.returncode == 0, done.stderr
    for name in ("04 lqr_explorer", "05 kalman_explorer", "06 loop_explorer"):
        assert re.search(rf"{name} +median +[0-9.]+ ms, slowest +[0-9.]+ ms", done.stdout), (name, done.stdout)


@pytest.mark.slow
@pytest.mark.browser
def test_browser_bench(tmp_path):
    """One slider notebook (05) and the swap-only floor, one timed change per slider."""
    # Asked in a fresh process: in this one the browser suite's Playwright may hold the asyncio loop,
    # where Playwright's sync API refuses to start.
    asked = subprocess.run([sys.executable, "-c", "import browser_harness; print(browser_harness.why_no_browser())"],
                           cwd=CLONE / "tests" / "browser", capture_output=True, text=True, timeout=300,
                           env={**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [
                               str(CLONE / "tests" / "browser"), str(CLONE), os.environ.get("PYTHONPATH")]))})
    reason = asked.stdout.strip() if asked.returncode == 0 else asked.stderr.strip().splitlines()[-1]
    if reason and reason != "None":
        pytest.skip(reason)
    pytest.importorskip("jupyterlab", reason="the browser bench serves the notebooks in JupyterLab")
    shutil.copy(CLONE / "notebooks" / "05_kalman.ipynb", tmp_path)
    done = run("browser.py", "--notebooks", str(tmp_path), "--changes", "1")
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    for label in ("05 state_std", "05 meas_std", "05 seed", "floor (swap only)"):
        assert re.search(rf"{re.escape(label)} +median +[0-9.]+ ms, worst +[0-9.]+ ms", done.stdout), label


@pytest.mark.slow
def test_sysid_bench():
    pytest.importorskip("wpiutil", reason="diffswerve_lite.sysid's WPILOG reader needs robotpy-wpiutil")
    result = run("sysid.py", "--minutes", "1", "--repeats", "1")
    assert result.returncode == 0, result.stderr
    found = figures(result.stdout)
    assert found["rows"] > 10_000 and 0.5 < found["minutes logged"] < 1.5 and found["fit seconds (target < 1)"] > 0


def test_ci_phases_sums_each_tier_from_a_junit_report(tmp_path):
    """A report as pytest writes it with tests/conftest.py's tier property, and .ci/run's phase record."""
    (tmp_path / "report.xml").write_text(
        '<?xml version="1.0" encoding="utf-8"?><testsuites><testsuite name="pytest">'
        '<testcase classname="tests.test_a" name="quick_one" time="1.5"><properties>'
        '<property name="tiers" value="" /></properties></testcase>'
        '<testcase classname="tests.browser.test_b" name="slow_browser" time="10.0"><properties>'
        '<property name="tiers" value="browser slow" /></properties></testcase>'
        '<testcase classname="notebooks.01_model.ipynb" name="Cell 1" time="2.25"><properties>'
        '<property name="tiers" value="notebooks" /></properties></testcase>'
        '</testsuite></testsuites>', encoding="utf-8")
    (tmp_path / "phases.tsv").write_text("latest: set-up\t100.0\t160.5\nlatest: tests\t160.5\t400.0\n")
    done = run("ci_phases.py", "--phases", str(tmp_path / "phases.tsv"), "--junit", f"latest={tmp_path / 'report.xml'}",
               "--total", "450", timeout=120)
    assert done.returncode == 0, done.stderr
    shown = figures(done.stdout)
    assert "latest: seconds per tier" in done.stdout and "all 3, quick 1, browser 1, notebooks 1" in done.stdout
    assert shown["latest: set-up [s]"] == 60.5 and shown["latest: tests [s]"] == 239.5
    assert shown["latest all [s]"] == 13.8 and shown["latest quick [s]"] == 1.5
    assert shown["latest browser [s]"] == shown["latest slow [s]"] == 10.0
    assert shown["latest notebooks [s]"] == 2.2 and shown["latest classroom [s]"] == 0.0


@pytest.mark.parametrize("argv", [[], ["--junit", "x"], ["--junit", "x=missing.xml"], ["--phases", "missing.tsv"],
                                  ["--total", "soon"]])
def test_ci_phases_mistakes_are_one_line(argv):
    done = run("ci_phases.py", *argv, timeout=120)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "error:" in done.stderr and "Traceback" not in done.stderr
