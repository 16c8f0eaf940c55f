"""The compiled kernel's collinearity adjustment for one image: the normal equations from
per-point moments, damped Gauss–Newton (:func:`.numpy_adjust._gauss_newton`'s steps and
convergence test) and the covariance.

Compiled by :func:`.compiled_engine._engine_kernel`.
"""

from __future__ import annotations

import numpy as np

from .kernel_linalg import _k_chol, _k_chol_solve_inplace, _k_rodrigues


def _k_gn(o, X, fb, R, C, m, max_iter, N6, g6, L6, st, E, Rt, Ct):
    """:func:`.numpy_adjust._gauss_newton` for one image from (R, C), updated in place → (cost, converged,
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
