"""The classroom build commands: slides, student copies, HTML, refresh and the CLI."""

import errno
import html
import json
import os
import re
import subprocess
import sys

import matplotlib
import pytest

matplotlib.use("Agg")

from diffswerve_lite import classroom  # noqa: E402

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
    # The figure before a slider is on the slide before: its text must not say "above".
    for path in NOTEBOOKS:
        for cell in json.loads(path.read_text())["cells"]:
            source = "".join(cell["source"])
            if source.startswith("### Tune it yourself"):
                assert "figure above" not in source, path.name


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


def checker_verdicts():
    """(notebook, verdict) for every checker output stored in the notebooks ("Correct: ...")."""
    import nbformat

    from diffswerve_lite import exports
    for path in NOTEBOOKS:
        for cell in nbformat.read(path, as_version=4).cells:
            if exports.is_checker(cell):
                for output in cell.outputs:
                    text = output.get("data", {}).get("text/plain", "") or output.get("text", "")
                    if text.strip():
                        yield path, text.strip().strip("'\"").splitlines()[0]


def prompt_numbers(page_text):
    return [int(n) for n in re.findall(r"In\s*\[(\d+)\]:", page_text)]


def local_links(page):
    return {href.split("#")[0] for href in re.findall(r'<a[^>]*\bhref="([^"]+)"', page)
            if not href.startswith(("#", "http:", "https:", "mailto:"))}


@pytest.mark.parametrize("kind", ["slides", "html"])
def test_the_class_export_shows_no_solution_and_no_verdict(tmp_path, kind):
    verdicts = list(checker_verdicts())
    assert len(verdicts) >= 15 and all(v.startswith("Correct") for _, v in verdicts)
    solutions = list(solution_sources())
    written = classroom.export(NOTEBOOKS, tmp_path, kind)
    for target in written:
        stem = target.name.split(".")[0]
        page = target.read_text()
        visible = text_of(page)
        assert "check_" in visible and "= None" in visible, target.name  # the question and the empty answer
        for path, verdict in verdicts:
            if path.stem == stem:
                assert verdict not in visible, (target.name, verdict)
        for path, source in solutions:
            if path.stem == stem:
                assert source.splitlines()[-1] not in visible, (target.name, source)
        assert "Instructor's key" not in visible, target.name
        numbers = prompt_numbers(visible)
        assert numbers == list(range(1, len(numbers) + 1)), (target.name, numbers)  # no gap, no giveaway
        # Exported alone, a deck links only to files that are there (the glossary page is written with it).
        assert [href for href in local_links(page) if not (tmp_path / href).is_file()] == [], target.name
    if kind == "slides":
        assert (tmp_path / "00_start_here.html").is_file()
        glossary = text_of((tmp_path / "00_start_here.html").read_text())
        assert all(v not in glossary for p, v in verdicts if p.stem == "00_start_here")


def test_the_instructors_key_shows_the_solutions_and_verdicts_marked(tmp_path):
    from diffswerve_lite import exports
    verdicts = list(checker_verdicts())
    solutions = list(solution_sources())
    assert classroom.main(["html", str(tmp_path), "--with-solutions"]) == 0
    for path in NOTEBOOKS:
        page = (tmp_path / f"{path.stem}.html").read_text()
        visible = text_of(page)
        assert "Instructor's key." in visible and "<title>" + path.stem + " (instructor" in page.replace("&#39;", "'")
        ours = [source for p, source in solutions if p == path]
        assert visible.count("Solution (instructor's key):") == len(ours)
        assert all(source.splitlines()[-1] in visible for source in ours)
        assert all(v in visible for p, v in verdicts if p == path)
        numbers = prompt_numbers(visible)
        assert numbers == list(range(1, len(numbers) + 1))
    assert "--with-solutions" in exports.KEY_BANNER


def test_links_between_notebooks_point_to_the_pages():
    from diffswerve_lite import exports
    source = "the [pseudoinverse](00_start_here.ipynb#Pseudoinverse), [06](06_closed_loop.ipynb), [web](https://x.org/a.ipynb)"
    assert exports.linked_to_pages(source) == ("the [pseudoinverse](00_start_here.html#Pseudoinverse), "
                                               "[06](06_closed_loop.html), [web](https://x.org/a.ipynb)")
    # On a slide: a glossary entry on its page (written with the decks), a whole notebook as its deck.
    assert exports.linked_to_pages(source, "slides") == (
        "the [pseudoinverse](00_start_here.html#Pseudoinverse), [06](06_closed_loop.slides.html), "
        "[web](https://x.org/a.ipynb)")


def test_index_lists_every_notebook_in_paper_order(tmp_path):
    classroom.export(NOTEBOOKS, tmp_path, "slides")
    classroom.export(NOTEBOOKS, tmp_path, "html")
    index = (tmp_path / "index.html").read_text()
    assert_self_contained(tmp_path, index)
    hrefs = [href for line in re.findall(r'<p class="links">(.*?)</p>', index)
             for href in re.findall(r'<a href="([^"]+)"', line)]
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


def test_student_outdir_alone_is_enough(tmp_path, monkeypatch):
    """The student command writes the package and its requirements beside the copies: a student who
    gets only OUTDIR installs requirements.txt, and the notebooks import the package from OUTDIR."""
    import nbformat
    classroom.export(NOTEBOOKS[:1], tmp_path, "student")
    requirements = [line for line in (tmp_path / "requirements.txt").read_text().splitlines()
                    if line and not line.startswith("#")]
    names = {re.match(r"[A-Za-z0-9._-]+", line).group(0).lower() for line in requirements}
    assert {"numpy", "scipy", "control", "matplotlib", "jupyterlab", "ipykernel", "ipywidgets"} <= names
    assert not names & {"pytest", "nbval", "playwright", "hypothesis", "ruff", "robotpy-wpimath", "jupyterlab-rise",
                        "nbconvert", "diffswerve-lite"}, names
    assert "pip install -r requirements.txt" in (tmp_path / "README.md").read_text()
    assert (tmp_path / "diffswerve_lite" / "exercises.py").is_file()
    assert (tmp_path / "diffswerve_lite" / "templates").is_dir()  # robot.py's templates
    assert not (tmp_path / "diffswerve_lite" / "vendor").exists()
    probe = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import diffswerve_lite, pathlib; print(pathlib.Path(diffswerve_lite.__file__).resolve().parent.parent)")])
    monkeypatch.delenv("PYTHONPATH", raising=False)  # as on a student's machine: the kernel's folder comes
    ran = classroom.execute(probe, tmp_path)          # before site-packages, so OUTDIR's copy is imported
    assert ran.cells[0].outputs[0]["text"].strip() == str(tmp_path.resolve())


def test_student_outdir_never_replaces_the_clone_or_foreign_files(tmp_path):
    from diffswerve_lite.classroom import REPO
    with pytest.raises(classroom.ClassroomError, match="would be replaced"):
        classroom.export(NOTEBOOKS[:1], REPO, "student")  # the clone itself: its package and README stay
    (tmp_path / "README.md").write_text("my own notes\n")
    with pytest.raises(classroom.ClassroomError, match="is not a student copy's"):
        classroom.export(NOTEBOOKS[:1], tmp_path, "student")
    assert (tmp_path / "README.md").read_text() == "my own notes\n" and not list(tmp_path.glob("*.ipynb"))
    (tmp_path / "README.md").unlink()
    classroom.export(NOTEBOOKS[:1], tmp_path, "student")
    classroom.export(NOTEBOOKS[:1], tmp_path, "student")  # again, over its own outfit


def test_refresh_strips_widget_views():
    for path in NOTEBOOKS:
        for cell in json.loads(path.read_text())["cells"]:
            for output in cell.get("outputs", []):
                assert classroom.WIDGET_VIEW not in output.get("data", {}), path.name


# --- The command line: where it finds the notebooks, user mistakes, refresh --------------------------

def write_notebook(path, *sources):
    import nbformat
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    nb.metadata.kernelspec = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


def run_cli(*args, cwd):
    """The CLI as a user runs it, in a fresh process (so stderr includes the kernel's)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(classroom.REPO), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "diffswerve_lite.classroom", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_default_folder_is_dot_notebooks_then_the_clones(tmp_path, monkeypatch):
    assert classroom.default_folder(tmp_path) == classroom.NOTEBOOKS
    (tmp_path / "notebooks").mkdir()
    assert classroom.default_folder(tmp_path) == tmp_path / "notebooks"
    monkeypatch.setattr(classroom, "NOTEBOOKS", tmp_path / "not_a_clone" / "notebooks")
    with pytest.raises(classroom.ClassroomError, match="looked in .*elsewhere.*not_a_clone"):
        classroom.default_folder(tmp_path / "elsewhere")


def test_cli_uses_dot_notebooks_and_the_notebooks_option(tmp_path):
    (tmp_path / "notebooks").mkdir()
    write_notebook(tmp_path / "notebooks" / "01_mine.ipynb", "1 + 1")
    done = run_cli("student", "out", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert [p.name for p in (tmp_path / "out").glob("*.ipynb")] == ["01_mine.ipynb"]
    (tmp_path / "other").mkdir()
    write_notebook(tmp_path / "other" / "02_theirs.ipynb", "2 + 2")
    done = run_cli("student", "out2", "--notebooks", "other", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert [p.name for p in (tmp_path / "out2").glob("*.ipynb")] == ["02_theirs.ipynb"]


@pytest.mark.parametrize("args, setup, message", [
    (["html", "taken"], lambda d: (d / "taken").write_text("a file"), "taken: exists and is not a folder"),
    (["refresh", "missing.ipynb"], lambda d: None, "missing.ipynb: no such notebook"),
    (["refresh", "notes.txt"], lambda d: (d / "notes.txt").write_text("{}"), "notes.txt: not a notebook"),
    (["refresh", "junk.ipynb"], lambda d: (d / "junk.ipynb").write_text("not json"),
     "junk.ipynb: not a valid notebook"),
    (["refresh", "empty.ipynb"], lambda d: (d / "empty.ipynb").write_text("{}"), "empty.ipynb: not a valid notebook"),
    (["refresh", "fails.ipynb"], lambda d: write_notebook(d / "fails.ipynb", "x = 1", "1 / 0"),
     "fails.ipynb: cell 2 failed: ZeroDivisionError: division by zero"),
    (["slides", "out", "--notebooks", "nothing_here"], lambda d: (d / "nothing_here").mkdir(),
     "no notebook (*.ipynb) found in "),
    (["slides", "out", "--notebooks", "absent"], lambda d: None, "--notebooks absent: not a folder"),
    (["slides"], lambda d: None, "the following arguments are required: outdir"),
    (["publish", "out"], lambda d: None, "invalid choice: 'publish'"),
], ids=["outdir_is_a_file", "missing_notebook", "not_ipynb", "not_json", "not_a_notebook", "failing_cell",
        "empty_folder", "no_folder", "no_outdir", "unknown_command"])
def test_every_user_mistake_is_one_line_on_stderr(tmp_path, monkeypatch, capfd, args, setup, message):
    """In this process for speed; capfd also catches what the kernel writes to the shared stderr."""
    setup(tmp_path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    monkeypatch.chdir(tmp_path)
    try:
        code = classroom.main(args)
    except SystemExit as stop:  # argparse's own errors
        code = stop.code
    stderr = capfd.readouterr().err
    assert code != 0
    assert stderr.count("\n") == 1 and "Traceback" not in stderr, stderr
    assert message in stderr, stderr
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == before  # nothing changed


def test_refresh_coalesces_streams_and_is_byte_stable(tmp_path):
    # Each flush is a separate stream message from the kernel: without coalescing, 8 outputs in cell 1.
    path = write_notebook(tmp_path / "prints.ipynb",
                          "import sys\nfor i in range(4):\n"
                          "    print(i, flush=True)\n    print('e', i, file=sys.stderr, flush=True)",
                          "print('a', flush=True)\nprint('b', flush=True)\n6 * 7")
    classroom.refresh([path])
    first = path.read_bytes()
    classroom.refresh([path])
    assert path.read_bytes() == first
    outputs = json.loads(first)["cells"][0]["outputs"]
    assert [(o["name"], "".join(o["text"])) for o in outputs] == [("stdout", "0\n1\n2\n3\n"),
                                                                  ("stderr", "e 0\ne 1\ne 2\ne 3\n")]
    second = json.loads(first)["cells"][1]["outputs"]
    assert [o["output_type"] for o in second] == ["stream", "execute_result"]


def test_refresh_leaves_the_old_file_intact_when_the_write_fails(tmp_path, monkeypatch):
    path = write_notebook(tmp_path / "stored.ipynb", "print('stored')")
    path.chmod(0o644)
    old = path.read_bytes()

    def disk_full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(classroom, "execute", lambda nb, cwd, path=None: nb)  # no kernel needed here
    monkeypatch.setattr(classroom.os, "fsync", disk_full)  # after part of the file was written
    with pytest.raises(classroom.ClassroomError, match=r"\(No space left on device\); the old file is intact"):
        classroom.refresh([path])
    assert path.read_bytes() == old
    assert [p.name for p in tmp_path.iterdir()] == ["stored.ipynb"]  # no temporary file left behind
    monkeypatch.undo()
    monkeypatch.setattr(classroom, "execute", lambda nb, cwd, path=None: nb)
    classroom.refresh([path])
    assert path.stat().st_mode & 0o777 == 0o644  # the replaced file keeps its permissions


def test_refresh_leaves_the_old_file_intact_when_a_cell_fails(tmp_path):
    path = write_notebook(tmp_path / "stored.ipynb", "print('fine')", "raise RuntimeError('broken')")
    old = path.read_bytes()
    with pytest.raises(classroom.ClassroomError, match="cell 2 failed: RuntimeError: broken"):
        classroom.refresh([path])
    assert path.read_bytes() == old
