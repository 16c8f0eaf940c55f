"""Vendor tags a known reader prefers to ``Camera:`` and EXIF: updated in the vendor's conventions.

OpenDroneMap reads its yaw from ``drone-dji:FlightYawDegree`` before ``Camera:Yaw``, its pitch
and roll from ``drone-dji:GimbalPitchDegree``/``GimbalRollDegree`` before ``Camera:``, and adds
90° to the pitch of every image whose EXIF Make is DJI or Hasselblad; it and OpenSfM take the
position from ``drone-dji:Latitude``/``Longitude`` and the altitude from
``drone-dji:AbsoluteAltitude`` before EXIF GPS.  Left alone, those tags hide the solved result.

So when a write puts the solved orientation into an image, the DJI tags present are set to it
in DJI's conventions as the readers apply them — yaw in (−180°, 180°] clockwise from north,
pitch −90° at nadir (Pix4D's pitch − 90: OpenDroneMap and OpenSfM add 90), roll as Pix4D's;
latitude/longitude in signed decimal degrees (OpenSfM reads the sign character),
AbsoluteAltitude above the EGM96 geoid, RtkStdLon/Lat/Hgt the solved σ along East, North, Up
(metres).  DJI documents its gimbal angles as a Z-Y-X rotation in North-East-Down of the frame
(view, right, bottom); with zero roll that is exactly the relation above, with a roll r it is
not (near nadir DJI's Z-Y-X roll is a turn about the vertical), and the readers' relation is
what makes OpenDroneMap read the solved angles: it is the one written, and the one
:mod:`.reader` applies to DJI tags Resect updated.  FlightYawDegree, the aircraft's heading, gets the
camera's yaw: OpenDroneMap takes it for the camera.  The aircraft's FlightPitch/FlightRoll and
RelativeAltitude (above the take-off point) are not solved and stay.  An image whose Make is DJI
or Hasselblad and that has no gimbal angles gets GimbalYaw/Pitch/RollDegree, so that
OpenDroneMap does not add its 90° to ``Camera:Pitch``.

Nothing is lost: the first time Resect changes a tag its original text is kept in the Resect
namespace as ``resect:Original.KEY`` (KEY the exiv2 name: ``Xmp.drone-dji.FlightYawDegree``,
``Exif.GPSInfo.GPSLatitude``, ``GDAL.EXIF_GPSLatitude``), and the tags it added are listed in
``resect:AddedTags``; later writes keep those and never record Resect's own values as originals.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

from ..i18n import N_
from . import fields
from .orientation import ExteriorOrientation

DJI_NS = "http://www.dji.com/drone-dji/1.0/"
DJI_PREFIX = "drone-dji"
DJI_MAKES = ("dji", "hasselblad")
ORIGINAL = "Original."
ADDED = "AddedTags"
GIMBAL = ("GimbalYawDegree", "GimbalPitchDegree", "GimbalRollDegree")


@dataclass(frozen=True)
class Change:
    key: str                 # exiv2-style name: Xmp.drone-dji.FlightYawDegree, Exif.GPSInfo.GPSAltitude
    old: Optional[str]       # None: the tag was not there
    new: Optional[str]       # None: the tag is removed


def signed(v: float) -> str:
    """DJI's signed decimal text ('+45.1', '-9.2'), at full precision."""
    text = fields.fmt(float(v))
    return text if text.startswith("-") else "+" + text


def dji_yaw(yaw: float) -> float:
    """Degrees in (−180, 180]."""
    y = (yaw + 180.0) % 360.0 - 180.0
    return 180.0 if y == -180.0 else y


def dji_values(eo: ExteriorOrientation, height) -> Dict[str, str]:
    """{drone-dji property: text} of the solved orientation, in DJI's conventions."""
    out: Dict[str, str] = {}
    ypr = eo.pix4d()
    if ypr is not None:
        y, p, r = ypr
        out["GimbalYawDegree"] = out["FlightYawDegree"] = signed(dji_yaw(y))
        out["GimbalPitchDegree"] = signed(p - 90.0)
        out["GimbalRollDegree"] = signed(r)
    if eo.wgs84 is not None:
        lat, lon, _ = eo.wgs84
        out["Latitude"] = out["GpsLatitude"] = signed(lat)
        out["Longitude"] = out["GpsLongitude"] = out["GpsLongtitude"] = signed(lon)
    if height is not None:
        out["AbsoluteAltitude"] = signed(height[0])
    if eo.position_std_enu is not None:
        se, sn, su = eo.position_std_enu
        out["RtkStdLon"], out["RtkStdLat"], out["RtkStdHgt"] = (fields.fmt(abs(v)) for v in (se, sn, su))
    return out


def dji_plan(existing: Dict[str, str], make: str, eo: ExteriorOrientation, height):
    """(update {name: text} of present DJI tags, add {name: text}, notes) for a write."""
    values = dji_values(eo, height)
    update = {k: v for k, v in values.items() if k in existing}
    add: Dict[str, str] = {}
    notes: List[str] = []
    if make.strip().lower() in DJI_MAKES and eo.pix4d() is not None:
        add = {k: values[k] for k in GIMBAL if k not in existing}
        if add:
            notes.append(N_("EXIF Make {make!r}: added drone-dji:{values} (OpenDroneMap adds 90° to "
                            "Camera:Pitch of such images unless the gimbal pitch is there)").format(
                             make=make, values=', drone-dji:'.join(add)))
    if "AbsoluteAltitude" in existing and height is None:
        notes.append(N_("drone-dji:AbsoluteAltitude left as it was (no geoid grid)"))
    return update, add, notes


def changes(old: Dict[str, Optional[str]], new: Dict[str, Optional[str]]) -> List[Change]:
    """The keys whose text differs between ``old`` and ``new`` (None = absent)."""
    out = []
    for key, value in new.items():
        before = old.get(key)
        if before != value and not (before is None and value is None):
            out.append(Change(key, before, value))
    return out


def originals(resect_props: Dict[str, str], done: List[Change]) -> Tuple[Dict[str, str], List[Change]]:
    """The ``resect:`` properties that keep the originals, after ``done``; and the first-time changes.

    ``resect_props``: the Resect namespace of the existing packet (its Original.* and AddedTags
    are kept as they are).
    """
    kept = {k: v for k, v in resect_props.items() if k.startswith(ORIGINAL)}
    added = resect_props.get(ADDED, "").split()
    first = []
    for c in done:
        if ORIGINAL + c.key in kept or c.key in added:
            continue  # an earlier write already kept what was there before Resect
        first.append(c)
        if c.old is None:
            added.append(c.key)
        else:
            kept[ORIGINAL + c.key] = c.old
    out = dict(kept)
    if added:
        out[ADDED] = " ".join(added)
    return out, first


def describe(done: List[Change]) -> str:
    """One line for the summary: which tags changed (old -> new), were added or removed."""
    changed = [f"{c.key} {c.old} -> {c.new}" for c in done if c.old is not None and c.new is not None]
    added = [c.key for c in done if c.old is None]
    removed = [f"{c.key} (was {c.old})" for c in done if c.new is None]
    parts = []
    if changed:
        parts.append("changed " + "; ".join(changed))
    if added:
        parts.append("added " + ", ".join(added))
    if removed:
        parts.append("removed " + ", ".join(removed))
    return "tags: " + "; ".join(parts)
