"""``python -m poe2dh``: the command line."""

from poe2dh.cli import main

raise SystemExit(main())
