"""Coordinate reference systems of the ground control: parsing, description, operations (pyproj).

:func:`parse_crs` accepts what users have at hand: an EPSG code (``4547``, ``"4547"``,
``"EPSG:4547"``, any ``AUTHORITY:CODE`` PROJ knows, ``urn:ogc:def:crs:…``), WKT (1 or 2, ESRI
dialect included), a PROJ string (``+proj=utm +zone=32 +datum=WGS84``), PROJJSON, or the path
of a ``.prj``/``.wkt`` file holding WKT.  A bare name is accepted only when it is a CRS's
exact name: PROJ's own lookup matches names loosely ("foo" gives Amersfoort), and a typo must
not become a coordinate system.  Every failure is a :class:`ResectError` naming the input.

The operations the ground frame (:mod:`.ground_frame`) needs are chosen here too: a CRS's
ellipsoid and kind, the transformation to its own geographic 3-D CRS (a conversion, plus a
geoid model for gravity-related heights; never a "ballpark" one) and the one to WGS 84 for
the reported position.
"""

from __future__ import annotations

import os
import re
import warnings
from pathlib import Path

import numpy as np
from pyproj import CRS, Transformer
from pyproj.exceptions import CRSError, ProjError
from pyproj.transformer import TransformerGroup

from .errors import ResectError
from .geodesy import Ellipsoid
from .i18n import N_

# EPSG:4326, IAU_2015:49900, compound EPSG:32632+5773
_AUTH_CODE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*:[A-Za-z0-9_.]+(\+[A-Za-z0-9_.:]+)?$")
_WKT_START = re.compile(r"^\s*[A-Z_0-9]+\s*\[", re.IGNORECASE)
_CRS_FILE_SUFFIXES = (".prj", ".wkt", ".json", ".projjson")
WGS84_3D = "EPSG:4979"


def _short(value, limit: int = 60) -> str:
    text = " ".join(str(value).split())
    return text if len(text) <= limit else text[: limit - 1] + "…"


def parse_crs(value, field: str = "crs") -> CRS:
    """A :class:`pyproj.CRS` from a code, WKT, PROJ string, PROJJSON or a CRS file path."""
    if isinstance(value, CRS):
        return value
    if isinstance(value, bool) or value is None:
        raise ResectError(N_("{field}: no CRS given ({value!r})").format(field=field, value=value),
                          field=field)
    if isinstance(value, int):
        return _from_user_input(f"EPSG:{value}", value, field)
    if isinstance(value, os.PathLike):
        return _from_file(Path(value), field)
    if not isinstance(value, str):
        raise ResectError(N_("{field}: cannot read a CRS from a {type} ({value})").format(
            field=field, type=type(value).__name__, value=_short(value)), field=field)
    text = value.strip()
    if not text:
        raise ResectError(N_("{field}: empty CRS").format(field=field), field=field)
    if text.isdigit():
        return _from_user_input(f"EPSG:{text}", value, field)
    if (_AUTH_CODE.match(text) or text.lower().startswith("urn:ogc:def:crs") or text.startswith("{")
            or text.startswith("+") or text.startswith("proj=") or _WKT_START.match(text)):
        return _from_user_input(text, value, field)
    path = Path(text)
    if text.lower().endswith(_CRS_FILE_SUFFIXES) or path.is_file():
        return _from_file(path, field)
    # a name: only an exact match (case-insensitive) of the CRS PROJ finds for it
    try:
        crs = CRS.from_user_input(text)
    except CRSError:
        crs = None
    if crs is None or crs.name.lower() != text.lower():
        raise ResectError(N_("{field}: {value!r} is not a CRS (give an EPSG code such as EPSG:4326, WKT, a "
                             "PROJ string or a .prj file)").format(field=field, value=_short(value)),
                          field=field)
    return crs


def _from_user_input(text: str, original, field: str) -> CRS:
    try:
        return CRS.from_user_input(text)
    except CRSError as exc:
        raise ResectError(N_("{field}: {value!r} is not a valid CRS ({reason})").format(
            field=field, value=_short(original), reason=_proj_reason(exc)), field=field) from None


def _from_file(path: Path, field: str) -> CRS:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ResectError(N_("{path}: cannot read the CRS file ({reason})").format(
            path=path, reason=exc.strerror),
                          field=field, path=str(path)) from None
    try:
        text = raw.decode("utf-8-sig").strip()
    except UnicodeDecodeError:
        text = raw.decode("latin-1").strip()  # old ESRI .prj files are not always UTF-8
    if not text:
        raise ResectError(N_("{path}: the CRS file is empty").format(path=path), field=field, path=str(path))
    try:
        return CRS.from_user_input(text)
    except CRSError as exc:
        raise ResectError(N_("{path}: not a valid CRS ({reason})").format(
            path=path, reason=_proj_reason(exc)),
                          field=field, path=str(path)) from None


def _proj_reason(exc: Exception) -> str:
    """PROJ's cause without pyproj's echo of the whole input."""
    msg = " ".join(str(exc).split())
    m = re.search(r"\(Internal Proj Error: (?:proj_create: )?(.*)\)\s*$", msg)
    return m.group(1) if m else _short(msg, 120)


def epsg_code(crs: CRS):
    """The EPSG code when PROJ identifies one with certainty, else None."""
    try:
        code = crs.to_epsg(min_confidence=90)
    except CRSError:
        return None
    return int(code) if code is not None else None


def label(crs: CRS) -> str:
    """``EPSG:4547 (CGCS2000 / 3-degree Gauss-Kruger CM 114E)`` — how messages name a CRS."""
    code = epsg_code(crs)
    if code is not None:
        return f"EPSG:{code} ({crs.name})"
    auth = crs.to_authority(min_confidence=90) if not crs.is_compound else None
    if auth:
        return f"{auth[0]}:{auth[1]} ({crs.name})"
    if crs.is_compound:
        codes = [epsg_code(s) for s in crs.sub_crs_list]
        if all(c is not None for c in codes):
            return f"EPSG:{'+'.join(str(c) for c in codes)} ({crs.name})"
        return f"'{crs.name}' [{' + '.join(label(s) for s in crs.sub_crs_list)}]"
    if crs.name.lower() == "unknown":  # a PROJ string: its parameters are its name
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pyproj warns that PROJ strings lose information
            return f"'{_short(crs.to_proj4(), 80)}'"
    return f"'{crs.name}'"


def describe(crs: CRS) -> dict:
    """The report's ``crs`` section: WKT2, EPSG code where known (else null), name."""
    return {"wkt": crs.to_wkt(), "epsg": epsg_code(crs), "name": crs.name}


# ------------------------------------------------------------------ operations between CRSs
def ellipsoid_of(crs: CRS) -> Ellipsoid:
    """The ellipsoid of ``crs``'s datum (semi-major axis in metres, flattening)."""
    ell = crs.ellipsoid
    if ell is None:
        raise ResectError(N_("crs: {crs} has no ellipsoid").format(crs=label(crs)), field="crs")
    a = float(ell.semi_major_metre)
    inv_f = float(ell.inverse_flattening or 0.0)
    f = 1.0 / inv_f if inv_f > 0 else 1.0 - float(ell.semi_minor_metre) / a
    return Ellipsoid(a, f, ell.name)


def horizontal_kind(crs: CRS) -> str:
    """``projected`` or ``geographic``: the kind of ``crs``'s horizontal part (a compound
    CRS's first component); any other kind is refused."""
    horizontal = crs.sub_crs_list[0] if crs.is_compound else crs
    if horizontal.is_projected:
        return "projected"
    if horizontal.is_geographic:
        return "geographic"
    raise ResectError(N_("crs: {crs} is of type {type}; ground control needs a geographic, projected, "
                         "compound or geocentric CRS").format(crs=label(crs), type=crs.type_name),
                      field="crs")


def require_metres(crs: CRS, axes, what: str):
    """Refuse ``axes`` (and a compound CRS's vertical axis) in a unit other than the metre;
    ``what`` begins the message (``frame 'grid'``)."""
    bad = [a for a in axes if a.unit_name and a.unit_conversion_factor != 1.0]
    if crs.is_compound:
        bad += [a for a in crs.sub_crs_list[1].axis_info if a.unit_conversion_factor != 1.0]
    if bad:
        raise ResectError(N_("{what}: {crs} has axes in {unit}; solving in them needs metres (use frame "
                             "'local')").format(what=what, crs=label(crs), unit=bad[0].unit_name),
                          field="frame")


def check_ranges(crs: CRS, ground, ids) -> None:
    """Refuse control coordinates the CRS cannot hold, naming the point and the likely cause.

    Geographic CRS: a latitude beyond ±90° or a longitude outside −180…360° (in the CRS's
    angular unit) — latitude and longitude swapped when most points are out of range and swapping
    them fits every point, projected
    coordinates declared geographic when every point is out of range.  Projected CRS: every
    point inside the CRS's area of use when read as longitude, latitude, and outside it as map
    coordinates — degrees declared projected.  Geocentric CRS: a point more than a tenth of the
    earth's radius below the ellipsoid — not geocentric coordinates.

    Parameters
    ----------
    crs : pyproj.CRS
    ground : ndarray, shape (n, 3)
        X, Y, Z easting/longitude first.
    ids : sequence of str

    Raises
    ------
    ResectError
        ``point`` and ``field`` set, ``code="crs_range"``.
    """
    G = np.asarray(ground, dtype=float).reshape(-1, 3)
    if not len(G):
        return
    X, Y = G[:, 0], G[:, 1]
    horizontal = crs.sub_crs_list[0] if crs.is_compound else crs
    if crs.is_geocentric:
        a = ellipsoid_of(crs).a
        r = np.linalg.norm(G, axis=1)
        k = int(np.argmin(r))
        if r[k] < 0.9 * a:
            raise ResectError(N_("point {id}: ({values}) lies {depth:.0f} km below the surface of the earth: "
                                 "not geocentric coordinates, but {crs} is geocentric (X, Y, Z from the "
                                 "earth's centre, metres); give the CRS the coordinates are in").format(
                id=ids[k], values=", ".join(f"{v:.6g}" for v in G[k]), depth=(a - r[k]) / 1e3,
                crs=label(crs)),
                point=ids[k], field="X", code="crs_range")
    elif horizontal.is_geographic:
        axis = next((x for x in horizontal.axis_info if x.direction.lower() in ("east", "west")),
                    horizontal.axis_info[0])
        unit = axis.unit_name or "degree"
        per_degree = np.pi / 180.0 / (axis.unit_conversion_factor or np.pi / 180.0)  # units per degree
        lat_max, lon_min, lon_max = 90.0 * per_degree, -180.0 * per_degree, 360.0 * per_degree
        bad_lat, bad_lon = np.abs(Y) > lat_max, (X < lon_min) | (X > lon_max)
        bad = bad_lat | bad_lon
        if not bad.any():
            return
        k = int(np.flatnonzero(bad)[0])
        what = N_("{crs} is geographic, X longitude and Y latitude in {unit}s").format(
            crs=label(crs), unit=unit)
        values = dict(id=ids[k], X=X[k], Y=Y[k], what=what, unit=unit, lat_max=lat_max, lon_min=lon_min,
                      lon_max=lon_max)
        if bad.all() and np.all(np.abs(np.c_[X, Y]) > lon_max):
            raise ResectError(N_("point {id}: X = {X:.10g}, Y = {Y:.10g} are not longitude and latitude: "
                                 "they look like projected coordinates (metres), but {what}; give the CRS "
                                 "they are in (a UTM zone, EPSG:326xx, or the national grid)"
                                 ).format(**values), point=ids[k], field="X", code="crs_range")
        # most points out of range, and all in range when swapped: a swap, not a typo
        if (2 * bad.sum() > len(G) and np.all(np.abs(X) <= lat_max)
                and np.all((Y >= lon_min) & (Y <= lon_max))):
            raise ResectError(N_("point {id}: latitude Y = {Y:.10g} is beyond ±{lat_max:g} {unit}s: latitude "
                                 "and longitude look swapped ({what}: longitude first)").format(**values),
                              point=ids[k], field="Y", code="crs_range")
        if bad_lat[k]:
            raise ResectError(N_("point {id}: latitude Y = {Y:.10g} is beyond ±{lat_max:g} {unit}s ({what})"
                                 ).format(**values), point=ids[k], field="Y", code="crs_range")
        raise ResectError(N_("point {id}: longitude X = {X:.10g} is outside {lon_min:g}…{lon_max:g} {unit}s "
                             "({what})").format(**values), point=ids[k], field="X", code="crs_range")
    elif horizontal.is_projected and horizontal.area_of_use is not None:
        w, s, e, n = horizontal.area_of_use.bounds
        margin = 0.5
        if w > e:  # an area across the antimeridian: no simple box
            return
        as_degrees = np.all((X >= w - margin) & (X <= e + margin) & (Y >= s - margin) & (Y <= n + margin))
        if not as_degrees or horizontal.geodetic_crs is None:
            return
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            lon, lat = Transformer.from_crs(horizontal, horizontal.geodetic_crs,
                                            always_xy=True).transform(X, Y)
        lon, lat = np.asarray(lon, dtype=float), np.asarray(lat, dtype=float)
        inside = np.isfinite(lon) & np.isfinite(lat) & (lon >= w - margin) & (lon <= e + margin) & (
            lat >= s - margin) & (lat <= n + margin)
        if not inside.any():
            raise ResectError(N_("point {id}: X = {X:.10g}, Y = {Y:.10g} look like longitude and latitude in "
                                 "degrees (inside the area of {crs} read so, far outside it as map "
                                 "coordinates); give their geographic CRS (EPSG:4326 or the datum's own), or "
                                 "the projected coordinates").format(id=ids[0], X=X[0], Y=Y[0],
                                                                     crs=label(crs)),
                              point=ids[0], field="X", code="crs_range")


def geometry_transformer(crs: CRS, geod3: CRS) -> Transformer:
    """The operation CRS → its own geographic 3-D CRS: a conversion, plus a geoid model for
    gravity-related heights.  Ballpark operations (which treat such heights as ellipsoidal) and
    operations whose grids PROJ lacks are refused with a message naming the grid or the CRSs."""
    src, dst = label(crs), label(geod3)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pyproj warns about missing grids; we say it better
            group = TransformerGroup(crs, geod3, always_xy=True, allow_ballpark=False)
    except ProjError as exc:
        raise ResectError(N_("crs: PROJ cannot transform {source} to {target} ({reason})").format(
            source=src, target=dst, reason=_first_line(exc)), field="crs", code="crs_transform") from None
    usable = [t for t in group.transformers if "ballpark" not in t.description.lower()]
    if usable:
        return usable[0]
    grids = []
    for op in group.unavailable_operations:
        for g in op.grids:
            if not g.available and g.short_name not in grids:
                grids.append(g.short_name)
    vertical = crs.sub_crs_list[1].name if crs.is_compound else None
    if grids:
        template = (N_("crs: {source}: the heights ({vertical}) need the grid {grids}, which PROJ does not "
                       "have (no network here); install it in a PROJ data directory, or give the control "
                       "with ellipsoidal heights") if vertical else
                    N_("crs: {source}: it needs the grid {grids}, which PROJ does not have (no network "
                       "here); install it in a PROJ data directory, or give the control with ellipsoidal "
                       "heights"))
        raise ResectError(template.format(source=src, vertical=vertical, grids=" or ".join(grids)),
                          field="crs", code="crs_grid_missing")
    if vertical:
        raise ResectError(N_("crs: PROJ knows no transformation from {source} to {target}: nothing converts "
                             "'{vertical}' heights to ellipsoidal heights (PROJ would only treat them as "
                             "ellipsoidal); give ellipsoidal heights, or the horizontal CRS alone to take Z "
                             "as ellipsoidal").format(source=src, target=dst, vertical=vertical),
                          field="crs", code="crs_transform")
    raise ResectError(N_("crs: PROJ cannot transform {source} to {target}").format(source=src, target=dst),
                      field="crs", code="crs_transform")


def wgs84_transformer(src: CRS, probe_point):
    """src → WGS 84 (3-D) for the reported position; (None, notes) when PROJ cannot.

    A datum transformation whose grid is missing gives inf at ``probe_point`` (a point of the
    block in ``src``); then the ballpark one is used, and a note says so."""
    notes = []
    dst = CRS.from_user_input(WGS84_3D)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            strict = Transformer.from_crs(src, dst, always_xy=True, allow_ballpark=False)
            probe = strict.transform(*probe_point)
        if np.all(np.isfinite(probe)):
            return strict, notes
    except ProjError:
        pass
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loose = Transformer.from_crs(src, dst, always_xy=True)
    except ProjError as exc:
        notes.append(("crs_no_wgs84", N_("PROJ cannot transform {source} to {target} ({reason}): "
                                         "position_wgs84 is null").format(
            source=label(src), target=label(dst), reason=_first_line(exc))))
        return None, notes
    notes.append(("crs_wgs84_ballpark", N_(
        "PROJ knows no datum transformation from {source} to WGS 84: position_wgs84 takes the two datums as "
        "coinciding (a ballpark value: decimetres to metres off, depending on the datum)").format(
        source=label(src))))
    return loose, notes


def to_3d(crs: CRS) -> CRS:
    """``crs`` with an ellipsoidal height axis where PROJ can add one, else ``crs`` itself."""
    try:
        return crs.to_3d()
    except Exception:  # noqa: BLE001 - pyproj raises various errors for CRSs it cannot extend
        return crs


def _first_line(exc: Exception) -> str:
    text = " ".join(str(exc).split())
    return text[:200]


__all__ = ["WGS84_3D", "check_ranges", "describe", "ellipsoid_of", "epsg_code", "geometry_transformer",
           "horizontal_kind", "label", "parse_crs", "require_metres", "to_3d", "wgs84_transformer"]
