"""Measurement delay: is the delayed loop stable, and up to what delay? (notebook 08)

A measurement that is d samples old makes the loop a bigger linear system. Its state is the
true state x_k, the delay line x_{k-1} .. x_{k-d} the sensors still have to report, the
Kalman filter's estimate (3 states, or 5 with the input error), and for a delay-aware estimate
the d inputs u_{k-d} .. u_{k-1} it replays. With the reference held (feedforward 0) and no
saturation, one loop period maps that state linearly to the next one; the loop is stable when
every eigenvalue of that matrix lies inside the unit circle. Saturation is left out, so an
unstable loop shows here as a growing mode and in a simulation as a saturated limit cycle.
"""

from __future__ import annotations

import numpy as np

from . import _checks
from .design import Design, delay_in_steps
from .model import discretize

MAX_DELAY_STEPS = 200  # the longest delay line searched by max_stable_delay

# Measured costs (s) of one delayed_loop_radius: building the design's loop, one step of the delayed
# loop per column of the matrix (its work grows with the delay d), the eigenvalues of the matrix
# (single-thread LAPACK: 3e-9 s per size^3, taken 3x for a slower laptop). max_stable_delay adds them up.
LOOP_SECONDS = 0.05
COLUMN_STEP_SECONDS = 1.2e-5  # per column and per sample of delay
EIGENVALUE_SECONDS = 1e-8  # per size^3


def _radius_cost(plant, design, d: int) -> float:
    """Estimated seconds of delayed_loop_radius at a delay of d samples (from the matrix size)."""
    n, m = plant.nstates, plant.ninputs
    size = n + n * d + n + (0 if design.input_error_std is None else m) + (m * d if design.delay_aware_estimate else 0)
    return LOOP_SECONDS + COLUMN_STEP_SECONDS * size * (d + 1) + EIGENVALUE_SECONDS * size**3


def delayed_loop_matrix(plant, design: Design, measurement_delay: float = 0.0, *,
                        true_plant=None) -> np.ndarray:
    """The matrix that advances the delayed closed loop one period (reference held, no
    saturation, no noise), built from the same LQR, Kalman filter and feedforward that
    ``design.loop(plant, measurement_delay)`` runs, against ``true_plant`` (default: plant).

    State order: x_k (3), x_{k-1} .. x_{k-d} (3 d), the filter's estimate (3 or 5), and, for a
    delay-aware estimate, u_{k-d} .. u_{k-1} (2 d).
    """
    plant = _checks.continuous_plant(plant)
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    true_plant = plant if true_plant is None else _checks.continuous_plant(true_plant, "true_plant")
    if (true_plant.nstates, true_plant.ninputs, true_plant.noutputs) != (plant.nstates, plant.ninputs, plant.noutputs):
        raise ValueError(f"true_plant must have the same numbers of states, inputs and outputs as plant "
                         f"({plant.nstates}, {plant.ninputs}, {plant.noutputs}), got ({true_plant.nstates}, "
                         f"{true_plant.ninputs}, {true_plant.noutputs})")
    d = delay_in_steps(measurement_delay, design.dt)
    if d > MAX_DELAY_STEPS:
        raise ValueError(f"measurement_delay must be at most {MAX_DELAY_STEPS} loop periods, got {d}")
    loop = design.loop(plant, measurement_delay)
    sampled = discretize(true_plant, design.dt)
    A, B = np.asarray(sampled.A, float), np.asarray(sampled.B, float)
    n, m = B.shape
    K, L = loop.lqr.K, loop.kalman.K  # LQR gain, Kalman gain (filter form)
    A_f, B_f, C_f = loop.kalman.A_d, loop.kalman.B_d, loop.kalman.C
    A_m, B_m = loop.feedforward.A_d, loop.feedforward.B_d  # the controller's model
    nf = A_f.shape[0]
    aware = loop.measurement_delay_steps > 0
    ru = d if aware else 0
    size = n + n * d + nf + m * ru

    def step(z):
        x = z[:n]
        line = z[n:n + n * d].reshape(d, n)  # x_{k-1} .. x_{k-d}
        xf = z[n + n * d:n + n * d + nf]
        recent = z[n + n * d + nf:].reshape(ru, m)  # u_{k-d} .. u_{k-1}
        y = line[-1] if d else x  # the sensors report the state d samples ago
        xf = xf + L @ (y - C_f @ xf)  # correct (D = 0)
        error = xf[n:]  # the input-error estimate (empty without it)
        xhat = xf[:n]
        if aware:  # bring the old estimate up to now through the inputs applied since
            for u_old in recent:
                xhat = A_m @ xhat + B_m @ (u_old + error if error.size else u_old)
        u = -K @ xhat - (error if error.size else 0.0)  # feedback on r - x_hat with r = 0
        xf = A_f @ xf + B_f @ (recent[0] if aware else u)  # predict (the lagging filter: u_{k-d})
        recent = np.vstack([recent[1:], u]) if aware else recent
        line = np.vstack([x, line[:-1]]) if d else line
        x = A @ x + B @ u
        return np.concatenate([x, line.ravel(), xf, recent.ravel()])

    return np.column_stack([step(column) for column in np.eye(size)])


def delayed_loop_radius(plant, design: Design, measurement_delay: float = 0.0, *, true_plant=None) -> float:
    """The largest |eigenvalue| of ``delayed_loop_matrix``: below 1 is stable, above 1 grows."""
    plant = _checks.continuous_plant(plant)
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    d = delay_in_steps(measurement_delay, design.dt)
    if d <= MAX_DELAY_STEPS:  # beyond it delayed_loop_matrix refuses, naming the bound
        _checks.affordable(_radius_cost(plant, design, d), 0.0, f"measurement_delay = {measurement_delay} s "
                           f"({d} samples)", "use a shorter delay")
    matrix = delayed_loop_matrix(plant, design, measurement_delay, true_plant=true_plant)
    return float(np.abs(np.linalg.eigvals(matrix)).max())


def max_stable_delay(plant, design: Design, *, true_plant=None, max_steps: int = 40) -> int:
    """The longest measurement delay, in loop periods, for which the delayed loop is stable
    (searched d = 0, 1, .. up to ``max_steps``; ``max_steps`` if all are stable, -1 if even
    d = 0 is not). The design's latency compensation and delay-aware estimate are applied for
    each d, as ``design.loop(plant, d * dt)`` would apply them."""
    max_steps = _checks.count(max_steps, "max_steps", 0, "a non-negative integer")
    if max_steps > MAX_DELAY_STEPS:
        raise ValueError(f"max_steps must be at most {MAX_DELAY_STEPS}, got {max_steps}")
    plant = _checks.continuous_plant(plant)
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    aware = " and a delay-aware estimate" if design.delay_aware_estimate else ""
    _checks.affordable(sum(_radius_cost(plant, design, d) for d in range(max_steps + 1)), 0.0,
                       f"max_steps = {max_steps}{aware} (up to {max_steps + 1} delayed loops)",
                       "use a smaller max_steps")
    for d in range(max_steps + 1):
        if delayed_loop_radius(plant, design, d * design.dt, true_plant=true_plant) >= 1.0:
            return d - 1
    return max_steps
