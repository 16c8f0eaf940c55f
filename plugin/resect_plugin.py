"""The QGIS plugin object: the Processing provider, the action that opens the window, the dock.

``classFactory(iface)`` builds it; QGIS then calls ``initGui()`` (desktop) or only
``initProcessing()`` (qgis_process, where iface is None): iface is touched in initGui
and unload only.  The action is an entry of its own directly in the Raster menu (no submenu
of one item) and the button of the plugin's own toolbar, shown the first time QGIS runs with
the plugin (QGIS remembers it from then on, as it does its own toolbars).  ``unload()``
removes everything it added, so loading and unloading it any number of times leaves QGIS as
it was.
"""

from __future__ import annotations

from qgis.core import QgsApplication, QgsMessageLog
from qgis.PyQt.QtCore import Qt
from qgis.PyQt.QtGui import QIcon
from qgis.PyQt.QtWidgets import QAction

from .compat import MSG_WARNING
from .i18n import install_translator, remove_translator, tr
from .resources import ICON


class ResectPlugin:
    # QGIS hands the interface to classFactory; keeping it (None under qgis_process) is the contract
    def __init__(self, iface):  # noqa: QGS105
        self.iface = iface
        self.provider = None
        self.action = None
        self.toolbar = None
        self.dock = None
        self.translator = install_translator()

    # -- Processing (also under qgis_process) ---------------------------------------
    def initProcessing(self):
        from .processing.provider import ResectProvider

        if self.provider is None:
            provider = ResectProvider()
            if not QgsApplication.processingRegistry().addProvider(provider):
                QgsMessageLog.logMessage(tr("Could not register the Resect Processing provider"), "Resect",
                                         MSG_WARNING)
                return
            self.provider = provider

    # -- desktop --------------------------------------------------------------------
    def initGui(self):
        self.initProcessing()
        from .dock import ResectDock

        main = self.iface.mainWindow()
        self.action = QAction(QIcon(ICON), tr("Resect: space resection"), main)
        self.action.setObjectName("ResectAction")
        self.action.setToolTip(tr("Exterior orientation of an image from ground control points"))
        self.action.setCheckable(True)
        self.iface.rasterMenu().addAction(self.action)
        self.toolbar = self.iface.addToolBar(tr("Resect"))
        self.toolbar.setObjectName("ResectToolBar")  # QGIS saves its place and visibility by this name
        self.toolbar.setToolTip(tr("Resect toolbar"))
        self.toolbar.addAction(self.action)
        self.dock = ResectDock(self.iface, main)
        self.iface.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, self.dock)
        self.dock.hide()
        self.action.toggled.connect(self.dock.setVisible)
        self.dock.visibilityChanged.connect(self.action.setChecked)

    def show(self):
        if self.action is not None:
            self.action.setChecked(True)
            self.dock.show()
            self.dock.raise_()

    def unload(self):
        if self.dock is not None:
            try:
                self.action.toggled.disconnect(self.dock.setVisible)
                self.dock.visibilityChanged.disconnect(self.action.setChecked)
            except (TypeError, RuntimeError):
                pass
            self.dock.shutdown()
            self.iface.removeDockWidget(self.dock)
            self.dock.setParent(None)
            self.dock.deleteLater()
            self.dock = None
        if self.toolbar is not None:
            self.iface.mainWindow().removeToolBar(self.toolbar)
            self.toolbar.setParent(None)
            self.toolbar.deleteLater()
            self.toolbar = None
        if self.action is not None:
            self.iface.rasterMenu().removeAction(self.action)
            self.action.setParent(None)
            self.action.deleteLater()
            self.action = None
        if self.provider is not None:
            QgsApplication.processingRegistry().removeProvider(self.provider)  # noqa: QGS202 - ours, registered
            self.provider = None
        remove_translator(self.translator)
        self.translator = None
