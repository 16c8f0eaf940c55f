"""Control in a CRS end to end: solve(…, crs=, frame=) and `resect solve --crs/--frame`.

Scenes are generated exactly in ECEF (closed-form ellipsoid formulas); the control is then
expressed in the CRS under test with pyproj, and the truth is compared with what comes back.
"""

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from pyproj import CRS, Transformer
from resect.core import collinearity, solve
from resect.core.camera import Camera
from resect.core.cli import main
from resect.core.control import ControlPoints, write_csv
from resect.core.errors import ResectError
from resect.core.geodesy import Ellipsoid, ecef_to_geodetic, enu_matrix, geodetic_to_ecef, rotation_about_up
from resect.core.report import to_dict
from resect.core.rotation import angle_between, matrix_from_angles

WGS84 = Ellipsoid(6378137.0, 1 / 298.257223563)
CGCS2000 = Ellipsoid(6378137.0, 1 / 298.257222101)
F_MM = 100.0
NOISE_MM = 0.002


pytestmark = pytest.mark.usefixtures("no_network")  # tests/core/conftest.py


def scene(lon0, lat0, ell=WGS84, n=30, half=5000.0, height=3000.0, noise=NOISE_MM, seed=3,
          ground_h=(350.0, 450.0), offset=(0.003, -0.002)):
    """A 2·half block of control at ground_h (m) and a camera `height` m above it, in ECEF.

    Returns (ground ECEF (n, 3), geodetic (n, 3), C ECEF, R_enu at C (truth), image mm (n, 2)).
    """
    rng = np.random.default_rng(seed)
    E0, origin = enu_matrix(lon0, lat0), geodetic_to_ecef(lon0, lat0, 0.0, ell)
    flat = origin + np.c_[rng.uniform(-half, half, n), rng.uniform(-half, half, n), np.zeros(n)] @ E0
    lon, lat, _ = ecef_to_geodetic(flat, ell)
    geo = np.c_[lon, lat, rng.uniform(*ground_h, n)]
    P = geodetic_to_ecef(*geo.T, ell)
    lonc, latc = lon0 + offset[0], lat0 + offset[1]
    C = geodetic_to_ecef(lonc, latc, np.mean(ground_h) + height, ell)
    R_enu = matrix_from_angles(np.radians([1.0, -2.0, 30.0]), "opk")
    R = enu_matrix(lonc, latc).T @ R_enu
    xy, depth = collinearity.project(R, C, P, F_MM)
    assert np.all(depth < 0)
    return P, geo, C, R_enu, xy + rng.normal(0.0, noise, xy.shape)


def points(xy, ground):
    return ControlPoints([f"P{k + 1}" for k in range(len(xy))], xy, ground)


def ecef_of(position, crs):
    return np.array(Transformer.from_crs(crs, "EPSG:4978", always_xy=True).transform(*position))


CAMERA = Camera(focal_length=F_MM)


# ---------------------------------------------------------------- one scene, three CRSs
def test_same_scene_in_4979_4978_and_utm_gives_the_same_pose():
    P, geo, C, R_enu, xy = scene(11.5, 48.3)
    utm = np.stack(Transformer.from_crs("EPSG:4978", "EPSG:32632", always_xy=True).transform(*P.T), -1)
    results = {crs: solve(points(xy, g), CAMERA, crs=crs)
               for crs, g in (("EPSG:4979", geo), ("EPSG:4978", P), ("EPSG:32632", utm))}
    centres = {crs: ecef_of(r.position, crs) for crs, r in results.items()}
    attitudes = {crs: np.array(r.extras["attitude"]["enu"]["rotation_matrix"]) for crs, r in results.items()}
    ref = "EPSG:4978"
    for crs in results:
        assert np.max(np.abs(centres[crs] - centres[ref])) < 1e-3, crs
        assert angle_between(attitudes[crs], attitudes[ref]) < 1e-8, crs
        assert results[crs].extras["frame"] == "local"
    # and it is the true pose, to the noise level
    r = results[ref]
    sigma = r.extras["position_std_enu"]
    err_enu = enu_matrix(*ecef_to_geodetic(C, WGS84)[:2]) @ (centres[ref] - C)
    assert np.all(np.abs(err_enu) < 4 * sigma)
    assert angle_between(attitudes[ref], R_enu) < 4 * np.sqrt(np.max(np.diag(r.covariance)[3:]))
    # the geocentric result's top-level R is R_ecef itself (the grid of EPSG:4978 is ECEF)
    lonc, latc, _ = ecef_to_geodetic(C, WGS84)
    assert angle_between(r.rotation, enu_matrix(lonc, latc).T @ R_enu) < 1e-4


# ------------------------------------------------------- local vs grid on an ECEF scene
def test_local_recovers_the_truth_and_grid_misses_by_what_theory_predicts():
    P, geo, C, R_enu, xy = scene(11.5, 48.3)  # 1.7° east of UTM 32's central meridian
    to_utm = Transformer.from_crs("EPSG:4978", "EPSG:32632", always_xy=True)
    utm, C_utm = np.stack(to_utm.transform(*P.T), -1), np.array(to_utm.transform(*C))
    local = solve(points(xy, utm), CAMERA, crs="EPSG:32632")
    grid = solve(points(xy, utm), CAMERA, crs="EPSG:32632", frame="grid")
    # local: the true centre within the noise (σ from the adjustment, in UTM metres)
    assert np.all(np.abs(local.position - C_utm) < 4 * local.position_std)
    assert "grid_approximation" not in [w.code for w in local.warnings]
    # grid: metres off, as predicted from the deformation of the map (same observations, so the
    # difference from the local solution is the approximation alone)
    miss = grid.position - C_utm
    predicted = np.array(grid.extras["grid_approximation"]["centre_shift"])
    assert np.linalg.norm(miss) > 1.0
    assert np.all(np.abs(miss) > 0) and np.max(np.abs(miss - predicted)) < 4 * local.position_std.max() + 0.01
    assert np.max(np.abs((grid.position - local.position) - predicted)) < 0.01 * np.linalg.norm(predicted)
    assert np.any(np.abs(miss) > 3 * grid.position_std)
    codes = [w.code for w in grid.warnings]
    assert "grid_approximation" in codes
    text = next(w.message for w in grid.warnings if w.code == "grid_approximation")
    assert "EPSG:32632" in text and "local" in text
    # the attitude: the grid's rotation is off by the predicted small rotation too
    R_grid_true = rotation_about_up(local.extras["attitude"]["grid"]["meridian_convergence_deg"] * np.pi / 180
                                    ) @ R_enu
    dR = grid.rotation @ R_grid_true.T
    dtheta = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]]) / 2
    pred_theta = np.array(grid.extras["grid_approximation"]["rotation_shift_rad"])
    assert np.linalg.norm(dtheta - pred_theta) < 0.05 * np.linalg.norm(pred_theta) + 4 * np.sqrt(
        np.max(np.diag(local.covariance)[3:]))


def test_small_block_in_grid_frame_does_not_warn():
    """600 m block, 300 m up, on a k = 1 transverse Mercator through it, near the ellipsoid:
    what is left (curvature, 7 mm at 300 m) stays below σ.  On UTM the same block would warn:
    the scale 0.9996 alone puts the centre (1 − k)·H ≈ 0.1 m low."""
    tm = "+proj=tmerc +lon_0=9.0 +lat_0=48.3 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +towgs84=0,0,0 +units=m"
    P, geo, C, R_enu, xy = scene(9.0, 48.3, half=300.0, height=300.0, noise=0.01, ground_h=(-5.0, 5.0),
                                 offset=(0.0, 0.0))
    g = np.stack(Transformer.from_crs("EPSG:4978", tm, always_xy=True).transform(*P.T), -1)
    grid = solve(points(xy, g), CAMERA, crs=tm, frame="grid")
    assert "grid_approximation" not in [w.code for w in grid.warnings]
    shift = np.abs(grid.extras["grid_approximation"]["centre_shift"])
    assert np.all(shift < grid.position_std) and shift[2] > 1e-3  # present, but below σ
    utm = np.stack(Transformer.from_crs("EPSG:4978", "EPSG:32632", always_xy=True).transform(*P.T), -1)
    on_utm = solve(points(xy, utm), CAMERA, crs="EPSG:32632", frame="grid")
    assert on_utm.extras["grid_approximation"]["centre_shift"][2] < -0.05
    assert "grid_approximation" in [w.code for w in on_utm.warnings]


# ------------------------------------------------------------------- CGCS2000 Gauss–Krüger
def test_gauss_kruger_cgcs2000_scene():
    P, geo, C, R_enu, xy = scene(115.2, 30.5, ell=CGCS2000)  # 1.2° east of CM 114°E
    to_gk = Transformer.from_crs("EPSG:4480", "EPSG:4547", always_xy=True)  # CGCS2000 3-D → GK zone
    gk = np.stack(to_gk.transform(*geo.T), -1)
    lonc, latc, hc = ecef_to_geodetic(C, CGCS2000)
    C_gk = np.array(to_gk.transform(lonc, latc, hc))
    assert CRS("EPSG:4547").axis_info[0].direction == "north"  # northing first natively; CSV easting first
    r = solve(points(xy, gk), CAMERA, crs=4547)
    assert np.all(np.abs(r.position - C_gk) < 4 * r.position_std)
    d = to_dict(r)
    assert d["crs"]["epsg"] == 4547 and d["frame"] == "local"
    gamma = np.radians(d["attitude"]["grid"]["meridian_convergence_deg"])
    expected = np.radians(115.2 + 0.003 - 114.0) * np.sin(np.radians(30.5))  # γ ≈ Δλ·sin φ
    assert abs(gamma - expected) < 0.01 * expected
    R_grid_true = rotation_about_up(gamma) @ R_enu
    assert angle_between(r.rotation, R_grid_true) < 4 * np.sqrt(np.max(np.diag(r.covariance)[3:]))
    assert abs(d["angles"]["kappa"] - d["attitude"]["enu"]["angles_pok"]["kappa"] - np.degrees(gamma)) < 0.01
    lat, lon = d["position_wgs84"]["lat"], d["position_wgs84"]["lon"]
    assert abs(lat - latc) < 1e-4 and abs(lon - lonc) < 1e-4  # CGCS2000 ≈ WGS 84 to decimetres


# -------------------------------------------------------------- covariance: Monte Carlo
def test_reported_covariance_in_degrees_matches_monte_carlo():
    P, geo, C, R_enu, xy0 = scene(9.7, 48.3, n=12, noise=0.0)
    rng = np.random.default_rng(11)
    sigma = 0.005
    positions, covs = [], []
    for _ in range(150):
        xy = xy0 + rng.normal(0.0, sigma, xy0.shape)
        r = solve(points(xy, geo), CAMERA, crs="EPSG:4979", method="collinearity")
        positions.append(r.position)
        covs.append(r.covariance[:3, :3])
    mc = np.cov(np.array(positions).T)
    reported = np.mean(covs, axis=0)
    s = np.sqrt(np.diag(reported))
    assert s[0] < 1e-5 and s[2] > 1e-3  # degrees for lon/lat, metres for h
    assert np.all(np.abs(np.sqrt(np.diag(mc)) / s - 1) < 0.2)  # 150 samples: σ to about ±6 %
    assert np.max(np.abs(mc - reported) / np.outer(s, s)) < 0.25


# ------------------------------------------------------------------------------ report
def test_report_json_keys():
    P, geo, C, R_enu, xy = scene(9.7, 48.3, n=10)
    d = to_dict(solve(points(xy, geo), CAMERA, crs="EPSG:4979"), angles="opk")
    json.dumps(d)
    assert d["crs"]["epsg"] == 4979 and d["crs"]["wkt"].startswith("GEOGCRS") and d["crs"]["name"] == "WGS 84"
    assert d["frame"] == "local"
    assert set(d["position_wgs84"]) == {"lat", "lon", "h"}
    assert d["position_wgs84"]["lon"] == pytest.approx(d["position"][0], abs=1e-9)  # lon first
    assert {"lat", "lon", "h", "ecef"} <= set(d["enu_origin"]) and len(d["enu_origin"]["ecef"]) == 3
    enu, grid = d["attitude"]["enu"], d["attitude"]["grid"]
    assert np.array(enu["rotation_matrix"]).shape == (3, 3) and enu["angles"]["convention"] == "opk"
    assert set(enu["yaw_pitch_roll"]) >= {"yaw", "pitch", "roll", "unit"}
    assert enu["yaw_pitch_roll"]["unit"] == "deg"
    assert "frame" in enu and "frame" in grid
    assert np.allclose(grid["rotation_matrix"], d["rotation_matrix"])  # top level: the grid at C
    assert d["angles"]["kappa"] == pytest.approx(grid["angles"]["kappa"], abs=1e-9)
    assert d["pyramid"]["position"][0] == pytest.approx(d["position"][0], abs=1e-4)  # also in the CRS


def test_without_crs_nothing_changes_and_pyproj_is_not_imported(tmp_path):
    code = textwrap.dedent("""
        import sys
        import numpy as np
        from resect.core.camera import Camera
        from resect.core.control import ControlPoints
        from resect.core.report import to_dict
        from resect.core import solve
        rng = np.random.default_rng(0)
        G = np.c_[rng.uniform(-500, 500, 8), rng.uniform(-500, 500, 8), rng.uniform(0, 30, 8)]
        C = np.array([10.0, -20.0, 800.0])
        q = G - C
        xy = -100.0 * q[:, :2] / q[:, 2:]
        d = to_dict(solve(ControlPoints([str(k) for k in range(8)], xy, G), Camera(focal_length=100.0)))
        assert d["frame"] == "cartesian" and d["crs"] is None, d["frame"]
        assert np.allclose(d["position"], C, atol=1e-6)
        print("pyproj" in sys.modules)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
    with pytest.raises(ResectError, match="needs the control's CRS"):
        solve(points(np.zeros((3, 2)), np.eye(3)), CAMERA, frame="local")


# ------------------------------------------------------------------------ errors, CLI
def _csv(tmp_path, xy, ground):
    path = tmp_path / "gcps.csv"
    write_csv(points(xy, ground), path)
    return str(path)


def test_cli_crs_and_frame(tmp_path, capsys):
    P, geo, C, R_enu, xy = scene(11.5, 48.3, n=12)
    utm = np.stack(Transformer.from_crs("EPSG:4978", "EPSG:32632", always_xy=True).transform(*P.T), -1)
    path = _csv(tmp_path, xy, utm)
    out = tmp_path / "report.json"
    assert main(["solve", path, "--focal-length", "100", "--crs", "EPSG:32632", "--frame", "grid",
                 "--format", "json", "-o", str(out)]) == 0
    d = json.loads(out.read_text(encoding="utf-8"))
    assert d["frame"] == "grid" and d["crs"]["epsg"] == 32632
    assert "grid_approximation" in [w["code"] for w in d["warnings"]]
    assert main(["solve", path, "--focal-length", "100", "--crs", "32632"]) == 0
    text = capsys.readouterr().out
    assert "frame: local" in text
    assert main(["solve", path, "--focal-length", "100", "--frame", "grid"]) == 2
    assert "CRS" in capsys.readouterr().err


def test_cli_missing_geoid_grid_and_impossible_transformation(tmp_path, capsys):
    P, geo, C, R_enu, xy = scene(9.7, 48.3, n=10)
    etrs = np.stack(Transformer.from_crs("EPSG:4978", "EPSG:25832", always_xy=True).transform(*P.T), -1)
    path = _csv(tmp_path, xy, etrs)
    assert main(["solve", path, "--focal-length", "100", "--crs", "EPSG:25832+7837"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "gcg2016" in err.lower() and "DHHN2016" in err and "Traceback" not in err
    prj = tmp_path / "site.prj"
    prj.write_text('COMPOUNDCRS["ETRS89 / UTM 32N + site height",' + CRS("EPSG:25832").to_wkt() +
                   ',VERTCRS["Site height",VDATUM["Site levelling"],CS[vertical,1],'
                   'AXIS["gravity-related height (H)",up,LENGTHUNIT["metre",1]]]]', encoding="utf-8")
    assert main(["solve", path, "--focal-length", "100", "--crs", str(prj)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "ETRS89 / UTM 32N + site height" in err and "EPSG:4937" in err
    with pytest.raises(ResectError, match="gcg2016|GCG2016"):
        solve(points(xy, etrs), CAMERA, crs="EPSG:25832+7837", frame="grid")
