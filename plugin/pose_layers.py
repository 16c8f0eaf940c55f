"""The solved pose on the map: the camera position and the image's footprint as memory layers.

:class:`PoseLayers` keeps two memory layers in the project, ``Resect camera`` (a PointZ) and
``Resect footprint`` (a PolygonZ), in the control layer's CRS.  Every solve replaces their
features; a solve that fails, or a pose only offered, empties them (a stale pose on the map
would be trusted).  The geometry is the core's (:func:`resect.core.footprint.footprint`): on a
DEM when one is given, else on the level surface of the control's mean height.

The layers are ordinary QGIS layers: styled once when created, then the analyst's — QGIS's
"Make Permanent" saves them, and a layer made permanent is left in the project when the
plugin unloads (only the memory layers go).  A layer the analyst removed comes back on the
next solve.
"""

from __future__ import annotations

from typing import Optional

import numpy as np
from qgis.core import (
    Qgis,
    QgsFeature,
    QgsField,
    QgsFillSymbol,
    QgsGeometry,
    QgsLineString,
    QgsMarkerSymbol,
    QgsMessageLog,
    QgsPoint,
    QgsPolygon,
    QgsProject,
    QgsVectorLayer,
)
from qgis.PyQt import QtCore

from ..core import ResectError
from ..core.footprint import footprint
from ..core.pose import Pose
from .compat import MSG_WARNING
from .i18n import core_text, tr

LOG_TAG = "Resect"
CAMERA_STYLE = {"name": "star", "color": "220,30,30,255", "outline_color": "255,255,255,255", "size": "5"}
FOOTPRINT_STYLE = {"color": "220,30,30,40", "outline_color": "220,30,30,255", "outline_width": "0.6"}


def mean_control_height(points) -> Optional[float]:
    """The mean Z of the solve's control points (the footprint's level surface without a DEM)."""
    z = np.asarray(points.ground, dtype=float)[:, 2]
    z = z[np.isfinite(z)]
    return float(z.mean()) if z.size else None


def _field(name: str, kind: str) -> QgsField:
    """A field of ``kind`` String or Double: QVariant.Type on QGIS 3.22, QMetaType from 3.38."""
    if Qgis.QGIS_VERSION_INT >= 33800:
        return QgsField(name, getattr(QtCore.QMetaType.Type, {"String": "QString"}.get(kind, kind)))
    return QgsField(name, getattr(QtCore.QVariant, kind))


def _memory_layer(kind: str, name: str, crs, fields, style) -> QgsVectorLayer:
    layer = QgsVectorLayer(kind, name, "memory")
    layer.setCrs(crs)
    if not layer.dataProvider().addAttributes(fields):
        QgsMessageLog.logMessage(tr("Cannot add the fields of {0}").format(name), LOG_TAG, MSG_WARNING)
    layer.updateFields()
    layer.renderer().setSymbol(style)
    layer.setCustomProperty("resect/pose_layer", kind.split("?")[0])
    return layer


class PoseLayers:
    """The camera and footprint layers of the current pose (created on the first solve)."""

    def __init__(self, project: Optional[QgsProject] = None):
        self._project = project or QgsProject.instance()
        self._ids = {"camera": None, "footprint": None}
        self.last_footprint = None  # the core's Footprint of the last update (None: none)

    # ------------------------------------------------------------------ the layers
    def layer(self, which: str) -> Optional[QgsVectorLayer]:
        """The ``camera`` or ``footprint`` layer, if it is still in the project."""
        lid = self._ids.get(which)
        return self._project.mapLayer(lid) if lid else None

    def _ensure(self, which: str, crs) -> QgsVectorLayer:
        layer = self.layer(which)
        if layer is not None and layer.crs() != crs:  # another control CRS: a fresh layer in it
            if layer.providerType() == "memory":
                self._project.removeMapLayer(layer.id())
            layer = None  # (one made permanent stays as it was, the analyst's)
        if layer is None:
            if which == "camera":
                layer = _memory_layer("PointZ", tr("Resect camera"), crs,
                                      [_field("image", "String"), _field("X", "Double"),
                                       _field("Y", "Double"), _field("Z", "Double")],
                                      QgsMarkerSymbol.createSimple(CAMERA_STYLE))
            else:
                layer = _memory_layer("PolygonZ", tr("Resect footprint"), crs,
                                      [_field("image", "String"), _field("surface", "String")],
                                      QgsFillSymbol.createSimple(FOOTPRINT_STYLE))
            if self._project.addMapLayer(layer) is None:
                QgsMessageLog.logMessage(tr("Cannot add the layer {0}").format(layer.name()), LOG_TAG,
                                         MSG_WARNING)
            self._ids[which] = layer.id()
        return layer

    @staticmethod
    def _replace(layer: QgsVectorLayer, features) -> None:
        provider = layer.dataProvider()
        done = provider.deleteFeatures([f.id() for f in layer.getFeatures()])
        if features:
            done = provider.addFeatures(features)[0] and done
        if not done:
            QgsMessageLog.logMessage(tr("Cannot update the layer {0}: {1}").format(
                layer.name(), provider.lastError() or tr("not editable")), LOG_TAG, MSG_WARNING)
        layer.updateExtents()
        layer.triggerRepaint()

    # ------------------------------------------------------------------ updates
    def update(self, outcome, crs, dem=None) -> None:
        """Show the pose of a solve ``outcome`` (the plugin's SolveOutcome) in ``crs``."""
        result, image = outcome.result, outcome.job.image
        camera = self._ensure("camera", crs)
        X, Y, Z = (float(v) for v in np.asarray(Pose.of(result).position_crs, dtype=float)[:3])
        feat = QgsFeature(camera.fields())
        feat.setGeometry(QgsGeometry(QgsPoint(X, Y, Z)))
        feat.setAttributes([image, X, Y, Z])
        self._replace(camera, [feat])

        layer = self._ensure("footprint", crs)
        try:
            height = None if dem is not None else mean_control_height(outcome.job.points)
            fp = footprint(result, dem, height=height)
        except ResectError as exc:
            QgsMessageLog.logMessage(tr("No footprint: {0}").format(core_text(exc)), LOG_TAG, MSG_WARNING)
            self.last_footprint = None
            self._replace(layer, [])
            return
        self.last_footprint = fp
        ring = QgsLineString([QgsPoint(float(x), float(y), float(z)) for x, y, z in fp.polygon])
        ring.close()
        polygon = QgsPolygon()
        polygon.setExteriorRing(ring)
        feat = QgsFeature(layer.fields())
        feat.setGeometry(QgsGeometry(polygon))
        feat.setAttributes([image, fp.surface])
        self._replace(layer, [feat])

    def clear(self) -> None:
        """No pose: the layers stay, empty."""
        self.last_footprint = None
        for which in self._ids:
            layer = self.layer(which)
            if layer is not None:
                self._replace(layer, [])

    def remove(self) -> None:
        """The plugin unloads: its memory layers go (a layer made permanent stays, the analyst's)."""
        for which in list(self._ids):
            layer = self.layer(which)
            if layer is not None and layer.providerType() == "memory":
                self._project.removeMapLayer(layer.id())
            self._ids[which] = None
        self.last_footprint = None
