"""``method="sysid"``: WPILib SysId's own analysis, so a team sees the gains it already has.

Written from the description of SysId's analysis (sysid's AnalysisManager, FilteringUtils,
FeedforwardAnalysis and OLS: 2022.4/2023.4 for the JSON, allwpilib's sysid 2024 and later for a
WPILOG), not from its code. Per motor and per test:

- *JSON (2022/23).* Each row [t, V, position, velocity] (positions and velocities already times
  ``unitsPerRotation``); the voltage takes the velocity's sign; the last row is dropped (each row's
  dt is the time to the next one).
- *WPILOG (2024+).* The first run of each test state; its voltage samples are the clock, the
  position and velocity are interpolated linearly at their times; the last sample is dropped.
- *Quasistatic tests*: rows at 0 V or with |v| below the velocity threshold are dropped (the
  threshold defaults to the least noise floor of the quasistatic tests, ``noise_floor``).
- *Acceleration*: the 3-point central difference (v[i+1] - v[i-1]) / (2 dt) with dt the mean of
  the run's row periods below 0.5 s; the first row uses (v[1] - v[0]) / (2 dt), the last gets 0.
  Repeated rows are kept, so a 20 ms status frame in a 5 ms log gives accelerations of 0 and
  half-size steps: SysId's K_a is lower than ours for that reason (notebook 11).
- *Dynamic tests*: the rows before the largest acceleration are dropped (2022/23: largest |a|;
  2024+: largest in the direction of motion); the test then lasts the "Test Duration": given, or
  SysId's default from the first dynamic test (2022/23: to the last |a| above its noise floor plus
  1 s; 2024+: to the first speed above 90 % of the top speed). In 2022/23 the duration counts from
  the step (the least delay to the largest acceleration over the dynamic tests, as SysId holds it
  once its settings are changed); in 2024+ from the trimmed start.
- Rows whose acceleration is exactly 0 are dropped per motor; SysId's drivetrain "Combined" fit
  (2022/23) concatenates the two sides' rows before that filter, and so keeps them.
- OLS of a on [v, V, sgn v] (sgn 0 = +1), no intercept: K_s = -gamma/beta, K_v = -alpha/beta,
  K_a = 1/beta; R^2 is SysId's adjusted R^2 (2022/23 divides by the uncentred sum of squares), and
  ``rms`` its acceleration RMSE.
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np

from .. import _checks
from .data import TESTS, Fit, Recording, SysIdError, SysIdWarning
from .preparation import dead_motors, noise_floor

MAX_PERIOD = 0.5  # s: SysId's mean period ignores row periods at or above it


def _acceleration(velocity: np.ndarray, dt: np.ndarray, name: str, test: str) -> np.ndarray:
    if velocity.size < 3:
        raise SysIdError(f"{name}: the {test} test keeps {velocity.size} rows; SysId's acceleration needs 3")
    periods = dt[(dt > 0) & (dt < MAX_PERIOD)]
    if periods.size == 0:
        raise SysIdError(f"{name}: the {test} test has no row period between 0 and {MAX_PERIOD} s")
    h = float(periods.mean())
    a = np.zeros(velocity.size)
    a[0] = (velocity[1] - velocity[0]) / (2 * h)
    a[1:-1] = (velocity[2:] - velocity[:-2]) / (2 * h)
    return a


def _lerp(times: np.ndarray, values: np.ndarray, at: np.ndarray) -> np.ndarray:
    """SysId 2024's Lerp: between the first sample after each time and the one before it."""
    if times.size < 2:
        raise SysIdError("an entry has fewer than 2 samples in a test; SysId needs 2")
    following = np.clip(np.searchsorted(times, at, side="right"), 1, times.size - 1)
    before = following - 1
    span = times[following] - times[before]
    fraction = np.divide(at - times[before], span, out=np.zeros(at.size), where=span != 0)
    return values[before] + (values[following] - values[before]) * fraction


def _datasets(recording: Recording, motor: int) -> dict[str, dict[str, np.ndarray]]:
    """{test: {t, V, v, dt}} of one motor, prepared as SysId prepares them (before its filters)."""
    out = {}
    name = recording.motors[motor]
    entries = recording.entries
    if recording.source == "wpilog" and entries:
        state_t, states = entries[("state", "")]
        voltage, velocity = entries[("voltage", name)], entries[("velocity", name)]
        for test in TESTS:
            begins = [i for i, s in enumerate(states) if s == test and (i == 0 or states[i - 1] != s)]
            if not begins:
                continue
            first = begins[0]  # SysId 2024 analyses the first run of each test
            after = [i for i in range(first + 1, len(states)) if states[i] != test]
            t_begin, t_end = state_t[first], state_t[after[0]] if after else state_t[-1]
            inside = (voltage[0] >= t_begin) & (voltage[0] < t_end)
            tv, V = voltage[0][inside], voltage[1][inside]
            if tv.size < 2:
                continue
            tv_run = velocity[0][(velocity[0] >= t_begin) & (velocity[0] < t_end)]
            if tv_run.size < 2:
                continue
            v_run = velocity[1][(velocity[0] >= t_begin) & (velocity[0] < t_end)]
            v = _lerp(tv_run, v_run, tv)
            out[test] = {"t": tv[:-1], "V": V[:-1], "v": v[:-1], "dt": np.diff(tv)}
        return out
    for run in recording.runs:
        if run.test in out:
            continue  # the first run of each test, as SysId
        t, V, v = run.t, run.voltage[:, motor], run.velocity[:, motor]
        if recording.source == "json":
            V = np.copysign(V, v)  # SysId 2022/23: the voltage takes the velocity's sign
        out[run.test] = {"t": t[:-1], "V": V[:-1], "v": v[:-1], "dt": np.diff(t)}
    return out


def _ols(parts, name):
    v = np.concatenate([p["v"] for p in parts])
    V = np.concatenate([p["V"] for p in parts])
    a = np.concatenate([p["a"] for p in parts])
    X = np.column_stack([v, V, np.copysign(1.0, v)])
    if v.size < 4 or np.linalg.matrix_rank(X) < 3:
        raise SysIdError(f"{name}: SysId's fit is singular here (its columns v, V, sgn v are dependent)")
    (alpha, beta, gamma), *_ = np.linalg.lstsq(X, a, rcond=None)
    sse = float(np.sum((a - X @ np.array([alpha, beta, gamma])) ** 2))
    n = a.size
    return alpha, beta, gamma, sse, n, a


def _fit(parts, name, units, json_path) -> Fit:
    alpha, beta, gamma, sse, n, a = _ols(parts, name)
    if json_path:  # 2022/23: 1 - SSE / y'y (its centring term is an integer division, 0), adjusted for 2 regressors
        r2 = 1 - sse / float(a @ a)
        r2 = 1 - (1 - r2) * (n - 1) / (n - 3)
    else:
        r2 = 1 - sse / float(np.sum((a - a.mean()) ** 2))
        r2 = 1 - (1 - r2) * (n - 1) / (n - 4)
    ks, kv, ka = -gamma / beta, -alpha / beta, 1 / beta
    if not ka > 0 or kv < 0:
        raise SysIdError(f"{name}: SysId's gains K_s {ks:.4g}, K_v {kv:.4g}, K_a {ka:.4g} are erroneous (K_a must be "
                         "> 0, K_v >= 0, as SysId says); check the data, the layout and the units")
    return Fit(name, float(ks), float(kv), float(ka), float(r2), float(np.sqrt(sse / n)), units, int(n), "", "sysid")


def sysid_fits(recording: Recording, *, velocity_threshold: float | None = None, test_duration: float | None = None,
               prefix: str = "") -> list[Fit]:
    """SysId's fits of ``recording`` (see the module docstring): one per motor, and 'combined' for a JSON drivetrain.

    Parameters
    ----------
    recording : Recording
        The routine; its ``source`` picks the JSON (2022/23) or the WPILOG (2024+) analysis.
    velocity_threshold : float, optional
        SysId's "Velocity Threshold", log units/s; its noise floor when None.
    test_duration : float, optional
        SysId's "Test Duration", s; its default when None.
    prefix : str
        Put before each fit's name.

    Returns
    -------
    list of Fit
        Method 'sysid'; ``r2`` is SysId's adjusted R^2 and ``rms`` its acceleration RMSE (units/s^2).

    Raises
    ------
    SysIdError
        Where SysId would refuse (no data left, erroneous gains).
    """
    json_path = recording.source == "json"
    dead = dead_motors(recording)
    if dead and len(dead) < len(recording.motors):
        warnings.warn(f"{prefix}motor {', '.join(map(repr, dead))} reads no motion while driven (a dead or unplugged "
                      "encoder?); fitted the other motor only (SysId itself would refuse the file)", SysIdWarning,
                      stacklevel=3)
        keep = [i for i, motor in enumerate(recording.motors) if motor not in dead]
        recording = replace(recording, motors=tuple(recording.motors[i] for i in keep),
                            runs=[replace(run, voltage=run.voltage[:, keep], position=run.position[:, keep],
                                          velocity=run.velocity[:, keep]) for run in recording.runs])
    if velocity_threshold is not None:
        velocity_threshold = _checks.finite_scalar(velocity_threshold, "motion_threshold")
    if test_duration is not None:
        test_duration = _checks.positive_scalar(test_duration, "test_duration")
    label = f"{prefix}{{}}"
    data = [_datasets(recording, i) for i in range(len(recording.motors))]
    for motor, tests in zip(recording.motors, data):
        missing = [test for test in TESTS if test not in tests]
        if missing:
            raise SysIdError(f"{label.format(motor)}: SysId needs all four tests; the log has no "
                             f"{', '.join(missing)}")
    if velocity_threshold is None:
        velocity_threshold = min(noise_floor(d[test]["v"]) for d in data for test in TESTS[:2])
    for motor, tests in zip(recording.motors, data):
        for test in TESTS:
            d = tests[test]
            if test.startswith("quasistatic"):
                keep = (np.abs(d["V"]) > 0) & (np.abs(d["v"]) >= velocity_threshold)
                d = tests[test] = {k: x[keep] for k, x in d.items()}
                if d["t"].size == 0:
                    raise SysIdError(f"{label.format(motor)}: SysId's quasistatic trim removed all of {test} (velocity "
                                     f"threshold {velocity_threshold:.4g} {recording.units}/s)")
            d["a"] = _acceleration(d["v"], d["dt"], label.format(motor), test)
    dynamic = [(tests, test) for tests in data for test in TESTS[2:]]
    longest = max(d[test]["t"][-1] - d[test]["t"][0] for d, test in dynamic)  # SysId's maximum step time
    delays, starts = [], []
    for tests, test in dynamic:
        d = tests[test]
        if json_path:
            peak, first = int(np.argmax(np.abs(d["a"]))), 0
        else:
            push = np.sign(d["v"]) * d["a"]
            peak = int(np.argmax(push))
            moving = np.flatnonzero(np.abs(d["V"]) > 0)
            first = int(moving[0]) if moving.size else 0
        delays.append(d["t"][peak] - d["t"][first])
        starts.append(peak)
    step_delay = min(delays)
    for (tests, test), peak in zip(dynamic, starts):
        tests[test] = {k: x[peak:] for k, x in tests[test].items()}
    if test_duration is None:  # SysId's default, from the first dynamic test (the first motor's forward step)
        d = data[0]["dynamic-forward"]
        if json_path:
            floor = noise_floor(d["a"])
            loud = np.flatnonzero(np.abs(d["a"]) > floor)
            own = delays[0]
            test_duration = min(d["t"][loud[-1]] - d["t"][0] + own + 1.0, longest) if loud.size else longest
        else:
            fast = np.flatnonzero(np.abs(d["v"]) > 0.9 * np.max(np.abs(d["v"])))
            test_duration = min(d["t"][fast[0]] - d["t"][0] + delays[0], longest) if fast.size else longest
    for tests, test in dynamic:
        d = tests[test]
        elapsed = d["t"] - d["t"][0] + (step_delay if json_path else 0.0)
        over = np.flatnonzero(elapsed > test_duration)
        end = int(over[0]) if over.size else d["t"].size
        tests[test] = {k: x[:end] for k, x in d.items()}
    fits = []
    for motor, tests in zip(recording.motors, data):
        parts = [{k: x[tests[test]["a"] != 0] for k, x in tests[test].items()} for test in TESTS]
        if any(p["t"].size == 0 for p in parts):
            raise SysIdError(f"{label.format(motor)}: SysId's acceleration filter removed all the data of a test")
        fits.append(_fit(parts, label.format(motor), recording.units, json_path))
    if json_path and len(recording.motors) == 2:  # SysId's "Combined": both sides, before the acceleration filter
        fits.append(_fit([data[m][test] for test in TESTS for m in (0, 1)], label.format("combined"),
                         recording.units, json_path))
    return fits
