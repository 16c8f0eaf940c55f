"""Picks per image (another image brings its own pairs, never solved against the first one's;
the project keeps every image's) and a window that leaves nothing behind when closed
(markers, the pending pick, the hover marker, the map tool) and puts its markers back when
reopened."""

import shutil

from qgis.core import QgsPointXY, QgsProject
from qgis.gui import QgsMapCanvasItem, QgsMapToolPan
from qgis.PyQt.QtCore import QCoreApplication, QPoint
from textbook_picks import click, screen, textbook


def two_images(example):
    other = example / "other.png"
    shutil.copy(example / "photo.png", other)
    return str(example / "photo.png"), str(other)


def test_another_image_brings_its_own_pairs(picked, example):
    dock, pts, _, colrow = picked
    photo, other = two_images(example)
    before = dock.model.pairs()
    assert len(before) == 4 and dock.solver.last_outcome is not None
    dock.set_image(other)
    # the new image has no pairs: nothing is solved, the first image's picks are not used
    assert dock.model.rowCount() == 0
    dock.solve_now()
    assert dock.solver.last_outcome is None and not dock.result.is_error()
    assert dock.picks.count(photo) == 4
    # one pair on the second image; an undo never brings back the first image's pairs
    features = {f.pid: f for f in dock.control_source().features()}
    dock.add_pair_from_feature(features["3"].fid, 500.0, 600.0)
    assert [p.pid for p in dock.model.pairs()] == ["3"]
    dock.undo_stack.undo()
    dock.undo_stack.undo()
    assert dock.model.rowCount() == 0
    dock.undo_stack.redo()
    dock.set_image(photo)
    assert dock.model.pairs() == before  # back, as they were
    assert not dock.undo_stack.canUndo()
    dock.solve_now()
    assert dock.solver.last_outcome.job.keys == tuple(p.key for p in before)
    dock.set_image(other)
    assert [(p.pid, p.col, p.row) for p in dock.model.pairs()] == [("3", 500.0, 600.0)]


def test_an_outcome_for_another_image_is_never_shown(picked, example):
    dock = picked[0]
    photo, other = two_images(example)
    outcome = dock.solver.last_outcome
    assert outcome.job.image == photo
    dock.set_image(other)
    dock._solved(outcome)  # a late answer about the first image
    assert dock.model.rowCount() == 0 and dock.result.current_report() is None


def test_the_project_keeps_every_images_pairs(picked, example, tmp_path):
    dock = picked[0]
    photo, other = two_images(example)
    dock.set_image(other)
    features = {f.pid: f for f in dock.control_source().features()}
    dock.add_pair_from_feature(features["2"].fid, 10.0, 20.0)
    dock.set_image(photo)
    on_photo = dock.model.pairs()
    project = QgsProject.instance()
    path = str(tmp_path / "two.qgz")
    assert project.write(path)
    project.clear()
    assert dock.model.rowCount() == 0 and dock.picks.images() == []
    assert project.read(path)
    assert dock.image_path() == photo and dock.model.pairs() == on_photo
    assert dock.picks.count(other) == 1
    dock.set_image(other)
    assert [(p.pid, p.col, p.row) for p in dock.model.pairs()] == [("2", 10.0, 20.0)]


def test_pairs_made_before_any_image_go_to_the_first_image(dock, example, control_layer):
    pts, _, colrow = textbook(example)
    rows = ["id,col,row,X,Y,Z"] + [f"{pid},{c!r},{r!r},{g[0]!r},{g[1]!r},{g[2]!r}"
                                   for pid, (c, r), g in zip(pts.ids, colrow, pts.ground)]
    csv = example / "pixels.csv"
    csv.write_text("\n".join(rows) + "\n", encoding="utf-8")
    dock.set_control_layer(control_layer, "pid", "")
    assert dock.import_csv(str(csv))
    assert dock.model.rowCount() == 4 and dock.image_path() == ""
    dock.set_image(str(example / "photo.png"))
    assert dock.model.rowCount() == 4
    assert dock.load_camera(str(example / "photo.camera.json"))
    dock.solve_now()
    assert dock.solver.last_outcome is not None, dock.result.status.text()


def _items_on(canvas):
    return [i for i in canvas.scene().items() if isinstance(i, QgsMapCanvasItem)]


def test_closing_the_window_leaves_nothing_on_the_map_and_reopening_restores_it(picked, plugin, qtbot,
                                                                               control_layer):
    dock = picked[0]
    canvas = dock.map_canvas
    dock.overlay_combo.setLayer(control_layer)  # the control drawn in the image through the pose
    assert dock.overlay.points_band in _items_on(dock.image_canvas)
    pan = QgsMapToolPan(canvas)
    canvas.setMapTool(pan)
    dock.start_picking()
    base = len(_items_on(canvas)) - 4
    assert base >= 0
    # a pending image point (its marker), the hover marker of the control point under the mouse
    image = dock.image_canvas
    click(qtbot, image, QPoint(50, 50))
    assert dock._pending_image is not None
    pair = dock.model.pairs()[0]
    feature_pos = screen(canvas, QgsPointXY(pair.X, pair.Y))
    qtbot.mouseMove(canvas.viewport(), feature_pos + QPoint(2, 1))
    QCoreApplication.processEvents()
    dock.magnifier_action.setChecked(True)
    assert dock.aids.magnifier.isVisible()
    assert len(_items_on(canvas)) > base + 4  # the four map markers and the hover marker
    styles = {k: (ms[1].style(), ms[1].point()) for k, ms in dock.markers().items()}
    plugin.action.setChecked(False)  # the window closes
    QCoreApplication.processEvents()
    assert not dock.isVisible()
    assert len(_items_on(canvas)) == base  # no marker, no rubber band
    assert _items_on(image) == []
    assert canvas.mapTool() is pan and dock._pending_image is None
    assert not dock.aids.magnifier.isVisible()
    # reopened: the markers are back where they were, in their styles; the magnifier and the
    # picking tool too
    plugin.show()
    QCoreApplication.processEvents()
    assert len(_items_on(canvas)) == base + 4
    assert {k: (ms[1].style(), ms[1].point()) for k, ms in dock.markers().items()} == styles
    assert dock.overlay.points_band in _items_on(dock.image_canvas)  # drawn again
    assert dock.aids.magnifier.isVisible()
    dock.magnifier_action.setChecked(False)
    assert dock.pick_action.isChecked() and canvas.mapTool() is dock.control_tool
    dock.close()
    QCoreApplication.processEvents()
    assert canvas.mapTool() is pan and len(_items_on(canvas)) == base
    canvas.unsetMapTool(pan)
