"""*Orthorectify…*: the image through the solved pose onto a DEM, as a GeoTIFF added to the map.

The dialog asks for the DEM (a raster layer of the project; the window's own DEM choice first),
the ground pixel (automatic: the core's choice, the image's median ground sampling distance) and
the output file; the core's :func:`resect.core.ortho.orthorectify` does the work, block by block
under a progress dialog that can cancel it, and the result is added as a raster layer.  A
failure is one message naming the file and the cause (the core writes atomically: nothing is
left behind, cancelled or not).
"""

from __future__ import annotations

import os
from typing import Optional

from qgis.core import QgsProject, QgsRasterLayer
from qgis.gui import QgsFileWidget, QgsMapLayerComboBox
from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtWidgets import QDialog, QDialogButtonBox, QDoubleSpinBox, QFormLayout, QProgressDialog

from ..core import ResectError
from .compat import MSG_CRITICAL, MSG_INFO, MSG_SUCCESS, MSG_WARNING, RASTER_LAYER_FILTER
from .i18n import core_text, tr


class OrthoDialog(QDialog):
    """The DEM, the ground pixel and the output of one orthophoto."""

    def __init__(self, parent=None, default_path="", dem_layer=None):
        super().__init__(parent)
        self.setWindowTitle(tr("Orthorectify the image"))
        form = QFormLayout(self)
        self.dem = QgsMapLayerComboBox()
        self.dem.setObjectName("ResectOrthoDem")
        self.dem.setFilters(RASTER_LAYER_FILTER)
        if dem_layer is not None:
            self.dem.setLayer(dem_layer)
        form.addRow(tr("DEM"), self.dem)
        self.resolution = QDoubleSpinBox()
        self.resolution.setObjectName("ResectOrthoResolution")
        self.resolution.setRange(0.0, 1e5)
        self.resolution.setDecimals(3)
        self.resolution.setSpecialValueText(tr("automatic"))
        self.resolution.setSuffix(" m")
        form.addRow(tr("Ground pixel"), self.resolution)
        self.output = QgsFileWidget()
        self.output.setObjectName("ResectOrthoOutput")
        self.output.setStorageMode(QgsFileWidget.StorageMode.SaveFile)
        self.output.setFilter(tr("GeoTIFF (*.tif *.tiff)"))
        self.output.setFilePath(default_path)
        form.addRow(tr("Output"), self.output)
        ok, cancel = QDialogButtonBox.StandardButton.Ok, QDialogButtonBox.StandardButton.Cancel
        buttons = QDialogButtonBox(ok | cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)


class OrthoAction:
    """Runs the core's orthorectification on the last solve (``outcome()``: the plugin's
    SolveOutcome or None); ``dem_layer()``: the window's DEM choice, offered first."""

    def __init__(self, outcome, image_path, push_message, parent=None, dem_layer=lambda: None):
        self._outcome, self._image_path, self._push = outcome, image_path, push_message
        self._parent, self._dem_layer = parent, dem_layer

    def ask(self) -> Optional[QgsRasterLayer]:
        if self._outcome() is None:
            self._push(tr("Orthorectify: solve the pose first"), MSG_WARNING)
            return None
        image = self._image_path()
        dialog = OrthoDialog(self._parent, os.path.splitext(image)[0] + "_ortho.tif" if image else "",
                             self._dem_layer())
        if dialog.exec() != QDialog.DialogCode.Accepted:
            return None
        resolution = dialog.resolution.value() or None
        return self.run(dialog.dem.currentLayer(), dialog.output.filePath(), resolution)

    def run(self, dem_layer, path: str, resolution: Optional[float] = None) -> Optional[QgsRasterLayer]:
        """Write the orthophoto of the last pose to ``path`` on ``dem_layer``; the layer added, or
        None (the reason on the message bar)."""
        from ..core.dem import read_dem
        from ..core.ortho import orthorectify

        outcome = self._outcome()
        if outcome is None:
            self._push(tr("Orthorectify: solve the pose first"), MSG_WARNING)
            return None
        if not path:
            self._push(tr("Orthorectify: choose the output file"), MSG_WARNING)
            return None
        if dem_layer is None:
            self._push(tr("{0}: choose the DEM layer").format(path), MSG_CRITICAL)
            return None
        bar = QProgressDialog(tr("Orthorectifying {0}…").format(os.path.basename(path)), tr("Cancel"), 0, 100,
                              self._parent)
        bar.setWindowModality(Qt.WindowModality.WindowModal)
        bar.setMinimumDuration(500)  # shown only for an orthophoto that takes a while
        bar.setAutoReset(False)  # closed below, once the file is written (or not)
        bar.setAutoClose(False)

        def progress(fraction):  # called between the blocks, in this (the GUI) thread
            bar.setValue(int(round(100 * fraction)))  # noqa: QGS202 - QProgressDialog returns nothing
            QCoreApplication.processEvents()
            return not bar.wasCanceled()

        try:
            dem = read_dem(dem_layer.source().split("|")[0])  # heights and CRS as the file states them
            ortho = orthorectify(self._image_path(), outcome.result, dem, resolution, path, progress=progress)
        except ResectError as exc:
            if exc.code == "cancelled":
                self._push(tr("{0}: orthorectification cancelled, nothing written").format(path), MSG_INFO)
            else:
                self._push(tr("{0}: {1}").format(path, core_text(exc)), MSG_CRITICAL)
            return None
        finally:
            bar.close()
        layer = QgsRasterLayer(ortho.path, os.path.splitext(os.path.basename(ortho.path))[0], "gdal")
        if not layer.isValid():
            self._push(tr("{0}: written, but QGIS cannot open it").format(ortho.path), MSG_CRITICAL)
            return None
        if QgsProject.instance().addMapLayer(layer) is None:
            self._push(tr("{0}: written, but it cannot be added to the project").format(ortho.path),
                       MSG_WARNING)
            return None
        self._push(tr("Orthophoto written: {0} ({1} × {2} pixels of {3:.3g} m)").format(
            ortho.path, ortho.size[0], ortho.size[1], ortho.resolution_m), MSG_SUCCESS)
        return layer
