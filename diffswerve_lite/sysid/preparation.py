"""Our preparation of a SysId log for the fit: each run's rows kept, their acceleration, and the channels.

Each run (one pass of one test) of one channel on its own, in this order:

1. *Stale rows.* A CAN status frame updates the velocity more slowly than the log (20 ms
   frames in a 5 ms log repeat each value four times); differentiating repeated values gives
   0 then a spike. Only rows where the measured velocity changed are kept. (SysId keeps them,
   and its K_a comes out lower: notebook 11.)
2. *Uneven clock.* The acceleration is the derivative of velocity against the rows' own
   timestamps (``np.gradient(v, t)``: the second-order central difference on an uneven grid;
   SysId uses a 3-point central difference with the mean period). The first and last row of a
   run, where only a one-sided difference exists, are dropped.
3. *Clipped voltages.* A row whose logged voltage reaches ``max_voltage`` (12 V) is dropped.
4. *Rest before motion* (quasistatic tests): rows at 0 V or with |v| below the motion
   threshold are dropped, as SysId does; the threshold defaults to SysId's noise floor.
5. *The dynamic test's step* (dynamic tests): every row up to and including the largest
   acceleration (in the direction of motion) is dropped (SysId keeps that row: its central
   difference reaches back before the step and underestimates the acceleration there).
6. Rows whose acceleration is exactly 0 are dropped (SysId's AccelFilter).

**Channels.** Each motor, and for two motors the mode their voltages excite: 'common' when both
get voltages of the same sign, 'differential' when opposite. A mode's fit uses *both motors'
own rows*, each motor prepared on its own fresh samples and the second one's sign flipped for
the differential mode (V_d = (V_1 - V_2)/2, d = (v_1 - v_2)/2 per motor pair): the two motors'
status frames arrive at different times and rates, so averaging them row by row would mix a
fresh value with a stale one and differentiate a staircase. A motor whose velocity never
changes while driven (a dead encoder) is left out, with a warning.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike

from .data import DEFAULT_MAX_VOLTAGE, Recording, SysIdError, SysIdWarning

NOISE_WINDOW = 9  # SysId's kNoiseMeanWindow: the moving average behind its noise floor
MODE_AGREEMENT = 0.95  # share of moving samples whose voltage signs must agree (or oppose) for a mode fit


def noise_floor(velocity: ArrayLike, window: int = NOISE_WINDOW) -> float:
    """SysId's GetNoiseFloor: RMS of v[i - window // 2] minus the moving average ending at i.

    The moving average is WPILib's LinearFilter.movingAverage, which starts from zeros (its first
    window - 1 outputs average fewer samples over ``window``), as in SysId.

    Parameters
    ----------
    velocity : array_like
        One channel's velocities, log units per s.
    window : int
        The moving average's samples.

    Returns
    -------
    float
        The noise floor, log units per s (0 for a run no longer than half the window).
    """
    v = np.asarray(velocity, float).ravel()
    step = window // 2
    if v.size <= step:
        return 0.0
    total = np.concatenate([[0.0], np.cumsum(v)])
    i = np.arange(v.size)
    mean = (total[i + 1] - total[np.maximum(i - window + 1, 0)]) / window
    return float(np.sqrt(np.sum((v[:v.size - step] - mean[step:]) ** 2) / (v.size - step)))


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


def dead_motors(recording: Recording) -> list[str]:
    """The motors whose velocity never changes while they are driven (a dead or unplugged encoder).

    Parameters
    ----------
    recording : Recording
        The routine.

    Returns
    -------
    list of str
        Their names (empty when every motor moves).
    """
    dead = []
    for i, motor in enumerate(recording.motors):
        driven = [run.velocity[np.abs(run.voltage[:, i]) > 0, i] for run in recording.runs]
        driven = np.concatenate(driven) if driven else np.empty(0)
        if driven.size and np.ptp(driven) == 0:
            dead.append(motor)
    return dead


COLUMN_AGREEMENT = (0.8, 1.25)  # the range of (change of position) / (integral of velocity) each run must show


def check_columns(recording: Recording) -> None:
    """Refuse a log whose velocity is not the derivative of its position (swapped columns, a wrong layout).

    For each motor and run where the position moves, the change of position against the velocity
    integrated over time (trapezoids): the shared real logs give 0.999 to 1.022; a velocity column
    that holds a position, or a sign or unit mismatch between the two, gives something else.

    Parameters
    ----------
    recording : Recording
        The routine.

    Raises
    ------
    SysIdError
        If the ratio is outside ``COLUMN_AGREEMENT`` for a motor.
    """
    for i, motor in enumerate(recording.motors):
        for run in recording.runs:
            if run.t.size < 2 or np.ptp(run.position[:, i]) == 0:
                continue  # a log without positions, or a dead encoder: nothing to compare
            moved = float(run.position[-1, i] - run.position[0, i])
            integral = float(np.sum((run.velocity[1:, i] + run.velocity[:-1, i]) / 2 * np.diff(run.t)))
            ratio = moved / integral if integral else np.inf
            if not COLUMN_AGREEMENT[0] <= ratio <= COLUMN_AGREEMENT[1]:
                label = f"routine {recording.name!r}, " if recording.name else ""
                raise SysIdError(f"{label}motor {motor!r}, {run.test}: the position changes {ratio:.3g} times the "
                                 "integral of the velocity (expected about 1): the columns do not match the "
                                 "mechanism's layout, or position and velocity are in different units or signs")


def channels(recording: Recording) -> dict[str, list[tuple]]:
    """The channels a recording is fitted on: each motor that moves, then the excited mode.

    Parameters
    ----------
    recording : Recording
        The routine.

    Returns
    -------
    dict of str to list
        {channel name: [(test, t, voltage, velocity), ...]}, ``fit_feedforward``'s runs; a mode's
        runs are each live motor's own runs, the second motor's negated for the differential mode.

    Warns
    -----
    SysIdWarning
        For a dead motor (left out), when another one moves.
    """
    dead = dead_motors(recording)
    if dead and len(dead) < len(recording.motors):
        label = f"routine {recording.name!r}: " if recording.name else ""
        warnings.warn(f"{label}motor {', '.join(map(repr, dead))} reads no motion while driven (a dead or unplugged "
                      "encoder?); fitted the other motor only", SysIdWarning, stacklevel=3)
    elif dead:
        dead = []  # every motor dead: the fit says there is no motion
    out = {motor: [(run.test, run.t, run.voltage[:, i], run.velocity[:, i]) for run in recording.runs]
           for i, motor in enumerate(recording.motors) if motor not in dead}
    mode = excited_mode(recording)
    if mode is not None:
        signs = (1.0, 1.0 if mode == "common" else -1.0)
        out[mode] = [(run.test, run.t, signs[i] * run.voltage[:, i], signs[i] * run.velocity[:, i])
                     for i, motor in enumerate(recording.motors) if motor not in dead for run in recording.runs]
    return out
