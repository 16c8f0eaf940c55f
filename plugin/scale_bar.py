"""The residual scale bar under the image: a bar of fixed screen length and the residual it stands for."""

from __future__ import annotations

from qgis.PyQt.QtCore import QRectF, Qt
from qgis.PyQt.QtGui import QColor, QPainter, QPen
from qgis.PyQt.QtWidgets import QWidget

from .compat import flag_int
from .i18n import tr


class ResidualScaleBar(QWidget):
    """A bar of fixed screen length with the residual it stands for at the current zoom.

    The dock hands it the exaggeration and the residual the bar stands for
    (:func:`.outcome_view.bar_residual_px`); the widget only draws them.
    """

    BAR_PX = 60

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("ResectScaleBar")
        self.setMinimumHeight(22)
        self.setMinimumWidth(self.BAR_PX + 40)
        self.exaggeration = 0
        self.bar_value = None  # residual in image pixels the bar stands for
        self.note = None  # why there are no vectors, when there is a reason to say

    def set_scale(self, exaggeration, bar_value, note=None):
        self.exaggeration = exaggeration
        self.bar_value = bar_value
        self.note = note
        self.updateGeometry()
        self.update()

    def sizeHint(self):
        hint = super().sizeHint()
        hint.setWidth(self.BAR_PX + 16 + self.fontMetrics().horizontalAdvance(self.text()))
        return hint

    def text(self):
        if self.note:
            return self.note
        if not self.exaggeration or self.bar_value is None:
            return tr("No residual vectors")
        return tr("Residual vectors ×{0}: the bar is {1} px").format(
            self.exaggeration, f"{self.bar_value:.3g}")

    def paintEvent(self, event):
        painter = QPainter(self)
        try:
            painter.setRenderHint(QPainter.RenderHint.Antialiasing)
            h = self.height()
            if self.bar_value is not None:
                painter.setPen(QPen(QColor(0, 160, 255), 3))
                y = h // 2
                painter.drawLine(4, y, 4 + self.BAR_PX, y)
                painter.drawLine(4, y - 4, 4, y + 4)
                painter.drawLine(4 + self.BAR_PX, y - 4, 4 + self.BAR_PX, y + 4)
            painter.setPen(QPen(self.palette().windowText().color()))
            align = flag_int(Qt.AlignmentFlag.AlignVCenter | Qt.AlignmentFlag.AlignLeft)
            box = QRectF(self.BAR_PX + 12, 0, self.width() - self.BAR_PX - 12, h)
            painter.drawText(box, align, self.text())
        finally:
            painter.end()
