"""The "Try it" checkers of notebook 08: robustness (the input-error state)."""

from __future__ import annotations

import functools

import numpy as np

from ..model import ModuleConstants
from ..printing import fmt
from .feedback import ParameterError, array_feedback, exercise, number_feedback


def _input_error_volts(factor: float = 0.9, wheel_speed: float = 200.0):
    kv = ModuleConstants().kv
    return np.array([-(factor - 1.0) * kv * wheel_speed, (factor - 1.0) * kv * wheel_speed])


@exercise(_input_error_volts)
def check_input_error_volts(answer, expected, factor, wheel_speed):
    """The input error [e_top, e_bottom] in volts that a kv off by ``factor`` looks like at speed w.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: [e_top, e_bottom], V (None: not answered yet).
    factor : float
        The true kv / the model's kv.
    wheel_speed : float
        The wheel's motor speed w, rad/s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return array_feedback(answer, expected, f"The true back-EMF is {factor:g} kv v, the model's kv v, so e = "
                          f"-({factor:g} - 1) kv v on each motor: {fmt(abs(factor - 1) * 100, 0)} % of kv v, "
                          f"{'along' if factor < 1 else 'against'} each motor's motion.",
                          "write eq. 6 with the true kv and move the difference to the input side: x_dot = Ax + "
                          "B(u + e).",
                          rtol=1e-2, names=("e_top", "e_bottom"),
                          zero=f"no error on either motor would mean the model's kv is the true one; here the true kv "
                               f"is {factor:g} times it.",
                          wrong=[(-expected, "The signs are the wrong way round. A true kv that is "
                                  f"{'lower' if factor < 1 else 'higher'} than the model's means a "
                                  f"{'smaller' if factor < 1 else 'larger'} back-EMF: does the motor then act as if it "
                                  "got volts along its motion, or against it?")])


@functools.lru_cache(maxsize=16)
def _worst_radius(design, points: int) -> float:
    # Cached: the printed-number tests try many answers against one checker (Design is frozen, so hashable).
    from ..robust import robust_stability
    return robust_stability(ModuleConstants(), design, points=points).worst_radius


def _choice_designs(velocity_meas_std: float, velocity_tolerance: float):
    from ..design import IMPROVED_DESIGN  # the lead may retune it: the checker reads it when it checks
    a = IMPROVED_DESIGN.replace(meas_std=(velocity_meas_std, velocity_meas_std, IMPROVED_DESIGN.meas_std[2]))
    b = IMPROVED_DESIGN.replace(x_max=(velocity_tolerance, velocity_tolerance, IMPROVED_DESIGN.x_max[2]))
    return a, b


def _robust_choice(velocity_meas_std: float = 0.3, velocity_tolerance: float = 0.1):
    radii = [_worst_radius(design, 4) for design in _choice_designs(velocity_meas_std, velocity_tolerance)]
    stable = [r for r in radii if r < 1.0]
    if not stable:
        raise ParameterError("neither candidate is stable over the set: there is nothing to ship")
    return min(stable)


@exercise(_robust_choice)
def check_robust_choice(answer, expected, velocity_meas_std, velocity_tolerance):
    """The worst spectral radius over ds.UNCERTAINTY of the candidate one should ship (08.2).

    A choice between two retunes of the shipped design with a reason: A trusts the velocity
    measurements more (``meas_std`` velocity entries ``velocity_meas_std``), B tightens the LQR's
    velocity tolerances (``x_max`` velocity entries ``velocity_tolerance``). Ship the one that
    is stable on the whole grid (``robust_stability(..., points=4)``), the smaller radius if both.

    Parameters
    ----------
    answer : float or None
        The student's answer: that candidate's worst radius (None: not answered yet).
    velocity_meas_std : float
        Candidate A's velocity measurement noise, rad/s per sqrt(s).
    velocity_tolerance : float
        Candidate B's velocity tolerance, rad/s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    from ..design import IMPROVED_DESIGN
    a, b = _choice_designs(velocity_meas_std, velocity_tolerance)
    radii = {"A": _worst_radius(a, 4), "B": _worst_radius(b, 4)}
    other = max(radii, key=radii.get)
    return number_feedback(answer, expected, "Below 1 on every plant of the grid: that candidate can be shipped. "
                                             "The other trades gain margin for speed, as section 2 showed.",
                           "build both candidates with .replace, compute each one's worst radius over the set "
                           "(ds.robust_stability(constants, design, points=4).worst_radius), and ship the one "
                           "that is stable everywhere.",
                           rel=1e-4,  # the radius on the model alone is within 0.1 % of the worst over the set
                           # (so it is no wrong method this number can tell apart, and no message shows it)
                           wrong=[(radii[other], f"That is candidate {other}'s worst radius: is it below 1 on every "
                                                 "plant of the set?"),
                                  (_worst_radius(IMPROVED_DESIGN, 4), "That is the shipped design itself: retune it "
                                                                      "first, as each candidate says.")])
