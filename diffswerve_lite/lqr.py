"""Bryson's rule (eq. 31) and the discrete LQR (eq. 30), paper section 4.2."""

from __future__ import annotations

import math
import warnings

import control
import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike
from scipy.linalg import fractional_matrix_power

from . import _checks
from .analysis import is_stabilizable
from .model import discretize
from .printing import matrix_text


def bryson(max_values: ArrayLike, name: str = "max_values") -> np.ndarray:
    """Diagonal weight matrix diag(1 / max_i^2) (eq. 31); an infinite tolerance gets weight 0.

    Parameters
    ----------
    max_values : array_like
        The tolerances, 1-D, each positive (inf allowed: that state or input is not penalized),
        in the units of its state or input.
    name : str
        The parameter's name in an error message (``LQR`` passes "x_max" and "u_max").

    Returns
    -------
    numpy.ndarray
        The diagonal weight matrix, (len(max_values), len(max_values)).

    Raises
    ------
    ValueError
        If max_values is not a non-empty 1-D list of positive tolerances, or 1/max^2 leaves
        the float range.
    """
    values = _checks.float_array(max_values, name)
    if values.ndim != 1 or values.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D list of tolerances, got shape {values.shape}")
    if np.isnan(values).any() or (values <= 0.0).any():
        raise ValueError(f"{name} must hold only positive tolerances (inf allowed), got {values}")
    _checks.squarable(values, name, "the weight 1/max^2")
    return np.diag(1.0 / values**2)  # 1/inf^2 = 0: that state or input is not penalized


MAX_REFINEMENT = 1e-5  # relative: a Newton step larger than this is not a correction of rounding


def refine_gain(K: np.ndarray, S: np.ndarray, A_d: np.ndarray, B_d: np.ndarray, Q: np.ndarray,
                R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One Newton (Kleinman policy-iteration) step on the discrete Riccati equation.

    S is the cost of K, S = (A - BK)' S (A - BK) + Q + K'RK, then K <- (R + B'SB)^-1 B'SA.

    Written out because scipy's solve_discrete_are (behind python-control's dlqr) can leave K a
    relative 1e-7 from optimal on designs whose weights are far apart; the step converges
    quadratically, so one brings it to about 1e-11 (tests/test_wpilib_crosscheck.py).

    Parameters
    ----------
    K : numpy.ndarray
        The gain to refine, (m, n) (dlqr's).
    S : numpy.ndarray
        Its Riccati solution, (n, n).
    A_d, B_d : numpy.ndarray
        The sampled plant, (n, n) and (n, m).
    Q, R : numpy.ndarray
        The state and input weights, (n, n) and (m, m) (eq. 30).

    Returns
    -------
    K : numpy.ndarray
        The refined gain; K as given where A - BK keeps a pole on the unit circle, or where
        the step is no correction of rounding (larger than ``MAX_REFINEMENT``, relative).
    S : numpy.ndarray
        The cost of that gain (S as given where K is).
    """
    closed = A_d - B_d @ K
    if np.abs(np.linalg.eigvals(closed)).max() >= 1.0 - 1e-12:
        return K, S  # a mode the weights leave alone (a zero weight on a pole at z = 1): no finite cost
    # The step is a correction of about dlqr's error (1e-7 relative at worst): where the Lyapunov solve is
    # too ill-conditioned to give one (poles whose products are near 1), keep dlqr's answer, silently.
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        try:
            S_K = scipy.linalg.solve_discrete_lyapunov(closed.T, Q + K.T @ R @ K)
            K_new = np.linalg.solve(R + B_d.T @ S_K @ B_d, B_d.T @ S_K @ A_d)
        except (np.linalg.LinAlgError, ValueError):
            return K, S
    if not np.isfinite(K_new).all() or np.abs(K_new - K).max() > MAX_REFINEMENT * np.abs(K).max():
        return K, S
    return K_new, (S_K + S_K.T) / 2


class LQR(_checks.Fixed):
    """WPILib's LinearQuadraticRegulator: K from the discrete algebraic Riccati equation.

    The plant is discretized with a zero-order hold first; the weights are Bryson's
    (``bryson``, eq. 31) and K = (B'SB + R)^-1 B'SA (eq. 30).

    Parameters
    ----------
    plant : control.StateSpace
        The continuous plant (``plant_model``).
    x_max : array_like
        The state error you accept, per state (rad/s, rad/s, rad); inf = don't care.
    u_max : array_like
        The control effort you accept, per input (volts); must be finite.
    dt : float
        The loop period in seconds.

    Raises
    ------
    ValueError
        If a tolerance is not positive or has the wrong length, the plant (or its samples at
        this dt) is not stabilizable, or the Riccati equation has no numerical solution.
    """

    def __init__(self, plant: control.StateSpace, x_max: ArrayLike, u_max: ArrayLike, dt: float) -> None:
        sampled = discretize(plant, dt)
        A_d, B_d = np.asarray(sampled.A, float), np.asarray(sampled.B, float)
        n, m = B_d.shape
        x_max = _checks.vector(x_max, "x_max", n, allow_inf=True)
        u_max = _checks.vector(u_max, "u_max", m)
        Q, R = bryson(x_max, "x_max"), bryson(u_max, "u_max")
        if not is_stabilizable(A_d, B_d):
            if is_stabilizable(np.asarray(plant.A, float), np.asarray(plant.B, float), discrete=False):
                # The plant is fine; its samples are not: B_d = integral of e^(A s) B ds underflows.
                raise ValueError(f"dt = {dt} s is too small for this plant: the sampled B_d (about B dt) "
                                 f"is too small for any input to move a mode (the plant itself is stabilizable)")
            raise ValueError("plant must be stabilizable: a mode outside the unit circle cannot be "
                             "moved by the inputs (for plant_model: is turn_ratio 0?)")
        # python-control's dlqr solves the DARE and returns K = (B'SB + R)^-1 B'SA.
        cause = (f"x_max = {x_max.tolist()}, u_max = {u_max.tolist()} and dt = {dt} s make the Riccati "
                 f"equation numerically unsolvable (weights too far apart, or dt too small or too large?)")
        try:
            with np.errstate(all="ignore"):  # a failure is refused just below, with its cause
                K, S, _ = control.dlqr(A_d, B_d, Q, R)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError, control.ControlArgument) as error:
            raise ValueError(f"the LQR has no solution: {cause} ({error})") from None
        _checks.finite_result(K, "the LQR gain K", cause)
        K, S = refine_gain(np.asarray(K, float), np.asarray(S, float), A_d, B_d, Q, R)
        _checks.finite_result(K, "the LQR gain K", cause)
        _checks.finite_result(S, "the Riccati solution S", cause)
        self.dt, self.A_d, self.B_d, self.Q, self.R = float(dt), A_d, B_d, Q, R
        self._K, self.S = _checks.read_only(K), S
        self.u = np.zeros(m)

    _FIXED = frozenset({"dt", "A_d", "B_d", "Q", "R", "S"})

    @property
    def K(self) -> np.ndarray:
        """The gain, (inputs, states), read-only: u = K (r - x).

        It can be set (a gain computed elsewhere, such as WPILib's) to an array of the same shape
        and finite entries, stored as a read-only copy; ``latency_compensate`` changes it.
        """
        return self._K

    @K.setter
    def K(self, value: ArrayLike) -> None:
        K = _checks.float_array(value, "K")
        if K.shape != self._K.shape:
            raise ValueError(f"K must have shape {self._K.shape} (inputs, states), got shape {K.shape}")
        if not np.isfinite(K).all():
            raise ValueError("K must hold only finite numbers")
        self._K = _checks.read_only(K)

    @property
    def closed_loop_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A_d - B_d K (inside the unit circle for a stabilizing K)."""
        return np.linalg.eigvals(self.A_d - self.B_d @ self.K)

    @property
    def time_constants(self) -> np.ndarray:
        """Closed-loop time constants in seconds, tau = -dt / ln|z|.

        0 for a pole at z = 0, and +inf for a pole on (or, by rounding, just outside) the unit
        circle, which never decays: a state the design does not control, such as theta with an
        infinite tolerance.
        """
        z = np.abs(self.closed_loop_eigenvalues)
        inside = (z > 0) & (z < 1)
        with np.errstate(divide="ignore"):
            tau = -self.dt / np.log(np.where(inside, z, 0.5))
        return np.where(inside, tau, np.where(z == 0, 0.0, math.inf))

    def reset(self) -> None:
        """Zero the last computed input ``u`` (WPILib's reset)."""
        self.u = np.zeros(self.K.shape[0])

    def calculate(self, x: ArrayLike, r: ArrayLike) -> np.ndarray:
        """u = K (r - x) in volts; x is one state (3,) or trials as columns (3, trials).

        Parameters
        ----------
        x : array_like
            The state (or its estimate), rad/s, rad/s, rad: (3,), or (3, trials).
        r : array_like
            The reference, (3,).

        Returns
        -------
        numpy.ndarray
            u, V per motor: (2,), or (2, trials). Also kept as ``u``.

        Raises
        ------
        ValueError
            If x or r has the wrong shape, or u is not finite.
        """
        x = _checks.batch(x, "x", self.K.shape[1])
        r = _checks.vector(r, "r", self.K.shape[1])
        u = self.K.dot(_checks.column_like(r, x) - x)  # .dot: @, faster on tiny arrays
        if not _checks.all_finite(u):
            raise ValueError("the LQR input is not finite: x and r are too large")
        self.u = u
        return u

    def _calculate(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        """``calculate`` without its checks, for StateSpaceLoop, which checks x and r where they come in."""
        self.u = self.K.dot(_checks.column_like(r, x) - x)
        return self.u

    def __repr__(self) -> str:
        return (f"LQR(dt={self.dt:g} s, Q diagonal {matrix_text(np.diag(self.Q), 0)}, "
                f"R diagonal {matrix_text(np.diag(self.R), 0)},\n  K =\n{matrix_text(self.K)})")

    def latency_compensate(self, delay: float) -> None:
        """WPILib's latency compensation: K <- K (A_d - B_d K)^(delay/dt).

        For a measurement that is ``delay`` seconds old. A whole number of loop periods is a
        matrix power; a fraction of one needs a real fractional power of A_d - B_d K.

        Parameters
        ----------
        delay : float
            How old each measurement is, s (zero or positive, at most 1e9 loop periods).

        Raises
        ------
        ValueError
            If delay is negative, too long, or not a whole number of periods while A_d - B_d K
            has a negative real eigenvalue (its fractional power is not a real matrix); K is
            then unchanged.
        """
        delay = _checks.finite_scalar(delay, "delay")
        if delay < 0.0:
            raise ValueError(f"delay must be zero or positive, got {delay}")
        closed = self.A_d - self.B_d @ self.K
        steps = delay / self.dt
        if not steps <= 1e9:
            raise ValueError(f"delay must be at most 1e9 loop periods of dt = {self.dt} s, got {delay} s")
        if abs(steps - round(steps)) <= 1e-9 * max(1.0, steps):  # whole samples: a matrix power
            power = np.linalg.matrix_power(closed, int(round(steps)))
        else:
            # A real matrix with a negative real eigenvalue has no real fractional power (the
            # power of that eigenvalue is complex). Taking the real part gives a matrix that is
            # no power of it at all, and WPILib's Eigen MatrixPower returns yet another one
            # (tests/test_latency.py): refuse instead of returning either.
            eig = np.linalg.eigvals(closed)
            negative = eig[(eig.real < 0) & (np.abs(eig.imag) <= 1e-9 * np.abs(eig))]
            if negative.size:
                raise ValueError(
                    f"delay = {delay} s is {steps:.4g} loop periods, not a whole number, and the closed loop "
                    f"A_d - B_d K has a negative real eigenvalue ({negative.real.min():.4g}): its fractional "
                    f"power is not a real matrix. Use a delay that is a multiple of dt = {self.dt} s.")
            power = fractional_matrix_power(closed, steps)
            if np.abs(np.imag(power)).max() > 1e-9 * max(1.0, np.abs(power).max()):
                raise ValueError(f"delay = {delay} s: the fractional power of A_d - B_d K is not real")
            power = np.real(power)
        K = self.K @ power
        _checks.finite_result(K, "the latency-compensated K", f"delay = {delay} s")
        self._K = _checks.read_only(K)
