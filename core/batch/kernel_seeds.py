"""The compiled kernel's starting poses for one image: the paper's pyramid (the exact path's
seed, as :func:`.numpy_pyramid._pyramid` runs it) and the P3P pose of one well-spread triple
(the fast path's seed).

Compiled by :func:`.compiled_engine._engine_kernel`.
"""

from __future__ import annotations

import numpy as np

from .kernel_linalg import _k_chol, _k_chol_solve_inplace, _k_eig, _k_rotation
from .kernel_p3p import _k_p3p


def _k_pyramid(o, X, fb, m, max_iter, ws, R, C):
    """The exact path's seed: the paper's pyramid (:func:`.numpy_pyramid._pyramid`, iterations to tolerance,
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


def _k_seed(o, X, fb, m, u, cosm, D2, scale, lam, V, iters, S, Nm, gm, Lm, Q, cands, N6, g6, L6, H, Rc,
            N4, lam4, V4, C, Rb, Cb):
    """:func:`.numpy_pyramid._pyramid` for one image → (Rb, Cb), the paper's method as the numpy exact path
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


def _k_trilat(Q, S, m, lam, cands):
    """:func:`.numpy_pyramid._trilaterate` for one image: candidates (in principal-axis coordinates)."""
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
