"""JPEG APP1 segments (EXIF, XMP) edited without touching anything else, for a stock QGIS.

A JPEG is a run of marker segments up to the start of scan; EXIF and XMP are APP1 segments
told apart by their identifiers (``Exif\\0\\0``, ``http://ns.adobe.com/xap/1.0/\\0``).  The
functions here replace or insert one APP1 segment and copy every other byte — JFIF, ICC,
IPTC, MPF, the tables and the entropy-coded data — unchanged, so nothing is re-encoded.
"""

from __future__ import annotations

import io
import struct
from typing import List, Optional, Tuple

from ..errors import ResectError
from ..i18n import N_
from . import tiff

EXIF_ID = b"Exif\x00\x00"
XMP_ID = b"http://ns.adobe.com/xap/1.0/\x00"
MAX_PAYLOAD = 65535 - 2  # the segment length field counts itself


def segments(data: bytes, source: str = "JPEG") -> List[Tuple[int, int, int]]:
    """[(marker, start, end)] of the segments before the scan (start at the 0xFF of the marker)."""
    if data[:2] != b"\xff\xd8":
        raise ResectError(N_("{source}: not a JPEG file (no SOI marker); nothing was changed").format(
                              source=source), field="jpeg")
    out, i, n = [], 2, len(data)
    while i + 4 <= n:
        if data[i] != 0xFF:
            raise ResectError(N_("{source}: corrupt JPEG (no marker at byte {i}); nothing was "
                                 "changed").format(source=source, i=i),
                              field="jpeg")
        marker = data[i + 1]
        if marker == 0xFF:
            i += 1
            continue
        if marker == 0xDA:
            return out
        if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7:
            i += 2
            continue
        (length,) = struct.unpack(">H", data[i + 2:i + 4])
        if length < 2 or i + 2 + length > n:
            raise ResectError(N_("{source}: corrupt JPEG (a segment runs past the end); nothing "
                                 "was changed").format(source=source),
                              field="jpeg")
        out.append((marker, i, i + 2 + length))
        i += 2 + length
    raise ResectError(N_("{source}: corrupt JPEG (no scan data); nothing was changed").format(source=source),
                      field="jpeg")


def end_problem(data: bytes) -> Optional[str]:
    """What keeps a JPEG's compressed data from reaching its end-of-image marker, or None.

    Walks the segments and the entropy-coded scans (stuffed 0xFF00 bytes and restart markers
    belong to a scan; tables, further scans of a progressive image and other segments between
    them are skipped by their lengths) to the first EOI.  Data after the EOI (an MPF second
    image, a vendor trailer) is not looked at.
    """
    try:
        segs = segments(data)
    except ResectError as exc:
        return str(exc).split(": ", 1)[-1].replace("; nothing was changed", "")
    i, n = (segs[-1][2] if segs else 2), len(data)
    while True:
        j = data.find(b"\xff", i)
        while j >= 0 and j + 1 < n and data[j + 1] == 0xFF:  # fill bytes before a marker
            j += 1
        if j < 0 or j + 1 >= n:
            return N_("the compressed data ends at byte {n} without an end-of-image marker").format(n=n)
        marker = data[j + 1]
        if marker == 0xD9:
            return None
        if marker == 0x00 or 0xD0 <= marker <= 0xD7 or marker == 0x01:
            i = j + 2
            continue
        if j + 4 > n:
            return N_("the compressed data ends at byte {n} inside a marker").format(n=n)
        (length,) = struct.unpack(">H", data[j + 2:j + 4])
        if length < 2 or j + 2 + length > n:
            return N_("a segment at byte {j} runs past the end of the file ({n} bytes)").format(j=j, n=n)
        i = j + 2 + length


def _find(data, segs, ident) -> List[Tuple[int, int, int]]:
    return [s for s in segs if s[0] == 0xE1 and data[s[1] + 4:s[1] + 4 + len(ident)] == ident]


def exif_block(data: bytes, source: str = "JPEG") -> Optional[bytes]:
    """The TIFF structure inside the first EXIF APP1 segment, or None."""
    found = _find(data, segments(data, source), EXIF_ID)
    if not found:
        return None
    _, s, e = found[0]
    return bytes(data[s + 4 + len(EXIF_ID):e])


def xmp_packet(data: bytes, source: str = "JPEG") -> Optional[bytes]:
    """The standard XMP packet (first XMP APP1 segment), or None."""
    found = _find(data, segments(data, source), XMP_ID)
    if not found:
        return None
    _, s, e = found[0]
    return bytes(data[s + 4 + len(XMP_ID):e])


def _segment(ident: bytes, payload: bytes, what: str, source: str) -> bytes:
    body = ident + payload
    if len(body) > MAX_PAYLOAD - 2:
        raise ResectError(N_("{source}: the {what} would be {size} bytes, more than one JPEG segment "
                             "holds (64 KiB); nothing was changed").format(
                              source=source, what=what, size=len(body)), field="jpeg")
    return b"\xff\xe1" + struct.pack(">H", len(body) + 2) + body


def _insert_at(data, segs) -> int:
    """Where a new APP1 goes: after JFIF/JFXX (APP0) and an EXIF APP1, before everything else."""
    pos = 2
    for marker, s, e in segs:
        if marker == 0xE0 or (marker == 0xE1 and data[s + 4:s + 4 + len(EXIF_ID)] == EXIF_ID):
            pos = e
            continue
        break
    return pos


def with_xmp(data: bytes, packet: bytes, source: str = "JPEG") -> bytes:
    """``data`` with its standard XMP segment replaced by ``packet`` (or one inserted)."""
    segs = segments(data, source)
    new = _segment(XMP_ID, packet, "XMP packet", source)
    found = _find(data, segs, XMP_ID)
    if found:
        _, s, e = found[0]
        return data[:s] + new + data[e:]
    pos = _insert_at(data, segs)
    return data[:pos] + new + data[pos:]


def with_exif(data: bytes, block: bytes, source: str = "JPEG") -> bytes:
    """``data`` with its EXIF block replaced by ``block`` (or an EXIF segment inserted)."""
    segs = segments(data, source)
    new = _segment(EXIF_ID, block, "EXIF block", source)
    found = _find(data, segs, EXIF_ID)
    if found:
        _, s, e = found[0]
        return data[:s] + new + data[e:]
    pos = 2
    for marker, _s, e in segs:  # after JFIF, the first APP1
        if marker != 0xE0:
            break
        pos = e
    return data[:pos] + new + data[pos:]


def empty_exif(big_endian: bool = False) -> bytes:
    """A TIFF structure with an empty IFD0, for a JPEG without EXIF."""
    e = ">" if big_endian else "<"
    return (b"MM" if big_endian else b"II") + struct.pack(e + "HI", 42, 8) + struct.pack(e + "HI", 0, 0)


def edit_exif(data: bytes, gps: dict, gps_remove, source: str = "JPEG") -> bytes:
    """``data`` with the EXIF GPS IFD rewritten (:func:`tiff.rewrite`, nothing else moves)."""
    block = exif_block(data, source)
    fh = io.BytesIO(block if block is not None else empty_exif())
    tiff.rewrite(fh, {}, gps=gps, gps_remove=gps_remove, source=f"{source} (EXIF)")
    return with_exif(data, fh.getvalue(), source)
