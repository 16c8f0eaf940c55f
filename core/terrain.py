"""A DEM seen from a pose: its grid space tied to the pose's working frame W, both ways.

Rays are straight in W (:mod:`.pose`); the DEM's surface is bilinear in its own grid space G
(node-grid coordinates u, v and its heights z, :mod:`.dem`).  The map between them,
Ψ: G → W, goes DEM grid → the DEM's CRS (its geotransform) → the control's CRS (PROJ, when the
CRSs or the height systems differ) → W (:class:`~.ground_frame.GroundFrame`, exact).

Heights.  The DEM's heights are converted to the control's height system: the ellipsoidal
heights of a 2-D or 3-D control CRS (as the solve takes them), or the gravity-related heights
of a compound control CRS.  A DEM whose CRS is compound (EPSG:25832+7837) or 3-D is converted
through PROJ with the geoid model PROJ names (a missing grid is an error, never a silent
ballpark); a DEM with a 2-D CRS says nothing about its heights, which are then taken to be in
the control's height system (a note says so).

Speed.  PROJ costs about a microsecond a point, too slow for millions of ray samples, so Ψ is
evaluated exactly only on a lattice over the DEM's grid and interpolated between: for fixed
(u, v), W is affine in the height (a point moves along its ellipsoid normal, or the geoid's
undulation adds a constant), so Ψ(u, v, z) = A(u, v) + z·B(u, v) with A and B bilinear on
the lattice.  The lattice is refined until the interpolation reproduces exact values at the
lattice cells' centres to 0.2 mm.  The inverse Φ = Ψ⁻¹ is a fixed-point iteration with the
inverse of Ψ's best affine fit as the approximate Jacobian (Ψ deviates from it by the earth's
curvature, a few parts in 10⁴ over a DEM's extent: each step gains about three digits).

A straight ray of W is a curve in G (the ground curves away below the tangent plane); it is
cut into chords short enough that their sag stays below 2 cm, marched chord by chord
(:mod:`.raycast`), and every hit refined by secant steps on the exact curve.
"""

from __future__ import annotations

import math
import warnings
from typing import Tuple

import numpy as np

from .crs import label, to_3d
from .errors import ResectError

_LATTICE_TOL = 2e-4  # m: Ψ's interpolation error at the lattice cells' centres
_MAX_LATTICE = 513  # lattice nodes a side at most
_CHORD_SAG = 0.02  # m (heights) / cells: the most a chord may stray from the curve it replaces
_MAX_CHORDS = 256
_RAY_CHUNK = 262144


class Terrain:
    """A :class:`~.dem.DEM` in the working frame of a :class:`~.pose.Pose`.

    Build it once per (pose, DEM) and reuse it: it holds the lattice of Ψ, the PROJ
    transformation of the DEM to the control's CRS and the DEM's maximum mipmap.
    """

    def __init__(self, pose, dem, engine: str = "auto"):
        from .pose import Pose

        self.pose = Pose.of(pose)
        self.dem = dem
        self.engine = engine
        self._transform, notes = _dem_to_control(dem, self.pose)
        self.notes: Tuple[Tuple[str, str], ...] = tuple(dem.notes) + tuple(notes)
        zlo, zhi = dem.height_range
        if zhi - zlo < 1.0:
            zlo, zhi = zlo - 0.5, zhi + 0.5
        self._zlo, self._zhi = zlo, zhi
        self._inverse_h = None
        self._build_lattice()

    def for_pose(self, pose) -> Terrain:
        """This terrain for another pose: the same lattice when the pose works in the same frame
        (another covariance, another image of the same solve's frame), else a new one."""
        import copy

        if pose is self.pose:
            return self
        a, b = self.pose, pose
        same = a.frame == b.frame and (a.ground_frame is None) == (b.ground_frame is None)
        if same and a.ground_frame is not None:
            ga, gb = a.ground_frame, b.ground_frame
            same = ga.crs == gb.crs and np.allclose(ga.origin_ecef, gb.origin_ecef, rtol=0, atol=1e-9)
        if not same:
            return Terrain(pose, self.dem, engine=self.engine)
        out = copy.copy(self)
        out.pose = pose
        return out

    # ------------------------------------------------------------------ G → control CRS → W
    def to_control(self, u, v, z) -> np.ndarray:
        """Points of the DEM's grid space → the control's CRS (exact, PROJ where needed)."""
        x, y = self.dem.node_to_map(u, v)
        z = np.asarray(z, dtype=float)
        if self._transform is None:
            return np.stack(np.broadcast_arrays(x, y, z), -1)
        return self._transform(x, y, z)

    def control_to_node(self, X, Y):
        """Horizontal coordinates of the control's CRS → the DEM's node-grid (u, v), exact (PROJ
        between the horizontal CRSs where they differ; heights play no part)."""
        X, Y = np.asarray(X, dtype=float), np.asarray(Y, dtype=float)
        if self._transform is None:
            return self.dem.map_to_node(X, Y)
        if self._inverse_h is None:
            from pyproj import Transformer

            ctrl, src = self.pose.crs, self.dem.crs
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                self._inverse_h = Transformer.from_crs(ctrl.sub_crs_list[0] if ctrl.is_compound else ctrl,
                                                       src.sub_crs_list[0] if src.is_compound else src,
                                                       always_xy=True)
        x, y = self._inverse_h.transform(X, Y)
        return self.dem.map_to_node(np.asarray(x, dtype=float), np.asarray(y, dtype=float))

    def _exact_work(self, u, v, z) -> np.ndarray:
        return self.pose.to_work(self.to_control(u, v, z).reshape(-1, 3)).reshape(np.shape(u) + (3,))

    def _build_lattice(self):
        nx, ny = self.dem.nodes
        zlo, zhi = self._zlo, self._zhi
        # Ψ is exactly affine when the DEM is in the control's CRS and the pose works in the
        # control's coordinates: two lattice nodes a side reproduce it
        self.affine = self._transform is None and self.pose.frame != "local"
        n = 2 if self.affine else 9
        while True:
            nu, nv = min(n, max(2, nx)), min(n, max(2, ny))
            su, sv = (nx - 1) / (nu - 1), (ny - 1) / (nv - 1)
            uu, vv = np.meshgrid(np.arange(nu) * su, np.arange(nv) * sv)
            lo = self._exact_work(uu, vv, np.full(uu.shape, zlo))
            hi = self._exact_work(uu, vv, np.full(uu.shape, zhi))
            B = (hi - lo) / (zhi - zlo)
            self._set_lattice(np.concatenate([lo - zlo * B, B], -1), su, sv)
            if self.affine:
                err = 0.0
                break
            # check at the cells' centres, at mid height
            cu, cv = np.meshgrid((np.arange(nu - 1) + 0.5) * su, (np.arange(nv - 1) + 0.5) * sv)
            zm = np.full(cu.shape, 0.5 * (zlo + zhi))
            miss = self.to_work(cu, cv, zm) - self._exact_work(cu, cv, zm)
            err = float(np.max(np.linalg.norm(miss, axis=-1)))
            if err <= _LATTICE_TOL or (nu >= min(nx, _MAX_LATTICE) and nv >= min(ny, _MAX_LATTICE)):
                break
            n = 2 * n - 1
        self.lattice_error = err
        if err > _LATTICE_TOL:
            self.notes += (("dem_lattice", f"the DEM's map to the pose's frame is interpolated to "
                            f"{err:.3g} m (more than {_LATTICE_TOL} m): crop the DEM to the area of "
                            "interest"),)
        # the best affine fit of Ψ, its inverse (the fixed-point iteration's Jacobian) and how
        # far Ψ strays from it over the DEM (for the rays' chords); centred for conditioning
        m = uu.size
        G = np.stack([np.tile(uu.ravel(), 2), np.tile(vv.ravel(), 2), np.repeat([zlo, zhi], m)], -1)
        Wn = np.concatenate([lo.reshape(-1, 3), hi.reshape(-1, 3)])
        g0, w0 = G.mean(axis=0), Wn.mean(axis=0)
        coef, *_ = np.linalg.lstsq(G - g0, Wn - w0, rcond=None)
        self._M = coef.T  # W ≈ M·(g − g0) + w0
        self._g0, self._w0 = g0, w0
        self._Minv = np.linalg.inv(self._M)
        dev = ((Wn - w0) - (G - g0) @ coef) @ self._Minv.T  # in G units
        self.deviation = np.zeros(3) if self.affine else np.max(np.abs(dev), axis=0)
        self.cell_size = float(np.mean(np.linalg.norm(self._M[:, :2], axis=0)))  # m per cell (mean)

    def _set_lattice(self, V, su, sv):
        """Per lattice cell the bilinear coefficients of V = [A | B] (nv, nu, 6): value
        c0 + c1·fx + c2·fy + c3·fx·fy, one gather per point."""
        nv, nu = V.shape[:2]
        c0 = V[:-1, :-1]
        c1 = V[:-1, 1:] - c0
        c2 = V[1:, :-1] - c0
        c3 = V[1:, 1:] - V[:-1, 1:] - V[1:, :-1] + c0
        self._cells = np.ascontiguousarray(np.stack([c0, c1, c2, c3], -2).reshape(-1, 4, 6))
        self._su, self._sv, self._nu, self._nv = su, sv, nu, nv

    # ------------------------------------------------------------------ Ψ and Φ
    def _lattice_at(self, u, v):
        lu = np.nan_to_num(np.asarray(u, dtype=float) / self._su, posinf=1e9, neginf=-1e9)
        lv = np.nan_to_num(np.asarray(v, dtype=float) / self._sv, posinf=1e9, neginf=-1e9)
        j = np.clip(np.floor(lu), 0, self._nu - 2).astype(np.int64)
        i = np.clip(np.floor(lv), 0, self._nv - 2).astype(np.int64)
        c = self._cells[i * (self._nu - 1) + j]  # (…, 4, 6)
        return c, (lu - j)[..., None], (lv - i)[..., None]

    def to_work(self, u, v, z) -> np.ndarray:
        """Ψ: grid space → W, interpolated on the lattice (linear beyond the DEM's edges)."""
        c, fx, fy = self._lattice_at(u, v)
        val = c[..., 0, :] + c[..., 1, :] * fx + (c[..., 2, :] + c[..., 3, :] * fx) * fy
        return val[..., :3] + np.asarray(z, dtype=float)[..., None] * val[..., 3:]

    def jacobian(self, u, v, z) -> np.ndarray:
        """(…, 3, 3) ∂W/∂(u, v, z) of the interpolated Ψ (columns: ∂/∂u, ∂/∂v, ∂/∂z)."""
        c, fx, fy = self._lattice_at(u, v)
        z = np.asarray(z, dtype=float)[..., None]
        d_u = (c[..., 1, :] + c[..., 3, :] * fy) / self._su
        d_v = (c[..., 2, :] + c[..., 3, :] * fx) / self._sv
        b = c[..., 0, 3:] + c[..., 1, 3:] * fx + (c[..., 2, 3:] + c[..., 3, 3:] * fx) * fy
        return np.stack([d_u[..., :3] + z * d_u[..., 3:], d_v[..., :3] + z * d_v[..., 3:], b], -1)

    def from_work(self, w, start=None, iterations: int = 8) -> np.ndarray:
        """Φ = Ψ⁻¹: W → grid space (u, v, z), (…, 3); ``start`` a guess (a nearby solution)."""
        w = np.asarray(w, dtype=float)
        g = (w - self._w0) @ self._Minv.T + self._g0 if start is None else np.array(start, dtype=float)
        if self.affine:
            return g
        for _ in range(iterations):
            step = (w - self.to_work(g[..., 0], g[..., 1], g[..., 2])) @ self._Minv.T
            g += step
            if not np.any(np.abs(step) > 1e-9):
                break
        return g

    # ------------------------------------------------------------------ rays
    def cast(self, origin, directions):
        """First intersections of rays (W) with the DEM.

        Returns (t, node, code): distance along each ray (NaN without a hit), the hit in
        grid space (u, v, z on the surface), and the march's code per ray
        (:data:`.raycast.HIT` …; ``MISS`` also for rays that never reach the DEM), plus
        ``rising`` (n,) bool: whether the ray climbs in the DEM's heights where it ends.
        """
        d = np.atleast_2d(np.asarray(directions, dtype=float))
        n = len(d)
        t = np.full(n, np.nan)
        node = np.full((n, 3), np.nan)
        code = np.full(n, 1, dtype=np.int8)
        rising = np.zeros(n, dtype=bool)
        C = np.asarray(origin, dtype=float)
        for s in range(0, n, _RAY_CHUNK):
            e = min(n, s + _RAY_CHUNK)
            t[s:e], node[s:e], code[s:e], rising[s:e] = self._cast_chunk(C, d[s:e])
        return t, node, code, rising

    def _cast_chunk(self, C, d):
        from . import raycast

        n = len(d)
        nx, ny = self.dem.nodes
        gC = (C - self._w0) @ self._Minv.T + self._g0
        gd = d @ self._Minv.T
        # the part of each ray inside the DEM's box in G, from the affine map widened by how
        # far Ψ strays from it
        pad = self.deviation * 1.5 + np.array([1.0, 1.0, 0.01])
        lo = np.array([0.0, 0.0, self._zlo]) - pad
        hi = np.array([nx - 1.0, ny - 1.0, self._zhi]) + pad
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (lo - gC) / gd
            t2 = (hi - gC) / gd
        tmin = np.where(gd == 0, np.where((gC >= lo) & (gC <= hi), -np.inf, np.inf), np.minimum(t1, t2))
        tmax = np.where(gd == 0, np.where((gC >= lo) & (gC <= hi), np.inf, -np.inf), np.maximum(t1, t2))
        t_in = np.maximum(np.max(tmin, axis=1), 0.0)
        t_out = np.min(tmax, axis=1)
        valid = np.all(np.isfinite(d), axis=1) & (t_out > t_in)
        length = np.where(valid, t_out - t_in, 0.0)
        lmax = self._chord_length()
        K = np.where(valid, np.clip(np.ceil(length / lmax), 1, _MAX_CHORDS), 0).astype(np.int64)
        Kmax = int(K.max()) if n else 0
        t = np.full(n, np.nan)
        node = np.full((n, 3), np.nan)
        code = np.full(n, raycast.MISS, dtype=np.int8)
        rising = gd[:, 2] > 0
        if Kmax == 0:
            return t, node, code, rising
        frac = np.arange(Kmax + 1) / np.maximum(K, 1)[:, None]  # (n, Kmax + 1)
        tk = t_in[:, None] + np.minimum(frac, 1.0) * length[:, None]
        P = C + tk[..., None] * d[:, None, :]
        knots = self.from_work(P)
        knots[frac > 1.0 + 1e-12] = np.nan
        knots[~valid] = np.nan
        seg, s, code = raycast.march(self.dem, knots, K, engine=self.engine)
        rows = np.arange(n)
        last = knots[rows, np.maximum(K, 1)] - knots[rows, np.maximum(K - 1, 0)]
        rising = np.where(valid, last[:, 2] > 0, rising)
        hit = code == raycast.HIT
        h = np.flatnonzero(hit)
        if h.size:
            k = seg[h]
            ta, tb = tk[h, k], tk[h, k + 1]
            th = ta + s[h] * (tb - ta)
            ga, gb = knots[h, k], knots[h, k + 1]
            g = ga + s[h][:, None] * (gb - ga)  # on the chord
            if not self.affine:
                th, g = self._refine(C, d[h], th, g)
            t[h] = th
            z = self.dem.sample(g[:, 0], g[:, 1])
            node[h] = np.stack([g[:, 0], g[:, 1], np.where(np.isfinite(z), z, g[:, 2])], -1)
        return t, node, code, rising

    def _chord_length(self) -> float:
        """The longest chord (m along the ray) whose sag stays below :data:`_CHORD_SAG`.

        Ψ's deviation δ from its affine fit over the DEM's half-extent ℓ bounds the curvature
        of a straight line of W in G by about 2δ/ℓ²; a chord of length c sags by c²κ/8.
        """
        if self.affine:
            return np.inf
        nx, ny = self.dem.nodes
        half = 0.5 * max(nx - 1, ny - 1) * self.cell_size
        kappa = 2.0 * float(np.max(self.deviation)) / max(half, 1.0) ** 2
        return math.sqrt(8.0 * _CHORD_SAG / kappa) if kappa > 0 else np.inf

    def _refine(self, C, d, t, g):
        """Secant steps on h(t) = z(t) − Z(u(t), v(t)) along the exact image of the ray, each
        inverse map warm-started from the last (``g``: the chord's hit in grid space)."""
        eps = 0.25 * self.cell_size
        state = {"g": g}

        def height_above(tt):
            state["g"] = self.from_work(C + tt[:, None] * d, start=state["g"])
            gg = state["g"]
            return gg[:, 2] - self.dem.sample(gg[:, 0], gg[:, 1])

        t1 = t
        h1 = height_above(t1)
        t0 = t - eps
        h0 = height_above(t0)
        for _ in range(4):
            with np.errstate(divide="ignore", invalid="ignore"):
                tn = t0 - h0 * (t0 - t1) / (h0 - h1)
            tn = np.where(np.isfinite(tn) & (np.abs(tn - t) < 4 * eps + 1.0), tn, t0)
            t1, h1 = t0, h0
            t0 = tn
            h0 = height_above(t0)
            if not np.any(np.abs(t0 - t1) > 1e-6):
                break
        good = np.isfinite(h0) & (np.abs(h0) < 1e-3)
        return np.where(good, t0, t), np.where(good[:, None], state["g"], g)


# ---------------------------------------------------------------------------- heights
def _dem_to_control(dem, pose):
    """The map (x, y, z) of the DEM's CRS → (X, Y, Z) of the control's, or None for identity,
    and the notes that say what was assumed (module docstring, Heights)."""
    from pyproj import Transformer
    from pyproj.exceptions import ProjError
    from pyproj.transformer import TransformerGroup

    ctrl = pose.crs
    name = dem.source
    if ctrl is None:
        note = [] if dem.crs is None else [("dem_crs_ignored", f"{name}: the pose has no CRS; the DEM's "
                                            "coordinates are taken to be the control's")]
        return None, note
    if dem.crs is None:
        return None, [("dem_crs_assumed", f"{name}: the DEM has no CRS; taken to be the control's, "
                       f"{label(ctrl)}")]
    src = dem.crs
    src_h = src.sub_crs_list[0] if src.is_compound else src
    dst_h = ctrl.sub_crs_list[0] if ctrl.is_compound else ctrl
    same_h = src_h.equals(dst_h, ignore_axis_order=True)
    src_vertical = src.is_compound or len(src.axis_info) == 3
    same_v = (not src_vertical or (src.is_compound and ctrl.is_compound
                                   and src.sub_crs_list[1].equals(ctrl.sub_crs_list[1])))
    z_factor = pose.ground_frame.z_factor if pose.ground_frame is not None else 1.0
    notes = []
    if same_v:
        if not src_vertical:
            notes.append(("dem_heights_assumed", f"{name}: the DEM's CRS ({label(src)}) is 2-D; its heights "
                          f"are taken to be in the control's height system ({_heights_of(ctrl)})"))
        if same_h:
            return None, notes
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tr = Transformer.from_crs(src_h, dst_h, always_xy=True)
        notes.append(("dem_horizontal", f"{name}: horizontal coordinates through PROJ: {tr.description}"))

        def horizontal(x, y, z):
            X, Y = tr.transform(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
            return np.stack(np.broadcast_arrays(np.asarray(X, dtype=float), np.asarray(Y, dtype=float),
                                                np.asarray(z, dtype=float)), -1)
        return horizontal, notes
    target = ctrl if (ctrl.is_compound or len(ctrl.axis_info) == 3) else to_3d(ctrl)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            group = TransformerGroup(src, target, always_xy=True, allow_ballpark=False)
    except ProjError as exc:
        raise ResectError(f"{name}: PROJ cannot transform the DEM's {label(src)} to {label(target)} ({exc})",
                          field="dem", code="crs_transform") from None
    usable = [t for t in group.transformers if "ballpark" not in t.description.lower()]
    if not usable:
        grids = sorted({g.short_name for op in group.unavailable_operations for g in op.grids
                        if not g.available})
        need = f" (it needs the grid {' or '.join(grids)}, which PROJ does not have)" if grids else ""
        raise ResectError(f"{name}: PROJ knows no transformation of the DEM's heights ({label(src)}) to the "
                          f"control's ({label(target)}){need}", field="dem", code="crs_transform")
    tr = usable[0]
    notes.append(("dem_heights_converted", f"{name}: heights converted to the control's height system "
                  f"({_heights_of(ctrl)}) by PROJ: {tr.description}"))
    scale = 1.0 if (ctrl.is_compound or len(ctrl.axis_info) == 3) else 1.0 / z_factor

    def full(x, y, z):
        X, Y, Z = tr.transform(*(np.asarray(c, dtype=float) for c in (x, y, z)))
        out = np.stack(np.broadcast_arrays(np.asarray(X, dtype=float), np.asarray(Y, dtype=float),
                                           np.asarray(Z, dtype=float) * scale), -1)
        if not np.all(np.isfinite(out)):
            raise ResectError(f"{name}: PROJ cannot transform part of the DEM to {label(target)} (outside "
                              "the area of the transformation, or a grid it needs is missing)", field="dem",
                              code="crs_transform")
        return out
    return full, notes


def _heights_of(crs) -> str:
    if crs.is_compound:
        return f"{crs.sub_crs_list[1].name} heights"
    return "ellipsoidal heights"


__all__ = ["Terrain"]
