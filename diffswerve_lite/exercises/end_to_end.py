"""The "Try it" checkers of notebook 12: your module, end to end (12.2 reads each mode as 11.2 does)."""

from __future__ import annotations

import math
import re

from .feedback import Feedback, _short, exercise, nonzero, number_feedback, positive, read_number
from .sysid import _sysid_mode, mode_named

BATTERY = 12.0  # V: no steady answer can ask for more


def _steer_voltage(steer_rate_degrees: float = 90.0, ks: float = 0.15, kv: float = 0.0195, gear_ratio: float = 28.0):
    positive(kv=kv)
    nonzero("the motors would not turn at all to steer the module", gear_ratio=gear_ratio)
    motor_speed = math.radians(steer_rate_degrees) * gear_ratio  # motor rad/s: theta' = turn_ratio * v (eq. 24)
    return math.copysign(ks, motor_speed) + kv * motor_speed     # V: a steady speed needs ks + kv v, no ka term


@exercise(_steer_voltage)
def check_steer_voltage(answer, expected, steer_rate_degrees, ks, kv, gear_ratio):
    """The voltage on each motor (common mode) that steers the module at a steady rate.

    The bring-up check of notebook 12 run backwards: from the module's rate to each motor's speed
    (the gearing), then to the volts that hold that speed (friction included).

    Parameters
    ----------
    answer : float or None
        The student's answer: the voltage on each motor, V (None: not answered yet).
    steer_rate_degrees : float
        The module's steady steering rate, degrees per second.
    ks : float
        Static friction, V.
    kv : float
        Motor velocity constant, V/(rad/s).
    gear_ratio : float
        Motor radians per module radian (1 / turn_ratio).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    rate = math.radians(steer_rate_degrees)  # module rad/s
    speed = rate * gear_ratio  # motor rad/s
    friction = math.copysign(ks, speed)
    wrong = [(kv * speed, "That leaves friction out: at a steady speed each motor still needs K_s volts just to "
                          "keep turning, on top of the back-EMF."),
             (kv * speed - friction, "Friction takes volts away from the motion, so holding a speed needs K_s "
                                     "more, not less."),
             (friction + kv * steer_rate_degrees * gear_ratio, "That uses the rate in degrees per second as if "
                                                               "it were rad/s: the gearing and K_v work in radians."),
             (friction + kv * rate / gear_ratio, "That divides by the gearing where it multiplies: a motor turns "
                                                 "many times for one turn of the module, so it spins faster than "
                                                 "the module steers."),
             (friction + kv * rate, "That is the module's rate, not the motor's: the gearing comes between them."),
             (friction + kv * speed / 2, "The common mode is the mean of the two motors' speeds, (v_t + v_b)/2, not "
                                         "their sum: with both motors at v the module steers at turn_ratio v."),
             (speed, "That is the motor speed (rad/s); the question asks for the volts that hold it.")]
    value, refused = read_number(answer)
    if refused:
        return refused
    if abs(value) > BATTERY >= abs(expected) and not any(math.isclose(value, w, rel_tol=6e-3) for w, _ in wrong):
        return Feedback(False, f"Not yet: that is more than the battery's {BATTERY:g} V can give, and this steering "
                               "rate needs less. Hint: first each motor's speed from the module's rate (the "
                               "gearing), then the volts that hold it.")
    return number_feedback(value, expected, "Both motors at one speed v steer the module at turn_ratio v (eq. 24), "
                           "so v = rate / turn_ratio; holding a steady speed takes V = ks + kv v on each motor, with "
                           "no acceleration term.",
                           "first each motor's speed from the module's rate (the gearing, in radians), then the "
                           "volts that hold that speed, friction included.",
                           unit=" V", rel=2e-3, wrong=wrong)


# 12.2 asks two questions: the mode a SysId test identifies, and the mode that moves the robot ---------------

DRIVE_MODE = "differential"  # (v_t - v_b)/2 spins the wheel; (v_t + v_b)/2 only steers the module
PARTS = ("the first part (the mode this test identifies)", "the second part (the mode that moves the robot)")
TWO_WORDS = ('two words, ("common" or "differential", "common" or "differential"): the mode this test identifies, '
             'then the mode that moves the robot on the floor')
HINTS = ("split the two voltages into (V_t + V_b)/2 and (V_t - V_b)/2; the mode whose voltage is not zero is the one "
         "the test moves, and so the one it identifies.",
         "which mode spins the wheel (section 1), and which one only steers the module (the exercise above)?")


def _sysid_and_drive_modes(v_top: float = 6.0, v_bottom: float = -6.0):
    return _sysid_mode(v_top=v_top, v_bottom=v_bottom), DRIVE_MODE


def _two_parts(answer: object) -> list | None:
    """The answer's two parts: a list or tuple of two, or one string with the two split by a comma or "and"."""
    if isinstance(answer, str):
        parts = [part for part in re.split(r",|;|/|\band\b|\bthen\b", answer) if part.strip()]
        return parts if len(parts) == 2 else None
    if isinstance(answer, (list, tuple)) and len(answer) == 2:
        return list(answer)
    return None


@exercise(_sysid_and_drive_modes)
def check_sysid_and_drive_modes(answer, expected, v_top, v_bottom):
    """Which mode a SysId test with these two motor voltages identifies, and which mode moves the robot (12.2).

    Parameters
    ----------
    answer : tuple of str or None
        The student's answer: (the mode the test identifies, the mode that moves the robot on the floor), each
        "common" or "differential" (None: not answered yet).
    v_top : float
        The top motor's voltage, V.
    v_bottom : float
        The bottom motor's voltage, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    parts = _two_parts(answer)
    if parts is None:
        one = " That answers one of them." if mode_named(answer) else ""
        return Feedback(False, f"Not yet: the exercise asks two questions, so the answer is {TWO_WORDS}; you gave "
                               f"{_short(answer)}.{one}")
    modes = [mode_named(part) for part in parts]
    for part, mode, where in zip(parts, modes, PARTS):
        if mode is None:
            return Feedback(False, f"Not yet: {where} is one of two words, \"common\" or \"differential\"; you gave "
                                   f"{_short(part)}.")
    right = [mode == want for mode, want in zip(modes, expected)]
    if all(right):
        return Feedback(True, f"Correct. V_top = {v_top:g} V and V_bottom = {v_bottom:g} V: split into (V_t + V_b)/2 "
                              "and (V_t - V_b)/2, only one mode gets a voltage, so only it moves and the fit gives its "
                              "K_a. On the floor the wheel's speed, (v_t - v_b)/2, drives the robot; (v_t + v_b)/2 "
                              "only steers the module.")
    if expected[0] != expected[1] and modes == [expected[1], expected[0]]:
        return Feedback(False, f"Not yet: the two parts are the other way round: the answer is {TWO_WORDS}.")
    if not any(right):
        return Feedback(False, f"Not yet: neither part is right. Hint: {HINTS[0]} Then {HINTS[1]}")
    wrong = right.index(False)
    return Feedback(False, f"Not yet: {PARTS[1 - wrong]} is right; {PARTS[wrong]} is not. Hint: {HINTS[wrong]}")

