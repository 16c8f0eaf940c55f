"""``python -m resect``: the core command line."""

from .core.cli import run

if __name__ == "__main__":
    run()
