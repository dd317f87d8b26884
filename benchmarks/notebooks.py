"""The notebook suite under strict nbval, serially, against a floor of as many bare notebooks that
only import numpy, control, matplotlib and the package: python benchmarks/notebooks.py [options]

Both run as the test suite runs them: one BLAS thread (tests/conftest.py's BLAS_THREADS), unless the
environment sets its own. The figures are the medians of ``--repeats`` runs.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import nbformat

from bench_common import NBVAL_SANITIZE, bounded_int, notebooks_option, parser, print_figures
from diffswerve_lite.classroom import ClassroomError, execute, find_notebooks

# The floor: a bare notebook that only imports the libraries the notebooks use and the package.
# (Before 0.2 the browser bench's swap-only floor was defined under the same name further down
# bench.py and replaced this one, so this bench timed the wrong floor; one bench a file now.)
IMPORT_ONLY_SOURCE = """%matplotlib inline
import numpy as np
import control
import matplotlib.pyplot as plt
import diffswerve_lite"""


# As tests/conftest.py sets them for every kernel the tests start (its comment says why).
BLAS_THREADS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def time_nbval(paths, cwd, per_notebook: dict | None = None) -> float:
    """Wall seconds of nbval on ``paths``; with ``per_notebook``, each notebook's seconds (its cells' in
    pytest's JUnit XML report, the kernel's start in its first) are appended to its list there."""
    report = Path(cwd) / "nbval-report.xml"
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
               "--nbval", "--nbval-current-env", "--nbval-sanitize-with", str(NBVAL_SANITIZE),
               f"--junitxml={report}", *map(str, paths)]
    start = time.perf_counter()
    outer = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")}  # no outer addopts or xdist
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, env={**BLAS_THREADS, **outer})
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"nbval failed:\n{done.stdout[-2000:]}")
    if per_notebook is not None:
        seconds = {}
        names = [Path(p).name for p in paths]
        for case in ElementTree.parse(report).getroot().iter("testcase"):
            # The class name is the notebook's path with its folders' "/" written "." (pytest's JUnit XML).
            name = next((n for n in names if case.get("classname", "").endswith(n)), "other")
            seconds[name] = seconds.get(name, 0.0) + float(case.get("time", 0.0))
        for name, value in seconds.items():
            per_notebook.setdefault(name, []).append(value)
    return elapsed


def bench_notebooks(args) -> dict:
    notebooks = find_notebooks(args.notebooks)
    with tempfile.TemporaryDirectory() as tmp:
        floors = []
        for i in range(len(notebooks)):
            nb = nbformat.v4.new_notebook()
            nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
            nb.cells = [nbformat.v4.new_code_cell(IMPORT_ONLY_SOURCE)]
            execute(nb, Path(tmp))
            path = Path(tmp) / f"floor_{i:02d}.ipynb"
            nbformat.write(nb, path)
            floors.append(path)
        # Alternated, so that a busy spell of the machine slows both alike.
        suite_times, floor_times, per_notebook = [], [], {}
        for _ in range(args.repeats):
            suite_times.append(time_nbval(notebooks, tmp, per_notebook))
            floor_times.append(time_nbval(floors, tmp))
        suite, floor = statistics.median(suite_times), statistics.median(floor_times)
    n = len(notebooks)
    figures = {"notebooks": n, "suite [s]": suite, "suite per notebook [s]": suite / n,
               "floor [s]": floor, "floor per notebook [s]": floor / n,
               "suite / floor (target <= 1.5)": suite / floor}
    blas = os.environ.get("OPENBLAS_NUM_THREADS", BLAS_THREADS["OPENBLAS_NUM_THREADS"])
    print(f"notebook suite under nbval, serial, median of {args.repeats} (each alternated with the floor), "
          f"{blas} BLAS thread(s), load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; "
          "the floor's one cell: " + IMPORT_ONLY_SOURCE.replace("\n", "; "))
    print_figures(figures, 32)
    print("  each notebook's share of the suite (median seconds under nbval, its kernel's start included):")
    for name, times in sorted(per_notebook.items(), key=lambda item: -statistics.median(item[1])):
        figures[f"{name} [s]"] = statistics.median(times)
        print(f"    {name:45s} {statistics.median(times):8.1f}")
    return figures


def main(argv=None) -> dict:
    p = parser("notebooks.py", __doc__)
    notebooks_option(p)
    p.add_argument("--repeats", type=bounded_int(1, 100), default=1, help="runs of each; the median counts")
    args = p.parse_args(argv)
    try:
        return bench_notebooks(args)
    except ClassroomError as error:
        p.exit(2, f"{p.prog}: error: {error}\n")


if __name__ == "__main__":
    main()
