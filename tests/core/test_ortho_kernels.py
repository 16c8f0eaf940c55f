"""The orthophoto's resampling and overview kernels (resect.core.ortho_engine) without GDAL.

The compiled kernels and their numpy paths give the same values (but for a rare tie in
rounding to an integer): the bilinear interpolation
at the lattice's points (pixel-interleaved bands, integers rounded half up, a value equal to
the no-data one moved off it), and the 2 × 2 means of what is not no-data.  GDAL's own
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
