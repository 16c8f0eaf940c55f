"""The point tables of ``resect project`` and ``monoplot``: the fast reader (numpy's C reader for
plain files) and the compiled writer give what the row-by-row reader and the csv module give,
or step aside — on generated tables, on arbitrary text, and through the whole command."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from resect.core.cli import pose_use_commands as puc
from resect.core.errors import ResectError

PX = puc._GROUPS["monoplot"]
GROUND = puc._GROUPS["project"]


def _both(text, groups, tmp_path):
    """(the fast reader's answer or None, the row reader's answer or the error it raises)."""
    path = tmp_path / "t.csv"
    fast = puc._read_plain_table(path, text, groups)
    try:
        slow = puc._read_rows(path, text, groups)
    except ResectError as exc:
        slow = exc
    return fast, slow


def _same(fast, slow):
    ids_f, vals_f = fast
    ids_s, vals_s = slow
    assert list(ids_f) == list(ids_s)
    for a, b in zip(vals_f, vals_s):
        assert (a is None) == (b is None)
        if a is not None:
            assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)


numbers = st.one_of(st.floats(allow_nan=False, allow_infinity=False).map(repr),
                    st.floats(-1e7, 1e7).map(lambda v: f"{v:.3f}"),
                    st.integers(-10**12, 10**12).map(str),
                    st.floats(1e-300, 1e300).map(lambda v: f"{v:.6e}"))
ident = st.text("abcXYZ019_-.:/", min_size=1, max_size=8)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rows=st.lists(st.tuples(ident, numbers, numbers, numbers, st.text("abc", max_size=3)), min_size=1,
                     max_size=30, unique_by=lambda r: r[0]),
       delimiter=st.sampled_from([",", ";", "\t"]), order=st.permutations(range(5)),
       blank=st.booleans(), crlf=st.booleans(), final=st.booleans())
def test_plain_tables_are_read_alike(tmp_path, rows, delimiter, order, blank, crlf, final):
    """A plain table in any column order, delimiter and line ending, with an ignored column:
    the fast reader takes it and gives the row reader's ids and values, bit for bit."""
    names = ["id", "X", "Y", "Z", "note"]
    lines = [delimiter.join(names[k] for k in order)]
    lines += [delimiter.join(r[k] for k in order) for r in rows]
    if blank:
        lines.insert(2, "")
    nl = "\r\n" if crlf else "\n"
    text = ("\n" if blank else "") + nl.join(lines) + (nl if final else "")
    fast, slow = _both(text, GROUND, tmp_path)
    assert not isinstance(slow, ResectError)
    assert fast is not None
    _same(fast, slow)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(body=st.lists(st.sampled_from(list('ab1.5e-,;\t "#\n\r\u00e9\x00') + ["nan", "inf", "1_0"]),
                     max_size=40).map("".join),
       header=st.sampled_from(["id,col,row", "id,x,y", "id;col;row", "col,row", "id,col,row,col",
                               "id\tcol\trow"]))
def test_the_fast_reader_never_takes_what_the_row_reader_would_not(tmp_path, body, header):
    """On arbitrary text the fast reader either steps aside or gives exactly the row reader's
    answer; it never accepts a table the row reader refuses."""
    fast, slow = _both(header + "\n" + body, PX, tmp_path)
    if fast is not None:
        assert not isinstance(slow, ResectError), slow
        _same(fast, slow)


def test_what_the_fast_reader_leaves_to_the_row_reader(tmp_path):
    """Quotes, comments, blanks around cells, non-ASCII, duplicates, empty or short rows, values
    that are not finite or that only float() reads: left to the row reader (None)."""
    for text in ('id,col,row\n"a",1,2\n', "id,col,row\n# c\na,1,2\n", "id,col,row\na, 1,2\n",
                 "id,col,row\nPünkt,1,2\n", "id,col,row\na,1,2\na,3,4\n", "id,col,row\n,1,2\n",
                 "id,col,row\na,1\n", "id,col,row\na,nan,2\n", "id,col,row\na,1_0,2\n",
                 "id;col;row\na,b;1;2\n", "id,col,row\n", "id,X\n"):
        assert puc._read_plain_table(tmp_path / "t.csv", text, PX) is None, text


floats = st.one_of(st.floats(), st.sampled_from([0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1e16, 1e-5,
                                                   123456789012345680.0, 0.1, np.nan, np.inf, -np.inf]))


@settings(max_examples=120, deadline=None)
@given(data=st.lists(st.tuples(st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=1,
                                       max_size=6),
                               floats, floats, floats, st.sampled_from(["ok", "off_dem", "above_horizon"]),
                               floats, floats, floats), min_size=1, max_size=25),
       as_array=st.booleans())
def test_the_compiled_writer_writes_the_csv_modules_bytes(data, as_array):
    """Ids of any text (quoted, with line breaks or NUL: the Python writer), numbers of every
    kind (repr's shortest digits, empty where not finite), the status between them or last."""
    ids = [r[0] for r in data]
    if as_array:
        ids = [i for i in ids if i.isascii() and not any(c in i for c in ',"\n\r\x00')] or ["p"]
        data = [(i,) + r[1:] for i, r in zip(ids, data)]
        ids = np.array(ids)
    before = np.array([r[1:4] for r in data])
    status = np.array([r[4] for r in data])
    after = np.array([r[5:8] for r in data])
    for header, args in ((["id", "X", "Y", "Z", "status", "sX", "sY", "sZ"], (before, status, after)),
                         (["id", "col", "row", "status"], (before[:, :2], status))):
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(puc, "_COMPILED_FROM", 0)
            fast = puc._table(header, ids, *args)
            mp.setattr(puc, "_compiled_writer", lambda n: None)
            assert fast == puc._table(header, ids, *args)


def test_the_compiled_writer_is_used_for_many_points():
    """A table of _COMPILED_FROM points or more is written by the compiled kernel (numba is
    installed wherever the suite runs)."""
    assert puc._compiled_writer(puc._COMPILED_FROM) is not None
