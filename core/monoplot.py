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
grazing ray (n·d → 0) gets the large σ it deserves.  σ are given along East, North, Up at the
point (for a ``grid`` or cartesian pose: along the control's own axes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np

from . import raycast
from .errors import ResectError

STATUSES = ("ok", "above_horizon", "off_dem", "no_data", "below_dem", "invalid")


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
    from .projection import ray

    if dem is None:
        raise ResectError("intersect: a DEM is needed", field="dem")
    terrain = terrain_for(pose, dem, engine)
    rays = ray(terrain.pose, pixels, photo=photo)
    return intersect_rays(terrain, rays.origin, rays.directions, with_sigma=with_sigma)


def intersect_rays(terrain, origin, directions, *, with_sigma: bool = True) -> GroundPoints:
    """:func:`intersect` for rays already in the working frame (the footprint's, the ortho's)."""
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    n = len(d)
    t, node, code, rising = terrain.cast(origin, d)
    status = np.full(n, "off_dem", dtype="<U13")
    status[code == raycast.HIT] = "ok"
    status[(code == raycast.MISS) & rising] = "above_horizon"
    status[code == raycast.NO_DATA] = "no_data"
    status[code == raycast.BELOW] = "below_dem"
    status[~np.all(np.isfinite(d), axis=1)] = "invalid"
    hit = status == "ok"
    xyz = np.full((n, 3), np.nan)
    work = np.full((n, 3), np.nan)
    cov = np.full((n, 3, 3), np.nan)
    h = np.flatnonzero(hit)
    if h.size:
        u, v, z = node[h, 0], node[h, 1], node[h, 2]
        xyz[h] = terrain.to_control(u, v, z)
        work[h] = terrain.to_work(u, v, z)
        if with_sigma:
            cov[h] = _covariance(terrain, np.asarray(origin, dtype=float), d[h], u, v, z, work[h])
    sigma = np.sqrt(np.abs(np.diagonal(cov, axis1=1, axis2=2)))
    return GroundPoints(xyz=xyz, status=status, sigma=sigma, covariance=cov, distance=t, work=work,
                        notes=terrain.notes)


def _covariance(terrain, C, d, u, v, z, X) -> np.ndarray:
    """Σ_X (m, 3, 3) along East, North, Up at each point (module docstring)."""
    pose = terrain.pose
    _, zu, zv = terrain.dem.sample_with_gradient(u, v)
    J = terrain.jacobian(u, v, z)  # ∂W/∂(u, v, z), columns j1 j2 j3
    j1, j2, j3 = J[..., 0], J[..., 1], J[..., 2]
    # n = J⁻ᵀ·(−Z_u, −Z_v, 1): the columns of J⁻ᵀ are (j2 × j3, j3 × j1, j1 × j2)/det J
    det = np.einsum("ij,ij->i", j1, np.cross(j2, j3))
    nrm = (-zu[:, None] * np.cross(j2, j3) - zv[:, None] * np.cross(j3, j1) + np.cross(j1, j2)) / det[:, None]
    nd = np.einsum("ij,ij->i", nrm, d)
    with np.errstate(divide="ignore", invalid="ignore"):
        slide = np.eye(3) - d[:, :, None] * nrm[:, None, :] / nd[:, None, None]  # I − d nᵀ/(n·d)
        jz = d / nd[:, None]
    a = X - C
    # δp = [I | −[a]×]·(δC, δθ); J = slide·[I | −[a]×] = [slide | slide·(−[a]×)]
    neg_ax = np.zeros((len(d), 3, 3))
    neg_ax[:, 0, 1], neg_ax[:, 0, 2] = a[:, 2], -a[:, 1]
    neg_ax[:, 1, 0], neg_ax[:, 1, 2] = -a[:, 2], a[:, 0]
    neg_ax[:, 2, 0], neg_ax[:, 2, 1] = a[:, 1], -a[:, 0]
    if pose.frame == "local":  # straight to East, North, Up at the point
        E = pose.enu_rotation(X)
        slide = _bmm(E, slide)
        jz = _bmm(E, jz[:, :, None])[:, :, 0]
    Jx = np.concatenate([slide, _bmm(slide, neg_ax)], axis=2)  # (m, 3, 6)
    S = np.asarray(pose.covariance, dtype=float)
    JS = (Jx.reshape(-1, 6) @ S).reshape(Jx.shape)
    cov = _bmm(JS, np.swapaxes(Jx, 1, 2))
    sz = float(terrain.dem.sigma)
    if sz > 0:
        cov = cov + sz * sz * jz[:, :, None] * jz[:, None, :]
    return cov


def _bmm(A, B):
    """Batched small matrix products (m, p, q)·(m, q, r) as q broadcast multiply-adds (numpy's
    batched matmul and einsum are slow for 3 × 3 blocks)."""
    out = A[:, :, 0, None] * B[:, None, 0, :]
    for k in range(1, A.shape[2]):
        out += A[:, :, k, None] * B[:, None, k, :]
    return out


__all__ = ["STATUSES", "GroundPoints", "intersect", "intersect_rays", "terrain_for"]
