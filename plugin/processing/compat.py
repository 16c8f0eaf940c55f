"""Processing enums that moved between QGIS 3.22 and 3.36+/QGIS 4, resolved once, fully scoped."""

from qgis.core import (
    Qgis,
    QgsCoordinateReferenceSystem,
    QgsFeatureSink,
    QgsProcessing,
    QgsProcessingParameterDefinition,
    QgsProcessingParameterNumber,
    QgsWkbTypes,
)

from ..compat import GEOM_NULL, GEOM_POINT, GEOM_UNKNOWN  # noqa: F401 - re-exported for the algorithms

if hasattr(Qgis, "ProcessingSourceType"):  # QGIS >= 3.36
    SOURCE_VECTOR = Qgis.ProcessingSourceType.Vector
    SOURCE_POINT = Qgis.ProcessingSourceType.VectorPoint
    SOURCE_POLYGON = Qgis.ProcessingSourceType.VectorPolygon
    SOURCE_FILE = Qgis.ProcessingSourceType.File
    NUMBER_DOUBLE = Qgis.ProcessingNumberParameterType.Double
    NUMBER_INTEGER = Qgis.ProcessingNumberParameterType.Integer
    FLAG_ADVANCED = Qgis.ProcessingParameterFlag.Advanced
else:  # QGIS 3.22 .. 3.34
    SOURCE_VECTOR = QgsProcessing.SourceType.TypeVector
    SOURCE_POINT = QgsProcessing.SourceType.TypeVectorPoint
    SOURCE_POLYGON = QgsProcessing.SourceType.TypeVectorPolygon
    SOURCE_FILE = QgsProcessing.SourceType.TypeFile
    NUMBER_DOUBLE = QgsProcessingParameterNumber.Type.Double
    NUMBER_INTEGER = QgsProcessingParameterNumber.Type.Integer
    FLAG_ADVANCED = QgsProcessingParameterDefinition.Flag.FlagAdvanced

# QGIS >= 3.30 has Qgis.WkbType
POINT_Z = Qgis.WkbType.PointZ if hasattr(Qgis, "WkbType") else QgsWkbTypes.Type.PointZ
POLYGON_Z = Qgis.WkbType.PolygonZ if hasattr(Qgis, "WkbType") else QgsWkbTypes.Type.PolygonZ

if hasattr(Qgis, "CrsWktVariant"):  # QGIS >= 3.36
    WKT2 = Qgis.CrsWktVariant.Wkt2_2019
else:
    WKT2 = QgsCoordinateReferenceSystem.WktVariant.WKT2_2019

FAST_INSERT = QgsFeatureSink.Flag.FastInsert
