"""The DEM chosen in the window: heights of what is drawn in the image, the footprint on the
terrain, and ground points clicked on the map canvas (X, Y from the click, Z from the DEM)."""

import numpy as np
import pytest
from osgeo import gdal
from qgis.core import QgsProject, QgsRasterLayer

# a tilted plane over the textbook's control (bilinear interpolation reproduces it exactly)
Z0, DZX, DZY = 1500.0, 0.05, -0.02
X0, Y0 = 36589.41, 25273.32


def plane(X, Y):
    return Z0 + DZX * (np.asarray(X) - X0) + DZY * (np.asarray(Y) - Y0)


def write_dem(path, x0=35000.0, y1=33000.0, step=10.0, nx=700, ny=1000, crs_wkt=None):
    """A GeoTIFF of the plane's heights at pixel centres (north up)."""
    cols = x0 + (np.arange(nx) + 0.5) * step
    rows = y1 - (np.arange(ny) + 0.5) * step
    z = plane(cols[None, :], rows[:, None]).astype(np.float32)
    ds = gdal.GetDriverByName("GTiff").Create(str(path), nx, ny, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((x0, step, 0.0, y1, 0.0, -step))
    if crs_wkt:
        ds.SetProjection(crs_wkt)
    ds.GetRasterBand(1).WriteArray(z)
    ds.GetRasterBand(1).SetNoDataValue(-9999.0)
    ds.FlushCache()
    ds = None
    return path


@pytest.fixture()
def dem_layer(example, qgis_new_project):
    layer = QgsRasterLayer(str(write_dem(example / "dem.tif")), "dem", "gdal")
    assert layer.isValid()
    QgsProject.instance().addMapLayer(layer)
    return layer


def test_the_dem_choice_is_the_windows_and_the_projects(dock, dem_layer, tmp_path):
    seen = []
    dock.dem_changed.connect(seen.append)
    assert dock.dem_layer() is None  # none chosen: no DEM
    dock.dem_combo.setLayer(dem_layer)
    assert dock.dem_layer() is dem_layer and seen == [dem_layer]
    source = dem_layer.source()
    project = QgsProject.instance()
    path = str(tmp_path / "dem.qgz")
    assert project.write(path)
    project.clear()
    assert dock.dem_layer() is None
    assert project.read(path)
    restored = dock.dem_layer()
    assert restored is not None and restored.source() == source
    # the layer removed: no DEM, and the dependents told
    seen.clear()
    project.removeMapLayer(restored.id())
    assert dock.dem_layer() is None and seen and seen[-1] is None
    dock.dem_changed.disconnect(seen.append)


# ---------------------------------------------------------------------- heights of what is drawn
def _wide_dem(example, **kw):
    """A DEM under the whole textbook block and its footprint (20 m posts)."""
    return write_dem(example / "wide_dem.tif", x0=30000.0, y1=34000.0, step=20.0, nx=800, ny=700, **kw)


def test_overlay_heights_and_footprint_from_the_dem(picked, example, flush):
    from qgis.core import QgsFeature, QgsGeometry, QgsPointXY, QgsVectorLayer
    from resect.core.dem import read_dem
    from resect.core.footprint import footprint
    from resect.core.projection import project

    dock, pts, _, _ = picked
    path = _wide_dem(example)
    dem = QgsRasterLayer(str(path), "wide dem", "gdal")
    assert dem.isValid()
    QgsProject.instance().addMapLayer(dem)
    # a 2-D layer: its points have no Z; the last one is off the DEM
    xy = np.array([[37000.0, 26000.0], [40000.0, 30000.0], [38500.0, 28000.0], [47000.0, 27000.0]])
    layer = QgsVectorLayer("Point", "marks", "memory")
    layer.setCrs(dock.control.source.crs)
    feats = []
    for x, y in xy:
        f = QgsFeature()
        f.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(x, y)))
        feats.append(f)
    assert layer.dataProvider().addFeatures(feats)[0]
    QgsProject.instance().addMapLayer(layer)
    dock.overlay_combo.setLayer(layer)
    outcome = dock.solver.last_outcome
    mean = float(np.mean(pts.ground[:, 2]))
    flat = project(outcome.result, np.c_[xy, np.full(len(xy), mean)]).pixels
    np.testing.assert_allclose(dock.overlay.pixels, flat, atol=1e-9)  # no DEM: the mean height

    dock.dem_combo.setLayer(dem)
    dock.solve_now()
    outcome = dock.solver.last_outcome
    z = plane(xy[:, 0], xy[:, 1])
    z[3] = mean  # off the DEM: the control's mean height
    want = project(outcome.result, np.c_[xy, z]).pixels
    np.testing.assert_allclose(dock.overlay.pixels, want, atol=1e-6)
    assert np.abs(want[:3] - flat[:3]).max() > 5  # the DEM moved them
    # the footprint on the DEM, as the core computes it
    fp_layer = dock.pose_layers.layer("footprint")
    expected = footprint(outcome.result, read_dem(str(path)))
    (feat,) = list(fp_layer.getFeatures())
    ring = feat.geometry().constGet().exteriorRing()
    got = np.array([(ring.xAt(i), ring.yAt(i), ring.zAt(i)) for i in range(ring.numPoints())])
    np.testing.assert_allclose(got[:-1], expected.polygon, atol=1e-6)
    assert "DEM" in feat["surface"]
    # on the DEM, the footprint's heights are the DEM's (where the rays met it)
    ground = expected.kinds == "ground"
    assert ground.sum() > 10
    on = got[:-1][ground]
    np.testing.assert_allclose(on[:, 2], plane(on[:, 0], on[:, 1]), atol=0.01)

    # no DEM again: the level surface of the mean height
    dock.dem_combo.setLayer(None)
    dock.solve_now()
    (feat,) = list(fp_layer.getFeatures())
    assert "level surface" in feat["surface"]
    level = np.c_[xy, np.full(len(xy), mean)]
    np.testing.assert_allclose(dock.overlay.pixels, project(dock.solver.last_outcome.result, level).pixels,
                               atol=1e-9)


def test_a_dem_that_cannot_be_read_says_so(dock, example, qgis_new_project):
    messages = []
    dock.message_pushed.connect(lambda title, text, level: messages.append(text))
    path = example / "broken.tif"
    write_dem(path, nx=50, ny=50)
    layer = QgsRasterLayer(str(path), "broken", "gdal")
    assert layer.isValid()
    QgsProject.instance().addMapLayer(layer)
    path.write_bytes(path.read_bytes()[:300])  # truncated after QGIS opened it
    dock.dem_combo.setLayer(layer)
    assert any("broken" in m and "DEM" in m for m in messages)


# ---------------------------------------------------------------------- ground points from the map
SHIFT = np.array([400000.0, 5000000.0, 0.0])  # the textbook block moved into UTM zone 32
UTM_X0, UTM_Y0 = X0 + SHIFT[0], Y0 + SHIFT[1]


def utm_plane(X, Y):
    return plane(np.asarray(X) - SHIFT[0], np.asarray(Y) - SHIFT[1])


def write_utm_dem(path):
    """The plane's DEM in EPSG:32632 under the moved block (20 m posts)."""
    from qgis.core import QgsCoordinateReferenceSystem

    cols = 430000.0 + (np.arange(800) + 0.5) * 20.0
    rows = 5034000.0 - (np.arange(700) + 0.5) * 20.0
    z = utm_plane(cols[None, :], rows[:, None]).astype(np.float32)
    ds = gdal.GetDriverByName("GTiff").Create(str(path), 800, 700, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((430000.0, 20.0, 0.0, 5034000.0, 0.0, -20.0))
    ds.SetProjection(QgsCoordinateReferenceSystem("EPSG:32632").toWkt())
    ds.GetRasterBand(1).WriteArray(z)
    ds.FlushCache()
    ds = None
    layer = QgsRasterLayer(str(path), "utm dem", "gdal")
    assert layer.isValid()
    QgsProject.instance().addMapLayer(layer)
    return layer


def true_pose(example):
    """The textbook's pose in UTM (solved by the core from the moved control)."""
    from resect.core import Camera, ControlPoints, read_csv, solve

    pts = read_csv(example / "gcps.csv")
    cam = Camera.from_json(example / "photo.camera.json")
    moved = ControlPoints(ids=list(pts.ids), image=np.asarray(pts.image),
                          ground=np.asarray(pts.ground) + SHIFT, unit="mm")
    return solve(moved, cam, crs="EPSG:32632")


def click_map_at(qtbot, dock, point, half=3.0):
    """Zoom the map to a few metres around ``point`` (canvas CRS) and click it: the click's map
    point (a screen pixel is about a centimetre)."""
    from qgis.core import QgsRectangle
    from textbook_picks import click, screen

    canvas = dock.map_canvas
    canvas.setExtent(QgsRectangle(point.x() - half, point.y() - half, point.x() + half, point.y() + half))
    canvas.refresh()
    pos = screen(canvas, point)
    clicked = canvas.getCoordinateTransform().toMapCoordinates(pos)
    click(qtbot, canvas, pos)
    return clicked


def click_image_at(qtbot, dock, col, row):
    from textbook_picks import click, screen

    image = dock.image_canvas
    image.zoom_to_pixel(col, row, pixels_per_screen_pixel=0.02)
    click(qtbot, image, screen(image, image.to_map(col, row)))


GROUND_XY = np.array([[437000, 5026000], [440000, 5026500], [438500, 5028500], [437500, 5030500],
                      [440200, 5030000], [439000, 5025500]], dtype=float)


def test_a_whole_solve_from_ground_points_on_the_map(dock, example, qtbot, tmp_path):
    """No control layer: image points paired with points clicked on the map, Z from the DEM."""
    from qgis.core import QgsCoordinateReferenceSystem, QgsPointXY
    from resect.core.projection import project

    project_ = QgsProject.instance()
    utm = QgsCoordinateReferenceSystem("EPSG:32632")
    project_.setCrs(utm)
    dem = write_utm_dem(example / "utm_dem.tif")
    dock.set_dem_layer(dem)
    dock.set_image(str(example / "photo.png"))
    assert dock.load_camera(str(example / "photo.camera.json"))
    dock.map_canvas.setDestinationCrs(utm)
    dock.start_picking()
    truth = true_pose(example)
    ground = np.c_[GROUND_XY, utm_plane(GROUND_XY[:, 0], GROUND_XY[:, 1])]
    pixels = project(truth, ground).pixels
    clicked = []
    for (col, row), (x, y) in zip(pixels, GROUND_XY):
        click_image_at(qtbot, dock, col, row)
        clicked.append(click_map_at(qtbot, dock, QgsPointXY(x, y)))
    pairs = dock.model.pairs()
    assert [p.pid for p in pairs] == [f"map{k}" for k in range(1, 7)]
    assert all(p.fid is None for p in pairs)
    got = np.array([(p.X, p.Y, p.Z) for p in pairs])
    np.testing.assert_allclose(got[:, :2], [(c.x(), c.y()) for c in clicked], atol=1e-6)
    np.testing.assert_allclose(got, ground, atol=0.01)  # the known coordinates and the DEM's heights
    np.testing.assert_allclose(got[:, 2], utm_plane(got[:, 0], got[:, 1]), atol=0.01)
    np.testing.assert_allclose([(p.col, p.row) for p in pairs], pixels, atol=0.05)
    dock.solve_now()
    outcome = dock.solver.last_outcome
    assert outcome is not None and not dock.result.is_error()
    assert outcome.report["crs"]["epsg"] == 32632  # the project's CRS, given to the solve
    np.testing.assert_allclose(outcome.result.position, truth.position, atol=0.5)
    # undo takes the last pair back, redo brings it again
    dock.undo_stack.undo()
    assert [p.pid for p in dock.model.pairs()] == [f"map{k}" for k in range(1, 6)]
    dock.undo_stack.redo()
    assert dock.model.pairs() == pairs
    # the project keeps them (and the DEM)
    path = str(tmp_path / "map.qgz")
    assert project_.write(path)
    project_.clear()
    assert dock.model.rowCount() == 0
    assert project_.read(path)
    assert dock.model.pairs() == pairs
    assert dock.dem_layer() is not None and dock.dem_layer().source().endswith("utm_dem.tif")
    assert dock.solver.last_outcome is not None


def test_a_map_point_in_another_crs_and_without_a_dem(dock, example, qtbot):
    """The map in Web Mercator, the control layer (one point far away) in UTM: the pair's X, Y in
    the control's CRS; without a DEM no pair, and a message says a DEM is needed."""
    from qgis.core import (
        QgsCoordinateReferenceSystem,
        QgsCoordinateTransform,
        QgsFeature,
        QgsGeometry,
        QgsPoint,
        QgsPointXY,
        QgsVectorLayer,
    )

    project_ = QgsProject.instance()
    utm, merc = QgsCoordinateReferenceSystem("EPSG:32632"), QgsCoordinateReferenceSystem("EPSG:3857")
    control = QgsVectorLayer("PointZ?crs=EPSG:32632&field=pid:string", "far control", "memory")
    f = QgsFeature(control.fields())
    f.setGeometry(QgsGeometry(QgsPoint(432000.0, 5021000.0, 100.0)))
    f.setAttributes(["A"])
    assert control.dataProvider().addFeatures([f])[0]
    project_.addMapLayer(control)
    dem = write_utm_dem(example / "utm_dem.tif")
    dock.set_image(str(example / "photo.png"))
    assert dock.load_camera(str(example / "photo.camera.json"))
    dock.set_control_layer(control, "pid", "")
    dock.map_canvas.setDestinationCrs(merc)
    dock.start_picking()
    messages = []
    dock.message_pushed.connect(lambda title, text, level: messages.append(text))
    to_merc = QgsCoordinateTransform(utm, merc, project_)
    target = to_merc.transform(QgsPointXY(438000.0, 5027000.0))

    click_image_at(qtbot, dock, 800.0, 900.0)
    click_map_at(qtbot, dock, target)
    assert dock.model.rowCount() == 0
    assert any("DEM" in m for m in messages)
    assert dock.picking.pending_point is not None  # the image point waits for a DEM and a click

    dock.set_dem_layer(dem)
    clicked = click_map_at(qtbot, dock, target)
    (pair,) = dock.model.pairs()
    want = QgsCoordinateTransform(merc, utm, project_).transform(clicked)
    assert pair.pid == "map1" and pair.fid is None
    assert (pair.col, pair.row) == pytest.approx((800.0, 900.0), abs=0.05)
    assert abs(pair.X - want.x()) < 0.01 and abs(pair.Y - want.y()) < 0.01
    assert abs(pair.X - 438000.0) < 0.05 and abs(pair.Y - 5027000.0) < 0.05
    assert abs(pair.Z - utm_plane(pair.X, pair.Y)) < 0.01
    # off the DEM: no height there, no pair
    messages.clear()
    click_image_at(qtbot, dock, 300.0, 300.0)
    click_map_at(qtbot, dock, to_merc.transform(QgsPointXY(460000.0, 5027000.0)))
    assert dock.model.rowCount() == 1 and any("no height" in m for m in messages)


@pytest.mark.parametrize("code", ["EPSG:32632", "EPSG:4326", "EPSG:3857", None])
def test_heights_under_ground_coordinates_of_any_crs(example, qgis_new_project, code):
    """DemHeights.height_at: the UTM DEM's height under a point given in the ground CRS (None:
    the DEM's own coordinates), NaN off the DEM."""
    from pyproj import CRS, Transformer
    from resect.plugin.dem_heights import DemHeights

    layer = write_utm_dem(example / "utm_dem.tif")
    heights = DemHeights()
    X, Y = 438123.4, 5027456.7
    wkt = None
    if code is not None:
        wkt = CRS(code).to_wkt()
        X, Y = Transformer.from_crs("EPSG:32632", code, always_xy=True).transform(X, Y)
    want = float(utm_plane(438123.4, 5027456.7))
    assert heights.height_at(layer, wkt, X, Y) == pytest.approx(want, abs=0.01)
    east = 1.0 if code == "EPSG:4326" else 50000.0  # a degree, or 50 km: off the DEM
    assert np.isnan(heights.height_at(layer, wkt, X + east, Y))
    assert heights.height_at(None, wkt, X, Y) is None
