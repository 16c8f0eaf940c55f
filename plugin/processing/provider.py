"""The ``resect`` Processing provider: space resection, and the solved pose put to use (projection,
monoplotting, footprint, orthophoto), in the toolbox, the model designer and qgis_process."""

from __future__ import annotations

import os

from qgis.core import QgsProcessingProvider
from qgis.PyQt.QtCore import QCoreApplication
from qgis.PyQt.QtGui import QIcon

from ...core import __version__
from ..resources import ICON
from .export_algorithm import ExportOrientationsAlgorithm
from .footprint_algorithm import FootprintAlgorithm
from .metadata_algorithm import WriteMetadataAlgorithm
from .monoplot_algorithm import MonoplotAlgorithm
from .ortho_algorithm import OrthoAlgorithm
from .project_algorithm import ProjectAlgorithm
from .resection_algorithm import ResectionAlgorithm


class ResectProvider(QgsProcessingProvider):
    """Holds the algorithms; registered by ResectPlugin.initProcessing()."""

    def loadAlgorithms(self):
        for alg in (ResectionAlgorithm(), WriteMetadataAlgorithm(), ExportOrientationsAlgorithm(),
                    ProjectAlgorithm(), MonoplotAlgorithm(), FootprintAlgorithm(), OrthoAlgorithm()):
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
