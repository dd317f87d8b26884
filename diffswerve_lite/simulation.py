"""Closed-loop simulation of the section 4.4 loop against a (possibly different) true plant."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from . import _checks
from .coupled import FrictionPlant
from .design import PAPER_DESIGN, Design
from .loop import StateSpaceLoop, delay_in_steps
from .model import discretize

# simulate refuses runs whose arrays would need more memory than this (bytes); raise it
# (diffswerve_lite.simulation.MAX_RUN_BYTES = ...) for a bigger run on a bigger machine.
MAX_RUN_BYTES = 2 * 1024**3
# Measured cost of one loop period of simulate (the loop's correct and predict, the plant's step) and of
# each trial stepped with it, s: 1e-4 and 4e-7 on a 2-core laptop-class machine (3e-4 and 1e-6 with
# the machine shared by five jobs). A run estimated past _checks.MAX_SECONDS is refused before it starts.
STEP_SECONDS = 1e-4
TRIAL_STEP_SECONDS = 4e-7


def run_bytes(steps: int, trials: int, nstates: int = 3, ninputs: int = 2, noutputs: int = 3) -> int:
    """Memory simulate allocates for a run, in bytes.

    The noise, x, y, x_hat and u of every trial-step (8-byte floats; x_hat twice while the loop
    steps), plus the references.

    Parameters
    ----------
    steps : int
        Loop periods in the run.
    trials : int
        Noisy runs stepped together.
    nstates, ninputs, noutputs : int
        The plant's sizes.

    Returns
    -------
    int
        Bytes (``simulate`` refuses a run above ``MAX_RUN_BYTES``).
    """
    per_trial_step = noutputs + nstates + noutputs + 2 * nstates + ninputs
    return 8 * (steps * trials * per_trial_step + steps * nstates)


@dataclass(frozen=True)
class SimulationResult:
    """Arrays of a run; with trials=N every array gains a leading trials axis.

    Parameters
    ----------
    t : numpy.ndarray
        (steps,) seconds.
    x : numpy.ndarray
        True state at t[k], (steps, 3) or (trials, steps, 3).
    y : numpy.ndarray
        Noisy measurement of x[k].
    xhat : numpy.ndarray
        The corrected estimate of x[k].
    u : numpy.ndarray
        Volts applied from t[k] to t[k+1], (steps, 2) or (trials, steps, 2).
    r : numpy.ndarray
        The reference set at step k, which u[k] drives x[k+1] towards, (steps, 3).
    loop : StateSpaceLoop
        The loop that ran, as it was at the end of the run (its own copy: no other run changes it);
        a one-trial run's loop holds one estimate, (3,), N trials' hold (3, N).
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    xhat: np.ndarray
    u: np.ndarray
    r: np.ndarray
    loop: StateSpaceLoop

    @property
    def trials(self) -> int:
        """How many trials the run holds (1 for a run whose arrays have no trials axis)."""
        return self.x.shape[0] if self.x.ndim == 3 else 1

    def __repr__(self) -> str:
        shapes = ", ".join(f"{name} {getattr(self, name).shape}" for name in ("x", "y", "xhat", "u", "r"))
        return (f"SimulationResult({len(self.t)} steps of {self.loop.dt:g} s, t = {self.t[0]:g} .. {self.t[-1]:g} s, "
                f"{self.trials} trial{'s' if self.trials != 1 else ''}; {shapes})")


def simulate(plant: control.StateSpace, references: ArrayLike, design: Design = PAPER_DESIGN, *,
             true_plant: control.StateSpace | FrictionPlant | None = None, x0: ArrayLike | None = None,
             trials: int = 1, seed: int = 0, measurement_delay: float = 0.0, sensor_std: ArrayLike | None = None,
             squeeze: bool | None = True) -> SimulationResult:
    """Run ``design``'s loop on ``plant`` (the controller's model) for len(references) steps.

    The scenario: the true state evolves with ``true_plant`` (default: the model itself),
    sampled with a zero-order hold (a ``FrictionPlant``, notebook 10: the same with static
    friction, stepped by ``SampledFrictionPlant.step``), from ``x0`` (default: rest); each measurement adds seeded
    Gaussian noise, drawn afresh at every sample, of standard deviation ``sensor_std`` per sample
    (default: the numbers of the design's ``meas_std``). That default is *not* the noise the
    design's filter assumes: the filter reads ``meas_std`` as a continuous density (per sqrt(s)),
    as WPILib does, so its per-sample covariance is R_d = meas_std^2 / dt (``kalman.discretize_r``),
    a standard deviation of meas_std / sqrt(dt), about 7.1 times ``meas_std`` at dt = 20 ms. The
    default sensors are that much quieter than the filter assumes; pass
    ``sensor_std = meas_std / sqrt(dt)`` for sensors as noisy as the filter's model.
    Each measurement is ``measurement_delay`` seconds old: any age from 0, a fraction of dt
    included (the sensors then report the state between two samples, reached by the true
    plant's zero-order hold), but a whole number of periods for a design whose latency
    compensation or delay-aware estimate is built for that delay. With ``trials=N`` the N noisy
    runs are stepped together, as columns of one (3, N) estimate.

    Parameters
    ----------
    plant : control.StateSpace
        The controller's model, continuous.
    references : array_like
        (steps, 3): the reference at each step, rad/s, rad/s, rad.
    design : Design
        The controller.
    true_plant : control.StateSpace or FrictionPlant, optional
        The plant the state evolves with; ``plant`` when None.
    x0 : array_like, optional
        The start state, (3,); rest when None.
    trials : int
        Noisy runs stepped together, as columns of one (3, N) estimate.
    seed : int
        The noise's seed (zero or positive).
    measurement_delay : float
        How old each measurement is, s.
    sensor_std : array_like, optional
        The sensors' noise standard deviation per output, per sample (rad/s, rad/s, rad); when
        None, the numbers of the design's meas_std, used per sample (the filter's per-sample
        figure is meas_std / sqrt(dt): see above).
    squeeze : bool or None
        As python-control's: True drops the trials axis of a one-trial run, so that its arrays
        are (steps, k); False keeps it, (1, steps, k). A run of N > 1 trials keeps it always.

    Returns
    -------
    SimulationResult
        The run's arrays and its loop.

    Raises
    ------
    TypeError
        If design is not a Design, a plant is not a control.StateSpace, squeeze is not a bool or None,
        or seed is not an integer.
    ValueError
        If an array has the wrong shape, a number is out of range, the run needs more than
        ``MAX_RUN_BYTES``, the delay is as long as the run (or not whole periods for a design
        built for it), or the run diverges.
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
    trials = _checks.count(trials, "trials", 1, "a positive integer")
    if isinstance(references, np.ndarray) and references.ndim == 2:  # sized before it is copied (a broadcast view)
        _affordable_run(references.shape[0], trials, n, plant.ninputs, p)
    references = _checks.moderate_array(references, "references")
    if references.ndim != 2 or references.shape[1] != n or references.shape[0] < 1:
        raise ValueError(f"references must have shape (steps, {n}), got shape {references.shape}")
    x0 = np.zeros(n) if x0 is None else _checks.vector(x0, "x0", n)
    if squeeze is None:  # python-control's None: the default, which is True here
        squeeze = True
    if not isinstance(squeeze, (bool, np.bool_)):
        raise TypeError(f"squeeze must be True, False or None, got {squeeze!r}")
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be an integer, got {type(seed).__name__}")
    if seed < 0:
        raise ValueError(f"seed must be zero or positive, got {seed}")
    steps = references.shape[0]
    _affordable_run(steps, trials, n, plant.ninputs, p)
    dt = design.dt
    age = _checks.finite_scalar(measurement_delay, "measurement_delay")
    if age < 0.0:
        raise ValueError(f"measurement_delay must be zero or positive, got {age}")
    if not age / dt <= 1e9:
        raise ValueError(f"measurement_delay must be at most 1e9 loop periods of dt = {dt} s, got {age} s")
    whole = design.latency_compensation or design.delay_aware_estimate
    if whole:  # the design is built for this delay: it must be whole periods
        delay_steps, since = delay_in_steps(age, dt), 0.0
    else:  # whole periods back to the sample before the measurement, then ``since`` s on from it
        delay_steps = math.ceil(age / dt - 1e-9)
        since = max(0.0, delay_steps * dt - age)
    if delay_steps >= len(references):
        raise ValueError(f"measurement_delay must be shorter than the run ({len(references)} steps of dt = "
                         f"{dt} s): with {delay_steps} steps of delay no measurement would arrive")
    loop = _fresh_loop(design, plant, age if whole else 0.0)
    meas_std = np.asarray(design.meas_std if sensor_std is None else
                          _checks.vector(sensor_std, "sensor_std", plant.noutputs))
    if (meas_std < 0).any():
        raise ValueError(f"sensor_std must hold standard deviations of zero or more, got {meas_std}")
    if isinstance(true_plant, FrictionPlant):
        step_true = true_plant.sampled(dt).step  # ZOH with static friction, see SampledFrictionPlant
        step_part = true_plant.sampled(since).step if since > 0 else None
        C, D = true_plant.C, true_plant.D
    else:
        step_true, C, D = _linear_step(true_plant, dt)
        step_part = _linear_step(true_plant, since)[0] if since > 0 else None

    noise = np.random.default_rng(seed).normal(size=(steps, p, trials)) * meas_std[:, None]
    # Recorded per step with trials as columns, as the loop holds them.
    recorded = xs, ys, xhats, us = [np.empty((steps, k, trials)) for k in (n, p, n, plant.ninputs)]
    if trials == 1:
        # One trial steps as vectors (3,), not one column (3, 1): the same numbers (numpy's products and the
        # loop's desaturation give identical floats for both), but the loop's per-step checks take their
        # fast path for small vectors, which makes a one-trial run about a third faster. The records are
        # views of the (steps, k, 1) arrays.
        xs, ys, xhats, us = (a[:, :, 0] for a in recorded)
        noise = noise[:, :, 0]
        x = x0.copy()
        loop.reset(x0)
    else:
        x = np.tile(x0[:, None], (1, trials))
        loop.reset(x0, trials=trials)
    xs_all, ys_all, xhats_all, us_all = recorded
    x_start = x.copy()
    for k in range(steps):
        # What the sensors see: the state delay_steps samples ago (before the start: x0).
        if delay_steps == 0:
            seen = x
        elif k < delay_steps:  # before the start the plant sat at x0
            seen = x_start
        else:  # the state since s after sample k - delay_steps (since = 0: at that sample)
            seen = xs[k - delay_steps] if step_part is None else step_part(xs[k - delay_steps], us[k - delay_steps])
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

    def arrange(a):  # (steps, k, trials) -> (trials, steps, k), or (steps, k) for one trial squeezed
        a = a.transpose(2, 0, 1)
        return a[0] if trials == 1 and squeeze else a

    return SimulationResult(t=np.arange(steps) * dt, x=arrange(xs_all), y=arrange(ys_all),
                            xhat=arrange(xhats_all), u=arrange(us_all), r=references.copy(), loop=loop)


# Built loops by (design, plant, delay), so that runs of one design (a notebook's seeds and corners, a slider's
# noise seed) solve its Riccati equations and discretize its plant once: about 15 ms a loop. At most
# MAX_CACHED_LOOPS are kept, the oldest dropped first.
MAX_CACHED_LOOPS = 64
_LOOPS: dict = {}


def _fresh_loop(design, plant, measurement_delay):
    """``design.loop(plant, measurement_delay)``, reset to rest: a copy of the one built for these values.

    The copy's arrays that never change (read-only: the model, the gains) are the cached loop's own,
    the rest (estimate, covariance, last input) its own; the cached loop itself never runs.
    """
    key = (design, measurement_delay, *((M.shape, M.tobytes()) for M in
                                        (np.asarray(getattr(plant, name), float) for name in "ABCD")))
    built = _LOOPS.get(key)
    if built is None:
        built = design.loop(plant, measurement_delay)
        while len(_LOOPS) >= MAX_CACHED_LOOPS:
            _LOOPS.pop(next(iter(_LOOPS)))
        _LOOPS[key] = built
    shared = {}  # deepcopy's memo: these arrays are used as they are
    for part in (built, *vars(built).values()):
        for value in getattr(part, "__dict__", {}).values():
            if isinstance(value, np.ndarray) and not value.flags.writeable:
                shared[id(value)] = value
    return copy.deepcopy(built, shared)


def _affordable_run(steps, trials, n, m, p):
    """Refuse, before anything is allocated, a run past MAX_RUN_BYTES or past _checks.MAX_SECONDS."""
    needed = run_bytes(steps, trials, n, m, p)
    if needed > MAX_RUN_BYTES:
        gib = f"{needed / 1024**3:.1f}" if needed < 10**300 else f"10^{len(str(needed // 1024**3)) - 1}"
        raise ValueError(f"a run of {steps} steps x {trials} trials needs about {gib} GiB, "
                         f"more than diffswerve_lite.simulation.MAX_RUN_BYTES = {MAX_RUN_BYTES / 1024**3:.1f} GiB: "
                         f"use fewer steps or trials, or raise that limit")
    _checks.affordable(steps * (STEP_SECONDS + TRIAL_STEP_SECONDS * trials), 0.0,
                       f"a run of {steps} steps (references) x {trials} trials", "use fewer steps or trials")


def _linear_step(plant, dt):
    """x -> A_d x + B_d u for a linear true plant, with its C and D."""
    sampled = discretize(plant, dt)
    A, B = np.asarray(sampled.A, float), np.asarray(sampled.B, float)

    def step(x, u):
        return A @ x + B @ u

    return step, np.asarray(sampled.C, float), np.asarray(sampled.D, float)


def rmse(a: ArrayLike, b: ArrayLike, axis: int | tuple[int, ...] = -2) -> np.ndarray:
    """Root-mean-square of a - b along time, one value per state.

    Parameters
    ----------
    a, b : array_like
        Arrays of the same shape, (steps, states) or (trials, steps, states).
    axis : int or tuple of int
        The axis (or axes) averaged over; -2 is time.

    Returns
    -------
    numpy.ndarray
        The RMS, in the arrays' units: (states,), or (trials, states) along time alone.

    Raises
    ------
    ValueError
        If the shapes differ, a is empty, or axis names no distinct axes of a.
    TypeError
        If axis is not an integer or a tuple of integers.
    """
    a, b = _checks.moderate_array(a, "a"), _checks.moderate_array(b, "b")
    if a.shape != b.shape:
        raise ValueError(f"a and b must have the same shape, got {a.shape} and {b.shape}")
    axes = axis if isinstance(axis, tuple) else (axis,)
    if any(isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)) for i in axes):
        raise TypeError(f"axis must be an integer or a tuple of integers, got {axis!r}")
    if a.size == 0 or any(not -a.ndim <= i < a.ndim for i in axes) or len(set(i % a.ndim for i in axes)) < len(axes):
        raise ValueError(f"axis must name distinct axes of a non-empty a (shape {a.shape}), got {axis!r}")
    return np.sqrt(np.mean((a - b) ** 2, axis=axis))


def settling_time(t: ArrayLike, signal: ArrayLike, target: float, band: float = 0.02) -> float:
    """First time from which ``signal`` stays within ``band`` * |target| of ``target`` to the end of the run.

    Parameters
    ----------
    t : array_like
        The sample times, s, 1-D and strictly increasing.
    signal : array_like
        The signal at those times, the same length.
    target : float
        Where the signal should settle (nonzero).
    band : float
        The band, a fraction of |target| (2 % by default).

    Returns
    -------
    float
        The time, s; inf if the signal is still outside at the last sample.

    Raises
    ------
    ValueError
        If t and signal are not 1-D, non-empty and of the same length, t is not increasing,
        target is 0, or band is not positive.
    """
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


# A turn has settled when every part of the loop has, not only theta at the sample instants: a
# period-2 limit cycle can put theta back inside its band at every sample while the motors swing
# by 100 rad/s and more at +-12 V (issue 17). So from the settling time to the end of the run:
SPEED_BAND = 10.0  # motor rad/s (2 % of the paper motor's free speed): both mode speeds this close to their goal
INPUT_BAND = 1.0  # V: no input changes by more than this from one sample to the next
FINAL_WINDOW = 1.0  # s: the "end of the run" the final figures look at (see TurnSummary)


# s: a run's last stretch inside every band must last this long to count: 10 samples at 20 ms, 40 at 5 ms.
# profiled_turn's default 0.5 s hold then leaves a turn 0.3 s after its profile to settle (notebook 07's
# runs hold 14-24 samples; its retuned Bryson design entered the bands 6 samples before its run ended).
SETTLE_HOLD = 0.2


def turn_settled_mask(result: SimulationResult, angle: float, wheel_speed: float = 0.0, *,
                      band: float = 0.02) -> np.ndarray:
    """True at each sample (trials, steps) where the turn is inside every band.

    Theta within ``band`` * |angle| of the angle, the common mode (v_top + v_bottom)/2 within
    SPEED_BAND of 0, the differential mode (v_top - v_bottom)/2 within SPEED_BAND of
    ``wheel_speed``, the input's change since the sample before within INPUT_BAND, and no input
    at the loop's voltage limit. A trial's last stretch inside the bands counts only if it
    lasts SETTLE_HOLD = 0.2 s (10 samples at 20 ms) before the run ends; a shorter one is False:
    a run that entered the bands 6 samples before its end cannot tell a settled turn from a
    pass through them.

    Parameters
    ----------
    result : SimulationResult
        The run.
    angle : float
        The turn, rad (from theta = 0).
    wheel_speed : float
        The differential-mode speed the wheel should spin at, motor rad/s.
    band : float
        Theta's band, a fraction of |angle|.

    Returns
    -------
    numpy.ndarray
        Booleans, (trials, steps) (one row for a squeezed one-trial run).

    Notes
    -----
    The bands see a failure once it leaves them: a limit cycle, a saturated end, a wheel off its
    speed. A mode that grows while still inside them is ``still_growing``'s to see, which
    ``turn_settling_time`` (and so ``turn_summary``) also applies: it sees a mode speed's RMS
    ripple growing by more than GROWTH_RATIO = 1.3 in each of the run's last three quarters and
    ending above GROWTH_FLOOR = 0.3 motor rad/s (the first improved design with the differential
    K_a 24 % low). It cannot see a slower growth (1.08-1.15x per quarter: an eigenvalue barely
    outside the unit circle over a run this short) or one still below the floor; such a run is
    called settled (``tests/test_simulation_metrics.py`` shows it). Stability over the
    uncertainty set is the eigenvalues' to decide (``diffswerve_lite.robust.loop_radii``), not a
    run's.
    """
    x = result.x if result.x.ndim == 3 else result.x[None]
    u = result.u if result.u.ndim == 3 else result.u[None]
    common = (x[..., 0] + x[..., 1]) / 2
    differential = (x[..., 0] - x[..., 1]) / 2
    change = np.abs(np.diff(u, axis=1, prepend=u[:, :1])).max(axis=-1)
    limit = result.loop.max_voltage * (1 - 1e-9)
    inside = ((np.abs(x[..., 2] - angle) <= band * abs(angle)) & (np.abs(common) <= SPEED_BAND)
              & (np.abs(differential - wheel_speed) <= SPEED_BAND) & (change <= INPUT_BAND)
              & (np.abs(u).max(axis=-1) < limit))
    final = np.cumprod(inside[:, ::-1], axis=1)[:, ::-1].astype(bool)  # the last stretch inside, per trial
    held = final.sum(axis=1) * result.loop.dt  # s: each sample holds its input for one loop period
    short = held < SETTLE_HOLD * (1 - 1e-9)
    inside[short] &= ~final[short]
    return inside


GROWTH_RATIO = 1.3  # a mode speed's RMS ripple grows by more than this from quarter to quarter ...
GROWTH_FLOOR = 0.3  # motor rad/s: ... over the last three quarters of the run, ending above the noise


def still_growing(result: SimulationResult, wheel_speed: float = 0.0) -> bool:
    """True when a mode speed's ripple grows steadily: an unstable mode that has not yet left the bands.

    The ripple is the RMS about its mean, all trials; it grows over the run's last three
    quarters, by more than GROWTH_RATIO each quarter, and ends above GROWTH_FLOOR. Friction's
    stick-slip, which starts and stops, is not steady growth.

    Parameters
    ----------
    result : SimulationResult
        The run.
    wheel_speed : float
        The differential-mode speed the wheel should spin at, motor rad/s.

    Returns
    -------
    bool
        Whether either mode's ripple grows so (False for a run shorter than 8 steps).
    """
    x = result.x if result.x.ndim == 3 else result.x[None]
    quarter = x.shape[1] // 4
    if quarter < 2:
        return False
    for mode in ((x[..., 0] - x[..., 1]) / 2 - wheel_speed, (x[..., 0] + x[..., 1]) / 2):
        ripples = []
        for k in (1, 2, 3):
            part = mode[:, k * quarter:(k + 1) * quarter] if k < 3 else mode[:, -quarter:]
            ripples.append(float(np.sqrt(np.mean((part - part.mean(axis=1, keepdims=True)) ** 2))))
        if (ripples[2] > GROWTH_FLOOR and ripples[2] > GROWTH_RATIO * ripples[1]
                and ripples[1] > GROWTH_RATIO * ripples[0]):
            return True
    return False


def turn_settling_time(result: SimulationResult, angle: float, wheel_speed: float = 0.0, *,
                       band: float = 0.02) -> float:
    """The worst trial's first time from which ``turn_settled_mask`` holds to the end of the run.

    Never a number for a run that has not settled; an instability too slow to show within the
    run is the eigenvalues' to see (``diffswerve_lite.robust.loop_radii``).

    Parameters
    ----------
    result : SimulationResult
        The run.
    angle : float
        The turn, rad (from theta = 0).
    wheel_speed : float
        The differential-mode speed the wheel should spin at, motor rad/s.
    band : float
        Theta's band, a fraction of |angle|.

    Returns
    -------
    float
        The time, s; inf where a trial is outside at the last sample (a limit cycle, a
        saturated end, a wheel off its speed) or a mode is still growing at the end
        (``still_growing``).
    """
    if still_growing(result, wheel_speed):
        return math.inf
    inside = turn_settled_mask(result, angle, wheel_speed, band=band)
    worst = 0.0
    for trial in inside:
        if not trial[-1]:
            return math.inf
        outside = np.nonzero(~trial)[0]
        worst = max(worst, float(result.t[outside[-1] + 1]) if outside.size else float(result.t[0]))
    return worst


@dataclass(frozen=True)
class TurnSummary:
    """How a simulated turn went; with several trials, the worst trial for each figure.

    ``settled`` is False, and ``settling_time`` inf, unless theta, both mode speeds and the
    input have all settled by the end of the run (``turn_settled_mask``). The final figures are
    the largest over the end of the run: its last FINAL_WINDOW second, or its last quarter if
    that is shorter (a short run's last second would hold the turn itself).

    Parameters
    ----------
    settling_time : float
        s, every band (inf: not settled within the run).
    overshoot : float
        % of the angle.
    peak_voltage : float
        V, largest |u| over the whole run.
    wheel_speed_error : float
        Motor rad/s, largest |(v_top - v_bottom)/2 - w| during the run.
    final_wheel_speed_error : float
        Motor rad/s, largest |(v_top - v_bottom)/2 - w| at the end.
    final_peak_voltage : float
        V, largest |u| at the end.
    final_common_speed : float
        Motor rad/s, largest |(v_top + v_bottom)/2| at the end.
    final_angle_error : float
        Rad, largest |theta - angle| at the end.
    """

    settling_time: float  # s, every band (inf: not settled within the run)
    overshoot: float  # % of the angle
    peak_voltage: float  # V, whole run
    wheel_speed_error: float  # motor rad/s, largest |(v_top - v_bottom)/2 - w| during the run
    final_wheel_speed_error: float  # motor rad/s, largest |(v_top - v_bottom)/2 - w| at the end
    final_peak_voltage: float  # V, largest |u| at the end
    final_common_speed: float  # motor rad/s, largest |(v_top + v_bottom)/2| at the end
    final_angle_error: float  # rad, largest |theta - angle| at the end

    @property
    def settled(self) -> bool:
        """Whether the turn settled within the run (``settling_time`` is finite)."""
        return math.isfinite(self.settling_time)


def turn_summary(result: SimulationResult, angle: float, wheel_speed: float = 0.0, *,
                 band: float = 0.02) -> TurnSummary:
    """How a turn went: settling time, overshoot, voltages and the errors at its end.

    The settling time is every band's (``turn_settling_time``), of a turn by ``angle`` (from
    theta = 0) while the wheel should spin at ``wheel_speed``.

    Parameters
    ----------
    result : SimulationResult
        The run.
    angle : float
        The turn, rad (nonzero).
    wheel_speed : float
        The differential-mode speed the wheel should spin at, motor rad/s.
    band : float
        Theta's band, a fraction of |angle|.

    Returns
    -------
    TurnSummary
        The worst trial's figure for each field.

    Raises
    ------
    TypeError
        If result is not a SimulationResult.
    ValueError
        If angle is 0 or not finite, wheel_speed is not finite, or band is not positive.
    """
    if not isinstance(result, SimulationResult):
        raise TypeError(f"result must be a SimulationResult, got {type(result).__name__}")
    angle = _checks.finite_scalar(angle, "angle")
    if angle == 0.0:
        raise ValueError("angle must be nonzero: the settling band is 2 % of |angle|")
    wheel_speed = _checks.finite_scalar(wheel_speed, "wheel_speed")
    band = _checks.positive_scalar(band, "band")
    x = result.x if result.x.ndim == 3 else result.x[None]
    u = result.u if result.u.ndim == 3 else result.u[None]
    sign = 1.0 if angle >= 0 else -1.0
    wheel_error = np.abs((x[..., 0] - x[..., 1]) / 2 - wheel_speed)
    duration = result.t[-1] - result.t[0] + (result.t[1] - result.t[0] if len(result.t) > 1 else 0.0)
    window = min(FINAL_WINDOW, 0.25 * duration)
    end = result.t >= result.t[-1] - window + 1e-9  # the end of the run (at least its last sample)
    return TurnSummary(
        settling_time=turn_settling_time(result, angle, wheel_speed, band=band),
        overshoot=float(max(0.0, (sign * x[..., 2]).max() / abs(angle) - 1.0) * 100),
        peak_voltage=float(np.abs(u).max()),
        wheel_speed_error=float(wheel_error.max()),
        final_wheel_speed_error=float(wheel_error[:, end].max()),
        final_peak_voltage=float(np.abs(u[:, end]).max()),
        final_common_speed=float(np.abs((x[:, end, 0] + x[:, end, 1]) / 2).max()),
        final_angle_error=float(np.abs(x[:, end, 2] - angle).max()))


# A turn summary as one table row (notebooks 07 and 08): ``TURN_SUMMARY_HEADER`` above the rows, each
# label right-aligned over its column.
TURN_SUMMARY_HEADER = (f"{'settled at':>12s}{'overshoot':>11s}{'peak |u|':>10s}{'end |u|':>10s}{'end |s|':>9s}"
                       f"{'end |dw|':>9s}{'end |dth|':>10s}")


def turn_summary_row(summary: TurnSummary) -> str:
    """One ``TurnSummary`` (``diffswerve_lite.turn_summary``) as a row under ``TURN_SUMMARY_HEADER``.

    Parameters
    ----------
    summary : TurnSummary
        The turn, from ``turn_summary``.

    Returns
    -------
    str
        Settling time (s, or "not settled"), overshoot (%), peak |u| (V), and at the end of the
        run |u| (V), the common-mode speed |s| and the wheel-speed error |dw| (motor rad/s) and
        the angle error |dth| (rad), each right-aligned under its label.

    Raises
    ------
    TypeError
        If summary is not a TurnSummary.
    """
    if not isinstance(summary, TurnSummary):
        raise TypeError(f"summary must be a TurnSummary (from turn_summary), got {type(summary).__name__}")
    settle = "not settled" if not summary.settled else f"{summary.settling_time:.3f} s"
    return (f"{settle:>12s} {summary.overshoot:8.2f} % {summary.peak_voltage:7.2f} V "
            f"{summary.final_peak_voltage:7.2f} V {summary.final_common_speed:8.2f} "
            f"{summary.final_wheel_speed_error:8.2f} {summary.final_angle_error:9.4f}")
