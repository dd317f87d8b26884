"""The paper's section 4.4 loop, as WPILib's LinearSystemLoop."""

from __future__ import annotations

import numpy as np

from . import _checks
from .feedforward import PlantInversionFeedforward
from .kalman import KalmanFilter
from .lqr import LQR


def desaturate(u, max_voltage: float) -> np.ndarray:
    """WPILib's desaturateInputVector: if any |u_i| > max_voltage, scale the whole vector
    by max_voltage / max|u_i|, which keeps the ratio between the motors.

    u is one input (2,) or trials as columns (2, trials).
    """
    max_voltage = _checks.positive_scalar(max_voltage, "max_voltage")
    u = _checks.float_array(u, "u")
    if u.ndim not in (1, 2) or 0 in u.shape:
        raise ValueError(f"u must have shape (inputs,) or (inputs, trials), non-empty, got shape {u.shape}")
    if not _checks.all_finite(u):
        raise ValueError(f"u must hold only finite numbers, got {u}")
    return _desaturate(u, max_voltage)


def _desaturate(u: np.ndarray, max_voltage: float) -> np.ndarray:
    if u.ndim == 1:  # one input vector: plain floats are faster than array reductions
        peak = max(map(abs, u.tolist()))
        return u * (max_voltage / peak) if peak > max_voltage else u
    peak = np.abs(u).max(axis=0)  # per trial (column)
    return u * np.minimum(1.0, max_voltage / np.maximum(peak, 1e-300))


FEEDBACK_REFERENCES = ("next", "current")
# A delay-aware loop re-predicts through every delayed sample in each correct(): the work per
# step grows with the delay. Longer delays (5 s at dt = 20 ms) are refused; raise this to allow them.
MAX_DELAY_STEPS = 250


class StateSpaceLoop:
    """Feedforward + LQR + Kalman filter + voltage limit, stepped as in WPILib.

    Each loop period: ``set_next_r(r)``, ``correct(y)``, ``predict()``, then apply ``u``.

    feedback_reference="next" (default) is WPILib's LinearSystemLoop: the LQR acts on
    r_{k+1} - x_hat_k. "current" acts on r_k - x_hat_k instead, the reference the state should
    be at now; on a fast profile that stops the LQR from pushing on top of the feedforward
    (notebook 07). In WPILib that is LinearQuadraticRegulator and the feedforward called
    separately.

    measurement_delay_steps=d > 0 makes the estimate delay-aware: each measurement is taken
    to be of the state d samples ago. The Kalman filter then runs d samples behind, fusing
    each measurement with the estimate of that older state, and the current estimate is its
    prediction through the d inputs applied since. d is at most ``MAX_DELAY_STEPS``.
    """

    extra_states = 0  # states the Kalman filter holds beyond the plant's (InputErrorLoop: 2)

    def __init__(self, plant, lqr: LQR, kalman: KalmanFilter, feedforward: PlantInversionFeedforward,
                 max_voltage: float = 12.0, feedback_reference: str = "next",
                 measurement_delay_steps: int = 0):
        plant = _checks.continuous_plant(plant)
        self.measurement_delay_steps = _checks.count(
            measurement_delay_steps, "measurement_delay_steps", 0,
            f"an integer from 0 to MAX_DELAY_STEPS = {MAX_DELAY_STEPS} (diffswerve_lite.loop)", MAX_DELAY_STEPS)
        if not isinstance(feedback_reference, str) or feedback_reference not in FEEDBACK_REFERENCES:
            raise ValueError(f"feedback_reference must be 'next' or 'current', got {feedback_reference!r}")
        self.feedback_reference = feedback_reference
        self.plant = plant
        n, m = plant.nstates, plant.ninputs
        for name, obj, cls, shape in (("lqr", lqr, LQR, (n, m)),
                                      ("kalman", kalman, KalmanFilter, (n + self.extra_states, m)),
                                      ("feedforward", feedforward, PlantInversionFeedforward, (n, m))):
            if not isinstance(obj, cls):
                raise TypeError(f"{name} must be a {cls.__name__}, got {type(obj).__name__}")
            if obj.dt != lqr.dt:
                raise ValueError(f"{name}.dt must equal lqr.dt = {lqr.dt}, got {obj.dt}")
            if obj.B_d.shape != shape:
                raise ValueError(f"{name} was designed for a plant with {obj.B_d.shape[0]} states, "
                                 f"expected {shape[0]}")
        self.lqr, self.kalman, self.feedforward = lqr, kalman, feedforward
        self.max_voltage = _checks.positive_scalar(max_voltage, "max_voltage")
        self.dt = lqr.dt
        self.reset(np.zeros(plant.nstates))

    @property
    def xhat(self) -> np.ndarray:
        """A copy of the state estimate: (3,), or (3, trials) after ``reset(x0, trials=N)``."""
        if self.measurement_delay_steps:
            return self._xhat_now.copy()
        return self.kalman.xhat[:self.plant.nstates]  # kalman.xhat is a copy already

    def reset(self, x0, trials: int | None = None) -> None:
        """Start from state x0: estimate x0, feedforward reference x0, next reference 0.

        ``trials=N`` runs N independent estimates side by side, as columns, all from x0.
        """
        n = self.plant.nstates
        x0 = _checks.vector(x0, "x0", n)
        if trials is not None:
            trials = _checks.count(trials, "trials", 1, "a positive integer or None")
            _checks.affordable(0.0, 8.0 * 4 * (n + self.extra_states) * trials, f"trials = {trials}",
                               "use fewer trials")  # the estimate, u and their copies, before tiling
        xhat0 = np.concatenate([x0, np.zeros(self.extra_states)])
        xhat0 = xhat0 if trials is None else np.tile(xhat0[:, None], (1, trials))
        self.kalman.reset(xhat0)
        self.feedforward.reset(x0)
        self.lqr.reset()
        self.next_r = np.zeros(n)
        self.u = np.zeros((self.plant.ninputs,) + xhat0.shape[1:])
        if self.measurement_delay_steps:
            # Before the start the plant sat at x0, held by the input that keeps it there.
            hold = self.feedforward.B_pinv @ (x0 - self.feedforward.A_d @ x0)
            self._recent_u = [hold] * self.measurement_delay_steps  # u_{k-d} .. u_{k-1}
            self._xhat_now = self.kalman.xhat[:n]

    def set_next_r(self, r) -> None:
        """The reference the next ``predict`` drives the state towards."""
        self.next_r = _checks.vector(r, "r", self.plant.nstates)

    def correct(self, y) -> None:
        """Kalman correction with measurement y and the last applied input ``u``."""
        kalman = self.kalman
        y = _checks.batch(y, "y", kalman.C.shape[0], _checks.columns_of(kalman.xhat))
        if not self.measurement_delay_steps:
            kalman.correct(self.u, y, trusted=True)
            return
        kalman.correct(self._recent_u[0], y, trusted=True)  # y is of the state d samples ago
        x = kalman.xhat[:self.plant.nstates]
        for u in self._recent_u:  # bring that estimate up to now
            x = self._model_step(x, u)
        self._xhat_now = x

    def predict(self) -> None:
        """u = desaturate(K (r_next - x_hat) + feedforward(r_next)), then the Kalman prediction.

        With feedback_reference="current" the feedback is K (r - x_hat), r the previous r_next.
        """
        # trusted=True: every value here was checked when it came in.
        r_before, uff_before, lqr_u_before = self.feedforward.r, self.feedforward.uff, self.lqr.u
        r_feedback = self.next_r if self.feedback_reference == "next" else self.feedforward.r
        feedback = self.lqr.calculate(self.xhat, r_feedback, trusted=True)
        feedforward = self.feedforward.calculate(self.next_r, self.feedforward.r, trusted=True)
        u = feedback + _checks.column_like(feedforward, feedback)
        error = self._input_correction()
        if error is not None:
            u = u - error
        if not _checks.all_finite(u):
            # Undo what the two calculate() calls stored, so that the rejected step changes no state.
            self.feedforward.r, self.feedforward.uff, self.lqr.u = r_before, uff_before, lqr_u_before
            raise ValueError("the loop's input is not finite: the reference set by set_next_r or the "
                             "estimate is too large")
        self.u = _desaturate(u, self.max_voltage)
        if not self.measurement_delay_steps:
            self.kalman.predict(self.u, trusted=True)
            return
        self.kalman.predict(self._recent_u.pop(0), trusted=True)  # the lagging filter moves one sample on
        self._recent_u.append(self.u)
        self._xhat_now = self._model_step(self._xhat_now, self.u)

    def _model_step(self, x, u):
        """A_d x + B_d (u + e_hat): the model's next state, with the estimated input error."""
        error = self._input_correction()
        if error is not None:
            u = _checks.column_like(u, error) + error
        return self.feedforward.A_d.dot(x) + _checks.column_like(self.feedforward.B_d.dot(u), x)

    def _input_correction(self):
        return None  # InputErrorLoop: the estimated input error


class InputErrorLoop(StateSpaceLoop):
    """StateSpaceLoop whose Kalman filter also estimates an input error e (volts per motor)
    and subtracts it from u, removing the steady-state error a wrong model leaves.

    ``kalman`` must be built on ``augment_with_input_error(plant)``.
    """

    @property
    def extra_states(self) -> int:
        return self.plant.ninputs

    @property
    def input_error(self) -> np.ndarray:
        """The estimated input error in volts: (2,), or (2, trials)."""
        return self.kalman.xhat[self.plant.nstates:]

    def _input_correction(self):
        return self.input_error
