"""K_s, K_v and K_a from a SysId log, per motor and per mode (notebook 10).

    python -m diffswerve_lite.sysid FILE [--json] [--max-voltage V] [--motion-threshold X]

reads the JSON that WPILib's SysId wrote up to 2023 or a WPILOG written by WPILib's
``SysIdRoutine`` and fits, for each motor and for the mode the voltages excite,

    V = K_s sgn(v) + K_v v + K_a a                                     (eq. 6 plus K_s)

**The fit: SysId's "simple motor" OLS.** WPILib's SysId (2024 and later,
sysid/analysis/FeedforwardAnalysis.cpp) solves the same equation for the acceleration,
a = alpha v + beta V + gamma sgn(v), by ordinary least squares over the four tests together
(quasistatic and dynamic, forward and reverse), and reads K_a = 1/beta, K_v = -alpha/beta,
K_s = -gamma/beta. The acceleration is the dependent variable because it is the noisiest
one: it comes from differentiating a measured velocity, and least squares assumes the
regressors are exact (noise in a regressor biases its coefficient towards 0). We do the
same, so our numbers are the ones a team gets from SysId. R^2 is the usual
coefficient of determination of that regression (mean-centred); ``rms`` is the residual
expressed in volts, V - (K_s sgn v + K_v v + K_a a), which is K_a times the acceleration
residual. Units are the log's: SysIdRoutine logs rotations and rotations per second, so
K_v is in V/(rot/s); ``Fit.per_radian()`` converts to the project's V/(rad/s).

**Preprocessing**, each run (one pass of one test) on its own, in this order:

1. *Stale rows.* A CAN status frame updates the velocity more slowly than the log (20 ms
   frames in a 5 ms log repeat each value four times); differentiating repeated values gives
   0 then a spike. Only rows where the measured velocity changed are kept.
2. *Uneven clock.* The acceleration is the derivative of velocity against the rows' own
   timestamps (``np.gradient(v, t)``: the second-order central difference on an uneven
   grid; SysId uses a 3-point central difference with the mean period, which is wrong by the
   clock's jitter over the period). The first and last row of a run, where only a one-sided
   difference exists, are dropped. This assumes a row's timestamp is when its value was
   measured; a constant latency does no harm, but a latency that jitters makes the divisor
   noisy and biases the acceleration up (1/x is convex), so K_a comes out low.
3. *Clipped voltages.* A row whose logged voltage reaches ``max_voltage`` (12 V: the motor
   controller's limit) is dropped: the motor got less than the log says.
4. *Rest before motion* (quasistatic tests): rows at 0 V or with |v| below the motion
   threshold are dropped, as SysId does; the threshold defaults to SysId's noise floor, the
   RMS deviation of the quasistatic velocity from its 9-sample moving average.
5. *The dynamic test's step* (dynamic tests): every row before the largest acceleration
   (in the direction of motion) is dropped, as SysId trims it: before it the motor is at rest,
   or the measurement still lags the step. We drop that row too (SysId keeps it): its
   central difference reaches back to a sample before the step and underestimates the
   acceleration there by 10 % or more, the one sample that most biases K_a.
6. Rows whose acceleration is exactly 0 are dropped (SysId's AccelFilter).

**Undetermined fits.** A quasistatic test alone barely accelerates: its voltage is
K_s sgn v + K_v v to within noise, so K_a is not determined. Then only K_s and K_v are fitted
(V on sgn v and v) and ``ka`` is None with the reason in ``note``. Dynamic tests alone are
refused: one step voltage per direction makes V a multiple of sgn(v), so K_s and K_a cannot
be told apart.

**Per mode.** A two-motor log (SysId's drivetrain JSON, or a SysIdRoutine with two motors)
gives one fit per motor and, when every moving sample has both voltages of the same sign, a
``common`` fit on s = (v_1 + v_2)/2, V_c = (V_1 + V_2)/2; when opposite, a ``differential`` fit
on d = (v_1 - v_2)/2, V_d = (V_1 - V_2)/2 (see ``coupled``). For a differential swerve module
those are the steering and the driving mode, each with its own K_a.

Reading WPILOG needs robotpy-wpiutil (``pip install "diffswerve-lite[sysid]"``, glibc >= 2.35).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from . import _checks

if TYPE_CHECKING:  # for the annotations only: coupled is imported where a synthetic log is made
    from .coupled import CoupledConstants

TESTS = ("quasistatic-forward", "quasistatic-reverse", "dynamic-forward", "dynamic-reverse")
JSON_TESTS = {"slow-forward": "quasistatic-forward", "slow-backward": "quasistatic-reverse",
              "fast-forward": "dynamic-forward", "fast-backward": "dynamic-reverse"}
JSON_MECHANISMS = {"Simple": 1, "Drivetrain": 2}  # mechanism -> motors; the rows' layout below
UNSUPPORTED = {"Arm": "an arm needs a gravity term K_g cos(angle)",
               "Elevator": "an elevator needs a constant gravity term K_g",
               "Drivetrain (Angular)": "the angular drivetrain test measures the track width, not one mode"}
STATE_PREFIX = "sysid-test-state-"  # SysIdRoutineLog.recordState's entry: sysid-test-state-<logName>
QUANTITIES = ("voltage", "position", "velocity")  # SysIdRoutineLog: <quantity>-<motor>-<logName>
NOISE_WINDOW = 9  # SysId's kNoiseMeanWindow: the moving average behind its noise floor
DEFAULT_MAX_VOLTAGE = 12.0  # V
MODE_AGREEMENT = 0.95  # share of moving samples whose voltage signs must agree (or oppose) for a mode fit


class SysIdError(ValueError):
    """Data that cannot be fitted: the message is one line, for the command line."""


@dataclass(frozen=True)
class Run:
    """One pass of one test, in the log's units.

    Parameters
    ----------
    test : str
        One of ``TESTS``.
    t : numpy.ndarray
        The rows' times, s, shape (n,).
    voltage : numpy.ndarray
        The logged voltages, V, shape (n, motors).
    position : numpy.ndarray
        The positions, log units, shape (n, motors).
    velocity : numpy.ndarray
        The velocities, log units per s, shape (n, motors).
    """

    test: str
    t: np.ndarray
    voltage: np.ndarray
    position: np.ndarray
    velocity: np.ndarray


@dataclass(frozen=True)
class Recording:
    """One SysId routine: its motors, the units of position, and its runs.

    Parameters
    ----------
    name : str
        The routine's name ("" for a JSON file).
    motors : tuple of str
        The motors' names, one per column of a run.
    units : str
        The unit of position (e.g. "rotations"); velocity is per s.
    runs : list of Run
        The passes of the tests.
    """

    name: str
    motors: tuple
    units: str
    runs: list = field(default_factory=list)


@dataclass(frozen=True)
class Fit:
    """One fit of V = ks sgn(v) + kv v + ka a.

    Parameters
    ----------
    name : str
        The channel: a motor or a mode.
    ks : float
        Static friction, V.
    kv : float
        V per (unit/s).
    ka : float or None
        V per (unit/s^2); None when the log cannot determine it (``note`` says why).
    r2 : float
        R^2 of SysId's acceleration regression (of V on sgn v and v when ka is None).
    rms : float
        The voltage residual's RMS, V.
    units : str
        The unit of position (velocity is per s).
    samples : int
        The rows fitted.
    note : str
        Why ka is None, else "".
    """

    name: str
    ks: float
    kv: float
    ka: float | None
    r2: float
    rms: float
    units: str
    samples: int
    note: str = ""

    def as_dict(self) -> dict[str, object]:
        """The fit as a dict for JSON (``note`` only when there is one).

        Returns
        -------
        dict
            name, ks, kv, ka, r2, rms, units, samples (and note).
        """
        out = {"name": self.name, "ks": self.ks, "kv": self.kv, "ka": self.ka, "r2": self.r2, "rms": self.rms,
               "units": self.units, "samples": self.samples}
        if self.note:
            out["note"] = self.note
        return out

    def per_radian(self) -> Fit:
        """The same fit with position in radians (kv in V/(rad/s), ka in V/(rad/s^2)).

        Returns
        -------
        Fit
            The converted fit, units "radians".

        Raises
        ------
        ValueError
            If the units are not rotations, radians or degrees.
        """
        per_unit = {"rotations": 2 * math.pi, "rotation": 2 * math.pi, "radians": 1.0, "radian": 1.0,
                    "degrees": math.pi / 180, "degree": math.pi / 180}.get(self.units.strip().lower())
        if per_unit is None:
            raise ValueError(f"units must be rotations, radians or degrees to convert to radians, got {self.units!r}")
        return replace(self, kv=self.kv / per_unit, ka=None if self.ka is None else self.ka / per_unit,
                       units="radians")


# The fit ------------------------------------------------------------------------------------

def noise_floor(velocity: ArrayLike, window: int = NOISE_WINDOW) -> float:
    """SysId's GetNoiseFloor: RMS of v[i - window // 2] minus the moving average ending at i.

    Parameters
    ----------
    velocity : array_like
        One channel's velocities, log units per s.
    window : int
        The moving average's samples.

    Returns
    -------
    float
        The noise floor, log units per s (0 for a run no longer than the window).
    """
    v = np.asarray(velocity, float)
    if v.size <= window:
        return 0.0
    mean = np.convolve(v, np.ones(window) / window, mode="valid")  # mean[j] ends at sample j + window - 1
    step = window // 2
    return float(np.sqrt(np.mean((v[window - 1 - step:v.size - step] - mean) ** 2)))


def prepare(t: ArrayLike, voltage: ArrayLike, velocity: ArrayLike, test: str, *, motion_threshold: float = 0.0,
            max_voltage: float = DEFAULT_MAX_VOLTAGE) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steps 1-6 of the module docstring for one run of one channel.

    Parameters
    ----------
    t : array_like
        The rows' times, s.
    voltage : array_like
        The logged voltages, V.
    velocity : array_like
        The velocities, log units per s.
    test : str
        One of ``TESTS``.
    motion_threshold : float
        Quasistatic rows with |velocity| below it are at rest, log units/s.
    max_voltage : float
        Rows at or above this |voltage| are clipped and dropped, V.

    Returns
    -------
    v, V, a : numpy.ndarray
        Velocity, voltage and acceleration of the rows kept (empty for a run too short).
    """
    t, voltage, velocity = (np.asarray(x, float) for x in (t, voltage, velocity))
    fresh = np.ones(t.size, bool)
    fresh[1:] = velocity[1:] != velocity[:-1]  # 1. stale rows: the measurement did not change
    t, voltage, velocity = t[fresh], voltage[fresh], velocity[fresh]
    if t.size < 3 or np.any(np.diff(t) <= 0):
        return np.empty(0), np.empty(0), np.empty(0)
    acceleration = np.gradient(velocity, t)  # 2. against the rows' own (uneven) clock
    keep = np.ones(t.size, bool)
    keep[[0, -1]] = False
    keep &= np.abs(voltage) < max_voltage  # 3. clipped
    if test.startswith("quasistatic"):  # 4. rest before motion
        keep &= (np.abs(voltage) > 0) & (np.abs(velocity) >= motion_threshold)
    else:  # 5. the dynamic test's step: from the largest acceleration on
        push = np.where(keep, np.sign(velocity) * acceleration, -np.inf)
        keep[:int(np.argmax(push)) + 1] = False
    keep &= acceleration != 0.0  # 6. SysId's AccelFilter
    return velocity[keep], voltage[keep], acceleration[keep]


def fit_feedforward(runs: Iterable[tuple[str, ArrayLike, ArrayLike, ArrayLike]], *, name: str = "motor",
                    units: str = "units", motion_threshold: float | None = None,
                    max_voltage: float = DEFAULT_MAX_VOLTAGE) -> Fit:
    """SysId's simple-motor OLS over ``runs`` (see the module docstring).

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
        of each channel when None.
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
    v = np.concatenate([quasistatic[0], dynamic[0]])
    V = np.concatenate([quasistatic[1], dynamic[1]])
    a = np.concatenate([quasistatic[2], dynamic[2]])
    if dynamic[0].size == 0:  # K_a is not determined: fit V = ks sgn v + kv v on the ramp alone
        X = np.column_stack([np.sign(v), v])
        _rank_or_raise(X, name, "K_s and K_v (the ramp needs motion both ways or at several speeds)")
        (ks, kv), *_ = np.linalg.lstsq(X, V, rcond=None)
        residual = V - X @ np.array([ks, kv])
        left = "has no dynamic test" if not kept["dynamic"] else (
            f"keeps no row of its dynamic tests (at rest, or the step clipped at {max_voltage:g} V)")
        why = (f"K_a is not determined: the log {left}, and a quasistatic ramp barely accelerates; record "
               "dynamic-forward and dynamic-reverse")
        return Fit(name, float(ks), float(kv), None, _r2(V, residual), _rms(residual), units, int(v.size), why)
    X = np.column_stack([v, V, np.sign(v)])
    _rank_or_raise(X, name, "K_s, K_v and K_a")
    (alpha, beta, gamma), *_ = np.linalg.lstsq(X, a, rcond=None)
    if not beta > 0:
        raise SysIdError(f"{name}: the fit gives a non-positive 1/K_a ({beta:.3g}): the voltage does not "
                         "accelerate the mechanism; check the voltage sign and the units")
    residual = a - X @ np.array([alpha, beta, gamma])
    ka = 1.0 / beta
    return Fit(name, float(-gamma * ka), float(-alpha * ka), float(ka), _r2(a, residual), _rms(residual) * float(ka),
               units, int(v.size))


def _rank_or_raise(X, name, what):
    scaled = X / np.maximum(np.sqrt(np.mean(X ** 2, axis=0)), np.finfo(float).tiny)
    singular = np.linalg.svd(scaled, compute_uv=False)
    if X.shape[0] < X.shape[1] or singular[-1] < 1e-6 * singular[0]:
        raise SysIdError(f"{name}: {what} are not determined by these data (the columns of the fit are "
                         "dependent); SysId needs both quasistatic and both dynamic tests")


def _r2(y, residual) -> float:
    total = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(np.sum(residual ** 2)) / total if total > 0 else 0.0


def _rms(residual) -> float:
    return float(np.sqrt(np.mean(residual ** 2)))


# Channels: per motor and per mode -------------------------------------------------------------

def excited_mode(recording: Recording) -> str | None:
    """The mode a two-motor recording excites, from the signs of its voltages.

    Parameters
    ----------
    recording : Recording
        The routine.

    Returns
    -------
    str or None
        'common' when both motors get voltages of the same sign (in ``MODE_AGREEMENT`` of the
        moving samples), 'differential' when opposite, None for one motor or a mixture.
    """
    if len(recording.motors) != 2:
        return None
    products = np.concatenate([run.voltage[:, 0] * run.voltage[:, 1] for run in recording.runs]) \
        if recording.runs else np.empty(0)
    products = products[products != 0]
    if products.size == 0:
        return None
    same = float(np.mean(products > 0))
    return "common" if same >= MODE_AGREEMENT else "differential" if same <= 1 - MODE_AGREEMENT else None


def channels(recording: Recording) -> dict[str, list[tuple]]:
    """The channels a recording is fitted on: each motor, then the excited mode.

    Parameters
    ----------
    recording : Recording
        The routine.

    Returns
    -------
    dict of str to list
        {channel name: [(test, t, voltage, velocity), ...]}, ``fit_feedforward``'s runs.
    """
    out = {motor: [(run.test, run.t, run.voltage[:, i], run.velocity[:, i]) for run in recording.runs]
           for i, motor in enumerate(recording.motors)}
    mode = excited_mode(recording)
    if mode is not None:
        sign = 1.0 if mode == "common" else -1.0
        out[mode] = [(run.test, run.t, (run.voltage[:, 0] + sign * run.voltage[:, 1]) / 2,
                      (run.velocity[:, 0] + sign * run.velocity[:, 1]) / 2) for run in recording.runs]
    return out


def fit_recording(recording: Recording, *, motion_threshold: float | None = None,
                  max_voltage: float = DEFAULT_MAX_VOLTAGE, prefix: str = "") -> list[Fit]:
    """One Fit per channel of ``recording`` (see ``channels``).

    Parameters
    ----------
    recording : Recording
        The routine.
    motion_threshold : float, optional
        Quasistatic rows with |velocity| below it are at rest, log units/s; SysId's noise floor
        of each channel when None.
    max_voltage : float
        Rows at or above this |voltage| are clipped and dropped, V.
    prefix : str
        Put before each fit's name.

    Returns
    -------
    list of Fit
        One per channel.

    Raises
    ------
    SysIdError
        For data that cannot be fitted.
    """
    return [fit_feedforward(runs, name=prefix + name, units=recording.units, motion_threshold=motion_threshold,
                            max_voltage=max_voltage) for name, runs in channels(recording).items()]


def fit_file(path: str | os.PathLike, *, motion_threshold: float | None = None,
             max_voltage: float = DEFAULT_MAX_VOLTAGE) -> list[Fit]:
    """Every fit of a SysId JSON or WPILOG file.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    motion_threshold : float, optional
        Quasistatic rows with |velocity| below it are at rest, log units/s; SysId's noise floor
        of each channel when None.
    max_voltage : float
        Rows at or above this |voltage| are clipped and dropped, V.

    Returns
    -------
    list of Fit
        One per channel; a log with several routines names each fit routine/channel.

    Raises
    ------
    SysIdError
        For a file that cannot be read or data that cannot be fitted.
    """
    recordings = read(path)
    several = len(recordings) > 1
    return [fit for recording in recordings for fit in fit_recording(
        recording, motion_threshold=motion_threshold, max_voltage=max_voltage,
        prefix=f"{recording.name}/" if several else "")]


MODES = ("common", "differential")  # a differential swerve module's two modes (coupled)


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
    from .coupled import CoupledConstants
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


# Reading ---------------------------------------------------------------------------------------

def read(path: str | os.PathLike) -> list[Recording]:
    """The Recordings in a SysId JSON (one) or a WPILOG (one per SysIdRoutineLog name).

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    list of Recording
        The routines.

    Raises
    ------
    SysIdError
        For a file that cannot be read or is neither.
    """
    path = pathlib.Path(path)
    try:
        with open(path, "rb") as f:
            head = f.read(6)
    except OSError as error:
        raise SysIdError(f"cannot read {path}: {error.strerror or error}") from None
    if head == b"WPILOG":
        return read_wpilog(path)
    return [read_json(path)]


def read_json(path: str | os.PathLike) -> Recording:
    """SysId's JSON (2023 and before): {"test": mechanism, "units": ..., "slow-forward": rows, ...}.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    Recording
        Its routine ('Simple': one motor; 'Drivetrain': left and right).

    Raises
    ------
    SysIdError
        For a file that cannot be read, or a mechanism or layout this fit does not handle.
    """
    path = pathlib.Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise SysIdError(f"{path.name} is not SysId data: neither a WPILOG nor JSON ({error})") from None
    if not isinstance(data, dict) or "test" not in data or not any(key in data for key in JSON_TESTS):
        raise SysIdError(f"{path.name} is not SysId data: a SysId JSON has the keys 'test' and "
                         f"{', '.join(repr(k) for k in JSON_TESTS)}")
    mechanism = data["test"]
    if not isinstance(mechanism, str):
        raise SysIdError(f"{path.name} is not SysId data: 'test' must name the mechanism, got {mechanism!r}")
    if mechanism in UNSUPPORTED:
        raise SysIdError(f"{path.name}: mechanism type {mechanism!r} is not supported ({UNSUPPORTED[mechanism]}); "
                         "use WPILib's SysId for it")
    if mechanism not in JSON_MECHANISMS:
        raise SysIdError(f"{path.name}: mechanism type {mechanism!r} is not supported (expected "
                         f"{' or '.join(repr(m) for m in JSON_MECHANISMS)})")
    motors = JSON_MECHANISMS[mechanism]
    width = 4 if motors == 1 else 9
    runs = []
    for key, test in JSON_TESTS.items():
        if key not in data:
            continue
        try:
            rows = np.asarray(data[key], dtype=float)
        except (TypeError, ValueError):
            raise SysIdError(f"{path.name} is not SysId data: '{key}' is not a table of numbers") from None
        if rows.size == 0:
            continue
        if rows.ndim != 2 or rows.shape[1] < width:
            raise SysIdError(f"{path.name} is not SysId data: '{key}' rows must have {width} numbers for "
                             f"{mechanism!r}, got shape {rows.shape}")
        if motors == 1:  # [t, V, position, velocity]
            runs.append(Run(test, rows[:, 0], rows[:, 1:2], rows[:, 2:3], rows[:, 3:4]))
        else:  # [t, V_left, V_right, pos_left, pos_right, vel_left, vel_right, angle, rate]
            runs.append(Run(test, rows[:, 0], rows[:, 1:3], rows[:, 3:5], rows[:, 5:7]))
    units = str(data.get("units", "units"))
    return Recording("", ("motor",) if motors == 1 else ("left", "right"), units, runs)


def write_json(recording: Recording, path: str | os.PathLike) -> None:
    """Write ``recording`` as SysId's 2023 JSON ('Simple' for one motor, 'Drivetrain' for two).

    The drivetrain's angle and rate are 0. Each test may have one run only, as in SysId's file.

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
            "unitsPerRotation": 1.0}
    for run in recording.runs:
        key = keys[run.test]
        if key in data:
            raise ValueError(f"recording has two {run.test} runs; SysId's JSON holds one per test")
        if len(recording.motors) == 1:
            rows = np.column_stack([run.t, run.voltage[:, 0], run.position[:, 0], run.velocity[:, 0]])
        else:
            rows = np.column_stack([run.t, run.voltage, run.position, run.velocity, np.zeros((run.t.size, 2))])
        data[key] = rows.tolist()
    pathlib.Path(path).write_text(json.dumps(data), encoding="utf-8")


def read_wpilog(path: str | os.PathLike) -> list[Recording]:
    """Every SysIdRoutineLog routine in a WPILOG (needs robotpy-wpiutil).

    A routine is the state entry sysid-test-state-<name> and the entries voltage-<motor>-<name>,
    position-<motor>-<name>, velocity-<motor>-<name>. Each run is one stretch of one state; its
    clock is the first motor's velocity entry, and the other entries are taken at the sample
    nearest in time (SysIdRoutine logs them in the same loop).

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    list of Recording
        One per routine.

    Raises
    ------
    SysIdError
        Without wpiutil, for a file that cannot be read, or one with no routine.
    """
    try:
        from wpiutil.log import DataLogReader
    except ImportError:
        raise SysIdError("reading WPILOG needs robotpy-wpiutil: pip install \"diffswerve-lite[sysid]\" "
                         "(its wheels need glibc 2.35 or newer)") from None
    path = pathlib.Path(path)
    try:
        reader = DataLogReader(str(path))
    except (OSError, RuntimeError, ValueError) as error:
        raise SysIdError(f"cannot read {path.name} as WPILOG: {error}") from None
    if not reader.isValid():
        raise SysIdError(f"{path.name} is not SysId data: not a valid WPILOG")
    entries, values = {}, {}
    for record in reader:  # hand-written loop: wpiutil reads records, it does not tabulate them
        if record.isStart():
            start = record.getStartData()
            entries[start.entry] = (start.name, start.type, start.metadata)
            values.setdefault(start.name, ([], []))
        elif not record.isControl() and record.getEntry() in entries:
            name, kind, _ = entries[record.getEntry()]
            if kind == "double":
                value = record.getDouble()
            elif kind == "string" and name.startswith(STATE_PREFIX):
                value = record.getString()
            else:
                continue
            times, data = values[name]
            times.append(record.getTimestamp() * 1e-6)
            data.append(value)
    metadata = {name: meta for name, _, meta in entries.values()}
    routines = sorted(name[len(STATE_PREFIX):] for name in values if name.startswith(STATE_PREFIX))
    if not routines:
        raise SysIdError(f"{path.name} is not SysId data: no '{STATE_PREFIX}<name>' entry (SysIdRoutineLog's "
                         "test state)")
    recordings = [_routine(path.name, routine, values, metadata) for routine in routines]
    return recordings


def _routine(file_name, routine, values, metadata) -> Recording:
    suffix = f"-{routine}"
    motors = [name[len("velocity-"):-len(suffix)] for name in values  # in the order the log started them
              if name.startswith("velocity-") and name.endswith(suffix) and len(name) > len("velocity-") + len(suffix)]
    for motor in motors:
        for quantity in QUANTITIES:
            if not values.get(f"{quantity}-{motor}{suffix}", ([], []))[0]:
                raise SysIdError(f"{file_name}: routine {routine!r} has no {quantity}-{motor}{suffix} data")
    if not motors:
        raise SysIdError(f"{file_name}: routine {routine!r} logs no motor (no velocity-<motor>{suffix} entry)")
    series = {name: (np.asarray(t), np.asarray(v, float)) for name, (t, v) in values.items()
              if name.endswith(suffix) and not name.startswith(STATE_PREFIX)}
    for name in series:
        order = np.argsort(series[name][0], kind="stable")  # records need not be in time order
        series[name] = (series[name][0][order], series[name][1][order])
    state_t, states = values[STATE_PREFIX + routine]
    state_t = np.asarray(state_t)
    order = np.argsort(state_t, kind="stable")
    state_t, states = state_t[order], [states[i] for i in order]
    clock_t = series[f"velocity-{motors[0]}{suffix}"][0]
    runs = []
    change = [0] + [i for i in range(1, len(states)) if states[i] != states[i - 1]] + [len(states)]
    for begin, end in zip(change[:-1], change[1:]):
        test = states[begin]
        if test not in TESTS:
            continue
        t_end = state_t[end] if end < len(states) else np.inf
        inside = (clock_t >= state_t[begin]) & (clock_t < t_end)
        t = clock_t[inside]
        if t.size == 0:
            continue
        table = {q: np.column_stack([_nearest(*series[f"{q}-{m}{suffix}"], t) for m in motors]) for q in QUANTITIES}
        runs.append(Run(test, t, table["voltage"], table["position"], table["velocity"]))
    unit = metadata.get(f"position-{motors[0]}{suffix}", "") or "units"
    units = {"Rotation": "rotations", "Radian": "radians", "Degree": "degrees", "Meter": "meters",
             "tr": "rotations", "rad": "radians", "deg": "degrees", "m": "meters"}.get(unit, unit)
    return Recording(routine, tuple(motors), units, runs)


def _nearest(times, data, at):
    """data at the sample nearest each time in ``at``."""
    i = np.clip(np.searchsorted(times, at), 1, max(times.size - 1, 1))
    earlier = np.clip(i - 1, 0, times.size - 1)
    i = np.clip(i, 0, times.size - 1)
    pick = np.where(np.abs(times[earlier] - at) <= np.abs(times[i] - at), earlier, i)
    return data[pick]


# Data where the truth is known -------------------------------------------------------------------

def synthetic_recordings(constants: CoupledConstants, modes: str | Sequence[str] = ("common", "differential"), *,
                         seed: int = 0, repeats: int = 1, ramp_rate: float = 0.25, quasistatic_seconds: float = 10.0,
                         step_voltage: float = 6.0, dynamic_seconds: float = 2.0, rest_seconds: float = 0.5,
                         log_period: float = 0.005, clock_jitter: float = 0.001, velocity_period: float = 0.02,
                         encoder_counts: int = 2048, velocity_noise: float = 0.02,
                         max_voltage: float = DEFAULT_MAX_VOLTAGE, name: str = "diffswerve") -> list[Recording]:
    """One Recording per mode in ``modes``: the four SysId tests on a known module, logged as SysId would.

    The tests run ``repeats`` times on ``ds.FrictionPlant(constants)`` (all runs stepped
    together, one column each), logged as SysIdRoutine logs them (routine '<name>-<mode>',
    motors 'top' and 'bottom', rotations and rotations/s).

    - common mode: both motors get the same voltage; differential: opposite voltages;
    - quasistatic: ``ramp_rate`` V/s for ``quasistatic_seconds``; dynamic: a ``step_voltage`` step
      for ``dynamic_seconds``; each after ``rest_seconds`` at 0 V; forward and reverse;
    - the log's clock: ``log_period`` with jitter up to +-``clock_jitter`` (in 0.5 ms steps); the
      voltage is set at each log row and held (a zero-order hold, stepped exactly);
    - the measurement: a CAN status frame every ``velocity_period`` on its own clock; the log row
      that first sees a frame holds the state at that row's time (the log stamps a value when it
      is measured: no CAN latency), and the rows after it repeat it until the next frame;
      velocity with Gaussian noise ``velocity_noise`` rot/s
      while moving (at rest the encoder does not tick: exactly 0), position quantized to
      1/``encoder_counts`` rotation;
    - the logged voltage is the commanded one; the motors get it clipped to +-``max_voltage``.

    Parameters
    ----------
    constants : CoupledConstants
        The true module.
    modes : str or sequence of str
        'common', 'differential' or both.
    seed : int
        The random generator's seed (clock jitter, frame phases, noise).
    repeats : int
        Runs of each test, 1 to 1000.
    ramp_rate : float
        The quasistatic ramp, V/s.
    quasistatic_seconds : float
        Each quasistatic test's length, s.
    step_voltage : float
        The dynamic test's step, V.
    dynamic_seconds : float
        Each dynamic test's length, s.
    rest_seconds : float
        Rest at 0 V before each test, s.
    log_period : float
        The log's period, s.
    clock_jitter : float
        The log clock's jitter, s, in [0, log_period).
    velocity_period : float
        The CAN status frame's period, s.
    encoder_counts : int
        Counts per rotation.
    velocity_noise : float
        The velocity's noise while moving, rot/s (standard deviation).
    max_voltage : float
        The motors' voltage clip, V.
    name : str
        The routines' name prefix.

    Returns
    -------
    list of Recording
        One per mode.

    Raises
    ------
    TypeError
        If constants is not a CoupledConstants.
    ValueError
        If a mode or an option is out of range.
    """
    from .coupled import CoupledConstants, FrictionPlant
    if not isinstance(constants, CoupledConstants):
        raise TypeError(f"constants must be a CoupledConstants, got {type(constants).__name__}")
    modes = (modes,) if isinstance(modes, str) else tuple(modes)
    if not modes or any(mode not in ("common", "differential") for mode in modes):
        raise ValueError(f"mode must be 'common' or 'differential', got {modes!r}")
    repeats = _checks.count(repeats, "repeats", 1, "a positive integer", 1000)
    encoder_counts = _checks.count(encoder_counts, "encoder_counts", 1, "a positive integer")
    log_period = _checks.positive_scalar(log_period, "log_period")
    clock_jitter = _checks.finite_scalar(clock_jitter, "clock_jitter")
    if not 0 <= clock_jitter < log_period:
        raise ValueError(f"clock_jitter must be in [0, log_period), got {clock_jitter}")
    for value, label in ((ramp_rate, "ramp_rate"), (quasistatic_seconds, "quasistatic_seconds"),
                         (step_voltage, "step_voltage"), (dynamic_seconds, "dynamic_seconds"),
                         (velocity_period, "velocity_period")):
        _checks.positive_scalar(value, label)
    _checks.finite_scalar(rest_seconds, "rest_seconds")
    _checks.finite_scalar(velocity_noise, "velocity_noise")
    rng = np.random.default_rng(seed)
    columns = [(test, r) for _ in modes for r in range(repeats) for test in TESTS]
    durations = np.array([rest_seconds + (quasistatic_seconds if test.startswith("quasistatic") else dynamic_seconds)
                          for test, _ in columns])
    jitter_steps = np.arange(-clock_jitter, clock_jitter + 1e-12, 0.0005) if clock_jitter else np.zeros(1)
    steps = int(math.ceil(durations.max() / (log_period - clock_jitter))) + 1
    dts = log_period + rng.choice(jitter_steps, size=steps - 1)
    t = np.concatenate([[0.0], np.cumsum(dts)])
    plant = FrictionPlant(constants, max_voltage=max_voltage)
    sampled = {dt: plant.sampled(dt) for dt in np.unique(dts)}
    direction = np.array([1.0 if test.endswith("forward") else -1.0 for test, _ in columns])
    quasistatic = np.array([test.startswith("quasistatic") for test, _ in columns])
    moving = np.maximum(t[:, None] - rest_seconds, 0.0)
    commanded = direction * np.where(quasistatic, ramp_rate * moving, np.where(moving > 0, step_voltage, 0.0))
    commanded = np.where(t[:, None] >= rest_seconds, commanded, 0.0)  # (steps, columns), top motor
    other = np.repeat([1.0 if mode == "common" else -1.0 for mode in modes], repeats * len(TESTS))  # V_bottom/V_top
    x = np.zeros((3, len(columns)))
    speeds = np.zeros((steps, 2, len(columns)))  # motor rad/s
    for k in range(steps - 1):
        speeds[k] = x[:2]
        u = np.clip(np.stack([commanded[k], other * commanded[k]]), -max_voltage, max_voltage)
        x = sampled[dts[k]].step(x, u)
    speeds[-1] = x[:2]
    positions = np.concatenate([np.zeros((1, 2, len(columns))),
                                np.cumsum((speeds[1:] + speeds[:-1]) / 2 * dts[:, None, None], axis=0)])
    velocity = np.zeros((steps, 2, len(columns)))
    position = np.zeros((steps, 2, len(columns)))
    for j in range(len(columns)):  # each run has its own frame phase, as a real CAN bus would
        frames = np.arange(rng.uniform(0, velocity_period), t[-1] + velocity_period, velocity_period)
        row_of_frame = np.minimum(np.searchsorted(t, frames), steps - 1)  # the row that first sees the frame
        frame_of_row = np.searchsorted(frames, t, side="right") - 1  # the last frame a row has seen
        true_velocity = speeds[row_of_frame, :, j] / (2 * math.pi)
        noise = rng.normal(0.0, velocity_noise, true_velocity.shape) if velocity_noise else 0.0
        frame_velocity = true_velocity + np.where(true_velocity != 0.0, noise, 0.0)  # at rest no encoder tick
        frame_position = np.round(positions[row_of_frame, :, j] / (2 * math.pi) * encoder_counts) / encoder_counts
        seen = frame_of_row >= 0
        velocity[seen, :, j] = frame_velocity[frame_of_row[seen]]
        position[seen, :, j] = frame_position[frame_of_row[seen]]
    recordings = []
    per_mode = repeats * len(TESTS)
    for m, mode in enumerate(modes):
        runs, offset = [], 0.0
        for j in range(m * per_mode, (m + 1) * per_mode):
            n = int(np.searchsorted(t, durations[j], side="right"))
            volts = np.column_stack([commanded[:n, j], other[j] * commanded[:n, j]])
            runs.append(Run(columns[j][0], t[:n] + offset, volts, position[:n, :, j], velocity[:n, :, j]))
            offset += t[n - 1] + 1.0  # the next test starts a second later, as a team would run them
        recordings.append(Recording(f"{name}-{mode}", ("top", "bottom"), "rotations", runs))
    return recordings


def synthetic_recording(constants: CoupledConstants, mode: str = "common", **options: float | int | str) -> Recording:
    """``synthetic_recordings`` for one mode.

    Parameters
    ----------
    constants : CoupledConstants
        The true module.
    mode : str
        'common' or 'differential'.
    **options : float, int or str
        ``synthetic_recordings``' keywords.

    Returns
    -------
    Recording
        The routine '<name>-<mode>'.
    """
    (recording,) = synthetic_recordings(constants, (mode,), **options)
    return recording


# Modules for exercises: their logs come from example_recording, their constants stay here, so a
# notebook can ask for a fit without printing the answer beside it.
EXAMPLE_TEAMS = {"another team": dict(kv=0.0195, ka_common=0.0006, ka_differential=0.0024, ks=0.15)}  # SI, V


def example_recording(team: str = "another team", mode: str = "common", *, seed: int = 2,
                      **options: float | int | str) -> Recording:
    """``synthetic_recording`` of one of ``EXAMPLE_TEAMS``' modules (for exercises).

    Parameters
    ----------
    team : str
        A key of ``EXAMPLE_TEAMS``.
    mode : str
        'common' or 'differential'.
    seed : int
        The random generator's seed.
    **options : float, int or str
        ``synthetic_recordings``' keywords.

    Returns
    -------
    Recording
        The routine.

    Raises
    ------
    ValueError
        If team is not one of ``EXAMPLE_TEAMS``.
    """
    if not isinstance(team, str) or team not in EXAMPLE_TEAMS:
        raise ValueError(f"team must be one of {sorted(EXAMPLE_TEAMS)}, got {team!r}")
    from .coupled import CoupledConstants
    return synthetic_recording(CoupledConstants(**EXAMPLE_TEAMS[team]), mode, seed=seed, **options)


# Command line --------------------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line (no usage block)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _table(fits) -> str:
    lines = [f"{'fit':<24s}{'ks [V]':>10s}{'kv [V/(u/s)]':>14s}{'ka [V/(u/s^2)]':>16s}{'R^2':>8s}{'rms [V]':>9s}"
             f"  units (u)"]
    for fit in fits:
        ka = f"{fit.ka:16.6g}" if fit.ka is not None else f"{'not determined':>16s}"
        lines.append(f"{fit.name:<24s}{fit.ks:10.4f}{fit.kv:14.6g}{ka}{fit.r2:8.4f}{fit.rms:9.4f}  {fit.units}")
    return "\n".join(lines)


def _write_constants(out: pathlib.Path, constants, source: pathlib.Path) -> None:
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
    """The command line: ``python -m diffswerve_lite.sysid FILE [--json] [--constants OUT.json --turn-ratio R] ...``.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments; ``sys.argv[1:]`` when None.

    Returns
    -------
    int
        The exit status: 0, 1 (an error, one line on stderr), 2 (a K_a not determined) or 130.
    """
    parser = _Parser(prog="python -m diffswerve_lite.sysid",
                     description="K_s, K_v and K_a per motor and per mode from a SysId JSON or WPILOG file.")
    parser.add_argument("file", type=pathlib.Path, help="SysId JSON (2023 and before) or a SysIdRoutine WPILOG")
    parser.add_argument("--json", action="store_true", help='print {"fits": [...]} as JSON')
    parser.add_argument("--max-voltage", type=float, default=DEFAULT_MAX_VOLTAGE, metavar="V",
                        help="rows at or above this |voltage| are clipped and dropped (default 12)")
    parser.add_argument("--motion-threshold", type=float, default=None, metavar="X",
                        help="quasistatic rows with |velocity| below X units/s are at rest (default: noise floor)")
    parser.add_argument("--constants", type=pathlib.Path, default=None, metavar="OUT.json",
                        help="also write the module's CoupledConstants (kv, ka_common, ka_differential, "
                             "turn_ratio, ks; motor radians, V) as JSON to OUT.json; needs --turn-ratio")
    parser.add_argument("--turn-ratio", type=float, default=None, metavar="R",
                        help="module rad per motor rad of the common mode, for --constants")
    args = parser.parse_args(argv)
    if (args.constants is None) != (args.turn_ratio is None):
        parser.error("--constants and --turn-ratio go together")
    try:
        fits = fit_file(args.file, motion_threshold=args.motion_threshold, max_voltage=args.max_voltage)
        if args.constants is not None:
            _write_constants(args.constants, module_constants(fits, args.turn_ratio), args.file)
    except (SysIdError, ValueError, TypeError) as error:
        print(f"{parser.prog}: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{parser.prog}: interrupted", file=sys.stderr)
        return 130
    try:
        print(json.dumps({"fits": [fit.as_dict() for fit in fits]}, indent=1) if args.json else _table(fits))
        sys.stdout.flush()
    except BrokenPipeError:  # the reader (| head) left: no traceback, as Python's docs advise
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    notes = [fit for fit in fits if fit.ka is None]
    for fit in notes:
        print(f"{parser.prog}: {fit.name}: {fit.note}", file=sys.stderr)
    return 2 if notes else 0


if __name__ == "__main__":
    sys.exit(main())
