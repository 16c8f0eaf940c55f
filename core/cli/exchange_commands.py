"""``resect import …`` and ``resect odm …``: other packages' files in and out.

* ``resect import photomodeler EXPORT.txt -o DIR [--image NAME …] [--fixed FIXED.txt]
  [--others control|check|unused|drop]`` — a PhotoModeler text export → ``DIR/camera.json``,
  ``DIR/stations.csv`` (PhotoModeler's own orientations, ``opk`` degrees) and one
  ``DIR/<image>_gcps.csv`` per image.
* ``resect import dbat MARKPTS.txt CONTROL.txt -o DIR [--project PROJECT.xml] [--check IDS]
  [--image N …]`` — DBAT's measurements and control → ``DIR/image<N>_gcps.csv`` (and
  ``DIR/camera.json`` from the project XML, whose check-point filter and σ are used too).
* ``resect odm split gcp_list.txt -o DIR`` — one GCP CSV per image (pixels).
* ``resect odm write -o gcp_list.txt --crs CRS [--camera CAMERA.json] IMAGE=GCPS.csv …``.
* ``resect odm solve gcp_list.txt --camera CAMERA.json`` — every image's resection, image by
  image, in the gcp_list's (projected) map grid.

Every command prints the files it wrote; bad input is one line on stderr and exit 2.
"""

from __future__ import annotations

import io
import json
import os
import sys

from .. import importers, odm
from ..atomic import refuse_overwrite, write_text_atomic
from ..camera import Camera
from ..control import CHECK, CONTROL, ControlPoints, read_csv, write_csv
from ..errors import ResectError
from ..i18n import N_, translate_message
from ..report import format_text, to_dict
from ..solver import solve
from .options import input_paths


def register(subparsers) -> None:
    """Add the ``import`` and ``odm`` commands to the ``resect`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The top parser's subcommands.
    """
    p = subparsers.add_parser("import", help="convert another package's files into GCP CSVs and a "
                              "camera JSON")
    sub = p.add_subparsers(dest="import_format", metavar="FORMAT", parser_class=type(p))
    sub.required = True

    pm = sub.add_parser("photomodeler", help="a PhotoModeler text export (cameras, 3-D points, marks)")
    pm.add_argument("export", metavar="EXPORT.txt")
    pm.add_argument("--image", action="append", metavar="NAME",
                    help="image name, file name, stem or 0-based index (repeatable; default all)")
    pm.add_argument("--fixed", metavar="CONTROL.txt",
                    help="fixed control points (id[, label], X, Y, Z); they become the control "
                         "points, with these coordinates")
    pm.add_argument("--others", choices=importers.OTHERS, default=CONTROL,
                    help="with --fixed: the role of the other targets (default control)")
    pm.add_argument("--no-ground-sigma", action="store_true",
                    help="do not write PhotoModeler's σX, σY, σZ of the points")
    pm.add_argument("-o", "--output", metavar="DIR", required=True)
    pm.set_defaults(handler=_import_photomodeler, output_folder=True)

    db = sub.add_parser("dbat", help="DBAT image measurements (markpts) and control points")
    db.add_argument("markpts", metavar="MARKPTS.txt", help="id, image, x, y (pixels)")
    db.add_argument("control", metavar="CONTROL.txt", help="id[, label], X, Y, Z[, sX, sY, sZ]")
    db.add_argument("--project", metavar="PROJECT.xml",
                    help="DBAT project XML: the camera (written as camera.json), the check points "
                         "and the image σ")
    db.add_argument("--check", metavar="IDS", help="comma-separated check-point ids (overrides the "
                    "project's)")
    db.add_argument("--image", action="append", metavar="N", help="image id (repeatable; default all)")
    db.add_argument("--image-sigma", type=float, metavar="PX", help="image σ in pixels (overrides the "
                    "project's)")
    db.add_argument("-o", "--output", metavar="DIR", required=True)
    db.set_defaults(handler=_import_dbat, output_folder=True)

    o = subparsers.add_parser("odm", help="OpenDroneMap's gcp_list.txt: split, write, solve")
    osub = o.add_subparsers(dest="odm_command", metavar="ACTION", parser_class=type(o))
    osub.required = True
    sp = osub.add_parser("split", help="one GCP CSV (pixels) per image of a gcp_list.txt")
    sp.add_argument("gcp_list", metavar="gcp_list.txt")
    sp.add_argument("-o", "--output", metavar="DIR", required=True)
    sp.set_defaults(handler=_odm_split, output_folder=True)

    wr = osub.add_parser("write", help="write a gcp_list.txt from GCP CSVs")
    wr.add_argument("pairs", nargs="+", metavar="IMAGE=GCPS.csv",
                    help="image file name as ODM sees it, '=', its control points")
    wr.add_argument("--crs", required=True, help="EPSG:n, a PROJ string or 'WGS84 UTM 32N'")
    wr.add_argument("--camera", metavar="CAMERA.json", help="needed for control in photo mm")
    wr.add_argument("--include-unused", action="store_true",
                    help="also write points marked unused (ODM has no such role)")
    wr.add_argument("-o", "--output", metavar="gcp_list.txt", required=True)
    wr.set_defaults(handler=_odm_write)

    so = osub.add_parser("solve", help="solve every image of a gcp_list.txt, image by image")
    so.add_argument("gcp_list", metavar="gcp_list.txt")
    so.add_argument("--camera", metavar="CAMERA.json", required=True)
    so.add_argument("--image", action="append", metavar="NAME", help="only these images (repeatable)")
    so.add_argument("--frame", choices=("local", "grid"), default="local",
                    help="local (default): solve in East-North-Up at the control's centroid, from the "
                         "gcp_list's CRS, and carry the pose back to it; grid: in the map grid itself "
                         "(the classical approximation, projected CRSs only)")
    so.add_argument("--angles", choices=("pok", "opk"), default="pok")
    so.add_argument("--angle-unit", choices=("deg", "rad", "gon"), default="deg")
    so.add_argument("--format", choices=("text", "json"), default="text")
    so.add_argument("-o", "--output", metavar="FILE", help="write the reports here (atomically)")
    so.set_defaults(handler=_odm_solve)


# --------------------------------------------------------------------------- import
def _mkdir(path):
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise ResectError(N_("{path}: cannot create the output folder ({strerror})").format(
                              path=path, strerror=exc.strerror), path=path) from None


def _refuse_inputs(args, paths):
    """Before anything is written into ``-o DIR``: none of the files would replace an input."""
    inputs = input_paths(args)
    for path in paths:
        refuse_overwrite(path, inputs)


def _write_points(points: ControlPoints, path, comment: str = "") -> None:
    buf = io.StringIO()
    if comment:
        buf.write("".join(f"# {line}\n" for line in comment.splitlines()))
    write_csv(points, buf)
    write_text_atomic(path, buf.getvalue())


def _say(path, what):
    print(translate_message(N_("wrote {path} ({what})").format(path=path, what=what)))


def _import_photomodeler(args) -> int:
    project = importers.read_photomodeler(args.export)
    fixed = importers.read_dbat_control(args.fixed) if args.fixed else None
    if args.others != CONTROL and fixed is None:
        raise ResectError(N_("--others: needs --fixed (which points are the control)"), field="others")
    stations = [project.station(i) for i in args.image] if args.image else list(project.stations)
    _mkdir(args.output)
    outputs = []  # build everything first: a bad image writes nothing
    for st in stations:
        pts = project.control_points(st.index, fixed=fixed, others=args.others,
                                     ground_sigma=not args.no_ground_sigma)
        outputs.append((st, pts))
    cam_path = os.path.join(args.output, "camera.json")
    st_path = os.path.join(args.output, "stations.csv")
    _refuse_inputs(args, [cam_path, st_path] + [os.path.join(args.output, f"{st.stem}_gcps.csv")
                                                 for st, _ in outputs])
    importers.write_camera_json(project.camera_json, cam_path)
    _say(cam_path, N_("camera"))
    importers.write_stations_csv(stations, st_path)
    _say(st_path, N_("{n} PhotoModeler orientations, opk degrees, camera to world").format(n=len(stations)))
    for st, pts in outputs:
        path = os.path.join(args.output, f"{st.stem}_gcps.csv")
        _write_points(pts, path, f"{st.name} from {os.path.basename(args.export)} (pixels, top-left "
                      "origin, y down)")
        _say(path, _count(pts))
    return 0


def _count(pts: ControlPoints) -> str:
    n_check = int(pts.check.sum())
    n_control = int(pts.used.sum())
    if n_check:
        return N_("{n} control, {m} check").format(n=n_control, m=n_check)
    return N_("{n} control").format(n=n_control)


def _import_dbat(args) -> int:
    marks = importers.read_dbat_markpts(args.markpts)
    control = importers.read_dbat_control(args.control)
    project = importers.read_dbat_project(args.project) if args.project else None
    if args.check is not None:
        check = [c.strip() for c in args.check.split(",") if c.strip()]
    else:
        check = list(project.check_ids) if project else []
    sigma = args.image_sigma
    if sigma is None and project and project.image_sigma:
        sigma = project.image_sigma.get(os.path.basename(args.markpts))
    if sigma is not None and not sigma > 0:
        raise ResectError(N_("--image-sigma: must be a positive number of pixels"), field="image_sigma")
    images = args.image or list(marks.image_keys())
    outputs = [(im, importers.dbat_control_points(marks, control, im, check, image_sigma=sigma))
               for im in images]
    _mkdir(args.output)
    _refuse_inputs(args, [os.path.join(args.output, "camera.json")] * bool(project)
                   + [os.path.join(args.output, f"image{im}_gcps.csv") for im, _ in outputs])
    if project:
        cam_path = os.path.join(args.output, "camera.json")
        importers.write_camera_json(project.camera_json, cam_path)
        _say(cam_path, N_("camera"))
    for im, pts in outputs:
        path = os.path.join(args.output, f"image{im}_gcps.csv")
        _write_points(pts, path, f"image {im} from {os.path.basename(args.markpts)} and "
                      f"{os.path.basename(args.control)} (pixels, top-left origin, y down)")
        _say(path, _count(pts))
    return 0


# --------------------------------------------------------------------------- odm
def _odm_split(args) -> int:
    gl = odm.read_gcp_list(args.gcp_list)
    _mkdir(args.output)
    stems = [os.path.splitext(name)[0] for name in gl.images]
    paths = []
    for name, stem in zip(gl.images, stems):
        base = stem if stems.count(stem) == 1 else name  # a.jpg and a.tif must not collide
        paths.append(os.path.join(args.output, f"{base.replace(os.sep, '_')}_gcps.csv"))
    _refuse_inputs(args, paths)
    for (name, pts), path in zip(gl.images.items(), paths):
        _write_points(pts, path, f"{name} from {os.path.basename(args.gcp_list)}; CRS: {gl.crs} "
                      f"(ODM: {gl.crs_header})")
        _say(path, _count(pts))
    return 0


def _odm_write(args) -> int:
    camera = Camera.from_json(args.camera) if args.camera else None
    images = {}
    for pair in args.pairs:
        name, sep, path = pair.partition("=")
        if not sep or not name.strip() or not path:
            raise ResectError(N_("{pair!r}: give IMAGE=GCPS.csv (the image's file name as ODM "
                                 "sees it)").format(pair=pair),
                              field="pairs")
        if name in images:
            raise ResectError(N_("image {name}: given twice").format(name=name), field="pairs")
        images[name.strip()] = read_csv(path)
    roles = (CONTROL, CHECK, "unused") if args.include_unused else (CONTROL, CHECK)
    odm.write_gcp_list(args.output, images, args.crs, camera, roles)
    _say(args.output, N_("{n} image(s)").format(n=len(images)))
    return 0


def _odm_solve(args) -> int:
    from pyproj import CRS  # only here: the other commands do not need PROJ's start-up

    gl = odm.read_gcp_list(args.gcp_list)
    crs = CRS.from_user_input(gl.crs)
    if args.frame == "grid" and not crs.is_projected:
        raise ResectError(N_("{gcp_list}: CRS {crs_header} is not projected; --frame grid works in a "
                             "projected map grid (metres): use --frame local").format(
                              gcp_list=args.gcp_list, crs_header=gl.crs_header), field="crs",
                          path=args.gcp_list)
    camera = Camera.from_json(args.camera)
    names = args.image or list(gl.images)
    crs_info = {"wkt": crs.to_wkt(), "epsg": crs.to_epsg(), "name": crs.name}
    reports, failures = {}, []
    for name in names:
        if name not in gl.images:
            failures.append((name, N_("no image {name!r} in {path}").format(name=name, path=args.gcp_list)))
            continue
        try:
            # the gcp_list's CRS decides the frame, as `resect solve --crs` does: a map grid's
            # scale and convergence would otherwise show as systematic residuals and blunders
            result = solve(gl.images[name], camera, crs=gl.crs, frame=args.frame)
        except ResectError as exc:
            failures.append((name, str(exc)))
            continue
        reports[name] = to_dict(result, args.angles, args.angle_unit)
    if args.format == "json":
        text = json.dumps({"gcp_list": os.path.basename(args.gcp_list), "crs": crs_info,
                           "images": reports,
                           "errors": [{"image": n, "message": m} for n, m in failures]},
                          indent=2, ensure_ascii=False) + "\n"
    else:
        text = "".join(f"=== {name}\n{format_text(d)}\n" for name, d in reports.items())
    if args.output:
        write_text_atomic(args.output, text)
    else:
        sys.stdout.write(text)
    for name, message in failures:
        failed = N_("image {name}: {message}").format(name=name, message=message)
        print(f"resect: error: {translate_message(failed)}", file=sys.stderr)
    return 2 if failures else 0
