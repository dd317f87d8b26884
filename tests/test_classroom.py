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


SLIDER_NOTEBOOKS = ("04_feedforward_and_lqr", "05_kalman", "06_closed_loop")
ASSETS = ("_static/reveal.js/dist/reveal.js", "_static/reveal.js/dist/reveal.css",
          "_static/reveal.js/dist/theme/white.css", "_static/reveal.js/LICENSE",
          "_static/reveal.js/dist/theme/fonts/source-sans-pro/LICENSE",
          "_static/mathjax/MathJax.js", "_static/mathjax/LICENSE", "_static/README.md", "index.html")


def loaded_urls(page):
    """The URLs a page loads by itself: script src, stylesheet href, CSS @import and url()."""
    return (re.findall(r'<script[^>]*\bsrc="([^"]*)"', page) + re.findall(r'<link[^>]*\bhref="([^"]*)"', page)
            + re.findall(r"@import\s+url\(([^)]*)\)", page) + re.findall(r"\burl\((?!data:)['\"]?([^)'\"]+)", page))


def assert_self_contained(folder, page):
    """Every script, stylesheet and font the page loads is a file under ``folder`` (the browser test
    opens them offline; this runs where no browser is installed)."""
    for url in loaded_urls(page):
        assert "://" not in url and not url.startswith("//"), url
        assert (folder / url.split("?")[0]).is_file(), url


def test_slides(tmp_path):
    written = classroom.export(NOTEBOOKS, tmp_path, "slides")
    assert [p.name for p in written] == [f"{p.stem}.slides.html" for p in NOTEBOOKS]
    assert all((tmp_path / name).is_file() for name in ASSETS)
    solutions = dict()
    for path, source in solution_sources():
        solutions.setdefault(path.stem, []).append(source.splitlines()[-1])
    for deck in written:
        page = deck.read_text()
        assert "_static/reveal.js/dist/reveal.js" in page and "Reveal.initialize" in page
        assert_self_contained(tmp_path, page)
        visible = text_of(page)
        assert "%matplotlib inline" not in visible  # the setup cell is skipped
        for line in solutions.get(deck.name.split(".")[0], []):
            assert line not in visible, (deck.name, line)
        # A slider has no stored output: on a slide its code is replaced by a pointer to the notebook.
        stem = deck.name.split(".")[0]
        assert (".widget()" in visible) is False, deck.name
        assert ("The sliders run in the live notebook" in visible) == (stem in SLIDER_NOTEBOOKS), deck.name
        assert "figure above" not in visible, deck.name


def test_html_has_the_outputs(tmp_path):
    written = classroom.export(NOTEBOOKS, tmp_path, "html")
    assert [p.name for p in written] == [f"{p.stem}.html" for p in NOTEBOOKS]
    assert all((tmp_path / name).is_file() for name in ASSETS if "reveal" not in name)
    validation = text_of((tmp_path / "02_validation.html").read_text())
    assert "rank(R) = 3 of n = 3" in validation
    assert "data:image/png;base64" in (tmp_path / "03_step_and_forced_response.html").read_text()
    for page in written:
        assert_self_contained(tmp_path, page.read_text())
    kalman = text_of((tmp_path / "05_kalman.html").read_text())
    assert "kalman_explorer().widget()" in kalman and "The sliders run in the live notebook" in kalman


def test_links_between_notebooks_point_to_the_pages():
    from diffswerve_lite import exports
    source = "the [pseudoinverse](00_start_here.ipynb#Pseudoinverse), [06](06_closed_loop.ipynb), [web](https://x.org/a.ipynb)"
    assert exports.linked_to_pages(source) == ("the [pseudoinverse](00_start_here.html#Pseudoinverse), "
                                               "[06](06_closed_loop.html), [web](https://x.org/a.ipynb)")


def test_index_lists_every_notebook_in_paper_order(tmp_path):
    classroom.export(NOTEBOOKS, tmp_path, "slides")
    classroom.export(NOTEBOOKS, tmp_path, "html")
    index = (tmp_path / "index.html").read_text()
    assert_self_contained(tmp_path, index)
    hrefs = re.findall(r'<a href="([^"]+)"', index)
    assert hrefs == [name for p in NOTEBOOKS for name in (f"{p.stem}.html", f"{p.stem}.slides.html")]
    assert "We build the continuous-time model of one differential swerve module" in text_of(index)


def test_vendored_versions_are_the_recorded_ones():
    """vendor/README.md is the one record of the versions: it must name the files' own."""
    from diffswerve_lite import exports
    record = (exports.VENDOR / "README.md").read_text()
    reveal = (exports.VENDOR / "reveal.js/dist/reveal.js").read_text()[:200]
    assert re.search(r"reveal\.js (\d+\.\d+\.\d+)", reveal).group(1) in record  # the file's own header
    mathjax = (exports.mathjax_folder() / "MathJax.js").read_text()
    assert re.search(r'MathJax\.version="([\d.]+)"', mathjax).group(1) in record
    from importlib.metadata import version
    assert f"jupyter-server-mathjax` {version('jupyter-server-mathjax')}" in record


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
