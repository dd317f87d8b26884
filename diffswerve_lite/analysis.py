"""Controllability, observability and stability (paper section 3, eqs. 25-28)."""

from __future__ import annotations

from enum import Enum

import control
import numpy as np
from numpy.typing import ArrayLike

from . import _checks


class Stability(str, Enum):
    """The three answers of ``stability``; ``str()`` gives the words, e.g. "marginally stable"."""

    ASYMPTOTICALLY_STABLE = "asymptotically stable"
    MARGINALLY_STABLE = "marginally stable"
    UNSTABLE = "unstable"

    def __str__(self) -> str:
        return self.value


def _matrices(plant, name="plant"):
    plant = _checks.state_space(plant, name)
    return np.asarray(plant.A, float), np.asarray(plant.B, float), np.asarray(plant.C, float)


def _pair(A, B, discrete, names=("A", "B")):
    A = _checks.square_matrix(A, names[0])
    B = _checks.float_array(B, names[1])
    if B.ndim != 2 or B.shape[0] != A.shape[0] or B.shape[1] == 0:
        raise ValueError(f"{names[1]} must have shape ({A.shape[0]}, m) with m >= 1 to match "
                         f"{names[0]}, got shape {B.shape}")
    if not np.isfinite(B).all():
        raise ValueError(f"{names[1]} must hold only finite numbers")
    if not isinstance(discrete, (bool, np.bool_)):
        raise TypeError(f"discrete must be True or False, got {discrete!r}")
    return A, B


def controllability_matrix(plant: control.StateSpace) -> np.ndarray:
    """R = [B, AB, ..., A^(n-1) B] (eq. 25), from python-control's ctrb.

    Parameters
    ----------
    plant : control.StateSpace
        The plant (continuous or sampled).

    Returns
    -------
    numpy.ndarray
        R, shape (n, n m).
    """
    A, B, _ = _matrices(plant)
    return control.ctrb(A, B)


def observability_matrix(plant: control.StateSpace) -> np.ndarray:
    """O = [C; CA; ...; CA^(n-1)] (eq. 27), from python-control's obsv.

    Parameters
    ----------
    plant : control.StateSpace
        The plant (continuous or sampled).

    Returns
    -------
    numpy.ndarray
        O, shape (n p, n).
    """
    A, _, C = _matrices(plant)
    return control.obsv(A, C)


def controllability_rank(plant: control.StateSpace) -> int:
    """rank(R); the plant is controllable when it equals the number of states (eq. 26).

    Parameters
    ----------
    plant : control.StateSpace
        The plant (continuous or sampled).

    Returns
    -------
    int
        The rank of the controllability matrix.
    """
    return int(np.linalg.matrix_rank(controllability_matrix(plant)))


def observability_rank(plant: control.StateSpace) -> int:
    """rank(O); the plant is observable when it equals the number of states (eq. 28).

    Parameters
    ----------
    plant : control.StateSpace
        The plant (continuous or sampled).

    Returns
    -------
    int
        The rank of the observability matrix.
    """
    return int(np.linalg.matrix_rank(observability_matrix(plant)))


def eigenvalues(plant: control.StateSpace) -> np.ndarray:
    """Eigenvalues of A (the poles), sorted by real part, largest first.

    Parameters
    ----------
    plant : control.StateSpace
        The plant (continuous or sampled).

    Returns
    -------
    numpy.ndarray
        The n eigenvalues (complex), 1/s for a continuous plant.
    """
    A, _, _ = _matrices(plant)
    eig = np.linalg.eigvals(A)
    return eig[np.argsort(-eig.real, kind="stable")]


def stability(plant: control.StateSpace, *, tol: float = 1e-9) -> Stability:
    """Classify a plant's stability; discrete plants (dt > 0) use the unit circle.

    Continuous: asymptotically stable when every Re(lambda) < 0. Discrete: every |z| < 1.
    Marginally stable when the eigenvalues on the boundary are semisimple (as many
    independent eigenvectors as repeats, so no t*e^(lambda t) growth) and the rest are
    inside. Anything else is unstable.

    Parameters
    ----------
    plant : control.StateSpace
        The plant (continuous, or discrete when its dt > 0).
    tol : float
        The margin on Re(s) = 0 or |z| = 1 within which an eigenvalue is on the boundary.

    Returns
    -------
    Stability
        ASYMPTOTICALLY_STABLE, MARGINALLY_STABLE or UNSTABLE.

    Raises
    ------
    ValueError
        If tol is not positive or not below 0.5.
    """
    A, _, _ = _matrices(plant)
    tol = _checks.positive_scalar(tol, "tol")
    if tol >= 0.5:
        raise ValueError(f"tol must be below 0.5 (a margin on |z| = 1 or Re(s) = 0), got {tol}")
    discrete = control.isdtime(plant, strict=True)
    eig = np.linalg.eigvals(A)
    margin = np.abs(eig) - 1.0 if discrete else eig.real  # < 0 inside the stable region
    if (margin < -tol).all():
        return Stability.ASYMPTOTICALLY_STABLE
    if (margin > tol).any():
        return Stability.UNSTABLE
    n = A.shape[0]
    for lam in eig[np.abs(margin) <= tol]:
        repeats = int(np.sum(np.abs(eig - lam) <= 1e-6 * max(1.0, abs(lam))))
        independent = n - np.linalg.matrix_rank(A - lam * np.eye(n), tol=1e-8 * max(1.0, np.abs(A).max()))
        if independent < repeats:
            return Stability.UNSTABLE
    return Stability.MARGINALLY_STABLE


def is_stabilizable(A: ArrayLike, B: ArrayLike, *, discrete: bool = True) -> bool:
    """True when every mode of A outside the stable region is controllable through B.

    The PBH test: rank [lambda I - A, B] = n for each such eigenvalue lambda. python-control
    has no stabilizability test, so it is written out; WPILib's IsStabilizable is the same.

    Parameters
    ----------
    A : array_like
        The system matrix, shape (n, n).
    B : array_like
        The input matrix, shape (n, m).
    discrete : bool
        True: A is sampled (the stable region is |z| < 1); False: continuous (Re(s) < 0).

    Returns
    -------
    bool
        True when (A, B) is stabilizable.

    Raises
    ------
    ValueError
        If the shapes do not match or B holds a non-finite number.
    TypeError
        If discrete is not True or False.
    """
    A, B = _pair(A, B, discrete)
    n = A.shape[0]
    for lam in np.linalg.eigvals(A):
        outside = abs(lam) >= 1.0 - 1e-12 if discrete else lam.real >= -1e-12
        if outside and np.linalg.matrix_rank(np.hstack([lam * np.eye(n) - A, B])) < n:
            return False
    return True


def is_detectable(A: ArrayLike, C: ArrayLike, *, discrete: bool = True) -> bool:
    """True when every mode of A outside the stable region shows in the output C x.

    Parameters
    ----------
    A : array_like
        The system matrix, shape (n, n).
    C : array_like
        The output matrix, shape (p, n).
    discrete : bool
        True: A is sampled (the stable region is |z| < 1); False: continuous (Re(s) < 0).

    Returns
    -------
    bool
        True when (A, C) is detectable (the dual of ``is_stabilizable``).

    Raises
    ------
    ValueError
        If the shapes do not match.
    """
    A = _checks.square_matrix(A, "A")
    C = _checks.float_array(C, "C")
    if C.ndim != 2 or C.shape[1] != A.shape[0] or C.shape[0] == 0:
        raise ValueError(f"C must have shape (p, {A.shape[0]}) with p >= 1 to match A, got shape {C.shape}")
    return is_stabilizable(A.T, C.T, discrete=discrete)
