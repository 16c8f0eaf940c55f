"""Loading and unloading the plugin, ten times in a row, leaves no trace and no warning."""

import gc
import sys
import warnings
from unittest import mock

import pytest
import resect
from qgis.core import QgsApplication, QgsProject
from qgis.gui import QgsGui, QgsMapCanvasItem
from qgis.PyQt.QtCore import QCoreApplication
from qgis.PyQt.QtWidgets import QAction, QDockWidget, QToolBar

ROOT = resect.__file__.rsplit("/", 1)[0]


def _snapshot(iface):
    main = iface.mainWindow()
    canvas = iface.mapCanvas()
    project = QgsProject.instance()
    return {
        "raster_menu": [a.text() for a in iface.raster_menu.actions()],
        "raster_toolbar": [a.text() for a in iface.raster_toolbar.actions()],
        "toolbars": sorted(t.objectName() for t in main.findChildren(QToolBar) if t.parent() is main),
        "shortcuts": sorted(a.objectName() for a in QgsGui.shortcutsManager().listActions()),
        "docks": sorted(d.objectName() for d in main.findChildren(QDockWidget)),
        "actions": sorted(a.objectName() for a in main.findChildren(QAction)
                          if a.objectName().startswith("Resect")),
        "canvas_items": sum(isinstance(i, QgsMapCanvasItem) for i in canvas.scene().items()),
        "map_tool": canvas.mapTool(),
        "providers": sorted(p.id() for p in QgsApplication.processingRegistry().providers()),
        "read_receivers": project.receivers(project.readProject),
        "cleared_receivers": project.receivers(project.cleared),
        "removed_receivers": project.receivers(project.layersWillBeRemoved),
        "crs_receivers": canvas.receivers(canvas.destinationCrsChanged),
        "translators": QCoreApplication.translate("Resect", "Write metadata"),
    }


def _log_collector():
    messages = []

    def collect(message, tag, level):
        messages.append((tag, level, message))

    return messages, collect


def test_class_factory_builds_without_touching_iface():
    """qgis_process calls classFactory(None) then initProcessing() only."""
    plug = resect.classFactory(None)
    plug.initProcessing()
    assert "resect" in [p.id() for p in QgsApplication.processingRegistry().providers()]
    plug.unload()
    assert "resect" not in [p.id() for p in QgsApplication.processingRegistry().providers()]


def test_load_unload_ten_times_leaves_no_trace(full_iface, qgis_new_project, flush):
    before = _snapshot(full_iface)
    messages, collect = _log_collector()
    QgsApplication.messageLog().messageReceived.connect(collect)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            for _ in range(10):
                plug = resect.classFactory(full_iface)
                plug.initGui()
                # while loaded: the action is in the Raster menu and toolbar, the dock exists
                loaded = _snapshot(full_iface)
                assert "ResectDock" in loaded["docks"]
                assert plug.action in full_iface.raster_menu.actions()
                assert "ResectToolBar" in loaded["toolbars"]
                assert "ResectUndo" in loaded["shortcuts"]
                assert "resect" in loaded["providers"]
                plug.show()
                plug.dock.start_picking()  # the map tool is ours while picking
                assert full_iface.mapCanvas().mapTool() is plug.dock.control_tool
                plug.unload()
                flush()
                gc.collect()
                assert _snapshot(full_iface) == before
    finally:
        QgsApplication.messageLog().messageReceived.disconnect(collect)
    assert [str(w.message) for w in caught] == []
    assert [m for m in messages if m[1] >= 1] == []  # no warning or critical in the QGIS log


def test_the_raster_menu_and_the_plugins_own_toolbar_carry_the_action(plugin, full_iface, qgis_parent):
    # an entry directly under Raster, not a submenu of one item
    assert plugin.action in full_iface.raster_menu.actions()
    assert not [a for a in full_iface.raster_menu.actions() if a.menu() is not None and "Resect" in a.text()]
    # the plugin's own toolbar on the main window (not the Raster toolbar QGIS hides by default)
    toolbar = qgis_parent.findChild(QToolBar, "ResectToolBar")
    assert toolbar is plugin.toolbar and toolbar.parent() is qgis_parent
    assert plugin.action in toolbar.actions() and plugin.action not in full_iface.raster_toolbar.actions()
    qgis_parent.show()
    try:
        assert toolbar.isVisible()  # shown on the first run
        assert qgis_parent.toolBarArea(toolbar) != 0
        plugin.action.trigger()
        assert plugin.dock.isVisible() and plugin.action.isChecked()
        plugin.action.trigger()
        assert not plugin.dock.isVisible()
    finally:
        qgis_parent.hide()


@pytest.fixture()
def plugin_folder(tmp_path):
    """A plugin folder named ``resect`` (the zip's layout) pointing at the checkout."""
    (tmp_path / "resect").symlink_to(ROOT, target_is_directory=True)
    return tmp_path


def test_qgis_loader_start_and_unload_ten_times(full_iface, plugin_folder, qgis_new_project, flush):
    """QGIS's own loader (qgis.utils): metadata.txt is found, startPlugin/unloadPlugin work."""
    import qgis.utils as qutils

    saved_modules = {k: v for k, v in sys.modules.items() if k == "resect" or k.startswith("resect.")}
    saved_paths = list(qutils.plugin_paths)
    try:
        with mock.patch.object(qutils, "iface", full_iface):
            qutils.plugin_paths[:] = [str(plugin_folder)]
            qutils.updateAvailablePlugins()
            assert "resect" in qutils.available_plugins
            assert qutils.pluginMetadata("resect", "qgisMinimumVersion") == "3.22"
            for _ in range(10):
                for k in [k for k in sys.modules if k == "resect" or k.startswith("resect.")]:
                    del sys.modules[k]
                assert qutils.loadPlugin("resect")
                assert qutils.startPlugin("resect")
                assert qutils.isPluginLoaded("resect")
                assert qutils.unloadPlugin("resect")
                flush()
                assert not qutils.isPluginLoaded("resect")
                assert "ResectDock" not in [d.objectName() for d in
                                            full_iface.mainWindow().findChildren(QDockWidget)]
    finally:
        qutils.plugin_paths[:] = saved_paths
        qutils.updateAvailablePlugins()
        qutils._plugin_modules.pop("resect", None)
        for k in [k for k in sys.modules if k == "resect" or k.startswith("resect.")]:
            del sys.modules[k]
        sys.modules.update(saved_modules)


def test_metadata_txt_has_the_repository_fields():
    import configparser

    cp = configparser.ConfigParser()
    cp.read(f"{ROOT}/metadata.txt", encoding="utf-8")
    g = cp["general"]
    for key in ("name", "qgisMinimumVersion", "description", "about", "version", "author", "email",
                "repository", "tracker", "category", "icon", "tags", "hasProcessingProvider"):
        assert g.get(key), key
    assert g["category"] == "Raster"
    assert g["qgisMaximumVersion"].startswith("4")
    import os

    assert os.path.exists(os.path.join(ROOT, g["icon"]))
    assert os.path.exists(os.path.join(ROOT, "LICENSE"))


def test_no_pyqt5_imports_and_no_exec_underscore():
    """Qt6 readiness: qgis.PyQt only, exec() not exec_()."""
    import pathlib

    for path in pathlib.Path(ROOT, "plugin").rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        assert "from PyQt5" not in text and "import PyQt5" not in text, path
        assert ".exec_(" not in text, path



def _small_image(path, driver):
    from osgeo import gdal

    mem = gdal.GetDriverByName("MEM").Create("", 320, 240, 1, gdal.GDT_Byte)
    mem.GetRasterBand(1).Fill(128)
    gdal.GetDriverByName(driver).CreateCopy(str(path), mem)
    return str(path)


@pytest.mark.parametrize("driver, suffix", [("PNG", "png"), ("JPEG", "jpg"), ("GTiff", "tif")])
def test_changing_the_image_and_unloading_mid_render_does_not_crash(dock, tmp_path, driver, suffix):
    """Regression: dropping the image while its render job ran crashed QGIS 3.22 in GDALClose."""
    a = _small_image(tmp_path / f"a.{suffix}", driver)
    b = _small_image(tmp_path / f"b.{suffix}", driver)
    for path in (a, b, a):
        dock.set_image(path)
    assert dock.image_path() == a
    # the fixture unloads the plugin right away, with the last render still running
