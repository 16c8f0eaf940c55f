"""Property tests of every reader of user files: hostile bytes never escape as anything but ResectError.

For each reader, random text and random mutations of a valid file (bytes flipped, lines cut,
cells replaced, the file truncated) must either be read or be refused with a
:class:`~resect.core.ResectError` — never another exception, never a hang (hypothesis' deadline),
never an allocation without bound (the inputs are small; a reader that multiplies them, as an
XML entity bomb would, fails the deadline).
"""

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from resect.core import Camera, ResectError, parse_csv
from resect.core.importers import (
    read_dbat_control,
    read_dbat_markpts,
    read_dbat_project,
    read_photomodeler,
    read_reference_eo,
)
from resect.core.metadata import xmp
from resect.core.metadata.orientation import from_report
from resect.core.odm import parse_gcp_list
from resect.core.points_file import parse_points

ROOT = Path(__file__).resolve().parents[2]
TEXTBOOK = ROOT / "resources" / "examples" / "textbook"
DBAT = ROOT.parent / "shared" / "realdata" / "dbat"
GOLDEN = Path(__file__).resolve().parent / "data" / "golden"

SETTINGS = settings(max_examples=150, deadline=2000, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

GCP_CSV = (TEXTBOOK / "gcps.csv").read_text(encoding="utf-8")
CAMERA_JSON = (TEXTBOOK / "camera.json").read_text(encoding="utf-8")
POINTS = """#CRS: GEOGCRS["WGS 84",DATUM["WGS 84",ELLIPSOID["WGS 84",6378137,298.257223563]]]
mapX,mapY,sourceX,sourceY,enable,dX,dY,residual
11.5,48.1,100.5,-200.25,1,0,0,0
11.6,48.2,300.5,-400.25,0,0,0,0
"""
GCP_LIST = """WGS84 UTM 32N
681292.361 5351443.588 350.149 1520.5 980.25 IMG_0001.JPG P1
682762.291 5352747.297 447.346 2020.5 1080.25 IMG_0001.JPG P2
"""
REPORT = (GOLDEN / "utm-local.json").read_text(encoding="utf-8")
XMP = ('<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
       '<rdf:Description xmlns:Camera="http://pix4d.com/camera/1.0/" Camera:Yaw="12.5" Camera:Pitch="-3">'
       '<Camera:BandName><rdf:Seq><rdf:li>Blue</rdf:li></rdf:Seq></Camera:BandName>'
       '</rdf:Description></rdf:RDF></x:xmpmeta>')


def mutations(text: str):
    """Strategies of damaged versions of a valid file: flipped bytes, cut lines, swapped cells."""
    data = text.encode("utf-8")

    def flip(draw_pos_val):
        pos, val = draw_pos_val
        b = bytearray(data)
        b[pos % len(b)] = val
        return bytes(b)

    def cut(k):
        return data[: k % (len(data) + 1)]

    def insert(args):
        pos, junk = args
        p = pos % (len(data) + 1)
        return data[:p] + junk + data[p:]

    def cell(args):
        line, col, value = args
        lines = text.splitlines()
        row = lines[line % len(lines)]
        sep = ";" if ";" in row else ("\t" if "\t" in row else ("," if "," in row else " "))
        cells = row.split(sep)
        cells[col % len(cells)] = value
        lines[line % len(lines)] = sep.join(cells)
        return "\n".join(lines).encode("utf-8", "surrogatepass")

    ints = st.integers(min_value=0, max_value=10_000)
    values = st.sampled_from(["", "nan", "inf", "-inf", "1e308", "-1e309", "abc", "1,5", "  ",
                              "0x10", "1e-320", "\x00", "é", '"', "#", "9" * 400])
    return st.one_of(
        st.tuples(ints, st.integers(0, 255)).map(flip),
        ints.map(cut),
        st.tuples(ints, st.binary(max_size=40)).map(insert),
        st.tuples(ints, ints, values).map(cell),
    )


def hostile(text: str):
    """Random text, random bytes and mutations of ``text``."""
    return st.one_of(st.text(max_size=400).map(lambda s: s.encode("utf-8", "surrogatepass")),
                     st.binary(max_size=400), mutations(text))


def _decode(raw: bytes) -> str:
    return raw.decode("utf-8", errors="replace")


def _only_resect_errors(fn, *args):
    try:
        fn(*args)
    except ResectError as exc:
        message = str(exc)
        assert message and "\n" not in message.strip(), repr(message)  # one line for the user


# -- text readers (the text is already decoded; read_text refuses non-UTF-8 for every file reader)
@SETTINGS
@given(hostile(GCP_CSV))
def test_gcp_csv(raw):
    _only_resect_errors(parse_csv, _decode(raw), "gcps.csv")


@SETTINGS
@given(hostile(POINTS))
def test_georeferencer_points(raw):
    _only_resect_errors(parse_points, _decode(raw), "image.points")


@SETTINGS
@given(hostile(GCP_LIST))
def test_gcp_list(raw):
    _only_resect_errors(parse_gcp_list, _decode(raw), "gcp_list.txt")


@SETTINGS
@given(hostile(CAMERA_JSON))
def test_camera_json(tmp_path, raw):
    path = tmp_path / "camera.json"
    path.write_bytes(raw)
    _only_resect_errors(Camera.from_json, path)


@SETTINGS
@given(st.recursive(st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=8),
                    lambda kids: st.lists(kids, max_size=4) | st.dictionaries(
                        st.sampled_from(["focal_length", "principal_point", "pixel_size", "width",
                                         "height", "distortion", "k1", "name", "principal_point_origin"]),
                        kids, max_size=6), max_leaves=20))
def test_camera_dict_any_json_value(value):
    _only_resect_errors(Camera.from_dict, value, "camera.json")


@SETTINGS
@given(hostile(REPORT))
def test_report_json(tmp_path, raw):
    path = tmp_path / "report.json"
    path.write_bytes(raw)
    _only_resect_errors(from_report, path)


@SETTINGS
@given(hostile(XMP))
def test_xmp_readers(raw):
    for reader in (xmp.parse, xmp.opensfm_attributes, xmp.extract):
        _only_resect_errors(reader, raw)
        _only_resect_errors(reader, _decode(raw))


# -- readers of other packages' exports (file paths); their valid inputs are the published data
@pytest.mark.parametrize("reader, sample", [
    (read_photomodeler, DBAT / "camcal" / "camcal-pmexport.txt"),
    (read_dbat_markpts, DBAT / "sxb" / "markpts.txt"),
    (read_dbat_control, DBAT / "sxb" / "sxb-control.txt"),
    (read_dbat_project, DBAT / "sxb" / "sxb.xml"),
    (read_reference_eo, DBAT / "sxb" / "reference_eo.csv"),
], ids=lambda v: getattr(v, "__name__", None) or Path(v).name)
def test_importers(tmp_path, reader, sample):
    # the head of the published file (the property is about the parser, not the size)
    text = "\n".join(sample.read_text(encoding="utf-8-sig").splitlines()[:60])
    _only_resect_errors(reader, _write(tmp_path, sample.name, text.encode("utf-8")))

    @SETTINGS
    @given(hostile(text))
    def check(raw):
        _only_resect_errors(reader, _write(tmp_path, sample.name, raw))

    check()


def _write(folder, name, raw):
    path = folder / name
    path.write_bytes(raw)
    return path


def test_valid_samples_still_parse():
    """The seeds of the mutations are themselves valid (else the properties test nothing)."""
    assert len(parse_csv(GCP_CSV, "gcps.csv")) == 4
    assert len(parse_points(POINTS).map_xy) == 2
    assert len(parse_gcp_list(GCP_LIST).images["IMG_0001.JPG"]) == 2
    assert json.loads(REPORT)["position"]
    assert xmp.opensfm_attributes(XMP)["Camera:Yaw"] == "12.5"
