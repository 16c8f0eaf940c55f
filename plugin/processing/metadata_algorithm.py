"""Processing algorithm ``resect:writemetadata``: write a report's exterior orientation into an image.

The adapter over :func:`resect.core.metadata.write_metadata` (``resect write-metadata``).
"""

from __future__ import annotations

import json
from pathlib import Path

from qgis.core import (
    QgsProcessingOutputFile,
    QgsProcessingOutputString,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFile,
)

from ...core import ResectError
from ...core.metadata import PARTS as METADATA_PARTS
from ...core.metadata import write_metadata
from .base import ResectAlgorithm, conventions_help, read_json, tr


def check_report(path: str, name: str = "REPORT") -> dict:
    """Read a report JSON; it must hold an orientation (``position``, ``rotation_matrix``, ``angles``)."""
    if not path:
        raise ResectError(f"{name}: give a report JSON (from Space resection or resect solve)", field=name)
    if not Path(path).is_file():
        raise ResectError(f"{name}: {path}: no such file", path=path, field=name)
    data = read_json(path)
    missing = [k for k in ("position", "rotation_matrix", "angles") if k not in data]
    if missing:
        raise ResectError(f"{path}: not a Resect report (no {missing[0]!r})", path=path, field=missing[0])
    return data


def check_image(path: str, name: str = "IMAGE") -> None:
    if not path:
        raise ResectError(f"{name}: give the image file to write into", field=name)
    if not Path(path).is_file():
        raise ResectError(f"{name}: {path}: no such file", path=path, field=name)


def write_image_metadata(image: str, report, feedback=None, backup: bool = False, only=None) -> dict:
    """write_metadata and its summary in the log (what went where, what was skipped and why)."""
    summary = write_metadata(image, report, backup=backup, only=only)
    if feedback is not None:
        for w in summary.get("written", ()):
            feedback.pushInfo(tr("{}: written to {} ({})").format(w.get("part"), w.get("path"),
                                                                 w.get("where", "")))
        for s in summary.get("skipped", ()):
            feedback.pushWarning(tr("{}: skipped ({})").format(s.get("part"), s.get("why")))
        for note in summary.get("notes", ()):
            feedback.pushInfo(note)
        if summary.get("backup"):
            feedback.pushInfo(tr("original kept as {}").format(summary["backup"]))
    return summary


class WriteMetadataAlgorithm(ResectAlgorithm):
    REPORT, IMAGE, PARTS, BACKUP = "REPORT", "IMAGE", "PARTS", "BACKUP"
    OUTPUT, SUMMARY = "OUTPUT", "SUMMARY"
    MULTI_ENUMS = {"PARTS": METADATA_PARTS}

    def name(self):
        return "writemetadata"

    def displayName(self):
        return tr("Write exterior orientation to image metadata")

    def tags(self):
        return tr("photogrammetry,exterior orientation,metadata,xmp,exif,gdal,pix4d").split(",")

    def shortHelpString(self):
        return tr(
            "Writes the exterior orientation of a Resect report JSON (from <i>Space resection from "
            "control points</i> or <code>resect solve --format json</code>) into the image's metadata "
            "without touching its pixels, as <code>resect write-metadata</code> does: the GDAL "
            "<code>EXTERIOR_ORIENTATION</code> domain (in a GeoTIFF, else the .aux.xml sidecar), XMP "
            "(the Resect namespace and, with a CRS, Pix4D's <code>Camera:</code>) and, with a CRS, EXIF "
            "GPS. Nothing is changed when anything fails. <b>Parts</b>: a subset of gdal, xmp, exif "
            "(none chosen: all). The position is the report's, in its CRS; R and the angles keep the "
            "report's convention and unit; yaw/pitch/roll are relative to East-North-Up.<br>"
        ) + conventions_help()

    def initAlgorithm(self, config=None):
        self.add(QgsProcessingParameterFile(self.REPORT, tr("Report (JSON)"), extension="json"))
        self.add(QgsProcessingParameterFile(self.IMAGE, tr("Image")))
        self.add(QgsProcessingParameterEnum(self.PARTS, tr("Parts (none: all)"), options=list(METADATA_PARTS),
                                            allowMultiple=True, optional=True, usesStaticStrings=True))
        self.add(QgsProcessingParameterBoolean(self.BACKUP, tr("Keep the original as IMAGE.orig"),
                                               defaultValue=False))
        self.add(QgsProcessingOutputFile(self.OUTPUT, tr("Image written")))
        self.add(QgsProcessingOutputString(self.SUMMARY, tr("Summary (JSON)")))

    def check(self, parameters, context):
        check_report(self.parameterAsFile(parameters, self.REPORT, context))
        check_image(self.parameterAsFile(parameters, self.IMAGE, context))

    def _parts(self, parameters, context):
        values = [v for v in self.parameterAsEnumStrings(parameters, self.PARTS, context) if v]
        return tuple(values) or None

    def execute(self, parameters, context, feedback):
        self.check(parameters, context)
        report = self.parameterAsFile(parameters, self.REPORT, context)
        image = self.parameterAsFile(parameters, self.IMAGE, context)
        summary = write_image_metadata(image, report, feedback,
                                       backup=self.parameterAsBoolean(parameters, self.BACKUP, context),
                                       only=self._parts(parameters, context))
        return {self.OUTPUT: image, self.SUMMARY: json.dumps(summary, ensure_ascii=False)}
