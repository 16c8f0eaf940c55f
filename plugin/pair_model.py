"""The pair table (a QAbstractTableModel): id, col, row, X, Y, Z, use, vx, vy, |v| px, w-test.

Edits made in the view go onto the undo stack as :class:`~.commands.ReplacePairCommand`;
the commands call :meth:`insert_pair` / :meth:`remove_pair` / :meth:`replace_pair` /
:meth:`set_pairs`, which change the list and emit ``pairs_changed`` (the dock saves the
project entry and re-solves on it).  Residuals and w-tests come from the solve's view
(:mod:`.outcome_view`): pixels with the core's signs, vx along the photo x axis (right), vy
along photo y (up).
"""

from __future__ import annotations

import math

from qgis.PyQt.QtCore import QAbstractTableModel, QModelIndex, Qt, pyqtSignal
from qgis.PyQt.QtGui import QBrush, QColor, QFont
from qgis.PyQt.QtWidgets import QComboBox, QStyledItemDelegate

from .commands import ReplacePairCommand
from .i18n import core_text, tr
from .outcome_view import AFFECTED, OUTLIER, PROPOSED, REMOVED, SUSPECT
from .pairs import CHECK, CONTROL, UNUSED

COLUMNS = ("id", "col", "row", "X", "Y", "Z", "use", "vx", "vy", "v", "w")
COL = {name: k for k, name in enumerate(COLUMNS)}
EDITABLE = ("id", "col", "row", "X", "Y", "Z", "use")
_DECIMALS = {"col": 2, "row": 2, "X": 3, "Y": 3, "Z": 3, "vx": 3, "vy": 3, "v": 3}


def role_labels():
    return {CONTROL: tr("yes"), UNUSED: tr("no"), CHECK: tr("check")}


def parse_role(text: str):
    """A use cell as typed ('yes', 'no', 'check', their translations, 1/0) → role or None."""
    key = str(text).strip().lower()
    for role, label in role_labels().items():
        if key == label.lower():
            return role
    return {"yes": CONTROL, "1": CONTROL, "control": CONTROL, "no": UNUSED, "0": UNUSED,
            "unused": UNUSED, "check": CHECK}.get(key)


class PairTableModel(QAbstractTableModel):
    pairs_changed = pyqtSignal()
    edit_rejected = pyqtSignal(str)

    def __init__(self, undo_stack, parent=None):
        super().__init__(parent)
        self._undo = undo_stack
        self._pairs = []
        self._residuals = {}  # key -> (vx, vy, |v|) px
        self._wtest = {}  # key -> outcome_view.PointTest
        self._next_key = 1
        # pid -> ControlFeature or None: an id typed into the table links that control point
        self.id_resolver = None

    # -- the list ---------------------------------------------------------------------
    def pairs(self):
        return list(self._pairs)

    def pair(self, key):
        for p in self._pairs:
            if p.key == key:
                return p
        return None

    def row_of(self, key) -> int:
        for k, p in enumerate(self._pairs):
            if p.key == key:
                return k
        return -1

    def pair_by_id(self, pid):
        for p in self._pairs:
            if p.pid == pid:
                return p
        return None

    def new_key(self) -> int:
        key = self._next_key
        self._next_key += 1
        return key

    def insert_pair(self, pair, index):
        index = max(0, min(index, len(self._pairs)))
        self.beginInsertRows(QModelIndex(), index, index)
        self._pairs.insert(index, pair)
        self._next_key = max(self._next_key, pair.key + 1)
        self.endInsertRows()
        self.pairs_changed.emit()

    def remove_pair(self, key):
        row = self.row_of(key)
        if row < 0:
            return None
        self.beginRemoveRows(QModelIndex(), row, row)
        pair = self._pairs.pop(row)
        self._residuals.pop(key, None)
        self._wtest.pop(key, None)
        self.endRemoveRows()
        self.pairs_changed.emit()
        return pair

    def replace_pair(self, pair):
        row = self.row_of(pair.key)
        if row < 0:
            return
        self._pairs[row] = pair
        self.dataChanged.emit(self.index(row, 0), self.index(row, len(COLUMNS) - 1))
        self.pairs_changed.emit()

    def set_pairs(self, pairs):
        self.beginResetModel()
        self._pairs = list(pairs)
        self._residuals.clear()
        self._wtest.clear()
        if self._pairs:
            self._next_key = max(self._next_key, max(p.key for p in self._pairs) + 1)
        self.endResetModel()
        self.pairs_changed.emit()

    # -- results ----------------------------------------------------------------------
    def set_results(self, residuals_px: dict, tests: dict = None):
        """``residuals_px``: key → (vx, vy, |v|) px; ``tests``: key → :class:`~.outcome_view.PointTest`."""
        self._residuals = dict(residuals_px)
        self._wtest = dict(tests or {})
        self._emit_results_changed()

    def clear_results(self):
        if self._residuals or self._wtest:
            self._residuals, self._wtest = {}, {}
            self._emit_results_changed()

    def residual(self, key):
        return self._residuals.get(key)

    def _emit_results_changed(self):
        if self._pairs:
            self.dataChanged.emit(self.index(0, COL["vx"]), self.index(len(self._pairs) - 1, COL["w"]))

    # -- Qt model API -----------------------------------------------------------------
    def rowCount(self, parent=QModelIndex()):  # noqa: B008 - Qt's signature
        return 0 if parent.isValid() else len(self._pairs)

    def columnCount(self, parent=QModelIndex()):  # noqa: B008
        return 0 if parent.isValid() else len(COLUMNS)

    def headerData(self, section, orientation, role=Qt.ItemDataRole.DisplayRole):
        if orientation != Qt.Orientation.Horizontal:
            return super().headerData(section, orientation, role)
        name = COLUMNS[section]
        if role == Qt.ItemDataRole.DisplayRole:
            return {"id": tr("id"), "col": tr("col"), "row": tr("row"), "use": tr("use"), "vx": tr("vx px"),
                    "vy": tr("vy px"), "v": tr("|v| px"), "w": tr("w / τ")}.get(name, name)
        if role == Qt.ItemDataRole.ToolTipRole:
            return {"id": tr("Control point id (edit to link another control point)"),
                    "col": tr("Image column in pixels (0 = left edge of the first pixel)"),
                    "row": tr("Image row in pixels (0 = top edge of the first pixel)"),
                    "X": tr("Ground X (easting) in the control layer's CRS"),
                    "Y": tr("Ground Y (northing) in the control layer's CRS"),
                    "Z": tr("Ground height"),
                    "use": tr("yes: control point; no: not used; check: check point (not adjusted)"),
                    "vx": tr("Residual observed − computed along the photo x axis (right), pixels"),
                    "vy": tr("Residual observed − computed along the photo y axis (up), pixels"),
                    "v": tr("Length of the residual vector, pixels"),
                    "w": tr("Data snooping: the point's test statistic (τ per point, or the larger |w| of "
                            "its coordinates); ⚠ marks the one suspect, the others above the critical value "
                            "are only affected by it"),
                    }.get(name)
        return None

    def flags(self, index):
        base = Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsSelectable
        if index.isValid() and COLUMNS[index.column()] in EDITABLE:
            base |= Qt.ItemFlag.ItemIsEditable
        return base

    def data(self, index, role=Qt.ItemDataRole.DisplayRole):
        if not index.isValid() or index.row() >= len(self._pairs):
            return None
        pair = self._pairs[index.row()]
        name = COLUMNS[index.column()]
        if role in (Qt.ItemDataRole.DisplayRole, Qt.ItemDataRole.EditRole):
            return self._value(pair, name, role == Qt.ItemDataRole.EditRole)
        if role == Qt.ItemDataRole.TextAlignmentRole and name not in ("id", "use"):
            return Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter
        if role == Qt.ItemDataRole.ForegroundRole:
            w = self._wtest.get(pair.key)
            if w and w.flagged and name in ("id", "w", "v"):
                return QBrush(QColor(200, 30, 30))
            if w and w.flag == AFFECTED and name == "w":
                return QBrush(QColor(150, 110, 20))
            if pair.role == UNUSED:
                return QBrush(QColor(140, 140, 140))
            if pair.role == CHECK:
                return QBrush(QColor(30, 90, 200))
        if role == Qt.ItemDataRole.FontRole and pair.role == CHECK:
            font = QFont()
            font.setItalic(True)
            return font
        if role == Qt.ItemDataRole.ToolTipRole:
            tip = _test_tip(self._wtest.get(pair.key))
            if tip:
                return tip
        if role == Qt.ItemDataRole.UserRole:
            return pair.key
        return None

    def _value(self, pair, name, edit):
        if name == "id":
            return pair.pid
        if name == "use":
            return role_labels()[pair.role]
        if name in ("col", "row", "X", "Y", "Z"):
            v = getattr(pair, name)
            return repr(v) if edit else _fmt(v, _DECIMALS[name])
        if name in ("vx", "vy", "v"):
            res = self._residuals.get(pair.key)
            if res is None:
                return None
            v = res[("vx", "vy", "v").index(name)]
            return repr(v) if edit else _fmt(v, _DECIMALS[name])
        if name == "w":
            return _test_text(self._wtest.get(pair.key))
        return None

    def setData(self, index, value, role=Qt.ItemDataRole.EditRole):
        if role != Qt.ItemDataRole.EditRole or not index.isValid():
            return False
        pair = self._pairs[index.row()]
        name = COLUMNS[index.column()]
        if name not in EDITABLE:
            return False
        try:
            new = self._edited(pair, name, value)
        except ValueError as exc:
            self.edit_rejected.emit(str(exc))
            return False
        if new == pair:
            return False
        text = tr("Edit {0} of pair {1}").format(name, pair.pid)
        self._undo.push(ReplacePairCommand(self, pair, new, text))
        return True

    def _edited(self, pair, name, value):
        text = str(value).strip()
        if name == "id":
            if not text:
                raise ValueError(tr("An id cannot be empty"))
            other = self.pair_by_id(text)
            if other is not None and other.key != pair.key:
                raise ValueError(tr("Point {0} is already paired").format(text))
            feature = self.id_resolver(text) if self.id_resolver is not None else None
            if feature is not None:
                return pair.with_(pid=text, X=feature.X, Y=feature.Y, Z=feature.Z, fid=feature.fid)
            return pair.with_(pid=text, fid=None)
        if name == "use":
            role = parse_role(text)
            if role is None:
                raise ValueError(tr("use must be yes, no or check, not {0!r}").format(text))
            return pair.with_(role=role)
        try:
            number = float(text.replace(",", ".")) if isinstance(value, str) else float(value)
        except (TypeError, ValueError):
            raise ValueError(tr("{0} must be a number, not {1!r}").format(name, text)) from None
        if not math.isfinite(number):
            raise ValueError(tr("{0} must be a finite number").format(name))
        return pair.with_(**{name: number})


def _test_text(test):
    """The test column: the statistic, and the flag the core's snooping gives the point."""
    if not test:
        return None
    number = "" if test.w is None else f"{test.w:.2f}"
    label = {SUSPECT: "⚠", AFFECTED: tr("(affected)"), OUTLIER: tr("⚠ left out"), REMOVED: tr("⚠ removed"),
             PROPOSED: tr("⚠ disagrees")}.get(test.flag, "")
    return f"{number} {label}".strip()


def _test_tip(test):
    """The test column's tooltip: what the flag means, the core's warning on the point, the test."""
    if test is None:
        return ""
    parts = []
    meaning = {SUSPECT: tr("The suspected gross error: the largest test statistic above the critical value"),
               AFFECTED: tr("Above the critical value only because another point's error spreads over the "
                            "residuals: not flagged"),
               OUTLIER: tr("Left out of the adjustment by the robust solve (RANSAC)"),
               REMOVED: tr("Removed by iterated data snooping"),
               PROPOSED: tr("The robust solve finds a consistent pose without this point")}.get(test.flag)
    if meaning:
        parts.append(meaning)
    if test.note:
        parts.append(core_text(test.note))
    elif test.critical and test.w is not None:
        parts.append(tr("{0} = {1:.2f}, critical value {2:.2f}").format(test.symbol, test.w, test.critical))
    return "\n".join(parts)


def _fmt(v, decimals):
    return "" if v is None or not math.isfinite(v) else f"{v:.{decimals}f}"


class RoleDelegate(QStyledItemDelegate):
    """The use column's editor: a combo box of yes / no / check."""

    def createEditor(self, parent, option, index):
        combo = QComboBox(parent)
        for role, label in role_labels().items():
            combo.addItem(label, role)
        return combo

    def setEditorData(self, editor, index):
        k = editor.findText(str(index.data(Qt.ItemDataRole.EditRole)))
        editor.setCurrentIndex(max(k, 0))

    def setModelData(self, editor, model, index):
        model.setData(index, editor.currentText(), Qt.ItemDataRole.EditRole)
