"""The project's readers and writers of TIFF structures and JPEG segments, on bytes made here.

Property tests (hypothesis): damaged input gives a ResectError and nothing else; a rewrite of
IFD0 / the GPS IFD keeps every other byte where it was (strips, a MakerNote with its own
offsets), reads back exactly, zeroes the replaced data and does not grow on repeated writes;
every XMP packet is found.  The TIFF and JPEG files are built by this file's own code.
No GDAL, no exiv2: this runs in the headless core venv too.
"""

import io
import struct

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from resect.core.errors import ResectError
from resect.core.metadata import exif, jpeg, tiff

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def build_tiff(endian="<", big=False, packet=b"<x:xmpmeta>old</x:xmpmeta>", maker=b"MAKERNOTE-1234",
               strip=b"\x01\x02\x03\x04" * 8):
    """A small TIFF: IFD0 (size, one strip, Make, XMP, EXIF pointer), an EXIF IFD with a MakerNote."""
    e = endian
    off_fmt, cnt_fmt, entry_fmt = ("Q", "Q", "HHQ") if big else ("I", "H", "HHI")
    word = 8 if big else 4
    head = (b"II" if e == "<" else b"MM") + (struct.pack(e + "HHHQ", 43, 8, 0, 0) if big else
                                             struct.pack(e + "HI", 42, 0))
    data = bytearray(head)
    strip_at = len(data)
    data += strip
    make_at = len(data)
    data += b"TestCam\x00"
    time_at = len(data)
    data += b"2024:05:06 07:08:09\x00"
    xmp_at = len(data)
    data += packet
    data += b"\x00" * (len(data) % 2)
    maker_at = len(data)
    data += maker
    data += b"\x00" * (len(data) % 2)

    def ifd(entries):
        out = struct.pack(e + cnt_fmt, len(entries))
        for tag, typ, count, value in sorted(entries):
            out += struct.pack(e + entry_fmt, tag, typ, count) + value.ljust(word, b"\x00")
        return out + b"\x00" * word

    def v(fmt, x):
        return struct.pack(e + fmt, x)

    exif_at = len(data)
    data += ifd([(37500, 7, len(maker), v(off_fmt, maker_at)), (36867, 2, 20, v(off_fmt, time_at))])
    ifd0_at = len(data)
    entries = [(256, 3, 1, v("H", 8)), (257, 3, 1, v("H", 4)), (273, 4, 1, v("I", strip_at)),
               (279, 4, 1, v("I", len(strip))), (271, 2, 8, v(off_fmt, make_at)),
               (700, 1, len(packet), v(off_fmt, xmp_at)), (34665, 4, 1, v("I", exif_at))]
    data += ifd(entries)
    if big:
        data[8:16] = struct.pack(e + "Q", ifd0_at)
    else:
        data[4:8] = struct.pack(e + "I", ifd0_at)
    return bytes(data), {"strip": (strip_at, strip), "maker": (maker_at, maker), "xmp": (xmp_at, packet)}


def minimal_jpeg(exif_block=None):
    """SOI, JFIF APP0, (EXIF APP1), a DQT stand-in, SOS and a few scan bytes, EOI."""
    out = b"\xff\xd8" + b"\xff\xe0" + struct.pack(">H", 16) + b"JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00"
    if exif_block is not None:
        body = b"Exif\x00\x00" + exif_block
        out += b"\xff\xe1" + struct.pack(">H", len(body) + 2) + body
    out += b"\xff\xdb" + struct.pack(">H", 5) + b"\x00\x01\x02"
    return out + b"\xff\xda" + struct.pack(">H", 4) + b"\x00\x00" + b"\x12\x34\xff\x00\x56" + b"\xff\xd9"


gps_texts = st.fixed_dictionaries({
    "Exif.GPSInfo.GPSLatitudeRef": st.sampled_from(["N", "S"]),
    "Exif.GPSInfo.GPSLatitude": st.tuples(st.integers(0, 89), st.integers(0, 59), st.integers(0, 599999999))
    .map(lambda t: f"{t[0]}/1 {t[1]}/1 {t[2]}/10000000"),
    "Exif.GPSInfo.GPSLongitudeRef": st.sampled_from(["E", "W"]),
    "Exif.GPSInfo.GPSLongitude": st.tuples(st.integers(0, 179), st.integers(0, 59), st.integers(0, 599999999))
    .map(lambda t: f"{t[0]}/1 {t[1]}/1 {t[2]}/10000000"),
    "Exif.GPSInfo.GPSAltitudeRef": st.sampled_from(["0", "1"]),
    "Exif.GPSInfo.GPSAltitude": st.integers(0, 2**32 - 1).map(lambda n: f"{n}/1000"),
    "Exif.GPSInfo.GPSMapDatum": st.just("WGS-84"),
    "Exif.GPSInfo.GPSVersionID": st.just("2 3 0 0"),
})


def read_back(fh, source="t"):
    t = tiff.Tiff(fh, source)
    ifd0 = t.tags()
    return t, ifd0, t.sub_ifd(ifd0, tiff.GPS_IFD) or {}


@SETTINGS
@given(endian=st.sampled_from("<>"), big=st.booleans(), gps=gps_texts,
       packet=st.binary(min_size=0, max_size=300).map(lambda b: b"<x:xmpmeta>" + b + b"</x:xmpmeta>"),
       rounds=st.integers(1, 3))
def test_tiff_rewrite_keeps_everything_else_and_reads_back(endian, big, gps, packet, rounds):
    data, parts = build_tiff(endian, big)
    fh = io.BytesIO(data)
    sizes = []
    for _ in range(rounds):
        values, remove = exif.binary(gps, endian)
        tiff.rewrite(fh, {tiff.XMP_TAG: tiff.value(tiff.BYTE, packet, endian)}, gps=values, gps_remove=remove)
        sizes.append(len(fh.getvalue()))
    raw = fh.getvalue()
    for name in ("strip", "maker"):  # never moved, never changed
        at, content = parts[name]
        assert raw[at:at + len(content)] == content
    t, ifd0, g = read_back(fh)
    assert ifd0[tiff.XMP_TAG].raw == packet
    assert ifd0[273].values(endian)[0] == parts["strip"][0]
    ex = t.sub_ifd(ifd0, tiff.EXIF_IFD)
    assert ex[37500].offset == parts["maker"][0]  # the MakerNote's own offsets stay valid
    assert {exif.GPS + exif.GPS_NAMES[k]: e.text(endian) for k, e in g.items()} == gps
    at, old = parts["xmp"]
    assert raw[at:at + len(old)] == b"\x00" * len(old)  # the old packet is gone from the file
    assert len(set(sizes)) == 1  # Resect's own appendix is replaced, not piled up


@SETTINGS
@given(gps=gps_texts, with_exif=st.booleans(), endian=st.sampled_from("<>"))
def test_jpeg_exif_edit_reads_back_and_keeps_the_rest(gps, with_exif, endian):
    block = build_tiff(endian)[0] if with_exif else None
    data = minimal_jpeg(block)
    values, remove = exif.binary(gps, ">" if block is not None and block[:2] == b"MM" else "<")
    out = jpeg.edit_exif(data, values, remove)
    again = jpeg.edit_exif(out, values, remove)
    assert again == out  # a second identical write changes nothing
    def others(d):
        return [d[s:e] for m, s, e in jpeg.segments(d) if m != 0xE1]

    assert others(out) == others(data)  # JFIF, the tables…
    assert out[out.index(b"\xff\xda"):] == data[data.index(b"\xff\xda"):]  # … and the scan: same bytes
    _, _, g = read_back(io.BytesIO(jpeg.exif_block(out)))
    e = "<" if jpeg.exif_block(out)[:2] == b"II" else ">"
    assert {exif.GPS + exif.GPS_NAMES[k]: v.text(e) for k, v in g.items()} == gps
    packet = b'<x:xmpmeta xmlns:x="adobe:ns:meta/"/>'
    with_x = jpeg.with_xmp(out, packet)
    assert jpeg.xmp_packet(with_x) == packet and jpeg.exif_block(with_x) == jpeg.exif_block(out)
    assert jpeg.xmp_packet(jpeg.with_xmp(with_x, b"<x:xmpmeta/>")) == b"<x:xmpmeta/>"


@SETTINGS
@given(junk=st.binary(max_size=2000))
def test_damaged_tiff_and_jpeg_give_a_resect_error(junk):
    for head in (b"II*\x00", b"MM\x00*", b"II+\x00\x08\x00\x00\x00", b""):
        try:
            t = tiff.Tiff(io.BytesIO(head + junk))
            t.live()
            t.sub_ifd(t.tags(), tiff.GPS_IFD)
        except ResectError:
            pass
    try:
        jpeg.segments(b"\xff\xd8" + junk)
    except ResectError:
        pass


@SETTINGS
@given(cut=st.integers(8, 200), flip=st.integers(0, 255))
def test_truncated_or_flipped_structures_give_a_resect_error(cut, flip):
    data, _ = build_tiff()
    bad = bytearray(data[:max(8, len(data) - cut)])
    bad[-1] ^= flip
    try:
        tiff.rewrite(io.BytesIO(bytes(bad)), {tiff.XMP_TAG: tiff.value(tiff.BYTE, b"x", "<")})
    except ResectError:
        pass


@SETTINGS
@given(chunks=st.lists(st.binary(max_size=300).filter(lambda b: b"<x:" not in b and b"<?xp" not in b),
                       min_size=1, max_size=6), chunk=st.integers(16, 512))
def test_every_packet_is_found(chunks, chunk):
    packet = b'<?xpacket begin="x"?><x:xmpmeta a="1">body</x:xmpmeta>  <?xpacket end="w"?>'
    data = packet.join(chunks)
    found = tiff.find_packets(io.BytesIO(data), chunk=chunk)
    assert len(found) == len(chunks) - 1
    for s, e in found:
        assert data[s:e] == packet


def test_a_dtd_is_refused_and_never_expanded():
    from resect.core.metadata import xmp
    bomb = ('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;">]>'
            '<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
            '<rdf:Description rdf:about="" xmlns:d="urn:d" d:v="&b;"/></rdf:RDF></x:xmpmeta>')
    external = bomb.replace('<!ENTITY a "aaaaaaaaaa">', '<!ENTITY a SYSTEM "file:///etc/passwd">')
    for text in (bomb, external):
        assert xmp.parse(text) == {} and xmp.opensfm_attributes(text) == {}
        with pytest.raises(ResectError, match="document type declaration"):
            xmp.merge(text, {}, {})
