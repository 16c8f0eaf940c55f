"""EXIF GPS tags of the projection centre: written with pyexiv2 or by the project's own code.

Written (GPS IFD, EXIF 2.32): GPSVersionID 2.3.0.0; GPSLatitude/GPSLongitude (degrees,
minutes, seconds to 1e-7″ ≈ 3 µm) with their Refs; GPSAltitude (mm) with GPSAltitudeRef 0
(above) or 1 (below sea level); GPSMapDatum "WGS-84"; GPSImgDirection with GPSImgDirectionRef
"T" (true north); GPSHPositioningError (metres, √((σX² + σY²)/2), the per-axis horizontal σ,
as the closest fraction with a 32-bit numerator: not rounded to the millimetre).

GPSAltitude is what EXIF defines: the height above sea level, i.e. the orthometric height
above the EGM96 geoid (:mod:`.geoid`), H = h − N from the WGS 84 ellipsoidal height of
``position_wgs84``.  Without the geoid grid GPSAltitude and its Ref are left as they were (an
ellipsoidal height is never written into a sea-level field) and the summary says so.

GPSImgDirection is the azimuth (clockwise from true north) of the optical axis — the direction
the camera looks, what phones and EXIF readers show.  For a view within 1° of the vertical
that azimuth is undefined; the tag is then left out (removed) and the summary says so.
(The azimuth of the top of the image is Pix4D's yaw, written as ``Camera:Yaw``.)

Without pyexiv2 (a stock QGIS) the same values go into the GPS IFD through :mod:`.tiff`,
which never moves an existing byte (MakerNotes with absolute offsets stay valid); the
libraries that would do it (piexif, exif) rebuild the whole EXIF block and handle JPEG only.
"""

from __future__ import annotations

import io
import math
import os
import re
from typing import Dict, Optional, Tuple

import numpy as np

from ..i18n import N_
from . import geoid as geoid_mod
from . import jpeg, tiff
from .orientation import ExteriorOrientation

GPS = "Exif.GPSInfo."
# exiv2 key → (GPS IFD tag, TIFF type)
GPS_TAGS = {"GPSVersionID": (0, tiff.BYTE),
            "GPSLatitudeRef": (1, tiff.ASCII), "GPSLatitude": (2, tiff.RATIONAL),
            "GPSLongitudeRef": (3, tiff.ASCII), "GPSLongitude": (4, tiff.RATIONAL),
            "GPSAltitudeRef": (5, tiff.BYTE), "GPSAltitude": (6, tiff.RATIONAL),
            "GPSImgDirectionRef": (16, tiff.ASCII), "GPSImgDirection": (17, tiff.RATIONAL),
            "GPSMapDatum": (18, tiff.ASCII), "GPSHPositioningError": (31, tiff.RATIONAL)}
OWNED = tuple(GPS + k for k in GPS_TAGS)
GPS_NAMES = {tag: name for name, (tag, _) in GPS_TAGS.items()}
_SEC_DEN = 10**7  # seconds to 1e-7″ (3 µm); 60e7 still fits the 32-bit numerator
_UNITS_PER_DEG = 3600 * _SEC_DEN
VERTICAL_LIMIT_DEG = 1.0


def dms(value: float) -> str:
    """|degrees| → 'd/1 m/1 s/10000000' (exact integer carry, never 60″)."""
    total = int(round(abs(value) * _UNITS_PER_DEG))
    d, rest = divmod(total, _UNITS_PER_DEG)
    m, s = divmod(rest, 60 * _SEC_DEN)
    return f"{d}/1 {m}/1 {s}/{_SEC_DEN}"


def rational(value: float, den: int) -> str:
    return f"{int(round(abs(value) * den))}/{den}"


def fine_rational(value: float) -> str:
    """|value| as n/d with the largest power-of-ten d (≤ 10⁹) whose n still fits 32 bits."""
    den = 10**9
    while den > 1 and abs(value) * den >= 2**32 - 1:
        den //= 10
    return rational(value, den)


def optical_azimuth(R_enu) -> Optional[float]:
    """Azimuth (degrees, clockwise from north) of the viewing direction −z; None near the vertical."""
    view = -np.asarray(R_enu, dtype=float)[:, 2]
    horizontal = math.hypot(view[0], view[1])
    if horizontal < math.sin(math.radians(VERTICAL_LIMIT_DEG)):
        return None
    return math.degrees(math.atan2(view[0], view[1])) % 360.0


def gps_tags(eo: ExteriorOrientation, height=None) -> Tuple[Dict[str, Optional[str]], list]:
    """({exiv2 key: text, or None to delete}, notes); keys left out are left as they are.

    ``height``: :func:`geoid.egm96`'s (H, N, model) of the centre, None without the grid.
    Empty without WGS 84 coordinates.
    """
    notes = []
    if not eo.has_crs or eo.wgs84 is None:
        return {}, ["EXIF GPS not written: the report has no CRS / WGS 84 position"]
    lat, lon, _ = eo.wgs84
    tags: Dict[str, Optional[str]] = {k: None for k in OWNED}
    tags[GPS + "GPSVersionID"] = "2 3 0 0"
    tags[GPS + "GPSLatitudeRef"] = "N" if lat >= 0 else "S"
    tags[GPS + "GPSLatitude"] = dms(lat)
    tags[GPS + "GPSLongitudeRef"] = "E" if lon >= 0 else "W"
    tags[GPS + "GPSLongitude"] = dms(lon)
    if height is not None:
        H, N, model = height
        tags[GPS + "GPSAltitudeRef"] = "0" if H >= 0 else "1"
        tags[GPS + "GPSAltitude"] = rational(H, 1000)
        notes.append(N_("EXIF GPSAltitude: orthometric height above the {model}, H = h - N with N = "
                        "{N:.3f} m").format(model=model, N=N))
    else:
        del tags[GPS + "GPSAltitudeRef"], tags[GPS + "GPSAltitude"]
        notes.append(geoid_mod.missing_note())
    tags[GPS + "GPSMapDatum"] = "WGS-84"
    if eo.R_enu is not None:
        az = optical_azimuth(eo.R_enu)
        if az is not None:
            tags[GPS + "GPSImgDirectionRef"] = "T"
            tags[GPS + "GPSImgDirection"] = rational(az, 10000)
        else:
            notes.append(N_("EXIF GPSImgDirection not written: the view is within {limit:g}° "
                            "of the vertical, where the azimuth of the optical axis is undefined").format(
                             limit=VERTICAL_LIMIT_DEG))
    sig = eo.sigma_metres()
    if sig is not None:
        tags[GPS + "GPSHPositioningError"] = fine_rational(sig[0])
    return tags, notes


def binary(tags: Dict[str, Optional[str]], endian: str):
    """pyexiv2-style {key: text | None} → ({GPS tag: (type, count, raw)}, [GPS tags to remove])."""
    out, remove = {}, []
    for key, text in tags.items():
        tag, typ = GPS_TAGS[key[len(GPS):]]
        if text is None:
            remove.append(tag)
        elif typ == tiff.ASCII:
            out[tag] = tiff.value(typ, text, endian)
        elif typ == tiff.RATIONAL:
            pairs = [tuple(int(x) for x in t.split("/")) for t in text.split()]
            out[tag] = tiff.value(typ, pairs, endian)
        else:
            out[tag] = tiff.value(typ, bytes(int(x) for x in text.split()), endian)
    return out, remove


# -- the tags of a file, without GDAL or exiv2 ---------------------------------------------------
def file_tags(path) -> Optional[dict]:
    """{"endian", "ifd0", "exif", "gps"} {tag: tiff.Entry} of a JPEG's EXIF block or a TIFF file.

    None when the file has no EXIF structure (or is neither); ResectError when it is damaged.
    """
    path = os.fspath(path)
    with open(path, "rb") as fh:
        head = fh.read(4)
        if head[:2] == b"\xff\xd8":
            fh.seek(0)
            block = jpeg.exif_block(fh.read(), source=path)
            if block is None:
                return None
            return _tags(tiff.Tiff(io.BytesIO(block), f"{path} (EXIF)"))
        if head[:2] in (b"II", b"MM"):
            return _tags(tiff.Tiff(fh, path))
    return None


def _tags(t: tiff.Tiff) -> dict:
    ifd0 = t.tags()
    return {"endian": t.e, "ifd0": ifd0, "exif": t.sub_ifd(ifd0, tiff.EXIF_IFD) or {},
            "gps": t.sub_ifd(ifd0, tiff.GPS_IFD) or {}}


def gps_text(tags: Optional[dict]) -> Dict[str, str]:
    """The GPS IFD of :func:`file_tags` as {exiv2 key: text} (what pyexiv2's read_exif gives)."""
    if not tags:
        return {}
    e = tags["endian"]
    return {GPS + GPS_NAMES.get(tag, f"0x{tag:04x}"): v.text(e) for tag, v in tags["gps"].items()}


def make(tags: Optional[dict]) -> str:
    """EXIF Make (IFD0), stripped; '' when absent."""
    if not tags or tiff.MAKE not in tags["ifd0"]:
        return ""
    return tags["ifd0"][tiff.MAKE].text(tags["endian"]).strip()


def capture_time(tags: Optional[dict]) -> Optional[Tuple[str, str]]:
    """(RFC 3339 time, where it came from) from DateTimeOriginal (+ SubSecTimeOriginal, OffsetTimeOriginal).

    EXIF stores local time; with OffsetTimeOriginal it is exact, without it the time is given as
    UTC and the second element says so.
    """
    if not tags:
        return None
    ex, e = tags["exif"], tags["endian"]
    if 36867 not in ex:
        return None
    m = re.fullmatch(r"(\d{4}):(\d\d):(\d\d)[ T](\d\d):(\d\d):(\d\d)", ex[36867].text(e).strip())
    if not m:
        return None
    y, mo, d, h, mi, s = m.groups()
    when = f"{y}-{mo}-{d}T{h}:{mi}:{s}"
    sub = ex[37521].text(e).strip() if 37521 in ex else ""
    if sub.isdigit():
        when += "." + sub
    offset = ex[36881].text(e).strip() if 36881 in ex else ""
    if re.fullmatch(r"[+-]\d\d:\d\d", offset):
        return when + offset, "EXIF DateTimeOriginal with OffsetTimeOriginal"
    return when + "Z", "EXIF DateTimeOriginal (the image gives no time zone: taken as UTC)"


# -- reading -------------------------------------------------------------------------------------
def _numbers(text) -> list:
    """'45/1 30/1 1234/100' (exiv2) or '(45) (30) (12.34)' (GDAL) → floats."""
    out = []
    for tok in re.findall(r"-?[\d.]+(?:/-?\d+)?(?:[eE][-+]?\d+)?", str(text)):
        if "/" in tok:
            num, den = tok.split("/")
            out.append(float(num) / float(den) if float(den) else math.nan)
        else:
            out.append(float(tok))
    return out


def _degrees(text):
    v = _numbers(text)
    if not v:
        return None
    while len(v) < 3:
        v.append(0.0)
    return v[0] + v[1] / 60.0 + v[2] / 3600.0


def parse_gps(tags: Dict[str, str]) -> Optional[dict]:
    """GPS tags keyed either ``Exif.GPSInfo.GPSLatitude`` (pyexiv2) or ``EXIF_GPSLatitude`` (GDAL)."""
    def get(name):
        for key in (GPS + name, "EXIF_" + name):
            if key in tags and str(tags[key]).strip() != "":
                return str(tags[key]).strip()
        return None

    lat, lon = get("GPSLatitude"), get("GPSLongitude")
    if lat is None or lon is None:
        return None
    lat, lon = _degrees(lat), _degrees(lon)
    if lat is None or lon is None:
        return None
    if (get("GPSLatitudeRef") or "N").upper().startswith("S"):
        lat = -lat
    if (get("GPSLongitudeRef") or "E").upper().startswith("W"):
        lon = -lon
    out = {"lat": lat, "lon": lon, "h": None}
    alt = get("GPSAltitude")
    if alt is not None and _numbers(alt):
        h = _numbers(alt)[0]
        ref = get("GPSAltitudeRef")
        if ref is not None and _numbers(ref) and _numbers(ref)[0] == 1:
            h = -h
        out["h"] = h
    direction = get("GPSImgDirection")
    if direction is not None and _numbers(direction):
        out["img_direction"] = _numbers(direction)[0]
        out["img_direction_ref"] = get("GPSImgDirectionRef")
    err = get("GPSHPositioningError")
    if err is not None and _numbers(err):
        out["h_positioning_error"] = _numbers(err)[0]
    datum = get("GPSMapDatum")
    if datum:
        out["map_datum"] = datum
    return out
