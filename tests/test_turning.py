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
        ds.simulate(ds.plant_model(c), r, design.replace(delay_aware_estimate=True), measurement_delay=0.0123)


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


# --- Fair limits, each against an independent computation ----------------------------------

def milp_turn_steps(constants, dt, angle, w, band, hold, horizon, V=12.0):
    """The least N as ONE mixed-integer LP with the states as variables (no bisection, no
    prediction matrices): binaries z_k (k = 0..horizon) say "from sample k on, theta is in
    the band" (z non-decreasing), and N = the number of zeros. band = 0 asks for the whole
    target state from N on; band > 0 for theta in the band and rest at the last sample."""
    from scipy.optimize import Bounds, LinearConstraint, milp
    sampled = ds.discretize(ds.plant_model(constants), dt)
    A, B = np.asarray(sampled.A), np.asarray(sampled.B)
    H = horizon
    nx, nu = 3 * (H + 1), 2 * H
    size = nx + nu + (H + 1)
    X = lambda k, i: 3 * k + i  # noqa: E731
    U = lambda k, j: nx + 2 * k + j  # noqa: E731
    Z = lambda k: nx + nu + k  # noqa: E731
    rows, lo, hi = [], [], []

    def add(coefficients, lower, upper):
        row = np.zeros(size)
        for index, value in coefficients:
            row[index] += value
        rows.append(row), lo.append(lower), hi.append(upper)

    x0 = [w, -w, 0.0]
    for i in range(3):
        add([(X(0, i), 1.0)], x0[i], x0[i])
    for k in range(H):  # x_{k+1} = A x_k + B u_k
        for i in range(3):
            add([(X(k + 1, i), 1.0)] + [(X(k, j), -A[i, j]) for j in range(3)]
                + [(U(k, j), -B[i, j]) for j in range(2)], 0.0, 0.0)
    # Big-M bounds: no motor exceeds the free speed, theta moves at most that fast times the horizon.
    big_theta = 2 * abs(angle) + abs(constants.turn_ratio) * (V / constants.kv) * H * dt + 1.0
    bigs = [4 * V / constants.kv, 4 * V / constants.kv, big_theta]
    target = [w, -w, angle]
    width = band * abs(angle)
    for k in range(H + 1):
        if k < H:
            add([(Z(k), 1.0), (Z(k + 1), -1.0)], -np.inf, 0.0)  # z_k <= z_{k+1}
        states = [2] if band > 0 else [0, 1, 2]
        for i in states:  # |x_k,i - target_i| <= width + big (1 - z_k)
            big = bigs[i]
            add([(X(k, i), 1.0), (Z(k), big)], -np.inf, target[i] + width + big)
            add([(X(k, i), -1.0), (Z(k), big)], -np.inf, -target[i] + width + big)
        if hold:
            add([(X(k, 0), 0.5), (X(k, 1), -0.5)], w, w)
    add([(Z(H), 1.0)], 1.0, 1.0)
    if band > 0:  # at rest at the end
        add([(X(H, 0), 1.0)], w, w)
        add([(X(H, 1), 1.0)], -w, -w)
    lower = np.full(size, -np.inf)
    upper = np.full(size, np.inf)
    lower[nx:nx + nu], upper[nx:nx + nu] = -V, V
    lower[nx + nu:], upper[nx + nu:] = 0.0, 1.0
    integrality = np.zeros(size)
    integrality[nx + nu:] = 1
    cost = np.zeros(size)
    cost[nx + nu:] = -1.0  # maximize the ones = minimize N
    result = milp(cost, constraints=LinearConstraint(np.array(rows), lo, hi), integrality=integrality,
                  bounds=Bounds(lower, upper), options={"time_limit": 60})
    assert result.status == 0, result.message
    return int(round((H + 1) - np.round(result.x[nx + nu:]).sum()))


LIMIT_CASES = [(c, dt, angle, fraction, band, hold)
               for c in (PAPER, OTHERS[0])
               for dt in (0.02, 0.01)
               for angle, fraction in ((math.pi / 2, 0.0), (math.pi / 2, 0.5), (-math.pi / 8, 0.25))
               for band in (0.0, 0.02)
               for hold in (False, True)]


@pytest.mark.parametrize("c, dt, angle, fraction, band, hold", LIMIT_CASES)
def test_time_optimal_turn_matches_a_milp_with_the_states_as_variables(c, dt, angle, fraction, band, hold):
    w = fraction * c.free_speed()
    plan = ds.time_optimal_turn(c, dt, angle, wheel_speed=w, band=band, hold_wheel_speed=hold)
    exact = ds.time_optimal_turn(c, dt, angle, wheel_speed=w, hold_wheel_speed=hold)
    # A horizon three times the exact turn: the MILP may take as long as it likes to come to rest.
    steps = milp_turn_steps(c, dt, angle, w, band, hold, horizon=3 * exact.steps)
    assert abs(steps - plan.steps) <= 1 and steps == plan.steps, (steps, plan.steps)


@pytest.mark.parametrize("c", [PAPER] + OTHERS, ids=["paper", "other1", "other2"])
@pytest.mark.parametrize("fraction", [0.0, 0.25, 0.6])
@pytest.mark.parametrize("hold", [False, True])
def test_band_plan_enters_the_band_and_rests_there(c, fraction, hold):
    dt, angle, band = 0.01, math.pi / 2, 0.02
    w = fraction * c.free_speed()
    plan = ds.time_optimal_turn(c, dt, angle, wheel_speed=w, band=band, hold_wheel_speed=hold)
    exact = ds.time_optimal_turn(c, dt, angle, wheel_speed=w, hold_wheel_speed=hold)
    assert plan.steps <= exact.steps and plan.time == pytest.approx(plan.steps * dt)
    sampled = ds.discretize(ds.plant_model(c), dt)
    x = _simulate_inputs(sampled, [w, -w, 0.0], plan.u)
    np.testing.assert_allclose(x, plan.x, atol=1e-7)
    assert np.abs(plan.u).max() <= 12.0 + 1e-9
    assert np.all(np.abs(x[plan.steps:, 2] - angle) <= band * abs(angle) + 1e-7)  # in the band for good
    assert abs(x[plan.steps - 1, 2] - angle) > band * abs(angle) - 1e-7 or plan.steps == exact.steps
    np.testing.assert_allclose(x[-1, :2], [w, -w], atol=1e-6)  # at rest at the end: holds from there
    if hold:
        np.testing.assert_allclose((x[:, 0] - x[:, 1]) / 2, w, atol=1e-6)


def _simulate_inputs(sampled, x0, u):
    x = [np.asarray(x0, float)]
    for u_k in u:
        x.append(sampled.A @ x[-1] + sampled.B @ u_k)
    return np.array(x)


def test_continuous_limit_of_the_paper_turn():
    assert ds.continuous_turn_limit(PAPER, math.pi / 2) == pytest.approx(0.1413, abs=5e-5)


@pytest.mark.parametrize("c", [PAPER] + OTHERS, ids=["paper", "other1", "other2"])
@pytest.mark.parametrize("angle, fraction, hold", [(math.pi / 2, 0.0, False), (math.pi / 2, 0.5, False),
                                                   (math.pi / 2, 0.5, True), (-0.2, 0.25, False),
                                                   (math.pi, 0.7, True)])
def test_continuous_limit_is_the_fine_sampled_limit(c, angle, fraction, hold):
    """Closed form against the LP at dt = 0.25 ms: never above it, within one sample of it."""
    w = fraction * c.free_speed()
    continuous = ds.continuous_turn_limit(c, angle, wheel_speed=w, hold_wheel_speed=hold)
    fine = ds.time_optimal_turn(c, 0.00025, angle, wheel_speed=w, hold_wheel_speed=hold).time
    assert continuous <= fine + 1e-12 and fine - continuous <= 1e-3, (continuous, fine)
    for dt in (0.02, 0.005):  # every sampled limit is at least the continuous one
        assert ds.time_optimal_turn(c, dt, angle, wheel_speed=w, hold_wheel_speed=hold).time >= continuous


def test_continuous_limit_switches_where_a_numerical_integration_says():
    """The bang-bang of the closed form, integrated by scipy's ODE solver, ends on target."""
    from scipy.integrate import solve_ivp
    c, angle, w, V = PAPER, math.pi / 2, 200.0, 12.0
    T = ds.continuous_turn_limit(c, angle, wheel_speed=w)
    a, s = c.kv / c.ka, V / c.kv
    E = math.exp(-a * T)
    ends = []
    for v0 in (w, -w):  # each motor: +V until T - t2, then -V
        alpha, beta = (s - v0) / (2 * s), (s + v0) / (2 * s)
        t2 = -math.log(beta + alpha * E) / a
        f = lambda t, x, t1=T - t2: [(-c.kv * x[0] + (V if t < t1 else -V)) / c.ka, x[0]]  # noqa: E731
        sol = solve_ivp(f, (0, T), [v0, 0.0], rtol=1e-11, atol=1e-11, max_step=T / 2000)
        ends.append(sol.y[:, -1])
    assert ends[0][0] == pytest.approx(w, abs=1e-4) and ends[1][0] == pytest.approx(-w, abs=1e-4)
    assert c.turn_ratio * (ends[0][1] + ends[1][1]) / 2 == pytest.approx(angle, abs=1e-6)


def test_continuous_limit_matches_wpilib_exponential_profile():
    trajectory = pytest.importorskip("wpimath.trajectory")
    EP = trajectory.ExponentialProfileMeterVolts
    for c in [PAPER] + OTHERS:
        for w in (0.0, 100.0):
            headroom = 12.0 - c.kv * w
            profile = EP(EP.Constraints.fromCharacteristics(headroom, c.kv / abs(c.turn_ratio),
                                                            c.ka / abs(c.turn_ratio)))
            total = profile.calculateProfileTiming(EP.State(0.0, 0.0), EP.State(1.0, 0.0)).totalTime
            ours = ds.continuous_turn_limit(c, 1.0, wheel_speed=w, hold_wheel_speed=True)
            assert ours == pytest.approx(total, rel=1e-9)


def test_exponential_profile_matches_wpimath():
    trajectory = pytest.importorskip("wpimath.trajectory")
    EP = trajectory.ExponentialProfileMeterVolts
    rng = np.random.default_rng(4)
    refused = 0
    for _ in range(300):
        kv, ka, max_input = rng.uniform(0.2, 3), rng.uniform(0.01, 0.5), rng.uniform(1, 12)
        theirs = EP(EP.Constraints.fromCharacteristics(max_input, kv, ka))
        ours = ds.ExponentialProfile(max_input, kv, ka)
        vmax = max_input / kv
        current = (rng.uniform(-2, 2), rng.uniform(-1.2, 1.2) * vmax)
        goal = (rng.uniform(-2, 2), rng.uniform(-0.9, 0.9) * vmax)
        timing = theirs.calculateProfileTiming(EP.State(*current), EP.State(*goal))
        if not (math.isfinite(timing.inflectionTime) and math.isfinite(timing.totalTime)):
            with pytest.raises(ValueError, match="the profile has no solution"):
                ours.timing(current, goal)
            refused += 1
            continue
        assert ours.timing(current, goal) == pytest.approx((timing.inflectionTime, timing.totalTime),
                                                           rel=1e-9, abs=1e-12)
        for t in rng.uniform(-0.1, 1.2, 5) * timing.totalTime:
            state = theirs.calculate(t, EP.State(*current), EP.State(*goal))
            assert ours.calculate(t, current, goal) == pytest.approx((state.position, state.velocity),
                                                                     rel=1e-9, abs=1e-9)
    assert refused < 100  # most random cases have a solution


@pytest.mark.parametrize("c", [PAPER] + OTHERS, ids=["paper", "other1", "other2"])
def test_exponential_turn_is_what_the_robot_steps(c):
    """exponential_turn without wpimath equals stepping wpimath's profile once per period."""
    trajectory = pytest.importorskip("wpimath.trajectory")
    EP = trajectory.ExponentialProfileMeterVolts
    dt, angle, w = 0.02, 1.3, 0.2 * c.free_speed()
    ours = ds.exponential_turn(c, dt, angle, wheel_speed=w, hold=0.1)
    ratio, sign = abs(c.turn_ratio), math.copysign(1.0, c.turn_ratio)
    profile = EP(EP.Constraints.fromCharacteristics(0.95 * (12 - c.kv * w), c.kv / ratio, c.ka / ratio))
    state, goal, rows = EP.State(0.0, 0.0), EP.State(sign * angle, 0.0), []
    for _ in range(len(ours)):
        state = profile.calculate(dt, state, goal)
        rows.append([w + state.velocity / ratio, -w + state.velocity / ratio, sign * state.position])
    np.testing.assert_allclose(ours, rows, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(ours[-5:], [[w, -w, angle]] * 5)


@pytest.mark.parametrize("call, match", [
    (lambda: ds.time_optimal_turn(PAPER, 0.02, 1.0, band=1.0), r"band must be in \[0, 1\)"),
    (lambda: ds.time_optimal_turn(PAPER, 0.02, 1.0, band=-0.1), r"band must be in \[0, 1\)"),
    (lambda: ds.continuous_turn_limit(PAPER, math.inf), "angle must be finite"),
    (lambda: ds.continuous_turn_limit(PAPER, 1.0, wheel_speed=600.0), "wheel_speed must need less"),
    (lambda: ds.continuous_turn_limit(ds.ModuleConstants(turn_ratio=0.0), 1.0), "turn_ratio is 0"),
    (lambda: ds.ExponentialProfile(0.0, 1.0, 1.0), "max_input must be positive"),
    (lambda: ds.exponential_turn(PAPER, 0.02, 1.0, margin=0.0), "margin must be positive"),
])
def test_bad_limit_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_hold_wheel_speed_wants_a_bool():
    with pytest.raises(TypeError, match="hold_wheel_speed must be True or False"):
        ds.time_optimal_turn(PAPER, 0.02, 1.0, hold_wheel_speed="yes")
    assert ds.continuous_turn_limit(PAPER, 0.0) == 0.0
    assert ds.continuous_turn_limit(PAPER, 1e4) > 100  # long turns: no overflow


def test_hold_is_bounded_before_anything_is_allocated():
    with pytest.raises(ValueError, match="hold must be at most MAX_STEPS"):
        ds.profiled_turn(PAPER, 0.02, 1.0, hold=1e9)
    with pytest.raises(ValueError, match="hold must be at most MAX_STEPS"):
        ds.exponential_turn(PAPER, 0.02, 1.0, hold=1e9)


@pytest.mark.parametrize("dt", [0.005, 0.01, 0.02])
@pytest.mark.parametrize("w", [0.0, 130.0])
def test_profiled_turn_is_one_bang_bang_plan(dt, w):
    """Full common-mode voltage from the first sample, one switch, at most two samples off the
    limit; and the same plan whichever LP method solves its second stage."""
    from diffswerve_lite import turning
    r = ds.profiled_turn(PAPER, dt, math.pi / 2, wheel_speed=w, hold=0.0)
    ff = ds.PlantInversionFeedforward(ds.plant_model(PAPER), dt)
    ff.reset([w, -w, 0.0])
    common = np.array([ff.calculate(row) for row in r]).mean(axis=1)  # (V_top + V_bottom) / 2
    headroom = 0.95 * (12.0 - PAPER.kv * w)
    at_limit = np.isclose(np.abs(common), headroom, rtol=1e-6)
    assert common[0] == pytest.approx(headroom, rel=1e-6)
    assert np.count_nonzero(np.diff(np.sign(common))) == 1
    assert np.count_nonzero(~at_limit) <= 2
    sampled = ds.discretize(ds.plant_model(PAPER), dt)
    A_c, B_c = turning._common_mode(np.asarray(sampled.A), np.asarray(sampled.B))
    plans = [turning._front_loaded(A_c, B_c, np.zeros(2), np.array([0.0, math.pi / 2]), len(r), -headroom, headroom,
                                   method=method) for method in ("highs-ds", "highs-ipm", "milp")]
    np.testing.assert_allclose(plans[0], plans[1], atol=1e-6 * headroom)
    np.testing.assert_allclose(plans[2], plans[0], atol=1e-6 * headroom)  # profiled_turn's default
    np.testing.assert_allclose(plans[0][:, 0], common, atol=1e-6 * headroom)


def _closed_form_in_decimal(c, angle, wheel_speed=0.0, max_voltage=12.0, hold=False):
    """continuous_turn_limit's closed form in 60-digit decimal arithmetic (no overflow up to 1e999999)."""
    from decimal import MAX_EMAX, MIN_EMIN, Decimal, localcontext
    with localcontext() as ctx:
        ctx.prec, ctx.Emax, ctx.Emin = 60, MAX_EMAX, MIN_EMIN
        kv, ka, r, w, V = (Decimal(v) for v in (c.kv, c.ka, c.turn_ratio, wheel_speed, max_voltage))
        a = kv / ka
        if hold:
            s, p = (V - kv * abs(w)) / kv, Decimal("0.25")
        else:
            s = V / kv
            p = (1 - (w / s) ** 2) / 4
        x = a * abs(Decimal(angle)) / (abs(r) * s)
        g = (x.exp() - 1) / p
        return float(((2 + g + (g * (g + 4)).sqrt()) / 2).ln() / a)


@pytest.mark.parametrize("angle, kwargs", [
    (1e-300, {}), (1e-12, {}), (0.01, {}), (math.pi / 2, {}), (10.0, {}), (250.0, {}), (300.0, {}),
    (600.0, {}), (1e5, {}), (1e15, {}),
    (math.pi / 2, {"max_voltage": 0.05}), (math.pi / 2, {"max_voltage": 1e-6}),
    (math.pi / 2, {"wheel_speed": 0.995 * 12 / 0.023}),
    (math.pi / 2, {"wheel_speed": 0.995 * 12 / 0.023, "hold": True}),
    (math.pi / 2, {"wheel_speed": (1 - 1e-12) * 12 / 0.023}),
    (300.0, {"wheel_speed": 0.5 * 12 / 0.023, "hold": True}),
])
def test_continuous_limit_has_no_overflow(angle, kwargs):
    """Where e^x, g or g^2 of the closed form leave the float range (300 rad, 0.05 V, a wheel at
    99.5 % of free speed) the limit is still the closed form's value, computed in log space."""
    hold = kwargs.pop("hold", False)
    ours = ds.continuous_turn_limit(PAPER, angle, hold_wheel_speed=hold, **kwargs)
    assert ours == pytest.approx(_closed_form_in_decimal(PAPER, angle, hold=hold, **kwargs), rel=1e-11)


def test_the_longest_turns_take_their_full_speed_time():
    full_speed = 1e300 / (PAPER.turn_ratio * 12.0 / PAPER.kv)  # s at the free speed of the common mode
    assert ds.continuous_turn_limit(PAPER, 1e300) == pytest.approx(full_speed, rel=1e-14)


def test_continuous_limit_grows_with_the_angle():
    angles = np.geomspace(1e-6, 1e4, 400)
    limits = [ds.continuous_turn_limit(PAPER, float(a)) for a in angles]
    assert np.all(np.diff(limits) > 0)


def test_turns_near_the_continuous_overflow_are_planned():
    """The inf that the closed form gave crashed these with OverflowError."""
    plan = ds.time_optimal_turn(PAPER, 0.02, math.pi / 2, max_voltage=0.05)
    assert plan.time >= ds.continuous_turn_limit(PAPER, math.pi / 2, max_voltage=0.05)
    reference = ds.profiled_turn(PAPER, 0.02, 300.0, hold=0.0)
    assert reference[-1, 2] == pytest.approx(300.0)
    with pytest.raises(ValueError, match=r"turn_envelope .*|would take about"):
        ds.turn_envelope(angles=(300.0,))  # its band LPs are too big: refused, not crashed


def test_a_limit_beyond_the_float_range_says_so():
    tiny = ds.ModuleConstants(kv=1e-150, ka=1e-150, turn_ratio=1e-300)
    with pytest.raises(ValueError, match="cannot be computed: it is beyond the float range"):
        ds.continuous_turn_limit(tiny, 1e300, max_voltage=1e-300)


@pytest.mark.parametrize("call, match", [
    (lambda: ds.time_optimal_turn(PAPER, 1e-4, math.pi / 2, band=0.02),
     r"time_optimal_turn with dt = 0.0001 s, angle = 1.57\d* rad and band = 0.02 .* would take about 1\d\d s"),
    (lambda: ds.time_optimal_turn(PAPER, 0.02, 1e6), r"time_optimal_turn with dt = 0.02 s, angle = 1000000.0 rad"),
    (lambda: ds.time_optimal_turn(PAPER, 1e-300, 1.0), "more than 1e300 s"),
    (lambda: ds.profiled_turn(PAPER, 1e-6, math.pi / 2, hold=0.0), r"profiled_turn with dt = 1e-06 s"),
    (lambda: ds.time_optimal_turn(ds.ModuleConstants(turn_ratio=0.0), 0.02, 1.0), "turn_ratio is 0"),
])
def test_big_turn_problems_are_refused_before_they_start(call, match):
    import time
    start = time.process_time()
    with pytest.raises(ValueError, match=match) as error:
        call()
    assert time.process_time() - start < 0.5
    assert "more than the bound of 10 s" in str(error.value) or "turn_ratio" in str(error.value)


def test_exponential_turn_refuses_what_it_would_cut_short():
    with pytest.raises(ValueError, match=r"angle = 100000.0 rad takes .* more than MAX_STEPS"):
        ds.exponential_turn(PAPER, 0.02, 1e5, hold=0.0)


@pytest.mark.parametrize("kwargs, match", [
    ({"angle": 1e308}, r"^angle must be at most 1e\+150 rad"),  # was "goal must ...", a name it never took
    ({"angle": 1.0, "max_voltage": 1e308}, r"^max_voltage = 1e\+308 V and margin = 0.95 make the profile's top speed"),
    ({"angle": 1.0, "margin": 5e-324}, "margin = 5e-324 make the profile's top speed"),
])
def test_exponential_turn_names_what_leaves_the_float_range(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ds.exponential_turn(PAPER, 0.02, **kwargs)
