"""The exterior orientation in the image's metadata, losslessly, and back; exports for blocks.

Python API (the command line and the plugin call these):

* :func:`write_metadata` (image, report dict or JSON path, backup=False, only=None) → summary of
  what was written where — the GDAL ``EXTERIOR_ORIENTATION`` domain, XMP (Resect namespace,
  Pix4D's ``Camera:``, the vendor tags readers prefer, :mod:`.vendor`), EXIF GPS (the EGM96
  altitude, :mod:`.geoid`) — and of every tag it changed; see :mod:`.writer`.
* :func:`read_metadata` (image) → the Resect result found in it and the approximate orientations
  cameras and drones write; see :mod:`.reader`.
* :func:`export` (reports, to, path) → OpenDroneMap geo.txt, Metashape CSV, GeoPose, STAC;
  see :mod:`.exports`.

GDAL (``osgeo``) is imported lazily, only here.  pyexiv2 is optional: with it a JPEG's EXIF and a
PNG's XMP go through exiv2; without it (a stock QGIS) a JPEG still gets XMP and EXIF GPS in the
file, by the project's own segment and TIFF-structure writers (:mod:`.infile`).
"""

from .exports import FORMATS, export
from .fields import DOMAIN
from .reader import read_metadata, to_text
from .writer import PARTS, write_metadata

__all__ = ["DOMAIN", "FORMATS", "PARTS", "export", "read_metadata", "to_text", "write_metadata"]
