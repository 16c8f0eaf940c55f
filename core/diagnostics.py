"""Diagnostics of a solved resection that become report warnings.

* :func:`residual_pattern` — are the image residuals random, or do they follow the pattern an
  interior-orientation error leaves (radial or decentering distortion)?  The residuals are
  regressed on the distortion terms of Brown's model (README, section Conventions), each term first made
  orthogonal to the six pose columns of the Jacobian (what the pose can absorb it already
  has), and the extra fit is tested with an F test against the residuals' own scatter.
* :func:`high_correlations` — pairs of elements correlated above 95 % (DBAT's threshold):
  the control cannot separate them, e.g. the along-Y position and ω of a narrow-angle
  vertical photograph.
* :func:`notes` — both, as :class:`~.results.Note` s, for ``solve`` to add to its warnings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .i18n import N_
from .results import Note
from .rotation import angle_names, elements_covariance

CORRELATION_THRESHOLD = 0.95  # DBAT's "Correlations over 95%"
PATTERN_ALPHA = 1e-3  # significance level of the F test
PATTERN_SHARE = 0.5  # …and the share of the residual sum of squares a pattern must explain
MIN_REDUNDANCY = 6  # fewer degrees of freedom left after the fit: no verdict
POSITION = ("Xs", "Ys", "Zs")


@dataclass(frozen=True)
class PatternTest:
    """The F test of one residual model (``radial``: k1 r², k2 r⁴; ``decentering``: p1, p2)."""

    model: str
    share: float  # fraction of the residual sum of squares the model explains
    F: float
    p_value: float
    dof: Tuple[int, int]  # (model terms, degrees of freedom left)
    coefficients: np.ndarray

    @property
    def systematic(self) -> bool:
        return self.p_value < PATTERN_ALPHA and self.share >= PATTERN_SHARE


def _design(xy: np.ndarray, model: str) -> np.ndarray:
    """Columns of the residual model at xy (relative to the principal point), rows x1, y1, x2, …"""
    x, y = xy[:, 0], xy[:, 1]
    r2 = x * x + y * y
    A = np.empty((len(xy), 2, 2))  # (point, x|y row, term)
    if model == "radial":  # x̄(k1 r² + k2 r⁴), ȳ(k1 r² + k2 r⁴)
        A[:, :, 0] = xy * r2[:, None]
        A[:, :, 1] = A[:, :, 0] * r2[:, None]
    elif model == "decentering":  # p1(r² + 2x̄², 2x̄ȳ), p2(2x̄ȳ, r² + 2ȳ²)
        xy2 = 2 * x * y
        A[:, 0, 0] = r2 + 2 * x * x
        A[:, 1, 0] = A[:, 0, 1] = xy2
        A[:, 1, 1] = r2 + 2 * y * y
    else:
        raise ValueError(model)
    return A.reshape(-1, 2)


def residual_pattern(xy, residuals, jacobian: Optional[np.ndarray] = None,
                     model: str = "radial") -> Optional[PatternTest]:
    """F test of a distortion-shaped pattern in the residuals of the used points.

    ``xy`` (n, 2) corrected photo coordinates relative to the principal point, ``residuals``
    (n, 2) observed − computed (same unit), ``jacobian`` (2n, 6) of the adjustment (rows
    x1, y1, x2, …); without it the model columns are not orthogonalised.  None when too few
    points leave no verdict.
    """
    return _residual_pattern(xy, residuals, None if jacobian is None else _pose_basis(jacobian), model)


def _pose_basis(jacobian):
    """Orthonormal basis of the pose columns of the Jacobian (shared by both residual models)."""
    return np.linalg.qr(np.asarray(jacobian, dtype=float))[0]


def _residual_pattern(xy, residuals, Q, model):
    xy = np.asarray(xy, dtype=float)
    v = np.asarray(residuals, dtype=float).reshape(-1)
    q = 2  # both models have two terms
    r = v.size - 6 - q
    if r < MIN_REDUNDANCY:
        return None
    A = _design(xy, model)
    # scale the columns: r⁴ in mm⁴ against r² would make the least squares ill-conditioned
    A = A / np.maximum(np.linalg.norm(A, axis=0), 1e-300)
    if Q is not None:
        A = A - Q @ (Q.T @ A)  # what the pose cannot absorb
    coef = _two_column_lstsq(A, v)
    rss0 = float(v @ v)
    e = v - A @ coef
    rss1 = float(e @ e)
    if rss0 <= 0.0:
        return PatternTest(model, 0.0, 0.0, 1.0, (q, r), coef)
    share = 1.0 - rss1 / rss0
    F = ((rss0 - rss1) / q) / (rss1 / r) if rss1 > 0 else math.inf
    return PatternTest(model, share, F, f_survival(F, q, r), (q, r), coef)


def _two_column_lstsq(A, v):
    """min |A c − v| for the two model columns (scaled to unit norm, then the pose's part taken
    out): the 2 × 2 normal equations in closed form; the SVD's least squares when the columns
    are (nearly) parallel or vanish, where the normal equations would lose the fit."""
    (a00, a01), (_, a11) = (A.T @ A).tolist()
    b0, b1 = (A.T @ v).tolist()
    det = a00 * a11 - a01 * a01
    if det > 1e-12 * max(a00 * a11, 1e-300):
        return np.array([(a11 * b0 - a01 * b1) / det, (a00 * b1 - a01 * b0) / det])
    return np.linalg.lstsq(A, v, rcond=None)[0]


def f_survival(F: float, d1: int, d2: int) -> float:
    """P(F(d1, d2) > F) = I_{d2/(d2 + d1 F)}(d2/2, d1/2)."""
    if not math.isfinite(F):
        return 0.0
    if F <= 0:
        return 1.0
    return _betainc(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * F))


def _betainc(a: float, b: float, x: float) -> float:
    """Regularised incomplete beta I_x(a, b) by Lentz's continued fraction (Numerical Recipes)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    ln_front = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    if x > (a + 1.0) / (a + b + 2.0):  # the fraction converges fast only on this side
        return 1.0 - _betainc(b, a, 1.0 - x)
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 500):
        m2 = 2 * m
        for num in (m * (b - m) * x / ((a + m2 - 1) * (a + m2)),
                    -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1))):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + num / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-15:
            break
    return math.exp(ln_front) * h / a


def high_correlations(covariance, rotation, threshold: float = CORRELATION_THRESHOLD):
    """Pairs of elements with |ρ| > threshold: [(name_i, name_j, {convention: ρ})].

    The elements are Xs, Ys, Zs and the angles of each convention (pok and opk); a pair is
    listed once with its ρ in every convention where it passes the threshold.
    """
    cov = np.asarray(covariance, dtype=float)
    if not np.all(np.isfinite(cov)):
        return []
    found = {}
    for conv in ("pok", "opk"):
        c = elements_covariance(cov, rotation, conv)
        s = np.sqrt(np.abs(np.diag(c)))
        if np.any(s == 0):
            continue
        rho = (c / np.outer(s, s)).tolist()
        names = POSITION + angle_names(conv)
        for i in range(6):
            for j in range(i + 1, 6):
                if abs(rho[i][j]) > threshold:
                    found.setdefault((names[i], names[j]), {})[conv] = rho[i][j]
    return [(a, b, r) for (a, b), r in found.items()]


_WHY = {
    frozenset(("Xs", "phi")): N_("a shift of the centre along X and a tilt φ move the image alike"),
    frozenset(("Ys", "omega")): N_("a shift of the centre along Y and a tilt ω move the image alike"),
}
# the sentences stay English here (the report JSON); .i18n.translate_message translates them
_CORRELATED = N_("{a} and {b} are highly correlated (ρ = {values}): {why}, so the control fixes only their "
                 "combination (a narrow angle of view or flat control)")
_UNCERTAIN = N_("{a} and {b} are highly correlated (ρ = {values}): {why}, so the control fixes only their "
                "combination (a narrow angle of view or flat control); {a} is uncertain by σ = {sigma} m")
_UNCERTAIN_SMALL = N_("{a} and {b} are highly correlated (ρ = {values}): {why}, so the control fixes only "
                      "their combination (a narrow angle of view or flat control); {a} is uncertain by "
                      "σ = {sigma} m although the image residuals are small")


def correlation_notes(covariance, rotation, threshold: float = CORRELATION_THRESHOLD,
                      residuals_small: bool = True):
    """One ``high_correlation`` note per pair of strongly correlated elements; ``residuals_small``
    False (a poor fit) leaves out the remark that the image residuals are small."""
    out = []
    sigma = np.sqrt(np.abs(np.diag(np.asarray(covariance, dtype=float))))
    for a, b, rho in high_correlations(covariance, rotation, threshold):
        values = ", ".join(f"{v:+.3f} ({conv})" for conv, v in rho.items())
        why = _WHY.get(frozenset((a, b)), N_("the control cannot separate the two elements"))
        template = (_CORRELATED if a not in POSITION else _UNCERTAIN_SMALL if residuals_small else _UNCERTAIN)
        sig = f"{sigma[POSITION.index(a)]:.3g}" if a in POSITION else ""
        out.append(Note("high_correlation", template.format(a=a, b=b, values=values, why=why, sigma=sig)))
    return out


def pattern_notes(xy, residuals, jacobian=None):
    """A ``systematic_residuals`` note when the residuals follow a distortion pattern."""
    v = np.asarray(residuals, dtype=float)
    if v.size - 6 - 2 < MIN_REDUNDANCY:  # too few points for a verdict: no QR at all
        return []
    Q = None if jacobian is None else _pose_basis(jacobian)
    tests = [t for t in (_residual_pattern(xy, v, Q, m) for m in ("radial", "decentering"))
             if t is not None and t.systematic]
    if not tests:
        return []
    best = max(tests, key=lambda t: t.share)
    kind = {"radial": N_("a radial pattern (k1 r², k2 r⁴)"),
            "decentering": N_("a decentering pattern (p1, p2)")}
    return [Note("systematic_residuals",
                 N_("the residuals are systematic, not random: {kind} explains {share} % of their sum of "
                    "squares (F = {F}, p {p}); check the interior orientation (lens distortion, principal "
                    "point, focal length) before trusting the pose").format(
                     kind=kind[best.model], share=f"{100 * best.share:.0f}", F=f"{best.F:.1f}",
                     p=_p(best.p_value)))]


def _p(p: float) -> str:
    return "< 1e-12" if p < 1e-12 else f"= {p:.1g}"


def notes(xy, residuals, covariance, rotation, jacobian=None, residuals_small: bool = True) -> list:
    """All diagnostics as notes (``xy``/``residuals`` of the used points, photo mm);
    ``residuals_small``: False beside a poor fit (see :func:`correlation_notes`)."""
    return (correlation_notes(covariance, rotation, residuals_small=residuals_small)
            + pattern_notes(xy, residuals, jacobian))
