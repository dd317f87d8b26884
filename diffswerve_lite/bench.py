"""Benchmark: python -m diffswerve_lite.bench [--steps N] [--trials N]

Measures, in one run on this machine, the paper's loop at dt = 20 ms:
- our StateSpaceLoop stepped from Python (one trajectory), and simulate(trials=1);
- simulate(trials=N), per trial-step;
- WPILib's LinearSystemLoop_3_2_3 (robotpy-wpimath) stepped from Python;
and prints the ratios the package issue sets targets for.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from . import KalmanFilter, LQR, PlantInversionFeedforward, StateSpaceLoop, plant_model, simulate
from .model import discretize

X_MAX, U_MAX, STATE_STD, MEAS_STD, DT = (0.1, 0.1, 0.01), (12, 12), (0.1,) * 3, (0.01,) * 3, 0.020


def best_of(repeats: int, function) -> float:
    """Best wall time in seconds of ``repeats`` calls (the least disturbed run)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def drive(loop_step, sampled, references, noise):
    """Step a loop against the model plant: measurement, loop, plant."""
    x = np.zeros(3)
    for r, e in zip(references, noise):
        x = sampled.A @ x + sampled.B @ loop_step(r, x + e)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--trials", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    plant = plant_model()
    sampled = discretize(plant, DT)
    references = np.tile([0.0, 0.0, np.pi / 2], (args.steps, 1))
    noise = np.random.default_rng(0).normal(size=(args.steps, 3)) * MEAS_STD

    ours = StateSpaceLoop(plant, LQR(plant, X_MAX, U_MAX, DT), KalmanFilter(plant, STATE_STD, MEAS_STD, DT),
                          PlantInversionFeedforward(plant, DT))

    def our_step(r, y):
        ours.set_next_r(r)
        ours.correct(y)
        ours.predict()
        return ours.u

    def run_ours():
        ours.reset(np.zeros(3))
        drive(our_step, sampled, references, noise)

    from wpimath.controller import LinearQuadraticRegulator_3_2
    from wpimath.estimator import KalmanFilter_3_2_3
    from wpimath.system import LinearSystem_3_2_3, LinearSystemLoop_3_2_3
    A, B, C, D = (np.asarray(m) for m in (plant.A, plant.B, plant.C, plant.D))
    system = LinearSystem_3_2_3(A, B, C, D)
    wpilib = LinearSystemLoop_3_2_3(system, LinearQuadraticRegulator_3_2(A, B, X_MAX, U_MAX, DT),
                                    KalmanFilter_3_2_3(system, STATE_STD, MEAS_STD, DT), 12.0, DT)

    def wpilib_step(r, y):
        wpilib.setNextR(r)
        wpilib.correct(y)
        wpilib.predict(DT)
        return wpilib.U()

    def run_wpilib():
        wpilib.reset(np.zeros(3))
        drive(wpilib_step, sampled, references, noise)

    steps, trials = args.steps, args.trials
    t_ours = best_of(args.repeats, run_ours) / steps
    t_wpilib = best_of(args.repeats, run_wpilib) / steps
    t_single = best_of(args.repeats, lambda: simulate(plant, DT, references)) / steps
    t_batch = best_of(args.repeats, lambda: simulate(plant, DT, references, trials=trials)) / (steps * trials)
    figures = {
        "our loop, one trajectory [us/step]": t_ours * 1e6,
        "simulate(trials=1) [us/step]": t_single * 1e6,
        f"simulate(trials={trials}) [us/trial-step]": t_batch * 1e6,
        "WPILib LinearSystemLoop from Python [us/step]": t_wpilib * 1e6,
        "our loop / WPILib (target <= 2)": t_ours / t_wpilib,
        "WPILib / batch per trial-step (target >= 50)": t_wpilib / t_batch,
    }
    print(f"diffswerve_lite benchmark: dt = {DT} s, {steps} steps, best of {args.repeats}")
    for name, value in figures.items():
        print(f"  {name:48s} {value:10.3f}")
    return figures


if __name__ == "__main__":
    main()
