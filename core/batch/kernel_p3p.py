"""The compiled kernel's P3P: :func:`.minimal.p3p_batch` (Lambda Twist) for one triple, in
scalar code with closed-form 2×2 and degenerate-conic eigen-problems and a cubic root.

Compiled by :func:`.compiled_engine._engine_kernel`.
"""

from __future__ import annotations

import numpy as np

from ..minimal import COLLINEAR_SINE, P3P_RESIDUAL_TOL
from .kernel_linalg import _k_det3, _k_inv3, _k_near_rotation, _k_rotation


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
    if np.sqrt(cx * cx + cy * cy + cz * cz) <= COLLINEAR_SINE * np.sqrt(a12) * np.sqrt(a13):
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
        if not (res <= P3P_RESIDUAL_TOL * amax and l1 > 0 and l2 > 0 and l3 > 0):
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
