"""What OpenDroneMap and OpenSfM read from a written image: five kinds of file, with and without pyexiv2.

The two readers are modelled here from their public source (OpenDroneMap ``opendm/photo.py``,
class ODM_Photo; OpenSfM ``opensfm/exif.py``, class EXIF), in this file's own words: the same
libraries they use (exifread for EXIF, xmltodict for XMP) and their order of precedence.

OpenDroneMap
  * EXIF (exifread): GPSLatitude/Longitude with their Refs (S, W negative); GPSAltitude, negated
    when GPSAltitudeRef > 0; Make.
  * XMP: the bytes from the first ``<x:xmpmeta`` to the first ``</x:xmpmeta``, parsed by
    xmltodict; every ``rdf:Description`` in turn, each overriding what it has:
    longitude/latitude/altitude from ``@drone-dji:Longitude``/``Latitude``/``AbsoluteAltitude``;
    yaw from ``@drone-dji:FlightYawDegree``, else ``@Camera:Yaw``, else element ``Camera:Yaw``;
    pitch from ``@drone-dji:GimbalPitchDegree``, else Camera:Pitch; roll from
    ``@drone-dji:GimbalRollDegree``, else Camera:Roll; once yaw, pitch and roll are known, still
    inside that description, 90 is added to the pitch when Make is DJI or Hasselblad and the
    roll negated when Make is senseFly; an empty Make is taken from ``@tiff:Make``.  Band names
    from ``Camera:BandName`` (an rdf:Seq's items joined).  A description whose values do not
    parse is given up at that value (the values before it stay).
OpenSfM
  * EXIF (exifread) as above, the Refs defaulting to N and E; altitude capped at 10 km.
  * XMP: the first ``<x:xmpmeta`` … ``</x:xmpmeta`` of ``str()`` of the file's bytes (the
    escaped text, unescaped and parsed again only if that fails); only the *first*
    ``rdf:Description``: latitude/longitude from ``@drone-dji:Latitude``/``Longitude`` when both
    are there (the sign is the first character, the number the rest), else EXIF; altitude from
    ``@drone-dji:AbsoluteAltitude``, else EXIF; yaw/pitch/roll from ``@Camera:Yaw/Pitch/Roll``
    when all three are there, else ``@drone-dji:GimbalYaw/Pitch/RollDegree`` with 90 added to
    the pitch.

Each case must read the solved latitude and longitude within 1e-7°, the altitude within 5 cm of
the EGM96 height, and yaw, pitch and roll within 0.01° of the report (Pix4D's convention,
computed here from the attitude matrix by this file's own formula), and nothing that was in
the file may be lost: a value that changed has its original in ``resect:Original.<key>``.
"""

import io
import math
import sys
from pathlib import Path

import numpy as np
import pytest

try:
    import exifread
    import pyexiv2
    import xmltodict
    from osgeo import gdal, osr
except ImportError:  # the headless-core venv (make test-core) has no GDAL: metadata needs it
    if Path(sys.prefix).name != ".venv-core":
        raise
    pytest.skip("GDAL/pyexiv2/exifread are not part of the headless core venv", allow_module_level=True)

from resect.core.metadata import read_metadata, write_metadata

gdal.UseExceptions()
W, H = 80, 60
DJI = "http://www.dji.com/drone-dji/1.0/"
PIX4D = "http://pix4d.com/camera/1.0/"
RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
LAT, LON, HE = 48.137154321, 11.575412345, 612.345678  # Munich: N ≈ 47.5 m
YPR = (47.25, 8.5, -3.75)


# ------------------------------------------------------------------------------ the expected values
def pix4d_matrix(yaw, pitch, roll):
    """R_enu (image vectors x right, y up, −z view → East, North, Up) of Pix4D yaw/pitch/roll.

    Body axes: top of the image, its right, the view; navigation frame North, East, Down;
    C = Rz(yaw) Ry(pitch) Rx(roll) (the convention of Pix4D's support article on yaw/pitch/roll).
    """
    y, p, r = np.radians([yaw, pitch, roll])
    cz, sz, cy, sy, cx, sx = np.cos(y), np.sin(y), np.cos(p), np.sin(p), np.cos(r), np.sin(r)
    C = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]]) \
        @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    top, right, view = C[:, 0], C[:, 1], C[:, 2]                # in NED
    ned_to_enu = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1]])
    x, y_up, z_back = ned_to_enu @ right, ned_to_enu @ top, -(ned_to_enu @ view)
    return np.column_stack([x, y_up, z_back])


def egm96_height(lat, lon, h):
    from pyproj import Transformer
    t = Transformer.from_pipeline("+proj=pipeline +step +proj=axisswap +order=2,1 +step +proj=unitconvert "
                                  "+xy_in=deg +xy_out=rad +step +proj=vgridshift +grids=egm96_15.gtx "
                                  "+multiplier=1 +step +proj=unitconvert +xy_in=rad +xy_out=deg "
                                  "+step +proj=axisswap +order=2,1")
    return h - t.transform(lat, lon, 0.0, errcheck=True)[2]


def make_report():
    R_enu = pix4d_matrix(*YPR)
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32632)
    wkt = srs.ExportToWkt(["FORMAT=WKT2_2019"])
    gamma = np.radians(1.23)  # a grid convergence: R in the map grid differs from R_enu
    Rg = np.array([[np.cos(gamma), -np.sin(gamma), 0], [np.sin(gamma), np.cos(gamma), 0], [0, 0, 1]]) @ R_enu
    omega = math.degrees(math.atan2(-Rg[1, 2], Rg[2, 2]))
    phi = math.degrees(math.asin(Rg[0, 2]))
    kappa = math.degrees(math.atan2(-Rg[0, 1], Rg[0, 0]))
    return {
        "resect_version": "0.1.0", "method": "collinearity", "converged": True, "n_points": 6, "n_used": 6,
        "position": [692000.123, 5335000.456, HE],
        "position_std": [0.021, 0.024, 0.037], "position_std_enu": [0.0211, 0.0239, 0.0371],
        "rotation_matrix": Rg.tolist(),
        "angles": {"convention": "opk", "unit": "deg", "omega": omega, "phi": phi, "kappa": kappa},
        "angles_std": {"convention": "opk", "unit": "deg", "omega": 0.002, "phi": 0.003, "kappa": 0.001},
        "sigma0": 0.0031,
        "camera": {"focal_length": 8.8, "principal_point": [0.0, 0.0], "pixel_size": [0.0024, 0.0024],
                   "width": W, "height": H,
                   "distortion": {"k1": 0.0, "k2": 0.0, "k3": 0.0, "p1": 0.0, "p2": 0.0}},
        "crs": {"wkt": wkt, "epsg": 32632, "name": "WGS 84 / UTM zone 32N"}, "frame": "local",
        "position_wgs84": {"lat": LAT, "lon": LON, "h": HE},
        "attitude": {"enu": {"rotation_matrix": R_enu.tolist()}},
    }


# ------------------------------------------------------------------------------ the two readers
def _ratio(r):
    return float(r.num) / float(r.den)


def _xmp_descriptions(text):
    start, end = text.find("<x:xmpmeta"), text.find("</x:xmpmeta")
    if not 0 <= start < end:
        return []
    d = xmltodict.parse(text[start:end + 12])
    d = d.get("x:xmpmeta", {}).get("rdf:RDF", {}).get("rdf:Description", {})
    return d if isinstance(d, list) else [d]


def _tag(desc, names):
    for name in names:
        if name in desc:
            v = desc[name]
            if isinstance(v, str):
                return v
            if isinstance(v, dict):
                items = v.get("rdf:Seq", {}).get("rdf:li", {})
                if items:
                    return items if isinstance(items, str) else " ".join(items)
    return None


def odm_read(path):
    """OpenDroneMap's reading of ``path`` (see the module docstring)."""
    out = {"lat": None, "lon": None, "alt": None, "yaw": None, "pitch": None, "roll": None, "band": None}
    raw = Path(path).read_bytes()
    tags = exifread.process_file(io.BytesIO(raw), details=True, extract_thumbnail=False)
    make = str(tags["Image Make"].values).strip() if "Image Make" in tags else ""
    if "GPS GPSAltitude" in tags:
        out["alt"] = _ratio(tags["GPS GPSAltitude"].values[0])
        if "GPS GPSAltitudeRef" in tags and tags["GPS GPSAltitudeRef"].values[0] > 0:
            out["alt"] *= -1
    for key, ref, default in (("lat", "GPS GPSLatitude", "N"), ("lon", "GPS GPSLongitude", "E")):
        if ref in tags:
            d, m, s = (_ratio(v) for v in tags[ref].values)
            sign = str(tags[ref + "Ref"].values) if ref + "Ref" in tags else default
            out[key] = (-1 if sign[:1] in "SWsw" else 1) * (d + m / 60 + s / 3600)
    start, end = raw.find(b"<x:xmpmeta"), raw.find(b"</x:xmpmeta")
    xmp = _xmp_descriptions(raw[start:end + 12].decode("utf8")) if 0 <= start < end else []
    for desc in xmp:
        try:
            band = _tag(desc, ["Camera:BandName", "@Camera:BandName"])
            if band is not None:
                out["band"] = band.replace(" ", "")
            if make == "":
                make = _tag(desc, ["@tiff:Make"]) or ""
            for key, names in (("lon", ["@drone-dji:Longitude"]), ("lat", ["@drone-dji:Latitude"]),
                               ("alt", ["@drone-dji:AbsoluteAltitude"]),
                               ("yaw", ["@drone-dji:FlightYawDegree", "@Camera:Yaw", "Camera:Yaw"]),
                               ("pitch", ["@drone-dji:GimbalPitchDegree", "@Camera:Pitch", "Camera:Pitch"]),
                               ("roll", ["@drone-dji:GimbalRollDegree", "@Camera:Roll", "Camera:Roll"])):
                v = _tag(desc, names)
                if v is not None:
                    out[key] = float(v)
            if None not in (out["yaw"], out["pitch"], out["roll"]):
                if make.lower() in ("dji", "hasselblad"):
                    out["pitch"] = 90 + out["pitch"]
                if make.lower() == "sensefly":
                    out["roll"] *= -1
        except ValueError:
            continue
    return out


def opensfm_read(path):
    """OpenSfM's reading of ``path`` (see the module docstring)."""
    out = {"lat": None, "lon": None, "alt": None, "yaw": None, "pitch": None, "roll": None}
    raw = Path(path).read_bytes()
    tags = exifread.process_file(io.BytesIO(raw), details=False)
    text = str(raw)
    start, end = text.find("<x:xmpmeta"), text.find("</x:xmpmeta")
    xmp = []
    if 0 <= start < end:
        try:
            xmp = _xmp_descriptions(text[start:end + 12])
        except Exception:  # noqa: BLE001 - OpenSfM unescapes and tries once more
            xmp = _xmp_descriptions(text[start:end + 12].encode("latin-1", "backslashreplace")
                                    .decode("unicode-escape"))
    first = xmp[0] if xmp else {}
    if "@drone-dji:Latitude" in first and "@drone-dji:Longitude" in first:
        for key, name in (("lat", "@drone-dji:Latitude"), ("lon", "@drone-dji:Longitude")):
            v = first[name]
            out[key] = float(v[1:]) if v[0] == "+" else -float(v[1:])
    elif "GPS GPSLatitude" in tags:
        for key, ref, default in (("lat", "GPS GPSLatitude", "N"), ("lon", "GPS GPSLongitude", "E")):
            d, m, s = (_ratio(v) for v in tags[ref].values)
            sign = str(tags[ref + "Ref"].values) if ref + "Ref" in tags else default
            out[key] = (1 if sign in "NE" else -1) * (d + m / 60 + s / 3600)
    if "@drone-dji:AbsoluteAltitude" in first:
        out["alt"] = float(first["@drone-dji:AbsoluteAltitude"])
    elif "GPS GPSAltitude" in tags:
        out["alt"] = _ratio(tags["GPS GPSAltitude"].values[0])
        if "GPS GPSAltitudeRef" in tags and tags["GPS GPSAltitudeRef"].values[0] == 1:
            out["alt"] = -out["alt"]
    if out["alt"] is not None:
        out["alt"] = min(1e4, out["alt"])
    cam = [f"@Camera:{n}" for n in ("Yaw", "Pitch", "Roll")]
    dji = [f"@drone-dji:Gimbal{n}Degree" for n in ("Yaw", "Pitch", "Roll")]
    if all(k in first for k in cam):
        out["yaw"], out["pitch"], out["roll"] = (float(first[k]) for k in cam)
    elif all(k in first for k in dji):
        out["yaw"], out["pitch"], out["roll"] = (float(first[k]) for k in dji)
        out["pitch"] += 90
    return out


# ------------------------------------------------------------------------------ the five kinds of file
def mem_image(bands=3):
    ds = gdal.GetDriverByName("MEM").Create("", W, H, bands)
    rng = np.random.default_rng(5)
    for b in range(bands):
        ds.GetRasterBand(b + 1).WriteArray(rng.integers(0, 255, size=(H, W)))
    return ds


def _exiv2(path, exif=None, xmp=None):
    for uri, prefix in ((DJI, "drone-dji"), (PIX4D, "Camera")):
        try:
            pyexiv2.registerNs(uri, prefix)
        except Exception:  # noqa: BLE001 - registered already
            pass
    im = pyexiv2.Image(str(path))
    try:
        if exif:
            im.modify_exif(exif)
        if xmp:
            im.modify_xmp(xmp)
    finally:
        im.close()


# the drone's own GNSS fix: ~2 m off, its altitude ellipsoidal (47 m too high as "sea level")
OLD_GPS = {"Exif.GPSInfo.GPSVersionID": "2 3 0 0", "Exif.GPSInfo.GPSLatitudeRef": "N",
           "Exif.GPSInfo.GPSLatitude": "48/1 8/1 137237/10000", "Exif.GPSInfo.GPSLongitudeRef": "E",
           "Exif.GPSInfo.GPSLongitude": "11/1 34/1 314580/10000", "Exif.GPSInfo.GPSAltitudeRef": "0",
           "Exif.GPSInfo.GPSAltitude": "612300/1000", "Exif.GPSInfo.GPSDOP": "12/10"}


def generic_jpeg(path):
    gdal.GetDriverByName("JPEG").CreateCopy(str(path), mem_image(), options=["QUALITY=90"])
    _exiv2(path, exif={"Exif.Image.Make": "SONY", "Exif.Image.Model": "ILCE-7RM4",
                       "Exif.Photo.DateTimeOriginal": "2024:05:06 07:08:09", **OLD_GPS},
           xmp={"Xmp.xmp.CreatorTool": "a raw converter", "Xmp.dc.title": "lang=x-default a field photo"})
    return path


DJI_XMP = {"GimbalYawDegree": "+45.20", "GimbalPitchDegree": "-83.10", "GimbalRollDegree": "+0.00",
           "FlightYawDegree": "+44.80", "FlightPitchDegree": "+1.10", "FlightRollDegree": "-0.90",
           "AbsoluteAltitude": "+659.83", "RelativeAltitude": "+120.10",
           "GpsLatitude": "48.13717036", "GpsLongitude": "11.57540018",
           "Latitude": "+48.13717036", "Longitude": "+11.57540018",
           "RtkFlag": "50", "RtkStdLon": "0.012", "RtkStdLat": "0.011", "RtkStdHgt": "0.023",
           "CamReverse": "0", "GimbalReverse": "0", "CaptureUUID": "a9a5e56b-6c4d-4a34-9a0e-7d5a0f5a1c11"}


def dji_jpeg(path):
    gdal.GetDriverByName("JPEG").CreateCopy(str(path), mem_image(), options=["QUALITY=90"])
    _exiv2(path, exif={"Exif.Image.Make": "DJI", "Exif.Image.Model": "M3E",
                       "Exif.Photo.DateTimeOriginal": "2024:05:06 07:08:09", **OLD_GPS},
           xmp={**{f"Xmp.drone-dji.{k}": v for k, v in DJI_XMP.items()},
                "Xmp.tiff.Make": "DJI", "Xmp.tiff.Model": "M3E", "Xmp.xmp.CreatorTool": "v01.00"})
    return path


def dji_make_without_gimbal(path, make="DJI"):
    gdal.GetDriverByName("JPEG").CreateCopy(str(path), mem_image(), options=["QUALITY=90"])
    _exiv2(path, exif={"Exif.Image.Make": make, "Exif.Image.Model": "L1D-20c", **OLD_GPS})
    return path


def prior_tiff(path):
    """A GeoTIFF that went through GDAL twice (an old XMP packet left first in the file) and exiv2
    (a GPS IFD), with GDAL's EXIF_GPS* copies in its default domain."""
    ds = mem_image()
    ds.SetMetadata({"EXIF_GPSLatitude": "(48) (8) (13.7237)", "EXIF_GPSLatitudeRef": "N",
                    "EXIF_GPSLongitude": "(11) (34) (31.458)", "EXIF_GPSLongitudeRef": "E",
                    "EXIF_GPSAltitude": "(612.3)", "EXIF_GPSAltitudeRef": "0x00", "EXIF_Make": "DJI"})
    out = gdal.GetDriverByName("GTiff").CreateCopy(str(path), ds, options=["COMPRESS=LZW"])
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32632)
    out.SetProjection(srs.ExportToWkt())
    out.SetGeoTransform([692000.0, 0.1, 0.0, 5335006.0, 0.0, -0.1])
    out.SetMetadata([_packet('Camera:Yaw="1.0" Camera:Pitch="2.0" Camera:Roll="3.0"')], "xml:XMP")
    out = None
    _exiv2(path, exif={"Exif.Image.Make": "MicaSense", **OLD_GPS})
    ds = gdal.Open(str(path), gdal.GA_Update)  # GDAL appends the new packet, the old one stays first
    ds.SetMetadata([_packet('Camera:Yaw="10.0" Camera:Pitch="2.5" Camera:Roll="0.5" '
                            'xmp:CreatorTool="a band aligner"')], "xml:XMP")
    ds = None
    return path


def _packet(attrs, body="", more=""):
    return ('<?xpacket begin="\ufeff" id="W5M0MpCehiHzreSzNTczkc9d"?>'
            '<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
            f'<rdf:Description rdf:about="" xmlns:Camera="{PIX4D}" xmlns:xmp="http://ns.adobe.com/xap/1.0/" '
            'xmlns:MicaSense="http://micasense.com/MicaSense/1.0/" '
            'xmlns:DLS="http://micasense.com/DLS/1.0/" '
            f'{attrs}>{body}</rdf:Description>{more}</rdf:RDF></x:xmpmeta><?xpacket end="w"?>')


MS_BODY = ("<Camera:BandName><rdf:Seq><rdf:li>Blue</rdf:li></rdf:Seq></Camera:BandName>"
           "<Camera:CentralWavelength><rdf:Seq><rdf:li>475</rdf:li></rdf:Seq></Camera:CentralWavelength>"
           "<Camera:WavelengthFWHM><rdf:Seq><rdf:li>32</rdf:li></rdf:Seq></Camera:WavelengthFWHM>"
           "<Camera:Yaw>11.5</Camera:Yaw><Camera:Pitch>1.5</Camera:Pitch><Camera:Roll>-0.5</Camera:Roll>"
           "<DLS:Yaw>0.2</DLS:Yaw><DLS:Pitch>0.01</DLS:Pitch><DLS:Roll>-0.02</DLS:Roll>")
MS_MORE = ('<rdf:Description rdf:about="" xmlns:Camera="http://pix4d.com/camera/1.0/" '
           'Camera:RigCameraIndex="0" Camera:BandSensitivity="0.98"/>')


def insert_xmp_segment(path, packet):
    """The packet as an XMP APP1 segment right after the EXIF one, byte for byte (exiv2 would
    re-serialise it: one description, simple elements as attributes)."""
    raw = Path(path).read_bytes()
    i = 2
    while raw[i + 1] in (0xE0, 0xE1):  # past JFIF and EXIF
        i += 2 + int.from_bytes(raw[i + 2:i + 4], "big")
    body = b"http://ns.adobe.com/xap/1.0/\x00" + packet.encode("utf-8")
    Path(path).write_bytes(raw[:i] + b"\xff\xe1" + (len(body) + 2).to_bytes(2, "big") + body + raw[i:])


def multispectral_jpeg(path):
    gdal.GetDriverByName("JPEG").CreateCopy(str(path), mem_image(), options=["QUALITY=90"])
    _exiv2(path, exif={"Exif.Image.Make": "MicaSense", "Exif.Image.Model": "RedEdge-M", **OLD_GPS})
    insert_xmp_segment(path, _packet('MicaSense:CaptureId="x7Q2" MicaSense:BootTimestamp="123456"',
                                     MS_BODY, MS_MORE))
    return path


def dji_two_descriptions(path):
    """A DJI JPEG whose XMP has two rdf:Description elements (OpenDroneMap adds its 90° once per
    description that completes yaw, pitch and roll)."""
    gdal.GetDriverByName("JPEG").CreateCopy(str(path), mem_image(), options=["QUALITY=90"])
    _exiv2(path, exif={"Exif.Image.Make": "DJI", "Exif.Image.Model": "FC6310R", **OLD_GPS})
    dji = " ".join(f'drone-dji:{k}="{v}"' for k, v in DJI_XMP.items())
    more = ('<rdf:Description rdf:about="" xmlns:tiff="http://ns.adobe.com/tiff/1.0/" '
            'tiff:Make="DJI" tiff:Model="FC6310R"/>')
    insert_xmp_segment(path, _packet(f'xmlns:drone-dji="{DJI}" {dji}', "", more))
    return path


KINDS = {"generic": generic_jpeg, "dji": dji_jpeg, "dji_two_descriptions": dji_two_descriptions,
         "dji_make_no_gimbal": dji_make_without_gimbal,
         "hasselblad_make_no_gimbal": lambda p: dji_make_without_gimbal(p, "Hasselblad"),
         "tiff": prior_tiff, "multispectral": multispectral_jpeg}


def _suffix(kind):
    return ".tif" if kind == "tiff" else ".jpg"


def xmp_of(path):
    """{namespace: {property: text}} of every rdf:Description of the file's live packet."""
    from xml.etree import ElementTree as ET
    raw = Path(path).read_bytes()
    if raw[:2] in (b"II", b"MM"):  # a TIFF's packet is the one its XMP tag points to (GDAL reads that)
        raw = gdal.Open(str(path)).GetMetadata("xml:XMP")[0].encode("utf-8")
    s, e = raw.find(b"<x:xmpmeta"), raw.find(b"</x:xmpmeta")
    if s < 0:
        return {}
    out = {}
    for desc in ET.fromstring(raw[s:e + 12]).iter(f"{{{RDF}}}Description"):
        for k, v in desc.attrib.items():
            ns, _, name = k[1:].partition("}")
            out.setdefault(ns, {})[name] = v
        for child in desc:
            ns, _, name = child.tag[1:].partition("}")
            items = [li.text for li in child.iter(f"{{{RDF}}}li")]
            out.setdefault(ns, {})[name] = " ".join(items) if items else (child.text or "")
    return out


# ------------------------------------------------------------------------------ tests
@pytest.mark.parametrize("with_pyexiv2", [True, False], ids=["pyexiv2", "stock-qgis"])
@pytest.mark.parametrize("kind", list(KINDS))
def test_readers_get_the_solved_orientation(tmp_path, monkeypatch, kind, with_pyexiv2):
    img = KINDS[kind](tmp_path / f"img{_suffix(kind)}")  # the fixtures themselves are made with exiv2
    if not with_pyexiv2:
        monkeypatch.setitem(sys.modules, "pyexiv2", None)  # import pyexiv2 fails, as in a stock QGIS
    before = xmp_of(img)
    pixels0 = gdal.Open(str(img)).ReadAsArray().tobytes()
    report = make_report()
    for _ in range(2):  # a second write must read the same (and keep the drone's originals)
        summary = write_metadata(img, report)
    assert summary["pyexiv2"] == with_pyexiv2
    assert gdal.Open(str(img)).ReadAsArray().tobytes() == pixels0
    H_egm = egm96_height(LAT, LON, HE)
    for name, reader in (("OpenDroneMap", odm_read), ("OpenSfM", opensfm_read)):
        got = reader(img)
        assert got["lat"] == pytest.approx(LAT, abs=1e-7), name
        assert got["lon"] == pytest.approx(LON, abs=1e-7), name
        assert got["alt"] == pytest.approx(H_egm, abs=0.05), name
        for key, want in zip(("yaw", "pitch", "roll"), YPR):
            assert got[key] == pytest.approx(want, abs=0.01), (name, key)
    # one packet in the file; nothing that was there is lost
    raw = Path(img).read_bytes()
    assert raw.count(b"<x:xmpmeta") == 1
    after = xmp_of(img)
    ours = after["http://ns.resect.invalid/exterior-orientation/1.0/"]
    for ns, props in before.items():
        for k, v in props.items():
            if after.get(ns, {}).get(k) != v:
                prefix = {DJI: "drone-dji", PIX4D: "Camera"}[ns]
                assert ours[f"Original.Xmp.{prefix}.{k}"] == v, (ns, k)
    if kind == "multispectral":  # element-form sequences of others stay as they were
        assert b"<Camera:BandName><rdf:Seq><rdf:li>Blue</rdf:li></rdf:Seq></Camera:BandName>" in raw
        assert b"<DLS:Yaw>0.2</DLS:Yaw>" in raw and after[PIX4D]["RigCameraIndex"] == "0"
        assert odm_read(img)["band"] == "Blue"
    im = pyexiv2.Image(str(img))
    exif_now = im.read_exif()
    im.close()
    assert exif_now["Exif.GPSInfo.GPSDOP"] == "12/10"  # not Resect's: kept as it is
    for key, old in OLD_GPS.items():
        if exif_now.get(key) != old:
            assert ours[f"Original.{key}"] == old, key
    if kind == "tiff":
        md = gdal.Open(str(img)).GetMetadata()
        assert md["EXIF_GPSAltitude"] == f"({round(H_egm, 3):.15g})"
        assert ours["Original.GDAL.EXIF_GPSAltitude"] == "(612.3)"
        assert md["EXIF_Make"] == "DJI"  # the other items of the default domain stay
        assert b"a band aligner" in raw and ours["Original.Xmp.Camera.Yaw"] == "10.0"
    got = read_metadata(img)
    assert got["consistent"] and got["resect"] is not None


def test_the_summary_names_the_changed_tags(tmp_path):
    img = dji_jpeg(tmp_path / "d.jpg")
    summary = write_metadata(img, make_report())
    changed = {c["tag"]: c for c in summary["changed"]}
    assert changed["Xmp.drone-dji.FlightYawDegree"]["old"] == "+44.80"
    assert float(changed["Xmp.drone-dji.FlightYawDegree"]["new"]) == pytest.approx(YPR[0])
    assert float(changed["Xmp.drone-dji.GimbalPitchDegree"]["new"]) == pytest.approx(YPR[1] - 90)
    assert changed["Exif.GPSInfo.GPSAltitude"]["old"] == "612300/1000"
    assert "Xmp.drone-dji.FlightPitchDegree" not in changed  # the aircraft's attitude is not solved
    assert any(n.startswith("tags: changed Xmp.drone-dji.") or "Xmp.drone-dji.FlightYawDegree +44.80 ->" in n
               for n in summary["notes"])
    assert xmp_of(img)[DJI]["RelativeAltitude"] == "+120.10"


def test_exif_without_xmp_keeps_no_originals_so_it_is_refused(tmp_path):
    from resect.core.errors import ResectError
    img = generic_jpeg(tmp_path / "g.jpg")
    raw = Path(img).read_bytes()
    with pytest.raises(ResectError, match="without keeping its original"):
        write_metadata(img, make_report(), only="exif")
    assert Path(img).read_bytes() == raw
    write_metadata(img, make_report())  # the originals are kept in the XMP now …
    write_metadata(img, make_report(), only="exif")  # … so EXIF alone may be rewritten
    assert odm_read(img)["alt"] == pytest.approx(egm96_height(LAT, LON, HE), abs=0.05)
