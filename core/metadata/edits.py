"""What one write changes inside an image: the XMP packet, the GPS tags, GDAL's GPS copies.

:func:`compose` turns the report's values and the image's present metadata into the new
in-file XMP packet (Resect's properties on the first ``rdf:Description``, the vendor tags of
:mod:`.vendor` updated where they are), the EXIF GPS tags, the default-domain ``EXIF_GPS*``
items of a GeoTIFF's GDAL_METADATA, and the list of every tag whose value changes — whose
originals then go into the Resect namespace (``resect:Original.KEY``, ``resect:AddedTags``).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from ..errors import ResectError
from ..i18n import N_
from . import exif, gdal_domain, vendor, xmp
from .orientation import ExteriorOrientation


@dataclass
class Edits:
    packet: Optional[str] = None                       # the new in-file XMP packet
    props: dict = field(default_factory=dict)          # {ns: (prefix, values)}: on the first description
    gps: Optional[Dict[str, Optional[str]]] = None     # {exiv2 key: text | None (remove)}; absent keys stay
    gdal_gps: Dict[str, Optional[str]] = field(default_factory=dict)   # {EXIF_GPS…: GDAL text | None}
    changed: List[vendor.Change] = field(default_factory=list)
    notes: List[str] = field(default_factory=list)


def compose(state: dict, eo: ExteriorOrientation, props, remove, height, xmp_in_file: bool,
            exif_part: bool, kind: str, source: str) -> Edits:
    """The edits of one write (see the module docstring).

    ``state``: :func:`.infile.in_file_state` of the image; ``props``/``remove``: Resect's own
    XMP properties (:func:`.xmp.resect_changes`); ``height``: :func:`.geoid.egm96` or None.
    """
    ed = Edits()
    if exif_part:
        ed.gps, notes = exif.gps_tags(eo, height)
        ed.notes.extend(notes)
        ed.changed += vendor.changes(state["gps"], ed.gps)
        if kind == "tiff":
            for key, text in ed.gps.items():
                name = "EXIF_" + key[len(exif.GPS):]
                if name in state["gdal_gps"]:
                    ed.gdal_gps[name] = gdal_domain.gdal_exif_text(key, text)
            ed.changed += vendor.changes({"GDAL." + k: v for k, v in state["gdal_gps"].items()},
                                         {"GDAL." + k: v for k, v in ed.gdal_gps.items()})
    packet = state["packet"]
    ns = xmp.parse(packet) if packet else {}
    if not xmp_in_file:
        _check_originals_kept(ns, ed.changed, source)
        return ed
    update, add = {}, {}
    if eo.has_crs:
        update, add, notes = vendor.dji_plan(ns.get(vendor.DJI_NS, {}), _make(state, ns), eo, height)
        ed.notes.extend(notes)
    wanted = dict(props)
    if add:
        wanted[vendor.DJI_NS] = (vendor.DJI_PREFIX, add)
    ed.props, clash = xmp.without_conflicts(packet, wanted, source=source)
    ed.notes.extend(clash)
    if vendor.DJI_NS not in ed.props:
        add = {}
    cam_old = ns.get(xmp.CAMERA_NS, {})
    if xmp.CAMERA_NS in ed.props:
        cam_new = ed.props[xmp.CAMERA_NS][1]
        owned = list(cam_new) + [k for k in xmp.CAMERA_OWNED if k not in cam_new]
        ed.changed += vendor.changes({_key("Camera", k): cam_old.get(k) for k in owned},
                                     {_key("Camera", k): cam_new.get(k) for k in owned})
    dji_old = ns.get(vendor.DJI_NS, {})
    ed.changed += vendor.changes({_key("drone-dji", k): dji_old.get(k) for k in {**update, **add}},
                                 {_key("drone-dji", k): v for k, v in {**update, **add}.items()})
    kept, first = vendor.originals(ns.get(xmp.RESECT_NS, {}), ed.changed)
    prefix, values = ed.props[xmp.RESECT_NS]
    ed.props[xmp.RESECT_NS] = (prefix, OrderedDict(list(values.items()) + list(kept.items())))
    ed.packet = xmp.merge(packet, ed.props, remove, source=source, update={vendor.DJI_NS: update})
    if ed.changed:
        ed.notes.append(vendor.describe(ed.changed))
    if first:
        ed.notes.append(N_("the originals of {n} changed tag(s) are kept in the XMP as "
                           "resect:Original.<tag> (tags that were not there: resect:AddedTags)").format(
                            n=len(first)))
    return ed


def _key(prefix, name):
    return f"Xmp.{prefix}.{name}"


def _make(state, ns) -> str:
    """EXIF Make, else XMP tiff:Make (as OpenDroneMap falls back to it)."""
    return state.get("make") or ns.get("http://ns.adobe.com/tiff/1.0/", {}).get("Make", "")


def _check_originals_kept(ns, changed, source):
    """Without the XMP part the originals of replaced GPS values have nowhere to go: refuse."""
    props = ns.get(xmp.RESECT_NS, {})
    added = props.get(vendor.ADDED, "").split()
    lost = [c.key for c in changed if c.old is not None
            and vendor.ORIGINAL + c.key not in props and c.key not in added]
    if lost:
        raise ResectError(N_("{source}: writing EXIF GPS without the XMP part would replace {lost} without "
                             "keeping its original (Resect keeps originals in the XMP); add xmp to --only; "
                             "nothing was changed").format(source=source, lost=lost[0]), field="only")
