"""The instructor's tools: ``python -m diffswerve_lite.classroom refresh|slides|student|html``.

- ``files``: find, read, run and write notebooks atomically; ``ClassroomError``, the one error type;
- ``exports``: self-contained reveal.js decks and reading pages (reveal.js in ``vendor/``);
- ``cli``: the commands (``refresh``, ``export``, ``main``).

Imports go one way, cli -> exports -> files; nbformat, nbclient and nbconvert load on first use.
"""

from .cli import export, main, refresh
from .files import (
    WIDGET_VIEW,
    ClassroomError,
    default_folder,
    execute,
    find_notebooks,
    notebook_paths,
    read,
    student_copy,
    write_atomically,
)

__all__ = ["ClassroomError", "default_folder", "execute", "export", "find_notebooks", "main", "notebook_paths",
           "read", "refresh", "student_copy", "WIDGET_VIEW", "write_atomically"]
