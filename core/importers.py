"""Importers for other photogrammetry packages' text files: PhotoModeler and DBAT.

Each reader returns plain frozen dataclasses; :meth:`PhotoModelerProject.control_points` and
:func:`dbat_control_points` turn them into one image's :class:`~.control.ControlPoints` (pixels),
and the cameras come as :class:`~.camera.Camera` plus the camera JSON they were built from
(README, section Input files; the principal point kept exactly as the source states it, from
the top-left corner with y down: ``"principal_point_origin": "top-left-y-down"``).

Pixel conventions: both packages give marks as (column to the right, row downwards) measured
continuously from the top-left corner of the image, which is Resect's pixel convention, so
marks are copied without a shift (checked by reprojection on the DBAT data sets: RMS 0.57 px
for PhotoModeler's calibration project with its own stations).

* PhotoModeler text export (``camcal-pmexport.txt``): line 2 ``tolerance n width height``
  (pixels); line 4 ``f xp yp format_w format_h K1 K2 K3 P1 P2`` (mm; the principal point from
  the top-left, y down; Brown's correction of measured coordinates, Resect's own form); then
  per image ``n name``, ``n X Y Z a4 a5 a6`` (the station; κ = a4, φ = a5, ω = a6 degrees,
  ``opk``, camera to world), their standard deviations and two lines repeating the camera;
  then 3-D points ``id X Y Z σX σY σZ`` and marks ``image id col row σcol σrow``.  What follows
  the marks (PhotoModeler's own index tables) is not read.
* DBAT: ``markpts`` ``id, image, x, y`` (pixels); control ``id, label, X, Y, Z[, σX, σY, σZ]``
  (the label and the σ columns optional); the project XML's ``<camera>`` (``cc`` the camera
  constant, ``pp`` from the top-left with y down, ``sensor``, ``image``, ``K``, ``P``) and its
  ``<check_pts>`` filter naming the check points.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Dict, Iterable, Optional, Sequence, Tuple, Union

import numpy as np

from .camera import Camera
from .control import CHECK, CONTROL, UNUSED, ControlPoints
from .errors import ResectError
from .i18n import N_
from .rotation import matrix_from_angles
from .textfile import read_text

# what to do with the targets that are not in a fixed-control file
OTHERS = (CONTROL, CHECK, UNUSED, "drop")


# ------------------------------------------------------------------------ shared pieces
@dataclass(frozen=True)
class GroundPoints:
    """Surveyed or adjusted 3-D points: ids, optional labels, XYZ (n, 3), σ (n, 3) or None (m)."""

    ids: Tuple[str, ...]
    xyz: np.ndarray
    sigma: Optional[np.ndarray] = None
    labels: Tuple[str, ...] = ()

    def index(self) -> Dict[str, int]:
        return {pid: k for k, pid in enumerate(self.ids)}


@dataclass(frozen=True)
class ImageMarks:
    """Image measurements of several images: image key, point id, (col, row) px, σ px or None."""

    images: Tuple[str, ...]
    ids: Tuple[str, ...]
    colrow: np.ndarray
    sigma: Optional[np.ndarray] = None

    def image_keys(self) -> Tuple[str, ...]:
        """The images in the order they first appear."""
        return tuple(dict.fromkeys(self.images))


def _control_points(marks: ImageMarks, image: str, ground: GroundPoints, roles_by_id, source: str,
                    default_role: Optional[str], ground_sigma: bool, image_sigma=None) -> ControlPoints:
    """The marks of one image joined with their ground points; marks without one are skipped."""
    gidx = ground.index()
    rows = [k for k, (im, pid) in enumerate(zip(marks.images, marks.ids))
            if im == image and pid in gidx]
    if not any(im == image for im in marks.images):
        known = ", ".join(marks.image_keys())
        raise ResectError(N_("{source}: no marks for image {image!r} (images: {known})").format(
                              source=source, image=image, known=known), path=source)
    ids, keep = [], []
    roles = []
    for k in rows:
        pid = marks.ids[k]
        role = roles_by_id.get(pid, default_role)
        if role is None or role == "drop":
            continue
        if pid in ids:
            raise ResectError(N_("{source}: point {pid} is marked twice in image {image}").format(
                                  source=source, pid=pid, image=image),
                              point=pid, path=source)
        ids.append(pid)
        keep.append(k)
        roles.append(role)
    if not ids:
        raise ResectError(N_("{source}: image {image} has no marks on known ground points").format(
                              source=source, image=image), path=source)
    g = np.array([gidx[p] for p in ids], dtype=int)
    if image_sigma is not None:
        isig = np.broadcast_to(np.asarray(image_sigma, dtype=float), (len(ids), 2))
    else:
        isig = None if marks.sigma is None else marks.sigma[keep]
    gsig = None if (not ground_sigma or ground.sigma is None) else ground.sigma[g]
    return ControlPoints(ids=ids, image=marks.colrow[keep], ground=ground.xyz[g], unit="px",
                         image_sigma=isig, ground_sigma=gsig, roles=roles)


def _read_lines(path, what: str):
    return read_text(path, what).splitlines()


def _floats(tokens, source, lineno, names):
    try:
        values = [float(t) for t in tokens]
    except ValueError:
        bad = next(t for t in tokens if not _is_number(t))
        raise ResectError(N_("{source}, line {lineno}: {bad!r} is not a number (expected {values})").format(
                              source=source, lineno=lineno, bad=bad, values=', '.join(names)),
                          path=source) from None
    for v, name in zip(values, names):
        if not math.isfinite(v):
            raise ResectError(N_("{source}, line {lineno}: {name} is not finite").format(
                                  source=source, lineno=lineno, name=name), path=source, field=name)
    return values


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _id(token: str) -> str:
    """Point ids as text; '1001' and '1001.0' are the same point."""
    t = token.strip()
    if _is_number(t) and float(t).is_integer() and "e" not in t.lower():
        return str(int(float(t)))
    return t


# ------------------------------------------------------------------------ PhotoModeler
@dataclass(frozen=True)
class Station:
    """A camera station of an exported project: centre, ``opk`` angles (deg), their σ."""

    index: int
    name: str
    position: np.ndarray
    angles: np.ndarray  # (omega, phi, kappa) degrees, opk, camera to world
    position_std: Optional[np.ndarray] = None
    angles_std: Optional[np.ndarray] = None

    @property
    def rotation(self) -> np.ndarray:
        """R (README, section Conventions): image vectors → ground directions."""
        return matrix_from_angles(np.radians(self.angles), "opk")

    @property
    def stem(self) -> str:
        """The image's file name without folder and extension (a safe output name)."""
        return os.path.splitext(os.path.basename(self.name.replace("\\", "/")))[0]


@dataclass(frozen=True)
class PhotoModelerProject:
    """A PhotoModeler text export: one camera, the stations, 3-D points and image marks."""

    camera: Camera
    camera_json: dict
    stations: Tuple[Station, ...]
    points: GroundPoints
    marks: ImageMarks
    source: str = "PhotoModeler export"

    def station(self, image: Union[int, str]) -> Station:
        """A station by index (0-based, as in the file), full name, file name or stem."""
        key = str(image).strip()
        for st in self.stations:
            if key in (str(st.index), st.name, os.path.basename(st.name), st.stem):
                return st
        names = ", ".join(st.stem for st in self.stations)
        raise ResectError(N_("{source}: no image {image!r} (images: {names})").format(
                              source=self.source, image=image, names=names), path=self.source)

    def control_points(self, image: Union[int, str], fixed: Optional[GroundPoints] = None,
                       others: str = CONTROL, ground_sigma: bool = True) -> ControlPoints:
        """One image's marks as control points (pixels).

        ``fixed``: the project's fixed control (e.g. DBAT's ``camcal-fixed.txt``); those points
        take the fixed coordinates (σ 0) and are control, the other targets get the role
        ``others`` (control, check, unused, or ``drop`` to leave them out).  Without ``fixed``
        every target is control with PhotoModeler's adjusted coordinates and their σ.
        """
        if others not in OTHERS:
            raise ResectError(N_("others: unknown role {others!r} (use {values})").format(
                                  others=others, values=', '.join(OTHERS)),
                              field="others")
        st = self.station(image)
        ground, roles = self.points, {}
        if fixed is not None:
            ground = _override(self.points, fixed)
            roles = {pid: CONTROL for pid in fixed.ids}
        default = others if fixed is not None else CONTROL
        return _control_points(self.marks, str(st.index), ground, roles, self.source, default,
                               ground_sigma)


def _override(points: GroundPoints, fixed: GroundPoints) -> GroundPoints:
    """The adjusted points with the fixed ones' coordinates (σ 0) put in or added."""
    ids = list(points.ids)
    xyz = points.xyz.copy()
    sig = points.sigma.copy() if points.sigma is not None else np.zeros_like(xyz)
    idx = points.index()
    for k, pid in enumerate(fixed.ids):
        if pid in idx:
            xyz[idx[pid]] = fixed.xyz[k]
            sig[idx[pid]] = 0.0 if fixed.sigma is None else fixed.sigma[k]
        else:
            ids.append(pid)
            xyz = np.vstack([xyz, fixed.xyz[k]])
            sig = np.vstack([sig, np.zeros(3) if fixed.sigma is None else fixed.sigma[k]])
    return GroundPoints(ids=tuple(ids), xyz=xyz, sigma=sig)


def read_photomodeler(path) -> PhotoModelerProject:
    """Read a PhotoModeler text export (see the module docstring for the layout)."""
    source = str(path)
    lines = _read_lines(path, "PhotoModeler export")
    content = [(k + 1, ln.split()) for k, ln in enumerate(lines)]
    nonblank = [(n, t) for n, t in content if t]
    if len(nonblank) < 5:
        raise ResectError(N_("{source}: too short for a PhotoModeler export (header and camera "
                             "lines)").format(source=source),
                          path=source)
    ln2, head = nonblank[1]
    if len(head) < 4:
        raise ResectError(N_("{source}, line {ln2}: expected 'tolerance images width height'").format(
                              source=source, ln2=ln2),
                          path=source)
    if not all(_is_number(t) for t in head[:4]):
        raise ResectError(N_("{source}, line {ln2}: expected 'tolerance images width height' (is this a "
                             "PhotoModeler text export?)").format(source=source, ln2=ln2), path=source)
    width, height = _floats(head[2:4], source, ln2, ("width", "height"))
    ln4, cam = nonblank[3]
    if len(cam) < 10:
        raise ResectError(N_("{source}, line {ln4}: the camera line needs f, xp, yp, format width, format "
                             "height, K1, K2, K3, P1, P2").format(source=source, ln4=ln4), path=source)
    f, xp, yp, fw, fh, k1, k2, k3, p1, p2 = _floats(
        cam[:10], source, ln4, ("f", "xp", "yp", "format width", "format height",
                                "K1", "K2", "K3", "P1", "P2"))
    if not (width > 0 and height > 0 and float(width).is_integer() and float(height).is_integer()):
        raise ResectError(N_("{source}, line {ln2}: image width and height must be whole pixels").format(
                              source=source, ln2=ln2),
                          path=source)
    camera_json = {
        "focal_length": f, "principal_point": [xp, yp], "principal_point_origin": "top-left-y-down",
        "pixel_size": [fw / width, fh / height], "width": int(width), "height": int(height),
        "distortion": {"k1": k1, "k2": k2, "k3": k3, "p1": p1, "p2": p2},
        "name": lines[0].strip() or "PhotoModeler camera"}
    camera = Camera.from_dict(camera_json, source=source)

    stations, pts, marks = [], [], []
    body = nonblank[5:]
    i = 0
    section = "images"
    while i < len(body):
        lineno, t = body[i]
        if section == "images" and len(t) >= 2 and _is_number(t[0]) and not _is_number(t[1]):
            if i + 2 >= len(body) or len(body[i + 1][1]) != 7 or len(body[i + 2][1]) != 7:
                raise ResectError(N_("{source}, line {lineno}: image {t} needs a station line and a "
                                     "standard-deviation line of 7 numbers").format(
                                      source=source, lineno=lineno, t=t[1]), path=source)
            sl, s = body[i + 1]
            dl, d = body[i + 2]
            s = _floats(s, source, sl, ("image", "X", "Y", "Z", "a4", "a5", "a6"))
            d = _floats(d, source, dl, ("image", "σX", "σY", "σZ", "σa4", "σa5", "σa6"))
            # a4, a5, a6 are κ, φ, ω: reorder to (ω, φ, κ), the opk order
            stations.append(Station(index=int(float(t[0])), name=" ".join(t[1:]),
                                    position=np.array(s[1:4]),
                                    angles=np.array([s[6], s[5], s[4]]),
                                    position_std=np.array(d[1:4]),
                                    angles_std=np.array([d[6], d[5], d[4]])))
            i += 3
            continue
        if section == "images" and len(t) == 11:  # the camera repeated inside an image block
            i += 1
            continue
        if section in ("images", "points") and len(t) == 7:
            section = "points"
            v = _floats(t[1:], source, lineno, ("X", "Y", "Z", "σX", "σY", "σZ"))
            pts.append((_id(t[0]), v))
        elif section in ("points", "marks") and len(t) == 6:
            section = "marks"
            v = _floats(t[2:], source, lineno, ("col", "row", "σcol", "σrow"))
            marks.append((_id(t[0]), _id(t[1]), v))
        elif section == "marks":
            break  # PhotoModeler's index tables follow the marks: not needed here
        else:
            raise ResectError(N_("{source}, line {lineno}: unexpected line of {n_t} fields in the "
                                 "{section} section").format(
                                  source=source, lineno=lineno, n_t=len(t), section=section), path=source)
        i += 1
    if not stations:
        raise ResectError(N_("{source}: no image blocks ('n name' then the station)").format(source=source),
                          path=source)
    if not pts or not marks:
        template = N_("{source}: no 3-D points") if not pts else N_("{source}: no image marks")
        raise ResectError(template.format(source=source), path=source)
    ids = [p for p, _ in pts]
    if len(set(ids)) != len(ids):
        dup = next(p for p in ids if ids.count(p) > 1)
        raise ResectError(N_("{source}: 3-D point {dup} is listed twice").format(source=source, dup=dup),
                          point=dup, path=source)
    arr = np.array([v for _, v in pts])
    points = GroundPoints(ids=tuple(ids), xyz=arr[:, :3], sigma=arr[:, 3:])
    marr = np.array([v for _, _, v in marks])
    im = ImageMarks(images=tuple(m[0] for m in marks), ids=tuple(m[1] for m in marks),
                    colrow=marr[:, :2], sigma=marr[:, 2:])
    known = {str(st.index) for st in stations}
    stray = [m for m in im.image_keys() if m not in known]
    if stray:
        raise ResectError(N_("{source}: marks refer to image {stray}, which has no station block").format(
                              source=source, stray=stray[0]),
                          path=source)
    return PhotoModelerProject(camera=camera, camera_json=camera_json, stations=tuple(stations),
                               points=points, marks=im, source=source)


# ------------------------------------------------------------------------ DBAT
def _split(line: str):
    return [t.strip() for t in line.replace(",", " ").split()]


def read_dbat_markpts(path, image_sigma: Optional[float] = None) -> ImageMarks:
    """DBAT image measurements ``id, image, x, y`` (pixels, x right, y down; ``#`` comments)."""
    source = str(path)
    images, ids, xy = [], [], []
    for lineno, line in enumerate(_read_lines(path, "DBAT image measurements"), 1):
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        t = _split(body)
        if len(t) < 4:
            raise ResectError(N_("{source}, line {lineno}: expected 'id, image, x, y'").format(
                                  source=source, lineno=lineno), path=source)
        ids.append(_id(t[0]))
        images.append(_id(t[1]))
        xy.append(_floats(t[2:4], source, lineno, ("x", "y")))
    if not ids:
        raise ResectError(N_("{source}: no image measurements").format(source=source), path=source)
    sigma = None if image_sigma is None else np.full((len(ids), 2), float(image_sigma))
    return ImageMarks(images=tuple(images), ids=tuple(ids), colrow=np.array(xy), sigma=sigma)


def read_dbat_control(path) -> GroundPoints:
    """DBAT control points: ``id[, label], X, Y, Z[, σX, σY, σZ]`` (the label told by not being a
    number); e.g. ``sxb-control.txt`` and ``camcal-fixed.txt``."""
    source = str(path)
    ids, labels, xyz, sig = [], [], [], []
    has_sigma = None
    for lineno, line in enumerate(_read_lines(path, "DBAT control points"), 1):
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        t = _split(body)
        label = ""
        if len(t) >= 2 and not _is_number(t[1]):
            label = t[1]
            t = [t[0]] + t[2:]
        if len(t) not in (4, 7):
            raise ResectError(N_("{source}, line {lineno}: expected 'id[, label], X, Y, Z[, sX, "
                                 "sY, sZ]'").format(source=source, lineno=lineno), path=source)
        this_sigma = len(t) == 7
        if has_sigma is None:
            has_sigma = this_sigma
        elif has_sigma != this_sigma:
            raise ResectError(N_("{source}, line {lineno}: some points have σX, σY, σZ and some not").format(
                                  source=source, lineno=lineno),
                              path=source)
        pid = _id(t[0])
        if pid in ids:
            raise ResectError(N_("{source}, line {lineno}: point {pid} is listed twice").format(
                                  source=source, lineno=lineno, pid=pid), point=pid,
                              path=source)
        v = _floats(t[1:], source, lineno, ("X", "Y", "Z", "sX", "sY", "sZ"))
        ids.append(pid)
        labels.append(label)
        xyz.append(v[:3])
        if this_sigma:
            sig.append(v[3:])
    if not ids:
        raise ResectError(N_("{source}: no control points").format(source=source), path=source)
    return GroundPoints(ids=tuple(ids), xyz=np.array(xyz), sigma=np.array(sig) if has_sigma else None,
                        labels=tuple(labels))


@dataclass(frozen=True)
class DbatProject:
    """What Resect needs from a DBAT project XML: the camera and the check-point ids."""

    camera: Camera
    camera_json: dict
    check_ids: Tuple[str, ...] = ()
    image_sigma: Optional[Dict[str, float]] = None  # image-measurement file name -> σ (px)


def read_dbat_project(path) -> DbatProject:
    """The first ``<camera>`` of a DBAT project XML (e.g. ``sxb.xml``) and its check points."""
    source = str(path)
    try:
        root = ET.parse(path).getroot()
    except OSError as exc:
        raise ResectError(N_("{source}: cannot read DBAT project ({strerror})").format(
                              source=source, strerror=exc.strerror), path=source) from None
    except ET.ParseError as exc:
        raise ResectError(N_("{source}: not valid XML ({exc})").format(source=source, exc=exc),
                          path=source) from None
    cam = root.find(".//cameras/camera")
    if cam is None:
        raise ResectError(N_("{source}: no <cameras><camera> element").format(source=source), path=source)

    def numbers(tag, count, required=True):
        el = cam.find(tag)
        if el is None or not (el.text or "").strip():
            if required:
                raise ResectError(N_("{source}: camera has no <{tag}>").format(source=source, tag=tag),
                                  path=source, field=tag)
            return [0.0] * count
        t = _split(el.text)
        if len(t) != count or not all(_is_number(x) for x in t):
            raise ResectError(N_("{source}: <{tag}> must hold {count} number(s), got {strip!r}").format(
                                  source=source, tag=tag, count=count, strip=el.text.strip()),
                              path=source, field=tag)
        return [float(x) for x in t]

    unit = (cam.findtext("unit") or "mm").strip()
    if unit != "mm":
        raise ResectError(N_("{source}: camera unit {unit!r} is not supported (mm only)").format(
                              source=source, unit=unit), path=source,
                          field="unit")
    sw, sh = numbers("sensor", 2)
    width, height = numbers("image", 2)
    # cc is the calibrated camera constant; focal only the nominal value
    (cc,) = numbers("cc" if cam.find("cc") is not None else "focal", 1)
    ppx, ppy = numbers("pp", 2)
    k = numbers("K", 3, required=False)
    p = numbers("P", 2, required=False)
    (skew,) = numbers("skew", 1, required=False)
    if skew != 0:
        raise ResectError(N_("{source}: camera skew {skew} is not supported").format(
                              source=source, skew=skew), path=source, field="skew")
    model = (cam.findtext("model") or "3").strip()
    if any(k + p) and model != "3":
        raise ResectError(N_("{source}: DBAT lens distortion model {model} is not supported (Resect reads "
                             "model 3, the backward Brown form PhotoModeler uses)").format(
                              source=source, model=model), path=source,
                          field="model")
    camera_json = {
        "focal_length": cc, "principal_point": [ppx, ppy], "principal_point_origin": "top-left-y-down",
        "pixel_size": [sw / width, sh / height], "width": int(width), "height": int(height),
        "distortion": {"k1": k[0], "k2": k[1], "k3": k[2], "p1": p[0], "p2": p[1]},
        "name": (cam.findtext("name") or "DBAT camera").strip()}
    camera = Camera.from_dict(camera_json, source=source)
    check = []
    for filt in root.findall(".//check_pts/filter"):
        if (filt.text or "").strip() == "keep" and filt.get("id"):
            check += [_id(x) for x in _split(filt.get("id"))]
    sigmas = {}
    for el in root.findall(".//image_pts/file"):
        if el.get("sxy") and _is_number(el.get("sxy")) and el.text:
            sigmas[os.path.basename(el.text.strip())] = float(el.get("sxy"))
    return DbatProject(camera=camera, camera_json=camera_json, check_ids=tuple(check),
                       image_sigma=sigmas)


def dbat_control_points(marks: ImageMarks, control: GroundPoints, image: Union[int, str],
                        check_ids: Iterable[str] = (), ground_sigma: bool = True,
                        image_sigma: Optional[float] = None) -> ControlPoints:
    """One DBAT image's control points (pixels); ``check_ids`` become check points, marks of
    points not in ``control`` (tie points) are left out."""
    roles = {_id(str(c)): CHECK for c in check_ids}
    sig = None if image_sigma is None else (image_sigma, image_sigma)
    return _control_points(marks, _id(str(image)), control, roles, "DBAT image measurements",
                           CONTROL, ground_sigma, sig)


# ------------------------------------------------------------------------ reference tables
def read_reference_eo(path) -> Dict[str, Station]:
    """DBAT's ``reference_eo.csv`` (image_id, name, omega_deg, phi_deg, kappa_deg, Xc, Yc, Zc and
    their σ): image id → :class:`Station` (``opk``, camera to world)."""
    import csv

    source = str(path)
    lines = _read_lines(path, "reference orientations")
    out = {}
    for k, row in enumerate(csv.DictReader(lines), 2):
        try:
            st = Station(index=int(row["image_id"]), name=row.get("name", "") or row["image_id"],
                         position=np.array([float(row[c]) for c in ("Xc", "Yc", "Zc")]),
                         angles=np.array([float(row[c]) for c in ("omega_deg", "phi_deg", "kappa_deg")]),
                         position_std=np.array([float(row[c]) for c in ("sd_Xc", "sd_Yc", "sd_Zc")]),
                         angles_std=np.array([float(row[c]) for c in
                                              ("sd_omega_deg", "sd_phi_deg", "sd_kappa_deg")]))
        except (KeyError, TypeError, ValueError) as exc:
            raise ResectError(N_("{source}, line {k}: bad or missing column ({exc})").format(
                                  source=source, k=k, exc=exc), path=source) from None
        out[str(st.index)] = st
    return out


def write_camera_json(camera_json: dict, path) -> None:
    """Write an importer's camera JSON (as the source stated it) atomically."""
    import json

    from .atomic import write_text_atomic

    Camera.from_dict(camera_json, source=str(path))  # never write a camera Resect cannot read
    write_text_atomic(path, json.dumps(camera_json, indent=2) + "\n")


def write_stations_csv(stations: Sequence[Station], path) -> None:
    """The stations of an export as CSV (``opk`` degrees, camera to world; σ where known)."""
    import csv
    import io

    from .atomic import write_text_atomic

    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["image", "name", "X", "Y", "Z", "omega", "phi", "kappa",
                "sX", "sY", "sZ", "s_omega", "s_phi", "s_kappa"])
    for st in stations:
        std = []
        for arr in (st.position_std, st.angles_std):
            std += [""] * 3 if arr is None else [repr(float(v)) for v in arr]
        w.writerow([st.stem, st.name, *map(repr, st.position.tolist()), *map(repr, st.angles.tolist()),
                    *std])
    write_text_atomic(path, out.getvalue())
