"""The eight bugs of issue 11 and the categories around them: each hostile input gets a clear
TypeError/ValueError naming the parameter, changes no state, and never yields NaN or a hang."""

import math

import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite import exercises, simulation
from diffswerve_lite import loop as loop_module

DT = 0.02
HUGE = 10**400
NAN, INF = math.nan, math.inf


@pytest.fixture
def plant():
    return ds.plant_model()


@pytest.fixture
def kalman(plant):
    kf = ds.KalmanFilter(plant, (0.1,) * 3, (0.01,) * 3, DT)
    kf.reset([1.0, 2.0, 3.0])
    return kf


def paper_loop(plant, **kwargs):
    return ds.PAPER_DESIGN.replace(**kwargs).loop(plant) if kwargs else ds.PAPER_DESIGN.loop(plant)


# 1. shapes: a (3,) estimate never becomes (3, 3) ------------------------------------------

@pytest.mark.parametrize("call", [
    lambda kf: kf.predict(np.ones((2, 1))),
    lambda kf: kf.correct(np.zeros(2), np.ones((3, 1))),
    lambda kf: kf.correct(np.ones((2, 1)), np.zeros(3)),
])
def test_one_trial_estimate_takes_only_vectors(kalman, call):
    xhat, P = kalman.xhat.copy(), kalman.P.copy()
    with pytest.raises(ValueError, match=r"^(u|y) must have shape \((2|3),\), got shape \((2|3), 1\)"):
        call(kalman)
    assert kalman.xhat.shape == (3,)
    np.testing.assert_array_equal(kalman.xhat, xhat)
    np.testing.assert_array_equal(kalman.P, P)


def test_trial_estimate_takes_vectors_or_its_own_width(kalman):
    kalman.reset(np.zeros((3, 4)))
    kalman.predict(np.ones(2))  # shared by every trial
    kalman.predict(np.ones((2, 4)))
    with pytest.raises(ValueError, match=r"u must have shape \(2,\) or \(2, 4\)"):
        kalman.predict(np.ones((2, 3)))
    with pytest.raises(ValueError, match=r"x0 must have shape"):
        kalman.reset(np.zeros((3, 0)))
    assert kalman.xhat.shape == (3, 4)


def test_loop_correct_refuses_a_column_on_one_trial(plant):
    lp = paper_loop(plant)
    with pytest.raises(ValueError, match=r"y must have shape \(3,\), got shape \(3, 1\)"):
        lp.correct(np.ones((3, 1)))
    assert lp.xhat.shape == (3,)


# 2. time constants and the checker that trusted them -------------------------------------

def test_uncontrolled_pole_has_infinite_time_constant(plant):
    taus = ds.LQR(plant, (INF, INF, INF), (12, 12), DT).time_constants
    assert np.isposinf(taus).sum() == 1 and (taus > 0).all()


def test_faster_theta_refuses_a_design_that_ignores_theta():
    feedback = exercises.check_faster_theta((INF, INF, INF))
    assert feedback.correct is False and "never controlled" in feedback.message
    # Ignoring the velocities makes theta fast but asks for ~200 V on a 90 degree step (issue 22).
    assert exercises.check_faster_theta((INF, INF, 0.01)).correct is False


# 3. latency compensation: see also test_latency.py ----------------------------------------

def test_latency_refusal_names_delay():
    # A design whose A_d - B_d K has a negative real eigenvalue (found by searching the same
    # random physical designs as test_latency_compensation.py, without WPILib).
    rng = np.random.default_rng(0)
    for _ in range(600):
        constants = ds.ModuleConstants(kv=rng.uniform(0.01, 0.05), ka=rng.uniform(0.0002, 0.005),
                                       turn_ratio=rng.uniform(-0.1, 0.1))
        dt = float(rng.choice([0.005, 0.01, 0.02, 0.05]))
        lqr = ds.LQR(ds.plant_model(constants), tuple(10 ** rng.uniform(-3, 1, 3)), tuple(rng.uniform(2, 12, 2)), dt)
        eig = lqr.closed_loop_eigenvalues
        if np.any((eig.real < 0) & (np.abs(eig.imag) <= 1e-9 * np.abs(eig))):
            break
    else:
        pytest.fail("no design with a negative real closed-loop eigenvalue in the sample")
    with pytest.raises(ValueError, match=rf"delay = {0.5 * dt} s is 0.5 loop periods"):
        lqr.latency_compensate(0.5 * dt)
    lqr.latency_compensate(dt)  # a whole period is an ordinary matrix power


# 4. huge Python integers ------------------------------------------------------------------

@pytest.mark.parametrize("call, name", [
    (lambda p: ds.ModuleConstants(kv=HUGE), "kv"),
    (lambda p: ds.discretize(p, HUGE), "dt"),
    (lambda p: ds.Design(dt=HUGE), "dt"),
    (lambda p: ds.LQR(p, (HUGE, 0.1, 0.01), (12, 12), DT), "x_max"),
    (lambda p: ds.KalmanFilter(p, (0.1,) * 3, (0.01, 0.01, HUGE), DT), "meas_std"),
    (lambda p: ds.desaturate([HUGE, 1], 12.0), "u"),
    (lambda p: ds.desaturate([1.0, 1.0], HUGE), "max_voltage"),
    (lambda p: ds.simulate(p, [[0, 0, HUGE]]), "references"),
    (lambda p: ds.fmt(HUGE), "value"),
    (lambda p: ds.step_response(p, t_final=HUGE), "t_final"),
])
def test_huge_integers_are_value_errors(plant, call, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        call(plant)


def test_huge_integer_samples_and_trials_are_refused(plant):
    with pytest.raises(ValueError, match="samples must be an integer from 2 to MAX_SAMPLES"):
        ds.step_response(plant, samples=HUGE)
    with pytest.raises(ValueError, match="needs about .* GiB"):
        ds.simulate(plant, np.zeros((5, 3)), trials=HUGE)


@pytest.mark.parametrize("checker", [name for name in dir(exercises) if name.startswith("check_")])
@pytest.mark.parametrize("answer", [HUGE, [HUGE, 1], "1.0", True, 1 + 2j, NAN, [INF, 1], object(), ((1, 2), 3)])
def test_every_checker_returns_feedback(checker, answer):
    feedback = getattr(exercises, checker)(answer)
    assert isinstance(feedback, exercises.Feedback) and feedback.correct is not True


def test_checker_arguments_never_raise_either():
    assert exercises.check_free_speed(1.0, voltage="12").correct is False
    assert exercises.check_settling_time(1.0, dt=-1).correct is False


@pytest.mark.parametrize("checker", ["check_free_speed", "check_turn_rate", "check_theta_ramp_rate",
                                     "check_time_constant", "check_a_matrix"])
@pytest.mark.parametrize("parameters", [{"constants": "x"}, {"kv": "x"}, {"kv": None}, {"kv": [0.023]}])
def test_a_checkers_parameters_are_feedback_too(checker, parameters):
    """An instructor's wrong parameter (unknown, or not a number) is a verdict, never a traceback."""
    feedback = getattr(exercises, checker)(1.0, **parameters)
    assert isinstance(feedback, exercises.Feedback) and feedback.correct is False
    assert "cannot be checked" in feedback.message


def test_a_checker_whose_expected_value_is_not_finite_says_so():
    feedback = exercises.check_free_speed(1.0, voltage=1e308)
    assert feedback.correct is False and "cannot be checked: the expected value" in feedback.message
    feedback = exercises.check_free_speed(1.0, voltage=NAN)  # refused as the parameter it is
    assert feedback.correct is False and "cannot be checked: voltage must be finite" in feedback.message


# 5. fmt -----------------------------------------------------------------------------------

@pytest.mark.parametrize("value", [None, "abc", b"1", [1, None], ["1", "2"], True, [[1, 2], [3]], object()])
def test_fmt_refuses_what_is_no_number(value):
    with pytest.raises(TypeError, match="value must be a number"):
        ds.fmt(value)


@pytest.mark.parametrize("kwargs", [{"digits": -1}, {"digits": 10**6}, {"digits": 2.5}, {"digits": True}])
def test_fmt_digits(kwargs):
    with pytest.raises(ValueError, match="digits must be an integer from 0"):
        ds.fmt(1.0, **kwargs)


def test_fmt_still_formats():
    assert ds.fmt(np.array([1.5, -0.0])) == "[1.5000, 0.0000]"
    assert ds.fmt(INF) == "inf" and ds.fmt(2, 0) == "2"


def test_fmt_scientific_keeps_every_magnitude():
    assert ds.fmt(1e-305, sci=True) == "1.0000e-305"
    assert ds.fmt(-5e-324, 2, sci=True) == "-4.94e-324"
    assert ds.fmt(np.array([1e-310, -0.0]), 1, sci=True) == "[1.0e-310, 0.0e+00]"


def test_fmt_takes_decimals_and_refuses_masked_arrays():
    from decimal import Decimal
    assert ds.fmt(Decimal("1.5")) == "1.5000"  # was a RecursionError
    assert ds.fmt(np.array([Decimal("2.25"), 1])) == "[2.2500, 1.0000]"
    with pytest.raises(TypeError, match="signalling NaN"):
        ds.fmt(Decimal("sNaN"))
    with pytest.raises(TypeError, match="value must be a plain array, got a masked array"):
        ds.fmt(np.ma.array([1.0, 2.0], mask=[False, True]))


def test_a_dt_that_makes_b_d_underflow_is_blamed(plant):
    with pytest.raises(ValueError, match=r"B_d\^\+ is not finite: dt = 1e-320 s is too small"):
        ds.PlantInversionFeedforward(plant, 1e-320)  # was an all-NaN B+, blamed on r_next later
    with pytest.raises(ValueError, match=r"^dt = 5e-324 s is too small for this plant"):
        ds.Design(dt=5e-324).loop(plant)  # was "is turn_ratio 0?"


@pytest.mark.parametrize("kwargs, match", [
    ({"ka_common": 1e-300, "ka_differential": 1e300}, r"ka_differential / ka_common must be from 1e-06 to .*, got inf"),
    ({"ka_common": 1e-3, "ka_differential": 1e4}, "numerically singular"),
    ({"ka_common": 1e-310}, "kv/ka_common = .* is not a normal positive float"),
])
def test_coupled_constants_whose_model_is_singular_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ds.CoupledConstants(**kwargs)


def test_coupled_mode_ratio_is_bounded_by_name():
    with pytest.raises(ValueError, match="mode_ratio must be from 1e-06 to 1e"):
        ds.CoupledConstants.from_mode_ratio(1e300)
    assert ds.CoupledConstants.from_mode_ratio(1e6).mode_ratio == pytest.approx(1e6)


# 6. desaturate ----------------------------------------------------------------------------

@pytest.mark.parametrize("u, match", [([INF, 1.0], "finite"), ([NAN, 1.0], "finite"), ([], "shape"),
                                      (np.zeros((2, 0)), "shape"), (np.zeros((2, 2, 2)), "shape"),
                                      ([True, 1.0], "real numbers"), (["1", "2"], "real numbers"),
                                      ([1j, 1.0], "real numbers")])
def test_desaturate_checks_u(u, match):
    with pytest.raises((ValueError, TypeError), match=rf"^u must .*{match}"):
        ds.desaturate(u, 12.0)


# 7. the delay sets the work per step ------------------------------------------------------

def test_the_loops_measurement_delay_is_bounded(plant):
    design = ds.PAPER_DESIGN
    too_many = loop_module.MAX_DELAY_STEPS + 1
    with pytest.raises(ValueError, match=r"measurement_delay must be at most MAX_DELAY_STEPS = 250 loop periods"):
        ds.StateSpaceLoop(design.lqr(plant), ds.PlantInversionFeedforward(plant, DT), design.kalman(plant),
                          measurement_delay=10**7 * DT)
    references = np.zeros((too_many + 1, 3))  # a run longer than the delay
    with pytest.raises(ValueError, match="MAX_DELAY_STEPS"):
        ds.simulate(plant, references, design.replace(delay_aware_estimate=True),
                    measurement_delay=too_many * DT)
    # A delay the estimator is not told of costs nothing per step: no bound needed.
    ds.simulate(plant, references, design, measurement_delay=too_many * DT)


# 8. weights and variances that under- or overflow -----------------------------------------

@pytest.mark.parametrize("build, name", [
    (lambda p: ds.LQR(p, (0.1, 0.1, 0.01), (1e200, 1e200), DT), "u_max"),
    (lambda p: ds.LQR(p, (0.1, 0.1, 1e-200), (12, 12), DT), "x_max"),
    (lambda p: ds.KalmanFilter(p, (1e-200,) * 3, (0.01,) * 3, DT), "state_std"),
    (lambda p: ds.KalmanFilter(p, (0.1,) * 3, (1e-200,) * 3, DT), "meas_std"),
    (lambda p: ds.KalmanFilter(p, (0.1,) * 3, (1e200,) * 3, DT), "meas_std"),
    (lambda p: ds.Design(u_max=(1e200, 12.0)), "u_max"),
    (lambda p: ds.Design(state_std=(1e-200, 0.1, 0.1)), "state_std"),
    (lambda p: ds.Design(input_error_std=(1e-160, 1.0)), "input_error_std"),
    (lambda p: ds.bryson([1e-160]), "max_values"),
])
def test_weights_that_would_underflow_or_overflow(plant, build, name):
    # "from 1.5e-154 to 1.3e154" (the square's range), or "of magnitude at most 1e+150" first
    with pytest.raises(ValueError, match=rf"^{name} must hold numbers (from 1.5e-154 to 1.3e154|of magnitude)"):
        build(plant)


def test_measurement_covariance_that_underflows_with_dt(plant):
    with pytest.raises(ValueError, match="meas_std .* make R_d"):
        ds.KalmanFilter(plant, (0.1,) * 3, (1.6e-154,) * 3, 2.0)


# Categories -------------------------------------------------------------------------------

@pytest.mark.parametrize("bad, error", [(["1", "2", "3"], TypeError), ([True, False, True], TypeError),
                                        ([1j, 0, 0], TypeError), ([None, 0, 0], TypeError),
                                        ([1e200, 0, 0], ValueError)])
def test_arrays_refuse_what_scalars_refuse(plant, kalman, bad, error):
    ff = ds.PlantInversionFeedforward(plant, DT)
    lqr = ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT)
    for call, name in ((lambda: ff.calculate(bad), "r_next"), (lambda: lqr.calculate(bad, [0, 0, 0]), "x"),
                       (lambda: kalman.correct([0, 0], bad), "y"), (lambda: kalman.reset(bad), "x0"),
                       (lambda: ds.forced_response(plant, DT, x0=bad), "x0"),
                       (lambda: ds.Design(state_std=bad), "state_std")):
        with pytest.raises(error, match=rf"^{name} must"):
            call()


def test_results_that_would_not_be_finite_are_refused(plant):
    with pytest.raises(ValueError, match="kv = 0.023 and ka = 1e-310 are out of range"):
        ds.ModuleConstants(ka=1e-310)
    with pytest.raises(ValueError, match="dt = 1e\\+300 s is too large"):
        ds.discretize(plant, 1e300)
    with pytest.raises(ValueError, match="t_final = 1e\\+308 s is too long"):
        ds.step_response(plant, 1e308)
    with pytest.raises(ValueError, match="dt must be small enough"):
        ds.forced_schedule(1e306)
    with pytest.raises(ValueError, match="voltage / kv overflows"):
        ds.ModuleConstants(kv=1e-300, ka=1e-301).free_speed(1e10)


def test_a_diverging_run_is_refused_not_nan(plant):
    import control
    unstable = control.ss(plant.A + np.diag([400.0, 400.0, 0.0]), plant.B, plant.C, plant.D)
    with pytest.raises(ValueError, match=r"the run diverged: at step \d+"):
        ds.simulate(plant, np.zeros((3000, 3)), true_plant=unstable)


def test_loop_predict_refuses_and_keeps_state(plant):
    lp = paper_loop(plant)
    lp.set_next_r([1e150, -1e150, 1e150])
    lp.correct([-1e150, 1e150, -1e150])
    before = (lp.xhat.copy(), lp.u.copy(), lp.feedforward.r.copy(), lp.controller.u.copy())
    try:
        lp.predict()
    except ValueError as error:
        assert "not finite" in str(error)
        for a, b in zip(before, (lp.xhat, lp.u, lp.feedforward.r, lp.controller.u)):
            np.testing.assert_array_equal(a, b)
    else:
        assert np.isfinite(lp.u).all() and np.abs(lp.u).max() <= 12.0


@pytest.mark.parametrize("call, error, match", [
    (lambda: ds.rmse([1, 2], [1, 2, 3]), ValueError, "a and b must have the same shape"),
    (lambda: ds.rmse(np.zeros((4, 3)), np.zeros((4, 3)), axis=5), ValueError, "axis must name distinct axes"),
    (lambda: ds.rmse(["1"], [1]), TypeError, "a must be"),
    (lambda: ds.settling_time([0, 1], [1, 2], 0.0), ValueError, "target must be nonzero"),
    (lambda: ds.settling_time([0, 1], [1, 2, 3], 1.0), ValueError, "t and signal must be"),
    (lambda: ds.settling_time([1, 0], [1, 2], 1.0), ValueError, "t must be strictly increasing"),
    (lambda: ds.settling_time([0, 1], [1, 2], 1.0, band=-1), ValueError, "band must be positive"),
    (lambda: ds.turn_summary("result", 1.0), TypeError, "result must be a SimulationResult"),
    (lambda: ds.discretize_aq(np.eye(3), np.eye(2), DT), ValueError, r"Q must have shape \(3, 3\)"),
    (lambda: ds.discretize_aq([[NAN]], [[1.0]], DT), ValueError, "A must hold only finite"),
    (lambda: ds.discretize_r([[1.0]], 1e-320), ValueError, "R_d = R / dt is not finite"),
    (lambda: ds.discretize_r("R", DT), TypeError, "R must be an array"),
    (lambda: ds.is_stabilizable(np.eye(2), np.ones((3, 1))), ValueError, r"B must have shape \(2, m\)"),
    (lambda: ds.is_detectable(np.eye(2), np.ones((3, 3))), ValueError, r"C must have shape \(p, 2\)"),
    (lambda: ds.stability(ds.plant_model(), tol=0.7), ValueError, "tol must be below 0.5"),
])
def test_helpers_check_their_inputs(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_turn_summary_angle(plant):
    result = ds.simulate(plant, np.tile([0.0, 0.0, 1.0], (50, 1)))
    with pytest.raises(ValueError, match="angle must be nonzero"):
        ds.turn_summary(result, 0.0)
    with pytest.raises(ValueError, match="angle must be finite"):
        ds.turn_summary(result, NAN)


def test_seed_errors_name_seed(plant):
    with pytest.raises(ValueError, match="seed must be zero or positive"):
        ds.simulate(plant, np.zeros((5, 3)), seed=-1)
    with pytest.raises(TypeError, match="seed must be an integer"):
        ds.simulate(plant, np.zeros((5, 3)), seed=1.5)


def test_stabilizability_message_does_not_blame_turn_ratio_alone():
    with pytest.raises(ValueError, match=r"for plant_model: is turn_ratio 0\?"):
        ds.LQR(ds.plant_model(ds.ModuleConstants(turn_ratio=0.0)), (0.1, 0.1, 0.01), (12, 12), DT)


def test_memory_guard_gives_the_estimate_and_can_be_raised(plant, monkeypatch):
    steps, trials = 1000, 200
    needed = simulation.run_bytes(steps, trials)
    monkeypatch.setattr(simulation, "MAX_RUN_BYTES", needed - 1)
    with pytest.raises(ValueError, match=r"1000 steps x 200 trials needs about 0.0 GiB.*MAX_RUN_BYTES"):
        ds.simulate(plant, np.zeros((steps, 3)), trials=trials)
    monkeypatch.setattr(simulation, "MAX_RUN_BYTES", needed)
    assert ds.simulate(plant, np.zeros((steps, 3)), trials=trials).x.shape == (trials, steps, 3)


def test_run_bytes_counts_what_simulate_allocates():
    # noise (3) + x (3) + y (3) + xhat recorded and held (2 x 3) + u (2) per trial-step, 8 bytes each
    assert simulation.run_bytes(10, 2) == 8 * (10 * 2 * 17 + 10 * 3)


def test_delays_too_long_for_an_integer_count(plant):
    with pytest.raises(ValueError, match="delay must be at most 1e9 loop periods"):
        ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT).latency_compensate(1e308)
    with pytest.raises(ValueError, match="measurement_delay must be at most 1e9 loop periods"):
        ds.simulate(plant, np.zeros((3, 3)), measurement_delay=1e308)
