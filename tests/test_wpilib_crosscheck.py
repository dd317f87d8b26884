"""Every design and every closed-loop step agrees with robotpy-wpimath to 1e-9 relative (the loop's
u over random designs to 1e-8); where a wide design differs more, a Riccati residual says which is right."""

import math

import numpy as np
import pytest

import diffswerve_lite as ds
from wpilib_oracle import assert_close, require, wpilib_loop, wpilib_parts, wpilib_system

require()  # the whole module skips without robotpy-wpimath
from wpimath.controller import LinearPlantInversionFeedforward_3_2, LinearQuadraticRegulator_3_2  # noqa: E402
from wpimath.system import LinearSystem_3_2_1  # noqa: E402

# (constants, dt, x_max, u_max, state_std, meas_std): the paper's design first.
CASES = {
    "paper": (ds.ModuleConstants(), 0.020, (0.1, 0.1, 0.01), (12, 12), (0.1, 0.1, 0.1),
              (0.01, 0.01, 0.01)),
    "fast_loop": (ds.ModuleConstants(kv=0.02, ka=0.003, turn_ratio=1 / 20), 0.005,
                  (0.5, 0.5, 0.05), (10, 10), (0.5, 0.5, 0.02), (0.05, 0.05, 0.002)),
    "reversed_ratio": (ds.ModuleConstants(kv=0.03, ka=0.0005, turn_ratio=-1 / 15), 0.010,
                       (1.0, 2.0, 0.1), (12, 6), (1.0, 1.0, 0.1), (0.02, 0.03, 0.001)),
    "ignore_velocity": (ds.ModuleConstants(kv=0.018, ka=0.002, turn_ratio=1 / 35), 0.020,
                        (math.inf, math.inf, 0.02), (12, 12), (0.2, 0.2, 0.05), (0.1, 0.1, 0.01)),
}


@pytest.fixture(params=list(CASES), ids=list(CASES))
def case(request):
    constants, dt, x_max, u_max, state_std, meas_std = CASES[request.param]
    return ds.plant_model(constants), dt, x_max, u_max, state_std, meas_std


def test_discretization_matches_linear_system(case):
    plant, dt, *_ = case
    system = wpilib_system(plant)
    sampled = ds.discretize(plant, dt)
    x, u = np.array([3.0, -1.0, 0.2]), np.array([4.0, 7.5])
    assert_close(sampled.A @ x + sampled.B @ u, system.calculateX(x, u, dt))


def test_lqr_gain_matches(case):
    plant, dt, x_max, u_max, state_std, meas_std = case
    _, wp_lqr, _, _ = wpilib_parts(plant, dt, x_max, u_max, state_std, meas_std)
    lqr = ds.LQR(plant, x_max, u_max, dt)
    assert_close(lqr.K, wp_lqr.K())
    x, r = np.array([1.0, -2.0, 0.3]), np.array([0.0, 5.0, 1.0])
    assert_close(lqr.calculate(x, r), wp_lqr.calculate(x, r))


def test_latency_compensation_matches(case):
    plant, dt, x_max, u_max, state_std, meas_std = case
    _, wp_lqr, _, _ = wpilib_parts(plant, dt, x_max, u_max, state_std, meas_std)
    # robotpy binds latencyCompensate for 1- and 2-output plants only; it uses just A and B.
    one_output = LinearSystem_3_2_1(np.asarray(plant.A), np.asarray(plant.B),
                                    np.asarray(plant.C)[:1], np.asarray(plant.D)[:1])
    lqr = ds.LQR(plant, x_max, u_max, dt)
    lqr.latency_compensate(0.5 * dt)
    wp_lqr.latencyCompensate(one_output, dt, 0.5 * dt)
    assert_close(lqr.K, wp_lqr.K())


def test_kalman_covariance_and_steps_match(case):
    plant, dt, x_max, u_max, state_std, meas_std = case
    _, _, wp_kf, _ = wpilib_parts(plant, dt, x_max, u_max, state_std, meas_std)
    kf = ds.KalmanFilter(plant, state_std, meas_std, dt)
    assert_close(kf.P, wp_kf.P())
    rng = np.random.default_rng(1)
    for _ in range(20):
        u, y = rng.normal(size=2) * 6, rng.normal(size=3) * 10
        kf.correct(u, y)
        wp_kf.correct(u, y)
        assert_close(kf.xhat, wp_kf.xhat())
        assert_close(kf.P, wp_kf.P())
        kf.predict(u)
        wp_kf.predict(u, dt)
        assert_close(kf.xhat, wp_kf.xhat())
        assert_close(kf.P, wp_kf.P())


def test_kalman_set_p_correct_predict_reset_in_any_order_match(case):
    """A P that is set (and an estimate) takes effect on the next correct, as WPILib's setP does."""
    plant, dt, x_max, u_max, state_std, meas_std = case
    _, _, wp_kf, _ = wpilib_parts(plant, dt, x_max, u_max, state_std, meas_std)
    kf = ds.KalmanFilter(plant, state_std, meas_std, dt)
    rng = np.random.default_rng(7)
    for _ in range(60):
        action = rng.choice(["set_p", "P", "set_xhat", "correct", "predict", "reset"],
                            p=[0.1, 0.1, 0.05, 0.35, 0.3, 0.1])
        u, y = rng.normal(size=2) * 6, rng.normal(size=3) * 10
        if action in ("set_p", "P"):
            root = rng.normal(size=(3, 3)) * 10.0 ** rng.uniform(-3, 2)
            P = root @ root.T
            kf.set_p(P) if action == "set_p" else setattr(kf, "P", P)
            P[0, 0] += 1e3  # the caller's array is not the filter's
            wp_kf.setP(root @ root.T)
        elif action == "set_xhat":
            x = rng.normal(size=3) * 5
            kf.set_xhat(x)
            wp_kf.setXhat(x.copy())
            x[:] = 0.0
        elif action == "correct":
            kf.correct(u, y)
            wp_kf.correct(u, y)
        elif action == "predict":
            kf.predict(u)
            wp_kf.predict(u, dt)
        else:
            kf.reset()
            wp_kf.reset()
        assert_close(kf.xhat, wp_kf.xhat())
        assert_close(kf.P, wp_kf.P())


def test_kalman_steady_gain_is_wpilib_filter_form(case):
    """K moves the estimate by K (y - C x_hat): compare one correction from x_hat = 0."""
    plant, dt, x_max, u_max, state_std, meas_std = case
    _, _, wp_kf, _ = wpilib_parts(plant, dt, x_max, u_max, state_std, meas_std)
    kf = ds.KalmanFilter(plant, state_std, meas_std, dt)
    for column in range(3):
        y = np.eye(3)[column]
        wp_kf.reset()
        wp_kf.correct(np.zeros(2), y)
        assert_close(kf.K[:, column], wp_kf.xhat())
    assert_close(kf.predictor_gain, kf.A_d @ kf.K)


def test_feedforward_matches(case):
    plant, dt, *_ = case
    wp_ff = LinearPlantInversionFeedforward_3_2(np.asarray(plant.A), np.asarray(plant.B), dt)
    ff = ds.PlantInversionFeedforward(plant, dt)
    r0 = np.array([10.0, -5.0, 0.1])
    ff.reset(r0)
    wp_ff.reset(r0)
    for r_next in ([20.0, -10.0, 0.2], [25.0, 25.0, 0.3], [0.0, 0.0, 0.3]):
        assert_close(ff.calculate(np.array(r_next)), wp_ff.calculate(np.array(r_next)))
    assert_close(ff.calculate(np.array([1.0, 2, 3]), r=np.array([0.5, 0.5, 0.5])),
                 wp_ff.calculate(np.array([0.5, 0.5, 0.5]), np.array([1.0, 2, 3])))


def run_both_loops(plant, dt, x_max, u_max, state_std, meas_std, references, max_voltage=12.0):
    """Step our loop and WPILib's in lockstep on the same true plant and measurements."""
    wp_loop, _ = wpilib_loop(plant, dt, x_max, u_max, state_std, meas_std, max_voltage)
    loop = ds.StateSpaceLoop(controller=ds.LQR(plant, x_max, u_max, dt),
                             feedforward=ds.PlantInversionFeedforward(plant, dt),
                             observer=ds.KalmanFilter(plant, state_std, meas_std, dt), max_voltage=max_voltage)
    sampled = ds.discretize(plant, dt)
    x0 = np.array([1.0, -1.0, 0.05])
    loop.reset(x0)
    wp_loop.reset(x0)
    rng = np.random.default_rng(7)
    x, us = x0.copy(), []
    for r in references:
        y = x + rng.normal(size=3) * np.asarray(meas_std)
        loop.set_next_r(r)
        wp_loop.setNextR(r)
        loop.correct(y)
        wp_loop.correct(y)
        assert_close(loop.xhat, wp_loop.xhat())
        loop.predict()
        wp_loop.predict(dt)
        assert_close(loop.u, wp_loop.U())
        assert_close(loop.xhat, wp_loop.xhat())
        us.append(wp_loop.U())
        x = sampled.A @ x + sampled.B @ wp_loop.U()
    return np.array(us)


def test_closed_loop_matches(case):
    plant, dt, x_max, u_max, state_std, meas_std = case
    references = np.tile([5.0, -5.0, 0.5], (150, 1))
    run_both_loops(plant, dt, x_max, u_max, state_std, meas_std, references)


def test_saturating_closed_loop_matches():
    """A reference far beyond 12 V: both loops scale the whole input vector the same way."""
    plant, dt, _, u_max, state_std, meas_std = (ds.plant_model(), *CASES["paper"][1:])
    references = np.concatenate([np.tile([600.0, 200.0, 0.0], (60, 1)),
                                 np.tile([-100.0, 300.0, 2.0], (60, 1))])
    us = run_both_loops(plant, dt, (0.1, 0.1, 0.001), u_max, state_std, meas_std, references,
                        max_voltage=10.0)
    peaks = np.max(np.abs(us), axis=1)
    assert np.sum(np.isclose(peaks, 10.0)) >= 10, "the trajectory must saturate for many steps"


def test_simulate_matches_wpilib_loop(case):
    """simulate() with one trial equals driving WPILib's loop with the same noise."""
    plant, dt, x_max, u_max, state_std, meas_std = case
    references = np.tile([0.0, 0.0, 1.0], (100, 1))
    design = ds.Design(dt=dt, x_max=x_max, u_max=u_max, state_std=state_std, meas_std=meas_std)
    result = ds.simulate(plant, references, design, seed=3)
    wp_loop, _ = wpilib_loop(plant, dt, x_max, u_max, state_std, meas_std)
    wp_loop.reset(np.zeros(3))
    sampled = ds.discretize(plant, dt)
    x = np.zeros(3)
    for k, r in enumerate(references):
        assert_close(result.x[k], x)
        y = result.y[k]
        wp_loop.setNextR(r)
        wp_loop.correct(y)
        assert_close(result.xhat[k], wp_loop.xhat())
        wp_loop.predict(dt)
        assert_close(result.u[k], wp_loop.U())
        x = sampled.A @ x + sampled.B @ wp_loop.U()


def physical_designs(count, seed):
    """Random designs over the ranges a team would use: FRC motors and gearing, 5-20 ms loops,
    velocity tolerances 0.05-5 rad/s, theta 0.001-0.1 rad, 6-12 V, noise stds over two decades."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        constants = ds.ModuleConstants(kv=rng.uniform(0.01, 0.05), ka=rng.uniform(0.0005, 0.005),
                                       turn_ratio=rng.choice([-1, 1]) / rng.uniform(10, 50))
        yield (ds.plant_model(constants), float(rng.choice([0.005, 0.01, 0.02])),
               (*10 ** rng.uniform(-1.3, 0.7, 2), 10 ** rng.uniform(-3, -1)), tuple(rng.uniform(6, 12, 2)),
               tuple(10 ** rng.uniform(-2, 0, 3)), tuple(10 ** rng.uniform(-3, -1, 3)))


@pytest.mark.slow  # hundreds of designs
def test_random_physical_designs_match():
    """100 seeded random designs: K, P and the feedforward to 1e-9, the loop's u over 40 noisy
    steps to 1e-8 (measured: 4e-11, 5e-13, 1e-15 and 9e-10 at worst over 200 designs)."""
    rng = np.random.default_rng(5)
    for plant, dt, x_max, u_max, state_std, meas_std in physical_designs(100, seed=2024):
        _, wp_lqr, wp_kf, wp_ff = wpilib_parts(plant, dt, x_max, u_max, state_std, meas_std)
        lqr, kf = ds.LQR(plant, x_max, u_max, dt), ds.KalmanFilter(plant, state_std, meas_std, dt)
        assert_close(lqr.K, wp_lqr.K())
        assert_close(kf.P, wp_kf.P())
        ff = ds.PlantInversionFeedforward(plant, dt)
        r0, r1 = np.array([10.0, -5.0, 0.1]), np.array([20.0, -10.0, 0.3])
        ff.reset(r0)
        wp_ff.reset(r0)
        assert_close(ff.calculate(r1), wp_ff.calculate(r1))
        wp_loop, _ = wpilib_loop(plant, dt, x_max, u_max, state_std, meas_std)
        loop = ds.StateSpaceLoop(lqr, ds.PlantInversionFeedforward(plant, dt), kf)
        loop.reset(np.zeros(3))
        wp_loop.reset(np.zeros(3))
        sampled, x, r = ds.discretize(plant, dt), np.zeros(3), np.array([0.0, 0.0, 1.0])
        for _ in range(40):
            y = x + rng.normal(size=3) * np.asarray(meas_std)
            loop.set_next_r(r)
            wp_loop.setNextR(r)
            loop.correct(y)
            wp_loop.correct(y)
            loop.predict()
            wp_loop.predict(dt)
            assert_close(loop.u, wp_loop.U(), rtol=1e-8)
            x = sampled.A @ x + sampled.B @ wp_loop.U()


def gain_residual(K, A, B, Q, R):
    """How far K is from the DARE's optimal gain, relative, in long double: one policy-iteration
    step K' = (R + B'S B)^-1 B'S A, S the cost of K (S = Acl' S Acl + Q + K'RK, Smith doubling),
    moves a near-optimal K by its error (the step converges quadratically). numpy's linalg has no
    long double, so the 2 x 2 inverse is written out."""
    K, A, B, Q, R = (np.asarray(m, dtype=np.longdouble) for m in (K, A, B, Q, R))
    closed = A - B @ K
    S, power = Q + K.T @ R @ K, closed
    for _ in range(80):  # S = sum_k closed'^k (Q + K'RK) closed^k, doubling the terms each time
        S, power = S + power.T @ S @ power, power @ power
    M = R + B.T @ S @ B
    inverse = np.array([[M[1, 1], -M[0, 1]], [-M[1, 0], M[0, 0]]]) / (M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0])
    return float(np.abs(inverse @ (B.T @ S @ A) - K).max() / np.abs(K).max())


@pytest.mark.slow  # hundreds of designs
def test_riccati_residual_shows_which_gain_is_accurate():
    """Wide designs (tolerances 1e-3 to 10, dt to 50 ms): our gain is optimal to 1e-9 in every one,
    and where it differs from WPILib's by more than 1e-8 the difference is WPILib's error.

    Measured before LQR refined python-control's gain with one Newton step: scipy's DARE was the
    less accurate one there, off by up to 3e-7; WPILib's worst is about 5e-8 over these designs."""
    from test_lqr import random_designs
    differing = 0
    for plant, dt, x_max, u_max in list(random_designs(200, seed=0)):
        wp_K = LinearQuadraticRegulator_3_2(np.asarray(plant.A), np.asarray(plant.B), x_max, u_max, dt).K()
        lqr = ds.LQR(plant, x_max, u_max, dt)
        ours = gain_residual(lqr.K, lqr.A_d, lqr.B_d, lqr.Q, lqr.R)
        assert ours <= 1e-9, (x_max, u_max, dt, ours)
        difference = np.abs(lqr.K - wp_K).max() / np.abs(wp_K).max()
        if difference > 1e-8:
            differing += 1
            theirs = gain_residual(wp_K, lqr.A_d, lqr.B_d, lqr.Q, lqr.R)
            assert 0.5 * difference <= theirs <= 2 * difference
    assert differing >= 1  # the sample does hold designs where the two differ
