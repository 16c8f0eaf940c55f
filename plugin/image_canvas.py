"""The image in a map canvas of its own, as the Georeferencer shows it (no georeferencing).

The canvas shows the image at map x = col, map y = −row (pixel (col, row) with the origin at
the top-left corner of the top-left pixel), whatever georeferencing the file has: it opens a
private in-memory VRT of the file (``/vsimem``) with the geotransform (0, 1, 0, 0, 0, −1) and
no CRS, GCPs or RPCs.  That also keeps QGIS 3.22's GDAL provider from having GDAL print
"Unable to compute a transformation between pixel/line and georeferenced coordinates" for
every render of an un-georeferenced image.  The layer is private to this canvas: it is never
added to the project.
"""

from __future__ import annotations

import itertools
import os
from typing import Optional

from qgis.core import QgsCoordinateReferenceSystem, QgsPointXY, QgsRasterLayer, QgsRectangle
from qgis.gui import QgsMapCanvas
from qgis.PyQt.QtGui import QColor

from .exif import quiet_gdal

_COUNTER = itertools.count(1)


def pixel_vrt(path: str) -> Optional[str]:
    """A /vsimem VRT of ``path`` in pixel coordinates (x = col, y = −row); None if GDAL cannot."""
    try:
        from osgeo import gdal
    except ImportError:  # pragma: no cover - QGIS ships GDAL
        return None
    target = f"/vsimem/resect_image_{os.getpid()}_{next(_COUNTER)}.vrt"
    with quiet_gdal():
        try:
            ds = gdal.Translate(target, path, format="VRT")
        except RuntimeError:
            ds = None
        if ds is None:
            return None
        ds.SetGCPs([], "")
        ds.SetProjection("")
        ds.SetGeoTransform((0.0, 1.0, 0.0, 0.0, 0.0, -1.0))
        ds.SetMetadata({}, "RPC")
        ds = None  # writes the VRT
    return target


def drop_vrt(target: Optional[str]) -> None:
    if target:
        from osgeo import gdal

        gdal.Unlink(target)


class ImageCanvas(QgsMapCanvas):
    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("ResectImageCanvas")
        self.setCanvasColor(QColor(40, 40, 40))
        self.enableAntiAliasing(True)
        self.setDestinationCrs(QgsCoordinateReferenceSystem())
        self._layer: Optional[QgsRasterLayer] = None
        self._path = ""
        self._vrt = None

    # -- the image ------------------------------------------------------------------
    def set_image(self, path: str) -> bool:
        """Show the raster file at ``path``; False (and no image) when it cannot be opened."""
        self.clear_image()
        if not path:
            return False
        vrt = pixel_vrt(path)
        with quiet_gdal():
            layer = QgsRasterLayer(vrt or path, os.path.basename(path), "gdal")
        if not layer.isValid():
            drop_vrt(vrt)
            return False
        self._layer, self._path, self._vrt = layer, path, vrt
        self.setDestinationCrs(layer.crs())
        self.setLayers([layer])
        self.zoom_full()
        self.clearExtentHistory()  # zoom previous never goes back to another image's view
        return True

    def clear_image(self):
        # Let a render in flight finish first: cancelling it (stopRendering) and dropping the
        # layer lets the orphaned job close its GDAL dataset after its data is gone, which
        # crashes QGIS 3.22 (measured: segfault in GDALClose on unloading mid-render).
        if self.isDrawing():
            self.waitWhileRendering()
        self.setLayers([])
        self._layer, self._path = None, ""
        drop_vrt(self._vrt)
        self._vrt = None
        self.refresh()

    def image_layer(self) -> Optional[QgsRasterLayer]:
        return self._layer

    def image_path(self) -> str:
        return self._path

    def image_size(self):
        """(width, height) in pixels, or None."""
        if self._layer is None:
            return None
        return self._layer.width(), self._layer.height()

    def zoom_full(self):
        if self._layer is not None:
            extent = self._layer.extent()
            extent.scale(1.02)
            self.setExtent(extent)
            self.refresh()

    def centre_on(self, col, row):
        """Pan (same zoom) so that (col, row) is in the middle."""
        self.setCenter(self.to_map(col, row))
        self.refresh()

    def zoom_to_pixel(self, col, row, pixels_per_screen_pixel=0.25):
        """Centre on (col, row) at the given zoom (image pixels per screen pixel)."""
        centre = self.to_map(col, row)
        w = self.width() * pixels_per_screen_pixel * self._map_units_per_image_pixel()
        h = self.height() * pixels_per_screen_pixel * self._map_units_per_image_pixel()
        self.setExtent(QgsRectangle(centre.x() - w / 2, centre.y() - h / 2, centre.x() + w / 2,
                                    centre.y() + h / 2))
        self.refresh()

    # -- pixel <-> map --------------------------------------------------------------
    def _frame(self):
        if self._layer is None:
            return 0.0, 0.0, 1.0, 1.0
        e = self._layer.extent()
        return (e.xMinimum(), e.yMaximum(), e.width() / self._layer.width(),
                e.height() / self._layer.height())

    def _map_units_per_image_pixel(self):
        return self._frame()[2]

    def to_pixel(self, point) -> tuple:
        """Map point → (col, row) (un-georeferenced: col = x, row = −y)."""
        x0, y0, sx, sy = self._frame()
        return (point.x() - x0) / sx, (y0 - point.y()) / sy

    def to_map(self, col, row) -> QgsPointXY:
        x0, y0, sx, sy = self._frame()
        return QgsPointXY(x0 + col * sx, y0 - row * sy)

    def pixels_to_map_vector(self, dcol_right, dup):
        """A vector in image pixels (right, up) → map units (map y is up as the photo's y)."""
        _, _, sx, sy = self._frame()
        return dcol_right * sx, dup * sy
