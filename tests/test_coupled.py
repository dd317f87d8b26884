"""The coupled, friction-aware model (notebook 10): reduction to the paper's, physics, WPILib."""

import math

import numpy as np
import pytest
import scipy.linalg

import diffswerve_lite as ds
from diffswerve_lite.coupled import CoupledConstants, FrictionPlant, coupled_plant_model


@pytest.mark.parametrize("kv, ka, ratio", [(0.023, 0.001, 1 / 28), (0.02, 0.003, -1 / 15), (0.05, 0.0004, 1 / 9)])
def test_equal_mode_constants_reduce_to_the_papers_model(kv, ka, ratio):
    coupled = coupled_plant_model(CoupledConstants(kv=kv, ka_common=ka, ka_differential=ka, turn_ratio=ratio))
    paper = ds.plant_model(ds.ModuleConstants(kv=kv, ka=ka, turn_ratio=ratio))
    for name in "ABCD":
        np.testing.assert_allclose(getattr(coupled, name), getattr(paper, name), rtol=1e-12, atol=1e-12)


def test_each_mode_obeys_eq_6_with_its_own_ka():
    c = CoupledConstants(kv=0.023, ka_common=0.0006, ka_differential=0.0025)
    plant = coupled_plant_model(c)
    A, B = np.asarray(plant.A), np.asarray(plant.B)
    common, differential = np.array([1.0, 1.0]), np.array([1.0, -1.0])
    for mode, ka in ((common, c.ka_common), (differential, c.ka_differential)):
        # both motors at speed 1 in the mode, 1 V in the mode: a = (V - kv v) / ka in that mode
        accel = A[:2, :2] @ mode + B[:2] @ mode
        np.testing.assert_allclose(accel, mode * (1.0 - c.kv) / ka, rtol=1e-12)
    assert A[0, 1] != 0.0 and B[0, 1] != 0.0  # coupled
    assert c.mode_ratio == pytest.approx(0.0025 / 0.0006)


def test_from_mode_ratio_keeps_the_geometric_mean():
    c = CoupledConstants.from_mode_ratio(3.0)
    assert c.mode_ratio == pytest.approx(3.0)
    assert math.sqrt(c.ka_common * c.ka_differential) == pytest.approx(0.001)
    assert CoupledConstants.from_mode_ratio(1.0).ka_common == pytest.approx(0.001)


@pytest.mark.parametrize("bad, error", [({"ka_common": 0.0}, ValueError), ({"ks": -0.1}, ValueError),
                                        ({"kv": "a"}, TypeError), ({"ka_differential": math.nan}, ValueError)])
def test_bad_constants_are_refused(bad, error):
    with pytest.raises(error, match=next(iter(bad))):
        CoupledConstants(**bad)


def test_bad_plant_arguments_are_refused():
    with pytest.raises(TypeError, match="constants"):
        coupled_plant_model(ds.ModuleConstants())
    with pytest.raises(TypeError, match="constants"):
        FrictionPlant("no")
    with pytest.raises(ValueError, match="mode_ratio"):
        CoupledConstants.from_mode_ratio(-1.0)
    with pytest.raises(ValueError, match="dt"):
        FrictionPlant(CoupledConstants()).sampled(0.0)


def test_without_friction_the_step_is_the_zero_order_hold():
    c = CoupledConstants.from_mode_ratio(2.0)
    plant, dt = coupled_plant_model(c), 0.02
    block = scipy.linalg.expm(np.block([[plant.A, plant.B], [np.zeros((2, 5))]]) * dt)
    x, u = np.array([30.0, -5.0, 0.4]), np.array([3.0, -7.0])
    np.testing.assert_allclose(FrictionPlant(c).sampled(dt).step(x, u), block[:3, :3] @ x + block[:3, 3:] @ u,
                               rtol=1e-12)


def test_static_friction_holds_a_motor_below_ks_and_loses_ks_when_moving():
    step = FrictionPlant(CoupledConstants(ks=0.3)).sampled(0.02).step
    x = np.zeros(3)
    for _ in range(50):
        x = step(x, np.array([0.25, 0.25]))  # below ks on both motors: stuck
    assert np.array_equal(x, np.zeros(3))
    for _ in range(200):
        x = step(x, np.array([1.3, 1.3]))  # 1 V left after friction: v -> 1 / kv
    np.testing.assert_allclose(x[:2], [1.0 / 0.023] * 2, rtol=1e-6)


def test_friction_stops_a_coasting_motor_at_zero_without_chattering():
    step = FrictionPlant(CoupledConstants.from_mode_ratio(3.0, ks=0.3)).sampled(0.02).step
    x, speeds = np.array([20.0, -3.0, 0.0]), []
    for _ in range(100):
        x = step(x, np.zeros(2))
        speeds.append(x[:2].copy())
    speeds = np.array(speeds)
    assert np.array_equal(speeds[-1], [0.0, 0.0])
    for motor in range(2):  # each speed reaches 0 and stays: never through zero and back
        signs = np.sign(speeds[:, motor])
        assert np.all(np.diff(signs[signs != 0]) == 0)


def test_friction_step_handles_trials_as_columns():
    step = FrictionPlant(CoupledConstants(ks=0.2)).sampled(0.01).step
    x = np.array([[0.0, 5.0], [0.0, -5.0], [0.0, 1.0]])
    u = np.array([[0.1, 0.0], [0.5, 0.0]])
    both = step(x, u)
    for k in range(2):
        np.testing.assert_allclose(both[:, k], step(x[:, k].copy(), u[:, k].copy()), rtol=1e-14)


def test_coupled_model_matches_wpilib_as_a_3_2_3_system():
    pytest.importorskip("wpimath")
    from wpimath.controller import LinearPlantInversionFeedforward_3_2, LinearQuadraticRegulator_3_2
    from wpimath.estimator import KalmanFilter_3_2_3
    from wpimath.system import LinearSystem_3_2_3

    plant, dt = coupled_plant_model(CoupledConstants.from_mode_ratio(2.5)), 0.02
    A, B, C, D = (np.asarray(getattr(plant, m), float) for m in "ABCD")
    system = LinearSystem_3_2_3(A, B, C, D)
    sampled = ds.discretize(plant, dt)
    x, u = np.array([3.0, -1.0, 0.2]), np.array([4.0, 7.5])

    def close(ours, theirs):
        theirs = np.asarray(theirs, float)
        assert np.max(np.abs(np.asarray(ours) - theirs)) <= 1e-9 * np.max(np.abs(theirs))

    close(sampled.A @ x + sampled.B @ u, system.calculateX(x, u, dt))
    close(ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), dt).K,
          LinearQuadraticRegulator_3_2(A, B, (0.1, 0.1, 0.01), (12, 12), dt).K())
    kf = ds.KalmanFilter(plant, (0.1,) * 3, (0.01,) * 3, dt)
    wp_kf = KalmanFilter_3_2_3(system, (0.1,) * 3, (0.01,) * 3, dt)
    close(kf.P, wp_kf.P())
    for column in range(3):  # one correction from x_hat = 0 moves the estimate by K's column
        wp_kf.reset()
        wp_kf.correct(np.zeros(2), np.eye(3)[column])
        close(kf.K[:, column], wp_kf.xhat())
    ff, wp_ff = ds.PlantInversionFeedforward(plant, dt), LinearPlantInversionFeedforward_3_2(A, B, dt)
    r0, r1 = np.array([10.0, -20.0, 0.1]), np.array([40.0, 5.0, 0.2])
    ff.reset(r0)
    wp_ff.reset(r0)
    close(ff.calculate(r1), wp_ff.calculate(r1))


def test_simulate_steps_a_friction_plant_and_matches_the_linear_one_without_friction():
    c = ds.CoupledConstants.from_mode_ratio(2.0)
    plant, refs = ds.plant_model(), np.tile([0.0, 0.0, math.pi / 2], (60, 1))
    linear = ds.simulate(plant, refs, true_plant=ds.coupled_plant_model(c), trials=3)
    stepped = ds.simulate(plant, refs, true_plant=ds.FrictionPlant(c), trials=3)
    np.testing.assert_allclose(stepped.x, linear.x, rtol=1e-12, atol=1e-12)
    with_friction = ds.simulate(plant, refs, true_plant=ds.FrictionPlant(ds.CoupledConstants(ks=0.3)))
    assert np.isfinite(with_friction.x).all()
    assert abs(with_friction.x[-1, 2] - linear.x[0, -1, 2]) > 1e-3  # friction changes the turn


def test_ks_feedforward_cancels_friction_while_moving():
    c = CoupledConstants(ks=0.3)
    compensated = FrictionPlant(c, ks_feedforward=0.3).sampled(0.02).step
    frictionless = FrictionPlant(CoupledConstants()).sampled(0.02).step
    x1 = x2 = np.array([50.0, -20.0, 0.0])
    u = np.array([2.0, -1.0])
    for _ in range(20):
        x1, x2 = compensated(x1, u), frictionless(x2, u)
    np.testing.assert_allclose(x1, x2, rtol=1e-9)
    with pytest.raises(ValueError, match="ks_feedforward"):
        FrictionPlant(c, ks_feedforward=-1.0)


def reference_friction(sampled, x, u):
    """SampledFrictionPlant's friction solved one case at a time, the first consistent case taken (its
    form before the nine cases were batched): the reference the batched solve must equal bit for bit."""
    x, u = np.asarray(x, float).reshape(3, -1), np.asarray(u, float).reshape(2, -1)
    w = sampled.A_d[:2] @ x + sampled.B_d[:2] @ u
    Bv, ks = sampled.B_d[:2], sampled.ks
    if ks == 0.0:
        return np.zeros_like(u)
    tol = 1e-12 * (1.0 + np.abs(w).max())
    chosen = np.full(w.shape, np.nan)
    missing = np.ones(w.shape[1], bool)
    for case in [(a, b) for a in (1.0, -1.0, 0.0) for b in (1.0, -1.0, 0.0)]:
        held = [i for i in range(2) if case[i] == 0.0]
        moving = [i for i in range(2) if case[i] != 0.0]
        f = np.empty_like(w)
        f[...] = np.array(case)[:, None] * ks
        if held:
            inverse = np.linalg.inv(sampled.B_d[np.ix_(held, held)])
            rhs = w[held] - (Bv[np.ix_(held, moving)] @ f[moving] if moving else 0.0)
            f[held] = inverse @ rhs
        v_next = w - Bv @ f
        ok = [np.abs(f[i]) <= ks + tol if case[i] == 0.0 else case[i] * v_next[i] >= -tol for i in range(2)]
        new = ok[0] & ok[1] & missing
        chosen = np.where(new, f, chosen)
        missing &= ~new
    assert not np.isnan(chosen).any()
    return np.clip(chosen, -ks, ks)


@pytest.mark.parametrize("ratio, ks, dt", [(1.0, 0.3, 0.02), (3.0, 0.1, 0.02), (0.3, 0.3, 0.005), (0.5, 0.3, 0.01)])
def test_batched_friction_equals_the_case_by_case_solve_bit_for_bit(ratio, ks, dt):
    # Random states with motors at rest, coasting and driven, every case of the nine reached; tolerance 0.
    sampled = FrictionPlant(CoupledConstants.from_mode_ratio(ratio, ks=ks)).sampled(dt)
    rng = np.random.default_rng(7)
    cases_met = set()
    for trials in (1, 4, 64):
        for scale in (0.0, 1e-3, 1.0, 100.0):
            x = rng.normal(size=(3, trials)) * scale
            x[:2][rng.random((2, trials)) < 0.4] = 0.0
            u = rng.normal(size=(2, trials)) * rng.choice([0.05, 0.3, 1.0, 12.0], size=(2, trials))
            f = sampled.friction(x, u)
            assert np.array_equal(f, reference_friction(sampled, x, u))
            cases_met |= {tuple(c) for c in np.where(np.abs(f) < ks * (1 - 1e-12), 0.0, np.sign(f)).T}
    assert len(cases_met) == 9, f"cases not reached: {cases_met}"
    # The cases' boundaries, as in the one-trial test below: w = B_d f for f on the box's corners and edges, moved
    # by a few times the tolerance (several cases hold there: the order, the tolerance and the clip decide).
    for trials in (5, 64):
        f = rng.choice([-1.0, 1.0], size=(2, trials)) * ks
        free = rng.random(trials) < 0.6
        f[rng.integers(0, 2, trials)[free], np.nonzero(free)[0]] = rng.uniform(-ks, ks, free.sum())
        w = sampled.B_d[:2] @ f
        w = w + rng.choice([-3.0, -1.0, -0.3, 0.0, 0.3, 1.0, 3.0], size=w.shape) * 1e-12 * (1.0 + np.abs(w).max())
        x, u = np.vstack([np.linalg.solve(sampled.A_d[:2, :2], w), np.zeros((1, trials))]), np.zeros((2, trials))
        assert np.array_equal(sampled.friction(x, u), reference_friction(sampled, x, u))
    one = sampled.friction(x[:, 0], u[:, 0])  # a (3,) state gives a (2,) voltage
    assert one.shape == (2,) and np.array_equal(one, reference_friction(sampled, x[:, :1], u[:, :1])[:, 0])


@pytest.mark.parametrize("ratio, ks, dt", [(1.0, 0.3, 0.02), (3.0, 0.1, 0.02), (0.3, 0.3, 0.005), (0.5, 0.3, 0.01)])
def test_one_trial_friction_equals_the_case_by_case_solve_bit_for_bit(ratio, ks, dt):
    # One trial takes its own path (the cases one at a time, Python floats): random states as (3,) vectors and
    # (3, 1) columns, every case of the nine reached, each equal to the one-column reference with tolerance 0
    # and so is the step (with the held motors' zero speeds), to the sign of a zero.
    sampled = FrictionPlant(CoupledConstants.from_mode_ratio(ratio, ks=ks)).sampled(dt)
    rng = np.random.default_rng(8)
    cases_met = set()
    for scale in (0.0, 1e-3, 1.0, 100.0):
        for _ in range(60):
            x = rng.normal(size=3) * scale
            x[:2][rng.random(2) < 0.4] = 0.0
            u = rng.normal(size=2) * rng.choice([0.05, 0.3, 1.0, 12.0], size=2)
            expected = reference_friction(sampled, x[:, None], u[:, None])
            f, column = sampled.friction(x, u), sampled.friction(x[:, None], u[:, None])
            assert f.shape == (2,) and column.shape == (2, 1)
            assert np.array_equal(f, expected[:, 0]) and np.array_equal(column, expected)
            assert np.array_equal(np.signbit(f), np.signbit(expected[:, 0]))
            x_next = sampled.A_d @ x + sampled.B_d @ (u - expected[:, 0])
            x_next[:2][np.abs(expected[:, 0]) < ks * (1 - 1e-12)] = 0.0
            step = sampled.step(x, u)
            assert np.array_equal(step, x_next) and np.array_equal(np.signbit(step), np.signbit(x_next))
            cases_met.add(tuple(np.where(np.abs(f) < ks * (1 - 1e-12), 0.0, np.sign(f))))
    assert len(cases_met) == 9, f"cases not reached: {cases_met}"
    # On the cases' boundaries, where the tolerance, the order of the cases and the clip decide: end speeds
    # w = B_d f (no friction) for a friction f on the box's edges and corners (several cases hold there), moved
    # by a few times the tolerance. x = A_d^-1 w with u = 0 gives that w to about 1e-16 of it.
    A_speeds = sampled.A_d[:2, :2]
    edges = [(a * ks, b * ks) for a in (1.0, -1.0) for b in (1.0, -1.0)]
    edges += [(a * ks, t * ks) for a in (1.0, -1.0) for t in rng.uniform(-1, 1, 6)]
    edges += [(t * ks, b * ks) for b in (1.0, -1.0) for t in rng.uniform(-1, 1, 6)]
    for edge in edges:
        for _ in range(12):
            w = sampled.B_d[:2] @ np.array(edge)
            w = w + rng.choice([-3.0, -1.0, -0.3, 0.0, 0.3, 1.0, 3.0], size=2) * 1e-12 * (1.0 + np.abs(w).max())
            x, u = np.append(np.linalg.solve(A_speeds, w), 0.0), np.zeros(2)
            expected = reference_friction(sampled, x[:, None], u[:, None])[:, 0]
            f = sampled.friction(x, u)
            assert np.array_equal(f, expected) and np.array_equal(np.signbit(f), np.signbit(expected)), (edge, x)


def test_batched_friction_equals_the_reference_along_notebook_10s_runs():
    # Each step of the runs (ratio 0.5 and 3, K_s 0.3 V, 5 noisy trials): the friction the step used equals the
    # reference, and the step from x_k under u_k is x_k+1 exactly, so the whole run is the reference's.
    model = ds.plant_model(ds.ModuleConstants())
    reference = ds.profiled_turn(ds.ModuleConstants(), 0.02, math.pi / 2, hold=1.0)
    for ratio in (0.5, 3.0):
        plant = FrictionPlant(CoupledConstants.from_mode_ratio(ratio, ks=0.3))
        sampled = plant.sampled(0.02)
        for trials in (5, 1):  # columns, and one trial stepped as vectors
            run = ds.simulate(model, reference, ds.PAPER_DESIGN, true_plant=plant, trials=trials)
            xs, us = (run.x, run.u) if trials > 1 else (run.x[None], run.u[None])
            for k in range(len(run.t) - 1):
                x, u = (xs[:, k].T, us[:, k].T) if trials > 1 else (xs[0, k], us[0, k])
                assert np.array_equal(sampled.friction(x, u).reshape(2, -1), reference_friction(sampled, x, u))
                assert np.array_equal(sampled.step(x, u), xs[:, k + 1].T if trials > 1 else xs[0, k + 1])


def test_friction_step_still_refuses_bad_states_on_its_fast_path():
    sampled = FrictionPlant(CoupledConstants(ks=0.3)).sampled(0.02)
    x, u = np.zeros((3, 2)), np.zeros((2, 2))
    for bad_x, bad_u, name in ((np.full((3, 2), np.nan), u, "x"), (x, np.full((2, 2), np.inf), "u"),
                               (np.full((3, 2), 1e200), u, "x"), (np.full(3, np.nan), np.zeros(2), "x"),
                               (np.zeros(3), np.array([0.0, -np.inf]), "u"), (np.zeros(3), np.zeros(3), "u")):
        with pytest.raises(ValueError, match=name):
            sampled.step(bad_x, bad_u)
