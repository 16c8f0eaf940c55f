"""XMP packets: the Resect namespace, Pix4D's ``Camera:`` namespace, merging and parsing.

OpenSfM and OpenDroneMap find XMP by the bytes ``<x:xmpmeta``, parse it with xmltodict and read
the *attributes of the first* ``rdf:Description`` by their literal qualified names
(``@Camera:Yaw``; OpenDroneMap also reads the later descriptions, and a few element-form
properties).  So every property Resect writes is an attribute of the first ``rdf:Description``
with the literal prefixes ``resect:`` and ``Camera:``.  Merging keeps every other namespace and
property of an existing packet (drone-dji, tiff:, exif:, MicaSense's element-form
``Camera:BandName`` sequences, …) exactly as it is, and removes earlier Resect values (and the
``Camera:`` properties Resect owns) wherever they sit, so a second write replaces and never
duplicates.  Later ``rdf:Description`` elements about the same resource are folded into the
first (the same RDF statements; OpenDroneMap applies its DJI pitch offset once per
description), unless a prefix or a property would clash.  Vendor properties Resect updates
(:mod:`.vendor`) are changed where they are, attribute or simple element.

A packet with a document type declaration is refused (XMP forbids DTDs), so no entity is ever
expanded and no external entity is ever fetched.

Pix4D's ``Camera:`` properties written (http://pix4d.com/camera/1.0/, Pix4D's "Specifications
of xmp.camera tags"): Yaw, Pitch, Roll (degrees, :mod:`.angles`' Pix4D convention, from the
attitude in the local ENU frame at the centre); GPSXYAccuracy, GPSZAccuracy (metres, 1σ:
√((σX² + σY²)/2) and σZ); IMUYawAccuracy, IMUPitchAccuracy, IMURollAccuracy (degrees, 1σ,
propagated from the adjustment's covariance); PerspectiveFocalLength (mm); PrincipalPoint
("cx,cy" in mm measured from the top-left corner of the sensor, y down: Pix4D's image
coordinate system); HorizCS "EPSG:4326" and VertCS "EPSG:5773" (Pix4D's references of the
image position: WGS 84, heights above the EGM96 geoid), written when the EXIF altitude is the
EGM96 height (:mod:`.geoid`).  PerspectiveDistortion is not written: Pix4D's R1..T2 model the distortion of
ideal coordinates, Resect's Brown coefficients correct measured ones; they do not convert
exactly.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections import OrderedDict
from typing import Dict, Iterable, Optional
from xml.dom import minidom
from xml.parsers import expat
from xml.parsers.expat import ExpatError

from ..errors import ResectError
from ..i18n import N_
from . import fields
from .orientation import ExteriorOrientation

RESECT_NS = "http://ns.resect.invalid/exterior-orientation/1.0/"
RESECT_PREFIX = "resect"
CAMERA_NS = "http://pix4d.com/camera/1.0/"
CAMERA_PREFIX = "Camera"
DJI_NS = "http://www.dji.com/drone-dji/1.0/"
SENSEFLY_NS = "http://ns.sensefly.com/Camera/1.0/"
RDF_NS = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
X_NS = "adobe:ns:meta/"
XMLNS_NS = "http://www.w3.org/2000/xmlns/"
CAMERA_OWNED = ("Yaw", "Pitch", "Roll", "GPSXYAccuracy", "GPSZAccuracy", "IMUYawAccuracy",
                "IMUPitchAccuracy", "IMURollAccuracy", "PerspectiveFocalLength", "PrincipalPoint")
ALL = None  # "remove every property of this namespace"

_HEADER = '<?xpacket begin="\ufeff" id="W5M0MpCehiHzreSzNTczkc9d"?>'
_TRAILER = '<?xpacket end="w"?>'
_EMPTY = (f'<x:xmpmeta xmlns:x="{X_NS}"><rdf:RDF xmlns:rdf="{RDF_NS}">'
          '<rdf:Description rdf:about=""/></rdf:RDF></x:xmpmeta>')


# -- what Resect writes ------------------------------------------------------------------------
def resect_properties(items: Dict[str, str]) -> OrderedDict[str, str]:
    """The Resect namespace: the same fields as the GDAL domain, under CamelCase names."""
    return OrderedDict((fields.XMP_NAMES[k], v) for k, v in items.items())


def camera_properties(eo: ExteriorOrientation, height=None) -> OrderedDict[str, str]:
    """Pix4D's ``Camera:`` properties (empty without a CRS: no local ENU attitude).

    ``height``: :func:`.geoid.egm96` of the centre, or None (then no HorizCS/VertCS).
    """
    out: OrderedDict[str, str] = OrderedDict()
    if not eo.has_crs:
        return out
    ypr = eo.pix4d()
    if ypr is not None:
        for name, v in zip(("Yaw", "Pitch", "Roll"), ypr):
            out[name] = fields.fmt(v)
    sig = eo.sigma_metres()
    if sig is not None:
        out["GPSXYAccuracy"], out["GPSZAccuracy"] = fields.fmt(sig[0]), fields.fmt(sig[1])
    std = eo.pix4d_std()
    if std is not None:
        for name, v in zip(("IMUYawAccuracy", "IMUPitchAccuracy", "IMURollAccuracy"), std):
            out[name] = fields.fmt(v)
    cam = eo.camera
    out["PerspectiveFocalLength"] = fields.fmt(cam["focal_length"])
    if cam.get("pixel_size") and cam.get("width") and cam.get("height"):
        px, py = cam["pixel_size"]
        x0, y0 = cam["principal_point"]
        cx = cam["width"] * px / 2.0 + x0
        cy = cam["height"] * py / 2.0 - y0
        out["PrincipalPoint"] = f"{fields.fmt(cx)},{fields.fmt(cy)}"
    if height is not None and eo.wgs84 is not None:
        out["HorizCS"], out["VertCS"] = "EPSG:4326", "EPSG:5773"
    return out


def resect_changes(eo: ExteriorOrientation, items: Dict[str, str], height=None):
    """(properties to set, properties to remove) for :func:`merge`."""
    props = {RESECT_NS: (RESECT_PREFIX, resect_properties(items))}
    cam = camera_properties(eo, height)
    if cam:
        props[CAMERA_NS] = (CAMERA_PREFIX, cam)
    # every earlier Resect value goes; Camera: only what Resect owns (other Camera: tags stay), and
    # the position references only when Resect sets them
    remove = {RESECT_NS: ALL, CAMERA_NS: (set(CAMERA_OWNED) | set(cam)) if cam else set()}
    return props, remove


def without_conflicts(packet, props, source: str = "xmp"):
    """(props, notes): drop the namespaces whose literal prefix the packet binds to another URI.

    senseFly, for one, writes its own ``Camera:`` namespace (http://ns.sensefly.com/Camera/1.0/);
    OpenSfM reads prefixes literally, so Pix4D's values cannot go beside it.  The Resect
    namespace is then still written.
    """
    body = extract(packet)
    if body is None or has_dtd(packet):
        return props, []  # merge() reports it
    try:
        doc = minidom.parseString(body.encode("utf-8"))
    except ExpatError:
        return props, []  # merge() reports it
    descriptions = doc.getElementsByTagNameNS(RDF_NS, "Description")
    node = descriptions[0] if descriptions else doc.documentElement
    kept, notes = {}, []
    for ns, (prefix, values) in props.items():
        bound = _lookup_prefix(node, prefix)
        if bound is not None and bound != ns:
            notes.append(N_("{source}: its XMP binds the prefix {prefix}: to {bound}; the {prefix}: values "
                            "({values}) were not written").format(
                             source=source, prefix=prefix, bound=bound, values=', '.join(values)))
        else:
            kept[ns] = (prefix, values)
    return kept, notes


# -- packets -----------------------------------------------------------------------------------
def extract(packet) -> Optional[str]:
    """The ``<x:xmpmeta>…</x:xmpmeta>`` (or bare ``<rdf:RDF>``) element text of a packet or file bytes."""
    if packet is None:
        return None
    if isinstance(packet, bytes):
        packet = packet.decode("utf-8", errors="replace")
    m = re.search(r"<x:xmpmeta\b.*?</x:xmpmeta\s*>", packet, re.S)
    if not m:
        m = re.search(r"<rdf:RDF\b.*?</rdf:RDF\s*>", packet, re.S)
    return m.group(0) if m else None


def wrap(body: str, padding: int = 0) -> str:
    pad = ("\n" + " " * 99) * (padding // 100)
    return f"{_HEADER}\n{body}{pad}\n{_TRAILER}"


def has_dtd(text) -> bool:
    """A document type declaration (and with it entities) anywhere in the text."""
    if isinstance(text, str):
        text = text.encode("utf-8", "replace")
    return re.search(rb"<!DOCTYPE|<!ENTITY", text, re.I) is not None


def problem(packet) -> Optional[str]:
    """Why a packet that is there cannot be read (the reason in a few words), or None if it can.

    Read-only callers skip such a packet; a write refuses it (:func:`merge`).
    """
    if packet is None:
        return None
    text = packet.decode("utf-8", "replace") if isinstance(packet, bytes) else packet
    if not text.strip("\x00 \t\r\n"):
        return None
    if has_dtd(text):
        return (N_("it has a document type declaration, which XMP does not allow (its entities were not "
                   "expanded and nothing it names was read)"))
    body = extract(text)
    if body is None:
        return N_("not a complete XMP packet (no x:xmpmeta or rdf:RDF element)")
    try:
        ET.fromstring(body.encode("utf-8"))
    except ET.ParseError as exc:
        return N_("not well-formed XML ({exc})").format(exc=exc)
    return None


def _parse_dom(body: str, source: str):
    if has_dtd(body):
        raise ResectError(N_("{source}: the existing XMP has a document type declaration (XMP allows "
                             "none); nothing was changed").format(source=source), field="xmp")
    try:
        return minidom.parseString(body.encode("utf-8"))
    except ExpatError as exc:
        raise ResectError(N_("{source}: the existing XMP is not well-formed XML ({exc}); nothing was "
                             "changed").format(source=source, exc=exc), field="xmp") from None


def merge(packet: Optional[str], props, remove, source: str = "xmp", padding: int = 0,
          update=None) -> str:
    """A new packet: ``packet``'s content minus ``remove`` plus ``props`` on the first rdf:Description.

    ``props`` {namespace: (prefix, {name: value})}; ``remove`` {namespace: set of names | ALL};
    ``update`` {namespace: {name: value}}: properties that exist already, set where they are.
    """
    if packet is not None and has_dtd(packet):
        raise ResectError(N_("{source}: the existing XMP has a document type declaration (XMP allows "
                             "none); nothing was changed").format(source=source), field="xmp")
    body = extract(packet)
    if body is None:
        text = packet.decode("utf-8", "replace") if isinstance(packet, bytes) else (packet or "")
        if text.strip("\x00 \t\r\n"):
            # something is there but not a complete packet: never drop it silently
            raise ResectError(N_("{source}: the existing XMP is not well-formed XML (no complete x:xmpmeta "
                                 "or rdf:RDF element); nothing was changed").format(source=source),
                              field="xmp")
        body = _EMPTY
    doc = _parse_dom(body, source)
    root = doc.documentElement
    if root.namespaceURI == RDF_NS and root.localName == "RDF":  # a bare rdf:RDF: give it a wrapper
        wrapper = _parse_dom(_EMPTY, source)
        rdf_new = wrapper.getElementsByTagNameNS(RDF_NS, "RDF")[0]
        wrapper.documentElement.replaceChild(wrapper.importNode(root, True), rdf_new)
        doc, root = wrapper, wrapper.documentElement
    rdfs = doc.getElementsByTagNameNS(RDF_NS, "RDF")
    if not rdfs:
        raise ResectError(N_("{source}: the existing XMP has no rdf:RDF element; nothing was changed").format(
                              source=source),
                          field="xmp")
    rdf = rdfs[0]
    for element in list(_elements(root)):
        for ns, names in remove.items():
            _remove_properties(element, ns, names)
    descriptions = [n for n in rdf.childNodes if n.nodeType == n.ELEMENT_NODE
                    and n.namespaceURI == RDF_NS and n.localName == "Description"]
    for element in list(_elements(root)):
        for ns, values in (update or {}).items():
            _update_properties(element, ns, values)
    if descriptions:
        first = descriptions[0]
        for later in descriptions[1:]:
            _fold(first, later)
    else:
        first = doc.createElementNS(RDF_NS, _qname(rdf, RDF_NS, "rdf") + ":Description")
        first.setAttributeNS(RDF_NS, _qname(rdf, RDF_NS, "rdf") + ":about", "")
        rdf.insertBefore(first, rdf.firstChild)
    for ns, (prefix, values) in props.items():
        bound = _lookup_prefix(first, prefix)
        if bound is not None and bound != ns:
            raise ResectError(N_("{source}: the existing XMP binds the prefix {prefix!r} to {bound}; "
                                 "cannot add literal Camera:/resect: attributes").format(
                                  source=source, prefix=prefix, bound=bound), field="xmp")
        if bound is None:
            first.setAttributeNS(XMLNS_NS, f"xmlns:{prefix}", ns)
        for name, value in values.items():
            first.setAttributeNS(ns, f"{prefix}:{name}", value)
    _drop_empty_descriptions(rdf, keep=first)
    return wrap(serialize(root), padding)


def strip(packet: Optional[str], remove, source: str = "xmp") -> Optional[str]:
    """``packet`` without the properties of ``remove``; None when nothing but empty shells is left."""
    body = extract(packet)
    if body is None:
        return None
    merged = merge(body, {}, remove, source=source, padding=0)
    if not any(parse(merged).values()):
        return None
    return merged


def _elements(node):
    for child in node.childNodes:
        if child.nodeType == child.ELEMENT_NODE:
            yield child
            yield from _elements(child)


def _remove_properties(element, ns, names):
    attrs = element.attributes
    for i in reversed(range(attrs.length)):
        a = attrs.item(i)
        if a.namespaceURI == ns and (names is ALL or a.localName in names):
            element.removeAttributeNode(a)
    for child in list(element.childNodes):
        if (child.nodeType == child.ELEMENT_NODE and child.namespaceURI == ns
                and (names is ALL or child.localName in names)):
            element.removeChild(child)


def _update_properties(element, ns, values):
    """Set the properties of ``ns`` named in ``values`` that ``element`` has (attribute or simple element)."""
    attrs = element.attributes
    for i in range(attrs.length):
        a = attrs.item(i)
        if a.namespaceURI == ns and a.localName in values:
            a.value = values[a.localName]
    for child in element.childNodes:
        if (child.nodeType == child.ELEMENT_NODE and child.namespaceURI == ns and child.localName in values
                and all(c.nodeType == c.TEXT_NODE for c in child.childNodes)):
            for c in list(child.childNodes):
                child.removeChild(c)
            child.appendChild(child.ownerDocument.createTextNode(values[child.localName]))


def _about(node):
    return node.getAttributeNS(RDF_NS, "about") if node.hasAttributeNS(RDF_NS, "about") else ""


def _fold(first, later):
    """Move ``later``'s namespaces, attributes and elements into ``first`` if nothing clashes."""
    if _about(first) != _about(later):
        return
    attrs = [later.attributes.item(i) for i in range(later.attributes.length)]
    for a in attrs:
        if a.name.startswith("xmlns:"):
            bound = _lookup_prefix(first, a.localName)
            if bound is not None and bound != a.value:
                return
        elif a.namespaceURI == RDF_NS:
            continue
        elif first.hasAttributeNS(a.namespaceURI, a.localName):
            return
        elif a.prefix and _lookup_prefix(first, a.prefix) not in (None, a.namespaceURI):
            return
    # a prefix ``first`` declares must mean the same everywhere in what moves into it
    own = {a.localName: a.value for a in (first.attributes.item(i) for i in range(first.attributes.length))
           if a.name.startswith("xmlns:")}
    for node in _elements(later):
        named = [node] + [node.attributes.item(i) for i in range(node.attributes.length)]
        if any(n.prefix in own and n.namespaceURI != own[n.prefix] for n in named if n.prefix != "xmlns"):
            return
    for a in attrs:
        if a.name.startswith("xmlns:"):
            if _lookup_prefix(first, a.localName) is None:
                first.setAttributeNS(XMLNS_NS, a.name, a.value)
        elif a.namespaceURI != RDF_NS and not a.name.startswith("xmlns"):
            first.setAttributeNS(a.namespaceURI, a.name, a.value)
    for child in list(later.childNodes):
        later.removeChild(child)
        first.appendChild(child)
    later.parentNode.removeChild(later)


def _drop_empty_descriptions(rdf, keep):
    for n in list(rdf.childNodes):
        if (n is not keep and n.nodeType == n.ELEMENT_NODE and n.namespaceURI == RDF_NS
                and n.localName == "Description"):
            real = [a for a in (n.attributes.item(i) for i in range(n.attributes.length))
                    if a.namespaceURI not in (XMLNS_NS, RDF_NS) and not a.name.startswith("xmlns")]
            kids = [c for c in n.childNodes if c.nodeType == c.ELEMENT_NODE]
            if not real and not kids:
                rdf.removeChild(n)


def _lookup_prefix(node, prefix):
    while node is not None and node.nodeType == node.ELEMENT_NODE:
        if node.hasAttribute(f"xmlns:{prefix}"):
            return node.getAttribute(f"xmlns:{prefix}")
        node = node.parentNode
    return None


def _qname(node, ns, default):
    # the prefix the document uses for ns (rdf: almost always)
    prefix = node.prefix if node.namespaceURI == ns and node.prefix else default
    return prefix


def _escape(text: str, attr: bool) -> str:
    text = text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    if attr:
        # attribute-value normalisation would turn these into spaces: keep them exactly
        text = text.replace('"', "&quot;").replace("\n", "&#10;").replace("\r", "&#13;").replace("\t", "&#9;")
    else:
        text = text.replace("\r", "&#13;")
    return text


def serialize(node) -> str:
    """A minidom node as XML text, keeping prefixes and escaping attribute newlines exactly."""
    if node.nodeType == node.TEXT_NODE:
        return _escape(node.data, False)
    if node.nodeType == node.CDATA_SECTION_NODE:
        return f"<![CDATA[{node.data}]]>"
    if node.nodeType == node.COMMENT_NODE:
        return f"<!--{node.data}-->"
    if node.nodeType == node.PROCESSING_INSTRUCTION_NODE:
        return f"<?{node.target} {node.data}?>"
    if node.nodeType != node.ELEMENT_NODE:
        return ""
    parts = [f"<{node.tagName}"]
    attrs = node.attributes
    # namespace declarations first, then the properties in insertion order
    items = [attrs.item(i) for i in range(attrs.length)]
    items.sort(key=lambda a: 0 if a.name.startswith("xmlns") else 1)
    for a in items:
        parts.append(f' {a.name}="{_escape(a.value, True)}"')
    if not node.childNodes:
        return "".join(parts) + "/>"
    parts.append(">")
    parts.extend(serialize(c) for c in node.childNodes)
    parts.append(f"</{node.tagName}>")
    return "".join(parts)


# -- reading -----------------------------------------------------------------------------------
def parse(packet) -> Dict[str, Dict[str, str]]:
    """{namespace: {property: text}} over every rdf:Description (attributes and simple elements).

    Namespace-aware, so it reads what exiv2 or any other writer re-serialised.  Arrays
    (rdf:Seq/Bag/Alt) are joined with single spaces.
    """
    body = extract(packet)
    out: Dict[str, Dict[str, str]] = {}
    if body is None or has_dtd(packet):
        return out
    try:
        root = ET.fromstring(body.encode("utf-8"))
    except ET.ParseError:
        return out
    rdf_desc = f"{{{RDF_NS}}}Description"
    for desc in root.iter(rdf_desc):
        for key, value in desc.attrib.items():
            ns, name = _split(key)
            if ns and ns != RDF_NS:
                out.setdefault(ns, {})[name] = value
        for child in desc:
            ns, name = _split(child.tag)
            if not ns or ns == RDF_NS:
                continue
            items = [li.text or "" for li in child.iter(f"{{{RDF_NS}}}li")]
            if items:
                out.setdefault(ns, {})[name] = " ".join(items)
            elif len(child) == 0:
                out.setdefault(ns, {})[name] = child.text or ""
    return out


def opensfm_attributes(packet) -> Dict[str, str]:
    """What OpenSfM/OpenDroneMap see: the first rdf:Description's attributes by literal name.

    A plain, namespace-unaware expat parse (what xmltodict does), keys as written (``Camera:Yaw``).
    """
    body = extract(packet)
    if body is None or has_dtd(packet):
        return {}
    found: Dict[str, str] = {}
    seen = []
    parser = expat.ParserCreate()

    def start(name, attrs):
        if name == "rdf:Description" and not seen:
            seen.append(name)
            found.update(attrs)

    parser.StartElementHandler = start
    try:
        parser.Parse(body.encode("utf-8"), True)
    except ExpatError:
        return {}
    return found


def _split(tag):
    if tag.startswith("{"):
        ns, _, name = tag[1:].partition("}")
        return ns, name
    return None, tag


def resect_items(ns_props: Dict[str, Dict[str, str]]) -> Dict[str, str]:
    """The Resect namespace's properties → {GDAL key: text}."""
    props = ns_props.get(RESECT_NS, {})
    return {fields.GDAL_NAMES[k]: v for k, v in props.items() if k in fields.GDAL_NAMES}


def namespaces_in(packet) -> Iterable[str]:
    return parse(packet).keys()
