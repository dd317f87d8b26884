"""Closed-loop simulation of the section 4.4 loop against a (possibly different) true plant."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks
from .coupled import FrictionPlant
from .design import PAPER_DESIGN, Design, delay_in_steps
from .loop import StateSpaceLoop
from .model import discretize

# simulate refuses runs whose arrays would need more memory than this (bytes); raise it
# (diffswerve_lite.simulation.MAX_RUN_BYTES = ...) for a bigger run on a bigger machine.
MAX_RUN_BYTES = 2 * 1024**3


def run_bytes(steps: int, trials: int, nstates: int = 3, ninputs: int = 2, noutputs: int = 3) -> int:
    """Memory simulate allocates for a run: the noise, x, y, x_hat and u of every trial-step
    (8-byte floats; x_hat twice while the loop steps), plus the references."""
    per_trial_step = noutputs + nstates + noutputs + 2 * nstates + ninputs
    return 8 * (steps * trials * per_trial_step + steps * nstates)


@dataclass(frozen=True)
class SimulationResult:
    """Arrays of a run; with trials=N every array gains a leading trials axis.

    t: (steps,) seconds. x: true state at t[k]. y: noisy measurement of x[k].
    xhat: the corrected estimate of x[k]. u: volts applied from t[k] to t[k+1].
    r: the reference set at step k, which u[k] drives x[k+1] towards.
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    xhat: np.ndarray
    u: np.ndarray
    r: np.ndarray
    loop: StateSpaceLoop


def simulate(plant, references, design: Design = PAPER_DESIGN, *, true_plant=None, x0=None, trials=1,
             seed=0, measurement_delay=0.0) -> SimulationResult:
    """Run ``design``'s loop on ``plant`` (the controller's model) for len(references) steps.

    The scenario: the true state evolves with ``true_plant`` (default: the model itself),
    sampled with a zero-order hold (a ``FrictionPlant``, notebook 09: the same with static
    friction, stepped by ``SampledFrictionPlant.step``), from ``x0`` (default: rest); each measurement adds seeded
    Gaussian noise of the design's ``meas_std`` and is ``measurement_delay`` seconds old (a
    multiple of dt). With ``trials=N`` the N noisy runs are stepped together, as columns of
    one (3, N) estimate.
    """
    plant = _checks.continuous_plant(plant)
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    if true_plant is None:
        true_plant = plant
    elif not isinstance(true_plant, FrictionPlant):  # a friction plant steps itself (coupled.py)
        true_plant = _checks.continuous_plant(true_plant, "true_plant")
    if (true_plant.nstates, true_plant.ninputs, true_plant.noutputs) != (
            plant.nstates, plant.ninputs, plant.noutputs):
        raise ValueError("true_plant must have the same numbers of states, inputs and outputs as plant")
    n, p = plant.nstates, plant.noutputs
    references = _checks.moderate_array(references, "references")
    if references.ndim != 2 or references.shape[1] != n or references.shape[0] < 1:
        raise ValueError(f"references must have shape (steps, {n}), got shape {references.shape}")
    x0 = np.zeros(n) if x0 is None else _checks.vector(x0, "x0", n)
    trials = _checks.count(trials, "trials", 1, "a positive integer")
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be an integer, got {type(seed).__name__}")
    if seed < 0:
        raise ValueError(f"seed must be zero or positive, got {seed}")
    steps = references.shape[0]
    needed = run_bytes(steps, trials, n, plant.ninputs, p)
    if needed > MAX_RUN_BYTES:
        gib = f"{needed / 1024**3:.1f}" if needed < 10**300 else f"10^{len(str(needed // 1024**3)) - 1}"
        raise ValueError(f"a run of {steps} steps x {trials} trials needs about {gib} GiB, "
                         f"more than diffswerve_lite.simulation.MAX_RUN_BYTES = {MAX_RUN_BYTES / 1024**3:.1f} GiB: "
                         f"use fewer steps or trials, or raise that limit")
    dt = design.dt
    delay_steps = delay_in_steps(measurement_delay, dt)
    loop = design.loop(plant, measurement_delay)
    meas_std = np.asarray(design.meas_std)
    if isinstance(true_plant, FrictionPlant):
        step_true = true_plant.sampled(dt).step  # ZOH with static friction, see SampledFrictionPlant
        C, D = true_plant.C, true_plant.D
    else:
        true_sampled = discretize(true_plant, dt)
        A, B = np.asarray(true_sampled.A, float), np.asarray(true_sampled.B, float)
        C, D = np.asarray(true_sampled.C, float), np.asarray(true_sampled.D, float)

        def step_true(x, u):
            return A @ x + B @ u

    noise = np.random.default_rng(seed).normal(size=(steps, p, trials)) * meas_std[:, None]
    # Recorded per step with trials as columns, as the loop holds them.
    xs, ys, xhats, us = (np.empty((steps, k, trials)) for k in (n, p, n, plant.ninputs))
    x = np.tile(x0[:, None], (1, trials))
    loop.reset(x0, trials=trials)
    x_start = x.copy()
    for k in range(steps):
        # What the sensors see: the state delay_steps samples ago (before the start: x0).
        seen = x if delay_steps == 0 else xs[k - delay_steps] if k >= delay_steps else x_start
        y = C @ seen + D @ loop.u + noise[k]  # measured with the last input still applied
        loop.set_next_r(references[k])
        try:
            loop.correct(y)
        except ValueError:  # the loop refuses a measurement beyond MAX_MAGNITUDE (or inf)
            raise ValueError(f"the run diverged: at step {k} (t = {k * dt:.3f} s) the true state left the "
                             f"range the loop accepts; the design does not stabilize true_plant") from None
        xs[k], ys[k], xhats[k] = x, y, loop.xhat
        loop.predict()
        us[k] = loop.u
        x = step_true(x, loop.u)  # the true plant moves on

    def arrange(a):  # (steps, k, trials) -> (trials, steps, k), or (steps, k) for one trial
        a = a.transpose(2, 0, 1)
        return a[0] if trials == 1 else a

    return SimulationResult(t=np.arange(steps) * dt, x=arrange(xs), y=arrange(ys),
                            xhat=arrange(xhats), u=arrange(us), r=references.copy(), loop=loop)


def rmse(a, b, axis: int = -2) -> np.ndarray:
    """Root-mean-square of a - b along time (axis -2 of a (steps, states) or (trials, steps,
    states) array), one value per state."""
    a, b = _checks.moderate_array(a, "a"), _checks.moderate_array(b, "b")
    if a.shape != b.shape:
        raise ValueError(f"a and b must have the same shape, got {a.shape} and {b.shape}")
    axes = axis if isinstance(axis, tuple) else (axis,)
    if any(isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)) for i in axes):
        raise TypeError(f"axis must be an integer or a tuple of integers, got {axis!r}")
    if a.size == 0 or any(not -a.ndim <= i < a.ndim for i in axes) or len(set(i % a.ndim for i in axes)) < len(axes):
        raise ValueError(f"axis must name distinct axes of a non-empty a (shape {a.shape}), got {axis!r}")
    return np.sqrt(np.mean((a - b) ** 2, axis=axis))


def settling_time(t, signal, target: float, band: float = 0.02) -> float:
    """First time from which ``signal`` stays within ``band`` * |target| of ``target``
    to the end of the run (inf if it is still outside at the last sample)."""
    t, signal = _checks.moderate_array(t, "t"), _checks.moderate_array(signal, "signal")
    if t.ndim != 1 or t.size == 0 or signal.shape != t.shape:
        raise ValueError(f"t and signal must be 1-D, non-empty and of the same length, got shapes "
                         f"{t.shape} and {signal.shape}")
    if (np.diff(t) <= 0).any():
        raise ValueError("t must be strictly increasing")
    target = _checks.finite_scalar(target, "target")
    if target == 0.0:
        raise ValueError("target must be nonzero: the band is a fraction of |target|")
    band = _checks.positive_scalar(band, "band")
    outside = np.abs(signal - target) > band * abs(target)
    if not outside.any():
        return float(t[0])
    last = int(np.nonzero(outside)[0][-1])
    return float(t[last + 1]) if last + 1 < len(t) else math.inf


@dataclass(frozen=True)
class TurnSummary:
    """How a simulated turn went; with several trials, the worst trial for each figure."""

    settling_time: float  # s, 2 % band around the angle (inf: not within the run)
    overshoot: float  # % of the angle
    peak_voltage: float  # V
    wheel_speed_error: float  # motor rad/s, largest |(v_top - v_bottom)/2 - w| during the run
    final_wheel_speed_error: float  # motor rad/s, at the end of the run

    def row(self) -> str:
        settle = "not settled" if math.isinf(self.settling_time) else f"{self.settling_time:.3f} s"
        return (f"{settle:>12s} {self.overshoot:8.2f} % {self.peak_voltage:7.2f} V "
                f"{self.wheel_speed_error:9.2f} {self.final_wheel_speed_error:9.3f}")


TURN_SUMMARY_HEADER = "  settle 2 %   overshoot    peak |u|   max |dw|  final |dw|"


def turn_summary(result: SimulationResult, angle: float, wheel_speed: float = 0.0) -> TurnSummary:
    """Settling time, overshoot, peak voltage and wheel-speed errors of a turn by ``angle``
    (from theta = 0) while the wheel should spin at ``wheel_speed``."""
    if not isinstance(result, SimulationResult):
        raise TypeError(f"result must be a SimulationResult, got {type(result).__name__}")
    angle = _checks.finite_scalar(angle, "angle")
    if angle == 0.0:
        raise ValueError("angle must be nonzero: the settling band is 2 % of |angle|")
    wheel_speed = _checks.finite_scalar(wheel_speed, "wheel_speed")
    x = result.x if result.x.ndim == 3 else result.x[None]
    u = result.u if result.u.ndim == 3 else result.u[None]
    sign = 1.0 if angle >= 0 else -1.0
    wheel_error = np.abs((x[..., 0] - x[..., 1]) / 2 - wheel_speed)
    return TurnSummary(
        settling_time=max(settling_time(result.t, trial[:, 2], angle) for trial in x),
        overshoot=float(max(0.0, (sign * x[..., 2]).max() / abs(angle) - 1.0) * 100),
        peak_voltage=float(np.abs(u).max()),
        wheel_speed_error=float(wheel_error.max()),
        final_wheel_speed_error=float(wheel_error[:, -1].max()))
