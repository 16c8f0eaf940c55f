"""Attitude angles relative to the local East-North-Up frame: Pix4D, DJI and GeoPose conventions.

Every function here takes or returns ``R_enu``: the rotation that maps image vectors
(x − x0, y − y0, −f) — camera axes x right, y up (towards the top of the image), z backwards,
the camera looking along −z — to East-North-Up directions at the projection centre
(the report's ``attitude.enu.rotation_matrix``).

Pix4D (the ``Camera:`` XMP namespace, OpenDroneMap's geo.txt, Metashape's camera yaw/pitch/roll):
the body frame is Xb = towards the top of the image, Yb = towards its right, Zb = the viewing
direction (a camera looking down with the top of the image to the front of the aircraft); the
navigation frame is North-East-Down; C_nb = Rz(yaw)·Ry(pitch)·Rx(roll) (z-y'-x'').  So
yaw = 0, pitch = 0, roll = 0 is a nadir image with its top to the north; yaw is measured
clockwise from north (90 = top of the image to the east); pitch = 90 is a horizontal view to the
yaw direction.  Pix4D, "Yaw, Pitch, Roll and Omega, Phi, Kappa angles" (support article
202558969); OpenDroneMap's opendm/photo.py (``compute_opk``) builds the same matrix.
A horizontal camera (pitch = 90) is the gimbal lock of this convention: yaw and roll then trade
off and :func:`pix4d_from_matrix` sets roll = 0, putting the whole heading in yaw.

DJI (``drone-dji:GimbalYawDegree`` …): North-East-Down, z-y'-x'', the gimbal frame is
X = the optical axis, Y = the right of the image, Z = the bottom of the image, so pitch = −90 is
nadir (Pix4D's pitch is DJI's + 90 when roll is 0, which OpenDroneMap applies).

OGC GeoPose Basic-YPR: the outer frame is the local tangent plane East-North-Up at the
position; R = Rz(yaw)·Ry(pitch)·Rx(roll), counter-clockwise (right-handed) rotations about
Up, then the new y, then the new x.  GeoPose does not fix a camera's body axes; Resect uses
x = the viewing direction, y = the left of the image, z = its top, so yaw = 0 looks east,
yaw = 90 north, pitch = +90 straight down (nadir, where yaw/roll lock: roll is set to 0 and
yaw is then the direction, counter-clockwise from east, of the top of the image).
"""

from __future__ import annotations

import numpy as np

from ..rotation import GIMBAL_LOCK_SIN, matrix_from_yaw_pitch_roll, rot_x, rot_y, rot_z, rotation_jacobian

# ENU <-> NED (its own inverse)
ENU_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
# Pix4D body axes (top, right, view) expressed in camera axes: columns = (y, x, −z)
PIX4D_BODY = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
# DJI gimbal axes (view, right, bottom) expressed in camera axes: columns = (−z, x, −y)
DJI_GIMBAL = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])
# GeoPose inner axes (view, left, top) expressed in camera axes: columns = (−z, −x, y)
GEOPOSE_BODY = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])


def _zyx(C):
    """C = Rz(a)·Ry(b)·Rx(c) → (a, b, c) radians; at the lock (|cos b| ≈ 0) c = 0."""
    C = np.asarray(C, dtype=float)
    s = -C[2, 0]
    if abs(s) > GIMBAL_LOCK_SIN:
        b = np.arctan2(s, np.hypot(C[2, 1], C[2, 2]))
        # with c = 0, the second column is Rz(a)·(0, 1, 0) = (−sin a, cos a, 0)
        return float(np.arctan2(-C[0, 1], C[1, 1])), float(b), 0.0
    return (float(np.arctan2(C[1, 0], C[0, 0])), float(np.arcsin(np.clip(s, -1.0, 1.0))),
            float(np.arctan2(C[2, 1], C[2, 2])))


def _zyx_matrix(a, b, c):
    return rot_z(a) @ rot_y(b) @ rot_x(c)


def near_lock(C) -> bool:
    return abs(float(np.asarray(C)[2, 0])) > GIMBAL_LOCK_SIN


def pix4d_body(R_enu):
    """C_nb of Pix4D's convention (body → NED) from R_enu."""
    return ENU_NED @ np.asarray(R_enu, dtype=float) @ PIX4D_BODY


def pix4d_from_matrix(R_enu):
    """R_enu → (yaw, pitch, roll) in degrees, Pix4D's convention; yaw in [0, 360).

    The same numbers as :func:`resect.core.rotation.yaw_pitch_roll` (the report's
    ``attitude.enu.yaw_pitch_roll``) in degrees, except within 0.1° of the gimbal lock
    (pitch ±90°), where roll is set to 0 and the whole heading put in yaw.
    """
    yaw, pitch, roll = np.degrees(_zyx(pix4d_body(R_enu)))
    return float(yaw % 360.0), float(pitch), float(roll)


def matrix_from_pix4d(yaw, pitch, roll):
    """(yaw, pitch, roll) degrees, Pix4D's convention → R_enu (the report's yaw/pitch/roll)."""
    return matrix_from_yaw_pitch_roll(np.radians([yaw, pitch, roll]))


def matrix_from_dji_gimbal(yaw, pitch, roll):
    """DJI gimbal (yaw, pitch, roll) degrees (NED, pitch −90 = nadir) → R_enu."""
    C = _zyx_matrix(*np.radians([yaw, pitch, roll]))
    return ENU_NED @ C @ DJI_GIMBAL.T


def geopose_from_matrix(R_enu):
    """R_enu → GeoPose Basic-YPR (yaw, pitch, roll) degrees, see the module docstring."""
    return tuple(float(v) for v in np.degrees(_zyx(np.asarray(R_enu, dtype=float) @ GEOPOSE_BODY)))


def matrix_from_geopose(yaw, pitch, roll):
    return _zyx_matrix(*np.radians([yaw, pitch, roll])) @ GEOPOSE_BODY.T


def heading_sigma_jacobian(fn, R_enu):
    """d(fn(R))/dθ (degrees per radian) for a global small rotation θ of R: R' = exp([θ]×)·R.

    Central differences on the exact angle function (yaw wrapped at 360°), the way
    :func:`resect.core.rotation.angle_jacobian` treats the photogrammetric angles.
    """
    return rotation_jacobian(fn, R_enu, period=360.0)


def propagate(fn, R_enu, cov_theta_enu):
    """σ of the three angles of ``fn`` (degrees) from the 3×3 covariance (rad²) of θ in ENU."""
    J = heading_sigma_jacobian(fn, R_enu)
    cov = J @ np.asarray(cov_theta_enu, dtype=float) @ J.T
    return tuple(float(v) for v in np.sqrt(np.clip(np.diag(cov), 0.0, None)))
