"""The one entry point: :func:`solve` a single image's exterior orientation.

The pyramid method (:mod:`.pyramid`) gives the seed; the collinearity adjustment
(:mod:`.collinearity`) the maximum-likelihood answer with its precision.  Every result is
checked before it is returned: converged, every used point in front of the camera, and (for
few points, where the pyramid's iteration can settle on a wrong solution) the best of several
independent starts.  A pose that fails these checks raises :class:`ResectError`; it is never
returned as if it were right.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional, Tuple

import numpy as np

from . import collinearity, diagnostics, geometry, plausibility, pyramid, snooping, starts, weighting
from . import robust as robust_mode
from .camera import Camera
from .control import UNUSED, ControlPoints
from .errors import ResectError
from .i18n import N_
from .minimal import dlt
from .priors import Prior
from .results import PARAMETERS, Note, Resection
from .rotation import angle_names, near_gimbal_lock
from .thresholds import (
    AMBIGUOUS_COST_RATIO,
    CHECK_ALWAYS_UP_TO,
    DLT_FROM,
    LEAVE_ONE_OUT_UP_TO,
    MAX_EXTRA_STARTS,
    NO_SOLUTION_RATIO,
    POOR_FIT_RATIO,
    PRECISION_RATIO,
    SAME_BASIN,
)

METHODS = ("auto", "pyramid", "collinearity")
SNOOP_MODES = snooping.SNOOP_MODES


def solve(points: ControlPoints, camera: Camera, method: str = "auto", *, max_iter: int = 50,
          crs=None, frame: Optional[str] = None, robust: bool = False, ransac_threshold=None,
          ransac_confidence: float = robust_mode.DEFAULT_CONFIDENCE,
          ransac_iterations: int = robust_mode.DEFAULT_MAX_ITERATIONS, seed: Optional[int] = None,
          snoop: str = "flag", image_sigma: Optional[float] = None,
          prior: Optional[Prior] = None) -> Resection:
    """Exterior orientation of one image from its control points.

    The pyramid method gives the seed, the collinearity adjustment the maximum-likelihood pose
    and its precision; the result is checked (converged, every point in front of the camera,
    independent P3P starts for few points) before it is returned.  The conventions (photo
    coordinates, R, the angle conventions) are stated in the README, section Conventions.

    Parameters
    ----------
    points : ControlPoints
        The control (and check) points; pixel coordinates need the camera's pixel geometry.
    camera : Camera
        The interior orientation.
    method : {"auto", "pyramid", "collinearity"}, optional
        ``auto`` (default): the collinearity adjustment from the pyramid seed, reported with
        the pyramid solution beside it; ``pyramid``: the paper's method alone;
        ``collinearity``: the adjustment alone (the pyramid only gives its start).
    max_iter : int, optional
        The most iterations of each iterative stage.
    crs : int, str or pyproj.CRS, optional
        The control's CRS (EPSG code, WKT, PROJ string, ``.prj`` path; X, Y, Z easting or
        longitude first).  Without one the coordinates are Cartesian as they are and pyproj is
        not touched.
    frame : {"local", "grid"}, optional
        With a CRS: solve in a topocentric East-North-Up frame at the control's centroid
        (``local``, the default) or in the map coordinates themselves (``grid``); the result is
        carried back to the CRS (:mod:`.crs_solve`; README, section Control in a coordinate
        reference system).
    robust : bool, optional
        RANSAC on P3P poses first; its outliers are named and left out, then the adjustment
        runs on the inliers.
    ransac_threshold : float or str, optional
        The largest image residual |v| of an inlier, in the points' image unit or as a string
        with one (``"2px"``, ``"0.01mm"``); default 3.72 σ a priori (the 99.9 % point of a
        2-D residual).
    ransac_confidence : float, optional
        The probability of drawing one outlier-free triple, which sets the number of draws.
    ransac_iterations : int, optional
        The most triples drawn.
    seed : int, optional
        Seed of the RANSAC draws (reproducible runs).
    snoop : {"flag", "iterate", "off"}, optional
        Data snooping after the adjustment (:mod:`.snooping`): Baarda's w-test of every image
        coordinate when the image σ is given, else the τ-test of every point with the
        a-posteriori σ̂0.  ``flag`` (default) names the one point with the largest statistic
        above the critical value (the others above it are marked ``affected``); ``iterate``
        removes it and solves again until none is left (at least 4 points kept).
    image_sigma : float, optional
        A-priori image σ in mm where the points give none; with it (or the points' sx, sy) the
        tests use the given σ: the w-test, and σ0 as a variance factor tested against χ².
        Without any, a default σ (1 px, or 0.01 mm without a pixel size) only scales ground σ,
        a prior's σ and RANSAC's default threshold.  Given σ (sx, sy, sX, sY, sZ) weight the
        adjustment.
    prior : Prior, optional
        Elements fixed or observed a priori with a σ (a GNSS centre, a known height); only
        without a CRS.

    Returns
    -------
    Resection
        The frozen result: ``position``, ``rotation``, ``angles(convention, unit)``, their σ,
        ``sigma0``, ``residuals``, the pyramid seed and the warnings (:class:`Note`).  Check
        points never enter the solution; their residuals are reported.

    Raises
    ------
    ResectError
        Bad input (the message names the point or field) — magnitudes are checked before
        anything is solved (photo coordinates outside the image frame or too far off the axis
        for f, a point far from all others: :mod:`.plausibility`; a CRS's ranges:
        :func:`.crs.check_ranges`), naming the likely cause — or no trustworthy solution (not
        converged, a point behind the camera, σ0 above 2 % of f).

    Examples
    --------
    >>> from pathlib import Path
    >>> import resect
    >>> from resect.core import Camera, read_csv, solve
    >>> textbook = Path(resect.__file__).parent / "resources" / "examples" / "textbook"
    >>> result = solve(read_csv(textbook / "gcps.csv"), Camera.from_json(textbook / "camera.json"))
    >>> [round(float(v), 2) for v in result.position]
    [39795.45, 27476.46, 7572.69]
    >>> [round(float(a), 6) for a in result.angles("pok", "rad")]
    [-0.003987, 0.002114, -0.067578]
    >>> round(float(result.sigma0), 4)
    0.0073
    """
    options = {"max_iter": max_iter, "robust": robust, "ransac_threshold": ransac_threshold,
               "ransac_confidence": ransac_confidence, "ransac_iterations": ransac_iterations,
               "seed": seed, "snoop": snoop, "image_sigma": image_sigma, "prior": prior}
    if crs is None:
        if frame not in (None, "cartesian"):
            raise ResectError(N_("frame {frame!r} needs the control's CRS (crs=..., --crs)").format(
                                  frame=frame), field="frame")
        return _solve_cartesian(points, camera, method, **options)
    if prior is not None:
        raise ResectError(N_("prior: a-priori elements are given in Cartesian control coordinates; with a "
                             "CRS they are not supported yet"), field="prior")
    from .crs_solve import solve_in_frame  # pyproj only when a CRS is given

    return solve_in_frame(_solve_cartesian, points, camera, crs, frame or "local", method=method,
                          **options)


def _solve_cartesian(points: ControlPoints, camera: Camera, method: str = "auto", *,
                     max_iter: int = 50, robust: bool = False, ransac_threshold=None,
                     ransac_confidence: float = robust_mode.DEFAULT_CONFIDENCE,
                     ransac_iterations: int = robust_mode.DEFAULT_MAX_ITERATIONS,
                     seed: Optional[int] = None, snoop: str = "flag",
                     image_sigma: Optional[float] = None, prior: Optional[Prior] = None) -> Resection:
    """:func:`solve` in the control's own Cartesian coordinates: outlier rejection (robust mode),
    the solution, data snooping (removing blunders with ``snoop="iterate"``) and the checks."""
    if method not in METHODS:
        raise ResectError(N_("method: unknown value {method!r} (use one of {values})").format(
                              method=method, values=', '.join(METHODS)),
                          field="method")
    if snoop not in SNOOP_MODES:
        raise ResectError(N_("snoop: unknown value {snoop!r} (use one of {values})").format(
                              snoop=snoop, values=', '.join(SNOOP_MODES)),
                          field="snoop")
    if prior is not None and not isinstance(prior, Prior):
        raise ResectError(N_("prior: give a resect.core.priors.Prior (Prior.from_mapping({{...}}))").format(),
                          field="prior")
    if len(points) and points.unit == "px" and not camera.has_pixel_geometry:
        raise ResectError(N_("camera: pixel coordinates (col, row) need pixel_size, width and height"),
                          field="pixel_size")
    # magnitudes before anything is computed: a wrong unit or a typo named as such, not as the
    # failure it leads to (control in a CRS arrives here in the metric solving frame)
    plausibility.check(points, camera)
    wt = weighting.weighting(points, camera, image_sigma)
    notes, extras = [], {"weighting": wt.to_dict()}
    if robust:
        points, found, rejected = _reject_outliers(points, camera, wt, ransac_threshold,
                                                   ransac_confidence, ransac_iterations, seed)
        extras["ransac"] = found
        notes += rejected
    removed, rounds = [], []
    while True:
        result, frame = _solve_once(points, camera, method, max_iter, wt, prior)
        test = None
        if result.adjustment is not None and snoop != "off":
            # a given image σ is tested against (Baarda); without one the a-posteriori σ̂0 (Pope)
            test = (snooping.w_tests(result.adjustment, frame.ids, wt.sigma0) if wt.given
                    else snooping.tau_tests(result.adjustment, frame.ids))
        if (snoop == "iterate" and test is not None and test.suspect is not None
                and result.n_used - 1 >= snooping.MIN_POINTS_AFTER_REMOVAL):
            _, j, w = test.largest
            # English sentences (the report JSON); .i18n.translate_message translates them for people
            found = (N_("τ = {value} > {critical}, the larger on its {axis} coordinate") if test.test == "tau"
                     else N_("|w| = {value} on its {axis} coordinate > {critical}")).format(
                value=f"{abs(w) if test.test != 'tau' else w:.2f}", critical=f"{test.critical:.2f}",
                axis="xy"[j])
            notes.append(Note("blunder_removed", N_("removed by data snooping ({found}) and the pose solved "
                                                    "again without it; its residual is the prediction from "
                                                    "the others").format(found=found),
                              point=test.suspect))
            removed.append(test.suspect)
            rounds.append({"suspect": test.suspect, "axis": "xy"[j], "statistic": w,
                           "critical_value": test.critical, "affected": list(test.affected)})
            points = points.with_roles([UNUSED if pid == test.suspect else r
                                        for pid, r in zip(points.ids, points.roles)])
            continue
        break
    notes += _quality(result, frame, wt, test, snoop, removed, extras, rounds)
    return replace(result, warnings=result.warnings + tuple(notes), extras={**result.extras, **extras})


@dataclass(frozen=True)
class _Frame:
    """The used points in the solving frame of :func:`_solve_once` (for the quality checks)."""

    ids: Tuple[str, ...]
    observed: np.ndarray  # (m, 2) corrected photo coordinates relative to the principal point
    ground: np.ndarray  # (m, 3) centred at ``origin``
    origin: np.ndarray
    weights: Optional[np.ndarray]
    ground_cov: Optional[np.ndarray]
    prior: Optional[Prior]  # shifted to the frame and scaled to σ0 a priori


def _solve_once(points: ControlPoints, camera: Camera, method: str, max_iter: int,
                wt: weighting.Weighting, prior: Optional[Prior]):
    """One solution with the points' current roles → (Resection, _Frame)."""
    obs_all = camera.correct(points.photo(camera)) - np.asarray(camera.principal_point)
    used = points.used
    n_used = int(used.sum())
    if n_used < 3:
        raise ResectError(N_("control points: {n_used} usable point(s), at least 3 are needed ({n_points} "
                             "given, the others unused or check points)").format(
                              n_used=n_used, n_points=len(points)), field="use")
    ids_used = [pid for pid, u in zip(points.ids, used) if u]
    obs = obs_all[used]
    ground_all = points.ground
    # the mean (as a sum: fewer calls); centring keeps the normal equations well conditioned
    origin = ground_all[used].sum(axis=0) / n_used
    G = ground_all[used] - origin
    check_geometry(obs, G, ids_used)
    f = camera.focal_length
    W, ground_cov = wt.subset(used)
    prior_s = None if prior is None else prior.shifted(origin).scaled(wt.sigma0)
    adjust_kw = {"weights": W, "ground_cov": ground_cov, "prior": prior_s}
    vectors = np.hstack([obs, np.full((n_used, 1), -f)])
    seed = pyramid.pyramid(vectors, G, max_iter=max_iter)
    seed = _shift_pyramid(seed, origin)
    notes = []

    if method == "pyramid":
        R, C = seed.rotation, seed.position
        xy, depth = collinearity.project(R, C - origin, G, f)
        _require_in_front(depth, ids_used)
        v = obs - xy
        r = 2 * n_used - 6
        sigma0 = float(np.sqrt(np.sum(v * v) / r)) if r > 0 else float("nan")
        cov = _pyramid_covariance(R, C - origin, G, f, sigma0)
        adj, converged, iterations = None, seed.converged, len(seed.centre_history)
        alternatives = ()
        if not seed.converged:
            raise ResectError(N_("pyramid: the iteration did not converge"), code="not_converged")
    else:
        seed, adj, others = _adjust_checked(obs, vectors, G, f, seed, origin, max_iter, adjust_kw)
        if not adj.converged:
            raise ResectError(N_("collinearity adjustment: no convergence in {iterations} iterations "
                                 "(check the control points and the camera)").format(
                                  iterations=adj.iterations), code="not_converged")
        _, depth = collinearity.project(adj.rotation, adj.position, G, f)
        _require_in_front(depth, ids_used)
        R, C = adj.rotation, adj.position + origin
        sigma0, cov = adj.sigma0, adj.covariance
        converged, iterations = adj.converged, adj.iterations
        rivals = [a for a in others if a.cost <= AMBIGUOUS_COST_RATIO * max(adj.cost, 1e-300)]
        if rivals and n_used > 3:
            notes.append(Note("ambiguous", N_("{n} other pose(s) fit the points almost as well (residual "
                                              "cost within {ratio}×); the geometry does not decide between "
                                              "them: add well-spread control points").format(
                n=len(rivals), ratio=f"{AMBIGUOUS_COST_RATIO:g}")))
        alternatives = tuple((a.rotation, a.position + origin) for a in (others if n_used == 3 else rivals))

    if np.isfinite(sigma0) and sigma0 > NO_SOLUTION_RATIO * f:
        raise ResectError(N_("control points: no consistent pose (σ0 = {sigma0:.4g} mm, rays off "
                             "by {degrees:.1f}° on average); check ids, coordinates, units and "
                             "the camera").format(sigma0=sigma0,
                          degrees=np.degrees(sigma0 / f)), code="no_solution")
    if np.isfinite(sigma0) and sigma0 > POOR_FIT_RATIO * f:
        worst = ids_used[int(np.argmax(np.hypot(*(obs - collinearity.project(R, C - origin, G, f)[0]).T)))]
        notes.append(Note("poor_fit", N_("σ0 = {sigma0} mm is far above measuring precision (rays off by "
                                         "{mrad} mrad): the pose is doubtful; check point {worst} first, the "
                                         "ids, the coordinates and the interior orientation").format(
            sigma0=f"{sigma0:.4g}", mrad=f"{1e3 * sigma0 / f:.1f}", worst=worst), point=worst))
    if n_used == 3:
        notes.append(Note("ambiguous", N_("3 control points: no redundancy, the pose is not checked and "
                                          "P3P may have other solutions; add points")))
    for conv in ("pok", "opk"):
        if near_gimbal_lock(R, conv):
            names = angle_names(conv)
            notes.append(Note("gimbal_lock", N_("{conv}: {second} is within 0.1° of ±90°; {first} and "
                                                "{third} are poorly defined (the rotation matrix is "
                                                "exact)").format(
                conv=conv, first=names[0], second=names[1], third=names[2])))
    xy_all, _ = collinearity.project(R, C, ground_all, f)
    residuals = obs_all - xy_all
    poor = any(n.code == "poor_fit" for n in notes)
    notes += diagnostics.notes(obs, residuals[used], cov, R, None if adj is None else adj.jacobian,
                               residuals_small=not poor)
    if adj is not None:
        notes += geometry.notes(adj, G, obs, ids_used)
    result = Resection(method="pyramid" if method == "pyramid" else "collinearity",
                       ids=points.ids, roles=points.roles, position=np.asarray(C), rotation=np.asarray(R),
                       covariance=cov, sigma0=sigma0, residuals=residuals, converged=converged,
                       iterations=iterations, camera=camera,
                       pyramid=seed if method != "collinearity" else None, adjustment=adj,
                       warnings=tuple(notes), alternatives=alternatives,
                       extras={"covariance_source": _PYRAMID_PRECISION if method == "pyramid"
                               else "the collinearity adjustment: σ0²·(AᵀPA)⁻¹"})
    return result, _Frame(tuple(ids_used), obs, G, origin, W, ground_cov, prior_s)


def _reject_outliers(points, camera, wt, threshold, confidence, iterations, seed):
    """RANSAC over the used points → (points with the outliers unused, report dict, notes)."""
    used = points.used
    ids_used = [pid for pid, u in zip(points.ids, used) if u]
    obs = (camera.correct(points.photo(camera)) - np.asarray(camera.principal_point))[used]
    G = points.ground[used] - (points.ground[used].mean(axis=0) if used.any() else 0.0)
    t = robust_mode.parse_threshold(threshold, points.unit, camera.mm_per_pixel)
    t = robust_mode.DEFAULT_THRESHOLD_SIGMAS * wt.sigma0 if t is None else t
    W, _ = wt.subset(used)
    f = camera.focal_length
    vectors = np.hstack([obs, np.full((len(obs), 1), -f)])
    found = robust_mode.ransac(vectors, obs, G, f, t, confidence, iterations, seed, W)
    xy, _ = collinearity.project(found.rotation, found.position, G, f)
    err = np.hypot(*(obs - xy).T)
    outliers = np.flatnonzero(~found.inliers)
    px = camera.mm_per_pixel

    def mm(value):  # with the pixel size: the pixels beside the mm
        return f"{value:.4g} mm" + (f" ({value / px:.3g} px)" if px else "")

    notes = [Note("outlier", N_("rejected by RANSAC: |v| = {v} under the consensus pose of {n} points "
                                "(threshold {threshold}); left out of the adjustment").format(
                      v=mm(err[k]), n=found.n_inliers, threshold=mm(t)),
                  point=ids_used[k]) for k in outliers]
    out = {ids_used[k] for k in outliers}
    roles = [UNUSED if pid in out else r for pid, r in zip(points.ids, points.roles)]
    return points.with_roles(roles), found.to_dict(ids_used), notes


def _quality(result, frame, wt, test, snoop, removed, extras, rounds=()):
    """Data snooping, the global test, leave-one-out and the DLT → notes (``extras`` filled in).

    The χ² test of the variance factor runs only against a given image σ: without one there is
    no a-priori σ0 to test, and the snooping test (Pope's τ) has used σ̂0 instead."""
    adj = result.adjustment
    out = []
    if adj is None:
        return out
    f = result.camera.focal_length
    if test is not None:
        extras["snooping"] = {**test.to_dict(), "mode": snoop, "removed": removed, "rounds": list(rounds)}
        if test.suspect is not None:
            removable = len(frame.ids) - 1 >= snooping.MIN_POINTS_AFTER_REMOVAL
            text = snooping.blunder_note_text(test, removable, result.camera.mm_per_pixel)
            out.append(Note("blunder", text, point=test.suspect))
    gt = snooping.global_test(adj.cost, adj.redundancy, wt.sigma0) if wt.given else None
    if gt is not None:
        extras["variance_factor"] = {**gt.to_dict(), "sigma0_apriori_mm": wt.sigma0, "source": wt.source}
        if not gt.passed:
            why = (N_("gross errors, or the given σ are too optimistic") if gt.verdict == "high" else
                   N_("the given σ are pessimistic (the measurements are better than stated); the pose and "
                      "its σ, scaled by σ̂0, are not affected, but the w-tests against the given σ are "
                      "conservative"))
            template = (N_("σ0 = {sigma0} mm is {ratio}× the a-priori σ0 ({apriori} mm, {source}); the χ² "
                           "test (α = {alpha} %, r = {r}) rejects it, as above the interval: {why}")
                        if gt.verdict == "high" else
                        N_("σ0 = {sigma0} mm is {ratio}× the a-priori σ0 ({apriori} mm, {source}); the χ² "
                           "test (α = {alpha} %, r = {r}) rejects it, as below the interval: {why}"))
            out.append(Note("variance_factor", template.format(
                sigma0=f"{result.sigma0:.4g}", ratio=f"{np.sqrt(gt.variance_factor):.2f}",
                apriori=f"{wt.sigma0:.4g}", source=wt.source, alpha=f"{100 * gt.alpha:g}", r=gt.redundancy,
                why=why)))
    n = len(frame.ids)
    if 4 <= n <= LEAVE_ONE_OUT_UP_TO:
        loo = snooping.leave_one_out(frame.observed, frame.ground, f, adj, frame.ids, frame.weights,
                                     frame.ground_cov, frame.prior)
        extras["leave_one_out"] = loo.to_dict()
    if n >= DLT_FROM:
        try:
            d = dlt(frame.observed + np.asarray(result.camera.principal_point), frame.ground)
        except ResectError as exc:
            extras["dlt"] = {"error": str(exc)}
        else:
            extras["dlt"] = {"focal_length": d.focal_length, "principal_point": list(d.principal_point),
                             "aspect": d.aspect, "skew": d.skew, "rms_mm": d.rms,
                             "position": d.position + frame.origin, "focal_length_given": f}
    return out


_PYRAMID_PRECISION = ("the collinearity normal matrix at the pyramid pose, σ0²·(AᵀA)⁻¹ with the σ0 of "
                      "the pyramid pose's image residuals (the paper's eq. 4 σ of the centre, from "
                      "the distance equations alone, is in the pyramid section)")


def _pyramid_covariance(R, C, G, f, sigma0):
    """Covariance of the pyramid pose over [C, θ]: the collinearity equations' normal matrix AᵀA
    at that pose, scaled by the σ0² of its own image residuals (NaN without redundancy).

    The pyramid's eq. 4 gives σ for the centre only, from the misclosure of the distance
    equations, which says nothing about the attitude and little about the image noise behind
    the distances; the first-order precision of the image observations at the pose the method
    found covers all six elements and their correlations.  It is the least-squares estimate's
    precision there: the pyramid's own estimate (not the least-squares one) scatters at least
    as much."""
    if not np.isfinite(sigma0):
        return np.full((6, 6), np.nan)
    A = collinearity.jacobian(R, C, G, f).reshape(-1, 6)
    try:
        return sigma0**2 * np.linalg.inv(A.T @ A)
    except np.linalg.LinAlgError:
        return np.full((6, 6), np.nan)


def _adjust_checked(obs, vectors, G, f, seed, origin, max_iter, adjust_kw=None):
    """The adjustment from the pyramid seed, checked against independent P3P starts.

    For few points (where the seed's iteration can land on a spurious solution), or when the
    seed's adjustment fails or leaves residuals far above measuring precision, P3P poses of
    point triples are scored on all points and the best distinct ones adjusted too; the lowest
    cost wins.  When it is not the seed's, the pyramid is restarted from the winner's distances
    (the paper's method with other starting distances), so the reported seed is consistent.
    From 6 points on the DLT's pose joins the P3P candidates.
    Returns (seed, best adjustment, the other distinct converged minima).
    ``adjust_kw``: the weights, ground covariances and prior of :func:`collinearity.adjust`.
    """
    kw = adjust_kw or {}
    best = collinearity.adjust(obs, G, f, seed.rotation, seed.position - origin, max_iter=max_iter, **kw)
    n = len(G)
    suspicious = (not best.converged or not np.isfinite(best.cost)
                  or (n > 3 and best.sigma0 > PRECISION_RATIO * f))
    if n > CHECK_ALWAYS_UP_TO and not suspicious:
        return seed, best, []
    Rc, Cc, cost, in_front = starts.p3p_candidates(vectors, obs, G, f, kw.get("weights"))
    if n >= DLT_FROM:  # the DLT pose, a further closed-form start (interior orientation free)
        try:
            d = dlt(obs, G)
        except ResectError:
            pass
        else:
            cd, fd = starts.reprojection_cost(d.rotation[None], d.position[None], obs, G, f,
                                              kw.get("weights"))
            Rc, Cc = np.concatenate([d.rotation[None], Rc]), np.concatenate([d.position[None], Cc])
            cost, in_front = np.concatenate([cd, cost]), np.concatenate([fd, in_front])
            order = np.lexsort((cost, ~in_front))
            Rc, Cc, cost, in_front = Rc[order], Cc[order], cost[order], in_front[order]
    scale = float(np.max(np.linalg.norm(G - best.position, axis=1)))
    found = [best] if best.converged and _in_front(best, G, f) else []
    # only a start that already fits nearly as well as the found minimum can lead to a better or
    # a rival one; starts within the found minimum's own basin are not adjusted again
    bound = np.inf if not found or n == 3 else AMBIGUOUS_COST_RATIO * best.cost
    promising = [k for k in starts.distinct(Rc, Cc, scale) if cost[k] <= bound and in_front[k]]
    for k in promising[:MAX_EXTRA_STARTS]:
        if any(_same_pose(a, Rc[k], Cc[k], scale, tol=SAME_BASIN) for a in found):
            continue
        a = collinearity.adjust(obs, G, f, Rc[k], Cc[k], max_iter=max_iter, **kw)
        if a.converged and _in_front(a, G, f) and not any(
                _same_pose(b, a.rotation, a.position, scale) for b in found):
            found.append(a)
    if not found:
        behind = np.flatnonzero(~in_front)
        if behind.size:
            # only poses with points behind the camera fit: adjust the best and name those points
            k = behind[np.argmin(cost[behind])]
            a = collinearity.adjust(obs, G, f, Rc[k], Cc[k], max_iter=max_iter, **kw)
            if a.converged and a.cost < best.cost:
                return seed, a, []
        return seed, best, []
    found.sort(key=lambda a: a.cost)
    if n == 3 and any(a is best for a in found):
        # no redundancy: every P3P root fits exactly; the pyramid's own solution stays first
        found = [best] + [a for a in found if a is not best]
    winner = found[0]
    if winner is not best:
        distances = np.linalg.norm(G - winner.position, axis=1)
        restarted = pyramid.pyramid(vectors, G, initial_distances=distances, max_iter=max_iter)
        seed = replace(restarted, position=restarted.position + origin, start="restart")
    return seed, winner, found[1:]


def _in_front(a, G, f):
    return bool(np.all(collinearity.project(a.rotation, a.position, G, f)[1] < 0))


def _same_pose(a, R, C, scale, tol=1e-5):
    return np.abs(a.rotation - R).max() < tol and np.linalg.norm(a.position - C) < tol * scale


def check_geometry(obs, G, ids):
    """Reject control that cannot determine a pose: coincident or collinear points (ground or image)."""
    n = len(G)
    i, j = pyramid.pair_indices(n)
    for name, X, field_name in (("ground", G, "X"), ("image", obs, "x")):
        Xc = X - X.sum(axis=0) / n  # the mean
        d = np.linalg.norm(X[i] - X[j], axis=-1)  # every pair once
        k = int(np.argmin(d))
        extent = float(np.max(d))
        if extent == 0 or d[k] <= 1e-9 * extent:
            a, b = i[k], j[k]
            raise ResectError(N_("point {ids}: its {name} coordinates coincide with point {ids2}'s").format(
                                  ids=ids[b], name=name, ids2=ids[a]),
                              point=ids[b], field=field_name, code="degenerate")
        sv = np.linalg.svd(Xc, compute_uv=False)
        if sv[1] <= 1e-6 * sv[0]:
            raise ResectError(N_("control points: the {name} points lie on one line; a pose needs points "
                                 "spread in two directions").format(name=name),
                              field=field_name, code="degenerate")


def _require_in_front(depth, ids):
    behind = np.flatnonzero(depth >= 0)
    if behind.size:
        raise ResectError(N_("point {ids}: behind the camera in the only solution found (check its image "
                             "and ground coordinates)").format(ids=ids[behind[0]]), point=ids[behind[0]],
                          code="behind_camera")


def _shift_pyramid(seed: pyramid.PyramidResult, origin):
    return replace(seed, position=seed.position + origin)


__all__ = ["METHODS", "Note", "PARAMETERS", "Resection", "solve"]
