"""Ground control in any CRS, solved in a Cartesian frame (issue 3).

The collinearity equations need a Cartesian, metric frame; a map projection is not one (its
scale varies, grid north turns away from true north, the earth curves away below the grid:
about 2 m at 5 km from the centre).  :class:`GroundFrame` carries the control's CRS and the
frame the solve runs in:

``local`` (the default with a CRS)
    CRS → the CRS's own geodetic CRS with ellipsoidal heights (pyproj, ``always_xy=True``) →
    geocentric X, Y, Z on that datum's ellipsoid → topocentric East-North-Up at the control's
    ECEF centroid.  The datum is the CRS's *own*: a datum change (to WGS 84, say) is a
    transformation with its own errors — sometimes grid based, never exactly conformal — and
    the geometry of the solve has no use for it.  WGS 84 enters only the reported
    ``position_wgs84``.  The ellipsoid ↔ ECEF step is done here in closed form (forward) and by
    Bowring's start plus three fixed-point steps (inverse, converged below 1e-15 rad), not by
    PROJ's geocentric conversion, whose inverse is good to about a micrometre only (measured
    1.3e-6 m); round trips then sit at the float64 floor of ECEF coordinates, a few 1e-9 m.
``grid``
    Solve directly in the given coordinates, the classical way, for comparison with older
    software; :meth:`GroundFrame.grid_approximation_error` computes what that costs.  Needs a
    projected (or geocentric) CRS with metre axes.

Axis order: X, Y, Z are always easting/longitude first (``always_xy=True``), whatever the
CRS's own axis order (EPSG:4326 and EPSG:4547 list latitude/northing first).

Heights: Z of a 3-D CRS (EPSG:4979, a geocentric CRS) is used as it is; Z of a 2-D CRS
(EPSG:4326, a plain UTM zone) is taken as an ellipsoidal height and a note says so (in metres,
or in the map grid's unit for a 2-D map grid in feet, EPSG:2263); the
gravity-related heights of a compound CRS (EPSG:32632+5773) are converted with the geoid model
PROJ names for them — if that needs a grid PROJ does not have, or PROJ knows no such
transformation (it would only offer a "ballpark" one that treats the heights as ellipsoidal),
the frame is refused with a :class:`ResectError` naming the grid or both CRSs.

Rotations: R maps image vectors to directions in the solving frame (DESIGN.md).
``R_enu = rotation_solve_to_enu_at(C) @ R`` maps them to East, North, Up at the projection
centre C (the ellipsoid normal and true north *there*, the frame yaw/pitch/roll refer to);
``R_grid = rotation_solve_to_grid_at(C) @ R`` to the input CRS's axes at C: for a projected CRS
grid east, grid north, up — ENU turned about the vertical by the meridian convergence γ (grid
north lies γ clockwise of true north, PROJ's sign); for a geographic CRS east, north, up (the
directions of increasing longitude and latitude, γ = 0); for a geocentric CRS the ECEF axes
themselves, so that (X − Xs) = λ·R_grid·(x, y, −f) holds exactly in the input coordinates.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace
from typing import Optional, Sequence, Tuple

import numpy as np
from pyproj import CRS, Transformer
from pyproj.enums import TransformDirection
from pyproj.exceptions import ProjError
from pyproj.transformer import TransformerGroup

from .crs import describe, label, parse_crs
from .errors import ResectError
from .results import Note
from .rotation import (
    angle_jacobian,
    angle_names,
    angles_from_matrix,
    rot_x,
    rot_y,
    rot_z,
    rotation_jacobian,
    skew,
)

FRAMES = ("local", "grid")
WGS84_3D = "EPSG:4979"
_JACOBIAN_STEP = 1.0  # m, central differences of the CRS ↔ solving-frame maps (exact to ~1e-14 rel.)
_GRID_STEP = 10.0  # m, central differences for the grid's convergence and scale at a point


# ------------------------------------------------------------------------ ellipsoid geometry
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

    @classmethod
    def of(cls, crs: CRS) -> Ellipsoid:
        ell = crs.ellipsoid
        if ell is None:
            raise ResectError(f"crs: {label(crs)} has no ellipsoid", field="crs")
        a = float(ell.semi_major_metre)
        inv_f = float(ell.inverse_flattening or 0.0)
        f = 1.0 / inv_f if inv_f > 0 else 1.0 - float(ell.semi_minor_metre) / a
        return cls(a, f, ell.name)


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


# --------------------------------------------------------------------------- yaw/pitch/roll
# Body frame (aerospace, right-handed): x = image top (camera +y), y = image right (camera +x),
# z = line of sight (camera −z).  ENU → NED swaps the first two axes and flips the third; both
# are the same involutory matrix.
_SWAP = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def yaw_pitch_roll(R_enu):
    """(yaw, pitch, roll) in radians from R (image vectors → local East-North-Up), batched.

    Convention (aerospace Z-Y-X, body relative to North-East-Down): body x = the image's top,
    y = its right side, z = the line of sight; R_ned_body = Rz(yaw)·Ry(pitch)·Rx(roll).
    Yaw: azimuth of the image top, clockwise from true north (about down); pitch: about the
    image's right-pointing axis, positive when the top comes up (the line of sight tilts
    forward, towards where the top points); roll: about the top-pointing axis, positive when
    the image's right side goes down.
    All three are 0 for a nadir image with its top towards north; pitch = ±90° (a horizontal
    line of sight) is the gimbal lock of this convention.  This is the iFDO image-camera-*
    convention and Pix4D's nadir-zero yaw/pitch/roll.
    """
    B = _SWAP @ np.asarray(R_enu, dtype=float) @ _SWAP
    yaw = np.arctan2(B[..., 1, 0], B[..., 0, 0])
    pitch = np.arcsin(np.clip(-B[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(B[..., 2, 1], B[..., 2, 2])
    return np.stack([yaw, pitch, roll], -1)


def matrix_from_yaw_pitch_roll(ypr) -> np.ndarray:
    """The inverse of :func:`yaw_pitch_roll`: (yaw, pitch, roll) radians → R_enu."""
    a = np.asarray(ypr, dtype=float)
    B = rot_z(a[..., 0]) @ rot_y(a[..., 1]) @ rot_x(a[..., 2])
    return _SWAP @ B @ _SWAP


def yaw_pitch_roll_jacobian(R_enu) -> np.ndarray:
    """d(yaw, pitch, roll)/dθ for R' = exp([θ]×)·R_enu (θ in ENU), central differences."""
    return rotation_jacobian(yaw_pitch_roll, R_enu)


# ------------------------------------------------------------------------- the ground frame
@dataclass(frozen=True)
class GridApproximation:
    """What solving in map coordinates costs, to first order (see
    :meth:`GroundFrame.grid_approximation_error`).  Lengths in the CRS's unit (m), grid axes."""

    deformation: np.ndarray  # (n, 3) grid − rigid image of the true geometry, per used point
    centre_shift: np.ndarray  # (3,) the grid solution's centre minus the true one
    rotation_shift: np.ndarray  # (3,) small rotation: R_grid_solved ≈ exp([δθ]×)·R_grid_true
    scale_factor: float  # combined scale (grid × height) at the centre: CRS units per metre there
    convergence: float  # meridian convergence at the centre, rad

    @property
    def max_deformation(self) -> float:
        return float(np.max(np.linalg.norm(self.deformation, axis=1))) if len(self.deformation) else 0.0

    def exceeds(self, covariance) -> bool:
        """True when the shift of any element is larger than that element's own σ."""
        sigma = np.sqrt(np.abs(np.diag(np.asarray(covariance, dtype=float))[:6]))
        shift = np.abs(np.concatenate([self.centre_shift, self.rotation_shift]))
        with np.errstate(invalid="ignore"):
            return bool(np.any(np.isfinite(sigma) & (shift > sigma)))

    def to_dict(self) -> dict:
        return {"centre_shift": self.centre_shift, "rotation_shift_rad": self.rotation_shift,
                "max_deformation": self.max_deformation, "scale_factor": self.scale_factor,
                "meridian_convergence_deg": float(np.degrees(self.convergence))}


@dataclass(frozen=True)
class GroundFrame:
    """The control's CRS and the Cartesian frame the solve runs in.

    Build it with :meth:`build`; ``to_solve``/``from_solve`` map CRS coordinates (n, 3) to the
    solving frame and back; ``to_local``/``from_local`` to the topocentric ENU frame at
    ``origin_ecef`` whatever the frame; ``notes`` are (code, message) pairs for the report.
    """

    crs: CRS
    frame: str
    kind: str  # "geographic", "projected" or "geocentric" (of the horizontal part)
    ellipsoid: Ellipsoid
    geodetic_crs: Optional[CRS]  # the CRS's own geographic 3-D CRS (None when geocentric)
    origin_ecef: np.ndarray
    origin_geodetic: Tuple[float, float, float]  # lon°, lat°, h (m) on ``ellipsoid``
    heights: str  # "ellipsoidal", "assumed ellipsoidal", "geoid", "geocentric"
    operation: str  # PROJ's description of CRS → geodetic 3-D ("" when geocentric)
    notes: Tuple[Tuple[str, str], ...] = ()
    z_factor: float = 1.0  # metres per unit of Z (a 2-D map grid in feet: its heights in feet too)
    _to_geodetic: Optional[Transformer] = field(default=None, repr=False, compare=False)
    _to_wgs84: Optional[Transformer] = field(default=None, repr=False, compare=False)
    _enu0: Optional[np.ndarray] = field(default=None, repr=False, compare=False)

    # ------------------------------------------------------------------ construction
    @classmethod
    def build(cls, crs, ground, frame: str = "local", ids: Optional[Sequence[str]] = None) -> GroundFrame:
        """The frame for ground points (n, 3) given in ``crs`` (easting/longitude first)."""
        if frame not in FRAMES:
            raise ResectError(f"frame: unknown value {frame!r} (use one of {', '.join(FRAMES)})",
                              field="frame")
        crs = parse_crs(crs)
        ground = np.asarray(ground, dtype=float).reshape(-1, 3)
        if len(ground) == 0:
            raise ResectError("control points: no ground coordinates to place in a CRS", field="X")
        ids = list(ids) if ids is not None else [str(k + 1) for k in range(len(ground))]
        notes = []
        z_factor, z_unit = 1.0, "metre"
        if crs.is_geocentric:
            _require_metres(crs, crs.axis_info, "geocentric")
            kind, geod3, transformer, heights, operation = "geocentric", None, None, "geocentric", ""
            ell = Ellipsoid.of(crs)
        else:
            kind = _horizontal_kind(crs)
            geod = crs.geodetic_crs
            if geod is None:
                raise ResectError(f"crs: {label(crs)} has no geodetic datum; cannot place it on the earth",
                                  field="crs")
            geod3 = geod.to_3d()
            ell = Ellipsoid.of(geod3)
            transformer = _geometry_transformer(crs, geod3)
            operation = transformer.description
            if crs.is_compound:
                heights = "geoid"
                notes.append(("crs_heights_geoid", f"heights converted to ellipsoidal heights on "
                              f"{geod3.name} by PROJ: {operation}"))
            elif len(crs.axis_info) == 2:
                heights = "assumed ellipsoidal"
                axis = crs.axis_info[0]
                if kind == "projected" and axis.unit_conversion_factor != 1.0:
                    # PROJ would read the Z of a 2-D CRS in metres; a map in feet has heights in feet
                    z_factor, z_unit = float(axis.unit_conversion_factor), axis.unit_name
                notes.append(("crs_heights_ellipsoidal", f"{label(crs)} is 2-D: Z is taken as the "
                              f"ellipsoidal height on {geod3.name}, in {z_unit}s (give a compound CRS "
                              "for heights above a geoid)"))
            else:
                heights = "ellipsoidal"
        proto = cls(crs=crs, frame=frame, kind=kind, ellipsoid=ell, geodetic_crs=geod3,
                    origin_ecef=np.zeros(3), origin_geodetic=(0.0, 0.0, 0.0), heights=heights,
                    operation=operation, z_factor=z_factor, _to_geodetic=transformer)
        ecef = proto.to_ecef(ground, ids=ids)
        origin = ecef.mean(axis=0)
        lon0, lat0, h0 = ecef_to_geodetic(origin, ell)
        # WGS 84 from the input CRS made 3-D (a bound CRS's +towgs84 lives there; a 2-D source
        # would make PROJ pass the heights through a datum shift unchanged), except for a
        # compound CRS, whose heights are already ellipsoidal on its own geodetic CRS
        wgs_source = geod3 if crs.is_compound else _to_3d(crs)
        probe = ((lon0, lat0, h0) if crs.is_compound else
                 proto.from_ecef(origin[None])[0] if kind != "geocentric" else origin)
        to_wgs84, wgs_notes = _wgs84_transformer(wgs_source, tuple(float(v) for v in probe))
        notes.extend(wgs_notes)
        out = cls(crs=crs, frame=frame, kind=kind, ellipsoid=ell, geodetic_crs=geod3,
                  origin_ecef=origin, origin_geodetic=(float(lon0), float(lat0), float(h0)),
                  heights=heights, operation=operation, notes=tuple(notes), z_factor=z_factor,
                  _to_geodetic=transformer,
                  _to_wgs84=to_wgs84, _enu0=enu_matrix(lon0, lat0))
        if frame == "grid":
            out._check_grid_frame()
        return out

    def _check_grid_frame(self):
        if self.kind == "geographic":
            raise ResectError(f"frame 'grid': {label(self.crs)} is geographic (degrees), not a map grid; "
                              "use frame 'local'", field="frame")
        if self.kind == "projected":
            _require_metres(self.crs, self.crs.axis_info, "frame 'grid'")
            J = self._grid_jacobian(self.origin_ecef)
            if np.linalg.det(J[:2, :2]) <= 0:
                raise ResectError(f"frame 'grid': the axes of {label(self.crs)} are left-handed in "
                                  "easting-first order; use frame 'local'", field="frame")

    # ---------------------------------------------------------------- coordinate maps
    def to_geodetic(self, xyz, ids=None):
        """CRS coordinates (n, 3) → (lon°, lat°, ellipsoidal h) on the CRS's own datum."""
        xyz = np.atleast_2d(np.asarray(xyz, dtype=float))
        if self.kind == "geocentric":
            return ecef_to_geodetic(xyz, self.ellipsoid)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            lon, lat, h = self._to_geodetic.transform(xyz[:, 0], xyz[:, 1], xyz[:, 2] * self.z_factor)
        lon, lat, h = (np.asarray(v, dtype=float) for v in (lon, lat, h))
        self._check_finite(np.stack([lon, lat, h], -1), xyz, ids, self.crs, self.geodetic_crs)
        return lon, lat, h

    def from_geodetic(self, lon, lat, h):
        """The inverse of :meth:`to_geodetic` → (n, 3) CRS coordinates."""
        if self.kind == "geocentric":
            return geodetic_to_ecef(lon, lat, h, self.ellipsoid)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            x, y, z = self._to_geodetic.transform(np.asarray(lon, dtype=float), np.asarray(lat, dtype=float),
                                                  np.asarray(h, dtype=float),
                                                  direction=TransformDirection.INVERSE)
        out = np.stack([np.asarray(x, dtype=float), np.asarray(y, dtype=float),
                        np.asarray(z, dtype=float) / self.z_factor], -1)
        self._check_finite(out, np.stack(np.broadcast_arrays(lon, lat, h), -1), None,
                           self.geodetic_crs, self.crs)
        return out

    def to_ecef(self, xyz, ids=None) -> np.ndarray:
        xyz = np.asarray(xyz, dtype=float)
        if self.kind == "geocentric":
            return xyz.copy()
        lon, lat, h = self.to_geodetic(xyz.reshape(-1, 3), ids)
        return geodetic_to_ecef(lon, lat, h, self.ellipsoid).reshape(xyz.shape)

    def from_ecef(self, ecef) -> np.ndarray:
        ecef = np.asarray(ecef, dtype=float)
        if self.kind == "geocentric":
            return ecef.copy()
        lon, lat, h = ecef_to_geodetic(ecef.reshape(-1, 3), self.ellipsoid)
        return self.from_geodetic(lon, lat, h).reshape(ecef.shape)

    def to_local(self, xyz, ids=None) -> np.ndarray:
        """CRS → topocentric ENU at the origin (m)."""
        return (self.to_ecef(xyz, ids) - self.origin_ecef) @ self._enu0.T

    def from_local(self, enu) -> np.ndarray:
        return self.from_ecef(np.asarray(enu, dtype=float) @ self._enu0 + self.origin_ecef)

    def to_solve(self, xyz, ids=None) -> np.ndarray:
        """CRS coordinates → the solving frame (local ENU, or the CRS itself for ``grid``)."""
        if self.frame == "grid":
            return np.array(xyz, dtype=float)
        return self.to_local(xyz, ids)

    def from_solve(self, xyz) -> np.ndarray:
        if self.frame == "grid":
            return np.array(xyz, dtype=float)
        return self.from_local(xyz)

    def solve_to_ecef(self, xyz) -> np.ndarray:
        xyz = np.asarray(xyz, dtype=float)
        if self.frame == "grid":
            return self.to_ecef(xyz)
        return xyz @ self._enu0 + self.origin_ecef

    # ---------------------------------------------------------------- positions
    def jacobian_crs_from_solve(self, C_solve) -> np.ndarray:
        """∂(CRS coordinates)/∂(solving-frame coordinates) at C, 3×3, central differences."""
        if self.frame == "grid":
            return np.eye(3)
        C = np.asarray(C_solve, dtype=float).reshape(3)
        steps = C + _JACOBIAN_STEP * np.vstack([np.eye(3), -np.eye(3)])
        out = self.from_solve(steps)
        return ((out[:3] - out[3:]) / (2 * _JACOBIAN_STEP)).T

    def position_to_crs(self, C_solve, cov3_solve=None):
        """A position (3,) and optionally its 3×3 covariance, solving frame → input CRS.

        The covariance goes through the Jacobian of the transformation at C (first order; the
        maps are smooth at the scale of any σ a resection gives, see the Monte Carlo test).
        """
        C = np.asarray(C_solve, dtype=float).reshape(3)
        xyz = self.from_solve(C[None])[0]
        if cov3_solve is None:
            return xyz, None
        J = self.jacobian_crs_from_solve(C)
        return xyz, J @ np.asarray(cov3_solve, dtype=float) @ J.T

    def position_wgs84(self, C_solve):
        """(lat°, lon°, ellipsoidal h) on WGS 84, or None when PROJ cannot get there."""
        if self._to_wgs84 is None:
            return None
        C = np.asarray(C_solve, dtype=float).reshape(3)
        if self.crs.is_compound:
            src = np.array(ecef_to_geodetic(self.solve_to_ecef(C), self.ellipsoid), dtype=float)
        else:
            src = self.from_solve(C[None])[0]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            lon, lat, h = self._to_wgs84.transform(*src)
        if not np.all(np.isfinite([lon, lat, h])):
            return None
        return float(lat), float(lon), float(h)

    @property
    def enu_origin(self) -> dict:
        """The local frame's origin: lat/lon/h on the CRS's own datum and its ECEF coordinates."""
        lon, lat, h = self.origin_geodetic
        return {"lat": lat, "lon": lon, "h": h, "ecef": self.origin_ecef.tolist(),
                "datum": (self.geodetic_crs or self.crs).name}

    def geodetic_at(self, C_solve):
        """(lon°, lat°, h) of a solving-frame point on the CRS's own datum."""
        lon, lat, h = ecef_to_geodetic(self.solve_to_ecef(np.asarray(C_solve, dtype=float).reshape(3)),
                                       self.ellipsoid)
        return float(lon), float(lat), float(h)

    # ---------------------------------------------------------------- rotations
    def _grid_jacobian(self, ecef) -> np.ndarray:
        """∂(CRS x, y, z)/∂(e, n, u) at a point given in ECEF, with (e, n, u) ENU at that point."""
        lon, lat, _ = ecef_to_geodetic(ecef, self.ellipsoid)
        M = enu_matrix(lon, lat)  # rows e, n, u in ECEF
        pts = ecef + _GRID_STEP * np.vstack([M, -M])
        out = self.from_ecef(pts)
        return ((out[:3] - out[3:]) / (2 * _GRID_STEP)).T

    def grid_factors_at(self, C_solve):
        """(meridian convergence γ in rad, point scale factor k) of the CRS's grid at C.

        γ is the angle from true north to grid north, clockwise positive (PROJ's
        ``meridian_convergence``): the angle of the rotation closest to the horizontal
        Jacobian ∂(E, N)/∂(e, n), k = √det of it (CRS units per metre): the combined scale
        factor at C's height, the point scale factor on the ellipsoid (h = 0).  A geographic CRS has
        γ = 0 and k = NaN (its grid is in degrees); a geocentric CRS NaN for both.
        """
        if self.kind != "projected":
            return (0.0 if self.kind == "geographic" else float("nan")), float("nan")
        J = self._grid_jacobian(self.solve_to_ecef(np.asarray(C_solve, dtype=float).reshape(3)))
        a, b, c, d = J[0, 0], J[0, 1], J[1, 0], J[1, 1]
        return float(np.arctan2(c - b, a + d)), float(np.sqrt(abs(a * d - b * c)))

    def rotation_enu_to_grid_at(self, C_solve) -> np.ndarray:
        """ENU components at C → components along the CRS's axes at C (see module docstring)."""
        if self.kind == "geocentric":
            lon, lat, _ = self.geodetic_at(C_solve)
            return enu_matrix(lon, lat).T
        if self.kind == "geographic":
            return np.eye(3)
        return rotation_about_up(self.grid_factors_at(C_solve)[0])

    def rotation_solve_to_enu_at(self, C_solve) -> np.ndarray:
        """Solving-frame components → ENU at C: R_enu = this @ R."""
        if self.frame == "grid":
            return self.rotation_enu_to_grid_at(C_solve).T
        lon, lat, _ = self.geodetic_at(C_solve)
        return enu_matrix(lon, lat) @ self._enu0.T

    def rotation_solve_to_grid_at(self, C_solve) -> np.ndarray:
        """Solving-frame components → the CRS's axes at C: R_grid = this @ R."""
        if self.frame == "grid":
            return np.eye(3)
        return self.rotation_enu_to_grid_at(C_solve) @ self.rotation_solve_to_enu_at(C_solve)

    # ---------------------------------------------------------------- grid approximation
    def grid_approximation_error(self, ground, C_solve, R_solve, image_sigma=None) -> GridApproximation:
        """First-order effect of solving in the map grid instead of a Cartesian frame.

        ``ground`` (n, 3): the used points in the CRS; ``C_solve``, ``R_solve``: the pose in
        this frame; ``image_sigma`` (n, 2) optional image σ (equal weights otherwise).

        With F the map local ENU → CRS coordinates and G the rotation local → grid axes at the
        centre C, the "correct" grid answer is the rigid image T(x) = F(C) + G(x − C) of the
        true geometry: centre F(C), attitude G·R.  The grid solve instead sees the points at
        F(Pᵢ) = T(Pᵢ) + dᵢ — dᵢ holds the scale error, the earth's curvature (the ground drops
        s²/2R below the tangent plane at distance s) and the turning of grid north.  Linearising
        the collinearity equations (the same Jacobian as the adjustment: dq/dC = −Rᵀ,
        dq/dθ = Rᵀ[P − C]×, dx/dq ∝ (1, 0, −q_x/q_z)/q_z) and solving the least-squares problem
        for the pose change that absorbs dᵢ gives the centre and rotation shifts; the focal
        length only scales all rows alike and drops out.
        """
        P = np.asarray(ground, dtype=float).reshape(-1, 3)
        C_crs = self.from_solve(np.asarray(C_solve, dtype=float).reshape(1, 3))[0]
        C_loc = self.to_local(C_crs[None])[0]
        to_grid = self._local_to_grid_at(C_loc)
        Rg = self.rotation_solve_to_grid_at(C_solve) @ np.asarray(R_solve, dtype=float)  # G·R
        v = (self.to_local(P) - C_loc) @ to_grid.T  # the true rays, in grid axes
        d = P - (C_crs + v)  # F(Pᵢ) − T(Pᵢ)
        q = v @ Rg  # camera coordinates Rgᵀ v
        n = len(P)
        Jpi = np.zeros((n, 2, 3))
        Jpi[:, 0, 0] = Jpi[:, 1, 1] = 1.0 / q[:, 2]
        Jpi[:, 0, 2] = -q[:, 0] / q[:, 2] ** 2
        Jpi[:, 1, 2] = -q[:, 1] / q[:, 2] ** 2
        JR = Jpi @ Rg.T  # (n, 2, 3): ∂x/∂(ground displacement), up to −f
        A = np.concatenate([-JR, JR @ skew(v)], axis=2).reshape(2 * n, 6)
        b = -(JR @ d[:, :, None]).reshape(2 * n)
        if image_sigma is not None:
            w = 1.0 / np.asarray(image_sigma, dtype=float).reshape(2 * n)
            A, b = A * w[:, None], b * w
        delta = np.linalg.lstsq(A, b, rcond=None)[0]
        gamma, k = self.grid_factors_at(self.to_solve(C_crs[None])[0])
        return GridApproximation(deformation=d, centre_shift=delta[:3], rotation_shift=delta[3:],
                                 scale_factor=k, convergence=gamma)

    def _local_to_grid_at(self, C_loc) -> np.ndarray:
        lon, lat, _ = ecef_to_geodetic(np.asarray(C_loc) @ self._enu0 + self.origin_ecef, self.ellipsoid)
        C_solve = self.to_solve(self.from_local(np.asarray(C_loc)[None]))[0]
        return self.rotation_enu_to_grid_at(C_solve) @ enu_matrix(lon, lat) @ self._enu0.T

    # ---------------------------------------------------------------- attitude report
    def attitude(self, C_solve, R_solve, cov_theta_solve=None) -> dict:
        """The report's ``attitude`` section: R and angles relative to ENU at C and to the grid.

        Angles in degrees: ``angles`` ω-φ-κ (opk), ``angles_pok`` φ-ω-κ, ``yaw_pitch_roll``
        (ENU only, see :func:`yaw_pitch_roll`), each with its σ when a covariance of the
        small rotation θ (solving frame) is given.
        """
        lon, lat, h = self.geodetic_at(C_solve)
        M_enu = self.rotation_solve_to_enu_at(C_solve)
        M_grid = self.rotation_solve_to_grid_at(C_solve)
        R_enu, R_grid = M_enu @ R_solve, M_grid @ R_solve
        cov = None if cov_theta_solve is None else np.asarray(cov_theta_solve, dtype=float)
        gamma, k = self.grid_factors_at(C_solve)
        enu = {"frame": f"East-North-Up at the projection centre (lat {lat:.8f}°, lon {lon:.8f}° "
                        f"on {(self.geodetic_crs or self.crs).name})",
               "rotation_matrix": R_enu.tolist()}
        enu.update(_angle_blocks(R_enu, None if cov is None else M_enu @ cov @ M_enu.T))
        ypr = np.degrees(yaw_pitch_roll(R_enu))
        block = {"yaw": float(ypr[0] % 360.0), "pitch": float(ypr[1]), "roll": float(ypr[2]), "unit": "deg",
                 "convention": "aerospace Z-Y-X, body x = image top, y = image right, z = line of sight, "
                               "relative to North-East-Down; yaw clockwise from true north"}
        if cov is not None:
            J = yaw_pitch_roll_jacobian(R_enu) @ M_enu
            s = np.degrees(np.sqrt(np.abs(np.diag(J @ cov @ J.T))))
            block["std"] = {"yaw": float(s[0]), "pitch": float(s[1]), "roll": float(s[2])}
        enu["yaw_pitch_roll"] = block
        grid = {"frame": self._grid_frame_label(gamma), "rotation_matrix": R_grid.tolist(),
                "meridian_convergence_deg": float(np.degrees(gamma)) if np.isfinite(gamma) else None,
                "scale_factor": float(k) if np.isfinite(k) else None}
        grid.update(_angle_blocks(R_grid, None if cov is None else M_grid @ cov @ M_grid.T))
        return {"enu": enu, "grid": grid}

    def _grid_frame_label(self, gamma) -> str:
        if self.kind == "geocentric":
            return f"the geocentric X, Y, Z axes of {label(self.crs)}"
        if self.kind == "geographic":
            return f"east, north, up at the centre (the axes of {label(self.crs)}; no convergence)"
        return (f"grid east, grid north, up of {label(self.crs)} at the projection centre "
                f"(meridian convergence {np.degrees(gamma):.6f}° applied)")

    def express(self, result, points):
        """A :class:`~.results.Resection` solved in this frame, carried to the input CRS.

        ``points``: the control as given (in the CRS), for the grid approximation.
        ``position`` in the CRS (easting/longitude first), ``rotation`` relative to the CRS's
        grid at the centre, ``covariance`` through the Jacobian of the map (position block)
        and the grid rotation (θ block); the pyramid seed and the alternatives likewise.
        ``extras`` gains the report's ``crs``, ``frame``, ``position_wgs84``, ``enu_origin``,
        ``attitude``, ``position_std_enu`` (m along E, N, U at the centre), ``crs_frame`` and,
        for ``grid``, ``grid_approximation``; ``warnings`` the frame's notes.
        """
        return _express(self, result, points)

    @property
    def axis_units(self) -> Tuple[str, str, str]:
        """The units of X, Y, Z as given (easting/longitude first): ``degree``, ``metre``, …"""
        axes = list(self.crs.sub_crs_list[0].axis_info if self.crs.is_compound else self.crs.axis_info)
        if self.kind == "geographic":  # latitude is listed first by EPSG:4326 and kin
            axes.sort(key=lambda a: a.direction.lower() not in ("east", "west"))
        units = [a.unit_name for a in axes[:2]]
        if self.crs.is_compound:
            z = self.crs.sub_crs_list[1].axis_info[0].unit_name
        elif len(self.crs.axis_info) == 3:
            z = self.crs.axis_info[2].unit_name
        else:  # the ellipsoidal height a 2-D CRS's Z is taken as: metres, or the map grid's unit
            z = units[0] if self.z_factor != 1.0 else "metre"
        return units[0], units[1], z

    def to_dict(self) -> dict:
        """The report's ``crs_frame``: the CRS's kind, its axis units, the heights, PROJ's operation."""
        return {"frame": self.frame, "kind": self.kind, "axis_units": list(self.axis_units),
                "heights": self.heights, "operation": self.operation or None}

    # ---------------------------------------------------------------- helpers
    @staticmethod
    def _check_finite(out, inp, ids, src: CRS, dst: CRS):
        bad = np.flatnonzero(~np.all(np.isfinite(out), axis=-1))
        if bad.size:
            k = int(bad[0])
            where = f"point {ids[k]}" if ids is not None else "a point"
            raise ResectError(f"{where}: PROJ cannot transform ({', '.join(f'{v:.10g}' for v in inp[k])}) "
                              f"from {label(src)} to {label(dst)} (outside the CRS's area, or a grid "
                              "it needs is missing)", point=ids[k] if ids is not None else None,
                              field="X", code="crs_transform")


# ------------------------------------------------------------------------- the solve hook
def solve_in_frame(solve_cartesian, points, camera, crs, frame: str = "local", **options):
    """Run ``solve_cartesian(points, camera, **options)`` in the frame of ``crs`` and map back.

    The ground goes into the solving frame, the core solves there with all its machinery,
    and :meth:`GroundFrame.express` carries the result to the input CRS.
    """
    gf = GroundFrame.build(crs, points.ground, frame, ids=points.ids)
    inner = replace(points, ground=gf.to_solve(points.ground, ids=points.ids))
    if points.ground_sigma is not None and gf.kind == "geocentric" and gf.frame == "local":
        # sX, sY, sZ of a geocentric CRS lie along ECEF X, Y, Z: carried to the local axes (the
        # weighting takes one σ per axis, so their correlations are dropped).  For map and
        # geographic CRSs they lie along east, north, up already, to within the convergence.
        inner = replace(inner, ground_sigma=np.sqrt(points.ground_sigma**2 @ (gf._enu0**2).T))
    return gf.express(solve_cartesian(inner, camera, **options), points)


def _express_pose(gf, C, R, cov):
    """(C, R, cov 6×6) solving frame → input CRS / grid axes, block by block (NaN blocks stay put)."""
    C_crs = gf.from_solve(np.asarray(C, dtype=float)[None])[0]
    J = gf.jacobian_crs_from_solve(C)
    G = gf.rotation_solve_to_grid_at(C)
    out = np.full((6, 6), np.nan) if cov is None else np.array(cov, dtype=float)
    if cov is not None:
        B = (J, G)
        for i in range(2):
            for j in range(2):
                blk = np.asarray(cov, dtype=float)[3 * i:3 * i + 3, 3 * j:3 * j + 3]
                out[3 * i:3 * i + 3, 3 * j:3 * j + 3] = B[i] @ blk @ B[j].T
    return C_crs, G @ np.asarray(R, dtype=float), out


def _express(gf: GroundFrame, result, points):
    C, R, cov = np.asarray(result.position, dtype=float), np.asarray(result.rotation), result.covariance
    C_crs, R_grid, cov_crs = _express_pose(gf, C, R, cov)
    notes = [Note(code, message) for code, message in gf.notes]
    extras = {"crs": describe(gf.crs), "frame": gf.frame}
    wgs = gf.position_wgs84(C)
    extras["position_wgs84"] = None if wgs is None else {"lat": wgs[0], "lon": wgs[1], "h": wgs[2]}
    extras["enu_origin"] = gf.enu_origin
    finite_rot = cov is not None and np.all(np.isfinite(np.asarray(cov)[3:, 3:]))
    extras["attitude"] = gf.attitude(C, R, np.asarray(cov)[3:, 3:] if finite_rot else None)
    M = gf.rotation_solve_to_enu_at(C)
    cov_enu = M @ np.asarray(cov, dtype=float)[:3, :3] @ M.T if cov is not None else np.full((3, 3), np.nan)
    extras["position_std_enu"] = np.sqrt(np.abs(np.diag(cov_enu)))  # metres along E, N, U at the centre
    extras["crs_frame"] = gf.to_dict()
    if gf.frame == "grid":
        row = {pid: k for k, pid in enumerate(points.ids)}  # the result may hold fewer points (robust)
        used = [row[pid] for pid, u in zip(result.ids, result.used) if u]
        ga = gf.grid_approximation_error(points.ground[used], C, R)
        extras["grid_approximation"] = ga.to_dict()
        if cov is not None and ga.exceeds(cov):
            dC, dth = ga.centre_shift, ga.rotation_shift
            notes.append(Note("grid_approximation", (
                f"solving in the map grid of {label(gf.crs)} shifts the centre by "
                f"({dC[0]:.3f}, {dC[1]:.3f}, {dC[2]:.3f}) m and the attitude by "
                f"{1e3 * np.linalg.norm(dth):.3f} mrad (scale error, turning grid north, earth curvature: "
                f"up to {ga.max_deformation:.2f} m of deformation over the block), more than the result's "
                "own σ; solve in frame 'local'")))
    pyr = result.pyramid
    if pyr is not None:
        Cp, Rp, covp = _express_pose(gf, pyr.position, pyr.rotation,
                                     np.pad(np.diag(np.asarray(pyr.position_std, dtype=float) ** 2),
                                            ((0, 3), (0, 3))))
        pyr = replace(pyr, position=Cp, rotation=Rp, position_std=np.sqrt(np.abs(np.diag(covp)[:3])))
    alternatives = []
    for Ra, Ca in result.alternatives:
        Ca_crs, Ra_grid, _ = _express_pose(gf, Ca, Ra, None)
        alternatives.append((Ra_grid, Ca_crs))
    return replace(result, position=C_crs, rotation=R_grid, covariance=cov_crs, pyramid=pyr,
                   alternatives=tuple(alternatives), warnings=tuple(result.warnings) + tuple(notes),
                   extras={**result.extras, **extras})


def _angle_blocks(R, cov_theta) -> dict:
    out = {}
    for key, conv in (("angles", "opk"), ("angles_pok", "pok")):
        names = angle_names(conv)
        a = np.degrees(angles_from_matrix(R, conv))
        block = {"convention": conv, "unit": "deg", **{n: float(x) for n, x in zip(names, a)}}
        if cov_theta is not None:
            J = angle_jacobian(R, conv)
            s = np.degrees(np.sqrt(np.abs(np.diag(J @ cov_theta @ J.T))))
            block["std"] = {n: float(x) for n, x in zip(names, s)}
        out[key] = block
    return out


def _horizontal_kind(crs: CRS) -> str:
    horizontal = crs.sub_crs_list[0] if crs.is_compound else crs
    if horizontal.is_projected:
        return "projected"
    if horizontal.is_geographic:
        return "geographic"
    raise ResectError(f"crs: {label(crs)} is of type {crs.type_name}; ground control needs a geographic, "
                      "projected, compound or geocentric CRS", field="crs")


def _require_metres(crs: CRS, axes, what: str):
    bad = [a for a in axes if a.unit_name and a.unit_conversion_factor != 1.0]
    if crs.is_compound:
        bad += [a for a in crs.sub_crs_list[1].axis_info if a.unit_conversion_factor != 1.0]
    if bad:
        raise ResectError(f"{what}: {label(crs)} has axes in {bad[0].unit_name}; solving in them needs "
                          "metres (use frame 'local')", field="frame")


def _geometry_transformer(crs: CRS, geod3: CRS) -> Transformer:
    """The operation CRS → its own geographic 3-D CRS: a conversion, plus a geoid model for
    gravity-related heights.  Ballpark operations (which treat such heights as ellipsoidal) and
    operations whose grids PROJ lacks are refused with a message naming the grid or the CRSs."""
    src, dst = label(crs), label(geod3)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pyproj warns about missing grids; we say it better
            group = TransformerGroup(crs, geod3, always_xy=True, allow_ballpark=False)
    except ProjError as exc:
        raise ResectError(f"crs: PROJ cannot transform {src} to {dst} ({_first_line(exc)})",
                          field="crs", code="crs_transform") from None
    usable = [t for t in group.transformers if "ballpark" not in t.description.lower()]
    if usable:
        return usable[0]
    grids = []
    for op in group.unavailable_operations:
        for g in op.grids:
            if not g.available and g.short_name not in grids:
                grids.append(g.short_name)
    vertical = crs.sub_crs_list[1].name if crs.is_compound else None
    if grids:
        what = f"the heights ({vertical}) need" if vertical else "it needs"
        raise ResectError(f"crs: {src}: {what} the grid {' or '.join(grids)}, which PROJ does not have "
                          "(no network here); install it in a PROJ data directory, or give the control "
                          "with ellipsoidal heights", field="crs", code="crs_grid_missing")
    if vertical:
        raise ResectError(f"crs: PROJ knows no transformation from {src} to {dst}: nothing converts "
                          f"'{vertical}' heights to ellipsoidal heights (PROJ would only treat them as "
                          "ellipsoidal); give ellipsoidal heights, or the horizontal CRS alone to take "
                          "Z as ellipsoidal", field="crs", code="crs_transform")
    raise ResectError(f"crs: PROJ cannot transform {src} to {dst}", field="crs", code="crs_transform")


def _wgs84_transformer(src: CRS, probe_point):
    """src → WGS 84 (3-D) for the reported position; (None, notes) when PROJ cannot.

    A datum transformation whose grid is missing gives inf at ``probe_point`` (a point of the
    block in ``src``); then the ballpark one is used, and a note says so."""
    notes = []
    dst = CRS.from_user_input(WGS84_3D)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            strict = Transformer.from_crs(src, dst, always_xy=True, allow_ballpark=False)
            probe = strict.transform(*probe_point)
        if np.all(np.isfinite(probe)):
            return strict, notes
    except ProjError:
        pass
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loose = Transformer.from_crs(src, dst, always_xy=True)
    except ProjError as exc:
        notes.append(("crs_no_wgs84", f"PROJ cannot transform {label(src)} to {label(dst)} "
                      f"({_first_line(exc)}): position_wgs84 is null"))
        return None, notes
    notes.append(("crs_wgs84_ballpark", f"PROJ knows no datum transformation from {label(src)} to WGS 84: "
                  "position_wgs84 takes the two datums as coinciding (a ballpark value: decimetres "
                  "to metres off, depending on the datum)"))
    return loose, notes


def _to_3d(crs: CRS) -> CRS:
    try:
        return crs.to_3d()
    except Exception:  # noqa: BLE001 - pyproj raises various errors for CRSs it cannot extend
        return crs


def _first_line(exc: Exception) -> str:
    text = " ".join(str(exc).split())
    return text[:200]


__all__ = ["FRAMES", "Ellipsoid", "GridApproximation", "GroundFrame", "ecef_to_geodetic", "enu_matrix",
           "geodetic_to_ecef", "matrix_from_yaw_pitch_roll", "rotation_about_up", "solve_in_frame",
           "yaw_pitch_roll", "yaw_pitch_roll_jacobian"]
