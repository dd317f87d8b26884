"""The "Try it" checkers of notebook 07: steering near the limit."""

from __future__ import annotations

import math

import numpy as np

from .. import _checks
from ..model import ModuleConstants
from ..printing import fmt
from ..turning import continuous_turn_limit, optimize_module_state, time_optimal_turn
from .feedback import SECONDS, VOLTS, Feedback, exercise, nonzero, number_feedback


def _band_limit(angle_degrees: float = 70.0, dt: float = 0.01):
    return time_optimal_turn(ModuleConstants(), dt, math.radians(angle_degrees), band=0.02).time


@exercise(_band_limit)
def check_band_limit(answer, expected, angle_degrees, dt):
    """Least time (s) to enter a 2 % band around a turn from rest and stay, paper constants.

    Parameters
    ----------
    answer : float or None
        The student's answer: the time, s (None: not answered yet).
    angle_degrees : float
        The turn, degrees.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    exact = time_optimal_turn(ModuleConstants(), dt, math.radians(angle_degrees)).time
    smooth = continuous_turn_limit(ModuleConstants(), math.radians(angle_degrees))
    return number_feedback(answer, expected, "Entering the band is easier than arriving exactly.",
                           "the fair bound asks for the band, in the sampled model at this dt.", unit=" s",
                           slips=SECONDS, abs_tol=1e-9,
                           wrong=[(exact, "That is the time to arrive exactly at this angle, at rest: a "
                                          "settling time only "
                                          "needs the 2 % band."),
                                  (smooth, "That is the continuous limit, with no sampling: the loop runs at dt.")])


def _headroom(wheel_speed: float = 200.0, max_voltage: float = 12.0):
    return max_voltage - ModuleConstants().kv * wheel_speed


@exercise(_headroom)
def check_headroom(answer, expected, wheel_speed, max_voltage):
    """Volts left for turning when the wheel is held at ``wheel_speed`` (motor rad/s).

    Parameters
    ----------
    answer : float or None
        The student's answer: the volts left, V (None: not answered yet).
    wheel_speed : float
        The wheel's motor speed, rad/s.
    max_voltage : float
        The battery's limit, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return number_feedback(answer, expected, "Holding the wheel at w costs kv * w volts of back-EMF; the rest "
                                             "can turn.",
                           "holding a speed costs its back-EMF (notebook 04); what is left of the battery can turn.",
                           unit=" V", slips=VOLTS,
                           wrong=[(max_voltage - expected, "That is what holding the wheel costs: the question asks "
                                                           "what is left.")])


def _optimized_state(goal_degrees: float = -125.0, speed: float = 1.8, current_degrees: float = 25.0):
    angle, new_speed = optimize_module_state(math.radians(goal_degrees), speed, math.radians(current_degrees))
    return np.array([math.degrees(angle), new_speed])


@exercise(_optimized_state)
def check_optimized_state(answer, expected, goal_degrees, speed, current_degrees):
    """(angle in degrees, wheel speed) to command for a goal, from the current module angle.

    Parameters
    ----------
    answer : tuple of float or None
        The student's answer: (angle in degrees, wheel speed) (None: not answered yet).
    goal_degrees : float
        The goal's angle, degrees.
    speed : float
        The goal's wheel speed.
    current_degrees : float
        The module's angle now, degrees.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    try:
        given = _checks.float_array(answer, "answer")
    except (TypeError, ValueError):
        given = None
    if given is None or given.shape != (2,) or not np.isfinite(given).all():
        return Feedback(False, "Not yet: the answer is a list of two numbers: (angle in degrees, speed in m/s).")
    angle, new_speed = given

    def same_heading(a, b):  # angles equal up to whole turns
        return abs(math.remainder(a - b, 360.0)) < 0.05

    def turn(a):  # degrees the module turns to reach a
        return abs(math.remainder(a - current_degrees, 360.0))

    if same_heading(angle, expected[0]) and math.isclose(new_speed, expected[1], rel_tol=1e-3):
        return Feedback(True, f"Correct. The module turns {fmt(turn(angle), 0)} degrees and the wheel runs the "
                              "other way; any angle a whole turn away is the same heading.")
    if same_heading(math.degrees(angle), expected[0]) and math.isclose(new_speed, expected[1], rel_tol=1e-3):
        return Feedback(False, "Not yet: that angle looks like radians; the question asks for degrees.")
    from_zero = _optimized_state(goal_degrees, speed, 0.0)  # the method that forgets where the module points
    if (not (same_heading(from_zero[0], expected[0]) and math.isclose(from_zero[1], expected[1], rel_tol=1e-3))
            and same_heading(angle, from_zero[0]) and math.isclose(new_speed, from_zero[1], rel_tol=1e-3)):
        return Feedback(False, "Not yet: that is the best command for a module pointing at 0 degrees. Hint: the "
                               "smaller turn is measured from where this module points now.")
    if same_heading(angle, goal_degrees) and math.isclose(new_speed, speed, rel_tol=1e-3):
        return Feedback(False, f"Not yet: that is the goal itself, a {fmt(turn(angle), 0)} degree turn. Hint: a "
                               "module never needs to turn more than 90 degrees.")
    if same_heading(angle, expected[0]):
        return Feedback(False, "Not yet: the angle is right; check the wheel speed. Pointing the other way, the "
                               "wheel must run backwards.")
    return Feedback(False, "Not yet: pointing the wheel half a turn away and running it backwards drives the "
                           "same way. Hint: pick whichever of the two headings is the smaller turn from where "
                           "the module points now.")


def _held_band_ratio(angle_degrees: float = 90.0, wheel_fraction: float = 0.5, dt: float = 0.01):
    nonzero("no turn: both band limits are 0 s, and their ratio is none", angle_degrees=angle_degrees)
    constants = ModuleConstants()
    angle, w = math.radians(angle_degrees), wheel_fraction * constants.free_speed()
    held = time_optimal_turn(constants, dt, angle, wheel_speed=w, band=0.02, hold_wheel_speed=True).time
    return held / time_optimal_turn(constants, dt, angle, band=0.02).time


@exercise(_held_band_ratio)
def check_held_band_ratio(answer, expected, angle_degrees, wheel_fraction, dt):
    """How many times longer the wheel-held band limit is than the band limit at rest (07.4).

    A chain of two computations: the wheel's motor speed from its share of free speed, then the
    two band limits of the sampled model. Two significant digits are right (unless a wrong method
    rounds to them too): each band limit is a whole number of samples, so one sample more or less
    on either moves the ratio in its second digit.

    Parameters
    ----------
    answer : float or None
        The student's answer: held band limit / band limit at rest (None: not answered yet).
    angle_degrees : float
        The turn, degrees.
    wheel_fraction : float
        The wheel's speed, as a share of the motors' free speed.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    constants = ModuleConstants()
    angle, w = math.radians(angle_degrees), wheel_fraction * constants.free_speed()
    headroom = 12.0 - constants.kv * w  # V left to turn with at 12 V
    rest_exact = time_optimal_turn(constants, dt, angle).time
    held_exact = time_optimal_turn(constants, dt, angle, wheel_speed=w, hold_wheel_speed=True).time
    free = time_optimal_turn(constants, dt, angle, wheel_speed=w, band=0.02).time
    rest = time_optimal_turn(constants, dt, angle, band=0.02).time
    return number_feedback(answer, expected, "Holding the wheel leaves less voltage to turn with, but the time does "
                                             "not grow in proportion: the turn is limited by acceleration and "
                                             "braking, both with what is left.",
                           "compute the wheel's motor speed first (the share times 12 / kv), then the two band limits "
                           "of the sampled model: one with the wheel held at that speed, one at rest.",
                           abs_tol=1e-9, min_digits=2,
                           wrong=[(12.0 / headroom, "That is the ratio of the volts, a prediction: the question asks "
                                                    "for the computed band limits."),
                                  (math.sqrt(12.0 / headroom), "That is a prediction from the acceleration alone "
                                                               "(time as 1 / sqrt of it): compute the band limits."),
                                  (free / rest, "That lets the wheel's speed swing during the turn: hold it."),
                                  (held_exact / rest_exact, "Those are the exact limits: the question asks for the "
                                                            "2 % band."),
                                  (1.0 / expected, "That is the ratio upside down: held over rest.")])
