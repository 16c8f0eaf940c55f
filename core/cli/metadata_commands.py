"""``resect write-metadata``, ``resect read-metadata`` and ``resect export``.

Thin adapters over :func:`.metadata.write_metadata`, :func:`.metadata.read_metadata` and
:func:`.metadata.export`; every handler returns an exit code, and bad input reaches the user
as one line (exit 2) through :func:`.app.main`'s ResectError handling.  GDAL is imported
by those functions when they run, so building the parser does not load it.
"""

from __future__ import annotations

import functools
import json
import sys

from ..i18n import N_, translate_message
from ..metadata import FORMATS, PARTS, export, read_metadata, to_text, write_metadata
from ..metadata.image import gdal_messages


def _gdal_after(handler):
    """Run a command with GDAL's messages collected (:func:`.metadata.image.gdal_messages`):
    nothing of GDAL's reaches stderr before or instead of the tool's own line.  After a success
    each distinct message follows as a ``resect: note: GDAL: …`` line; a failure is the error's
    one line alone.  With ``--debug`` GDAL prints as it likes."""

    @functools.wraps(handler)
    def run(args):
        if getattr(args, "debug", False):
            return handler(args)
        with gdal_messages() as messages:
            code = handler(args)
        for text in dict.fromkeys(messages):
            print(f"resect: note: GDAL: {text}", file=sys.stderr)
        return code

    return run


@_gdal_after
def _write(args) -> int:
    summary = write_metadata(args.image, args.report, backup=args.backup, only=args.only)
    if args.format == "json":
        sys.stdout.write(json.dumps(summary, indent=2, ensure_ascii=False) + "\n")
        return 0
    for w in summary["written"]:
        extra = f" [{', '.join(w['namespaces'])}]" if w.get("namespaces") else ""
        print(translate_message(N_("wrote {part}: {where}").format(part=w["part"], where=w["where"])) + extra)
    for s in summary["skipped"]:
        print(translate_message(N_("skipped {part}: {why}").format(part=s["part"], why=s["why"])))
    for n in summary["notes"]:
        print(translate_message(N_("note: {note}").format(note=n)))
    if summary.get("backup"):
        print(translate_message(N_("backup: {path}").format(path=summary["backup"])))
    return 0


@_gdal_after
def _read(args) -> int:
    result = read_metadata(args.image)
    if args.format == "json":
        sys.stdout.write(json.dumps(result, indent=2, ensure_ascii=False) + "\n")
    else:
        sys.stdout.write(to_text(result, problems=False) + "\n")
    for problem in result["problems"]:  # what was there but ignored, and why: one line each
        print(f"resect: warning: {translate_message(problem)}", file=sys.stderr)
    return 0


@_gdal_after
def _export(args) -> int:
    notes = []
    text = export(args.reports, args.to, args.output, angles=args.angles, notes=notes)
    if args.output is None:
        sys.stdout.write(text)
    else:
        n = len(args.reports)
        wrote = N_("wrote {to}: {output} ({n} images)") if n > 1 else N_("wrote {to}: {output} ({n} image)")
        print(translate_message(wrote.format(to=args.to, output=args.output, n=n)))
    for note in notes:  # on stderr: standard output may be the export itself
        print(f"resect: note: {translate_message(note)}", file=sys.stderr)
    return 0


def register(subparsers) -> None:
    """Add ``write-metadata``, ``read-metadata`` and ``export`` to the ``resect`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The top parser's subcommands.
    """
    p = subparsers.add_parser(
        "write-metadata", help="write a report's exterior orientation into the image's metadata (lossless)",
        description="GDAL domain EXTERIOR_ORIENTATION (GeoTIFF: in the file; others: IMAGE.aux.xml), "
                    "XMP (Resect namespace and Pix4D Camera:), EXIF GPS; pixels are never re-encoded and "
                    "every file is replaced atomically.")
    p.add_argument("image", metavar="IMAGE")
    p.add_argument("report", metavar="REPORT.json", help="a report from resect solve --format json")
    p.add_argument("--backup", action="store_true", help="keep the original as IMAGE.orig (once)")
    p.add_argument("--only", metavar="PARTS", help=f"comma-separated subset of {','.join(PARTS)}")
    p.add_argument("--format", choices=("text", "json"), default="text", help="how to print the summary")
    p.set_defaults(handler=_write)

    p = subparsers.add_parser(
        "read-metadata",
        help="read the exterior orientation (Resect's, or a drone's approximate one) from an image")
    p.add_argument("image", metavar="IMAGE")
    p.add_argument("--format", choices=("json", "text"), default="text",
                   help="text (default): a summary to read; json: everything read — the exact "
                        "result, each copy by its source, the approximations, the problems")
    p.set_defaults(handler=_read)

    p = subparsers.add_parser(
        "export", help="export reports (one per image) for OpenDroneMap, Metashape, GeoPose or STAC")
    p.add_argument("reports", metavar="REPORT.json", nargs="+")
    p.add_argument("--to", choices=FORMATS, required=True)
    p.add_argument("-o", "--output", metavar="FILE", help="write here (atomically); default: standard output")
    p.add_argument("--angles", choices=("opk", "ypr"), default=None,
                   help="metashape only: omega/phi/kappa (default) or yaw/pitch/roll")
    p.set_defaults(handler=_export)
