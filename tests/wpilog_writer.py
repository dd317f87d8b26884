"""A WPILOG writer for the tests, by hand: robotpy-wpiutil reads WPILOG (DataLogReader) but its
DataLog has no constructor in Python, so nothing here can write one. The format is WPILib's
(allwpilib wpiutil/doc/datalog.adoc, version 1.0); the tests read every file back with
wpiutil's DataLogReader, which checks this writer.

    header: "WPILOG", uint16 version 0x0100, uint32 extra-header length, extra header
    record: 1 byte of field lengths (entry id, payload size, timestamp; each length - 1 in
            bits 0-1, 2-3, 4-6), entry id, payload size, timestamp (integer microseconds),
            payload; all little-endian. Entry 0 is control: a start record is
            0x00, uint32 entry, then name, type and metadata, each a uint32 length and UTF-8.
"""

import struct

RECORD_HEADER = 0x3 | (0x3 << 2) | (0x7 << 4)  # 4-byte entry id, 4-byte payload size, 8-byte timestamp


def _record(entry: int, timestamp_us: int, payload: bytes) -> bytes:
    return struct.pack("<BIIQ", RECORD_HEADER, entry, len(payload), timestamp_us) + payload


def _text(value: str) -> bytes:
    data = value.encode("utf-8")
    return struct.pack("<I", len(data)) + data


class WpilogWriter:
    """Collect (timestamp in s, entry name, value) and write them as one WPILOG file. Doubles
    go to 'double' entries, strings to 'string' entries; metadata (the unit) per entry."""

    def __init__(self):
        self.entries = {}  # name -> (id, type, metadata)
        self.records = []

    def append(self, timestamp: float, name: str, value, metadata: str = "", kind: str | None = None) -> None:
        kind = kind or ("string" if isinstance(value, str) else "double")
        if name not in self.entries:
            entry = len(self.entries) + 1
            self.entries[name] = (entry, kind, metadata)
            start = b"\x00" + struct.pack("<I", entry) + _text(name) + _text(kind) + _text(metadata)
            self.records.append(_record(0, int(round(timestamp * 1e6)), start))
        entry, known, _ = self.entries[name]
        if known != kind:
            raise ValueError(f"entry {name!r} is {known}, got a {kind}")
        payload = value.encode("utf-8") if kind == "string" else struct.pack("<q", int(value)) if kind == "int64" \
            else struct.pack("<d", float(value))
        self.records.append(_record(entry, int(round(timestamp * 1e6)), payload))

    def write(self, path, cut: int = 0) -> None:
        """Write the file; ``cut`` bytes fewer at the end make a truncated log (a recording cut short)."""
        data = b"WPILOG" + struct.pack("<HI", 0x0100, 0) + b"".join(self.records)
        with open(path, "wb") as f:
            f.write(data[:len(data) - cut])


class SysIdRoutineSink:
    """The log sink of the robot code's recorder, writing what WPILib's SysIdRoutineLog writes:
    the state entry 'sysid-test-state-<routine>' and '<quantity>-<motor>-<routine>' doubles
    (voltage in Volt, position in Rotation, velocity in Rotation per Second)."""

    UNITS = {"voltage": "Volt", "position": "Rotation", "velocity": "Rotation per Second"}

    def __init__(self, writer: WpilogWriter, clock):
        self.writer, self.clock = writer, clock

    def record_state(self, routine: str, state: str) -> None:
        self.writer.append(self.clock(), f"sysid-test-state-{routine}", state)

    def log_motor(self, routine: str, motor: str, voltage: float, position: float, velocity: float) -> None:
        for offset, (quantity, value) in enumerate((("voltage", voltage), ("position", position),
                                                    ("velocity", velocity))):
            self.writer.append(self.clock() + offset * 1e-6, f"{quantity}-{motor}-{routine}", value,
                               self.UNITS[quantity])


def write_recording(recordings, path, units=None, prefix: str = "", cut: int = 0) -> None:
    """Synthetic Recordings (one, or a list of them: one routine each) as the WPILOG SysIdRoutine
    would have written for them (state 'none' after each run). ``units`` replaces the unit metadata
    ({quantity: unit}: robotpy writes "V", "turn", "turns_per_second"); ``prefix`` goes before every
    entry name (AdvantageKit's "/RealOutputs/"); ``cut`` truncates the file by that many bytes."""
    units = {**SysIdRoutineSink.UNITS, **(units or {})}
    writer = WpilogWriter()
    for recording in recordings if isinstance(recordings, (list, tuple)) else [recordings]:
        for run in recording.runs:
            for k, t in enumerate(run.t):
                writer.append(t, f"{prefix}sysid-test-state-{recording.name}", run.test)
                for i, motor in enumerate(recording.motors):
                    for offset, (quantity, value) in enumerate((("voltage", run.voltage[k, i]),
                                                                ("position", run.position[k, i]),
                                                                ("velocity", run.velocity[k, i]))):
                        writer.append(t + (1 + offset + 3 * i) * 1e-6,
                                      f"{prefix}{quantity}-{motor}-{recording.name}", value, units[quantity])
            writer.append(run.t[-1] + 0.001, f"{prefix}sysid-test-state-{recording.name}", "none")
    writer.write(path, cut)
