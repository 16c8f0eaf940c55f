"""Ground → image and image → ray through a solved pose: the collinearity equations both ways.

:func:`project` takes ground points (the control's CRS) to pixels of the *raw* image, lens
distortion included; :func:`ray` takes pixels (or photo coordinates) to rays in the pose's
working frame (:mod:`.pose`).  Both are vectorised over any number of points.

The collinearity equations (the paper's eq. 1): with q = Rᵀ·(P − C) the camera coordinates of
a ground point P, the corrected photo coordinates are x_c = x0 − f·q_x/q_z, y_c = y0 − f·q_y/q_z;
the camera looks along its −z axis, so a point is in front of it when q_z < 0.

Resect's Brown model is a *correction* of measured coordinates (x_c = x + Δ(x), the
PhotoModeler/Australis/DBAT form, :meth:`~.camera.Camera.correct`).  Projecting therefore needs
its inverse: :func:`distort` solves x + Δ(x) = x_c by Newton's method with the model's exact
2×2 Jacobian, all points at once, from the start x = x_c.  A point is accepted when the
correction of the answer reproduces x_c to 1e-9 mm and the Jacobian's determinant is positive
there (far outside the frame the polynomial folds back on itself, and a second preimage would
be a wrong pixel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .camera import Camera
from .errors import ResectError
from .i18n import N_

STATUSES = ("ok", "behind_camera", "outside_image")
_NEWTON_STEPS = 30
_NEWTON_TOL = 1e-9  # mm: the reproduced corrected coordinates


@dataclass(frozen=True)
class Projection:
    """What :func:`project` returns, one row per ground point.

    ``pixels`` (n, 2) col, row in the raw image (GDAL's convention: origin at the top-left
    corner of the top-left pixel); NaN behind the camera or where the pixel geometry is
    unknown.  ``photo`` (n, 2) the measured photo coordinates in mm (distortion applied).
    ``status`` (n,) one of ``ok``, ``behind_camera``, ``outside_image``.  ``depth`` (n,) the
    distance along the optical axis (−q_z, same unit as W); ``ideal`` (n, 2) the pixels the
    distortion-free coordinates fall on (smooth everywhere in front of the camera).
    """

    pixels: np.ndarray
    photo: np.ndarray
    status: np.ndarray
    depth: np.ndarray
    ideal: np.ndarray = None  # (n, 2) pixels of the distortion-free coordinates

    @property
    def ok(self) -> np.ndarray:
        return self.status == "ok"


@dataclass(frozen=True)
class Rays:
    """Rays from the projection centre: ``origin`` (3,) and unit ``directions`` (n, 3) in the
    pose's working frame W (:mod:`.pose`); ``image_vectors`` (n, 3) the camera-frame vectors
    (x_c − x0, y_c − y0, −f) they come from."""

    origin: np.ndarray
    directions: np.ndarray
    image_vectors: np.ndarray

    def points(self, t) -> np.ndarray:
        """Points at distances ``t`` (n,) along the rays, in W."""
        return self.origin + np.asarray(t, dtype=float)[..., None] * self.directions


# ---------------------------------------------------------------------------- distortion
def distort(camera: Camera, xy_corrected) -> tuple:
    """Corrected photo coordinates → measured ones: the inverse of :meth:`Camera.correct`.

    Parameters
    ----------
    camera : Camera
    xy_corrected : array_like, shape (…, 2)
        Distortion-free photo coordinates x_c, y_c in mm.

    Returns
    -------
    xy : ndarray, shape (…, 2)
        Measured photo coordinates x with ``camera.correct(x) == x_c``.
    valid : ndarray of bool, shape (…)
        False where Newton's method found no answer on the model's unfolded part.

    Examples
    --------
    >>> from resect.core.camera import Camera, Distortion
    >>> cam = Camera(35.0, distortion=Distortion(k1=-2e-4, p1=1e-5))
    >>> xy, ok = distort(cam, [[10.0, -5.0]])
    >>> np.allclose(cam.correct(xy), [[10.0, -5.0]], atol=1e-9), bool(ok[0])
    (True, True)
    """
    xc = np.asarray(xy_corrected, dtype=float)
    d = camera.distortion
    if d.is_zero:
        return xc.copy(), np.all(np.isfinite(xc), axis=-1)
    x0, y0 = camera.principal_point
    x = xc[..., 0].copy()
    y = xc[..., 1].copy()
    tx, ty = xc[..., 0], xc[..., 1]
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        for _ in range(_NEWTON_STEPS):
            fx, fy, a, b, c = _correction_and_jacobian(d, x - x0, y - y0)
            rx, ry = x + fx - tx, y + fy - ty
            det = a * c - b * b
            dx = (c * rx - b * ry) / det
            dy = (a * ry - b * rx) / det
            x -= dx
            y -= dy
            if not np.any(np.abs(dx) + np.abs(dy) > 1e-13):
                break
        fx, fy, a, b, c = _correction_and_jacobian(d, x - x0, y - y0)
        resid = np.hypot(x + fx - tx, y + fy - ty)
        valid = (resid < _NEWTON_TOL) & (a * c - b * b > 0)
    return np.stack([x, y], -1), valid


def _correction_and_jacobian(d, xb, yb):
    """Δx, Δy of the Brown correction at (x̄, ȳ) and the symmetric Jacobian of x + Δ(x):
    [[a, b], [b, c]]."""
    r2 = xb * xb + yb * yb
    radial = d.k1 * r2 + d.k2 * r2 * r2 + d.k3 * r2 * r2 * r2
    dr = d.k1 + 2.0 * d.k2 * r2 + 3.0 * d.k3 * r2 * r2  # d(radial)/d(r²)
    fx = xb * radial + d.p1 * (r2 + 2.0 * xb * xb) + 2.0 * d.p2 * xb * yb
    fy = yb * radial + 2.0 * d.p1 * xb * yb + d.p2 * (r2 + 2.0 * yb * yb)
    a = 1.0 + radial + 2.0 * xb * xb * dr + 6.0 * d.p1 * xb + 2.0 * d.p2 * yb
    b = 2.0 * xb * yb * dr + 2.0 * d.p1 * yb + 2.0 * d.p2 * xb
    c = 1.0 + radial + 2.0 * yb * yb * dr + 2.0 * d.p1 * xb + 6.0 * d.p2 * yb
    return fx, fy, a, b, c


# ---------------------------------------------------------------------------- projection
def project(pose, ground, *, in_work: bool = False) -> Projection:
    """Ground points → pixels of the raw image (distortion applied).

    Parameters
    ----------
    pose : Pose, Resection, dict or path
        The solved pose (anything :meth:`.pose.Pose.of` takes: a report JSON too).
    ground : array_like, shape (n, 3)
        X, Y, Z in the control's CRS (easting/longitude first), or in the working frame W with
        ``in_work=True``.

    Returns
    -------
    Projection
        ``status`` ``behind_camera`` where the point is not in front of the camera (q_z ≥ 0),
        ``outside_image`` where the pixel falls outside [0, width] × [0, height] or the
        distortion cannot be inverted there; pixels NaN behind the camera.

    Raises
    ------
    ResectError
        A camera without pixel geometry (pixel_size, width, height), a CRS point PROJ cannot
        transform.
    """
    from .pose import Pose

    pose = Pose.of(pose)
    cam = pose.camera
    if not cam.has_pixel_geometry:
        raise ResectError(N_("project: the camera needs pixel_size, width and height to give pixels"),
                          field="pixel_size")
    P = np.atleast_2d(np.asarray(ground, dtype=float))
    if P.shape[-1] != 3:
        raise ResectError(N_("project: ground points need three coordinates X, Y, Z"), field="X")
    W = P if in_work else pose.to_work(P)
    return project_work(cam, pose.position, pose.rotation, W)


def project_work(cam: Camera, C, R, W) -> Projection:
    """:func:`project` for points already in the working frame (the ortho's inner loop)."""
    q = (np.asarray(W, dtype=float) - C) @ R  # Rᵀ·(P − C), row-wise
    qz = q[..., 2]
    front = qz < 0
    f = cam.focal_length
    x0, y0 = cam.principal_point
    with np.errstate(invalid="ignore", divide="ignore"):
        xc = np.stack([x0 - f * q[..., 0] / qz, y0 - f * q[..., 1] / qz], -1)
    xc[~front] = np.nan
    xy, valid = distort(cam, xc)
    px = cam.photo_to_pixel(xy)
    inside = ((px[..., 0] >= 0) & (px[..., 0] <= cam.width) & (px[..., 1] >= 0) & (px[..., 1] <= cam.height))
    status = np.where(~front, "behind_camera", np.where(valid & inside, "ok", "outside_image"))
    return Projection(pixels=px, photo=xy, status=status, depth=-qz, ideal=cam.photo_to_pixel(xc))


# ---------------------------------------------------------------------------- rays
def ray(pose, pixels=None, *, photo=None) -> Rays:
    """Image points → rays from the projection centre, in the pose's working frame W.

    Parameters
    ----------
    pose : Pose, Resection, dict or path
    pixels : array_like, shape (n, 2), optional
        col, row in the raw image (the camera then needs its pixel geometry).
    photo : array_like, shape (n, 2), optional
        Measured photo coordinates x, y in mm instead of pixels.

    Returns
    -------
    Rays
        d = R·(x_c − x0, y_c − y0, −f) / |…|, x_c the distortion-corrected coordinates.
    """
    from .pose import Pose

    pose = Pose.of(pose)
    cam = pose.camera
    if (pixels is None) == (photo is None):
        raise ResectError(N_("ray: give either pixels or photo coordinates"), field="pixels")
    if pixels is not None:
        if not cam.has_pixel_geometry:
            raise ResectError(N_("ray: pixel coordinates need the camera's pixel_size, width and height"),
                              field="pixel_size")
        P = np.atleast_2d(np.asarray(pixels, dtype=float))
    else:
        P = np.atleast_2d(np.asarray(photo, dtype=float))
    v = _image_vectors(cam, P, pixels is not None)
    d = v @ pose.rotation.T
    # |d| as np.linalg.norm sums it, (d₀² + d₁²) + d₂², without its temporaries
    s = d[..., 0] * d[..., 0]
    s += d[..., 1] * d[..., 1]
    s += d[..., 2] * d[..., 2]
    d /= np.sqrt(s, out=s)[..., None]
    return Rays(origin=np.array(pose.position, dtype=float), directions=d, image_vectors=v)


def _image_vectors(cam: Camera, P, pixels: bool) -> np.ndarray:
    """The image vectors of pixels (or photo coordinates): the camera's pixel_to_photo, correct
    and image_vectors; for (n, 2) points without distortion the same arithmetic straight into
    the one (n, 3) array (a million rays: a tenth of a second less of temporaries)."""
    if not cam.distortion.is_zero or P.ndim != 2 or P.shape[1] != 2:
        xy = cam.pixel_to_photo(P) if pixels else P
        return cam.image_vectors(cam.correct(xy))
    x0, y0 = cam.principal_point
    v = np.empty((len(P), 3))
    x, y = v[:, 0], v[:, 1]
    if pixels:  # x = (col − W/2)·px, y = (H/2 − row)·py
        px, py = cam.pixel_size
        np.multiply(np.subtract(P[:, 0], cam.width / 2.0, out=x), px, out=x)
        np.multiply(np.subtract(cam.height / 2.0, P[:, 1], out=y), py, out=y)
        x -= x0
        y -= y0
    else:
        np.subtract(P[:, 0], x0, out=x)
        np.subtract(P[:, 1], y0, out=y)
    v[:, 2] = -cam.focal_length
    return v


__all__ = ["STATUSES", "Projection", "Rays", "distort", "project", "project_work", "ray"]
