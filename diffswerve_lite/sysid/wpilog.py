"""WPILOG written by WPILib's SysIdRoutineLog (Java, C++ or robotpy), or with entries the user names."""

from __future__ import annotations

import json
import os
import struct
import warnings
from collections.abc import Mapping

import numpy as np

from .data import TESTS, Recording, Run, SysIdError, SysIdWarning, unit_name
from .reading import open_log, read_bytes

STATE_PREFIX = "sysid-test-state-"  # SysIdRoutineLog.recordState's entry: sysid-test-state-<logName>
QUANTITIES = ("voltage", "position", "velocity")  # SysIdRoutineLog: <quantity>-<motor>-<logName>
NUMBER_TYPES = ("double", "float", "int64")


def wpilog_is_truncated(data: bytes) -> bool:
    """Whether a WPILOG's last record is cut off (the format: allwpilib wpiutil/doc/datalog.adoc).

    Walks the record headers only (each: one byte of field lengths, entry id, payload size and
    timestamp, then the payload): a hand-written loop, as wpiutil's reader stops at a cut record
    without saying so.

    Parameters
    ----------
    data : bytes
        The whole file.

    Returns
    -------
    bool
        True when the records do not end exactly at the end of the file.
    """
    if len(data) < 12:
        return True
    (extra,) = struct.unpack_from("<I", data, 8)
    offset, size = 12 + extra, len(data)
    while offset < size:
        lengths = data[offset]
        entry_length, size_length, time_length = (lengths & 0x3) + 1, ((lengths >> 2) & 0x3) + 1, \
            ((lengths >> 4) & 0x7) + 1
        header = 1 + entry_length + size_length + time_length
        if offset + header > size:
            return True
        start = offset + 1 + entry_length
        payload = int.from_bytes(data[start:start + size_length], "little")
        offset += header + payload
    return offset != size


def _state_names(names, state_entry):
    if state_entry is not None:
        if state_entry not in names:
            raise SysIdError(f"state_entry {state_entry!r} is not in the log (its string entries: "
                             f"{', '.join(sorted(n for n, k in names.items() if k == 'string'))[:300] or 'none'})")
        return [state_entry]
    return sorted(name for name in names if name.rsplit("/", 1)[-1].startswith(STATE_PREFIX))


def read_wpilog(path: str | os.PathLike, *, state_entry: str | None = None,
                entries: Mapping | None = None, units: str | None = None) -> list[Recording]:
    """Every SysIdRoutineLog routine in a WPILOG (needs robotpy-wpiutil), or the one the arguments name.

    A routine is the string entry sysid-test-state-<name> (after any '/'-prefix, as AdvantageKit's
    /RealOutputs/ adds) and the double entries voltage-<motor>-<name>, position-<motor>-<name>,
    velocity-<motor>-<name> beside it. Routine names that are suffixes of each other ('drive' and
    'swerve-drive') are told apart: an entry belongs to the longest routine name it ends with.
    Each run is one stretch of one state; its clock is the first motor's velocity entry, and the
    other entries are taken at the sample nearest in time (SysIdRoutine logs them in the same loop).
    The position's unit metadata (Java 'Rotation', 'Meter'; C++ and robotpy 'turn', 'meter'; or
    JSON {"unit": ...}) gives the units.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    state_entry : str, optional
        The test-state entry's full name, for a log whose state entry is named otherwise.
    entries : mapping, optional
        The motor entries, as WPILib SysId's data selector picks them: {quantity: entry name} for one
        motor, or {(quantity, motor): entry name}; quantity one of ``QUANTITIES``. Needs
        ``state_entry`` or a log with one state entry.
    units : str, optional
        The unit of position, when the entries carry none or another one.

    Returns
    -------
    list of Recording
        One per routine, source 'wpilog'.

    Raises
    ------
    SysIdError
        Without wpiutil, for a file that cannot be read, or one with no routine.

    Warns
    -----
    SysIdWarning
        For a truncated file that still holds a routine.
    """
    try:
        from wpiutil.log import DataLogReader
    except ImportError:
        raise SysIdError("reading WPILOG needs robotpy-wpiutil: pip install \"diffswerve-lite[sysid]\" "
                         "(its wheels need glibc 2.35 or newer)") from None
    path, _ = open_log(path)
    truncated = wpilog_is_truncated(read_bytes(path))
    try:
        reader = DataLogReader(str(path))
    except (OSError, RuntimeError, ValueError) as error:
        raise SysIdError(f"cannot read {path.name} as WPILOG: {error}") from None
    if not reader.isValid():
        raise SysIdError(f"{path.name} is not SysId data: not a valid WPILOG")
    starts, kinds, metadata, values = {}, {}, {}, {}
    for record in reader:  # hand-written loop: wpiutil reads records, it does not tabulate them
        if record.isStart():
            start = record.getStartData()
            starts[start.entry] = start.name
            kinds[start.name], metadata[start.name] = start.type, start.metadata
            values.setdefault(start.name, ([], []))
        elif not record.isControl() and record.getEntry() in starts:
            name = starts[record.getEntry()]
            kind = kinds[name]
            if kind == "double":
                value = record.getDouble()
            elif kind == "float":
                value = record.getFloat()
            elif kind == "int64":
                value = float(record.getInteger())
            elif kind == "string":
                value = record.getString()
            else:
                continue
            times, data = values[name]
            times.append(record.getTimestamp() * 1e-6)
            data.append(value)
    cut = f"; {path.name} is truncated (its last record is cut off), which may be why" if truncated else ""
    states = _state_names(kinds, state_entry)
    if not states:
        raise SysIdError(f"{path.name} is not SysId data: no '{STATE_PREFIX}<name>' entry (SysIdRoutineLog's "
                         f"test state); name another with state_entry (--state-entry){cut}")
    for name in states:
        if kinds[name] != "string":
            raise SysIdError(f"{path.name}: the test-state entry {name!r} must be a string entry (SysIdRoutineLog "
                             f"writes 'quasistatic-forward', ...), got type {kinds[name]!r}")
        if not values[name][0]:
            raise SysIdError(f"{path.name}: the test-state entry {name!r} has no data: nothing was recorded{cut}")
    if entries is not None:
        if len(states) != 1:
            raise SysIdError(f"entries need one test-state entry, got {len(states)}: name it with state_entry")
        chosen = _chosen_entries(entries, kinds, path.name)
        recordings = [_routine(path.name, states[0].rsplit("/", 1)[-1][len(STATE_PREFIX):] or states[0], states[0],
                               chosen, values, metadata, units, cut)]
    else:
        routines = {state: state.rsplit("/", 1)[-1][len(STATE_PREFIX):] for state in states}
        recordings = [_routine(path.name, routine, state, _routine_entries(state, routine, routines, kinds),
                               values, metadata, units, cut) for state, routine in routines.items()]
    if truncated:
        warnings.warn(f"{path.name} is truncated (its last record is cut off): the recording was cut short; fitted "
                      "what it holds", SysIdWarning, stacklevel=2)
    return recordings


def _chosen_entries(entries, kinds, file_name):
    if not isinstance(entries, Mapping) or not entries:
        raise TypeError("entries must be a non-empty mapping {quantity: entry name} or {(quantity, motor): entry name}")
    chosen = {}
    for key, name in entries.items():
        quantity, motor = (key, "motor") if isinstance(key, str) else tuple(key) if isinstance(key, tuple) \
            and len(key) == 2 else (None, None)
        if quantity not in QUANTITIES or not isinstance(motor, str) or not motor:
            raise ValueError(f"entries' keys must be one of {', '.join(QUANTITIES)} or (quantity, motor), got {key!r}")
        if not isinstance(name, str) or name not in kinds:
            raise SysIdError(f"{file_name}: entries[{key!r}] names {name!r}, which is not in the log")
        if kinds[name] not in NUMBER_TYPES:
            raise SysIdError(f"{file_name}: entry {name!r} must be a number entry, got type {kinds[name]!r}")
        chosen[(quantity, motor)] = name
    motors = list(dict.fromkeys(motor for _, motor in chosen))
    for motor in motors:
        for quantity in QUANTITIES:
            if (quantity, motor) not in chosen:
                raise ValueError(f"entries must name voltage, position and velocity of each motor; {motor!r} has no "
                                 f"{quantity}")
    return chosen


def _routine_entries(state, routine, routines, kinds):
    """{(quantity, motor): entry} of one routine: '<prefix><quantity>-<motor>-<routine>' where no longer routine
    name also fits (so 'drive' does not take 'swerve-drive''s entries)."""
    prefix = state[:len(state) - len(state.rsplit("/", 1)[-1])]
    longer = [other for other in routines.values() if other != routine and other.endswith("-" + routine)]
    chosen = {}
    for name, kind in kinds.items():
        if kind not in NUMBER_TYPES or not name.startswith(prefix):
            continue
        bare = name[len(prefix):]
        for quantity in QUANTITIES:
            head, tail = f"{quantity}-", f"-{routine}"
            if bare.startswith(head) and bare.endswith(tail) and len(bare) > len(head) + len(tail):
                if any(bare.endswith(f"-{other}") and len(bare) > len(head) + len(other) + 1 for other in longer):
                    continue
                chosen[(quantity, bare[len(head):-len(tail)])] = name
    return chosen


def _unit_of(meta: str) -> str:
    text = meta.strip()
    if text.startswith("{"):
        try:
            text = str(json.loads(text).get("unit", ""))
        except (ValueError, AttributeError, RecursionError):
            text = ""
    return text


def _routine(file_name, routine, state, chosen, values, metadata, units, cut) -> Recording:
    motors = list(dict.fromkeys(motor for quantity, motor in chosen if quantity == "velocity"))
    if not motors:
        raise SysIdError(f"{file_name}: routine {routine!r} logs no motor (no velocity-<motor>-{routine} entry){cut}")
    for motor in motors:
        for quantity in QUANTITIES:
            if not values.get(chosen.get((quantity, motor)), ([], []))[0]:
                raise SysIdError(f"{file_name}: routine {routine!r} has no {quantity} data for motor {motor!r}{cut}")
    series = {}
    for key, name in chosen.items():
        t, v = np.asarray(values[name][0], float), np.asarray(values[name][1], float)
        order = np.argsort(t, kind="stable")  # records need not be in time order
        series[key] = (t[order], v[order])
        if not np.isfinite(series[key][1]).all():
            raise SysIdError(f"{file_name}: entry {name!r} holds NaN or infinite values")
    state_t, states = values[state]
    state_t = np.asarray(state_t)
    order = np.argsort(state_t, kind="stable")
    state_t, states = state_t[order], [states[i] for i in order]
    clock_t = series[("velocity", motors[0])][0]
    runs = []
    change = [0] + [i for i in range(1, len(states)) if states[i] != states[i - 1]] + [len(states)]
    for begin, end in zip(change[:-1], change[1:]):
        test = states[begin]
        if test not in TESTS:
            continue
        t_end = state_t[end] if end < len(states) else np.inf
        inside = (clock_t >= state_t[begin]) & (clock_t < t_end)
        t = clock_t[inside]
        if t.size == 0:
            continue
        table = {q: np.column_stack([_nearest(*series[(q, m)], t) for m in motors]) for q in QUANTITIES}
        runs.append(Run(test, t, table["voltage"], table["position"], table["velocity"]))
    if not runs:
        raise SysIdError(f"{file_name}: routine {routine!r} holds no samples during its tests ({', '.join(TESTS)})"
                         f"{cut}")
    unit = units if units is not None else _unit_of(metadata.get(chosen[("position", motors[0])], "")) or "units"
    return Recording(routine, tuple(motors), unit_name(unit), runs, "wpilog",
                     {(q, m): series[(q, m)] for m in motors for q in QUANTITIES} | {("state", ""): (state_t, states)})


def _nearest(times, data, at):
    """data at the sample nearest each time in ``at``."""
    i = np.clip(np.searchsorted(times, at), 1, max(times.size - 1, 1))
    earlier = np.clip(i - 1, 0, times.size - 1)
    i = np.clip(i, 0, times.size - 1)
    pick = np.where(np.abs(times[earlier] - at) <= np.abs(times[i] - at), earlier, i)
    return data[pick]
