"""``python -m viewer``: the same command line as ``glinterp`` (``view`` by default)."""

import sys

from .cli import main

sys.exit(main())
