"""Picking the textbook example by simulated clicks: shared by the plugin's workflow tests.

The example image puts the textbook's photo coordinates on pixels (x = (col − W/2)·px,
y = (H/2 − row)·py, 0.1 mm pixels); :func:`pick` zooms the image canvas in on a cross and
clicks it, then clicks the control point on the map (a few screen pixels off: it snaps).
The ``picked`` fixture (conftest.py) picks all four.
"""

from qgis.core import QgsPointXY, QgsRectangle
from qgis.PyQt.QtCore import QCoreApplication, QPoint, Qt
from resect.core.camera import Camera
from resect.core.control import read_csv

LEFT = Qt.MouseButton.LeftButton


def textbook(example):
    pts = read_csv(example / "gcps.csv")
    cam = Camera.from_json(example / "photo.camera.json")
    return pts, cam, cam.photo_to_pixel(pts.image)


def screen(canvas, point):
    p = canvas.getCoordinateTransform().transform(point)
    return QPoint(int(round(p.x())), int(round(p.y())))


def click(qtbot, canvas, pos, button=LEFT):
    qtbot.mouseClick(canvas.viewport(), button, Qt.KeyboardModifier.NoModifier, pos)
    QCoreApplication.processEvents()


def set_up(dock, example, layer):
    dock.set_image(str(example / "photo.png"))
    assert dock.load_camera(str(example / "photo.camera.json"))
    dock.set_control_layer(layer, "pid", "")  # Z from the PointZ geometry
    canvas = dock.map_canvas
    canvas.setDestinationCrs(layer.crs())
    extent = QgsRectangle(layer.extent())
    extent.scale(1.3)
    canvas.setExtent(extent)
    canvas.refresh()
    dock.start_picking()


def pick(qtbot, dock, col, row, feature_xy, map_offset=(3, -2)):
    """Zoom the image on (col, row), click it, then click near the control point on the map."""
    image = dock.image_canvas
    image.zoom_to_pixel(col, row, pixels_per_screen_pixel=0.02)
    click(qtbot, image, screen(image, image.to_map(col, row)))
    pos = screen(dock.map_canvas, QgsPointXY(*feature_xy))
    click(qtbot, dock.map_canvas, pos + QPoint(*map_offset))  # off by a few pixels: it snaps


def pick_all(dock, example, layer, qtbot):
    pts, cam, colrow = textbook(example)
    set_up(dock, example, layer)
    for k in range(len(pts)):
        pick(qtbot, dock, *colrow[k], pts.ground[k, :2])
    dock.solve_now()
    return dock, pts, cam, colrow
