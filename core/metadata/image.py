"""Opening images through GDAL, telling what they are, and fingerprinting their pixels.

GDAL is imported here (and only in this package), lazily: the headless core runs without it.
The fingerprints prove that a metadata write did not re-encode anything: the decoded pixels of
every band, and for JPEG the compressed codestream (every segment but APPn/COM, and the scan
data to the end of the file), for PNG every chunk but the text/EXIF/time chunks.
"""

from __future__ import annotations

import hashlib
import os
import re
import struct
import threading
import zlib
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Optional, Tuple

from ..errors import ResectError
from ..i18n import N_

# drivers whose metadata cannot live in a PAM sidecar beside one file
_UNSUPPORTED = {"VRT": "a VRT keeps its metadata in its own XML; write to the source image instead",
                "MEM": "an in-memory dataset", "DERIVED": "a derived dataset",
                "GTI": "a tile index", "GPKG": "a GeoPackage raster table (several rasters in a database)",
                "PostGISRaster": "a database raster"}
_KINDS = {"GTiff": "tiff", "COG": "tiff", "JPEG": "jpeg", "PNG": "png"}


def _module():
    try:
        from osgeo import gdal as _gdal
    except ImportError:
        raise ResectError(N_("image metadata needs GDAL's Python bindings (osgeo); install python3-gdal"),
                          field="gdal") from None
    return _gdal


def gdal():
    """The osgeo.gdal module with exceptions on, or a ResectError saying it is missing."""
    _gdal = _module()
    _gdal.UseExceptions()
    return _gdal


@contextmanager
def gdal_exceptions():
    """GDAL with exceptions on for the duration of one API call, the caller's setting restored.

    QGIS and its other plugins run GDAL without exceptions; switching them on for good from a
    plugin would change their behaviour.
    """
    g = _module()
    before = g.GetUseExceptions()
    g.UseExceptions()
    try:
        yield g
    finally:
        if not before:
            g.DontUseExceptions()


# GDAL's own messages -------------------------------------------------------------------------
# One handler object for the life of the process, pushed for every block: GDAL 3.6's bindings keep
# a raw pointer to whatever Python object was on top of the handler stack when
# UseExceptions()/DontUseExceptions() switched (they copy it as the global handler's user data),
# so a handler made per block could be freed while GDAL still points at it.  The collectors
# of the blocks are a stack per thread, like GDAL's own handler stack.
_SINKS = threading.local()
_ADVICE = re.compile(r"\s*\(this warning can be turned as an error by setting \w+ to TRUE\)$")


def _collect(level, number, message):
    """The handler GDAL calls: append one line to the innermost block's list; never raises."""
    try:
        stack = getattr(_SINKS, "stack", None)
        if not stack or level < 2:  # CE_None (0) and CE_Debug (1) are not messages for the user
            return
        text = _ADVICE.sub("", " ".join(str(message).split()))
        stack[-1].append(text)
    except BaseException:  # noqa: BLE001 - an exception here would be left pending inside GDAL
        pass


@contextmanager
def gdal_messages():
    """GDAL's own messages (libjpeg's and libtiff's too) collected, not printed, within a block.

    GDAL prints its warnings ("Warning 1: libjpeg: Premature end of JPEG file") on stderr
    itself, before and beside the tool's one line.  A handler pushed here takes them instead;
    errors still raise as exceptions where exceptions are on.  Blocks nest (the innermost
    collects) and are per thread (GDAL's handler stack is).  Without GDAL, nothing happens.

    Yields
    ------
    list of str
        Filled with the warnings and errors GDAL reports inside the block, one line each, in
        order, without GDAL's advice on its configuration options.
    """
    collected = []
    try:
        from osgeo import gdal as _gdal
    except ImportError:
        yield collected
        return
    stack = getattr(_SINKS, "stack", None)
    if stack is None:
        stack = _SINKS.stack = []
    stack.append(collected)
    try:
        _gdal.PushErrorHandler(_collect)
    except BaseException:
        stack.pop()
        raise
    try:
        yield collected
    finally:
        _gdal.PopErrorHandler()
        stack.pop()


@dataclass(frozen=True)
class ImageInfo:
    path: str
    driver: str
    kind: str            # tiff | jpeg | png | other
    width: int
    height: int
    bands: int
    cog: bool = False
    bigtiff: bool = False

    @property
    def in_file_gdal(self) -> bool:
        """GDAL keeps custom domains in the file itself only for (non-COG) GeoTIFF."""
        return self.kind == "tiff" and not self.cog


def inspect(path) -> ImageInfo:
    """Open ``path`` read-only; ResectError if it is missing, not an image or unsupported."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise ResectError(N_("{path}: no such file").format(path=path), path=path)
    if os.path.isdir(path):
        raise ResectError(N_("{path}: is a folder, not an image").format(path=path), path=path)
    g = gdal()
    try:
        ds = g.OpenEx(path, g.OF_RASTER | g.OF_READONLY)
    except RuntimeError:
        ds = None
    if ds is None:
        raise ResectError(N_("{path}: not an image GDAL can read").format(path=path), path=path)
    try:
        driver = ds.GetDriver().ShortName
        if driver in _UNSUPPORTED:
            raise ResectError(N_("{path}: unsupported format {driver} ({reason})").format(
                                  path=path, driver=driver, reason=_UNSUPPORTED[driver]), path=path)
        if ds.RasterCount == 0:
            raise ResectError(N_("{path}: no raster bands (a container of subdatasets?); unsupported").format(
                                  path=path), path=path)
        files = ds.GetFileList() or []
        if not files or os.path.abspath(files[0]) != os.path.abspath(path):
            raise ResectError(N_("{path}: unsupported format {driver} (not a single image file)").format(
                                  path=path, driver=driver), path=path)
        kind = _KINDS.get(driver, "other")
        cog = kind == "tiff" and (ds.GetMetadataItem("LAYOUT", "IMAGE_STRUCTURE") or "").upper() == "COG"
        bigtiff = False
        if kind == "tiff":
            with open(path, "rb") as fh:
                bigtiff = fh.read(4) in (b"II+\x00", b"MM\x00+")
        return ImageInfo(path, driver, kind, ds.RasterXSize, ds.RasterYSize, ds.RasterCount, cog, bigtiff)
    finally:
        ds = None


def decoded_hash(path) -> str:
    """SHA-256 of every band's decoded pixels (with sizes and data types)."""
    g = gdal()
    ds = g.Open(os.fspath(path))
    try:
        return _pixels_hash(ds)
    finally:
        ds = None


def _pixels_hash(ds) -> str:
    h = hashlib.sha256()
    h.update(struct.pack("<3q", ds.RasterXSize, ds.RasterYSize, ds.RasterCount))
    for b in range(1, ds.RasterCount + 1):
        band = ds.GetRasterBand(b)  # used only while ds is held: a band does not keep it open
        h.update(struct.pack("<q", band.DataType))
        step = max(1, (1 << 24) // max(1, ds.RasterXSize * 8))
        for row in range(0, ds.RasterYSize, step):
            n = min(step, ds.RasterYSize - row)
            h.update(band.ReadRaster(0, row, ds.RasterXSize, n))
    return h.hexdigest()


def verify_decodes(path, kind: str) -> str:
    """Decode the whole image before anything is written; return :func:`decoded_hash`.

    A truncated or damaged image is refused, not given metadata: a JPEG's or PNG's structure
    must run to its end marker (EOI, IEND), and every pixel must decode without GDAL, libjpeg,
    libpng or libtiff reporting anything — GDAL carries on past libjpeg's "Premature end of
    JPEG file" with grey rows, so its warnings count as failures here.  What GDAL says while
    merely opening the file (odd tags of an intact TIFF) is not a decoding problem and is left
    to the caller's :func:`gdal_messages`.

    Raises
    ------
    ResectError
        Naming the file and the first thing that went wrong.
    """
    path = os.fspath(path)
    problem = structure_problem(path, kind)
    if problem is None:
        g = gdal()
        ds = g.Open(path)
        try:
            with gdal_messages() as messages:
                try:
                    digest = _pixels_hash(ds)
                except RuntimeError as exc:
                    messages.append(" ".join(str(exc).split()))
        finally:
            ds = None
        if not messages:
            return digest
        problem = messages[0]
    raise ResectError(N_("{path}: the image does not decode completely ({problem}): truncated or damaged; "
                         "nothing was changed").format(path=path, problem=problem),
                      path=path, code="damaged_image")


def structure_problem(path, kind: str) -> Optional[str]:
    """What keeps a JPEG's or PNG's file structure from running to its end marker (EOI, IEND),
    or None (for other kinds too): the first check of :func:`verify_decodes`."""
    if kind not in ("jpeg", "png"):
        return None
    with open(path, "rb") as fh:
        data = fh.read()
    from .jpeg import end_problem

    return end_problem(data) if kind == "jpeg" else png_problem(data)


def png_problem(data: bytes) -> Optional[str]:
    """What is wrong with a PNG's chunk structure (a chunk past the end, a bad CRC, no IEND), or None."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return N_("no PNG signature")
    i = 8
    while i + 12 <= len(data):
        (length,) = struct.unpack(">I", data[i:i + 4])
        ctype = data[i + 4:i + 8]
        if i + 12 + length > len(data):
            break
        (crc,) = struct.unpack(">I", data[i + 8 + length:i + 12 + length])
        if zlib.crc32(data[i + 4:i + 8 + length]) != crc:
            return N_("the CRC of the {chunk!r} chunk at byte {i} does not match").format(
                       chunk=ctype.decode("latin-1"), i=i)
        if ctype == b"IEND":
            return None
        i += 12 + length
    return N_("the file ends at byte {n} inside its chunks, before the IEND chunk").format(
               n=len(data))


def jpeg_codestream_hash(data: bytes) -> str:
    """SHA-256 of a JPEG without its APPn/COM segments: tables, frame header and the scan data."""
    if data[:2] != b"\xff\xd8":
        raise ResectError(N_("not a JPEG file (no SOI marker)"), field="jpeg")
    h = hashlib.sha256()
    i = 2
    n = len(data)
    while i < n:
        if data[i] != 0xFF:
            raise ResectError(N_("corrupt JPEG: marker expected"), field="jpeg")
        marker = data[i + 1]
        if marker == 0xFF:  # fill byte
            i += 1
            continue
        if marker == 0xDA:  # start of scan: the rest is entropy-coded data and further scans
            h.update(data[i:])
            return h.hexdigest()
        if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7:
            i += 2
            continue
        (length,) = struct.unpack(">H", data[i + 2:i + 4])
        segment = data[i:i + 2 + length]
        if not (0xE0 <= marker <= 0xEF or marker == 0xFE):
            h.update(segment)
        i += 2 + length
    raise ResectError(N_("corrupt JPEG: no scan data"), field="jpeg")


_PNG_META = {b"tEXt", b"zTXt", b"iTXt", b"eXIf", b"tIME"}


def png_codestream_hash(data: bytes) -> str:
    """SHA-256 of every PNG chunk except the text/EXIF/time ones (IHDR, PLTE, iCCP, IDAT, …)."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ResectError(N_("not a PNG file"), field="png")
    h = hashlib.sha256()
    i = 8
    while i + 8 <= len(data):
        (length,) = struct.unpack(">I", data[i:i + 4])
        ctype = data[i + 4:i + 8]
        if ctype not in _PNG_META:
            h.update(data[i:i + 12 + length])
        i += 12 + length
        if ctype == b"IEND":
            break
    return h.hexdigest()


def codestream_hash(path, kind: str) -> Optional[str]:
    if kind not in ("jpeg", "png"):
        return None
    with open(path, "rb") as fh:
        data = fh.read()
    return jpeg_codestream_hash(data) if kind == "jpeg" else png_codestream_hash(data)


def file_state(path) -> Tuple[int, int, str]:
    """(size, mtime_ns, sha256) of a file: what 'changed on disk' compares."""
    st = os.stat(path)
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return st.st_size, st.st_mtime_ns, h.hexdigest()


def georeferencing(ds) -> tuple:
    """What must survive a metadata write besides the pixels."""
    gt = ds.GetGeoTransform(can_return_null=True)
    return (gt, ds.GetProjection(), ds.GetGCPCount(), ds.GetGCPProjection())


def domains(ds, skip=()) -> dict:
    """{domain: metadata} for every metadata domain except ``skip``."""
    out = {}
    for d in ds.GetMetadataDomainList() or []:
        if d in skip or d == "DERIVED_SUBDATASETS":
            continue
        out[d] = ds.GetMetadata(d) if not d.startswith("xml:") else ds.GetMetadata(d)
    return out
