"""The files the pairs are imported from and exported to (no Qt here).

- the QGIS Georeferencer's ``.points`` file (read and written by :mod:`resect.core.points_file`);
- the core's GCP CSV (:mod:`resect.core.control`), pixels or photo millimetres;
- OpenDroneMap's ``gcp_list.txt`` (:mod:`resect.core.odm`; export only).

A .points file has neither ids nor heights: each of its map points is matched to the
nearest control feature within a tolerance; unmatched rows become pairs without Z, kept but
not used until the analyst types their id (which links the control point) or a Z.  Its map
coordinates are in the CRS its ``#CRS:`` line names; the caller hands a function that puts
them into the control layer's CRS (QGIS's transformation, with the project's datum choices).
"""

from __future__ import annotations

import math
import os

from ..core import ResectError, read_csv
from ..core.control import write_csv
from ..core.odm import write_gcp_list
from ..core.points_file import nearest, read_points, write_points
from .pairs import CONTROL, UNUSED, Pair, to_control_points


def match_tolerance(features) -> float:
    """1e-6 of the control's extent: the file's coordinates are the features' own, as written."""
    if not features:
        return 1e-6
    xs = [f.X for f in features]
    ys = [f.Y for f in features]
    return 1e-6 * max(max(xs) - min(xs), max(ys) - min(ys), 1.0)


def pairs_from_points(map_xy, pixel, enabled, features, first_key: int):
    """(pairs, number unmatched) for the rows of a .points file (map_xy in the control's CRS)."""
    idx = nearest(map_xy, [(f.X, f.Y) for f in features], tolerance=match_tolerance(features))
    pairs, unmatched, seen = [], 0, set()
    for k in range(len(pixel)):
        role = CONTROL if enabled[k] else UNUSED
        col, row = float(pixel[k][0]), float(pixel[k][1])
        f = features[idx[k]] if idx[k] >= 0 else None
        if f is not None and f.pid not in seen:
            seen.add(f.pid)
            pairs.append(Pair(first_key + k, f.pid, col, row, f.X, f.Y, f.Z, role, f.fid))
            continue
        unmatched += 1
        pid = f"gcp{k + 1}"
        while pid in seen:
            pid += "_"
        seen.add(pid)
        pairs.append(Pair(first_key + k, pid, col, row, float(map_xy[k][0]), float(map_xy[k][1]), math.nan,
                          UNUSED, None))
    return pairs, unmatched


def pairs_from_control_points(points, image_px, features_by_id, first_key: int):
    """Pairs from a core ControlPoints read from a GCP CSV; ``image_px`` (n, 2) col, row."""
    pairs = []
    for k, pid in enumerate(points.ids):
        cf = features_by_id.get(pid)
        X, Y, Z = (float(v) for v in points.ground[k])
        pairs.append(Pair(first_key + k, pid, float(image_px[k][0]), float(image_px[k][1]), X, Y, Z,
                          points.roles[k], cf.fid if cf is not None else None))
    return pairs


# ---------------------------------------------------------------- the file operations
def import_points(path, features, new_key, to_control_crs=None):
    """(pairs, number unmatched) from a .points file, matched to ``features`` (ControlFeature list).

    ``new_key()`` gives the first pair's key once the file is read; ``to_control_crs(crs_wkt,
    map_xy)`` → map_xy in the features' CRS, called when the file names its CRS.  Raises
    ResectError for a file that cannot be read.
    """
    pf = read_points(path)
    map_xy = pf.map_xy.copy()
    if to_control_crs is not None and pf.crs_wkt:
        map_xy = to_control_crs(pf.crs_wkt, map_xy)
    return pairs_from_points(map_xy, pf.pixel, pf.enabled, features, new_key())


def export_points(path, pairs, residual_of, crs_wkt: str = "") -> int:
    """Write the pairs as a .points file (dX, dY: ``residual_of(key)`` in pixels, 0 without); their number.

    A pair is enabled when it is a control point (the Georeferencer has no check points).
    """
    residuals = []
    for p in pairs:
        r = residual_of(p.key)
        residuals.append((r[0], r[1]) if r else (0.0, 0.0))
    write_points(path, [(p.X, p.Y) for p in pairs], [(p.col, p.row) for p in pairs],
                 [p.role == CONTROL for p in pairs], residuals, crs_wkt=crs_wkt)
    return len(pairs)


def import_gcp_csv(path, camera, features_by_id, new_key):
    """Pairs from a GCP CSV; photo mm become pixels with ``camera()`` (asked only then).

    ``features_by_id``: id → ControlFeature, so that a pair keeps the feature it names;
    ``new_key()`` gives the first pair's key once the file is read.  Raises ResectError for a
    file that cannot be read or a camera that cannot convert.
    """
    points = read_csv(path)
    image = points.image
    if points.unit == "mm":
        image = camera().photo_to_pixel(points.image)
    return pairs_from_control_points(points, image, features_by_id, new_key())


def export_gcp_csv(path, pairs) -> int:
    """Write the complete pairs as a GCP CSV in pixels; their number."""
    points = to_control_points(pairs)
    write_csv(points, path)
    return len(points)


def odm_crs_header(authid: str, wkt: str) -> str:
    """The CRS line of a gcp_list.txt: ODM reads an EPSG code best, the WKT only for a CRS without one."""
    return authid if authid.upper().startswith("EPSG:") else wkt


def export_gcp_list(path, image_path: str, pairs, crs_header) -> int:
    """Write the pairs as OpenDroneMap's gcp_list.txt (check points as CHK-); their number.

    ``crs_header`` (:func:`odm_crs_header`; None when the control has no CRS) and the image's
    file name (in every line) are required: ResectError without them.
    """
    if crs_header is None:
        raise ResectError("gcp_list.txt: the control layer has no CRS, which ODM needs first")
    if not image_path:
        raise ResectError("gcp_list.txt: open the image first (its file name goes in every line)")
    points = to_control_points(pairs)
    write_gcp_list(path, {os.path.basename(image_path): points}, crs_header)
    return len(points)
