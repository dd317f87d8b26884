"""The paper's section 4.4 loop, as WPILib's LinearSystemLoop."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from . import _checks
from .feedforward import PlantInversionFeedforward
from .kalman import KalmanFilter
from .lqr import LQR


def desaturate(u: ArrayLike, max_voltage: float) -> np.ndarray:
    """WPILib's desaturateInputVector: scale u down to the voltage limit, keeping its direction.

    If any |u_i| > max_voltage, the whole vector is scaled by max_voltage / max|u_i|, which
    keeps the ratio between the motors.

    Parameters
    ----------
    u : array_like
        One input (2,) or trials as columns (2, trials), V.
    max_voltage : float
        The limit, V (positive).

    Returns
    -------
    numpy.ndarray
        u, scaled where it is over the limit (each trial on its own), V.

    Raises
    ------
    ValueError
        If max_voltage is not positive, or u is empty, not 1-D or 2-D, or not finite.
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
# step grows with the delay. The one bound on a delay in loop periods, for the loop and for
# diffswerve_lite.latency (5 s at dt = 20 ms); raise it to allow longer ones.
MAX_DELAY_STEPS = 250


def delay_in_steps(measurement_delay: float, dt: float, *, name: str = "measurement_delay") -> int:
    """A delay in seconds as a whole number of loop periods of ``dt`` s.

    Parameters
    ----------
    measurement_delay : float
        The delay, s: zero or positive, a multiple of dt, at most ``MAX_DELAY_STEPS`` periods.
    dt : float
        The loop period, s.
    name : str
        The parameter's name in an error message (the caller's, e.g. "assumed_delay").

    Returns
    -------
    int
        The delay in loop periods.

    Raises
    ------
    ValueError
        If measurement_delay is not finite, negative, longer than ``MAX_DELAY_STEPS`` periods, or not a
        whole number of them; if dt is not positive and finite.
    """
    dt = _checks.positive_scalar(dt, "dt")
    delay = _checks.finite_scalar(measurement_delay, name)
    if delay < 0.0:
        raise ValueError(f"{name} must be zero or positive, got {delay}")
    if not delay / dt <= MAX_DELAY_STEPS + 0.5:
        raise ValueError(f"{name} must be at most MAX_DELAY_STEPS = {MAX_DELAY_STEPS} loop periods of dt = {dt} s "
                         f"({MAX_DELAY_STEPS * dt:g} s; diffswerve_lite.loop), got {delay} s")
    steps = round(delay / dt)
    if not math.isclose(steps * dt, delay, rel_tol=1e-9, abs_tol=1e-12):
        raise ValueError(f"{name} must be a whole number of loop periods dt = {dt} s, got {delay} s")
    return int(steps)


class StateSpaceLoop(_checks.Fixed):
    """Feedforward + LQR + Kalman filter + voltage limit, stepped as in WPILib's LinearSystemLoop.

    Built as WPILib builds it, ``StateSpaceLoop(controller, feedforward, observer, max_voltage)``:
    an ``LQR``, a ``PlantInversionFeedforward`` and a ``KalmanFilter`` of the same plant and dt.
    Each loop period: ``set_next_r(r)``, ``correct(y)``, ``predict()``, then apply ``u``.

    An observer built on ``augment_with_input_error(plant)`` (two more states) also estimates an
    input error e (volts per motor), and the loop subtracts it from u: that removes the
    steady-state error a wrong model leaves (``input_error``; None for a plain observer).

    feedback_reference="next" (default) is WPILib's LinearSystemLoop: the LQR acts on
    r_{k+1} - x_hat_k. "current" acts on r_k - x_hat_k instead, the reference the state should
    be at now; on a fast profile that stops the LQR from pushing on top of the feedforward
    (notebook 07). In WPILib that is LinearQuadraticRegulator and the feedforward called
    separately.

    measurement_delay (s, a whole number of loop periods, at most ``MAX_DELAY_STEPS`` of them)
    makes the estimate delay-aware: each measurement is taken to be of the state that long ago.
    The Kalman filter then runs that many samples behind, fusing each measurement with the
    estimate of that older state, and the current estimate is its prediction through the inputs
    applied since.

    Parameters
    ----------
    controller : LQR
        The feedback gain.
    feedforward : PlantInversionFeedforward
        The feedforward, of the same plant and dt.
    observer : KalmanFilter
        The estimator, of the same plant (or ``augment_with_input_error`` of it) and dt.
    max_voltage : float
        The desaturation limit, V.
    feedback_reference : {"next", "current"}
        The reference the LQR acts on: r_{k+1} (WPILib's) or r_k.
    measurement_delay : float
        How old each measurement is, s (a whole number of loop periods); 0: up to date.

    Raises
    ------
    TypeError
        If a component is not of its type.
    ValueError
        If the components' dt or sizes differ, max_voltage is not positive, feedback_reference
        is neither "next" nor "current", or measurement_delay is not a whole number of periods
        up to ``MAX_DELAY_STEPS``.
    """

    # The components and settings are fixed at construction, where they are checked together (one plant, one
    # dt): assigning one later raises (a 0.01 s filter would step in a 0.02 s loop).
    _FIXED = frozenset({"controller", "feedforward", "observer", "dt", "nstates", "ninputs"})

    def __init__(self, controller: LQR, feedforward: PlantInversionFeedforward, observer: KalmanFilter,
                 max_voltage: float = 12.0, *, feedback_reference: str = "next",
                 measurement_delay: float = 0.0) -> None:
        for name, obj, cls in (("controller", controller, LQR), ("feedforward", feedforward, PlantInversionFeedforward),
                               ("observer", observer, KalmanFilter)):
            if not isinstance(obj, cls):
                raise TypeError(f"{name} must be a {cls.__name__}, got {type(obj).__name__}")
        n, m = controller.B_d.shape
        for name, obj in (("feedforward", feedforward), ("observer", observer)):
            if obj.dt != controller.dt:
                raise ValueError(f"{name}.dt must equal controller.dt = {controller.dt}, got {obj.dt}")
        if feedforward.B_d.shape != (n, m):
            raise ValueError(f"feedforward was designed for a plant with {feedforward.B_d.shape[0]} states, "
                             f"expected {n} (the controller's)")
        if observer.B_d.shape not in ((n, m), (n + m, m)):
            raise ValueError(f"observer was designed for a plant with {observer.B_d.shape[0]} states, expected "
                             f"{n} (the controller's) or {n + m} (augment_with_input_error of that plant)")
        # One plant: the sampled model each component was built on (the augmented observer's holds the
        # plant's A_d and B_d, the input error entering as an input, and an error that stays constant).
        A, B = controller.A_d, controller.B_d
        same = [("feedforward", feedforward.A_d, A), ("feedforward", feedforward.B_d, B),
                ("observer", observer.A_d[:n, :n], A), ("observer", observer.B_d[:n], B)]
        if observer.B_d.shape[0] > n:
            same += [("observer", observer.A_d[:n, n:], B), ("observer", observer.A_d[n:], np.eye(m, n + m, n)),
                     ("observer", observer.B_d[n:], np.zeros((m, m)))]
        for name, theirs, ours in same:
            if not np.allclose(theirs, ours, rtol=1e-8, atol=1e-12 * max(1.0, float(np.abs(ours).max()))):
                raise ValueError(f"{name} was designed for another plant than the controller (its sampled A_d or "
                                 "B_d differ): build all three from the same plant and dt")
        if not isinstance(feedback_reference, str) or feedback_reference not in FEEDBACK_REFERENCES:
            raise ValueError(f"feedback_reference must be 'next' or 'current', got {feedback_reference!r}")
        # Settings are fixed at construction, as WPILib's are (read-only properties below).
        self._delay_steps = delay_in_steps(measurement_delay, controller.dt)
        self._max_voltage = _checks.positive_scalar(max_voltage, "max_voltage")
        self._feedback_reference = feedback_reference
        self.controller, self.feedforward, self.observer = controller, feedforward, observer
        self.dt = controller.dt
        self.nstates, self.ninputs = n, m
        self._estimates_error = observer.B_d.shape[0] > n  # the observer is augment_with_input_error's
        self.reset(np.zeros(n))

    @property
    def max_voltage(self) -> float:
        """The voltage limit the input is desaturated to, V."""
        return self._max_voltage

    @property
    def feedback_reference(self) -> str:
        """"next" (WPILib's: feedback on r_{k+1} - x_hat) or "current" (r_k - x_hat)."""
        return self._feedback_reference

    @property
    def measurement_delay_steps(self) -> int:
        """How old the loop takes each measurement to be, in loop periods (0: up to date)."""
        return self._delay_steps

    @property
    def measurement_delay(self) -> float:
        """How old the loop takes each measurement to be, in seconds (0: up to date)."""
        return self._delay_steps * self.dt

    @property
    def estimates_input_error(self) -> bool:
        """Whether the observer also estimates an input error (built on augment_with_input_error)."""
        return self._estimates_error

    @property
    def input_error(self) -> np.ndarray | None:
        """The estimated input error in volts, (2,) or (2, trials); None without that estimate."""
        return self.observer.xhat[self.nstates:] if self._estimates_error else None

    @property
    def xhat(self) -> np.ndarray:
        """A copy of the state estimate: (3,), or (3, trials) after ``reset(x0, trials=N)``."""
        if self._delay_steps:
            return self._xhat_now.copy()
        return self.observer.xhat[:self.nstates]  # observer.xhat is a copy already

    def reset(self, x0: ArrayLike, trials: int | None = None) -> None:
        """Start from state x0: estimate x0, feedforward reference x0, next reference 0.

        Parameters
        ----------
        x0 : array_like
            The start state, (3,): rad/s, rad/s, rad.
        trials : int, optional
            ``trials=N`` runs N independent estimates side by side, as columns, all from x0;
            None holds one estimate, (3,).

        Raises
        ------
        ValueError
            If x0 has the wrong shape or is not finite, trials is not a positive integer, or
            that many trials would not fit in memory.
        """
        n, extra = self.nstates, self.observer.B_d.shape[0] - self.nstates
        x0 = _checks.vector(x0, "x0", n)
        if trials is not None:
            trials = _checks.count(trials, "trials", 1, "a positive integer or None")
            _checks.affordable(0.0, 8.0 * 4 * (n + extra) * trials, f"trials = {trials}",
                               "use fewer trials")  # the estimate, u and their copies, before tiling
        xhat0 = np.concatenate([x0, np.zeros(extra)])
        xhat0 = xhat0 if trials is None else np.tile(xhat0[:, None], (1, trials))
        self.observer.reset(xhat0)
        self.feedforward.reset(x0)
        self.controller.reset()
        self.next_r = np.zeros(n)
        self.u = np.zeros((self.ninputs,) + xhat0.shape[1:])
        if self._delay_steps:
            # Before the start the plant sat at x0, held by the input that keeps it there.
            hold = self.feedforward.B_pinv @ (x0 - self.feedforward.A_d @ x0)
            self._recent_u = [hold] * self._delay_steps  # u_{k-d} .. u_{k-1}
            self._xhat_now = self.observer.xhat[:n]

    def set_next_r(self, r: ArrayLike) -> None:
        """Set the reference the next ``predict`` drives the state towards.

        Parameters
        ----------
        r : array_like
            The reference r_{k+1}, (3,): rad/s, rad/s, rad.

        Raises
        ------
        ValueError
            If r has the wrong shape or is not finite.
        """
        self.next_r = _checks.vector(r, "r", self.nstates)

    # The components' unchecked steps (_calculate, _predict, _correct) are called here only: every
    # value the loop hands them was checked where it came in (set_next_r, correct, reset), and their
    # checks would cost as much again as the step (benchmarks/loop.py).
    def correct(self, y: ArrayLike) -> None:
        """Kalman correction with measurement y and the last applied input ``u``.

        Parameters
        ----------
        y : array_like
            The measurement (rad/s, rad/s, rad): (3,), or (3, trials) after ``reset(x0, trials=N)``.

        Raises
        ------
        ValueError
            If y has the wrong shape or is not finite.
        """
        observer = self.observer
        y = _checks.batch(y, "y", observer.C.shape[0], _checks.columns_of(observer.xhat))
        if not self._delay_steps:
            observer._correct(self.u, y)
            return
        observer._correct(self._recent_u[0], y)  # y is of the state d samples ago
        x = observer.xhat[:self.nstates]
        for u in self._recent_u:  # bring that estimate up to now
            x = self._model_step(x, u)
        self._xhat_now = x

    def predict(self) -> None:
        """u = desaturate(K (r_next - x_hat) + feedforward(r_next)), then the Kalman prediction.

        With feedback_reference="current" the feedback is K (r - x_hat), r the previous r_next.
        With an input-error estimate, u also subtracts it.

        Raises
        ------
        ValueError
            If the loop's input is not finite (the reference or the estimate is too large); the
            rejected step changes no state.
        """
        r_before, uff_before, lqr_u_before = self.feedforward.r, self.feedforward.uff, self.controller.u
        r_feedback = self.next_r if self._feedback_reference == "next" else self.feedforward.r
        feedback = self.controller._calculate(self.xhat, r_feedback)
        feedforward = self.feedforward._calculate(self.next_r)
        u = feedback + _checks.column_like(feedforward, feedback)
        error = self.input_error
        if error is not None:
            u = u - error
        if not _checks.all_finite(u):
            # Undo what the two calculate() calls stored, so that the rejected step changes no state.
            self.feedforward.r, self.feedforward.uff, self.controller.u = r_before, uff_before, lqr_u_before
            raise ValueError("the loop's input is not finite: the reference set by set_next_r or the "
                             "estimate is too large")
        self.u = _desaturate(u, self._max_voltage)
        if not self._delay_steps:
            self.observer._predict(self.u)
            return
        self.observer._predict(self._recent_u.pop(0))  # the lagging filter moves one sample on
        self._recent_u.append(self.u)
        self._xhat_now = self._model_step(self._xhat_now, self.u)

    def _model_step(self, x, u):
        """A_d x + B_d (u + e_hat): the model's next state, with the estimated input error."""
        error = self.input_error
        if error is not None:
            u = _checks.column_like(u, error) + error
        return self.feedforward.A_d.dot(x) + _checks.column_like(self.feedforward.B_d.dot(u), x)

    def __repr__(self) -> str:
        def nested(component):  # a component's repr, indented under its name
            return "\n    ".join(repr(component).splitlines())
        extras = [f"feedback_reference={self.feedback_reference!r}"]
        if self._delay_steps:
            extras.append(f"measurement_delay={self.measurement_delay:g} s")
        return (f"StateSpaceLoop(dt={self.dt:g} s, max_voltage={self.max_voltage:g} V, "
                f"input_error={'estimated' if self.estimates_input_error else 'no'}, {', '.join(extras)},\n"
                f"  controller={nested(self.controller)},\n  feedforward={nested(self.feedforward)},\n"
                f"  observer={nested(self.observer)})")
