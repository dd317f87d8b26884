"""``python -m diffswerve_lite.sysid``: see ``diffswerve_lite.sysid.cli.main``."""

import sys

from .cli import main

sys.exit(main())
