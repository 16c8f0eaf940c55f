"""The ``resect`` Processing provider: space resection in the toolbox, the model designer and qgis_process."""

from __future__ import annotations

import os

from qgis.core import QgsProcessingProvider
from qgis.PyQt.QtCore import QCoreApplication
from qgis.PyQt.QtGui import QIcon

from ...core import __version__
from ..resources import ICON
from .export_algorithm import ExportOrientationsAlgorithm
from .metadata_algorithm import WriteMetadataAlgorithm
from .resection_algorithm import ResectionAlgorithm


class ResectProvider(QgsProcessingProvider):
    """Holds the three algorithms; registered by ResectPlugin.initProcessing()."""

    def loadAlgorithms(self):
        for alg in (ResectionAlgorithm(), WriteMetadataAlgorithm(), ExportOrientationsAlgorithm()):
            self.addAlgorithm(alg)

    def id(self):
        return "resect"

    def name(self):
        return "Resect"

    def longName(self):
        return QCoreApplication.translate("Resect", "Resect — space resection {}").format(__version__)

    def versionInfo(self):
        return __version__

    def icon(self):
        return QIcon(ICON) if os.path.exists(ICON) else super().icon()

    def svgIconPath(self):
        return ICON if os.path.exists(ICON) else super().svgIconPath()
