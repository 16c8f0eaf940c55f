"""The ``resect`` top parser, its command groups and :func:`main`.

Every failure the user can cause prints one line on stderr and exits 2; no traceback, no
partial output file.  Each command group is a module with a ``register(subparsers)``
function, listed in :data:`COMMAND_GROUPS`; they share option builders from :mod:`.options`
and none of them imports this module.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import ResectError
from ..version import __version__
from . import batch_command, exchange_commands, metadata_commands, solve_command

# in the order ``resect --help`` lists them
COMMAND_GROUPS = (
    solve_command,  # solve
    exchange_commands,  # import photomodeler|dbat, odm split|write|solve
    metadata_commands,  # write-metadata, read-metadata, export
    batch_command,  # solve-batch
)


class _Parser(argparse.ArgumentParser):
    """argparse that exits 2 with one line (its default already uses 2, but prints usage)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The ``resect`` parser with every command group's subcommands.

    Returns
    -------
    argparse.ArgumentParser
        Parsing sets ``handler``, the function that runs the chosen command; a parse error
        exits 2 with one line on stderr.
    """
    parser = _Parser(prog="resect", description="Exterior orientation of a single image from ground "
                     "control points (pyramid method + collinearity adjustment).")
    parser.add_argument("--version", action="version", version=f"resect {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for group in COMMAND_GROUPS:
        group.register(sub)
    return parser


def main(argv=None) -> int:
    """Run the ``resect`` command line.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit code: 0 on success, 2 on bad input (one line ``resect: error: …`` on stderr),
        130 when interrupted.  A bad command line exits 2 from the parser itself.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except ResectError as exc:
        print(f"resect: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("resect: interrupted", file=sys.stderr)
        return 130
