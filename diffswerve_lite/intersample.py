"""The intersample view: the true state between the samples of a run (notebook 08).

``simulate`` records the true state only at the sample instants, where the loop sees it. A loop
can look settled there and swing out of its band in between (notebook 08's limit cycle), so
``between_samples`` fills in the continuous plant's motion over each loop period, under the
input the loop held over it (a zero-order hold).
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg

from . import _checks
from .coupled import FrictionPlant
from .simulation import SimulationResult

MAX_POINTS = 1000  # points per loop period: far finer than any plot needs
# Measured cost of one (point, trial, sample) of between_samples, s (2-core laptop-class machine).
POINT_SECONDS = 2e-8


def between_samples(result: SimulationResult, true_plant: control.StateSpace | FrictionPlant,
                    points: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """The true state of a run at ``points`` instants per loop period, samples included.

    Over each period the continuous plant is integrated exactly under the voltage held over it
    (the matrix exponential of the ZOH-augmented system, scipy.linalg.expm), from the recorded
    true state at the sample: so at every sample instant it gives back ``result.x``. A
    ``FrictionPlant``'s friction voltage is held over the period as ``SampledFrictionPlant.step``
    holds it (with its ks_feedforward): exact at the samples, and between them for a motor that
    is moving; a motor that friction holds at rest is shown with that held voltage, whose
    motion within the period is a small approximation.

    Parameters
    ----------
    result : SimulationResult
        A run of ``simulate``.
    true_plant : control.StateSpace or FrictionPlant
        The plant the run's true state evolved with: the ``true_plant`` given to ``simulate``,
        or its ``plant`` (the continuous model) when it had none.
    points : int
        Instants per loop period, 1 to MAX_POINTS (1: the samples alone).

    Returns
    -------
    t : numpy.ndarray
        ((steps - 1) * points + 1,) seconds, from the first sample to the last.
    x : numpy.ndarray
        The true state at those times, ((steps - 1) * points + 1, 3), or (trials, ..., 3) as
        ``result.x`` holds trials.

    Raises
    ------
    TypeError
        If result is not a SimulationResult or true_plant is neither a continuous
        control.StateSpace nor a FrictionPlant.
    ValueError
        If points is not a whole number from 1 to MAX_POINTS, true_plant is discrete or not
        3 states and 2 inputs, the run has fewer than 2 samples, or the view would be too big.
    """
    if not isinstance(result, SimulationResult):
        raise TypeError(f"result must be a SimulationResult (from simulate), got {type(result).__name__}")
    points = _checks.count(points, "points", 1, f"a whole number of points per loop period from 1 to {MAX_POINTS}",
                           MAX_POINTS)
    if isinstance(true_plant, FrictionPlant):
        linear, sampled = true_plant.linear, None
    elif isinstance(true_plant, control.StateSpace):
        linear, sampled = _checks.continuous_plant(true_plant, "true_plant"), None
    else:
        raise TypeError(f"true_plant must be a continuous control.StateSpace or a FrictionPlant, "
                        f"got {type(true_plant).__name__}")
    if linear.nstates != 3 or linear.ninputs != 2:
        raise ValueError(f"true_plant must have 3 states and 2 inputs, got {linear.nstates} and {linear.ninputs}")
    dt = result.loop.dt
    x = result.x if result.x.ndim == 3 else result.x[None]  # (trials, steps, 3)
    u = result.u if result.u.ndim == 3 else result.u[None]
    trials, steps = x.shape[:2]
    if steps < 2:
        raise ValueError(f"result must hold at least 2 samples, got {steps}")
    size = trials * ((steps - 1) * points + 1) * 3
    _checks.affordable(size * POINT_SECONDS, 8.0 * size * 3,
                       f"the view of {trials} trials x {steps} samples x {points} points", "use fewer points")
    if isinstance(true_plant, FrictionPlant):
        sampled = true_plant.sampled(dt)
        held = np.empty_like(u)
        for k in range(steps - 1):  # the voltage the motors get, less friction, as the sampled plant holds it
            v = sampled.compensated(x[:, k].T, u[:, k].T)
            held[:, k] = (v - sampled.friction(x[:, k].T, v)).T
    else:
        held = u
    A, B = np.asarray(linear.A, float), np.asarray(linear.B, float)
    augmented = np.zeros((5, 5))
    augmented[:3, :3], augmented[:3, 3:] = A, B
    # One exponential per instant within the period: [x(s); u] = expm(augmented s) [x_k; u_k].
    exps = np.array([scipy.linalg.expm(augmented * (j * dt / points)) for j in range(points)])
    Phi, Gamma = exps[:, :3, :3], exps[:, :3, 3:]
    inner = (np.einsum("jab,tkb->tkja", Phi, x[:, :-1]) + np.einsum("jab,tkb->tkja", Gamma, held[:, :-1]))
    fine = np.concatenate([inner.reshape(trials, (steps - 1) * points, 3), x[:, -1:]], axis=1)
    fine[:, ::points] = x  # the samples exactly as recorded (friction's held motors are exactly at rest there)
    t = result.t[0] + np.arange((steps - 1) * points + 1) * (dt / points)
    return t, fine if result.x.ndim == 3 else fine[0]
