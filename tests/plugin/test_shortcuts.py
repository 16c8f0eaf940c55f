"""The window's keys: registered with QGIS's shortcut manager, and working wherever the focus is
on the plugin's canvases — the image canvas, the pair table and, while picking, the QGIS map —
even where QGIS's main window binds the same key (its undo, redo and zoom full are on the
fake iface's main window, as QgisApp has them)."""

import pytest
from qgis.gui import QgsGui
from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtGui import QKeySequence
from resect.plugin.shortcuts import DEFAULT_KEYS

CTRL, SHIFT, ALT, NONE = (Qt.KeyboardModifier.ControlModifier, Qt.KeyboardModifier.ShiftModifier,
                          Qt.KeyboardModifier.AltModifier, Qt.KeyboardModifier.NoModifier)


@pytest.fixture()
def active(picked, qgis_parent, qtbot):
    """The picked window docked in the active main window (application shortcuts are live)."""
    dock = picked[0]
    dock.setFloating(False)
    qgis_parent.resize(1500, 900)
    qgis_parent.show()
    qgis_parent.activateWindow()
    qtbot.waitExposed(qgis_parent)
    QCoreApplication.processEvents()
    yield picked
    qgis_parent.hide()


def press(qtbot, widget, key, mods=NONE):
    widget.setFocus()
    QCoreApplication.processEvents()
    qtbot.keyClick(widget, key, mods)
    QCoreApplication.processEvents()


def test_every_shortcut_is_registered_with_qgis(dock):
    manager = QgsGui.shortcutsManager()
    registered = {a.objectName(): a for a in manager.listActions()}
    for name, key in DEFAULT_KEYS.items():
        action = registered.get(name)
        assert action is not None, name
        assert action.parent() is dock
        assert manager.defaultKeySequence(action) == key, name
        assert action.shortcut() == QKeySequence(key), name
        assert manager.actionByName(action.text()) is action  # a text of its own: no clash with QGIS's
    texts = [a.text() for a in registered.values()]
    assert "Undo" not in texts and "Redo" not in texts


def test_undo_with_the_focus_on_the_map_right_after_linking(active, qtbot, full_iface):
    dock, pts, _, _ = active
    canvas = dock.map_canvas
    assert dock.pick_action.isChecked() and canvas.mapTool() is dock.control_tool
    before = len(full_iface.qgis_triggered)
    press(qtbot, canvas, Qt.Key.Key_Z, CTRL)
    assert [p.pid for p in dock.model.pairs()] == ["1", "2", "3"]  # the last link undone
    press(qtbot, canvas, Qt.Key.Key_Z, SHIFT | CTRL)
    assert [p.pid for p in dock.model.pairs()] == list(pts.ids)  # and redone
    assert full_iface.qgis_triggered[before:] == []  # QGIS's own undo and redo never fired
    # not picking, the map's keys are QGIS's again
    dock.pick_action.setChecked(False)
    press(qtbot, canvas, Qt.Key.Key_Z, CTRL)
    assert full_iface.qgis_triggered[before:] == ["mActionUndo"]
    assert dock.model.rowCount() == 4


def test_delete_with_the_focus_on_the_image(active, qtbot):
    dock = active[0]
    dock.select_pair(dock.model.pairs()[1].key)
    press(qtbot, dock.image_canvas, Qt.Key.Key_Delete)
    assert [p.pid for p in dock.model.pairs()] == ["1", "3", "4"]
    press(qtbot, dock.image_canvas, Qt.Key.Key_Z, CTRL)
    assert dock.model.rowCount() == 4
    dock.select_pair(dock.model.pairs()[0].key)
    press(qtbot, dock.table, Qt.Key.Key_Delete)
    assert [p.pid for p in dock.model.pairs()] == ["2", "3", "4"]


def test_pick_link_and_zoom_keys_on_the_image(active, qtbot, full_iface):
    dock = active[0]
    image = dock.image_canvas
    before = len(full_iface.qgis_triggered)
    press(qtbot, image, Qt.Key.Key_P)
    assert not dock.pick_action.isChecked()
    press(qtbot, image, Qt.Key.Key_P)
    assert dock.pick_action.isChecked()
    # link: an image point, then its id chosen in the list, then L
    dock.select_pair(dock.model.pairs()[3].key)
    dock.delete_selected()
    assert [p.pid for p in dock.model.pairs()] == ["1", "2", "3"]
    dock.picking.image_point_clicked(1002.2, 1916.3)
    dock.id_combo.setCurrentIndex(dock.id_combo.findText("4"))
    press(qtbot, image, Qt.Key.Key_L)
    assert [p.pid for p in dock.model.pairs()] == ["1", "2", "3", "4"]
    # zoom full, previous, next on the image canvas (QGIS's zoom full is on the same key)
    image.zoom_to_pixel(100, 100, 0.1)
    zoomed = image.extent()
    press(qtbot, image, Qt.Key.Key_F, CTRL | SHIFT)
    full = image.extent()
    assert full.width() > 10 * zoomed.width()
    press(qtbot, image, Qt.Key.Key_Left, ALT)
    assert image.extent() == zoomed
    press(qtbot, image, Qt.Key.Key_Right, ALT)
    assert image.extent() == full
    assert full_iface.qgis_triggered[before:] == []


def test_a_shortcut_changed_in_the_manager_is_the_one_that_works(active, qtbot):
    dock = active[0]
    manager = QgsGui.shortcutsManager()
    try:
        assert manager.setKeySequence(dock.delete_action, "Ctrl+Alt+D")
        dock.select_pair(dock.model.pairs()[0].key)
        press(qtbot, dock.image_canvas, Qt.Key.Key_Delete)
        assert dock.model.rowCount() == 4  # Del is no longer the plugin's
        press(qtbot, dock.image_canvas, Qt.Key.Key_D, CTRL | ALT)
        assert dock.model.rowCount() == 3
    finally:
        manager.setKeySequence(dock.delete_action, DEFAULT_KEYS["ResectDelete"])
