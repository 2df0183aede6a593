"""``python -m scanray``."""

import sys

from scanray.cli import main

sys.exit(main())
