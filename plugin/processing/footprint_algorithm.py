"""Processing algorithm ``resect:footprint``: the image's footprint and the camera (``resect footprint``).

The adapter over :func:`resect.core.footprint.footprint`; the polygon is the one
:func:`resect.core.footprint.to_geojson` writes (closed, counter-clockwise).
"""

from __future__ import annotations

from qgis.core import (
    QgsFeature,
    QgsFields,
    QgsGeometry,
    QgsLineString,
    QgsPoint,
    QgsPolygon,
    QgsProcessing,
    QgsProcessingParameterFeatureSink,
    QgsProcessingParameterNumber,
)

from ...core import ResectError
from .base import conventions_help, field, given, tr
from .compat import (
    FLAG_ADVANCED,
    NUMBER_DOUBLE,
    NUMBER_INTEGER,
    POINT_Z,
    POLYGON_Z,
    SOURCE_POINT,
    SOURCE_POLYGON,
)
from .pose_use import PoseAlgorithm, number, pose_help, push_notes

DEFAULT_SAMPLES = 16


class FootprintAlgorithm(PoseAlgorithm):
    HEIGHT, SAMPLES, MAX_DISTANCE = "HEIGHT", "SAMPLES", "MAX_DISTANCE"
    OUTPUT, CAMERA = "OUTPUT", "CAMERA"

    def name(self):
        return "footprint"

    def displayName(self):
        return tr("Image footprint on the ground")

    def tags(self):
        return tr("photogrammetry,footprint,coverage,camera position,dem,exterior orientation").split(",")

    def shortHelpString(self):
        return tr(
            "The polygon where the rays of the image border meet the DEM — or, without a DEM, the level "
            "surface Z = HEIGHT of the report's CRS (default the control's mean height, from the "
            "report) — and the projection centre, as <code>resect footprint</code> does, in the "
            "report's CRS.<br>"
            "SAMPLES border points per side, corners included, in the order top, right, bottom, left. "
            "With a DEM a border ray that misses it (above the horizon, past its edge) gives the point "
            "where its track leaves the DEM's extent: the footprint reaches the edge of what the DEM "
            "knows. Without a DEM a ray that does not come down to the surface within MAX_DISTANCE "
            "(default 50 times the camera's height above it) is cut there.<br>"
            "<b>Outputs</b>: the footprint (PolygonZ: image, surface, vertices, cut_at_dem_edge, "
            "cut_at_distance) and the camera (PointZ: image, X, Y, Z).<br>"
        ) + pose_help() + conventions_help()

    def initAlgorithm(self, config=None):
        self.add_report()
        self.add_dem(optional=True)
        self.add(QgsProcessingParameterNumber(
            self.HEIGHT, tr("Without a DEM: the ground's height Z (empty: the control's mean height)"),
            NUMBER_DOUBLE, optional=True))
        samples = QgsProcessingParameterNumber(self.SAMPLES, tr("Border points per side"), NUMBER_INTEGER,
                                               defaultValue=DEFAULT_SAMPLES, optional=True)
        distance = QgsProcessingParameterNumber(
            self.MAX_DISTANCE, tr("Without a DEM: cut rays at this distance (m; empty: 50 × the camera's "
                                  "height above the surface)"), NUMBER_DOUBLE, optional=True)
        for p in (samples, distance):
            p.setFlags(p.flags() | FLAG_ADVANCED)
            self.add(p)
        self.add(QgsProcessingParameterFeatureSink(
            self.OUTPUT, tr("Footprint"), SOURCE_POLYGON, defaultValue=QgsProcessing.TEMPORARY_OUTPUT,
            optional=True))
        self.add(QgsProcessingParameterFeatureSink(
            self.CAMERA, tr("Camera position"), SOURCE_POINT, defaultValue=QgsProcessing.TEMPORARY_OUTPUT,
            optional=True))

    def check(self, parameters, context):
        pose, crs = self.report(parameters, context)
        has_dem = self.dem_source(parameters, context) is not None
        self.dem_options(parameters, context)
        height = number(self, parameters, self.HEIGHT, context)
        distance = number(self, parameters, self.MAX_DISTANCE, context)
        if has_dem and (height is not None or distance is not None):
            name = self.HEIGHT if height is not None else self.MAX_DISTANCE
            raise ResectError(f"{name}: applies without a DEM; give a DEM or {name}, not both", field=name)
        if distance is not None and not distance > 0:
            raise ResectError(f"MAX_DISTANCE: must be a positive number of metres, got {distance}",
                              field="max_distance")
        samples = number(self, parameters, self.SAMPLES, context, integer=True) if given(
            parameters.get(self.SAMPLES)) else DEFAULT_SAMPLES
        if samples < 1:
            raise ResectError(f"SAMPLES: must be at least 1, got {samples}", field="samples")
        return pose, crs, {"height": height, "samples": samples, "max_distance": distance}

    def execute(self, parameters, context, feedback):
        from ...core.footprint import footprint, to_geojson

        pose, crs, options = self.check(parameters, context)
        feedback.setProgress(0)
        dem = self.read_dem(parameters, context, feedback)
        if feedback.isCanceled():
            return {}
        feedback.setProgress(30)
        fp = footprint(pose, dem, **options)
        push_notes(feedback, fp.notes)
        feedback.setProgress(80)
        polygon, camera = to_geojson(fp)["features"]
        props = polygon["properties"]
        outputs = {}
        fields = QgsFields()
        fields.append(field("image", "string"))
        fields.append(field("surface", "string"))
        for name in ("vertices", "cut_at_dem_edge", "cut_at_distance"):
            fields.append(field(name, "int"))
        sink, dest = self.parameterAsSink(parameters, self.OUTPUT, context, fields, POLYGON_Z, crs)
        if sink is not None:
            ring = QgsLineString([QgsPoint(*xyz) for xyz in polygon["geometry"]["coordinates"][0]])
            shape = QgsPolygon()
            shape.setExteriorRing(ring)
            f = QgsFeature(fields)
            f.setGeometry(QgsGeometry(shape))
            f.setAttributes([props["image"], props["surface"], props["vertices"], props["cut_at_dem_edge"],
                             props["cut_at_distance"]])
            self.add_feature(sink, f, parameters, self.OUTPUT)
            outputs[self.OUTPUT] = dest
        fields = QgsFields()
        fields.append(field("image", "string"))
        for name in ("X", "Y", "Z"):
            fields.append(field(name, "double"))
        sink, dest = self.parameterAsSink(parameters, self.CAMERA, context, fields, POINT_Z, crs)
        if sink is not None:
            X, Y, Z = camera["geometry"]["coordinates"]
            f = QgsFeature(fields)
            f.setGeometry(QgsGeometry(QgsPoint(X, Y, Z)))
            f.setAttributes([camera["properties"]["image"], X, Y, Z])
            self.add_feature(sink, f, parameters, self.CAMERA)
            outputs[self.CAMERA] = dest
        feedback.setProgress(100)
        feedback.pushInfo(tr("footprint on {}: {} vertices, {} cut at the DEM's edge, {} cut at the "
                             "distance").format(props["surface"], props["vertices"], props["cut_at_dem_edge"],
                                                props["cut_at_distance"]))
        return outputs
