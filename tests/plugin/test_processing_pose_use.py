"""resect:project, resect:monoplot, resect:footprint and resect:ortho under processing.run in a real
QGIS (offscreen, pytest-qgis), and once through qgis_process.

A small synthetic world written here: a DEM GeoTIFF with a hill on a slope (EPSG:32632), a photo
of the camera's size, and a report JSON solved by the core from control points on that terrain
(local frame, with a covariance).  Every algorithm's output is compared with the core function
called directly on the same inputs; bad inputs must give one line and leave no output behind.
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from osgeo import gdal, osr
from qgis.core import (
    QgsApplication,
    QgsCoordinateReferenceSystem,
    QgsCoordinateTransform,
    QgsFeature,
    QgsGeometry,
    QgsPoint,
    QgsPointXY,
    QgsProcessingException,
    QgsProject,
    QgsRasterLayer,
    QgsVectorLayer,
    QgsWkbTypes,
)
from resect.core import ControlPoints, solve
from resect.core import report as core_report
from resect.core.camera import Camera, Distortion
from resect.core.dem import read_dem
from resect.core.footprint import footprint, to_geojson
from resect.core.monoplot import intersect
from resect.core.ortho import orthorectify
from resect.core.pose import Pose
from resect.core.projection import project
from resect.core.rotation import angles_from_matrix, rot_x, rot_z

gdal.UseExceptions()
ROOT = Path(__file__).resolve().parents[2]
QGIS_PROCESS = "/usr/bin/qgis_process.bin"
POSE_ALGORITHMS = ("resect:project", "resect:monoplot", "resect:footprint", "resect:ortho")

CAM = Camera(4.0, pixel_size=(0.01, 0.01), width=320, height=240, distortion=Distortion(k1=-1e-3, p1=2e-5))
X0, Y0, CELL, N = 500000.0, 5001000.0, 5.0, 200  # the DEM: upper-left corner, 5 m posts, 200 × 200
C_TRUE = np.array([500500.0, 4999950.0, 600.0])  # 50 m south of the DEM, looking north, 30° down
R_TRUE = rot_z(0.05) @ rot_x(np.radians(60))


def terrain(X, Y):
    return 200 + 0.03 * (X - X0) + 120 * np.exp(-((X - 500500) ** 2 + (Y - 5000500) ** 2) / (2 * 120.0**2))


def geotiff(path, arrays, gt, dtype, epsg=32632):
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


def truth_report():
    ang = np.degrees(angles_from_matrix(R_TRUE, "pok"))
    return {"resect_version": "0", "method": "collinearity", "converged": True, "iterations": 1,
            "n_points": 6, "n_used": 6, "position": C_TRUE.tolist(), "rotation_matrix": R_TRUE.tolist(),
            "angles": {"convention": "pok", "unit": "deg",
                       **dict(zip(("phi", "omega", "kappa"), map(float, ang)))},
            "camera": CAM.to_dict(), "parameters": ["Xs", "Ys", "Zs", "phi", "omega", "kappa"],
            "crs": {"wkt": QgsCoordinateReferenceSystem("EPSG:32632").toWkt(), "epsg": 32632},
            "frame": "grid"}


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """dem.tif, photo.tif and report.json (the core's solve from 7 × 7 control points on the terrain,
    those the true camera sees, their pixels with 0.3 px noise)."""
    tmp = tmp_path_factory.mktemp("pose_world")
    jj, ii = np.meshgrid(np.arange(N), np.arange(N))
    geotiff(tmp / "dem.tif", [terrain(X0 + (jj + 0.5) * CELL, Y0 - (ii + 0.5) * CELL)],
            (X0, CELL, 0, Y0, 0, -CELL), gdal.GDT_Float32)
    rng = np.random.default_rng(7)
    geotiff(tmp / "photo.tif", [rng.integers(0, 255, (CAM.height, CAM.width)).astype(np.uint8)], None,
            gdal.GDT_Byte)
    gx, gy = np.meshgrid(np.linspace(X0 + 50, X0 + 950, 7), np.linspace(Y0 - 950, Y0 - 50, 7))
    G = np.column_stack([gx.ravel(), gy.ravel(), terrain(gx.ravel(), gy.ravel())])
    seen = project(truth_report(), G)
    G = G[seen.ok]
    px = seen.pixels[seen.ok] + rng.normal(0, 0.3, (len(G), 2))
    points = ControlPoints(ids=[f"P{k}" for k in range(len(G))], image=px, ground=G, unit="px")
    (tmp / "report.json").write_text(core_report.to_json(solve(points, CAM, crs="EPSG:32632"), "pok", "deg"),
                                     encoding="utf-8")
    assert len(G) >= 10
    return {"dir": tmp, "dem": str(tmp / "dem.tif"), "photo": str(tmp / "photo.tif"),
            "report": str(tmp / "report.json"), "ground": G,
            "pose": Pose.from_report(str(tmp / "report.json"))}


def ground_points(G):
    """The control's ground points plus one behind the camera and one outside the frame."""
    extra = np.array([[500500.0, 4999700.0, 200.0], [502500.0, 5000500.0, 230.0]])
    ids = [f"G{k}" for k in range(len(G))] + ["behind", "aside"]
    return ids, np.vstack([G, extra])


IMAGE_PIXELS = np.array([[160.0, 120.0], [0.5, 0.5], [319.5, 0.5], [10.0, 230.0], [300.0, 200.0],
                         [160.0, 60.0], [80.0, 150.0], [250.0, 100.0], [160.0, 239.0]])


def memory_layer(kind, crs, fields, rows):
    layer = QgsVectorLayer(f"{kind}?crs={crs}" + "".join(f"&field={f}" for f in fields), "pts", "memory")
    feats = []
    for geom, attrs in rows:
        f = QgsFeature(layer.fields())
        if geom is not None:
            f.setGeometry(geom)
        f.setAttributes(attrs)
        feats.append(f)
    assert layer.dataProvider().addFeatures(feats)[0]
    return layer


def write_csv(path, header, ids, values):
    lines = [",".join(header)]
    lines += [",".join([pid, *(repr(float(v)) for v in row)]) for pid, row in zip(ids, values)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)


def is_null(value):
    """A NULL attribute: None, or QGIS 3.22's null QVariant."""
    return value is None or (callable(getattr(value, "isNull", None)) and value.isNull())


def features(layer):
    return {f["id"]: f for f in layer.getFeatures()}


def dem_layer(world):
    layer = QgsRasterLayer(world["dem"], "dem", "gdal")
    assert layer.isValid()
    return layer


# ------------------------------------------------------------------------------ the provider
def test_pose_algorithms_registered_with_help(processing):
    registry = QgsApplication.processingRegistry()
    for alg_id in POSE_ALGORITHMS:
        alg = registry.algorithmById(alg_id)
        assert alg is not None, alg_id
        text = alg.shortHelpString()
        for phrase in ("top-left corner", "report's CRS", "height system", "compound", "pixel centres"):
            assert phrase in text, (alg_id, phrase)
        assert alg.group() == "Image and ground" and alg.groupId() == "imageground"
    assert "behind_camera" in registry.algorithmById("resect:project").shortHelpString()
    monoplot = registry.algorithmById("resect:monoplot").shortHelpString()
    for status in ("above_horizon", "off_dem", "no_data", "below_dem"):
        assert status in monoplot
    assert "hidden behind terrain" in registry.algorithmById("resect:ortho").shortHelpString()


@pytest.mark.parametrize("alg_id", POSE_ALGORITHMS)
def test_dialogs_build(processing, qgis_iface, qtbot, monkeypatch, alg_id):
    from processing.gui.AlgorithmDialog import AlgorithmDialog
    from processing.gui.BatchAlgorithmDialog import BatchAlgorithmDialog

    monkeypatch.setattr(qgis_iface, "browserModel", lambda: None, raising=False)
    alg = QgsApplication.processingRegistry().algorithmById(alg_id)
    dialog = AlgorithmDialog(alg.create(), False, None)
    qtbot.addWidget(dialog)
    wrappers = dialog.mainWidget().wrappers
    inputs = [p.name() for p in alg.parameterDefinitions() if not p.isDestination()]
    assert inputs and all(name in wrappers for name in inputs)
    batch = BatchAlgorithmDialog(alg.create())
    qtbot.addWidget(batch)
    assert batch.mainWidget().tblParameters.rowCount() >= 1


@pytest.mark.parametrize("alg_id", POSE_ALGORITHMS)
def test_dialog_defaults_run(processing, qgis_iface, qtbot, monkeypatch, world, tmp_path, alg_id):
    """Only the required inputs filled in: the dialog's other values (NULL numbers, an empty CRS, the
    band's default, enum strings, temporary outputs) pass the checks and run."""
    from processing.gui.AlgorithmDialog import AlgorithmDialog
    from qgis.core import QgsProcessingContext

    monkeypatch.setattr(qgis_iface, "browserModel", lambda: None, raising=False)
    ids, G = ground_points(world["ground"])
    points = write_csv(tmp_path / "ground.csv", ["id", "X", "Y", "Z"], ids, G) if alg_id == "resect:project" \
        else write_csv(tmp_path / "image.csv", ["id", "col", "row"], ["a", "b"], IMAGE_PIXELS[:2])
    inputs = {"REPORT": world["report"], "DEM": world["dem"], "IMAGE": world["photo"], "INPUT": points}
    alg = QgsApplication.processingRegistry().algorithmById(alg_id)
    dialog = AlgorithmDialog(alg.create(), False, None)
    qtbot.addWidget(dialog)
    panel, context = dialog.mainWidget(), QgsProcessingContext()
    for name, value in inputs.items():
        if name in panel.wrappers and (name != "DEM" or alg_id != "resect:footprint"):
            panel.wrappers[name].setParameterValue(value, context)
    params = panel.createProcessingParameters()
    res = processing.run(alg_id, params)
    assert res and all(v is not None for v in res.values())


# ------------------------------------------------------------------------------ project
def assert_projection(layer, ids, expected, ground):
    assert layer.featureCount() == len(ids)
    assert layer.crs() == QgsCoordinateReferenceSystem("EPSG:32632") and QgsWkbTypes.hasZ(layer.wkbType())
    got = features(layer)
    for k, pid in enumerate(ids):
        f = got[pid]
        assert f["status"] == expected.status[k], pid
        if expected.status[k] == "behind_camera":
            assert is_null(f["col"]) and is_null(f["row"]), pid
        else:
            assert [f["col"], f["row"]] == pytest.approx(expected.pixels[k].tolist(), abs=1e-9), pid
        p = f.geometry().constGet()
        assert [p.x(), p.y(), p.z()] == pytest.approx(ground[k].tolist(), abs=1e-6)


def test_project_point_layer_equals_core(processing, world):
    ids, G = ground_points(world["ground"])
    layer = memory_layer("PointZ", "EPSG:32632", ["name:string"],
                         [(QgsGeometry(QgsPoint(*map(float, g))), [pid]) for pid, g in zip(ids, G)])
    res = processing.run("resect:project", {"REPORT": world["report"], "INPUT": layer, "OUTPUT": "memory:"})
    expected = project(world["pose"], G)
    assert set(expected.status) == {"ok", "behind_camera", "outside_image"}
    assert res["N_OK"] == int(expected.ok.sum())
    assert_projection(res["OUTPUT"], ids, expected, G)
    # the control points project onto their measured pixels, to the solve's residuals (< 2 px)
    assert expected.ok[:-2].all()


def test_project_csv_file_equals_core(processing, world, tmp_path):
    """A CSV file as INPUT (QGIS opens it as a table; id, E, N, h found by name), written to a
    GeoPackage."""
    ids, G = ground_points(world["ground"])
    path = write_csv(tmp_path / "ground.csv", ["id", "E", "N", "h"], ids, G)
    out = tmp_path / "image.gpkg"
    res = processing.run("resect:project", {"REPORT": world["report"], "INPUT": path, "OUTPUT": str(out)})
    layer = QgsVectorLayer(res["OUTPUT"], "out", "ogr")
    assert layer.isValid()
    assert_projection(layer, ids, project(world["pose"], G), G)


def test_project_reprojects_a_layer_in_another_crs(processing, world):
    """A PointZ layer in WGS 84: X, Y reach the report's CRS through QGIS, Z as given."""
    ids, G = ground_points(world["ground"])
    to_wgs = QgsCoordinateTransform(QgsCoordinateReferenceSystem("EPSG:32632"),
                                    QgsCoordinateReferenceSystem("EPSG:4326"), QgsProject.instance())
    rows = []
    for pid, (X, Y, Z) in zip(ids, G):
        p = to_wgs.transform(QgsPointXY(X, Y))
        rows.append((QgsGeometry(QgsPoint(p.x(), p.y(), Z)), [pid]))
    layer = memory_layer("PointZ", "EPSG:4326", ["id:string"], rows)
    res = processing.run("resect:project", {"REPORT": world["report"], "INPUT": layer, "OUTPUT": "memory:"})
    out = res["OUTPUT"]
    assert out.crs() == QgsCoordinateReferenceSystem("EPSG:32632")
    got = features(out)
    expected = project(world["pose"], G)
    for k, pid in enumerate(ids):
        p = got[pid].geometry().constGet()
        assert [p.x(), p.y(), p.z()] == pytest.approx(G[k].tolist(), abs=1e-5)
        assert got[pid]["status"] == expected.status[k]
        if expected.ok[k]:
            assert [got[pid]["col"], got[pid]["row"]] == pytest.approx(expected.pixels[k].tolist(), abs=1e-5)


def test_project_table_fields_chosen(processing, world):
    ids, G = ground_points(world["ground"])
    table = memory_layer("None", "EPSG:32632", ["pt:string", "east:double", "north:double", "elev:double"],
                         [(None, [pid, *map(float, g)]) for pid, g in zip(ids, G)])
    res = processing.run("resect:project", {"REPORT": world["report"], "INPUT": table, "FIELD_ID": "pt",
                                            "FIELD_X": "east", "FIELD_Y": "north", "FIELD_Z": "elev",
                                            "OUTPUT": "memory:"})
    assert_projection(res["OUTPUT"], ids, project(world["pose"], G), G)


# ------------------------------------------------------------------------------ monoplot
def assert_monoplot(layer, ids, expected, image_fields=("col", "row"), image=IMAGE_PIXELS):
    assert layer.featureCount() == len(ids)
    assert layer.crs() == QgsCoordinateReferenceSystem("EPSG:32632")
    got = features(layer)
    for k, pid in enumerate(ids):
        f = got[pid]
        assert f["status"] == expected.status[k], pid
        assert [f[image_fields[0]], f[image_fields[1]]] == pytest.approx(image[k].tolist(), abs=1e-12)
        if expected.ok[k]:
            p = f.geometry().constGet()
            assert [p.x(), p.y(), p.z()] == pytest.approx(expected.xyz[k].tolist(), abs=1e-6)
            assert [f["X"], f["Y"], f["Z"]] == pytest.approx(expected.xyz[k].tolist(), abs=1e-6)
            assert [f["sX"], f["sY"], f["sZ"]] == pytest.approx(expected.sigma[k].tolist(), rel=1e-9)
            assert f["distance"] == pytest.approx(expected.distance[k], rel=1e-12)
        else:
            assert f.geometry().isEmpty()  # no geometry (a GeoPackage reads it back as POINT EMPTY)
            assert is_null(f["X"]) and is_null(f["sZ"])


def test_monoplot_csv_file_equals_core(processing, world, tmp_path):
    ids = [f"q{k}" for k in range(len(IMAGE_PIXELS))]
    path = write_csv(tmp_path / "image.csv", ["id", "col", "row"], ids, IMAGE_PIXELS)
    res = processing.run("resect:monoplot", {"REPORT": world["report"], "INPUT": path, "DEM": world["dem"],
                                             "OUTPUT": "memory:"})
    expected = intersect(world["pose"], IMAGE_PIXELS, read_dem(world["dem"]))
    assert "ok" in set(expected.status) and len(set(expected.status)) >= 2  # some rays leave the DEM
    assert res["N_OK"] == int(expected.ok.sum())
    assert_monoplot(res["OUTPUT"], ids, expected)
    # what the camera sees at the centre is the terrain, and its σ is the pose's (a few dm here)
    k = 0
    assert expected.xyz[k, 2] == pytest.approx(terrain(*expected.xyz[k, :2]), abs=0.05)
    assert 0.01 < expected.sigma[k].max() < 5


def test_monoplot_photo_mm_and_dem_sigma(processing, world):
    """Photo x, y in mm (lower-case names), a DEM layer object and DEM_SIGMA: σ grows as the core's."""
    ids = [f"q{k}" for k in range(len(IMAGE_PIXELS))]
    xy = CAM.pixel_to_photo(IMAGE_PIXELS)
    table = memory_layer("None", "EPSG:32632", ["id:string", "x:double", "y:double"],
                         [(None, [pid, *map(float, v)]) for pid, v in zip(ids, xy)])
    res = processing.run("resect:monoplot", {"REPORT": world["report"], "INPUT": table,
                                             "DEM": dem_layer(world), "DEM_SIGMA": 2.0, "OUTPUT": "memory:"})
    expected = intersect(world["pose"], None, read_dem(world["dem"], sigma=2.0), photo=xy)
    assert_monoplot(res["OUTPUT"], ids, expected, ("photo_x", "photo_y"), xy)
    plain = intersect(world["pose"], IMAGE_PIXELS, read_dem(world["dem"]))
    assert np.all(expected.sigma[expected.ok, 2] > plain.sigma[expected.ok, 2])


def test_monoplot_points_digitised_on_the_photo(processing, world):
    """IMAGE_UNIT geometry: points at (col, −row), as on the photo opened in QGIS unreferenced."""
    layer = QgsRasterLayer(world["photo"], "photo", "gdal")
    e = layer.extent()
    assert (e.xMinimum(), e.yMaximum(), e.xMaximum(), e.yMinimum()) == (0, 0, CAM.width, -CAM.height)
    ids = [f"q{k}" for k in range(len(IMAGE_PIXELS))]
    rows = [(QgsGeometry.fromPointXY(QgsPointXY(c, -r)), [pid]) for pid, (c, r) in zip(ids, IMAGE_PIXELS)]
    points = memory_layer("Point", "", ["id:string"], rows)
    params = {"REPORT": world["report"], "INPUT": points, "IMAGE_UNIT": "geometry"}
    res = processing.run("resect:monoplot", {**params,
                                             "DEM": world["dem"], "OUTPUT": "memory:"})
    assert_monoplot(res["OUTPUT"], ids, intersect(world["pose"], IMAGE_PIXELS, read_dem(world["dem"])))


def test_monoplot_dem_band_and_crs_override(processing, world, tmp_path):
    """DEM_BAND picks the band (band 2: the terrain 30 m higher) and DEM_CRS overrides a wrong CRS in
    the file (UTM zone 33 for zone 32's coordinates), as read_dem(band=…, crs=…) does."""
    ds = gdal.Open(world["dem"])
    z, gt = ds.GetRasterBand(1).ReadAsArray(), ds.GetGeoTransform()
    ds = None
    path = tmp_path / "two_bands.tif"
    two = gdal.GetDriverByName("GTiff").Create(str(path), z.shape[1], z.shape[0], 2, gdal.GDT_Float32)
    two.SetGeoTransform(gt)
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32633)
    two.SetProjection(srs.ExportToWkt())
    two.GetRasterBand(1).WriteArray(z - 500)
    two.GetRasterBand(2).WriteArray(z + 30)
    two = None
    ids = [f"q{k}" for k in range(len(IMAGE_PIXELS))]
    csv = write_csv(tmp_path / "image.csv", ["id", "col", "row"], ids, IMAGE_PIXELS)
    res = processing.run("resect:monoplot", {"REPORT": world["report"], "INPUT": csv, "DEM": str(path),
                                             "DEM_BAND": 2, "DEM_CRS": "EPSG:32632", "OUTPUT": "memory:"})
    expected = intersect(world["pose"], IMAGE_PIXELS, read_dem(path, band=2, crs="EPSG:32632"))
    assert_monoplot(res["OUTPUT"], ids, expected)
    plain = intersect(world["pose"], IMAGE_PIXELS, read_dem(world["dem"]))
    both = expected.ok & plain.ok
    assert both.sum() >= 3 and np.all(expected.xyz[both, 2] > plain.xyz[both, 2] + 5)
    # the file's own CRS puts the DEM some 400 km east: no ray meets it
    res = processing.run("resect:monoplot", {"REPORT": world["report"], "INPUT": csv, "DEM": str(path),
                                             "DEM_BAND": 2, "OUTPUT": "memory:"})
    assert res["N_OK"] == 0


# ------------------------------------------------------------------------------ footprint
def ring_and_camera(res):
    poly = next(res["OUTPUT"].getFeatures())
    cam = next(res["CAMERA"].getFeatures())
    ring = [[v.x(), v.y(), v.z()] for v in poly.geometry().vertices()]
    p = cam.geometry().constGet()
    return poly, ring, cam, [p.x(), p.y(), p.z()]


def test_footprint_on_the_dem_equals_core(processing, world):
    res = processing.run("resect:footprint", {"REPORT": world["report"], "DEM": world["dem"], "SAMPLES": 8,
                                              "OUTPUT": "memory:", "CAMERA": "memory:"})
    expected = to_geojson(footprint(world["pose"], read_dem(world["dem"]), samples=8))
    poly, ring, cam, centre = ring_and_camera(res)
    assert res["OUTPUT"].crs() == QgsCoordinateReferenceSystem("EPSG:32632")
    assert QgsWkbTypes.hasZ(res["OUTPUT"].wkbType())
    np.testing.assert_allclose(ring, expected["features"][0]["geometry"]["coordinates"][0], rtol=0, atol=1e-9)
    props = expected["features"][0]["properties"]
    assert props["vertices"] == 32 and props["cut_at_dem_edge"] > 0  # the far edge runs off the DEM
    for key in ("surface", "vertices", "cut_at_dem_edge", "cut_at_distance"):
        assert poly[key] == props[key]
    assert centre == pytest.approx(expected["features"][1]["geometry"]["coordinates"], abs=1e-9)
    assert centre == pytest.approx(world["pose"].position_crs.tolist(), abs=1e-9)
    assert [cam["X"], cam["Y"], cam["Z"]] == pytest.approx(centre, abs=1e-12)


def test_footprint_on_a_level_surface_equals_core(processing, world):
    for height, options in ((None, {}), (250.0, {"height": 250.0})):
        params = {"REPORT": world["report"], "OUTPUT": "memory:", "CAMERA": "memory:"}
        if height is not None:
            params["HEIGHT"] = height
        res = processing.run("resect:footprint", params)
        fp = footprint(world["pose"], **options)
        expected = to_geojson(fp)
        poly, ring, _, _ = ring_and_camera(res)
        np.testing.assert_allclose(ring, expected["features"][0]["geometry"]["coordinates"][0], rtol=0,
                                   atol=1e-9)
        assert poly["surface"] == fp.surface
    assert "250.000" in poly["surface"]


# ------------------------------------------------------------------------------ ortho
def read_raster(path):
    ds = gdal.Open(str(path))
    return ds.GetGeoTransform(), [ds.GetRasterBand(k + 1).ReadAsArray() for k in range(ds.RasterCount)], \
        ds.GetSpatialRef()


def test_ortho_equals_core(processing, world, tmp_path):
    out = tmp_path / "ortho.tif"
    res = processing.run("resect:ortho", {"IMAGE": world["photo"], "REPORT": world["report"],
                                          "DEM": world["dem"], "RESOLUTION": 4.0, "OUTPUT": str(out)})
    direct = orthorectify(world["photo"], world["pose"], read_dem(world["dem"]), 4.0, tmp_path / "direct.tif")
    assert Path(res["OUTPUT"]) == out
    assert (res["WIDTH"], res["HEIGHT"]) == direct.size and res["RESOLUTION_M"] == direct.resolution_m
    assert (res["SEEN"], res["HIDDEN"]) == (direct.counts["seen"], direct.counts["hidden"])
    assert direct.counts["seen"] > 1000 and direct.counts["hidden"] > 0  # the hill hides ground
    gt, bands, srs = read_raster(out)
    gt0, bands0, _ = read_raster(tmp_path / "direct.tif")
    assert gt == pytest.approx(gt0, abs=1e-9) and len(bands) == len(bands0) == 2
    for a, b in zip(bands, bands0):
        assert np.array_equal(a, b)
    assert srs.GetAuthorityCode(None) == "32632"
    layer = QgsRasterLayer(str(out), "ortho", "gdal")
    assert layer.isValid() and layer.crs() == QgsCoordinateReferenceSystem("EPSG:32632")


# ------------------------------------------------------------------------------ models
def test_model_chains_monoplot_into_project(processing, world, tmp_path):
    """A model: monoplot's ground points go into project; the pixels come back (the two directions
    through the same pose agree)."""
    from qgis.core import (
        QgsProcessingModelAlgorithm,
        QgsProcessingModelChildAlgorithm,
        QgsProcessingModelChildParameterSource,
        QgsProcessingModelOutput,
    )

    keep = [0, 5, 6, 7]  # pixels whose rays meet the DEM
    ids = [f"q{k}" for k in keep]
    path = write_csv(tmp_path / "image.csv", ["id", "col", "row"], ids, IMAGE_PIXELS[keep])
    static = QgsProcessingModelChildParameterSource.fromStaticValue
    model = QgsProcessingModelAlgorithm("pose_model", "tests")
    mono = QgsProcessingModelChildAlgorithm("resect:monoplot")
    mono.setChildId("monoplot")
    for name, value in (("REPORT", world["report"]), ("INPUT", path), ("DEM", world["dem"])):
        mono.addParameterSources(name, [static(value)])
    model.addChildAlgorithm(mono)
    proj = QgsProcessingModelChildAlgorithm("resect:project")
    proj.setChildId("project")
    proj.addParameterSources("REPORT", [static(world["report"])])
    proj.addParameterSources("INPUT", [QgsProcessingModelChildParameterSource.fromChildOutput("monoplot",
                                                                                             "OUTPUT")])
    output = QgsProcessingModelOutput("pixels", "pixels")
    output.setChildId("project")
    output.setChildOutputName("OUTPUT")
    proj.setModelOutputs({"pixels": output})
    model.addChildAlgorithm(proj)
    out = tmp_path / "pixels.gpkg"
    res = processing.run(model, {"project:pixels": str(out)})
    got = features(QgsVectorLayer(res["project:pixels"], "px", "ogr"))
    assert sorted(got) == sorted(ids)
    for k, pid in zip(keep, ids):
        assert got[pid]["status"] == "ok"
        assert [got[pid]["col"], got[pid]["row"]] == pytest.approx(IMAGE_PIXELS[k].tolist(), abs=1e-3)


# ------------------------------------------------------------------------------ bad input
def error_of(processing, alg_id, params) -> str:
    """The message of the QgsProcessingException a run raises.  Not pytest.raises: its ExceptionInfo
    sits in a reference cycle with the run's frames, so the run's context — with the layers QGIS
    loaded from file names — would be freed only by the cyclic collector, after the tests, where
    QGIS 3.22 crashes deleting an OGR layer."""
    try:
        processing.run(alg_id, params)
    except QgsProcessingException as exc:
        return str(exc)
    raise AssertionError(f"{alg_id} ran without an error")


def report_without_pixel_geometry(world, tmp_path):
    data = json.loads(Path(world["report"]).read_text(encoding="utf-8"))
    data["camera"] = {k: v for k, v in data["camera"].items() if k not in ("pixel_size", "width", "height")}
    path = tmp_path / "mm_only.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return str(path)


def test_core_errors_are_one_line_and_leave_nothing(processing, world, tmp_path):
    """Errors the core finds while running: its one-line message, no output file."""
    csv = write_csv(tmp_path / "image.csv", ["id", "col", "row"], ["a"], IMAGE_PIXELS[:1])
    out = tmp_path / "ground.gpkg"
    report = report_without_pixel_geometry(world, tmp_path)
    message = error_of(processing, "resect:monoplot", {"REPORT": report, "INPUT": csv, "DEM": world["dem"],
                                                       "OUTPUT": str(out)})
    assert "pixel coordinates need the camera's pixel_size, width and height" in message
    assert "\n" not in message.strip() and not out.exists()

    small = tmp_path / "small.tif"
    geotiff(small, [np.zeros((10, 12), np.uint8)], None, gdal.GDT_Byte)
    ortho = tmp_path / "ortho.tif"
    message = error_of(processing, "resect:ortho", {"IMAGE": str(small), "REPORT": world["report"],
                                                    "DEM": world["dem"], "OUTPUT": str(ortho)})
    assert "the image is 12 × 10 pixels, the camera 320 × 240" in message
    assert not ortho.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["image.csv", "mm_only.json",
                                                                                  "small.tif"]


BAD = [
    ("resect:project", {"REPORT": "/nonexistent/r.json"}, "REPORT: /nonexistent/r.json: no such file"),
    ("resect:project", {"FIELD_X": "E"}, "FIELD_X, FIELD_Y: choose both the X and the Y field, or neither"),
    ("resect:project", {"FIELD_Z": "nope"}, "Z field 'nope' is not in the layer"),
    ("resect:monoplot", {"INPUT": "ground", "DEM": "dem"},
     "INPUT: no image coordinate fields col, row (pixels) or x, y (mm)"),
    ("resect:monoplot", {"IMAGE_UNIT": "inch", "DEM": "dem"}, "IMAGE_UNIT: unknown value 'inch'"),
    ("resect:monoplot", {"DEM": "dem", "DEM_SIGMA": -1}, "DEM_SIGMA: must be a number ≥ 0"),
    ("resect:monoplot", {"DEM": "dem", "IMAGE_UNIT": "geometry"},
     "IMAGE_UNIT geometry: INPUT must be a point layer"),
    ("resect:footprint", {"DEM": "dem", "HEIGHT": 250}, "HEIGHT: applies without a DEM"),
    ("resect:footprint", {"SAMPLES": 0}, "SAMPLES: must be at least 1, got 0"),
    ("resect:footprint", {"HEIGHT": 900}, "footprint: the camera (Z = "),
    ("resect:ortho", {"DEM": "dem", "RESOLUTION": -2}, "RESOLUTION: must be a positive number of metres"),
    ("resect:ortho", {"DEM": "dem", "COMPRESS": "JPEG"}, "COMPRESS: unknown value 'JPEG'"),
]


@pytest.mark.parametrize("alg_id, change, message", BAD,
                         ids=[f"{a[7:]}-{m.split(':')[0][:24]}" for a, _, m in BAD])
def test_bad_parameter_message(processing, world, tmp_path, alg_id, change, message):
    ids, G = ground_points(world["ground"])
    files = {"ground": write_csv(tmp_path / "ground.csv", ["id", "E", "N", "h"], ids, G),
             "image": write_csv(tmp_path / "image.csv", ["id", "col", "row"], ["a"], IMAGE_PIXELS[:1]),
             "dem": world["dem"]}
    params = {"REPORT": world["report"], "INPUT": files["ground" if alg_id == "resect:project" else "image"],
              "IMAGE": world["photo"], "OUTPUT": str(tmp_path / ("out.tif" if alg_id == "resect:ortho" else
                                                                 "out.gpkg"))}
    params.update({k: files.get(v, v) if isinstance(v, str) else v for k, v in change.items()})
    got = error_of(processing, alg_id, params)
    assert message in got and "Traceback" not in got
    assert not (tmp_path / "out.gpkg").exists() and not (tmp_path / "out.tif").exists()


# ------------------------------------------------------------------------------ qgis_process
@pytest.fixture(scope="module")
def qgis_env(tmp_path_factory):
    """A fresh profile with the plugin enabled (as tests/plugin/test_processing_qgis_process.py)."""
    root = tmp_path_factory.mktemp("qgis-config-pose")
    plugins = root / "profiles" / "default" / "python" / "plugins"
    plugins.mkdir(parents=True)
    (plugins / "resect").symlink_to(ROOT, target_is_directory=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("VIRTUAL_ENV", "PYTHON"))}
    env.update(QGIS_CUSTOM_CONFIG_PATH=str(root), QT_QPA_PLATFORM="offscreen",
               XDG_RUNTIME_DIR=str(tmp_path_factory.mktemp("runtime-pose")))
    r = qgis_process(env, "plugins", "enable", "resect")
    assert r.returncode == 0, r.stdout + r.stderr
    return env


def qgis_process(env, *args, timeout=180):
    return subprocess.run([QGIS_PROCESS, *args], env=env, capture_output=True, text=True, timeout=timeout,
                          cwd=env["XDG_RUNTIME_DIR"])


def test_qgis_process_monoplot_and_footprint(qgis_env, world, tmp_path):
    ids = [f"q{k}" for k in range(len(IMAGE_PIXELS))]
    path = write_csv(tmp_path / "image.csv", ["id", "col", "row"], ids, IMAGE_PIXELS)
    out = tmp_path / "ground.gpkg"
    r = qgis_process(qgis_env, "--json", "run", "resect:monoplot", "--", f"REPORT={world['report']}",
                     f"INPUT={path}", f"DEM={world['dem']}", "DEM_SIGMA=0.5", f"OUTPUT={out}")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    results = json.loads(r.stdout)["results"]
    expected = intersect(world["pose"], IMAGE_PIXELS, read_dem(world["dem"], sigma=0.5))
    assert results["N_OK"] == int(expected.ok.sum())
    assert_monoplot(QgsVectorLayer(str(out), "g", "ogr"), ids, expected)

    fp_out, cam_out = tmp_path / "footprint.gpkg", tmp_path / "camera.gpkg"
    r = qgis_process(qgis_env, "--json", "run", "resect:footprint", "--", f"REPORT={world['report']}",
                     f"DEM={world['dem']}", f"OUTPUT={fp_out}", f"CAMERA={cam_out}")
    assert r.returncode == 0, r.stdout + r.stderr
    expected = to_geojson(footprint(world["pose"], read_dem(world["dem"])))
    poly = next(QgsVectorLayer(str(fp_out), "f", "ogr").getFeatures())
    np.testing.assert_allclose([[v.x(), v.y(), v.z()] for v in poly.geometry().vertices()],
                               expected["features"][0]["geometry"]["coordinates"][0], rtol=0, atol=1e-6)

    r = qgis_process(qgis_env, "--json", "run", "resect:footprint", "--", f"REPORT={world['report']}",
                     "SAMPLES=abc", f"OUTPUT={tmp_path / 'x.gpkg'}")
    assert r.returncode != 0 and "SAMPLES: 'abc' is not a number" in r.stderr
    assert "Traceback" not in r.stdout + r.stderr and not (tmp_path / "x.gpkg").exists()
