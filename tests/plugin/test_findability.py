"""Findability of the window itself: a first, docked size that shows the whole Inputs form, table
cells shown whole before anything is solved, the camera's fields side by side as they belong."""

import pytest
from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtWidgets import QGridLayout
from resect.plugin.pairs import Pair
from textbook_picks import textbook


def settle(widget):
    for _ in range(3):
        widget.grab()
        QCoreApplication.processEvents()


def assert_inputs_whole(dock):
    page = dock.inputs_page
    form = dock.inputs
    assert page.viewport().width() >= form.minimumSizeHint().width(), (page.viewport().width(),
                                                                        form.minimumSizeHint().width())
    assert form.width() <= page.viewport().width()
    for name in ("ResectOpenImage", "ResectLoadCamera", "ResectSaveCamera"):
        button = form.findChild(type(form.open_image), name)
        right = button.mapTo(page.viewport(), button.rect().topRight()).x()
        assert right <= page.viewport().width(), name


@pytest.fixture()
def docked(plugin, qgis_parent):
    """The window as QGIS first shows it: docked on the right of a 1600 × 900 main window."""
    main = plugin.iface.mainWindow()
    assert main is qgis_parent
    dock = plugin.dock
    dock.setFloating(False)
    main.resize(1600, 900)
    main.show()
    plugin.show()
    settle(main)
    yield dock
    main.hide()


def test_the_first_docked_size_shows_the_whole_inputs_form(docked):
    dock = docked
    assert dock.width() >= dock.sizeHint().width() - 2
    assert dock.sizeHint().width() > 571  # the size that clipped the form
    dock.tabs.setCurrentWidget(dock.inputs_page)
    settle(dock)
    assert_inputs_whole(dock)
    # the image keeps the larger share
    image, right = dock.splitter.sizes()
    assert image >= 240 and right >= dock.tabs.minimumSizeHint().width()


def test_floating_at_900_by_560_the_form_is_whole_too(dock):
    dock.resize(900, 560)
    dock.tabs.setCurrentWidget(dock.inputs_page)
    settle(dock)
    assert dock.size().width() == 900 and dock.size().height() == 560
    assert_inputs_whole(dock)


def test_table_cells_are_whole_before_the_first_solve(plugin, qgis_parent, example, control_layer):
    """Pairs restored while the window is hidden (a project read), shown before any solve."""
    dock = plugin.dock
    pts, _, colrow = textbook(example)
    dock.set_image(str(example / "photo.png"))
    dock.load_camera(str(example / "photo.camera.json"))
    dock.set_control_layer(control_layer, "pid", "")
    dock.solver.shutdown()  # nothing is solved: the cells as they are before the first solve
    dock.model.set_pairs([Pair(key=k + 1, pid=f"GCP-{pts.ids[k]}-north", col=colrow[k][0], row=colrow[k][1],
                               X=pts.ground[k][0] + 500000.0, Y=pts.ground[k][1] + 4000000.0,
                               Z=pts.ground[k][2]) for k in range(4)])
    qgis_parent.resize(1600, 900)
    qgis_parent.show()
    plugin.show()
    settle(qgis_parent)
    table, model = dock.table, dock.model
    metrics = table.fontMetrics()
    for r in range(model.rowCount()):
        for c in range(model.columnCount()):
            text = str(model.data(model.index(r, c)) or "")
            assert metrics.horizontalAdvance(text) + 4 <= table.columnWidth(c), (r, c, text)
    header = table.horizontalHeader()
    for c in range(model.columnCount()):
        text = model.headerData(c, Qt.Orientation.Horizontal)
        assert header.fontMetrics().horizontalAdvance(text) <= header.sectionSize(c), text
    qgis_parent.hide()


def test_the_camera_fields_are_paired_as_they_belong(dock):
    grid = dock.inputs.camera_edits["focal_length"].parentWidget().layout()
    assert isinstance(grid, QGridLayout)

    def row_of(name):
        row, col, _, _ = grid.getItemPosition(grid.indexOf(dock.inputs.camera_edits[name]))
        return row, col

    rows = {}
    for name in ("focal_length", "x0", "y0", "px", "py", "k1", "k2", "k3", "p1", "p2"):
        r, c = row_of(name)
        rows.setdefault(r, []).append((c, name))
    assert [[n for _, n in sorted(v)] for _, v in sorted(rows.items())] == \
        [["focal_length"], ["x0", "y0"], ["px", "py"], ["k1", "k2", "k3"], ["p1", "p2"]]
    # each field has its label to its left, the one the messages use
    label = grid.itemAtPosition(row_of("px")[0], row_of("px")[1] - 1).widget()
    assert label.text() == "px (mm)" and label.buddy() is dock.inputs.camera_edits["px"]
