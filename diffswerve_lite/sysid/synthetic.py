"""Logs where the truth is known: the four SysId tests on ``ds.FrictionPlant``, logged as a robot would."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import _checks
from ..coupled import CoupledConstants, FrictionPlant
from .data import DEFAULT_MAX_VOLTAGE, TESTS, Recording, Run

# The cost of a synthetic log, measured on a 2-core laptop-class machine: the plant is stepped once per
# log row in a Python loop (all runs side by side), and about 14 arrays of (rows, 2 motors, runs) floats
# are held.
SECONDS_PER_STEP = 4e-5
SECONDS_PER_SAMPLE = 2e-7
BYTES_PER_SAMPLE = 14 * 8 * 2


def _pair(value, name: str) -> tuple[float, float]:
    if isinstance(value, (tuple, list, np.ndarray)):
        values = tuple(value)
        if len(values) != 2:
            raise ValueError(f"{name} must be a number or a pair (top, bottom), got {len(values)} values")
        return tuple(_checks.positive_scalar(v, name) for v in values)
    number = _checks.positive_scalar(value, name)
    return number, number


def synthetic_recordings(constants: CoupledConstants, modes: str | Sequence[str] = ("common", "differential"), *,
                         seed: int = 0, repeats: int = 1, ramp_rate: float = 0.25, quasistatic_seconds: float = 10.0,
                         step_voltage: float = 6.0, dynamic_seconds: float = 2.0, rest_seconds: float = 0.5,
                         log_period: float = 0.005, clock_jitter: float = 0.001,
                         velocity_period: float | Sequence[float] = 0.02,
                         frame_offsets: Sequence[float] | None = None, encoder_counts: int = 2048,
                         velocity_noise: float = 0.02, max_voltage: float = DEFAULT_MAX_VOLTAGE,
                         name: str = "diffswerve") -> list[Recording]:
    """One Recording per mode in ``modes``: the four SysId tests on a known module, logged as SysId would.

    The tests run ``repeats`` times on ``ds.FrictionPlant(constants)`` (all runs stepped
    together, one column each), logged as SysIdRoutine logs them (routine '<name>-<mode>',
    motors 'top' and 'bottom', rotations and rotations/s).

    - common mode: both motors get the same voltage; differential: opposite voltages;
    - quasistatic: ``ramp_rate`` V/s for ``quasistatic_seconds``; dynamic: a ``step_voltage`` step
      for ``dynamic_seconds``; each after ``rest_seconds`` at 0 V; forward and reverse;
    - the log's clock: ``log_period`` (SysIdRoutine: the 20 ms robot loop) with jitter up to
      +-``clock_jitter`` (in 0.5 ms steps); the voltage is set at each log row and held (a
      zero-order hold, stepped exactly);
    - the measurement: each motor's CAN status frame every ``velocity_period`` (one for both, or
      one per motor) on its own clock, offset by ``frame_offsets`` (per motor; random in
      [0, period) per run and motor when None); the log row that first sees a frame holds the
      state at that row's time (the log stamps a value when it is measured: no CAN latency), and
      the rows after it repeat it until the next frame; velocity with Gaussian noise
      ``velocity_noise`` rot/s while moving (at rest the encoder does not tick: exactly 0),
      position quantized to 1/``encoder_counts`` rotation;
    - the logged voltage is the commanded one; the motors get it clipped to +-``max_voltage``.

    A log estimated to take more than ``diffswerve_lite._checks.MAX_SECONDS`` or ``MAX_BYTES`` (from
    its rows and runs) is refused before anything is allocated.

    Parameters
    ----------
    constants : CoupledConstants
        The true module.
    modes : str or sequence of str
        'common', 'differential' or both.
    seed : int
        The random generator's seed, 0 or more (clock jitter, frame phases, noise).
    repeats : int
        Runs of each test, 1 to 1000.
    ramp_rate : float
        The quasistatic ramp, V/s.
    quasistatic_seconds : float
        Each quasistatic test's length, s.
    step_voltage : float
        The dynamic test's step, V.
    dynamic_seconds : float
        Each dynamic test's length, s.
    rest_seconds : float
        Rest at 0 V before each test, s.
    log_period : float
        The log's period, s.
    clock_jitter : float
        The log clock's jitter, s, in [0, log_period).
    velocity_period : float or pair of float
        The CAN status frame's period, s: one for both motors, or (top, bottom).
    frame_offsets : pair of float, optional
        Each motor's first frame, s after the log's start, in [0, its period); random when None.
    encoder_counts : int
        Counts per rotation.
    velocity_noise : float
        The velocity's noise while moving, rot/s (standard deviation).
    max_voltage : float
        The motors' voltage clip, V.
    name : str
        The routines' name prefix.

    Returns
    -------
    list of Recording
        One per mode.

    Raises
    ------
    TypeError
        If constants is not a CoupledConstants.
    ValueError
        If a mode or an option is out of range, or the log would be too large.
    """
    if not isinstance(constants, CoupledConstants):
        raise TypeError(f"constants must be a CoupledConstants, got {type(constants).__name__}")
    modes = (modes,) if isinstance(modes, str) else tuple(modes)
    if not modes or any(mode not in ("common", "differential") for mode in modes):
        raise ValueError(f"mode must be 'common' or 'differential', got {modes!r}")
    seed = _checks.count(seed, "seed", 0, "a non-negative integer (the random generator's seed)")
    repeats = _checks.count(repeats, "repeats", 1, "a positive integer", 1000)
    encoder_counts = _checks.count(encoder_counts, "encoder_counts", 1, "a positive integer")
    log_period = _checks.positive_scalar(log_period, "log_period")
    clock_jitter = _checks.finite_scalar(clock_jitter, "clock_jitter")
    if not 0 <= clock_jitter < log_period:
        raise ValueError(f"clock_jitter must be in [0, log_period), got {clock_jitter}")
    for value, label in ((ramp_rate, "ramp_rate"), (quasistatic_seconds, "quasistatic_seconds"),
                         (step_voltage, "step_voltage"), (dynamic_seconds, "dynamic_seconds")):
        _checks.positive_scalar(value, label)
    periods = _pair(velocity_period, "velocity_period")
    if frame_offsets is not None:
        offsets = tuple(_checks.finite_scalar(v, "frame_offsets") for v in frame_offsets) \
            if isinstance(frame_offsets, (tuple, list, np.ndarray)) else ()
        if len(offsets) != 2 or not all(0 <= o < p for o, p in zip(offsets, periods)):
            raise ValueError(f"frame_offsets must be a pair (top, bottom), each in [0, its velocity_period), got "
                             f"{frame_offsets!r}")
    rest_seconds = _checks.finite_scalar(rest_seconds, "rest_seconds")
    if rest_seconds < 0:
        raise ValueError(f"rest_seconds must be zero or positive, got {rest_seconds}")
    _checks.finite_scalar(velocity_noise, "velocity_noise")
    columns = [(test, r) for _ in modes for r in range(repeats) for test in TESTS]
    longest = rest_seconds + max(quasistatic_seconds, dynamic_seconds)
    rows = longest / (log_period - clock_jitter) + 2  # a float: it may be beyond any integer
    _checks.affordable(rows * SECONDS_PER_STEP + rows * len(columns) * SECONDS_PER_SAMPLE,
                       rows * len(columns) * BYTES_PER_SAMPLE,
                       "synthetic_recordings with these quasistatic_seconds, dynamic_seconds, rest_seconds, log_period "
                       "and repeats", "use a longer log_period, shorter tests or fewer repeats")
    rng = np.random.default_rng(seed)
    durations = np.array([rest_seconds + (quasistatic_seconds if test.startswith("quasistatic") else dynamic_seconds)
                          for test, _ in columns])
    jitter_steps = np.arange(-clock_jitter, clock_jitter + 1e-12, 0.0005) if clock_jitter else np.zeros(1)
    steps = int(math.ceil(durations.max() / (log_period - clock_jitter))) + 1
    dts = log_period + rng.choice(jitter_steps, size=steps - 1)
    t = np.concatenate([[0.0], np.cumsum(dts)])
    plant = FrictionPlant(constants, max_voltage=max_voltage)
    sampled = {dt: plant.sampled(dt) for dt in np.unique(dts)}
    direction = np.array([1.0 if test.endswith("forward") else -1.0 for test, _ in columns])
    quasistatic = np.array([test.startswith("quasistatic") for test, _ in columns])
    moving = np.maximum(t[:, None] - rest_seconds, 0.0)
    commanded = direction * np.where(quasistatic, ramp_rate * moving, np.where(moving > 0, step_voltage, 0.0))
    commanded = np.where(t[:, None] >= rest_seconds, commanded, 0.0)  # (steps, columns), top motor
    other = np.repeat([1.0 if mode == "common" else -1.0 for mode in modes], repeats * len(TESTS))  # V_bottom/V_top
    # Every row's voltages at once (elementwise, so the same floats as row by row): the loop below only steps.
    applied = np.clip(np.stack([commanded, other * commanded], axis=1), -max_voltage, max_voltage)  # (rows, 2, runs)
    steppers = [sampled[dt].step for dt in dts]
    x = np.zeros((3, len(columns)))
    speeds = np.zeros((steps, 2, len(columns)))  # motor rad/s
    for k in range(steps - 1):
        speeds[k] = x[:2]
        x = steppers[k](x, applied[k])
    speeds[-1] = x[:2]
    positions = np.concatenate([np.zeros((1, 2, len(columns))),
                                np.cumsum((speeds[1:] + speeds[:-1]) / 2 * dts[:, None, None], axis=0)])
    velocity = np.zeros((steps, 2, len(columns)))
    position = np.zeros((steps, 2, len(columns)))
    for j in range(len(columns)):
        for m in range(2):  # each motor has its own status frame: its own phase and period, as on a real CAN bus
            offset = frame_offsets[m] if frame_offsets is not None else rng.uniform(0, periods[m])
            frames = np.arange(offset, t[-1] + periods[m], periods[m])
            row_of_frame = np.minimum(np.searchsorted(t, frames), steps - 1)  # the row that first sees the frame
            frame_of_row = np.searchsorted(frames, t, side="right") - 1  # the last frame a row has seen
            true_velocity = speeds[row_of_frame, m, j] / (2 * math.pi)
            noise = rng.normal(0.0, velocity_noise, true_velocity.shape) if velocity_noise else 0.0
            frame_velocity = true_velocity + np.where(true_velocity != 0.0, noise, 0.0)  # at rest no encoder tick
            frame_position = np.round(positions[row_of_frame, m, j] / (2 * math.pi) * encoder_counts) / encoder_counts
            seen = frame_of_row >= 0
            velocity[seen, m, j] = frame_velocity[frame_of_row[seen]]
            position[seen, m, j] = frame_position[frame_of_row[seen]]
    recordings = []
    per_mode = repeats * len(TESTS)
    for k, mode in enumerate(modes):
        runs, start = [], 0.0
        for j in range(k * per_mode, (k + 1) * per_mode):
            n = int(np.searchsorted(t, durations[j], side="right"))
            volts = np.column_stack([commanded[:n, j], other[j] * commanded[:n, j]])
            runs.append(Run(columns[j][0], t[:n] + start, volts, position[:n, :, j], velocity[:n, :, j]))
            start += t[n - 1] + 1.0  # the next test starts a second later, as a team would run them
        recordings.append(Recording(f"{name}-{mode}", ("top", "bottom"), "rotations", runs))
    return recordings


def synthetic_recording(constants: CoupledConstants, mode: str = "common",
                        **options: float | int | str | Sequence[float]) -> Recording:
    """``synthetic_recordings`` for one mode.

    Parameters
    ----------
    constants : CoupledConstants
        The true module.
    mode : str
        'common' or 'differential'.
    **options : float, int, str or pair of float
        ``synthetic_recordings``' keywords.

    Returns
    -------
    Recording
        The routine '<name>-<mode>'.
    """
    if not isinstance(mode, str):
        raise ValueError(f"mode must be 'common' or 'differential', got {mode!r:.60}")
    (recording,) = synthetic_recordings(constants, (mode,), **options)
    return recording


# Modules for exercises: their logs come from example_recording, their constants stay here, so a
# notebook can ask for a fit without printing the answer beside it.
EXAMPLE_TEAMS = {"another team": dict(kv=0.0195, ka_common=0.0006, ka_differential=0.0024, ks=0.15)}  # SI, V


def example_recording(team: str = "another team", mode: str = "common", *, seed: int = 2,
                      **options: float | int | str) -> Recording:
    """``synthetic_recording`` of one of ``EXAMPLE_TEAMS``' modules (for exercises).

    Parameters
    ----------
    team : str
        A key of ``EXAMPLE_TEAMS``.
    mode : str
        'common' or 'differential'.
    seed : int
        The random generator's seed.
    **options : float, int or str
        ``synthetic_recordings``' keywords.

    Returns
    -------
    Recording
        The routine.

    Raises
    ------
    ValueError
        If team is not one of ``EXAMPLE_TEAMS``.
    """
    if not isinstance(team, str) or team not in EXAMPLE_TEAMS:
        raise ValueError(f"team must be one of {sorted(EXAMPLE_TEAMS)}, got {team!r}")
    return synthetic_recording(CoupledConstants(**EXAMPLE_TEAMS[team]), mode, seed=seed, **options)
