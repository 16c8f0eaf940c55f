"""Importers (PhotoModeler text export, DBAT files) on the real DBAT data, read in place."""

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from resect.core import importers
from resect.core.camera import Camera, Distortion
from resect.core.cli import exchange_commands
from resect.core.collinearity import project
from resect.core.control import read_csv
from resect.core.errors import ResectError

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "realdata" / "dbat"
PM = DATA / "camcal" / "camcal-pmexport.txt"
FIXED = DATA / "camcal" / "camcal-fixed.txt"
SXB = DATA / "sxb"


def _rms_px(camera, points, R, C):
    """RMS reprojection error (px) of pixel control points through a known pose."""
    obs = camera.correct(points.photo(camera)) - np.asarray(camera.principal_point)
    xy, depth = project(R, C, points.ground, camera.focal_length)
    assert np.all(depth < 0)
    v = (obs - xy) / np.asarray(camera.pixel_size)
    return float(np.sqrt(np.mean(np.sum(v * v, axis=1))))


def _run(argv):
    parser = argparse.ArgumentParser(prog="resect")
    sub = parser.add_subparsers(dest="command")
    exchange_commands.register(sub)
    args = parser.parse_args(argv)
    return args.handler(args)


# ---------------------------------------------------------------------------- PhotoModeler
@pytest.fixture(scope="module")
def pm():
    return importers.read_photomodeler(PM)


def test_photomodeler_contents(pm):
    assert len(pm.stations) == 21
    assert [st.stem for st in pm.stations[:2]] == ["P8250021", "P8250022"]
    assert len(pm.points.ids) == 100 and {"1001", "1002", "1003", "1004"} <= set(pm.points.ids)
    assert len(pm.marks.ids) == 2074
    cam = pm.camera
    assert cam.focal_length == pytest.approx(7.4653)
    assert (cam.width, cam.height) == (2272, 1704)
    assert cam.pixel_size == pytest.approx((7.25319 / 2272, 5.43764 / 1704))
    # the principal point (xp, yp) from the top-left, y down, in the centre-based system
    assert cam.principal_point == pytest.approx((3.6173 - 7.25319 / 2, 5.43764 / 2 - 2.6128))
    assert cam.distortion == Distortion(k1=0.00498, k2=-0.0001, k3=0.0, p1=-0.00006, p2=-0.00004)
    st = pm.station("P8250021")
    assert st.position == pytest.approx([0.455, 1.794, 1.468])
    # the file's a4 a5 a6 are κ φ ω; the station keeps (ω, φ, κ), opk
    assert st.angles == pytest.approx([-39.420, -1.181, -179.839])


def test_photomodeler_conventions_by_reprojection(pm):
    """PhotoModeler's own stations reproject the marks to 0.57 px with its distortion, 17.7 px
    without (the README's check): angle order, pixel origin, principal point and distortion sign."""
    rms, rms_nodist = [], []
    plain = replace(pm.camera, distortion=Distortion())
    for st in pm.stations:
        pts = pm.control_points(st.index)
        n = len(pts)
        rms.append((n, _rms_px(pm.camera, pts, st.rotation, st.position)))
        rms_nodist.append((n, _rms_px(plain, pts, st.rotation, st.position)))

    def total(rows):
        n = np.array([r[0] for r in rows])
        return float(np.sqrt(np.sum(n * np.array([r[1] for r in rows]) ** 2) / n.sum()))

    assert sum(r[0] for r in rms) == 2074
    assert total(rms) == pytest.approx(0.567, abs=0.005)
    assert total(rms_nodist) == pytest.approx(17.67, abs=0.05)


def test_photomodeler_station_lookup(pm):
    by = [pm.station(k) for k in (0, "0", "P8250021", "P8250021.JPG", "data/dbat/images/cam/P8250021.JPG")]
    assert all(s is by[0] for s in by)
    with pytest.raises(ResectError, match="no image 'P9'"):
        pm.station("P9")


def test_photomodeler_fixed_control(pm):
    fixed = importers.read_dbat_control(FIXED)
    assert fixed.ids == ("1001", "1002", "1003", "1004") and fixed.labels[0] == "CP1"
    only = pm.control_points(0, fixed=fixed, others="drop")
    assert sorted(only.ids) == ["1001", "1002", "1003", "1004"]
    k = only.ids.index("1002")
    assert only.ground[k] == pytest.approx([1.0, 1.0, 0.0])
    assert np.all(only.ground_sigma == 0)
    mixed = pm.control_points(0, fixed=fixed, others="check")
    assert len(mixed) == 100 and mixed.used.sum() == 4 and mixed.check.sum() == 96
    every = pm.control_points(0)
    assert every.used.all() and every.ground_sigma.shape == (100, 3)
    with pytest.raises(ResectError, match="unknown role"):
        pm.control_points(0, fixed=fixed, others="maybe")


def test_photomodeler_bad_files(tmp_path):
    text = PM.read_text().splitlines()
    bad = tmp_path / "short.txt"
    bad.write_text("\n".join(text[:3]) + "\n")
    with pytest.raises(ResectError, match="too short"):
        importers.read_photomodeler(bad)
    broken = list(text)
    broken[6] = "   0    0.455    1.794    one -179.839   -1.181  -39.420"
    bad.write_text("\n".join(broken) + "\n")
    with pytest.raises(ResectError, match=r"line 7: 'one' is not a number"):
        importers.read_photomodeler(bad)
    with pytest.raises(ResectError, match="is this a PhotoModeler text export"):
        importers.read_photomodeler(SXB / "markpts.txt")
    with pytest.raises(ResectError, match="cannot read"):
        importers.read_photomodeler(tmp_path / "missing.txt")


# ---------------------------------------------------------------------------- DBAT
@pytest.fixture(scope="module")
def sxb():
    marks = importers.read_dbat_markpts(SXB / "markpts.txt")
    control = importers.read_dbat_control(SXB / "sxb-control.txt")
    project = importers.read_dbat_project(SXB / "sxb.xml")
    return marks, control, project


def test_dbat_project_camera(sxb):
    _, _, project = sxb
    cam = project.camera
    assert cam.focal_length == pytest.approx(123.9392)
    assert cam.pixel_size == pytest.approx((0.006, 0.006))
    assert (cam.width, cam.height) == (8858, 12996)
    # 26.5770, 38.8110 mm from the top-left, y down → relative to the centre, y up
    assert cam.principal_point == pytest.approx((26.577 - 8858 * 0.003, 12996 * 0.003 - 38.811))
    assert project.camera_json["principal_point_origin"] == "top-left-y-down"
    assert project.check_ids == ("351", "410")
    assert project.image_sigma["markpts.txt"] == 0.5


def test_dbat_control_points_match_the_joined_tables(sxb):
    """The importer's join of markpts + control equals the published imageN_gcps.csv."""
    marks, control, project = sxb
    assert marks.image_keys() == ("1", "2", "3", "4", "5")
    assert len(control.ids) == 16 and control.sigma[0] == pytest.approx([0.02, 0.02, 0.04])
    for image in marks.image_keys():
        mine = importers.dbat_control_points(marks, control, image, project.check_ids)
        ref = read_csv(SXB / f"image{image}_gcps.csv")
        order = [mine.ids.index(i) for i in ref.ids]
        assert sorted(mine.ids) == sorted(ref.ids)
        assert mine.image[order] == pytest.approx(ref.image)
        assert mine.ground[order] == pytest.approx(ref.ground)
        assert tuple(mine.roles[k] for k in order) == ref.roles
        assert 6 <= mine.used.sum() <= 11


def test_strasbourg_conventions_by_reprojection(sxb):
    """DBAT's bundle orientations (of the whole block, tie points included) reproject each
    photo's control to 1.1–2.2 px with the top-left principal point; read as centre-based it
    would be hundreds of pixels off."""
    marks, control, project = sxb
    ref = importers.read_reference_eo(SXB / "reference_eo.csv")
    assert sorted(ref) == ["1", "2", "3", "4", "5"]
    wrong = Camera.from_dict({**project.camera_json, "principal_point_origin": "center"})
    for image, st in ref.items():
        pts = importers.dbat_control_points(marks, control, image, project.check_ids)
        control_only = replace(pts, ids=[p for p, u in zip(pts.ids, pts.used) if u],
                               image=pts.image[pts.used], ground=pts.ground[pts.used],
                               image_sigma=None, ground_sigma=None, roles=None)
        assert _rms_px(project.camera, control_only, st.rotation, st.position) < 2.5
        assert _rms_px(wrong, pts, st.rotation, st.position) > 100.0


def test_dbat_bad_files(tmp_path):
    f = tmp_path / "marks.txt"
    f.write_text("# id, image, x, y\n1, 1, 10.0\n")
    with pytest.raises(ResectError, match=r"marks.txt, line 2: expected 'id, image, x, y'"):
        importers.read_dbat_markpts(f)
    f.write_text("1, CP1, 0, 1, zero\n")
    with pytest.raises(ResectError, match=r"line 1: 'zero' is not a number"):
        importers.read_dbat_control(f)
    f.write_text("1, 0, 1, 0, 0.1, 0.1, 0.1\n2, 1, 1, 0\n")
    with pytest.raises(ResectError, match="line 2: some points have"):
        importers.read_dbat_control(f)
    x = tmp_path / "p.xml"
    x.write_text("<document><input></input></document>")
    with pytest.raises(ResectError, match="no <cameras><camera>"):
        importers.read_dbat_project(x)
    xml = (SXB / "sxb.xml").read_text()
    x.write_text(xml.replace("<K>0,0,0</K>", "<K>1e-5,0,0</K>")
                 .replace("<model>3</model>", "<model>1</model>"))
    with pytest.raises(ResectError, match="distortion model 1 is not supported"):
        importers.read_dbat_project(x)
    x.write_text(xml.replace("<pp>26.5770,38.8110</pp>", "<pp>26.5770</pp>"))
    with pytest.raises(ResectError, match="<pp> must hold 2"):
        importers.read_dbat_project(x)
    marks = importers.read_dbat_markpts(SXB / "markpts.txt")
    control = importers.read_dbat_control(SXB / "sxb-control.txt")
    with pytest.raises(ResectError, match="no marks for image '9'"):
        importers.dbat_control_points(marks, control, 9)


# ---------------------------------------------------------------------------- writing and CLI
def test_written_files_read_back(tmp_path, pm, sxb):
    marks, control, project = sxb
    for cam_json, pts, name in ((project.camera_json,
                                 importers.dbat_control_points(marks, control, 3, project.check_ids), "s"),
                                (pm.camera_json, pm.control_points(5), "p")):
        importers.write_camera_json(cam_json, tmp_path / f"{name}.json")
        back = Camera.from_json(tmp_path / f"{name}.json")
        assert back == Camera.from_dict(cam_json)
        from resect.core.control import write_csv

        write_csv(pts, tmp_path / f"{name}.csv")
        again = read_csv(tmp_path / f"{name}.csv")
        assert again.ids == pts.ids and again.roles == pts.roles
        assert again.image == pytest.approx(pts.image) and again.ground == pytest.approx(pts.ground)


def test_cli_import_photomodeler(tmp_path, capsys):
    out = tmp_path / "pm"
    assert _run(["import", "photomodeler", str(PM), "-o", str(out), "--image", "P8250023",
                 "--image", "4", "--fixed", str(FIXED), "--others", "check"]) == 0
    said = capsys.readouterr().out
    assert "P8250023_gcps.csv (4 control, 96 check)" in said
    pts = read_csv(out / "P8250025_gcps.csv")
    assert pts.unit == "px" and pts.used.sum() == 4 and pts.check.sum() == len(pts) - 4
    cam = json.loads((out / "camera.json").read_text())
    assert cam["principal_point"] == [3.6173, 2.6128]
    rows = (out / "stations.csv").read_text().splitlines()
    assert rows[0].startswith("image,name,X,Y,Z,omega,phi,kappa") and len(rows) == 3
    assert rows[1].split(",")[5:8] == ["-27.234", "-28.561", "-141.842"]  # ω φ κ of P8250023


def test_cli_import_dbat(tmp_path, capsys):
    out = tmp_path / "sxb"
    assert _run(["import", "dbat", str(SXB / "markpts.txt"), str(SXB / "sxb-control.txt"),
                 "--project", str(SXB / "sxb.xml"), "-o", str(out)]) == 0
    assert "image4_gcps.csv (8 control, 2 check)" in capsys.readouterr().out
    pts = read_csv(out / "image4_gcps.csv")
    assert {pid for pid, r in zip(pts.ids, pts.roles) if r == "check"} == {"351", "410"}
    assert pts.image_sigma == pytest.approx(np.full((len(pts), 2), 0.5))
    assert Camera.from_json(out / "camera.json") == importers.read_dbat_project(SXB / "sxb.xml").camera
    # --check overrides the project's check points; no camera without the project
    out2 = tmp_path / "sxb2"
    assert _run(["import", "dbat", str(SXB / "markpts.txt"), str(SXB / "sxb-control.txt"),
                 "--check", "317", "--image", "1", "-o", str(out2)]) == 0
    pts = read_csv(out2 / "image1_gcps.csv")
    assert pts.roles[pts.ids.index("317")] == "check" and pts.roles[pts.ids.index("410")] == "control"
    assert not (out2 / "camera.json").exists() and not (out2 / "image2_gcps.csv").exists()


def test_cli_import_bad_image_writes_nothing(tmp_path):
    out = tmp_path / "pm"
    with pytest.raises(ResectError, match="no image 'nope'"):
        _run(["import", "photomodeler", str(PM), "-o", str(out), "--image", "0", "--image", "nope"])
    assert not out.exists() or not any(out.iterdir())
    with pytest.raises(ResectError, match="--others: needs --fixed"):
        _run(["import", "photomodeler", str(PM), "-o", str(out), "--others", "check"])


def test_resect_command_line(tmp_path, capsys):
    """Through ``resect`` itself: exit 0 and the files; bad input one line on stderr, exit 2."""
    from resect.core import cli

    out = tmp_path / "sxb"
    assert cli.main(["import", "dbat", str(SXB / "markpts.txt"), str(SXB / "sxb-control.txt"),
                     "--project", str(SXB / "sxb.xml"), "--image", "2", "-o", str(out)]) == 0
    assert (out / "image2_gcps.csv").exists() and (out / "camera.json").exists()
    capsys.readouterr()
    assert cli.main(["import", "photomodeler", str(SXB / "markpts.txt"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("resect: error: ") and err.count("\n") == 1 and "Traceback" not in err
