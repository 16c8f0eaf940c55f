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
# With GDAL's exceptions off, as QGIS runs it, and on, as the core's readers leave them inside
# their calls: a file GDAL cannot open, and one it opens but cannot decode to its end (cut short,
# which GDAL would otherwise show with missing rows and an "IReadBlock failed" on every render).
@pytest.fixture(params=[False, True], ids=["gdal-exceptions-off", "gdal-exceptions-on"])
def gdal_mode(request):
    """GDAL's exception mode during the test (QGIS runs without; the core's DEM reading switches
    them on), the process's own restored afterwards."""
    from osgeo import gdal

    before = gdal.GetUseExceptions()
    (gdal.UseExceptions if request.param else gdal.DontUseExceptions)()
    yield request.param
    (gdal.UseExceptions if before else gdal.DontUseExceptions)()


def _cut(path, fraction=3):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // fraction])
    return path


def _hostile_image(example, tmp_path, name):
    """The file called ``name`` and a word its message must say about the cause."""
    if name == "text.jpg":
        return write(tmp_path, name, "this is not an image\n"), "not recognized"
    if name == "empty.png":
        return write(tmp_path, name, b""), "not recognized"
    if name == "folder.tif":
        (tmp_path / name).mkdir()
        return tmp_path / name, "folder"
    if name == "cut.png":
        return _cut(write(tmp_path, name, (example / "photo.png").read_bytes())), "does not decode"
    if name in ("cut.jpg", "cut.tif"):
        from osgeo import gdal

        driver = "JPEG" if name.endswith(".jpg") else "GTiff"
        options = ["COMPRESS=DEFLATE"] if driver == "GTiff" else []
        gdal.Translate(str(tmp_path / name), str(example / "photo.png"), format=driver,
                       creationOptions=options)
        return _cut(tmp_path / name), "does not decode"
    return tmp_path / name, "no such file"


@pytest.mark.parametrize("name", ["missing.tif", "folder.tif", "text.jpg", "empty.png", "cut.png", "cut.jpg",
                                  "cut.tif"])
def test_an_image_that_cannot_be_used(loaded, full_iface, example, tmp_path, name, gdal_mode):
    """The image shown, its pairs and its camera stay; the message names the file and the cause,
    and GDAL's exception mode is the one QGIS (or the caller) had."""
    from osgeo import gdal

    path, cause = _hostile_image(example, tmp_path, name)
    before = state(loaded)
    assert loaded.set_image(str(path)) is False
    messages = full_iface.messages()
    assert len(messages) == 1 and messages[0][2] == CRITICAL, messages
    text = messages[0][1]
    assert name in text and cause in text, text
    assert "Traceback" not in text and "\n" not in text
    assert state(loaded) == before
    assert bool(gdal.GetUseExceptions()) == gdal_mode
    assert loaded.set_image(str(example / "photo.png")) is True  # the good image still opens


def test_a_failed_image_keeps_the_undo_history(loaded, full_iface, tmp_path):
    """An undo after a refused image still takes back the last pair made on the image shown."""
    undo = loaded.undo_stack
    undo.clear()
    loaded.clear_pairs()
    assert undo.canUndo() and loaded.model.rowCount() == 0
    assert loaded.set_image(str(write(tmp_path, "text.jpg", "no image"))) is False
    undo.undo()
    assert len(loaded.model.pairs()) == 4


def test_a_refused_image_from_the_dialog_keeps_the_layer_choice(loaded, full_iface, tmp_path, monkeypatch):
    """Open image… with a file that cannot be opened: the image layer chosen for the image shown
    is still chosen (the image, its pairs and the choice agree)."""
    from qgis.core import QgsProject, QgsRasterLayer
    from qgis.PyQt.QtWidgets import QFileDialog

    layer = QgsRasterLayer(loaded.image_path(), "photo")
    assert layer.isValid()
    QgsProject.instance().addMapLayer(layer)
    loaded.inputs.image_layer.setLayer(layer)
    assert loaded.inputs.image_layer.currentLayer() is layer
    bad = write(tmp_path, "text.jpg", "no image")
    monkeypatch.setattr(QFileDialog, "getOpenFileName", lambda *a, **k: (str(bad), ""))
    loaded.ask_open_image()
    assert len(full_iface.messages()) == 1
    assert loaded.inputs.image_layer.currentLayer() is layer
    assert len(loaded.model.pairs()) == 4
