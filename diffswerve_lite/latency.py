"""Measurement delay: is the delayed loop stable, and up to what delay? (notebook 09)

A measurement that is d samples old makes the loop a bigger linear system. Its state is the
true state x_k, the delay line x_{k-1} .. x_{k-d} the sensors still have to report, the
Kalman filter's estimate (3 states, or 5 with the input error), and for a delay-aware estimate
the d inputs u_{k-d} .. u_{k-1} it replays. With the reference held (feedforward 0) and no
saturation, one loop period maps that state linearly to the next one; the loop is stable when
every eigenvalue of that matrix lies inside the unit circle. Saturation is left out, so an
unstable loop shows here as a growing mode and in a simulation as a saturated limit cycle.
"""

from __future__ import annotations

import math

import control
import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from . import _checks
from .design import Design
from .loop import MAX_DELAY_STEPS, StateSpaceLoop, delay_in_steps

# Measured costs (s) of one delayed_loop_radius: building the design's loop, the matrix (a few
# products of its blocks, batched), and its eigenvalues (single-thread LAPACK: 3e-9 s per size^3,
# taken 3x for a slower laptop). max_stable_delay adds them up.
LOOP_SECONDS = 0.05
EIGENVALUE_SECONDS = 1e-8  # per size^3


# Loops built by (design, the delay it is built for, the plant's matrices), shared by every
# delayed_loop_matrix and loop_radii that asks for the same one: max_stable_delay builds one loop per
# delay searched, and a robustness table asks for the same design several times. Only a design with
# latency compensation or a delay-aware estimate builds a different loop for each delay. At most
# MAX_SHARED_LOOPS are kept, the oldest dropped first.
MAX_SHARED_LOOPS = 32
_SHARED_LOOPS: dict = {}


def shared_loop(design: Design, plant: control.StateSpace, measurement_delay: float = 0.0) -> StateSpaceLoop:
    """``design.loop(plant, measurement_delay)``, built once and shared: read its matrices, never step it.

    ``loop_matrices`` reads a loop's gains and models and nothing else, so every eigenvalue check of
    one design can use one loop.

    Parameters
    ----------
    design : Design
        The controller.
    plant : control.StateSpace
        The controller's model, continuous.
    measurement_delay : float
        How old each measurement is, s (a whole number of loop periods); it changes the loop only
        where the design's latency compensation or delay-aware estimate uses it.

    Returns
    -------
    StateSpaceLoop
        The shared loop (at rest; ``simulate`` runs its own copies).

    Raises
    ------
    TypeError
        If design is not a Design, or plant is not a control.StateSpace.
    ValueError
        If measurement_delay is not a whole number of loop periods up to ``MAX_DELAY_STEPS``.
    """
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    plant = _checks.continuous_plant(plant)
    steps = delay_in_steps(measurement_delay, design.dt)
    used = steps if design.latency_compensation or design.delay_aware_estimate else 0  # what design.loop uses
    matrices = (np.asarray(getattr(plant, name), float) for name in "ABCD")
    key = (design, used, *((M.shape, M.tobytes()) for M in matrices))
    loop = _SHARED_LOOPS.pop(key, None)
    if loop is None:
        loop = design.loop(plant, used * design.dt)
        while len(_SHARED_LOOPS) >= MAX_SHARED_LOOPS:
            _SHARED_LOOPS.pop(next(iter(_SHARED_LOOPS)))
    _SHARED_LOOPS[key] = loop  # the most recently used last
    return loop


def _radius_cost(plant, design, d: int) -> float:
    """Estimated seconds of delayed_loop_radius at a delay of d samples (from the matrix size)."""
    n, m = plant.nstates, plant.ninputs
    size = n + n * d + m * d + n + (0 if design.input_error_std is None else m)  # loop_matrices' state
    return LOOP_SECONDS + EIGENVALUE_SECONDS * size**3


def loop_matrices(loop: StateSpaceLoop, A: ArrayLike, B: ArrayLike, measurement_age: ArrayLike) -> np.ndarray:
    """The matrices that advance ``loop`` one period on a batch of true plants.

    Reference held, no saturation, no noise, no friction.

    State order: x_k (3), x_{k-1} .. x_{k-D} (3 D), u_{k-1} .. u_{k-D} (2 D), the filter's
    estimate (3, or 5 with the input error); D is the largest whole number of periods any
    plant's measurement (or the loop's delay-aware replay) reaches back.

    Parameters
    ----------
    loop : StateSpaceLoop
        The loop (``design.loop(plant, assumed_delay)``).
    A : array_like
        The true plants' continuous A, (P, 3, 3).
    B : array_like
        The true plants' continuous B, (P, 3, 2).
    measurement_age : array_like
        (P,): how old each measurement is, in seconds, any real number from 0 (fractions of
        dt included: the sensors report the state at t_k - age, reached by the zero-order hold
        from the sample before).

    Returns
    -------
    numpy.ndarray
        (P, size, size), one matrix per true plant.

    Raises
    ------
    TypeError
        If loop is not a StateSpaceLoop.
    ValueError
        If A, B and measurement_age are not (P, n, n), (P, n, m) and (P,) for the loop's n and m,
        or an age is negative, not finite, or more than ``MAX_DELAY_STEPS`` loop periods.
    """
    if not isinstance(loop, StateSpaceLoop):
        raise TypeError(f"loop must be a StateSpaceLoop, got {type(loop).__name__}")
    A, B = _checks.moderate_array(A, "A"), _checks.moderate_array(B, "B")
    ages = _checks.moderate_array(measurement_age, "measurement_age")
    n, m = loop.nstates, loop.ninputs
    if A.ndim != 3 or A.shape[1:] != (n, n) or B.shape != (A.shape[0], n, m) or ages.shape != (A.shape[0],):
        raise ValueError(f"A, B and measurement_age must have shapes (P, {n}, {n}), (P, {n}, {m}) and (P,), got "
                         f"{A.shape}, {B.shape} and {ages.shape}")
    if (ages < 0).any() or (ages > MAX_DELAY_STEPS * loop.dt).any():
        raise ValueError(f"measurement_age must hold ages from 0 to MAX_DELAY_STEPS = {MAX_DELAY_STEPS} loop periods "
                         f"({MAX_DELAY_STEPS * loop.dt:g} s), got {ages.min():g} to {ages.max():g} s")
    plants = B.shape[0]
    dt = loop.dt
    reach = np.ceil(ages / dt - 1e-9).astype(int)  # whole periods back to the sample before
    since = reach * dt - ages  # s, from that sample to the measurement instant
    aware = loop.measurement_delay_steps
    D = max(int(reach.max()), aware)
    K, L = loop.controller.K, loop.observer.K  # LQR gain, Kalman gain (filter form)
    A_f, B_f, C_f = loop.observer.A_d, loop.observer.B_d, loop.observer.C
    A_m, B_m = loop.feedforward.A_d, loop.feedforward.B_d  # the controller's model
    nf = A_f.shape[0]
    size = n + n * D + m * D + nf
    A_d, B_d = _zero_order_hold(A, B, np.full(plants, dt))
    A_s, B_s = _zero_order_hold(A, B, since)  # from the sample before to the measurement

    # Every block below is a linear map of the state z, held as its matrix: rows (P, k, size).
    z = np.broadcast_to(np.eye(size), (plants, size, size))
    states = z[:, :n + n * D].reshape(plants, D + 1, n, size)  # x_k, x_{k-1} .. x_{k-D}
    inputs = z[:, n + n * D:n + n * D + m * D].reshape(plants, D, m, size)  # u_{k-1} .. u_{k-D}
    xf = z[:, n + n * D + m * D:]
    pick = np.arange(plants)
    if D:  # u_{k-reach}, held over the measured part of that period (none where reach = 0)
        held_input = np.where((reach > 0)[:, None, None], inputs[pick, np.maximum(reach - 1, 0)], 0.0)
    else:
        held_input = np.zeros((plants, m, size))
    y = A_s @ states[pick, reach] + B_s @ held_input  # what the sensors report
    xf = xf + L @ (y - C_f @ xf)  # correct (D = 0)
    error = xf[:, n:]  # the input-error estimate (none without it)
    xhat = xf[:, :n]
    if aware:  # bring the old estimate up to now through the inputs applied since
        for j in range(aware - 1, -1, -1):  # u_{k-d} first
            applied = inputs[:, j] + error if nf > n else inputs[:, j]
            xhat = A_m @ xhat + B_m @ applied
    u = -K @ xhat - error if nf > n else -K @ xhat  # feedback on r - x_hat with r = 0
    xf_next = A_f @ xf + B_f @ (inputs[:, aware - 1] if aware else u)  # the lagging filter: u_{k-d}
    x_next = A_d @ states[:, 0] + B_d @ u
    return np.concatenate([x_next, states[:, :D].reshape(plants, n * D, size),
                           np.concatenate([u[:, None], inputs[:, :D - 1]], axis=1).reshape(plants, m * D, size)
                           if D else np.zeros((plants, 0, size)), xf_next], axis=1)


def _zero_order_hold(A, B, times):
    """Batched zero-order hold: e^(A t) and the integral of e^(A s) ds B over t, per plant.

    python-control discretizes one system at a time; a robustness sweep needs hundreds, so
    this is one batched scipy expm of the augmented matrix [[A, B], [0, 0]] t.
    """
    plants, n, m = B.shape
    M = np.zeros((plants, n + m, n + m))
    M[:, :n, :n], M[:, :n, n:] = A, B
    E = scipy.linalg.expm(M * np.asarray(times, float)[:, None, None])
    return E[:, :n, :n], E[:, :n, n:]


def delayed_loop_matrix(plant: control.StateSpace, design: Design, measurement_delay: float = 0.0, *,
                        true_plant: control.StateSpace | None = None) -> np.ndarray:
    """The matrix that advances the delayed closed loop one period.

    Reference held, no saturation, no noise; built from the same LQR, Kalman filter and
    feedforward that ``design.loop(plant, measurement_delay)`` runs, against ``true_plant``.

    State order: x_k (3), x_{k-1} .. x_{k-d} (3 d), u_{k-1} .. u_{k-d} (2 d), the filter's
    estimate (3 or 5); see ``loop_matrices``.

    Parameters
    ----------
    plant : control.StateSpace
        The controller's model, continuous.
    design : Design
        The controller.
    measurement_delay : float
        How old each measurement is, s (a whole number of loop periods).
    true_plant : control.StateSpace, optional
        The plant the loop runs on, continuous; ``plant`` when None.

    Returns
    -------
    numpy.ndarray
        The square matrix, (size, size).

    Raises
    ------
    TypeError
        If design is not a Design, or a plant is not a control.StateSpace.
    ValueError
        If true_plant's sizes differ from plant's, or measurement_delay is not a whole number
        of loop periods up to ``MAX_DELAY_STEPS``.
    """
    plant = _checks.continuous_plant(plant)
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    true_plant = plant if true_plant is None else _checks.continuous_plant(true_plant, "true_plant")
    if (true_plant.nstates, true_plant.ninputs, true_plant.noutputs) != (plant.nstates, plant.ninputs, plant.noutputs):
        raise ValueError(f"true_plant must have the same numbers of states, inputs and outputs as plant "
                         f"({plant.nstates}, {plant.ninputs}, {plant.noutputs}), got ({true_plant.nstates}, "
                         f"{true_plant.ninputs}, {true_plant.noutputs})")
    d = delay_in_steps(measurement_delay, design.dt)  # at most MAX_DELAY_STEPS
    loop = shared_loop(design, plant, measurement_delay)
    A, B = np.asarray(true_plant.A, float)[None], np.asarray(true_plant.B, float)[None]
    return loop_matrices(loop, A, B, [d * design.dt])[0]


def delayed_loop_radius(plant: control.StateSpace, design: Design, measurement_delay: float = 0.0, *,
                        true_plant: control.StateSpace | None = None) -> float:
    """The largest |eigenvalue| of ``delayed_loop_matrix``: below 1 is stable, above 1 grows.

    Parameters
    ----------
    plant : control.StateSpace
        The controller's model, continuous.
    design : Design
        The controller.
    measurement_delay : float
        How old each measurement is, s (a whole number of loop periods).
    true_plant : control.StateSpace, optional
        The plant the loop runs on, continuous; ``plant`` when None.

    Returns
    -------
    float
        The spectral radius of the delayed loop.

    Raises
    ------
    TypeError
        If design is not a Design, or a plant is not a control.StateSpace.
    ValueError
        As ``delayed_loop_matrix``, or if the eigenvalues would take too long.
    """
    plant = _checks.continuous_plant(plant)
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    d = delay_in_steps(measurement_delay, design.dt)  # at most MAX_DELAY_STEPS
    _checks.affordable(_radius_cost(plant, design, d), 0.0, f"measurement_delay = {measurement_delay} s "
                       f"({d} samples)", "use a shorter delay")
    matrix = delayed_loop_matrix(plant, design, measurement_delay, true_plant=true_plant)
    return float(np.abs(np.linalg.eigvals(matrix)).max())


def max_stable_delay(plant: control.StateSpace, design: Design, *, true_plant: control.StateSpace | None = None,
                     max_delay: float = 0.2) -> float | None:
    """The longest measurement delay, in seconds, for which the delayed loop is stable.

    Searched in whole loop periods from 0 up to ``max_delay``. The design's latency
    compensation and delay-aware estimate are applied for each delay, as ``design.loop(plant,
    delay)`` would apply them.

    Parameters
    ----------
    plant : control.StateSpace
        The controller's model, continuous.
    design : Design
        The controller.
    true_plant : control.StateSpace, optional
        The plant the loop runs on, continuous; ``plant`` when None.
    max_delay : float
        The longest delay searched, s: every whole number of loop periods up to it (at most
        ``MAX_DELAY_STEPS`` of them).

    Returns
    -------
    float or None
        The delay, s, a whole number of loop periods: the longest searched if all are stable,
        None if even an up-to-date measurement (0 s) is not.

    Raises
    ------
    TypeError
        If design is not a Design, or a plant is not a control.StateSpace.
    ValueError
        If max_delay is negative, not finite or beyond ``MAX_DELAY_STEPS`` loop periods, the
        search would take too long, or true_plant's sizes differ from plant's.
    """
    plant = _checks.continuous_plant(plant)
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    max_delay = _checks.finite_scalar(max_delay, "max_delay")
    if not 0.0 <= max_delay <= MAX_DELAY_STEPS * design.dt * (1 + 1e-9):
        raise ValueError(f"max_delay must be from 0 to MAX_DELAY_STEPS = {MAX_DELAY_STEPS} loop periods of dt = "
                         f"{design.dt} s ({MAX_DELAY_STEPS * design.dt:g} s; diffswerve_lite.loop), got {max_delay} s")
    max_steps = math.floor(max_delay / design.dt + 1e-9)  # whole periods up to max_delay
    aware = " and a delay-aware estimate" if design.delay_aware_estimate else ""
    _checks.affordable(sum(_radius_cost(plant, design, d) for d in range(max_steps + 1)), 0.0,
                       f"max_delay = {max_delay} s{aware} (up to {max_steps + 1} delayed loops)",
                       "use a smaller max_delay")
    for d in range(max_steps + 1):
        if delayed_loop_radius(plant, design, d * design.dt, true_plant=true_plant) >= 1.0:
            return None if d == 0 else (d - 1) * design.dt
    return max_steps * design.dt
