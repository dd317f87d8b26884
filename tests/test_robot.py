"""The printed robot code: the robotpy version runs, and is the loop the notebooks simulate."""

import math

import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite.robot import java_code, python_code
from wpilib_oracle import assert_close

CASES = [(ds.ModuleConstants(), ds.IMPROVED_DESIGN),
         (ds.ModuleConstants(kv=0.03, ka=0.0005, turn_ratio=-1 / 15), ds.IMPROVED_DESIGN.replace(dt=0.01))]


def load(constants, design):
    namespace = {}
    exec(compile(python_code(constants, design), "<robot code>", "exec"), namespace)
    return namespace


@pytest.mark.parametrize("constants, design", CASES, ids=["paper_constants", "other_constants"])
def test_robotpy_code_has_our_gains(constants, design):
    controller = load(constants, design)["DiffSwerveModuleController"]()
    plant = ds.plant_model(constants)
    lqr_k = design.lqr(plant).K
    kf = ds.KalmanFilter(plant, design.state_std, design.meas_std, design.dt)  # no input-error state yet
    assert_close(controller.lqr.K(), lqr_k)
    assert_close(controller.kalman.P(), kf.P)
    assert f"{kf.K[2, 2]:.6f}" in python_code(constants, design)
    assert f"{lqr_k[0, 2]:.6f}" in java_code(constants, design)


@pytest.mark.parametrize("constants, design", CASES, ids=["paper_constants", "other_constants"])
@pytest.mark.parametrize("fraction", [0.0, 0.25])
def test_robotpy_code_turns_fast_and_matches_our_loop(constants, design, fraction):
    c, dt = constants, design.dt
    w = fraction * c.free_speed()
    x0 = np.array([w, -w, 0.0])
    controller = load(constants, design)["DiffSwerveModuleController"](x0)
    controller.set_goal(math.pi / 2, w)
    plant = ds.plant_model(c)
    ours = ds.StateSpaceLoop(plant, ds.LQR(plant, design.x_max, design.u_max, dt),
                             ds.KalmanFilter(plant, design.state_std, design.meas_std, dt),
                             ds.PlantInversionFeedforward(plant, dt), design.max_voltage,
                             feedback_reference="current")
    ours.reset(x0)
    sampled = ds.discretize(plant, dt)
    rng = np.random.default_rng(0)
    x, thetas, steps = x0.copy(), [], int(round(0.5 / dt))
    for _ in range(steps):
        y = x + rng.normal(size=3) * design.meas_std
        u = controller.update(y)
        ours.set_next_r(controller.r)  # the same profile point
        ours.correct(y)
        ours.predict()
        assert_close(ours.u, u)
        assert np.abs(u).max() <= design.max_voltage + 1e-9
        thetas.append(x[2])
        x = sampled.A @ x + sampled.B @ u
    settle = ds.settling_time(np.arange(steps) * dt, thetas, math.pi / 2)
    limit = ds.time_optimal_turn(c, dt, math.pi / 2, wheel_speed=w).time
    assert settle <= 1.25 * limit, (settle, limit)
    assert abs((x[0] - x[1]) / 2 - w) <= 0.02 * max(w, 0.1 * c.free_speed())


def test_robotpy_code_reverses_instead_of_turning_more_than_90_degrees():
    controller = load(ds.ModuleConstants(), ds.IMPROVED_DESIGN)["DiffSwerveModuleController"]()
    controller.set_goal(math.radians(170), 100.0)
    assert controller.goal.position == pytest.approx(math.radians(-10))
    assert controller.wheel_speed == -100.0


def test_java_code_mirrors_the_python_code():
    java = java_code()
    for piece in ("new LinearQuadraticRegulator<>", "new KalmanFilter<>", "new LinearPlantInversionFeedforward<>",
                  "ExponentialProfile.Constraints.fromCharacteristics", "desaturateInputVector",
                  "lqr.calculate(kalman.getXhat(), r)", "VecBuilder.fill(1.0, 1.0, 0.002)"):
        assert piece in java
    assert java.count("{") == java.count("}")
