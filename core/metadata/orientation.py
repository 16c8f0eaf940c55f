"""The exterior orientation carried by the metadata: a checked, immutable view of a report.

:func:`from_report` reads the report JSON of ``resect solve`` (with its CRS keys) and
refuses missing or wrong fields with a one-line :class:`ResectError` naming the field.
Everything the metadata writers derive (Pix4D angles, their σ, horizontal accuracies) is
computed here from the matrices, never taken from precomputed values in the report.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ..camera import Camera
from ..errors import ResectError
from ..i18n import N_
from ..rotation import (
    CONVENTIONS,
    UNITS,
    angle_jacobian,
    angle_names,
    angles_from_matrix,
    from_unit,
    to_unit,
)
from . import angles as ang

FRAMES = ("cartesian", "local", "grid")
_CAMERA_KEYS = ("focal_length", "principal_point", "pixel_size", "width", "height", "distortion", "name",
                "principal_point_origin")


@dataclass(frozen=True)
class ExteriorOrientation:
    """One image's solved orientation, exactly as the report gives it (floats untouched)."""

    position: Tuple[float, float, float]
    rotation: Tuple[Tuple[float, ...], ...]           # the report's R, image vectors → ground (grid)
    convention: str
    unit: str
    angles: Tuple[float, float, float]                # in angle_names(convention) order, ``unit``
    camera: dict                                      # Camera.to_dict() of the report's camera
    method: str
    n_points: int
    n_used: Optional[int] = None
    converged: Optional[bool] = None
    position_std: Optional[Tuple[float, float, float]] = None
    position_std_enu: Optional[Tuple[float, float, float]] = None   # metres along E, N, U
    angles_std: Optional[Tuple[float, float, float]] = None
    sigma0: Optional[float] = None
    parameters: Optional[Tuple[str, ...]] = None
    covariance: Optional[Tuple[Tuple[float, ...], ...]] = None
    correlation: Optional[Tuple[Tuple[float, ...], ...]] = None
    crs_wkt: Optional[str] = None
    crs_epsg: Optional[int] = None
    crs_name: Optional[str] = None
    frame: Optional[str] = None
    wgs84: Optional[Tuple[float, float, float]] = None       # lat, lon, ellipsoidal h
    enu_origin: Optional[Tuple[float, float, float]] = None  # lat, lon, h
    enu_origin_ecef: Optional[Tuple[float, float, float]] = None
    enu_origin_datum: Optional[str] = None
    rotation_enu: Optional[Tuple[Tuple[float, ...], ...]] = None
    resect_version: Optional[str] = None
    label: Optional[str] = None                              # image name for exports

    # -- derived -------------------------------------------------------------------------
    @property
    def angle_names(self):
        return angle_names(self.convention)

    @property
    def has_crs(self) -> bool:
        return self.crs_wkt is not None and self.frame != "cartesian"

    @property
    def R(self) -> np.ndarray:
        return np.array(self.rotation, dtype=float)

    @property
    def R_enu(self) -> Optional[np.ndarray]:
        return None if self.rotation_enu is None else np.array(self.rotation_enu, dtype=float)

    def camera_object(self) -> Camera:
        return Camera.from_dict(self.camera, source="report camera")

    def angles_cov_rad(self) -> Optional[np.ndarray]:
        """3×3 covariance of the report's angles in rad², from angles_std and the correlations."""
        if self.angles_std is None:
            return None
        s = from_unit(np.array(self.angles_std), self.unit)
        rho = np.eye(3)
        if self.correlation is not None and self.parameters is not None:
            idx = [self.parameters.index(n) for n in self.angle_names if n in self.parameters]
            if len(idx) == 3:
                rho = np.array(self.correlation, dtype=float)[np.ix_(idx, idx)]
        return rho * np.outer(s, s)

    def theta_cov_enu(self) -> Optional[np.ndarray]:
        """Covariance of the global small rotation θ in the ENU frame (rad²).

        dα = J·dθ_grid (rotation.angle_jacobian), so C_θ = J⁻¹·C_α·J⁻ᵀ; R_enu = M·R_grid with
        M = R_enu·R_gridᵀ turns a grid increment into the ENU one: θ_enu = M·θ_grid.
        """
        C = self.angles_cov_rad()
        if C is None or self.R_enu is None:
            return None
        J = angle_jacobian(self.R, self.convention)
        try:
            Ji = np.linalg.inv(J)
        except np.linalg.LinAlgError:
            return None
        M = self.R_enu @ self.R.T
        C_theta = Ji @ C @ Ji.T
        return M @ C_theta @ M.T

    def pix4d(self):
        """(yaw, pitch, roll) degrees, Pix4D's convention, from attitude.enu.rotation_matrix."""
        return None if self.R_enu is None else ang.pix4d_from_matrix(self.R_enu)

    def pix4d_std(self):
        C = self.theta_cov_enu()
        if C is None:
            return None
        return ang.propagate(ang.pix4d_from_matrix, self.R_enu, C)

    def pix4d_locked(self) -> bool:
        return self.R_enu is not None and ang.near_lock(ang.pix4d_body(self.R_enu))

    def opk_deg(self):
        """ω, φ, κ in degrees (PATB/Pix4D/Metashape) relative to the input CRS grid."""
        return tuple(float(v) for v in to_unit(angles_from_matrix(self.R, "opk"), "deg"))

    def opk_std_deg(self):
        C = self.angles_cov_rad()
        if C is None:
            return None
        J_own = angle_jacobian(self.R, self.convention)
        J_opk = angle_jacobian(self.R, "opk")
        try:
            T = J_opk @ np.linalg.inv(J_own)
        except np.linalg.LinAlgError:
            return None
        cov = T @ C @ T.T
        return tuple(float(v) for v in np.degrees(np.sqrt(np.clip(np.diag(cov), 0.0, None))))

    def sigma_metres(self):
        """(σ horizontal per axis, σ vertical) in metres, or None.

        σ_h = √((σX² + σY²)/2): the RMS of the two horizontal standard deviations, which does
        not depend on the grid's orientation (the trace of the horizontal covariance is
        invariant under a rotation about the vertical).  From the report's ``position_std_enu``
        (metres along East, North, Up) when it has one, else from ``position_std`` in the CRS's
        units (degrees of a geographic CRS through the ellipsoid's radii of curvature).
        """
        if self.position_std_enu is not None and self.has_crs:
            se, sn, su = self.position_std_enu
            return math.sqrt((se * se + sn * sn) / 2.0), abs(su)
        if self.position_std is None:
            return None
        sx, sy, sz = self.position_std
        fx = fy = fz = 1.0
        if self.crs_wkt is not None and self.frame != "cartesian":
            fx, fy, fz = _axis_metres(self)
        h = math.sqrt(((sx * fx) ** 2 + (sy * fy) ** 2) / 2.0)
        return h, abs(sz * fz)


def _axis_metres(eo):
    """Metres per CRS unit along (X, Y, Z) at the centre."""
    try:
        from pyproj import CRS
        crs = CRS.from_wkt(eo.crs_wkt)
    except Exception:  # noqa: BLE001 - a CRS pyproj cannot read: assume metres
        return 1.0, 1.0, 1.0
    axes = crs.axis_info
    vertical = 1.0
    if len(axes) >= 3:
        vertical = axes[2].unit_conversion_factor or 1.0
    if crs.is_geographic and eo.wgs84 is not None:
        ell = crs.ellipsoid
        a = ell.semi_major_metre if ell else 6378137.0
        f = 1.0 / ell.inverse_flattening if ell and ell.inverse_flattening else 1 / 298.257223563
        e2 = f * (2 - f)
        lat = math.radians(eo.wgs84[0])
        w = math.sqrt(1 - e2 * math.sin(lat) ** 2)
        m_radius = a * (1 - e2) / w**3
        n_radius = a / w
        per_rad = (axes[0].unit_conversion_factor if axes else math.pi / 180)
        lon_first = axes[0].direction.lower() in ("east", "west") if axes else True
        fx = n_radius * math.cos(lat) * per_rad
        fy = m_radius * per_rad
        return (fx, fy, vertical) if lon_first else (fy, fx, vertical)
    fx = axes[0].unit_conversion_factor if axes else 1.0
    fy = axes[1].unit_conversion_factor if len(axes) > 1 else fx
    return fx, fy, vertical


# -- reading a report ------------------------------------------------------------------------
def load_report(report, source: str = "report") -> dict:
    """A report dict, or the path of a report JSON file → the dict."""
    if isinstance(report, dict):
        return report
    path = str(report)
    try:
        with open(path, encoding="utf-8-sig") as fh:
            data = json.load(fh)
    except OSError as exc:
        raise ResectError(N_("{path}: cannot read the report ({reason})").format(
                              path=path, reason=exc.strerror), path=path) from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ResectError(N_("{path}: not a report JSON ({exc})").format(path=path, exc=exc),
                          path=path) from None
    if not isinstance(data, dict):
        raise ResectError(N_("{path}: a report must be a JSON object").format(path=path), path=path)
    return data


def from_report(report, source: Optional[str] = None) -> ExteriorOrientation:
    """Check a report (dict or path) and return its :class:`ExteriorOrientation`."""
    src = source or (str(report) if not isinstance(report, dict) else "report")
    data = load_report(report, src)
    label = data.get("image")
    if label is not None and not isinstance(label, str):
        raise ResectError(N_("{src}: field 'image' must be a file name").format(src=src), field="image")
    if label is None and not isinstance(report, dict):
        import os
        base = os.path.basename(str(report))
        label = base[:-5] if base.lower().endswith(".json") else base
    position = _vector(data, "position", src, 3, required=True)
    R = _matrix(data, "rotation_matrix", src, required=True)
    _check_rotation(R, src, "rotation_matrix")
    angles = data.get("angles")
    if not isinstance(angles, dict):
        raise ResectError(N_("{src}: missing field 'angles' (an object with convention, unit and three "
                             "angles)").format(src=src),
                          field="angles")
    conv, unit = angles.get("convention"), angles.get("unit")
    if conv not in CONVENTIONS:
        raise ResectError(N_("{src}: field 'angles.convention' must be one of {values}, got {conv!r}").format(
                              src=src, values=', '.join(CONVENTIONS), conv=conv), field="angles.convention")
    if unit not in UNITS:
        raise ResectError(N_("{src}: field 'angles.unit' must be one of {values}, got {unit!r}").format(
                              src=src, values=', '.join(UNITS), unit=unit),
                          field="angles.unit")
    names = angle_names(conv)
    values = tuple(_number(angles.get(n), src, f"angles.{n}") for n in names)
    angles_std = None
    if data.get("angles_std") is not None:
        std = data["angles_std"]
        if not isinstance(std, dict):
            raise ResectError(N_("{src}: field 'angles_std' must be an object like 'angles'").format(
                                  src=src),
                              field="angles_std")
        # σ are null where there is no redundancy (report.py writes NaN as null): then none
        if all(std.get(n) is not None for n in names):
            angles_std = tuple(_number(std.get(n), src, f"angles_std.{n}") for n in names)
    camera = data.get("camera")
    if not isinstance(camera, dict):
        raise ResectError(N_("{src}: missing field 'camera' (the interior orientation used)").format(
                              src=src), field="camera")
    cam = Camera.from_dict({k: v for k, v in camera.items() if k in _CAMERA_KEYS}, source=f"{src}: camera")
    method = data.get("method")
    if not isinstance(method, str) or not method:
        raise ResectError(N_("{src}: missing field 'method' (a string)").format(src=src), field="method")
    n_points = _integer(data.get("n_points"), src, "n_points", required=True)
    n_used = _integer(data.get("n_used"), src, "n_used")
    converged = data.get("converged")
    if converged is not None and not isinstance(converged, bool):
        raise ResectError(N_("{src}: field 'converged' must be true or false").format(src=src),
                          field="converged")
    sigma0 = None if data.get("sigma0") is None else _number(data["sigma0"], src, "sigma0")
    parameters = data.get("parameters")
    if parameters is not None:
        if not (isinstance(parameters, list) and all(isinstance(p, str) for p in parameters)):
            raise ResectError(N_("{src}: field 'parameters' must be a list of names").format(src=src),
                              field="parameters")
        parameters = tuple(parameters)
    covariance = _square(data, "covariance", src, parameters)
    correlation = _square(data, "correlation", src, parameters)

    crs = data.get("crs")
    crs_wkt = crs_epsg = crs_name = None
    if crs is not None:
        if not isinstance(crs, dict) or not isinstance(crs.get("wkt"), str) or not crs["wkt"].strip():
            raise ResectError(N_("{src}: field 'crs' must be an object with a WKT2 string 'wkt'").format(
                                  src=src),
                              field="crs.wkt")
        crs_wkt = crs["wkt"]
        crs_epsg = _integer(crs.get("epsg"), src, "crs.epsg")
        crs_name = crs.get("name")
        if crs_name is not None and not isinstance(crs_name, str):
            raise ResectError(N_("{src}: field 'crs.name' must be a string").format(src=src),
                              field="crs.name")
    frame = data.get("frame")
    if frame is None:
        frame = "cartesian" if crs is None else None
    if frame is not None and frame not in FRAMES:
        raise ResectError(N_("{src}: field 'frame' must be one of {values}, got {frame!r}").format(
                              src=src, values=', '.join(FRAMES), frame=frame),
                          field="frame")
    if frame in ("local", "grid") and crs is None:
        raise ResectError(N_("{src}: frame {frame!r} needs the field 'crs'").format(src=src, frame=frame),
                          field="crs")
    wgs84 = _latlonh(data.get("position_wgs84"), src, "position_wgs84")
    origin = data.get("enu_origin")
    enu_origin = _latlonh(origin, src, "enu_origin")
    enu_ecef = datum = None
    if origin is not None and origin.get("ecef") is not None:
        enu_ecef = _vector(origin, "ecef", f"{src}: enu_origin", 3, required=True)
    if origin is not None and origin.get("datum") is not None:
        datum = str(origin["datum"])
    rotation_enu = None
    att = data.get("attitude")
    if att is not None:
        if not isinstance(att, dict):
            raise ResectError(N_("{src}: field 'attitude' must be an object").format(src=src),
                              field="attitude")
        enu = att.get("enu")
        if enu is not None:
            if not isinstance(enu, dict):
                raise ResectError(N_("{src}: field 'attitude.enu' must be an object").format(src=src),
                                  field="attitude.enu")
            rotation_enu = _matrix(enu, "rotation_matrix", f"{src}: attitude.enu", required=True)
            _check_rotation(rotation_enu, src, "attitude.enu.rotation_matrix")
    version = data.get("resect_version")
    return ExteriorOrientation(
        position=position, rotation=R, convention=conv, unit=unit, angles=values, camera=cam.to_dict(),
        method=method, n_points=n_points, n_used=n_used, converged=converged,
        position_std=_vector(data, "position_std", src, 3),
        position_std_enu=_vector(data, "position_std_enu", src, 3), angles_std=angles_std, sigma0=sigma0,
        parameters=parameters, covariance=covariance, correlation=correlation,
        crs_wkt=crs_wkt, crs_epsg=crs_epsg, crs_name=crs_name, frame=frame, wgs84=wgs84,
        enu_origin=enu_origin, enu_origin_ecef=enu_ecef, enu_origin_datum=datum, rotation_enu=rotation_enu,
        resect_version=None if version is None else str(version), label=label)


def _number(v, src, name) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        if v is None:
            raise ResectError(N_("{src}: missing field {name!r}").format(src=src, name=name), field=name)
        raise ResectError(N_("{src}: field {name!r} must be a finite number, got {v!r}").format(
                              src=src, name=name, v=v), field=name)
    return float(v) if isinstance(v, int) else v


def _integer(v, src, name, required=False):
    if v is None:
        if required:
            raise ResectError(N_("{src}: missing field {name!r}").format(src=src, name=name), field=name)
        return None
    if isinstance(v, bool) or not isinstance(v, int):
        raise ResectError(N_("{src}: field {name!r} must be a whole number, got {v!r}").format(
                              src=src, name=name, v=v), field=name)
    return v


def _has_null(v) -> bool:
    if v is None:
        return True
    if isinstance(v, (list, tuple)):
        return any(_has_null(x) for x in v)
    return False


def _optional(data, name):
    """The field, or None when it is absent or holds a null (σ without redundancy)."""
    v = data.get(name)
    return None if _has_null(v) else v


def _vector(data, name, src, n, required=False):
    v = data.get(name) if required else _optional(data, name)
    if v is None:
        if required:
            raise ResectError(N_("{src}: missing field {name!r}").format(src=src, name=name), field=name)
        return None
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise ResectError(N_("{src}: field {name!r} must be a list of {n} numbers").format(
                              src=src, name=name, n=n), field=name)
    return tuple(_number(x, src, name) for x in v)


def _matrix(data, name, src, required=False):
    v = data.get(name)
    if v is None:
        if required:
            raise ResectError(N_("{src}: missing field {name!r}").format(src=src, name=name), field=name)
        return None
    if not (isinstance(v, (list, tuple)) and len(v) == 3
            and all(isinstance(r, (list, tuple)) and len(r) == 3 for r in v)):
        raise ResectError(N_("{src}: field {name!r} must be a 3×3 list of lists").format(src=src, name=name),
                          field=name)
    return tuple(tuple(_number(x, src, name) for x in row) for row in v)


def _check_rotation(R, src, name):
    M = np.array(R, dtype=float)
    if not np.allclose(M @ M.T, np.eye(3), atol=1e-6) or np.linalg.det(M) < 0:
        raise ResectError(N_("{src}: field {name!r} is not a rotation matrix (orthonormal, det +1)").format(
                              src=src, name=name), field=name)


def _square(data, name, src, parameters):
    v = _optional(data, name)
    if v is None:
        return None
    n = len(parameters) if parameters else 6
    if not (isinstance(v, (list, tuple)) and len(v) == n
            and all(isinstance(r, (list, tuple)) and len(r) == n for r in v)):
        raise ResectError(N_("{src}: field {name!r} must be a {n}×{n} list of lists").format(
                              src=src, name=name, n=n), field=name)
    return tuple(tuple(_number(x, src, name) for x in row) for row in v)


def _latlonh(v, src, name):
    if v is None:
        return None
    if not isinstance(v, dict):
        raise ResectError(N_("{src}: field {name!r} must be an object with lat, lon, h").format(
                              src=src, name=name), field=name)
    lat = _number(v.get("lat"), src, f"{name}.lat")
    lon = _number(v.get("lon"), src, f"{name}.lon")
    h = _number(v.get("h"), src, f"{name}.h")
    if not -90.0 <= lat <= 90.0:
        raise ResectError(N_("{src}: field '{name}.lat' must be in [-90, 90], got {lat!r}").format(
                              src=src, name=name, lat=lat), field=f"{name}.lat")
    return lat, lon, h
