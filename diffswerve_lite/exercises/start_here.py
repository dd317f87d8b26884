"""The "Try it" checkers of notebook 00: the pseudoinverse of B."""

from __future__ import annotations

import numpy as np

from ..model import ModuleConstants, plant_model
from .feedback import array_feedback, exercise


def _pseudoinverse(ka: float = 0.0025):
    return np.linalg.pinv(np.asarray(plant_model(ModuleConstants(ka=ka)).B, float))


@exercise(_pseudoinverse)
def check_pseudoinverse(answer, expected, ka):
    """The Moore-Penrose pseudoinverse B+ of B (eq. 17) for another ka, a 2x3 matrix.

    Parameters
    ----------
    answer : list of list of float or None
        The student's answer: B+, 2x3 (None: not answered yet).
    ka : float
        Motor acceleration constant, V/(rad/s^2).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return array_feedback(answer, expected,
                          "B has independent columns, so B+ = (B^T B)^-1 B^T: 1 over each of B's diagonal entries, "
                          "and a zero column for theta, which no input moves directly.",
                          "B+ has as many rows as B has columns. For a diagonal block, invert each diagonal entry; "
                          "a row of zeros in B becomes a column of zeros in B+.",
                          atol=1e-12, wrong=[(np.asarray(plant_model(ModuleConstants(ka=ka)).B, float).T,
                                              "That is B transposed: B+ undoes B, so its entries are 1 over B's.")])
