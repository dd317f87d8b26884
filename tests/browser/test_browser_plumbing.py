"""The browser plumbing itself: finding Chromium, and a JupyterLab that serves a copy and stops.
These need no browser."""

import os
import stat

import pytest

import browser_harness
from browser_harness import NOTEBOOKS
from diffswerve_lite.classroom import notebook_paths


def test_the_environment_variable_wins(tmp_path, monkeypatch):
    fake = tmp_path / "my-chromium"
    fake.write_text("#!/bin/sh\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv(browser_harness.ENV_VAR, str(fake))
    assert browser_harness.find_chromium() == str(fake)


def test_a_missing_browser_is_not_found_and_the_reason_says_how_to_get_one(tmp_path, monkeypatch):
    monkeypatch.setenv(browser_harness.ENV_VAR, str(tmp_path / "nothing-here"))
    monkeypatch.setenv("PATH", str(tmp_path))
    assert browser_harness.find_chromium() is None
    assert "apt-get install chromium" in browser_harness.HOW_TO_GET_ONE
    assert browser_harness.ENV_VAR in browser_harness.HOW_TO_GET_ONE


def test_jupyter_lab_serves_a_copy_and_stops():
    pytest.importorskip("jupyterlab", reason="pip install jupyterlab to test the JupyterLab fixture")
    with browser_harness.jupyter_lab(browser_harness.NOTEBOOKS) as lab:
        served = lab.api("contents/notebooks")
        assert sorted(item["name"] for item in served["content"] if item["type"] == "notebook") \
            == [p.name for p in notebook_paths(NOTEBOOKS)]
        assert "rise.css" in {item["name"] for item in served["content"]}  # RISE's style for the slides
        assert not lab.root.is_relative_to(NOTEBOOKS.parent)
        assert lab.api("status")["started"]
        root, process = lab.root, lab.process
    assert process.poll() is not None, "the server is still running"
    assert not root.exists(), "the temporary copy was left behind"
    assert os.path.isdir(NOTEBOOKS)
