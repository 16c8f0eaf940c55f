"""Processing algorithm ``resect:project``: ground points → pixels of the raw image (``resect project``).

The adapter over :func:`resect.core.projection.project`.
"""

from __future__ import annotations

from qgis.core import (
    QgsCoordinateTransform,
    QgsFeature,
    QgsFields,
    QgsGeometry,
    QgsPoint,
    QgsProcessing,
    QgsProcessingOutputNumber,
    QgsProcessingParameterFeatureSink,
    QgsProcessingParameterFeatureSource,
    QgsProcessingParameterField,
)

from ...core import ResectError
from .base import conventions_help, field, tr
from .compat import POINT_Z, SOURCE_POINT, SOURCE_VECTOR
from .pose_use import PoseAlgorithm, finite, pose_help, read_ground, resolve_ground

FIELDS = {"FIELD_ID": "id_field", "FIELD_X": "x_field", "FIELD_Y": "y_field", "FIELD_Z": "z_field"}


class ProjectAlgorithm(PoseAlgorithm):
    INPUT, OUTPUT = "INPUT", "OUTPUT"

    def name(self):
        return "project"

    def displayName(self):
        return tr("Project ground points into the image")

    def tags(self):
        return tr("photogrammetry,projection,collinearity,image,pixel,exterior orientation").split(",")

    def shortHelpString(self):
        return tr(
            "Projects ground points into the raw image through a solved pose (the collinearity "
            "equations, lens distortion applied), as <code>resect project</code> does.<br>"
            "<b>Ground points</b>: a point layer or a table (a CSV file opens as one). Fields left empty "
            "are found by name: id; X, Y (also E/N, easting/northing); Z (also h, height, elevation). "
            "On a point layer X, Y come from the geometry — reprojected to the report's CRS when the "
            "layer is in another (Z is kept as it is: give it in the report's height system) — and Z "
            "from the geometry's Z, else a Z field. A table's X, Y, Z are in the report's CRS.<br>"
            "<b>Output</b>: one PointZ feature per ground point, in the report's CRS: id, X, Y, Z, the "
            "pixel col, row, <i>status</i> and depth (the distance along the optical axis). Status: "
            "<b>ok</b> (in the image), <b>behind_camera</b> (col, row empty), <b>outside_image</b> "
            "(in front of the camera, outside the frame, or where the distortion cannot be "
            "inverted).<br>"
        ) + pose_help() + conventions_help()

    def initAlgorithm(self, config=None):
        self.add_report()
        self.add(QgsProcessingParameterFeatureSource(
            self.INPUT, tr("Ground points (point layer or table)"), [SOURCE_VECTOR]))
        labels = {"FIELD_ID": tr("Point id field"), "FIELD_X": tr("Ground X field (empty: point geometry)"),
                  "FIELD_Y": tr("Ground Y field (empty: point geometry)"),
                  "FIELD_Z": tr("Ground Z field (empty: geometry Z or a Z field)")}
        for name, label in labels.items():
            self.add(QgsProcessingParameterField(name, label, parentLayerParameterName=self.INPUT,
                                                 optional=True))
        self.add(QgsProcessingParameterFeatureSink(
            self.OUTPUT, tr("Image points"), SOURCE_POINT, defaultValue=QgsProcessing.TEMPORARY_OUTPUT))
        self.add(QgsProcessingOutputNumber("N_OK", tr("Points in the image")))

    def check(self, parameters, context):
        pose, crs = self.report(parameters, context)
        source = self.source(parameters, self.INPUT, context)
        choice = resolve_ground(source, **{key: self.choice(parameters, name, context)
                                           for name, key in FIELDS.items()})
        return pose, crs, source, choice

    def _transform(self, source, choice, pose, crs, context, feedback):
        """The geometry's X, Y to the report's CRS when a point layer is in another; None if not needed."""
        layer_crs = source.sourceCrs()
        if choice[1] is not None or not (crs.isValid() and layer_crs.isValid()) or layer_crs == crs:
            return None
        if pose.crs is not None and pose.crs.is_geocentric:
            raise ResectError(f"INPUT: the layer is in {layer_crs.authid() or layer_crs.description()}, the "
                              "report in a geocentric CRS: give X, Y, Z in the report's CRS", field="INPUT")
        feedback.pushInfo(tr("X, Y reprojected from {} to the report's CRS {}; Z as given").format(
            layer_crs.authid() or layer_crs.description(), crs.authid() or crs.description()))
        return QgsCoordinateTransform(layer_crs, crs, context.transformContext())

    def execute(self, parameters, context, feedback):
        from ...core.projection import project

        pose, crs, source, choice = self.check(parameters, context)
        feedback.setProgress(0)
        read = read_ground(source, choice, self._transform(source, choice, pose, crs, context, feedback),
                           feedback)
        if read is None or feedback.isCanceled():
            return {}
        ids, ground = read
        pr = project(pose, ground)
        feedback.setProgress(60)
        fields = QgsFields()
        fields.append(field("id", "string"))
        for name in ("X", "Y", "Z", "col", "row"):
            fields.append(field(name, "double"))
        fields.append(field("status", "string"))
        fields.append(field("depth", "double"))
        sink, dest = self.parameterAsSink(parameters, self.OUTPUT, context, fields, POINT_Z, crs)
        outputs = {"N_OK": int(pr.ok.sum())}
        if sink is not None:
            for k, pid in enumerate(ids):
                X, Y, Z = (float(v) for v in ground[k])
                f = QgsFeature(fields)
                f.setGeometry(QgsGeometry(QgsPoint(X, Y, Z)))
                f.setAttributes([pid, X, Y, Z, finite(pr.pixels[k, 0]), finite(pr.pixels[k, 1]),
                                 str(pr.status[k]), finite(pr.depth[k])])
                self.add_feature(sink, f, parameters, self.OUTPUT)
            outputs[self.OUTPUT] = dest
        feedback.setProgress(100)
        feedback.pushInfo(tr("{} of {} points in the image, {} behind the camera, {} outside it").format(
            int(pr.ok.sum()), len(ids), int((pr.status == "behind_camera").sum()),
            int((pr.status == "outside_image").sum())))
        return outputs
