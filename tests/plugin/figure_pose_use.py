"""``make figures``: the solved pose put to use, from the bundled example, rendered offscreen.

Two panels side by side, saved to resources/pose_in_use.png (``--out`` to change it):

- the image canvas with a vector layer drawn in the photo through the pose (*Draw in the image*:
  the plugin's image overlay, the core's ``project``): the outline through the four control
  points at their own heights, which must meet the crosses of the photo, and a 1 km ground
  grid at the control's mean height;
- QGIS's map canvas with the control points, the same lines, and the pose's two layers: the
  camera position (*Resect camera*) and the image's footprint on the level surface of the
  control's mean height (*Resect footprint*).

The window, the example and the solve are :mod:`screenshot`'s.  Needs no display.

Run: ``.venv/bin/python tests/plugin/figure_pose_use.py [--out resources/pose_in_use.png]``.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
sys.path.insert(0, str(Path(__file__).resolve().parent))

from screenshot import ROOT, _settle, save_png, solved_window  # noqa: E402

GRID_M = 1000.0
RING = ("1", "4", "3", "2")  # the control points in order around the block


def ground_lines(control, crs, extent):
    """A memory LineStringZ layer: the control outline (each vertex at its point's Z) and a grid
    of ``GRID_M`` over ``extent`` at the control's mean height."""
    from qgis.core import QgsFeature, QgsGeometry, QgsLineString, QgsPoint, QgsVectorLayer

    points = {}
    for f in control.getFeatures():
        geometry = f.geometry()
        p = geometry.constGet()  # valid only while ``geometry`` is
        points[f["pid"]] = (p.x(), p.y(), p.z())
    mean_z = sum(z for _, _, z in points.values()) / len(points)
    layer = QgsVectorLayer("LineStringZ?field=what:string", "ground lines", "memory")
    layer.setCrs(crs)
    features = []

    def add(vertices, what):
        f = QgsFeature(layer.fields())
        f.setGeometry(QgsGeometry(QgsLineString([QgsPoint(x, y, z) for x, y, z in vertices])))
        f.setAttributes([what])
        features.append(f)

    ring = [points[pid] for pid in RING + RING[:1]]
    add(ring, "control outline")
    x0, x1 = math.floor(extent.xMinimum() / GRID_M), math.ceil(extent.xMaximum() / GRID_M)
    y0, y1 = math.floor(extent.yMinimum() / GRID_M), math.ceil(extent.yMaximum() / GRID_M)
    steps = 20  # vertices along each grid line: straight on the ground, drawn as projected
    for i in range(x0, x1 + 1):
        add([(i * GRID_M, (y0 + (y1 - y0) * k / steps) * GRID_M, mean_z) for k in range(steps + 1)], "grid")
    for j in range(y0, y1 + 1):
        add([((x0 + (x1 - x0) * k / steps) * GRID_M, j * GRID_M, mean_z) for k in range(steps + 1)], "grid")
    layer.dataProvider().addFeatures(features)
    layer.updateExtents()
    return layer


def panel(pixmap, title, lines, width):
    """``pixmap`` under a title and a caption, as a QImage ``width`` pixels wide."""
    from qgis.PyQt.QtCore import QRect, Qt
    from qgis.PyQt.QtGui import QColor, QFont, QImage, QPainter

    scaled = pixmap.scaledToWidth(width, Qt.TransformationMode.SmoothTransformation)
    head = 34 + 22 * len(lines)
    image = QImage(width, scaled.height() + head, QImage.Format.Format_RGB32)
    image.fill(QColor(255, 255, 255))
    painter = QPainter(image)
    font = QFont("DejaVu Sans", 13)
    font.setBold(True)
    painter.setFont(font)
    painter.setPen(QColor(30, 30, 30))
    painter.drawText(QRect(8, 4, width - 16, 28), Qt.AlignmentFlag.AlignLeft, title)
    font.setBold(False)
    font.setPointSize(10)
    painter.setFont(font)
    for k, text in enumerate(lines):
        painter.drawText(QRect(8, 32 + 22 * k, width - 16, 22), Qt.AlignmentFlag.AlignLeft, text)
    painter.drawPixmap(0, head, scaled)
    painter.end()
    return image


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "resources" / "pose_in_use.png"))
    parser.add_argument("--width", type=int, default=1600, help="the figure's width in pixels")
    args = parser.parse_args(argv)

    from qgis.core import QgsLineSymbol, QgsProject, QgsRectangle
    from qgis.PyQt.QtCore import Qt
    from qgis.PyQt.QtGui import QColor, QImage, QPainter, QPixmap
    from resect.plugin.image_overlay import COLOR

    scene = solved_window((1700, 900))
    app, window, canvas, dock, control = scene.app, scene.window, scene.canvas, scene.dock, scene.layer
    camera, footprint = dock.pose_layers.layer("camera"), dock.pose_layers.layer("footprint")
    if camera is None or footprint is None or dock.pose_layers.last_footprint is None:
        raise SystemExit("the solve put no camera or footprint on the map")
    area = QgsRectangle(footprint.extent())
    area.combineExtentWith(camera.extent())
    lines = ground_lines(control, control.crs(), area)
    lines.renderer().setSymbol(QgsLineSymbol.createSimple(
        {"line_color": f"{COLOR.red()},{COLOR.green()},{COLOR.blue()},255", "line_width": "0.5"}))
    QgsProject.instance().addMapLayer(lines)
    dock.overlay_combo.setLayer(lines)  # Draw in the image: the plugin's own path
    dock.table.clearSelection()  # no pair highlighted: the crosses as picked
    if not len(dock.overlay.pixels):
        raise SystemExit("nothing was drawn in the image")

    # the map: the pose's layers over the lines and the control, the footprint and camera in view
    canvas.setLayers([control, camera, lines, footprint])
    canvas.setCanvasColor(QColor(255, 255, 255))
    view = QgsRectangle(area)
    view.scale(1.12)
    window.resizeDocks([dock], [int(1700 * 0.55)], Qt.Orientation.Horizontal)
    dock.splitter.setSizes([900, 10])
    dock.right_splitter.setSizes([10, 800])
    _settle(app, window, canvas, dock.image_canvas)
    dock.image_canvas.zoom_full()
    canvas.setExtent(view)
    _settle(app, window, canvas, dock.image_canvas)

    half = (args.width - 12) // 2
    left = panel(dock.image_canvas.grab(), "The photo, with a vector layer drawn through the pose",
                 ["The control outline (vertices at the points' own heights) meets the photo's crosses;",
                  "a 1 km ground grid at the control's mean height (Draw in the image)."], half)
    right = panel(canvas.grab(), "The map: the camera and the image's footprint",
                  ["Resect camera (star) above the footprint on the control's mean height (Resect",
                   "footprint), the control points and the same lines, in the control's CRS."], half)
    figure = QImage(args.width, max(left.height(), right.height()), QImage.Format.Format_RGB32)
    figure.fill(QColor(255, 255, 255))
    painter = QPainter(figure)
    painter.drawImage(0, 0, left)
    painter.drawImage(args.width - half, 0, right)
    painter.end()
    save_png(QPixmap.fromImage(figure), args.out)
    fp = dock.pose_layers.last_footprint
    print(f"wrote {args.out} ({figure.width()} × {figure.height()}): {len(dock.overlay.pixels)} vertices "
          f"drawn in the photo, footprint of {len(fp.polygon)} vertices on {fp.surface}")
    scene.plugin.unload()
    QgsProject.instance().clear()
    return 0


if __name__ == "__main__":
    status = main()
    # as screenshot.py: QGIS 3.22 can crash tearing down its offscreen application
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
