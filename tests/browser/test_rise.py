"""Presenting live with RISE (jupyterlab-rise) in JupyterLab: every notebook opens as a slideshow from
its slideshow metadata, the setup and solution cells are skipped, the right arrow moves on, and a code
cell run on a slide shows its output on that slide. No request leaves the machine."""

import json
import pathlib
import re

import nbformat
import pytest

import browser_harness
from diffswerve_lite import classroom

NOTEBOOKS = classroom.notebook_paths(browser_harness.NOTEBOOKS)
TIMEOUT = 60_000  # ms, for any one state
SKIPPED_TAGS = {"setup", "solution"}  # tags whose cells a slideshow never shows


@pytest.fixture
def presenter(shared_lab_page):
    """The session's page showing JupyterLab (conftest.LabPage: RISE's theme "white" and no slide
    transition are set for the whole session), its record of requests elsewhere emptied; after the
    test every document and slideshow is closed and no kernel is left running."""
    shared_lab_page.elsewhere.clear()
    yield shared_lab_page
    shared_lab_page.close_all()


def skipped(cell) -> bool:
    return bool(SKIPPED_TAGS & set(cell.metadata.get("tags", [])))


FITS_JS = """() => { const s = document.querySelector('.reveal .slides section.present:not(.stack)');
    const frame = document.querySelector('.reveal .slides').getBoundingClientRect().height;
    return {cut: [...s.querySelectorAll('.cm-scroller, .jp-OutputArea-output pre')]
                     .filter(e => e.scrollWidth > e.clientWidth + 1).map(e => e.textContent.slice(0, 60)),
            taller: s.getBoundingClientRect().height > frame + 1}; }"""

# Whether the shown slide has a sub-slide below it (a vertical slide in its stack, reached with ↓).
HAS_SUBSLIDE_BELOW_JS = """() => { const s = document.querySelector('.reveal .slides section.present:not(.stack)');
    return s.parentElement.classList.contains('stack') && !!s.nextElementSibling
        && s.nextElementSibling.tagName === 'SECTION'; }"""

# The notebook in which a cell is also run on its slide: running is the same for every notebook, and
# each run costs a restart and a full run of the notebook.
RUN_IN = "01_model"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_rise_presents_the_notebook(presenter, path):
    lab, page = presenter.lab, presenter.page
    nb = nbformat.read(path, as_version=4)
    relative = f"notebooks/{path.name}"
    browser_harness.open_notebook(page, lab, relative)
    run_a_cell = path.stem == RUN_IN
    # As the README says: run the notebook once (the skipped setup cell too), then present it.
    ran = browser_harness.restart_and_run_all(page)["cells"] if run_a_cell else nb.cells
    count = max(c["execution_count"] or 0 for c in ran if c["cell_type"] == "code")
    target = next(i for i, c in enumerate(nb.cells) if c.cell_type == "code"
                  and c.metadata["slideshow"]["slide_type"] != "skip" and ran[i]["outputs"])
    expected = "".join("".join(o.get("text", "")) for o in ran[target]["outputs"] if o["output_type"] == "stream")
    pictures = sum("image/png" in o.get("data", {}) for o in ran[target]["outputs"])
    page.evaluate("() => { window.jupyterapp.shell.currentWidget.content.activeCellIndex = 0; }")

    try:
        browser_harness.run_command(page, "RISE:preview")  # Alt+R: the slideshow in a panel beside the notebook
        iframe = f"iframe[src*='/rise/{relative}']"
        page.wait_for_selector(iframe, timeout=TIMEOUT)
        frame = page.locator(iframe).element_handle().content_frame()
        frame.wait_for_selector(".reveal .slides section.present .jp-Cell", timeout=TIMEOUT)
        frame.wait_for_function("() => document.querySelectorAll('.reveal .slides .jp-Cell').length"
                                f" === {len(nb.cells)}", timeout=TIMEOUT)

        # Skipped: the setup and solution cells (slide_type "skip") and nothing else.
        hidden = frame.evaluate("""() => [...document.querySelectorAll('.reveal .slides .jp-Cell')].map(
            c => c.classList.contains('reveal-skip'))""")
        assert hidden == [c.metadata["slideshow"]["slide_type"] == "skip" for c in nb.cells]
        assert all(hidden[i] for i, c in enumerate(nb.cells) if skipped(c))

        # The right arrow moves on until the slide holding the target cell is shown.
        cells = ".reveal .slides .jp-Cell"
        on_slide = (f"() => document.querySelectorAll('{cells}')[{target}].closest('section')"
                    ".classList.contains('present')")
        frame.locator(".reveal").click(position={"x": 5, "y": 5})  # focus the slideshow, in command mode
        for _ in range(len(nb.cells)):
            # Every slide shown fits (notebooks/rise.css): no code or printed line cut off at the right
            # edge, and no slide taller than the frame (a tall one scrolls inside it).
            assert frame.evaluate(FITS_JS) == {"cut": [], "taller": False}, frame.evaluate(WHERE_JS)
            if frame.evaluate(on_slide):
                break
            step_as_a_presenter(page, frame)
        assert frame.evaluate(on_slide), "the arrows did not reach the slide of the first code cell"

        if run_a_cell:
            # Run it on the slide: select it, Ctrl+Enter (Shift+Enter selects the next cell, and RISE follows
            # it to the next slide when that cell is there). It gets the kernel's next count, and its output
            # (the same as in the notebook) is on this slide.
            cell = frame.locator(cells).nth(target)
            cell.locator(".jp-InputArea-prompt").click()
            page.keyboard.press("Control+Enter")
            cell.locator(".jp-InputArea-prompt", has_text=f"[{count + 1}]").wait_for(timeout=TIMEOUT)
            shown_js = ("([i, stream]) => { const c = document.querySelectorAll('.reveal .slides .jp-Cell')[i];"
                        " const out = c.querySelector('.jp-OutputArea'); if (!out) return null;"
                        " const outputs = [...out.querySelectorAll('.jp-OutputArea-output')];"
                        " return {outputs: outputs.length, pictures: out.querySelectorAll('img').length,"
                        " stream_shown: outputs.map(o => o.textContent).join('').includes(stream),"
                        " on_slide: c.closest('section').classList.contains('present')"
                        "     && out.getBoundingClientRect().height > 0}; }")
            want = {"outputs": len(ran[target]["outputs"]), "pictures": pictures, "stream_shown": True,
                    "on_slide": True}
            stream = expected.strip()
            try:
                frame.wait_for_function(f"([i, stream, want]) => JSON.stringify(({shown_js})([i, stream]))"
                                        " === JSON.stringify(want)", arg=[target, stream, want], timeout=TIMEOUT)
            except Exception:  # a timeout: say what the slide shows instead
                assert frame.evaluate(shown_js, [target, stream]) == want
                raise
    finally:
        presenter.close_all()  # the slideshow and the notebook, and its kernel
    assert presenter.elsewhere == [], f"requests that left the machine: {presenter.elsewhere}"


# --- Presenting a run notebook: its sliders work on the slide, and nothing changes on disk ----------

EXPLORER = ".jp-OutputArea-output .widget-vbox:has(.widget-slider):has(img)"
EXPLORER_STATE_JS = """(selector) => { const box = document.querySelector(selector); if (!box) return null;
    const img = box.querySelector('img');
    return {src: img.src, loaded: img.complete && img.naturalWidth > 0,
            text: box.querySelector('.widget-html').textContent,
            readout: box.querySelector('.widget-readout').textContent,
            on_slide: box.closest('section').classList.contains('present')}; }"""
# Where the slideshow is: the shown slide and how many of its fragments are visible.
WHERE_JS = ("() => { const s = document.querySelector('.reveal .slides section.present:not(.stack)');"
            " return [...document.querySelectorAll('.reveal .slides section')].indexOf(s) + ':'"
            " + s.querySelectorAll('.fragment.visible').length; }")


def step_as_a_presenter(page, frame) -> None:
    """One step on, as a presenter steps: ↓ to a sub-slide below this one (→ goes to the next slide and
    skips them; notebook 10's first code cell is on one), else →; and wait until the slideshow moved.

    When ↓ does not move (a sub-slide below that shows nothing, or a cell the run left active takes the
    key), → does.
    """
    from playwright.sync_api import TimeoutError as PlaywrightTimeoutError
    shown = frame.evaluate(WHERE_JS)
    moved = f"(shown) => ({WHERE_JS})() !== shown"
    if frame.evaluate(HAS_SUBSLIDE_BELOW_JS):
        page.keyboard.press("ArrowDown")
        try:
            frame.wait_for_function(moved, arg=shown, timeout=5000)
            return
        except PlaywrightTimeoutError:
            pass  # a hidden sub-slide: on to the next slide
    page.keyboard.press("ArrowRight")
    frame.wait_for_function(moved, arg=shown, timeout=TIMEOUT)


def widget_manager_loads_in_rise() -> str | None:
    """None when this environment's widget manager renders widgets in RISE's slideshow page, else why not."""
    from importlib.metadata import version
    found = version("jupyterlab_widgets")
    if found != "3.0.10":
        return (f"jupyterlab_widgets {found}: RISE's slideshow page shows widgets as text from 3.0.11 on "
                "(jupyterlab-contrib/rise issue 119); the present extra installs 3.0.10")
    return None


def test_presenting_a_run_notebook_moves_its_sliders_and_changes_nothing_on_disk(ran_notebook, presenter):
    """As the README says: run the notebook, present it (Alt+R saves it first), run the slider cell on
    its slide and drag the explorer's first slider with the mouse (the arrow keys belong to the
    slideshow): the figure, the numbers and the readout change. The notebook on disk is then the one
    served in all that nbval compares (byte for byte in the environment it was stored from), and,
    reopened in a fresh kernel, shows no broken widget.

    The run is the one the browser tests read (conftest.ran_notebook: restarted and run once in the
    session's page); ``before`` is the served file as it was before that page first opened it."""
    lab, page, relative = presenter.lab, presenter.page, ran_notebook.path
    path = browser_harness.NOTEBOOKS / pathlib.PurePosixPath(relative).name
    served = lab.root / relative
    before = ran_notebook.served_before
    has_slider = "interactive." in before.decode() and ".widget()" in before.decode()
    if has_slider and (reason := widget_manager_loads_in_rise()):
        pytest.skip(reason)
    ran_notebook.run_all()  # the session's run, or a new one if a test closed the notebook since
    page.evaluate("() => { window.jupyterapp.shell.currentWidget.content.activeCellIndex = 0; }")
    try:
        browser_harness.run_command(page, "RISE:preview")  # saves the notebook, then opens the slides
        iframe = f"iframe[src*='/rise/{relative}']"
        page.wait_for_selector(iframe, timeout=TIMEOUT)
        frame = page.locator(iframe).element_handle().content_frame()
        frame.wait_for_selector(".reveal .slides section.present .jp-Cell", timeout=TIMEOUT)
        if has_slider:
            # The slider cell's widget lives in the kernel only (the saved notebook holds no widget view):
            # on its slide, run it (Ctrl+Enter), as the README says, and its sliders appear there.
            cells = json.loads(before)["cells"]
            target = next(i for i, c in enumerate(cells) if c["cell_type"] == "code"
                          and ".widget()" in "".join(c["source"]))
            on_slide = (f"() => document.querySelectorAll('.reveal .slides .jp-Cell')[{target}].closest('section')"
                        ".classList.contains('present')")
            frame.wait_for_function(f"() => document.querySelectorAll('.reveal .slides .jp-Cell').length === "
                                    f"{len(cells)}", timeout=TIMEOUT)
            frame.locator(".reveal").click(position={"x": 5, "y": 5})
            for _ in range(len(cells)):  # bound: one press per cell at most
                if frame.evaluate(on_slide):
                    break
                step_as_a_presenter(page, frame)
            assert frame.evaluate(on_slide), "the right arrow did not reach the slide of the sliders"
            frame.locator(".reveal .slides .jp-Cell").nth(target).locator(".jp-InputArea-prompt").click()
            page.keyboard.press("Control+Enter")
            frame.wait_for_function(f"(selector) => {{ const s = ({EXPLORER_STATE_JS})(selector);"
                                    " return !!s && s.on_slide && s.loaded; }", arg=EXPLORER, timeout=TIMEOUT)
            old = frame.evaluate(EXPLORER_STATE_JS, EXPLORER)
            handle = frame.locator(EXPLORER).locator(".widget-slider").first.locator(".noUi-handle")
            track = frame.locator(EXPLORER).locator(".widget-slider").first.locator(".noUi-base").bounding_box()
            box = handle.bounding_box()
            page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
            page.mouse.down()
            page.mouse.move(track["x"] + 0.8 * track["width"], box["y"] + box["height"] / 2, steps=5)
            page.mouse.up()  # released: the explorer redraws (continuous_update=False)
            frame.wait_for_function(f"([old, selector]) => {{ const now = ({EXPLORER_STATE_JS})(selector);"
                                    " return now.loaded && now.src !== old.src && now.text !== old.text"
                                    " && now.readout !== old.readout; }", arg=[old, EXPLORER], timeout=TIMEOUT)
    finally:
        presenter.close_all()  # the slideshow and the notebook, and its kernel
    after = served.read_bytes()
    # What nbval compares is as stored in any environment; in the one the notebooks were stored from
    # (their setup cell prints it), the file is byte for byte as stored. Elsewhere the figures' bytes and
    # the version line differ (README, "Modified" on opening).
    assert not (changes := changed_parts(before, after)), f"presenting changed {path.name} on disk: {changes}"
    if stored_in_this_environment(before):
        assert after == before, f"presenting reformatted {path.name} on disk"
    browser_harness.open_notebook(page, lab, relative)  # a fresh kernel: what the next class sees
    page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=TIMEOUT)
    shown = page.locator(".jp-Notebook").inner_text()
    assert "model not found" not in shown and "Error displaying widget" not in shown


def printed_versions() -> str:
    """This environment's version line, as each notebook's setup cell prints it."""
    import contextlib
    import io

    from diffswerve_lite import printing
    with contextlib.redirect_stdout(io.StringIO()) as printed:
        printing.print_versions()
    return printed.getvalue()


def stored_in_this_environment(stored: bytes) -> bool:
    """Whether the notebook's stored setup output is this environment's version line."""
    cells = json.loads(stored)["cells"]
    setup = next(c for c in cells if "setup" in c["metadata"].get("tags", []))
    return printed_versions() in "".join("".join(o.get("text", "")) for o in setup["outputs"])


def sanitizers():
    """The project's nbval sanitizers (tests/nbval_sanitize.cfg, read as nbval reads it)."""
    import configparser
    config = configparser.ConfigParser()
    config.read(browser_harness.CLONE / "tests" / "nbval_sanitize.cfg")
    return [(re.compile(config[s]["regex"]), config[s]["replace"]) for s in config.sections()]


SANITIZERS = sanitizers()


def compared(output: dict) -> dict:
    """An output as nbval compares it: text after the project's sanitizers, a figure only by its type."""
    def text(value):
        value = "".join(value) if isinstance(value, list) else value
        for pattern, replacement in SANITIZERS:
            value = pattern.sub(replacement, value)
        return value
    shown = {k: v for k, v in output.items() if k not in ("metadata", "execution_count")}
    if "text" in shown:
        shown["text"] = text(shown["text"])
    if "data" in shown:
        shown["data"] = {k: ("<figure>" if k.startswith("image/") else text(v)) for k, v in shown["data"].items()}
    return shown


def changed_parts(before: bytes, after: bytes) -> str:
    """Which metadata or which cells differ in what nbval compares (outputs of a cell tagged
    nbval-ignore-output are not), in one line; empty when none does."""
    old, new = json.loads(before), json.loads(after)
    parts = [f"metadata.{k}" for k in set(old["metadata"]) | set(new["metadata"])
             if old["metadata"].get(k) != new["metadata"].get(k)]
    if len(old["cells"]) != len(new["cells"]):
        return ", ".join(parts + [f"{len(old['cells'])} cells became {len(new['cells'])}"])
    for c, d in zip(old["cells"], new["cells"]):
        outputs = ((lambda cell: None) if "nbval-ignore-output" in c["metadata"].get("tags", [])
                   else (lambda cell: [compared(o) for o in cell.get("outputs", [])]))
        if ({k: v for k, v in c.items() if k != "outputs"} != {k: v for k, v in d.items() if k != "outputs"}
                or outputs(c) != outputs(d)):
            parts.append(f"cell {c.get('id')}")
    return ", ".join(parts)
