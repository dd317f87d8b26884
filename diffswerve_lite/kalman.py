"""The Kalman filter of paper section 4.3, as WPILib's KalmanFilter."""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg

from . import _checks
from .analysis import is_detectable
from .model import discretize


def discretize_aq(A, Q, dt: float):
    """Van Loan's method: A_d = e^(A dt) and Q_d = integral of e^(A s) Q e^(A' s) ds over dt.

    python-control has no process-noise discretization, so this is written out with
    scipy's expm, the same way as WPILib's DiscretizeAQ.
    """
    A, Q = np.asarray(A, float), np.asarray(Q, float)
    dt = _checks.positive_scalar(dt, "dt")
    n = A.shape[0]
    M = np.block([[-A, Q], [np.zeros((n, n)), A.T]]) * dt
    phi = scipy.linalg.expm(M)
    A_d = phi[n:, n:].T
    Q_d = A_d @ phi[:n, n:]
    return A_d, (Q_d + Q_d.T) / 2  # symmetrize away rounding


def discretize_r(R, dt: float) -> np.ndarray:
    """Measurement covariance of a sampled sensor, R_d = R / dt (WPILib's DiscretizeR)."""
    return np.asarray(R, float) / _checks.positive_scalar(dt, "dt")


class KalmanFilter:
    """WPILib's KalmanFilter: time-varying covariance, started at its steady state.

    state_std: continuous process noise standard deviations, one per state.
    meas_std: continuous measurement noise standard deviations, one per output.
    dt: the loop period in seconds.

    ``K`` is the steady-state gain in filter (a-posteriori) form,
    x_hat+ = x_hat- + K (y - C x_hat- - D u). python-control's ``dlqe`` returns the
    predictor-form gain L = A_d K instead (see ``predictor_gain``); WPILib uses K.
    The estimate may be one state (3,) or a (trials, 3) stack; P is shared by all trials.
    """

    def __init__(self, plant, state_std, meas_std, dt: float):
        plant = _checks.continuous_plant(plant)
        dt = _checks.positive_scalar(dt, "dt")
        n, p = plant.nstates, plant.noutputs
        state_std = _checks.positive_vector(state_std, "state_std", n)
        meas_std = _checks.positive_vector(meas_std, "meas_std", p)
        sampled = discretize(plant, dt)
        self.dt = dt
        self.A_d, self.B_d = np.asarray(sampled.A, float), np.asarray(sampled.B, float)
        self.C, self.D = np.asarray(plant.C, float), np.asarray(plant.D, float)
        self.Q_c, self.R_c = np.diag(state_std**2), np.diag(meas_std**2)
        _, self.Q_d = discretize_aq(plant.A, self.Q_c, dt)
        self.R_d = discretize_r(self.R_c, dt)
        if not is_detectable(self.A_d, self.C):
            raise ValueError("plant must be detectable: a mode outside the unit circle does not "
                             "show in the measured outputs (check plant.C)")
        # dlqe solves the filter DARE; its P is the steady-state a-priori covariance.
        self.predictor_gain, P, _ = control.dlqe(self.A_d, np.eye(n), self.C, self.Q_d, self.R_d)
        self.P_steady = np.asarray(P, float)
        self.K = self._gain(self.P_steady)
        self.reset()

    def _gain(self, P) -> np.ndarray:
        S = self.C @ P @ self.C.T + self.R_d
        return np.linalg.solve(S.T, self.C @ P.T).T  # K = P C' S^-1

    def reset(self, x0=None) -> None:
        """Estimate x0 (zeros if None) and covariance back to the steady state."""
        n = self.A_d.shape[0]
        self.xhat = np.zeros(n) if x0 is None else _checks.batch(x0, "x0", n)
        self.P = self.P_steady.copy()

    def predict(self, u) -> None:
        """Project the estimate and covariance one dt forward under input u (volts)."""
        u = _checks.batch(u, "u", self.B_d.shape[1], self.xhat.shape[:-1])
        self.xhat = self.xhat @ self.A_d.T + u @ self.B_d.T  # A_d x + B_d u, per trial
        self.P = self.A_d @ self.P @ self.A_d.T + self.Q_d

    def correct(self, u, y) -> None:
        """Fuse measurement y taken while input u was applied."""
        batch_shape = self.xhat.shape[:-1]
        u = _checks.batch(u, "u", self.B_d.shape[1], batch_shape)
        y = _checks.batch(y, "y", self.C.shape[0], batch_shape)
        K = self._gain(self.P)
        self.xhat = self.xhat + (y - self.xhat @ self.C.T - u @ self.D.T) @ K.T
        I_KC = np.eye(self.P.shape[0]) - K @ self.C
        self.P = I_KC @ self.P @ I_KC.T + K @ self.R_d @ K.T  # Joseph form, as WPILib
