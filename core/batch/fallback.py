"""Robust mode for a batch: the images that need it, solved again by the single solve's robust path.

``solve --robust`` draws RANSAC triples per image (a seeded generator, an adaptive number of
draws), refines on the inliers and solves again; :func:`robust_rows` hands the images of a
batch that need it to exactly that code (:func:`.solver.solve` with ``robust=True``), one by
one, and writes its answer into their rows — so each of them carries what ``solve --robust``
says about it (the pose, the outliers named, every warning).  Which images need it is decided
from the batch's own answer, vectorised (:func:`needs_robust`): every image that failed (but
with at least 4 points), that has a blunder suspect or a poor fit, or that has a used point
whose residual is at or above RANSAC's threshold.  Every other image has all its points within
the threshold of the least-squares pose: RANSAC's consensus there keeps every point, and its
refinement on them is that pose.

Why not a vectorised RANSAC: its draws are random and their number adapts to each image, so
a batched version could not give ``solve --robust``'s answer for the same seed; and the images
that need it are few (the others cost only the vectorised test), so the single solve's
milliseconds for each of them are a small part of the whole.
"""

from __future__ import annotations

from typing import Callable, Optional, Sequence

import numpy as np

from ..control import CONTROL, UNUSED, ControlPoints
from ..errors import ResectError
from ..robust import DEFAULT_THRESHOLD_SIGMAS, parse_threshold
from ..weighting import DEFAULT_SIGMA_MM, DEFAULT_SIGMA_PX
from .statuses import CONVERGED, STATUSES, TOO_FEW
from .warnings import BIT, BatchWarnings

# the robust path needs at least this many used points (robust.MIN_INLIERS)
_MIN_POINTS = 4


def thresholds(checks: BatchWarnings, unit: str, threshold=None) -> np.ndarray:
    """(B,) RANSAC's threshold on |v| in mm per image, as :func:`.solver.solve` sets it: ``threshold``
    (a number in the points' unit, or ``"2px"`` / ``"0.01mm"``), else 3.72 × the default
    image σ (1 px with a pixel size, else 0.01 mm)."""
    px = checks.mm_per_pixel
    has_px = np.isfinite(px)
    if threshold is None:
        sigma = np.where(has_px, DEFAULT_SIGMA_PX * np.nan_to_num(px), DEFAULT_SIGMA_MM)
        return DEFAULT_THRESHOLD_SIGMAS * sigma
    out = np.empty(len(px))
    for value in np.unique(px[has_px]).tolist():  # one parse per distinct pixel size
        out[px == value] = parse_threshold(threshold, unit, value)
    if not has_px.all():
        out[~has_px] = parse_threshold(threshold, unit, None)
    return out


def needs_robust(res, xy, P, mask, threshold_mm) -> np.ndarray:
    """The rows :func:`robust_rows` should solve again: failed with ≥ 4 usable points, a blunder
    suspect or a poor fit, or a used point's |v| ≥ ``threshold_mm`` (B,) under the batch's pose."""
    used = mask & np.isfinite(xy).all(-1) & np.isfinite(P).all(-1)
    enough = used.sum(1) >= _MIN_POINTS
    ok = res.ok
    flags = res.checks.flags if res.checks is not None else np.zeros(len(res), dtype=np.uint8)
    flagged = (flags & (BIT["blunder"] | BIT["poor_fit"])) != 0
    v = np.hypot(res.residuals[..., 0], res.residuals[..., 1])
    with np.errstate(invalid="ignore"):
        far = np.any(used & (v >= threshold_mm[:, None]), 1)
    return np.flatnonzero(enough & (~ok | flagged | far) & (res.status != TOO_FEW))


def robust_rows(res, xy, P, mask, cameras, unit: str, rows,
                ids: Optional[Callable[[int], Sequence[str]]] = None, **options) -> int:
    """Solve ``res``'s rows ``rows`` again with :func:`.solver.solve` (``robust=True`` and
    ``options``: ransac_threshold, ransac_confidence, ransac_iterations, seed) and write the
    answers into them: pose, covariance, σ0, residuals of every finite point, status, the
    points used, and the single solve's warnings (RANSAC's ``outlier`` notes among them).

    ``cameras(b)`` the camera of image b; ``ids(b)`` its point ids in column order (default the
    column numbers).  A row the robust path cannot solve keeps the status of its error (or its
    own, where the error is not a batch status) and NaN.  Returns the rows solved.
    """
    from ..solver import solve  # the single solve only when the robust path runs

    solved = 0
    finite_all = np.isfinite(xy).all(-1) & np.isfinite(P).all(-1)
    for b in np.asarray(rows, dtype=np.int64).tolist():
        cols = np.flatnonzero(finite_all[b])
        names = [str(c) for c in cols] if ids is None else [ids(b)[c] for c in cols.tolist()]
        roles = [CONTROL if m else UNUSED for m in mask[b, cols].tolist()]
        pts = ControlPoints(names, xy[b, cols], P[b, cols], unit=unit, roles=roles)
        checks = res.checks
        try:
            r = solve(pts, cameras(b), robust=True, **options)
        except ResectError as exc:
            _clear(res, b)
            if exc.code in STATUSES:
                res.status[b] = exc.code
            checks.reset(b)
            continue
        res.position[b], res.rotation[b], res.covariance[b] = r.position, r.rotation, r.covariance
        res.sigma0[b], res.iterations[b], res.n_used[b] = r.sigma0, r.iterations, r.n_used
        res.residuals[b] = np.nan
        res.residuals[b, cols] = r.residuals
        res.status[b] = CONVERGED
        checks.reset(b)
        checks.add(b, r.warnings)
        suspect = next((n.point for n in r.warnings if n.code == "blunder"), None)
        if suspect is not None:
            checks.suspect[b] = cols[names.index(suspect)]
        solved += 1
    return solved


def _clear(res, b):
    res.position[b] = res.rotation[b] = res.covariance[b] = np.nan
    res.sigma0[b] = np.nan
    res.residuals[b] = np.nan
    res.iterations[b] = 0


__all__ = ["needs_robust", "robust_rows", "thresholds"]
