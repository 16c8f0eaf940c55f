"""Ground control from any QGIS point layer: the id field, the Z (geometry Z or a field), the CRS.

Coordinates stay in the layer's CRS (easting/longitude first, as QGIS gives them), which
is what the core receives; the main map may show them in another CRS, so the picking
search transforms between the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsCoordinateTransform,
    QgsFeatureRequest,
    QgsPointXY,
    QgsProject,
    QgsRectangle,
    QgsVectorLayer,
    QgsWkbTypes,
)

from .compat import POINT_GEOMETRY


@dataclass(frozen=True)
class ControlFeature:
    fid: int
    pid: str
    X: float
    Y: float
    Z: float


def is_point_layer(layer) -> bool:
    return isinstance(layer, QgsVectorLayer) and layer.isValid() and layer.geometryType() == POINT_GEOMETRY


class ControlSource:
    """A point layer with its id field ('' = feature id) and Z field ('' = geometry Z)."""

    def __init__(self, layer: QgsVectorLayer, id_field: str = "", z_field: str = ""):
        self.layer = layer
        self.id_field = id_field or ""
        self.z_field = z_field or ""

    @property
    def crs(self) -> QgsCoordinateReferenceSystem:
        return self.layer.crs()

    def _feature(self, feat) -> Optional[ControlFeature]:
        geom = feat.geometry()
        if geom is None or geom.isEmpty():
            return None
        pt = geom.constGet()
        if QgsWkbTypes.isMultiType(geom.wkbType()):
            if pt.numGeometries() != 1:
                return None
            pt = pt.geometryN(0)
        x, y = pt.x(), pt.y()
        if self.z_field:
            value = feat[self.z_field]
            try:
                z = float(value)
            except (TypeError, ValueError):
                z = math.nan
        else:
            z = pt.z() if pt.is3D() else math.nan
        pid = str(feat.id()) if not self.id_field else _text(feat[self.id_field])
        if not pid:
            pid = str(feat.id())
        return ControlFeature(fid=int(feat.id()), pid=pid, X=float(x), Y=float(y), Z=float(z))

    def features(self, request: Optional[QgsFeatureRequest] = None):
        out = []
        for feat in self.layer.getFeatures(request or QgsFeatureRequest()):
            cf = self._feature(feat)
            if cf is not None:
                out.append(cf)
        return out

    def feature(self, fid: int) -> Optional[ControlFeature]:
        feat = self.layer.getFeature(int(fid))
        return self._feature(feat) if feat.isValid() else None

    def by_id(self, pid: str) -> Optional[ControlFeature]:
        for cf in self.features():
            if cf.pid == pid:
                return cf
        return None

    def ids(self):
        return [cf.pid for cf in self.features()]

    # -- between the layer and a canvas -------------------------------------------------
    def transform_to(self, crs: QgsCoordinateReferenceSystem) -> Optional[QgsCoordinateTransform]:
        """Layer CRS → ``crs``, or None when no transformation is needed or possible."""
        src = self.layer.crs()
        if not src.isValid() or not crs.isValid() or src == crs:
            return None
        return QgsCoordinateTransform(src, crs, QgsProject.instance())

    def from_crs(self, crs_wkt: str, xy):
        """Points (n, 2) given in the CRS ``crs_wkt`` in the layer's CRS (as given when either CRS
        is invalid or both are the same): QGIS's transformation, with the project's datum choices."""
        src = QgsCoordinateReferenceSystem.fromWkt(crs_wkt)
        dst = self.layer.crs()
        if not src.isValid() or not dst.isValid() or src == dst:
            return xy
        xf = QgsCoordinateTransform(src, dst, QgsProject.instance())
        points = [xf.transform(QgsPointXY(float(x), float(y))) for x, y in xy]
        return [(p.x(), p.y()) for p in points]

    def to_canvas(self, X, Y, canvas_crs) -> QgsPointXY:
        xf = self.transform_to(canvas_crs)
        pt = QgsPointXY(X, Y)
        if xf is None:
            return pt
        try:
            return xf.transform(pt)
        except Exception:  # noqa: BLE001 - QgsCsException: keep the untransformed point
            return pt

    def nearest(self, point, canvas_crs, tolerance) -> Optional[ControlFeature]:
        """The control feature nearest to ``point`` (canvas CRS) within ``tolerance`` canvas units."""
        rect = QgsRectangle(point.x() - tolerance, point.y() - tolerance,
                            point.x() + tolerance, point.y() + tolerance)
        xf = self.transform_to(canvas_crs)
        request = QgsFeatureRequest()
        if xf is not None:
            try:
                request.setFilterRect(xf.transformBoundingBox(rect, _reverse()))
            except Exception:  # noqa: BLE001 - outside the CRS's area: search everything
                pass
        else:
            request.setFilterRect(rect)
        best, best_d = None, math.inf
        for cf in self.features(request):
            p = self.to_canvas(cf.X, cf.Y, canvas_crs)
            d = math.hypot(p.x() - point.x(), p.y() - point.y())
            if d <= tolerance and d < best_d:
                best, best_d = cf, d
        return best

    def core_crs(self) -> Optional[dict]:
        """The report's ``crs`` entry, or None for no CRS / an engineering (local) one."""
        crs = self.layer.crs()
        if not crs.isValid():
            return None
        wkt = crs.toWkt(_wkt_variant())
        if wkt.startswith(("ENGCRS", "ENGINEERINGCRS", "LOCAL_CS")) or "Undefined" in crs.description():
            return None
        epsg = None
        auth = crs.authid()
        if auth.upper().startswith("EPSG:"):
            try:
                epsg = int(auth.split(":", 1)[1])
            except ValueError:
                epsg = None
        return {"wkt": wkt, "epsg": epsg, "name": crs.description()}


class ControlChoice:
    """The control the window uses: a :class:`ControlSource` once the inputs name a point layer.

    Also the picking's link to the QGIS map: the nearest control feature to a click and where a
    ground point shows on the map (whose CRS may differ from the layer's).
    """

    def __init__(self, map_canvas):
        self.map_canvas = map_canvas
        self.source: Optional[ControlSource] = None

    def set(self, layer, id_field="", z_field=""):
        self.source = ControlSource(layer, id_field, z_field) if is_point_layer(layer) else None

    def clear(self):
        self.source = None

    def _canvas_crs(self):
        return self.map_canvas.mapSettings().destinationCrs()

    def find(self, point, tolerance) -> Optional[ControlFeature]:
        """The control feature nearest to a map point within ``tolerance`` map units, or None."""
        return None if self.source is None else self.source.nearest(point, self._canvas_crs(), tolerance)

    def ground_to_canvas(self, X, Y) -> QgsPointXY:
        """A ground point (the layer's CRS) on the map canvas (as given without a control layer)."""
        if self.source is not None:
            return self.source.to_canvas(X, Y, self._canvas_crs())
        return QgsPointXY(X, Y)

    def feature_to_canvas(self, feature) -> QgsPointXY:
        return self.ground_to_canvas(feature.X, feature.Y)

    def by_id(self, pid) -> Optional[ControlFeature]:
        return self.source.by_id(pid) if self.source is not None else None

    def layers_removed(self, layer_ids) -> bool:
        """Forget the control layer when it is among ``layer_ids``; True if it was."""
        if self.source is not None and self.source.layer.id() in layer_ids:
            self.source = None
            return True
        return False


def _reverse():
    from qgis.core import Qgis

    direction = getattr(Qgis, "TransformDirection", None)
    if direction is not None:
        return direction.Reverse
    return QgsCoordinateTransform.TransformDirection.ReverseTransform  # QGIS < 3.24


def _wkt_variant():
    from qgis.core import Qgis

    variant = getattr(Qgis, "CrsWktVariant", None)
    if variant is not None:
        return variant.Preferred
    return QgsCoordinateReferenceSystem.WktVariant.WKT_PREFERRED  # QGIS < 3.36


def crs_wkt(crs: QgsCoordinateReferenceSystem) -> str:
    return crs.toWkt(_wkt_variant()) if crs.isValid() else ""


def _text(value) -> str:
    if value is None:
        return ""
    try:
        from qgis.PyQt.QtCore import QVariant

        if isinstance(value, QVariant) and value.isNull():
            return ""
    except ImportError:  # pragma: no cover
        pass
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return str(value).strip()
