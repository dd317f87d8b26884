"""Notebook tools: python -m diffswerve_lite.classroom COMMAND

  refresh          re-execute every notebook in notebooks/ in place (stored outputs, counts 1..N)
"""

from __future__ import annotations

import argparse
import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parent.parent
NOTEBOOKS = REPO / "notebooks"
CELL_TIMEOUT = 120  # seconds, as nbval's --nbval-cell-timeout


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
        nb.metadata.pop("widgets", None)  # widget state changes every run and is not needed
        nbformat.write(nb, path)
        print(f"refreshed {path.relative_to(REPO) if path.is_relative_to(REPO) else path}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m diffswerve_lite.classroom",
                                     description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p_refresh = sub.add_parser("refresh", help="re-execute the notebooks in place")
    p_refresh.add_argument("notebooks", nargs="*", type=pathlib.Path,
                           help="notebooks to refresh (default: all in notebooks/)")
    args = parser.parse_args(argv)
    if args.command == "refresh":
        refresh([p.resolve() for p in args.notebooks] or notebook_paths())
    return 0


if __name__ == "__main__":
    sys.exit(main())
