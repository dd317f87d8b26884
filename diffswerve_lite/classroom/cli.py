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

A command writes only files it owns: OUTDIR/.diffswerve-lite-export.json records every file the
exports wrote there, with its hash, and a file is replaced only while it is unchanged since. Anything
else in the way (a file of yours, an edited student copy) is refused, named, unless --force; no file
is written through a symbolic link. The plan (write, replace, keep) is printed first; --dry-run stops
there.
"""

from __future__ import annotations

import argparse
import pathlib
import shutil
import sys
from collections.abc import Iterable, Sequence

from .._checks import OneLineParser
from ..saving import outputs_without_widget_views
from . import exports, manifest
from .files import (
    ClassroomError,
    check_outdir,
    check_student_outfit,
    check_targets,
    default_folder,
    execute,
    find_notebooks,
    os_error_line,
    read,
    shown,
    student_copy,
    student_outfit,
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
                cell.outputs = outputs_without_widget_views(cell.outputs)
        try:
            write_atomically(nb, path)
        except OSError as error:
            reason = error.strerror or error
            raise ClassroomError(f"{shown(path)}: could not write ({reason}); the old file is intact") from error
        print(f"refreshed {shown(path)}")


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
           notebooks: pathlib.Path | None = None, with_solutions: bool = False, *, force: bool = False,
           dry_run: bool = False) -> list[pathlib.Path]:
    """Write one file per notebook into ``outdir``: a slide deck, a student copy or a reading page.

    Decks and pages leave the solutions and verdicts out unless ``with_solutions`` (the instructor's
    key); decks come with the pages they link to (the glossary); student copies with the package,
    a requirements.txt and a README.md.

    Only files it owns are written: a file already in OUTDIR is replaced only when the manifest
    (``manifest.MANIFEST``) records it as an export's and it is unchanged since; anything else in
    the way is refused, named, unless ``force``. No file is written through a symbolic link in
    OUTDIR. The plan (what is written, replaced and kept) is printed first; ``dry_run`` stops there.

    Everything is checked before anything is written (the notebooks; OUTDIR against ``notebooks``, and
    against the folders the notebooks are in; no folder in a file's place and no file in a folder's);
    OUTDIR is created only then, and removed again if this call created it and a write fails.

    Parameters
    ----------
    paths : iterable of str or pathlib.Path
        The notebooks.
    outdir : str or pathlib.Path
        The folder written ("" is refused: it is no folder).
    kind : str
        "slides", "student" or "html".
    notebooks : pathlib.Path, optional
        The notebooks folder, which OUTDIR must stay out of.
    with_solutions : bool
        The instructor's key: solutions and verdicts shown, marked (slides and html).
    force : bool
        Replace files in the way that are not an export's, or were changed since (never the running
        package, never through a symbolic link).
    dry_run : bool
        Print the plan and write nothing.

    Returns
    -------
    list of pathlib.Path
        One file per notebook, in the order of paths (those that would be written, for a dry run).

    Raises
    ------
    ValueError
        If kind is not one of ``KINDS``.
    ClassroomError
        If a notebook cannot be read, OUTDIR is refused, or a file or folder is in the way.
    """
    if kind not in KINDS:
        raise ValueError(f"kind: expected one of {KINDS}, got {kind!r}")
    if not str(outdir).strip():
        raise ClassroomError("OUTDIR is empty: name a folder (\".\" for this one)")
    paths = [pathlib.Path(p) for p in paths]
    outdir = pathlib.Path(outdir)
    folders = [pathlib.Path(notebooks)] if notebooks is not None else []
    folders += sorted({p.parent for p in paths} - {f.resolve() for f in folders} - set(folders))
    for folder in folders:
        check_outdir(outdir, folder)
    notebooks_read = [(path, read(path)) for path in paths]
    names = [target_name(path, kind) for path in paths]
    linked = exports.pages_linked_from_decks(notebooks_read) if kind == "slides" else []
    names += [exports.page_name(path, "html") for path, _ in linked]
    if kind == "student":
        check_student_outfit(outdir)
        requirements = student_requirements()  # a missing install is refused before anything is written
        outfit_files = [p.name for p in student_outfit(outdir)[1:]]
        outfit_folders = [student_outfit(outdir)[0].name]
    else:
        exports.mathjax_folder()  # raises now, not after the pages, when MathJax is missing
        outfit_files, outfit_folders = list(exports.ASSET_FILES), list(exports.ASSET_FOLDERS)
        for folder in exports.asset_folders(outdir):
            if folder.exists() and not folder.is_dir() and not folder.is_symlink():
                raise ClassroomError(f"{shown(folder)}: a file is in the place of the folder to write; move it away")
    check_targets(outdir / name for name in names + outfit_files)
    plan = manifest.plan(outdir, names + outfit_files + outfit_folders, force=force)
    for line in plan.lines():
        print(line)
    plan.check()
    if dry_run:
        print("dry run: nothing written")
        return [outdir / name for name in names[:len(paths)]]
    created = None  # the topmost folder this call creates, removed again if a write fails
    if not outdir.exists():
        created = outdir
        while not created.parent.exists():
            created = created.parent
    owned = {name: value for name, value in plan.owned.items() if (outdir / name).exists()}

    def wrote(target: pathlib.Path, note: str = "") -> None:
        owned[target.relative_to(outdir).as_posix()] = manifest.digest(target)
        manifest.record(outdir, owned)  # after each file: a failed run leaves what it wrote owned
        print(f"wrote {shown(target)}{note}")

    try:
        outdir.mkdir(parents=True, exist_ok=True)
        written = []
        for (path, nb), name in zip(notebooks_read, names):
            target = outdir / name
            if kind == "student":
                write_atomically(student_copy(nb), target)
            else:
                exports.write(nb, path, outdir, kind, with_solutions)
            written.append(target)
            wrote(target)
        for path, nb in linked:
            wrote(exports.write(nb, path, outdir, "html", with_solutions), " (linked from the slides)")
        if kind == "student":
            for target in write_student_outfit(outdir, requirements):
                wrote(target)
        else:
            exports.finish(outdir, paths)
            for name in outfit_folders + outfit_files:
                wrote(outdir / name)
    except BaseException:
        if created is not None:
            shutil.rmtree(created, ignore_errors=True)  # only what this call wrote is in it
        raise
    return written


def folder_argument(text: str) -> pathlib.Path:
    """argparse's type for a folder: "" is refused (pathlib would take it for ".").

    Parameters
    ----------
    text : str
        The argument as typed.

    Returns
    -------
    pathlib.Path
        The folder.

    Raises
    ------
    argparse.ArgumentTypeError
        If the text is empty or blank.
    """
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty name is no folder (write . for this one)")
    return pathlib.Path(text)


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
    common.add_argument("--notebooks", type=folder_argument, metavar="DIR",
                        help="folder of the notebooks (default: ./notebooks)")
    parser = OneLineParser(prog="python -m diffswerve_lite.classroom", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    p_refresh = sub.add_parser("refresh", parents=[common], help="re-execute the notebooks in place")
    p_refresh.add_argument("paths", nargs="*", type=pathlib.Path, metavar="NB",
                           help="notebooks to refresh (default: all in the notebooks folder)")
    for kind, text in (("slides", "reveal.js slide decks"), ("student", "student copies without solutions"),
                       ("html", "standalone HTML with outputs")):
        command = sub.add_parser(kind, parents=[common], help=text)
        command.add_argument("outdir", type=folder_argument)
        command.add_argument("--force", action="store_true",
                             help="replace files in OUTDIR that no export wrote there, or that were changed since")
        command.add_argument("--dry-run", action="store_true",
                             help="print what would be written, replaced and kept, and write nothing")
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
                   with_solutions=getattr(args, "with_solutions", False), force=args.force, dry_run=args.dry_run)
    except ClassroomError as error:
        print(f"{parser.prog}: error: {shown(error)}", file=sys.stderr)
        return 1
    except OSError as error:  # a read-only folder, a full disk, ...: the file and the reason
        print(f"{parser.prog}: error: {os_error_line(error)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{parser.prog}: interrupted", file=sys.stderr)
        return 130
    return 0
