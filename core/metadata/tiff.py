"""TIFF structure (a TIFF file, or the EXIF block of a JPEG): read tags, and rewrite IFD0 in place.

Classic TIFF and BigTIFF, either byte order.  The edit never moves existing data — strips,
tiles, MakerNotes (whose internal offsets would break if moved) and every tag Resect does not
own stay at their offsets, byte for byte.  :func:`rewrite` appends the new tag values, a new
GPS IFD and a new IFD0 (the old entries plus the changed ones), points the header at it, and
then zeroes what only the replaced structures used (the old IFD0, the old values of the
replaced tags, the old GPS IFD), so no reader finds a stale copy; what was Resect's own
appendix of an earlier write is cut off the end instead of piling up.

Every offset and count read from the file is bounds-checked: a damaged file gives a
:class:`ResectError`, never an exception from struct or an endless IFD loop.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import BinaryIO, Dict, Iterable, List, Optional, Tuple

from ..errors import ResectError
from ..i18n import N_

# type → (bytes per value, struct code)
TYPES = {1: (1, "B"), 2: (1, "B"), 3: (2, "H"), 4: (4, "I"), 5: (8, "II"), 6: (1, "b"), 7: (1, "B"),
         8: (2, "h"), 9: (4, "i"), 10: (8, "ii"), 11: (4, "f"), 12: (8, "d"), 13: (4, "I"),
         16: (8, "Q"), 17: (8, "q"), 18: (8, "Q")}
BYTE, ASCII, SHORT, LONG, RATIONAL, UNDEFINED = 1, 2, 3, 4, 5, 7
EXIF_IFD, GPS_IFD, INTEROP_IFD, SUB_IFDS = 34665, 34853, 40965, 330
XMP_TAG, GDAL_METADATA = 700, 42112
MAKE = 271
_POINTERS = (EXIF_IFD, GPS_IFD, INTEROP_IFD)
# (offsets tag, byte counts tag) of image data: strips, tiles, the old-style JPEG stream
_DATA = ((273, 279), (324, 325), (513, 514))
_MAX_IFDS = 4096
_MAX_ENTRIES = 4096


@dataclass
class Entry:
    tag: int
    type: int
    count: int
    raw: bytes                      # the value bytes (count × size of the type)
    offset: Optional[int] = None    # where they are in the file when not inline

    def values(self, endian: str):
        size, code = TYPES.get(self.type, (1, "B"))
        n = len(self.raw) // size
        return struct.unpack(f"{endian}{code * n if len(code) == 1 else code * n}", self.raw[:n * size])

    def text(self, endian: str) -> str:
        """exiv2's text of the value: ASCII without its NUL, rationals 'n/d', numbers by spaces."""
        if self.type == ASCII:
            return self.raw.split(b"\x00", 1)[0].decode("utf-8", "replace")
        v = self.values(endian)
        if self.type in (RATIONAL, 10):
            return " ".join(f"{v[i]}/{v[i + 1]}" for i in range(0, len(v), 2))
        return " ".join(repr(x) if isinstance(x, float) else str(x) for x in v)


def value(type_: int, values, endian: str) -> Tuple[int, int, bytes]:
    """(type, count, raw) of a tag value: ASCII from str, RATIONAL from (num, den) pairs…"""
    if type_ == ASCII:
        raw = values.encode("utf-8") + b"\x00"
        return ASCII, len(raw), raw
    if type_ in (UNDEFINED, BYTE) and isinstance(values, (bytes, bytearray)):
        return type_, len(values), bytes(values)
    if type_ in (RATIONAL, 10):
        flat = [x for pair in values for x in pair]
        return type_, len(values), struct.pack(f"{endian}{TYPES[type_][1][0] * len(flat)}", *flat)
    values = list(values)
    return type_, len(values), struct.pack(f"{endian}{TYPES[type_][1] * len(values)}", *values)


class Tiff:
    """A TIFF structure in ``fh`` (a file opened 'rb'/'r+b', or a BytesIO of an EXIF block)."""

    def __init__(self, fh: BinaryIO, source: str = "TIFF"):
        self.fh, self.source = fh, source
        fh.seek(0, 2)
        self.size = fh.tell()
        head = self.read(0, 16 if self.size >= 16 else 8)
        if head[:2] not in (b"II", b"MM"):
            raise self.error("no TIFF byte-order mark")
        self.e = "<" if head[:2] == b"II" else ">"
        (magic,) = struct.unpack(self.e + "H", head[2:4])
        if magic == 42:
            self.big = False
            (self.ifd0,) = struct.unpack(self.e + "I", head[4:8])
        elif magic == 43 and len(head) >= 16:
            self.big = True
            (self.ifd0,) = struct.unpack(self.e + "Q", head[8:16])
        else:
            raise self.error(f"not a TIFF structure (magic {magic})")
        self.word = 8 if self.big else 4          # the inline value field / offsets
        self.entry = 20 if self.big else 12
        self.count_size = 8 if self.big else 2

    def error(self, what) -> ResectError:
        return ResectError(N_("{source}: damaged TIFF structure ({what}); nothing was changed").format(
                               source=self.source, what=what),
                           field="tiff")

    def read(self, offset: int, n: int) -> bytes:
        if offset < 0 or n < 0 or offset + n > self.size:
            raise self.error(f"{n} bytes at offset {offset} lie outside the {self.size}-byte data")
        self.fh.seek(offset)
        return self.fh.read(n)

    def _uint(self, raw):
        return struct.unpack(self.e + ("Q" if len(raw) == 8 else "I" if len(raw) == 4 else "H"), raw)[0]

    # -- reading -------------------------------------------------------------------------
    def ifd(self, offset: int) -> Tuple[List[Entry], int, int]:
        """(entries, next IFD offset, byte size of the IFD block) of the IFD at ``offset``."""
        n = self._uint(self.read(offset, self.count_size))
        if n > _MAX_ENTRIES:
            raise self.error(f"an IFD of {n} entries")
        block = self.read(offset + self.count_size, n * self.entry + self.word)
        entries = []
        for i in range(n):
            e = block[i * self.entry:(i + 1) * self.entry]
            tag, typ = struct.unpack(self.e + "HH", e[:4])
            count = self._uint(e[4:4 + self.word])
            field = e[4 + self.word:]
            size = TYPES.get(typ, (1, "B"))[0] * count
            if typ not in TYPES:  # an unknown type: keep its field as it is, never follow it
                entries.append(Entry(tag, typ, count, field, None))
                continue
            if size <= self.word:
                entries.append(Entry(tag, typ, count, field[:size], None))
            else:
                off = self._uint(field)
                entries.append(Entry(tag, typ, count, self.read(off, size), off))
        nxt = self._uint(block[n * self.entry:])
        return entries, nxt, self.count_size + n * self.entry + self.word

    def tags(self, offset: Optional[int] = None) -> Dict[int, Entry]:
        return {e.tag: e for e in self.ifd(self.ifd0 if offset is None else offset)[0]}

    def sub_ifd(self, tags: Dict[int, Entry], pointer: int) -> Optional[Dict[int, Entry]]:
        e = tags.get(pointer)
        if e is None or not e.values(self.e):
            return None
        off = int(e.values(self.e)[0])
        return self.tags(off) if 0 < off < self.size else None

    def walk(self) -> List[Tuple[int, List[Entry], int]]:
        """Every IFD reachable from the header: [(offset, entries, block size)]."""
        out, seen, todo = [], set(), [self.ifd0]
        while todo:
            off = todo.pop()
            if off == 0 or off in seen:
                continue
            if len(seen) >= _MAX_IFDS:
                raise self.error("too many IFDs")
            seen.add(off)
            entries, nxt, size = self.ifd(off)
            out.append((off, entries, size))
            todo.append(nxt)
            for e in entries:
                if e.tag in _POINTERS + (SUB_IFDS,) and e.type in (LONG, 13, 16, 18):
                    todo.extend(int(v) for v in e.values(self.e))
        return out

    def live(self) -> List[Tuple[int, int]]:
        """The byte ranges the structure uses: header, IFDs, out-of-line values, image data."""
        ranges = [(0, 16 if self.big else 8)]
        for off, entries, size in self.walk():
            ranges.append((off, off + size))
            by_tag = {e.tag: e for e in entries}
            for e in entries:
                if e.offset is not None:
                    ranges.append((e.offset, e.offset + len(e.raw)))
            for offs, counts in _DATA:
                if offs in by_tag and counts in by_tag:
                    for o, c in zip(by_tag[offs].values(self.e), by_tag[counts].values(self.e)):
                        if c:
                            ranges.append((int(o), int(o) + int(c)))
        return _union(ranges)

    # -- writing -------------------------------------------------------------------------
    def build_ifd(self, entries: Iterable[Entry], at: int) -> bytes:
        """An IFD block at offset ``at`` followed by its out-of-line values (next IFD = 0).

        Entries with an ``offset`` keep pointing where they are; the others get their value
        written after the block.
        """
        entries = sorted(entries, key=lambda e: e.tag)
        head = self.count_size + len(entries) * self.entry + self.word
        tail = bytearray()
        fields = []
        cnt = "Q" if self.big else "I"
        for e in entries:
            if len(e.raw) <= self.word and e.type in TYPES:
                field = e.raw.ljust(self.word, b"\x00")
            elif e.offset is not None:
                field = struct.pack(self.e + cnt, e.offset)
            elif e.type not in TYPES:
                field = e.raw.ljust(self.word, b"\x00")[:self.word]
            else:
                if (at + head + len(tail)) % 2:
                    tail += b"\x00"
                field = struct.pack(self.e + cnt, at + head + len(tail))
                tail += e.raw
            fields.append(struct.pack(self.e + "HH" + cnt, e.tag, e.type, e.count) + field)
        count = struct.pack(self.e + ("Q" if self.big else "H"), len(entries))
        return count + b"".join(fields) + b"\x00" * self.word + bytes(tail)


def _union(ranges):
    out = []
    for s, e in sorted(r for r in ranges if r[1] > r[0]):
        if out and s <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], e))
        else:
            out.append((s, e))
    return out


def _minus(ranges, live):
    """``ranges`` without ``live`` (both lists of half-open byte ranges)."""
    out = []
    for s, e in _union(ranges):
        cur = s
        for ls, le in live:
            if le <= cur or ls >= e:
                continue
            if ls > cur:
                out.append((cur, ls))
            cur = max(cur, le)
        if cur < e:
            out.append((cur, e))
    return out


def rewrite(fh: BinaryIO, set_tags: Dict[int, Tuple[int, int, bytes]], remove: Iterable[int] = (),
            gps: Optional[Dict[int, Tuple[int, int, bytes]]] = None, gps_remove: Iterable[int] = (),
            source: str = "TIFF") -> None:
    """Set/remove IFD0 tags of the TIFF structure in ``fh`` (opened 'r+b'), in place.

    ``set_tags`` {tag: (type, count, raw)}; ``gps``: tags to set in the GPS IFD (the other GPS
    tags of an existing GPS IFD are kept, ``gps_remove`` go), which is then written anew.
    """
    t = Tiff(fh, source)
    entries, nxt, size = t.ifd(t.ifd0)
    old = {e.tag: e for e in entries}
    dead = [(t.ifd0, t.ifd0 + size)]
    replaced = set(set_tags) | set(remove) | ({GPS_IFD} if gps is not None else set())
    for tag in replaced:
        e = old.get(tag)
        if e is not None and e.offset is not None:
            dead.append((e.offset, e.offset + len(e.raw)))
    gps_entries = None
    if gps is not None:
        old_gps = {}
        ptr = old.get(GPS_IFD)
        if ptr is not None and ptr.values(t.e) and 0 < int(ptr.values(t.e)[0]) < t.size:
            goff = int(ptr.values(t.e)[0])
            g_entries, _, gsize = t.ifd(goff)
            dead.append((goff, goff + gsize))
            for e in g_entries:
                old_gps[e.tag] = e
                if e.offset is not None:  # every value moves into the new GPS IFD's tail
                    dead.append((e.offset, e.offset + len(e.raw)))
        # GPS values hold no offsets: the kept ones are copied into the new IFD's own tail
        gps_entries = [Entry(e.tag, e.type, e.count, e.raw) for tag, e in old_gps.items()
                       if tag not in gps and tag not in gps_remove]
        gps_entries += [Entry(tag, *v) for tag, v in gps.items()]
    # what stays: everything the structure reaches except the replaced parts
    keep = [e for e in entries if e.tag not in replaced]
    live_after = _live_without(t, dead)
    end = max((e for _, e in live_after), default=0)
    tail_dead = _union(dead)
    cut = end if _covered(t, end, tail_dead) else t.size
    fh.truncate(cut)
    t.size = cut
    pos = _pad(fh, cut)
    new = list(keep)
    if gps_entries is not None:
        block = t.build_ifd(gps_entries, pos)
        fh.seek(pos)
        fh.write(block)
        new.append(Entry(GPS_IFD, 18 if t.big else LONG, 1, struct.pack(t.e + ("Q" if t.big else "I"), pos)))
        pos = _pad(fh, pos + len(block))
    new += [Entry(tag, *v) for tag, v in set_tags.items()]
    block = bytearray(t.build_ifd(new, pos))
    nfield = struct.pack(t.e + ("Q" if t.big else "I"), nxt)
    at = t.count_size + len(new) * t.entry
    block[at:at + t.word] = nfield
    fh.seek(pos)
    fh.write(bytes(block))
    fh.seek(8 if t.big else 4)
    fh.write(struct.pack(t.e + ("Q" if t.big else "I"), pos))
    fh.flush()
    # zero what only the replaced structures used (and is not reached any more)
    t2 = Tiff(fh, source)
    for s, e in _minus([r for r in dead if r[0] < cut], t2.live()):
        e = min(e, cut)
        if e > s:
            fh.seek(s)
            fh.write(b"\x00" * (e - s))
    fh.flush()


def _pad(fh, pos: int) -> int:
    """Word alignment: a zero byte at an odd ``pos``; the next even offset."""
    if pos % 2:
        fh.seek(pos)
        fh.write(b"\x00")
        pos += 1
    return pos


def _live_without(t: Tiff, dead) -> List[Tuple[int, int]]:
    """The live ranges of ``t`` minus the dead ones (what stays reachable after the edit)."""
    return _minus(t.live(), _union(dead))


def _covered(t: Tiff, start: int, dead) -> bool:
    """Is every byte from ``start`` to the end dead (replaced) or zero padding?"""
    pos = start
    for s, e in dead:
        if e <= pos:
            continue
        if s > pos and any(t.read(pos, s - pos)):
            return False
        pos = max(pos, e)
        if pos >= t.size:
            return True
    return pos >= t.size or not any(t.read(pos, t.size - pos))


def blank_foreign_packets(fh: BinaryIO, keep: Tuple[int, int], source: str = "TIFF") -> List[int]:
    """Zero every XMP packet outside ``keep`` that no part of the structure reaches any more.

    GDAL and libtiff leave the old packet behind when they rewrite the tag; OpenDroneMap and
    OpenSfM take the first ``<x:xmpmeta`` of the file.  Returns the offsets of packets found
    inside live data (left alone, the caller says so).
    """
    t = Tiff(fh, source)
    live = t.live()
    found = []
    for start, end in find_packets(fh):
        if keep[0] <= start < keep[1]:
            continue
        if _minus([(start, end)], live) == [(start, end)]:
            fh.seek(start)
            fh.write(b"\x00" * (end - start))
        else:
            found.append(start)
    fh.flush()
    return found


def find_packets(fh: BinaryIO, chunk: int = 1 << 22) -> List[Tuple[int, int]]:
    """(start, end) of every ``<x:xmpmeta … </x:xmpmeta>`` (with its xpacket wrapper) in ``fh``.

    Read in chunks; the wrapper is included when its ``<?xpacket begin`` lies within 256 bytes
    before the packet and its ``<?xpacket end`` within 8 KiB of padding after it.
    """
    fh.seek(0)
    data, base, out, eof = bytearray(), 0, [], False
    lead, trail = 256, 8192
    while not eof:
        block = fh.read(chunk)
        eof = not block
        data += block
        while True:
            s = data.find(b"<x:xmpmeta")
            if s < 0:
                drop = max(0, len(data) - lead)
                break
            e = data.find(b"</x:xmpmeta", s)
            close = data.find(b">", e) if e >= 0 else -1
            if close < 0 or (not eof and len(data) - close < trail):
                drop = max(0, s - lead)  # the packet (or its padding) goes on in the next chunk
                break
            e = close + 1
            start = data.rfind(b"<?xpacket begin", max(0, s - lead), s)
            start = s if start < 0 else start
            tail = data.find(b"<?xpacket end", e, e + trail)
            if tail >= 0 and not data[e:tail].strip(b" \t\r\n\x00"):
                end = data.find(b"?>", tail)
                e = end + 2 if end >= 0 else e
            out.append((base + start, base + e))
            del data[:e]
            base += e
        del data[:drop]
        base += drop
    return out
