"""Build the same design with robotpy-wpimath, the test oracle.

The oracle is optional (its Linux wheels need glibc >= 2.35): a test that needs it calls ``require()``,
which skips that test (or, at module level, the whole module), with the reason, when it is absent.
"""

import numpy as np
import pytest

WHY = "robotpy-wpimath, the WPILib oracle, is not installed (pip install 'diffswerve-lite[oracle]')"


def require():
    """The wpimath module, or a skip saying why there is none."""
    return pytest.importorskip("wpimath", reason=WHY)


def wpilib_system(plant):
    from wpimath.system import LinearSystem_3_2_3
    return LinearSystem_3_2_3(np.asarray(plant.A), np.asarray(plant.B), np.asarray(plant.C),
                              np.asarray(plant.D))


def wpilib_parts(plant, dt, x_max, u_max, state_std, meas_std):
    from wpimath.controller import LinearPlantInversionFeedforward_3_2, LinearQuadraticRegulator_3_2
    from wpimath.estimator import KalmanFilter_3_2_3
    system = wpilib_system(plant)
    lqr = LinearQuadraticRegulator_3_2(np.asarray(plant.A), np.asarray(plant.B), tuple(x_max),
                                       tuple(u_max), dt)
    kalman = KalmanFilter_3_2_3(system, tuple(state_std), tuple(meas_std), dt)
    feedforward = LinearPlantInversionFeedforward_3_2(np.asarray(plant.A), np.asarray(plant.B), dt)
    return system, lqr, kalman, feedforward


def wpilib_loop(plant, dt, x_max, u_max, state_std, meas_std, max_voltage=12.0):
    from wpimath.system import LinearSystemLoop_3_2_3
    system, lqr, kalman, _ = wpilib_parts(plant, dt, x_max, u_max, state_std, meas_std)
    loop = LinearSystemLoop_3_2_3(system, lqr, kalman, max_voltage, dt)
    return loop, (system, lqr, kalman)


def assert_close(ours, theirs, rtol=1e-9):
    """Agreement within rtol relative to the size of WPILib's value (element-wise, norm-scaled)."""
    ours, theirs = np.asarray(ours, float), np.asarray(theirs, float)
    assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
    scale = max(np.max(np.abs(theirs)), 1e-300)
    err = np.max(np.abs(ours - theirs)) / scale
    assert err <= rtol, f"relative difference {err:.3e} > {rtol:.0e}\nours={ours}\nwpilib={theirs}"
