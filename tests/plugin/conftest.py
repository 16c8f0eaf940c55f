"""Plugin tests: a real QGIS (pytest-qgis 2.1.0) offscreen, driven by pytest-qt's qtbot.

pytest-qgis's iface stub is thin (no rasterMenu, addPluginToRasterMenu, removeDockWidget,
addRasterToolBarIcon; an addToolBar that never puts the toolbar on the window; a message bar
without popWidget; a main window without QGIS's own actions), so the plugin gets
:class:`FullIface`: the same canvas, as the main window's central widget as in QGIS, with
real menus, real toolbars on the window, real dock handling, a real QgsMessageBar, and QGIS's
undo, redo and zoom-full actions on their usual keys (window shortcuts, as QgisApp has them).
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest
from qgis.core import QgsApplication, QgsProject, QgsVectorLayer
from qgis.gui import QgsMessageBar
from qgis.PyQt.QtCore import QCoreApplication, QEvent, Qt
from qgis.PyQt.QtGui import QKeySequence
from qgis.PyQt.QtWidgets import QAction, QMenu, QToolBar

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "resources" / "examples" / "textbook"
sys.path.insert(0, str(Path(__file__).resolve().parent))  # the tests' helper modules (textbook_picks)


@pytest.fixture(autouse=True, scope="session")
def _layers_added_slot_for_teardown(qgis_app):
    """pytest-qgis connects ``legendLayersAdded`` to the application's static ``processEvents``
    at start and disconnects it at the end of the session, failing the last test's teardown if
    the connection is gone.  PyQt's proxy slot of that static method does not always survive the
    session (which test order drops it could not be pinned down), so the connection is made
    whole again, exactly once, just before pytest-qgis's own teardown (this fixture depends on
    ``qgis_app``, so it is torn down first)."""
    yield
    signal = QgsProject.instance().legendLayersAdded
    try:
        signal.disconnect(qgis_app.processEvents)
    except TypeError:  # already gone
        pass
    signal.connect(qgis_app.processEvents)


class FullIface:
    """pytest-qgis's iface plus the QgisInterface calls the plugin makes, on real widgets."""

    def __init__(self, stub):
        self._stub = stub
        self._main = stub.mainWindow()
        self.raster_menu = self._main.menuBar().findChild(QMenu, "mRasterMenu")
        if self.raster_menu is None:
            self.raster_menu = self._main.menuBar().addMenu("&Raster")
            self.raster_menu.setObjectName("mRasterMenu")
        self.raster_toolbar = self._main.findChild(QToolBar, "mRasterToolBar")
        if self.raster_toolbar is None:
            self.raster_toolbar = QToolBar("Raster", self._main)
            self.raster_toolbar.setObjectName("mRasterToolBar")
            self._main.addToolBar(self.raster_toolbar)
        self._bar = self._main.findChild(QgsMessageBar, "mInfoBar")
        if self._bar is None:
            self._bar = QgsMessageBar(self._main)
            self._bar.setObjectName("mInfoBar")
        if self._main.centralWidget() is None:
            self._main.setCentralWidget(stub.mapCanvas())
        # QGIS's own actions on the keys the plugin also uses: they count what they were asked to do
        self.qgis_triggered = []
        self.edit_menu = self._main.menuBar().findChild(QMenu, "mEditMenu")
        if self.edit_menu is None:
            self.edit_menu = self._main.menuBar().addMenu("&Edit")
            self.edit_menu.setObjectName("mEditMenu")
            for name, text, key in (("mActionUndo", "&Undo", "Ctrl+Z"),
                                    ("mActionRedo", "&Redo", "Ctrl+Shift+Z"),
                                    ("mActionZoomFullExtent", "Zoom &Full", "Ctrl+Shift+F")):
                action = QAction(text, self._main)
                action.setObjectName(name)
                action.setShortcut(QKeySequence(key))
                action.setShortcutContext(Qt.ShortcutContext.WindowShortcut)
                action.triggered.connect(lambda _=False, name=name: self.qgis_triggered.append(name))
                self.edit_menu.addAction(action)
                self._main.addAction(action)

    def messages(self):
        """(title, text, level) of every message now in the bar."""
        return [(i.title(), i.text(), int(i.level())) for i in self._bar.items()]

    def __getattr__(self, name):
        return getattr(self._stub, name)

    def mainWindow(self):
        return self._main

    def mapCanvas(self):
        return self._stub.mapCanvas()

    def messageBar(self):
        return self._bar

    def _submenu(self, name, create):
        for action in self.raster_menu.actions():
            menu = action.menu()
            if menu is not None and action.text() == name:
                return menu
        return self.raster_menu.addMenu(name) if create else None

    def rasterMenu(self):
        return self.raster_menu

    def addToolBar(self, toolbar):
        """A toolbar on the main window (QgisInterface.addToolBar: a name, or a QToolBar)."""
        if isinstance(toolbar, str):
            toolbar = QToolBar(toolbar, self._main)
        self._main.addToolBar(toolbar)
        return toolbar

    def toolbars(self):
        return self._main.findChildren(QToolBar)

    def addPluginToRasterMenu(self, name, action):
        self._submenu(name, True).addAction(action)

    def removePluginRasterMenu(self, name, action):
        menu = self._submenu(name, False)
        if menu is None:
            return
        menu.removeAction(action)
        if not menu.actions():
            self.raster_menu.removeAction(menu.menuAction())
            menu.deleteLater()

    def addRasterToolBarIcon(self, action):
        self.raster_toolbar.addAction(action)
        return 0

    def removeRasterToolBarIcon(self, action):
        self.raster_toolbar.removeAction(action)

    def addDockWidget(self, area, dock):
        self._main.addDockWidget(area, dock)

    def removeDockWidget(self, dock):
        self._main.removeDockWidget(dock)


def flush_deletes():
    QCoreApplication.sendPostedEvents(None, QEvent.Type.DeferredDelete)
    QCoreApplication.processEvents()


@pytest.fixture()
def flush():
    """Run deleteLater()s now (as returning to the event loop would)."""
    return flush_deletes


@pytest.fixture(scope="session")
def full_iface(qgis_iface):
    return FullIface(qgis_iface)


@pytest.fixture()
def example(tmp_path):
    """A copy of the example (the photo, its camera, the control GeoPackage) in tmp_path."""
    for name in ("photo.png", "photo.camera.json", "control.gpkg", "gcps.csv"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    return tmp_path


@pytest.fixture()
def control_layer(example, qgis_new_project):
    layer = QgsVectorLayer(f"{example / 'control.gpkg'}|layername=control", "control", "ogr")
    assert layer.isValid()
    QgsProject.instance().addMapLayer(layer)
    yield layer


@pytest.fixture()
def plugin(full_iface, qgis_new_project):
    """The plugin loaded through classFactory with the full iface, unloaded afterwards."""
    import resect

    plug = resect.classFactory(full_iface)
    plug.initGui()
    yield plug
    plug.unload()
    flush_deletes()
    QgsProject.instance().clear()


@pytest.fixture()
def dock(plugin, qgis_parent, qtbot):
    """The plugin's window, shown floating at a fixed size so canvas coordinates are stable."""
    d = plugin.dock
    d.setFloating(True)
    d.resize(1200, 800)
    plugin.show()
    qgis_parent.resize(800, 700)
    qgis_parent.show()
    qtbot.waitExposed(d)
    canvas = plugin.iface.mapCanvas()
    canvas.resize(600, 600)
    QCoreApplication.processEvents()
    yield d
    qgis_parent.hide()


@pytest.fixture()
def picked(dock, example, control_layer, qtbot):
    """The four textbook points picked by clicks on both canvases, solved: (dock, points, camera,
    their pixels)."""
    from textbook_picks import pick_all

    return pick_all(dock, example, control_layer, qtbot)


@pytest.fixture(scope="module")
def processing(qgis_processing):
    """processing.run with the resect provider registered (ours unless a plugin already did it)."""
    from qgis import processing as qgis_processing_module
    from resect.plugin.processing.provider import ResectProvider

    registry = QgsApplication.processingRegistry()
    added = None
    if registry.providerById("resect") is None:
        added = ResectProvider()
        assert registry.addProvider(added)
    yield qgis_processing_module
    if added is not None:
        registry.removeProvider(added)


@pytest.fixture(autouse=True)
def english_core():
    """A test that starts the plugin in Chinese sets the core's language too: back to English."""
    yield
    from resect.core.i18n import set_language

    set_language(None)
