"""Closed-form starts: the minimal three-point solver (P3P) and the DLT.

Conventions (README, section Conventions): an image vector is v = (x − x0, y − y0, −f); R maps
image vectors to ground directions and a ground point is P = C + λ·R·v with λ > 0 (in front of
the camera).

P3P follows Lambda Twist (Persson & Nordberg, "Lambda Twist: An Accurate Fast Robust
Perspective Three Point (P3P) Solver", ECCV 2018): the three cosine-law equations
λi² + λj² − 2 cij λi λj = aij are combined into two homogeneous conics, a degenerate member of
their pencil is split into two planes through the origin (line pair), and each plane meets a
conic in at most two rays — up to four poses, every real one kept.  The roots are polished by
Gauss–Newton on the three cosine-law equations.  Everything is vectorised over a batch of
triples (RANSAC draws thousands); the cubic is solved through companion-matrix eigenvalues.

The DLT is the 11-parameter projective camera, solved linearly (Hartley-normalised) and split
by an RQ decomposition into f, the principal point, R and C.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

from .errors import ResectError
from .i18n import N_
from .rotation import nearest_rotation

# a triple whose ground points span less than this (|d12 × d13| / (|d12| |d13|)) is collinear
COLLINEAR_SINE = 1e-9
# a P3P root is kept when the cosine-law equations hold to this, relative to the distances²
P3P_RESIDUAL_TOL = 1e-6


# ----------------------------------------------------------------------------------- P3P
def p3p(image_vectors, ground) -> List[Tuple[np.ndarray, np.ndarray]]:
    """Every real pose (R, C) that sees the three ground points along the three image vectors.

    Lambda Twist (Persson & Nordberg 2018), every real root kept and polished.

    Parameters
    ----------
    image_vectors : array_like, shape (3, 3)
        One row (x − x0, y − y0, −f) per point, any positive scale.
    ground : array_like, shape (3, 3)
        The three ground points, one per row.

    Returns
    -------
    list of (numpy.ndarray, numpy.ndarray)
        0 to 4 distinct solutions, each R (3, 3) (image vectors → ground directions) and the
        centre C (3,), ordered as found, every point in front of the camera.

    Raises
    ------
    ResectError
        The three ground points are collinear (no pose is determined).

    Examples
    --------
    A nadir camera 1000 m above three points on the ground, f = 100 mm:

    >>> import numpy as np
    >>> vectors = np.array([[10.0, 0.0, -100.0], [0.0, 10.0, -100.0], [-10.0, -10.0, -100.0]])
    >>> ground = np.array([[100.0, 0.0, 0.0], [0.0, 100.0, 0.0], [-100.0, -100.0, 0.0]])
    >>> poses = p3p(vectors, ground)
    >>> len(poses)
    4
    >>> R, C = min(poses, key=lambda pose: np.abs(pose[1] - [0.0, 0.0, 1000.0]).max())
    >>> np.allclose(R, np.eye(3)), np.allclose(C, [0.0, 0.0, 1000.0])
    (True, True)
    """
    v = np.asarray(image_vectors, dtype=float).reshape(3, 3)
    X = np.asarray(ground, dtype=float).reshape(3, 3)
    if _collinear(X[None])[0]:
        raise ResectError(N_("P3P: the three ground points are collinear; they do not fix a pose"),
                          code="collinear_control")
    R, C, ok = p3p_batch(v[None], X[None])
    out: List[Tuple[np.ndarray, np.ndarray]] = []
    scale = max(1.0, float(np.max(np.abs(X - X.mean(0)))))
    for k in np.flatnonzero(ok[0]):
        Rk, Ck = R[0, k], C[0, k]
        # a double root is found twice (both rays of a tangent plane): keep it once
        if any(np.abs(Rk - Ro).max() < 1e-9 and np.abs(Ck - Co).max() < 1e-9 * scale for Ro, Co in out):
            continue
        out.append((Rk, Ck))
    return out


def p3p_batch(image_vectors, ground):
    """Vectorised P3P over B triples (:func:`p3p` without the checks and the de-duplication).

    Parameters
    ----------
    image_vectors : array_like, shape (B, 3, 3)
        Rows (x − x0, y − y0, −f) per triple, any positive scale.
    ground : array_like, shape (B, 3, 3)
        The ground triples; collinear ones give no valid candidate.

    Returns
    -------
    R : numpy.ndarray, shape (B, 4, 3, 3)
        Up to four candidate rotations per triple.
    C : numpy.ndarray, shape (B, 4, 3)
        Their centres.
    valid : numpy.ndarray of bool, shape (B, 4)
        True where a candidate is a real solution with all three points in front.  Duplicates
        (double roots) are not removed.

    Examples
    --------
    >>> import numpy as np
    >>> vectors = np.array([[10.0, 0.0, -100.0], [0.0, 10.0, -100.0], [-10.0, -10.0, -100.0]])
    >>> ground = np.array([[100.0, 0.0, 0.0], [0.0, 100.0, 0.0], [-100.0, -100.0, 0.0]])
    >>> R, C, valid = p3p_batch(vectors[None], ground[None])
    >>> R.shape, C.shape, int(valid.sum())
    ((1, 4, 3, 3), (1, 4, 3), 4)
    """
    v = np.asarray(image_vectors, dtype=float)
    G = np.asarray(ground, dtype=float)
    B = v.shape[0]
    y = v / np.linalg.norm(v, axis=-1, keepdims=True)  # unit bearings, camera frame
    # normalise the ground triple: origin at point 1, rms side length 1 (conditioning)
    origin = G[:, 0]
    d12, d13, d23 = G[:, 0] - G[:, 1], G[:, 0] - G[:, 2], G[:, 1] - G[:, 2]
    a12, a13, a23 = (np.einsum("bi,bi->b", d, d) for d in (d12, d13, d23))
    scale = np.sqrt((a12 + a13 + a23) / 3.0)
    scale = np.where(scale > 0, scale, 1.0)
    a12, a13, a23 = a12 / scale**2, a13 / scale**2, a23 / scale**2
    c12 = np.einsum("bi,bi->b", y[:, 0], y[:, 1])
    c13 = np.einsum("bi,bi->b", y[:, 0], y[:, 2])
    c23 = np.einsum("bi,bi->b", y[:, 1], y[:, 2])

    # Λᵀ M_ij Λ = a_ij, the cosine law for the pair (i, j)
    z, o = np.zeros(B), np.ones(B)
    M12 = _sym(o, o, z, -c12, z, z)
    M13 = _sym(o, z, o, z, -c13, z)
    M23 = _sym(z, o, o, z, z, -c23)
    # two homogeneous conics through the solutions (right-hand sides eliminated)
    D1 = a23[:, None, None] * M12 - a12[:, None, None] * M23
    D2 = a23[:, None, None] * M13 - a13[:, None, None] * M23

    D0 = _degenerate_member(D1, D2)
    planes = _line_pair(D0)  # (B, 2, 3) normals of the two planes (e1 ∓ s e2)·Λ = 0
    lam = _plane_conic_rays(planes, D1, D2)  # (B, 4, 3) ray directions
    # the forms are homogeneous: take the ray pointing to positive depths, then fix the scale by
    # the sum of the three cosine-law equations (M12 + M13 + M23 is positive definite)
    lam = lam * np.where(lam.sum(-1, keepdims=True) < 0, -1.0, 1.0)
    Msum = M12 + M13 + M23
    q = np.einsum("bki,bij,bkj->bk", lam, Msum, lam)
    k = np.sqrt((a12 + a13 + a23)[:, None] / np.where(q > 0, q, np.inf))
    lam = lam * k[..., None]
    lam, res = _refine_lambdas(lam, a12, a13, a23, c12, c13, c23)
    amax = np.maximum(np.maximum(a12, a13), a23)[:, None]
    valid = (res <= P3P_RESIDUAL_TOL * amax) & np.all(lam > 0, axis=-1) & np.all(np.isfinite(lam), -1)
    valid &= ~_collinear(G)[:, None]

    # pose from the three camera-frame points Yi = λi yi: ground differences = R · camera differences
    Y = lam[..., :, None] * y[:, None]  # (B, 4, 3 points, 3)
    Yd1, Yd2 = Y[:, :, 0] - Y[:, :, 1], Y[:, :, 0] - Y[:, :, 2]
    Ymat = np.stack([Yd1, Yd2, _cross(Yd1, Yd2)], -1)
    Gd1, Gd2 = d12 / scale[:, None], d13 / scale[:, None]
    Gmat = np.stack([Gd1, Gd2, _cross(Gd1, Gd2)], -1)[:, None]
    detY = np.linalg.det(Ymat)
    valid &= np.abs(detY) > 1e-12
    Ymat = np.where(valid[..., None, None], Ymat, np.eye(3))
    R = nearest_rotation(Gmat @ np.linalg.inv(Ymat))
    C = origin[:, None] + scale[:, None, None] * (-np.einsum("bkij,bkj->bki", R, Y[:, :, 0]))
    return R, C, valid


def _cross(a, b):
    """a × b over the last axis: np.cross's own products and differences, without its axis
    bookkeeping (which costs more than the arithmetic on these small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], -1)


def _sym(m00, m11, m22, m01, m02, m12):
    return np.stack([np.stack([m00, m01, m02], -1), np.stack([m01, m11, m12], -1),
                     np.stack([m02, m12, m22], -1)], -2)


def _adj(A):
    """Adjugate of 3×3 matrices: its rows are cross products of A's columns."""
    a0, a1, a2 = A[..., :, 0], A[..., :, 1], A[..., :, 2]
    return np.stack([_cross(a1, a2), _cross(a2, a0), _cross(a0, a1)], -2)


def _collinear(G):
    d12, d13 = G[:, 0] - G[:, 1], G[:, 0] - G[:, 2]
    n = np.linalg.norm(_cross(d12, d13), axis=-1)
    return n <= COLLINEAR_SINE * np.linalg.norm(d12, axis=-1) * np.linalg.norm(d13, axis=-1)


def _degenerate_member(D1, D2):
    """A real D0 = D1 + γ·D2 with det D0 = 0 (a line pair through all the conics' solutions).

    det(A + γB) = det A + γ tr(adj(A) B) + γ² tr(adj(B) A) + γ³ det B.  The pencil is taken from the
    end with the larger determinant so the cubic's leading coefficient is never the small one;
    among its real roots the best-conditioned (largest slope on the unit circle) is used.
    """
    det1, det2 = np.linalg.det(D1), np.linalg.det(D2)
    swap = np.abs(det1) > np.abs(det2)
    A = np.where(swap[:, None, None], D2, D1)
    Bm = np.where(swap[:, None, None], D1, D2)
    k0, k3 = np.linalg.det(A), np.linalg.det(Bm)
    k1 = np.einsum("bij,bji->b", _adj(A), Bm)
    k2 = np.einsum("bij,bji->b", _adj(Bm), A)
    size = np.abs(np.stack([k0, k1, k2, k3], -1)).max(-1)
    flat = np.abs(k3) <= 1e-14 * np.where(size > 0, size, 1.0)  # both ends singular: γ = 0 works
    k3s = np.where(flat, 1.0, k3)
    p2, p1, p0 = k2 / k3s, k1 / k3s, k0 / k3s
    B = A.shape[0]
    comp = np.zeros((B, 3, 3))
    comp[:, 0] = -np.stack([p2, p1, p0], -1)
    comp[:, 1, 0] = comp[:, 2, 1] = 1.0
    comp[flat] = 0.0
    roots = np.linalg.eigvals(comp)
    re, im = roots.real, np.abs(roots.imag)
    slope = np.abs(3 * re**2 + 2 * p2[:, None] * re + p1[:, None]) / np.sqrt(1 + re**2)
    real = im <= 1e-7 * (1 + np.abs(re))
    # a cubic always has a real root; if rounding made all three look complex take the least complex
    score = np.where(real, slope, -im)
    score = np.where(real.any(-1, keepdims=True), score, -im)
    g = re[np.arange(B), np.argmax(score, -1)]
    for _ in range(3):  # Newton polish, kept only where it improves
        f = ((g + p2) * g + p1) * g + p0
        df = (3 * g + 2 * p2) * g + p1
        step = np.where(np.abs(df) > 0, f / np.where(df == 0, 1.0, df), 0.0)
        gn = g - step
        fn = ((gn + p2) * gn + p1) * gn + p0
        g = np.where(np.abs(fn) < np.abs(f), gn, g)
    g = np.where(flat, 0.0, g)
    return A + g[:, None, None] * Bm


def _line_pair(D0):
    """Split the rank-2 conic D0 = σ1 e1e1ᵀ + σ2 e2e2ᵀ (σ1σ2 < 0) into planes (e1 ∓ s e2)·Λ = 0."""
    w, V = np.linalg.eigh(D0)
    order = np.argsort(-np.abs(w), axis=-1)
    w = np.take_along_axis(w, order, -1)
    V = np.take_along_axis(V, order[:, None, :], -1)
    s = np.sqrt(np.maximum(0.0, -w[:, 1] / np.where(w[:, 0] == 0, 1.0, w[:, 0])))[:, None]
    e1, e2 = V[:, :, 0], V[:, :, 1]
    return np.stack([e1 - s * e2, e1 + s * e2], 1)


def _plane_conic_rays(normals, D1, D2):
    """The (up to) two rays where each plane n·Λ = 0 meets the solution cone (B, 2, 3) → (B, 4, 3).

    On such a plane D1 and D2 are proportional (D0 vanishes there), so the better-scaled of the
    two is used; its 2×2 restriction is split like the line pair.
    """
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    axis = np.eye(3)[np.argmin(np.abs(n), axis=-1)]
    p = _cross(n, axis)
    p /= np.linalg.norm(p, axis=-1, keepdims=True)
    q = _cross(n, p)
    P = np.stack([p, q], -1)  # (B, 2, 3, 2) in-plane basis

    def restrict(D):
        Dn = D / np.linalg.norm(D, axis=(-2, -1), keepdims=True)
        return np.einsum("bkia,bij,bkjc->bkac", P, Dn, P)

    S1, S2 = restrict(D1), restrict(D2)
    use1 = np.linalg.norm(S1, axis=(-2, -1)) >= np.linalg.norm(S2, axis=(-2, -1))
    S = np.where(use1[..., None, None], S1, S2)
    mu, F = np.linalg.eigh(S)
    big = np.argmax(np.abs(mu), axis=-1)
    muL = np.take_along_axis(mu, big[..., None], -1)[..., 0]
    muS = np.take_along_axis(mu, 1 - big[..., None], -1)[..., 0]
    fL = np.take_along_axis(F, big[..., None, None], -1)[..., 0]
    fS = np.take_along_axis(F, 1 - big[..., None, None], -1)[..., 0]
    r = np.sqrt(np.maximum(0.0, -muS / np.where(muL == 0, 1.0, muL)))[..., None]
    # μL a² + μS b² = 0 in the eigenbasis: a = ±r·b
    ab = np.stack([r * fL + fS, r * fL - fS], 2)  # (B, 2 planes, 2 rays, 2)
    rays = np.einsum("bkia,bkra->bkri", P, ab)
    return rays.reshape(rays.shape[0], 4, 3)


def _refine_lambdas(lam, a12, a13, a23, c12, c13, c23, iterations=5):
    """Gauss–Newton on the three cosine-law equations; a step is kept only where it helps."""
    a = np.stack([a12, a13, a23], -1)[:, None]
    c = np.stack([c12, c13, c23], -1)[:, None]

    def residual(L):
        l1, l2, l3 = L[..., 0], L[..., 1], L[..., 2]
        return np.stack([l1 * l1 + l2 * l2 - 2 * c[..., 0] * l1 * l2,
                         l1 * l1 + l3 * l3 - 2 * c[..., 1] * l1 * l3,
                         l2 * l2 + l3 * l3 - 2 * c[..., 2] * l2 * l3], -1) - a

    lam = np.where(np.isfinite(lam), lam, 0.0)
    F = residual(lam)
    for _ in range(iterations):
        l1, l2, l3 = lam[..., 0], lam[..., 1], lam[..., 2]
        zero = np.zeros_like(l1)
        J = np.stack([
            np.stack([2 * (l1 - c[..., 0] * l2), 2 * (l2 - c[..., 0] * l1), zero], -1),
            np.stack([2 * (l1 - c[..., 1] * l3), zero, 2 * (l3 - c[..., 1] * l1)], -1),
            np.stack([zero, 2 * (l2 - c[..., 2] * l3), 2 * (l3 - c[..., 2] * l2)], -1)], -2)
        ok = np.abs(np.linalg.det(J)) > 1e-14
        J = np.where(ok[..., None, None], J, np.eye(3))
        step = np.linalg.solve(J, F[..., None])[..., 0]
        new = lam - np.where(ok[..., None], step, 0.0)
        Fn = residual(new)
        better = np.abs(Fn).max(-1) < np.abs(F).max(-1)
        lam = np.where(better[..., None], new, lam)
        F = np.where(better[..., None], Fn, F)
    return lam, np.abs(F).max(-1)


# ----------------------------------------------------------------------------------- DLT
@dataclass(frozen=True)
class DLTResult:
    """The DLT camera split into interior and exterior orientation.

    ``focal_length`` is the mean of the two axis scales; ``aspect`` (fy/fx) and ``skew`` (mm)
    are what the projective model found beyond a frame camera's f and principal point — far from
    1 and 0 they say the data, not the camera, is doubtful.  ``rms`` is the reprojection rms (mm).
    """

    focal_length: float
    principal_point: Tuple[float, float]
    rotation: np.ndarray
    position: np.ndarray
    aspect: float
    skew: float
    rms: float
    matrix: np.ndarray  # the 3×4 projective camera, photo mm, with [xw, yw, w] = P·[X, Y, Z, 1]


# DLT refuses ground points whose thinnest extent is below this fraction of the largest
DLT_PLANAR_RATIO = 1e-6


def dlt(photo_xy, ground, ids=None) -> DLTResult:
    """The 11-parameter direct linear transformation from n ≥ 6 non-coplanar points.

    P = K·D·Rᵀ·[I | −C] with K = [[fx, s, x0], [0, fy, y0], [0, 0, 1]] and D = diag(1, 1, −1)
    (the camera looks along −z), solved linearly on Hartley-normalised coordinates and split by
    RQ.  An estimate of f and the principal point for users whose interior orientation is doubtful.

    Parameters
    ----------
    photo_xy : array_like, shape (n, 2)
        Distortion-corrected photo coordinates (mm).
    ground : array_like, shape (n, 3)
        The ground points, not all in one plane.
    ids : sequence of str, optional
        The point ids; not used by the computation.

    Returns
    -------
    DLTResult
        f, the principal point, R, C, the aspect and skew the projective model found, the
        reprojection rms (mm) and the 3×4 matrix.

    Raises
    ------
    ResectError
        Fewer than 6 points, coplanar or otherwise degenerate control, or a mirror-image
        solution (``code`` says which).

    Examples
    --------
    Seven points seen exactly by a nadir camera (f = 100 mm) at (50, 20, 1000):

    >>> import numpy as np
    >>> ground = np.array([[0, 0, 0], [300, 0, 50], [0, 300, 20], [300, 300, 80],
    ...                    [150, -200, 10], [-250, 100, 120], [-100, -300, 60]], dtype=float)
    >>> centre = np.array([50.0, 20.0, 1000.0])
    >>> photo = 100.0 * (ground[:, :2] - centre[:2]) / (centre[2] - ground[:, 2:])
    >>> camera = dlt(photo, ground)
    >>> round(camera.focal_length, 6), np.allclose(camera.position, centre)
    (100.0, True)
    """
    xy = np.asarray(photo_xy, dtype=float).reshape(-1, 2)
    X = np.asarray(ground, dtype=float).reshape(-1, 3)
    n = xy.shape[0]
    if n < 6:
        raise ResectError(N_("DLT: needs at least 6 control points, got {n}").format(n=n),
                          code="too_few_points")
    centred = X - X.mean(0)
    sv = np.linalg.svd(centred, compute_uv=False)
    if sv[2] <= DLT_PLANAR_RATIO * sv[0]:
        raise ResectError(N_("DLT: the control points are coplanar (or collinear); the 11-parameter camera "
                             "is not determined — use the pyramid/collinearity solution"),
                          code="coplanar_control")
    Tx, xn = _normalise(xy)
    TX, Xn = _normalise(X)
    A = np.zeros((2 * n, 12))
    Xh = np.hstack([Xn, np.ones((n, 1))])
    A[0::2, 0:4] = Xh
    A[0::2, 8:12] = -xn[:, :1] * Xh
    A[1::2, 4:8] = Xh
    A[1::2, 8:12] = -xn[:, 1:] * Xh
    _, s, Vt = np.linalg.svd(A, full_matrices=False)  # Vt is 12 × 12 (2n ≥ 12); U is not needed
    if s[-2] <= 1e-10 * s[0]:
        raise ResectError(N_("DLT: the control points do not determine the 11 parameters (degenerate "
                             "configuration)"), code="degenerate_control")
    P = np.linalg.solve(Tx, Vt[-1].reshape(3, 4) @ TX)
    Xh = np.hstack([X, np.ones((n, 1))])
    if np.sum(Xh @ P[2]) < 0:  # overall sign: w = −z_camera > 0 for points in front
        P = -P
    H = P[:, :3]
    U, T = _rq(H)
    U = U / U[2, 2]
    R = T.T @ np.diag([1.0, 1.0, -1.0])
    if np.linalg.det(R) < 0:
        raise ResectError(N_("DLT: the projective solution is not a camera (mirror image); check the sign "
                             "of the image coordinates"), code="degenerate_control")
    C = -np.linalg.solve(H, P[:, 3])
    proj = Xh @ P.T
    rms = float(np.sqrt(np.mean(np.sum((proj[:, :2] / proj[:, 2:] - xy) ** 2, -1))))
    fx, fy = float(U[0, 0]), float(U[1, 1])
    return DLTResult(focal_length=0.5 * (fx + fy), principal_point=(float(U[0, 2]), float(U[1, 2])),
                     rotation=R, position=C, aspect=fy / fx, skew=float(U[0, 1]), rms=rms,
                     matrix=P / np.linalg.norm(P))


def _normalise(pts):
    """Hartley: centroid to the origin, mean distance √d; returns T (d+1 square) and the points."""
    d = pts.shape[1]
    mean = pts.sum(0) / len(pts)  # the mean (fewer calls)
    dist = np.linalg.norm(pts - mean, axis=1).sum() / len(pts)
    k = np.sqrt(d) / dist if dist > 0 else 1.0
    T = np.eye(d + 1)
    T[:d, :d] *= k
    T[:d, d] = -k * mean
    return T, (pts - mean) * k


def _rq(H):
    """H = U·T, U upper triangular with a positive diagonal, T orthogonal."""
    flip = np.flipud(np.eye(3))
    Q, Rr = np.linalg.qr((flip @ H).T)
    U = flip @ Rr.T @ flip
    T = flip @ Q.T
    S = np.diag(np.sign(np.diag(U)))
    return U @ S, S @ T
