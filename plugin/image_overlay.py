"""A vector layer drawn in the image through the solved pose: the visual check of the pose.

:class:`ImageOverlay` takes the chosen layer's vertices into the control's CRS (QGIS's
transformation of X, Y; Z kept), gives those without a Z the DEM's height under them when a
DEM is chosen (the core's :meth:`resect.core.terrain.Terrain.height_at`; off the DEM or in its
no data the control's mean height), else the control's mean height, and
projects them all at once with the core's :func:`resect.core.projection.project` (distortion
applied).  Two rubber bands on the image canvas show them: the layer's points, and its lines
and polygon rings as lines broken where a vertex is behind the camera.  The core computes;
this module only gathers vertices and draws.
"""

from __future__ import annotations

from typing import Callable, List, Optional, Tuple

import numpy as np
from qgis.core import (
    Qgis,
    QgsCoordinateTransform,
    QgsGeometry,
    QgsMapLayerProxyModel,
    QgsMessageLog,
    QgsPointXY,
    QgsProject,
    QgsWkbTypes,
)
from qgis.gui import QgsRubberBand
from qgis.PyQt.QtGui import QColor

from ..core import ResectError
from ..core.projection import project
from .compat import MSG_WARNING
from .i18n import core_text, tr

LOG_TAG = "Resect"
COLOR = QColor(0, 230, 255)
_LAYER_FILTER = getattr(Qgis, "LayerFilter", None) or QgsMapLayerProxyModel.Filter
VECTOR_LAYER_FILTER = _LAYER_FILTER.VectorLayer
if hasattr(Qgis, "GeometryType"):
    _POINT, _LINE = Qgis.GeometryType.Point, Qgis.GeometryType.Line
else:  # QGIS 3.22 .. 3.28
    _POINT, _LINE = QgsWkbTypes.GeometryType.PointGeometry, QgsWkbTypes.GeometryType.LineGeometry


def _paths(geometry: QgsGeometry) -> Tuple[List[tuple], List[List[tuple]]]:
    """A geometry's points and its paths (lines, polygon rings) as (x, y, z) tuples (z NaN: none)."""
    points, paths = [], []

    def xyz(p):
        return p.x(), p.y(), p.z() if p.is3D() else np.nan

    for part in geometry.constParts():
        kind = QgsWkbTypes.geometryType(part.wkbType())
        if kind == _POINT:
            points.append(xyz(part))
        elif kind == _LINE:
            paths.append([xyz(p) for p in part.points()])
        else:
            rings = [part.exteriorRing()] + [part.interiorRing(i) for i in range(part.numInteriorRings())]
            paths.extend([xyz(p) for p in ring.points()] for ring in rings if ring is not None)
    return points, paths


class ImageOverlay:
    """The chosen layer's features on the image canvas, through the last pose."""

    def __init__(self, image_canvas):
        self.canvas = image_canvas
        self.layer = None
        # the rubber bands exist only while something is drawn: a closed window leaves no item
        # on the image canvas
        self.points_band: Optional[QgsRubberBand] = None
        self.lines_band: Optional[QgsRubberBand] = None
        self.pixels = np.empty((0, 2))  # the last drawn vertices' pixels (col, row), for tests
        self.status = np.empty(0, dtype=object)

    def _bands(self) -> Tuple[QgsRubberBand, QgsRubberBand]:
        if self.points_band is None:
            self.points_band = QgsRubberBand(self.canvas, _POINT)
            self.points_band.setColor(COLOR)  # noqa: QGS202 - QgsRubberBand returns nothing
            self.points_band.setIcon(QgsRubberBand.IconType.ICON_CIRCLE)
            self.points_band.setIconSize(7)
            self.lines_band = QgsRubberBand(self.canvas, _LINE)
            self.lines_band.setColor(COLOR)  # noqa: QGS202 - QgsRubberBand returns nothing
            self.lines_band.setWidth(2)
        return self.points_band, self.lines_band

    def set_layer(self, layer) -> None:
        self.layer = layer

    def clear(self) -> None:
        """Nothing drawn: the rubber bands leave the image canvas."""
        for band in (self.points_band, self.lines_band):
            if band is not None and band.scene() is not None:
                band.scene().removeItem(band)
        self.points_band = self.lines_band = None
        self.pixels, self.status = np.empty((0, 2)), np.empty(0, dtype=object)

    def update(self, outcome, crs, height: Optional[float],
               height_at: Optional[Callable[[np.ndarray, np.ndarray], np.ndarray]] = None) -> None:
        """Draw the layer through ``outcome``'s pose; ground coordinates in ``crs``.  Vertices
        without Z: ``height_at(X, Y)`` (the DEM's heights, NaN off it) where it gives one, else
        ``height``."""
        self.clear()
        if self.layer is None or outcome is None:
            return
        xf = None
        if self.layer.crs().isValid() and crs.isValid() and self.layer.crs() != crs:
            xf = QgsCoordinateTransform(self.layer.crs(), crs, QgsProject.instance())
        points, paths = [], []
        for feature in self.layer.getFeatures():
            geometry = QgsGeometry(feature.geometry())
            if geometry.isNull():
                continue
            if xf is not None:
                # X, Y into the control's CRS, Z as given; a feature PROJ cannot transform is not drawn
                if geometry.transform(xf) != Qgis.GeometryOperationResult.Success:
                    continue
            pts, lines = _paths(geometry)
            points.extend(pts)
            paths.extend(lines)
        sizes = [len(p) for p in paths]
        ground = np.array(points + [v for p in paths for v in p], dtype=float).reshape(-1, 3)
        if not len(ground):
            return
        missing = np.isnan(ground[:, 2])
        if height_at is not None and missing.any():
            try:
                ground[missing, 2] = height_at(ground[missing, 0], ground[missing, 1])
            except ResectError as exc:  # the DEM cannot be used: the mean height, and why in the log
                text = tr("Heights of {0} from the DEM: {1}").format(self.layer.name(), core_text(exc))
                QgsMessageLog.logMessage(text, LOG_TAG, MSG_WARNING)
        if height is not None:
            ground[np.isnan(ground[:, 2]), 2] = height
        try:
            proj = project(outcome.result, ground)
        except ResectError as exc:
            QgsMessageLog.logMessage(tr("Cannot draw {0} in the image: {1}").format(self.layer.name(),
                                                                                   core_text(exc)),
                                     LOG_TAG, MSG_WARNING)
            return
        self.pixels, self.status = np.asarray(proj.pixels, dtype=float), np.asarray(proj.status)
        ok = np.isfinite(self.pixels).all(axis=1)
        n = len(points)
        points_band, lines_band = self._bands()
        points_band.setToGeometry(QgsGeometry.fromMultiPointXY(
            [self.canvas.to_map(c, r) for (c, r), good in zip(self.pixels[:n], ok[:n]) if good]), None)
        lines, start = [], n
        for size in sizes:
            run: List[QgsPointXY] = []
            for (c, r), good in zip(self.pixels[start:start + size], ok[start:start + size]):
                if good:
                    run.append(self.canvas.to_map(c, r))
                elif run:  # behind the camera: the line breaks there
                    lines.append(run)
                    run = []
            if len(run) > 1:
                lines.append(run)
            start += size
        lines = [line for line in lines if len(line) > 1]
        if lines:
            lines_band.setToGeometry(QgsGeometry.fromMultiPolylineXY(lines), None)

    def remove(self) -> None:
        """The window's unload: the rubber bands leave the canvas, the layer is forgotten."""
        self.clear()
        self.layer = None
