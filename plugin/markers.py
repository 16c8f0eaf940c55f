"""The pairs' markers on the two canvases, kept in step with the pair table.

Every pair has two :class:`~.canvas_items.PairMarker`: one on the image canvas at its pixel,
with the exaggerated residual vector, and one on the QGIS map at its control point (in the
map's CRS).  Both take the pair's style: selected in the table, not used, check point,
suspect (flagged by the w-test or a blunder warning), else normal.  A pending pick (an image
point waiting for its control point, or the other way round) has a marker of its own.

:class:`MarkerSync` is also the ``markers`` object the image tool asks which marker is under
the mouse and shows a drag on (``marker_at``, ``preview_move``, ``end_preview``).
"""

from __future__ import annotations

import math

from qgis.PyQt.QtCore import QPoint

from .canvas_items import (
    CHECK_STYLE,
    NORMAL,
    PENDING,
    SELECTED,
    SUSPECT,
    UNUSED_STYLE,
    PairMarker,
    remove_item,
)
from .outcome_view import residual_vector
from .pairs import CHECK, UNUSED

HIT_PX = 10  # a click this close to a marker (screen pixels) grabs it


def marker_style(pair, selected: bool, suspects=frozenset()):
    if selected:
        return SELECTED
    if pair.role == UNUSED:
        return UNUSED_STYLE
    if pair.role == CHECK:
        return CHECK_STYLE
    if pair.key in suspects:
        return SUSPECT
    return NORMAL


class MarkerSync:
    """The markers of ``model``'s pairs on ``image_canvas`` and ``map_canvas``.

    ``selected_keys()`` gives the pairs selected in the table; ``ground_to_canvas(X, Y)`` puts a
    control point (the control layer's CRS) on the map canvas.  ``suspects`` and
    ``exaggeration`` come from the last solve (:class:`~.outcome_view.OutcomeView`).
    """

    def __init__(self, image_canvas, map_canvas, model, selected_keys, ground_to_canvas):
        self.image_canvas = image_canvas
        self.map_canvas = map_canvas
        self._model = model
        self._selected_keys = selected_keys
        self._ground_to_canvas = ground_to_canvas
        self._markers = {}  # key -> (image PairMarker, map PairMarker)
        self._pending = []  # (canvas, PairMarker)
        self.suspects = frozenset()
        self.exaggeration = 1
        self.shown = False  # the window is open: only then are there markers on the canvases

    def markers(self) -> dict:
        return dict(self._markers)

    def set_shown(self, shown):
        """Markers on both canvases while the window is open, none at all while it is closed."""
        self.shown = bool(shown)
        if self.shown:
            self.sync()
        else:
            self.clear()

    def image_points(self):
        """(map point on the image canvas, id) of every pair (for the magnifier)."""
        return [(self.image_canvas.to_map(p.col, p.row), p.pid) for p in self._model.pairs()]

    def sync(self, *args):
        """Markers for exactly the model's pairs, at their places, in their styles, with their vectors."""
        if not self.shown:
            return
        pairs = {p.key: p for p in self._model.pairs()}
        for key in list(self._markers):
            if key not in pairs:
                self._remove(key)
        selected = set(self._selected_keys())
        has_image = self.image_canvas.image_layer() is not None
        for key, pair in pairs.items():
            style = marker_style(pair, key in selected, self.suspects)
            image_pt = self.image_canvas.to_map(pair.col, pair.row)
            ground_pt = self._ground_to_canvas(pair.X, pair.Y)
            if key not in self._markers:
                self._markers[key] = (PairMarker(self.image_canvas, image_pt, pair.pid, style),
                                      PairMarker(self.map_canvas, ground_pt, pair.pid, style))
            im, mm = self._markers[key]
            im.set_point(image_pt)
            mm.set_point(ground_pt)
            for m in (im, mm):
                m.set_label(pair.pid)
                m.set_style(style)
            im.setVisible(has_image)
            vector = residual_vector(self._model.residual(key), self.exaggeration)
            # (right, up) image pixels → map units: map y up = photo y up
            im.set_vector(None if vector is None else self.image_canvas.pixels_to_map_vector(*vector))

    # -- the image tool's marker protocol ------------------------------------------------
    def marker_at(self, pos):
        """The key of the image marker nearest to the screen position ``pos`` within HIT_PX, or None."""
        best, best_d = None, HIT_PX
        xform = self.image_canvas.getCoordinateTransform()
        for key, (image_marker, _) in self._markers.items():
            p = xform.transform(image_marker.point())
            d = math.hypot(p.x() - pos.x(), p.y() - pos.y())
            if d <= best_d:
                best, best_d = key, d
        return best

    def preview_move(self, key, map_point):
        markers = self._markers.get(key)
        if markers:
            markers[0].set_vector(None)
            markers[0].set_point(map_point)

    def end_preview(self, key):
        self.sync()

    def screen_pos(self, key, which=0) -> QPoint:
        """Where a pair's marker is on screen (image canvas: which=0, map: 1)."""
        marker = self._markers[key][which]
        canvas = self.image_canvas if which == 0 else self.map_canvas
        p = canvas.getCoordinateTransform().transform(marker.point())
        return QPoint(int(round(p.x())), int(round(p.y())))

    # -- a pending pick ------------------------------------------------------------------
    def show_pending_image(self, col, row):
        """The marker of an image point waiting for its control point."""
        if not self.shown:
            return
        point = self.image_canvas.to_map(col, row)
        self._pending.append((self.image_canvas, PairMarker(self.image_canvas, point, "?", PENDING)))

    def show_pending_control(self, feature):
        """The marker of a control point waiting for its image point."""
        if not self.shown:
            return
        point = self._ground_to_canvas(feature.X, feature.Y)
        self._pending.append((self.map_canvas, PairMarker(self.map_canvas, point, feature.pid, PENDING)))

    def clear_pending(self):
        for canvas, marker in self._pending:
            remove_item(canvas, marker)
        self._pending = []

    # -- closing, unload --------------------------------------------------------------------
    def clear(self):
        """Take every marker off both canvases (the window closed, the plugin unloaded)."""
        self.clear_pending()
        for key in list(self._markers):
            self._remove(key)

    def _remove(self, key):
        im, mm = self._markers.pop(key)
        remove_item(self.image_canvas, im)
        remove_item(self.map_canvas, mm)
