"""Processing algorithm ``resect:exportorientations``: many reports → one file (``resect export``).

The adapter over :func:`resect.core.metadata.export`.
"""

from __future__ import annotations

from qgis.core import (
    QgsProcessingParameterEnum,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterMultipleLayers,
)

from ...core import ResectError
from ...core.metadata import FORMATS, export
from .base import ResectAlgorithm, conventions_help, given, tr
from .compat import SOURCE_FILE
from .metadata_algorithm import check_report

METASHAPE_ANGLES = ("opk", "ypr")


class ExportOrientationsAlgorithm(ResectAlgorithm):
    REPORTS, FORMAT, ANGLES, OUTPUT = "REPORTS", "FORMAT", "ANGLES", "OUTPUT"
    ENUMS = {"FORMAT": FORMATS, "ANGLES": METASHAPE_ANGLES}

    def name(self):
        return "exportorientations"

    def displayName(self):
        return tr("Export exterior orientations")

    def tags(self):
        return tr("photogrammetry,exterior orientation,export,opendronemap,geo.txt,metashape,geopose,"
                  "stac").split(",")

    def shortHelpString(self):
        return tr(
            "Collects the exterior orientations of many Resect report JSON files (one per image, e.g. "
            "from a batch run of <i>Space resection from control points</i>) into one file, as "
            "<code>resect export</code> does. Formats: <b>geotxt</b> (OpenDroneMap's image geolocation "
            "file: X Y Z in the reports' CRS, Pix4D yaw/pitch/roll, accuracies), <b>metashape</b> "
            "(Agisoft Metashape reference CSV; angles opk = ω, φ, κ of R = Rx(ω)·Ry(φ)·Rz(κ) to the CRS "
            "grid, or ypr relative to East-North-Up), <b>geopose</b> (OGC GeoPose Basic-YPR, WGS 84), "
            "<b>stac</b> (STAC Items with the perspective-imagery extension; its rotation matrix is Rᵀ). "
            "All reports of a block must share one CRS; the image name is the report's <code>image</code> "
            "key, else the report file's name without .json.<br>"
        ) + conventions_help()

    def initAlgorithm(self, config=None):
        self.add(QgsProcessingParameterMultipleLayers(self.REPORTS, tr("Reports (JSON)"), SOURCE_FILE))
        self.add(QgsProcessingParameterEnum(self.FORMAT, tr("Format"), options=list(FORMATS),
                                            defaultValue=FORMATS[0], usesStaticStrings=True))
        self.add(QgsProcessingParameterEnum(self.ANGLES, tr("Metashape angles (opk or ypr; default opk)"),
                                            options=list(METASHAPE_ANGLES), optional=True,
                                            usesStaticStrings=True))
        self.add(QgsProcessingParameterFileDestination(
            self.OUTPUT, tr("Output file"),
            fileFilter="geo.txt (*.txt);;CSV (*.csv);;JSON (*.json *.geojson);;All files (*)"))

    def _reports(self, parameters, context, feedback=None):
        paths = self.parameterAsFileList(parameters, self.REPORTS, context)
        if not paths:
            raise ResectError("REPORTS: give at least one report JSON", field="REPORTS")
        for k, path in enumerate(paths):
            check_report(path, "REPORTS")
            if feedback is not None:
                if feedback.isCanceled():
                    return None
                feedback.setProgress(80.0 * (k + 1) / len(paths))
        return paths

    def check(self, parameters, context):
        fmt = self.parameterAsEnumString(parameters, self.FORMAT, context)
        angles = self.parameterAsEnumString(parameters, self.ANGLES, context) if given(
            parameters.get(self.ANGLES)) else None
        if angles is not None and fmt != "metashape":
            raise ResectError(f"ANGLES: applies to the metashape format only (FORMAT is {fmt}); leave it "
                              "empty", field="angles")
        self._reports(parameters, context)
        return fmt, angles

    def execute(self, parameters, context, feedback):
        fmt, angles = self.check(parameters, context)
        paths = self._reports(parameters, context, feedback)
        if paths is None:
            return {}
        out = self.parameterAsFileOutput(parameters, self.OUTPUT, context)
        notes = []
        export(paths, fmt, out, angles=angles, notes=notes)
        feedback.setProgress(100)
        feedback.pushInfo(tr("{} orientations exported as {} to {}").format(len(paths), fmt, out))
        for note in notes:  # labels from the report file names: the other package matches them
            feedback.pushWarning(note)
        return {self.OUTPUT: out}
