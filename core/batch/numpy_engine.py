"""The numpy engine: one chunk of images solved with :func:`.solver.solve`'s algorithm.

The same steps as the single solve, vectorised over the images: the geometry checks, the
pyramid seed (:mod:`.numpy_pyramid`), the collinearity Gauss–Newton with per-image damping and
convergence masks (:mod:`.numpy_adjust`) and — for the images :func:`.solver.solve` checks (few
points, or a suspicious result) — the independent P3P starts of :mod:`.starts`, lowest cost
wins.  Images with more points than ``check_up_to`` try a cheap seed first (the fast path) and
take the exact path only where its answer is not clean.

Internally every array keeps the batch axis *last* (structure of arrays: ``X[k]`` is the k-th
coordinate of every point of every image, shape (n, B)), so that each step is a handful of
element-wise numpy operations over long contiguous arrays.  This engine is the reference the
compiled one is tested against.
"""

from __future__ import annotations

import numpy as np

from ..minimal import p3p_batch
from ..starts import triples
from ..thresholds import (
    AMBIGUOUS_COST_RATIO,
    MAX_EXTRA_STARTS,
    NO_SOLUTION_RATIO,
    PRECISION_RATIO,
    SAME_BASIN,
)
from .cameras import _OneCamera
from .numpy_adjust import _cost, _finish, _gauss_newton, _Scene
from .numpy_pyramid import _pyramid
from .statuses import _CODE, BEHIND, CONVERGED, DEGENERATE, NO_SOLUTION, NOT_CONVERGED, STATUSES, TOO_FEW

# P3P checks run on sub-chunks: 12 triples × 4 roots per image make large temporaries
_P3P_CHUNK = 1024
# Gauss–Newton iterations on the fast path before an image is handed to the exact path
_FAST_MAX_ITER = 12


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
    rivals_out = np.zeros(Bc, dtype=np.int8)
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
        rivals_out[rows[good]] = res["rivals"][good]
    sl = rows_out
    out.position[sl] = C_out
    out.rotation[sl] = R_out
    out.covariance[sl] = cov_out
    out.sigma0[sl] = s0_out
    out.iterations[sl] = it_out
    out.n_used[sl] = n_used
    out.status[sl] = np.asarray(STATUSES)[status]
    if out.checks is not None:
        out.checks.rivals[sl] = rivals_out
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
    rivals = np.zeros(B, dtype=np.int8)  # other minima within AMBIGUOUS_COST_RATIO (the P3P check's)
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
        rivals[live] = r["rivals"]
    return {"R": R, "C": C, "cov": cov, "sigma0": sigma0, "status": status, "iterations": iterations,
            "rivals": rivals}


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
        clean = ok & conv & np.isfinite(cost) & (s0 <= PRECISION_RATIO * f)
    a = np.flatnonzero(clean)
    cov, sigma0, qz = _finish(sc.take(a), R[:, :, a], C[:, a], cost[a])
    front = np.all(qz < 0, 0)
    a, cov, sigma0 = a[front], cov[front], sigma0[front]
    accepted = np.zeros(B, dtype=bool)
    accepted[a] = True
    return {"accepted": accepted, "R": np.moveaxis(R[:, :, a], -1, 0), "C": C[:, a].T, "cov": cov,
            "sigma0": sigma0, "iterations": its[a]}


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


def _adjust_checked(obs, G, f, R0, C0, max_iter, check_up_to):
    """:func:`.solver._adjust_checked` for every image: the adjustment from the seed, and for the
    images the single solve checks, the best distinct P3P starts; lowest cost wins."""
    B, m = obs.shape[:2]
    sc = _Scene(obs, G, f)
    R, C, cost, conv, its = _gauss_newton(sc, np.moveaxis(R0, 0, -1), C0.T.copy(), max_iter)
    cov, sigma0, qz = _finish(sc, R, C, cost)
    suspicious = ~conv | ~np.isfinite(cost)
    if m > 3:
        suspicious |= sigma0 > PRECISION_RATIO * f
    check = np.flatnonzero(suspicious | (m <= check_up_to))
    rivals = np.zeros(B, dtype=np.int8)
    for s in range(0, check.size, _P3P_CHUNK):
        rows = check[s:s + _P3P_CHUNK]
        Rw, Cw, cw, convw, itw, rivals[rows] = _p3p_check(obs[rows], G[rows], f[rows], sc.take(rows),
                                                          R[:, :, rows], C[:, rows], cost[rows], conv[rows],
                                                          its[rows], max_iter)
        changed = np.flatnonzero(np.any(Rw != R[:, :, rows], (0, 1)) | np.any(Cw != C[:, rows], 0))
        if changed.size:
            k = rows[changed]
            R[:, :, k], C[:, k], cost[k], conv[k], its[k] = (Rw[:, :, changed], Cw[:, changed],
                                                            cw[changed], convw[changed], itw[changed])
            cov[k], sigma0[k], qz[:, k] = _finish(sc.take(k), R[:, :, k], C[:, k], cost[k])
    status = np.full(B, _CODE[CONVERGED], dtype=np.int8)
    # the single solve's order of checks: convergence, points in front, then a consistent fit
    with np.errstate(invalid="ignore"):
        status[np.isfinite(sigma0) & (sigma0 > NO_SOLUTION_RATIO * f)] = _CODE[NO_SOLUTION]
    status[np.any(qz >= 0, 0) | ~np.all(np.isfinite(qz), 0)] = _CODE[BEHIND]
    status[~conv] = _CODE[NOT_CONVERGED]
    return {"R": np.moveaxis(R, -1, 0), "C": C.T, "cov": cov, "sigma0": sigma0, "status": status,
            "iterations": its, "rivals": rivals}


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
    bound = np.where(best_ok & (m != 3), AMBIGUOUS_COST_RATIO * cost, np.inf)
    # distinct() over the candidates in order; only those in front and within the bound are used
    need = MAX_EXTRA_STARTS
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
                                             SAME_BASIN)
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
    # the single solve's rivals: the other minima found within AMBIGUOUS_COST_RATIO of the winner's cost
    near = Sok & (Scost <= AMBIGUOUS_COST_RATIO * np.maximum(outcost, 1e-300)[:, None])
    near[rows, win] = False
    rivals = near.sum(1).astype(np.int8)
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
    return outR, outC, outcost, outconv, outits, rivals
