"""The checkers' one voice: the verdict, the decorator that makes a checker, and the comparison of
numbers and arrays (with unit slips and known wrong methods) that every notebook's checkers share."""

from __future__ import annotations

import functools
import inspect
import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .. import _checks


@dataclass(frozen=True)
class Feedback:
    """The verdict on one answer; ``str()`` of it is the message.

    Parameters
    ----------
    correct : bool or None
        True, False, or None (not answered yet).
    message : str
        What the student reads: "Correct. ...", "Close: ...", "Not yet: ..." or "Not answered yet: ...".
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

# What an answer of 0 V on both motors does, for the checkers whose answer is (V_top, V_bottom).
ZERO_VOLTS = ("0 V on both motors is no command at all: with no volts the back-EMF brakes both motors to rest, so "
              "nothing holds a speed or turns the module.")


def exercise(expected: Callable[..., object]) -> Callable[[Callable[..., Feedback]], Callable[..., Feedback]]:
    """Make a checker from ``body(answer, expected_value, **parameters)``.

    The checker is ``checker(answer, **parameters)``, with the parameters (and defaults) of
    ``expected``; it never raises: an answer or a parameter that makes the computation fail
    gets a Feedback that says why, and no verdict shows the expected value. The checker does not
    carry ``expected``: the tests reach it through ``_expected`` (an answer key is no public call).

    Parameters
    ----------
    expected : callable
        ``expected(**parameters)``: the value the checker compares with (None where any answer
        in a range is right); its annotations say how each parameter is checked.

    Returns
    -------
    callable
        The decorator that turns the body into the checker.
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
            except ParameterError as error:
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
        _ANSWER_KEYS[checker] = expected
        return checker
    return decorate


# checker -> its expected(**parameters); private: the tests' route to the answers, documented nowhere a student reads.
_ANSWER_KEYS: dict[Callable[..., Feedback], Callable[..., object]] = {}


def _expected(checker: Callable[..., Feedback], **parameters: object) -> object:
    """The value ``checker`` compares with for these parameters (the tests' answer key, not for students)."""
    return _ANSWER_KEYS[checker](**parameters)


class ParameterError(ValueError):
    """An exercise's parameters (the notebook's, not the student's answer) that cannot be checked."""


def positive(**parameters: float) -> None:
    """ParameterError naming the first of ``parameters`` that is not positive (a K_v, K_a or dt of 0).

    Parameters
    ----------
    **parameters : float
        The exercise's parameters, by name.

    Raises
    ------
    ParameterError
        Naming the parameter and its value.
    """
    for name, value in parameters.items():
        if not value > 0:
            raise ParameterError(f"{name} must be positive, got {value!r}")


def nonzero(why: str, **parameters: float) -> None:
    """ParameterError naming the first of ``parameters`` that is 0, and ``why`` it cannot be.

    Parameters
    ----------
    why : str
        What a 0 would mean ("the module never turns").
    **parameters : float
        The exercise's parameters, by name.

    Raises
    ------
    ParameterError
        Naming the parameter.
    """
    for name, value in parameters.items():
        if value == 0:
            raise ParameterError(f"{name} must not be 0 ({why})")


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


MIN_DIGITS = 3  # significant digits: the expected value rounded to 3 or more of them is always right


def rounds_to(answer: float, expected: float, digits: int = MIN_DIGITS) -> bool:
    """Whether ``answer`` is ``expected`` rounded to ``digits`` or more significant digits.

    A float cannot show trailing zeros, so 1.2 is 1.2049 rounded to 3 digits (1.20). A tie (the
    digit after the last is a 5, within rounding of the float) counts either way.

    Parameters
    ----------
    answer : float
        The student's number.
    expected : float
        The right value.
    digits : int
        The fewest significant digits that count.

    Returns
    -------
    bool
        True for a correct rounding to ``digits`` or more significant digits.
    """
    if not answer or not math.isfinite(expected):
        return False
    if any(math.isclose(float(f"{expected:.{n}g}"), answer, rel_tol=1e-12) for n in range(digits, 18)):
        return True
    written = _significant_digits(answer)  # a tie: within half a unit of the answer's last digit
    exponent = int(f"{abs(answer):e}".split("e")[1])  # of the first digit (text: log10 rounds near powers of 10)
    return written >= digits and abs(answer - expected) <= 0.5 * 10.0 ** (exponent - written + 1) * (1 + 1e-9)


def _rounded_too_far(answer: float, expected: float, rel: float, abs_tol: float) -> bool:
    """True when ``answer`` is ``expected`` rounded to two significant digits, or within three times
    the tolerance (at most 0.3 %, however wide the tolerance of a noisy quantity): the right
    method, too few digits."""
    if not expected or math.copysign(1.0, answer) != math.copysign(1.0, expected):
        return False
    if math.isclose(answer, expected, rel_tol=3 * min(rel, 1e-3), abs_tol=3 * abs_tol):
        return True
    return rounds_to(answer, expected, 2)


def read_number(answer: object) -> tuple[float | None, Feedback | None]:
    """The answer as one finite real number, or the verdict on why it is not one.

    Parameters
    ----------
    answer : object
        The student's answer.

    Returns
    -------
    tuple
        (float, None), or (None, Feedback) for what is no finite real number.
    """
    if isinstance(answer, np.ndarray) and answer.shape == () and answer.dtype.kind in "iuf":
        answer = answer[()]  # a 0-d array (what some numpy and package functions return) holds one number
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


def as_written(value: float, digits: int) -> str:
    """The student's number as they wrote it (15.5, not 15.5000).

    Parameters
    ----------
    value : float
        The student's number.
    digits : int
        At most ``digits`` + 6 significant digits are shown.

    Returns
    -------
    str
        The number as text.
    """
    return f"{value:.{digits + 6}g}"


def number_feedback(answer: object, expected: float, why: str, hint: str, *, unit: str = "", rel: float = 1e-3,
                    abs_tol: float = 0.0, digits: int = 4, slips: Sequence[tuple[float, str]] = (),
                    wrong: Sequence[tuple[float, str]] = (), min_digits: int = MIN_DIGITS) -> Feedback:
    """The verdict on an answer that is one number.

    Parameters
    ----------
    answer : object
        The student's answer.
    expected : float
        The right value.
    why : str
        What follows a right answer.
    hint : str
        What follows a wrong one: about the method, never the value.
    unit : str
        The unit as shown after a number (" rad/s"), or "".
    rel : float
        Relative tolerance of a right answer.
    abs_tol : float
        Absolute tolerance of a right answer.
    digits : int
        The student's number is shown with at most ``digits`` + 6 significant digits.
    slips : sequence of (float, str)
        Unit slips: (factor from the asked unit to the slipped one, the slipped unit's name).
    wrong : sequence of (float, str)
        Known wrong methods: (the value they give, the hint for it).
    min_digits : int
        The fewest significant digits of a right rounding, where the quantity itself is no more precise
        than that (a ratio of whole numbers of samples); a rounding that a wrong method rounds to as
        well stays "Close".

    Returns
    -------
    Feedback
        The verdict.
    """
    value, refused = read_number(answer)
    if refused:
        return refused
    if math.isclose(value, expected, rel_tol=rel, abs_tol=abs_tol) or rounds_to(value, expected):
        return Feedback(True, f"Correct. {why}")  # never the value: a stored verdict is on every slide
    if (min_digits < MIN_DIGITS and rounds_to(value, expected, min_digits)
            and not any(rounds_to(value, wrong_value, min_digits) for wrong_value, _ in wrong)):
        return Feedback(True, f"Correct. {why}")
    shown = as_written(value, digits)
    if _rounded_too_far(value, expected, rel, abs_tol):
        return Feedback(False, f"Close: {shown}{unit} is the right idea, rounded too far. Give at "
                               f"least {MIN_DIGITS} significant digits (or pass the computed value).")
    for factor, slipped in slips:
        if math.isclose(value, expected * factor, rel_tol=3 * rel, abs_tol=abs_tol * abs(factor)):
            return Feedback(False, f"Not yet: that looks like the answer in {slipped}; the question asks "
                                   f"for{unit or ' the unit it names'}. Convert it.")
    matched = [(abs(value - wrong_value), index, wrong_hint) for index, (wrong_value, wrong_hint) in enumerate(wrong)
               if math.isclose(value, wrong_value, rel_tol=3 * rel, abs_tol=abs_tol)
               or (min_digits < MIN_DIGITS and rounds_to(value, wrong_value, min_digits))]
    if matched:  # the nearest: 99.7 is target - ks (a unit slip), not the target 100 within 0.3 %
        return Feedback(False, f"Not yet: you gave {shown}{unit}. {min(matched)[2]}")
    if expected and math.isclose(value, -expected, rel_tol=3 * rel, abs_tol=abs_tol):
        return Feedback(False, f"Not yet: check the sign. Hint: {hint}")
    return Feedback(False, f"Not yet: you gave {shown}{unit}. Hint: {hint}")


def array_feedback(answer: object, expected: np.ndarray, why: str, hint: str, *, rtol: float = 1e-3,
                   atol: float = 1e-9, names: Sequence[str] | None = None,
                   wrong: Sequence[tuple[np.ndarray, str]] = (), zero: str | None = None) -> Feedback:
    """The verdict on an answer that is a list (or nested list) of numbers, in ``number_feedback``'s voice.

    Parameters
    ----------
    answer : object
        The student's answer.
    expected : numpy.ndarray
        The right values.
    why : str
        What follows a right answer.
    hint : str
        What follows a wrong one: about the method, never the values.
    rtol : float
        Relative tolerance of each right number.
    atol : float
        Absolute tolerance of each right number.
    names : sequence of str, optional
        The entries' names, for a 1-D answer ("V_top").
    wrong : sequence of (array_like, str)
        Known wrong methods: (the values they give, the hint for it).
    zero : str, optional
        What an answer of only zeros means (``ZERO_VOLTS`` for two motors' voltages), where it is wrong.

    Returns
    -------
    Feedback
        The verdict.
    """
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
    right = np.isclose(given, expected, rtol=rtol, atol=atol)
    right |= np.reshape([rounds_to(g, e) for g, e in zip(given.ravel().tolist(), expected.ravel().tolist())],
                        right.shape).astype(bool)
    if right.all():
        return Feedback(True, f"Correct. {why}")
    for wrong_value, wrong_hint in wrong:
        if np.allclose(given, wrong_value, rtol=3 * rtol, atol=atol):
            return Feedback(False, f"Not yet: {wrong_hint}")
    if not given.any():  # nothing computed yet, or a command of nothing: not "the first number is off"
        return Feedback(False, f"Not yet: {zero or 'every number you gave is 0.'} Hint: {hint}")
    if np.allclose(given, expected, rtol=0.01, atol=10 * atol):
        return Feedback(False, f"Close: every number is nearly right, but rounded too far. Give at least {MIN_DIGITS} "
                               "significant digits (or pass the computed values).")
    if np.allclose(given, -expected, rtol=rtol, atol=atol):
        return Feedback(False, f"Not yet: every sign is the wrong way round. Hint: {hint}")
    off = ~right
    count = int(off.sum())
    if count == off.size and count > 1:
        return Feedback(False, f"Not yet: {'both' if count == 2 else f'all {count}'} numbers are off. Hint: {hint}")
    worst = tuple(int(i) for i in np.argwhere(off)[0])
    others = "" if count == 1 else f" ({count} numbers are off in all)"
    return Feedback(False, f"Not yet: {_where(worst, expected.shape, names)} is off{others}. Hint: {hint}")

