"""``python -m resect.core.cli``: the command line, as ``resect`` and ``python -m resect`` run it."""

import sys

from .app import main

if __name__ == "__main__":
    sys.exit(main())
