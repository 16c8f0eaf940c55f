"""The plugin window: the image canvas, the pair table, the inputs and the live result.

This is the controller that ties the pieces together; it computes nothing itself:
pixel ↔ map is the image canvas's, the solution is the core's (through :mod:`.solver`),
file formats are the core's (GCP CSV, .points, report JSON, metadata).
"""

from __future__ import annotations

import os

from qgis.core import (
    QgsApplication,
    QgsMessageLog,
    QgsProject,
)
from qgis.PyQt.QtCore import QItemSelectionModel, Qt, pyqtSignal
from qgis.PyQt.QtGui import QIcon, QKeySequence
from qgis.PyQt.QtWidgets import (
    QAbstractItemView,
    QAction,
    QComboBox,
    QDockWidget,
    QFileDialog,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QScrollArea,
    QSplitter,
    QTableView,
    QTabWidget,
    QToolBar,
    QUndoStack,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import ResectError
from . import persistence
from .camera_actions import CameraActions
from .compat import MSG_CRITICAL, MSG_INFO, MSG_WARNING
from .control_layer import ControlChoice
from .exchange_actions import ExchangeActions
from .i18n import tr
from .image_canvas import ImageCanvas
from .inputs_widget import InputsWidget
from .map_tools import PickingTools
from .markers import MarkerSync
from .outcome_view import bar_residual_px, view_of
from .outputs import ReportOutputs
from .pair_model import COL, PairTableModel, RoleDelegate
from .pairs import CONTROL
from .picking import PickController
from .resources import ICON
from .result_widget import ResultWidget
from .scale_bar import ResidualScaleBar
from .solver import LOG_TAG, LiveSolver, build_job

TITLE = "Resect"


def theme_icon(name):
    icon = QgsApplication.getThemeIcon(name)
    if icon.isNull():  # a theme without it: the plugin's own icon rather than a text button
        icon = QIcon(ICON)
    return icon


class ResectDock(QDockWidget):
    """The plugin's window (a dock; it can float)."""

    message_pushed = pyqtSignal(str, str, int)  # title, text, level (for tests and the log)

    # the plugin's iface (a test double in the tests), not qgis.utils.iface: one interface for all
    def __init__(self, iface, parent=None):  # noqa: QGS105
        super().__init__(tr("Resect — space resection"), parent)
        self.setObjectName("ResectDock")
        self.iface = iface
        self.map_canvas = iface.mapCanvas()
        self.project = persistence.ProjectSync(self)
        self._connections = []
        self.control = ControlChoice(self.map_canvas)

        self.undo_stack = QUndoStack(self)
        self.model = PairTableModel(self.undo_stack, self)
        self.model.id_resolver = self.control.by_id
        self.solver = LiveSolver(self._build_job, self)
        self.picking = PickController(self.model, self.undo_stack, self.control_source,
                                      lambda: self.pick_action.isChecked(), self)
        self.exchange = ExchangeActions(self.model, self.picking, self.control_source,
                                        lambda: self.inputs.camera(self.image_canvas.image_size()),
                                        self.image_path, self.push_message, self)
        self._build_ui()
        self.outputs = ReportOutputs(self.result, self.image_path, self.push_message, self)
        self.camera_actions = CameraActions(self.inputs, self.image_path, self.image_canvas.image_size,
                                            self.push_message, self._changed, self)
        self._connect()
        self._set_tools(False)
        self.restore_from_project()

    # ------------------------------------------------------------------ construction
    def _build_ui(self):
        main = QWidget()
        main.setObjectName("ResectMain")
        layout = QVBoxLayout(main)
        layout.setContentsMargins(2, 2, 2, 2)
        self.toolbar = QToolBar()
        self.toolbar.setObjectName("ResectToolbar")
        layout.addWidget(self.toolbar)

        def action(icon, text, slot, name, checkable=False, shortcut=None):
            act = QAction(theme_icon(icon), text, self)
            act.setObjectName(name)
            act.setCheckable(checkable)
            if shortcut is not None:
                act.setShortcut(shortcut)
                act.setShortcutContext(Qt.ShortcutContext.WidgetWithChildrenShortcut)
            (act.toggled if checkable else act.triggered).connect(slot)
            self.toolbar.addAction(act)
            return act

        self.open_action = action("/mActionAddRasterLayer.svg", tr("Open image…"), self.ask_open_image,
                                  "ResectOpenImageAction")
        self.pick_action = action("/mActionCapturePoint.svg", tr("Pick pairs (image, then map)"),
                                  self._set_tools, "ResectPickAction", checkable=True)
        self.zoom_action = action("/mActionZoomFullExtent.svg", tr("Zoom to the whole image"),
                                  self._zoom_full, "ResectZoomFull")
        self.toolbar.addSeparator()
        self.undo_action = self.undo_stack.createUndoAction(self, tr("Undo"))
        self.undo_action.setIcon(theme_icon("/mActionUndo.svg"))
        self.undo_action.setObjectName("ResectUndo")
        self.undo_action.setShortcut(QKeySequence(QKeySequence.StandardKey.Undo))
        self.undo_action.setShortcutContext(Qt.ShortcutContext.WidgetWithChildrenShortcut)
        self.redo_action = self.undo_stack.createRedoAction(self, tr("Redo"))
        self.redo_action.setIcon(theme_icon("/mActionRedo.svg"))
        self.redo_action.setObjectName("ResectRedo")
        self.redo_action.setShortcut(QKeySequence(QKeySequence.StandardKey.Redo))
        self.redo_action.setShortcutContext(Qt.ShortcutContext.WidgetWithChildrenShortcut)
        self.toolbar.addAction(self.undo_action)
        self.toolbar.addAction(self.redo_action)
        # Ctrl+Z / Ctrl+Y anywhere in the window (text fields keep their own undo: they take
        # the shortcut first), never QGIS's own undo of layer edits
        self.addAction(self.undo_action)
        self.addAction(self.redo_action)
        self.delete_action = action("/mActionDeleteSelected.svg", tr("Delete the selected pairs"),
                                    self.delete_selected, "ResectDelete",
                                    shortcut=QKeySequence(QKeySequence.StandardKey.Delete))
        self.toolbar.addSeparator()
        self.import_points_action = action("/mActionFileOpen.svg", tr("Import a Georeferencer .points file…"),
                                           self.exchange.ask_import_points, "ResectImportPoints")
        self.export_points_action = action("/mActionFileSave.svg", tr("Export a Georeferencer .points file…"),
                                           self.exchange.ask_export_points, "ResectExportPoints")
        self.import_csv_action = action("/mActionAddDelimitedTextLayer.svg", tr("Import a GCP CSV…"),
                                        self.exchange.ask_import_csv, "ResectImportCsv")
        self.export_csv_action = action("/mActionSharingExport.svg", tr("Export a GCP CSV…"),
                                        self.exchange.ask_export_csv, "ResectExportCsv")
        self.export_odm_action = action("/mActionSharingExport.svg",
                                        tr("Export an OpenDroneMap gcp_list.txt…"),
                                        self.exchange.ask_export_odm, "ResectExportOdm")
        self.clear_action = action("/mActionDeleteTable.svg", tr("Clear all pairs"), self.clear_pairs,
                                   "ResectClearPairs")

        split = QSplitter(Qt.Orientation.Horizontal)
        split.setObjectName("ResectSplitter")
        self.splitter = split
        left = QWidget()
        lv = QVBoxLayout(left)
        lv.setContentsMargins(0, 0, 0, 0)
        self.image_canvas = ImageCanvas()
        self.image_canvas.setMinimumSize(300, 300)
        lv.addWidget(self.image_canvas, 1)
        self.scale_bar = ResidualScaleBar()
        lv.addWidget(self.scale_bar)
        self.pick_status = QLabel(tr("Open the image and choose the control layer, then pick pairs."))
        self.pick_status.setObjectName("ResectPickStatus")
        self.pick_status.setWordWrap(True)
        lv.addWidget(self.pick_status)
        split.addWidget(left)

        right = QSplitter(Qt.Orientation.Vertical)
        pairs_box = QWidget()
        pv = QVBoxLayout(pairs_box)
        pv.setContentsMargins(0, 0, 0, 0)
        link = QHBoxLayout()
        link.addWidget(QLabel(tr("Control point")))
        self.id_combo = QComboBox()
        self.id_combo.setObjectName("ResectIdCombo")
        self.id_combo.setToolTip(tr("Link the image point just clicked to this control point"))
        link.addWidget(self.id_combo, 1)
        self.link_button = QPushButton(tr("Link"))
        self.link_button.setObjectName("ResectLink")
        link.addWidget(self.link_button)
        pv.addLayout(link)
        self.table = QTableView()
        self.table.setObjectName("ResectPairTable")
        self.table.setModel(self.model)
        self.table.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.table.setSelectionMode(QAbstractItemView.SelectionMode.ExtendedSelection)
        self.table.setItemDelegateForColumn(COL["use"], RoleDelegate(self.table))
        self.table.verticalHeader().setVisible(False)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        self.table.horizontalHeader().setStretchLastSection(True)
        self.table.addAction(self.delete_action)
        pv.addWidget(self.table, 1)
        right.addWidget(pairs_box)

        self.tabs = QTabWidget()
        self.tabs.setObjectName("ResectTabs")
        self.result = ResultWidget()
        self.inputs = InputsWidget()
        scroll = QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setWidget(self.inputs)
        self.tabs.addTab(scroll, tr("Inputs"))
        self.tabs.addTab(self.result, tr("Result"))
        self.tabs.addTab(self.result.report_page, tr("Report"))
        right.addWidget(self.tabs)
        right.setStretchFactor(0, 1)
        right.setStretchFactor(1, 1)
        self.right_splitter = right
        split.addWidget(right)
        split.setStretchFactor(0, 3)
        split.setStretchFactor(1, 2)
        layout.addWidget(split, 1)
        self.setWidget(main)

        self.marker_sync = MarkerSync(self.image_canvas, self.map_canvas, self.model, self.selected_keys,
                                      self.control.ground_to_canvas)
        self.tools = PickingTools(self.image_canvas, self.map_canvas, self.marker_sync, self.control.find,
                                  self.control.feature_to_canvas, self.pick_action)
        self.image_tool = self.tools.image_tool
        self.control_tool = self.tools.control_tool

    def _connect(self):
        def link(signal, slot):
            signal.connect(slot)
            self._connections.append((signal, slot))

        project = QgsProject.instance()
        link(project.readProject, self.project.restore)
        link(project.cleared, self.project.cleared)
        link(project.layersWillBeRemoved, self._layers_removed)
        link(self.map_canvas.destinationCrsChanged, self._sync_markers)
        self.visibilityChanged.connect(self._visibility_changed)
        self.model.pairs_changed.connect(self._pairs_changed)
        self.model.edit_rejected.connect(lambda msg: self.push_message(msg, MSG_WARNING))
        self.table.selectionModel().selectionChanged.connect(self._selection_changed)
        self.inputs.changed.connect(self._inputs_changed)
        self.inputs.camera_edited.connect(self.camera_actions.remember)
        self.inputs.image_layer_chosen.connect(self._image_layer_chosen)
        self.inputs.open_image_requested.connect(self.ask_open_image)
        self.inputs.load_camera_requested.connect(self.camera_actions.ask_load)
        self.inputs.save_camera_requested.connect(self.camera_actions.ask_save)
        self.inputs.control_changed.connect(self.refresh_control)
        picking = self.picking
        self.image_tool.point_clicked.connect(picking.image_point_clicked)
        self.image_tool.marker_clicked.connect(self.select_pair)
        self.image_tool.marker_moved.connect(picking.move_pair)
        self.image_tool.cancelled.connect(picking.cancel)
        self.control_tool.feature_picked.connect(picking.control_feature_picked)
        self.control_tool.missed.connect(picking.control_missed)
        self.control_tool.cancelled.connect(picking.cancel)
        self.link_button.clicked.connect(lambda: picking.link(self.id_combo.currentData()))
        picking.status.connect(self.pick_status.setText)
        picking.message.connect(self.push_message)
        picking.select.connect(self.select_pair)
        picking.pending_image.connect(self.marker_sync.show_pending_image)
        picking.pending_control.connect(self.marker_sync.show_pending_control)
        picking.pending_cleared.connect(self.marker_sync.clear_pending)
        self.image_canvas.extentsChanged.connect(self._update_scale_bar)
        self.solver.solved.connect(self._solved)
        self.solver.failed.connect(self._solve_failed)
        self.solver.waiting.connect(self._solve_waiting)
        self.result.copy_requested.connect(self.outputs.copy_report)
        self.result.save_json_requested.connect(self.outputs.ask_save_report)
        self.result.write_metadata_requested.connect(self.outputs.write_metadata)

    # ------------------------------------------------------------------ messages
    def push_message(self, text, level=MSG_INFO, title=TITLE, duration=6):
        """The QGIS message bar (never a dialog, never a traceback)."""
        self.message_pushed.emit(title, text, int(level))
        QgsMessageLog.logMessage(text, LOG_TAG, level)
        bar = self.iface.messageBar() if self.iface is not None else None
        if bar is not None:
            bar.pushMessage(title, text, level, duration)

    # ------------------------------------------------------------------ tools
    def _set_tools(self, on):
        self.tools.set_active(on)
        if not on:
            self.picking.cancel()
        if self.pick_action.isChecked() != bool(on):
            self.pick_action.setChecked(bool(on))

    def _visibility_changed(self, visible):
        if not visible and self.pick_action.isChecked():
            self.pick_action.setChecked(False)  # a closed window leaves QGIS's map tool alone

    def start_picking(self):
        self.pick_action.setChecked(True)

    def _zoom_full(self):
        self.image_canvas.zoom_full()

    # ------------------------------------------------------------------ the image
    def ask_open_image(self):
        path, _ = QFileDialog.getOpenFileName(self, tr("Open the image"), os.path.dirname(self.image_path()),
                                              tr("Images (*.tif *.tiff *.jpg *.jpeg *.png *.jp2 *.vrt);;"
                                                 "All files (*)"))
        if path:
            with self.inputs.quiet():
                self.inputs.image_layer.setLayer(None)
            self.set_image(path)

    def _image_layer_chosen(self, layer):
        if layer is None:
            return
        self.set_image(layer.source().split("|")[0])

    def image_path(self):
        return self.image_canvas.image_path()

    def set_image(self, path, camera=None, camera_source=None):
        """Show the image; the camera is ``camera`` if given, else remembered, else EXIF."""
        if path and not self.image_canvas.set_image(path):
            self.push_message(tr("Cannot open the image {0}").format(path), MSG_CRITICAL)
            path = ""
        elif not path:
            self.image_canvas.clear_image()
        size = self.image_canvas.image_size()
        self.inputs.show_image(path, size)
        if path:
            if camera is not None:
                self.inputs.set_camera(camera, camera_source or tr("Camera: from the project"))
            else:
                self.camera_actions.prefill(path)
        self._sync_markers()
        self._update_scale_bar()
        self._changed()

    def load_camera(self, path):
        return self.camera_actions.load(path)

    # ------------------------------------------------------------------ control layer
    def set_control_layer(self, layer, id_field=None, z_field=None):
        self.inputs.set_control(layer, id_field, z_field)
        self.refresh_control()
        self._changed()

    def refresh_control(self):
        self.control.set(*self.inputs.control())
        self._refresh_id_combo()
        self._sync_markers()

    def control_source(self):
        return self.control.source

    def _refresh_id_combo(self):
        self.id_combo.clear()
        for cf in self.picking.unpaired_features():
            self.id_combo.addItem(cf.pid, cf.fid)

    def _layers_removed(self, layer_ids):
        if self.control.layers_removed(layer_ids):
            self.id_combo.clear()

    # ------------------------------------------------------------------ picking
    @property
    def _pending_image(self):
        return self.picking.pending_point

    def cancel_pending(self):
        self.picking.cancel()

    def add_pair_from_feature(self, fid, col, row, role=CONTROL):
        return self.picking.add_pair_from_feature(fid, col, row, role)

    def delete_selected(self):
        self.picking.delete(self.selected_keys())

    def clear_pairs(self):
        self.picking.clear_pairs()

    def selected_keys(self):
        rows = sorted({i.row() for i in self.table.selectionModel().selectedRows()})
        pairs = self.model.pairs()
        return [pairs[r].key for r in rows if r < len(pairs)]

    def select_pair(self, key):
        row = self.model.row_of(key)
        if row < 0:
            return
        sel = self.table.selectionModel()
        sel.select(self.model.index(row, 0), QItemSelectionModel.SelectionFlag.ClearAndSelect |
                   QItemSelectionModel.SelectionFlag.Rows)
        self.table.scrollTo(self.model.index(row, 0))

    def marker_screen_pos(self, key, which=0):
        """Where a pair's marker is on screen (image canvas: which=0, map: 1), for tests."""
        return self.marker_sync.screen_pos(key, which)

    def markers(self):
        return self.marker_sync.markers()

    @property
    def _exaggeration(self):
        return self.marker_sync.exaggeration

    def _sync_markers(self, *args):
        self.marker_sync.sync()

    def _selection_changed(self, *args):
        self._sync_markers()

    def _update_scale_bar(self, *args):
        exaggeration = self._exaggeration if self.model.rowCount() else 0
        self.scale_bar.set_scale(exaggeration, bar_residual_px(
            ResidualScaleBar.BAR_PX, self.image_canvas.mapUnitsPerPixel(),
            self.image_canvas.pixels_to_map_vector(1, 1)[0], exaggeration))

    # ------------------------------------------------------------------ changes
    def _pairs_changed(self):
        self._refresh_id_combo()
        self._sync_markers()
        self._changed()

    def _inputs_changed(self):
        self._changed()

    def _changed(self):
        self.save_to_project()
        self.solver.schedule()

    # ------------------------------------------------------------------ solving
    def _build_job(self):
        size = self.image_canvas.image_size()
        if size is None:
            raise ResectError(tr("Open the image first"))
        return build_job(self.inputs.camera(size), self.model.pairs(), self.inputs.options(),
                         self.control.source)

    def solve_now(self):
        self.solver.solve_now()

    def _solved(self, outcome):
        view = view_of(outcome, self.image_canvas.image_size(), self.inputs.options()["exaggeration"])
        self.marker_sync.suspects = view.suspects
        self.marker_sync.exaggeration = view.exaggeration
        self.model.set_results(view.residuals, view.tests)
        self._sync_markers()
        self._update_scale_bar()
        self.result.set_report(outcome.report, outcome.text, outcome.seconds)

    def _solve_failed(self, message):
        self.marker_sync.suspects = frozenset()
        self.model.clear_results()
        self._sync_markers()
        self._update_scale_bar()
        self.result.clear(message, error=True)

    def _solve_waiting(self, message):
        self.marker_sync.suspects = frozenset()
        self.model.clear_results()
        self._sync_markers()
        self._update_scale_bar()
        self.result.clear(message)

    # ------------------------------------------------------------------ report, metadata
    def copy_report(self):
        self.outputs.copy_report()

    def save_report(self, path):
        return self.outputs.save_report(path)

    def write_metadata(self):
        return self.outputs.write_metadata()

    # ------------------------------------------------------------------ import / export
    def import_points(self, path):
        return self.exchange.import_points(path)

    def export_points(self, path):
        return self.exchange.export_points(path)

    def import_csv(self, path):
        return self.exchange.import_csv(path)

    def export_csv(self, path):
        return self.exchange.export_csv(path)

    def export_odm(self, path):
        return self.exchange.export_odm(path)

    # ------------------------------------------------------------------ the project
    def save_to_project(self):
        self.project.save()

    def restore_from_project(self):
        return self.project.restore()

    def reset(self):
        """The empty window (no image, no control, no pairs) of a closed project."""
        self.cancel_pending()
        self.inputs.set_control(None)
        self.control.clear()
        self.model.set_pairs([])
        self.undo_stack.clear()
        self.image_canvas.clear_image()
        self.inputs.show_image("", None)
        self.result.clear(tr("Pick at least 3 pairs: a point on the image, then its control point on the "
                             "map."))
        self._sync_markers()

    # ------------------------------------------------------------------ unload
    def shutdown(self):
        """Remove every trace: tools, canvas items, connections, timers (the plugin's unload)."""
        self.solver.shutdown()
        self.pick_action.blockSignals(True)
        self.tools.shutdown()
        self.cancel_pending()
        self.marker_sync.clear()
        for signal, slot in self._connections:
            try:
                signal.disconnect(slot)
            except (TypeError, RuntimeError):
                pass
        self._connections = []
        self.image_canvas.clear_image()
        self.tools.delete_later()

