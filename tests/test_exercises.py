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
    ex.check_discrete_eigenvalues: (dict(dt=0.01), [[1, math.exp(-0.23), math.exp(-0.23)], (1.0, 0.7945, 0.7945)],
                                    [[1, math.exp(-0.46), math.exp(-0.46)], [0, -23, -23], [1, 0.77, 0.77],
                                     [math.exp(-0.23), math.exp(-0.23), 1]]),
    ex.check_theta_ramp_rate: (dict(voltage=10.0), [TURN_RATIO * 10 / KV, 15.53, 15.528],
                               [TURN_RATIO * 10 / KV / 2, 10 / KV, TURN_RATIO * 12 / KV, TURN_RATIO * 10 / KV * 2]),
    ex.check_time_constant: (dict(kv=0.02, ka=0.003), [0.15, 0.1500], [150.0, 0.02 / 0.003, KA / KV, 0.003 * 0.02]),
    ex.check_hold_voltage: (dict(speed=300.0), [[KV * 300, -KV * 300], (6.9, -6.9)],
                            [[7.2, -7.2], [6.9, 6.9], [KV * 200, -KV * 200], [6.9]]),
    ex.check_faster_theta: (dict(target=0.3, max_voltage=12.0), [(1.5, 1.5, 0.01), (1.4, 1.4, 0.01), (1.7, 1.7, 0.01)],
                            [(math.inf, math.inf, 0.01), (1.0, 1.0, 0.01), (3.0, 3.0, 0.01), (0.1, 0.1, 0.01),
                             (math.inf,) * 3]),
    ex.check_per_sample_std: (dict(meas_std=0.02, dt=0.005), [0.02 / math.sqrt(0.005), 0.2828, 0.28284],
                              [0.02 * math.sqrt(0.005), 0.02 / 0.005, 0.02**2 / 0.005, 0.01 / math.sqrt(0.02)]),
    ex.check_velocity_gain: (dict(meas_std=0.05, dt=0.02), [float(_kalman(0.05).K[0, 0])],
                             [float(_kalman(0.05).predictor_gain[0, 0]), float(_kalman(0.05).K[2, 2]),
                              float(_kalman(0.01).K[0, 0]), float(_kalman(0.1).K[0, 0])]),
    ex.check_settling_time: (dict(velocity_tolerance=0.3, seed=1, seconds=20.0),
                             [_settling(1), _settling(0), _settling(7)],
                             [_settling(1, (0.1, 0.1, 0.01)), math.inf, 1.32, 4 * 1.32]),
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
                              [3 / KV, 3.3 / KV, 2.7 * KV]),
    ex.check_quasistatic_kv: (dict(team="another team"), [0.0195 * 2 * math.pi, 0.1225, 0.0195 * 2 * math.pi * 1.01],
                              [0.0195, 0.15, 0.023 * 2 * math.pi, 0.0195 * 2 * math.pi * 1.2]),
    ex.check_sysid_mode: (dict(v_top=-5.0, v_bottom=-5.0), ["common", " Common "],
                          ["differential", "both", "neither"]),
}
IDS = [check.__name__ for check in CASES]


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
    expected = check.expected(**parameters)
    for answer in wrong:
        verdict = check(answer, **parameters)
        assert verdict.correct is False and verdict.message.startswith("Not yet: "), (answer, verdict.message)
        if isinstance(expected, str):  # a word: the message may name both choices, never which is right
            assert f"is {expected}" not in verdict.message.lower(), (answer, verdict.message)
        elif expected is not None:
            leaked = printed_matches(verdict.message, expected)
            assert not leaked, f"{answer!r}: {verdict.message!r} shows the expected value ({leaked})"


@pytest.mark.parametrize("check", [c for c in CASES if isinstance(c.expected(**CASES[c][0]), float)
                                   and c is not ex.check_settling_time],  # it accepts the seeds' whole range
                         ids=lambda c: c.__name__)
def test_rounded_too_far_is_close_not_wrong(check):
    parameters = CASES[check][0]
    expected = check.expected(**parameters)
    rounded = float(f"{expected:.2g}")
    if math.isclose(rounded, expected, rel_tol=3e-3):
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
    expected = getattr(ex, name).expected(**parameters)
    if expected is None:  # a range of right answers: the checker judges a design, not a number
        assert name == "check_faster_theta"
        return
    if isinstance(expected, str):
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
    expected = check.expected(**parameters)
    if isinstance(expected, str):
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
