"""The pose used in QGIS: camera and footprint layers, vector layers drawn in the image, the orthophoto."""

import os

import numpy as np
import pytest
from qgis.core import QgsProject, QgsVectorFileWriter, QgsVectorLayer, QgsWkbTypes
from resect.core.footprint import footprint


def _layers(dock):
    return dock.pose_layers.layer("camera"), dock.pose_layers.layer("footprint")


def test_camera_and_footprint_layers_follow_the_solve(picked, flush):
    dock, pts, cam, _ = picked
    outcome = dock.solver.last_outcome
    camera, fp_layer = _layers(dock)
    assert camera is not None and fp_layer is not None
    project = QgsProject.instance()
    assert project.mapLayer(camera.id()) is camera and project.mapLayer(fp_layer.id()) is fp_layer
    assert camera.providerType() == "memory" and fp_layer.providerType() == "memory"
    assert camera.crs() == dock.control.source.crs and fp_layer.crs() == camera.crs()
    assert QgsWkbTypes.hasZ(camera.wkbType()) and QgsWkbTypes.hasZ(fp_layer.wkbType())
    # the camera is the solve's projection centre
    (feat,) = list(camera.getFeatures())
    p = feat.geometry().constGet()
    np.testing.assert_allclose([p.x(), p.y(), p.z()], outcome.result.position, atol=1e-6)
    assert feat["image"] == dock.image_path()
    # the footprint is the core's, on the control's mean height
    expected = footprint(outcome.result, height=float(np.mean(pts.ground[:, 2])))
    (feat,) = list(fp_layer.getFeatures())
    ring = feat.geometry().constGet().exteriorRing()
    got = np.array([(ring.xAt(i), ring.yAt(i), ring.zAt(i)) for i in range(ring.numPoints())])
    np.testing.assert_allclose(got[:-1], expected.polygon, atol=1e-6)
    np.testing.assert_allclose(got[-1], got[0])
    assert feat.geometry().area() > 0

    # live: a pair deleted moves the pose, and the same layers show the new one
    dock.table.selectRow(0)
    dock.delete_selected()
    dock.solve_now()
    (feat,) = list(camera.getFeatures())
    p = feat.geometry().constGet()
    np.testing.assert_allclose([p.x(), p.y(), p.z()], dock.solver.last_outcome.result.position, atol=1e-6)
    assert _layers(dock) == (camera, fp_layer)
    # too few pairs: no pose, empty layers
    dock.table.selectRow(0)
    dock.delete_selected()
    dock.solve_now()
    assert camera.featureCount() == 0 and fp_layer.featureCount() == 0
    dock.undo_stack.undo()
    dock.solve_now()
    assert camera.featureCount() == 1 and fp_layer.featureCount() == 1


def test_a_removed_layer_comes_back_and_unload_removes_them(plugin, picked, flush):
    dock = picked[0]
    camera, fp_layer = _layers(dock)
    QgsProject.instance().removeMapLayer(camera.id())
    assert dock.pose_layers.layer("camera") is None
    dock.solve_now()  # the next solve brings it back
    camera = dock.pose_layers.layer("camera")
    assert camera is not None and camera.featureCount() == 1
    assert dock.pose_layers.layer("footprint") is fp_layer
    ids = [camera.id(), fp_layer.id()]
    plugin.unload()
    flush()
    assert all(QgsProject.instance().mapLayer(i) is None for i in ids)
    plugin.initGui()  # the fixture unloads again


@pytest.mark.parametrize("kept", ["camera", "footprint"])
def test_a_layer_made_permanent_stays_after_unload(plugin, picked, flush, tmp_path, kept):
    dock = picked[0]
    layer = dock.pose_layers.layer(kept)
    path = str(tmp_path / f"{kept}.gpkg")
    options = QgsVectorFileWriter.SaveVectorOptions()
    options.driverName = "GPKG"
    err = QgsVectorFileWriter.writeAsVectorFormatV3(layer, path, QgsProject.instance().transformContext(),
                                                    options)
    assert err[0] == QgsVectorFileWriter.WriterError.NoError
    layer.setDataSource(path, layer.name(), "ogr")  # what QGIS's "Make Permanent" does
    assert layer.isValid() and layer.featureCount() == 1
    lid = layer.id()
    plugin.unload()
    flush()
    assert QgsProject.instance().mapLayer(lid) is not None
    assert isinstance(QgsProject.instance().mapLayer(lid), QgsVectorLayer)
    plugin.initGui()


# ---------------------------------------------------------------------- layers drawn in the image
def _band_points(band):
    geometry = band.asGeometry()
    return np.array([(v.x(), v.y()) for v in geometry.vertices()])


def test_the_control_layer_drawn_in_the_image_through_the_pose(picked, control_layer, plugin, flush):
    from resect.core.projection import project

    dock, pts, cam, _ = picked
    dock.overlay_combo.setLayer(control_layer)
    outcome = dock.solver.last_outcome
    ground = np.array([(f.geometry().constGet().x(), f.geometry().constGet().y(), f.geometry().constGet().z())
                       for f in control_layer.getFeatures()])
    expected = project(outcome.result, ground).pixels
    np.testing.assert_allclose(dock.overlay.pixels, expected, atol=1e-9)
    # the drawn points are those pixels on the image canvas, near the picked crosses
    image = dock.image_canvas
    want = np.array([(image.to_map(c, r).x(), image.to_map(c, r).y()) for c, r in expected])
    np.testing.assert_allclose(_band_points(dock.overlay.points_band), want, atol=1e-9)
    colrow = np.array([(p.col, p.row) for p in dock.model.pairs()])
    assert np.abs(expected[:len(colrow)] - colrow).max() < 0.5
    # no layer: nothing drawn, no rubber band left on the image canvas
    bands = (dock.overlay.points_band, dock.overlay.lines_band)
    dock.overlay_combo.setLayer(None)
    assert dock.overlay.points_band is None and not len(dock.overlay.pixels)
    assert all(b.scene() is None for b in bands)
    # unload: the rubber bands of a drawn layer leave the image canvas
    dock.overlay_combo.setLayer(control_layer)
    bands = (dock.overlay.points_band, dock.overlay.lines_band)
    assert all(b.scene() is image.scene() for b in bands)
    plugin.unload()
    flush()
    assert all(b.scene() is None for b in bands)
    plugin.initGui()


def test_a_line_layer_without_z_is_drawn_on_the_mean_control_height(picked):
    from qgis.core import QgsFeature, QgsGeometry, QgsPointXY, QgsVectorLayer
    from resect.core.projection import project

    dock, pts, cam, _ = picked
    crs = dock.control.source.crs
    lines = QgsVectorLayer("LineString", "roads", "memory")
    lines.setCrs(crs)
    xy = pts.ground[:, :2]
    feat = QgsFeature()
    feat.setGeometry(QgsGeometry.fromPolylineXY([QgsPointXY(*p) for p in xy]))
    assert lines.dataProvider().addFeatures([feat])[0]
    QgsProject.instance().addMapLayer(lines)
    dock.overlay_combo.setLayer(lines)
    ground = np.column_stack([xy, np.full(len(xy), np.mean(pts.ground[:, 2]))])
    expected = project(dock.solver.last_outcome.result, ground).pixels
    np.testing.assert_allclose(dock.overlay.pixels, expected, atol=1e-9)
    image = dock.image_canvas
    want = np.array([(image.to_map(c, r).x(), image.to_map(c, r).y()) for c, r in expected])
    np.testing.assert_allclose(_band_points(dock.overlay.lines_band), want, atol=1e-9)
    # the next solve redraws it; no pose clears it
    dock.table.selectRow(0)
    dock.delete_selected()
    dock.solve_now()
    outcome = dock.solver.last_outcome  # the mean height of the points it solved with
    ground[:, 2] = np.mean(outcome.job.points.ground[:, 2])
    np.testing.assert_allclose(dock.overlay.pixels, project(outcome.result, ground).pixels, atol=1e-9)
    dock.table.selectRow(0)
    dock.delete_selected()
    bands = (dock.overlay.points_band, dock.overlay.lines_band)
    dock.solve_now()
    assert dock.overlay.lines_band is None and all(b.scene() is None for b in bands)


# ---------------------------------------------------------------------- orthorectify
def _flat_dem(path, fp, z, crs_wkt="", margin=200.0, step=20.0):
    from osgeo import gdal

    x0, y0 = fp.polygon[:, 0].min() - margin, fp.polygon[:, 1].max() + margin
    nx = int((fp.polygon[:, 0].max() + margin - x0) / step) + 1
    ny = int((y0 - fp.polygon[:, 1].min() + margin) / step) + 1
    ds = gdal.GetDriverByName("GTiff").Create(str(path), nx, ny, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((x0, step, 0, y0, 0, -step))
    if crs_wkt:
        ds.SetProjection(crs_wkt)
    ds.GetRasterBand(1).WriteArray(np.full((ny, nx), z, dtype=np.float32))
    ds = None
    return str(path)


def test_orthorectify_adds_the_orthophoto_and_names_the_file_on_failure(picked, tmp_path):
    from qgis.core import QgsRasterLayer
    from resect.core.ortho import orthorectify

    dock, pts, cam, _ = picked
    z = float(np.mean(pts.ground[:, 2]))
    dem_path = _flat_dem(tmp_path / "dem.tif", dock.pose_layers.last_footprint, z,
                         dock.control.source.crs.toWkt())
    dem = QgsRasterLayer(dem_path, "dem", "gdal")
    assert dem.isValid()
    QgsProject.instance().addMapLayer(dem)
    out = str(tmp_path / "ortho.tif")
    layer = dock.ortho.run(dem, out, 40.0)
    assert layer is not None and layer.isValid()
    assert QgsProject.instance().mapLayer(layer.id()) is layer
    # the core's orthophoto, as the core writes it
    mine = orthorectify(dock.image_path(), dock.solver.last_outcome.result, dem_path, 40.0,
                        str(tmp_path / "mine.tif"))
    assert (layer.width(), layer.height()) == mine.size
    assert layer.extent().xMinimum() == pytest.approx(mine.geotransform[0])
    # failure: one message naming the output and the cause, nothing written
    far = QgsRasterLayer(_flat_dem(tmp_path / "far.tif", dock.pose_layers.last_footprint, z + 1e5), "far",
                         "gdal")
    messages = []
    dock.message_pushed.connect(lambda title, text, level: messages.append(text))
    bad = str(tmp_path / "bad.tif")
    assert dock.ortho.run(far, bad, 40.0) is None
    assert messages and messages[-1].startswith(bad + ": ")
    assert not os.path.exists(bad)
    assert dock.ortho_action.text().startswith("Orthorectify")


def test_orthorectify_offers_the_window_s_dem_and_can_be_cancelled(picked, tmp_path, monkeypatch):
    from qgis.core import QgsRasterLayer
    from qgis.PyQt.QtWidgets import QDialog, QProgressDialog
    from resect.plugin import ortho_action

    dock, pts, cam, _ = picked
    z = float(np.mean(pts.ground[:, 2]))
    dem = QgsRasterLayer(_flat_dem(tmp_path / "dem.tif", dock.pose_layers.last_footprint, z,
                                   dock.control.source.crs.toWkt()), "dem", "gdal")
    other = QgsRasterLayer(_flat_dem(tmp_path / "other.tif", dock.pose_layers.last_footprint, z), "other",
                           "gdal")
    QgsProject.instance().addMapLayers([other, dem])
    dock.set_dem_layer(dem)
    offered = []

    def exec_(dialog):  # the dialog as the analyst sees it: the window's DEM chosen
        offered.append(dialog.dem.currentLayer())
        dialog.resolution.setValue(5.0)  # several blocks
        dialog.output.setFilePath(str(tmp_path / "cancelled.tif"))
        return QDialog.DialogCode.Accepted

    monkeypatch.setattr(ortho_action.OrthoDialog, "exec", exec_)
    fractions = []
    monkeypatch.setattr(QProgressDialog, "wasCanceled",
                        lambda self: fractions.append(self.value()) or self.value() >= 30)
    messages = []
    dock.message_pushed.connect(lambda title, text, level: messages.append(text))
    result = dock.ortho.ask()
    assert offered == [dem], offered
    assert result is None, (fractions, messages)
    assert 30 <= fractions[-1] < 100 and fractions == sorted(fractions) and "cancelled" in messages[-1]
    assert not os.path.exists(tmp_path / "cancelled.tif")
