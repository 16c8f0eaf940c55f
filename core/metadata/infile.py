"""The image's own metadata, edited by the project's code: JPEG APP1 segments and GeoTIFF tags.

JPEG (without pyexiv2, a stock QGIS): the XMP APP1 segment is replaced or inserted
(:func:`.jpeg.with_xmp`) and the EXIF GPS IFD rewritten inside the EXIF segment
(:func:`.jpeg.edit_exif`); every other byte of the file is copied.

GeoTIFF (always, with or without pyexiv2): one :func:`.tiff.rewrite` of IFD0 sets the XMP tag
(700), GDAL's GDAL_METADATA tag (42112: the ``EXTERIOR_ORIENTATION`` domain, and the
``EXIF_GPS*`` copies GDAL keeps in its default domain updated) and the GPS IFD together.
Strips and tiles are not touched, so the decoded pixels are the same by construction.  GDAL
(and exiv2) append a new XMP packet and leave the old one where it was, first in the file,
where OpenDroneMap and OpenSfM look; here every packet the structure no longer reaches is
zeroed, so the file holds one packet.
"""

from __future__ import annotations

import os
from typing import Dict, List, Optional
from xml.dom import minidom
from xml.parsers.expat import ExpatError

from . import exif, gdal_domain, jpeg, tiff
from .xmp import has_dtd


def in_file_state(path, kind: str) -> dict:
    """{"packet", "make", "gps" {exiv2 key: text}, "gdal_gps" {EXIF_GPS…: text}, "gdal_md"} of a JPEG/TIFF."""
    out = {"packet": None, "make": "", "gps": {}, "gdal_gps": {}, "gdal_md": None}
    if kind not in ("jpeg", "tiff"):
        return out
    tags = exif.file_tags(path)
    out["make"] = exif.make(tags)
    out["gps"] = exif.gps_text(tags)
    if kind == "jpeg":
        with open(path, "rb") as fh:
            packet = jpeg.xmp_packet(fh.read(), source=os.fspath(path))
        out["packet"] = None if packet is None else packet.decode("utf-8", "replace")
    elif tags is not None:
        ifd0 = tags["ifd0"]
        if tiff.XMP_TAG in ifd0:
            out["packet"] = ifd0[tiff.XMP_TAG].raw.decode("utf-8", "replace")
        if tiff.GDAL_METADATA in ifd0:
            md = ifd0[tiff.GDAL_METADATA].raw.split(b"\x00", 1)[0].decode("utf-8", "replace")
            out["gdal_md"] = md
            out["gdal_gps"] = _default_gps(md)
    return out


def _default_gps(md_text: str) -> Dict[str, str]:
    """The default-domain ``EXIF_GPS*`` items of a GDAL_METADATA text."""
    if has_dtd(md_text):
        return {}
    try:
        doc = minidom.parseString(md_text.strip("\x00").encode("utf-8"))
    except ExpatError:
        return {}
    out = {}
    for item in doc.getElementsByTagName("Item"):
        name = item.getAttribute("name")
        default = not item.getAttribute("domain") and not item.hasAttribute("sample")
        if name.startswith("EXIF_GPS") and default:
            out[name] = "".join(t.data for t in item.childNodes if t.nodeType == t.TEXT_NODE)
    return out


def edit_jpeg(path, packet: Optional[str], gps: Optional[Dict[str, Optional[str]]]) -> None:
    """Put ``packet`` and the GPS tags ({exiv2 key: text | None}) into the JPEG at ``path``."""
    with open(path, "rb") as fh:
        data = fh.read()
    source = os.fspath(path)
    if gps:
        block = jpeg.exif_block(data, source)
        endian = ">" if block is not None and block[:2] == b"MM" else "<"
        values, remove = exif.binary(gps, endian)
        data = jpeg.edit_exif(data, values, remove, source)
    if packet is not None:
        data = jpeg.with_xmp(data, packet.encode("utf-8"), source)
    with open(path, "wb") as fh:
        fh.write(data)


def edit_tiff(path, md_text, packet: Optional[str], gps: Optional[Dict[str, Optional[str]]]) -> List[int]:
    """One IFD0 rewrite: GDAL_METADATA text (None: leave; '' : remove), XMP packet, GPS tags.

    Returns the offsets of XMP packets still in the file that the structure uses (not ours).
    """
    source = os.fspath(path)
    with open(path, "r+b") as fh:
        t = tiff.Tiff(fh, source)
        set_tags, remove = {}, []
        if packet is not None:
            set_tags[tiff.XMP_TAG] = tiff.value(tiff.BYTE, packet.encode("utf-8"), t.e)
        if md_text is not None:
            if md_text:
                set_tags[tiff.GDAL_METADATA] = tiff.value(tiff.ASCII, md_text, t.e)
            else:
                remove.append(tiff.GDAL_METADATA)
        values = gone = None
        if gps:
            values, gone = exif.binary(gps, t.e)
        tiff.rewrite(fh, set_tags, remove, gps=values, gps_remove=gone or (), source=source)
        t = tiff.Tiff(fh, source)
        keep = (0, 0)
        xmp_entry = t.tags().get(tiff.XMP_TAG)
        if xmp_entry is not None and xmp_entry.offset is not None:
            keep = (xmp_entry.offset, xmp_entry.offset + len(xmp_entry.raw))
        return tiff.blank_foreign_packets(fh, keep, source)


def first_packet(path) -> Optional[bytes]:
    """The bytes from the first ``<x:xmpmeta`` to its ``</x:xmpmeta>``: what OpenDroneMap and OpenSfM read."""
    with open(path, "rb") as fh:
        found = tiff.find_packets(fh)
        if not found:
            return None
        s, e = found[0]
        fh.seek(s)
        raw = fh.read(e - s)
    a, b = raw.find(b"<x:xmpmeta"), raw.find(b"</x:xmpmeta")
    return raw[a:raw.find(b">", b) + 1]


def tiff_md(md_text, items, gdal_gps_new, source) -> Optional[str]:
    """GDAL_METADATA text for :func:`edit_tiff` ('' = remove the tag)."""
    text = gdal_domain.tiff_metadata(md_text, items, gdal_gps_new, source)
    return "" if text is None else text
