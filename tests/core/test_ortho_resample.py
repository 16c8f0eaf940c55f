"""The orthophoto's resampling (resect.core.ortho._resample_block) against GDAL's bilinear warp.

The image is resampled by our own kernel (compiled, or numpy for ``engine="numpy"``) at the
source points the block's geolocation lattice gives its seen map pixels.  GDAL's warper,
given the same lattice as a destination geolocation array (exact transformation, bilinear,
no kernel widening), is the reference: a ramp image (each pixel's value its own column or row)
shows both sample the image at the same source position (to 0.05 px), a textured 3-band
image that the grey levels agree (to one level, from rounding).
"""

import os
import sys
from pathlib import Path

import numpy as np
import pytest

try:
    from osgeo import gdal
except ImportError:  # the headless-core venv has no GDAL: writing orthophotos needs it
    if os.environ.get("RESECT_CORE_ONLY") != "1" and Path(sys.prefix).name != ".venv-core":
        raise
    pytest.skip("GDAL is not part of the headless core venv", allow_module_level=True)

from resect.core import ortho
from resect.core.ortho import SEEN

gdal.UseExceptions()
W, H = 230, 170  # the image
BW, BH, STEP = 150, 110, 4  # the block and its lattice


def _lattice():
    """A non-affine source field: rotation, scale varying across the block, a bend."""
    nh, nw = (BH - 1) // STEP + 2, (BW - 1) // STEP + 2
    jj, ii = np.meshgrid(np.arange(nw) * STEP + 0.0, np.arange(nh) * STEP + 0.0)
    col = 20 + 1.05 * jj + 0.25 * ii + 0.0009 * jj * ii + 6 * np.sin(ii / 23.0)
    row = 15 + 0.9 * ii - 0.2 * jj + 0.0012 * jj**2
    return col, row


def _classes(col, row):
    """SEEN on an irregular patch of the block, nothing elsewhere."""
    i, j = np.mgrid[0:BH, 0:BW]
    cls = np.zeros((BH, BW), dtype=np.uint8)
    cls[((i - 55) / 50.0) ** 2 + ((j - 70) / 66.0) ** 2 + 0.2 * np.sin(j / 5.0) < 1] = SEEN
    return cls


def _image(arrays, dtype):
    ds = gdal.GetDriverByName("MEM").Create("", W, H, len(arrays), dtype)
    for k, a in enumerate(arrays):
        ds.GetRasterBand(k + 1).WriteArray(a)
    return ds


def _gdal_bilinear(src, col, row, dtype):
    """GDAL's warper through the lattice as a destination geolocation array (node k at map
    pixel k·STEP's centre), bilinear, exact: (bands, BH, BW)."""
    paths = []
    for name, a in (("x", col), ("y", row)):
        p = f"/vsimem/test-resample-{name}.tif"
        d = gdal.GetDriverByName("GTiff").Create(p, a.shape[1], a.shape[0], 1, gdal.GDT_Float64)
        d.GetRasterBand(1).WriteArray(a)
        d = None
        paths.append(p)
    dst = gdal.GetDriverByName("MEM").Create("", BW, BH, src.RasterCount, dtype)
    dst.SetMetadata({"X_DATASET": paths[0], "X_BAND": "1", "Y_DATASET": paths[1], "Y_BAND": "1",
                     "PIXEL_OFFSET": "0.5", "LINE_OFFSET": "0.5", "PIXEL_STEP": str(STEP),
                     "LINE_STEP": str(STEP), "GEOREFERENCING_CONVENTION": "TOP_LEFT_CORNER"}, "GEOLOCATION")
    gdal.SetConfigOption("GDAL_GEOLOC_USE_TEMP_DATASETS", "NO")
    try:
        gdal.Warp(dst, src, options=gdal.WarpOptions(
            resampleAlg="bilinear", errorThreshold=0, multithread=False,
            transformerOptions=["SRC_METHOD=NO_GEOTRANSFORM", "DST_METHOD=GEOLOC_ARRAY"],
            warpOptions=["INIT_DEST=0", "XSCALE=1", "YSCALE=1", "SAMPLE_GRID=YES", "SOURCE_EXTRA=64"]))
    finally:
        gdal.SetConfigOption("GDAL_GEOLOC_USE_TEMP_DATASETS", None)
        for p in paths:
            gdal.Unlink(p)
    return dst.ReadAsArray().reshape(src.RasterCount, BH, BW)


def _engines():
    try:
        import numba  # noqa: F401
    except ImportError:
        return ["numpy"]
    return ["numpy", "numba"]


@pytest.mark.parametrize("engine", _engines())
def test_the_source_positions_are_gdals(engine):
    """A ramp image: the resampled value is the source position itself, ours and GDAL's."""
    col, row = _lattice()
    cls = _classes(col, row)
    cc, rr = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    src = _image([cc, rr], gdal.GDT_Float64)
    ours = ortho._resample_block(gdal, src, STEP, col, row, cls, 2, gdal.GDT_Float64, float("nan"), BW, BH,
                                 engine)
    ours = np.moveaxis(ours, -1, 0)  # (bands, rows, cols)
    ref = _gdal_bilinear(src, col, row, gdal.GDT_Float64)
    seen = cls == SEEN
    assert seen.sum() > 5000 and (~seen).sum() > 5000
    assert np.all(np.isnan(ours[:, ~seen]))  # no data outside what is seen
    assert np.abs(ours[:, seen] - ref[:, seen]).max() < 0.05
    # both at the lattice's bilinear interpolation (what the classification assumed)
    i, j = np.nonzero(seen)
    ia, ja = np.minimum(i // STEP, col.shape[0] - 2), np.minimum(j // STEP, col.shape[1] - 2)
    fy, fx = (i - ia * STEP) / STEP, (j - ja * STEP) / STEP
    want = ((col[ia, ja] * (1 - fx) + col[ia, ja + 1] * fx) * (1 - fy)
            + (col[ia + 1, ja] * (1 - fx) + col[ia + 1, ja + 1] * fx) * fy)
    assert np.abs(ours[0][seen] - want).max() < 1e-9


@pytest.mark.parametrize("engine", _engines())
def test_the_grey_levels_are_gdals(engine):
    """A textured 3-band byte image: the same grey levels as GDAL's bilinear warp but for
    rounding; no seen pixel takes the no-data value; nothing outside what is seen."""
    col, row = _lattice()
    cls = _classes(col, row)
    cc, rr = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    g = 128 + 60 * np.sin(cc / 3.1) * np.cos(rr / 4.3) + 50 * np.sin((cc - 2 * rr) / 7.9)
    bands = [np.clip(g, 0, 255).astype(np.uint8), np.clip(255 - g, 0, 255).astype(np.uint8),
             np.zeros((H, W), dtype=np.uint8)]  # the last one all no-data values: bumped to 1
    src = _image(bands, gdal.GDT_Byte)
    ours = ortho._resample_block(gdal, src, STEP, col, row, cls, 3, gdal.GDT_Byte, 0, BW, BH, engine)
    ours = np.moveaxis(ours, -1, 0)
    ref = _gdal_bilinear(src, col, row, gdal.GDT_Byte)
    seen = cls == SEEN
    d = np.abs(ours[:2, seen].astype(int) - ref[:2, seen].astype(int))
    assert d.max() <= 1 and (d == 0).mean() > 0.99
    assert np.all(ours[2, seen] == 1) and np.all(ours[:, ~seen] == 0)
    assert ours[:2, seen].std() > 30  # the texture is there


def test_overviews_average_what_is_not_no_data():
    """2 × 2 means of the valid pixels, rounded half up; an odd edge averages what it has."""
    a = np.array([[1, 2, 3], [4, 0, 7], [0, 0, 9]], dtype=np.uint8)[..., None]  # (rows, cols, bands)
    for engine in _engines():
        one, two = ortho._halvings(a, 0, 2, engine)
        assert one[..., 0].tolist() == [[2, 5], [0, 9]] and two[..., 0].tolist() == [[5]]
    f = np.array([[1.0, np.nan], [np.nan, np.nan]], dtype=np.float32)[..., None]
    for engine in _engines():
        assert ortho._halvings(f, float("nan"), 1, engine)[0].tolist() == [[[1.0]]]


def test_overviews_are_gdals_average():
    """The same overview levels as GDAL's AVERAGE resampling with a no-data value, exactly."""
    rng = np.random.default_rng(3)
    a = rng.integers(1, 256, size=(2, 64, 64)).astype(np.uint8)
    a[:, rng.random((64, 64)) < 0.3] = 0
    a[:, :16, :16] = 0  # whole cells of no data at every level
    path = "/vsimem/test-overviews.tif"
    ds = gdal.GetDriverByName("GTiff").Create(path, 64, 64, 2, gdal.GDT_Byte)
    for k in range(2):
        ds.GetRasterBand(k + 1).WriteArray(a[k])
        ds.GetRasterBand(k + 1).SetNoDataValue(0)
    try:
        ds.BuildOverviews("AVERAGE", [2, 4, 8])
        for engine in _engines():
            for m, ours in enumerate(ortho._halvings(np.moveaxis(a, 0, -1), 0, 3, engine)):
                ref = np.stack([ds.GetRasterBand(k + 1).GetOverview(m).ReadAsArray() for k in range(2)], -1)
                assert np.array_equal(ours, ref), m
    finally:
        ds = None
        gdal.Unlink(path)


@pytest.mark.parametrize("dtype, nodata", [(gdal.GDT_Int16, -32768), (gdal.GDT_UInt16, 0),
                                           (gdal.GDT_Float32, float("nan")), (gdal.GDT_CInt16, -32768)])
def test_other_pixel_types_are_gdals(dtype, nodata):
    """Signed values (rounded half up like GDAL's), 16-bit, float and complex images."""
    col, row = _lattice()
    cls = _classes(col, row)
    cc, rr = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    a = 7 * cc - 5 * rr - 300
    a = np.abs(a) if dtype == gdal.GDT_UInt16 else a + 1j * rr if dtype == gdal.GDT_CInt16 else a
    src = _image([a], dtype)
    ref = _gdal_bilinear(src, col, row, dtype)[0]
    seen = cls == SEEN
    for engine in _engines():
        ours = ortho._resample_block(gdal, src, STEP, col, row, cls, 1, dtype, nodata, BW, BH, engine)[..., 0]
        assert ours.dtype == ref.dtype and np.abs(ours[seen] - ref[seen]).max() <= 1
        assert np.mean(ours[seen] == ref[seen]) > 0.99 and np.ptp(ours[seen].real) > 500
