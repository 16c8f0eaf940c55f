"""OpenDroneMap's ``gcp_list.txt``: read it into one control set per image, write it from picks.

The format (ODM's ``opendm/gcp.py``, which WebODM's GCP editor also writes)::

    <CRS>                                   first line: a PROJ string, EPSG:n or "WGS84 UTM 32N"
    geo_x geo_y geo_z im_x im_y image_name [gcp_name] [extras…]
    …                                       blank lines and lines starting with # are skipped

``geo_x geo_y`` are easting/longitude first (ODM transforms with ``always_xy``), like the
GCP CSV's X, Y.  A ``gcp_name`` starting with ``CHK-`` marks a check point (ODM's rule);
points without a name are named ``GCP-1``, ``GCP-2``, … by their ground coordinates in order of
appearance, as ODM does, so one ground point has one id in every image.  Spaces in image names
are written ``%20``.

Pixels: ODM's ``im_x im_y`` count from the centre of the top-left pixel (ODM turns them into
OpenSfM coordinates as ``(im_x + 0.5 − w/2)/max(w, h)``), while Resect's (col, row) count from
its top-left corner (README, section Conventions), so ``col = im_x + 0.5`` and ``row = im_y + 0.5``.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from typing import Dict, Mapping, Sequence, Tuple, Union

import numpy as np

from .camera import Camera
from .control import CHECK, CONTROL, ControlPoints
from .errors import ResectError
from .i18n import N_
from .textfile import read_text

CHECK_PREFIX = "CHK-"
# Resect's pixel origin is the top-left corner, ODM's the centre of the top-left pixel
PIXEL_SHIFT = 0.5
_UTM = re.compile(r"^WGS\s*84\s+UTM\s+(\d{1,2})\s*([NS])$", re.IGNORECASE)
_EPSG = re.compile(r"^EPSG:\s*(\d+)$", re.IGNORECASE)


@dataclass(frozen=True)
class GcpList:
    """A parsed ``gcp_list.txt``: its CRS line as written, that CRS as a string pyproj accepts
    (``EPSG:32632``, ``EPSG:4326`` or the PROJ string), and image name → control points (px)."""

    crs_header: str
    crs: str
    images: Dict[str, ControlPoints]

    @property
    def image_names(self):
        return tuple(self.images)


def parse_crs_header(header: str, source: str = "gcp_list.txt") -> str:
    """ODM's CRS line → a CRS string pyproj accepts.

    ``WGS84 UTM 32N`` → ``EPSG:32632`` (``…S`` → ``EPSG:327zz``); ``EPSG:n`` → ``EPSG:n``;
    a PROJ string (contains ``+proj``) is kept, without surrounding quotes.  pyproj checks it.
    """
    text = header.strip().lstrip("\ufeff").strip()
    m = _UTM.match(text)
    if m:
        zone = int(m.group(1))
        if not 1 <= zone <= 60:
            raise ResectError(N_("{source}, line 1: UTM zone {zone} is not in 1–60").format(
                                  source=source, zone=zone), path=source, field="crs")
        crs = f"EPSG:{(32600 if m.group(2).upper() == 'N' else 32700) + zone}"
    elif _EPSG.match(text):
        crs = f"EPSG:{_EPSG.match(text).group(1)}"
    elif "+proj" in text:
        crs = text.strip("'\"")
    else:
        raise ResectError(N_("{source}, line 1: {text!r} is not a CRS ODM reads (a PROJ string, EPSG:n or "
                             "'WGS84 UTM 32N')").format(source=source, text=text), path=source, field="crs")
    from pyproj import CRS
    from pyproj.exceptions import CRSError

    try:
        CRS.from_user_input(crs)
    except CRSError as exc:
        raise ResectError(N_("{source}, line 1: pyproj does not know the CRS {text!r} ({exc})").format(
                              source=source, text=text, exc=exc),
                          path=source, field="crs") from None
    return crs


def crs_header(crs) -> str:
    """A CRS (string or pyproj CRS) → the first line of a gcp_list.txt ODM reads.

    The forms ODM reads are kept as they are; anything else (WKT, ``EPSG:…`` of a pyproj CRS
    object) becomes ``EPSG:n`` when pyproj finds the code, else its PROJ string.
    """
    if isinstance(crs, str):
        text = crs.strip()
        m = _UTM.match(text)
        if m:  # ODM wants exactly "WGS84 UTM <zone><N|S>"
            parse_crs_header(text, source="crs")
            return f"WGS84 UTM {int(m.group(1))}{m.group(2).upper()}"
        if _EPSG.match(text) or "+proj" in text:
            parse_crs_header(text, source="crs")
            return text
    from pyproj import CRS
    from pyproj.exceptions import CRSError

    try:
        obj = CRS.from_user_input(crs)
    except CRSError as exc:
        raise ResectError(N_("crs: pyproj does not know {crs!r} ({exc})").format(crs=crs, exc=exc),
                          field="crs") from None
    code = obj.to_epsg()
    if code:
        return f"EPSG:{code}"
    with warnings.catch_warnings():
        # pyproj warns (and later versions raise) when the CRS has no PROJ string: we say so below
        warnings.simplefilter("ignore")
        try:
            proj = obj.to_proj4()
        except CRSError:
            proj = None
    if not proj:
        raise ResectError(N_("crs: it has neither an EPSG code nor a PROJ string, which ODM needs"),
                          field="crs")
    return proj


def read_gcp_list(path) -> GcpList:
    """Read a ``gcp_list.txt``; errors name the file, the line and the field."""
    return parse_gcp_list(read_text(path, "gcp_list"), source=str(path))


def parse_gcp_list(text: str, source: str = "gcp_list.txt") -> GcpList:
    """Parse gcp_list.txt text (see the module docstring)."""
    lines = text.replace("\ufeff", "").splitlines()
    first = next((k for k, ln in enumerate(lines) if ln.strip()), None)
    if first is None:
        raise ResectError(N_("{source}: the file is empty (no CRS line)").format(source=source), path=source)
    header = lines[first].strip()
    crs = parse_crs_header(header, source)
    names = {}  # ground coordinates → generated id, as ODM's coords_key
    per_image: Dict[str, list] = {}
    for lineno, line in enumerate(lines[first + 1:], first + 2):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        t = s.split()
        if len(t) < 6:
            raise ResectError(N_("{source}, line {lineno}: {n_t} fields, expected 'geo_x geo_y geo_z im_x "
                                 "im_y image_name [gcp_name]'").format(
                                  source=source, lineno=lineno, n_t=len(t)), path=source)
        values = []
        for name, tok in zip(("geo_x", "geo_y", "geo_z", "im_x", "im_y"), t[:5]):
            try:
                v = float(tok)
            except ValueError:
                raise ResectError(N_("{source}, line {lineno}: {name} is not a number ({tok!r})").format(
                                      source=source, lineno=lineno, name=name, tok=tok),
                                  path=source, field=name) from None
            if not math.isfinite(v):
                what = (N_("no height (a resection needs geo_z)") if name == "geo_z"
                        else N_("not finite ({value!r})").format(value=tok))
                raise ResectError(N_("{source}, line {lineno}: {name} is {what}").format(
                                      source=source, lineno=lineno, name=name, what=what),
                                  path=source, field=name)
            values.append(v)
        image = t[5].replace("%20", " ")
        key = tuple(values[:3])  # ODM's coords_key: the same numbers are the same point
        if len(t) > 6:
            pid = t[6]
        else:
            pid = names.setdefault(key, f"GCP-{len(names) + 1}")
        role = CHECK if pid.upper().startswith(CHECK_PREFIX) else CONTROL
        rows = per_image.setdefault(image, [])
        if any(r[0] == pid for r in rows):
            raise ResectError(N_("{source}, line {lineno}: point {pid} appears twice in image "
                                 "{image}").format(source=source, lineno=lineno, pid=pid, image=image),
                              point=pid, path=source)
        rows.append((pid, values, role))
    if not per_image:
        raise ResectError(N_("{source}: no GCP lines after the CRS line").format(source=source), path=source)
    images = {}
    for image, rows in per_image.items():
        v = np.array([r[1] for r in rows])
        images[image] = ControlPoints(ids=[r[0] for r in rows], image=v[:, 3:5] + PIXEL_SHIFT,
                                      ground=v[:, :3], unit="px", roles=[r[2] for r in rows])
    return GcpList(crs_header=header, crs=crs, images=images)


CameraArg = Union[None, Camera, Mapping[str, Camera]]


def format_gcp_list(images: Mapping[str, ControlPoints], crs, camera: CameraArg = None,
                    roles: Sequence[str] = (CONTROL, CHECK)) -> str:
    """The text of a gcp_list.txt for ``images`` (image name → control points).

    Photo-mm points are converted to pixels with ``camera`` (one camera, or image name →
    camera).  Only points whose role is in ``roles`` are written (ODM has no 'unused'); check
    points get ODM's ``CHK-`` prefix unless their id has it already.
    """
    out = [crs_header(crs)]
    for image, points in images.items():
        name = str(image)
        if not name.strip() or any(c in name for c in "\t\r\n"):
            raise ResectError(N_("image name {name!r}: must be non-empty and on one line").format(name=name),
                              field="image")
        if points.unit == "px":
            colrow = points.image
        else:
            cam = camera.get(name) if isinstance(camera, Mapping) else camera
            if cam is None:
                raise ResectError(N_("image {name}: photo coordinates (mm) need a camera to "
                                     "become pixels").format(name=name), field="camera")
            colrow = cam.photo_to_pixel(points.image)
        im = colrow - PIXEL_SHIFT
        for k, pid in enumerate(points.ids):
            role = points.roles[k]
            if role not in roles:
                continue
            if any(c.isspace() for c in pid):
                raise ResectError(N_("point {pid!r}: ODM ids cannot contain spaces").format(pid=pid),
                                  point=pid, field="id")
            if role == CHECK and not pid.upper().startswith(CHECK_PREFIX):
                pid = CHECK_PREFIX + pid
            nums = " ".join(repr(float(v)) for v in (*points.ground[k], *im[k]))
            out.append(f"{nums} {name.replace(' ', '%20')} {pid}")
    return "\n".join(out) + "\n"


def write_gcp_list(path, images: Mapping[str, ControlPoints], crs, camera: CameraArg = None,
                   roles: Sequence[str] = (CONTROL, CHECK)) -> None:
    """Write a gcp_list.txt atomically (see :func:`format_gcp_list`)."""
    from .atomic import write_text_atomic

    write_text_atomic(path, format_gcp_list(images, crs, camera, roles))



@dataclass(frozen=True)
class BatchInputs:
    """A gcp_list's images as :func:`.batch.solve_batch`'s padded arrays (pixels).

    ``image_xy`` (B, n, 2) and ``ground`` (B, n, 3) padded with NaN to the largest image;
    ``mask`` (B, n) True for the control points (check points and padding left out); ``ids``
    the point ids of each image, in the arrays' order.
    """

    names: Tuple[str, ...]
    ids: Tuple[Tuple[str, ...], ...]
    image_xy: np.ndarray
    ground: np.ndarray
    mask: np.ndarray


def batch_inputs(gcp_list: GcpList, images: Sequence[str] = ()) -> BatchInputs:
    """Pad the images of ``gcp_list`` (or of ``images``) into arrays for ``solve_batch(…,
    unit="px")``: one control set per image, every image solved at once."""
    names = tuple(images) or gcp_list.image_names
    missing = [n for n in names if n not in gcp_list.images]
    if missing:
        raise ResectError(N_("gcp_list: no image {missing!r}").format(missing=missing[0]), field="image")
    sets = [gcp_list.images[n] for n in names]
    n = max((len(p) for p in sets), default=0)
    xy = np.full((len(sets), n, 2), np.nan)
    ground = np.full((len(sets), n, 3), np.nan)
    mask = np.zeros((len(sets), n), dtype=bool)
    for b, p in enumerate(sets):
        xy[b, :len(p)] = p.image
        ground[b, :len(p)] = p.ground
        mask[b, :len(p)] = p.used
    return BatchInputs(names=names, ids=tuple(p.ids for p in sets), image_xy=xy, ground=ground, mask=mask)
