"""python -m diffswerve_lite.classroom: the instructor's commands (see cli.py)."""

import sys

from .cli import main

sys.exit(main())
