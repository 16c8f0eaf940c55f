"""Option groups several ``resect`` commands share, and what they turn into.

A leaf of the command-line package: the command modules import it, it imports none of them.
"""

from __future__ import annotations

import argparse
import os

from ..camera import Camera
from ..errors import ResectError
from ..i18n import N_
from ..priors import Prior
from ..robust import DEFAULT_CONFIDENCE, DEFAULT_MAX_ITERATIONS
from ..rotation import CONVENTIONS, UNITS
from ..snooping import SNOOP_MODES

FRAMES = ("local", "grid")  # ground_frame.FRAMES, repeated so that the parser does not import pyproj


def add_camera_options(p: argparse.ArgumentParser) -> None:
    """Add ``--camera`` and the single camera values, read back by :func:`camera_from_options`.

    Parameters
    ----------
    p : argparse.ArgumentParser
        A command's parser; the options go into their own help group.
    """
    g = p.add_argument_group("camera (a camera JSON and/or single values, which override it)")
    g.add_argument("--camera", metavar="CAMERA.json",
                   help="camera JSON: focal_length (mm), principal_point [x0, y0] (mm), pixel_size "
                        "[px, py] (mm), width, height (px), distortion {k1, k2, k3, p1, p2}; see "
                        "README 'Input files'")
    g.add_argument("--focal-length", type=float, metavar="MM")
    g.add_argument("--principal-point", type=float, nargs=2, metavar=("X0", "Y0"), help="mm")
    g.add_argument("--pixel-size", type=float, nargs="+", metavar="MM", help="px [py] in mm")
    g.add_argument("--image-size", type=int, nargs=2, metavar=("WIDTH", "HEIGHT"), help="pixels")


def camera_from_options(args: argparse.Namespace) -> Camera:
    """The camera of :func:`add_camera_options`' arguments, through :meth:`.Camera.from_options`.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments with ``camera``, ``focal_length``, ``principal_point``, ``pixel_size``
        and ``image_size``.

    Returns
    -------
    Camera

    Raises
    ------
    ResectError
        No camera JSON and no focal length, or a bad camera file or value.
    """
    return Camera.from_options(args.camera, focal_length=args.focal_length,
                               principal_point=args.principal_point, pixel_size=args.pixel_size,
                               image_size=args.image_size)


def add_angle_options(p: argparse.ArgumentParser) -> None:
    """Add ``--angles`` (convention) and ``--angle-unit``.

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    p.add_argument("--angles", choices=CONVENTIONS, default="pok",
                   help="angle convention: pok = φ-ω-κ (default, the paper's), opk = ω-φ-κ (PATB, Pix4D)")
    p.add_argument("--angle-unit", choices=UNITS, default="deg", help="default deg")


def add_crs_options(p: argparse.ArgumentParser) -> None:
    """Add ``--crs`` and ``--frame``, the coordinate reference system of the control.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The options go into their own help group.
    """
    g = p.add_argument_group("coordinate reference system of the control (X, Y, Z easting/longitude first)")
    g.add_argument("--crs", metavar="CRS", help="EPSG code (4547, EPSG:32632+5773), WKT, PROJ string or a "
                   ".prj file; without it X, Y, Z are plain Cartesian coordinates")
    g.add_argument("--frame", choices=FRAMES, default=None,
                   help="with --crs: local (default) solves in a topocentric East-North-Up frame at the "
                        "control centroid; grid solves in the map coordinates (the classical "
                        "approximation, warned about when it exceeds the result's σ)")


def add_robust_options(g, robust_help: str = "RANSAC with the P3P solver first: outliers are named and "
                                              "left out") -> None:
    """Add ``--robust`` and RANSAC's options (threshold, confidence, iterations, seed).

    Parameters
    ----------
    g : argparse.ArgumentParser or argument group
    robust_help : str, optional
        The help of ``--robust`` (what the command does with it).
    """
    g.add_argument("--robust", action="store_true", help=robust_help)
    g.add_argument("--ransac-threshold", metavar="T[px|mm]",
                   help="image residual above which a point is an outlier; a bare number is in the "
                        "unit of the GCP file's image coordinates (default 3.72 σ0 a priori)")
    g.add_argument("--ransac-confidence", type=float, default=DEFAULT_CONFIDENCE, metavar="P",
                   help=f"probability of drawing one outlier-free triple (default {DEFAULT_CONFIDENCE})")
    g.add_argument("--ransac-iterations", type=int, default=DEFAULT_MAX_ITERATIONS, metavar="N",
                   help=f"most triples drawn (default {DEFAULT_MAX_ITERATIONS})")
    g.add_argument("--seed", type=int, metavar="N", help="random seed: reproducible robust runs")


def add_check_options(p: argparse.ArgumentParser) -> None:
    """Add robust mode, data snooping, the a-priori image σ and fixed / a-priori elements.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The options go into their own help group; :func:`check_options` reads them back.
    """
    g = p.add_argument_group("gross errors, weights and known elements")
    add_robust_options(g)
    g.add_argument("--snoop", choices=SNOOP_MODES, default="flag",
                   help="data snooping after the adjustment (Baarda's w-test with a given image σ, "
                        "else the τ-test per point with the a-posteriori σ0): flag (default) names "
                        "the suspect point, iterate removes it and solves again, off")
    g.add_argument("--image-sigma", type=float, metavar="MM",
                   help="a-priori image σ (mm) for points without sx, sy: the tests then use it "
                        "(w-test, χ² test of σ0); without it they use the a-posteriori σ0")
    g.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                   help="hold an element fixed: Xs, Ys, Zs (m) or an angle of --angles in --angle-unit")
    g.add_argument("--prior", action="append", default=[], metavar="NAME=VALUE,SIGMA",
                   help="an element observed a priori with its σ (e.g. a GNSS centre: Zs=1520.3,0.05)")


def check_options(args: argparse.Namespace) -> dict:
    """The keyword options of :func:`.solver.solve` from :func:`add_check_options`' arguments.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_check_options` and :func:`add_angle_options` (the
        angles of ``--fix`` and ``--prior`` are in ``--angles`` and ``--angle-unit``).

    Returns
    -------
    dict
        ``robust``, ``ransac_threshold``, ``ransac_confidence``, ``ransac_iterations``, ``seed``,
        ``snoop``, ``image_sigma`` and ``prior`` (a :class:`.Prior`, a fixed element one with
        σ = 0; None without ``--fix`` and ``--prior``).

    Raises
    ------
    ResectError
        A ``--fix`` or ``--prior`` not of the form NAME=VALUE or NAME=VALUE,SIGMA, or an element
        :meth:`.Prior.from_mapping` rejects.
    """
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
                raise ResectError(N_("{flag} {spec!r}: expected {form}").format(
                    flag=flag, spec=spec, form="NAME=VALUE" if flag == "--fix" else "NAME=VALUE,SIGMA"),
                    field=flag)
            items[name.strip()] = (numbers[0], 0.0) if flag == "--fix" else tuple(numbers)
    return {"robust": args.robust, "ransac_threshold": args.ransac_threshold,
            "ransac_confidence": args.ransac_confidence, "ransac_iterations": args.ransac_iterations,
            "seed": args.seed, "snoop": args.snoop, "image_sigma": args.image_sigma,
            "prior": Prior.from_mapping(items, args.angles, args.angle_unit)}


# what the refusal to overwrite an input calls each argument that names a file
_ROLES = {"gcps": "the GCP CSV", "camera": "the camera JSON", "cameras": "the cameras file",
          "reports": "a report", "report": "the report", "gcp_list": "the gcp_list", "pairs": "a GCP CSV",
          "crs": "the CRS file", "export": "the PhotoModeler export", "markpts": "the image measurements",
          "control": "the control points", "fixed": "the fixed control points",
          "project": "the project XML", "image": "the image"}
_NOT_INPUTS = ("output", "handler", "command")


def input_paths(args: argparse.Namespace):
    """The files a parsed command reads, for :func:`.atomic.refuse_overwrite`.

    Every argument value (or list item) naming an existing file counts, the path after ``=`` of
    ``IMAGE=PATH`` items too, so that a command registered later is covered without declaring
    anything; under a ``--cameras`` folder, its camera JSONs.

    Parameters
    ----------
    args : argparse.Namespace

    Returns
    -------
    list of (str, str)
        (path, role) pairs.
    """
    out = []
    for key, value in vars(args).items():
        if key in _NOT_INPUTS or key.startswith("_"):
            continue
        role = _ROLES.get(key, key.replace("_", "-"))
        for item in value if isinstance(value, (list, tuple)) else [value]:
            if not isinstance(item, str) or not item:
                continue
            for cand in (item, item.partition("=")[2]):
                if cand and os.path.isfile(cand):
                    out.append((cand, role))
            if key == "cameras" and os.path.isdir(item):
                out += [(os.path.join(item, name), "a camera in the --cameras folder")
                        for name in _json_files(item)]
    return out


def _json_files(folder):
    try:
        return sorted(n for n in os.listdir(folder) if n.lower().endswith(".json"))
    except OSError:
        return []
