"""The collinearity adjustment for every image of a chunk (numpy, structure of arrays).

:func:`.collinearity.adjust`'s unweighted damped Gauss–Newton with per-image convergence
masks, in camera-side parameters; the covariance in the single solve's parameters.
"""

from __future__ import annotations

import numpy as np

from .numpy_linalg import _chol_solve, _cholesky, _spd_solve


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
