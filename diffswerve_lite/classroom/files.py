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

CELL_TIMEOUT = 120  # seconds, as nbval's --nbval-cell-timeout
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


class ClassroomError(Exception):
    """A user mistake, a failed notebook or a failed write: one line for the user."""


def os_error_line(error: OSError) -> str:
    """An OSError as one line: the file it names and the system's reason."""
    reason = error.strerror or str(error) or type(error).__name__
    name = error.filename if error.filename is not None else ""
    return f"{name}: {reason}" if name else reason


def default_folder(cwd: pathlib.Path | None = None) -> pathlib.Path:
    """The notebooks folder when --notebooks is not given: ./notebooks in the working directory."""
    folder = (cwd or pathlib.Path.cwd()) / "notebooks"
    if not folder.is_dir():
        raise ClassroomError(f"no notebooks folder here ({folder}); pass --notebooks DIR")
    return folder


def notebook_paths(folder: pathlib.Path) -> list[pathlib.Path]:
    """The teaching notebooks in ``folder``, in paper order (their file names start with the number)."""
    return sorted(p for p in pathlib.Path(folder).glob("*.ipynb") if not p.name.startswith("."))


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
    except OSError as error:
        raise ClassroomError(f"{path}: cannot read it ({error.strerror or error})") from error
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


def write_text_atomically(text: str, path: pathlib.Path) -> None:
    """Write to a temporary file in the same folder, then os.replace: the old file stays intact on
    failure, and no temporary file is left behind. OSError is raised as it comes."""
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
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomically(nb, path: pathlib.Path) -> None:
    """A notebook, as nbformat.write writes it, through write_text_atomically."""
    import nbformat
    text = nbformat.writes(nb)
    write_text_atomically(text if text.endswith("\n") else text + "\n", path)  # as nbformat.write ends it


def replace_folder(source: pathlib.Path, target: pathlib.Path, ignore=None) -> None:
    """Copy the folder ``source`` to ``target`` as one step: copied beside it under a temporary name,
    then swapped in; an older ``target`` is removed only once the new copy is complete. ``ignore``
    as for shutil.copytree."""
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


def student_copy(nb):
    """A copy without the cells tagged ``solution`` and without outputs, ready to hand out."""
    nb = copy.deepcopy(nb)
    nb.cells = [c for c in nb.cells if "solution" not in c.get("metadata", {}).get("tags", [])]
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return nb


def check_outdir(outdir: pathlib.Path, notebooks: pathlib.Path) -> None:
    """Refuse an OUTDIR that is, contains or is inside the notebooks folder (the export would overwrite
    the instructor's notebooks, or mix its files with them), or that exists and is not a folder."""
    here, source = outdir.resolve(), notebooks.resolve()
    if here == source or source.is_relative_to(here) or here.is_relative_to(source):
        relation = ("is" if here == source else "contains" if source.is_relative_to(here) else "is inside")
        raise ClassroomError(f"OUTDIR {outdir} {relation} the notebooks folder {notebooks}: "
                             "choose a folder outside it, so no notebook is overwritten")
    if outdir.exists() and not outdir.is_dir():
        raise ClassroomError(f"OUTDIR {outdir}: exists and is not a folder")


def check_targets(targets) -> None:
    """Refuse, before anything is written, a file to write whose place holds a folder."""
    for target in targets:
        if target.is_dir():
            raise ClassroomError(f"{target}: a folder is in the place of the file to write; move it away")


# --- The student outfit: what the student command writes beside the copies --------------------------

# The package the notebooks import (this one's parent), copied as it is installed.
PACKAGE = pathlib.Path(str(importlib.resources.files("diffswerve_lite"))).resolve()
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
REQUIREMENTS_HEADER = "# The student copies' requirements: python -m pip install -r requirements.txt\n"


def student_requirements(cwd: pathlib.Path | None = None) -> list[str]:
    """The package's runtime requirements and its notebooks extra, as requirement lines: from the
    clone's pyproject.toml when run in the clone's top folder (the one declaration; an editable
    install's metadata is only as new as its last pip install), else from the installed package's
    metadata."""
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


def student_outfit(outdir: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path, pathlib.Path]:
    """Where the outfit goes in OUTDIR: the package folder, requirements.txt, README.md."""
    return outdir / PACKAGE.name, outdir / "requirements.txt", outdir / "README.md"


def check_student_outfit(outdir: pathlib.Path) -> None:
    """Refuse an OUTDIR where the package copy, requirements.txt or README.md would replace a file
    that is not an earlier student outfit's (the clone's own package or README, say)."""
    package, requirements, readme = student_outfit(outdir)
    if package.exists() and (package.resolve() == PACKAGE or not (package / "exercises.py").is_file()):
        raise ClassroomError(f"OUTDIR {outdir}: {package} would be replaced; pick another folder")
    for existing, start in ((requirements, REQUIREMENTS_HEADER), (readme, STUDENT_README)):
        if existing.is_file() and not existing.read_text(encoding="utf-8", errors="replace").startswith(
                start.splitlines()[0]):
            raise ClassroomError(f"OUTDIR {outdir}: {existing} exists and is not a student copy's; "
                                 "pick another folder")
    check_targets([requirements, readme])


def write_student_outfit(outdir: pathlib.Path, requirements_lines: list[str]) -> list[pathlib.Path]:
    """Beside the student copies: the package (without the exports' vendored reveal.js), a
    requirements.txt and a README.md saying how to install and open them. A student who gets only
    OUTDIR installs from PyPI what requirements.txt lists, and the notebooks import the package
    from their own folder. ``requirements_lines``: student_requirements(), found before anything is
    written. Each is written atomically (an older package copy is swapped out)."""
    package, requirements, readme = student_outfit(outdir)
    replace_folder(PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "vendor"))
    write_text_atomically(REQUIREMENTS_HEADER + "\n".join(requirements_lines) + "\n", requirements)
    write_text_atomically(STUDENT_README, readme)
    return [package, requirements, readme]
