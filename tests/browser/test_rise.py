"""Presenting live with RISE (jupyterlab-rise) in JupyterLab: every notebook opens as a slideshow from
its slideshow metadata, the setup and solution cells are skipped, the right arrow moves on, and a code
cell run on a slide shows its output on that slide. No request leaves the machine."""

import json
import math
import pathlib
import re
import sys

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


class Slideshow:
    """The slideshow of a notebook the session's page shows with its run (conftest.ran_notebook), opened
    once beside it for every check that walks it (the right-arrow, Try-it and presenting checks below):
    opening one costs Chromium seconds of CPU time, and a check sends it back to where it opened instead.
    ``from_the_start()`` gives its frame."""

    def __init__(self, lab_page, notebook):
        self.lab_page, self.notebook = lab_page, notebook
        self.frame = self.opened = None  # the slideshow's frame and its state on opening (DECK_STATE_JS)

    def is_open(self) -> bool:
        return self.frame is not None and not self.frame.is_detached()

    def from_the_start(self):
        """The slideshow's frame, focused, as Alt+R opens it on the notebook's run: on its first slide, no
        fragment shown, no cell being edited (the state waited for is the one it opened in). The first time,
        the notebook is run (``Opened.run_all``: once in the page) and presented (``open_slides``); then
        Shift+← (reveal.js: the first slide) sends it back, and when that does not restore it (a fragment on
        the first slide), it is opened again.

        The cell selected may differ from a new slideshow's: RISE selects the first code cell of a slide it
        moved to, the first slide's too. A selected checker would show its verdict, which the Try-it check
        reports; a selection never hides one."""
        from playwright.sync_api import TimeoutError as PlaywrightTimeoutError
        page = self.lab_page.page
        if self.is_open():
            self.frame.locator(".reveal").click(position={"x": 5, "y": 5})  # focus the slideshow, in command mode
            page.keyboard.press("Shift+ArrowLeft")
            try:
                self.frame.wait_for_function(f"(opened) => JSON.stringify(({DECK_STATE_JS})())"
                                             " === JSON.stringify(opened)", arg=self.opened, timeout=STEP_TIMEOUT)
            except PlaywrightTimeoutError:
                self.lab_page.close_slides()
            else:
                # as open_slides leaves it, its click on the first slide (the one above was on the slide left shown)
                self.frame.locator(".reveal").click(position={"x": 5, "y": 5})
                return self.frame
        self.lab_page.show_the_notebook()
        self.notebook.run_all()
        self.frame = open_slides(page, self.notebook.path)
        self.opened = self.frame.evaluate(DECK_STATE_JS)
        return self.frame


@pytest.fixture(scope="session")
def notebook_slideshow(shared_lab_page, ran_notebook):
    """ran_notebook's ``Slideshow``, one per notebook, shared by its checks; closed (the notebook stays) once
    they are done, before the next notebook's tests."""
    slideshow = Slideshow(shared_lab_page, ran_notebook)
    yield slideshow
    shared_lab_page.close_slides()


@pytest.fixture
def slideshow(shared_lab_page, notebook_slideshow):
    """``notebook_slideshow``, with the session's page's record of requests elsewhere emptied; before and after
    the test the notebook is the current panel again (conftest.LabPage.show_the_notebook), its run and its
    slideshow left open beside it for the next check of that notebook."""
    shared_lab_page.elsewhere.clear()
    shared_lab_page.show_the_notebook()
    yield notebook_slideshow
    shared_lab_page.show_the_notebook()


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
    skips them; notebook 11's first code cell is on one), else →; and wait until the slideshow moved.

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


CHECKER_CALL = re.compile(r"ds\.exercises\.check_\w+\(\s*(\w+)")
# Each visible checker cell's output text on the shown slide: [cell index, text].
VISIBLE_VERDICTS_JS = """(checkers) => { const cells = document.querySelectorAll('.reveal .slides .jp-Cell');
    return checkers.map(i => [i, cells[i]]).filter(([i, c]) => c.closest('section').classList.contains('present'))
        .map(([i, c]) => [i, [...c.querySelectorAll('.jp-OutputArea-output')]
            .filter(o => o.checkVisibility({checkOpacity: true, checkVisibilityCSS: true})
                         && o.getBoundingClientRect().height > 0)
            .map(o => o.innerText).join('\\n')])
        .filter(([i, text]) => text.trim()); }"""
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def kernel_values(page, names: list[str]) -> dict:
    """{name: the numbers it holds (flattened), or [its text] for an answer that is a word (05's "B",
    11's "differential")} in the kernel of the notebook shown in ``page``, read without a new execution
    count (store_history false)."""
    code = ("import json as _j, numpy as _np\n"
            "def _values(x):\n"
            "    try:\n"
            "        return _np.asarray(x, dtype=float).ravel().tolist()\n"
            "    except (TypeError, ValueError):\n"
            "        return [str(x)]\n"
            f"print(_j.dumps({{_n: _values(globals()[_n]) for _n in {names!r}}}))")
    text = page.evaluate(f"""async (code) => {{
        const kernel = {browser_harness.CURRENT}.sessionContext.session.kernel;
        let out = '';
        const future = kernel.requestExecute({{code, silent: false, store_history: false}});
        future.onIOPub = (msg) => {{ if (msg.header.msg_type === 'stream') out += msg.content.text;
                                     if (msg.header.msg_type === 'error') out += 'ERROR ' + msg.content.evalue; }};
        await future.done;
        return out; }}""", code)
    assert not text.startswith("ERROR"), text
    return json.loads(text)


# The checks of one shown notebook run in file order (pytest keeps it within conftest.ran_notebook's groups): the
# right arrow's and the Try-it slides' leave its run shown and its slideshow open (``Slideshow``); the presenting
# check, last, presents it there too and closes both.
def test_right_arrow_alone_reaches_every_slide_and_fragment_in_order(ran_notebook, slideshow, shipped_settings):
    """Issue 29: from the first slide, → alone shows every slide, sub-slide and fragment of the
    notebook's slideshow metadata, each once, in order, and ends on the last (the notebook shown in the
    session's page with its run, conftest.ran_notebook, presented: ``Slideshow``)."""
    page, relative = slideshow.lab_page.page, ran_notebook.shown().path
    nb = nbformat.read(browser_harness.NOTEBOOKS / pathlib.PurePosixPath(relative).name, as_version=4)
    frame = slideshow.from_the_start()
    shown = walk(page, frame, "ArrowRight")
    ended = frame.evaluate(AT_THE_END_JS)
    assert shown == sorted(shown) and len({tuple(p) for p in shown}) == len(shown), f"out of order: {shown}"
    assert (len(shown), ended) == (slide_starts(nb), True), (
        f"→ showed {len(shown)} of {slide_starts(nb)} slides, sub-slides and fragments: {shown}")


def test_try_it_slides_show_no_answer_after_run_all(ran_notebook, slideshow, shipped_settings):
    """Issue 29: after Run All (the README asks for it before presenting; the solution cells run too),
    no Try-it slide shows a checker's verdict, and so no number equal to an exercise's answer, at any
    step of the slideshow (Space: every slide and fragment).

    The answers are the values the notebook's solution cells computed, read from the kernel: what a
    verdict would give away (the checkers' own expected values agree with them)."""
    page, relative = slideshow.lab_page.page, ran_notebook.path
    ran = ran_notebook.run_all()
    checkers = [i for i, c in enumerate(ran["cells"]) if c["cell_type"] == "code"
                and CHECKER_CALL.search("".join(c["source"]))]
    if not checkers:
        pytest.skip(f"{relative} has no Try-it exercise")
    names = sorted({CHECKER_CALL.search("".join(ran["cells"][i]["source"])).group(1) for i in checkers})
    answers = kernel_values(page, names)
    stored = [i for i in checkers if ran["cells"][i]["outputs"]]
    assert stored, "the run left no verdict to hide: this test could not fail"
    seen = []
    frame = slideshow.from_the_start()
    walk(page, frame, "Space", lambda at: seen.extend([at, *v] for v in frame.evaluate(VISIBLE_VERDICTS_JS, checkers)))

    def shows(text: str, value) -> bool:
        if isinstance(value, str):  # a word answer: shown as a whole word
            return re.search(rf"\b{re.escape(value)}\b", text) is not None
        return bool(value) and any(math.isclose(float(n), value, rel_tol=1e-3) for n in NUMBER.findall(text))

    given_away = [(at, text, name) for at, i, text in seen for name in names
                  for value in answers[name] if shows(text, value)]
    assert given_away == [], f"slides that show an answer: {given_away}"
    assert seen == [], f"verdicts shown on the slides (position, cell, text): {seen}"


def test_presenting_a_run_notebook_moves_its_sliders_and_changes_nothing_on_disk(ran_notebook, presenter, slideshow):
    """As the README says: run the notebook, present it (Alt+R saves it first), run the slider cell on
    its slide and drag the explorer's first slider with the mouse (the arrow keys belong to the
    slideshow): the figure, the numbers and the readout change. The notebook on disk is then the one
    served in all that nbval compares (byte for byte in the environment it was stored from), and,
    reopened in a fresh kernel, shows no broken widget.

    The run is the one the browser tests read (conftest.ran_notebook: restarted and run once in the
    session's page), and the slideshow the one the checks above walked (``Slideshow``: presented once on
    that run); ``before`` is the served file as it was before that page first opened it."""
    lab, page, relative = presenter.lab, presenter.page, ran_notebook.path
    path = browser_harness.NOTEBOOKS / pathlib.PurePosixPath(relative).name
    served = lab.root / relative
    before = ran_notebook.served_before
    has_slider = "interactive." in before.decode() and ".widget()" in before.decode()
    if has_slider and (reason := widget_manager_loads_in_rise()):
        pytest.skip(reason)
    ran_notebook.run_all()  # the session's run, or a new one if a test closed the notebook since
    # The checks before this one share that run (none closes the notebook): one run of it in the page.
    assert ran_notebook.runs == 1, f"{relative} was run {ran_notebook.runs} times in the page: a check closed it"
    try:
        frame = slideshow.from_the_start()  # Alt+R saved the notebook, then opened the slides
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


# --- Issue 29: no answers on the Try-it slides, -> reaches everything, nothing off the frame, a clean clone --

# JupyterLab's default settings that the clone ships for its environment (jupyter-config/ installs this
# file into share/jupyter/lab/settings/overrides.d): the arrow keys belong to the slideshow, no autosave,
# RISE's theme "white" and no transition.
SHIPPED_SETTINGS = browser_harness.SHIPPED_SETTINGS
STEP_TIMEOUT = 10_000  # ms for the slideshow to react to one key press
# Where the slideshow is, as [h, v, visible fragments] of the shown slide (its id is slide-h-v).
POSITION_JS = """() => { const s = document.querySelector('.reveal .slides section.present:not(.stack)');
    const [h, v] = s.id.split('-').slice(1).map(Number);
    return [h, v, s.querySelectorAll('.fragment.visible').length]; }"""
# Whether the shown slide is the deck's last one, with all its fragments shown.
AT_THE_END_JS = """() => { const s = document.querySelector('.reveal .slides section.present:not(.stack)');
    const all = [...document.querySelectorAll('.reveal .slides section:not(.stack)')];
    return all[all.length - 1] === s && !s.querySelector('.fragment:not(.visible)'); }"""
# What going back to the first slide must restore of a slideshow as it opened (``Slideshow``): the slides shown,
# the fragments shown and current, the sub-slide each stack of slides returns to, and no cell being edited.
DECK_STATE_JS = """() => ({present: [...document.querySelectorAll('.reveal .slides section.present')].map(s => s.id),
    editing: !!document.querySelector('.jp-Notebook.jp-mod-editMode'),
    visible: document.querySelectorAll('.reveal .slides .fragment.visible').length,
    current: document.querySelectorAll('.reveal .slides .fragment.current-fragment').length,
    indexv: [...document.querySelectorAll('.reveal .slides > section.stack')]
        .map(s => s.getAttribute('data-previous-indexv') || '0')})"""


@pytest.fixture(scope="module")
def shipped_settings(jupyter_lab):
    """The clone's shipped JupyterLab settings, given to the session's JupyterLab (as user settings,
    through its settings API: the server under test does not read the clone's overrides.d). Pages loaded
    from then on (every slideshow, and ``fresh_lab_page``) read them."""
    shipped = json.loads(SHIPPED_SETTINGS.read_text(encoding="utf-8"))
    for plugin, values in shipped.items():
        set_plugin_settings(jupyter_lab, plugin, values)
    return shipped


def set_plugin_settings(lab, plugin: str, values: dict) -> None:
    """Set one JupyterLab plugin's user settings through the settings API, as the Settings Editor does."""
    import urllib.request
    request = urllib.request.Request(
        f"{lab.url}/lab/api/settings/{plugin}", method="PUT", data=json.dumps({"raw": json.dumps(values)}).encode(),
        headers={"Authorization": f"token {lab.token}", "Content-Type": "application/json"})
    with urllib.request.urlopen(request, timeout=10):
        pass


def slide_starts(nb) -> int:
    """What → has to show one by one: the notebook's slides, sub-slides and fragments (a skipped or
    notes cell starts none)."""
    return sum(c.metadata.get("slideshow", {}).get("slide_type") in ("slide", "subslide", "fragment")
               for c in nb.cells)


def open_slides(page, relative: str, active_cell: int = 0):
    """Present the notebook shown in ``page`` (RISE:preview, Alt+R: saves it, opens the slides in a panel
    beside it) from cell ``active_cell``; the slideshow's frame once every cell is on a slide."""
    cells = page.evaluate(f"() => {browser_harness.CURRENT}.model.cells.length")
    page.evaluate(f"(i) => {{ {browser_harness.CURRENT}.content.activeCellIndex = i; }}", active_cell)
    browser_harness.run_command(page, "RISE:preview")
    iframe = f"iframe[src*='/rise/{relative}']"
    page.wait_for_selector(iframe, timeout=TIMEOUT)
    frame = page.locator(iframe).element_handle().content_frame()
    frame.wait_for_function(f"() => document.querySelectorAll('.reveal .slides .jp-Cell').length === {cells}"
                            " && !!document.querySelector('.reveal .slides section.present')", timeout=TIMEOUT)
    frame.locator(".reveal").click(position={"x": 5, "y": 5})  # focus the slideshow, in command mode
    return frame


def walk(page, frame, key: str, on_each=None) -> list:
    """Press ``key`` until the deck's end, waiting each time until the slideshow moved; the positions
    shown (``on_each(position)`` is called at each). Fails, saying where, when a press does not move."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeoutError
    shown = [frame.evaluate(POSITION_JS)]
    if on_each:
        on_each(shown[-1])
    while not frame.evaluate(AT_THE_END_JS):
        page.keyboard.press(key)
        try:
            frame.wait_for_function(f"(last) => JSON.stringify(({POSITION_JS})()) !== JSON.stringify(last)",
                                    arg=shown[-1], timeout=STEP_TIMEOUT)
        except PlaywrightTimeoutError:
            break  # stuck before the end: the caller's count says so
        shown.append(frame.evaluate(POSITION_JS))
        if on_each:
            on_each(shown[-1])
        assert len(shown) < 500, "the slideshow never reached its end"
    return shown


RISE_PLUGIN = "jupyterlab-rise:plugin"
# The font each theme's stylesheet sets on the slides: once it applies, the stylesheet and its @imports
# were requested (a stylesheet applies only after its imports loaded or failed).
THEME_FONTS = {"white": "Source Sans Pro", "simple": "Lato"}


def rise_own_defaults() -> dict:
    """RISE's own theme and transition, from its installed settings schema (what an instructor gets
    without the clone's settings). pip installs the extension under the environment's data folder
    (share/jupyter/labextensions), where JupyterLab finds it."""
    schema = (pathlib.Path(sys.prefix) / "share" / "jupyter" / "labextensions" / "jupyterlab-rise" / "schemas"
              / "jupyterlab-rise" / "plugin.json")
    if not schema.is_file():
        pytest.skip("jupyterlab-rise's settings schema was not found")
    properties = json.loads(schema.read_text(encoding="utf-8"))["properties"]
    return {key: properties[key]["default"] for key in ("theme", "transition")}


@pytest.mark.parametrize("settings", ["shipped", "rise_defaults"])
def test_a_slideshow_with_the_shipped_settings_asks_no_other_host(presenter, shipped_settings, settings):
    """Issue 29: the clone ships RISE's theme "white" and no transition (jupyter-config/): a slideshow
    opened with them, once its theme's stylesheet applies, has asked nothing of another host. With
    RISE's own defaults (theme "simple") it asks Google Fonts: what the shipped settings prevent, and
    proof that the check can fail."""
    lab, page, relative = presenter.lab, presenter.page, "notebooks/00_start_here.ipynb"
    rise = shipped_settings[RISE_PLUGIN] if settings == "shipped" else rise_own_defaults()
    assert settings != "shipped" or rise == {"theme": "white", "transition": "none"}
    set_plugin_settings(lab, RISE_PLUGIN, rise)  # read by the slideshow's page when it loads
    try:
        browser_harness.open_notebook(page, lab, relative)
        frame = open_slides(page, relative)
        frame.wait_for_function("(font) => getComputedStyle(document.querySelector('.reveal .slides section.present'))"
                                ".fontFamily.includes(font)", arg=THEME_FONTS[rise["theme"]], timeout=TIMEOUT)
        elsewhere = list(presenter.elsewhere)
    finally:
        set_plugin_settings(lab, RISE_PLUGIN, shipped_settings[RISE_PLUGIN])
        presenter.close_all()
    if settings == "shipped":
        assert elsewhere == [], f"requests that left the machine: {elsewhere}"
    else:
        assert any(url.startswith("https://fonts.googleapis.com/") for url in elsewhere), elsewhere


def go_to_cell(page, frame, index: int, on_each=None) -> None:
    """Step on with Space (every slide and fragment) until the slide holding cell ``index`` is shown;
    ``on_each()`` is called at each position on the way (not the last)."""
    on_slide = (f"() => document.querySelectorAll('.reveal .slides .jp-Cell')[{index}].closest('section')"
                ".classList.contains('present')")
    while not frame.evaluate(on_slide):
        assert not frame.evaluate(AT_THE_END_JS), f"no slide shows cell {index}"
        if on_each:
            on_each()
        at = frame.evaluate(POSITION_JS)
        page.keyboard.press("Space")
        frame.wait_for_function(f"(last) => JSON.stringify(({POSITION_JS})()) !== JSON.stringify(last)",
                                arg=at, timeout=STEP_TIMEOUT)


AUTOSAVE_INTERVAL = 1  # s: JupyterLab's autosave interval in the test (its default is 120 s)


def test_presenting_and_running_the_sliders_leaves_the_clone_unchanged_after_autosave(
        browser, presenter, shipped_settings):
    """Issue 29: with the clone's shipped settings (and autosave's interval cut to 1 s), open notebook 06,
    Run All, present it (Alt+R saves it: as stored), run its slider cell on its slide (a new execution
    count in the slideshow's notebook), and give autosave three intervals: the file on disk is the one
    served, byte for byte where the notebooks were stored from this environment."""
    if reason := widget_manager_loads_in_rise():
        pytest.skip(reason)
    lab = presenter.lab
    presenter.close_all()  # the shared page lets the notebook go: this test's page alone has it open
    relative = "notebooks/06_closed_loop.ipynb"
    served = lab.root / relative
    before = served.read_bytes()
    set_plugin_settings(lab, "@jupyterlab/docmanager-extension:plugin",
                        {**shipped_settings["@jupyterlab/docmanager-extension:plugin"],
                         "autosaveInterval": AUTOSAVE_INTERVAL})
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()  # a page loaded now reads those settings
    try:
        browser_harness.open_notebook(page, lab, relative)
        settings = page.evaluate("async () => (await window.jupyterapp.serviceManager.settings.fetch("
                                 "'@jupyterlab/docmanager-extension:plugin')).raw")
        assert f'"autosaveInterval": {AUTOSAVE_INTERVAL}' in settings
        ran = browser_harness.restart_and_run_all(page)
        frame = open_slides(page, relative)
        presented = served.read_bytes()  # Alt+R saved the run notebook
        target = next(i for i, c in enumerate(ran["cells"]) if c["cell_type"] == "code"
                      and ".widget()" in "".join(c["source"]))
        cell = frame.locator(".reveal .slides .jp-Cell").nth(target)
        count = max(c["execution_count"] or 0 for c in ran["cells"] if c["cell_type"] == "code")
        go_to_cell(page, frame, target)
        cell.locator(".jp-InputArea-prompt").click()
        page.keyboard.press("Control+Enter")
        cell.locator(".jp-InputArea-prompt", has_text=f"[{count + 1}]").wait_for(timeout=TIMEOUT)
        frame.wait_for_function(f"(selector) => {{ const s = ({EXPLORER_STATE_JS})(selector);"
                                " return !!s && s.on_slide && s.loaded; }", arg=EXPLORER, timeout=TIMEOUT)
        # An autosave would write within an interval of the change; give it three (the state waited for
        # is the file changing; its absence is the pass).
        import time
        deadline = time.monotonic() + 3 * AUTOSAVE_INTERVAL + 2
        while served.read_bytes() == presented and time.monotonic() < deadline:
            time.sleep(0.1)  # polling interval
        after = served.read_bytes()
    finally:
        browser_harness.close_notebooks(page)
        context.close()
        lab.shut_down_kernels()
    assert after == presented, f"autosave wrote {served.name} back: {changed_parts(presented, after) or 'bytes'}"
    assert not (changes := changed_parts(before, after)), f"presenting changed {served.name}: {changes}"
    if stored_in_this_environment(before):
        assert after == before, f"presenting reformatted {served.name} on disk"


# What must stay reachable on a slide: its blocks (cells, their input and output areas, code lines,
# printed blocks, figures, equations, and a slider's label, track and readout).
BLOCKS = (".jp-Cell, .jp-InputArea, .jp-OutputArea-output, .cm-line, .jp-OutputArea-output pre, img, "
          "mjx-container, p, li, table, h1, h2, h3, .widget-slider, .widget-label, .widget-readout, .widget-html")
# What draws on a slide: text, code lines, printed blocks, figures, display equations, a slider, a widget's text.
CONTENT = ("p, li, h1, h2, h3, h4, h5, h6, table, .cm-line, .jp-OutputArea-output pre, img, "
           "mjx-container[display='true'], .widget-slider, .widget-html")
# On the shown slide: the blocks that lie outside the frame or outside the slide's scroll area, or are
# cut off by an ancestor that clips; and the pairs of sibling blocks (cells; a cell's input and output;
# a widget box's children) that overlap, and of content blocks (CONTENT), neither inside the other, that
# do. Each entry names the block by its first characters.
OFF_FRAME_JS = """([blocks, CONTENT]) => {
    const s = document.querySelector('.reveal .slides section.present:not(.stack)');
    const frame = {left: 0, top: 0, right: window.innerWidth, bottom: window.innerHeight};
    const shown = e => e.checkVisibility({checkOpacity: true, checkVisibilityCSS: true})
        && e.getBoundingClientRect().width > 0 && e.getBoundingClientRect().height > 0;
    const name = e => (e.className && e.className.baseVal === undefined ? e.className.split(' ')[0] : e.tagName)
        + ' "' + (e.innerText || e.alt || '').trim().slice(0, 40) + '"';
    const outside = (r, b) => r.left < b.left - 1 || r.right > b.right + 1
        || r.top < b.top - 1 || r.bottom > b.bottom + 1;
    const off = [], overlaps = [];
    const sr = s.getBoundingClientRect();
    if (outside(sr, frame)) off.push('the slide itself ' + JSON.stringify([sr.top, sr.bottom, sr.right]));
    // The slide scrolls inside the frame: its content spans scrollHeight from the top of its scroll area.
    const scrolls = ['auto', 'scroll'].includes(getComputedStyle(s).overflowY);
    const area = {left: sr.left, right: sr.right, top: sr.top - s.scrollTop,
                  bottom: scrolls ? sr.top - s.scrollTop + s.scrollHeight : sr.bottom};
    for (const e of s.querySelectorAll(blocks)) {
        if (!shown(e)) continue;
        const r = e.getBoundingClientRect();
        const reach = area;
        let clipped = false;
        for (let a = e.parentElement; a && a !== s; a = a.parentElement) {
            const st = getComputedStyle(a), ar = a.getBoundingClientRect();
            const scrollX = ['auto', 'scroll'].includes(st.overflowX);
            const scrollY = ['auto', 'scroll'].includes(st.overflowY);
            const clipX = st.overflowX !== 'visible', clipY = st.overflowY !== 'visible';
            if ((clipX && !scrollX && (r.left < ar.left - 1 || r.right > ar.right + 1))
                || (clipY && !scrollY && (r.top < ar.top - 1 || r.bottom > ar.bottom + 1))) {
                clipped = true; break; }
            if (scrollX || scrollY) break;  // reachable inside that scroller (itself a block checked here)
        }
        if (clipped) off.push('cut off: ' + name(e));
        else if (outside(r, reach))
            off.push('out of reach: ' + name(e) + ' '
                     + JSON.stringify([Math.round(r.top), Math.round(r.bottom), Math.round(r.right)]));
    }
    const groups = [[...s.querySelectorAll('.jp-Cell')]];
    for (const c of s.querySelectorAll('.jp-Cell'))
        groups.push([...c.querySelectorAll(':scope > .jp-Cell-inputWrapper, :scope > .jp-Cell-outputWrapper')]);
    for (const b of s.querySelectorAll('.widget-box')) groups.push([...b.children]);
    for (const group of groups) {
        const items = group.filter(shown);
        for (let i = 0; i < items.length; i++) for (let j = i + 1; j < items.length; j++) {
            const a = items[i].getBoundingClientRect(), b = items[j].getBoundingClientRect();
            const w = Math.min(a.right, b.right) - Math.max(a.left, b.left);
            const h = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
            if (w > 1 && h > 1) overlaps.push(name(items[i]) + ' over ' + name(items[j]));
        }
    }
    // Drawn content over drawn content: two visible content blocks, neither inside the other, whose boxes
    // intersect. An output that spills past its cell's box draws over the next cell while the two cells'
    // boxes (the siblings above) do not meet.
    const content = [...s.querySelectorAll(CONTENT)].filter(shown);
    for (let i = 0; i < content.length; i++) for (let j = i + 1; j < content.length; j++) {
        if (content[i].contains(content[j]) || content[j].contains(content[i])) continue;
        const a = content[i].getBoundingClientRect(), b = content[j].getBoundingClientRect();
        const w = Math.min(a.right, b.right) - Math.max(a.left, b.left);
        const h = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
        if (w > 1 && h > 1) overlaps.push('drawn: ' + name(content[i]) + ' over ' + name(content[j]));
    }
    return {off, overlaps};
}"""
SIZES = {"1280x720": (1280, 720), "1920x1080": (1920, 1080)}
SLIDER_NOTEBOOK = "notebooks/06_closed_loop.ipynb"


def off_the_frame(frame) -> dict:
    found = frame.evaluate(OFF_FRAME_JS, [BLOCKS, CONTENT])
    return {k: v for k, v in found.items() if v}


@pytest.mark.parametrize("mode", ["side_panel", "full_screen"])
@pytest.mark.parametrize("size", SIZES)
def test_nothing_below_or_beyond_the_frame_before_and_after_the_sliders_run(browser, presenter, shipped_settings,
                                                                              size, mode):
    """Issue 29: on every slide of notebook 06 (run, as the README says), and on its slider slide once
    the slider cell ran there, every block is inside the frame or within reach of the slide's scroll
    bar, none is cut off, and no two sibling blocks overlap; in RISE's side panel and in full screen
    (RISE's page alone at the screen's size), at 1280×720 and 1920×1080."""
    if reason := widget_manager_loads_in_rise():
        pytest.skip(reason)
    lab, relative = presenter.lab, SLIDER_NOTEBOOK
    width, height = SIZES[size]
    context = browser.new_context(viewport={"width": width, "height": height})
    page = context.new_page()
    found = []
    try:
        browser_harness.open_notebook(page, lab, relative)
        ran = browser_harness.restart_and_run_all(page)
        if mode == "side_panel":
            frame, keys = open_slides(page, relative), page
        else:
            # As RISE's "Open as Reveal Slideshow" (a new tab): save the run notebook, then open its slideshow's
            # page, on the kernel the notebook keeps (no slideshow beside it: one more would cost CPU time alone).
            page.evaluate(f"async () => {{ await {browser_harness.CURRENT}.context.save(); }}")
            full = context.new_page()
            full.goto(f"{lab.url}/rise/{relative}?token={lab.token}")
            full.wait_for_selector(".reveal .slides section.present .jp-Cell", timeout=TIMEOUT)
            full.wait_for_function(f"() => document.querySelectorAll('.reveal .slides .jp-Cell').length"
                                   f" === {len(ran['cells'])}", timeout=TIMEOUT)
            full.locator(".reveal").click(position={"x": 5, "y": 5})
            frame, keys = full, full
        target = next(i for i, c in enumerate(ran["cells"]) if c["cell_type"] == "code"
                      and ".widget()" in "".join(c["source"]))

        def measure(when):
            found.extend([frame.evaluate(POSITION_JS), when, k, v] for k, v in off_the_frame(frame).items())

        go_to_cell(keys, frame, target, on_each=lambda: measure("before"))  # each slide up to the slider's
        measure("before")  # the slider's slide, its cell not run yet
        cell = frame.locator(".reveal .slides .jp-Cell").nth(target)
        cell.locator(".jp-InputArea-prompt").click()
        keys.keyboard.press("Control+Enter")
        frame.wait_for_function(f"(selector) => {{ const s = ({EXPLORER_STATE_JS})(selector);"
                                " return !!s && s.on_slide && s.loaded; }", arg=EXPLORER, timeout=TIMEOUT)
        frame.wait_for_function("() => [...document.querySelectorAll('.reveal .slides section.present img')]"
                                ".every(i => i.complete)", timeout=TIMEOUT)
        measure("after the slider cell ran")
        frame.locator(".reveal").click(position={"x": 5, "y": 5})  # back to the slideshow, in command mode
        walk(keys, frame, "Space", lambda at: measure("after the slider cell ran"))  # the rest of the deck
        assert frame.evaluate(AT_THE_END_JS), "Space did not reach the deck's end"
    finally:
        browser_harness.close_notebooks(page)
        context.close()
        lab.shut_down_kernels()
    assert found == [], "blocks off the frame or overlapping (position, when, what): " + json.dumps(found, indent=1)
