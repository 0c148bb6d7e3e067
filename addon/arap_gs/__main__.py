"""``python3 -m arap_gs``: the command-line interface (see arap_gs.cli)."""

import sys

from .cli import main

sys.exit(main())
