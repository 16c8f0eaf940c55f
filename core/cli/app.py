"""The ``resect`` top parser, its command groups and :func:`main`.

Every failure the user can cause prints one line on stderr and exits 2; no traceback, no
partial output file.  Each command group is a module with a ``register(subparsers)``
function, listed in :data:`COMMAND_GROUPS`; they share option builders from :mod:`.options`
and none of them imports this module.  Running one command imports only its own group's module
(:data:`COMMANDS`): ``resect solve-batch`` does not pay for the metadata readers' or the
importers' start-up; ``resect --help`` and anything unusual before the command import them all.

:func:`main` checks ``-o`` for every command before it runs (the folder exists, the output
is not a folder and not one of the command's inputs), keeps Python's and numpy's warnings
from the user, and turns anything unexpected into one line, exit 1 (``--debug``: the
traceback).
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import sys
import traceback
import warnings

from ..atomic import check_writable, refuse_overwrite
from ..errors import ResectError
from ..i18n import language, language_from_environment, set_language, translate_message
from ..version import __version__
from .options import input_paths

# the command group modules, in the order ``resect --help`` lists them, and their commands
COMMAND_GROUPS = (
    "solve_command",  # solve
    "exchange_commands",  # import photomodeler|dbat, odm split|write|solve
    "metadata_commands",  # write-metadata, read-metadata, export
    "batch_command",  # solve-batch
    "pose_use_commands",  # project, monoplot, footprint, ortho
)
COMMANDS = {"solve": "solve_command", "import": "exchange_commands", "odm": "exchange_commands",
            "write-metadata": "metadata_commands", "read-metadata": "metadata_commands",
            "export": "metadata_commands", "solve-batch": "batch_command", "project": "pose_use_commands",
            "monoplot": "pose_use_commands", "footprint": "pose_use_commands", "ortho": "pose_use_commands"}


class _Parser(argparse.ArgumentParser):
    """argparse that exits 2 with one line (its default already uses 2, but prints usage)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser(groups=COMMAND_GROUPS) -> argparse.ArgumentParser:
    """The ``resect`` parser with every command group's subcommands.

    Parameters
    ----------
    groups : sequence of str, optional
        The command group modules to register (names in :data:`COMMAND_GROUPS`); default all.

    Returns
    -------
    argparse.ArgumentParser
        Parsing sets ``handler``, the function that runs the chosen command; a parse error
        exits 2 with one line on stderr.
    """
    parser = _Parser(prog="resect", description="Exterior orientation of a single image from ground "
                     "control points (pyramid method + collinearity adjustment).")
    parser.add_argument("--version", action="version", version=f"resect {__version__}")
    parser.add_argument("--debug", action="store_true", help=_DEBUG_HELP)
    parser.add_argument("--lang", metavar="CODE", help="the language of the text report and of the messages "
                        "(zh_CN, or en); default from RESECT_LANG, LANGUAGE, LC_ALL or LANG. The report JSON "
                        "is never translated")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for group in groups:
        importlib.import_module(f".{group}", __package__).register(sub)
    _add_debug(parser)
    return parser


_DEBUG_HELP = "on an internal error, show the traceback (and Python's, numpy's and GDAL's own warnings)"


def _add_debug(parser):
    """``--debug`` after any (sub)command too; unset there, so the top-level one stands."""
    for action in parser._actions:  # argparse keeps the subcommands' parsers only here
        if isinstance(action, argparse._SubParsersAction):
            for child in set(action.choices.values()):
                if "--debug" not in child._option_string_actions:
                    child.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                                       help=_DEBUG_HELP)
                _add_debug(child)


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
        1 on an internal error (one line ``resect: internal error: …``; the traceback with
        ``--debug``), 130 when interrupted.  A bad command line exits 2 from the parser itself.
    """
    if argv is None:
        argv = sys.argv[1:]
    group = COMMANDS.get(_command_of(argv))
    parser = build_parser((group,) if group else COMMAND_GROUPS)
    args = parser.parse_args(argv)
    debug = bool(getattr(args, "debug", False))
    before = language()
    set_language(getattr(args, "lang", None) or language_from_environment())
    try:
        with warnings.catch_warnings():
            if not debug:  # the user reads the tool's own lines (numpy's overflow, pyproj's notes)
                warnings.simplefilter("ignore")
            _check_output(args)
            # the console script's own process (run()), not a host's (a test, Processing): a
            # command may tune it for itself (solve-batch readies numba without scipy)
            args.own_process = _START_UP["own_process"]
            _end_start_up()
            return int(args.handler(args) or 0)
    except ResectError as exc:
        # the "resect: error:" prefix stays as it is for scripts; the sentence is translated
        print(f"resect: error: {translate_message(_one_line(exc))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("resect: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # resect … | head: the reader has gone, nothing to say
        _silence_stdout()
        return 1
    except Exception as exc:  # noqa: BLE001 - the last net: never a traceback without --debug
        if debug:
            traceback.print_exc()
        else:
            print(f"resect: internal error: {type(exc).__name__}: {_one_line(exc)} "
                  "(run with --debug for details)", file=sys.stderr)
        return 1
    finally:  # main() runs in-process too (tests, Processing): leave the language as it was
        set_language(before)


# set by run(): the process is the console script's; its garbage collector is off until the
# command's handler starts
_START_UP = {"own_process": False, "gc_off": False}


def run() -> None:
    """The ``resect`` console script (and ``python -m resect``): :func:`main`, then the exit.

    The garbage collector is off while the process starts (the imports make objects that live
    as long as it does: its collections there walked them again and again, ≈ 0.1 s of CPU), and
    those objects are frozen out of it when the command starts (:func:`gc.freeze`; it collects
    what the command makes). Before the exit everything is frozen: the shutdown's collections
    would walk all the objects numba and numpy made — 0.1–0.3 s of a 100,000-image
    ``solve-batch`` — to free memory the process gives back anyway. (Not in :func:`main`, which
    tests and Processing run in their own long-lived process.)
    """
    gc.disable()
    _START_UP["own_process"] = _START_UP["gc_off"] = True
    try:
        code = main()
    finally:
        _end_start_up()
    gc.freeze()
    sys.exit(code)


def _end_start_up():
    if _START_UP["gc_off"]:
        _START_UP["gc_off"] = False
        gc.freeze()
        gc.enable()


def _command_of(argv):
    """The command argv runs, or None when anything but ``--debug`` and ``--lang CODE`` comes
    before it (``--help``, ``--version``, an abbreviation: the parser with every group decides)."""
    k = 0
    while k < len(argv):
        tok = argv[k]
        if tok == "--debug" or tok.startswith("--lang="):
            k += 1
        elif tok == "--lang":
            k += 2
        else:
            return None if tok.startswith("-") else tok
    return None


def _check_output(args):
    """``-o FILE``: its folder exists, it is not a folder and not one of the command's inputs.
    Commands writing into an ``-o DIR`` (``output_folder``) check each file they write."""
    output = getattr(args, "output", None)
    if not output or getattr(args, "output_folder", False):
        return
    check_writable(output)
    refuse_overwrite(output, input_paths(args))


def _one_line(exc, limit: int = 500) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _silence_stdout():
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
