"""Hostile images and sidecars for write-metadata and read-metadata, with and without pyexiv2.

write-metadata refuses, with one line ``resect: error: …`` and exit 2, an image whose existing
XMP is not well-formed or declares entities, and an image that does not decode completely
(cut short, a damaged scan, a bad chunk) — before anything is written: the folder is
byte-identical afterwards, no sidecar appears.  read-metadata reads what it can and says in
one line ``resect: warning: …`` per thing it ignored what was there and why (exit 0).  No
entity is ever expanded and nothing an external entity names is ever read.  GDAL's own
"Warning 1: …" lines never reach stderr (checked at the file-descriptor level: GDAL writes
there itself), and GDAL's message handler survives exceptions, nesting, threads and a switch of
GDAL's exception mode inside a block.
"""

import hashlib
import json
import re
import struct
import subprocess
import sys
import threading
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

try:
    from osgeo import gdal, osr
except ImportError:  # the headless-core venv has no GDAL: image metadata needs it
    if Path(sys.prefix).name != ".venv-core":
        raise
    pytest.skip("GDAL is not part of the headless core venv", allow_module_level=True)

from resect.core.cli import main
from resect.core.metadata import gdal_domain, infile, jpeg, xmp
from resect.core.metadata.image import _collect, gdal_messages, png_problem, verify_decodes
from resect.core.rotation import angles_from_matrix

gdal.UseExceptions()
ROOT = Path(__file__).resolve().parents[2]
W, H = 80, 60
RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
GOOD = (f'<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF xmlns:rdf="{RDF}">'
        '<rdf:Description rdf:about="" xmlns:d="urn:d" d:v="1"/></rdf:RDF></x:xmpmeta>')
SECRET = "SECRET-9f27c1-NEVER-READ"
TEN_A = "a" * 10


def has_pyexiv2():
    try:
        import pyexiv2  # noqa: F401
    except ImportError:
        return False
    return True


EXIV2 = [pytest.param(True, id="pyexiv2", marks=pytest.mark.skipif(not has_pyexiv2(), reason="no pyexiv2")),
         pytest.param(False, id="stock-qgis")]


# ------------------------------------------------------------------------------ files
def report():
    R = np.eye(3)
    phi, omega, kappa = np.degrees(angles_from_matrix(R, "pok"))
    s = osr.SpatialReference()
    s.ImportFromEPSG(32632)
    return {"method": "collinearity", "converged": True, "n_points": 6, "n_used": 6,
            "position": [500000.125, 5000000.25, 1200.5], "position_std": [0.01, 0.01, 0.02],
            "rotation_matrix": R.tolist(),
            "angles": {"convention": "pok", "unit": "deg", "phi": phi, "omega": omega, "kappa": kappa},
            "angles_std": {"convention": "pok", "unit": "deg", "phi": 0.001, "omega": 0.001, "kappa": 0.002},
            "sigma0": 0.004,
            "camera": {"focal_length": 24.0, "principal_point": [0.0, 0.0], "pixel_size": [0.004, 0.004],
                       "width": W, "height": H,
                       "distortion": {"k1": 0.0, "k2": 0.0, "k3": 0.0, "p1": 0.0, "p2": 0.0}},
            "crs": {"wkt": s.ExportToWkt(["FORMAT=WKT2_2019"]), "epsg": 32632,
                    "name": "WGS 84 / UTM zone 32N"},
            "frame": "local", "position_wgs84": {"lat": 45.1, "lon": 9.0, "h": 1250.0},
            "attitude": {"enu": {"rotation_matrix": R.tolist()}}}


def image(folder, ext, name="img"):
    """An 80 × 60 RGB image of noise (every scan byte matters) and its report beside it."""
    ds = gdal.GetDriverByName("MEM").Create("", W, H, 3)
    rng = np.random.default_rng(4)
    for b in range(3):
        ds.GetRasterBand(b + 1).WriteArray(rng.integers(0, 255, size=(H, W)))
    path = Path(folder) / f"{name}.{ext}"
    gdal.GetDriverByName({"jpg": "JPEG", "tif": "GTiff", "png": "PNG"}[ext]).CreateCopy(str(path), ds)
    ds = None
    rep = Path(folder) / "report.json"
    rep.write_text(json.dumps(report()))
    return path, rep


def packets(folder):
    """The unreadable XMP packets, by name (the external entity names a file in ``folder``)."""
    secret = Path(folder) / "secret.txt"
    secret.write_text(SECRET + "\n")
    return {
        "malformed": GOOD.replace("</rdf:RDF>", "</rdf:RDFX>"),
        "bomb": ('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "' + TEN_A + '">'
                 '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;"><!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">]>'
                 + GOOD.replace('d:v="1"', 'd:v="&c;"')),
        "external": (f'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY e SYSTEM "file://{secret}">]>'
                     + GOOD.replace('d:v="1"', 'd:v="&e;"')),
        "undeclared": GOOD.replace('d:v="1"', 'd:v="&nothere;"'),
        "partial": '<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF',
    }


WHY_WRITE = {"malformed": "not well-formed XML (mismatched tag", "bomb": "has a document type declaration",
             "external": "has a document type declaration",
             "undeclared": "not well-formed XML (undefined entity",
             "partial": "not well-formed XML (no complete x:xmpmeta or rdf:RDF element)"}
WHY_READ = {"malformed": "not well-formed XML (mismatched tag", "bomb": "document type declaration",
            "external": "document type declaration", "undeclared": "not well-formed XML (undefined entity",
            "partial": "not a complete XMP packet"}


def with_packet(path, packet):
    """Put ``packet`` into the image as its XMP (JPEG APP1, TIFF tag 700, PNG iTXt) byte for byte."""
    path = Path(path)
    if path.suffix == ".jpg":
        path.write_bytes(jpeg.with_xmp(path.read_bytes(), packet.encode("utf-8")))
    elif path.suffix == ".tif":
        infile.edit_tiff(path, None, packet, None)
    else:
        data = path.read_bytes()
        body = b"iTXt" + b"XML:com.adobe.xmp\x00\x00\x00\x00\x00" + packet.encode("utf-8")
        chunk = struct.pack(">I", len(body) - 4) + body + struct.pack(">I", zlib.crc32(body))
        end = 8 + 12 + struct.unpack(">I", data[8:12])[0]  # after IHDR
        path.write_bytes(data[:end] + chunk + data[end:])


def snapshot(folder):
    """{name: sha256} of every file in the folder, hidden temporary files included."""
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(Path(folder).iterdir())
            if p.is_file()}


def run(capfd, monkeypatch, argv, exiv2=True):
    """main(argv) in this process: (exit code, stdout, stderr lines), stderr at the fd level."""
    capfd.readouterr()
    with monkeypatch.context() as m:
        if not exiv2:
            m.setitem(sys.modules, "pyexiv2", None)  # import pyexiv2 fails, as in a stock QGIS
        code = main([str(a) for a in argv])
    out, err = capfd.readouterr()
    assert "Traceback" not in err and "Warning 1" not in err and "ERROR 1" not in err, err
    return code, out, err.splitlines()


def refused(capfd, monkeypatch, folder, argv, *words, exiv2=True):
    """Exit 2, one line ``resect: error: …`` naming ``words``; the folder byte-identical."""
    before = snapshot(folder)
    code, out, err = run(capfd, monkeypatch, argv, exiv2)
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith("resect: error: "), err
    for w in words:
        assert w in err[0], (w, err[0])
    assert snapshot(folder) == before
    assert SECRET not in err[0] and SECRET not in out
    return err[0]


# ------------------------------------------------------------------ write: unreadable XMP
@pytest.mark.parametrize("exiv2", EXIV2)
@pytest.mark.parametrize("kind", ["malformed", "bomb", "external", "undeclared", "partial"])
@pytest.mark.parametrize("ext", ["jpg", "tif"])
def test_write_refuses_an_unreadable_xmp_packet(tmp_path, capfd, monkeypatch, ext, kind, exiv2):
    img, rep = image(tmp_path, ext)
    with_packet(img, packets(tmp_path)[kind])
    line = refused(capfd, monkeypatch, tmp_path, ["write-metadata", img, rep], str(img), WHY_WRITE[kind],
                   "nothing was changed", exiv2=exiv2)
    assert "XMP Toolkit" not in line  # the project's own parser names the cause, before exiv2 would


@pytest.mark.skipif(not has_pyexiv2(), reason="the PNG's own XMP is written through pyexiv2 only")
@pytest.mark.parametrize("kind", ["malformed", "bomb", "external"])
def test_write_refuses_an_unreadable_xmp_packet_in_a_png(tmp_path, capfd, monkeypatch, kind):
    img, rep = image(tmp_path, "png")
    with_packet(img, packets(tmp_path)[kind])
    refused(capfd, monkeypatch, tmp_path, ["write-metadata", img, rep], str(img), WHY_WRITE[kind])


@pytest.mark.skipif(not has_pyexiv2(), reason="exiv2's own refusal")
def test_exiv2_refusing_the_xmp_is_one_line_too(tmp_path, capfd, monkeypatch):
    """--only exif never parses the XMP itself; exiv2 does on opening the file and refuses it."""
    img, rep = image(tmp_path, "jpg")
    with_packet(img, packets(tmp_path)["bomb"])
    refused(capfd, monkeypatch, tmp_path, ["write-metadata", img, rep, "--only", "exif"],
            "exiv2 cannot read the image's metadata (XMP Toolkit error 201")


def test_without_pyexiv2_gps_goes_in_and_the_unreadable_xmp_stays_as_it_was(tmp_path, capfd, monkeypatch):
    img, rep = image(tmp_path, "jpg")
    bad = packets(tmp_path)["bomb"]
    with_packet(img, bad)
    code, out, err = run(capfd, monkeypatch, ["write-metadata", img, rep, "--only", "exif"], exiv2=False)
    assert code == 0 and err == [], err
    assert jpeg.xmp_packet(img.read_bytes()) == bad.encode("utf-8")
    assert "wrote exif" in out


def test_a_jpeg_without_exif_gets_gps_without_pyexiv2(tmp_path, capfd, monkeypatch):
    """GDAL's JPEGs carry no EXIF block: the one written holds only the GPS IFD (nothing else changed)."""
    img, rep = image(tmp_path, "jpg")
    assert jpeg.exif_block(img.read_bytes()) is None
    code, out, err = run(capfd, monkeypatch, ["write-metadata", img, rep], exiv2=False)
    assert code == 0 and err == [], err
    code, out, err = run(capfd, monkeypatch, ["read-metadata", img, "--format", "json"], exiv2=False)
    got = json.loads(out)
    assert got["resect"]["position"] == report()["position"] and got["problems"] == []
    gps = [a for a in got["approximate"] if a["source"] == "EXIF GPS"]
    assert gps and abs(gps[0]["position_wgs84"]["lat"] - 45.1) < 1e-9


# --------------------------------------------------------- write: images that do not decode
def cut_jpeg(data, how):
    sos = jpeg.segments(data)[-1][2]
    if how == "half":
        return data[: (sos + len(data)) // 2]
    if how == "no-eoi":
        return data[:-2]
    if how == "early-eoi":  # the scan stops short but the markers are whole: libjpeg's warning tells
        return data[: sos + 300] + b"\xff\xd9"
    assert how == "zeros"  # a damaged scan, structure intact
    return data[: sos + 300] + bytes(200) + data[sos + 500:]


def cut_png(data, how):
    if how == "half":
        return data[: len(data) // 2]
    if how == "no-iend":
        return data[:-12]
    i = 8
    while data[i + 4:i + 8] != b"IDAT":
        i += 12 + struct.unpack(">I", data[i:i + 4])[0]
    n = struct.unpack(">I", data[i:i + 4])[0]
    body = bytearray(data[i + 4:i + 8 + n])
    body[4 + n // 2:4 + n // 2 + 16] = bytes(16)  # the zlib stream damaged
    if how == "bad-crc":
        return data[:i + 4] + bytes(body) + data[i + 8 + n:]
    assert how == "bad-zlib"  # the damaged stream with a correct CRC: only decoding finds it
    return data[:i + 4] + bytes(body) + struct.pack(">I", zlib.crc32(bytes(body))) + data[i + 12 + n:]


DAMAGE = [("jpg", "half", "without an end-of-image marker"),
          ("jpg", "no-eoi", "without an end-of-image marker"),
          ("jpg", "early-eoi", "libjpeg: Corrupt JPEG data"), ("jpg", "zeros", "libjpeg: Corrupt JPEG data"),
          ("tif", "half", "TIFFReadEncodedStrip"),
          ("png", "half", "before the IEND chunk"), ("png", "no-iend", "before the IEND chunk"),
          ("png", "bad-crc", "does not match"), ("png", "bad-zlib", "libpng")]


@pytest.mark.parametrize("exiv2", EXIV2)
@pytest.mark.parametrize("only", [None, "gdal"], ids=["all", "only-gdal"])
@pytest.mark.parametrize("ext, how, cause", DAMAGE, ids=[f"{e}-{h}" for e, h, _ in DAMAGE])
def test_write_refuses_an_image_that_does_not_decode(tmp_path, capfd, monkeypatch, ext, how, cause, only,
                                                     exiv2):
    """Nothing is written — not even the sidecar a --only gdal write of a JPEG or PNG would make."""
    img, rep = image(tmp_path, ext)
    data = img.read_bytes()
    if ext == "tif":
        img.write_bytes(data[: len(data) * 2 // 3])
    else:
        img.write_bytes((cut_jpeg if ext == "jpg" else cut_png)(data, how))
    argv = ["write-metadata", img, rep] + (["--only", only] if only else [])
    refused(capfd, monkeypatch, tmp_path, argv, str(img), "does not decode completely", cause,
            "truncated or damaged; nothing was changed", exiv2=exiv2)
    assert not Path(str(img) + ".aux.xml").exists() and not Path(str(img) + ".xmp").exists()


def test_the_structure_checks():
    assert png_problem(b"GIF89a") == "no PNG signature"
    assert jpeg.end_problem(b"\xff\xd8\xff\xd9") is not None  # no scan at all
    good = b"\xff\xd8\xff\xdb\x00\x04\x00\x00\xff\xda\x00\x02\x12\xff\x00\x34\xff\xd0\x56\xff\xd9"
    assert jpeg.end_problem(good) is None  # a stuffed 0xFF00 and a restart marker belong to the scan
    assert jpeg.end_problem(good + b"trailer after EOI") is None
    assert "runs past the end" in jpeg.end_problem(good[:-2] + b"\xff\xc4\x40\x00")


def test_a_progressive_jpeg_and_intact_images_decode(tmp_path):
    ds = gdal.GetDriverByName("MEM").Create("", 640, 480, 3)
    ds.GetRasterBand(1).Fill(7)
    gdal.GetDriverByName("JPEG").CreateCopy(str(tmp_path / "p.jpg"), ds, options=["PROGRESSIVE=ON"])
    ds = None
    assert (tmp_path / "p.jpg").read_bytes().count(b"\xff\xda") > 1  # several scans
    verify_decodes(tmp_path / "p.jpg", "jpeg")
    for ext, kind in (("jpg", "jpeg"), ("tif", "tiff"), ("png", "png")):
        img, _ = image(tmp_path, ext)
        assert len(verify_decodes(img, kind)) == 64


# ------------------------------------------------------------------ read: what was ignored
def read(capfd, monkeypatch, folder, img, exiv2=True, fmt="text"):
    """read-metadata: exit 0, stdout, the stderr lines; nothing changed in the folder."""
    before = snapshot(folder)
    code, out, err = run(capfd, monkeypatch, ["read-metadata", img, "--format", fmt], exiv2)
    assert code == 0, err
    assert snapshot(folder) == before
    assert SECRET not in out and SECRET not in "".join(err)
    assert TEN_A * 2 not in out  # no entity expanded
    return out, err


@pytest.mark.parametrize("exiv2", EXIV2)
@pytest.mark.parametrize("kind", ["malformed", "bomb", "external", "undeclared", "partial"])
@pytest.mark.parametrize("ext", ["jpg", "tif"])
def test_read_says_which_xmp_it_ignored_and_why(tmp_path, capfd, monkeypatch, ext, kind, exiv2):
    img, _ = image(tmp_path, ext)
    with_packet(img, packets(tmp_path)[kind])
    out, err = read(capfd, monkeypatch, tmp_path, img, exiv2)
    assert "no Resect exterior orientation" in out and "WARNING" not in out
    assert len(err) == 1, err
    assert err[0].startswith(f"resect: warning: XMP packet (in img.{ext}) ignored: "), err
    assert WHY_READ[kind] in err[0]
    got, err = read(capfd, monkeypatch, tmp_path, img, exiv2, fmt="json")
    assert json.loads(got)["problems"] == [err[0][len("resect: warning: "):]]


def test_read_says_which_xmp_sidecar_it_ignored(tmp_path, capfd, monkeypatch):
    img, _ = image(tmp_path, "png")
    Path(str(img) + ".xmp").write_text(packets(tmp_path)["external"])
    out, err = read(capfd, monkeypatch, tmp_path, img)
    assert err == ["resect: warning: XMP sidecar img.png.xmp ignored: it has a document type declaration, "
                   "which XMP does not allow (its entities were not expanded and nothing it names was read)"]


def _aux_good(tmp_path, capfd, monkeypatch):
    """A JPEG with the Resect result in its sidecar only (--only gdal), and that sidecar's text."""
    img, rep = image(tmp_path, "jpg")
    code, _, err = run(capfd, monkeypatch, ["write-metadata", img, rep, "--only", "gdal"])
    assert code == 0, err
    aux = Path(str(img) + ".aux.xml")
    return img, aux, aux.read_text()


AUX = [("word", lambda t: t.replace('"X">500000.125<', '"X">abc<'),
        "key X holds a value that is not a number"),
       ("nan", lambda t: t.replace('"X">500000.125<', '"X">nan<'), "key X holds 'nan', not a finite number"),
       ("inf", lambda t: t.replace('"Z">1200.5<', '"Z">-inf<'), "key Z holds '-inf', not a finite number"),
       ("empty", lambda t: t.replace('"X">500000.125<', '"X"><'), "key X must hold 1 number, found 0"),
       ("no-x", lambda t: re.sub(r'\s*<MDI key="X">[^<]*</MDI>', "", t), "lacks the key X"),
       ("matrix", lambda t: re.sub(r'(<MDI key="ROTATION_MATRIX">)[^<]*', r"\g<1>1 0 0", t),
        "key ROTATION_MATRIX must hold 9 numbers, found 3"),
       ("malformed", lambda t: t.replace("</PAMDataset>", ""), "not well-formed XML (no element found"),
       ("root", lambda t: t.replace("PAMDataset", "Dataset"),
        "not a GDAL PAM sidecar (its root element is Dataset)"),
       ("bomb", lambda t: ('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "' + TEN_A + '">'
                           '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]>\n'
                           + t.replace("500000.125", "&b;")),
        "it has a document type declaration, which GDAL never writes (its entities were not expanded)")]


@pytest.mark.parametrize("name, change, why", AUX, ids=[a[0] for a in AUX])
def test_read_says_which_sidecar_values_it_ignored(tmp_path, capfd, monkeypatch, name, change, why):
    img, aux, text = _aux_good(tmp_path, capfd, monkeypatch)
    aux.write_text(change(text))
    out, err = read(capfd, monkeypatch, tmp_path, img)
    assert "no Resect exterior orientation" in out
    assert len(err) == 1 and err[0].startswith("resect: warning: "), err
    assert "img.jpg.aux.xml" in err[0] and "ignored" in err[0] and why in err[0], err


def test_read_finds_the_other_copy_and_names_the_broken_one(tmp_path, capfd, monkeypatch):
    img, rep = image(tmp_path, "png")
    code, _, err = run(capfd, monkeypatch, ["write-metadata", img, rep])
    assert code == 0, err
    aux = Path(str(img) + ".aux.xml")
    aux.write_text(aux.read_text().replace('"Y">5000000.25<', '"Y">inf<'))
    out, err = read(capfd, monkeypatch, tmp_path, img)
    assert "Resect result from XMP resect: (in img.png)" in out and "X 500000.125" in out
    assert err == [f"resect: warning: GDAL EXTERIOR_ORIENTATION domain (in img.png.aux.xml) ignored: {aux}: "
                   "key Y holds 'inf', not a finite number"]


def test_write_refuses_a_sidecar_with_a_dtd(tmp_path, capfd, monkeypatch):
    img, aux, text = _aux_good(tmp_path, capfd, monkeypatch)
    aux.write_text(AUX[-1][1](text))
    refused(capfd, monkeypatch, tmp_path, ["write-metadata", img, tmp_path / "report.json"],
            "aux.xml: the sidecar has a document type declaration")


# ----------------------------------------------------------- entities stay unexpanded
def test_no_entity_is_expanded_and_nothing_external_is_read(tmp_path):
    p = packets(tmp_path)
    for kind in ("bomb", "external"):
        text = p[kind]
        assert xmp.parse(text) == {} and xmp.opensfm_attributes(text) == {}
        assert "document type declaration" in xmp.problem(text)
        pam = f'<?xml version="1.0"?>{text[text.index("<!DOCTYPE"):text.index("]>") + 2]}<PAMDataset>' \
              '<Metadata domain="EXTERIOR_ORIENTATION"><MDI key="X">&a;</MDI></Metadata></PAMDataset>'
        assert gdal_domain.pam_read(pam) == (None, "it has a document type declaration, which GDAL never "
                                                   "writes (its entities were not expanded)")
        with pytest.raises(Exception, match="document type declaration"):
            gdal_domain.pam_with_domain(pam, {"X": "1"}, "x.aux.xml")
        with pytest.raises(Exception, match="document type declaration"):
            gdal_domain.tiff_metadata(pam.replace("PAMDataset", "GDALMetadata"), {"X": "1"}, {}, "x.tif")
    assert xmp.problem(GOOD) is None and xmp.problem(None) is None and xmp.problem("\x00 \n") is None


def _small(ext):
    ds = gdal.GetDriverByName("MEM").Create("", 16, 12, 1)
    ds.GetRasterBand(1).WriteArray(np.arange(16 * 12, dtype=np.uint8).reshape(12, 16))
    name = f"/vsimem/small.{ext}"
    gdal.GetDriverByName({"jpg": "JPEG", "png": "PNG"}[ext]).CreateCopy(name, ds)
    ds = None
    f = gdal.VSIFOpenL(name, "rb")
    data = gdal.VSIFReadL(1, 1 << 20, f)
    gdal.VSIFCloseL(f)
    gdal.Unlink(name)
    return data


SMALL = {"jpg": _small("jpg"), "png": _small("png")}


def _mutated(data):
    return st.tuples(st.integers(0, len(data)), st.lists(st.tuples(st.integers(0, len(data) - 1),
                                                                   st.integers(0, 255)), max_size=6)).map(
        lambda t: bytes(_apply(data[:t[0]], t[1])))


def _apply(data, flips):
    out = bytearray(data)
    for i, v in flips:
        if i < len(out):
            out[i] = v
    return out


@settings(max_examples=150, deadline=2000, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(jpg=_mutated(SMALL["jpg"]), png=_mutated(SMALL["png"]), text=st.text(max_size=300))
def test_the_checks_of_damaged_bytes_only_answer(jpg, png, text):
    """Cut and flipped images, any text as XMP or sidecar: a reason or None, never an exception."""
    for answer in (jpeg.end_problem(jpg), png_problem(png), xmp.problem(text), xmp.problem(text.encode()),
                   gdal_domain.pam_read(text)[1]):
        assert answer is None or isinstance(answer, str)
    assert jpeg.end_problem(SMALL["jpg"]) is None and png_problem(SMALL["png"]) is None


# ------------------------------------------------------------------ GDAL's message handler
def test_messages_nest_per_block_and_per_thread(capfd):
    with gdal_messages() as outer:
        gdal.Error(gdal.CE_Warning, 1, "first")
        with gdal_messages() as inner:
            gdal.Error(gdal.CE_Warning, 1, "second")
        seen = []

        def worker():
            with gdal_messages() as mine:
                gdal.Error(gdal.CE_Warning, 1, "in a thread")
            seen.extend(mine)

        t = threading.Thread(target=worker)
        t.start()
        t.join()
        gdal.Error(gdal.CE_Warning, 1, "third")
    assert outer == ["first", "third"] and inner == ["second"] and seen == ["in a thread"]
    assert "Warning" not in capfd.readouterr().err


def test_the_handler_is_popped_after_an_exception_and_never_raises(capfd):
    with pytest.raises(ZeroDivisionError):
        with gdal_messages() as messages:
            raise ZeroDivisionError("inside the block")
    gdal.Error(gdal.CE_Warning, 1, "after the block")  # GDAL's own handler again: printed, not collected
    assert messages == [] and "after the block" in capfd.readouterr().err
    with gdal_messages() as messages:
        _collect(None, None, None)  # what GDAL would never pass: nothing raised, nothing kept
        _collect(2, 1, b"\xff\xfe")
        _collect(1, 0, "a debug message")
    assert messages == ["b'\\xff\\xfe'"]


STRESS = r"""
import gc, sys
import numpy as np
from osgeo import gdal
from resect.core.metadata.image import gdal_messages, gdal_exceptions
folder = sys.argv[1]
ds = gdal.GetDriverByName("MEM").Create("", 64, 64, 1)
ds.GetRasterBand(1).WriteArray(np.arange(64 * 64, dtype=np.uint8).reshape(64, 64))
gdal.GetDriverByName("JPEG").CreateCopy(folder + "/ok.jpg", ds)
ds = None
data = open(folder + "/ok.jpg", "rb").read()
open(folder + "/cut.jpg", "wb").write(data[: len(data) // 2])
seen = set()
for i in range(60):
    gdal.DontUseExceptions() if i % 2 else gdal.UseExceptions()
    with gdal_messages() as m:
        with gdal_exceptions():  # GDAL 3.6 copies the handler on top of the stack when this switches
            gdal.UseExceptions()
        cut = gdal.Open(folder + "/cut.jpg")  # the dataset held while its band is read
        cut.GetRasterBand(1).Checksum()
        cut = None
    seen.update(m)
    junk = [bytearray(4096) for _ in range(50)]  # reuse what was freed
    del junk
    gc.collect()
    cut = gdal.Open(folder + "/cut.jpg")  # no block: GDAL's own handler, whatever it was given
    cut.GetRasterBand(1).Checksum()
    cut = None
print(sorted(seen))
"""


def test_the_handler_survives_switching_exceptions_and_freed_memory(tmp_path):
    """Exceptions switched on and off inside and outside blocks, freed memory reused, warnings with
    and without a block: in a child process, so that a crash fails this test, not the run."""
    p = subprocess.run([sys.executable, "-c", STRESS, str(tmp_path)], capture_output=True, text=True,
                       timeout=300, cwd=ROOT)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "libjpeg: Premature end of JPEG file" in p.stdout


def test_no_band_outlives_its_dataset_in_the_code():
    """GDAL 3.6's bindings keep no dataset alive from its band: ``gdal.Open(path)`` chained straight
    into ``GetRasterBand`` frees the dataset at once and the band's next call reads freed memory (a
    segmentation fault in Checksum in a full test run, where the memory gets reused; alone it
    passed)."""
    chained = re.compile(r"\bOpen(?:Ex)?\((?:[^()]|\([^()]*\))*\)\s*\.\s*GetRasterBand\(")
    found = []
    for folder in ("core", "plugin", "tests"):
        for path in (ROOT / folder).rglob("*.py"):
            for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if chained.search(line) and "chained = " not in line:
                    found.append(f"{path.relative_to(ROOT)}:{n}")
    assert found == []


# ------------------------------------------------------------------ DEM reading
def test_a_dem_cut_short_is_refused_in_one_line(tmp_path, capfd, monkeypatch):
    """GDAL would carry on past libjpeg's 'Premature end of JPEG file' with made-up rows of heights."""
    ds = gdal.GetDriverByName("MEM").Create("", 200, 200, 1)
    jj, ii = np.meshgrid(np.arange(200), np.arange(200))
    ds.GetRasterBand(1).WriteArray((100 + 50 * np.sin(jj / 9.0) * np.cos(ii / 7.0)).astype(np.uint8))
    dem = tmp_path / "dem.jpg"
    gdal.GetDriverByName("JPEG").CreateCopy(str(dem), ds, options=["WORLDFILE=YES"])
    ds = None
    (tmp_path / "dem.wld").write_text("5\n0\n0\n-5\n500002.5\n5000997.5\n")
    data = dem.read_bytes()
    dem.write_bytes(data[: len(data) * 3 // 4])
    rep = report()
    rep["frame"] = "grid"
    (tmp_path / "pose.json").write_text(json.dumps(rep))
    (tmp_path / "px.csv").write_text("id,col,row\np,40,30\n")
    pose = tmp_path / "pose.json"
    for argv in (["monoplot", pose, tmp_path / "px.csv"], ["footprint", pose]):
        refused(capfd, monkeypatch, tmp_path, argv + ["--dem", dem, "--dem-crs", "EPSG:32632"],
                "dem.jpg: the DEM's heights do not decode completely (libjpeg: Premature end of JPEG file)")
