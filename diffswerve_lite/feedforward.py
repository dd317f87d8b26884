"""Plant-inversion feedforward, u_k = B_d^+ (r_{k+1} - A_d r_k) (paper eq. 29, section 4.1)."""

from __future__ import annotations

import control
import numpy as np
from numpy.typing import ArrayLike

from . import _checks
from .model import discretize
from .printing import matrix_text


class PlantInversionFeedforward(_checks.Fixed):
    """WPILib's LinearPlantInversionFeedforward for a continuous plant sampled at ``dt``.

    Eq. 29 must use the discrete A_d and B_d of the sampled plant: the paper's A and B are
    continuous and would give wrong voltages.

    Parameters
    ----------
    plant : control.StateSpace
        The continuous plant (``plant_model``); it is sampled with a zero-order hold.
    dt : float
        The loop period, s.

    Raises
    ------
    ValueError
        If dt is so small for this plant that B_d underflows (or the plant or dt is refused
        by ``discretize``).
    """

    # Fixed at construction, arrays read-only (WPILib's feedforward has no setters for them).
    _FIXED = frozenset({"dt", "A_d", "B_d", "B_pinv", "nstates", "ninputs"})

    def __init__(self, plant: control.StateSpace, dt: float) -> None:
        sampled = discretize(plant, dt)
        self.dt = float(dt)
        self.A_d = np.asarray(sampled.A, float)
        self.B_d = np.asarray(sampled.B, float)
        with np.errstate(all="ignore"):  # a B_d that underflows is refused just below, with its cause
            self.B_pinv = np.linalg.pinv(self.B_d)  # Moore-Penrose pseudoinverse B_d^+
        _checks.finite_result(self.B_pinv, "the feedforward's B_d^+",
                              f"dt = {self.dt} s is too small for this plant (B_d underflows)")
        self.nstates, self.ninputs = self.B_d.shape
        self.reset()

    def reset(self, r: ArrayLike | None = None) -> None:
        """Store reference ``r`` (zeros if None) as r_k and zero the last feedforward.

        Parameters
        ----------
        r : array_like, optional
            The reference, (3,): rad/s, rad/s, rad.
        """
        r = np.zeros(self.nstates) if r is None else _checks.vector(r, "r", self.nstates)
        self.r = r
        self.uff = np.zeros(self.ninputs)

    def __repr__(self) -> str:
        return f"PlantInversionFeedforward(dt={self.dt:g} s, B_d^+ =\n{matrix_text(self.B_pinv)})"

    def calculate(self, r_next: ArrayLike, r: ArrayLike | None = None) -> np.ndarray:
        """Feedforward in volts to move from r (default: the stored r_k) to ``r_next``.

        Stores ``r_next`` as the next call's r_k, as WPILib does.

        Parameters
        ----------
        r_next : array_like
            The reference r_{k+1}, (3,): rad/s, rad/s, rad.
        r : array_like, optional
            The reference r_k; the stored one when None.

        Returns
        -------
        numpy.ndarray
            u_ff = B_d^+ (r_{k+1} - A_d r_k), V per motor, (2,) (eq. 29).

        Raises
        ------
        ValueError
            If a reference has the wrong shape or is not finite, or the feedforward is not finite.
        """
        r_next = _checks.vector(r_next, "r_next", self.nstates)
        r = self.r if r is None else _checks.vector(r, "r", self.nstates)
        uff = self.B_pinv.dot(r_next - self.A_d.dot(r))  # .dot: @, faster on tiny arrays
        if not _checks.all_finite(uff):
            raise ValueError(f"the feedforward is not finite: r_next = {r_next} and r = {r} are too large")
        self.uff, self.r = uff, r_next
        return uff

    def _calculate(self, r_next: np.ndarray) -> np.ndarray:
        """``calculate(r_next)`` without its checks, for StateSpaceLoop, which checks r_next where it comes in."""
        self.uff = self.B_pinv.dot(r_next - self.A_d.dot(self.r))
        self.r = r_next
        return self.uff
