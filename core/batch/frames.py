"""Control in a CRS for a whole batch: every image in the frame ``solve --crs`` gives it.

:func:`.crs_solve.solve_in_frame` builds one :class:`~.ground_frame.GroundFrame` per image —
the topocentric East-North-Up frame at the geocentric centroid of that image's control
(``local``), or the map grid itself (``grid``) — solves there and carries the pose back
(:func:`.crs_solve.express`).  :class:`BatchFrames` does the same for B images at once: one
GroundFrame for the CRS (its PROJ transformer, checks and notes) and every image's own origin
and ENU axes as arrays.  The ground goes to ECEF in one PROJ call, each image's centroid and
axes are numpy arithmetic, and :meth:`BatchFrames.express` carries the B poses back as
``express`` carries one — the position through the map, the covariance through the map's
Jacobian by central differences (1 m steps), the rotation onto the CRS's axes at the centre
(the meridian convergence from the grid's Jacobian by 10 m steps) — with each PROJ call made
once for the batch.  In ``grid``, :meth:`BatchFrames.grid_approximation` is
:meth:`~.ground_frame.GroundFrame.grid_approximation_error` for every image: the shift of the
pose that solving in the map grid causes, warned about where it exceeds the pose's σ.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

from ..crs import check_ranges, label
from ..geodesy import ecef_to_geodetic, enu_matrix
from ..ground_frame import GroundFrame
from ..i18n import N_
from ..results import Note

_JACOBIAN_STEP = 1.0  # m, as ground_frame's central differences of the CRS ↔ solving-frame maps
_GRID_STEP = 10.0  # m, as ground_frame's differences for the grid's convergence at a point


class _Names:
    """Point names for messages, made only when one is needed (``names(k)`` for the k-th
    finite point of the batch, image after image)."""

    def __init__(self, names):
        self.names = names

    def __getitem__(self, k):
        return self.names(int(k)) if self.names is not None else f"#{int(k) + 1}"


@dataclass(frozen=True)
class BatchFrames:
    """The solving frames of B images in one CRS.

    ``gf`` the CRS's :class:`~.ground_frame.GroundFrame` (``local`` or ``grid``); for ``local``,
    ``origin`` (B, 3) every image's ECEF centroid and ``enu`` (B, 3, 3) its ENU rows in ECEF
    (what :meth:`GroundFrame.build <.ground_frame.GroundFrame.build>` computes for one image).
    """

    gf: GroundFrame
    origin: Optional[np.ndarray] = None
    enu: Optional[np.ndarray] = None

    @staticmethod
    def frame_for(crs, frame: str, ground, ids: Optional[Sequence[str]] = None) -> GroundFrame:
        """The CRS's GroundFrame (its PROJ transformer, checks and notes), built on a sample of
        the control — one image's points (``ids`` their names): :meth:`place` checks them all."""
        G = np.asarray(ground, dtype=float).reshape(-1, 3)
        finite = np.isfinite(G).all(-1)
        names = None if ids is None else [i for i, f in zip(ids, finite.tolist()) if f]
        return GroundFrame.build(crs, G[finite], frame, ids=names)

    @classmethod
    def place(cls, gf: GroundFrame, ground, names=None) -> Tuple[BatchFrames, np.ndarray]:
        """(the frames, the ground (B, n, 3) in each image's solving frame; NaN stays NaN).

        ``names(k)``: the name of the k-th finite point (image after image), for messages.
        Raises the single solve's :class:`ResectError` for coordinates the CRS cannot hold or
        PROJ cannot transform."""
        G = np.asarray(ground, dtype=float)
        finite = np.isfinite(G).all(-1)
        pts = G[finite]
        ids = _Names(names)
        check_ranges(gf.crs, pts, ids)
        if gf.frame == "grid":
            return cls(gf), G.copy()
        ecef = np.zeros(G.shape)
        ecef[finite] = gf.to_ecef(pts, ids)
        count = finite.sum(1)
        with np.errstate(invalid="ignore", divide="ignore"):
            origin = ecef.sum(1) / count[:, None]  # the mean of each image's points (NaN: none)
        lon, lat, _ = ecef_to_geodetic(origin, gf.ellipsoid)
        enu = enu_matrix(lon, lat)
        local = (ecef - origin[:, None]) @ np.swapaxes(enu, 1, 2)
        local[~finite] = np.nan
        return cls(gf, origin, enu), local

    # ---------------------------------------------------------------- back to the CRS
    def _to_ecef(self, C):
        """Solving-frame points (B, k, 3) → ECEF (B, k, 3)."""
        if self.gf.frame == "grid":
            return self.gf.to_ecef(C.reshape(-1, 3)).reshape(C.shape)
        return C @ self.enu + self.origin[:, None]

    def _from_solve(self, C):
        """Solving-frame points (B, k, 3) → CRS coordinates."""
        if self.gf.frame == "grid":
            return C.copy()
        return self.gf.from_ecef(self._to_ecef(C).reshape(-1, 3)).reshape(C.shape)

    def _enu_to_grid(self, ecef, M):
        """ENU components at points (B, 3) (ENU rows ``M`` (B, 3, 3)) → the CRS's axes there
        (:meth:`GroundFrame.rotation_enu_to_grid_at <.ground_frame.GroundFrame.rotation_enu_to_grid_at>`)."""
        gf = self.gf
        if gf.kind == "geocentric":
            return np.swapaxes(M, 1, 2)
        if gf.kind == "geographic":
            return np.broadcast_to(np.eye(3), M.shape).copy()
        pts = ecef[:, None] + _GRID_STEP * np.concatenate([M, -M], 1)  # ±10 m along e, n, u
        out = gf.from_ecef(pts.reshape(-1, 3)).reshape(pts.shape)
        J = np.swapaxes((out[:, :3] - out[:, 3:]) / (2 * _GRID_STEP), 1, 2)
        gamma = np.arctan2(J[:, 1, 0] - J[:, 0, 1], J[:, 0, 0] + J[:, 1, 1])  # grid_factors_at
        c, s = np.cos(gamma), np.sin(gamma)
        G = np.zeros(M.shape)
        G[:, 0, 0], G[:, 0, 1], G[:, 1, 0], G[:, 1, 1], G[:, 2, 2] = c, -s, s, c, 1.0
        return G

    def express(self, position, rotation, covariance):
        """B poses solved in the frames → (position in the CRS, rotation onto the CRS's axes at
        the centre, covariance through the map's Jacobian, rotation onto ENU at the centre);
        rows without a pose stay NaN (:func:`.crs_solve.express`'s numbers)."""
        C = np.asarray(position, dtype=float)
        B = len(C)
        ok = np.isfinite(C).all(-1)
        C_crs, R_grid = np.full((B, 3), np.nan), np.full((B, 3, 3), np.nan)
        cov, R_enu = np.full((B, 6, 6), np.nan), np.full((B, 3, 3), np.nan)
        if not ok.any():
            return C_crs, R_grid, cov, R_enu
        sub = self if ok.all() else BatchFrames(self.gf, *((None, None) if self.origin is None
                                                           else (self.origin[ok], self.enu[ok])))
        Ck, R, S = C[ok], np.asarray(rotation, dtype=float)[ok], np.asarray(covariance, dtype=float)[ok]
        ecef = sub._to_ecef(Ck[:, None])[:, 0]
        lon, lat, _ = ecef_to_geodetic(ecef, self.gf.ellipsoid)
        M = enu_matrix(lon, lat)  # ENU rows at the centre, in ECEF
        if self.gf.frame == "grid":
            J = np.broadcast_to(np.eye(3), (len(Ck), 3, 3))
            G = np.broadcast_to(np.eye(3), (len(Ck), 3, 3))
            to_enu = np.swapaxes(sub._enu_to_grid(ecef, M), 1, 2)
            C_out = Ck
        else:
            steps = Ck[:, None] + _JACOBIAN_STEP * np.concatenate([np.eye(3), -np.eye(3)])[None]
            out = sub._from_solve(np.concatenate([Ck[:, None], steps], 1))
            C_out = out[:, 0]
            J = np.swapaxes((out[:, 1:4] - out[:, 4:]) / (2 * _JACOBIAN_STEP), 1, 2)
            to_enu = M @ np.swapaxes(sub.enu, 1, 2)  # rotation_solve_to_enu_at
            G = sub._enu_to_grid(ecef, M) @ to_enu
        T = np.zeros((len(Ck), 6, 6))
        T[:, :3, :3], T[:, 3:, 3:] = J, G
        C_crs[ok], R_grid[ok], R_enu[ok] = C_out, G @ R, to_enu @ R
        cov[ok] = T @ S @ np.swapaxes(T, 1, 2)
        return C_crs, R_grid, cov, R_enu

    # ---------------------------------------------------------------- the grid's cost
    def grid_approximation(self, ground, used, position, rotation, covariance):
        """``grid`` only: per image the pose shift that solving in the map grid causes, to
        first order (:meth:`GroundFrame.grid_approximation_error
        <.ground_frame.GroundFrame.grid_approximation_error>` batched) → (rows whose shift
        exceeds their σ, their ``grid_approximation`` notes)."""
        gf = self.gf
        C = np.asarray(position, dtype=float)
        ok = np.isfinite(C).all(-1) & (used.sum(1) >= 3)
        rows = np.flatnonzero(ok)
        if gf.frame != "grid" or not rows.size:
            return rows[:0], []
        C, R = C[rows], np.asarray(rotation, dtype=float)[rows]
        u = used[rows]
        P = np.where(u[..., None], np.asarray(ground, dtype=float)[rows], C[:, None])
        k, n = u.shape
        # gf.to_local for the centres and the points in one call
        local = gf.to_local(np.concatenate([C[:, None], P], 1).reshape(-1, 3)).reshape(k, n + 1, 3)
        C_loc, P_loc = local[:, 0], local[:, 1:]
        ecef = C_loc @ gf._enu0 + gf.origin_ecef
        lon, lat, _ = ecef_to_geodetic(ecef, gf.ellipsoid)
        M = enu_matrix(lon, lat)
        to_grid = self._enu_to_grid(ecef, M) @ M @ gf._enu0.T  # local → grid axes at the centre
        v = (P_loc - C_loc[:, None]) @ np.swapaxes(to_grid, 1, 2)  # the true rays, grid axes
        d = P - (C[:, None] + v)
        q = v @ R  # camera coordinates (Rg = R: the solve ran in the grid)
        iz = 1.0 / q[..., 2]
        Jpi = np.zeros((k, n, 2, 3))
        Jpi[..., 0, 0] = Jpi[..., 1, 1] = iz
        Jpi[..., 0, 2], Jpi[..., 1, 2] = -q[..., 0] * iz * iz, -q[..., 1] * iz * iz
        JR = Jpi @ np.swapaxes(R, 1, 2)[:, None]
        A = np.concatenate([-JR, np.cross(JR, v[:, :, None, :])], -1) * u[..., None, None]
        b = -(JR @ d[..., None])[..., 0] * u[..., None]
        A, b = A.reshape(k, 2 * n, 6), b.reshape(k, 2 * n)
        At = np.swapaxes(A, 1, 2)
        with np.errstate(invalid="ignore"):
            delta = np.linalg.solve(At @ A, (At @ b[..., None]))[..., 0]
            sigma = np.sqrt(np.abs(np.diagonal(np.asarray(covariance, dtype=float)[rows], 0, 1, 2)))
            exceeds = np.any(np.isfinite(sigma) & (np.abs(delta) > sigma), 1)
        deform = np.max(np.where(u, np.linalg.norm(d, axis=-1), 0.0), 1)
        notes = []
        name = label(gf.crs)
        for j in np.flatnonzero(exceeds).tolist():
            dC, dth = delta[j, :3], delta[j, 3:]
            notes.append(Note("grid_approximation", N_(  # the single solve's sentence (crs_solve)
                "solving in the map grid of {crs} shifts the centre by ({dx:.3f}, {dy:.3f}, {dz:.3f}) m and "
                "the attitude by {dtheta:.3f} mrad (scale error, turning grid north, earth curvature: up to "
                "{deformation:.2f} m of deformation over the block), more than the result's own σ; solve in "
                "frame 'local'").format(crs=name, dx=dC[0], dy=dC[1], dz=dC[2],
                                        dtheta=1e3 * np.linalg.norm(dth), deformation=deform[j])))
        return rows[exceeds], notes

    def describe_origin(self, b: int) -> Optional[dict]:
        """Image ``b``'s ENU origin as the report's ``enu_origin`` (None in ``grid``)."""
        if self.origin is None or not np.all(np.isfinite(self.origin[b])):
            return None
        lon, lat, h = ecef_to_geodetic(self.origin[b], self.gf.ellipsoid)
        return {"lat": float(lat), "lon": float(lon), "h": float(h), "ecef": self.origin[b].tolist(),
                "datum": (self.gf.geodetic_crs or self.gf.crs).name}


def point_names(names: Sequence[str], starts, ids) -> callable:
    """``names(k)`` for :meth:`BatchFrames.place`: the k-th point of a chunk (``starts`` each
    image's first point, ``ids(b, j)`` the j-th point id of image b) as "ID of image NAME"."""
    def name(k):
        b = int(np.searchsorted(starts, k, side="right")) - 1
        return N_("{point} of image {image}").format(point=ids(b, k - int(starts[b])), image=names[b])

    return name


__all__ = ["BatchFrames", "point_names"]
