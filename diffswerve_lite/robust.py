"""Robust stability: a design's loop on a whole family of true modules (notebook 08).

A design is tuned on a model; the module it runs on differs. ``UNCERTAINTY`` is the family we
check every shipped design over, and ``loop_radii`` gives the spectral radius of the linear
closed loop (reference held, no saturation, no noise, no friction) on each true plant of it:
below 1 the loop is stable there, at or above 1 a disturbance grows until the motors saturate,
which in a simulation is a limit cycle at full voltage.

Why this set (``UncertaintySet`` defaults):

- **each mode's K_a, 0.3 to 3 times the model's.** The paper's single K_a (eqs. 10-11) can be
  either mode's (notebook 10): a module's steering (common) and driving (differential) modes
  load the motors with different inertias. For a 60 kg robot on four modules, 4-inch wheels (2-inch radius), a
  7:1 drive and a rotor inertia of 0.5 to 2e-4 kg m^2 the ratio of the two is about 3 to 8
  (notebook 11 computes it). A model identified on one mode is off by up to that ratio on
  the other, so we ask for stability from 0.3 to 3 on each mode independently, a span of 10
  between them.
- **K_v within 20 %.** A margin we chose, not a measured spread (notebook 08): SysId fits K_v to a
  few per cent on a clean quasistatic ramp. Battery sag is not a K_v error when the loop commands
  volts (WPILib's ``setVoltage`` rescales the duty cycle); temperature we have not measured.
- **K_s from 0 to 0.3 V.** A range we chose, not a measured one (a team's SysId fit gives its own,
  notebook 11); it is not linear, so it is checked in simulation (``tests/test_robust.py``), not by
  eigenvalues.
- **A measurement 0 to one loop period old**, counted in periods: at a 20 ms loop with 20 ms CAN
  status frames, anything from 0 to 20 ms. At a 5 ms loop one period is 5 ms, and a 20 ms old frame
  is 4 periods old, outside the set: check such a delay in seconds (notebook 09).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import _checks
from .coupled import CoupledConstants, FrictionPlant
from .design import Design, model_plant
from .latency import EIGENVALUE_SECONDS, loop_matrices, shared_loop
from .loop import MAX_DELAY_STEPS, delay_in_steps
from .model import ModuleConstants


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
    loop = shared_loop(design, model_plant(model), assumed_delay)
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



# Measured on a 2-core machine shared with other jobs: one candidate's eigenvalue check (its loop
# built twice, a 3 x 3 x 3 x 3 grid and the 16 linear corners), and one sample of a one-trial
# friction simulation (loop, friction step, noise). retune's cost estimate, checked against
# _checks.MAX_SECONDS before anything runs.
RETUNE_RADIUS_SECONDS = 0.3
FRICTION_STEP_SECONDS = 1.5e-3
RETUNE_HOLD = 2.5  # s the turn is held after its profile: the runs are about 2.7 s


@dataclass(frozen=True)
class RetuneCandidate:
    """One design ``retune`` tried: its eigenvalue check and its nonlinear turns.

    Parameters
    ----------
    design : Design
        The candidate.
    worst_radius : float
        The largest spectral radius on the grid (below 1: stable on all of it).
    nominal_settling : float
        s, the turn on the model itself (every band; inf: not settled).
    worst_settling : float
        s, the worst of the corners run (inf: one did not settle, or the loop is unstable on
        the grid and no corner was run).
    worst_overshoot : float
        %, the worst of the corners run (inf when none was run).
    """

    design: Design
    worst_radius: float
    nominal_settling: float
    worst_settling: float
    worst_overshoot: float

    @property
    def passes(self) -> bool:
        """Stable on the whole grid and settled at every corner run."""
        return self.worst_radius < 1.0 and np.isfinite(self.worst_settling)


@dataclass(frozen=True)
class Retune:
    """What ``retune`` found: every candidate, the best one, and which setting to change.

    Parameters
    ----------
    base : Design
        The design retune started from (the first candidate).
    candidates : tuple of RetuneCandidate
        Every design tried, the base first.
    corners : tuple of dict
        The corners of the set the nonlinear turns ran at (the worst by eigenvalues, each
        with the lowest and the highest K_s).
    """

    base: Design
    candidates: tuple
    corners: tuple

    @property
    def best(self) -> RetuneCandidate | None:
        """The passing candidate with the shortest worst-corner settling (then nominal), or None."""
        passing = [c for c in self.candidates if c.passes]
        return min(passing, key=lambda c: (c.worst_settling, c.nominal_settling)) if passing else None

    def advice(self) -> str:
        """Which setting to change, in one sentence.

        Returns
        -------
        str
            The changed fields of the best candidate, or why there is none.
        """
        best = self.best
        if best is None:
            return ("no candidate is stable on the whole set and settles at its worst corners: widen the search "
                    "(lower velocity tolerances, slower input_error_std, larger meas_std) or narrow the set")
        if best.design == self.base:
            return "the design is already the best of those tried: keep it"
        changes = [f"{name} from {getattr(self.base, name)} to {getattr(best.design, name)}"
                   for name in ("x_max", "input_error_std", "meas_std")
                   if getattr(self.base, name) != getattr(best.design, name)]
        return "change " + " and ".join(changes) + (f": worst corner {best.worst_settling:.2f} s, "
                                                    f"worst radius {best.worst_radius:.3f}")

    def table(self) -> str:
        """The trade-off, one candidate per row.

        Returns
        -------
        str
            Velocity tolerance, input_error_std, velocity meas_std, nominal and worst-corner
            settling, worst overshoot, worst radius; the best row marked.
        """
        rows = [f"{'x_max v':>8s} {'e std':>6s} {'meas v':>6s} {'nominal':>8s} {'worst':>7s} {'over':>7s} "
                f"{'radius':>7s}"]
        best = self.best
        for c in self.candidates:
            error = "none" if c.design.input_error_std is None else f"{c.design.input_error_std[0]:g}"
            rows.append(f"{c.design.x_max[0]:8g} {error:>6s} {c.design.meas_std[0]:6g} {c.nominal_settling:7.2f}s "
                        f"{c.worst_settling:6.2f}s {c.worst_overshoot:6.1f}% {c.worst_radius:7.3f}"
                        + ("  <- best" if c is best else ""))
        return "\n".join(rows)

    def __str__(self) -> str:
        return self.table() + "\n" + self.advice()


def _positive_values(value, name: str) -> tuple:
    values = _checks.sequence(value, name)
    checked = tuple(_checks.positive_scalar(v, name) for v in values)
    if not checked:
        raise ValueError(f"{name} must hold at least one positive number")
    return checked


def retune(model: ModuleConstants | CoupledConstants, design: Design | None = None,
           uncertainty: UncertaintySet = UNCERTAINTY, *, velocity_tolerances: tuple = (0.3, 1.0),
           input_error_stds: tuple = (0.1, 0.3), velocity_meas_stds: tuple = (0.5, 1.0), points: int = 3,
           corners: int = 1, angle: float = np.pi / 2) -> Retune:
    """Search x_max, input_error_std and meas_std for a design robust on ``model``'s set.

    Each candidate is ``design`` with its velocity tolerances (x_max[0:2]), input_error_std
    (both motors) and velocity meas_std (meas_std[0:2]) taken from the three tuples (theta's
    tolerance and noise kept), the base design first. For each: the eigenvalue check
    (``robust_stability`` on a ``points`` grid) and, if it is stable, a 90 degree turn from rest
    (``exponential_turn``, the robot code's reference, on the model's steering K_a, held
    RETUNE_HOLD s, the coupled ``FrictionPlant``, one noise
    trial with the base design's meas_std as the sensors, the settled-turn metric
    ``turn_summary``) on the model and at the ``corners`` linear corners of the set with the
    largest radius, each with the set's lowest and highest K_s. The cost is estimated first and
    refused beyond ``_checks.MAX_SECONDS``.

    Parameters
    ----------
    model : ModuleConstants or CoupledConstants
        The constants the design is built on (the set is centred on them).
    design : Design, optional
        The base design; ``IMPROVED_DESIGN`` when None. ``feedback_reference`` and the rest are kept.
    uncertainty : UncertaintySet
        The family of true modules.
    velocity_tolerances : tuple of float
        x_max[0] = x_max[1] values to try, rad/s.
    input_error_stds : tuple of float
        input_error_std values to try (both motors), V per sqrt(s).
    velocity_meas_stds : tuple of float
        meas_std[0] = meas_std[1] values to try, rad/s.
    points : int
        Points per K_a axis of the eigenvalue grid.
    corners : int
        How many of the 16 linear corners (worst radius first) get nonlinear turns, 1 to 16.
    angle : float
        The turn, rad.

    Returns
    -------
    Retune
        The candidates, the best, the advice (``str(result)`` prints the table and the advice).

    Raises
    ------
    TypeError
        If design is not a Design or uncertainty not an UncertaintySet.
    ValueError
        If a value is not positive, points or corners is out of range, or the search would
        take longer than ``_checks.MAX_SECONDS``.
    """
    from .design import IMPROVED_DESIGN  # the default
    from .simulation import simulate, turn_summary
    from .turning import exponential_turn
    base = IMPROVED_DESIGN if design is None else design
    if not isinstance(base, Design):
        raise TypeError(f"design must be a Design, got {type(base).__name__}")
    if not isinstance(uncertainty, UncertaintySet):
        raise TypeError(f"uncertainty must be an UncertaintySet, got {type(uncertainty).__name__}")
    coupled = as_coupled(model)
    tolerances = _positive_values(velocity_tolerances, "velocity_tolerances")
    errors = _positive_values(input_error_stds, "input_error_stds")
    noises = _positive_values(velocity_meas_stds, "velocity_meas_stds")
    points = _checks.count(points, "points", 2, "an integer from 2 to 50", 50)
    corners = _checks.count(corners, "corners", 1, "an integer from 1 to 16", 16)
    angle = _checks.finite_scalar(angle, "angle")
    if angle == 0.0:
        raise ValueError("angle must be nonzero")
    designs = [base] + [base.replace(x_max=(v, v, base.x_max[2]), input_error_std=(e, e),
                                     meas_std=(m, m, base.meas_std[2]))
                        for v, e, m in itertools.product(tolerances, errors, noises)]
    designs = list(dict.fromkeys(designs))  # the base once
    reference = exponential_turn(ModuleConstants(kv=coupled.kv, ka=coupled.ka_common, turn_ratio=coupled.turn_ratio),
                                 base.dt, angle, hold=RETUNE_HOLD)
    runs = 1 + 2 * corners
    _checks.affordable(len(designs) * (RETUNE_RADIUS_SECONDS * (points / 3) ** 2
                                       + runs * len(reference) * FRICTION_STEP_SECONDS), 0.0,
                       f"retune of {len(designs)} candidates with {runs} turns each",
                       "try fewer values or fewer corners")
    plant = model_plant(model)
    linear = {"ka_common": uncertainty.ka_common, "ka_differential": uncertainty.ka_differential,
              "kv": uncertainty.kv, "measurement_age_steps": uncertainty.measurement_age_steps}
    linear_corners = [dict(zip(linear, values)) for values in itertools.product(*linear.values())]
    results, ran = [], []
    for candidate in designs:
        report = robust_stability(model, candidate, uncertainty, points=points)
        if not report.stable:
            results.append(RetuneCandidate(candidate, report.worst_radius, np.inf, np.inf, np.inf))
            continue
        radii = loop_radii(model, candidate, **{k: np.array([c[k] for c in linear_corners]) for k in linear})
        worst = [linear_corners[i] for i in np.argsort(-radii, kind="stable")[:corners]]
        scenarios = [dict(ka_common=1.0, ka_differential=1.0, kv=1.0, ks=coupled.ks, measurement_age_steps=0.0)]
        scenarios += [{**c, "ks": ks} for c in worst for ks in uncertainty.ks]
        summaries = []
        for scenario in scenarios:
            truth = true_constants(model, ka_common=scenario["ka_common"], ka_differential=scenario["ka_differential"],
                                   kv=scenario["kv"], ks=scenario["ks"])
            run = simulate(plant, reference, candidate, true_plant=FrictionPlant(truth), sensor_std=base.meas_std,
                           measurement_delay=scenario["measurement_age_steps"] * candidate.dt)
            summaries.append(turn_summary(run, angle))
        ran.extend(s for s in scenarios[1:] if s not in ran)
        results.append(RetuneCandidate(candidate, report.worst_radius, summaries[0].settling_time,
                                       max(s.settling_time for s in summaries[1:]),
                                       max(s.overshoot for s in summaries[1:])))
    return Retune(base=base, candidates=tuple(results), corners=tuple(ran))
