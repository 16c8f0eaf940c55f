"""The compiled engine (numba, the optional ``fast`` extra): one kernel call per chunk.

One compiled call per chunk (no GIL, so the worker threads over chunks run in parallel) takes
each image from the raw input to its result row: the numpy engine's fast-path acceptance with a
P3P seed instead of the two-iteration pyramid and, for the images it rejects or that are always
checked, the exact path's steps (the paper's pyramid, the adjustment, the P3P check with a
scalar Lambda Twist); an image that does not end converged there goes to the numpy exact path.
RESECT_BATCH_ENGINE=numpy (or ``engine="numpy"``) keeps the pure numpy path, which is the
tested reference.

The ``_k_*`` functions here and in the ``kernel_*`` modules are plain Python over scalars and
small arrays until :func:`_engine_kernel` compiles them; numba is imported there, not at import.
"""

from __future__ import annotations

import os
import sys
import types
from collections import namedtuple
from functools import cache

import numpy as np

from ..errors import ResectError
from ..starts import triples
from ..thresholds import (
    AMBIGUOUS_COST_RATIO,
    MAX_EXTRA_STARTS,
    NO_SOLUTION_RATIO,
    PRECISION_RATIO,
    SAME_BASIN,
)
from . import jit_cache, kernel_adjust, kernel_linalg, kernel_p3p, kernel_seeds
from .cameras import _camera_table
from .kernel_adjust import _k_cov, _k_front, _k_gn, _k_gn_normal
from .kernel_p3p import _k_p3p
from .kernel_seeds import _k_centroid2, _k_p3p_seed, _k_pyramid
from .numpy_engine import _FAST_MAX_ITER
from .statuses import _CODE, _PENDING, CONVERGED, STATUSES, TOO_FEW

_KERNEL = None
_DISPATCHERS = []  # the kernel and its helpers, compiled (for jit_cache.call_uncached_on_failure)

# status codes as module globals, which the compiled code takes as constants
_CONVERGED_CODE = _CODE[CONVERGED]
_TOO_FEW_CODE = _CODE[TOO_FEW]
_STATUS_NAMES = np.asarray(STATUSES)
# the τ screen (:func:`_k_tau_clean`) leaves to warnings.fill's numpy test every image with a
# point within this relative margin of the critical value
_TAU_MARGIN = 1e-6

# "auto": the compiled kernel for batches from AUTO_NUMBA_WARM_FROM images when the disk cache
# holds it (a fresh process pays ≈ 0.3 s to import numba and ≈ 0.3 s to load the kernel: the
# numpy engine's time for about a thousand images), and from AUTO_NUMBA_FROM when it would
# compile first (≈ 30 s, once per environment: the cache keeps it for every later process)
AUTO_NUMBA_FROM = 50_000
AUTO_NUMBA_WARM_FROM = 1_000

# the kernel's scratch arrays for images of at most n points, allocated once per chunk
_Workspace = namedtuple("_Workspace", "u cosm D2 S Nm gm Lm Q cands N6 g6 L6 st Q6 E Rt Ct Rc H Sc lam V N4 "
                                      "lam4 V4 y3 G3 Rp Cp vp wk")


def _engine_kernel(engine, B=None):
    """The compiled fast path, or None for the numpy path."""
    global _KERNEL
    if engine == "numpy" or (engine == "auto" and os.environ.get("RESECT_BATCH_ENGINE") == "numpy"):
        return None
    if engine == "auto" and _KERNEL is None and B is not None and (
            B < AUTO_NUMBA_WARM_FROM or (B < AUTO_NUMBA_FROM and not kernel_is_warm())):
        return None
    if _KERNEL is None:
        try:
            import numba
        except ImportError:
            if engine == "numba":
                raise ResectError(jit_cache.NEEDS_NUMBA, field="engine") from None
            _KERNEL = False
        else:
            # contract: fused multiply-adds (rounding-level differences only; 20–30 % faster
            # normal equations); no other fast-math flag (NaN/∞ tests must keep working).
            # Cached on disk (jit_cache): compiled once per machine and environment.
            jit = jit_cache.jit(numba, "solver", nogil=True, fastmath={"contract"})
            _compile_helpers(jit)  # first: the kernel resolves them when it is compiled
            _KERNEL = jit(_kernel_impl)
            _DISPATCHERS.append(_KERNEL)
    return _KERNEL or None


def kernel_is_warm() -> bool:
    """True when this process has the kernel already, or the disk cache holds it (no numba import)."""
    return bool(_KERNEL) or jit_cache.is_warm("solver", f"{__name__.rpartition('.')[2]}._kernel_impl")


# the modules whose _k_* functions the kernel calls, this one last
_KERNEL_MODULES = (kernel_linalg, kernel_p3p, kernel_seeds, kernel_adjust)


def _compile_helpers(jit):
    """Replace every ``_k_*`` function, in the module that defines it and in every module that
    imports it, by one compiled dispatcher: compiled code resolves the functions it calls as its
    module's globals, when it is compiled at its first call."""
    compiled = {}
    for module in _KERNEL_MODULES + (sys.modules[__name__],):
        for name, fn in list(vars(module).items()):
            if name.startswith("_k_") and isinstance(fn, types.FunctionType):
                if fn not in compiled:
                    compiled[fn] = jit(fn)
                    _DISPATCHERS.append(compiled[fn])
                setattr(module, name, compiled[fn])


class _Compiled:
    """The numba engine over one batch: each chunk in one kernel call, from the raw input to the
    result's rows (the kernel converts pixels, corrects distortion, picks the used points,
    solves and computes the residuals)."""

    def __init__(self, kernel, xy, P, mask, cams, unit, max_iter, check_up_to, out, screen):
        self.kernel, self.xy, self.P, self.mask, self.out = kernel, xy, P, mask, out
        self.table, self.cam_of = _camera_table(cams, len(xy))
        self.tri, self.ntri = _triples_table(xy.shape[1])
        self.pixels, self.max_iter, self.check_up_to = unit == "px", max_iter, check_up_to
        # the τ screen's critical value per number of used points and its least redundancy
        # number (warnings.screen_table: the snooping module stays out of the kernel's files)
        self.crit, self.min_red = screen

    def chunk(self, s, e):
        """Solve images s … e − 1 into ``out``; returns the rows left to the numpy exact path."""
        out = self.out
        status = np.empty(e - s, dtype=np.int8)
        jit_cache.call_uncached_on_failure(_DISPATCHERS, lambda: self.kernel(
            self.xy[s:e], self.P[s:e], self.mask[s:e], self.table, self.cam_of[s:e], self.pixels,
            self.max_iter, PRECISION_RATIO, self.check_up_to, self.tri, self.ntri, out.position[s:e],
            out.rotation[s:e], out.covariance[s:e], out.sigma0[s:e], out.residuals[s:e], status,
            out.iterations[s:e], out.n_used[s:e], out.checks.rivals[s:e], self.crit, self.min_red,
            out.checks.screened[s:e]))
        left = np.flatnonzero(status == _PENDING)
        status[left] = _CODE[TOO_FEW]  # a placeholder, overwritten by the exact path
        out.status[s:e] = _STATUS_NAMES[status]
        return left + s


@cache
def _triples_table(n):
    """:func:`.starts.triples` (m) for every m ≤ n as tri (n + 1, T, 3), padded, and counts
    (made once per n: a chunk of the command line's batch would spend a millisecond on it)."""
    sets = [triples(m) if m >= 3 else np.zeros((0, 3), dtype=np.int64) for m in range(n + 1)]
    T = max(len(t) for t in sets)
    tri = np.zeros((n + 1, T, 3), dtype=np.int64)
    for m, t in enumerate(sets):
        tri[m, :len(t)] = t
    return tri, np.array([len(t) for t in sets], dtype=np.int64)  # shared: never written


def _k_workspace(n):
    e = np.empty
    return _Workspace(e((n, 3)), e((n, n)), e((n, n)), e(n), e((n, n)), e(n), e((n, n)), e((n, 3)), e((3, 3)),
                      e((6, 6)), e(6), e((6, 6)), e(6), e((6, 6)), e((3, 3)), e((3, 3)), e(3), e((3, 3)),
                      e((3, 3)), e((3, 3)), e(3), e((3, 3)), e((4, 4)), e(4), e((4, 4)), e((3, 3)), e((3, 3)),
                      e((4, 3, 3)), e((4, 3)), np.empty(4, dtype=np.bool_), e((11, 3, 3)))


def _kernel_impl(xy, P, mask, cams, cam_of, pixels, max_iter, prec_ratio, check_up_to, tri, ntri, out_C,
                 out_R, out_cov, out_s0, out_res, out_status, out_its, out_nused, out_rivals, crit,
                 min_red, out_screened):
    """One chunk, every image from the raw input to its row of the result: the camera's pixel
    conversion and distortion correction, the used points, :func:`_k_fast` or else
    :func:`_k_exact`, and the residuals of every finite point.  ``cams`` (K, 13) camera table
    (:func:`.cameras._camera_table`), ``cam_of`` (B,) its row per image; ``tri[m, :ntri[m]]``
    :func:`.starts.triples` (m).  ``out_status``: a code of :data:`STATUSES`, or _PENDING for
    the images left to the numpy path (which then writes their rows).  ``out_rivals``: the other
    minima the P3P check found within AMBIGUOUS_COST_RATIO of the winner's cost; ``crit`` (n + 1,)
    the τ-test's critical value per number of used points, ``min_red`` the least redundancy
    number it tests (a point near it goes to the numpy test), ``out_screened`` 1 where
    :func:`_k_tau_clean` found no blunder (warnings.fill then skips the image's τ-test)."""
    B, n = xy.shape[0], xy.shape[1]
    obs = np.empty((n, 2))  # every point, corrected, relative to the principal point
    fin = np.empty(n, dtype=np.bool_)
    # the used points, compacted, and their ground coordinates, centred: coordinates by rows
    # (contiguous over the points; the normal equations' loop runs ≈ 25 % faster than on (n, 3))
    o = np.empty((2, n))
    X = np.empty((3, n))
    ws = _k_workspace(n)
    R = np.empty((3, 3))
    C = np.empty(3)
    A2 = np.empty((2, 6))
    AQ = np.empty((2, 6))
    for b in range(B):
        cam = cams[cam_of[b]]
        fb, x0, y0 = cam[0], cam[1], cam[2]
        m = 0
        g0 = g1 = g2 = 0.0
        for k in range(n):
            x, y = xy[b, k, 0], xy[b, k, 1]
            if pixels:  # Camera.pixel_to_photo
                x, y = (x - cam[10] / 2.0) * cam[8], (cam[11] / 2.0 - y) * cam[9]
            if cam[12] != 0.0:  # Camera.correct (Brown)
                xb, yb = x - x0, y - y0
                r2 = xb * xb + yb * yb
                radial = cam[3] * r2 + cam[4] * (r2 * r2) + cam[5] * (r2 * r2 * r2)
                x, y = (x + xb * radial + cam[6] * (r2 + 2 * xb * xb) + 2 * cam[7] * xb * yb,
                        y + yb * radial + 2 * cam[6] * xb * yb + cam[7] * (r2 + 2 * yb * yb))
            obs[k, 0], obs[k, 1] = x - x0, y - y0
            fin[k] = (np.isfinite(obs[k, 0]) and np.isfinite(obs[k, 1]) and np.isfinite(P[b, k, 0])
                      and np.isfinite(P[b, k, 1]) and np.isfinite(P[b, k, 2]))
            if fin[k] and mask[b, k]:
                o[0, m], o[1, m] = obs[k, 0], obs[k, 1]
                X[0, m], X[1, m], X[2, m] = P[b, k, 0], P[b, k, 1], P[b, k, 2]
                g0 += P[b, k, 0]
                g1 += P[b, k, 1]
                g2 += P[b, k, 2]
                m += 1
        out_nused[b] = m
        out_its[b] = 0
        out_rivals[b] = 0
        out_screened[b] = 0
        out_status[b] = _PENDING
        if m < 3:
            out_status[b] = _TOO_FEW_CODE
            _k_fill_nan(out_C, out_R, out_cov, out_s0, out_res, b)
            continue
        if m == 3:
            continue  # no redundancy: the numpy path (its P3P roots decide)
        g0, g1, g2 = g0 / m, g1 / m, g2 / m
        for k in range(m):
            X[0, k] -= g0
            X[1, k] -= g1
            X[2, k] -= g2
        # only clearly sound geometry here (the numpy path decides the borderline); more than
        # check_up_to points: the fast path first, the exact path for what it does not accept
        if not _k_clear_geometry(o, X, m):
            continue
        ok = False
        if m > check_up_to:
            ok, s0, its = _k_fast(o, X, fb, m, max_iter, prec_ratio, R, C, out_cov[b], ws.y3, ws.G3, ws.Rp,
                                  ws.Cp, ws.vp, ws.N4, ws.lam4, ws.V4, ws.wk, ws.N6, ws.g6, ws.L6, ws.st,
                                  ws.E, ws.Rt, ws.Ct, ws.Q6)
        if not ok:
            ok, s0, its, rivals = _k_exact(o, X, fb, m, max_iter, prec_ratio, check_up_to, tri[m, :ntri[m]],
                                           ws, R, C, out_cov[b])
            out_rivals[b] = rivals
        if not ok:
            continue
        out_status[b] = _CONVERGED_CODE
        for p in range(3):
            for q in range(3):
                out_R[b, p, q] = R[p, q]
        out_C[b, 0], out_C[b, 1], out_C[b, 2] = C[0] + g0, C[1] + g1, C[2] + g2
        out_s0[b] = s0
        out_its[b] = its
        # residuals of every finite point (used or not), as _solve_chunk computes them
        for k in range(n):
            if not fin[k]:
                out_res[b, k, 0] = out_res[b, k, 1] = np.nan
                continue
            d0, d1, d2 = P[b, k, 0] - out_C[b, 0], P[b, k, 1] - out_C[b, 1], P[b, k, 2] - out_C[b, 2]
            qx = R[0, 0] * d0 + R[1, 0] * d1 + R[2, 0] * d2
            qy = R[0, 1] * d0 + R[1, 1] * d1 + R[2, 1] * d2
            qz = R[0, 2] * d0 + R[1, 2] * d1 + R[2, 2] * d2
            fz = -fb / qz
            out_res[b, k, 0] = obs[k, 0] - qx * fz
            out_res[b, k, 1] = obs[k, 1] - qy * fz
        if m >= 5 and _k_tau_clean(P, b, out_C[b], R, fb, out_cov[b], s0, out_res, fin, mask, n, crit[m],
                                   min_red, A2, AQ):
            out_screened[b] = 1


def _k_tau_clean(P, b, C, R, fb, cov, s0, res, fin, mask, n, crit, min_red, A, AQ):
    """The τ-test per point of :func:`.warnings._tau` as a screen for one converged image: True
    where every used point's τ is below the critical value ``crit`` by more than _TAU_MARGIN (no
    blunder: nothing to name); False leaves the test to the numpy code, which decides (a
    candidate, a redundancy number near zero, anything not finite).  The same numbers as there:
    the Jacobian rows of :func:`.collinearity._camera_side` turned by Rᵀ, Q_vv,i = I − A_i·Σ·A_iᵀ/σ̂0²,
    T_i = v_iᵀ·Q_vv,i⁻¹·v_i, τ_i = √T_i/σ̂0.  ``A``, ``AQ`` (2, 6) scratch."""
    if not (s0 > 0.0 and np.isfinite(crit)):
        return False
    lim = crit * (1.0 - _TAU_MARGIN)
    inv = 1.0 / (s0 * s0)
    for k in range(n):
        if not (fin[k] and mask[b, k]):
            continue
        d0, d1, d2 = P[b, k, 0] - C[0], P[b, k, 1] - C[1], P[b, k, 2] - C[2]
        qx = R[0, 0] * d0 + R[1, 0] * d1 + R[2, 0] * d2
        qy = R[0, 1] * d0 + R[1, 1] * d1 + R[2, 1] * d2
        qz = R[0, 2] * d0 + R[1, 2] * d1 + R[2, 2] * d2
        iz = 1.0 / qz
        u, w = qx * iz, qy * iz
        fiz, fu, fw = fb * iz, fb * u, fb * w
        # camera-side rows (x∂C, x∂θ; y∂C, y∂θ), each turned by Rᵀ: (m·Rᵀ)_j = Σ_i m_i·R[j, i]
        for j in range(3):
            A[0, j] = fiz * R[j, 0] - fiz * u * R[j, 2]
            A[0, 3 + j] = -fu * w * R[j, 0] + (fb + fu * u) * R[j, 1] - fw * R[j, 2]
            A[1, j] = fiz * R[j, 1] - fiz * w * R[j, 2]
            A[1, 3 + j] = (-fb - fw * w) * R[j, 0] + fu * w * R[j, 1] + fu * R[j, 2]
        for r in range(2):
            for j in range(6):
                t = 0.0
                for i in range(6):
                    t += A[r, i] * cov[i, j]
                AQ[r, j] = t
        dxx = dyy = dxy = 0.0
        for j in range(6):
            dxx += AQ[0, j] * A[0, j]
            dyy += AQ[1, j] * A[1, j]
            dxy += AQ[0, j] * A[1, j]
        qa, qd, qb = 1.0 - dxx * inv, 1.0 - dyy * inv, -dxy * inv
        if not (qa > 2.0 * min_red and qd > 2.0 * min_red):
            return False
        vx, vy = res[b, k, 0], res[b, k, 1]
        T = (qd * vx * vx - 2.0 * qb * vx * vy + qa * vy * vy) / (qa * qd - qb * qb)
        if not (np.sqrt(max(T, 0.0)) / s0 <= lim):
            return False
    return True


def _k_fill_nan(out_C, out_R, out_cov, out_s0, out_res, b):
    out_C[b] = np.nan
    out_R[b] = np.nan
    out_cov[b] = np.nan
    out_s0[b] = np.nan
    out_res[b] = np.nan


def _k_fast(o, X, fb, m, max_iter, prec_ratio, R, C, cov, y3, G3, Rp, Cp, vp, N4, lam4, V4, wk, N6, g6, L6,
            st, E, Rt, Ct, Q6):
    """The fast path for one image of m used points (o relative to the principal point, X
    centred) → (accepted, σ0, iterations), R, C, cov: the P3P seed and Gauss–Newton, accepted
    where converged, σ0 ≤ prec_ratio·f and every point in front — the single solve would run no
    P3P check there, so this is its minimum.  (Arrays, not the workspace tuple: passing a tuple
    of 31 arrays costs ≈ 0.6 µs a call.)"""
    if not _k_p3p_seed(o, X, fb, m, y3, G3, Rp, Cp, vp, N4, lam4, V4, wk, N6, g6, R, C):
        return False, 0.0, 0
    cost, conv, its, fresh = _k_gn(o, X, fb, R, C, m, min(max_iter, _FAST_MAX_ITER), N6, g6, L6, st, E, Rt,
                                   Ct)
    s0 = np.sqrt(cost / (2 * m - 6))
    if conv and s0 <= prec_ratio * fb and _k_front(X, R, C, m) and _k_cov(o, X, fb, R, C, m, s0, N6, g6, L6,
                                                                          Q6, cov, fresh):
        return True, s0, its
    return False, 0.0, 0


def _k_exact(o, X, fb, m, max_iter, prec_ratio, check_up_to, tri, ws, R, C, cov):
    """The exact path for one image → (decided, σ0, iterations, rivals), R, C, cov: the paper's pyramid,
    its adjustment and, for at most ``check_up_to`` points or a suspicious fit,
    :func:`.numpy_engine._p3p_check`'s P3P starts.  Not decided: not converged, behind or no consistent fit
    there (left to the numpy path)."""
    r = 2 * m - 6
    if not _k_pyramid(o, X, fb, m, max_iter, ws, R, C):
        return False, 0.0, 0, 0
    cost, conv, its, _ = _k_gn(o, X, fb, R, C, m, max_iter, ws.N6, ws.g6, ws.L6, ws.st, ws.E, ws.Rt, ws.Ct)
    s0 = np.sqrt(cost / r)
    suspicious = not conv or not np.isfinite(cost) or s0 > prec_ratio * fb
    rivals = 0
    if suspicious or m <= check_up_to:
        cost, conv, its, rivals = _k_check(o, X, fb, m, tri, R, C, cost, conv, its, max_iter, ws.N6, ws.g6,
                                           ws.L6, ws.st, ws.E, ws.Rt, ws.Ct, ws.N4, ws.lam4, ws.V4)
        s0 = np.sqrt(cost / r)
    # the single solve's checks: converged, every point in front, a consistent fit
    if not (conv and _k_front(X, R, C, m) and s0 <= NO_SOLUTION_RATIO * fb):
        return False, 0.0, 0, 0
    if not _k_cov(o, X, fb, R, C, m, s0, ws.N6, ws.g6, ws.L6, ws.Q6, cov, False):
        return False, 0.0, 0, 0
    return True, s0, its, rivals


def _k_clear_geometry(o, X, m):
    """True where the geometry is clearly sound — a sufficient test, stricter than
    :func:`.numpy_engine._check_geometry`'s, without eigen-solves: no two points closer than 1e-8 of twice
    the largest distance from the centroid (image and ground; ≥ the extent, 1e-9 of it there),
    and scatter eigenvalue ratios above 1e-11 (1e-12 there) by the invariants: for symmetric
    S ≥ 0 with eigenvalues λ0 ≤ λ1 ≤ λ2, λ1/λ2 ≥ c2/(3 tr²) (c2 the sum of the principal 2×2
    minors), for 2×2 λ_small/λ_big ≥ det/tr²."""
    cx, cy = _k_centroid2(o, m)
    ri = rg = 0.0  # X is centred
    for k in range(m):
        ri = max(ri, (o[0, k] - cx) ** 2 + (o[1, k] - cy) ** 2)
        rg = max(rg, X[0, k] ** 2 + X[1, k] ** 2 + X[2, k] ** 2)
    ti, tg = 4e-16 * ri, 4e-16 * rg
    close = 0  # pairs too close (image or ground)
    for i in range(m):
        for j in range(i + 1, m):
            dg = (X[0, i] - X[0, j]) ** 2 + (X[1, i] - X[1, j]) ** 2 + (X[2, i] - X[2, j]) ** 2
            di = (o[0, i] - o[0, j]) ** 2 + (o[1, i] - o[1, j]) ** 2
            close += (dg <= tg) + (di <= ti)
    if close or not (ri > 0 and rg > 0):
        return False
    a = bb = c = 0.0
    for k in range(m):
        ex, ey = o[0, k] - cx, o[1, k] - cy
        a += ex * ex
        bb += ex * ey
        c += ey * ey
    if not (a * c - bb * bb > 1e-11 * (a + c) ** 2):
        return False
    s00 = s01 = s02 = s11 = s12 = s22 = 0.0
    for k in range(m):  # X is centred
        s00 += X[0, k] * X[0, k]
        s01 += X[0, k] * X[1, k]
        s02 += X[0, k] * X[2, k]
        s11 += X[1, k] * X[1, k]
        s12 += X[1, k] * X[2, k]
        s22 += X[2, k] * X[2, k]
    c2 = (s00 * s11 - s01 * s01) + (s00 * s22 - s02 * s02) + (s11 * s22 - s12 * s12)
    return c2 > 3e-11 * (s00 + s11 + s22) ** 2


def _k_same(R1, C1, R2, C2, scale, tol, strict):
    d = 0.0
    for p in range(3):
        for q in range(3):
            d = max(d, abs(R1[p, q] - R2[p, q]))
    dc = np.sqrt((C1[0] - C2[0]) ** 2 + (C1[1] - C2[1]) ** 2 + (C1[2] - C2[2]) ** 2)
    if strict:
        return d < tol and dc < tol * scale
    return d <= tol and dc <= tol * scale


def _k_check(o, X, fb, m, tri, R, C, cost, conv, its, max_iter, N6, g6, L6, st, E, Rt, Ct, N4,
             lam4, V4):
    """:func:`.numpy_engine._p3p_check` for one image: (R, C) the seed's adjustment, replaced in place by the
    winner → (cost, converged, iterations, the other minima within AMBIGUOUS_COST_RATIO of its cost)."""
    T = tri.shape[0]
    K = 4 * T
    RK = np.empty((K, 3, 3))
    CK = np.empty((K, 3))
    score = np.empty(K)
    front = np.empty(K, dtype=np.bool_)
    y = np.empty((3, 3))
    Gt = np.empty((3, 3))
    Rp = np.empty((4, 3, 3))
    Cp = np.empty((4, 3))
    vp = np.empty(4, dtype=np.bool_)
    wk = np.empty((11, 3, 3))
    nc = 0
    for t in range(T):
        for i in range(3):
            k = tri[t, i]
            nv = np.sqrt(o[0, k] ** 2 + o[1, k] ** 2 + fb * fb)
            y[i, 0], y[i, 1], y[i, 2] = o[0, k] / nv, o[1, k] / nv, -fb / nv
            Gt[i, 0], Gt[i, 1], Gt[i, 2] = X[0, k], X[1, k], X[2, k]
        _k_p3p(y, Gt, Rp, Cp, vp, N4, lam4, V4, wk)
        for rt in range(4):
            if not vp[rt]:
                continue
            RK[nc] = Rp[rt]
            CK[nc] = Cp[rt]
            # starts.reprojection_cost: scored on every point
            score[nc] = _k_gn_normal(o, X, fb, Rp[rt], Cp[rt], m, N6, g6, False)
            front[nc] = _k_front(X, Rp[rt], Cp[rt], m)
            nc += 1
    # in front first, each group by cost, ties in the order found (np.lexsort, stable)
    order = np.empty(nc, dtype=np.int64)
    for k in range(nc):
        kv = score[k] if score[k] == score[k] else np.inf
        j = k
        while j > 0:
            a_ = order[j - 1]
            ka = score[a_] if score[a_] == score[a_] else np.inf
            if not ((front[k] and not front[a_]) or (front[k] == front[a_] and kv < ka)):
                break
            order[j] = a_
            j -= 1
        order[j] = k
    smax = 0.0
    for k in range(m):
        smax = max(smax, (X[0, k] - C[0]) ** 2 + (X[1, k] - C[1]) ** 2 + (X[2, k] - C[2]) ** 2)
    scale = np.sqrt(smax)
    best_ok = conv and _k_front(X, R, C, m)
    bound = AMBIGUOUS_COST_RATIO * cost if best_ok else np.inf
    need = MAX_EXTRA_STARTS
    picks = np.empty(need, dtype=np.int64)
    npick = 0
    for oi in range(nc):
        if npick >= need:
            break
        k = order[oi]
        if not (front[k] and score[k] <= bound):
            continue
        fresh = True
        for p in range(npick):
            if _k_same(RK[k], CK[k], RK[picks[p]], CK[picks[p]], scale, 1e-4, False):
                fresh = False
                break
        if fresh:
            picks[npick] = k
            npick += 1
    # slots: 0 = the seed's adjustment (when converged and in front), 1… = accepted P3P minima
    SR = np.empty((need + 1, 3, 3))
    SC = np.empty((need + 1, 3))
    Scost = np.empty(need + 1)
    Sits = np.empty(need + 1, dtype=np.int64)
    SR[0] = R
    SC[0] = C
    Scost[0] = cost
    Sits[0] = its
    nslot = 1
    Ra = np.empty((3, 3))
    Ca = np.empty(3)
    for p in range(npick):
        k = picks[p]
        skip = False
        for s in range(nslot):
            if (s > 0 or best_ok) and _k_same(SR[s], SC[s], RK[k], CK[k], scale, SAME_BASIN, True):
                skip = True
        if skip:
            continue
        Ra[:, :] = RK[k]
        Ca[:] = CK[k]
        ca, cva, ita, _ = _k_gn(o, X, fb, Ra, Ca, m, max_iter, N6, g6, L6, st, E, Rt, Ct)
        if not (cva and _k_front(X, Ra, Ca, m)):
            continue
        dup = False
        for s in range(nslot):
            if (s > 0 or best_ok) and _k_same(SR[s], SC[s], Ra, Ca, scale, 1e-5, True):
                dup = True
        if dup:
            continue
        SR[nslot] = Ra
        SC[nslot] = Ca
        Scost[nslot] = ca
        Sits[nslot] = ita
        nslot += 1
    win = -1
    for s in range(nslot):
        if (s > 0 or best_ok) and (win < 0 or Scost[s] < Scost[win]):
            win = s
    if win >= 0:
        R[:, :] = SR[win]
        C[:] = SC[win]
        rivals = 0
        for s in range(nslot):
            if s != win and (s > 0 or best_ok) and Scost[s] <= AMBIGUOUS_COST_RATIO * max(Scost[win], 1e-300):
                rivals += 1
        return Scost[win], True if win > 0 else conv, Sits[win], rivals
    # nothing converged in front: the best candidate with points behind, kept if it fits better
    for oi in range(nc):
        k = order[oi]
        if front[k]:
            continue
        Ra[:, :] = RK[k]
        Ca[:] = CK[k]
        ca, cva, ita, _ = _k_gn(o, X, fb, Ra, Ca, m, max_iter, N6, g6, L6, st, E, Rt, Ct)
        if cva and ca < cost:
            R[:, :] = Ra
            C[:] = Ca
            return ca, True, ita, 0
        break
    return cost, conv, its, 0
