"""Every checker: None is "not answered yet", the right answer passes, a wrong one fails."""

import math

import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite import exercises as ex

# (checker, a right answer worked out here from the paper, a wrong answer)
CASES = [
    (ex.check_pseudoinverse, [[0.001, 0, 0], [0, 0.001, 0]], [[1000, 0, 0], [0, 1000, 0]]),
    (ex.check_coupling_term, -0.023 * (1 / 0.0005 - 1 / 0.002) / 2, 0.0),
    (ex.check_friction_speed, 2.7 / 0.023, 3 / 0.023),
    (ex.check_free_speed, 12 / 0.023, 12 * 0.023),
    (ex.check_turn_rate, 100 / 28, 200 / 28),
    (ex.check_a_matrix, [[-10, 0, 0], [0, -10, 0], [1 / 40, 1 / 40, 0]],
     [[-10, 0, 0], [0, -10, 0], [1 / 20, 1 / 20, 0]]),
    (ex.check_rank_without_turn_ratio, 2, 3),
    (ex.check_discrete_eigenvalues, [1.0, math.exp(-0.46), math.exp(-0.46)], [0.0, -23.0, -23.0]),
    (ex.check_theta_ramp_rate, 12 / 0.023 / 28, 12 / 0.023 / 56),
    (ex.check_time_constant, 0.001 / 0.023, 0.023 / 0.001),
    (ex.check_hold_voltage, [4.6, -4.6], [4.8, -4.8]),
    (ex.check_faster_theta, (1.0, 1.0, 0.01), (0.1, 0.1, 0.01)),
    (ex.check_per_sample_std, 0.01 / math.sqrt(0.02), 0.01),
    (ex.check_theta_gain, float(ds.KalmanFilter(ds.plant_model(), (0.1,) * 3, (0.1,) * 3, 0.02).K[2, 2]), 0.181),
    (ex.check_peak_voltage, 6.0, 12.0),
    (ex.check_band_limit, ds.time_optimal_turn(ds.ModuleConstants(), 0.02, math.pi / 4, band=0.02).time, 0.2),
    (ex.check_headroom, 6.0, 12.0),
    (ex.check_input_error_volts, [-0.2 * 0.023 * 130.0, 0.2 * 0.023 * 130.0], [0.6, -0.6]),
    (ex.check_delay_radius, float(np.abs(np.linalg.eigvals(
        ds.delayed_loop_matrix(ds.plant_model(), ds.IMPROVED_DESIGN, 0.02))).max()), 0.9),
    (ex.check_optimized_state, (-10.0, -2.0), (170.0, 2.0)),
    (ex.check_quasistatic_kv, 0.023 * 2 * math.pi, 0.023),  # V/(rot/s); 0.023 is per rad/s
    (ex.check_sysid_mode, "differential", "common"),
]


@pytest.mark.parametrize("check, right, wrong", CASES, ids=[c[0].__name__ for c in CASES])
def test_checker(check, right, wrong):
    unanswered = check(None)
    assert unanswered.correct is None and str(unanswered).startswith("Not answered yet")
    assert check(right).correct is True, str(check(right))
    verdict = check(wrong)
    assert verdict.correct is False and len(str(verdict)) > 20


def test_settling_time_checker():
    # Worked out independently: 2 % of the turn with the ~3.96 s time constant takes about 15.4 s.
    assert ex.check_settling_time(15.4).correct is True
    assert ex.check_settling_time(4.0).correct is False


@pytest.mark.parametrize("bad", ["a lot", math.nan, True, [1, 2]])
def test_checkers_reject_non_numbers_without_crashing(bad):
    assert ex.check_free_speed(bad).correct is False
    assert ex.check_a_matrix("matrix").correct is False


def test_invalid_design_is_feedback_not_a_crash():
    verdict = ex.check_faster_theta((0.1, 0.1, -1.0))
    assert verdict.correct is False and "x_max must hold only positive" in str(verdict)


def test_settling_time():
    t = np.arange(10.0)
    assert ds.settling_time(t, [0, 5, 9, 10, 10, 10, 10, 10, 10, 10], 10.0) == 3.0
    assert ds.settling_time(t, np.full(10, 10.0), 10.0) == 0.0
    assert ds.settling_time(t, np.zeros(10), 10.0) == math.inf


def test_fmt_is_deterministic_text():
    assert ds.fmt(-0.00001) == "0.0000"
    assert ds.fmt(np.float64(-22.999999999996)) == "-23.0000"
    assert ds.fmt(np.array([[1.0, -0.0]]), 2) == "[[1.00, 0.00]]"
    assert ds.fmt(np.array([0j, 1 - 2j]), 1) == "[0.0, 1.0-2.0j]"
    assert ds.fmt(-1e-20, 2, sci=True) == "-1.00e-20"


def test_feedback_names_a_units_slip_and_shows_the_answer_as_given():
    ms = ex.check_time_constant(43.48)  # the notebooks print 43.48 ms; the answer is in s
    assert ms.correct is False and "1000 times the answer: check the units (s)" in ms.message
    assert "you gave 2.5." in ex.check_rank_without_turn_ratio(2.5).message  # not rounded to 2


def test_a_design_that_leaves_theta_alone_is_never_correct():
    for x_max in ((0.1, 0.1, math.inf), (math.inf,) * 3):
        feedback = ex.check_faster_theta(x_max)
        assert feedback.correct is False and "never controlled" in feedback.message
