"""Scalar linear algebra for the compiled kernel: Cholesky, 3×3 determinant and inverse,
Rodrigues, the nearest rotation (Shepperd's and Horn's quaternions) and a Jacobi eigen-solver.

Plain loops over scalars and small preallocated arrays, no allocation and no BLAS/LAPACK
(numba's linear algebra would need scipy); compiled by :func:`.compiled_engine._engine_kernel`.
"""

from __future__ import annotations

import numpy as np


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
