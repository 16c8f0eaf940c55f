"""The two picking tools: a point on the image canvas, its control point on the QGIS map.

A click on the map away from every control feature hands over the map point itself
(``ground_clicked``): the ground point taken from the map canvas (:mod:`.map_ground`).

:class:`PickingTools` switches them on and off together.

Points handed over by the canvas are copied (``QgsPointXY(p)``) before they are kept: the
event's own object goes stale once the event is handled.
"""

from __future__ import annotations

from qgis.core import QgsPointXY
from qgis.gui import QgsMapTool, QgsMapToolPan, QgsVertexMarker
from qgis.PyQt.QtCore import Qt, pyqtSignal
from qgis.PyQt.QtGui import QColor, QCursor

from .canvas_items import remove_item

CLICK_SLOP = 4  # screen pixels a click may wander and still be a click, not a drag


class ImagePointTool(QgsMapTool):
    """Click: a new image point; click on a marker: select it; drag a marker: move it.

    ``markers`` is an object with ``marker_at(screen_pos) -> key or None``,
    ``preview_move(key, map_point)`` and ``end_preview(key)``.
    """

    point_clicked = pyqtSignal(float, float)  # col, row
    marker_clicked = pyqtSignal(int)
    marker_moved = pyqtSignal(int, float, float)  # key, col, row
    cancelled = pyqtSignal()

    def __init__(self, image_canvas, markers):
        super().__init__(image_canvas)
        self._image = image_canvas
        self._markers = markers
        self._press = None
        self._drag_key = None
        self._dragging = False
        self.setCursor(QCursor(Qt.CursorShape.CrossCursor))

    def canvasPressEvent(self, event):
        if event.button() != Qt.MouseButton.LeftButton:
            return
        self._press = event.pos()
        self._drag_key = self._markers.marker_at(event.pos())
        self._dragging = False

    def canvasMoveEvent(self, event):
        if self._press is None or self._drag_key is None:
            return
        if not self._dragging and (event.pos() - self._press).manhattanLength() > CLICK_SLOP:
            self._dragging = True
        if self._dragging:
            self._markers.preview_move(self._drag_key, QgsPointXY(event.mapPoint()))

    def canvasReleaseEvent(self, event):
        if event.button() == Qt.MouseButton.RightButton:
            self.cancelled.emit()
            return
        if event.button() != Qt.MouseButton.LeftButton or self._press is None:
            return
        point = QgsPointXY(event.mapPoint())
        key, dragging = self._drag_key, self._dragging
        moved = (event.pos() - self._press).manhattanLength() > CLICK_SLOP
        self._press, self._drag_key, self._dragging = None, None, False
        if key is not None:
            self._markers.end_preview(key)
            if dragging or moved:
                col, row = self._image.to_pixel(point)
                self.marker_moved.emit(key, col, row)
            else:
                self.marker_clicked.emit(key)
            return
        if not moved:
            col, row = self._image.to_pixel(point)
            self.point_clicked.emit(col, row)

    def keyPressEvent(self, event):
        if event.key() == Qt.Key.Key_Escape:
            self.cancelled.emit()

    def deactivate(self):
        self._press, self._drag_key, self._dragging = None, None, False
        super().deactivate()


class ControlPointTool(QgsMapTool):
    """On the QGIS map: snap to the nearest control feature within ``TOLERANCE_PX`` and pick it;
    nothing near: ``ground_clicked`` with the map point (canvas CRS).

    ``finder(map_point, tolerance_map_units)`` returns the nearest ControlFeature or None.
    """

    feature_picked = pyqtSignal(int)  # feature id
    ground_clicked = pyqtSignal(object)  # QgsPointXY in the map canvas's CRS, no control point near
    cancelled = pyqtSignal()
    TOLERANCE_PX = 12

    def __init__(self, canvas, finder, to_canvas):
        super().__init__(canvas)
        self._finder = finder
        self._to_canvas = to_canvas  # ControlFeature -> QgsPointXY in the canvas CRS
        self._hover = None
        self.setCursor(QCursor(Qt.CursorShape.CrossCursor))

    def _tolerance(self):
        return self.TOLERANCE_PX * self.canvas().mapUnitsPerPixel()

    def _snap(self, event):
        return self._finder(QgsPointXY(event.mapPoint()), self._tolerance())

    def canvasMoveEvent(self, event):
        feature = self._snap(event)
        if feature is None:
            self._clear_hover()
            return
        if self._hover is None:
            self._hover = QgsVertexMarker(self.canvas())
            self._hover.setIconType(QgsVertexMarker.IconType.ICON_BOX)
            self._hover.setIconSize(16)
            self._hover.setPenWidth(2)
            self._hover.setColor(QColor(255, 0, 255))  # noqa: QGS202 - QgsVertexMarker returns nothing
        self._hover.setCenter(self._to_canvas(feature))

    def canvasReleaseEvent(self, event):
        if event.button() == Qt.MouseButton.RightButton:
            self.cancelled.emit()
            return
        if event.button() != Qt.MouseButton.LeftButton:
            return
        feature = self._snap(event)
        if feature is None:
            self.ground_clicked.emit(QgsPointXY(event.mapPoint()))
        else:
            self.feature_picked.emit(feature.fid)

    def keyPressEvent(self, event):
        if event.key() == Qt.Key.Key_Escape:
            self.cancelled.emit()

    def _clear_hover(self):
        if self._hover is not None:
            remove_item(self.canvas(), self._hover)
            self._hover = None

    def deactivate(self):
        self._clear_hover()
        super().deactivate()

    def clean(self):
        self._clear_hover()


class PickingTools:
    """The picking tools switched on and off together: the image tool on the image canvas, the
    control point tool on the QGIS map; off, the image canvas pans and the map gets back the
    tool it had before (a closed window leaves QGIS's map tool as it was)."""

    def __init__(self, image_canvas, map_canvas, markers, finder, to_canvas, action=None):
        self.image_canvas = image_canvas
        self.map_canvas = map_canvas
        self.image_tool = ImagePointTool(image_canvas, markers)
        self.pan_tool = QgsMapToolPan(image_canvas)
        self.control_tool = ControlPointTool(map_canvas, finder, to_canvas)
        self.control_tool.setAction(action)
        self._previous_map_tool = None

    def set_active(self, on):
        if on:
            self.image_canvas.setMapTool(self.image_tool)
            current = self.map_canvas.mapTool()
            if current is not self.control_tool:
                self._previous_map_tool = current
                self.map_canvas.setMapTool(self.control_tool)
            return
        self.image_canvas.setMapTool(self.pan_tool)
        if self.map_canvas.mapTool() is self.control_tool:
            previous = self._previous_map_tool
            self._previous_map_tool = None
            if previous is not None:
                try:
                    self.map_canvas.setMapTool(previous)
                except RuntimeError:  # the previous tool was deleted meanwhile
                    self.map_canvas.unsetMapTool(self.control_tool)
            else:
                self.map_canvas.unsetMapTool(self.control_tool)

    def shutdown(self):
        """Take the tools off both canvases and delete them (the plugin's unload)."""
        self.control_tool.setAction(None)
        if self.map_canvas.mapTool() is self.control_tool:
            self.map_canvas.unsetMapTool(self.control_tool)
        self.control_tool.clean()
        self.image_canvas.unsetMapTool(self.image_tool)
        self.image_canvas.unsetMapTool(self.pan_tool)

    def delete_later(self):
        self.control_tool.deleteLater()
        self.image_tool.deleteLater()
        self.pan_tool.deleteLater()
