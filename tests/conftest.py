"""Test tiers: every test gets its markers here, from where it is and what it uses.

- browser: everything under tests/browser (Chromium, JupyterLab);
- notebooks: the stored notebooks executed by nbval (notebooks/*.ipynb), and tests that run nbval;
- classroom: tests/test_classroom.py (the instructor's CLI, exports, student copies);
- oracle: a test that uses robotpy-wpimath (its module calls ``require()`` at the top, or the test's
  own source names wpimath or wpilib_oracle);
- slow: marked in the test file (``@pytest.mark.slow``), or listed in SLOW or SLOW_FIXTURES below.

The quick tier: python -m pytest -m "not (browser or notebooks or classroom or slow)"
"""

import inspect
import pathlib

import pytest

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
    for item in items:  # in a JUnit XML report (--junitxml), for benchmarks/ci_phases.py's seconds per tier
        item.user_properties.append(("tiers", " ".join(sorted({m.name for m in item.iter_markers()} & TIERS))))
