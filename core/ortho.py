"""Orthorectification: the image resampled onto a map grid of the control's CRS through a DEM.

:func:`orthorectify` writes a Cloud-Optimised GeoTIFF (tiled, compressed, overviews) whose
bands are the image's, plus a last band that says what each map pixel is: 1 ground seen in
the image, 2 ground hidden behind terrain (occluded), no data outside the image or the DEM.
Image bands hold their no-data value (0 for unsigned integers, the type's minimum for signed
ones, NaN for floats; a seen pixel of that value is moved by one) wherever that band is not 1.

Per block of the map grid (bounded memory, whatever the image's size):

1. the source pixel of each map pixel: the DEM's height under its centre (bilinear,
   :mod:`.dem`), the ground point in the pose's working frame (:mod:`.terrain`), its pixel in
   the raw image (:func:`.projection.project_work`: the collinearity equations and the inverse
   of the distortion; compiled in :mod:`.ortho_engine`, the same numbers) — exact on a lattice
   of every 8th, 4th, 2nd map pixel or every one, the coarsest whose bilinear interpolation
   stays within 0.1 image pixel of the exact values (checked at the lattice cells' centres;
   rough terrain needs the finer ones);
2. visibility: the image's depth map — the distance to the first intersection of the rays of a
   lattice of image pixels (:mod:`.raycast`) — says, for most map pixels, whether the ground
   point is what the image sees there (its distance matches the depth) or lies behind it; where
   the lattice cannot tell (near silhouettes, where the depth jumps), the ground point's own ray
   is cast.  Ground behind a hill is marked occluded instead of receiving the hill's pixels a
   second time;
3. the resampling: the image window the block's seen pixels need is read (GDAL) and
   interpolated bilinearly at each seen pixel's source point — the lattice interpolated as in
   step 1 — by :mod:`.ortho_engine` (compiled, or numpy): the same source positions and grey
   levels as GDAL's warper given the lattice as a destination geolocation array (exact,
   bilinear, ``XSCALE=YSCALE=1``), which the tests compare it with, in a third of its time;
4. the file: the blocks and their overviews (2 × 2 means of what is not no-data, level from
   level, as GDAL's AVERAGE) go to a tiled GeoTIFF, which GDAL's COG driver copies into the
   cloud-optimised layout, compressed.

Why not the alternatives: GDAL's RPC transformer with a DEM would need rational polynomials
fitted to the frame camera, which cannot follow a wide-angle oblique view with distortion to a
fraction of a pixel near the horizon, and knows nothing of occlusion; a source geolocation
array (the ground point of each image pixel) makes GDAL invert a map that folds behind every
hill — the double mapping this module exists to avoid.  GDAL's warper through the destination
lattice gives exactly our resampling but spends most of its time on the geolocation machinery
(a backmap it builds for every block, the transformation of every pixel), its approximate
transformer and a plain geotransform per block do not help; and GDAL's own overviews cost the
COG copy twice what the blocks' averages do.  The geometry, the interpolation and the
overviews are ours; reading the image, no-data and file writing GDAL's.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .errors import ResectError
from .i18n import N_
from .ortho_plan import _Grid, _plan

SEEN, HIDDEN = 1, 2
BLOCK = 512
_LATTICE = 16  # map pixels between exact PROJ transformations of a block (DEM in another CRS)
# image pixels: the geolocation lattice's interpolation error at most (GDAL's own default for
# the transformations it approximates is 0.125 px)
_GEOLOC_TOL = 0.1
_RAW_INTERMEDIATE = 1 << 31  # bytes: the intermediate GeoTIFF uncompressed up to this size (_write)
_DECODE_KINDS = {"JPEG": "jpeg", "PNG": "png"}  # whose file structure verify_decodes checks to its end


@dataclass(frozen=True)
class Orthophoto:
    """What :func:`orthorectify` wrote: ``path``, ``size`` (columns, rows), ``geotransform``,
    ``resolution`` (x, y) in the CRS's units, ``resolution_m`` the asked/chosen ground pixel in
    metres, ``counts`` map pixels per class (``outside``, ``seen``, ``hidden``), ``crs`` WKT or
    None, ``notes``."""

    path: str
    size: Tuple[int, int]
    geotransform: Tuple[float, ...]
    resolution: Tuple[float, float]
    resolution_m: float
    counts: dict
    crs: Optional[str]
    notes: Tuple[Tuple[str, str], ...] = ()


def orthorectify(image, pose, dem, resolution: Optional[float] = None, out_path=None, *,
                 engine: str = "auto", block: int = BLOCK, compress: str = "DEFLATE",
                 threads: Optional[int] = None, progress=None) -> Orthophoto:
    """Orthorectify ``image`` through ``pose`` onto ``dem``; write a COG to ``out_path``.

    Parameters
    ----------
    image : str or os.PathLike
        The raw image (any raster GDAL reads; its size must be the camera's).
    pose : Pose, Resection, dict or path
    dem : Terrain, DEM or path
    resolution : float, optional
        Ground pixel in metres; default the image's median ground sampling distance, coarser
        where needed to keep the footprint within the image's pixel count of map pixels.
    out_path : str or os.PathLike
        The GeoTIFF to write (atomically: a failure leaves nothing behind).
    compress : str
        GeoTIFF compression (DEFLATE, ZSTD, LZW, …).
    threads : int, optional
        Worker threads over the map's blocks (default the CPU count).
    progress : callable, optional
        ``progress(fraction)`` after each block, in the calling thread (0 … 1); returning
        False cancels: nothing is written, :class:`ResectError` ("cancelled") is raised.

    Raises
    ------
    ResectError
        GDAL missing; an unreadable image or one whose size is not the camera's; a pose with a
        geocentric CRS (no map grid); a bad resolution; nothing of the image on the DEM;
        cancelled through ``progress``; an image that does not decode completely (cut short or
        damaged: GDAL would carry on with grey or made-up rows), named.

    GDAL's exceptions are on only for the call (the caller's setting is restored: QGIS runs
    without them), and its own messages never reach stderr.
    """
    try:
        from osgeo import osr
    except ImportError:
        raise ResectError(N_("orthorectify needs GDAL (python3-gdal), which is not installed here"),
                          field="image") from None
    from .metadata.image import gdal_exceptions

    with gdal_exceptions() as gdal:
        return _orthorectify(gdal, osr, image, pose, dem, resolution, out_path, engine, block, compress,
                             threads, progress)


def _orthorectify(gdal, osr, image, pose, dem, resolution, out_path, engine, block, compress, threads,
                  progress) -> Orthophoto:
    from .metadata.image import gdal_messages, structure_problem, verify_decodes
    from .monoplot import terrain_for

    if out_path is None:
        raise ResectError(N_("orthorectify: give the output path"), field="output")
    if resolution is not None and not (isinstance(resolution, (int, float)) and math.isfinite(resolution)
                                       and resolution > 0):
        raise ResectError(N_("--resolution: must be a positive number of metres, got {resolution!r}").format(
            resolution=resolution), field="resolution")
    terrain = terrain_for(pose, dem, engine)
    pose = terrain.pose
    cam = pose.camera
    if not cam.has_pixel_geometry:
        raise ResectError(N_("orthorectify: the camera needs pixel_size, width and height"),
                          field="pixel_size")
    name = os.fspath(image)
    with gdal_messages():  # what GDAL says opening an intact file is no reason to refuse it
        try:
            src = gdal.Open(name, gdal.GA_ReadOnly)
        except RuntimeError as exc:
            raise ResectError(N_("{name}: cannot open the image ({reason})").format(
                name=name, reason=" ".join(str(exc).split())[:160]), path=name) from None
    if (src.RasterXSize, src.RasterYSize) != (cam.width, cam.height):
        raise ResectError(N_("{name}: the image is {width} × {height} pixels, the camera {cam_width} × "
                             "{cam_height}").format(name=name, width=src.RasterXSize, height=src.RasterYSize,
                                                    cam_width=cam.width, cam_height=cam.height),
                          path=name, field="width")
    if pose.ground_frame is not None and pose.ground_frame.kind == "geocentric":
        raise ResectError(N_("orthorectify: the control's CRS is geocentric; an orthophoto needs a map CRS"),
                          field="crs")
    # before the map is planned: a JPEG, PNG or TIFF cut short opens, and its missing rows would
    # be resampled into the orthophoto as grey ground
    out_path = os.fspath(out_path)
    kind = _DECODE_KINDS.get(src.GetDriver().ShortName, "other")
    if not _strips_without_random_access(gdal, src):
        verify_decodes(name, kind)
        grid = _plan(terrain, resolution)
        return _write(gdal, osr, src, terrain, grid, out_path, block, compress, threads, progress, name)
    # an image read in strips (a JPEG, PNG, compressed strip TIFF) decodes from its start for every
    # window read out of order: a tiled copy beside the output, made once, reads any window
    # directly — and that one decode of every pixel, GDAL's and the decoder's messages refusing
    # the image (_reading), after its file structure is checked to its end, is also the check
    # verify_decodes makes (which would decode it a second time).  Uncompressed (the image's bytes
    # on disk for the call): compressing it cost as much as decoding the JPEG three times over.
    problem = structure_problem(name, kind)
    if problem is not None:
        raise _damaged(name, problem)
    fd, tiled = tempfile.mkstemp(prefix=".resect-src-", suffix=".tif", dir=_folder(out_path))
    os.close(fd)
    failed = []  # the copy's exception

    def copy():  # GDAL works without the GIL: the copy runs beside the plan (src is not used there)
        try:
            with _reading(gdal_messages, name):
                gdal.Translate(tiled, src, options=gdal.TranslateOptions(
                    format="GTiff", creationOptions=["TILED=YES", "BIGTIFF=IF_SAFER"]))
        except BaseException as exc:
            failed.append(exc)

    worker = threading.Thread(target=copy, name="resect-ortho-copy", daemon=True)
    try:
        worker.start()
        try:
            grid = _plan(terrain, resolution)
        finally:
            worker.join()
            if failed:  # a damaged image is what to report, whatever the plan said
                raise failed[0]
        return _write(gdal, osr, src, terrain, grid, out_path, block, compress, threads, progress, tiled)
    finally:
        if worker.ident is not None:
            worker.join()
        with contextlib.suppress(OSError):
            os.unlink(tiled)


def _folder(out_path):
    folder = os.path.dirname(os.path.abspath(out_path)) or "."
    if not os.path.isdir(folder):
        raise ResectError(N_("{path}: the folder does not exist").format(path=out_path), path=out_path)
    return folder


# ---------------------------------------------------------------------------- one block
def _exact_sources(terrain, grid: _Grid, jx, iy):
    """Exact source coordinates of the map pixels (row iy[i], column jx[j]) of the grid.

    Returns src (n, m, 2) — smooth everywhere: hidden ground and ground outside the image
    keep their projections, pixels without a DEM height take the DEM's mean height — the
    distance from the projection centre (n, m) and ``front`` (n, m): in front of the camera.
    """
    from .projection import _NEWTON_STEPS, project_work

    pose = terrain.pose
    cam = pose.camera
    X = grid.x0 + (np.asarray(jx, dtype=float) + 0.5) * grid.rx
    Y = grid.y1 - (np.asarray(iy, dtype=float) + 0.5) * grid.ry
    u, v = _node_coords(terrain, X, Y)
    from . import ortho_engine

    k = ortho_engine.exact(terrain.engine, u.size)
    if k is not None:  # the same numbers, in two loops instead of some sixty array passes
        heights, project = k
        z = np.empty(u.shape)
        heights(terrain.dem.heights, np.ascontiguousarray(u).ravel(), np.ascontiguousarray(v).ravel(),
                float(grid.mean_height), z.ravel())
        Wp = _to_work(terrain, u, v, z)
        d = cam.distortion
        src = np.empty(u.shape + (2,))
        dist = np.empty(u.shape)
        front = np.empty(u.shape, dtype=np.bool_)
        Wp = Wp.reshape(-1, 3)
        project(Wp, np.ascontiguousarray((Wp - pose.position) @ pose.rotation, dtype=float),
                np.asarray(pose.position, dtype=float),
                float(cam.focal_length), float(cam.principal_point[0]), float(cam.principal_point[1]),
                np.array([d.k1, d.k2, d.k3, d.p1, d.p2], dtype=float), _NEWTON_STEPS,
                float(cam.pixel_size[0]), float(cam.pixel_size[1]), float(cam.width), float(cam.height),
                src.reshape(-1, 2), dist.ravel(), front.ravel())
        return src, dist, front
    z = terrain.dem.sample(u, v)
    z = np.where(np.isfinite(z), z, grid.mean_height)
    Wp = terrain.to_work(u, v, z)
    pr = project_work(cam, pose.position, pose.rotation, Wp.reshape(-1, 3))
    src = np.where(np.isfinite(pr.pixels), pr.pixels, pr.ideal)
    src[:, 0] = np.clip(src[:, 0], -cam.width, 2.0 * cam.width)
    src[:, 1] = np.clip(src[:, 1], -cam.height, 2.0 * cam.height)
    dist = np.linalg.norm(Wp - pose.position, axis=-1)
    return src.reshape(u.shape + (2,)), dist, (pr.status != "behind_camera").reshape(u.shape)


def _to_work(terrain, u, v, z):
    """Ψ (:meth:`.terrain.Terrain.to_work`) at the points, (…, 3) contiguous: its polynomial
    compiled (:func:`.ortho_engine.psi`, the same numbers), else the terrain's own pass."""
    from . import ortho_engine

    poly = None if terrain.affine else terrain._poly
    k = None if poly is None else ortho_engine.psi(terrain.engine, u.size)
    if k is None:
        return np.ascontiguousarray(terrain.to_work(u, v, z), dtype=float)
    out = np.empty(np.shape(u) + (3,))
    k(np.ascontiguousarray(u, dtype=float).ravel(), np.ascontiguousarray(v, dtype=float).ravel(),
      np.ascontiguousarray(z, dtype=float).ravel(), np.asarray(poly.centre, dtype=float),
      np.asarray(poly.scale, dtype=float), np.ascontiguousarray(poly.coef, dtype=float), int(poly.deg),
      out.reshape(-1, 3))
    return out


def _lattice(terrain, grid, bx, by, w, h, step):
    # nodes from the first pixel to at least the last (a node past it when it falls on one)
    nw, nh = (w - 1) // step + 2, (h - 1) // step + 2
    jx, iy = bx + np.arange(nw) * step, by + np.arange(nh) * step
    return _exact_sources(terrain, grid, jx, iy) + (jx, iy)


def _lattice_error(terrain, grid, S, front, jx, iy, step, every=1) -> float:
    """The lattice's interpolation error (image pixels) at its cells' centres (at every
    ``every``-th cell each way), where they see the image."""
    if step == 1:
        return 0.0
    cam = terrain.pose.camera
    half = step // 2
    M, _, mfront = _exact_sources(terrain, grid, jx[:-1:every] + half, iy[:-1:every] + half)
    lo, hi = slice(None, -1, every), slice(1, None, every)  # the cells' first and last nodes
    avg = 0.25 * (S[lo, lo] + S[hi, lo] + S[lo, hi] + S[hi, hi])
    corners = front[lo, lo] & front[hi, lo] & front[lo, hi] & front[hi, hi]
    near = (mfront & corners & (M[..., 0] > -2) & (M[..., 0] < cam.width + 2)
            & (M[..., 1] > -2) & (M[..., 1] < cam.height + 2))
    err = np.abs(M - avg).max(axis=-1)[near]
    return float(err.max()) if err.size else 0.0


def _block_sources(terrain, grid: _Grid, bx, by, w, h):
    """The geolocation lattice of one block and the class (0, SEEN, HIDDEN) of its pixels.

    Source coordinates are exact on a lattice of every ``step``-th map pixel, the coarsest
    step (8, 4, 2 or 1) at which bilinear interpolation between its nodes reproduces the exact
    coordinates at the lattice cells' centres to :data:`_GEOLOC_TOL` pixel — GDAL's warper
    interpolates the lattice the same way.  The error of the 8-step lattice predicts the step
    (it shrinks with the step's square).  Returns (step, col, row, cls): col and row (nh, nw)
    at the nodes, cls (h, w).
    """
    pose = terrain.pose
    cam = pose.camera
    step = 8
    S, D, front, jx, iy = _lattice(terrain, grid, bx, by, w, h, step)
    err = _lattice_error(terrain, grid, S, front, jx, iy, step)
    while err > _GEOLOC_TOL and step > 1:
        step = max(1, min(step // 2, 2 ** int(math.floor(math.log2(max(step * math.sqrt(_GEOLOC_TOL / err),
                                                                        1.0))))))
        S, D, front, jx, iy = _lattice(terrain, grid, bx, by, w, h, step)
        err = _lattice_error(terrain, grid, S, front, jx, iy, step, every=2)  # the step predicted: a check
    X = grid.x0 + (bx + np.arange(w) + 0.5) * grid.rx
    Y = grid.y1 - (by + np.arange(h) + 0.5) * grid.ry
    u, v = _pixel_node_coords(terrain, X, Y)
    from . import ortho_engine

    k = ortho_engine.kernel(terrain.engine, w * h)
    if k is not None:
        cls = np.empty((h, w), dtype=np.uint8)
        k(np.ascontiguousarray(S), np.ascontiguousarray(D), np.ascontiguousarray(front), step,
          u, v, terrain.dem.heights, grid.depth.D,
          float(grid.depth.step), float(grid.tol), float(cam.width), float(cam.height), cls)
        amb = np.flatnonzero(cls.ravel() == ortho_engine.AMBIGUOUS)
        if amb.size:
            uu, vv = u.ravel()[amb], v.ravel()[amb]
            cls.ravel()[amb] = np.where(_own_ray_sees(terrain, grid, uu, vv, terrain.dem.sample(uu, vv)),
                                        SEEN, HIDDEN)
        S = _finite(S)
        return step, S[..., 0], S[..., 1], cls
    # per pixel (numpy): the lattice interpolated (as GDAL will), the DEM's own height, the class
    fx = (np.arange(w) % step) / step
    fy = (np.arange(h) % step) / step
    j0, i0 = np.arange(w) // step, np.arange(h) // step
    col = _interp(S[..., 0], i0, j0, fy, fx, step)
    row = _interp(S[..., 1], i0, j0, fy, fx, step)
    dist = _interp(D, i0, j0, fy, fx, step)
    ok = (col > 0.5) & (col < cam.width - 0.5) & (row > 0.5) & (row < cam.height - 0.5)
    if step > 1:
        allfront = front[:-1, :-1] & front[1:, :-1] & front[:-1, 1:] & front[1:, 1:]
        ok &= allfront[np.minimum(i0, allfront.shape[0] - 1)][:, np.minimum(j0, allfront.shape[1] - 1)]
    else:
        ok &= front[:h, :w]
    z = terrain.dem.sample(u, v)
    ok &= np.isfinite(z)
    cls = np.zeros((h, w), dtype=np.uint8)
    on = np.flatnonzero(ok.ravel())
    if on.size:
        px = np.column_stack([col.ravel()[on], row.ravel()[on]])
        seen = _visible(grid, px, dist.ravel()[on])
        amb = np.flatnonzero(seen < 0)
        if amb.size:
            a = on[amb]
            seen[amb] = _own_ray_sees(terrain, grid, u.ravel()[a], v.ravel()[a], z.ravel()[a])
        cls.ravel()[on] = np.where(seen.astype(bool), SEEN, HIDDEN)
    S = _finite(S)
    return step, S[..., 0], S[..., 1], cls


def _own_ray_sees(terrain, grid, u, v, z):
    """Whether the ray from the camera to each ground point (DEM grid space) first meets the
    ground there, within the tolerance: the distance to the cast's first hit is all it needs
    (not the hits' statuses, points and frames a monoplot computes)."""
    pose = terrain.pose
    d = terrain.to_work(u, v, z) - pose.position
    dist = np.linalg.norm(d, axis=1)
    t = terrain.cast(pose.position, d / dist[:, None])[0]
    t = np.where(np.isfinite(t), t, np.inf)
    return t >= dist - grid.tol


def _finite(S):
    """The lattice with the nodes behind the camera given some finite value (GDAL interpolates
    every node; those pixels are masked anyway)."""
    fin = np.all(np.isfinite(S), axis=-1)
    if fin.all():
        return S
    S = S.copy()
    S[~fin] = np.median(S[fin], axis=0) if fin.any() else 0.0
    return S


def _interp(V, i0, j0, fy, fx, step):
    """Bilinear interpolation of lattice values V (nh, nw) at every pixel of the block."""
    if step == 1:
        return V[: len(i0), : len(j0)]
    ia, ja = np.minimum(i0, V.shape[0] - 2), np.minimum(j0, V.shape[1] - 2)
    fy = (i0 - ia + fy)[:, None]
    fx = (j0 - ja + fx)[None, :]
    v00, v01 = V[ia][:, ja], V[ia][:, ja + 1]
    v10, v11 = V[ia + 1][:, ja], V[ia + 1][:, ja + 1]
    return (v00 * (1 - fx) + v01 * fx) * (1 - fy) + (v10 * (1 - fx) + v11 * fx) * fy


def _pixel_node_coords(terrain, X, Y):
    """:func:`_node_coords` of a block's every pixel, (h, w) each: for a north-up DEM in the
    control's CRS u depends on X alone and v on Y alone — the same numbers from a row and a
    column (the rotation terms are exact zeros), broadcast instead of computed h × w times."""
    g = terrain.dem.geotransform
    if terrain._transform is None and g[2] == 0 and g[4] == 0:
        u, _ = terrain.dem.map_to_node(X, np.full_like(X, Y[0]))
        _, v = terrain.dem.map_to_node(np.full_like(Y, X[0]), Y)
        return np.broadcast_to(u[None, :], (len(Y), len(X))), np.broadcast_to(v[:, None], (len(Y), len(X)))
    u, v = _node_coords(terrain, X, Y)
    u, v = np.broadcast_arrays(u, v)
    return np.ascontiguousarray(u), np.ascontiguousarray(v)


def _node_coords(terrain, X, Y):
    """DEM node coordinates of the map pixels' centres (X (w,), Y (h,)): exact when the DEM is
    in the control's CRS (an affine map), else exact on a lattice and bilinear between."""
    if terrain._transform is None:
        return terrain.dem.map_to_node(X[None, :], Y[:, None] + 0 * X[None, :])
    w, h = len(X), len(Y)
    jx = np.unique(np.r_[np.arange(0, w, _LATTICE), w - 1])
    iy = np.unique(np.r_[np.arange(0, h, _LATTICE), h - 1])
    XX, YY = np.meshgrid(X[jx], Y[iy])
    uu, vv = terrain.control_to_node(XX, YY)
    out = []
    for a in (uu, vv):
        # separable bilinear interpolation: along X, then along Y
        along = np.stack([np.interp(np.arange(w), jx, r) for r in a])
        out.append(np.stack([np.interp(np.arange(h), iy, c) for c in along.T], axis=1))
    return out[0], out[1]


def _visible(grid: _Grid, px, dist):
    """1 seen, 0 hidden, −1 undecided, from the image's depth map (module docstring, step 2)."""
    dm = grid.depth
    D = dm.D
    fx = px[:, 0] / dm.step
    fy = px[:, 1] / dm.step
    j = np.clip(np.floor(fx).astype(np.int64), 0, D.shape[1] - 2)
    i = np.clip(np.floor(fy).astype(np.int64), 0, D.shape[0] - 2)
    fx, fy = fx - j, fy - i
    d00, d10, d01, d11 = D[i, j], D[i, j + 1], D[i + 1, j], D[i + 1, j + 1]
    dmin = np.minimum(np.minimum(d00, d10), np.minimum(d01, d11))
    dmax = np.maximum(np.maximum(d00, d10), np.maximum(d01, d11))
    with np.errstate(invalid="ignore"):
        dint = (d00 * (1 - fx) + d10 * fx) * (1 - fy) + (d01 * (1 - fx) + d11 * fx) * fy
    tol = grid.tol + 1e-4 * dist
    out = np.full(len(dist), -1, dtype=np.int8)
    # a smooth depth (the four nodes on one plane, to the tolerance) is interpolated well however
    # steeply it changes across the image; a silhouette between the nodes twists it
    with np.errstate(invalid="ignore"):
        smooth = np.isfinite(dmax) & (np.abs(d00 + d11 - d10 - d01) <= 2 * tol)
    out[smooth & (np.abs(dist - dint) <= tol)] = 1
    out[dist < dmin - tol] = 1
    out[np.isfinite(dmax) & (dist > dmax + tol)] = 0
    return out


# ---------------------------------------------------------------------------- writing
def _write(gdal, osr, src, terrain, grid: _Grid, out_path, block, compress, threads, progress, image_name):
    """The blocks (in ``threads`` workers, reading the image from ``image_name``: the image itself
    or its tiled copy) into the intermediate GeoTIFF, copied into the COG at ``out_path``."""
    from osgeo import gdal_array

    from .metadata.image import gdal_messages

    pose = terrain.pose
    nb = src.RasterCount
    b1 = src.GetRasterBand(1)
    dtype = b1.DataType
    nodata = _nodata_for(gdal, dtype)
    folder = _folder(out_path)
    fd, tmp = tempfile.mkstemp(prefix=".resect-ortho-", suffix=".tif", dir=folder)
    os.close(fd)
    fd, tmp_cog = tempfile.mkstemp(prefix=".resect-cog-", suffix=".tif", dir=folder)
    os.close(fd)
    temps = [tmp]
    counts = {"outside": 0, "seen": 0, "hidden": 0}
    gt = (grid.x0, grid.rx, 0.0, grid.y1, 0.0, -grid.ry)
    wkt = None
    if pose.crs is not None:
        crs = pose.crs.sub_crs_list[0] if pose.crs.is_compound else pose.crs
        wkt = crs.to_wkt()
    try:
        # the intermediate file, read once by the COG copy: uncompressed up to _RAW_INTERMEDIATE
        # bytes (ZSTD's compression when it is flushed and its decompression in the copy cost
        # 1.5–2 s of CPU for a 24 MP image, for 225 MB of temporary disk instead of 80–200), ZSTD
        # level 1 beyond (a map of up to 2·10⁹ pixels would need 3–4× the disk)
        raw = grid.nx * grid.ny * (nb + 1) * gdal.GetDataTypeSize(dtype) // 8 * 4 // 3
        gt_opts = ["TILED=YES", f"BLOCKXSIZE={block}", f"BLOCKYSIZE={block}", "BIGTIFF=IF_SAFER",
                   "INTERLEAVE=PIXEL"] + (["COMPRESS=NONE"] if raw <= _RAW_INTERMEDIATE
                                          else ["COMPRESS=ZSTD", "ZSTD_LEVEL=1"])
        out = gdal.GetDriverByName("GTiff").Create(tmp, grid.nx, grid.ny, nb + 1, dtype, options=gt_opts)
        out.SetGeoTransform(gt)
        if wkt is not None:
            srs = osr.SpatialReference()
            srs.ImportFromWkt(wkt)
            srs.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
            out.SetSpatialRef(srs)
        for k in range(nb):
            ob = out.GetRasterBand(k + 1)
            ob.SetNoDataValue(nodata)
            ci = src.GetRasterBand(k + 1).GetColorInterpretation()
            ob.SetColorInterpretation(ci)
        vb = out.GetRasterBand(nb + 1)
        vb.SetNoDataValue(nodata)  # one no-data value for all the bands of a GeoTIFF
        vb.SetDescription("visibility: 1 ground seen in the image, 2 ground hidden behind terrain")
        out.SetMetadata({"RESECT_VISIBILITY_BAND": str(nb + 1), "RESECT_VISIBILITY_SEEN": str(SEEN),
                         "RESECT_VISIBILITY_HIDDEN": str(HIDDEN),
                         "RESECT_IMAGE": os.path.basename(src.GetDescription()),
                         "RESECT_RESOLUTION_M": f"{grid.res_m:g}"})
        levels = _overview_levels(grid.nx, grid.ny, block)
        own_overviews = all(block % f == 0 for f in levels)
        if levels and own_overviews:
            out.BuildOverviews("NONE", levels)  # made empty here, filled block by block below
        jobs = [(bx, by, min(block, grid.nx - bx), min(block, grid.ny - by))
                for by in range(0, grid.ny, block) for bx in range(0, grid.nx, block)]
        lock = threading.Lock()
        buf_type = gdal_array.NumericTypeCodeToGDALTypeCode(_numpy_type(gdal, dtype))  # as the blocks hold it
        local = threading.local()  # a GDAL dataset is not to be shared between threads
        source = src.GetDescription()

        def run(job):
            # GDAL's handler stack is per thread: each worker collects its own messages (none
            # reach stderr); those of reading the image refuse it (_reading), the others' are
            # dropped
            with gdal_messages():
                _run(job)

        def _run(job):
            bx, by, w, h = job
            step, col, row, cls = _block_sources(terrain, grid, bx, by, w, h)
            if getattr(local, "src", None) is None:
                local.src = gdal.Open(image_name, gdal.GA_ReadOnly)
            # pixel-interleaved (rows, cols, bands), as the GeoTIFF: a pixel's bands side by side,
            # the visibility band last (filled here: no copy of the image bands to append it)
            data = _resample_block(gdal, local.src, step, col, row, cls, nb, dtype, nodata, w, h,
                                   terrain.engine, lambda: _reading(gdal_messages, source), extra=1)
            data[..., nb] = np.where(cls == 0, nodata, cls)
            pyramid = _halvings(data, nodata, len(levels), terrain.engine) if own_overviews else []
            with lock:
                # the block's every band in one call, straight from the pixel-interleaved buffer
                size = data.dtype.itemsize
                out.WriteRaster(bx, by, w, h, data, buf_type=buf_type, band_list=list(range(1, nb + 2)),
                                buf_pixel_space=(nb + 1) * size, buf_line_space=(nb + 1) * size * w,
                                buf_band_space=size)
                for k in range(nb + 1):
                    band = out.GetRasterBand(k + 1)
                    for m, (f, a) in enumerate(zip(levels, pyramid)):
                        band.GetOverview(m).WriteArray(a[..., k], bx // f, by // f)
                tally = np.bincount(cls.ravel(), minlength=max(SEEN, HIDDEN) + 1)  # one pass
                counts["seen"] += int(tally[SEEN])
                counts["hidden"] += int(tally[HIDDEN])
                counts["outside"] += int(tally[0])

        workers = max(1, min(int(threads or os.cpu_count() or 1), len(jobs)))

        def done(k):  # in the calling thread: the caller's feedback, and its cancel
            if progress is not None and progress((k + 1) / len(jobs)) is False:
                raise ResectError(N_("orthorectify: cancelled"), field="progress", code="cancelled")

        if workers == 1:
            for k, job in enumerate(jobs):
                run(job)
                done(k)
        else:
            with ThreadPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(run, job) for job in jobs]
                try:
                    for k, fut in enumerate(futures):
                        fut.result()
                        done(k)
                except BaseException:
                    for fut in futures:
                        fut.cancel()
                    raise
        out.FlushCache()
        out = None
        floats = dtype in (gdal.GDT_Float32, gdal.GDT_Float64)
        predictor = "3" if floats else ("NO" if dtype in (gdal.GDT_CInt16, gdal.GDT_CInt32, gdal.GDT_CFloat32,
                                                          gdal.GDT_CFloat64) else "2")
        cog_opts = [f"COMPRESS={compress}", f"BLOCKSIZE={block}", "BIGTIFF=IF_SAFER", "RESAMPLING=AVERAGE",
                    "NUM_THREADS=ALL_CPUS", "OVERVIEWS=AUTO"]
        if compress.upper() == "DEFLATE":
            cog_opts.append("LEVEL=1")  # four times faster than the default 6, files about 15 % larger
        if compress.upper() in ("DEFLATE", "ZSTD", "LZW", "LZMA"):
            cog_opts.append(f"PREDICTOR={predictor}")
        gdal.Translate(tmp_cog, tmp, options=gdal.TranslateOptions(format="COG", creationOptions=cog_opts))
        os.chmod(tmp_cog, 0o666 & ~_umask())
        os.replace(tmp_cog, out_path)
    except BaseException as exc:
        for p in temps + [tmp_cog]:
            try:
                os.unlink(p)
            except OSError:
                pass
        if isinstance(exc, RuntimeError):
            reason = " ".join(str(exc).split())[:200]
            raise ResectError(N_("{path}: GDAL cannot write the orthophoto ({reason})").format(
                path=out_path, reason=reason), path=out_path) from None
        raise
    finally:
        for p in temps:
            try:
                os.unlink(p)
            except OSError:
                pass
    return Orthophoto(path=out_path, size=(grid.nx, grid.ny), geotransform=gt, resolution=(grid.rx, grid.ry),
                      resolution_m=grid.res_m, counts=counts, crs=wkt, notes=terrain.notes)


def _resample_block(gdal, src, step, col, row, cls, nb, dtype, nodata, w, h, engine="auto",
                    reading=contextlib.nullcontext, extra=0):
    """The image resampled bilinearly at the block's seen pixels (module docstring, step 3):
    (h, w, bands + ``extra``), no data where not seen (the ``extra`` last bands: no data, the
    caller's).

    Only the image window the seen pixels need is read: a bilinear cell's values lie between
    its corners', so the corners of the lattice cells holding seen pixels bound every source
    point interpolated (the window is at most a cell's span wider than the points).
    """
    from osgeo import gdal_array

    from . import ortho_engine

    seen = cls == SEEN
    np_type = _numpy_type(gdal, dtype)
    full = np.full((h, w, nb + extra), nodata, dtype=np_type)
    out = full[..., :nb] if extra else full
    if not seen.any():
        return full
    rows_any, cols_any = np.flatnonzero(seen.any(axis=1)), np.flatnonzero(seen.any(axis=0))
    r0, c0 = int(rows_any[0] // step) * step, int(cols_any[0] // step) * step  # on a lattice node
    r1, c1 = int(rows_any[-1]) + 1, int(cols_any[-1]) + 1
    sh, sw = r1 - r0, c1 - c0
    n0, m0 = r0 // step, c0 // step
    nh, nw = max(2, -(-(sh - 1) // step) + 1), max(2, -(-(sw - 1) // step) + 1)
    block_col, block_row = col, row
    col, row = col[n0:n0 + nh, m0:m0 + nw], row[n0:n0 + nh, m0:m0 + nw]
    sub = seen[r0:r1, c0:c1]
    W, H = src.RasterXSize, src.RasterYSize
    pc, pr = _window_nodes(col, row, sub, step)
    x0 = max(0, int(math.floor(pc.min() - 0.5)) - 1)
    y0 = max(0, int(math.floor(pr.min() - 0.5)) - 1)
    x1 = min(W, int(math.ceil(pc.max() + 0.5)) + 1)
    y1 = min(H, int(math.ceil(pr.max() + 0.5)) + 1)
    size = np.dtype(np_type).itemsize
    buf_type = gdal_array.NumericTypeCodeToGDALTypeCode(np_type)  # complex integers: as complex64
    with reading():  # pixel-interleaved: the bands of a pixel in one cache line
        buf = src.ReadRaster(x0, y0, x1 - x0, y1 - y0, buf_type=buf_type, buf_pixel_space=nb * size,
                             buf_line_space=nb * size * (x1 - x0), buf_band_space=size)
    img = np.frombuffer(buf, dtype=np_type).reshape(y1 - y0, x1 - x0, nb)
    integer = np.issubdtype(np_type, np.integer) or dtype in (gdal.GDT_CInt16, gdal.GDT_CInt32)
    if integer:
        info = np.iinfo(np.int16 if dtype == gdal.GDT_CInt16 else np.int32 if dtype == gdal.GDT_CInt32
                        else np_type)
        lo, hi = float(info.min), float(info.max)
    else:
        lo = hi = 0.0
    # a seen pixel whose value equals the no-data value would vanish: it is moved by one step
    bump = (1 if nodata == np.iinfo(out.dtype).min else -1) if np.issubdtype(out.dtype, np.integer) else 0
    k = None if np.iscomplexobj(img) else ortho_engine.resampler(engine, sw * sh)
    if k is not None:  # the whole block (the kernel skips what is not seen), no-data moved
        k(img, float(x0), float(y0), np.ascontiguousarray(block_col), np.ascontiguousarray(block_row), step,
          seen, bool(integer), lo, hi, float(nodata) if bump else 0.0, float(bump), out)
        return full
    fx = (np.arange(sw) % step) / step
    fy = (np.arange(sh) % step) / step
    j0, i0 = np.arange(sw) // step, np.arange(sh) // step
    on = np.flatnonzero(sub.ravel())
    c = _interp(col, i0, j0, fy, fx, step).ravel()[on]
    r = _interp(row, i0, j0, fy, fx, step).ravel()[on]
    part = out[r0:r1, c0:c1].reshape(-1, nb)
    part[on] = ortho_engine.resample_numpy(img, x0, y0, c, r, integer, lo, hi)
    out[r0:r1, c0:c1] = part.reshape(sh, sw, nb)
    if bump:
        clash = (out == nodata) & seen[..., None]
        out[clash] = out[clash] + bump
    out[~seen] = nodata
    return full


def _window_nodes(col, row, sub, step):
    """The lattice nodes (their columns and rows in the image) at the corners of the cells that
    hold seen pixels (``sub``, the seen pixels' bounding box, whose first pixel is on a node)."""
    if sub.all():  # most blocks: every cell of the box (its lattice is sliced to the box)
        return col, row
    ch, cw = col.shape
    sh, sw = sub.shape
    ia = np.minimum(np.arange(sh) // step, ch - 2)  # the cell of each pixel (as _interp takes it)
    ja = np.minimum(np.arange(sw) // step, cw - 2)
    si = np.flatnonzero(np.r_[True, ia[1:] > ia[:-1]])
    sj = np.flatnonzero(np.r_[True, ja[1:] > ja[:-1]])
    cells = np.zeros((ch - 1, cw - 1), dtype=bool)
    cells[np.ix_(ia[si], ja[sj])] = np.logical_or.reduceat(np.logical_or.reduceat(sub, si, axis=0), sj,
                                                           axis=1)
    corner = np.zeros((ch, cw), dtype=bool)
    corner[:-1, :-1] |= cells
    corner[1:, :-1] |= cells
    corner[:-1, 1:] |= cells
    corner[1:, 1:] |= cells
    return col[corner], row[corner]


def _overview_levels(nx, ny, block):
    """The overview factors GDAL's COG driver makes (2, 4, … until the level fits in a block)."""
    levels, f = [], 2
    while nx > block or ny > block:
        levels.append(f)
        f, nx, ny = 2 * f, nx // 2, ny // 2
    return levels


def _halvings(data, nodata, n, engine="auto"):
    """``n`` successive 2 × 2 averages of a block's bands (rows, cols, bands) — what GDAL's
    AVERAGE overviews compute from each level for the next: the mean of a cell's pixels that
    are not no-data (no-data where none is), integers rounded half up; an odd last row or
    column averages what it has."""
    from . import ortho_engine

    out = []
    floats = bool(np.issubdtype(data.dtype, np.floating))
    # the kernel sums integers in int64: 64-bit pixels (and complex ones) take the numpy path
    wide = data.dtype.kind in "iu" and data.dtype.itemsize > 4
    k = None if np.iscomplexobj(data) or wide else ortho_engine.halver(engine, data[..., 0].size)
    for _ in range(n):
        h, w, nb = data.shape
        if k is not None:
            half = np.empty(((h + 1) // 2, (w + 1) // 2, nb), dtype=data.dtype)
            k(data, float(nodata), floats, half)
        else:
            half = ortho_engine.halve_numpy(data, nodata, floats)
        out.append(half)
        data = half
    return out


@contextlib.contextmanager
def _reading(gdal_messages, image):
    """Reading the image's pixels: a failure or anything GDAL, libjpeg or libtiff says meanwhile
    (GDAL carries on past "Premature end of JPEG file" with grey rows) refuses the image, named."""
    with gdal_messages() as said:
        try:
            yield
        except RuntimeError as exc:
            said.append(" ".join(str(exc).split()))
    if said:
        raise _damaged(image, said[0])


def _damaged(image, problem):
    return ResectError(N_("{image}: the image does not decode completely ({problem}): truncated or "
                          "damaged").format(image=image, problem=problem[:200]),
                       path=image, code="damaged_image")


def _strips_without_random_access(gdal, ds) -> bool:
    """True for an image read in whole-width strips that must be decoded in order (JPEG, PNG,
    WebP, a compressed strip TIFF)."""
    bw, bh = ds.GetRasterBand(1).GetBlockSize()
    if bh >= 64:
        return False
    driver = ds.GetDriver().ShortName
    compressed = (ds.GetMetadata("IMAGE_STRUCTURE") or {}).get("COMPRESSION", "NONE").upper() != "NONE"
    return driver in ("JPEG", "PNG", "WEBP") or (driver == "GTiff" and compressed)


def _nodata_for(gdal, dtype):
    if dtype in (gdal.GDT_Float32, gdal.GDT_Float64):
        return float("nan")
    if dtype in (gdal.GDT_Int16, gdal.GDT_Int32):
        return -32768 if dtype == gdal.GDT_Int16 else -2147483648
    return 0


def _numpy_type(gdal, dtype):
    from osgeo import gdal_array

    return gdal_array.GDALTypeCodeToNumericTypeCode(dtype)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


__all__ = ["BLOCK", "HIDDEN", "SEEN", "Orthophoto", "orthorectify"]
