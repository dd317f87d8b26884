"""Checkers for the notebooks' "Try it" exercises.

Each ``check_...`` takes the student's answer and returns a ``Feedback`` that says whether
it is right and why. An answer left at None (the student copy's placeholder) gets
"Not answered yet" instead of an error.
"""

from __future__ import annotations

import functools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from . import _checks
from .analysis import controllability_rank
from .design import Design
from .feedforward import PlantInversionFeedforward
from .kalman import KalmanFilter
from .lqr import LQR
from .model import ModuleConstants, discretize, plant_model
from .printing import fmt
from .simulation import settling_time, simulate
from .turning import optimize_module_state, time_optimal_turn


@dataclass(frozen=True)
class Feedback:
    """The verdict on one answer: correct is True, False, or None (not answered yet)."""

    correct: bool | None
    message: str

    def __str__(self) -> str:
        return self.message

    def _repr_pretty_(self, p, cycle):  # IPython shows the message, not a dataclass repr
        p.text(self.message)


def _never_raises(checker):
    """A checker returns Feedback whatever it is given: an answer (or a checker argument)
    that makes the computation fail gets a Feedback that says why, not a traceback."""
    @functools.wraps(checker)
    def checked(*args, **kwargs):
        try:
            return checker(*args, **kwargs)
        except (TypeError, ValueError, ArithmeticError, IndexError, np.linalg.LinAlgError) as error:
            return Feedback(False, f"That cannot be checked: {error}")
    return checked


NEVER = 1e6  # s: a closed-loop time constant this long means a state the design leaves alone


def _module_constants(constants) -> ModuleConstants:
    """A checker's ``constants`` argument (the instructor's), checked like the student's answer."""
    if not isinstance(constants, ModuleConstants):
        raise TypeError(f"constants must be a ModuleConstants, got {type(constants).__name__}")
    return constants


def _unanswered(answer) -> bool:
    return answer is None or answer is Ellipsis


def _number(answer, expected: float, why: str, *, unit: str = "", rel: float = 1e-3,
            abs_tol: float = 0.0, digits: int = 4) -> Feedback:
    if _unanswered(answer):
        return Feedback(None, "Not answered yet: replace None with your answer.")
    if not (isinstance(expected, numbers.Real) and math.isfinite(expected)):  # the checker's arguments
        return Feedback(False, f"That cannot be checked: the expected value is {expected!r}, not a finite "
                               f"number (check the checker's arguments).")
    if isinstance(answer, (bool, np.bool_)) or not isinstance(answer, numbers.Real):
        return Feedback(False, f"Expected a number, got {type(answer).__name__}.")
    try:
        answer = float(answer)
    except OverflowError:
        return Feedback(False, "Expected a finite number, got an integer too large for a float.")
    if not math.isfinite(answer):
        return Feedback(False, f"Expected a finite number, got {answer!r}.")
    if math.isclose(answer, expected, rel_tol=rel, abs_tol=abs_tol):
        return Feedback(True, f"Correct: {fmt(expected, digits)}{unit}. {why}")
    shown = fmt(answer, digits) if float(fmt(answer, digits)) == answer else f"{answer:.6g}"
    units = ""
    for factor in (1000.0, 0.001):  # ms for s, mV for V, ...: the commonest slip
        if expected and math.isclose(answer, expected * factor, rel_tol=rel, abs_tol=abs_tol):
            units = f" That is {factor:g} times the answer: check the units{unit and ' (' + unit.strip() + ')'}."
    return Feedback(False, f"Not quite: you gave {shown}{unit}.{units} Hint: {why}")


def _array(answer, expected: np.ndarray, why: str, *, rtol: float = 1e-3, atol: float = 1e-9) -> Feedback:
    if _unanswered(answer):
        return Feedback(None, "Not answered yet: replace None with your answer.")
    try:
        given = _checks.float_array(answer, "answer")
    except (TypeError, ValueError) as error:
        return Feedback(False, f"Expected an array of real numbers: {error}.")
    if given.shape != expected.shape:
        return Feedback(False, f"Expected shape {expected.shape}, got shape {given.shape}. {why}")
    if not np.isfinite(given).all():
        return Feedback(False, f"Expected finite numbers, got {fmt(given)}.")
    if np.allclose(given, expected, rtol=rtol, atol=atol):
        return Feedback(True, f"Correct. {why}")
    worst = np.unravel_index(np.argmax(np.abs(given - expected)), expected.shape)
    return Feedback(False, f"Not quite: entry {tuple(int(i) for i in worst)} is "
                           f"{fmt(given[worst])}, expected {fmt(expected[worst])}. Hint: {why}")


# 00_start_here --------------------------------------------------------------------------

@_never_raises
def check_pseudoinverse(answer):
    """The Moore-Penrose pseudoinverse B+ of the paper's B (eq. 17), a 2x3 matrix."""
    return _array(answer, np.linalg.pinv(np.asarray(plant_model().B, float)),
                  "B has independent columns, so B+ = (B^T B)^-1 B^T: 1/1000 = 0.001 on the diagonal, "
                  "and a zero column for theta, which no input moves directly.", atol=1e-12)


# 01_model -------------------------------------------------------------------------------

@_never_raises
def check_free_speed(answer, constants: ModuleConstants = ModuleConstants(), voltage: float = 12.0):
    """Motor speed in rad/s that a constant voltage settles at (eq. 7 with v_dot = 0)."""
    constants = _module_constants(constants)
    return _number(answer, voltage / constants.kv, "At steady state v_dot = 0, so eq. 7 gives "
                   "v = V / kv.", unit=" rad/s")


@_never_raises
def check_turn_rate(answer, constants: ModuleConstants = ModuleConstants(), v_top: float = 100.0,
                    v_bottom: float = 100.0):
    """Module turn rate theta_dot in rad/s for given motor speeds (eq. 12)."""
    constants = _module_constants(constants)
    expected = constants.turn_ratio * (v_top + v_bottom) / 2
    return _number(answer, expected, "Eq. 12: theta_dot = turn_ratio * (v_top + v_bottom) / 2.",
                   unit=" rad/s")


@_never_raises
def check_a_matrix(answer, constants: ModuleConstants = ModuleConstants(kv=0.02, ka=0.002,
                                                                         turn_ratio=1 / 20)):
    """The A matrix of eq. 16 for other constants."""
    constants = _module_constants(constants)
    return _array(answer, np.asarray(plant_model(constants).A),
                  "Eq. 16: -kv/ka on the first two diagonal entries, turn_ratio/2 twice in the last row.")


# 02_validation --------------------------------------------------------------------------

@_never_raises
def check_rank_without_turn_ratio(answer):
    """Rank of the controllability matrix when turn_ratio = 0."""
    expected = controllability_rank(plant_model(ModuleConstants(turn_ratio=0.0)))
    return _number(answer, expected, "With turn_ratio = 0 no input reaches theta, so the last "
                   "row of R is zero.", rel=0.0, digits=0)


@_never_raises
def check_discrete_eigenvalues(answer, dt: float = 0.02):
    """Eigenvalues of A_d = e^(A dt), sorted from largest to smallest."""
    expected = np.sort(np.linalg.eigvals(discretize(plant_model(), dt).A).real)[::-1]
    return _array(answer, expected, f"Each continuous eigenvalue s maps to z = e^(s dt): "
                  f"e^0 = 1 and e^(-23 * {dt}) = {fmt(math.exp(-23 * dt))}.")


# 03_step_and_forced_response -------------------------------------------------------------

@_never_raises
def check_theta_ramp_rate(answer, constants: ModuleConstants = ModuleConstants(), voltage: float = 12.0):
    """Steady ramp rate of theta in rad/s with ``voltage`` on both motors."""
    constants = _module_constants(constants)
    expected = constants.turn_ratio * voltage / constants.kv
    return _number(answer, expected, "Both motors settle at V/kv, so theta_dot = turn_ratio * V/kv "
                   "and theta keeps growing: an integrator.", unit=" rad/s")


@_never_raises
def check_time_constant(answer, constants: ModuleConstants = ModuleConstants()):
    """Time in seconds for a motor to reach 63.2 % of its final speed."""
    constants = _module_constants(constants)
    return _number(answer, constants.ka / constants.kv, "The pole is at -kv/ka, so the time "
                   "constant is ka/kv.", unit=" s")


# 04_feedforward_and_lqr ------------------------------------------------------------------

@_never_raises
def check_hold_voltage(answer, speed: float = 200.0, dt: float = 0.02):
    """Feedforward voltages [V_top, V_bottom] that hold v_top = speed, v_bottom = -speed."""
    r = np.array([speed, -speed, 0.0])
    ff = PlantInversionFeedforward(plant_model(), dt)
    ff.reset(r)
    return _array(answer, ff.calculate(r), "Holding a speed only has to beat the back-EMF: V = kv v.")


@_never_raises
def check_faster_theta(x_max, target: float = 1.0, dt: float = 0.02):
    """Bryson state tolerances whose slowest closed-loop time constant is below ``target`` s."""
    if _unanswered(x_max):
        return Feedback(None, "Not answered yet: replace None with your x_max.")
    try:
        tau = float(LQR(plant_model(), x_max, (12, 12), dt).time_constants.max())
    except (TypeError, ValueError) as error:
        return Feedback(False, f"That x_max is not a valid design: {error}")
    if not math.isfinite(tau) or tau > NEVER:  # a pole at (or within rounding of) |z| = 1
        return Feedback(False, "Not yet: a closed-loop pole sits on the unit circle, so one state is "
                               "never controlled (is its tolerance inf?). Hint: every state needs a "
                               "finite tolerance, and a smaller theta tolerance weighs theta errors more.")
    if tau < target:
        return Feedback(True, f"Correct: the slowest time constant is {fmt(tau, 3)} s, below "
                              f"{fmt(target, 1)} s.")
    return Feedback(False, f"Not yet: the slowest time constant is {fmt(tau, 3)} s. Hint: a "
                           f"smaller theta tolerance weighs theta errors more.")


# 05_kalman -------------------------------------------------------------------------------

@_never_raises
def check_per_sample_std(answer, meas_std: float = 0.01, dt: float = 0.02):
    """Per-sample measurement std the filter assumes: sqrt(R_d) = sigma / sqrt(dt)."""
    return _number(answer, meas_std / math.sqrt(dt), "WPILib's DiscretizeR uses R_d = R / dt, "
                   "so the per-sample std is sigma / sqrt(dt).", unit=" rad/s")


@_never_raises
def check_theta_gain(answer, meas_std: float = 0.1, dt: float = 0.02):
    """K[2, 2] of the Kalman filter with every measurement std set to ``meas_std``."""
    kf = KalmanFilter(plant_model(), (0.1, 0.1, 0.1), (meas_std,) * 3, dt)
    return _number(answer, float(kf.K[2, 2]), "Build KalmanFilter(plant, state_std, "
                   f"({meas_std}, {meas_std}, {meas_std}), dt) and read K[2, 2]: noisier "
                   "sensors get a smaller gain.")


# 06_closed_loop --------------------------------------------------------------------------

@_never_raises
def check_settling_time(answer, dt: float = 0.02, steps: int = 1500):
    """2 % settling time in seconds of the paper's loop for a 90 degree turn."""
    references = np.tile([0.0, 0.0, math.pi / 2], (steps, 1))
    result = simulate(plant_model(), references, Design(dt=dt))
    expected = settling_time(result.t, result.x[:, 2], math.pi / 2)
    return _number(answer, expected, "Run simulate with a 90 degree theta reference and find the "
                   "last time theta is outside 2 % of pi/2.", unit=" s", rel=0.0, abs_tol=0.05)


@_never_raises
def check_peak_voltage(answer, max_voltage: float = 6.0, dt: float = 0.02):
    """Peak |u| when the loop asks for v_top = 400, v_bottom = -400 rad/s with 6 V allowed."""
    references = np.tile([400.0, -400.0, 0.0], (100, 1))
    result = simulate(plant_model(), references, Design(dt=dt, max_voltage=max_voltage))
    return _number(answer, float(np.abs(result.u).max()), "desaturate scales the whole input "
                   "vector so its largest entry is max_voltage.", unit=" V")


# 07_steering_near_the_limit --------------------------------------------------------------

@_never_raises
def check_band_limit(answer, angle_degrees: float = 45.0, dt: float = 0.02):
    """Least time (s) to enter a 2 % band around a 45 degree turn from rest and stay, paper constants."""
    expected = time_optimal_turn(ModuleConstants(), dt, math.radians(angle_degrees), band=0.02).time
    return _number(answer, expected, "Call ds.time_optimal_turn(constants, 0.02, math.radians(45), band=0.02) "
                   "and read .time: entering the band is easier than arriving exactly.", unit=" s")


@_never_raises
def check_headroom(answer, fraction: float = 0.5, max_voltage: float = 12.0):
    """Volts left for turning when the wheel is held at ``fraction`` of free speed."""
    c = ModuleConstants()
    expected = max_voltage - c.kv * fraction * c.free_speed(max_voltage)
    return _number(answer, expected, "Holding the wheel at w costs kv * w volts of back-EMF: "
                   "12 - kv * 0.5 * (12 / kv) = 12 * 0.5.", unit=" V")


@_never_raises
def check_optimized_state(answer, angle_degrees: float = 170.0, speed: float = 2.0):
    """(angle in degrees, wheel speed) to command for 170 degrees at 2 m/s from 0 degrees."""
    if _unanswered(answer):
        return Feedback(None, "Not answered yet: replace None with (angle_degrees, speed).")
    angle, new_speed = optimize_module_state(math.radians(angle_degrees), speed, 0.0)
    return _array(answer, np.array([math.degrees(angle), new_speed]), "Turning 170 degrees is the same "
                  "as turning -10 degrees with the wheel reversed.")


# 08_robustness_latency_and_the_robot -----------------------------------------------------

@_never_raises
def check_input_error_volts(answer, factor: float = 1.2, wheel_speed: float = 130.0):
    """The input error [e_top, e_bottom] in volts that a kv 20 % too high looks like at speed w."""
    kv = ModuleConstants().kv
    expected = np.array([-(factor - 1.0) * kv * wheel_speed, (factor - 1.0) * kv * wheel_speed])
    return _array(answer, expected, "The true back-EMF is 1.2 kv v, the model's kv v: the model misses "
                  "0.2 kv v volts, against the motion (v_top = +w, v_bottom = -w).", rtol=1e-2)


@_never_raises
def check_delay_radius(answer, delay_steps: int = 1):
    """Spectral radius of the improved loop with a measurement one loop period late."""
    from .design import IMPROVED_DESIGN
    from .latency import delayed_loop_radius
    expected = delayed_loop_radius(plant_model(), IMPROVED_DESIGN, delay_steps * IMPROVED_DESIGN.dt)
    return _number(answer, expected, "Call ds.delayed_loop_radius(plant, ds.IMPROVED_DESIGN, 0.02): above 1 "
                   "means a mode that grows every period.", rel=1e-3)


# 09_coupled_inertia_and_friction ----------------------------------------------------------

@_never_raises
def check_coupling_term(answer, ka_common: float = 0.0005, ka_differential: float = 0.002):
    """A[0, 1] of the coupled model: how v_bottom's speed changes v_top's acceleration (1/s)."""
    from .coupled import CoupledConstants, coupled_plant_model
    expected = float(coupled_plant_model(CoupledConstants(ka_common=ka_common,
                                                          ka_differential=ka_differential)).A[0, 1])
    return _number(answer, expected, "A = -kv M^-1 with M = [[a + b, a - b], [a - b, a + b]] / 2; its "
                   "off-diagonal entry is -kv (1/a - 1/b) / 2.", unit=" 1/s")


@_never_raises
def check_friction_speed(answer, voltage: float = 3.0, ks: float = 0.3, kv: float = 0.023):
    """Steady speed in rad/s of a motor with static friction ks under a constant voltage."""
    return _number(answer, (voltage - ks) / kv, "At steady speed V = ks + kv v: friction takes ks, "
                   "the back-EMF the rest.", unit=" rad/s")


# 10_where_the_constants_come_from -------------------------------------------------------

@_never_raises
def check_quasistatic_kv(answer, kv: float = 0.023, rel: float = 0.02):
    """K_v in V/(rot/s) fitted from the notebook's quasistatic ramp (truth: kv V/(rad/s), within rel)."""
    expected = kv * 2 * math.pi
    if (not _unanswered(answer) and isinstance(answer, numbers.Real) and not isinstance(answer, (bool, np.bool_))
            and math.isclose(float(answer), kv, rel_tol=rel)):
        return Feedback(False, f"You gave {fmt(float(answer), 4)}: that is K_v per rad/s. The log is in "
                        "rotations (as SysIdRoutine logs), so K_v is in V/(rot/s): 2 pi times larger.")
    return _number(answer, expected, "On a slow ramp the acceleration is almost 0, so V = K_s + K_v v: K_v is the "
                   "slope of V against v, for example np.polyfit(v, V, 1)[0] (the intercept is K_s).",
                   unit=" V/(rot/s)", rel=rel)


@_never_raises
def check_sysid_mode(answer, v_top: float = 4.0, v_bottom: float = -4.0):
    """Which mode ('common' or 'differential') a test with these two motor voltages identifies."""
    if _unanswered(answer):
        return Feedback(None, "Not answered yet: replace None with 'common' or 'differential'.")
    if not isinstance(answer, str) or answer.strip().lower() not in ("common", "differential"):
        return Feedback(False, f"Expected 'common' or 'differential', got {answer!r}.")
    if v_top * v_bottom == 0:
        return Feedback(False, "With one motor at 0 V both modes move: such a test identifies neither.")
    expected = "common" if v_top * v_bottom > 0 else "differential"
    why = (f"V_top = {v_top:g} V and V_bottom = {v_bottom:g} V: the common-mode voltage (V_t + V_b)/2 is "
           f"{(v_top + v_bottom) / 2:g} V and the differential one (V_t - V_b)/2 is {(v_top - v_bottom) / 2:g} V, "
           f"so only the {expected} mode moves and the fit gives its K_a.")
    if answer.strip().lower() == expected:
        return Feedback(True, f"Correct: {expected}. {why}")
    return Feedback(False, f"Not quite. {why}")
