"""The ``resect`` command line: a thin adapter over the core API.

Every failure the user can cause prints one line on stderr and exits 2; no traceback, no
partial output file.  Subcommands of other modules join through their ``register`` function.
"""

from __future__ import annotations

import argparse
import sys

from .atomic import write_text_atomic
from .camera import Camera, Distortion
from .control import read_csv
from .errors import ResectError
from .priors import Prior
from .report import to_json, to_text
from .robust import DEFAULT_CONFIDENCE, DEFAULT_MAX_ITERATIONS
from .rotation import CONVENTIONS, UNITS
from .snooping import SNOOP_MODES
from .solver import METHODS, solve
from .version import __version__

FRAMES = ("local", "grid")  # frames.FRAMES, repeated so that the parser does not import pyproj


class _Parser(argparse.ArgumentParser):
    """argparse that exits 2 with one line (its default already uses 2, but prints usage)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_camera_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("camera (a camera JSON and/or single values, which override it)")
    g.add_argument("--camera", metavar="CAMERA.json", help="camera JSON (DESIGN.md format)")
    g.add_argument("--focal-length", type=float, metavar="MM")
    g.add_argument("--principal-point", type=float, nargs=2, metavar=("X0", "Y0"), help="mm")
    g.add_argument("--pixel-size", type=float, nargs="+", metavar="MM", help="px [py] in mm")
    g.add_argument("--image-size", type=int, nargs=2, metavar=("WIDTH", "HEIGHT"), help="pixels")


def camera_from_args(args) -> Camera:
    data = {}
    if args.camera:
        data = Camera.from_json(args.camera).to_dict()
    if args.focal_length is not None:
        data["focal_length"] = args.focal_length
    if args.principal_point is not None:
        data["principal_point"] = list(args.principal_point)
    if args.pixel_size is not None:
        ps = args.pixel_size
        if len(ps) > 2:
            raise ResectError("--pixel-size: give one or two values (mm)", field="pixel_size")
        data["pixel_size"] = [ps[0], ps[-1]]
    if args.image_size is not None:
        data["width"], data["height"] = args.image_size
    if "focal_length" not in data:
        raise ResectError("camera: give --camera CAMERA.json or --focal-length", field="focal_length")
    data.setdefault("distortion", Distortion().__dict__)
    return Camera.from_dict(data, source=args.camera or "camera options")


def add_angle_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--angles", choices=CONVENTIONS, default="pok",
                   help="angle convention: pok = φ-ω-κ (default, the paper's), opk = ω-φ-κ (PATB, Pix4D)")
    p.add_argument("--angle-unit", choices=UNITS, default="deg", help="default deg")


def add_crs_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("coordinate reference system of the control (X, Y, Z easting/longitude first)")
    g.add_argument("--crs", metavar="CRS", help="EPSG code (4547, EPSG:32632+5773), WKT, PROJ string or a "
                   ".prj file; without it X, Y, Z are plain Cartesian coordinates")
    g.add_argument("--frame", choices=FRAMES, default=None,
                   help="with --crs: local (default) solves in a topocentric East-North-Up frame at the "
                        "control centroid; grid solves in the map coordinates (the classical "
                        "approximation, warned about when it exceeds the result's σ)")


def add_check_options(p: argparse.ArgumentParser) -> None:
    """Robust mode, data snooping, a-priori σ and fixed / a-priori elements (issue 4)."""
    g = p.add_argument_group("gross errors, weights and known elements")
    g.add_argument("--robust", action="store_true",
                   help="RANSAC with the P3P solver first: outliers are named and left out")
    g.add_argument("--ransac-threshold", metavar="T[px|mm]",
                   help="image residual above which a point is an outlier; a bare number is in the "
                        "unit of the GCP file's image coordinates (default 3.72 σ0 a priori)")
    g.add_argument("--ransac-confidence", type=float, default=DEFAULT_CONFIDENCE, metavar="P",
                   help=f"probability of drawing one outlier-free triple (default {DEFAULT_CONFIDENCE})")
    g.add_argument("--ransac-iterations", type=int, default=DEFAULT_MAX_ITERATIONS, metavar="N",
                   help=f"most triples drawn (default {DEFAULT_MAX_ITERATIONS})")
    g.add_argument("--seed", type=int, metavar="N", help="random seed: reproducible robust runs")
    g.add_argument("--snoop", choices=SNOOP_MODES, default="flag",
                   help="Baarda's data snooping after the adjustment: flag (default) names the "
                        "suspect point, iterate removes it and solves again, off")
    g.add_argument("--image-sigma", type=float, metavar="MM",
                   help="a-priori image σ (mm) for points without sx, sy (default 1 px, or 0.01 mm)")
    g.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                   help="hold an element fixed: Xs, Ys, Zs (m) or an angle of --angles in --angle-unit")
    g.add_argument("--prior", action="append", default=[], metavar="NAME=VALUE,SIGMA",
                   help="an element observed a priori with its σ (e.g. a GNSS centre: Zs=1520.3,0.05)")


def check_options(args) -> dict:
    """The keyword options of :func:`solve` from :func:`add_check_options`' arguments."""
    items = {}
    for flag, specs in (("--fix", args.fix), ("--prior", args.prior)):
        for spec in specs:
            name, _, rest = spec.partition("=")
            parts = rest.split(",")
            try:
                numbers = [float(x) for x in parts]
            except ValueError:
                numbers = []
            if not name.strip() or len(numbers) != (1 if flag == "--fix" else 2):
                raise ResectError(f"{flag} {spec!r}: expected "
                                  f"{'NAME=VALUE' if flag == '--fix' else 'NAME=VALUE,SIGMA'}", field=flag)
            items[name.strip()] = (numbers[0], 0.0) if flag == "--fix" else tuple(numbers)
    return {"robust": args.robust, "ransac_threshold": args.ransac_threshold,
            "ransac_confidence": args.ransac_confidence, "ransac_iterations": args.ransac_iterations,
            "seed": args.seed, "snoop": args.snoop, "image_sigma": args.image_sigma,
            "prior": Prior.from_mapping(items, args.angles, args.angle_unit)}


def _solve_command(args) -> int:
    points = read_csv(args.gcps)
    camera = camera_from_args(args)
    result = solve(points, camera, method=args.method, crs=args.crs, frame=args.frame,
                   **check_options(args))
    text = (to_json(result, args.angles, args.angle_unit) if args.format == "json"
            else to_text(result, args.angles, args.angle_unit))
    if args.output:
        write_text_atomic(args.output, text)
    else:
        sys.stdout.write(text)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="resect", description="Exterior orientation of a single image from ground "
                     "control points (pyramid method + collinearity adjustment).")
    parser.add_argument("--version", action="version", version=f"resect {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    p = sub.add_parser("solve", help="solve one image's exterior orientation")
    p.add_argument("gcps", metavar="GCPS.csv", help="control points (DESIGN.md's GCP CSV)")
    add_camera_options(p)
    p.add_argument("--method", choices=METHODS, default="auto",
                   help="auto (default): adjustment from the pyramid seed, both reported; "
                        "pyramid: the paper's method alone; collinearity: the adjustment alone")
    add_angle_options(p)
    add_crs_options(p)
    add_check_options(p)
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("-o", "--output", metavar="FILE", help="write the report here (atomically)")
    p.set_defaults(handler=_solve_command)
    for register in _registered():
        register(sub)
    return parser


def _registered():
    """The ``register(subparsers)`` functions of the other command modules."""
    from . import batch_commands, import_commands  # resect solve-batch; resect import …, resect odm …
    from .metadata import commands as metadata_commands  # write-metadata, read-metadata, export

    return [import_commands.register, metadata_commands.register, batch_commands.register]


def main(argv=None) -> int:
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


if __name__ == "__main__":
    sys.exit(main())
