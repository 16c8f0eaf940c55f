"""A many-image GCP CSV read in bulk, in chunks of whole images, for :func:`.batch.solve_batch`.

The file is the GCP CSV of the single-image reader (:func:`.control.parse_csv`) with an image
column (``image``, ``photo``, ``img`` or ``image_id``); each image's rows form one contiguous
block, and an image may not come back after other images.  Every image's points are what
:func:`.control.parse_csv` returns for its block (the header and the block's rows), and every
error is the one the single-image reader raises, with the file's line numbers: the first
in file order.

How: the file is read in pieces of about :data:`PIECE_BYTES`.  With numba, a piece goes
through the compiled scanner (:mod:`.batch.kernel_csv`, one pass over the bytes) unless it
holds a byte the plain scan would not read exactly as the csv module does (a quote, a line end
other than ``\\n`` and ``\\r\\n``, non-ASCII blank characters): every row's
fields, numbers (correctly rounded; the cells off its exact fast path through :func:`float`),
use words, id hashes and image blocks come back as arrays, and the checks of
:class:`.control.ControlPoints` run over whole columns.  An image that any check flags is read
again by the single-image reader, which raises its error (or, if the flag was only cautious,
returns the points used instead).  Other pieces, and every piece without numba, are read line
by line with :func:`.control.parse_csv` per image, as the single-image reader itself.
Images appearing twice are found by one set of names, not by scanning.
"""

from __future__ import annotations

import csv
import io
import os
import re
from dataclasses import dataclass
from typing import Iterator, List, Optional, Tuple

import numpy as np

from .control import ROLES, ControlPoints, _header_index, parse_csv
from .errors import ResectError
from .i18n import N_
from .plausibility import MAX_MAGNITUDE

IMAGE_COLUMNS = ("image", "photo", "img", "image_id")
# bytes read at a time (a piece holds whole lines; an image's rows are never split between two)
# about one chunk of 8 points an image (8192 × 8 rows): solve-batch solves the first chunk while
# the next piece is scanned, so a large first piece would only delay the start
PIECE_BYTES = 4 << 20
_LINE_END = re.compile(rb"\r\n|\r|\n")  # the file reader's line ends (newline="")
_ROLE_CODE = {r: k for k, r in enumerate(ROLES)}  # control 0, unused 1, check 2 (kernel_csv's codes)


@dataclass(frozen=True)
class ImageChunk:
    """B images of a many-image GCP CSV, padded to the chunk's largest point count n.

    ``names`` (B,) the image names; ``n_points`` (B,); ``image`` (B, n, 2) in ``unit``,
    ``ground`` (B, n, 3), NaN beyond each image's points; ``roles`` (B, n) int8 codes into
    :data:`.control.ROLES` (−1 beyond); ``image_sigma`` (B, n, 2) and ``ground_sigma`` (B, n, 3)
    where the file has σ columns, else None; ``lines`` (B,) each image's first line;
    ``consumed`` the bytes of the file read up to the end of this chunk.
    """

    names: Tuple[str, ...]
    n_points: np.ndarray
    image: np.ndarray
    ground: np.ndarray
    roles: np.ndarray
    unit: str
    image_sigma: Optional[np.ndarray]
    ground_sigma: Optional[np.ndarray]
    lines: np.ndarray
    consumed: int
    _ids: _Ids  # the point ids, image after image, decoded when asked for
    _starts: np.ndarray  # (B + 1,) each image's first row in _ids

    def __len__(self):
        return len(self.names)

    @property
    def used(self) -> np.ndarray:
        """(B, n) True where a point enters the adjustment (role control)."""
        return self.roles == 0

    def ids(self, b: int) -> Tuple[str, ...]:
        """The point ids of image ``b``."""
        return self._ids.text(int(self._starts[b]), int(self._starts[b + 1]))

    def control_points(self, b: int) -> ControlPoints:
        """Image ``b`` as the single-image reader returns it."""
        k = int(self.n_points[b])
        return ControlPoints(ids=self.ids(b), image=self.image[b, :k], ground=self.ground[b, :k],
                             unit=self.unit, roles=[ROLES[c] for c in self.roles[b, :k]],
                             image_sigma=None if self.image_sigma is None else self.image_sigma[b, :k],
                             ground_sigma=None if self.ground_sigma is None else self.ground_sigma[b, :k])


class _Ids:
    """Point ids as byte ranges into buffers (a piece of the file, or the ids the line-by-line
    reader encoded), decoded only when asked for: the CSV output never asks."""

    __slots__ = ("bufs", "which", "rng")

    def __init__(self, bufs, which, rng):
        self.bufs, self.which, self.rng = bufs, which, rng

    @classmethod
    def of(cls, buf, rng):
        return cls([buf], np.zeros(len(rng), dtype=np.int64), rng)

    @classmethod
    def from_strings(cls, ids):
        data = [i.encode("utf-8") for i in ids]
        ends = np.cumsum([len(d) for d in data], dtype=np.int64)
        return cls.of(b"".join(data), np.stack([ends - [len(d) for d in data], ends], axis=1)
                      if data else np.zeros((0, 2), dtype=np.int64))

    def __getitem__(self, sl):
        return _Ids(self.bufs, self.which[sl], self.rng[sl])

    @staticmethod
    def concat(parts):
        bufs, which = [], []
        for p in parts:
            which.append(p.which + len(bufs))
            bufs += p.bufs
        return _Ids(bufs, np.concatenate(which), np.concatenate([p.rng for p in parts]))

    def text(self, r0, r1):
        bufs = self.bufs
        return tuple(bufs[w][s:e].decode("utf-8")
                     for w, (s, e) in zip(self.which[r0:r1].tolist(), self.rng[r0:r1].tolist()))

    def replace(self, r0, r1, ids):
        """Rows r0 … r1 − 1 get ``ids`` (str)."""
        new = _Ids.from_strings(ids)
        self.which[r0:r1] = len(self.bufs)
        self.rng[r0:r1] = new.rng
        self.bufs.append(new.bufs[0])


def read_chunks(path, chunk_size: int, compiled: Optional[bool] = None) -> Iterator[ImageChunk]:
    """Read a many-image GCP CSV in chunks of at most ``chunk_size`` whole images.

    Parameters
    ----------
    path : str or os.PathLike
        The GCP CSV with an image column; each image's rows one contiguous block.
    chunk_size : int
        The most images per chunk.
    compiled : bool, optional
        Use the compiled scanner (numba) for the plain pieces of the file; default: when numba
        is installed and the file is large enough to pay for it (:func:`use_compiled`).

    Yields
    ------
    ImageChunk
        In file order.

    Raises
    ------
    ResectError
        The single-image reader's error for the first bad image, with the file's line numbers;
        an unreadable or empty file, no image column, an empty image name, an image whose rows
        are split into two blocks.
    """
    if compiled is None:
        compiled = use_compiled(path)
    return _Reader(path, max(1, int(chunk_size)), compiled).chunks()


def use_compiled(path, warm_from: int = 256 << 10, cold_from: int = 8 << 20) -> bool:
    """Whether reading ``path`` is worth the compiled scanner: numba installed, and the file at
    least ``warm_from`` bytes when the scanner is in the disk cache (importing numba and
    loading it take ≈ 0.5 s), ``cold_from`` when it would compile first (a few seconds, once)."""
    from importlib.util import find_spec

    if find_spec("numba") is None:
        return False
    from .batch.kernel_csv import scanner_is_warm

    try:
        size = os.path.getsize(path)
    except OSError:
        return False
    return size >= (warm_from if scanner_is_warm() else cold_from)


# ---------------------------------------------------------------------------- the reader
class _Header:
    """The header line and what the reader takes from it."""

    def __init__(self, path, text, lineno):
        self.text, self.lineno = text, lineno
        self.delimiter = max([",", ";", "\t"], key=text.count)
        cells = next(csv.reader([text], delimiter=self.delimiter))
        low = [h.strip().lower() for h in cells]
        self.col = next((low.index(c) for c in IMAGE_COLUMNS if c in low), None)
        if self.col is None:
            raise ResectError(N_("{path}: missing column 'image' (the image each point is "
                                 "measured in)").format(path=path),
                              path=str(path), field="image")
        self.width = len(cells)
        self.unit, self.has_isig, self.has_gsig = "mm", False, False
        # what parse_csv takes from the header; None where parse_csv refuses it (it raises then,
        # at the first image, through the line-by-line reader)
        self.index = None
        try:
            index = _header_index([h.strip() for h in cells], str(path))
        except ResectError:
            return
        if "x" in index and "col" in index:
            return
        unit = "mm" if "x" in index else "px"
        img = ("x", "y") if unit == "mm" else ("col", "row")
        if any(c not in index for c in ("id",) + img + ("X", "Y", "Z")):
            return
        self.index, self.unit, self.img_cols = index, unit, img
        self.has_isig = "sx" in index or "sy" in index
        self.has_gsig = any(c in index for c in ("sX", "sY", "sZ"))


class _Blocks:
    """Completed images as flat rows: the arrays a chunk is cut from."""

    def __init__(self, names, starts, lines, ends, image, ground, roles, ids, isig, gsig):
        self.names, self.starts, self.lines, self.ends = names, starts, lines, ends
        self.image, self.ground, self.roles, self.ids, self.isig, self.gsig = (image, ground, roles, ids,
                                                                              isig, gsig)

    def __len__(self):
        return len(self.names)

    @classmethod
    def from_points(cls, items, has_isig, has_gsig):
        """From (name, first line, end offset, ControlPoints) of the line-by-line reader."""
        counts = [len(p) for _, _, _, p in items]
        starts = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)

        def stack(get, width):
            parts = [get(p) for _, _, _, p in items]
            return np.concatenate(parts) if parts else np.zeros((0, width))

        ids = _Ids.from_strings([i for *_, p in items for i in p.ids])
        roles = np.array([_ROLE_CODE[r] for *_, p in items for r in p.roles], dtype=np.int8)
        lines = np.array([ln for _, ln, _, _ in items], dtype=np.int64)
        return cls([n for n, _, _, _ in items], starts, lines,
                   np.array([e for _, _, e, _ in items], dtype=np.int64), stack(lambda p: p.image, 2),
                   stack(lambda p: p.ground, 3), roles, ids,
                   stack(lambda p: p.image_sigma, 2) if has_isig else None,
                   stack(lambda p: p.ground_sigma, 3) if has_gsig else None)

    def take(self, a, b):
        s, e = self.starts[a], self.starts[b]
        return _Blocks(self.names[a:b], self.starts[a:b + 1] - s, self.lines[a:b], self.ends[a:b],
                       self.image[s:e], self.ground[s:e], self.roles[s:e], self.ids[s:e],
                       None if self.isig is None else self.isig[s:e],
                       None if self.gsig is None else self.gsig[s:e])

    @staticmethod
    def concat(parts):
        if len(parts) == 1:
            return parts[0]
        offsets = np.cumsum([0] + [int(p.starts[-1]) for p in parts])

        def cat(name):
            arrs = [getattr(p, name) for p in parts]
            return None if arrs[0] is None else np.concatenate(arrs)

        return _Blocks([n for p in parts for n in p.names],
                       np.concatenate([[0]] + [p.starts[1:] + o for p, o in zip(parts, offsets)]),
                       cat("lines"), cat("ends"), cat("image"), cat("ground"), cat("roles"),
                       _Ids.concat([p.ids for p in parts]), cat("isig"), cat("gsig"))

    def chunk(self, unit):
        B = len(self.names)
        counts = np.diff(self.starts)
        n = int(counts.max()) if B else 0
        R = int(self.starts[-1])
        if B and np.all(counts == n):  # every image with n points: plain reshapes
            def pad(a, w, fill):
                return a.reshape(B, n, w) if w else a.reshape(B, n)
        else:
            blk = np.repeat(np.arange(B), counts)
            pos = np.arange(R) - np.repeat(self.starts[:-1], counts)

            def pad(a, w, fill):
                out = np.full((B, n, w) if w else (B, n), fill, dtype=a.dtype)
                out[blk, pos] = a
                return out

        return ImageChunk(
            names=tuple(self.names), n_points=counts.astype(np.int64), image=pad(self.image, 2, np.nan),
            ground=pad(self.ground, 3, np.nan), roles=pad(self.roles, 0, -1), unit=unit,
            image_sigma=None if self.isig is None else pad(self.isig, 2, np.nan),
            ground_sigma=None if self.gsig is None else pad(self.gsig, 3, np.nan),
            lines=self.lines, consumed=int(self.ends[-1]) if B else 0, _ids=self.ids, _starts=self.starts)


class _Reader:
    def __init__(self, path, chunk_size, compiled):
        self.path, self.chunk_size, self.compiled = path, chunk_size, compiled
        self.seen = set()
        self.header = None
        self.scan = None

    # -------------------------------------------------------------------- driving
    def chunks(self):
        path = self.path
        try:
            fh = open(path, "rb")
        except OSError as exc:
            raise ResectError(N_("{path}: cannot read control file ({strerror})").format(
                                  path=path, strerror=exc.strerror), path=str(path)) from None
        with fh:
            buf, offset, line = self._read_header(fh)
            pending: List[_Blocks] = []
            held = 0
            any_rows = False
            eof = False
            while True:
                if not eof:
                    more = fh.read(max(PIECE_BYTES, len(buf)))
                    eof = not more
                    buf += more
                if not buf:
                    break
                # whole lines only, unless the file ends here
                cut = len(buf) if eof else buf.rfind(b"\n") + 1
                if cut == 0:
                    continue
                piece = buf[:cut]
                _check_utf8(path, piece)
                blocks, used, lines, rows = self._piece(piece, offset, line, final=eof and cut == len(buf))
                any_rows = any_rows or rows
                if used == 0 and not eof:  # one image longer than the piece: read more first
                    continue
                buf, offset, line = buf[used:], offset + used, line + lines
                if len(blocks):
                    pending.append(blocks)
                    held += len(blocks)
                while held >= self.chunk_size or (eof and not buf and held):
                    joined = _Blocks.concat(pending)
                    take = min(self.chunk_size, held)
                    yield joined.take(0, take).chunk(self.header.unit)
                    rest = joined.take(take, len(joined))
                    pending, held = ([rest] if len(rest) else []), len(rest)
                if eof and not buf:
                    break
            if not any_rows:
                raise ResectError(N_("{path}: no points after the header").format(path=path), path=str(path))

    def _read_header(self, fh):
        """Skip to the header line and read it; (the bytes after it, their file offset, line number)."""
        path = self.path
        buf = fh.read(PIECE_BYTES)
        start = 3 if buf.startswith(b"\xef\xbb\xbf") else 0
        offset, line = start, 1
        while True:
            m = _LINE_END.search(buf, offset)
            if m is None:
                more = fh.read(PIECE_BYTES)
                if more:
                    buf += more
                    continue
                end = next_ = len(buf)
            else:
                end, next_ = m.start(), m.end()
                if m.group() == b"\r" and next_ == len(buf):  # a \r\n split by the read
                    more = fh.read(PIECE_BYTES)
                    if more:
                        buf += more
                        continue
            if offset >= len(buf):
                raise ResectError(N_("{path}: the file is empty (no header, no points)").format(path=path),
                                  path=str(path))
            try:
                text = buf[offset:end].decode("utf-8")
            except UnicodeDecodeError:
                raise ResectError(N_("{path}: not UTF-8 text").format(path=path), path=str(path)) from None
            offset = next_
            if text.strip() and not text.lstrip().startswith("#"):
                self.header = _Header(path, text, line)
                return buf[offset:], offset, line + 1
            line += 1

    def _piece(self, piece, offset, line, final):
        """Read one piece: (completed blocks, bytes used, lines used, data rows seen)."""
        if self.compiled and self.header.index is not None:
            if self.scan is None:
                self.scan = _Scanner(self)
            done = self.scan.piece(piece, offset, line, final)
            if done is not None:
                return done
        return self._piece_by_lines(piece, offset, line, final)

    # -------------------------------------------------------------- line by line
    def _piece_by_lines(self, piece, offset, line, final):
        """The single-image reader's way: line by line, :func:`.control.parse_csv` per image."""
        path, header = self.path, self.header
        text = piece.decode("utf-8")
        items = []
        block, block_lines, name, block_start, block_line = [], [], None, 0, line
        pos = 0  # bytes of the piece before the current line
        lineno = line - 1
        rows = 0
        for raw in io.StringIO(text, newline=""):
            lineno += 1
            size = len(raw.encode("utf-8"))
            here, pos = pos, pos + size
            t = raw.rstrip("\r\n")
            if not t.strip() or t.lstrip().startswith("#"):
                continue
            rows += 1
            cells = next(csv.reader([t], delimiter=header.delimiter))
            if '"' in t and _open_quote(t, header.delimiter):
                raise ResectError(N_("{path}, line {lineno}: a quoted cell goes on past the end of the "
                                     "line (a line break inside quotes); the batch reader takes one row "
                                     "a line").format(path=path, lineno=lineno), path=str(path))
            image = cells[header.col].strip() if header.col < len(cells) else ""
            if not image:
                raise ResectError(N_("{path}, line {lineno}: empty image name").format(
                                      path=path, lineno=lineno), path=str(path), field="image")
            if image != name:
                if block:
                    items.append((name, block_line, offset + here,
                                  _parse_block(path, header, block, block_lines, name)))
                _check_again(path, image, lineno, self.seen)
                self.seen.add(image)
                name, block, block_lines, block_start, block_line = image, [], [], here, lineno
            block.append(t)
            block_lines.append(lineno)
        if block and final:
            pts = _parse_block(path, header, block, block_lines, name)
            items.append((name, block_line, offset + pos, pts))
            used, lines = len(piece), lineno - line + 1
        elif block:
            # the last image may go on in the next piece: read it again from its first line
            self.seen.discard(name)
            used, lines = block_start, block_line - line
        else:
            used, lines = len(piece), lineno - line + 1
        # items exist only under a header parse_csv accepts (it raises at the first image otherwise)
        return _Blocks.from_points(items, header.has_isig, header.has_gsig), used, lines, rows


def _open_quote(line, delimiter) -> bool:
    """True where ``line`` ends inside a quoted cell (the csv module would read on into the next
    line; read a line at a time, the row would be cut there)."""
    try:
        next(csv.reader([line], delimiter=delimiter, strict=True))
    except csv.Error as exc:
        return "end of data" in str(exc)
    return False


def _check_utf8(path, piece):
    if not piece.isascii():
        try:
            piece.decode("utf-8")
        except UnicodeDecodeError:
            raise ResectError(N_("{path}: not UTF-8 text").format(path=path), path=str(path)) from None


def _check_again(path, image, lineno, seen):
    if image in seen:
        raise _again_error(path, image, lineno)


def _again_error(path, image, lineno):
    return ResectError(N_("{path}, line {lineno}: image {image!r} appears again after other images; keep "
                          "each image's rows in one block").format(path=path, lineno=lineno, image=image),
                       path=str(path), field="image")


def _parse_block(path, header, rows, linenos, image):
    """One image's rows through :func:`.control.parse_csv`; messages keep the file's line numbers
    (parse_csv counts the lines of the text it is given) and name the image."""
    source = f"{path}, image {image}"
    try:
        return parse_csv("\n".join([header.text] + rows), source=source)
    except ResectError as exc:
        numbers = [header.lineno] + list(linenos)

        def fix(m):
            k = int(m.group(1))
            return f", line {numbers[k - 1] if 0 < k <= len(numbers) else k}"

        message = re.sub(r", line (\d+)", fix, str(exc))
        if not message.startswith(source):  # ControlPoints' own checks name only the point
            message = f"{source}: {message}"
        raise ResectError(message, point=exc.point, field=exc.field, path=str(path), code=exc.code) from None


# --------------------------------------------------------------------------- in bulk
def _duplicate_ids(block, idh, nb):
    """The blocks holding two rows with the same id hash, by one sort: of one 64-bit key, the
    block in the high bits and the hash's high bits below, while the blocks fit (a shared key
    whose full hashes differ flags its image too: cautious, the single-image reader rereads
    it); else of the (block, hash) pairs."""
    if nb < 1 << 24:
        key = (block.astype(np.uint64) << np.uint64(40)) | (idh >> np.uint64(24))
        key.sort()
        same = key[1:] == key[:-1]
        return np.unique(key[1:][same] >> np.uint64(40)).tolist()
    order = np.lexsort((idh, block))
    same = (block[order][1:] == block[order][:-1]) & (idh[order][1:] == idh[order][:-1])
    return np.unique(block[order][1:][same]).tolist()


class _Scanner:
    """The plain pieces through the compiled scanner, checked column by column."""

    def __init__(self, reader):
        import numba

        from .batch import kernel_csv as kc

        self.kc, self.reader, self.numba = kc, reader, numba
        self.scan = kc.scanner(numba)
        h = reader.header
        roles = np.full(h.width, kc.ROLE_SKIP, dtype=np.int64)
        roles[h.col] = kc.ROLE_IMAGE
        roles[h.index["id"]] = kc.ROLE_ID
        if "use" in h.index:
            roles[h.index["use"]] = kc.ROLE_USE
        self.num_cols = [*h.img_cols, "X", "Y", "Z", *(c for c in ("sx", "sy") if c in h.index),
                         *(c for c in ("sX", "sY", "sZ") if c in h.index)]
        for j, c in enumerate(self.num_cols):
            roles[h.index[c]] = kc.NUMERIC + j
        self.roles = roles
        self.field_of = [h.index[c] for c in self.num_cols]
        self.words = kc.use_table()
        self.delim = ord(h.delimiter)

    def piece(self, piece, offset, line, final):
        kc, reader = self.kc, self.reader
        header = reader.header
        b = np.frombuffer(piece, dtype=np.uint8)
        cap = kc.line_count(self.numba, b) + 1
        k = len(self.num_cols)
        i64 = np.int64
        o = dict(line=np.empty(cap, i64), ls=np.empty(cap, i64), le=np.empty(cap, i64), nf=np.empty(cap, i64),
                 img=np.empty((cap, 2), i64), id=np.empty((cap, 2), i64), idh=np.empty(cap, np.uint64),
                 use=np.empty(cap, i64), vals=np.empty((cap, k)), vst=np.empty((cap, k), np.int8),
                 block=np.empty(cap, i64))
        R, L, NB = self.scan(b, 0, len(b), self.delim, self.roles, *self.words, kc.POW10, line, o["line"],
                             o["ls"], o["le"], o["nf"], o["img"], o["id"], o["idh"], o["use"], o["vals"],
                             o["vst"], o["block"])
        if R < 0:  # a byte the plain scan does not read as the csv module: line by line
            return None
        if R == 0:
            return _Blocks.from_points([], header.has_isig, header.has_gsig), len(piece), L, 0
        block = o["block"][:R]
        if final:
            used, lines, nb = len(piece), L, NB
        else:
            # the last image may go on in the next piece: read it again from its first line
            if NB == 1:
                return _Blocks.from_points([], header.has_isig, header.has_gsig), 0, 0, R
            r0 = int(np.searchsorted(block, NB - 1))
            used, lines, nb = int(o["ls"][r0]), int(o["line"][r0]) - line, NB - 1
            R = r0
        a = {key: v[:R] for key, v in o.items()}
        block = a["block"]
        starts = np.searchsorted(block, np.arange(nb + 1)).astype(np.int64)
        first = starts[:-1]
        vals, vst = a["vals"], a["vst"]
        bad = a["nf"] < header.width
        self._python_cells(piece, a, bad)
        bad |= (a["id"][:, 1] - a["id"][:, 0]) <= 0
        # column by column: numpy's any(axis=1) over 5 columns costs more than 10 passes over one
        for q in range(5):
            bad |= vst[:, q] != kc.NUM_OK
        bad |= a["use"] == kc.USE_UNKNOWN
        image, ground = vals[:, 0:2], vals[:, 2:5]
        for q in range(5):
            bad |= np.abs(vals[:, q]) > MAX_MAGNITUDE
        isig = gsig = None
        j = 5
        if header.has_isig:
            isig, j = self._image_sigma(vals, vst, j), j + sum(c in header.index for c in ("sx", "sy"))
            for q in range(2):
                bad |= ~(isig[:, q] > 0) | (isig[:, q] > MAX_MAGNITUDE)
        if header.has_gsig:
            gsig = np.zeros((R, 3))
            for q, c in enumerate(("sX", "sY", "sZ")):
                if c in header.index:
                    gsig[:, q] = np.where(vst[:, j] == kc.NUM_EMPTY, 0.0, vals[:, j])
                    j += 1
            for q in range(3):
                bad |= ~(gsig[:, q] >= 0) | (gsig[:, q] > MAX_MAGNITUDE)
        flagged = set(np.unique(block[bad]).tolist())
        flagged.update(_duplicate_ids(block, a["idh"], nb))
        sl = a["img"][first]  # the names by maps, no Python loop: half the time of a comprehension
        names = list(map(bytes.decode, map(piece.__getitem__, map(slice, sl[:, 0].tolist(),
                                                                  sl[:, 1].tolist()))))
        roles = a["use"].astype(np.int8)
        ids = _Ids.of(piece, a["id"].copy())
        # each image's end: past its last line's \n (or \r\n), for the progress bar
        le = a["le"][starts[1:] - 1]
        ends = np.minimum(le + 1 + (b[np.minimum(le, len(b) - 1)] == 13), len(b))
        blocks = _Blocks(names, starts, a["line"][first], offset + ends, image, ground, roles, ids, isig,
                         gsig)
        self._settle(piece, a, blocks, flagged)
        reader.seen.update(names)
        return blocks, used, lines, R

    def _image_sigma(self, vals, vst, j):
        """sx, sy with parse_csv's defaults: a missing or empty sx is sy (else 1), sy is sx."""
        idx = self.reader.header.index
        R = len(vals)
        sx_v = sy_v = None
        if "sx" in idx:
            sx_v = np.where(vst[:, j] == self.kc.NUM_EMPTY, np.nan, vals[:, j])
            j += 1
        if "sy" in idx:
            sy_v = np.where(vst[:, j] == self.kc.NUM_EMPTY, np.nan, vals[:, j])
        sy_or_1 = np.ones(R) if sy_v is None else np.where(np.isnan(sy_v), 1.0, sy_v)
        sx = sy_or_1 if sx_v is None else np.where(np.isnan(sx_v), sy_or_1, sx_v)
        sy = sx if sy_v is None else np.where(np.isnan(sy_v), sx, sy_v)
        return np.stack([sx, sy], axis=1)

    def _python_cells(self, piece, a, bad):
        """The cells off the fast path through :func:`float`, as parse_csv converts them; a cell
        it refuses, or a non-finite one, flags its row (the single-image reader names it)."""
        kc = self.kc
        vst, vals = a["vst"], a["vals"]
        rows = np.flatnonzero(np.any(vst == kc.NUM_PYTHON, axis=1))
        if not rows.size:
            return
        delim = self.reader.header.delimiter
        for r in rows.tolist():
            cells = piece[a["ls"][r]:a["le"][r]].decode("utf-8").split(delim)
            for j in np.flatnonzero(vst[r] == kc.NUM_PYTHON).tolist():
                try:
                    v = float(cells[self.field_of[j]].strip())
                except ValueError:
                    bad[r] = True
                    continue
                vals[r, j] = v
                if np.isfinite(v):
                    vst[r, j] = kc.NUM_OK
                else:
                    bad[r] = True

    def _settle(self, piece, a, blocks, flagged):
        """Raise the first error in file order, as the line-by-line reader would meet it: at an
        image's first row an empty name, then the image before it (read again by the
        single-image reader if flagged), then a name seen before."""
        reader = self.reader
        path = reader.path
        names = blocks.names
        distinct = set(names)
        empty = [k for k, n in enumerate(names) if not n] if "" in distinct else []
        again = []
        if len(distinct) != len(names) or not reader.seen.isdisjoint(distinct):
            local = set()
            for k, n in enumerate(names):
                if n and (n in reader.seen or n in local):
                    again.append(k)
                local.add(n)
        if not (empty or again or flagged):
            return
        events = sorted([(k, 0) for k in empty] + [(k + 1, 1) for k in flagged if names[k]]
                        + [(k, 2) for k in again])
        for k, kind in events:
            if kind == 0:
                raise ResectError(N_("{path}, line {lineno}: empty image name").format(
                                      path=path, lineno=blocks.lines[k]), path=str(path),
                                  field="image")
            if kind == 2:
                raise _again_error(path, names[k], blocks.lines[k])
            j = k - 1
            s, e = blocks.starts[j], blocks.starts[j + 1]
            rows = [piece[x:y].decode("utf-8") for x, y in zip(a["ls"][s:e].tolist(), a["le"][s:e].tolist())]
            pts = _parse_block(path, reader.header, rows, a["line"][s:e].tolist(), names[j])
            # a cautious flag (an id hash shared by two ids): the single-image reader's points
            blocks.image[s:e], blocks.ground[s:e] = pts.image, pts.ground
            blocks.roles[s:e] = [_ROLE_CODE[r] for r in pts.roles]
            blocks.ids.replace(s, e, pts.ids)
            if blocks.isig is not None:
                blocks.isig[s:e] = pts.image_sigma
            if blocks.gsig is not None:
                blocks.gsig[s:e] = pts.ground_sigma
