"""Small linear algebra over the batch axis for the numpy engine: arrays (k, k, B), batch last.

k×k systems (3×3 … n×n) are solved by an unrolled Cholesky over long contiguous arrays instead
of one LAPACK call per image; the nearest rotation by Higham's scaled Newton iteration.
"""

from __future__ import annotations

import numpy as np

# Cholesky pivots below this (relative to the diagonal) count as singular
_PIVOT_TOL = 1e-300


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
