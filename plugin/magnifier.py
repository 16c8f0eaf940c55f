"""The magnifier: a small window with the image around the cursor, several times the canvas's
zoom, for picking a point to a fraction of a pixel.

It renders the image layer itself (a :class:`QgsMapRendererSequentialJob` of its own small
extent), so it shows the image's own pixels however far the canvas is zoomed out — not an
enlarged screenshot — with a crosshair on the cursor's exact point, its (col, row), and the
pairs' image points nearby.  The mouse wheel over it changes the factor.  It draws; it picks
nothing (clicks stay on the canvas).
"""

from __future__ import annotations

from typing import Optional

from qgis.core import QgsMapRendererSequentialJob, QgsMapSettings, QgsPointXY, QgsRectangle
from qgis.PyQt.QtCore import QPointF, QSize, Qt, QTimer
from qgis.PyQt.QtGui import QColor, QImage, QPainter, QPen
from qgis.PyQt.QtWidgets import QWidget

from .i18n import tr


class Magnifier(QWidget):
    """``canvas`` is the :class:`~.image_canvas.ImageCanvas`; ``pairs()`` gives the pairs'
    (map point, label) to draw."""

    SIDE = 200  # pixels of the window's square
    FACTORS = (2, 4, 8, 16, 32)
    DELAY_MS = 10  # mouse moves gathered into one render

    def __init__(self, canvas, pairs=None, parent=None):
        super().__init__(parent, Qt.WindowType.Tool)
        self.setObjectName("ResectMagnifier")
        self.setWindowTitle(tr("Resect — magnifier"))
        self.setFixedSize(QSize(self.SIDE, self.SIDE))
        self._canvas = canvas
        self._pairs = pairs or (lambda: [])
        self.factor = 8
        self.centre: Optional[QgsPointXY] = None  # the map point under the cursor
        self.image = QImage()
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(self.DELAY_MS)
        self._timer.timeout.connect(self.render_now)

    def follow(self, map_point):
        """The cursor moved to ``map_point`` on the image canvas."""
        self.centre = QgsPointXY(map_point)
        if self.isVisible():
            self._timer.start()

    def map_units_per_pixel(self) -> float:
        return self._canvas.mapUnitsPerPixel() / self.factor

    def extent(self) -> Optional[QgsRectangle]:
        if self.centre is None:
            return None
        half = 0.5 * self.SIDE * self.map_units_per_pixel()
        c = self.centre
        return QgsRectangle(c.x() - half, c.y() - half, c.x() + half, c.y() + half)

    def render_now(self):
        """Render the image around the centre (synchronously: a few milliseconds for 200 × 200)."""
        self._timer.stop()
        layer = self._canvas.image_layer()
        extent = self.extent()
        if layer is None or extent is None:
            self.image = QImage()
            self.update()
            return
        settings = QgsMapSettings()
        settings.setLayers([layer])
        settings.setDestinationCrs(self._canvas.mapSettings().destinationCrs())
        settings.setOutputSize(QSize(self.SIDE, self.SIDE))
        settings.setExtent(extent)
        settings.setBackgroundColor(QColor(40, 40, 40))
        job = QgsMapRendererSequentialJob(settings)
        job.start()
        job.waitForFinished()
        self.image = job.renderedImage()
        self.update()

    def to_screen(self, map_point) -> QPointF:
        extent = self.extent()
        mupp = self.map_units_per_pixel()
        return QPointF((map_point.x() - extent.xMinimum()) / mupp, (extent.yMaximum() - map_point.y()) / mupp)

    def set_factor(self, factor):
        self.factor = min(max(int(factor), self.FACTORS[0]), self.FACTORS[-1])
        self.render_now()

    def wheelEvent(self, event):  # noqa: N802 - Qt's name
        k = self.FACTORS.index(self.factor) if self.factor in self.FACTORS else 2
        k += 1 if event.angleDelta().y() > 0 else -1
        self.set_factor(self.FACTORS[max(0, min(k, len(self.FACTORS) - 1))])

    def paintEvent(self, event):  # noqa: N802 - Qt's name
        painter = QPainter(self)
        try:
            painter.fillRect(self.rect(), QColor(40, 40, 40))
            if not self.image.isNull():
                painter.drawImage(0, 0, self.image)
            if self.centre is not None:
                for point, label in self._pairs():
                    p = self.to_screen(point)
                    if self.rect().contains(p.toPoint()):
                        painter.setPen(QPen(QColor(220, 20, 60), 1))
                        painter.drawLine(QPointF(p.x() - 6, p.y()), QPointF(p.x() + 6, p.y()))
                        painter.drawLine(QPointF(p.x(), p.y() - 6), QPointF(p.x(), p.y() + 6))
                        painter.drawText(QPointF(p.x() + 5, p.y() - 5), label)
                mid = self.SIDE / 2
                for colour, width in ((QColor(0, 0, 0, 160), 3), (QColor(255, 230, 0), 1)):
                    painter.setPen(QPen(colour, width))
                    painter.drawLine(QPointF(mid - 14, mid), QPointF(mid - 3, mid))
                    painter.drawLine(QPointF(mid + 3, mid), QPointF(mid + 14, mid))
                    painter.drawLine(QPointF(mid, mid - 14), QPointF(mid, mid - 3))
                    painter.drawLine(QPointF(mid, mid + 3), QPointF(mid, mid + 14))
                col, row = self._canvas.to_pixel(self.centre)
                painter.setPen(QPen(QColor(255, 255, 255)))
                text = tr("×{0}  col {1:.2f}, row {2:.2f}").format(self.factor, col, row)
                painter.drawText(6, self.SIDE - 8, text)
        finally:
            painter.end()
