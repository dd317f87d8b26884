"""Notebook tools: python -m diffswerve_lite.classroom COMMAND

  refresh [NB...]  re-execute the notebooks in notebooks/ in place (stored outputs, counts 1..N)
  slides OUTDIR    one reveal.js slide deck (HTML) per notebook; setup and solution cells skipped
  student OUTDIR   student copies: no cells tagged "solution", no outputs; each runs top to bottom
  html OUTDIR      every notebook, with its stored outputs, as standalone HTML for reading
"""

from __future__ import annotations

import argparse
import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parent.parent
NOTEBOOKS = REPO / "notebooks"
CELL_TIMEOUT = 120  # seconds, as nbval's --nbval-cell-timeout
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def notebook_paths(folder: pathlib.Path = NOTEBOOKS) -> list[pathlib.Path]:
    """The teaching notebooks, in paper order (their file names start with the number)."""
    return sorted(p for p in folder.glob("*.ipynb") if not p.name.startswith("."))


def execute(nb, cwd: pathlib.Path):
    """Run a notebook top to bottom in a fresh python3 kernel, without timing metadata."""
    from nbclient import NotebookClient
    NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3", record_timing=False,
                   resources={"metadata": {"path": str(cwd)}}).execute()
    return nb


def refresh(paths) -> None:
    import nbformat
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        execute(nb, path.parent)
        # Widgets only live in a running kernel: their stored view (a random model id) would
        # change every run and show "model not found" when opened. Keep the text outputs.
        nb.metadata.pop("widgets", None)
        for cell in nb.cells:
            if cell.cell_type == "code":
                cell.outputs = [o for o in cell.outputs if WIDGET_VIEW not in o.get("data", {})]
        nbformat.write(nb, path)
        print(f"refreshed {path.relative_to(REPO) if path.is_relative_to(REPO) else path}")


def student_copy(nb):
    """A copy without the cells tagged ``solution`` and without outputs, ready to hand out."""
    import copy
    nb = copy.deepcopy(nb)
    nb.cells = [c for c in nb.cells if "solution" not in c.get("metadata", {}).get("tags", [])]
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return nb


def export(paths, outdir: pathlib.Path, kind: str) -> list[pathlib.Path]:
    """Write one file per notebook into ``outdir``: kind is "slides", "student" or "html"."""
    import nbformat
    from . import exports
    outdir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        if kind == "student":
            target = outdir / path.name
            nbformat.write(student_copy(nb), target)
        else:
            target = exports.write(nb, path, outdir, kind)
        written.append(target)
        print(f"wrote {target}")
    if kind != "student":
        print(f"wrote {exports.finish(outdir, paths)}")
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m diffswerve_lite.classroom",
                                     description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p_refresh = sub.add_parser("refresh", help="re-execute the notebooks in place")
    p_refresh.add_argument("notebooks", nargs="*", type=pathlib.Path,
                           help="notebooks to refresh (default: all in notebooks/)")
    for kind, text in (("slides", "reveal.js slide decks"), ("student", "student copies without solutions"),
                       ("html", "standalone HTML with outputs")):
        sub.add_parser(kind, help=text).add_argument("outdir", type=pathlib.Path)
    args = parser.parse_args(argv)
    if args.command == "refresh":
        refresh([p.resolve() for p in args.notebooks] or notebook_paths())
    else:
        export(notebook_paths(), args.outdir, args.command)
    return 0


if __name__ == "__main__":
    sys.exit(main())
