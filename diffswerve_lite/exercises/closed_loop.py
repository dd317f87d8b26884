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

# One seeded run is deterministic, so the right answer is that seed's own run, to half a sample (a settling
# time is a whole number of samples). Noisy runs of other seeds (the spread below) are only there to say
# "another seed": at notebook 06's parameters (velocity_tolerance 0.3 rad/s, 20 s) 200 seeds settle over
# 11 samples, 5.08-5.28 s, and seed 1 at 5.08 s; the estimates 4 tau = 5.28 s and tau ln 50 = 5.16 s lie
# inside that spread but more than half a sample from seed 1's run, so they get their own hint.
SETTLE_TRIALS = 200
MAX_SETTLE_SECONDS = 60.0  # s: 3000 steps x 200 runs, 5-7 s on a busy 2-core machine; far beyond any time asked
BAND = 0.02  # the 2 % band of ds.settling_time


def _settling_time(velocity_tolerance: float = 0.3, seed: int = 1, seconds: float = 20.0):
    runs = _settling_runs(velocity_tolerance, seed, seconds, 1)
    return settling_time(runs.t, runs.x[:, 2], math.pi / 2)


def _settling_runs(velocity_tolerance, seed, seconds, trials):
    design = PAPER_DESIGN.replace(x_max=(velocity_tolerance, velocity_tolerance, 0.01))
    if not 0.0 < seconds <= MAX_SETTLE_SECONDS:  # bounded before the reference is built
        raise ParameterError(f"seconds must be a run length from 0 to {MAX_SETTLE_SECONDS:g} s, got {seconds:g}")
    steps = max(1, int(round(seconds / design.dt)))
    return simulate(plant_model(), np.tile([0.0, 0.0, math.pi / 2], (steps, 1)), design, seed=seed, trials=trials)


def _slowest_time_constant(velocity_tolerance):
    """s: the loop's slowest closed-loop time constant (the one the estimates use)."""
    tau = PAPER_DESIGN.replace(x_max=(velocity_tolerance, velocity_tolerance, 0.01)).lqr(plant_model()).time_constants
    return float(max(t for t in tau if math.isfinite(t)))


@exercise(_settling_time)
def check_settling_time(answer, expected, velocity_tolerance, seed, seconds):
    """2 % settling time in s of the paper's loop, velocity tolerances loosened, for a 90 degree step.

    The run with noise seed ``seed`` is deterministic: right is that run's settling time, to half a
    sample (it is a whole number of samples). The estimates 4 tau and tau ln 50 (tau the slowest
    closed-loop time constant) get a hint that they are estimates; an answer within the spread of
    ``SETTLE_TRIALS`` = 200 other seeds' runs gets one to simulate with the seed asked.

    Parameters
    ----------
    answer : float or None
        The student's answer: the settling time, s (None: not answered yet).
    velocity_tolerance : float
        The Bryson tolerance on both motor speeds, rad/s.
    seed : int
        The noise's seed of the run (the one the exercise asks the student to use).
    seconds : float
        The run's length, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    hint = (f"run ds.simulate with the changed x_max and seed={seed} for the whole time asked, then "
            f"ds.settling_time on theta (column 3 of result.x) with the target pi/2.")
    if isinstance(answer, (int, float, np.floating)) and not isinstance(answer, bool) and math.isinf(answer):
        return Feedback(False, f"Not yet: inf means the run ended before theta settled. Hint: {hint}")
    value, refused = read_number(answer)
    if refused:
        return refused
    half = PAPER_DESIGN.dt / 2  # s: half a sample, a settling time's own rounding
    if abs(value - expected) <= half * (1 + 1e-9):
        return Feedback(True, f"Correct. That is seed {seed}'s run; other seeds move it by a few samples. "
                              f"Looser velocity tolerances let the motors spin up.")
    shown = as_written(value, 2)
    tau = _slowest_time_constant(velocity_tolerance)
    estimates = ((4 * tau, f"4 time constants is an estimate (and e^-4 is the {100 * math.exp(-4):.1f} % band, "
                           f"not 2 %)"),
                 (tau * math.log(1 / BAND), "the slowest time constant times ln 50 is an estimate"))
    for estimate, why in estimates:
        if abs(value - estimate) <= half:
            return Feedback(False, f"Not yet: you gave {shown} s; {why}. The exercise asks for the simulated "
                                   f"value. Hint: {hint}")
    if value > 0:
        runs = _settling_runs(velocity_tolerance, seed + 1, seconds, SETTLE_TRIALS)  # other seeds' streams
        times = np.array([settling_time(runs.t, x[:, 2], math.pi / 2) for x in runs.x])
        if times.min() - half <= value <= times.max() + half:
            return Feedback(False, f"Not yet: you gave {shown} s, a settling time another seed gives; the "
                                   f"exercise asks for the run with seed={seed}. Hint: {hint}")
    return Feedback(False, f"Not yet: you gave {shown} s. Hint: {hint}")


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
                          zero="0 V on both motors throws the command away: desaturating keeps its direction and only "
                               "makes it smaller.",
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
