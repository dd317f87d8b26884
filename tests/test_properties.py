"""Properties over random valid constants (hypothesis)."""

import numpy as np
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

import diffswerve_lite as ds

kv = st.floats(0.005, 0.1)
ka = st.floats(0.0002, 0.01)
ratio = st.floats(0.01, 0.2) | st.floats(-0.2, -0.01)
dt = st.sampled_from([0.005, 0.01, 0.02])
tolerance = st.floats(0.01, 10.0)
std = st.floats(0.001, 1.0)


def constants(kv, ka, ratio):
    return ds.plant_model(ds.ModuleConstants(kv=kv, ka=ka, turn_ratio=ratio))


@settings(max_examples=40, deadline=None)
@given(kv, ka, ratio, dt, st.tuples(tolerance, tolerance, tolerance), st.floats(1.0, 12.0))
def test_lqr_closed_loop_is_inside_the_unit_circle(kv, ka, ratio, dt, x_max, u_max):
    lqr = ds.LQR(constants(kv, ka, ratio), x_max, (u_max, u_max), dt)
    assert np.all(np.abs(lqr.closed_loop_eigenvalues) < 1.0)


@settings(max_examples=40, deadline=None)
@given(kv, ka, ratio, dt, st.tuples(std, std, std), st.tuples(std, std, std))
def test_kalman_gain_is_finite(kv, ka, ratio, dt, state_std, meas_std):
    kf = ds.KalmanFilter(constants(kv, ka, ratio), state_std, meas_std, dt)
    assert np.isfinite(kf.K).all() and np.isfinite(kf.P).all()
    # The filter's error dynamics (I - K C) A_d are stable too.
    assert np.all(np.abs(np.linalg.eigvals((np.eye(3) - kf.K) @ kf.A_d)) < 1.0)


@settings(max_examples=40, deadline=None)
@given(kv, ka, ratio, dt)
def test_discretization_agrees_with_expm(kv, ka, ratio, dt):
    plant = constants(kv, ka, ratio)
    sampled = ds.discretize(plant, dt)
    block = scipy.linalg.expm(np.block([[plant.A, plant.B], [np.zeros((2, 5))]]) * dt)
    np.testing.assert_allclose(sampled.A, block[:3, :3], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(sampled.B, block[:3, 3:], rtol=1e-10, atol=1e-14)
