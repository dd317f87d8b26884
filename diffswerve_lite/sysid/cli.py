"""The command line: ``python -m diffswerve_lite.sysid FILE [options]`` (see ``main``)."""

from __future__ import annotations

import json
import os
import pathlib
import sys
import warnings
from collections.abc import Sequence

from .._checks import OneLineParser
from ..coupled import CoupledConstants
from .data import DEFAULT_MAX_VOLTAGE, METHODS, SysIdError, SysIdWarning
from .fits import fit_file, module_constants
from .wpilog import QUANTITIES

PROG = "python -m diffswerve_lite.sysid"
METHOD_NOTES = {
    "ours": ("method 'ours' (the default): fresh sensor samples only, each run differentiated on its own clock; "
             "K_v and K_s agree with SysId's, K_a is higher than SysId's (which keeps repeated rows) and closer "
             "to the truth (notebook 11); SysId's own numbers: --method sysid"),
    "sysid": ("method 'sysid': WPILib SysId's analysis (2022/23 for the JSON, 2024+ for a WPILOG), so the gains "
              "are the ones SysId shows; its K_a is biased low by repeated sensor rows (notebook 11); the more "
              "accurate fit is the default method"),
}


def _table(fits) -> str:
    # rms: ours is the voltage residual; SysId's is its acceleration RMSE (what its GUI shows)
    rms = "rms [u/s^2]" if fits and all(fit.method == "sysid" for fit in fits) else "rms [V]"
    lines = [f"{'fit':<24s}{'ks [V]':>10s}{'kv [V/(u/s)]':>14s}{'ka [V/(u/s^2)]':>16s}{'R^2':>8s}{rms:>12s}"
             f"  units (u)"]
    for fit in fits:
        ka = f"{fit.ka:16.6g}" if fit.ka is not None else f"{'not determined':>16s}"
        lines.append(f"{fit.name:<24s}{fit.ks:10.5g}{fit.kv:14.6g}{ka}{fit.r2:8.4f}{fit.rms:12.4g}  {fit.units}")
    return "\n".join(lines)


def _entries(specs):
    """--entry QUANTITY[:MOTOR]=NAME, repeated -> read_wpilog's entries."""
    out = {}
    for spec in specs:
        key, sep, name = spec.partition("=")
        quantity, _, motor = key.partition(":")
        if not sep or not name or quantity not in QUANTITIES:
            raise SysIdError(f"--entry must be QUANTITY[:MOTOR]=NAME with QUANTITY one of {', '.join(QUANTITIES)}, "
                             f"got {spec!r}")
        out[(quantity, motor or "motor")] = name
    return out or None


def _write_constants(out: pathlib.Path, constants: CoupledConstants, source: pathlib.Path) -> None:
    """Write ``constants`` to ``out`` as JSON (only that file); refuse to overwrite the log or a non-file."""
    if out.exists() and (not out.is_file() or (source.exists() and out.samefile(source))):
        raise SysIdError(f"--constants must name a new or regular file other than the log, got {out}")
    data = {"kv": constants.kv, "ka_common": constants.ka_common, "ka_differential": constants.ka_differential,
            "turn_ratio": constants.turn_ratio, "ks": constants.ks,
            "units": "V, motor rad/s, motor rad/s^2; turn_ratio module rad per motor rad", "source": source.name}
    try:
        out.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    except OSError as error:
        raise SysIdError(f"cannot write --constants {out}: {error.strerror or error}") from None


def main(argv: Sequence[str] | None = None) -> int:
    """The command line: ``python -m diffswerve_lite.sysid FILE [--method sysid] [--json] [--constants OUT.json ...]``.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments; ``sys.argv[1:]`` when None.

    Returns
    -------
    int
        The exit status: 0, 1 (an error, one line on stderr), 2 (a K_a not determined) or 130.
    """
    parser = OneLineParser(prog=PROG, description="K_s, K_v and K_a per motor and per mode from a SysId JSON or WPILOG "
                                            "file, in the log's units (SysId's JSON: its 'units').")
    parser.add_argument("file", type=pathlib.Path, help="SysId JSON (2023 and before) or a SysIdRoutine WPILOG")
    parser.add_argument("--method", choices=METHODS, default="ours",
                        help="'ours' (default: the more accurate) or 'sysid' (WPILib SysId's own numbers)")
    parser.add_argument("--json", action="store_true", help='print {"fits": [...]} as JSON')
    parser.add_argument("--max-voltage", type=float, default=DEFAULT_MAX_VOLTAGE, metavar="V",
                        help="rows at or above this |voltage| are clipped and dropped (default 12; method ours)")
    parser.add_argument("--motion-threshold", "--velocity-threshold", type=float, default=None, metavar="X",
                        help="quasistatic rows with |velocity| below X units/s are at rest (default: noise floor)")
    parser.add_argument("--test-duration", type=float, default=None, metavar="S",
                        help="SysId's test duration of the dynamic tests, s (method sysid; default: SysId's)")
    parser.add_argument("--state-entry", default=None, metavar="NAME",
                        help="WPILOG: the test-state entry (default: every sysid-test-state-<routine>)")
    parser.add_argument("--entry", action="append", default=[], metavar="QUANTITY[:MOTOR]=NAME",
                        help="WPILOG: a motor entry (voltage, position, velocity), as SysId's data selector picks it")
    parser.add_argument("--units", default=None, help="WPILOG: the unit of position, if its entries say none")
    parser.add_argument("--constants", type=pathlib.Path, default=None, metavar="OUT.json",
                        help="also write the module's CoupledConstants (kv, ka_common, ka_differential, "
                             "turn_ratio, ks; motor radians, V) as JSON to OUT.json; needs --turn-ratio")
    parser.add_argument("--turn-ratio", type=float, default=None, metavar="R",
                        help="module rad per motor rad of the common mode, for --constants")
    args = parser.parse_args(argv)
    if (args.constants is None) != (args.turn_ratio is None):
        parser.error("--constants and --turn-ratio go together")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SysIdWarning)
        try:
            fits = fit_file(args.file, motion_threshold=args.motion_threshold, max_voltage=args.max_voltage,
                            method=args.method, test_duration=args.test_duration, state_entry=args.state_entry,
                            entries=_entries(args.entry), units=args.units)
            if args.constants is not None:
                _write_constants(args.constants, module_constants(fits, args.turn_ratio), args.file)
        except (SysIdError, ValueError, TypeError, OverflowError, RecursionError, MemoryError) as error:
            print(f"{PROG}: error: {error}", file=sys.stderr)
            return 1
        except KeyboardInterrupt:
            print(f"{PROG}: interrupted", file=sys.stderr)
            return 130
    for warning in caught:
        if issubclass(warning.category, SysIdWarning):
            print(f"{PROG}: warning: {warning.message}", file=sys.stderr)
        else:
            warnings.warn_explicit(warning.message, warning.category, warning.filename, warning.lineno)
    try:
        print(json.dumps({"fits": [fit.as_dict() for fit in fits]}, indent=1) if args.json
              else f"{_table(fits)}\n{METHOD_NOTES[args.method]}")
        sys.stdout.flush()
    except BrokenPipeError:  # the reader (| head) left: no traceback, as Python's docs advise
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    notes = [fit for fit in fits if fit.ka is None]
    for fit in notes:
        print(f"{PROG}: {fit.name}: {fit.note}", file=sys.stderr)
    return 2 if notes else 0
