"""Robust stability: a design's loop on a whole family of true modules (notebook 08).

A design is tuned on a model; the module it runs on differs. ``UNCERTAINTY`` is the family we
check every shipped design over, and ``loop_radii`` gives the spectral radius of the linear
closed loop (reference held, no saturation, no noise, no friction) on each true plant of it:
below 1 the loop is stable there, at or above 1 a disturbance grows until the motors saturate,
which in a simulation is a limit cycle at full voltage.

Why this set (``UncertaintySet`` defaults):

- **each mode's K_a, 0.3 to 3 times the model's.** The paper's single K_a (eqs. 10-11) can be
  either mode's (notebook 09): a module's steering (common) and driving (differential) modes
  load the motors with different inertias. For a 60 kg robot on four modules, 4-inch wheels (2-inch radius), a
  7:1 drive and a rotor inertia of 0.5 to 2e-4 kg m^2 the ratio of the two is about 3 to 8
  (notebook 10 computes it). A model identified on one mode is off by up to that ratio on
  the other, so we ask for stability from 0.3 to 3 on each mode independently, a span of 10
  between them.
- **K_v within 20 %.** SysId fits K_v to a few per cent on a clean quasistatic ramp; battery
  sag, temperature and a model identified on the other mode's friction add more.
- **K_s from 0 to 0.3 V.** Typical static friction of an FRC motor and gearbox (notebook 09);
  it is not linear, so it is checked in simulation (``tests/test_robust.py``), not by eigenvalues.
- **A measurement 0 to one loop period old.** A velocity from a CAN status frame is up to one
  frame old when the loop reads it; at a 20 ms loop with 20 ms frames, anything from 0 to 20 ms.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike

from . import _checks
from .coupled import CoupledConstants, coupled_plant_model
from .design import Design
from .latency import EIGENVALUE_SECONDS, loop_matrices
from .loop import MAX_DELAY_STEPS, delay_in_steps
from .model import ModuleConstants, plant_model


def _interval(value, name: str, *, minimum: float, positive: bool = False) -> tuple[float, float]:
    array = _checks.vector(value, name, 2)
    low, high = float(array[0]), float(array[1])
    if low > high or low < minimum or (positive and low <= 0.0):
        bound = "positive" if positive else f"at least {minimum}"
        raise ValueError(f"{name} must be (low, high) with low <= high, both {bound}, got ({low}, {high})")
    return low, high


@dataclass(frozen=True)
class UncertaintySet:
    """How far the true module may be from the model a design was built on.

    Parameters
    ----------
    ka_common, ka_differential : tuple of float
        (low, high) factors, true / model, for each mode's acceleration constant.
    kv : tuple of float
        (low, high) factors, true / model, for the back-EMF constant.
    ks : tuple of float
        (low, high) static friction of the true motors, V (simulation only).
    measurement_age_steps : tuple of float
        (low, high), in loop periods: how old a measurement is when the loop reads it
        (fractions included).

    Raises
    ------
    ValueError
        If an interval is not (low, high) with low <= high in its range (factors positive,
        ks and ages at least 0).
    """

    ka_common: tuple = (0.3, 3.0)
    ka_differential: tuple = (0.3, 3.0)
    kv: tuple = (0.8, 1.2)
    ks: tuple = (0.0, 0.3)
    measurement_age_steps: tuple = (0.0, 1.0)

    def __post_init__(self) -> None:
        for name in ("ka_common", "ka_differential", "kv"):
            object.__setattr__(self, name, _interval(getattr(self, name), name, minimum=0.0, positive=True))
        object.__setattr__(self, "ks", _interval(self.ks, "ks", minimum=0.0))
        object.__setattr__(self, "measurement_age_steps",
                           _interval(self.measurement_age_steps, "measurement_age_steps", minimum=0.0))

    def describe(self) -> str:
        """One line, for a notebook or a generated file's header.

        Returns
        -------
        str
            The set in words.
        """
        def span(pair, unit=""):
            return f"{pair[0]:g} to {pair[1]:g}{unit}"
        return (f"each mode's K_a {span(self.ka_common)} (common) and {span(self.ka_differential)} (differential) "
                f"times the model's, K_v {span(self.kv)} times, K_s {span(self.ks, ' V')}, "
                f"measurements {span(self.measurement_age_steps)} loop periods old")

    def grid(self, points: int = 5) -> dict[str, np.ndarray]:
        """The linear parameters on a grid, as flat arrays of equal length.

        Parameters
        ----------
        points : int
            Points per K_a axis (log-spaced), 2 to 50; K_v and the measurement age get 3 each
            (low, middle, high).

        Returns
        -------
        dict of str to numpy.ndarray
            ka_common, ka_differential, kv and measurement_age_steps: ``loop_radii``'s keywords.
        """
        points = _checks.count(points, "points", 2, "an integer from 2 to 50", 50)
        axes = {
            "ka_common": np.geomspace(*self.ka_common, points),
            "ka_differential": np.geomspace(*self.ka_differential, points),
            "kv": np.linspace(*self.kv, 3),
            "measurement_age_steps": np.linspace(*self.measurement_age_steps, 3),
        }
        mesh = np.meshgrid(*axes.values(), indexing="ij")
        return {name: values.ravel() for name, values in zip(axes, mesh)}

    def corners(self) -> list[dict[str, float]]:
        """Every corner of the set, K_s included: the extremes a nonlinear check runs.

        Returns
        -------
        list of dict
            32 corners, each {ka_common, ka_differential, kv, ks, measurement_age_steps: value}.
        """
        names = ("ka_common", "ka_differential", "kv", "ks", "measurement_age_steps")
        return [dict(zip(names, values)) for values in itertools.product(*(getattr(self, n) for n in names))]


UNCERTAINTY = UncertaintySet()


def as_coupled(model: ModuleConstants | CoupledConstants) -> CoupledConstants:
    """The model's constants as a CoupledConstants (the paper's ModuleConstants: both modes ka).

    Parameters
    ----------
    model : ModuleConstants or CoupledConstants
        The constants the design is built on.

    Returns
    -------
    CoupledConstants
        The same module; a CoupledConstants is returned as it is.

    Raises
    ------
    TypeError
        If model is neither.
    """
    if isinstance(model, CoupledConstants):
        return model
    if isinstance(model, ModuleConstants):
        return CoupledConstants(kv=model.kv, ka_common=model.ka, ka_differential=model.ka,
                                turn_ratio=model.turn_ratio)
    raise TypeError(f"model must be a ModuleConstants or a CoupledConstants, got {type(model).__name__}")


def model_plant(model: ModuleConstants | CoupledConstants) -> control.StateSpace:
    """The linear plant a design on ``model`` is built on.

    Parameters
    ----------
    model : ModuleConstants or CoupledConstants
        The constants the design is built on.

    Returns
    -------
    control.StateSpace
        ``plant_model`` or ``coupled_plant_model`` of it.
    """
    if isinstance(model, ModuleConstants):
        return plant_model(model)
    return coupled_plant_model(as_coupled(model))


def true_constants(model: ModuleConstants | CoupledConstants, *, ka_common: float = 1.0,
                   ka_differential: float = 1.0, kv: float = 1.0, ks: float = 0.0) -> CoupledConstants:
    """One true module of the family: the model's constants scaled by the factors, with K_s.

    Parameters
    ----------
    model : ModuleConstants or CoupledConstants
        The constants the design is built on.
    ka_common, ka_differential, kv : float
        Factors, true / model.
    ks : float
        The true motors' static friction, V.

    Returns
    -------
    CoupledConstants
        The true module.
    """
    base = as_coupled(model)
    return CoupledConstants(kv=base.kv * kv, ka_common=base.ka_common * ka_common,
                            ka_differential=base.ka_differential * ka_differential,
                            turn_ratio=base.turn_ratio, ks=ks)


# Measured cost of loop_radii per plant and per period of delay, s (the batched zero-order holds and the
# loop's blocks), beside the eigenvalues (latency.EIGENVALUE_SECONDS per size^3): 3e-4 on a 2-core
# laptop-class machine (8e-4 with the machine shared by five jobs).
RADIUS_SECONDS_PER_PLANT = 3e-4


def loop_radii(model: ModuleConstants | CoupledConstants, design: Design, *, ka_common: ArrayLike = 1.0,
               ka_differential: ArrayLike = 1.0, kv: ArrayLike = 1.0, measurement_age_steps: ArrayLike = 0.0,
               assumed_delay: float = 0.0) -> np.ndarray:
    """Spectral radius of ``design``'s loop, built on ``model``, on each true plant.

    The linear closed loop: reference held, no saturation, no noise, no friction.

    Parameters
    ----------
    model : ModuleConstants or CoupledConstants
        The constants the design is built on.
    design : Design
        The design whose loop is checked.
    ka_common, ka_differential, kv : array_like
        Factors (true / model), arrays that broadcast together with measurement_age_steps.
    measurement_age_steps : array_like
        How old each measurement is, in loop periods (``_steps``: any real from 0 to MAX_DELAY_STEPS).
    assumed_delay : float
        The delay the design's loop is built for (its latency compensation or delay-aware
        estimate), s, whole loop periods.

    Returns
    -------
    numpy.ndarray
        The radii in the broadcast shape: below 1 stable.

    Raises
    ------
    TypeError
        If design is not a Design.
    ValueError
        If a factor is not positive and finite, an age is out of range, the arrays do not
        broadcast, or assumed_delay is not a whole number of loop periods.
    """
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    base = as_coupled(model)
    arrays = {}
    for name, value in (("ka_common", ka_common), ("ka_differential", ka_differential), ("kv", kv)):
        array = _checks.moderate_array(value, name)
        if not (np.isfinite(array).all() and (array > 0).all()):
            raise ValueError(f"{name} must hold positive finite factors, got {value!r}")
        arrays[name] = array
    age = _checks.moderate_array(measurement_age_steps, "measurement_age_steps")
    if not (np.isfinite(age).all() and (age >= 0).all() and (age <= MAX_DELAY_STEPS).all()):
        raise ValueError(f"measurement_age_steps must hold loop periods from 0 to MAX_DELAY_STEPS = {MAX_DELAY_STEPS}, "
                         f"got {measurement_age_steps!r}")
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays.values()), age.shape)
    except ValueError:
        raise ValueError("ka_common, ka_differential, kv and measurement_age_steps must broadcast together, got "
                         "shapes "
                         + ", ".join(str(a.shape) for a in (*arrays.values(), age))) from None
    aware = delay_in_steps(assumed_delay, design.dt, name="assumed_delay")
    # The cost, from the sizes, before anything is built: every plant's matrix has the size loop_matrices gives it.
    plants, reach = math.prod(shape), max(math.ceil(float(age.max()) - 1e-9) if age.size else 0, aware)
    size = 3 + 5 * reach + (3 if design.input_error_std is None else 5)
    _checks.affordable(plants * (RADIUS_SECONDS_PER_PLANT * (1 + reach) + EIGENVALUE_SECONDS * size**3),
                       8.0 * (40 * plants + 12 * min(plants, 512) * size**2),
                       f"loop_radii on {plants} plants with measurements up to {reach} loop periods old "
                       f"(ka_common, ka_differential, kv, measurement_age_steps)",
                       "use a coarser grid (fewer points) or younger measurements")
    flat = {name: np.broadcast_to(a, shape).ravel() for name, a in arrays.items()}
    ages = np.broadcast_to(age, shape).ravel() * design.dt
    a = base.ka_common * flat["ka_common"]  # true common-mode K_a, V/(rad/s^2)
    b = base.ka_differential * flat["ka_differential"]
    kv_true = base.kv * flat["kv"]
    # M^-1 in motor coordinates (coupled.py): [[1/a + 1/b, 1/a - 1/b], [1/a - 1/b, 1/a + 1/b]] / 2
    plants = a.size
    M_inv = np.empty((plants, 2, 2))
    M_inv[:, 0, 0] = M_inv[:, 1, 1] = (1 / a + 1 / b) / 2
    M_inv[:, 0, 1] = M_inv[:, 1, 0] = (1 / a - 1 / b) / 2
    A = np.zeros((plants, 3, 3))
    A[:, :2, :2] = -kv_true[:, None, None] * M_inv
    A[:, 2, :2] = base.turn_ratio / 2  # eq. 15
    B = np.zeros((plants, 3, 2))
    B[:, :2] = M_inv
    loop = design.loop(model_plant(model), assumed_delay)
    radii = np.empty(plants)
    for start in range(0, plants, 512):  # bounded memory for a fine grid
        part = slice(start, start + 512)
        radii[part] = np.abs(np.linalg.eigvals(loop_matrices(loop, A[part], B[part], ages[part]))).max(axis=-1)
    return radii.reshape(shape)


@dataclass(frozen=True)
class RobustStability:
    """The worst case of a design over an uncertainty set's grid (``robust_stability``).

    Parameters
    ----------
    worst_radius : float
        The largest spectral radius on the grid: below 1 stable everywhere.
    worst_case : dict
        The factors (and age in periods) where it occurs.
    stable_share : float
        Share of the grid's plants with radius < 1.
    nominal_radius : float
        On the model itself, measured on time.
    """

    worst_radius: float  # the largest spectral radius on the grid: below 1 stable everywhere
    worst_case: dict  # the factors (and age in periods) where it occurs
    stable_share: float  # share of the grid's plants with radius < 1
    nominal_radius: float  # on the model itself, measured on time

    @property
    def stable(self) -> bool:
        """True when the loop is stable on every plant of the grid (worst_radius < 1)."""
        return self.worst_radius < 1.0


def robust_stability(model: ModuleConstants | CoupledConstants, design: Design,
                     uncertainty: UncertaintySet = UNCERTAINTY, *, points: int = 5) -> RobustStability:
    """``loop_radii`` over ``uncertainty.grid(points)``: the worst radius and where.

    Parameters
    ----------
    model : ModuleConstants or CoupledConstants
        The constants the design is built on.
    design : Design
        The design whose loop is checked.
    uncertainty : UncertaintySet
        The family of true modules.
    points : int
        Points per K_a axis of the grid (``UncertaintySet.grid``).

    Returns
    -------
    RobustStability
        The worst radius, where it occurs, the stable share and the nominal radius.

    Raises
    ------
    TypeError
        If uncertainty is not an UncertaintySet or design is not a Design.
    """
    if not isinstance(uncertainty, UncertaintySet):
        raise TypeError(f"uncertainty must be an UncertaintySet, got {type(uncertainty).__name__}")
    grid = uncertainty.grid(points)
    radii = loop_radii(model, design, **grid)
    worst = int(np.argmax(radii))
    nominal = float(loop_radii(model, design))
    return RobustStability(worst_radius=float(radii[worst]),
                           worst_case={name: float(values[worst]) for name, values in grid.items()},
                           stable_share=float(np.mean(radii < 1.0)), nominal_radius=nominal)

