"""SysId fit: diffswerve_lite.sysid on a 10-minute, 200 Hz, two-motor log of the synthetic tests.

Target (issue 21): the fit, per motor and per mode, in under a second. The log is generated first
(diffswerve_lite.sysid.synthetic_recording, the differential mode of a module with mode ratio 4 and
K_s = 0.2 V); only the fit is timed.
"""

from __future__ import annotations

from bench_common import best_of, bounded_int, parser, print_figures
from diffswerve_lite import sysid
from diffswerve_lite.coupled import CoupledConstants


def bench_sysid(args) -> dict:
    seconds_per_repeat = 2 * (10.5 + 2.5)  # the four tests of synthetic_recording's defaults, with rests
    repeats = max(1, int(round(args.minutes * 60 / seconds_per_repeat)))
    log = sysid.synthetic_recording(CoupledConstants.from_mode_ratio(4.0, ks=0.2), "differential",
                                    repeats=repeats, velocity_period=0.01)
    rows = sum(run.t.size for run in log.runs)
    logged = sum(run.t[-1] - run.t[0] for run in log.runs)
    best = best_of(args.repeats, lambda: sysid.fit_recording(log))
    fits = sysid.fit_recording(log)
    print(f"sysid: {rows} rows ({logged / 60:.1f} min of tests at 200 Hz, 2 motors), {len(fits)} fits "
          f"({', '.join(f.name for f in fits)}), best of {args.repeats}")
    figures = {"rows": float(rows), "minutes logged": logged / 60, "fit seconds (target < 1)": best}
    print_figures(figures, 28)
    return figures


def main(argv=None) -> dict:
    p = parser("sysid.py", __doc__)
    p.add_argument("--minutes", type=bounded_int(1, 120), default=10, help="minutes of logged tests")
    p.add_argument("--repeats", type=bounded_int(1, 100), default=3, help="runs; the best one counts")
    return bench_sysid(p.parse_args(argv))


if __name__ == "__main__":
    main()
