"""Deterministic text for the notebooks: fixed precision, never "-0", no numpy reprs.

nbval compares printed text, so every number goes through ``fmt``.
"""

from __future__ import annotations

import numbers

import numpy as np


def _real(v: float, digits: int, sci: bool) -> str:
    v = round(float(v), digits if not sci else 300) + 0.0  # + 0.0 turns -0.0 into 0.0
    if sci:
        text = f"{v:.{digits}e}"
        return text.replace("-0.", "0.", 1) if float(text) == 0.0 else text
    text = f"{v:.{digits}f}"
    return text[1:] if float(text) == 0.0 and text.startswith("-") else text


def fmt(value, digits: int = 4, sci: bool = False) -> str:
    """A number, complex number or array as text with ``digits`` decimals (``sci``: mantissa
    digits in scientific notation)."""
    if isinstance(value, numbers.Complex) and not isinstance(value, numbers.Real):
        z = complex(value)
        if abs(z.imag) <= 1e-12 * max(1.0, abs(z.real)):
            return _real(z.real, digits, sci)
        sign = "-" if z.imag < 0 else "+"
        return f"{_real(z.real, digits, sci)}{sign}{_real(abs(z.imag), digits, sci)}j"
    if isinstance(value, numbers.Real):
        return _real(value, digits, sci)
    array = np.asarray(value)
    if array.ndim == 0:
        return fmt(array.item(), digits, sci)
    return np.array2string(array, separator=", ", max_line_width=100,
                           formatter={"all": lambda v: fmt(v, digits, sci)})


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
