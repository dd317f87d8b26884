"""Beyond the paper: the time-optimal turn, consistent references, the improved design."""

import math

import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite.turning import _reach
from wpilib_oracle import require

PAPER = ds.ModuleConstants()
OTHERS = [ds.ModuleConstants(kv=0.02, ka=0.003, turn_ratio=1 / 20),
          ds.ModuleConstants(kv=0.03, ka=0.0005, turn_ratio=-1 / 15)]


def reach_problem(constants, dt, steps, angle, w):
    """x_N = A^N x0 + M u as matrices, for the brute-force checks."""
    sampled = ds.discretize(ds.plant_model(constants), dt)
    A, B = np.asarray(sampled.A), np.asarray(sampled.B)
    x0 = np.array([w, -w, 0.0])
    M = np.hstack([np.linalg.matrix_power(A, steps - 1 - k) @ B for k in range(steps)])
    b = x0 + [0, 0, angle] - np.linalg.matrix_power(A, steps) @ x0
    return M, b


def infeasible_by_duality(M, b, V, samples=400):
    """Brute force over directions lam: if b.lam > V * |M' lam|_1 for some lam, no |u| <= V
    gives M u = b (Farkas). Searches a grid on the sphere of lam in 3-D."""
    phi, theta = np.meshgrid(np.linspace(0, 2 * np.pi, samples), np.linspace(0, np.pi, samples // 2))
    lam = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1).reshape(-1, 3)
    lam = lam / np.array([1.0, 1.0, 1e-3])  # theta's row is ~1000x smaller: scale its direction up
    return bool(np.any(lam @ b > V * np.abs(lam @ M).sum(axis=1) * (1 + 1e-9)))


@pytest.mark.parametrize("w", [0.0, 60.0])
def test_time_optimal_turn_against_brute_force(w):
    dt, angle, V = 0.05, 0.3, 12.0
    plan = ds.time_optimal_turn(PAPER, dt, angle, wheel_speed=w)
    assert 1 <= plan.steps <= 6 and plan.time == pytest.approx(plan.steps * dt)
    for steps in range(1, plan.steps):  # every shorter horizon is provably infeasible
        assert infeasible_by_duality(*reach_problem(PAPER, dt, steps, angle, w), V)
    M, b = reach_problem(PAPER, dt, plan.steps, angle, w)
    assert not infeasible_by_duality(M, b, V)
    np.testing.assert_allclose(M @ plan.u.ravel(), b, atol=1e-7)


@pytest.mark.parametrize("constants", [PAPER] + OTHERS)
@pytest.mark.parametrize("dt", [0.02, 0.005])
def test_time_optimal_input_reaches_the_target_within_limits(constants, dt):
    w = 0.25 * constants.free_speed()
    plan = ds.time_optimal_turn(constants, dt, math.pi / 2, wheel_speed=w)
    sampled = ds.discretize(ds.plant_model(constants), dt)
    x = np.array([w, -w, 0.0])
    for u in plan.u:
        assert np.abs(u).max() <= 12.0 + 1e-12
        x = sampled.A @ x + sampled.B @ u
    np.testing.assert_allclose(x, [w, -w, math.pi / 2], atol=1e-6)
    np.testing.assert_allclose(plan.x[-1], x, atol=1e-9)
    assert _reach(np.asarray(sampled.A), np.asarray(sampled.B), np.array([w, -w, 0.0]),
                  np.array([w, -w, math.pi / 2]), plan.steps - 1, -12.0, 12.0) is None
    assert float(plan) == plan.time


def test_zero_turn_takes_no_time():
    assert ds.time_optimal_turn(PAPER, 0.02, 0.0).time == 0.0


@pytest.mark.parametrize("constants", [PAPER] + OTHERS)
@pytest.mark.parametrize("w", [0.0, 100.0])
def test_profiled_turn_obeys_the_model(constants, w):
    dt = 0.02
    r = ds.profiled_turn(constants, dt, 1.0, wheel_speed=w, hold=0.2)
    np.testing.assert_allclose((r[:, 0] - r[:, 1]) / 2, w, atol=1e-9)  # wheel speed held
    theta = np.concatenate([[0.0], r[:, 2]])
    # Sampled model: theta_{k+1} - theta_k follows from the common mode and its voltage; check
    # that feedforward reproduces each step exactly and stays inside the headroom.
    ff = ds.PlantInversionFeedforward(ds.plant_model(constants), dt)
    ff.reset([w, -w, 0.0])
    headroom = 0.95 * (12.0 - constants.kv * w)
    for k, row in enumerate(r):
        u = ff.calculate(row)
        prev = np.array([w, -w, 0.0]) if k == 0 else r[k - 1]
        np.testing.assert_allclose(ff.A_d @ prev + ff.B_d @ u, row, atol=1e-6)
        assert abs(u.sum() / 2) <= headroom + 1e-9
    assert theta[-1] == pytest.approx(1.0) and np.all(np.diff(theta) >= -1e-12)
    assert np.all(r[-10:] == [w, -w, 1.0])  # the hold


@pytest.mark.parametrize("constants", [PAPER] + OTHERS, ids=["paper", "other1", "other2"])
@pytest.mark.parametrize("fraction", [0.0, 0.25], ids=["at_rest", "spinning"])
def test_improved_design_settles_within_125_percent_of_the_limit(constants, fraction):
    dt, angle = 0.02, math.pi / 2
    w = fraction * constants.free_speed()
    limit = ds.time_optimal_turn(constants, dt, angle, wheel_speed=w).time
    result = ds.simulate(ds.plant_model(constants), ds.profiled_turn(constants, dt, angle, wheel_speed=w),
                         ds.IMPROVED_DESIGN.replace(dt=dt), x0=[w, -w, 0.0], trials=10, seed=2)
    settle = max(ds.settling_time(result.t, result.x[i, :, 2], angle) for i in range(10))
    assert settle <= 1.25 * limit + 1e-9, (settle, limit)
    assert np.abs(result.u).max() <= 12.0 + 1e-9
    wheel = (result.x[:, -1, 0] - result.x[:, -1, 1]) / 2
    assert np.all(np.abs(wheel - w) <= 0.02 * max(w, 0.1 * constants.free_speed()))  # at rest: 1 rad/s


def test_paper_design_is_far_from_the_limit():
    result = ds.simulate(ds.plant_model(), np.tile([0.0, 0.0, math.pi / 2], (500, 1)))
    assert math.isinf(ds.settling_time(result.t, result.x[:, 2], math.pi / 2))  # not in 10 s


def test_input_error_estimation_removes_the_kv_error():
    c, dt, w = PAPER, 0.02, 130.0
    wrong = ds.plant_model(ds.ModuleConstants(kv=1.2 * c.kv))
    r = ds.profiled_turn(c, dt, 1.0, wheel_speed=w, hold=2.0)
    scenario = dict(x0=[w, -w, 0.0], true_plant=wrong)
    plain = ds.simulate(ds.plant_model(c), r, ds.IMPROVED_DESIGN.replace(dt=dt, input_error_std=None), **scenario)
    fixed = ds.simulate(ds.plant_model(c), r, ds.IMPROVED_DESIGN.replace(dt=dt), **scenario)
    assert abs((plain.x[-1, 0] - plain.x[-1, 1]) / 2 - w) > 5.0
    assert abs((fixed.x[-1, 0] - fixed.x[-1, 1]) / 2 - w) < 0.5
    # The estimated input error explains the missing back-EMF: -0.2 kv w on top, +0.2 kv w below.
    np.testing.assert_allclose(fixed.loop.input_error.ravel(), [-0.2 * c.kv * w, 0.2 * c.kv * w], rtol=0.1)


def test_measurement_delay_and_its_compensations():
    c, dt, angle = PAPER, 0.005, math.pi / 2
    r = ds.profiled_turn(c, dt, angle)
    design, args = ds.IMPROVED_DESIGN.replace(dt=dt), dict(trials=5, seed=0)
    on_time = ds.turn_summary(ds.simulate(ds.plant_model(c), r, design, **args), angle)
    late = ds.turn_summary(ds.simulate(ds.plant_model(c), r, design, measurement_delay=0.02, **args), angle)
    lqr_fix = ds.turn_summary(ds.simulate(ds.plant_model(c), r, design.replace(latency_compensation=True),
                                          measurement_delay=0.02, **args), angle)
    aware = ds.turn_summary(ds.simulate(ds.plant_model(c), r, design.replace(delay_aware_estimate=True),
                                        measurement_delay=0.02, **args), angle)
    assert late.overshoot > on_time.overshoot + 5  # the delay hurts the tight loop
    assert lqr_fix.overshoot > on_time.overshoot + 1  # WPILib's gain fix does not cure a measurement delay
    assert aware.settling_time == pytest.approx(on_time.settling_time)  # the delay-aware estimate does
    assert aware.overshoot < on_time.overshoot + 0.5
    with pytest.raises(ValueError, match="measurement_delay must be a whole number of loop periods"):
        ds.simulate(ds.plant_model(c), r, design, measurement_delay=0.0123)


def test_delay_aware_loop_equals_the_undelayed_loop_without_noise():
    """With perfect measurements, knowing the delay recovers the on-time estimate exactly."""
    c, dt = PAPER, 0.02
    r = ds.profiled_turn(c, dt, 1.0, wheel_speed=50.0)
    quiet = ds.Design(dt=dt, meas_std=(1e-12,) * 3, feedback_reference="current")
    on_time = ds.simulate(ds.plant_model(c), r, quiet, x0=[50.0, -50.0, 0.0])
    aware = ds.simulate(ds.plant_model(c), r, quiet.replace(delay_aware_estimate=True), x0=[50.0, -50.0, 0.0],
                        measurement_delay=0.06)
    np.testing.assert_allclose(aware.x, on_time.x, atol=1e-6)


def test_delayed_measurement_is_the_old_state():
    r = np.tile([100.0, -100.0, 0.0], (20, 1))
    res = ds.simulate(ds.plant_model(), r, ds.Design(meas_std=(1e-9,) * 3), measurement_delay=0.06)
    np.testing.assert_allclose(res.y[3:], res.x[:-3], atol=1e-6)
    np.testing.assert_allclose(res.y[:3], 0.0, atol=1e-6)


@pytest.mark.parametrize("angle, speed, current, expected", [
    (math.radians(170), 2.0, 0.0, (math.radians(-10), -2.0)),  # turn 10 degrees, reverse the wheel
    (math.radians(80), 2.0, 0.0, (math.radians(80), 2.0)),
    (math.radians(-100), 1.0, 0.0, (math.radians(80), -1.0)),
    (-3.1, 1.0, 3.1, (3.1 + (2 * math.pi - 6.2), 1.0)),  # across +-pi: no jump
    (0.1, 1.0, 4 * math.pi, (4 * math.pi + 0.1, 1.0)),  # two turns in: stay there
])
def test_optimize_module_state(angle, speed, current, expected):
    new_angle, new_speed = ds.optimize_module_state(angle, speed, current)
    assert new_angle == pytest.approx(expected[0]) and new_speed == expected[1]
    assert abs(new_angle - current) <= math.pi / 2 + 1e-12


def test_optimize_module_state_matches_wpilib():
    require()
    from wpimath.geometry import Rotation2d
    from wpimath.kinematics import SwerveModuleState
    rng = np.random.default_rng(3)
    for _ in range(200):
        angle, current, speed = rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi), rng.uniform(-4, 4)
        state = SwerveModuleState(speed, Rotation2d(angle))
        state.optimize(Rotation2d(current))
        ours_angle, ours_speed = ds.optimize_module_state(angle, speed, current)
        assert ours_speed == pytest.approx(state.speed)
        assert math.remainder(ours_angle - state.angle.radians(), 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_estimate_is_continuous_through_pi():
    """theta is an integrator state: turning through +-pi gives no jump in reference or estimate."""
    c, dt = PAPER, 0.02
    start = math.pi - 0.3
    target, _ = ds.optimize_module_state(-math.pi + 0.3, 1.0, start)  # physically 0.6 rad further
    assert target == pytest.approx(math.pi + 0.3)
    r = ds.profiled_turn(c, dt, target - start) + [0.0, 0.0, start]
    res = ds.simulate(ds.plant_model(c), r, ds.IMPROVED_DESIGN.replace(dt=dt), x0=[0.0, 0.0, start])
    # No sample moves more than the module can turn in one period (18.6 rad/s * 20 ms = 0.37
    # rad); a wrap at +-pi would jump by 2 pi.
    step = PAPER.turn_ratio * PAPER.free_speed() * dt
    assert np.abs(np.diff(r[:, 2])).max() < step and np.abs(np.diff(res.xhat[:, 2])).max() < step
    assert res.xhat[-1, 2] == pytest.approx(math.pi + 0.3, abs=0.01)


@pytest.mark.parametrize("call, match", [
    (lambda: ds.time_optimal_turn(PAPER, 0.0, 1.0), "dt must be positive"),
    (lambda: ds.time_optimal_turn(PAPER, 0.02, math.nan), "angle must be finite"),
    (lambda: ds.time_optimal_turn(PAPER, 0.02, 1.0, wheel_speed=600.0), "wheel_speed must need less"),
    (lambda: ds.time_optimal_turn(ds.ModuleConstants(turn_ratio=0.0), 1.0, 1.0), "cannot be reached"),
    (lambda: ds.profiled_turn(PAPER, 0.02, 1.0, margin=1.5), r"margin must be in \(0, 1\]"),
    (lambda: ds.profiled_turn(PAPER, 0.02, 1.0, hold=-1.0), "hold must be zero or positive"),
    (lambda: ds.profiled_turn(PAPER, 0.02, 1.0, max_voltage=0.0), "max_voltage must be positive"),
    (lambda: ds.optimize_module_state(math.inf, 1.0, 0.0), "angle must be finite"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_time_optimal_turn_wants_constants():
    with pytest.raises(TypeError, match="constants must be a ModuleConstants"):
        ds.time_optimal_turn(ds.plant_model(), 0.02, 1.0)
