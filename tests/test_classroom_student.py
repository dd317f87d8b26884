"""A student's copies, used as the README says: the folder the student command writes starts a
JupyterLab server that saves a notebook without the widget views it could not show again, as the
teacher's clone does with jupyter-config/ (a saved view without its state reopens as "Error displaying
widget: model not found")."""

import json
import os
import pathlib
import secrets
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

import nbformat
import pytest

from diffswerve_lite import saving

CLONE = pathlib.Path(__file__).resolve().parents[1]
START_TIMEOUT = 120.0  # s, until the server answers its API (a loaded 2-core machine)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def a_run_notebook_with_a_slider() -> dict:
    """What JupyterLab sends when a student saves a notebook after running its slider cell."""
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("ds.interactive.lqr_explorer().widget()")
    cell.outputs = [nbformat.v4.new_output("display_data", data={
        "text/plain": "VBox(children=(FloatLogSlider(value=1.0),))",
        saving.WIDGET_VIEW: {"model_id": "0123456789abcdef", "version_major": 2, "version_minor": 0}})]
    nb.cells = [nbformat.v4.new_code_cell("print(1)"), cell]
    return json.loads(nbformat.writes(nb))


@pytest.mark.classroom
def test_student_copies_start_a_server_that_saves_without_widget_views(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(CLONE)}
    made = subprocess.run([sys.executable, "-m", "diffswerve_lite.classroom", "student", str(tmp_path / "class")],
                          cwd=CLONE, env=env, capture_output=True, text=True, timeout=300)
    assert made.returncode == 0, made.stderr
    outdir = tmp_path / "class"
    readme = (outdir / "README.md").read_text()
    assert "jupyter lab --config jupyter_server_config.py" in readme  # the command tested below
    port, token = free_port(), secrets.token_hex(16)
    # As the student starts it (the README's command, with the server-only options a test needs), in an
    # environment without the clone's jupyter-config/ (JUPYTER_NO_CONFIG: no configuration but --config's;
    # this one may have it installed) and without the clone on the path.
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    env["JUPYTER_NO_CONFIG"] = "1"
    server = subprocess.Popen([sys.executable, "-m", "jupyter", "server", "--config", "jupyter_server_config.py",
                               "--no-browser", "--ServerApp.ip=127.0.0.1", f"--ServerApp.port={port}",
                               f"--ServerApp.token={token}", "--allow-root"],
                              cwd=outdir, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    base = f"http://127.0.0.1:{port}/api/contents/saved.ipynb"
    headers = {"Authorization": f"token {token}", "Content-Type": "application/json"}
    body = json.dumps({"type": "notebook", "format": "json", "content": a_run_notebook_with_a_slider()}).encode()
    try:
        deadline = time.monotonic() + START_TIMEOUT
        while True:  # until the server answers (a state, polled), or it ended
            assert server.poll() is None, f"the server ended: {server.stderr.read()[-2000:]}"
            try:
                urllib.request.urlopen(urllib.request.Request(base, body, headers, method="PUT"), timeout=10)
                break
            except (urllib.error.URLError, ConnectionError):
                assert time.monotonic() < deadline, "the server did not answer"
                time.sleep(0.5)
        saved = nbformat.read(outdir / "saved.ipynb", as_version=4)
    finally:
        server.terminate()
        server.communicate(timeout=60)
    views = [o for c in saved.cells for o in c.get("outputs", []) if saving.WIDGET_VIEW in o.get("data", {})]
    assert views == [], "the student's saved notebook keeps a widget view: reopened, it shows 'model not found'"
    assert saved.cells[0].source == "print(1)" and len(saved.cells) == 2
