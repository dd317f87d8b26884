"""To the robot: a design as robotpy and as WPILib Java code, with its numbers.

``python_code(constants, design)`` and ``java_code(constants, design)`` fill the templates in
``diffswerve_lite/templates`` (read with importlib.resources). Both run the loop that
``design.loop(plant)`` runs with feedback_reference="current": WPILib's LQR and plant-inversion
feedforward called separately, a Kalman filter on the plant augmented with the input error when
the design has one, the reference from WPILib's ExponentialProfile and module-state
optimization. robotpy-wpimath has no 5-state KalmanFilter, so the robotpy code carries a
steady-state filter written with numpy (the gain WPILib's filter starts with and keeps); the
Java code uses KalmanFilter<N5, N2, N3>. The robotpy version is executed by the tests, against
our loop and against wrong models; the Java version mirrors it line for line.

The generated controller is safe to enable: it starts disabled, restarts its estimate from the
measurement on enable (``update(y, enabled)`` or ``enable(y)`` / ``disable()``), gives 0 V and
integrates nothing while disabled, bounds the input-error estimate (``INPUT_ERROR_LIMIT``), and
refuses non-finite or implausible goals and measurements (motor rad/s, checked against the free
speed 12/kv). ``constants`` may be the paper's ``ModuleConstants`` or an identified
``CoupledConstants`` (the design is then built on ``coupled_plant_model``).

Both also carry the SysId routine for the two modes (robotpy ``DiffSwerveSysId`` with a pluggable
log sink, ``WpilibSysIdLog`` on the robot; Java ``DiffSwerveModuleController.SysId``): quasistatic
ramps and dynamic steps, the same voltage on both motors for the common mode and opposite
voltages for the differential mode, logged as WPILib's SysIdRoutineLog logs them, for
``python -m diffswerve_lite.sysid``.
"""

from __future__ import annotations

import math
import textwrap
from importlib import resources
from string import Template

import numpy as np

from . import __version__, _checks
from .coupled import CoupledConstants
from .design import IMPROVED_DESIGN, Design, model_plant
from .model import ModuleConstants, augment_with_input_error
from .printing import fmt

# The bound on the input-error estimate the robot code cancels, V per motor (anti-windup): the
# largest steady input error of the uncertainty set the design is checked over
# (diffswerve_lite.robust.UNCERTAINTY) up to half the free speed: K_s 0.3 V plus K_v 20 % off at
# 6 V of back-EMF, 1.2 V. A larger error (a jam, a wall) is not cancelled beyond it, so it cannot
# wind the estimate up to 12 V and throw the module when the jam clears.
INPUT_ERROR_LIMIT = 1.5

# What the generated code promises, each line asserted by tests/test_robot.py (the robotpy code,
# on the sampled true plant, with the design's sensor noise) and tests/test_robust.py.
CLAIMS = (
    "Verified by diffswerve-lite (tests/test_robot.py, tests/test_robust.py) for the paper's",
    "constants at 20 ms, over this uncertainty set (diffswerve_lite.robust.UNCERTAINTY): each mode's",
    "K_a 0.3 to 3 times the model's, K_v 0.8 to 1.2 times, K_s 0 to 0.3 V, measurements 0 to 1 loop",
    "period old; the module a coupled friction plant (diffswerve_lite.FrictionPlant), with Gaussian",
    f"sensor noise of standard deviation {IMPROVED_DESIGN.meas_std} (rad/s, rad/s, rad) per sample",
    "(the design's meas_std).",
    "- Safe to enable: steering jammed for 2 s, then released: at most 10 degrees past the goal",
    "  (the input-error bound: unbounded, the estimate winds up to 12 V and overshoots by 17 to 35",
    "  degrees). Knocked 30 degrees while disabled, then enabled: at most 5 % overshoot.",
    "- The linear loop is stable on every plant of a 9 x 9 x 3 x 3 grid of that set (eigenvalues).",
    "- This code, 90 degree turns at 0 and 25 % of free speed, 3 s, with noise, saturation and",
    "  friction, at every corner of the set: the turn settles (theta in its 2 % band, both mode",
    "  speeds within 10 rad/s, the input steady and below the limit) within 1.3 s, with no limit",
    "  cycle, and the wheel ends within 1.2 rad/s of its speed. Where steering is 3x heavier than",
    "  the model a lightly damped loop mode (1.6 Hz, damping ratio 0.2) overshoots: up to 30 %",
    "  there. Not the 12 V limit: a reference planned on that module's own K_a overshoots more.",
    "- kv or ka 20 % off, or one motor's kv 20 % off: the turn settles within 1.0 s, the wheel",
    "  ends within 1 rad/s of its speed and theta within 0.01 rad of the target.",
    "- turn_ratio 20 % off: the input-error estimate cannot fix it (it is not an input error):",
    "  the turn settles within 1.2 s, with up to 20 % overshoot.",
    "- Without the input-error state (input_error_std=None), kv 20 % off leaves the wheel",
    "  15 to 35 rad/s off its speed at 25 % of free speed.",
    "- Not verified: a measurement more than one loop period old, or other constants: regenerate",
    "  with your own and check them with diffswerve_lite.robust.robust_stability and retune.",
)


def header_claims(constants: ModuleConstants | CoupledConstants, design: Design, *,
                  input_error_limit: float = INPUT_ERROR_LIMIT) -> tuple[str, ...]:
    """What the generated file may promise about ``design`` on ``constants``.

    CLAIMS for the design and constants the tests verify, else only what the eigenvalue check
    finds for these (robust_stability over UNCERTAINTY).

    Parameters
    ----------
    constants : ModuleConstants or CoupledConstants
        The module's constants.
    design : Design
        The design.
    input_error_limit : float
        The code's bound on the input-error estimate, V per motor.

    Returns
    -------
    tuple of str
        The header's lines.
    """
    if constants == ModuleConstants() and design == IMPROVED_DESIGN and input_error_limit == INPUT_ERROR_LIMIT:
        return CLAIMS
    from .robust import UNCERTAINTY, robust_stability  # the check, for other designs only
    report = robust_stability(constants, design, points=5)
    verdict = ("stable on every plant of it" if report.stable else
               f"UNSTABLE on {100 * (1 - report.stable_share):.0f} % of its plants: do not deploy it")
    described = textwrap.wrap(f"Uncertainty set (diffswerve_lite.robust.UNCERTAINTY): {UNCERTAINTY.describe()}.", 96)
    return ("NOT verified by diffswerve-lite's tests: these are not the constants and design they run.",
            f"Sensor noise: not simulated here; the filter assumes meas_std = {design.meas_std} (rad/s, rad/s, rad).",
            *described,
            f"Eigenvalue check at generation, a 5 x 5 x 3 x 3 grid of that set: worst spectral radius "
            f"{report.worst_radius:.3f},", f"{verdict}.",
            "Friction, saturation and noise were not simulated: diffswerve_lite.robust.retune(constants, design)",
            "runs nonlinear turns at the set's worst corners; run it before you trust this on a robot.")


def _template(name: str) -> Template:
    return Template(resources.files("diffswerve_lite").joinpath("templates", name).read_text(encoding="utf-8"))


def _literal(value, infinity: str) -> str:
    """A float as a literal of the target language: repr (which both Python and Java read back
    exactly), and ``infinity`` (math.inf, Double.POSITIVE_INFINITY) for a "don't care" tolerance."""
    number = float(value)
    if math.isinf(number):
        return infinity if number > 0 else f"-{infinity}"
    if math.isnan(number):  # a Design cannot hold one; refused rather than written as code that breaks
        raise ValueError("a NaN cannot be written into the robot code")
    return repr(number)


def _check(constants, design, margin, input_error_limit):
    if not isinstance(constants, (ModuleConstants, CoupledConstants)):
        raise TypeError(f"constants must be a ModuleConstants or a CoupledConstants, got {type(constants).__name__}")
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    if design.feedback_reference != "current":
        raise ValueError("design.feedback_reference must be 'current' for the robot code (it calls the LQR and "
                         "the feedforward separately)")
    if design.latency_compensation or design.delay_aware_estimate:
        raise ValueError("the robot code does not implement latency_compensation or delay_aware_estimate: "
                         "use a design without them")
    margin = _checks.positive_scalar(margin, "margin")
    if margin > 1.0:
        raise ValueError(f"margin must be in (0, 1], got {margin}")
    input_error_limit = _checks.positive_scalar(input_error_limit, "input_error_limit")
    if input_error_limit > design.max_voltage:
        raise ValueError(f"input_error_limit must be at most the design's max_voltage ({design.max_voltage} V), "
                         f"got {input_error_limit}")
    return model_plant(constants), margin, input_error_limit


def _steering_ka(constants: ModuleConstants | CoupledConstants) -> float:
    """The K_a of the mode that steers (the turn profile's), V/(rad/s^2)."""
    return constants.ka_common if isinstance(constants, CoupledConstants) else constants.ka


def _fields(constants, design: Design, margin: float, input_error_limit: float, comment: str,
            infinity: str) -> dict:
    plant, margin, input_error_limit = _check(constants, design, margin, input_error_limit)
    kalman = design.kalman(plant)
    filter_plant = plant if design.input_error_std is None else augment_with_input_error(plant)
    n = filter_plant.nstates
    lqr_k = design.lqr(plant).K
    if isinstance(constants, CoupledConstants):
        model = (f"kv = {constants.kv} V/(rad/s), ka_common = {constants.ka_common} V/(rad/s^2) (steering), "
                 f"ka_differential = {constants.ka_differential} V/(rad/s^2) (driving),",
                 f"turn_ratio = {constants.turn_ratio}, loop period {design.dt} s; the coupled model "
                 "(diffswerve_lite.coupled.coupled_plant_model), its K_s left to the input-error estimate.")
    else:
        model = (f"kv = {constants.kv} V/(rad/s), ka = {constants.ka} V/(rad/s^2), "
                 f"turn_ratio = {constants.turn_ratio}, loop period {design.dt} s.",)
    free_speed = design.max_voltage / constants.kv
    lines = [f"Differential swerve module controller, generated by diffswerve-lite {__version__}.", *model,
             f"Design: x_max = {design.x_max}, u_max = {design.u_max}, input_error_std = {design.input_error_std}.",
             "Safe use (DiffSwerveModuleController's docstring): it starts disabled; call update(y, enabled) every",
             "loop period in every mode, or enable(y) on enable and disable() on disable. Enabling restarts the",
             "estimate from the measurement (reset on enable); while disabled it gives 0 V and does not integrate.",
             f"The input-error estimate is bounded to +-{input_error_limit:g} V per motor (anti-windup, "
             "INPUT_ERROR_LIMIT).",
             "Units: motor rad/s (not rot/s or rpm) and module rad; a measured motor speed beyond 1.5 x the free",
             f"speed {design.max_voltage:g}/kv = {free_speed:.1f} rad/s, a wheel-speed goal at or beyond it, or a",
             "non-finite value is refused (update holds its last output, then gives 0 V, and says why in .fault).",
             "Expected LQR gain K (volts per unit of error):"]
    lines += ["  " + row for row in fmt(lqr_k, 6).splitlines()]
    lines.append(f"Expected steady-state Kalman gain ({n} states, filter form):")
    lines += ["  " + row for row in fmt(kalman.K, 6).splitlines()]
    lines += header_claims(constants, design, input_error_limit=input_error_limit)
    description = ("the module's 3 states" if n == 3 else
                   "the module's 3 states plus 2 input errors, x' = A x + B (u + e), e' = 0")

    def numbers(values) -> str:  # literals of the target language (infinity: "don't care" tolerances)
        return ", ".join(_literal(v, infinity) for v in np.ravel(values))

    return {
        "HEADER": "\n".join(f"{comment}{line}".rstrip() for line in lines),
        "DT": numbers(design.dt), "KV": numbers(constants.kv), "KA": numbers(_steering_ka(constants)),
        "INPUT_ERROR_LIMIT": numbers(input_error_limit),
        "TURN_RATIO": numbers(constants.turn_ratio), "MAX_VOLTAGE": numbers(design.max_voltage),
        "MARGIN": numbers(margin), "X_MAX": numbers(design.x_max), "U_MAX": numbers(design.u_max),
        "STATE_STD": numbers(design.state_std), "MEAS_STD": numbers(design.meas_std),
        "FILTER_STD": numbers(design.state_std + (design.input_error_std or ())),
        "A": numbers(plant.A), "B": numbers(plant.B),
        "FILTER_STATES": str(n), "FILTER_N": f"N{n}", "FILTER_PLANT": description,
        "FILTER_A": numbers(kalman.A_d), "FILTER_B": numbers(kalman.B_d), "FILTER_K": numbers(kalman.K),
        "FILTER_A_CONTINUOUS": numbers(filter_plant.A), "FILTER_B_CONTINUOUS": numbers(filter_plant.B),
        "FILTER_C": numbers(filter_plant.C),
        "INPUT_ERROR": ("kalman.getXhat().block(Nat.N2(), Nat.N1(), 3, 0)" if n == 5
                        else "new Matrix<>(Nat.N2(), Nat.N1())"),
    }


def python_code(constants: ModuleConstants | CoupledConstants = ModuleConstants(), design: Design = IMPROVED_DESIGN,
                margin: float = 0.95, *, input_error_limit: float = INPUT_ERROR_LIMIT) -> str:
    """robotpy (wpimath + numpy) source for ``design`` on a module with ``constants``.

    Parameters
    ----------
    constants : ModuleConstants or CoupledConstants
        The module's constants: the paper's model, or an identified coupled one (one K_a per
        mode, ``coupled_plant_model``; its K_s is left to the input-error estimate).
    design : Design
        The design (``feedback_reference="current"``, no latency compensation or delay-aware
        estimate).
    margin : float
        The share of the spare voltage the turn profile may use, in (0, 1].
    input_error_limit : float
        The bound on the input-error estimate, V per motor (anti-windup), at most the design's
        max_voltage; ``INPUT_ERROR_LIMIT`` by default.

    Returns
    -------
    str
        The Python source.

    Raises
    ------
    TypeError
        If constants or design has the wrong type.
    ValueError
        If the design uses what the robot code does not implement, or margin or
        input_error_limit is out of range.
    """
    fields = _fields(constants, design, margin, input_error_limit, "# ", "math.inf")
    return _template("diff_swerve_controller.py.txt").substitute(fields)


def java_code(constants: ModuleConstants | CoupledConstants = ModuleConstants(), design: Design = IMPROVED_DESIGN,
              margin: float = 0.95, *, input_error_limit: float = INPUT_ERROR_LIMIT) -> str:
    """WPILib Java source for ``design``, the same loop as ``python_code``.

    Parameters
    ----------
    constants : ModuleConstants or CoupledConstants
        The module's constants: the paper's model, or an identified coupled one (one K_a per
        mode, ``coupled_plant_model``; its K_s is left to the input-error estimate).
    design : Design
        The design (``feedback_reference="current"``, no latency compensation or delay-aware
        estimate).
    margin : float
        The share of the spare voltage the turn profile may use, in (0, 1].
    input_error_limit : float
        The bound on the input-error estimate, V per motor (anti-windup), at most the design's
        max_voltage; ``INPUT_ERROR_LIMIT`` by default.

    Returns
    -------
    str
        The Java source.

    Raises
    ------
    TypeError
        If constants or design has the wrong type.
    ValueError
        If the design uses what the robot code does not implement, or margin or
        input_error_limit is out of range.
    """
    fields = _fields(constants, design, margin, input_error_limit, "// ", "Double.POSITIVE_INFINITY")
    return _template("DiffSwerveModuleController.java.txt").substitute(fields)
