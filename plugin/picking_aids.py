"""Aids to picking on the image: the cursor's (col, row), the magnifier, the selected pair
brought into view, the image's zoom history.

:class:`PickingAids` wires them to the image canvas and the pair table; it computes nothing
but the pixel under the cursor (the canvas's own map ↔ pixel conversion).

- The readout under the image follows the cursor: col, row with two decimals (the pixel
  convention of the table: 0 is the top-left corner of the first pixel), or "outside".
- The magnifier (:mod:`.magnifier`) follows it too while it is switched on.
- Selecting a pair in the table centres the image on its point at the current zoom, as the
  Georeferencer does, and pans the QGIS map to its control point when that is out of view;
  a selection made by clicking a marker or by adding a pair moves nothing.
- Zoom previous / next walk the image canvas's own extent history.
"""

from __future__ import annotations

import contextlib

from qgis.core import QgsPointXY

from .i18n import tr
from .magnifier import Magnifier


class PickingAids:
    def __init__(self, dock):
        self._dock = dock
        self._image = dock.image_canvas
        self._quiet = 0
        self.magnifier = Magnifier(self._image, dock.marker_sync.image_points, dock)
        self._image.xyCoordinates.connect(self.cursor_moved)
        dock.magnifier_action.toggled.connect(self.show_magnifier)
        dock.zoom_previous_action.triggered.connect(self._image.zoomToPreviousExtent)
        dock.zoom_next_action.triggered.connect(self._image.zoomToNextExtent)
        self._image.zoomLastStatusChanged.connect(dock.zoom_previous_action.setEnabled)
        self._image.zoomNextStatusChanged.connect(dock.zoom_next_action.setEnabled)
        dock.table.selectionModel().selectionChanged.connect(self.selection_changed)

    # -- the cursor -------------------------------------------------------------------------
    def cursor_moved(self, map_point):
        label = self._dock.cursor_label
        size = self._image.image_size()
        if size is None:
            label.setText("")
            return
        col, row = self._image.to_pixel(map_point)
        inside = 0 <= col <= size[0] and 0 <= row <= size[1]
        label.setText(tr("col {0:.2f}, row {1:.2f}").format(col, row) if inside
                      else tr("col {0:.2f}, row {1:.2f} (outside the image)").format(col, row))
        self.magnifier.follow(map_point)

    def show_magnifier(self, on):
        if on and self._dock.isVisible():
            self.magnifier.show()
            self.magnifier.render_now()
        else:
            self.magnifier.hide()

    # -- the selection ----------------------------------------------------------------------
    @contextlib.contextmanager
    def no_pan(self):
        """Select without moving the view (a marker clicked, a pair just added)."""
        self._quiet += 1
        try:
            yield
        finally:
            self._quiet -= 1

    def selection_changed(self, *args):
        if self._quiet:
            return
        keys = self._dock.selected_keys()
        if len(keys) == 1:
            self.bring_into_view(keys[0])

    def bring_into_view(self, key):
        pair = self._dock.model.pair(key)
        if pair is None:
            return
        if self._image.image_layer() is not None:
            self._image.centre_on(pair.col, pair.row)
        if pair.complete:
            canvas = self._dock.map_canvas
            point = QgsPointXY(self._dock.control.ground_to_canvas(pair.X, pair.Y))
            if not canvas.extent().contains(point):
                canvas.setCenter(point)
                canvas.refresh()

    # -- the window opens and closes ------------------------------------------------------------
    def set_shown(self, shown):
        self.show_magnifier(shown and self._dock.magnifier_action.isChecked())
