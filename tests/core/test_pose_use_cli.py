"""``resect project``, ``monoplot``, ``footprint`` and ``ortho``: the command-line contract.

The names and shapes of the commands, their outputs against the Python API, and bad input:
exit 2, one line ``resect: error: …``, nothing written.  Without GDAL (the headless-core venv)
the commands that read a DEM must say so in that one line.
"""

import csv
import io
import json
import os

import numpy as np
import pytest
from pyproj import CRS
from resect.core.camera import Camera, Distortion
from resect.core.cli.app import main
from resect.core.dem import DEM
from resect.core.monoplot import intersect
from resect.core.projection import project
from resect.core.rotation import angles_from_matrix, rot_x, rot_z

try:
    from osgeo import gdal, osr

    gdal.UseExceptions()
except ImportError:
    gdal = None

CAM = Camera(8.0, pixel_size=(0.01, 0.01), width=300, height=200, distortion=Distortion(k1=-5e-4))
X0, Y0, CELL, N = 500000.0, 5001000.0, 5.0, 200
C = np.array([500500.0, 5000000.0, 900.0])
R = rot_z(0.1) @ rot_x(np.radians(40))


def heights():
    jj, ii = np.meshgrid(np.arange(N), np.arange(N))
    X, Y = X0 + (jj + 0.5) * CELL, Y0 - (ii + 0.5) * CELL
    return 300 + 100 * np.exp(-((X - 500500) ** 2 + (Y - 5000500) ** 2) / (2 * 150.0**2))


@pytest.fixture()
def files(tmp_path):
    ang = np.degrees(angles_from_matrix(R, "pok"))
    rep = {"resect_version": "0", "method": "collinearity", "converged": True, "iterations": 3,
           "n_points": 8, "n_used": 8, "position": C.tolist(), "rotation_matrix": R.tolist(),
           "angles": {"convention": "pok", "unit": "deg", "phi": ang[0], "omega": ang[1], "kappa": ang[2]},
           "camera": CAM.to_dict(), "crs": {"wkt": CRS("EPSG:32632").to_wkt(), "epsg": 32632, "name": "UTM"},
           "frame": "grid", "parameters": ["Xs", "Ys", "Zs", "phi", "omega", "kappa"],
           "covariance": (np.diag([0.1, 0.1, 0.1, 0.01, 0.01, 0.01]) ** 2).tolist()}
    (tmp_path / "report.json").write_text(json.dumps(rep))
    (tmp_path / "ground.csv").write_text("# ground points\nid;X;Y;Z\n"
                                         "a;500500;5000500;400\nb;500400;5000600;330\nc;500500;4990000;0\n")
    (tmp_path / "pixels.csv").write_text("id,col,row\np1,150,100\np2,40.5,180.25\nsky,150,-1500\n")
    (tmp_path / "photo.csv").write_text("id,x,y\nq1,0,0\n")
    dem = None
    if gdal is not None:
        ds = gdal.GetDriverByName("GTiff").Create(str(tmp_path / "dem.tif"), N, N, 1, gdal.GDT_Float32)
        ds.SetGeoTransform((X0, CELL, 0, Y0, 0, -CELL))
        srs = osr.SpatialReference()
        srs.ImportFromEPSG(32632)
        ds.SetProjection(srs.ExportToWkt())
        ds.GetRasterBand(1).WriteArray(heights())
        ds = None
        dem = tmp_path / "dem.tif"
    return tmp_path, rep, dem


def run(args, capsys):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def rows(path):
    return list(csv.DictReader(io.StringIO(path.read_text())))


def test_project(files, capsys):
    tmp, rep, _ = files
    code, _, err = run(["project", tmp / "report.json", tmp / "ground.csv", "-o", tmp / "image.csv"], capsys)
    assert code == 0 and err == ""
    got = rows(tmp / "image.csv")
    assert [r["id"] for r in got] == ["a", "b", "c"] and list(got[0]) == ["id", "col", "row", "status"]
    api = project(rep, [[500500, 5000500, 400], [500400, 5000600, 330], [500500, 4990000, 0]])
    for r, px, st in zip(got, api.pixels, api.status):
        assert r["status"] == st
        if st != "behind_camera":
            assert float(r["col"]) == px[0] and float(r["row"]) == px[1]
        else:
            assert r["col"] == "" and r["row"] == ""
    assert got[2]["status"] == "behind_camera"
    # to standard output without -o
    code, out, _ = run(["project", tmp / "report.json", tmp / "ground.csv"], capsys)
    assert code == 0 and out.splitlines()[0] == "id,col,row,status"


def test_monoplot(files, capsys):
    tmp, rep, dem = files
    args = ["monoplot", tmp / "report.json", tmp / "pixels.csv", "--dem", tmp / "dem.tif",
            "--dem-sigma", "0.5", "-o", tmp / "ground_out.csv"]
    code, _, err = run(args, capsys)
    if gdal is None:  # the headless core: one line saying why, nothing written
        assert code == 2 and err.startswith("resect: error:") and "GDAL" in err and err.count("\n") == 1
        assert not (tmp / "ground_out.csv").exists()
        return
    assert code == 0, err
    got = rows(tmp / "ground_out.csv")
    assert list(got[0]) == ["id", "X", "Y", "Z", "status", "sX", "sY", "sZ"]
    dem_obj = DEM.from_array(heights(), (X0, CELL, 0, Y0, 0, -CELL), crs="EPSG:32632", sigma=0.5)
    api = intersect(rep, [[150, 100], [40.5, 180.25], [150, -1500]], dem_obj)
    assert [r["status"] for r in got] == list(api.status) == ["ok", "ok", "above_horizon"]
    for r, p, s in zip(got[:2], api.xyz, api.sigma):
        assert np.allclose([float(r[k]) for k in "XYZ"], p, atol=1e-6)
        assert np.allclose([float(r[k]) for k in ("sX", "sY", "sZ")], s, rtol=1e-6)
    assert got[2]["X"] == "" and got[2]["sZ"] == ""
    # photo coordinates in mm
    code, out, err = run(["monoplot", tmp / "report.json", tmp / "photo.csv", "--dem", tmp / "dem.tif"],
                         capsys)
    assert code == 0, err
    q1 = list(csv.DictReader(io.StringIO(out)))[0]
    centre = intersect(rep, [[150.0, 100.0]], dem_obj)
    assert np.allclose([float(q1[k]) for k in "XYZ"], centre.xyz[0], atol=1e-6)


def test_footprint(files, capsys):
    tmp, rep, dem = files
    code, _, err = run(["footprint", tmp / "report.json", "--height", "300", "--samples", "4",
                        "-o", tmp / "fp.geojson"], capsys)
    assert code == 0, err
    gj = json.loads((tmp / "fp.geojson").read_text())
    poly, cam = gj["features"]
    assert poly["geometry"]["type"] == "Polygon" and len(poly["geometry"]["coordinates"][0]) == 17
    assert np.allclose(np.array(poly["geometry"]["coordinates"][0])[:, 2], 300.0)
    assert cam["geometry"]["coordinates"] == C.tolist()
    assert gj["crs"]["properties"]["name"].endswith("32632")
    if gdal is not None:
        code, out, err = run(["footprint", tmp / "report.json", "--dem", tmp / "dem.tif"], capsys)
        assert code == 0, err
        assert json.loads(out)["features"][0]["properties"]["surface"].startswith("the DEM")


def write_photo(path):
    """The camera's image: vertical stripes, one band."""
    img = gdal.GetDriverByName("GTiff").Create(str(path), CAM.width, CAM.height, 1, gdal.GDT_Byte)
    stripes = np.arange(CAM.width)[None, :] % 200 + np.zeros((CAM.height, 1))
    img.GetRasterBand(1).WriteArray(stripes.astype(np.uint8))


def test_ortho(files, capsys):
    tmp, rep, dem = files
    if gdal is None:
        code, _, err = run(["ortho", tmp / "photo.tif", tmp / "report.json", "--dem", tmp / "dem.tif",
                            "-o", tmp / "o.tif"], capsys)
        assert code == 2 and "GDAL" in err and not (tmp / "o.tif").exists()
        return
    write_photo(tmp / "photo.tif")
    code, _, err = run(["ortho", tmp / "photo.tif", tmp / "report.json", "--dem", tmp / "dem.tif",
                        "--resolution", "5", "-o", tmp / "o.tif"], capsys)
    assert code == 0, err
    assert err.startswith("resect: wrote") and "seen" in err
    ds = gdal.Open(str(tmp / "o.tif"))
    assert ds.RasterCount == 2 and ds.GetGeoTransform()[1] == 5.0


@pytest.mark.parametrize("case", ["no_column", "not_a_number", "bad_report", "samples", "missing_folder",
                                  "no_dem", "height_and_dem", "duplicate"])
def test_bad_input_is_one_line_exit_2_and_nothing_written(files, capsys, case):
    tmp, rep, dem = files
    out = tmp / "out.csv"
    (tmp / "nocol.csv").write_text("id,X,Y\n1,2,3\n")
    (tmp / "nan.csv").write_text("id,X,Y,Z\n1,2,three,4\n")
    (tmp / "dup.csv").write_text("id,X,Y,Z\n1,2,3,4\n1,2,3,4\n")
    bad = dict(rep)
    del bad["camera"]
    (tmp / "bad.json").write_text(json.dumps(bad))
    rj = tmp / "report.json"
    args = {
        "no_column": (["project", rj, tmp / "nocol.csv", "-o", out], "header must name id,X,Y,Z"),
        "not_a_number": (["project", rj, tmp / "nan.csv", "-o", out], "line 2, point 1: Y"),
        "bad_report": (["project", tmp / "bad.json", tmp / "ground.csv", "-o", out], "camera"),
        "samples": (["footprint", rj, "--height", "1", "--samples", "0", "-o", out], "--samples"),
        "missing_folder": (["project", rj, tmp / "ground.csv", "-o", tmp / "no" / "x.csv"], "does not exist"),
        "no_dem": (["monoplot", rj, tmp / "pixels.csv", "--dem", tmp / "missing.tif", "-o", out],
                   "missing.tif" if gdal is not None else "GDAL"),
        "height_and_dem": (["footprint", rj, "--height", "1", "--dem", tmp / "x.tif", "-o", out], "not both"),
        "duplicate": (["project", rj, tmp / "dup.csv", "-o", out], "appears twice"),
    }[case]
    before = sorted(os.listdir(tmp))
    code, stdout, err = run(args[0], capsys)
    assert code == 2
    assert err.startswith("resect: error:") and err.count("\n") == 1 and args[1] in err
    assert sorted(os.listdir(tmp)) == before and stdout == ""


# monoplot reads its DEM through GDAL: the headless core (no GDAL) has test_monoplot's refusal
@pytest.mark.parametrize("command", ["project"] + (["monoplot"] if gdal is not None else []))
def test_a_large_table_is_written_as_row_by_row(files, capsys, monkeypatch, command):
    """60 000 points through the whole command (numpy's reader, the compiled writer): the file
    is the one the row-by-row reader and the csv module write, byte for byte."""
    from resect.core.cli import pose_use_commands as puc

    tmp, rep, dem = files
    rng = np.random.default_rng(4)
    n = 60_000
    if command == "monoplot":
        pts = np.column_stack([rng.uniform(0, 300, n), rng.uniform(-60, 200, n)])
        name, head = "pts.csv", "id,col,row"
        args = ["monoplot", tmp / "report.json", tmp / name, "--dem", dem, "--dem-sigma", "0.5"]
    else:
        pts = np.column_stack([rng.uniform(500000, 501000, n), rng.uniform(4999000, 5001000, n),
                               rng.uniform(0, 500, n)])
        name, head = "big_ground.csv", "id,X,Y,Z"
        args = ["project", tmp / "report.json", tmp / name]
    cells = "\n".join(f"P{k}," + ",".join(repr(v) for v in row) for k, row in enumerate(pts.tolist()))
    (tmp / name).write_text(head + "\n" + cells + "\n")
    assert puc._read_plain_table(tmp / name, (tmp / name).read_text(), puc._GROUPS[command]) is not None
    assert puc._compiled_writer(n) is not None
    code, _, err = run(args + ["-o", tmp / "fast.csv"], capsys)
    assert code == 0, err
    monkeypatch.setattr(puc, "_read_plain_table", lambda path, text, groups: None)
    monkeypatch.setattr(puc, "_compiled_writer", lambda n: None)
    code, _, err = run(args + ["-o", tmp / "slow.csv"], capsys)
    assert code == 0, err
    fast, slow = (tmp / "fast.csv").read_bytes(), (tmp / "slow.csv").read_bytes()
    assert fast == slow and fast.count(b"\n") == n + 1
    assert b",ok," in fast or b",ok\n" in fast


@pytest.fixture()
def cold_cache(monkeypatch):
    """The ray kernels taken for absent from the disk cache (compiling them is what a first
    large call in an environment waits for), and no notice printed yet in this process."""
    from resect.core.batch import jit_cache

    monkeypatch.setitem(jit_cache._STATE, "noticed", set())
    monkeypatch.delenv("RESECT_RAY_ENGINE", raising=False)
    monkeypatch.setattr(jit_cache, "is_warm", lambda kernel, name: False)
    return jit_cache


@pytest.fixture()
def terminal(capsys, monkeypatch):
    """stderr taken for a terminal (the notice is for a person waiting, as the progress bars)."""
    from resect.core.cli import pose_use_commands

    monkeypatch.setattr(pose_use_commands, "_on_terminal", lambda: True)
    return capsys


def test_the_first_large_cast_says_it_compiles(cold_cache, terminal, monkeypatch):
    """A command about to compile the ray kernels says so on a terminal, once, naming the cache
    folder; not for a cast the numpy engine makes (few rays, or RESECT_RAY_ENGINE=numpy), nor
    once cached."""
    capsys = terminal
    pytest.importorskip("numba")  # the fast extra: both suites install it
    from resect.core.cli.pose_use_commands import _compile_notice
    from resect.core.raycast import AUTO_NUMBA_FROM

    _compile_notice(AUTO_NUMBA_FROM - 1)
    assert capsys.readouterr().err == ""
    _compile_notice(AUTO_NUMBA_FROM)
    _compile_notice(10 * AUTO_NUMBA_FROM, ortho=True)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("resect: compiling the ray kernels")
    assert str(cold_cache.cache_dir("pose_use")) in err
    cold_cache._STATE["noticed"].clear()
    monkeypatch.setenv("RESECT_RAY_ENGINE", "numpy")
    _compile_notice(10 * AUTO_NUMBA_FROM)
    monkeypatch.delenv("RESECT_RAY_ENGINE")
    monkeypatch.setattr(cold_cache, "is_warm", lambda kernel, name: True)
    _compile_notice(10 * AUTO_NUMBA_FROM, ortho=True)
    assert capsys.readouterr().err == ""


@pytest.mark.skipif(gdal is None, reason="the DEM is read with GDAL: the full suite runs this")
def test_monoplot_and_ortho_say_they_compile(files, cold_cache, terminal, monkeypatch):
    """The commands' own calls: a monoplot of enough points prints the notice before its work;
    an orthophoto of a small image does not (its depth map is the numpy engine's), one whose
    depth map is large does."""
    capsys = terminal
    from resect.core import ortho_plan
    from resect.core.raycast import AUTO_NUMBA_FROM

    pytest.importorskip("numba")
    tmp, rep, dem = files
    n = AUTO_NUMBA_FROM
    (tmp / "many.csv").write_text("id,col,row\n" + "".join(f"p{k},{k % 300},{k % 200}\n" for k in range(n)))
    code, _, err = run(["monoplot", tmp / "report.json", tmp / "many.csv", "--dem", dem, "-o", tmp / "g.csv"],
                       capsys)
    assert code == 0 and err.startswith("resect: compiling the ray kernels") and err.count("\n") == 1
    write_photo(tmp / "photo.tif")
    args = ["ortho", tmp / "photo.tif", tmp / "report.json", "--dem", dem, "--resolution", "5"]
    assert ortho_plan.depth_rays(CAM.width, CAM.height) < AUTO_NUMBA_FROM <= ortho_plan.depth_rays(6000, 4000)
    cold_cache._STATE["noticed"].clear()
    from resect.core import monoplot

    cast, rays = [], monoplot._rays  # the rays the orthophoto's plan makes: the depth map's first

    def counted(terrain, pixels, photo):
        cast.append(len(pixels))
        return rays(terrain, pixels, photo)

    monkeypatch.setattr(monoplot, "_rays", counted)
    code, _, err = run(args + ["-o", tmp / "o1.tif"], capsys)
    assert code == 0 and err.startswith("resect: wrote"), err
    assert cast[0] == ortho_plan.depth_rays(CAM.width, CAM.height)
    monkeypatch.setattr(ortho_plan, "depth_rays", lambda W, H: AUTO_NUMBA_FROM)
    code, _, err = run(args + ["-o", tmp / "o2.tif"], capsys)
    assert code == 0 and err.startswith("resect: compiling the ray kernels") and "resect: wrote" in err


def test_no_notice_when_stderr_is_not_a_terminal(files, cold_cache, capsys):
    """A script's stderr (a pipe, a file) gets no notice: a damaged image found while the plan
    compiles must still end in one line, the error."""
    from resect.core.cli.pose_use_commands import _compile_notice
    from resect.core.raycast import AUTO_NUMBA_FROM

    _compile_notice(10 * AUTO_NUMBA_FROM, ortho=True)
    assert capsys.readouterr().err == ""
