"""Exports of a block of images (one report per image) for other photogrammetry software.

``geotxt`` — OpenDroneMap's image geolocation file (``--geo``, or ``geo.txt`` in the project):
  a first line with the projection (``EPSG:code``, else a PROJ string), then one line per image
  ``name X Y Z yaw pitch roll horizontal_accuracy vertical_accuracy``, space-separated, in the
  input CRS (easting/longitude first); yaw/pitch/roll in degrees in Pix4D's convention (the one
  OpenDroneMap uses, :mod:`.angles`), accuracies 1σ in metres (horizontal √((σX² + σY²)/2)).

``metashape`` — an Agisoft Metashape reference CSV.  Import it with Reference pane → Import
  Reference: Coordinate System = the CRS named in the file's first comment lines; Rotation
  angles = "Omega, Phi, Kappa" (the default ``angles="opk"``: ω, φ, κ of R = Rx(ω)·Ry(φ)·Rz(κ),
  image vectors → the CRS grid, PATB's convention) or "Yaw, Pitch, Roll" (``angles="ypr"``:
  Pix4D's convention relative to the local East-North-Up frame, which Metashape's camera
  yaw/pitch/roll also use: nadir = pitch 0); Delimiter = Comma; Start import at row = the
  number given in the file (the first data row, after the ``#`` comments and the header);
  columns Label 1, X/Easting 2, Y/Northing 3, Z/Altitude 4, accuracies 5–7 (metres), angles
  8–10, angle accuracies 11–13 (degrees).  Tick "Camera" (not "Marker") as the item type.

``geopose`` — OGC GeoPose 1.0 Basic-YPR: ``{"position": {"lat", "lon", "h"}, "angles":
  {"yaw", "pitch", "roll"}}`` with the WGS 84 ellipsoidal height and the angles of
  :func:`.angles.geopose_from_matrix` (ENU tangent plane; camera x = the viewing direction,
  y = left, z = the top of the image), plus ``"id"`` (the image).  One report: one object;
  several: a JSON array of them.

``stac`` — a STAC 1.0 Item per image with the Perspective Imagery extension (v1.0.0):
  ``pers:perspective_center`` (X, Y, Z in the input CRS), ``pers:crs`` (EPSG code, else the
  WKT2), ``pers:rotation_matrix`` (row-major, the extension's definition: it rotates the
  spatial CRS to the image coordinate system, i.e. Rᵀ of the report's R),
  ``pers:interior_orientation`` (focal_length, principal_point_offset, pixel_spacing,
  sensor_array_dimensions, radial_distortion [k0 = 0, k1, k2, k3] — Resect's Brown correction
  of measured photo mm — and camera_id).  ``pers:vertical_crs``: with a 2-D CRS Resect's Z is
  the ellipsoidal height, so the 3-D geographic CRS of that datum (EPSG:4979 for WGS 84); with
  a compound CRS its vertical part; a 3-D CRS defines Z itself (none then).  Several reports: a
  FeatureCollection (ItemCollection).  ``datetime`` is the report's ``datetime``/``capture_time``
  if it has one, else the image's EXIF DateTimeOriginal (the image found as the report's
  ``image`` beside the report file, or as the report file's name without ``.json``; its time
  zone from OffsetTimeOriginal, else taken as UTC — ``resect:datetime_source`` says which),
  else the time of export (also in ``created``), flagged by ``resect:datetime_is_export_time``.

GeoPose's frame: Basic-YPR fixes the outer frame (East-North-Up at the position) but not a
camera's body axes; Resect's are x = the viewing direction, y = the left of the image, z = its
top (:mod:`.angles`), so yaw 0, pitch 0, roll 0 looks east, level, the top of the image up.

Labels (the image names): the report's ``image`` key, else the report file's name without
``.json`` (``DJI_0028.JPG.json`` → ``DJI_0028.JPG``), else ``image_N``; a label not from an
``image`` key is said so (:func:`label_notes`, the ``notes`` of :func:`export`): the other
package matches the label against its images' names.
"""

from __future__ import annotations

import csv
import io
import json
import os
from typing import Iterable, List, Optional, Tuple

from ..atomic import write_text_atomic
from ..errors import ResectError
from ..i18n import N_
from . import angles as ang
from . import exif as exif_mod
from .fields import utc_now
from .orientation import ExteriorOrientation, _axis_metres, from_report, load_report

FORMATS = ("geotxt", "metashape", "geopose", "stac")
STAC_PERS = "https://stac-extensions.github.io/perspective-imagery/v1.0.0/schema.json"


def _load(reports) -> List[Tuple[ExteriorOrientation, dict, str]]:
    if isinstance(reports, (dict, str, os.PathLike)):
        reports = [reports]
    out = []
    for i, rep in enumerate(reports):
        src = "report" if isinstance(rep, dict) else os.fspath(rep)
        data = load_report(rep, src)
        eo = from_report(rep, source=None if isinstance(rep, dict) else src)
        label = eo.label or f"image_{i + 1}"
        if not isinstance(rep, dict):
            data = dict(data, _report_path=src)
        out.append((eo, data, label))
    if not out:
        raise ResectError(N_("export: no reports given"), field="reports")
    labels = [lab for _, _, lab in out]
    dup = sorted({lab for lab in labels if labels.count(lab) > 1})
    if dup:
        raise ResectError(N_("export: image {image!r} appears in more than one report").format(image=dup[0]),
                          field="image")
    return out


def label_notes(block) -> List[str]:
    """Sentences naming the labels that do not come from a report's ``image`` key."""
    from_file = [(label, os.path.basename(data["_report_path"])) for _, data, label in block
                 if not isinstance(data.get("image"), str) and data.get("_report_path")]
    numbered = [label for _, data, label in block
                if not isinstance(data.get("image"), str) and not data.get("_report_path")]
    out = []
    if from_file:
        shown = ", ".join(f"{lab} (from {name})" for lab, name in from_file[:5])
        # with and without the count of the others: each a whole sentence of the catalogue
        if len(from_file) > 5:
            text = N_("image names taken from the report file names, the reports having no 'image' key: "
                      "{shown} and {n} more; the export names the images so — check that they are the "
                      "images' file names, or give the reports an 'image'")
        else:
            text = N_("image names taken from the report file names, the reports having no 'image' key: "
                      "{shown}; the export names the images so — check that they are the images' file "
                      "names, or give the reports an 'image'")
        out.append(text.format(shown=shown, n=len(from_file) - 5))
    if numbered:
        if len(numbered) > 5:
            text = N_("image names made up, the reports having no 'image' key: {shown} and {n} more")
        else:
            text = N_("image names made up, the reports having no 'image' key: {shown}")
        out.append(text.format(shown=", ".join(numbered[:5]), n=len(numbered) - 5))
    return out


def _r(x) -> str:
    return repr(float(x))


def _same_crs(block, fmt) -> None:
    first = block[0][0]
    for eo, _, label in block[1:]:
        if (eo.crs_epsg, eo.crs_wkt if eo.crs_epsg is None else None) != \
                (first.crs_epsg, first.crs_wkt if first.crs_epsg is None else None):
            raise ResectError(N_("export {fmt}: {label} is in another CRS than {other} (one file holds one "
                                 "CRS)").format(fmt=fmt, label=label, other=block[0][2]), field="crs")


def _need(eo, label, fmt, crs=True, enu=False, wgs84=False):
    if crs and not eo.has_crs:
        raise ResectError(N_("export {fmt}: {label}: the report has no CRS (frame cartesian)").format(
            fmt=fmt, label=label), field="crs")
    if enu and eo.R_enu is None:
        raise ResectError(N_("export {fmt}: {label}: the report has no attitude.enu.rotation_matrix").format(
            fmt=fmt, label=label), field="attitude")
    if wgs84 and eo.wgs84 is None:
        raise ResectError(N_("export {fmt}: {label}: the report has no position_wgs84").format(
            fmt=fmt, label=label), field="position_wgs84")


def _projection_line(eo) -> str:
    if eo.crs_epsg is not None:
        return f"EPSG:{eo.crs_epsg}"
    import warnings

    from pyproj import CRS
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return CRS.from_wkt(eo.crs_wkt).to_proj4()


def geotxt(block) -> str:
    for eo, _, label in block:
        _need(eo, label, "geotxt", enu=True)
        if any(c.isspace() for c in label):
            raise ResectError(N_("export geotxt: image name {label!r} contains spaces (geo.txt is "
                                 "space-separated)").format(label=label), field="image")
    _same_crs(block, "geotxt")
    lines = [_projection_line(block[0][0])]
    for eo, _, label in block:
        row = [label, *(_r(v) for v in eo.position), *(_r(v) for v in eo.pix4d())]
        sig = eo.sigma_metres()
        if sig is not None:
            row += [_r(sig[0]), _r(sig[1])]
        lines.append(" ".join(row))
    return "\n".join(lines) + "\n"


def _std_metres(eo):
    if eo.position_std is None:
        return None
    f = _axis_metres(eo) if eo.has_crs else (1.0, 1.0, 1.0)
    return [abs(s * k) for s, k in zip(eo.position_std, f)]


def metashape(block, angles: str = "opk") -> str:
    if angles not in ("opk", "ypr"):
        raise ResectError(N_("export metashape: angles must be opk or ypr, got {angles!r}").format(
            angles=angles), field="angles")
    for eo, _, label in block:
        if angles == "ypr":
            _need(eo, label, "metashape --angles ypr", enu=True)
    _same_crs(block, "metashape")
    first = block[0][0]
    if first.has_crs:
        crs = (first.crs_name or "") + (f" (EPSG::{first.crs_epsg})" if first.crs_epsg is not None else "")
    else:
        crs = "Local Coordinates (m)"
    names = ("Omega", "Phi", "Kappa") if angles == "opk" else ("Yaw", "Pitch", "Roll")
    comments = ["# Resect exterior orientations for Agisoft Metashape (Reference > Import Reference, "
                "items: Cameras)",
                f"# Coordinate System: {crs}",
                f"# Rotation angles: {', '.join(names)} (degrees"
                + (", R = Rx(omega) Ry(phi) Rz(kappa), image to CRS grid)" if angles == "opk" else
                   ", Pix4D/Metashape camera convention in local East-North-Up: nadir = pitch 0)"),
                ]
    comments.append(f"# Delimiter: comma; Start import at row: {len(comments) + 3}; accuracies are 1 sigma "
                    "(metres, degrees)")
    buf = io.StringIO()
    for c in comments:
        buf.write(c + "\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["Label", "X", "Y", "Z", "X_accuracy", "Y_accuracy", "Z_accuracy", *names,
                *(f"{n}_accuracy" for n in names)])
    for eo, _, label in block:
        if angles == "opk":
            a, s = eo.opk_deg(), eo.opk_std_deg()
        else:
            a, s = eo.pix4d(), eo.pix4d_std()
        std = _std_metres(eo)
        w.writerow([label, *(_r(v) for v in eo.position),
                    *(["", "", ""] if std is None else [_r(v) for v in std]),
                    *(_r(v) for v in a), *(["", "", ""] if s is None else [_r(v) for v in s])])
    return buf.getvalue()


def _geopose(eo, label):
    _need(eo, label, "geopose", enu=True, wgs84=True)
    yaw, pitch, roll = ang.geopose_from_matrix(eo.R_enu)
    lat, lon, h = eo.wgs84
    return {"id": label, "position": {"lat": lat, "lon": lon, "h": h},
            "angles": {"yaw": yaw, "pitch": pitch, "roll": roll}}


def geopose(block) -> str:
    poses = [_geopose(eo, label) for eo, _, label in block]
    return json.dumps(poses[0] if len(poses) == 1 else poses, indent=2) + "\n"


def _stac_item(eo, data, label, now):
    _need(eo, label, "stac")
    cam = eo.camera
    io_ = {"focal_length": cam["focal_length"], "principal_point_offset": list(cam["principal_point"])}
    if cam.get("pixel_size"):
        io_["pixel_spacing"] = list(cam["pixel_size"])
    if cam.get("width") and cam.get("height"):
        io_["sensor_array_dimensions"] = [cam["width"], cam["height"]]
    d = cam["distortion"]
    io_["radial_distortion"] = [0.0, d["k1"], d["k2"], d["k3"]]
    if cam.get("name"):
        io_["camera_id"] = cam["name"]
    Rt = eo.R.T
    props = {
        "pers:perspective_center": list(eo.position),
        "pers:crs": eo.crs_epsg if eo.crs_epsg is not None else eo.crs_wkt,
        "pers:rotation_matrix": [float(v) for v in Rt.reshape(-1)],
        "pers:interior_orientation": io_,
        "created": now,
        "resect:method": eo.method,
        "resect:sigma0_mm": eo.sigma0,
    }
    vertical = _vertical_crs(eo)
    if vertical is not None:
        props["pers:vertical_crs"] = vertical
    when = data.get("datetime") or data.get("capture_time")
    taken = None if isinstance(when, str) and when else _capture_time(data, label)
    if isinstance(when, str) and when:
        props["datetime"] = when
    elif taken is not None:
        props["datetime"], props["resect:datetime_source"] = taken
    else:
        props["datetime"] = now
        props["resect:datetime_is_export_time"] = True
    if eo.position_std is not None:
        props["resect:position_std"] = list(eo.position_std)
    geometry = bbox = None
    if eo.wgs84 is not None:
        lat, lon, h = eo.wgs84
        geometry = {"type": "Point", "coordinates": [lon, lat, h]}
        bbox = [lon, lat, lon, lat]
    item = {"type": "Feature", "stac_version": "1.0.0", "stac_extensions": [STAC_PERS], "id": label,
            "geometry": geometry, "properties": props,
            "assets": {"image": {"href": label, "title": "the oriented image", "roles": ["data"]}},
            "links": []}
    if bbox is not None:
        item["bbox"] = bbox
    return item


def _vertical_crs(eo):
    """pers:vertical_crs of Z (module docstring): an EPSG code, else WKT2; None when pers:crs has it."""
    import warnings

    from pyproj import CRS
    try:
        crs = CRS.from_wkt(eo.crs_wkt)
    except Exception:  # noqa: BLE001 - a CRS pyproj cannot read: say nothing rather than guess
        return None
    if crs.is_compound:
        vertical = next((c for c in crs.sub_crs_list if c.is_vertical), None)
    elif len(crs.axis_info) >= 3 or crs.is_geocentric:
        return None
    else:  # a 2-D CRS: Resect's Z is the ellipsoidal height on its datum
        geodetic = crs.geodetic_crs
        vertical = geodetic.to_3d() if geodetic is not None else None
    if vertical is None:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = vertical.to_epsg()
    return code if code is not None else vertical.to_wkt()


def _capture_time(data, label):
    """(RFC 3339 time, source) from the image's EXIF, when the image is found beside the report."""
    report = data.get("_report_path")
    names = []
    if report is not None:
        folder = os.path.dirname(os.path.abspath(report))
        names.append(os.path.join(folder, label))
        if report.lower().endswith(".json"):
            names.append(report[:-5])
    names.append(label)
    for name in names:
        if os.path.isfile(name):
            try:
                return exif_mod.capture_time(exif_mod.file_tags(name))
            except (ResectError, OSError):
                return None
    return None


def stac(block) -> str:
    now = utc_now()
    items = [_stac_item(eo, data, label, now) for eo, data, label in block]
    out = items[0] if len(items) == 1 else {"type": "FeatureCollection", "features": items}
    return json.dumps(out, indent=2) + "\n"


def export(reports, to: str, path=None, angles: Optional[str] = None,
           notes: Optional[List[str]] = None) -> str:
    """Export ``reports`` (dicts or JSON paths) ``to`` one of :data:`FORMATS`; write ``path`` atomically.

    Returns the text.  ``angles`` ("opk" or "ypr") only for ``metashape``.  ``notes``: a list
    that gets a sentence for the labels not taken from a report's ``image`` key (the report
    file's name, or ``image_N``), :func:`label_notes`.
    """
    if to not in FORMATS:
        raise ResectError(N_("export: unknown format {to!r} (use {formats})").format(
            to=to, formats=", ".join(FORMATS)), field="to")
    if angles is not None and to != "metashape":
        raise ResectError(N_("export: --angles applies to the metashape format only"), field="angles")
    block = _load(reports)
    if notes is not None:
        notes.extend(label_notes(block))
    if to == "geotxt":
        text = geotxt(block)
    elif to == "metashape":
        text = metashape(block, angles or "opk")
    elif to == "geopose":
        text = geopose(block)
    else:
        text = stac(block)
    if path is not None:
        try:
            write_text_atomic(path, text)
        except OSError as exc:
            raise ResectError(N_("{path}: cannot write ({strerror})").format(
                path=path, strerror=exc.strerror), path=os.fspath(path)) from None
    return text


__all__: Iterable[str] = ["export", "FORMATS"]
