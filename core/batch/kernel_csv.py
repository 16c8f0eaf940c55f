"""The compiled scanner of a many-image GCP CSV: one pass over the bytes, every row's cells.

:func:`_k_scan` is plain Python over a byte array until :func:`scanner` compiles it (numba,
cached on disk by :mod:`.jit_cache`); :mod:`..batch_csv` calls it on pieces of the file and
reads a piece line by line instead where the scanner meets a byte it would not read exactly as
the csv module and :func:`.control.parse_csv` do (a quote, a line break other than ``\\n`` and
``\\r\\n``, non-ASCII white space).  Per data row it finds the line, the fields (split at the
delimiter), and per field of interest its range with ASCII blanks stripped; it maps the ``use``
word to a role, hashes the point id (duplicates are found by sorting the hashes), starts a new
image block where the image name changes, and converts the numbers.

Numbers: ``[+-]digits[.digits][(e|E)[+-]digits]`` with at most 18 digits whose integer
m ≤ 2⁵³ and a decimal exponent e in [−22, 22] are m·10^e or m/10^−e — one IEEE operation
on two exact doubles, so correctly rounded, the value :func:`float` returns (Clinger's fast
path).  Any other cell (more digits, a larger exponent, ``nan``, ``1_000``, non-ASCII digits,
text) is marked for :func:`float` itself, which then decides as the single-image reader does.
"""

from __future__ import annotations

import numpy as np

from . import jit_cache, kernel_repr
from .kernel_repr import _k_repr

# cell states (``vst``)
NUM_OK, NUM_EMPTY, NUM_PYTHON, NUM_MISSING = 0, 1, 2, 3
# field roles (``roles``); a numeric column j has role NUMERIC + j
ROLE_SKIP, ROLE_IMAGE, ROLE_ID, ROLE_USE, NUMERIC = -1, 0, 1, 2, 3
# use words (control.parse_use), lower case: code 0 control, 1 unused, 2 check; -1 unknown
USE_WORDS = (("1", 0), ("yes", 0), ("y", 0), ("true", 0), ("control", 0), ("0", 1), ("no", 1), ("n", 1),
             ("false", 1), ("unused", 1), ("check", 2), ("c", 2))
USE_UNKNOWN = -1
_MAX_WORD = 8


def use_table():
    """(K, 8) uint8 words, (K,) lengths, (K,) role codes of :data:`USE_WORDS`."""
    words = np.zeros((len(USE_WORDS), _MAX_WORD), dtype=np.uint8)
    lengths = np.zeros(len(USE_WORDS), dtype=np.int64)
    codes = np.zeros(len(USE_WORDS), dtype=np.int64)
    for k, (w, c) in enumerate(USE_WORDS):
        words[k, :len(w)] = np.frombuffer(w.encode(), dtype=np.uint8)
        lengths[k], codes[k] = len(w), c
    return words, lengths, codes


# exact powers of ten (float(10**k) is exact up to 10**22)
POW10 = np.array([float(10**k) for k in range(23)])

_SCANNER = _WRITER = _LINES = _TABLE = None
_NAME = __name__.rpartition(".")[2]


def _compile(numba):
    """Compile (or load from the disk cache) the scanner and the row writer, once per process."""
    global _SCANNER, _WRITER, _LINES, _TABLE
    if _SCANNER is None:
        jit = jit_cache.jit(numba, "csv", nogil=True)
        # the helpers first: compiled code resolves them as module globals when it is compiled
        for name in ("_pow5bits", "_k_umul128_hi", "_k_mul_shift", "_k_pow5_factor", "_k_shortest",
                     "_k_put_digits", "_k_repr"):
            setattr(kernel_repr, name, jit(getattr(kernel_repr, name)))
        here = globals()
        here["_k_repr"] = kernel_repr._k_repr
        for name in ("_k_not_plain", "_k_int", "_k_put"):
            here[name] = jit(here[name])
        _SCANNER, _WRITER, _LINES, _TABLE = jit(_k_scan), jit(_k_csv_rows), jit(_k_lines), jit(_k_table_rows)


def line_count(numba, b) -> int:
    """The ``\\n`` bytes of the uint8 array b (compiled: a vectorised loop)."""
    _compile(numba)
    return int(_LINES(b))


def scanner(numba):
    """The compiled :func:`_k_scan`."""
    _compile(numba)
    return _SCANNER


def writer(numba):
    """The compiled :func:`_k_csv_rows`."""
    _compile(numba)
    return _WRITER


def table_writer(numba):
    """The compiled :func:`_k_table_rows`."""
    _compile(numba)
    return _TABLE


def scanner_is_warm() -> bool:
    """True when the compiled scanner and writers are in this process or in the disk cache (no
    numba import)."""
    return _SCANNER is not None or all(jit_cache.is_warm("csv", f"{_NAME}.{k}")
                                       for k in ("_k_scan", "_k_csv_rows", "_k_table_rows"))


def _k_scan(buf, start, stop, delim, roles, words, wlen, wcode, pow10, line0, out_line, out_ls, out_le,
            out_nf, out_img, out_id, out_idh, out_use, out_vals, out_vst, out_block):
    """Scan the lines of ``buf[start:stop]`` (whole lines; the last may lack its ``\\n``).

    Per data row r (blank lines and ``#`` comments skipped): ``out_line`` its line number
    (``line0`` is the first line's), ``out_ls``/``out_le`` the line's byte range without its
    line end, ``out_nf`` its field count, ``out_img``/``out_id`` (r, 2) the stripped ranges of
    the image and id fields (−1 where the row has no such field), ``out_idh`` a hash of the id
    (FNV-1a), ``out_use`` the role code of the use word (0 where there is no use column, −1
    unknown), ``out_vals``/``out_vst`` (r, k) the numeric columns and their states, ``out_block``
    the image block (a new one where the stripped image name differs from the row before's).
    One pass over each line's bytes, the numeric cells read a second time; everything inline
    (a call passing arrays costs their reference counts: 5× the whole scan here).
    Returns (rows, lines, blocks), or rows −1 at the first byte the plain scan does not read
    as the csv module does (:func:`_k_not_plain`; the caller reads the piece line by line).
    """
    nroles = roles.shape[0]
    nnum = out_vals.shape[1]
    r = 0
    line = line0
    nb = 0
    p = start
    while p < stop:
        f = p
        while f < stop and (buf[f] == 32 or buf[f] == 9 or buf[f] == 31):  # ' ', '\t', '\x1f'
            f += 1
        c = buf[f] if f < stop else 10
        if c == 10 or c == 35 or (c == 13 and f + 1 < stop and buf[f + 1] == 10):
            # a blank line or a comment: on to the next line (a lone \r would end a line there)
            while f < stop and buf[f] != 10:
                if buf[f] == 13 and not (f + 1 < stop and buf[f + 1] == 10):
                    return -1, line - line0, 0
                f += 1
            line += 1
            p = f + 1
            continue
        out_line[r] = line
        out_ls[r] = p
        out_img[r, 0] = out_img[r, 1] = -1
        out_id[r, 0] = out_id[r, 1] = -1
        out_idh[r] = 0
        out_use[r] = 0
        for j in range(nnum):
            out_vst[r, j] = NUM_MISSING
            out_vals[r, j] = np.nan
        field = 0
        fs = p
        i = p
        while True:
            c = buf[i] if i < stop else 10
            if c != delim and c != 10:
                if (c < 32 or c == 34 or c >= 128) and _k_not_plain(buf, i, stop):
                    return -1, line - line0, 0
                i += 1
                continue
            a, b = fs, i
            if c == 10 and b > a and buf[b - 1] == 13:
                b -= 1
            if c == 10:
                out_le[r] = b
            role = roles[field] if field < nroles else ROLE_SKIP
            if role != ROLE_SKIP:
                while a < b and (buf[a] == 32 or buf[a] == 9 or buf[a] == 31):
                    a += 1
                while b > a and (buf[b - 1] == 32 or buf[b - 1] == 9 or buf[b - 1] == 31):
                    b -= 1
            if role >= NUMERIC:
                j = role - NUMERIC
                if a == b:
                    out_vst[r, j] = NUM_EMPTY
                else:
                    # [+-]digits[.digits][(e|E)[+-]digits], ≤ 18 digits (m never overflows),
                    # m ≤ 2^53, exponent within ±22: one exact operation; else float() decides
                    ok = True
                    k = a
                    neg = buf[k] == 45
                    if neg or buf[k] == 43:
                        k += 1
                    s0 = k
                    m = 0
                    while k < b:
                        d = np.int64(buf[k]) - 48
                        if d < 0 or d > 9:
                            break
                        m = m * 10 + d
                        k += 1
                    digits = k - s0
                    frac = 0
                    if k < b and buf[k] == 46:
                        k += 1
                        s1 = k
                        while k < b:
                            d = np.int64(buf[k]) - 48
                            if d < 0 or d > 9:
                                break
                            m = m * 10 + d
                            k += 1
                        frac = k - s1
                        digits += frac
                    if digits == 0 or digits > 18:
                        ok = False
                    e10 = -frac
                    if ok and k < b:
                        if buf[k] == 101 or buf[k] == 69:  # e E
                            k += 1
                            eneg = k < b and buf[k] == 45
                            if k < b and (buf[k] == 45 or buf[k] == 43):
                                k += 1
                            ed = 0
                            ex = 0
                            while k < b and ed <= 4:
                                d = np.int64(buf[k]) - 48
                                if d < 0 or d > 9:
                                    break
                                ex = ex * 10 + d
                                ed += 1
                                k += 1
                            if ed == 0 or ed > 4 or k != b:
                                ok = False
                            e10 += -ex if eneg else ex
                        else:
                            ok = False
                    if ok and m != 0 and (m > 9007199254740992 or e10 > 22 or e10 < -22):
                        ok = False
                    if ok:
                        v = 0.0
                        if m != 0:
                            v = float(m) * pow10[e10] if e10 >= 0 else float(m) / pow10[-e10]
                        out_vals[r, j] = -v if neg else v
                        out_vst[r, j] = NUM_OK
                    else:
                        out_vst[r, j] = NUM_PYTHON
            elif role == ROLE_IMAGE:
                out_img[r, 0], out_img[r, 1] = a, b
            elif role == ROLE_ID:
                out_id[r, 0], out_id[r, 1] = a, b
                h = np.uint64(14695981039346656037)
                for k in range(a, b):
                    h = (h ^ np.uint64(buf[k])) * np.uint64(1099511628211)
                out_idh[r] = h
            elif role == ROLE_USE:
                # control.parse_use: lower-case ASCII against the words; empty is control
                code = 0 if a == b else USE_UNKNOWN
                for w in range(words.shape[0]):
                    if a == b or wlen[w] != b - a:
                        continue
                    same = True
                    for k in range(b - a):
                        ch = buf[a + k]
                        if 65 <= ch <= 90:
                            ch += 32
                        if ch != words[w, k]:
                            same = False
                            break
                    if same:
                        code = wcode[w]
                        break
                out_use[r] = code
            field += 1
            fs = i + 1
            if c == 10:
                break
            i += 1
        out_nf[r] = field
        # a new block where the image name changes (byte for byte, as stripped)
        new = r == 0
        if not new:
            a0, b0 = out_img[r - 1, 0], out_img[r - 1, 1]
            a1, b1 = out_img[r, 0], out_img[r, 1]
            if (b1 - a1) != (b0 - a0):
                new = True
            else:
                for k in range(b1 - a1):
                    if buf[a1 + k] != buf[a0 + k]:
                        new = True
                        break
        if new:
            nb += 1
        out_block[r] = nb - 1
        r += 1
        line += 1
        p = i + 1
    return r, line - line0, nb


def _k_not_plain(buf, i, stop):
    """True where the byte at i (a control byte, a quote or a non-ASCII lead byte) makes the
    csv module or str.strip/str.splitlines read the line otherwise than the plain scan: a quote,
    NUL, a line break other than \\n and \\r\\n (\\v \\f \\x1c-\\x1e, a lone \\r, NEL, U+2028/9),
    non-ASCII white space (NBSP, U+1680, U+2000-200A, U+202F, U+205F, U+3000)."""
    c = buf[i]
    if c == 34 or c == 0 or c == 11 or c == 12 or c == 28 or c == 29 or c == 30:
        return True
    if c == 13:
        return not (i + 1 < stop and buf[i + 1] == 10)
    if c < 128:
        return False
    c1 = buf[i + 1] if i + 1 < stop else 0
    c2 = buf[i + 2] if i + 2 < stop else 0
    if c == 0xC2:
        return c1 == 0x85 or c1 == 0xA0
    if c == 0xE1:
        return c1 == 0x9A and c2 == 0x80
    if c == 0xE2:
        if c1 == 0x81:
            return c2 == 0x9F
        return c1 == 0x80 and (c2 <= 0x8A or c2 == 0xA8 or c2 == 0xA9 or c2 == 0xAF)
    if c == 0xE3:
        return c1 == 0x80 and c2 == 0x80
    return False


def _k_int(v, out, p):
    """Write the decimal digits of v ≥ 0 into out from p; returns the position after them."""
    n = 1
    d = v
    while d >= 10:
        n += 1
        d //= 10
    for k in range(n - 1, -1, -1):
        out[p + k] = 48 + v % 10
        v //= 10
    return p + n


def _k_put(src, a, b, out, p):
    """``src[a:b]`` copied into ``out`` at ``p``; returns the position after it."""
    for q in range(a, b):
        out[p] = src[q]
        p += 1
    return p


def _k_csv_rows(num, bits, ints, names, name_s, name_e, code, cells, cell_off, wcode, wcells, wcell_off,
                extra, extra_s, extra_e, out):
    """The results CSV's rows: per image ``name,cell,i0,i1,num…,i2,warnings,suspect\n`` — the
    name's bytes ``names[name_s[b]:name_e[b]]`` (already CSV-quoted where needed), the status and
    message cell ``cells[cell_off[code[b]]:cell_off[code[b] + 1]]``, n_points and n_used
    (``ints[b, :2]``), every number of ``num[b]`` as ``repr`` writes it (empty where not finite;
    ``bits`` their IEEE bits), the iterations ``ints[b, 2]``, the warnings cell
    ``wcells[wcell_off[wcode[b]]:wcell_off[wcode[b] + 1]]`` and the suspect's id
    ``extra[extra_s[b]:extra_e[b]]`` (both already CSV-quoted).  Returns the bytes written."""
    p = 0
    for b in range(num.shape[0]):
        p = _k_put(names, name_s[b], name_e[b], out, p)
        out[p] = 44
        p = _k_put(cells, cell_off[code[b]], cell_off[code[b] + 1], out, p + 1)
        out[p] = 44
        p = _k_int(ints[b, 0], out, p + 1)
        out[p] = 44
        p = _k_int(ints[b, 1], out, p + 1)
        for j in range(num.shape[1]):
            out[p] = 44
            p = _k_repr(num[b, j], bits[b, j], out, p + 1)
        out[p] = 44
        p = _k_int(ints[b, 2], out, p + 1)
        out[p] = 44
        p = _k_put(wcells, wcell_off[wcode[b]], wcell_off[wcode[b] + 1], out, p + 1)
        out[p] = 44
        p = _k_put(extra, extra_s[b], extra_e[b], out, p + 1)
        out[p] = 10
        p += 1
    return p


def _k_table_rows(ids, id_len, num, bits, k, code, cells, cell_off, out):
    """A point table's rows ``id,num…,status,num…\n``: the id's bytes ``ids[b, :id_len[b]]``
    (already CSV-quoted where needed), the numbers ``num[b, :k]``, the status cell
    ``cells[cell_off[code[b]]:cell_off[code[b] + 1]]``, the numbers ``num[b, k:]``; every number
    as ``repr`` writes it, empty where not finite (``bits`` their IEEE bits).  Returns the bytes
    written."""
    p = 0
    for b in range(num.shape[0]):
        p = _k_put(ids[b], 0, id_len[b], out, p)
        for j in range(k):
            out[p] = 44
            p = _k_repr(num[b, j], bits[b, j], out, p + 1)
        out[p] = 44
        p = _k_put(cells, cell_off[code[b]], cell_off[code[b] + 1], out, p + 1)
        for j in range(k, num.shape[1]):
            out[p] = 44
            p = _k_repr(num[b, j], bits[b, j], out, p + 1)
        out[p] = 10
        p += 1
    return p


def _k_lines(b):
    n = 0
    for i in range(b.shape[0]):
        n += b[i] == 10
    return n
