"""The classroom build commands: slides, student copies, HTML, and the interactive cells."""

import html
import json
import re

import matplotlib
import pytest

matplotlib.use("Agg")

from diffswerve_lite import classroom, interactive  # noqa: E402

NOTEBOOKS = classroom.notebook_paths()


def text_of(html_page):
    """What a reader sees: tags stripped, entities decoded."""
    return html.unescape(re.sub(r"<[^>]+>", "", html_page))


def solution_sources():
    for path in NOTEBOOKS:
        for cell in json.loads(path.read_text())["cells"]:
            if "solution" in cell["metadata"].get("tags", []):
                yield path, "".join(cell["source"]).strip()


def test_every_notebook_has_slideshow_metadata_with_setup_and_solutions_skipped():
    for path in NOTEBOOKS:
        cells = json.loads(path.read_text())["cells"]
        assert all("slide_type" in c["metadata"].get("slideshow", {}) for c in cells), path.name
        assert cells[0]["metadata"]["slideshow"]["slide_type"] == "slide"
        for cell in cells:
            tags = cell["metadata"].get("tags", [])
            if "solution" in tags or "setup" in tags:
                assert cell["metadata"]["slideshow"]["slide_type"] == "skip", (path.name, cell["source"][:40])


def test_slides(tmp_path):
    written = classroom.export(NOTEBOOKS, tmp_path, "slides")
    assert [p.name for p in written] == [f"{p.stem}.slides.html" for p in NOTEBOOKS]
    solutions = dict()
    for path, source in solution_sources():
        solutions.setdefault(path.stem, []).append(source.splitlines()[-1])
    for deck in written:
        page = deck.read_text()
        assert "reveal.js" in page and "Reveal.initialize" in page
        visible = text_of(page)
        assert "%matplotlib inline" not in visible  # the setup cell is skipped
        for line in solutions.get(deck.name.split(".")[0], []):
            assert line not in visible, (deck.name, line)


def test_html_has_the_outputs(tmp_path):
    written = classroom.export(NOTEBOOKS, tmp_path, "html")
    assert [p.name for p in written] == [f"{p.stem}.html" for p in NOTEBOOKS]
    validation = text_of((tmp_path / "02_validation.html").read_text())
    assert "rank(R) = 3 of n = 3" in validation
    assert "data:image/png;base64" in (tmp_path / "03_step_and_forced_response.html").read_text()


def test_student_copies_have_no_solutions_and_run(tmp_path):
    import nbformat
    written = classroom.export(NOTEBOOKS, tmp_path, "student")
    assert [p.name for p in written] == [p.name for p in NOTEBOOKS]
    for copy in written:
        nb = nbformat.read(copy, as_version=4)
        assert not any("solution" in c.metadata.get("tags", []) for c in nb.cells)
        assert all(not c.outputs for c in nb.cells if c.cell_type == "code")
        classroom.execute(nb, tmp_path)  # raises on any error
        checks = [c for c in nb.cells if c.cell_type == "code" and "check_" in c.source]
        assert checks, copy.name
        for cell in checks:
            shown = "".join(o.get("data", {}).get("text/plain", "") for o in cell.outputs)
            assert shown.startswith("Not answered yet"), (copy.name, shown)


@pytest.mark.parametrize("make, values", [
    (interactive.lqr_explorer, dict(velocity_tolerance=1.0, theta_tolerance=0.005, dt=0.01)),
    (interactive.kalman_explorer, dict(state_std=0.5, meas_std=0.05, seed=3)),
    (interactive.loop_explorer, dict(meas_std=0.05, max_voltage=8.0, seed=2)),
])
def test_explorers_redraw_on_release(make, values):
    explorer = make()
    box = explorer.widget()
    sliders = box.children[0].children
    assert all(s.continuous_update is False for s in sliders)
    before_png, before_text = explorer.png, explorer.text
    for slider in sliders:
        slider.value = values[slider.description]
    assert explorer.png != before_png and explorer.text != before_text
    assert box.children[1].value == explorer.png
    assert explorer.png.startswith(b"\x89PNG")


def test_lqr_explorer_numbers_follow_the_sliders():
    explorer = interactive.lqr_explorer()
    assert "3.9598" in explorer.text  # the paper's slowest time constant
    explorer.update(velocity_tolerance=1.0, theta_tolerance=0.01, dt=0.02)
    assert "0.3959" in explorer.text


def test_refresh_strips_widget_views():
    for path in NOTEBOOKS:
        for cell in json.loads(path.read_text())["cells"]:
            for output in cell.get("outputs", []):
                assert classroom.WIDGET_VIEW not in output.get("data", {}), path.name
