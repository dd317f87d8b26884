"""Input checks shared by every public function.

Each check raises ValueError (TypeError for a wrong type) whose message names the
parameter as the caller's signature spells it and says what was expected.
"""

from __future__ import annotations

import math
import numbers

import control
import numpy as np


def real_scalar(value, name: str) -> float:
    """Return ``value`` as a float, or raise TypeError if it is not a real number."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    return float(value)


def finite_scalar(value, name: str) -> float:
    value = real_scalar(value, name)
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def positive_scalar(value, name: str) -> float:
    value = finite_scalar(value, name)
    if value <= 0.0:
        raise ValueError(f"{name} must be positive, got {value}")
    return value


def count(value, name: str, minimum: int, expected: str) -> int:
    """An integer of at least ``minimum`` (bools refused); the message says ``expected``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be {expected}, got {value!r}")
    return int(value)


def float_array(value, name: str) -> np.ndarray:
    """``value`` as a new float array (never the caller's own), or TypeError if not numeric."""
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be an array of numbers, got {type(value).__name__}")
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers, got {value!r}") from None
    return array


def all_finite(array: np.ndarray) -> bool:
    # A finite sum of squares means every entry is finite (NaN and inf propagate); only when
    # it is not (or overflowed) is the slower element-wise test needed. Keeps loops fast.
    square_sum = array.dot(array) if array.ndim == 1 else np.vdot(array, array)
    return math.isfinite(square_sum) or bool(np.isfinite(array).all())


def vector(value, name: str, length: int, *, allow_inf: bool = False) -> np.ndarray:
    """A 1-D float vector of ``length`` entries, finite unless ``allow_inf``."""
    array = float_array(value, name)
    if array.shape != (length,):
        raise ValueError(f"{name} must have {length} entries, got shape {array.shape}")
    if np.isnan(array).any() if allow_inf else not all_finite(array):
        raise ValueError(f"{name} must hold only finite numbers, got {array}")
    return array


def batch(value, name: str, length: int, trials: int | None = None) -> np.ndarray:
    """One finite vector (length,), or a stack of trials as columns (length, trials).

    ``trials`` (the estimate's number of columns) fixes the stack's width; None accepts
    any width. A 1-D vector is always accepted: it applies to every trial.
    """
    array = float_array(value, name)
    ok = array.shape == (length,) or (array.ndim == 2 and array.shape[0] == length
                                       and (trials is None or array.shape[1] == trials))
    if not ok:
        width = "trials" if trials is None else str(trials)
        raise ValueError(f"{name} must have shape ({length},) or ({length}, {width}), "
                         f"got shape {array.shape}")
    if not all_finite(array):
        raise ValueError(f"{name} must hold only finite numbers (no NaN or inf)")
    return array


def positive_vector(value, name: str, length: int) -> np.ndarray:
    array = vector(value, name, length)
    if (array <= 0.0).any():
        raise ValueError(f"{name} must hold only positive numbers, got {array}")
    return array


def continuous_plant(plant, name: str = "plant") -> control.StateSpace:
    """A continuous-time control.StateSpace with finite matrices."""
    if not isinstance(plant, control.StateSpace):
        raise TypeError(f"{name} must be a control.StateSpace, got {type(plant).__name__}")
    if not control.isctime(plant, strict=True):
        raise ValueError(f"{name} must be continuous-time (dt=0), got dt={plant.dt}")
    for matrix in ("A", "B", "C", "D"):
        if not np.isfinite(getattr(plant, matrix)).all():
            raise ValueError(f"{name}.{matrix} must hold only finite numbers")
    return plant


def column_like(v: np.ndarray, like: np.ndarray) -> np.ndarray:
    """A vector shared by all trials, shaped to broadcast against ``like`` (3,) or (3, trials)."""
    return v[:, None] if v.ndim == 1 and like.ndim == 2 else v
