"""The orthophoto's map grid (:func:`.ortho.orthorectify`'s plan, before any block): the image's
depth map and the grid's extent and resolution.

The depth map is the distance to the first intersection of the rays of a lattice of image
pixels (at most :data:`_DEPTH_NODES` of them, every ``step``-th pixel each way; :mod:`.raycast`
without refinement — centimetres do); the map is the north-up rectangle of the control's CRS
around the footprint and the hits; its default resolution the image's median ground sampling
distance between neighbouring lattice hits, coarser where needed to keep the footprint within
the image's pixel count of map pixels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ResectError
from .i18n import N_

_DEPTH_NODES = 1_600_000  # the depth map's lattice, at most
_MAX_PIXELS = 2_000_000_000


@dataclass(frozen=True)
class _Grid:
    x0: float
    y1: float
    rx: float
    ry: float
    nx: int
    ny: int
    res_m: float
    depth: object  # the depth map
    tol: float  # m: how far behind the seen surface a ground point still counts as seen
    mean_height: float  # the DEM's mean height (for map pixels it has no height for)


@dataclass(frozen=True)
class _DepthMap:
    """Distances to the first intersection of the rays of every ``step``-th image pixel."""

    step: int
    D: np.ndarray  # (rows, cols), inf where the ray meets nothing


def _plan(terrain, resolution) -> _Grid:
    from .footprint import footprint
    from .monoplot import _rays

    pose = terrain.pose
    cam = pose.camera
    W, H = cam.width, cam.height
    step = _depth_step(W, H)
    # a uniform lattice: its last row and column may lie just past the border (rays all the same)
    cc, rr = np.meshgrid(np.arange(0, W + step, step, dtype=float), np.arange(0, H + step, step, dtype=float))
    origin, d = _rays(terrain, np.column_stack([cc.ravel(), rr.ravel()]), None)  # in the workers
    t, node, code, _ = terrain.cast(origin, d, refine=False)  # a depth map: cm do
    ok = (code == 0) & np.isfinite(t)  # raycast.HIT
    if not ok.any():
        raise ResectError(N_("orthorectify: no part of the image meets the DEM"), field="dem")
    D = np.where(ok, t, np.inf).reshape(cc.shape)
    # the map's extent: the footprint and the hits (every 4th node of the lattice each way)
    fp = footprint(pose, terrain, samples=64)
    few = np.zeros(cc.shape, dtype=bool)
    few[::4, ::4] = True
    few = few.ravel() & ok
    z = terrain.dem.sample(node[few, 0], node[few, 1])
    pts = np.vstack([terrain.to_control(node[few, 0], node[few, 1], z), fp.polygon])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    xmin, ymin = pts[:, 0].min(), pts[:, 1].min()
    xmax, ymax = pts[:, 0].max(), pts[:, 1].max()
    per_m = _units_per_metre(pose, 0.5 * (xmin + xmax), 0.5 * (ymin + ymax))
    if resolution is None:
        area_m2 = _polygon_area(fp.polygon) / (per_m[0] * per_m[1])
        res = max(_gsd(origin, d, t, ok, cc.shape, step, terrain.cell_size),
                  math.sqrt(max(area_m2, 0.0) / (W * H)))
        res = float(f"{res:.2g}") if res > 0 else terrain.cell_size
    else:
        res = float(resolution)
    rx, ry = res * per_m[0], res * per_m[1]
    x0 = math.floor(xmin / rx) * rx
    y1 = math.ceil(ymax / ry) * ry
    nx = max(1, int(math.ceil((xmax - x0) / rx)))
    ny = max(1, int(math.ceil((y1 - ymin) / ry)))
    if nx * ny > _MAX_PIXELS:
        raise ResectError(N_("--resolution: {res:g} m makes a map of {nx} × {ny} pixels; give a coarser "
                             "one").format(res=res, nx=nx, ny=ny), field="resolution")
    tol = 1.5 * terrain.cell_size + 0.5 * res
    return _Grid(x0, y1, rx, ry, nx, ny, res, _DepthMap(step, D), tol, terrain.dem.mean_height)


def _depth_step(W, H) -> int:
    """The depth map's lattice for a W × H image takes every ``step``-th pixel each way: at most
    about :data:`_DEPTH_NODES` of them."""
    return max(2, int(math.ceil(math.sqrt(W * H / _DEPTH_NODES))))


def depth_rays(W, H) -> int:
    """How many rays the depth map of a W × H image casts (:func:`_plan`'s lattice)."""
    step = _depth_step(W, H)
    return len(range(0, W + step, step)) * len(range(0, H + step, step))


def _gsd(origin, d, t, ok, shape, step, fallback) -> float:
    """The median ground distance between neighbouring lattice hits, per image pixel."""
    Wk = (origin + np.where(ok, t, np.nan)[:, None] * d).reshape(shape + (3,))
    g = np.sqrt(np.concatenate([_squared_distances(Wk[:, 1:], Wk[:, :-1]).ravel(),
                                _squared_distances(Wk[1:], Wk[:-1]).ravel()])) / step
    g = g[np.isfinite(g)]
    return float(np.median(g)) if g.size else fallback


def _squared_distances(a, b):
    """|a − b|² along the last axis (3), summed in the order np.linalg.norm sums it, without
    its temporaries."""
    e = a - b
    s = e[..., 0] * e[..., 0]
    s += e[..., 1] * e[..., 1]
    s += e[..., 2] * e[..., 2]
    return s


def _units_per_metre(pose, x, y):
    """CRS units per metre along X and Y at (x, y): 1 for metre grids and cartesian poses,
    the axis unit's factor for a grid in feet, degrees per metre for a geographic CRS."""
    gf = pose.ground_frame
    if gf is None:
        return 1.0, 1.0
    if gf.kind == "geographic":
        lon, lat, _ = gf.to_geodetic(np.array([[x, y, 0.0]]))
        e2 = gf.ellipsoid.e2
        s = math.sin(math.radians(float(lat[0])))
        w = math.sqrt(1 - e2 * s * s)
        n_rad = gf.ellipsoid.a / w
        m_rad = gf.ellipsoid.a * (1 - e2) / w**3
        return (math.degrees(1.0 / (n_rad * math.cos(math.radians(float(lat[0]))))),
                math.degrees(1.0 / m_rad))
    crs = gf.crs.sub_crs_list[0] if gf.crs.is_compound else gf.crs
    f = crs.axis_info[0].unit_conversion_factor or 1.0
    return 1.0 / f, 1.0 / f


def _polygon_area(p) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))
