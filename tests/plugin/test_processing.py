"""The Processing algorithms under processing.run in a real QGIS (offscreen, pytest-qgis).

The outputs are compared with the core's own (``resect solve --format json``) for the textbook
example; bad parameters must give their one-line message through QgsProcessingException.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from qgis.core import (
    QgsApplication,
    QgsCoordinateReferenceSystem,
    QgsFeature,
    QgsGeometry,
    QgsPoint,
    QgsPointXY,
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingFeedback,
    QgsVectorFileWriter,
    QgsVectorLayer,
    QgsWkbTypes,
)
from resect.core import solve
from resect.core.camera import Camera
from resect.core.cli import main as cli_main
from resect.core.control import read_csv

ROOT = Path(__file__).resolve().parents[2]
TEXTBOOK = ROOT / "resources" / "examples" / "textbook"
GCPS = TEXTBOOK / "gcps.csv"
CAMERA = TEXTBOOK / "camera.json"
PIXEL_CAMERA = TEXTBOOK / "photo.camera.json"


def core_report(tmp_path, *extra, gcps=GCPS, camera=CAMERA):
    """The command line's report JSON for the same inputs."""
    out = tmp_path / "cli.json"
    assert cli_main(["solve", str(gcps), "--camera", str(camera), "--format", "json", "-o", str(out),
                     *extra]) == 0
    return json.loads(out.read_text(encoding="utf-8"))


def assert_same(a, b, path="report"):
    """Equal JSON trees; floats to 1e-12 relative (the same computation, maybe another parse)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), f"{path}: keys {sorted(a)} != {sorted(b)}"
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{path}: lengths differ"
        for k, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{k}]")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert isinstance(b, (int, float)) and math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15), \
            f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def csv_table(tmp_path, text=None):
    """The textbook CSV opened as QGIS's delimited-text table (comment lines dropped: the reader
    has no comment character), the way a user opens it from the browser."""
    src = text if text is not None else "\n".join(
        ln for ln in GCPS.read_text(encoding="utf-8").splitlines() if not ln.startswith("#"))
    path = tmp_path / "gcps_table.csv"
    path.write_text(src + "\n", encoding="utf-8")
    layer = QgsVectorLayer(f"file://{path}?type=csv&detectTypes=yes&geomType=none", "gcps", "delimitedtext")
    assert layer.isValid() and layer.featureCount() == 4
    return layer


def point_layer(tmp_path, *, z_in_geometry=True, crs="EPSG:32650", gpkg=True, pixel_camera=None):
    """The textbook points as a point layer: ground X, Y (and Z) in the geometry, image coordinates
    in fields pid/px/py (names the defaults do not guess), written to a GeoPackage."""
    points = read_csv(GCPS)
    image = points.image if pixel_camera is None else pixel_camera.photo_to_pixel(points.image)
    geom = "PointZ" if z_in_geometry else "Point"
    fields = "&field=pid:string&field=px:double&field=py:double"
    fields += "" if z_in_geometry else "&field=H:double"
    mem = QgsVectorLayer(f"{geom}?crs={crs}{fields}", "control", "memory")
    feats = []
    for pid, (x, y), (X, Y, Z) in zip(points.ids, image, points.ground):
        f = QgsFeature(mem.fields())
        if z_in_geometry:
            f.setGeometry(QgsGeometry(QgsPoint(X, Y, Z)))
            f.setAttributes([pid, float(x), float(y)])
        else:
            f.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(X, Y)))
            f.setAttributes([pid, float(x), float(y), float(Z)])
        feats.append(f)
    assert mem.dataProvider().addFeatures(feats)[0]
    if not gpkg:
        return mem
    path = str(tmp_path / "control.gpkg")
    opts = QgsVectorFileWriter.SaveVectorOptions()
    opts.driverName = "GPKG"
    err = QgsVectorFileWriter.writeAsVectorFormatV3(mem, path, mem.transformContext(), opts)
    assert err[0] == QgsVectorFileWriter.WriterError.NoError, err
    layer = QgsVectorLayer(path, "control", "ogr")
    assert layer.isValid() and layer.featureCount() == 4
    return layer


def run(processing, params, feedback=None):
    return processing.run("resect:resection", params, feedback=feedback)


# ------------------------------------------------------------------------------ provider
def test_provider_algorithms_and_help(processing):
    provider = QgsApplication.processingRegistry().providerById("resect")
    ids = sorted(a.id() for a in provider.algorithms())
    assert ids == ["resect:exportorientations", "resect:footprint", "resect:monoplot", "resect:ortho",
                   "resect:project", "resect:resection", "resect:writemetadata"]
    for alg in provider.algorithms():
        text = alg.shortHelpString()
        for phrase in ("top-left corner", "x right, y up", "maps image vectors to ground",
                       "R = Rφ·Rω·Rκ", "R = Rx(ω)·Ry(φ)·Rz(κ)"):
            assert phrase in text, (alg.id(), phrase)
        assert alg.flags() & QgsProcessingAlgorithm.Flag.FlagSupportsBatch
        assert alg.flags() & QgsProcessingAlgorithm.Flag.FlagCanCancel
        assert alg.group() and alg.displayName()


# ------------------------------------------------------------------------------ outputs = core
def test_table_report_equals_core(processing, tmp_path):
    out = tmp_path / "report.json"
    res = run(processing, {"INPUT": csv_table(tmp_path), "CAMERA": str(CAMERA), "REPORT": str(out)})
    report = json.loads(out.read_text(encoding="utf-8"))
    assert_same(report, core_report(tmp_path))
    assert res["REPORT"] == str(out)
    assert res["N_USED"] == 4 and res["CONVERGED"] is True
    assert res["SIGMA0"] == pytest.approx(report["sigma0"], rel=1e-15)


def test_gcp_csv_file_opk_gon_equals_core(processing, tmp_path):
    out = tmp_path / "report.json"
    run(processing, {"CONTROL_FILE": str(GCPS), "CAMERA": str(CAMERA), "ANGLES": "opk",
                     "ANGLE_UNIT": "gon", "METHOD": "collinearity", "REPORT": str(out)})
    report = json.loads(out.read_text(encoding="utf-8"))
    expected = core_report(tmp_path, "--angles", "opk", "--angle-unit", "gon", "--method", "collinearity")
    assert_same(report, expected)
    assert report["angles"]["convention"] == "opk" and report["angles"]["unit"] == "gon"


def test_residual_and_centre_layers(processing, tmp_path):
    """A point layer in EPSG:32650, FRAME auto: the layer's CRS goes to the core (local frame), as
    ``resect solve --crs EPSG:32650`` does; the layers carry the report's numbers."""
    layer = point_layer(tmp_path)
    out = tmp_path / "report.json"
    res = run(processing, {"INPUT": layer, "FIELD_ID": "pid", "FIELD_IMAGE_X": "px", "FIELD_IMAGE_Y": "py",
                           "IMAGE_UNIT": "mm", "CAMERA": str(CAMERA), "REPORT": str(out),
                           "RESIDUALS": str(tmp_path / "residuals.gpkg"),
                           "CENTRE": str(tmp_path / "centre.gpkg")})
    report = json.loads(out.read_text(encoding="utf-8"))
    expected = core_report(tmp_path, "--crs", "EPSG:32650")
    assert report["frame"] == "local" and report["crs"]["epsg"] == 32650
    # the CRS reaches the core as QGIS's WKT, the command line's as pyproj's: the same CRS
    assert report["crs"]["name"] == expected["crs"]["name"]
    report["crs"]["wkt"] = expected["crs"]["wkt"]
    assert_same(report, expected)
    points = read_csv(GCPS)

    residuals = QgsVectorLayer(res["RESIDUALS"], "r", "ogr")
    assert residuals.isValid() and residuals.featureCount() == 4
    assert residuals.crs() == QgsCoordinateReferenceSystem("EPSG:32650")
    assert QgsWkbTypes.hasZ(residuals.wkbType())
    by_id = {f["id"]: f for f in residuals.getFeatures()}
    for k, row in enumerate(report["residuals"]):
        f = by_id[row["id"]]
        for key in ("vx", "vy", "v"):
            assert f[key] == pytest.approx(row[key], rel=1e-12, abs=1e-15)
        assert f["use"] == "control"
        p = f.geometry().constGet()
        assert [p.x(), p.y(), p.z()] == pytest.approx(points.ground[k].tolist(), abs=1e-9)
    # |v| is the length of (vx, vy): not a copy of one of them
    f = by_id["2"]
    assert f["v"] == pytest.approx(math.hypot(f["vx"], f["vy"]), rel=1e-12)

    centre = QgsVectorLayer(res["CENTRE"], "c", "ogr")
    assert centre.featureCount() == 1 and centre.crs() == QgsCoordinateReferenceSystem("EPSG:32650")
    c = next(centre.getFeatures())
    p = c.geometry().constGet()
    assert [p.x(), p.y(), p.z()] == pytest.approx(report["position"], rel=1e-12)
    for k, name in enumerate(("Xs", "Ys", "Zs")):
        assert c[name] == pytest.approx(report["position"][k], rel=1e-12)
        assert c[f"std_{name}"] == pytest.approx(report["position_std"][k], rel=1e-12)
    for name in ("phi", "omega", "kappa"):
        assert c[name] == pytest.approx(report["angles"][name], rel=1e-12)
        assert c[f"std_{name}"] == pytest.approx(report["angles_std"][name], rel=1e-12)
    assert c["sigma0"] == pytest.approx(report["sigma0"], rel=1e-12)
    assert (c["convention"], c["angle_unit"], c["method"]) == ("pok", "deg", "collinearity")
    assert c["frame"] == "local"
    for name, value in (("lat", report["position_wgs84"]["lat"]), ("lon", report["position_wgs84"]["lon"]),
                        ("h_wgs84", report["position_wgs84"]["h"])):
        assert c[name] == pytest.approx(value, rel=1e-12)
    for name in ("yaw", "pitch", "roll"):
        assert c[name] == pytest.approx(report["attitude"]["enu"]["yaw_pitch_roll"][name], rel=1e-12)
    # the w-tests of the report's snooping section, per point
    w = {p["id"]: p for p in report["snooping"]["points"]}
    for pid, f in by_id.items():
        assert (f["wx"], f["wy"]) == pytest.approx((w[pid]["wx"], w[pid]["wy"]), rel=1e-12)


def test_point_layer_z_from_field_equals_geometry_z(processing, tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    (tmp_path / "z").mkdir()
    base = {"FIELD_ID": "pid", "FIELD_IMAGE_X": "px", "FIELD_IMAGE_Y": "py", "IMAGE_UNIT": "mm",
            "CAMERA": str(CAMERA)}
    run(processing, {**base, "INPUT": point_layer(tmp_path), "REPORT": str(a)})
    run(processing, {**base, "INPUT": point_layer(tmp_path / "z", z_in_geometry=False), "FIELD_Z": "H",
                     "REPORT": str(b)})
    assert_same(json.loads(a.read_text()), json.loads(b.read_text()))
    # without FIELD_Z the 2-D layer's Z field is not named Z: a clear message, not a guess
    with pytest.raises(QgsProcessingException, match="no ground Z"):
        run(processing, {**base, "INPUT": point_layer(tmp_path / "z", z_in_geometry=False, gpkg=False)})


def test_pixel_coordinates(processing, tmp_path):
    """col/row fields with the pixel camera: the same pose as the photo-mm input."""
    cam = Camera.from_json(PIXEL_CAMERA)
    out = tmp_path / "px.json"
    run(processing, {"INPUT": point_layer(tmp_path, pixel_camera=cam), "FIELD_ID": "pid",
                     "FIELD_IMAGE_X": "px", "FIELD_IMAGE_Y": "py", "IMAGE_UNIT": "px", "FRAME": "cartesian",
                     "CAMERA": str(PIXEL_CAMERA), "REPORT": str(out)})
    report = json.loads(out.read_text())
    expected = solve(read_csv(GCPS), cam)
    assert report["position"] == pytest.approx(expected.position.tolist(), abs=1e-6)
    assert np.allclose(report["rotation_matrix"], expected.rotation, atol=1e-10)
    assert report["sigma0_px"] == pytest.approx(report["sigma0"] / 0.1, rel=1e-12)


def test_camera_values_override_json(processing, tmp_path):
    """As on the command line, single values override the camera JSON."""
    out = tmp_path / "f.json"
    run(processing, {"CONTROL_FILE": str(GCPS), "CAMERA": str(CAMERA), "FOCAL_LENGTH": 150.0,
                     "REPORT": str(out)})
    report = json.loads(out.read_text())
    assert report["camera"]["focal_length"] == 150.0
    assert_same(report, core_report(tmp_path, "--focal-length", "150"))


def test_batch_runs_are_independent(processing, tmp_path):
    """Batch mode runs one instance per row: two rows with other cameras, other results."""
    outs = []
    for k, f in enumerate((None, 152.0)):
        out = tmp_path / f"row{k}.json"
        run(processing, {"CONTROL_FILE": str(GCPS), "CAMERA": str(CAMERA), "FOCAL_LENGTH": f,
                         "REPORT": str(out)})
        outs.append(json.loads(out.read_text()))
    assert outs[0]["camera"]["focal_length"] == 153.24 and outs[1]["camera"]["focal_length"] == 152.0
    assert abs(outs[0]["position"][2] - outs[1]["position"][2]) > 1.0
    assert_same(outs[0], core_report(tmp_path))


def test_model_designer(processing, tmp_path):
    """A model with the resection as a child algorithm runs and exposes the report."""
    from qgis.core import (
        QgsProcessingModelAlgorithm,
        QgsProcessingModelChildAlgorithm,
        QgsProcessingModelChildParameterSource,
        QgsProcessingModelOutput,
    )

    model = QgsProcessingModelAlgorithm("resect_model", "tests")
    child = QgsProcessingModelChildAlgorithm("resect:resection")
    child.setChildId("resection")
    for name, value in (("CONTROL_FILE", str(GCPS)), ("CAMERA", str(CAMERA))):
        child.addParameterSources(name, [QgsProcessingModelChildParameterSource.fromStaticValue(value)])
    output = QgsProcessingModelOutput("report", "report")
    output.setChildId("resection")
    output.setChildOutputName("REPORT")
    child.setModelOutputs({"report": output})
    model.addChildAlgorithm(child)
    out = tmp_path / "model.json"
    res = processing.run(model, {"resection:report": str(out)})
    assert Path(res["resection:report"]) == out
    assert_same(json.loads(out.read_text()), core_report(tmp_path))


# ------------------------------------------------------------------------------ feedback
class Recorder(QgsProcessingFeedback):
    def __init__(self, cancel_after=None):
        super().__init__()
        self.values, self.cancel_after = [], cancel_after
        self.progressChanged.connect(self._record)

    def _record(self, value):
        self.values.append(value)
        if self.cancel_after is not None and value >= self.cancel_after:
            self.cancel()


def test_progress_reported(processing, tmp_path):
    feedback = Recorder()
    run(processing, {"INPUT": csv_table(tmp_path), "CAMERA": str(CAMERA),
                     "REPORT": str(tmp_path / "r.json")}, feedback)
    assert feedback.values[-1] == 100
    assert feedback.values == sorted(feedback.values) and len(set(feedback.values)) >= 5


def test_cancel_writes_nothing(processing, tmp_path):
    """Cancelled while reading the control points: no report written, no result."""
    out = tmp_path / "r.json"
    feedback = Recorder(cancel_after=2.0)  # the first feature moves the bar to 2.5 %
    res = run(processing, {"INPUT": csv_table(tmp_path), "CAMERA": str(CAMERA), "REPORT": str(out)}, feedback)
    assert feedback.isCanceled()
    assert not out.exists()
    assert "REPORT" not in res


# ------------------------------------------------------------------------------ bad parameters
BAD = [
    ({"CAMERA": None}, "camera: give a camera JSON (CAMERA) or the focal length (FOCAL_LENGTH)"),
    ({"CONTROL_FILE": str(GCPS)}, "give either INPUT (a point layer or table) or CONTROL_FILE (a GCP CSV), "
                                  "not both"),
    ({"FIELD_X": "X_1"}, "ground fields: choose both the X and the Y field, or neither"),
    ({"FIELD_Z": "nope"}, "ground Z field 'nope' is not in the layer"),
    ({"METHOD": "foo"}, "METHOD: unknown value 'foo' (use one of auto, pyramid, collinearity)"),
    ({"ANGLES": 1}, "ANGLES: unknown value 1 (use one of pok, opk)"),
    ({"IMAGE_UNIT": "px"}, "no image coordinate fields col, row (pixels) in the layer"),
    ({"FRAME": "local"}, "FRAME local: needs the CRS of the ground coordinates"),
    ({"MAX_ITERATIONS": 0}, "MAX_ITERATIONS: must be at least 1"),
    ({"FOCAL_LENGTH": "abc"}, "FOCAL_LENGTH: 'abc' is not a number"),
    ({"IMAGE_WIDTH": "12.5", "IMAGE_HEIGHT": "10"}, "IMAGE_WIDTH: '12.5' is not a whole number"),
    ({"CRS": "EPSG:999999"}, "CRS: 'EPSG:999999' is not a known CRS"),
    ({"PRINCIPAL_X": 0.1}, "camera: give both PRINCIPAL_X and PRINCIPAL_Y, or neither"),
    ({"CAMERA": "/nonexistent/camera.json"}, "CAMERA: /nonexistent/camera.json: no such file"),
    ({"IMAGE": "/nonexistent/photo.tif"}, "IMAGE: /nonexistent/photo.tif: no such file"),
]


@pytest.mark.parametrize("change, message", BAD, ids=[m.split(":")[0][:30] for _, m in BAD])
def test_bad_parameter_message(processing, tmp_path, change, message):
    params = {"INPUT": csv_table(tmp_path), "CAMERA": str(CAMERA), "REPORT": str(tmp_path / "r.json")}
    params.update(change)
    with pytest.raises(QgsProcessingException) as info:
        run(processing, params)
    assert message in str(info.value)
    assert "Traceback" not in str(info.value)
    assert not (tmp_path / "r.json").exists()


def test_bad_camera_json_message(processing, tmp_path):
    bad = tmp_path / "camera.json"
    bad.write_text('{"focal_length": -5}', encoding="utf-8")
    with pytest.raises(QgsProcessingException, match="focal_length must be a positive number"):
        run(processing, {"CONTROL_FILE": str(GCPS), "CAMERA": str(bad)})


def test_pixels_need_pixel_camera(processing, tmp_path):
    cam = Camera.from_json(PIXEL_CAMERA)
    with pytest.raises(QgsProcessingException, match=r"pixel coordinates \(col, row\) need the pixel size"):
        run(processing, {"INPUT": point_layer(tmp_path, pixel_camera=cam), "FIELD_IMAGE_X": "px",
                         "FIELD_IMAGE_Y": "py", "IMAGE_UNIT": "px", "CAMERA": str(CAMERA)})


def test_bad_cell_names_point_and_field(processing, tmp_path):
    """An OGR CSV (every field a string) with a typo: the message names the point and the field."""
    text = ("id,x,y,X,Y,Z\n1,-86.15,-68.99,36589.41,25273.32,2195.17\n"
            "2,-53.4o,82.21,37631.08,31324.51,728.69\n")
    path = tmp_path / "typo.csv"
    path.write_text(text, encoding="utf-8")
    layer = QgsVectorLayer(str(path), "typo", "ogr")
    assert layer.isValid()
    with pytest.raises(QgsProcessingException, match=r"point 2: field x is not a number \('-53.4o'\)"):
        run(processing, {"INPUT": layer, "CAMERA": str(CAMERA)})


def test_geometry_holding_image_coordinates_is_refused(processing, tmp_path):
    """The delimited-text trap: xField=X picks the photo x (field names are case-insensitive)."""
    path = tmp_path / "g.csv"
    path.write_text("\n".join(ln for ln in GCPS.read_text().splitlines() if not ln.startswith("#")) + "\n")
    layer = QgsVectorLayer(f"file://{path}?type=csv&detectTypes=yes&xField=X&yField=Y&zField=Z",
                           "g", "delimitedtext")
    assert layer.isValid() and layer.geometryType() == QgsWkbTypes.GeometryType.PointGeometry
    with pytest.raises(QgsProcessingException, match="point geometry holds the image coordinates"):
        run(processing, {"INPUT": layer, "CAMERA": str(CAMERA)})
    # naming the ground fields explicitly solves it
    out = tmp_path / "r.json"
    run(processing, {"INPUT": layer, "FIELD_X": "X_1", "FIELD_Y": "Y_1", "FIELD_Z": "Z",
                     "CAMERA": str(CAMERA), "REPORT": str(out)})
    assert_same(json.loads(out.read_text()), core_report(tmp_path))


def test_core_error_is_a_message(processing, tmp_path):
    """An error the core finds while solving (too few points) arrives as its one-line message."""
    rows = [ln for ln in GCPS.read_text().splitlines() if not ln.startswith(("#", "id"))]
    text = "id,x,y,X,Y,Z,use\n" + "\n".join(f"{ln},{1 if k < 2 else 0}" for k, ln in enumerate(rows))
    with pytest.raises(QgsProcessingException, match="2 usable point"):
        run(processing, {"INPUT": csv_table(tmp_path, text), "CAMERA": str(CAMERA)})


def test_robust_and_snooping_pass_through(processing, tmp_path):
    """ROBUST, the RANSAC settings and SNOOP reach solve(): the report equals the core's own."""
    from resect.core.report import to_dict

    out = tmp_path / "r.json"
    run(processing, {"CONTROL_FILE": str(GCPS), "CAMERA": str(CAMERA), "ROBUST": True, "SEED": 7,
                     "RANSAC_THRESHOLD": "0.05mm", "RANSAC_CONFIDENCE": 0.99, "SNOOP": "off",
                     "REPORT": str(out)})
    expected = to_dict(solve(read_csv(GCPS), Camera.from_json(CAMERA), robust=True, seed=7,
                             ransac_threshold="0.05mm", ransac_confidence=0.99, snoop="off"))
    report = json.loads(out.read_text())
    assert_same(report, json.loads(json.dumps(expected)))
    # the options took effect: a RANSAC section with the seed, no snooping section
    assert report["ransac"]["seed"] == 7 and report["ransac"]["confidence"] == 0.99
    assert "snooping" not in report and "snooping" in core_report(tmp_path)


BAD_OPTIONS = [
    ({"RANSAC_THRESHOLD": "2px"}, "RANSAC_THRESHOLD: applies to robust estimation; switch ROBUST on"),
    ({"SEED": 3}, "SEED: applies to robust estimation"),
    ({"SNOOP": "yes"}, "SNOOP: unknown value 'yes' (use one of flag, iterate, off)"),
    ({"IMAGE_SIGMA": -1}, "IMAGE_SIGMA: must be a positive number of mm"),
    ({"FRAME": "grid"}, "FRAME grid: needs the CRS of the ground coordinates"),
]


@pytest.mark.parametrize("change, message", BAD_OPTIONS, ids=[m.split(":")[0] for _, m in BAD_OPTIONS])
def test_bad_option_message(processing, tmp_path, change, message):
    with pytest.raises(QgsProcessingException) as info:
        run(processing, {"CONTROL_FILE": str(GCPS), "CAMERA": str(CAMERA), **change})
    assert message in str(info.value)


def test_frames(processing, tmp_path):
    """auto: an engineering CRS (the textbook GeoPackage's "Undefined Cartesian SRS") solves as
    cartesian; asking for local with it gives the core's message; CRS sets a table's CRS."""
    eng = QgsVectorLayer(str(TEXTBOOK / "control.gpkg"), "control", "ogr").crs()
    assert eng.isValid() and not eng.authid()
    base = {"FIELD_ID": "pid", "FIELD_IMAGE_X": "px", "FIELD_IMAGE_Y": "py", "IMAGE_UNIT": "mm",
            "CAMERA": str(CAMERA)}
    layer = point_layer(tmp_path, crs=eng.authid() or "", gpkg=False)
    layer.setCrs(eng)
    out = tmp_path / "eng.json"
    run(processing, {**base, "INPUT": layer, "REPORT": str(out)})
    assert_same(json.loads(out.read_text()), core_report(tmp_path))
    with pytest.raises(QgsProcessingException, match="is of type Engineering CRS"):
        run(processing, {**base, "INPUT": layer, "FRAME": "local"})
    # CRS names the real CRS of a layer whose own says nothing
    out = tmp_path / "named.json"
    run(processing, {**base, "INPUT": layer, "CRS": "EPSG:32650", "REPORT": str(out)})
    named = json.loads(out.read_text())
    assert named["frame"] == "local" and named["crs"]["epsg"] == 32650
    # a table has no CRS: CRS gives it one, FRAME grid solves in it
    out = tmp_path / "grid.json"
    run(processing, {"INPUT": csv_table(tmp_path), "CAMERA": str(CAMERA), "CRS": "EPSG:32650",
                     "FRAME": "grid", "REPORT": str(out)})
    report = json.loads(out.read_text())
    expected = core_report(tmp_path, "--crs", "EPSG:32650", "--frame", "grid")
    report["crs"]["wkt"] = expected["crs"]["wkt"]
    assert report["frame"] == "grid"
    assert_same(report, expected)
    # a layer already in a CRS: another CRS is refused, not applied
    with pytest.raises(QgsProcessingException, match="the input layer is in EPSG:32650, CRS says EPSG:4326"):
        run(processing, {**base, "INPUT": point_layer(tmp_path / "x", gpkg=False), "CRS": "EPSG:4326"})
