"""Orthorectification (resect.core.ortho) and reading a DEM with GDAL (resect.core.dem).

A synthetic world written here as GeoTIFFs: a DEM with a hill, a textured orthophoto of the
ground, and an oblique photo of it rendered by this file's own ray caster (steps along each
ray on the analytic terrain, bisection, the orthophoto's texture at the hit).  The
orthophoto made from that photo must correlate with the texture (NCC > 0.9, no shift of a
pixel or more), mark the ground the hill hides, and be a tiled, compressed COG.
"""

import os
import sys
from pathlib import Path

import numpy as np
import pytest

try:
    from osgeo import gdal, osr
except ImportError:  # the headless-core venv has no GDAL: reading DEMs and writing orthophotos need it
    if os.environ.get("RESECT_CORE_ONLY") != "1" and Path(sys.prefix).name != ".venv-core":
        raise
    pytest.skip("GDAL is not part of the headless core venv", allow_module_level=True)

from pyproj import CRS
from resect.core import ortho as ortho_module
from resect.core.camera import Camera, Distortion
from resect.core.dem import read_dem
from resect.core.errors import ResectError
from resect.core.monoplot import terrain_for
from resect.core.ortho import HIDDEN, SEEN, orthorectify
from resect.core.rotation import angles_from_matrix, rot_x, rot_z

gdal.UseExceptions()
CAM = Camera(6.0, pixel_size=(0.012, 0.012), width=400, height=300, distortion=Distortion(k1=-8e-4, p1=1e-5))
X0, Y0, CELL, N = 500000.0, 5001200.0, 2.0, 600


def terrain(X, Y):
    return 200 + 0.04 * (X - X0) + 140 * np.exp(-((X - 500600) ** 2 + (Y - 5000650) ** 2) / (2 * 110.0**2))


def texture(X, Y):
    """Grey levels 20–235: smooth patterns of 20–60 m wavelengths, none periodic with another."""
    return (128 + 50 * np.sin(X / 4.1 + 0.3) * np.cos(Y / 5.3) + 35 * np.sin((X - 0.6 * Y) / 9.7)
            + 15 * np.cos((X + Y) / 3.3))


C = np.array([500600.0, 4999900.0, 650.0])
R = rot_z(0.08) @ rot_x(np.radians(62))


def _geotiff(path, arrays, gt, dtype=gdal.GDT_Float32, epsg=32632):
    arrays = [np.asarray(a) for a in arrays]
    h, w = arrays[0].shape
    ds = gdal.GetDriverByName("GTiff").Create(str(path), w, h, len(arrays), dtype)
    if gt is not None:
        ds.SetGeoTransform(gt)
        srs = osr.SpatialReference()
        srs.ImportFromEPSG(epsg)
        ds.SetProjection(srs.ExportToWkt())
    for k, a in enumerate(arrays):
        ds.GetRasterBand(k + 1).WriteArray(a)
    ds = None


def my_rays(px):
    xy = np.column_stack([(px[:, 0] - CAM.width / 2) * 0.012, (CAM.height / 2 - px[:, 1]) * 0.012])
    d = CAM.distortion
    r2 = (xy**2).sum(1)
    xc = np.column_stack([xy[:, 0] * (1 + d.k1 * r2) + d.p1 * (r2 + 2 * xy[:, 0] ** 2),
                          xy[:, 1] * (1 + d.k1 * r2) + 2 * d.p1 * xy[:, 0] * xy[:, 1]])
    v = np.column_stack([xc, np.full(len(px), -CAM.focal_length)]) @ R.T
    return v / np.linalg.norm(v, axis=1, keepdims=True)


ZMAX = 200 + 0.04 * N * CELL + 140  # no ground above this


def my_cast(origin, d, step=1.0, t_max=2500.0):
    """Distance to the first ground along each ray from ``origin`` (steps from where the ray
    comes down to the highest ground, then bisection); NaN for none within ``t_max``."""
    n = len(d)
    out = np.full(n, np.nan)
    t_max = np.broadcast_to(np.asarray(t_max, dtype=float), (n,))
    with np.errstate(divide="ignore"):
        t0 = np.where(d[:, 2] < 0, np.maximum((origin[2] - ZMAX) / -d[:, 2], 0.0), t_max)
    lo = t0.copy()
    todo = np.flatnonzero(t0 < t_max)
    k = 0
    while todo.size:
        k += 1
        t = t0[todo] + k * step
        P = origin + t[:, None] * d[todo]
        below = P[:, 2] <= terrain(P[:, 0], P[:, 1])
        if below.any():
            sel = todo[below]
            a, b = lo[sel], t[below]
            for _ in range(40):
                m = 0.5 * (a + b)
                Q = origin + m[:, None] * d[sel]
                under = Q[:, 2] <= terrain(Q[:, 0], Q[:, 1])
                a, b = np.where(under, a, m), np.where(under, m, b)
            out[sel] = 0.5 * (a + b)
        lo[todo] = t
        todo = todo[~below & (t < t_max[todo])]
    return out


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """DEM.tif, ortho_source.tif (the texture), photo.tif (rendered here) and the report."""
    tmp = tmp_path_factory.mktemp("world")
    jj, ii = np.meshgrid(np.arange(N), np.arange(N))
    Xc, Yc = X0 + (jj + 0.5) * CELL, Y0 - (ii + 0.5) * CELL
    _geotiff(tmp / "dem.tif", [terrain(Xc, Yc)], (X0, CELL, 0, Y0, 0, -CELL))
    j1, i1 = np.meshgrid(np.arange(2 * N), np.arange(2 * N))
    _geotiff(tmp / "ortho_source.tif", [np.clip(texture(X0 + j1 + 0.5, Y0 - i1 - 0.5), 0, 255)],
             (X0, 1.0, 0, Y0, 0, -1.0), dtype=gdal.GDT_Byte)
    cc, rr = np.meshgrid(np.arange(CAM.width) + 0.5, np.arange(CAM.height) + 0.5)
    px = np.column_stack([cc.ravel(), rr.ravel()])
    d = my_rays(px)
    t = my_cast(C, d, step=2.0)
    G = C + t[:, None] * d
    grey = np.where(np.isfinite(t), np.clip(np.round(texture(G[:, 0], G[:, 1])), 1, 255), 0).reshape(cc.shape)
    _geotiff(tmp / "photo.tif", [grey, 255 - grey, grey // 2 + 60], None, dtype=gdal.GDT_Byte)
    ang = np.degrees(angles_from_matrix(R, "pok"))
    rep = {"resect_version": "0", "method": "collinearity", "converged": True, "iterations": 3,
           "n_points": 8, "n_used": 8, "position": C.tolist(), "rotation_matrix": R.tolist(),
           "angles": {"convention": "pok", "unit": "deg", "phi": ang[0], "omega": ang[1], "kappa": ang[2]},
           "camera": CAM.to_dict(),
           "crs": {"wkt": CRS("EPSG:32632").to_wkt(), "epsg": 32632, "name": "UTM 32N"},
           "frame": "grid"}
    return tmp, rep


def test_read_dem(world, tmp_path):
    tmp, _ = world
    dem = read_dem(tmp / "dem.tif", sigma=0.3)
    assert dem.shape == (N, N) and dem.sigma == 0.3 and dem.crs.to_epsg() == 32632
    assert dem.geotransform == (X0, CELL, 0.0, Y0, 0.0, -CELL)
    # posts at the pixel centres: the bilinear surface reproduces the terrain there
    x, y = X0 + 301.0, Y0 - 401.0
    assert abs(dem.sample_map(np.array([x]), np.array([y]))[0] - terrain(x, y)) < 1e-3
    nd = tmp_path / "nodata.tif"
    a = np.full((4, 5), 7.0, dtype=np.float32)
    a[1, 2] = -9999
    ds = gdal.GetDriverByName("GTiff").Create(str(nd), 5, 4, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((0, 1, 0, 0, 0, -1))
    ds.GetRasterBand(1).WriteArray(a)
    ds.GetRasterBand(1).SetNoDataValue(-9999)
    ds = None
    assert np.isnan(read_dem(nd).heights[1, 2]) and read_dem(nd).crs is None
    with pytest.raises(ResectError, match="cannot open the DEM"):
        read_dem(tmp_path / "missing.tif")
    _geotiff(tmp_path / "plain.tif", [a], None)
    with pytest.raises(ResectError, match="no georeferencing"):
        read_dem(tmp_path / "plain.tif")


@pytest.fixture(scope="module")
def ortho(world):
    tmp, rep = world
    out = tmp / "ortho.tif"
    res = orthorectify(tmp / "photo.tif", rep, tmp / "dem.tif", 2.0, out)
    return res, gdal.Open(str(out))


def _centres(ds):
    gt = ds.GetGeoTransform()
    X = gt[0] + (np.arange(ds.RasterXSize) + 0.5) * gt[1]
    Y = gt[3] + (np.arange(ds.RasterYSize) + 0.5) * gt[5]
    return np.meshgrid(X, Y)


def test_the_orthophoto_correlates_with_the_texture(ortho):
    res, ds = ortho
    band = ds.GetRasterBand(1).ReadAsArray().astype(float)
    vis = ds.GetRasterBand(4).ReadAsArray()
    X, Y = _centres(ds)
    seen = vis == SEEN
    assert seen.sum() > 20000

    def ncc(dx, dy):
        ref = texture(X + dx, Y + dy)[seen]
        a = band[seen] - band[seen].mean()
        b = ref - ref.mean()
        return float(a @ b / np.sqrt((a @ a) * (b @ b)))

    assert ncc(0.0, 0.0) > 0.9
    shifts = np.arange(-2.0, 2.01, 0.5) * res.resolution_m  # ±2 map pixels
    scores = np.array([[ncc(dx, dy) for dx in shifts] for dy in shifts])
    iy, ix = np.unravel_index(np.argmax(scores), scores.shape)
    assert np.hypot(shifts[ix], shifts[iy]) < res.resolution_m  # the peak within one pixel
    # the other bands too (the photo's band 2 is 255 − band 1)
    b2 = ds.GetRasterBand(2).ReadAsArray().astype(float)
    assert np.abs((b2 + band)[seen] - 255).max() <= 2


def test_ground_hidden_behind_the_hill_is_marked(ortho):
    """The test's own visibility (the first ground along the ray to each map pixel's ground
    point) agrees with the orthophoto's marks; hidden ground holds no data."""
    res, ds = ortho
    vis = ds.GetRasterBand(4).ReadAsArray()
    band = ds.GetRasterBand(1).ReadAsArray()
    X, Y = _centres(ds)
    on = (vis == SEEN) | (vis == HIDDEN)
    assert (vis == HIDDEN).sum() > 1000
    on[:, 1::2] = False  # every other column is enough
    P = np.column_stack([X[on], Y[on], terrain(X[on], Y[on])])
    dist = np.linalg.norm(P - C, axis=1)
    d = (P - C) / dist[:, None]
    t = my_cast(C, d, step=1.0, t_max=dist - 2.0)
    mine_hidden = np.isfinite(t)  # ground nearer than the point itself, by 2 m or more
    ours_hidden = vis[on] == HIDDEN
    assert (mine_hidden == ours_hidden).mean() > 0.98
    assert (band[vis == HIDDEN] == 0).all()
    assert res.counts["hidden"] == (vis == HIDDEN).sum() and res.counts["seen"] == (vis == SEEN).sum()


def test_the_file_is_a_cloud_optimised_geotiff(ortho):
    res, ds = ortho
    info = gdal.Info(ds, format="json")
    assert info["metadata"]["IMAGE_STRUCTURE"]["LAYOUT"] == "COG"
    assert info["metadata"]["IMAGE_STRUCTURE"]["COMPRESSION"] == "DEFLATE"
    b = ds.GetRasterBand(1)
    assert b.GetBlockSize() == [512, 512]
    assert (b.GetOverviewCount() >= 1) == (max(res.size) > 512)  # COG: overviews of a larger map
    assert b.GetNoDataValue() == 0 and ds.RasterCount == 4
    srs = ds.GetSpatialRef()
    assert srs.GetAuthorityCode(None) == "32632"
    assert ds.GetGeoTransform()[1] == 2.0 and res.size == (ds.RasterXSize, ds.RasterYSize)
    assert ds.GetRasterBand(4).GetDescription().startswith("visibility")


def test_default_resolution_and_nothing_left_behind(world, tmp_path):
    tmp, rep = world
    out = tmp_path / "o.tif"
    res = orthorectify(tmp / "photo.tif", rep, tmp / "dem.tif", None, out)
    assert 1.0 <= res.resolution_m <= 6.0  # about the photo's ground sampling distance
    assert sorted(os.listdir(tmp_path)) == ["o.tif"]
    # bad input: a photo that is not the camera's size; nothing written
    small = tmp_path / "small.tif"
    _geotiff(small, [np.zeros((10, 10))], None, dtype=gdal.GDT_Byte)
    with pytest.raises(ResectError, match="the camera 400 × 300"):
        orthorectify(small, rep, tmp / "dem.tif", 2.0, tmp_path / "bad.tif")
    with pytest.raises(ResectError, match="resolution"):
        orthorectify(tmp / "photo.tif", rep, tmp / "dem.tif", -1.0, tmp_path / "bad.tif")
    assert sorted(os.listdir(tmp_path)) == ["o.tif", "small.tif"]


def test_a_terrain_can_be_reused(world, tmp_path):
    tmp, rep = world
    ter = terrain_for(rep, read_dem(tmp / "dem.tif"))
    res = orthorectify(tmp / "photo.tif", rep, ter, 4.0, tmp_path / "coarse.tif")
    assert res.resolution == (4.0, 4.0) and res.counts["seen"] > 3000


def test_the_per_pixel_engines_agree(world):
    """The compiled per-pixel step and the numpy one classify every map pixel alike."""
    from resect.core import ortho

    tmp, rep = world
    dem = read_dem(tmp / "dem.tif")
    ter_np = terrain_for(rep, dem, engine="numpy")
    grid = ortho._plan(ter_np, 2.0)
    a = ortho._block_sources(ter_np, grid, 0, 0, 300, 260)
    try:
        import numba  # noqa: F401
    except ImportError:
        assert ortho._block_sources(terrain_for(rep, dem, engine="auto"), grid, 0, 0, 300, 260)[3].tolist() \
            == a[3].tolist()
        return
    b = ortho._block_sources(terrain_for(rep, dem, engine="numba"), grid, 0, 0, 300, 260)
    assert a[0] == b[0] and np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2])
    assert np.array_equal(a[3], b[3]) and (a[3] == SEEN).sum() > 10000 and (a[3] == HIDDEN).sum() > 100


def test_a_solved_pose_in_a_geographic_crs_with_a_utm_dem(world, tmp_path):
    """End to end across CRSs: control in EPSG:4326 (lon, lat, ellipsoidal h) solved in its
    local frame, the DEM in UTM: the orthophoto is on a longitude/latitude grid (its pixels
    the asked metres, in degrees) and still shows the texture where it should."""
    from pyproj import Transformer
    from resect.core import ControlPoints, solve

    tmp, rep = world
    rng = np.random.default_rng(11)
    px = np.column_stack([rng.uniform(40, CAM.width - 40, 10), rng.uniform(120, CAM.height - 20, 10)])
    d = my_rays(px)
    t = my_cast(C, d, step=1.0)
    assert np.isfinite(t).all()
    G = C + t[:, None] * d  # UTM 32N, the same ellipsoidal heights
    to_ll = Transformer.from_crs("EPSG:32632", "EPSG:4326", always_xy=True)
    lon, lat = to_ll.transform(G[:, 0], G[:, 1])
    pts = ControlPoints(ids=[str(k) for k in range(10)], image=px,
                        ground=np.column_stack([lon, lat, G[:, 2]]), unit="px")
    res = solve(pts, CAM, crs="EPSG:4326")
    out = tmp_path / "geo.tif"
    o = orthorectify(tmp / "photo.tif", res, tmp / "dem.tif", 2.0, out)
    ds = gdal.Open(str(out))
    assert ds.GetSpatialRef().GetAuthorityCode(None) == "4326"
    gt = ds.GetGeoTransform()
    assert 1.5e-5 < gt[1] < 3.5e-5 and 1.5e-5 < -gt[5] < 2.5e-5  # 2 m in degrees at 45°N
    vis = ds.GetRasterBand(4).ReadAsArray()
    band = ds.GetRasterBand(1).ReadAsArray().astype(float)
    LON, LAT = _centres(ds)
    seen = vis == SEEN
    assert seen.sum() > 20000 and o.counts["seen"] == seen.sum()
    X, Y = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True).transform(LON[seen], LAT[seen])
    ref = texture(X, Y)
    a, b = band[seen] - band[seen].mean(), ref - ref.mean()
    assert a @ b / np.sqrt((a @ a) * (b @ b)) > 0.9


def test_progress_and_cancel(world, tmp_path):
    tmp, rep = world
    seen = []
    orthorectify(tmp / "photo.tif", rep, tmp / "dem.tif", 1.0, tmp_path / "p.tif", progress=seen.append)
    assert len(seen) >= 4 and seen == sorted(seen) and seen[-1] == 1.0
    with pytest.raises(ResectError, match="cancelled"):
        orthorectify(tmp / "photo.tif", rep, tmp / "dem.tif", 1.0, tmp_path / "c.tif",
                     progress=lambda f: f < 0.3)
    assert sorted(os.listdir(tmp_path)) == ["p.tif"]


# ------------------------------------------------------------------ hostile images, GDAL's state
def _cut_copy(world, tmp_path, name, driver, options=(), fraction=0.6):
    """photo.tif converted to ``driver`` and cut short at ``fraction`` of its bytes."""
    tmp, _ = world
    path = tmp_path / name
    gdal.Translate(str(path), str(tmp / "photo.tif"), format=driver, creationOptions=list(options))
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])
    return path


@pytest.mark.parametrize("name, driver, options", [("cut.jpg", "JPEG", ()), ("cut.png", "PNG", ()),
                                                   ("cut.tif", "GTiff", ("TILED=YES", "COMPRESS=DEFLATE"))])
def test_an_image_cut_short_is_refused_before_anything_is_written(world, tmp_path, name, driver, options):
    tmp, rep = world
    image = _cut_copy(world, tmp_path, name, driver, options)
    with pytest.raises(ResectError, match="does not decode completely") as err:
        orthorectify(image, rep, tmp / "dem.tif", 4.0, tmp_path / "o.tif")
    assert str(image) in str(err.value) and "\n" not in str(err.value)
    assert sorted(os.listdir(tmp_path)) == [name]


@pytest.mark.parametrize("name, driver, options, threads", [
    ("cut.tif", "GTiff", ("TILED=YES", "BLOCKXSIZE=64", "BLOCKYSIZE=64", "COMPRESS=DEFLATE"), 2),  # workers
    ("cut.jpg", "JPEG", (), 1),  # the tiled copy of a JPEG, made before the workers read it
])
def test_an_image_that_fails_while_it_is_read_is_named(world, tmp_path, monkeypatch, name, driver, options,
                                                       threads, capfd):
    """Damage the up-front check misses (the file changed after it): the workers' and the copy's
    reads refuse the image by name, GDAL's and libjpeg's lines stay off stderr, nothing is left."""
    from resect.core.metadata import image as metadata_image

    tmp, rep = world
    image = _cut_copy(world, tmp_path, name, driver, options)
    monkeypatch.setattr(metadata_image, "verify_decodes", lambda path, kind: "")
    monkeypatch.setattr(metadata_image, "structure_problem", lambda path, kind: None)
    capfd.readouterr()
    with pytest.raises(ResectError, match="does not decode completely") as err:
        orthorectify(image, rep, tmp / "dem.tif", 2.0, tmp_path / "o.tif", threads=threads)
    assert str(image) in str(err.value) and "o.tif" not in str(err.value)
    assert sorted(os.listdir(tmp_path)) == [name]
    printed = capfd.readouterr().err
    assert "ERROR" not in printed and "Warning" not in printed, printed


def test_gdal_exceptions_are_left_as_the_caller_had_them(world, tmp_path):
    """QGIS runs GDAL without exceptions: reading a DEM and orthorectifying switch them on for
    the call only."""
    tmp, rep = world
    gdal.DontUseExceptions()
    try:
        read_dem(tmp / "dem.tif")
        assert not gdal.GetUseExceptions()
        orthorectify(tmp / "photo.tif", rep, tmp / "dem.tif", 4.0, tmp_path / "o.tif")
        assert not gdal.GetUseExceptions()
        with pytest.raises(ResectError, match="cannot open the DEM"):
            read_dem(tmp_path / "missing.tif")
        assert not gdal.GetUseExceptions()
    finally:
        gdal.UseExceptions()
    read_dem(tmp / "dem.tif")
    assert gdal.GetUseExceptions()


def _bands_and_overviews(path):
    ds = gdal.Open(str(path))
    out = []
    for k in range(ds.RasterCount):
        band = ds.GetRasterBand(k + 1)
        out.append(band.ReadAsArray())
        out += [band.GetOverview(m).ReadAsArray() for m in range(band.GetOverviewCount())]
    return out


def test_the_intermediate_file_compressed_or_not_gives_the_same_orthophoto(world, tmp_path, monkeypatch):
    """Small maps go through an uncompressed intermediate GeoTIFF, large ones through a ZSTD one:
    the same COG, every band and overview level."""
    tmp, rep = world
    orthorectify(tmp / "photo.tif", rep, tmp / "dem.tif", 1.0, tmp_path / "raw.tif", block=128)
    monkeypatch.setattr(ortho_module, "_RAW_INTERMEDIATE", 0)
    orthorectify(tmp / "photo.tif", rep, tmp / "dem.tif", 1.0, tmp_path / "zstd.tif", block=128)
    a, b = _bands_and_overviews(tmp_path / "raw.tif"), _bands_and_overviews(tmp_path / "zstd.tif")
    assert len(a) == len(b) > 4 and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert sorted(os.listdir(tmp_path)) == ["raw.tif", "zstd.tif"]


def test_a_jpeg_is_read_through_its_tiled_copy(world, tmp_path):
    """A JPEG (strips decoded in order) is decoded once, into a tiled copy that is also its decode
    check: the orthophoto is the one of the same pixels in a tiled GeoTIFF, nothing is left behind."""
    tmp, rep = world
    jpg = tmp_path / "photo.jpg"
    gdal.Translate(str(jpg), str(tmp / "photo.tif"), format="JPEG", creationOptions=["QUALITY=95"])
    tif = tmp_path / "decoded.tif"
    gdal.Translate(str(tif), str(jpg), format="GTiff", creationOptions=["TILED=YES"])
    os.mkdir(tmp_path / "out")
    orthorectify(jpg, rep, tmp / "dem.tif", 2.0, tmp_path / "out" / "from_jpeg.tif")
    orthorectify(tif, rep, tmp / "dem.tif", 2.0, tmp_path / "out" / "from_tif.tif")
    a = _bands_and_overviews(tmp_path / "out" / "from_jpeg.tif")
    b = _bands_and_overviews(tmp_path / "out" / "from_tif.tif")
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert a[0].std() > 10
    assert sorted(os.listdir(tmp_path / "out")) == ["from_jpeg.tif", "from_tif.tif"]
