"""The classroom commands write only what they own (issue 27), through the command line as an instructor
types it, on tiny notebooks written here: no kernel runs, so this file is in the quick tier.

A manifest in OUTDIR records what the exports wrote there, with hashes: a file is replaced only while it
is unchanged since; anything else is refused, named, unless --force; no file is written through a
symbolic link; "" is no folder; no two notebooks' pages share a name; the plan is printed first.
"""

import json
import os
import pathlib
import re
import sys

import nbformat
import pytest

from diffswerve_lite import classroom
from diffswerve_lite.classroom import exports, manifest

PROG = "python -m diffswerve_lite.classroom"


def notebook(path, title="A notebook", code="1 + 1"):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(f"# {title}\n\nIts opening line."),
                                         nbformat.v4.new_code_cell(code)])
    nb.metadata.kernelspec = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


@pytest.fixture
def here(tmp_path, monkeypatch):
    """tmp_path as the working directory, with ./notebooks holding 01_a.ipynb.

    MathJax is a two-file stand-in (its 600 files would make each export slow): what is tested here is
    which files an export may write, not MathJax (tests/test_classroom.py exports the real one)."""
    mathjax = tmp_path / "mathjax-stand-in"
    (mathjax / "extensions").mkdir(parents=True)
    (mathjax / "MathJax.js").write_text("// stand-in\n")
    (mathjax / "extensions" / "tex2jax.js").write_text("// stand-in\n")
    monkeypatch.setattr(exports, "mathjax_folder", lambda: mathjax)
    (tmp_path / "notebooks").mkdir()
    notebook(tmp_path / "notebooks" / "01_a.ipynb")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def run(capfd, *args):
    """The CLI in this process: (exit status, stdout, stderr)."""
    try:
        code = classroom.main(list(args))
    except SystemExit as stop:  # argparse's own errors
        code = stop.code
    out, err = capfd.readouterr()
    return code, out, err


def tree(folder):
    """{relative path: bytes, or None for a folder or a link} under ``folder``, links not followed."""
    result = {}
    for root, folders, names in os.walk(folder):
        for name in folders + names:
            path = pathlib.Path(root, name)
            result[path.relative_to(folder).as_posix()] = (None if path.is_dir() or path.is_symlink()
                                                           else path.read_bytes())
    return result


def assert_refused(code, err, *fragments):
    assert code == 1, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"{PROG}: error: "), err
    for fragment in fragments:
        assert fragment in err, err


# --- A file of the user's is never replaced ------------------------------------------------------------

@pytest.mark.parametrize("kind, name", [("html", "index.html"), ("html", "01_a.html"), ("slides", "01_a.slides.html"),
                                        ("student", "01_a.ipynb"), ("student", "README.md"),
                                        ("student", "requirements.txt"), ("student", "jupyter_server_config.py"),
                                        ("html", "_static/README.md")])
def test_a_file_no_export_wrote_is_refused_named_and_kept(here, capfd, kind, name):
    (here / "out" / name).parent.mkdir(parents=True, exist_ok=True)
    (here / "out" / name).write_text("the instructor's own\n")
    before = tree(here / "out")
    code, out, err = run(capfd, kind, "out")
    assert_refused(code, err, f"out/{name}", "--force")
    assert tree(here / "out") == before  # nothing written, not even the manifest
    assert f"refuse   out/{name}" in out  # the plan said so first


def test_a_student_copy_edited_since_is_not_replaced_on_a_rerun(here, capfd):
    assert run(capfd, "student", "out")[0] == 0
    assert run(capfd, "student", "out")[0] == 0  # unchanged: replaced
    copy = here / "out" / "01_a.ipynb"
    copy.write_text(copy.read_text().replace("1 + 1", "my answer = 2"))
    edited = copy.read_bytes()
    code, out, err = run(capfd, "student", "out")
    assert_refused(code, err, "out/01_a.ipynb")
    assert copy.read_bytes() == edited
    code, out, err = run(capfd, "student", "out", "--force")  # the instructor means it
    assert code == 0, err
    assert b"my answer" not in copy.read_bytes()


def test_force_replaces_the_users_file_and_then_owns_it(here, capfd):
    (here / "out").mkdir()
    (here / "out" / "index.html").write_text("mine")
    assert run(capfd, "html", "out")[0] == 1
    code, out, err = run(capfd, "html", "out", "--force")
    assert code == 0, err
    assert "(not an export's or changed since: --force)" in out
    assert run(capfd, "html", "out")[0] == 0  # now the export's own, unchanged


def test_an_index_notebook_keeps_its_page_beside_the_index(here, capfd):
    notebook(here / "notebooks" / "index.ipynb", title="Index notebook")
    notebook(here / "notebooks" / "Index.page.ipynb", title="Another")
    assert run(capfd, "html", "out")[0] == 0
    assert run(capfd, "slides", "out")[0] == 0
    index = (here / "out" / "index.html").read_text()
    assert "diffswerve-lite: the notebooks" in index  # the generated index, not the notebook's page
    assert "Index notebook" in (here / "out" / "index.page.html").read_text()
    assert "Another" in (here / "out" / "Index.page.page.html").read_text()
    assert 'href="index.page.html"' in index and 'href="index.slides.html"' in index


def test_html_then_slides_keep_each_others_pages(here, capfd):
    notebook(here / "notebooks" / "a.ipynb", title="Deck of a")
    notebook(here / "notebooks" / "a.slides.ipynb", title="Page of a.slides")
    for kind in ("html", "slides", "html"):
        code, out, err = run(capfd, kind, "out")
        assert code == 0, err
    assert "Page of a.slides" in (here / "out" / "a.slides.page.html").read_text()
    assert "Deck of a" in (here / "out" / "a.slides.html").read_text()
    assert "Deck of a" in (here / "out" / "a.html").read_text()


def test_no_two_exports_of_any_notebooks_share_a_name():
    stems = ["a", "a.slides", "a.page", "a.slides.page", "a.page.slides", "index", "index.slides", "x.Slides",
             "x.slides.html", "index.page", "Index.Page.Slides"]
    names = [exports.page_name(pathlib.Path(s + ".ipynb"), kind) for s in stems for kind in ("html", "slides")]
    folded = [n.casefold() for n in names] + [exports.INDEX]
    assert len(set(folded)) == len(folded), names
    assert exports.page_name(pathlib.Path("INDEX.ipynb"), "html").casefold() != exports.INDEX  # macOS's folder


def test_two_notebooks_exported_to_one_file_are_refused(tmp_path, capfd):
    for folder in ("one", "two"):
        (tmp_path / folder).mkdir()
        notebook(tmp_path / folder / "same.ipynb")
    with pytest.raises(classroom.ClassroomError, match="two notebooks would be exported to this one file"):
        classroom.export([tmp_path / "one" / "same.ipynb", tmp_path / "two" / "same.ipynb"], tmp_path / "out",
                         "student")
    assert not (tmp_path / "out").exists()


# --- Never through a symbolic link, never "" -----------------------------------------------------------

@pytest.mark.parametrize("kind, link", [("html", "_static"), ("slides", "_static/mathjax"), ("html", "index.html"),
                                        ("student", "diffswerve_lite"), ("student", "README.md"),
                                        ("html", manifest.MANIFEST)])
def test_a_symbolic_link_in_outdir_is_never_written_through(here, capfd, kind, link):
    elsewhere = here / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "README.md").write_text("someone else's\n")
    (here / "out" / link).parent.mkdir(parents=True, exist_ok=True)
    target = elsewhere if link in ("_static", "_static/mathjax", "diffswerve_lite") else elsewhere / "README.md"
    (here / "out" / link).symlink_to(target)
    before, out_before = tree(elsewhere), tree(here / "out")
    for force in ((), ("--force",)):
        code, out, err = run(capfd, kind, "out", *force)
        assert_refused(code, err, f"out/{link}: a symbolic link")
        assert tree(elsewhere) == before and tree(here / "out") == out_before


def test_an_outdir_that_is_a_link_is_the_folder_it_names(here, capfd):
    (here / "real").mkdir()
    (here / "out").symlink_to(here / "real")
    code, out, err = run(capfd, "student", "out")
    assert code == 0, err
    assert (here / "real" / "01_a.ipynb").is_file()


@pytest.mark.parametrize("args", [["html", ""], ["slides", " "], ["student", "out", "--notebooks", ""]])
def test_an_empty_name_is_no_folder(here, capfd, args):
    before = tree(here)
    code, out, err = run(capfd, *args)
    assert code == 2 and err.count("\n") == 1 and "an empty name is no folder" in err, err
    assert tree(here) == before


def test_the_api_refuses_an_empty_outdir(here):
    with pytest.raises(classroom.ClassroomError, match="OUTDIR is empty"):
        classroom.export([here / "notebooks" / "01_a.ipynb"], "", "student")


# --- The plan, and --dry-run ----------------------------------------------------------------------------

def test_the_plan_says_what_is_written_replaced_and_kept(here, capfd):
    (here / "out").mkdir()
    (here / "out" / "notes.txt").write_text("mine")
    code, out, err = run(capfd, "student", "out")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0] == "plan for out: write 5, replace 0, keep 1"
    assert "  write    out/01_a.ipynb" in lines and "  keep     out/notes.txt" in lines
    assert "  write    out/jupyter_server_config.py" in lines  # the student server config (saving extension)
    assert lines.index("  write    out/01_a.ipynb") < lines.index("wrote out/01_a.ipynb")
    code, out, err = run(capfd, "student", "out")
    assert out.splitlines()[0] == "plan for out: write 0, replace 5, keep 1"
    assert "  replace  out/01_a.ipynb (written by an earlier export, unchanged since)" in out


@pytest.mark.parametrize("kind", ["student", "html", "slides"])
def test_a_dry_run_writes_nothing(here, capfd, kind):
    code, out, err = run(capfd, kind, "out", "--dry-run")
    assert code == 0, err
    assert "write    out/" in out and out.rstrip().endswith("dry run: nothing written")
    assert not (here / "out").exists()
    (here / "out").mkdir()
    (here / "out" / "index.html").write_text("mine")
    code, out, err = run(capfd, kind, "out", "--dry-run")
    assert tree(here / "out") == {"index.html": b"mine"}
    if kind != "student":
        assert_refused(code, err, "out/index.html")


def test_the_manifest_records_every_file_with_its_hash(here, capfd):
    assert run(capfd, "html", "out")[0] == 0
    owned = json.loads((here / "out" / manifest.MANIFEST).read_text())["files"]
    assert set(owned) == {"01_a.html", "index.html", "_static/README.md", "_static/reveal.js", "_static/mathjax"}
    for name, value in owned.items():
        assert manifest.digest(here / "out" / name) == value, name
    (here / "out" / "_static" / "mathjax" / "mine.js").write_text("// mine")  # a folder changed since
    code, out, err = run(capfd, "html", "out")
    assert_refused(code, err, "out/_static/mathjax")
    assert (here / "out" / "_static" / "mathjax" / "mine.js").is_file()


# --- Names that are not UTF-8, MathJax's delimiters --------------------------------------------------------

@pytest.mark.skipif(not sys.platform.startswith("linux"),
                    reason="the file system must store a name that is not UTF-8 (Linux's do; macOS's, Windows' refuse)")
@pytest.mark.parametrize("kind", ["student", "html", "slides"])
def test_a_notebook_name_that_is_not_utf8(here, capfd, kind):
    name = os.fsdecode(b"02_caf\xe9.ipynb")  # Latin-1, as an old USB stick may name it
    notebook(here / "notebooks" / name)
    code, out, err = run(capfd, kind, "out")
    assert code == 0, err
    assert "02_caf\\udce9" in out  # shown, escaped
    if kind == "html":
        index = (here / "out" / "index.html").read_text()
        assert 'href="02_caf%E9.html"' in index  # the file's own bytes, as the browser reads the folder
        assert (here / "out" / os.fsdecode(b"02_caf\xe9.html")).is_file()


def test_mathjax_inline_delimiters_reach_javascript_as_backslash_parentheses():
    """As JavaScript reads the configuration: "\\(" in a JS string literal is "(", so prose in
    parentheses would be typeset as math. The literal must be "\\\\(" (JSON's escapes are JavaScript's)."""
    for page in (exports.MATHJAX_CONFIG, exports.TEMPLATES["offline_html.j2"], exports.TEMPLATES["offline_slides.j2"]):
        literal = re.search(r"inlineMath: (\[.*?\]\])", page).group(1)
        delimiters = json.loads(literal)
        assert delimiters == [["$", "$"], ["\\(", "\\)"]]
        opening = [left for left, _ in delimiters]
        assert "(" not in opening  # "a parenthesis (in prose)" is not typeset


def test_the_index_and_pages_carry_the_fixed_delimiters(here, capfd):
    assert run(capfd, "html", "out")[0] == 0
    for page in ("index.html", "01_a.html"):
        text = (here / "out" / page).read_text()
        assert 'inlineMath: [["$", "$"], ["\\\\(", "\\\\)"]]' in text, page


# --- A class export hides every checker's verdict, whatever the call form --------------------------------

@pytest.mark.parametrize("source", ["ex.check_free_speed(answer)",
                                    "from diffswerve_lite.exercises import check_free_speed\ncheck_free_speed(answer)",
                                    "getattr(ds.exercises, 'check_free_speed')(answer)",
                                    "verdict = ds.exercises.check_free_speed\nverdict(answer)",
                                    "f = getattr(ds.exercises, 'check_' + 'free_speed')\nprint(f(answer))",
                                    "judge(answer)"])
def test_a_stored_verdict_is_hidden_in_the_class_export_for_any_call_form(source):
    cell = nbformat.v4.new_code_cell(source, outputs=[
        nbformat.v4.new_output("execute_result", {"text/plain": "Correct: 391.3 rad/s. At free speed ..."},
                               execution_count=1)])
    if source.startswith("f ="):
        cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="Correct: 391.3 rad/s.\n")]
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# T"), cell])
    for kind in ("html", "slides"):
        shown = exports.prepared(nb, pathlib.Path("a.ipynb"), kind)
        assert shown.cells[1].outputs == [], (kind, source)
        key = exports.prepared(nb, pathlib.Path("a.ipynb"), kind, with_solutions=True)
        assert any(c.get("outputs") for c in key.cells), (kind, source)  # the instructor's key keeps it


def test_a_cell_without_a_checker_keeps_its_outputs():
    cell = nbformat.v4.new_code_cell("print(2 + 2)", outputs=[nbformat.v4.new_output("stream", name="stdout",
                                                                                     text="4\nCorrectly rounded\n")])
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# T"), cell])
    assert exports.prepared(nb, pathlib.Path("a.ipynb"), "html").cells[1].outputs == cell.outputs
