"""The exercises' checkers and the notebooks' "Try it" cells.

Every checker accepts every right answer (other seeds, rounding to 4 significant digits,
equivalent forms), refuses the wrong methods a student is likely to use, says "Close" to a
right answer rounded too far, and never puts its expected value into a "Not yet" message.
No exercise's answer is printed in its notebook before it: each asks for transfer.
"""

import ast
import json
import math
import pathlib
import re

import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite import exercises as ex
from diffswerve_lite.exercises.feedback import _expected as answer_key  # the tests' answer key, no public route

NOTEBOOKS = pathlib.Path(__file__).resolve().parent.parent / "notebooks"
KV, KA, TURN_RATIO = 0.023, 0.001, 1 / 28


def _kalman(meas_std):
    return ds.KalmanFilter(ds.plant_model(), (0.1,) * 3, (meas_std,) * 3, 0.02)


def _settling(seed, x_max=(0.3, 0.3, 0.01), steps=1000):
    run = ds.simulate(ds.plant_model(), np.tile([0.0, 0.0, math.pi / 2], (steps, 1)),
                      ds.PAPER_DESIGN.replace(x_max=x_max), seed=seed)
    return ds.settling_time(run.t, run.x[:, 2], math.pi / 2)


def _radius(delay):
    return float(np.abs(np.linalg.eigvals(ds.delayed_loop_matrix(ds.plant_model(), ds.IMPROVED_DESIGN, delay))).max())


def _band(dt, wheel_fraction, held=False):
    constants = ds.ModuleConstants()
    return ds.time_optimal_turn(constants, dt, math.pi / 2, wheel_speed=wheel_fraction * constants.free_speed(),
                                band=0.02, hold_wheel_speed=held).time


def _worst(design):
    return ds.robust_stability(ds.ModuleConstants(), design, points=4).worst_radius


def _longest_periods(dt):
    design = ds.IMPROVED_DESIGN.replace(dt=dt)
    return round(ds.max_stable_delay(ds.plant_model(), design, max_delay=24 * dt) / dt)


# checker -> (the notebook's parameters, right answers worked out here, wrong methods).
# Right answers are computed from the paper's formulas, not read from the checker.
CASES = {
    ex.check_pseudoinverse: (dict(ka=0.0025),
                             [[[0.0025, 0, 0], [0, 0.0025, 0]], np.array([[0.0025, 0, 0], [0, 0.0025, 0]])],
                             [[[400, 0, 0], [0, 400, 0]], [[0.001, 0, 0], [0, 0.001, 0]],
                              [[400, 0], [0, 400], [0, 0]]]),
    ex.check_free_speed: (dict(voltage=9.0), [9 / KV, 391.3, 391.304],
                          [12 / KV, 9 * KV, 9 / KV * 60 / (2 * math.pi), 9 / KA]),
    ex.check_turn_rate: (dict(v_top=120.0, v_bottom=-40.0), [TURN_RATIO * 80 / 2, 1.4286, 1.42857],
                         [TURN_RATIO * 160 / 2, TURN_RATIO * 80, TURN_RATIO * 200 / 2, 80 / 2]),
    ex.check_a_matrix: (dict(kv=0.02, ka=0.002, turn_ratio=0.05), [[[-10, 0, 0], [0, -10, 0], [0.025, 0.025, 0]]],
                        [[[-10, 0, 0], [0, -10, 0], [0.05, 0.05, 0]], [[-23, 0, 0], [0, -23, 0], [1 / 56, 1 / 56, 0]],
                         [[10, 0, 0], [0, 10, 0], [0.025, 0.025, 0]], [[-10, 0, 0.025], [0, -10, 0.025], [0, 0, 0]]]),
    ex.check_rank_one_motor: ({}, [2, 2.0, np.int64(2)], [3, 1, 0, 6]),
    ex.check_discrete_eigenvalues: (dict(dt=0.01), [[1, math.exp(-0.23), math.exp(-0.23)], (1.0, 0.7945, 0.7945),
                                                    np.array([1, math.exp(-0.23), math.exp(-0.23)], complex),
                                                    [1 + 0j, complex(math.exp(-0.23), 1e-17), 0.7945 + 0j]],
                                    [[1, math.exp(-0.46), math.exp(-0.46)], [0, -23, -23], [1, 0.77, 0.77],
                                     [math.exp(-0.23), math.exp(-0.23), 1], [1 + 0.1j, 0.7945, 0.7945]]),
    ex.check_theta_ramp_rate: (dict(voltage=10.0), [TURN_RATIO * 10 / KV, 15.53, 15.528],
                               [TURN_RATIO * 10 / KV / 2, 10 / KV, TURN_RATIO * 12 / KV, TURN_RATIO * 10 / KV * 2]),
    ex.check_time_constant: (dict(kv=0.02, ka=0.003), [0.15, 0.1500], [150.0, 0.02 / 0.003, KA / KV, 0.003 * 0.02]),
    ex.check_hold_voltage: (dict(speed=300.0), [[KV * 300, -KV * 300], (6.9, -6.9)],
                            [[7.2, -7.2], [6.9, 6.9], [KV * 200, -KV * 200], [6.9], [0, 0]]),
    ex.check_faster_theta: (dict(target=0.3, max_voltage=12.0), [(1.5, 1.5, 0.01), (1.4, 1.4, 0.01), (1.7, 1.7, 0.01)],
                            [(math.inf, math.inf, 0.01), (1.0, 1.0, 0.01), (3.0, 3.0, 0.01), (0.1, 0.1, 0.01),
                             (math.inf,) * 3]),
    ex.check_per_sample_std: (dict(meas_std=0.02, dt=0.005), [0.02 / math.sqrt(0.005), 0.2828, 0.28284],
                              [0.02 * math.sqrt(0.005), 0.02 / 0.005, 0.02**2 / 0.005, 0.01 / math.sqrt(0.02)]),
    ex.check_velocity_gain: (dict(meas_std=0.05, dt=0.02), [float(_kalman(0.05).K[0, 0])],
                             [float(_kalman(0.05).predictor_gain[0, 0]), float(_kalman(0.05).K[2, 2]),
                              float(_kalman(0.01).K[0, 0]), float(_kalman(0.1).K[0, 0])]),
    ex.check_settling_time: (dict(velocity_tolerance=0.3, seed=1, seconds=20.0),
                             [_settling(1), _settling(1) + 0.009],
                             # seed 1's run, to half a sample: another seed, 4 tau and tau ln 50 are wrong
                             [_settling(1, (0.1, 0.1, 0.01)), math.inf, 1.32, _settling(3), 4 * 1.32,
                              1.32 * math.log(50)]),
    ex.check_desaturated: (dict(wanted=(15.0, -5.0), max_voltage=10.0), [[10.0, -10 / 3], (10, -3.3333)],
                           [[10.0, -5.0], [12.0, -4.0], [15.0, -5.0], [-10.0, 10 / 3]]),
    ex.check_band_limit: (dict(angle_degrees=70.0, dt=0.01),
                          [ds.time_optimal_turn(ds.ModuleConstants(), 0.01, math.radians(70), band=0.02).time],
                          [ds.time_optimal_turn(ds.ModuleConstants(), 0.01, math.radians(70)).time,
                           ds.continuous_turn_limit(ds.ModuleConstants(), math.radians(70)),
                           ds.time_optimal_turn(ds.ModuleConstants(), 0.02, math.radians(70), band=0.02).time]),
    ex.check_headroom: (dict(wheel_speed=200.0), [12 - KV * 200, 7.4], [KV * 200, 12.0, 6.0, 12 - KV * 100]),
    ex.check_optimized_state: (dict(goal_degrees=-125.0, speed=1.8, current_degrees=25.0),
                               [(55.0, -1.8), [415.0, -1.8], (-305, -1.8), np.array([55.0, -1.8])],
                               [(-125.0, 1.8), (235.0, 1.8), (55.0, 1.8), (math.radians(55), -1.8), (-55.0, -1.8),
                                (55.0,), (-150.0, 1.8)]),
    ex.check_input_error_volts: (dict(factor=0.9, wheel_speed=180.0),
                                 [[0.1 * KV * 180, -0.1 * KV * 180], (0.414, -0.414)],
                                 [[-0.414, 0.414], [0.2 * KV * 130, -0.2 * KV * 130], [4.14, -4.14],
                                  [0.9 * 4.14, -0.9 * 4.14]]),
    ex.check_delay_radius: (dict(delay_steps=4), [_radius(0.08)], [_radius(0.02), _radius(0.0), 1.0]),
    ex.check_coupling_term: (dict(ka_common=0.0005, ka_differential=0.002), [-KV * (1 / 0.0005 - 1 / 0.002) / 2],
                             [KV * (1 / 0.0005 - 1 / 0.002) / 2, 0.0, -KV * (1 / 0.0005 + 1 / 0.002) / 2]),
    ex.check_friction_speed: (dict(voltage=3.0, ks=0.3, kv=0.023), [2.7 / KV, 117.4, 117.39],
                              [3 / KV, 3.3 / KV, 2.7 * KV, 2.7]),
    ex.check_quasistatic_kv: (dict(team="another team"), [0.0195 * 2 * math.pi, 0.1225, 0.0195 * 2 * math.pi * 1.01],
                              [0.0195, 0.15, 0.023 * 2 * math.pi, 0.0195 * 2 * math.pi * 1.2]),
    ex.check_sysid_mode: (dict(v_top=-5.0, v_bottom=-5.0), ["common", " Common ", "common mode", "The common mode.",
                                                             "Common-mode"],
                          ["differential", "both", "neither", "differential mode", "the differential mode", "mode",
                           "common differential"]),
    # lessons-a (issue 28): exercises a step beyond the cell above, in notebooks 07, 08 and 09
    ex.check_held_band_ratio: (dict(angle_degrees=90.0, wheel_fraction=0.5, dt=0.01),
                               [_band(0.01, 0.5, held=True) / _band(0.01, 0.0), 1.7, 1.69],
                               [2.0, math.sqrt(2.0), _band(0.01, 0.5) / _band(0.01, 0.0),
                                _band(0.01, 0.0) / _band(0.01, 0.5, held=True),
                                _band(0.02, 0.5, held=True) / _band(0.02, 0.0)]),
    ex.check_robust_choice: (dict(velocity_meas_std=0.3, velocity_tolerance=0.1),
                             [_worst(ds.IMPROVED_DESIGN.replace(x_max=(0.1, 0.1, 0.002)))],
                             [_worst(ds.IMPROVED_DESIGN.replace(meas_std=(0.3, 0.3, 0.01))),
                              _worst(ds.IMPROVED_DESIGN)]),
    # 4 ms: the 20 ms design's 80 ms is 20 periods, the redesigned one's 88 ms 22 (the guess is wrong here)
    ex.check_stable_delay_periods: (dict(dt=0.004), [_longest_periods(0.004), float(_longest_periods(0.004))],
                                    [_longest_periods(0.02), _longest_periods(0.004) * 0.004,
                                     _longest_periods(0.004) + 1, 4 * 0.02 / 0.004]),
}
# Issue 28: the second step of each chained exercise (lessons' branch), from the formulas, not the checkers.
_TAU, _RATE = KA / KV, TURN_RATIO * 10 / KV  # the motor's time constant; theta's ramp rate at 10 V
_THETA = _RATE * (0.1 - _TAU * (1 - math.exp(-0.1 / _TAU)))  # the integral of _RATE (1 - e^(-t/tau)) over 0.1 s
_SENT = np.array([10.0, -10 / 3])  # [15, -5] V scaled to 10 V
CASES.update({
    ex.check_steady_turn_rate: (dict(top_voltage=9.0, bottom_voltage=3.0), [TURN_RATIO * 12 / KV / 2, 9.3168],
                                [TURN_RATIO * 12 / 2, TURN_RATIO * 12 / KV, TURN_RATIO * 6 / KV / 2, 12 / KV / 2]),
    ex.check_turn_voltages: (dict(turn_rate=2.0), [[KV * 56, KV * 56], (1.288, 1.288)],
                             [[2 * KV, 2 * KV], [KV * 28, KV * 28], [KV * 56, -KV * 56]]),
    ex.check_theta_after_step: (dict(voltage=10.0, seconds=0.1), [_THETA, 0.9454],
                                [_RATE * 0.1, _RATE * (0.1 - _TAU), math.degrees(_THETA)]),
    ex.check_samples_to_band: (dict(kv=0.02, ka=0.003, dt=0.02, band=0.01), [35, 35.0, np.int64(35)],
                               [30, 38, 34, 0.15 * math.log(100)]),
    ex.check_hold_while_turning: (dict(wheel_speed=300.0, turn_rate=0.5), [[KV * 314, -KV * 286], (7.222, -6.578)],
                                  [[KV * 300, -KV * 300], [KV * 300.5, -KV * 299.5], [KV * 307, -KV * 293]]),
    ex.check_continuous_std: (dict(per_sample_std=0.25, dt=0.005), [0.25 * math.sqrt(0.005), 0.017678],
                              [0.25 / math.sqrt(0.005), 0.25 * 0.005, 0.25]),
    ex.check_better_upgrade: (dict(dt=0.02), ["B", " b "], ["A", "both", "C"]),
    ex.check_desaturated_turn_voltage: (dict(wanted=(15.0, -5.0), max_voltage=10.0), [_SENT.sum() / 2, 3.3333],
                                        [2.5, 5.0, (_SENT[0] - _SENT[1]) / 2]),
    ex.check_speed_without_ks_feedforward: (dict(target=100.0, ks=0.3, kv=0.023), [2.0 / 0.023, 86.957],
                                            [100.0, 2.6 / 0.023, 99.7, 2.0]),
    # 12.1: from the module's rate to the motors' speed (the gearing), then to the volts (friction counted)
    ex.check_steer_voltage: (dict(steer_rate_degrees=90.0, ks=0.15, kv=0.0195, gear_ratio=28.0),
                             [0.15 + 0.0195 * 28 * math.pi / 2, 1.0077, 1.01,
                              0.150984 + 0.019497 * 28 * math.pi / 2],  # notebook 12's identified constants
                             [0.0195 * 28 * math.pi / 2, 0.0195 * 28 * math.pi / 2 - 0.15, 0.15 + 0.0195 * 28 * 90,
                              0.15 + 0.0195 * math.pi / 2 / 28, 0.15 + 0.0195 * math.pi / 2,
                              0.15 + 0.0195 * 14 * math.pi / 2, 28 * math.pi / 2, 20.0, 2.0, 0.15]),
    # 12.2: two questions, two words: the mode the +6 V / -6 V test identifies, and the mode that moves the robot
    ex.check_sysid_and_drive_modes: (dict(v_top=6.0, v_bottom=-6.0),
                                     [("differential", "differential"), ["Differential mode", "the differential"],
                                      "differential, differential"],
                                     [("common", "differential"), ("differential", "common"), ("common", "common"),
                                      "differential", ("differential",), ("differential", "both")]),
})
IDS = [check.__name__ for check in CASES]


def words(expected) -> list[str] | None:
    """The words of an answer that is a word (11.2's mode) or a tuple of words (12.2's two modes), else None."""
    if isinstance(expected, str):
        return [expected]
    if isinstance(expected, tuple) and expected and all(isinstance(word, str) for word in expected):
        return list(expected)
    return None


def test_every_checker_has_cases():
    assert {name for name in dir(ex) if name.startswith("check_")} == set(IDS)


@pytest.mark.parametrize("check", CASES, ids=IDS)
def test_right_answers_are_correct(check):
    parameters, right, _ = CASES[check]
    unanswered = check(None, **parameters)
    assert unanswered.correct is None and str(unanswered).startswith("Not answered yet")
    for answer in right:
        verdict = check(answer, **parameters)
        assert verdict.correct is True and verdict.message.startswith("Correct"), (answer, verdict.message)


@pytest.mark.parametrize("check", CASES, ids=IDS)
def test_wrong_methods_are_not_yet_and_never_show_the_answer(check):
    parameters, _, wrong = CASES[check]
    expected = answer_key(check, **parameters)
    for answer in wrong:
        verdict = check(answer, **parameters)
        assert verdict.correct is False and verdict.message.startswith("Not yet: "), (answer, verdict.message)
        if words(expected):  # words: the message may name both choices, never which is right
            for word in words(expected):
                assert f"is {word}" not in verdict.message.lower(), (answer, verdict.message)
        elif expected is not None:
            leaked = printed_matches(verdict.message, expected)
            assert not leaked, f"{answer!r}: {verdict.message!r} shows the expected value ({leaked})"


TWO_DIGITS = (ex.check_held_band_ratio,)  # a ratio of whole numbers of samples: 2 significant digits are right


@pytest.mark.parametrize("check", [c for c in CASES if isinstance(answer_key(c, **CASES[c][0]), float)
                                   and c is not ex.check_settling_time],  # a whole number of samples
                         ids=lambda c: c.__name__)
def test_rounded_too_far_is_close_not_wrong(check):
    parameters = CASES[check][0]
    expected = answer_key(check, **parameters)
    rounded = float(f"{expected:.2g}")
    if check in TWO_DIGITS:  # its two digits are right; 0.2 % off is the right idea, not quite all the digits
        rounded = expected * (1 + 2e-3)
    elif math.isclose(rounded, expected, rel_tol=3e-3):
        rounded = float(f"{expected:.3g}") * (1 + 2e-3)  # a right idea, not quite all the digits
    verdict = check(rounded, **parameters)
    assert verdict.correct is False and verdict.message.startswith("Close: "), (rounded, verdict.message)
    assert not printed_matches(verdict.message.replace(str(rounded), "").replace(f"{rounded:.4f}", ""), expected)


def test_unit_slips_get_a_hint_each():
    assert "milliseconds" in ex.check_time_constant(150.0, kv=0.02, ka=0.003).message
    assert "rpm" in ex.check_free_speed(9 / KV * 60 / (2 * math.pi), voltage=9.0).message
    assert "degrees" in ex.check_turn_rate(math.degrees(TURN_RATIO * 40), v_top=120.0, v_bottom=-40.0).message
    assert "radians" in ex.check_optimized_state((math.radians(55), -1.8)).message


def test_shapes_and_entries_in_words():
    wrong_shape = ex.check_hold_voltage(6.9, speed=300.0).message
    assert "a list of 2 numbers" in wrong_shape and "one number" in wrong_shape and "()" not in wrong_shape
    entry = ex.check_hold_voltage([6.9, -7.0], speed=300.0).message
    assert "second number (V_bottom)" in entry and "(1,)" not in entry
    matrix = ex.check_a_matrix([[-10, 0, 0], [0, -10, 0], [0.025, 0.05, 0]]).message
    assert "row 3, column 2" in matrix


def test_one_voice():
    messages = [check(answer, **CASES[check][0]).message for check in CASES for answer in
                (None, "text", *CASES[check][1][:1], *CASES[check][2])]
    assert all(re.match(r"(Correct|Close|Not yet|Not answered yet): |(Correct|Not yet)\. ", m) for m in messages), \
        [m for m in messages if not re.match(r"(Correct|Close|Not yet|Not answered yet)[:.] ", m)]


def test_invalid_design_is_feedback_not_a_crash():
    verdict = ex.check_faster_theta((0.1, 0.1, -1.0))
    assert verdict.correct is False and "x_max must hold only positive" in str(verdict)


def test_a_design_that_saturates_or_leaves_theta_alone_is_never_correct():
    assert "more than the motors have" in ex.check_faster_theta((math.inf, math.inf, 0.01)).message
    for x_max in ((0.1, 0.1, math.inf), (math.inf,) * 3):
        assert "never controlled" in ex.check_faster_theta(x_max).message


def test_unknown_parameter_is_feedback():
    """The parameters are the notebook's, not the student's: the verdict says so (not "Not yet")."""
    verdict = ex.check_free_speed(1.0, volts=9.0)
    assert verdict.correct is False and verdict.message.startswith("That cannot be checked")
    assert "volts" in verdict.message and "check the checker's parameters" in verdict.message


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


# No answer printed before its exercise ------------------------------------------------------

NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w.]*\d)")  # not in "0.10.2"
# A copy can also be a unit slip away: the same value printed in ms, rpm or degrees.
SCALES = (1.0, 1000.0, 0.001, 60 / (2 * math.pi), 2 * math.pi / 60, 180 / math.pi, math.pi / 180)


def printed_matches(text: str, expected) -> list[str]:
    """The numbers in ``text`` that a student could copy for ``expected``: within the checkers' 0.1 %
    (in any of SCALES: at least three significant digits when scaled), or ``expected`` rounded to the
    decimals shown, with at least three significant digits. For a list, the numbers that match one
    of its entries other than 0 and 1."""
    values = {abs(float(v)) for v in np.ravel(np.asarray(expected, float))} - {0.0, 1.0}
    found = []
    for token in NUMBER.findall(text):
        printed = abs(float(token))
        significant = len(token.lstrip("-").split("e")[0].replace(".", "").lstrip("0"))
        if printed == 0 or significant < 2:
            continue
        decimals = len(token.split("e")[0].partition(".")[2])
        for value in values:
            rounded = ("e" not in token and significant >= 3
                       and abs(round(value, decimals) - printed) < 1e-9 * max(1, printed))
            scaled = significant >= 3 and any(math.isclose(printed, value * s, rel_tol=1e-3) for s in SCALES[1:])
            if math.isclose(printed, value, rel_tol=1e-3) or rounded or scaled:
                found.append(token)
    return found


def test_printed_matches_finds_roundings_and_unit_slips():
    assert printed_matches("time constant ka/kv = 43.48 ms", KA / KV)
    assert printed_matches("turn rate 18.634 rad/s", TURN_RATIO * 12 / KV)
    assert printed_matches("= 18.63 rad/s", TURN_RATIO * 12 / KV)
    assert not printed_matches("rank 2, 1.0, 0.5 and 7", 0.46)
    assert not printed_matches("control 0.10.2, 1.6 %", 0.1) and printed_matches("took 0.10 s", 0.1)


def notebook_exercises():
    """(notebook, checker name, parameters, text of every output printed before its checker cell)."""
    found = []
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        printed = []
        for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
            if cell["cell_type"] != "code" or "setup" in cell["metadata"].get("tags", []):  # versions
                continue
            source = "".join(line for line in cell["source"] if not line.startswith("%"))  # no magics
            for node in ast.walk(ast.parse(source)):
                if isinstance(node, ast.Call) and getattr(node.func, "attr", "").startswith("check_"):
                    parameters = {k.arg: ast.literal_eval(k.value) for k in node.keywords}
                    found.append((path.stem, node.func.attr, parameters, "\n".join(printed)))
            for output in cell.get("outputs", []):
                text = output.get("text") or output.get("data", {}).get("text/plain", "")
                printed.append("".join(text))
    return found


EXERCISES = notebook_exercises()


def test_every_checker_is_used_in_a_notebook():
    assert {name for _, name, _, _ in EXERCISES} == set(IDS)


@pytest.mark.parametrize("notebook, name, parameters, printed", EXERCISES,
                         ids=[f"{nb}-{name}" for nb, name, _, _ in EXERCISES])
def test_no_answer_is_printed_before_its_exercise(notebook, name, parameters, printed):
    expected = answer_key(getattr(ex, name), **parameters)
    if expected is None:  # a range of right answers: the checker judges a design, not a number
        assert name == "check_faster_theta"
        return
    if words(expected):
        return  # one of two named modes: both names are printed everywhere; the question asks for a reason
    if np.ndim(expected) == 0 and float(expected).is_integer() and abs(expected) <= 10:
        return  # a small whole number (a rank) is printed everywhere; the question asks for a prediction
    values = {abs(float(v)) for v in np.ravel(expected)} - {0.0, 1.0}
    copied = {v for v in values if printed_matches(printed, v)}
    assert copied != values, f"{notebook}: the answer of {name} ({expected}) is printed before it"


def test_every_solution_is_collapsed_behind_a_one_line_marker():
    # Issue 20: studying from the clone spoils nothing; JupyterLab shows a collapsed cell's first line.
    solutions = [(path.stem, cell) for path in sorted(NOTEBOOKS.glob("*.ipynb"))
                 for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]
                 if "solution" in cell["metadata"].get("tags", [])]
    assert len(solutions) >= len(IDS)
    for notebook, cell in solutions:
        assert cell["metadata"].get("jupyter", {}).get("source_hidden") is True, (notebook, cell["id"])
        assert "".join(cell["source"]).splitlines()[0] == "# solution: click to show", (notebook, cell["id"])


PRINTED_LIST = re.compile(r"\[\[?[-\d.,\s\[\]e+]*\]\]?")


@pytest.mark.parametrize("notebook, name, parameters, printed", EXERCISES,
                         ids=[f"{nb}-{name}" for nb, name, _, _ in EXERCISES])
def test_no_printed_number_passes_its_checker(notebook, name, parameters, printed):
    # The student's copy-and-paste attack: every number (or list of the right size) printed before the
    # exercise, tried as the answer. For 04.2's range, the tolerances its table prints.
    check = getattr(ex, name)
    expected = answer_key(check, **parameters)
    if words(expected):
        return  # one of two named modes, both printed everywhere: the question asks for a reason
    if name == "check_faster_theta":
        tries = [(v, v, 0.01) for v in (0.1, 0.3, 1.0, 3.0, 10.0)]
    elif np.ndim(expected) == 0:
        if float(expected).is_integer() and abs(expected) <= 10:
            return  # a rank: a small whole number a student can guess, printed everywhere
        # Only numbers within half the answer's size can pass (every checker's tolerance is far smaller):
        # the others are not worth a slow checker's time.
        tries = sorted({float(token) for token in NUMBER.findall(printed)
                        if abs(float(token) - expected) <= 0.5 * abs(expected)})
    else:
        tries = []
        for match in PRINTED_LIST.finditer(printed):
            try:
                array = np.array(ast.literal_eval(match.group()), float)
            except (ValueError, SyntaxError):
                continue
            if array.size == np.size(expected):
                tries.append(array.reshape(np.shape(expected)))
    passing = [t for t in tries if check(t, **parameters).correct]
    assert not passing, f"{notebook}: {name} accepts {passing[:3]}, printed before it"


# --- No NaN in, no NaN out; nothing escapes a checker (issue 27) -----------------------------------------

def checkers():
    return [getattr(ex, name) for name in sorted(dir(ex)) if name.startswith("check_")]


def numeric_parameters():
    """(checker, parameter, annotation) for every parameter of every checker."""
    import inspect
    return [(checker, name, parameter.annotation) for checker in checkers()
            for name, parameter in inspect.signature(checker).parameters.items() if name != "answer"]


def test_check_sysid_mode_refuses_a_nan_voltage():
    """It answered "Correct" (nan * -5 > 0 is False: "differential")."""
    for v_top, v_bottom in ((math.nan, -5.0), (-5.0, math.nan), (math.inf, -5.0), (1j, -5.0), (True, -5.0)):
        verdict = ex.check_sysid_mode("differential", v_top=v_top, v_bottom=v_bottom)
        assert verdict.correct is False and verdict.message.startswith("That cannot be checked"), verdict
        assert "v_top" in verdict.message or "v_bottom" in verdict.message, verdict
    tiny = ex.check_sysid_mode("common", v_top=1e-200, v_bottom=1e-200)  # the product underflows to 0
    assert tiny.correct is True, tiny


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 1j, complex(1, 0), np.complex128(2), "1.0", None,
                                 True, [1.0], 10**400],
                         ids=["nan", "inf", "-inf", "1j", "complex", "complex128", "str", "None", "True", "list",
                              "huge"])
def test_every_checker_refuses_a_parameter_that_is_no_finite_real_number(bad):
    for checker, name, annotation in numeric_parameters():
        if annotation not in ("float", "int") or (annotation == "int" and isinstance(bad, int) and bad > 1):
            continue  # a huge integer is a seed like any other (numpy takes it)
        verdict = checker(1.0, **{name: bad})
        assert isinstance(verdict, ex.Feedback) and verdict.correct is False, (checker.__name__, name, verdict)
        assert verdict.message.startswith("That cannot be checked"), (checker.__name__, name, verdict)
        assert name in verdict.message, (checker.__name__, name, verdict)


def test_a_tuple_parameter_must_be_finite_real_numbers():
    for wanted in ((math.nan, 1.0), (1j, 1.0), "ab", (math.inf, 0.0)):
        verdict = ex.check_desaturated([1.0, 2.0], wanted=wanted)
        assert verdict.message.startswith("That cannot be checked") and "wanted" in verdict.message, verdict


class Hostile:
    """An answer whose conversions raise what no checker expects."""

    def __float__(self):
        raise RuntimeError("no float here")

    def __array__(self, *args, **kwargs):
        raise RuntimeError("no array here")

    def __len__(self):
        raise RuntimeError("no length here")

    def __iter__(self):
        raise RuntimeError("no items here")


class HostileReal(Hostile):
    pass


import numbers  # noqa: E402

numbers.Real.register(HostileReal)  # passes the isinstance check, then float() raises


HOSTILE_ANSWERS = [Hostile(), HostileReal(), complex(1, 1), np.complex128(1), [1j, 2, 3], math.nan, [math.nan] * 3,
                   np.full((3, 3), np.nan)]


@pytest.mark.parametrize("answer", HOSTILE_ANSWERS)
def test_no_answer_escapes_a_number_or_an_array_checker(answer):
    for checker in (ex.check_free_speed, ex.check_a_matrix, ex.check_desaturated, ex.check_sysid_mode):
        verdict = checker(answer)
        assert isinstance(verdict, ex.Feedback), checker.__name__
        assert verdict.correct is False, (checker.__name__, verdict)


@pytest.mark.slow  # every checker (some simulate or solve LPs), 5 s per answer
@pytest.mark.parametrize("answer", HOSTILE_ANSWERS)
def test_no_answer_escapes_a_checker(answer):
    for checker in checkers():
        verdict = checker(answer)
        assert isinstance(verdict, ex.Feedback), checker.__name__
        assert verdict.correct is False, (checker.__name__, verdict)


def test_a_huge_broadcast_answer_is_refused_without_a_copy():
    """A (1e5, 1e5) broadcast view is 75 GiB once copied: MemoryError escaped check_a_matrix."""
    huge = np.broadcast_to(0.0, (10**5, 10**5))
    for checker in (ex.check_a_matrix, ex.check_pseudoinverse, ex.check_discrete_eigenvalues, ex.check_hold_voltage):
        verdict = checker(huge)
        assert verdict.correct is False and "you gave a list of 100000 rows" in verdict.message, verdict


def test_check_settling_time_is_bounded_before_it_builds_the_run():
    """seconds=1e9 built a 1 TiB reference before anything checked it."""
    for seconds in (1e9, 1e300, math.inf, 0.0, -1.0):
        verdict = ex.check_settling_time(1.0, seconds=seconds)
        assert verdict.correct is False and verdict.message.startswith("That cannot be checked"), verdict
        assert "seconds" in verdict.message, verdict


def test_a_parameter_that_the_computation_refuses_names_the_parameter_not_an_internal_one():
    verdict = ex.check_settling_time(1.0, velocity_tolerance=-1.0)
    assert verdict.message.startswith("That cannot be checked with velocity_tolerance = -1.0"), verdict
    verdict = ex.check_quasistatic_kv(1.0, team="no such team")
    assert "team must be one of" in verdict.message, verdict
    verdict = ex.check_delay_radius(0.5, delay_steps=10**400)
    assert "delay_steps = a huge integer" in verdict.message, verdict


def test_a_number_in_a_0d_array_is_one_number():
    """Student walkthrough: ds.loop_radii returns a 0-d array, and 09.1's right answer taken from it was
    "Not yet: the answer is one number; you gave ndarray"."""
    right = ds.loop_radii(ds.ModuleConstants(), ds.IMPROVED_DESIGN, measurement_age_steps=4)
    assert isinstance(right, np.ndarray) and right.shape == ()
    assert ex.check_delay_radius(right, delay_steps=4).correct is True
    for junk in (np.array(True), np.array("0.98"), np.array(1j), np.array([0.98])):
        verdict = ex.check_delay_radius(junk, delay_steps=4)
        assert verdict.correct is False and verdict.message.startswith("Not yet: the answer is"), (junk, verdict)


def test_the_on_time_radius_is_named_as_such_not_as_one_period_late():
    """Student walkthrough: 0.9270 (no delay) was told "That is the radius one period late" (0.9295), the
    nearest match within 0.3 %; each now gets its own hint."""
    on_time, late = _radius(0.0), _radius(0.02)
    assert "on time" in ex.check_delay_radius(on_time, delay_steps=4).message
    assert "one period late" in ex.check_delay_radius(late, delay_steps=4).message
    aware = ds.delayed_loop_radius(ds.plant_model(), ds.IMPROVED_DESIGN.replace(delay_aware_estimate=True), 0.08)
    assert "delay-aware estimate" in ex.check_delay_radius(float(aware), delay_steps=4).message  # third walkthrough


def test_the_notebooks_own_module_kv_is_named_not_blamed_on_the_friction():
    """Third walkthrough: 11.1 given the K_v notebook 11 printed for its own module (0.1445 V/(rot/s)) was told
    "V / v counts the friction's volts too", a method the student had not used."""
    verdict = ex.check_quasistatic_kv(0.1445, team="another team")
    assert verdict.correct is False and "notebook 11 fitted" in verdict.message, verdict
    assert "friction" in ex.check_quasistatic_kv(0.1300, team="another team").message  # V / v stays its own hint


# --- Issue 28: the checkers' edges; issue 29: no verdict or public call hands out the answer ---------------

def shown_in(message: str, value: float) -> list[str]:
    """The numbers in ``message`` that are ``value`` rounded to the digits they show: 2 significant digits
    or more (1 for a whole number such as a rank), so 0.1225 and 391.3043 both show 0.12252 and 391.30435."""
    value, found = abs(float(value)), []
    for token in NUMBER.findall(message):
        digits = token.lstrip("-").split("e")[0]
        significant = len(digits.replace(".", "").lstrip("0")) if "." in digits else len(digits.strip("0"))
        if significant < (1 if value.is_integer() else 2):
            continue
        decimals = len(digits.partition(".")[2])
        exponent = int(token.split("e")[1]) if "e" in token else 0
        half_unit = 0.5 * 10.0 ** (exponent - decimals)
        if abs(abs(float(token)) - value) <= half_unit * (1 + 1e-9):
            found.append(token)
    return found


def test_shown_in_finds_a_value_at_any_precision_and_nothing_else():
    assert shown_in("Correct: 0.1225 V/(rot/s).", 0.12252211) == ["0.1225"]
    assert shown_in("Correct: 391.3043 rad/s", 391.304347826) and shown_in("it is 5.1 s", 5.08)
    assert shown_in("Correct: 5.08 s", 5.08) and shown_in("rank 2.", 2) and shown_in("-0.79 and", 0.7945)
    assert not shown_in("eq. 12 and 5.18 s, 25.08", 5.08) and not shown_in("eq. 12", 2)
    assert not shown_in("a 30 degree turn", 55.0) and not shown_in("5 V", 5.08)


@pytest.mark.parametrize("check", CASES, ids=IDS)
def test_a_correct_verdict_never_shows_the_expected_value(check):
    """Issue 29: after Run All every Try-it slide shows its stored verdict; 15 of 23 said "Correct: <answer>"."""
    parameters, right, _ = CASES[check]
    expected = answer_key(check, **parameters)
    answers = [expected] if expected is not None else right
    for answer in answers:
        verdict = check(answer, **parameters)
        assert verdict.correct is True, (answer, verdict.message)
        if words(expected):
            for word in words(expected):
                assert word not in verdict.message.lower(), verdict.message
        elif expected is not None:
            for value in {abs(float(v)) for v in np.ravel(expected)} - {0.0, 1.0}:
                assert not shown_in(verdict.message, value), (value, verdict.message)


def test_no_checker_carries_its_answer():
    """Issue 29: ``check_x.expected(...)`` returned the answer to anyone; no public attribute does now."""
    for check in CASES:
        assert not hasattr(check, "expected"), check.__name__
        public = [name for name in dir(check) if not name.startswith("_")]
        assert public == [], (check.__name__, public)
    import importlib
    import pkgutil
    for info in pkgutil.iter_modules(ex.__path__):
        module = importlib.import_module(f"{ex.__name__}.{info.name}")
        assert not [name for name in dir(module) if "expected" in name.lower() and not name.startswith("_")]


def test_three_significant_digits_always_pass_and_two_are_close():
    """Rounding to 3 significant figures passed or failed depending on the digits (0.5 % for a leading 1,
    0.05 % for a leading 9, against the 0.1 % tolerance)."""
    from diffswerve_lite.exercises.feedback import number_feedback
    rng = np.random.default_rng(28)
    values = np.concatenate([10.0 ** rng.uniform(-5, 5, 400) * rng.choice([-1, 1], 400),
                             [1.0049, 1.0051, 1.2049, 9.995, 0.12252, 391.304, 1.5e-4, 100.4, 0.001005]])
    for expected in values:
        for digits in (3, 4, 5, 6):
            rounded = float(f"{expected:.{digits}g}")
            verdict = number_feedback(rounded, float(expected), "why", "hint")
            assert verdict.correct is True, (expected, digits, rounded, verdict.message)
        two = float(f"{expected:.2g}")
        if not math.isclose(two, expected, rel_tol=1e-3) and float(f"{expected:.3g}") != two:
            verdict = number_feedback(two, float(expected), "why", "hint")
            assert verdict.message.startswith("Close: "), (expected, two, verdict.message)
    for kv in (0.011, 0.0125, 0.0199, 0.023, 0.0301, 0.095):  # and through a checker, at many parameters
        expected = 9.0 / kv
        assert ex.check_free_speed(float(f"{expected:.3g}"), voltage=9.0, kv=kv).correct is True, kv


def test_arrays_rounded_to_three_significant_digits_pass():
    verdict = ex.check_discrete_eigenvalues([1.0, 0.795, 0.795], dt=0.01)  # 0.79453: 0.06 %
    assert verdict.correct is True, verdict
    assert ex.check_pseudoinverse([[0.00123, 0, 0], [0, 0.00123, 0]], ka=0.0012345).correct is True  # 0.4 %
    assert ex.check_pseudoinverse([[0.00124, 0, 0], [0, 0.00124, 0]], ka=0.0012345).message.startswith("Close")


def test_quasistatic_kv_from_the_last_point_is_not_yet_with_a_hint():
    """Notebook 11's first exercise: the last point's V / v (6 % high: it counts K_s) was "Close: right idea"."""
    tests = dict(ramp_rate=0.5, quasistatic_seconds=6.0, step_voltage=6.0, dynamic_seconds=1.0, velocity_period=0.01)
    log = ds.sysid.example_recording("another team", "common", **tests)  # as the notebook builds it
    test, t, V, v = next(run for run in ds.sysid.channels(log)["common"] if run[0] == "quasistatic-forward")
    ramp_v, ramp_V, _ = ds.sysid.prepare(t, V, v, test)
    assert ex.check_quasistatic_kv(float(np.polyfit(ramp_v, ramp_V, 1)[0]), team="another team").correct is True
    for wrong in (ramp_V[-1] / ramp_v[-1], np.mean(ramp_V) / np.mean(ramp_v), np.median(ramp_V / ramp_v)):
        verdict = ex.check_quasistatic_kv(float(wrong), team="another team")
        assert verdict.correct is False and verdict.message.startswith("Not yet: "), (wrong, verdict.message)
        assert "Hint: " in verdict.message and "K_s" in verdict.message, verdict.message
    fit = float(np.polyfit(ramp_v, ramp_V, 1)[0])
    assert ex.check_quasistatic_kv(float(f"{fit:.3g}"), team="another team").correct is True
    assert ex.check_quasistatic_kv(float(f"{fit:.2g}"), team="another team").message.startswith("Close: ")


def test_quasistatic_kv_with_an_unknown_team_is_feedback_naming_team_and_the_choices():
    for team in ("my team", "", "Another Team"):
        verdict = ex.check_quasistatic_kv(1.0, team=team)
        assert isinstance(verdict, ex.Feedback) and verdict.correct is False, verdict
        assert "team must be one of ['another team']" in verdict.message, verdict
    assert "team must be a string" in ex.check_quasistatic_kv(1.0, team=3).message


def test_eigenvalues_as_complex_numbers_are_right_if_real():
    """np.linalg.eigvals of a matrix with complex poles returns complex128: 02.2 refused such a list."""
    expected = np.sort(np.linalg.eigvals(ds.discretize(ds.plant_model(), 0.01).A).real)[::-1]
    for answer in (expected.astype(complex), list(expected.astype(complex)), np.array(expected, np.complex64)):
        assert ex.check_discrete_eigenvalues(answer, dt=0.01).correct is True, answer
    assert ex.check_discrete_eigenvalues(expected + 0.01j, dt=0.01).correct is False


def test_optimized_state_refuses_the_answer_that_forgets_the_current_angle():
    """07.3: optimizing from 0 degrees instead of the module's angle. Where the two differ it is Not yet."""
    parameters = dict(goal_degrees=-60.0, speed=1.8, current_degrees=150.0)  # right: (120, -1.8); from 0: (-60, 1.8)
    assert ex.check_optimized_state((120.0, -1.8), **parameters).correct is True
    for forgot in ((-60.0, 1.8), (300.0, 1.8)):
        verdict = ex.check_optimized_state(forgot, **parameters)
        assert verdict.correct is False and "pointing at 0 degrees" in verdict.message, verdict
    parameters = dict(goal_degrees=-125.0, speed=1.8, current_degrees=25.0)  # notebook 07's: both give (55, -1.8)
    assert ex.check_optimized_state((55.0, -1.8), **parameters).correct is True


def test_the_notebooks_optimized_state_exercise_needs_the_current_angle():
    """07.3 asked goal -125, current 25 degrees, where forgetting the current angle gave the right answer
    (this test failed on it); it now asks goal -60, current 150."""
    from diffswerve_lite.turning import optimize_module_state
    found = [p for _, name, p, _ in EXERCISES if name == "check_optimized_state"]
    assert found
    for parameters in found:
        right = optimize_module_state(math.radians(parameters["goal_degrees"]), parameters["speed"],
                                      math.radians(parameters["current_degrees"]))
        forgot = optimize_module_state(math.radians(parameters["goal_degrees"]), parameters["speed"], 0.0)
        assert ex.check_optimized_state((math.degrees(forgot[0]), forgot[1]), **parameters).correct is False
        assert ex.check_optimized_state((math.degrees(right[0]), right[1]), **parameters).correct is True


def test_settling_time_is_the_seeds_own_run_and_the_estimates_get_their_hint():
    """06.1 (student review): the window was 200 seeds' spread, so 4 tau = 5.28 s, computed without a simulation,
    was Correct. Now right is the asked seed's own run to half a sample; each estimate and another seed's run
    gets its own hint; junk gets a clear message."""
    parameters = dict(velocity_tolerance=0.3, seed=1, seconds=20.0)
    design = ds.PAPER_DESIGN.replace(x_max=(0.3, 0.3, 0.01))
    tau = max(t for t in design.lqr(ds.plant_model()).time_constants if math.isfinite(t))
    own, dt = _settling(1), design.dt
    assert ex.check_settling_time(own, **parameters).correct is True
    assert ex.check_settling_time(round(own, 2), **parameters).correct is True
    for beyond in (own - dt, own + dt):  # one sample off: another run, not this one
        assert ex.check_settling_time(beyond, **parameters).correct is False
    hints = {4 * tau: "4 time constants is an estimate", round(4 * tau, 2): "1.8 % band",
             tau * math.log(50): "times ln 50 is an estimate", round(tau * math.log(50), 2): "simulated value",
             _settling(3): "another seed", math.inf: "the run ended before theta settled"}
    for answer, words in hints.items():
        message = ex.check_settling_time(answer, **parameters).message
        assert message.startswith("Not yet: ") and words in message, (answer, message)
    assert ex.check_settling_time(float("inf"), **parameters).message.startswith("Not yet: inf means")
    for junk in ("5.1 s", [5.1], math.nan, True, 1j, object()):
        verdict = ex.check_settling_time(junk, **parameters)
        assert verdict.correct is False and verdict.message.startswith("Not yet: the answer is"), (junk, verdict)
    # another seed asked: its own run is right, seed 1's is not (unless the two settle on the same sample)
    other = dict(parameters, seed=3)
    assert ex.check_settling_time(_settling(3), **other).correct is True
    assert ex.check_settling_time(own, **other).correct is False


def test_steer_voltage_names_each_wrong_step_and_refuses_junk():
    """12.1 (issue 28): each typical slip gets its own hint; junk gets a clear message, never a traceback."""
    parameters = dict(steer_rate_degrees=90.0, ks=0.15, kv=0.0195, gear_ratio=28.0)
    speed = 28 * math.pi / 2  # motor rad/s for 90 deg/s of steering
    hints = {0.0195 * speed: "leaves friction out", 0.15 + 0.0195 * 28 * 90: "degrees per second",
             0.15 + 0.0195 * math.pi / 2 / 28: "divides by the gearing", 0.15 + 0.0195 * 14 * math.pi / 2: "mean",
             speed: "motor speed", 20.0: "battery", -(0.15 + 0.0195 * speed): "sign"}
    for answer, words in hints.items():
        message = ex.check_steer_voltage(answer, **parameters).message
        assert message.startswith("Not yet: ") and words in message, (answer, message)
    for junk in ("1.0 V", [1.0, 1.0], math.nan, math.inf, True, 1j, {"V": 1.0}, object()):
        verdict = ex.check_steer_voltage(junk, **parameters)
        assert verdict.correct is False and verdict.message.startswith("Not yet: the answer is"), (junk, verdict)
    # a rate whose right answer is beyond 12 V itself is judged, not refused by the battery's limit
    fast = dict(parameters, steer_rate_degrees=2000.0)
    assert ex.check_steer_voltage(0.15 + 0.0195 * 28 * math.radians(2000.0), **fast).correct is True


def test_a_mode_is_named_in_any_case_with_or_without_an_article_and_the_word_mode():
    """11.2 and 12.2 (student review): "differential mode", "the differential mode" and "Differential" were
    Not yet where the right answer is the differential mode."""
    for parameters, right, wrong in ((dict(v_top=6.0, v_bottom=-6.0), "differential", "common"),
                                     (dict(v_top=-5.0, v_bottom=-5.0), "common", "differential")):
        for form in ("{}", "{} mode", "the {} mode", "The {} Mode", "{}-mode", "a {} mode.", " {} ", "the '{}' mode",
                     '"{}"', "`{}` mode's"):
            verdict = ex.check_sysid_mode(form.format(right.capitalize()), **parameters)
            assert verdict.correct is True, (form, verdict)
            verdict = ex.check_sysid_mode(form.format(wrong), **parameters)
            assert verdict.correct is False and verdict.message.startswith("Not yet: split"), (form, verdict)
        for junk in ("the mode", "mode", f"{right} or {wrong}", f"not {right}", f"{right}al", "", 3):
            verdict = ex.check_sysid_mode(junk, **parameters)
            assert verdict.correct is False and "one of two words" in verdict.message, (junk, verdict)


def test_both_questions_of_12_2_are_checked_and_the_wrong_part_is_named():
    """12.2 (student review) asks which mode the +6 V / -6 V test identifies and which mode moves the robot; the
    checker checked only the first. Now each part is checked, and a wrong one is named without its value."""
    parameters = dict(v_top=6.0, v_bottom=-6.0)
    assert ex.check_sysid_and_drive_modes(("differential", "differential"), **parameters).correct is True
    first = ex.check_sysid_and_drive_modes(("common", "differential"), **parameters).message
    assert first.startswith("Not yet: the second part") and "the first part (the mode this test identifies) is not" \
        in first, first
    second = ex.check_sysid_and_drive_modes(("differential", "common"), **parameters).message
    assert second.startswith("Not yet: the first part") and "the second part (the mode that moves the robot) is not" \
        in second, second
    assert "neither part" in ex.check_sysid_and_drive_modes(("common", "common"), **parameters).message
    one = ex.check_sysid_and_drive_modes("differential", **parameters).message
    assert one.startswith("Not yet: the exercise asks two questions") and "answers one of them" in one, one
    for message in (first, second, one):
        assert "is differential" not in message.lower() and "is the differential" not in message.lower(), message
    # a common-mode test: the two answers differ, so the parts the other way round are named as such
    common = dict(v_top=5.0, v_bottom=5.0)
    assert ex.check_sysid_and_drive_modes(("common", "differential"), **common).correct is True
    swapped = ex.check_sysid_and_drive_modes(("differential", "common"), **common).message
    assert "other way round" in swapped, swapped
    # the notebook asks both questions and passes both to the checker
    found = [p for notebook, name, p, _ in EXERCISES if name == "check_sysid_and_drive_modes"]
    assert found == [parameters], found


def test_held_band_ratio_to_two_significant_digits_is_right_and_no_wrong_method_is():
    """07.4 (student review): 1.7 was "Close: rounded too far". The ratio is of two whole numbers of 10 ms
    samples, so one sample more or less on either moves it in its second digit: two digits are right, as long
    as no wrong method rounds to them too, and a wrong method rounded to two digits still gets its hint."""
    from diffswerve_lite.exercises.feedback import number_feedback
    parameters = dict(angle_degrees=90.0, wheel_fraction=0.5, dt=0.01)
    held, rest = _band(0.01, 0.5, held=True), _band(0.01, 0.0)
    ratio = held / rest
    for answer in (ratio, float(f"{ratio:.2g}"), float(f"{ratio:.3g}"), round(ratio, 4)):
        assert ex.check_held_band_ratio(answer, **parameters).correct is True, answer
    samples = round(held / 0.01), round(rest / 0.01)
    for held_samples, rest_samples in ((samples[0] - 1, samples[1]), (samples[0] + 1, samples[1]),
                                       (samples[0], samples[1] - 1), (samples[0], samples[1] + 1)):
        off = held_samples / rest_samples  # one sample more or less: another computation
        for answer in (off, float(f"{off:.2g}")):
            assert ex.check_held_band_ratio(answer, **parameters).correct is False, (held_samples, rest_samples)
    constants = ds.ModuleConstants()
    exact = (ds.time_optimal_turn(constants, 0.01, math.pi / 2, wheel_speed=0.5 * constants.free_speed(),
                                  hold_wheel_speed=True).time / ds.time_optimal_turn(constants, 0.01, math.pi / 2).time)
    for wrong, words in ((exact, "exact limits"), (math.sqrt(2.0), "acceleration alone"), (2.0, "ratio of the volts"),
                         (1 / ratio, "upside down")):
        for answer in (wrong, float(f"{wrong:.2g}")):
            message = ex.check_held_band_ratio(answer, **parameters).message
            assert message.startswith("Not yet: ") and words in message, (answer, message)
    assert ex.check_held_band_ratio(float(f"{ratio:.1g}"), **parameters).correct is False  # 2: the volts' ratio
    # two digits that a wrong method rounds to as well are no verdict on the method: Close, not Correct
    verdict = number_feedback(1.7, 1.6923, "why", "hint", min_digits=2, wrong=[(1.71, "a wrong method")])
    assert verdict.message.startswith("Close: "), verdict
    assert number_feedback(1.7, 1.6923, "why", "hint").message.startswith("Close: ")  # elsewhere: 3 digits


def test_a_zero_parameter_is_a_parameter_message_naming_it_never_a_division_by_zero():
    """Student review: check_steer_voltage(gear_ratio=0) said "Not yet: that cannot be checked (float division by
    zero)", blaming the answer; kv=0 and dt=0 elsewhere said "ZeroDivisionError: float division by zero"."""
    import inspect
    for checker in checkers():
        answers = [1.0, *CASES[checker][1][:1]]
        for name, parameter in inspect.signature(checker).parameters.items():
            if name == "answer" or parameter.annotation != "float":
                continue
            for answer in answers:
                message = checker(answer, **{name: 0.0}).message
                assert "division by zero" not in message and "ZeroDivision" not in message, (checker.__name__, name,
                                                                                              message)
                assert not message.startswith("Not yet: that cannot be checked"), (checker.__name__, name, message)
                if message.startswith("That cannot be checked"):
                    assert name in message, (checker.__name__, name, message)
    for answer in (1.0, 0.15, 0.0):
        verdict = ex.check_steer_voltage(answer, gear_ratio=0.0)
        assert verdict.correct is False and verdict.message.startswith("That cannot be checked: gear_ratio must not "
                                                                       "be 0"), verdict
    assert "v_bottom must not be 0 V" in ex.check_sysid_mode("common", v_top=5.0, v_bottom=0.0).message


def test_both_motors_at_0_volts_gets_its_own_message():
    """Student review: [0, 0] got "the first number (V_top) is off (2 numbers are off in all)"."""
    for checker in (ex.check_hold_voltage, ex.check_turn_voltages, ex.check_hold_while_turning):
        for answer in ([0, 0], (0.0, 0.0), np.zeros(2)):
            message = checker(answer, **CASES[checker][0]).message
            assert message.startswith("Not yet: 0 V on both motors is no command") and "Hint: " in message, message
    assert "throws the command away" in ex.check_desaturated([0.0, 0.0], **CASES[ex.check_desaturated][0]).message
    assert "no error on either motor" in ex.check_input_error_volts([0, 0], factor=0.9, wheel_speed=180.0).message
    assert ex.check_input_error_volts([0, 0], factor=1.0, wheel_speed=180.0).correct is True  # where 0 is right
    assert ex.check_hold_voltage([0.0, 0.0], speed=0.0).correct is True
    assert ex.check_a_matrix(np.zeros((3, 3))).message.startswith("Not yet: every number you gave is 0.")
    both = ex.check_hold_voltage([1.0, 1.0], speed=300.0).message  # every number off: no "first number"
    assert both.startswith("Not yet: both numbers are off. Hint: "), both


def test_coupling_term_with_the_two_ka_swapped_says_so_without_the_value():
    """10.1 (student review): common and differential K_a the other way round got only "check the sign"."""
    for a, b in ((0.0005, 0.002), (0.003, 0.001)):
        swapped = float(ds.coupled_plant_model(ds.CoupledConstants(ka_common=b, ka_differential=a)).A[0, 1])
        expected = answer_key(ex.check_coupling_term, ka_common=a, ka_differential=b)
        message = ex.check_coupling_term(swapped, ka_common=a, ka_differential=b).message
        assert message.startswith("Not yet: ") and "K_a swapped" in message, message
        assert not printed_matches(message, expected), message
    assert ex.check_coupling_term(0.0, ka_common=0.001, ka_differential=0.001).correct is True  # no coupling


def test_speed_without_ks_feedforward_names_target_minus_ks():
    """10.2b (student review): 99.7 rad/s is target - ks, K_s in volts taken from a speed in rad/s; it was told
    "That is the target" (100 within the 0.3 % of a wrong method's match)."""
    parameters = dict(target=100.0, ks=0.3, kv=0.023)
    message = ex.check_speed_without_ks_feedforward(99.7, **parameters).message
    assert message.startswith("Not yet: you gave 99.7 rad/s.") and "K_s, in volts, away from a speed" in message
    assert "That is the target" in ex.check_speed_without_ks_feedforward(100.0, **parameters).message
    assert "voltage left after friction" in ex.check_speed_without_ks_feedforward(2.0, **parameters).message
    assert "K_s, in volts, away from the voltage" in ex.check_friction_speed(2.7, voltage=3.0, ks=0.3, kv=0.023).message
