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


# -- the many-image GCP CSV of solve-batch: the bulk reader reads what the single-image one does
def _reference_batch(path):
    """The single-image reader over a many-image file, line by line (what solve-batch did before
    it read in bulk): per image, parse_csv of the header and the image's rows; the first error."""
    import csv as _csv
    import io as _io
    import re as _re

    text = path.read_bytes().decode("utf-8-sig")
    header = col = None
    block, numbers, name, seen, out = [], [], None, set(), []

    def parse():
        try:
            return parse_csv("\n".join([header] + block), source=f"{path}, image {name}")
        except ResectError as exc:
            nums = [header_no] + numbers
            msg = _re.sub(r", line (\d+)", lambda m: f", line {nums[int(m.group(1)) - 1]}", str(exc))
            source = f"{path}, image {name}"
            raise ResectError(msg if msg.startswith(source) else f"{source}: {msg}") from None

    for lineno, line in enumerate(_io.StringIO(text, newline=""), 1):
        t = line.rstrip("\r\n")
        if not t.strip() or t.lstrip().startswith("#"):
            continue
        if header is None:
            header, header_no = t, lineno
            delim = max([",", ";", "\t"], key=t.count)
            low = [h.strip().lower() for h in next(_csv.reader([t], delimiter=delim))]
            col = next((low.index(c) for c in ("image", "photo", "img", "image_id") if c in low), None)
            if col is None:
                raise ResectError(f"{path}: missing column 'image' (the image each point is measured in)")
            continue
        cells = next(_csv.reader([t], delimiter=delim))
        image = cells[col].strip() if col < len(cells) else ""
        if not image:
            raise ResectError(f"{path}, line {lineno}: empty image name")
        if image != name:
            if block:
                out.append((name, parse()))
            if image in seen:
                raise ResectError(f"{path}, line {lineno}: image {image!r} appears again after other images; "
                                  "keep each image's rows in one block")
            seen.add(image)
            name, block, numbers = image, [], []
        block.append(t)
        numbers.append(lineno)
    if header is None:
        raise ResectError(f"{path}: the file is empty (no header, no points)")
    if block:
        out.append((name, parse()))
    if not out:
        raise ResectError(f"{path}: no points after the header")
    return out


# cells: numbers in the forms files hold (the scanner's exact fast path and the ones it leaves
# to float: 17 digits, exponents, underscores, full-width digits, long zeros), and bad cells
NUMBERS = st.one_of(
    st.floats(-1e6, 1e6).map(lambda v: f"{v:.3f}"),
    st.floats(-1e6, 1e6).map(repr),
    st.floats(-1e6, 1e6).map(lambda v: f"{v:.6e}"),
    st.integers(-10**6, 10**6).map(str),
    st.sampled_from(["+.5", "5.", "-0", "0.000123", "1e5", " 2.5 ", "1_000", "１２", "0." + "0" * 30 + "1",
                     "1e-30", "3E-22", "123456.78901234567", "900719925.4740993", "4e-5", "-1.5E+2"]),
)
BAD = st.sampled_from(["", "abc", "nan", "inf", "-inf", "1e309", "1e10", ".", "1e", "--1", "1.2.3",
                       "0x10", "9" * 20, "2e22", "-12345678901234567890"])
USE_OK = st.sampled_from(["", "1", "0", "yes", "No", "TRUE", "check", "C", "unused", " y "])
DEFECTS = ("cell", "sigma", "use", "id", "duplicate id", "short row", "empty image", "image again",
           "quote", "comment quote", "lone cr")


@st.composite
def batch_csvs(draw):
    """A many-image GCP CSV: a random header (delimiter, column names and order, optional σ
    and use columns, extra columns), blocks of rows per image, comments, blank lines, CRLF; and
    in half of them one or two defects (a bad cell, σ or use word, an empty or duplicate id, a
    short row, an empty or repeated image, a quote, a lone CR)."""
    delim = draw(st.sampled_from([",", ";", "\t"]))
    img = ["col", "row"] if draw(st.booleans()) else ["x", "y"]
    opt = draw(st.lists(st.sampled_from(["sx", "sy", "sX", "sY", "sZ", "use", "note"]), unique=True,
                        max_size=4))
    order = draw(st.permutations(["image", "id", *img, "X", "Y", "Z", *opt]))
    names = {"image": draw(st.sampled_from(["image", "Photo", "IMG", "image_id"])),
             "Z": draw(st.sampled_from(["Z", "z", "height"]))}
    rows = []  # (image index, cells)
    for b in range(draw(st.integers(1, 6))):
        name = draw(st.sampled_from([f"IMG_{b}", f" IMG_{b} ", f"Bild_{b}.jpg", f"Ü{b}"]))
        for k in range(draw(st.integers(1, 7))):
            cells = {"image": name, "id": f"p{k}", "note": draw(st.sampled_from(["", "x", "a b", "é"]))}
            for c in order:
                if c == "use":
                    cells[c] = draw(USE_OK)
                elif c in ("sx", "sy", "sX", "sY", "sZ"):
                    cells[c] = draw(st.sampled_from(["", "0.01", "0.5", "1e-3"]))
                elif c not in cells:
                    cells[c] = draw(NUMBERS)
            rows.append(cells)
    comments = set(draw(st.lists(st.integers(0, len(rows)), max_size=3)))
    broken = {}  # row -> how
    for defect in draw(st.lists(st.sampled_from(DEFECTS), max_size=2)) if draw(st.booleans()) else []:
        r = draw(st.integers(0, len(rows) - 1))
        cells = rows[r]
        if defect == "cell":
            cells[draw(st.sampled_from([*img, "X", "Y", "Z"]))] = draw(BAD)
        elif defect == "sigma" and any(c in order for c in ("sx", "sy", "sX", "sY", "sZ")):
            cells[next(c for c in order if c in ("sx", "sy", "sX", "sY", "sZ"))] = draw(
                st.sampled_from(["-1", "0", "abc", "nan", "1e10"]))
        elif defect == "use" and "use" in order:
            cells["use"] = draw(st.sampled_from(["maybe", "ja", "2"]))
        elif defect == "id":
            cells["id"] = draw(st.sampled_from(["", " "]))
        elif defect == "duplicate id" and r > 0 and rows[r - 1]["image"] == cells["image"]:
            cells["id"] = rows[r - 1]["id"]
        elif defect == "empty image":
            cells["image"] = draw(st.sampled_from(["", "  "]))
        elif defect == "image again":
            cells["image"] = rows[0]["image"]
        else:
            broken[r] = defect
    lines = [draw(st.sampled_from(["", "# many images\n"])) + delim.join(names.get(c, c) for c in order)]
    for r, cells in enumerate(rows):
        if r in comments:
            lines.append(draw(st.sampled_from(["", "   ", "# a comment", "\t"])))
        row = [cells[c] for c in order]
        how = broken.get(r)
        if how == "short row":
            row = row[:-1]
        elif how == "quote":
            row[0] = f'"{row[0]}"'
        line = delim.join(row)
        if how == "comment quote":
            lines.append('# a comment, with "quotes"')
        elif how == "lone cr":
            line += "\r"
        lines.append(line)
    end = draw(st.sampled_from(["\n", "\r\n"]))
    return (end.join(lines) + draw(st.sampled_from([end, ""]))).encode("utf-8")


def _outcome(fn):
    try:
        return [(name, p) for name, p in fn()]
    except ResectError as exc:
        return str(exc)


def _same_points(a, b):
    assert a.ids == b.ids and a.roles == b.roles and a.unit == b.unit
    assert a.image.tobytes() == b.image.tobytes() and a.ground.tobytes() == b.ground.tobytes()
    for s, t in ((a.image_sigma, b.image_sigma), (a.ground_sigma, b.ground_sigma)):
        assert (s is None) == (t is None) and (s is None or s.tobytes() == t.tobytes())


# no deadline: the first compiled call of a process imports numba and loads the scanner
BATCH_SETTINGS = settings(SETTINGS, max_examples=300, deadline=None)


@BATCH_SETTINGS
@given(raw=batch_csvs(), chunk=st.integers(1, 4), compiled=st.booleans())
def test_batch_csv_bulk_reader_equals_single_image_reader(tmp_path, raw, chunk, compiled):
    """read_chunks (the compiled scanner, or line by line) returns per image exactly what
    parse_csv returns for that image's block — the same floats, ids, roles and σ — and for a bad
    file the same first error with the same file line numbers."""
    from resect.core.batch_csv import read_chunks

    if compiled:
        pytest.importorskip("numba")
    path = tmp_path / "gcps.csv"
    path.write_bytes(raw)
    expected = _outcome(lambda: _reference_batch(path))

    def bulk():
        out = []
        for ch in read_chunks(path, chunk, compiled=compiled):
            assert len(ch) <= chunk
            out += [(ch.names[b], ch.control_points(b)) for b in range(len(ch))]
        return out

    got = _outcome(bulk)
    if isinstance(expected, str) or isinstance(got, str):
        assert got == expected
        return
    assert [n for n, _ in got] == [n for n, _ in expected]
    for (_, p), (_, q) in zip(got, expected):
        _same_points(p, q)


@BATCH_SETTINGS
@given(hostile("image,id,x,y,X,Y,Z\n" + "\n".join(
    f"IMG_{b},p{k},{k}.5,{b}.25,{k * 10},{b * 7},1.{k}" for b in range(3) for k in range(4)) + "\n"))
def test_batch_csv_hostile_bytes(tmp_path, raw):
    from resect.core.batch_csv import read_chunks

    pytest.importorskip("numba")
    path = tmp_path / "gcps.csv"
    path.write_bytes(raw)
    for compiled in (True, False):
        _only_resect_errors(lambda c=compiled: list(read_chunks(path, 2, compiled=c)))
