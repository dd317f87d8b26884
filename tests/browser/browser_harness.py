"""A real browser for the tests and the slider benchmark (benchmarks/browser.py): find Chromium,
launch it headless with Playwright, and serve a temporary copy of the notebooks in JupyterLab.

Test plumbing, not part of the installed package: the tests import it from this folder (pytest puts
it on sys.path), the benchmark and .ci/run put tests/browser on sys.path.

Playwright's own browser download (``playwright install``) does not work on every machine, so the
browser is looked up: $DIFFSWERVE_CHROMIUM, then Playwright's installed Chromium, then the usual
names on PATH (Debian's ``chromium``, Chrome).
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import pathlib
import re
import secrets
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

ENV_VAR = "DIFFSWERVE_CHROMIUM"
HOW_TO_GET_ONE = (f"install Chromium (apt-get install chromium) or run `python -m playwright install chromium`, "
                  f"or set {ENV_VAR} to a Chromium/Chrome binary")
BROWSER_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")
# No update checks, sync, crash reports or first-run pages: the tests need no network but their own.
CHROMIUM_FLAGS = ("--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--disable-default-apps", "--no-first-run", "--disable-dev-shm-usage", "--mute-audio")
CLONE = pathlib.Path(__file__).resolve().parents[2]  # the kernels import this clone's package
NOTEBOOKS = CLONE / "notebooks"
JUPYTER_CONFIG = CLONE / "jupyter-config" / "etc" / "jupyter"  # the clone's server configuration
# The clone's JupyterLab default settings (jupyter-config/ installs them into the environment's
# share/jupyter/lab/settings/overrides.d).
SHIPPED_SETTINGS = (CLONE / "jupyter-config" / "share" / "jupyter" / "lab" / "settings" / "overrides.d"
                    / "diffswerve_lite.json")
START_TIMEOUT = 120.0  # s, until JupyterLab answers its API (about 60 s seen on the 2-core machine under load 15)
# JupyterLab settings for the server under test: render every cell (no windowing, so every
# equation and figure is in the page), and no news or update checks (no network).
NO_NEWS = {"@jupyterlab/apputils-extension/notification.jupyterlab-settings": {"fetchNews": "false",
                                                                             "checkForUpdates": False}}
LAB_SETTINGS = {"@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"}, **NO_NEWS}


def find_chromium(playwright=None) -> str | None:
    """Path of a Chromium-family browser, or None (then ``HOW_TO_GET_ONE`` says what to do).

    Looked up in order: $DIFFSWERVE_CHROMIUM, Playwright's own Chromium if it was installed
    (pass a started ``sync_playwright()`` to look there), then the usual names on PATH."""
    candidates = [os.environ.get(ENV_VAR)]
    if playwright is not None:
        candidates.append(playwright.chromium.executable_path)
    candidates += [shutil.which(name) for name in BROWSER_NAMES]
    for candidate in candidates:
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    return None


@functools.cache  # once per process: Playwright's sync API cannot start again while the session's browser runs
def why_no_browser() -> str | None:
    """None when Playwright and a browser are there, else one line saying how to get them."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return "playwright is not installed: pip install playwright, then " + HOW_TO_GET_ONE
    with sync_playwright() as playwright:
        if find_chromium(playwright) is None:
            return "no Chromium found: " + HOW_TO_GET_ONE
    return None


@contextlib.contextmanager
def chromium():
    """Yield a headless Playwright ``Browser`` (Chromium); closed on exit.

    Raises RuntimeError with ``HOW_TO_GET_ONE`` when no browser is found."""
    from playwright.sync_api import sync_playwright
    with sync_playwright() as playwright:
        path = find_chromium(playwright)
        if path is None:
            raise RuntimeError("no Chromium found: " + HOW_TO_GET_ONE)
        flags = list(CHROMIUM_FLAGS)
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            flags.append("--no-sandbox")  # Chromium refuses to run its sandbox as root
        # handle_sigint=False: on Ctrl-C, Playwright's driver (in the terminal's process group) would close
        # the browser while pytest still tears down with it; pytest's KeyboardInterrupt closes it instead.
        browser = playwright.chromium.launch(executable_path=path, headless=True, args=flags, handle_sigint=False)
        try:
            yield browser
        finally:
            browser.close()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class JupyterLab:
    """A running ``jupyter lab`` on 127.0.0.1; ``root`` is the temporary folder it serves."""

    def __init__(self, root: pathlib.Path, port: int, token: str, process: subprocess.Popen):
        self.root, self.port, self.token, self.process = root, port, token, process
        self.url = f"http://127.0.0.1:{port}"

    def page_url(self, relative_path: str) -> str:
        """URL that opens ``relative_path`` (e.g. "notebooks/01_model.ipynb") in JupyterLab, alone:
        in a new workspace, so no tab of an earlier page is restored next to it."""
        return f"{self.url}/lab/workspaces/w{secrets.token_hex(4)}/tree/{relative_path}?token={self.token}"

    def api(self, path: str, method: str = "GET"):
        """JSON answer of the server's REST API at ``path`` (e.g. "status", "kernels")."""
        request = urllib.request.Request(f"{self.url}/api/{path}", method=method,
                                         headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(request, timeout=10) as answer:
            body = answer.read()
        return json.loads(body) if body else None

    def shut_down_kernels(self) -> int:
        """Shut down every kernel of the server (a page closed with notebooks open leaves them
        running); returns how many there were."""
        kernels = self.api("kernels")
        for kernel in kernels:
            with contextlib.suppress(urllib.error.HTTPError):  # one that is already gone
                self.api(f"kernels/{kernel['id']}", method="DELETE")
        return len(kernels)

    def _wait_until_up(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while True:
            if self.process.poll() is not None:
                raise RuntimeError(f"jupyter lab exited with code {self.process.returncode} before answering")
            try:
                self.api("status")
                return
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                if time.monotonic() > deadline:
                    raise RuntimeError(f"jupyter lab did not answer on port {self.port} within {timeout:g} s") from None
                time.sleep(0.1)  # polling interval, not a wait for a state

    def _stop(self) -> None:
        if self.process.poll() is None:
            with contextlib.suppress(OSError, urllib.error.URLError):
                self.api("shutdown", method="POST")  # shuts its kernels down too
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.process.terminate()
                try:
                    self.process.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self.process.kill()
                    self.process.wait()


@contextlib.contextmanager
def jupyter_lab(notebooks: pathlib.Path = NOTEBOOKS, timeout: float = START_TIMEOUT, settings=None):
    """Yield a ``JupyterLab`` serving a temporary copy of ``notebooks`` as ``root/notebooks``.

    The repository is never served: autosave only writes to the copy. The server gets a free
    port, a random token, its own settings/workspace/runtime folders (``settings``, by default
    ``LAB_SETTINGS``; ``NO_NEWS`` keeps JupyterLab's own defaults, as a student has them), and
    kernels that import this checkout of the package. On exit (also on failure) the server and
    its kernels are shut down and the copy is deleted."""
    with tempfile.TemporaryDirectory(prefix="diffswerve-lab-") as tmp:
        tmp = pathlib.Path(tmp)
        root = tmp / "root"
        shutil.copytree(notebooks, root / "notebooks",
                        ignore=shutil.ignore_patterns(".ipynb_checkpoints", "__pycache__"))
        for name, values in (LAB_SETTINGS if settings is None else settings).items():
            target = tmp / "settings" / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(json.dumps(values))
        port, token = free_port(), secrets.token_hex(16)
        # The clone's Jupyter server configuration too (jupyter-config/: diffswerve_lite.saving), as
        # environment.txt installs it, so that the server under test saves as an instructor's does.
        env = dict(os.environ, JUPYTER_RUNTIME_DIR=str(tmp / "runtime"),
                   JUPYTER_CONFIG_PATH=os.pathsep.join(filter(None, [str(JUPYTER_CONFIG),
                                                                     os.environ.get("JUPYTER_CONFIG_PATH")])),
                   PYTHONPATH=os.pathsep.join(filter(None, [str(CLONE), os.environ.get("PYTHONPATH")])))
        command = [sys.executable, "-m", "jupyterlab", "--no-browser", "--ServerApp.ip=127.0.0.1",
                   f"--ServerApp.port={port}", "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}",
                   f"--ServerApp.root_dir={root}", f"--LabApp.user_settings_dir={tmp / 'settings'}",
                   f"--LabApp.workspaces_dir={tmp / 'workspaces'}",
                   "--LabApp.expose_app_in_browser=True"]  # window.jupyterapp: run commands by id
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            command.append("--allow-root")
        log = open(tmp / "jupyter.log", "wb")
        # A session of its own: a Ctrl-C in the terminal interrupts pytest alone, which then stops the server
        # (``_stop``); in the terminal's process group the server stopped itself mid-test (or, on a terminal as
        # its stdin, asked "Shutdown this Jupyter server?"), and the teardown failed on it.
        process = subprocess.Popen(command, cwd=root, env=env, stdin=subprocess.DEVNULL, stdout=log,
                                   stderr=subprocess.STDOUT, start_new_session=True)
        lab = JupyterLab(root, port, token, process)
        try:
            try:
                lab._wait_until_up(timeout)
            except RuntimeError as error:
                log.flush()
                raise RuntimeError(f"{error}; its log ends:\n"
                                   + (tmp / "jupyter.log").read_text(errors="replace")[-2000:]) from None
            yield lab
        finally:
            lab._stop()
            log.close()


# --- Driving a notebook in JupyterLab (through window.jupyterapp, exposed by jupyter_lab()) ---

PAGE_TIMEOUT = 60_000  # ms, for any one state to be reached
RENDER_TIMEOUT = 30_000  # ms for MathJax, images and widgets to reach their state
CURRENT = "window.jupyterapp.shell.currentWidget"  # the notebook panel shown (JavaScript)
KERNEL_IDLE_JS = f"""() => {{
    const panel = {CURRENT};
    const kernel = panel && panel.sessionContext && panel.sessionContext.session
                   && panel.sessionContext.session.kernel;
    return !!(panel.context.isReady && kernel && kernel.connectionStatus === 'connected'
              && kernel.status === 'idle');
}}"""
NOTEBOOK_JSON_JS = f"() => {CURRENT}.model.toJSON()"
DIRTY_JS = f"""() => ({{model: {CURRENT}.model.dirty,
                        tab: !!document.querySelector('.lm-TabBar-tab.jp-mod-current.jp-mod-dirty')}})"""


def open_notebook(page, lab: JupyterLab, relative_path: str, timeout: float = PAGE_TIMEOUT) -> None:
    """Open a notebook of ``lab`` in ``page``, alone, and wait until its kernel is connected and idle.

    A page that shows ``lab`` already closes its notebooks (shutting their kernels down) and opens
    this one in place, which saves loading JupyterLab again."""
    if page.url.startswith(lab.url + "/lab") and page.evaluate("() => !!window.jupyterapp"):
        close_notebooks(page)
        page.evaluate("(path) => { window.jupyterapp.commands.execute('docmanager:open', {path}); }",
                      relative_path)
    else:
        page.goto(lab.page_url(relative_path))
    page.wait_for_function(f"() => window.jupyterapp && {CURRENT} && {CURRENT}.context "
                           f"&& {CURRENT}.context.path === {json.dumps(relative_path)}", timeout=timeout)
    wait_for_idle_kernel(page, timeout)


def close_notebooks(page, timeout: float = PAGE_TIMEOUT) -> None:
    """Shut down the kernels of the open documents and close them, unsaved (the server's copy).

    page.evaluate has no timeout of its own: a shutdown that never answers fails after ``timeout`` ms."""
    page.evaluate("""async (timeout) => {
        const late = new Promise((_, reject) => setTimeout(
            () => reject(new Error(`a kernel did not shut down within ${timeout} ms`)), timeout));
        for (const widget of Array.from(window.jupyterapp.shell.widgets('main'))) {
            if (widget.sessionContext) await Promise.race([widget.sessionContext.shutdown(), late]);
            widget.dispose();
        }
    }""", timeout)


def wait_for_idle_kernel(page, timeout: float = PAGE_TIMEOUT) -> None:
    page.wait_for_function(KERNEL_IDLE_JS, timeout=timeout)


def notebook_json(page) -> dict:
    """The open notebook as JupyterLab holds it (nbformat JSON: outputs, counts, metadata)."""
    return page.evaluate(NOTEBOOK_JSON_JS)


def run_command(page, command: str, args: dict | None = None) -> None:
    """Start a JupyterLab command by id (e.g. "notebook:restart-run-all"); does not wait for it."""
    page.evaluate("([command, args]) => { window.jupyterapp.commands.execute(command, args); }",
                  [command, args or {}])


def restart_and_run_all(page, timeout: float = 180_000) -> dict:
    """Clear the outputs, "Restart Kernel and Run All Cells" (accepting its dialog), and wait until
    every non-empty code cell has an execution count (or one failed: the run stops there) and the
    kernel is idle; return the notebook."""
    run_command(page, "notebook:clear-all-cell-outputs")  # also clears the stored execution counts
    page.wait_for_function(f"() => {CURRENT}.model.toJSON().cells.every(c => c.cell_type !== 'code' "
                           "|| c.execution_count === null)", timeout=timeout)
    run_command(page, "notebook:restart-run-all")
    page.locator(".jp-Dialog .jp-mod-accept").click(timeout=timeout)
    page.wait_for_function(f"""() => {{
        const cells = {CURRENT}.model.toJSON().cells.filter(
            c => c.cell_type === 'code' && [].concat(c.source).join('').trim());
        const failed = cells.some(c => c.outputs.some(o => o.output_type === 'error')
                                  && !(c.metadata.tags || []).includes('raises-exception'));
        return (failed || cells.every(c => c.execution_count !== null)) && ({KERNEL_IDLE_JS})();
    }}""", timeout=timeout)
    return notebook_json(page)


# --- What a notebook shows: equations, figures; a notebook opened once and run once ---

EQUATIONS = ".jp-MarkdownCell mjx-container[display='true']"
IMAGES = ".jp-OutputArea-output[data-mime-type='image/png'] img"
IMAGES_LOADED_JS = f"""(n) => {{
    const images = [...document.querySelectorAll({json.dumps(IMAGES)})];
    return images.length >= n && images.every(img => img.complete && img.naturalWidth > 0);
}}"""


def display_blocks(nb: dict) -> int:
    """The $$...$$ display equations in the markdown cells."""
    return sum(len(re.findall(r"\$\$(.*?)\$\$", "".join(c["source"]), re.S))
               for c in nb["cells"] if c["cell_type"] == "markdown")


def png_outputs(nb: dict) -> int:
    """The PNG figures among the code cells' outputs."""
    return sum("image/png" in o.get("data", {}) for c in nb["cells"] if c["cell_type"] == "code"
               for o in c["outputs"])


def wait_until_rendered(page, nb: dict) -> None:
    """Wait until every display equation is typeset and every stored figure loaded; on a timeout
    return, and let the caller's assertions report the counts."""
    from playwright.sync_api import TimeoutError
    for condition, expected in ((f"(n) => document.querySelectorAll({json.dumps(EQUATIONS)}).length >= n",
                                 display_blocks(nb)), (IMAGES_LOADED_JS, png_outputs(nb))):
        try:
            page.wait_for_function(condition, arg=expected, timeout=RENDER_TIMEOUT)
        except TimeoutError:
            pass


class Opened:
    """One notebook of ``lab``'s served copy, open in ``page``, with what was seen on the way:
    ``served_before`` (its bytes on disk before it was opened), ``stored`` (the notebook as JupyterLab
    loaded it), ``dirty_after_opening``, and, once ``run_all`` ran it, ``ran``.

    Several tests read one Opened (a session fixture): ``run_all`` restarts and runs the notebook
    once, and again only if another test closed it in the meantime (``is_shown``)."""

    def __init__(self, page, lab: JupyterLab, path: str):
        self.page, self.lab, self.path = page, lab, path
        self.served_before = (lab.root / path).read_bytes()
        self.runs = 0  # restarts and runs in the page (run_all)
        self._open()
        self.dirty_after_opening = page.evaluate(DIRTY_JS)

    def _open(self) -> None:
        open_notebook(self.page, self.lab, self.path)
        self.widget_id = self.page.evaluate(f"() => {CURRENT}.id")
        self.stored = notebook_json(self.page)
        wait_until_rendered(self.page, self.stored)  # the checks on opening see a fully rendered page
        self.ran = None

    def is_shown(self) -> bool:
        """Whether the page still shows this notebook as it was opened (no other test closed it)."""
        return self.page.evaluate(f"(id) => !!{CURRENT} && {CURRENT}.id === id && !!document.getElementById(id)",
                                  self.widget_id)

    def shown(self) -> Opened:
        """This notebook in the page: opened again (not run) if another test closed it."""
        if not self.is_shown():
            self._open()
        return self

    def run_all(self) -> dict:
        """The notebook after "Restart Kernel and Run All Cells" in the page (``restart_and_run_all``),
        run once and then read."""
        if self.ran is None or not self.is_shown():
            self.shown()
            self.ran = restart_and_run_all(self.page)
            self.runs += 1
        return self.ran


# --- Sliders of an explorer (interactive.Explorer.widget(): sliders, an Image, an HTML text) ---

EXPLORER_SELECTOR = ".jp-OutputArea-output .widget-vbox:has(.widget-slider):has(img)"
# Resolves with [ms until the new image is loaded and painted, ms until the text changed], from the
# key press on the slider's handle. Armed before the key is pressed.
ARM_LATENCY_JS = """([explorer, slider]) => {
    const box = document.querySelectorAll(%s)[explorer];
    const handle = box.querySelectorAll('.widget-slider')[slider].querySelector('.noUi-handle');
    const img = box.querySelector('img'), text = box.querySelector('.widget-html');
    const oldSrc = img.src, oldText = text.textContent;
    window.__latency = new Promise(resolve => {
        let t0 = null, tText = null;
        handle.addEventListener('keydown', () => { t0 = performance.now(); }, {once: true, capture: true});
        const painted = () => requestAnimationFrame(() => {
            const textWait = () => text.textContent !== oldText
                ? resolve([performance.now() - t0, (tText || performance.now()) - t0])
                : requestAnimationFrame(textWait);
            textWait();
        });
        new MutationObserver((_, observer) => {
            if (text.textContent !== oldText && tText === null) tText = performance.now();
        }).observe(text, {subtree: true, childList: true, characterData: true});
        new MutationObserver((_, observer) => {
            if (img.src === oldSrc) return;
            observer.disconnect();
            if (img.complete && img.naturalWidth > 0) painted();
            else img.addEventListener('load', painted, {once: true});
        }).observe(img, {attributes: true, attributeFilter: ['src']});
    });
    handle.focus();
}""" % json.dumps(EXPLORER_SELECTOR)


def explorer_sliders(page) -> list[list[dict]]:
    """For each explorer on the page, its sliders: description, value, min and max."""
    return page.evaluate("""(selector) => [...document.querySelectorAll(selector)].map(box =>
        [...box.querySelectorAll('.widget-slider')].map(s => {
            const h = s.querySelector('.noUi-handle');
            return {name: s.querySelector('.widget-label').textContent,
                    value: +h.getAttribute('aria-valuenow'), min: +h.getAttribute('aria-valuemin'),
                    max: +h.getAttribute('aria-valuemax'), readout: s.querySelector('.widget-readout').textContent};
        }))""", EXPLORER_SELECTOR)


def explorer_state(page, explorer: int) -> dict:
    """The image (src, loaded, natural and shown size) and text of one explorer."""
    return page.evaluate("""([selector, i]) => {
        const box = document.querySelectorAll(selector)[i], img = box.querySelector('img');
        return {src: img.src, loaded: img.complete && img.naturalWidth > 0, natural_width: img.naturalWidth,
                shown_width: img.getBoundingClientRect().width, text: box.querySelector('.widget-html').textContent};
    }""", [EXPLORER_SELECTOR, explorer])


def move_slider(page, explorer: int, slider: int, key: str, timeout: float = 30_000) -> tuple[float, float]:
    """Press ``key`` (e.g. "ArrowRight") on a focused slider; wait until the figure has changed,
    loaded and been painted, and the text has changed. Returns (figure, text) latency in ms,
    measured in the page with performance.now() from the key press."""
    page.evaluate(ARM_LATENCY_JS, [explorer, slider])
    page.keyboard.press(key)
    figure_ms, text_ms = page.evaluate(
        "(timeout) => Promise.race([window.__latency, new Promise((_, reject) => setTimeout("
        "() => reject(new Error('the figure or the text did not change')), timeout))])", timeout)
    return figure_ms, text_ms
