"""Fixtures for the tests in a real browser (Chromium driven by Playwright).

They skip, with one line saying how to get a browser, when Playwright or Chromium is missing.
"""

import json
import platform

import pytest

import browser_harness
from diffswerve_lite.classroom import export, notebook_paths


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
        yield lab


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
