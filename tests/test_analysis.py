"""Paper section 3.1-3.3: ranks (eqs. 25-28), eigenvalues and stability."""

import control
import numpy as np
import pytest

import diffswerve_lite as ds
from diffswerve_lite import Stability


def test_ranks_are_three():
    plant = ds.plant_model()
    assert ds.controllability_matrix(plant).shape == (3, 6)  # eq. 25
    assert ds.observability_matrix(plant).shape == (9, 3)  # eq. 27
    assert ds.controllability_rank(plant) == 3  # eq. 26
    assert ds.observability_rank(plant) == 3  # eq. 28


def test_controllability_matrix_columns():
    plant = ds.plant_model()
    R = ds.controllability_matrix(plant)
    np.testing.assert_allclose(R[:, 2:4], plant.A @ plant.B)
    np.testing.assert_allclose(R[:, 4:6], plant.A @ plant.A @ plant.B)


def test_zero_turn_ratio_loses_controllability_not_observability():
    plant = ds.plant_model(ds.ModuleConstants(turn_ratio=0.0))
    assert ds.controllability_rank(plant) == 2
    assert ds.observability_rank(plant) == 3


def test_eigenvalues_are_0_and_minus_23_twice():
    np.testing.assert_allclose(ds.eigenvalues(ds.plant_model()), [0, -23, -23], atol=1e-12)


@pytest.mark.parametrize("A, expected", [
    ([[-1, 0], [0, -2]], Stability.ASYMPTOTICALLY_STABLE),
    ([[0, 0], [0, -2]], Stability.MARGINALLY_STABLE),
    ([[0, 0], [0, 0]], Stability.MARGINALLY_STABLE),  # two independent integrators
    ([[0, 1], [0, 0]], Stability.UNSTABLE),  # double integrator: t grows
    ([[1, 0], [0, -2]], Stability.UNSTABLE),
    ([[0, 1], [-1, 0]], Stability.MARGINALLY_STABLE),  # undamped oscillator
])
def test_continuous_classification(A, expected):
    assert ds.stability(control.ss(A, np.ones((2, 1)), np.eye(2), 0)) == expected


@pytest.mark.parametrize("A, expected", [
    ([[0.5, 0], [0, -0.9]], Stability.ASYMPTOTICALLY_STABLE),
    ([[1, 0], [0, 0.5]], Stability.MARGINALLY_STABLE),
    ([[-1, 0], [0, 0.5]], Stability.MARGINALLY_STABLE),
    ([[1, 1], [0, 1]], Stability.UNSTABLE),
    ([[1.01, 0], [0, 0.5]], Stability.UNSTABLE),
])
def test_discrete_classification(A, expected):
    assert ds.stability(control.ss(A, np.ones((2, 1)), np.eye(2), 0, 0.1)) == expected


def test_module_is_marginally_stable_in_both_domains():
    plant = ds.plant_model()
    assert ds.stability(plant) == Stability.MARGINALLY_STABLE
    assert ds.stability(ds.discretize(plant, 0.02)) == Stability.MARGINALLY_STABLE
    assert str(Stability.MARGINALLY_STABLE) == "marginally stable"


def test_closed_loop_is_asymptotically_stable():
    plant, dt = ds.plant_model(), 0.02
    lqr = ds.LQR(plant, (0.1, 0.1, 0.01), (12, 12), dt)
    closed = control.ss(lqr.A_d - lqr.B_d @ lqr.K, lqr.B_d, np.eye(3), 0, dt)
    assert ds.stability(closed) == Stability.ASYMPTOTICALLY_STABLE


def test_stabilizable_and_detectable():
    sampled = ds.discretize(ds.plant_model(ds.ModuleConstants(turn_ratio=0.0)), 0.02)
    assert not ds.is_stabilizable(sampled.A, sampled.B)
    assert ds.is_detectable(sampled.A, np.eye(3))
    assert not ds.is_detectable(sampled.A, np.diag([1.0, 1.0, 0.0]))
    # A stable uncontrollable mode is still stabilizable.
    assert ds.is_stabilizable(np.diag([0.5, 1.0]), np.array([[0.0], [1.0]]))
