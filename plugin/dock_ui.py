"""The window's widgets and actions, laid out (what a Qt Designer form would hold).

:func:`setup_ui` builds them onto the dock and names them (``objectName``); it connects
nothing: the dock wires the actions and widgets to its parts.  Toolbar icons are QGIS's
theme icons, the plugin's own icon where a theme lacks one.
"""

from __future__ import annotations

from qgis.core import QgsApplication
from qgis.gui import QgsMapLayerComboBox
from qgis.PyQt.QtCore import Qt
from qgis.PyQt.QtGui import QIcon
from qgis.PyQt.QtWidgets import (
    QAbstractItemView,
    QAction,
    QComboBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QScrollArea,
    QSplitter,
    QTableView,
    QTabWidget,
    QToolBar,
    QVBoxLayout,
    QWidget,
)

from .compat import RASTER_LAYER_FILTER
from .i18n import tr
from .image_canvas import ImageCanvas
from .image_overlay import VECTOR_LAYER_FILTER
from .inputs_widget import InputsWidget
from .monoplot_tool import add_mode_menu, target_row
from .pair_model import COL, RoleDelegate
from .resources import ICON
from .result_widget import ResultWidget
from .scale_bar import ResidualScaleBar


class FormScrollArea(QScrollArea):
    """A form that scrolls up and down but is never narrower than the form itself: its width
    is part of the window's minimum, so no field is cut off at the side."""

    def minimumSizeHint(self):
        hint = super().minimumSizeHint()
        form = self.widget()
        if form is not None:
            hint.setWidth(form.minimumSizeHint().width() + self.verticalScrollBar().sizeHint().width()
                          + 2 * self.frameWidth())
        return hint


def theme_icon(name):
    icon = QgsApplication.getThemeIcon(name)
    if icon.isNull():  # a theme without it: the plugin's own icon rather than a text button
        icon = QIcon(ICON)
    return icon


def setup_ui(dock, undo_stack, model):
    """The toolbar, the image canvas with its scale bar and status line, the pair table with
    the id link, the Inputs / Result / Report tabs; set as attributes of ``dock``."""
    main = QWidget()
    main.setObjectName("ResectMain")
    layout = QVBoxLayout(main)
    layout.setContentsMargins(2, 2, 2, 2)
    dock.toolbar = QToolBar()
    dock.toolbar.setObjectName("ResectToolbar")
    layout.addWidget(dock.toolbar)

    def action(icon, text, name, checkable=False, toolbar=True):
        act = QAction(theme_icon(icon), text, dock)
        act.setObjectName(name)
        act.setCheckable(checkable)
        # the window's shortcuts work anywhere in it (the canvases also route them: .shortcuts)
        act.setShortcutContext(Qt.ShortcutContext.WidgetWithChildrenShortcut)
        dock.addAction(act)
        if toolbar:
            dock.toolbar.addAction(act)
        return act

    dock.open_action = action("/mActionAddRasterLayer.svg", tr("Open image…"), "ResectOpenImageAction")
    dock.pick_action = action("/mActionCapturePoint.svg", tr("Pick pairs (image, then map)"),
                              "ResectPickAction", checkable=True)
    dock.zoom_action = action("/mActionZoomFullExtent.svg", tr("Zoom to the whole image"), "ResectZoomFull")
    dock.zoom_previous_action = action("/mActionZoomLast.svg", tr("Zoom the image to its previous view"),
                                       "ResectZoomPrevious")
    dock.zoom_next_action = action("/mActionZoomNext.svg", tr("Zoom the image to its next view"),
                                   "ResectZoomNext")
    dock.zoom_previous_action.setEnabled(False)
    dock.zoom_next_action.setEnabled(False)
    dock.magnifier_action = action("/mActionZoomIn.svg", tr("Magnifier of the image under the cursor"),
                                   "ResectMagnifierAction", checkable=True)
    dock.toolbar.addSeparator()
    # undo and redo of the pair edits: actions of their own (QUndoStack's would carry QGIS's
    # own "Undo" text, which is how QGIS's shortcut manager tells actions apart)
    dock.undo_action = action("/mActionUndo.svg", tr("Undo pair edit"), "ResectUndo")
    dock.redo_action = action("/mActionRedo.svg", tr("Redo pair edit"), "ResectRedo")
    dock.undo_action.setEnabled(False)
    dock.redo_action.setEnabled(False)
    dock.undo_action.triggered.connect(undo_stack.undo)
    dock.redo_action.triggered.connect(undo_stack.redo)
    undo_stack.canUndoChanged.connect(dock.undo_action.setEnabled)
    undo_stack.canRedoChanged.connect(dock.redo_action.setEnabled)
    undo_stack.undoTextChanged.connect(lambda text: dock.undo_action.setToolTip(
        tr("Undo: {0}").format(text) if text else tr("Undo pair edit")))
    undo_stack.redoTextChanged.connect(lambda text: dock.redo_action.setToolTip(
        tr("Redo: {0}").format(text) if text else tr("Redo pair edit")))
    dock.delete_action = action("/mActionDeleteSelected.svg", tr("Delete the selected pairs"), "ResectDelete")
    dock.toolbar.addSeparator()
    dock.import_points_action = action("/mActionFileOpen.svg", tr("Import a Georeferencer .points file…"),
                                       "ResectImportPoints")
    dock.export_points_action = action("/mActionFileSave.svg", tr("Export a Georeferencer .points file…"),
                                       "ResectExportPoints")
    dock.import_csv_action = action("/mActionAddDelimitedTextLayer.svg", tr("Import a GCP CSV…"),
                                    "ResectImportCsv")
    dock.export_csv_action = action("/mActionSharingExport.svg", tr("Export a GCP CSV…"), "ResectExportCsv")
    dock.export_odm_action = action("/mActionSharingExport.svg", tr("Export an OpenDroneMap gcp_list.txt…"),
                                    "ResectExportOdm")
    dock.clear_action = action("/mActionDeleteTable.svg", tr("Clear all pairs"), "ResectClearPairs")
    dock.toolbar.addSeparator()
    dock.ortho_action = action("/mActionNewRasterLayer.svg", tr("Orthorectify…"), "ResectOrthoAction")
    dock.monoplot_action = action("/mActionCapturePolygon.svg", tr("Monoplot: draw on the image, features on "
                                                                   "the DEM"), "ResectMonoplotAction",
                                  checkable=True)
    dock.monoplot_modes = add_mode_menu(dock, dock.monoplot_action)
    dock.link_action = action("/mActionLink.svg", tr("Link the image point to the chosen control point"),
                              "ResectLinkAction", toolbar=False)

    split = QSplitter(Qt.Orientation.Horizontal)
    split.setObjectName("ResectSplitter")
    dock.splitter = split
    left = QWidget()
    lv = QVBoxLayout(left)
    lv.setContentsMargins(0, 0, 0, 0)
    dock.image_canvas = ImageCanvas()
    dock.image_canvas.setMinimumSize(240, 240)
    lv.addWidget(dock.image_canvas, 1)
    under = QHBoxLayout()
    dock.scale_bar = ResidualScaleBar()
    under.addWidget(dock.scale_bar, 1)
    dock.cursor_label = QLabel("")
    dock.cursor_label.setObjectName("ResectCursor")
    dock.cursor_label.setToolTip(tr("The image pixel under the cursor (0 = the top-left corner of the first "
                                    "pixel)"))
    under.addWidget(dock.cursor_label)
    lv.addLayout(under)
    overlay = QHBoxLayout()
    overlay.addWidget(QLabel(tr("Draw in the image")))
    dock.overlay_combo = QgsMapLayerComboBox()
    dock.overlay_combo.setObjectName("ResectOverlayLayer")
    dock.overlay_combo.setFilters(VECTOR_LAYER_FILTER)
    dock.overlay_combo.setAllowEmptyLayer(True)
    dock.overlay_combo.setLayer(None)
    dock.overlay_combo.setToolTip(tr("A vector layer (the control layer too) drawn on the image through the "
                                     "solved pose: heights from its Z, else from the DEM chosen below, else "
                                     "the control's mean height"))
    overlay.addWidget(dock.overlay_combo, 1)
    lv.addLayout(overlay)
    dem = QHBoxLayout()
    dem.addWidget(QLabel(tr("Heights from the DEM")))
    dock.dem_combo = QgsMapLayerComboBox()
    dock.dem_combo.setObjectName("ResectDemLayer")
    dock.dem_combo.setFilters(RASTER_LAYER_FILTER)
    dock.dem_combo.setAllowEmptyLayer(True)
    dock.dem_combo.setLayer(None)
    dock.dem_combo.setToolTip(tr("A raster of ground heights (band 1, in the control's height system): the "
                                 "heights of points without Z drawn on the image, the footprint on the "
                                 "terrain, and Z of ground points clicked on the map; none: the control's "
                                 "mean height"))
    dem.addWidget(dock.dem_combo, 1)
    lv.addLayout(dem)
    lv.addLayout(target_row(dock))
    dock.pick_status = QLabel(tr("Open the image and choose the control layer, then pick pairs."))
    dock.pick_status.setObjectName("ResectPickStatus")
    dock.pick_status.setWordWrap(True)
    lv.addWidget(dock.pick_status)
    split.addWidget(left)

    right = QSplitter(Qt.Orientation.Vertical)
    pairs_box = QWidget()
    pv = QVBoxLayout(pairs_box)
    pv.setContentsMargins(0, 0, 0, 0)
    link = QHBoxLayout()
    link.addWidget(QLabel(tr("Control point")))
    dock.id_combo = QComboBox()
    dock.id_combo.setObjectName("ResectIdCombo")
    dock.id_combo.setToolTip(tr("Link the image point just clicked to this control point"))
    link.addWidget(dock.id_combo, 1)
    dock.link_button = QPushButton(tr("Link"))
    dock.link_button.setObjectName("ResectLink")
    dock.link_button.setToolTip(dock.link_action.text())
    link.addWidget(dock.link_button)
    pv.addLayout(link)
    dock.table = QTableView()
    dock.table.setObjectName("ResectPairTable")
    dock.table.setModel(model)
    dock.table.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
    dock.table.setSelectionMode(QAbstractItemView.SelectionMode.ExtendedSelection)
    dock.table.setItemDelegateForColumn(COL["use"], RoleDelegate(dock.table))
    dock.table.verticalHeader().setVisible(False)
    dock.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
    dock.table.horizontalHeader().setStretchLastSection(True)
    pv.addWidget(dock.table, 1)
    right.addWidget(pairs_box)

    dock.tabs = QTabWidget()
    dock.tabs.setObjectName("ResectTabs")
    dock.result = ResultWidget()
    dock.inputs = InputsWidget()
    scroll = FormScrollArea()
    scroll.setObjectName("ResectInputsPage")
    scroll.setWidgetResizable(True)
    scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
    scroll.setWidget(dock.inputs)
    dock.inputs_page = scroll
    dock.tabs.addTab(scroll, tr("Inputs"))
    dock.tabs.addTab(dock.result, tr("Result"))
    dock.tabs.addTab(dock.result.report_page, tr("Report"))
    right.addWidget(dock.tabs)
    right.setStretchFactor(0, 1)
    right.setStretchFactor(1, 1)
    dock.right_splitter = right
    split.addWidget(right)
    split.setStretchFactor(0, 3)
    split.setStretchFactor(1, 2)
    layout.addWidget(split, 1)
    dock.setWidget(main)
