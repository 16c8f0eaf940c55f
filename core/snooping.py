"""Gross-error detection after an adjustment: data snooping, the global test, leave-one-out.

With the design (Jacobian) A, the weight matrix P of the image observations and the cofactor
matrix Q_xx = (AᵀPA)⁻¹ of the adjustment, the residuals' cofactors are Q_vv = P⁻¹ − A·Q_xx·Aᵀ
and the redundancy numbers r_i = (Q_vv·P)_ii (their sum is the redundancy r; an observation with
r_i near 0 is not controlled by the others: a blunder in it hardly shows in its residual).

Two tests for a gross error, chosen by what is known of the image σ:

* **Baarda's w-test** of every image coordinate when the image σ is given (σ0 a priori, the σ
  of unit weight): w_i = (P·v)_i / (σ0·√(P·Q_vv·P)_ii), standard normal without a blunder
  (correlated observations allowed).  The critical value for α0 = 0.1 % (two-sided) is 3.29;
  the minimal detectable bias ∇_i = δ0·σ0/√(P·Q_vv·P)_ii with δ0 = 4.13 (α0 = 0.1 %, power
  80 %).
* **The τ-test** (Pope's, with the a-posteriori σ̂0 = √(vᵀPv/r) in place of σ0) when it is not,
  made per point: T_i = (P·v)_iᵀ·(P·Q_vv·P)_ii⁻¹·(P·v)_i over the point's two coordinates is the
  drop of vᵀPv when the point is left free, σ0²·χ²(2) without a blunder, and the rest of vᵀPv
  is σ0²·χ²(r − 2), independent of it; so τ_i = √(r·T_i/vᵀPv) (0 ≤ τ_i ≤ √r) has
  τ_i²/r ~ Beta(1, (r − 2)/2), P(τ_i > c) = (1 − c²/r)^((r − 2)/2), and the critical value is
  c = √(r·(1 − α0^(2/(r − 2)))) (3.72 = √χ²(2; 99.9 %) as r → ∞; no test for r < 3).  Why per
  point: Pope's τ of one coordinate is at most √(r·share of vᵀPv in that coordinate), so at small
  r an error split over x and y stays below its critical value however large it is (8 points,
  r = 10: at most √5 = 2.24 at 45°, against 2.68); one mis-click or a wrong ground coordinate
  moves both.  The per-coordinate τ_x, τ_y = w·σ0/σ̂0 are reported beside it (which coordinate
  carries the error).  Under a bias ∇ in one coordinate, T_i/σ² is non-central χ²(2) with
  λ = ∇²·(PQ_vvP)_ii; δ0 = √λ0 for the power 80 % (a Poisson mixture of beta tails) gives the
  MDB δ0·σ̂0/√(P·Q_vv·P)_ii, which grows as r falls.

One test at a time: the largest statistic above the critical value is the suspect (the other
points above it are "affected": one blunder spreads over the residuals); removing it and
re-adjusting ("iterate") is the classic data-snooping loop.

The global test compares the variance factor vᵀPv/σ0² with χ²(r); it needs a given σ0.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .collinearity import _solve_normal_many, adjust, adjust_many, project
from .i18n import N_, _, pad, translate_message

SNOOP_MODES = ("flag", "iterate", "off")
ALPHA0 = 0.001  # significance of one w-test (two-sided) or one point's τ-test (Baarda's B-method value)
POWER = 0.80  # power of the test behind the minimal detectable bias
GLOBAL_ALPHA = 0.05  # two-sided significance of the χ² test of the variance factor
# fewer than this many used points after a removal: the loop stops (3 points leave no check)
MIN_POINTS_AFTER_REMOVAL = 4
# below this redundancy number an observation is uncontrolled: no test
MIN_REDUNDANCY_NUMBER = 1e-6
# the τ-test's δ0 beyond this is reported as infinite (such an error is not localisable)
MAX_NONCENTRALITY = 100.0
TESTS = {"w": "Baarda w-test", "tau": "tau-test per point"}
SYMBOL = {"w": "w", "tau": "τ"}


# ------------------------------------------------------------------------ distributions
# the quantiles are found by bisection (hundreds of cdf evaluations); every solve asks for the
# same few (α0, power, and the bounds per redundancy r), so they are cached
@functools.lru_cache(maxsize=256)
def normal_ppf(p: float) -> float:
    """Quantile of the standard normal distribution (bisection on erfc; |error| < 1e-12)."""
    if not 0.0 < p < 1.0:
        raise ValueError(p)
    lo, hi = -40.0, 40.0
    for _iteration in range(200):
        mid = 0.5 * (lo + hi)
        if 0.5 * math.erfc(-mid / math.sqrt(2.0)) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def critical_value(alpha: float = ALPHA0) -> float:
    """Two-sided critical value of the w-test: 3.29 for α0 = 0.1 %."""
    return normal_ppf(1.0 - alpha / 2.0)


def noncentrality(alpha: float = ALPHA0, power: float = POWER) -> float:
    """δ0 of the w-test: 4.13 for α0 = 0.1 % and power 80 %."""
    return critical_value(alpha) + normal_ppf(power)


def tau_critical_value(redundancy: int, alpha: float = ALPHA0) -> float:
    """Critical value of the τ-test per point at redundancy r: √(r·(1 − α^(2/(r − 2)))), from
    P(τ > c) = (1 − c²/r)^((r − 2)/2); NaN for r < 3 (no test)."""
    r = int(redundancy)
    if r < 3:
        return float("nan")
    return math.sqrt(r * -math.expm1(2.0 * math.log(alpha) / (r - 2)))


def tau_power(lam: float, redundancy: int, alpha: float = ALPHA0) -> float:
    """P(τ > critical value) for a point whose T/σ² is non-central χ²(2) with parameter λ.

    T/σ² is χ²(2 + 2K) with K ~ Poisson(λ/2), so the power is Σ_K p_K·(1 − I_x(1 + K, m/2)),
    m = r − 2, x = 1 − α^(2/m) (the test's Beta(1 + K, m/2) tail); the incomplete beta of
    integer first argument follows from I_x(1, b) = 1 − (1 − x)^b and the recurrence
    I_x(a + 1, b) = I_x(a, b) − x^a·(1 − x)^b/(a·B(a, b)), all terms at once in logs.
    """
    r = int(redundancy)
    m = r - 2
    b = 0.5 * m
    log_x = math.log(-math.expm1(2.0 * math.log(alpha) / m))
    log_1mx = 2.0 * math.log(alpha) / m
    mu = 0.5 * lam
    kmax = int(mu + 12.0 * math.sqrt(mu) + 40)
    j = np.arange(1, kmax + 1)
    log_t = np.empty(kmax + 1)
    log_t[0] = b * log_1mx
    log_t[1:] = b * log_1mx + np.cumsum(log_x + np.log((j - 1 + b) / j))
    tails = np.cumsum(np.exp(log_t))  # 1 − I_x(1 + K, b), K = 0, 1, …
    if mu == 0.0:
        return float(tails[0])
    log_p = np.empty(kmax + 1)
    log_p[0] = -mu
    log_p[1:] = -mu + np.cumsum(np.log(mu / j))
    return float(np.exp(log_p) @ np.minimum(tails, 1.0))


@functools.lru_cache(maxsize=256)
def tau_noncentrality(redundancy: int, alpha: float = ALPHA0, power: float = POWER) -> float:
    """δ0 = √λ0 of the τ-test per point: the bias of one coordinate, in σ/√(PQ_vvP)_ii, that it
    detects with probability ``power`` (4.43 as r → ∞, 7.33 at r = 10, 56.7 at r = 4); ∞ above
    :data:`MAX_NONCENTRALITY`, NaN for r < 3."""
    r = int(redundancy)
    if r < 3:
        return float("nan")
    hi = MAX_NONCENTRALITY**2
    if tau_power(hi, r, alpha) < power:
        return math.inf
    lo = 0.0
    for _iteration in range(200):
        mid = 0.5 * (lo + hi)
        if tau_power(mid, r, alpha) < power:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-10 * hi:
            break
    return math.sqrt(0.5 * (lo + hi))


def _gammainc_lower(a: float, x: float) -> float:
    """Regularised lower incomplete gamma P(a, x) (series / Lentz continued fraction)."""
    if x <= 0.0:
        return 0.0
    ln_front = a * math.log(x) - x - math.lgamma(a)
    if x < a + 1.0:
        term = total = 1.0 / a
        ap = a
        for _iteration in range(1000):
            ap += 1.0
            term *= x / ap
            total += term
            if abs(term) < abs(total) * 1e-16:
                break
        return min(1.0, total * math.exp(ln_front))
    tiny = 1e-300
    b = x + 1.0 - a
    c, d = 1.0 / tiny, 1.0 / b
    h = d
    for i in range(1, 1000):
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = b + an / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        if abs(d * c - 1.0) < 1e-16:
            break
    return max(0.0, 1.0 - math.exp(ln_front) * h)


def chi2_cdf(x: float, dof: int) -> float:
    return _gammainc_lower(dof / 2.0, x / 2.0)


@functools.lru_cache(maxsize=1024)
def chi2_ppf(p: float, dof: int) -> float:
    """Quantile of χ²(dof) by bisection on the cdf."""
    if not 0.0 < p < 1.0 or dof <= 0:
        raise ValueError((p, dof))
    lo, hi = 0.0, max(10.0, 10.0 * dof)
    while chi2_cdf(hi, dof) < p:
        hi *= 2.0
    for _iteration in range(200):
        mid = 0.5 * (lo + hi)
        if chi2_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# ------------------------------------------------------------------------------ tests
@dataclass(frozen=True)
class GlobalTest:
    """χ² test of the variance factor σ̂0²/σ0² (vᵀPv/σ0² against χ²(r))."""

    variance_factor: float  # σ̂0² / σ0²
    statistic: float  # vᵀPv / σ0²
    redundancy: int
    lower: float  # acceptance interval of the statistic
    upper: float
    alpha: float

    @property
    def passed(self) -> bool:
        return self.lower <= self.statistic <= self.upper

    @property
    def verdict(self) -> str:
        """``passed``, ``high`` (σ̂0 above the a-priori σ0) or ``low`` (below it)."""
        return "passed" if self.passed else ("high" if self.statistic > self.upper else "low")

    def to_dict(self) -> dict:
        return {"variance_factor": self.variance_factor, "sigma_ratio": math.sqrt(self.variance_factor),
                "chi2": self.statistic, "redundancy": self.redundancy, "interval": [self.lower, self.upper],
                "alpha": self.alpha, "passed": self.passed, "verdict": self.verdict}


def global_test(cost: float, redundancy: int, sigma_apriori: float,
                alpha: float = GLOBAL_ALPHA) -> Optional[GlobalTest]:
    """The variance factor and its two-sided χ² test; None without redundancy."""
    if redundancy <= 0 or not math.isfinite(cost):
        return None
    stat = cost / sigma_apriori**2
    return GlobalTest(stat / redundancy, stat, redundancy, chi2_ppf(alpha / 2, redundancy),
                      chi2_ppf(1 - alpha / 2, redundancy), alpha)


@dataclass(frozen=True)
class Snooping:
    """The w-tests (per coordinate) or τ-tests (per point) of the used points' image coordinates
    (arrays (m, 2): x, y per point)."""

    ids: Tuple[str, ...]
    w: np.ndarray  # normalised residuals per coordinate (w, or τ_x, τ_y); NaN where r_i ~ 0
    redundancy: np.ndarray  # r_i = (Q_vv P)_ii
    mdb: np.ndarray  # minimal detectable bias, photo mm
    critical: float
    alpha: float
    sigma: float  # σ the residuals are normalised by, mm: σ0 a priori (w) or σ̂0 (τ)
    test: str = "w"  # "w" (Baarda, σ given) or "tau" (per point, σ̂0)
    dof: int = 0  # the adjustment's redundancy r
    delta0: float = float("nan")  # the test's non-centrality behind the MDB
    point: Optional[np.ndarray] = None  # (m,) τ per point (the τ-test's statistic)

    @property
    def symbol(self) -> str:
        return SYMBOL[self.test]

    @property
    def sigma_apriori(self) -> Optional[float]:
        """σ0 a priori (mm) of the w-test; None for the τ-test, which has none."""
        return self.sigma if self.test == "w" else None

    @property
    def statistic(self) -> np.ndarray:
        """(m,) what is tested per point: the larger |w| of its coordinates, or its τ."""
        if self.point is not None:
            return self.point
        a = np.where(np.isfinite(self.w), np.abs(self.w), -1.0).max(axis=1)
        return np.where(a < 0, np.nan, a)  # NaN: neither coordinate is controlled

    @property
    def largest(self) -> Tuple[Optional[int], Optional[int], float]:
        """(point index, coordinate 0/1, statistic) of the largest test statistic (the larger |w|
        of the coordinates of that point for the τ-test); (None, None, nan) if none testable."""
        stat = self.statistic
        a = np.where(np.isfinite(stat), stat, -1.0)
        if a.size == 0 or a.max() < 0:
            return None, None, float("nan")
        i = int(np.argmax(a))
        wi = np.where(np.isfinite(self.w[i]), np.abs(self.w[i]), -1.0)
        j = int(np.argmax(wi))
        return i, j, float(self.point[i] if self.point is not None else self.w[i, j])

    @property
    def suspect(self) -> Optional[str]:
        """The point with the largest statistic above the critical value, or None."""
        i, _, w = self.largest
        return None if i is None or not abs(w) > self.critical else self.ids[i]

    @property
    def above(self) -> np.ndarray:
        """(m,) bool: the point's statistic exceeds the critical value."""
        with np.errstate(invalid="ignore"):
            return np.nan_to_num(self.statistic, nan=-1.0) > self.critical

    @property
    def flags(self) -> Tuple[Optional[str], ...]:
        """Per point: ``suspect`` (the one flagged), ``affected`` (above the critical value too,
        as the suspect's error spreads over the residuals) or None."""
        suspect = self.suspect
        if suspect is None:
            return (None,) * len(self.ids)
        return tuple("suspect" if pid == suspect else ("affected" if a else None)
                     for pid, a in zip(self.ids, self.above.tolist()))

    @property
    def affected(self) -> Tuple[str, ...]:
        return tuple(pid for pid, f in zip(self.ids, self.flags) if f == "affected")

    @property
    def n_rejected(self) -> int:
        """How many statistics (coordinates for the w-test, points for the τ-test) exceed it."""
        if self.point is not None:
            return int(self.above.sum())
        with np.errstate(invalid="ignore"):
            return int(np.sum(np.abs(np.nan_to_num(self.w)) > self.critical))

    def to_dict(self) -> dict:
        point = [None] * len(self.ids) if self.point is None else self.point.tolist()
        rows = [{"id": pid, "wx": self.w[k, 0], "wy": self.w[k, 1], "tau": point[k],
                 "rx": self.redundancy[k, 0], "ry": self.redundancy[k, 1], "mdb_x": self.mdb[k, 0],
                 "mdb_y": self.mdb[k, 1], "flag": flag}
                for k, (pid, flag) in enumerate(zip(self.ids, self.flags))]
        return {"test": TESTS[self.test], "statistic": self.test,
                "tested": "point" if self.test == "tau" else "coordinate", "alpha": self.alpha,
                "critical_value": self.critical, "redundancy": self.dof, "noncentrality": self.delta0,
                "sigma_mm": self.sigma, "sigma_source": "a priori" if self.test == "w" else "a posteriori",
                "sigma_apriori_mm": self.sigma_apriori, "suspect": self.suspect,
                "affected": list(self.affected), "points": rows}


def _block_diagonal(blocks):
    """(n, 2, 2) per-point blocks → the (2n, 2n) matrix over rows x1, y1, x2, … (no point loop)."""
    n = blocks.shape[0]
    out = np.zeros((2 * n, 2 * n))
    rows = 2 * np.arange(n)
    for c in range(2):
        for d in range(2):
            out[rows + c, rows + d] = blocks[:, c, d]
    return out


def _inv2(M):
    """Inverses of (n, 2, 2) matrices in closed form (LAPACK per tiny matrix costs far more)."""
    a, b, c, d = M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1]
    out = np.empty_like(M)
    det = a * d - b * c
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1] = d / det, -b / det, -c / det, a / det
    return out


def residual_cofactors(jacobian, weights, cofactor):
    """Q_vv = P⁻¹ − A·Q_xx·Aᵀ for the image observations (2n, 2n), rows x1, y1, x2, …"""
    A = np.asarray(jacobian, dtype=float)
    return _block_diagonal(np.linalg.inv(np.asarray(weights, dtype=float))) - A @ cofactor @ A.T


def _point_blocks(jacobian, weights, cofactor):
    """(P·Q_vv·P)_i (n, 2, 2) and the redundancy numbers r_i = diag(Q_vv·P)_i (n, 2).

    P is block-diagonal (2×2 per point), so only the diagonal blocks of Q_vv enter the tests:
    Q_vv,i = P_i⁻¹ − A_i·Q_xx·A_iᵀ — O(n), no 2n × 2n matrix."""
    W = np.asarray(weights, dtype=float)
    n = W.shape[0]
    A = np.asarray(jacobian, dtype=float).reshape(n, 2, 6)
    Qvv = _inv2(W) - np.einsum("nki,ij,nlj->nkl", A, np.asarray(cofactor, dtype=float), A)
    QP = Qvv @ W
    return W @ QP, np.einsum("nkk->nk", QP)


def normalised(jacobian, weights, cofactor, residuals):
    """(P·v, √(P·Q_vv·P)_ii, r_i) of every image coordinate, each (…, n, 2).

    ``residuals`` (…, n, 2) may carry leading batch axes (many residual vectors of one design).
    √(PQ_vvP)_ii is NaN where the observation is uncontrolled (r_i ≈ 0).
    """
    W = np.asarray(weights, dtype=float)
    M, red = _point_blocks(jacobian, W, cofactor)
    PQP = np.einsum("nkk->nk", M)
    Pv = np.einsum("nkl,...nl->...nk", W, np.asarray(residuals, dtype=float))
    ok = (red > MIN_REDUNDANCY_NUMBER) & (PQP > 0)
    return Pv, np.sqrt(np.where(ok, PQP, np.nan)), red


def tau_statistics(jacobian, weights, cofactor, residuals, redundancy, cost=None):
    """The τ-test's statistics for (…, n, 2) residuals → (τ per coordinate (…, n, 2), τ per
    point (…, n)): τ_x = (P·v)_x/(σ̂0·√(P·Q_vv·P)_xx) (Pope's) and τ_i = √(T_i)/σ̂0 with
    T_i = (P·v)_iᵀ·(P·Q_vv·P)_i⁻¹·(P·v)_i, σ̂0 = √(vᵀPv/r); a point with an uncontrolled
    coordinate has no τ (NaN).

    ``cost``: vᵀPv (…) when the adjustment's includes more than the image residuals (a prior's
    pseudo-observations); by default computed from ``residuals``.
    """
    v = np.asarray(residuals, dtype=float)
    W = np.asarray(weights, dtype=float)
    M, red = _point_blocks(jacobian, W, cofactor)
    Pv = np.einsum("nkl,...nl->...nk", W, v)
    if cost is None:
        cost = np.einsum("...nk,...nk->...", v, Pv)
    s0 = np.sqrt(np.asarray(cost, dtype=float) / redundancy)[..., None]
    PQP = np.einsum("nkk->nk", M)
    ok = (red > MIN_REDUNDANCY_NUMBER) & (PQP > 0)
    per_coordinate = Pv / (s0[..., None] * np.sqrt(np.where(ok, PQP, np.nan)))
    T = np.einsum("...nk,nkl,...nl->...n", Pv, _inv2(M), Pv)
    per_point = np.sqrt(np.where(ok.all(axis=1), np.maximum(T, 0.0), np.nan)) / s0
    return per_coordinate, per_point


def w_tests(adjustment, ids: Sequence[str], sigma_apriori: float, alpha: float = ALPHA0,
            power: float = POWER) -> Snooping:
    """Baarda's w-test of every image coordinate of the adjustment's points.

    ``sigma_apriori``: σ0 a priori in mm — the σ of an observation of unit weight (the weights
    of :func:`collinearity.adjust` are scaled so that an image coordinate with σ = σ0 has weight 1).
    """
    a = adjustment
    n = len(ids)
    Pv, denom, red = normalised(a.jacobian, a.weights, a.cofactor, a.residuals)
    w = Pv / (sigma_apriori * denom)
    delta0 = noncentrality(alpha, power)
    mdb = delta0 * sigma_apriori / denom
    return Snooping(tuple(ids), w.reshape(n, 2), red.reshape(n, 2), mdb.reshape(n, 2),
                    critical_value(alpha), alpha, float(sigma_apriori), "w", int(a.redundancy), delta0)


def tau_tests(adjustment, ids: Sequence[str], alpha: float = ALPHA0, power: float = POWER) -> Snooping:
    """The τ-test of every point of the adjustment with the a-posteriori σ̂0 against its own
    critical value for the redundancy r (no test, NaN, for r < 3); per-coordinate τ beside it
    (from r = 2 on, where they still show how the residuals are shared).
    The MDB is δ0(r)·σ̂0/√(P·Q_vv·P)_ii with the τ-test's δ0."""
    a = adjustment
    n = len(ids)
    r = int(a.redundancy)
    _, denom, red = normalised(a.jacobian, a.weights, a.cofactor, a.residuals)
    s0 = float(a.sigma0) if r > 0 else float("nan")
    if r >= 2 and s0 > 0:
        tau, point = tau_statistics(a.jacobian, a.weights, a.cofactor, a.residuals, r, a.cost)
        if r == 2:  # freeing a point absorbs all of vᵀPv: τ = √2 everywhere, no test
            point = np.full(n, np.nan)
    else:  # r < 2: τ is ±1 or undefined
        tau, point = np.full((n, 2), np.nan), np.full(n, np.nan)
    delta0 = tau_noncentrality(r, alpha, power)
    mdb = delta0 * s0 / denom
    return Snooping(tuple(ids), tau.reshape(n, 2), red.reshape(n, 2), mdb.reshape(n, 2),
                    tau_critical_value(r, alpha), alpha, s0, "tau", r, delta0, point.reshape(n))


def _mm(value: float, mm_per_pixel: Optional[float]) -> str:
    if not math.isfinite(value):
        return N_("beyond reach")
    return f"{value:.3g} mm" + (f" ({value / mm_per_pixel:.3g} px)" if mm_per_pixel else "")


# The warning's sentence is one catalogue template per test, whose last field is one of the
# endings below (each a whole template, so that .i18n.translate_message finds its values)
_BLUNDER_TAU = N_(
    "suspected gross error: its normalised residual over both coordinates is τ = {w:.2f}, the larger "
    "on its {axis} coordinate (τ{axis} = {w_axis:.2f}) (the τ-test per point with the a-posteriori "
    "σ̂0 = {sigma:.4g} mm (no image σ given), r = {dof}: critical value {critical:.2f} at α0 = {alpha:g} %; "
    "redundancy number {redundancy:.2f}, minimal detectable error {mdb}); {ending}")
_BLUNDER_W = N_(
    "suspected gross error: the largest normalised residual is |w| = {w:.2f} on its {axis} coordinate "
    "(Baarda's w-test against the a-priori σ0 = {sigma:.4g} mm: critical value {critical:.2f} at "
    "α0 = {alpha:g} %; redundancy number {redundancy:.2f}, minimal detectable error {mdb}); {ending}")
_CHECK = N_("check its id, its image measurement and its ground coordinates")
# [affected is one point?][removable?] with affected points
_ENDINGS_AFFECTED = {
    (True, True): N_("point {points} is above the critical value too, only because one blunder spreads "
                     "over the residuals (not flagged) — re-test after removing this point (--snoop "
                     "iterate); check its id, its image measurement and its ground coordinates"),
    (False, True): N_("points {points} are above the critical value too, only because one blunder spreads "
                      "over the residuals (not flagged) — re-test after removing this point (--snoop "
                      "iterate); check its id, its image measurement and its ground coordinates"),
    (True, False): N_("point {points} is above the critical value too, only because one blunder spreads "
                      "over the residuals (not flagged); without it fewer than {n} points would be left, "
                      "so it is not removed: re-measure it or add points; check its id, its image "
                      "measurement and its ground coordinates"),
    (False, False): N_("points {points} are above the critical value too, only because one blunder "
                       "spreads over the residuals (not flagged); without it fewer than {n} points would "
                       "be left, so it is not removed: re-measure it or add points; check its id, its "
                       "image measurement and its ground coordinates"),
}
_ENDING_KEPT = N_("without it fewer than {n} points would be left, so it is not removed: re-measure it or "
                  "add points; check its id, its image measurement and its ground coordinates")


def blunder_note_text(s: Snooping, removable: bool = True, mm_per_pixel: Optional[float] = None) -> str:
    """The warning's sentence; ``removable``: enough points are left to solve without it;
    ``mm_per_pixel``: the camera's pixel size, to give the errors in pixels beside mm."""
    i, j, w = s.largest
    affected = s.affected
    if affected:
        ending = _ENDINGS_AFFECTED[len(affected) == 1, removable]
    else:
        ending = _CHECK if removable else _ENDING_KEPT
    ending = ending.format(points=", ".join(affected), n=MIN_POINTS_AFTER_REMOVAL)
    return (_BLUNDER_TAU if s.test == "tau" else _BLUNDER_W).format(
        w=w if s.test == "tau" else abs(w), axis="xy"[j], w_axis=s.w[i, j], sigma=s.sigma, dof=s.dof,
        critical=s.critical, alpha=100 * s.alpha, redundancy=s.redundancy[i, j],
        mdb=_mm(s.mdb[i, j], mm_per_pixel), ending=ending)


# ----------------------------------------------------------------------- leave-one-out
@dataclass(frozen=True)
class LeaveOneOut:
    """For each used point: its residual predicted by the pose from all the others (mm)."""

    ids: Tuple[str, ...]
    residuals: np.ndarray  # (m, 2) observed − computed from the other points' solution
    sigma0_without: np.ndarray  # (m,) σ0 of the others' adjustment (NaN when it has no redundancy)
    converged: np.ndarray  # (m,) bool

    def to_dict(self) -> List[dict]:
        return [{"id": pid, "vx": self.residuals[k, 0], "vy": self.residuals[k, 1],
                 "v": float(np.hypot(*self.residuals[k])), "sigma0_without": self.sigma0_without[k],
                 "converged": bool(self.converged[k])} for k, pid in enumerate(self.ids)]


_LOO_KEEP = {}  # m → the (m, m − 1) index rows "every point but k"


def leave_one_out(observed, ground, f, adjustment, ids, weights=None, ground_cov=None,
                  prior=None) -> LeaveOneOut:
    """Re-adjust without each point in turn, from the full solution; predict the left-out point.

    For small n, where redundancy is low (n = 4 gives 2), these residuals show what each point
    disagrees with the rest by; with 3 points left the others fit exactly (σ0 NaN).
    """
    obs = np.asarray(observed, dtype=float)
    G = np.asarray(ground, dtype=float)
    m = len(G)
    if ground_cov is None and prior is None:
        # the m re-adjustments as one batched Gauss–Newton (the same steps as adjust's, each from
        # the full solution, where they converge in two or three iterations)
        keep = _LOO_KEEP.get(m)
        if keep is None:
            keep = _LOO_KEEP[m] = np.array([np.delete(np.arange(m), k) for k in range(m)])  # (m, m − 1)
        # the first step of every re-adjustment from the full solution's normal equations with the
        # left-out point's share taken off (a rank-2 downdate: the Jacobian rows are the same)
        J = adjustment.jacobian.reshape(m, 2, 6)
        v = adjustment.residuals.reshape(m, 2, 1)
        JW = np.swapaxes(J, 1, 2)
        if weights is not None:
            JW = JW @ weights
        share = JW @ np.concatenate([J, v], axis=2)  # (m, 6, 7): JᵀWJ | JᵀWv per point
        total = share.sum(axis=0)
        down = total - share
        step = _solve_normal_many(down[..., :6], down[..., 6])
        R, C, cost, conv, _ = adjust_many(
            obs[keep], G[keep], f, np.broadcast_to(adjustment.rotation, (m, 3, 3)),
            np.broadcast_to(adjustment.position, (m, 3)), None if weights is None else weights[keep],
            first_step=step)
        xy, _ = project(R, C, G[:, None], f)
        res = obs - xy[:, 0]
        r = 2 * (m - 1) - 6
        s0 = np.sqrt(cost / r) if r > 0 else np.full(m, np.nan)
        return LeaveOneOut(tuple(ids), res, s0, conv)
    res = np.full((m, 2), np.nan)
    s0 = np.full(m, np.nan)
    conv = np.zeros(m, dtype=bool)
    for k in range(m):  # ground σ or a prior: one full adjustment per point (n is small here)
        keep = np.arange(m) != k
        kw = {}
        if ground_cov is not None:
            kw["ground_cov"] = ground_cov[keep]
        if prior is not None:
            kw["prior"] = prior
        a = adjust(obs[keep], G[keep], f, adjustment.rotation, adjustment.position,
                   weights=None if weights is None else weights[keep], **kw)
        xy, _ = project(a.rotation, a.position, G[k:k + 1], f)
        res[k] = obs[k] - xy[0]
        s0[k] = a.sigma0
        conv[k] = a.converged
    return LeaveOneOut(tuple(ids), res, s0, conv)


# ------------------------------------------------------------------------------ text
def format_checks(d: dict) -> List[str]:
    """Text-report lines for the sections :func:`solve` adds (robust mode, snooping, variance
    factor, leave-one-out, DLT), from a report dict as :func:`report.to_dict` makes it; in the
    language of :func:`.i18n.set_language`."""
    lines: List[str] = []
    r = d.get("ransac")
    if r:
        lines += ["", _("Robust mode (RANSAC with P3P): {n} inliers, threshold {threshold} mm, "
                        "{iterations} triples drawn, seed {seed}").format(
            n=r["n_inliers"], threshold=f"{r['threshold_mm']:.4g}", iterations=r["iterations"],
            seed=r["seed"]),
                  "  " + _("outliers: {ids}").format(ids=", ".join(r["outliers"]) or _("none"))]
    s = d.get("snooping")
    if s:
        lines += _snooping_lines(s)
    v = d.get("variance_factor")
    if v:
        lo, hi = v["interval"]
        verdict = v.get("verdict") or ("passed" if v["passed"] else "high" if v["chi2"] > hi else "low")
        lines += ["", _("Variance factor (σ̂0/σ0)² = {factor} (σ0 a priori {sigma0} mm, {source}); "
                        "χ² = {chi2}, r = {r}, accepted in [{lo}, {hi}] at α = {alpha} %: ").format(
            factor=f"{v['variance_factor']:.3f}", sigma0=f"{v['sigma0_apriori_mm']:.4g}",
            source=_(v["source"]),
            chi2=f"{v['chi2']:.3f}", r=v["redundancy"], lo=f"{lo:.3f}", hi=f"{hi:.3f}",
            alpha=f"{100 * v['alpha']:g}") + _(_VERDICT[verdict])]
    elif (d.get("weighting") or {}).get("given") is False and d.get("method") != "pyramid":
        lines += ["", _("Variance factor: not tested — no image σ was given (--image-sigma, or sx, sy in "
                        "the points); the a-posteriori σ̂0 stands in for it")]
    loo = d.get("leave_one_out")
    if loo:
        lines += ["", _("Leave-one-out: each point predicted from the others (mm)"),
                  f"  {pad(_('id'), 10)}{'vx':>11}{'vy':>11}{'|v|':>11}{pad(_('σ0 others'), 11, '>')}"]
        for p in loo:
            lines.append(f"  {p['id']:<10}{_fmt(p['vx'], 11, '.5f')}{_fmt(p['vy'], 11, '.5f')}"
                         f"{_fmt(p['v'], 11, '.5f')}{_fmt(p['sigma0_without'], 11, '.5f')}")
    t = d.get("dlt")
    if t:
        if "error" in t:
            lines += ["", f"DLT: {translate_message(t['error'])}"]
        else:
            pp = t["principal_point"]
            lines += ["", _("DLT (interior orientation free): f = {f} mm (given {given}), principal point "
                            "({x0}, {y0}) mm, aspect {aspect}, skew {skew} mm, rms {rms} mm").format(
                f=f"{t['focal_length']:.4f}", given=f"{t['focal_length_given']:.4f}", x0=f"{pp[0]:.4f}",
                y0=f"{pp[1]:.4f}", aspect=f"{t['aspect']:.5f}", skew=f"{t['skew']:.4g}",
                rms=f"{t['rms_mm']:.4g}")]
    return lines


# the a-priori σ0's source (weighting.Weighting.source), a value translated in the text only
_SOURCES = (N_("points"), N_("option"), N_("default"))
_VERDICT = {
    "passed": N_("passed"),
    "high": N_("rejected — σ̂0 is above the a-priori σ0: gross errors, or the given σ are too optimistic"),
    "low": N_("rejected — σ̂0 is below the a-priori σ0: the given σ are pessimistic (the measurements "
              "are better than stated); the pose and its σ, scaled by σ̂0, are not affected"),
}


def _snooping_lines(s: dict) -> List[str]:
    """The data-snooping section of the text report (from its JSON form)."""
    tau = s.get("statistic") == "tau"
    sym = "τ" if tau else "w"
    alpha = _("α0 = {alpha} %, critical value {critical}").format(alpha=f"{100 * s['alpha']:g}",
                                                                   critical=_f(s["critical_value"], ".2f"))
    if tau:
        head = _("Data snooping (τ-test per point with the a-posteriori σ̂0 = {sigma} mm, no image σ given; "
                 "r = {r}, {alpha})").format(sigma=_f(s.get("sigma_mm"), ".4g"), r=s.get("redundancy"),
                                             alpha=alpha)
    else:
        head = _("Data snooping (Baarda's w-test against the a-priori σ0 = {sigma} mm, {alpha})").format(
            sigma=_f(s.get("sigma_mm", s.get("sigma_apriori_mm")), ".4g"), alpha=alpha)
    cols = (("wx", 9, ".2f"), ("wy", 9, ".2f")) + ((("tau", 9, ".2f"),) if tau else ()) + (
        ("rx", 7, ".2f"), ("ry", 7, ".2f"), ("mdb_x", 10, ".4f"), ("mdb_y", 10, ".4f"))
    lines = ["", head, f"  {pad(_('id'), 10)}{sym + 'x':>9}{sym + 'y':>9}" + (f"{'τ':>9}" if tau else "")
             + f"{'rx':>7}{'ry':>7}{'MDB x':>10}{'MDB y':>10}  (mm)  " + _("flag")]
    for p in s["points"]:
        lines.append(f"  {p['id']:<10}" + "".join(_fmt(p.get(k), w, f) for k, w, f in cols)
                     + (f"        {_(p['flag'])}" if p.get("flag") else ""))
    because = _("; above the critical value only because of it: ")
    affected = s.get("affected") or []
    lines.append("  " + _("suspect: {id}").format(id=s["suspect"] or _("none"))
                 + (because + ", ".join(affected) if affected else ""))
    if s.get("removed") and not s.get("rounds"):  # a report written before the rounds were kept
        lines[-1] += _("; removed: {ids}").format(ids=", ".join(s["removed"]))
    for k, r in enumerate(s.get("rounds") or [], 1):
        stat = f"τ = {r['statistic']:.2f}" if tau else f"|w| = {abs(r['statistic']):.2f}"
        lines.append("  " + _("removed in round {k}: {id} ({stat}, larger on {axis}").format(
            k=k, id=r["suspect"], stat=stat, axis=r["axis"])
            + (because + ", ".join(r["affected"]) if r.get("affected") else "") + ")")
    if tau and s.get("critical_value") is None:
        lines.append("  " + _("r = {r}: no test — a gross error cannot be localised from the residuals alone "
                              "(the τ-test needs r ≥ 3); give the image σ (--image-sigma, or sx, sy) for "
                              "Baarda's w-test, or add points").format(r=s.get("redundancy")))
    elif tau and (s.get("noncentrality") is None or s["noncentrality"] > 1.5 * noncentrality()):
        d0 = s.get("noncentrality")
        d0 = _f(d0, ".3g") if d0 is not None else f"> {MAX_NONCENTRALITY:g}"
        lines.append("  " + _("at r = {r} the τ-test only detects errors as large as the MDB column "
                              "(δ0 = {d0}, against {d0_given} with a given σ): give the image σ "
                              "(--image-sigma, or sx, sy) for Baarda's w-test, or add points").format(
            r=s.get("redundancy"), d0=d0, d0_given=f"{noncentrality():.2f}"))
    return lines


def _f(value, spec):
    missing = value is None or (isinstance(value, float) and not math.isfinite(value))
    return "—" if missing else f"{value:{spec}}"


def _fmt(value, width, spec):
    return f"{'—':>{width}}" if value is None or (isinstance(value, float) and not math.isfinite(value)) \
        else f"{value:>{width}{spec}}"
