"""``make screenshot``: the plugin window with the textbook example loaded and solved, offscreen.

Builds a small QGIS main window (the map canvas with the control GeoPackage, the Raster
menu, room for toolbars), loads the plugin through ``classFactory`` as QGIS does, opens the
example photo and its camera, links the four textbook points (at their exact pixel
positions) to the control layer, lets the core solve, and saves the window to
build/screenshot.png (``--out`` to change it).  Needs no display: QT_QPA_PLATFORM=offscreen.

Run: ``.venv/bin/python tests/plugin/screenshot.py [--out build/screenshot.png] [--locale zh_CN]``.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "resources" / "examples" / "textbook"


class ScreenshotIface:
    """The part of QgisInterface the plugin uses, on a plain QMainWindow."""

    def __init__(self, main, canvas):
        from qgis.gui import QgsMessageBar

        self._main, self._canvas = main, canvas
        self._raster_menu = main.menuBar().addMenu("&Raster")
        self._bar = QgsMessageBar(main)

    def mainWindow(self):
        return self._main

    def mapCanvas(self):
        return self._canvas

    def messageBar(self):
        return self._bar

    def rasterMenu(self):
        return self._raster_menu

    def addToolBar(self, name):
        from qgis.PyQt.QtWidgets import QToolBar

        toolbar = QToolBar(name, self._main)
        self._main.addToolBar(toolbar)
        return toolbar

    def addDockWidget(self, area, dock):
        self._main.addDockWidget(area, dock)

    def removeDockWidget(self, dock):
        self._main.removeDockWidget(dock)


def _settle(app, window, *canvases):
    """Lay the window out, then render every canvas at its final size (grab() would otherwise
    show a map image drawn for an earlier size, stretched)."""
    for _ in range(3):
        window.grab()  # forces the pending layout
        app.processEvents()
        for c in canvases:
            c.refresh()
            c.waitWhileRendering()
        app.processEvents()


class Scene:
    """The solved window: ``app``, ``window``, ``canvas`` (QGIS's map), ``plugin``, ``dock``,
    ``layer`` (the control points) and ``outcome`` (the last solve)."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


def solved_window(size=(1880, 1000), locale="en_US") -> Scene:
    """A QGIS main window with the plugin, the example photo, camera and control layer, the four
    textbook points linked at their exact pixels, and the core's solve done."""
    import tempfile

    os.environ.setdefault("QGIS_CUSTOM_CONFIG_PATH", tempfile.mkdtemp(prefix="resect-screenshot-"))
    from qgis.core import QgsApplication, QgsProject, QgsRectangle, QgsSettings, QgsVectorLayer
    from qgis.gui import QgsMapCanvas
    from qgis.PyQt.QtCore import Qt
    from qgis.PyQt.QtWidgets import QMainWindow

    app = QgsApplication([], True)
    app.initQgis()
    settings = QgsSettings()
    settings.setValue("locale/overrideFlag", True)
    settings.setValue("locale/userLocale", locale)

    import resect
    from resect.core.camera import Camera
    from resect.core.control import read_csv

    window = QMainWindow()
    window.setWindowTitle("QGIS — Resect")
    canvas = QgsMapCanvas(window)
    window.setCentralWidget(canvas)
    iface = ScreenshotIface(window, canvas)
    layer = QgsVectorLayer(f"{EXAMPLE / 'control.gpkg'}|layername=control", "control points", "ogr")
    if not layer.isValid():
        raise SystemExit(f"cannot open {EXAMPLE / 'control.gpkg'}: "
                         "run resources/examples/make_example_image.py")
    QgsProject.instance().addMapLayer(layer)
    canvas.setLayers([layer])
    canvas.setDestinationCrs(layer.crs())

    plugin = resect.classFactory(iface)
    plugin.initGui()
    dock = plugin.dock
    window.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, dock)
    plugin.show()
    window.resize(*size)
    window.show()
    window.resizeDocks([dock], [int(size[0] * 0.78)], Qt.Orientation.Horizontal)
    _settle(app, window, canvas)

    if not dock.set_image(str(EXAMPLE / "photo.png")):
        raise SystemExit(f"cannot open {EXAMPLE / 'photo.png'}")
    dock.load_camera(str(EXAMPLE / "photo.camera.json"))
    dock.set_control_layer(layer, "pid", "")
    points = read_csv(EXAMPLE / "gcps.csv")
    camera = Camera.from_json(EXAMPLE / "photo.camera.json")
    colrow = camera.photo_to_pixel(points.image)
    features = {f.pid: f for f in dock.control_source().features()}
    dock.start_picking()
    for pid, (col, row) in zip(points.ids, colrow):
        dock.add_pair_from_feature(features[pid].fid, col, row)
    dock.solve_now()
    outcome = dock.solver.last_outcome
    if outcome is None:
        raise SystemExit(f"not solved: {dock.result.status.text()}")
    extent = QgsRectangle(layer.extent())
    extent.scale(1.25)
    canvas.setExtent(extent)
    return Scene(app=app, window=window, canvas=canvas, plugin=plugin, dock=dock, layer=layer,
                 outcome=outcome, extent=extent)


def save_png(pixmap, out) -> None:
    """``pixmap`` written to ``out`` as PNG, atomically."""
    from qgis.PyQt.QtCore import QBuffer, QByteArray, QIODevice
    from resect.core.atomic import write_bytes_atomic

    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.OpenModeFlag.WriteOnly)
    pixmap.save(buffer, "PNG")
    buffer.close()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(out, bytes(data))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "build" / "screenshot.png"))
    parser.add_argument("--locale", default="en_US", help="the QGIS interface locale (en_US, zh_CN)")
    parser.add_argument("--size", type=int, nargs=2, default=(1880, 1000), metavar=("W", "H"))
    args = parser.parse_args(argv)

    from qgis.core import QgsProject

    scene = solved_window(args.size, args.locale)
    app, window, canvas, dock = scene.app, scene.window, scene.canvas, scene.dock
    dock.select_pair(dock.model.pairs()[1].key)
    dock.tabs.setCurrentWidget(dock.result)
    dock.splitter.setSizes([int(args.size[0] * 0.36), int(args.size[0] * 0.42)])
    dock.right_splitter.setSizes([int(args.size[1] * 0.3), int(args.size[1] * 0.6)])
    dock.table.resizeColumnsToContents()
    _settle(app, window, canvas, dock.image_canvas)
    dock.image_canvas.zoom_full()
    canvas.setExtent(scene.extent)
    _settle(app, window, canvas, dock.image_canvas)

    outcome = scene.outcome
    pixmap = window.grab()
    save_png(pixmap, args.out)
    X, Y, Z = outcome.report["position"]
    print(f"wrote {args.out} ({pixmap.width()} × {pixmap.height()}): Xs {X:.3f}, Ys {Y:.3f}, Zs {Z:.3f} m, "
          f"σ0 {outcome.report['sigma0']:.5f} mm, residual vectors ×{dock.scale_bar.exaggeration}")
    scene.plugin.unload()
    QgsProject.instance().clear()
    return 0


if __name__ == "__main__":
    status = main()
    # QGIS 3.22 can crash while tearing down its offscreen application after the work is done
    # and the file is written; leave without running those destructors
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
