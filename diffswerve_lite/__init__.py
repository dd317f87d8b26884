"""diffswerve_lite: the math of "Differential Swerve State Space Controller Design".

``import diffswerve_lite`` loads no module of it: every name (``ds.ModuleConstants``, ``ds.simulate``)
is imported with its module, and python-control and scipy with them, the first time it is used. The
notebook helpers ``exercises``, ``interactive`` and ``plots``, the robot code generator ``robot``, the
SysId fit ``sysid`` (a command-line module: imported here, ``python -m diffswerve_lite.sysid`` would
warn), and the instructor's ``classroom`` subpackage load on first use too (python-control, with the
first name, imports matplotlib's pyplot itself). The benchmarks and the browser test harness are not part of
the package: they live in the clone's ``benchmarks/`` and ``tests/browser/``.
"""

import importlib

__version__ = "0.1.0"

# Each public name and the module that holds it. ``import diffswerve_lite`` imports none of these
# modules: a name's module (and with it python-control and scipy) is imported the first time the name
# is used (PEP 562). So the commands and the Jupyter server extension that need no math (the classroom
# CLI, ``diffswerve_lite.saving``) start without them: python-control's import alone is about 1.5 s of
# the classroom CLI's 1.9 s start on the 2-core machine (python -X importtime).
NAMES_BY_MODULE = {
    "analysis": ("Stability", "controllability_matrix", "controllability_rank", "eigenvalues", "is_detectable",
        "is_stabilizable", "observability_matrix", "observability_rank", "stability"),
    "coupled": ("CoupledConstants", "FrictionPlant", "coupled_plant_model"),
    "design": ("FIRST_IMPROVED_DESIGN", "IMPROVED_DESIGN", "PAPER_DESIGN", "SECOND_IMPROVED_DESIGN", "Design"),
    "envelope": ("TurnEnvelope", "settling_band", "turn_envelope"),
    "feedforward": ("PlantInversionFeedforward",),
    "intersample": ("between_samples",),
    "kalman": ("KalmanFilter", "discretize_aq", "discretize_r"),
    "latency": ("delayed_loop_matrix", "delayed_loop_radius", "max_stable_delay"),
    "loop": ("StateSpaceLoop", "delay_in_steps", "desaturate"),
    "lqr": ("LQR", "bryson"),
    "model": ("INPUT_NAMES", "STATE_NAMES", "STATE_UNITS", "ModuleConstants", "augment_with_input_error",
        "discretize", "plant_model"),
    "printing": ("fmt", "print_versions"),
    "responses": ("FORCED_PHASES", "PHASE_ENDS", "forced_response", "forced_schedule", "step_response"),
    "robust": ("UNCERTAINTY", "RobustStability", "UncertaintySet", "loop_radii", "robust_stability"),
    "simulation": ("SimulationResult", "TurnSummary", "rmse", "settling_time", "simulate", "turn_summary"),
    "turning": ("ExponentialProfile", "TurnPlan", "continuous_turn_limit", "exponential_turn",
        "optimize_module_state", "profiled_turn", "time_optimal_turn"),
}
_HOMES = {name: module for module, names in NAMES_BY_MODULE.items() for name in names}

LAZY_MODULES = ("classroom", "exercises", "interactive", "plots", "robot", "sysid")


def __getattr__(name):
    # PEP 562: a public name, or one of the package's modules, the first time it is asked for.
    home = _HOMES.get(name)
    if home is not None:
        value = getattr(importlib.import_module(f".{home}", __name__), name)
        globals()[name] = value  # later lookups are plain attributes
        return value
    if name in NAMES_BY_MODULE or name in LAZY_MODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_HOMES) | set(NAMES_BY_MODULE) | set(LAZY_MODULES))


# The names ``from diffswerve_lite import *`` gives, and the two modules notebooks use by name.
__all__ = [*_HOMES, "printing", "robust"]
