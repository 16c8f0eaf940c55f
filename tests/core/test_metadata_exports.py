"""Exports for blocks of images, each parsed back with an independent reader (csv, json).

The angles are checked against the geometry they must describe (view direction and image top
built in this file), not against the code that wrote them.
"""

import csv
import io
import json
import struct

import numpy as np
import pytest
from pyproj import CRS
from resect.core.errors import ResectError
from resect.core.metadata import export
from resect.core.rotation import angles_from_matrix, rot_z, small_rotation


def scene(alpha, tilt):
    """R_enu for a camera whose image top points ``alpha``° east of north, tilted ``tilt``° forward."""
    a = np.radians(alpha)
    top = np.array([np.sin(a), np.cos(a), 0.0])
    back = np.array([0.0, 0.0, 1.0])
    right = np.cross(top, back)
    return small_rotation(right * np.radians(tilt)) @ np.column_stack([right, top, back])


def make_report(name, alpha=30.0, tilt=5.0, x=500000.0, epsg=32632):
    R_enu = scene(alpha, tilt)
    R = rot_z(np.radians(0.4)) @ R_enu
    phi, omega, kappa = np.degrees(angles_from_matrix(R, "pok"))
    crs = CRS.from_epsg(epsg)
    return {
        "image": name, "method": "collinearity", "n_points": 6, "n_used": 6,
        "position": [x + 0.123456789, 5000000.987654321, 1234.5678901],
        "position_std": [0.011, 0.013, 0.025], "position_std_enu": [0.0111, 0.0129, 0.025],
        "rotation_matrix": R.tolist(),
        "angles": {"convention": "pok", "unit": "deg", "phi": phi, "omega": omega, "kappa": kappa},
        "angles_std": {"convention": "pok", "unit": "deg", "phi": 0.002, "omega": 0.003, "kappa": 0.004},
        "sigma0": 0.0035,
        "camera": {"focal_length": 50.0, "principal_point": [0.01, -0.02], "pixel_size": [0.005, 0.005],
                   "width": 6000, "height": 4000,
                   "distortion": {"k1": 1e-5, "k2": -2e-8, "k3": 0.0, "p1": 0.0, "p2": 0.0}, "name": "cam A"},
        "crs": {"wkt": crs.to_wkt(), "epsg": epsg, "name": crs.name}, "frame": "local",
        "position_wgs84": {"lat": 45.1234567891, "lon": 9.0000015, "h": 1280.25},
        "attitude": {"enu": {"rotation_matrix": R_enu.tolist()}},
    }


BLOCK = [make_report("DJI_0001.JPG", 10.0, 0.0), make_report("DJI_0002.JPG", 100.0, 20.0, x=500100.0),
         make_report("DJI_0003.JPG", 275.0, 45.0, x=500200.0)]


def Rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_geotxt(tmp_path):
    out = tmp_path / "geo.txt"
    text = export(BLOCK, "geotxt", out)
    assert out.read_text() == text
    lines = text.splitlines()
    assert lines[0] == "EPSG:32632"
    for rep, line in zip(BLOCK, lines[1:]):
        f = line.split()
        assert f[0] == rep["image"] and len(f) == 9
        assert [float(v) for v in f[1:4]] == rep["position"]  # full precision
        yaw, pitch, roll = (float(v) for v in f[4:7])
        # ODM/Pix4D: yaw = azimuth of the image top; pitch = tilt from nadir; no roll here
        alpha, tilt = {"DJI_0001.JPG": (10, 0), "DJI_0002.JPG": (100, 20), "DJI_0003.JPG": (275, 45)}[f[0]]
        assert (yaw, pitch, roll) == pytest.approx((alpha, tilt, 0.0), abs=1e-9)
        se, sn, su = rep["position_std_enu"]
        assert float(f[7]) == pytest.approx(np.sqrt((se * se + sn * sn) / 2)) and float(f[8]) == su


def test_geotxt_refusals():
    with pytest.raises(ResectError, match="another CRS"):
        export([BLOCK[0], make_report("B.JPG", epsg=32633)], "geotxt")
    with pytest.raises(ResectError, match="contains spaces"):
        export([make_report("my photo.jpg")], "geotxt")
    cart = make_report("C.JPG")
    cart.update(crs=None, frame="cartesian", attitude=None, position_wgs84=None)
    with pytest.raises(ResectError, match="no CRS"):
        export([cart], "geotxt")
    with pytest.raises(ResectError, match="more than one report"):
        export([BLOCK[0], BLOCK[0]], "geotxt")
    with pytest.raises(ResectError, match="unknown format"):
        export(BLOCK, "kml")


def _read_metashape(text):
    lines = text.splitlines()
    start = int(next(line for line in lines if "Start import at row:" in line)
                .split("Start import at row:")[1].split(";")[0])
    rows = list(csv.reader(io.StringIO("\n".join(lines[start - 1:]))))
    header = next(csv.reader([lines[start - 2]]))
    return lines, header, rows


def test_metashape_opk(tmp_path):
    text = export(BLOCK, "metashape", tmp_path / "ref.csv")
    lines, header, rows = _read_metashape(text)
    assert "# Coordinate System: WGS 84 / UTM zone 32N (EPSG::32632)" in lines
    assert header[:10] == ["Label", "X", "Y", "Z", "X_accuracy", "Y_accuracy", "Z_accuracy",
                           "Omega", "Phi", "Kappa"]
    assert len(rows) == 3
    for rep, row in zip(BLOCK, rows):
        assert row[0] == rep["image"] and [float(v) for v in row[1:4]] == rep["position"]
        assert [float(v) for v in row[4:7]] == pytest.approx(rep["position_std"])
        om, ph, ka = np.radians([float(v) for v in row[7:10]])
        # PATB / Metashape: R = Rx(ω)·Ry(φ)·Rz(κ) maps image vectors to the CRS grid
        assert np.allclose(Rx(om) @ Ry(ph) @ Rz(ka), rep["rotation_matrix"], atol=1e-12)
        assert all(0 < float(v) < 0.01 for v in row[10:13])


def test_metashape_ypr(tmp_path):
    text = export(BLOCK[:1], "metashape", tmp_path / "ref.csv", angles="ypr")
    lines, header, rows = _read_metashape(text)
    assert header[7:10] == ["Yaw", "Pitch", "Roll"]
    assert [float(v) for v in rows[0][7:10]] == pytest.approx([10.0, 0.0, 0.0], abs=1e-9)
    with pytest.raises(ResectError, match="metashape format only"):
        export(BLOCK, "geotxt", angles="ypr")


def test_geopose(tmp_path):
    one = json.loads(export(BLOCK[1], "geopose", tmp_path / "pose.json"))
    assert set(one) == {"id", "position", "angles"} and one["id"] == "DJI_0002.JPG"
    assert one["position"] == {"lat": 45.1234567891, "lon": 9.0000015, "h": 1280.25}
    many = json.loads(export(BLOCK, "geopose", tmp_path / "poses.json"))
    assert [p["id"] for p in many] == [r["image"] for r in BLOCK]
    for rep, pose in zip(BLOCK, many):
        a = pose["angles"]
        M = Rz(np.radians(a["yaw"])) @ Ry(np.radians(a["pitch"])) @ Rx(np.radians(a["roll"]))
        R_enu = np.array(rep["attitude"]["enu"]["rotation_matrix"])
        # the rotated inner frame: x = viewing direction, z = top of the image, in East-North-Up
        assert np.allclose(M[:, 0], -R_enu[:, 2], atol=1e-9)
        assert np.allclose(M[:, 2], R_enu[:, 1], atol=1e-9)


def test_stac(tmp_path):
    item = json.loads(export(BLOCK[2], "stac", tmp_path / "item.json"))
    assert item["type"] == "Feature" and item["stac_version"] == "1.0.0"
    pers = "https://stac-extensions.github.io/perspective-imagery/v1.0.0/schema.json"
    assert pers in item["stac_extensions"]
    p = item["properties"]
    rep = BLOCK[2]
    assert p["pers:perspective_center"] == rep["position"] and p["pers:crs"] == 32632
    io_ = p["pers:interior_orientation"]
    assert io_["focal_length"] == 50.0 and io_["pixel_spacing"] == [0.005, 0.005]
    assert io_["sensor_array_dimensions"] == [6000, 4000] and io_["principal_point_offset"] == [0.01, -0.02]
    M = np.array(p["pers:rotation_matrix"]).reshape(3, 3)
    # the extension's matrix rotates the spatial CRS onto the image system: M·(P − C) ∝ (x, y, −f)
    v = np.array([3.0, -2.0, -50.0])
    P = np.array(rep["position"]) + 7.5 * np.array(rep["rotation_matrix"]) @ v
    assert np.allclose(M @ (P - rep["position"]) / 7.5, v)
    assert item["geometry"] == {"type": "Point", "coordinates": [9.0000015, 45.1234567891, 1280.25]}
    assert p["datetime"] and p["resect:datetime_is_export_time"] is True
    assert p["pers:vertical_crs"] == 4979  # UTM 32N is 2-D: Z is the ellipsoidal height on WGS 84
    coll = json.loads(export(BLOCK, "stac", tmp_path / "items.json"))
    assert coll["type"] == "FeatureCollection"
    assert [f["id"] for f in coll["features"]] == [r["image"] for r in BLOCK]


def test_labels_from_report_file_names(tmp_path):
    paths = []
    for k, rep in enumerate(BLOCK[:2]):
        r = dict(rep)
        r.pop("image")
        path = tmp_path / f"IMG_{k}.JPG.json"
        path.write_text(json.dumps(r))
        paths.append(path)
    lines = export(paths, "geotxt").splitlines()
    assert [line.split()[0] for line in lines[1:]] == ["IMG_0.JPG", "IMG_1.JPG"]
    r = dict(BLOCK[0])
    r.pop("image")
    pose = json.loads(export([r], "geopose"))
    assert pose["id"] == "image_1"


def jpeg_with_capture_time(path, when=b"2024:05:06 07:08:09", offset=None):
    """SOI, an EXIF APP1 (IFD0 → EXIF IFD: DateTimeOriginal, OffsetTimeOriginal), SOS, EOI."""
    tags = [(36867, when + b"\x00")] + ([(36881, offset + b"\x00")] if offset else [])
    exif_at = 8 + 2 + 12 + 4
    data_at = exif_at + 2 + 12 * len(tags) + 4
    exif_ifd, values = b"", b""
    for tag, value in tags:
        exif_ifd += struct.pack("<HHII", tag, 2, len(value), data_at + len(values))
        values += value
    ifd0 = struct.pack("<H", 1) + struct.pack("<HHII", 34665, 4, 1, exif_at) + struct.pack("<I", 0)
    block = (b"II" + struct.pack("<HI", 42, 8) + ifd0
             + struct.pack("<H", len(tags)) + exif_ifd + struct.pack("<I", 0) + values)
    body = b"Exif\x00\x00" + block
    path.write_bytes(b"\xff\xd8\xff\xe1" + struct.pack(">H", len(body) + 2) + body
                     + b"\xff\xda\x00\x04\x00\x00\x12\x34\xff\xd9")


def test_stac_datetime_from_the_image_and_the_vertical_crs(tmp_path):
    report = tmp_path / "DJI_0001.JPG.json"
    report.write_text(json.dumps(BLOCK[0]))
    jpeg_with_capture_time(tmp_path / "DJI_0001.JPG", offset=b"+02:00")
    p = json.loads(export([report], "stac"))["properties"]
    assert p["datetime"] == "2024-05-06T07:08:09+02:00"
    assert "OffsetTimeOriginal" in p["resect:datetime_source"]
    assert "resect:datetime_is_export_time" not in p
    jpeg_with_capture_time(tmp_path / "DJI_0001.JPG")
    p = json.loads(export([report], "stac"))["properties"]
    assert p["datetime"] == "2024-05-06T07:08:09Z" and "taken as UTC" in p["resect:datetime_source"]
    # a compound CRS: its vertical part
    rep = make_report("x.jpg")
    wkt = CRS.from_user_input("EPSG:32632+5783").to_wkt()
    rep["crs"] = {"wkt": wkt, "epsg": None, "name": "UTM + DHHN2016"}
    assert json.loads(export([rep], "stac"))["properties"]["pers:vertical_crs"] == 5783


def test_labels_not_from_an_image_key_are_said_so(tmp_path, capsys):
    """A label from a report file's name (or made up) is one sentence in ``notes`` and, from
    `resect export`, a note on stderr (standard output may be the export); labels from an
    'image' key are not mentioned."""
    from resect.core.cli import main

    paths = []
    for k, rep in enumerate(BLOCK):
        r = dict(rep)
        if k < 2:
            r.pop("image")
        path = tmp_path / f"IMG_{k}.JPG.json"
        path.write_text(json.dumps(r))
        paths.append(path)
    notes = []
    export(paths, "geotxt", notes=notes)
    assert len(notes) == 1
    assert "IMG_0.JPG (from IMG_0.JPG.json), IMG_1.JPG (from IMG_1.JPG.json)" in notes[0]
    assert "report file names" in notes[0] and "'image'" in notes[0] and "DJI_0003" not in notes[0]
    notes = []
    export([paths[2]], "geotxt", notes=notes)
    assert notes == []
    made_up = dict(BLOCK[0])
    made_up.pop("image")
    notes = []
    export([made_up], "geopose", notes=notes)
    assert len(notes) == 1 and "image_1" in notes[0] and "made up" in notes[0]

    assert main(["export", *map(str, paths), "--to", "geotxt"]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines()[1].split()[0] == "IMG_0.JPG" and "note" not in out
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("resect: note: image names taken from the report file names")
    assert main(["export", str(paths[2]), "--to", "geotxt", "-o", str(tmp_path / "geo.txt")]) == 0
    assert "note" not in capsys.readouterr().err
