"""CI's phases in seconds: set-up and tests of each environment (.ci/run's record), and each tier's share
of a test run (pytest's JUnit XML): python benchmarks/ci_phases.py --junit NAME=REPORT.xml [options]

.ci/run passes its phase record and both environments' reports. For one test run of your own:
``python -m pytest --junitxml=report.xml``, then ``python benchmarks/ci_phases.py --junit mine=report.xml``.
A test's seconds are pytest's for it, set-up and teardown included (a session fixture's start-up is
counted in the first test that uses it). A test counts in every tier it is marked with (tests/conftest.py
records them in the report); "quick" is the quick tier, the tests in none of browser, notebooks,
classroom and slow. Needs only the standard library.
"""

from __future__ import annotations

import pathlib
import xml.etree.ElementTree as ElementTree

from bench_common import parser

TIERS = ("quick", "browser", "notebooks", "classroom", "slow", "oracle")
NOT_QUICK = {"browser", "notebooks", "classroom", "slow"}


def read_phases(path: pathlib.Path) -> list[tuple[str, float, float]]:
    """(name, start, end) of each phase in .ci/run's record: lines "NAME<TAB>START<TAB>END", epoch seconds."""
    phases = []
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ValueError(f"cannot read the phase record {path}: {error}") from None
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            name, start, end = line.split("\t")
            phases.append((name, float(start), float(end)))
        except ValueError:
            raise ValueError(f"{path}, line {number}: expected NAME<TAB>START<TAB>END, got {line!r}") from None
    return phases


def tier_seconds(report: pathlib.Path) -> dict[str, tuple[int, float]]:
    """{tier: (tests, seconds)} of a JUnit XML report, plus "all" (every test once)."""
    try:
        root = ElementTree.parse(report).getroot()
    except (OSError, ElementTree.ParseError) as error:
        raise ValueError(f"cannot read the JUnit XML report {report}: {error}") from None
    totals = {tier: [0, 0.0] for tier in ("all", *TIERS)}
    cases = root.iter("testcase")
    for case in cases:
        seconds = float(case.get("time", 0.0))
        tiers = set()
        for prop in case.iter("property"):
            if prop.get("name") == "tiers":
                tiers = set(prop.get("value", "").split())
        if not tiers & NOT_QUICK:
            tiers.add("quick")
        for tier in ("all", *tiers):
            if tier in totals:
                totals[tier][0] += 1
                totals[tier][1] += seconds
    return {tier: (count, seconds) for tier, (count, seconds) in totals.items()}


def main(argv=None) -> dict:
    p = parser("ci_phases.py", __doc__)
    p.add_argument("--junit", action="append", default=[], metavar="NAME=REPORT",
                   help="an environment's name and its pytest --junitxml report (repeat for each)")
    p.add_argument("--phases", type=pathlib.Path, metavar="FILE", help=".ci/run's record of its phases")
    p.add_argument("--total", type=float, metavar="SECONDS", help="the whole run's wall time")
    args = p.parse_args(argv)
    if not args.junit and args.phases is None:
        p.error("give --junit NAME=REPORT or --phases FILE")
    figures = {}
    try:
        phases = read_phases(args.phases) if args.phases is not None else None
        reports = []
        for given in args.junit:
            name, _, report = given.partition("=")
            if not name or not report:
                p.error(f"--junit expects NAME=REPORT, got {given!r}")
            reports.append((name, tier_seconds(pathlib.Path(report))))
        if phases is not None:
            print("phases (wall time)")
            first = min((start for _, start, _ in phases), default=0.0)
            for name, start, end in phases:
                figures[f"{name} [s]"] = end - start
                print(f"  {name + ' [s]':40s} {end - start:10.1f}")
                figures[f"{name} starts at [s]"] = start - first
        for name, tiers in reports:
            print(f"{name}: seconds per tier, summed over its tests (pytest's report; with -n 2 workers the sum"
                  " exceeds the wall time); tests: "
                  + ", ".join(f"{tier} {count}" for tier, (count, _) in tiers.items()))
            for tier, (_, seconds) in tiers.items():
                figures[f"{name} {tier} [s]"] = seconds
                print(f"  {f'{name} {tier} [s]':40s} {seconds:10.1f}")
    except ValueError as error:
        p.exit(2, f"{p.prog}: error: {error}\n")
    if args.total is not None:
        figures["total [s]"] = args.total
        print(f"  {'total [s] (target <= 1500)':40s} {args.total:10.1f}")
    return figures


if __name__ == "__main__":
    main()
