"""write_metadata → read_metadata round trips on GeoTIFF, JPEG and PNG, nothing else touched.

Images are made here with GDAL (and camera metadata added with pyexiv2 the way a drone does);
every write is checked against hashes of the decoded pixels and, for JPEG, of the compressed
data, computed in this file independently of the code under test.
"""

import hashlib
import json
import struct
import subprocess
import sys
from pathlib import Path
from xml.parsers import expat

import numpy as np
import pytest

try:
    import pyexiv2
    from osgeo import gdal, osr
except ImportError:  # the headless-core venv (make test-core) has neither: GDAL is optional there
    if Path(sys.prefix).name != ".venv-core":
        raise
    pytest.skip("GDAL/pyexiv2 are not part of the headless core venv", allow_module_level=True)

from resect.core.errors import ResectError
from resect.core.metadata import DOMAIN, read_metadata, write_metadata
from resect.core.rotation import angles_from_matrix, rot_z, small_rotation

gdal.UseExceptions()
ROOT = Path(__file__).resolve().parents[2]
DJI = "http://www.dji.com/drone-dji/1.0/"
W, H = 96, 64


# ------------------------------------------------------------------------------ fixtures
def make_report(frame="local", width=W, height=H, alpha=30.0, tilt=5.0):
    """A realistic report (the README's report keys + the CRS keys): UTM 32N, near-nadir camera.

    The top of the image points ``alpha`` degrees east of north, tilted ``tilt`` degrees forward.
    """
    a = np.radians(alpha)
    top = np.array([np.sin(a), np.cos(a), 0.0])
    back = np.array([0.0, 0.0, 1.0])
    right = np.cross(top, back)
    R_enu = small_rotation(right * np.radians(tilt)) @ np.column_stack([right, top, back])
    gamma = np.radians(0.71234)  # meridian convergence
    R = rot_z(gamma) @ R_enu
    phi, omega, kappa = np.degrees(angles_from_matrix(R, "pok"))
    rng = np.random.default_rng(1)
    A = rng.normal(size=(6, 6))
    cov = A @ A.T * 1e-6
    s = np.sqrt(np.diag(cov))
    corr = cov / np.outer(s, s)
    crs = osr.SpatialReference()
    crs.ImportFromEPSG(32632)
    wkt = crs.ExportToWkt(["FORMAT=WKT2_2019", "MULTILINE=YES"])  # multi-line on purpose
    rep = {
        "resect_version": "0.1.0", "method": "collinearity", "converged": True, "iterations": 4,
        "n_points": 7, "n_used": 6,
        "position": [500123.45678901234, 5012345.678901234, 812.3456789012345],
        "position_std": [0.012345678901, 0.023456789012, 0.034567890123],
        "rotation_matrix": R.tolist(),
        "angles": {"convention": "pok", "unit": "deg", "phi": phi, "omega": omega, "kappa": kappa},
        "angles_std": {"convention": "pok", "unit": "deg", "phi": 0.0012345678, "omega": 0.0023456789,
                       "kappa": 0.0034567891},
        "sigma0": 0.0041234567891, "parameters": ["Xs", "Ys", "Zs", "phi", "omega", "kappa"],
        "covariance": cov.tolist(), "correlation": corr.tolist(),
        "residuals": [{"id": "1", "vx": 0.001, "vy": -0.002, "v": 0.00223, "use": "control"}],
        "camera": {"focal_length": 35.123456789, "principal_point": [0.0123, -0.0456],
                   "pixel_size": [0.0039, 0.0039], "width": width, "height": height,
                   "distortion": {"k1": -1.2345e-5, "k2": 2.5e-9, "k3": 0.0, "p1": 1.1e-6, "p2": -2.2e-6},
                   "name": "test camera"},
        "crs": {"wkt": wkt, "epsg": 32632, "name": "WGS 84 / UTM zone 32N"}, "frame": frame,
        "position_wgs84": {"lat": 45.23456789123456, "lon": 9.012345678901234, "h": 860.1234567891},
        "position_std_enu": [0.0124, 0.0233, 0.0345678],
        "enu_origin": {"lat": 45.23, "lon": 9.01, "h": 100.0, "ecef": [4488000.5, 712000.25, 4505000.125],
                       "datum": "World Geodetic System 1984 ensemble"},
        "attitude": {"enu": {"rotation_matrix": R_enu.tolist(),
                             "yaw_pitch_roll": {"yaw": 999.0, "pitch": 999.0, "roll": 999.0, "unit": "deg"}}},
        "warnings": [],
    }
    if frame == "cartesian":
        for k in ("crs", "position_wgs84", "enu_origin", "attitude", "position_std_enu"):
            rep[k] = None
    return rep


def expected_subset(rep):
    """What must come back exactly (the report's shapes, README section Report JSON)."""
    keys = ("method", "n_points", "n_used", "converged", "position", "position_std", "rotation_matrix",
            "angles", "angles_std", "sigma0", "parameters", "covariance", "correlation", "camera", "crs",
            "frame", "position_wgs84", "position_std_enu")
    out = {k: rep[k] for k in keys if rep.get(k) is not None}
    if rep.get("enu_origin"):
        out["enu_origin"] = rep["enu_origin"]
    if rep.get("attitude"):
        out["attitude"] = {"enu": {"rotation_matrix": rep["attitude"]["enu"]["rotation_matrix"]}}
    return out


def assert_exact(got, rep):
    want = expected_subset(rep)
    for key, value in want.items():
        assert got[key] == value, key  # == on floats: identical to the last bit


def pixels(ds_or_path):
    ds = gdal.Open(str(ds_or_path)) if not hasattr(ds_or_path, "ReadAsArray") else ds_or_path
    return hashlib.sha256(ds.ReadAsArray().tobytes()).hexdigest()


def jpeg_parts(path):
    """(hash of tables + scan data, {marker: [segments]}) walking the JPEG markers."""
    data = Path(path).read_bytes()
    i, segs, h = 2, {}, hashlib.sha256()
    while True:
        marker = data[i + 1]
        if marker == 0xDA:
            h.update(data[i:])
            return h.hexdigest(), segs
        (n,) = struct.unpack(">H", data[i + 2:i + 4])
        seg = data[i:i + 2 + n]
        segs.setdefault(marker, []).append(seg)
        if not (0xE0 <= marker <= 0xEF):
            h.update(seg)
        i += 2 + n


def icc_profile():
    """A minimal, well-formed ICC header (128 bytes + empty tag table)."""
    body = bytearray(132)
    struct.pack_into(">I", body, 0, 132)
    body[4:8] = b"none"
    struct.pack_into(">I", body, 8, 0x02100000)
    body[12:16], body[16:20], body[20:24] = b"mntr", b"RGB ", b"XYZ "
    body[36:40] = b"acsp"
    return bytes(body)


def mem_image(bands=3, dtype=gdal.GDT_Byte):
    ds = gdal.GetDriverByName("MEM").Create("", W, H, bands, dtype)
    rng = np.random.default_rng(2)
    for b in range(bands):
        hi = 255 if dtype == gdal.GDT_Byte else 65535
        ds.GetRasterBand(b + 1).WriteArray(rng.integers(0, hi, size=(H, W)))
    return ds


def make_tiff(path):
    options = ["COMPRESS=DEFLATE", "TILED=YES", "BLOCKXSIZE=32", "BLOCKYSIZE=32"]
    ds = gdal.GetDriverByName("GTiff").CreateCopy(str(path), mem_image(), options=options)
    ds.SetGeoTransform([500000.0, 0.5, 0.0, 5012400.0, 0.0, -0.5])
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32632)
    ds.SetProjection(srs.ExportToWkt())
    ds.SetMetadata({"FOO": "bar", "N": "1"}, "OTHER_DOMAIN")
    ds.SetMetadataItem("TIFFTAG_ARTIST", "a surveyor")
    ds.SetMetadata([_foreign_xmp()], "xml:XMP")
    ds = None
    return path


def _foreign_xmp():
    return ('<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
            '<rdf:Description rdf:about="" xmlns:dc="http://purl.org/dc/elements/1.1/" '
            'xmlns:xmp="http://ns.adobe.com/xap/1.0/" xmp:CreatorTool="a scanner">'
            '<dc:title><rdf:Alt><rdf:li xml:lang="x-default">a photo</rdf:li></rdf:Alt></dc:title>'
            '</rdf:Description></rdf:RDF></x:xmpmeta>')


def make_jpeg(path):
    gdal.GetDriverByName("JPEG").CreateCopy(str(path), mem_image(), options=["QUALITY=92"])
    pyexiv2.registerNs(DJI, "drone-dji")
    img = pyexiv2.Image(str(path))
    img.modify_exif({"Exif.Image.Make": "DJI", "Exif.Image.Model": "FC6310R",
                     "Exif.Photo.DateTimeOriginal": "2024:05:06 07:08:09", "Exif.Photo.FocalLength": "88/10"})
    img.modify_icc(icc_profile())
    img.modify_xmp({"Xmp.drone-dji.GimbalYawDegree": "+31.50", "Xmp.drone-dji.GimbalPitchDegree": "-85.00",
                    "Xmp.drone-dji.GimbalRollDegree": "+0.00", "Xmp.drone-dji.FlightYawDegree": "+29.10",
                    "Xmp.drone-dji.GpsLatitude": "45.2345", "Xmp.drone-dji.GpsLongitude": "9.0123",
                    "Xmp.drone-dji.AbsoluteAltitude": "+861.20", "Xmp.drone-dji.RtkStdLon": "0.021",
                    "Xmp.drone-dji.RtkStdLat": "0.022", "Xmp.drone-dji.RtkStdHgt": "0.035"})
    img.close()
    return path


def make_png(path):
    src = mem_image()
    src.SetMetadataItem("Title", "a PNG with a text chunk")
    gdal.GetDriverByName("PNG").CreateCopy(str(path), src, options=["WRITE_METADATA_AS_TEXT=YES"])
    Path(str(path) + ".aux.xml").write_text(
        '<PAMDataset>\n  <Metadata domain="OTHER">\n    <MDI key="K">v &amp; w</MDI>\n  </Metadata>\n'
        '  <PAMRasterBand band="1">\n    <Metadata>\n      <MDI key="STATISTICS_MEAN">127.5</MDI>\n'
        '    </Metadata>\n  </PAMRasterBand>\n</PAMDataset>\n')
    return path


MAKERS = {"tif": make_tiff, "jpg": make_jpeg, "png": make_png}
UPDATED_DJI = {"GimbalYawDegree", "GimbalPitchDegree", "GimbalRollDegree", "FlightYawDegree", "GpsLatitude",
               "GpsLongitude", "AbsoluteAltitude", "RtkStdLon", "RtkStdLat", "RtkStdHgt"}


def first_description_attributes(raw: bytes):
    """OpenSfM/OpenDroneMap: find b'<x:xmpmeta', parse namespace-unaware (as xmltodict does), return
    the first rdf:Description's attributes by their literal names."""
    start, end = raw.find(b"<x:xmpmeta"), raw.find(b"</x:xmpmeta")
    assert 0 <= start < end
    found = []
    p = expat.ParserCreate()
    p.StartElementHandler = lambda name, attrs: found.append(attrs) if name == "rdf:Description" else None
    p.Parse(raw[start:end + 12].decode("utf8"), True)
    return found[0]


# ------------------------------------------------------------------------------ tests
@pytest.mark.parametrize("ext", ["tif", "jpg", "png"])
def test_round_trip_exact_and_lossless(tmp_path, ext):
    img = MAKERS[ext](tmp_path / f"photo.{ext}")
    before_pixels = pixels(img)
    before_scan = jpeg_parts(img)[0] if ext == "jpg" else None
    rep = make_report()
    summary = write_metadata(img, rep)
    assert pixels(img) == before_pixels
    if ext == "jpg":
        assert jpeg_parts(img)[0] == before_scan
    parts = {w["part"] for w in summary["written"]}
    assert parts == ({"gdal", "xmp", "exif"} if ext != "png" else {"gdal", "xmp"})
    if ext == "png":
        assert summary["skipped"][0]["part"] == "exif"
    where = {w["part"]: w["path"] for w in summary["written"]}
    assert where["gdal"] == (str(img) if ext == "tif" else str(img) + ".aux.xml")
    assert where["xmp"] == str(img)  # inside the file (pyexiv2 for JPEG/PNG, GDAL for TIFF)
    got = read_metadata(img)
    assert got["consistent"] and len(got["copies"]) == 2
    assert_exact(got["resect"], rep)
    # the Resect XMP copy alone gives the same numbers
    xmp_copy = [v for k, v in got["copies"].items() if k.startswith("XMP")][0]
    assert_exact(xmp_copy, rep)


def test_second_write_replaces_and_never_duplicates(tmp_path):
    for ext, maker in MAKERS.items():
        img = maker(tmp_path / f"p.{ext}")
        write_metadata(img, make_report(alpha=10.0))
        rep2 = make_report(alpha=200.0)
        rep2["position"][0] += 1.5
        write_metadata(img, rep2)
        got = read_metadata(img)
        assert_exact(got["resect"], rep2)
        raw = Path(img).read_bytes()
        if ext == "tif":
            raw = gdal.Open(str(img)).GetMetadata("xml:XMP")[0].encode()
        attrs = first_description_attributes(raw)
        assert float(attrs["resect:X"]) == rep2["position"][0]
        assert float(attrs["Camera:Yaw"]) == pytest.approx(200.0)
        packet = raw[raw.find(b"<x:xmpmeta"):raw.find(b"</x:xmpmeta")]
        assert packet.count(b"resect:X=") == 1 and packet.count(b"Camera:Yaw") == 1
        if ext != "tif":
            aux = Path(str(img) + ".aux.xml").read_text()
            assert aux.count(f'domain="{DOMAIN}"') == 1


def test_existing_metadata_is_kept_jpeg(tmp_path):
    img = make_jpeg(tmp_path / "dji.jpg")
    _, segs0 = jpeg_parts(img)
    im = pyexiv2.Image(str(img))
    exif0, icc0, xmp0 = im.read_exif(), im.read_icc(), im.read_xmp()
    im.close()
    write_metadata(img, make_report())
    write_metadata(img, make_report())
    _, segs1 = jpeg_parts(img)
    assert segs1.get(0xE2) == segs0.get(0xE2)  # APP2: the ICC profile, byte-identical
    assert segs1.get(0xE0) == segs0.get(0xE0)  # APP0: JFIF
    im = pyexiv2.Image(str(img))
    exif1, icc1, xmp1 = im.read_exif(), im.read_icc(), im.read_xmp()
    im.close()
    assert icc1 == icc0
    for k, v in exif0.items():
        if k not in ("Exif.Image.ExifTag", "Exif.Image.GPSTag"):  # offsets of the sub-IFDs move
            assert exif1[k] == v, k
    for k, v in xmp0.items():
        if xmp1[k] != v:  # drone-dji stays; its attitude, position and σ now hold the solved values
            assert k.split(".")[-1] in UPDATED_DJI, k
            assert xmp1[f"Xmp.resect.Original.{k}"] == v, k  # the original kept, after two writes
    assert exif1["Exif.GPSInfo.GPSMapDatum"] == "WGS-84"
    # OpenSfM/ODM read drone-dji and Camera: from the same first rdf:Description
    attrs = first_description_attributes(Path(img).read_bytes())
    assert float(attrs["drone-dji:GimbalYawDegree"]) == pytest.approx(30.0, abs=1e-9)
    assert attrs["resect:Original.Xmp.drone-dji.GimbalYawDegree"] == "+31.50"
    assert "Camera:Pitch" in attrs and "resect:RotationMatrix" in attrs


def test_existing_metadata_is_kept_tiff_and_png(tmp_path):
    tif = make_tiff(tmp_path / "geo.tif")
    ds = gdal.Open(str(tif))
    gt, proj, other, artist = ds.GetGeoTransform(), ds.GetProjection(), ds.GetMetadata("OTHER_DOMAIN"), \
        ds.GetMetadataItem("TIFFTAG_ARTIST")
    ds = None
    write_metadata(tif, make_report())
    ds = gdal.Open(str(tif))
    assert ds.GetGeoTransform() == gt and ds.GetProjection() == proj
    assert ds.GetMetadata("OTHER_DOMAIN") == other and ds.GetMetadataItem("TIFFTAG_ARTIST") == artist
    packet = ds.GetMetadata("xml:XMP")[0]
    assert 'xmp:CreatorTool="a scanner"' in packet and "a photo" in packet
    assert not Path(str(tif) + ".aux.xml").exists()  # everything inside the GeoTIFF
    ds = None
    png = make_png(tmp_path / "p.png")
    write_metadata(png, make_report())
    ds = gdal.Open(str(png))
    assert ds.GetMetadata("OTHER") == {"K": "v & w"}
    assert ds.GetRasterBand(1).GetMetadataItem("STATISTICS_MEAN") == "127.5"
    assert ds.GetMetadataItem("Title") == "a PNG with a text chunk"


def test_gdalinfo_shows_the_domain(tmp_path):
    for ext in ("tif", "jpg"):
        img = MAKERS[ext](tmp_path / f"g.{ext}")
        rep = make_report()
        write_metadata(img, rep)
        out = subprocess.run(["gdalinfo", "-mdd", DOMAIN, str(img)], capture_output=True, text=True,
                             check=True)
        assert f"Metadata ({DOMAIN}):" in out.stdout
        assert f"X={rep['position'][0]!r}" in out.stdout
        assert "ANGLES_CONVENTION=pok" in out.stdout and "CRS_EPSG=32632" in out.stdout
        assert f"SIGMA0={rep['sigma0']!r}" in out.stdout


def test_xmp_is_read_the_way_opensfm_does(tmp_path):
    img = make_jpeg(tmp_path / "o.jpg")
    rep = make_report(alpha=123.4, tilt=12.0)
    write_metadata(img, rep)
    attrs = first_description_attributes(Path(img).read_bytes())
    # Pix4D convention from the ENU attitude (not the report's precomputed 999s): yaw = azimuth of the
    # top of the image, pitch = the forward tilt
    assert float(attrs["Camera:Yaw"]) == pytest.approx(123.4, abs=1e-9)
    assert float(attrs["Camera:Pitch"]) == pytest.approx(12.0, abs=1e-9)
    assert float(attrs["Camera:Roll"]) == pytest.approx(0.0, abs=1e-9)
    se, sn, su = rep["position_std_enu"]
    assert float(attrs["Camera:GPSXYAccuracy"]) == pytest.approx(np.sqrt((se ** 2 + sn ** 2) / 2))
    assert float(attrs["Camera:GPSZAccuracy"]) == su
    for k in ("IMUYawAccuracy", "IMUPitchAccuracy", "IMURollAccuracy"):
        assert 0 < float(attrs[f"Camera:{k}"]) < 0.1
    assert float(attrs["Camera:PerspectiveFocalLength"]) == rep["camera"]["focal_length"]
    cx, cy = (float(v) for v in attrs["Camera:PrincipalPoint"].split(","))
    assert cx == pytest.approx(W * 0.0039 / 2 + 0.0123) and cy == pytest.approx(H * 0.0039 / 2 + 0.0456)
    # the Resect namespace at full precision, the WKT with its line breaks intact
    assert float(attrs["resect:Z"]) == rep["position"][2]
    assert attrs["resect:CRS"] == rep["crs"]["wkt"] and "\n" in attrs["resect:CRS"]
    R = np.array([float(v) for v in attrs["resect:RotationMatrix"].split()]).reshape(3, 3)
    assert R.tolist() == rep["rotation_matrix"]


def egm96_n(lat, lon):
    """EGM96 undulation through PROJ, computed here without the code under test."""
    from pyproj import Transformer
    t = Transformer.from_pipeline("+proj=pipeline +step +proj=axisswap +order=2,1 +step +proj=unitconvert "
                                  "+xy_in=deg +xy_out=rad +step +proj=vgridshift +grids=egm96_15.gtx "
                                  "+multiplier=1 +step +proj=unitconvert +xy_in=rad +xy_out=deg "
                                  "+step +proj=axisswap +order=2,1")
    return t.transform(lat, lon, 0.0, errcheck=True)[2]


def test_exif_gps(tmp_path):
    img = make_jpeg(tmp_path / "e.jpg")
    rep = make_report(alpha=250.0, tilt=5.0)
    summary = write_metadata(img, rep)
    assert any("orthometric height above the EGM96 geoid" in n for n in summary["notes"])
    assert summary["geoid"].startswith("EGM96")
    im = pyexiv2.Image(str(img))
    e = im.read_exif()
    im.close()

    def dms(text):
        d, m, s = (int(a) / int(b) for a, b in (t.split("/") for t in text.split()))
        return d + m / 60 + s / 3600

    assert dms(e["Exif.GPSInfo.GPSLatitude"]) == pytest.approx(rep["position_wgs84"]["lat"], abs=1e-10)
    assert dms(e["Exif.GPSInfo.GPSLongitude"]) == pytest.approx(rep["position_wgs84"]["lon"], abs=1e-10)
    assert e["Exif.GPSInfo.GPSLatitudeRef"] == "N" and e["Exif.GPSInfo.GPSLongitudeRef"] == "E"
    num, den = (int(v) for v in e["Exif.GPSInfo.GPSAltitude"].split("/"))
    wgs = rep["position_wgs84"]
    n = egm96_n(wgs["lat"], wgs["lon"])
    assert 40 < n < 55  # northern Italy: the geoid is ~48 m above the ellipsoid
    assert num / den == pytest.approx(wgs["h"] - n, abs=5e-4)  # above sea level, as EXIF defines it
    assert e["Exif.GPSInfo.GPSAltitudeRef"] == "0"
    # the direction of the optical axis: the image top at 250°, tilted 5° forward → the view at 250°
    num, den = (int(v) for v in e["Exif.GPSInfo.GPSImgDirection"].split("/"))
    assert num / den == pytest.approx(250.0, abs=1e-4) and e["Exif.GPSInfo.GPSImgDirectionRef"] == "T"
    num, den = (int(v) for v in e["Exif.GPSInfo.GPSHPositioningError"].split("/"))
    se, sn, _ = rep["position_std_enu"]
    assert num / den == pytest.approx(np.sqrt((se ** 2 + sn ** 2) / 2), abs=1e-9)  # not rounded to mm
    # rolled 20° about the image top: the view turns towards the image's right, 90° from its top
    rep = make_report(alpha=10.0, tilt=0.0)
    R = np.array(rep["attitude"]["enu"]["rotation_matrix"])
    R_enu = small_rotation(-R[:, 1] * np.radians(20.0)) @ R
    rep["attitude"]["enu"]["rotation_matrix"] = R_enu.tolist()
    assert np.dot(-R_enu[:2, 2], R[:2, 0]) > 0
    write_metadata(img, rep)
    im = pyexiv2.Image(str(img))
    num, den = (int(v) for v in im.read_exif()["Exif.GPSInfo.GPSImgDirection"].split("/"))
    im.close()
    assert num / den == pytest.approx(100.0, abs=1e-4)
    # a nadir view has no direction: the tag goes
    summary = write_metadata(img, make_report(alpha=10.0, tilt=0.0))
    assert any("GPSImgDirection not written" in n for n in summary["notes"])
    im = pyexiv2.Image(str(img))
    assert "Exif.GPSInfo.GPSImgDirection" not in im.read_exif()
    im.close()
    # a compound CRS: EXIF still gets the EGM96 height (the report's Z is in the Resect namespace)
    rep = make_report()
    srs = osr.SpatialReference()
    srs.SetFromUserInput("EPSG:32632+5783")
    rep["crs"] = {"wkt": srs.ExportToWkt(["FORMAT=WKT2_2019"]), "epsg": None, "name": "UTM 32N + DHHN2016"}
    write_metadata(img, rep)
    im = pyexiv2.Image(str(img))
    num, den = (int(v) for v in im.read_exif()["Exif.GPSInfo.GPSAltitude"].split("/"))
    im.close()
    assert num / den == pytest.approx(wgs["h"] - n, abs=5e-4)


def test_without_the_geoid_grid_the_altitude_stays(tmp_path, monkeypatch):
    from resect.core.metadata import geoid
    img = make_jpeg(tmp_path / "g.jpg")
    im = pyexiv2.Image(str(img))
    im.modify_exif({"Exif.GPSInfo.GPSAltitude": "861200/1000", "Exif.GPSInfo.GPSAltitudeRef": "0"})
    im.close()
    monkeypatch.setattr(geoid, "undulation", lambda lat, lon: None)
    summary = write_metadata(img, make_report())
    assert summary["geoid"] is None and any("no EGM96 geoid grid" in n for n in summary["notes"])
    im = pyexiv2.Image(str(img))
    e, x = im.read_exif(), im.read_xmp()
    im.close()
    assert e["Exif.GPSInfo.GPSAltitude"] == "861200/1000"  # never an ellipsoidal height there
    assert x["Xmp.drone-dji.AbsoluteAltitude"] == "+861.20"
    assert "Exif.GPSInfo.GPSLatitude" in e


def test_without_pyexiv2_a_jpeg_gets_xmp_and_gps_in_the_file(tmp_path, monkeypatch):
    """A stock QGIS (no pyexiv2): XMP and EXIF GPS go into the JPEG itself, nothing re-encoded."""
    img = make_jpeg(tmp_path / "stock.jpg")
    scan0, segs0 = jpeg_parts(img)
    im = pyexiv2.Image(str(img))
    exif0 = im.read_exif()
    im.close()
    monkeypatch.setitem(sys.modules, "pyexiv2", None)  # a stock QGIS: import pyexiv2 fails
    rep = make_report()
    summary = write_metadata(img, rep)
    assert not summary["pyexiv2"]
    assert {w["part"]: w["path"] for w in summary["written"]} == {"gdal": str(img) + ".aux.xml",
                                                                   "xmp": str(img), "exif": str(img)}
    assert not Path(str(img) + ".xmp").exists()
    scan1, segs1 = jpeg_parts(img)
    assert scan1 == scan0 and segs1[0xE2] == segs0[0xE2] and segs1[0xE0] == segs0[0xE0]
    got = read_metadata(img)
    assert got["consistent"] and len(got["copies"]) == 2
    assert_exact(got["resect"], rep)
    attrs = first_description_attributes(Path(img).read_bytes())
    assert float(attrs["resect:X"]) == rep["position"][0] and "Camera:Yaw" in attrs
    assert attrs["resect:Original.Xmp.drone-dji.GimbalYawDegree"] == "+31.50"
    monkeypatch.delitem(sys.modules, "pyexiv2")
    im = pyexiv2.Image(str(img))
    exif1 = im.read_exif()
    im.close()
    for k, v in exif0.items():
        if k != "Exif.Image.GPSTag":
            assert exif1[k] == v, k
    assert exif1["Exif.GPSInfo.GPSLatitudeRef"] == "N" and exif1["Exif.GPSInfo.GPSMapDatum"] == "WGS-84"
    # a second write with pyexiv2 replaces; the originals stay the drone's
    write_metadata(img, rep)
    attrs = first_description_attributes(Path(img).read_bytes())
    assert attrs["resect:Original.Xmp.drone-dji.GimbalYawDegree"] == "+31.50"
    assert len(read_metadata(img)["copies"]) == 2


def test_an_old_sidecar_loses_its_resect_values(tmp_path):
    img = make_png(tmp_path / "old.png")
    side = Path(str(img) + ".xmp")
    side.write_text('<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF '
                    'xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"><rdf:Description rdf:about="" '
                    'xmlns:resect="http://ns.resect.invalid/exterior-orientation/1.0/" resect:X="1"/>'
                    '</rdf:RDF></x:xmpmeta>')
    write_metadata(img, make_report())  # with pyexiv2: in the PNG
    assert not side.exists()
    assert len(read_metadata(img)["copies"]) == 2


def test_cartesian_report_writes_only_domain_and_resect_namespace(tmp_path):
    img = make_jpeg(tmp_path / "c.jpg")
    rep = make_report(frame="cartesian")
    summary = write_metadata(img, rep)
    assert any("no CRS" in n for n in summary["notes"])
    assert summary["skipped"][0]["part"] == "exif" and "cartesian" in summary["skipped"][0]["why"]
    attrs = first_description_attributes(Path(img).read_bytes())
    assert "resect:X" in attrs and not any(k.startswith("Camera:") for k in attrs)
    im = pyexiv2.Image(str(img))
    assert not any(k.startswith("Exif.GPSInfo") for k in im.read_exif())
    im.close()
    got = read_metadata(img)
    assert got["resect"]["crs"] is None and got["resect"]["frame"] == "cartesian"
    assert_exact(got["resect"], rep)


def test_only_and_backup(tmp_path):
    img = make_jpeg(tmp_path / "b.jpg")
    raw0 = Path(img).read_bytes()
    summary = write_metadata(img, make_report(), only="gdal", backup=True)
    assert [w["part"] for w in summary["written"]] == ["gdal"]
    assert Path(img).read_bytes() == raw0  # only the sidecar changed
    orig = Path(str(img) + ".orig")
    assert orig.read_bytes() == raw0
    write_metadata(img, make_report(), only=["xmp", "exif"], backup=True)
    assert orig.read_bytes() == raw0  # kept once: the first original, not the second state
    assert Path(img).read_bytes() != raw0
    with pytest.raises(ResectError, match="unknown part 'pixels'"):
        write_metadata(img, make_report(), only="gdal,pixels")


def test_drone_metadata_as_approximate_orientation(tmp_path):
    img = make_jpeg(tmp_path / "d.jpg")
    got = read_metadata(img)
    assert got["resect"] is None
    dji = [a for a in got["approximate"] if "drone-dji" in a["source"]][0]
    assert dji["gimbal"]["yaw"] == 31.5 and dji["gimbal"]["pitch"] == -85.0
    assert dji["yaw_pitch_roll"]["pitch"] == pytest.approx(5.0)  # Pix4D = DJI + 90
    assert dji["position_wgs84"] == {"lat": 45.2345, "lon": 9.0123, "h": 861.2}
    assert dji["position_std_m"] == [0.021, 0.022, 0.035]
    assert dji["flight"]["yaw"] == 29.1
    R = np.array(dji["rotation_matrix_enu"])
    view = -R[:, 2]
    assert np.degrees(np.arcsin(-view[2])) == pytest.approx(85.0)  # 85° below the horizon
    assert np.degrees(np.arctan2(view[0], view[1])) == pytest.approx(31.5)
    # after a Resect write the difference to the solved attitude is available in one frame
    rep = make_report(alpha=30.0, tilt=5.0)
    write_metadata(img, rep)
    got = read_metadata(img)
    R_solved = np.array(got["resect"]["attitude"]["enu"]["rotation_matrix"])
    before, after = [a for a in got["approximate"] if "drone-dji" in a["source"]]
    assert "as the drone wrote it" in before["source"] and "updated by Resect" in after["source"]
    R_dji = np.array(before["rotation_matrix_enu"])
    diff = np.degrees(np.arccos((np.trace(R_dji.T @ R_solved) - 1) / 2))
    assert diff == pytest.approx(1.5, abs=0.01)  # yaw 31.5 vs 30, pitch 5 vs 5
    assert before["position_wgs84"] == {"lat": 45.2345, "lon": 9.0123, "h": 861.2}
    R_now = np.array(after["rotation_matrix_enu"])
    assert np.abs(R_now - R_solved).max() < 1e-9  # the DJI tags now hold the solved attitude
    gps = [a for a in got["approximate"] if a["source"] == "EXIF GPS"][0]
    assert gps["position_wgs84"]["lat"] == pytest.approx(rep["position_wgs84"]["lat"], abs=1e-9)
    assert gps["img_direction"]["value"] == pytest.approx(30.0, abs=1e-4)


def test_cog_keeps_its_layout(tmp_path):
    img = tmp_path / "c.tif"
    gdal.GetDriverByName("COG").CreateCopy(str(img), mem_image())
    raw0 = img.read_bytes()
    summary = write_metadata(img, make_report())
    assert img.read_bytes() == raw0
    assert {w["part"]: w["path"] for w in summary["written"]} == {"gdal": str(img) + ".aux.xml",
                                                                   "xmp": str(img) + ".xmp"}
    assert "Cloud Optimized" in summary["skipped"][0]["why"]
    assert_exact(read_metadata(img)["resect"], make_report())


def test_uint16_tiff_and_json_report_path(tmp_path):
    img = tmp_path / "u16.tif"
    gdal.GetDriverByName("GTiff").CreateCopy(str(img), mem_image(1, gdal.GDT_UInt16))
    p0 = pixels(img)
    rep_path = tmp_path / "u16.tif.json"
    rep_path.write_text(json.dumps(make_report()))
    write_metadata(str(img), str(rep_path))
    assert pixels(img) == p0
    assert_exact(read_metadata(img)["resect"], make_report())


def test_bigtiff_gets_domain_and_xmp_but_no_exif(tmp_path):
    img = tmp_path / "big.tif"
    gdal.GetDriverByName("GTiff").CreateCopy(str(img), mem_image(), options=["BIGTIFF=YES"])
    assert img.read_bytes()[:4] == b"II+\x00"
    p0 = pixels(img)
    summary = write_metadata(img, make_report())
    assert pixels(img) == p0
    assert {w["part"] for w in summary["written"]} == {"gdal", "xmp"}
    assert "BigTIFF" in summary["skipped"][0]["why"]
    assert_exact(read_metadata(img)["resect"], make_report())


def test_gdal_exception_setting_of_the_caller_is_kept(tmp_path):
    """QGIS runs GDAL without exceptions: a write or read must not switch them on for good."""
    img = make_png(tmp_path / "q.png")
    gdal.DontUseExceptions()
    try:
        write_metadata(img, make_report())
        assert read_metadata(img)["resect"] is not None
        with pytest.raises(ResectError):
            read_metadata(tmp_path / "q.png.aux.xml")
        assert gdal.GetUseExceptions() == 0
    finally:
        gdal.UseExceptions()


def test_sensefly_camera_namespace_is_left_alone(tmp_path):
    """senseFly binds Camera: to its own URI: Pix4D's values are skipped (noted), senseFly's kept."""
    img = tmp_path / "sf.jpg"
    gdal.GetDriverByName("JPEG").CreateCopy(str(img), mem_image())
    packet = ('<x:xmpmeta xmlns:x="adobe:ns:meta/">'
              '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
              '<rdf:Description rdf:about="" xmlns:Camera="http://ns.sensefly.com/Camera/1.0/" '
              'Camera:Yaw="12.5" Camera:Pitch="1.5" Camera:Roll="-0.5"/></rdf:RDF></x:xmpmeta>')
    im = pyexiv2.Image(str(img))
    im.modify_raw_xmp(packet)
    im.close()
    summary = write_metadata(img, make_report())
    assert any("binds the prefix Camera:" in n for n in summary["notes"])
    attrs = first_description_attributes(img.read_bytes())
    assert attrs["Camera:Yaw"] == "12.5" and "resect:X" in attrs and "Camera:GPSXYAccuracy" not in attrs
    got = read_metadata(img)
    assert_exact(got["resect"], make_report())
    sf = [a for a in got["approximate"] if "senseFly" in a["source"]][0]
    assert sf["yaw_pitch_roll"] == {"yaw": 12.5, "pitch": 1.5, "roll": 0.5, "unit": "deg",
                                    "convention": "pix4d"}


def test_a_damaged_copy_is_reported_and_the_other_read(tmp_path):
    img = make_jpeg(tmp_path / "h.jpg")
    rep = make_report()
    write_metadata(img, rep)
    aux = Path(str(img) + ".aux.xml")
    aux.write_text(aux.read_text().replace('<MDI key="ROTATION_MATRIX">', '<MDI key="ROTATION_MATRIX_X">'))
    got = read_metadata(img)
    assert got["problems"] and "lacks the key ROTATION_MATRIX" in got["problems"][0]
    assert list(got["copies"]) == ["XMP resect: (in h.jpg)"]
    assert_exact(got["resect"], rep)
