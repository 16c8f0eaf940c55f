"""The named keys of the ``EXTERIOR_ORIENTATION`` metadata domain, and back.

In the style of GDAL's RPC domain: one key per quantity, numbers as text, lists separated by
single spaces.  Every float is written with Python's ``repr`` (the shortest text that reads back
to the same double), so a write → read round trip is exact.  The Resect XMP namespace carries
the same fields under the CamelCase names of :data:`XMP_NAMES`.

Keys (absent when the report has no value for them):

=========================  ========================================================================
RESECT_VERSION, TIMESTAMP  writer version; UTC time of the write (ISO 8601, ``Z``)
METHOD, N_POINTS, N_USED,  how the result was obtained
CONVERGED
FRAME                      ``cartesian`` (no CRS), ``local`` (topocentric ENU) or ``grid``
CRS, CRS_EPSG, CRS_NAME    the input CRS as WKT2, its EPSG code where known, its name
X, Y, Z                    projection centre in the input CRS (easting/longitude first)
X_STD, Y_STD, Z_STD        their σ, CRS units
ROTATION_MATRIX            R row-major (a1 a2 a3 b1 b2 b3 c1 c2 c3): image vectors
                           (x − x0, y − y0, −f) → ground directions in the input CRS grid
ANGLES, ANGLES_NAMES,      the three angles in the order of ANGLES_NAMES, their convention
ANGLES_CONVENTION,         (``pok`` R = Rφ·Rω·Rκ, ``opk`` R = Rx(ω)·Ry(φ)·Rz(κ)), unit
ANGLES_UNIT, ANGLES_STD    (deg, rad, gon) and σ
SIGMA0, SIGMA0_UNIT        a-posteriori σ0 of unit weight, photo mm
PARAMETERS, COVARIANCE,    the adjustment's parameter names and 6×6 matrices (row-major)
CORRELATION
LATITUDE, LONGITUDE,       the centre in WGS 84, ellipsoidal height in metres
ELLIPSOIDAL_HEIGHT
ENU_ORIGIN, ENU_ORIGIN_    origin of the local solving frame (lat lon h; ECEF X Y Z; its datum)
ECEF, ENU_ORIGIN_DATUM
ORTHOMETRIC_HEIGHT,        the centre's height above the EGM96 geoid (metres), its undulation N
GEOID_UNDULATION,          (H = ELLIPSOIDAL_HEIGHT − N) and the model used; absent without the
GEOID_MODEL                geoid grid
ROTATION_MATRIX_ENU        R relative to East-North-Up at the projection centre, row-major
POSITION_STD_ENU           σ of the centre along East, North, Up (metres)
FOCAL_LENGTH,              interior orientation used: mm; principal point x0 y0 (mm, from the
PRINCIPAL_POINT,           image centre, y up); pixel size px py (mm); image width height (px);
PIXEL_SIZE, IMAGE_SIZE,    Brown correction k1 k2 k3 p1 p2 of measured photo coordinates
DISTORTION, CAMERA_NAME
=========================  ========================================================================
"""

from __future__ import annotations

import datetime as _dt
import math
from collections import OrderedDict
from typing import Dict, Optional

from ..errors import ResectError
from ..i18n import N_
from ..rotation import angle_names
from ..version import __version__
from .orientation import ExteriorOrientation

DOMAIN = "EXTERIOR_ORIENTATION"
ROTATION_DEFINITION = ("row-major R: image vectors (x-x0, y-y0, -f) to ground directions; "
                       "camera coordinates = R^T (P - C)")
DISTORTION_MODEL = ("Brown correction of measured photo coordinates (mm): xc = x + xb(k1 r2 + k2 r4 + k3 r6)"
                    " + p1(r2 + 2 xb2) + 2 p2 xb yb, yc likewise")

# GDAL key → XMP property name of the Resect namespace
XMP_NAMES = OrderedDict((k, v) for k, v in (
    ("RESECT_VERSION", "ResectVersion"), ("TIMESTAMP", "Timestamp"), ("METHOD", "Method"),
    ("N_POINTS", "NPoints"), ("N_USED", "NUsed"), ("CONVERGED", "Converged"), ("FRAME", "Frame"),
    ("CRS", "CRS"), ("CRS_EPSG", "CRSEPSG"), ("CRS_NAME", "CRSName"),
    ("X", "X"), ("Y", "Y"), ("Z", "Z"), ("X_STD", "XStd"), ("Y_STD", "YStd"), ("Z_STD", "ZStd"),
    ("ROTATION_MATRIX", "RotationMatrix"), ("ROTATION_MATRIX_DEFINITION", "RotationMatrixDefinition"),
    ("ANGLES", "Angles"), ("ANGLES_NAMES", "AnglesNames"), ("ANGLES_CONVENTION", "AnglesConvention"),
    ("ANGLES_UNIT", "AnglesUnit"), ("ANGLES_STD", "AnglesStd"),
    ("SIGMA0", "Sigma0"), ("SIGMA0_UNIT", "Sigma0Unit"),
    ("PARAMETERS", "Parameters"), ("COVARIANCE", "Covariance"), ("CORRELATION", "Correlation"),
    ("LATITUDE", "Latitude"), ("LONGITUDE", "Longitude"), ("ELLIPSOIDAL_HEIGHT", "EllipsoidalHeight"),
    ("ORTHOMETRIC_HEIGHT", "OrthometricHeight"), ("GEOID_UNDULATION", "GeoidUndulation"),
    ("GEOID_MODEL", "GeoidModel"),
    ("ENU_ORIGIN", "ENUOrigin"), ("ENU_ORIGIN_ECEF", "ENUOriginECEF"),
    ("ENU_ORIGIN_DATUM", "ENUOriginDatum"), ("ROTATION_MATRIX_ENU", "RotationMatrixENU"),
    ("POSITION_STD_ENU", "PositionStdENU"),
    ("FOCAL_LENGTH", "FocalLength"), ("PRINCIPAL_POINT", "PrincipalPoint"), ("PIXEL_SIZE", "PixelSize"),
    ("IMAGE_SIZE", "ImageSize"), ("DISTORTION", "Distortion"), ("DISTORTION_MODEL", "DistortionModel"),
    ("CAMERA_NAME", "CameraName"),
))
GDAL_NAMES = {v: k for k, v in XMP_NAMES.items()}
_DISTORTION = ("k1", "k2", "k3", "p1", "p2")


def fmt(x) -> str:
    """Shortest exact text of a float (repr), ints as ints."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    return repr(float(x))


def fmt_list(values) -> str:
    return " ".join(fmt(v) for v in values)


def utc_now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def encode(eo: ExteriorOrientation, timestamp: Optional[str] = None, height=None) -> OrderedDict[str, str]:
    """An :class:`ExteriorOrientation` → ordered {GDAL key: text}.

    ``height``: :func:`.geoid.egm96`'s (H, N, model) of the centre, when known.
    """
    out: OrderedDict[str, str] = OrderedDict()

    def put(key, value):
        if value is not None:
            out[key] = value

    put("RESECT_VERSION", __version__)
    put("TIMESTAMP", timestamp or utc_now())
    put("METHOD", eo.method)
    put("N_POINTS", fmt(eo.n_points))
    put("N_USED", None if eo.n_used is None else fmt(eo.n_used))
    put("CONVERGED", None if eo.converged is None else fmt(eo.converged))
    put("FRAME", eo.frame)
    put("CRS", eo.crs_wkt)
    put("CRS_EPSG", None if eo.crs_epsg is None else fmt(eo.crs_epsg))
    put("CRS_NAME", eo.crs_name)
    for k, v in zip(("X", "Y", "Z"), eo.position):
        put(k, fmt(v))
    if eo.position_std is not None:
        for k, v in zip(("X_STD", "Y_STD", "Z_STD"), eo.position_std):
            put(k, fmt(v))
    put("ROTATION_MATRIX", fmt_list(v for row in eo.rotation for v in row))
    put("ROTATION_MATRIX_DEFINITION", ROTATION_DEFINITION)
    put("ANGLES", fmt_list(eo.angles))
    put("ANGLES_NAMES", " ".join(eo.angle_names))
    put("ANGLES_CONVENTION", eo.convention)
    put("ANGLES_UNIT", eo.unit)
    put("ANGLES_STD", None if eo.angles_std is None else fmt_list(eo.angles_std))
    put("SIGMA0", None if eo.sigma0 is None else fmt(eo.sigma0))
    put("SIGMA0_UNIT", None if eo.sigma0 is None else "mm")
    put("PARAMETERS", None if eo.parameters is None else " ".join(eo.parameters))
    for key, m in (("COVARIANCE", eo.covariance), ("CORRELATION", eo.correlation)):
        put(key, None if m is None else fmt_list(v for row in m for v in row))
    if eo.wgs84 is not None:
        put("LATITUDE", fmt(eo.wgs84[0]))
        put("LONGITUDE", fmt(eo.wgs84[1]))
        put("ELLIPSOIDAL_HEIGHT", fmt(eo.wgs84[2]))
        if height is not None:
            put("ORTHOMETRIC_HEIGHT", fmt(height[0]))
            put("GEOID_UNDULATION", fmt(height[1]))
            put("GEOID_MODEL", height[2])
    put("ENU_ORIGIN", None if eo.enu_origin is None else fmt_list(eo.enu_origin))
    put("ENU_ORIGIN_ECEF", None if eo.enu_origin_ecef is None else fmt_list(eo.enu_origin_ecef))
    put("ENU_ORIGIN_DATUM", eo.enu_origin_datum)
    if eo.rotation_enu is not None:
        put("ROTATION_MATRIX_ENU", fmt_list(v for row in eo.rotation_enu for v in row))
    put("POSITION_STD_ENU", None if eo.position_std_enu is None else fmt_list(eo.position_std_enu))
    cam = eo.camera
    put("FOCAL_LENGTH", fmt(cam["focal_length"]))
    put("PRINCIPAL_POINT", fmt_list(cam["principal_point"]))
    put("PIXEL_SIZE", fmt_list(cam["pixel_size"]) if cam.get("pixel_size") else None)
    if cam.get("width") is not None and cam.get("height") is not None:
        put("IMAGE_SIZE", fmt_list((cam["width"], cam["height"])))
    put("DISTORTION", fmt_list(cam["distortion"][k] for k in _DISTORTION))
    put("DISTORTION_MODEL", DISTORTION_MODEL)
    put("CAMERA_NAME", cam.get("name") or None)
    return out


# -- back ----------------------------------------------------------------------------------------
def _floats(text, n, key, source):
    parts = text.split()
    if len(parts) != n:
        numbers = f"{n} number{'s' if n != 1 else ''}"
        raise ResectError(N_("{source}: key {key} must hold {numbers}, found {found}").format(
                              source=source, key=key, numbers=numbers, found=len(parts)), field=key)
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ResectError(N_("{source}: key {key} holds a value that is not a number").format(
                              source=source, key=key), field=key) from None
    bad = [p for p, v in zip(parts, values) if not math.isfinite(v)]
    if bad:  # Resect never writes one: a hand edit or damage
        raise ResectError(N_("{source}: key {key} holds {bad!r}, not a finite number").format(
                              source=source, key=key, bad=bad[0]), field=key)
    return values


def _float(text, key, source):
    return _floats(text, 1, key, source)[0]


def _int(text, key, source):
    try:
        return int(text)
    except ValueError:
        raise ResectError(N_("{source}: key {key} must be a whole number, got {text!r}").format(
                              source=source, key=key, text=text), field=key) from None


def _rows(values, n):
    return [values[i * n:(i + 1) * n] for i in range(n)]


def decode(items: Dict[str, str], source: str = "metadata") -> Optional[dict]:
    """{GDAL key: text} → the report subset they hold (the report's key names), or None if empty.

    The result has the report's own shapes: ``position``, ``rotation_matrix``, ``angles``
    {convention, unit, names…}, ``camera`` {…}, ``crs`` {wkt, epsg, name}, ``attitude.enu``…
    """
    if not items:
        return None
    g = items.get
    for key in ("X", "Y", "Z", "ROTATION_MATRIX", "ANGLES", "ANGLES_CONVENTION", "ANGLES_UNIT",
                "FOCAL_LENGTH"):
        if key not in items:
            raise ResectError(N_("{source}: the {domain} metadata lacks the key {key}").format(
                                  source=source, domain=DOMAIN, key=key), field=key)
    conv = g("ANGLES_CONVENTION")
    try:
        names = angle_names(conv)
    except ResectError:
        raise ResectError(N_("{source}: unknown ANGLES_CONVENTION {conv!r}").format(
                              source=source, conv=conv),
                          field="ANGLES_CONVENTION") from None
    out = {"resect_version": g("RESECT_VERSION"), "timestamp": g("TIMESTAMP"), "method": g("METHOD")}
    if "N_POINTS" in items:
        out["n_points"] = _int(g("N_POINTS"), "N_POINTS", source)
    if "N_USED" in items:
        out["n_used"] = _int(g("N_USED"), "N_USED", source)
    if "CONVERGED" in items:
        out["converged"] = g("CONVERGED").strip().lower() == "true"
    out["frame"] = g("FRAME")
    out["position"] = [_float(g(k), k, source) for k in ("X", "Y", "Z")]
    if all(k in items for k in ("X_STD", "Y_STD", "Z_STD")):
        out["position_std"] = [_float(g(k), k, source) for k in ("X_STD", "Y_STD", "Z_STD")]
    out["rotation_matrix"] = _rows(_floats(g("ROTATION_MATRIX"), 9, "ROTATION_MATRIX", source), 3)
    vals = _floats(g("ANGLES"), 3, "ANGLES", source)
    out["angles"] = {"convention": conv, "unit": g("ANGLES_UNIT"), **dict(zip(names, vals))}
    if "ANGLES_STD" in items:
        std = _floats(g("ANGLES_STD"), 3, "ANGLES_STD", source)
        out["angles_std"] = {"convention": conv, "unit": g("ANGLES_UNIT"), **dict(zip(names, std))}
    if "SIGMA0" in items:
        out["sigma0"] = _float(g("SIGMA0"), "SIGMA0", source)
    if "PARAMETERS" in items:
        out["parameters"] = g("PARAMETERS").split()
    n = len(out.get("parameters") or ()) or 6
    for key in ("COVARIANCE", "CORRELATION"):
        if key in items:
            out[key.lower()] = _rows(_floats(g(key), n * n, key, source), n)
    if "CRS" in items:
        epsg = g("CRS_EPSG")
        out["crs"] = {"wkt": g("CRS"), "epsg": None if epsg is None else _int(epsg, "CRS_EPSG", source),
                      "name": g("CRS_NAME")}
    else:
        out["crs"] = None
    if all(k in items for k in ("LATITUDE", "LONGITUDE", "ELLIPSOIDAL_HEIGHT")):
        out["position_wgs84"] = {"lat": _float(g("LATITUDE"), "LATITUDE", source),
                                 "lon": _float(g("LONGITUDE"), "LONGITUDE", source),
                                 "h": _float(g("ELLIPSOIDAL_HEIGHT"), "ELLIPSOIDAL_HEIGHT", source)}
    else:
        out["position_wgs84"] = None
    if "ENU_ORIGIN" in items:
        lat, lon, h = _floats(g("ENU_ORIGIN"), 3, "ENU_ORIGIN", source)
        out["enu_origin"] = {"lat": lat, "lon": lon, "h": h}
        if "ENU_ORIGIN_ECEF" in items:
            out["enu_origin"]["ecef"] = _floats(g("ENU_ORIGIN_ECEF"), 3, "ENU_ORIGIN_ECEF", source)
        if "ENU_ORIGIN_DATUM" in items:
            out["enu_origin"]["datum"] = g("ENU_ORIGIN_DATUM")
    if "ROTATION_MATRIX_ENU" in items:
        out["attitude"] = {"enu": {"rotation_matrix": _rows(
            _floats(g("ROTATION_MATRIX_ENU"), 9, "ROTATION_MATRIX_ENU", source), 3)}}
    if "POSITION_STD_ENU" in items:
        out["position_std_enu"] = _floats(g("POSITION_STD_ENU"), 3, "POSITION_STD_ENU", source)
    cam = {"focal_length": _float(g("FOCAL_LENGTH"), "FOCAL_LENGTH", source)}
    cam["principal_point"] = _floats(g("PRINCIPAL_POINT") or "0 0", 2, "PRINCIPAL_POINT", source)
    if "PIXEL_SIZE" in items:
        cam["pixel_size"] = _floats(g("PIXEL_SIZE"), 2, "PIXEL_SIZE", source)
    if "IMAGE_SIZE" in items:
        w, h = g("IMAGE_SIZE").split()
        cam["width"], cam["height"] = _int(w, "IMAGE_SIZE", source), _int(h, "IMAGE_SIZE", source)
    if "DISTORTION" in items:
        cam["distortion"] = dict(zip(_DISTORTION, _floats(g("DISTORTION"), 5, "DISTORTION", source)))
    if "CAMERA_NAME" in items:
        cam["name"] = g("CAMERA_NAME")
    out["camera"] = cam
    return out
