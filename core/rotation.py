"""Rotation matrices and the angle conventions (README, section Conventions).

R = [[a1, a2, a3], [b1, b2, b3], [c1, c2, c3]] maps image vectors to ground directions:
(X − Xs, Y − Ys, Z − Zs)ᵀ = λ·R·(x − x0, y − y0, −f)ᵀ.  Camera coordinates of a ground point
are Rᵀ·(P − C).

Two angle conventions, each spelled out (like scipy's Rotation, never implied):

* ``pok`` (φ-ω-κ, the seed paper's): R = Rφ·Rω·Rκ with Rφ about y (``[[c,0,−s],[0,1,0],[s,0,c]]``),
  Rω about x, Rκ about z; tan φ = −a3/c3, sin ω = −b3, tan κ = b1/b2.
* ``opk`` (ω-φ-κ, PATB / Pix4D / OpenDroneMap): R = Rx(ω)·Ry(φ)·Rz(κ), all counter-clockwise.

All functions accept a leading batch axis: angles of shape (..., 3), matrices (..., 3, 3).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ResectError
from .i18n import N_

CONVENTIONS = ("pok", "opk")
UNITS = ("deg", "rad", "gon")
_PER_RAD = {"rad": 1.0, "deg": 180.0 / np.pi, "gon": 200.0 / np.pi}
# |sin| of the middle angle above which the first and last angles are poorly defined
GIMBAL_LOCK_SIN = np.sin(np.radians(89.9))


def check_convention(convention: str) -> str:
    if convention not in CONVENTIONS:
        raise ResectError(
            N_("angle convention: unknown value {convention!r} (use one of {values})").format(
                convention=convention, values=', '.join(CONVENTIONS)),
            field="angles",
        )
    return convention


def check_unit(unit: str) -> str:
    if unit not in UNITS:
        raise ResectError(
            N_("angle unit: unknown value {unit!r} (use one of {values})").format(
                unit=unit, values=', '.join(UNITS)), field="angle_unit"
        )
    return unit


def to_unit(radians, unit: str):
    """Radians → ``unit`` (deg, rad or gon)."""
    return np.asarray(radians, dtype=float) * _PER_RAD[check_unit(unit)]


def from_unit(values, unit: str):
    """``unit`` → radians."""
    return np.asarray(values, dtype=float) / _PER_RAD[check_unit(unit)]


def rot_x(a):
    """Counter-clockwise rotation about x, batched."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def rot_y(a):
    """Counter-clockwise rotation about y: [[c, 0, s], [0, 1, 0], [−s, 0, c]], batched."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def rot_z(a):
    """Counter-clockwise rotation about z, batched."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def matrix_from_angles(angles, convention: str = "pok"):
    """The rotation matrix of three angles: R (image vectors → ground directions).

    ``pok``: R = Rφ·Rω·Rκ, the seed paper's, with Rφ = [[cos φ, 0, −sin φ], [0, 1, 0],
    [sin φ, 0, cos φ]], Rω about x and Rκ about z counter-clockwise.  ``opk``: R = Rx(ω)·Ry(φ)·Rz(κ),
    all counter-clockwise (PATB, Pix4D, OpenDroneMap).

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        (φ, ω, κ) for ``pok`` or (ω, φ, κ) for ``opk``, in radians; any leading batch shape.
    convention : {"pok", "opk"}, optional
        The angle convention; default ``pok``.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        R, exactly orthonormal.

    Raises
    ------
    ResectError
        An unknown convention.

    Examples
    --------
    >>> import numpy as np
    >>> R = matrix_from_angles([0.0, 0.0, np.pi / 2])        # κ = 90°: image x → ground Y
    >>> (R @ [1.0, 0.0, 0.0]).round(12) + 0.0
    array([0., 1., 0.])
    >>> matrix_from_angles(np.zeros((5, 3)), "opk").shape
    (5, 3, 3)
    """
    check_convention(convention)
    a = np.asarray(angles, dtype=float)
    if convention == "pok":
        phi, omega, kappa = a[..., 0], a[..., 1], a[..., 2]
        # the paper's Rφ is a rotation about y by −φ in the counter-clockwise sense
        return rot_y(-phi) @ rot_x(omega) @ rot_z(kappa)
    omega, phi, kappa = a[..., 0], a[..., 1], a[..., 2]
    return rot_x(omega) @ rot_y(phi) @ rot_z(kappa)


def angles_from_matrix(R, convention: str = "pok"):
    """The three angles of a rotation matrix, the inverse of :func:`matrix_from_angles`.

    ``pok``: tan φ = −a3/c3, sin ω = −b3, tan κ = b1/b2 (the paper's formulas, quadrant by atan2).
    ``opk``: ω = atan2(−R12, R22), φ = asin(R02), κ = atan2(−R01, R00).  Near gimbal lock (the
    middle angle at ±90°, :func:`near_gimbal_lock`) the first and last angles trade off; the
    matrix stays the exact answer.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices (image vectors → ground directions); any leading batch shape.
    convention : {"pok", "opk"}, optional
        The angle convention; default ``pok``.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        (φ, ω, κ) for ``pok``, (ω, φ, κ) for ``opk``, in radians.

    Raises
    ------
    ResectError
        An unknown convention.

    Examples
    --------
    >>> import numpy as np
    >>> R = matrix_from_angles(np.radians([10.0, -5.0, 30.0]), "pok")
    >>> np.degrees(angles_from_matrix(R, "pok")).round(6).tolist()
    [10.0, -5.0, 30.0]
    >>> np.degrees(angles_from_matrix(R, "opk")).round(4).tolist()   # the same R as ω, φ, κ
    [-5.0767, -9.9616, 29.1196]
    """
    check_convention(convention)
    R = np.asarray(R, dtype=float)
    if convention == "pok":
        phi = np.arctan2(-R[..., 0, 2], R[..., 2, 2])
        omega = np.arcsin(np.clip(-R[..., 1, 2], -1.0, 1.0))
        kappa = np.arctan2(R[..., 1, 0], R[..., 1, 1])
        return np.stack([phi, omega, kappa], -1)
    omega = np.arctan2(-R[..., 1, 2], R[..., 2, 2])
    phi = np.arcsin(np.clip(R[..., 0, 2], -1.0, 1.0))
    kappa = np.arctan2(-R[..., 0, 1], R[..., 0, 0])
    return np.stack([omega, phi, kappa], -1)


def angle_names(convention: str):
    """The names of the three angles in the order :func:`angles_from_matrix` returns them."""
    return ("phi", "omega", "kappa") if check_convention(convention) == "pok" else ("omega", "phi", "kappa")


def near_gimbal_lock(R, convention: str = "pok"):
    """True where the middle angle is within 0.1° of ±90° (the outer two then trade off)."""
    R = np.asarray(R, dtype=float)
    middle = -R[..., 1, 2] if check_convention(convention) == "pok" else R[..., 0, 2]
    return np.abs(middle) > GIMBAL_LOCK_SIN


def angle_jacobian(R, convention: str = "pok"):
    """d(angles)/d(small rotation θ) where R' = exp([θ]×)·R (global, ground-frame increments).

    Used to turn the covariance of the adjustment's rotation increments into angle covariances.
    In closed form: each angle's rate turns R about a ground-frame axis, θ = M·(da1, da2, da3),
    and the Jacobian is M⁻¹.  ``opk`` (R = Rx(ω)Ry(φ)Rz(κ)): M = [e_x, Rx(ω)e_y, R e_z];
    ``pok`` (R = Ry(−φ)Rx(ω)Rz(κ)): M = [−e_y, Ry(−φ)e_x, R e_z].  Singular at gimbal lock
    (where the angles are flagged).  Batched over leading axes.
    """
    R = np.asarray(R, dtype=float)
    check_convention(convention)
    z = R[..., :, 2]  # R e_z: the κ axis in both conventions
    M = np.zeros(R.shape)
    M[..., :, 2] = z
    with np.errstate(invalid="ignore", divide="ignore"):  # c = 0 exactly at gimbal lock: NaN
        if convention == "opk":
            # R e_z = (sin φ, −sin ω cos φ, cos ω cos φ): Rx(ω)e_y = (0, cos ω, sin ω)
            c = np.hypot(z[..., 1], z[..., 2])
            M[..., 0, 0] = 1.0
            M[..., 1, 1], M[..., 2, 1] = z[..., 2] / c, -z[..., 1] / c
        else:
            # R e_z = (−sin φ cos ω, −sin ω, cos φ cos ω): Ry(−φ)e_x = (cos φ, 0, sin φ)
            c = np.hypot(z[..., 0], z[..., 2])
            M[..., 1, 0] = -1.0
            M[..., 0, 1], M[..., 2, 1] = z[..., 2] / c, -z[..., 0] / c
        return np.linalg.inv(M)


def angle_between(R1, R2):
    """The angle (rad) of the rotation R1·R2ᵀ between two attitudes, batched; it bounds every
    angle difference.  atan2 of the axis and trace parts: accurate for tiny angles too (the
    arccos of the trace alone is not, below about 1e-8 rad)."""
    D = np.asarray(R1, dtype=float) @ np.swapaxes(np.asarray(R2, dtype=float), -1, -2)
    axis = np.stack([D[..., 2, 1] - D[..., 1, 2], D[..., 0, 2] - D[..., 2, 0],
                     D[..., 1, 0] - D[..., 0, 1]], -1)
    return np.arctan2(np.linalg.norm(axis, axis=-1) / 2, (np.trace(D, axis1=-2, axis2=-1) - 1) / 2)


def elements_covariance(covariance, R, convention: str = "pok"):
    """Covariance of [Xs, Ys, Zs, a1, a2, a3] (angles of ``convention``, rad) from the
    adjustment's covariance over [Xs, Ys, Zs, θx, θy, θz]; batched over leading axes."""
    T = np.broadcast_to(np.eye(6), np.shape(covariance)).copy()
    T[..., 3:, 3:] = angle_jacobian(R, convention)
    return T @ np.asarray(covariance, dtype=float) @ np.swapaxes(T, -1, -2)


def rotation_jacobian(fn, R, period: float = 2 * np.pi):
    """d fn(exp([θ]×)·R)/dθ at θ = 0 for any function of one rotation returning k angles.

    Central differences (step :data:`_H`) with the angle differences wrapped by ``period``
    (2π for radians, 360 for degrees), as :func:`angle_jacobian` does for its conventions;
    for yaw/pitch/roll and the other angle sets the exports use.  Returns (k, 3).
    """
    R = np.asarray(R, dtype=float)
    values = np.array([fn(P @ R) for P in _PERTURB], dtype=float)  # (6, k)
    d = values[:3] - values[3:]
    d = (d + period / 2) % period - period / 2
    return d.T / (2 * _H)


def small_rotation(theta):
    """Rodrigues: exp([θ]×) for rotation vectors θ (..., 3).

    exp([θ]×) = I + a·[θ]× + b·[θ]×² with a = sin|θ|/|θ|, b = (1 − cos|θ|)/|θ|² (series below
    1e-12); [θ]×² = θθᵀ − |θ|²I is formed directly (fewer tiny numpy calls on the hot path of
    every Gauss–Newton step).
    """
    theta = np.asarray(theta, dtype=float)
    if theta.shape == (3,):  # one vector (every damped Gauss–Newton trial): plain floats
        return _small_rotation3(*theta.tolist())
    ang2 = np.sum(theta * theta, axis=-1)[..., None, None]
    angle = np.sqrt(ang2)
    if np.all(angle > 1e-12):
        a = np.sin(angle) / angle
        b = (1.0 - np.cos(angle)) / ang2
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            a = np.where(angle > 1e-12, np.sin(angle) / angle, 1.0 - ang2 / 6.0)
            b = np.where(angle > 1e-12, (1.0 - np.cos(angle)) / ang2, 0.5 - ang2 / 24.0)
    KK = theta[..., :, None] * theta[..., None, :] - ang2 * _EYE
    K = (theta @ _LEVI).reshape(theta.shape + (3,))  # [θ]× in one product (exact: ±1 and 0 terms)
    return _EYE + a * K + b * KK


def _small_rotation3(x, y, z):
    """:func:`small_rotation` of one vector in Python floats (the same operations, term by term)."""
    ang2 = x * x + y * y + z * z
    angle = math.sqrt(ang2)
    if angle > 1e-12:
        a, b = math.sin(angle) / angle, (1.0 - math.cos(angle)) / ang2
    else:
        a, b = 1.0 - ang2 / 6.0, 0.5 - ang2 / 24.0
    return np.array([[1.0 + b * (x * x - ang2), -a * z + b * (x * y), a * y + b * (x * z)],
                     [a * z + b * (y * x), 1.0 + b * (y * y - ang2), -a * x + b * (y * z)],
                     [-a * y + b * (z * x), a * x + b * (z * y), 1.0 + b * (z * z - ang2)]])


def skew(v):
    """[v]× for vectors (..., 3)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


_EYE = np.eye(3)
# [v]× = v·_LEVI reshaped (3, 3): row k of _LEVI holds e_k's skew matrix
_LEVI = np.stack([skew(e) for e in _EYE]).reshape(3, 9)
_H = 1e-7  # central-difference step of rotation_jacobian (radians)
# exp([±h e_k]×) for k = x, y, z: rows 0–2 the plus steps, 3–5 the minus steps
_PERTURB = small_rotation(np.concatenate([_H * np.eye(3), -_H * np.eye(3)]))


def nearest_rotation(M):
    """The proper rotation closest to M in the Frobenius norm (SVD, det = +1), batched."""
    U, _, Vt = np.linalg.svd(np.asarray(M, dtype=float))
    R = U @ Vt
    flip = np.linalg.det(R) < 0  # det(U Vᵀ) = ±1: reflect along the smallest singular vector
    if np.any(flip):
        U[flip, ..., -1] *= -1.0
        R = U @ Vt
    return R


# ------------------------------------------------ yaw/pitch/roll: aerospace Z-Y-X relative to NED
# Body frame (aerospace, right-handed): x = image top (camera +y), y = image right (camera +x),
# z = line of sight (camera −z).  ENU → NED swaps the first two axes and flips the third; both
# are the same involutory matrix.
_SWAP = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def yaw_pitch_roll(R_enu):
    """Yaw, pitch and roll of an image from its rotation relative to East-North-Up.

    Convention (aerospace Z-Y-X, body relative to North-East-Down): body x = the image's top,
    y = its right side, z = the line of sight; R_ned_body = Rz(yaw)·Ry(pitch)·Rx(roll).
    Yaw: azimuth of the image top, clockwise from true north (about down); pitch: about the
    image's right-pointing axis, positive when the top comes up (the line of sight tilts
    forward, towards where the top points); roll: about the top-pointing axis, positive when
    the image's right side goes down.
    All three are 0 for a nadir image with its top towards north; pitch = ±90° (a horizontal
    line of sight) is the gimbal lock of this convention.  This is the iFDO image-camera-*
    convention and Pix4D's nadir-zero yaw/pitch/roll.

    Parameters
    ----------
    R_enu : array_like, shape (..., 3, 3)
        Rotations mapping image vectors (x − x0, y − y0, −f) to East, North, Up directions at
        the projection centre (the report's ``attitude.enu.rotation_matrix``).

    Returns
    -------
    ndarray, shape (..., 3)
        (yaw, pitch, roll) in radians: yaw and roll in [−π, π], pitch in [−π/2, π/2].

    Examples
    --------
    >>> import numpy as np
    >>> top_east = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # nadir, top to the east
    >>> (np.degrees(yaw_pitch_roll(top_east)) + 0.0).tolist()
    [90.0, 0.0, 0.0]
    """
    B = _SWAP @ np.asarray(R_enu, dtype=float) @ _SWAP
    yaw = np.arctan2(B[..., 1, 0], B[..., 0, 0])
    pitch = np.arcsin(np.clip(-B[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(B[..., 2, 1], B[..., 2, 2])
    return np.stack([yaw, pitch, roll], -1)


def matrix_from_yaw_pitch_roll(ypr) -> np.ndarray:
    """The rotation relative to East-North-Up from yaw, pitch and roll: :func:`yaw_pitch_roll` inverted.

    R_enu = S·Rz(yaw)·Ry(pitch)·Rx(roll)·S, where S (its own inverse) swaps ENU and NED as well
    as the camera and body axes.

    Parameters
    ----------
    ypr : array_like, shape (..., 3)
        (yaw, pitch, roll) in radians, :func:`yaw_pitch_roll`'s convention.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        R_enu: image vectors (x − x0, y − y0, −f) → East, North, Up directions.

    Examples
    --------
    >>> import numpy as np
    >>> R = matrix_from_yaw_pitch_roll(np.radians([0.0, 30.0, 0.0]))  # the image top comes up 30°
    >>> (R @ [0.0, 0.0, -1.0]).round(12).tolist()  # so the line of sight tilts north
    [0.0, 0.5, -0.866025403784]
    """
    a = np.asarray(ypr, dtype=float)
    B = rot_z(a[..., 0]) @ rot_y(a[..., 1]) @ rot_x(a[..., 2])
    return _SWAP @ B @ _SWAP


def yaw_pitch_roll_jacobian(R_enu) -> np.ndarray:
    """d(yaw, pitch, roll)/dθ for R' = exp([θ]×)·R_enu (θ in ENU), central differences."""
    return rotation_jacobian(yaw_pitch_roll, R_enu)
