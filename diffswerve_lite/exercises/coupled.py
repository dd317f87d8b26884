"""The "Try it" checkers of notebook 10: coupled inertia and friction."""

from __future__ import annotations

import math

from .feedback import RAD_PER_S, Feedback, exercise, number_feedback, positive, read_number


def _coupling_term(ka_common: float = 0.0005, ka_differential: float = 0.002):
    from ..coupled import CoupledConstants, coupled_plant_model
    return float(coupled_plant_model(CoupledConstants(ka_common=ka_common, ka_differential=ka_differential)).A[0, 1])


@exercise(_coupling_term)
def check_coupling_term(answer, expected, ka_common, ka_differential):
    """A[0, 1] of the coupled model: how v_bottom's speed changes v_top's acceleration (1/s).

    Parameters
    ----------
    answer : float or None
        The student's answer: A[0, 1], 1/s (None: not answered yet).
    ka_common : float
        The common mode's K_a, V/(rad/s^2).
    ka_differential : float
        The differential mode's K_a, V/(rad/s^2).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    value, refused = read_number(answer)
    swapped = _coupling_term(ka_common=ka_differential, ka_differential=ka_common)  # -expected: not shown
    if (not refused and not math.isclose(swapped, expected, rel_tol=3e-3)
            and math.isclose(value, swapped, rel_tol=3e-3)):
        return Feedback(False, "Not yet: the sign is the other way round, as it is with the two K_a swapped (common "
                               "for differential): ka_common is a, the common mode's, and ka_differential is b. If you "
                               "had them in order, check the sign of A = -kv M^-1.")
    return number_feedback(answer, expected, "A = -kv M^-1 with M = [[a + b, a - b], [a - b, a + b]] / 2; its "
                           "off-diagonal entry is -kv (1/a - 1/b) / 2.",
                           "A = -kv M^-1: invert M (a 2x2 matrix) and read row 1, column 2.", unit=" 1/s")


def _friction_speed(voltage: float = 3.0, ks: float = 0.3, kv: float = 0.023):
    positive(kv=kv)
    return (voltage - ks) / kv


@exercise(_friction_speed)
def check_friction_speed(answer, expected, voltage, ks, kv):
    """Steady speed in rad/s of a motor with static friction ks under a constant voltage.

    Parameters
    ----------
    answer : float or None
        The student's answer: the speed, rad/s (None: not answered yet).
    voltage : float
        The constant voltage, V.
    ks : float
        Static friction, V.
    kv : float
        Motor velocity constant, V/(rad/s).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return number_feedback(answer, expected, "At steady speed V = ks + kv v: friction takes ks, the back-EMF the rest.",
                           "at a steady speed there is no acceleration term; friction takes its share of the "
                           "volts first.",
                           unit=" rad/s", slips=RAD_PER_S,
                           wrong=[(voltage / kv, "That leaves friction out."),
                                  (voltage - ks, "That takes K_s, in volts, away from the voltage and stops: the "
                                                 "volts left still have to become a speed (V = kv v)."),
                                  ((voltage + ks) / kv, "Friction takes volts away from the motion, it does not "
                                                        "add them.")])


# Issue 28: an exercise that chains two computations (the second part of 10.2) ---------------

def _speed_without_ks_feedforward(target: float = 100.0, ks: float = 0.3, kv: float = 0.023):
    positive(kv=kv)
    voltage = kv * target  # the feedforward of the paper's model: no K_s
    return max(voltage - ks, 0.0) / kv  # where friction lets the motor settle under it


@exercise(_speed_without_ks_feedforward)
def check_speed_without_ks_feedforward(answer, expected, target, ks, kv):
    """Steady speed of a motor with friction ks fed the frictionless feedforward kv * target.

    Parameters
    ----------
    answer : float or None
        The student's answer: the speed, rad/s (None: not answered yet).
    target : float
        The speed the feedforward is computed for, rad/s.
    ks : float
        Static friction, V.
    kv : float
        Motor velocity constant, V/(rad/s).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return number_feedback(answer, expected, "The model without K_s sends kv * target; friction takes ks of it, so the "
                           "motor settles at (kv * target - ks) / kv, short of the target by ks / kv.",
                           "first the voltage the frictionless feedforward sends, then where that voltage settles with "
                           "friction (the exercise above).",
                           unit=" rad/s", slips=RAD_PER_S,
                           wrong=[(target, "That is the target; friction takes part of the voltage sent for it."),
                                  (target - ks, "That takes K_s, in volts, away from a speed in rad/s: friction "
                                                "takes ks volts, and a volt is worth 1 / kv rad/s of speed."),
                                  (kv * target - ks, "That is the voltage left after friction, in V: the question "
                                                     "asks for the speed it settles at."),
                                  ((kv * target + ks) / kv, "Friction takes volts away from the motion, it does "
                                                            "not add them.")])
