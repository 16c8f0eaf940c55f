"""The solve hook for control given in a CRS: solve in the ground frame, report in the CRS.

:func:`solve_in_frame` carries the ground into the :class:`~.ground_frame.GroundFrame`'s
Cartesian solving frame, lets the core solve there, and :func:`express` carries the result
back: position and covariance into the CRS, the rotation onto the CRS's axes at the centre,
and the report's ``attitude`` section relative to East-North-Up and to the grid.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .crs import describe, label
from .errors import ResectError
from .ground_frame import GroundFrame
from .i18n import N_
from .plausibility import check_ground
from .results import Note
from .rotation import angle_jacobian, angle_names, angles_from_matrix, yaw_pitch_roll, yaw_pitch_roll_jacobian


def solve_in_frame(solve_cartesian, points, camera, crs, frame: str = "local", **options):
    """Solve with control given in a CRS: in the CRS's ground frame, reported in the CRS.

    The ground goes into the solving frame of a :class:`~.ground_frame.GroundFrame`, the
    Cartesian solve runs there with all its machinery, and :func:`express` carries the result
    back to the input CRS.  Ground σ of a geocentric CRS (along ECEF X, Y, Z) are carried to
    the local axes; those of map and geographic CRSs lie along east, north, up already.

    Parameters
    ----------
    solve_cartesian : callable
        ``solve_cartesian(points, camera, **options)`` → :class:`~.results.Resection`, the
        solve in Cartesian coordinates (:func:`~.solver.solve` without a CRS is one).
    points : ControlPoints
        The control with its ground coordinates in ``crs``, easting/longitude first.
    camera : Camera
        The interior orientation.
    crs : int, str, os.PathLike or pyproj.CRS
        The control's CRS, anything :func:`~.crs.parse_crs` reads.
    frame : {"local", "grid"}, optional
        The solving frame (:mod:`.ground_frame`); default ``local``.
    **options
        Passed on to ``solve_cartesian``.

    Returns
    -------
    Resection
        Position, rotation and covariance in the CRS (:func:`express`), the report's CRS
        sections in ``extras``, the frame's notes in ``warnings``.

    Raises
    ------
    ResectError
        From :meth:`GroundFrame.build <.ground_frame.GroundFrame.build>` (a CRS or frame that
        cannot be used, a point PROJ cannot transform) and from ``solve_cartesian``.

    Examples
    --------
    An exact vertical image over UTM zone 32, built in East-North-Up at a point of the zone:

    >>> from resect.core import Camera, ControlPoints, solve
    >>> from resect.core.synthetic import make_scene
    >>> R, C, xy, enu, _ = make_scene(np.random.default_rng(1))
    >>> at = GroundFrame.build("EPSG:32632", [[686000.0, 5352000.0, 400.0]])
    >>> points = ControlPoints([str(k) for k in range(len(xy))], xy, at.from_local(enu))
    >>> result = solve_in_frame(solve, points, Camera(100.0), "EPSG:32632")
    >>> bool(np.allclose(result.position, at.from_local(C[None])[0], rtol=0, atol=1e-6))
    True
    """
    gf, inner = _in_frame(points, crs, frame)
    try:
        result = solve_cartesian(inner, camera, **options)
    except ResectError as exc:
        if gf.kind == "geographic" and exc.code in _NO_POSE:
            _refuse_if_swapped(gf, solve_cartesian, points, camera, frame, options)
        raise
    return express(gf, result, points)


# the failures that latitude and longitude given in the wrong order lead to
_NO_POSE = ("no_solution", "not_converged", "behind_camera")


def _in_frame(points, crs, frame):
    """(GroundFrame, the points with their ground in its solving frame), the ground checked there."""
    gf = GroundFrame.build(crs, points.ground, frame, ids=points.ids)
    inner = replace(points, ground=gf.to_solve(points.ground, ids=points.ids))
    if points.ground_sigma is not None and gf.kind == "geocentric" and gf.frame == "local":
        # sX, sY, sZ of a geocentric CRS lie along ECEF X, Y, Z: carried to the local axes (the
        # weighting takes one σ per axis, so their correlations are dropped).  For map and
        # geographic CRSs they lie along east, north, up already, to within the convergence.
        inner = replace(inner, ground_sigma=np.sqrt(points.ground_sigma**2 @ (gf._enu0**2).T))
    active = points.used | points.check
    check_ground([pid for pid, a in zip(points.ids, active) if a], inner.ground[active],
                 frame=N_("the metric frame of {crs}").format(crs=label(gf.crs)))
    return gf, inner


def _refuse_if_swapped(gf, solve_cartesian, points, camera, frame, options):
    """No pose in a geographic CRS: when the control with X and Y swapped gives one, say so.

    Latitude and longitude in the wrong order are still valid coordinates wherever both are
    below 90° (Europe, Africa, most of the Americas' latitudes), so no range check sees them;
    the mirrored ground they make has no pose.  Only reached after a failure: one more solve."""
    swapped = replace(points, ground=points.ground[:, [1, 0, 2]])
    try:
        _, inner = _in_frame(swapped, gf.crs, frame)
        result = solve_cartesian(inner, camera, **options)
    except ResectError:
        return
    if any(n.code == "poor_fit" for n in result.warnings):
        return
    raise ResectError(N_("control points: no pose fits them as given, but one does with X and Y swapped "
                         "(σ0 = {sigma0:.3g} mm): latitude and longitude look swapped ({crs} takes X as the "
                         "longitude, Y as the latitude)").format(sigma0=result.sigma0, crs=label(gf.crs)),
                      field="X", code="crs_swapped")


def express(gf: GroundFrame, result, points):
    """A :class:`~.results.Resection` solved in ``gf``'s frame, carried to the input CRS.

    ``position`` in the CRS (easting/longitude first), ``rotation`` relative to the CRS's
    grid at the centre, ``covariance`` through the Jacobian of the map (position block)
    and the grid rotation (θ block); the pyramid seed and the alternatives likewise.
    ``extras`` gains the report's ``crs``, ``frame``, ``position_wgs84``, ``enu_origin``,
    ``attitude`` (:func:`attitude`), ``position_std_enu`` (m along E, N, U at the centre),
    ``crs_frame`` and, for ``grid``, ``grid_approximation``; ``warnings`` the frame's notes
    (and a ``grid_approximation`` note when solving in the grid shifts the pose by more than
    its σ).

    Parameters
    ----------
    gf : GroundFrame
        The frame the result was solved in.
    result : Resection
        The solve's result, in ``gf``'s solving frame.
    points : ControlPoints
        The control as given (in the CRS), for the grid approximation.

    Returns
    -------
    Resection
    """
    C, R, cov = np.asarray(result.position, dtype=float), np.asarray(result.rotation), result.covariance
    C_crs, R_grid, cov_crs = _express_pose(gf, C, R, cov)
    notes = [Note(code, message) for code, message in gf.notes]
    extras = {"crs": describe(gf.crs), "frame": gf.frame}
    wgs = gf.position_wgs84(C)
    extras["position_wgs84"] = None if wgs is None else {"lat": wgs[0], "lon": wgs[1], "h": wgs[2]}
    extras["enu_origin"] = gf.enu_origin
    finite_rot = cov is not None and np.all(np.isfinite(np.asarray(cov)[3:, 3:]))
    extras["attitude"] = attitude(gf, C, R, np.asarray(cov)[3:, 3:] if finite_rot else None)
    M = gf.rotation_solve_to_enu_at(C)
    cov_enu = M @ np.asarray(cov, dtype=float)[:3, :3] @ M.T if cov is not None else np.full((3, 3), np.nan)
    extras["position_std_enu"] = np.sqrt(np.abs(np.diag(cov_enu)))  # metres along E, N, U at the centre
    extras["crs_frame"] = gf.to_dict()
    if gf.frame == "grid":
        row = {pid: k for k, pid in enumerate(points.ids)}  # the result may hold fewer points (robust)
        used = [row[pid] for pid, u in zip(result.ids, result.used) if u]
        ga = gf.grid_approximation_error(points.ground[used], C, R)
        extras["grid_approximation"] = ga.to_dict()
        if cov is not None and ga.exceeds(cov):
            dC, dth = ga.centre_shift, ga.rotation_shift
            notes.append(Note("grid_approximation", N_(
                "solving in the map grid of {crs} shifts the centre by ({dx:.3f}, {dy:.3f}, {dz:.3f}) m and "
                "the attitude by {dtheta:.3f} mrad (scale error, turning grid north, earth curvature: up to "
                "{deformation:.2f} m of deformation over the block), more than the result's own σ; solve in "
                "frame 'local'").format(crs=label(gf.crs), dx=dC[0], dy=dC[1], dz=dC[2],
                                        dtheta=1e3 * np.linalg.norm(dth), deformation=ga.max_deformation)))
    pyr = result.pyramid
    if pyr is not None:
        Cp, Rp, covp = _express_pose(gf, pyr.position, pyr.rotation,
                                     np.pad(np.diag(np.asarray(pyr.position_std, dtype=float) ** 2),
                                            ((0, 3), (0, 3))))
        pyr = replace(pyr, position=Cp, rotation=Rp, position_std=np.sqrt(np.abs(np.diag(covp)[:3])))
    alternatives = []
    for Ra, Ca in result.alternatives:
        Ca_crs, Ra_grid, _ = _express_pose(gf, Ca, Ra, None)
        alternatives.append((Ra_grid, Ca_crs))
    return replace(result, position=C_crs, rotation=R_grid, covariance=cov_crs, pyramid=pyr,
                   alternatives=tuple(alternatives), warnings=tuple(result.warnings) + tuple(notes),
                   extras={**result.extras, **extras})


def attitude(gf: GroundFrame, C_solve, R_solve, cov_theta_solve=None) -> dict:
    """The report's ``attitude`` section: R and angles relative to ENU at C and to the grid.

    Angles in degrees: ``angles`` ω-φ-κ (opk), ``angles_pok`` φ-ω-κ, ``yaw_pitch_roll``
    (ENU only, see :func:`~.rotation.yaw_pitch_roll`), each with its σ when a covariance of
    the small rotation θ (solving frame) is given.

    Parameters
    ----------
    gf : GroundFrame
        The frame of the pose.
    C_solve : array_like, shape (3,)
        The projection centre in the solving frame.
    R_solve : array_like, shape (3, 3)
        The rotation, image vectors → solving-frame directions.
    cov_theta_solve : array_like, shape (3, 3), optional
        The covariance (rad²) of the small rotation θ, R' = exp([θ]×)·R, in the solving frame.

    Returns
    -------
    dict
        ``{"enu": {...}, "grid": {...}}``: each with its frame's description, the rotation
        matrix and the angle blocks; ``grid`` also the meridian convergence and scale factor.
    """
    lon, lat, h = gf.geodetic_at(C_solve)
    M_enu = gf.rotation_solve_to_enu_at(C_solve)
    M_grid = gf.rotation_solve_to_grid_at(C_solve)
    R_enu, R_grid = M_enu @ R_solve, M_grid @ R_solve
    cov = None if cov_theta_solve is None else np.asarray(cov_theta_solve, dtype=float)
    gamma, k = gf.grid_factors_at(C_solve)
    enu = {"frame": f"East-North-Up at the projection centre (lat {lat:.8f}°, lon {lon:.8f}° "
                    f"on {(gf.geodetic_crs or gf.crs).name})",
           "rotation_matrix": R_enu.tolist()}
    enu.update(_angle_blocks(R_enu, None if cov is None else M_enu @ cov @ M_enu.T))
    ypr = np.degrees(yaw_pitch_roll(R_enu))
    block = {"yaw": float(ypr[0] % 360.0), "pitch": float(ypr[1]), "roll": float(ypr[2]), "unit": "deg",
             "convention": "aerospace Z-Y-X, body x = image top, y = image right, z = line of sight, "
                           "relative to North-East-Down; yaw clockwise from true north"}
    if cov is not None:
        J = yaw_pitch_roll_jacobian(R_enu) @ M_enu
        s = np.degrees(np.sqrt(np.abs(np.diag(J @ cov @ J.T))))
        block["std"] = {"yaw": float(s[0]), "pitch": float(s[1]), "roll": float(s[2])}
    enu["yaw_pitch_roll"] = block
    grid = {"frame": _grid_frame_label(gf, gamma), "rotation_matrix": R_grid.tolist(),
            "meridian_convergence_deg": float(np.degrees(gamma)) if np.isfinite(gamma) else None,
            "scale_factor": float(k) if np.isfinite(k) else None}
    grid.update(_angle_blocks(R_grid, None if cov is None else M_grid @ cov @ M_grid.T))
    return {"enu": enu, "grid": grid}


def _grid_frame_label(gf: GroundFrame, gamma) -> str:
    if gf.kind == "geocentric":
        return f"the geocentric X, Y, Z axes of {label(gf.crs)}"
    if gf.kind == "geographic":
        return f"east, north, up at the centre (the axes of {label(gf.crs)}; no convergence)"
    return (f"grid east, grid north, up of {label(gf.crs)} at the projection centre "
            f"(meridian convergence {np.degrees(gamma):.6f}° applied)")


def _express_pose(gf, C, R, cov):
    """(C, R, cov 6×6) solving frame → input CRS / grid axes, block by block (NaN blocks stay put)."""
    C_crs = gf.from_solve(np.asarray(C, dtype=float)[None])[0]
    J = gf.jacobian_crs_from_solve(C)
    G = gf.rotation_solve_to_grid_at(C)
    out = np.full((6, 6), np.nan) if cov is None else np.array(cov, dtype=float)
    if cov is not None:
        B = (J, G)
        for i in range(2):
            for j in range(2):
                blk = np.asarray(cov, dtype=float)[3 * i:3 * i + 3, 3 * j:3 * j + 3]
                out[3 * i:3 * i + 3, 3 * j:3 * j + 3] = B[i] @ blk @ B[j].T
    return C_crs, G @ np.asarray(R, dtype=float), out


def _angle_blocks(R, cov_theta) -> dict:
    out = {}
    for key, conv in (("angles", "opk"), ("angles_pok", "pok")):
        names = angle_names(conv)
        a = np.degrees(angles_from_matrix(R, conv))
        block = {"convention": conv, "unit": "deg", **{n: float(x) for n, x in zip(names, a)}}
        if cov_theta is not None:
            J = angle_jacobian(R, conv)
            s = np.degrees(np.sqrt(np.abs(np.diag(J @ cov_theta @ J.T))))
            block["std"] = {n: float(x) for n, x in zip(names, s)}
        out[key] = block
    return out


__all__ = ["attitude", "express", "solve_in_frame"]
