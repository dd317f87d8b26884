"""Deterministic text for the notebooks: fixed precision, never "-0", no numpy reprs.

nbval compares printed text, so every number goes through ``fmt``.
"""

from __future__ import annotations

import numbers
from decimal import Decimal
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

MAX_DIGITS = 30  # fmt's limit on digits


def _real(v, digits: int, sci: bool) -> str:
    try:
        v = float(v)
    except OverflowError:
        raise ValueError("value must be finite, got an integer too large for a float") from None
    # + 0.0 turns -0.0 into 0.0. In scientific notation the exponent keeps every magnitude (no
    # rounding to decimals, which would turn 1e-305 into 0); format() rounds the mantissa.
    v = (v if sci else round(v, digits)) + 0.0
    if sci:
        text = f"{v:.{digits}e}"
        return text.replace("-0.", "0.", 1) if float(text) == 0.0 else text
    text = f"{v:.{digits}f}"
    return text[1:] if float(text) == 0.0 and text.startswith("-") else text


def fmt(value: Any, digits: int = 4, sci: bool = False) -> str:
    """A number, complex number or array as text with ``digits`` decimals.

    Fixed precision, never "-0", no numpy repr: the same text on every machine, so nbval can
    compare it. A complex number whose imaginary part is rounding (1e-12 of its real part) prints
    as its real part.

    Parameters
    ----------
    value : number, complex, Decimal or array_like
        What to print: a real or complex number, a ``Decimal``, or an array of numbers.
    digits : int
        Decimals, 0 to ``MAX_DIGITS``; with ``sci``, the mantissa's digits.
    sci : bool
        Scientific notation (every magnitude kept: 1e-305 does not round to 0).

    Returns
    -------
    str
        The number, or the array in numpy's list style with every entry formatted so.

    Raises
    ------
    ValueError
        If digits is not an integer from 0 to ``MAX_DIGITS``, or an integer is too large for a float.
    TypeError
        If sci is not a bool, or value is no number (None, strings, bools, a masked or ragged array).
    """
    if isinstance(digits, (bool, np.bool_)) or not isinstance(digits, (int, np.integer)) or not (
            0 <= digits <= MAX_DIGITS):
        raise ValueError(f"digits must be an integer from 0 to {MAX_DIGITS}, got {digits!r}")
    if not isinstance(sci, (bool, np.bool_)):
        raise TypeError(f"sci must be True or False, got {sci!r}")
    if isinstance(value, (bool, np.bool_)):
        raise TypeError("value must be a number or an array of numbers, got bool")
    if isinstance(value, Decimal):  # a number, but no numbers.Real: as the float nearest it
        if value.is_snan():
            raise TypeError("value must be a number, got a signalling NaN Decimal")
        return _real(float(value), digits, sci)
    if isinstance(value, np.ma.MaskedArray):
        raise TypeError("value must be a plain array, got a masked array: its hidden entries would be printed "
                        "(print array.filled(...) or array.compressed())")
    if isinstance(value, numbers.Complex) and not isinstance(value, numbers.Real):
        z = complex(value)
        if abs(z.imag) <= 1e-12 * max(1.0, abs(z.real)):
            return _real(z.real, digits, sci)
        sign = "-" if z.imag < 0 else "+"
        return f"{_real(z.real, digits, sci)}{sign}{_real(abs(z.imag), digits, sci)}j"
    if isinstance(value, numbers.Real):
        return _real(value, digits, sci)
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"value must be a number or an array of numbers, got {type(value).__name__}")
    try:
        array = np.asarray(value)
    except ValueError:
        raise TypeError("value must be a number or an array of numbers (a ragged list?)") from None
    if array.dtype.kind not in "fiucO":
        raise TypeError(f"value must be a number or an array of numbers, got dtype {array.dtype}")
    if array.ndim == 0:
        item = array.item()
        if not isinstance(item, (numbers.Complex, Decimal)) or isinstance(item, bool):
            raise TypeError(f"value must be a number or an array of numbers, got {type(item).__name__}")
        return fmt(item, digits, sci)
    if array.size == 0:
        return "[]"
    return np.array2string(array, separator=", ", max_line_width=100,
                           formatter={"all": lambda v: fmt(v, digits, sci)})


def matrix_text(matrix: ArrayLike, indent: int = 4) -> str:
    """A matrix as indented rows with 4 significant digits, for the objects' reprs.

    Parameters
    ----------
    matrix : array_like
        The matrix (or vector) of real numbers.
    indent : int
        Spaces before each row.

    Returns
    -------
    str
        The rows, one a line; what prints as 0 at 4 decimals prints as 0 (no "-0.").
    """
    matrix = np.asarray(matrix, float)
    matrix = np.where(np.abs(matrix) < 5e-5, 0.0, matrix) + 0.0  # what prints as 0 at 4 decimals: no "-0."
    text = np.array2string(matrix, precision=4, suppress_small=True, max_line_width=100)
    return "\n".join(" " * indent + line for line in text.splitlines())


def print_versions() -> None:
    """The project's version and the versions of the libraries doing the math."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    from . import __version__

    parts = [f"diffswerve_lite {__version__}", f"Python {platform.python_version()}"]
    for name in ("numpy", "scipy", "control", "matplotlib"):
        try:
            parts.append(f"{name} {version(name)}")
        except PackageNotFoundError:  # pragma: no cover - every one is a dependency
            parts.append(f"{name} (not installed)")
    print(", ".join(parts))


# The turn-summary table row moved beside TurnSummary (diffswerve_lite.simulation: this module formats
# numbers and knows no simulation type). Its old names here still work for the notebooks that use them.
_MOVED_TO_SIMULATION = ("TURN_SUMMARY_HEADER", "turn_summary_row")


def __getattr__(name: str) -> Any:
    """``printing.TURN_SUMMARY_HEADER`` and ``printing.turn_summary_row``: those of ``diffswerve_lite.simulation``.

    Imported when first asked for (PEP 562), as simulation imports this module."""
    if name in _MOVED_TO_SIMULATION:
        from . import simulation
        return getattr(simulation, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
