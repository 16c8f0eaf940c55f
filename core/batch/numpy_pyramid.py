"""The pyramid method for every image of a chunk (numpy, structure of arrays, batch last).

:func:`.pyramid.pyramid`'s steps vectorised: the cosine-law least squares as batched normal
equations (eq. 5–7), the centre from the distance equations from the paper's start and the
trilateration candidates (eq. 1–4), the attitude by Procrustes (eq. 8).
"""

from __future__ import annotations

import numpy as np

from .numpy_linalg import _nearest_rotation, _spd_solve

# iterations of the cosine law and of the centre in the numpy engine's fast seed (see _pyramid)
_FAST_ITER = 2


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
