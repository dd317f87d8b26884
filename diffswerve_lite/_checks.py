"""Input checks shared by every public function.

Each check raises ValueError (TypeError for a wrong type) whose message names the
parameter as the caller's signature spells it and says what was expected.
"""

from __future__ import annotations

import argparse
import math
import numbers
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import control


def real_scalar(value, name: str) -> float:
    """Return ``value`` as a float, or raise TypeError if it is not a real number.

    Bools are refused (True is not a number of volts); an integer too large for a float
    (such as 10**400) is a ValueError, not Python's OverflowError.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{name} must be finite, got an integer too large for a float") from None


def finite_scalar(value, name: str) -> float:
    value = real_scalar(value, name)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def positive_scalar(value, name: str) -> float:
    value = finite_scalar(value, name)
    if value <= 0.0:
        raise ValueError(f"{name} must be positive, got {value}")
    return value


def count(value, name: str, minimum: int, expected: str, maximum: int | None = None) -> int:
    """An integer from ``minimum`` to ``maximum`` (bools refused); the message says ``expected``."""
    if (isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < minimum
            or (maximum is not None and value > maximum)):
        shown = f"{value!r}" if not isinstance(value, int) or abs(value) < 10**30 else "a huge integer"
        raise ValueError(f"{name} must be {expected}, got {shown}")
    return int(value)


def _holds_bool(value) -> bool:
    # np.asarray turns [True, 2.0] into [1.0, 2.0]: look for bools in (nested) lists first.
    for item in value:
        if isinstance(item, (bool, np.bool_)):
            return True
        if isinstance(item, (list, tuple)) and _holds_bool(item):
            return True
        if isinstance(item, np.ndarray) and item.dtype.kind == "b":
            return True
    return False


def _holds_masked(value) -> bool:
    """True for a masked array, or a (nested) list or tuple holding one: np.array would drop the
    mask and use the hidden entries."""
    if isinstance(value, np.ma.MaskedArray):
        return True
    return isinstance(value, (list, tuple)) and any(_holds_masked(item) for item in value)


def refuse_masked(value, name: str) -> None:
    if _holds_masked(value):
        raise TypeError(f"{name} must be a plain array, got a masked array: its hidden entries would be used "
                        f"(pass the entries you mean, e.g. array.compressed(), or fill them, array.filled(...))")


def float_array(value, name: str) -> np.ndarray:
    """``value`` as a new float array (never the caller's own).

    TypeError for what is not real numbers: strings (also numeric ones such as "1"), bools,
    complex numbers, None; ValueError for an integer too large for a float.
    """
    if isinstance(value, np.ndarray) and value.size * 8.0 > MAX_BYTES:  # before the copy (a broadcast view is free)
        raise ValueError(f"{name} must fit in memory: it holds {value.size:.4g} numbers, "
                         f"{value.size * 8 / 1024**3:.3g} GiB as floats, more than the bound of "
                         f"{MAX_BYTES / 1024**3:g} GiB "
                         f"(diffswerve_lite._checks.MAX_BYTES): pass a smaller array")
    if type(value) is np.ndarray and value.dtype.kind in "fiu":  # the loop's case: fast
        return np.array(value, dtype=float)
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be an array of numbers, got {type(value).__name__}")
    refuse_masked(value, name)
    if isinstance(value, (list, tuple)) and _holds_bool(value):
        raise TypeError(f"{name} must be an array of real numbers, got bools in {value!r}")
    try:
        array = np.array(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers (a ragged list?), got {value!r}") from None
    kind = array.dtype.kind
    if kind == "O":  # Python objects: huge integers, Fractions, or something that is no number
        for item in array.flat:
            if isinstance(item, (bool, np.bool_)) or not isinstance(item, numbers.Real):
                raise TypeError(f"{name} must be an array of real numbers, got a {type(item).__name__}")
        try:
            return array.astype(float)
        except OverflowError:
            raise ValueError(f"{name} must hold only finite numbers, got an integer too large "
                             f"for a float") from None
    if kind not in "fiu":
        what = {"b": "bools", "c": "complex numbers", "U": "strings", "S": "bytes"}.get(kind, f"dtype {array.dtype}")
        raise TypeError(f"{name} must be an array of real numbers, got {what}")
    return array if array.dtype == np.float64 else array.astype(float)


# The largest magnitude a state, reference, measurement or input may have. Far beyond any
# physical value, it keeps every product the loop forms (K x, A_d x, P) inside the float range.
MAX_MAGNITUDE = 1e150


_FLOAT_MAX = float(np.finfo(float).max)


def _within(array: np.ndarray, bound: float, square_bound: float) -> bool:
    """True when every |entry| <= bound (False for NaN), without overflow warnings.

    ``square_bound`` <= bound^2 (and finite): a sum of squares up to it proves the bound at once.

    Small vectors (the loop's 2- and 3-entry values) are compared as Python floats, which is
    faster than any numpy reduction on them; larger arrays use one sum of squares and the
    element-wise test only when that sum is not conclusive. Keeps loops fast.
    """
    if array.ndim == 1 and array.size <= 16:
        total = 0.0
        for v in array.tolist():  # Python floats: inf on overflow, no warning; NaN propagates
            total += v * v
        if total <= square_bound:  # then every |entry| <= bound (False for NaN)
            return True
        return all(-bound <= v <= bound for v in array.tolist())
    with np.errstate(over="ignore", invalid="ignore"):
        square_sum = np.vdot(array, array)
    if square_sum <= square_bound:
        return True
    return bool((np.abs(array) <= bound).all())


def all_finite(array: np.ndarray) -> bool:
    return _within(array, _FLOAT_MAX, 1e308)


def _moderate(array: np.ndarray, name: str) -> None:
    """Refuse NaN, inf, and entries above MAX_MAGNITUDE."""
    if _within(array, MAX_MAGNITUDE, MAX_MAGNITUDE**2):
        return
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must hold only finite numbers (no NaN or inf)")
    raise ValueError(f"{name} must hold numbers of magnitude at most {MAX_MAGNITUDE:.0e}")


def vector(value, name: str, length: int, *, allow_inf: bool = False) -> np.ndarray:
    """A 1-D float vector of ``length`` entries, finite (unless ``allow_inf``) and at most
    MAX_MAGNITUDE in magnitude (when finite is asked for)."""
    array = float_array(value, name)
    if array.shape != (length,):
        raise ValueError(f"{name} must have {length} entries, got shape {array.shape}")
    if allow_inf:
        if np.isnan(array).any():
            raise ValueError(f"{name} must hold only numbers (inf allowed, NaN not), got {array}")
    else:
        _moderate(array, name)
    return array


def batch(value, name: str, length: int, columns: int | None = None) -> np.ndarray:
    """One finite vector (length,), or a stack of trials as columns (length, trials), every
    entry at most MAX_MAGNITUDE in magnitude.

    ``columns`` is the width of the estimate the value acts on: None accepts any number of
    columns (at least 1); 0 (a one-trial estimate of shape (length,)) accepts only a vector,
    so that (length, 1) never broadcasts a (3,) estimate into (3, 3); T accepts a vector
    (shared by every trial) or exactly T columns.
    """
    array = float_array(value, name)
    ok = array.shape == (length,) or (array.ndim == 2 and array.shape[0] == length and array.shape[1] >= 1
                                       and (columns is None or array.shape[1] == columns))
    if not ok:
        expected = (f"({length},)" if columns == 0 else
                    f"({length},) or ({length}, {'trials' if columns is None else columns})")
        raise ValueError(f"{name} must have shape {expected}, got shape {array.shape}")
    _moderate(array, name)
    return array


def moderate_array(value, name: str) -> np.ndarray:
    """Any float array whose entries are finite and at most MAX_MAGNITUDE in magnitude."""
    array = float_array(value, name)
    _moderate(array.ravel(), name)
    return array


def columns_of(estimate: np.ndarray) -> int:
    """The ``columns`` argument of ``batch`` for values acting on ``estimate``."""
    return estimate.shape[1] if estimate.ndim == 2 else 0


def sequence(value, name: str) -> tuple:
    """A list, tuple or 1-D array as a tuple of its items; TypeError naming ``name`` for a single
    value (a number, a string, None) where several are expected."""
    refuse_masked(value, name)
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__") or (
            isinstance(value, np.ndarray) and value.ndim != 1):
        if isinstance(value, np.ndarray):
            raise TypeError(f"{name} must be a sequence (a tuple, a list or a 1-D array), got an array of "
                            f"shape {value.shape}")
        raise TypeError(f"{name} must be a sequence (a tuple or a list), got a {type(value).__name__}: "
                        f"write ({value!r},) for one value")
    return tuple(value)


def positive_vector(value, name: str, length: int) -> np.ndarray:
    array = vector(value, name, length)
    if (array <= 0.0).any():
        raise ValueError(f"{name} must hold only positive numbers, got {array}")
    return array


# Squares of standard deviations and Bryson weights 1/max^2 must be normal floats: beyond these
# bounds they overflow to inf or underflow to 0 (or lose precision as subnormals).
_SMALLEST_SQUARED = math.sqrt(np.finfo(float).tiny)  # about 1.5e-154
_LARGEST_SQUARED = math.sqrt(np.finfo(float).max)  # about 1.3e154


def squarable(array: np.ndarray, name: str, what: str) -> np.ndarray:
    """Refuse positive entries whose square (``what`` says which quantity) over- or underflows."""
    finite = np.abs(array[np.isfinite(array)])
    if ((finite < _SMALLEST_SQUARED) | (finite > _LARGEST_SQUARED)).any():
        raise ValueError(f"{name} must hold numbers from 1.5e-154 to 1.3e154, got {array}: "
                         f"beyond them {what} overflows to inf or underflows to 0")
    return array


# The bound on one call's cost. Calls that solve big problems (linear programs, eigenvalues of the
# delayed loop, long hand-written loops) estimate their time and memory from the problem's size, before
# anything is allocated, and refuse to start beyond these; each estimate's constant was measured on a
# 2-core laptop-class machine (README, Conventions: "Limits").
MAX_SECONDS = 10.0
MAX_BYTES = 1024**3


def affordable(seconds: float, nbytes: float, cause: str, advice: str) -> None:
    """Refuse a call estimated to take more than MAX_SECONDS or MAX_BYTES (0: not estimated);
    ``cause`` names the parameters that make it big, ``advice`` says what to change."""
    if seconds <= MAX_SECONDS and nbytes <= MAX_BYTES:
        return

    def about(value, unit):
        return f"about {value:.3g} {unit}" if value < 1e300 else f"more than 1e300 {unit}"
    cost = about(seconds, "s") + (f" and {about(nbytes / 1024**2, 'MiB')}" if nbytes else "")
    bound = f"{MAX_SECONDS:g} s" + (f" and {MAX_BYTES / 1024**3:g} GiB" if nbytes else "")
    raise ValueError(f"{cause} would take {cost} (estimated from its size), more than the bound of {bound} "
                     f"(diffswerve_lite._checks.MAX_SECONDS, MAX_BYTES): {advice}")


def finite_result(array, what: str, cause: str) -> np.ndarray:
    """Refuse a computed result that is not finite, naming the inputs that caused it."""
    if not np.isfinite(array).all():
        raise ValueError(f"{what} is not finite: {cause}")
    return array


def state_space(plant, name: str = "plant") -> control.StateSpace:
    """A control.StateSpace (continuous or discrete) with finite real matrices."""
    import control  # here, not at the top: the classroom CLI imports this module and needs no control

    if not isinstance(plant, control.StateSpace):
        raise TypeError(f"{name} must be a control.StateSpace, got {type(plant).__name__}")
    for matrix in ("A", "B", "C", "D"):
        values = np.asarray(getattr(plant, matrix))
        if values.dtype.kind == "c":
            raise TypeError(f"{name}.{matrix} must be real, got complex numbers")
        if not np.isfinite(values).all():
            raise ValueError(f"{name}.{matrix} must hold only finite numbers")
    return plant


def square_matrix(value, name: str, size: int | None = None) -> np.ndarray:
    """A finite real square matrix (``size`` x ``size`` when given)."""
    array = float_array(value, name)
    if array.ndim != 2 or array.shape[0] != array.shape[1] or array.shape[0] == 0 or (
            size is not None and array.shape[0] != size):
        expected = f"({size}, {size})" if size is not None else "square (n, n), n >= 1"
        raise ValueError(f"{name} must have shape {expected}, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must hold only finite numbers")
    return array


def continuous_plant(plant, name: str = "plant") -> control.StateSpace:
    """A continuous-time control.StateSpace with finite real matrices."""
    import control  # as in state_space

    if not isinstance(plant, control.StateSpace):
        raise TypeError(f"{name} must be a control.StateSpace, got {type(plant).__name__}")
    if not control.isctime(plant, strict=True):
        raise ValueError(f"{name} must be continuous-time (dt=0), got dt={plant.dt}")
    return state_space(plant, name)


def column_like(v: np.ndarray, like: np.ndarray) -> np.ndarray:
    """A vector shared by all trials, shaped to broadcast against ``like`` (3,) or (3, trials)."""
    return v[:, None] if v.ndim == 1 and like.ndim == 2 else v


def read_only(value) -> np.ndarray:
    """A read-only float copy of ``value``: a gain or model array nobody can change in place."""
    array = np.array(value, dtype=float)
    array.flags.writeable = False
    return array


class Fixed:
    """Attributes named in ``_FIXED`` are set once, at construction, as WPILib's objects fix them.

    Their arrays are stored as read-only copies (``K /= 2`` raises instead of changing the
    controller); assigning one again raises AttributeError naming it.
    """

    _FIXED: frozenset = frozenset()

    def __setattr__(self, name: str, value) -> None:
        if name in self._FIXED:
            if name in self.__dict__:
                kind = type(self).__name__
                raise AttributeError(f"{kind}.{name} is fixed when the {kind} is built (as in WPILib): build a new "
                                     f"{kind} with the values you want")
            if isinstance(value, np.ndarray):
                value = read_only(value)
        object.__setattr__(self, name, value)


class OneLineParser(argparse.ArgumentParser):
    """argparse with its usage errors on one line (no usage block), as every command's other mistakes are:
    the classroom, sysid and robot_project command lines share it."""

    def error(self, message: str):
        """Exit with status 2 and the message on one line.

        Parameters
        ----------
        message : str
            argparse's message.
        """
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")
