"""The "Try it" checkers of notebook 09: latency."""

from __future__ import annotations

import functools
import math

from ..model import plant_model
from .feedback import ParameterError, exercise, number_feedback


def _delay_radius(delay_steps: int = 2):
    from ..design import IMPROVED_DESIGN  # the lead may retune it: the checker reads it when it checks
    from ..latency import delayed_loop_radius
    return delayed_loop_radius(plant_model(), IMPROVED_DESIGN, delay_steps * IMPROVED_DESIGN.dt)


@exercise(_delay_radius)
def check_delay_radius(answer, expected, delay_steps):
    """Spectral radius of the improved loop with a measurement ``delay_steps`` loop periods late.

    Parameters
    ----------
    answer : float or None
        The student's answer: the spectral radius (None: not answered yet).
    delay_steps : int
        The measurement's delay, loop periods.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    one = _delay_radius(1) if delay_steps != 1 else math.nan
    on_time = _delay_radius(0) if delay_steps != 0 else math.nan
    return number_feedback(answer, expected, "Below 1 the loop is stable at this delay; above 1 a mode would "
                                             "grow every "
                           "period.",
                           "the delay is given in seconds: this many loop periods times dt.",
                           wrong=[(one, "That is the radius one period late: this measurement is later."),
                                  (on_time, "That is the radius with the measurement on time, which a "
                                            "delay-aware estimate also gives (it hides the delay): the question "
                                            "asks for the shipped design as it is, with the delay.")])


MAX_DELAY_PERIODS = 24  # the longest delay check_stable_delay_periods searches, loop periods


@functools.lru_cache(maxsize=8)
def _longest_stable(design) -> float | None:
    # Cached: a search over 24 delays takes about two seconds (Design is frozen, so hashable).
    from ..latency import max_stable_delay
    return max_stable_delay(plant_model(), design, max_delay=MAX_DELAY_PERIODS * design.dt)


def _stable_delay_periods(dt: float = 0.004):
    from ..design import IMPROVED_DESIGN  # the lead may retune it: the checker reads it when it checks
    design = IMPROVED_DESIGN.replace(dt=dt)
    longest = _longest_stable(design)
    if longest is None or longest >= MAX_DELAY_PERIODS * dt:
        raise ParameterError(f"with dt = {dt} the longest stable delay is not between 0 and {MAX_DELAY_PERIODS} "
                             "periods")
    return round(longest / dt)


@exercise(_stable_delay_periods)
def check_stable_delay_periods(answer, expected, dt):
    """The most loop periods a measurement may be old, the shipped design redesigned at ``dt`` (09.2).

    A prediction, then a chain: redesign at dt, find the longest stable delay in seconds
    (``max_stable_delay``), and count it in loop periods.

    Parameters
    ----------
    answer : int or None
        The student's answer: loop periods (None: not answered yet).
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    from ..design import IMPROVED_DESIGN
    at_20_ms = _longest_stable(IMPROVED_DESIGN)
    periods_20 = round(at_20_ms / IMPROVED_DESIGN.dt) if at_20_ms is not None else math.nan
    seconds = expected * dt
    wrong = [(seconds, "That is the delay in seconds: the question asks for loop periods of dt.")]
    if periods_20 != expected:
        wrong.append((periods_20, "That is the count at 20 ms: is what the loop tolerates a number of periods, or "
                                  "a time? Redesign at this dt and compute it."))
    same_time = round(at_20_ms / dt) if at_20_ms is not None else math.nan
    if same_time != expected:  # the guess "the same time", or the 20 ms design's delay counted in periods of dt
        wrong.append((same_time, "That is the 20 ms design's tolerated delay counted in periods of dt: a good guess, "
                                 "but the design redesigned at this dt tolerates its own delay. Redesign with "
                                 "replace(dt=...) and compute it, with a max_delay longer than the guess "
                                 "(max_stable_delay answers at most its max_delay)."))
    return number_feedback(answer, expected, "The shipped design tolerates about the same time, not the same count "
                                             "of periods: a faster loop must be checked for the delay in seconds "
                                             "(the robustness notebook's uncertainty set counts only up to one "
                                             "period of delay).",
                           "redesign with ds.IMPROVED_DESIGN.replace(dt=...), ask ds.max_stable_delay (its max_delay "
                           "in seconds) for the longest stable delay, then divide by dt.",
                           digits=0, wrong=wrong)
