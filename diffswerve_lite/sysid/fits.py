"""The fits: our method (the default) per channel, and one module's constants from its two modes.

**Our method.** WPILib's SysId solves V = K_s sgn(v) + K_v v + K_a a for the acceleration,
a = alpha v + beta V + gamma sgn(v), by ordinary least squares over the four tests together, and
reads K_a = 1/beta, K_v = -alpha/beta, K_s = -gamma/beta: the acceleration is the dependent
variable because it is the noisiest one (noise in a regressor biases its coefficient towards 0).
We use the same regression on our preparation (``preparation``: fresh samples only, each run
differentiated against its own clock, the step's first row dropped), which on known truth is
the more accurate of the two (notebook 11). ``method="sysid"`` reproduces SysId's own numbers
(``wpilib_method``). R^2 is the usual mean-centred coefficient of determination of that
regression; ``rms`` is the residual in volts, V - (K_s sgn v + K_v v + K_a a).

**Undetermined fits.** A quasistatic test alone barely accelerates, so K_a is not determined: then
only K_s and K_v are fitted (V on sgn v and v) and ``ka`` is None with the reason in ``note``.
Dynamic tests alone, a constant voltage, or dependent columns are refused; so is a negative K_v
(the voltage does not drive the velocity: a wrong column layout, unit or sign). An R^2 below
``LOW_R2``, or a K_s below ``NEGATIVE_KS``, is fitted with a warning saying what it means (both
methods; for ``method="sysid"`` the R^2 is SysId's own).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks
from ..coupled import CoupledConstants
from .data import DEFAULT_MAX_VOLTAGE, METHODS, TESTS, Fit, Recording, SysIdError, SysIdWarning
from .jsonlog import read_json
from .preparation import channels, check_columns, noise_floor, prepare
from .reading import open_log
from .wpilib_method import sysid_fits
from .wpilog import read_wpilog

LOW_R2 = 0.5  # below it the model explains less than half the acceleration's variance: warn
NEGATIVE_KS = -0.02  # V: a K_s below it is not the scatter of a zero friction but a fit that is not physical: warn
MODES = ("common", "differential")  # a differential swerve module's two modes (coupled)


def fit_feedforward(runs: Iterable[tuple[str, ArrayLike, ArrayLike, ArrayLike]], *, name: str = "motor",
                    units: str = "units", motion_threshold: float | None = None,
                    max_voltage: float = DEFAULT_MAX_VOLTAGE) -> Fit:
    """Our fit of one channel over ``runs`` (see the module docstring).

    Parameters
    ----------
    runs : iterable of tuple
        (test, t, voltage, velocity) per run, one channel each, test one of ``TESTS``.
    name : str
        The fit's name.
    units : str
        The unit of position.
    motion_threshold : float, optional
        Quasistatic rows with |velocity| below it are at rest, log units/s; SysId's noise floor
        (the least over the quasistatic runs) when None.
    max_voltage : float
        Rows at or above this |voltage| are clipped and dropped, V.

    Returns
    -------
    Fit
        The fit (ka None when no dynamic test determines it).

    Raises
    ------
    SysIdError
        For data that cannot be fitted (a ValueError).

    Warns
    -----
    SysIdWarning
        For an R^2 below ``LOW_R2`` or a K_s below ``NEGATIVE_KS``.
    """
    max_voltage = _checks.positive_scalar(max_voltage, "max_voltage")
    runs = [(test, *(np.asarray(x, float).ravel() for x in arrays)) for test, *arrays in runs]
    for test, t, voltage, velocity in runs:
        if test not in TESTS:
            raise ValueError(f"test must be one of {', '.join(TESTS)}, got {test!r}")
        if not (t.size == voltage.size == velocity.size):
            raise ValueError(f"t, voltage and velocity of a {test} run must have one length, got "
                             f"{t.size}, {voltage.size}, {velocity.size}")
        if not (_checks.all_finite(t) and _checks.all_finite(voltage) and _checks.all_finite(velocity)):
            raise SysIdError(f"{name}: a {test} run holds NaN or infinite values")
        if np.any(np.diff(t) <= 0):
            raise SysIdError(f"{name}: the timestamps of a {test} run must increase")
    if motion_threshold is None:
        floors = [noise_floor(v) for test, _, _, v in runs if test.startswith("quasistatic")]
        motion_threshold = min(floors) if floors else 0.0
    else:
        motion_threshold = _checks.finite_scalar(motion_threshold, "motion_threshold")
    kept = {kind: [prepare(t, V, v, test, motion_threshold=motion_threshold, max_voltage=max_voltage)
                   for test, t, V, v in runs if test.startswith(kind)] for kind in ("quasistatic", "dynamic")}
    quasistatic, dynamic = ([np.concatenate(part) for part in zip(*kept[kind])] if kept[kind] else
                            [np.empty(0)] * 3 for kind in ("quasistatic", "dynamic"))
    if quasistatic[0].size == 0:
        why = "has no quasistatic test" if not kept["quasistatic"] else (
            f"shows no motion in its quasistatic tests (|velocity| never above {motion_threshold:.4g} {units}/s "
            f"below {max_voltage:g} V)")
        raise SysIdError(f"{name}: the log {why}; K_s and K_v need a quasistatic ramp")
    ramp = np.abs(quasistatic[1])
    if np.ptp(ramp) < 0.05 * ramp.max():
        raise SysIdError(f"{name}: the quasistatic voltage is constant ({ramp.min():.4g} to {ramp.max():.4g} V); a "
                         "quasistatic test ramps it, and K_s and K_v cannot be told apart without the ramp")
    v = np.concatenate([quasistatic[0], dynamic[0]])
    V = np.concatenate([quasistatic[1], dynamic[1]])
    a = np.concatenate([quasistatic[2], dynamic[2]])
    if dynamic[0].size == 0:  # K_a is not determined: fit V = ks sgn v + kv v on the ramp alone
        X = np.column_stack([np.sign(v), v])
        _rank_or_raise(X, name, "K_s and K_v (the ramp needs motion both ways or at several speeds)")
        (ks, kv), *_ = np.linalg.lstsq(X, V, rcond=None)
        _positive_kv(kv, name, units)
        residual = V - X @ np.array([ks, kv])
        left = "has no dynamic test" if not kept["dynamic"] else (
            f"keeps no row of its dynamic tests (at rest, or the step clipped at {max_voltage:g} V)")
        why = (f"K_a is not determined: the log {left}, and a quasistatic ramp barely accelerates; record "
               "dynamic-forward and dynamic-reverse")
        return _checked(Fit(name, float(ks), float(kv), None, _r2(V, residual), _rms(residual), units, int(v.size),
                            why))
    X = np.column_stack([v, V, np.sign(v)])
    _rank_or_raise(X, name, "K_s, K_v and K_a")
    (alpha, beta, gamma), *_ = np.linalg.lstsq(X, a, rcond=None)
    if not beta > 0:
        raise SysIdError(f"{name}: the fit gives a non-positive 1/K_a ({beta:.3g}): the voltage does not "
                         "accelerate the mechanism; check the voltage sign and the units")
    residual = a - X @ np.array([alpha, beta, gamma])
    ka = 1.0 / beta
    _positive_kv(-alpha * ka, name, units)
    return _checked(Fit(name, float(-gamma * ka), float(-alpha * ka), float(ka), _r2(a, residual),
                        _rms(residual) * float(ka), units, int(v.size)))


def _positive_kv(kv, name, units):
    if not kv > 0:
        raise SysIdError(f"{name}: the fit gives a negative K_v ({kv:.4g} V/({units}/s)): the voltage does not drive "
                         "the velocity; check the rows' layout (the mechanism type), the units and the voltage sign")


def _checked(fit: Fit, stacklevel: int = 4) -> Fit:
    """Warn on a low R^2 and on a negative K_s (either method); return ``fit``."""
    if fit.r2 < LOW_R2:
        what = "acceleration" if fit.ka is not None else "voltage"
        whose = "SysId's " if fit.method == "sysid" else ""
        warnings.warn(f"{fit.name}: {whose}R^2 is {fit.r2:.3f}: the fit explains only {100 * max(fit.r2, 0):.0f} % "
                      f"of the {what}'s variation, so the log is mostly noise or the model does not fit it (gravity, "
                      "a slipping or loaded mechanism, a wrong layout); check the data before using these gains",
                      SysIdWarning, stacklevel=stacklevel)
    if fit.ks < NEGATIVE_KS:
        warnings.warn(f"{fit.name}: K_s is negative ({fit.ks:.3g} V): friction cannot push, so the fit is not "
                      "physical (too little acceleration in the log to separate K_s, K_v and K_a, or a voltage "
                      "offset); do not use this K_s", SysIdWarning, stacklevel=stacklevel)
    return fit


def _rank_or_raise(X, name, what):
    scaled = X / np.maximum(np.sqrt(np.mean(X ** 2, axis=0)), np.finfo(float).tiny)
    singular = np.linalg.svd(scaled, compute_uv=False)
    if X.shape[0] < X.shape[1] or singular[-1] < 1e-6 * singular[0]:
        raise SysIdError(f"{name}: {what} are not determined by these data (the columns of the fit are "
                         "dependent: singular); SysId needs both quasistatic and both dynamic tests")


def _r2(y, residual) -> float:
    total = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(np.sum(residual ** 2)) / total if total > 0 else 0.0


def _rms(residual) -> float:
    return float(np.sqrt(np.mean(residual ** 2)))


def fit_recording(recording: Recording, *, motion_threshold: float | None = None,
                  max_voltage: float = DEFAULT_MAX_VOLTAGE, prefix: str = "", method: str = "ours",
                  test_duration: float | None = None) -> list[Fit]:
    """One Fit per channel of ``recording``: ours (see ``channels``), or SysId's (``sysid_fits``).

    Parameters
    ----------
    recording : Recording
        The routine.
    motion_threshold : float, optional
        Quasistatic rows with |velocity| below it are at rest, log units/s (SysId's velocity
        threshold); SysId's noise floor when None.
    max_voltage : float
        Rows at or above this |voltage| are clipped and dropped, V (our method only).
    prefix : str
        Put before each fit's name.
    method : str
        'ours' (the default, the more accurate) or 'sysid' (WPILib SysId's numbers).
    test_duration : float, optional
        SysId's "Test Duration" of the dynamic tests, s (``method="sysid"`` only); SysId's own
        default when None.

    Returns
    -------
    list of Fit
        One per channel.

    Raises
    ------
    SysIdError
        For data that cannot be fitted.
    TypeError
        If recording is not a Recording.
    ValueError
        If method is not one of ``METHODS``.

    Warns
    -----
    SysIdWarning
        For a fit (of either method) with an R^2 below ``LOW_R2`` or a K_s below ``NEGATIVE_KS``,
        and for a dead motor.
    """
    if not isinstance(recording, Recording):
        raise TypeError(f"recording must be a Recording, got {type(recording).__name__}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r:.60}")
    check_columns(recording)
    if method == "sysid":
        fits = sysid_fits(recording, velocity_threshold=motion_threshold, test_duration=test_duration, prefix=prefix)
        for fit in fits:
            _checked(fit, stacklevel=3)
        return fits
    if test_duration is not None:
        raise ValueError("test_duration is SysId's setting: it needs method='sysid'")
    return [fit_feedforward(runs, name=prefix + name, units=recording.units, motion_threshold=motion_threshold,
                            max_voltage=max_voltage) for name, runs in channels(recording).items()]


def read(path: str | os.PathLike, *, state_entry: str | None = None, entries: dict | None = None,
         units: str | None = None) -> list[Recording]:
    """The Recordings in a SysId JSON (one) or a WPILOG (one per SysIdRoutineLog name).

    Parameters
    ----------
    path : str or os.PathLike
        The file: a regular file of at most ``MAX_FILE_BYTES``.
    state_entry, entries, units : optional
        For a WPILOG: see ``read_wpilog``.

    Returns
    -------
    list of Recording
        The routines.

    Raises
    ------
    SysIdError
        For a file that cannot be read or is neither.
    """
    path, head = open_log(path)
    if head == b"WPILOG":
        return read_wpilog(path, state_entry=state_entry, entries=entries, units=units)
    if state_entry is not None or entries is not None:
        raise SysIdError(f"{path.name}: state_entry and entries are for a WPILOG, and this is not one")
    return [read_json(path)]


def fit_file(path: str | os.PathLike, *, motion_threshold: float | None = None,
             max_voltage: float = DEFAULT_MAX_VOLTAGE, method: str = "ours", test_duration: float | None = None,
             state_entry: str | None = None, entries: dict | None = None, units: str | None = None) -> list[Fit]:
    """Every fit of a SysId JSON or WPILOG file, in the team's units.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    motion_threshold : float, optional
        Quasistatic rows with |velocity| below it are at rest, log units/s; SysId's noise floor
        when None.
    max_voltage : float
        Rows at or above this |voltage| are clipped and dropped, V.
    method : str
        'ours' or 'sysid' (see ``fit_recording``).
    test_duration : float, optional
        SysId's test duration, s (``method="sysid"``).
    state_entry, entries, units : optional
        For a WPILOG: see ``read_wpilog``.

    Returns
    -------
    list of Fit
        One per channel; a log with several routines names each fit routine/channel.

    Raises
    ------
    SysIdError
        For a file that cannot be read or data that cannot be fitted.
    """
    recordings = read(path, state_entry=state_entry, entries=entries, units=units)
    several = len(recordings) > 1
    return [fit for recording in recordings for fit in fit_recording(
        recording, motion_threshold=motion_threshold, max_voltage=max_voltage, method=method,
        test_duration=test_duration, prefix=f"{recording.name}/" if several else "")]


def module_constants(fits: Iterable[Fit], turn_ratio: float) -> CoupledConstants:
    """One module's ``CoupledConstants`` from the fits of its log: its common and differential fits.

    ``fits`` is what ``fit_file`` returns for one module's log (or any fits among which exactly one
    is named 'common' and one 'differential', possibly after a routine prefix 'routine/'). Each
    mode's fit is converted to motor radians with ``Fit.per_radian`` (any angular unit), then

    - ``ka_common`` and ``ka_differential`` are the two modes' K_a, V/(motor rad/s^2);
    - ``kv`` is the plain mean of the two modes' K_v, V/(motor rad/s): the coupled model has one K_v
      for both motors in both modes (eq. 22), and each mode measures it on its own runs, with
      errors of similar size, so neither is preferred;
    - ``ks`` is the plain mean of the two modes' K_s, V (per motor, as in ``CoupledConstants``),
      for the same reason; a negative mean is refused (friction cannot push).

    Parameters
    ----------
    fits : iterable of Fit
        The fits of one module's log.
    turn_ratio : float
        Module rad per motor rad of the common mode (eq. 24); not in a SysId log.

    Returns
    -------
    CoupledConstants
        kv, ka_common, ka_differential (motor radians), ks (V) and ``turn_ratio``.

    Raises
    ------
    TypeError
        If fits holds something that is not a Fit.
    ValueError
        If a mode's fit is missing, given twice, has no K_a, or is not in an angular unit, or a
        constant is out of ``CoupledConstants``' range.
    """
    fits = list(fits) if not isinstance(fits, (str, bytes)) and isinstance(fits, Iterable) else fits
    if not isinstance(fits, list):
        raise TypeError(f"fits must be an iterable of Fit (fit_file's result), got {type(fits).__name__}")
    by_mode: dict[str, Fit] = {}
    for fit in fits:
        if not isinstance(fit, Fit):
            raise TypeError(f"fits must hold Fit objects (fit_file's result), got {type(fit).__name__}")
        mode = fit.name.rsplit("/", 1)[-1]
        if mode in MODES:
            if mode in by_mode:
                raise ValueError(f"fits must hold one {mode!r} fit, got two ({by_mode[mode].name!r} and "
                                 f"{fit.name!r}): pass the fits of one module's log")
            by_mode[mode] = fit
    missing = [mode for mode in MODES if mode not in by_mode]
    if missing:
        names = ", ".join(repr(fit.name) for fit in fits) or "none"
        raise ValueError(f"fits must hold a 'common' and a 'differential' fit, got no "
                         f"{' or '.join(map(repr, missing))} fit (names: {names}); record both modes")
    radians = {}
    for mode, fit in by_mode.items():
        if fit.ka is None:
            raise ValueError(f"fits: the {mode!r} fit has no K_a ({fit.note or 'not determined'})")
        try:
            radians[mode] = fit.per_radian()
        except ValueError as error:
            raise ValueError(f"fits: the {mode!r} fit {error}") from None
    common, differential = radians["common"], radians["differential"]
    ks = (common.ks + differential.ks) / 2
    if ks < 0:
        raise ValueError(f"fits: the modes' mean K_s is negative ({ks:.4g} V): friction cannot push; check the log")
    return CoupledConstants(kv=(common.kv + differential.kv) / 2, ka_common=common.ka,
                            ka_differential=differential.ka, turn_ratio=turn_ratio, ks=ks)

