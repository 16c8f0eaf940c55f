"""Interior orientation: focal length, principal point, pixel geometry, Brown distortion.

Pixel (col, row): origin at the top-left corner of the top-left pixel (GDAL), so the first
pixel's centre is (0.5, 0.5).  Photo (x, y) in mm: x right, y up, origin at the image centre.
From pixels: x = (col − W/2)·px, y = (H/2 − row)·py.  The image vector of a point is
(x_c − x0, y_c − y0, −f), x_c/y_c the distortion-corrected coordinates (README, section
Conventions).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Optional, Tuple

import numpy as np

from .errors import ResectError
from .i18n import N_
from .plausibility import MAX_FOCAL_LENGTH, MAX_IMAGE_SIDE, MAX_MAGNITUDE, MAX_PIXEL_SIZE, check_camera_value
from .textfile import read_text

PRINCIPAL_POINT_ORIGINS = ("center", "top-left-y-down")


@dataclass(frozen=True)
class Distortion:
    """Brown's model as a correction of measured photo coordinates (PhotoModeler/Australis/DBAT).

    With x̄ = x − x0, ȳ = y − y0, r² = x̄² + ȳ²:
    x_c = x + x̄(k1 r² + k2 r⁴ + k3 r⁶) + p1(r² + 2x̄²) + 2 p2 x̄ȳ,
    y_c = y + ȳ(k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x̄ȳ + p2(r² + 2ȳ²).  Units: photo mm.
    """

    k1: float = 0.0
    k2: float = 0.0
    k3: float = 0.0
    p1: float = 0.0
    p2: float = 0.0

    @property
    def is_zero(self) -> bool:
        return not any((self.k1, self.k2, self.k3, self.p1, self.p2))


@dataclass(frozen=True)
class Camera:
    """A frame camera: focal length, principal point, pixel geometry and Brown distortion.

    ``principal_point`` is always stored relative to the image centre (y up).  Use
    :meth:`from_json` or :meth:`from_dict` to read the camera JSON (README, section Input
    files), which may also give the principal point from the top-left corner with y down
    (``"principal_point_origin": "top-left-y-down"``, the way DBAT and many calibration reports
    state it).

    Parameters
    ----------
    focal_length : float
        The principal distance f in mm, positive.
    principal_point : tuple of float, optional
        (x0, y0) in photo mm from the image centre, x right, y up; default (0, 0).
    pixel_size : tuple of float, optional
        (px, py) in mm.  With ``width`` and ``height`` it lets pixel coordinates be used.
    width, height : int, optional
        The image size in pixels.
    distortion : Distortion, optional
        Brown's coefficients, a correction of the measured photo coordinates; default none.
    name : str, optional
        A label, carried into the report.

    Raises
    ------
    ResectError
        A value is not finite, not positive, or (width, height) not a whole number of pixels,
        or a value is beyond any plausible one (f above 1 km, a pixel above 1 m, an image side
        above 10⁷ pixels: :mod:`.plausibility`); the message names the field.

    Examples
    --------
    >>> from resect.core import Camera
    >>> camera = Camera(153.24, pixel_size=(0.01, 0.01), width=2300, height=2300)
    >>> camera.pixel_to_photo([[1150.0, 1150.0], [0.5, 0.5]]).round(3).tolist()
    [[0.0, 0.0], [-11.495, 11.495]]
    """

    focal_length: float
    principal_point: Tuple[float, float] = (0.0, 0.0)
    pixel_size: Optional[Tuple[float, float]] = None
    width: Optional[int] = None
    height: Optional[int] = None
    distortion: Distortion = field(default_factory=Distortion)
    name: str = ""

    def __post_init__(self):
        f = self.focal_length
        if not (isinstance(f, (int, float)) and _finite(f) and f > 0):
            raise ResectError(N_("{source}: focal_length must be a positive number, got {value}").format(
                source=N_("camera"), value=_brief(f)), field="focal_length")
        # finite but absurd values (1e308) are refused before the solver squares them
        check_camera_value("focal_length", f, MAX_FOCAL_LENGTH, "mm")
        pp = tuple(_float(v) for v in self.principal_point)
        if len(pp) != 2 or not all(math.isfinite(v) for v in pp):
            raise ResectError(N_("{source}: principal_point must be two finite numbers [x0, y0] in "
                                 "mm").format(source=N_("camera")), field="principal_point")
        for v in pp:
            check_camera_value("principal_point", v, MAX_MAGNITUDE, "mm")
        object.__setattr__(self, "principal_point", pp)
        if self.pixel_size is not None:
            ps = tuple(_float(v) for v in self.pixel_size)
            if len(ps) != 2 or not all(math.isfinite(v) and v > 0 for v in ps):
                raise ResectError(N_("{source}: pixel_size must be two positive numbers [px, py] in "
                                     "mm").format(source=N_("camera")), field="pixel_size")
            for v in ps:
                check_camera_value("pixel_size", v, MAX_PIXEL_SIZE, "mm")
            object.__setattr__(self, "pixel_size", ps)
        for name in ("width", "height"):
            v = getattr(self, name)
            if v is not None:
                if not (isinstance(v, (int, float)) and _finite(v) and float(v).is_integer() and v > 0):
                    raise ResectError(N_("{source}: {name} must be a positive whole number of pixels, "
                                         "got {value}").format(source=N_("camera"), name=name,
                                                               value=_brief(v)), field=name)
                check_camera_value(name, v, MAX_IMAGE_SIDE, "px")
                object.__setattr__(self, name, int(v))

    # -- pixel <-> photo ---------------------------------------------------------------
    @property
    def has_pixel_geometry(self) -> bool:
        return self.pixel_size is not None and self.width is not None and self.height is not None

    def _require_pixels(self):
        if not self.has_pixel_geometry:
            raise ResectError(N_("camera: pixel coordinates need pixel_size, width and height"),
                              field="pixel_size")

    def pixel_to_photo(self, colrow) -> np.ndarray:
        """(…, 2) pixel (col, row) → photo (x, y) mm: x = (col − W/2)·px, y = (H/2 − row)·py."""
        self._require_pixels()
        cr = np.asarray(colrow, dtype=float)
        px, py = self.pixel_size
        return np.stack([(cr[..., 0] - self.width / 2.0) * px,
                         (self.height / 2.0 - cr[..., 1]) * py], -1)

    def photo_to_pixel(self, xy) -> np.ndarray:
        """Inverse of :meth:`pixel_to_photo`."""
        self._require_pixels()
        xy = np.asarray(xy, dtype=float)
        px, py = self.pixel_size
        return np.stack([xy[..., 0] / px + self.width / 2.0,
                         self.height / 2.0 - xy[..., 1] / py], -1)

    @property
    def mm_per_pixel(self) -> Optional[float]:
        """Mean pixel size (for quoting residuals in pixels), or None."""
        return None if self.pixel_size is None else 0.5 * (self.pixel_size[0] + self.pixel_size[1])

    # -- distortion and image vectors ---------------------------------------------------
    def correct(self, xy) -> np.ndarray:
        """Measured photo coordinates → distortion-corrected ones (Brown, see :class:`Distortion`)."""
        xy = np.asarray(xy, dtype=float)
        d = self.distortion
        if d.is_zero:
            return xy.copy()
        x0, y0 = self.principal_point
        # coefficients meant for another unit overflow r⁶; the inf is refused by the solve's
        # plausibility check, with its cause, instead of a RuntimeWarning here
        with np.errstate(over="ignore", invalid="ignore"):
            xb, yb = xy[..., 0] - x0, xy[..., 1] - y0
            r2 = xb * xb + yb * yb
            radial = d.k1 * r2 + d.k2 * r2**2 + d.k3 * r2**3
            xc = xy[..., 0] + xb * radial + d.p1 * (r2 + 2 * xb * xb) + 2 * d.p2 * xb * yb
            yc = xy[..., 1] + yb * radial + 2 * d.p1 * xb * yb + d.p2 * (r2 + 2 * yb * yb)
        return np.stack([xc, yc], -1)

    def image_vectors(self, xy_corrected) -> np.ndarray:
        """(…, 2) corrected photo coordinates → image vectors (x − x0, y − y0, −f)."""
        xy = np.asarray(xy_corrected, dtype=float)
        x0, y0 = self.principal_point
        f = np.full(xy.shape[:-1], -self.focal_length)
        return np.stack([xy[..., 0] - x0, xy[..., 1] - y0, f], -1)

    # -- JSON ---------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The camera JSON (README, section Input files), principal point from the centre, y up."""
        out = {"focal_length": self.focal_length, "principal_point": list(self.principal_point)}
        if self.pixel_size is not None:
            out["pixel_size"] = list(self.pixel_size)
        if self.width is not None:
            out["width"] = self.width
        if self.height is not None:
            out["height"] = self.height
        out["distortion"] = asdict(self.distortion)
        if self.name:
            out["name"] = self.name
        return out

    @classmethod
    def from_dict(cls, data: dict, source: str = "camera") -> Camera:
        """A camera from the parsed camera JSON (README, section Input files).

        Parameters
        ----------
        data : dict
            ``focal_length`` (mm, required); optional ``principal_point`` [x0, y0] (mm),
            ``principal_point_origin`` (``"center"``, the default, or ``"top-left-y-down"``:
            x0, y0 measured from the image's top-left corner, y down, as DBAT states it; needs
            the pixel geometry), ``pixel_size`` [px, py] or one number (mm), ``width`` and
            ``height`` (pixels), ``distortion`` {k1, k2, k3, p1, p2} and ``name``.
        source : str, optional
            What to call the camera in error messages (a file name).

        Returns
        -------
        Camera
            With the principal point converted to the centre-based, y-up form.

        Raises
        ------
        ResectError
            ``data`` is not an object, a field is unknown, missing or not a finite number, or a
            value the camera refuses (a negative focal length, a pixel size of 0); the message
            names ``source`` and the field.

        Examples
        --------
        >>> from resect.core import Camera
        >>> camera = Camera.from_dict({"focal_length": 35.0, "pixel_size": 0.005, "width": 6000,
        ...                            "height": 4000, "principal_point": [15.1, 9.9],
        ...                            "principal_point_origin": "top-left-y-down"})
        >>> [round(v, 6) for v in camera.principal_point]
        [0.1, 0.1]
        >>> Camera.from_dict({"focal_length": 35.0, "lens": "50mm"})
        Traceback (most recent call last):
            ...
        resect.core.errors.ResectError: camera: unknown camera field 'lens'
        """
        if not isinstance(data, dict):
            raise ResectError(N_("{source}: a camera must be a JSON object").format(source=source),
                              path=source)
        known = {"focal_length", "principal_point", "pixel_size", "width", "height",
                 "distortion", "name", "principal_point_origin"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ResectError(N_("{source}: unknown camera field {field!r}").format(source=source,
                                                                                   field=unknown[0]),
                              field=unknown[0])
        if "focal_length" not in data:
            raise ResectError(N_("{source}: missing field 'focal_length'").format(source=source),
                              field="focal_length")
        f = _number(data["focal_length"], source, "focal_length")
        pp = _pair(data.get("principal_point", [0.0, 0.0]), source, "principal_point")
        ps = data.get("pixel_size")
        if ps is not None:
            ps = _pair([ps, ps] if isinstance(ps, (int, float)) else ps, source, "pixel_size")
        width = data.get("width")
        height = data.get("height")
        dist = data.get("distortion") or {}
        if not isinstance(dist, dict):
            raise ResectError(N_("{source}: distortion must be an object with k1, k2, k3, p1, p2").format(
                source=source), field="distortion")
        bad = sorted(set(dist) - {"k1", "k2", "k3", "p1", "p2"})
        if bad:
            raise ResectError(N_("{source}: unknown distortion coefficient {name!r}").format(
                source=source, name=bad[0]), field="distortion")
        distortion = Distortion(**{k: _number(v, source, f"distortion.{k}") for k, v in dist.items()})
        origin = data.get("principal_point_origin", "center")
        if origin not in PRINCIPAL_POINT_ORIGINS:
            raise ResectError(N_("{source}: principal_point_origin must be one of {values}, got "
                                 "{origin!r}").format(source=source, origin=origin,
                                                      values=", ".join(PRINCIPAL_POINT_ORIGINS)),
                              field="principal_point_origin")
        if origin == "top-left-y-down":
            if ps is None or width is None or height is None:
                raise ResectError(N_("{source}: principal_point_origin 'top-left-y-down' needs "
                                     "pixel_size, width and height").format(source=source),
                                  field="principal_point_origin")
            pp = (pp[0] - width * ps[0] / 2.0, height * ps[1] / 2.0 - pp[1])
        try:
            return cls(focal_length=f, principal_point=pp, pixel_size=ps, width=width, height=height,
                       distortion=distortion, name=str(data.get("name", "")))
        except ResectError as exc:  # the camera's own checks say "camera:"; name where the value is
            raise _named(exc, source) from None

    @classmethod
    def from_json(cls, path) -> Camera:
        """A camera from a camera JSON file (README, section Input files).

        Parameters
        ----------
        path : str or os.PathLike
            The file, UTF-8 (a byte-order mark is accepted).

        Returns
        -------
        Camera

        Raises
        ------
        ResectError
            The file cannot be read or is not valid JSON, or a field is wrong (see
            :meth:`from_dict`); the message names the file.

        Examples
        --------
        >>> from pathlib import Path
        >>> import resect
        >>> from resect.core import Camera
        >>> textbook = Path(resect.__file__).parent / "resources" / "examples" / "textbook"
        >>> camera = Camera.from_json(textbook / "camera.json")
        >>> camera.focal_length, camera.principal_point
        (153.24, (0.0, 0.0))
        """
        text = read_text(path, "camera file")
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ResectError(N_("{path}: not valid JSON (line {lineno}: {reason})").format(
                path=path, lineno=exc.lineno, reason=exc.msg), path=str(path)) from None
        return cls.from_dict(data, source=str(path))

    @classmethod
    def from_options(cls, camera=None, *, focal_length=None, principal_point=None, pixel_size=None,
                     image_size=None) -> Camera:
        """A camera from a camera JSON and/or single values, the values overriding the file's.

        The command line's camera options (``--camera``, ``--focal-length``,
        ``--principal-point``, ``--pixel-size``, ``--image-size``) and the Processing
        algorithm's camera parameters both come here; the messages name the command-line
        options.

        Parameters
        ----------
        camera : str or os.PathLike, optional
            A camera JSON (README, section Input files).
        focal_length : float, optional
            f in mm; needed when there is no camera JSON.
        principal_point : sequence of two floats, optional
            (x0, y0) in photo mm, relative to the image centre, y up.
        pixel_size : sequence of one or two floats, optional
            px [py] in mm; one value means square pixels.
        image_size : sequence of two ints, optional
            (width, height) in pixels.

        Returns
        -------
        Camera
            No distortion unless the camera JSON gives it.

        Raises
        ------
        ResectError
            Neither a camera JSON nor a focal length, more than two pixel sizes, an unreadable
            JSON or a value :meth:`from_dict` rejects (the message names the file, or
            "camera options").

        Examples
        --------
        >>> cam = Camera.from_options(focal_length=153.24, pixel_size=[0.006], image_size=(1000, 800))
        >>> cam.pixel_size, cam.width, cam.height
        ((0.006, 0.006), 1000, 800)
        >>> Camera.from_options(pixel_size=[0.006])
        Traceback (most recent call last):
        ...
        resect.core.errors.ResectError: camera: give --camera CAMERA.json or --focal-length
        """
        data = cls.from_json(camera).to_dict() if camera else {}
        if focal_length is not None:
            data["focal_length"] = focal_length
        if principal_point is not None:
            data["principal_point"] = list(principal_point)
        if pixel_size is not None:
            if not 1 <= len(pixel_size) <= 2:
                raise ResectError(N_("--pixel-size: give one or two values (mm)"), field="pixel_size")
            data["pixel_size"] = [pixel_size[0], pixel_size[-1]]
        if image_size is not None:
            data["width"], data["height"] = image_size
        if "focal_length" not in data:
            raise ResectError(N_("camera: give --camera CAMERA.json or --focal-length"), field="focal_length")
        data.setdefault("distortion", asdict(Distortion()))
        # the file's own values were checked by from_json: what is refused now is an option's
        overridden = any(v is not None for v in (focal_length, principal_point, pixel_size, image_size))
        return cls.from_dict(data, source=str(camera) if camera and not overridden else N_("camera options"))


def _named(exc: ResectError, source: str) -> ResectError:
    """``exc`` with its leading "camera:" replaced by ``source`` (the file holding the value)."""
    text = str(exc)
    if source == "camera" or not text.startswith("camera: "):
        return exc
    return ResectError(f"{source}: {text[len('camera: '):]}", point=exc.point, field=exc.field,
                       path=exc.path if exc.path is not None else source, code=exc.code)


def _number(value, source, name) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value):
        raise ResectError(N_("{source}: field {name!r} must be a finite number, got {value}").format(
            source=source, name=name, value=_brief(value)), field=name)
    return float(value)


def _finite(value) -> bool:
    """math.isfinite, False for an integer too large for a float (JSON allows 400 digits)."""
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def _float(value) -> float:
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _brief(value, limit: int = 40) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _pair(value, source, name):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ResectError(N_("{source}: field {name!r} must be a list of two numbers").format(
            source=source, name=name), field=name)
    return (_number(value[0], source, name), _number(value[1], source, name))
