"""K_s, K_v and K_a from a SysId log, per motor and per mode, in the team's units (notebook 11).

    python -m diffswerve_lite.sysid FILE [--method sysid] [--json] [--constants OUT.json --turn-ratio R]

reads the JSON that WPILib's SysId wrote up to 2023 or a WPILOG written by WPILib's
``SysIdRoutine`` (Java, C++ or robotpy) and fits, for each motor and for the mode the voltages
excite,

    V = K_s sgn(v) + K_v v + K_a a                                     (eq. 6 plus K_s)

**Units.** As SysId: a JSON's positions and velocities are in rotations and are multiplied by its
``unitsPerRotation``, so the gains are in its ``units`` (e.g. V/(m/s)); a WPILOG's are in the unit
its position entry names (Java 'Rotation', C++ and robotpy 'turn', ...). ``Fit.per_radian()``
converts any angular unit to the project's V/(rad/s).

**Two methods.** ``method="sysid"`` (``--method sysid``) reproduces WPILib SysId's analysis
(``wpilib_method``: 2022/23 for the JSON, 2024+ for a WPILOG), so a team sees the gains it already
has. The default, ``method="ours"`` (``fits``, ``preparation``), uses the same regression on fresh
samples only, each run differentiated against its own clock: on logs where the truth is known it
is the more accurate. K_v and K_s agree between the two within a few per cent; K_a does not
(SysId keeps the repeated rows a slow status frame leaves in a fast log, which lowers its
acceleration estimate's slope), and on real logs the two K_a differ by 2-3x: notebook 11 shows
both, and why the design is checked over K_a 0.3-3x.

**Modules.** ``data`` (Run, Recording, Fit, units, errors), ``reading`` (safe file opening),
``jsonlog`` and ``wpilog`` (the readers), ``preparation`` (our rows and channels), ``fits`` (our
fit, ``module_constants``), ``wpilib_method`` (SysId's), ``synthetic`` (logs where the truth is
known) and ``cli``. Reading WPILOG needs robotpy-wpiutil (``pip install "diffswerve-lite[sysid]"``,
glibc >= 2.35).
"""

from .cli import main
from .data import (
    DEFAULT_MAX_VOLTAGE,
    METHODS,
    TESTS,
    UNIT_NAMES,
    Fit,
    Recording,
    Run,
    SysIdError,
    SysIdWarning,
    unit_name,
)
from .fits import LOW_R2, MODES, NEGATIVE_KS, fit_feedforward, fit_file, fit_recording, module_constants, read
from .jsonlog import CONFIG_KEYS, JSON_MECHANISMS, JSON_TESTS, UNSUPPORTED, read_json, write_json
from .preparation import (
    COLUMN_AGREEMENT,
    MODE_AGREEMENT,
    NOISE_WINDOW,
    channels,
    check_columns,
    dead_motors,
    excited_mode,
    noise_floor,
    prepare,
)
from .reading import MAX_FILE_BYTES
from .synthetic import EXAMPLE_TEAMS, example_recording, synthetic_recording, synthetic_recordings
from .wpilib_method import sysid_fits
from .wpilog import QUANTITIES, STATE_PREFIX, read_wpilog, wpilog_is_truncated

__all__ = [
    "COLUMN_AGREEMENT", "CONFIG_KEYS", "DEFAULT_MAX_VOLTAGE", "EXAMPLE_TEAMS", "Fit", "JSON_MECHANISMS", "JSON_TESTS",
    "LOW_R2", "MAX_FILE_BYTES", "METHODS", "MODES", "MODE_AGREEMENT", "NEGATIVE_KS", "NOISE_WINDOW", "QUANTITIES",
    "Recording", "Run", "STATE_PREFIX", "SysIdError", "SysIdWarning", "TESTS", "UNIT_NAMES", "UNSUPPORTED", "channels",
    "check_columns", "dead_motors", "example_recording", "excited_mode", "fit_feedforward", "fit_file",
    "fit_recording", "main", "module_constants", "noise_floor", "prepare", "read", "read_json", "read_wpilog",
    "synthetic_recording", "synthetic_recordings", "sysid_fits", "unit_name", "wpilog_is_truncated", "write_json"
]
