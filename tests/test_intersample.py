"""between_samples: the true state between the samples, checked against an independent integrator."""

import math

import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import diffswerve_lite as ds

DT = 0.02
ANGLE = math.pi / 2


def run_on(true_plant, design=ds.PAPER_DESIGN, steps=40, trials=1, wheel_speed=0.0):
    references = ds.profiled_turn(ds.ModuleConstants(), DT, ANGLE, wheel_speed=wheel_speed, hold=steps * DT)[:steps]
    return ds.simulate(ds.plant_model(), references, design, true_plant=true_plant, trials=trials,
                       x0=[wheel_speed, -wheel_speed, 0.0])


def integrated(A, B, x0, voltage, s):
    """x(s) under a held voltage, by an adaptive Runge-Kutta integrator (not a matrix exponential)."""
    solution = solve_ivp(lambda _, x: A @ x + B @ voltage, (0.0, s[-1]), x0, t_eval=s, rtol=1e-11, atol=1e-12,
                         method="DOP853")
    return solution.y.T


def test_gives_back_the_samples_and_the_times():
    run = run_on(ds.plant_model())
    t, x = ds.between_samples(run, ds.plant_model(), points=10)
    assert t.shape == ((len(run.t) - 1) * 10 + 1,) and x.shape == (len(t), 3)
    np.testing.assert_allclose(t[::10], run.t, atol=1e-15)
    np.testing.assert_array_equal(x[::10], run.x)


def test_agrees_with_an_independent_integrator_on_a_linear_plant():
    truth = ds.coupled_plant_model(ds.CoupledConstants.from_mode_ratio(2.0))
    run = run_on(truth)
    points = 8
    _, x = ds.between_samples(run, truth, points=points)
    A, B = np.asarray(truth.A), np.asarray(truth.B)
    s = np.arange(points + 1) * DT / points
    for k in (0, 3, 10, 38):
        expected = integrated(A, B, run.x[k], run.u[k], s)
        np.testing.assert_allclose(x[k * points:(k + 1) * points + 1], expected, rtol=1e-8, atol=1e-8)


def test_a_friction_plant_with_moving_motors_holds_its_friction_voltage():
    constants = ds.CoupledConstants.from_mode_ratio(2.0, ks=0.3)
    truth = ds.FrictionPlant(constants)
    spin = 200.0
    run = run_on(truth, trials=2, wheel_speed=spin)  # the wheel spins: both motors keep moving
    points = 5
    _, x = ds.between_samples(run, truth, points=points)
    linear = truth.linear
    A, B = np.asarray(linear.A), np.asarray(linear.B)
    s = np.arange(points + 1) * DT / points
    for trial in range(2):
        for k in (1, 20):
            assert (np.abs(run.x[trial, k:k + 2, :2]) > 1.0).all()
            friction = 0.3 * np.sign(run.x[trial, k + 1, :2])  # against each motor's motion (it keeps moving)
            expected = integrated(A, B, run.x[trial, k], run.u[trial, k] - friction, s)
            np.testing.assert_allclose(x[trial, k * points:(k + 1) * points + 1], expected, rtol=1e-8, atol=1e-8)


def test_sees_the_limit_cycle_the_samples_hide():
    # The known failure (notebook 08): at the samples theta stays in its 2 % band; between them it does not.
    truth = ds.FrictionPlant(ds.CoupledConstants.from_mode_ratio(2.0))
    references = ds.profiled_turn(ds.ModuleConstants(), DT, ANGLE, hold=3.0)
    run = ds.simulate(ds.plant_model(), references, ds.FIRST_IMPROVED_DESIGN, true_plant=truth, trials=3)
    t, x = ds.between_samples(run, truth, points=20)
    band = 0.02 * ANGLE
    last_second = run.t >= run.t[-1] - 1.0
    assert np.abs(run.x[:, last_second, 2] - ANGLE).max() < band
    assert np.abs(x[:, t >= t[-1] - 1.0, 2] - ANGLE).max() > 1.2 * band
    # and on a loop that settles, nothing hides between the samples
    calm = ds.simulate(ds.plant_model(), references, ds.IMPROVED_DESIGN, true_plant=truth, trials=3)
    t, x = ds.between_samples(calm, truth, points=20)
    assert np.abs(x[:, t >= t[-1] - 1.0, 2] - ANGLE).max() < band


def test_one_point_is_the_samples_alone():
    run = run_on(ds.plant_model(), trials=3)
    t, x = ds.between_samples(run, ds.plant_model(), points=1)
    np.testing.assert_array_equal(t, run.t)
    np.testing.assert_array_equal(x, run.x)


@pytest.mark.parametrize("points", [0, -1, 2.5, True, "10", ds.intersample.MAX_POINTS + 1, math.nan])
def test_refuses_points_that_are_no_whole_number_in_range(points):
    run = run_on(ds.plant_model(), steps=5)
    with pytest.raises(ValueError, match="points"):
        ds.between_samples(run, ds.plant_model(), points=points)


def test_refuses_what_is_no_run_or_no_continuous_three_state_plant():
    run = run_on(ds.plant_model(), steps=5)
    with pytest.raises(TypeError, match="result"):
        ds.between_samples(run.x, ds.plant_model())
    with pytest.raises(TypeError, match="true_plant"):
        ds.between_samples(run, np.eye(3))
    with pytest.raises(ValueError, match="true_plant must be continuous"):
        ds.between_samples(run, ds.discretize(ds.plant_model(), DT))
    with pytest.raises(ValueError, match="3 states and 2 inputs"):
        ds.between_samples(run, control.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2))))
    one = ds.simulate(ds.plant_model(), [[0.0, 0.0, 0.1]], ds.PAPER_DESIGN)
    with pytest.raises(ValueError, match="at least 2 samples"):
        ds.between_samples(one, ds.plant_model())
    before = run.x.copy()
    with pytest.raises(ValueError):
        ds.between_samples(run, ds.plant_model(), points=0)
    np.testing.assert_array_equal(run.x, before)  # a refused call changes nothing
