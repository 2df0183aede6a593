"""``python -m scanray``."""

import sys

from scanray.cli import entry

sys.exit(entry())
