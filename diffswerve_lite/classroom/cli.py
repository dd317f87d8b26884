"""The instructor's commands: python -m diffswerve_lite.classroom COMMAND [--notebooks DIR]

  refresh [NB...]  re-execute notebooks in place (stored outputs, counts 1..N), each written atomically
  slides OUTDIR    one reveal.js slide deck (HTML) per notebook; setup and solution cells skipped
  student OUTDIR   student copies: no cells tagged "solution", no outputs; each runs top to bottom;
                   with the package and a requirements.txt, so that OUTDIR alone is enough
  html OUTDIR      every notebook, with its stored outputs, as standalone HTML for reading

slides and html show no solution and no checker verdict; with --with-solutions they make the
instructor's key instead (solutions and verdicts shown, marked). Decks come with the pages they
link to (the glossary).

The notebooks are those in --notebooks DIR, by default ./notebooks in the working directory. An OUTDIR
that is, contains or is inside that folder is refused. Every file is written atomically; a refused
command writes nothing and leaves no OUTDIR behind.
"""

from __future__ import annotations

import argparse
import pathlib
import shutil
import sys
from collections.abc import Iterable, Sequence
from typing import NoReturn

from . import exports
from .files import (
    WIDGET_VIEW,
    ClassroomError,
    check_outdir,
    check_student_outfit,
    check_targets,
    default_folder,
    execute,
    find_notebooks,
    os_error_line,
    read,
    student_copy,
    student_requirements,
    write_atomically,
    write_student_outfit,
)

KINDS = ("slides", "student", "html")


def refresh(paths: Iterable[str | pathlib.Path]) -> None:
    """Re-execute each notebook and store it in place (atomically), without widget views.

    Every file is read (checked) before the first run; each prints "refreshed <path>".

    Parameters
    ----------
    paths : iterable of str or pathlib.Path
        The notebooks.

    Raises
    ------
    ClassroomError
        If a notebook cannot be read, fails, or cannot be written (the old file is then intact).
    """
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
        print(f"refreshed {path}")


def target_name(path: pathlib.Path, kind: str) -> str:
    """The file name a notebook is exported to.

    Parameters
    ----------
    path : pathlib.Path
        The notebook.
    kind : str
        "slides", "student" or "html".

    Returns
    -------
    str
        The notebook's own name for a student copy, else ``exports.page_name``.
    """
    return path.name if kind == "student" else exports.page_name(path, kind)


def export(paths: Iterable[str | pathlib.Path], outdir: str | pathlib.Path, kind: str,
           notebooks: pathlib.Path | None = None, with_solutions: bool = False) -> list[pathlib.Path]:
    """Write one file per notebook into ``outdir``: a slide deck, a student copy or a reading page.

    Decks and pages leave the solutions and verdicts out unless ``with_solutions`` (the instructor's
    key); decks come with the pages they link to (the glossary); student copies with the package,
    a requirements.txt and a README.md (never replacing files that are not an earlier outfit's).

    Everything is checked before anything is written (the notebooks; OUTDIR against ``notebooks``, and
    against the folders the notebooks are in; no folder in a file's place and no file in a folder's);
    OUTDIR is created only then, and removed again if this call created it and a write fails.

    Parameters
    ----------
    paths : iterable of str or pathlib.Path
        The notebooks.
    outdir : str or pathlib.Path
        The folder written.
    kind : str
        "slides", "student" or "html".
    notebooks : pathlib.Path, optional
        The notebooks folder, which OUTDIR must stay out of.
    with_solutions : bool
        The instructor's key: solutions and verdicts shown, marked (slides and html).

    Returns
    -------
    list of pathlib.Path
        One file per notebook, in the order of paths.

    Raises
    ------
    ValueError
        If kind is not one of ``KINDS``.
    ClassroomError
        If a notebook cannot be read, OUTDIR is refused, or a file or folder is in the way.
    """
    if kind not in KINDS:
        raise ValueError(f"kind: expected one of {KINDS}, got {kind!r}")
    paths = [pathlib.Path(p) for p in paths]
    outdir = pathlib.Path(outdir)
    folders = [pathlib.Path(notebooks)] if notebooks is not None else []
    folders += sorted({p.parent for p in paths} - {f.resolve() for f in folders} - set(folders))
    for folder in folders:
        check_outdir(outdir, folder)
    notebooks_read = [(path, read(path)) for path in paths]
    targets = [outdir / target_name(path, kind) for path in paths]
    linked = exports.pages_linked_from_decks(notebooks_read) if kind == "slides" else []
    targets += [outdir / exports.page_name(path, "html") for path, _ in linked]
    if kind == "student":
        check_student_outfit(outdir)
        requirements = student_requirements()  # a missing install is refused before anything is written
    else:
        exports.mathjax_folder()  # raises now, not after the pages, when MathJax is missing
        targets += exports.asset_targets(outdir)
        for folder in exports.asset_folders(outdir):
            if folder.exists() and not folder.is_dir():
                raise ClassroomError(f"{folder}: a file is in the place of the folder to write; move it away")
    check_targets(targets)
    created = None  # the topmost folder this call creates, removed again if a write fails
    if not outdir.exists():
        created = outdir
        while not created.parent.exists():
            created = created.parent
    try:
        outdir.mkdir(parents=True, exist_ok=True)
        written = []
        for (path, nb), target in zip(notebooks_read, targets):
            if kind == "student":
                write_atomically(student_copy(nb), target)
            else:
                exports.write(nb, path, outdir, kind, with_solutions)
            written.append(target)
            print(f"wrote {target}")
        for path, nb in linked:
            print(f"wrote {exports.write(nb, path, outdir, 'html', with_solutions)} (linked from the slides)")
        if kind == "student":
            for target in write_student_outfit(outdir, requirements):
                print(f"wrote {target}")
        else:
            print(f"wrote {exports.finish(outdir, paths)}")
    except BaseException:
        if created is not None:
            shutil.rmtree(created, ignore_errors=True)  # only what this call wrote is in it
        raise
    return written


class OneLineParser(argparse.ArgumentParser):
    """argparse, with its errors on one line (no usage block) as for every other mistake."""

    def error(self, message: str) -> NoReturn:
        """Exit with status 2 and the message on one line.

        Parameters
        ----------
        message : str
            argparse's message.
        """
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def main(argv: Sequence[str] | None = None) -> int:
    """The command line (see the module docstring): a mistake is one line on stderr.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments; ``sys.argv[1:]`` when None.

    Returns
    -------
    int
        The exit status: 0, 1 (an error), 2 (a usage mistake, from argparse) or 130 (interrupted).
    """
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--notebooks", type=pathlib.Path, metavar="DIR",
                        help="folder of the notebooks (default: ./notebooks)")
    parser = OneLineParser(prog="python -m diffswerve_lite.classroom", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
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
        folder = args.notebooks if args.notebooks is not None else default_folder()
        paths = find_notebooks(folder)
        if args.command == "refresh":
            refresh(paths)
        else:
            export(paths, args.outdir, args.command, notebooks=folder,
                   with_solutions=getattr(args, "with_solutions", False))
    except ClassroomError as error:
        print(f"{parser.prog}: error: {error}", file=sys.stderr)
        return 1
    except OSError as error:  # a read-only folder, a full disk, ...: the file and the reason
        print(f"{parser.prog}: error: {os_error_line(error)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{parser.prog}: interrupted", file=sys.stderr)
        return 130
    return 0
