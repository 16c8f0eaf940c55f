"""Plausibility of the input's magnitudes, checked before anything is computed from them.

A value can be finite and still not be what the user meant: a Z of 1e308 (a typo), photo
coordinates a thousand times the image frame (pixels given as mm), a focal length in µm.
Left to the solver, such values overflow or end in a failure that names the wrong thing
("coincident points", "the iteration diverged", "rays off by 18586°").  The checks here name
the point, the field and the likely cause instead.

* :func:`check_values`: any coordinate, σ or camera length beyond :data:`MAX_MAGNITUDE`
  (a million km, or a kilometre of photo coordinates) — the bound also keeps every square the
  solver forms far from overflow.
* :func:`check_image`: photo coordinates against the image frame when the camera has one
  (width × height × pixel size), else against the focal length (a ray more than
  :data:`MAX_RAY_SLOPE` × f off the axis is 84° off it, beyond a frame camera's field of view);
  a distortion correction larger than the point's own distance from the principal point
  (coefficients in another unit); a principal point outside the frame.
* :func:`check_ground`: one point lying :data:`MAX_ISOLATION` times farther from the others'
  centre than they lie from it.

The geographic and projected ranges of a CRS are checked where the CRS is applied
(:func:`.crs.check_ranges`).
"""

from __future__ import annotations

import numpy as np

from .errors import ResectError
from .i18n import N_

# |coordinate| in any unit: 1e9 m is a million kilometres; 1e9 mm of photo coordinates a km
MAX_MAGNITUDE = 1e9
MAX_FOCAL_LENGTH = 1e6  # mm: a kilometre (a focal length given in pixels stays below it)
MAX_PIXEL_SIZE = 1e3  # mm
MAX_IMAGE_SIDE = 10**7  # pixels
# photo coordinates farther than this many f from the principal point: a ray 84° off the axis
MAX_RAY_SLOPE = 10.0
# all points within this many f of the principal point: a field of view under 0.012°
MIN_RAY_SLOPE = 1e-4
# a point farther out than this many half frames (photo) or one frame (pixels) from the centre
FRAME_MARGIN = 2.0
# a point this many times farther from the others' median than they lie from it
MAX_ISOLATION = 1e4


def _g(value) -> str:
    return f"{float(value):.6g}"


# what check_values's callers call their values (catalogue entries: the messages' nested values)
_WHAT = (N_("coordinate"), N_("photo coordinate"), N_("pixel coordinate"))


def check_values(ids, arr, names, what: str = "") -> None:
    """Refuse a value beyond :data:`MAX_MAGNITUDE`, naming the point and the field.

    Parameters
    ----------
    ids : sequence of str
        The points' ids (one per row of ``arr``).
    arr : ndarray, shape (n, k)
        Finite values (non-finite ones are refused before, with their own message).
    names : sequence of str
        The k fields' names.
    what : str, optional
        What the values are, for the message (``"photo coordinate"``).

    Raises
    ------
    ResectError
        With ``point`` and ``field`` set.
    """
    arr = np.asarray(arr, dtype=float)
    bad = np.argwhere(np.abs(arr) > MAX_MAGNITUDE)
    if bad.size:
        i, j = bad[0]
        others = len(np.unique(bad[:, 0])) - 1
        more = (N_(" (and {n} other point)") if others == 1 else N_(" (and {n} other points)")).format(
            n=others) if others else ""
        raise ResectError(N_("point {id}: {name} = {value:.6g} is too large to be a {what} (|{name}| > "
                             "{limit:.0e}){more}: a typo, or a value in another unit?").format(
            id=ids[i], name=names[j], value=arr[i, j], what=what or _WHAT[0], limit=MAX_MAGNITUDE, more=more),
            point=ids[i], field=names[j], code="implausible")


def check_camera_value(name: str, value: float, bound: float, unit: str) -> None:
    """Refuse a camera length or size above ``bound`` (the cause: a typo or another unit)."""
    if abs(value) > bound:
        raise ResectError(N_("camera: {name} = {value:.6g} {unit} is not plausible (more than {bound:.0e} "
                             "{unit}): a typo, or a value in another unit?").format(
            name=name, value=value, unit=unit, bound=bound), field=name, code="implausible")


def check(points, camera) -> None:
    """:func:`check_image` and :func:`check_ground` of the points that take part in a solve.

    Parameters
    ----------
    points : ControlPoints
        Ground in a metric frame: control in a CRS is checked after it is carried into the
        solving frame (in degrees, heights and horizontal positions would not compare).
    camera : Camera

    Raises
    ------
    ResectError
        Naming the point (or the camera field), the field and the likely cause.
    """
    active = points.used | points.check
    if not active.any():
        return
    ids = [pid for pid, a in zip(points.ids, active) if a]
    if points.unit == "mm" or camera.has_pixel_geometry:
        check_image(ids, points.image[active], points.unit, camera)
    check_ground(ids, points.ground[active])


def check_image(ids, image, unit: str, camera) -> None:
    """Photo coordinates against the image frame (or the focal length) and the distortion.

    Parameters
    ----------
    ids : sequence of str
    image : ndarray, shape (n, 2)
        Photo (x, y) mm, or pixel (col, row) with ``unit="px"`` (the camera then has its pixel
        geometry).
    unit : {"mm", "px"}
    camera : Camera

    Raises
    ------
    ResectError
        A point outside the frame (or too far off the axis for ``f``), all points within a
        field of view under 0.012°, a distortion correction larger than the point's radius,
        or the principal point outside the frame.
    """
    f = camera.focal_length
    x0, y0 = camera.principal_point
    frame = None
    if camera.has_pixel_geometry:
        frame = (camera.width * camera.pixel_size[0] / 2.0, camera.height * camera.pixel_size[1] / 2.0)
    if unit == "px":
        W, H = camera.width, camera.height
        outside = ((image[:, 0] < -W) | (image[:, 0] > 2 * W) | (image[:, 1] < -H) | (image[:, 1] > 2 * H))
        if outside.any():
            k = int(np.argmax(np.maximum(np.abs(image[:, 0] - W / 2) / W, np.abs(image[:, 1] - H / 2) / H)))
            raise ResectError(N_("point {id}: col, row = ({col}, {row}) px lie far outside the camera's "
                                 "image ({width} × {height} px){others}: measured on an image of another "
                                 "size, or the camera's width and height wrong?").format(
                id=ids[k], col=_g(image[k, 0]), row=_g(image[k, 1]), width=W, height=H,
                others=_others(outside, k)), point=ids[k], field="col", code="implausible")
        xy = camera.pixel_to_photo(image)
    else:
        xy = np.asarray(image, dtype=float)
        if frame is not None:
            ratio = np.maximum(np.abs(xy[:, 0]) / frame[0], np.abs(xy[:, 1]) / frame[1])
            outside = ratio > FRAME_MARGIN
            if outside.any():
                k = int(np.argmax(ratio))
                raise ResectError(N_("point {id}: photo coordinates (x, y) = ({x}, {y}) mm are larger than "
                                     "the image frame (±{half_width} × ±{half_height} mm){others}: pixels "
                                     "given as mm?").format(
                    id=ids[k], x=_g(xy[k, 0]), y=_g(xy[k, 1]), half_width=_g(frame[0]),
                    half_height=_g(frame[1]), others=_others(outside, k)),
                    point=ids[k], field="x", code="implausible")
    if frame is not None and (abs(x0) > frame[0] or abs(y0) > frame[1]):
        raise ResectError(N_("camera: principal_point ({x0}, {y0}) mm lies outside the image frame "
                             "(±{half_width} × ±{half_height} mm around its centre): measured from the "
                             "top-left corner? (then say \"principal_point_origin\": "
                             "\"top-left-y-down\")").format(
            x0=_g(x0), y0=_g(y0), half_width=_g(frame[0]), half_height=_g(frame[1])),
            field="principal_point", code="implausible")
    r = np.hypot(xy[:, 0] - x0, xy[:, 1] - y0)
    slope = r / f
    if np.any(slope > MAX_RAY_SLOPE):
        k = int(np.argmax(slope))
        angle = np.degrees(np.arctan(slope[k]))
        if unit == "px" or frame is not None:
            cause = N_("the point is inside the image frame, so the focal length is too short for it: "
                       "f in another unit (cm, m)?")
        else:
            cause = N_("pixels given as mm, or the focal length in another unit?")
        template = (N_("point {id}: col, row lie {slope:.3g}× the focal length ({f} mm) from the principal "
                       "point, a ray {angle:.1f}° off the optical axis{others}: {cause}") if unit == "px" else
                    N_("point {id}: photo coordinates lie {slope:.3g}× the focal length ({f} mm) from the "
                       "principal point, a ray {angle:.1f}° off the optical axis{others}: {cause}"))
        raise ResectError(template.format(id=ids[k], slope=slope[k], f=_g(f), angle=angle,
                                          others=_others(slope > MAX_RAY_SLOPE, k), cause=cause),
                          point=ids[k], field="focal_length" if frame is not None else "x",
                          code="implausible")
    if len(r) > 1 and np.max(slope) < MIN_RAY_SLOPE:
        raise ResectError(N_("control points: every point lies within {r} mm of the principal point, "
                             "under {slope:g}× the focal length ({f} mm; a field of view under {fov:.3f}°): "
                             "photo coordinates in m, or the focal length in µm?").format(
            r=_g(np.max(r)), slope=MIN_RAY_SLOPE, f=_g(f), fov=2 * np.degrees(MIN_RAY_SLOPE)),
            field="x", code="implausible")
    if not camera.distortion.is_zero:
        with np.errstate(invalid="ignore"):  # inf − inf where the correction overflowed
            shift = np.hypot(*(camera.correct(xy) - xy).T)
        bad = ~np.isfinite(shift) | (shift > np.maximum(r, 1e-9 * f))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ResectError(N_("camera: the distortion correction moves point {id} by {shift} mm, more "
                                 "than its {r} mm from the principal point: coefficients for another unit "
                                 "(pixels, normalised coordinates) or model (OpenCV's goes the other way)?"
                                 ).format(id=ids[k], shift=_g(shift[k]), r=_g(r[k])),
                              point=ids[k], field="distortion", code="implausible")


def check_ground(ids, ground, frame: str = "") -> None:
    """Refuse a point :data:`MAX_ISOLATION` times farther from the others' median than they lie.

    Parameters
    ----------
    ids : sequence of str
    ground : ndarray, shape (n, 3)
    frame : str, optional
        When the coordinates are not the user's own (control in a CRS, carried to the metric
        frame of the solve): that frame's name, and the message quotes no coordinate.

    Raises
    ------
    ResectError
        Naming the point and its coordinate farthest from the others'.
    """
    G = np.asarray(ground, dtype=float)
    if len(G) < 3:
        return
    centre = np.median(G, axis=0)
    d = np.linalg.norm(G - centre, axis=1)
    scale = float(np.median(d))
    if scale <= 0:
        return  # coincident points are the geometry check's to name
    k = int(np.argmax(d))
    if d[k] > MAX_ISOLATION * scale:
        j = int(np.argmax(np.abs(G[k] - centre)))
        name = "XYZ"[j] if not frame else None
        template = (N_("point {id}: {name} = {value:.6g} (the others' is about {centre:.6g}) puts it "
                       "{ratio:.3g}× farther from the other points' centre than they lie from it: a typo, "
                       "or a value in another unit?") if not frame else
                    N_("point {id}: in {frame} it lies {ratio:.3g}× farther from the other points' centre "
                       "than they lie from it: a typo, or a value in another unit?"))
        raise ResectError(template.format(id=ids[k], name=name, value=G[k, j], centre=centre[j], frame=frame,
                                          ratio=d[k] / scale),
                          point=ids[k], field=name or "X", code="implausible")


def _others(mask, k) -> str:
    n = int(np.count_nonzero(mask)) - (1 if mask[k] else 0)
    if not n:
        return ""
    return (N_(" (as are {n} other point)") if n == 1 else N_(" (as are {n} other points)")).format(n=n)


__all__ = ["FRAME_MARGIN", "MAX_FOCAL_LENGTH", "MAX_IMAGE_SIDE", "MAX_ISOLATION", "MAX_MAGNITUDE",
           "MAX_PIXEL_SIZE", "MAX_RAY_SLOPE", "MIN_RAY_SLOPE", "check", "check_camera_value", "check_ground",
           "check_image", "check_values"]
