"""The ground frame: control in any CRS, carried to the Cartesian frame the solve runs in.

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
    ``position_wgs84``.  The ellipsoid ↔ ECEF step is :mod:`.geodesy`'s closed form, not PROJ's
    geocentric conversion (whose inverse is good to about a micrometre only).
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

Rotations: R maps image vectors to directions in the solving frame.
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
from dataclasses import dataclass, field
from typing import Optional, Sequence, Tuple

import numpy as np
from pyproj import CRS, Transformer
from pyproj.enums import TransformDirection

from .crs import (
    check_ranges,
    ellipsoid_of,
    geometry_transformer,
    horizontal_kind,
    label,
    parse_crs,
    require_metres,
    to_3d,
    wgs84_transformer,
)
from .errors import ResectError
from .geodesy import Ellipsoid, ecef_to_geodetic, enu_matrix, geodetic_to_ecef, rotation_about_up
from .i18n import N_
from .rotation import skew

FRAMES = ("local", "grid")
_JACOBIAN_STEP = 1.0  # m, central differences of the CRS ↔ solving-frame maps (exact to ~1e-14 rel.)
_GRID_STEP = 10.0  # m, central differences for the grid's convergence and scale at a point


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
    :func:`~.crs_solve.express` carries a result solved in the frame back to the CRS.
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
        """The ground frame for control points given in ``crs``.

        Parameters
        ----------
        crs : int, str, os.PathLike or pyproj.CRS
            The control's CRS: anything :func:`~.crs.parse_crs` reads (EPSG code, WKT, PROJ
            string, PROJJSON, a ``.prj`` file).
        ground : array_like, shape (n, 3)
            The control's coordinates in ``crs``, easting/longitude first; Z as the module
            docstring says.  Their geocentric centroid is the origin of the local frame.
        frame : {"local", "grid"}, optional
            The frame the solve runs in (module docstring); default ``local``.
        ids : sequence of str, optional
            The points' names, for messages; default "1", "2", ….

        Returns
        -------
        GroundFrame

        Raises
        ------
        ResectError
            An unknown frame; no points; coordinates the CRS cannot hold (a latitude beyond
            ±90°, metres declared degrees, degrees declared a map grid: :func:`~.crs.check_ranges`);
            a CRS that is not geographic, projected, compound or geocentric, or has no datum;
            heights PROJ cannot convert here (a missing geoid grid, no known transformation); a
            point PROJ cannot transform; ``grid`` with a CRS that is not a map grid in metres with
            right-handed axes.

        Examples
        --------
        Two points 1.4 km apart in UTM zone 32, carried to East-North-Up at their centroid
        (grid north is turned 1.9° from true north there, the grid's scale is 0.9996):

        >>> import numpy as np
        >>> ground = [[686000.0, 5352000.0, 400.0], [687000.0, 5353000.0, 420.0]]
        >>> gf = GroundFrame.build("EPSG:32632", ground)
        >>> gf.kind, gf.frame, [code for code, _ in gf.notes]
        ('projected', 'local', ['crs_heights_ellipsoidal'])
        >>> np.round(gf.to_solve(ground), 1).tolist()
        [[-516.1, -483.4, -10.0], [516.1, 483.4, 10.0]]
        """
        if frame not in FRAMES:
            raise ResectError(N_("frame: unknown value {value!r} (use one of {choices})").format(
                value=frame, choices=", ".join(FRAMES)), field="frame")
        crs = parse_crs(crs)
        ground = np.asarray(ground, dtype=float).reshape(-1, 3)
        if len(ground) == 0:
            raise ResectError(N_("control points: no ground coordinates to place in a CRS"), field="X")
        ids = list(ids) if ids is not None else [str(k + 1) for k in range(len(ground))]
        check_ranges(crs, ground, ids)  # degrees beyond ±90°, metres declared degrees, …
        notes = []
        z_factor, z_unit = 1.0, "metre"
        if crs.is_geocentric:
            require_metres(crs, crs.axis_info, "geocentric")
            kind, geod3, transformer, heights, operation = "geocentric", None, None, "geocentric", ""
            ell = ellipsoid_of(crs)
        else:
            kind = horizontal_kind(crs)
            geod = crs.geodetic_crs
            if geod is None:
                raise ResectError(N_("crs: {crs} has no geodetic datum; cannot place it on the earth").format(
                    crs=label(crs)), field="crs")
            geod3 = geod.to_3d()
            ell = ellipsoid_of(geod3)
            transformer = geometry_transformer(crs, geod3)
            operation = transformer.description
            if crs.is_compound:
                heights = "geoid"
                notes.append(("crs_heights_geoid", N_(
                    "heights converted to ellipsoidal heights on {datum} by PROJ: {operation}").format(
                    datum=geod3.name, operation=operation)))
            elif len(crs.axis_info) == 2:
                heights = "assumed ellipsoidal"
                axis = crs.axis_info[0]
                if kind == "projected" and axis.unit_conversion_factor != 1.0:
                    # PROJ would read the Z of a 2-D CRS in metres; a map in feet has heights in feet
                    z_factor, z_unit = float(axis.unit_conversion_factor), axis.unit_name
                notes.append(("crs_heights_ellipsoidal", N_(
                    "{crs} is 2-D: Z is taken as the ellipsoidal height on {datum}, in {unit}s (give a "
                    "compound CRS for heights above a geoid)").format(crs=label(crs), datum=geod3.name,
                                                                       unit=z_unit)))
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
        wgs_source = geod3 if crs.is_compound else to_3d(crs)
        probe = ((lon0, lat0, h0) if crs.is_compound else
                 proto.from_ecef(origin[None])[0] if kind != "geocentric" else origin)
        to_wgs84, wgs_notes = wgs84_transformer(wgs_source, tuple(float(v) for v in probe))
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
            raise ResectError(N_("frame 'grid': {crs} is geographic (degrees), not a map grid; use frame "
                                 "'local'").format(crs=label(self.crs)), field="frame")
        if self.kind == "projected":
            require_metres(self.crs, self.crs.axis_info, "frame 'grid'")
            J = self._grid_jacobian(self.origin_ecef)
            if np.linalg.det(J[:2, :2]) <= 0:
                raise ResectError(N_("frame 'grid': the axes of {crs} are left-handed in easting-first "
                                     "order; use frame 'local'").format(crs=label(self.crs)), field="frame")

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

    # ---------------------------------------------------------------- description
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
            template = (N_("point {id}: PROJ cannot transform ({values}) from {source} to {target} (outside "
                           "the CRS's area, or a grid it needs is missing)") if ids is not None else
                        N_("a point: PROJ cannot transform ({values}) from {source} to {target} (outside "
                           "the CRS's area, or a grid it needs is missing)"))
            raise ResectError(template.format(id=ids[k] if ids is not None else None,
                                              values=", ".join(f"{v:.10g}" for v in inp[k]),
                                              source=label(src), target=label(dst)),
                              point=ids[k] if ids is not None else None, field="X", code="crs_transform")



__all__ = ["FRAMES", "GridApproximation", "GroundFrame"]
