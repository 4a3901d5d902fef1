"""``python -m poe2dh.cli``: the command line."""

import sys

from poe2dh.cli import main

sys.exit(main())
