"""The orthophoto's compiled kernels (resect.core.ortho_engine) without GDAL.

The compiled kernels and their numpy paths give the same values (but for a rare tie in
rounding to an integer): the bilinear interpolation
at the lattice's points (pixel-interleaved bands, integers rounded half up, a value equal to
the no-data one moved off it), the 2 × 2 means of what is not no-data, and — bit for bit —
the lattice nodes' heights and projections.  GDAL's own
results are compared in test_ortho_resample (it needs GDAL; this file runs in both venvs).
"""

import numpy as np
import pytest
from resect.core import ortho_engine

numba = pytest.importorskip("numba")  # the compiled engine is the optional ``fast`` extra


def _lattice(nh, nw, step):
    jj, ii = np.meshgrid(np.arange(nw) * float(step), np.arange(nh) * float(step))
    return 12 + 1.1 * jj + 0.3 * ii + 0.001 * jj * ii, 9 + 0.95 * ii - 0.25 * jj + 4 * np.sin(jj / 17.0)


@pytest.mark.parametrize("dtype", [np.uint8, np.int16, np.float32])
def test_the_compiled_resampling_is_the_numpy_one(dtype):
    rng = np.random.default_rng(5)
    h, w, step = 70, 90, 4
    col, row = _lattice((h - 1) // step + 2, (w - 1) // step + 2, step)
    img = (rng.random((160, 150, 3)) * 200 - (50 if dtype == np.int16 else 0)).astype(dtype)
    img[::7, ::5, 0] = 0  # values that round to the no-data value (0 for bytes)
    seen = rng.random((h, w)) < 0.7
    integer = np.issubdtype(dtype, np.integer)
    lo, hi = (float(np.iinfo(dtype).min), float(np.iinfo(dtype).max)) if integer else (0.0, 0.0)
    nodata = 0 if dtype == np.uint8 else -32768 if dtype == np.int16 else np.nan
    bump = 1.0 if integer else 0.0
    out = np.full((h, w, 3), nodata, dtype=dtype)
    ortho_engine.resampler("numba", h * w)(img, 3.0, 2.0, col, row, step, seen, integer, lo, hi,
                                           float(nodata) if integer else 0.0, bump, out)
    i, j = np.nonzero(seen)
    ia, ja = np.minimum(i // step, col.shape[0] - 2), np.minimum(j // step, col.shape[1] - 2)
    fy, fx = (i - ia * step) / step, (j - ja * step) / step

    def interp(a):
        return ((a[ia, ja] * (1 - fx) + a[ia, ja + 1] * fx) * (1 - fy)
                + (a[ia + 1, ja] * (1 - fx) + a[ia + 1, ja + 1] * fx) * fy)

    want = ortho_engine.resample_numpy(img, 3.0, 2.0, interp(col), interp(row), integer, lo, hi)
    if integer:
        want = np.where(want == nodata, want + bump, want)
    got = out[seen].astype(float)
    # the same up to a rounding tie (the lattice is interpolated in another order here)
    d = np.abs(got - want)
    if integer:
        assert d.max() <= 1 and (d == 0).mean() > 0.999
    else:  # float32 output against float64
        assert d.max() < 1e-4
    assert np.all(np.isnan(out[~seen]) if not integer else out[~seen] == nodata)
    if dtype == np.uint8:
        assert (got == 0).sum() == 0 and (got == 1).sum() > 0  # no seen pixel reads as no data


@pytest.mark.parametrize("dtype, nodata", [(np.uint8, 0), (np.int16, -32768), (np.float32, np.nan)])
def test_the_compiled_halving_is_the_numpy_one(dtype, nodata):
    rng = np.random.default_rng(7)
    a = (rng.random((37, 52, 4)) * 250).astype(dtype)
    a[rng.random(a.shape) < 0.4] = nodata
    a[:6, :6] = nodata  # whole cells of no data
    floats = bool(np.issubdtype(dtype, np.floating))
    got = np.empty((19, 26, 4), dtype=dtype)
    ortho_engine.halver("numba", a.size)(a, float(nodata), floats, got)
    want = ortho_engine.halve_numpy(a, nodata, floats)
    assert np.array_equal(got, want, equal_nan=floats)
    assert (np.isnan(got[:3, :3]) if floats else got[:3, :3] == nodata).all()
    # an odd last row averages its two pixels of each cell, or the one it has
    r = a[36, :, 0].astype(float)
    ok = ~np.isnan(r) if floats else r != nodata
    cells = [(k, r[2 * k:2 * k + 2][ok[2 * k:2 * k + 2]]) for k in range(26)]
    cells = [(k, c) for k, c in cells if c.size]
    assert len(cells) > 10
    for k, c in cells:
        assert got[18, k, 0] == (np.float32(c.mean()) if floats else np.floor(c.mean() + 0.5))


@pytest.mark.parametrize("frame", ["local", "grid"])
@pytest.mark.parametrize("distorted", [False, True])
def test_the_compiled_exact_sources_are_the_numpy_ones_bit_for_bit(frame, distorted, monkeypatch):
    """Heights, projection and the inverse of the distortion of the lattice's nodes: the same
    numbers from the compiled loops as from the numpy passes — in front of the camera, behind
    it (a steep view), over the DEM's no-data and off the DEM."""
    from pyproj import CRS
    from resect.core import ortho
    from resect.core.camera import Camera, Distortion
    from resect.core.dem import DEM
    from resect.core.monoplot import terrain_for
    from resect.core.rotation import angles_from_matrix, rot_x, rot_z

    x0, y0, n = 690000.0, 5342000.0, 400
    j = np.arange(n, dtype=np.float32) * np.float32(5.0)
    z = (400 + 80 * np.sin(j / 210.0) * np.cos(j[:, None] / 170.0) + 3 * np.sin(j / 7.3)).astype(np.float32)
    z[100:130, 40:90] = np.nan
    dem = DEM.from_array(z, (x0, 5.0, 0, y0, 0, -5.0), crs="EPSG:32632")
    dist = Distortion(k1=-3e-4, k2=2e-7, p1=1e-5, p2=-2e-5) if distorted else Distortion()
    cam = Camera(16.0, pixel_size=(0.004, 0.004), width=6000, height=4000, distortion=dist)
    R = rot_z(0.3) @ rot_x(np.radians(75))
    ang = np.degrees(angles_from_matrix(R, "pok"))
    rep = {"resect_version": "test", "method": "collinearity", "converged": True, "iterations": 3,
           "n_points": 8, "n_used": 8, "position": [x0 + 1000, y0 - 1000, 1500.0],
           "rotation_matrix": R.tolist(),
           "angles": {"convention": "pok", "unit": "deg", "phi": ang[0], "omega": ang[1], "kappa": ang[2]},
           "camera": cam.to_dict(),
           "crs": {"wkt": CRS("EPSG:32632").to_wkt(), "epsg": 32632, "name": "UTM 32N"},
           "frame": frame, "parameters": ["Xs", "Ys", "Zs", "phi", "omega", "kappa"]}
    if frame == "local":
        rep["enu_origin"] = {"lat": 48.2, "lon": 11.57, "h": 450.0}
    ter = terrain_for(rep, dem, engine="numba")
    grid = ortho._Grid(x0 - 200.0, y0 + 100.0, 1.7, 1.7, 1500, 1500, 1.7, None, 1.0, 420.0)
    jx, iy = np.arange(0, 1500, 7), np.arange(0, 1500, 9)
    fast = ortho._exact_sources(ter, grid, jx, iy)
    monkeypatch.setattr(ortho_engine, "exact", lambda engine, n: None)
    slow = ortho._exact_sources(ter, grid, jx, iy)
    assert 0.2 < slow[2].mean() < 0.8  # both sides of the camera
    for a, b in zip(fast, slow):
        assert a.shape == b.shape and a.dtype == b.dtype
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f")


@pytest.mark.parametrize("deg", [1, 2, 4, 6])
def test_the_compiled_polynomial_psi_is_the_numpy_one_bit_for_bit(deg):
    """Ψ's polynomial (the terrain of a pose in a local frame): the compiled loop gives the numpy
    pass's numbers bit for bit, inside the DEM and beyond its edges."""
    from resect.core.terrain import _Poly

    rng = np.random.default_rng(deg)
    na, nb = (deg + 1) * (deg + 2) // 2, deg * (deg + 1) // 2
    poly = _Poly(deg, np.array([2047.5, 1999.5]), np.array([2047.5, 1999.5]),
                 rng.normal(size=(na + nb, 3)) * np.array([1e3, 1e3, 10.0]))
    n = 5000
    u, v = rng.uniform(-300, 4400, n), rng.uniform(-300, 4300, n)
    z = rng.uniform(-50, 3000, n)
    got = np.empty((n, 3))
    ortho_engine.psi("numba", n)(u, v, z, poly.centre, poly.scale, poly.coef, deg, got)
    want = poly.value(u, v, z)
    assert np.array_equal(got, want)
    assert np.abs(got).max() > 1.0


@pytest.mark.parametrize("dtype, nodata", [(np.int16, -32768), (np.int32, -2147483648)])
def test_the_compiled_halving_rounds_negative_means_half_up(dtype, nodata):
    """Signed pixels: the integer sums' rounding, ⌊sum/n + ½⌋, for negative means too (−2.5 → −2)."""
    rng = np.random.default_rng(11)
    a = rng.integers(-300, 300, size=(41, 30, 2)).astype(dtype)
    a[rng.random(a.shape) < 0.3] = nodata
    a[0, 0, 0], a[0, 1, 0], a[1, 0, 0], a[1, 1, 0] = -3, -2, nodata, nodata  # a mean of −2.5
    got = np.empty((21, 15, 2), dtype=dtype)
    ortho_engine.halver("numba", a.size)(a, float(nodata), False, got)
    assert np.array_equal(got, ortho_engine.halve_numpy(a, nodata, False))
    assert got[0, 0, 0] == -2 and (got < 0).sum() > 50
