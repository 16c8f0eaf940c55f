"""Ground points from the map canvas (the Georeferencer's "from map canvas", in 3-D).

While picking, after a point on the image, a click on the QGIS map away from any control
feature (on an orthophoto, a basemap) is the ground point itself: :class:`MapGround` takes the
click's X, Y from the canvas's CRS into the ground CRS (the control layer's, else the
project's) and its Z from the DEM chosen in the window (:class:`~.dem_heights.DemHeights`).
Without a DEM there is no Z to give, and the click is refused with a message saying so
(a height typed in later would be a guess the solve could not tell from a measurement).

:class:`ProjectGround` stands for the control layer when there is none: the project's CRS,
given to the solve as the control layer's would be.
"""

from __future__ import annotations

import math
from typing import Callable, Tuple

from qgis.core import QgsCoordinateTransform, QgsPointXY, QgsProject, QgsVectorLayer

from ..core import ResectError
from .control_layer import ControlSource
from .i18n import core_text, tr

MAP_ID_PREFIX = "map"


class MapGroundError(ValueError):
    """A map click that gives no ground point; ``str()`` says why, for the message bar."""


class ProjectGround:
    """The ground CRS without a control layer (the project's): what the solve asks of one."""

    def __init__(self, crs):
        self.crs = crs
        self._layer = QgsVectorLayer("Point", "ground", "memory")
        self._layer.setCrs(crs)

    def core_crs(self):
        return ControlSource(self._layer).core_crs()


def next_map_id(used) -> str:
    """``map1``, ``map2``…: the first such id not in ``used``."""
    used = set(used)
    n = 1
    while f"{MAP_ID_PREFIX}{n}" in used:
        n += 1
    return f"{MAP_ID_PREFIX}{n}"


class MapGround:
    """A click on the map canvas → (X, Y, Z) in the ground CRS.

    ``ground(): (crs, solve_crs_wkt)`` gives the ground CRS (a QgsCoordinateReferenceSystem) and
    its WKT as the solve takes it (None: the coordinates are taken as they are, an engineering
    or undefined CRS); ``dem_layer()`` the chosen DEM layer or None; ``heights`` a
    :class:`~.dem_heights.DemHeights`.
    """

    def __init__(self, map_canvas, ground: Callable, dem_layer: Callable, heights):
        self._canvas = map_canvas
        self._ground = ground
        self._dem_layer = dem_layer
        self._heights = heights

    def at(self, point: QgsPointXY) -> Tuple[float, float, float]:
        """The ground point under ``point`` (map canvas coordinates); MapGroundError if none."""
        crs, wkt = self._ground()
        canvas_crs = self._canvas.mapSettings().destinationCrs()
        xy = QgsPointXY(point)
        if canvas_crs.isValid() and crs.isValid() and canvas_crs != crs:
            try:
                xy = QgsCoordinateTransform(canvas_crs, crs, QgsProject.instance()).transform(xy)
            except Exception as exc:  # QgsCsException: PROJ cannot take the point there
                raise MapGroundError(tr("The map point cannot be transformed to {0}: {1}").format(
                    crs.authid() or crs.description(), exc)) from None
        X, Y = float(xy.x()), float(xy.y())
        layer = self._dem_layer()
        if layer is None:
            raise MapGroundError(tr("A ground point from the map needs its height: choose a DEM under "
                                    "“Heights from the DEM” (or click a control point)"))
        try:
            Z = self._heights.height_at(layer, wkt, X, Y)
        except ResectError as exc:
            raise MapGroundError(tr("No height from the DEM {0}: {1}").format(layer.name(),
                                                                              core_text(exc))) from None
        if Z is None or not math.isfinite(Z):
            raise MapGroundError(tr("The DEM {0} has no height at X {1:.3f}, Y {2:.3f} (outside it, or no "
                                    "data there)").format(layer.name(), X, Y))
        return X, Y, float(Z)
