"""Camera values from an image's EXIF as GDAL shows it (default metadata domain, ``EXIF_*``).

- focal length: ``EXIF_FocalLength`` (mm);
- pixel size: ``EXIF_FocalPlaneXResolution`` / ``YResolution`` pixels per
  ``EXIF_FocalPlaneResolutionUnit`` (2 inch, 3 cm; 4 mm and 5 µm as some cameras write),
  referring to an image ``EXIF_PixelXDimension`` wide: a resized copy scales the pixel;
- else an estimate from ``EXIF_FocalLengthIn35mmFilm`` (36 mm wide frame);
- width/height: the raster's own size.

:func:`camera_from_exif` is pure (dict in, dict out) so it is tested without GDAL files.
"""

from __future__ import annotations

import contextlib
import math
import re
from typing import Optional

_UNIT_MM = {1: None, 2: 25.4, 3: 10.0, 4: 1.0, 5: 0.001}
_NUMBER = re.compile(r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?")


def exif_number(value) -> Optional[float]:
    """'(153.24)', '153.24', '35/1', '(4000) (3000)' (first) → float; None when not a number."""
    if value is None:
        return None
    text = str(value).strip()
    frac = re.fullmatch(r"\(?\s*(\d+)\s*/\s*(\d+)\s*\)?", text)
    if frac:
        num, den = float(frac.group(1)), float(frac.group(2))
        return num / den if den else None
    m = _NUMBER.search(text)
    if not m:
        return None
    v = float(m.group(0))
    return v if math.isfinite(v) else None


def camera_from_exif(metadata: dict, width: int, height: int) -> dict:
    """A partial camera dict (the camera JSON's keys) plus ``"sources"`` naming the tags used."""
    md = {str(k): v for k, v in (metadata or {}).items()}
    out = {"width": int(width), "height": int(height)}
    sources = []
    f = exif_number(md.get("EXIF_FocalLength"))
    if f and f > 0:
        out["focal_length"] = f
        sources.append("EXIF_FocalLength")
    unit = exif_number(md.get("EXIF_FocalPlaneResolutionUnit"))
    unit_mm = _UNIT_MM.get(int(unit)) if unit is not None and float(unit).is_integer() else None
    xres = exif_number(md.get("EXIF_FocalPlaneXResolution"))
    yres = exif_number(md.get("EXIF_FocalPlaneYResolution")) or xres
    if unit_mm and xres and xres > 0 and yres > 0:
        px, py = unit_mm / xres, unit_mm / yres
        # the resolution is of the image the camera wrote; a resized copy has bigger pixels
        ew = exif_number(md.get("EXIF_PixelXDimension"))
        eh = exif_number(md.get("EXIF_PixelYDimension"))
        if ew and ew > 0 and width and int(ew) != int(width):
            px *= ew / width
        if eh and eh > 0 and height and int(eh) != int(height):
            py *= eh / height
        out["pixel_size"] = [px, py]
        sources += ["EXIF_FocalPlaneXResolution", "EXIF_FocalPlaneResolutionUnit"]
    elif f and width:
        f35 = exif_number(md.get("EXIF_FocalLengthIn35mmFilm"))
        if f35 and f35 > 0:
            p = 36.0 * f / f35 / max(width, height)
            out["pixel_size"] = [p, p]
            sources.append("EXIF_FocalLengthIn35mmFilm")
    out["sources"] = sources
    return out


def read_exif_camera(path: str) -> Optional[dict]:
    """:func:`camera_from_exif` of the file at ``path`` through GDAL; None when GDAL cannot open it."""
    try:
        from osgeo import gdal
    except ImportError:  # pragma: no cover - QGIS always ships GDAL
        return None
    with quiet_gdal():
        try:
            ds = gdal.Open(path)
        except RuntimeError:  # with gdal.UseExceptions()
            ds = None
        if ds is None:
            return None
        md = ds.GetMetadata() or {}
        return camera_from_exif(md, ds.RasterXSize, ds.RasterYSize)


@contextlib.contextmanager
def quiet_gdal():
    """Silence GDAL's stderr messages for a moment (the caller checks the outcome itself)."""
    try:
        from osgeo import gdal
    except ImportError:  # pragma: no cover
        yield
        return
    gdal.PushErrorHandler("CPLQuietErrorHandler")
    try:
        yield
    finally:
        gdal.PopErrorHandler()
