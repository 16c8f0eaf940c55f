"""Geometry diagnostics: does the control determine the pose, and how well?

Each check returns report notes (``code``, message, point):

* ``ill_conditioned`` — the condition number of the normal matrix, scaled to unit diagonal so
  that it does not depend on units (metres against radians), is above
  :data:`CONDITION_LIMIT`; the weakest combination of elements is named.
* ``near_collinear`` — the ground (or image) points spread in one direction only: the rotation
  about that line is poorly fixed.  (Exactly collinear control is refused by ``solve``.)
* ``danger_cylinder`` — the points and the centre lie close to one circular cylinder.  For three
  points it is the critical surface of resection (the axis normal to their plane, Grunert's and
  Thompson's case): the P3P solutions merge and the pose is undetermined to first order.  With
  four or more points only a curve on such a cylinder (the twisted cubic through the centre) is
  critical; there the note is given when the normal matrix confirms the weakness, and the
  cylinder's axis is taken from the normal matrix's weakest direction (the rotation axis of the
  motion the rays do not see).
* ``imprecise`` — a σ of the elements above :data:`PRECISION_LIMIT` of the flying height (the
  mean distance from the centre to the control), or an angle σ above the same value in radians
  (the same displacement on the ground).
"""

from __future__ import annotations

from typing import List

import numpy as np

from .i18n import N_
from .results import Note
from .rotation import angle_names, elements_covariance

CONDITION_LIMIT = 1e7  # scaled condition number; random 4-point scenes stay below ~3e5
NEAR_COLLINEAR_RATIO = 0.05  # second singular value of the centred points over the first
CYLINDER_TOLERANCE = 0.02  # rms distance to the fitted cylinder over its radius
CYLINDER_MAX_RADIUS = 3.0  # radius over the extent of the points: larger is a plane, not a cylinder
CYLINDER_CONDITION = 1e6  # n ≥ 4: the cylinder note also needs this (random 4-point sets: < 3e5)
PRECISION_LIMIT = 0.01  # σ / flying height, and σ of the angles in radians
PARAMETERS = ("Xs", "Ys", "Zs", "θx", "θy", "θz")


def _note(code, message, point=None):
    return Note(code, message, point)


def scaled_condition(normal, basis=None):
    """(condition number, weakest unit direction over [C, θ]) of N scaled to unit diagonal.

    ``basis`` (6, k): the free directions when elements are fixed (N is then reduced to them).
    """
    N = np.asarray(normal, dtype=float)
    T = np.eye(6) if basis is None else np.asarray(basis, dtype=float)
    Nr = T.T @ N @ T
    d = np.sqrt(np.abs(np.diag(Nr)))
    if not np.all(np.isfinite(Nr)) or np.any(d == 0):
        return np.inf, None
    Ns = Nr / np.outer(d, d)
    w, V = np.linalg.eigh(Ns)
    cond = np.inf if w[0] <= 0 else float(w[-1] / w[0])
    weakest = T @ (V[:, 0] / d)  # back to [C, θ] units
    return cond, weakest / np.linalg.norm(weakest)


def spread_ratio(points) -> float:
    """Second over first singular value of the centred points (0: on a line)."""
    X = np.asarray(points, dtype=float)
    s = np.linalg.svd(X - X.mean(0), compute_uv=False)
    return float(s[1] / s[0]) if s[0] > 0 else 0.0


def _circle_fit(xy):
    """Least-squares circle (Kåsa): centre (2,), radius, rms radial misfit."""
    A = np.c_[2 * xy, np.ones(len(xy))]
    b = np.sum(xy * xy, 1)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    c = sol[:2]
    rho = float(np.sqrt(max(sol[2] + c @ c, 0.0)))
    misfit = np.linalg.norm(xy - c, axis=1) - rho
    return c, rho, float(np.sqrt(np.mean(misfit**2)))


def cylinder_distance(ground, centre, axis) -> float:
    """rms distance of the points and the centre from the best circular cylinder with ``axis``,
    over its radius (0: all on one cylinder)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    pts = np.vstack([np.asarray(ground, dtype=float), np.asarray(centre, dtype=float)[None]])
    pts = pts - pts.mean(0)
    u = np.cross(a, np.eye(3)[np.argmin(np.abs(a))])
    u /= np.linalg.norm(u)
    w = np.cross(a, u)
    xy = np.c_[pts @ u, pts @ w]
    _, rho, rms = _circle_fit(xy)
    extent = float(np.max(np.linalg.norm(xy - xy.mean(0), axis=1)))
    # a near-straight set fits a huge circle closely: that is a plane, not a cylinder
    if not 0 < rho <= CYLINDER_MAX_RADIUS * extent:
        return np.inf
    return rms / rho


def notes(adjustment, ground, observed, ids, covariance=None) -> List:
    """Geometry notes for an adjustment over the used points (``ground`` in its solving frame)."""
    a = adjustment
    G = np.asarray(ground, dtype=float)
    n = len(G)
    out = []
    cond, weakest = scaled_condition(a.normal, getattr(a, "basis", None))
    if cond > CONDITION_LIMIT:
        # English sentences (the report JSON); .i18n.translate_message translates them for people
        out.append(_note("ill_conditioned", N_("the normal matrix is nearly singular (scaled condition "
                                               "number {cond} > {limit}): the control hardly determines "
                                               "{what}; the pose may be far off although the residuals are "
                                               "small — add control spread in all directions and in "
                                               "depth").format(
            cond=f"{cond:.2g}", limit=f"{CONDITION_LIMIT:.0g}", what=_combination(weakest))))
    Gc = G - G.mean(0)
    _, sv, Vt = np.linalg.svd(Gc, full_matrices=False)  # spread and mean plane of the control
    for name, pts in (("ground", G), ("image", observed)):
        ratio = (float(sv[1] / sv[0]) if sv[0] > 0 else 0.0) if name == "ground" else spread_ratio(pts)
        if ratio < NEAR_COLLINEAR_RATIO:
            out.append(_note("near_collinear", _COLLINEAR[name].format(ratio=f"{100 * ratio:.1f}")))
            break
    # with n ≥ 4 the cylinder note also needs a weak normal matrix: fit the cylinders only then
    if n == 3 or cond > CYLINDER_CONDITION:
        axes = [Vt[2]]  # normal to the control's mean plane
        # n = 3: the danger cylinder is the one through the points normal to their plane (the
        # weakest direction is then often a degenerate pair, its axis an accident of rounding)
        if weakest is not None and n > 3:
            axes.append(weakest[3:] if np.linalg.norm(weakest[3:]) > 1e-12 else axes[0])
        dist = min(cylinder_distance(G, a.position, ax) for ax in axes)
    else:
        dist = np.inf
    if dist < CYLINDER_TOLERANCE and (n == 3 or cond > CYLINDER_CONDITION):
        out.append(_note("danger_cylinder", N_("the control points and the projection centre lie on one "
                                               "circular cylinder (rms off it {rms} % of its radius): the "
                                               "critical configuration of space resection, where the pose "
                                               "is not determined (P3P solutions merge); move or add "
                                               "control points off that cylinder").format(
            rms=f"{100 * dist:.2g}")))
    cov = a.covariance if covariance is None else covariance
    out += precision_notes(cov, a.rotation, G, a.position)
    return out


_COLLINEAR = {
    "ground": N_("the ground points lie nearly on one line (spread across it {ratio} % of the spread along "
                 "it): the rotation about that line is poorly determined; add control away from the line"),
    "image": N_("the image points lie nearly on one line (spread across it {ratio} % of the spread along "
                "it): the rotation about that line is poorly determined; add control away from the line"),
}


def _combination(direction) -> str:
    if direction is None:
        return N_("the elements")
    k = np.argsort(-np.abs(direction))[:2]
    return N_("the combination of {first} and {second}").format(first=PARAMETERS[k[0]],
                                                                 second=PARAMETERS[k[1]])


def precision_notes(covariance, rotation, ground, position, convention: str = "pok") -> List:
    """``imprecise`` when a σ exceeds :data:`PRECISION_LIMIT` of the flying height (or in rad)."""
    cov = np.asarray(covariance, dtype=float)
    if not np.all(np.isfinite(cov)):
        return []
    height = float(np.mean(np.linalg.norm(np.asarray(ground) - position, axis=1)))
    s = np.sqrt(np.abs(np.diag(elements_covariance(cov, rotation, convention))))
    rel = np.r_[s[:3] / height, s[3:]]
    bad = np.flatnonzero(rel > PRECISION_LIMIT)
    if not bad.size:
        return []
    names = ("Xs", "Ys", "Zs") + angle_names(convention)
    parts = [f"σ{names[k]} = {s[k]:.3g} m" if k < 3 else f"σ{names[k]} = {np.degrees(s[k]):.3g}°"
             for k in bad]
    return [_note("imprecise", f"the elements are poorly determined: {', '.join(parts)} (limit "
                  f"{100 * PRECISION_LIMIT:g} % of the flying height {height:.4g} m, or "
                  f"{PRECISION_LIMIT:g} rad); the control's geometry is weak for this image")]
