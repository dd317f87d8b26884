"""Ctrl-C in the middle of the browser tests ends as pytest ends an interrupted run: its short summary
("KeyboardInterrupt", then "=== ... in N s ==="), no teardown traceback, and no JupyterLab, kernel or
Chromium left running (issue 29).

A terminal sends Ctrl-C's SIGINT to its whole foreground process group. The harness's JupyterLab and
Playwright's driver were in it and stopped while pytest still needed them: the driver closed Chromium
(its handleSIGINT; the teardown's page calls raised TargetClosedError) and JupyterLab exited (the
teardown's API calls were refused). Each fix alone still ends in a teardown traceback. Here pytest runs
the RISE tests in a process group of its own; once JupyterLab is up and a page has opened a notebook in
it (a kernel is running), the group gets SIGINT, as from a terminal."""

import contextlib
import glob
import json
import os
import pathlib
import re
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

import pytest

import browser_harness

UP_TIMEOUT = 400.0  # s until a notebook is open in the served JupyterLab (about 160 s seen under load 4)
END_TIMEOUT = 180.0  # s for the interrupted run to tear down and exit
SUMMARY = re.compile(r"^=+ .*\bin \d+(\.\d+)?s\b.* =+$")  # pytest's last line, e.g. "=== 1 passed in 9.1s ==="


def kernels_running(runtime: pathlib.Path) -> bool:
    """Whether the JupyterLab whose runtime folder is ``runtime`` answers and runs a kernel."""
    for info in runtime.glob("jpserver-*.json"):
        server = json.loads(info.read_text())
        request = urllib.request.Request(f"{server['url'].rstrip('/')}/api/kernels",
                                         headers={"Authorization": f"token {server['token']}"})
        try:
            with urllib.request.urlopen(request, timeout=5) as answer:
                return bool(json.loads(answer.read()))
        except (urllib.error.URLError, ConnectionError, TimeoutError, ValueError):
            return False
    return False


def processes_using(folder: pathlib.Path) -> dict[int, str]:
    """{pid: command line} of the running processes that name ``folder`` (JupyterLab's root and runtime
    folders, a kernel's connection file and Chromium's profile are all inside it)."""
    found = {}
    for cmdline in glob.glob("/proc/[0-9]*/cmdline"):
        try:
            line = pathlib.Path(cmdline).read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:  # ended meanwhile
            continue
        if str(folder) in line:
            found[int(pathlib.Path(cmdline).parent.name)] = line[:200]
    return found


def test_ctrl_c_ends_with_the_summary_and_leaves_no_server_running(tmp_path):
    if not sys.platform.startswith("linux"):
        pytest.skip("reads the running processes from /proc (Linux)")
    if reason := browser_harness.why_no_browser():
        pytest.skip(reason)
    pytest.importorskip("jupyterlab", reason="pip install jupyterlab to test the JupyterLab fixture")
    # The run's temporary folders (the served copy, Chromium's profile) go here; a short path, as Chromium's
    # socket in its profile must have one (under 108 characters).
    with tempfile.TemporaryDirectory(prefix="ds-ctrl-c-", ignore_cleanup_errors=True) as temp:
        interrupt_a_run(pathlib.Path(temp), tmp_path / "pytest.out")


def interrupt_a_run(temp: pathlib.Path, output: pathlib.Path) -> None:
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")}  # no outer xdist or addopts
    env["TMPDIR"] = str(temp)
    command = [sys.executable, "-m", "pytest", "tests/browser/test_rise.py", "-k", "test_rise_presents_the_notebook",
               "-p", "no:cacheprovider"]
    with open(output, "wb") as out:
        run = subprocess.Popen(command, cwd=browser_harness.CLONE, env=env, stdin=subprocess.DEVNULL, stdout=out,
                               stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + UP_TIMEOUT
        while not any(kernels_running(pathlib.Path(r)) for r in glob.glob(f"{temp}/diffswerve-lab-*/runtime")):
            assert run.poll() is None, "pytest ended before a notebook was open:\n" + output.read_text()[-3000:]
            assert time.monotonic() < deadline, f"no notebook open within {UP_TIMEOUT:g} s"
            time.sleep(0.2)  # polling interval, not a wait for a state
        os.killpg(run.pid, signal.SIGINT)  # Ctrl-C in a terminal: to the foreground process group
        run.wait(timeout=END_TIMEOUT)
    finally:
        if run.poll() is None:
            os.killpg(run.pid, signal.SIGKILL)
            run.wait()
    shown = output.read_text(errors="replace")
    lines = [line for line in shown.splitlines() if line.strip()]
    left = processes_using(temp)
    for pid in left:  # what the run left (its own processes): stopped before the test fails
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    assert "KeyboardInterrupt" in shown, shown[-3000:]
    assert SUMMARY.match(lines[-1]), f"pytest's summary is not the last line:\n{shown[-3000:]}"
    assert not re.search(r"Traceback|ERROR at teardown|Error:", shown), f"a traceback:\n{shown[-3000:]}"
    assert left == {}, f"still running after the interrupted run: {list(left.values())}"
    assert glob.glob(f"{temp}/diffswerve-lab-*") == [], "the served copy was left behind"
