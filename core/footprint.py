"""The image's footprint on the ground: where its border's rays meet the DEM (or a plane).

:func:`footprint` casts the rays of points along the image border (``samples`` per side,
corners included, in the order top → right → bottom → left) and returns the polygon of their
intersections in the control's CRS, with the projection centre.

With a DEM the vertices are the first intersections (:func:`.monoplot.intersect`); a border
ray that misses the DEM (above the horizon, or past its edge) gives the point where its track
leaves the DEM's extent, on the surface there — the footprint reaches the edge of what the DEM
knows.  Without a DEM the vertices lie on the surface Z = const in the control's CRS (a level
surface of its height system, not a plane of the map: the earth curves away below it), at
the mean height of the control unless a height is given; a ray that does not come down to it
within ``max_distance`` is cut there.  :func:`to_geojson` writes the result.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .errors import ResectError
from .i18n import N_

DEFAULT_SAMPLES = 16


@dataclass(frozen=True)
class Footprint:
    """``polygon`` (m, 3) vertices in the control's CRS (open ring, image order: top edge left
    to right, right edge down, …); ``kinds`` (m,) ``ground`` (an intersection), ``dem_edge``
    (a missing ray cut at the DEM's edge) or ``cut`` (cut at ``max_distance``); ``pixels``
    (m, 2) the border points; ``camera`` (3,) the projection centre; ``surface`` a sentence
    saying what the rays met; ``crs`` the control's :class:`pyproj.CRS` or None."""

    polygon: np.ndarray
    kinds: np.ndarray
    pixels: np.ndarray
    camera: np.ndarray
    surface: str
    crs: object = None
    label: str = ""
    notes: Tuple[Tuple[str, str], ...] = ()


def border_pixels(width: int, height: int, samples: int = DEFAULT_SAMPLES) -> np.ndarray:
    """Points along the image border, corners included: (4·samples, 2) col, row."""
    s = np.arange(samples) / samples
    top = np.column_stack([s * width, np.zeros(samples)])
    right = np.column_stack([np.full(samples, float(width)), s * height])
    bottom = np.column_stack([(1 - s) * width, np.full(samples, float(height))])
    left = np.column_stack([np.zeros(samples), (1 - s) * height])
    return np.vstack([top, right, bottom, left])


def footprint(pose, dem=None, *, height: Optional[float] = None, samples: int = DEFAULT_SAMPLES,
              max_distance: Optional[float] = None, engine: str = "auto") -> Footprint:
    """The image's footprint on a DEM, or on the level surface of the control's mean height.

    Parameters
    ----------
    pose : Pose, Resection, dict or path
    dem : Terrain, DEM or path, optional
    height : float, optional
        Without a DEM: the height Z (control's CRS) of the surface; default the control's mean
        height, from the report's ENU origin (the control's geocentric centroid).
    samples : int
        Border points per side (corners included).
    max_distance : float, optional
        Without a DEM: where to cut rays that do not come down to the surface (m along the
        ray); default 50 times the camera's height above it.

    Raises
    ------
    ResectError
        No DEM and no height to use; a camera without pixel geometry.
    """
    from .monoplot import intersect_rays, terrain_for
    from .pose import Pose
    from .projection import ray

    pose = Pose.of(pose)
    cam = pose.camera
    if not cam.has_pixel_geometry:
        raise ResectError(N_("footprint: the camera needs pixel_size, width and height"), field="pixel_size")
    if samples < 1:
        raise ResectError(N_("footprint: samples must be at least 1"), field="samples")
    px = border_pixels(cam.width, cam.height, samples)
    rays = ray(pose, px)
    C = pose.position
    if dem is not None:
        terrain = terrain_for(pose, dem, engine)
        hits = intersect_rays(terrain, rays.origin, rays.directions, with_sigma=False)
        xyz = hits.xyz.copy()
        kinds = np.where(hits.ok, "ground", "dem_edge").astype("<U8")
        miss = np.flatnonzero(~hits.ok)
        if miss.size:
            edge = _dem_edge(terrain, C, rays.directions[miss])
            xyz[miss] = edge
        keep = np.all(np.isfinite(xyz), axis=1)
        surface = f"the DEM {terrain.dem.source}"
        notes = terrain.notes
    else:
        h = _plane_height(pose, height)
        xyz, kinds = _on_level_surface(pose, rays.directions, h, max_distance)
        keep = np.all(np.isfinite(xyz), axis=1)
        surface = f"the level surface Z = {h:.3f}"
        notes = ()
    if keep.sum() < 3:
        raise ResectError(N_("footprint: fewer than three border rays meet the ground"), field="dem")
    return Footprint(polygon=xyz[keep], kinds=kinds[keep], pixels=px[keep], camera=pose.position_crs,
                     surface=surface, crs=pose.crs, label=pose.label, notes=tuple(notes))


def _dem_edge(terrain, C, d) -> np.ndarray:
    """Where the horizontal track of each ray leaves the DEM's extent, on the surface there."""
    nx, ny = terrain.dem.nodes
    gC = terrain.from_work(C[None])[0]
    far = terrain.from_work(C + d * max(1.0, terrain.cell_size) * (nx + ny))  # well beyond the DEM
    g = far - gC
    out = np.full((len(d), 3), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_lo = np.zeros(len(d))
        t_hi = np.ones(len(d))
        for ax, hi in ((0, nx - 1.0), (1, ny - 1.0)):
            a, b = (0.0 - gC[ax]) / g[:, ax], (hi - gC[ax]) / g[:, ax]
            t_lo = np.maximum(t_lo, np.where(g[:, ax] == 0, 0.0, np.minimum(a, b)))
            t_hi = np.minimum(t_hi, np.where(g[:, ax] == 0, 1.0, np.maximum(a, b)))
    ok = t_hi > t_lo
    u = gC[0] + t_hi * g[:, 0]
    v = gC[1] + t_hi * g[:, 1]
    u, v = np.clip(u, 0, nx - 1), np.clip(v, 0, ny - 1)
    z = terrain.dem.sample(u, v)
    ok &= np.isfinite(z)
    if ok.any():
        out[ok] = terrain.to_control(u[ok], v[ok], z[ok])
    return out


def _plane_height(pose, height) -> float:
    if height is not None:
        h = float(height)
        if not np.isfinite(h):
            raise ResectError(N_("footprint: the height must be a finite number"), field="height")
        return h
    if pose.reference is not None:
        return float(pose.reference[2])
    raise ResectError(N_("footprint: without a DEM the footprint needs the ground's height (give --height "
                         "Z, or the control with --gcps; this report does not hold the control's heights)"),
                      field="height")


def _on_level_surface(pose, d, h, max_distance):
    """Rays (W) to the surface Z = h of the control's CRS: secant steps on Z(t) − h, exact
    through the pose's frame; cut at ``max_distance``."""
    C = pose.position
    zc = float(pose.position_crs[2])
    above = zc - h
    if not above > 0:
        raise ResectError(N_("footprint: the camera (Z = {zc:.3f}) is not above the surface Z = "
                             "{h:.3f}").format(zc=zc, h=h),
                          field="height")
    dmax = float(max_distance) if max_distance is not None else 50.0 * above
    if pose.ground_frame is None or pose.frame == "grid":
        # W is the control's own coordinates: Z = h is a plane of W
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (h - C[2]) / d[:, 2]
    else:
        # the level surface curves below W's tangent plane: secant steps on Z(C + t·d) − h
        up = pose.enu_rotation(C[None])[0][2]  # the local vertical at the camera, in W
        with np.errstate(divide="ignore", invalid="ignore"):
            t0 = -above / (d @ up)
        t0 = np.where((t0 > 0) & (t0 < dmax), t0, dmax)
        t1 = t0 * 1.001 + 1.0

        def z_at(t):
            return pose.from_work(C + t[:, None] * d)[:, 2] - h

        f0, f1 = z_at(t0), z_at(t1)
        for _ in range(30):
            with np.errstate(divide="ignore", invalid="ignore"):
                tn = t1 - f1 * (t1 - t0) / (f1 - f0)
            tn = np.where(np.isfinite(tn), tn, t1)
            t0, f0, t1 = t1, f1, tn
            f1 = z_at(t1)
            if not np.any(np.abs(f1) > 1e-6):
                break
        t = np.where(np.abs(f1) < 1e-3, t1, np.nan)
    cut = ~(t > 0) | ~(t <= dmax)
    t = np.where(cut, dmax, t)
    xyz = pose.from_work(C + t[:, None] * d)
    xyz[cut, 2] = h  # a cut ray: the point on the surface below its end
    return xyz, np.where(cut, "cut", "ground").astype("<U8")


def to_geojson(fp: Footprint) -> dict:
    """A GeoJSON FeatureCollection: the footprint polygon and the camera point, in the
    control's CRS (named in the collection's ``crs`` member, as QGIS and GDAL read it)."""
    ring = np.vstack([fp.polygon, fp.polygon[:1]])
    x, y = ring[:, 0], ring[:, 1]
    if np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]) < 0:  # exterior rings counter-clockwise
        ring = ring[::-1]
    features = [
        {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [_coords(ring)]},
         "properties": {"kind": "footprint", "image": fp.label or None, "surface": fp.surface,
                        "vertices": int(len(fp.polygon)),
                        "cut_at_dem_edge": int(np.sum(fp.kinds == "dem_edge")),
                        "cut_at_distance": int(np.sum(fp.kinds == "cut"))}},
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": _coords(fp.camera[None])[0]},
         "properties": {"kind": "camera", "image": fp.label or None}},
    ]
    out = {"type": "FeatureCollection", "features": features}
    if fp.crs is not None:
        from .crs import epsg_code

        code = epsg_code(fp.crs)
        name = f"urn:ogc:def:crs:EPSG::{code}" if code is not None else fp.crs.to_wkt()
        out["crs"] = {"type": "name", "properties": {"name": name}}
    return out


def _coords(a):
    return [[float(v) for v in row] for row in a]


def geojson_text(fp: Footprint) -> str:
    return json.dumps(to_geojson(fp), indent=1) + "\n"


__all__ = ["DEFAULT_SAMPLES", "Footprint", "border_pixels", "footprint", "geojson_text", "to_geojson"]
