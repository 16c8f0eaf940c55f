"""Picking pairs: an image click and a control point make a pair; moves, deletes, clear all.

:class:`PickController` holds no widget and draws nothing.  The image tool hands it a click
(col, row) and the map tool a control feature (fid), in either order: the first becomes the
pending pick, the second completes the pair, which goes onto the undo stack as one command.
A pending image point can also be linked to a control point chosen by its id, or to a ground
point clicked anywhere on the map (its X, Y from the click, Z from the DEM:
:mod:`.map_ground`), which makes a pair of its own coordinates named ``map1``, ``map2``….  What the
window should show comes out as signals: the status line, a message for the message bar, the
pending pick's marker, the pair to select.
"""

from __future__ import annotations

import math

from qgis.PyQt.QtCore import QObject, pyqtSignal

from .commands import AddPairCommand, DeletePairsCommand, ReplacePairCommand, ResetPairsCommand
from .compat import MSG_INFO, MSG_WARNING
from .i18n import tr
from .map_ground import MapGroundError, next_map_id
from .pairs import CONTROL, UNUSED, Pair


class PickController(QObject):
    """Pending picks and the pair edits on ``model`` through ``undo_stack``.

    ``control()`` returns the current :class:`~.control_layer.ControlSource` or None;
    ``is_active()`` tells whether picking is switched on (the status line then says what to do
    next).  ``ground_at(map_point)`` gives the (X, Y, Z) of a map click that hit no control
    point, or raises :class:`~.map_ground.MapGroundError` (None: such clicks make no pair).
    """

    status = pyqtSignal(str)  # the line under the image
    message = pyqtSignal(str, object)  # text, message level
    select = pyqtSignal(int)  # the key of a pair to select in the table
    pending_image = pyqtSignal(float, float)  # col, row of an image point waiting for its control point
    pending_control = pyqtSignal(object)  # the ControlFeature waiting for its image point
    pending_cleared = pyqtSignal()

    def __init__(self, model, undo_stack, control, is_active, parent=None, ground_at=None):
        super().__init__(parent)
        self._model = model
        self._undo = undo_stack
        self._control = control
        self._is_active = is_active
        self._ground_at = ground_at
        self.pending_point = None  # (col, row)
        self.pending_fid = None

    # -- the two halves of a pair -------------------------------------------------------
    def image_point_clicked(self, col, row):
        if self.pending_fid is not None:
            fid = self.pending_fid
            self.cancel()
            self.add_pair_from_feature(fid, col, row)
            return
        self.cancel()
        self.pending_point = (float(col), float(row))
        self.pending_image.emit(float(col), float(row))
        self.status.emit(tr("Image point at col {0:.2f}, row {1:.2f}: now click its control point "
                            "on the map (or the ground point itself anywhere on the map: Z from the DEM), "
                            "or choose its id and press Link. Right-click cancels.")
                         .format(col, row))

    def control_feature_picked(self, fid):
        existing = [p for p in self._model.pairs() if p.fid == fid]
        if self.pending_point is not None:
            if existing:
                self.message.emit(tr("Point {0} is already paired: drag its marker to move it").format(
                    existing[0].pid), MSG_WARNING)
                return
            col, row = self.pending_point
            self.cancel()
            self.add_pair_from_feature(fid, col, row)
            return
        if existing:
            self.select.emit(existing[0].key)
            return
        control = self._control()
        feature = control.feature(fid) if control is not None else None
        if feature is None:
            return
        self.cancel()
        self.pending_fid = fid
        self.pending_control.emit(feature)
        self.status.emit(tr("Control point {0}: now click it on the image.").format(feature.pid))

    def control_missed(self):
        self.status.emit(tr("No control point near the click (the tool snaps to the control layer's "
                            "points)."))

    def map_point_clicked(self, point):
        """A click on the map with no control point near: after an image point, that point of
        the map is its ground point; else nothing to pair it with (the status line says so)."""
        if self.pending_point is None or self._ground_at is None:
            self.control_missed()
            return None
        try:
            X, Y, Z = self._ground_at(point)
        except MapGroundError as exc:  # the image point stays pending: choose a DEM, click again
            self.message.emit(str(exc), MSG_WARNING)
            return None
        col, row = self.pending_point
        self.cancel()
        return self.add_pair_from_ground(X, Y, Z, col, row)

    def add_pair_from_ground(self, X, Y, Z, col, row, role=CONTROL):
        """A pair of an image point and ground coordinates of its own (no control feature)."""
        pair = Pair(key=self._model.new_key(), pid=next_map_id(p.pid for p in self._model.pairs()),
                    col=float(col), row=float(row), X=float(X), Y=float(Y), Z=float(Z), role=role, fid=None)
        self._undo.push(AddPairCommand(self._model, pair))
        self.select.emit(pair.key)
        self.status.emit(tr("Pair {0} added from the map (Z {1:.3f} from the DEM). Click the next point on "
                            "the image.").format(pair.pid, pair.Z))
        return pair

    def link(self, fid):
        """The pending image point and the control feature ``fid`` chosen by its id."""
        if fid is None:
            return
        if self.pending_point is None:
            self.message.emit(tr("Click the point on the image first"), MSG_INFO)
            return
        self.control_feature_picked(int(fid))

    def cancel(self):
        self.pending_point, self.pending_fid = None, None
        self.pending_cleared.emit()
        if self._is_active():
            self.status.emit(tr("Click a point on the image, then its control point on the map."))

    def unpaired_features(self):
        """The control features no pair uses yet (the ids offered for linking)."""
        control = self._control()
        if control is None:
            return []
        used = {p.pid for p in self._model.pairs()}
        return [cf for cf in control.features() if cf.pid not in used]

    # -- edits ------------------------------------------------------------------------
    def add_pair_from_feature(self, fid, col, row, role=CONTROL):
        control = self._control()
        if control is None:
            self.message.emit(tr("Choose the control point layer first"), MSG_WARNING)
            return None
        feature = control.feature(fid)
        if feature is None:
            return None
        if self._model.pair_by_id(feature.pid) is not None:
            self.message.emit(tr("Point {0} is already paired").format(feature.pid), MSG_WARNING)
            return None
        if not math.isfinite(feature.Z):
            self.message.emit(tr("Control point {0} has no Z: choose the Z field, or type Z in the table")
                              .format(feature.pid), MSG_WARNING)
        pair = Pair(key=self._model.new_key(), pid=feature.pid, col=float(col), row=float(row), X=feature.X,
                    Y=feature.Y, Z=feature.Z, role=role, fid=feature.fid)
        self._undo.push(AddPairCommand(self._model, pair))
        self.select.emit(pair.key)
        self.status.emit(tr("Pair {0} added. Click the next point on the image.").format(pair.pid))
        return pair

    def move_pair(self, key, col, row):
        old = self._model.pair(key)
        if old is None:
            return
        self._undo.push(ReplacePairCommand(self._model, old, old.moved(col, row),
                                           tr("Move pair {0}").format(old.pid)))

    def delete(self, keys):
        if keys:
            self._undo.push(DeletePairsCommand(self._model, keys))

    def clear_pairs(self):
        if self._model.rowCount():
            self._undo.push(ResetPairsCommand(self._model, [], tr("Clear all pairs")))

    def leave_out(self, keys, text):
        """Set the pairs ``keys`` to not used, as one undo step (accepting the robust solve's offer)."""
        pairs = [p for p in (self._model.pair(k) for k in keys) if p is not None and p.role != UNUSED]
        if not pairs:
            return
        self._undo.beginMacro(text)
        for pair in pairs:
            self._undo.push(ReplacePairCommand(self._model, pair, pair.with_(role=UNUSED), text))
        self._undo.endMacro()

    def replace_all(self, pairs, text):
        """Replace the whole list as one undo step (an import)."""
        self._undo.push(ResetPairsCommand(self._model, pairs, text))
