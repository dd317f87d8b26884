"""The classroom build commands: slides, student copies, HTML, refresh and the CLI.

The stored notebooks are exported once per session (slides and pages into one folder, the student
copies into another, those executed once), and every check on them reads that one export.
"""

import contextlib
import errno
import html
import json
import os
import pathlib
import re
import subprocess
import sys
import urllib.parse

import matplotlib
import pytest

matplotlib.use("Agg")

from diffswerve_lite import classroom  # noqa: E402
from diffswerve_lite.classroom import cli, exports, files, manifest  # noqa: E402

CLONE = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOKS = classroom.notebook_paths(CLONE / "notebooks")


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


@pytest.fixture(scope="session")
def exported(tmp_path_factory):
    """Slides and pages of the stored notebooks, exported once into one folder (as for offline use)."""
    folder = tmp_path_factory.mktemp("exported")
    written = {kind: classroom.export(NOTEBOOKS, folder, kind) for kind in ("slides", "html")}
    return folder, written


@pytest.fixture(scope="session")
def student_copies(tmp_path_factory):
    """The student copies, written once, and each executed once: {path: (as written, as executed)}."""
    import nbformat
    folder = tmp_path_factory.mktemp("student")
    copies = {}
    for path in classroom.export(NOTEBOOKS, folder, "student"):
        written = nbformat.read(path, as_version=4)
        copies[path] = (written, classroom.execute(nbformat.read(path, as_version=4), folder))  # raises on error
    return copies


def test_slides(exported):
    tmp_path, written = exported
    written = written["slides"]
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


def test_html_has_the_outputs(exported):
    tmp_path, written = exported
    written = written["html"]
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
    verdicts = list(checker_verdicts())
    solutions = list(solution_sources())
    assert classroom.main(["html", str(tmp_path), "--with-solutions", "--notebooks", str(CLONE / "notebooks")]) == 0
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
    source = "the [pseudoinverse](00_start_here.ipynb#Pseudoinverse), [06](06_closed_loop.ipynb), [web](https://x.org/a.ipynb)"
    assert exports.linked_to_pages(source) == ("the [pseudoinverse](00_start_here.html#Pseudoinverse), "
                                               "[06](06_closed_loop.html), [web](https://x.org/a.ipynb)")
    # On a slide: a glossary entry on its page (written with the decks), a whole notebook as its deck.
    assert exports.linked_to_pages(source, "slides") == (
        "the [pseudoinverse](00_start_here.html#Pseudoinverse), [06](06_closed_loop.slides.html), "
        "[web](https://x.org/a.ipynb)")


def test_index_lists_every_notebook_in_paper_order(exported):
    tmp_path, _ = exported
    index = (tmp_path / "index.html").read_text()
    assert_self_contained(tmp_path, index)
    hrefs = [href for line in re.findall(r'<p class="links">(.*?)</p>', index)
             for href in re.findall(r'<a href="([^"]+)"', line)]
    assert hrefs == [name for p in NOTEBOOKS for name in (f"{p.stem}.html", f"{p.stem}.slides.html")]
    assert "We build the continuous-time state-space model of one differential swerve module" in text_of(index)


def test_vendored_versions_are_the_recorded_ones():
    """vendor/README.md is the one record of the versions: it must name the files' own."""
    record = (exports.VENDOR / "README.md").read_text()
    reveal = (exports.VENDOR / "reveal.js/dist/reveal.js").read_text()[:200]
    assert re.search(r"reveal\.js (\d+\.\d+\.\d+)", reveal).group(1) in record  # the file's own header
    mathjax = (exports.mathjax_folder() / "MathJax.js").read_text()
    assert re.search(r'MathJax\.version="([\d.]+)"', mathjax).group(1) in record
    from importlib.metadata import version
    assert f"jupyter-server-mathjax` {version('jupyter-server-mathjax')}" in record


def test_student_copies_are_every_notebook_without_solutions_or_outputs(student_copies):
    assert [p.name for p in student_copies] == [p.name for p in NOTEBOOKS]
    for copy, (nb, _) in student_copies.items():
        assert not any("solution" in c.metadata.get("tags", []) for c in nb.cells), copy.name
        assert all(not c.outputs and c.execution_count is None for c in nb.cells if c.cell_type == "code")


def test_student_copies_run_and_every_checker_says_not_answered_yet(student_copies):
    for copy, (_, ran) in student_copies.items():  # the fixture's run raised on any error
        checks = [c for c in ran.cells if c.cell_type == "code" and "check_" in c.source]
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
    assert (tmp_path / "diffswerve_lite" / "exercises" / "__init__.py").is_file()
    assert (tmp_path / "diffswerve_lite" / "templates").is_dir()  # robot.py's templates
    assert (tmp_path / "diffswerve_lite" / "classroom" / "cli.py").is_file()
    assert not (tmp_path / "diffswerve_lite" / "classroom" / "vendor").exists()
    probe = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import diffswerve_lite, pathlib; print(pathlib.Path(diffswerve_lite.__file__).resolve().parent.parent)")])
    monkeypatch.delenv("PYTHONPATH", raising=False)  # as on a student's machine: the kernel's folder comes
    ran = classroom.execute(probe, tmp_path)          # before site-packages, so OUTDIR's copy is imported
    assert ran.cells[0].outputs[0]["text"].strip() == str(tmp_path.resolve())


def test_student_outdir_never_replaces_the_clone_or_foreign_files(tmp_path):
    with pytest.raises(classroom.ClassroomError, match="contains the notebooks folder"):
        classroom.export(NOTEBOOKS[:1], CLONE, "student")  # the clone itself: its package and README stay
    (tmp_path / "diffswerve_lite").mkdir()
    (tmp_path / "diffswerve_lite" / "mine.py").write_text("x = 1\n")  # someone's own package, not a copy
    with pytest.raises(classroom.ClassroomError, match="would be replaced"):
        classroom.export(NOTEBOOKS[:1], tmp_path, "student")
    assert [p.name for p in (tmp_path / "diffswerve_lite").iterdir()] == ["mine.py"]
    (tmp_path / "diffswerve_lite" / "mine.py").unlink()
    (tmp_path / "diffswerve_lite").rmdir()
    (tmp_path / "README.md").write_text("my own notes\n")
    with pytest.raises(classroom.ClassroomError, match="not written by an export into this OUTDIR"):
        classroom.export(NOTEBOOKS[:1], tmp_path, "student")
    assert (tmp_path / "README.md").read_text() == "my own notes\n" and not list(tmp_path.glob("*.ipynb"))
    (tmp_path / "README.md").unlink()
    classroom.export(NOTEBOOKS[:1], tmp_path, "student")
    classroom.export(NOTEBOOKS[:1], tmp_path, "student")  # again, over its own outfit
    assert (tmp_path / "diffswerve_lite" / "exercises" / "__init__.py").is_file()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == [manifest.MANIFEST]  # no temporary


def test_the_package_itself_is_never_replaced(tmp_path, monkeypatch):
    """An OUTDIR whose diffswerve_lite is the running package (the clone, with the notebooks taken
    from elsewhere) is refused before anything is written."""
    monkeypatch.setattr(files, "PACKAGE", tmp_path / "clone" / "diffswerve_lite")
    (tmp_path / "clone" / "diffswerve_lite").mkdir(parents=True)
    (tmp_path / "clone" / "diffswerve_lite" / "exercises.py").write_text("")
    with pytest.raises(classroom.ClassroomError, match="would be replaced"):
        classroom.export(NOTEBOOKS[:1], tmp_path / "clone", "student")
    assert [p.name for p in (tmp_path / "clone").iterdir()] == ["diffswerve_lite"]


def test_refresh_strips_widget_views_and_keeps_the_rest(tmp_path):
    path = write_notebook(tmp_path / "widget.ipynb", "import ipywidgets\nipywidgets.IntSlider(3)",
                          "print('kept')")
    ran = classroom.execute(classroom.read(path), tmp_path)  # what refresh starts from has the view
    assert any(classroom.WIDGET_VIEW in o.get("data", {}) for o in ran.cells[0].outputs)
    classroom.refresh([path])
    stored = json.loads(path.read_text())
    assert "widgets" not in stored["metadata"]
    assert stored["cells"][0]["outputs"] == [] and stored["cells"][0]["execution_count"] == 1
    assert [("".join(o["text"])) for o in stored["cells"][1]["outputs"]] == ["kept\n"]


# --- The command line: where it finds the notebooks, user mistakes, refresh --------------------------

def write_notebook(path, *sources):
    import nbformat
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    nb.metadata.kernelspec = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


def one_notebook_folder(folder, name="01_mine.ipynb"):
    """folder/notebooks with one small notebook in it; returns the notebooks folder."""
    (folder / "notebooks").mkdir()
    write_notebook(folder / "notebooks" / name, "x = 1", "print(x)")
    return folder / "notebooks"


def run_cli(*args, cwd):
    """The CLI as a user runs it, in a fresh process (so stderr includes the kernel's)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(CLONE), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "diffswerve_lite.classroom", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_default_folder_is_dot_notebooks_in_the_working_directory_only(tmp_path):
    with pytest.raises(classroom.ClassroomError, match=r"no notebooks folder here \(.*notebooks\); pass --notebooks"):
        classroom.default_folder(tmp_path)  # not the clone's, wherever the package sits
    (tmp_path / "notebooks").mkdir()
    assert classroom.default_folder(tmp_path) == tmp_path / "notebooks"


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
    (["html", "taken"], lambda d: one_notebook_folder(d).with_name("taken").write_text("a file"),
     "taken: exists and is not a folder"),
    (["html", "out"], lambda d: None, "no notebooks folder here"),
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
], ids=["outdir_is_a_file", "no_notebooks_folder", "missing_notebook", "not_ipynb", "not_json", "not_a_notebook",
        "failing_cell", "empty_folder", "no_folder", "no_outdir", "unknown_command"])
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

    monkeypatch.setattr(cli, "execute", lambda nb, cwd, path=None: nb)  # no kernel needed here
    monkeypatch.setattr(files.os, "fsync", disk_full)  # after part of the file was written
    with pytest.raises(classroom.ClassroomError, match=r"\(No space left on device\); the old file is intact"):
        classroom.refresh([path])
    assert path.read_bytes() == old
    assert [p.name for p in tmp_path.iterdir()] == ["stored.ipynb"]  # no temporary file left behind
    monkeypatch.undo()
    monkeypatch.setattr(cli, "execute", lambda nb, cwd, path=None: nb)
    classroom.refresh([path])
    assert path.stat().st_mode & 0o777 == 0o644  # the replaced file keeps its permissions


def test_refresh_leaves_the_old_file_intact_when_a_cell_fails(tmp_path):
    path = write_notebook(tmp_path / "stored.ipynb", "print('fine')", "raise RuntimeError('broken')")
    old = path.read_bytes()
    with pytest.raises(classroom.ClassroomError, match="cell 2 failed: RuntimeError: broken"):
        classroom.refresh([path])
    assert path.read_bytes() == old


# --- No file of the user's is lost (issue 19): through the CLI, as a user runs it -----------------------

def tree(folder):
    """Every file and folder under ``folder``: {relative path: bytes, or None for a folder}."""
    return {str(p.relative_to(folder)): (None if p.is_dir() else p.read_bytes()) for p in sorted(folder.rglob("*"))}


def assert_one_line_error(done, *fragments):
    assert done.returncode == 1, (done.returncode, done.stdout, done.stderr)
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.startswith("python -m diffswerve_lite.classroom: error: "), done.stderr
    for fragment in fragments:
        assert fragment in done.stderr, done.stderr


@pytest.mark.parametrize("kind", ["student", "html", "slides"])
@pytest.mark.parametrize("outdir, relation", [("notebooks", "is"), (".", "contains"), ("notebooks/out", "is inside"),
                                              ("notebooks/../notebooks", "is")])
def test_an_outdir_that_is_contains_or_is_inside_the_notebooks_folder_is_refused(tmp_path, kind, outdir, relation):
    notebooks = one_notebook_folder(tmp_path)
    before = tree(tmp_path)
    done = run_cli(kind, outdir, "--notebooks", "notebooks", cwd=tmp_path)
    assert_one_line_error(done, f"OUTDIR {outdir} {relation} the notebooks folder notebooks",
                          "so no notebook is overwritten")
    assert tree(tmp_path) == before  # the notebooks as they were, and no OUTDIR made
    assert notebooks.is_dir()


def test_a_refused_export_leaves_no_outdir_behind(tmp_path):
    notebooks = one_notebook_folder(tmp_path)
    (notebooks / "02_broken.ipynb").write_text("not json")
    for kind in ("student", "html", "slides"):
        done = run_cli(kind, "new/out", cwd=tmp_path)
        assert_one_line_error(done, "02_broken.ipynb: not a valid notebook")
        assert not (tmp_path / "new").exists(), kind


@pytest.mark.parametrize("kind, name", [("student", "01_mine.ipynb"), ("html", "01_mine.html"),
                                        ("slides", "01_mine.slides.html"), ("html", "index.html"),
                                        ("slides", "_static/README.md")])
def test_a_folder_in_a_files_place_is_refused_before_anything_is_written(tmp_path, kind, name):
    one_notebook_folder(tmp_path)
    (tmp_path / "out" / name).mkdir(parents=True)
    (tmp_path / "out" / name / "mine.txt").write_text("the user's")
    before = tree(tmp_path / "out")
    done = run_cli(kind, "out", cwd=tmp_path)
    assert_one_line_error(done, f"out/{name}: a folder is in the place of the file to write")
    assert tree(tmp_path / "out") == before


@pytest.mark.parametrize("name", ["_static", "_static/reveal.js"])
def test_a_file_in_an_asset_folders_place_is_refused_before_anything_is_written(tmp_path, name):
    one_notebook_folder(tmp_path)
    (tmp_path / "out" / name).parent.mkdir(parents=True, exist_ok=True)
    (tmp_path / "out" / name).write_text("the user's")
    before = tree(tmp_path / "out")
    done = run_cli("slides", "out", cwd=tmp_path)
    assert_one_line_error(done, f"out/{name}: a file is in the place of the folder to write")
    assert tree(tmp_path / "out") == before


@contextlib.contextmanager
def mounted_tmpfs(folder, options):
    """A tmpfs mounted on ``folder`` (root only: as root, chmod does not stop a write, a mount does)."""
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root (and a non-root user's chmod is tested by the OS already)")
    folder.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(folder)], capture_output=True,
                          text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip() or done.returncode}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=True)


@pytest.mark.parametrize("kind", ["student", "html"])
@pytest.mark.parametrize("outdir", ["readonly", "readonly/new"])
def test_a_read_only_folder_is_one_line(tmp_path, kind, outdir):
    one_notebook_folder(tmp_path)
    with mounted_tmpfs(tmp_path / "readonly", "ro,size=64k"):
        done = run_cli(kind, outdir, cwd=tmp_path)
        assert_one_line_error(done, "Read-only file system")
        assert tree(tmp_path / "readonly") == {}


def fill(folder):
    """Fill the file system of ``folder`` with one file; returns it."""
    filler = folder / "filler"
    with contextlib.suppress(OSError), open(filler, "wb") as handle:
        while True:
            handle.write(b"x" * 4096)
            handle.flush()
    return filler


@pytest.mark.parametrize("kind", ["student", "html", "slides"])
def test_a_full_disk_is_one_line_and_keeps_the_old_files(tmp_path, kind):
    one_notebook_folder(tmp_path)
    with mounted_tmpfs(tmp_path / "disk", "size=64k") as disk:
        # A new OUTDIR: removed again when a write fails. The exports' assets alone need 1 MB.
        if kind == "student":
            fill(disk)
        done = run_cli(kind, "disk/new", cwd=tmp_path)
        assert_one_line_error(done, "No space left on device")
        assert sorted(p.name for p in disk.iterdir()) == (["filler"] if kind == "student" else [])
        # An OUTDIR with an earlier export in it: every old file intact, no temporary file left.
        (disk / "filler").unlink(missing_ok=True)
        old = {name: f"an earlier {name}".encode() for name in ("01_mine.ipynb", "01_mine.html",
                                                                "01_mine.slides.html", "index.html")}
        (disk / "old").mkdir()
        for name, content in old.items():
            (disk / "old" / name).write_bytes(content)
        fill(disk)
        done = run_cli(kind, "disk/old", "--force", cwd=tmp_path)  # not the exports' own: replaced only by force
        assert_one_line_error(done, "No space left on device")
        assert tree(disk / "old") == old


def test_index_and_pages_escape_every_file_name(tmp_path):
    hostile = '01_x"><img src=x onerror=alert(1)>.ipynb'
    (tmp_path / "notebooks").mkdir()
    path = write_notebook(tmp_path / "notebooks" / hostile, "print(1)")
    for kind in ("html", "slides"):
        classroom.export([path], tmp_path / "out", kind)
    index = (tmp_path / "out" / "index.html").read_text()
    assert "<img" not in index and "onerror=" not in index
    hrefs = re.findall(r'<a href="([^"]*)"', index)
    assert [html.unescape(h) for h in hrefs] == [urllib.parse.quote(hostile[:-6] + suffix)
                                                 for suffix in (".html", ".slides.html")]
    for page in (tmp_path / "out").glob("*.html"):
        assert "<img src=x" not in page.read_text(), page.name


def test_a_slider_pointer_escapes_the_file_name():
    cell = exports.slider_pointer(pathlib.Path("04_<b>bold<b>`x`.ipynb"))
    assert "<b>" not in cell.source and "<code>04_&lt;b&gt;bold&lt;b&gt;`x`.ipynb</code>" in cell.source
