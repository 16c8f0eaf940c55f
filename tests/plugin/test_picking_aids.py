"""Picking aids: the cursor's (col, row) under the image, the magnifier window (the image's own
pixels around the cursor, for sub-pixel picking), the selected row brought into view on both
canvases, zoom previous / next on the image."""

import pytest
from qgis.core import QgsPointXY, QgsRectangle
from qgis.PyQt.QtCore import QCoreApplication, QEvent, QPoint, QPointF, Qt
from qgis.PyQt.QtGui import QMouseEvent
from textbook_picks import screen


def move(qtbot, canvas, pos):
    """The mouse moved to ``pos`` over the canvas (a move event of its own: the offscreen platform
    sends one to whichever window is under the global position, which may be another one)."""
    event = QMouseEvent(QEvent.Type.MouseMove, QPointF(pos), Qt.MouseButton.NoButton,
                        Qt.MouseButton.NoButton, Qt.KeyboardModifier.NoModifier)
    QCoreApplication.sendEvent(canvas.viewport(), event)
    QCoreApplication.processEvents()


def test_the_cursor_readout_follows_the_mouse_on_the_image(picked, qtbot):
    dock = picked[0]
    image = dock.image_canvas
    image.zoom_to_pixel(1000.0, 800.0, pixels_per_screen_pixel=0.1)
    pos = QPoint(120, 90)
    move(qtbot, image, pos)
    point = image.getCoordinateTransform().toMapCoordinates(pos.x(), pos.y())
    col, row = image.to_pixel(point)
    assert dock.cursor_label.text() == f"col {col:.2f}, row {row:.2f}"
    image.zoom_full()
    move(qtbot, image, QPoint(2, 2))  # the grey margin around the image
    assert dock.cursor_label.text().endswith("(outside the image)")


def test_the_magnifier_shows_the_images_own_pixels_under_the_cursor(picked, qtbot):
    dock, _, _, colrow = picked
    image = dock.image_canvas
    image.zoom_full()  # far out: one screen pixel is several image pixels
    dock.magnifier_action.setChecked(True)
    magnifier = dock.aids.magnifier
    assert magnifier.isVisible() and magnifier.isWindow()
    # over the black cross of point 1
    col, row = colrow[0]
    move(qtbot, image, screen(image, image.to_map(col, row)))
    magnifier.render_now()
    assert magnifier.centre is not None
    got = image.to_pixel(magnifier.centre)
    assert got == pytest.approx((col, row), abs=image.mapUnitsPerPixel())  # within a screen pixel
    assert not magnifier.image.isNull() and magnifier.image.width() == magnifier.SIDE
    assert magnifier.map_units_per_pixel() == pytest.approx(image.mapUnitsPerPixel() / magnifier.factor)
    # finer than the canvas: at 2 image pixels per screen pixel, ×8 shows a quarter of an image
    # pixel per magnifier pixel — and what it shows there is the image's own pixel
    from osgeo import gdal

    values = gdal.Open(dock.image_path()).ReadAsArray()
    image.zoom_to_pixel(col, row, pixels_per_screen_pixel=2.0)
    m = magnifier.map_units_per_pixel()
    assert m == pytest.approx(0.25, rel=0.01)  # sub-pixel: four magnifier pixels per image pixel
    mid = magnifier.SIDE // 2
    seen = []  # (the image's value, the magnifier's grey) under the crosshair
    for dc, dr in ((0, 0), (0.0, -12.0), (-12.0, 0.0), (-6.0, -6.0), (3.0, 0.0), (-30.0, -30.0)):
        move(qtbot, image, screen(image, image.to_map(col + dc, row + dr)))
        magnifier.render_now()
        c, r = image.to_pixel(magnifier.centre)
        grey = magnifier.image.pixelColor(mid, mid).lightness()
        seen.append((int(values[int(r + m / 2), int(c + m / 2)]), grey))
    assert len({v for v, _ in seen}) >= 3, seen  # dark, grey and light pixels were under it
    # the renderer stretches the contrast, so the greys are the values' in order, not equal
    for v1, g1 in seen:
        for v2, g2 in seen:
            assert (g1 < g2) if v1 < v2 else (abs(g1 - g2) <= 3 if v1 == v2 else True), seen
    # the wheel changes the factor within its range
    magnifier.set_factor(100)
    assert magnifier.factor == magnifier.FACTORS[-1]
    dock.magnifier_action.setChecked(False)
    assert not magnifier.isVisible()


def test_selecting_a_row_brings_the_point_into_view(picked):
    dock = picked[0]
    image, canvas = dock.image_canvas, dock.map_canvas
    pair = dock.model.pairs()[2]
    image.zoom_to_pixel(100.0, 100.0, pixels_per_screen_pixel=0.5)
    scale = image.mapUnitsPerPixel()
    away = QgsRectangle(pair.X + 50000, pair.Y + 50000, pair.X + 51000, pair.Y + 51000)
    canvas.setExtent(away)
    dock.table.clearSelection()
    dock.table.selectRow(2)
    centre = image.center()
    assert image.to_pixel(centre) == pytest.approx((pair.col, pair.row), abs=2 * scale)
    assert image.mapUnitsPerPixel() == pytest.approx(scale)  # panned, not zoomed
    assert canvas.extent().contains(QgsPointXY(pair.X, pair.Y))
    # a pair selected by clicking its marker (or just added) moves nothing
    image.zoom_to_pixel(100.0, 100.0, pixels_per_screen_pixel=0.5)
    before = image.extent()
    dock.select_pair(dock.model.pairs()[0].key)
    assert image.extent() == before


def test_zoom_previous_and_next_on_the_image(picked):
    dock = picked[0]
    image = dock.image_canvas
    dock.set_image(dock.image_path())  # a fresh history
    assert not dock.zoom_previous_action.isEnabled() and not dock.zoom_next_action.isEnabled()
    image.zoom_to_pixel(300.0, 300.0, 0.2)
    first = image.extent()
    image.zoom_to_pixel(1500.0, 1500.0, 0.05)
    second = image.extent()
    assert dock.zoom_previous_action.isEnabled()
    dock.zoom_previous_action.trigger()
    assert image.extent() == first and dock.zoom_next_action.isEnabled()
    dock.zoom_next_action.trigger()
    assert image.extent() == second
