"""The QGIS Georeferencer's ``.points`` file (GCP list), read and written headless.

Layout (QGIS 3.x, ``QgsGCPList::saveGcps``)::

    #CRS: <WKT of the map coordinates' CRS>        (optional; absent in older files)
    mapX,mapY,sourceX,sourceY,enable,dX,dY,residual (older files: mapX,mapY,pixelX,pixelY,...)
    36589.41,25273.32,288.5,-1839.9,1,0,0,0

``sourceX``/``sourceY`` are the raster's map coordinates when it is shown un-georeferenced,
so ``sourceY`` is negative: col = sourceX, row = −sourceY (Resect's pixel convention,
README, section Conventions; the format is described in section Input files).
Older Georeferencer files separate the fields by tabs; QGIS reads a line as comma-separated
when it holds a comma, as tab-separated otherwise, and so do we.  ``enable`` is 1/0;
``dX``, ``dY``, ``residual`` are the Georeferencer's residuals (pixels) and are optional.
The file carries no point ids and no heights: callers match the map coordinates to their
control points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .atomic import write_text_atomic
from .errors import ResectError
from .i18n import N_
from .textfile import read_text

HEADER = "mapX,mapY,sourceX,sourceY,enable,dX,dY,residual"
_SOURCE_NAMES = {"sourcex": "sourceX", "sourcey": "sourceY", "pixelx": "sourceX", "pixely": "sourceY"}


@dataclass(frozen=True)
class PointsFile:
    """A parsed ``.points`` file.

    ``map_xy`` (n, 2): map coordinates in ``crs_wkt`` ('' when the file has no ``#CRS:`` line);
    ``pixel`` (n, 2): (col, row) with row = −sourceY; ``enabled`` (n,) bool;
    ``residuals`` (n, 3) dX, dY, residual as written (NaN where the file has none).
    """

    crs_wkt: str
    map_xy: np.ndarray
    pixel: np.ndarray
    enabled: np.ndarray
    residuals: np.ndarray

    def __len__(self):
        return int(self.map_xy.shape[0])


def parse_points(text: str, source: str = ".points file") -> PointsFile:
    """Parse the text of a Georeferencer ``.points`` file (either header form)."""
    crs = ""
    lines = [(k + 1, ln.strip()) for k, ln in enumerate(text.lstrip("\ufeff").splitlines())]
    lines = [(n, ln) for n, ln in lines if ln]
    if lines and lines[0][1].startswith("#CRS:"):
        crs = lines[0][1][len("#CRS:"):].strip()
        lines = lines[1:]
    lines = [(n, ln) for n, ln in lines if not ln.startswith("#")]
    if not lines:
        raise ResectError(N_("{source}: no header line (mapX,mapY,sourceX,sourceY,...)").format(
                              source=source), path=source)
    header_no, header = lines[0]
    names = [h.strip() for h in _split(header)]
    low = [h.lower() for h in names]
    if low[:2] != ["mapx", "mapy"] or len(low) < 4 or low[2] not in _SOURCE_NAMES \
            or low[3] not in _SOURCE_NAMES:
        raise ResectError(N_("{source}, line {header_no}: not a Georeferencer header (expected {HEADER} or "
                             "mapX,mapY,pixelX,pixelY,...), got {header!r}").format(
                              source=source, header_no=header_no, HEADER=HEADER, header=header),
                          path=source)
    map_xy, pixel, enabled, residuals = [], [], [], []
    for lineno, line in lines[1:]:
        cells = [c.strip() for c in _split(line)]
        if len(cells) < 4:
            raise ResectError(N_("{source}, line {lineno}: {n_cells} fields, need at least mapX, mapY, "
                                 "sourceX, sourceY").format(
                                  source=source, lineno=lineno, n_cells=len(cells)), path=source)

        def num(k, name, _cells=cells, _ln=lineno):
            try:
                value = float(_cells[k])
            except ValueError:
                raise ResectError(N_("{source}, line {ln}: {name} is not a number ({cells!r})").format(
                                      source=source, ln=_ln, name=name, cells=_cells[k]),
                                  path=source, field=name) from None
            if not math.isfinite(value):
                raise ResectError(N_("{source}, line {ln}: {name} is not finite ({cells!r})").format(
                                      source=source, ln=_ln, name=name, cells=_cells[k]),
                                  path=source, field=name)
            return value

        map_xy.append((num(0, "mapX"), num(1, "mapY")))
        pixel.append((num(2, "sourceX"), -num(3, "sourceY")))
        if len(cells) >= 5 and cells[4] != "":
            flag = cells[4].lower()
            if flag not in ("0", "1", "true", "false"):
                raise ResectError(N_("{source}, line {lineno}: enable must be 1 or 0, got {cells!r}").format(
                                      source=source, lineno=lineno, cells=cells[4]),
                                  path=source, field="enable")
            enabled.append(flag in ("1", "true"))
        else:
            enabled.append(True)
        res = [math.nan] * 3
        for j in range(3):
            if len(cells) > 5 + j and cells[5 + j] != "":
                res[j] = num(5 + j, ("dX", "dY", "residual")[j])
        residuals.append(res)
    n = len(map_xy)
    return PointsFile(crs_wkt=crs,
                      map_xy=np.array(map_xy, dtype=float).reshape(n, 2),
                      pixel=np.array(pixel, dtype=float).reshape(n, 2),
                      enabled=np.array(enabled, dtype=bool).reshape(n),
                      residuals=np.array(residuals, dtype=float).reshape(n, 3))


def read_points(path) -> PointsFile:
    return parse_points(read_text(path, ".points file"), source=str(path))


def format_points(map_xy, pixel, enabled=None, residuals=None, crs_wkt: str = "") -> str:
    """The text of a ``.points`` file in the QGIS 3 form (sourceY = −row).

    ``residuals`` (n, 2) dX, dY in pixels (the third column, their length, is computed);
    missing residuals are written as 0 like the Georeferencer does before a fit.
    """
    map_xy = np.asarray(map_xy, dtype=float).reshape(-1, 2)
    pixel = np.asarray(pixel, dtype=float).reshape(-1, 2)
    n = map_xy.shape[0]
    if pixel.shape[0] != n:
        raise ResectError(N_(".points: {n} map points but {shape} pixel points").format(
                              n=n, shape=pixel.shape[0]))
    enabled = np.ones(n, dtype=bool) if enabled is None else np.asarray(enabled, dtype=bool).reshape(n)
    res = np.zeros((n, 2)) if residuals is None else np.asarray(residuals, dtype=float).reshape(n, 2)
    res = np.where(np.isfinite(res), res, 0.0)
    lines = [f"#CRS: {' '.join(crs_wkt.split())}", HEADER]
    for k in range(n):
        dx, dy = res[k]
        lines.append(",".join([_fmt(map_xy[k, 0]), _fmt(map_xy[k, 1]), _fmt(pixel[k, 0]),
                               _fmt(-pixel[k, 1]), "1" if enabled[k] else "0",
                               _fmt(dx), _fmt(dy), _fmt(math.hypot(dx, dy))]))
    return "\n".join(lines) + "\n"


def write_points(path, map_xy, pixel, enabled=None, residuals=None, crs_wkt: str = "") -> None:
    """Write a ``.points`` file atomically (see :func:`format_points`)."""
    write_text_atomic(path, format_points(map_xy, pixel, enabled, residuals, crs_wkt))


def _split(line: str):
    # QGIS: comma-separated when the line holds a comma, tab-separated (older files) otherwise
    return line.split(",") if "," in line else line.split("\t")


def _fmt(value: float) -> str:
    # shortest repr that round-trips; integral values without a trailing '.0' like QGIS writes
    v = float(value)
    if v == 0.0:
        return "0"
    return str(int(v)) if v.is_integer() and abs(v) < 1e15 else repr(v)


def nearest(map_xy, candidates, tolerance: Optional[float] = None):
    """Index of the nearest candidate (m, 2) to each map point (n, 2); -1 where farther than tolerance.

    Used to give the file's points back their ids and heights from a control point layer.
    """
    a = np.asarray(map_xy, dtype=float).reshape(-1, 2)
    b = np.asarray(candidates, dtype=float).reshape(-1, 2)
    if b.shape[0] == 0:
        return np.full(a.shape[0], -1, dtype=int)
    d2 = ((a[:, None, :] - b[None, :, :]) ** 2).sum(-1)
    idx = d2.argmin(1)
    if tolerance is not None:
        idx = np.where(d2[np.arange(a.shape[0]), idx] <= tolerance * tolerance, idx, -1)
    return idx.astype(int)
