"""SysId's JSON (WPILib SysId 2022 and 2023): reading it in the team's units, and writing it."""

from __future__ import annotations

import json
import os
import pathlib
import warnings

import numpy as np

from .data import TESTS, Recording, Run, SysIdError, SysIdWarning, unit_name
from .reading import open_log, read_bytes

JSON_TESTS = {"slow-forward": "quasistatic-forward", "slow-backward": "quasistatic-reverse",
              "fast-forward": "dynamic-forward", "fast-backward": "dynamic-reverse"}
JSON_MECHANISMS = {"Simple": 1, "Drivetrain": 2}  # mechanism -> motors; the rows' layout below
ROW_WIDTHS = {1: 4, 2: 9}  # [t, V, pos, vel]; [t, V_l, V_r, pos_l, pos_r, vel_l, vel_r, angle, rate]
UNSUPPORTED = {"Arm": "an arm needs a gravity term K_g cos(angle)",
               "Elevator": "an elevator needs a constant gravity term K_g",
               "Drivetrain (Angular)": "SysId reports the turning test per radian of the robot's turn, with the "
                                       "track width; this fit does not model the turn"}
CONFIG_KEYS = {"motor controllers", "primary motor ports", "is drivetrain", "gearing numerator",
               "counts per rotation"}  # SysId's logger configuration (its config.json), which teams commit beside logs
MAX_DIGITS = 300  # an integer literal longer than this is beyond any float


def _integer(text: str) -> float:
    if len(text.lstrip("-")) > MAX_DIGITS:
        raise SysIdError(f"an integer of {len(text)} digits is beyond the float range")
    return float(text)


def read_json(path: str | os.PathLike) -> Recording:
    """SysId's JSON (2023 and before): {"test": mechanism, "units", "unitsPerRotation", "slow-forward": rows, ...}.

    Positions and velocities are logged in rotations and multiplied by ``unitsPerRotation``, as
    SysId does, so the recording (and every fit of it) is in the team's ``units`` (e.g. meters).

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    Recording
        Its routine ('Simple': one motor; 'Drivetrain': left and right), source 'json'.

    Raises
    ------
    SysIdError
        For a file that cannot be read, or a mechanism, layout or unit this fit does not handle.

    Warns
    -----
    SysIdWarning
        For a test that is missing or empty (the fit goes on without it).
    """
    path, _ = open_log(path)
    try:
        data = json.loads(read_bytes(path).decode("utf-8"), parse_int=_integer)
    except SysIdError as error:
        raise SysIdError(f"{path.name} is not SysId data: {error}") from None
    except RecursionError:
        raise SysIdError(f"{path.name} is not SysId data: its JSON is nested too deeply") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise SysIdError(f"{path.name} is not SysId data: neither a WPILOG nor JSON ({error})") from None
    if isinstance(data, dict) and not any(key in data for key in JSON_TESTS) and CONFIG_KEYS & data.keys():
        raise SysIdError(f"{path.name} is SysId's logger configuration (motor ports, gearing, encoder settings), "
                         "not recorded data: fit the sysid_data*.json file SysId saved after the tests")
    if not isinstance(data, dict) or "test" not in data or not any(key in data for key in JSON_TESTS):
        raise SysIdError(f"{path.name} is not SysId data: a SysId JSON has the keys 'test' and "
                         f"{', '.join(repr(k) for k in JSON_TESTS)}")
    mechanism = data["test"]
    if not isinstance(mechanism, str):
        raise SysIdError(f"{path.name} is not SysId data: 'test' must name the mechanism, got {mechanism!r:.60}")
    if mechanism in UNSUPPORTED:
        raise SysIdError(f"{path.name}: mechanism type {mechanism!r} is not supported ({UNSUPPORTED[mechanism]}); "
                         "use WPILib's SysId for it")
    if mechanism not in JSON_MECHANISMS:
        raise SysIdError(f"{path.name}: mechanism type {mechanism[:60]!r} is not supported (expected "
                         f"{' or '.join(repr(m) for m in JSON_MECHANISMS)})")
    units = data.get("units", "rotations")
    factor = data.get("unitsPerRotation", 1.0 if "units" not in data else None)
    if not isinstance(units, str):
        raise SysIdError(f"{path.name}: 'units' must name the unit, got {units!r:.60}")
    if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not (0 < factor < 1e150):
        raise SysIdError(f"{path.name}: 'unitsPerRotation' must be a positive number (the units per rotation SysId "
                         f"scales positions and velocities by), got {factor!r:.60}")
    motors = JSON_MECHANISMS[mechanism]
    width = ROW_WIDTHS[motors]
    runs = []
    for key, test in JSON_TESTS.items():
        if key not in data:
            warnings.warn(f"{path.name}: there is no '{key}' test; fitted without it (SysId needs all four)",
                          SysIdWarning, stacklevel=2)
            continue
        try:
            rows = np.asarray(data[key], dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise SysIdError(f"{path.name} is not SysId data: '{key}' is not a table of numbers") from None
        if rows.size == 0:
            warnings.warn(f"{path.name}: the '{key}' test is empty (no rows); fitted without it (SysId needs all "
                          "four: K_a and K_s come out biased without one of them)", SysIdWarning, stacklevel=2)
            continue
        if rows.ndim != 2 or rows.shape[1] != width:
            other = [m for m, n in JSON_MECHANISMS.items() if rows.ndim == 2 and ROW_WIDTHS[n] == rows.shape[1]]
            hint = f": that is the {other[0]!r} layout; check 'test'" if other else ""
            raise SysIdError(f"{path.name} is not SysId data: '{key}' rows must have {width} numbers for "
                             f"{mechanism!r}, got shape {rows.shape}{hint}")
        if not np.isfinite(rows).all():
            raise SysIdError(f"{path.name}: '{key}' holds NaN or infinite values")
        rows = rows.copy()
        if motors == 1:  # [t, V, position, velocity]
            rows[:, 2:4] *= factor
            runs.append(Run(test, rows[:, 0], rows[:, 1:2], rows[:, 2:3], rows[:, 3:4]))
        else:  # [t, V_left, V_right, pos_left, pos_right, vel_left, vel_right, angle, rate]
            rows[:, 3:7] *= factor
            runs.append(Run(test, rows[:, 0], rows[:, 1:3], rows[:, 3:5], rows[:, 5:7]))
    return Recording("", ("motor",) if motors == 1 else ("left", "right"), unit_name(units), runs, "json")


def write_json(recording: Recording, path: str | os.PathLike) -> None:
    """Write ``recording`` as SysId's 2023 JSON ('Simple' for one motor, 'Drivetrain' for two).

    The drivetrain's angle and rate are 0. Each test may have one run only, as in SysId's file.
    Positions and velocities are written in the recording's units with unitsPerRotation 1.

    Parameters
    ----------
    recording : Recording
        One or two motors.
    path : str or os.PathLike
        The file written.

    Raises
    ------
    TypeError
        If recording is not a Recording.
    ValueError
        If it does not have one or two motors, or has two runs of one test.
    """
    if not isinstance(recording, Recording):
        raise TypeError(f"recording must be a Recording, got {type(recording).__name__}")
    if len(recording.motors) not in (1, 2):
        raise ValueError(f"recording must have one or two motors for SysId's JSON, got {len(recording.motors)}")
    keys = {test: key for key, test in JSON_TESTS.items()}
    data = {"test": "Simple" if len(recording.motors) == 1 else "Drivetrain", "units": recording.units,
            "unitsPerRotation": 1.0, "sysid": True}
    for run in recording.runs:
        if run.test not in TESTS:
            raise ValueError(f"recording's runs must be SysId tests ({', '.join(TESTS)}), got {run.test!r}")
        key = keys[run.test]
        if key in data:
            raise ValueError(f"recording has two {run.test} runs; SysId's JSON holds one per test")
        if len(recording.motors) == 1:
            rows = np.column_stack([run.t, run.voltage[:, 0], run.position[:, 0], run.velocity[:, 0]])
        else:
            rows = np.column_stack([run.t, run.voltage, run.position, run.velocity, np.zeros((run.t.size, 2))])
        data[key] = rows.tolist()
    pathlib.Path(path).write_text(json.dumps(data), encoding="utf-8")
