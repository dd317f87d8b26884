"""The paper's loop at dt = 20 ms against WPILib's, in one run: python benchmarks/loop.py [options]

- our StateSpaceLoop stepped from Python (one trajectory), and simulate(trials=1);
- simulate(trials=N), per trial-step;
- WPILib's LinearSystemLoop_3_2_3 (robotpy-wpimath) stepped from Python;
and the ratios issue 18 sets targets for (our loop <= 2x WPILib's; the batch >= 50x cheaper per trial-step).
"""

from __future__ import annotations

import numpy as np

from bench_common import best_of, bounded_int, parser, print_figures

X_MAX, U_MAX, STATE_STD, MEAS_STD, DT = (0.1, 0.1, 0.01), (12, 12), (0.1,) * 3, (0.01,) * 3, 0.020


def drive(loop_step, sampled, references, noise):
    """Step a loop against the model plant: measurement, loop, plant."""
    x = np.zeros(3)
    for r, e in zip(references, noise):
        x = sampled.A @ x + sampled.B @ loop_step(r, x + e)


def bench_loop(args) -> dict:
    # Imported here, after the arguments are checked: a mistake is answered at once.
    from diffswerve_lite import (
        LQR,
        Design,
        KalmanFilter,
        PlantInversionFeedforward,
        StateSpaceLoop,
        plant_model,
        simulate,
    )
    from diffswerve_lite.model import discretize
    plant = plant_model()
    sampled = discretize(plant, DT)
    references = np.tile([0.0, 0.0, np.pi / 2], (args.steps, 1))
    noise = np.random.default_rng(0).normal(size=(args.steps, 3)) * MEAS_STD

    ours = StateSpaceLoop(controller=LQR(plant, X_MAX, U_MAX, DT), feedforward=PlantInversionFeedforward(plant, DT),
                          observer=KalmanFilter(plant, STATE_STD, MEAS_STD, DT))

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
    design = Design(dt=DT, x_max=X_MAX, u_max=U_MAX, state_std=STATE_STD, meas_std=MEAS_STD)
    t_ours = best_of(args.repeats, run_ours) / steps
    t_wpilib = best_of(args.repeats, run_wpilib) / steps
    t_single = best_of(args.repeats, lambda: simulate(plant, references, design)) / steps
    t_batch = best_of(args.repeats, lambda: simulate(plant, references, design, trials=trials)) / (steps * trials)
    figures = {
        "our loop, one trajectory [us/step]": t_ours * 1e6,
        "simulate(trials=1) [us/step]": t_single * 1e6,
        f"simulate(trials={trials}) [us/trial-step]": t_batch * 1e6,
        "WPILib LinearSystemLoop from Python [us/step]": t_wpilib * 1e6,
        "our loop / WPILib (target <= 2)": t_ours / t_wpilib,
        "WPILib / batch per trial-step (target >= 50)": t_wpilib / t_batch,
    }
    print(f"the paper's loop: dt = {DT} s, {steps} steps, best of {args.repeats}")
    print_figures(figures, 48)
    return figures


def main(argv=None) -> dict:
    p = parser("loop.py", __doc__)
    p.add_argument("--steps", type=bounded_int(1, 1_000_000), default=2000, help="closed-loop steps")
    p.add_argument("--trials", type=bounded_int(1, 100_000), default=1000, help="Monte Carlo trials")
    p.add_argument("--repeats", type=bounded_int(1, 100), default=5, help="runs; the best one counts")
    args = p.parse_args(argv)
    try:
        return bench_loop(args)
    except ValueError as error:  # e.g. simulate's memory guard for --steps x --trials
        p.exit(2, f"{p.prog}: error: {error}\n")
    except ImportError as error:
        p.exit(2, f"{p.prog}: error: {error.name or error} is missing: pip install 'diffswerve-lite[oracle]'\n")


if __name__ == "__main__":
    main()
