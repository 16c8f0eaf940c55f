"""The result panel: the six elements ± σ, σ0, the flagged points, the warnings, the outputs.

It only displays what the core's report dict (core.report.to_dict) holds, in the order the
view model (:mod:`.outcome_view`) sorts it.  The six elements stay at the top, sized to show
all six rows and their values whole whatever the font (a wrapped message above them could
not be counted into the window's minimum height, so none is there); everything below them
(the status, the robust solve's offer, σ0, the flagged points, the warnings — collapsible —
the metadata written and the buttons) scrolls, so no window size hides a row.
"""

from __future__ import annotations

import html

from qgis.PyQt.QtCore import QEvent, Qt, pyqtSignal
from qgis.PyQt.QtGui import QFontDatabase
from qgis.PyQt.QtWidgets import (
    QAbstractItemView,
    QApplication,
    QFrame,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPlainTextEdit,
    QPushButton,
    QScrollArea,
    QSizePolicy,
    QTableWidget,
    QTableWidgetItem,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from .compat import flag_int
from .i18n import core_text, tr
from .outcome_view import AFFECTED, OUTLIER, PROPOSED, REMOVED, SUSPECT, flagged_points, sorted_warnings

_ANGLE_SYMBOL = {"phi": "φ", "omega": "ω", "kappa": "κ"}
_ANGLE_FMT = {"deg": ".6f", "gon": ".6f", "rad": ".8f"}
RIGHT = flag_int(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)


class ElementsTable(QTableWidget):
    """The six elements: always as tall as its six rows and its header (never an inner scroll)."""

    def __init__(self, parent=None):
        super().__init__(6, 3, parent)
        self.setVerticalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Fixed)

    def _full_height(self):
        rows = sum(max(self.verticalHeader().sectionSizeHint(r), self.sizeHintForRow(r))
                   for r in range(self.rowCount()))
        return rows + self.horizontalHeader().sizeHint().height() + 2 * self.frameWidth()

    def _full_width(self):
        """The width that shows every value whole (the window gives the tab at least that)."""
        header = self.horizontalHeader()
        columns = sum(max(header.sectionSizeHint(c), self.sizeHintForColumn(c))
                      for c in range(self.columnCount()))
        return self.verticalHeader().sizeHint().width() + columns + 2 * self.frameWidth()

    def sizeHint(self):
        hint = super().sizeHint()
        hint.setHeight(self._full_height())
        hint.setWidth(max(hint.width(), self._full_width()))
        return hint

    def minimumSizeHint(self):
        hint = super().minimumSizeHint()
        hint.setHeight(self._full_height())
        hint.setWidth(self._full_width())
        return hint

    def changeEvent(self, event):
        super().changeEvent(event)
        if event.type() in (QEvent.Type.FontChange, QEvent.Type.StyleChange):
            self.updateGeometry()


class CollapsibleSection(QWidget):
    """A header button (▸/▾ title) that shows or hides its content."""

    def __init__(self, title="", name="", parent=None):
        super().__init__(parent)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.setSpacing(2)
        self.toggle = QToolButton()
        self.toggle.setObjectName(f"{name}Toggle")
        self.toggle.setCheckable(True)
        self.toggle.setChecked(True)
        self.toggle.setToolButtonStyle(Qt.ToolButtonStyle.ToolButtonTextBesideIcon)
        self.toggle.setArrowType(Qt.ArrowType.DownArrow)
        self.toggle.setAutoRaise(True)
        self.toggle.setText(title)
        layout.addWidget(self.toggle)
        self.content = QLabel()
        self.content.setObjectName(name)
        self.content.setWordWrap(True)
        self.content.setTextFormat(Qt.TextFormat.RichText)
        self.content.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        layout.addWidget(self.content)
        self.toggle.toggled.connect(self.set_expanded)

    def set_expanded(self, on):
        self.toggle.setChecked(bool(on))
        self.toggle.setArrowType(Qt.ArrowType.DownArrow if on else Qt.ArrowType.RightArrow)
        self.content.setVisible(bool(on))

    def is_expanded(self) -> bool:
        return self.toggle.isChecked()


class ResultWidget(QWidget):
    copy_requested = pyqtSignal()
    save_json_requested = pyqtSignal()
    write_metadata_requested = pyqtSignal()
    accept_offer_requested = pyqtSignal()

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("ResectResult")
        outer = QVBoxLayout(self)
        outer.setContentsMargins(4, 4, 4, 4)
        self.status = QLabel()
        self.status.setObjectName("ResectStatus")
        self.status.setWordWrap(True)
        self.status.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)

        # the robust solve's offer: the pose without the culprits, one click to keep them out
        self.offer = QFrame()
        self.offer.setObjectName("ResectOffer")
        self.offer.setFrameShape(QFrame.Shape.StyledPanel)
        self.offer.setStyleSheet("#ResectOffer { background: #fff4d6; border: 1px solid #d9a400; }")
        ov = QHBoxLayout(self.offer)
        ov.setContentsMargins(6, 4, 6, 4)
        self.offer_text = QLabel()
        self.offer_text.setObjectName("ResectOfferText")
        self.offer_text.setWordWrap(True)
        ov.addWidget(self.offer_text, 1)
        self.offer_button = QPushButton(tr("Keep them out"))
        self.offer_button.setObjectName("ResectAcceptOffer")
        ov.addWidget(self.offer_button)
        self.offer.hide()

        self.elements = ElementsTable()
        self.elements.setObjectName("ResectElements")
        self.elements.setHorizontalHeaderLabels([tr("value"), tr("σ"), tr("unit")])
        self.elements.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        header = self.elements.horizontalHeader()
        header.setSectionResizeMode(0, QHeaderView.ResizeMode.ResizeToContents)
        header.setSectionResizeMode(1, QHeaderView.ResizeMode.ResizeToContents)
        header.setSectionResizeMode(2, QHeaderView.ResizeMode.Stretch)
        self.elements.verticalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        self.elements.setVerticalHeaderLabels(["Xs", "Ys", "Zs", "φ", "ω", "κ"])
        outer.addWidget(self.elements)

        # below the elements: everything else, scrolled
        self.scroll = QScrollArea()
        self.scroll.setObjectName("ResectResultScroll")
        self.scroll.setWidgetResizable(True)
        self.scroll.setFrameShape(QFrame.Shape.NoFrame)
        self.scroll.setMinimumHeight(72)
        page = QWidget()
        page.setObjectName("ResectResultPage")
        layout = QVBoxLayout(page)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.status)
        layout.addWidget(self.offer)
        self.sigma0 = QLabel()
        self.sigma0.setObjectName("ResectSigma0")
        self.sigma0.setWordWrap(True)
        layout.addWidget(self.sigma0)
        self.flagged = QLabel()
        self.flagged.setObjectName("ResectFlagged")
        self.flagged.setWordWrap(True)
        self.flagged.setTextFormat(Qt.TextFormat.RichText)
        layout.addWidget(self.flagged)
        self.warnings_section = CollapsibleSection(tr("Warnings"), "ResectWarnings")
        self.warnings = self.warnings_section.content
        layout.addWidget(self.warnings_section)

        self.metadata_panel = QGroupBox(tr("Metadata written"))
        self.metadata_panel.setObjectName("ResectMetadataPanel")
        mv = QVBoxLayout(self.metadata_panel)
        self.metadata_text = QLabel()
        self.metadata_text.setObjectName("ResectMetadataText")
        self.metadata_text.setWordWrap(True)
        self.metadata_text.setTextFormat(Qt.TextFormat.RichText)
        self.metadata_text.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        mv.addWidget(self.metadata_text)
        self.metadata_panel.hide()
        layout.addWidget(self.metadata_panel)

        buttons = QHBoxLayout()
        self.save_button = QPushButton(tr("Save report JSON…"))
        self.save_button.setObjectName("ResectSaveJson")
        self.metadata_button = QPushButton(tr("Write metadata"))
        self.metadata_button.setObjectName("ResectWriteMetadata")
        self.metadata_button.setToolTip(tr("Write the orientation into the image's metadata "
                                           "(the pixels are never touched)"))
        for b in (self.save_button, self.metadata_button):
            buttons.addWidget(b)
        layout.addLayout(buttons)
        layout.addStretch(1)
        self.scroll.setWidget(page)
        outer.addWidget(self.scroll, 1)

        # the text report: a page of its own (the dock shows it as a tab beside this one)
        self.report_page = QWidget()
        self.report_page.setObjectName("ResectReportPage")
        rp = QVBoxLayout(self.report_page)
        rp.setContentsMargins(4, 4, 4, 4)
        self.report = QPlainTextEdit()
        self.report.setObjectName("ResectReportText")
        self.report.setReadOnly(True)
        self.report.setLineWrapMode(QPlainTextEdit.LineWrapMode.NoWrap)
        self.report.setFont(QFontDatabase.systemFont(QFontDatabase.SystemFont.FixedFont))
        rp.addWidget(self.report, 1)
        self.copy_button = QPushButton(tr("Copy report"))
        self.copy_button.setObjectName("ResectCopyReport")
        rp.addWidget(self.copy_button)

        self.copy_button.clicked.connect(self.copy_requested)
        self.save_button.clicked.connect(self.save_json_requested)
        self.metadata_button.clicked.connect(self.write_metadata_requested)
        self.offer_button.clicked.connect(self.accept_offer_requested)
        self._report = None
        self._text = ""
        self.clear(tr("Pick at least 3 pairs: a point on the image, then its control point on the map."))

    # -- display --------------------------------------------------------------------
    def clear(self, message="", error=False):
        self._report = None
        self._text = ""
        self._set_elements(None)
        self.sigma0.setText("")
        self.flagged.setText("")
        self.flagged.hide()
        self.warnings.setText("")
        self.warnings_section.hide()
        self.report.setPlainText("")
        self.set_offer(None)
        self.set_status(message, error)
        self._enable_outputs(False)

    def set_status(self, message, error=False):
        self.status.setText(message)
        self.status.setStyleSheet("color: #b00020; font-weight: bold;" if error else "")
        self.status.setProperty("error", bool(error))

    def is_error(self) -> bool:
        return bool(self.status.property("error"))

    def set_offer(self, ids=None, disagreement_px=()):
        """The robust solve's offer (no ids: none): the question and the button that accepts it."""
        ids = tuple(ids or ())
        self.offer_text.setText(offer_text(ids, disagreement_px) if ids else "")
        self.offer_button.setText(offer_button_text(len(ids)))
        self.offer.setVisible(bool(ids))

    def offer_shown(self) -> bool:
        return not self.offer.isHidden()

    def _enable_outputs(self, on):
        for b in (self.copy_button, self.save_button, self.metadata_button):
            b.setEnabled(bool(on))

    def _set_elements(self, report):
        if report is None:
            self.elements.setVerticalHeaderLabels(["Xs", "Ys", "Zs", "φ", "ω", "κ"])
            rows = [("—", "—", "m")] * 3 + [("—", "—", "")] * 3
        else:
            pos, pstd = report["position"], report["position_std"]
            angles, astd = report["angles"], report["angles_std"]
            unit = angles["unit"]
            names = report["parameters"][3:]
            rows = [(f"{pos[k]:.4f}", _num(pstd[k], ".4f"), "m") for k in range(3)]
            afmt = _ANGLE_FMT[unit]
            rows += [(format(angles[n], afmt), _num(astd.get(n), afmt), unit) for n in names]
            labels = ["Xs", "Ys", "Zs"] + [_ANGLE_SYMBOL.get(n, n) for n in names]
            self.elements.setVerticalHeaderLabels(labels)
        for r, row in enumerate(rows):
            for c, value in enumerate(row):
                item = QTableWidgetItem(value)
                if c < 2:
                    item.setTextAlignment(RIGHT)
                self.elements.setItem(r, c, item)
        self.elements.updateGeometry()

    def set_report(self, report: dict, text: str, seconds: float = 0.0, preview: bool = False):
        """Show a solve's report; ``preview``: the robust solve's pose offered, not the pairs' own
        (nothing can be saved or written from it until it is accepted)."""
        self._report, self._text = (None, "") if preview else (report, text)
        self._set_elements(report)
        angles = report["angles"]
        s0 = report.get("sigma0")
        s0px = report.get("sigma0_px")
        conv = angles["convention"]
        frame = report.get("frame") or "cartesian"
        self.sigma0.setText(
            tr("σ0 = {0} mm{1} · {2} of {3} points used · {4}, {5} iterations · angles {6} · frame {7}")
            .format(
                _num(s0, ".5f"), f" ({s0px:.3f} px)" if s0px else "", report["n_used"], report["n_points"],
                report["method"], report["iterations"], conv, frame))
        self.flagged.setText(flagged_text(flagged_points(report)))
        self.flagged.setVisible(bool(self.flagged.text()))
        warnings = sorted_warnings(report)
        self.warnings_section.show()
        self.warnings_section.toggle.setText(tr("Warnings ({0})").format(len(warnings)) if warnings
                                             else tr("No warnings."))
        self.warnings_section.toggle.setEnabled(bool(warnings))
        items = []
        for w in warnings:
            where = tr("point {0}: ").format(w["point"]) if w.get("point") else ""
            items.append(f"<li><b>{_esc(w['code'])}</b> {_esc(where)}{_esc(core_text(w['message']))}</li>")
        self.warnings.setText("<ul style='margin:0'>" + "".join(items) + "</ul>" if items else "")
        self.warnings.setVisible(bool(items) and self.warnings_section.is_expanded())
        self.report.setPlainText(text)
        if not preview:
            msg = tr("Solved in {0:.1f} ms.").format(seconds * 1000) if seconds else tr("Solved.")
            if not report.get("converged", True):
                msg = tr("Not converged.")
            self.set_status(msg)
        self._enable_outputs(not preview)

    def show_metadata(self, html_text):
        """The panel saying what the last metadata write wrote where."""
        self.metadata_text.setText(html_text)
        self.metadata_panel.setVisible(bool(html_text))

    def current_report(self):
        return self._report

    def current_text(self):
        return self._text

    def copy_to_clipboard(self):
        if self._text:
            QApplication.clipboard().setText(self._text)


def _px(value) -> str:
    return f"{value:.0f}" if value >= 10 else f"{value:.1f}"


def join_ids(ids) -> str:
    """'2', '2 and 7', '2, 5 and 7'."""
    ids = [str(i) for i in ids]
    if len(ids) <= 1:
        return "".join(ids)
    return tr("{0} and {1}").format(", ".join(ids[:-1]), ids[-1])


def offer_text(ids, disagreement_px) -> str:
    """The robust solve's offer as a question: the points left out and how far they disagree."""
    if len(ids) == 1:
        return tr("Pose found with point {0} left out (it disagrees by {1} px); keep it out?").format(
            ids[0], _px(disagreement_px[0]))
    low, high = _px(min(disagreement_px)), _px(max(disagreement_px))
    return tr("Pose found with points {0} left out (they disagree by {1} px); keep them out?").format(
        join_ids(ids), low if low == high else f"{low}–{high}")


def offer_button_text(n) -> str:
    return tr("Keep it out") if n == 1 else tr("Keep them out")


def flagged_text(rows) -> str:
    """The flagged points, blunder first: a sentence per flag (rich text), or ''."""
    if not rows:
        return ""
    parts = []
    by_flag = {}
    for r in rows:
        by_flag.setdefault(r["flag"], []).append(r)
    for r in by_flag.get(SUSPECT, []):
        test = ""
        if r["statistic"] is not None and r["critical"] is not None:
            test = f" ({r['symbol']} = {r['statistic']:.2f} > {r['critical']:.2f})"
        parts.append(tr("Point {0} is the suspected gross error{1}: check its id, its image point and its "
                        "ground coordinates.").format(f"<b>{_esc(r['id'])}</b>", test))
    for flag, text in ((REMOVED, tr("Removed by data snooping: {0}.")),
                       (OUTLIER, tr("Left out by the robust solve: {0}.")),
                       (PROPOSED, tr("The robust solve disagrees with: {0}.")),
                       (AFFECTED, tr("Above the critical value only because of the suspect (not flagged): "
                                     "{0}."))):
        ids = [_esc(r["id"]) for r in by_flag.get(flag, [])]
        if ids:
            parts.append(text.format(", ".join(f"<b>{i}</b>" if flag != AFFECTED else i for i in ids)))
    return "<br>".join(parts)


def _num(value, fmt):
    return "—" if value is None else format(value, fmt)


def _esc(text):
    return html.escape(str(text), quote=False)
