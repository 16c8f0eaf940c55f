"""The DEM chosen in the window, read once by the core and asked for heights.

:class:`DemHeights` reads the chosen raster layer's file with the core's
:func:`resect.core.dem.read_dem` (heights and CRS as the file states them, as the orthophoto
does) and keeps it until another layer is chosen: every solve draws the overlay and the
footprint again, and reading the file each time would cost more than the drawing.  Heights
come from the core's :meth:`resect.core.terrain.Terrain.height_at` (the DEM's height under
horizontal coordinates of the control's CRS, in the control's height system).

A ground point clicked on the map needs its height before any pose exists (the first pairs
are being picked): such clicks get the core's :func:`resect.core.terrain.for_heights`, a
terrain of the control's CRS alone.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..core import ResectError
from .i18n import tr


class DemHeights:
    """The chosen DEM layer's core DEM and terrains, kept while the layer stays chosen."""

    def __init__(self):
        self._key = None
        self._dem = None
        self._terrain = None  # for the last solved pose
        self._ground = None  # (crs wkt, terrain) for clicks on the map

    @staticmethod
    def _key_of(layer):
        return None if layer is None else (layer.id(), layer.source())

    def forget(self) -> None:
        self._key = self._dem = self._terrain = self._ground = None

    def dem(self, layer):
        """The core's DEM of ``layer`` (None: none chosen); ResectError when the file cannot be
        read as a DEM (the message names the file and the cause)."""
        key = self._key_of(layer)
        if key is None:
            self.forget()
            return None
        if key != self._key:
            from ..core.dem import read_dem

            self.forget()
            if layer.providerType() != "gdal":
                raise ResectError(tr("{0}: a DEM must be a raster file (GDAL), not a {1} layer").format(
                    layer.name(), layer.providerType()), path=layer.source())
            self._dem = read_dem(layer.source().split("|")[0])
            self._key = key
        return self._dem

    def terrain(self, layer, pose):
        """The terrain of ``layer`` seen from ``pose`` (a Resection or Pose), or None without a DEM."""
        from ..core.monoplot import terrain_for

        dem = self.dem(layer)
        if dem is None:
            return None
        self._terrain = terrain_for(pose, self._terrain if self._terrain is not None else dem)
        return self._terrain

    def heights(self, layer, pose, X, Y) -> Optional[np.ndarray]:
        """The DEM's heights under (X, Y) of the control's CRS (NaN off the DEM), or None."""
        terrain = self.terrain(layer, pose)
        return None if terrain is None else terrain.height_at(X, Y)

    def height_at(self, layer, crs_wkt: Optional[str], X: float, Y: float) -> Optional[float]:
        """The DEM's height under one point (X, Y) of the CRS ``crs_wkt`` (None or "": the
        control's coordinates are the DEM's), NaN off the DEM; None without a DEM."""
        dem = self.dem(layer)
        if dem is None:
            return None
        if self._ground is None or self._ground[0] != (crs_wkt or ""):
            from ..core.terrain import for_heights

            self._ground = (crs_wkt or "", for_heights(dem, crs_wkt, X, Y))
        return float(self._ground[1].height_at(np.array([X]), np.array([Y]))[0])
