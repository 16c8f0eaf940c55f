"""The cameras of a batch: one shared camera or one per image, and their table for the kernel."""

from __future__ import annotations

import numpy as np

from ..camera import Camera
from ..errors import ResectError
from ..i18n import N_


class _OneCamera:
    """B images that share one camera (slices like the object array of several cameras)."""

    def __init__(self, camera):
        self.camera = camera

    def __getitem__(self, _):
        return self


def _camera_groups(camera, B, unit):
    """The shared camera, or an object array of B cameras."""
    if isinstance(camera, Camera):
        cams, distinct = _OneCamera(camera), [camera]
    else:
        seq = list(camera)
        if len(seq) != B or not all(isinstance(c, Camera) for c in seq):
            raise ResectError(N_("solve_batch: give one Camera or a sequence of {count} (one per "
                                 "image)").format(count=B), field="camera")
        cams = np.empty(B, dtype=object)
        cams[:] = seq
        distinct = set(seq)
    if unit == "px":
        for cam in distinct:
            if not cam.has_pixel_geometry:
                raise ResectError(N_("camera: pixel coordinates (col, row) need pixel_size, width and "
                                     "height"), field="pixel_size")
    return cams


# the camera table's columns (one row per distinct camera) for the kernel
_CAMERA_COLUMNS = ("f", "x0", "y0", "k1", "k2", "k3", "p1", "p2", "px", "py", "width", "height", "distorted")


def _camera_table(cams, B):
    """(K, 13) rows of :data:`_CAMERA_COLUMNS` and the row of each of the B images."""
    if isinstance(cams, _OneCamera):
        distinct, cam_of = [cams.camera], np.zeros(B, dtype=np.int64)
    else:
        index = {}
        cam_of = np.array([index.setdefault(id(c), len(index)) for c in cams], dtype=np.int64)
        first = {}
        for c in cams:
            first.setdefault(id(c), c)
        distinct = list(first.values())
    rows = []
    for c in distinct:
        d = c.distortion
        px, py = c.pixel_size if c.pixel_size is not None else (0.0, 0.0)
        rows.append([c.focal_length, *c.principal_point, d.k1, d.k2, d.k3, d.p1, d.p2, px, py,
                     c.width or 0.0, c.height or 0.0, 0.0 if d.is_zero else 1.0])
    return np.array(rows, dtype=float), cam_of
