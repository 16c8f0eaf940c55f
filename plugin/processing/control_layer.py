"""Control points from a QGIS point layer or table: field choices, defaults, reading.

Each column may be chosen explicitly; when it is not, the name is recognised the way the GCP CSV
header is: ``id``/``name``/``point``; photo ``x``, ``y`` (mm) or ``col``, ``row``
(pixels); ground ``X``, ``Y``, ``Z`` (or easting/northing/height names); ``use``/``role``.
On a point layer the ground X, Y default to the geometry and Z to the geometry's Z (then to a
Z field).  QGIS's delimited-text reader renames ``X``, ``Y`` to ``X_1``, ``Y_1`` when ``x``, ``y``
exist (field names are unique case-insensitively), so those names are recognised too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Tuple

import numpy as np

from ...core import ControlPoints, ResectError
from ...core.control import CONTROL, parse_use

UNIT_AUTO, UNIT_MM, UNIT_PX = "auto", "mm", "px"
_IMAGE_NAMES = {UNIT_MM: (("x", "y"), ("photo_x", "photo_y")),
                UNIT_PX: (("col", "row"), ("column", "row"))}
_ID_NAMES = ("id", "name", "point", "point_id", "pid")
_X_NAMES = ("e", "east", "easting", "lon", "longitude")
_Y_NAMES = ("n", "north", "northing", "lat", "latitude")
_Z_NAMES = ("Z", "z", "h", "height", "elevation", "alt", "altitude")
_USE_NAMES = ("use", "role")


@dataclass(frozen=True)
class FieldChoice:
    """Where each coordinate comes from: a field name, or None for the feature id / geometry."""

    id: Optional[str]
    image: Tuple[str, str]
    unit: str  # "mm" (photo x, y) or "px" (pixel col, row)
    ground_xy: Optional[Tuple[str, str]]  # None: the point geometry
    ground_z: Optional[str]  # None: the geometry's Z
    use: Optional[str]
    image_sigma: Tuple[Optional[str], ...] = ()  # (sx, sy) field names or None each; () none
    ground_sigma: Tuple[Optional[str], ...] = ()  # (sX, sY, sZ)

    def describe(self) -> str:
        img = "photo x, y (mm)" if self.unit == UNIT_MM else "pixel col, row"
        xy = "geometry" if self.ground_xy is None else ", ".join(self.ground_xy)
        text = (f"id ← {self.id or 'feature id'}; {img} ← {', '.join(self.image)}; X, Y ← {xy}; "
                f"Z ← {self.ground_z or 'geometry Z'}; use ← {self.use or 'all points'}")
        for label, names in (("image σ", self.image_sigma), ("ground σ", self.ground_sigma)):
            if names:
                text += f"; {label} ← {', '.join(n or '-' for n in names)}"
        return text


def _find(names: Sequence[str], wanted: Sequence[str], case: bool = False) -> Optional[str]:
    """The first field whose name is in ``wanted`` (case-insensitive unless ``case``)."""
    for w in wanted:
        for n in names:
            if (n == w) if case else (n.lower() == w.lower()):
                return n
    return None


def resolve_fields(names: Sequence[str], *, point_geometry: bool, geometry_z: bool,
                   id_field=None, image_x=None, image_y=None, unit=UNIT_AUTO,
                   ground_x=None, ground_y=None, ground_z=None, use_field=None) -> FieldChoice:
    """Complete the user's field choices from the layer's field names; ResectError if impossible."""
    names = list(names)
    for label, value in (("id", id_field), ("image x", image_x), ("image y", image_y),
                         ("ground X", ground_x), ("ground Y", ground_y), ("ground Z", ground_z),
                         ("use", use_field)):
        if value and value not in names:
            raise ResectError(f"{label} field {value!r} is not in the layer (fields: {', '.join(names)})",
                              field=value)
    if unit not in (UNIT_AUTO, UNIT_MM, UNIT_PX):
        raise ResectError(f"image unit: unknown value {unit!r}", field="unit")

    # image coordinates
    if bool(image_x) != bool(image_y):
        raise ResectError("image fields: choose both the x (col) and the y (row) field, or neither",
                          field=image_x or image_y)
    if image_x:
        image = (image_x, image_y)
        if unit == UNIT_AUTO:
            unit = _unit_from_names(image)
            if unit is None:
                raise ResectError(f"image fields {image_x}, {image_y}: choose the image unit "
                                  "(photo x/y in mm or pixel col/row)", field=image_x)
    else:
        found = {u: _pair(names, _IMAGE_NAMES[u], case=(u == UNIT_MM))
                 for u in ((UNIT_MM, UNIT_PX) if unit == UNIT_AUTO else (unit,))}
        found = {u: p for u, p in found.items() if p}
        if not found:
            want = {UNIT_AUTO: "x, y (mm) or col, row (pixels)", UNIT_MM: "x, y (mm)",
                    UNIT_PX: "col, row (pixels)"}[unit]
            raise ResectError(f"no image coordinate fields {want} in the layer: choose the image "
                              f"x and y fields (fields: {', '.join(names)})", field="x")
        if len(found) > 1:
            raise ResectError("the layer has both x, y and col, row fields: choose the image fields "
                              "or the image unit", field="x")
        unit, image = next(iter(found.items()))

    # ground X, Y
    if bool(ground_x) != bool(ground_y):
        raise ResectError("ground fields: choose both the X and the Y field, or neither "
                          "(neither: the point geometry)", field=ground_x or ground_y)
    if ground_x:
        ground_xy = (ground_x, ground_y)
    elif point_geometry:
        ground_xy = None
    else:
        ground_xy = _ground_xy_by_name(names, image)
        if ground_xy is None:
            raise ResectError("no ground X, Y: the layer has no point geometry and no X, Y fields; "
                              "choose the ground X and Y fields", field="X")
    if ground_xy is not None and set(ground_xy) & set(image):
        raise ResectError(f"the same field serves as image and ground coordinate "
                          f"({', '.join(sorted(set(ground_xy) & set(image)))})", field="X")

    # ground Z: explicit field, else geometry Z (when X, Y come from the geometry), else a Z field
    if not ground_z:
        z_field = _find([n for n in names if n not in image], _Z_NAMES, case=True)
        if geometry_z and (ground_xy is None or z_field is None):
            ground_z = None
        elif z_field is not None:
            ground_z = z_field
        else:
            raise ResectError("no ground Z: the layer has no Z field and no geometry Z; choose the "
                              "ground Z field", field="Z")

    id_field = id_field or _find(names, _ID_NAMES)
    use_field = use_field or _find(names, _USE_NAMES)
    # a-priori σ columns, by the GCP CSV's exact (case-sensitive) names
    image_sigma = tuple(n if n in names else None for n in ("sx", "sy"))
    ground_sigma = tuple(n if n in names else None for n in ("sX", "sY", "sZ"))
    return FieldChoice(id=id_field or None, image=image, unit=unit, ground_xy=ground_xy,
                       ground_z=ground_z or None, use=use_field or None,
                       image_sigma=image_sigma if any(image_sigma) else (),
                       ground_sigma=ground_sigma if any(ground_sigma) else ())


def _pair(names, candidates, case):
    for a, b in candidates:
        fa, fb = _find(names, (a,), case), _find(names, (b,), case)
        if fa and fb:
            return (fa, fb)
    return None


def _unit_from_names(image):
    low = tuple(n.lower() for n in image)
    if image in _IMAGE_NAMES[UNIT_MM] or low == ("photo_x", "photo_y"):
        return UNIT_MM
    if low in _IMAGE_NAMES[UNIT_PX]:
        return UNIT_PX
    return None


def _ground_xy_by_name(names, image):
    rest = [n for n in names if n not in image]
    if "X" in rest and "Y" in rest:
        return ("X", "Y")
    if "X_1" in rest and "Y_1" in rest and "x" in names and "y" in names:
        return ("X_1", "Y_1")  # QGIS's delimited-text reader renamed X, Y next to x, y
    fx, fy = _find(rest, _X_NAMES), _find(rest, _Y_NAMES)
    return (fx, fy) if fx and fy else None


# ----------------------------------------------------------------------------- reading
def _is_null(value) -> bool:
    if value is None:
        return True
    is_null = getattr(value, "isNull", None)  # QVariant NULL (QGIS 3.22)
    return bool(is_null()) if callable(is_null) and not isinstance(value, str) else False


def _number(value, pid, field) -> float:
    if _is_null(value) or (isinstance(value, str) and not value.strip()):
        raise ResectError(f"point {pid}: field {field} is empty", point=pid, field=field)
    if isinstance(value, bool):
        raise ResectError(f"point {pid}: field {field} is not a number ({value!r})", point=pid, field=field)
    try:
        number = float(value.strip()) if isinstance(value, str) else float(value)
    except (TypeError, ValueError):
        raise ResectError(f"point {pid}: field {field} is not a number ({value!r})",
                          point=pid, field=field) from None
    if not math.isfinite(number):
        raise ResectError(f"point {pid}: field {field} is not finite ({value!r})", point=pid, field=field)
    return number


def _maybe_number(value, pid, field) -> Optional[float]:
    """An optional cell (a σ): empty or NULL is None, as an empty cell in the GCP CSV."""
    if _is_null(value) or (isinstance(value, str) and not value.strip()):
        return None
    return _number(value, pid, field)


def _point_id(value, fid) -> str:
    if _is_null(value):
        raise ResectError(f"feature {fid}: the id is empty", point=str(fid), field="id")
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    text = str(value).strip()
    if not text:
        raise ResectError(f"feature {fid}: the id is empty", point=str(fid), field="id")
    return text


def read_points(features, fields, choice: FieldChoice,
                tick: Optional[Callable[[int], bool]] = None) -> Optional[ControlPoints]:
    """Build ControlPoints from QgsFeatures.  ``tick(k)`` after each feature; False stops (cancel)."""
    idx = {name: fields.lookupField(name) for name in
           [choice.id, *choice.image, *(choice.ground_xy or ()), choice.ground_z, choice.use,
            *choice.image_sigma, *choice.ground_sigma] if name}
    ids, image, ground, roles, isig, gsig = [], [], [], [], [], []
    for k, feat in enumerate(features):
        attrs = feat.attributes()
        pid = _point_id(attrs[idx[choice.id]], feat.id()) if choice.id else str(feat.id())
        image.append([_number(attrs[idx[n]], pid, n) for n in choice.image])
        if choice.ground_xy is None or choice.ground_z is None:
            vertex = _single_vertex(feat, pid)
        if choice.ground_xy is None:
            xy = [vertex.x(), vertex.y()]
        else:
            xy = [_number(attrs[idx[n]], pid, n) for n in choice.ground_xy]
        if choice.ground_z is None:
            z = vertex.z()
            if not math.isfinite(z):
                raise ResectError(f"point {pid}: the geometry has no Z; choose the ground Z field",
                                  point=pid, field="Z")
        else:
            z = _number(attrs[idx[choice.ground_z]], pid, choice.ground_z)
        ground.append([*xy, z])
        if choice.use:
            value = attrs[idx[choice.use]]
            roles.append(CONTROL if _is_null(value) else
                         parse_use(value if not isinstance(value, float) or not value.is_integer()
                                   else int(value), f"point {pid}, field {choice.use}"))
        else:
            roles.append(CONTROL)
        if choice.image_sigma:
            # as in the GCP CSV: a missing sx is sy and the other way round
            sx, sy = (_maybe_number(attrs[idx[n]], pid, n) if n else None for n in choice.image_sigma)
            sx = sx if sx is not None else (sy if sy is not None else 1.0)
            isig.append([sx, sy if sy is not None else sx])
        if choice.ground_sigma:
            values = (_maybe_number(attrs[idx[n]], pid, n) if n else None for n in choice.ground_sigma)
            gsig.append([0.0 if v is None else v for v in values])
        ids.append(pid)
        if tick is not None and not tick(k):
            return None
    if not ids:
        raise ResectError("the control layer has no features", field="INPUT")
    image_arr, ground_arr = np.array(image), np.array(ground)
    if choice.ground_xy is None and np.allclose(ground_arr[:, :2], image_arr, rtol=0, atol=1e-9):
        raise ResectError("the layer's point geometry holds the image coordinates, not the ground "
                          "X, Y: choose the ground X and Y fields", field="X")
    return ControlPoints(ids=ids, image=image_arr, ground=ground_arr, unit=choice.unit, roles=roles,
                         image_sigma=np.array(isig) if isig else None,
                         ground_sigma=np.array(gsig) if gsig else None)


def _single_vertex(feat, pid, fields="the ground X, Y fields"):
    """The feature's one vertex; a missing geometry's message points to ``fields`` instead."""
    geom = feat.geometry()
    if geom is None or geom.isNull() or geom.isEmpty():
        raise ResectError(f"point {pid}: the feature has no geometry; choose {fields}",
                          point=pid, field="geometry")
    vertices = list(geom.vertices())
    if len(vertices) != 1:
        raise ResectError(f"point {pid}: the geometry is not a single point ({len(vertices)} vertices)",
                          point=pid, field="geometry")
    return vertices[0]
