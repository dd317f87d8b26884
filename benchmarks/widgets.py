"""The slider callbacks of notebooks 04-06, from new slider values to the redrawn PNG and text
(Python only, no browser): python benchmarks/widgets.py [options]

Each of 3 settings is run --repeats times in a row; the explorers cache the design of slider values
already met (a slider moved back, or only the noise seed moved), so the first run at each setting is
also reported on its own. Wall time and the process's CPU time are both given: on a machine shared
with other jobs the CPU time is the steadier figure.
"""

from __future__ import annotations

import os
import time

import numpy as np

from bench_common import bounded_int, parser
from diffswerve_lite import interactive
from diffswerve_lite.plots import use_style


def bench_widgets(args) -> dict:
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
    use_style()  # the notebooks' look: same figure cost
    figures = {}
    print(f"slider callbacks (new values -> redrawn PNG and text), {args.repeats} runs of each of 3 settings, "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for name, (make, settings) in cases.items():
        explorer = make()
        made_with = explorer.full_draws  # the first layout
        times, cpu, first_cpu = [], [], []
        for setting in settings:
            for repeat in range(args.repeats):
                start, start_cpu = time.perf_counter(), time.process_time()
                explorer.update(**setting)
                times.append(time.perf_counter() - start)
                cpu.append(time.process_time() - start_cpu)
                if repeat == 0:  # values never seen: no design cached for them
                    first_cpu.append(cpu[-1])
        figures[f"{name} median [ms]"] = float(np.median(times)) * 1000
        figures[f"{name} slowest [ms]"] = max(times) * 1000
        figures[f"{name} median CPU [ms]"] = float(np.median(cpu)) * 1000
        figures[f"{name} median CPU, new values [ms]"] = float(np.median(first_cpu)) * 1000
        print(f"  {name:22s} median {np.median(times) * 1000:6.1f} ms, slowest {max(times) * 1000:6.1f} ms, "
              f"{explorer.full_draws - made_with} of {len(times)} redrew the whole figure (the rest: the lines only); "
              f"CPU time median {np.median(cpu) * 1000:6.1f} ms (the process's own: less disturbed by a busy machine), "
              f"{np.median(first_cpu) * 1000:6.1f} ms at values met the first time")
    return figures


def main(argv=None) -> dict:
    p = parser("widgets.py", __doc__)
    p.add_argument("--repeats", type=bounded_int(1, 100), default=5, help="runs of each setting")
    return bench_widgets(p.parse_args(argv))


if __name__ == "__main__":
    main()
