"""Checkers for the notebooks' "Try it" exercises, one module per notebook topic.

Each ``check_...`` takes the student's answer, and the exercise's parameters as keywords
(the notebook's checker cell names every one), and returns a ``Feedback`` in one voice
(``feedback``, shared by every module):

- "Correct. ..." with why, never the value (a notebook's stored verdict is shown on its slide);
- "Close: ..." when the answer is the right value rounded too far (give more digits);
- "Not yet: ..." with a hint about the method, never the expected value;
- "Not answered yet: ..." while the answer is still None (the student copy's placeholder).

A number rounded to 3 significant digits or more (``feedback.MIN_DIGITS``) is always right.
No checker hands out its expected value: the answer keys are private to ``feedback``, where
the tests read them.

The modules, by notebook: ``start_here`` (00), ``model`` (01), ``validation`` (02),
``responses`` (03), ``lqr`` (04), ``kalman`` (05), ``closed_loop`` (06), ``limits`` (07),
``robustness`` (08), ``latency`` (09), ``coupled`` (10), ``sysid`` (11) and
``end_to_end`` (12). Every checker is also here, as ``diffswerve_lite.exercises.check_...``.
"""

from .closed_loop import check_desaturated, check_desaturated_turn_voltage, check_settling_time
from .coupled import check_coupling_term, check_friction_speed, check_speed_without_ks_feedforward
from .end_to_end import check_steer_voltage, check_sysid_and_drive_modes
from .feedback import Feedback
from .kalman import check_better_upgrade, check_continuous_std, check_per_sample_std, check_velocity_gain
from .latency import check_delay_radius, check_stable_delay_periods
from .limits import check_band_limit, check_headroom, check_held_band_ratio, check_optimized_state
from .lqr import check_faster_theta, check_hold_voltage, check_hold_while_turning
from .model import check_a_matrix, check_free_speed, check_steady_turn_rate, check_turn_rate, check_turn_voltages
from .responses import check_samples_to_band, check_theta_after_step, check_theta_ramp_rate, check_time_constant
from .robustness import check_input_error_volts, check_robust_choice
from .start_here import check_pseudoinverse
from .sysid import check_quasistatic_kv, check_sysid_mode
from .validation import check_discrete_eigenvalues, check_rank_one_motor

__all__ = [
    "Feedback",
    "check_a_matrix", "check_band_limit", "check_coupling_term", "check_delay_radius", "check_desaturated",
    "check_discrete_eigenvalues", "check_faster_theta", "check_free_speed", "check_friction_speed",
    "check_headroom", "check_hold_voltage", "check_input_error_volts", "check_optimized_state",
    "check_per_sample_std", "check_pseudoinverse", "check_quasistatic_kv", "check_rank_one_motor",
    "check_settling_time", "check_sysid_mode", "check_theta_ramp_rate", "check_time_constant",
    "check_turn_rate", "check_velocity_gain",
    # issue 28: exercises with a step beyond the cell above
    "check_better_upgrade", "check_continuous_std", "check_desaturated_turn_voltage", "check_hold_while_turning",
    "check_samples_to_band", "check_speed_without_ks_feedforward", "check_steady_turn_rate", "check_theta_after_step",
    "check_turn_voltages", "check_held_band_ratio", "check_robust_choice", "check_stable_delay_periods",
    "check_steer_voltage", "check_sysid_and_drive_modes",
]
