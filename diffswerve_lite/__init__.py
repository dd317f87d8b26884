"""diffswerve_lite: the math of "Differential Swerve State Space Controller Design".

``import diffswerve_lite`` loads only the math (numpy, scipy, python-control). The notebook
helpers ``exercises``, ``interactive`` and ``plots``, the robot code generator ``robot``, the SysId fit
``sysid`` (a command-line module: imported here, ``python -m diffswerve_lite.sysid`` would warn), and the
instructor's ``classroom`` subpackage load on first use (``ds.plots.use_style()`` imports
matplotlib's pyplot then, not before). The benchmarks and the browser test harness are not part of
the package: they live in the clone's ``benchmarks/`` and ``tests/browser/``.
"""

import importlib

__version__ = "0.1.0"

from . import robust
from .analysis import (
    Stability,
    controllability_matrix,
    controllability_rank,
    eigenvalues,
    is_detectable,
    is_stabilizable,
    observability_matrix,
    observability_rank,
    stability,
)
from .coupled import CoupledConstants, FrictionPlant, coupled_plant_model
from .design import FIRST_IMPROVED_DESIGN, IMPROVED_DESIGN, PAPER_DESIGN, SECOND_IMPROVED_DESIGN, Design
from .envelope import TurnEnvelope, settling_band, turn_envelope
from .feedforward import PlantInversionFeedforward
from .intersample import between_samples
from .kalman import KalmanFilter, discretize_aq, discretize_r
from .latency import delayed_loop_matrix, delayed_loop_radius, max_stable_delay
from .loop import StateSpaceLoop, delay_in_steps, desaturate
from .lqr import LQR, bryson
from .model import (
    INPUT_NAMES,
    STATE_NAMES,
    STATE_UNITS,
    ModuleConstants,
    augment_with_input_error,
    discretize,
    plant_model,
)
from .printing import fmt, print_versions
from .responses import FORCED_PHASES, PHASE_ENDS, forced_response, forced_schedule, step_response
from .robust import UNCERTAINTY, RobustStability, UncertaintySet, loop_radii, robust_stability
from .simulation import SimulationResult, TurnSummary, rmse, settling_time, simulate, turn_summary
from .turning import (
    ExponentialProfile,
    TurnPlan,
    continuous_turn_limit,
    exponential_turn,
    optimize_module_state,
    profiled_turn,
    time_optimal_turn,
)

LAZY_MODULES = ("classroom", "exercises", "interactive", "plots", "robot", "sysid")


def __getattr__(name):
    # PEP 562: a helper module is imported the first time it is asked for.
    if name in LAZY_MODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(LAZY_MODULES))


__all__ = [
    "augment_with_input_error", "bryson", "continuous_turn_limit", "controllability_matrix", "controllability_rank",
    "coupled_plant_model", "CoupledConstants", "delayed_loop_matrix", "delayed_loop_radius", "desaturate", "Design",
    "discretize", "discretize_aq", "discretize_r", "eigenvalues", "exponential_turn", "ExponentialProfile", "fmt",
    "FORCED_PHASES", "forced_response", "forced_schedule", "FrictionPlant", "IMPROVED_DESIGN", "INPUT_NAMES",
    "delay_in_steps", "is_detectable", "is_stabilizable", "KalmanFilter", "LQR", "max_stable_delay",
    "ModuleConstants", "observability_matrix", "observability_rank", "optimize_module_state", "PAPER_DESIGN",
    "PHASE_ENDS", "plant_model", "PlantInversionFeedforward", "print_versions", "printing", "profiled_turn", "rmse",
    "settling_band", "settling_time", "simulate", "SimulationResult", "Stability", "stability", "STATE_NAMES",
    "STATE_UNITS", "StateSpaceLoop", "step_response", "time_optimal_turn", "turn_envelope", "turn_summary",
    "TurnEnvelope", "TurnPlan", "TurnSummary", "FIRST_IMPROVED_DESIGN", "SECOND_IMPROVED_DESIGN", "UNCERTAINTY",
    "RobustStability", "UncertaintySet", "loop_radii", "robust", "robust_stability",
    "between_samples",
]
