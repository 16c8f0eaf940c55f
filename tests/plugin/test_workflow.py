"""The whole workflow by simulated mouse clicks on the two canvases, on the textbook example.

The example image puts the textbook's photo coordinates on pixels (x = (col − W/2)·px,
y = (H/2 − row)·py, 0.1 mm pixels); the analyst zooms in on each cross and clicks it, then
clicks the control point on the map.  Residuals in the table must be the core's, undo/redo
must restore the pairs, the project must bring them back, the .points file must round-trip.
"""

import json

import numpy as np
import pytest
from qgis.core import QgsPointXY, QgsProject
from qgis.PyQt.QtCore import QPoint, Qt
from resect.core import solve
from resect.core.control import ControlPoints, read_csv
from resect.core.errors import ResectError
from resect.core.points_file import read_points
from resect.plugin.pair_model import COL
from resect.plugin.pairs import CHECK, CONTROL
from textbook_picks import LEFT, click, pick, screen, set_up, textbook


def table_values(model, column):
    return [model.data(model.index(r, COL[column])) for r in range(model.rowCount())]


def test_clicks_make_pairs_and_the_live_solution(picked, qtbot):
    dock, pts, cam, colrow = picked
    model = dock.model
    assert model.rowCount() == 4
    pairs = model.pairs()
    assert [p.pid for p in pairs] == list(pts.ids)
    # the clicked pixels are within a fraction of a screen pixel (0.02 px here) of the crosses
    got = np.array([(p.col, p.row) for p in pairs])
    assert np.abs(got - colrow).max() < 0.03
    # the ground comes from the layer (snapped), Z from the PointZ geometry
    np.testing.assert_allclose([(p.X, p.Y, p.Z) for p in pairs], pts.ground, atol=1e-9)
    # the live result: the textbook's projection centre (the clicks move it by centimetres)
    outcome = dock.solver.last_outcome
    assert outcome is not None
    np.testing.assert_allclose(outcome.result.position, [39795.45, 27476.46, 7572.69], atol=0.6)
    # the result panel shows the six elements and σ0 from the core's report
    elements = dock.result.elements
    assert float(elements.item(0, 0).text()) == pytest.approx(outcome.report["position"][0], abs=1e-4)
    assert float(elements.item(5, 0).text()) == pytest.approx(outcome.report["angles"]["kappa"], abs=1e-6)
    assert "σ0" in dock.result.sigma0.text()
    assert "Xs" in dock.result.report.toPlainText()


def test_table_residuals_equal_the_core(picked):
    dock, pts, cam, _ = picked
    pairs = dock.model.pairs()
    # solve independently with the core on what the table holds
    mine = ControlPoints(ids=[p.pid for p in pairs], image=[(p.col, p.row) for p in pairs],
                         ground=[(p.X, p.Y, p.Z) for p in pairs], unit="px")
    core = solve(mine, cam)
    expected_px = core.residuals / np.asarray(cam.pixel_size)
    got = np.array([[float(v) for v in table_values(dock.model, c)] for c in ("vx", "vy", "v")]).T
    np.testing.assert_allclose(got[:, :2], expected_px, atol=6e-4)  # the table shows 3 decimals
    np.testing.assert_allclose(got[:, 2], np.hypot(*expected_px.T), atol=6e-4)
    for p, v in zip(pairs, expected_px):
        np.testing.assert_allclose(dock.model.residual(p.key)[:2], v, rtol=1e-9, atol=1e-12)
    # and the residual vectors on the image: −v exaggerated, in map units (image pixels)
    n = dock._exaggeration
    assert n > 1 and dock.scale_bar.exaggeration == n
    for p, v in zip(pairs, expected_px):
        vec = dock.markers()[p.key][0].vector()
        np.testing.assert_allclose(vec, -v * n, rtol=1e-9, atol=1e-9)
    assert f"×{n}" in dock.scale_bar.text()


def test_undo_redo_and_delete(picked, qtbot):
    dock, pts, _, _ = picked
    model = dock.model
    dock.undo_action.trigger()
    assert model.rowCount() == 3
    dock.solve_now()
    assert dock.solver.last_outcome.result.n_points == 3
    dock.redo_action.trigger()
    assert [p.pid for p in model.pairs()] == list(pts.ids)
    dock.select_pair(model.pairs()[1].key)
    dock.delete_action.trigger()
    assert [p.pid for p in model.pairs()] == ["1", "3", "4"]
    dock.undo_stack.undo()
    assert [p.pid for p in model.pairs()] == list(pts.ids)  # back in its place


def test_selecting_highlights_both_markers(picked):
    from resect.plugin.canvas_items import NORMAL, SELECTED

    dock, _, _, _ = picked
    key = dock.model.pairs()[2].key
    dock.table.selectRow(2)
    im, mm = dock.markers()[key]
    assert im.style() == SELECTED and mm.style() == SELECTED
    others = [m for k, ms in dock.markers().items() if k != key for m in ms]
    assert all(m.style() == NORMAL for m in others)


def test_drag_a_marker_moves_the_pair_and_undo_puts_it_back(picked, qtbot):
    dock, _, _, colrow = picked
    image = dock.image_canvas
    pair = dock.model.pairs()[0]
    image.zoom_to_pixel(pair.col, pair.row, pixels_per_screen_pixel=0.5)
    start = dock.marker_screen_pos(pair.key)
    end = start + QPoint(20, 10)
    vp = image.viewport()
    qtbot.mousePress(vp, LEFT, Qt.KeyboardModifier.NoModifier, start)
    qtbot.mouseMove(vp, start + QPoint(10, 5))
    qtbot.mouseMove(vp, end)
    qtbot.mouseRelease(vp, LEFT, Qt.KeyboardModifier.NoModifier, end)
    moved = dock.model.pair(pair.key)
    assert moved.col == pytest.approx(pair.col + 10, abs=0.3)  # 20 screen px at 0.5 px per screen px
    assert moved.row == pytest.approx(pair.row + 5, abs=0.3)
    dock.solve_now()
    assert max(abs(v) for v in dock.model.residual(pair.key)[:2]) > 1  # a visible blunder now
    dock.undo_stack.undo()
    assert dock.model.pair(pair.key) == pair


def test_edit_in_the_table_is_undoable(picked):
    dock, _, _, _ = picked
    model = dock.model
    idx = model.index(3, COL["use"])
    assert model.setData(idx, "check")
    assert model.pairs()[3].role == CHECK
    dock.solve_now()
    assert dock.solver.last_outcome.result.n_used == 3
    assert not model.setData(model.index(0, COL["Z"]), "abc")  # refused, not a traceback
    assert not model.setData(model.index(0, COL["id"]), "2")  # 2 is already paired
    assert model.setData(model.index(0, COL["Z"]), "2200.5")
    assert model.pairs()[0].Z == 2200.5
    dock.undo_stack.undo()
    dock.undo_stack.undo()
    assert model.pairs()[0].Z == 2195.17 and model.pairs()[3].role == CONTROL


def test_errors_from_the_core_show_inline_never_a_traceback(picked):
    dock, _, _, _ = picked
    dock.inputs.camera_edits["focal_length"].setText("-5")
    dock.inputs.camera_edits["focal_length"].editingFinished.emit()
    dock.solve_now()
    assert dock.result.is_error()
    # named by the label the analyst sees, not the core's key, and the field highlighted
    status = dock.result.status.text()
    assert status.startswith("f (mm): ") and "focal_length" not in status
    assert dock.inputs.highlighted() == ["focal_length"]
    assert dock.tabs.currentWidget() is dock.inputs_page
    assert dock.model.residual(dock.model.pairs()[0].key) is None
    dock.inputs.camera_edits["focal_length"].setText("153.24")
    dock.inputs.camera_edits["focal_length"].editingFinished.emit()
    dock.solve_now()
    assert not dock.result.is_error()
    assert dock.inputs.highlighted() == []


def test_the_project_keeps_the_pairs(picked, tmp_path):
    dock, pts, _, _ = picked
    before = dock.model.pairs()
    project = QgsProject.instance()
    assert project.isDirty()  # writeEntry on every change
    path = str(tmp_path / "resect.qgz")
    assert project.write(path)
    project.clear()
    assert dock.model.rowCount() == 0
    assert project.read(path)
    assert dock.model.pairs() == before
    assert dock.image_path().endswith("photo.png")
    assert dock.inputs.camera_values()["focal_length"] == 153.24
    assert dock.control_source() is not None and dock.control_source().id_field == "pid"
    assert dock.solver.last_outcome is not None  # solved again on reading


def test_points_round_trip(picked, tmp_path):
    dock, pts, _, _ = picked
    before = dock.model.pairs()
    dock.model.setData(dock.model.index(1, COL["use"]), "no")
    before = dock.model.pairs()
    dock.solve_now()
    path = tmp_path / "photo.png.points"
    assert dock.export_points(str(path))
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[1] == "mapX,mapY,sourceX,sourceY,enable,dX,dY,residual"
    pf = read_points(path)
    np.testing.assert_array_equal(pf.pixel, [(p.col, p.row) for p in before])
    assert pf.enabled.tolist() == [True, False, True, True]
    # dX, dY are the table's residuals in pixels
    np.testing.assert_allclose(pf.residuals[:, 0], [dock.model.residual(p.key)[0] for p in before])
    dock.clear_pairs()
    assert dock.model.rowCount() == 0
    assert dock.import_points(str(path))
    after = dock.model.pairs()
    strip = [(p.pid, p.col, p.row, p.X, p.Y, p.Z, p.role, p.fid) for p in before]
    assert [(p.pid, p.col, p.row, p.X, p.Y, p.Z, p.role, p.fid) for p in after] == strip
    dock.undo_stack.undo()  # the import is one undo step
    assert dock.model.rowCount() == 0


def test_points_import_of_an_old_file_matches_control_by_position(dock, example, control_layer, tmp_path):
    pts, _, colrow = textbook(example)
    set_up(dock, example, control_layer)
    rows = ["mapX\tmapY\tpixelX\tpixelY\tenable"]
    for k in range(4):
        rows.append(f"{pts.ground[k, 0]!r}\t{pts.ground[k, 1]!r}\t{colrow[k, 0]!r}\t{-colrow[k, 1]!r}\t1")
    rows.append("1\t2\t3\t-4\t1")  # no control point there
    path = tmp_path / "old.points"
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    assert dock.import_points(str(path))
    pairs = dock.model.pairs()
    assert [p.pid for p in pairs[:4]] == list(pts.ids)
    assert not pairs[4].complete and pairs[4].role == "unused"
    dock.solve_now()
    np.testing.assert_allclose(dock.solver.last_outcome.result.position, [39795.45, 27476.46, 7572.69],
                               atol=0.05)


def test_gcp_csv_import_and_export(dock, example, control_layer, tmp_path):
    set_up(dock, example, control_layer)
    assert dock.import_csv(str(example / "gcps.csv"))  # photo mm, converted with the camera
    pts, cam, colrow = textbook(example)
    np.testing.assert_allclose([(p.col, p.row) for p in dock.model.pairs()], colrow, atol=1e-9)
    dock.solve_now()
    core = solve(pts, cam)
    np.testing.assert_allclose(dock.solver.last_outcome.result.position, core.position, atol=1e-6)
    out = tmp_path / "pairs.csv"
    assert dock.export_csv(str(out))
    back = read_csv(out)
    assert back.unit == "px" and list(back.ids) == list(pts.ids)
    np.testing.assert_allclose(back.image, colrow, atol=1e-9)


def test_report_json_is_the_core_report(picked, tmp_path):
    dock, _, _, _ = picked
    path = tmp_path / "report.json"
    assert dock.save_report(str(path))
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data == json.loads(json.dumps(dock.solver.last_outcome.report))
    assert data["angles"]["convention"] == "pok" and len(data["residuals"]) == 4
    dock.copy_report()
    from qgis.PyQt.QtWidgets import QApplication

    assert QApplication.clipboard().text().startswith("Resect")


def test_angle_options_reach_the_report(picked):
    dock, _, _, _ = picked
    inputs = dock.inputs
    inputs.convention.setCurrentIndex(inputs.convention.findData("opk"))
    inputs.unit.setCurrentIndex(inputs.unit.findData("gon"))
    dock.solve_now()
    angles = dock.solver.last_outcome.report["angles"]
    assert angles["convention"] == "opk" and angles["unit"] == "gon"
    assert dock.result.elements.item(3, 2).text() == "gon"


def test_write_metadata_button(picked, qtbot):
    from osgeo import gdal
    from resect.core.metadata.reader import read_metadata

    dock, _, _, _ = picked
    image = dock.image_path()
    pixels_before = gdal.Open(image).ReadAsArray()
    messages = []
    dock.message_pushed.connect(lambda title, text, level: messages.append(text))
    qtbot.mouseClick(dock.result.metadata_button, LEFT)
    assert messages and messages[-1].startswith("Metadata written")
    print(messages[-1])
    back = read_metadata(image)
    assert back["resect"] is not None and back["consistent"]
    report = dock.solver.last_outcome.report
    np.testing.assert_allclose(back["resect"]["position"], report["position"], rtol=0, atol=1e-6)
    np.testing.assert_allclose(back["resect"]["rotation_matrix"], report["rotation_matrix"], atol=1e-9)
    # it says where: the PNG's GDAL domain goes to the PAM sidecar
    assert "aux.xml" in messages[-1]
    np.testing.assert_array_equal(gdal.Open(image).ReadAsArray(), pixels_before)  # pixels untouched


def test_waiting_until_three_points(dock, example, control_layer, qtbot):
    pts, _, colrow = textbook(example)
    set_up(dock, example, control_layer)
    for k in range(2):
        pick(qtbot, dock, *colrow[k], pts.ground[k, :2])
    dock.solve_now()
    assert dock.solver.last_outcome is None
    assert "3 needed" in dock.result.status.text() and not dock.result.is_error()
    # pick by id from the list instead of the map
    image = dock.image_canvas
    image.zoom_to_pixel(*colrow[2], pixels_per_screen_pixel=0.02)
    click(qtbot, image, screen(image, image.to_map(*colrow[2])))
    dock.id_combo.setCurrentIndex(dock.id_combo.findText("3"))
    qtbot.mouseClick(dock.link_button, LEFT)
    assert [p.pid for p in dock.model.pairs()] == ["1", "2", "3"]
    dock.solve_now()
    assert dock.solver.last_outcome is not None
    assert any(w["code"] == "ambiguous" for w in dock.solver.last_outcome.report["warnings"])
    assert "ambiguous" in dock.result.warnings.text()


def test_a_right_click_cancels_a_pending_point(dock, example, control_layer, qtbot):
    set_up(dock, example, control_layer)
    image = dock.image_canvas
    click(qtbot, image, QPoint(100, 100))
    assert dock._pending_image is not None
    click(qtbot, image, QPoint(100, 100), Qt.MouseButton.RightButton)
    assert dock._pending_image is None and dock.model.rowCount() == 0


def test_live_solving_is_debounced_and_big_sets_go_to_a_task(picked, qtbot, monkeypatch):
    dock, _, _, _ = picked
    solver = dock.solver
    results = []
    solver.solved.connect(results.append)
    for _ in range(5):
        solver.schedule()
    qtbot.waitUntil(lambda: len(results) == 1, timeout=3000)
    qtbot.wait(2 * solver.DELAY_MS)
    assert len(results) == 1  # five changes, one solve
    monkeypatch.setattr(type(solver), "SYNC_LIMIT", 0)  # every solve in a QgsTask
    solver.solve_now()
    assert len(results) == 1  # not delivered synchronously
    qtbot.waitUntil(lambda: len(results) == 2, timeout=10000)
    np.testing.assert_allclose(results[1].result.position, results[0].result.position)


def test_no_pairs_without_control_layer(dock, example, qtbot):
    dock.set_image(str(example / "photo.png"))
    dock.start_picking()
    assert dock.add_pair_from_feature(1, 10, 10) is None
    assert dock.model.rowCount() == 0


def test_build_job_refuses_missing_pixel_size(picked):
    dock = picked[0]
    dock.inputs.camera_edits["px"].setText("")
    dock.inputs.camera_edits["py"].setText("")
    with pytest.raises(ResectError, match="pixel size") as err:
        dock._build_job()
    assert err.value.field == "px" and str(err.value).startswith("px (mm): ")


def test_control_in_a_projected_crs_with_a_z_field_picked_on_a_web_mercator_map(dock, example, qtbot,
                                                                                 qgis_new_project):
    """Any point layer: a memory layer in UTM with a height field; the map shows EPSG:3857."""
    from qgis.core import QgsCoordinateReferenceSystem, QgsFeature, QgsGeometry, QgsVectorLayer

    pts, cam, colrow = textbook(example)
    shift = np.array([400000.0, 5000000.0, 0.0])  # the textbook block moved into UTM zone 32N
    layer = QgsVectorLayer("Point?crs=EPSG:32632&field=name:string&field=h:double", "utm", "memory")
    feats = []
    for pid, g in zip(pts.ids, pts.ground + shift):
        f = QgsFeature(layer.fields())
        f.setAttributes([pid, float(g[2])])
        f.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(g[0], g[1])))
        feats.append(f)
    layer.dataProvider().addFeatures(feats)
    QgsProject.instance().addMapLayer(layer)
    dock.set_image(str(example / "photo.png"))
    dock.load_camera(str(example / "photo.camera.json"))
    dock.set_control_layer(layer, "name", "h")
    canvas = dock.map_canvas
    canvas.setDestinationCrs(QgsCoordinateReferenceSystem("EPSG:3857"))
    from qgis.core import QgsCoordinateTransform

    xf = QgsCoordinateTransform(layer.crs(), canvas.mapSettings().destinationCrs(), QgsProject.instance())
    extent = xf.transformBoundingBox(layer.extent())
    extent.scale(1.3)
    canvas.setExtent(extent)
    dock.start_picking()
    for k in range(4):
        web = xf.transform(QgsPointXY(*(pts.ground[k, :2] + shift[:2])))
        pick(qtbot, dock, *colrow[k], (web.x(), web.y()))
    assert [p.pid for p in dock.model.pairs()] == list(pts.ids)
    np.testing.assert_allclose([(p.X, p.Y, p.Z) for p in dock.model.pairs()], pts.ground + shift, atol=1e-6)
    dock.solve_now()
    outcome = dock.solver.last_outcome
    assert outcome is not None, dock.result.status.text()
    report = outcome.report
    assert report["frame"] == "local" and report["crs"]["epsg"] == 32632
    # the same block solved as plain Cartesian coordinates: the centre within the grid's scale
    # and the earth's curvature (a few metres at 7.5 km height)
    flat = solve(ControlPoints(ids=pts.ids, image=[(p.col, p.row) for p in dock.model.pairs()],
                               ground=pts.ground, unit="px"), cam)
    np.testing.assert_allclose(report["position"], flat.position + shift, atol=10.0)
    assert report["position_wgs84"]["lat"] == pytest.approx(45.4, abs=0.2)
    # a grid frame on request
    dock.inputs.frame.setCurrentIndex(dock.inputs.frame.findData("grid"))
    dock.solve_now()
    assert dock.solver.last_outcome.report["frame"] == "grid"


def test_closing_the_window_gives_the_map_tool_back(dock, plugin):
    from qgis.gui import QgsMapToolPan

    canvas = dock.map_canvas
    pan = QgsMapToolPan(canvas)
    canvas.setMapTool(pan)
    dock.start_picking()
    assert canvas.mapTool() is dock.control_tool
    plugin.action.setChecked(False)  # the toolbar button closes the window
    assert not dock.isVisible() and not dock.pick_action.isChecked()
    assert canvas.mapTool() is pan
    canvas.unsetMapTool(pan)


def test_gcp_list_export_for_opendronemap(dock, example, control_layer, qtbot, tmp_path):
    from qgis.core import QgsCoordinateReferenceSystem
    from resect.core.odm import read_gcp_list

    pts, cam, colrow = textbook(example)
    set_up(dock, example, control_layer)
    for k in range(len(pts)):
        pick(qtbot, dock, *colrow[k], pts.ground[k, :2])
    dock.model.setData(dock.model.index(2, COL["use"]), "check")
    path = tmp_path / "gcp_list.txt"
    # the example's control has no CRS: refused with a message, nothing written
    assert not dock.export_odm(str(path)) and not path.exists()
    control_layer.setCrs(QgsCoordinateReferenceSystem("EPSG:32650"))
    set_up(dock, example, control_layer)
    assert dock.export_odm(str(path))
    gcp = read_gcp_list(path)
    assert gcp.crs == "EPSG:32650"
    got = gcp.images["photo.png"]
    pairs = dock.model.pairs()
    assert list(got.ids) == ["1", "2", "CHK-3", "4"]
    assert got.roles[2] == "check"
    np.testing.assert_allclose(got.image, [(p.col, p.row) for p in pairs], atol=1e-9)
    np.testing.assert_allclose(got.ground, [(p.X, p.Y, p.Z) for p in pairs], atol=1e-9)
