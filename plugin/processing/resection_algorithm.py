"""Processing algorithm ``resect:resection``: space resection from control points.

A thin adapter: control points from a layer/table (or the GCP CSV), the camera from a camera
JSON and/or single values, then :func:`resect.core.solve` and
:func:`resect.core.report.to_json`, the same calls ``resect solve --format json`` makes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsFeature,
    QgsFields,
    QgsGeometry,
    QgsPoint,
    QgsProcessing,
    QgsProcessingOutputBoolean,
    QgsProcessingOutputNumber,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterCrs,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFeatureSink,
    QgsProcessingParameterFeatureSource,
    QgsProcessingParameterField,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterString,
    QgsWkbTypes,
)

from ...core.atomic import write_text_atomic
from ...core.camera import Camera
from ...core.control import read_csv
from ...core.errors import ResectError
from ...core.rotation import CONVENTIONS, UNITS
from .base import ResectAlgorithm, conventions_help, field, given, tr
from .compat import (
    FLAG_ADVANCED,
    GEOM_NULL,
    GEOM_POINT,
    GEOM_UNKNOWN,
    NUMBER_DOUBLE,
    NUMBER_INTEGER,
    POINT_Z,
    SOURCE_POINT,
    SOURCE_VECTOR,
    WKT2,
)
from .control_layer import UNIT_AUTO, UNIT_MM, UNIT_PX, FieldChoice, read_points, resolve_fields

METHODS = ("auto", "pyramid", "collinearity")
FRAMES = ("auto", "cartesian", "local", "grid")
SNOOP_MODES = ("flag", "iterate", "off")
IMAGE_UNITS = (UNIT_AUTO, UNIT_MM, UNIT_PX)
FIELD_PARAMS = {"FIELD_ID": "id_field", "FIELD_IMAGE_X": "image_x", "FIELD_IMAGE_Y": "image_y",
                "FIELD_X": "ground_x", "FIELD_Y": "ground_y", "FIELD_Z": "ground_z", "FIELD_USE": "use_field"}
CAMERA_NUMBERS = ("FOCAL_LENGTH", "PRINCIPAL_X", "PRINCIPAL_Y", "PIXEL_SIZE_X", "PIXEL_SIZE_Y",
                  "IMAGE_WIDTH", "IMAGE_HEIGHT")
DISTORTION = ("K1", "K2", "K3", "P1", "P2")
INTEGERS = ("IMAGE_WIDTH", "IMAGE_HEIGHT", "MAX_ITERATIONS", "RANSAC_ITERATIONS", "SEED")


@dataclass(frozen=True)
class Prepared:
    """The checked inputs of one run."""

    source: object  # QgsProcessingFeatureSource, or None for the GCP CSV
    csv_path: Optional[str]
    choice: Optional[FieldChoice]
    crs: QgsCoordinateReferenceSystem
    camera: Camera
    options: dict  # keyword arguments for solve()
    angles: str
    unit: str


def _geodetic(crs) -> bool:
    """Is the QGIS CRS one the core can solve in a local frame (geographic, projected, geocentric,
    compound)?  An engineering CRS (a GeoPackage's "Undefined Cartesian SRS") is not."""
    from ...core.crs import parse_crs

    try:
        c = parse_crs(crs.toWkt(WKT2))
    except ResectError:
        return False
    return bool(c.is_geographic or c.is_projected or c.is_geocentric or c.is_compound)


def _wgs84_and_ypr(report) -> list:
    """lat, lon, h (WGS 84) and yaw, pitch, roll (deg, relative to ENU) when the report has a CRS."""
    wgs = report.get("position_wgs84") or {}
    ypr = ((report.get("attitude") or {}).get("enu") or {}).get("yaw_pitch_roll") or {}
    return [wgs.get("lat"), wgs.get("lon"), wgs.get("h"), ypr.get("yaw"), ypr.get("pitch"), ypr.get("roll")]


def _threshold(value):
    """RANSAC_THRESHOLD: a plain number stays a number (the image unit), '2px'/'0.01mm' text."""
    if value is None:
        return None
    try:
        return float(value)
    except ValueError:
        return value


class ResectionAlgorithm(ResectAlgorithm):
    INPUT, CONTROL_FILE, IMAGE_UNIT, CRS, CAMERA = "INPUT", "CONTROL_FILE", "IMAGE_UNIT", "CRS", "CAMERA"
    METHOD, ANGLES, ANGLE_UNIT, FRAME = "METHOD", "ANGLES", "ANGLE_UNIT", "FRAME"
    ROBUST, SNOOP, MAX_ITERATIONS, IMAGE = "ROBUST", "SNOOP", "MAX_ITERATIONS", "IMAGE"
    RANSAC_THRESHOLD, RANSAC_CONFIDENCE = "RANSAC_THRESHOLD", "RANSAC_CONFIDENCE"
    RANSAC_ITERATIONS, SEED, IMAGE_SIGMA = "RANSAC_ITERATIONS", "SEED", "IMAGE_SIGMA"
    REPORT, RESIDUALS, CENTRE = "REPORT", "RESIDUALS", "CENTRE"
    ENUMS = {"IMAGE_UNIT": IMAGE_UNITS, "METHOD": METHODS, "ANGLES": CONVENTIONS,
             "ANGLE_UNIT": UNITS, "FRAME": FRAMES, "SNOOP": SNOOP_MODES}

    def name(self):
        return "resection"

    def displayName(self):
        return tr("Space resection from control points")

    def tags(self):
        return tr("photogrammetry,resection,exterior orientation,camera pose,gcp,collinearity,"
                  "pyramid").split(",")

    def shortHelpString(self):
        return tr(
            "Computes the exterior orientation of one frame image — the projection centre (Xs, Ys, Zs) "
            "and the attitude — from ground control points measured in it: the pyramid method with "
            "redundant control points (Guan, Cheng & Lü 2007) refined by the collinearity adjustment, as "
            "<code>resect solve</code> does.<br>"
            "<b>Control points</b>: a point layer or a table (a CSV opened as delimited text, a GeoPackage "
            "table or point layer) with one row per point, or a GCP CSV file (CONTROL_FILE, read as "
            "<code>resect solve</code> reads it). Fields left empty are found by name: id; photo x, y (mm) "
            "or col, row (pixels); X, Y, Z; use (1/0, yes/no or check); σ columns sx, sy, sX, sY, sZ. On a "
            "point layer X, Y default to the geometry and Z to the geometry's Z (else a Z field).<br>"
            "<b>Camera</b>: a camera JSON and/or the single values (which override the JSON).<br>"
            "<b>Frame</b>: auto solves in a local East-North-Up frame when the control has a geographic, "
            "projected or compound CRS (the layer's, or CRS for a table) and takes the coordinates as "
            "Cartesian otherwise; local and grid need a CRS; cartesian takes the coordinates as they are "
            "(no CRS is passed).<br>"
            "<b>Gross errors</b>: ROBUST runs RANSAC with P3P first (its outliers are named and left out); "
            "SNOOP flag names the point with the largest w-test above the critical value, iterate removes "
            "it and re-solves.<br>"
            "<b>Outputs</b>: the report JSON (equal to <code>resect solve --format json</code>); a point "
            "layer of the residuals, one PointZ feature per control point in its CRS (id, use, X, Y, Z, "
            "vx, vy, |v| = v in photo mm, v_px, Baarda's w-tests wx, wy); a PointZ layer with the "
            "projection centre, the six elements and their σ (std_…), σ0, and with a CRS the WGS 84 "
            "position and yaw/pitch/roll; optionally the orientation written into an image's metadata "
            "(as <i>Write exterior orientation to image metadata</i>).<br>"
            "Angles: <b>pok</b> = φ-ω-κ or <b>opk</b> = ω-φ-κ, in deg, rad or gon.<br>"
        ) + conventions_help()

    def initAlgorithm(self, config=None):
        self.add(QgsProcessingParameterFeatureSource(
            self.INPUT, tr("Control points (point layer or table)"), [SOURCE_VECTOR],
            optional=True))
        self.add(QgsProcessingParameterFile(
            self.CONTROL_FILE, tr("…or a GCP CSV file (id, x, y | col, row, X, Y, Z[, use])"),
            extension="csv", optional=True))
        labels = {"FIELD_ID": tr("Point id field"), "FIELD_IMAGE_X": tr("Image x (mm) or col (px) field"),
                  "FIELD_IMAGE_Y": tr("Image y (mm) or row (px) field"),
                  "FIELD_X": tr("Ground X field (empty: point geometry)"),
                  "FIELD_Y": tr("Ground Y field (empty: point geometry)"),
                  "FIELD_Z": tr("Ground Z field (empty: geometry Z or a Z field)"),
                  "FIELD_USE": tr("Use field (1/0, yes/no, check)")}
        for name, label in labels.items():
            self.add(QgsProcessingParameterField(
                name, label, parentLayerParameterName=self.INPUT, optional=True))
        self.add(QgsProcessingParameterEnum(
            self.IMAGE_UNIT, tr("Image coordinates (auto: from the field names x, y or col, row)"),
            options=list(IMAGE_UNITS), defaultValue=UNIT_AUTO, usesStaticStrings=True))
        self.add(QgsProcessingParameterCrs(
            self.CRS, tr("CRS of the ground coordinates (for a table, or a layer in an undefined CRS)"),
            optional=True))
        self.add(QgsProcessingParameterFile(
            self.CAMERA, tr("Camera JSON"), extension="json", optional=True))
        numbers = {"FOCAL_LENGTH": (tr("Focal length f (mm)"), False),
                   "PRINCIPAL_X": (tr("Principal point x0 (mm, photo system)"), False),
                   "PRINCIPAL_Y": (tr("Principal point y0 (mm, photo system)"), False),
                   "PIXEL_SIZE_X": (tr("Pixel size px (mm)"), False),
                   "PIXEL_SIZE_Y": (tr("Pixel size py (mm, empty: px)"), False),
                   "IMAGE_WIDTH": (tr("Image width W (pixels)"), True),
                   "IMAGE_HEIGHT": (tr("Image height H (pixels)"), True)}
        for name, (label, integer) in numbers.items():
            self.add(QgsProcessingParameterNumber(
                name, label, NUMBER_INTEGER if integer else NUMBER_DOUBLE, optional=True))
        for name in DISTORTION:
            p = QgsProcessingParameterNumber(name, tr("Distortion {} (Brown, photo mm)").format(name.lower()),
                                             NUMBER_DOUBLE, optional=True)
            p.setFlags(p.flags() | FLAG_ADVANCED)
            self.add(p)
        self.add(QgsProcessingParameterEnum(
            self.METHOD, tr("Method"), options=list(METHODS), defaultValue="auto", usesStaticStrings=True))
        self.add(QgsProcessingParameterEnum(
            self.ANGLES, tr("Angle convention (pok = φ-ω-κ, opk = ω-φ-κ)"), options=list(CONVENTIONS),
            defaultValue="pok", usesStaticStrings=True))
        self.add(QgsProcessingParameterEnum(
            self.ANGLE_UNIT, tr("Angle unit"), options=list(UNITS), defaultValue="deg",
            usesStaticStrings=True))
        self.add(QgsProcessingParameterEnum(
            self.FRAME, tr("Frame (auto: local with a geodetic CRS, else cartesian; cartesian: the "
                           "coordinates as they are; local: topocentric ENU; grid: the map coordinates)"),
            options=list(FRAMES), defaultValue="auto", usesStaticStrings=True))
        self.add(QgsProcessingParameterBoolean(
            self.ROBUST, tr("Robust estimation (RANSAC with P3P, outliers left out)"), defaultValue=False))
        self.add(QgsProcessingParameterEnum(
            self.SNOOP, tr("Data snooping, Baarda's w-test (flag: name the suspect; iterate: remove it and "
                           "re-solve; off)"), options=list(SNOOP_MODES), defaultValue="flag",
            usesStaticStrings=True))
        advanced = [
            QgsProcessingParameterString(
                self.RANSAC_THRESHOLD, tr("RANSAC threshold on |v| (image unit, or with one: 2px, 0.01mm)"),
                optional=True),
            QgsProcessingParameterNumber(self.RANSAC_CONFIDENCE, tr("RANSAC confidence (0..1)"),
                                         NUMBER_DOUBLE, optional=True),
            QgsProcessingParameterNumber(self.RANSAC_ITERATIONS, tr("RANSAC: most triples drawn"),
                                         NUMBER_INTEGER, optional=True),
            QgsProcessingParameterNumber(self.SEED, tr("RANSAC random seed (reproducible draws)"),
                                         NUMBER_INTEGER, optional=True),
            QgsProcessingParameterNumber(self.IMAGE_SIGMA, tr("A-priori image σ (mm) where the points give "
                                                              "none"), NUMBER_DOUBLE, optional=True),
            QgsProcessingParameterNumber(self.MAX_ITERATIONS, tr("Maximum iterations"),
                                         NUMBER_INTEGER, defaultValue=50),
        ]
        for p in advanced:
            p.setFlags(p.flags() | FLAG_ADVANCED)
            self.add(p)
        self.add(QgsProcessingParameterFile(
            self.IMAGE, tr("Image to write the orientation into (optional)"), optional=True))
        self.add(QgsProcessingParameterFileDestination(
            self.REPORT, tr("Report (JSON)"), fileFilter="JSON files (*.json)",
            defaultValue=QgsProcessing.TEMPORARY_OUTPUT, optional=True))
        self.add(QgsProcessingParameterFeatureSink(
            self.RESIDUALS, tr("Residuals"), SOURCE_POINT,
            defaultValue=QgsProcessing.TEMPORARY_OUTPUT, optional=True))
        self.add(QgsProcessingParameterFeatureSink(
            self.CENTRE, tr("Projection centre"), SOURCE_POINT,
            defaultValue=QgsProcessing.TEMPORARY_OUTPUT, optional=True))
        self.add(QgsProcessingOutputNumber("SIGMA0", tr("σ0 (mm)")))
        self.add(QgsProcessingOutputNumber("N_USED", tr("Control points used")))
        self.add(QgsProcessingOutputBoolean("CONVERGED", tr("Converged")))

    # ------------------------------------------------------------------------ checks
    def check(self, parameters, context):
        self._prepare(parameters, context)

    def _prepare(self, parameters, context) -> Prepared:
        has_layer = given(parameters.get(self.INPUT))
        csv_path = self.parameterAsFile(parameters, self.CONTROL_FILE, context) or None
        if has_layer == bool(csv_path):
            raise ResectError("control points: give either INPUT (a point layer or table) or "
                              "CONTROL_FILE (a GCP CSV), " + ("not both" if has_layer else "one is needed"),
                              field="INPUT")
        choices = {key: self.parameterAsString(parameters, name, context) or None
                   for name, key in FIELD_PARAMS.items()}
        unit = self.parameterAsEnumString(parameters, self.IMAGE_UNIT, context) or UNIT_AUTO
        source, choice, crs = None, None, QgsCoordinateReferenceSystem()
        if has_layer:
            source = self.parameterAsSource(parameters, self.INPUT, context)
            if source is None:
                raise ResectError(f"INPUT: cannot open {parameters.get(self.INPUT)!r} as a layer",
                                  field="INPUT")
            geom = source.wkbType()
            is_point = QgsWkbTypes.geometryType(geom) == GEOM_POINT
            if QgsWkbTypes.geometryType(geom) not in (GEOM_POINT, GEOM_NULL,
                                                      GEOM_UNKNOWN):
                raise ResectError("INPUT: the control layer must be a point layer or a table, not "
                                  f"{QgsWkbTypes.displayString(geom)}", field="INPUT")
            choice = resolve_fields(source.fields().names(), point_geometry=is_point,
                                    geometry_z=is_point and QgsWkbTypes.hasZ(geom), unit=unit, **choices)
            crs = source.sourceCrs()
        else:
            set_fields = [name for name, key in FIELD_PARAMS.items() if choices[key]]
            if set_fields or unit != UNIT_AUTO:
                raise ResectError(f"{(set_fields or ['IMAGE_UNIT'])[0]}: field choices apply to INPUT; "
                                  "a GCP CSV names its columns in its header", field="INPUT")
            if not Path(csv_path).is_file():
                raise ResectError(f"CONTROL_FILE: {csv_path}: no such file", path=csv_path)
        crs_given = given(parameters.get(self.CRS))
        given_crs = self.parameterAsCrs(parameters, self.CRS, context) if crs_given else None
        if crs_given and not given_crs.isValid():
            raise ResectError(f"CRS: {parameters.get(self.CRS)!r} is not a known CRS", field="CRS")
        if crs_given:
            # CRS names the CRS of a table, or of a layer whose own CRS says nothing (an engineering
            # CRS such as "Undefined Cartesian SRS"); a layer in a real CRS is not relabelled
            if crs.isValid() and crs != given_crs and _geodetic(crs):
                raise ResectError(f"CRS: the input layer is in {crs.authid() or crs.description()}, CRS "
                                  f"says {given_crs.authid() or given_crs.description()}: reproject the "
                                  "layer or leave CRS empty", field="CRS")
            crs = given_crs

        camera = self._camera(parameters, context)
        angles = self.parameterAsEnumString(parameters, self.ANGLES, context) or "pok"
        angle_unit = self.parameterAsEnumString(parameters, self.ANGLE_UNIT, context) or "deg"
        options = self._solve_options(parameters, context, crs)
        if choice is not None and choice.unit == UNIT_PX and not camera.has_pixel_geometry:
            raise ResectError("camera: pixel coordinates (col, row) need the pixel size, image width and "
                              "height (PIXEL_SIZE_X, IMAGE_WIDTH, IMAGE_HEIGHT or the camera JSON)",
                              field="pixel_size")
        image = self.parameterAsFile(parameters, self.IMAGE, context)
        if image:
            from .metadata_algorithm import check_image

            check_image(image)
        return Prepared(source=source, csv_path=csv_path, choice=choice, crs=crs, camera=camera,
                        options=options, angles=angles, unit=angle_unit)

    def _number(self, parameters, name, context):
        value = parameters.get(name)
        if not given(value):
            return None
        if isinstance(value, str):  # qgis_process hands over text; parameterAsDouble would give 0
            try:
                number = float(value)
            except ValueError:
                raise ResectError(f"{name}: {value!r} is not a number", field=name) from None
            if name in INTEGERS and not number.is_integer():
                raise ResectError(f"{name}: {value!r} is not a whole number", field=name)
        if name in INTEGERS:
            return self.parameterAsInt(parameters, name, context)
        return self.parameterAsDouble(parameters, name, context)

    def _camera(self, parameters, context) -> Camera:
        path = self.parameterAsFile(parameters, self.CAMERA, context) or None
        v = {name: self._number(parameters, name, context) for name in CAMERA_NUMBERS + DISTORTION}
        if path is None and v["FOCAL_LENGTH"] is None:
            raise ResectError("camera: give a camera JSON (CAMERA) or the focal length (FOCAL_LENGTH)",
                              field="focal_length")
        if path is not None and not Path(path).is_file():
            raise ResectError(f"CAMERA: {path}: no such file", path=path)
        for a, b in (("PRINCIPAL_X", "PRINCIPAL_Y"), ("IMAGE_WIDTH", "IMAGE_HEIGHT")):
            if (v[a] is None) != (v[b] is None):
                raise ResectError(f"camera: give both {a} and {b}, or neither", field=a)
        if v["PIXEL_SIZE_Y"] is not None and v["PIXEL_SIZE_X"] is None:
            raise ResectError("camera: PIXEL_SIZE_Y needs PIXEL_SIZE_X", field="pixel_size")
        camera = Camera.from_options(
            path, focal_length=v["FOCAL_LENGTH"],
            principal_point=None if v["PRINCIPAL_X"] is None else (v["PRINCIPAL_X"], v["PRINCIPAL_Y"]),
            pixel_size=None if v["PIXEL_SIZE_X"] is None else
            [v["PIXEL_SIZE_X"], v["PIXEL_SIZE_Y"] if v["PIXEL_SIZE_Y"] is not None else v["PIXEL_SIZE_X"]],
            image_size=None if v["IMAGE_WIDTH"] is None else (v["IMAGE_WIDTH"], v["IMAGE_HEIGHT"]))
        if any(v[k] is not None for k in DISTORTION):
            data = camera.to_dict()
            data["distortion"] = {**data["distortion"],
                                  **{k.lower(): v[k] for k in DISTORTION if v[k] is not None}}
            camera = Camera.from_dict(data, source=path or "camera parameters")
        return camera

    def _solve_options(self, parameters, context, crs) -> dict:
        """solve()'s keyword arguments from the parameters (each checked, with a clear message)."""
        options = {"method": self.parameterAsEnumString(parameters, self.METHOD, context) or "auto"}
        max_iter = self._number(parameters, self.MAX_ITERATIONS, context)
        max_iter = 50 if max_iter is None else max_iter
        if max_iter < 1:
            raise ResectError(f"MAX_ITERATIONS: must be at least 1, got {max_iter}", field="max_iter")
        options["max_iter"] = max_iter
        frame = self.parameterAsEnumString(parameters, self.FRAME, context) or "auto"
        if frame == "auto":
            frame = "local" if crs.isValid() and _geodetic(crs) else "cartesian"
        if frame != "cartesian":
            if not crs.isValid():
                raise ResectError(f"FRAME {frame}: needs the CRS of the ground coordinates; the input "
                                  "has none: set CRS", field="CRS")
            options["frame"] = frame
            options["crs"] = crs.toWkt(WKT2)
        robust = self.parameterAsBoolean(parameters, self.ROBUST, context)
        if robust:
            options["robust"] = True
        ransac = {self.RANSAC_THRESHOLD: "ransac_threshold", self.RANSAC_CONFIDENCE: "ransac_confidence",
                  self.RANSAC_ITERATIONS: "ransac_iterations", self.SEED: "seed"}
        for name, key in ransac.items():
            if name == self.RANSAC_THRESHOLD:
                value = self.parameterAsString(parameters, name, context).strip() or None
                value = _threshold(value)
            else:
                value = self._number(parameters, name, context)
            if value is None:
                continue
            if not robust:
                raise ResectError(f"{name}: applies to robust estimation; switch ROBUST on or leave "
                                  f"{name} empty", field=key)
            options[key] = value
        snoop = self.parameterAsEnumString(parameters, self.SNOOP, context) or "flag"
        options["snoop"] = snoop
        image_sigma = self._number(parameters, self.IMAGE_SIGMA, context)
        if image_sigma is not None:
            if not image_sigma > 0:
                raise ResectError(f"IMAGE_SIGMA: must be a positive number of mm, got {image_sigma}",
                                  field="image_sigma")
            options["image_sigma"] = image_sigma
        return options

    # ------------------------------------------------------------------------ run
    def execute(self, parameters, context, feedback):
        from ...core import report as core_report
        from ...core import solve

        prep = self._prepare(parameters, context)
        feedback.setProgress(0)
        if prep.source is not None:
            feedback.pushInfo(tr("Fields: {}").format(prep.choice.describe()))
            total = max(prep.source.featureCount(), 1)

            def tick(k):
                feedback.setProgress(10.0 * (k + 1) / total)
                return not feedback.isCanceled()

            points = read_points(prep.source.getFeatures(), prep.source.fields(), prep.choice, tick)
        else:
            points = read_csv(prep.csv_path)
        if points is None or feedback.isCanceled():
            return {}
        feedback.pushInfo(tr("{} control points ({} used); solving ({}, frame {})").format(
            len(points), int(points.used.sum()), prep.options["method"],
            prep.options.get("frame", "cartesian")))
        feedback.setProgress(10)
        result = solve(points, prep.camera, **prep.options)
        if feedback.isCanceled():
            return {}
        feedback.setProgress(80)
        text = core_report.to_json(result, prep.angles, prep.unit)
        report = json.loads(text)
        for w in report.get("warnings", []):
            feedback.reportError(tr("warning [{}]: {}").format(w["code"], w["message"]), False)

        report_path = self.parameterAsFileOutput(parameters, self.REPORT, context)
        write_text_atomic(report_path, text)
        outputs = {self.REPORT: report_path, "SIGMA0": report["sigma0"], "N_USED": report["n_used"],
                   "CONVERGED": report["converged"]}
        feedback.setProgress(85)
        outputs.update(self._write_residuals(parameters, context, points, report, prep.crs))
        feedback.setProgress(90)
        outputs.update(self._write_centre(parameters, context, report, prep.crs))
        image = self.parameterAsFile(parameters, self.IMAGE, context)
        if image:
            from .metadata_algorithm import write_image_metadata

            write_image_metadata(image, report_path, feedback)
            outputs[self.IMAGE] = image
        feedback.setProgress(100)
        s0 = report["sigma0"]
        feedback.pushInfo(tr("centre {}; σ0 = {} mm").format(
            ", ".join(f"{x:.4f}" for x in report["position"]), "—" if s0 is None else f"{s0:.5f}"))
        return outputs

    def _write_residuals(self, parameters, context, points, report, crs):
        fields = QgsFields()
        fields.append(field("id", "string"))
        fields.append(field("use", "string"))
        for name in ("X", "Y", "Z", "vx", "vy", "v", "v_px", "wx", "wy"):
            fields.append(field(name, "double"))
        sink, dest = self.parameterAsSink(parameters, self.RESIDUALS, context, fields,
                                          POINT_Z, crs)
        if sink is None:
            return {}
        # Baarda's w-tests of the used points (check and unused points have none)
        snooping = report.get("snooping") or {}
        w = {p["id"]: (p.get("wx"), p.get("wy")) for p in snooping.get("points") or ()}
        for k, row in enumerate(report["residuals"]):
            f = QgsFeature(fields)
            X, Y, Z = (float(c) for c in points.ground[k])
            f.setGeometry(QgsGeometry(QgsPoint(X, Y, Z)))
            f.setAttributes([row["id"], row["use"], X, Y, Z, row["vx"], row["vy"], row["v"],
                             row.get("v_px"), *w.get(row["id"], (None, None))])
            self.add_feature(sink, f, parameters, self.RESIDUALS)
        return {self.RESIDUALS: dest}

    def _write_centre(self, parameters, context, report, crs):
        angles, std = report["angles"], report["angles_std"]
        names = report["parameters"][3:]
        fields = QgsFields()
        for name in ("Xs", "Ys", "Zs", *names):
            fields.append(field(name, "double"))
        for name in ("Xs", "Ys", "Zs", *names):
            fields.append(field(f"std_{name}", "double"))
        fields.append(field("sigma0", "double"))
        fields.append(field("convention", "string"))
        fields.append(field("angle_unit", "string"))
        fields.append(field("method", "string"))
        fields.append(field("frame", "string"))
        fields.append(field("n_used", "int"))
        fields.append(field("converged", "bool"))
        fields.append(field("iterations", "int"))
        for name in ("lat", "lon", "h_wgs84", "yaw", "pitch", "roll"):
            fields.append(field(name, "double"))
        sink, dest = self.parameterAsSink(parameters, self.CENTRE, context, fields, POINT_Z, crs)
        if sink is None:
            return {}
        f = QgsFeature(fields)
        X, Y, Z = report["position"]
        f.setGeometry(QgsGeometry(QgsPoint(X, Y, Z)))
        f.setAttributes([X, Y, Z, *(angles[n] for n in names), *report["position_std"],
                         *(std[n] for n in names), report["sigma0"], angles["convention"], angles["unit"],
                         report["method"], report.get("frame"), report["n_used"], report["converged"],
                         report["iterations"], *_wgs84_and_ypr(report)])
        self.add_feature(sink, f, parameters, self.CENTRE)
        return {self.CENTRE: dest}
