"""Input checks shared by every public function.

Each check raises ValueError (TypeError for a wrong type) whose message names the
parameter as the caller's signature spells it and says what was expected.
"""

from __future__ import annotations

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


def float_array(value, name: str) -> np.ndarray:
    """Return ``value`` as a float array, or raise TypeError if it is not numeric."""
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be an array of numbers, got {type(value).__name__}")
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers, got {value!r}") from None
    return array


def vector(value, name: str, length: int, *, allow_inf: bool = False) -> np.ndarray:
    """A 1-D float vector of ``length`` entries, finite unless ``allow_inf``."""
    array = float_array(value, name)
    if array.shape != (length,):
        raise ValueError(f"{name} must have {length} entries, got shape {array.shape}")
    bad = np.isnan(array) if allow_inf else ~np.isfinite(array)
    if bad.any():
        raise ValueError(f"{name} must hold only finite numbers, got {array}")
    return array


def batch(value, name: str, length: int, batch_shape: tuple | None = None) -> np.ndarray:
    """A finite vector of ``length`` entries, or a (trials, length) stack of them.

    ``batch_shape`` (the leading shape of the estimate it goes with) fixes the
    shape exactly; None accepts either form.
    """
    array = float_array(value, name)
    ok = array.ndim in (1, 2) and array.shape[-1] == length
    if batch_shape is not None:
        ok = ok and array.shape[:-1] in (batch_shape, ())
    if not ok:
        if batch_shape is None:
            expected = f"({length},) or (trials, {length})"
        elif batch_shape == ():
            expected = f"({length},)"
        else:
            expected = f"({length},) or {batch_shape + (length,)}"
        raise ValueError(f"{name} must have shape {expected}, got shape {array.shape}")
    if not np.isfinite(array).all():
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
