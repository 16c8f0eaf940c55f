"""A digital elevation model in memory: heights on a regular grid, bilinear between the posts.

A DEM is read once (:func:`read_dem`, GDAL — imported lazily, here only) into a float32 numpy
array; from then on everything is numpy.  Heights are the raster's values at the *pixel
centres* (GDAL's pixel-is-area convention), so the surface is the bilinear interpolation of
the posts: pixel (col, row) of the raster's value is the post at node-grid coordinates
(u, v) = (col − 0.5, row − 0.5).  No-data posts are NaN; a cell with a NaN corner has no
surface (rays pass through it).

:attr:`DEM.pyramid` is the maximum mipmap the ray casting (:mod:`.raycast`) skips empty space
with: level L ≥ 1 holds, for each block of 2^L × 2^L cells, the highest post of that block.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Optional, Tuple

import numpy as np

from .crs import label, parse_crs
from .errors import ResectError
from .i18n import N_


@dataclass(frozen=True)
class Pyramid:
    """Maximum mipmap, levels 1…top, flattened: level L's cell (a, b) (2^L cells a side) is
    ``data[offsets[L] + b * widths[L] + a]``; index 0 of the arrays is unused (level 0 is the
    DEM's own cells, tested exactly)."""

    data: np.ndarray  # float32
    offsets: np.ndarray  # int64 (levels + 1,)
    widths: np.ndarray  # int64
    heights: np.ndarray  # int64

    @property
    def top(self) -> int:
        return len(self.offsets) - 1


@dataclass(frozen=True)
class DEM:
    """Heights on a regular grid.

    ``heights`` (rows, cols) float32, NaN where there is no data; ``geotransform`` GDAL's six
    coefficients (any affine grid, rotated ones too); ``crs`` a :class:`pyproj.CRS` or None
    (then the DEM is taken to be in the control's coordinates); ``sigma`` the DEM's stated
    vertical accuracy (1σ, in its height unit), 0 when not stated; ``source`` its file name.
    """

    heights: np.ndarray
    geotransform: Tuple[float, float, float, float, float, float]
    crs: object = None
    sigma: float = 0.0
    source: str = "DEM"
    notes: Tuple[Tuple[str, str], ...] = field(default=(), compare=False)

    def __post_init__(self):
        z = np.asarray(self.heights)
        if z.ndim != 2 or z.shape[0] < 2 or z.shape[1] < 2:
            raise ResectError(N_("{source}: a DEM needs at least 2 × 2 posts").format(source=self.source),
                              path=self.source)
        if z.dtype != np.float32 or not z.flags.c_contiguous:
            object.__setattr__(self, "heights", np.ascontiguousarray(z, dtype=np.float32))
        gt = tuple(float(v) for v in self.geotransform)
        if len(gt) != 6 or not all(math.isfinite(v) for v in gt) or gt[1] * gt[5] - gt[2] * gt[4] == 0:
            raise ResectError(N_("{source}: the DEM's geotransform is not an invertible affine map").format(
                source=self.source), path=self.source)
        object.__setattr__(self, "geotransform", gt)
        if self.crs is not None:
            object.__setattr__(self, "crs", parse_crs(self.crs, field="dem crs"))
        if not (isinstance(self.sigma, (int, float)) and math.isfinite(self.sigma) and self.sigma >= 0):
            raise ResectError(N_("{source}: the DEM's accuracy must be a number ≥ 0, got {sigma!r}").format(
                source=self.source, sigma=self.sigma), field="dem_sigma")
        if not np.isfinite(self.heights).any():
            raise ResectError(N_("{source}: the DEM holds no data").format(source=self.source),
                              path=self.source)

    # ------------------------------------------------------------------ grid geometry
    @property
    def shape(self) -> Tuple[int, int]:
        return self.heights.shape

    @property
    def nodes(self) -> Tuple[int, int]:
        """(nx, ny): posts along u (columns) and v (rows)."""
        return self.heights.shape[1], self.heights.shape[0]

    def node_to_map(self, u, v):
        """Node-grid coordinates → the DEM CRS's (x, y) (post (0, 0) at the first pixel's centre)."""
        g = self.geotransform
        c, r = np.asarray(u, dtype=float) + 0.5, np.asarray(v, dtype=float) + 0.5
        return g[0] + c * g[1] + r * g[2], g[3] + c * g[4] + r * g[5]

    def map_to_node(self, x, y):
        """The DEM CRS's (x, y) → node-grid coordinates (u, v)."""
        g = self.geotransform
        det = g[1] * g[5] - g[2] * g[4]
        dx, dy = np.asarray(x, dtype=float) - g[0], np.asarray(y, dtype=float) - g[3]
        c = (g[5] * dx - g[2] * dy) / det
        r = (-g[4] * dx + g[1] * dy) / det
        return c - 0.5, r - 0.5

    @cached_property
    def height_range(self) -> Tuple[float, float]:
        return float(np.nanmin(self.heights)), float(np.nanmax(self.heights))

    @cached_property
    def mean_height(self) -> float:
        """The mean of the heights there are (NaN for a DEM without any)."""
        return float(np.nanmean(self.heights))

    # ------------------------------------------------------------------ the surface
    def sample(self, u, v) -> np.ndarray:
        """Bilinear heights at node-grid coordinates; NaN off the grid or in a no-data cell."""
        z, _, _ = self._patch(u, v, gradient=False)
        return z

    def sample_with_gradient(self, u, v):
        """(z, ∂z/∂u, ∂z/∂v) of the bilinear surface at node-grid coordinates."""
        return self._patch(u, v, gradient=True)

    def sample_map(self, x, y) -> np.ndarray:
        """Bilinear heights at the DEM CRS's (x, y)."""
        return self.sample(*self.map_to_node(x, y))

    def _patch(self, u, v, gradient):
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        nx, ny = self.nodes
        inside = (u >= 0) & (u <= nx - 1) & (v >= 0) & (v <= ny - 1)
        uu = np.where(inside, u, 0.0)
        vv = np.where(inside, v, 0.0)
        j = np.minimum(uu.astype(np.int64), nx - 2)
        i = np.minimum(vv.astype(np.int64), ny - 2)
        fx, fy = uu - j, vv - i
        Z = self.heights
        z00, z10 = Z[i, j].astype(float), Z[i, j + 1].astype(float)
        z01, z11 = Z[i + 1, j].astype(float), Z[i + 1, j + 1].astype(float)
        e, g, q = z10 - z00, z01 - z00, z00 - z10 - z01 + z11
        z = z00 + e * fx + g * fy + q * fx * fy
        z = np.where(inside, z, np.nan)
        if not gradient:
            return z, None, None
        return z, np.where(inside, e + q * fy, np.nan), np.where(inside, g + q * fx, np.nan)

    # ------------------------------------------------------------------ the max mipmap
    @cached_property
    def pyramid(self) -> Pyramid:
        """The maximum mipmap (levels ≥ 1), built on first use (4/3 of a quarter of the DEM)."""
        Z = self.heights
        ny, nx = Z.shape
        # level 1 straight from the posts: block (a, b) spans posts 2a … 2a+2 (3 × 3, stride 2)
        w1, h1 = max(1, -(-(nx - 1) // 2)), max(1, -(-(ny - 1) // 2))
        P = np.full((2 * h1 + 1, 2 * w1 + 1), np.nan, dtype=np.float32)
        P[:ny, :nx] = Z
        with np.errstate(invalid="ignore"):
            lev = None
            for dy in range(3):
                for dx in range(3):
                    s = P[dy:dy + 2 * h1:2, dx:dx + 2 * w1:2]
                    lev = s.copy() if lev is None else np.fmax(lev, s)
        del P
        lev[np.isnan(lev)] = -np.inf
        levels = [lev]
        while levels[-1].shape != (1, 1):
            a = levels[-1]
            h, w = a.shape
            hp, wp = h + (h & 1), w + (w & 1)
            if (hp, wp) != (h, w):
                b = np.full((hp, wp), -np.inf, dtype=np.float32)
                b[:h, :w] = a
                a = b
            levels.append(np.maximum(np.maximum(a[0::2, 0::2], a[1::2, 0::2]),
                                     np.maximum(a[0::2, 1::2], a[1::2, 1::2])))
        sizes = [lv.size for lv in levels]
        offsets = np.zeros(len(levels) + 1, dtype=np.int64)
        offsets[2:] = np.cumsum(sizes)[:-1]
        data = np.concatenate([lv.ravel() for lv in levels]).astype(np.float32)
        widths = np.array([0] + [lv.shape[1] for lv in levels], dtype=np.int64)
        heights = np.array([0] + [lv.shape[0] for lv in levels], dtype=np.int64)
        return Pyramid(data, offsets, widths, heights)

    @classmethod
    def from_array(cls, heights, geotransform, crs=None, sigma: float = 0.0, nodata=None,
                   source: str = "DEM") -> DEM:
        """A DEM from an array of heights at pixel centres and GDAL's geotransform."""
        z = np.array(heights, dtype=np.float32)
        if nodata is not None:
            z[z == np.float32(nodata)] = np.nan
        return cls(z, tuple(geotransform), crs, float(sigma), source)


def read_dem(path, band: int = 1, sigma: Optional[float] = None, crs=None) -> DEM:
    """Read a DEM (GeoTIFF or any raster GDAL reads) into memory, once.

    Parameters
    ----------
    path : str or os.PathLike
    band : int, optional
        The band holding the heights (default 1); its scale and offset are applied, its
        no-data value becomes NaN.
    sigma : float, optional
        The DEM's vertical accuracy (1σ, in its height unit), propagated into the σ of
        monoplotted points; default 0 (not stated).
    crs : optional
        Overrides the raster's own CRS (anything :func:`~.crs.parse_crs` reads; a compound
        CRS states the heights' vertical datum, e.g. ``EPSG:32632+5773``).

    Raises
    ------
    ResectError
        GDAL missing, a file GDAL cannot open, a missing band, a raster with no geotransform,
        heights that do not decode completely (a truncated or damaged file: GDAL would carry on
        with made-up rows).

    GDAL's own messages never reach stderr: what it says while opening the file becomes a note,
    what it says while decoding the heights a refusal.
    """
    try:
        import osgeo.gdal  # noqa: F401
    except ImportError:
        raise ResectError(N_("reading a DEM needs GDAL (python3-gdal), which is not installed here"),
                          path=str(path)) from None
    from .metadata.image import gdal_exceptions

    name = str(path)
    # GDAL's exceptions on for this read only: QGIS and its plugins run GDAL without them
    with gdal_exceptions() as gdal:
        z, gt, raster_crs, opening = _read_band(gdal, name, band)
    if crs is None:
        crs = raster_crs
    notes = [("dem_gdal", N_("{name}: GDAL: {text}").format(name=name, text=text))
             for text in dict.fromkeys(opening)]
    if sigma is None:
        sigma = 0.0
        notes.append(("dem_sigma_unknown", N_("{name}: no vertical accuracy stated for the DEM; the σ of "
                                              "the intersections come from the pose alone").format(
                                                  name=name)))
    dem = DEM(z, gt, crs, float(sigma), name)
    if dem.crs is not None:
        notes.append(("dem_crs", f"{name}: {label(dem.crs)}"))
    object.__setattr__(dem, "notes", tuple(notes))
    return dem


def _read_band(gdal, name, band):
    """(heights with NaN for no data, scale and offset applied; geotransform; the raster's CRS as
    WKT or None; what GDAL said opening the file), GDAL's exceptions on."""
    from .metadata.image import gdal_messages

    with gdal_messages() as opening:
        try:
            ds = gdal.Open(name, gdal.GA_ReadOnly)
        except RuntimeError as exc:
            raise ResectError(N_("{name}: cannot open the DEM ({reason})").format(
                name=name, reason=_gdal_reason(exc)), path=name) from None
    if ds is None:
        raise ResectError(N_("{name}: cannot open the DEM").format(name=name), path=name)
    if not 1 <= band <= ds.RasterCount:
        raise ResectError(N_("{name}: the DEM has no band {band} ({count} bands)").format(
            name=name, band=band, count=ds.RasterCount), path=name)
    gt = ds.GetGeoTransform(can_return_null=True)
    if gt is None:
        raise ResectError(N_("{name}: the DEM has no georeferencing (no geotransform)").format(name=name),
                          path=name)
    b = ds.GetRasterBand(band)
    with gdal_messages() as decoding:
        try:
            z = b.ReadAsArray(buf_type=gdal.GDT_Float32)
        except (RuntimeError, MemoryError) as exc:
            raise ResectError(N_("{name}: cannot read the DEM's heights ({reason})").format(
                name=name, reason=_gdal_reason(exc)), path=name) from None
    if decoding:  # libjpeg's "Premature end of JPEG file", a libtiff read warning: rows made up
        raise ResectError(N_("{name}: the DEM's heights do not decode completely ({problem}): truncated "
                             "or damaged").format(name=name, problem=decoding[0]), path=name)
    nd = b.GetNoDataValue()
    if nd is not None:
        z[z == np.float32(nd)] = np.nan
    scale, offset = b.GetScale(), b.GetOffset()
    if scale not in (None, 1.0) or offset not in (None, 0.0):
        z = z * np.float32(scale or 1.0) + np.float32(offset or 0.0)
    srs = ds.GetSpatialRef()
    return z, gt, (srs.ExportToWkt(["FORMAT=WKT2_2019"]) if srs is not None else None), opening


def _gdal_reason(exc) -> str:
    return " ".join(str(exc).split())[:200]


__all__ = ["DEM", "Pyramid", "read_dem"]
