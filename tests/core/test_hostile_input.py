"""Hostile input: every case one line on stderr starting with ``resect:``, exit 2, no traceback,
no file changed or left behind.

Magnitudes and CRS ranges are checked before anything is solved, and the message names the
point, the field and the likely cause; ``-o`` never replaces one of the command's inputs and
never leads into a missing folder; anything unexpected is one line and exit 1 (``--debug``:
the traceback); numpy's and GDAL's own warnings never reach the user before the tool's line.
"""

import hashlib
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from resect.core import Camera, ControlPoints, ResectError, solve
from resect.core.atomic import refuse_overwrite, same_file, write_text_atomic
from resect.core.cli import main
from resect.core.control import write_csv
from resect.core.geodesy import Ellipsoid, ecef_to_geodetic, enu_matrix, geodetic_to_ecef
from resect.core.ground_frame import GroundFrame
from resect.core.rotation import matrix_from_angles

ROOT = Path(__file__).resolve().parents[2]
TEXTBOOK = ROOT / "resources" / "examples" / "textbook"
WGS84 = Ellipsoid(6378137.0, 1 / 298.257223563)

pytestmark = pytest.mark.usefixtures("no_network")  # tests/core/conftest.py


# ------------------------------------------------------------------------------ helpers
def textbook(tmp_path):
    """The textbook's GCP CSV and camera JSON, copied into tmp_path."""
    for name in ("gcps.csv", "camera.json"):
        (tmp_path / name).write_bytes((TEXTBOOK / name).read_bytes())
    return tmp_path / "gcps.csv", tmp_path / "camera.json"


def textbook_points(changes=None):
    """The textbook's points, with {("image" | "ground", row, column): value} changed."""
    from resect.core import read_csv

    p = read_csv(TEXTBOOK / "gcps.csv")
    image, ground = p.image.copy(), p.ground.copy()
    for (where, k, j), value in (changes or {}).items():
        (image if where == "image" else ground)[k, j] = value
    return ControlPoints(p.ids, image, ground)


def snapshot(folder):
    """{name: sha256} of every file under folder (hidden temporary files included)."""
    out = {}
    for dirpath, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(dirpath, name)
            if os.path.islink(path):
                out[os.path.relpath(path, folder)] = "-> " + os.readlink(path)
            else:
                with open(path, "rb") as fh:
                    out[os.path.relpath(path, folder)] = hashlib.sha256(fh.read()).hexdigest()
    return out


def refused(capsys, argv, folder, *words, code=2):
    """main(argv) exits ``code`` with one line on stderr naming ``words``; nothing under folder changed."""
    before = snapshot(folder)
    rc = main([str(a) for a in argv])
    out = capsys.readouterr()
    assert rc == code, out.err
    lines = out.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("resect:"), out.err
    assert "Traceback" not in out.err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert snapshot(folder) == before
    return lines[0]


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "resect", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd or ROOT, timeout=300)


def one_line(p, code=2):
    """A subprocess's result: exit ``code``, one line on stderr starting with resect:, no warning."""
    lines = p.stderr.splitlines()
    assert p.returncode == code, p.stderr
    assert len(lines) == 1 and lines[0].startswith("resect:"), p.stderr
    return lines[0]


def geographic_scene(lon0, lat0, n=8, seed=3):
    """A vertical image 3 km above an 10 km block: (photo mm (n, 2), lon/lat/h (n, 3))."""
    rng = np.random.default_rng(seed)
    E0, origin = enu_matrix(lon0, lat0), geodetic_to_ecef(lon0, lat0, 0.0, WGS84)
    flat = origin + np.c_[rng.uniform(-5000, 5000, n), rng.uniform(-5000, 5000, n), np.zeros(n)] @ E0
    lon, lat, _ = ecef_to_geodetic(flat, WGS84)
    geo = np.c_[lon, lat, rng.uniform(350, 450, n)]
    P = geodetic_to_ecef(*geo.T, WGS84)
    C = geodetic_to_ecef(lon0 + 0.003, lat0 - 0.002, 3400.0, WGS84)
    R = enu_matrix(lon0 + 0.003, lat0 - 0.002).T @ matrix_from_angles(np.radians([1.0, -2.0, 30.0]), "opk")
    q = (P - C) @ R
    return -100.0 * q[:, :2] / q[:, 2:], geo


def ids(n):
    return [f"P{k + 1}" for k in range(n)]


CAM100 = Camera(100.0)
NO_GDAL = "GDAL is only in the full environment (the image-metadata part)"


# ------------------------------------------------------------------ magnitudes (the core)
def test_a_huge_ground_value_is_named_not_two_other_points_as_coincident():
    with pytest.raises(ResectError) as err:
        textbook_points({("ground", 2, 2): 1e308})
    assert err.value.point == "3" and err.value.field == "Z" and err.value.code == "implausible"
    assert "Z = 1e+308" in str(err.value) and "coincide" not in str(err.value)


def test_a_huge_sigma_and_photo_coordinate_are_named():
    with pytest.raises(ResectError, match=r"point b: sy = 1e\+300 is too large to be a σ") as err:
        ControlPoints(["a", "b"], [[0, 0], [1, 1]], [[0, 0, 0], [1, 1, 1]],
                      image_sigma=[[1, 1], [1, 1e300]])
    assert err.value.field == "sy"
    with pytest.raises(ResectError, match=r"point a: x = -1e\+12 is too large to be a photo coordinate"):
        ControlPoints(["a", "b"], [[-1e12, 0], [1, 1]], [[0, 0, 0], [1, 1, 1]])


def test_an_isolated_point_is_named():
    """Z = 1e8 is finite and below the absolute bound; 30 000× the block's size it is a typo."""
    with pytest.raises(ResectError) as err:
        solve(textbook_points({("ground", 2, 2): 1e8}), Camera(153.24))
    assert err.value.point == "3" and err.value.field == "Z"
    assert "farther from the other points' centre" in str(err.value)


@pytest.mark.parametrize("field, value, message", [
    ("focal_length", 1e308, "focal_length = 1e+308 mm is not plausible"),
    ("pixel_size", 1e300, "pixel_size = 1e+300 mm is not plausible"),
    ("width", 1e12, "width = 1e+12 px is not plausible"),
    ("principal_point", 1e200, "principal_point = 1e+200 mm is not plausible"),
])
def test_a_huge_camera_value_is_refused_naming_the_field(field, value, message):
    kw = {"pixel_size": (0.01, 0.01), "width": 100, "height": 100}
    kw[field] = (value, value) if field in ("pixel_size", "principal_point") else value
    with pytest.raises(ResectError) as err:
        Camera(kw.pop("focal_length", 100.0), **kw)
    assert message in str(err.value) and err.value.field == field


def test_integers_too_large_for_a_float_are_refused_not_raised_as_overflow(tmp_path):
    path = tmp_path / "cam.json"
    path.write_text('{"focal_length": 1' + "0" * 400 + "}")
    with pytest.raises(ResectError, match="must be a finite number"):
        Camera.from_json(path)
    with pytest.raises(ResectError, match="width must be a positive whole number"):
        Camera(100.0, width=10**400)


def test_photo_coordinates_a_thousand_times_too_large():
    big = textbook_points()
    big = ControlPoints(big.ids, big.image * 1000, big.ground)
    # the camera's frame known (a 230 mm film scanned at 20 µm): the frame names the cause
    film = Camera(153.24, pixel_size=(0.02, 0.02), width=11500, height=11500)
    with pytest.raises(ResectError) as err:
        solve(big, film)
    msg = str(err.value)
    assert err.value.point == "1" and "larger than the image frame" in msg and "pixels given as mm?" in msg
    assert "(as are 3 other points)" in msg
    # no frame: the focal length bounds them
    with pytest.raises(ResectError) as err:
        solve(big, Camera(153.24))
    assert "720× the focal length" in str(err.value) and "pixels given as mm" in str(err.value)


def test_pixels_outside_the_image_and_a_principal_point_outside_the_frame():
    pts = ControlPoints(["a", "b", "c", "d"], [[100, 100], [5000, 200], [300, 3000], [60000, 400]],
                        [[0, 0, 0], [10, 0, 0], [0, 10, 0], [10, 10, 1]], unit="px")
    cam = Camera(35.0, pixel_size=(0.005, 0.005), width=6000, height=4000)
    with pytest.raises(ResectError, match=r"point d: col, row = \(60000, 400\) px lie far outside"):
        solve(pts, cam)
    inside = ControlPoints(["a", "b", "c", "d"], [[-5, -5], [5, -5], [5, 5], [-5, 6]],
                           [[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 1]])
    off = Camera(35.0, principal_point=(15.1, 9.9), pixel_size=(0.005, 0.005), width=4000, height=3000)
    with pytest.raises(ResectError, match="principal_point .* outside the image frame.*top-left") as err:
        solve(inside, off)
    assert err.value.field == "principal_point"


def test_a_focal_length_in_micrometres_or_photo_coordinates_in_metres():
    pts = textbook_points()
    tiny = ControlPoints(pts.ids, pts.image / 1e4, pts.ground)
    with pytest.raises(ResectError, match="field of view under"):
        solve(tiny, Camera(153.24))


def test_distortion_for_another_unit_is_named_and_its_overflow_stays_quiet():
    pts = textbook_points()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's overflow would be a RuntimeWarning
        with pytest.raises(ResectError) as err:
            solve(pts, Camera.from_dict({"focal_length": 153.24, "distortion": {"k3": 1e300}}))
        assert "distortion correction" in str(err.value) and err.value.field == "distortion"
        with pytest.raises(ResectError, match="distortion correction moves point"):
            solve(pts, Camera.from_dict({"focal_length": 153.24, "distortion": {"k1": -0.1}}))


# ------------------------------------------------------------------------ CRS ranges
def test_latitude_beyond_90_is_named():
    xy, geo = geographic_scene(11.5, 48.3)
    geo[2, 1] = 95.0
    with pytest.raises(ResectError) as err:
        solve(ControlPoints(ids(8), xy, geo), CAM100, crs="EPSG:4326")
    assert err.value.point == "P3" and err.value.field == "Y" and err.value.code == "crs_range"
    assert "latitude Y = 95 is beyond ±90 degrees" in str(err.value)


def test_swapped_latitude_and_longitude_out_of_range():
    xy, geo = geographic_scene(114.3, 30.5)
    with pytest.raises(ResectError, match="latitude and longitude look swapped") as err:
        solve(ControlPoints(ids(8), xy, geo[:, [1, 0, 2]]), CAM100, crs="EPSG:4326")
    assert err.value.code == "crs_range"


def test_swapped_latitude_and_longitude_both_in_range():
    """48.3° N 11.5° E swapped is a valid place too; the mirrored ground has no pose, the swap does."""
    xy, geo = geographic_scene(11.5, 48.3)
    assert solve(ControlPoints(ids(8), xy, geo), CAM100, crs="EPSG:4326").converged
    with pytest.raises(ResectError, match="latitude and longitude look swapped") as err:
        solve(ControlPoints(ids(8), xy, geo[:, [1, 0, 2]]), CAM100, crs="EPSG:4326")
    assert err.value.code == "crs_swapped" and "with X and Y swapped" in str(err.value)


def test_projected_coordinates_declared_geographic():
    xy, geo = geographic_scene(11.5, 48.3)
    from pyproj import Transformer

    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    east, north = to_utm.transform(geo[:, 0], geo[:, 1])
    utm = np.c_[east, north, geo[:, 2]]
    with pytest.raises(ResectError, match="look like projected coordinates") as err:
        solve(ControlPoints(ids(8), xy, utm), CAM100, crs="EPSG:4326")
    assert err.value.point == "P1" and "EPSG:4326" in str(err.value)
    # and the other way round: degrees declared a map grid, or geocentric
    with pytest.raises(ResectError, match="look like longitude and latitude in degrees"):
        solve(ControlPoints(ids(8), xy, geo), CAM100, crs="EPSG:32632")
    with pytest.raises(ResectError, match="below the surface of the earth: not geocentric"):
        solve(ControlPoints(ids(8), xy, geo), CAM100, crs="EPSG:4978")


def test_range_checks_use_the_crs_angular_unit():
    """NTF (Paris) is in grads: 95 grad of latitude is valid, 105 is not."""
    ok = np.c_[np.full(3, 2.0), [54.0, 54.1, 54.2], np.zeros(3)]
    GroundFrame.build("EPSG:4807", ok)
    bad = ok.copy()
    bad[1, 1] = 105.0
    with pytest.raises(ResectError, match="beyond ±100 grads"):
        GroundFrame.build("EPSG:4807", bad)


def test_the_cli_names_the_cause_in_one_line(tmp_path):
    xy, geo = geographic_scene(11.5, 48.3)
    g = geo.copy()
    g[2, 1] = 95.0
    write_csv(ControlPoints(ids(8), xy, g), tmp_path / "lat95.csv")
    before = snapshot(tmp_path)
    line = one_line(cli("solve", tmp_path / "lat95.csv", "--focal-length", 100, "--crs", "EPSG:4326"))
    assert line.startswith("resect: error: point P3: latitude Y = 95")
    gcps, cam = textbook(tmp_path)
    z = tmp_path / "z.csv"
    z.write_text(gcps.read_text().replace("757.31", "1e308"))
    line = one_line(cli("solve", z, "--camera", cam))
    assert line.startswith("resect: error: point 3: Z = 1e+308 is too large")
    line = one_line(cli("solve", gcps, "--focal-length", "1e308"))
    assert "focal_length = 1e+308 mm is not plausible" in line
    big = tmp_path / "big.csv"
    big.write_text("id,x,y,X,Y,Z\n" + "".join(
        f"{r[0]},{float(r[1]) * 1000},{float(r[2]) * 1000},{r[3]},{r[4]},{r[5]}\n"
        for r in (ln.split(",") for ln in gcps.read_text().splitlines()[3:])))
    line = one_line(cli("solve", big, "--camera", cam))
    assert "720× the focal length" in line and "pixels given as mm" in line
    line = one_line(cli("solve", big, "--camera", cam, "--pixel-size", "0.02", "--image-size", 11500, 11500))
    assert "larger than the image frame" in line and "pixels given as mm?" in line
    kcam = tmp_path / "k3.json"
    kcam.write_text(json.dumps({"focal_length": 153.24, "distortion": {"k3": 1e300}}))
    line = one_line(cli("solve", gcps, "--camera", kcam))  # numpy's overflow warning never shows
    assert "distortion correction" in line
    assert set(snapshot(tmp_path)) - set(before) == {"z.csv", "big.csv", "k3.json", "gcps.csv", "camera.json"}


# ---------------------------------------------------------- -o never replaces an input
def batch_csv(tmp_path):
    gcps, cam = textbook(tmp_path)
    lines = gcps.read_text().splitlines()[2:]
    path = tmp_path / "all.csv"
    path.write_text("image," + lines[0] + "\n" + "".join(f"a.tif,{ln}\n" for ln in lines[1:]))
    return path, cam


def gcp_list(tmp_path):
    path = tmp_path / "gcp_list.txt"
    path.write_text("EPSG:32632\n686000 5352000 400 100 200 a.jpg p1\n"
                    "686100 5352000 400 300 200 a.jpg p2\n686000 5352100 400 100 20 a.jpg p3\n")
    return path


def test_solve_refuses_to_overwrite_its_inputs(tmp_path, capsys, monkeypatch):
    gcps, cam = textbook(tmp_path)
    monkeypatch.chdir(tmp_path)
    for out, what in ((gcps, "the GCP CSV"), (cam, "the camera JSON"), ("./gcps.csv", "the GCP CSV"),
                      ("sub/../camera.json", "the camera JSON")):
        if str(out).startswith("sub"):
            (tmp_path / "sub").mkdir(exist_ok=True)
        line = refused(capsys, ["solve", "gcps.csv", "--camera", "camera.json", "-o", out], tmp_path,
                       "the output would overwrite the input", what)
        assert line.startswith(f"resect: error: {out}: ")
    # a symlink to the input, and a hard link to it
    os.symlink("gcps.csv", tmp_path / "link.csv")
    refused(capsys, ["solve", "gcps.csv", "--camera", "camera.json", "-o", "link.csv"], tmp_path,
            "would overwrite the input gcps.csv")
    os.link(cam, tmp_path / "hard.json")
    refused(capsys, ["solve", "gcps.csv", "--camera", "camera.json", "-o", "hard.json"], tmp_path,
            "would overwrite the input camera.json")
    # a CRS file is an input too
    (tmp_path / "utm.prj").write_text('PROJCS["x"]')
    refused(capsys, ["solve", "gcps.csv", "--camera", "camera.json", "--crs", "utm.prj", "-o", "utm.prj"],
            tmp_path, "the CRS file")


def test_export_solve_batch_and_odm_refuse_to_overwrite_their_inputs(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    gcps, cam = textbook(tmp_path)
    assert main(["solve", "gcps.csv", "--camera", "camera.json", "--format", "json", "-o", "r.json"]) == 0
    capsys.readouterr()
    refused(capsys, ["export", "r.json", "--to", "geotxt", "-o", "r.json"], tmp_path, "a report")
    allcsv, _ = batch_csv(tmp_path)
    refused(capsys, ["solve-batch", allcsv, "--camera", cam, "-o", allcsv], tmp_path, "the GCP CSV")
    refused(capsys, ["solve-batch", allcsv, "--camera", cam, "-o", cam], tmp_path, "the camera JSON")
    (tmp_path / "cams").mkdir()
    (tmp_path / "cams" / "a.json").write_text(cam.read_text())
    refused(capsys, ["solve-batch", allcsv, "--cameras", "cams", "-o", "cams/a.json"], tmp_path,
            "a camera in the --cameras folder")
    gl = gcp_list(tmp_path)
    refused(capsys, ["odm", "solve", gl, "--camera", cam, "-o", gl], tmp_path, "the gcp_list")
    refused(capsys, ["odm", "write", "a.jpg=gcps.csv", "--crs", "EPSG:32632", "-o", "gcps.csv"], tmp_path,
            "the output would overwrite the input gcps.csv (a GCP CSV)")
    # -o DIR commands: no file they write replaces an input
    (tmp_path / "split").mkdir()
    (tmp_path / "split" / "a_gcps.csv").write_text(gl.read_text())  # a gcp_list named as split names a.jpg's
    refused(capsys, ["odm", "split", "split/a_gcps.csv", "-o", "split"], tmp_path,
            "split/a_gcps.csv: the output would overwrite the input split/a_gcps.csv (the gcp_list)")


def test_refuse_overwrite_and_same_file(tmp_path):
    a = tmp_path / "a.txt"
    a.write_text("x")
    assert same_file(a, tmp_path / "." / "a.txt") and not same_file(a, tmp_path / "b.txt")
    refuse_overwrite(tmp_path / "b.txt", [(a, "the input")])
    with pytest.raises(ResectError, match="the output would overwrite the input .*a.txt \\(the input\\)"):
        refuse_overwrite(str(a), [(str(tmp_path / "x" / ".." / "a.txt"), "the input")])


# ------------------------------------------------------ -o into a missing folder, -o a folder
@pytest.mark.parametrize("bad", ["missing/out.txt", "folder"])
def test_output_into_a_missing_folder_or_onto_a_folder(tmp_path, capsys, monkeypatch, bad):
    monkeypatch.chdir(tmp_path)
    gcps, cam = textbook(tmp_path)
    allcsv, _ = batch_csv(tmp_path)
    gl = gcp_list(tmp_path)
    assert main(["solve", "gcps.csv", "--camera", "camera.json", "--format", "json", "-o", "r.json"]) == 0
    capsys.readouterr()
    (tmp_path / "folder").mkdir()
    cause = "does not exist" if bad.startswith("missing") else "it is a folder"
    for argv in (["solve", gcps, "--camera", cam], ["solve-batch", allcsv, "--camera", cam],
                 ["odm", "solve", gl, "--camera", cam],
                 ["odm", "write", "a.jpg=gcps.csv", "--crs", "EPSG:32632"],
                 ["export", "r.json", "--to", "geotxt"]):
        line = refused(capsys, argv + ["-o", bad], tmp_path, f"{bad}: cannot write", cause)
        assert line.startswith("resect: error: ")


def test_the_atomic_writer_refuses_and_leaves_nothing(tmp_path):
    with pytest.raises(ResectError, match="the folder .*nowhere does not exist"):
        write_text_atomic(tmp_path / "nowhere" / "x.txt", "x")
    with pytest.raises(ResectError, match="it is a folder"):
        write_text_atomic(tmp_path, "x")
    (tmp_path / "file").write_text("keep")
    with pytest.raises(ResectError, match="is not a folder"):
        write_text_atomic(tmp_path / "file" / "x.txt", "x")
    assert snapshot(tmp_path) == {"file": hashlib.sha256(b"keep").hexdigest()}


# ----------------------------------------------------------------- the last net
def test_an_internal_error_is_one_line_and_debug_shows_the_traceback(tmp_path, capsys, monkeypatch):
    import resect.core.cli.solve_command as solve_command

    def broken(*args, **kwargs):
        raise RuntimeError("boom\nsecond line")

    monkeypatch.setattr(solve_command, "solve", broken)
    gcps, cam = textbook(tmp_path)
    line = refused(capsys, ["solve", gcps, "--camera", cam], tmp_path, code=1)
    assert line == "resect: internal error: RuntimeError: boom second line (run with --debug for details)"
    for argv in (["--debug", "solve", gcps, "--camera", cam], ["solve", gcps, "--camera", cam, "--debug"]):
        assert main([str(a) for a in argv]) == 1
        err = capsys.readouterr().err
        assert "Traceback" in err and "RuntimeError: boom" in err


def test_warnings_never_reach_the_user_without_debug(tmp_path, capsys, monkeypatch):
    import resect.core.cli.solve_command as solve_command

    def noisy(*args, **kwargs):
        np.float64(1e308) * 10  # numpy: RuntimeWarning overflow
        warnings.warn("a developer's warning", UserWarning, stacklevel=2)
        raise ResectError("the tool's own line")

    monkeypatch.setattr(solve_command, "solve", noisy)
    gcps, cam = textbook(tmp_path)
    with warnings.catch_warnings(record=True) as seen:  # what Python would otherwise print
        warnings.simplefilter("always")
        line = refused(capsys, ["solve", gcps, "--camera", cam], tmp_path)
    assert line == "resect: error: the tool's own line" and seen == []
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert main(["--debug", "solve", str(gcps), "--camera", str(cam)]) == 2
    assert {w.category for w in seen} >= {RuntimeWarning, UserWarning}


# ------------------------------------------------------------------ GDAL's own lines
def test_gdal_messages_are_collected_not_printed(tmp_path):
    gdal = pytest.importorskip("osgeo.gdal", reason=NO_GDAL)
    from resect.core.metadata.image import gdal_messages

    gdal.UseExceptions()
    ds = gdal.GetDriverByName("MEM").Create("", 64, 64, 1)
    ds.GetRasterBand(1).WriteArray(np.arange(64 * 64, dtype=np.uint8).reshape(64, 64))
    gdal.GetDriverByName("JPEG").CreateCopy(str(tmp_path / "ok.jpg"), ds)
    data = (tmp_path / "ok.jpg").read_bytes()
    (tmp_path / "cut.jpg").write_bytes(data[: len(data) // 2])
    with gdal_messages() as messages:
        cut = gdal.Open(str(tmp_path / "cut.jpg"))  # kept: a band outlives no dataset
        cut.GetRasterBand(1).Checksum()
        cut = None
        with pytest.raises(RuntimeError):  # exceptions still raise
            gdal.Open(str(tmp_path / "nothing.tif"))
    assert any("Premature end of JPEG file" in m for m in messages)
    assert not any("GDAL_ERROR_ON_LIBJPEG_WARNING" in m for m in messages)


def test_no_gdal_warning_line_reaches_stderr(tmp_path):
    """write-metadata and read-metadata on a JPEG cut short: every line on stderr is the tool's."""
    gdal = pytest.importorskip("osgeo.gdal", reason=NO_GDAL)
    gdal.UseExceptions()
    ds = gdal.GetDriverByName("MEM").Create("", 64, 64, 1)
    gdal.GetDriverByName("JPEG").CreateCopy(str(tmp_path / "ok.jpg"), ds)
    data = (tmp_path / "ok.jpg").read_bytes()
    (tmp_path / "cut.jpg").write_bytes(data[: len(data) // 2])
    gcps, cam = textbook(tmp_path)
    assert cli("solve", gcps, "--camera", cam, "--format", "json", "-o", tmp_path / "r.json").returncode == 0
    for args in (("write-metadata", tmp_path / "cut.jpg", tmp_path / "r.json"),
                 ("read-metadata", tmp_path / "cut.jpg")):
        p = cli(*args)
        assert "Warning 1" not in p.stderr and "Traceback" not in p.stderr, p.stderr
        assert all(line.startswith("resect:") for line in p.stderr.splitlines()), p.stderr


def test_ortho_refuses_an_image_cut_short_in_one_line_and_leaves_nothing(tmp_path):
    """``resect ortho`` on a JPEG cut short: exit 2, one line naming the image and the cause, no
    GDAL or libjpeg line, no orthophoto (nor a temporary file) left."""
    gdal = pytest.importorskip("osgeo.gdal", reason=NO_GDAL)
    gdal.UseExceptions()
    camera = tmp_path / "photo.camera.json"
    camera.write_bytes((TEXTBOOK / "photo.camera.json").read_bytes())
    report = tmp_path / "r.json"
    solved = cli("solve", TEXTBOOK / "gcps.csv", "--camera", camera, "--format", "json", "-o", report)
    assert solved.returncode == 0, solved.stderr
    dem = gdal.GetDriverByName("GTiff").Create(str(tmp_path / "dem.tif"), 200, 150, 1, gdal.GDT_Float32)
    dem.SetGeoTransform((30000.0, 100.0, 0.0, 35000.0, 0.0, -100.0))
    dem.GetRasterBand(1).Fill(1000.0)
    dem = None
    gdal.Translate(str(tmp_path / "photo.jpg"), str(TEXTBOOK / "photo.png"), format="JPEG")
    data = (tmp_path / "photo.jpg").read_bytes()
    (tmp_path / "cut.jpg").write_bytes(data[: len(data) // 2])
    args = ("ortho", "--dem", tmp_path / "dem.tif", "--resolution", 50, "-o", tmp_path / "ortho.tif")
    before = snapshot(tmp_path)
    line = one_line(cli(args[0], tmp_path / "cut.jpg", report, *args[1:]))
    assert str(tmp_path / "cut.jpg") in line and "does not decode completely" in line, line
    assert snapshot(tmp_path) == before
    p = cli(args[0], tmp_path / "photo.jpg", report, *args[1:])  # the whole image is orthorectified
    assert p.returncode == 0 and (tmp_path / "ortho.tif").exists(), p.stderr


@pytest.mark.parametrize("camera, field", [
    ({"focal_length": -35}, "focal_length must be a positive number"),
    ({"focal_length": "thirty-five"}, "'focal_length' must be a finite number"),
    ({"focal_length": 1e308}, "focal_length = 1e+308 mm is not plausible"),
    ({"focal_length": 153.24, "principal_point": [0, 1e200]}, "principal_point = 1e+200 mm"),
    ({"focal_length": 153.24, "pixel_size": [0.1, -0.1], "width": 10, "height": 10}, "pixel_size must be"),
    ({"focal_length": 153.24, "pixel_size": 0.1, "width": 2300.5, "height": 2300},
     "width must be a positive"),
    ({"focal_length": 153.24, "distortion": {"k1": "big"}}, "'distortion.k1' must be a finite number"),
])
def test_a_refused_camera_value_names_the_camera_file_and_the_field(tmp_path, capsys, camera, field):
    gcps, _ = textbook(tmp_path)
    bad = tmp_path / "bad camera.json"
    bad.write_text(json.dumps(camera), encoding="utf-8")
    line = refused(capsys, ["solve", gcps, "--camera", bad], tmp_path)
    assert line.startswith(f"resect: error: {bad}: ") and field in line, line


def test_a_refused_option_is_not_blamed_on_the_camera_file(tmp_path, capsys):
    """The file's values are fine: a bad --focal-length is the options', not the file's."""
    gcps, cam = textbook(tmp_path)
    line = refused(capsys, ["solve", gcps, "--camera", cam, "--focal-length", "-5"], tmp_path)
    assert "camera options: focal_length must be a positive number" in line and str(cam) not in line
