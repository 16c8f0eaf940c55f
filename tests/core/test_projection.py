"""Ground → image projection and image → ray through a solved pose (resect.core.projection, pose).

The expected pixels come from this file's own collinearity equations and its own inverse of the
Brown correction (a fixed-point iteration, not the module's Newton steps); poses come from
report dicts built here, from real solves, and through a CRS's local frame.
"""

import json

import numpy as np
import pytest
from pyproj import CRS
from resect.core import ControlPoints, solve, to_dict
from resect.core.camera import Camera, Distortion
from resect.core.errors import ResectError
from resect.core.pose import Pose
from resect.core.projection import distort, project, ray
from resect.core.rotation import angles_from_matrix, rot_x, rot_z

CAM = Camera(8.0, pixel_size=(0.004, 0.004), width=1200, height=800,
             distortion=Distortion(k1=-1.2e-3, k2=2e-6, k3=-1e-9, p1=3e-5, p2=-2e-5),
             principal_point=(0.02, -0.015))


def brown(cam, xy):
    """The Brown correction of DESIGN's form, written out here."""
    d = cam.distortion
    x0, y0 = cam.principal_point
    xb, yb = xy[:, 0] - x0, xy[:, 1] - y0
    r2 = xb * xb + yb * yb
    rad = d.k1 * r2 + d.k2 * r2**2 + d.k3 * r2**3
    return np.column_stack([xy[:, 0] + xb * rad + d.p1 * (r2 + 2 * xb * xb) + 2 * d.p2 * xb * yb,
                            xy[:, 1] + yb * rad + 2 * d.p1 * xb * yb + d.p2 * (r2 + 2 * yb * yb)])


def my_pixels(cam, R, C, P):
    """The test's projection: collinearity, then x = x_c − Δ(x) by fixed-point iteration."""
    q = (P - C) @ R
    x0, y0 = cam.principal_point
    f = cam.focal_length
    xc = np.column_stack([x0 - f * q[:, 0] / q[:, 2], y0 - f * q[:, 1] / q[:, 2]])
    x = xc.copy()
    for _ in range(200):
        x = xc - (brown(cam, x) - x)
    px, py = cam.pixel_size
    return np.column_stack([x[:, 0] / px + cam.width / 2, cam.height / 2 - x[:, 1] / py])


def report(cam, R, C, crs=None, frame=None, cov=None, convention="pok"):
    names = ("phi", "omega", "kappa") if convention == "pok" else ("omega", "phi", "kappa")
    ang = np.degrees(angles_from_matrix(R, convention))
    rep = {"resect_version": "0", "method": "collinearity", "converged": True, "iterations": 3,
           "n_points": 6, "n_used": 6, "position": list(map(float, C)), "rotation_matrix": R.tolist(),
           "angles": {"convention": convention, "unit": "deg", **dict(zip(names, map(float, ang)))},
           "camera": cam.to_dict(), "parameters": ["Xs", "Ys", "Zs", *names]}
    if cov is not None:
        rep["covariance"] = np.asarray(cov).tolist()
    if crs is not None:
        rep["crs"] = {"wkt": CRS(crs).to_wkt(), "epsg": None, "name": "test"}
        rep["frame"] = frame
    return rep


R0 = rot_z(0.4) @ rot_x(np.radians(50))
C0 = np.array([1000.0, 2000.0, 450.0])


def ground_points(n, seed=0):
    """Points seen by R0/C0: rays through random pixels (and past the border), 100–900 m away."""
    rng = np.random.default_rng(seed)
    px = np.column_stack([rng.uniform(-50, CAM.width + 50, n), rng.uniform(-50, CAM.height + 50, n)])
    xy = np.column_stack([(px[:, 0] - CAM.width / 2) * 0.004, (CAM.height / 2 - px[:, 1]) * 0.004])
    v = np.column_stack([brown(CAM, xy) - CAM.principal_point, np.full(n, -CAM.focal_length)])
    d = v @ R0.T
    return C0 + d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(100, 900, (n, 1)), px


def test_distort_inverts_the_correction():
    rng = np.random.default_rng(3)
    xy = rng.uniform(-2.4, 2.4, (5000, 2))
    back, ok = distort(CAM, brown(CAM, xy))
    assert ok.all()
    assert np.abs(back - xy).max() < 1e-10
    # no distortion: the identity
    plain = Camera(8.0)
    same, ok2 = distort(plain, xy)
    assert ok2.all() and np.array_equal(same, xy)


def test_distort_refuses_the_folded_part_of_the_model():
    """Far outside the frame a barrel polynomial turns back: there is no valid preimage."""
    cam = Camera(8.0, distortion=Distortion(k1=-0.02))
    # x + x·k1·x² peaks at x = 1/√(3·0.02) ≈ 4.08 mm (value 2.72): beyond that value, no answer
    _, ok = distort(cam, np.array([[2.0, 0.0], [3.5, 0.0]]))
    assert ok.tolist() == [True, False]


def test_project_matches_the_tests_own_projection():
    P, px = ground_points(3000)
    pr = project(report(CAM, R0, C0), P)
    mine = my_pixels(CAM, R0, C0, P)
    inside = (mine[:, 0] >= 0) & (mine[:, 0] <= CAM.width) & (mine[:, 1] >= 0) & (mine[:, 1] <= CAM.height)
    assert np.abs(pr.pixels[inside] - mine[inside]).max() < 0.01
    assert np.abs(pr.pixels[inside] - px[inside]).max() < 0.01  # the pixels the rays came from
    assert set(pr.status[inside]) == {"ok"}
    assert set(pr.status[~inside]) == {"outside_image"}
    assert inside.sum() > 2000 and (~inside).sum() > 100


def test_points_behind_the_camera():
    P, _ = ground_points(10)
    behind = 2 * C0 - P  # mirrored through the centre
    pr = project(report(CAM, R0, C0), np.vstack([P, behind]))
    assert (pr.status[10:] == "behind_camera").all()
    assert np.isnan(pr.pixels[10:]).all()
    assert (pr.depth[:10] > 0).all() and (pr.depth[10:] < 0).all()


def test_ray_is_the_inverse_of_project():
    P, px = ground_points(500, seed=5)
    rays = ray(report(CAM, R0, C0), px)
    d = (P - C0) / np.linalg.norm(P - C0, axis=1, keepdims=True)
    assert np.abs(rays.directions - d).max() < 1e-12
    photo = CAM.pixel_to_photo(px)
    assert np.abs(ray(report(CAM, R0, C0), photo=photo).directions - d).max() < 1e-12
    assert np.allclose(rays.points(np.ones(len(px))), C0 + d)


def test_pose_from_a_report_file_and_a_dict_agree(tmp_path):
    path = tmp_path / "r.json"
    rep = report(CAM, R0, C0, cov=np.diag([0.01, 0.02, 0.03, 1e-4, 2e-4, 3e-4]) ** 2)
    path.write_text(json.dumps(rep))
    a, b = Pose.of(rep), Pose.of(str(path))
    assert np.array_equal(a.position, b.position) and np.array_equal(a.rotation, b.rotation)
    assert b.label == "r" and a.frame == "cartesian"


def test_report_covariance_goes_back_to_theta():
    """The report's covariance is over the angles in its unit: Pose turns it back into θ."""
    rng = np.random.default_rng(2)
    A = rng.normal(size=(6, 6))
    cov_theta = A @ A.T * 1e-6
    from resect.core.rotation import elements_covariance

    for conv in ("pok", "opk"):
        el = elements_covariance(cov_theta, R0, conv)
        el[3:, :] *= 180 / np.pi
        el[:, 3:] *= 180 / np.pi
        pose = Pose.of(report(CAM, R0, C0, cov=el, convention=conv))
        assert np.allclose(pose.covariance, cov_theta, rtol=1e-9, atol=1e-18)


def test_bad_inputs_are_one_line_errors():
    rep = report(CAM, R0, C0)
    with pytest.raises(ResectError, match="three coordinates"):
        project(rep, [[1.0, 2.0]])
    with pytest.raises(ResectError, match="pixel_size"):
        project(report(Camera(8.0), R0, C0), [[1.0, 2.0, 3.0]])
    with pytest.raises(ResectError, match="either pixels or photo"):
        ray(rep)
    bad = dict(rep)
    del bad["rotation_matrix"]
    with pytest.raises(ResectError, match="rotation_matrix"):
        project(bad, [[1.0, 2.0, 3.0]])


# ---------------------------------------------------------------------------- real solves
def _solve(crs=None, frame=None, seed=4):
    """Control generated in the test's own Cartesian world, solved (optionally in a CRS)."""
    rng = np.random.default_rng(seed)
    px = np.column_stack([rng.uniform(100, 1100, 10), rng.uniform(100, 700, 10)])
    xy = CAM.pixel_to_photo(px)
    v = np.column_stack([brown(CAM, xy) - CAM.principal_point, np.full(10, -CAM.focal_length)])
    d = v @ R0.T
    C = np.array([690000.0, 5340000.0, 900.0]) if crs else C0
    G = C + d * ((300 + rng.uniform(-30, 30, 10) - C[2]) / d[:, 2])[:, None]
    pts = ControlPoints(ids=[str(k) for k in range(10)], image=px, ground=G, unit="px")
    return solve(pts, CAM, crs=crs, frame=frame), G, px


@pytest.mark.parametrize("crs,frame", [(None, None), ("EPSG:32632", "grid"), ("EPSG:32632", "local")])
def test_a_solved_pose_projects_its_own_control(crs, frame):
    """A solve's control comes back to its measured pixels through project(), off by exactly the
    adjustment's residuals (observed − computed, in corrected photo mm), whether the pose is
    given as the Resection or as its report JSON.  In the local frame the control (made in a
    flat world here) does not fit the curved earth exactly: residuals of a few 1e-3 px."""
    res, G, px = _solve(crs, frame)
    for pose in (res, json.loads(json.dumps(to_dict(res)))):
        pr = project(pose, G)
        assert (pr.status == "ok").all()
        v = brown(CAM, CAM.pixel_to_photo(px)) - brown(CAM, CAM.pixel_to_photo(pr.pixels))
        assert np.abs(v - res.residuals).max() < 1e-9
    p = Pose.of(res)
    assert p.frame == (frame or "cartesian")
    assert np.allclose(p.position_crs, res.position, atol=1e-6)


def test_local_frame_pose_is_the_solves_frame():
    """From the report, the local frame's origin is the solve's ENU origin; the pose there
    reproduces the CRS position and R relative to ENU at the centre."""
    res, _, _ = _solve("EPSG:32632", "local")
    p = Pose.of(to_dict(res))
    origin = res.extras["enu_origin"]["ecef"]
    assert np.allclose(p.ground_frame.origin_ecef, origin)
    R_enu = np.array(res.extras["attitude"]["enu"]["rotation_matrix"])
    assert np.allclose(p.ground_frame.rotation_solve_to_enu_at(p.position) @ p.rotation, R_enu, atol=1e-12)
    # its reference height is the control's (their geocentric centroid, on the surface here)
    assert abs(p.reference[2] - 300.0) < 30.0
