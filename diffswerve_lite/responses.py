"""Open-loop step response (Fig. 1) and forced response (Fig. 2), paper sections 3.4-3.5."""

from __future__ import annotations

import control
import numpy as np
from numpy.typing import ArrayLike

from . import _checks
from .model import discretize

# Section 3.5: (samples, V_top, V_bottom) for each phase of the forced input.
FORCED_PHASES = ((5, 12.0, 12.0), (495, 12.0, -12.0), (500, 0.0, 0.0))
# Number of input samples applied when each phase ends: index into forced_response states.
PHASE_ENDS = tuple(int(n) for n in np.cumsum([n for n, _, _ in FORCED_PHASES]))
MAX_SAMPLES = 1_000_000  # step_response's limit on samples (each one is a simulated time step)


def step_response(plant: control.StateSpace, t_final: float = 0.5, samples: int = 501) -> control.TimeResponseData:
    """Unit (1 V) step on each input in turn, from rest, through python-control.

    ``outputs`` has shape (3 outputs, 2 inputs, samples). Scale by a voltage for a
    bigger step: the plant is linear.

    Parameters
    ----------
    plant : control.StateSpace
        A continuous plant.
    t_final : float
        The length of the response, s.
    samples : int
        The number of time points, 2 to ``MAX_SAMPLES``.

    Returns
    -------
    control.TimeResponseData
        The response: ``time`` (s), ``outputs`` and ``states``, one trace per input.

    Raises
    ------
    ValueError
        If t_final is not positive, samples is out of range, or the response overflows.
    """
    plant = _checks.continuous_plant(plant)
    t_final = _checks.positive_scalar(t_final, "t_final")
    samples = _checks.count(samples, "samples", 2, f"an integer from 2 to MAX_SAMPLES = {MAX_SAMPLES}",
                            MAX_SAMPLES)
    with np.errstate(all="ignore"):  # an overflow is refused just below, with its cause
        response = control.step_response(plant, np.linspace(0.0, t_final, samples))
    _checks.finite_result(response.outputs, "the step response",
                          f"t_final = {t_final} s is too long for this plant")
    return response


def forced_schedule(dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The section 3.5 input: 5 samples of 12 V on both motors, 495 of +12/-12 V, 500 of 0 V.

    Parameters
    ----------
    dt : float
        The sample period, s.

    Returns
    -------
    t : numpy.ndarray
        The sample times, s, shape (1000,).
    U : numpy.ndarray
        The inputs, V, shape (2, 1000).

    Raises
    ------
    ValueError
        If dt is not positive or so large that the times overflow.
    """
    dt = _checks.positive_scalar(dt, "dt")
    if dt * (PHASE_ENDS[-1] + 1) > np.finfo(float).max:
        raise ValueError(f"dt must be small enough for the schedule's times to be finite, got {dt}")
    U = np.hstack([np.tile([[top], [bottom]], n) for n, top, bottom in FORCED_PHASES])
    return np.arange(U.shape[1]) * dt, U


def forced_response(plant: control.StateSpace, dt: float, x0: ArrayLike | None = None) -> control.TimeResponseData:
    """Response of the sampled plant (zero-order hold at ``dt``) to ``forced_schedule(dt)``.

    ``states[:, k]`` is the state after k input samples, k = 0..1000, so the response has
    one sample more than the schedule: the state once the last 0 V sample has acted.

    Parameters
    ----------
    plant : control.StateSpace
        A continuous plant.
    dt : float
        The sample period of the zero-order hold, s.
    x0 : array_like, optional
        The initial state (rad/s, rad/s, rad); rest when None.

    Returns
    -------
    control.TimeResponseData
        The response: ``time`` (s), ``inputs`` (V), ``states`` and ``outputs``, 1001 samples.

    Raises
    ------
    ValueError
        If dt is not positive, x0 has the wrong length, or the response overflows.
    """
    plant = _checks.continuous_plant(plant)
    t, U = forced_schedule(dt)
    x0 = np.zeros(plant.nstates) if x0 is None else _checks.vector(x0, "x0", plant.nstates)
    t = np.append(t, len(t) * dt)
    U = np.hstack([U, np.zeros((U.shape[0], 1))])  # never acts: it would drive sample 1001
    with np.errstate(all="ignore"):  # an overflow is refused just below, with its cause
        response = control.forced_response(discretize(plant, dt), t, U, X0=x0)
    _checks.finite_result(response.states, "the forced response",
                          f"x0 = {x0} or dt = {dt} s is too large for this plant")
    return response
