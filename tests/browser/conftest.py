"""Fixtures for the tests in a real browser (Chromium driven by Playwright).

They skip, with one line saying how to get a browser, when Playwright or Chromium is missing.
"""

import pytest

from diffswerve_lite import browser as real_browser
from diffswerve_lite.classroom import export, notebook_paths


@pytest.fixture(scope="session")
def browser():
    """A headless Playwright ``Browser`` (Chromium), one per test session.

    Open pages with ``browser.new_context()`` / ``context.new_page()`` (or ``browser.new_page()``);
    ``file://`` URLs work, and ``page.route`` can block the network. Skips the test when no
    Chromium or no Playwright is found, saying how to get one."""
    reason = real_browser.why_no_browser()
    if reason:
        pytest.skip(reason)
    with real_browser.chromium() as chromium:
        yield chromium


@pytest.fixture(scope="session")
def jupyter_lab(browser):
    """A ``diffswerve_lite.browser.JupyterLab`` serving temporary copies, one per test session:
    ``notebooks/NN_name.ipynb`` (the stored notebooks) and ``student/NN_name.ipynb`` (student
    copies made by ``classroom.export``). Never the repository: autosave cannot write back.

    ``jupyter_lab.page_url("notebooks/01_model.ipynb")`` opens one (the token is in the URL);
    ``diffswerve_lite.browser.open_notebook(page, jupyter_lab, path)`` opens it and waits for its
    kernel. The server and its kernels are shut down at the end of the session."""
    with real_browser.jupyter_lab() as lab:
        export(notebook_paths(lab.root / "notebooks"), lab.root / "student", "student")
        yield lab


@pytest.fixture
def page(browser):
    """A fresh page in its own browser context (no shared storage), closed after the test."""
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()
    yield page
    context.close()
