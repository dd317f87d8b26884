"""The Kalman filter of paper section 4.3, as WPILib's KalmanFilter."""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from . import _checks
from .analysis import is_detectable
from .model import discretize
from .printing import matrix_text


def _covariance(M: np.ndarray, name: str) -> np.ndarray:
    """Refuse a matrix that is no covariance: not symmetric, or with a negative eigenvalue."""
    scale = float(np.abs(M).max())
    if np.abs(M - M.T).max() > 1e-9 * scale:
        raise ValueError(f"{name} must be symmetric (a covariance)")
    if scale > 0.0 and np.linalg.eigvalsh(M / scale).min() < -1e-9:
        raise ValueError(f"{name} must be positive semidefinite (a covariance): it has a negative eigenvalue")
    return M


def discretize_aq(A: ArrayLike, Q: ArrayLike, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Van Loan's method: A_d = e^(A dt) and Q_d = integral of e^(A s) Q e^(A' s) ds over dt.

    python-control has no process-noise discretization, so this is written out with
    scipy's expm, the same way as WPILib's DiscretizeAQ.

    Parameters
    ----------
    A : array_like
        The continuous system matrix, (n, n).
    Q : array_like
        The continuous process-noise covariance, (n, n): symmetric, positive semidefinite.
    dt : float
        The sample period, s.

    Returns
    -------
    A_d : numpy.ndarray
        e^(A dt), (n, n).
    Q_d : numpy.ndarray
        The sampled process-noise covariance, (n, n), symmetric.

    Raises
    ------
    ValueError
        If A is not square, Q is no covariance of A's size, dt is not positive, or e^(A dt)
        overflows.
    """
    A = _checks.square_matrix(A, "A")
    Q = _covariance(_checks.square_matrix(Q, "Q", A.shape[0]), "Q")
    dt = _checks.positive_scalar(dt, "dt")
    n = A.shape[0]
    with np.errstate(all="ignore"):  # an overflow is refused just below, with its cause
        M = np.block([[-A, Q], [np.zeros((n, n)), A.T]]) * dt
        phi = scipy.linalg.expm(M)
        A_d = phi[n:, n:].T
        Q_d = A_d @ phi[:n, n:]
    cause = f"dt = {dt} s is too large for A and Q (e^(A dt) overflows)"
    _checks.finite_result(A_d, "the sampled A_d", cause)
    _checks.finite_result(Q_d, "the sampled Q_d", cause)
    return A_d, (Q_d + Q_d.T) / 2  # symmetrize away rounding


def discretize_r(R: ArrayLike, dt: float) -> np.ndarray:
    """Measurement covariance of a sampled sensor, R_d = R / dt (WPILib's DiscretizeR).

    Parameters
    ----------
    R : array_like
        The continuous measurement-noise covariance, (p, p): symmetric, positive semidefinite.
    dt : float
        The sample period, s.

    Returns
    -------
    numpy.ndarray
        R_d = R / dt, (p, p).

    Raises
    ------
    ValueError
        If R is no covariance, dt is not positive, or R / dt overflows.
    """
    R = _covariance(_checks.square_matrix(R, "R"), "R")
    dt = _checks.positive_scalar(dt, "dt")
    with np.errstate(over="ignore"):  # an overflow is refused just below, with its cause
        R_d = R / dt
    return _checks.finite_result(R_d, "R_d = R / dt", f"dt = {dt} s is too small for R")


class KalmanFilter(_checks.Fixed):
    """WPILib's KalmanFilter: time-varying covariance P, started at its steady state.

    ``K`` is the steady-state gain in filter (a-posteriori) form,
    x_hat+ = x_hat- + K (y - C x_hat- - D u). python-control's ``dlqe`` returns the
    predictor-form gain L = A_d K instead (kept as ``predictor_gain``); WPILib uses K.

    The estimate is one state, shape (3,), or several trials side by side as columns,
    shape (3, trials), just as WPILib holds a state as a column vector. P is shared.

    ``xhat`` and ``P`` are WPILib's getters and setters (``xhat()``/``setXhat``, ``P()``/``setP``;
    also ``set_xhat`` and ``set_p``): reading gives a copy, setting checks and copies the value, so
    no array is ever shared with the caller. A P that is set is used by the next ``correct``, which
    then computes its gain from P, as WPILib's does every time; only while P is the steady-state
    one does ``correct`` use the precomputed ``K`` (the same numbers). The matrices the filter is
    built from (``A_d``, ``K``, ``P_prior``, ...) are read-only.

    Parameters
    ----------
    plant : control.StateSpace
        The continuous plant (``plant_model``, or ``augment_with_input_error`` of it); it is
        sampled with a zero-order hold.
    state_std : array_like
        Continuous process noise standard deviations, one per state (positive).
    meas_std : array_like
        Continuous measurement noise standard deviations, one per output (positive).
    dt : float
        The loop period, s.

    Raises
    ------
    ValueError
        If a standard deviation is not positive or has the wrong length, dt is not positive,
        the plant is not detectable, R_d underflows, or the filter's Riccati equation has no
        numerical solution.
    TypeError
        If plant is not a control.StateSpace (a discrete one is a ValueError).
    """

    # Fixed at construction, arrays read-only (WPILib's filter sets only P and x_hat: set_p, set_xhat).
    _FIXED = frozenset({"dt", "A_d", "B_d", "C", "D", "has_feedthrough", "Q_c", "R_c", "Q_d", "R_d",
                        "predictor_gain", "P_prior", "K", "P_posterior"})

    def __init__(self, plant: control.StateSpace, state_std: ArrayLike, meas_std: ArrayLike, dt: float) -> None:
        plant = _checks.continuous_plant(plant)
        dt = _checks.positive_scalar(dt, "dt")
        n, p = plant.nstates, plant.noutputs
        state_std = _checks.squarable(_checks.positive_vector(state_std, "state_std", n), "state_std",
                                      "the variance std^2")
        meas_std = _checks.squarable(_checks.positive_vector(meas_std, "meas_std", p), "meas_std",
                                     "the variance std^2")
        sampled = discretize(plant, dt)
        self.dt = dt
        self.A_d, self.B_d = np.asarray(sampled.A, float), np.asarray(sampled.B, float)
        self.C, self.D = np.asarray(plant.C, float), np.asarray(plant.D, float)
        self.has_feedthrough = bool(self.D.any())
        self.Q_c, self.R_c = np.diag(state_std**2), np.diag(meas_std**2)
        _, self.Q_d = discretize_aq(plant.A, self.Q_c, dt)
        self.R_d = discretize_r(self.R_c, dt)
        if not is_detectable(self.A_d, self.C):
            raise ValueError("plant must be detectable: a mode outside the unit circle does not "
                             "show in the measured outputs (check plant.C)")
        # WPILib refuses a measurement covariance that is not positive definite; R_d is diagonal.
        if not (np.diag(self.R_d) >= np.finfo(float).tiny).all():
            raise ValueError(f"meas_std = {meas_std} and dt = {dt} s make R_d = meas_std^2 / dt underflow to 0")
        cause = (f"state_std = {state_std.tolist()}, meas_std = {meas_std.tolist()} and dt = {dt} s make the "
                 f"filter's Riccati equation numerically unsolvable (noise levels too far apart, or dt too "
                 f"small or too large?)")
        # dlqe solves the filter's DARE; its P is the steady-state a-priori covariance.
        try:
            with np.errstate(all="ignore"):  # a failure is refused just below, with its cause
                self.predictor_gain, P, _ = control.dlqe(self.A_d, np.eye(n), self.C, self.Q_d, self.R_d)
                self.P_prior = np.asarray(P, float)
                self.K = self._gain(self.P_prior)
                self.P_posterior = self._corrected(self.P_prior, self.K)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError, control.ControlArgument) as error:
            raise ValueError(f"the Kalman filter has no solution: {cause} ({error})") from None
        for name in ("predictor_gain", "P_prior", "K", "P_posterior"):
            _checks.finite_result(getattr(self, name), f"the Kalman filter's {name}", cause)
        for name in ("A_d", "B_d", "C", "D", "Q_c", "R_c", "Q_d", "R_d", "predictor_gain", "P_prior", "K",
                     "P_posterior"):  # the model and its steady state: read-only, never changed in place
            getattr(self, name).setflags(write=False)
        self.reset()

    def _gain(self, P) -> np.ndarray:
        S = self.C @ P @ self.C.T + self.R_d
        return np.linalg.solve(S.T, self.C @ P.T).T  # K = P C' S^-1

    def _corrected(self, P, K) -> np.ndarray:
        I_KC = np.eye(P.shape[0]) - K @ self.C
        return I_KC @ P @ I_KC.T + K @ self.R_d @ K.T  # Joseph form, as WPILib

    def reset(self, x0: ArrayLike | None = None) -> None:
        """Estimate x0 (zeros if None; (3, trials) for trials) and P back to steady state.

        Parameters
        ----------
        x0 : array_like, optional
            The estimate to start from, (3,) or (3, trials); zeros when None.
        """
        n = self.A_d.shape[0]
        self._xhat = np.zeros(n) if x0 is None else _checks.batch(x0, "x0", n)  # a new array
        self._P = self.P_prior
        self._steady = "prior"  # P is P_prior, P_posterior or neither (None)

    @property
    def xhat(self) -> np.ndarray:
        """A copy of the estimate, (3,) or (3, trials) (WPILib's xhat())."""
        return self._xhat.copy()

    @xhat.setter
    def xhat(self, value: ArrayLike) -> None:
        self._xhat = _checks.batch(value, "xhat", self.A_d.shape[0])  # checked and copied

    def set_xhat(self, xhat: ArrayLike) -> None:
        """WPILib's setXhat: the estimate from now on, (3,) or (3, trials), copied.

        Parameters
        ----------
        xhat : array_like
            The estimate, (3,) or (3, trials).
        """
        self.xhat = xhat

    @property
    def P(self) -> np.ndarray:
        """A copy of the error covariance (WPILib's P())."""
        return self._P.copy()

    @P.setter
    def P(self, value: ArrayLike) -> None:
        n = self.A_d.shape[0]
        P = _checks.moderate_array(value, "P")  # a new array
        if P.shape != (n, n):
            raise ValueError(f"P must have shape ({n}, {n}), got shape {P.shape}")
        self._P = _covariance(P, "P")
        # The precomputed gain only while P is the steady state itself.
        self._steady = ("prior" if np.array_equal(P, self.P_prior) else
                        "posterior" if np.array_equal(P, self.P_posterior) else None)

    def set_p(self, P: ArrayLike) -> None:
        """WPILib's setP: the error covariance from now on, copied; the next correct uses it.

        Parameters
        ----------
        P : array_like
            The error covariance, (n, n): symmetric, positive semidefinite.

        Raises
        ------
        ValueError
            If P has the wrong shape or is no covariance.
        """
        self.P = P

    @property
    def trials(self) -> int:
        """How many estimates are held side by side (columns of ``xhat``); 1 for a (3,) estimate."""
        return self._xhat.shape[1] if self._xhat.ndim == 2 else 1

    def __repr__(self) -> str:
        state_std, meas_std = (matrix_text(np.sqrt(np.diag(M)), 0) for M in (self.Q_c, self.R_c))
        return (f"KalmanFilter(dt={self.dt:g} s, {self.A_d.shape[0]} states, {self.C.shape[0]} outputs, "
                f"state_std {state_std}, meas_std {meas_std},\n  steady-state K =\n{matrix_text(self.K)})")

    def predict(self, u: ArrayLike) -> None:
        """Project the estimate and P one dt forward under input u (volts).

        Parameters
        ----------
        u : array_like
            The input applied over the next period, V per motor: (2,), or (2, trials).

        Raises
        ------
        ValueError
            If u has the wrong shape or the predicted estimate is not finite (the estimate is
            then unchanged).
        """
        u = _checks.batch(u, "u", self.B_d.shape[1], _checks.columns_of(self._xhat))
        xhat = self._predicted(u)
        if not _checks.all_finite(xhat):
            raise ValueError("the predicted estimate is not finite: u or the estimate is too large")
        self._advance(xhat)

    def correct(self, u: ArrayLike, y: ArrayLike) -> None:
        """Fuse measurement y (volts of input u were applied meanwhile).

        Parameters
        ----------
        u : array_like
            The input applied, V per motor: (2,), or (2, trials).
        y : array_like
            The measurement, one per output (rad/s, rad/s, rad): (3,), or (3, trials).

        Raises
        ------
        ValueError
            If u or y has the wrong shape or the corrected estimate is not finite (the estimate
            is then unchanged).
        """
        columns = _checks.columns_of(self._xhat)
        u = _checks.batch(u, "u", self.B_d.shape[1], columns)
        y = _checks.batch(y, "y", self.C.shape[0], columns)
        xhat, P = self._corrected_estimate(u, y)
        if not _checks.all_finite(xhat):
            raise ValueError("the corrected estimate is not finite: y or the estimate is too large")
        self._fuse(xhat, P)

    # The unchecked steps, for StateSpaceLoop, which checks u and y where they come in.
    def _predict(self, u: np.ndarray) -> None:
        self._advance(self._predicted(u))

    def _correct(self, u: np.ndarray, y: np.ndarray) -> None:
        self._fuse(*self._corrected_estimate(u, y))

    def _predicted(self, u: np.ndarray) -> np.ndarray:
        # ndarray.dot is the same product as @, about twice as fast on 3-element arrays.
        return self.A_d.dot(self._xhat) + _checks.column_like(self.B_d.dot(u), self._xhat)

    def _advance(self, xhat: np.ndarray) -> None:
        self._xhat = xhat
        if self._steady == "posterior":
            # At steady state A P+ A' + Q = P_prior (the DARE): skip the arithmetic.
            self._P, self._steady = self.P_prior, "prior"
        else:
            self._P, self._steady = self.A_d @ self._P @ self.A_d.T + self.Q_d, None

    def _corrected_estimate(self, u: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self._steady == "prior":
            K, P = self.K, self.P_posterior  # the same numbers, already computed
        else:  # WPILib's correct: the gain from the current P
            K = self._gain(self._P)
            P = self._corrected(self._P, K)
        innovation = _checks.column_like(y, self._xhat) - self.C.dot(self._xhat)
        if self.has_feedthrough:
            innovation = innovation - _checks.column_like(self.D.dot(u), self._xhat)
        return self._xhat + K.dot(innovation), P

    def _fuse(self, xhat: np.ndarray, P: np.ndarray) -> None:
        self._xhat = xhat
        self._P, self._steady = P, ("posterior" if self._steady == "prior" else None)
