"""LQR latency compensation, K <- K (A_d - B_d K)^(delay/dt), against WPILib's latencyCompensate.

A real matrix with a single negative real eigenvalue has no real square root (nor any real
fractional power). There we refuse, and this file shows why neither answer on offer is right:
the real part of the principal power is no power of the matrix (its square misses A_d - B_d K
by about 100 %), and WPILib (Eigen's MatrixPower) returns that real part in some designs and a
matrix about 100 % away from it in others.
"""

import numpy as np
import pytest
import scipy.linalg
from scipy.linalg import fractional_matrix_power

import diffswerve_lite as ds
from wpilib_oracle import assert_close, require

require()  # every test here compares with WPILib (or builds its sample of designs with it)
from wpimath.controller import LinearQuadraticRegulator_3_2  # noqa: E402
from wpimath.system import LinearSystem_3_2_1  # noqa: E402


def random_designs(count, seed):
    """Physical designs: motor constants, gearing, dt, tolerances drawn over wide ranges."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        constants = ds.ModuleConstants(kv=rng.uniform(0.01, 0.05), ka=rng.uniform(0.0002, 0.005),
                                       turn_ratio=rng.uniform(-0.1, 0.1))
        dt = float(rng.choice([0.005, 0.01, 0.02, 0.05]))
        yield (ds.plant_model(constants), dt, tuple(10 ** rng.uniform(-3, 1, 3)),
               tuple(rng.uniform(2, 12, 2)))


def wpilib_compensated(plant, dt, x_max, u_max, delay):
    """(WPILib's K before, WPILib's K after its latencyCompensate)."""
    lqr = LinearQuadraticRegulator_3_2(np.asarray(plant.A), np.asarray(plant.B), x_max, u_max, dt)
    K = lqr.K()
    # robotpy binds latencyCompensate for 1- and 2-output plants only; it uses just A and B.
    one_output = LinearSystem_3_2_1(np.asarray(plant.A), np.asarray(plant.B), np.asarray(plant.C)[:1],
                                    np.asarray(plant.D)[:1])
    lqr.latencyCompensate(one_output, dt, delay)
    return K, lqr.K()


def ours_from(K, plant, dt, x_max, u_max, delay):
    """Our latency_compensate applied to the given K (WPILib's), so that the compensation is
    compared like with like: K itself differs by up to 4e-7 (test_wpilib_crosscheck.py), and
    K (A_d - B_d K)^p can amplify that a thousandfold on ill-conditioned designs."""
    lqr = lqr_of(plant, dt, x_max, u_max)
    lqr.K = np.array(K)
    lqr.latency_compensate(delay)
    return lqr.K


_LQRS = {}


def lqr_of(plant, dt, x_max, u_max):
    """Our LQR of a design, built once (construction is the slow part)."""
    key = (id(plant), dt, x_max, u_max)
    if key not in _LQRS:
        _LQRS[key] = ds.LQR(plant, x_max, u_max, dt)
    return _LQRS[key]


def has_negative_real_eigenvalue(plant, dt, x_max, u_max):
    """Whether A_d - B_d K has one (WPILib's K and scipy's expm: a fast search over many designs)."""
    n, m = np.asarray(plant.B).shape
    block = scipy.linalg.expm(np.block([[plant.A, plant.B], [np.zeros((m, n + m))]]) * dt)
    K = LinearQuadraticRegulator_3_2(np.asarray(plant.A), np.asarray(plant.B), x_max, u_max, dt).K()
    eig = np.linalg.eigvals(block[:n, :n] - block[:n, n:] @ K)
    return bool(np.any((eig.real < 0) & (np.abs(eig.imag) <= 1e-9 * np.abs(eig))))


ALL = list(random_designs(600, seed=0))
NEGATIVE = [d for d in ALL if has_negative_real_eigenvalue(*d)]
POSITIVE = [d for d in ALL[:60] if d not in NEGATIVE]


def test_the_sample_has_both_kinds():
    assert len(NEGATIVE) >= 5 and len(POSITIVE) >= 50


@pytest.mark.slow  # 60 designs
def test_whole_sample_delays_match_wpilib_for_every_design():
    for plant, dt, x_max, u_max in POSITIVE + NEGATIVE:
        for steps in (1, 2, 3):
            K, theirs = wpilib_compensated(plant, dt, x_max, u_max, steps * dt)
            assert_close(ours_from(K, plant, dt, x_max, u_max, steps * dt), theirs, rtol=1e-9)


@pytest.mark.slow  # 60 designs
def test_fractional_delays_match_wpilib_without_negative_eigenvalues():
    """Half a sample: scipy's and Eigen's fractional powers (both Schur-Pade) agree to 1e-7."""
    for plant, dt, x_max, u_max in POSITIVE:
        K, theirs = wpilib_compensated(plant, dt, x_max, u_max, 0.5 * dt)
        assert_close(ours_from(K, plant, dt, x_max, u_max, 0.5 * dt), theirs, rtol=1e-7)


def test_fractional_delay_with_negative_eigenvalue_is_refused_and_keeps_K():
    for plant, dt, x_max, u_max in NEGATIVE:
        lqr = ds.LQR(plant, x_max, u_max, dt)
        K = lqr.K.copy()
        with pytest.raises(ValueError, match=r"delay = .* not a whole number.*negative real eigenvalue"):
            lqr.latency_compensate(0.5 * dt)
        np.testing.assert_array_equal(lqr.K, K)


def test_why_not_match_wpilib_there():
    wpilib_elsewhere = 0
    for plant, dt, x_max, u_max in NEGATIVE:
        lqr = ds.LQR(plant, x_max, u_max, dt)
        closed = lqr.A_d - lqr.B_d @ lqr.K
        root = fractional_matrix_power(closed, 0.5)
        assert np.abs(root.imag).max() > 1e-3 * np.abs(root.real).max()  # not a real matrix
        # The real part is no square root: its square misses the closed loop by over 50 %.
        assert np.abs(root.real @ root.real - closed).max() > 0.5 * np.abs(closed).max()
        _, theirs = wpilib_compensated(plant, dt, x_max, u_max, 0.5 * dt)
        real_part = (lqr.K @ root).real
        wpilib_elsewhere += np.abs(theirs - real_part).max() > 0.5 * np.abs(theirs).max()
    assert wpilib_elsewhere >= 2, "WPILib's K is about 100 % from the real part in some designs"
