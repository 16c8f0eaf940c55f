"""Batch resection: :func:`solve_batch` runs :func:`.solver.solve`'s algorithm on B images at once.

The same steps as the single solve, vectorised over the batch: the geometry checks, the pyramid
seed (cosine-law least squares as batched normal equations, eq. 5–7; the centre from the
distance equations from the paper's start and the trilateration candidates, eq. 1–4; the
attitude by Procrustes, eq. 8), the collinearity Gauss–Newton with per-image damping and
convergence masks, and — for the images :func:`.solver.solve` checks (few points, or a
suspicious result) — the independent P3P starts of :mod:`.starts`, lowest cost wins.

Internally every array keeps the batch axis *last* (structure of arrays: ``X[k]`` is the k-th
coordinate of every point of every image, shape (n, B)), so that each step is a handful of
element-wise numpy operations over long contiguous arrays; small linear systems (3×3 … n×n)
are solved by an unrolled Cholesky over those arrays instead of one LAPACK call per image.

With numba (the ``fast`` extra, ``engine="numba"``) one compiled loop per chunk makes the same
decisions image by image, with a P3P seed on the fast path (the ``_k_*`` functions at the end).

One bad image never raises: each image gets a status (:data:`STATUSES`) and a message.
"""

from __future__ import annotations

import os
from collections import namedtuple
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Union

import numpy as np

from . import minimal as _minimal
from . import thresholds as _single
from .camera import Camera
from .errors import ResectError
from .minimal import p3p_batch
from .rotation import angle_jacobian, angles_from_matrix, to_unit
from .starts import triples

CONVERGED = "converged"
TOO_FEW = "too_few_points"
DEGENERATE = "degenerate"
NO_SOLUTION = "no_solution"
NOT_CONVERGED = "not_converged"
BEHIND = "behind_camera"
STATUSES = (CONVERGED, TOO_FEW, DEGENERATE, NO_SOLUTION, NOT_CONVERGED, BEHIND)
_CODE = {s: k for k, s in enumerate(STATUSES)}
_PENDING = -1  # left by the compiled fast path to the exact numpy path
_MESSAGES = {
    CONVERGED: "",
    TOO_FEW: "fewer than 3 usable control points",
    DEGENERATE: "control points coincide or lie on one line (ground or image)",
    NO_SOLUTION: "no consistent pose (the pyramid found no centre, or the rays fit badly)",
    NOT_CONVERGED: "the collinearity adjustment did not converge",
    BEHIND: "a control point is behind the camera in the only solution found",
}
# the images of one chunk share the temporary arrays; 8192 images of 8 points keep them in cache
DEFAULT_CHUNK = 8192
# the smallest chunk a batch is split into so that every worker thread has one
_MIN_SHARE = 256
# P3P checks run on sub-chunks: 12 triples × 4 roots per image make large temporaries
_P3P_CHUNK = 1024
# Cholesky pivots below this (relative to the diagonal) count as singular
_PIVOT_TOL = 1e-300
# iterations of the cosine law and of the centre in the numpy engine's fast seed (see _pyramid)
_FAST_ITER = 2
# Gauss–Newton iterations on the fast path before an image is handed to the exact path
_FAST_MAX_ITER = 12


@dataclass(frozen=True)
class BatchResult:
    """B solved images.  Rows whose ``status`` is not ``converged`` hold NaN.

    ``position`` (B, 3), ``rotation`` (B, 3, 3) in the control's frame; ``covariance`` (B, 6, 6)
    over [Xs, Ys, Zs, θx, θy, θz] exactly as :class:`.results.Resection` (θ a small rotation on the
    ground side); ``sigma0`` (B,) mm; ``residuals`` (B, n, 2) observed − computed, photo mm, for
    every point with finite coordinates (NaN elsewhere); ``status`` (B,) strings of
    :data:`STATUSES`; ``iterations`` and ``n_used`` (B,).
    """

    position: np.ndarray
    rotation: np.ndarray
    covariance: np.ndarray
    sigma0: np.ndarray
    residuals: np.ndarray
    status: np.ndarray
    iterations: np.ndarray
    n_used: np.ndarray

    def __len__(self):
        return len(self.status)

    @property
    def ok(self) -> np.ndarray:
        return self.status == CONVERGED

    @property
    def messages(self):
        return tuple(_MESSAGES[s] for s in self.status)

    @property
    def position_std(self) -> np.ndarray:
        return np.sqrt(np.abs(np.diagonal(self.covariance, axis1=1, axis2=2)[:, :3]))

    def angles(self, convention: str = "pok", unit: str = "rad") -> np.ndarray:
        return to_unit(angles_from_matrix(self.rotation, convention), unit)

    def elements_covariance(self, convention: str = "pok") -> np.ndarray:
        """(B, 6, 6) covariance of [Xs, Ys, Zs, angles of ``convention`` in rad]."""
        R = np.where(self.ok[:, None, None], self.rotation, np.eye(3))
        T = np.broadcast_to(np.eye(6), (len(self), 6, 6)).copy()
        T[:, 3:, 3:] = angle_jacobian(R, convention)
        return T @ self.covariance @ np.swapaxes(T, 1, 2)

    def angles_std(self, convention: str = "pok", unit: str = "rad") -> np.ndarray:
        cov = self.elements_covariance(convention)
        return to_unit(np.sqrt(np.abs(np.diagonal(cov, axis1=1, axis2=2)[:, 3:])), unit)


def solve_batch(image_xy, ground_xyz, camera: Union[Camera, Sequence[Camera]], mask=None, *,
                unit: str = "mm", max_iter: int = 50, chunk_size: int = DEFAULT_CHUNK,
                threads: Optional[int] = None, check_up_to: Optional[int] = None,
                progress: Optional[Callable[[int], None]] = None, engine: str = "auto") -> BatchResult:
    """Exterior orientation of B images: the answer of :func:`.solver.solve` for each.

    ``image_xy`` (B, n, 2): photo mm (``unit="mm"``) or pixels (``unit="px"``, the camera needs
    pixel geometry), measured (the camera's distortion is corrected here); ``ground_xyz``
    (B, n, 3) in a Cartesian frame; ``camera``: one :class:`Camera` or a sequence of B;
    ``mask`` (B, n) bool, True where a point is used (default: every point with finite
    coordinates; non-finite points are always left out).
    ``check_up_to``: the independent P3P starts are tried for every image with at most this many
    points (default :data:`.thresholds.CHECK_ALWAYS_UP_TO`, which makes the answer equal the single
    solve's; lower it for speed — suspicious results are always checked).
    ``threads``: worker threads over chunks (numpy releases the GIL; default the CPU count).
    ``progress``: called with the number of images finished after each chunk.
    ``engine``: ``auto`` (the compiled fast path when numba is installed — the ``fast`` extra —
    and B ≥ :data:`AUTO_NUMBA_FROM` or it is compiled already, unless RESECT_BATCH_ENGINE=numpy),
    ``numpy`` or ``numba``; the answers are the same.
    """
    xy = np.ascontiguousarray(image_xy, dtype=float)
    P = np.ascontiguousarray(ground_xyz, dtype=float)
    if xy.ndim != 3 or xy.shape[2] != 2 or P.shape != xy.shape[:2] + (3,):
        raise ResectError(f"solve_batch: image_xy must be (B, n, 2) and ground_xyz (B, n, 3), got "
                          f"{xy.shape} and {P.shape}", field="image_xy")
    B, n = xy.shape[:2]
    if unit not in ("mm", "px"):
        raise ResectError(f"solve_batch: unknown image unit {unit!r} (use mm or px)", field="unit")
    cameras = _camera_groups(camera, B, unit)
    if mask is None:
        mask = np.ones((B, n), dtype=bool)
    mask = np.ascontiguousarray(mask, dtype=bool)
    if mask.shape != (B, n):
        raise ResectError(f"solve_batch: mask must be (B, n) = {(B, n)}, got {mask.shape}", field="mask")
    if check_up_to is None:
        check_up_to = _single.CHECK_ALWAYS_UP_TO
    if engine not in ("auto", "numpy", "numba"):
        raise ResectError(f"solve_batch: unknown engine {engine!r} (use auto, numpy or numba)",
                          field="engine")
    kernel = _engine_kernel(engine, B)
    # every chunk writes all its rows of these (NaN where not converged): no fill here, the
    # pages are first touched by the worker threads
    out = BatchResult(position=np.empty((B, 3)), rotation=np.empty((B, 3, 3)),
                      covariance=np.empty((B, 6, 6)), sigma0=np.empty(B),
                      residuals=np.empty((B, n, 2)), status=np.empty(B, dtype="<U14"),
                      iterations=np.zeros(B, dtype=np.int64), n_used=np.zeros(B, dtype=np.int64))
    chunk_size = max(1, int(chunk_size))
    nthreads = max(1, int(threads or os.cpu_count() or 1))
    if B < nthreads * chunk_size:
        # fewer images than full chunks for every thread: share them out (not below
        # _MIN_SHARE images a chunk, where the per-chunk overhead would dominate)
        chunk_size = min(chunk_size, max(_MIN_SHARE, -(-B // nthreads)))
    bounds = [(s, min(B, s + chunk_size)) for s in range(0, B, chunk_size)]

    pending = []
    if kernel is not None:
        compiled = _Compiled(kernel, xy, P, mask, cameras, unit, max_iter, check_up_to, out)

    def run(bound):
        s, e = bound
        if kernel is not None:
            left = compiled.chunk(s, e)
        else:
            left = ()
            _solve_chunk(xy[s:e], P[s:e], mask[s:e], cameras[s:e], unit, max_iter, check_up_to, out,
                         np.arange(s, e))
        if len(left):
            pending.append(left)
        return e - s

    workers = max(1, min(nthreads, len(bounds)))
    if workers == 1:
        for b in bounds:
            done = run(b)
            if progress:
                progress(done)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            for done in pool.map(run, bounds):
                if progress:
                    progress(done)
    if pending:
        # the images the compiled path left to the exact numpy path, solved together: its
        # per-call overhead is paid once for all of them, not once per chunk
        rows = np.sort(np.concatenate(pending))
        step = min(chunk_size, -(-rows.size // workers))
        parts = [rows[s:s + step] for s in range(0, rows.size, step)]

        def exact(r):
            _solve_chunk(xy[r], P[r], mask[r], cameras[r], unit, max_iter, check_up_to, out, r, exact=True)

        if workers == 1 or len(parts) == 1:
            for r in parts:
                exact(r)
        else:
            with ThreadPoolExecutor(max_workers=workers) as pool:
                list(pool.map(exact, parts))
    return out


class _OneCamera:
    """B images that share one camera (slices like the object array of several cameras)."""

    def __init__(self, camera):
        self.camera = camera

    def __getitem__(self, _):
        return self


def _camera_groups(camera, B, unit):
    """The shared camera, or an object array of B cameras."""
    if isinstance(camera, Camera):
        cams, distinct = _OneCamera(camera), [camera]
    else:
        seq = list(camera)
        if len(seq) != B or not all(isinstance(c, Camera) for c in seq):
            raise ResectError(f"solve_batch: give one Camera or a sequence of {B} (one per image)",
                              field="camera")
        cams = np.empty(B, dtype=object)
        cams[:] = seq
        distinct = set(seq)
    if unit == "px":
        for cam in distinct:
            if not cam.has_pixel_geometry:
                raise ResectError("camera: pixel coordinates (col, row) need pixel_size, width and "
                                  "height", field="pixel_size")
    return cams


class _Compiled:
    """The numba engine over one batch: each chunk in one kernel call, from the raw input to the
    result's rows (the kernel converts pixels, corrects distortion, picks the used points,
    solves and computes the residuals)."""

    def __init__(self, kernel, xy, P, mask, cams, unit, max_iter, check_up_to, out):
        self.kernel, self.xy, self.P, self.mask, self.out = kernel, xy, P, mask, out
        self.table, self.cam_of = _camera_table(cams, len(xy))
        self.tri, self.ntri = _triples_table(xy.shape[1])
        self.pixels, self.max_iter, self.check_up_to = unit == "px", max_iter, check_up_to

    def chunk(self, s, e):
        """Solve images s … e − 1 into ``out``; returns the rows left to the numpy exact path."""
        out = self.out
        status = np.empty(e - s, dtype=np.int8)
        self.kernel(self.xy[s:e], self.P[s:e], self.mask[s:e], self.table, self.cam_of[s:e], self.pixels,
                    self.max_iter, _single.PRECISION_RATIO, self.check_up_to, self.tri, self.ntri,
                    out.position[s:e], out.rotation[s:e], out.covariance[s:e], out.sigma0[s:e],
                    out.residuals[s:e], status, out.iterations[s:e], out.n_used[s:e])
        left = np.flatnonzero(status == _PENDING)
        status[left] = _CODE[TOO_FEW]  # a placeholder, overwritten by the exact path
        out.status[s:e] = _STATUS_NAMES[status]
        return left + s


_STATUS_NAMES = np.asarray(STATUSES)
# the camera table's columns (one row per distinct camera) for the kernel
_CAMERA_COLUMNS = ("f", "x0", "y0", "k1", "k2", "k3", "p1", "p2", "px", "py", "width", "height", "distorted")


def _camera_table(cams, B):
    """(K, 13) rows of :data:`_CAMERA_COLUMNS` and the row of each of the B images."""
    if isinstance(cams, _OneCamera):
        distinct, cam_of = [cams.camera], np.zeros(B, dtype=np.int64)
    else:
        index = {}
        cam_of = np.array([index.setdefault(id(c), len(index)) for c in cams], dtype=np.int64)
        first = {}
        for c in cams:
            first.setdefault(id(c), c)
        distinct = list(first.values())
    rows = []
    for c in distinct:
        d = c.distortion
        px, py = c.pixel_size if c.pixel_size is not None else (0.0, 0.0)
        rows.append([c.focal_length, *c.principal_point, d.k1, d.k2, d.k3, d.p1, d.p2, px, py,
                     c.width or 0.0, c.height or 0.0, 0.0 if d.is_zero else 1.0])
    return np.array(rows, dtype=float), cam_of


def _triples_table(n):
    """:func:`.starts.triples` (m) for every m ≤ n as tri (n + 1, T, 3), padded, and counts."""
    sets = [triples(m) if m >= 3 else np.zeros((0, 3), dtype=np.int64) for m in range(n + 1)]
    T = max(len(t) for t in sets)
    tri = np.zeros((n + 1, T, 3), dtype=np.int64)
    for m, t in enumerate(sets):
        tri[m, :len(t)] = t
    return tri, np.array([len(t) for t in sets], dtype=np.int64)


# ------------------------------------------------------------------------------ one chunk
def _solve_chunk(xy, P, mask, cams, unit, max_iter, check_up_to, out, rows_out, exact=False):
    """Solve the images into ``out``'s rows ``rows_out`` with the numpy engine.  ``exact``:
    images the compiled path left, straight to the exact path."""
    Bc, n = xy.shape[:2]
    obs = np.empty_like(xy)
    f = np.empty(Bc)
    if isinstance(cams, _OneCamera):
        groups = [(cams.camera, slice(None))]
    else:
        found = {}
        for k, cam in enumerate(cams):
            found.setdefault(id(cam), (cam, []))[1].append(k)
        groups = [(cam, np.asarray(idx)) for cam, idx in found.values()]
    for cam, idx in groups:
        raw = xy[idx]
        with np.errstate(invalid="ignore"):
            photo = raw if unit == "mm" else cam.pixel_to_photo(raw)
            obs[idx] = cam.correct(photo) - np.asarray(cam.principal_point)
        f[idx] = cam.focal_length
    finite = np.all(np.isfinite(obs), -1) & np.all(np.isfinite(P), -1)
    used = mask & finite
    n_used = used.sum(1)
    status = np.full(Bc, _CODE[TOO_FEW], dtype=np.int8)
    R_out = np.full((Bc, 3, 3), np.nan)
    C_out = np.full((Bc, 3), np.nan)
    cov_out = np.full((Bc, 6, 6), np.nan)
    s0_out = np.full(Bc, np.nan)
    it_out = np.zeros(Bc, dtype=np.int64)
    # images with the same number of used points are solved together, used points first
    every = bool(used.all())  # the common case: no gathering needed
    order = None if every else np.argsort(~used, axis=1, kind="stable")
    for m in np.unique(n_used[n_used >= 3]):
        rows = np.flatnonzero(n_used == m)
        if every:
            o, G = obs, P
        else:
            sel = order[rows, :m]
            o = np.take_along_axis(obs[rows], sel[..., None], 1)
            G = np.take_along_axis(P[rows], sel[..., None], 1)
        origin = G.mean(1)
        G = G - origin[:, None]
        res = _solve_dense(o, G, f[rows], max_iter, check_up_to, exact)
        status[rows] = res["status"]
        good = res["status"] == _CODE[CONVERGED]
        R_out[rows[good]] = res["R"][good]
        C_out[rows[good]] = res["C"][good] + origin[good]
        cov_out[rows[good]] = res["cov"][good]
        s0_out[rows[good]] = res["sigma0"][good]
        it_out[rows] = res["iterations"]
    sl = rows_out
    out.position[sl] = C_out
    out.rotation[sl] = R_out
    out.covariance[sl] = cov_out
    out.sigma0[sl] = s0_out
    out.iterations[sl] = it_out
    out.n_used[sl] = n_used
    out.status[sl] = np.asarray(STATUSES)[status]
    # residuals of every finite point (used or not), as the single solve reports them
    out.residuals[sl] = np.nan
    ok = status == _CODE[CONVERGED]
    if ok.all():
        ok = slice(None)  # views instead of copies
    if isinstance(ok, slice) or ok.any():
        d = P[ok] - C_out[ok][:, None]
        q = [np.einsum("bj,bnj->bn", R_out[ok][:, :, i], d) for i in range(3)]
        with np.errstate(invalid="ignore", divide="ignore"):
            fz = -f[ok][:, None] / q[2]
            v = obs[ok] - np.stack([q[0] * fz, q[1] * fz], -1)
        if not finite.all():
            v[~finite[ok]] = np.nan
        out.residuals[sl[ok]] = v


def _solve_dense(obs, G, f, max_iter, check_up_to, exact=False):
    """Images of m used points each: obs (B, m, 2) relative to the principal point, G (B, m, 3)
    centred.  Returns arrays R (B,3,3), C (B,3) centred, cov, sigma0, status codes, iterations.
    ``exact``: images the compiled path left, straight to the exact path."""
    B, m = obs.shape[:2]
    status = np.full(B, _CODE[CONVERGED], dtype=np.int8)
    R, C, cov, sigma0 = (np.full(shape, np.nan) for shape in ((B, 3, 3), (B, 3), (B, 6, 6), B))
    iterations = np.zeros(B, dtype=np.int64)
    fast = m > max(check_up_to, 3) and not exact
    degenerate, lam, Vt = _check_geometry(obs, G)
    status[degenerate] = _CODE[DEGENERATE]
    live = np.flatnonzero(~degenerate)
    if live.size and fast:
        # no P3P check unless suspicious: a cheap seed first; the images whose adjustment from
        # it is not clean (not converged, suspicious fit, a point behind) take the exact path
        with np.errstate(all="ignore"):
            done = _fast_path(obs[live], G[live], f[live], lam[live], Vt[live], max_iter)
        acc = done["accepted"]
        k = live[acc]
        status[k] = _CODE[CONVERGED]
        R[k], C[k], cov[k], sigma0[k] = done["R"], done["C"], done["cov"], done["sigma0"]
        iterations[k] = done["iterations"]
        live = live[~acc]
    if live.size:
        with np.errstate(all="ignore"):
            ok, Rs, Cs = _pyramid(obs[live], G[live], f[live], lam[live], Vt[live], max_iter)
        status[live[~ok]] = _CODE[NO_SOLUTION]
        live = live[ok]
    if live.size:
        with np.errstate(all="ignore"):
            r = _adjust_checked(obs[live], G[live], f[live], Rs[ok], Cs[ok], max_iter, check_up_to)
        status[live] = r["status"]
        R[live], C[live], cov[live], sigma0[live] = r["R"], r["C"], r["cov"], r["sigma0"]
        iterations[live] = r["iterations"]
    return {"R": R, "C": C, "cov": cov, "sigma0": sigma0, "status": status, "iterations": iterations}


def _fast_path(obs, G, f, lam, Vt, max_iter):
    """The adjustment from the fast seed; accepted where the single solve would run no check
    (converged, σ0 ≤ PRECISION_RATIO·f, every point in front) — the same minimum."""
    B, m = obs.shape[:2]
    ok, Rs, Cs = _pyramid(obs, G, f, lam, Vt, max_iter, fast=True)
    sc = _Scene(obs, G, f)
    R0 = np.moveaxis(Rs, 0, -1)
    C0 = Cs.T.copy()
    R0[:, :, ~ok] = np.eye(3)[:, :, None]
    C0[:, ~ok] = 0.0
    # from a good seed the adjustment converges in a few iterations; the slow tail (a wrong
    # basin, or no convergence) goes to the exact path anyway, so it is cut off early here
    R, C, cost, conv, its = _gauss_newton(sc, R0, C0, min(max_iter, _FAST_MAX_ITER))
    r = 2 * m - 6
    with np.errstate(invalid="ignore"):
        s0 = np.sqrt(cost / r)
        clean = ok & conv & np.isfinite(cost) & (s0 <= _single.PRECISION_RATIO * f)
    a = np.flatnonzero(clean)
    cov, sigma0, qz = _finish(sc.take(a), R[:, :, a], C[:, a], cost[a])
    front = np.all(qz < 0, 0)
    a, cov, sigma0 = a[front], cov[front], sigma0[front]
    accepted = np.zeros(B, dtype=bool)
    accepted[a] = True
    return {"accepted": accepted, "R": np.moveaxis(R[:, :, a], -1, 0), "C": C[:, a].T, "cov": cov,
            "sigma0": sigma0, "iterations": its[a]}


# ------------------------------------------------------------------------- geometry check
def _check_geometry(obs, G):
    """:func:`.solver.check_geometry` for every image: coincident or collinear points.

    Returns the degenerate mask and, for the trilateration, the eigenvalues (ascending) and
    principal axes (rows, normal first) of the centred ground points' scatter.
    """
    B, m = obs.shape[:2]
    i, j = np.triu_indices(m, 1)
    bad = np.zeros(B, dtype=bool)
    for X in (G, obs):
        d = np.sqrt(np.sum((X[:, i] - X[:, j]) ** 2, -1))
        extent = d.max(1)
        bad |= (extent == 0) | (d.min(1) <= 1e-9 * extent)
    Gc = G - G.mean(1, keepdims=True)
    lam, V = np.linalg.eigh(np.einsum("bni,bnj->bij", Gc, Gc))
    lam = np.maximum(lam, 0.0)
    oc = obs - obs.mean(1, keepdims=True)
    a, b, c = (np.sum(oc[..., 0] ** 2, 1), np.sum(oc[..., 0] * oc[..., 1], 1), np.sum(oc[..., 1] ** 2, 1))
    half = np.hypot(0.5 * (a - c), b)
    l_big, l_small = 0.5 * (a + c) + half, np.maximum(0.5 * (a + c) - half, 0.0)
    # singular values σ1 ≤ 1e-6 σ0  ⇔  eigenvalues λ1 ≤ 1e-12 λ0 of the scatter
    bad |= lam[:, 1] <= 1e-12 * lam[:, 2]
    bad |= l_small <= 1e-12 * l_big
    return bad, lam, np.swapaxes(V, 1, 2)


# ---------------------------------------------------------------------- small SPD solves
def _cholesky(A):
    """Unrolled Cholesky of SPD matrices A (k, k, B) → L (k, k, B) and the mask of good pivots."""
    k = A.shape[0]
    L = np.zeros_like(A)
    ok = np.ones(A.shape[2], dtype=bool)
    for c in range(k):
        s = A[c, c] - np.einsum("jb,jb->b", L[c, :c], L[c, :c]) if c else A[c, c].copy()
        good = s > _PIVOT_TOL * np.abs(A[c, c])
        ok &= good
        L[c, c] = np.sqrt(np.where(good, s, 1.0))
        if c + 1 < k:
            t = A[c + 1:, c] - np.einsum("ijb,jb->ib", L[c + 1:, :c], L[c, :c]) if c else A[c + 1:, c]
            L[c + 1:, c] = t / L[c, c]
    return L, ok


def _chol_solve(L, b):
    """Solve L Lᵀ x = b, L (k, k, B), b (k, B)."""
    k = L.shape[0]
    y = np.empty_like(b)
    for r in range(k):
        y[r] = (b[r] - np.einsum("jb,jb->b", L[r, :r], y[:r])) / L[r, r] if r else b[r] / L[r, r]
    x = np.empty_like(b)
    for r in range(k - 1, -1, -1):
        x[r] = (y[r] - np.einsum("jb,jb->b", L[r + 1:, r], x[r + 1:])) / L[r, r] if r < k - 1 \
            else y[r] / L[r, r]
    return x


def _spd_solve(A, b):
    """x = A⁻¹ b for SPD A (k, k, B); small k unrolled, large k by LAPACK.  NaN where singular."""
    k = A.shape[0]
    if k <= 12:
        L, ok = _cholesky(A)
        x = _chol_solve(L, b)
    else:
        Ab = np.ascontiguousarray(np.moveaxis(A, -1, 0))
        ok = np.all(np.isfinite(Ab), axis=(1, 2))
        Ab[~ok] = np.eye(k)
        try:
            x = np.linalg.solve(Ab, np.moveaxis(b, -1, 0)[..., None])[..., 0].T
        except np.linalg.LinAlgError:
            x = np.stack([_lstsq_one(a, bb) for a, bb in zip(Ab, np.moveaxis(b, -1, 0))], 1)
    x[:, ~ok] = np.nan
    return x


def _lstsq_one(a, b):
    return np.linalg.lstsq(a, b, rcond=None)[0]


# --------------------------------------------------------------------------------- pyramid
def _pyramid(obs, G, f, lam, Vt, max_iter, tol=1e-6, fast=False):
    """:func:`.pyramid.pyramid` for every image; returns (ok, R (B,3,3), C (B,3)) in G's frame.

    ``fast``: a cheaper seed for the adjustment only (not the paper's converged pyramid): two
    cosine-law iterations, the trilateration candidates without the paper's start, two centre
    iterations each; the adjustment from it reaches the same minimum."""
    B, m = obs.shape[:2]
    v = np.concatenate([obs, -np.broadcast_to(f[:, None, None], (B, m, 1))], -1)
    # SoA, batch last
    vT = np.ascontiguousarray(np.moveaxis(v, 0, -1))  # (m, 3, B)
    PT = np.ascontiguousarray(np.moveaxis(G, 0, -1))
    i, j = np.triu_indices(m, 1)
    # mean scale m (eq. 5) over the pairs with distinct image points
    d_img = np.sqrt(np.sum((vT[i, :2] - vT[j, :2]) ** 2, 1))
    d_gnd = np.sqrt(np.sum((PT[i] - PT[j]) ** 2, 1))
    okp = d_img > 0
    scale = np.sum(np.where(okp, d_gnd / np.where(okp, d_img, 1.0), 0.0), 0) / okp.sum(0)
    S = scale * np.sqrt(np.sum(vT * vT, 1))  # (m, B)
    S = _cosine_law(vT, PT, S, tol, _FAST_ITER if fast else max_iter)
    finite = np.all(np.isfinite(S), 0)
    # starts: the paper's (above the points at the mean scale) and the trilateration candidates
    paper = np.zeros((3, B))
    paper[:3] = PT.mean(0)
    paper[2] += scale * f
    cands = ([] if fast else [paper]) + _trilaterate(PT, S, lam, Vt)
    K = len(cands)
    Cst = np.concatenate(cands, 1)  # (3, K·B)
    PK = np.tile(PT, (1, 1, K))
    SK = np.tile(S, (1, K))
    Cc = _centre_from_distances(PK, SK, Cst, tol * 1e-2, _FAST_ITER if fast else max_iter)
    vK = np.tile(vT, (1, 1, K))
    Rc, misalign = _attitude_from_rays(vK, PK, Cc)
    q_z = np.einsum("ib,nib->nb", Rc[:, 2], PK - Cc[None])
    behind = np.any(q_z >= 0, 0)
    valid = np.all(np.isfinite(Cc), 0) & np.isfinite(misalign)
    # lexicographic (not in front, misalignment), first wins ties — as min() over the list
    key = np.where(valid, behind * 1e300 + misalign, np.inf).reshape(K, B)
    key = np.where(np.isnan(key), np.inf, key)
    best = np.argmin(key, 0)
    ok = finite & np.isfinite(key.min(0))
    cols = best * B + np.arange(B)
    R = np.moveaxis(Rc[:, :, cols], -1, 0)
    C = Cc[:, cols].T
    return ok, R, C


def _cosine_law(vT, PT, S, tol, max_iter):
    """Eq. 6–7 by Gauss–Newton on the normal equations, per image until its steps are below tol."""
    m, _, B = vT.shape
    u = vT / np.sqrt(np.sum(vT * vT, 1, keepdims=True))
    cos = np.einsum("ikb,jkb->ijb", u, u)
    idx = np.arange(m)
    cos[idx, idx] = 1.0
    D2 = np.sum((PT[:, None] - PT[None]) ** 2, 2)  # (m, m, B)
    active = np.ones(B, dtype=bool)
    S = S.copy()
    for _ in range(max_iter):
        a = np.flatnonzero(active)
        if a.size == 0:
            break
        Sa, ca, Da = S[:, a], cos[:, :, a], D2[:, :, a]
        mis = Da - (Sa[:, None] ** 2 + Sa[None] ** 2 - 2 * Sa[:, None] * Sa[None] * ca)
        A = 2 * (Sa[:, None] - Sa[None] * ca)  # A[i, j]: coefficient of dS_i in equation (i, j)
        A[idx, idx] = 0.0
        N = A * np.swapaxes(A, 0, 1)
        N[idx, idx] = np.sum(A * A, 1)
        g = np.sum(A * mis, 1)
        dS = _spd_solve(N, g)
        Sn = Sa + dS
        S[:, a] = Sn
        fin = np.all(np.isfinite(Sn), 0)
        small = np.max(np.abs(dS), 0) <= tol * np.maximum(1.0, np.max(np.abs(Sn), 0))
        active[a[~fin | small]] = False
    return S


def _trilaterate(PT, S, lam, Vt):
    """:func:`.pyramid.trilaterate` for every image: the two mirror centres and (clearly 3-D
    control, n ≥ 5) the full linear solution, which is NaN where it does not apply."""
    m, _, B = PT.shape
    centroid = PT.mean(0)
    axes = np.moveaxis(Vt[:, ::-1], 0, -1)  # (3 axes, 3, B): largest first, normal last
    Q = np.einsum("nkb,akb->nab", PT - centroid, axes)  # coordinates along the principal axes
    rhs = np.sum(Q * Q, 1) - S**2  # (m, B)

    def normal_solve(cols):
        A = np.stack(cols, 1)  # (m, k, B)
        N = np.einsum("nib,njb->ijb", A, A)
        return _spd_solve(N, np.einsum("nib,nb->ib", A, rhs))

    ones = -np.ones((m, B))
    c1, c2, w = normal_solve([2 * Q[:, 0], 2 * Q[:, 1], ones])
    h = np.sqrt(np.maximum(w - c1 * c1 - c2 * c2, 0.0))
    out = []
    for c in (np.stack([c1, c2, h]), np.stack([c1, c2, -h])):
        out.append(centroid + np.einsum("ab,akb->kb", c, axes))
    if m >= 5:
        sol = normal_solve([2 * Q[:, 0], 2 * Q[:, 1], 2 * Q[:, 2], ones])[:3]
        # sv[2] > 0.05 sv[0] on singular values ⇔ λ_min > 0.0025 λ_max on the scatter's eigenvalues
        three_d = lam[:, 0] > 0.0025 * lam[:, 2]
        full = centroid + np.einsum("ab,akb->kb", sol, axes)
        out.append(np.where(three_d, full, np.nan))
    return out


def _centre_from_distances(PT, S, C, tol, max_iter):
    """Eq. 1–4, the paper's linearisation, Gauss–Newton per column until its step is below tol."""
    C = C.copy()
    active = np.all(np.isfinite(C), 0)
    Smax = np.maximum(1.0, np.max(S, 0))
    for _ in range(max_iter):
        a = np.flatnonzero(active)
        if a.size == 0:
            break
        d = PT[:, :, a] - C[:, a]  # (m, 3, A)
        rhs = S[:, a] ** 2 - np.sum(d * d, 1)
        N = 4.0 * np.einsum("nib,njb->ijb", d, d)
        g = -2.0 * np.einsum("nib,nb->ib", d, rhs)
        dC = _spd_solve(N, g)
        Cn = C[:, a] + dC
        C[:, a] = Cn
        fin = np.all(np.isfinite(Cn), 0)
        small = np.max(np.abs(dC), 0) <= tol * Smax[a]
        active[a[~fin | small]] = False
    return C


def _attitude_from_rays(vT, PT, C):
    """Eq. 8 by Procrustes: R = nearest rotation to H = Σ g uᵀ; returns R (3, 3, B) and the rms
    ray misalignment."""
    u = vT / np.sqrt(np.sum(vT * vT, 1, keepdims=True))
    g = PT - C[None]
    g = g / np.sqrt(np.sum(g * g, 1, keepdims=True))
    H = np.einsum("nib,njb->ijb", g, u)
    R = _nearest_rotation(H)
    mis = g - np.einsum("ijb,njb->nib", R, u)
    return R, np.sqrt(np.mean(np.sum(mis * mis, 1), 0))


def _det3(M):
    return (M[0, 0] * (M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1])
            - M[0, 1] * (M[1, 0] * M[2, 2] - M[1, 2] * M[2, 0])
            + M[0, 2] * (M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]))


def _cofactor3(M):
    """The cofactor matrix of (3, 3, B) matrices (= det · M⁻ᵀ)."""
    c = np.empty_like(M)
    for r in range(3):
        r1, r2 = (r + 1) % 3, (r + 2) % 3
        for k in range(3):
            k1, k2 = (k + 1) % 3, (k + 2) % 3
            c[r, k] = M[r1, k1] * M[r2, k2] - M[r1, k2] * M[r2, k1]
    return c


def _nearest_rotation(H):
    """:func:`.rotation.nearest_rotation` of (3, 3, B) matrices.

    Where det H > 0 the answer is H's orthogonal polar factor, found by the scaled Newton
    iteration X ← (γX + (γX)⁻ᵀ)/2 (Higham), which converges quadratically; elsewhere (a
    reflection, or no convergence) by SVD.
    """
    B = H.shape[2]
    nrm = np.sqrt(np.sum(H * H, (0, 1)))
    X = H / np.where(nrm > 0, nrm, 1.0)
    det = _det3(X)
    newton = np.isfinite(det) & (det > 1e-12)
    R = np.full_like(H, np.nan)
    a = np.flatnonzero(newton)
    Xa = X[:, :, a]
    for _ in range(30):
        cof = _cofactor3(Xa)
        d = np.einsum("ib,ib->b", Xa[0], cof[0])
        gamma = np.abs(d) ** (-1.0 / 3.0)
        Xn = 0.5 * (gamma * Xa + cof / (gamma * d))
        delta = np.max(np.abs(Xn - Xa), (0, 1))
        Xa = Xn
        if np.all(delta < 1e-15):
            break
    # one more unscaled step polishes to rounding; converged where it changes nothing
    Xn = 0.5 * (Xa + _cofactor3(Xa) / _det3(Xa))
    conv = np.max(np.abs(Xn - Xa), (0, 1)) < 1e-13
    R[:, :, a[conv]] = Xn[:, :, conv]
    rest = np.setdiff1d(np.arange(B), a[conv])
    fin = rest[np.all(np.isfinite(H[:, :, rest]), (0, 1))]
    if fin.size:
        U, _, Vt = np.linalg.svd(np.moveaxis(H[:, :, fin], -1, 0))
        s = np.sign(np.linalg.det(U @ Vt))
        U[:, :, 2] *= s[:, None]
        R[:, :, fin] = np.moveaxis(U @ Vt, 0, -1)
    return R


# ------------------------------------------------------------------------ collinearity
class _Scene:
    """One group's observations in SoA form: X (3, m, B) ground, ox, oy (m, B), f (B,)."""

    def __init__(self, obs, G, f):
        self.X = np.ascontiguousarray(np.moveaxis(G, 0, -1).transpose(1, 0, 2))  # (3, m, B)
        self.ox = np.ascontiguousarray(obs[..., 0].T)
        self.oy = np.ascontiguousarray(obs[..., 1].T)
        self.f = np.asarray(f, dtype=float)

    def take(self, cols):
        s = _Scene.__new__(_Scene)
        s.X, s.ox, s.oy, s.f = self.X[:, :, cols], self.ox[:, cols], self.oy[:, cols], self.f[cols]
        return s


def _camera_xyz(sc, R, C):
    """q = Rᵀ(P − C) → qx, qy, qz (m, B)."""
    d0, d1, d2 = sc.X[0] - C[0], sc.X[1] - C[1], sc.X[2] - C[2]
    return ((R[0, 0] * d0 + R[1, 0] * d1 + R[2, 0] * d2),
            (R[0, 1] * d0 + R[1, 1] * d1 + R[2, 1] * d2),
            (R[0, 2] * d0 + R[1, 2] * d1 + R[2, 2] * d2))


def _cost(sc, R, C):
    qx, qy, qz = _camera_xyz(sc, R, C)
    fz = sc.f / qz
    vx = sc.ox + qx * fz  # observed − (−f qx/qz)
    vy = sc.oy + qy * fz
    return np.sum(vx * vx + vy * vy, 0), qz


def _normal_equations(sc, R, C):
    """N (6, 6, B) and g (6, B) in the camera-side parameters (t, ω): q' = q + t + q × ω.

    The same Gauss–Newton step as :func:`.collinearity.adjust`'s (C, θ) parameters: they are a
    linear change of variables, t = −Rᵀ dC, ω = Rᵀ θ.  Also returns the residuals' cost.
    """
    qx, qy, qz = _camera_xyz(sc, R, C)
    f = sc.f
    iz = 1.0 / qz
    u, w = qx * iz, qy * iz
    a = -f * iz
    vx, vy = sc.ox + f * u, sc.oy + f * w
    fu, fw = f * u, f * w
    # rows of J for x and y: [a, 0, −a u, −f u w, f (1 + u²), −f w] and [0, a, −a w, −f(1+w²), f u w, f u]
    jx = (a, None, -a * u, -fu * w, f + fu * u, -fw)
    jy = (None, a, -a * w, -f - fw * w, fu * w, fu)
    N = np.empty((6, 6) + f.shape)
    g = np.empty((6,) + f.shape)
    for r in range(6):
        for c in range(r, 6):
            s = 0.0
            if jx[r] is not None and jx[c] is not None:
                s = jx[r] * jx[c]
            if jy[r] is not None and jy[c] is not None:
                s = s + jy[r] * jy[c]
            N[r, c] = N[c, r] = np.sum(s, 0) if not np.isscalar(s) else 0.0
        gx = jx[r] * vx if jx[r] is not None else 0.0
        gy = jy[r] * vy if jy[r] is not None else 0.0
        g[r] = np.sum(gx + gy, 0)
    return N, g, np.sum(vx * vx + vy * vy, 0), qz


def _rotate_camera_side(R, omega):
    """R·exp([ω]×) for (3, 3, B) and (3, B) — :func:`.rotation.small_rotation` (Rodrigues)."""
    ang = np.sqrt(np.sum(omega * omega, 0))
    big = ang > 1e-12
    safe = np.where(big, ang, 1.0)
    a = np.where(big, np.sin(safe) / safe, 1.0 - ang**2 / 6.0)
    b = np.where(big, (1.0 - np.cos(safe)) / safe**2, 0.5 - ang**2 / 24.0)
    wx, wy, wz = omega
    K = np.array([[0 * wx, -wz, wy], [wz, 0 * wx, -wx], [-wy, wx, 0 * wx]])
    E = np.eye(3)[:, :, None] + a * K + b * np.einsum("ikb,kjb->ijb", K, K)
    return np.einsum("ikb,kjb->ijb", R, E)


def _gauss_newton(sc, R, C, max_iter, tol=1e-11):
    """:func:`.collinearity.adjust` (unweighted) for every column: damped Gauss–Newton.

    R (3, 3, B), C (3, B) starts; returns R, C, cost, converged, iterations (per column).
    """
    B = sc.f.shape[0]
    R, C = R.copy(), C.copy()
    cost, _ = _cost(sc, R, C)
    d = sc.X - C[:, None]
    scale = np.maximum(np.sqrt(np.max(np.sum(d * d, 0), 0)), 1e-12)
    converged = np.zeros(B, dtype=bool)
    iterations = np.zeros(B, dtype=np.int64)
    active = np.ones(B, dtype=bool)
    for it in range(1, max_iter + 1):
        a = np.flatnonzero(active)
        if a.size == 0:
            break
        s = sc.take(a)
        Ra, Ca = R[:, :, a], C[:, a]
        N, g, _, _ = _normal_equations(s, Ra, Ca)
        step = _spd_solve(N, g)  # (t, ω)
        iterations[a] = it
        # the step in the single solve's parameters, for its convergence test
        dC = -np.einsum("ijb,jb->ib", Ra, step[:3])
        theta = np.einsum("ijb,jb->ib", Ra, step[3:])

        def small(t_, _dC=dC, _th=theta, _a=a):
            return (np.max(np.abs(_th), 0) * t_ < tol) & (np.max(np.abs(_dC), 0) * t_ < tol * scale[_a])

        full_small = small(1.0)
        t = np.ones(a.size)
        accepted = np.zeros(a.size, dtype=bool)
        newR, newC, newcost = Ra.copy(), Ca.copy(), cost[a].copy()
        trying = np.flatnonzero(np.all(np.isfinite(step), 0))
        for _ in range(40):
            if trying.size == 0:
                break
            Rt = _rotate_camera_side(Ra[:, :, trying], t[trying] * step[3:, trying])
            Ct = Ca[:, trying] + t[trying] * dC[:, trying]
            ct, _ = _cost(s.take(trying), Rt, Ct)
            good = np.isfinite(ct) & (ct <= cost[a[trying]] * (1 + 1e-10))
            k = trying[good]
            newR[:, :, k], newC[:, k], newcost[k] = Rt[:, :, good], Ct[:, good], ct[good]
            accepted[k] = True
            trying = trying[~good]
            t[trying] *= 0.5
        # no step lowers the cost: at the minimum when the full step was already negligible
        rej = ~accepted
        converged[a[rej]] = full_small[rej]
        active[a[rej]] = False
        acc = np.flatnonzero(accepted)
        R[:, :, a[acc]], C[:, a[acc]], cost[a[acc]] = newR[:, :, acc], newC[:, acc], newcost[acc]
        fin = small(t)[acc]
        converged[a[acc[fin]]] = True
        active[a[acc[fin]]] = False
    return R, C, cost, converged, iterations


def _finish(sc, R, C, cost):
    """Covariance (C, θ) = σ0²·N⁻¹ at the solution, σ0 and the depths (B first)."""
    m = sc.ox.shape[0]
    N, _, _, qz = _normal_equations(sc, R, C)
    L, ok = _cholesky(N)
    eye = np.broadcast_to(np.eye(6)[:, :, None], N.shape)
    Qc = np.stack([_chol_solve(L, eye[:, k]) for k in range(6)], 1)  # columns of N⁻¹
    Qc[:, :, ~ok] = np.nan
    # back to the single solve's parameters: [dC; θ] = M [t; ω] with M = blockdiag(−R, R)
    Mt = np.zeros((6, 6) + R.shape[2:])
    Mt[:3, :3], Mt[3:, 3:] = -R, R
    Q = np.einsum("ikb,klb,jlb->bij", Mt, Qc, Mt)
    r = 2 * m - 6
    sigma0 = np.sqrt(cost / r) if r > 0 else np.full(cost.shape, np.nan)
    cov = sigma0[:, None, None] ** 2 * Q
    return cov, sigma0, qz


# ------------------------------------------------------------------- the P3P check
def _adjust_checked(obs, G, f, R0, C0, max_iter, check_up_to):
    """:func:`.solver._adjust_checked` for every image: the adjustment from the seed, and for the
    images the single solve checks, the best distinct P3P starts; lowest cost wins."""
    B, m = obs.shape[:2]
    sc = _Scene(obs, G, f)
    R, C, cost, conv, its = _gauss_newton(sc, np.moveaxis(R0, 0, -1), C0.T.copy(), max_iter)
    cov, sigma0, qz = _finish(sc, R, C, cost)
    suspicious = ~conv | ~np.isfinite(cost)
    if m > 3:
        suspicious |= sigma0 > _single.PRECISION_RATIO * f
    check = np.flatnonzero(suspicious | (m <= check_up_to))
    for s in range(0, check.size, _P3P_CHUNK):
        rows = check[s:s + _P3P_CHUNK]
        Rw, Cw, cw, convw, itw = _p3p_check(obs[rows], G[rows], f[rows], sc.take(rows), R[:, :, rows],
                                            C[:, rows], cost[rows], conv[rows], its[rows], max_iter)
        changed = np.flatnonzero(np.any(Rw != R[:, :, rows], (0, 1)) | np.any(Cw != C[:, rows], 0))
        if changed.size:
            k = rows[changed]
            R[:, :, k], C[:, k], cost[k], conv[k], its[k] = (Rw[:, :, changed], Cw[:, changed],
                                                            cw[changed], convw[changed], itw[changed])
            cov[k], sigma0[k], qz[:, k] = _finish(sc.take(k), R[:, :, k], C[:, k], cost[k])
    status = np.full(B, _CODE[CONVERGED], dtype=np.int8)
    # the single solve's order of checks: convergence, points in front, then a consistent fit
    with np.errstate(invalid="ignore"):
        status[np.isfinite(sigma0) & (sigma0 > _single.NO_SOLUTION_RATIO * f)] = _CODE[NO_SOLUTION]
    status[np.any(qz >= 0, 0) | ~np.all(np.isfinite(qz), 0)] = _CODE[BEHIND]
    status[~conv] = _CODE[NOT_CONVERGED]
    return {"R": np.moveaxis(R, -1, 0), "C": C.T, "cov": cov, "sigma0": sigma0, "status": status,
            "iterations": its}


def _same_pose(R1, C1, R2, C2, scale, tol):
    return (np.max(np.abs(R1 - R2), (0, 1)) < tol) & (np.sqrt(np.sum((C1 - C2) ** 2, 0)) < tol * scale)


def _p3p_check(obs, G, f, sc, R, C, cost, conv, its, max_iter):
    """:func:`.solver._adjust_checked`'s check for B images of m points: the P3P poses of
    :func:`.starts.p3p_candidates`, the first :data:`.thresholds.MAX_EXTRA_STARTS` distinct promising
    ones adjusted, lowest cost wins.  R (3, 3, B), C (3, B): the seed's adjustment."""
    B, m = obs.shape[:2]
    idx = triples(m)
    T = len(idx)
    v = np.concatenate([obs, -np.broadcast_to(f[:, None, None], (B, m, 1))], -1)
    Rc, Cc, valid = p3p_batch(v[:, idx].reshape(B * T, 3, 3), G[:, idx].reshape(B * T, 3, 3))
    K = 4 * T
    Rc, Cc, valid = Rc.reshape(B, K, 3, 3), Cc.reshape(B, K, 3), valid.reshape(B, K)
    # score every candidate on all points (starts.reprojection_cost)
    Rv = np.where(valid[..., None, None], Rc, np.eye(3))  # invalid roots: scored, then dropped
    Cv = np.where(valid[..., None], Cc, 0.0)
    q = np.einsum("bkji,bknj->bkni", Rv, G[:, None] - Cv[:, :, None])
    proj = -f[:, None, None, None] * q[..., :2] / q[..., 2:]
    res = obs[:, None] - proj
    score = np.sum(res * res, (2, 3))
    front = np.all(q[..., 2] < 0, -1)
    # candidates in front first, each group by cost (np.lexsort((cost, ~in_front)))
    key = np.where(valid, np.where(front, 0.0, 1.0), 2.0)
    order = np.lexsort((score, key), axis=1)
    score = np.take_along_axis(score, order, 1)
    front = np.take_along_axis(front & valid, order, 1)
    behind = np.take_along_axis(valid, order, 1) & ~front
    Rc = np.take_along_axis(Rc, order[..., None, None], 1)
    Cc = np.take_along_axis(Cc, order[..., None], 1)
    d = G - C.T[:, None]
    scale = np.sqrt(np.max(np.sum(d * d, -1), 1))
    _, qz0 = _cost(sc, R, C)
    best_ok = conv & np.all(qz0 < 0, 0)
    bound = np.where(best_ok & (m != 3), _single.AMBIGUOUS_COST_RATIO * cost, np.inf)
    # distinct() over the candidates in order; only those in front and within the bound are used
    need = _single.MAX_EXTRA_STARTS
    picks = np.full((B, need), -1)
    npick = np.zeros(B, dtype=np.int64)
    rows = np.arange(B)
    usable = front & (score <= bound[:, None])
    for k in range(K):
        live = np.flatnonzero(usable[:, k] & (npick < need))
        if live.size == 0:
            if not np.any(usable[:, k:]):
                break
            continue
        fresh = np.ones(live.size, dtype=bool)
        for p in range(need):
            j = picks[live, p]
            has = j >= 0
            jj = np.where(has, j, 0)
            same = ((np.max(np.abs(Rc[live, k] - Rc[live, jj]), (1, 2)) <= 1e-4)
                    & (np.linalg.norm(Cc[live, k] - Cc[live, jj], axis=1) <= 1e-4 * scale[live]))
            fresh &= ~(has & same)
        sel = live[fresh]
        picks[sel, npick[sel]] = k
        npick[sel] += 1
    # slots: 0 = the seed's adjustment (when converged and in front), 1… = accepted P3P minima
    slots = need + 1
    SR = np.full((3, 3, B, slots), np.nan)
    SC = np.full((3, B, slots), np.nan)
    Scost = np.full((B, slots), np.inf)
    Sok = np.zeros((B, slots), dtype=bool)
    Sconv = np.zeros((B, slots), dtype=bool)
    Sits = np.zeros((B, slots), dtype=np.int64)
    SR[..., 0], SC[..., 0], Scost[:, 0], Sok[:, 0], Sconv[:, 0], Sits[:, 0] = R, C, cost, best_ok, conv, its
    for p in range(need):
        has = np.flatnonzero(picks[:, p] >= 0)
        if has.size == 0:
            continue
        k = picks[has, p]
        Rk = np.moveaxis(Rc[has, k], 0, -1)
        Ck = Cc[has, k].T
        skip = np.zeros(has.size, dtype=bool)
        for s in range(p + 1):
            skip |= Sok[has, s] & _same_pose(SR[..., s][:, :, has], SC[..., s][:, has], Rk, Ck, scale[has],
                                             _single.SAME_BASIN)
        run = has[~skip]
        if run.size == 0:
            continue
        Ra, Ca, ca, cva, ita = _gauss_newton(sc.take(run), Rk[:, :, ~skip], Ck[:, ~skip], max_iter)
        _, qz = _cost(sc.take(run), Ra, Ca)
        good = cva & np.all(qz < 0, 0)
        for s in range(p + 1):
            good &= ~(Sok[run, s] & _same_pose(SR[..., s][:, :, run], SC[..., s][:, run], Ra, Ca,
                                               scale[run], 1e-5))
        g_rows = run[good]
        slot = 1 + np.sum(Sok[g_rows, 1:], 1)  # found.append: the first free slot
        SR[:, :, g_rows, slot] = Ra[:, :, good]
        SC[:, g_rows, slot] = Ca[:, good]
        Scost[g_rows, slot] = ca[good]
        Sok[g_rows, slot] = True
        Sconv[g_rows, slot] = True
        Sits[g_rows, slot] = ita[good]
    win = np.argmin(np.where(Sok, Scost, np.inf), 1)  # found.sort(key=cost): first of equals
    if m == 3:
        win = np.where(Sok[:, 0], 0, win)
    none = ~Sok.any(1)
    win = np.where(none, 0, win)
    outR, outC = SR[:, :, rows, win], SC[:, rows, win]
    outcost, outconv, outits = Scost[rows, win], Sconv[rows, win], Sits[rows, win]
    # nothing converged in front: adjust the best candidate with points behind, kept if it fits better
    fb = np.flatnonzero(none & behind.any(1))
    if fb.size:
        k = np.argmax(behind[fb], 1)  # behind candidates are ordered by cost: the first is the best
        Ra, Ca, ca, cva, ita = _gauss_newton(sc.take(fb), np.moveaxis(Rc[fb, k], 0, -1), Cc[fb, k].T,
                                             max_iter)
        better = cva & (ca < cost[fb])
        w = fb[better]
        outR[:, :, w], outC[:, w], outcost[w], outconv[w], outits[w] = (
            Ra[:, :, better], Ca[:, better], ca[better], True, ita[better])
    return outR, outC, outcost, outconv, outits


# ------------------------------------------------------------- optional compiled fast path
# With numba installed (the ``fast`` extra) one compiled call per chunk (no GIL, so the worker
# threads over chunks run in parallel) takes each image from the raw input to its result row:
# _fast_path's acceptance with a P3P seed instead of the two-iteration pyramid and, for the
# images it rejects or that are always checked, the exact path's steps (the paper's pyramid,
# the adjustment, _p3p_check with a scalar Lambda Twist); an image that does not end converged
# there goes to the numpy exact path.  RESECT_BATCH_ENGINE=numpy (or engine="numpy") keeps the
# pure numpy path, which is the tested reference.
_KERNEL = None


# solve()'s constants, module globals so that the compiled code takes them as constants
_NO_SOLUTION_RATIO = _single.NO_SOLUTION_RATIO
_AMBIGUOUS_COST_RATIO = _single.AMBIGUOUS_COST_RATIO
_SAME_BASIN = _single.SAME_BASIN
_MAX_EXTRA_STARTS = _single.MAX_EXTRA_STARTS
_COLLINEAR_SINE = _minimal.COLLINEAR_SINE
_P3P_RESIDUAL_TOL = _minimal.P3P_RESIDUAL_TOL

_CONVERGED_CODE = _CODE[CONVERGED]
_TOO_FEW_CODE = _CODE[TOO_FEW]

# "auto" compiles the kernel (about 30 s, once per process) only for batches this large
AUTO_NUMBA_FROM = 50_000

# the kernel's scratch arrays for images of at most n points, allocated once per chunk
_Workspace = namedtuple("_Workspace", "u cosm D2 S Nm gm Lm Q cands N6 g6 L6 st Q6 E Rt Ct Rc H Sc lam V N4 "
                                      "lam4 V4 y3 G3 Rp Cp vp wk")


def _k_workspace(n):
    e = np.empty
    return _Workspace(e((n, 3)), e((n, n)), e((n, n)), e(n), e((n, n)), e(n), e((n, n)), e((n, 3)), e((3, 3)),
                      e((6, 6)), e(6), e((6, 6)), e(6), e((6, 6)), e((3, 3)), e((3, 3)), e(3), e((3, 3)),
                      e((3, 3)), e((3, 3)), e(3), e((3, 3)), e((4, 4)), e(4), e((4, 4)), e((3, 3)), e((3, 3)),
                      e((4, 3, 3)), e((4, 3)), np.empty(4, dtype=np.bool_), e((11, 3, 3)))


def _engine_kernel(engine, B=None):
    """The compiled fast path, or None for the numpy path."""
    global _KERNEL
    if engine == "numpy" or (engine == "auto" and os.environ.get("RESECT_BATCH_ENGINE") == "numpy"):
        return None
    if engine == "auto" and _KERNEL is None and B is not None and B < AUTO_NUMBA_FROM:
        return None
    if _KERNEL is None:
        try:
            import numba
        except ImportError:
            if engine == "numba":
                raise ResectError("solve_batch: engine='numba' needs numba (pip install resect[fast])",
                                  field="engine") from None
            _KERNEL = False
        else:
            # the helpers (every _k_* function) are compiled first: the kernel resolves them as
            # module globals when it is compiled, at its first call
            # contract: fused multiply-adds (rounding-level differences only; 20–30 % faster
            # normal equations); no other fast-math flag (NaN/∞ tests must keep working)
            jit = numba.njit(cache=False, nogil=True, fastmath={"contract"})
            g = globals()
            for name in [k for k, v in g.items() if k.startswith("_k_") and callable(v)]:
                g[name] = jit(g[name])
            _KERNEL = jit(_kernel_impl)
    return _KERNEL or None


def _kernel_impl(xy, P, mask, cams, cam_of, pixels, max_iter, prec_ratio, check_up_to, tri, ntri, out_C,
                 out_R, out_cov, out_s0, out_res, out_status, out_its, out_nused):
    """One chunk, every image from the raw input to its row of the result: the camera's pixel
    conversion and distortion correction, the used points, :func:`_k_fast` or else
    :func:`_k_exact`, and the residuals of every finite point.  ``cams`` (K, 13) camera table
    (:func:`_camera_table`), ``cam_of`` (B,) its row per image; ``tri[m, :ntri[m]]``
    :func:`.starts.triples` (m).  ``out_status``: a code of :data:`STATUSES`, or _PENDING for
    the images left to the numpy path (which then writes their rows)."""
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
    for b in range(B):
        cam = cams[cam_of[b]]
        fb, x0, y0 = cam[0], cam[1], cam[2]
        m = 0
        g0 = g1 = g2 = 0.0
        for k in range(n):
            x, y = xy[b, k, 0], xy[b, k, 1]
            if pixels:  # Camera.pixel_to_photo
                x, y = (x - cam[10] / 2.0) * cam[8], (cam[11] / 2.0 - y) * cam[9]
            if cam[12] != 0.0:  # Camera.correct (Brown), DESIGN.md's form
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
            ok, s0, its = _k_exact(o, X, fb, m, max_iter, prec_ratio, check_up_to, tri[m, :ntri[m]], ws, R, C,
                                   out_cov[b])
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
    """The exact path for one image → (decided, σ0, iterations), R, C, cov: the paper's pyramid,
    its adjustment and, for at most ``check_up_to`` points or a suspicious fit,
    :func:`_p3p_check`'s P3P starts.  Not decided: not converged, behind or no consistent fit
    there (left to the numpy path)."""
    r = 2 * m - 6
    if not _k_pyramid(o, X, fb, m, max_iter, ws, R, C):
        return False, 0.0, 0
    cost, conv, its, _ = _k_gn(o, X, fb, R, C, m, max_iter, ws.N6, ws.g6, ws.L6, ws.st, ws.E, ws.Rt, ws.Ct)
    s0 = np.sqrt(cost / r)
    suspicious = not conv or not np.isfinite(cost) or s0 > prec_ratio * fb
    if suspicious or m <= check_up_to:
        cost, conv, its = _k_check(o, X, fb, m, tri, R, C, cost, conv, its, max_iter, ws.N6, ws.g6, ws.L6,
                                   ws.st, ws.E, ws.Rt, ws.Ct, ws.N4, ws.lam4, ws.V4)
        s0 = np.sqrt(cost / r)
    # the single solve's checks: converged, every point in front, a consistent fit
    if not (conv and _k_front(X, R, C, m) and s0 <= _NO_SOLUTION_RATIO * fb):
        return False, 0.0, 0
    if not _k_cov(o, X, fb, R, C, m, s0, ws.N6, ws.g6, ws.L6, ws.Q6, cov, False):
        return False, 0.0, 0
    return True, s0, its


def _k_clear_geometry(o, X, m):
    """True where the geometry is clearly sound — a sufficient test, stricter than
    :func:`_check_geometry`'s, without eigen-solves: no two points closer than 1e-8 of twice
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


def _k_pyramid(o, X, fb, m, max_iter, ws, R, C):
    """The exact path's seed: the paper's pyramid (:func:`_pyramid`, iterations to tolerance,
    the paper's start among the candidates) → (R, C); False where it finds nothing."""
    u, cosm, D2 = ws.u, ws.cosm, ws.D2
    nz, ssum = 0, 0.0
    for i in range(m):
        for j in range(i + 1, m):
            dg = np.sqrt((X[0, i] - X[0, j]) ** 2 + (X[1, i] - X[1, j]) ** 2 + (X[2, i] - X[2, j]) ** 2)
            di = np.sqrt((o[0, i] - o[0, j]) ** 2 + (o[1, i] - o[1, j]) ** 2)
            D2[i, j] = D2[j, i] = dg * dg
            if di > 0:
                nz += 1
                ssum += dg / di
    scale = ssum / nz
    Sc = ws.Sc
    Sc[:, :] = 0.0
    for k in range(m):
        for p in range(3):
            for q in range(3):
                Sc[p, q] += X[p, k] * X[q, k]  # X is centred
    _k_eig(Sc, ws.lam, ws.V, 3)
    for k in range(m):
        nv = np.sqrt(o[0, k] ** 2 + o[1, k] ** 2 + fb * fb)
        u[k, 0], u[k, 1], u[k, 2] = o[0, k] / nv, o[1, k] / nv, -fb / nv
    for i in range(m):
        for j in range(m):
            cosm[i, j] = u[i, 0] * u[j, 0] + u[i, 1] * u[j, 1] + u[i, 2] * u[j, 2]
    return _k_seed(o, X, fb, m, u, cosm, D2, scale, ws.lam, ws.V, max_iter, ws.S, ws.Nm, ws.gm, ws.Lm, ws.Q,
                   ws.cands, ws.N6, ws.g6, ws.L6, ws.H, ws.Rc, ws.N4, ws.lam4, ws.V4, ws.Ct, R, C)


def _k_centroid2(o, m):
    """The mean of the first m image points (o stored by coordinate rows)."""
    cx = cy = 0.0
    for k in range(m):
        cx += o[0, k]
        cy += o[1, k]
    return cx / m, cy / m


def _k_seed_triple(o, m):
    """Three well-spread image points for the P3P seed, O(m): the point farthest from the
    centroid, the point farthest from it, and the one spanning the largest triangle with them."""
    cx, cy = _k_centroid2(o, m)
    i = j = t = 0
    best = -1.0
    for k in range(m):
        d = (o[0, k] - cx) ** 2 + (o[1, k] - cy) ** 2
        if d > best:
            best, i = d, k
    best = -1.0
    for k in range(m):
        d = (o[0, k] - o[0, i]) ** 2 + (o[1, k] - o[1, i]) ** 2
        if d > best:
            best, j = d, k
    best = -1.0
    ex, ey = o[0, j] - o[0, i], o[1, j] - o[1, i]
    for k in range(m):
        a = abs(ex * (o[1, k] - o[1, i]) - ey * (o[0, k] - o[0, i]))
        if a > best:
            best, t = a, k
    return i, j, t


def _k_p3p_seed(o, X, fb, m, y, Gt, Rp, Cp, vp, N4, lam4, V4, wk, N6, g6, Rb, Cb):
    """The fast path's seed → (Rb, Cb): the P3P pose of one well-spread triple (the root with
    every point in front and the lowest cost on all points).  From it the adjustment needs 3–4
    iterations in every geometry (the two-iteration pyramid seed left oblique and terrestrial
    images 10–80 % of the distance off: 5–12 iterations, and 1.5–6.5 % of them hit the cap)."""
    tri = _k_seed_triple(o, m)
    for i in range(3):
        k = tri[i]
        nv = np.sqrt(o[0, k] ** 2 + o[1, k] ** 2 + fb * fb)
        y[i, 0], y[i, 1], y[i, 2] = o[0, k] / nv, o[1, k] / nv, -fb / nv
        Gt[i, 0], Gt[i, 1], Gt[i, 2] = X[0, k], X[1, k], X[2, k]
    _k_p3p(y, Gt, Rp, Cp, vp, N4, lam4, V4, wk)
    best = np.inf
    for rt in range(4):
        if vp[rt]:
            c = _k_root_cost(o, X, fb, m, Rp, Cp, rt)
            if c < best:
                best = c
                for p in range(3):
                    Cb[p] = Cp[rt, p]
                    for q in range(3):
                        Rb[p, q] = Rp[rt, p, q]
    return best < np.inf


def _k_root_cost(o, X, fb, m, Rp, Cp, rt):
    """Σ v² of the pose (Rp[rt], Cp[rt]) over all points, ∞ if a point is behind the camera
    (indexing, not views: a view of an array costs a reference count)."""
    cost = 0.0
    for k in range(m):
        d0, d1, d2 = X[0, k] - Cp[rt, 0], X[1, k] - Cp[rt, 1], X[2, k] - Cp[rt, 2]
        qz = Rp[rt, 0, 2] * d0 + Rp[rt, 1, 2] * d1 + Rp[rt, 2, 2] * d2
        if not qz < 0:
            return np.inf
        qx = Rp[rt, 0, 0] * d0 + Rp[rt, 1, 0] * d1 + Rp[rt, 2, 0] * d2
        qy = Rp[rt, 0, 1] * d0 + Rp[rt, 1, 1] * d1 + Rp[rt, 2, 1] * d2
        iz = 1.0 / qz
        vx, vy = o[0, k] + fb * (qx * iz), o[1, k] + fb * (qy * iz)
        cost += vx * vx + vy * vy
    return cost


def _k_seed(o, X, fb, m, u, cosm, D2, scale, lam, V, iters, S, Nm, gm, Lm, Q, cands, N6, g6, L6, H, Rc,
            N4, lam4, V4, C, Rb, Cb):
    """:func:`_pyramid` for one image → (Rb, Cb), the paper's method as the numpy exact path
    runs it (at most ``iters`` iterations to tolerance, the paper's start among the candidates);
    False where it finds nothing.  C is scratch."""
    tol = 1e-6
    for k in range(m):
        S[k] = scale * np.sqrt(o[0, k] ** 2 + o[1, k] ** 2 + fb * fb)
    # --- cosine law (eq. 6-7)
    for _ in range(iters):
        for i in range(m):
            gm[i] = 0.0
            Nm[i, i] = 0.0
        for i in range(m):
            for j in range(m):
                if i == j:
                    continue
                mis = D2[i, j] - (S[i] ** 2 + S[j] ** 2 - 2 * S[i] * S[j] * cosm[i, j])
                aij = 2 * (S[i] - S[j] * cosm[i, j])
                aji = 2 * (S[j] - S[i] * cosm[i, j])
                Nm[i, j] = aij * aji
                Nm[i, i] += aij * aij
                gm[i] += aij * mis
        if not _k_chol(Nm, Lm, m):
            return False
        _k_chol_solve_inplace(Lm, gm, m)
        big = 0.0
        smax = 0.0
        for i in range(m):
            S[i] += gm[i]
            big = max(big, abs(gm[i]))
            smax = max(smax, abs(S[i]))
        if not np.isfinite(big + smax):
            return False
        if big <= tol * max(1.0, smax):
            break
    Smax = 1.0
    for k in range(m):
        Smax = max(Smax, S[k])
    # --- starts: the paper's, then the trilateration candidates (eq. 1-4)
    for k in range(m):
        for a in range(3):
            Q[k, a] = X[0, k] * V[0, 2 - a] + X[1, k] * V[1, 2 - a] + X[2, k] * V[2, 2 - a]
    ntri = _k_trilat(Q, S, m, lam, cands)
    mean0 = mean1 = mean2 = 0.0
    for k in range(m):
        mean0 += X[0, k]
        mean1 += X[1, k]
        mean2 += X[2, k]
    best_key = 1e308
    for c in range(ntri + 1):
        if c == 0:
            C[0], C[1], C[2] = mean0 / m, mean1 / m, mean2 / m + scale * fb
        else:
            for p in range(3):
                C[p] = V[p, 2] * cands[c - 1, 0] + V[p, 1] * cands[c - 1, 1] + V[p, 0] * cands[c - 1, 2]
        ok_c = True
        for _ in range(iters):
            for p in range(3):
                g6[p] = 0.0
                for q in range(3):
                    N6[p, q] = 0.0
            for k in range(m):
                d0, d1, d2 = X[0, k] - C[0], X[1, k] - C[1], X[2, k] - C[2]
                rr = S[k] * S[k] - (d0 * d0 + d1 * d1 + d2 * d2)
                dd = (d0, d1, d2)
                for p in range(3):
                    g6[p] += -2.0 * dd[p] * rr
                    for q in range(3):
                        N6[p, q] += 4.0 * dd[p] * dd[q]
            if not _k_chol(N6, L6, 3):
                ok_c = False
                break
            _k_chol_solve_inplace(L6, g6, 3)
            big = 0.0
            for p in range(3):
                C[p] += g6[p]
                big = max(big, abs(g6[p]))
            if not np.isfinite(big):
                ok_c = False
                break
            if big <= tol * 1e-2 * Smax:
                break
        if not ok_c:
            continue
        # attitude by Procrustes (eq. 8)
        H[:, :] = 0.0
        for k in range(m):
            d0, d1, d2 = X[0, k] - C[0], X[1, k] - C[1], X[2, k] - C[2]
            nd = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            dd = (d0 / nd, d1 / nd, d2 / nd)
            for p in range(3):
                for q in range(3):
                    H[p, q] += dd[p] * u[k, q]
        if not np.all(np.isfinite(H)):
            continue
        if not _k_rotation(H, Rc, N4, lam4, V4):
            continue
        mis = 0.0
        behind = False
        for k in range(m):
            d0, d1, d2 = X[0, k] - C[0], X[1, k] - C[1], X[2, k] - C[2]
            nd = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            for p in range(3):
                e = (X[p, k] - C[p]) / nd - (Rc[p, 0] * u[k, 0] + Rc[p, 1] * u[k, 1] + Rc[p, 2] * u[k, 2])
                mis += e * e
            if Rc[0, 2] * d0 + Rc[1, 2] * d1 + Rc[2, 2] * d2 >= 0:
                behind = True
        key = np.sqrt(mis / m) + (1e300 if behind else 0.0)
        if key < best_key:
            best_key = key
            Rb[:, :] = Rc
            Cb[:] = C
    return best_key < 1e308


def _k_gn(o, X, fb, R, C, m, max_iter, N6, g6, L6, st, E, Rt, Ct):
    """:func:`_gauss_newton` for one image from (R, C), updated in place → (cost, converged,
    iterations, fresh).  The same steps and convergence test; ``fresh``: N6 and its factor L6
    were built within the last step (< 1e-11 relative) of the returned pose, and serve for
    the covariance (which then differs from one built at the pose by ~1e-11 relative)."""
    smax = 0.0
    for k in range(m):
        smax = max(smax, (X[0, k] - C[0]) ** 2 + (X[1, k] - C[1]) ** 2 + (X[2, k] - C[2]) ** 2)
    sc = max(np.sqrt(smax), 1e-12)
    cost = _k_gn_normal(o, X, fb, R, C, m, N6, g6, False)
    conv = False
    its = 0
    for it in range(1, max_iter + 1):
        its = it
        _k_gn_normal(o, X, fb, R, C, m, N6, g6, True)
        if not _k_chol(N6, L6, 6):
            break
        for p in range(6):
            st[p] = g6[p]
        _k_chol_solve_inplace(L6, st, 6)
        dC0 = -(R[0, 0] * st[0] + R[0, 1] * st[1] + R[0, 2] * st[2])
        dC1 = -(R[1, 0] * st[0] + R[1, 1] * st[1] + R[1, 2] * st[2])
        dC2 = -(R[2, 0] * st[0] + R[2, 1] * st[1] + R[2, 2] * st[2])
        th = 0.0
        for p in range(3):
            th = max(th, abs(R[p, 0] * st[3] + R[p, 1] * st[4] + R[p, 2] * st[5]))
        dcm = max(abs(dC0), abs(dC1), abs(dC2))
        if not (np.isfinite(dcm) and np.isfinite(th)):
            break
        if th < 1e-11 and dcm < 1e-11 * sc:
            # converged: the step is taken without its line search (at this size the cost changes
            # in the 20th digit), and N6/L6, built one step (< 1e-11) before, stand for the
            # covariance's — one cost and one normal-equation build fewer per image
            _k_rodrigues(st[3], st[4], st[5], E)
            for p in range(3):
                for q in range(3):
                    Rt[p, q] = R[p, 0] * E[0, q] + R[p, 1] * E[1, q] + R[p, 2] * E[2, q]
            for p in range(3):
                for q in range(3):
                    R[p, q] = Rt[p, q]
            C[0], C[1], C[2] = C[0] + dC0, C[1] + dC1, C[2] + dC2
            return cost, True, its, True
        t = 1.0
        acc = False
        newcost = 0.0
        for _ in range(40):
            _k_rodrigues(t * st[3], t * st[4], t * st[5], E)
            for p in range(3):
                for q in range(3):
                    Rt[p, q] = R[p, 0] * E[0, q] + R[p, 1] * E[1, q] + R[p, 2] * E[2, q]
            Ct[0], Ct[1], Ct[2] = C[0] + t * dC0, C[1] + t * dC1, C[2] + t * dC2
            newcost = _k_gn_normal(o, X, fb, Rt, Ct, m, N6, g6, False)
            if np.isfinite(newcost) and newcost <= cost * (1 + 1e-10):
                acc = True
                break
            t *= 0.5
        if not acc:
            break  # (a negligible full step returned above, converged)
        for p in range(3):  # loops, not slices: a slice is a view with a reference count
            C[p] = Ct[p]
            for q in range(3):
                R[p, q] = Rt[p, q]
        cost = newcost
        if (th * t < 1e-11) and (dcm * t < 1e-11 * sc):
            conv = True
            break
    return cost, conv, its, False


def _k_front(X, R, C, m):
    for k in range(m):
        d0, d1, d2 = X[0, k] - C[0], X[1, k] - C[1], X[2, k] - C[2]
        if not (R[0, 2] * d0 + R[1, 2] * d1 + R[2, 2] * d2 < 0):
            return False
    return True


def _k_cov(o, X, fb, R, C, m, s0, N6, g6, L6, W, cov, fresh):
    """σ0²·M N⁻¹ Mᵀ with M = blockdiag(−R, R) into cov (6, 6), N⁻¹ = L⁻ᵀ L⁻¹ from the Cholesky
    factor's inverse W (6, 6, scratch); plain loops, no BLAS (numba's linear algebra would need
    scipy).  ``fresh``: L6 is N's factor at (R, C) already (up to the last negligible step).
    False where N is singular."""
    if not fresh:
        _k_gn_normal(o, X, fb, R, C, m, N6, g6, True)
        if not _k_chol(N6, L6, 6):
            return False
    for j in range(6):  # W = L⁻¹, lower triangular, column by column
        W[j, j] = L6[j, j]
        for i in range(j + 1, 6):
            t = 0.0
            for k in range(j, i):
                t += L6[i, k] * W[k, j]
            W[i, j] = -t * L6[i, i]
    for p in range(6):  # N⁻¹ = Wᵀ W into L6's upper triangle and diagonal (L6 is done)
        for q in range(p, 6):
            t = 0.0
            for k in range(q, 6):
                t += W[k, p] * W[k, q]
            L6[p, q] = t
    for p in range(6):
        for q in range(p):
            L6[p, q] = L6[q, p]
    v = s0 * s0
    for bp in range(2):
        for bq in range(bp, 2):
            sgn = v if bp == bq else -v  # the signs of −R and R
            for p in range(3):
                for q in range(3):
                    t = 0.0
                    for i in range(3):
                        ri = R[p, i]
                        for j in range(3):
                            t += ri * L6[3 * bp + i, 3 * bq + j] * R[q, j]
                    cov[3 * bp + p, 3 * bq + q] = sgn * t
                    cov[3 * bq + q, 3 * bp + p] = sgn * t
    return True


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
    """:func:`_p3p_check` for one image: (R, C) the seed's adjustment, replaced in place by the
    winner → (cost, converged, iterations)."""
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
    bound = _AMBIGUOUS_COST_RATIO * cost if best_ok else np.inf
    need = _MAX_EXTRA_STARTS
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
            if (s > 0 or best_ok) and _k_same(SR[s], SC[s], RK[k], CK[k], scale, _SAME_BASIN, True):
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
        return Scost[win], True if win > 0 else conv, Sits[win]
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
            return ca, True, ita
        break
    return cost, conv, its


def _k_det3(M):
    return (M[0, 0] * (M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1])
            - M[0, 1] * (M[1, 0] * M[2, 2] - M[1, 2] * M[2, 0])
            + M[0, 2] * (M[1, 0] * M[2, 1] - M[1, 1] * M[2, 0]))


def _k_inv3(M, out):
    """out = M⁻¹ by the adjugate; returns det M."""
    d = _k_det3(M)
    inv = 1.0 / d
    for r in range(3):
        r1, r2 = (r + 1) % 3, (r + 2) % 3
        for c in range(3):
            c1, c2 = (c + 1) % 3, (c + 2) % 3
            out[c, r] = (M[r1, c1] * M[r2, c2] - M[r1, c2] * M[r2, c1]) * inv
    return d


def _k_adj_trace(A, Bm):
    """tr(adj(A)·Bm) with :func:`.minimal._adj`'s rows (cross products of A's columns)."""
    s = 0.0
    for rr in range(3):
        c1, c2 = (rr + 1) % 3, (rr + 2) % 3
        x0 = A[1, c1] * A[2, c2] - A[2, c1] * A[1, c2]
        x1 = A[2, c1] * A[0, c2] - A[0, c1] * A[2, c2]
        x2 = A[0, c1] * A[1, c2] - A[1, c1] * A[0, c2]
        s += x0 * Bm[0, rr] + x1 * Bm[1, rr] + x2 * Bm[2, rr]
    return s


def _k_cubic_root(p2, p1, p0):
    """The root of g³ + p2 g² + p1 g + p0 that :func:`.minimal._degenerate_member` takes: the
    real one of the largest slope on the unit circle (closed form instead of eigenvalues)."""
    sh = p2 / 3.0
    p = p1 - p2 * p2 / 3.0
    q = 2.0 * p2 ** 3 / 27.0 - p2 * p1 / 3.0 + p0
    disc = (q / 2.0) ** 2 + (p / 3.0) ** 3
    r0 = r1 = r2 = 0.0
    real12 = True
    if disc <= 0.0 and p < 0.0:
        rad = 2.0 * np.sqrt(-p / 3.0)
        arg = min(1.0, max(-1.0, 3.0 * q / (p * rad)))
        phi = np.arccos(arg) / 3.0
        r0 = rad * np.cos(phi) - sh
        r1 = rad * np.cos(phi - 2.0 * np.pi / 3.0) - sh
        r2 = rad * np.cos(phi - 4.0 * np.pi / 3.0) - sh
    else:
        sd = np.sqrt(max(disc, 0.0))
        w = abs(q) / 2.0 + sd
        A = -np.sign(q) * w ** (1.0 / 3.0) if q != 0.0 else sd ** (1.0 / 3.0)
        Bc = -p / (3.0 * A) if A != 0.0 else 0.0
        r0 = A + Bc - sh
        re = -(A + Bc) / 2.0 - sh
        im = 0.5 * np.sqrt(3.0) * abs(A - Bc)
        r1 = r2 = re
        real12 = im <= 1e-7 * (1.0 + abs(re))
    g = r0
    best = abs(3 * r0 * r0 + 2 * p2 * r0 + p1) / np.sqrt(1 + r0 * r0)
    if real12:
        for x in (r1, r2):
            slope = abs(3 * x * x + 2 * p2 * x + p1) / np.sqrt(1 + x * x)
            if slope > best:
                best = slope
                g = x
    for _ in range(3):  # Newton polish, kept only where it improves
        fv = ((g + p2) * g + p1) * g + p0
        df = (3 * g + 2 * p2) * g + p1
        step = fv / df if df != 0.0 else 0.0
        gn = g - step
        fn = ((gn + p2) * gn + p1) * gn + p0
        if abs(fn) < abs(fv):
            g = gn
    return g


def _k_p3p(y, Gt, Rout, Cout, valid, N4, lam4, V4, wk):
    """:func:`.minimal.p3p_batch` (Lambda Twist) for one triple: unit bearings y (3, 3) rows,
    ground Gt (3, 3) → up to four poses, ``valid`` as there.  Scalar code, no LAPACK, no
    allocation (``wk`` (11, 3, 3) workspace; the rays are kept in Cout until the poses)."""
    for k in range(4):
        valid[k] = False
    D1, D2, D0, Vw, Pm, S1, S2, Ymat, Ji, Hm, J = (wk[0], wk[1], wk[2], wk[3], wk[4], wk[5], wk[6], wk[7],
                                                   wk[8], wk[9], wk[10])
    o0, o1, o2 = Gt[0, 0], Gt[0, 1], Gt[0, 2]
    d12x, d12y, d12z = Gt[0, 0] - Gt[1, 0], Gt[0, 1] - Gt[1, 1], Gt[0, 2] - Gt[1, 2]
    d13x, d13y, d13z = Gt[0, 0] - Gt[2, 0], Gt[0, 1] - Gt[2, 1], Gt[0, 2] - Gt[2, 2]
    d23x, d23y, d23z = Gt[1, 0] - Gt[2, 0], Gt[1, 1] - Gt[2, 1], Gt[1, 2] - Gt[2, 2]
    a12 = d12x * d12x + d12y * d12y + d12z * d12z
    a13 = d13x * d13x + d13y * d13y + d13z * d13z
    a23 = d23x * d23x + d23y * d23y + d23z * d23z
    # collinear triple (minimal._collinear on the unscaled differences)
    cx = d12y * d13z - d12z * d13y
    cy = d12z * d13x - d12x * d13z
    cz = d12x * d13y - d12y * d13x
    if np.sqrt(cx * cx + cy * cy + cz * cz) <= _COLLINEAR_SINE * np.sqrt(a12) * np.sqrt(a13):
        return
    scale = np.sqrt((a12 + a13 + a23) / 3.0)
    if not scale > 0:
        scale = 1.0
    a12, a13, a23 = a12 / scale ** 2, a13 / scale ** 2, a23 / scale ** 2
    c12 = y[0, 0] * y[1, 0] + y[0, 1] * y[1, 1] + y[0, 2] * y[1, 2]
    c13 = y[0, 0] * y[2, 0] + y[0, 1] * y[2, 1] + y[0, 2] * y[2, 2]
    c23 = y[1, 0] * y[2, 0] + y[1, 1] * y[2, 1] + y[1, 2] * y[2, 2]
    # D1 = a23 M12 − a12 M23, D2 = a23 M13 − a13 M23 (the same products as minimal's)
    D1[0, 0], D1[1, 1], D1[2, 2] = a23, a23 - a12, -a12
    D1[0, 1] = D1[1, 0] = -a23 * c12
    D1[0, 2] = D1[2, 0] = 0.0
    D1[1, 2] = D1[2, 1] = a12 * c23
    D2[0, 0], D2[1, 1], D2[2, 2] = a23, -a13, a23 - a13
    D2[0, 1] = D2[1, 0] = 0.0
    D2[0, 2] = D2[2, 0] = -a23 * c13
    D2[1, 2] = D2[2, 1] = a13 * c23
    # a degenerate member of the pencil (minimal._degenerate_member)
    if abs(_k_det3(D1)) > abs(_k_det3(D2)):
        A, Bm = D2, D1
    else:
        A, Bm = D1, D2
    k0, k3 = _k_det3(A), _k_det3(Bm)
    k1 = _k_adj_trace(A, Bm)
    k2 = _k_adj_trace(Bm, A)
    size = max(max(abs(k0), abs(k1)), max(abs(k2), abs(k3)))
    if abs(k3) <= 1e-14 * (size if size > 0 else 1.0):
        gam = 0.0
    else:
        gam = _k_cubic_root(k2 / k3, k1 / k3, k0 / k3)
    for i in range(3):
        for j in range(3):
            D0[i, j] = A[i, j] + gam * Bm[i, j]
    # its line pair (minimal._line_pair): D0's two eigenvectors of the largest |eigenvalue|
    w0, w1 = _k_line_pair_eig(D0, Vw)
    s = np.sqrt(max(0.0, -w1 / (w0 if w0 != 0 else 1.0)))
    n1 = 0.0
    n2 = 0.0
    for i in range(3):
        for j in range(3):
            n1 += D1[i, j] * D1[i, j]
            n2 += D2[i, j] * D2[i, j]
    for pl in range(2):
        sg = -1.0 if pl == 0 else 1.0
        nx = Vw[0, 0] + sg * s * Vw[0, 1]
        ny = Vw[1, 0] + sg * s * Vw[1, 1]
        nz = Vw[2, 0] + sg * s * Vw[2, 1]
        nn = np.sqrt(nx * nx + ny * ny + nz * nz)
        nx, ny, nz = nx / nn, ny / nn, nz / nn
        # in-plane basis (minimal._plane_conic_rays)
        ax = 0
        if abs(ny) < abs(nx):
            ax = 1
        if abs(nz) < min(abs(nx), abs(ny)):
            ax = 2
        e0, e1, e2 = (1.0 if ax == 0 else 0.0), (1.0 if ax == 1 else 0.0), (1.0 if ax == 2 else 0.0)
        px, py, pz = ny * e2 - nz * e1, nz * e0 - nx * e2, nx * e1 - ny * e0
        pn = np.sqrt(px * px + py * py + pz * pz)
        px, py, pz = px / pn, py / pn, pz / pn
        qx, qy, qz = ny * pz - nz * py, nz * px - nx * pz, nx * py - ny * px
        Pm[0, 0], Pm[1, 0], Pm[2, 0] = px, py, pz
        Pm[0, 1], Pm[1, 1], Pm[2, 1] = qx, qy, qz
        # D1, D2 restricted to the plane; minimal's normalisation by ‖D‖ only decides which
        # of the two is used (eigenvectors and eigenvalue ratios do not depend on it)
        for a in range(2):
            for c in range(a, 2):
                t1 = 0.0
                t2 = 0.0
                for i in range(3):
                    for j in range(3):
                        t1 += Pm[i, a] * D1[i, j] * Pm[j, c]
                        t2 += Pm[i, a] * D2[i, j] * Pm[j, c]
                S1[a, c] = S1[c, a] = t1
                S2[a, c] = S2[c, a] = t2
        f1 = S1[0, 0] ** 2 + 2 * S1[0, 1] ** 2 + S1[1, 1] ** 2
        f2 = S2[0, 0] ** 2 + 2 * S2[0, 1] ** 2 + S2[1, 1] ** 2
        Sx = S1 if f1 * n2 >= f2 * n1 else S2
        muL, muS, fx, fy = _k_eig2(Sx[0, 0], Sx[0, 1], Sx[1, 1])
        rr = np.sqrt(max(0.0, -muS / (muL if muL != 0 else 1.0)))
        for ry in range(2):
            sr = 1.0 if ry == 0 else -1.0
            # the other eigenvector is (−fy, fx)
            a0 = rr * fx - sr * fy
            a1 = rr * fy + sr * fx
            for i in range(3):
                Cout[2 * pl + ry, i] = Pm[i, 0] * a0 + Pm[i, 1] * a1
    asum = a12 + a13 + a23
    amax = max(max(a12, a13), a23)
    g1x, g1y, g1z = d12x / scale, d12y / scale, d12z / scale
    g2x, g2y, g2z = d13x / scale, d13y / scale, d13z / scale
    for k in range(4):
        l1, l2, l3 = Cout[k, 0], Cout[k, 1], Cout[k, 2]
        if l1 + l2 + l3 < 0:
            l1, l2, l3 = -l1, -l2, -l3
        qv = (l1 * l1 + l2 * l2 + l3 * l3) * 2.0 - 2.0 * (c12 * l1 * l2 + c13 * l1 * l3 + c23 * l2 * l3)
        kk = np.sqrt(asum / qv) if qv > 0 else 0.0
        l1, l2, l3 = l1 * kk, l2 * kk, l3 * kk
        # Gauss–Newton on the cosine-law equations (minimal._refine_lambdas)
        if not np.isfinite(l1):
            l1 = 0.0
        if not np.isfinite(l2):
            l2 = 0.0
        if not np.isfinite(l3):
            l3 = 0.0
        F0 = l1 * l1 + l2 * l2 - 2 * c12 * l1 * l2 - a12
        F1 = l1 * l1 + l3 * l3 - 2 * c13 * l1 * l3 - a13
        F2 = l2 * l2 + l3 * l3 - 2 * c23 * l2 * l3 - a23
        # five iterations, each kept only where it improves: one that does not leaves the state
        # as it was, so every later one would repeat it — stop there (the same λ)
        for _ in range(5):
            J[0, 0], J[0, 1], J[0, 2] = 2 * (l1 - c12 * l2), 2 * (l2 - c12 * l1), 0.0
            J[1, 0], J[1, 1], J[1, 2] = 2 * (l1 - c13 * l3), 0.0, 2 * (l3 - c13 * l1)
            J[2, 0], J[2, 1], J[2, 2] = 0.0, 2 * (l2 - c23 * l3), 2 * (l3 - c23 * l2)
            if not abs(_k_det3(J)) > 1e-14:
                break
            _k_inv3(J, Ji)
            n1_ = l1 - (Ji[0, 0] * F0 + Ji[0, 1] * F1 + Ji[0, 2] * F2)
            n2_ = l2 - (Ji[1, 0] * F0 + Ji[1, 1] * F1 + Ji[1, 2] * F2)
            n3_ = l3 - (Ji[2, 0] * F0 + Ji[2, 1] * F1 + Ji[2, 2] * F2)
            G0 = n1_ * n1_ + n2_ * n2_ - 2 * c12 * n1_ * n2_ - a12
            G1 = n1_ * n1_ + n3_ * n3_ - 2 * c13 * n1_ * n3_ - a13
            G2 = n2_ * n2_ + n3_ * n3_ - 2 * c23 * n2_ * n3_ - a23
            if not max(max(abs(G0), abs(G1)), abs(G2)) < max(max(abs(F0), abs(F1)), abs(F2)):
                break
            l1, l2, l3, F0, F1, F2 = n1_, n2_, n3_, G0, G1, G2
        res = max(max(abs(F0), abs(F1)), abs(F2))
        if not (res <= _P3P_RESIDUAL_TOL * amax and l1 > 0 and l2 > 0 and l3 > 0):
            continue
        if not (np.isfinite(l1) and np.isfinite(l2) and np.isfinite(l3)):
            continue
        # the pose: ground differences = R · camera differences
        y00, y01, y02 = l1 * y[0, 0], l1 * y[0, 1], l1 * y[0, 2]
        for p in range(3):
            Ymat[p, 0] = l1 * y[0, p] - l2 * y[1, p]
            Ymat[p, 1] = l1 * y[0, p] - l3 * y[2, p]
        Ymat[0, 2] = Ymat[1, 0] * Ymat[2, 1] - Ymat[2, 0] * Ymat[1, 1]
        Ymat[1, 2] = Ymat[2, 0] * Ymat[0, 1] - Ymat[0, 0] * Ymat[2, 1]
        Ymat[2, 2] = Ymat[0, 0] * Ymat[1, 1] - Ymat[1, 0] * Ymat[0, 1]
        if not abs(_k_det3(Ymat)) > 1e-12:
            continue
        _k_inv3(Ymat, Ji)
        for q in range(3):
            Hm[0, q] = g1x * Ji[0, q] + g2x * Ji[1, q] + (g1y * g2z - g1z * g2y) * Ji[2, q]
            Hm[1, q] = g1y * Ji[0, q] + g2y * Ji[1, q] + (g1z * g2x - g1x * g2z) * Ji[2, q]
            Hm[2, q] = g1z * Ji[0, q] + g2z * Ji[1, q] + (g1x * g2y - g1y * g2x) * Ji[2, q]
        Rr = Rout[k]
        # Hm is a rotation up to the refined λ's residual: its quaternion (Shepperd) normalised
        # is the nearest rotation to rounding; Horn's 4×4 eigen-problem only where it is not
        if not (_k_near_rotation(Hm, Rr) or _k_rotation(Hm, Rr, N4, lam4, V4)):
            continue
        Cout[k, 0] = o0 - scale * (Rr[0, 0] * y00 + Rr[0, 1] * y01 + Rr[0, 2] * y02)
        Cout[k, 1] = o1 - scale * (Rr[1, 0] * y00 + Rr[1, 1] * y01 + Rr[1, 2] * y02)
        Cout[k, 2] = o2 - scale * (Rr[2, 0] * y00 + Rr[2, 1] * y01 + Rr[2, 2] * y02)
        valid[k] = True


def _k_chol(A, L, k):
    """Cholesky A = L Lᵀ of the leading k×k of SPD A into L's lower triangle, with the
    reciprocals of the pivots on L's diagonal (multiplications instead of divisions later);
    False where a pivot is not positive."""
    for c in range(k):
        s = A[c, c]
        for j in range(c):
            s -= L[c, j] * L[c, j]
        if not (s > 1e-300 * abs(A[c, c])):
            return False
        inv = 1.0 / np.sqrt(s)
        L[c, c] = inv
        for i in range(c + 1, k):
            t = A[i, c]
            for j in range(c):
                t -= L[i, j] * L[c, j]
            L[i, c] = t * inv
    return True


def _k_chol_solve_inplace(L, x, k):
    """x ← A⁻¹ x with L from :func:`_k_chol`."""
    for r in range(k):
        s = x[r]
        for j in range(r):
            s -= L[r, j] * x[j]
        x[r] = s * L[r, r]
    for r in range(k - 1, -1, -1):
        s = x[r]
        for j in range(r + 1, k):
            s -= L[j, r] * x[j]
        x[r] = s * L[r, r]


def _k_trilat(Q, S, m, lam, cands):
    """:func:`_trilaterate` for one image: candidates (in principal-axis coordinates)."""
    A = np.zeros((4, 4))
    y = np.zeros(4)
    for k in range(m):
        rhs = Q[k, 0] ** 2 + Q[k, 1] ** 2 + Q[k, 2] ** 2 - S[k] ** 2
        row = (2 * Q[k, 0], 2 * Q[k, 1], 2 * Q[k, 2], -1.0)
        for p in range(4):
            y[p] += row[p] * rhs
            for q in range(4):
                A[p, q] += row[p] * row[q]
    L = np.empty((4, 4))
    n = 0
    A3 = np.empty((3, 3))
    y3 = np.empty(3)
    idx = (0, 1, 3)
    for p in range(3):
        y3[p] = y[idx[p]]
        for q in range(3):
            A3[p, q] = A[idx[p], idx[q]]
    if _k_chol(A3, L, 3):
        _k_chol_solve_inplace(L, y3, 3)
        h = np.sqrt(max(y3[2] - y3[0] ** 2 - y3[1] ** 2, 0.0))
        cands[0, 0], cands[0, 1], cands[0, 2] = y3[0], y3[1], h
        cands[1, 0], cands[1, 1], cands[1, 2] = y3[0], y3[1], -h
        n = 2
    if m >= 5 and lam[0] > 0.0025 * lam[2] and _k_chol(A, L, 4):
        _k_chol_solve_inplace(L, y, 4)
        cands[n, 0], cands[n, 1], cands[n, 2] = y[0], y[1], y[2]
        n += 1
    return n


def _k_rodrigues(w0, w1, w2, E):
    """E = exp([w]×) (Rodrigues).  Below 0.01 rad sin θ/θ and (1 − cos θ)/θ² by their series to
    θ⁶ (the next terms are below 1e-21): no sin or cos, and no cancellation in 1 − cos θ."""
    t2 = w0 * w0 + w1 * w1 + w2 * w2
    if t2 < 1e-4:
        a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0))
        bb = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0))
    else:
        ang = np.sqrt(t2)
        a = np.sin(ang) / ang
        bb = (1.0 - np.cos(ang)) / t2
    K = ((0.0, -w2, w1), (w2, 0.0, -w0), (-w1, w0, 0.0))
    for p in range(3):
        for q in range(3):
            kk = K[p][0] * K[0][q] + K[p][1] * K[1][q] + K[p][2] * K[2][q]
            E[p, q] = (1.0 if p == q else 0.0) + a * K[p][q] + bb * kk
    return E


def _k_gn_normal(o, X, f, R, C, m, N, g, build):
    """Cost Σ v² at (R, C); with ``build`` also N, g of _normal_equations (camera side).  The
    sums run in scalars (registers), not in N and g."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = (R[0, 0], R[0, 1], R[0, 2], R[1, 0], R[1, 1], R[1, 2],
                                                   R[2, 0], R[2, 1], R[2, 2])
    c0, c1, c2 = C[0], C[1], C[2]
    cost = 0.0
    if not build:
        for k in range(m):
            d0, d1, d2 = X[0, k] - c0, X[1, k] - c1, X[2, k] - c2
            qx = r00 * d0 + r10 * d1 + r20 * d2
            qy = r01 * d0 + r11 * d1 + r21 * d2
            qz = r02 * d0 + r12 * d1 + r22 * d2
            iz = 1.0 / qz
            vx, vy = o[0, k] + f * (qx * iz), o[1, k] + f * (qy * iz)
            cost += vx * vx + vy * vy
        return cost
    # N and g from per-point moments of a = −f/qz, u = qx/qz, w = qy/qz (f is one per image):
    # the entries of _normal_equations' Jᵀ J and Jᵀ v with f factored out, N25 = 0 exactly
    saa = saau = saaw = saar = sa = sauw = sau2 = saw2 = sau = saw = sawr = saur = 0.0
    suw2 = sw1 = su1 = suwr = su = sw = sr = 0.0
    ga = gb = gc = gd = ge = gf = 0.0
    for k in range(m):
        d0, d1, d2 = X[0, k] - c0, X[1, k] - c1, X[2, k] - c2
        qx = r00 * d0 + r10 * d1 + r20 * d2
        qy = r01 * d0 + r11 * d1 + r21 * d2
        qz = r02 * d0 + r12 * d1 + r22 * d2
        iz = 1.0 / qz
        u, w = qx * iz, qy * iz
        vx, vy = o[0, k] + f * u, o[1, k] + f * w
        cost += vx * vx + vy * vy
        a = -f * iz
        u2, w2, uw = u * u, w * w, u * w
        r = u2 + w2
        aa = a * a
        saa += aa
        saau += aa * u
        saaw += aa * w
        saar += aa * r
        sa += a
        sauw += a * uw
        sau2 += a * u2
        saw2 += a * w2
        sau += a * u
        saw += a * w
        ar1 = a * (1.0 + r)
        sawr += ar1 * w
        saur += ar1 * u
        suw2 += uw * uw
        sw1 += (1.0 + w2) * (1.0 + w2)
        su1 += (1.0 + u2) * (1.0 + u2)
        suwr += uw * (2.0 + r)
        su += u
        sw += w
        sr += r
        ga += a * vx
        gb += a * vy
        gc += a * (u * vx + w * vy)
        gd += uw * vx + (1.0 + w2) * vy
        ge += (1.0 + u2) * vx + uw * vy
        gf += u * vy - w * vx
    ff = f * f
    g[0], g[1], g[2], g[3], g[4], g[5] = ga, gb, -gc, -f * gd, f * ge, f * gf
    N[0, 0], N[0, 1], N[0, 2] = saa, 0.0, -saau
    N[0, 3], N[0, 4], N[0, 5] = -f * sauw, f * (sa + sau2), -f * saw
    N[1, 1], N[1, 2], N[1, 3], N[1, 4], N[1, 5] = saa, -saaw, -f * (sa + saw2), f * sauw, f * sau
    N[2, 2], N[2, 3], N[2, 4], N[2, 5] = saar, f * sawr, -f * saur, 0.0
    N[3, 3], N[3, 4], N[3, 5] = ff * (suw2 + sw1), -ff * suwr, -ff * su
    N[4, 4], N[4, 5] = ff * (su1 + suw2), -ff * sw
    N[5, 5] = ff * sr
    for p in range(6):
        for q in range(p):
            N[p, q] = N[q, p]
    return cost


def _k_rotation(H, R, N4, lam4, V4):
    """R = the rotation nearest to H (max tr(Rᵀ H), as :func:`.rotation.nearest_rotation`), by
    Horn's quaternion: the eigenvector of the largest eigenvalue of a symmetric 4×4."""
    Sxx, Sxy, Sxz = H[0, 0], H[1, 0], H[2, 0]  # S = Hᵀ
    Syx, Syy, Syz = H[0, 1], H[1, 1], H[2, 1]
    Szx, Szy, Szz = H[0, 2], H[1, 2], H[2, 2]
    N4[0, 0], N4[1, 1] = Sxx + Syy + Szz, Sxx - Syy - Szz
    N4[2, 2], N4[3, 3] = -Sxx + Syy - Szz, -Sxx - Syy + Szz
    N4[0, 1] = N4[1, 0] = Syz - Szy
    N4[0, 2] = N4[2, 0] = Szx - Sxz
    N4[0, 3] = N4[3, 0] = Sxy - Syx
    N4[1, 2] = N4[2, 1] = Sxy + Syx
    N4[1, 3] = N4[3, 1] = Szx + Sxz
    N4[2, 3] = N4[3, 2] = Syz + Szy
    _k_eig(N4, lam4, V4, 4)
    if not lam4[3] - lam4[2] > 1e-12 * (abs(lam4[3]) + abs(lam4[0])):
        return False  # no unique nearest rotation
    _k_quat_to_matrix(V4[0, 3], V4[1, 3], V4[2, 3], V4[3, 3], R)
    return True


def _k_eig2(a, b, c):
    """[[a, b], [b, c]] → its eigenvalue largest in magnitude, the other one and the unit
    eigenvector (x, y) of the first (the other's is (−y, x)), in closed form."""
    h = 0.5 * (a + c)
    d = np.sqrt((0.5 * (a - c)) ** 2 + b * b)
    big = h + d if h >= 0 else h - d
    small = (a * c - b * b) / big if big != 0 else 0.0  # the product is the determinant
    # the eigenvector is orthogonal to the larger row of S − big·I
    r0x, r0y, r1x, r1y = a - big, b, b, c - big
    if r0x * r0x + r0y * r0y >= r1x * r1x + r1y * r1y:
        x, y = -r0y, r0x
    else:
        x, y = -r1y, r1x
    nn = np.sqrt(x * x + y * y)
    if not nn > 0:
        return big, small, 1.0, 0.0
    return big, small, x / nn, y / nn


def _k_line_pair_eig(D, V):
    """Of a singular symmetric 3×3 (a degenerate conic): its two other eigenvalues, largest
    magnitude first, and their unit eigenvectors into V[:, 0], V[:, 1] — closed form (the
    roots of λ² − tr λ + c2, the determinant being 0; each vector the largest cross product of
    two rows of D − λI)."""
    tr = D[0, 0] + D[1, 1] + D[2, 2]
    c2 = (D[0, 0] * D[1, 1] - D[0, 1] * D[1, 0]) + (D[0, 0] * D[2, 2] - D[0, 2] * D[2, 0]) \
        + (D[1, 1] * D[2, 2] - D[1, 2] * D[2, 1])
    disc = np.sqrt(max(tr * tr - 4.0 * c2, 0.0))
    wa = 0.5 * (tr + disc) if tr >= 0 else 0.5 * (tr - disc)
    wb = c2 / wa if wa != 0 else 0.0
    for col in range(2):
        lam = wa if col == 0 else wb
        a00, a11, a22 = D[0, 0] - lam, D[1, 1] - lam, D[2, 2] - lam
        a01, a02, a12 = D[0, 1], D[0, 2], D[1, 2]
        # rows (a00, a01, a02), (a01, a11, a12), (a02, a12, a22): the three cross products
        best = -1.0
        for k in range(3):
            if k == 0:
                x, y, z = a01 * a12 - a02 * a11, a02 * a01 - a00 * a12, a00 * a11 - a01 * a01
            elif k == 1:
                x, y, z = a01 * a22 - a02 * a12, a02 * a02 - a00 * a22, a00 * a12 - a01 * a02
            else:
                x, y, z = a11 * a22 - a12 * a12, a12 * a02 - a01 * a22, a01 * a12 - a11 * a02
            nn = x * x + y * y + z * z
            if nn > best:
                best = nn
                V[0, col], V[1, col], V[2, col] = x, y, z
        nn = np.sqrt(best)
        if not nn > 0:
            V[0, col], V[1, col], V[2, col], nn = (1.0, 0.0, 0.0, 1.0) if col == 0 else (0.0, 1.0, 0.0, 1.0)
        V[0, col], V[1, col], V[2, col] = V[0, col] / nn, V[1, col] / nn, V[2, col] / nn
    return wa, wb


def _k_quat_to_matrix(q0, qx, qy, qz, R):
    """R of the (not necessarily unit) quaternion q, as :func:`_k_rotation` builds it."""
    s = 1.0 / (q0 * q0 + qx * qx + qy * qy + qz * qz)
    t = 2.0 * s
    R[0, 0] = (q0 * q0 + qx * qx - qy * qy - qz * qz) * s
    R[0, 1] = (qx * qy - q0 * qz) * t
    R[0, 2] = (qx * qz + q0 * qy) * t
    R[1, 0] = (qy * qx + q0 * qz) * t
    R[1, 1] = (q0 * q0 - qx * qx + qy * qy - qz * qz) * s
    R[1, 2] = (qy * qz - q0 * qx) * t
    R[2, 0] = (qz * qx - q0 * qy) * t
    R[2, 1] = (qz * qy + q0 * qx) * t
    R[2, 2] = (q0 * q0 - qx * qx - qy * qy + qz * qz) * s


def _k_near_rotation(H, R):
    """R = the rotation nearest to H when H is one already up to 1e-9 (HᵀH = I, det > 0):
    Shepperd's quaternion of H, normalised — no eigen-problem.  False otherwise."""
    worst = 0.0
    for p in range(3):
        for q in range(p, 3):
            d = H[0, p] * H[0, q] + H[1, p] * H[1, q] + H[2, p] * H[2, q] - (1.0 if p == q else 0.0)
            worst = max(worst, abs(d))
    if not (worst <= 1e-9 and _k_det3(H) > 0):
        return False
    t = H[0, 0] + H[1, 1] + H[2, 2]
    # the largest of 4 q0², 4 qx², 4 qy², 4 qz² (minus 1) keeps the divisions well away from 0
    # (the quaternion's scale does not matter: the largest component is set to its square)
    if t >= max(H[0, 0], H[1, 1], H[2, 2]):
        q = 1.0 + t
        _k_quat_to_matrix(q, H[2, 1] - H[1, 2], H[0, 2] - H[2, 0], H[1, 0] - H[0, 1], R)
    elif H[0, 0] >= H[1, 1] and H[0, 0] >= H[2, 2]:
        q = 1.0 + H[0, 0] - H[1, 1] - H[2, 2]
        _k_quat_to_matrix(H[2, 1] - H[1, 2], q, H[0, 1] + H[1, 0], H[0, 2] + H[2, 0], R)
    elif H[1, 1] >= H[2, 2]:
        q = 1.0 - H[0, 0] + H[1, 1] - H[2, 2]
        _k_quat_to_matrix(H[0, 2] - H[2, 0], H[0, 1] + H[1, 0], q, H[1, 2] + H[2, 1], R)
    else:
        q = 1.0 - H[0, 0] - H[1, 1] + H[2, 2]
        _k_quat_to_matrix(H[1, 0] - H[0, 1], H[0, 2] + H[2, 0], H[1, 2] + H[2, 1], q, R)
    return True


def _k_eig(A, lam, V, k):
    """Eigenvalues (ascending) and eigenvectors (columns) of a symmetric k×k, cyclic Jacobi
    (raw eigenvalues; the caller clips).  A is overwritten."""
    a = A
    for p in range(k):
        for q in range(k):
            V[p, q] = 1.0 if p == q else 0.0
    for _ in range(50):
        off = 0.0
        diag = 0.0
        for p in range(k):
            diag += a[p, p] ** 2
            for q in range(p + 1, k):
                off += a[p, q] ** 2
        if off <= 1e-26 * diag:
            break
        for p in range(k):
            for q in range(p + 1, k):
                if a[p, q] == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * a[p, q])
                t = (1.0 if theta >= 0 else -1.0) / (abs(theta) + np.sqrt(theta * theta + 1.0))
                c = 1.0 / np.sqrt(t * t + 1.0)
                s_ = t * c
                for r in range(k):  # a ← Jᵀ a J, V ← V J
                    arp, arq = a[r, p], a[r, q]
                    a[r, p], a[r, q] = c * arp - s_ * arq, s_ * arp + c * arq
                for r in range(k):
                    apr, aqr = a[p, r], a[q, r]
                    a[p, r], a[q, r] = c * apr - s_ * aqr, s_ * apr + c * aqr
                for r in range(k):
                    vrp, vrq = V[r, p], V[r, q]
                    V[r, p], V[r, q] = c * vrp - s_ * vrq, s_ * vrp + c * vrq
    for i in range(k):
        lam[i] = a[i, i]
    for i in range(k - 1):  # sort ascending, vectors along
        for j in range(k - 1 - i):
            if lam[j] > lam[j + 1]:
                lam[j], lam[j + 1] = lam[j + 1], lam[j]
                for r in range(k):
                    V[r, j], V[r, j + 1] = V[r, j + 1], V[r, j]

__all__ = ["BatchResult", "STATUSES", "solve_batch"]
