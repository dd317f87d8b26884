"""diffswerve_lite: the math of "Differential Swerve State Space Controller Design"."""

__version__ = "0.1.0"  # before the imports: robot and printing read it

from . import exercises, interactive, plots, robot

from .analysis import (Stability, controllability_matrix, controllability_rank, eigenvalues,
                       is_detectable, is_stabilizable, observability_matrix, observability_rank,
                       stability)
from .feedforward import PlantInversionFeedforward
from .kalman import KalmanFilter, discretize_aq, discretize_r
from .loop import InputErrorLoop, StateSpaceLoop, desaturate
from .lqr import LQR, bryson
from .printing import fmt, print_versions
from .model import (INPUT_NAMES, STATE_NAMES, STATE_UNITS, ModuleConstants, augment_with_input_error,
                    discretize, plant_model)
from .responses import FORCED_PHASES, PHASE_ENDS, forced_response, forced_schedule, step_response
from .simulation import (TURN_SUMMARY_HEADER, SimulationResult, TurnSummary, rmse, settling_time, simulate,
                         turn_summary)
from .turning import (IMPROVED_DESIGN, ExponentialProfile, TurnPlan, continuous_turn_limit, exponential_turn,
                      optimize_module_state, profiled_turn, time_optimal_turn)


__all__ = [
    "exercises", "interactive", "plots", "robot", "fmt", "print_versions",
    "FORCED_PHASES", "INPUT_NAMES", "LQR", "PHASE_ENDS", "STATE_NAMES", "STATE_UNITS",
    "IMPROVED_DESIGN", "InputErrorLoop", "KalmanFilter", "ModuleConstants", "TurnPlan", "augment_with_input_error",
    "optimize_module_state", "profiled_turn", "time_optimal_turn", "continuous_turn_limit",
    "ExponentialProfile", "exponential_turn", "PlantInversionFeedforward", "SimulationResult",
    "Stability", "StateSpaceLoop", "bryson", "controllability_matrix", "controllability_rank",
    "desaturate", "discretize", "discretize_aq", "discretize_r", "eigenvalues", "forced_response",
    "forced_schedule", "is_detectable", "is_stabilizable", "observability_matrix",
    "observability_rank", "plant_model", "rmse", "settling_time", "simulate", "TURN_SUMMARY_HEADER", "TurnSummary", "turn_summary", "stability", "step_response",
]
