"""The inputs: the image, the control layer (id and Z fields, CRS), the camera, the options.

The camera is typed in (or loaded from a camera JSON, or pre-filled from EXIF, or
remembered for this image); :meth:`InputsWidget.camera` turns it into the core's Camera
and lets the core's own validation find a bad value, which it names by the label the analyst
sees ("f (mm)", not the core's key) and highlights in the form.  The camera's fields are laid
out as they belong together: f; x0, y0; the pixel size; k1, k2, k3; p1, p2.
"""

from __future__ import annotations

import math

from qgis.gui import QgsFieldComboBox, QgsMapLayerComboBox
from qgis.PyQt.QtCore import QSize, Qt, pyqtSignal
from qgis.PyQt.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFormLayout,
    QGridLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPushButton,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from ..core import Camera, ResectError
from .compat import NUMERIC_FIELD_FILTER, POINT_LAYER_FILTER, RASTER_LAYER_FILTER
from .i18n import core_text, tr
from .outcome_view import MAX_EXAGGERATION

CAMERA_FIELDS = ("focal_length", "x0", "y0", "px", "py", "k1", "k2", "k3", "p1", "p2")
# the form's rows: the fields that belong together side by side
CAMERA_ROWS = (("focal_length",), ("x0", "y0"), ("px", "py"), ("k1", "k2", "k3"), ("p1", "p2"))
# the core's field names (ResectError.field) → the form's fields
CORE_FIELDS = {"focal_length": ("focal_length",), "principal_point": ("x0", "y0"), "pixel_size": ("px", "py"),
               **{f"distortion.{k}": (k,) for k in ("k1", "k2", "k3", "p1", "p2")},
               **{k: (k,) for k in CAMERA_FIELDS}}
METHODS = ("auto", "pyramid", "collinearity")
CONVENTIONS = ("pok", "opk")
UNITS = ("deg", "rad", "gon")
FRAMES = ("auto", "cartesian", "local", "grid")
SNOOP_MODES = ("flag", "iterate", "off")
INVALID_STYLE = "QLineEdit { border: 2px solid #d0021b; background: #fff0f0; }"


def camera_labels() -> dict:
    """The labels the form shows, by field."""
    return {"focal_length": tr("f (mm)"), "x0": tr("x0 (mm)"), "y0": tr("y0 (mm)"), "px": tr("px (mm)"),
            "py": tr("py (mm)"), "k1": "k1", "k2": "k2", "k3": "k3", "p1": "p1", "p2": "p2"}


def camera_tooltips() -> dict:
    return {"focal_length": tr("Focal length (principal distance) in mm"),
            "x0": tr("Principal point x in mm, from the image centre (x right)"),
            "y0": tr("Principal point y in mm, from the image centre (y up)"),
            "px": tr("Pixel size along the image's x axis (columns), mm"),
            "py": tr("Pixel size along the image's y axis (rows), mm"),
            "k1": tr("Radial distortion k1, k2, k3 (Brown)"),
            "p1": tr("Decentring distortion p1, p2 (Brown)")}


def _core_reason(message: str, field: str, source: str = "camera") -> str:
    """The core's camera message without its prefix and its key: what is wrong, for the label
    (in the plugin's language: the translated sentence's colon is full-width)."""
    text = core_text(message)
    for prefix in dict.fromkeys(("camera: ", f"{source}: ", f"{source}：", f"field '{field}' ", f"{field} ")):
        if text.startswith(prefix):
            text = text[len(prefix):]
    return text


class ElidedLabel(QLabel):
    """A one-line label that shortens its text in the middle to the width it gets (a long path
    never widens the form); the whole text is its tooltip."""

    def __init__(self, text="", parent=None):
        super().__init__(parent)
        self._full = ""
        self.set_full_text(text)

    def set_full_text(self, text, tooltip=None):
        self._full = text or ""
        self.setToolTip(self._full if tooltip is None else tooltip)
        self._elide()

    def full_text(self) -> str:
        return self._full

    def _elide(self):
        width = max(self.contentsRect().width(), 40)
        super().setText(self.fontMetrics().elidedText(self._full, Qt.TextElideMode.ElideMiddle, width))

    def resizeEvent(self, event):
        super().resizeEvent(event)
        self._elide()

    def sizeHint(self):
        return QSize(self.fontMetrics().horizontalAdvance(self._full) + 8, super().sizeHint().height())

    def minimumSizeHint(self):
        return QSize(40, super().minimumSizeHint().height())


def _number_edit(placeholder="", name=""):
    edit = QLineEdit()
    edit.setPlaceholderText(placeholder)
    edit.setObjectName(name)
    return edit


class InputsWidget(QWidget):
    changed = pyqtSignal()  # anything that changes the solution
    camera_edited = pyqtSignal()  # the user typed into the camera fields
    image_layer_chosen = pyqtSignal(object)
    open_image_requested = pyqtSignal()
    load_camera_requested = pyqtSignal()
    save_camera_requested = pyqtSignal()
    control_changed = pyqtSignal()

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("ResectInputs")
        self._quiet = 0
        layout = QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)

        # image
        box = QGroupBox(tr("Image"))
        form = QFormLayout(box)
        row = QHBoxLayout()
        self.image_layer = QgsMapLayerComboBox()
        self.image_layer.setObjectName("ResectImageLayer")
        self.image_layer.setFilters(RASTER_LAYER_FILTER)
        self.image_layer.setAllowEmptyLayer(True)
        self.image_layer.setLayer(None)
        self.open_image = QPushButton(tr("Open…"))
        self.open_image.setObjectName("ResectOpenImage")
        row.addWidget(self.image_layer, 1)
        row.addWidget(self.open_image)
        form.addRow(tr("Raster layer"), row)
        self.image_path = ElidedLabel(tr("(no image)"))
        self.image_path.setObjectName("ResectImagePath")
        form.addRow(tr("File"), self.image_path)
        layout.addWidget(box)

        # control
        box = QGroupBox(tr("Ground control"))
        form = QFormLayout(box)
        self.control_layer = QgsMapLayerComboBox()
        self.control_layer.setObjectName("ResectControlLayer")
        self.control_layer.setFilters(POINT_LAYER_FILTER)
        self.control_layer.setAllowEmptyLayer(True)
        self.control_layer.setLayer(None)
        form.addRow(tr("Point layer"), self.control_layer)
        self.id_field = QgsFieldComboBox()
        self.id_field.setObjectName("ResectIdField")
        self.id_field.setAllowEmptyFieldName(True)
        form.addRow(tr("Id field"), self.id_field)
        self.z_field = QgsFieldComboBox()
        self.z_field.setObjectName("ResectZField")
        self.z_field.setFilters(NUMERIC_FIELD_FILTER)
        self.z_field.setAllowEmptyFieldName(True)
        self.z_field.setToolTip(tr("Empty: the Z of the point geometry"))
        form.addRow(tr("Z field"), self.z_field)
        self.crs_label = QLabel("")
        self.crs_label.setObjectName("ResectCrs")
        self.crs_label.setWordWrap(True)
        form.addRow(tr("CRS"), self.crs_label)
        layout.addWidget(box)

        # camera
        box = QGroupBox(tr("Camera"))
        grid = QGridLayout(box)
        self.camera_edits = {}
        self.camera_label_widgets = {}
        labels = camera_labels()
        width = 2 * max(len(r) for r in CAMERA_ROWS)
        for r, names in enumerate(CAMERA_ROWS):
            for k, name in enumerate(names):
                placeholder = "0" if name not in ("focal_length", "px", "py") else ""
                edit = _number_edit(placeholder, f"ResectCamera_{name}")
                label = QLabel(labels[name])
                label.setBuddy(edit)
                tip = camera_tooltips().get(name)
                if tip:
                    label.setToolTip(tip)
                    edit.setToolTip(tip)
                self.camera_edits[name] = edit
                self.camera_label_widgets[name] = label
                grid.addWidget(label, r, 2 * k)
                grid.addWidget(edit, r, 2 * k + 1)
                edit.editingFinished.connect(self._camera_typed)
                edit.textEdited.connect(lambda _text, name=name: self.clear_highlight(name))
        for c in range(1, width, 2):
            grid.setColumnStretch(c, 1)
        n = len(CAMERA_ROWS)
        self.size_label = QLabel("")
        self.size_label.setObjectName("ResectImageSize")
        grid.addWidget(QLabel(tr("Image size")), n, 0)
        grid.addWidget(self.size_label, n, 1, 1, width - 1)
        self.camera_source = QLabel("")
        self.camera_source.setObjectName("ResectCameraSource")
        self.camera_source.setWordWrap(True)
        grid.addWidget(self.camera_source, n + 1, 0, 1, width)
        row = QHBoxLayout()
        self.load_camera = QPushButton(tr("Load JSON…"))
        self.load_camera.setObjectName("ResectLoadCamera")
        self.load_camera.setToolTip(tr("Load the camera from a camera JSON file"))
        self.save_camera = QPushButton(tr("Save JSON…"))
        self.save_camera.setObjectName("ResectSaveCamera")
        self.save_camera.setToolTip(tr("Save the camera as a camera JSON file"))
        row.addWidget(self.load_camera)
        row.addWidget(self.save_camera)
        grid.addLayout(row, n + 2, 0, 1, width)
        layout.addWidget(box)

        # options
        box = QGroupBox(tr("Solution"))
        form = QFormLayout(box)
        self.method = QComboBox()
        self.method.setObjectName("ResectMethod")
        for m, label in zip(METHODS, (tr("pyramid + collinearity adjustment"), tr("pyramid method only"),
                                      tr("collinearity adjustment only"))):
            self.method.addItem(label, m)
        form.addRow(tr("Method"), self.method)
        self.convention = QComboBox()
        self.convention.setObjectName("ResectConvention")
        self.convention.addItem(tr("φ-ω-κ (pok)"), "pok")
        self.convention.addItem(tr("ω-φ-κ (opk)"), "opk")
        form.addRow(tr("Angles"), self.convention)
        self.unit = QComboBox()
        self.unit.setObjectName("ResectUnit")
        for u, label in zip(UNITS, (tr("degrees"), tr("radians"), tr("gon"))):
            self.unit.addItem(label, u)
        form.addRow(tr("Angle unit"), self.unit)
        self.frame = QComboBox()
        self.frame.setObjectName("ResectFrame")
        for f, label in zip(FRAMES, (tr("automatic"), tr("cartesian (no CRS)"), tr("local ENU"),
                                     tr("map grid"))):
            self.frame.addItem(label, f)
        form.addRow(tr("Frame"), self.frame)
        self.robust = QCheckBox(tr("Robust solve (RANSAC)"))
        self.robust.setObjectName("ResectRobust")
        self.robust.setToolTip(tr("Always solve robustly: RANSAC leaves out the points that disagree. Off, "
                                  "the robust solve still runs when there is no consistent pose or the fit "
                                  "is poor, and its result is offered"))
        form.addRow(self.robust)
        self.snoop = QComboBox()
        self.snoop.setObjectName("ResectSnoop")
        for mode, label in zip(SNOOP_MODES, (tr("flag the suspect"), tr("remove suspects one by one"),
                                             tr("off"))):
            self.snoop.addItem(label, mode)
        self.snoop.setToolTip(tr("Data snooping after the adjustment: flag the point with the largest test "
                                 "statistic above the critical value, or remove it and solve again until "
                                 "none is left (at least 4 points kept)"))
        form.addRow(tr("Data snooping"), self.snoop)
        self.exaggeration = QSpinBox()
        self.exaggeration.setObjectName("ResectExaggeration")
        self.exaggeration.setRange(0, MAX_EXAGGERATION)
        self.exaggeration.setSpecialValueText(tr("automatic"))
        self.exaggeration.setToolTip(tr("How many times longer than they are the residual vectors are drawn"))
        form.addRow(tr("Residual vectors ×"), self.exaggeration)
        layout.addWidget(box)
        layout.addStretch(1)
        # long choices never widen the form: the combo boxes shrink to eight characters
        for combo in self.findChildren(QComboBox):
            combo.setSizeAdjustPolicy(QComboBox.SizeAdjustPolicy.AdjustToMinimumContentsLengthWithIcon)
            combo.setMinimumContentsLength(8)

        self.open_image.clicked.connect(self.open_image_requested)
        self.load_camera.clicked.connect(self.load_camera_requested)
        self.save_camera.clicked.connect(self.save_camera_requested)
        self.image_layer.layerChanged.connect(self._image_layer_changed)
        self.control_layer.layerChanged.connect(self._control_layer_changed)
        self.id_field.fieldChanged.connect(self._control_fields_changed)
        self.z_field.fieldChanged.connect(self._control_fields_changed)
        for combo in (self.method, self.convention, self.unit, self.frame, self.snoop):
            combo.currentIndexChanged.connect(self._emit_changed)
        self.robust.toggled.connect(self._emit_changed)
        self.exaggeration.valueChanged.connect(self._emit_changed)

    # -- signals ------------------------------------------------------------------------
    def _emit_changed(self, *args):
        if not self._quiet:
            self.changed.emit()

    def _camera_typed(self):
        if not self._quiet:
            self.camera_source.setText(tr("Camera: typed in"))
            self.camera_edited.emit()
            self.changed.emit()

    def _image_layer_changed(self, layer):
        if not self._quiet:
            self.image_layer_chosen.emit(layer)

    def _control_layer_changed(self, layer):
        self._quiet += 1
        try:
            self.id_field.setLayer(layer)
            self.z_field.setLayer(layer)
            self.id_field.setField(_guess_id_field(layer))
            self.z_field.setField(_guess_z_field(layer))
        finally:
            self._quiet -= 1
        self._update_crs_label()
        if not self._quiet:
            self.control_changed.emit()
            self.changed.emit()

    def _control_fields_changed(self, *args):
        if not self._quiet:
            self.control_changed.emit()
            self.changed.emit()

    def _update_crs_label(self):
        layer = self.control_layer.currentLayer()
        if layer is None:
            self.crs_label.setText("")
            return
        crs = layer.crs()
        self.crs_label.setText(f"{crs.authid()} {crs.description()}".strip() if crs.isValid()
                               else tr("none (cartesian coordinates)"))

    class _Quiet:
        def __init__(self, widget):
            self.widget = widget

        def __enter__(self):
            self.widget._quiet += 1

        def __exit__(self, *exc):
            self.widget._quiet -= 1
            return False

    def quiet(self):
        """``with inputs.quiet():`` set values without emitting ``changed``."""
        return self._Quiet(self)

    # -- the image ----------------------------------------------------------------------
    def show_image(self, path, size):
        self.image_path.set_full_text(path or tr("(no image)"), path or "")
        self.size_label.setText(f"{size[0]} × {size[1]} px" if size else "")

    # -- the control layer ----------------------------------------------------------------
    def set_control(self, layer, id_field=None, z_field=None):
        with self.quiet():
            self.control_layer.setLayer(layer)
            if layer is not None and id_field is not None:
                self.id_field.setField(id_field)
            if layer is not None and z_field is not None:
                self.z_field.setField(z_field)
        self._update_crs_label()

    def control(self):
        return self.control_layer.currentLayer(), self.id_field.currentField(), self.z_field.currentField()

    # -- the camera -----------------------------------------------------------------------
    def camera_values(self) -> dict:
        """The typed values, as numbers or None (empty/invalid)."""
        out = {}
        for name, edit in self.camera_edits.items():
            text = edit.text().strip().replace(",", ".")
            try:
                out[name] = float(text) if text else None
            except ValueError:
                out[name] = text  # the core names it
        return out

    def camera_dict(self, size) -> dict:
        """The camera JSON of the typed values (focal_length, principal_point, pixel_size,
        distortion); width and height from the image."""
        v = self.camera_values()
        data = {}
        if v["focal_length"] is not None:
            data["focal_length"] = v["focal_length"]
        data["principal_point"] = [v["x0"] or 0.0, v["y0"] or 0.0]
        if v["px"] is not None or v["py"] is not None:
            px = v["px"] if v["px"] is not None else v["py"]
            py = v["py"] if v["py"] is not None else px
            data["pixel_size"] = [px, py]
        if size:
            data["width"], data["height"] = int(size[0]), int(size[1])
        dist = {k: v[k] for k in ("k1", "k2", "k3", "p1", "p2") if v[k] not in (None, 0.0)}
        if dist:
            data["distortion"] = dist
        return data

    def camera(self, size) -> Camera:
        """The core's Camera of the typed values; a bad one raises ResectError naming the field by
        its label (``field``: the form's field)."""
        labels = camera_labels()
        for name, value in self.camera_values().items():
            if isinstance(value, str):
                raise ResectError(tr("{0}: not a number ({1})").format(labels[name], value), field=name)
        data = self.camera_dict(size)
        if "focal_length" not in data:
            raise ResectError(tr("{0}: enter the focal length").format(labels["focal_length"]),
                              field="focal_length")
        if "pixel_size" not in data:
            raise ResectError(tr("{0}: enter the pixel size").format(labels["px"]), field="px")
        source = tr("camera")
        try:
            return Camera.from_dict(data, source=source)
        except ResectError as exc:
            names = CORE_FIELDS.get(exc.field or "")
            if not names:
                raise
            label = ", ".join(labels[n] for n in names)
            raise ResectError(tr("{0}: {1}").format(label, _core_reason(str(exc), exc.field, source)),
                              field=names[0]) from None

    # -- field-level validation ---------------------------------------------------------
    def field_edits(self, field) -> list:
        """The edits of a field, by the form's name or the core's (``pixel_size`` → px, py)."""
        return [self.camera_edits[n] for n in CORE_FIELDS.get(field or "", ())]

    def highlight(self, field, message="") -> bool:
        """Mark the field's edits as invalid (message as tooltip); False if it is not the form's."""
        edits = self.field_edits(field)
        self.clear_highlight()
        for edit in edits:
            edit.setStyleSheet(INVALID_STYLE)
            edit.setToolTip(message)
            edit.setProperty("invalid", True)
        return bool(edits)

    def clear_highlight(self, field=None):
        edits = self.field_edits(field) if field else self.camera_edits.values()
        for edit in edits:
            if edit.property("invalid"):
                edit.setStyleSheet("")
                edit.setToolTip("")
                edit.setProperty("invalid", False)

    def highlighted(self) -> list:
        return [n for n, e in self.camera_edits.items() if e.property("invalid")]

    def set_camera(self, data: dict, source_text: str = ""):
        """Fill the fields from a camera JSON dict (principal point relative to the centre)."""
        data = dict(data or {})
        if data.get("principal_point_origin") == "top-left-y-down":
            data = Camera.from_dict(data).to_dict()
        pp = data.get("principal_point") or [None, None]
        ps = data.get("pixel_size")
        if isinstance(ps, (int, float)):
            ps = [ps, ps]
        ps = ps or [None, None]
        dist = data.get("distortion") or {}
        values = {"focal_length": data.get("focal_length"), "x0": pp[0], "y0": pp[1], "px": ps[0],
                  "py": ps[1], **{k: dist.get(k) for k in ("k1", "k2", "k3", "p1", "p2")}}
        with self.quiet():
            for name, edit in self.camera_edits.items():
                edit.setText(_fmt(values.get(name)))
        self.camera_source.setText(source_text)

    # -- options -------------------------------------------------------------------------
    def options(self) -> dict:
        return {"method": self.method.currentData(), "angles": self.convention.currentData(),
                "unit": self.unit.currentData(), "frame": self.frame.currentData(),
                "robust": self.robust.isChecked(), "snoop": self.snoop.currentData(),
                "exaggeration": int(self.exaggeration.value())}

    def set_options(self, options: dict):
        with self.quiet():
            for combo, key in ((self.method, "method"), (self.convention, "angles"), (self.unit, "unit"),
                               (self.frame, "frame"), (self.snoop, "snoop")):
                k = combo.findData(options.get(key))
                if k >= 0:
                    combo.setCurrentIndex(k)
            self.robust.setChecked(bool(options.get("robust", False)))
            try:
                factor = int(options.get("exaggeration", 0) or 0)
            except (TypeError, ValueError):
                factor = 0
            self.exaggeration.setValue(factor)  # noqa: QGS202 - a QSpinBox, not a raster block


def _fmt(value):
    if value is None:
        return ""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(v):
        return ""
    return repr(v) if v != 0 else "0"


def _guess_id_field(layer):
    if layer is None:
        return ""
    names = [f.name() for f in layer.fields()]
    for cand in ("pid", "id", "name", "point", "label", "gcp"):
        for n in names:
            if n.lower() == cand:
                return n
    return ""


def _guess_z_field(layer):
    if layer is None:
        return ""
    from qgis.core import QgsWkbTypes

    if QgsWkbTypes.hasZ(layer.wkbType()):
        return ""  # the geometry's Z
    for n in (f.name() for f in layer.fields()):
        if n.lower() in ("z", "h", "height", "elevation", "elev", "alt", "altitude"):
            return n
    return ""
