"""write_metadata: put a report's exterior orientation into an image, losslessly and atomically.

Where each part goes (GDAL 3.6):

======  ====================================  ===========================================
part    GeoTIFF                               JPEG / PNG / any other GDAL format
======  ====================================  ===========================================
gdal    in the file (GDAL_METADATA tag)       IMAGE.aux.xml (PAM sidecar); COG: sidecar
xmp     in the file (XMP tag, one packet)     JPEG: in the file (the project's APP1 segment
                                              writer, byte for byte); PNG: in the file with
                                              pyexiv2; without pyexiv2 and for other
                                              formats: the sidecar IMAGE.xmp
exif    GPS IFD                               JPEG: GPS IFD (pyexiv2, else the project's
                                              writer, :mod:`.infile`); others: none
======  ====================================  ===========================================

A GeoTIFF is edited by :mod:`.infile` alone (one rewrite of IFD0, no stale XMP packet left);
the GDAL domain, the XMP packet and the GPS IFD go in together.

Without a CRS (frame ``cartesian``) only the GDAL domain and the Resect XMP namespace are
written: no EXIF GPS and no ``Camera:`` namespace, which need geographic coordinates and a
local East-North-Up attitude.  Vendor tags a known reader prefers (DJI's) are updated to the
solved values, their originals kept (:mod:`.vendor`); the summary lists every changed tag.

Nothing is lost: the image is modified only as a private copy beside it, then checked —
decoded pixels identical, JPEG/PNG codestream identical, other APP segments (ICC, JFIF, IPTC),
EXIF tags, XMP namespaces, GDAL domains and georeferencing unchanged — and the original must
not have changed on disk meanwhile; only then are the image and its sidecars replaced together
(:mod:`.transaction`), and read back once more (any mismatch puts the originals back).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import struct
from typing import Iterable, Optional

from ..errors import ResectError
from ..i18n import N_
from . import edits as edits_mod
from . import exif as exif_mod
from . import fields, gdal_domain, geoid, infile, tiff, xmp
from .image import (
    codestream_hash,
    decoded_hash,
    domains,
    file_state,
    gdal,
    gdal_exceptions,
    georeferencing,
    inspect,
    verify_decodes,
)
from .orientation import ExteriorOrientation, from_report
from .transaction import Transaction, temp_beside

PARTS = ("gdal", "xmp", "exif")
# EXIF entries a write may legitimately change (GPS ones, pointers and offsets exiv2/libtiff move)
_EXIF_VOLATILE = ("Exif.GPSInfo.", "Exif.Image.GPSTag", "Exif.Image.ExifTag", "Exif.Image.XMLPacket",
                  "Exif.Image.StripOffsets", "Exif.Image.TileOffsets", "Exif.Image.0xa480",
                  "Exif.Thumbnail.JPEGInterchangeFormat", "Exif.Image.StripByteCounts",
                  "Exif.Image.TileByteCounts")


def pyexiv2_module():
    """pyexiv2, or None when it is not installed (a stock QGIS)."""
    try:
        import pyexiv2
    except ImportError:
        return None
    try:
        pyexiv2.set_log_level(3)
    except Exception:  # noqa: BLE001 - older pyexiv2
        pass
    for uri, prefix in ((xmp.RESECT_NS, xmp.RESECT_PREFIX), (xmp.CAMERA_NS, xmp.CAMERA_PREFIX),
                        (xmp.DJI_NS, "drone-dji")):
        try:
            pyexiv2.registerNs(uri, prefix)
        except Exception:  # noqa: BLE001 - already registered
            pass
    return pyexiv2


def parse_only(only) -> tuple:
    if only is None:
        return PARTS
    if isinstance(only, str):
        only = [p for p in only.split(",")]
    parts = tuple(p.strip().lower() for p in only if p.strip())
    bad = [p for p in parts if p not in PARTS]
    if bad or not parts:
        raise ResectError(N_("--only: unknown part {part!r} (use gdal, xmp, exif)").format(
                              part=bad[0] if bad else ""),
                          field="only")
    return tuple(p for p in PARTS if p in parts)


def _check_writable(path):
    """Refuse read-only files and folders, even for root (who could rename over them)."""
    folder = os.path.dirname(os.path.abspath(path)) or "."
    st = os.stat(path)
    if not os.access(path, os.W_OK) or not st.st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH):
        raise ResectError(N_("{path}: the file is read-only; nothing was changed").format(path=path),
                          path=path)
    fst = os.stat(folder)
    if not os.access(folder, os.W_OK) or not fst.st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH):
        raise ResectError(N_("{path}: its folder is read-only (the new file is written beside it and "
                             "renamed); nothing was changed").format(path=path), path=path)


def _check_size(eo: ExteriorOrientation, info, source):
    w, h = eo.camera.get("width"), eo.camera.get("height")
    if w is None or h is None:
        return
    if (w, h) != (info.width, info.height):
        raise ResectError(N_("{source}: the report's camera is {w}×{h} px but {path} is {width}×{height} "
                             "px (a different or resized image?); nothing was changed").format(
                              source=source, w=w, h=h, path=info.path, width=info.width, height=info.height),
                          field="camera.width")


def _read_text(path) -> Optional[str]:
    try:
        with open(path, encoding="utf-8") as fh:
            return fh.read()
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError) as exc:
        raise ResectError(N_("{path}: cannot read ({exc}); nothing was changed").format(path=path, exc=exc),
                          path=path) from None


def _state(path):
    return file_state(path) if os.path.exists(path) else None


def _jpeg_app_hash(path) -> Optional[str]:
    """Hash of the JPEG's APPn/COM segments other than APP1 (EXIF, XMP): JFIF, ICC, IPTC, MPF…"""
    with open(path, "rb") as fh:
        data = fh.read()
    h = hashlib.sha256()
    i = 2
    while i + 4 <= len(data) and data[i] == 0xFF:
        marker = data[i + 1]
        if marker == 0xDA:
            break
        if marker == 0xFF:
            i += 1
            continue
        (length,) = struct.unpack(">H", data[i + 2:i + 4])
        if (0xE0 <= marker <= 0xEF and marker != 0xE1) or marker == 0xFE:
            h.update(data[i:i + 2 + length])
        i += 2 + length
    return h.hexdigest()


def _exiv2_image(pyexiv2, path, source=None):
    """``pyexiv2.Image(path)``, or a ResectError with exiv2's reason (it parses the XMP on opening:
    a packet it cannot read is "XMP Toolkit error 201")."""
    try:
        return pyexiv2.Image(os.fspath(path))
    except Exception as exc:  # noqa: BLE001 - exiv2 raises RuntimeError with its own text
        what = " ".join(str(exc).split()) or type(exc).__name__
        raise ResectError(N_("{source}: exiv2 cannot read the image's metadata ({what}); nothing "
                             "was changed").format(source=source or path, what=what),
                          path=os.fspath(source or path)) from None


def _exif_stable(pyexiv2, path, source=None) -> dict:
    img = _exiv2_image(pyexiv2, path, source)
    try:
        data = img.read_exif()
        icc = img.read_icc() if hasattr(img, "read_icc") else b""
    finally:
        img.close()
    kept = {k: v for k, v in data.items() if not k.startswith(_EXIF_VOLATILE)}
    return {"exif": kept, "icc": hashlib.sha256(icc or b"").hexdigest()}


def _other_xmp(packet) -> dict:
    ns = xmp.parse(packet)
    ns.pop(xmp.RESECT_NS, None)
    cam = ns.get(xmp.CAMERA_NS)
    if cam is not None:
        ns[xmp.CAMERA_NS] = {k: v for k, v in cam.items() if k not in xmp.CAMERA_OWNED}
        if not ns[xmp.CAMERA_NS]:
            del ns[xmp.CAMERA_NS]
    return ns


def _fingerprint(path, info, pyexiv2, with_exif, pixels=None):
    """Everything that must be the same before and after (besides what Resect writes).

    ``pixels``: :func:`.image.decoded_hash` of ``path`` when already known.
    """
    with gdal_domain.pam_disabled() as g:
        ds = g.Open(os.fspath(path))
        try:
            geo = georeferencing(ds)
            doms = domains(ds, skip=(fields.DOMAIN, "xml:XMP"))
            for d in ("", "EXIF"):
                if d in doms:
                    # GPS tags and PNG's XMP text chunk are what Resect writes
                    doms[d] = {k: v for k, v in doms[d].items()
                               if not k.startswith(("EXIF_GPS", "XML_com.adobe.xmp"))}
                    if not doms[d]:
                        del doms[d]
        finally:
            ds = None
    fp = {"pixels": pixels or decoded_hash(path), "codestream": codestream_hash(path, info.kind),
          "georef": geo, "domains": doms}
    if info.kind == "jpeg":
        fp["app"] = _jpeg_app_hash(path)
    if info.kind == "jpeg" and pyexiv2 is not None:
        if with_exif:  # exiv2 rebuilds the EXIF block: compare what it reads
            fp.update(_exif_stable(pyexiv2, path, info.path))
    elif info.kind in ("jpeg", "tiff"):
        fp["exif"] = _exif_stable_pure(path)
    return fp


# IFD0 tags a GeoTIFF edit rewrites (the GPS pointer, XMP, GDAL_METADATA)
_IFD0_VOLATILE = (tiff.GPS_IFD, tiff.XMP_TAG, tiff.GDAL_METADATA)


def _exif_stable_pure(path) -> dict:
    """IFD0, the EXIF IFD and the GPS tags Resect does not own, as raw bytes (no exiv2 needed)."""
    tags = exif_mod.file_tags(path)
    if tags is None:
        return {}
    owned = {t for t, _ in exif_mod.GPS_TAGS.values()}
    out = {"ifd0": {t: (e.type, e.raw) for t, e in tags["ifd0"].items() if t not in _IFD0_VOLATILE},
           "exif": {t: (e.type, e.raw) for t, e in tags["exif"].items()},
           "gps": {t: (e.type, e.raw) for t, e in tags["gps"].items() if t not in owned}}
    # a JPEG without EXIF gets a block holding only the GPS IFD: no other tag has changed
    return {k: v for k, v in out.items() if v}


def _diff(a: dict, b: dict) -> Optional[str]:
    names = {"pixels": "the decoded pixels", "codestream": "the compressed image data", "georef":
             "the georeferencing", "domains": "other GDAL metadata",
             "app": "other JPEG segments (ICC, JFIF…)",
             "exif": "other EXIF tags", "icc": "the ICC profile"}
    for key in a:
        if a[key] != b.get(key):
            return names.get(key, key)
    return None


class _Plan:
    def __init__(self, info, parts, pyexiv2, eo):
        k = info.kind
        self.gdal_in_file = "gdal" in parts and info.in_file_gdal
        self.gdal_sidecar = "gdal" in parts and not info.in_file_gdal
        xmp_in_file = (k == "tiff" and not info.cog) or k == "jpeg" or (k == "png" and pyexiv2 is not None)
        self.xmp_in_file = "xmp" in parts and xmp_in_file
        self.xmp_sidecar = "xmp" in parts and not xmp_in_file
        exif_possible = k in ("jpeg", "tiff") and not info.cog and not info.bigtiff
        self.exif = "exif" in parts and exif_possible and eo.has_crs and eo.wgs84 is not None
        self.exif_why = None
        if "exif" in parts and not self.exif:
            if not eo.has_crs:
                self.exif_why = N_("no CRS in the report (frame cartesian): no geographic position")
            elif eo.wgs84 is None:
                self.exif_why = N_("the report has no position_wgs84")
            elif k not in ("jpeg", "tiff"):
                self.exif_why = N_("EXIF GPS is written only into JPEG and TIFF ({driver} image)").format(
                                    driver=info.driver)
            elif info.cog:
                self.exif_why = N_("a Cloud Optimized GeoTIFF (rewriting its tags would break the layout)")
            else:
                self.exif_why = (N_("a BigTIFF (exiv2 and exifread, the EXIF readers of most programs, "
                                    "OpenDroneMap and OpenSfM among them, do not read BigTIFF)"))
        self.modify_image = self.gdal_in_file or self.xmp_in_file or self.exif


def write_metadata(image, report, backup: bool = False, only: Optional[Iterable[str]] = None) -> dict:
    """Write ``report`` (dict or JSON path) into ``image``; return what was written where.

    ``only``: a subset of ("gdal", "xmp", "exif") or "gdal,xmp".  ``backup``: keep the original as
    IMAGE.orig (once: an existing IMAGE.orig is never overwritten).  Raises ResectError (nothing
    changed) on bad input or any failure, a full disk or a vanished folder included.

    The summary: ``written`` [{part, path, where, namespaces?}], ``skipped`` [{part, why}],
    ``notes`` [text], ``changed`` [{tag, old, new}] (every tag whose value changed, None =
    absent), ``backup`` (path or None), ``frame``, ``pyexiv2`` (bool), ``geoid`` (the model
    of the sea-level heights, or None without its grid).
    """
    image = os.fspath(image)
    try:
        with gdal_exceptions():
            return _write_metadata(image, report, backup, only)
    except OSError as exc:
        what = exc.strerror or str(exc)
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        raise ResectError(N_("{image}: cannot write the metadata: {what}{where}; nothing was changed").format(
                              image=image, what=what, where=where),
                          path=image) from None


def _write_metadata(image, report, backup, only) -> dict:
    link = None
    if os.path.islink(image):  # replace the file the link points to, not the link
        link, image = image, os.path.realpath(image)
    parts = parse_only(only)
    source = report if isinstance(report, dict) else os.fspath(report)
    eo = from_report(report, source=None if isinstance(report, dict) else str(source))
    src_name = "report" if isinstance(report, dict) else str(source)
    info = inspect(image)
    _check_size(eo, info, src_name)
    _check_writable(image)
    pyexiv2 = pyexiv2_module()
    plan = _Plan(info, parts, pyexiv2, eo)
    height = geoid.egm96(*eo.wgs84) if eo.has_crs and eo.wgs84 is not None else None
    items = fields.encode(eo, height=height)
    props, remove = xmp.resect_changes(eo, items, height)
    aux_path = gdal_domain.pam_path(image)
    xmp_path = image + ".xmp"
    before = {p: _state(p) for p in (image, aux_path, xmp_path)}
    pixels = verify_decodes(image, info.kind)  # a truncated or damaged image gets nothing

    summary = {"image": image, "written": [], "skipped": [], "notes": [], "changed": [], "backup": None,
               "frame": eo.frame, "pyexiv2": pyexiv2 is not None,
               "geoid": None if height is None else height[2]}
    if link is not None:
        summary["notes"].append(N_("{link} is a symbolic link: wrote {image} and its sidecars").format(
                                    link=link, image=image))
    if not eo.has_crs:
        summary["notes"].append(N_("no CRS (frame cartesian): only the GDAL domain and the Resect XMP "
                                   "namespace are written (no EXIF GPS, no Camera: namespace)"))
    if eo.has_crs and eo.R_enu is None:
        summary["notes"].append(N_("the report has no attitude.enu: Camera: Yaw/Pitch/Roll not written"))
    if eo.pix4d_locked():
        summary["notes"].append(N_("pitch within 0.1° of ±90° (a horizontal view): Pix4D yaw and roll "
                                   "trade off; roll set to 0"))

    txn = Transaction()
    work = None
    try:
        # 1. the image itself, as a private copy ------------------------------------------------
        if plan.modify_image:
            # the present metadata first: an unreadable XMP packet is refused by the project's own
            # parser, with its cause, before exiv2 would stop at it with an XMP Toolkit error
            state = infile.in_file_state(image, info.kind)
            if info.kind == "png":
                state["packet"] = gdal_domain.read_xmp_in_file(image)
            ed = edits_mod.compose(state, eo, props, remove, height, plan.xmp_in_file, plan.exif,
                                   info.kind, image)
            work = txn.copy_of(image)
            reference = _fingerprint(image, info, pyexiv2, plan.exif, pixels=pixels)
            packet, file_props = ed.packet, ed.props
            if info.kind == "tiff":
                md = None
                if plan.gdal_in_file or ed.gdal_gps:
                    md = infile.tiff_md(state["gdal_md"], items if plan.gdal_in_file else None, ed.gdal_gps,
                                        image)
                kept = infile.edit_tiff(work, md, packet, ed.gps if plan.exif else None)
                if kept:
                    summary["notes"].append(N_("another XMP packet is inside the data of a tag at byte "
                                               "{kept} (left as it is; readers that take the first packet "
                                               "may read it)").format(kept=kept[0]))
            elif info.kind == "jpeg":
                # the XMP segment always by the project's writer, after exiv2's EXIF write: exiv2
                # re-serialises a packet (simple element-form properties become attributes, which
                # OpenDroneMap then no longer finds, e.g. MicaSense's DLS:Yaw)
                if plan.exif and pyexiv2 is not None:
                    _exiv2_edit(pyexiv2, work, ed.gps, None, image)
                infile.edit_jpeg(work, packet, ed.gps if plan.exif and pyexiv2 is None else None)
            elif packet is not None:
                _exiv2_edit(pyexiv2, work, None, packet, image)
            changed = _diff(reference, _fingerprint(work, info, pyexiv2, plan.exif))
            if changed:
                raise ResectError(N_("{image}: writing the metadata would change {changed}; nothing was "
                                     "changed").format(image=image, changed=changed),
                                  path=image)
            _verify_work(work, info, plan, items, packet, file_props, pyexiv2, ed.gps)
            txn.stage_file(image, work)
            work = None
            where = os.path.basename(image)
            if plan.gdal_in_file:
                summary["written"].append({"part": "gdal", "path": image,
                                           "where": N_("{file} (GeoTIFF GDAL_METADATA tag)").format(
                                               file=where)})
            if plan.xmp_in_file:
                summary["written"].append({"part": "xmp", "path": image,
                                           "where": N_("{file} (in the file)").format(file=where),
                                           "namespaces": [p for p, _ in file_props.values()]})
            if plan.exif:
                summary["written"].append({"part": "exif", "path": image,
                                           "where": N_("{file} (EXIF GPS IFD)").format(file=where)})
            summary["notes"].extend(ed.notes)
            summary["changed"] = [{"tag": c.key, "old": c.old, "new": c.new} for c in ed.changed]
        # 2. the sidecars ----------------------------------------------------------------------
        aux_old = _read_text(aux_path)
        if plan.gdal_sidecar:
            txn.stage_bytes(aux_path, gdal_domain.pam_with_domain(aux_old, items, aux_path).encode("utf-8"))
            summary["written"].append({"part": "gdal", "path": aux_path,
                                       "where": N_("{file} (PAM sidecar)").format(
                                           file=os.path.basename(aux_path))})
        elif plan.gdal_in_file and gdal_domain.pam_domain(aux_old) is not None:
            _stage_text(txn, aux_path, gdal_domain.pam_with_domain(aux_old, None, aux_path))
            summary["notes"].append(N_("removed an earlier {domain} domain from {path}").format(
                                        domain=fields.DOMAIN, path=aux_path))
        xmp_old = _read_text(xmp_path)
        if plan.xmp_sidecar:
            side_props, clash = xmp.without_conflicts(xmp_old, props, source=xmp_path)
            summary["notes"].extend(clash)
            txn.stage_bytes(xmp_path, xmp.merge(xmp_old, side_props, remove, source=xmp_path).encode("utf-8"))
            why = (N_("pyexiv2 is not installed") if info.kind == "png" and pyexiv2 is None else
                   N_("GDAL/exiv2 cannot write XMP into this {driver} image without rewriting it").format(
                       driver=info.driver))
            summary["written"].append({"part": "xmp", "path": xmp_path,
                                       "where": N_("{file} (XMP sidecar: {why})").format(
                                           file=os.path.basename(xmp_path), why=why),
                                       "namespaces": [p for p, _ in side_props.values()]})
        elif plan.xmp_in_file and xmp_old is not None and xmp.RESECT_NS in xmp.parse(xmp_old):
            _stage_text(txn, xmp_path, xmp.strip(xmp_old, remove, source=xmp_path))
            summary["notes"].append(N_("removed earlier Resect values from {path}").format(
                                        path=xmp_path))
        if plan.exif_why:
            summary["skipped"].append({"part": "exif", "why": plan.exif_why})
        if not txn.targets:
            raise ResectError(N_("{image}: nothing to write for --only {values}").format(
                                  image=image, values=','.join(parts)), field="only")
        for side in txn.targets:
            if side != image and os.path.exists(side) and (not os.access(side, os.W_OK)
                                                           or not os.stat(side).st_mode & 0o222):
                raise ResectError(N_("{side}: the sidecar is read-only; nothing was changed").format(
                                      side=side), path=side)
        # 3. nobody changed the files meanwhile -------------------------------------------------
        for path, state in before.items():
            if _state(path) != state:
                raise ResectError(N_("{path}: the file changed on disk during the write; nothing was "
                                     "changed").format(path=path),
                                  path=path)
        # 4. backup, commit, read back -----------------------------------------------------------
        created_backup = _backup(image) if backup else None
        summary["backup"] = image + ".orig" if backup else None
        try:
            txn.commit()  # puts the originals back itself when a rename fails
            try:
                _verify_final(image, plan, items, eo)
            except BaseException:
                txn.rollback()
                raise
        except BaseException:
            if created_backup and os.path.exists(created_backup):
                os.unlink(created_backup)  # nothing changed: no backup of it either
            raise
        txn.finish()
    finally:
        if work is not None and os.path.exists(work):
            os.unlink(work)
        txn.discard()
    return summary


def _stage_text(txn, path, text):
    if text is None:
        txn.stage_delete(path)
    else:
        txn.stage_bytes(path, text.encode("utf-8"))


def _backup(image) -> Optional[str]:
    """IMAGE.orig, once: returns its path when created now, None when it already existed."""
    target = image + ".orig"
    if os.path.exists(target):
        return None
    tmp = temp_beside(target)
    try:
        shutil.copyfile(image, tmp)
        shutil.copystat(image, tmp)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return target


def _exiv2_edit(pyexiv2, path, gps, packet, source=None):
    """GPS tags ({key: text | None}) and the raw XMP packet through exiv2 (JPEG, PNG)."""
    img = _exiv2_image(pyexiv2, path, source)
    try:
        if gps:
            present = img.read_exif()
            # None deletes; only delete what is there (exiv2 complains otherwise)
            img.modify_exif({k: v for k, v in gps.items() if v is not None or k in present})
        if packet is not None:
            img.modify_raw_xmp(packet)
    except ResectError:
        raise
    except Exception as exc:  # noqa: BLE001 - exiv2 raises RuntimeError with its own text
        raise ResectError(N_("{source}: exiv2 could not write the metadata ({exc}); nothing was "
                             "changed").format(source=source or path, exc=exc),
                          path=str(source or path)) from None
    finally:
        img.close()


def _verify_work(work, info, plan, items, packet, file_props, pyexiv2, gps):
    """The private copy holds exactly what was meant (before it replaces the original)."""
    if plan.gdal_in_file:
        got = gdal_domain.read_domain(work, pam=False)
        if got != dict(items):
            raise ResectError(N_("{path}: the GDAL domain did not read back identically; nothing was "
                                 "changed").format(path=info.path),
                              path=info.path)
    if plan.xmp_in_file:
        written = gdal_domain.read_xmp_in_file(work)
        got = xmp.resect_items(xmp.parse(written))
        if got != dict(items):
            raise ResectError(N_("{path}: the XMP did not read back identically; nothing was changed").format(
                                  path=info.path),
                              path=info.path)
        # what Resect writes, as attributes of the first rdf:Description of the file's first packet:
        # OpenSfM/OpenDroneMap read literal prefixes there (element-form properties of others stay)
        first = infile.first_packet(work)
        literal = xmp.opensfm_attributes(first)
        missing = [f"{prefix}:{k}" for prefix, values in file_props.values() for k, v in values.items()
                   if literal.get(f"{prefix}:{k}") != v]
        if missing:
            raise ResectError(N_("{path}: {missing} did not land as an attribute of the first "
                                 "rdf:Description of the file's first XMP packet; nothing was "
                                 "changed").format(path=info.path, missing=missing[0]),
                              path=info.path)
    if plan.exif:
        if pyexiv2 is not None and info.kind == "jpeg":
            img = _exiv2_image(pyexiv2, work, info.path)
            try:
                have = img.read_exif()
            finally:
                img.close()
        else:
            have = exif_mod.gps_text(exif_mod.file_tags(work))
        bad = [k for k, v in gps.items() if (v is not None and have.get(k) != v)
               or (v is None and k in have)]
        if bad:
            raise ResectError(N_("{path}: EXIF {bad} did not read back; nothing was changed").format(
                                  path=info.path, bad=bad[0]),
                              path=info.path)


def _verify_final(image, plan, items, eo):
    """Read the replaced files back the way any GDAL user would."""
    if plan.gdal_in_file or plan.gdal_sidecar:
        got = gdal_domain.read_domain(image, pam=True)
        if got != dict(items):
            hint = ""
            pam = (gdal().GetConfigOption("GDAL_PAM_ENABLED") or "YES").upper()
            if plan.gdal_sidecar and pam in ("NO", "OFF", "FALSE"):
                hint = N_(" (GDAL_PAM_ENABLED=NO hides the sidecar)")
            raise ResectError(N_("{image}: GDAL does not read the {domain} domain back{hint}; the "
                                 "originals were put back").format(
                                  image=image, domain=fields.DOMAIN, hint=hint), path=image)
    if plan.xmp_sidecar:
        with open(image + ".xmp", encoding="utf-8") as fh:
            got = xmp.resect_items(xmp.parse(fh.read()))
        if got != dict(items):
            raise ResectError(N_("{image}.xmp: the XMP sidecar did not read back; the originals were put "
                                 "back").format(image=image),
                              path=image)
