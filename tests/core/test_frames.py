"""core/geodesy.py, core/ground_frame.py and core/crs.py: CRS parsing, CRS ↔ local ENU, rotations,
heights, covariance.

Every scene is built in ECEF/geodetic coordinates here (closed-form formulas) and carried into
the CRS under test with pyproj, so each comparison is between independent computations.
"""

import struct
import warnings

import numpy as np
import pyproj
import pytest
from pyproj import CRS, Proj, Transformer
from resect.core import collinearity
from resect.core.crs import describe, label, parse_crs
from resect.core.crs_solve import attitude
from resect.core.errors import ResectError
from resect.core.geodesy import Ellipsoid, ecef_to_geodetic, enu_matrix, geodetic_to_ecef
from resect.core.ground_frame import GroundFrame
from resect.core.rotation import matrix_from_angles, matrix_from_yaw_pitch_roll, yaw_pitch_roll

WGS84 = Ellipsoid(6378137.0, 1 / 298.257223563)
CGCS2000 = Ellipsoid(6378137.0, 1 / 298.257222101)


pytestmark = pytest.mark.usefixtures("no_network")  # tests/core/conftest.py


def block(lon0, lat0, n=30, half=5000.0, h=(350.0, 450.0), ell=WGS84, seed=0):
    """n points spread ±half metres around (lon0, lat0), ellipsoidal heights in h: (lon, lat, h)."""
    rng = np.random.default_rng(seed)
    E0 = enu_matrix(lon0, lat0)
    origin = geodetic_to_ecef(lon0, lat0, 0.0, ell)
    enu = np.c_[rng.uniform(-half, half, n), rng.uniform(-half, half, n), np.zeros(n)]
    lon, lat, _ = ecef_to_geodetic(origin + enu @ E0, ell)
    return np.c_[lon, lat, rng.uniform(*h, n)]


def to_crs(geo, crs, src="EPSG:4979"):
    t = Transformer.from_crs(src, crs, always_xy=True)
    return np.stack(t.transform(*np.asarray(geo).T), -1)


# ------------------------------------------------------------------------------ parsing
def test_parse_crs_accepts_codes_wkt_proj_strings_and_prj_files(tmp_path):
    utm = CRS("EPSG:32632")
    esri = ('PROJCS["WGS_1984_UTM_Zone_32N",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",'
            '6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],'
            'PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",'
            '0.0],PARAMETER["Central_Meridian",9.0],PARAMETER["Scale_Factor",0.9996],PARAMETER['
            '"Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]')
    prj = tmp_path / "control.prj"
    prj.write_text(esri, encoding="utf-8")
    for value in (32632, "32632", "EPSG:32632", "epsg:32632", utm.to_wkt(), utm.to_wkt("WKT1_GDAL"),
                  str(prj), prj, "urn:ogc:def:crs:EPSG::32632"):
        crs = parse_crs(value)
        assert crs.is_projected and crs.to_epsg() == 32632, value
    proj_string = parse_crs("+proj=utm +zone=32 +datum=WGS84 +units=m")
    assert proj_string.is_projected and proj_string.to_epsg() == 32632
    compound = parse_crs("EPSG:32632+5773")
    assert compound.is_compound and [s.to_epsg() for s in compound.sub_crs_list] == [32632, 5773]
    assert parse_crs("WGS 84").to_epsg() == 4326  # an exact name


@pytest.mark.parametrize("value, words", [
    ("foo", ["'foo'", "not a CRS"]),  # PROJ alone would read this as Amersfoort
    ("EPSG:99999", ["EPSG:99999", "crs not found"]),
    ("+proj=nonsense", ["+proj=nonsense", "Unknown projection"]),
    ('PROJCS["x"', ['PROJCS["x"', "not a valid CRS"]),
    ("/nonexistent/control.prj", ["/nonexistent/control.prj", "cannot read"]),
    ("", ["empty"]),
])
def test_parse_crs_errors_name_the_input(value, words):
    with pytest.raises(ResectError) as err:
        parse_crs(value)
    for w in words:
        assert w in str(err.value)
    assert "\n" not in str(err.value)


def test_describe_gives_wkt2_epsg_and_name():
    d = describe(parse_crs(4547))
    assert d["epsg"] == 4547 and d["name"].startswith("CGCS2000")
    assert d["wkt"].startswith("PROJCRS[") and CRS(d["wkt"]) == CRS("EPSG:4547")
    assert describe(parse_crs("+proj=tmerc +lon_0=10 +ellps=bessel"))["epsg"] is None
    assert label(parse_crs("EPSG:32632+5773")) == "EPSG:32632+5773 (WGS 84 / UTM zone 32N + EGM96 height)"


# --------------------------------------------------------------------------- ellipsoid
def test_geodetic_ecef_round_trip_and_agreement_with_proj():
    rng = np.random.default_rng(1)
    n = 100000
    lon, lat, h = rng.uniform(-180, 180, n), rng.uniform(-90, 90, n), rng.uniform(-1000, 20000, n)
    X = geodetic_to_ecef(lon, lat, h, WGS84)
    ref = np.stack(Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True).transform(lon, lat, h), -1)
    assert np.max(np.abs(X - ref)) < 1e-8  # PROJ's forward conversion is the same closed formula
    lo, la, hh = ecef_to_geodetic(X, WGS84)
    # ECEF coordinates of 6.4e6 m carry an ulp of 0.93e-9 m: a few ulps is the float64 floor
    assert np.max(np.abs(la - lat)) * 111e3 < 1e-8
    assert np.max(np.abs((lo - lon + 180) % 360 - 180) * np.cos(np.radians(lat))) * 111e3 < 1e-8
    assert np.max(np.abs(hh - h)) < 1e-8
    assert np.max(np.abs(geodetic_to_ecef(lo, la, hh, WGS84) - X)) < 1e-8


def test_enu_matrix_is_a_rotation_with_up_along_the_normal():
    M = enu_matrix(9.7, 48.3)
    assert np.allclose(M @ M.T, np.eye(3), atol=1e-15) and np.isclose(np.linalg.det(M), 1.0)
    P0, P1 = geodetic_to_ecef(9.7, 48.3, 0.0, WGS84), geodetic_to_ecef(9.7, 48.3, 1.0, WGS84)
    assert np.allclose(M @ (P1 - P0), [0, 0, 1], atol=1e-8)  # ECEF differences: ulp 1e-9 m


# ------------------------------------------------------------------ frames and round trips
CASES = [  # crs, (lon0, lat0), source CRS of the block's coordinates for the conversion
    ("EPSG:4979", (9.7, 48.3)),
    ("EPSG:4326", (9.7, 48.3)),
    ("EPSG:4978", (9.7, 48.3)),
    ("EPSG:32632", (9.7, 48.3)),
    ("EPSG:4547", (114.4, 30.5)),  # CGCS2000 / 3-degree Gauss-Kruger CM 114E: northing first natively
    ("EPSG:2056", (7.5, 46.9)),  # Swiss oblique Mercator
    ("EPSG:2263", (-73.9, 40.7)),  # US survey feet
]


def _ground(crs, lonlat, seed=0):
    geo = block(*lonlat, seed=seed)
    if crs in ("EPSG:4979", "EPSG:4326"):
        return geo, geo
    src = "EPSG:4480" if crs == "EPSG:4547" else "EPSG:4979"  # CGCS2000 3-D for the GK zone
    if crs == "EPSG:4547":
        geo = block(*lonlat, ell=CGCS2000, seed=seed)
    return geo, to_crs(geo, crs, src)


@pytest.mark.parametrize("crs, lonlat", CASES)
def test_local_frame_round_trips(crs, lonlat):
    _, g = _ground(crs, lonlat)
    F = GroundFrame.build(crs, g)
    s = F.to_solve(g)
    back = F.from_solve(s)
    scale = 1e-5 if CRS(crs).is_geographic else 1.0  # degrees ≈ 1e-5 of a metre's worth
    tol = np.array([scale, scale, 1.0]) * 5e-9
    if crs == "EPSG:2263":
        tol = tol / 0.3048006096
    assert np.all(np.abs(back - g) < tol)
    s2 = s + np.random.default_rng(2).normal(0, 2000.0, s.shape)  # points in the air, off the block
    assert np.max(np.abs(F.to_solve(F.from_solve(s2)) - s2)) < 1e-8  # measured ≤ 5.2e-9 (EPSG:2056)
    assert np.allclose(s.mean(axis=0), 0.0, atol=1e-6)  # the origin is the control's ECEF centroid


def test_same_block_in_different_crs_gives_the_same_local_coordinates():
    geo = block(9.7, 48.3, seed=4)
    ref = GroundFrame.build("EPSG:4979", geo)
    for crs in ("EPSG:4978", "EPSG:32632", "EPSG:4326", "EPSG:32633"):
        g = geo if crs == "EPSG:4326" else to_crs(geo, crs)
        F = GroundFrame.build(crs, g)
        assert np.max(np.abs(F.to_solve(g) - ref.to_solve(geo))) < 1e-8, crs
        assert np.allclose(F.origin_ecef, ref.origin_ecef, atol=1e-8)


def test_local_axes_point_east_north_up_at_the_origin():
    geo = block(114.4, 30.5, ell=CGCS2000)
    g = to_crs(geo, "EPSG:4547", "EPSG:4480")
    F = GroundFrame.build("EPSG:4547", g)
    lon0, lat0, h0 = F.origin_geodetic
    assert np.allclose(geodetic_to_ecef(lon0, lat0, h0, CGCS2000), F.origin_ecef, atol=1e-8)
    # a point 100 m due north of the origin along the meridian: local (≈0, ≈100, −curvature)
    dlat = np.degrees(100.0 / 6.36e6)
    north = to_crs([[lon0, lat0 + dlat, h0]], "EPSG:4547", "EPSG:4480")
    e, n, u = F.to_solve(north)[0]
    assert abs(e) < 1e-6 and 99.0 < n < 101.0 and -1e-3 < u < 0
    # the easting-first reading of a northing-first CRS: the same point as lon/lat via EPSG:4490
    assert np.allclose(F.to_solve(g), GroundFrame.build("EPSG:4490", geo).to_solve(geo), atol=1e-8)


# ------------------------------------------------------------------ convergence and rotations
@pytest.mark.parametrize("crs, lon, lat", [
    ("EPSG:32632", 11.3, 48.0), ("EPSG:32632", 6.2, 48.0), ("EPSG:32632", 8.0, -30.0),
    ("EPSG:4547", 115.2, 30.5), ("EPSG:2154", 6.5, 45.0), ("EPSG:2056", 9.5, 47.2),
])
def test_meridian_convergence_and_scale_match_proj_get_factors(crs, lon, lat):
    c = CRS(crs)
    src = "EPSG:4480" if crs == "EPSG:4547" else "EPSG:4979"
    pts = to_crs(np.array([[lon, lat, 0.0], [lon + 0.01, lat, 0.0], [lon, lat + 0.01, 0.0]]), crs, src)
    F = GroundFrame.build(crs, pts)
    C = F.to_solve(pts[:1])[0]  # on the ellipsoid: the point scale factor proper
    gamma, k = F.grid_factors_at(C)
    lon_own, lat_own, h_own = F.geodetic_at(C)  # on the CRS's own datum (CH1903+ is ~100 m off WGS 84)
    assert abs(h_own) < 1e-6
    factors = Proj(c).get_factors(lon_own, lat_own)
    assert abs(np.degrees(gamma) - factors.meridian_convergence) < 1e-8
    assert abs(k - factors.meridional_scale) < 1e-9
    # and its meaning: true north, carried into the grid, has grid azimuth −γ
    n_dir = F.rotation_solve_to_grid_at(C) @ np.linalg.solve(F.rotation_solve_to_enu_at(C), [0, 1, 0])
    assert abs(np.arctan2(n_dir[0], n_dir[1]) + gamma) < 1e-12


def test_rotation_to_grid_for_geocentric_and_geographic_crs():
    geo = block(9.7, 48.3)
    ecef = to_crs(geo, "EPSG:4978")
    F = GroundFrame.build("EPSG:4978", ecef)
    C = np.array([300.0, -200.0, 3000.0])
    # geocentric: the grid axes are ECEF's, R_grid = R_ecef
    assert np.allclose(F.rotation_solve_to_grid_at(C), enu_matrix(*F.origin_geodetic[:2]).T, atol=1e-15)
    G = GroundFrame.build("EPSG:4979", geo)
    lon, lat, _ = G.geodetic_at(C)
    M = G.rotation_solve_to_enu_at(C)
    assert np.allclose(M, enu_matrix(lon, lat) @ enu_matrix(*G.origin_geodetic[:2]).T, atol=1e-15)
    assert np.allclose(G.rotation_solve_to_grid_at(C), M, atol=1e-15)  # geographic grid = ENU at C
    # ENU at C differs from ENU at the origin: the normal tilts by the arc between them, and
    # north turns about the vertical by Δλ·sin φ (the meridians converge)
    arc = np.linalg.norm(C[:2]) / 6.37e6
    assert abs(np.arccos(M[2, 2]) - arc) < 0.01 * arc
    turn = np.radians(lon - G.origin_geodetic[0]) * np.sin(np.radians(lat))
    assert abs(np.arctan2(M[0, 1], M[0, 0]) - turn) < 0.01 * abs(turn)


def test_grid_frame_rotations_undo_the_convergence():
    geo = block(11.0, 48.3)
    g = to_crs(geo, "EPSG:32632")
    F = GroundFrame.build("EPSG:32632", g, frame="grid")
    C = g.mean(axis=0) + [100.0, 50.0, 3000.0]
    gamma, _ = F.grid_factors_at(C)
    assert np.degrees(gamma) > 1.0  # 2° east of the central meridian at 48° N
    assert np.allclose(F.rotation_solve_to_grid_at(C), np.eye(3))
    Rz = F.rotation_solve_to_enu_at(C)
    # grid north, in ENU: γ clockwise of true north (east of the central meridian γ > 0)
    assert np.allclose(Rz @ [0, 1, 0], [np.sin(gamma), np.cos(gamma), 0], atol=1e-14)


def test_attitude_blocks_relate_by_the_convergence():
    geo = block(11.0, 48.3)
    F = GroundFrame.build("EPSG:32632", to_crs(geo, "EPSG:32632"))
    C = np.array([120.0, -80.0, 3000.0])
    R_enu = matrix_from_angles(np.radians([0.5, -1.0, 25.0]), "opk")
    R = F.rotation_solve_to_enu_at(C).T @ R_enu
    cov = np.diag([1e-8, 2e-8, 3e-8])
    att = attitude(F, C, R, cov)
    assert np.allclose(att["enu"]["rotation_matrix"], R_enu, atol=1e-14)
    gamma, _ = F.grid_factors_at(C)
    kappa_enu, kappa_grid = att["enu"]["angles"]["kappa"], att["grid"]["angles"]["kappa"]
    assert abs(kappa_grid - kappa_enu - np.degrees(gamma)) < 1e-3  # κ turns by γ for a near-nadir camera
    ypr = att["enu"]["yaw_pitch_roll"]
    assert abs(ypr["yaw"] - (-25.0 % 360)) < 2.0 and ypr["std"]["yaw"] > 0
    assert att["grid"]["angles"]["std"]["kappa"] == pytest.approx(np.degrees(np.sqrt(3e-8)), rel=1e-3)


# ------------------------------------------------------------------------ yaw, pitch, roll
def test_yaw_pitch_roll_conventions():
    up = np.eye(3)  # nadir image, top north: camera x→E, y→N, z→U
    assert np.allclose(yaw_pitch_roll(up), 0.0, atol=1e-15)
    top_east = np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]], dtype=float)  # camera y (top) → E, x → S
    assert np.allclose(np.degrees(yaw_pitch_roll(top_east)), [90, 0, 0], atol=1e-12)
    R = matrix_from_yaw_pitch_roll(np.radians([0.0, 30.0, 0.0]))
    assert np.allclose(R @ [0, 0, -1], [0, 0.5, -np.sqrt(3) / 2], atol=1e-15)  # line of sight tilts north
    R = matrix_from_yaw_pitch_roll(np.radians([0.0, 0.0, 10.0]))
    assert np.allclose(R @ [1, 0, 0], [np.cos(np.radians(10)), 0, -np.sin(np.radians(10))], atol=1e-15)
    rng = np.random.default_rng(5)
    a = np.c_[rng.uniform(-np.pi, np.pi, 200), rng.uniform(-1.5, 1.5, 200), rng.uniform(-np.pi, np.pi, 200)]
    assert np.allclose(yaw_pitch_roll(matrix_from_yaw_pitch_roll(a)), a, atol=1e-12)


# ------------------------------------------------------------------------ covariance
@pytest.mark.parametrize("crs, lonlat", [("EPSG:4979", (9.7, 48.3)), ("EPSG:32632", (11.0, 48.3)),
                                         ("EPSG:4547", (114.4, 30.5)), ("EPSG:4978", (9.7, 48.3))])
def test_position_covariance_matches_monte_carlo(crs, lonlat):
    _, g = _ground(crs, lonlat)
    F = GroundFrame.build(crs, g)
    C = np.array([400.0, -300.0, 3000.0])
    L = np.array([[2.0, 0, 0], [0.8, 1.5, 0], [-0.5, 0.7, 3.0]])
    cov = L @ L.T
    xyz, cov_crs = F.position_to_crs(C, cov)
    rng = np.random.default_rng(6)
    samples = F.from_solve(C + rng.standard_normal((200000, 3)) @ L.T)
    mc = np.cov(samples.T)
    assert np.allclose(samples.mean(axis=0), xyz, rtol=0, atol=0.02 * np.sqrt(np.diag(cov_crs)).max())
    s = np.sqrt(np.diag(cov_crs))
    assert np.max(np.abs(mc - cov_crs) / np.outer(s, s)) < 0.015  # MC standard error ≈ 0.3 %
    # the local → CRS map is a rotation + scale at this level: the trace in metres is kept
    if crs in ("EPSG:4978",):
        assert np.isclose(np.trace(cov_crs), np.trace(cov), rtol=1e-9)


# ------------------------------------------------------------------------------ heights
def test_two_dimensional_map_grid_in_feet_has_heights_in_feet():
    geo = block(-73.9, 40.7, h=(100.0, 100.0))
    g = to_crs(np.c_[geo[:, :2], np.zeros(len(geo))], "EPSG:2263")
    g[:, 2] = 1000.0  # US survey feet, like the map grid's axes
    F = GroundFrame.build("EPSG:2263", g)
    assert np.allclose(F.to_geodetic(g)[2], 1000.0 * 1200 / 3937, atol=1e-9)
    assert np.allclose(F.from_solve(F.to_solve(g)), g, atol=1e-8)
    assert F.axis_units == ("US survey foot", "US survey foot", "US survey foot")
    assert "foot" in dict(F.notes)["crs_heights_ellipsoidal"]


def test_two_dimensional_crs_notes_ellipsoidal_heights():
    geo = block(9.7, 48.3)
    for crs, g, expect in (("EPSG:4326", geo, True), ("EPSG:32632", to_crs(geo, "EPSG:32632"), True),
                           ("EPSG:4979", geo, False), ("EPSG:4978", to_crs(geo, "EPSG:4978"), False)):
        F = GroundFrame.build(crs, g)
        codes = [c for c, _ in F.notes]
        assert ("crs_heights_ellipsoidal" in codes) == expect, crs
        assert F.heights == ("assumed ellipsoidal" if expect else
                             "geocentric" if crs == "EPSG:4978" else "ellipsoidal")


@pytest.mark.parametrize("crs, grid", [("EPSG:25832+7837", "gcg2016"), ("EPSG:4326+3855", "egm08")])
def test_missing_geoid_grid_fails_naming_the_grid(crs, grid):
    lonlat = block(9.7, 48.3)
    g = lonlat if crs.startswith("EPSG:4326") else to_crs(lonlat, "EPSG:25832")
    with pytest.raises(ResectError) as err:
        GroundFrame.build(crs, g)
    msg = str(err.value)
    assert grid in msg.lower() and "grid" in msg and err.value.code == "crs_grid_missing"
    assert label(parse_crs(crs)) in msg


def test_unknown_vertical_datum_fails_naming_both_crs():
    wkt = ('COMPOUNDCRS["UTM 32N + site height",' + CRS("EPSG:32632").to_wkt() + ','
           'VERTCRS["Site height",VDATUM["Site levelling datum"],CS[vertical,1],'
           'AXIS["gravity-related height (H)",up,LENGTHUNIT["metre",1]]]]')
    g = to_crs(block(9.7, 48.3), "EPSG:32632")
    with pytest.raises(ResectError) as err:
        GroundFrame.build(wkt, g)
    msg = str(err.value)
    assert "UTM 32N + site height" in msg and "EPSG:4979" in msg and err.value.code == "crs_transform"
    assert "ellipsoidal" in msg
    # the Chinese national height datum: PROJ only has a ballpark for it, which must not be used
    gk = to_crs(block(114.4, 30.5, ell=CGCS2000), "EPSG:4547", "EPSG:4480")
    with pytest.raises(ResectError) as err:
        GroundFrame.build("EPSG:4547+5737", gk)
    assert "EPSG:4547+5737" in str(err.value) and "EPSG:4480" in str(err.value)


def test_impossible_transformations_fail_naming_the_crs():
    eng = ('ENGCRS["Site grid",EDATUM["Site datum"],CS[Cartesian,2],AXIS["x",east,ORDER[1],'
           'LENGTHUNIT["metre",1]],AXIS["y",north,ORDER[2],LENGTHUNIT["metre",1]]]')
    with pytest.raises(ResectError, match="Site grid"):
        GroundFrame.build(eng, np.zeros((3, 3)))
    g = to_crs(block(9.7, 48.3), "EPSG:32632")
    g[4, 0] = 1e12  # far outside any projection's domain
    with pytest.raises(ResectError) as err:
        GroundFrame.build("EPSG:32632", g, ids=[f"P{k}" for k in range(len(g))])
    assert err.value.point == "P4" and "EPSG:32632" in str(err.value)
    mars = GroundFrame.build("IAU_2015:49900", block(10.0, 20.0, ell=Ellipsoid(3396190.0, 0.0)))
    assert mars.position_wgs84([0.0, 0.0, 100.0]) is None
    assert "crs_no_wgs84" in [c for c, _ in mars.notes]


def test_geoid_grid_is_applied_when_present(tmp_path):
    """A grid PROJ finds is used: a constant 47.25 m 'EGM2008' (GTX, under its old PROJ name)."""
    rows, cols = 181, 361
    header = struct.pack(">4d2i", -90.0, -180.0, 1.0, 1.0, rows, cols)
    (tmp_path / "egm08_25.gtx").write_bytes(header + np.full((rows, cols), 47.25, ">f4").tobytes())
    before = pyproj.datadir.get_data_dir()
    pyproj.datadir.append_data_dir(str(tmp_path))
    try:
        geo = block(9.7, 48.3)
        F = GroundFrame.build("EPSG:4326+3855", geo)
        lon, lat, h = F.to_geodetic(geo)
        assert np.allclose(h, geo[:, 2] + 47.25, atol=1e-6)
        assert F.heights == "geoid" and "crs_heights_geoid" in [c for c, _ in F.notes]
        back = F.from_solve(F.to_solve(geo))
        assert np.max(np.abs(back[:, 2] - geo[:, 2])) < 1e-8
    finally:
        pyproj.datadir.set_data_dir(before)


def test_grid_frame_needs_a_metric_map_grid():
    geo = block(-73.9, 40.7)
    with pytest.raises(ResectError, match="geographic"):
        GroundFrame.build("EPSG:4979", geo, frame="grid")
    with pytest.raises(ResectError, match="foot"):
        GroundFrame.build("EPSG:2263", to_crs(geo, "EPSG:2263"), frame="grid")
    with pytest.raises(ResectError, match="frame"):
        GroundFrame.build("EPSG:4979", geo, frame="map")


# ------------------------------------------------------------------ the grid approximation
def _ecef_scene(lon0, lat0, seed=3, n=40, half=5000.0, height=3000.0):
    """Control over a 2·half block and a camera `height` m above it, generated in ECEF."""
    geo = block(lon0, lat0, n=n, half=half, seed=seed)
    P = geodetic_to_ecef(*geo.T, WGS84)
    lonc, latc = lon0 + 0.003, lat0 - 0.002
    C = geodetic_to_ecef(lonc, latc, 400.0 + height, WGS84)
    R_enu = matrix_from_angles(np.radians([1.0, -2.0, 30.0]), "opk")
    R = enu_matrix(lonc, latc).T @ R_enu
    f = 100.0
    xy, depth = collinearity.project(R, C, P, f)
    assert np.all(depth < 0)
    return P, C, R, R_enu, xy, f


@pytest.mark.parametrize("lon0", [9.0, 11.5])  # on and 1.7° off UTM 32's central meridian
def test_grid_approximation_error_predicts_the_grid_solution(lon0):
    P, C, R, R_enu, xy, f = _ecef_scene(lon0, 48.3)
    t = Transformer.from_crs("EPSG:4978", "EPSG:32632", always_xy=True)
    utm, C_utm = np.stack(t.transform(*P.T), -1), np.array(t.transform(*C))
    F = GroundFrame.build("EPSG:32632", utm, frame="grid")
    R_grid = F.rotation_enu_to_grid_at(C_utm) @ R_enu  # the attitude the grid should report
    o = utm.mean(axis=0)
    adj = collinearity.adjust(xy, utm - o, f, R_grid, C_utm - o)
    assert adj.converged
    miss = adj.position + o - C_utm
    dR = adj.rotation @ R_grid.T
    dtheta = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]]) / 2
    ga = F.grid_approximation_error(utm, adj.position + o, adj.rotation)
    assert np.linalg.norm(miss) > 0.5  # metres: the approximation is real at this size
    assert np.max(np.abs(ga.centre_shift - miss)) < 0.01 * np.linalg.norm(miss) + 1e-3
    assert np.max(np.abs(ga.rotation_shift - dtheta)) < 0.01 * np.linalg.norm(dtheta) + 1e-7
    assert 2.0 < ga.max_deformation < 10.0
    # the local frame has no such error: its solution from the same data is exact
    L = GroundFrame.build("EPSG:32632", utm)
    C_loc = L.to_solve(C_utm[None])[0]
    R_loc = L.rotation_solve_to_enu_at(C_loc).T @ R_enu
    adj2 = collinearity.adjust(xy, L.to_solve(utm), f, R_loc, C_loc)
    assert np.max(np.abs(adj2.position - C_loc)) < 1e-5


def test_curvature_drop_appears_in_the_deformation():
    """A flat block on the central meridian: grid heights do not drop, the earth does, s²/2R."""
    geo = block(9.0, 48.3, n=60, h=(400.0, 400.0))
    utm = to_crs(geo, "EPSG:32632")
    F = GroundFrame.build("EPSG:32632", utm, frame="grid")
    C = F.from_local(np.array([[0.0, 0.0, 3000.0]]))[0]
    ga = F.grid_approximation_error(utm, C, np.eye(3))  # R = I: a nadir camera, top to grid north
    loc = F.to_local(utm)
    s = np.hypot(loc[:, 0], loc[:, 1])
    lat = np.radians(48.3)
    e2 = WGS84.e2
    R_gauss = WGS84.a * np.sqrt(1 - e2) / (1 - e2 * np.sin(lat) ** 2)
    assert np.allclose(ga.deformation[:, 2], s**2 / (2 * R_gauss), rtol=0.02, atol=0.01)
    far = np.argmax(s)
    assert s[far] > 4000 and ga.deformation[far, 2] > 1.2  # ~2 m at 5 km


def test_geocentric_grid_frame_is_exact():
    P, C, R, _, _, _ = _ecef_scene(9.7, 48.3)
    F = GroundFrame.build("EPSG:4978", P, frame="grid")
    ga = F.grid_approximation_error(P, C, R)
    assert ga.max_deformation < 1e-6 and np.max(np.abs(ga.centre_shift)) < 1e-6
    assert not ga.exceeds(np.eye(6) * 1e-6)


def test_grid_approximation_exceeds_compares_with_sigma():
    P, C, R, R_enu, xy, f = _ecef_scene(11.5, 48.3)
    t = Transformer.from_crs("EPSG:4978", "EPSG:32632", always_xy=True)
    utm, C_utm = np.stack(t.transform(*P.T), -1), np.array(t.transform(*C))
    F = GroundFrame.build("EPSG:32632", utm, frame="grid")
    ga = F.grid_approximation_error(utm, C_utm, F.rotation_enu_to_grid_at(C_utm) @ R_enu)
    big = np.max(np.abs(ga.centre_shift))
    assert ga.exceeds(np.diag([(big / 2) ** 2] * 3 + [1.0] * 3))
    assert not ga.exceeds(np.diag([(big * 2) ** 2] * 3 + [1.0] * 3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert ga.to_dict()["max_deformation"] == pytest.approx(ga.max_deformation)
