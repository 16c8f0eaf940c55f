"""The pyramid method with redundant control points (Guan, Cheng & Lü, 2007).

The projection centre S and the ground points form pyramids whose apex angles are known from
the image rays.  The method takes three steps, each a least-squares problem over every
control point:

1. the distances S_i from the centre to every ground point, by the cosine law on every pair
   of points (eq. 5–7);
2. the centre from the distance equations S_i² = (X_i − Xs)² + (Y_i − Ys)² + (Z_i − Zs)²
   (eq. 1–4), with σ0 and the centre's precision from Q = (BᵀB)⁻¹;
3. the attitude from the direction cosines (eq. 8): for n > 3 the least-squares rotation
   between image and ground rays (SVD, proper and orthonormal).

The paper's starting values (centre above the points at the mean scale, distances from the
mean scale) assume a near-vertical photograph; for oblique and terrestrial images they can lead
the iterations to a wrong solution.  So this module also derives the centre from the distances
in closed form (trilateration), keeps the candidate on the side that puts every point in front
of the camera, and lets the caller restart the cosine-law iteration from other starting
distances (see :func:`pyramid`, argument ``initial_distances``).

All arrays are float64; nothing loops over points in Python.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .errors import ResectError
from .i18n import N_
from .rotation import nearest_rotation

# the centre iteration uses moment sums while the centre is within this many point extents of the
# points' centroid (their rounding is then ~1e-12 of the step); farther out, the points themselves
MOMENT_RATIO = 100.0


@dataclass(frozen=True)
class PyramidResult:
    """The seed solution and its iteration history (the paper's Tables 2 and 3)."""

    position: np.ndarray  # (3,) projection centre
    position_std: np.ndarray  # (3,) σ of Xs, Ys, Zs from the distance equations (eq. 4)
    sigma0: float  # σ0 of the distance equations (metres), NaN when n = 3
    rotation: np.ndarray  # (3, 3) R: image vectors -> ground directions (eq. 8)
    distances: np.ndarray  # (n,) S_i
    distance_history: Tuple[np.ndarray, ...]  # dS per cosine-law iteration
    centre_history: Tuple[np.ndarray, ...]  # (dXs, dYs, dZs) per distance-equation iteration
    cosine_rms: float  # RMS misclosure of the cosine-law equations (m²/ m), after the iteration
    start: str  # "paper" (eq. 5 starting values) or "trilateration"
    converged: bool


@functools.lru_cache(maxsize=64)
def _pair_indices(n: int):
    i, j = np.triu_indices(n, 1)
    i.flags.writeable = j.flags.writeable = False  # shared between calls
    return i, j


def pair_indices(n: int):
    return _pair_indices(int(n))


def apex_cosines(image_vectors: np.ndarray):
    """cos∠aSb for every pair of image rays (the apex angles of the pyramid)."""
    u = image_vectors / np.linalg.norm(image_vectors, axis=-1, keepdims=True)
    i, j = pair_indices(len(u))
    return np.einsum("kd,kd->k", u[i], u[j])


def mean_scale(image_vectors: np.ndarray, ground: np.ndarray) -> float:
    """m = mean of D_ij / d_ij over all pairs (ground over image distances), eq. 5."""
    i, j = pair_indices(len(ground))
    d_img = np.linalg.norm(image_vectors[i, :2] - image_vectors[j, :2], axis=-1)
    d_gnd = np.linalg.norm(ground[i] - ground[j], axis=-1)
    ok = d_img > 0
    if not ok.any():
        raise ResectError(N_("image points: all image points coincide"), field="x")
    r = d_gnd[ok] / d_img[ok]
    return float(r.sum() / r.size)  # the mean


def cosine_law_distances(image_vectors, ground, initial, tol=1e-6, max_iter=50):
    """Least squares on the cosine law, eq. 6–7.

    For every pair (i, j): D_ij² = S_i² + S_j² − 2·S_i·S_j·cos∠iSj.  Linearised at S⁰:
    2(S_i − S_j cos)·dS_i + 2(S_j − S_i cos)·dS_j = D_ij² − (S_i² + S_j² − 2 S_i S_j cos).
    Returns the distances, the corrections of every iteration, the RMS misclosure of the
    equations divided by the mean distance (metres), and whether the corrections fell below
    ``tol`` (relative to the distances).
    """
    n = len(ground)
    # dense (n, n) forms: each pair appears twice, symmetrically, so AᵀA and Aᵀl are row sums of
    # element-wise products — about ten numpy calls per iteration whatever n is.  With
    # a_ij = S_i − S_j cos_ij (half the coefficient of dS_i in the equation of pair (i, j); zero
    # on the diagonal, where cos = 1) the model is S_i a_ij + S_j a_ji, the normal matrix is
    # 4(a ∘ aᵀ + diag Σ_j a_ij²) and the right side 2 Σ_j a_ij l_ij: dS is half the solution
    # with a alone (exact: powers of two).
    u = image_vectors / np.linalg.norm(image_vectors, axis=-1, keepdims=True)
    cos = u @ u.T
    cos.flat[::n + 1] = 1.0
    d = ground[:, None] - ground[None]
    D2 = np.einsum("ijk,ijk->ij", d, d)
    S = np.array(initial, dtype=float)
    history = []
    converged = False
    X = np.empty((2, n, n))  # a and the misclosures l
    AX = np.empty((2, n, n))  # a·a and a·l, summed over rows in one call
    N = np.empty((n, n))
    N_diag = N.reshape(-1)[::n + 1]  # a view: the diagonal written in place
    a, mis = X[0], X[1]
    for _ in range(max_iter):
        col = S[:, None]
        np.subtract(col, cos * S, out=a)
        M = col * a
        np.subtract(D2, M + M.T, out=mis)
        np.multiply(a, a.T, out=N)
        np.multiply(a, X, out=AX)
        sums = AX.sum(axis=2)
        N_diag[:] = sums[0]
        try:
            dS = np.linalg.solve(N, sums[1])
        except np.linalg.LinAlgError:
            dS = np.linalg.lstsq(N, sums[1], rcond=None)[0]
        dS *= 0.5
        S = S + dS
        history.append(dS)
        Sl, dl = S.tolist(), dS.tolist()
        if not math.isfinite(sum(Sl)):
            break
        if max(map(abs, dl)) <= tol * max(1.0, max(map(abs, Sl))):
            converged = True
            break
    # the misclosures at the final distances: symmetric with a zero diagonal, so the sum over
    # the dense matrix is twice the sum over the pairs
    npairs = n * (n - 1) // 2
    M = S[:, None] * (S[:, None] - cos * S)
    misclosure = D2 - (M + M.T)
    # misclosure is in m²; dividing by 2·mean S gives an equivalent distance error in metres
    rms = (math.sqrt(float(np.sum(misclosure * misclosure)) / (2 * npairs))
           / (2 * float(np.abs(S).sum()) / n)) if npairs else 0.0
    return S, tuple(history), rms, converged and bool(np.all(S > 0))


def centre_from_distances(ground, S, start, tol=1e-8, max_iter=50):
    """The centre from the distance equations (eq. 1–4), Gauss–Newton from ``start``.

    F_i = (X_i − Xs)² + (Y_i − Ys)² + (Z_i − Zs)² − S_i² = 0, linearised at the current centre
    as the paper does: −2(X_i − Xs)·dXs − 2(Y_i − Ys)·dYs − 2(Z_i − Zs)·dZs = S_i² − S_i⁰²
    (this form reproduces the corrections of the paper's Table 3).  At convergence the
    precision is stated in metres on the distances themselves: with B the unit vectors
    −(P_i − C)/S_i and V = |P_i − C| − S_i, σ0 = sqrt(VᵀV / (n − 3)) and σ = σ0·sqrt(diag Q),
    Q = (BᵀB)⁻¹.

    ``start`` may hold several starting centres (K, 3): they are iterated together.  Returns
    centres, σ, σ0, the corrections of every iteration (one (K, 3) array each; a start that
    has converged gets zeros) and a convergence flag per start.
    """
    C = np.array(start, dtype=float)
    single = C.ndim == 1
    C = np.atleast_2d(C)
    S = np.asarray(S, dtype=float)
    ground = np.asarray(ground, dtype=float)
    limit = tol * max(1.0, float(np.max(S)))
    rows, done, C = _centre_iterations(ground, S, C, limit, max_iter)
    converged = done & np.all(np.isfinite(C), axis=1)
    precision = [centre_precision(ground, S, c) for c in C]  # K is a handful of starts
    std = np.array([p[0] for p in precision])
    sigma0 = np.array([p[1] for p in precision])
    if single:
        return C[0], std[0], float(sigma0[0]), tuple(np.array(rows[0])), bool(converged[0])
    T = max((len(r) for r in rows), default=0)
    steps = np.zeros((T, len(C), 3))
    for k, r in enumerate(rows):
        if r:
            steps[:len(r), k] = r
    return C, std, sigma0, tuple(steps), converged


def centre_precision(ground, S, C):
    """σ of the centre C (3,) and σ0 of the distance equations (eq. 4) → (std (3,), σ0).

    With B the unit vectors −(P_i − C)/S_i and V = |P_i − C| − S_i: σ0 = sqrt(VᵀV / (n − 3)),
    σ = σ0·sqrt(diag Q), Q = (BᵀB)⁻¹ (its diagonal by cofactors: a 3 × 3 in plain floats).
    NaN for n = 3.
    """
    n = len(S)
    if n <= 3:
        return np.full(3, np.nan), math.nan
    d = ground - C
    S0 = np.sqrt(np.einsum("ni,ni->n", d, d))
    V = S0 - S
    sigma0 = math.sqrt(float(V @ V) / (n - 3))
    B = d / S0[:, None]  # the sign of B does not enter BᵀB
    BtB = B.T @ B
    (a00, a01, a02), (_, a11, a12), (_, _, a22) = BtB.tolist()
    c00, c11, c22 = a11 * a22 - a12 * a12, a00 * a22 - a02 * a02, a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * (a02 * a12 - a01 * a22) + a02 * (a01 * a12 - a02 * a11)
    if not math.isfinite(det):  # a diverged centre
        return np.full(3, np.nan), sigma0
    if det > 1e-12 * (a00 + a11 + a22) ** 3:
        q = [c00 / det, c11 / det, c22 / det]
    else:  # (nearly) singular: the pseudo-inverse's diagonal
        q = np.diag(np.linalg.pinv(BtB)).tolist()
    return np.array([sigma0 * math.sqrt(abs(x)) for x in q]), sigma0


def _centre_iterations(ground, S, C0, limit, max_iter):
    """:func:`centre_from_distances`' iteration for K starts → the corrections of each start
    (a list of (dx, dy, dz) per start), done (K,), centres (K, 3).

    The normal equations of eq. 1–4 need only moments of the points: with the points centred,
    d_i = P_i − C and l_i = S_i² − |d_i|²,
    Σ d dᵀ = M2 − M1 Cᵀ − C M1ᵀ + n C Cᵀ and Σ d l = Σ P a + 2 M2 C − |C|² M1 − C (Σa + 2 M1·C − n|C|²),
    a_i = S_i² − |P_i|², M1 = Σ P, M2 = Σ P Pᵀ.  So one iteration is a 3×3 solve whatever n is,
    done in plain floats per start (the iteration converges only linearly from some starts and
    may run to ``max_iter``; tiny numpy calls would cost far more than the arithmetic).  The
    correction is dC = (4 Σ d dᵀ)⁻¹ (−2 Σ d l), the paper's step.  A start stops when its step is
    below ``limit`` or its centre is no longer finite.
    """
    centroid = ground.sum(axis=0) / len(ground)  # the mean
    Pc = ground - centroid
    a = S * S - np.einsum("ni,ni->n", Pc, Pc)
    (m00, m01, m02), (_, m11, m12), (_, _, m22) = (Pc.T @ Pc).tolist()
    p0, p1, p2 = (Pc.T @ a).tolist()
    q0, q1, q2 = Pc.sum(axis=0).tolist()
    sa, n = float(a.sum()), float(len(S))
    S2 = S * S
    # the moment sums cancel when the centre is far from the points compared with their extent
    # (relative rounding grows like (|C|/extent)²): beyond this ratio the step is formed point by point
    near2 = (MOMENT_RATIO**2) * float(np.max(np.einsum("ni,ni->n", Pc, Pc)))
    K = len(C0)
    rows = [[] for _ in range(K)]
    done, finals = [], []
    for k, (x, y, z) in enumerate((C0 - centroid).tolist()):
        out = rows[k]
        finished = False
        for _ in range(max_iter):
            cc = x * x + y * y + z * z
            if cc <= near2:
                # the moment form, inline (this loop is the pyramid's hottest Python): the 3 × 3
                # normal equations Σ d dᵀ and Σ d l, then Cramer's rule (the matrix is symmetric)
                sr = sa + 2.0 * (q0 * x + q1 * y + q2 * z) - n * cc
                r0 = p0 + 2.0 * (m00 * x + m01 * y + m02 * z) - cc * q0 - x * sr
                r1 = p1 + 2.0 * (m01 * x + m11 * y + m12 * z) - cc * q1 - y * sr
                r2 = p2 + 2.0 * (m02 * x + m12 * y + m22 * z) - cc * q2 - z * sr
                a00 = m00 - 2.0 * q0 * x + n * x * x
                a11 = m11 - 2.0 * q1 * y + n * y * y
                a22 = m22 - 2.0 * q2 * z + n * z * z
                a01 = m01 - q0 * y - q1 * x + n * x * y
                a02 = m02 - q0 * z - q2 * x + n * x * z
                a12 = m12 - q1 * z - q2 * y + n * y * z
                c00, c01, c02 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11
                det = a00 * c00 + a01 * c01 + a02 * c02
                c11, c12, c22 = a00 * a22 - a02 * a02, a01 * a02 - a00 * a12, a00 * a11 - a01 * a01
                h = -0.5 / det if det != 0.0 else math.nan
                dx = h * (c00 * r0 + c01 * r1 + c02 * r2)
                dy = h * (c01 * r0 + c11 * r1 + c12 * r2)
                dz = h * (c02 * r0 + c12 * r1 + c22 * r2)
            else:
                dx, dy, dz = _centre_step_direct(Pc, S2, x, y, z)
            x, y, z = x + dx, y + dy, z + dz
            out.append((dx, dy, dz))
            if max(abs(dx), abs(dy), abs(dz)) <= limit or not (
                    math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
                finished = True
                break
        done.append(finished)
        finals.append((x, y, z))
    return rows, np.array(done, dtype=bool), np.array(finals).reshape(K, 3) + centroid


def _centre_step_direct(Pc, S2, x, y, z):
    """One correction of eq. 1–4 from the points themselves (the far-centre case of
    :func:`_centre_iterations`): dC = −½ (Σ d dᵀ)⁻¹ Σ d l, d = P − C, l = S² − |d|²."""
    d = Pc - np.array([x, y, z])
    lv = S2 - np.einsum("ni,ni->n", d, d)
    try:
        step = np.linalg.solve(d.T @ d, d.T @ lv)
    except np.linalg.LinAlgError:
        return math.nan, math.nan, math.nan
    dx, dy, dz = (-0.5 * step).tolist()
    return dx, dy, dz


def trilaterate(ground, S):
    """Closed-form centres from the distances (trilateration): a list of candidates.

    With Q_i the points relative to their centroid, |Q_i − c|² = S_i² is linear in (c, w = |c|²):
    2 Q_i·c − w = |Q_i|² − S_i².  For points that are nearly coplanar the component of c along
    the plane's normal is not determined by the linear part; it follows from w, with both
    signs: the two mirror-image centres either side of the plane.  The caller keeps the one
    that puts every point in front of the camera.
    """
    n = len(S)
    centroid = ground.sum(axis=0) / n  # the mean
    Pc = ground - centroid
    _, sv, Vt = np.linalg.svd(Pc, full_matrices=False)
    Q = Pc @ Vt.T  # coordinates along the principal axes, normal last
    rhs = np.einsum("ni,ni->n", Q, Q) - S * S
    A = np.empty((n, 4))  # the columns 2Q (3) and −1 (for w)
    np.multiply(Q, 2.0, out=A[:, :3])
    A[:, 3] = -1.0
    # in-plane solve (c1, c2, w), then the normal offset ±sqrt(w − c1² − c2²)
    c1, c2, w = _least_squares(A[:, _IN_PLANE], rhs).tolist()
    h = math.sqrt(max(w - c1 * c1 - c2 * c2, 0.0))
    candidates = [[c1, c2, h], [c1, c2, -h]]
    if n >= 5 and sv[2] > 0.05 * sv[0]:
        # clearly three-dimensional control: the full linear solution is unique
        candidates.append(_least_squares(A, rhs)[:3].tolist())
    return list(np.array(candidates) @ Vt + centroid)


_IN_PLANE = [0, 1, 3]  # trilaterate's columns for c1, c2 and w


def _least_squares(A, b):
    """min |Ax − b| for trilaterate's systems: their columns (centred principal-axis coordinates
    and ones) are orthogonal, so the normal equations are as well conditioned as A itself and far
    cheaper than an SVD-based lstsq; lstsq when they are singular."""
    try:
        return np.linalg.solve(A.T @ A, A.T @ b)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(A, b, rcond=None)[0]


def attitude_from_rays(image_vectors, ground, centre, weights=None):
    """R from the direction cosines (eq. 8), in least squares over every point.

    Minimises Σ w_i |g_i − R u_i|² between the unit image rays u_i and the unit ground rays
    g_i = (P_i − C)/|P_i − C|: the orthogonal Procrustes problem, solved by SVD with det R = +1
    (for n = 3 exact data this equals the paper's inverse of eq. 8, and stays orthonormal under
    noise).  ``centre`` may be (K, 3) for several candidate centres.  Returns R and the RMS
    misalignment of the rays (radians).
    """
    u = image_vectors / np.sqrt(np.einsum("ni,ni->n", image_vectors, image_vectors))[:, None]
    g = ground - np.asarray(centre)[..., None, :]
    g /= np.sqrt(np.einsum("...ni,...ni->...n", g, g))[..., None]
    gw = g if weights is None else g * np.asarray(weights, dtype=float)[:, None]
    R = nearest_rotation(np.einsum("...ni,nj->...ij", gw, u))
    r = g - np.einsum("...ij,nj->...ni", R, u)
    return R, np.sqrt(np.einsum("...ni,...ni->...", r, r) / len(u))


def pyramid(image_vectors, ground, initial_distances: Optional[np.ndarray] = None,
            tol: float = 1e-6, max_iter: int = 50) -> PyramidResult:
    """The whole pyramid method for n ≥ 3 points.

    ``image_vectors`` (n, 3): (x − x0, y − y0, −f), distortion already corrected.
    ``ground`` (n, 3): control coordinates in a Cartesian frame (best centred near the origin).
    ``initial_distances``: starting S_i; default the paper's S_i0 = m·|Sa| (eq. 5).

    The centre is iterated from the paper's start (mean X, mean Y, mean Z + m·f) and, in
    parallel, from the closed-form trilateration candidates; the one whose rays align best
    with a proper rotation (every point in front of the camera) is kept.
    """
    v = np.asarray(image_vectors, dtype=float)
    P = np.asarray(ground, dtype=float)
    n = len(P)
    if n < 3:
        raise ResectError(N_("control points: {n} usable points, the pyramid method needs at least 3").format(
                              n=n))
    f = float(-v[0, 2])
    m = mean_scale(v, P)
    if initial_distances is None:
        S0 = m * np.linalg.norm(v, axis=-1)
    else:
        S0 = np.asarray(initial_distances, dtype=float)
    S, dS_hist, cos_rms, cos_ok = cosine_law_distances(v, P, S0, tol=tol, max_iter=max_iter)
    if not np.all(np.isfinite(S)):
        raise ResectError(N_("pyramid: the cosine-law iteration diverged"), code="no_solution")

    # the paper's start (eq. 5) and the trilateration candidates, iterated side by side
    paper = P.sum(axis=0) / n  # the mean
    paper[2] += m * f
    candidates = trilaterate(P, S)
    names = ["paper"] + ["trilateration"] * len(candidates)
    limit = tol * 1e-2 * max(1.0, float(np.max(S)))
    rows, done, Cs = _centre_iterations(P, S, np.vstack([paper] + candidates), limit, max_iter)
    finite = np.all(np.isfinite(Cs), axis=1)
    if not finite.any():
        raise ResectError(N_("pyramid: no centre satisfies the distance equations"), code="no_solution")
    Rs, misalign = attitude_from_rays(v, P, np.where(finite[:, None], Cs, 0.0))
    depth = np.einsum("kni,ki->kn", P[None] - Cs[:, None], Rs[:, :, 2])  # q_z of every point
    behind = ~np.all(depth < 0, axis=1) | ~finite
    score = np.where(finite, misalign, np.inf)
    best = int(np.lexsort((score, behind))[0])
    # the paper's own start wins when it reaches the same centre: its history is the paper's Table 3
    if best and finite[0] and behind[0] == behind[best] and \
            float(np.linalg.norm(Cs[0] - Cs[best])) <= 1e-6 * float(np.max(S)):
        best = 0
    std, s0 = centre_precision(P, S, Cs[best])
    ok = bool(done[best] and finite[best] and cos_ok)
    return PyramidResult(position=Cs[best], position_std=std, sigma0=s0, rotation=Rs[best],
                         distances=S, distance_history=dS_hist, centre_history=tuple(np.array(rows[best])),
                         cosine_rms=cos_rms, start=names[best], converged=ok)
