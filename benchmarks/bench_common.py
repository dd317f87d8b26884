"""What the benchmark scripts share: timing, argument checks with one-line errors, the clone's folders.

The benchmarks are maintainers' tools, run from a clone (CONTRIBUTING.md, "Benchmarks"); they import
the package as installed (pip install -e .) or from PYTHONPATH.
"""

from __future__ import annotations

import argparse
import pathlib
import time

CLONE = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOKS = CLONE / "notebooks"
NBVAL_SANITIZE = CLONE / "tests" / "nbval_sanitize.cfg"


def best_of(repeats: int, function) -> float:
    """Best wall time in seconds of ``repeats`` calls (the least disturbed run)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def bounded_int(low: int, high: int):
    """An argparse type: an integer from ``low`` to ``high``, with a one-line message otherwise."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer from {low} to {high}, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected an integer from {low} to {high}, got {value}")
        return value
    parse.__name__ = "integer"
    return parse


class OneLineParser(argparse.ArgumentParser):
    def error(self, message):  # one line on stderr, exit status 2, no usage block
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def parser(script: str, doc: str) -> OneLineParser:
    return OneLineParser(prog=f"python benchmarks/{script}", description=doc.strip().splitlines()[0])


def notebooks_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--notebooks", type=pathlib.Path, default=NOTEBOOKS, metavar="DIR",
                        help="folder of the notebooks (default: the clone's notebooks/)")


def print_figures(figures: dict, width: int) -> None:
    for name, value in figures.items():
        print(f"  {name:{width}s} {value:10.3f}")
