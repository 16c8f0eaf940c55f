"""Ellipsoid geometry: geodetic ↔ geocentric (ECEF) coordinates and East-North-Up axes.

Pure numpy, batched over leading axes.  The ellipsoid ↔ ECEF step is done here in closed form
(forward) and by Bowring's start plus three fixed-point steps (inverse, converged below
1e-15 rad), not by PROJ's geocentric conversion, whose inverse is good to about a micrometre
only (measured 1.3e-6 m); round trips then sit at the float64 floor of ECEF coordinates, a few
1e-9 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoid of revolution: semi-major axis ``a`` (m) and flattening ``f``.

    ``e2`` is the first eccentricity squared e² = f(2 − f), ``b`` the semi-minor axis a(1 − f).

    Examples
    --------
    >>> wgs84 = Ellipsoid(6378137.0, 1 / 298.257223563, "WGS 84")
    >>> round(wgs84.b, 4), round(wgs84.e2, 12)
    (6356752.3142, 0.00669437999)
    """

    a: float
    f: float
    name: str = ""

    @property
    def e2(self) -> float:
        return self.f * (2.0 - self.f)

    @property
    def b(self) -> float:
        return self.a * (1.0 - self.f)


def geodetic_to_ecef(lon, lat, h, ell: Ellipsoid) -> np.ndarray:
    """Geodetic longitude, latitude and ellipsoidal height → geocentric (ECEF) X, Y, Z.

    X = (N + h) cos φ cos λ, Y = (N + h) cos φ sin λ, Z = (N(1 − e²) + h) sin φ, with
    N = a / √(1 − e² sin²φ) the radius of curvature in the prime vertical.

    Parameters
    ----------
    lon, lat : array_like
        Longitude λ and latitude φ in degrees; broadcast together with ``h``.
    h : array_like
        Ellipsoidal height in metres.
    ell : Ellipsoid
        The datum's ellipsoid.

    Returns
    -------
    ndarray, shape (..., 3)
        X, Y, Z in metres.

    Examples
    --------
    >>> wgs84 = Ellipsoid(6378137.0, 1 / 298.257223563, "WGS 84")
    >>> geodetic_to_ecef(0.0, 0.0, 0.0, wgs84).tolist()  # the equator at Greenwich: X = a
    [6378137.0, 0.0, 0.0]
    >>> round(float(geodetic_to_ecef(0.0, 90.0, 0.0, wgs84)[2]), 4)  # the north pole: Z = b
    6356752.3142
    """
    lam, phi = np.radians(lon), np.radians(lat)
    h = np.asarray(h, dtype=float)
    sp, cp = np.sin(phi), np.cos(phi)
    N = ell.a / np.sqrt(1.0 - ell.e2 * sp * sp)
    return np.stack([(N + h) * cp * np.cos(lam), (N + h) * cp * np.sin(lam),
                     (N * (1.0 - ell.e2) + h) * sp], axis=-1)


def ecef_to_geodetic(xyz, ell: Ellipsoid):
    """Geocentric (ECEF) X, Y, Z → geodetic longitude, latitude and ellipsoidal height.

    Bowring's (1976) parametric start, then tan φ = (Z + e²N sin φ)/p, which contracts by
    about e² per step: three steps leave < 1e-15 rad anywhere near the earth's surface.
    h = p cos φ + Z sin φ − a√(1 − e² sin²φ) holds at the poles too.

    Parameters
    ----------
    xyz : array_like, shape (..., 3)
        Geocentric X, Y, Z in metres.
    ell : Ellipsoid
        The datum's ellipsoid.

    Returns
    -------
    lon, lat, h : ndarray, shape (...)
        Longitude and latitude in degrees, ellipsoidal height in metres.

    Examples
    --------
    >>> wgs84 = Ellipsoid(6378137.0, 1 / 298.257223563, "WGS 84")
    >>> lon, lat, h = ecef_to_geodetic(geodetic_to_ecef(9.7, 48.3, 512.0, wgs84), wgs84)
    >>> round(float(lon), 12), round(float(lat), 12), round(float(h), 6)
    (9.7, 48.3, 512.0)
    """
    xyz = np.asarray(xyz, dtype=float)
    X, Y, Z = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    a, b, e2 = ell.a, ell.b, ell.e2
    p = np.hypot(X, Y)
    ep2 = e2 / (1.0 - e2)
    u = np.arctan2(Z * a, p * b)
    phi = np.arctan2(Z + ep2 * b * np.sin(u) ** 3, p - e2 * a * np.cos(u) ** 3)
    for _ in range(3):
        sp = np.sin(phi)
        N = a / np.sqrt(1.0 - e2 * sp * sp)
        phi = np.arctan2(Z + e2 * N * sp, p)
    sp, cp = np.sin(phi), np.cos(phi)
    h = p * cp + Z * sp - a * np.sqrt(1.0 - e2 * sp * sp)
    return np.degrees(np.arctan2(Y, X)), np.degrees(phi), h


def enu_matrix(lon, lat) -> np.ndarray:
    """The rotation from geocentric (ECEF) to East-North-Up components at a geodetic position.

    Rows are the unit vectors east e = (−sin λ, cos λ, 0), north n = (−sin φ cos λ,
    −sin φ sin λ, cos φ) and up u = (cos φ cos λ, cos φ sin λ, sin φ), the ellipsoid normal, in
    ECEF; so ``enu_matrix(lon, lat) @ v`` gives the east, north, up components of an ECEF vector v.

    Parameters
    ----------
    lon, lat : array_like
        Geodetic longitude and latitude in degrees (broadcast together).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The rotation matrix (or a stack of them).

    Examples
    --------
    >>> (enu_matrix(0.0, 0.0) + 0.0).tolist()  # the equator at Greenwich: e = Y, n = Z, u = X
    [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]
    """
    lam, phi = np.radians(lon), np.radians(lat)
    sl, cl, sp, cp = np.sin(lam), np.cos(lam), np.sin(phi), np.cos(phi)
    z = np.zeros_like(sl)
    return np.stack([np.stack([-sl, cl, z], -1),
                     np.stack([-sp * cl, -sp * sl, cp], -1),
                     np.stack([cp * cl, cp * sl, sp], -1)], -2)


def rotation_about_up(gamma) -> np.ndarray:
    """Counter-clockwise rotation by γ about the third axis: ENU components → grid components.

    With grid north γ clockwise of true north (the meridian convergence, PROJ's sign), true
    north has the grid components (−sin γ, cos γ, 0): ``rotation_about_up(γ) @ (0, 1, 0)``.

    Parameters
    ----------
    gamma : float
        The angle in radians.

    Returns
    -------
    ndarray, shape (3, 3)

    Examples
    --------
    >>> (rotation_about_up(np.pi / 2).round(12) + 0.0).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    c, s = np.cos(gamma), np.sin(gamma)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


__all__ = ["Ellipsoid", "ecef_to_geodetic", "enu_matrix", "geodetic_to_ecef", "rotation_about_up"]
