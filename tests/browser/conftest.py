"""Fixtures for the tests in a real browser (Chromium driven by Playwright).

They skip, with one line saying how to get a browser, when Playwright or Chromium is missing.

One Chromium, one JupyterLab and one page showing it serve the whole test run, or each pytest-xdist
worker's share of it (loading JupyterLab in a page costs seconds; starting a server more). A test that
needs a notebook opens it in that page, alone, in place of the last one (``browser_harness.open_notebook``);
the server serves temporary copies, never the repository. Each notebook is restarted and run there once
(``ran_notebook``) and every check on a run notebook reads that run: the browser tests of
test_notebooks_in_browser.py and the right-arrow, Try-it and presenting checks of test_rise.py (which also
share one opening of its slideshow: test_rise.Slideshow).
"""

import json
import platform
import urllib.request

import pytest

import browser_harness
from diffswerve_lite.classroom import export, notebook_paths

NOTEBOOK_NAMES = [p.name for p in notebook_paths(browser_harness.NOTEBOOKS)]
# RISE's settings as the clone ships them (browser_harness.SHIPPED_SETTINGS), for the whole session: the
# theme "white" (the default "simple" theme asks Google Fonts) and no slide transition (so that a slide's
# cells are not moving when a test clicks one).
RISE_PLUGIN = "jupyterlab-rise:plugin"
RISE_SETTINGS = json.loads(browser_harness.SHIPPED_SETTINGS.read_text(encoding="utf-8"))[RISE_PLUGIN]


@pytest.fixture(scope="session")
def browser():
    """A headless Playwright ``Browser`` (Chromium), one per test session.

    Open pages with ``browser.new_context()`` / ``context.new_page()`` (or ``browser.new_page()``);
    ``file://`` URLs work, and ``page.route`` can block the network. Skips the test when no
    Chromium or no Playwright is found, saying how to get one."""
    reason = browser_harness.why_no_browser()
    if reason:
        pytest.skip(reason)
    with browser_harness.chromium() as chromium:
        yield chromium


@pytest.fixture(scope="session")
def jupyter_lab(browser):
    """A ``browser_harness.JupyterLab`` serving temporary copies, one per test session:
    ``notebooks/NN_name.ipynb`` (the stored notebooks) and ``student/NN_name.ipynb`` (student
    copies made by ``classroom.export``). Never the repository: autosave cannot write back.

    ``jupyter_lab.page_url("notebooks/01_model.ipynb")`` opens one (the token is in the URL);
    ``browser_harness.open_notebook(page, jupyter_lab, path)`` opens it and waits for its
    kernel. The server and its kernels are shut down at the end of the session."""
    with browser_harness.jupyter_lab(browser_harness.NOTEBOOKS) as lab:
        for path in notebook_paths(lab.root / "notebooks"):
            as_on_this_python(path)
        export(notebook_paths(lab.root / "notebooks"), lab.root / "student", "student")
        set_rise_settings(lab, RISE_SETTINGS)  # before any page loads JupyterLab: it reads them once
        yield lab


def set_rise_settings(lab, settings: dict) -> None:
    """Set jupyterlab-rise's settings through JupyterLab's settings API, as the Settings Editor does."""
    request = urllib.request.Request(
        f"{lab.url}/lab/api/settings/{RISE_PLUGIN}", method="PUT",
        data=json.dumps({"raw": json.dumps(settings)}).encode(),
        headers={"Authorization": f"token {lab.token}", "Content-Type": "application/json"})
    with urllib.request.urlopen(request, timeout=10):
        pass


def as_on_this_python(path):
    """Record this Python's version in a served copy's language_info, as a refresh here would.

    JupyterLab writes the kernel's language_info into a notebook when it opens it, so on any
    Python but the one the notebooks were refreshed with (3.11 in the repository; the floor
    environment runs 3.10) that one field changes and the notebook is marked modified.
    Nothing else may: test_the_modified_check_sees_another_python shows this field alone does it."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    nb["metadata"]["language_info"]["version"] = platform.python_version()
    path.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")


@pytest.fixture
def page(browser):
    """A fresh page in its own browser context (no shared storage), closed after the test."""
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()
    yield page
    context.close()


class LabPage:
    """The one page showing the session's JupyterLab (``page``), and every request it made to
    anything but that JupyterLab (``elsewhere``: aborted; a test clears it and reads it)."""

    def __init__(self, browser, lab):
        self.lab, self.elsewhere = lab, []
        self.context = browser.new_context(viewport={"width": 1280, "height": 900})
        self.page = self.context.new_page()
        self.page.route("**/*", self._route)

    def _route(self, route):
        if route.request.url.startswith((self.lab.url, "data:", "blob:")):
            route.continue_()
        else:
            self.elsewhere.append(route.request.url)
            route.abort()

    def close_all(self) -> None:
        """Close every document and panel (a slideshow too), shutting their kernels down, and shut down
        any kernel left running (a closed panel's): the next test starts from an empty JupyterLab."""
        if "/lab" in self.page.url:
            browser_harness.close_notebooks(self.page)
            self.page.wait_for_selector("iframe[src*='/rise/']", state="detached", timeout=browser_harness.PAGE_TIMEOUT)
        self.lab.shut_down_kernels()

    def close_slides(self) -> None:
        """Close the slideshows alone (RISE's panels), and show the notebook again: its kernel and its run
        stay for the next test that reads it (``ran_notebook``)."""
        if "/lab" not in self.page.url:
            return
        self.page.evaluate("""() => {
            for (const widget of Array.from(window.jupyterapp.shell.widgets('main')))
                if (widget.node.querySelector("iframe[src*='/rise/']")) widget.dispose();
        }""")
        self.page.wait_for_selector("iframe[src*='/rise/']", state="detached", timeout=browser_harness.PAGE_TIMEOUT)
        self.show_the_notebook()  # not the Launcher JupyterLab opens once every document was closed

    def show_the_notebook(self) -> None:
        """Make the notebook the current panel again, a slideshow left open beside it: a slideshow's panel is
        current once opened or clicked, and ``ran_notebook`` reads the current panel (a notebook not current
        counts as closed, and would be opened and run again)."""
        if "/lab" not in self.page.url:
            return
        shown = self.page.evaluate("""() => {
            const notebooks = Array.from(window.jupyterapp.shell.widgets('main')).filter(w => w.sessionContext);
            if (!notebooks.length) return null;
            window.jupyterapp.shell.activateById(notebooks[notebooks.length - 1].id);
            return notebooks[notebooks.length - 1].id;
        }""")
        if shown:
            self.page.wait_for_function("(id) => window.jupyterapp.shell.currentWidget"
                                        " && window.jupyterapp.shell.currentWidget.id === id",
                                        arg=shown, timeout=browser_harness.PAGE_TIMEOUT)


@pytest.fixture(scope="session")
def shared_lab_page(browser, jupyter_lab):
    """The session's one ``LabPage``; closed at the end of the session."""
    lab_page = LabPage(browser, jupyter_lab)
    yield lab_page
    lab_page.close_all()
    lab_page.context.close()


@pytest.fixture
def lab_page(shared_lab_page):
    """The session's page showing JupyterLab (a Playwright ``Page``), with the notebook of an
    earlier test still open in it (``open_notebook`` replaces it)."""
    return shared_lab_page.page


@pytest.fixture(scope="session")
def opened_notebooks(shared_lab_page):
    """{relative path: browser_harness.Opened}: each notebook opened (and run) once for every test that
    reads it."""
    return {}


@pytest.fixture(scope="session", params=NOTEBOOK_NAMES, ids=[name.removesuffix(".ipynb") for name in NOTEBOOK_NAMES])
def ran_notebook(request, shared_lab_page, opened_notebooks) -> browser_harness.Opened:
    """A stored notebook (``notebooks/NN_name.ipynb``) opened in the session's page, and restarted
    and run there once (``Opened.run_all``) for every test that reads it, in any module.

    Session-scoped and parametrized, so pytest runs every test of one notebook together: the
    browser tests, then the presenting checks. A test that closes the notebook (presenting does)
    leaves ``Opened.run_all`` to open and run it again for any later reader."""
    path = f"notebooks/{request.param}"
    if path not in opened_notebooks:
        opened_notebooks[path] = browser_harness.Opened(shared_lab_page.page, shared_lab_page.lab, path)
    return opened_notebooks[path].shown()
