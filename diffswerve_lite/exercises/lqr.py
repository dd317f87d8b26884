"""The "Try it" checkers of notebook 04: feedforward and LQR."""

from __future__ import annotations

import math

import numpy as np

from ..feedforward import PlantInversionFeedforward
from ..lqr import LQR
from ..model import ModuleConstants, plant_model
from ..printing import fmt
from .feedback import NEVER, ZERO_VOLTS, Feedback, array_feedback, exercise


def _hold_voltage(speed: float = 300.0, dt: float = 0.02):
    r = np.array([speed, -speed, 0.0])
    ff = PlantInversionFeedforward(plant_model(), dt)
    ff.reset(r)
    return ff.calculate(r)


@exercise(_hold_voltage)
def check_hold_voltage(answer, expected, speed, dt):
    """Feedforward voltages [V_top, V_bottom] that hold v_top = speed, v_bottom = -speed.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: [V_top, V_bottom], V (None: not answered yet).
    speed : float
        The motor speed held, rad/s.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    plant = plant_model()
    continuous = np.linalg.pinv(plant.B) @ (-np.asarray(plant.A) @ [speed, -speed, 0.0])
    return array_feedback(answer, expected, "Holding a speed only has to beat the back-EMF: V = kv v.",
                          "at a steady speed the motor does not accelerate; eq. 6 then says how many volts it needs.",
                          names=("V_top", "V_bottom"), zero=ZERO_VOLTS,
                          wrong=[(continuous, "That is eq. 29 with the continuous A and B: the one-step equation needs "
                                              "the sampled A_d and B_d (see the erratum).")])


def _faster_theta(target: float = 0.3, max_voltage: float = 12.0, dt: float = 0.02):
    return None  # any x_max that meets both conditions is right


@exercise(_faster_theta)
def check_faster_theta(x_max, expected, target, max_voltage, dt):
    """Bryson state tolerances for a faster turn within the voltage limit.

    The slowest closed-loop time constant must be below ``target`` s, and the feedback may ask
    for at most ``max_voltage`` on the paper's 90 degree step from rest.

    Parameters
    ----------
    answer : tuple of float or None
        The student's answer: x_max, the three Bryson tolerances (rad/s, rad/s, rad) (None: not answered yet).
    target : float
        The slowest closed-loop time constant allowed, s.
    max_voltage : float
        The most the feedback may ask for, V.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    try:
        lqr = LQR(plant_model(), x_max, (12, 12), dt)
    except (TypeError, ValueError) as error:
        return Feedback(False, f"Not yet: that x_max is not a valid design ({error}).")
    tau = float(lqr.time_constants.max())
    asked = float(np.abs(lqr.K @ [0.0, 0.0, math.pi / 2]).max())  # V, the first step's feedback
    if not math.isfinite(tau) or tau > NEVER:  # a pole at (or within rounding of) |z| = 1
        return Feedback(False, "Not yet: a closed-loop pole sits on the unit circle, so one state is never "
                               "controlled (is its tolerance inf?). Hint: every state needs a finite tolerance.")
    fast, gentle = tau < target, asked <= max_voltage
    if fast and gentle:
        return Feedback(True, f"Correct. The slowest time constant is {fmt(tau, 3)} s, below {fmt(target, 2)} s, "
                              f"and the 90 degree step asks for {fmt(asked, 2)} V, within {fmt(max_voltage, 0)} V.")
    if fast:
        return Feedback(False, f"Not yet: fast enough ({fmt(tau, 3)} s), but the 90 degree step asks for "
                               f"{fmt(asked, 1)} V, more than the motors have. Hint: that first input is theta's "
                               "gain times pi/2; a looser theta tolerance, or tighter velocity tolerances, make the "
                               "gain smaller.")
    return Feedback(False, f"Not yet: the slowest time constant is {fmt(tau, 3)} s. Hint: theta is slow "
                           "because Bryson's rule prices motor speed: loosen the velocity tolerances (or tighten "
                           "theta's).")


# Issue 28: an exercise that chains two computations (the second part of 04.1) ---------------

def _hold_while_turning(wheel_speed: float = 300.0, turn_rate: float = 0.5):
    constants = ModuleConstants()
    common = turn_rate / constants.turn_ratio  # motor rad/s of common mode (eq. 12)
    return constants.kv * np.array([common + wheel_speed, common - wheel_speed])  # V = kv v for each motor


@exercise(_hold_while_turning)
def check_hold_while_turning(answer, expected, wheel_speed, turn_rate):
    """Feedforward [V_top, V_bottom] that holds a wheel speed (differential mode) while the module turns steadily.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: [V_top, V_bottom], V (None: not answered yet).
    wheel_speed : float
        The differential mode d = (v_t - v_b) / 2, motor rad/s.
    turn_rate : float
        The module's steady turn rate, rad/s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    constants = ModuleConstants()
    kv, ratio = constants.kv, constants.turn_ratio
    common = turn_rate / ratio  # motor rad/s
    return array_feedback(
        answer, expected,
        "The steady state is v_t = s + d, v_b = s - d with s = turn rate / turn ratio (eq. 12); holding a steady "
        "speed takes V = kv v on each motor.",
        "first the two motor speeds (the common mode s turns the module, eq. 12; the differential mode d spins "
        "the wheel), then the voltage that holds each.",
        names=("V_top", "V_bottom"), zero=ZERO_VOLTS,
        wrong=[(kv * np.array([wheel_speed, -wheel_speed]),
                "That holds the wheel but does not turn the module: add the common mode."),
               (kv * np.array([turn_rate + wheel_speed, turn_rate - wheel_speed]),
                "The turn rate is the module's; the motors turn faster, through the gearing (eq. 12)."),
               (kv * np.array([common / 2 + wheel_speed, common / 2 - wheel_speed]),
                "Eq. 12 takes the mean of the two speeds: the common mode s is the turn rate over the turn ratio.")])
