"""Checkers for the notebooks' "Try it" exercises.

Each ``check_...`` takes the student's answer, and the exercise's parameters as keywords
(the notebook's checker cell names every one), and returns a ``Feedback`` in one voice:

- "Correct: ..." with the value and why;
- "Close: ..." when the answer is the right value rounded too far (give more digits);
- "Not yet: ..." with a hint about the method, never the expected value;
- "Not answered yet: ..." while the answer is still None (the student copy's placeholder).

Each checker's ``expected(**parameters)`` is the value it compares with (None where any
answer in a range is right); the tests use it to check that no notebook prints an answer
before its exercise.
"""

from __future__ import annotations

import functools
import inspect
import math
import numbers
from dataclasses import dataclass

import control
import numpy as np

from . import _checks
from .analysis import controllability_rank
from .design import PAPER_DESIGN
from .feedforward import PlantInversionFeedforward
from .kalman import KalmanFilter
from .loop import desaturate
from .lqr import LQR
from .model import ModuleConstants, discretize, plant_model
from .printing import fmt
from .simulation import settling_time, simulate
from .turning import continuous_turn_limit, optimize_module_state, time_optimal_turn


@dataclass(frozen=True)
class Feedback:
    """The verdict on one answer; ``str()`` of it is the message.

    Parameters
    ----------
    correct : bool or None
        True, False, or None (not answered yet).
    message : str
        What the student reads: "Correct: ...", "Close: ...", "Not yet: ..." or "Not answered yet: ...".
    """

    correct: bool | None
    message: str

    def __str__(self) -> str:
        return self.message

    def _repr_pretty_(self, p, cycle):  # IPython shows the message, not a dataclass repr
        p.text(self.message)


NEVER = 1e6  # s: a closed-loop time constant this long means a state the design leaves alone
UNANSWERED = Feedback(None, "Not answered yet: replace None with your answer.")
CHECK_ERRORS = (TypeError, ValueError, ArithmeticError, IndexError, np.linalg.LinAlgError)
ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth")

# Unit slips: (factor from the asked unit to the slipped one, what the student used).
SECONDS = ((1000.0, "milliseconds"),)
RAD_PER_S = ((60 / (2 * math.pi), "rpm"), (180 / math.pi, "degrees per second"))
RADIANS = ((180 / math.pi, "degrees"),)
DEGREES = ((math.pi / 180, "radians"),)
VOLTS = ((1000.0, "millivolts"),)


def _exercise(expected):
    """Make a checker from ``body(answer, expected_value, **parameters)``.

    The checker is ``checker(answer, **parameters)``, with the parameters (and defaults) of
    ``expected``; it never raises: an answer or a parameter that makes the computation fail
    gets a Feedback that says why. ``checker.expected`` is ``expected``.
    """
    signature = inspect.signature(expected)

    def decorate(body):
        @functools.wraps(body)
        def checker(answer, **parameters):
            try:
                bound = signature.bind(**parameters)
                bound.apply_defaults()
                arguments = _parameters(bound.arguments, signature)
            except CHECK_ERRORS as error:  # the exercise's parameters (the notebook's), not the answer
                return Feedback(False, f"That cannot be checked: {error} (check the checker's parameters).")
            try:
                if _unanswered(answer):
                    return UNANSWERED
                value = expected(**arguments)
            except _ParameterError as error:
                return Feedback(False, f"That cannot be checked: {error} (check the checker's parameters).")
            except Exception as error:  # noqa: BLE001 - the answer is not used here: the parameters caused it
                given = {name: arguments[name] for name in parameters} or arguments
                shown = ", ".join(f"{name} = {_short(value)}" for name, value in given.items())
                return Feedback(False, f"That cannot be checked with {shown}: {_one_line(error)} (check the "
                                       f"checker's parameters).")
            try:
                if not _finite_expected(value):  # the instructor's parameters, not the student's answer
                    return Feedback(False, f"That cannot be checked: the expected value is {value!r}, not "
                                           f"finite (check the checker's parameters).")
                return body(answer, value, **arguments)
            except CHECK_ERRORS as error:
                return Feedback(False, f"Not yet: that cannot be checked ({error}).")
            except Exception as error:  # noqa: BLE001 - an answer whose __float__ or __array__ raises, say
                return Feedback(False, f"Not yet: that cannot be checked ({_one_line(error)}).")
        # The annotations are strings, as ``from __future__ import annotations`` leaves every other one.
        answer = inspect.Parameter("answer", inspect.Parameter.POSITIONAL_OR_KEYWORD, annotation="object")
        keywords = [p.replace(kind=inspect.Parameter.KEYWORD_ONLY) for p in signature.parameters.values()]
        checker.__signature__ = signature.replace(parameters=[answer, *keywords], return_annotation="Feedback")
        checker.expected = expected
        return checker
    return decorate


class _ParameterError(ValueError):
    """An exercise's parameters (the notebook's, not the student's answer) that cannot be checked."""


def _short(value) -> str:
    """A parameter's value for a message: a huge integer is not spelled out."""
    if isinstance(value, int) and abs(value) >= 10**30:
        return "a huge integer"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _one_line(error: BaseException) -> str:
    """An exception as one short line: its type and its message's first line."""
    text = (str(error).strip().splitlines() or [""])[0][:200]
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def _parameters(arguments: dict, signature: inspect.Signature) -> dict:
    """The exercise's parameters, each checked as its annotation says: a ``float`` is a finite real
    number (not a bool, complex, NaN or inf), an ``int`` an integer, a ``tuple`` finite real numbers,
    a ``str`` a string. TypeError or ValueError naming the parameter."""
    checked = {}
    for name, value in arguments.items():
        kind = signature.parameters[name].annotation
        if kind == "float":
            value = _checks.finite_scalar(value, name)
        elif kind == "int":
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
                raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
            value = int(value)
        elif kind == "tuple":
            array = _checks.float_array(value, name)
            if array.ndim != 1 or not np.isfinite(array).all():
                raise ValueError(f"{name} must be a list of finite numbers, got {value!r}")
            value = tuple(array.tolist())
        elif kind == "str" and not isinstance(value, str):
            raise TypeError(f"{name} must be a string, got {type(value).__name__}")
        checked[name] = value
    return checked


def _finite_expected(value) -> bool:
    """True unless ``value`` holds a number that is not finite (other kinds are the body's to judge)."""
    if value is None or isinstance(value, str):  # a range of right answers, or a word
        return True
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return True
    return bool(np.isfinite(array).all())


def _unanswered(answer) -> bool:
    return answer is None or answer is Ellipsis


def _shape_words(shape: tuple) -> str:
    if shape == ():
        return "one number"
    if len(shape) == 1:
        return f"a list of {shape[0]} numbers" if shape[0] != 1 else "a list of one number"
    if len(shape) == 2:
        return f"a list of {shape[0]} rows, each a list of {shape[1]} numbers"
    return f"a nested list with {len(shape)} levels"


def _where(index: tuple, shape: tuple, names=None) -> str:
    """Plain, 1-based words for one entry: "the second number (V_bottom)", "row 3, column 1"."""
    if len(shape) == 1:
        i = index[0]
        word = ORDINALS[i] if i < len(ORDINALS) else f"number {i + 1}"
        return f"the {word} number" + (f" ({names[i]})" if names else "")
    return f"the entry in row {index[0] + 1}, column {index[1] + 1}"


def _significant_digits(answer: float) -> int:
    """Significant digits as written: 18.6 has 3, 390.0 has 2 (trailing zeros of a whole number
    say nothing), 0.043 has 2."""
    text = f"{abs(answer):.15g}"
    if "e" in text:
        return len(text.split("e")[0].replace(".", "").strip("0"))
    if "." in text:
        return len(text.replace(".", "").lstrip("0"))
    return len(text.strip("0"))


def _rounded_too_far(answer: float, expected: float, rel: float, abs_tol: float) -> bool:
    """True when ``answer`` is ``expected`` rounded to the significant digits the student gave (at
    least two), or within three times the tolerance: the right method, too few digits."""
    if not expected or math.copysign(1.0, answer) != math.copysign(1.0, expected):
        return False
    if math.isclose(answer, expected, rel_tol=3 * rel, abs_tol=3 * abs_tol):
        return True
    digits = _significant_digits(answer)
    return digits >= 2 and math.isclose(float(f"{expected:.{digits}g}"), answer, rel_tol=1e-12)


def _as_number(answer):
    """(float, None) or (None, Feedback) for what is no finite real number."""
    if isinstance(answer, (bool, np.bool_)) or not isinstance(answer, numbers.Real):
        shape = np.shape(answer) if isinstance(answer, (list, tuple, np.ndarray)) else None
        given = _shape_words(shape) if shape not in (None, ()) else type(answer).__name__
        return None, Feedback(False, f"Not yet: the answer is one number; you gave {given}.")
    try:
        value = float(answer)
    except OverflowError:
        return None, Feedback(False, "Not yet: the answer is one number; yours is an integer too large "
                                     "for a float.")
    except Exception as error:  # noqa: BLE001 - its __float__ raised
        return None, Feedback(False, f"Not yet: the answer is one number; yours cannot be read as one "
                                     f"({_one_line(error)}).")
    if not math.isfinite(value):
        return None, Feedback(False, f"Not yet: the answer is a finite number; you gave {value!r}.")
    return value, None


def _shown(value: float, digits: int) -> str:
    """The student's number as they wrote it (15.5, not 15.5000), at most ``digits`` + 6 significant digits."""
    return f"{value:.{digits + 6}g}"


def _number(answer, expected: float, why: str, hint: str, *, unit: str = "", rel: float = 1e-3,
            abs_tol: float = 0.0, digits: int = 4, slips=(), wrong=()) -> Feedback:
    """One number. ``why`` follows a right answer, ``hint`` (about the method) a wrong one;
    ``slips`` are unit slips (factor, unit); ``wrong`` are known wrong methods (value, hint)."""
    value, refused = _as_number(answer)
    if refused:
        return refused
    if math.isclose(value, expected, rel_tol=rel, abs_tol=abs_tol):
        if 0 < abs(expected) < 0.1:  # four significant digits, not four decimals
            digits = max(digits, 3 - math.floor(math.log10(abs(expected))))
        return Feedback(True, f"Correct: {fmt(expected, digits)}{unit}. {why}")
    shown = _shown(value, digits)
    if _rounded_too_far(value, expected, rel, abs_tol):
        return Feedback(False, f"Close: {shown}{unit} is the right idea, rounded too far. Give at "
                               f"least 4 significant digits (or pass the computed value).")
    for factor, slipped in slips:
        if math.isclose(value, expected * factor, rel_tol=3 * rel, abs_tol=abs_tol * abs(factor)):
            return Feedback(False, f"Not yet: that looks like the answer in {slipped}; the question asks "
                                   f"for{unit or ' the unit it names'}. Convert it.")
    for wrong_value, wrong_hint in wrong:
        if math.isclose(value, wrong_value, rel_tol=3 * rel, abs_tol=abs_tol):
            return Feedback(False, f"Not yet: you gave {shown}{unit}. {wrong_hint}")
    if expected and math.isclose(value, -expected, rel_tol=3 * rel, abs_tol=abs_tol):
        return Feedback(False, f"Not yet: check the sign. Hint: {hint}")
    return Feedback(False, f"Not yet: you gave {shown}{unit}. Hint: {hint}")


def _array(answer, expected: np.ndarray, why: str, hint: str, *, rtol: float = 1e-3, atol: float = 1e-9,
           names=None, wrong=()) -> Feedback:
    """A list (or nested list) of numbers; the same voice as ``_number``."""
    shape = getattr(answer, "shape", None)
    if isinstance(answer, np.ndarray) and shape != expected.shape:  # before any copy: it may be huge
        return Feedback(False, f"Not yet: the answer is {_shape_words(expected.shape)}; you gave "
                               f"{_shape_words(shape)}. Hint: {hint}")
    try:
        given = _checks.float_array(answer, "answer")
    except (TypeError, ValueError):
        return Feedback(False, f"Not yet: the answer is {_shape_words(expected.shape)}; yours is not a "
                               f"list of real numbers.")
    except Exception as error:  # noqa: BLE001 - its __array__ raised, or it would not fit in memory
        return Feedback(False, f"Not yet: the answer is {_shape_words(expected.shape)}; yours cannot be read "
                               f"as numbers ({_one_line(error)}).")
    if given.shape != expected.shape:
        return Feedback(False, f"Not yet: the answer is {_shape_words(expected.shape)}; you gave "
                               f"{_shape_words(given.shape)}. Hint: {hint}")
    if not np.isfinite(given).all():
        return Feedback(False, "Not yet: every number must be finite (no inf or nan).")
    if np.allclose(given, expected, rtol=rtol, atol=atol):
        return Feedback(True, f"Correct. {why}")
    for wrong_value, wrong_hint in wrong:
        if np.allclose(given, wrong_value, rtol=3 * rtol, atol=atol):
            return Feedback(False, f"Not yet: {wrong_hint}")
    if np.allclose(given, expected, rtol=0.01, atol=10 * atol):
        return Feedback(False, "Close: every number is nearly right, but rounded too far. Give at least 4 "
                               "significant digits (or pass the computed values).")
    if np.allclose(given, -expected, rtol=rtol, atol=atol):
        return Feedback(False, f"Not yet: every sign is the wrong way round. Hint: {hint}")
    off = ~np.isclose(given, expected, rtol=rtol, atol=atol)
    worst = tuple(int(i) for i in np.argwhere(off)[0])
    count = int(off.sum())
    others = "" if count == 1 else f" ({count} numbers are off in all)"
    return Feedback(False, f"Not yet: {_where(worst, expected.shape, names)} is off{others}. Hint: {hint}")


# 00_start_here --------------------------------------------------------------------------

def _pseudoinverse(ka: float = 0.0025):
    return np.linalg.pinv(np.asarray(plant_model(ModuleConstants(ka=ka)).B, float))


@_exercise(_pseudoinverse)
def check_pseudoinverse(answer, expected, ka):
    """The Moore-Penrose pseudoinverse B+ of B (eq. 17) for another ka, a 2x3 matrix.

    Parameters
    ----------
    answer : list of list of float or None
        The student's answer: B+, 2x3 (None: not answered yet).
    ka : float
        Motor acceleration constant, V/(rad/s^2).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    b = 1 / ka
    return _array(answer, expected,
                  f"B has independent columns, so B+ = (B^T B)^-1 B^T: 1/{fmt(b, 0)} = {fmt(ka, 4)} on the "
                  "diagonal, and a zero column for theta, which no input moves directly.",
                  "B+ has as many rows as B has columns. For a diagonal block, invert each diagonal entry; "
                  "a row of zeros in B becomes a column of zeros in B+.",
                  atol=1e-12, wrong=[(np.asarray(plant_model(ModuleConstants(ka=ka)).B, float).T,
                                      "That is B transposed: B+ undoes B, so its entries are 1 over B's.")])


# 01_model -------------------------------------------------------------------------------

def _free_speed(voltage: float = 9.0, kv: float = ModuleConstants().kv):
    return voltage / kv


@_exercise(_free_speed)
def check_free_speed(answer, expected, voltage, kv):
    """Motor speed in rad/s that a constant voltage settles at (eq. 7 with v_dot = 0).

    Parameters
    ----------
    answer : float or None
        The student's answer: the speed, rad/s (None: not answered yet).
    voltage : float
        The constant voltage, V.
    kv : float
        Motor velocity constant, V/(rad/s).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _number(answer, expected, "At steady state v_dot = 0, so eq. 7 gives v = V / kv.",
                   "set v_dot = 0 in eq. 7 and solve for v.", unit=" rad/s", slips=RAD_PER_S,
                   wrong=[(voltage * kv, "That is V times kv: kv is volts per rad/s, so divide the volts by it.")])


def _turn_rate(v_top: float = 120.0, v_bottom: float = -40.0, turn_ratio: float = ModuleConstants().turn_ratio):
    return turn_ratio * (v_top + v_bottom) / 2


@_exercise(_turn_rate)
def check_turn_rate(answer, expected, v_top, v_bottom, turn_ratio):
    """Module turn rate theta_dot in rad/s for given motor speeds (eq. 12).

    Parameters
    ----------
    answer : float or None
        The student's answer: theta_dot, rad/s (None: not answered yet).
    v_top : float
        The top motor's speed, rad/s.
    v_bottom : float
        The bottom motor's speed, rad/s.
    turn_ratio : float
        Module rad per motor rad.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    difference = turn_ratio * (v_top - v_bottom) / 2
    return _number(answer, expected, "Eq. 12: theta_dot = turn_ratio * (v_top + v_bottom) / 2: only the "
                   "common mode turns the module.", "eq. 12 says which combination of the two speeds turns "
                   "the module, and by which ratio.", unit=" rad/s", slips=RAD_PER_S[1:],
                   wrong=[(difference, "That uses the difference of the speeds: in eq. 12 it is their sum "
                                       "(the common mode) that turns the module.")])


def _a_matrix(kv: float = 0.02, ka: float = 0.002, turn_ratio: float = 1 / 20):
    return np.asarray(plant_model(ModuleConstants(kv=kv, ka=ka, turn_ratio=turn_ratio)).A)


@_exercise(_a_matrix)
def check_a_matrix(answer, expected, kv, ka, turn_ratio):
    """The A matrix of eq. 16 for other constants.

    Parameters
    ----------
    answer : list of list of float or None
        The student's answer: A, 3x3, 1/s (None: not answered yet).
    kv : float
        Motor velocity constant, V/(rad/s).
    ka : float
        Motor acceleration constant, V/(rad/s^2).
    turn_ratio : float
        Module rad per motor rad.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _array(answer, expected, "Eq. 16: -kv/ka on the first two diagonal entries, turn_ratio/2 twice in "
                  "the last row.", "eq. 16 gives each entry as a formula in kv, ka and turn_ratio; rows are "
                  "v_top, v_bottom, theta.")


# 02_validation --------------------------------------------------------------------------

def _rank_one_motor():
    plant = plant_model()
    return controllability_rank(control.ss(plant.A, np.asarray(plant.B)[:, :1], plant.C, np.zeros((3, 1))))


@_exercise(_rank_one_motor)
def check_rank_one_motor(answer, expected):
    """Rank of the controllability matrix when only the top motor has a voltage (B's first column).

    Parameters
    ----------
    answer : int or None
        The student's answer: the rank (None: not answered yet).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    value, refused = _as_number(answer)
    if refused:
        return refused
    if value == expected:
        return Feedback(True, f"Correct: {expected}. V_top reaches v_top and, through eq. 12, theta; "
                              "no voltage reaches v_bottom, so one state is out of reach.")
    hints = {3: "Not yet: 3 would mean every state can be reached. Can anything move v_bottom now?",
             1: "Not yet: the rank counts the independent columns of R = [b, Ab, A^2 b], not the inputs. "
                "Write those three columns out.",
             0: "Not yet: b itself is a nonzero column of R, so the rank is at least 1."}
    return Feedback(False, hints.get(value, f"Not yet: you gave {_shown(value, 0)}. The rank is a whole "
                                           "number from 0 to 3: the number of independent columns of R."))


def _discrete_eigenvalues(dt: float = 0.01):
    return np.sort(np.linalg.eigvals(discretize(plant_model(), dt).A).real)[::-1]


@_exercise(_discrete_eigenvalues)
def check_discrete_eigenvalues(answer, expected, dt):
    """Eigenvalues of A_d = e^(A dt), sorted from largest to smallest.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: the three eigenvalues (None: not answered yet).
    dt : float
        The sample period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    poles = np.sort(np.linalg.eigvals(np.asarray(plant_model().A)).real)[::-1]
    return _array(answer, expected, f"Each continuous eigenvalue s maps to z = e^(s dt): e^0 = 1 and "
                  f"e^(-23 * {dt}) = {fmt(math.exp(-23 * dt))}.", "map each eigenvalue of A (notebook 02 "
                  "prints them) with z = e^(lambda dt), then sort from largest to smallest.",
                  wrong=[(poles, "Those are the eigenvalues of A, the continuous model: map each one to the "
                                 "sampled model."),
                         (1 + poles * dt, "That is 1 + lambda dt, the first two terms of the exponential: use "
                                          "the exponential itself.")])


# 03_step_and_forced_response -------------------------------------------------------------

def _theta_ramp_rate(voltage: float = 10.0):
    c = ModuleConstants()
    return c.turn_ratio * voltage / c.kv


@_exercise(_theta_ramp_rate)
def check_theta_ramp_rate(answer, expected, voltage):
    """Steady ramp rate of theta in rad/s with ``voltage`` on both motors.

    Parameters
    ----------
    answer : float or None
        The student's answer: the ramp rate, rad/s (None: not answered yet).
    voltage : float
        The voltage on both motors, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _number(answer, expected, "Both motors settle at V/kv, so theta_dot = turn_ratio * V/kv and theta "
                   "keeps growing: an integrator.", "find each motor's steady speed first, then put both into "
                   "eq. 12.", unit=" rad/s", slips=RAD_PER_S[1:],
                   wrong=[(expected / 2, "That is the rate with the voltage on one motor only: here both motors "
                                         "turn the module."),
                          (voltage / ModuleConstants().kv, "That is the motors' speed: eq. 12 turns it into the "
                                                           "module's.")])


def _time_constant(kv: float = 0.02, ka: float = 0.003):
    return ka / kv


@_exercise(_time_constant)
def check_time_constant(answer, expected, kv, ka):
    """Time in seconds for a motor to reach 63.2 % of its final speed.

    Parameters
    ----------
    answer : float or None
        The student's answer: the time, s (None: not answered yet).
    kv : float
        Motor velocity constant, V/(rad/s).
    ka : float
        Motor acceleration constant, V/(rad/s^2).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _number(answer, expected, "The pole is at -kv/ka, so the time constant is ka/kv.",
                   "the motor's pole is -kv/ka (1/s); the time constant is the time, in s, that goes with it.",
                   unit=" s", slips=SECONDS,
                   wrong=[(kv / ka, "That is kv/ka, the size of the pole in 1/s: the time constant is its "
                                    "inverse.")])


# 04_feedforward_and_lqr ------------------------------------------------------------------

def _hold_voltage(speed: float = 300.0, dt: float = 0.02):
    r = np.array([speed, -speed, 0.0])
    ff = PlantInversionFeedforward(plant_model(), dt)
    ff.reset(r)
    return ff.calculate(r)


@_exercise(_hold_voltage)
def check_hold_voltage(answer, expected, speed, dt):
    """Feedforward voltages [V_top, V_bottom] that hold v_top = speed, v_bottom = -speed.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: [V_top, V_bottom], V (None: not answered yet).
    speed : float
        The motor speed held, rad/s.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    plant = plant_model()
    continuous = np.linalg.pinv(plant.B) @ (-np.asarray(plant.A) @ [speed, -speed, 0.0])
    return _array(answer, expected, "Holding a speed only has to beat the back-EMF: V = kv v.",
                  "at a steady speed the motor does not accelerate; eq. 6 then says how many volts it needs.",
                  names=("V_top", "V_bottom"),
                  wrong=[(continuous, "That is eq. 29 with the continuous A and B: the one-step equation needs "
                                      "the sampled A_d and B_d (see the erratum).")])


def _faster_theta(target: float = 0.3, max_voltage: float = 12.0, dt: float = 0.02):
    return None  # any x_max that meets both conditions is right


@_exercise(_faster_theta)
def check_faster_theta(x_max, expected, target, max_voltage, dt):
    """Bryson state tolerances for a faster turn within the voltage limit.

    The slowest closed-loop time constant must be below ``target`` s, and the feedback may ask
    for at most ``max_voltage`` on the paper's 90 degree step from rest.

    Parameters
    ----------
    answer : tuple of float or None
        The student's answer: x_max, the three Bryson tolerances (rad/s, rad/s, rad) (None: not answered yet).
    target : float
        The slowest closed-loop time constant allowed, s.
    max_voltage : float
        The most the feedback may ask for, V.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    try:
        lqr = LQR(plant_model(), x_max, (12, 12), dt)
    except (TypeError, ValueError) as error:
        return Feedback(False, f"Not yet: that x_max is not a valid design ({error}).")
    tau = float(lqr.time_constants.max())
    asked = float(np.abs(lqr.K @ [0.0, 0.0, math.pi / 2]).max())  # V, the first step's feedback
    if not math.isfinite(tau) or tau > NEVER:  # a pole at (or within rounding of) |z| = 1
        return Feedback(False, "Not yet: a closed-loop pole sits on the unit circle, so one state is never "
                               "controlled (is its tolerance inf?). Hint: every state needs a finite tolerance.")
    fast, gentle = tau < target, asked <= max_voltage
    if fast and gentle:
        return Feedback(True, f"Correct: the slowest time constant is {fmt(tau, 3)} s, below {fmt(target, 2)} s, "
                              f"and the 90 degree step asks for {fmt(asked, 2)} V, within {fmt(max_voltage, 0)} V.")
    if fast:
        return Feedback(False, f"Not yet: fast enough ({fmt(tau, 3)} s), but the 90 degree step asks for "
                               f"{fmt(asked, 1)} V, more than the motors have. Hint: that first input is theta's "
                               "gain times pi/2; a looser theta tolerance, or tighter velocity tolerances, make the "
                               "gain smaller.")
    return Feedback(False, f"Not yet: the slowest time constant is {fmt(tau, 3)} s. Hint: theta is slow "
                           "because Bryson's rule prices motor speed: loosen the velocity tolerances (or tighten "
                           "theta's).")


# 05_kalman -------------------------------------------------------------------------------

def _per_sample_std(meas_std: float = 0.02, dt: float = 0.005):
    return meas_std / math.sqrt(dt)


@_exercise(_per_sample_std)
def check_per_sample_std(answer, expected, meas_std, dt):
    """Per-sample measurement std the filter assumes: sqrt(R_d) = sigma / sqrt(dt).

    Parameters
    ----------
    answer : float or None
        The student's answer: the per-sample std (None: not answered yet).
    meas_std : float
        The continuous measurement std sigma.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _number(answer, expected, "WPILib's DiscretizeR uses R_d = R / dt, so the per-sample std is "
                   "sigma / sqrt(dt).", "R_d = R_c / dt is a variance; the std is its square root.",
                   unit=" rad/s",
                   wrong=[(meas_std * math.sqrt(dt), "That is sigma * sqrt(dt), the rule for the process noise: "
                                                     "a measurement averaged over one period is noisier."),
                          (meas_std / dt, "That divides the std by dt: R_d = R_c / dt divides the variance, "
                                          "the square of the std."),
                          (meas_std**2 / dt, "That is the variance R_d: the question asks for the std.")])


def _velocity_gain(meas_std: float = 0.05, dt: float = 0.02):
    return float(KalmanFilter(plant_model(), (0.1, 0.1, 0.1), (meas_std,) * 3, dt).K[0, 0])


@_exercise(_velocity_gain)
def check_velocity_gain(answer, expected, meas_std, dt):
    """K[0, 0] (filter form) of the Kalman filter with every measurement std set to ``meas_std``.

    Parameters
    ----------
    answer : float or None
        The student's answer: K[0, 0] (None: not answered yet).
    meas_std : float
        Every measurement's std.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    kf = KalmanFilter(plant_model(), (0.1, 0.1, 0.1), (meas_std,) * 3, dt)
    return _number(answer, expected, "Noisier sensors get a smaller gain: the filter leans on the model.",
                   "build the filter with the new measurement stds and read the entry of K for a v_top "
                   "measurement (row 1, column 1).",
                   wrong=[(float(kf.predictor_gain[0, 0]), "That is the predictor-form gain L = A_d K "
                                                           "(python-control's dlqe): WPILib's filter uses K."),
                          (float(kf.K[2, 2]), "That is the theta entry: the question asks for v_top's.")])


# 06_closed_loop --------------------------------------------------------------------------

SETTLE_TRIALS = 20  # noisy runs whose spread of settling times the checker accepts
MAX_SETTLE_SECONDS = 120.0  # s: 6000 steps x 21 runs, about 2 s; far beyond any settling time asked


def _settling_time(velocity_tolerance: float = 0.3, seed: int = 1, seconds: float = 20.0):
    runs = _settling_runs(velocity_tolerance, seed, seconds, 1)
    return settling_time(runs.t, runs.x[:, 2], math.pi / 2)


def _settling_runs(velocity_tolerance, seed, seconds, trials):
    design = PAPER_DESIGN.replace(x_max=(velocity_tolerance, velocity_tolerance, 0.01))
    if not 0.0 < seconds <= MAX_SETTLE_SECONDS:  # bounded before the reference is built
        raise _ParameterError(f"seconds must be a run length from 0 to {MAX_SETTLE_SECONDS:g} s, got {seconds:g}")
    steps = max(1, int(round(seconds / design.dt)))
    return simulate(plant_model(), np.tile([0.0, 0.0, math.pi / 2], (steps, 1)), design, seed=seed, trials=trials)


@_exercise(_settling_time)
def check_settling_time(answer, expected, velocity_tolerance, seed, seconds):
    """2 % settling time in s of the paper's loop, velocity tolerances loosened, for a 90 degree step.

    Parameters
    ----------
    answer : float or None
        The student's answer: the settling time, s (None: not answered yet).
    velocity_tolerance : float
        The Bryson tolerance on both motor speeds, rad/s.
    seed : int
        The noise's seed of the run.
    seconds : float
        The run's length, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    runs = _settling_runs(velocity_tolerance, seed, seconds, SETTLE_TRIALS)
    times = [settling_time(runs.t, x[:, 2], math.pi / 2) for x in runs.x] + [expected]
    dt = PAPER_DESIGN.dt
    low, high = min(times) - dt, max(times) + dt  # any seed's answer, to one sample
    value, refused = _as_number(answer)
    if refused:
        return refused
    if low <= value <= high:
        return Feedback(True, f"Correct: {fmt(value, 2)} s (with seed={seed}: {fmt(expected, 2)} s; other seeds "
                              f"move it by a sample or two). Looser velocity tolerances let the motors spin up.")
    hint = ("run ds.simulate with the changed x_max for the whole time asked, then ds.settling_time on theta "
            "(column 3 of result.x) with the target pi/2.")
    if math.isinf(value):
        return Feedback(False, f"Not yet: inf means the run ended before theta settled. Hint: {hint}")
    return Feedback(False, f"Not yet: you gave {_shown(value, 2)} s. Hint: {hint}")


def _desaturated(wanted: tuple = (15.0, -5.0), max_voltage: float = 10.0):
    return desaturate(np.asarray(wanted, float), max_voltage)


@_exercise(_desaturated)
def check_desaturated(answer, expected, wanted, max_voltage):
    """The voltages desaturation sends when the controller asks for ``wanted`` with ``max_voltage`` allowed.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: [V_top, V_bottom], V (None: not answered yet).
    wanted : tuple
        The voltages the controller asks for, V.
    max_voltage : float
        The limit, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    wanted = np.asarray(wanted, float)
    return _array(answer, expected, "Desaturation scales the whole vector so its largest entry is the limit, "
                  "so the ratio between the motors, and with it the motion, is kept.",
                  "scale the whole vector by one factor so that its largest entry (in size) is the limit.",
                  names=("V_top", "V_bottom"),
                  wrong=[(np.clip(wanted, -max_voltage, max_voltage),
                          "That clips each entry on its own, which changes the ratio between the motors."),
                         (desaturate(wanted, 12.0), "That scales to 12 V: this question allows less.")])


# 07_steering_near_the_limit --------------------------------------------------------------

def _band_limit(angle_degrees: float = 70.0, dt: float = 0.01):
    return time_optimal_turn(ModuleConstants(), dt, math.radians(angle_degrees), band=0.02).time


@_exercise(_band_limit)
def check_band_limit(answer, expected, angle_degrees, dt):
    """Least time (s) to enter a 2 % band around a turn from rest and stay, paper constants.

    Parameters
    ----------
    answer : float or None
        The student's answer: the time, s (None: not answered yet).
    angle_degrees : float
        The turn, degrees.
    dt : float
        The loop period, s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    exact = time_optimal_turn(ModuleConstants(), dt, math.radians(angle_degrees)).time
    smooth = continuous_turn_limit(ModuleConstants(), math.radians(angle_degrees))
    return _number(answer, expected, "Entering the band is easier than arriving exactly.",
                   "the fair bound asks for the band, in the sampled model at this dt.", unit=" s",
                   slips=SECONDS, abs_tol=1e-9,
                   wrong=[(exact, "That is the time to arrive exactly at this angle, at rest: a settling time only "
                                  "needs the 2 % band."),
                          (smooth, "That is the continuous limit, with no sampling: the loop runs at dt.")])


def _headroom(wheel_speed: float = 200.0, max_voltage: float = 12.0):
    return max_voltage - ModuleConstants().kv * wheel_speed


@_exercise(_headroom)
def check_headroom(answer, expected, wheel_speed, max_voltage):
    """Volts left for turning when the wheel is held at ``wheel_speed`` (motor rad/s).

    Parameters
    ----------
    answer : float or None
        The student's answer: the volts left, V (None: not answered yet).
    wheel_speed : float
        The wheel's motor speed, rad/s.
    max_voltage : float
        The battery's limit, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _number(answer, expected, "Holding the wheel at w costs kv * w volts of back-EMF; the rest can turn.",
                   "holding a speed costs its back-EMF (notebook 04); what is left of the battery can turn.",
                   unit=" V", slips=VOLTS,
                   wrong=[(max_voltage - expected, "That is what holding the wheel costs: the question asks "
                                                   "what is left.")])


def _optimized_state(goal_degrees: float = -125.0, speed: float = 1.8, current_degrees: float = 25.0):
    angle, new_speed = optimize_module_state(math.radians(goal_degrees), speed, math.radians(current_degrees))
    return np.array([math.degrees(angle), new_speed])


@_exercise(_optimized_state)
def check_optimized_state(answer, expected, goal_degrees, speed, current_degrees):
    """(angle in degrees, wheel speed) to command for a goal, from the current module angle.

    Parameters
    ----------
    answer : tuple of float or None
        The student's answer: (angle in degrees, wheel speed) (None: not answered yet).
    goal_degrees : float
        The goal's angle, degrees.
    speed : float
        The goal's wheel speed.
    current_degrees : float
        The module's angle now, degrees.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    try:
        given = _checks.float_array(answer, "answer")
    except (TypeError, ValueError):
        given = None
    if given is None or given.shape != (2,) or not np.isfinite(given).all():
        return Feedback(False, "Not yet: the answer is a list of two numbers: (angle in degrees, speed in m/s).")
    angle, new_speed = given

    def same_heading(a, b):  # angles equal up to whole turns
        return abs(math.remainder(a - b, 360.0)) < 0.05

    def turn(a):  # degrees the module turns to reach a
        return abs(math.remainder(a - current_degrees, 360.0))

    if same_heading(angle, expected[0]) and math.isclose(new_speed, expected[1], rel_tol=1e-3):
        return Feedback(True, f"Correct: the module turns {fmt(turn(angle), 0)} degrees and the wheel runs the "
                              "other way; any angle a whole turn away is the same heading.")
    if same_heading(math.degrees(angle), expected[0]) and math.isclose(new_speed, expected[1], rel_tol=1e-3):
        return Feedback(False, "Not yet: that angle looks like radians; the question asks for degrees.")
    if same_heading(angle, goal_degrees) and math.isclose(new_speed, speed, rel_tol=1e-3):
        return Feedback(False, f"Not yet: that is the goal itself, a {fmt(turn(angle), 0)} degree turn. Hint: a "
                               "module never needs to turn more than 90 degrees.")
    if same_heading(angle, expected[0]):
        return Feedback(False, "Not yet: the angle is right; check the wheel speed. Pointing the other way, the "
                               "wheel must run backwards.")
    return Feedback(False, "Not yet: pointing the wheel half a turn away and running it backwards drives the "
                           "same way. Hint: pick whichever of the two headings is the smaller turn from where "
                           "the module points now.")


# 08_robustness_latency_and_the_robot -----------------------------------------------------

def _input_error_volts(factor: float = 0.9, wheel_speed: float = 200.0):
    kv = ModuleConstants().kv
    return np.array([-(factor - 1.0) * kv * wheel_speed, (factor - 1.0) * kv * wheel_speed])


@_exercise(_input_error_volts)
def check_input_error_volts(answer, expected, factor, wheel_speed):
    """The input error [e_top, e_bottom] in volts that a kv off by ``factor`` looks like at speed w.

    Parameters
    ----------
    answer : list of float or None
        The student's answer: [e_top, e_bottom], V (None: not answered yet).
    factor : float
        The true kv / the model's kv.
    wheel_speed : float
        The wheel's motor speed w, rad/s.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _array(answer, expected, f"The true back-EMF is {factor:g} kv v, the model's kv v, so e = "
                  f"-({factor:g} - 1) kv v on each motor: {fmt(abs(factor - 1) * 100, 0)} % of kv v, "
                  f"{'along' if factor < 1 else 'against'} each motor's motion.",
                  "write eq. 6 with the true kv and move the difference to the input side: x_dot = Ax + B(u + e).",
                  rtol=1e-2, names=("e_top", "e_bottom"),
                  wrong=[(-expected, "The signs are the wrong way round. A true kv that is "
                          f"{'lower' if factor < 1 else 'higher'} than the model's means a "
                          f"{'smaller' if factor < 1 else 'larger'} back-EMF: does the motor then act as if it "
                          "got volts along its motion, or against it?")])


def _delay_radius(delay_steps: int = 2):
    from .design import IMPROVED_DESIGN  # the lead may retune it: the checker reads it when it checks
    from .latency import delayed_loop_radius
    return delayed_loop_radius(plant_model(), IMPROVED_DESIGN, delay_steps * IMPROVED_DESIGN.dt)


@_exercise(_delay_radius)
def check_delay_radius(answer, expected, delay_steps):
    """Spectral radius of the improved loop with a measurement ``delay_steps`` loop periods late.

    Parameters
    ----------
    answer : float or None
        The student's answer: the spectral radius (None: not answered yet).
    delay_steps : int
        The measurement's delay, loop periods.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    one = _delay_radius(1) if delay_steps != 1 else math.nan
    return _number(answer, expected, "Below 1 the loop is stable at this delay; above 1 a mode would grow every "
                   "period.",
                   "the delay is given in seconds: this many loop periods times dt.",
                   wrong=[(one, "That is the radius one period late: this measurement is later.")])


# 09_coupled_inertia_and_friction ----------------------------------------------------------

def _coupling_term(ka_common: float = 0.0005, ka_differential: float = 0.002):
    from .coupled import CoupledConstants, coupled_plant_model
    return float(coupled_plant_model(CoupledConstants(ka_common=ka_common, ka_differential=ka_differential)).A[0, 1])


@_exercise(_coupling_term)
def check_coupling_term(answer, expected, ka_common, ka_differential):
    """A[0, 1] of the coupled model: how v_bottom's speed changes v_top's acceleration (1/s).

    Parameters
    ----------
    answer : float or None
        The student's answer: A[0, 1], 1/s (None: not answered yet).
    ka_common : float
        The common mode's K_a, V/(rad/s^2).
    ka_differential : float
        The differential mode's K_a, V/(rad/s^2).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _number(answer, expected, "A = -kv M^-1 with M = [[a + b, a - b], [a - b, a + b]] / 2; its "
                   "off-diagonal entry is -kv (1/a - 1/b) / 2.",
                   "A = -kv M^-1: invert M (a 2x2 matrix) and read row 1, column 2.", unit=" 1/s")


def _friction_speed(voltage: float = 3.0, ks: float = 0.3, kv: float = 0.023):
    return (voltage - ks) / kv


@_exercise(_friction_speed)
def check_friction_speed(answer, expected, voltage, ks, kv):
    """Steady speed in rad/s of a motor with static friction ks under a constant voltage.

    Parameters
    ----------
    answer : float or None
        The student's answer: the speed, rad/s (None: not answered yet).
    voltage : float
        The constant voltage, V.
    ks : float
        Static friction, V.
    kv : float
        Motor velocity constant, V/(rad/s).

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _number(answer, expected, "At steady speed V = ks + kv v: friction takes ks, the back-EMF the rest.",
                   "at a steady speed there is no acceleration term; friction takes its share of the volts first.",
                   unit=" rad/s", slips=RAD_PER_S,
                   wrong=[(voltage / kv, "That leaves friction out."),
                          ((voltage + ks) / kv, "Friction takes volts away from the motion, it does not add them.")])


# 10_where_the_constants_come_from -------------------------------------------------------

def _quasistatic_kv(team: str = "another team"):
    from .sysid import EXAMPLE_TEAMS
    if team not in EXAMPLE_TEAMS:
        raise _ParameterError(f"team must be one of {sorted(EXAMPLE_TEAMS)}, got {team!r}")
    return EXAMPLE_TEAMS[team]["kv"] * 2 * math.pi  # V/(rot/s): the log is in rotations, as SysIdRoutine logs


@_exercise(_quasistatic_kv)
def check_quasistatic_kv(answer, expected, team):
    """K_v in V/(rot/s) fitted from a quasistatic ramp of ``ds.sysid.example_recording(team)``.

    Within 2 %: a fit of noisy data, not a formula.

    Parameters
    ----------
    answer : float or None
        The student's answer: K_v, V/(rot/s) (None: not answered yet).
    team : str
        A key of ``sysid.EXAMPLE_TEAMS``.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    return _number(answer, expected, "On a slow ramp the acceleration is almost 0, so V = K_s + K_v v: K_v is "
                   "the slope of V against v.",
                   "on a slow ramp a is almost 0: fit a straight line to V against v (np.polyfit(v, V, 1)); "
                   "which coefficient is the slope?", unit=" V/(rot/s)", rel=0.02,
                   slips=((1 / (2 * math.pi), "V/(rad/s), but the log is in rotations"),))


def _sysid_mode(v_top: float = -5.0, v_bottom: float = -5.0):
    if v_top == 0 or v_bottom == 0:  # not the product: 1e-200 * 1e-200 is 0 too
        raise _ParameterError("with one motor at 0 V both modes move: such a test identifies neither")
    return "common" if (v_top > 0) == (v_bottom > 0) else "differential"


@_exercise(_sysid_mode)
def check_sysid_mode(answer, expected, v_top, v_bottom):
    """Which mode ("common" or "differential") a SysId test with these two motor voltages identifies.

    Parameters
    ----------
    answer : str or None
        The student's answer: "common" or "differential" (None: not answered yet).
    v_top : float
        The top motor's voltage, V.
    v_bottom : float
        The bottom motor's voltage, V.

    Returns
    -------
    Feedback
        The verdict; its ``str()`` is the message for the student.
    """
    if not isinstance(answer, str) or answer.strip().lower() not in ("common", "differential"):
        return Feedback(False, f"Not yet: the answer is one of two words, \"common\" or \"differential\"; you gave "
                               f"{answer!r}.")
    if answer.strip().lower() == expected:
        return Feedback(True, f"Correct: {expected}. V_top = {v_top:g} V and V_bottom = {v_bottom:g} V: only the "
                              f"{expected} mode gets a voltage, so only it moves and the fit gives its K_a.")
    return Feedback(False, "Not yet: split the two voltages into (V_t + V_b)/2 and (V_t - V_b)/2; the mode "
                           "whose voltage is not zero is the one that moves.")
