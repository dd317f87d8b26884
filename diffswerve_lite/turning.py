"""Turning the module near the physical limit (beyond the paper, notebook 07).

- ``time_optimal_turn``: the least time the sampled model needs for a turn under the voltage limit,
  exactly, as a linear-programming feasibility problem with bisection on the horizon.
- ``profiled_turn``: a reference that obeys the model (velocities consistent with the turn), so the
  feedforward does the work and the LQR only corrects.
- ``optimize_module_state``: never turn more than 90 degrees; reverse the wheel instead (WPILib's
  SwerveModuleState.optimize), with a continuous angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from . import _checks
from .model import ModuleConstants, discretize, plant_model

MAX_STEPS = 100_000  # a turn that needs longer than this is treated as unreachable


@dataclass(frozen=True)
class TurnPlan:
    """A planned turn: ``steps`` samples of input ``u`` (steps, 2) volts, states ``x`` (steps + 1, 3).

    float(plan) is its duration in seconds.
    """

    time: float
    steps: int
    u: np.ndarray
    x: np.ndarray

    def __float__(self) -> float:
        return self.time


def _check_turn(constants, dt, angle, wheel_speed, max_voltage):
    if not isinstance(constants, ModuleConstants):
        raise TypeError(f"constants must be a ModuleConstants, got {type(constants).__name__}")
    dt = _checks.positive_scalar(dt, "dt")
    angle = _checks.finite_scalar(angle, "angle")
    wheel_speed = _checks.finite_scalar(wheel_speed, "wheel_speed")
    max_voltage = _checks.positive_scalar(max_voltage, "max_voltage")
    if constants.kv * abs(wheel_speed) >= max_voltage:
        raise ValueError(f"wheel_speed must need less than max_voltage to hold: kv * |wheel_speed| = "
                         f"{constants.kv * abs(wheel_speed):.3f} V >= {max_voltage} V")
    return dt, angle, wheel_speed, max_voltage


def _reach(A, B, x0, target, steps, lower, upper):
    """Inputs u_0..u_{steps-1} within [lower, upper] that take x0 exactly to target, or None.

    x_N = A^N x0 + sum_k A^(N-1-k) B u_k is linear in u, so this is an LP with no cost.
    """
    n, m = B.shape
    columns, power = [], np.eye(n)
    for _ in range(steps):  # A^0 B, A^1 B, ... then reversed: u_k multiplies A^(N-1-k) B
        columns.append(power @ B)
        power = A @ power
    M = np.hstack(columns[::-1])
    b = target - power @ x0
    scale = 1.0 / np.maximum(np.abs(M).max(axis=1), 1e-300)  # rows of similar size for the solver
    result = linprog(np.zeros(steps * m), A_eq=M * scale[:, None], b_eq=b * scale,
                     bounds=[(lower, upper)] * (steps * m), method="highs")
    if result.status != 0:
        return None
    u = result.x.reshape(steps, m)
    return np.clip(u, lower, upper)


def _shortest(A, B, x0, target, lower, upper, dt):
    """Bisection on the horizon: feasibility is monotone because the target can be held."""
    if np.allclose(x0, target, rtol=0.0, atol=1e-12):
        return TurnPlan(0.0, 0, np.zeros((0, B.shape[1])), x0[None, :].copy())
    hi, u_hi = 1, _reach(A, B, x0, target, 1, lower, upper)
    while u_hi is None:
        hi *= 2
        if hi > MAX_STEPS:
            raise ValueError("the turn cannot be reached under max_voltage (is turn_ratio 0?)")
        u_hi = _reach(A, B, x0, target, hi, lower, upper)
    lo = hi // 2  # infeasible (or 0)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        u_mid = _reach(A, B, x0, target, mid, lower, upper)
        if u_mid is None:
            lo = mid
        else:
            hi, u_hi = mid, u_mid
    x = [x0]
    for u in u_hi:
        x.append(A @ x[-1] + B @ u)
    return TurnPlan(hi * dt, hi, u_hi, np.array(x))


def time_optimal_turn(constants: ModuleConstants, dt: float, angle: float, *, wheel_speed: float = 0.0,
                      max_voltage: float = 12.0) -> TurnPlan:
    """The minimum time (s) for the sampled model to go from [w, -w, 0] to [w, -w, angle],
    w = wheel_speed (motor rad/s), with |V_top|, |V_bottom| <= max_voltage at every sample.

    Exact for the discrete model: the shortest horizon whose LP is feasible.
    """
    dt, angle, wheel_speed, max_voltage = _check_turn(constants, dt, angle, wheel_speed, max_voltage)
    sampled = discretize(plant_model(constants), dt)
    A, B = np.asarray(sampled.A, float), np.asarray(sampled.B, float)
    x0 = np.array([wheel_speed, -wheel_speed, 0.0])
    return _shortest(A, B, x0, x0 + [0.0, 0.0, angle], -max_voltage, max_voltage, dt)


def profiled_turn(constants: ModuleConstants, dt: float, angle: float, *, wheel_speed: float = 0.0,
                  max_voltage: float = 12.0, margin: float = 0.95, hold: float = 0.5) -> np.ndarray:
    """A (steps, 3) reference for turning by ``angle`` while the wheel spins at ``wheel_speed``.

    Row k is r_{k+1}, the reference handed to ``set_next_r`` at step k, starting from
    x0 = [w, -w, 0]. The turn is the time-optimal common-mode plan for ``margin`` times the
    voltage left after holding the wheel speed, so the rest is headroom for feedback; it is
    run through the model, so v_top + v_bottom = 2 theta_dot / turn_ratio and
    (v_top - v_bottom) / 2 = wheel_speed hold exactly (sampled). ``hold`` seconds of the
    final state follow, to watch it settle.

    This is the discrete-time cousin of WPILib's ExponentialProfile: full voltage one way,
    then the other, for a first-order velocity system.
    """
    dt, angle, wheel_speed, max_voltage = _check_turn(constants, dt, angle, wheel_speed, max_voltage)
    margin = _checks.positive_scalar(margin, "margin")
    if margin > 1.0:
        raise ValueError(f"margin must be in (0, 1], got {margin}")
    hold = _checks.finite_scalar(hold, "hold")
    if hold < 0.0:
        raise ValueError(f"hold must be zero or positive, got {hold}")
    sampled = discretize(plant_model(constants), dt)
    A, B = np.asarray(sampled.A, float), np.asarray(sampled.B, float)
    # The common mode alone: s = (v_top + v_bottom)/2 and theta, driven by c = (V_top + V_bottom)/2.
    # The difference stays at wheel_speed, held by +-kv*w, which does not touch s or theta.
    A_c = A[np.ix_([0, 2], [0, 2])] + np.array([[0.0, 0.0], [A[2, 1], 0.0]])  # theta sees v_top + v_bottom
    B_c = (B @ [1.0, 1.0])[[0, 2]][:, None]
    headroom = margin * (max_voltage - constants.kv * abs(wheel_speed))
    plan = _shortest(A_c, B_c, np.zeros(2), np.array([0.0, angle]), -headroom, headroom, dt)
    s, theta = plan.x[1:, 0], plan.x[1:, 1]
    turn = np.column_stack([wheel_speed + s, -wheel_speed + s, theta])
    tail = np.tile([wheel_speed, -wheel_speed, angle], (int(round(hold / dt)), 1))
    return np.vstack([turn, tail]) if len(turn) else tail


def optimize_module_state(angle: float, speed: float, current_angle: float) -> tuple[float, float]:
    """WPILib's SwerveModuleState.optimize, for a continuous module angle.

    Returns (angle, speed) to command: the target angle moved by a whole number of turns to
    lie within pi of ``current_angle`` (so the reference never jumps at +-pi), and if that
    still means turning more than 90 degrees, the angle moved by half a turn and the wheel
    speed reversed instead.
    """
    angle = _checks.finite_scalar(angle, "angle")
    speed = _checks.finite_scalar(speed, "speed")
    current_angle = _checks.finite_scalar(current_angle, "current_angle")
    delta = math.remainder(angle - current_angle, 2 * math.pi)  # in [-pi, pi]
    if abs(delta) > math.pi / 2:
        delta -= math.copysign(math.pi, delta)
        speed = -speed
    return current_angle + delta, speed
