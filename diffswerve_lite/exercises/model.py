"""The "Try it" checkers of notebook 01: the model's equations."""

from __future__ import annotations

import numpy as np

from ..model import ModuleConstants, plant_model
from .feedback import RAD_PER_S, ZERO_VOLTS, array_feedback, exercise, nonzero, number_feedback, positive


def _free_speed(voltage: float = 9.0, kv: float = ModuleConstants().kv):
    positive(kv=kv)
    return voltage / kv


@exercise(_free_speed)
def check_free_speed(answer, expected, voltage, kv):
    """Motor speed in rad/s that a constant voltage settles at (eq. 7 with v_dot = 0).

    Parameters
    ----------
    answer : float or None
        The student's answer: the speed, rad/s (None: not answered yet).
    voltage : float
        The constant voltage, V.
    kv : float
        Motor velocity constant, V/(rad/s).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return number_feedback(answer, expected, "At steady state v_dot = 0, so eq. 7 gives v = V / kv.",
                           "set v_dot = 0 in eq. 7 and solve for v.", unit=" rad/s", slips=RAD_PER_S,
                           wrong=[(voltage * kv, "That is V times kv: kv is volts per rad/s, so divide the "
                                                 "volts by it.")])


def _turn_rate(v_top: float = 120.0, v_bottom: float = -40.0, turn_ratio: float = ModuleConstants().turn_ratio):
    return turn_ratio * (v_top + v_bottom) / 2


@exercise(_turn_rate)
def check_turn_rate(answer, expected, v_top, v_bottom, turn_ratio):
    """Module turn rate theta_dot in rad/s for given motor speeds (eq. 12).

    Parameters
    ----------
    answer : float or None
        The student's answer: theta_dot, rad/s (None: not answered yet).
    v_top : float
        The top motor's speed, rad/s.
    v_bottom : float
        The bottom motor's speed, rad/s.
    turn_ratio : float
        Module rad per motor rad.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    difference = turn_ratio * (v_top - v_bottom) / 2
    return number_feedback(answer, expected, "Eq. 12: theta_dot = turn_ratio * (v_top + v_bottom) / 2: only the "
                           "common mode turns the module.", "eq. 12 says which combination of the two speeds turns "
                           "the module, and by which ratio.", unit=" rad/s", slips=RAD_PER_S[1:],
                           wrong=[(difference, "That uses the difference of the speeds: in eq. 12 it is their sum "
                                               "(the common mode) that turns the module.")])


def _a_matrix(kv: float = 0.02, ka: float = 0.002, turn_ratio: float = 1 / 20):
    return np.asarray(plant_model(ModuleConstants(kv=kv, ka=ka, turn_ratio=turn_ratio)).A)


@exercise(_a_matrix)
def check_a_matrix(answer, expected, kv, ka, turn_ratio):
    """The A matrix of eq. 16 for other constants.

    Parameters
    ----------
    answer : list of list of float or None
        The student's answer: A, 3x3, 1/s (None: not answered yet).
    kv : float
        Motor velocity constant, V/(rad/s).
    ka : float
        Motor acceleration constant, V/(rad/s^2).
    turn_ratio : float
        Module rad per motor rad.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return array_feedback(answer, expected, "Eq. 16: -kv/ka on the first two diagonal entries, turn_ratio/2 twice in "
                          "the last row.", "eq. 16 gives each entry as a formula in kv, ka and turn_ratio; rows are "
                          "v_top, v_bottom, theta.")


# Issue 28: exercises that chain two computations (the second part of 01.1 and 01.2) --------

def _steady_turn_rate(top_voltage: float = 9.0, bottom_voltage: float = 3.0,
                      kv: float = ModuleConstants().kv, turn_ratio: float = ModuleConstants().turn_ratio):
    positive(kv=kv)
    return turn_ratio * (top_voltage / kv + bottom_voltage / kv) / 2


@exercise(_steady_turn_rate)
def check_steady_turn_rate(answer, expected, top_voltage, bottom_voltage, kv, turn_ratio):
    """Turn rate in rad/s once both motors have settled under constant voltages (eq. 7, then eq. 12).

    Parameters
    ----------
    answer : float or None
        The student's answer: the module's turn rate, rad/s (None: not answered yet).
    top_voltage : float
        The constant voltage on the top motor, V.
    bottom_voltage : float
        The constant voltage on the bottom motor, V.
    kv : float
        Motor velocity constant, V/(rad/s).
    turn_ratio : float
        Module radians per motor radian of the common mode.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return number_feedback(answer, expected, "Each motor settles at V / kv (eq. 7 with dv/dt = 0); the module turns at "
                           "the turn ratio times their mean (eq. 12).",
                           "first each motor's steady speed from eq. 7, then eq. 12 with those speeds.",
                           unit=" rad/s", slips=RAD_PER_S,
                           wrong=[(turn_ratio * (top_voltage + bottom_voltage) / 2,
                                   "Those are volts in eq. 12: it needs the motor speeds the voltages settle at."),
                                  (turn_ratio * (top_voltage + bottom_voltage) / kv,
                                   "Eq. 12 takes the mean of the two speeds (the common mode), not their sum."),
                                  (turn_ratio * (top_voltage - bottom_voltage) / kv / 2,
                                   "That is the differential mode: it spins the wheel, it does not turn the module."),
                                  ((top_voltage + bottom_voltage) / kv / 2,
                                   "That is the common-mode motor speed; the module turns slower, through the "
                                   "gearing.")])


def _turn_voltages(turn_rate: float = 2.0, kv: float = ModuleConstants().kv,
                   turn_ratio: float = ModuleConstants().turn_ratio):
    positive(kv=kv)
    nonzero("with no gearing between them the motors cannot turn the module", turn_ratio=turn_ratio)
    speed = turn_rate / turn_ratio  # eq. 12 with v_t = v_b (no differential mode): both motors at this speed
    return np.array([kv * speed, kv * speed])


@exercise(_turn_voltages)
def check_turn_voltages(answer, expected, turn_rate, kv, turn_ratio):
    """The two steady voltages [V_top, V_bottom] that turn the module at turn_rate with the wheel still.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: [V_top, V_bottom], V (None: not answered yet).
    turn_rate : float
        The module's turn rate, rad/s.
    kv : float
        Motor velocity constant, V/(rad/s).
    turn_ratio : float
        Module radians per motor radian of the common mode.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return array_feedback(answer, expected, "Eq. 12 backwards: the wheel still means v_t = v_b, both at turn_rate / "
                          "turn_ratio; eq. 7 with dv/dt = 0 then gives V = kv v for each.",
                          "first the motor speeds that eq. 12 needs (the wheel still: the same speed on both), "
                          "then the voltage that holds each speed (eq. 7).",
                          names=("V_top", "V_bottom"), zero=ZERO_VOLTS,
                          wrong=[(np.array([kv * turn_rate, kv * turn_rate]),
                                  "That holds the module's turn rate on the motors: the motors spin faster, "
                                  "through the gearing (eq. 12)."),
                                 (expected / 2, "Eq. 12 takes the mean of the two speeds, not their sum."),
                                 (np.array([expected[0], -expected[1]]),
                                  "Opposite voltages drive the differential mode: they spin the wheel, not the "
                                  "module.")])
