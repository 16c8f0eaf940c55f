"""Processing algorithm ``resect:monoplot``: image points → ground points on a DEM (``resect monoplot``).

The adapter over :func:`resect.core.monoplot.intersect`.
"""

from __future__ import annotations

from qgis.core import (
    QgsFeature,
    QgsFields,
    QgsGeometry,
    QgsPoint,
    QgsProcessing,
    QgsProcessingOutputNumber,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFeatureSink,
    QgsProcessingParameterFeatureSource,
    QgsProcessingParameterField,
)

from ...core import ResectError
from .base import conventions_help, field, tr
from .compat import POINT_Z, SOURCE_POINT, SOURCE_VECTOR
from .pose_use import (
    IMAGE_UNITS,
    UNIT_AUTO,
    UNIT_PX,
    PoseAlgorithm,
    finite,
    pose_help,
    push_notes,
    read_image_points,
    resolve_image,
)

FIELDS = {"FIELD_ID": "id_field", "FIELD_IMAGE_X": "x_field", "FIELD_IMAGE_Y": "y_field"}


class MonoplotAlgorithm(PoseAlgorithm):
    INPUT, IMAGE_UNIT, OUTPUT = "INPUT", "IMAGE_UNIT", "OUTPUT"
    ENUMS = {"IMAGE_UNIT": IMAGE_UNITS}

    def name(self):
        return "monoplot"

    def displayName(self):
        return tr("Monoplot image points on a DEM")

    def tags(self):
        return tr("photogrammetry,monoplotting,dem,ray,intersection,oblique,image to ground").split(",")

    def shortHelpString(self):
        return tr(
            "Intersects the ray of each image point with a DEM through a solved pose — the first point "
            "where the ray meets the terrain — as <code>resect monoplot</code> does, with its precision "
            "propagated from the pose's covariance and the DEM's stated accuracy.<br>"
            "<b>Image points</b>: a table or point layer (a CSV file opens as one) with pixel col, row "
            "or photo x, y (mm) fields (found by name when left empty; IMAGE_UNIT px or mm when the "
            "names do not say), or, with IMAGE_UNIT <i>geometry</i>, points digitised on the photo "
            "opened in QGIS without georeferencing: QGIS shows such a raster one unit a pixel with the "
            "rows going down, so a point at (x, y) is pixel (col, row) = (x, −y).<br>"
            "<b>Output</b>: one PointZ feature per image point, in the report's CRS: id, the image "
            "coordinates (col, row or photo_x, photo_y), X, Y, Z, <i>status</i>, sX, sY, sZ (1σ in "
            "metres along East, North, Up at the point; along the CRS's axes for a grid or Cartesian "
            "report) and the distance from the projection centre. Status: <b>ok</b>; "
            "<b>above_horizon</b> (the ray climbs away from the DEM); <b>off_dem</b> (it leaves the "
            "DEM's extent first); <b>no_data</b> (it goes into a no-data hole); <b>below_dem</b> (the "
            "camera is below the surface); <b>invalid</b>. Points without a hit have no geometry.<br>"
        ) + pose_help() + conventions_help()

    def initAlgorithm(self, config=None):
        self.add_report()
        self.add(QgsProcessingParameterFeatureSource(
            self.INPUT, tr("Image points (table or point layer)"), [SOURCE_VECTOR]))
        labels = {"FIELD_ID": tr("Point id field"), "FIELD_IMAGE_X": tr("Image col (px) or x (mm) field"),
                  "FIELD_IMAGE_Y": tr("Image row (px) or y (mm) field")}
        for name, label in labels.items():
            self.add(QgsProcessingParameterField(name, label, parentLayerParameterName=self.INPUT,
                                                 optional=True))
        self.add(QgsProcessingParameterEnum(
            self.IMAGE_UNIT, tr("Image coordinates (auto: from the field names; geometry: points on the "
                                "unreferenced photo)"), options=list(IMAGE_UNITS), defaultValue=UNIT_AUTO,
            usesStaticStrings=True))
        self.add_dem(optional=False, sigma=True)
        self.add(QgsProcessingParameterFeatureSink(
            self.OUTPUT, tr("Ground points"), SOURCE_POINT, defaultValue=QgsProcessing.TEMPORARY_OUTPUT))
        self.add(QgsProcessingOutputNumber("N_OK", tr("Points on the DEM")))

    def check(self, parameters, context):
        pose, crs = self.report(parameters, context)
        source = self.source(parameters, self.INPUT, context)
        unit = self.parameterAsEnumString(parameters, self.IMAGE_UNIT, context) or UNIT_AUTO
        choice = resolve_image(source, unit, **{key: self.choice(parameters, name, context)
                                                for name, key in FIELDS.items()})
        if self.dem_source(parameters, context) is None:
            raise ResectError("DEM: a DEM is needed", field="DEM")
        self.dem_options(parameters, context)
        return pose, crs, source, choice

    def execute(self, parameters, context, feedback):
        from ...core.monoplot import intersect

        pose, crs, source, choice = self.check(parameters, context)
        feedback.setProgress(0)
        read = read_image_points(source, choice, feedback)
        if read is None or feedback.isCanceled():
            return {}
        ids, xy, unit = read
        dem = self.read_dem(parameters, context, feedback)
        if feedback.isCanceled():
            return {}
        feedback.setProgress(40)
        g = intersect(pose, xy if unit == UNIT_PX else None, dem, photo=None if unit == UNIT_PX else xy)
        push_notes(feedback, g.notes)
        feedback.setProgress(80)
        fields = QgsFields()
        fields.append(field("id", "string"))
        for name in (("col", "row") if unit == UNIT_PX else ("photo_x", "photo_y")) + ("X", "Y", "Z"):
            fields.append(field(name, "double"))
        fields.append(field("status", "string"))
        for name in ("sX", "sY", "sZ", "distance"):
            fields.append(field(name, "double"))
        sink, dest = self.parameterAsSink(parameters, self.OUTPUT, context, fields, POINT_Z, crs)
        outputs = {"N_OK": int(g.ok.sum())}
        if sink is not None:
            for k, pid in enumerate(ids):
                f = QgsFeature(fields)
                if g.ok[k]:
                    f.setGeometry(QgsGeometry(QgsPoint(*(float(v) for v in g.xyz[k]))))
                f.setAttributes([pid, float(xy[k, 0]), float(xy[k, 1]), *(finite(v) for v in g.xyz[k]),
                                 str(g.status[k]), *(finite(v) for v in g.sigma[k]), finite(g.distance[k])])
                self.add_feature(sink, f, parameters, self.OUTPUT)
            outputs[self.OUTPUT] = dest
        feedback.setProgress(100)
        missed = {s: int((g.status == s).sum()) for s in sorted(set(g.status.tolist()) - {"ok"})}
        feedback.pushInfo(tr("{} of {} points on the DEM{}").format(
            int(g.ok.sum()), len(ids), "".join(f"; {s}: {n}" for s, n in missed.items())))
        return outputs
