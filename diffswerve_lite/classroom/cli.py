"""The instructor's commands: python -m diffswerve_lite.classroom COMMAND [--notebooks DIR]

  refresh [NB...]  re-execute notebooks in place (stored outputs, counts 1..N), each written atomically
  slides OUTDIR    one reveal.js slide deck (HTML) per notebook; setup and solution cells skipped
  student OUTDIR   student copies: no cells tagged "solution", no outputs; each runs top to bottom
  html OUTDIR      every notebook, with its stored outputs, as standalone HTML for reading

The notebooks are those in --notebooks DIR, by default ./notebooks in the working directory. An OUTDIR
that is, contains or is inside that folder is refused. Every file is written atomically; a refused
command writes nothing and leaves no OUTDIR behind.
"""

from __future__ import annotations

import argparse
import pathlib
import shutil
import sys

from . import exports
from .files import (
    WIDGET_VIEW,
    ClassroomError,
    check_outdir,
    check_targets,
    default_folder,
    execute,
    find_notebooks,
    os_error_line,
    read,
    student_copy,
    write_atomically,
)

KINDS = ("slides", "student", "html")


def refresh(paths) -> None:
    """Re-execute each notebook and store it in place (atomically), without widget views."""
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
    return path.name if kind == "student" else exports.page_name(path, kind)


def export(paths, outdir: pathlib.Path, kind: str, notebooks: pathlib.Path | None = None) -> list[pathlib.Path]:
    """Write one file per notebook into ``outdir``: kind is "slides", "student" or "html".

    Everything is checked before anything is written (the notebooks; OUTDIR against ``notebooks``, and
    against the folders the notebooks are in; no folder in a file's place and no file in a folder's);
    OUTDIR is created only then, and removed again if this call created it and a write fails."""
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
    if kind != "student":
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
                exports.write(nb, path, outdir, kind)
            written.append(target)
            print(f"wrote {target}")
        if kind != "student":
            print(f"wrote {exports.finish(outdir, paths)}")
    except BaseException:
        if created is not None:
            shutil.rmtree(created, ignore_errors=True)  # only what this call wrote is in it
        raise
    return written


class OneLineParser(argparse.ArgumentParser):
    """argparse, with its errors on one line (no usage block) as for every other mistake."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def main(argv=None) -> int:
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
        sub.add_parser(kind, parents=[common], help=text).add_argument("outdir", type=pathlib.Path)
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
            export(paths, args.outdir, args.command, notebooks=folder)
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
