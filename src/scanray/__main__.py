"""``python -m scanray``."""

import sys

from scanray.cli import console

sys.exit(console())
