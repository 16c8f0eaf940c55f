"""OpenDroneMap gcp_list.txt: CRS line, reading per image, writing from picks, the odm commands."""

import argparse
import json
from pathlib import Path

import numpy as np
import pytest
from resect.core import importers, odm, solve
from resect.core.camera import Camera
from resect.core.cli import exchange_commands
from resect.core.control import ControlPoints, read_csv, write_csv
from resect.core.errors import ResectError

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "realdata" / "dbat"
SXB = DATA / "sxb"
# the Strasbourg grid is not stated; any projected CRS in metres serves as its label here
LOCAL_TM = "+proj=tmerc +lat_0=0 +lon_0=0 +k=1 +x_0=0 +y_0=0 +ellps=GRS80 +units=m +no_defs"


def _run(argv):
    parser = argparse.ArgumentParser(prog="resect")
    sub = parser.add_subparsers(dest="command")
    exchange_commands.register(sub)
    args = parser.parse_args(argv)
    return args.handler(args)


@pytest.mark.parametrize("header, expected", [
    ("WGS84 UTM 32N", "EPSG:32632"),
    ("WGS84 UTM 7S", "EPSG:32707"),
    ("wgs84 utm 60s", "EPSG:32760"),
    ("EPSG:4326", "EPSG:4326"),
    ("epsg:2056", "EPSG:2056"),
    ("+proj=utm +zone=10 +datum=WGS84 +units=m +no_defs",
     "+proj=utm +zone=10 +datum=WGS84 +units=m +no_defs"),
    ("'+proj=utm +zone=10 +datum=WGS84'", "+proj=utm +zone=10 +datum=WGS84"),
])
def test_crs_header_forms(header, expected):
    from pyproj import CRS

    crs = odm.parse_crs_header(header)
    assert crs == expected
    if header.startswith("WGS84 UTM"):  # the same CRS ODM builds from the proj4 form
        zone, south = int(header.split()[2][:-1]), header.endswith("S")
        proj = f"+proj=utm +zone={zone} +datum=WGS84 +units=m +no_defs" + (" +south" if south else "")
        assert CRS.from_user_input(crs).equals(CRS.from_proj4(proj), ignore_axis_order=True)


@pytest.mark.parametrize("header, message", [
    ("WGS84 UTM 61N", "UTM zone 61"),
    ("EPSG:999999", "pyproj does not know"),
    ("NAD83 / somewhere", "is not a CRS ODM reads"),
])
def test_crs_header_errors(header, message):
    with pytest.raises(ResectError, match=message):
        odm.parse_gcp_list(header + "\n1 2 3 4 5 a.jpg\n", source="g.txt")


def test_crs_header_written_for_odm():
    from pyproj import CRS

    assert odm.crs_header("WGS 84 UTM 32n") == "WGS84 UTM 32N"
    assert odm.crs_header("EPSG:32633") == "EPSG:32633"
    assert odm.crs_header(CRS.from_epsg(2056)) == "EPSG:2056"
    assert odm.crs_header(CRS.from_epsg(32631).to_wkt()) == "EPSG:32631"
    assert odm.crs_header(LOCAL_TM) == LOCAL_TM
    with pytest.raises(ResectError, match="crs: pyproj does not know"):
        odm.crs_header("not a crs")


TEXT = """\ufeffWGS84 UTM 32N
# a comment, then a blank line

576100.0 5271500.0 140.5 1000.0 2000.0 DSC 0001.JPG gcp1
576200.0 5271600.0 141.0 3000.25 1500.75 DSC%200001.JPG CHK-7
576300.0 5271550.0 139.0 2500 500 DSC%200001.JPG
576300.0 5271550.00 139 2600 600 DSC_0002.JPG
576100.0 5271500.0 140.5 1100.0 2100.0 DSC_0002.JPG gcp1 extra fields
"""


def test_read_gcp_list():
    gl = odm.parse_gcp_list(TEXT)
    assert gl.crs_header == "WGS84 UTM 32N" and gl.crs == "EPSG:32632"
    # a raw space splits the line, as in ODM: the image is "DSC", its point "0001.JPG"
    assert gl.image_names == ("DSC", "DSC 0001.JPG", "DSC_0002.JPG")
    a = gl.images["DSC 0001.JPG"]
    assert a.unit == "px" and a.ids == ("CHK-7", "GCP-1")
    assert a.roles == ("check", "control")
    # ODM's pixels count from the centre of the top-left pixel, Resect's from its corner
    assert a.image[0] == pytest.approx([3000.75, 1501.25])
    assert a.ground[1] == pytest.approx([576300.0, 5271550.0, 139.0])
    b = gl.images["DSC_0002.JPG"]
    # unnamed points take one id per ground position (ODM's coords_key), in every image
    assert b.ids == ("GCP-1", "gcp1") and b.image[0] == pytest.approx([2600.5, 600.5])


@pytest.mark.parametrize("line, message", [
    ("1 2 3 4 5", r"line 2: 5 fields"),
    ("1 2 x 4 5 a.jpg", r"line 2: geo_z is not a number \('x'\)"),
    ("1 2 nan 4 5 a.jpg", r"line 2: geo_z is no height"),
    ("1 2 3 4 inf a.jpg", r"line 2: im_y is not finite"),
    ("1 2 3 4 5 a.jpg p\n1 2 3 6 7 a.jpg p", r"line 3: point p appears twice in image a.jpg"),
])
def test_read_errors(line, message):
    with pytest.raises(ResectError, match=message):
        odm.parse_gcp_list("EPSG:32632\n" + line + "\n", source="g.txt")
    with pytest.raises(ResectError, match="no GCP lines"):
        odm.parse_gcp_list("EPSG:32632\n# nothing\n")
    with pytest.raises(ResectError, match="empty"):
        odm.parse_gcp_list("\n\n")


def test_write_and_read_back(tmp_path):
    pts = ControlPoints(ids=["a", "b", "c", "d"], image=[[10.5, 20.5], [30.0, 40.0], [1, 2], [5, 6]],
                        ground=[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7, 8, 9], [1, 1, 1]], unit="px",
                        roles=["control", "check", "unused", "control"])
    path = tmp_path / "gcp_list.txt"
    odm.write_gcp_list(path, {"IMG 1.JPG": pts}, "EPSG:32632")
    lines = path.read_text().splitlines()
    assert lines[0] == "EPSG:32632"
    assert lines[1] == "1.0 2.0 3.0 10.0 20.0 IMG%201.JPG a"
    assert lines[2].endswith("IMG%201.JPG CHK-b") and len(lines) == 4  # unused 'c' left out
    back = odm.read_gcp_list(path).images["IMG 1.JPG"]
    assert back.ids == ("a", "CHK-b", "d") and back.roles == ("control", "check", "control")
    assert back.image == pytest.approx(pts.image[[0, 1, 3]])
    assert back.ground == pytest.approx(pts.ground[[0, 1, 3]])
    # writing what was read gives the same file
    again = tmp_path / "again.txt"
    odm.write_gcp_list(again, odm.read_gcp_list(path).images, "EPSG:32632")
    assert again.read_text() == path.read_text()


def test_write_photo_mm_needs_the_camera(tmp_path):
    cam = Camera(focal_length=50.0, pixel_size=(0.01, 0.01), width=1000, height=800)
    pts = ControlPoints(ids=["p"], image=[[1.0, -2.0]], ground=[[1, 2, 3]], unit="mm")
    with pytest.raises(ResectError, match="need a camera"):
        odm.format_gcp_list({"a.jpg": pts}, "EPSG:32632")
    text = odm.format_gcp_list({"a.jpg": pts}, "EPSG:32632", {"a.jpg": cam})
    # x = 1 mm → col 600, y = −2 mm → row 600; minus ODM's half pixel
    assert text.splitlines()[1] == "1.0 2.0 3.0 599.5 599.5 a.jpg p"
    with pytest.raises(ResectError, match="cannot contain spaces"):
        odm.format_gcp_list({"a.jpg": ControlPoints(ids=["p q"], image=[[1, 2]], ground=[[1, 2, 3]],
                                                    unit="px")}, "EPSG:32632")


def _strasbourg_sets():
    marks = importers.read_dbat_markpts(SXB / "markpts.txt")
    control = importers.read_dbat_control(SXB / "sxb-control.txt")
    project = importers.read_dbat_project(SXB / "sxb.xml")
    sets = {f"{k}.jpg": importers.dbat_control_points(marks, control, k, project.check_ids,
                                                      ground_sigma=False)
            for k in marks.image_keys()}
    return sets, project


def test_cli_write_split_solve_strasbourg(tmp_path, capsys):
    """The Strasbourg picks → gcp_list.txt (odm write) → odm split / odm solve: every image
    solves to the same pose as from its own CSV."""
    sets, project = _strasbourg_sets()
    pairs = []
    for name, pts in sets.items():
        write_csv(pts, tmp_path / f"{name}.csv")
        pairs.append(f"{name}={tmp_path / (name + '.csv')}")
    importers.write_camera_json(project.camera_json, tmp_path / "camera.json")
    gcp = tmp_path / "gcp_list.txt"
    assert _run(["odm", "write", "-o", str(gcp), "--crs", LOCAL_TM, *pairs]) == 0
    gl = odm.read_gcp_list(gcp)
    assert gl.image_names == tuple(sets)
    assert sum(len(p) for p in gl.images.values()) == 47

    assert _run(["odm", "split", str(gcp), "-o", str(tmp_path / "split")]) == 0
    one = read_csv(tmp_path / "split" / "4_gcps.csv")
    assert set(one.ids) == {f"CHK-{c}" if c in ("351", "410") else c for c in sets["4.jpg"].ids}
    assert one.image == pytest.approx(sets["4.jpg"].image)

    capsys.readouterr()
    out = tmp_path / "reports.json"
    assert _run(["odm", "solve", str(gcp), "--camera", str(tmp_path / "camera.json"), "--angles", "opk",
                 "--format", "json", "-o", str(out)]) == 0
    reports = json.loads(out.read_text())
    assert list(reports["images"]) == list(sets) and reports["errors"] == []
    for name, pts in sets.items():
        # the gcp_list's CRS decides the frame, as `resect solve --crs` does
        direct = solve(pts, project.camera, crs=LOCAL_TM)
        d = reports["images"][name]
        assert d["frame"] == "local" and d["crs"]["wkt"]
        assert np.allclose(d["position"], direct.position, atol=1e-6)
        assert np.allclose(d["rotation_matrix"], direct.rotation, atol=1e-9)
        checks = {r["id"] for r in d["residuals"] if r["use"] == "check"}
        assert checks == {f"CHK-{c}" for c in ("351", "410") if c in pts.ids}

    grid = tmp_path / "grid.json"
    assert _run(["odm", "solve", str(gcp), "--camera", str(tmp_path / "camera.json"), "--frame", "grid",
                 "--format", "json", "-o", str(grid)]) == 0
    for name, pts in sets.items():
        d, direct = json.loads(grid.read_text())["images"][name], solve(pts, project.camera)
        assert d["frame"] == "grid"
        assert np.allclose(d["position"], direct.position, atol=1e-6)


def test_cli_odm_solve_utm_block_in_the_local_frame(tmp_path):
    """A 10 km block in UTM: solved in the local frame from the gcp_list's CRS, so the map
    projection's scale and convergence raise no systematic-residual, blunder or variance warning."""
    golden = Path(__file__).resolve().parent / "data" / "golden"
    mm = read_csv(golden / "utm_gcps.csv")
    px = 0.005  # mm
    camera = Camera(focal_length=100.0, pixel_size=(px, px), width=80000, height=80000)
    pixels = np.c_[mm.image[:, 0] / px + 40000, 40000 - mm.image[:, 1] / px]
    pts = ControlPoints(mm.ids, pixels, mm.ground, unit="px")
    gcp = tmp_path / "gcp_list.txt"
    odm.write_gcp_list(gcp, {"utm.jpg": pts}, "EPSG:32632")
    (tmp_path / "camera.json").write_text(json.dumps(camera.to_dict()))
    out = tmp_path / "reports.json"
    assert _run(["odm", "solve", str(gcp), "--camera", str(tmp_path / "camera.json"), "--format", "json",
                 "-o", str(out)]) == 0
    d = json.loads(out.read_text())["images"]["utm.jpg"]
    assert d["frame"] == "local"
    codes = {w["code"] for w in d["warnings"]}
    assert not codes & {"systematic_residuals", "blunder", "variance_factor", "grid_approximation"}, codes
    direct = solve(pts, camera, crs="EPSG:32632")
    assert np.allclose(d["position"], direct.position, atol=1e-6)


def test_cli_odm_errors(tmp_path, capsys):
    gcp = tmp_path / "gcp_list.txt"
    gcp.write_text("EPSG:4326\n7.7 48.5 140 10 20 a.jpg\n")
    (tmp_path / "cam.json").write_text(json.dumps({"focal_length": 100.0}))
    with pytest.raises(ResectError, match="is not projected"):
        _run(["odm", "solve", str(gcp), "--camera", str(tmp_path / "cam.json"), "--frame", "grid"])
    with pytest.raises(ResectError, match="give IMAGE=GCPS.csv"):
        _run(["odm", "write", "-o", str(tmp_path / "x.txt"), "--crs", "EPSG:32632", "plain.csv"])
    sets, project = _strasbourg_sets()
    odm.write_gcp_list(gcp, {"1.jpg": sets["1.jpg"], "bad.jpg": ControlPoints(
        ids=["a", "b"], image=[[1, 2], [3, 4]], ground=[[0, 0, 0], [1, 1, 1]], unit="px")}, LOCAL_TM)
    importers.write_camera_json(project.camera_json, tmp_path / "camera.json")
    capsys.readouterr()
    rc = _run(["odm", "solve", str(gcp), "--camera", str(tmp_path / "camera.json")])
    captured = capsys.readouterr()
    assert rc == 2 and "=== 1.jpg" in captured.out
    assert "image bad.jpg: control points: 2 usable point(s)" in captured.err


def test_batch_inputs_solve_like_image_by_image():
    """One control set per image, all solved at once by solve_batch: the same poses as solve()."""
    from resect.core.batch import solve_batch

    sets, project = _strasbourg_sets()
    gl = odm.parse_gcp_list(odm.format_gcp_list(sets, LOCAL_TM))
    inputs = odm.batch_inputs(gl)
    assert inputs.names == tuple(sets) and inputs.image_xy.shape == (5, 12, 2)
    assert inputs.mask.sum() == sum(int(p.used.sum()) for p in sets.values())
    batch = solve_batch(inputs.image_xy, inputs.ground, project.camera, inputs.mask, unit="px")
    assert list(batch.status) == ["converged"] * 5
    for b, pts in enumerate(sets.values()):
        single = solve(pts, project.camera)
        assert np.allclose(batch.position[b], single.position, atol=1e-5)
        assert np.allclose(batch.rotation[b], single.rotation, atol=1e-8)
    with pytest.raises(ResectError, match="no image 'x.jpg'"):
        odm.batch_inputs(gl, ["x.jpg"])
