"""The compiled ray engine against the numpy engine (the tested reference) where it takes its
shortcuts: the march starting below the mipmap's top, Φ stopping on its contraction bound, σ
from the cast's own gradient — on steep, rough terrain, with grazing rays, in a frame where the
earth curves under the DEM's grid."""

import numpy as np
import pytest
from pyproj import CRS
from resect.core import raycast
from resect.core.camera import Camera
from resect.core.dem import DEM
from resect.core.monoplot import intersect, terrain_for
from resect.core.rotation import angles_from_matrix, rot_x, rot_z

pytest.importorskip("numba")

X0, Y0 = 690000.0, 5342000.0
CAM = Camera(8.0, pixel_size=(0.005, 0.005), width=800, height=600)


def steep(n, cell):
    """Cliffs and ridges: slopes past 70°, a 1 m roughness at 3–5 m wavelengths."""
    j = np.arange(n) * cell
    i = j[:, None]
    return (300 + 250 * np.tanh((j - 0.5 * n * cell) / 40.0) * np.cos(i / 90.0)
            + 60 * np.sin(j / 23.0) * np.cos(i / 31.0) + np.sin(j / 3.1) * np.cos(i / 4.7)).astype(np.float32)


@pytest.fixture(scope="module")
def dem():
    return DEM.from_array(steep(801, 2.5), (X0, 2.5, 0, Y0, 0, -2.5), crs="EPSG:32632", sigma=0.5)


def _report(C, R, frame):
    ang = np.degrees(angles_from_matrix(R, "pok"))
    rep = {"resect_version": "0", "method": "collinearity", "converged": True, "iterations": 3,
           "n_points": 6, "n_used": 6, "position": list(map(float, C)), "rotation_matrix": R.tolist(),
           "angles": {"convention": "pok", "unit": "deg",
                      **dict(zip(("phi", "omega", "kappa"), map(float, ang)))},
           "camera": CAM.to_dict(), "parameters": ["Xs", "Ys", "Zs", "phi", "omega", "kappa"],
           "crs": {"wkt": CRS("EPSG:32632").to_wkt(), "epsg": 32632, "name": "UTM 32N"}, "frame": frame,
           "covariance": (np.diag([0.05, 0.05, 0.08, 2e-4, 2e-4, 3e-4]) ** 2).tolist()}
    if frame == "local":
        rep["enu_origin"] = {"lat": 48.2, "lon": 11.57, "h": 450.0}
    return rep


def test_the_march_from_any_start_level_is_the_numpy_march(dem):
    """Segments short and long, steep and grazing (a ray skimming the ridges), several chords a
    ray: the compiled march (which starts at the level the segment's length asks for) finds the
    numpy march's event, on the same segment, at the same parameter."""
    rng = np.random.default_rng(5)
    n = 4000
    nx, ny = dem.nodes
    p0 = np.column_stack([rng.uniform(-50, nx + 50, n), rng.uniform(-50, ny + 50, n),
                          rng.uniform(250, 700, n)])
    length = np.exp(rng.uniform(np.log(0.5), np.log(1500), n))
    ang = rng.uniform(0, 2 * np.pi, n)
    dz = np.where(rng.random(n) < 0.4, rng.uniform(-0.02, 0.005, n), rng.uniform(-1.0, 0.2, n)) * length
    K = 3
    knots = np.empty((n, K + 1, 3))
    for k in range(K + 1):
        f = k / K
        bend = 0.3 * f * (1 - f)  # a curve in G: each chord its own direction
        knots[:, k] = p0 + f * np.column_stack([length * np.cos(ang + bend), length * np.sin(ang + bend), dz])
    seg_a, s_a, code_a = raycast.march(dem, knots, engine="numpy")
    seg_b, s_b, code_b = raycast.march(dem, knots, engine="numba")
    assert np.array_equal(code_a, code_b)
    assert np.array_equal(seg_a, seg_b)  # the segment too (a ray may start outside the posts' box)
    assert np.allclose(s_a, s_b, rtol=0, atol=1e-12, equal_nan=True)
    counts = np.bincount(code_a, minlength=5)  # every outcome exercised, hits among the first
    assert counts[raycast.HIT] > n // 10 and counts[raycast.MISS] and counts[raycast.BELOW]
    assert counts[raycast.ENTERS_BELOW]


@pytest.mark.parametrize("look", ["oblique", "grazing"])
def test_compiled_intersections_and_sigma_are_the_numpy_engines(dem, look):
    """In the local frame (Φ by its fixed point, stopped on the contraction bound: within 1e-7)
    the hits, their σ (the DEM's σ along grazing rays included) agree with the numpy engine's."""
    if look == "oblique":
        C, R = np.array([X0 + 1000, Y0 - 2300, 1400.0]), rot_z(0.2) @ rot_x(np.radians(35))
    else:  # 80° off nadir, 60 m above the cliff tops: the rays skim the ridges
        C, R = np.array([X0 + 1000, Y0 - 2150, 620.0]), rot_z(0.1) @ rot_x(np.radians(80))
    rep = _report(C, R, "local")
    ter = terrain_for(rep, dem, engine="numba")
    assert ter._poly is not None and ter.phi_stop > 1e-6  # the shortcut is taken here
    c, r = np.meshgrid(np.linspace(0.5, CAM.width - 0.5, 80), np.linspace(0.5, CAM.height - 0.5, 60))
    px = np.column_stack([c.ravel(), r.ravel()])
    a = intersect(rep, px, dem, engine="numpy")
    b = intersect(ter.pose, px, ter)
    assert np.array_equal(a.status, b.status)
    ok = a.ok
    assert ok.sum() > len(px) // 3
    assert np.abs(a.distance[ok] - b.distance[ok]).max() < 1e-6
    assert np.abs(a.xyz[ok] - b.xyz[ok]).max() < 1e-6
    assert np.abs(a.work[ok] - b.work[ok]).max() < 1e-6
    assert np.all(np.isnan(b.xyz[~ok])) and np.all(np.isnan(b.sigma[~ok]))
    assert np.abs(b.sigma[ok] / a.sigma[ok] - 1).max() < 1e-6
    scale = a.sigma[ok][:, :, None] * a.sigma[ok][:, None, :]  # each entry to 1e-6 of σ_r·σ_c
    assert np.all(np.abs(b.covariance[ok] - a.covariance[ok]) <= 1e-6 * scale)


def test_the_answers_do_not_depend_on_the_order_of_the_rays(dem):
    """The compiled cast warms the caches for the cell where the next ray will likely hit (rays
    in image order hit in steps): in image order, shuffled or reversed, every ray's answer is
    the same, bit for bit — and on a DEM too small to warm anything."""
    C, R = np.array([X0 + 1000, Y0 - 2300, 1400.0]), rot_z(0.2) @ rot_x(np.radians(35))
    rep = _report(C, R, "grid")
    c, r = np.meshgrid(np.linspace(0.5, CAM.width - 0.5, 300), np.linspace(0.5, CAM.height - 0.5, 100))
    px = np.column_stack([c.ravel(), r.ravel()])
    perm = np.random.default_rng(2).permutation(len(px))
    small = DEM.from_array(np.full((3, 3), 300.0, dtype=np.float32),
                           (X0 + 900, 400.0, 0, Y0 - 1200, 0, -400.0), crs="EPSG:32632")
    for ground in (dem, small):
        ter = terrain_for(rep, ground, engine="numba")
        rows = intersect(ter.pose, px, ter)
        assert rows.ok.sum() > 2000
        for order in (perm, np.arange(len(px))[::-1]):
            other = intersect(ter.pose, px[order], ter)
            for name in ("xyz", "sigma", "distance", "work"):
                assert np.array_equal(getattr(other, name), getattr(rows, name)[order], equal_nan=True), name
            assert np.array_equal(other.status, rows.status[order])


@pytest.mark.parametrize("distorted", [False, True])
def test_the_workers_rays_are_projection_rays(dem, distorted):
    """Many rays (more than one chunk) are made in the workers, turned and normalised by a
    compiled loop instead of numpy's product: the directions are projection.ray's to the last
    bits, from pixels and from photo coordinates, with distortion and without."""
    from dataclasses import replace

    from resect.core import ray_engine
    from resect.core.camera import Distortion
    from resect.core.monoplot import _rays
    from resect.core.pose import Pose
    from resect.core.projection import ray

    C, R = np.array([X0 + 1000, Y0 - 2300, 1400.0]), rot_z(0.2) @ rot_x(np.radians(35))
    rep = _report(C, R, "local")
    if distorted:
        rep["camera"] = replace(CAM, distortion=Distortion(k1=-3e-4, k2=2e-6, p1=1e-5)).to_dict()
    ter = terrain_for(rep, dem, engine="numba")
    n = 3 * ray_engine._CHUNK + 17
    rng = np.random.default_rng(9)
    px = np.column_stack([rng.uniform(0, CAM.width, n), rng.uniform(0, CAM.height, n)])
    photo = rng.uniform(-2.0, 2.0, (n, 2))
    pose = Pose.of(ter.pose)
    for pixels, mm in ((px, None), (None, photo)):
        origin, d = _rays(ter, pixels, mm)
        want = ray(pose, pixels, photo=mm)
        assert np.array_equal(origin, want.origin)
        assert np.abs(d - want.directions).max() < 4e-16
        assert np.abs(np.linalg.norm(d, axis=1) - 1).max() < 4e-16
