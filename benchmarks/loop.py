"""Benchmarks: python -m diffswerve_lite.bench [loop|notebooks] [options]

loop (default): the paper's loop at dt = 20 ms, in one run on this machine:
- our StateSpaceLoop stepped from Python (one trajectory), and simulate(trials=1);
- simulate(trials=N), per trial-step;
- WPILib's LinearSystemLoop_3_2_3 (robotpy-wpimath) stepped from Python;
and the ratios the package issue sets targets for.

notebooks: the notebook suite under strict nbval, serially, against a floor of as many bare
notebooks that only import numpy, control, matplotlib and the package.

widgets: the slider callbacks of notebooks 04-06, from new slider values to the redrawn PNG
and text (Python only).

browser: the same sliders end to end in JupyterLab in headless Chromium: from a key press on the
focused slider until the new figure has loaded and been painted, measured in the page with
performance.now() (targets: median <= 150 ms, worst <= 250 ms per slider). Then the floor: the
same round trip with a callback that only swaps two stored pictures (comm, transfer, decoding, paint).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from . import LQR, Design, KalmanFilter, PlantInversionFeedforward, StateSpaceLoop, plant_model, simulate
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


def bench_loop(args) -> dict:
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
    print(f"diffswerve_lite benchmark: dt = {DT} s, {steps} steps, best of {args.repeats}")
    for name, value in figures.items():
        print(f"  {name:48s} {value:10.3f}")
    return figures


FLOOR_SOURCE = """%matplotlib inline
import numpy as np
import control
import matplotlib.pyplot as plt
import diffswerve_lite"""


def _time_nbval(paths, cwd) -> float:
    import subprocess
    import sys
    from pathlib import Path
    repo = Path(__file__).resolve().parent.parent
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
               "--nbval", "--nbval-current-env", "--nbval-sanitize-with",
               str(repo / "tests" / "nbval_sanitize.cfg"), *map(str, paths)]
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"nbval failed:\n{done.stdout[-2000:]}")
    return elapsed


def bench_notebooks(args) -> dict:
    import tempfile
    from pathlib import Path

    import nbformat

    from .classroom import execute, notebook_paths
    notebooks = notebook_paths()
    with tempfile.TemporaryDirectory() as tmp:
        floors = []
        for i in range(len(notebooks)):
            nb = nbformat.v4.new_notebook()
            nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
            nb.cells = [nbformat.v4.new_code_cell(FLOOR_SOURCE)]
            execute(nb, Path(tmp))
            path = Path(tmp) / f"floor_{i:02d}.ipynb"
            nbformat.write(nb, path)
            floors.append(path)
        suite = min(_time_nbval(notebooks, tmp) for _ in range(args.repeats))
        floor = min(_time_nbval(floors, tmp) for _ in range(args.repeats))
    n = len(notebooks)
    figures = {"notebooks": n, "suite [s]": suite, "suite per notebook [s]": suite / n,
               "floor [s]": floor, "floor per notebook [s]": floor / n,
               "suite / floor (target <= 1.5)": suite / floor}
    print(f"notebook suite under nbval, serial, best of {args.repeats}")
    for name, value in figures.items():
        print(f"  {name:32s} {value:8.2f}")
    return figures


def bench_widgets(args) -> dict:
    from . import interactive
    cases = {
        "04 lqr_explorer": (interactive.lqr_explorer, [dict(velocity_tolerance=v, theta_tolerance=q, dt=d)
                                                      for v, q, d in ((1.0, 0.005, 0.01), (0.1, 0.01, 0.02),
                                                                      (20.0, 0.001, 0.005))]),
        "05 kalman_explorer": (interactive.kalman_explorer, [dict(state_std=s, meas_std=m, seed=k)
                                                            for s, m, k in ((0.5, 0.05, 3), (0.1, 0.01, 0),
                                                                            (0.01, 0.2, 7))]),
        "06 loop_explorer": (interactive.loop_explorer, [dict(meas_std=m, max_voltage=v, seed=k)
                                                        for m, v, k in ((0.05, 8.0, 2), (0.01, 12.0, 1),
                                                                        (0.2, 4.0, 5))]),
    }
    from .plots import use_style
    use_style()  # the notebooks' look: same figure cost
    figures = {}
    print(f"slider callbacks (new values -> redrawn PNG and text), {args.repeats} runs of each of 3 settings, "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for name, (make, settings) in cases.items():
        explorer = make()
        made_with = explorer.full_draws  # the first layout
        times = []
        for setting in settings:
            for _ in range(args.repeats):
                start = time.perf_counter()
                explorer.update(**setting)
                times.append(time.perf_counter() - start)
        figures[f"{name} median [ms]"] = float(np.median(times)) * 1000
        figures[f"{name} slowest [ms]"] = max(times) * 1000
        print(f"  {name:22s} median {np.median(times) * 1000:6.1f} ms, slowest {max(times) * 1000:6.1f} ms, "
              f"{explorer.full_draws - made_with} of {len(times)} redrew the whole figure (the rest: the lines only)")
    return figures


# The floor of bench browser: 06's explorer whose update only swaps two stored pictures and texts.
FLOOR_NOTEBOOK = "floor_swap_only.ipynb"
FLOOR_SOURCE = """from diffswerve_lite import interactive
explorer = interactive.loop_explorer()
stored = []
for values in ({"meas_std": 0.01, "max_voltage": 12.0, "seed": 1}, {"meas_std": 0.2, "max_voltage": 6.0, "seed": 2}):
    explorer.update(**values)
    stored.append((explorer.png, explorer.text))

def swap(**values):
    explorer.png, explorer.text = stored[values["seed"] % 2]

explorer.update = swap
explorer.widget()"""


def bench_browser(args) -> dict:
    import json
    import statistics

    import nbformat

    from . import browser
    from .classroom import NOTEBOOKS, notebook_paths
    reason = browser.why_no_browser()
    if reason:
        raise SystemExit(reason)
    with_sliders = [p.name for p in notebook_paths() if "interactive." in "".join(
        "".join(c["source"]) for c in json.loads(p.read_text(encoding="utf-8"))["cells"] if c["cell_type"] == "code")]
    figures = {"load average before [1 min]": os.getloadavg()[0]}
    print(f"sliders in JupyterLab in headless Chromium: key press -> new figure loaded and painted, "
          f"{args.changes} changes per slider after one warm-up (targets: median <= 150 ms, worst <= 250 ms)")
    # JupyterLab's default settings, as a student has them (the tests render every cell instead).
    with browser.jupyter_lab(NOTEBOOKS, settings=browser.NO_NEWS) as lab, browser.chromium() as chromium:
        floor = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(FLOOR_SOURCE)])
        floor.metadata.kernelspec = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
        nbformat.write(floor, lab.root / "notebooks" / FLOOR_NOTEBOOK)  # the served copy, not the repository
        context = chromium.new_context(viewport={"width": 1280, "height": 900})
        page = context.new_page()
        for name in [*with_sliders, FLOOR_NOTEBOOK]:
            browser.open_notebook(page, lab, f"notebooks/{name}")
            browser.restart_and_run_all(page)
            for i, sliders in enumerate(browser.explorer_sliders(page)):
                for j, slider in enumerate(sliders):
                    if name == FLOOR_NOTEBOOK and slider["name"] != "seed":
                        continue
                    # Alternate right and left: the slider stays where the notebook put it.
                    keys = ["ArrowRight", "ArrowLeft"]
                    if slider["value"] >= slider["max"]:
                        keys.reverse()
                    times = [browser.move_slider(page, i, j, keys[k % 2])[0] for k in range(args.changes + 1)][1:]
                    label = "floor (swap only)" if name == FLOOR_NOTEBOOK else f"{name[:2]} {slider['name']}"
                    figures[f"{label} median [ms]"] = statistics.median(times)
                    figures[f"{label} worst [ms]"] = max(times)
                    print(f"  {label:24s} median {statistics.median(times):6.1f} ms, worst {max(times):6.1f} ms")
        context.close()
    figures["load average after [1 min]"] = os.getloadavg()[0]
    print(f"  load average (1 min) before {figures['load average before [1 min]']:.1f}, after "
          f"{figures['load average after [1 min]']:.1f}, on {os.cpu_count()} cores: other work slows every figure")
    return figures


def bounded_int(low: int, high: int):
    """An argparse type: an integer from ``low`` to ``high``, with a one-line message otherwise."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer from {low} to {high}, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected an integer from {low} to {high}, got {value}")
        return value
    parse.__name__ = "integer"
    return parse


class OneLineParser(argparse.ArgumentParser):
    def error(self, message):  # one line on stderr, exit status 2, no usage block
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def main(argv=None) -> dict:
    parser = OneLineParser(prog="python -m diffswerve_lite.bench", description=__doc__.splitlines()[0])
    parser.add_argument("what", nargs="?", choices=("loop", "notebooks", "widgets", "browser"), default="loop")
    parser.add_argument("--steps", type=bounded_int(1, 1_000_000), default=2000, help="loop: closed-loop steps")
    parser.add_argument("--trials", type=bounded_int(1, 100_000), default=1000, help="loop: Monte Carlo trials")
    parser.add_argument("--repeats", type=bounded_int(1, 100), default=5, help="runs; the best one counts")
    parser.add_argument("--changes", type=bounded_int(1, 1000), default=12,
                        help="browser: slider changes timed per slider")
    args = parser.parse_args(argv)
    try:
        return {"loop": bench_loop, "notebooks": bench_notebooks, "widgets": bench_widgets,
                "browser": bench_browser}[args.what](args)
    except ValueError as error:  # e.g. simulate's memory guard for --steps x --trials
        parser.exit(2, f"{parser.prog}: error: {error}\n")


if __name__ == "__main__":
    main()
