"""Processing algorithm ``resect:ortho``: the image orthorectified onto a DEM (``resect ortho``).

The adapter over :func:`resect.core.ortho.orthorectify`, which writes the GeoTIFF atomically.
"""

from __future__ import annotations

import os

from qgis.core import (
    QgsProcessing,
    QgsProcessingOutputNumber,
    QgsProcessingParameterEnum,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterDestination,
    QgsProcessingParameterRasterLayer,
)

from ...core import ResectError
from .base import conventions_help, given, tr
from .compat import FLAG_ADVANCED, NUMBER_DOUBLE
from .pose_use import PoseAlgorithm, number, pose_help, push_notes

COMPRESSIONS = ("DEFLATE", "ZSTD", "LZW", "LZMA", "NONE")


class OrthoAlgorithm(PoseAlgorithm):
    IMAGE, RESOLUTION, COMPRESS, OUTPUT = "IMAGE", "RESOLUTION", "COMPRESS", "OUTPUT"
    ENUMS = {"COMPRESS": COMPRESSIONS}

    def name(self):
        return "ortho"

    def displayName(self):
        return tr("Orthorectify the image")

    def tags(self):
        return tr("photogrammetry,orthophoto,orthorectification,dem,oblique,cog,geotiff").split(",")

    def shortHelpString(self):
        return tr(
            "Resamples the raw image onto a map grid of the report's CRS through the DEM and the solved "
            "pose, as <code>resect ortho</code> does: a Cloud-Optimised GeoTIFF (tiled, compressed, "
            "with overviews) holding the image's bands plus a last band, <b>1</b> = ground seen in the "
            "image, <b>2</b> = ground hidden behind terrain (occluded: never filled with the pixels of "
            "the hill in front of it), no data outside the image or the DEM. Each map pixel's source "
            "pixel is computed exactly (collinearity, distortion); Resect's own compiled kernel "
            "interpolates the image bilinearly at those points (GDAL reads the image and writes the "
            "COG).<br>"
            "<b>Image</b>: the raw photo the report's pose belongs to (its size must be the camera's). "
            "<b>Resolution</b>: the ground pixel in metres; empty: the image's median ground sampling "
            "distance, coarser where the map would exceed twice the image's pixel count.<br>"
        ) + pose_help() + conventions_help()

    def initAlgorithm(self, config=None):
        self.add(QgsProcessingParameterRasterLayer(self.IMAGE, tr("Image (the raw photo)")))
        self.add_report()
        self.add_dem(optional=False)
        self.add(QgsProcessingParameterNumber(
            self.RESOLUTION, tr("Ground pixel (m; empty: the image's ground sampling distance)"),
            NUMBER_DOUBLE, optional=True))
        p = QgsProcessingParameterEnum(self.COMPRESS, tr("GeoTIFF compression"), options=list(COMPRESSIONS),
                                       defaultValue=COMPRESSIONS[0], usesStaticStrings=True)
        p.setFlags(p.flags() | FLAG_ADVANCED)
        self.add(p)
        self.add(QgsProcessingParameterRasterDestination(
            self.OUTPUT, tr("Orthophoto"), defaultValue=QgsProcessing.TEMPORARY_OUTPUT))
        for name, label in (("WIDTH", tr("Columns")), ("HEIGHT", tr("Rows")),
                            ("RESOLUTION_M", tr("Ground pixel (m)")), ("SEEN", tr("Map pixels seen")),
                            ("HIDDEN", tr("Map pixels hidden behind terrain"))):
            self.add(QgsProcessingOutputNumber(name, label))

    def _image(self, parameters, context) -> str:
        layer = self.parameterAsRasterLayer(parameters, self.IMAGE, context)
        if layer is None or not layer.isValid():
            raise ResectError(f"IMAGE: cannot open {parameters.get(self.IMAGE)!r} as a raster layer",
                              field="IMAGE")
        if layer.providerType() != "gdal":
            raise ResectError(f"IMAGE: the layer {layer.name()!r} is a {layer.providerType()} layer; the "
                              "image must be a raster GDAL reads (a file)", field="IMAGE")
        return layer.source()

    def check(self, parameters, context):
        pose, _ = self.report(parameters, context)
        image = self._image(parameters, context)
        if self.dem_source(parameters, context) is None:
            raise ResectError("DEM: a DEM is needed", field="DEM")
        self.dem_options(parameters, context)
        resolution = number(self, parameters, self.RESOLUTION, context)
        if resolution is not None and not resolution > 0:
            raise ResectError(f"RESOLUTION: must be a positive number of metres, got {resolution}",
                              field="resolution")
        compress = self.parameterAsEnumString(parameters, self.COMPRESS, context) if given(
            parameters.get(self.COMPRESS)) else COMPRESSIONS[0]
        return pose, image, resolution, compress

    def execute(self, parameters, context, feedback):
        from ...core.ortho import orthorectify

        pose, image, resolution, compress = self.check(parameters, context)
        out = self.parameterAsOutputLayer(parameters, self.OUTPUT, context)
        if os.path.splitext(out)[1].lower() not in (".tif", ".tiff"):
            raise ResectError(f"OUTPUT: {out}: the orthophoto is a GeoTIFF (.tif)", path=out, field="OUTPUT")
        feedback.setProgress(0)
        dem = self.read_dem(parameters, context, feedback)
        if feedback.isCanceled():
            return {}
        feedback.setProgress(20)
        res = orthorectify(image, pose, dem, resolution, out, compress=compress)
        push_notes(feedback, res.notes)
        feedback.setProgress(100)
        c = res.counts
        feedback.pushInfo(tr("wrote {}: {} × {} pixels of {} m, {} seen, {} hidden behind terrain").format(
            res.path, res.size[0], res.size[1], f"{res.resolution_m:g}", c["seen"], c["hidden"]))
        return {self.OUTPUT: res.path, "WIDTH": res.size[0], "HEIGHT": res.size[1],
                "RESOLUTION_M": res.resolution_m, "SEEN": c["seen"], "HIDDEN": c["hidden"]}
