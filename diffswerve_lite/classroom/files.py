"""Notebook files for the classroom commands: find, read, run and write them, never losing one.

Every file is written atomically (a temporary file in the same folder, then os.replace), so a failed
write leaves the old file as it was. ``ClassroomError`` is the one error type of the classroom
commands: the CLI prints it as one line and exits non-zero.
"""

from __future__ import annotations

import copy
import importlib.resources
import os
import pathlib
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # for the annotations only: nbformat loads on first use
    from nbformat import NotebookNode

CELL_TIMEOUT = 120  # seconds, as nbval's --nbval-cell-timeout
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


class ClassroomError(Exception):
    """A user mistake, a failed notebook or a failed write: one line for the user."""


def shown(path: object) -> str:
    """A path (or any text) as it can be printed: bytes of a non-UTF-8 file name as backslash escapes.

    A file name that is not UTF-8 reaches Python as surrogate escapes, which no UTF-8 stream can
    print (UnicodeEncodeError); shown as ``\\udcff``, say.

    Parameters
    ----------
    path : object
        A path or a string.

    Returns
    -------
    str
        Printable text.
    """
    return str(path).encode("utf-8", "backslashreplace").decode("utf-8")


def os_error_line(error: OSError) -> str:
    """An OSError as one line: the file it names and the system's reason.

    Parameters
    ----------
    error : OSError
        The error.

    Returns
    -------
    str
        "file: reason", or the reason alone.
    """
    reason = error.strerror or str(error) or type(error).__name__
    name = error.filename if error.filename is not None else ""
    return shown(f"{name}: {reason}" if name else reason)


def default_folder(cwd: pathlib.Path | None = None) -> pathlib.Path:
    """The notebooks folder when --notebooks is not given: ./notebooks in the working directory.

    Parameters
    ----------
    cwd : pathlib.Path, optional
        The working directory; the process's when None.

    Returns
    -------
    pathlib.Path
        The folder.

    Raises
    ------
    ClassroomError
        If there is no notebooks folder there.
    """
    folder = (cwd or pathlib.Path.cwd()) / "notebooks"
    if not folder.is_dir():
        raise ClassroomError(f"no notebooks folder here ({shown(folder)}); pass --notebooks DIR")
    return folder


def notebook_paths(folder: pathlib.Path) -> list[pathlib.Path]:
    """The teaching notebooks in ``folder``, in paper order (their file names start with the number).

    Parameters
    ----------
    folder : pathlib.Path
        The notebooks folder.

    Returns
    -------
    list of pathlib.Path
        The ``*.ipynb`` files, sorted, hidden ones left out.
    """
    return sorted(p for p in pathlib.Path(folder).glob("*.ipynb") if not p.name.startswith("."))


def find_notebooks(folder: pathlib.Path) -> list[pathlib.Path]:
    """notebook_paths, or an error saying where it looked.

    Parameters
    ----------
    folder : pathlib.Path
        The notebooks folder.

    Returns
    -------
    list of pathlib.Path
        The notebooks, at least one.

    Raises
    ------
    ClassroomError
        If folder is not a folder or holds no notebook.
    """
    if not folder.is_dir():
        raise ClassroomError(f"--notebooks {shown(folder)}: not a folder")
    paths = notebook_paths(folder)
    if not paths:
        raise ClassroomError(f"no notebook (*.ipynb) found in {shown(folder.resolve())}")
    return paths


def read(path: pathlib.Path) -> NotebookNode:
    """The notebook at ``path``, or a ClassroomError naming what is wrong with the file.

    Parameters
    ----------
    path : pathlib.Path
        A ``.ipynb`` file.

    Returns
    -------
    nbformat.NotebookNode
        The notebook (version 4, validated).

    Raises
    ------
    ClassroomError
        If the file is missing, not a .ipynb, unreadable or not a valid notebook.
    """
    import nbformat
    if not path.is_file():
        raise ClassroomError(f"{shown(path)}: no such notebook")
    if path.suffix != ".ipynb":
        raise ClassroomError(f"{shown(path)}: not a notebook (expected a .ipynb file)")
    try:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
    except OSError as error:
        raise ClassroomError(f"{shown(path)}: cannot read it ({error.strerror or error})") from error
    except Exception as error:  # nbformat raises JSON, Unicode, key and validation errors alike
        reason = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise ClassroomError(f"{shown(path)}: not a valid notebook ({reason})") from error
    return nb


def execute(nb: NotebookNode, cwd: pathlib.Path, path: pathlib.Path | None = None) -> NotebookNode:
    """Run a notebook top to bottom in a fresh python3 kernel, without timing metadata.

    Consecutive prints to one stream are merged into one output (coalesce_streams), so the stored
    notebook does not depend on how the kernel happened to flush.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook, run in place.
    cwd : pathlib.Path
        The kernel's working directory.
    path : pathlib.Path, optional
        The notebook's file, for the error messages.

    Returns
    -------
    nbformat.NotebookNode
        nb, with its outputs.

    Raises
    ------
    ClassroomError
        If a cell fails or times out, the kernel dies, or there is no python3 kernel.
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
    name = shown(path) if path is not None else "notebook"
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


def write_text_atomically(text: str, path: pathlib.Path) -> None:
    """Write to a temporary file in the same folder, then os.replace.

    The old file stays intact on failure, and no temporary file is left behind. The file keeps
    an existing file's mode, else gets 0666 less the umask.

    Parameters
    ----------
    text : str
        The file's content (UTF-8).
    path : pathlib.Path
        The file.

    Raises
    ------
    OSError
        As it comes.
    """
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        mode = path.stat().st_mode & 0o7777 if path.is_file() else 0o666 & ~current_umask()
        os.chmod(tmp, mode)  # mkstemp makes it private (0600)
        os.replace(tmp, path)
    except BaseException:
        pathlib.Path(tmp).unlink(missing_ok=True)
        raise


def current_umask() -> int:
    """The process's umask (read by setting it and putting it back).

    Returns
    -------
    int
        The umask, e.g. 0o022.
    """
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomically(nb: NotebookNode, path: pathlib.Path) -> None:
    """A notebook, as nbformat.write writes it, through write_text_atomically.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    path : pathlib.Path
        The file.
    """
    import nbformat
    text = nbformat.writes(nb)
    write_text_atomically(text if text.endswith("\n") else text + "\n", path)  # as nbformat.write ends it


def replace_folder(source: pathlib.Path, target: pathlib.Path,
                   ignore: Callable[[str, list[str]], Iterable[str]] | None = None) -> None:
    """Copy the folder ``source`` to ``target`` as one step.

    Copied beside it under a temporary name, then swapped in; an older ``target`` is removed
    only once the new copy is complete.

    Parameters
    ----------
    source : pathlib.Path
        The folder copied.
    target : pathlib.Path
        Where it goes.
    ignore : callable, optional
        As for shutil.copytree (e.g. ``shutil.ignore_patterns``).
    """
    staging = pathlib.Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"))
    old = None
    try:
        shutil.copytree(source, staging, ignore=ignore, dirs_exist_ok=True)
        if target.is_dir():
            old = pathlib.Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.", suffix=".old"))
            os.replace(target, old)  # onto the empty folder mkdtemp made
        os.replace(staging, target)
    except BaseException:
        if old is not None and not target.exists():
            os.replace(old, target)  # put the old copy back
            old = None
        shutil.rmtree(staging, ignore_errors=True)
        raise
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


def student_copy(nb: NotebookNode) -> NotebookNode:
    """A copy without the cells tagged ``solution`` and without outputs, ready to hand out.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The instructor's notebook (left as it is).

    Returns
    -------
    nbformat.NotebookNode
        The student's copy.
    """
    nb = copy.deepcopy(nb)
    nb.cells = [c for c in nb.cells if "solution" not in c.get("metadata", {}).get("tags", [])]
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return nb


def check_outdir(outdir: pathlib.Path, notebooks: pathlib.Path) -> None:
    """Refuse an OUTDIR that is, contains or is inside the notebooks folder, or is not a folder.

    Inside or around the notebooks the export would overwrite the instructor's notebooks, or
    mix its files with them.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.
    notebooks : pathlib.Path
        The notebooks folder.

    Raises
    ------
    ClassroomError
        If outdir is refused.
    """
    here, source = outdir.resolve(), notebooks.resolve()
    if here == source or source.is_relative_to(here) or here.is_relative_to(source):
        relation = ("is" if here == source else "contains" if source.is_relative_to(here) else "is inside")
        raise ClassroomError(f"OUTDIR {shown(outdir)} {relation} the notebooks folder {shown(notebooks)}: "
                             "choose a folder outside it, so no notebook is overwritten")
    if outdir.exists() and not outdir.is_dir():
        raise ClassroomError(f"OUTDIR {shown(outdir)}: exists and is not a folder")


def check_targets(targets: Iterable[pathlib.Path]) -> None:
    """Refuse, before anything is written, a file to write whose place holds a folder.

    Parameters
    ----------
    targets : iterable of pathlib.Path
        The files to write.

    Raises
    ------
    ClassroomError
        If one of them is a folder.
    """
    for target in targets:
        if target.is_dir():
            raise ClassroomError(f"{shown(target)}: a folder is in the place of the file to write; move it away")


# --- The student outfit: what the student command writes beside the copies --------------------------

# The package the notebooks import (this one's parent), copied as it is installed.
PACKAGE = pathlib.Path(str(importlib.resources.files("diffswerve_lite"))).resolve()
STUDENT_EXTRA = "notebooks"  # pyproject.toml's extra for the notebooks (JupyterLab, sliders), no tests
STUDENT_README = """# The diffswerve-lite notebooks

Set-up, once, in this folder (Python 3.10 or newer; a virtual environment is recommended):

    python -m pip install -r requirements.txt

then open the notebooks:

    jupyter lab --config jupyter_server_config.py

The `--config` file saves your notebooks without the sliders' live views (a reopened notebook would show
"Error displaying widget: model not found" in their place): run the slider cell again to get them back.
The package the notebooks import, `diffswerve_lite`, is the folder beside them: nothing else to install.
requirements.txt lists what it needs from PyPI (numpy, scipy, python-control, matplotlib, JupyterLab and
the sliders' ipywidgets), with no test tools.
"""
REQUIREMENTS_HEADER = "# The student copies' requirements: python -m pip install -r requirements.txt\n"
# The Jupyter server configuration beside the student copies (``jupyter lab --config FILE``): the package's
# saving extension (diffswerve_lite.saving), imported from the copy in this folder, saves a notebook
# without the widget views it could not show again, as the clone's jupyter-config/ does for a teacher.
STUDENT_SERVER_CONFIG = """# Written by `python -m diffswerve_lite.classroom student`. Start JupyterLab here with
#     jupyter lab --config jupyter_server_config.py
# and every notebook is saved without the sliders' live views (a reopened notebook would show
# "Error displaying widget: model not found"): diffswerve_lite.saving, from the package beside it.
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
c.ServerApp.jpserver_extensions = {"diffswerve_lite.saving": True}  # noqa: F821 (c: Jupyter's config)
"""


def student_requirements(cwd: pathlib.Path | None = None) -> list[str]:
    """The package's runtime requirements and its notebooks extra, as requirement lines.

    From the clone's pyproject.toml when run in the clone's top folder (the one declaration; an
    editable install's metadata is only as new as its last pip install), else from the installed
    package's metadata.

    Parameters
    ----------
    cwd : pathlib.Path, optional
        Where to look for pyproject.toml; the working directory when None.

    Returns
    -------
    list of str
        The requirement lines, e.g. "numpy>=1.26".

    Raises
    ------
    ClassroomError
        If the package is not installed and there is no pyproject.toml of it.
    """
    pyproject = (cwd or pathlib.Path.cwd()) / "pyproject.toml"
    try:
        import tomllib  # Python >= 3.11
    except ImportError:
        tomllib = None
    if tomllib is not None and pyproject.is_file():
        try:
            project = tomllib.loads(pyproject.read_text(encoding="utf-8")).get("project", {})
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            project = {}
        if project.get("name") == "diffswerve-lite":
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


def student_outfit(outdir: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path, pathlib.Path, pathlib.Path]:
    """Where the outfit goes in OUTDIR: the package folder, requirements.txt, README.md, the server config.

    Parameters
    ----------
    outdir : pathlib.Path
        The student copies' folder.

    Returns
    -------
    tuple of pathlib.Path
        The package folder, requirements.txt, README.md and jupyter_server_config.py in outdir.
    """
    return (outdir / PACKAGE.name, outdir / "requirements.txt", outdir / "README.md",
            outdir / "jupyter_server_config.py")


def check_student_outfit(outdir: pathlib.Path) -> None:
    """Refuse an OUTDIR whose package folder is the running package itself (even with --force).

    Whether the outfit may replace an earlier one is the manifest's to decide (``manifest.plan``).

    Parameters
    ----------
    outdir : pathlib.Path
        The student copies' folder.

    Raises
    ------
    ClassroomError
        If outdir is refused.
    """
    package = student_outfit(outdir)[0]
    if package.exists() and package.resolve() == PACKAGE:
        raise ClassroomError(f"OUTDIR {shown(outdir)}: {shown(package)} is the running package itself and would be "
                             "replaced; pick another folder")


def write_student_outfit(outdir: pathlib.Path, requirements_lines: list[str]) -> list[pathlib.Path]:
    """Beside the student copies: the package, a requirements.txt, a README.md and a server config.

    The package is copied without the exports' vendored reveal.js; the README says how to
    install and open the notebooks. A student who gets only OUTDIR installs from PyPI what
    requirements.txt lists, and the notebooks import the package from their own folder; started
    with ``jupyter lab --config jupyter_server_config.py``, JupyterLab saves the notebooks without
    widget views (``diffswerve_lite.saving``, from that folder). Each is
    written atomically (an older package copy is swapped out).

    Parameters
    ----------
    outdir : pathlib.Path
        The student copies' folder.
    requirements_lines : list of str
        student_requirements(), found before anything is written.

    Returns
    -------
    list of pathlib.Path
        The package folder, requirements.txt, README.md and jupyter_server_config.py written.
    """
    package, requirements, readme, server_config = student_outfit(outdir)
    replace_folder(PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "vendor"))
    write_text_atomically(REQUIREMENTS_HEADER + "\n".join(requirements_lines) + "\n", requirements)
    write_text_atomically(STUDENT_README, readme)
    write_text_atomically(STUDENT_SERVER_CONFIG, server_config)
    return [package, requirements, readme, server_config]
