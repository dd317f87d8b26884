"""The "Try it" checkers of notebook 11: where the constants come from (12.2 reads each mode with ``mode_named``)."""

from __future__ import annotations

import math
import re

from ..model import ModuleConstants
from .feedback import Feedback, ParameterError, as_written, exercise, number_feedback, read_number

KV_TOLERANCE = 0.02  # of K_v: a fit of noisy data, not a formula (notebook 11's fit is within 0.03 %)


def _quasistatic_kv(team: str = "another team"):
    from ..sysid import EXAMPLE_TEAMS
    if team not in EXAMPLE_TEAMS:
        raise ParameterError(f"team must be one of {sorted(EXAMPLE_TEAMS)}, got {team!r}")
    return EXAMPLE_TEAMS[team]["kv"] * 2 * math.pi  # V/(rot/s): the log is in rotations, as SysIdRoutine logs


@exercise(_quasistatic_kv)
def check_quasistatic_kv(answer, expected, team):
    """K_v in V/(rot/s) fitted from a quasistatic ramp of ``ds.sysid.example_recording(team)``.

    Within 2 %: a fit of noisy data, not a formula.

    Parameters
    ----------
    answer : float or None
        The student's answer: K_v, V/(rot/s) (None: not answered yet).
    team : str
        A key of ``sysid.EXAMPLE_TEAMS``.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    value, refused = read_number(answer)
    # The notebook's own module (the paper's K_v, in V/(rot/s)), printed in notebook 11: another module's
    own = ModuleConstants().kv * 2 * math.pi
    if not refused and math.isclose(value, own, rel_tol=KV_TOLERANCE / 4) and not math.isclose(
            own, expected, rel_tol=KV_TOLERANCE):
        return Feedback(False, f"Not yet: you gave {as_written(value, 4)} V/(rot/s), the K_v of the module notebook 11 "
                               "fitted, not this team's. Hint: fit a straight line to this team's ramp_V against "
                               "ramp_v (np.polyfit(v, V, 1)) and take its slope.")
    # V / v at one point (6 % high in notebook 11) or mean V over mean v (12 %): K_s counted as K_v
    if not refused and expected * (1 + KV_TOLERANCE) < value < expected * 1.5:
        return Feedback(False, f"Not yet: you gave {as_written(value, 4)} V/(rot/s), more than the slope. V / v "
                               "counts the friction's volts too: on the ramp V = K_s + K_v v, so V / v = K_v + "
                               "K_s / v. Hint: fit a straight line to V against v (np.polyfit(v, V, 1)) and take "
                               "its slope.")
    return number_feedback(answer, expected, "On a slow ramp the acceleration is almost 0, so V = K_s + K_v v: K_v is "
                           "the slope of V against v.",
                           "on a slow ramp a is almost 0: fit a straight line to V against v (np.polyfit(v, V, 1)); "
                           "which coefficient is the slope?", unit=" V/(rot/s)", rel=KV_TOLERANCE,
                           slips=((1 / (2 * math.pi), "V/(rad/s), but the log is in rotations"),))


MODES = ("common", "differential")


def mode_named(answer: object) -> str | None:
    """The mode an answer names, "common" or "differential", or None if it names neither (or both).

    Case, an article and the word "mode" do not matter: "Differential", "the differential mode" and
    "common-mode" each name one mode.

    Parameters
    ----------
    answer : object
        The student's answer.

    Returns
    -------
    str or None
        The mode named, or None.
    """
    if not isinstance(answer, str):
        return None
    words = re.sub(r"[-_]", " ", re.sub(r"[\"'`]", "", answer.lower())).strip(" \t\n.!,;:").split()
    if words and words[0] in ("the", "a"):
        words = words[1:]
    if words and words[-1] in ("mode", "modes"):  # "mode's" without its apostrophe
        words = words[:-1]
    return words[0] if len(words) == 1 and words[0] in MODES else None


def _sysid_mode(v_top: float = -5.0, v_bottom: float = -5.0):
    if v_top == 0 or v_bottom == 0:  # not the product: 1e-200 * 1e-200 is 0 too
        name = "v_top" if v_top == 0 else "v_bottom"
        raise ParameterError(f"{name} must not be 0 V: with one motor at 0 V both modes move, so such a test "
                             "identifies neither")
    return "common" if (v_top > 0) == (v_bottom > 0) else "differential"


@exercise(_sysid_mode)
def check_sysid_mode(answer, expected, v_top, v_bottom):
    """Which mode ("common" or "differential") a SysId test with these two motor voltages identifies.

    Parameters
    ----------
    answer : str or None
        The student's answer: "common" or "differential" (None: not answered yet).
    v_top : float
        The top motor's voltage, V.
    v_bottom : float
        The bottom motor's voltage, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    mode = mode_named(answer)
    if mode is None:
        return Feedback(False, f"Not yet: the answer is one of two words, \"common\" or \"differential\"; you gave "
                               f"{answer!r}.")
    if mode == expected:
        return Feedback(True, f"Correct. V_top = {v_top:g} V and V_bottom = {v_bottom:g} V: split into (V_t + V_b)/2 "
                              "and (V_t - V_b)/2, only one mode gets a voltage, so only it moves and the fit gives "
                              "its K_a.")
    return Feedback(False, "Not yet: split the two voltages into (V_t + V_b)/2 and (V_t - V_b)/2; the mode "
                           "whose voltage is not zero is the one that moves.")
