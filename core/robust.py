"""Robust mode: RANSAC with the closed-form P3P solver, then the adjustment on the inliers.

For sets with many points and blunders.  Triples are drawn at random (a seeded generator, so
runs are reproducible), every real P3P pose of every triple is scored on all points with the
truncated quadratic cost of MSAC (Torr & Zisserman 2000: a point contributes min(e², t²), e its
image residual), and the number of draws adapts to the best consensus found:
N = log(1 − confidence) / log(1 − ε³), ε the inlier share.  The best pose is then refined by the
collinearity adjustment on its inliers and the inliers re-classified with the refined pose,
until the set no longer changes (a local optimisation in the spirit of LO-RANSAC).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .collinearity import adjust, project
from .errors import ResectError
from .i18n import N_
from .minimal import p3p_batch

DEFAULT_CONFIDENCE = 0.999
DEFAULT_MAX_ITERATIONS = 10000
# default threshold on |v| (2-D image residual): the 99.9 % point of a χ²(2) residual, in σ0
DEFAULT_THRESHOLD_SIGMAS = math.sqrt(-2.0 * math.log(1e-3))  # 3.72
BATCH = 256  # triples solved per vectorised P3P call
MIN_INLIERS = 4  # fewer leave no check of the pose
LOCAL_STEPS = 5


@dataclass(frozen=True)
class RansacResult:
    inliers: np.ndarray  # (n,) bool over the points handed in
    rotation: np.ndarray
    position: np.ndarray
    iterations: int  # triples drawn
    threshold: float  # mm
    confidence: float
    max_iterations: int
    seed: Optional[int]

    @property
    def n_inliers(self) -> int:
        return int(self.inliers.sum())

    def to_dict(self, ids) -> dict:
        return {"threshold_mm": self.threshold, "confidence": self.confidence,
                "max_iterations": self.max_iterations, "iterations": self.iterations,
                "seed": self.seed, "n_inliers": self.n_inliers,
                "outliers": [pid for pid, ok in zip(ids, self.inliers) if not ok]}


def parse_threshold(value, image_unit: str, mm_per_pixel: Optional[float]) -> Optional[float]:
    """A threshold as mm.  ``value``: a number in the control points' image unit, or a string
    with a unit, ``"2px"`` / ``"0.01mm"``; None stays None (the default applies)."""
    if value is None:
        return None
    if isinstance(value, str):
        m = re.fullmatch(r"\s*([0-9.eE+-]+)\s*(px|mm)?\s*", value)
        try:
            number = float(m.group(1)) if m else float("nan")
        except ValueError:
            number = float("nan")
        if not (m and math.isfinite(number)):
            raise ResectError(N_("ransac threshold: {value!r} is not a number with an optional unit px or "
                                 "mm (e.g. 2px, 0.01mm)").format(value=value), field="ransac_threshold")
        unit = m.group(2) or image_unit
    else:
        number, unit = float(value), image_unit
    if not (math.isfinite(number) and number > 0):
        raise ResectError(N_("ransac threshold: must be positive, got {value!r}").format(value=value),
                          field="ransac_threshold")
    if unit == "px":
        if not mm_per_pixel:
            raise ResectError(N_("ransac threshold in pixels needs the camera's pixel_size"),
                              field="ransac_threshold")
        return number * mm_per_pixel
    return number


def _check_options(threshold, confidence, max_iterations):
    if not (isinstance(threshold, (int, float)) and math.isfinite(threshold) and threshold > 0):
        raise ResectError(N_("ransac threshold: must be a positive number of mm, got {threshold!r}").format(
                              threshold=threshold),
                          field="ransac_threshold")
    if not (isinstance(confidence, (int, float)) and 0.0 < confidence < 1.0):
        raise ResectError(N_("ransac confidence: must be between 0 and 1 (exclusive), got "
                             "{confidence!r}").format(confidence=confidence),
                          field="ransac_confidence")
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, (int, np.integer)) \
            or max_iterations < 1:
        raise ResectError(N_("ransac iterations: must be a positive whole number, got "
                             "{max_iterations!r}").format(max_iterations=max_iterations),
                          field="ransac_iterations")


def needed_iterations(inlier_share: float, confidence: float, sample: int = 3) -> float:
    """Draws needed to pick one all-inlier sample with the given confidence."""
    good = inlier_share**sample
    if good <= 0:
        return math.inf
    if good >= 1:
        return 1.0
    return math.log(1.0 - confidence) / math.log(1.0 - good)


def _errors(R, C, observed, ground, f, weights):
    """|v| (mm, or its weighted equivalent) of every point under K poses → (K, n); inf behind."""
    xy, depth = project(R, C, ground[None], f)
    v = observed[None] - xy
    if weights is None:
        e2 = np.sum(v * v, axis=-1)
    else:
        e2 = np.einsum("kni,nij,knj->kn", v, weights, v)
    return np.where(depth < 0, np.sqrt(e2), np.inf)


def ransac(vectors, observed, ground, f, threshold: float, confidence: float = DEFAULT_CONFIDENCE,
           max_iterations: int = DEFAULT_MAX_ITERATIONS, seed: Optional[int] = None,
           weights=None) -> RansacResult:
    """RANSAC (MSAC scoring) over P3P poses of random triples, refined on the inliers.

    ``vectors`` (n, 3) image vectors, ``observed`` (n, 2) corrected photo coordinates relative to
    the principal point, ``ground`` (n, 3) (centred), ``threshold`` on the image residual |v| in mm
    (with ``weights``, on √(vᵀPv), P scaled to unit weight = σ0).  Raises :class:`ResectError`
    when no pose is supported by at least 4 points.
    """
    _check_options(threshold, confidence, max_iterations)
    obs = np.asarray(observed, dtype=float)
    G = np.asarray(ground, dtype=float)
    v = np.asarray(vectors, dtype=float)
    n = len(G)
    if n < MIN_INLIERS:
        raise ResectError(N_("robust mode: needs at least {MIN_INLIERS} control points, got {n}").format(
                              MIN_INLIERS=MIN_INLIERS, n=n),
                          field="use")
    rng = np.random.default_rng(seed)
    t2 = threshold**2
    best_cost, best = np.inf, None
    drawn, needed = 0, float(max_iterations)
    while drawn < min(needed, max_iterations):
        b = int(min(BATCH, max_iterations - drawn))
        idx = np.argsort(rng.random((b, n)), axis=1)[:, :3]  # three distinct points per draw
        drawn += b
        R, C, ok = p3p_batch(v[idx], G[idx])
        R, C = R[ok], C[ok]
        if len(R) == 0:
            continue
        e = _errors(R, C, obs, G, f, weights)
        cost = np.sum(np.minimum(e * e, t2), axis=1)
        k = int(np.argmin(cost))
        if cost[k] < best_cost:
            best_cost, best = float(cost[k]), (R[k], C[k])
            share = float(np.mean(e[k] < threshold))
            needed = needed_iterations(share, confidence)
    if best is None:
        raise ResectError(N_("robust mode: no triple of control points gives a pose with every point in "
                             "front of the camera"), code="no_consensus")
    R, C = best
    inliers = _errors(R[None], C[None], obs, G, f, weights)[0] < threshold
    for _ in range(LOCAL_STEPS):  # refine on the inliers, re-classify, until stable
        if inliers.sum() < MIN_INLIERS:
            break
        a = adjust(obs[inliers], G[inliers], f, R, C,
                   weights=None if weights is None else weights[inliers])
        if not a.converged:
            break
        e = _errors(a.rotation[None], a.position[None], obs, G, f, weights)[0]
        new = e < threshold
        if new.sum() < inliers.sum():  # never trade the consensus for a worse refinement
            break
        R, C = a.rotation, a.position
        if np.array_equal(new, inliers):
            break
        inliers = new
    if inliers.sum() < MIN_INLIERS:
        raise ResectError(N_("robust mode: the best pose is supported by only {int} point(s) within "
                             "{threshold:.4g} mm (at least {MIN_INLIERS} needed); raise --ransac-threshold "
                             "or check the control").format(
                              int=int(inliers.sum()), threshold=threshold,
                          MIN_INLIERS=MIN_INLIERS), code="no_consensus")
    return RansacResult(inliers=inliers, rotation=R, position=C, iterations=drawn, threshold=threshold,
                        confidence=confidence, max_iterations=int(max_iterations), seed=seed)
