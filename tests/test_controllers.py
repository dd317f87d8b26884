"""Paper section 4: feedforward (eq. 29), Bryson/LQR (eqs. 30-31), Kalman filter, loop."""

import math

import control
import numpy as np
import pytest
import scipy.integrate

import diffswerve_lite as ds

DT = 0.02


@pytest.fixture
def plant():
    return ds.plant_model()


def test_bryson_weights():
    np.testing.assert_allclose(ds.bryson([0.1, 0.1, 0.01]), np.diag([100.0, 100.0, 1e4]))
    np.testing.assert_allclose(ds.bryson([12, 12]), np.diag([1 / 144, 1 / 144]))
    np.testing.assert_array_equal(ds.bryson([math.inf, 2.0]), np.diag([0.0, 0.25]))


def test_lqr_gain_solves_the_riccati_equation(plant):
    lqr = ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT)
    A, B, Q, R, S = lqr.A_d, lqr.B_d, lqr.Q, lqr.R, lqr.S
    residual = A.T @ S @ A - S - A.T @ S @ B @ np.linalg.solve(B.T @ S @ B + R, B.T @ S @ A) + Q
    assert np.abs(residual).max() < 1e-8 * np.abs(S).max()
    assert lqr.K.shape == (2, 3)
    assert np.all(np.abs(lqr.closed_loop_eigenvalues) < 1)


def test_lqr_calculate_is_k_times_error(plant):
    lqr = ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT)
    x, r = np.array([1.0, 2.0, 0.1]), np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(lqr.calculate(x, r), lqr.K @ (r - x))
    np.testing.assert_allclose(lqr.u, lqr.K @ (r - x))
    stack = lqr.calculate(np.column_stack([x, r]), r)  # trials as columns
    np.testing.assert_allclose(stack[:, 0], lqr.K @ (r - x))
    np.testing.assert_allclose(stack[:, 1], 0.0)
    lqr.reset()
    np.testing.assert_array_equal(lqr.u, 0.0)


def test_feedforward_holds_a_steady_speed(plant):
    ff = ds.PlantInversionFeedforward(plant, DT)
    v = 100.0  # motor rad/s, opposite motors: the wheel spins, theta holds
    r = np.array([v, -v, 0.0])
    ff.reset(r)
    np.testing.assert_allclose(ff.calculate(r), [0.023 * v, -0.023 * v], rtol=1e-9)  # V = kv v


def test_feedforward_does_nothing_for_a_bare_theta_step(plant):
    """The paper's reference (velocities 0, theta stepped) is not reachable in one step."""
    ff = ds.PlantInversionFeedforward(plant, DT)
    u = ff.calculate(np.array([0.0, 0.0, math.pi / 2]))
    assert np.abs(u).max() < 1e-4  # volts, for a 90 degree turn


def test_feedforward_uses_discrete_matrices(plant):
    ff = ds.PlantInversionFeedforward(plant, DT)
    r, r_next = np.array([0.0, 0.0, 0.0]), np.array([50.0, -50.0, 0.0])  # reachable in one step
    u = ff.calculate(r_next, r)
    np.testing.assert_allclose(ff.A_d @ r + ff.B_d @ u, r_next, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(ff.r, r_next)  # stored for the next call
    u_continuous = np.linalg.pinv(plant.B) @ (r_next - plant.A @ r)
    assert not np.allclose(u, u_continuous)


def test_kalman_gain_and_steady_covariance(plant):
    kf = ds.KalmanFilter(plant, (0.1, 0.1, 0.1), (0.01, 0.01, 0.01), DT)
    assert kf.K.shape == (3, 3)
    np.testing.assert_allclose(kf.R_d, np.eye(3) * 1e-4 / DT)
    # P is a fixed point of correct-then-predict.
    P0 = kf.P.copy()
    kf.correct(np.zeros(2), np.zeros(3))
    kf.predict(np.zeros(2))
    np.testing.assert_allclose(kf.P, P0, rtol=1e-9, atol=1e-15)
    kf.reset([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(kf.xhat, [1.0, 2.0, 3.0])


def test_van_loan_matches_the_integral():
    A, Q, dt = np.array([[-3.0, 0.0], [1.0, 0.0]]), np.diag([2.0, 0.5]), 0.1
    A_d, Q_d = ds.discretize_aq(A, Q, dt)
    s = np.linspace(0, dt, 2001)
    from scipy.linalg import expm
    integrand = np.array([expm(A * t) @ Q @ expm(A * t).T for t in s])
    np.testing.assert_allclose(Q_d, scipy.integrate.trapezoid(integrand, s, axis=0), rtol=1e-6)
    np.testing.assert_allclose(A_d, expm(A * dt), rtol=1e-12)


def test_kalman_batch_equals_single_runs(plant):
    kf = ds.KalmanFilter(plant, (0.1, 0.1, 0.1), (0.01, 0.01, 0.01), DT)
    ys = np.random.default_rng(0).normal(size=(3, 4))  # four trials as columns
    kf.reset(np.zeros((3, 4)))
    kf.correct(np.ones(2), ys)
    kf.predict(np.ones(2))
    kf.correct(np.ones(2), ys)
    stacked = kf.xhat.copy()
    for i in range(4):
        kf.reset()
        kf.correct(np.ones(2), ys[:, i])
        kf.predict(np.ones(2))
        kf.correct(np.ones(2), ys[:, i])
        np.testing.assert_allclose(stacked[:, i], kf.xhat, rtol=1e-12)


def test_desaturate_keeps_the_ratio():
    np.testing.assert_allclose(ds.desaturate([24.0, -6.0], 12.0), [12.0, -3.0])
    np.testing.assert_allclose(ds.desaturate([5.0, -6.0], 12.0), [5.0, -6.0])
    # Two trials as columns: the first is scaled by 1/2, the second is inside the limit.
    np.testing.assert_allclose(ds.desaturate([[24.0, 1.0], [12.0, 2.0]], 12.0),
                               [[12.0, 1.0], [6.0, 2.0]])


def make_loop(plant, max_voltage=12.0):
    return ds.StateSpaceLoop(controller=ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT),
                             feedforward=ds.PlantInversionFeedforward(plant, DT),
                             observer=ds.KalmanFilter(plant, (0.1, 0.1, 0.1), (0.01, 0.01, 0.01), DT),
                             max_voltage=max_voltage)


def test_loop_reset_and_step(plant):
    loop = make_loop(plant)
    loop.reset([1.0, 1.0, 0.5])
    np.testing.assert_array_equal(loop.xhat, [1.0, 1.0, 0.5])
    np.testing.assert_array_equal(loop.next_r, 0.0)
    np.testing.assert_array_equal(loop.feedforward.r, [1.0, 1.0, 0.5])
    np.testing.assert_array_equal(loop.u, 0.0)
    loop.set_next_r([200.0, 200.0, 0.5])
    loop.correct([1.0, 1.0, 0.5])
    loop.predict()
    assert np.abs(loop.u).max() == pytest.approx(12.0)  # saturated
    assert loop.u[0] == pytest.approx(loop.u[1])


def test_loop_rejects_components_for_another_period(plant):
    with pytest.raises(ValueError, match="observer.dt must equal controller.dt"):
        ds.StateSpaceLoop(ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT), ds.PlantInversionFeedforward(plant, DT),
                          ds.KalmanFilter(plant, (0.1, 0.1, 0.1), (0.01, 0.01, 0.01), 0.01))


def test_simulate_tracks_a_reachable_reference(plant):
    r = np.tile([100.0, -100.0, 0.0], (200, 1))
    result = ds.simulate(plant, r, x0=[100.0, -100.0, 0.0])
    assert np.abs(result.x[:, 0] - 100.0).max() < 1.0
    assert result.t[-1] == pytest.approx(199 * DT)


def test_simulate_trials_are_independent_and_seeded(plant):
    r = np.tile([0.0, 0.0, 1.0], (50, 1))
    a = ds.simulate(plant, r, trials=5, seed=4)
    b = ds.simulate(plant, r, trials=5, seed=4)
    c = ds.simulate(plant, r, trials=5, seed=5)
    assert a.x.shape == (5, 50, 3) and a.u.shape == (5, 50, 2) and a.y.shape == (5, 50, 3)
    np.testing.assert_array_equal(a.y, b.y)
    assert not np.allclose(a.y, c.y)
    assert not np.allclose(a.y[0], a.y[1])


def test_simulate_batch_equals_one_trial_with_the_same_noise(plant):
    """Trial i of a batch equals a single run fed the same noise: the loop is the same code."""
    r = np.tile([0.0, 0.0, 1.0], (40, 1))
    batch = ds.simulate(plant, r, trials=3, seed=9)
    loop = make_loop(plant)
    sampled = ds.discretize(plant, DT)
    noise = batch.y - batch.x
    for i in range(3):
        loop.reset(np.zeros(3))
        x = np.zeros(3)
        for k in range(40):
            loop.set_next_r(r[k])
            loop.correct(x + noise[i, k])
            loop.predict()
            np.testing.assert_allclose(loop.u, batch.u[i, k], rtol=1e-10, atol=1e-12)
            x = sampled.A @ x + sampled.B @ loop.u


def test_simulate_true_plant_mismatch_leaves_an_error(plant):
    true = ds.plant_model(ds.ModuleConstants(kv=0.023 * 1.2))
    r = np.tile([200.0, -200.0, 0.0], (300, 1))
    result = ds.simulate(plant, r, x0=[200.0, -200.0, 0.0], true_plant=true)
    assert abs(result.x[-1, 0] - 200.0) > 1.0  # the model error shows as a steady error


def test_current_reference_feedback_tracks_a_consistent_profile_exactly(plant):
    """With feedback on r_k the loop lands on the profile; WPILib's r_{k+1} form pushes twice."""
    r = ds.profiled_turn(ds.ModuleConstants(), DT, math.pi / 2, hold=0.1)
    quiet = ds.Design(dt=DT, meas_std=(1e-9,) * 3, x_max=(1.0, 1.0, 0.002))
    current = ds.simulate(plant, r, quiet.replace(feedback_reference="current"))
    np.testing.assert_allclose(current.x[1:], r[:-1], atol=1e-4)
    nxt = ds.simulate(plant, r, quiet.replace(feedback_reference="next"))
    assert np.abs(nxt.x[1:, 0] - r[:-1, 0]).max() > 10.0  # rad/s of overshoot


def test_the_loop_estimates_an_input_error_with_an_augmented_observer(plant):
    lqr, ff = ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), DT), ds.PlantInversionFeedforward(plant, DT)
    plain = ds.StateSpaceLoop(lqr, ff, ds.KalmanFilter(plant, (0.1,) * 3, (0.01,) * 3, DT))
    assert not plain.estimates_input_error and plain.input_error is None
    augmented = ds.augment_with_input_error(plant)
    assert augmented.state_labels[3:] == ["V_top_error", "V_bottom_error"]
    loop = ds.StateSpaceLoop(lqr, ff, ds.KalmanFilter(augmented, (0.1,) * 3 + (1.0, 1.0), (0.01,) * 3, DT))
    assert loop.estimates_input_error
    loop.reset([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(loop.xhat, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(loop.input_error, [0.0, 0.0])
    # The estimate is subtracted from u: a known input error of 1 V on the top motor lowers its input by 1 V.
    loop.observer.xhat = [1.0, 2.0, 3.0, 1.0, 0.0]
    loop.set_next_r([1.0, 2.0, 3.0])
    loop.predict()
    without = ds.StateSpaceLoop(lqr, ff, ds.KalmanFilter(plant, (0.1,) * 3, (0.01,) * 3, DT))
    without.reset([1.0, 2.0, 3.0])
    without.set_next_r([1.0, 2.0, 3.0])
    without.predict()
    np.testing.assert_allclose(loop.u, without.u - [1.0, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match=r"observer was designed for a plant with 4 states, expected 3 "
                                         r"\(the controller's\) or 5"):
        ds.StateSpaceLoop(lqr, ff, ds.KalmanFilter(control.ss(np.eye(4) * -1, np.ones((4, 2)), np.eye(3, 4), 0),
                                                   (0.1,) * 4, (0.01,) * 3, DT))


@pytest.mark.parametrize("x_max, dt", [((20.0, 20.0, 0.001), 0.005), ((100.0, 100.0, 1e-4), 0.005)])
def test_gain_refinement_is_silent_and_small_where_its_solve_is_ill_conditioned(plant, x_max, dt):
    """The slider of notebook 04 reaches designs where the Newton step's Lyapunov solve is near singular:
    no warning reaches the student (warnings are errors here), and K stays dlqr's to 1e-5."""
    lqr = ds.LQR(plant, x_max, (12, 12), dt)
    K_dlqr, _, _ = control.dlqr(lqr.A_d, lqr.B_d, lqr.Q, lqr.R)
    np.testing.assert_allclose(lqr.K, K_dlqr, rtol=0, atol=1e-5 * np.abs(K_dlqr).max())


def test_reprs_show_the_matrices(plant):
    loop = ds.IMPROVED_DESIGN.loop(plant)
    text = repr(loop)
    assert text.startswith("StateSpaceLoop(dt=0.02 s, max_voltage=12 V, input_error=estimated")
    for row in loop.controller.K:  # the LQR's K, row by row, at 4 decimals
        assert " ".join(f"{v:.4f}" for v in row) in " ".join(repr(loop.controller).split())
    assert "steady-state K =" in repr(loop.observer) and "5 states" in repr(loop.observer)
    assert "-0." not in repr(loop.feedforward).replace("-0.0", "")  # no "-0." for what prints as zero
    result = ds.simulate(plant, np.zeros((10, 3)), trials=3)
    assert repr(result) == ("SimulationResult(10 steps of 0.02 s, t = 0 .. 0.18 s, 3 trials; x (3, 10, 3), "
                            "y (3, 10, 3), xhat (3, 10, 3), u (3, 10, 2), r (10, 3))")


def test_simulate_squeeze_keeps_or_drops_the_trials_axis_as_python_control(plant):
    refs = np.tile([0.0, 0.0, 0.5], (20, 1))
    squeezed, kept = ds.simulate(plant, refs), ds.simulate(plant, refs, squeeze=False)
    assert squeezed.x.shape == (20, 3) and kept.x.shape == (1, 20, 3) and kept.u.shape == (1, 20, 2)
    np.testing.assert_array_equal(kept.x[0], squeezed.x)
    assert ds.simulate(plant, refs, trials=2, squeeze=True).x.shape == (2, 20, 3)  # N > 1 keeps it always
    assert ds.simulate(plant, refs, squeeze=None).x.shape == (20, 3)  # None: the default, as python-control's
    with pytest.raises(TypeError, match="squeeze must be True, False or None"):
        ds.simulate(plant, refs, squeeze="no")


def test_turn_summary_row_lines_up_under_its_header(plant):
    run = ds.simulate(plant, ds.profiled_turn(ds.ModuleConstants(), 0.02, math.pi / 2), ds.IMPROVED_DESIGN)
    row = ds.printing.turn_summary_row(ds.turn_summary(run, math.pi / 2))
    assert len(row) == len(ds.printing.TURN_SUMMARY_HEADER)
    with pytest.raises(TypeError, match="summary must be a TurnSummary"):
        ds.printing.turn_summary_row(run)


def test_the_loops_settings_are_fixed_at_construction_as_wpilibs(plant):
    loop = ds.PAPER_DESIGN.loop(plant)
    for name, value in (("max_voltage", -1.0), ("feedback_reference", "current"), ("measurement_delay_steps", 2)):
        with pytest.raises(AttributeError):
            setattr(loop, name, value)
    assert (loop.max_voltage, loop.feedback_reference, loop.measurement_delay_steps) == (12.0, "next", 0)


def test_the_loops_components_must_share_one_plant(plant):
    design = ds.PAPER_DESIGN
    other = ds.plant_model(ds.ModuleConstants(ka=0.002))
    lqr, ff, kf = design.lqr(plant), ds.PlantInversionFeedforward(plant, DT), design.kalman(plant)
    ds.StateSpaceLoop(lqr, ff, kf)  # one plant: accepted
    for parts in ((lqr, ds.PlantInversionFeedforward(other, DT), kf), (lqr, ff, design.kalman(other)),
                  (lqr, ff, ds.IMPROVED_DESIGN.kalman(other))):
        with pytest.raises(ValueError, match="was designed for another plant than the controller"):
            ds.StateSpaceLoop(*parts)
    # Five states that are not the plant augmented with an input error: refused too.
    five = control.ss(np.eye(5) * -1.0, np.ones((5, 2)), np.eye(3, 5), 0)
    with pytest.raises(ValueError, match="observer was designed for another plant"):
        ds.StateSpaceLoop(lqr, ff, ds.KalmanFilter(five, (0.1,) * 5, (0.01,) * 3, DT))


@pytest.mark.parametrize("dt, error", [(0.0, ValueError), (-0.02, ValueError), ("a", TypeError),
                                       (math.nan, ValueError)])
def test_delay_in_steps_checks_dt(dt, error):
    with pytest.raises(error, match="dt must"):
        ds.delay_in_steps(0.02, dt)
