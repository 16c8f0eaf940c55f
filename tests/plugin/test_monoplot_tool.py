"""Monoplotting in the window: shapes clicked on the image become 3-D features on the DEM.

The textbook example, picked and solved by clicks (the ``picked`` fixture); a sloped DEM
GeoTIFF written with GDAL covers the middle of the image's footprint, so the image's corners
see past its edge.  Ground points on the DEM are projected into the image with the core, their
pixels clicked on the image canvas, and the features compared with the core's monoplot of the
same pixels and with the ground points themselves.
"""

import numpy as np
import pytest
from qgis.core import (
    QgsDistanceArea,
    QgsFeature,
    QgsGeometry,
    QgsPoint,
    QgsPointXY,
    QgsProject,
    QgsRasterLayer,
    QgsVectorLayer,
    QgsWkbTypes,
)
from qgis.PyQt.QtCore import QCoreApplication, Qt
from resect.core.monoplot import intersect
from resect.core.projection import project
from resect.plugin.monoplot_tool import LINE, METRES, POINT, POLYGON, SQUARE_METRES
from textbook_picks import click, screen

SLOPE = (0.04, -0.03)  # dZ/dX, dZ/dY of the DEM's plane


def _dem(tmp_path, dock, step=20.0):
    """A plane DEM over the middle of the footprint (its corners off the DEM), in the control's CRS."""
    from osgeo import gdal

    fp = dock.pose_layers.last_footprint.polygon
    lo, hi = fp[:, :2].min(0), fp[:, :2].max(0)
    centre, half = (lo + hi) / 2, (hi - lo) / 2 * 0.55
    x0, y0 = centre[0] - half[0], centre[1] + half[1]
    nx, ny = int(2 * half[0] / step) + 1, int(2 * half[1] / step) + 1
    z0 = float(np.mean(dock.solver.last_outcome.job.points.ground[:, 2]))
    # heights at the cells' centres on the plane through (centre, z0): bilinear between them is the plane
    xs = x0 + (np.arange(nx) + 0.5) * step
    ys = y0 - (np.arange(ny) + 0.5) * step
    z = z0 + SLOPE[0] * (xs[None, :] - centre[0]) + SLOPE[1] * (ys[:, None] - centre[1])
    path = str(tmp_path / "dem.tif")
    ds = gdal.GetDriverByName("GTiff").Create(path, nx, ny, 1, gdal.GDT_Float64)
    ds.SetGeoTransform((x0, step, 0, y0, 0, -step))
    ds.SetProjection(dock.control.source.crs.toWkt())
    ds.GetRasterBand(1).WriteArray(z)
    ds = None
    layer = QgsRasterLayer(path, "dem", "gdal")
    assert layer.isValid()
    QgsProject.instance().addMapLayer(layer)

    def height(xy):
        xy = np.asarray(xy, dtype=float)
        return z0 + SLOPE[0] * (xy[:, 0] - centre[0]) + SLOPE[1] * (xy[:, 1] - centre[1])

    return layer, path, centre, half, height


@pytest.fixture()
def plotting(picked, tmp_path):
    """(dock, DEM layer, DEM path, known ground points on the DEM (n, 3), their pixels, messages)."""
    dock = picked[0]
    layer, path, centre, half, height = _dem(tmp_path, dock)
    dock.set_dem_layer(layer)
    xy = centre + half * np.array([[-0.5, -0.4], [0.3, -0.5], [0.45, 0.35], [-0.2, 0.5], [0.0, 0.0]])
    ground = np.column_stack([xy, height(xy)])
    pixels = project(dock.solver.last_outcome.result, ground).pixels
    messages = []
    dock.message_pushed.connect(lambda title, text, level: messages.append(text))
    return dock, layer, path, ground, pixels, messages


def _click(qtbot, dock, col, row, button=Qt.MouseButton.LeftButton):
    image = dock.image_canvas
    image.zoom_to_pixel(col, row, pixels_per_screen_pixel=0.02)
    click(qtbot, image, screen(image, image.to_map(col, row)), button)


def _key(qtbot, dock, key):
    qtbot.keyClick(dock.image_canvas, key)
    QCoreApplication.processEvents()


def _vertices(feature):
    return np.array([(v.x(), v.y(), v.z()) for v in feature.geometry().vertices()])


def _da(dock):
    da = QgsDistanceArea()
    da.setSourceCrs(dock.control.source.crs, QgsProject.instance().transformContext())
    ellipsoid = QgsProject.instance().ellipsoid()
    if ellipsoid and ellipsoid != "NONE":
        assert da.setEllipsoid(ellipsoid)
    return da


def _draw(qtbot, dock, pixels, finish="right"):
    tool = dock.monoplot_tool
    for col, row in pixels:
        _click(qtbot, dock, col, row)
    clicked = np.array(tool.pixels)
    if finish == "right":
        _click(qtbot, dock, *pixels[-1], button=Qt.MouseButton.RightButton)
    elif finish == "enter":
        _key(qtbot, dock, Qt.Key.Key_Return)
    return clicked


def test_a_clicked_point_is_the_cores_monoplot_in_a_new_layer(plotting, qtbot):
    dock, _, dem_path, ground, pixels, messages = plotting
    dock.set_monoplot_mode(POINT)
    assert dock.monoplot_action.isChecked() and dock.image_canvas.mapTool() is dock.monoplot_tool
    assert not dock.pick_action.isChecked()
    _click(qtbot, dock, *pixels[0])
    layer, fid = dock.monoplot_tool.last_feature
    assert QgsProject.instance().mapLayer(layer.id()) is layer and layer.providerType() == "memory"
    assert layer.wkbType() == QgsWkbTypes.Type.PointZ and layer.crs() == dock.control.source.crs
    assert dock.monoplot_target.currentLayer() is layer  # the next points go into the same layer
    (feature,) = list(layer.getFeatures())
    got = _vertices(feature)
    # the clicked pixel (within 0.02 px of the target) through the core, and the known ground point
    (clicked,) = dock.monoplot_tool.last_pixels
    assert np.abs(np.array(clicked) - pixels[0]).max() < 0.03
    core = intersect(dock.solver.last_outcome.result, [clicked], dem_path)
    assert core.status[0] == "ok"
    np.testing.assert_allclose(got, core.xyz, atol=1e-6)
    assert np.abs(got - ground[:1]).max() < 0.3
    assert feature["image"] == dock.image_path()
    assert feature["sZ"] == pytest.approx(core.sigma[0, 2]) and feature["sX"] > 0
    assert not messages
    # one undoable edit in the layer's edit buffer
    assert layer.isEditable() and layer.undoStack().count() == 1
    _click(qtbot, dock, *pixels[1])
    assert layer.featureCount() == 2 and layer.undoStack().count() == 2
    layer.undoStack().undo()
    assert layer.featureCount() == 1
    layer.undoStack().undo()
    assert layer.featureCount() == 0


@pytest.mark.parametrize("mode", [LINE, POLYGON])
def test_a_line_and_a_polygon_with_their_measure_on_the_ground(plotting, qtbot, mode):
    dock, _, dem_path, ground, pixels, messages = plotting
    dock.set_monoplot_mode(mode)
    n = 3 if mode == LINE else 4
    tool = dock.monoplot_tool
    # while drawing: the measure of the ground shape so far, in the status line under the image
    for k in range(2):
        _click(qtbot, dock, *pixels[k])
    da = _da(dock)
    line = QgsGeometry.fromPolyline([QgsPoint(*p) for p in tool.ground.xyz])
    assert tool.last_measure.length == pytest.approx(da.measureLength(line), rel=1e-12)
    assert QgsDistanceArea.formatDistance(tool.last_measure.length, 2, METRES, False) in \
        dock.pick_status.text()
    for k in range(2, n):
        _click(qtbot, dock, *pixels[k])
    clicked = np.array(tool.pixels)
    shown = tool.last_measure
    if mode == LINE:
        _click(qtbot, dock, *pixels[n - 1], button=Qt.MouseButton.RightButton)
    else:
        _key(qtbot, dock, Qt.Key.Key_Return)
    layer, fid = tool.last_feature
    kind = {LINE: QgsWkbTypes.Type.LineStringZ, POLYGON: QgsWkbTypes.Type.PolygonZ}[mode]
    assert layer.wkbType() == kind and layer.featureCount() == 1
    (feature,) = list(layer.getFeatures())
    got = _vertices(feature)
    if mode == POLYGON:
        np.testing.assert_allclose(got[-1], got[0])  # the ring closed
        got = got[:-1]
    core = intersect(dock.solver.last_outcome.result, clicked, dem_path)
    assert (core.status == "ok").all()
    np.testing.assert_allclose(got, core.xyz, atol=1e-6)
    assert np.abs(got - ground[:n]).max() < 0.3
    # the measure shown is QGIS's of the feature written
    geometry = feature.geometry()
    if mode == LINE:
        assert shown.length == pytest.approx(da.measureLength(geometry), rel=1e-9)
        assert shown.length > 100
    else:
        assert shown.area == pytest.approx(da.measureArea(geometry), rel=1e-9)
        assert shown.perimeter == pytest.approx(da.measurePerimeter(geometry), rel=1e-9)
        assert shown.area > 1e4
        assert QgsDistanceArea.formatArea(shown.area, 2, SQUARE_METRES, False) in dock.pick_status.text()
    assert tool.pixels == [] and tool.bands() == (None, None)
    assert not messages


def test_a_ray_off_the_dem_is_refused_and_the_drawing_goes_on(plotting, qtbot):
    dock, _, dem_path, ground, pixels, messages = plotting
    dock.set_monoplot_mode(LINE)
    tool = dock.monoplot_tool
    _click(qtbot, dock, *pixels[0])
    corner = (40.0, 40.0)  # the image's corner sees past the DEM's edge
    assert intersect(dock.solver.last_outcome.result, [corner], dem_path).status[0] == "off_dem"
    _click(qtbot, dock, *corner)
    assert len(tool.pixels) == 1
    assert messages and messages[-1].startswith("Monoplot: vertex 2 at pixel (40.0, 40.0) refused: ")
    assert "DEM's extent" in messages[-1]
    _click(qtbot, dock, *pixels[1])
    _click(qtbot, dock, *pixels[1], button=Qt.MouseButton.RightButton)
    layer, _ = tool.last_feature
    (feature,) = list(layer.getFeatures())
    assert np.abs(_vertices(feature) - ground[:2]).max() < 0.3


def test_cancel_and_backspace_leave_no_feature(plotting, qtbot):
    dock, _, _, ground, pixels, messages = plotting
    dock.set_monoplot_mode(POLYGON)
    tool = dock.monoplot_tool
    for k in range(3):
        _click(qtbot, dock, *pixels[k])
    band, vertices = tool.bands()
    assert band.scene() is dock.image_canvas.scene() and vertices.numberOfVertices() == 3
    _key(qtbot, dock, Qt.Key.Key_Backspace)
    assert len(tool.pixels) == 2 and tool.bands()[1].numberOfVertices() == 2
    np.testing.assert_allclose(tool.ground.xyz, ground[:2], atol=0.3)
    # too few vertices for a polygon: a message, the drawing stays
    _click(qtbot, dock, *pixels[1], button=Qt.MouseButton.RightButton)
    assert "at least 3 vertices" in messages[-1] and len(tool.pixels) == 2
    _key(qtbot, dock, Qt.Key.Key_Escape)
    assert tool.pixels == [] and tool.bands() == (None, None) and band.scene() is None
    assert tool.last_feature is None
    layers = QgsProject.instance().mapLayers().values()
    assert not [lyr for lyr in layers if lyr.name().startswith("Monoplot")]
    # picking switches monoplotting off, and a drawing in progress is dropped
    _click(qtbot, dock, *pixels[0])
    dock.start_picking()
    assert not dock.monoplot_action.isChecked() and tool.pixels == [] and tool.bands() == (None, None)


def test_into_a_chosen_layer_of_its_own_type(plotting, qtbot):
    dock, _, _, ground, pixels, _ = plotting
    lines = QgsVectorLayer("LineString", "roads", "memory")  # 2-D: the Z is dropped
    lines.setCrs(dock.control.source.crs)
    QgsProject.instance().addMapLayer(lines)
    dock.set_monoplot_mode(LINE)
    dock.monoplot_target.setLayer(lines)
    assert dock.monoplot_target.currentLayer() is lines
    _draw(qtbot, dock, pixels[:2], finish="enter")
    (feature,) = list(lines.getFeatures())
    assert feature.geometry().wkbType() == QgsWkbTypes.Type.LineString
    xy = np.array([(v.x(), v.y()) for v in feature.geometry().vertices()])
    assert np.abs(xy - ground[:2, :2]).max() < 0.3
    lines.rollBack()
    # a point layer is not offered for lines
    points = QgsVectorLayer("Point", "trees", "memory")
    QgsProject.instance().addMapLayer(points)
    dock.monoplot_target.setLayer(points)
    assert dock.monoplot_target.currentLayer() is not points


def test_without_a_pose_or_a_dem_it_says_why(dock, picked):
    messages = []
    dock.message_pushed.connect(lambda title, text, level: messages.append(text))
    dock.set_dem_layer(None)
    dock.monoplot_action.trigger()
    assert not dock.monoplot_action.isChecked() and dock.image_canvas.mapTool() is not dock.monoplot_tool
    assert messages[-1] == "Monoplot: choose the DEM layer"
    dock.table.selectRow(0)
    dock.delete_selected()
    dock.table.selectRow(0)
    dock.delete_selected()
    dock.solve_now()
    assert dock.current_outcome() is None
    dock.monoplot_action.trigger()
    assert not dock.monoplot_action.isChecked()
    assert messages[-1] == "Monoplot: solve the pose first"


def test_measured_on_the_ellipsoid_in_a_projected_crs(dock, example, qtbot, tmp_path):
    """Control in UTM: lengths and areas on the project's ellipsoid, not on the grid."""
    from textbook_picks import pick_all

    src = QgsVectorLayer(f"{example / 'control.gpkg'}|layername=control", "control", "ogr")
    utm = QgsVectorLayer("PointZ?crs=EPSG:32650&field=pid:string", "control_utm", "memory")
    feats = []
    for f in src.getFeatures():
        g = QgsFeature(utm.fields())
        g.setGeometry(f.geometry())
        g["pid"] = str(f["pid"])
        feats.append(g)
    assert utm.dataProvider().addFeatures(feats)[0]
    QgsProject.instance().addMapLayer(utm)
    pick_all(dock, example, utm, qtbot)
    assert dock.current_outcome() is not None
    layer, path, centre, half, height = _dem(tmp_path, dock)
    dock.set_dem_layer(layer)
    # the project's ellipsoid (QGIS has one only with a project CRS), not the CRS's own (WGS 84)
    QgsProject.instance().setCrs(utm.crs())
    QgsProject.instance().setEllipsoid("EPSG:7022")
    assert QgsProject.instance().ellipsoid() == "EPSG:7022"
    xy = centre + half * np.array([[-0.5, -0.4], [0.3, -0.5], [0.45, 0.35]])
    ground = np.column_stack([xy, height(xy)])
    pixels = project(dock.solver.last_outcome.result, ground).pixels
    dock.set_monoplot_mode(POLYGON)
    _draw(qtbot, dock, pixels, finish="enter")
    shown = dock.monoplot_tool.last_measure
    out, _ = dock.monoplot_tool.last_feature
    (feature,) = list(out.getFeatures())
    assert np.abs(_vertices(feature)[:-1] - ground).max() < 0.3
    da = _da(dock)
    assert da.willUseEllipsoid()
    assert shown.ellipsoid == "EPSG:7022" and "EPSG:7022" in dock.pick_status.text()
    assert shown.area == pytest.approx(da.measureArea(feature.geometry()), rel=1e-9)
    wgs84 = QgsDistanceArea()
    wgs84.setSourceCrs(utm.crs(), QgsProject.instance().transformContext())
    assert wgs84.setEllipsoid("EPSG:7030")
    assert abs(wgs84.measureArea(feature.geometry()) - shown.area) > 1e-6 * shown.area
    planar = feature.geometry().area()
    # far from the zone's central meridian the grid's scale differs from the ground's by parts in 10⁴
    assert abs(shown.area - planar) > 1e-4 * planar
    p0 = QgsPointXY(*ground[0, :2])
    assert dock.monoplotter.measure(LINE, ground[:2]).length == pytest.approx(
        da.measureLine(p0, QgsPointXY(*ground[1, :2])), rel=1e-9)
    # into a layer in another CRS: X, Y transformed by QGIS, Z the DEM's
    from qgis.core import QgsCoordinateTransform

    geographic = QgsVectorLayer("LineStringZ?crs=EPSG:4326", "tracks", "memory")
    QgsProject.instance().addMapLayer(geographic)
    dock.set_monoplot_mode(LINE)
    dock.monoplot_target.setLayer(geographic)
    _draw(qtbot, dock, pixels[:2], finish="enter")
    (feature,) = list(geographic.getFeatures())
    got = _vertices(feature)
    xf = QgsCoordinateTransform(utm.crs(), geographic.crs(), QgsProject.instance())
    want = [xf.transform(QgsPointXY(*g[:2])) for g in ground[:2]]
    np.testing.assert_allclose(got[:, :2], [(p.x(), p.y()) for p in want], atol=1e-5)  # 1e-5° ~ 1 m
    assert np.abs(got[:, 2] - ground[:2, 2]).max() < 0.3


def test_every_miss_of_the_core_has_its_reason():
    from resect.core.monoplot import STATUSES
    from resect.plugin.monoplot_tool import miss_reason

    reasons = [miss_reason(s) for s in STATUSES if s != "ok"]
    assert len(set(reasons)) == len(reasons) == len(STATUSES) - 1
    assert "horizon" in miss_reason("above_horizon") and "no-data" in miss_reason("no_data")


def test_closing_the_window_or_unloading_leaves_no_drawing(plotting, qtbot, plugin, flush):
    dock, _, _, _, pixels, _ = plotting
    dock.set_monoplot_mode(LINE)
    tool = dock.monoplot_tool
    for k in range(2):
        _click(qtbot, dock, *pixels[k])
    bands = tool.bands()
    assert all(b.scene() is dock.image_canvas.scene() for b in bands)
    dock.close()
    QCoreApplication.processEvents()
    assert not dock.monoplot_action.isChecked() and dock.image_canvas.mapTool() is not tool
    assert all(b.scene() is None for b in bands) and tool.pixels == []
    plugin.show()
    dock.set_monoplot_mode(LINE)
    _click(qtbot, dock, *pixels[0])
    _click(qtbot, dock, *pixels[1])
    bands = tool.bands()
    plugin.unload()
    flush()
    assert all(b.scene() is None for b in bands)
    plugin.initGui()  # the fixture unloads again
