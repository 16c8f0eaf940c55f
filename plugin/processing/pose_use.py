"""What the algorithms that use a solved pose share: the report, the DEM layer, point tables, help.

``resect:project``, ``resect:monoplot``, ``resect:footprint`` and ``resect:ortho`` read a report
JSON (:class:`resect.core.pose.Pose`), a DEM raster layer (:func:`resect.core.dem.read_dem`) and
points from a layer or table; this module turns those QGIS parameters into core inputs and
leaves every computation to the core.
"""

from __future__ import annotations

from typing import List, Optional, Tuple

import numpy as np
from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsCsException,
    QgsPointXY,
    QgsProcessingParameterBand,
    QgsProcessingParameterCrs,
    QgsProcessingParameterFile,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterLayer,
    QgsWkbTypes,
)

from ...core import ResectError
from ...core.i18n import translate_message
from .base import ResectAlgorithm, given, tr
from .compat import FLAG_ADVANCED, GEOM_NULL, GEOM_POINT, GEOM_UNKNOWN, NUMBER_DOUBLE, WKT2
from .control_layer import _find, _number, _point_id, _single_vertex
from .metadata_algorithm import check_report

_ID_NAMES = ("id", "name", "point", "point_id", "pid")
_X_NAMES = ("X", "x", "e", "east", "easting", "lon", "longitude")
_Y_NAMES = ("Y", "y", "n", "north", "northing", "lat", "latitude")
_Z_NAMES = ("Z", "z", "h", "height", "elevation", "alt", "altitude")

UNIT_AUTO, UNIT_PX, UNIT_MM, UNIT_GEOMETRY = "auto", "px", "mm", "geometry"
IMAGE_UNITS = (UNIT_AUTO, UNIT_PX, UNIT_MM, UNIT_GEOMETRY)


def pose_help() -> str:
    """The coordinates, heights and DEM conventions the four algorithms share (HTML)."""
    return tr(
        "<h3>Coordinates and heights</h3><ul>"
        "<li><b>Report</b>: the JSON of <i>Space resection from control points</i> or "
        "<code>resect solve --format json</code>. Ground coordinates are in the <i>report's CRS</i> "
        "(easting/longitude first); outputs are written in it.</li>"
        "<li><b>Heights</b> are in the report's height system: ellipsoidal for a 2-D or 3-D CRS (as "
        "the solve took them), gravity-related for a compound CRS (e.g. EPSG:32632+5773).</li>"
        "<li><b>DEM</b>: any raster GDAL reads, in any CRS, one band of heights at the pixel centres, "
        "bilinear between them. Its heights are converted to the report's height system through PROJ "
        "when its CRS says which they are (a compound or 3-D CRS; a missing geoid grid is an error); "
        "a 2-D CRS says nothing, and its heights are then taken to be in the report's system (the log "
        "says so). <i>DEM CRS</i> overrides the file's own.</li>"
        "<li><b>Pixels</b> (col, row) are in the raw image, lens distortion included.</li></ul>")


def _is_point_layer(source) -> bool:
    return QgsWkbTypes.geometryType(source.wkbType()) == GEOM_POINT


def _check_layer_kind(source, name: str) -> None:
    if QgsWkbTypes.geometryType(source.wkbType()) not in (GEOM_POINT, GEOM_NULL, GEOM_UNKNOWN):
        raise ResectError(f"{name}: must be a point layer or a table, not "
                          f"{QgsWkbTypes.displayString(source.wkbType())}", field=name)


def _field(names, chosen, wanted, what, case=False):
    """A chosen field (checked to exist) or the first of ``wanted`` by name; None if neither."""
    if chosen:
        if chosen not in names:
            raise ResectError(f"{what} field {chosen!r} is not in the layer (fields: {', '.join(names)})",
                              field=chosen)
        return chosen
    return _find(names, wanted, case)


class PoseAlgorithm(ResectAlgorithm):
    """Base of the algorithms that use a solved pose: the report, the DEM, points from a source."""

    REPORT = "REPORT"
    DEM, DEM_BAND, DEM_SIGMA, DEM_CRS = "DEM", "DEM_BAND", "DEM_SIGMA", "DEM_CRS"

    def group(self):
        return tr("Image and ground")

    def groupId(self):
        return "imageground"

    # ------------------------------------------------------------------ the report
    def add_report(self) -> None:
        self.add(QgsProcessingParameterFile(
            self.REPORT, tr("Report (JSON from Space resection or resect solve)"), extension="json"))

    def report(self, parameters, context):
        """(Pose, the report's CRS as a QgsCoordinateReferenceSystem, invalid without one)."""
        from ...core.pose import Pose

        path = self.parameterAsFile(parameters, self.REPORT, context)
        data = check_report(path)
        pose = Pose.from_report(data, path)
        return pose, report_crs(data)

    # ------------------------------------------------------------------ the DEM
    def add_dem(self, optional: bool, sigma: bool = False) -> None:
        label = tr("DEM (heights; empty: the level surface below)") if optional else tr("DEM (heights)")
        self.add(QgsProcessingParameterRasterLayer(self.DEM, label, optional=optional))
        self.add(QgsProcessingParameterBand(self.DEM_BAND, tr("DEM band"), defaultValue=1,
                                            parentLayerParameterName=self.DEM, optional=True))
        advanced = [QgsProcessingParameterCrs(
            self.DEM_CRS, tr("DEM CRS (overrides the file's; a compound CRS states its heights' datum)"),
            optional=True)]
        if sigma:
            advanced.insert(0, QgsProcessingParameterNumber(
                self.DEM_SIGMA, tr("DEM vertical accuracy (1σ, m; empty: not stated)"), NUMBER_DOUBLE,
                optional=True))
        for p in advanced:
            p.setFlags(p.flags() | FLAG_ADVANCED)
            self.add(p)

    def dem_source(self, parameters, context) -> Optional[str]:
        """The GDAL name of the DEM layer, or None when none is given."""
        if not given(parameters.get(self.DEM)):
            return None
        layer = self.parameterAsRasterLayer(parameters, self.DEM, context)
        if layer is None or not layer.isValid():
            raise ResectError(f"DEM: cannot open {parameters.get(self.DEM)!r} as a raster layer", field="DEM")
        provider = layer.providerType()
        if provider != "gdal":
            raise ResectError(f"DEM: the layer {layer.name()!r} is a {provider} layer; a DEM must be a "
                              "raster GDAL reads (a file)", field="DEM")
        return layer.source()

    def dem_options(self, parameters, context) -> dict:
        """read_dem()'s band, sigma and crs from the parameters, each checked."""
        options = {}
        if given(parameters.get(self.DEM_BAND)):
            band = number(self, parameters, self.DEM_BAND, context, integer=True)
            if band < 1:
                raise ResectError(f"DEM_BAND: must be a band number from 1, got {band}", field="DEM_BAND")
            options["band"] = band
        if self.parameterDefinition(self.DEM_SIGMA) is not None:
            sigma = number(self, parameters, self.DEM_SIGMA, context)
            if sigma is not None and not sigma >= 0:
                raise ResectError(f"DEM_SIGMA: must be a number ≥ 0, got {sigma}", field="dem_sigma")
            options["sigma"] = sigma
        if given(parameters.get(self.DEM_CRS)):
            crs = self.parameterAsCrs(parameters, self.DEM_CRS, context)
            if not crs.isValid():
                raise ResectError(f"DEM_CRS: {parameters.get(self.DEM_CRS)!r} is not a known CRS",
                                  field="DEM_CRS")
            options["crs"] = crs.toWkt(WKT2)
        return options

    def read_dem(self, parameters, context, feedback=None):
        """The DEM in memory (:func:`resect.core.dem.read_dem`), or None when none is given."""
        from ...core.dem import read_dem

        name = self.dem_source(parameters, context)
        if name is None:
            return None
        dem = read_dem(name, **self.dem_options(parameters, context))
        if feedback is not None:
            feedback.pushInfo(tr("DEM {}: {} × {} posts").format(name, dem.shape[1], dem.shape[0]))
        return dem

    # ------------------------------------------------------------------ point sources
    def source(self, parameters, name, context):
        source = self.parameterAsSource(parameters, name, context)
        if source is None:
            raise ResectError(f"{name}: cannot open {parameters.get(name)!r} as a layer or table", field=name)
        _check_layer_kind(source, name)
        return source

    def choice(self, parameters, name, context) -> Optional[str]:
        return self.parameterAsString(parameters, name, context) or None


def number(alg, parameters, name, context, integer: bool = False):
    """A number parameter, None when not set; text from qgis_process is checked (parameterAsDouble
    would make 'abc' a 0)."""
    value = parameters.get(name)
    if not given(value):
        return None
    if isinstance(value, str):
        try:
            v = float(value)
        except ValueError:
            raise ResectError(f"{name}: {value!r} is not a number", field=name) from None
        if integer and not v.is_integer():
            raise ResectError(f"{name}: {value!r} is not a whole number", field=name)
    return alg.parameterAsInt(parameters, name, context) if integer else \
        alg.parameterAsDouble(parameters, name, context)


def report_crs(report: dict) -> QgsCoordinateReferenceSystem:
    """The report's CRS for QGIS (by its EPSG code where it has one), invalid without a CRS."""
    crs = report.get("crs")
    if not isinstance(crs, dict) or not crs.get("wkt"):
        return QgsCoordinateReferenceSystem()
    epsg = crs.get("epsg")
    if isinstance(epsg, int) and not isinstance(epsg, bool):
        out = QgsCoordinateReferenceSystem(f"EPSG:{epsg}")
        if out.isValid():
            return out
    return QgsCoordinateReferenceSystem.fromWkt(crs["wkt"])


# ---------------------------------------------------------------------------- ground points
def resolve_ground(source, *, id_field=None, x_field=None, y_field=None, z_field=None):
    """Where id, X, Y, Z come from: (id field or None, (X, Y) fields or None for the geometry,
    Z field or None for the geometry's Z)."""
    names = source.fields().names()
    point = _is_point_layer(source)
    if bool(x_field) != bool(y_field):
        raise ResectError("FIELD_X, FIELD_Y: choose both the X and the Y field, or neither (neither: the "
                          "point geometry)", field=x_field or y_field)
    if x_field:
        xy = (_field(names, x_field, (), "X"), _field(names, y_field, (), "Y"))
    elif point:
        xy = None
    else:
        fx, fy = _find(names, _X_NAMES), _find(names, _Y_NAMES)
        if not (fx and fy):
            raise ResectError("INPUT: no ground X, Y: the table has no point geometry and no X, Y fields; "
                              f"choose FIELD_X and FIELD_Y (fields: {', '.join(names)})", field="X")
        xy = (fx, fy)
    z = _field(names, z_field, (), "Z") if z_field else None
    if z is None:
        named = _find([n for n in names if n not in (xy or ())], _Z_NAMES, case=True)
        if xy is None and QgsWkbTypes.hasZ(source.wkbType()):
            named = None  # the geometry's Z
        elif named is None:
            raise ResectError("INPUT: no ground Z: the layer has no Z field and no geometry Z; choose "
                              "FIELD_Z", field="Z")
        z = named
    return _field(names, id_field, _ID_NAMES, "id"), xy, z


def read_ground(source, choice, transform=None, feedback=None):
    """(ids, (n, 3) X, Y, Z) from the features; None when cancelled.  ``transform`` (a
    QgsCoordinateTransform) takes the geometry's X, Y to the report's CRS; Z stays as given."""
    id_field, xy, z_field = choice
    fields = source.fields()
    idx = {n: fields.lookupField(n) for n in (id_field, *(xy or ()), z_field) if n}
    ids: List[str] = []
    rows: List[Tuple[float, float, float]] = []
    total = max(source.featureCount(), 1)
    for k, feat in enumerate(source.getFeatures()):
        attrs = feat.attributes()
        pid = _point_id(attrs[idx[id_field]], feat.id()) if id_field else str(feat.id())
        vertex = _vertex(feat, pid) if xy is None or z_field is None else None
        if xy is None:
            X, Y = vertex.x(), vertex.y()
            if transform is not None:
                try:
                    p = transform.transform(QgsPointXY(X, Y))
                except QgsCsException as exc:
                    raise ResectError(f"point {pid}: cannot transform X, Y to the report's CRS ({exc})",
                                      point=pid, field="geometry") from None
                X, Y = p.x(), p.y()
        else:
            X, Y = (_number(attrs[idx[n]], pid, n) for n in xy)
        if z_field is None:
            Z = vertex.z()
            if not np.isfinite(Z):
                raise ResectError(f"point {pid}: the geometry has no Z; choose FIELD_Z", point=pid, field="Z")
        else:
            Z = _number(attrs[idx[z_field]], pid, z_field)
        ids.append(pid)
        rows.append((X, Y, Z))
        if feedback is not None:
            if feedback.isCanceled():
                return None
            feedback.setProgress(30.0 * (k + 1) / total)
    if not ids:
        raise ResectError("INPUT: the layer has no features", field="INPUT")
    _unique(ids)
    return ids, np.array(rows, dtype=float)


# ---------------------------------------------------------------------------- image points
def resolve_image(source, unit: str, *, id_field=None, x_field=None, y_field=None):
    """(id field or None, unit px/mm/geometry, (x, y) fields or None for the geometry)."""
    names = source.fields().names()
    if unit == UNIT_GEOMETRY:
        if not _is_point_layer(source):
            raise ResectError("IMAGE_UNIT geometry: INPUT must be a point layer (points digitised on the "
                              "image)", field="IMAGE_UNIT")
        if x_field or y_field:
            raise ResectError("IMAGE_UNIT geometry: the image coordinates come from the geometry; leave "
                              "FIELD_IMAGE_X and FIELD_IMAGE_Y empty", field="IMAGE_UNIT")
        return _field(names, id_field, _ID_NAMES, "id"), UNIT_GEOMETRY, None
    if bool(x_field) != bool(y_field):
        raise ResectError("FIELD_IMAGE_X, FIELD_IMAGE_Y: choose both image fields, or neither",
                          field=x_field or y_field)
    if x_field:
        pair = (_field(names, x_field, (), "image x"), _field(names, y_field, (), "image y"))
        if unit == UNIT_AUTO:
            low = tuple(n.lower() for n in pair)
            unit = UNIT_PX if low in (("col", "row"), ("column", "row")) else \
                UNIT_MM if pair == ("x", "y") or low == ("photo_x", "photo_y") else None
            if unit is None:
                raise ResectError(f"image fields {pair[0]}, {pair[1]}: choose IMAGE_UNIT (px: col, row; "
                                  "mm: photo x, y)", field=x_field)
    else:
        found = {}
        for u, candidates, case in ((UNIT_PX, (("col", "row"), ("column", "row")), False),
                                    (UNIT_MM, (("x", "y"), ("photo_x", "photo_y")), True)):
            if unit not in (UNIT_AUTO, u):
                continue
            for a, b in candidates:
                fa, fb = _find(names, (a,), case), _find(names, (b,), case)
                if fa and fb:
                    found[u] = (fa, fb)
                    break
        if not found:
            want = {UNIT_AUTO: "col, row (pixels) or x, y (mm)", UNIT_PX: "col, row (pixels)",
                    UNIT_MM: "x, y (mm)"}[unit]
            raise ResectError(f"INPUT: no image coordinate fields {want}; choose FIELD_IMAGE_X and "
                              f"FIELD_IMAGE_Y (fields: {', '.join(names)})", field="x")
        if len(found) > 1:
            raise ResectError("INPUT: the layer has both col, row and x, y fields: choose the image fields "
                              "or IMAGE_UNIT", field="x")
        unit, pair = next(iter(found.items()))
    return _field(names, id_field, _ID_NAMES, "id"), unit, pair


def read_image_points(source, choice, feedback=None):
    """(ids, (n, 2) col, row or x, y mm, unit px or mm); None when cancelled.  A point digitised on
    the image opened in QGIS without georeferencing lies at (col, −row): QGIS shows such a raster
    with one map unit a pixel and the rows going down (the Georeferencer's convention)."""
    id_field, unit, pair = choice
    fields = source.fields()
    idx = {n: fields.lookupField(n) for n in (id_field, *(pair or ())) if n}
    ids: List[str] = []
    rows: List[Tuple[float, float]] = []
    total = max(source.featureCount(), 1)
    for k, feat in enumerate(source.getFeatures()):
        attrs = feat.attributes()
        pid = _point_id(attrs[idx[id_field]], feat.id()) if id_field else str(feat.id())
        if unit == UNIT_GEOMETRY:
            v = _vertex(feat, pid)
            rows.append((v.x(), -v.y()))
        else:
            rows.append(tuple(_number(attrs[idx[n]], pid, n) for n in pair))
        ids.append(pid)
        if feedback is not None:
            if feedback.isCanceled():
                return None
            feedback.setProgress(30.0 * (k + 1) / total)
    if not ids:
        raise ResectError("INPUT: the layer has no features", field="INPUT")
    _unique(ids)
    return ids, np.array(rows, dtype=float), UNIT_MM if unit == UNIT_MM else UNIT_PX


def _vertex(feat, pid):
    return _single_vertex(feat, pid, "the coordinate fields")


def _unique(ids) -> None:
    seen = set()
    for pid in ids:
        if pid in seen:
            raise ResectError(f"point {pid} appears twice", point=pid, field="id")
        seen.add(pid)


def push_notes(feedback, notes) -> None:
    """The core's notes (what was assumed about the DEM, the heights) in the log, in the
    plugin's language."""
    for _, message in notes or ():
        feedback.pushInfo(translate_message(message))


def finite(value) -> Optional[float]:
    """A float for an attribute, None (NULL) where the core has NaN."""
    v = float(value)
    return v if np.isfinite(v) else None
