"""Monoplotting on a DEM (resect.core.monoplot, terrain, raycast, dem) and the footprint.

A synthetic world built here: an analytic terrain (a hill on a slope, a ridge), sampled on a
2 m grid as the DEM, and an oblique camera.  The expected intersections come from this file's
own ray caster — small steps along each ray on the *analytic* surface, then bisection — so
the DEM's pixel-centre convention, the march and the frames are all checked against geometry
written independently here.
"""

import warnings

import numpy as np
import pytest
from pyproj import CRS, Transformer
from pyproj.transformer import TransformerGroup
from resect.core.camera import Camera, Distortion
from resect.core.dem import DEM
from resect.core.errors import ResectError
from resect.core.footprint import border_pixels, footprint, to_geojson
from resect.core.monoplot import intersect, terrain_for
from resect.core.pose import Pose
from resect.core.projection import project, ray
from resect.core.rotation import angles_from_matrix, rot_x, rot_z

CAM = Camera(6.0, pixel_size=(0.005, 0.005), width=960, height=640,
             distortion=Distortion(k1=-2.5e-3, k2=4e-6, p1=2e-5, p2=-3e-5))
X0, Y0, CELL, N = 500000.0, 5001200.0, 2.0, 600  # the DEM's upper-left corner, 2 m posts, 600 × 600


def terrain(X, Y):
    """The analytic ground: a 150 m hill, a ridge, a gentle slope."""
    hill = 150 * np.exp(-((X - 500600) ** 2 + (Y - 5000700) ** 2) / (2 * 140.0**2))
    ridge = 40 * np.exp(-((X - 500250) ** 2) / (2 * 30.0**2)) / (1 + np.exp(-(Y - 5000300) / 20.0))
    return 200 + 0.05 * (X - X0) + hill + ridge


def make_dem(crs="EPSG:32632", sigma=0.0, hole=False):
    jj, ii = np.meshgrid(np.arange(N), np.arange(N))
    Z = terrain(X0 + (jj + 0.5) * CELL, Y0 - (ii + 0.5) * CELL)
    if hole:
        Z[250:300, 250:300] = np.nan
    return DEM.from_array(Z, (X0, CELL, 0.0, Y0, 0.0, -CELL), crs=crs, sigma=sigma)


def report(R, C, crs="EPSG:32632", frame="grid", cov=None):
    ang = np.degrees(angles_from_matrix(R, "pok"))
    rep = {"resect_version": "0", "method": "collinearity", "converged": True, "iterations": 3,
           "n_points": 6, "n_used": 6, "position": list(map(float, C)), "rotation_matrix": R.tolist(),
           "angles": {"convention": "pok", "unit": "deg",
                      **dict(zip(("phi", "omega", "kappa"), map(float, ang)))},
           "camera": CAM.to_dict(), "parameters": ["Xs", "Ys", "Zs", "phi", "omega", "kappa"]}
    if cov is not None:
        rep["covariance"] = np.asarray(cov).tolist()
    if crs is not None:
        rep["crs"] = {"wkt": CRS(crs).to_wkt(), "epsg": None, "name": "test"}
        rep["frame"] = frame
    return rep


# the camera 50 m south of the DEM, 500 m above the plain, looking north 26° below the horizon
# (±15° across the frame): the hill's crest, the ground it hides, the ground past its top
C_OBL = np.array([500600.0, 4999950.0, 700.0])
R_OBL = rot_z(0.05) @ rot_x(np.radians(64))


def brown(xy):
    d = CAM.distortion
    r2 = (xy**2).sum(1)
    rad = d.k1 * r2 + d.k2 * r2**2
    x, y = xy[:, 0], xy[:, 1]
    return np.column_stack([x + x * rad + d.p1 * (r2 + 2 * x * x) + 2 * d.p2 * x * y,
                            y + y * rad + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * y * y)])


def my_rays(px, R=R_OBL):
    xy = np.column_stack([(px[:, 0] - CAM.width / 2) * 0.005, (CAM.height / 2 - px[:, 1]) * 0.005])
    v = np.column_stack([brown(xy), np.full(len(px), -CAM.focal_length)])
    d = v @ R.T
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def my_cast(C, d, step=0.5, t_max=3000.0):
    """The test's ray caster: steps of ``step`` m on the analytic ground, then bisection.
    NaN for rays that find no ground within t_max or leave the DEM's square first."""
    n = len(d)
    t_hit = np.full(n, np.nan)
    lo = np.zeros(n)
    todo = np.arange(n)
    for k in range(1, int(t_max / step) + 1):
        t = k * step
        P = C + t * d[todo]
        inside = (P[:, 0] >= X0) & (P[:, 0] <= X0 + N * CELL) & (P[:, 1] <= Y0) & (P[:, 1] >= Y0 - N * CELL)
        below = inside & (P[:, 2] <= terrain(P[:, 0], P[:, 1]))
        if below.any():
            sel = todo[below]
            a, b = lo[sel], np.full(sel.size, t)
            for _ in range(60):
                m = 0.5 * (a + b)
                Q = C + m[:, None] * d[sel]
                under = Q[:, 2] <= terrain(Q[:, 0], Q[:, 1])
                b = np.where(under, m, b)
                a = np.where(under, a, m)
            t_hit[sel] = 0.5 * (a + b)
        lo[todo] = t
        todo = todo[~below]
        if not todo.size:
            break
    return t_hit


@pytest.fixture(scope="module")
def dem():
    return make_dem()


@pytest.fixture(scope="module")
def world(dem):
    rep = report(R_OBL, C_OBL, cov=np.diag([0.05, 0.05, 0.08, 2e-4, 2e-4, 3e-4]) ** 2)
    return rep, terrain_for(rep, dem)


def grid_pixels(nc=40, nr=30, margin=1.0):
    c, r = np.meshgrid(np.linspace(margin, CAM.width - margin, nc),
                       np.linspace(margin, CAM.height - margin, nr))
    return np.column_stack([c.ravel(), r.ravel()])


# ---------------------------------------------------------------------------- accuracy
def test_monoplot_matches_the_tests_own_intersection(world):
    rep, ter = world
    px = grid_pixels()
    g = intersect(rep, px, ter)
    t = my_cast(C_OBL, my_rays(px))
    mine = C_OBL + t[:, None] * my_rays(px)
    hit = np.isfinite(t)
    assert hit.sum() > 800 and (~hit).sum() > 50  # the top rows look past the DEM
    assert (g.status[hit] == "ok").all()
    err = np.linalg.norm(g.xyz[hit] - mine[hit], axis=1)
    assert err.max() < 0.3 and np.median(err) < 0.03
    assert np.abs(g.distance[hit] - t[hit]).max() < 0.3
    # every hit lies on the DEM's own surface and projects back to its pixel
    assert np.abs(ter.dem.sample_map(g.xyz[hit, 0], g.xyz[hit, 1]) - g.xyz[hit, 2]).max() < 1e-6
    back = project(rep, g.xyz[hit])
    assert np.abs(back.pixels - px[hit]).max() < 1e-4


def test_occlusion_the_first_intersection_wins(world):
    """Rays over the hill's crest meet its front, not the ground behind it."""
    rep, ter = world
    col = np.full(200, CAM.width / 2)
    rows = np.linspace(150, 400, 200)
    px = np.column_stack([col, rows])
    g = intersect(rep, px, ter)
    t = my_cast(C_OBL, my_rays(px), step=0.25)
    ok = np.isfinite(t)
    assert np.abs(g.distance[ok] - t[ok]).max() < 0.3
    # along the column the hit jumps from the hill's flank to the far side: a hidden zone
    y = g.xyz[ok, 1]
    assert np.max(np.diff(y[::-1])) > 50


def test_statuses_for_rays_that_miss(dem):
    rep = report(rot_z(0.05) @ rot_x(np.radians(85)), C_OBL)  # the top rows see the sky
    g = intersect(rep, [[480.0, 5.0], [np.nan, 3.0]], dem)
    assert g.status.tolist() == ["above_horizon", "invalid"]
    assert np.isnan(g.xyz).all()
    # looking away from the DEM (south), down: the ground it would meet is off the DEM
    away = report(rot_z(np.pi) @ rot_x(np.radians(60)), C_OBL)
    assert set(intersect(away, grid_pixels(5, 5), dem).status) == {"off_dem"}
    # a camera under the ground
    under = report(R_OBL, [500600.0, 5000700.0, 300.0])
    assert set(intersect(under, grid_pixels(3, 3), dem).status) == {"below_dem"}


def test_a_no_data_hole_stops_the_rays_that_go_into_it():
    holed = make_dem(hole=True)
    rep = report(R_OBL, C_OBL)
    # aim at the hole's centre (cells 250–300 → X 500500–500600, Y 5000600–5000700)
    target = np.array([[500550.0, 5000650.0, terrain(500550.0, 5000650.0)]])
    px = project(rep, target).pixels
    g = intersect(rep, px, holed)
    assert g.status.tolist() == ["no_data"]
    ok = intersect(rep, px, make_dem())
    assert ok.status.tolist() == ["ok"]


def test_the_engines_agree(world):
    """numpy and the compiled engine (march, chords, refinement, σ) give the same answers."""
    rep, ter = world
    px = grid_pixels(30, 20)
    rays = ray(rep, px)
    from resect.core import raycast

    a = ter.cast(rays.origin, rays.directions)
    ter_np = terrain_for(rep, ter.dem, engine="numpy")
    b = ter_np.cast(rays.origin, rays.directions)
    try:
        import numba  # noqa: F401
    except ImportError:
        with pytest.raises(ResectError, match="numba"):
            raycast.march(ter.dem, np.zeros((1, 2, 3)), engine="numba")
        return
    ter_nb = terrain_for(rep, ter.dem, engine="numba")
    c = ter_nb.cast(rays.origin, rays.directions)
    for x, y in ((a, b), (b, c)):
        assert np.array_equal(x[2], y[2])
        assert np.allclose(x[0], y[0], equal_nan=True, atol=1e-6)
    # the whole of intersect, σ included, in the frame with curvature too
    local = dict(_local_world(), covariance=rep["covariance"])
    for pose in (rep, local):
        p = intersect(pose, px, ter.dem, engine="numpy")
        q = intersect(pose, px, ter.dem, engine="numba")
        assert np.array_equal(p.status, q.status)
        assert np.nanmax(np.abs(p.xyz - q.xyz)) < 1e-4
        assert np.nanmax(np.abs(p.sigma - q.sigma) / p.sigma) < 1e-6


# ---------------------------------------------------------------------------- precision
def test_sigma_matches_a_monte_carlo_of_the_pose(dem):
    """Poses drawn from the covariance, intersected anew: the spread of the hits is what
    the first-order propagation predicts."""
    rng = np.random.default_rng(7)
    A = rng.normal(size=(6, 6))
    cov = A @ A.T
    s = np.array([0.3, 0.3, 0.3, 5e-4, 5e-4, 5e-4])
    cov = cov / np.outer(np.sqrt(np.diag(cov)), np.sqrt(np.diag(cov))) * np.outer(s, s)
    rep = report(R_OBL, C_OBL)
    base = Pose.of(rep).with_covariance(cov)
    px = np.array([[300.0, 500.0], [480.0, 600.0], [700.0, 450.0], [100.0, 620.0]])
    g = intersect(base, px, dem)
    assert (g.status == "ok").all()
    from resect.core.rotation import small_rotation

    draws = rng.multivariate_normal(np.zeros(6), cov, 400)
    hits = []
    for dx in draws:
        p = Pose(CAM, base.position + dx[:3], small_rotation(dx[3:]) @ base.rotation, cov, "grid",
                 base.ground_frame)
        hits.append(intersect(p, px, dem, with_sigma=False).xyz)
    hits = np.array(hits)
    emp = np.array([np.cov(hits[:, k].T) for k in range(len(px))])
    ratio = np.sqrt(np.diagonal(emp, axis1=1, axis2=2)) / g.sigma
    assert np.all((ratio > 0.8) & (ratio < 1.25)), ratio


def test_the_dem_accuracy_enters_along_the_ray(world):
    rep, ter = world
    px = np.array([[480.0, 500.0]])
    zero = Pose.of(rep).with_covariance(np.zeros((6, 6)))
    g = intersect(zero, px, make_dem(sigma=0.5))
    d = ray(rep, px).directions[0]
    # a level surface moved up by 0.5 m moves the hit by 0.5/|d_z|·(slope term) along the ray;
    # here: the shift of the hit for DEMs raised and lowered by 0.5 m, measured
    up = intersect(zero, px, DEM.from_array(ter.dem.heights + 0.5, ter.dem.geotransform, ter.dem.crs))
    shift = up.xyz[0] - g.xyz[0]
    assert np.allclose(shift / np.linalg.norm(shift), -d, atol=2e-2)  # back along the ray
    assert np.allclose(np.sqrt(np.diag(g.covariance[0])), np.abs(shift), rtol=0.05)
    assert intersect(zero, px, ter).sigma.max() == 0.0


# ---------------------------------------------------------------------------- frames, CRSs, heights
def _local_world():
    rep = report(R_OBL, C_OBL, frame="local")
    rep["enu_origin"] = {"lat": 45.15, "lon": 9.0, "h": 250.0}
    return rep


def test_local_frame_hits_lie_on_the_exact_ray_and_the_dem(dem):
    """In the solve's ENU frame the earth curves under the map grid (about 8 cm at 1 km):
    the hits still lie on the straight ray of W, on the DEM, and project back to their pixels."""
    rep = _local_world()
    ter = terrain_for(rep, dem)
    assert not ter.affine and ter.lattice_error < 2e-4
    px = grid_pixels(25, 20)
    g = intersect(rep, px, ter)
    ok = g.ok
    assert ok.sum() > 300
    pose = ter.pose
    W = pose.to_work(g.xyz[ok])  # exact (PROJ), not the lattice
    d = ray(pose, px[ok]).directions
    off = np.linalg.norm(np.cross(W - pose.position, d), axis=1)
    assert off.max() < 2e-3
    assert np.abs(dem.sample_map(g.xyz[ok, 0], g.xyz[ok, 1]) - g.xyz[ok, 2]).max() < 1e-6
    assert np.abs(project(rep, g.xyz[ok]).pixels - px[ok]).max() < 0.01
    # the grid frame's answer differs by the curvature the local frame accounts for
    flat = intersect(report(R_OBL, C_OBL), px[ok], dem)
    sep = np.linalg.norm(flat.xyz - g.xyz[ok], axis=1)
    assert 0.01 < np.median(sep) < 5.0


def test_a_dem_in_another_crs_gives_the_same_ground():
    """The same terrain posted on a geographic grid (EPSG:4326): the hits agree with the UTM
    DEM's to the two grids' bilinear differences."""
    to_ll = Transformer.from_crs("EPSG:32632", "EPSG:4326", always_xy=True)
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    lon0, lat1 = to_ll.transform(X0 - 50, Y0 + 50)
    lon1, lat0 = to_ll.transform(X0 + N * CELL + 50, Y0 - N * CELL - 50)
    step = 2.0e-5  # about 1.6 m × 2.2 m
    lons = lon0 + (np.arange(int((lon1 - lon0) / step)) + 0.5) * step
    lats = lat1 - (np.arange(int((lat1 - lat0) / step)) + 0.5) * step
    LO, LA = np.meshgrid(lons, lats)
    ux, uy = to_utm.transform(LO, LA)
    geo = DEM.from_array(terrain(ux, uy), (lon0, step, 0.0, lat1, 0.0, -step), crs="EPSG:4326")
    rep = report(R_OBL, C_OBL, frame="local")
    px = grid_pixels(20, 15)
    a = intersect(rep, px, make_dem())
    b = intersect(rep, px, geo)
    both = a.ok & b.ok
    assert both.sum() > 150 and (a.ok == b.ok).mean() > 0.97
    assert np.median(np.linalg.norm(a.xyz[both] - b.xyz[both], axis=1)) < 0.1
    assert any(code == "dem_horizontal" for code, _ in terrain_for(rep, geo).notes)


def test_dem_heights_above_the_geoid_are_converted(no_network):
    """A DEM stating EGM96 heights (compound CRS) is converted to the control's ellipsoidal
    heights through PROJ: the same ground as the ellipsoidal DEM; without the geoid grid, a
    one-line refusal that names it."""
    ell = make_dem()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pyproj: the best transformation's grid is missing
        group = TransformerGroup(CRS("EPSG:32632+5773"), CRS("EPSG:32632").to_3d(), always_xy=True,
                                 allow_ballpark=False)
    rep = report(R_OBL, C_OBL, frame="local")
    usable = [t for t in group.transformers if "ballpark" not in t.description.lower()]
    if not usable:
        with pytest.raises(ResectError, match="egm96|grid|PROJ"):
            terrain_for(rep, DEM.from_array(ell.heights, ell.geotransform, crs="EPSG:32632+5773"))
        return
    tr = usable[0]
    jj, ii = np.meshgrid(np.arange(N), np.arange(N))
    x, y = X0 + (jj + 0.5) * CELL, Y0 - (ii + 0.5) * CELL
    _, _, H = tr.transform(x, y, ell.heights.astype(float), direction="INVERSE")  # h → H = h − N
    geoid = DEM.from_array(H, ell.geotransform, crs="EPSG:32632+5773")
    px = grid_pixels(20, 15)
    a = intersect(rep, px, ell)
    b = intersect(rep, px, geoid)
    assert (a.status == b.status).all()
    assert np.abs(a.xyz[a.ok] - b.xyz[a.ok]).max() < 0.02
    assert np.ptp(ell.heights - geoid.heights) < 5 and np.mean(ell.heights - geoid.heights) > 10
    assert any(code == "dem_heights_converted" for code, _ in terrain_for(rep, geoid).notes)


def test_a_2d_dem_crs_is_said_to_be_taken_in_the_controls_heights(dem):
    notes = terrain_for(report(R_OBL, C_OBL, frame="local"), dem).notes
    assert any(code == "dem_heights_assumed" for code, _ in notes)


# ---------------------------------------------------------------------------- footprint
def test_footprint_on_the_dem_matches_the_tests_intersections(world, dem):
    rep = report(R_OBL, [500600.0, 4999950.0, 700.0], cov=None)
    rep["rotation_matrix"] = (rot_z(0.05) @ rot_x(np.radians(40))).tolist()
    R = np.array(rep["rotation_matrix"])
    fp = footprint(rep, dem, samples=8)
    px = border_pixels(CAM.width, CAM.height, 8)
    assert np.array_equal(fp.pixels, px) and (fp.kinds == "ground").all()
    d = my_rays(px, R)
    t = my_cast(np.array(rep["position"]), d)
    mine = np.array(rep["position"]) + t[:, None] * d
    assert np.linalg.norm(fp.polygon - mine, axis=1).max() < 1.0
    assert np.allclose(fp.camera, rep["position"])
    gj = to_geojson(fp)
    assert gj["crs"]["properties"]["name"] == "urn:ogc:def:crs:EPSG::32632"
    ring = np.array(gj["features"][0]["geometry"]["coordinates"][0])
    assert np.array_equal(ring[0], ring[-1]) and len(ring) == len(px) + 1
    x, y = ring[:, 0], ring[:, 1]
    assert np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]) > 0  # counter-clockwise


def test_footprint_cut_at_the_dem_edge_and_on_a_level_surface(dem):
    rep = report(R_OBL, C_OBL)
    fp = footprint(rep, dem, samples=6)
    assert "dem_edge" in set(fp.kinds) and "ground" in set(fp.kinds)
    edge = fp.polygon[fp.kinds == "dem_edge"]
    on_border = np.minimum.reduce([np.abs(edge[:, 0] - X0), np.abs(edge[:, 0] - X0 - N * CELL),
                                   np.abs(edge[:, 1] - Y0), np.abs(edge[:, 1] - Y0 + N * CELL)])
    assert on_border.max() < 2 * CELL
    # without a DEM: the plane Z = 250 (grid frame), rays above the horizon cut at max_distance
    lvl = footprint(rep, None, height=250.0, samples=6, max_distance=2000.0)
    assert np.allclose(lvl.polygon[:, 2], 250.0)
    g = lvl.kinds == "ground"
    d = my_rays(lvl.pixels[g])
    t = (250.0 - C_OBL[2]) / d[:, 2]
    assert np.abs(lvl.polygon[g] - (C_OBL + t[:, None] * d)).max() < 1e-6
    assert (lvl.kinds == "cut").any()


def test_footprint_level_surface_in_the_local_frame():
    """The level surface of a map CRS curves below the ENU plane; the vertices keep Z = h."""
    rep = _local_world()
    rep["rotation_matrix"] = (rot_z(0.05) @ rot_x(np.radians(40))).tolist()
    fp = footprint(rep, None, height=250.0, samples=4)
    assert (fp.kinds == "ground").all()
    assert np.abs(fp.polygon[:, 2] - 250.0).max() < 1e-3
    pose = Pose.of(rep)
    d = ray(pose, fp.pixels).directions
    W = pose.to_work(fp.polygon)
    assert np.linalg.norm(np.cross(W - pose.position, d), axis=1).max() < 1e-3
    # the default height is the control's mean, from the report's ENU origin
    assert abs(footprint(rep, None, samples=2).polygon[0, 2] - 250.0) < 1e-3


def test_footprint_needs_a_height_without_dem():
    rep = report(R_OBL, C_OBL, crs=None)
    with pytest.raises(ResectError, match="height"):
        footprint(rep)


def test_height_at_map_coordinates(dem):
    """The DEM's height under control-CRS coordinates (what a click on the map asks for), in
    the control's height system."""
    ter = terrain_for(report(R_OBL, C_OBL), dem)
    X = np.array([500301.0, 500650.5, 499000.0])
    Y = np.array([5000401.0, 5000800.25, 5000500.0])
    z = ter.height_at(X, Y)
    assert np.abs(z[:2] - terrain(X[:2], Y[:2])).max() < 0.05 and np.isnan(z[2])


@pytest.mark.parametrize("crs", ["EPSG:32632", "EPSG:4326"])
def test_heights_before_any_pose(dem, crs):
    """terrain.for_heights: the DEM's heights under coordinates of a CRS with no pose yet (the
    first map click), on the analytic surface the DEM samples; in degrees too."""
    from resect.core.terrain import for_heights

    X = np.array([500301.0, 500650.5, 499000.0])
    Y = np.array([5000401.0, 5000800.25, 5000500.0])
    if crs == "EPSG:4326":
        X, Y = Transformer.from_crs("EPSG:32632", crs, always_xy=True).transform(X, Y)
    wkt = CRS(crs).to_wkt()
    z = for_heights(dem, wkt, X[0], Y[0]).height_at(X, Y)
    want = terrain(np.array([500301.0, 500650.5]), np.array([5000401.0, 5000800.25]))
    assert np.abs(z[:2] - want).max() < 0.05
    assert np.isnan(z[2])
    assert for_heights(dem, wkt, X[0], Y[0]).pose.camera is None
