"""Notebook tools: python -m diffswerve_lite.classroom COMMAND [--notebooks DIR]

  refresh [NB...]  re-execute notebooks in place (stored outputs, counts 1..N), each written atomically
  slides OUTDIR    one reveal.js slide deck (HTML) per notebook; setup and solution cells skipped
  student OUTDIR   student copies: no cells tagged "solution", no outputs; each runs top to bottom;
                   with the package and a requirements.txt, so that OUTDIR alone is enough
  html OUTDIR      every notebook, with its stored outputs, as standalone HTML for reading

slides and html show no solution and no checker verdict; with --with-solutions they make the
instructor's key instead (solutions and verdicts shown, marked).

The notebooks are those in --notebooks DIR; by default ./notebooks when it exists, else the clone's folder.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import subprocess
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parent.parent
NOTEBOOKS = REPO / "notebooks"
CELL_TIMEOUT = 120  # seconds, as nbval's --nbval-cell-timeout
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


class ClassroomError(Exception):
    """A user mistake or a failed notebook: the CLI prints it as one line and exits non-zero."""


def default_folder(cwd: pathlib.Path | None = None) -> pathlib.Path:
    """./notebooks when it exists, else the clone's notebooks/ folder."""
    here = (cwd or pathlib.Path.cwd()) / "notebooks"
    for folder in (here, NOTEBOOKS):
        if folder.is_dir():
            return folder
    raise ClassroomError(f"no notebooks folder: looked in {here} and {NOTEBOOKS}; pass --notebooks DIR")


def notebook_paths(folder: pathlib.Path = NOTEBOOKS) -> list[pathlib.Path]:
    """The teaching notebooks, in paper order (their file names start with the number)."""
    return sorted(p for p in folder.glob("*.ipynb") if not p.name.startswith("."))


def find_notebooks(folder: pathlib.Path) -> list[pathlib.Path]:
    """notebook_paths, or an error saying where it looked."""
    if not folder.is_dir():
        raise ClassroomError(f"--notebooks {folder}: not a folder")
    paths = notebook_paths(folder)
    if not paths:
        raise ClassroomError(f"no notebook (*.ipynb) found in {folder.resolve()}")
    return paths


def read(path: pathlib.Path):
    """The notebook at ``path``, or a ClassroomError naming what is wrong with the file."""
    import nbformat
    if not path.is_file():
        raise ClassroomError(f"{path}: no such notebook")
    if path.suffix != ".ipynb":
        raise ClassroomError(f"{path}: not a notebook (expected a .ipynb file)")
    try:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
    except Exception as error:  # nbformat raises JSON, Unicode, key and validation errors alike
        reason = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise ClassroomError(f"{path}: not a valid notebook ({reason})") from error
    return nb


def execute(nb, cwd: pathlib.Path, path: pathlib.Path | None = None):
    """Run a notebook top to bottom in a fresh python3 kernel, without timing metadata.

    Consecutive prints to one stream are merged into one output (coalesce_streams), so the stored
    notebook does not depend on how the kernel happened to flush. A failing cell raises ClassroomError.
    """
    from jupyter_client.kernelspec import NoSuchKernel
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError
    failed = []  # cell indices whose error was reported; the last one is the one that stops the run
    # The kernel's own stderr (ipykernel >= 7 warns on every start about unencrypted local TCP; libzmq
    # can print an assertion as a killed kernel dies) would reach ours: what a cell does is reported
    # from its outputs instead (a failing cell as one line, below).
    client = NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3", record_timing=False,
                            coalesce_streams=True, resources={"metadata": {"path": str(cwd)}},
                            extra_arguments=["--IPKernelApp.log_level=ERROR"],
                            on_cell_error=lambda cell, cell_index, execute_reply: failed.append(cell_index))
    name = path if path is not None else "notebook"
    try:
        client.execute(stderr=subprocess.DEVNULL)  # passed on to the kernel's Popen
    except CellExecutionError as error:
        value = (error.evalue.strip().splitlines() or [""])[0]
        raise ClassroomError(f"{name}: cell {failed[-1] + 1 if failed else '?'} failed: {error.ename}: {value}") \
            from error
    except CellTimeoutError as error:
        raise ClassroomError(f"{name}: a cell ran longer than {CELL_TIMEOUT} s") from error
    except DeadKernelError as error:
        raise ClassroomError(f"{name}: the kernel died") from error
    except NoSuchKernel as error:
        raise ClassroomError(f"{name}: no python3 kernel installed (pip install ipykernel)") from error
    return nb


def write_atomically(nb, path: pathlib.Path) -> None:
    """Write to a temporary file in the same folder, then os.replace: the old file stays intact on failure."""
    import nbformat
    text = nbformat.writes(nb)
    if not text.endswith("\n"):
        text += "\n"  # as nbformat.write does
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        if path.exists():
            os.chmod(tmp, path.stat().st_mode & 0o7777)  # mkstemp makes it private (0600)
        os.replace(tmp, path)
    except BaseException:
        pathlib.Path(tmp).unlink(missing_ok=True)
        raise


def refresh(paths) -> None:
    paths = [pathlib.Path(p) for p in paths]
    for path in paths:  # every file checked before the first (slow) run
        read(path)
    for path in paths:
        nb = execute(read(path), path.resolve().parent, path)
        # Widgets only live in a running kernel: their stored view (a random model id) would
        # change every run and show "model not found" when opened. Keep the text outputs.
        nb.metadata.pop("widgets", None)
        for cell in nb.cells:
            if cell.cell_type == "code":
                cell.outputs = [o for o in cell.outputs if WIDGET_VIEW not in o.get("data", {})]
        try:
            write_atomically(nb, path)
        except OSError as error:
            raise ClassroomError(f"{path}: could not write ({error.strerror or error}); the old file is intact") \
                from error
        shown = path.resolve()
        print(f"refreshed {shown.relative_to(REPO) if shown.is_relative_to(REPO) else path}")


def student_copy(nb):
    """A copy without the cells tagged ``solution`` and without outputs, ready to hand out."""
    import copy
    nb = copy.deepcopy(nb)
    nb.cells = [c for c in nb.cells if "solution" not in c.get("metadata", {}).get("tags", [])]
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return nb


STUDENT_EXTRA = "notebooks"  # pyproject.toml's extra for the notebooks (JupyterLab, sliders), no tests
STUDENT_README = """# The diffswerve-lite notebooks

Set-up, once, in this folder (Python 3.10 or newer; a virtual environment is recommended):

    python -m pip install -r requirements.txt

then open the notebooks:

    jupyter lab

The package the notebooks import, `diffswerve_lite`, is the folder beside them: nothing else to install.
requirements.txt lists what it needs from PyPI (numpy, scipy, python-control, matplotlib, JupyterLab and
the sliders' ipywidgets), with no test tools.
"""


def student_requirements() -> list[str]:
    """The package's runtime requirements and its notebooks extra, as requirement lines: from the
    clone's pyproject.toml (the one declaration), else from the installed package's metadata."""
    pyproject = REPO / "pyproject.toml"
    try:
        import tomllib  # Python >= 3.11
    except ImportError:
        tomllib = None
    if tomllib is not None and pyproject.is_file():
        project = tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]
        return list(project["dependencies"]) + list(project["optional-dependencies"][STUDENT_EXTRA])
    import importlib.metadata
    import re
    try:
        declared = importlib.metadata.requires("diffswerve-lite") or []
    except importlib.metadata.PackageNotFoundError as error:
        raise ClassroomError("the student copies need the package's requirements: install it first "
                             "(python -m pip install -e .)") from error
    lines = []
    for line in declared:  # e.g. 'jupyterlab<5,>=4.2; extra == "notebooks"'
        requirement, _, marker = line.partition(";")
        if not marker.strip() or re.fullmatch(rf"\s*extra\s*==\s*[\"']{STUDENT_EXTRA}[\"']\s*", marker):
            lines.append(requirement.strip())
    return lines


REQUIREMENTS_HEADER = "# The student copies' requirements: python -m pip install -r requirements.txt\n"


def check_student_outfit(outdir: pathlib.Path) -> None:
    """Refuse an OUTDIR where the package copy, requirements.txt or README.md would replace a file
    that is not an earlier student outfit (the clone's own package or README, say)."""
    package = pathlib.Path(__file__).resolve().parent
    target = outdir / package.name
    if target.exists() and (target.resolve() == package or not (target / "exercises.py").is_file()):
        raise ClassroomError(f"OUTDIR {outdir}: {target} would be replaced; pick another folder")
    for name, start in (("requirements.txt", REQUIREMENTS_HEADER), ("README.md", STUDENT_README)):
        existing = outdir / name
        if existing.exists() and not existing.read_text(encoding="utf-8", errors="replace").startswith(
                start.splitlines()[0]):
            raise ClassroomError(f"OUTDIR {outdir}: {existing} exists and is not a student copy's; pick another folder")


def write_student_outfit(outdir: pathlib.Path) -> list[pathlib.Path]:
    """Beside the student copies: the package (without the exports' vendored reveal.js), a
    requirements.txt and a README.md saying how to install and open them. A student who gets only
    OUTDIR installs from PyPI what requirements.txt lists, and the notebooks import the package
    from their own folder."""
    import shutil
    package = pathlib.Path(__file__).resolve().parent
    target = outdir / package.name
    requirements, readme = outdir / "requirements.txt", outdir / "README.md"
    try:
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(package, target, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "vendor"))
        requirements.write_text(REQUIREMENTS_HEADER + "\n".join(student_requirements()) + "\n", encoding="utf-8")
        readme.write_text(STUDENT_README, encoding="utf-8")
    except OSError as error:
        raise ClassroomError(f"OUTDIR {outdir}: could not write the package and its requirements "
                             f"({error.strerror or error})") from error
    return [target, requirements, readme]


def prepare_outdir(outdir: pathlib.Path) -> None:
    if outdir.exists() and not outdir.is_dir():
        raise ClassroomError(f"OUTDIR {outdir}: exists and is not a folder")
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ClassroomError(f"OUTDIR {outdir}: cannot create it ({error.strerror or error})") from error


def export(paths, outdir: pathlib.Path, kind: str, with_solutions: bool = False) -> list[pathlib.Path]:
    """Write one file per notebook into ``outdir``: kind is "slides", "student" or "html".
    Decks and pages leave the solutions and verdicts out unless ``with_solutions`` (the instructor's
    key); decks come with the pages they link to (the glossary)."""
    import nbformat

    from . import exports
    prepare_outdir(outdir)
    notebooks = [(path, read(path)) for path in paths]  # every file checked before anything is written
    if kind == "student":
        check_student_outfit(outdir)
    written = []
    for path, nb in notebooks:
        if kind == "student":
            target = outdir / path.name
            nbformat.write(student_copy(nb), target)
        else:
            target = exports.write(nb, path, outdir, kind, with_solutions)
        written.append(target)
        print(f"wrote {target}")
    if kind == "slides":
        for target in exports.write_linked_pages(notebooks, outdir, with_solutions):
            print(f"wrote {target} (linked from the slides)")
    if kind == "student":
        for target in write_student_outfit(outdir):
            print(f"wrote {target}")
    else:
        print(f"wrote {exports.finish(outdir, paths)}")
    return written


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line (no usage block) as for every other mistake."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def main(argv=None) -> int:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--notebooks", type=pathlib.Path, metavar="DIR",
                        help="folder of the notebooks (default: ./notebooks if it exists, else the clone's)")
    parser = _Parser(prog="python -m diffswerve_lite.classroom", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p_refresh = sub.add_parser("refresh", parents=[common], help="re-execute the notebooks in place")
    p_refresh.add_argument("paths", nargs="*", type=pathlib.Path, metavar="NB",
                           help="notebooks to refresh (default: all in the notebooks folder)")
    for kind, text in (("slides", "reveal.js slide decks"), ("student", "student copies without solutions"),
                       ("html", "standalone HTML with outputs")):
        command = sub.add_parser(kind, parents=[common], help=text)
        command.add_argument("outdir", type=pathlib.Path)
        if kind != "student":
            command.add_argument("--with-solutions", action="store_true",
                                 help="the instructor's key: show the solutions and the checkers' verdicts")
    args = parser.parse_args(argv)
    try:
        if args.command == "refresh" and args.paths:
            refresh(args.paths)
            return 0
        paths = find_notebooks(args.notebooks if args.notebooks is not None else default_folder())
        if args.command == "refresh":
            refresh(paths)
        else:
            export(paths, args.outdir, args.command, getattr(args, "with_solutions", False))
    except ClassroomError as error:
        print(f"{parser.prog}: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{parser.prog}: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
