"""Test tiers: every test gets its markers here, from where it is and what it uses.

- browser: everything under tests/browser (Chromium, JupyterLab);
- notebooks: the stored notebooks executed by nbval (notebooks/*.ipynb), and tests that run nbval;
- classroom: tests/test_classroom.py (the instructor's CLI, exports, student copies);
- oracle: a test that uses robotpy-wpimath (its module calls ``require()`` at the top, or the test's
  own source names wpimath or wpilib_oracle);
- slow: marked in the test file (``@pytest.mark.slow``), or listed in SLOW or SLOW_FIXTURES below.

The quick tier: python -m pytest -m "not (browser or notebooks or classroom or slow)"

Both cores: ``python -m pytest -n 2`` (pytest-xdist) runs the tests on two workers, each file on one
(a notebook's cells in order in one kernel), the browser tier in two groups: see ``xdist_group``.

The tests, and every kernel, server and command they start, run on one BLAS thread (unless the
environment says otherwise): see BLAS_THREADS below.
"""

import inspect
import os
import pathlib

import pytest

# One BLAS thread. The package's matrices are 2x2 to 10x10 (and 3 x trials), too small for a second
# thread to help, but once one of scipy's solves has woken OpenBLAS's second thread it busy-waits through
# the rest of the process and takes the other core (interactive.py does the same for the sliders). Set
# here, before any kernel starts, so nbval's kernels, JupyterLab's and the classroom's inherit it; the
# numbers do not change (nbval compares them). Measured on notebooks 08 and 09 under strict nbval on the
# 2-core machine: 50.6 s of CPU time with the default threads, 29.5 s with one.
BLAS_THREADS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
for _name, _value in BLAS_THREADS.items():
    os.environ.setdefault(_name, _value)
try:  # this process may have loaded numpy already: limit it where it runs
    from threadpoolctl import threadpool_limits
except ImportError:  # threadpoolctl comes with the notebooks extra; without it only the subprocesses are limited
    pass
else:
    if os.environ["OPENBLAS_NUM_THREADS"] == "1":
        _BLAS_LIMIT = threadpool_limits(limits=1, user_api="blas")

TESTS = pathlib.Path(__file__).resolve().parent
# Slow tests in files other work is adding to (marked here so those files need no edit): node ids.
SLOW = {
    "tests/test_numerical_edges.py::test_latency_refusal_names_delay",
    "tests/test_controllers.py::test_van_loan_matches_the_integral",
}
# Module-scoped fixtures that take more than a few seconds: {test file: fixture}.
SLOW_FIXTURES = {"test_envelope.py": "envelope"}  # notebook 07's whole sweep
TIERS = {"browser", "notebooks", "classroom", "oracle", "slow"}  # the markers above
ORACLE_WORDS = ("wpimath", "wpilib_oracle", "wpilib_loop", "wpilib_parts", "wpilib_system")


def uses_the_oracle(item) -> bool:
    module = getattr(item, "module", None)
    if module is None:
        return False
    try:
        module_source = inspect.getsource(module)
    except (OSError, TypeError):
        return False
    if any(line.startswith("require()") for line in module_source.splitlines()):
        return True  # the whole module skips without the oracle
    try:
        source = inspect.getsource(item.function)
    except (OSError, TypeError, AttributeError):
        return False
    return any(word in source for word in ORACLE_WORDS) or "require()" in source


# The browser tier in worker groups. The exported decks and pages are opened from files in Chromium alone
# (BROWSER_GROUPS). The tests in JupyterLab share one server per worker and one run of each notebook in it
# (tests/browser/conftest.py, ran_notebook), so every test of one notebook stays in one group: the notebooks
# alternate between two groups by their number, and the tests of no one notebook (notebook 06's frame and
# autosave checks, Ctrl-C, the plumbing) form a third. Each worker that takes a JupyterLab group starts its own
# server (about 10 s). One group for the whole lab made it the run's critical path: 620 s of 870 s of browser
# tests on one worker, quiet (before that, one group for the whole tier: 1874 s against 1217 s for the rest).
BROWSER_GROUPS = {"test_offline_exports.py": "browser-exports"}  # any other browser file: LAB_GROUPS
NOTEBOOK_PARAMS = ("ran_notebook", "student_copy", "path")  # the fixtures and arguments that name a notebook
LAB_GROUPS = ("browser-lab-even", "browser-lab-odd", "browser-lab-rest")


def lab_group(item) -> str:
    """The group of a test in JupyterLab: by the number of the notebook it reads, else the rest."""
    params = getattr(getattr(item, "callspec", None), "params", {})
    for name in NOTEBOOK_PARAMS:
        if name in params:
            number = pathlib.PurePath(str(params[name])).name[:2]
            if number.isdigit():
                return LAB_GROUPS[int(number) % 2]
    return LAB_GROUPS[2]


def xdist_group(item) -> str:
    """The worker group of a test under ``python -m pytest -n 2`` (pytest-xdist; ``--dist loadgroup``, set in
    pyproject.toml, keeps a group on one worker): its file, so that a notebook's cells run in order in one
    kernel and a module's fixtures are built once; the browser tier in the groups above, each worker with its
    own Chromium (and JupyterLab, for the tests in it)."""
    path = pathlib.Path(str(item.path)).resolve()
    if TESTS / "browser" in path.parents:
        return BROWSER_GROUPS.get(path.name) or lab_group(item)
    return path.name if path.suffix == ".ipynb" else str(path.relative_to(TESTS.parent))


# tryfirst: pytest-xdist before 3.7 reads the xdist_group marks in its own pytest_collection_modifyitems, which a
# worker registers after this conftest (so it ran first, and the groups were missed: on the floor's 3.6.1 a
# notebook's cells went to both workers and 164 nbval cells failed with NameError).
@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        path = pathlib.Path(str(item.path)).resolve()
        if path.suffix == ".ipynb":
            item.add_marker(pytest.mark.notebooks)
            continue
        if TESTS / "browser" in path.parents:
            item.add_marker(pytest.mark.browser)
        if path == TESTS / "test_classroom.py":
            item.add_marker(pytest.mark.classroom)
        if item.nodeid.split("[")[0] in SLOW or SLOW_FIXTURES.get(path.name) in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)
        if uses_the_oracle(item):
            item.add_marker(pytest.mark.oracle)
    if config.pluginmanager.hasplugin("xdist"):
        for item in items:
            item.add_marker(pytest.mark.xdist_group(xdist_group(item)))
    for item in items:  # in a JUnit XML report (--junitxml), for benchmarks/ci_phases.py's seconds per tier
        item.user_properties.append(("tiers", " ".join(sorted({m.name for m in item.iter_markers()} & TIERS))))
