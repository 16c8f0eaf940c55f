"""The plugin's window: the image canvas, the pair table, the inputs and the live result, wired.

The dock computes nothing and holds no state of its own; each responsibility has a module:

- :mod:`.dock_ui` lays the widgets and actions out;
- :mod:`.picking` turns clicks on the two canvases into pairs (undoable), with the tools of
  :mod:`.map_tools` and the control layer of :mod:`.control_layer`;
- :mod:`.markers` keeps the markers on both canvases in step with the pairs, while the window
  is open (closed, it leaves no marker, rubber band or map tool behind; reopened, they are back);
- :mod:`.image_picks` keeps the pairs of every image apart: another image brings its own pairs;
- :mod:`.picking_aids` shows the cursor's pixel and the magnifier, brings a selected pair into
  view and walks the image's zoom history; :mod:`.shortcuts` registers the window's keys with
  QGIS's shortcut manager and routes them from the plugin's canvases;
- :mod:`.solver` solves on every change (the core's solve); :mod:`.outcome_view` turns the
  outcome into residuals in pixels, w-test flags and residual vectors;
- :mod:`.outputs` copies and saves the report and writes the image's metadata;
- :mod:`.exchange_actions` imports and exports the pairs (the formats: :mod:`.exchange`);
- :mod:`.camera_actions` gives the image its camera; :mod:`.persistence` keeps it all in the
  project.

The public methods below are the window's operations for the plugin, the tests and the
screenshot script; they hand over to those parts.
"""

from __future__ import annotations

import os

from qgis.core import QgsMessageLog, QgsProject
from qgis.gui import QgsGui
from qgis.PyQt.QtCore import QItemSelectionModel, QSize, pyqtSignal
from qgis.PyQt.QtWidgets import QDockWidget, QFileDialog, QUndoStack

from ..core import ResectError
from . import persistence, shortcuts
from .camera_actions import CameraActions
from .compat import MSG_CRITICAL, MSG_INFO, MSG_WARNING
from .control_layer import ControlChoice
from .dem_heights import DemHeights
from .dock_ui import setup_ui
from .exchange_actions import ExchangeActions
from .i18n import core_text, tr
from .image_canvas import ImageOpenError
from .image_overlay import ImageOverlay
from .image_picks import PicksByImage
from .map_ground import MapGround, ProjectGround
from .map_tools import PickingTools
from .markers import MarkerSync
from .monoplot_tool import Monoplotter, MonoplotTool
from .ortho_action import OrthoAction
from .outcome_view import bar_residual_px, view_of, with_proposed
from .outputs import ReportOutputs
from .pair_model import PairTableModel
from .pairs import CONTROL
from .picking import PickController
from .picking_aids import PickingAids
from .pose_layers import PoseLayers, mean_control_height
from .result_widget import join_ids
from .scale_bar import ResidualScaleBar
from .solver import LOG_TAG, LiveSolver, NotReadyError, build_job

TITLE = "Resect"


class ResectDock(QDockWidget):
    """The plugin's window (a dock; it can float)."""

    message_pushed = pyqtSignal(str, str, int)  # title, text, level (for tests and the log)
    dem_changed = pyqtSignal(object)  # the chosen DEM layer (a QgsRasterLayer) or None

    # the plugin's iface (a test double in the tests), not qgis.utils.iface: one interface for all
    def __init__(self, iface, parent=None):  # noqa: QGS105
        super().__init__(tr("Resect — space resection"), parent)
        self.setObjectName("ResectDock")
        self.iface = iface
        self.map_canvas = iface.mapCanvas()
        self._connections = []
        self.undo_stack = QUndoStack(self)
        self.model = PairTableModel(self.undo_stack, self)
        setup_ui(self, self.undo_stack, self.model)

        self._scale_note = None
        self._sized = False
        self._picking_when_closed = False
        self.control = ControlChoice(self.map_canvas)
        self.model.id_resolver = self.control.by_id
        self.project = persistence.ProjectSync(self)
        self.solver = LiveSolver(self._build_job, self)
        self.dem_heights = DemHeights()
        self.map_ground = MapGround(self.map_canvas, self._ground_crs_wkt, self.dem_layer, self.dem_heights)
        self.picking = PickController(self.model, self.undo_stack, self.control_source,
                                      self.pick_action.isChecked, self, ground_at=self.map_ground.at)
        self.marker_sync = MarkerSync(self.image_canvas, self.map_canvas, self.model, self.selected_keys,
                                      self.control.ground_to_canvas)
        self.tools = PickingTools(self.image_canvas, self.map_canvas, self.marker_sync, self.control.find,
                                  self.control.feature_to_canvas, self.pick_action)
        self.image_tool, self.control_tool = self.tools.image_tool, self.tools.control_tool
        self.camera_actions = CameraActions(self.inputs, self.image_path, self.image_canvas.image_size,
                                            self.push_message, self._changed, self)
        self.exchange = ExchangeActions(self.model, self.picking, self.control_source,
                                        lambda: self.inputs.camera(self.image_canvas.image_size()),
                                        self.image_path, self.push_message, self)
        self.outputs = ReportOutputs(self.result, self.image_path, self.push_message, self)
        self.picks = PicksByImage()
        self.pose_layers = PoseLayers()
        self.overlay = ImageOverlay(self.image_canvas)
        self.monoplotter = Monoplotter(self.current_outcome, self.dem_layer, self._ground_crs,
                                       self.image_path, self.push_message, self.monoplot_target, self,
                                       dem_heights=self.dem_heights)
        self.monoplot_tool = MonoplotTool(self.image_canvas, self.monoplotter)
        self.monoplot_tool.setAction(self.monoplot_action)  # another tool on the image unchecks it
        self.ortho = OrthoAction(self.current_outcome, self.image_path, self.push_message, self,
                                 self.dem_layer)
        self.aids = PickingAids(self)
        self.router = shortcuts.ShortcutRouter(self.shortcut_actions(), self)
        # the keys are the plugin's wherever the focus is on its canvases (the QGIS map: while picking)
        self.router.watch(self.image_canvas, self.image_canvas.viewport(), self.table, self.table.viewport())
        self._shortcuts = shortcuts.register(self.shortcut_actions(), QgsGui.shortcutsManager())
        self._connect()
        self._set_tools(False)
        self.project.restore()

    def _connect(self):
        def link(signal, slot):  # signals of QGIS's own objects: disconnected on unload
            signal.connect(slot)
            self._connections.append((signal, slot))

        project = QgsProject.instance()
        link(project.readProject, self.project.restore)
        link(project.cleared, self.project.cleared)
        link(project.layersWillBeRemoved, self._layers_removed)
        link(self.map_canvas.destinationCrsChanged, self.marker_sync.sync)
        self.visibilityChanged.connect(self._visibility_changed)

        picking, exchange = self.picking, self.exchange
        self.open_action.triggered.connect(self.ask_open_image)
        self.pick_action.toggled.connect(self._set_tools)
        self.zoom_action.triggered.connect(self.image_canvas.zoom_full)
        self.delete_action.triggered.connect(self.delete_selected)
        self.import_points_action.triggered.connect(exchange.ask_import_points)
        self.export_points_action.triggered.connect(exchange.ask_export_points)
        self.import_csv_action.triggered.connect(exchange.ask_import_csv)
        self.export_csv_action.triggered.connect(exchange.ask_export_csv)
        self.export_odm_action.triggered.connect(exchange.ask_export_odm)
        self.clear_action.triggered.connect(picking.clear_pairs)

        self.model.pairs_changed.connect(self._pairs_changed)
        self.model.edit_rejected.connect(lambda msg: self.push_message(msg, MSG_WARNING))
        self.table.selectionModel().selectionChanged.connect(self.marker_sync.sync)
        self.image_canvas.extentsChanged.connect(self.aids.magnifier.render_now)
        self.inputs.changed.connect(self._changed)
        self.inputs.camera_edited.connect(self.camera_actions.remember)
        self.inputs.image_layer_chosen.connect(self._image_layer_chosen)
        self.inputs.open_image_requested.connect(self.ask_open_image)
        self.inputs.load_camera_requested.connect(self.camera_actions.ask_load)
        self.inputs.save_camera_requested.connect(self.camera_actions.ask_save)
        self.inputs.control_changed.connect(self.refresh_control)

        self.image_tool.point_clicked.connect(picking.image_point_clicked)
        self.image_tool.marker_clicked.connect(self.select_pair)
        self.image_tool.marker_moved.connect(picking.move_pair)
        self.image_tool.cancelled.connect(picking.cancel)
        self.control_tool.feature_picked.connect(picking.control_feature_picked)
        self.control_tool.ground_clicked.connect(picking.map_point_clicked)
        self.control_tool.cancelled.connect(picking.cancel)
        self.link_action.triggered.connect(lambda: picking.link(self.id_combo.currentData()))
        self.link_button.clicked.connect(self.link_action.trigger)
        picking.status.connect(self.pick_status.setText)
        picking.message.connect(self.push_message)
        picking.select.connect(self.select_pair)
        picking.pending_image.connect(self.marker_sync.show_pending_image)
        picking.pending_control.connect(self.marker_sync.show_pending_control)
        picking.pending_cleared.connect(self.marker_sync.clear_pending)

        self.image_canvas.extentsChanged.connect(self._update_scale_bar)
        self.solver.solved.connect(self._solved)
        self.overlay_combo.layerChanged.connect(self._overlay_chosen)
        self.dem_combo.layerChanged.connect(self._dem_chosen)
        self.ortho_action.triggered.connect(self.ortho.ask)
        self.monoplot_action.toggled.connect(self._set_monoplot)
        for mode, act in self.monoplot_modes.items():
            act.triggered.connect(lambda _=False, mode=mode: self.set_monoplot_mode(mode))
        self.monoplotter.status.connect(self.pick_status.setText)
        self.solver.offered.connect(self._offered)
        self.solver.failed.connect(self._failed)
        self.solver.waiting.connect(self._no_solution)
        self.result.accept_offer_requested.connect(self.accept_offer)
        self.result.copy_requested.connect(self.outputs.copy_report)
        self.result.save_json_requested.connect(self.outputs.ask_save_report)
        self.result.write_metadata_requested.connect(self.outputs.write_metadata)

    # ------------------------------------------------------------------ size
    IMAGE_WIDTH = 420  # the image canvas's share of the default width, screen pixels

    def sizeHint(self):
        """Wide enough for the image and the whole Inputs form (the window's first, docked size)."""
        hint = super().sizeHint()
        need = self.widget().minimumSizeHint()
        width = need.width() - self.image_canvas.minimumWidth() + self.IMAGE_WIDTH
        return QSize(max(hint.width(), width), max(hint.height(), need.height(), 640))

    def showEvent(self, event):
        super().showEvent(event)
        if not self._sized:
            self._sized = True
            self.fit_panes()

    def fit_panes(self):
        """The panes' split: the right one as wide as the Inputs form needs, the image the rest."""
        total = sum(self.splitter.sizes())
        right = self.tabs.minimumSizeHint().width()
        if total > right:
            self.splitter.setSizes([total - right, right] if total - right < 1.5 * right
                                   else [int(total * 0.6), total - int(total * 0.6)])

    def push_message(self, text, level=MSG_INFO, title=TITLE, duration=6):
        """The QGIS message bar (never a dialog, never a traceback)."""
        self.message_pushed.emit(title, text, int(level))
        QgsMessageLog.logMessage(text, LOG_TAG, level)
        bar = self.iface.messageBar() if self.iface is not None else None
        if bar is not None:
            bar.pushMessage(title, text, level, duration)

    # ------------------------------------------------------------------ picking
    def shortcut_actions(self):
        """The actions with a keyboard shortcut (registered with QGIS's shortcut manager)."""
        return [self.undo_action, self.redo_action, self.delete_action, self.pick_action, self.link_action,
                self.zoom_action, self.zoom_previous_action, self.zoom_next_action, self.magnifier_action]

    def _set_tools(self, on):
        self.tools.set_active(on)
        if on:
            self.router.watch(self.map_canvas, self.map_canvas.viewport())
        else:
            self.router.unwatch(self.map_canvas, self.map_canvas.viewport())
            self.picking.cancel()
        if self.pick_action.isChecked() != bool(on):
            self.pick_action.setChecked(bool(on))

    def _set_monoplot(self, on):
        """Monoplotting on the image canvas, picking off meanwhile; without a pose or DEM, the reason."""
        if on:
            reason = self.monoplotter.not_ready()
            if reason is not None:
                self.push_message(reason, MSG_WARNING)
                self.monoplot_action.setChecked(False)
                return
            if self.pick_action.isChecked():
                self.pick_action.setChecked(False)
            self.image_canvas.setMapTool(self.monoplot_tool)
            self.pick_status.setText(tr("Monoplot: click vertices on the image; right click or Enter "
                                        "finishes, Backspace takes the last one back, Esc drops the shape."))
        elif self.image_canvas.mapTool() is self.monoplot_tool:
            self.image_canvas.setMapTool(self.tools.pan_tool)

    def set_monoplot_mode(self, mode):
        """Monoplot points, lines or polygons (the shape being drawn is dropped), and start."""
        self.monoplot_tool.cancel(quiet=True)
        self.monoplotter.set_mode(mode)
        self.monoplot_modes[mode].setChecked(True)
        self.monoplot_action.setChecked(True)

    def _visibility_changed(self, visible):
        """Closed, the window leaves QGIS as it was: its map tool, no marker, no rubber band, no
        magnifier; opened again, its markers are back, and picking if it was on."""
        if not visible:
            self.monoplot_action.setChecked(False)  # no shape left drawn on the image
            self._picking_when_closed = self.pick_action.isChecked()
            if self._picking_when_closed:
                self.pick_action.setChecked(False)
            self.picking.cancel()
        self.marker_sync.set_shown(visible)
        self.aids.set_shown(visible)
        if visible:
            self._draw_overlay(self.current_outcome())
        else:
            self.overlay.clear()
        if visible and self._picking_when_closed:
            self._picking_when_closed = False
            self.pick_action.setChecked(True)

    def start_picking(self):
        self.pick_action.setChecked(True)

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
        """Select a pair in the table (a marker clicked, a pair added): the views stay where they are."""
        row = self.model.row_of(key)
        if row < 0:
            return
        with self.aids.no_pan():
            self.table.selectionModel().select(self.model.index(row, 0),
                                               QItemSelectionModel.SelectionFlag.ClearAndSelect |
                                               QItemSelectionModel.SelectionFlag.Rows)
        self.table.scrollTo(self.model.index(row, 0))

    def markers(self):
        return self.marker_sync.markers()

    def marker_screen_pos(self, key, which=0):
        """Where a pair's marker is on screen (image canvas: which=0, map: 1), for tests."""
        return self.marker_sync.screen_pos(key, which)

    @property
    def _exaggeration(self):
        return self.marker_sync.exaggeration

    # ------------------------------------------------------------------ the image, the control
    def ask_open_image(self):
        path, _ = QFileDialog.getOpenFileName(self, tr("Open the image"), os.path.dirname(self.image_path()),
                                              tr("Images (*.tif *.tiff *.jpg *.jpeg *.png *.jp2 *.vrt);;"
                                                 "All files (*)"))
        if path:
            chosen = self.inputs.image_layer.currentLayer()
            with self.inputs.quiet():
                self.inputs.image_layer.setLayer(None)
            if self.set_image(path) is False:  # refused: the image shown stays, so does its layer choice
                with self.inputs.quiet():
                    self.inputs.image_layer.setLayer(chosen)

    def _image_layer_chosen(self, layer):
        if layer is not None:
            self.set_image(layer.source().split("|")[0])

    def image_path(self):
        return self.image_canvas.image_path()

    def set_image(self, path, camera=None, camera_source=None, switch_pairs=True):
        """Show the image; the camera is ``camera`` if given, else remembered, else EXIF.

        The pairs go with the image they were picked on: the table's are put away and the new
        image's come back (``switch_pairs`` False: the caller sets them, as a project read does).
        False, with a message naming the file and the cause, when the image cannot be opened or
        decoded: the image shown, its pairs, their undo history and the camera stay as they were.
        """
        old = self.image_path()
        if path:
            try:
                self.image_canvas.set_image(path)
            except ImageOpenError as exc:  # the image shown, its pairs and their history stay
                self.push_message(tr("Cannot open the image {0}: {1}").format(path, exc), MSG_CRITICAL)
                return False
        else:
            self.image_canvas.clear_image()
        if switch_pairs and (path or old):
            self._switch_pairs(old, path)
        self.inputs.show_image(path, self.image_canvas.image_size())
        if path:
            if camera is not None:
                self.inputs.set_camera(camera, camera_source or tr("Camera: from the project"))
            else:
                self.camera_actions.prefill(path)
        self.marker_sync.sync()
        self._update_scale_bar()
        self._changed()
        return True

    def _switch_pairs(self, old, new):
        pairs = self.picks.switch(old, self.model.pairs(), new)
        if pairs == self.model.pairs():
            return
        self.cancel_pending()
        self.model.set_pairs(pairs)
        self.undo_stack.clear()  # an undo never brings back another image's pairs
        self._no_solution(tr("Solving the pairs of this image…"))  # nothing of the other image stays
        if new:
            n = len(pairs)
            self.pick_status.setText(tr("{0} pair(s) picked on this image before.").format(n) if n
                                     else tr("No pairs on this image yet: pick them."))

    def load_camera(self, path):
        return self.camera_actions.load(path)

    def set_control_layer(self, layer, id_field=None, z_field=None):
        self.inputs.set_control(layer, id_field, z_field)
        self.refresh_control()
        self._changed()

    def refresh_control(self):
        self.control.set(*self.inputs.control())
        self._refresh_id_combo()
        self.marker_sync.sync()

    def control_source(self):
        return self.control.source

    def _refresh_id_combo(self):
        self.id_combo.clear()
        for cf in self.picking.unpaired_features():
            self.id_combo.addItem(cf.pid, cf.fid)

    def _layers_removed(self, layer_ids):
        if self.control.layers_removed(layer_ids):
            self.id_combo.clear()

    # ------------------------------------------------------------------ changes, solving
    def _pairs_changed(self):
        self._refresh_id_combo()
        self.marker_sync.sync()
        self._changed()

    def _changed(self, *args):
        self.project.save()
        self.solver.schedule()

    def _build_job(self):
        """The solve job; NotReadyError (a hint, not an error) while something is still missing."""
        size = self.image_canvas.image_size()
        if size is None:
            raise NotReadyError(tr("Next: open the image (toolbar or Inputs tab), choose the control point "
                                   "layer, then pick pairs."))
        if self.control.source is None and not self.model.rowCount():
            raise NotReadyError(tr("Next: choose the control point layer in the Inputs tab, then pick "
                                   "pairs."))
        usable = sum(1 for p in self.model.pairs() if p.complete and p.role == CONTROL)
        if usable < LiveSolver.MIN_POINTS:
            hint = tr("{0} control point(s) paired, {1} needed to solve").format(usable,
                                                                                 LiveSolver.MIN_POINTS)
            try:
                self.inputs.camera(size)
            except ResectError as exc:
                hint = tr("Next: the camera ({0}); {1}.").format(core_text(exc), hint)
            raise NotReadyError(hint)
        return build_job(self.inputs.camera(size), self.model.pairs(), self.inputs.options(),
                         self._ground_source(), self.image_path())

    def solve_now(self):
        self.solver.solve_now()

    def _show_view(self, view):
        self.marker_sync.suspects = view.suspects
        self.marker_sync.exaggeration = view.exaggeration
        self._scale_note = (tr("No redundancy: residuals are zero by construction") if view.no_redundancy
                            else None)
        self.model.set_results(view.residuals, view.tests)
        self.marker_sync.sync()
        self._update_scale_bar()

    def _solved(self, outcome):
        if outcome.job.image != self.image_path():
            return  # picked on another image: never shown against this one
        view = view_of(outcome, self.image_canvas.image_size(), self.inputs.options()["exaggeration"])
        offer = outcome.offer
        if offer is not None:
            view = with_proposed(view, offer.keys)
        self.inputs.clear_highlight()
        self._show_view(view)
        self.result.set_report(outcome.report, outcome.text, outcome.seconds)
        self.result.set_offer(*((offer.ids, offer.disagreement_px) if offer is not None else ()))
        self.pose_layers.update(outcome, self._ground_crs(), self._terrain(outcome))
        self._draw_overlay(outcome)
        if offer is not None:
            self.result.set_status(tr("The fit is poor. The robust solve finds a consistent pose without "
                                      "point(s) {0}.").format(join_ids(offer.ids)))

    def _offered(self, offer):
        """No consistent pose with every point: the robust solve's pose without the culprits, shown
        as an offer (nothing saved or written from it until it is accepted)."""
        outcome = offer.outcome
        if outcome.job.image != self.image_path():
            return
        self.inputs.clear_highlight()
        size, factor = self.image_canvas.image_size(), self.inputs.options()["exaggeration"]
        self._show_view(view_of(outcome, size, factor))
        self.result.set_report(outcome.report, outcome.text, outcome.seconds, preview=True)
        self.result.set_status(tr("No consistent pose with every point: {0}").format(offer.failure),
                               error=True)
        self.result.set_offer(offer.ids, offer.disagreement_px)
        self.pose_layers.clear()  # an offer is not a pose until accepted
        self.overlay.clear()

    def accept_offer(self):
        """Leave the robust solve's culprits out (one undo step); the pairs solve again without them."""
        offer = self.solver.last_offer
        if offer is None:
            return
        self.picking.leave_out(offer.keys, tr("Leave out point(s) {0}").format(join_ids(offer.ids)))
        self.solver.solve_now()

    def _failed(self, message, field=None):
        """The core refused: the reason in the result panel, and a field of the form highlighted
        (the Inputs tab brought forward the first time, not on every re-solve)."""
        before = self.inputs.highlighted()
        if field and self.inputs.highlight(field, message):
            if self.inputs.highlighted() != before:
                self.tabs.setCurrentWidget(self.inputs_page)
        else:
            self.inputs.clear_highlight()
        self._no_solution(message, error=True)

    def _no_solution(self, message, error=False):
        """Not enough points yet, or the core refused: no residuals, the reason in the result panel."""
        self.marker_sync.suspects = frozenset()
        self.marker_sync.exaggeration = 0
        self._scale_note = None
        self.model.clear_results()
        self.marker_sync.sync()
        self._update_scale_bar()
        self.result.clear(message, error=error)
        self.pose_layers.clear()
        self.overlay.clear()

    def _ground_crs(self):
        """The CRS of the ground coordinates: the control layer's (the project's without one)."""
        return self.control.source.crs if self.control.source is not None else QgsProject.instance().crs()

    def _ground_source(self):
        """What the solve takes the ground CRS from: the control layer, else the project's CRS
        (ground points clicked on the map need no control layer)."""
        source = self.control.source
        return source if source is not None else ProjectGround(QgsProject.instance().crs())

    def _ground_crs_wkt(self):
        """The ground CRS and its WKT as the solve takes it (None: coordinates as they are)."""
        crs = self._ground_source().core_crs()
        return self._ground_crs(), crs["wkt"] if crs else None

    def _terrain(self, outcome):
        """The chosen DEM seen from ``outcome``'s pose, or None (no DEM, or one that cannot be read:
        the message bar said why when it was chosen)."""
        layer = self.dem_layer()
        if layer is None or outcome is None:
            return None
        try:
            return self.dem_heights.terrain(layer, outcome.result)
        except ResectError as exc:
            QgsMessageLog.logMessage(tr("The DEM {0} is not used: {1}").format(layer.name(), core_text(exc)),
                                     LOG_TAG, MSG_WARNING)
            return None

    def _overlay_chosen(self, layer):
        self.overlay.set_layer(layer)
        self._draw_overlay(self.current_outcome())

    def dem_layer(self):
        """The DEM chosen in the window (a QgsRasterLayer), or None."""
        layer = self.dem_combo.currentLayer()
        return layer if layer is not None and layer.isValid() else None

    def set_dem_layer(self, layer):
        self.dem_combo.setLayer(layer)

    def _dem_chosen(self, layer):
        """Another DEM (or none): read once (the message bar says why one cannot be used), then the
        footprint and the overlay drawn on it again, and the project told."""
        layer = self.dem_layer()
        try:
            self.dem_heights.dem(layer)
        except ResectError as exc:
            self.push_message(tr("The DEM {0} cannot be used: {1}").format(layer.name(), core_text(exc)),
                              MSG_WARNING)
        self.dem_changed.emit(layer)
        self._changed()

    def current_outcome(self):
        """The last solve of the image shown, or None."""
        outcome = self.solver.last_outcome
        if outcome is None or outcome.job.image != self.image_path():
            return None
        return outcome

    def _draw_overlay(self, outcome):
        height = mean_control_height(outcome.job.points) if outcome is not None else None
        terrain = self._terrain(outcome)
        self.overlay.update(outcome, self._ground_crs(), height,
                            terrain.height_at if terrain is not None else None)

    def _update_scale_bar(self, *args):
        exaggeration = self._exaggeration if self.model.rowCount() else 0
        self.scale_bar.set_scale(exaggeration, bar_residual_px(
            ResidualScaleBar.BAR_PX, self.image_canvas.mapUnitsPerPixel(),
            self.image_canvas.pixels_to_map_vector(1, 1)[0], exaggeration),
            self._scale_note if self.model.rowCount() else None)

    # ------------------------------------------------------------------ outputs, files
    def copy_report(self):
        self.outputs.copy_report()

    def save_report(self, path):
        return self.outputs.save_report(path)

    def write_metadata(self):
        return self.outputs.write_metadata()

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

    # ------------------------------------------------------------------ the project, unload
    def reset(self):
        """The empty window (no image, no control, no pairs) of a closed project."""
        self.cancel_pending()
        self.inputs.set_control(None)
        self.control.clear()
        self.dem_combo.setLayer(None)
        self.picks.clear()
        self.model.set_pairs([])
        self.undo_stack.clear()
        self.image_canvas.clear_image()
        self.inputs.show_image("", None)
        self.result.clear(tr("Pick at least 3 pairs: a point on the image, then its control point on the "
                             "map."))
        self.marker_sync.sync()

    def shutdown(self):
        """Remove every trace: tools, canvas items, connections, timers (the plugin's unload)."""
        self.solver.shutdown()
        shortcuts.unregister(self._shortcuts, QgsGui.shortcutsManager())
        self._shortcuts = []
        self.router.shutdown()
        self.pick_action.blockSignals(True)
        self.monoplot_tool.setAction(None)
        self.image_canvas.unsetMapTool(self.monoplot_tool)
        self.tools.shutdown()
        self.cancel_pending()
        self.marker_sync.clear()
        self.pose_layers.remove()
        self.overlay.remove()
        self.aids.magnifier.hide()
        for signal, slot in self._connections:
            try:
                signal.disconnect(slot)
            except (TypeError, RuntimeError):
                pass
        self._connections = []
        self.image_canvas.clear_image()
        self.tools.delete_later()
        self.monoplot_tool.deleteLater()
