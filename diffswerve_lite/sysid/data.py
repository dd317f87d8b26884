"""The records a SysId log is read into (Run, Recording), a fit's result (Fit), units, and the errors."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

TESTS = ("quasistatic-forward", "quasistatic-reverse", "dynamic-forward", "dynamic-reverse")
DEFAULT_MAX_VOLTAGE = 12.0  # V
METHODS = ("ours", "sysid")  # fit_recording's methods: the default, and WPILib SysId's own analysis

# A unit's name, as SysId's JSON, Java's and C++/robotpy's SysIdRoutineLog write it, -> (our name, units per
# rotation for the angular ones). Java writes "Rotation", "Meter"; C++ and robotpy "turn", "meter", and
# "turns_per_second" for the velocity; the JSON "Rotations", "Meters", "Radians".
UNIT_NAMES = {
    "rotations": ("rotations", 1.0), "rotation": ("rotations", 1.0), "rot": ("rotations", 1.0),
    "turns": ("rotations", 1.0), "turn": ("rotations", 1.0), "tr": ("rotations", 1.0),
    "revolutions": ("rotations", 1.0), "revolution": ("rotations", 1.0),
    "radians": ("radians", 2 * math.pi), "radian": ("radians", 2 * math.pi), "rad": ("radians", 2 * math.pi),
    "degrees": ("degrees", 360.0), "degree": ("degrees", 360.0), "deg": ("degrees", 360.0),
    "meters": ("meters", None), "meter": ("meters", None), "metres": ("meters", None), "metre": ("meters", None),
    "m": ("meters", None), "feet": ("feet", None), "foot": ("feet", None), "ft": ("feet", None),
    "inches": ("inches", None), "inch": ("inches", None), "in": ("inches", None),
}


def unit_name(text: str) -> str:
    """Our name for a unit as a log writes it ('Rotation', 'turn', 'turns_per_second' -> 'rotations').

    Parameters
    ----------
    text : str
        The unit as written (a position or a velocity unit; a velocity's "per second" is dropped).

    Returns
    -------
    str
        'rotations', 'radians', 'degrees', 'meters', 'feet', 'inches', or ``text`` itself when unknown.
    """
    key = text.strip().lower()
    for tail in (" per second", "_per_second", "/s", "/sec", "ps"):
        if key.endswith(tail) and key[:-len(tail)] in UNIT_NAMES:
            key = key[:-len(tail)]
            break
    return UNIT_NAMES[key][0] if key in UNIT_NAMES else text


class SysIdError(ValueError):
    """Data that cannot be fitted: the message is one line, for the command line."""


class SysIdWarning(UserWarning):
    """A fit that was made but should be looked at (an empty test, a low R^2, a dead channel)."""


@dataclass(frozen=True)
class Run:
    """One pass of one test, in the log's units.

    Parameters
    ----------
    test : str
        One of ``TESTS``.
    t : numpy.ndarray
        The rows' times, s, shape (n,).
    voltage : numpy.ndarray
        The logged voltages, V, shape (n, motors).
    position : numpy.ndarray
        The positions, log units, shape (n, motors).
    velocity : numpy.ndarray
        The velocities, log units per s, shape (n, motors).
    """

    test: str
    t: np.ndarray
    voltage: np.ndarray
    position: np.ndarray
    velocity: np.ndarray


@dataclass(frozen=True)
class Recording:
    """One SysId routine: its motors, the units of position, and its runs.

    Parameters
    ----------
    name : str
        The routine's name ("" for a JSON file).
    motors : tuple of str
        The motors' names, one per column of a run.
    units : str
        The unit of position (e.g. "rotations", "meters"); velocity is per s.
    runs : list of Run
        The passes of the tests.
    source : str
        'json' (SysId's 2022/23 file), 'wpilog' (a SysIdRoutine log) or '' (made here): the
        analysis ``method="sysid"`` reproduces (2022/23 or 2024+).
    entries : dict
        For a WPILOG: {(quantity, motor): (times s, values)}, every sample of each entry as logged
        (SysId 2024+ reads them so); empty otherwise.
    """

    name: str
    motors: tuple
    units: str
    runs: list = field(default_factory=list)
    source: str = ""
    entries: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Fit:
    """One fit of V = ks sgn(v) + kv v + ka a.

    Parameters
    ----------
    name : str
        The channel: a motor or a mode.
    ks : float
        Static friction, V.
    kv : float
        V per (unit/s).
    ka : float or None
        V per (unit/s^2); None when the log cannot determine it (``note`` says why).
    r2 : float
        R^2 of the acceleration regression (of V on sgn v and v when ka is None); SysId's adjusted
        R^2 for ``method="sysid"``.
    rms : float
        The voltage residual's RMS, V (SysId's acceleration RMSE, units/s^2, for ``method="sysid"``).
    units : str
        The unit of position (velocity is per s).
    samples : int
        The rows fitted.
    note : str
        Why ka is None, or what to look at, else "".
    method : str
        'ours' or 'sysid' (see ``METHODS``).
    """

    name: str
    ks: float
    kv: float
    ka: float | None
    r2: float
    rms: float
    units: str
    samples: int
    note: str = ""
    method: str = "ours"

    def as_dict(self) -> dict[str, object]:
        """The fit as a dict for JSON (``note`` only when there is one).

        Returns
        -------
        dict
            name, ks, kv, ka, r2, rms, units, samples, method (and note).
        """
        out = {"name": self.name, "ks": self.ks, "kv": self.kv, "ka": self.ka, "r2": self.r2, "rms": self.rms,
               "units": self.units, "samples": self.samples, "method": self.method}
        if self.note:
            out["note"] = self.note
        return out

    def per_radian(self) -> Fit:
        """The same fit with position in radians (kv in V/(rad/s), ka in V/(rad/s^2)).

        Returns
        -------
        Fit
            The converted fit, units "radians".

        Raises
        ------
        ValueError
            If the units are not angular (rotations, turns, radians or degrees, as any log writes them).
        """
        name = unit_name(self.units)
        per_rotation = UNIT_NAMES[name][1] if name in UNIT_NAMES else None
        if per_rotation is None:
            raise ValueError(f"units must be angular (rotations, radians or degrees) to convert to radians, got "
                             f"{self.units!r}")
        per_radian = per_rotation / (2 * math.pi)  # units per radian
        return replace(self, kv=self.kv * per_radian, ka=None if self.ka is None else self.ka * per_radian,
                       units="radians")
