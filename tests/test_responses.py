"""Paper sections 3.4-3.5: step response (Fig. 1) and forced response (Fig. 2)."""

import numpy as np
import pytest

import diffswerve_lite as ds


def test_forced_schedule_lengths_and_values():
    t, U = ds.forced_schedule(0.01)
    assert U.shape == (2, 1000) and t.shape == (1000,)
    np.testing.assert_allclose(t[[0, 1, -1]], [0.0, 0.01, 9.99])
    np.testing.assert_array_equal(U[:, :5], 12.0)
    np.testing.assert_array_equal(U[0, 5:500], 12.0)
    np.testing.assert_array_equal(U[1, 5:500], -12.0)
    np.testing.assert_array_equal(U[:, 500:], 0.0)
    assert ds.PHASE_ENDS == (5, 500, 1000)


def test_forced_response_theta_only_moves_with_the_common_mode():
    dt = 0.005
    resp = ds.forced_response(ds.plant_model(), dt)
    theta = resp.states[2]
    assert resp.states.shape == (3, 1001)
    # Phase 1: both motors +12 V -> theta moves. Phase 2: +12/-12 V -> the sum decays.
    assert theta[5] > 0
    # Exact: theta at the end of phase 1 from the ZOH solution of eqs. 13-15.
    a, k, V = 23.0, 1 / 28, 12.0
    T = 5 * dt

    def v_sum(t):
        return 2 * V / 0.023 * (1 - np.exp(-a * t))

    theta_exact = k / 2 * 2 * V / 0.023 * (T - (1 - np.exp(-a * T)) / a)
    assert theta[5] == pytest.approx(theta_exact, rel=1e-9)
    # Phase 2 starts with v_top + v_bottom = v_sum(T); it decays like e^(-a t), adding
    # k/2 * v_sum(T) / a to theta in the limit.
    assert theta[500] == pytest.approx(theta_exact + k / 2 * v_sum(T) / a, rel=1e-6)
    assert resp.states[0, 500] == pytest.approx(12 / 0.023, rel=1e-3)
    assert resp.states[1, 500] == pytest.approx(-12 / 0.023, rel=1e-3)
    # Phase 3: no voltage, both motors coast to rest and theta holds.
    assert theta[1000] == pytest.approx(theta[500], rel=1e-6)
    assert np.abs(resp.states[:2, 1000]).max() < 1e-6


def test_step_response_velocity_settles_and_theta_ramps():
    resp = ds.step_response(ds.plant_model(), t_final=1.0, samples=1001)
    assert resp.outputs.shape == (3, 2, 1001)
    v_top = resp.outputs[0, 0]
    assert v_top[-1] == pytest.approx(1 / 0.023, rel=1e-6)  # 1 V / kv
    theta = resp.outputs[2, 0]
    ramp = (theta[-1] - theta[-101]) / (resp.time[-1] - resp.time[-101])
    assert ramp == pytest.approx(1 / 0.023 / 2 / 28, rel=1e-6)  # rad/s per volt on one motor
    assert np.all(np.diff(theta) >= 0)
