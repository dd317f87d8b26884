"""Every rejected call raises ValueError/TypeError naming the parameter, and changes no state."""

import math

import control
import numpy as np
import pytest

import diffswerve_lite as ds

DT = 0.02
NAN, INF = math.nan, math.inf


@pytest.fixture
def plant():
    return ds.plant_model()


@pytest.mark.parametrize("kwargs, error, match", [
    ({"kv": NAN}, ValueError, "kv must be finite"),
    ({"kv": INF}, ValueError, "kv must be finite"),
    ({"kv": 0.0}, ValueError, "kv must be positive"),
    ({"ka": -0.001}, ValueError, "ka must be positive"),
    ({"turn_ratio": INF}, ValueError, "turn_ratio must be finite"),
    ({"ka": "0.001"}, TypeError, "ka must be a real number"),
    ({"kv": True}, TypeError, "kv must be a real number"),
])
def test_constants(kwargs, error, match):
    with pytest.raises(error, match=match):
        ds.ModuleConstants(**kwargs)


def test_plant_model_wants_constants():
    with pytest.raises(TypeError, match="constants must be a ModuleConstants"):
        ds.plant_model({"kv": 0.023})


@pytest.mark.parametrize("dt", [0.0, -0.02, NAN, INF])
@pytest.mark.parametrize("build", [
    lambda p, dt: ds.discretize(p, dt),
    lambda p, dt: ds.PlantInversionFeedforward(p, dt),
    lambda p, dt: ds.LQR(p, (0.1, 0.1, 0.01), (12, 12), dt),
    lambda p, dt: ds.KalmanFilter(p, (0.1, 0.1, 0.1), (0.01, 0.01, 0.01), dt),
    lambda p, dt: ds.forced_response(p, dt),
    lambda p, dt: ds.Design(dt=dt),
], ids=["discretize", "feedforward", "lqr", "kalman", "forced_response", "design"])
def test_dt(plant, build, dt):
    with pytest.raises(ValueError, match="dt must be (positive|finite)"):
        build(plant, dt)


def test_dt_type(plant):
    with pytest.raises(TypeError, match="dt must be a real number"):
        ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), "0.02")


def test_plant_type_and_domain(plant):
    with pytest.raises(TypeError, match="plant must be a control.StateSpace"):
        ds.LQR(np.eye(3), (0.1, 0.1, 0.01), (12, 12), DT)
    with pytest.raises(ValueError, match="plant must be continuous-time"):
        ds.KalmanFilter(ds.discretize(plant, DT), (0.1,) * 3, (0.01,) * 3, DT)


@pytest.mark.parametrize("values, match", [
    ([0.1, 0.0], "max_values must hold only positive tolerances"),
    ([-1.0], "max_values must hold only positive tolerances"),
    ([NAN, 1.0], "max_values must hold only positive tolerances"),
    ([], "max_values must be a non-empty 1-D"),
])
def test_bryson(values, match):
    with pytest.raises(ValueError, match=match):
        ds.bryson(values)


def test_bryson_type():
    with pytest.raises(TypeError, match="max_values must be an array of numbers"):
        ds.bryson("0.1")


@pytest.mark.parametrize("x_max, u_max, match", [
    ((0.1, 0.1), (12, 12), r"x_max must have 3 entries"),
    ((0.1, 0.1, 0.0), (12, 12), "x_max must hold only positive tolerances"),
    ((0.1, 0.1, NAN), (12, 12), r"x_max must hold only numbers \(inf allowed, NaN not\)"),
    ((0.1, 0.1, 0.01), (12,), r"u_max must have 2 entries"),
    ((0.1, 0.1, 0.01), (12, INF), "u_max must hold only finite numbers"),
    ((0.1, 0.1, 0.01), (12, -12), "u_max must hold only positive tolerances"),
])
def test_lqr_tolerances(plant, x_max, u_max, match):
    with pytest.raises(ValueError, match=match):
        ds.LQR(plant, x_max, u_max, DT)


def test_lqr_uncontrollable_plant():
    with pytest.raises(ValueError, match="plant must be stabilizable"):
        ds.LQR(ds.plant_model(ds.ModuleConstants(turn_ratio=0.0)), (0.1, 0.1, 0.01), (12, 12), DT)


def test_kalman_undetectable_plant(plant):
    blind = control.ss(plant.A, plant.B, np.diag([1.0, 1.0, 0.0]), plant.D)  # theta unmeasured
    with pytest.raises(ValueError, match="plant must be detectable"):
        ds.KalmanFilter(blind, (0.1,) * 3, (0.01,) * 3, DT)


@pytest.mark.parametrize("state_std, meas_std, match", [
    ((0.1, 0.1, 0.0), (0.01,) * 3, "state_std must hold only positive numbers"),
    ((0.1, 0.1, -0.1), (0.01,) * 3, "state_std must hold only positive numbers"),
    ((0.1,) * 3, (0.01, 0.01, INF), "meas_std must hold only finite numbers"),
    ((0.1,) * 3, (0.01, 0.01), "meas_std must have 3 entries"),
    ((0.1,) * 4, (0.01,) * 3, "state_std must have 3 entries"),
])
def test_kalman_std(plant, state_std, meas_std, match):
    with pytest.raises(ValueError, match=match):
        ds.KalmanFilter(plant, state_std, meas_std, DT)


BAD_VECTORS = [([1.0, NAN, 0.0], "finite"), ([1.0, INF, 0.0], "finite"), ([1.0, 2.0], "shape"),
               ([[1.0, 2.0, 3.0]] * 2, "shape")]


@pytest.mark.parametrize("bad, what", BAD_VECTORS)
def test_feedforward_rejects_and_keeps_reference(plant, bad, what):
    ff = ds.PlantInversionFeedforward(plant, DT)
    ff.reset([1.0, 2.0, 3.0])
    ff.calculate([2.0, 2.0, 3.0])
    before_r, before_u = ff.r.copy(), ff.uff.copy()
    with pytest.raises(ValueError, match=rf"r_next must .*{what}"):
        ff.calculate(bad)
    with pytest.raises(ValueError, match=rf"r must .*{what}"):
        ff.calculate([1.0, 1.0, 1.0], r=bad)
    np.testing.assert_array_equal(ff.r, before_r)
    np.testing.assert_array_equal(ff.uff, before_u)


@pytest.fixture
def kalman(plant):
    kf = ds.KalmanFilter(plant, (0.1,) * 3, (0.01,) * 3, DT)
    kf.reset([1.0, 2.0, 3.0])
    kf.predict([1.0, 1.0])
    return kf


@pytest.mark.parametrize("u, y, name", [
    ([NAN, 0.0], [0.0, 0.0, 0.0], "u"), ([0.0], [0.0, 0.0, 0.0], "u"),
    ([0.0, 0.0], [0.0, INF, 0.0], "y"), ([0.0, 0.0], [0.0, 0.0], "y"),
    ([0.0, 0.0], [[0.0, 0.0, 0.0]] * 2, "y"),
])
def test_kalman_correct_rejects_and_keeps_state(kalman, u, y, name):
    xhat, P = kalman.xhat.copy(), kalman.P.copy()
    with pytest.raises(ValueError, match=rf"^{name} must "):
        kalman.correct(u, y)
    np.testing.assert_array_equal(kalman.xhat, xhat)
    np.testing.assert_array_equal(kalman.P, P)


@pytest.mark.parametrize("u", [[INF, 0.0], [0.0, 0.0, 0.0], "12"])
def test_kalman_predict_rejects_and_keeps_state(kalman, u):
    xhat, P = kalman.xhat.copy(), kalman.P.copy()
    with pytest.raises((ValueError, TypeError), match=r"^u must "):
        kalman.predict(u)
    np.testing.assert_array_equal(kalman.xhat, xhat)
    np.testing.assert_array_equal(kalman.P, P)


def test_kalman_reset_rejects_and_keeps_state(kalman):
    xhat = kalman.xhat.copy()
    with pytest.raises(ValueError, match="x0 must hold only finite"):
        kalman.reset([NAN, 0.0, 0.0])
    np.testing.assert_array_equal(kalman.xhat, xhat)


@pytest.mark.parametrize("P, error, match", [
    (np.eye(2), ValueError, r"P must have shape \(3, 3\)"),
    (np.diag([1.0, NAN, 1.0]), ValueError, "P must hold only finite"),
    (np.triu(np.ones((3, 3))), ValueError, "P must be symmetric"),
    (-np.eye(3), ValueError, "P must be positive semidefinite"),
    ("eye", TypeError, "P must be an array of numbers"),
])
def test_kalman_set_p_rejects_and_keeps_state(kalman, P, error, match):
    kalman.reset()
    kalman.correct(np.zeros(2), [1.0, 1.0, 1.0])
    before = kalman.P
    with pytest.raises(error, match=match):
        kalman.set_p(P)
    with pytest.raises(error, match=match):
        kalman.P = P
    np.testing.assert_array_equal(kalman.P, before)
    kalman.predict(np.zeros(2))  # still the steady-state filter: P comes back to P_prior exactly
    np.testing.assert_array_equal(kalman.P, kalman.P_prior)


def test_kalman_shares_no_array_with_the_caller(kalman):
    kalman.reset()
    P_prior = kalman.P_prior.copy()
    kalman.P *= 10  # a copy out, then set: P is 10x, the stored prior is not
    np.testing.assert_allclose(kalman.P, 10 * P_prior, rtol=1e-15)
    kalman.reset()
    np.testing.assert_array_equal(kalman.P, P_prior)
    x0 = np.array([1.0, 2.0, 3.0])
    kalman.reset(x0)
    x0[:] = 0.0  # copied in
    kalman.xhat[:] = 0.0  # copied out
    np.testing.assert_array_equal(kalman.xhat, [1.0, 2.0, 3.0])
    for name in ("K", "P_prior", "P_posterior", "A_d", "R_d"):  # the model is read-only
        with pytest.raises(ValueError, match="read-only"):
            getattr(kalman, name)[0, 0] = 1.0
    np.testing.assert_array_equal(kalman.P_prior, P_prior)


@pytest.mark.parametrize("aware", [False, True])
def test_loop_xhat_is_a_copy(plant, aware):
    design = ds.PAPER_DESIGN.replace(delay_aware_estimate=aware)
    lp = design.loop(plant, DT if aware else 0.0)
    lp.reset([1.0, 2.0, 3.0])
    with pytest.raises(AttributeError):
        lp.xhat += 1  # changes a copy, then cannot set it: the estimate is untouched
    np.testing.assert_array_equal(lp.xhat, [1.0, 2.0, 3.0])


def test_lqr_calculate_rejects_and_keeps_u(plant):
    lqr = ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT)
    lqr.calculate([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    before = lqr.u.copy()
    with pytest.raises(ValueError, match="x must hold only finite"):
        lqr.calculate([NAN, 0.0, 0.0], [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="r must have 3 entries"):
        lqr.calculate([0.0, 0.0, 0.0], [1.0, 1.0])
    np.testing.assert_array_equal(lqr.u, before)


def test_latency_compensate_rejects_negative_delay(plant):
    lqr = ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT)
    K = lqr.K.copy()
    with pytest.raises(ValueError, match="delay must be zero or positive"):
        lqr.latency_compensate(-0.01)
    np.testing.assert_array_equal(lqr.K, K)


@pytest.fixture
def loop(plant):
    lp = ds.StateSpaceLoop(controller=ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT),
                           feedforward=ds.PlantInversionFeedforward(plant, DT),
                           observer=ds.KalmanFilter(plant, (0.1,) * 3, (0.01,) * 3, DT))
    lp.reset([1.0, 1.0, 0.2])
    lp.set_next_r([5.0, 5.0, 0.3])
    lp.correct([1.0, 1.0, 0.2])
    lp.predict()
    return lp


def snapshot(lp):
    return (lp.xhat.copy(), lp.observer.P.copy(), lp.next_r.copy(), lp.u.copy(),
            lp.feedforward.r.copy())


@pytest.mark.parametrize("method, arg, match", [
    ("set_next_r", [NAN, 0.0, 0.0], "r must hold only finite"),
    ("set_next_r", [0.0, 0.0], "r must have 3 entries"),
    ("correct", [0.0, INF, 0.0], "y must hold only finite"),
    ("correct", [0.0, 0.0, 0.0, 0.0], "y must have shape"),
    ("reset", [0.0, NAN, 0.0], "x0 must hold only finite"),
])
def test_loop_rejects_and_keeps_state(loop, method, arg, match):
    before = snapshot(loop)
    with pytest.raises(ValueError, match=match):
        getattr(loop, method)(arg)
    for a, b in zip(before, snapshot(loop)):
        np.testing.assert_array_equal(a, b)


def test_loop_reset_rejects_bad_trials(loop):
    before = snapshot(loop)
    with pytest.raises(ValueError, match="trials must be a positive integer"):
        loop.reset([0.0, 0.0, 0.0], trials=0)
    for a, b in zip(before, snapshot(loop)):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("max_voltage, error", [(0.0, ValueError), (-12.0, ValueError),
                                                (NAN, ValueError), ("12", TypeError)])
def test_max_voltage(plant, max_voltage, error):
    with pytest.raises(error, match="max_voltage must"):
        ds.StateSpaceLoop(ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT), ds.PlantInversionFeedforward(plant, DT),
                          ds.KalmanFilter(plant, (0.1,) * 3, (0.01,) * 3, DT), max_voltage)
    with pytest.raises(error, match="max_voltage must"):
        ds.desaturate([1.0, 2.0], max_voltage)
    with pytest.raises(error, match="max_voltage must"):
        ds.Design(max_voltage=max_voltage)


def test_loop_component_types(plant):
    lqr = ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT)
    with pytest.raises(TypeError, match="observer must be a KalmanFilter, got LQR"):
        ds.StateSpaceLoop(controller=lqr, feedforward=ds.PlantInversionFeedforward(plant, DT), observer=lqr)
    with pytest.raises(TypeError, match="controller must be a LQR, got PlantInversionFeedforward"):
        ds.StateSpaceLoop(ds.PlantInversionFeedforward(plant, DT), lqr, ds.KalmanFilter(plant, (0.1,) * 3,
                                                                                          (0.01,) * 3, DT))


@pytest.mark.parametrize("kwargs, error, match", [
    ({"references": np.zeros((5, 2))}, ValueError, r"references must have shape \(steps, 3\)"),
    ({"references": np.zeros((0, 3))}, ValueError, r"references must have shape"),
    ({"references": np.full((5, 3), NAN)}, ValueError, "references must hold only finite"),
    ({"references": "zeros"}, TypeError, "references must be an array of numbers"),
    ({"x0": [0.0, NAN, 0.0]}, ValueError, "x0 must hold only finite"),
    ({"trials": 0}, ValueError, "trials must be a positive integer"),
    ({"trials": 2.5}, ValueError, "trials must be a positive integer"),
    ({"seed": "one"}, TypeError, "seed must be an integer"),
    ({"design": {"dt": 0.02}}, TypeError, "design must be a Design"),
    ({"measurement_delay": 0.0123, "design": ds.PAPER_DESIGN.replace(delay_aware_estimate=True)},
     ValueError, "measurement_delay must be a whole number of loop periods"),
    ({"measurement_delay": -0.02}, ValueError, "measurement_delay must be zero or positive"),
    ({"true_plant": "plant"}, TypeError, "true_plant must be a control.StateSpace"),
    ({"true_plant": control.ss(-1.0, 1.0, 1.0, 0.0)}, ValueError, "true_plant must have the same"),
])
def test_simulate(plant, kwargs, error, match):
    args = {"references": np.zeros((5, 3))} | kwargs
    references = args.pop("references")
    with pytest.raises(error, match=match):
        ds.simulate(plant, references, **args)


@pytest.mark.parametrize("call, error, match", [
    (lambda p: ds.step_response(p, t_final=0.0), ValueError, "t_final must be positive"),
    (lambda p: ds.step_response(p, samples=1), ValueError, "samples must be an integer"),
    (lambda p: ds.forced_response(p, 0.01, x0=[0.0, NAN, 0.0]), ValueError, "x0 must hold only"),
    (lambda p: ds.forced_schedule(-1.0), ValueError, "dt must be positive"),
    (lambda p: ds.stability("plant"), TypeError, "plant must be a control.StateSpace"),
    (lambda p: ds.controllability_rank(np.eye(3)), TypeError, "plant must be a control.StateSpace"),
])
def test_responses_and_analysis(plant, call, error, match):
    with pytest.raises(error, match=match):
        call(plant)


@pytest.mark.parametrize("changes, error, match", [
    ({"meas_std": (0.01, 0.0, 0.01)}, ValueError, "meas_std must hold only positive"),
    ({"state_std": (0.1, 0.1)}, ValueError, "state_std must have 3 entries"),
    ({"x_max": (0.1, NAN, 0.01)}, ValueError, r"x_max must hold only numbers \(inf allowed"),
    ({"u_max": (12.0, INF)}, ValueError, "u_max must hold only finite"),
    ({"input_error_std": (1.0, 0.0)}, ValueError, "input_error_std must hold only positive"),
    ({"feedback_reference": "later"}, ValueError, "feedback_reference must be 'next' or 'current'"),
    ({"latency_compensation": 1}, TypeError, "latency_compensation must be True or False"),
    ({"loop_period": 0.01}, TypeError, "Design has no field loop_period"),
])
def test_design(changes, error, match):
    with pytest.raises(error, match=match):
        ds.PAPER_DESIGN.replace(**changes)
    assert ds.PAPER_DESIGN == ds.Design()  # a rejected change leaves the design as it was


def test_a_delay_as_long_as_the_run_is_refused(plant):
    with pytest.raises(ValueError, match="measurement_delay must be shorter than the run"):
        ds.simulate(plant, np.zeros((5, 3)), measurement_delay=0.1)  # 5 steps of 20 ms


MASKED = np.ma.array([1.0, 2.0, 3.0], mask=[False, True, False])


@pytest.mark.parametrize("call, name", [
    (lambda plant, kf: ds.desaturate(MASKED[:2], 12.0), "u"),
    (lambda plant, kf: kf.correct([0.0, 0.0], MASKED), "y"),
    (lambda plant, kf: kf.reset([MASKED, MASKED]), "x0"),
    (lambda plant, kf: ds.LQR(plant, MASKED, (12, 12), DT), "x_max"),
    (lambda plant, kf: ds.simulate(plant, np.ma.array(np.zeros((5, 3)))), "references"),
    (lambda plant, kf: ds.Design(meas_std=MASKED), "meas_std"),
    (lambda plant, kf: ds.turn_envelope(dts=np.ma.array([0.02])), "dts"),
])
def test_masked_arrays_are_refused_not_unmasked(plant, call, name):
    kf = ds.KalmanFilter(plant, (0.1,) * 3, (0.01,) * 3, DT)
    with pytest.raises(TypeError, match=rf"^{name} must be a plain array, got a masked array"):
        call(plant, kf)


@pytest.mark.parametrize("call, name", [
    (lambda: ds.discretize_r(-np.eye(3), DT), "R must be positive semidefinite"),
    (lambda: ds.discretize_r([[1.0, 2.0], [0.0, 1.0]], DT), "R must be symmetric"),
    (lambda: ds.discretize_aq(np.eye(2), np.diag([1.0, -1.0]), DT), "Q must be positive semidefinite"),
])
def test_covariances_must_be_covariances(call, name):
    with pytest.raises(ValueError, match=name):
        call()


@pytest.mark.parametrize("kwargs, name", [({"dts": 0.02}, "dts"), ({"angles": 1.5}, "angles"),
                                          ({"fractions": "0"}, "fractions"),
                                          ({"constants": ds.ModuleConstants()}, "constants")])
def test_turn_envelope_names_the_parameter_given_one_value_for_many(kwargs, name):
    with pytest.raises(TypeError, match=rf"^{name} must be a sequence \(a tuple or a list\), got a"):
        ds.turn_envelope(**kwargs)


@pytest.fixture
def friction():
    return ds.FrictionPlant(ds.CoupledConstants(ks=0.3)).sampled(DT)


@pytest.mark.parametrize("method", ["step", "friction", "compensated"])
@pytest.mark.parametrize("x, u, error, match", [
    ([NAN, 0.0, 0.0], [0.0, 0.0], ValueError, "^x must hold only finite"),  # was "(please report)"
    ([0.0, 0.0], [0.0, 0.0], ValueError, r"^x must have shape \(3,\)"),
    ([0.0, 0.0, 0.0], [INF, 0.0], ValueError, "^u must hold only finite"),
    ([0.0, 0.0, 0.0], "12", TypeError, "^u must be an array"),
    (np.zeros((3, 2)), np.zeros((2, 3)), ValueError, r"^u must have shape \(2,\) or \(2, 2\)"),
])
def test_friction_plant_checks_what_it_steps(friction, method, x, u, error, match):
    with pytest.raises(error, match=match):
        getattr(friction, method)(x, u)


def test_friction_plant_shares_one_input_across_trials(friction):
    x = np.tile([[5.0], [-5.0], [0.0]], (1, 3))
    np.testing.assert_array_equal(friction.step(x, [1.0, 2.0]), friction.step(x, np.tile([[1.0], [2.0]], (1, 3))))
    with pytest.raises(TypeError, match="plant must be a FrictionPlant"):
        type(friction)("plant", DT)


def test_loop_reset_refuses_trials_beyond_memory_before_allocating(loop):
    before = snapshot(loop)
    with pytest.raises(ValueError, match=r"^trials = 10000000000000000000 would take .* MiB .* use fewer trials"):
        loop.reset([0.0, 0.0, 0.0], trials=10**19)  # was OverflowError from numpy
    for a, b in zip(snapshot(loop), before):
        np.testing.assert_array_equal(a, b)


# --- Bounded before work starts (issue 27): the size and the limit, refused at once ------------------------

def refused_quickly(call, *fragments, seconds=2.0):
    """call() raises ValueError naming the fragments, within ``seconds`` (before any work)."""
    import time
    start = time.perf_counter()
    with pytest.raises(ValueError) as error:
        call()
    assert time.perf_counter() - start < seconds, "the refusal came after the work"
    for fragment in fragments:
        assert fragment in str(error.value), str(error.value)
    return str(error.value)


def test_loop_radii_on_a_huge_grid_is_refused_before_it_starts():
    message = refused_quickly(lambda: ds.loop_radii(ds.ModuleConstants(), ds.IMPROVED_DESIGN,
                                                    kv=np.linspace(0.9, 1.1, 100_000)),
                              "100000 plants", "MAX_SECONDS", "coarser grid")
    assert "(estimated from its size)" in message
    refused_quickly(lambda: ds.loop_radii(ds.ModuleConstants(), ds.IMPROVED_DESIGN,
                                          kv=np.broadcast_to(1.0, (10**6, 10**6))), "kv must fit in memory")


@pytest.mark.parametrize("age", [250.0, 230.0, np.linspace(0, 250, 3)])
def test_old_measurements_are_refused_before_the_eigenvalues(age):
    refused_quickly(lambda: ds.loop_radii(ds.ModuleConstants(), ds.IMPROVED_DESIGN, measurement_age_steps=age),
                    "loop periods old", "measurement_age_steps")


def test_robust_stability_with_ages_up_to_250_is_refused_before_it_starts():
    ages = ds.UncertaintySet(measurement_age_steps=(0.0, 250.0))
    refused_quickly(lambda: ds.robust_stability(ds.ModuleConstants(), ds.IMPROVED_DESIGN, ages), "250 loop periods")


def test_the_default_robustness_checks_stay_affordable():
    assert ds.robust_stability(ds.ModuleConstants(), ds.IMPROVED_DESIGN, points=9).worst_radius < 1.0


@pytest.mark.parametrize("steps", [10**9, 10**7])
def test_simulate_sizes_a_broadcast_reference_before_copying_it(plant, steps):
    """A broadcast (steps, 3) reference is free; its copy was 22 GiB before the size check."""
    references = np.broadcast_to([0.0, 0.0, 1.0], (steps, 3))
    refused_quickly(lambda: ds.simulate(plant, references), f"{steps} steps")


def test_simulate_refuses_a_run_that_would_take_too_long(plant):
    """Small in memory (1.5 GiB is allowed), far too long: 1e7 steps of the loop."""
    references = np.zeros((10**6, 3))
    refused_quickly(lambda: ds.simulate(plant, references, trials=1000), "1000 trials")
    refused_quickly(lambda: ds.simulate(plant, np.broadcast_to(0.0, (2 * 10**5, 3))), "200000 steps",
                    "MAX_SECONDS")


def test_any_array_argument_past_max_bytes_is_refused_before_its_copy(plant):
    huge = np.broadcast_to(0.0, (10**5, 10**5))
    for call, name in ((lambda: ds.rmse(huge, huge), None), (lambda: ds.settling_time(huge[0], huge, 1.0), None),
                       (lambda: ds.simulate(plant, np.broadcast_to(0.0, (10**5, 10**5))), "references")):
        try:
            call()
        except (ValueError, TypeError) as error:
            assert "Memory" not in type(error).__name__
            if name:
                assert name in str(error)
        # rmse and settling_time may answer: what matters is no MemoryError and no 75 GiB copy


# --- Read-only where WPILib's objects cannot be changed ----------------------------------------------------

@pytest.fixture
def paper_loop(plant):
    return ds.PAPER_DESIGN.loop(plant)


GAINS = [("controller", name) for name in ("K", "A_d", "B_d", "Q", "R", "S")] + \
        [("feedforward", name) for name in ("A_d", "B_d", "B_pinv")] + \
        [("observer", name) for name in ("K", "A_d", "B_d", "C", "D", "Q_d", "R_d", "P_prior", "P_posterior",
                                         "predictor_gain")]


@pytest.mark.parametrize("component, name", GAINS)
def test_gains_and_model_arrays_cannot_be_changed_in_place(paper_loop, component, name):
    array = getattr(getattr(paper_loop, component), name)
    before = array.copy()
    with pytest.raises(ValueError, match="read-only"):
        array *= 2  # K /= 2 changed the controller
    with pytest.raises(ValueError, match="read-only"):
        array[0, 0] = 1.0
    np.testing.assert_array_equal(getattr(getattr(paper_loop, component), name), before)


@pytest.mark.parametrize("component, name", [g for g in GAINS if g != ("controller", "K")]
                         + [("controller", "dt"), ("feedforward", "dt"), ("observer", "dt")])
def test_gains_and_settings_cannot_be_reassigned(paper_loop, component, name):
    obj = getattr(paper_loop, component)
    before = getattr(obj, name)
    with pytest.raises(AttributeError, match=f"{name} is fixed when the"):
        setattr(obj, name, before * 2)
    assert getattr(obj, name) is before


def test_the_lqr_gain_can_be_set_only_to_a_checked_gain(paper_loop):
    lqr = paper_loop.controller
    before = lqr.K
    for bad, error in ((np.zeros((3, 3)), ValueError), ([[np.nan] * 3] * 2, ValueError), ("K", TypeError),
                       (np.ones((2, 3)) * 1j, TypeError)):
        with pytest.raises(error, match="K must"):
            lqr.K = bad
        assert lqr.K is before
    mine = np.array(before) * 0.5
    lqr.K = mine  # WPILib's gain, say (tests/test_lqr.py)
    mine[0, 0] = 99.0
    assert lqr.K[0, 0] != 99.0 and not lqr.K.flags.writeable  # a read-only copy, not the caller's array


@pytest.mark.parametrize("name", ["observer", "controller", "feedforward", "dt", "nstates", "ninputs"])
def test_a_loops_components_and_settings_cannot_be_reassigned(plant, paper_loop, name):
    """A 0.01 s filter assigned to a 0.02 s loop would step in it without any check."""
    other = ds.PAPER_DESIGN.replace(dt=0.01).loop(plant)
    before = getattr(paper_loop, name)
    with pytest.raises(AttributeError, match=f"StateSpaceLoop.{name} is fixed"):
        setattr(paper_loop, name, getattr(other, name))
    assert getattr(paper_loop, name) is before


# --- Every message names the argument: a test over the public API -----------------------------------------

class Wrong:
    """No number, no array, no plant: what a careless call passes."""

    def __repr__(self):
        return "<Wrong>"


# Valid values for the parameters without defaults, by name; every other parameter keeps its default.
def valid_arguments(plant):
    loop = ds.PAPER_DESIGN.loop(plant)
    return {
        "plant": plant, "true_plant": plant, "design": ds.PAPER_DESIGN, "constants": ds.ModuleConstants(),
        "model": ds.ModuleConstants(), "dt": 0.02, "angle": 1.0, "x_max": (0.5, 0.5, 0.1), "u_max": (12.0, 12.0),
        "state_std": (1.0, 1.0, 0.1), "meas_std": (0.1, 0.1, 0.01), "references": np.zeros((5, 3)),
        "t": np.arange(5.0), "signal": np.ones(5), "target": 1.0, "a": np.ones((2, 3)), "b": np.ones((2, 3)),
        "u": np.zeros(2), "A": plant.A, "B": plant.B, "C": plant.C, "Q": np.eye(3), "R": np.eye(3),
        "delay": 0.0, "measurement_delay": 0.0, "value": 1.0, "v": (1.0, 2.0), "max_voltage": 12.0,
        "goal_degrees": 10.0, "current_degrees": 0.0, "speed": 1.0, "x": np.zeros(3), "digits": 3,
        "uncertainty": ds.UNCERTAINTY, "wanted": np.array([1.0, 2.0]), "t_final": 1.0, "x0": (0.0, 0.0, 0.0),
        "max_values": (1.0, 2.0), "max_input": 12.0, "kv": 0.02, "ka": 0.002, "current_angle": 0.0,
        "controller": loop.controller, "feedforward": loop.feedforward, "observer": loop.observer,
        "result": ds.simulate(plant, np.zeros((5, 3))), "answer": 1.0,
    }


# Result records (built by the package, not by a user) and enums; sysid and the robot code have their own
# hostile-input tests (tests/test_sysid.py, tests/test_robot.py); plots and widgets draw.
NOT_CALLED = {"SimulationResult", "TurnEnvelope", "TurnPlan", "TurnSummary", "RobustStability", "Stability"}
NOT_CALLED_MODULES = ("diffswerve_lite.sysid", "diffswerve_lite.robot", "diffswerve_lite.interactive",
                      "diffswerve_lite.plots", "diffswerve_lite.printing")
WRONG_VALUES = [Wrong(), np.zeros((7, 7)), math.nan, 1j, "x", 10**400, [math.inf, 1.0], None, np.float64("nan")]


def public_calls():
    import inspect

    from diffswerve_lite import exercises
    found = [(name, getattr(ds, name)) for name in ds.__all__
             if inspect.isfunction(getattr(ds, name)) or inspect.isclass(getattr(ds, name))]
    found += [(f"exercises.{name}", getattr(exercises, name)) for name in dir(exercises) if name.startswith("check_")]
    return [(name, call) for name, call in found
            if name not in NOT_CALLED and not getattr(call, "__module__", "").startswith(NOT_CALLED_MODULES)]


def test_the_api_walk_reaches_the_package():
    names = {name for name, _ in public_calls()}
    assert {"simulate", "LQR", "KalmanFilter", "StateSpaceLoop", "loop_radii", "exercises.check_a_matrix"} <= names
    assert len(names) > 50


SLOW_CALLS = {"exercises.check_settling_time", "turn_envelope", "exercises.check_delay_radius"}  # 3 to 13 s each


@pytest.mark.parametrize("name, call", [pytest.param(name, call, id=name,
                                                     marks=[pytest.mark.slow] * (name in SLOW_CALLS))
                                        for name, call in public_calls()])
def test_every_message_names_a_parameter_of_the_signature(plant, name, call):
    """Each public call, each of its parameters in turn given a wrong type, shape or value: a refusal is a
    TypeError or ValueError whose message names a parameter of that call's signature (never an internal
    variable such as A, or numpy's broadcast message); a checker answers with a Feedback naming it."""
    import inspect
    import re
    import warnings
    valid = valid_arguments(plant)
    wrong = []
    parameters = [p for p in inspect.signature(call).parameters.values()
                  if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    required = {p.name: valid[p.name] for p in parameters if p.default is p.empty}
    if name == "FrictionPlant":
        required["constants"] = ds.CoupledConstants()
    names = [p.name for p in parameters]
    for parameter in parameters:
        for value in WRONG_VALUES:
            arguments = {**required, parameter.name: value}
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    result = call(**arguments)
            except (TypeError, ValueError) as error:
                message = str(error)
                if not any(re.search(rf"(?<![\w.]){re.escape(n)}(?!\w)", message) for n in names):
                    wrong.append((name, parameter.name, repr(value)[:12], message[:120]))
            except Exception as error:  # noqa: BLE001 - what the test is looking for
                wrong.append((name, parameter.name, repr(value)[:12], f"{type(error).__name__}: {error}"[:120]))
            else:
                if parameter.annotation == "int" and isinstance(value, int):
                    continue  # a huge integer is a seed like any other (numpy takes it)
                if name.startswith("exercises.") and parameter.name != "answer":
                    message = result.message
                    if not (message.startswith("That cannot be checked") and parameter.name in message):
                        wrong.append((name, parameter.name, repr(value)[:12], result.message[:120]))
    assert not wrong, "\n".join(map(str, wrong))
