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

from ..core.errors import ResectError
from ..core.metadata.image import gdal_exceptions, gdal_messages, verify_decodes
from .i18n import core_text, tr

_COUNTER = itertools.count(1)
_DECODE_KINDS = {"JPEG": "jpeg", "PNG": "png"}  # drivers whose file structure is checked to its end


class ImageOpenError(ValueError):
    """An image the canvas cannot show; ``str()`` is the cause (the caller names the file)."""


def _one_line(text) -> str:
    return " ".join(str(text).split())


def _cause(path: str, text, said=()) -> str:
    """GDAL's or the core's message without the path it starts with; GDAL's own words if none.
    The core's sentence in the plugin's language (GDAL's words stay as GDAL says them)."""
    text = _one_line(text) or next((_one_line(s) for s in said if s), "")
    # GDAL quotes the path ("`/a/b.jpg' not recognized as …"); the core adds its metadata writers'
    # "nothing was changed"; the caller names the file and says what stays itself
    text = text.replace(f"`{path}' ", "").replace(f"'{path}' ", "").replace("; nothing was changed", "")
    text = core_text(text)
    for name in (path, os.path.basename(path)):
        for prefix in (name + ": ", name + "："):  # the translated sentence's colon is full-width
            if text.startswith(prefix):
                text = text[len(prefix):]
    return text.rstrip(".") or tr("GDAL cannot read it")


def open_checked(path: str):
    """``path`` opened by GDAL and decoded in full: (dataset, GDAL module); ImageOpenError if not.

    GDAL opens an image cut short (a truncated JPEG, PNG or TIFF) without complaint and later
    renders it with grey or missing rows, printing "IReadBlock failed" for every render; the
    core's :func:`verify_decodes` reads every pixel now (and a JPEG's or PNG's structure to its
    end marker), so such a file is refused here, once, with the cause.  GDAL's exceptions are on
    only inside this call, the caller's setting restored (QGIS runs without them), and its
    messages are collected instead of printed.
    """
    if not os.path.exists(path):
        raise ImageOpenError(tr("no such file"))
    if os.path.isdir(path):
        raise ImageOpenError(tr("a folder, not an image"))
    with gdal_exceptions() as gdal, gdal_messages() as said:
        try:
            ds = gdal.OpenEx(path, gdal.OF_RASTER | gdal.OF_READONLY)
        except (RuntimeError, ValueError) as exc:
            raise ImageOpenError(_cause(path, exc, said)) from None
        if ds is None or ds.RasterCount == 0:
            raise ImageOpenError(tr("not an image GDAL can read (no raster bands)"))
        try:
            verify_decodes(path, _DECODE_KINDS.get(ds.GetDriver().ShortName, "other"))
        except (ResectError, RuntimeError, ValueError) as exc:
            raise ImageOpenError(_cause(path, exc, said)) from None
        return ds, gdal


def pixel_vrt(path: str) -> Optional[str]:
    """A /vsimem VRT of ``path`` in pixel coordinates (x = col, y = −row).

    ImageOpenError (with the cause) when GDAL cannot open or decode the file; None only when
    GDAL's Python bindings are missing (QGIS then opens the file itself).
    """
    try:
        import osgeo.gdal  # noqa: F401
    except ImportError:  # pragma: no cover - QGIS ships GDAL
        return None
    target = f"/vsimem/resect_image_{os.getpid()}_{next(_COUNTER)}.vrt"
    source, _ = open_checked(path)
    with gdal_exceptions() as gdal, gdal_messages() as said:
        # the dataset, not the path: gdal.Translate given a path it cannot open hands None on
        # (a ValueError "Received a NULL pointer" with exceptions off)
        try:
            ds = gdal.Translate(target, source, format="VRT")
        except (RuntimeError, ValueError) as exc:
            raise ImageOpenError(_cause(path, exc, said)) from None
        finally:
            source = None
        if ds is None:  # pragma: no cover - exceptions are on
            raise ImageOpenError(_cause(path, "", said))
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
    def set_image(self, path: str) -> None:
        """Show the raster file at ``path``; ImageOpenError (the cause) when it cannot be shown.

        The new layer is opened before the old one goes: an image that fails leaves the one
        shown, its view and its VRT as they were.
        """
        vrt = pixel_vrt(path)
        try:
            with gdal_messages():
                layer = QgsRasterLayer(vrt or path, os.path.basename(path), "gdal")
            if not layer.isValid():
                raise ImageOpenError(_one_line(layer.error().summary()) or "QGIS cannot open it as a raster")
        except BaseException:
            drop_vrt(vrt)
            raise
        self.clear_image()
        self._layer, self._path, self._vrt = layer, path, vrt
        self.setDestinationCrs(layer.crs())
        self.setLayers([layer])
        self.zoom_full()
        self.clearExtentHistory()  # zoom previous never goes back to another image's view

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
