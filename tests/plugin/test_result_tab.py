"""The Result tab one can live in: the six elements always shown whole, the rest scrolled and
the warnings collapsible, at 900 × 560 and with the fonts twice as large; no vectors and the
scale bar saying why without redundancy; the caption reset after a failed solve; a hint, not an
error, on an empty start; the metadata panel saying what went where, and a second write saying so."""

import copy

import pytest
from qgis.PyQt.QtCore import QCoreApplication, Qt
from qgis.PyQt.QtGui import QFont
from textbook_picks import pick, set_up, textbook

LEFT = Qt.MouseButton.LeftButton


def settle(widget):
    for _ in range(3):
        widget.grab()  # forces the pending layouts
        QCoreApplication.processEvents()


def many_warnings(report, n=30):
    report = copy.deepcopy(report)
    report["warnings"] = [{"code": "imprecise", "point": None,
                           "message": f"warning number {k} with a sentence long enough to wrap over several "
                                      "lines of the result panel at this width"} for k in range(n)]
    return report


def assert_elements_whole(dock):
    table = dock.result.elements
    assert table.rowCount() == 6
    height = table.viewport().height()
    for r in range(6):
        top = table.rowViewportPosition(r)
        assert top >= 0 and top + table.rowHeight(r) <= height, (r, top, table.rowHeight(r), height)
    # and the table itself is not cut off by the window: all of it is on screen
    visible = table.visibleRegion().boundingRect()
    assert visible.height() == table.height() and visible.width() > 0, (visible, table.size())


@pytest.mark.parametrize("scale", [1, 2])
def test_six_elements_whole_with_many_warnings_at_900_by_560(picked, scale):
    dock = picked[0]
    if scale != 1:  # what a 2× screen does to the layout: every font twice as large
        font = QFont(dock.font())
        font.setPointSizeF(font.pointSizeF() * scale)
        dock.setFont(font)
    dock.setFloating(True)
    dock.resize(900, 560)
    outcome = dock.solver.last_outcome
    dock.result.set_report(many_warnings(outcome.report), outcome.text, outcome.seconds)
    dock.tabs.setCurrentWidget(dock.result)
    settle(dock)
    assert_elements_whole(dock)
    assert [dock.result.elements.verticalHeaderItem(r).text() for r in range(6)] == \
        ["Xs", "Ys", "Zs", "φ", "ω", "κ"]
    # the warnings scroll below the elements
    scroll = dock.result.scroll
    assert scroll.verticalScrollBar().maximum() > 0
    assert dock.result.warnings_section.toggle.text() == "Warnings (30)"
    # collapsed, they are out of the way; expanded again, they come back
    dock.result.warnings_section.toggle.click()
    settle(dock)
    assert not dock.result.warnings.isVisible() and dock.result.warnings_section.toggle.isVisible()
    assert_elements_whole(dock)
    dock.result.warnings_section.toggle.click()
    settle(dock)
    assert dock.result.warnings.isVisible()


def test_elements_whole_at_the_default_size(plugin, full_iface, qgis_parent, picked):
    dock = picked[0]
    dock.setFloating(False)
    qgis_parent.resize(1400, 800)
    dock.tabs.setCurrentWidget(dock.result)
    outcome = dock.solver.last_outcome
    dock.result.set_report(many_warnings(outcome.report, 12), outcome.text, outcome.seconds)
    settle(qgis_parent)
    assert_elements_whole(dock)


def test_three_points_draw_no_vectors_and_say_why(dock, example, control_layer, qtbot):
    pts, _, colrow = textbook(example)
    set_up(dock, example, control_layer)
    for k in range(3):
        pick(qtbot, dock, *colrow[k], pts.ground[k, :2])
    dock.solve_now()
    assert dock.solver.last_outcome is not None
    assert dock._exaggeration == 0
    assert all(ms[0].vector() is None for ms in dock.markers().values())
    assert dock.scale_bar.text() == "No redundancy: residuals are zero by construction"
    # a fourth point: redundancy, vectors, a factor within the cap
    pick(qtbot, dock, *colrow[3], pts.ground[3, :2])
    dock.solve_now()
    assert 1 <= dock._exaggeration <= 10000
    assert all(ms[0].vector() is not None for ms in dock.markers().values())
    assert dock.scale_bar.text().startswith("Residual vectors ×")


def test_the_scale_bar_caption_is_reset_after_a_failed_solve(picked):
    dock = picked[0]
    assert dock.scale_bar.text().startswith("Residual vectors ×")
    dock.inputs.camera_edits["focal_length"].setText("-5")
    dock.inputs.camera_edits["focal_length"].editingFinished.emit()
    dock.solve_now()
    assert dock.result.is_error()
    assert dock.scale_bar.text() == "No residual vectors" and dock.scale_bar.bar_value is None
    assert all(ms[0].vector() is None for ms in dock.markers().values())


def test_an_empty_start_gives_a_hint_not_an_error(dock, example, control_layer):
    dock.solve_now()
    assert not dock.result.is_error()
    assert dock.result.status.text().startswith("Next: open the image")
    dock.set_image(str(example / "photo.png"))
    dock.solve_now()
    assert not dock.result.is_error() and "control point layer" in dock.result.status.text()
    dock.set_control_layer(control_layer, "pid", "")
    dock.inputs.camera_edits["focal_length"].setText("")
    dock.solve_now()
    status = dock.result.status.text()
    assert not dock.result.is_error()
    assert "f (mm): enter the focal length" in status and "0 control point(s) paired, 3 needed" in status


def test_the_metadata_panel_lists_what_went_where_and_a_second_write_says_so(picked, qtbot):
    dock = picked[0]
    result = dock.result
    assert not result.metadata_panel.isVisibleTo(result)
    messages = []
    dock.message_pushed.connect(lambda title, text, level: messages.append(text))
    qtbot.mouseClick(result.metadata_button, LEFT)
    assert result.metadata_panel.isVisibleTo(result)
    text = result.metadata_text.text()
    assert "Written to <b>photo.png</b>" in text
    # every part the core wrote, and where; the skipped ones with their reason
    assert "<b>gdal</b> → photo.png.aux.xml (PAM sidecar)" in text
    assert "<b>xmp</b> → photo.png (in the file)" in text
    assert "Skipped:" in text and "<b>exif</b>" in text
    assert messages[-1].startswith("Metadata written: ") and "again" not in messages[-1]
    qtbot.mouseClick(result.metadata_button, LEFT)
    again = result.metadata_text.text()
    assert again != text and "Written again to <b>photo.png</b>" in again and "same values" in again
    assert "written again, the same values as before" in messages[-1]
    # a changed orientation written over the old one says it replaced it
    pair = dock.model.pairs()[0]
    dock.picking.move_pair(pair.key, pair.col + 3, pair.row)
    dock.solve_now()
    qtbot.mouseClick(result.metadata_button, LEFT)
    assert "was replaced" in result.metadata_text.text()
