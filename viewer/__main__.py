"""``python -m glinterp.viewer``: the same command line as ``glinterp`` (``view`` by default)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
