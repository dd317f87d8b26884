"""The sliders of notebooks 04-06 end to end in JupyterLab in headless Chromium: python benchmarks/browser.py

From a key press on the focused slider until the new figure has loaded and been painted, measured in
the page with performance.now() (targets: median <= 150 ms, worst <= 250 ms per slider). Then the
floor: the same round trip with a callback that only swaps two stored pictures (comm, transfer,
decoding, paint). Needs Playwright and Chromium (tests/browser/browser_harness.py finds them).
"""

from __future__ import annotations

import json
import os
import statistics
import sys

import nbformat

from bench_common import CLONE, bounded_int, notebooks_option, parser

sys.path.insert(0, str(CLONE / "tests" / "browser"))  # the browser harness is test plumbing, in the clone
import browser_harness  # noqa: E402
from diffswerve_lite.classroom import ClassroomError, find_notebooks  # noqa: E402
from diffswerve_lite.interactive import LABELS  # noqa: E402

ARGUMENT_OF_LABEL = {label: argument for argument, label in LABELS.items()}  # "noise seed (run number)" -> "seed"

# The floor: 06's explorer whose update only swaps two stored pictures and texts.
FLOOR_NOTEBOOK = "floor_swap_only.ipynb"
SWAP_ONLY_SOURCE = """from diffswerve_lite import interactive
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
    reason = browser_harness.why_no_browser()
    if reason:
        raise SystemExit(reason)
    with_sliders = [p.name for p in find_notebooks(args.notebooks) if "interactive." in "".join(
        "".join(c["source"]) for c in json.loads(p.read_text(encoding="utf-8"))["cells"] if c["cell_type"] == "code")]
    figures = {"load average before [1 min]": os.getloadavg()[0]}
    print(f"sliders in JupyterLab in headless Chromium: key press -> new figure loaded and painted, "
          f"{args.changes} changes per slider after one warm-up (targets: median <= 150 ms, worst <= 250 ms)")
    # The browser tests' settings: every cell rendered (windowingMode "none"). Under JupyterLab 4.2's default
    # windowing ("full": the floor environment's JupyterLab) the bench's key presses left the figure unchanged
    # for 30 s, while with every cell rendered they work there as in the newest JupyterLab; why is not known.
    with (browser_harness.jupyter_lab(args.notebooks, settings=browser_harness.LAB_SETTINGS) as lab,
          browser_harness.chromium() as chromium):
        floor = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(SWAP_ONLY_SOURCE)])
        floor.metadata.kernelspec = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
        nbformat.write(floor, lab.root / "notebooks" / FLOOR_NOTEBOOK)  # the served copy, not the repository
        context = chromium.new_context(viewport={"width": 1280, "height": 900})
        page = context.new_page()
        for name in [*with_sliders, FLOOR_NOTEBOOK]:
            browser_harness.open_notebook(page, lab, f"notebooks/{name}")
            browser_harness.restart_and_run_all(page)
            for i, sliders in enumerate(browser_harness.explorer_sliders(page)):
                for j, slider in enumerate(sliders):
                    argument = ARGUMENT_OF_LABEL.get(slider["name"], slider["name"])  # the page shows the label
                    if name == FLOOR_NOTEBOOK and argument != "seed":
                        continue
                    # Alternate right and left: the slider stays where the notebook put it.
                    keys = ["ArrowRight", "ArrowLeft"]
                    if slider["value"] >= slider["max"]:
                        keys.reverse()
                    times = [browser_harness.move_slider(page, i, j, keys[k % 2])[0]
                             for k in range(args.changes + 1)][1:]
                    label = "floor (swap only)" if name == FLOOR_NOTEBOOK else f"{name[:2]} {argument}"
                    figures[f"{label} median [ms]"] = statistics.median(times)
                    figures[f"{label} worst [ms]"] = max(times)
                    print(f"  {label:24s} median {statistics.median(times):6.1f} ms, worst {max(times):6.1f} ms")
        context.close()
    figures["load average after [1 min]"] = os.getloadavg()[0]
    print(f"  load average (1 min) before {figures['load average before [1 min]']:.1f}, after "
          f"{figures['load average after [1 min]']:.1f}, on {os.cpu_count()} cores: other work slows every figure")
    return figures


def main(argv=None) -> dict:
    p = parser("browser.py", __doc__)
    notebooks_option(p)
    p.add_argument("--changes", type=bounded_int(1, 1000), default=12, help="slider changes timed per slider")
    args = p.parse_args(argv)
    try:
        return bench_browser(args)
    except ClassroomError as error:
        p.exit(2, f"{p.prog}: error: {error}\n")


if __name__ == "__main__":
    main()
