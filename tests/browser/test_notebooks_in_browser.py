"""What the student sees: every notebook, and every student copy, opened in JupyterLab in Chromium.

Each notebook is opened once in the session's page (conftest.ran_notebook, which test_rise.py's
presenting checks share) and driven in order: opened, checked, then "Restart Kernel and Run All
Cells", checked again, then its sliders are moved. Every wait is for a state of the page (kernel
idle, counts set, equations typeset, image loaded), never a fixed time.
"""

import json
import re

import pytest

import browser_harness
from browser_harness import (
    EQUATIONS,
    IMAGES,
    IMAGES_LOADED_JS,
    NOTEBOOKS,
    Opened,
    display_blocks,
    png_outputs,
    wait_until_rendered,
)
from diffswerve_lite.classroom import notebook_paths

NOTEBOOK_NAMES = [p.name for p in notebook_paths(NOTEBOOKS)]
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_FAILURES = ("Loading widget", "Error displaying widget")
WIDGET_REPR = re.compile(r"\b(VBox|HBox|Box|\w*Slider|Image|HTML|Output)\((children|value|layout)=")
RENDER_TIMEOUT = browser_harness.RENDER_TIMEOUT


def widget_outputs(nb: dict) -> int:
    return sum(WIDGET_VIEW in o.get("data", {}) for c in nb["cells"] if c["cell_type"] == "code"
               for o in c["outputs"])


def error_outputs(nb: dict) -> list[str]:
    return [f"cell {i}: {o['ename']}: {o['evalue']}" for i, c in enumerate(nb["cells"])
            if c["cell_type"] == "code" and "raises-exception" not in c["metadata"].get("tags", [])
            for o in c["outputs"] if o["output_type"] == "error"]


def assert_equations_render(page, nb):
    wait_until_rendered(page, nb)
    assert page.locator(EQUATIONS).count() == display_blocks(nb), "display equations typeset vs $$ blocks"
    errors = page.locator("mjx-merror").all_text_contents()
    assert not errors, f"MathJax errors: {errors}"
    raw = [t for t in page.locator(".jp-MarkdownCell .jp-RenderedMarkdown").all_text_contents() if "$$" in t]
    assert not raw, f"raw TeX left: {raw[0][:200]}"


def assert_figures_load(page, nb):
    page.wait_for_function(IMAGES_LOADED_JS, arg=png_outputs(nb), timeout=RENDER_TIMEOUT)
    assert page.locator(IMAGES).count() == png_outputs(nb)
    sizes = page.evaluate(f"""() => [...document.querySelectorAll({json.dumps(IMAGES)})].map(
        img => [img.naturalWidth, img.getBoundingClientRect().width])""")
    stretched = [size for size in sizes if size[1] > size[0] + 0.5]
    assert not stretched, f"figures shown wider than their pixels (natural, shown): {stretched}"


def assert_widgets_render(page, nb):
    expected = widget_outputs(nb)
    # A widget output holds the widget's root view; while loading, or after failing, it holds text.
    selector = ".jp-OutputArea-output:has(> .jupyter-widgets)"
    page.wait_for_function(f"""(n) => document.querySelectorAll({json.dumps(selector)}).length >= n
        || /Error displaying widget/.test(document.body.textContent)""", arg=expected, timeout=RENDER_TIMEOUT)
    assert page.locator(selector).count() == expected
    text = page.locator(".jp-OutputArea").all_text_contents()
    for failure in WIDGET_FAILURES:
        assert not any(failure in t for t in text), failure
    reprs = [m.group(0) for t in text for m in [WIDGET_REPR.search(t)] if m]
    assert not reprs, f"a widget shown as its text repr: {reprs}"


@pytest.fixture(scope="module", params=NOTEBOOK_NAMES)
def student_copy(request, shared_lab_page):
    return Opened(shared_lab_page.page, shared_lab_page.lab, f"student/{request.param}")


@pytest.fixture
def notebook(ran_notebook):
    """A stored notebook opened in the session's page, run there once for all its checks."""
    return ran_notebook


class TestNotebook:
    def test_not_modified_after_opening(self, notebook):
        assert notebook.dirty_after_opening == {"model": False, "tab": False}

    def test_equations_render_on_opening(self, notebook):
        assert_equations_render(notebook.page, notebook.stored)

    def test_stored_figures_load_on_opening(self, notebook):
        assert_figures_load(notebook.page, notebook.stored)

    def test_restart_and_run_all_has_no_error(self, notebook):
        ran = notebook.run_all()
        assert not error_outputs(ran)
        counts = [c["execution_count"] for c in ran["cells"]
                  if c["cell_type"] == "code" and "".join(c["source"]).strip()]
        assert None not in counts

    def test_equations_render_after_running(self, notebook):
        assert_equations_render(notebook.page, notebook.run_all())

    def test_figures_are_produced_and_load(self, notebook):
        ran = notebook.run_all()
        assert png_outputs(ran) == png_outputs(notebook.stored), "figures produced vs stored"
        assert_figures_load(notebook.page, ran)

    def test_widgets_render(self, notebook):
        assert_widgets_render(notebook.page, notebook.run_all())

    def test_each_slider_changes_the_figure_and_the_numbers(self, notebook):
        ran = notebook.run_all()
        page = notebook.page
        explorers = browser_harness.explorer_sliders(page)
        assert len(explorers) == widget_outputs(ran)
        for i, sliders in enumerate(explorers):
            for j, slider in enumerate(sliders):
                before = browser_harness.explorer_state(page, i)
                key = "ArrowRight" if slider["value"] < slider["max"] else "ArrowLeft"
                browser_harness.move_slider(page, i, j, key)  # waits for the new figure and text
                after = browser_harness.explorer_state(page, i)
                assert after["loaded"], slider["name"]
                # HiDPI: two device pixels per shown pixel, never stretched
                assert after["shown_width"] * 2 == pytest.approx(after["natural_width"], abs=1), slider["name"]
                assert after["src"] != before["src"] and after["text"] != before["text"], slider["name"]


class TestStudentCopy:
    def test_not_modified_after_opening(self, student_copy):
        assert student_copy.dirty_after_opening == {"model": False, "tab": False}

    def test_has_no_outputs_and_no_error(self, student_copy):
        assert not any(c.get("outputs") for c in student_copy.stored["cells"])
        assert student_copy.page.locator(".jp-OutputArea-output").count() == 0

    def test_equations_render(self, student_copy):
        assert_equations_render(student_copy.page, student_copy.stored)


def opened_copy(page, lab, name, change):
    """Open a served copy of the first notebook after ``change(metadata)``, as ``name``."""
    nb = json.loads((lab.root / "notebooks" / NOTEBOOK_NAMES[0]).read_text(encoding="utf-8"))
    change(nb["metadata"])
    (lab.root / name).write_text(json.dumps(nb), encoding="utf-8")
    return Opened(page, lab, name)


def test_the_modified_check_sees_a_rewritten_kernelspec(lab_page, jupyter_lab):
    """The check above can fail: a notebook whose kernelspec ipykernel rewrites is seen modified."""
    opened = opened_copy(lab_page, jupyter_lab, "control.ipynb",
                         lambda metadata: metadata["kernelspec"].update(display_name="Python 3"))
    assert opened.dirty_after_opening == {"model": True, "tab": True}


def test_the_modified_check_sees_another_python(lab_page, jupyter_lab):
    """Opened by another Python than it was stored with, a notebook is marked modified: JupyterLab
    records the kernel's version in language_info (README, "Install notes"). The served copies
    carry this Python's version (conftest.as_on_this_python), so the checks above test the rest."""
    opened = opened_copy(lab_page, jupyter_lab, "other_python.ipynb",
                         lambda metadata: metadata["language_info"].update(version="3.0.0"))
    assert opened.dirty_after_opening == {"model": True, "tab": True}
