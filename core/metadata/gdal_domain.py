"""The ``EXTERIOR_ORIENTATION`` GDAL metadata domain: in a GeoTIFF, or in the PAM sidecar.

GDAL 3.6 keeps custom domains inside a GeoTIFF (the GDAL_METADATA tag) and, for JPEG, PNG and
every other format, in the PAM sidecar ``IMAGE.aux.xml``.  The sidecar is edited here as XML
(its other domains, statistics and georeferencing untouched) so that it can be written
atomically like every other file; ``gdalinfo -mdd EXTERIOR_ORIENTATION IMAGE`` shows the result.
A Cloud Optimized GeoTIFF also gets the sidecar: editing its tags in place would break the COG
layout.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from typing import Dict, Optional
from xml.dom import minidom
from xml.parsers.expat import ExpatError

from ..errors import ResectError
from ..i18n import N_
from . import xmp
from .exif import GPS, GPS_TAGS
from .fields import DOMAIN
from .image import gdal
from .tiff import BYTE, RATIONAL
from .xmp import serialize


def pam_path(image) -> str:
    return os.fspath(image) + ".aux.xml"


def pam_with_domain(existing: Optional[str], items: Optional[Dict[str, str]], source: str,
                    domain: str = DOMAIN) -> Optional[str]:
    """The sidecar text with ``domain`` replaced by ``items`` (removed when None); None = no file left."""
    if existing is not None and existing.strip():
        if xmp.has_dtd(existing):
            raise ResectError(N_("{source}: the sidecar has a document type declaration (GDAL writes none; "
                                 "its entities are not expanded); nothing was changed").format(
                                  source=source), path=source)
        try:
            doc = minidom.parseString(existing.encode("utf-8"))
        except ExpatError as exc:
            raise ResectError(N_("{source}: not valid XML ({exc}); nothing was changed").format(
                                  source=source, exc=exc), path=source) from None
        root = doc.documentElement
        if root.tagName != "PAMDataset":
            raise ResectError(N_("{source}: not a GDAL PAM sidecar (root {root}); nothing was "
                                 "changed").format(source=source, root=root.tagName),
                              path=source)
    else:
        doc = minidom.Document()
        root = doc.createElement("PAMDataset")
        doc.appendChild(root)
    for node in list(root.childNodes):
        if node.nodeType == node.ELEMENT_NODE and node.tagName == "Metadata" \
                and node.getAttribute("domain") == domain:
            # the whitespace before it goes too, so repeated writes do not grow blank lines
            prev = node.previousSibling
            if prev is not None and prev.nodeType == prev.TEXT_NODE and not prev.data.strip():
                root.removeChild(prev)
            root.removeChild(node)
    if items:
        md = doc.createElement("Metadata")
        md.setAttribute("domain", domain)
        for key, value in items.items():
            md.appendChild(doc.createTextNode("\n    "))
            mdi = doc.createElement("MDI")
            mdi.setAttribute("key", key)
            mdi.appendChild(doc.createTextNode(value))
            md.appendChild(mdi)
        md.appendChild(doc.createTextNode("\n  "))
        last = root.lastChild
        if last is not None and last.nodeType == last.TEXT_NODE and not last.data.strip():
            root.insertBefore(doc.createTextNode("\n  "), last)
            root.insertBefore(md, last)
        else:
            root.appendChild(doc.createTextNode("\n  "))
            root.appendChild(md)
            root.appendChild(doc.createTextNode("\n"))
    if not any(n.nodeType == n.ELEMENT_NODE for n in root.childNodes) and not root.attributes.length:
        return None
    return serialize(root) + "\n"


def pam_domain(text: Optional[str], domain: str = DOMAIN) -> Optional[Dict[str, str]]:
    """{key: value} of ``domain`` in a sidecar's text (None when absent or unreadable)."""
    return pam_read(text, domain)[0]


def pam_read(text: Optional[str], domain: str = DOMAIN):
    """(``domain``'s {key: value} or None, why the sidecar cannot be read or None).

    A document type declaration is refused before parsing: no entity is ever expanded.
    """
    if not text or not text.strip():
        return None, None
    if xmp.has_dtd(text):
        return None, ("it has a document type declaration, which GDAL never writes (its entities were "
                      "not expanded)")
    try:
        doc = minidom.parseString(text.encode("utf-8"))
    except ExpatError as exc:
        return None, f"not well-formed XML ({exc})"
    root = doc.documentElement
    if root.tagName != "PAMDataset":
        return None, f"not a GDAL PAM sidecar (its root element is {root.tagName})"
    for md in doc.getElementsByTagName("Metadata"):
        if md.getAttribute("domain") == domain and md.parentNode is root:
            out = {}
            for mdi in md.getElementsByTagName("MDI"):
                out[mdi.getAttribute("key")] = "".join(t.data for t in mdi.childNodes if t.nodeType in
                                                       (t.TEXT_NODE, t.CDATA_SECTION_NODE))
            return out, None
    return None, None


@contextmanager
def pam_disabled():
    """Open datasets with GDAL_PAM_ENABLED=NO: what is in the file itself, not its sidecar."""
    g = gdal()
    old = g.GetConfigOption("GDAL_PAM_ENABLED")
    g.SetConfigOption("GDAL_PAM_ENABLED", "NO")
    try:
        yield g
    finally:
        g.SetConfigOption("GDAL_PAM_ENABLED", old)


def tiff_metadata(existing: Optional[str], items: Optional[Dict[str, str]], default: Dict[str, Optional[str]],
                  source: str, domain: str = DOMAIN) -> Optional[str]:
    """The text of a GeoTIFF's GDAL_METADATA tag with ``domain`` replaced by ``items`` (None: kept).

    ``default``: items of the default domain to set (None: remove) where they exist already —
    the ``EXIF_GPS*`` copies GDAL keeps there.  Every other item (band metadata, other
    domains) stays as it is.  None: nothing left, the tag goes.
    """
    if existing is not None and existing.strip("\x00 \r\n\t"):
        if xmp.has_dtd(existing):
            raise ResectError(N_("{source}: its GDAL_METADATA tag has a document type declaration; nothing "
                                 "was changed").format(source=source), path=source)
        try:
            doc = minidom.parseString(existing.strip("\x00").encode("utf-8"))
        except ExpatError as exc:
            raise ResectError(N_("{source}: its GDAL_METADATA tag is not valid XML ({exc}); nothing was "
                                 "changed").format(source=source, exc=exc), path=source) from None
        root = doc.documentElement
        if root.tagName != "GDALMetadata":
            raise ResectError(N_("{source}: its GDAL_METADATA tag is not GDAL's (root {root}); nothing "
                                 "was changed").format(source=source, root=root.tagName), path=source)
    else:
        doc = minidom.Document()
        root = doc.createElement("GDALMetadata")
        doc.appendChild(root)
        root.appendChild(doc.createTextNode("\n"))
    for node in list(root.childNodes):
        if node.nodeType != node.ELEMENT_NODE or node.tagName != "Item" or node.hasAttribute("sample"):
            continue
        name, dom = node.getAttribute("name"), node.getAttribute("domain")
        if (dom == domain and items is not None) or (not dom and name in default and default[name] is None):
            prev = node.previousSibling
            if prev is not None and prev.nodeType == prev.TEXT_NODE and not prev.data.strip():
                root.removeChild(prev)
            root.removeChild(node)
        elif not dom and name in default:
            for c in list(node.childNodes):
                node.removeChild(c)
            node.appendChild(doc.createTextNode(default[name]))
    last = root.lastChild
    last = last if last is not None and last.nodeType == last.TEXT_NODE else None
    for key, value in (items or {}).items():
        item = doc.createElement("Item")
        item.setAttribute("name", key)
        item.setAttribute("domain", domain)
        item.appendChild(doc.createTextNode(value))
        for node in (doc.createTextNode("\n  "), item):
            if last is not None:
                root.insertBefore(node, last)
            else:
                root.appendChild(node)
    if not any(n.nodeType == n.ELEMENT_NODE for n in root.childNodes):
        return None
    return serialize(root) + "\n"


def gdal_exif_text(key: str, text: Optional[str]) -> Optional[str]:
    """An exiv2 text of a GPS tag ('45/1 14/1 4/1', '0', 'N') in GDAL's EXIF_* style ('(45) (14) (4)')."""
    if text is None:
        return None
    _, typ = GPS_TAGS[key[len(GPS):]]
    if typ == RATIONAL:
        out = []
        for t in text.split():
            num, den = (int(x) for x in t.split("/"))
            out.append(f"({num / den:.15g})")
        return " ".join(out)
    if typ == BYTE:
        return " ".join(f"0x{int(x):02x}" for x in text.split())
    return text


def read_domain(path, pam: bool = True) -> Optional[Dict[str, str]]:
    """The domain as GDAL reports it (``pam=False``: from the file alone)."""
    g = gdal()
    if pam:
        ds = g.Open(os.fspath(path))
        try:
            return ds.GetMetadata(DOMAIN) or None
        finally:
            ds = None
    with pam_disabled():
        ds = g.Open(os.fspath(path))
        try:
            return ds.GetMetadata(DOMAIN) or None
        finally:
            ds = None


def read_xmp_in_file(path) -> Optional[str]:
    """The XMP packet GDAL finds inside the file (TIFF, JPEG, PNG, JP2, WebP, GIF…)."""
    with pam_disabled() as g:
        ds = g.Open(os.fspath(path))
        try:
            md = ds.GetMetadata("xml:XMP")
        finally:
            ds = None
    return md[0] if md else None
