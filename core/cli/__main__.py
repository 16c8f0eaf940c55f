"""``python -m resect.core.cli``: the command line, as ``resect`` and ``python -m resect`` run it."""

from .app import run

if __name__ == "__main__":
    run()
