"""The collinearity adjustment: least squares on the collinearity equations.

With camera coordinates q = Rᵀ(P − C) of a ground point P, the collinearity equations are
x − x0 = −f·q_x/q_z,  y − y0 = −f·q_y/q_z  (the camera looks along −z: q_z < 0 in front).

The unknowns are the centre C and a small rotation θ applied on the ground side,
R ← exp([θ]×)·R, so the attitude has no singularity (angles are derived afterwards).
Gauss–Newton, damped (step halving) when a step does not lower the weighted residuals.
All functions take a leading batch axis where noted, so the batch path can reuse them.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .priors import Prior
from .rotation import _small_rotation3, small_rotation


@dataclass(frozen=True)
class Adjustment:
    """Result of :func:`adjust`."""

    position: np.ndarray  # (3,)
    rotation: np.ndarray  # (3, 3)
    residuals: np.ndarray  # (n, 2) observed − computed, photo mm
    sigma0: float  # sqrt(vᵀPv / r); mm when unweighted; NaN for r = 0
    redundancy: int  # r = 2n − 6 (+ constraints)
    normal: np.ndarray  # (6, 6) N = JᵀPJ at the solution, parameters [C, θ]
    cofactor: np.ndarray  # (6, 6) Q = N⁻¹
    covariance: np.ndarray  # (6, 6) σ0²·Q (NaN when r = 0)
    jacobian: np.ndarray  # (2n, 6) at the solution, rows x1, y1, x2, y2, …
    weights: np.ndarray  # (n, 2, 2) weight matrix per point
    iterations: int
    converged: bool
    cost: float  # vᵀPv


def camera_coordinates(R, C, ground):
    """q = Rᵀ(P − C), batched: R (..., 3, 3), C (..., 3), ground (..., n, 3) -> (..., n, 3)."""
    return np.einsum("...ji,...nj->...ni", R, ground - C[..., None, :])


def project(R, C, ground, f):
    """Photo coordinates relative to the principal point (…, n, 2) and the depths q_z."""
    q = camera_coordinates(R, C, ground)
    fz = -np.asarray(f)[..., None] / q[..., 2]
    return q[..., :2] * fz[..., None], q[..., 2]


def jacobian(R, C, ground, f):
    """∂(x, y)/∂(C, θ) for every point, batched -> (..., n, 2, 6).

    dq/dC = −Rᵀ and dq/dθ = Rᵀ·[P − C]× = [q]×·Rᵀ (from R' = exp([θ]×)R); dx/dq = −f/q_z·(1, 0, −q_x/q_z).
    With u = q_x/q_z, w = q_y/q_z the camera-side rows are ∂x/∂(q, ω) = (−f/q_z)(1, 0, −u),
    −f(u w, −1 − u², w) and ∂y/∂(q, ω) = (−f/q_z)(0, 1, −w), −f(1 + w², −u w, −u); both halves are
    then turned to the ground side by one product with Rᵀ (few, fat numpy calls).
    """
    d = ground - C[..., None, :]
    q = np.einsum("...ji,...nj->...ni", R, d)
    f = np.asarray(f, dtype=float)[..., None]
    iz = 1.0 / q[..., 2]
    u, w = q[..., 0] * iz, q[..., 1] * iz
    a = -f * iz
    fu, fw = f * u, f * w
    Jc = np.zeros(q.shape[:-1] + (2, 2, 3))  # (..., n, x|y, q|ω, 3) camera-side
    Jc[..., 0, 0, 0], Jc[..., 0, 0, 2] = a, -a * u
    Jc[..., 1, 0, 1], Jc[..., 1, 0, 2] = a, -a * w
    Jc[..., 0, 1, 0], Jc[..., 0, 1, 1], Jc[..., 0, 1, 2] = -fu * w, f + fu * u, -fw
    Jc[..., 1, 1, 0], Jc[..., 1, 1, 1], Jc[..., 1, 1, 2] = -f - fw * w, fu * w, fu
    Jg = Jc @ np.swapaxes(R, -1, -2)[..., None, None, :, :]  # row vectors times Rᵀ
    Jg[..., 0, :] *= -1.0  # dq/dC = −Rᵀ
    return Jg.reshape(q.shape[:-1] + (2, 6))


def ground_jacobian(R, C, ground, f):
    """∂(x, y)/∂P for every point -> (..., n, 2, 3): propagates ground σ into the weights."""
    return -jacobian(R, C, ground, f)[..., :3]


def _camera_side(q, f):
    """The rows of :func:`jacobian` before the turn to the ground side, from camera coordinates q
    (..., n, 3): (..., 4n, 3) with rows x∂C, x∂θ, y∂C, y∂θ per point (dq/dC = −Rᵀ folded in).
    Written column by column into one array (cheaper than stacking twelve temporaries)."""
    iz = 1.0 / q[..., 2]
    u, w = q[..., 0] * iz, q[..., 1] * iz
    fiz = f * iz  # −dx/dq_x: the C rows carry dq/dC = −Rᵀ's sign
    fu, fw = f * u, f * w
    M = np.zeros(q.shape[:-1] + (12,))
    M[..., 0] = fiz
    M[..., 2] = -fiz * u
    M[..., 3] = -fu * w
    M[..., 4] = f + fu * u
    M[..., 5] = -fw
    M[..., 7] = fiz
    M[..., 8] = -fiz * w
    M[..., 9] = -f - fw * w
    M[..., 10] = fu * w
    M[..., 11] = fu
    return M.reshape(q.shape[:-2] + (4 * q.shape[-2], 3))


def _jacobian_q(q, R, f):
    """:func:`jacobian` from camera coordinates: one product with Rᵀ → (..., 2n, 6)."""
    J = _camera_side(q, f) @ np.swapaxes(R, -1, -2)
    return J.reshape(q.shape[:-2] + (2 * q.shape[-2], 6))


def _residuals_q(R, C, P, obs, f):
    """v = observed − projected and the camera coordinates q = (P − C)·R, batched (fat calls)."""
    q = (P - C[..., None, :]) @ R
    return obs - q[..., :2] * (-f / q[..., 2:3]), q


def _adjust_unit(obs, P, f, R, C, max_iter, tol):
    """:func:`adjust` with unit weights and no prior: the same Gauss–Newton steps, step halving
    and tests, in as few numpy calls as possible (the per-call overhead dominates at small n)."""
    n = len(P)
    v, q = _residuals_q(R, C, P, obs, f)
    vr = v.reshape(-1)
    cost = float(vr @ vr)
    d = P - C
    scale = max(float(np.sqrt(np.max(np.einsum("ni,ni->n", d, d)))), 1e-12)
    lim_c = tol * scale
    converged = False
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is reported
        J = _jacobian_q(q, R, f)
        N = J.T @ J
        step = solve_normal(N, J.T @ vr)
        st = step.tolist()
        small = max(abs(st[3]), abs(st[4]), abs(st[5])) < tol and max(
            abs(st[0]), abs(st[1]), abs(st[2])) < lim_c
        t, accepted = 1.0, False
        for _ in range(40):
            R_new = _small_rotation3(t * st[3], t * st[4], t * st[5]) @ R
            C_new = C + t * step[:3]
            v_new, q_new = _residuals_q(R_new, C_new, P, obs, f)
            vr_new = v_new.reshape(-1)
            cost_new = float(vr_new @ vr_new)
            if math.isfinite(cost_new) and cost_new <= cost * (1 + 1e-10):
                accepted = True
                break
            t *= 0.5
        if not accepted:
            converged = small
            break
        R, C, cost, v, vr, q = R_new, C_new, cost_new, v_new, vr_new, q_new
        if t != 1.0:  # the damped step decides
            ts = [t * x for x in st]
            small = max(abs(ts[3]), abs(ts[4]), abs(ts[5])) < tol and max(
                abs(ts[0]), abs(ts[1]), abs(ts[2])) < lim_c
        if small:
            converged = True
            break
    R = _reorthonormalise(R)
    J = _jacobian_q((P - C) @ R, R, f)
    N = J.T @ J
    r = 2 * n - 6
    try:  # solve, not inv: far cheaper for a 6×6 matrix (LAPACK's inverse is slow on tiny ones)
        Q = np.linalg.solve(N, _EYE6)
    except np.linalg.LinAlgError:
        Q = np.full((6, 6), np.nan)
    sigma0 = math.sqrt(cost / r) if r > 0 else float("nan")
    cov = sigma0**2 * Q if r > 0 else np.full((6, 6), np.nan)
    return Adjustment(position=C, rotation=R, residuals=v, sigma0=sigma0, redundancy=r, normal=N,
                      cofactor=Q, covariance=cov, jacobian=J,
                      weights=unit_weights(n),
                      iterations=it, converged=converged, cost=cost)


def adjust(observed, ground, f, R0, C0, weights: Optional[np.ndarray] = None,
           max_iter: int = 50, tol: float = 1e-11, *, ground_cov: Optional[np.ndarray] = None,
           prior: Optional[Prior] = None) -> Adjustment:
    """Gauss–Newton on the collinearity equations from (R0, C0).

    ``observed`` (n, 2): corrected photo coordinates relative to the principal point, mm.
    ``ground`` (n, 3): Cartesian control, best centred near the origin for conditioning.
    ``weights`` (n, 2, 2): weight matrices (inverse observation covariances), default identity.
    ``ground_cov`` (n, 3, 3), optional: covariances of the ground coordinates on the scale of
    ``weights``' inverse; they are propagated into the observation weights through the ground
    Jacobian, W = (W_img⁻¹ + J_P·Σ_P·J_Pᵀ)⁻¹, at the current pose of every iteration.
    ``prior``, optional: elements fixed or observed a priori (:class:`~.priors.Prior`, its σ on
    the scale of the weights); the redundancy counts its pseudo-observations.
    Converges when a step falls below ``tol`` (rotation in radians; centre relative to the
    largest camera-to-point distance).  Without the two optional arguments the computation is
    exactly the unconstrained, fixed-weight one.
    """
    obs = np.asarray(observed, dtype=float)
    P = np.asarray(ground, dtype=float)
    if weights is None and ground_cov is None and prior is None:
        return _adjust_unit(obs, P, float(f), np.array(R0, dtype=float), np.array(C0, dtype=float),
                            max_iter, tol)
    n = len(P)
    W_img = unit_weights(n) if weights is None else np.asarray(weights, dtype=float)
    W = W_img
    # unit weights (the common case): vᵀPv and JᵀPJ are plain dot products of the stacked rows
    unit = weights is None and ground_cov is None
    R = np.array(R0, dtype=float)
    C = np.array(C0, dtype=float)
    if prior is not None:
        R, C = prior.impose(R, C)

    def weights_at(R_, C_):
        if ground_cov is None:
            return W_img
        Jg = ground_jacobian(R_, C_, P, f)
        return np.linalg.inv(np.linalg.inv(W_img) + Jg @ ground_cov @ np.swapaxes(Jg, -1, -2))

    def cost_of(R_, C_):
        xy, _ = project(R_, C_, P, f)
        v = obs - xy
        if unit:
            vr = v.reshape(-1)
            total = float(vr @ vr)
        else:
            total = float(np.einsum("ni,nij,nj->", v, W, v))
        if prior is not None and prior.n_soft:
            _, d, w = prior.pseudo(R_, C_)
            total += float(np.sum(w * d * d))
        return total, v

    def normal_equations(R_, C_, v_):
        J_ = jacobian(R_, C_, P, f)  # (n, 2, 6)
        if unit:
            J2 = J_.reshape(2 * n, 6)
            N_ = J2.T @ J2
            g_ = J2.T @ v_.reshape(-1)
        else:
            JW = np.einsum("nki,nkl->nil", J_, W)  # Jᵀ·W per point, (n, 6, 2)
            N_ = np.einsum("nil,nlj->ij", JW, J_)
            g_ = np.einsum("nil,nl->i", JW, v_)
        if prior is not None and prior.n_soft:
            A, d, w = prior.pseudo(R_, C_)
            N_ = N_ + A.T @ (w[:, None] * A)
            g_ = g_ + A.T @ (w * d)
        return J_, N_, g_

    W = weights_at(R, C)
    cost, v = cost_of(R, C)
    scale = max(float(np.max(np.linalg.norm(P - C, axis=1))), 1e-12)

    def is_small(step):
        return np.max(np.abs(step[3:])) < tol and np.max(np.abs(step[:3])) < tol * scale

    converged = False
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is reported
        if ground_cov is not None:  # the propagated weights follow the pose
            W = weights_at(R, C)
            cost, v = cost_of(R, C)
        J, N, g = normal_equations(R, C, v)
        T = None if prior is None else prior.basis(R)
        if T is None:
            step = solve_normal(N, g)
        else:  # only the directions the fixed elements leave free
            step = T @ np.linalg.lstsq(T.T @ N @ T, T.T @ g, rcond=None)[0]
        # damping: halve the step until the cost does not rise (rounding allowed for)
        t, accepted = 1.0, False
        for _ in range(40):
            R_new, C_new = small_rotation(t * step[3:]) @ R, C + t * step[:3]
            if prior is not None:
                R_new, C_new = prior.impose(R_new, C_new)
            cost_new, v_new = cost_of(R_new, C_new)
            if np.isfinite(cost_new) and cost_new <= cost * (1 + 1e-10):
                accepted = True
                break
            t *= 0.5
        if not accepted:
            # no step lowers the cost: at the minimum when the full step was already negligible
            converged = bool(is_small(step))
            break
        R, C, cost, v = R_new, C_new, cost_new, v_new
        if is_small(t * step):
            converged = True
            break
    R = _reorthonormalise(R)
    if prior is None and ground_cov is None:
        J = jacobian(R, C, P, f)
        J2 = J.reshape(2 * n, 6)
        N = J2.T @ J2 if unit else np.einsum("nki,nkl,nlj->ij", J, W, J)
        r = 2 * n - 6
        try:  # solve, not inv: far cheaper for a 6×6 matrix (LAPACK's inverse is slow on tiny ones)
            Q = np.linalg.solve(N, _EYE6)
        except np.linalg.LinAlgError:
            Q = np.full((6, 6), np.nan)
    else:
        W = weights_at(R, C)
        cost, v = cost_of(R, C)
        J, N, _ = normal_equations(R, C, v)
        T = None if prior is None else prior.basis(R)
        T = np.eye(6) if T is None else T
        r = 2 * n - T.shape[1] + (0 if prior is None else prior.n_soft)
        try:  # zero variance along the fixed elements
            Q = T @ np.linalg.inv(T.T @ N @ T) @ T.T
        except np.linalg.LinAlgError:
            Q = np.full((6, 6), np.nan)
    sigma0 = float(np.sqrt(cost / r)) if r > 0 else float("nan")
    cov = sigma0**2 * Q if r > 0 else np.full((6, 6), np.nan)
    return Adjustment(position=C, rotation=R, residuals=v, sigma0=sigma0, redundancy=r, normal=N,
                      cofactor=Q, covariance=cov, jacobian=J.reshape(2 * n, 6), weights=np.array(W),
                      iterations=it, converged=converged, cost=cost)


def adjust_many(observed, ground, f, R0, C0, weights: Optional[np.ndarray] = None,
                max_iter: int = 50, tol: float = 1e-11, *, first_step: Optional[np.ndarray] = None):
    """:func:`adjust` (fixed weights, no prior) of B independent problems at once.

    ``observed`` (B, n, 2), ``ground`` (B, n, 3), ``R0`` (B, 3, 3), ``C0`` (B, 3), ``weights``
    (B, n, 2, 2) or None.  Every problem takes exactly :func:`adjust`'s steps — the same
    Gauss–Newton step, step halving and convergence tests, each with its own masks — so each
    lands on the same minimum with the same flags; the leave-one-out re-adjustments run this way
    as one batched iteration instead of n separate ones.
    Returns R (B, 3, 3) re-orthonormalised, C (B, 3), the costs vᵀPv (B,), converged (B,) and
    the iteration counts (B,).
    ``first_step`` (B, 6), optional: the first Gauss–Newton step when the caller has it already
    (leave-one-out: the full solution's normal equations minus one point's share).
    """
    obs = np.asarray(observed, dtype=float)
    P = np.asarray(ground, dtype=float)
    R = np.array(R0, dtype=float)
    C = np.array(C0, dtype=float)
    B, n = P.shape[:2]
    W = None if weights is None else np.asarray(weights, dtype=float)

    def cost_of(R_, C_, rows):
        v_, q_ = _residuals_q(R_, C_, P[rows], obs[rows], f)
        if W is None:
            return np.einsum("bni,bni->b", v_, v_), q_
        return np.einsum("bni,bnij,bnj->b", v_, W[rows], v_), q_

    cost, q = cost_of(R, C, slice(None))
    d = P - C[:, None]
    scale = np.maximum(np.sqrt(np.max(np.einsum("bni,bni->bn", d, d), axis=1)), 1e-12)
    limits = np.empty((B, 6))  # the convergence limits of the step: centre tol × scale, rotation tol
    limits[:, :3] = (tol * scale)[:, None]
    limits[:, 3:] = tol
    converged = np.zeros(B, dtype=bool)
    iterations = np.zeros(B, dtype=np.int64)
    active = np.arange(B)
    for it in range(1, max_iter + 1):
        if active.size == 0:
            break
        a = active
        full = a.size == B  # every problem still iterating: views, not gathered copies
        Ra, Ca, qa = (R, C, q) if full else (R[a], C[a], q[a])
        if it == 1 and first_step is not None:
            step = np.asarray(first_step, dtype=float)
        else:
            v = ((obs if full else obs[a]) - qa[..., :2] * (-f / qa[..., 2:3])).reshape(a.size, 2 * n, 1)
            J = _jacobian_q(qa, Ra, f)
            JW = J if W is None else np.einsum("bnki,bnkl->bnli", J.reshape(a.size, n, 2, 6),
                                               W[a]).reshape(a.size, 2 * n, 6)
            JWt = np.swapaxes(JW, 1, 2)
            N = JWt @ J
            g = (JWt @ v)[..., 0]
            step = _solve_normal_many(N, g)
        iterations[a] = it
        # a step is small when every rotation component is below tol and every centre component
        # below tol × the problem's scale: one comparison against these limits
        lim = limits if full else limits[a]

        def small(st, _lim=lim):
            return np.all(np.abs(st) < _lim, axis=1)

        # damping: halve each problem's step until its cost does not rise; the full steps first
        rows = slice(None) if full else a
        Rt = small_rotation(step[:, 3:]) @ Ra
        Ct = Ca + step[:, :3]
        ct, qt = cost_of(Rt, Ct, rows)
        c0 = cost[rows]
        accepted = np.isfinite(ct) & (ct <= c0 * (1 + 1e-10))
        if accepted.all():  # the common case: no gathering, no halving
            newR, newC, kept, newq = Rt, Ct, ct, qt
            done = small(step)
        else:
            t = np.ones(a.size)
            good = accepted
            accepted = good.copy()
            newR, newC, newcost, newq = Ra.copy(), Ca.copy(), c0.copy(), qa.copy()
            newR[good], newC[good], newcost[good], newq[good] = Rt[good], Ct[good], ct[good], qt[good]
            trying = np.flatnonzero(~good)
            t[trying] = 0.5
            for _ in range(39):
                if trying.size == 0:
                    break
                ts = t[trying, None] * step[trying]
                Rt = small_rotation(ts[:, 3:]) @ Ra[trying]
                Ct = Ca[trying] + ts[:, :3]
                ct, qt = cost_of(Rt, Ct, a[trying])
                good = np.isfinite(ct) & (ct <= cost[a[trying]] * (1 + 1e-10))
                k = trying[good]
                newR[k], newC[k], newcost[k], newq[k] = Rt[good], Ct[good], ct[good], qt[good]
                accepted[k] = True
                trying = trying[~good]
                t[trying] *= 0.5
            # no step lowers the cost: at the minimum when the full step was already negligible
            rej = ~accepted
            converged[a[rej]] = small(step)[rej]
            kept = np.where(accepted, newcost, c0)
            done = rej | (accepted & small(t[:, None] * step))
        if full:
            R, C, cost, q = newR, newC, kept, newq
        else:
            R[a], C[a], cost[a], q[a] = newR, newC, kept, newq
        converged[a[accepted & done]] = True
        active = a[~done]
    return _reorthonormalise(R), C, cost, converged, iterations


def _solve_normal_many(N, g):
    """:func:`solve_normal` for (B, 6, 6) systems: one batched solve when every N is safely
    positive definite, else system by system."""
    try:
        d = np.diagonal(np.linalg.cholesky(N), axis1=1, axis2=2)
        if np.all(d.min(1) ** 2 > _PIVOT_RATIO * d.max(1) ** 2):
            return np.linalg.solve(N, g[..., None])[..., 0]
    except np.linalg.LinAlgError:
        pass
    return np.stack([solve_normal(Nk, gk) for Nk, gk in zip(N, g)])


_EYE6 = np.eye(6)
_EYE3 = np.eye(3)
# a Cholesky pivot² below this fraction of the largest leaves the system to least squares
_PIVOT_RATIO = 1e-12


def solve_normal(N, g):
    """The Gauss–Newton step N⁻¹g: Cholesky-checked ``solve`` for a well-conditioned N, least
    squares (the minimum-norm step, small singular values cut) when N is (nearly) singular."""
    try:
        d = np.linalg.cholesky(N).diagonal().tolist()
        if min(d) ** 2 > _PIVOT_RATIO * max(d) ** 2:
            return np.linalg.solve(N, g)
    except np.linalg.LinAlgError:
        pass
    return np.linalg.lstsq(N, g, rcond=None)[0]


def _reorthonormalise(R):
    """The rotation nearest to R, which Gauss–Newton's products of Rodrigues matrices keep
    orthonormal to rounding: one Newton step of the polar decomposition, R(3 − RᵀR)/2, is then
    exact to rounding (its error is quadratic in RᵀR − I); the SVD when R has drifted further."""
    E = np.swapaxes(R, -1, -2) @ R  # batched over leading axes
    if float(np.abs(E - _EYE3).max()) < 1e-8:
        return R @ (1.5 * _EYE3 - 0.5 * E)
    U, _, Vt = np.linalg.svd(R)
    return U @ Vt


@functools.lru_cache(maxsize=32)
def unit_weights(n: int) -> np.ndarray:
    """Identity weight matrices (n, 2, 2), read-only and shared (the unit-weight adjustments')."""
    W = np.zeros((n, 2, 2))
    W[:, 0, 0] = W[:, 1, 1] = 1.0
    W.flags.writeable = False
    return W
