"""The many-image GCP CSV of solve-batch read in bulk, and the results written as they come.

The property test of the reader against the single-image one is in test_readers_properties.py;
here: the compiled scanner against the line-by-line reader on a large file, pieces that cut
images, error messages from deep inside a file, and the streamed atomic output.
"""

import numpy as np
import pytest
from resect.core import batch_csv
from resect.core.atomic import open_atomic
from resect.core.batch_csv import read_chunks
from resect.core.errors import ResectError


def _write_csv(path, images=300, n=8, seed=0, fmt="{:.4f}"):
    rng = np.random.default_rng(seed)
    lines = ["image,id,col,row,X,Y,Z,use"]
    for b in range(images):
        k = n if b % 7 else n - 3
        px = rng.uniform(0, 4000, (k, 2))
        g = rng.uniform(-1000, 1000, (k, 3))
        for j in range(k):
            use = ("1", "0", "check", "")[(b + j) % 4]
            numbers = [fmt.format(float(v)) for v in (*px[j], *g[j])]  # numpy 2's repr: np.float64(…)
            lines.append(",".join([f"IMG_{b:05d}.jpg", f"p{j}", *numbers, use]))
        if b % 50 == 3:
            lines.append("# a comment")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _flat(chunks):
    return [(ch.names[b], ch.control_points(b)) for ch in chunks for b in range(len(ch))]


def _assert_same(a, b):
    assert [n for n, _ in a] == [n for n, _ in b]
    for (_, p), (_, q) in zip(a, b):
        assert p.ids == q.ids and p.roles == q.roles and p.unit == q.unit
        assert p.image.tobytes() == q.image.tobytes() and p.ground.tobytes() == q.ground.tobytes()


@pytest.mark.parametrize("fmt", ["{:.4f}", "{!r}", "{:.8e}"])
def test_compiled_scanner_equals_line_reader(tmp_path, fmt):
    """Numbers of the exact fast path (4 decimals), past it (17 digits: float decides) and in
    exponent form read to the same floats, ids, roles and images; chunks keep file order."""
    pytest.importorskip("numba")
    path = _write_csv(tmp_path / "g.csv", fmt=fmt)
    fast = list(read_chunks(path, 64, compiled=True))
    slow = list(read_chunks(path, 64, compiled=False))
    assert [len(c) for c in fast] == [len(c) for c in slow] == [64] * 4 + [300 - 256]
    _assert_same(_flat(fast), _flat(slow))
    for a, b in zip(fast, slow):
        assert a.consumed == b.consumed and np.array_equal(a.lines, b.lines)
        assert np.array_equal(a.image, b.image, equal_nan=True) and np.array_equal(a.used, b.used)
    assert fast[-1].consumed == path.stat().st_size


@pytest.mark.parametrize("compiled", [True, False])
def test_pieces_cut_images(tmp_path, monkeypatch, compiled):
    """Pieces far smaller than an image (the reader reads on until one ends) and than the file:
    every image whole, in order, whatever the cuts."""
    if compiled:
        pytest.importorskip("numba")
    path = _write_csv(tmp_path / "g.csv", images=40)
    whole = _flat(read_chunks(path, 1000, compiled=False))
    for size in (17, 100, 1000):
        monkeypatch.setattr(batch_csv, "PIECE_BYTES", size)
        _assert_same(_flat(read_chunks(path, 3, compiled=compiled)), whole)


@pytest.mark.parametrize("compiled", [True, False])
def test_error_deep_in_a_file_names_line_point_and_cause(tmp_path, compiled):
    if compiled:
        pytest.importorskip("numba")
    path = _write_csv(tmp_path / "g.csv", images=2000)
    lines = path.read_text().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("IMG_01500.jpg,p3,"))
    cells = lines[k].split(",")
    good = list(lines)
    cells[3] = "12x5"
    lines[k] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ResectError) as err:
        list(read_chunks(path, 256, compiled=compiled))
    assert str(err.value) == (f"{path}, image IMG_01500.jpg, line {k + 1}, point p3: row is not a number "
                              "('12x5')")
    # an image coming back: the line and the image named
    good.insert(9000, good[2])
    path.write_text("\n".join(good) + "\n")
    with pytest.raises(ResectError, match=r"line 9001: image 'IMG_00000.jpg' appears again"):
        list(read_chunks(path, 256, compiled=compiled))
    # a duplicate id inside an image: the image named (ControlPoints names the rows in it)
    dup = list(good[:9000]) + good[9001:]
    dup[k] = dup[k].replace(",p3,", ",p2,")
    path.write_text("\n".join(dup) + "\n")
    with pytest.raises(ResectError, match=r"image IMG_01500.jpg: point p2: duplicate id \(rows 3 and 4\)"):
        list(read_chunks(path, 256, compiled=compiled))


@pytest.mark.parametrize("compiled", [True, False])
def test_quotes_and_odd_line_ends_read_as_the_csv_module_reads_them(tmp_path, compiled):
    """A quoted name with the delimiter in it, a lone CR: read line by line there, same result."""
    if compiled:
        pytest.importorskip("numba")
    path = tmp_path / "g.csv"
    path.write_bytes(b'image,id,x,y,X,Y,Z\n"a,b",1,0,0,0,0,1\n"a,b",2,1,0,1,0,1\nc,1,0,1,0,1,1\r'
                     b"c,2,1,1,1,1,1\r\n")
    got = _flat(read_chunks(path, 10, compiled=compiled))
    assert [n for n, _ in got] == ["a,b", "c"] and [len(p) for _, p in got] == [2, 2]
    assert got[1][1].ground.tolist() == [[0, 1, 1], [1, 1, 1]]


@pytest.mark.parametrize("compiled", [True, False])
def test_line_break_inside_quotes_is_refused_at_its_line(tmp_path, compiled):
    """A quoted cell over two lines (the csv module would read on): refused at the line where
    the quote opens, saying so — not "1 fields" on the line after."""
    if compiled:
        pytest.importorskip("numba")
    path = tmp_path / "g.csv"
    path.write_bytes(b'image,id,x,y,X,Y,Z\nok,1,0,0,0,0,1\n"IMG\n1",2,1,0,1,0,1\n')
    with pytest.raises(ResectError) as err:
        list(read_chunks(path, 10, compiled=compiled))
    assert str(err.value) == (f"{path}, line 3: a quoted cell goes on past the end of the line (a line "
                              "break inside quotes); the batch reader takes one row a line")
    # a quote inside a cell that the csv module reads as it is stays accepted
    path.write_bytes(b'image,id,x,y,X,Y,Z\nab"c,1,0,0,0,0,1\nab"c,2,1,0,1,0,1\n')
    assert [n for n, _ in _flat(read_chunks(path, 10, compiled=compiled))] == ['ab"c']


def test_open_atomic_streams_and_leaves_nothing_behind_on_failure(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old\n")
    with pytest.raises(RuntimeError):
        with open_atomic(target) as fh:
            fh.write(b"half")
            raise RuntimeError("stop")
    assert target.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["out.csv"]
    with open_atomic(target) as fh:
        for k in range(3):
            fh.write(f"{k}\n".encode())
    assert target.read_text() == "0\n1\n2\n" and [p.name for p in tmp_path.iterdir()] == ["out.csv"]
    with pytest.raises(ResectError, match="does not exist"):
        with open_atomic(tmp_path / "missing" / "x.csv"):
            pass


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_cli_streams_the_output_atomically(tmp_path, capsys, engine):
    """Chunks are solved and written as they come; a bad cell in a late chunk leaves no output
    and no temporary file, the old output untouched; JSON holds one image object per line."""
    import json

    from resect.core.cli import main

    if engine == "numba":
        pytest.importorskip("numba")
    path = _write_csv(tmp_path / "g.csv", images=60, n=6)
    cam = tmp_path / "cam.json"
    cam.write_text(json.dumps({"focal_length": 100.0, "pixel_size": [0.01, 0.01], "width": 4000,
                               "height": 4000}))
    out = tmp_path / "res.json"
    args = ["solve-batch", str(path), "--camera", str(cam), "--chunk-size", "8", "--engine", engine]
    assert main(args + ["-o", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0] == "[" and lines[-1] == "]" and len(lines) == 62
    items = json.loads(out.read_text())
    assert [it["image"] for it in items] == [f"IMG_{b:05d}.jpg" for b in range(60)]
    assert all(json.loads(ln.rstrip(",")) == it for ln, it in zip(lines[1:-1], items))
    bad = path.read_text().splitlines()
    cells = bad[-3].split(",")
    cells[6] = "oops"  # Z of an image in the last chunk
    bad[-3] = ",".join(cells)
    path.write_text("\n".join(bad) + "\n")
    before = out.read_bytes()
    capsys.readouterr()
    assert main(args + ["-o", str(out)]) == 2
    assert "Z is not a number ('oops')" in capsys.readouterr().err
    assert out.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["cam.json", "g.csv",
                                                                                         "res.json"]


def test_compiled_row_writer_writes_what_repr_writes():
    """Ryū in the compiled row writer against Python's repr: random bit patterns (subnormals,
    huge and tiny values), typical results, integers, powers of two and ten, signed zeros, and
    non-finite numbers as empty cells; the integers, the prefix cells and the two warning cells
    as given."""
    numba = pytest.importorskip("numba")
    from resect.core.batch import kernel_csv

    writer = kernel_csv.writer(numba)
    rng = np.random.default_rng(7)
    k = 13 * 4000
    values = np.concatenate([
        rng.integers(0, 2**64, k, dtype=np.uint64, endpoint=False).view(np.float64),
        rng.standard_normal(k) * 10.0 ** rng.integers(-30, 30, k),
        np.round(rng.uniform(-1e6, 1e6, k), 3), rng.integers(-10**17, 10**17, k).astype(float),
        2.0 ** rng.integers(-1074, 1024, k), 10.0 ** rng.integers(-323, 309, k),
        np.nextafter(10.0 ** rng.integers(-300, 300, k), np.inf),
        rng.choice([0.0, -0.0, np.nan, np.inf, -np.inf, 5e-324, 1e16, 1e-5, 1e-4, 9007199254740993.0], k)])
    num = values.reshape(-1, 13)
    B = len(num)
    ints = rng.integers(0, 10**6, (B, 3))
    names = "\n".join(f"img{b}" for b in range(B)).encode()
    nb = np.frombuffer(names, np.uint8)
    nl = np.flatnonzero(nb == 10)
    cells = np.frombuffer(b'convergedno_solution,"a, b"', np.uint8)
    wcells = np.frombuffer(b'blunder;poor_fit', np.uint8)  # "" and "blunder;poor_fit"
    extra = np.frombuffer(b'"p,1"', np.uint8)
    has = np.arange(B) % 3 == 0
    out = np.empty(len(nb) + B * 420, np.uint8)
    n = writer(num, num.view(np.uint64), ints, nb, np.r_[0, nl + 1], np.r_[nl, len(nb)],
               np.arange(B) % 2, cells, np.array([0, 9, len(cells)]), np.arange(B) % 2, wcells,
               np.array([0, 0, len(wcells)]), extra, np.zeros(B, np.int64), np.where(has, len(extra), 0), out)
    lines = out[:n].tobytes().decode().splitlines()
    assert len(lines) == B
    for b in range(B):
        cell = "converged" if b % 2 == 0 else 'no_solution,"a, b"'
        expect = [f"img{b}", cell, str(ints[b, 0]), str(ints[b, 1]),
                  *(repr(v) if np.isfinite(v) else "" for v in num[b].tolist()), str(ints[b, 2]),
                  "" if b % 2 == 0 else "blunder;poor_fit", '"p,1"' if has[b] else ""]
        assert lines[b] == ",".join(expect)


def test_batch_messages_made_once_in_linear_time():
    """BatchResult.messages: one tuple for the batch, made on first use (reading messages[b]
    for every b was quadratic), each the status's sentence."""
    from resect.core import Camera, solve_batch
    from resect.core.batch.statuses import _MESSAGES
    from resect.core.synthetic import make_scene

    rng = np.random.default_rng(4)
    scenes = [make_scene(rng, "vertical", 6, noise=0.005) for _ in range(6)]
    xy, gr = np.array([s[4] for s in scenes]), np.array([s[3] for s in scenes])
    mask = np.ones(xy.shape[:2], dtype=bool)
    mask[2, 2:] = False  # too few points
    res = solve_batch(xy, gr, Camera(focal_length=100.0), mask=mask, engine="numpy")
    assert res.messages is res.messages
    assert res.messages == tuple(_MESSAGES[s] for s in res.status)
    assert res.messages[2] and not res.messages[0]


def test_cli_refuses_fewer_than_one_solver_thread(tmp_path, capsys):
    """--threads 0 (once read as "the default") is refused with one line and exit 2, nothing written."""
    from resect.core.cli import main

    path = _write_csv(tmp_path / "g.csv", images=3, n=6)
    out = tmp_path / "res.csv"
    assert main(["solve-batch", str(path), "--focal-length", "100", "--threads", "0", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["resect: error: --threads: must be at least 1"] and not out.exists()
