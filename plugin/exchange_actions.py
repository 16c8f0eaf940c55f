"""The toolbar's import and export of pairs: the file dialogs, the undo step, the message.

The reading, matching and writing are :mod:`.exchange`'s (no Qt); an import replaces the
whole pair list as one undo step.
"""

from __future__ import annotations

import os

from qgis.core import QgsCsException
from qgis.PyQt.QtWidgets import QFileDialog

from ..core import ResectError
from . import exchange
from .compat import MSG_CRITICAL, MSG_SUCCESS, MSG_WARNING
from .control_layer import crs_wkt
from .i18n import core_text, tr


class ExchangeActions:
    """Import / export of .points, GCP CSV and gcp_list.txt for the window.

    ``model`` the pair table, ``picking`` the :class:`~.picking.PickController` (whose undoable
    ``replace_all`` an import is), ``control()`` the ControlSource or None, ``camera()`` the
    core Camera of the inputs, ``image_path()`` the image shown, ``notify(text, level)`` the
    message bar, ``parent`` the file dialogs' parent.
    """

    def __init__(self, model, picking, control, camera, image_path, notify, parent=None):
        self._model = model
        self._picking = picking
        self._control = control
        self._camera = camera
        self._image_path = image_path
        self._notify = notify
        self._parent = parent

    def default_dir(self):
        image = self._image_path()
        return os.path.dirname(image) if image else ""

    def _open(self, title, filters):
        path, _ = QFileDialog.getOpenFileName(self._parent, title, self.default_dir(), filters)
        return path

    def _save(self, title, base, filters):
        path, _ = QFileDialog.getSaveFileName(self._parent, title, base, filters)
        return path

    # -- .points ------------------------------------------------------------------------
    def ask_import_points(self):
        path = self._open(tr("Import a .points file"), tr("Georeferencer GCPs (*.points);;All files (*)"))
        if path:
            self.import_points(path)

    def import_points(self, path):
        """Pairs from a Georeferencer .points file, matched by position to the control layer."""
        control = self._control()
        features = control.features() if control is not None else []

        def to_control_crs(wkt, xy):
            try:
                return control.from_crs(wkt, xy)
            except QgsCsException as exc:  # coordinates outside what the CRSs cover: one line, no dialog
                crs = control.crs.authid() or crs_wkt(control.crs)
                raise ResectError(tr("{0}: cannot transform its map coordinates into the control layer's CRS "
                                     "{1} ({2})").format(path, crs, " ".join(str(exc).split())),
                                  path=path) from None

        try:
            pairs, unmatched = exchange.import_points(path, features, self._model.new_key,
                                                      to_control_crs if control is not None else None)
        except ResectError as exc:
            self._notify(core_text(exc), MSG_CRITICAL)
            return False
        name = os.path.basename(path)
        self._picking.replace_all(pairs, tr("Import {0}").format(name))
        msg = tr("{0} pairs imported from {1}").format(len(pairs), name)
        if unmatched:
            msg += " " + tr("({0} without a matching control point: not used until you give them an id "
                            "or a Z)").format(unmatched)
        self._notify(msg, MSG_WARNING if unmatched else MSG_SUCCESS)
        return True

    def ask_export_points(self):
        image = self._image_path()
        path = self._save(tr("Export a .points file"), image + ".points" if image else "",
                          tr("Georeferencer GCPs (*.points)"))
        if path:
            self.export_points(path)

    def export_points(self, path):
        control = self._control()
        wkt = crs_wkt(control.crs) if control is not None else ""
        n = exchange.export_points(path, self._model.pairs(), self._model.residual, wkt)
        self._notify(tr("{0} pairs written to {1}").format(n, path), MSG_SUCCESS)
        return True

    # -- GCP CSV ------------------------------------------------------------------------
    def ask_import_csv(self):
        path = self._open(tr("Import a GCP CSV"), tr("CSV (*.csv *.txt);;All files (*)"))
        if path:
            self.import_csv(path)

    def import_csv(self, path):
        """Pairs from the core's GCP CSV (pixels, or photo mm converted with the camera)."""
        control = self._control()
        try:
            by_id = {f.pid: f for f in control.features()} if control is not None else {}
            pairs = exchange.import_gcp_csv(path, self._camera, by_id, self._model.new_key)
        except ResectError as exc:
            self._notify(core_text(exc), MSG_CRITICAL)
            return False
        name = os.path.basename(path)
        self._picking.replace_all(pairs, tr("Import {0}").format(name))
        self._notify(tr("{0} pairs imported from {1}").format(len(pairs), name), MSG_SUCCESS)
        return True

    def ask_export_csv(self):
        path = self._save(tr("Export a GCP CSV"), "", tr("CSV (*.csv)"))
        if path:
            self.export_csv(path)

    def export_csv(self, path):
        try:
            n = exchange.export_gcp_csv(path, self._model.pairs())
        except ResectError as exc:
            self._notify(core_text(exc), MSG_CRITICAL)
            return False
        self._notify(tr("{0} pairs written to {1}").format(n, path), MSG_SUCCESS)
        return True

    # -- OpenDroneMap -------------------------------------------------------------------
    def ask_export_odm(self):
        path = self._save(tr("Export a gcp_list.txt"), os.path.join(self.default_dir(), "gcp_list.txt"),
                          tr("OpenDroneMap GCPs (*.txt)"))
        if path:
            self.export_odm(path)

    def export_odm(self, path):
        """The picks as OpenDroneMap's gcp_list.txt (the core writes it; check points as CHK-)."""
        control = self._control()
        header = None
        if control is not None and control.crs.isValid():
            header = exchange.odm_crs_header(control.crs.authid(), crs_wkt(control.crs))
        try:
            n = exchange.export_gcp_list(path, self._image_path(), self._model.pairs(), header)
        except ResectError as exc:
            self._notify(core_text(exc), MSG_CRITICAL)
            return False
        self._notify(tr("{0} pairs written to {1}").format(n, path), MSG_SUCCESS)
        return True
