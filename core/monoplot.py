"""Monoplotting: image points → ground points on a DEM, with their precision.

:func:`intersect` casts the ray of each image point (:func:`.projection.ray`) onto the DEM
(:class:`.terrain.Terrain`, :mod:`.raycast`) and returns the first intersection in the
control's CRS, its status, and its covariance from the pose's and the DEM's.

Precision (first order).  At the intersection X = C + t·d with the surface g(X) = 0
(g = z − Z(u, v) in the DEM's grid space, n = ∇g in the working frame W), a change δC, δθ of
the pose moves the ray by δp = δC + δθ × (X − C) at fixed t, and the intersection slides along
the ray to stay on the surface; a change δZ of the DEM's heights moves the surface.  So

    δX = (I − d·nᵀ/(n·d))·[I | −[X − C]×]·(δC, δθ) + d·δZ/(n·d),

and Σ_X = J_pose·Σ_pose·J_poseᵀ + σ_Z²·(d/(n·d))(d/(n·d))ᵀ, with Σ_pose the pose's 6×6
covariance over [C, θ] (:class:`~.results.Resection`) and σ_Z the DEM's stated accuracy.  A
grazing ray (n·d → 0) gets the large σ it deserves.  σ are given along East, North, Up (at
the hits' centroid; for a ``grid`` or cartesian pose: along the control's own axes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np

from . import raycast
from .errors import ResectError
from .i18n import N_

STATUSES = ("ok", "above_horizon", "off_dem", "no_data", "below_dem", "invalid")
_NAMES = np.array(STATUSES, dtype="<U13")
# the status of a ray with a finite direction by the cast's code (rows) and whether it rises
# where it ends (columns): intersect_rays' rules, for both engines
_CODE_STATUS = np.full((5, 2), STATUSES.index("off_dem"), dtype=np.int8)
_CODE_STATUS[raycast.HIT] = STATUSES.index("ok")
_CODE_STATUS[raycast.MISS, 1] = STATUSES.index("above_horizon")
_CODE_STATUS[raycast.NO_DATA] = STATUSES.index("no_data")
_CODE_STATUS[raycast.BELOW] = STATUSES.index("below_dem")


@dataclass(frozen=True)
class GroundPoints:
    """What :func:`intersect` returns, one row per image point.

    ``xyz`` (n, 3) in the control's CRS (NaN without a hit); ``status`` (n,) one of
    :data:`STATUSES`: ``ok``; ``above_horizon`` (the ray climbs away from the DEM);
    ``off_dem`` (it leaves the DEM's extent, or enters it from a side, below the terrain it
    would meet); ``no_data`` (it goes into a no-data area below its rim); ``below_dem`` (it
    starts under the surface: the camera is below the DEM); ``invalid`` (a non-finite image
    point).  ``sigma`` (n, 3) 1σ along East, North, Up (metres); ``covariance`` (n, 3, 3) the
    same; ``distance`` (n,) from the projection centre along the ray; ``work`` (n, 3) the
    points in the pose's working frame; ``notes`` what was assumed about the DEM.
    """

    xyz: np.ndarray
    status: np.ndarray
    sigma: np.ndarray
    covariance: np.ndarray
    distance: np.ndarray
    work: np.ndarray
    notes: Tuple[Tuple[str, str], ...] = ()

    @property
    def ok(self) -> np.ndarray:
        return self.status == "ok"


def terrain_for(pose, dem, engine: str = "auto"):
    """A :class:`~.terrain.Terrain` for (pose, dem); ``dem`` may be a Terrain already, a
    :class:`~.dem.DEM`, or the path of a raster (read with :func:`~.dem.read_dem`)."""
    from .dem import DEM, read_dem
    from .pose import Pose
    from .terrain import Terrain

    if isinstance(dem, Terrain):
        return dem.for_pose(Pose.of(pose))
    if not isinstance(dem, DEM):
        dem = read_dem(dem)
    return Terrain(Pose.of(pose), dem, engine=engine)


def intersect(pose, pixels=None, dem=None, *, photo=None, engine: str = "auto",
              with_sigma: bool = True) -> GroundPoints:
    """The first intersection of each image point's ray with a DEM.

    Parameters
    ----------
    pose : Pose, Resection, dict or path
        The solved pose (a report JSON too).
    pixels : array_like, shape (n, 2), optional
        col, row in the raw image.
    dem : Terrain, DEM or path
        The DEM (reuse a :class:`~.terrain.Terrain` for repeated calls with one pose).
    photo : array_like, shape (n, 2), optional
        Measured photo coordinates in mm instead of pixels.
    engine : {"auto", "numpy", "numba"}
        The ray-casting engine (:mod:`.raycast`).
    with_sigma : bool
        Propagate the covariances (module docstring); False leaves them NaN.

    Returns
    -------
    GroundPoints
    """
    if dem is None:
        raise ResectError(N_("intersect: a DEM is needed"), field="dem")
    terrain = terrain_for(pose, dem, engine)
    origin, d = _rays(terrain, pixels, photo)
    return intersect_rays(terrain, origin, d, with_sigma=with_sigma)


def _rays(terrain, pixels, photo):
    """(origin, directions) of :func:`.projection.ray`; for the compiled engine's many rays
    computed chunk by chunk on its worker threads, not in the caller's thread before the cast:
    the image vectors by numpy (which lets go of the GIL), turned and normalised compiled
    (:func:`.ray_engine.directions`: the same to a few units of the last bit, without the BLAS)."""
    from . import ray_engine
    from .projection import _image_vectors, ray

    given = pixels if photo is None else photo
    both = pixels is not None and photo is not None  # ray's own error
    P = None if given is None or both else np.asarray(given, dtype=float)
    if (P is None or P.ndim != 2 or P.shape[1] != 2 or len(P) <= ray_engine._CHUNK
            or ray_engine.kernels(terrain.engine, len(P)) is None):
        rays = ray(terrain.pose, pixels, photo=photo)
        return rays.origin, rays.directions
    pose, px = terrain.pose, pixels is not None
    origin = ray(pose, P[:0] if px else None, photo=None if px else P[:0]).origin  # its checks first
    d = np.empty((len(P), 3))

    def run(i, j):
        ray_engine.directions(_image_vectors(pose.camera, P[i:j], px), pose.rotation, d[i:j])

    ray_engine.in_chunks(run, len(P))
    return origin, d


def intersect_rays(terrain, origin, directions, *, with_sigma: bool = True) -> GroundPoints:
    """:func:`intersect` for rays already in the working frame (the footprint's, the ortho's)."""
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    n = len(d)
    from . import ray_engine

    kernels = ray_engine.kernels(terrain.engine, n)
    if kernels is not None:  # the surface's height, gradient and Ψ at the hits in the cast's own pass
        t, node, code, rising, zs, ws, grad = terrain.cast(origin, d, surface=True, gradient=True)
        return _compiled_points(terrain, kernels, origin, d, t, node, code, rising, zs, ws, grad, with_sigma)
    t, node, code, rising = terrain.cast(origin, d)
    # the status as an index into STATUSES (_CODE_STATUS's rules), the strings made once at the end
    si = _CODE_STATUS[code, rising.astype(np.intp)]
    si[~np.all(np.isfinite(d), axis=1)] = STATUSES.index("invalid")
    status = _NAMES[si]
    h = np.flatnonzero(si == 0)
    every = h.size == n
    sel = slice(None) if every else h  # every ray a hit (the usual case): views, not copies
    xyz = np.full((n, 3), np.nan)
    work = np.full((n, 3), np.nan)
    cov = np.empty((n, 3, 3)) if every and with_sigma else np.full((n, 3, 3), np.nan)
    if h.size:
        g = node[sel]
        u, v = g[:, 0], g[:, 1]
        if kernels is not None:  # NaN where no hit, like ``work``
            z, work = zs[sel], ws
            zu = zv = None
        else:
            z, zu, zv = terrain.dem.sample_with_gradient(u, v)
            z = np.where(np.isfinite(z), z, g[:, 2])
            work[sel] = terrain.to_work(u, v, z)
        xyz[sel] = terrain.to_control(u, v, z)
        if with_sigma:
            C = np.asarray(origin, dtype=float)
            if every:
                _covariance_enu(terrain, kernels, C, d, u, v, z, work, zu, zv, out=cov)
            else:
                cov[h] = _covariance_enu(terrain, kernels, C, d[h], u, v, z, work[h], zu, zv)
    sigma = np.sqrt(np.abs(np.diagonal(cov, axis1=1, axis2=2)))
    return GroundPoints(xyz=xyz, status=status, sigma=sigma, covariance=cov, distance=t, work=work,
                        notes=terrain.notes)


def _compiled_points(terrain, kernels, origin, d, t, node, code, rising, zs, ws, grad, with_sigma):
    """:func:`intersect_rays`' answer from the compiled cast's arrays: every ray at once (the
    cast and σ kernels leave NaN where there is no hit), no copies of the hits' rows; the
    per-ray passes (status, the hits in the control's CRS, σ) chunk by chunk in the workers,
    as the numpy path computes them."""
    from . import ray_engine

    si, status = ray_engine.statuses(code, rising, d, _CODE_STATUS, STATUSES.index("invalid"), _NAMES)
    hit = si == 0  # the cast's hits (its directions are finite)
    every = bool(hit.all())
    if terrain._transform is None:  # NaN in, NaN out where there is no hit; no PROJ: by chunks
        xyz = np.empty((len(d), 3))

        def control(i, j):
            xyz[i:j] = terrain.to_control(node[i:j, 0], node[i:j, 1], zs[i:j])

        ray_engine.in_chunks(control, len(d))
    elif every:
        xyz = terrain.to_control(node[:, 0], node[:, 1], zs)
    else:  # PROJ only on the hits
        xyz = np.full((len(d), 3), np.nan)
        xyz[hit] = terrain.to_control(node[hit, 0], node[hit, 1], zs[hit])
    sigma = None
    if not with_sigma or not hit.any():  # NaN, filled by chunks in the workers
        cov, sigma = np.empty((len(d), 3, 3)), np.empty((len(d), 3))

        def nan(i, j):
            cov[i:j] = np.nan
            sigma[i:j] = np.nan

        ray_engine.in_chunks(nan, len(d))
    else:
        pose = terrain.pose
        S = np.asarray(pose.covariance, dtype=float)
        E = None
        if pose.frame == "local":  # along E, N, U at the hits' centroid (_covariance_enu)
            E = pose.enu_rotation(ray_engine.centroid(ws, hit)[None])[0]
        sigma = np.empty((len(d), 3))
        cov = ray_engine.sigma(terrain, kernels[1], np.asarray(origin, dtype=float), d, node, zs, grad, ws, S,
                               terrain.dem.sigma, hit, E=E, sd=sigma)
    return GroundPoints(xyz=xyz, status=status, sigma=sigma, covariance=cov, distance=t, work=ws,
                        notes=terrain.notes)


def _covariance_enu(terrain, kernels, C, d, u, v, z, X, zu, zv, out=None) -> np.ndarray:
    """Σ_X (m, 3, 3): in W (compiled or numpy), then along East, North, Up — for a local pose at
    the hits' centroid: over a DEM's extent the axes turn by a few hundredths of a degree, far
    below what changes a σ.  The compiled kernel turns each Σ itself (into ``out``)."""
    from . import ray_engine

    pose = terrain.pose
    S = np.asarray(pose.covariance, dtype=float)
    E = pose.enu_rotation(X.mean(axis=0)[None])[0] if pose.frame == "local" else None
    if kernels is not None:
        return ray_engine.sigma(terrain, kernels[1], C, d, np.column_stack([u, v, z]), X, S,
                                terrain.dem.sigma, E=E, out=out)
    cov = _covariance(terrain, C, d, u, v, z, X, zu, zv)
    if E is not None:
        cov = np.tensordot(np.tensordot(cov, E, axes=([2], [1])), E, axes=([1], [1])).transpose(0, 2, 1)
    if out is not None:
        out[...] = cov
        return out
    return cov


def _covariance(terrain, C, d, u, v, z, X, zu, zv) -> np.ndarray:
    """Σ_X (m, 3, 3) in W, numpy (module docstring).

    Per-point 3 × 3 algebra on arrays laid out (3, 3, m) — each entry one contiguous row of
    m values — so every step is a handful of whole-array operations.  With A = −[X − C]×
    (A·θ = θ × (X − C)), the moved ray's covariance is Cp = S_CC + A·S_θC + (A·S_θC)ᵀ +
    A·S_θθ·Aᵀ; sliding onto the surface, (I − d·mᵀ)·Cp·(I − d·mᵀ)ᵀ with m = n/(n·d).
    """
    pose = terrain.pose
    S = np.asarray(pose.covariance, dtype=float)
    n = _normals(terrain, u, v, z, zu, zv)  # (3, m)
    dT = d.T
    with np.errstate(divide="ignore", invalid="ignore"):
        nd = (n * dT).sum(0)
        mvec = n / nd
        jz = dT / nd
    a = (X - C).T
    A = np.zeros((3, 3) + a.shape[1:])
    A[0, 1], A[0, 2] = a[2], -a[1]
    A[1, 0], A[1, 2] = -a[2], a[0]
    A[2, 0], A[2, 1] = a[1], -a[0]
    Q = _mm(A, S[3:, :3])  # A·S_θC
    T = _mm(A, S[3:, 3:])
    Cp = S[:3, :3, None] + Q + Q.transpose(1, 0, 2) + _mm(T, A.transpose(1, 0, 2))
    r = (Cp * mvec[None]).sum(1)  # Cp·m
    sm = (mvec * r).sum(0)  # mᵀ·Cp·m
    cov = Cp - dT[:, None] * r[None] - r[:, None] * dT[None] + dT[:, None] * dT[None] * sm
    sz = float(terrain.dem.sigma)
    if sz > 0:
        cov = cov + sz * sz * jz[:, None] * jz[None]
    return np.moveaxis(cov, -1, 0)


def _normals(terrain, u, v, z, zu, zv):
    """∇g of the surface g = z − Z(u, v) in W, (3, m): J⁻ᵀ·(−Z_u, −Z_v, 1), J = ∂W/∂(u, v, z),
    whose inverse transpose has the columns (j2 × j3, j3 × j1, j1 × j2)/det J."""
    J = terrain.jacobian(u, v, z)
    if terrain.affine:
        j1, j2, j3 = J.reshape(-1, 3, 3)[0].T
        c23, c31, c12 = np.cross(j2, j3), np.cross(j3, j1), np.cross(j1, j2)
        det = float(j1 @ c23)
        return (-np.outer(c23, zu) - np.outer(c31, zv) + c12[:, None]) / det
    j1, j2, j3 = J[..., 0], J[..., 1], J[..., 2]
    c23, c31, c12 = np.cross(j2, j3), np.cross(j3, j1), np.cross(j1, j2)
    det = (j1 * c23).sum(1)
    return ((-zu[:, None] * c23 - zv[:, None] * c31 + c12) / det[:, None]).T


def _mm(A, B):
    """Per-point 3 × 3 products of (3, 3, m) arrays (either may be a plain (3, 3) matrix)."""
    A3 = A if A.ndim == 3 else A[:, :, None]
    B3 = B if B.ndim == 3 else B[:, :, None]
    out = np.empty((3, 3, max(A3.shape[2], B3.shape[2])))
    for i in range(3):
        for j in range(3):
            out[i, j] = A3[i, 0] * B3[0, j] + A3[i, 1] * B3[1, j] + A3[i, 2] * B3[2, j]
    return out


__all__ = ["STATUSES", "GroundPoints", "intersect", "intersect_rays", "terrain_for"]
