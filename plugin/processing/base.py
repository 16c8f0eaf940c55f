"""What the Resect algorithms share: naming, help text on the conventions, parameter checks."""

from __future__ import annotations

import json
from typing import Sequence

from qgis.core import (
    Qgis,
    QgsField,
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingOutputDefinition,
)
from qgis.PyQt import QtCore
from qgis.PyQt.QtCore import QCoreApplication

from ...core import ResectError
from ...core.i18n import translate_message
from .compat import FAST_INSERT


def tr(text: str) -> str:
    return QCoreApplication.translate("Resect", text)  # plugin/i18n.py's context: one .ts for all


def conventions_help() -> str:
    """The pixel, photo, rotation and angle conventions, in every algorithm's help (HTML: the help panel)."""
    return tr(
        "<h3>Conventions</h3><ul>"
        "<li><b>Pixel</b> (col, row): origin at the <i>top-left corner</i> of the top-left pixel "
        "(GDAL's convention; the first pixel's centre is 0.5, 0.5).</li>"
        "<li><b>Photo</b> (x, y) in mm: <i>x right, y up</i>, origin at the image centre (digital) or "
        "the fiducial centre (scanned film); x = (col − W/2)·px, y = (H/2 − row)·py. The principal "
        "point (x0, y0) is given in the same system.</li>"
        "<li>The image vector of a point is (x − x0, y − y0, −f): the camera looks along its −z axis.</li>"
        "<li><b>R</b> = [[a1, a2, a3], [b1, b2, b3], [c1, c2, c3]] <i>maps image vectors to ground "
        "directions</i>: (X − Xs, Y − Ys, Z − Zs) = λ·R·(x − x0, y − y0, −f); camera coordinates of a "
        "ground point are Rᵀ·(P − C).</li>"
        "<li><b>pok</b> (φ-ω-κ, the textbooks' and the pyramid paper's): R = Rφ·Rω·Rκ, φ about y "
        "(Rφ = [[cos φ, 0, −sin φ], [0, 1, 0], [sin φ, 0, cos φ]]), ω about x, κ about z; "
        "tan φ = −a3/c3, sin ω = −b3, tan κ = b1/b2.</li>"
        "<li><b>opk</b> (ω-φ-κ, PATB / Pix4D / OpenDroneMap): R = Rx(ω)·Ry(φ)·Rz(κ), all "
        "counter-clockwise; ω = atan2(−R23, R33), φ = asin(R13), κ = atan2(−R12, R11).</li>"
        "<li>Residuals v = observed − computed, photo mm. Ground X, Y, Z in the CRS's "
        "easting/longitude-first order.</li></ul>")


def field(name: str, kind: str) -> QgsField:
    """A QgsField of ``kind`` double/string/int/bool on QGIS 3.22 (QVariant.Type) and >= 3.38 (QMetaType)."""
    if Qgis.QGIS_VERSION_INT >= 33800:
        qtype = getattr(QtCore.QMetaType.Type, {"string": "QString"}.get(kind, kind.capitalize()))
    else:
        qtype = getattr(QtCore.QVariant, kind.capitalize())
    return QgsField(name, qtype)


def given(value) -> bool:
    """A parameter value the user set: not None, not empty text, not a NULL QVariant (dialogs, models)."""
    if value is None or (isinstance(value, str) and not value.strip()):
        return False
    is_null = getattr(value, "isNull", None)
    return not (callable(is_null) and type(value).__name__ == "QVariant" and is_null())


def check_enum(parameters: dict, name: str, options: Sequence[str]) -> None:
    """Enum parameters use their option strings as values ("pok", not 0): reject anything else."""
    value = parameters.get(name)
    if not given(value) or (isinstance(value, str) and value in options):
        return
    raise ResectError(f"{name}: unknown value {value!r} (use one of {', '.join(options)})", field=name)


def check_multi_enum(parameters: dict, name: str, options: Sequence[str]) -> None:
    """A multiple-choice enum: a list of option strings, or one comma-separated string."""
    value = parameters.get(name)
    if not given(value) or value == []:
        return
    values = value.split(",") if isinstance(value, str) else list(value) if isinstance(value, (list, tuple)) \
        else [value]
    for v in values:
        if not (isinstance(v, str) and v.strip() in options):
            raise ResectError(f"{name}: unknown value {v!r} (use one or more of {', '.join(options)})",
                              field=name)


def write_json(path: str, data: dict) -> None:
    from ...core.atomic import write_text_atomic

    write_text_atomic(path, json.dumps(data, indent=2, ensure_ascii=False) + "\n")


def read_json(path: str, what: str = "report") -> dict:
    try:
        with open(path, encoding="utf-8-sig") as fh:
            data = json.load(fh)
    except OSError as exc:
        raise ResectError(f"{path}: cannot read {what} ({exc.strerror})", path=str(path)) from None
    except json.JSONDecodeError as exc:
        raise ResectError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})", path=str(path)) from None
    if not isinstance(data, dict):
        raise ResectError(f"{path}: a {what} must be a JSON object", path=str(path))
    return data


class ResectAlgorithm(QgsProcessingAlgorithm):
    """Base: subclasses define ``ENUMS`` / ``MULTI_ENUMS`` {parameter: options},
    ``check(parameters, context)`` (raises ResectError) and ``execute(parameters, context, feedback)``."""

    ENUMS: dict = {}
    MULTI_ENUMS: dict = {}

    def add(self, definition) -> None:
        """addParameter / addOutput, checking the flag (False: a duplicate name, a programming error)."""
        if isinstance(definition, QgsProcessingOutputDefinition):
            ok = self.addOutput(definition)
        else:
            ok = self.addParameter(definition)
        if not ok:
            raise QgsProcessingException(f"{self.name()}: cannot add {definition.name()}")

    def add_feature(self, sink, feature, parameters, name) -> None:
        if not sink.addFeature(feature, FAST_INSERT):
            raise QgsProcessingException(self.writeFeatureError(sink, parameters, name))

    def createInstance(self):
        return type(self)()

    def group(self):
        return tr("Space resection")

    def groupId(self):
        return "resection"

    def tr(self, text):
        return tr(text)

    def checkParameterValues(self, parameters, context):
        # our own messages first: QGIS's generic one ("Incorrect parameter value for X") says less
        try:
            for name, options in self.ENUMS.items():
                check_enum(parameters, name, options)
            for name, options in self.MULTI_ENUMS.items():
                check_multi_enum(parameters, name, options)
        except ResectError as err:
            return False, translate_message(str(err))
        ok, message = super().checkParameterValues(parameters, context)
        if not ok:
            return ok, message
        try:
            self.check(parameters, context)
        except ResectError as err:
            return False, translate_message(str(err))
        return True, ""

    def check(self, parameters, context):
        """Validate the parameters; raise ResectError with a one-line message."""

    def processAlgorithm(self, parameters, context, feedback):
        try:
            return self.execute(parameters, context, feedback)
        except ResectError as err:
            # the core's one-line message (in QGIS's language), never a traceback
            raise QgsProcessingException(translate_message(str(err))) from None
