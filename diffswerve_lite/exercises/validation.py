"""The "Try it" checkers of notebook 02: controllability and the sampled model."""

from __future__ import annotations

import control
import numpy as np

from ..analysis import controllability_rank
from ..model import discretize, plant_model
from .feedback import Feedback, array_feedback, as_written, exercise, read_number


def _rank_one_motor():
    plant = plant_model()
    return controllability_rank(control.ss(plant.A, np.asarray(plant.B)[:, :1], plant.C, np.zeros((3, 1))))


@exercise(_rank_one_motor)
def check_rank_one_motor(answer, expected):
    """Rank of the controllability matrix when only the top motor has a voltage (B's first column).

    Parameters
    ----------
    answer : int or None
        The student's answer: the rank (None: not answered yet).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    value, refused = read_number(answer)
    if refused:
        return refused
    if value == expected:
        return Feedback(True, "Correct. V_top reaches v_top and, through eq. 12, theta; "
                              "no voltage reaches v_bottom, so one state is out of reach.")
    hints = {3: "Not yet: 3 would mean every state can be reached. Can anything move v_bottom now?",
             1: "Not yet: the rank counts the independent columns of R = [b, Ab, A^2 b], not the inputs. "
                "Write those three columns out.",
             0: "Not yet: b itself is a nonzero column of R, so the rank is at least 1."}
    return Feedback(False, hints.get(value, f"Not yet: you gave {as_written(value, 0)}. The rank is a whole "
                                           "number from 0 to 3: the number of independent columns of R."))


def _real_parts(answer):
    """An answer of complex numbers whose imaginary parts are 0 or rounding (``np.linalg.eigvals`` may
    return complex128 for a real matrix) as its real parts; any other answer as it is."""
    try:
        array = np.asarray(answer)
    except Exception:  # noqa: BLE001 - its __array__ raised: array_feedback says so
        return answer
    if not np.iscomplexobj(array) or array.dtype == object or array.size > 64 or not np.isfinite(array).all():
        return answer
    return array.real if np.all(np.abs(array.imag) <= 1e-9 * np.maximum(1.0, np.abs(array.real))) else answer


def _discrete_eigenvalues(dt: float = 0.01):
    return np.sort(np.linalg.eigvals(discretize(plant_model(), dt).A).real)[::-1]


@exercise(_discrete_eigenvalues)
def check_discrete_eigenvalues(answer, expected, dt):
    """Eigenvalues of A_d = e^(A dt), sorted from largest to smallest.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: the three eigenvalues (None: not answered yet).
    dt : float
        The sample period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    poles = np.sort(np.linalg.eigvals(np.asarray(plant_model().A)).real)[::-1]
    return array_feedback(_real_parts(answer), expected, "Each continuous eigenvalue s maps to z = e^(s dt): "
                          "e^0 = 1 for theta's integrator, and each motor's pole -kv/ka to e^(-kv/ka dt).",
                          "map each eigenvalue of A (notebook 02 "
                          "prints them) with z = e^(lambda dt), then sort from largest to smallest.",
                          wrong=[(poles, "Those are the eigenvalues of A, the continuous model: map each one to the "
                                         "sampled model."),
                                 (1 + poles * dt, "That is 1 + lambda dt, the first two terms of the exponential: use "
                                                  "the exponential itself.")])
