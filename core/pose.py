"""A solved pose made ready for use: the camera, its centre and attitude in a Cartesian frame.

A :class:`~.results.Resection` (or its report JSON) states the pose in the control's CRS: the
centre in CRS coordinates, R relative to the CRS's grid axes *at the centre*.  Rays are only
straight in a Cartesian frame, so projecting, intersecting with a DEM and orthorectifying all
work in the pose's **working frame** W:

``local`` (a CRS and the default solving frame)
    East-North-Up at the report's ``enu_origin`` (the control's geocentric centroid): the very
    frame the solve ran in (:mod:`.ground_frame`), so the pose there is the adjustment's own.
    R comes from the report's ``attitude.enu.rotation_matrix`` (R relative to ENU at the
    centre) when it has one, else from the grid rotation at the centre.
``grid`` (a CRS, solved in its map grid) and ``cartesian`` (no CRS)
    The control's own coordinates, as the solve used them.

The covariance over [Xs, Ys, Zs, θx, θy, θz] is carried to W as well (θ a small rotation on
the ground side, R' = exp([θ]×)·R, see :class:`~.results.Resection`): the position block
through the inverse Jacobian of W → CRS at the centre, the θ block through the rotation of W
onto the grid.  A report's covariance is over the angles of its convention and unit and goes
through the inverse angle Jacobian (:func:`~.rotation.angle_jacobian`) first.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Optional, Tuple

import numpy as np

from .camera import Camera
from .errors import ResectError
from .geodesy import ecef_to_geodetic, enu_matrix, geodetic_to_ecef
from .ground_frame import GroundFrame
from .i18n import N_
from .rotation import angle_jacobian, angle_names, from_unit

WORKING_FRAMES = ("cartesian", "local", "grid")


@dataclass(frozen=True)
class Pose:
    """A pose in its Cartesian working frame W (module docstring).

    ``position`` C and ``rotation`` R are in W: (P − C) = λ·R·(x − x0, y − y0, −f) for a
    ground point P in W.  ``covariance`` is 6×6 over [C, θ] in W (NaN where the solve had no
    redundancy).  ``ground_frame`` maps the control's CRS to W (None for a cartesian pose,
    whose W is the control's coordinates).  Build one with :meth:`of`.
    """

    camera: Camera
    position: np.ndarray
    rotation: np.ndarray
    covariance: np.ndarray
    frame: str
    ground_frame: Optional[GroundFrame] = None
    label: str = ""
    notes: Tuple[Tuple[str, str], ...] = field(default=(), compare=False)
    reference: Optional[np.ndarray] = field(default=None, compare=False)  # control centroid, CRS

    # ------------------------------------------------------------------ construction
    @classmethod
    def of(cls, source) -> Pose:
        """A pose from a :class:`Pose`, a :class:`~.results.Resection`, a report dict or the
        path of a report JSON (``resect solve --format json``).

        Raises
        ------
        ResectError
            A report that :func:`~.metadata.orientation.from_report` refuses (the message
            names the field), or a CRS the frame code cannot use.
        """
        if isinstance(source, Pose):
            return source
        if hasattr(source, "rotation") and hasattr(source, "covariance") and hasattr(source, "camera"):
            return cls.from_resection(source)
        return cls.from_report(source)

    @classmethod
    def from_resection(cls, result, label: str = "") -> Pose:
        """The pose of a :class:`~.results.Resection` (as :func:`~.solver.solve` returns it)."""
        extras = dict(getattr(result, "extras", {}) or {})
        crs = extras.get("crs")
        frame = extras.get("frame") or ("cartesian" if crs is None else "local")
        wkt = crs.get("wkt") if isinstance(crs, dict) else crs
        att = ((extras.get("attitude") or {}).get("enu") or {}).get("rotation_matrix")
        cov = np.asarray(result.covariance, dtype=float)
        return _build(result.camera, np.asarray(result.position, dtype=float),
                      np.asarray(result.rotation, dtype=float), cov, frame, wkt,
                      extras.get("enu_origin"), None if att is None else np.asarray(att, dtype=float), label)

    @classmethod
    def from_report(cls, report, source: Optional[str] = None) -> Pose:
        """The pose of a report (dict or JSON path), checked by ``from_report``."""
        from .metadata.orientation import from_report

        eo = from_report(report, source)
        cov = np.full((6, 6), np.nan)
        if eo.covariance is not None:
            cov = _theta_covariance(np.array(eo.covariance, dtype=float), eo.parameters, eo.R,
                                    eo.convention, eo.unit)
        origin = None
        if eo.enu_origin is not None:
            lat, lon, h = eo.enu_origin
            origin = {"lat": lat, "lon": lon, "h": h,
                      "ecef": None if eo.enu_origin_ecef is None else list(eo.enu_origin_ecef)}
        frame = eo.frame or "local"
        return _build(eo.camera_object(), np.array(eo.position, dtype=float), eo.R, cov, frame,
                      eo.crs_wkt if eo.has_crs else None, origin, eo.R_enu, eo.label or "")

    # ------------------------------------------------------------------ coordinates
    @property
    def crs(self):
        """The control's :class:`pyproj.CRS`, or None for a cartesian pose."""
        return None if self.ground_frame is None else self.ground_frame.crs

    @property
    def position_crs(self) -> np.ndarray:
        """The projection centre in the control's CRS (easting/longitude first)."""
        return self.from_work(self.position[None])[0]

    def to_work(self, xyz, ids=None) -> np.ndarray:
        """(…, 3) points in the control's CRS → W (exact, through PROJ where there is a CRS)."""
        xyz = np.asarray(xyz, dtype=float)
        if self.ground_frame is None or self.frame == "grid":
            return xyz.copy()
        return self.ground_frame.to_solve(xyz.reshape(-1, 3), ids=ids).reshape(xyz.shape)

    def from_work(self, w) -> np.ndarray:
        """(…, 3) points in W → the control's CRS."""
        w = np.asarray(w, dtype=float)
        if self.ground_frame is None or self.frame == "grid":
            return w.copy()
        return self.ground_frame.from_solve(w.reshape(-1, 3)).reshape(w.shape)

    def enu_rotation(self, w) -> np.ndarray:
        """(…, 3, 3) rotations of W components onto East, North, Up at the points ``w`` (W).

        Identity for cartesian and grid poses (their W axes are the control's own axes).
        """
        w = np.asarray(w, dtype=float)
        if self.ground_frame is None or self.frame == "grid":
            return np.broadcast_to(np.eye(3), w.shape[:-1] + (3, 3))
        gf = self.ground_frame
        lon, lat, _ = ecef_to_geodetic(gf.solve_to_ecef(w), gf.ellipsoid)
        return enu_matrix(lon, lat) @ gf._enu0.T

    def with_covariance(self, covariance) -> Pose:
        """The same pose with another 6×6 covariance over [C, θ] in W."""
        return replace(self, covariance=np.asarray(covariance, dtype=float))


# ---------------------------------------------------------------------------- helpers
def _build(camera, C_crs, R_crs, cov_crs, frame, crs_wkt, origin, R_enu, label) -> Pose:
    if frame not in WORKING_FRAMES:
        raise ResectError(N_("pose: unknown frame {frame!r} (use one of {values})").format(
                              frame=frame, values=', '.join(WORKING_FRAMES)),
                          field="frame")
    if crs_wkt is None or frame == "cartesian":
        return Pose(camera, C_crs, R_crs, cov_crs, "cartesian", None, label)
    gf = GroundFrame.build(crs_wkt, C_crs[None], "grid" if frame == "grid" else "local")
    notes = tuple(gf.notes)
    reference = None
    if origin is not None:
        # the report's ENU origin is the control's geocentric centroid: its CRS coordinates
        # give the control's mean height (below it by the earth's curvature over the block)
        gf_origin = _with_origin(gf, origin)
        reference = gf_origin.from_ecef(gf_origin.origin_ecef[None])[0]
        if frame == "local":
            gf = gf_origin
    if frame == "grid":
        return Pose(camera, C_crs, R_crs, cov_crs, "grid", gf, label, notes, reference)
    C = gf.to_solve(C_crs[None])[0]
    if R_enu is not None:
        R = gf.rotation_solve_to_enu_at(C).T @ R_enu
    else:
        R = gf.rotation_solve_to_grid_at(C).T @ R_crs
    # covariance: CRS position / grid θ → W (the inverse of crs_solve's expression)
    T = np.zeros((6, 6))
    T[:3, :3] = np.linalg.inv(gf.jacobian_crs_from_solve(C))
    T[3:, 3:] = gf.rotation_solve_to_grid_at(C).T
    cov = _transform_blocks(cov_crs, T)
    return Pose(camera, C, R, cov, "local", gf, label, notes, reference)


def _with_origin(gf: GroundFrame, origin: dict) -> GroundFrame:
    """The ground frame re-centred on the report's ENU origin (the solve's own frame)."""
    ecef = origin.get("ecef")
    if ecef is not None:
        ecef = np.asarray(ecef, dtype=float)
        lon, lat, h = (float(v) for v in ecef_to_geodetic(ecef, gf.ellipsoid))
    else:
        lon, lat, h = float(origin["lon"]), float(origin["lat"]), float(origin["h"])
        ecef = geodetic_to_ecef(lon, lat, h, gf.ellipsoid)
    return replace(gf, origin_ecef=ecef, origin_geodetic=(lon, lat, h), _enu0=enu_matrix(lon, lat))


def _transform_blocks(cov, T) -> np.ndarray:
    """T·cov·Tᵀ for a block-diagonal T, keeping NaN blocks (no redundancy) from spreading."""
    cov = np.asarray(cov, dtype=float)
    out = np.full((6, 6), np.nan)
    for i in range(2):
        for j in range(2):
            blk = cov[3 * i:3 * i + 3, 3 * j:3 * j + 3]
            if np.all(np.isfinite(blk)):
                out[3 * i:3 * i + 3, 3 * j:3 * j + 3] = (T[3 * i:3 * i + 3, 3 * i:3 * i + 3] @ blk
                                                       @ T[3 * j:3 * j + 3, 3 * j:3 * j + 3].T)
    return out


def _theta_covariance(cov, parameters, R, convention, unit) -> np.ndarray:
    """A report's covariance over [Xs, Ys, Zs, angles in ``unit``] → over [Xs, Ys, Zs, θ].

    The report holds T·Σ·Tᵀ with T = diag(I, s·J), J = ∂angles/∂θ (rad) and s the unit's scale
    per radian; so Σ = T⁻¹·cov·T⁻ᵀ.  Parameters are reordered to the pose's order first.
    """
    names = ("Xs", "Ys", "Zs") + angle_names(convention)
    if parameters is not None and tuple(parameters) != names:
        try:
            idx = [list(parameters).index(n) for n in names]
        except ValueError:
            return np.full((6, 6), np.nan)
        cov = cov[np.ix_(idx, idx)]
    scale = float(from_unit(1.0, unit))  # radians per unit
    Ti = np.eye(6)
    with np.errstate(invalid="ignore", divide="ignore"):
        J = angle_jacobian(R, convention)
        if not np.all(np.isfinite(J)):
            return np.full((6, 6), np.nan)
        Ti[3:, 3:] = np.linalg.inv(J) * scale
    return _transform_blocks(cov, Ti)


__all__ = ["WORKING_FRAMES", "Pose"]
