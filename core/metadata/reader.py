"""read_metadata: the Resect result stored in an image, and the orientation drones write.

The exact result is recovered from the GDAL ``EXTERIOR_ORIENTATION`` domain (in the GeoTIFF or
its PAM sidecar) or from the Resect XMP namespace (in the file or the ``IMAGE.xmp`` sidecar),
whichever is present; when both are, they are compared.  Approximate orientations come from
what cameras and drones write, each with its source named:

* ``drone-dji`` XMP: GpsLatitude/GpsLongitude (or DJI's misspelt GpsLongtitude),
  AbsoluteAltitude, GimbalYaw/Pitch/RollDegree (the camera; FlightYaw/Pitch/RollDegree, the
  aircraft, are reported alongside) and RtkStdLon/Lat/Hgt (σ in metres);
* Pix4D's ``Camera:`` XMP: Yaw, Pitch, Roll (+ GPSXYAccuracy, GPSZAccuracy); senseFly's
  ``Camera:`` namespace likewise, its roll negated as OpenDroneMap does;
* EXIF GPS: latitude, longitude, altitude, GPSImgDirection.

Each attitude is also given as ``rotation_matrix_enu`` (image vectors → East-North-Up, the same
matrix as a report's ``attitude.enu.rotation_matrix``) so the plugin can start from it and
show the difference to a solved result.
"""

from __future__ import annotations

import math
import os
from typing import Optional

from ..errors import ResectError
from ..i18n import N_, _, translate_message
from . import angles as ang
from . import exif as exif_mod
from . import fields, gdal_domain, xmp
from .image import gdal, gdal_exceptions, inspect
from .writer import pyexiv2_module


def _float(text) -> Optional[float]:
    if text is None:
        return None
    try:
        v = float(str(text).strip())
    except ValueError:
        return None
    return v if math.isfinite(v) else None


def _matrix_list(R):
    return [[float(v) for v in row] for row in R]


def _dji(props: dict, readers_relation: bool = False) -> Optional[dict]:
    """The DJI block; ``readers_relation``: the angles as Resect writes them (Pix4D pitch − 90, roll
    as is: what OpenDroneMap and OpenSfM read), not as DJI's own Z-Y-X gimbal rotation."""
    g = props.get
    yaw, pitch, roll = (_float(g(f"Gimbal{n}Degree")) for n in ("Yaw", "Pitch", "Roll"))
    lat, lon = _float(g("GpsLatitude") or g("Latitude")), _float(g("GpsLongitude") or g("GpsLongtitude")
                                                              or g("Longitude"))
    h = _float(g("AbsoluteAltitude"))
    if yaw is None and lat is None:
        return None
    out = {"source": "XMP drone-dji (DJI gimbal angles and GPS)"}
    out["position_wgs84"] = None if lat is None or lon is None else {"lat": lat, "lon": lon, "h": h}
    if h is not None:
        out["height_note"] = ("drone-dji:AbsoluteAltitude (DJI: ellipsoidal with RTK, "
                              "else barometric/GNSS fused)")
    if yaw is not None and pitch is not None:
        roll = roll or 0.0
        if readers_relation:
            R = ang.matrix_from_pix4d(yaw, pitch + 90.0, roll)
            convention = "as Resect writes it: Pix4D yaw, pitch - 90, roll"
        else:
            R = ang.matrix_from_dji_gimbal(yaw, pitch, roll)
            convention = "DJI gimbal, NED, z-y'-x'', pitch -90 = nadir"
        out["gimbal"] = {"yaw": yaw, "pitch": pitch, "roll": roll, "unit": "deg", "convention": convention}
        out["rotation_matrix_enu"] = _matrix_list(R)
        y, p, r = ang.pix4d_from_matrix(R)
        out["yaw_pitch_roll"] = {"yaw": y, "pitch": p, "roll": r, "unit": "deg", "convention": "pix4d"}
    flight = [_float(g(f"Flight{n}Degree")) for n in ("Yaw", "Pitch", "Roll")]
    if any(v is not None for v in flight):
        out["flight"] = dict(zip(("yaw", "pitch", "roll"), flight), unit="deg")
    std = [_float(g(k)) for k in ("RtkStdLon", "RtkStdLat", "RtkStdHgt")]
    if all(v is not None for v in std):
        out["position_std_m"] = std
    return out


def _before_resect(resect_props: dict, prefix: str, now: dict) -> Optional[dict]:
    """The properties as they were before Resect changed them (None if it changed none)."""
    original = "Original." + prefix
    old = {k[len(original):]: v for k, v in resect_props.items() if k.startswith(original)}
    added = [k[len(prefix):] for k in resect_props.get("AddedTags", "").split() if k.startswith(prefix)]
    if not old and not added:
        return None
    out = {k: v for k, v in now.items() if k not in added}
    out.update(old)
    return out


def _pix4d(props: dict, written_by_resect: bool, sensefly: bool = False) -> Optional[dict]:
    yaw, pitch, roll = (_float(props.get(k)) for k in ("Yaw", "Pitch", "Roll"))
    if yaw is None or pitch is None:
        return None
    roll = roll or 0.0
    by = " written by Resect" if written_by_resect else ""
    what = "Camera: (Pix4D yaw, pitch, roll)"
    if sensefly:  # senseFly's own Camera: namespace: Pix4D's angles with the roll negated (OpenDroneMap)
        roll, what = -roll, "senseFly Camera: (yaw, pitch, -roll as OpenDroneMap reads it)"
    out = {"source": f"XMP {what}{by}",
           "written_by_resect": written_by_resect,
           "yaw_pitch_roll": {"yaw": yaw, "pitch": pitch, "roll": roll, "unit": "deg", "convention": "pix4d"},
           "rotation_matrix_enu": _matrix_list(ang.matrix_from_pix4d(yaw, pitch, roll))}
    xy, z = _float(props.get("GPSXYAccuracy")), _float(props.get("GPSZAccuracy"))
    if xy is not None or z is not None:
        out["accuracy_m"] = {"xy": xy, "z": z}
    return out


def _exif_tags(image, info, problems, exiv2=True) -> dict:
    """EXIF GPS by exiv2, else by the project's reader (GDAL's GTiff driver does not read the GPS
    IFD), else GDAL's ``EXIF_*`` items.  A damaged EXIF block is named in ``problems``.
    ``exiv2`` False: not through exiv2 (the file's XMP packet is unreadable: exiv2 parses it on
    opening, and refuses it)."""
    pyexiv2 = pyexiv2_module() if exiv2 else None
    if pyexiv2 is not None and info.kind in ("jpeg", "tiff", "png"):
        try:
            img = pyexiv2.Image(os.fspath(image))
            try:
                return img.read_exif()
            finally:
                img.close()
        except Exception:  # noqa: BLE001 - fall back to GDAL's reading
            pass
    if info.kind in ("jpeg", "tiff"):
        try:
            tags = exif_mod.gps_text(exif_mod.file_tags(image))
        except ResectError as exc:  # a damaged EXIF block: what GDAL makes of it
            why = str(exc).split(": ", 1)[-1].replace("; nothing was changed", "")
            problems.append(N_("EXIF (in {image}) ignored: {why}").format(
                                image=os.path.basename(image), why=why))
            tags = {}
        if tags:
            return tags
    g = gdal()
    ds = g.Open(os.fspath(image))
    try:
        tags = dict(ds.GetMetadata() or {})
        tags.update(ds.GetMetadata("EXIF") or {})
        return tags
    finally:
        ds = None


def read_metadata(image) -> dict:
    """Everything Resect finds in ``image``: the exact result (``resect``) and approximations.

    Keys: ``image``, ``format``; ``resect`` (the report subset of :func:`fields.decode`, or None)
    with ``resect_source``; ``copies`` {source: report subset} of every copy found and
    ``consistent`` (all copies equal); ``problems``: what is there but was ignored, and why, one
    line each — a copy with invalid or missing values, an XMP packet or sidecar that is not
    well-formed or declares entities (never expanded), a damaged EXIF block; ``approximate``: a
    list of orientations from drone/camera metadata, each with ``source``.
    """
    image = os.fspath(image)
    try:
        with gdal_exceptions():
            return _read_metadata(image)
    except OSError as exc:
        raise ResectError(N_("{image}: cannot read the metadata: {reason}").format(
                              image=image, reason=exc.strerror or exc), path=image) from None


def _read_metadata(image) -> dict:
    info = inspect(image)
    copies, problems = {}, []

    def add(name, items, where):
        try:
            decoded = fields.decode(items, where)
        except ResectError as exc:  # an incomplete or hand-edited copy: say so, read the others
            problems.append(N_("{name} ignored: {exc}").format(name=name, exc=exc))
            return
        if decoded is not None:
            copies[name] = decoded

    def packet_ns(packet, what):
        """The namespaces of a packet, or {} with the reason it was skipped in ``problems``."""
        why = xmp.problem(packet)
        if why is not None:
            problems.append(N_("{what} ignored: {why}").format(what=what, why=why))
            return {}
        return xmp.parse(packet) if packet else {}

    in_file = gdal_domain.read_domain(image, pam=False)
    if in_file:
        add(f"GDAL {fields.DOMAIN} domain (in {os.path.basename(image)})", in_file, image)
    aux = gdal_domain.pam_path(image)
    if os.path.exists(aux):
        with open(aux, encoding="utf-8", errors="replace") as fh:
            items, why = gdal_domain.pam_read(fh.read())
        if why is not None:
            problems.append(N_("the GDAL sidecar {aux} ignored: {why}").format(
                                aux=os.path.basename(aux), why=why))
        if items:
            add(f"GDAL {fields.DOMAIN} domain (in {os.path.basename(aux)})", items, aux)
    packet = gdal_domain.read_xmp_in_file(image)
    ns = packet_ns(packet, f"XMP packet (in {os.path.basename(image)})")
    items = xmp.resect_items(ns)
    if items:
        add(f"XMP resect: (in {os.path.basename(image)})", items, image)
    side = image + ".xmp"
    side_ns = {}
    if os.path.exists(side):
        with open(side, encoding="utf-8", errors="replace") as fh:
            side_ns = packet_ns(fh.read(), f"XMP sidecar {os.path.basename(side)}")
        items = xmp.resect_items(side_ns)
        if items:
            add(f"XMP resect: (in {os.path.basename(side)})", items, side)
    resect = source = None
    if copies:
        source, resect = next(iter(copies.items()))
    consistent = all(_same(resect, c) for c in copies.values())

    approx = []
    dji_now = ns.get(xmp.DJI_NS, {})
    dji_before = _before_resect(ns.get(xmp.RESECT_NS, {}), "Xmp.drone-dji.", dji_now)
    if dji_before is not None:  # Resect updated the DJI tags: the drone's own values come first
        dji = _dji(dji_before)
        if dji:
            dji["source"] = "XMP drone-dji as the drone wrote it (resect:Original.*)"
            approx.append(dji)
    dji = _dji(dji_now, readers_relation=dji_before is not None)
    if dji:
        if dji_before is not None:
            dji["source"] += ", updated by Resect"
        approx.append(dji)
    for space, where in ((ns, os.path.basename(image)), (side_ns, os.path.basename(side))):
        for uri in (xmp.CAMERA_NS, xmp.SENSEFLY_NS):
            ours = uri == xmp.CAMERA_NS and xmp.RESECT_NS in space
            cam = _pix4d(space.get(uri, {}), written_by_resect=ours, sensefly=uri == xmp.SENSEFLY_NS)
            if cam:
                cam["source"] += f" in {where}"
                approx.append(cam)
    gps = exif_mod.parse_gps(_exif_tags(image, info, problems, exiv2=xmp.problem(packet) is None))
    if gps:
        entry = {"source": "EXIF GPS",
                 "position_wgs84": {"lat": gps["lat"], "lon": gps["lon"], "h": gps["h"]}}
        if "img_direction" in gps:
            entry["img_direction"] = {"value": gps["img_direction"], "ref": gps.get("img_direction_ref"),
                                      "unit": "deg"}
        if "h_positioning_error" in gps:
            entry["h_positioning_error_m"] = gps["h_positioning_error"]
        if "map_datum" in gps:
            entry["map_datum"] = gps["map_datum"]
        approx.append(entry)
    return {"image": image, "format": info.driver, "resect": resect, "resect_source": source,
            "copies": copies, "consistent": consistent, "approximate": approx, "problems": problems}


def _same(a, b) -> bool:
    if a is None or b is None:
        return a is b
    skip = ("timestamp",)
    return {k: v for k, v in a.items() if k not in skip} == {k: v for k, v in b.items() if k not in skip}


def to_text(result: dict, problems: bool = True) -> str:
    """A short human summary of :func:`read_metadata`'s result (``problems``: with a WARNING line
    for each thing ignored; the command line prints those on stderr instead).  Its labels and
    the problems' sentences are in the core's language (:mod:`..i18n`); the values are not."""
    lines = [f"{result['image']} ({result['format']})"]
    r = result["resect"]
    if r is None:
        lines.append("  " + _("no Resect exterior orientation"))
    else:
        lines.append("  " + _("Resect result from {source}").format(source=result["resect_source"])
                     + ("" if result["consistent"] else "  " + _("(WARNING: the copies differ)")))
        c = r.get("crs")
        crs = (c.get("name") or f"EPSG:{c.get('epsg')}") if c else _("no CRS")
        X, Y, Z = r["position"]
        lines.append(f"    {_('centre')}  X {X!r}  Y {Y!r}  Z {Z!r}  ({crs})")
        a = r["angles"]
        names = [k for k in a if k not in ("convention", "unit")]
        lines.append(f"    {_('angles')}  " + "  ".join(f"{n} {a[n]!r}" for n in names)
                     + f"  ({a['convention']}, {a['unit']})")
        if r.get("sigma0") is not None:
            lines.append("    " + _("sigma0  {sigma0!r} mm   method {method}  points {points}").format(
                sigma0=r["sigma0"], method=r.get("method"), points=r.get("n_points")))
        lines.append("    " + _("written {timestamp} by Resect {version}").format(
            timestamp=r.get("timestamp"), version=r.get("resect_version")))
        for extra in list(result["copies"])[1:]:
            lines.append("    " + _("also in {source}").format(source=extra))
    for p in result.get("problems", []) if problems else ():
        lines.append("  " + _("WARNING: {problem}").format(problem=translate_message(p)))
    for a in result["approximate"]:
        line = "  " + _("approximate: {source}").format(source=a["source"])
        p = a.get("position_wgs84")
        if p:
            line += f"  lat {p['lat']:.8f} lon {p['lon']:.8f}"
            if p.get("h") is not None:
                line += f" h {p['h']:.3f}"
        ypr = a.get("yaw_pitch_roll")
        if ypr:
            line += f"  yaw {ypr['yaw']:.3f} pitch {ypr['pitch']:.3f} roll {ypr['roll']:.3f} (Pix4D, deg)"
        if a.get("img_direction"):
            line += f"  direction {a['img_direction']['value']:.3f}°"
        lines.append(line)
    return "\n".join(lines)


__all__ = ["read_metadata", "to_text", "ResectError"]
