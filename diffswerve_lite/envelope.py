"""Where a design turns near the limit, and where it does not (notebook 07).

``turn_envelope`` sweeps constant sets, loop periods, turn angles and wheel speeds. At each
point it simulates the design on ``profiled_turn`` (worst of a few noisy trials) and compares
the settling time with the least time in which the sampled model can enter the same band and
stay there (``time_optimal_turn(band=...)``, the wheel free to swing), and with the same
bound when the wheel speed must be held. Both bounds use the same band as the settling time,
so a ratio below 1 cannot occur.

The band is ``band`` * |angle| with an absolute floor ``floor`` (rad): a 2 % band on a 5 degree
turn is 0.0017 rad, well inside the estimate's noise, and no controller settles in it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import _checks
from .design import IMPROVED_DESIGN, Design
from .model import ModuleConstants, plant_model
from .simulation import simulate, turn_settling_time
from .turning import profiled_turn, time_optimal_turn

MAX_POINTS = 2000  # a bigger sweep is refused: each point is a simulation and two LPs


def settling_band(angle: float, band: float = 0.02, floor: float = 0.01) -> float:
    """The settling band as a fraction of |angle|: max(band, floor / |angle|).

    Parameters
    ----------
    angle : float
        The turn, rad (nonzero).
    band : float
        The band as a fraction of |angle|.
    floor : float
        The band's absolute floor, rad (zero or positive).

    Returns
    -------
    float
        The fraction of |angle|, below 1.

    Raises
    ------
    ValueError
        If angle is zero, floor is negative, or the band would not be less than the turn.
    """
    angle = _checks.finite_scalar(angle, "angle")
    band = _checks.positive_scalar(band, "band")
    floor = _checks.finite_scalar(floor, "floor")
    if floor < 0.0 or angle == 0.0:
        raise ValueError("floor must be zero or positive and angle nonzero")
    fraction = max(band, floor / abs(angle))
    if fraction >= 1.0:
        raise ValueError(f"the band (floor {floor} rad on a {angle} rad turn) must be less than the turn")
    return fraction


@dataclass(frozen=True)
class TurnEnvelope:
    """A sweep; every array is indexed [constants, dt, angle, wheel speed fraction].

    Parameters
    ----------
    constants : tuple of ModuleConstants
        The constant sets swept.
    dts : tuple of float
        The loop periods swept, s.
    angles : tuple of float
        The turn angles swept, rad.
    fractions : tuple of float
        The wheel speeds swept, fractions of each set's free speed.
    settle : numpy.ndarray
        Worst settling time over the trials, s, every band (theta, both mode speeds, the
        input: ``turn_settling_time``; inf: not settled in the run).
    band_limit : numpy.ndarray
        Least time to enter the band and stay (wheel free), s.
    held_limit : numpy.ndarray
        The same with (v_top - v_bottom)/2 held at the wheel speed, s.
    """

    constants: tuple
    dts: tuple
    angles: tuple
    fractions: tuple
    settle: np.ndarray
    band_limit: np.ndarray
    held_limit: np.ndarray

    @property
    def ratio(self) -> np.ndarray:
        """settle / band_limit: 1 is the physical limit, inf is never settled."""
        return self.settle / self.band_limit

    @property
    def ratio_held(self) -> np.ndarray:
        """settle / held_limit: how close to what is possible while holding the wheel speed."""
        return self.settle / self.held_limit


def turn_envelope(constants: Sequence[ModuleConstants] = (ModuleConstants(),), dts: Sequence[float] = (0.02,),
                  angles: Sequence[float] = (math.pi / 2,), fractions: Sequence[float] = (0.0,), *,
                  design: Design = IMPROVED_DESIGN, trials: int = 3, seed: int = 0, band: float = 0.02,
                  floor: float = 0.01, hold: float = 0.5) -> TurnEnvelope:
    """Sweep ``design`` over constant sets, loop periods, turn angles and wheel speeds.

    At each point: the worst settling time of a few noisy trials on ``profiled_turn``, and the
    two least times the sampled model allows (see the module docstring).

    Parameters
    ----------
    constants : sequence of ModuleConstants
        The constant sets.
    dts : sequence of float
        The loop periods, s.
    angles : sequence of float
        The turn angles, rad.
    fractions : sequence of float
        The wheel speeds, fractions of each set's free speed, in [0, 1).
    design : Design
        The design simulated at each point.
    trials : int
        Noisy trials per point (the worst counts).
    seed : int
        The noise's seed.
    band : float
        The settling band, a fraction of |angle| (``settling_band``).
    floor : float
        The band's absolute floor, rad.
    hold : float
        How long the profiled turn holds its end, s (``profiled_turn``).

    Returns
    -------
    TurnEnvelope
        The sweep.

    Raises
    ------
    TypeError
        If constants holds something else than ModuleConstants, or design is not a Design.
    ValueError
        If a value is out of range or the sweep has more than ``MAX_POINTS`` points.
    """
    constants, dts, angles, fractions = (_checks.sequence(v, name) for v, name in (
        (constants, "constants"), (dts, "dts"), (angles, "angles"), (fractions, "fractions")))
    for c in constants:
        if not isinstance(c, ModuleConstants):
            raise TypeError(f"constants must hold ModuleConstants, got {type(c).__name__}")
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    dts = tuple(_checks.positive_scalar(dt, "dts") for dt in dts)
    angles = tuple(_checks.finite_scalar(a, "angles") for a in angles)
    fractions = tuple(_checks.finite_scalar(f, "fractions") for f in fractions)
    if any(not 0.0 <= f < 1.0 for f in fractions):
        raise ValueError(f"fractions must be in [0, 1), got {fractions}")
    shape = (len(constants), len(dts), len(angles), len(fractions))
    if not 0 < math.prod(shape) <= MAX_POINTS:
        raise ValueError(f"the sweep must have 1 to {MAX_POINTS} points, got {math.prod(shape)}")
    settle, band_limit, held_limit = (np.empty(shape) for _ in range(3))
    for i, c in enumerate(constants):
        plant = plant_model(c)
        for j, dt in enumerate(dts):
            sampled_design = design.replace(dt=dt)
            for k, angle in enumerate(angles):
                fraction_band = settling_band(angle, band, floor)
                for m, fraction in enumerate(fractions):
                    w = fraction * c.free_speed(design.max_voltage)
                    held_limit[i, j, k, m] = time_optimal_turn(c, dt, angle, wheel_speed=w, band=fraction_band,
                                                               max_voltage=design.max_voltage,
                                                               hold_wheel_speed=True).time
                    # At w = 0 the free turn is the held one: the difference mode starts at rest and
                    # does not touch s or theta, and its voltage box is the common mode's (the same LP
                    # in exact arithmetic; tests/test_envelope.py checks the times agree). The bigger
                    # free LPs are solved only where the wheel spins.
                    band_limit[i, j, k, m] = held_limit[i, j, k, m] if w == 0.0 else time_optimal_turn(
                        c, dt, angle, wheel_speed=w, band=fraction_band, max_voltage=design.max_voltage).time
                    reference = profiled_turn(c, dt, angle, wheel_speed=w, max_voltage=design.max_voltage,
                                              hold=hold)
                    run = simulate(plant, reference, sampled_design, x0=[w, -w, 0.0], trials=trials, seed=seed)
                    settle[i, j, k, m] = turn_settling_time(run, angle, w, band=fraction_band)
    return TurnEnvelope(constants, dts, angles, fractions, settle, band_limit, held_limit)
