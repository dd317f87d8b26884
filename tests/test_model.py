"""Paper section 2: the constants (eqs. 22-24) and the matrices (eqs. 16-21)."""

import control
import numpy as np
import pytest
import scipy.linalg

import diffswerve_lite as ds


def test_default_constants_are_the_papers():
    c = ds.ModuleConstants()
    assert (c.kv, c.ka, c.turn_ratio) == (0.023, 0.001, 1 / 28)  # eqs. 22-24
    assert c.time_constant == pytest.approx(0.001 / 0.023)
    assert c.free_speed(12.0) == pytest.approx(12 / 0.023)


def test_constants_are_frozen():
    with pytest.raises(AttributeError):
        ds.ModuleConstants().kv = 1.0


def test_a_and_b_for_the_papers_constants():
    plant = ds.plant_model()
    np.testing.assert_allclose(plant.A, [[-23, 0, 0], [0, -23, 0], [1 / 56, 1 / 56, 0]],
                               rtol=1e-14)  # eq. 16
    np.testing.assert_allclose(plant.B, [[1000, 0], [0, 1000], [0, 0]], rtol=1e-14)  # eq. 17
    np.testing.assert_array_equal(plant.C, np.eye(3))  # eq. 18
    np.testing.assert_array_equal(plant.D, np.zeros((3, 2)))  # eq. 19


def test_signal_names():
    plant = ds.plant_model()
    assert plant.state_labels == ["v_top", "v_bottom", "theta"]
    assert plant.input_labels == ["V_top", "V_bottom"]
    assert control.isctime(plant, strict=True)


def test_other_constants_change_the_matrices():
    plant = ds.plant_model(ds.ModuleConstants(kv=0.02, ka=0.004, turn_ratio=-0.1))
    assert plant.A[0, 0] == pytest.approx(-5.0)
    assert plant.A[2, 1] == pytest.approx(-0.05)
    assert plant.B[1, 1] == pytest.approx(250.0)


def test_discretize_is_the_zero_order_hold():
    plant, dt = ds.plant_model(), 0.02
    sampled = ds.discretize(plant, dt)
    block = scipy.linalg.expm(np.block([[plant.A, plant.B], [np.zeros((2, 5))]]) * dt)
    np.testing.assert_allclose(sampled.A, block[:3, :3], rtol=1e-12)
    np.testing.assert_allclose(sampled.B, block[:3, 3:], rtol=1e-12)
    assert sampled.dt == dt
    assert sampled.A[0, 0] == pytest.approx(np.exp(-23 * dt))
