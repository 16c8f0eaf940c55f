"""Hostile files in QGIS: every file the plugin reads — a .points file, a GCP CSV, a camera JSON,
the image — that cannot be used gives one message in the bar naming the file and the cause, and
changes nothing: the pair table, its undo history, the camera and the image stay as they were.
"""

import json
import os

import pytest
from qgis.core import Qgis, QgsCoordinateReferenceSystem, QgsFeature, QgsGeometry, QgsPointXY, QgsVectorLayer
from resect.plugin.control_layer import crs_wkt

HEADER = "mapX,mapY,sourceX,sourceY,enable,dX,dY,residual"
CRITICAL = int(Qgis.MessageLevel.Critical)


# ------------------------------------------------------------------------------ helpers
@pytest.fixture()
def loaded(dock, example, control_layer, full_iface):
    """The window with the example's image, camera, control layer and its four pairs imported."""
    dock.set_image(str(example / "photo.png"))
    assert dock.load_camera(str(example / "photo.camera.json"))
    dock.set_control_layer(control_layer, "pid", "")
    assert dock.import_csv(str(example / "gcps.csv"))
    assert len(dock.model.pairs()) == 4
    full_iface.messageBar().clearWidgets()
    return dock


def state(dock):
    """What a failed read must leave as it was."""
    stack = dock.undo_stack
    return (dock.model.pairs(), stack.count(), stack.index(), dock.inputs.camera_dict(None),
            dock.image_path(), dock.image_canvas.image_size())


def refused(dock, iface, read, path, *causes):
    """``read(path)`` fails with one critical message naming the file and ``causes``; nothing changed."""
    before = state(dock)
    iface.messageBar().clearWidgets()
    assert read(str(path)) is False
    messages = iface.messages()
    assert len(messages) == 1, messages
    _, text, level = messages[0]
    assert level == CRITICAL, messages
    assert os.path.basename(str(path)) in text, text
    for cause in causes:
        assert cause in text, (cause, text)
    assert "Traceback" not in text and "\n" not in text
    assert state(dock) == before
    return text


def write(folder, name, content):
    path = folder / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


# ------------------------------------------------------------------------------ .points
@pytest.mark.parametrize("name, content, causes", [
    ("missing.points", None, ["cannot read", "No such file"]),
    ("folder.points", "folder", ["cannot read"]),
    ("binary.points", b"\xff\xfe\x00\x81garbage\x00\x9f", ["not UTF-8 text"]),
    ("empty.points", "", ["no header line"]),
    ("header.points", "id,x,y\n1,2,3\n", ["not a Georeferencer header"]),
    ("word.points", f"{HEADER}\n36589.41,25273.32,288.5,minus 10,1,0,0,0\n", ["sourceY is not a number"]),
    ("huge.points", f"{HEADER}\n1e400,25273.32,288.5,-10,1,0,0,0\n", ["is not finite"]),
    ("fields.points", f"{HEADER}\n36589.41,25273.32\n", ["fields"]),
])
def test_a_bad_points_file(loaded, full_iface, tmp_path, name, content, causes):
    if content == "folder":
        (tmp_path / name).mkdir()
        path = tmp_path / name
    elif content is None:
        path = tmp_path / name
    else:
        path = write(tmp_path, name, content)
    refused(loaded, full_iface, loaded.import_points, path, *causes)


def test_a_points_file_that_cannot_go_into_the_control_crs(dock, full_iface, tmp_path, qgis_new_project):
    """Coordinates QGIS cannot transform into the control layer's CRS: one message, no exception."""
    from qgis.core import QgsProject

    layer = QgsVectorLayer("Point?crs=EPSG:32632&field=pid:string&field=z:double", "utm", "memory")
    feats = []
    for pid, x, y in (("P1", 500000.0, 5000000.0), ("P2", 501000.0, 5001000.0)):
        f = QgsFeature(layer.fields())
        f.setAttributes([pid, 10.0])
        f.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(x, y)))
        feats.append(f)
    layer.dataProvider().addFeatures(feats)
    QgsProject.instance().addMapLayer(layer)
    dock.set_control_layer(layer, "pid", "z")
    wkt = crs_wkt(QgsCoordinateReferenceSystem("EPSG:4326"))
    path = write(tmp_path, "far.points", f"#CRS: {wkt}\n{HEADER}\n1e300,-1e300,10,-20,1,0,0,0\n")
    text = refused(dock, full_iface, dock.import_points, path, "cannot transform")
    assert "EPSG:32632" in text or "control layer" in text


# ------------------------------------------------------------------------------ GCP CSV
@pytest.mark.parametrize("name, content, causes", [
    ("missing.csv", None, ["cannot read", "No such file"]),
    ("folder.csv", "folder", ["cannot read"]),
    ("binary.csv", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xff", ["not UTF-8 text"]),
    ("empty.csv", "", []),
    ("columns.csv", "name,a,b\nx,1,2\n", []),
    ("word.csv", "id,col,row,X,Y,Z\n1,10,twenty,36589.41,25273.32,2195.17\n", ["row"]),
    ("huge.csv", "id,col,row,X,Y,Z\n1,10,20,1e400,25273.32,2195.17\n", ["X"]),
    ("nan.csv", "id,col,row,X,Y,Z\n1,10,20,nan,25273.32,2195.17\n", ["X"]),
])
def test_a_bad_gcp_csv(loaded, full_iface, tmp_path, name, content, causes):
    if content == "folder":
        (tmp_path / name).mkdir()
        path = tmp_path / name
    elif content is None:
        path = tmp_path / name
    else:
        path = write(tmp_path, name, content)
    refused(loaded, full_iface, loaded.import_csv, path, *causes)


# ------------------------------------------------------------------------------ camera JSON
@pytest.mark.parametrize("name, content, causes", [
    ("missing.json", None, ["No such file"]),
    ("folder.json", "folder", []),
    ("binary.json", b"\xff\xd8\xff\xe0\x00\x10JFIF\x00", []),
    ("broken.json", '{"focal_length": 35,', []),
    ("list.json", "[1, 2, 3]", []),
    ("word.json", '{"focal_length": "thirty-five"}', ["focal_length"]),
    ("nan.json", '{"focal_length": NaN}', ["focal_length"]),
    ("huge.json", '{"focal_length": 1e400}', ["focal_length"]),
    ("negative.json", '{"focal_length": -35}', ["focal_length"]),
    ("none.json", "{}", ["focal_length"]),
    ("pixels.json", json.dumps({"focal_length": 35, "pixel_size": [0.01, -0.01], "width": 10, "height": 10}),
     ["pixel_size"]),
])
def test_a_bad_camera_json(loaded, full_iface, tmp_path, name, content, causes):
    if content == "folder":
        (tmp_path / name).mkdir()
        path = tmp_path / name
    elif content is None:
        path = tmp_path / name
    else:
        path = write(tmp_path, name, content)
    refused(loaded, full_iface, loaded.load_camera, path, *causes)


# ------------------------------------------------------------------------------ the image
# Known failures, kept strict so that the fix shows (the image is opened by dock.py and
# image_canvas.py).  With GDAL's exceptions off, as QGIS runs it, pixel_vrt() lets a ValueError
# through ("Received a NULL pointer": gdal.Translate given the None of a failed Open; it catches
# RuntimeError only) into QGIS's error dialog; with them on, the failed open has already cleared
# the image shown and switched the pair table away from its pairs, and the message names no
# cause.  An image GDAL opens but cannot decode (cut short) is shown without a word while every
# render prints GDAL's "ERROR 1: … IReadBlock failed".
CANNOT_OPEN = pytest.mark.xfail(strict=True, reason="a failed open raises (exceptions off) or clears the "
                                "image and its pairs (exceptions on)")
CANNOT_DECODE = pytest.mark.xfail(strict=True, reason="an image cut short opens without a message")


@pytest.fixture(params=[False, True], ids=["gdal-exceptions-off", "gdal-exceptions-on"])
def gdal_mode(request):
    """GDAL's exception mode during the test (QGIS runs without; the core's DEM reading switches
    them on), the process's own restored afterwards."""
    from osgeo import gdal

    before = gdal.GetUseExceptions()
    (gdal.UseExceptions if request.param else gdal.DontUseExceptions)()
    yield request.param
    (gdal.UseExceptions if before else gdal.DontUseExceptions)()


def _hostile_image(example, tmp_path, name):
    if name == "text.jpg":
        return write(tmp_path, name, "this is not an image\n")
    if name == "empty.png":
        return write(tmp_path, name, b"")
    if name == "cut.png":
        data = (example / "photo.png").read_bytes()
        return write(tmp_path, name, data[: len(data) // 3])
    return tmp_path / name


@pytest.mark.parametrize("name", [pytest.param("missing.tif", marks=CANNOT_OPEN),
                                  pytest.param("text.jpg", marks=CANNOT_OPEN),
                                  pytest.param("empty.png", marks=CANNOT_OPEN),
                                  pytest.param("cut.png", marks=CANNOT_DECODE)])
def test_an_image_that_cannot_be_used(loaded, full_iface, example, tmp_path, name, gdal_mode):
    """The image shown, its pairs and its camera stay; the message names the file."""
    path = _hostile_image(example, tmp_path, name)
    before = state(loaded)
    loaded.set_image(str(path))
    messages = full_iface.messages()
    assert len(messages) == 1 and messages[0][2] == CRITICAL, messages
    assert name in messages[0][1]
    assert state(loaded) == before
