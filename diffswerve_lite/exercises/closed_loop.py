"""The "Try it" checkers of notebook 06: the closed loop."""

from __future__ import annotations

import math

import numpy as np

from ..design import PAPER_DESIGN
from ..loop import desaturate
from ..model import plant_model
from ..simulation import settling_time, simulate
from .feedback import (
    VOLTS,
    Feedback,
    ParameterError,
    array_feedback,
    as_written,
    exercise,
    number_feedback,
    read_number,
)

# Noisy runs whose spread of settling times the checker accepts. Measured at notebook 06's parameters
# (velocity_tolerance 0.3 rad/s, 20 s): 200 single runs, seeds 0-199, spread over 11 samples (0.20 s);
# the 200 runs of one call span the same 11 samples. 20 runs spanned 6 of them, and with a sample either
# side the window rejected 3 of those 200 seeds' answers.
SETTLE_TRIALS = 200
MAX_SETTLE_SECONDS = 60.0  # s: 3000 steps x 201 runs, 5-7 s on a busy 2-core machine; far beyond any time asked


def _settling_time(velocity_tolerance: float = 0.3, seed: int = 1, seconds: float = 20.0):
    runs = _settling_runs(velocity_tolerance, seed, seconds, 1)
    return settling_time(runs.t, runs.x[:, 2], math.pi / 2)


def _settling_runs(velocity_tolerance, seed, seconds, trials):
    design = PAPER_DESIGN.replace(x_max=(velocity_tolerance, velocity_tolerance, 0.01))
    if not 0.0 < seconds <= MAX_SETTLE_SECONDS:  # bounded before the reference is built
        raise ParameterError(f"seconds must be a run length from 0 to {MAX_SETTLE_SECONDS:g} s, got {seconds:g}")
    steps = max(1, int(round(seconds / design.dt)))
    return simulate(plant_model(), np.tile([0.0, 0.0, math.pi / 2], (steps, 1)), design, seed=seed, trials=trials)


@exercise(_settling_time)
def check_settling_time(answer, expected, velocity_tolerance, seed, seconds):
    """2 % settling time in s of the paper's loop, velocity tolerances loosened, for a 90 degree step.

    A random quantity: the noise's seed moves it. Right is any value from the fastest to the slowest
    of ``SETTLE_TRIALS`` = 200 noisy runs of this loop (and the asked seed's own run), to half a
    sample: nothing outside that measured spread, not even one sample. At notebook 06's parameters
    200 seeds spread over 11 samples (0.20 s).

    Parameters
    ----------
    answer : float or None
        The student's answer: the settling time, s (None: not answered yet).
    velocity_tolerance : float
        The Bryson tolerance on both motor speeds, rad/s.
    seed : int
        The noise's seed of the run.
    seconds : float
        The run's length, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    value, refused = read_number(answer)
    if refused:
        return refused
    runs = _settling_runs(velocity_tolerance, seed, seconds, SETTLE_TRIALS)
    times = np.array([settling_time(runs.t, x[:, 2], math.pi / 2) for x in runs.x] + [expected])
    dt = PAPER_DESIGN.dt
    low, high = times.min() - dt / 2, times.max() + dt / 2  # the measured spread, to half a sample's rounding
    if low <= value <= high:
        samples = int(round((times.max() - times.min()) / dt)) + 1 if np.isfinite(times).all() else None
        spread = f"over {samples} samples" if samples else "beyond the run's end for some seeds"
        return Feedback(True, f"Correct. Other seeds move it: {SETTLE_TRIALS} noisy runs of this loop settle "
                              f"{spread}, and any of them is right. Looser velocity tolerances let the motors "
                              f"spin up.")
    hint = ("run ds.simulate with the changed x_max for the whole time asked, then ds.settling_time on theta "
            "(column 3 of result.x) with the target pi/2.")
    if math.isinf(value):
        return Feedback(False, f"Not yet: inf means the run ended before theta settled. Hint: {hint}")
    return Feedback(False, f"Not yet: you gave {as_written(value, 2)} s. Hint: {hint}")


def _desaturated(wanted: tuple = (15.0, -5.0), max_voltage: float = 10.0):
    return desaturate(np.asarray(wanted, float), max_voltage)


@exercise(_desaturated)
def check_desaturated(answer, expected, wanted, max_voltage):
    """The voltages desaturation sends when the controller asks for ``wanted`` with ``max_voltage`` allowed.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: [V_top, V_bottom], V (None: not answered yet).
    wanted : tuple
        The voltages the controller asks for, V.
    max_voltage : float
        The limit, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    wanted = np.asarray(wanted, float)
    return array_feedback(answer, expected, "Desaturation scales the whole vector so its largest entry is the limit, "
                          "so the ratio between the motors, and with it the motion, is kept.",
                          "scale the whole vector by one factor so that its largest entry (in size) is the limit.",
                          names=("V_top", "V_bottom"),
                          wrong=[(np.clip(wanted, -max_voltage, max_voltage),
                                  "That clips each entry on its own, which changes the ratio between the motors."),
                                 (desaturate(wanted, 12.0), "That scales to 12 V: this question allows less.")])


# Issue 28: an exercise that chains two computations (the second part of 06.2) ---------------

def _desaturated_turn_voltage(wanted: tuple = (15.0, -5.0), max_voltage: float = 10.0):
    sent = desaturate(np.asarray(wanted, float), max_voltage)
    return float(sent.sum() / 2)  # the common mode (V_t + V_b) / 2 turns the module


@exercise(_desaturated_turn_voltage)
def check_desaturated_turn_voltage(answer, expected, wanted, max_voltage):
    """The common-mode (turning) voltage (V_t + V_b) / 2 of the desaturated input.

    Parameters
    ----------
    answer : float or None
        The student's answer: the common-mode voltage, V (None: not answered yet).
    wanted : tuple of float
        The input the controller asks for, [V_top, V_bottom], V.
    max_voltage : float
        The motors' limit, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    wanted = np.asarray(wanted, float)
    return number_feedback(answer, expected, "Desaturation scales both motors by one factor, so the turning "
                           "(common) and the spinning (differential) voltages shrink by that same factor.",
                           "first the desaturated pair (the exercise above), then its common mode (V_t + V_b) / 2.",
                           unit=" V", slips=VOLTS,
                           wrong=[(float(np.clip(wanted, -max_voltage, max_voltage).sum() / 2),
                                   "That is the common mode of the clipped pair: desaturation scales instead."),
                                  (float(wanted.sum() / 2), "That is the common mode the controller asked for, "
                                                            "before the limit."),
                                  (float(desaturate(wanted, max_voltage)[0] - desaturate(wanted, max_voltage)[1]) / 2,
                                   "That is the differential mode (V_t - V_b) / 2: it spins the wheel.")])
