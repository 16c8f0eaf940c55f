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
    """An ellipsoid of revolution: semi-major axis ``a`` (m) and flattening ``f``."""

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
    """Longitude, latitude (degrees), ellipsoidal height (m) → geocentric X, Y, Z (..., 3)."""
    lam, phi = np.radians(lon), np.radians(lat)
    h = np.asarray(h, dtype=float)
    sp, cp = np.sin(phi), np.cos(phi)
    N = ell.a / np.sqrt(1.0 - ell.e2 * sp * sp)
    return np.stack([(N + h) * cp * np.cos(lam), (N + h) * cp * np.sin(lam),
                     (N * (1.0 - ell.e2) + h) * sp], axis=-1)


def ecef_to_geodetic(xyz, ell: Ellipsoid):
    """Geocentric (..., 3) → (lon°, lat°, h m).

    Bowring's (1976) parametric start, then tan φ = (Z + e²N sin φ)/p, which contracts by
    about e² per step: three steps leave < 1e-15 rad anywhere near the earth's surface.
    h = p cos φ + Z sin φ − a√(1 − e² sin²φ) holds at the poles too.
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
    """ECEF → East-North-Up rotation at geodetic (lon°, lat°): rows are e, n, u in ECEF."""
    lam, phi = np.radians(lon), np.radians(lat)
    sl, cl, sp, cp = np.sin(lam), np.cos(lam), np.sin(phi), np.cos(phi)
    z = np.zeros_like(sl)
    return np.stack([np.stack([-sl, cl, z], -1),
                     np.stack([-sp * cl, -sp * sl, cp], -1),
                     np.stack([cp * cl, cp * sl, sp], -1)], -2)


def rotation_about_up(gamma) -> np.ndarray:
    """Counter-clockwise rotation by γ about the third axis (ENU components → grid components)."""
    c, s = np.cos(gamma), np.sin(gamma)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


__all__ = ["Ellipsoid", "ecef_to_geodetic", "enu_matrix", "geodetic_to_ecef", "rotation_about_up"]
