"""*Monoplot*: points, lines and polygons drawn on the image become 3-D features on the DEM.

:class:`MonoplotTool` is a map tool of the image canvas: a left click adds a vertex, a right
click or Enter finishes the shape, Backspace takes the last vertex back, Esc drops the shape
(Del stays the pair table's key).  A rubber band shows the shape on the image.  Each vertex's
ground point is the core's (:func:`resect.core.monoplot.intersect`: the first hit of its ray
on the DEM, with its σ); a ray that misses — above the horizon, off the DEM, into a no-data
hole — is refused with a message and the drawing goes on.  While drawing, the status line
under the image gives the shape's length (line) or area and perimeter (polygon) on the
ground, measured by QGIS's :class:`QgsDistanceArea` on the ellipsoid in the ground CRS.

:class:`Monoplotter` holds what the tool needs besides the clicks: the pose and the DEM (a
:class:`~resect.core.terrain.Terrain` built once per pose and DEM), the measure, and the
target layer.  A finished shape is written as one feature into the chosen vector layer, or
into a new memory layer (PointZ, LineStringZ or PolygonZ in the ground CRS, added to the
project), X, Y transformed into the layer's CRS (Z as the DEM gives it, in the control's
height system).  It goes through the layer's edit buffer as one edit command: QGIS's undo
takes it back, and the analyst saves or discards the edits as with any digitising (a direct
provider write could not be undone).  The plugin computes nothing: rays, heights and σ are
the core's.
"""

from __future__ import annotations

from typing import Callable, List, Optional

import numpy as np
from qgis.core import (
    Qgis,
    QgsCoordinateTransform,
    QgsCsException,
    QgsDistanceArea,
    QgsFeature,
    QgsField,
    QgsGeometry,
    QgsLineString,
    QgsMapLayerProxyModel,
    QgsPoint,
    QgsPointXY,
    QgsPolygon,
    QgsProject,
    QgsUnitTypes,
    QgsVectorLayer,
    QgsWkbTypes,
)
from qgis.gui import QgsMapLayerComboBox, QgsMapTool, QgsRubberBand
from qgis.PyQt import QtCore
from qgis.PyQt.QtCore import QObject, Qt, pyqtSignal
from qgis.PyQt.QtGui import QColor, QCursor
from qgis.PyQt.QtWidgets import QActionGroup, QHBoxLayout, QLabel, QMenu, QToolButton

from ..core import ResectError
from .compat import MSG_CRITICAL, MSG_INFO, MSG_WARNING
from .dem_heights import DemHeights
from .i18n import core_text, tr

POINT, LINE, POLYGON = "point", "line", "polygon"
MODES = (POINT, LINE, POLYGON)
MIN_VERTICES = {POINT: 1, LINE: 2, POLYGON: 3}
LAYER_KIND = {POINT: "PointZ", LINE: "LineStringZ", POLYGON: "PolygonZ"}
COLOR = QColor(255, 200, 0)
_LAYER_FILTER = getattr(Qgis, "LayerFilter", None) or QgsMapLayerProxyModel.Filter
TARGET_FILTERS = {POINT: _LAYER_FILTER.PointLayer, LINE: _LAYER_FILTER.LineLayer,
                  POLYGON: _LAYER_FILTER.PolygonLayer}
if hasattr(Qgis, "GeometryType"):
    _BAND = {POINT: Qgis.GeometryType.Point, LINE: Qgis.GeometryType.Line,
             POLYGON: Qgis.GeometryType.Polygon}
else:  # QGIS 3.22 .. 3.28
    _BAND = {POINT: QgsWkbTypes.GeometryType.PointGeometry, LINE: QgsWkbTypes.GeometryType.LineGeometry,
             POLYGON: QgsWkbTypes.GeometryType.PolygonGeometry}
if hasattr(Qgis, "DistanceUnit"):  # QGIS >= 3.30
    METRES, SQUARE_METRES = Qgis.DistanceUnit.Meters, Qgis.AreaUnit.SquareMeters
else:
    METRES, SQUARE_METRES = QgsUnitTypes.DistanceUnit.DistanceMeters, QgsUnitTypes.AreaUnit.AreaSquareMeters


def _field(name: str, kind: str) -> QgsField:
    """A String or Double field: QVariant.Type on QGIS 3.22, QMetaType from 3.38."""
    if Qgis.QGIS_VERSION_INT >= 33800:
        return QgsField(name, getattr(QtCore.QMetaType.Type, {"String": "QString"}.get(kind, kind)))
    return QgsField(name, getattr(QtCore.QVariant, kind))


def miss_reason(status: str) -> str:
    """Why a ray has no ground point (the core's status), for the message bar."""
    return {
        "above_horizon": tr("its ray passes above the horizon and never meets the DEM"),
        "off_dem": tr("its ray leaves the DEM's extent before it meets the terrain"),
        "no_data": tr("its ray runs into a no-data area of the DEM"),
        "below_dem": tr("the camera is below the DEM's surface"),
    }.get(status, tr("it is not a valid image point"))


class Measure:
    """The ground shape measured by QGIS on the ellipsoid (metres, square metres); ``ellipsoid``
    empty: planimetric, in the ground CRS's units converted to metres."""

    def __init__(self, length=None, area=None, perimeter=None, ellipsoid=""):
        self.length, self.area, self.perimeter, self.ellipsoid = length, area, perimeter, ellipsoid

    def text(self) -> str:
        def dist(value):
            return QgsDistanceArea.formatDistance(value, 2, METRES, False)

        on = tr("on the ellipsoid {0}").format(self.ellipsoid) if self.ellipsoid else \
            tr("planimetric: no ellipsoid")
        if self.area is not None:
            return tr("area {0}, perimeter {1} ({2})").format(
                QgsDistanceArea.formatArea(self.area, 2, SQUARE_METRES, False), dist(self.perimeter), on)
        if self.length is not None:
            return tr("length {0} ({1})").format(dist(self.length), on)
        return ""


def ground_geometry(mode: str, xyz) -> QgsGeometry:
    """The PointZ, LineStringZ or PolygonZ of ground points (n, 3) (a polygon's ring closed)."""
    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    if mode == POINT:
        return QgsGeometry(QgsPoint(*map(float, xyz[0])))
    if mode == POLYGON:
        xyz = np.vstack([xyz, xyz[:1]])
    line = QgsLineString(*(c.tolist() for c in xyz.T))
    return QgsGeometry(line if mode == LINE else QgsPolygon(line))


class Monoplotter(QObject):
    """The pose, the DEM, the measure and the target layer of the monoplot tool.

    ``outcome()`` is the dock's last solve of the image shown (None: no pose), ``dem_layer()``
    the chosen DEM (a QgsRasterLayer or None), ``ground_crs()`` the CRS of the control's
    coordinates (the pose's), ``image_path()`` the image; ``push_message(text, level)`` the
    message bar.
    """

    status = pyqtSignal(str)

    def __init__(self, outcome: Callable, dem_layer: Callable, ground_crs: Callable, image_path: Callable,
                 push_message: Callable, target_combo: Optional[QgsMapLayerComboBox] = None, parent=None,
                 dem_heights: Optional[DemHeights] = None):
        super().__init__(parent)
        self._outcome, self._dem_layer, self._ground_crs = outcome, dem_layer, ground_crs
        self._image_path, self.push = image_path, push_message
        self.target_combo = target_combo
        self.mode = POINT
        # the window's DEM, read once for the overlay, the footprint, the map clicks and this
        self._dem_heights = dem_heights if dem_heights is not None else DemHeights()

    # ------------------------------------------------------------------ readiness
    def not_ready(self) -> Optional[str]:
        """Why monoplotting cannot run now, or None."""
        if self._outcome() is None:
            return tr("Monoplot: solve the pose first")
        if self._dem_layer() is None:
            return tr("Monoplot: choose the DEM layer")
        return None

    def set_mode(self, mode: str) -> None:
        self.mode = mode
        if self.target_combo is not None:
            self.target_combo.setFilters(TARGET_FILTERS[mode] | _LAYER_FILTER.WritableLayer)

    # ------------------------------------------------------------------ the ground
    def _terrain_for(self, outcome):
        """The DEM seen from the pose (the DEM read once, its lattice reused by later poses)."""
        layer = self._dem_layer()
        if layer is None:
            raise ResectError(tr("choose the DEM layer"), field="dem")
        return self._dem_heights.terrain(layer, outcome.result)

    def ground(self, pixels):
        """The core's ground points of image pixels (n, 2) on the DEM (GroundPoints); ResectError
        without a pose or DEM."""
        from ..core.monoplot import intersect

        outcome = self._outcome()
        if outcome is None:
            raise ResectError(tr("solve the pose first"), field="pose")
        terrain = self._terrain_for(outcome)
        return intersect(terrain.pose, np.asarray(pixels, dtype=float).reshape(-1, 2), terrain)

    def distance_area(self) -> QgsDistanceArea:
        """QGIS's measure in the ground CRS: the project's ellipsoid, else the ground CRS's
        (planimetric only when neither has one)."""
        project = QgsProject.instance()
        crs = self._ground_crs()
        ellipsoid = project.ellipsoid()
        if not ellipsoid or ellipsoid == "NONE":
            ellipsoid = crs.ellipsoidAcronym() if crs.isValid() else ""
        da = QgsDistanceArea()
        da.setSourceCrs(crs, project.transformContext())
        if ellipsoid and not da.setEllipsoid(ellipsoid):
            # an ellipsoid QGIS does not know: planimetric (a new QgsDistanceArea has none)
            da = QgsDistanceArea()
            da.setSourceCrs(crs, project.transformContext())
        return da

    def measure(self, mode: str, xyz) -> Measure:
        xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
        da = self.distance_area()
        name = da.ellipsoid() if da.willUseEllipsoid() else ""
        if mode == LINE and len(xyz) >= 2:
            length = da.measureLength(ground_geometry(LINE, xyz))
            return Measure(length=da.convertLengthMeasurement(length, METRES), ellipsoid=name)
        if mode == POLYGON and len(xyz) >= 2:
            if len(xyz) == 2:
                length = da.measureLength(ground_geometry(LINE, xyz))
                return Measure(length=da.convertLengthMeasurement(length, METRES), ellipsoid=name)
            geometry = ground_geometry(POLYGON, xyz)
            return Measure(area=da.convertAreaMeasurement(da.measureArea(geometry), SQUARE_METRES),
                           perimeter=da.convertLengthMeasurement(da.measurePerimeter(geometry), METRES),
                           ellipsoid=name)
        return Measure(ellipsoid=name)

    # ------------------------------------------------------------------ the target layer
    def target_layer(self, create: bool = False) -> Optional[QgsVectorLayer]:
        """The chosen layer; none chosen ("New layer"): a new memory layer when ``create``."""
        layer = self.target_combo.currentLayer() if self.target_combo is not None else None
        if layer is not None or not create:
            return layer
        names = {POINT: tr("Monoplot points"), LINE: tr("Monoplot lines"), POLYGON: tr("Monoplot polygons")}
        layer = QgsVectorLayer(LAYER_KIND[self.mode], names[self.mode], "memory")
        layer.setCrs(self._ground_crs())
        fields = [_field("image", "String")] + [_field(n, "Double") for n in ("sX", "sY", "sZ")]
        if not layer.dataProvider().addAttributes(fields):
            return None
        layer.updateFields()
        if QgsProject.instance().addMapLayer(layer) is None:
            return None
        if self.target_combo is not None:
            self.target_combo.setLayer(layer)  # the next shapes go into the same layer
        return layer

    def write(self, mode: str, ground) -> Optional[int]:
        """One feature of the ground points (GroundPoints) into the target layer, through its edit
        buffer as one undoable command; its id (negative until saved), or None (a message says why)."""
        layer = self.target_layer(create=True)
        if layer is None:
            self.push(tr("Monoplot: cannot create the new layer"), MSG_CRITICAL)
            return None
        geometry = ground_geometry(mode, ground.xyz)
        crs = self._ground_crs()
        if crs.isValid() and layer.crs().isValid() and crs != layer.crs():
            try:  # X, Y into the layer's CRS; Z as the DEM gives it
                done = geometry.transform(QgsCoordinateTransform(crs, layer.crs(), QgsProject.instance()))
            except QgsCsException as exc:
                done = exc
            if done != Qgis.GeometryOperationResult.Success:
                self.push(tr("Monoplot: cannot transform the shape into the CRS of {0} ({1})").format(
                    layer.name(), done), MSG_CRITICAL)
                return None
        coerced = geometry.coerceToType(layer.wkbType())  # the layer's own Z, M and multi-ness
        if len(coerced) != 1:
            self.push(tr("Monoplot: the shape does not fit the geometry type of {0}").format(layer.name()),
                       MSG_CRITICAL)
            return None
        feature = QgsFeature(layer.fields())
        feature.setGeometry(coerced[0])
        s = np.asarray(ground.sigma, dtype=float).reshape(-1, 3)
        sigma = np.where(np.isfinite(s), s, -np.inf).max(axis=0)  # the largest vertex σ per axis
        values = {"image": self._image_path(), "sX": sigma[0], "sY": sigma[1], "sZ": sigma[2]}
        for name, value in values.items():
            index = layer.fields().lookupField(name)
            if index >= 0 and not (isinstance(value, float) and not np.isfinite(value)):
                feature.setAttribute(index, float(value) if name != "image" else value)
        if not layer.isEditable() and not layer.startEditing():
            self.push(tr("Monoplot: the layer {0} cannot be edited").format(layer.name()), MSG_CRITICAL)
            return None
        layer.beginEditCommand(tr("Monoplot: add a {0}").format(mode_name(mode)))
        if not layer.addFeature(feature):
            layer.destroyEditCommand()
            self.push(tr("Monoplot: the layer {0} refused the feature").format(layer.name()), MSG_CRITICAL)
            return None
        layer.endEditCommand()
        layer.triggerRepaint()
        return feature.id()


def mode_name(mode: str) -> str:
    return {POINT: tr("point"), LINE: tr("line"), POLYGON: tr("polygon")}[mode]


class MonoplotTool(QgsMapTool):
    """The drawing on the image canvas (module docstring); the ground through ``monoplotter``."""

    finished = pyqtSignal(int)  # the new feature's id

    def __init__(self, image_canvas, monoplotter: Monoplotter):
        super().__init__(image_canvas)
        self._image = image_canvas
        self.monoplotter = monoplotter
        self.pixels: List[tuple] = []  # the vertices (col, row)
        self.ground = None  # their GroundPoints
        self.last_measure = Measure()
        self.last_feature = None  # (layer, feature id) of the last shape written
        self.last_pixels: List[tuple] = []  # and its vertices' pixels
        self._band = None
        self._vertices = None
        self._cursor = None
        self.setCursor(QCursor(Qt.CursorShape.CrossCursor))

    @property
    def mode(self) -> str:
        return self.monoplotter.mode

    # ------------------------------------------------------------------ events
    def canvasMoveEvent(self, event):
        if self.pixels and self.mode != POINT:
            self._cursor = QgsPointXY(event.mapPoint())
            self._draw()

    def canvasReleaseEvent(self, event):
        if event.button() == Qt.MouseButton.RightButton:
            self.finish()
        elif event.button() == Qt.MouseButton.LeftButton:
            self.add_vertex(*self._image.to_pixel(QgsPointXY(event.mapPoint())))

    def keyPressEvent(self, event):
        key = event.key()
        if key in (Qt.Key.Key_Return, Qt.Key.Key_Enter):
            self.finish()
        elif key == Qt.Key.Key_Escape:
            self.cancel()
        elif key == Qt.Key.Key_Backspace:
            self.undo_vertex()
        else:
            event.ignore()
            return
        event.accept()

    def deactivate(self):
        self.cancel(quiet=True)
        super().deactivate()

    # ------------------------------------------------------------------ the drawing
    def add_vertex(self, col: float, row: float) -> bool:
        """A vertex at pixel (col, row) when its ray meets the DEM (else a message, and the
        drawing goes on); a point is written at once."""
        n = len(self.pixels) + 1
        reason = self.monoplotter.not_ready()
        if reason is not None:
            self.push(reason, MSG_WARNING)
            return False
        try:
            ground = self.monoplotter.ground(self.pixels + [(col, row)])
        except ResectError as exc:
            self.push(tr("Monoplot: {0}").format(core_text(exc)), MSG_CRITICAL)
            return False
        status = str(ground.status[-1])
        if status != "ok":
            self.push(tr("Monoplot: vertex {0} at pixel ({1:.1f}, {2:.1f}) refused: {3}").format(
                n, col, row, miss_reason(status)), MSG_WARNING)
            return False
        self.pixels.append((float(col), float(row)))
        self.ground = ground
        if self.mode == POINT:
            return self.finish() is not None
        self._draw()
        self._show_status()
        return True

    def undo_vertex(self) -> None:
        """Backspace: the last vertex taken back (the ground of the rest recomputed)."""
        if not self.pixels:
            return
        self.pixels.pop()
        self.ground = self.monoplotter.ground(self.pixels) if self.pixels else None
        self._draw()
        self._show_status()

    def cancel(self, quiet: bool = False) -> None:
        """Esc: the shape dropped, nothing written."""
        had = bool(self.pixels)
        self.pixels, self.ground, self._cursor = [], None, None
        self.last_measure = Measure()
        self._clear_bands()
        if had and not quiet:
            self.monoplotter.status.emit(tr("Monoplot: the {0} was dropped").format(mode_name(self.mode)))

    def finish(self) -> Optional[int]:
        """Right click or Enter: the shape written (its ground computed again, all at once, with the
        pose now solved); the feature's id, or None."""
        mode = self.mode
        if not self.pixels:
            return None
        if len(self.pixels) < MIN_VERTICES[mode]:
            self.push(tr("Monoplot: a {0} needs at least {1} vertices ({2} so far)").format(
                mode_name(mode), MIN_VERTICES[mode], len(self.pixels)), MSG_WARNING)
            return None
        try:
            ground = self.monoplotter.ground(self.pixels)
        except ResectError as exc:
            self.push(tr("Monoplot: {0}").format(core_text(exc)), MSG_CRITICAL)
            return None
        missed = np.flatnonzero(ground.status != "ok")
        if missed.size:  # the pose changed since the click
            k = int(missed[0])
            self.push(tr("Monoplot: vertex {0} no longer meets the DEM: {1}").format(
                k + 1, miss_reason(str(ground.status[k]))), MSG_WARNING)
            return None
        measure = self.monoplotter.measure(mode, ground.xyz)
        fid = self.monoplotter.write(mode, ground)
        if fid is None:
            return None
        layer = self.monoplotter.target_layer()
        self.last_feature, self.last_pixels = (layer, fid), list(self.pixels)
        self.pixels, self.ground, self._cursor = [], None, None
        self._clear_bands()
        self.last_measure = measure
        text = measure.text()
        self.monoplotter.status.emit(tr("Monoplot: {0} added to {1}{2}").format(
            mode_name(mode), layer.name(), "; " + text if text else ""))
        self.finished.emit(fid)
        return fid

    # ------------------------------------------------------------------ drawn and said
    def push(self, text, level=MSG_INFO):
        """The message bar (the dock's)."""
        self.monoplotter.push(text, level)

    def _show_status(self) -> None:
        mode, n = self.mode, len(self.pixels)
        self.last_measure = self.monoplotter.measure(mode, self.ground.xyz) if n else Measure()
        if not n:
            self.monoplotter.status.emit(tr("Monoplot: click the first vertex"))
            return
        s = self.ground.sigma[-1]
        parts = [tr("Monoplot {0}: {1} vertices").format(mode_name(mode), n), self.last_measure.text(),
                 tr("last vertex Z {0:.2f} m, σ E/N/Z {1:.2f}/{2:.2f}/{3:.2f} m").format(
                     self.ground.xyz[-1, 2], *s)]
        self.monoplotter.status.emit("; ".join(p for p in parts if p))

    def _draw(self) -> None:
        if not self.pixels:
            self._clear_bands()
            return
        if self._band is None:
            self._band = QgsRubberBand(self._image, _BAND[LINE if self.mode == POINT else self.mode])
            self._band.setStrokeColor(COLOR)  # noqa: QGS202 - QgsRubberBand returns nothing
            self._band.setFillColor(QColor(255, 200, 0, 50))  # noqa: QGS202
            self._band.setWidth(2)
            self._vertices = QgsRubberBand(self._image, _BAND[POINT])
            self._vertices.setColor(COLOR)  # noqa: QGS202
            self._vertices.setIcon(QgsRubberBand.IconType.ICON_CIRCLE)
            self._vertices.setIconSize(7)
        points = [self._image.to_map(c, r) for c, r in self.pixels]
        shape = points + ([self._cursor] if self._cursor is not None else [])
        if self.mode == POLYGON and len(shape) >= 3:
            self._band.setToGeometry(QgsGeometry.fromPolygonXY([shape]), None)
        elif len(shape) >= 2:
            self._band.setToGeometry(QgsGeometry.fromPolylineXY(shape), None)
        else:
            self._band.reset(self._band.asGeometry().type())
        self._vertices.setToGeometry(QgsGeometry.fromMultiPointXY(points), None)

    def _clear_bands(self) -> None:
        for band in (self._band, self._vertices):
            if band is not None and band.scene() is not None:
                band.scene().removeItem(band)
        self._band = self._vertices = None

    def bands(self):
        """(the shape's rubber band, the vertices'), None when nothing is drawn (for tests)."""
        return self._band, self._vertices


# ---------------------------------------------------------------------------- the widgets
def add_mode_menu(dock, action) -> dict:
    """The modes (point, line, polygon) as an exclusive menu on the toolbar's Monoplot button;
    the mode actions by mode."""
    menu = QMenu(dock)
    group = QActionGroup(menu)
    group.setExclusive(True)
    texts = {POINT: tr("Monoplot points"), LINE: tr("Monoplot lines"), POLYGON: tr("Monoplot polygons")}
    actions = {}
    for mode in MODES:
        act = menu.addAction(texts[mode])
        act.setObjectName("ResectMonoplot" + mode.capitalize())
        act.setCheckable(True)
        group.addAction(act)
        actions[mode] = act
    actions[POINT].setChecked(True)
    action.setMenu(menu)
    button = dock.toolbar.widgetForAction(action)
    if isinstance(button, QToolButton):
        button.setPopupMode(QToolButton.ToolButtonPopupMode.MenuButtonPopup)
    return actions


def target_row(dock) -> QHBoxLayout:
    """"Monoplot into": the target layer (vector layers of the mode's geometry; none: a new layer)."""
    row = QHBoxLayout()
    row.addWidget(QLabel(tr("Monoplot into")))
    combo = QgsMapLayerComboBox()
    combo.setObjectName("ResectMonoplotTarget")
    combo.setFilters(TARGET_FILTERS[POINT] | _LAYER_FILTER.WritableLayer)
    combo.setAllowEmptyLayer(True, tr("New layer"))
    combo.setLayer(None)
    combo.setToolTip(tr("The layer the monoplotted features go into (of the drawn geometry type), or a new "
                        "memory layer in the control's CRS"))
    row.addWidget(combo, 1)
    dock.monoplot_target = combo
    return row
