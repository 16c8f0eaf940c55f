"""``resect solve``: one image's exterior orientation from a GCP CSV and a camera.

The report (text, or the report JSON with ``--format json``) goes to standard output or,
written atomically, to ``-o FILE``.
"""

from __future__ import annotations

import argparse
import sys

from ..atomic import write_text_atomic
from ..control import read_csv
from ..report import to_json, to_text
from ..solver import METHODS, solve
from .options import (
    add_angle_options,
    add_camera_options,
    add_check_options,
    add_crs_options,
    camera_from_options,
    check_options,
)

# the two input formats, so that ``resect solve --help`` explains itself
INPUT_FORMATS = """\
GCP CSV (UTF-8; comma, semicolon or tab; '#' starts a comment; header names in any case):
  id,x,y,X,Y,Z        photo x, y in mm (x right, y up, origin at the image centre)
  id,col,row,X,Y,Z    or pixels (origin at the top-left corner of the image, row down;
                      the camera then needs pixel_size, width and height)
  optional columns: sx, sy (image σ, unit of x, y), sX, sY, sZ (ground σ, m), use (1/0,
  yes/no, or check for a check point; default 1); X, Y, Z easting/longitude first.

camera JSON (only focal_length is required):
  {"focal_length": 153.24, "principal_point": [0.0, 0.0], "pixel_size": [0.006, 0.006],
   "width": 11310, "height": 17310, "distortion": {"k1": 0, "k2": 0, "k3": 0, "p1": 0, "p2": 0}}
  lengths in mm, width and height in pixels; principal_point from the image centre, y up
  (or from the top-left corner, y down, with "principal_point_origin": "top-left-y-down");
  distortion: Brown's coefficients correcting measured photo coordinates.

More in the README, sections 'Input files' and 'Report JSON'.
"""


def register(subparsers) -> None:
    """Add ``solve`` to the ``resect`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The top parser's subcommands.
    """
    p = subparsers.add_parser("solve", help="solve one image's exterior orientation", epilog=INPUT_FORMATS,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("gcps", metavar="GCPS.csv", help="control points: GCP CSV (see below)")
    add_camera_options(p)
    p.add_argument("--method", choices=METHODS, default="auto",
                   help="auto (default): adjustment from the pyramid seed, both reported; "
                        "pyramid: the paper's method alone; collinearity: the adjustment alone")
    add_angle_options(p)
    add_crs_options(p)
    add_check_options(p)
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("-o", "--output", metavar="FILE", help="write the report here (atomically)")
    p.set_defaults(handler=_solve)


def _solve(args) -> int:
    points = read_csv(args.gcps)
    camera = camera_from_options(args)
    result = solve(points, camera, method=args.method, crs=args.crs, frame=args.frame,
                   **check_options(args))
    text = (to_json(result, args.angles, args.angle_unit) if args.format == "json"
            else to_text(result, args.angles, args.angle_unit))
    if args.output:
        write_text_atomic(args.output, text)
    else:
        sys.stdout.write(text)
    return 0
