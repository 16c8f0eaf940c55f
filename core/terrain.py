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
from functools import cached_property
from typing import Tuple

import numpy as np

from .crs import label, to_3d
from .errors import ResectError
from .i18n import N_

_LATTICE_TOL = 2e-4  # m: Ψ's interpolation error at the lattice cells' centres
_MAX_LATTICE = 513  # lattice nodes a side at most
_CHORD_SAG = 0.02  # m (heights) / cells: the most a chord may stray from the curve it replaces
_MAX_CHORDS = 256
_RAY_CHUNK = 262144
_PHI_TOL = 1e-7  # cells and metres: how close the compiled Φ's answer is to the exact inverse
_KNOT_TOL = 1e-3  # the same for the chords' knots when their hits are refined on the exact curve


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

    def height_at(self, X, Y) -> np.ndarray:
        """The DEM's height under horizontal coordinates of the control's CRS, in the control's
        height system (converted as :meth:`to_control` does); NaN off the DEM or in no data."""
        u, v = self.control_to_node(X, Y)
        z = self.dem.sample(u, v)
        out = np.full(np.shape(z), np.nan)
        ok = np.isfinite(z)
        if ok.any():
            out[ok] = self.to_control(np.asarray(u)[ok], np.asarray(v)[ok], z[ok])[..., 2]
        return out

    def _exact_work(self, u, v, z) -> np.ndarray:
        return self.pose.to_work(self.to_control(u, v, z).reshape(-1, 3)).reshape(np.shape(u) + (3,))

    def _build_lattice(self):
        """Ψ exact on a lattice over the DEM, then the cheapest representation that reproduces
        exact values at the lattice cells' centres to :data:`_LATTICE_TOL`: affine (the DEM in
        the control's coordinates), a polynomial (the earth's curvature and the map projection
        over a DEM's extent are smooth), or the lattice itself, refined."""
        nx, ny = self.dem.nodes
        zlo, zhi = self._zlo, self._zhi
        # Ψ is exactly affine when the DEM is in the control's CRS and the pose works in the
        # control's coordinates: two lattice nodes a side reproduce it
        self.affine = self._transform is None and self.pose.frame != "local"
        self._poly = None
        n = 2 if self.affine else 17
        while True:
            nu, nv = min(n, max(2, nx)), min(n, max(2, ny))
            su, sv = (nx - 1) / (nu - 1), (ny - 1) / (nv - 1)
            uu, vv = np.meshgrid(np.arange(nu) * su, np.arange(nv) * sv)
            lo = self._exact_work(uu, vv, np.full(uu.shape, zlo))
            hi = self._exact_work(uu, vv, np.full(uu.shape, zhi))
            B = (hi - lo) / (zhi - zlo)
            self._set_lattice(np.concatenate([lo - zlo * B, B], -1), su, sv)
            if n == 2 or self.affine:
                self._fit_affine(uu, vv, lo, hi)
            if self.affine:
                err = 0.0
                break
            # check at the cells' centres, at mid height
            cu, cv = np.meshgrid((np.arange(nu - 1) + 0.5) * su, (np.arange(nv - 1) + 0.5) * sv)
            zm = np.full(cu.shape, 0.5 * (zlo + zhi))
            exact = self._exact_work(cu, cv, zm)
            if n == 17:
                self._fit_affine(uu, vv, lo, hi)
                for deg in (3, 4, 5):
                    self._poly = _Poly.fit(uu, vv, zlo, zhi, lo, hi, deg, nx, ny)
                    err = float(np.max(np.linalg.norm(self.to_work(cu, cv, zm) - exact, axis=-1)))
                    if err <= _LATTICE_TOL:
                        break
                    self._poly = None
                if self._poly is not None:
                    break
            err = float(np.max(np.linalg.norm(self.to_work(cu, cv, zm) - exact, axis=-1)))
            if err <= _LATTICE_TOL or (nu >= min(nx, _MAX_LATTICE) and nv >= min(ny, _MAX_LATTICE)):
                break
            n = 2 * n - 1
        self.lattice_error = err
        if err > _LATTICE_TOL:
            self.notes += (("dem_lattice", N_("the DEM's map to the pose's frame is interpolated to "
                                              "{err:.3g} m (more than {tol} m): crop the DEM to the area of "
                                              "interest").format(err=err, tol=_LATTICE_TOL)),)

    def _fit_affine(self, uu, vv, lo, hi):
        """The best affine fit of Ψ, its inverse (the fixed-point iteration's Jacobian) and how
        far Ψ strays from it over the DEM (for the rays' chords); centred for conditioning."""
        zlo, zhi = self._zlo, self._zhi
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
        """Ψ: grid space → W (affine, polynomial or lattice; linear beyond the DEM's edges)."""
        if self.affine:
            g = np.stack(np.broadcast_arrays(*(np.asarray(c, dtype=float) for c in (u, v, z))), -1)
            return (g - self._g0) @ self._M.T + self._w0
        if self._poly is not None:
            return self._poly.value(u, v, z)
        c, fx, fy = self._lattice_at(u, v)
        val = c[..., 0, :] + c[..., 1, :] * fx + (c[..., 2, :] + c[..., 3, :] * fx) * fy
        return val[..., :3] + np.asarray(z, dtype=float)[..., None] * val[..., 3:]

    def jacobian(self, u, v, z) -> np.ndarray:
        """(…, 3, 3) ∂W/∂(u, v, z) of Ψ (columns: ∂/∂u, ∂/∂v, ∂/∂z)."""
        if self.affine:
            return np.broadcast_to(self._M, np.shape(u) + (3, 3))
        if self._poly is not None:
            return self._poly.jacobian(u, v, z)
        c, fx, fy = self._lattice_at(u, v)
        z = np.asarray(z, dtype=float)[..., None]
        d_u = (c[..., 1, :] + c[..., 3, :] * fy) / self._su
        d_v = (c[..., 2, :] + c[..., 3, :] * fx) / self._sv
        b = c[..., 0, 3:] + c[..., 1, 3:] * fx + (c[..., 2, 3:] + c[..., 3, 3:] * fx) * fy
        return np.stack([d_u[..., :3] + z * d_u[..., 3:], d_v[..., :3] + z * d_v[..., 3:], b], -1)

    @cached_property
    def phi_stop(self) -> float:
        """The step below which the compiled Φ stops: its iterate is then within
        :data:`_PHI_TOL` of Ψ⁻¹(w).

        The fixed-point map g ↦ g + M⁻¹·(w − Ψ(g)) contracts by ρ = max ‖I − M⁻¹·J(g)‖∞ over
        the rays' box (J = ∂Ψ/∂g), so after a step s the iterate is within ρ·|s|/(1 − ρ) of the
        solution.  ρ is sampled on a lattice over the box and doubled; a step of 1e-6 stops it
        in any case (the numpy engine's :meth:`from_work` stops at 1e-7).
        """
        return self._stop(_PHI_TOL, 1e-3)

    @cached_property
    def knot_stop(self) -> float:
        """:attr:`phi_stop` for the chords' knots of a refined cast: within :data:`_KNOT_TOL`,
        a twentieth of the chords' sag (:data:`_CHORD_SAG`), as the refinement finds each hit
        on the exact curve — on the bench's DEMs one step from the affine guess."""
        return self._stop(_KNOT_TOL, 1.0)

    def _stop(self, tol, cap):
        if self.affine:
            return 1e-6
        rho = self._contraction
        if not rho < 0.5:
            return 1e-6
        return float(min(max(tol * (1.0 - rho) / rho, 1e-6), cap))

    @cached_property
    def _contraction(self) -> float:
        lo, hi = self._box()
        uu, vv, zz = np.meshgrid(np.linspace(lo[0], hi[0], 17), np.linspace(lo[1], hi[1], 17),
                                 [lo[2], hi[2]], indexing="ij")
        T = np.eye(3) - self._Minv @ self.jacobian(uu.ravel(), vv.ravel(), zz.ravel())
        return 2.0 * float(np.max(np.abs(T).sum(axis=-1)))

    def from_work(self, w, start=None, iterations: int = 8) -> np.ndarray:
        """Φ = Ψ⁻¹: W → grid space (u, v, z), (…, 3); ``start`` a guess (a nearby solution)."""
        w = np.asarray(w, dtype=float)
        g = (w - self._w0) @ self._Minv.T + self._g0 if start is None else np.array(start, dtype=float)
        if self.affine:
            return g
        for _ in range(iterations):
            step = (w - self.to_work(g[..., 0], g[..., 1], g[..., 2])) @ self._Minv.T
            g += step
            if not np.any(np.abs(step) > 1e-7):  # cells and metres: 0.1 µm on a 1 m grid
                break
        return g

    # ------------------------------------------------------------------ rays
    def cast(self, origin, directions, refine: bool = True, surface: bool = False, gradient: bool = False):
        """First intersections of rays (W) with the DEM.

        Returns (t, node, code): distance along each ray (NaN without a hit), the hit in
        grid space (u, v; z on the ray, within the refinement's 1 mm of the surface's), and the
        march's code per ray
        (:data:`.raycast.HIT` …; ``MISS`` also for rays that never reach the DEM), plus
        ``rising`` (n,) bool: whether the ray climbs in the DEM's heights where it ends.
        ``refine=False`` keeps the chords' hits (off the exact curve by their sag, at most
        :data:`_CHORD_SAG`): enough for a depth map.  ``surface=True`` (compiled engine only)
        adds (z, W): the DEM's height under each hit and the hit there in W, NaN elsewhere, and
        ``gradient=True`` then (n, 2): the DEM's (∂z/∂u, ∂z/∂v) there.
        """
        from . import ray_engine

        d = np.atleast_2d(np.asarray(directions, dtype=float))
        n = len(d)
        C = np.asarray(origin, dtype=float)
        kernels = ray_engine.kernels(self.engine, n)
        if kernels is not None:
            lo, hi = self._box()
            return ray_engine.cast(self, kernels[0], C, d, lo, hi, self._chord_length(), _MAX_CHORDS,
                                   refine=refine, surface=surface, gradient=gradient)
        if surface:
            raise ValueError("Terrain.cast: surface=True needs the compiled engine")
        t = np.full(n, np.nan)
        node = np.full((n, 3), np.nan)
        code = np.full(n, 1, dtype=np.int8)
        rising = np.zeros(n, dtype=bool)
        for s in range(0, n, _RAY_CHUNK):
            e = min(n, s + _RAY_CHUNK)
            t[s:e], node[s:e], code[s:e], rising[s:e] = self._cast_chunk(C, d[s:e], refine)
        return t, node, code, rising

    def _cast_chunk(self, C, d, refine=True):
        from . import raycast

        n = len(d)
        nx, ny = self.dem.nodes
        gC = (C - self._w0) @ self._Minv.T + self._g0
        gd = d @ self._Minv.T
        lo, hi = self._box()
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
            if refine and not self.affine:
                th, g = self._refine(C, d[h], th, g)
            t[h] = th
            node[h] = g  # (u, v) of the hit; its height is the surface's there
        return t, node, code, rising

    def _box(self):
        """The DEM's box in G, widened by how far Ψ strays from its affine fit: the part of each
        ray the march needs lies in it, found with the affine map."""
        nx, ny = self.dem.nodes
        pad = self.deviation * 1.5 + np.array([1.0, 1.0, 0.01])
        return np.array([0.0, 0.0, self._zlo]) - pad, np.array([nx - 1.0, ny - 1.0, self._zhi]) + pad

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
        """The chord's hit carried onto the exact curve (Φ, warm-started from the chord point
        ``g``), then Newton steps on h(t) = z(t) − Z(u(t), v(t)) along the curve's tangent —
        straight to 1e-9 m over the steps (the curve bends by about 1e-7 per metre) — with
        h'(t) = (−Z_u, −Z_v, 1)·Φ'·d, Φ' ≈ the affine fit's inverse."""
        gd = d @ self._Minv.T  # dG/dt
        t0, g0 = t, g
        gg = self.from_work(C + t[:, None] * d, start=g)
        for _ in range(4):
            z, zu, zv = self.dem.sample_with_gradient(gg[:, 0], gg[:, 1])
            slope = gd[:, 2] - zu * gd[:, 0] - zv * gd[:, 1]
            with np.errstate(divide="ignore", invalid="ignore"):
                dt = -(gg[:, 2] - z) / slope
            dt = np.where(np.isfinite(dt) & (np.abs(dt) < 4.0 * self.cell_size + 1.0), dt, 0.0)
            t = t + dt
            gg = gg + dt[:, None] * gd
            if not np.any(np.abs(dt) > 1e-7):
                break
        z = self.dem.sample(gg[:, 0], gg[:, 1])
        good = np.isfinite(z) & (np.abs(gg[:, 2] - z) < 1e-3)
        return np.where(good, t, t0), np.where(good[:, None], gg, g0)


def for_heights(dem, crs_wkt, X: float, Y: float) -> Terrain:
    """A terrain that answers :meth:`Terrain.height_at` in the CRS ``crs_wkt`` (None or "":
    the DEM's own coordinates) before any pose exists — a ground point clicked on a map while
    the first pairs are picked.  The heights depend on the control's CRS only, not on the
    camera, so the terrain's pose holds just the ground frame at (X, Y): the grid frame for a
    metric map grid (the terrain is then affine in it, no lattice of PROJ calls), else the local
    frame.  It has no camera and projects nothing."""
    from .ground_frame import GroundFrame
    from .pose import Pose

    nan = np.full((6, 6), np.nan)
    point = np.array([[float(X), float(Y), 0.0]])
    if not crs_wkt:
        return Terrain(Pose(None, point[0], np.eye(3), nan, "cartesian", None), dem)
    try:
        frame = GroundFrame.build(crs_wkt, point, "grid")
        return Terrain(Pose(None, point[0], np.eye(3), nan, "grid", frame), dem)
    except ResectError:  # a geographic CRS, a grid in feet…
        frame = GroundFrame.build(crs_wkt, point, "local")
        return Terrain(Pose(None, frame.to_solve(point)[0], np.eye(3), nan, "local", frame), dem)


class _Poly:
    """Ψ(u, v, z) = A(u, v) + z·B(u, v) with A of total degree ``deg`` and B of ``deg`` − 1 in
    the DEM's grid coordinates scaled to [−1, 1]: a least-squares fit to Ψ's exact values on a
    lattice, evaluated with one matrix product per batch of points (no gathers)."""

    def __init__(self, deg, centre, scale, coef):
        self.deg, self.centre, self.scale, self.coef = deg, centre, scale, coef
        self.na = (deg + 1) * (deg + 2) // 2

    @classmethod
    def fit(cls, uu, vv, zlo, zhi, lo, hi, deg, nx, ny):
        centre = np.array([0.5 * (nx - 1), 0.5 * (ny - 1)])
        scale = np.maximum(centre, 0.5)
        m = uu.size
        u = np.tile(uu.ravel(), 2)
        v = np.tile(vv.ravel(), 2)
        z = np.repeat([zlo, zhi], m)
        proto = cls(deg, centre, scale, None)
        T = proto._terms(u, v, z)
        W = np.concatenate([lo.reshape(-1, 3), hi.reshape(-1, 3)])
        coef, *_ = np.linalg.lstsq(T, W, rcond=None)
        return cls(deg, centre, scale, coef)

    def _powers(self, u, v):
        a = (np.asarray(u, dtype=float) - self.centre[0]) / self.scale[0]
        b = (np.asarray(v, dtype=float) - self.centre[1]) / self.scale[1]
        pa, pb = [np.ones_like(a)], [np.ones_like(b)]
        for _ in range(self.deg):
            pa.append(pa[-1] * a)
            pb.append(pb[-1] * b)
        return pa, pb

    def _monomials(self, pa, pb, deg):
        return [pa[i] * pb[j] for t in range(deg + 1) for i, j in ((t - k, k) for k in range(t + 1))]

    def _terms(self, u, v, z):
        pa, pb = self._powers(u, v)
        z = np.asarray(z, dtype=float)
        mono = self._monomials(pa, pb, self.deg)
        return np.stack(mono + [z * m for m in mono[: self.deg * (self.deg + 1) // 2]], -1)

    def value(self, u, v, z):
        """Ψ at the points: the terms accumulated one by one (no (n, terms) array)."""
        pa, pb = self._powers(u, v)
        z = np.asarray(z, dtype=float)
        c = self.coef
        nb = self.deg * (self.deg + 1) // 2
        out = np.empty(np.shape(pa[0]) + (3,))
        a_part = [None] * 3
        b_part = [None] * 3
        for k, (i, j) in enumerate((t - q, q) for t in range(self.deg + 1) for q in range(t + 1)):
            m = pa[i] * pb[j] if i and j else (pa[i] if j == 0 else pb[j])
            for ax in range(3):
                a_part[ax] = m * c[k, ax] if a_part[ax] is None else a_part[ax] + m * c[k, ax]
                if k < nb:
                    cb = c[self.na + k, ax]
                    b_part[ax] = m * cb if b_part[ax] is None else b_part[ax] + m * cb
        for ax in range(3):
            out[..., ax] = a_part[ax] + z * b_part[ax]
        return out

    def jacobian(self, u, v, z):
        pa, pb = self._powers(u, v)
        z = np.asarray(z, dtype=float)
        zero = np.zeros_like(pa[0])
        ia = [(t - k, k) for t in range(self.deg + 1) for k in range(t + 1)]
        nb = self.deg * (self.deg + 1) // 2
        du = [i * pa[i - 1] * pb[j] if i else zero for i, j in ia]
        dv = [j * pa[i] * pb[j - 1] if j else zero for i, j in ia]
        mono_b = self._monomials(pa, pb, self.deg)[:nb]
        Tu = np.stack(du + [z * m for m in du[:nb]], -1) / self.scale[0]
        Tv = np.stack(dv + [z * m for m in dv[:nb]], -1) / self.scale[1]
        Tz = np.stack([zero] * len(ia) + mono_b, -1)
        return np.stack([Tu @ self.coef, Tv @ self.coef, Tz @ self.coef], -1)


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
        note = [] if dem.crs is None else [("dem_crs_ignored", N_("{name}: the pose has no CRS; the DEM's "
                                                                  "coordinates are taken to be the "
                                                                  "control's").format(name=name))]
        return None, note
    if dem.crs is None:
        return None, [("dem_crs_assumed", N_("{name}: the DEM has no CRS; taken to be the control's, "
                                             "{label}").format(name=name, label=label(ctrl)))]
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
            assumed = N_("{name}: the DEM's CRS ({label}) is 2-D; its heights are taken to be in the "
                         "control's height system ({heights})")
            notes.append(("dem_heights_assumed", assumed.format(name=name, label=label(src),
                                                                heights=_heights_of(ctrl))))
        if same_h:
            return None, notes
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tr = Transformer.from_crs(src_h, dst_h, always_xy=True)
        notes.append(("dem_horizontal", N_("{name}: horizontal coordinates through PROJ: {how}").format(
            name=name, how=tr.description)))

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
        raise ResectError(N_("{name}: PROJ cannot transform the DEM's {label} to {label2} ({exc})").format(
                              name=name, label=label(src), label2=label(target), exc=exc),
                          field="dem", code="crs_transform") from None
    usable = [t for t in group.transformers if "ballpark" not in t.description.lower()]
    if not usable:
        grids = sorted({g.short_name for op in group.unavailable_operations for g in op.grids
                        if not g.available})
        need = N_(" (it needs the grid {grids}, which PROJ does not have)").format(
            grids=" or ".join(grids)) if grids else ""
        raise ResectError(N_("{name}: PROJ knows no transformation of the DEM's heights ({label}) to the "
                             "control's ({label2}){need}").format(
                              name=name, label=label(src), label2=label(target), need=need),
                          field="dem", code="crs_transform")
    tr = usable[0]
    notes.append(("dem_heights_converted", N_("{name}: heights converted to the control's height system "
                                              "({heights}) by PROJ: {how}").format(
                                                  name=name, heights=_heights_of(ctrl), how=tr.description)))
    scale = 1.0 if (ctrl.is_compound or len(ctrl.axis_info) == 3) else 1.0 / z_factor

    def full(x, y, z):
        X, Y, Z = tr.transform(*(np.asarray(c, dtype=float) for c in (x, y, z)))
        out = np.stack(np.broadcast_arrays(np.asarray(X, dtype=float), np.asarray(Y, dtype=float),
                                           np.asarray(Z, dtype=float) * scale), -1)
        if not np.all(np.isfinite(out)):
            raise ResectError(N_("{name}: PROJ cannot transform part of the DEM to {label} (outside the "
                                 "area of the transformation, or a grid it needs is missing)").format(
                                  name=name, label=label(target)), field="dem",
                              code="crs_transform")
        return out
    return full, notes


def _heights_of(crs) -> str:
    if crs.is_compound:
        return N_("{name} heights").format(name=crs.sub_crs_list[1].name)
    return N_("ellipsoidal heights")


__all__ = ["Terrain"]
