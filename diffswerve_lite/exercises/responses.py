"""The "Try it" checkers of notebook 03: step and forced responses."""

from __future__ import annotations

import math

from ..model import ModuleConstants
from .feedback import (
    RAD_PER_S,
    RADIANS,
    SECONDS,
    Feedback,
    ParameterError,
    exercise,
    number_feedback,
    positive,
    read_number,
)


def _theta_ramp_rate(voltage: float = 10.0):
    c = ModuleConstants()
    return c.turn_ratio * voltage / c.kv


@exercise(_theta_ramp_rate)
def check_theta_ramp_rate(answer, expected, voltage):
    """Steady ramp rate of theta in rad/s with ``voltage`` on both motors.

    Parameters
    ----------
    answer : float or None
        The student's answer: the ramp rate, rad/s (None: not answered yet).
    voltage : float
        The voltage on both motors, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return number_feedback(answer, expected, "Both motors settle at V/kv, so theta_dot = turn_ratio * V/kv and theta "
                           "keeps growing: an integrator.", "find each motor's steady speed first, then put both into "
                           "eq. 12.", unit=" rad/s", slips=RAD_PER_S[1:],
                           wrong=[(expected / 2, "That is the rate with the voltage on one motor only: here "
                                                 "both motors "
                                                 "turn the module."),
                                  (voltage / ModuleConstants().kv, "That is the motors' speed: eq. 12 turns it "
                                                                   "into the "
                                                                   "module's.")])


def _time_constant(kv: float = 0.02, ka: float = 0.003):
    positive(kv=kv, ka=ka)
    return ka / kv


@exercise(_time_constant)
def check_time_constant(answer, expected, kv, ka):
    """Time in seconds for a motor to reach 63.2 % of its final speed.

    Parameters
    ----------
    answer : float or None
        The student's answer: the time, s (None: not answered yet).
    kv : float
        Motor velocity constant, V/(rad/s).
    ka : float
        Motor acceleration constant, V/(rad/s^2).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return number_feedback(answer, expected, "The pole is at -kv/ka, so the time constant is ka/kv.",
                           "the motor's pole is -kv/ka (1/s); the time constant is the time, in s, that goes with it.",
                           unit=" s", slips=SECONDS,
                           wrong=[(kv / ka, "That is kv/ka, the size of the pole in 1/s: the time constant is its "
                                            "inverse.")])


# Issue 28: exercises that chain two computations (the second part of 03.1 and 03.2) --------

def _theta_after_step(voltage: float = 10.0, seconds: float = 0.1):
    constants = ModuleConstants()
    if not seconds > 0:
        raise ParameterError(f"seconds must be positive, got {seconds!r}")
    tau = constants.ka / constants.kv  # s, the motors' time constant
    rate = constants.turn_ratio * voltage / constants.kv  # rad/s, the ramp theta approaches
    return rate * (seconds - tau * (1 - math.exp(-seconds / tau)))  # the integral of rate (1 - e^(-t/tau))


@exercise(_theta_after_step)
def check_theta_after_step(answer, expected, voltage, seconds):
    """Theta in rad a time after the same voltage step on both motors, from rest (the paper's model).

    Parameters
    ----------
    answer : float or None
        The student's answer: theta, rad (None: not answered yet).
    voltage : float
        The step on both motors, V.
    seconds : float
        The time after the step, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    constants = ModuleConstants()
    tau = constants.ka / constants.kv
    rate = constants.turn_ratio * voltage / constants.kv
    return number_feedback(answer, expected, "The motors speed up as 1 - e^(-t/tau), so theta integrates rate (1 - "
                           "e^(-t/tau)): rate (t - tau (1 - e^(-t/tau))). A forced response of the model gives "
                           "the same.",
                           "theta is the integral of the turn rate, and the turn rate is still rising towards its ramp "
                           "rate: integrate, or simulate the model (the forced-response cell).",
                           unit=" rad", slips=RADIANS,
                           wrong=[(rate * seconds, "That turns at the final ramp rate from the first instant; "
                                                   "the motors need time to speed up."),
                                  (rate * (seconds - tau), "That is the ramp's asymptote; at this time the motors have "
                                                           "not yet reached their final speed.")])


def _samples_to_band(kv: float = 0.02, ka: float = 0.003, dt: float = 0.02, band: float = 0.01):
    positive(kv=kv, ka=ka, dt=dt)
    if not 0 < band < 1:
        raise ParameterError(f"band must be between 0 and 1, got {band!r}")
    return math.ceil(ka / kv * math.log(1 / band) / dt - 1e-9)  # first sample with e^(-t/tau) <= band


@exercise(_samples_to_band)
def check_samples_to_band(answer, expected, kv, ka, dt, band):
    """Whole loop periods after a voltage step until a motor's speed is within ``band`` of its final value.

    Parameters
    ----------
    answer : int or None
        The student's answer: a number of samples (None: not answered yet).
    kv : float
        Motor velocity constant, V/(rad/s).
    ka : float
        Motor acceleration constant, V/(rad/s^2).
    dt : float
        The loop period, s.
    band : float
        The band, as a fraction of the final speed (0.01: 1 %).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    tau = ka / kv
    value, refused = read_number(answer)
    if refused:
        return refused
    if value == expected:
        return Feedback(True, "Correct. The error left is e^(-t/tau), so t = tau ln(1/band); "
                              "the first whole sample at or after it.")
    if value == math.ceil(4 * tau / dt - 1e-9) or value == math.ceil(5 * tau / dt - 1e-9):
        return Feedback(False, "Not yet: that is a rule of thumb (4 or 5 time constants), not this band. Hint: "
                               "solve e^(-t/tau) = band for t.")
    if math.isclose(value, tau * math.log(1 / band), rel_tol=1e-3) or math.isclose(value, expected * dt, rel_tol=1e-3):
        return Feedback(False, "Not yet: that is a time in seconds; the question asks for samples of dt.")
    if value == math.floor(tau * math.log(1 / band) / dt):
        return Feedback(False, "Not yet: at that sample the speed is still outside the band. Hint: round up.")
    return Feedback(False, "Not yet. Hint: first the time constant, then the time at which e^(-t/tau) equals the "
                           "band, then that time in samples.")
