"""Control point sets: ids, image measurements, ground coordinates, weights and roles.

GCP CSV (README, section Input files): UTF-8 (BOM accepted), comma, semicolon or tab, ``#`` comments,
case-insensitive header ``id, x, y, X, Y, Z`` (photo mm) or ``id, col, row, X, Y, Z`` (pixels);
optional ``sx, sy`` (image σ, unit of x/y), ``sX, sY, sZ`` (ground σ, m), ``use``
(1/0, yes/no, true/false, or ``check``).  X, Y, Z in easting/longitude-first order.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, replace
from typing import Optional, Sequence, Tuple

import numpy as np

from .errors import ResectError
from .i18n import N_
from .plausibility import check_values
from .textfile import read_text

# roles of a point in the solution
CONTROL, UNUSED, CHECK = "control", "unused", "check"
ROLES = (CONTROL, UNUSED, CHECK)
_USE_WORDS = {"1": CONTROL, "yes": CONTROL, "y": CONTROL, "true": CONTROL, "control": CONTROL,
              "0": UNUSED, "no": UNUSED, "n": UNUSED, "false": UNUSED, "unused": UNUSED,
              "check": CHECK, "c": CHECK}


def parse_use(value, where: str = "use") -> str:
    """A ``use`` cell → one of :data:`ROLES`."""
    key = str(value).strip().lower()
    if key == "":
        return CONTROL
    if key not in _USE_WORDS:
        raise ResectError(N_("{where}: unknown value {value!r} (use 1/0, yes/no or check)").format(
            where=where, value=value), field="use")
    return _USE_WORDS[key]


@dataclass(frozen=True)
class ControlPoints:
    """n control points: ids, image measurements, ground coordinates, σ and roles (immutable).

    Parameters
    ----------
    ids : sequence of str
        One unique id per point (numbers are turned into strings).
    image : array_like, shape (n, 2)
        Measured image coordinates in ``unit``: photo (x, y) mm, or pixel (col, row).
    ground : array_like, shape (n, 3)
        Ground X, Y, Z (easting/longitude first when a CRS is given to :func:`~.solver.solve`).
    unit : {"mm", "px"}, optional
        The unit of ``image``; pixels need a camera with pixel size and image size.
    image_sigma : array_like, shape (n, 2), optional
        A-priori σ of the image coordinates in ``unit``, positive.
    ground_sigma : array_like, shape (n, 3), optional
        A-priori σ of the ground coordinates in metres, non-negative.
    roles : sequence of str, optional
        ``control`` (the default), ``unused`` or ``check`` per point; check points are not
        adjusted, their residuals are reported.

    Raises
    ------
    ResectError
        The shapes disagree, an id repeats, a value is not finite or beyond any plausible
        coordinate (|value| > 1e9, :mod:`.plausibility`), a σ is out of range, or a role or unit
        is unknown; the message names the point and the field.

    Examples
    --------
    >>> from resect.core import ControlPoints
    >>> points = ControlPoints(["a", "b", "c", "d"],
    ...                        image=[[-86.15, -68.99], [-53.40, 82.21], [10.46, 64.43], [-14.78, -76.63]],
    ...                        ground=[[36589.41, 25273.32, 2195.17], [37631.08, 31324.51, 728.69],
    ...                                [40426.54, 30319.81, 757.31], [39100.97, 24934.98, 2386.50]],
    ...                        roles=["control", "control", "control", "check"])
    >>> len(points), points.unit, points.used.tolist()
    (4, 'mm', [True, True, True, False])
    >>> ControlPoints(["a", "a"], image=[[0, 0], [1, 1]], ground=[[0, 0, 0], [1, 1, 1]])
    Traceback (most recent call last):
        ...
    resect.core.errors.ResectError: point a: duplicate id (rows 1 and 2)
    """

    ids: Tuple[str, ...]
    image: np.ndarray
    ground: np.ndarray
    unit: str = "mm"
    image_sigma: Optional[np.ndarray] = None
    ground_sigma: Optional[np.ndarray] = None
    roles: Optional[Tuple[str, ...]] = None

    def __post_init__(self):
        ids = tuple(str(i) for i in self.ids)
        n = len(ids)
        image = np.array(self.image, dtype=float).reshape(-1, 2) if n else np.zeros((0, 2))
        ground = np.array(self.ground, dtype=float).reshape(-1, 3) if n else np.zeros((0, 3))
        if image.shape[0] != n or ground.shape[0] != n:
            raise ResectError(N_("control points: {n} ids but {shape} image and {shape2} ground "
                                 "coordinates").format(n=n, shape=image.shape[0],
                              shape2=ground.shape[0]), field="ids")
        if self.unit not in ("mm", "px"):
            raise ResectError(N_("control points: unknown image unit {unit!r} (use mm or px)").format(
                                  unit=self.unit),
                              field="unit")
        seen = {}
        for k, pid in enumerate(ids):
            if pid in seen:
                raise ResectError(N_("point {id}: duplicate id (rows {first} and {second})").format(
                    id=pid, first=seen[pid] + 1, second=k + 1), point=pid, field="id")
            seen[pid] = k
        img_names = ("x", "y") if self.unit == "mm" else ("col", "row")
        _check_finite(ids, image, img_names)
        _check_finite(ids, ground, ("X", "Y", "Z"))
        # finite but absurd (1e308): refused here, before any square of it overflows
        check_values(ids, image, img_names, "photo coordinate" if self.unit == "mm" else "pixel coordinate")
        check_values(ids, ground, ("X", "Y", "Z"))
        roles = tuple(self.roles) if self.roles is not None else (CONTROL,) * n
        if len(roles) != n or any(r not in ROLES for r in roles):
            raise ResectError(N_("control points: roles must be one of control/unused/check per point"),
                              field="use")
        for name, arr, cols in (("image_sigma", self.image_sigma, 2),
                                ("ground_sigma", self.ground_sigma, 3)):
            if arr is not None:
                a = np.array(arr, dtype=float).reshape(n, cols)
                names = ("sx", "sy") if cols == 2 else ("sX", "sY", "sZ")
                _check_finite(ids, a, names)
                check_values(ids, a, names, "σ")
                bad = np.argwhere(a < 0) if cols == 3 else np.argwhere(a <= 0)
                if bad.size:
                    i, j = bad[0]
                    raise ResectError(N_("point {ids}: {names} must be {value}").format(
                                          ids=ids[i], names=names[j],
                                      value='non-negative' if cols == 3 else 'positive'),
                                      point=ids[i], field=names[j])
                a.setflags(write=False)
                object.__setattr__(self, name, a)
        image.setflags(write=False)
        ground.setflags(write=False)
        object.__setattr__(self, "ids", ids)
        object.__setattr__(self, "image", image)
        object.__setattr__(self, "ground", ground)
        object.__setattr__(self, "roles", roles)

    def __len__(self):
        return len(self.ids)

    @property
    def role_array(self) -> np.ndarray:
        return np.array(self.roles, dtype=object)

    @property
    def used(self) -> np.ndarray:
        """Boolean mask of the points that enter the adjustment."""
        return np.array([r == CONTROL for r in self.roles], dtype=bool)

    @property
    def check(self) -> np.ndarray:
        return np.array([r == CHECK for r in self.roles], dtype=bool)

    def with_roles(self, roles: Sequence[str]) -> ControlPoints:
        return replace(self, roles=tuple(roles))

    def photo(self, camera) -> np.ndarray:
        """Image coordinates as photo mm (converting pixels with the camera)."""
        return self.image.copy() if self.unit == "mm" else camera.pixel_to_photo(self.image)

    def photo_sigma(self, camera) -> Optional[np.ndarray]:
        """A-priori image σ in photo mm, or None."""
        if self.image_sigma is None:
            return None
        if self.unit == "mm":
            return self.image_sigma.copy()
        camera._require_pixels()
        return self.image_sigma * np.asarray(camera.pixel_size)


def _check_finite(ids, arr, names):
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        i, j = bad[0]
        raise ResectError(N_("point {id}: {field} is not a finite number ({value})").format(
            id=ids[i], field=names[j], value=arr[i, j]), point=ids[i], field=names[j])


# ---------------------------------------------------------------------------- CSV
_REQUIRED_GROUND = ("X", "Y", "Z")


def read_csv(path) -> ControlPoints:
    """Read a GCP CSV file (README, section Input files).

    Parameters
    ----------
    path : str or os.PathLike
        The file: UTF-8 (BOM accepted), comma, semicolon or tab separated, ``#`` comments.

    Returns
    -------
    ControlPoints
        In photo mm with columns ``x, y``, in pixels with ``col, row``.

    Raises
    ------
    ResectError
        The file cannot be read, a column is missing, a cell is not a finite number, an id
        repeats, ...; the message names the file, the line, the point and the field.

    Examples
    --------
    >>> from pathlib import Path
    >>> import resect
    >>> from resect.core import read_csv
    >>> textbook = Path(resect.__file__).parent / "resources" / "examples" / "textbook"
    >>> points = read_csv(textbook / "gcps.csv")
    >>> points.ids, points.unit, points.ground.shape
    (('1', '2', '3', '4'), 'mm', (4, 3))
    """
    return parse_csv(read_text(path, "control file"), source=str(path))


def parse_csv(text: str, source: str = "control points") -> ControlPoints:
    """Parse the text of a GCP CSV (README, section Input files).

    Parameters
    ----------
    text : str
        The file's text.  The header names ``id, x, y, X, Y, Z`` (photo mm) or
        ``id, col, row, X, Y, Z`` (pixels), case-insensitive for all but x/X and y/Y; optional
        ``sx, sy`` (image σ), ``sX, sY, sZ`` (ground σ, m) and ``use`` (1/0, yes/no, check).
        Other columns are ignored.
    source : str, optional
        What to call the text in error messages (a file name).

    Returns
    -------
    ControlPoints

    Raises
    ------
    ResectError
        As :func:`read_csv`; the message names ``source``, the line and the field.

    Examples
    --------
    >>> from resect.core import parse_csv
    >>> points = parse_csv("id;col;row;X;Y;Z;use\\n"
    ...                    "p1;100.5;200.5;10;20;1.5;1\\n"
    ...                    "p2;300;50;12;25;1.2;check\\n")
    >>> points.unit, points.roles, points.image[1].tolist()
    ('px', ('control', 'check'), [300.0, 50.0])
    >>> parse_csv("id,x,y,X,Y,Z\\n1,0.5,oops,1,2,3\\n", source="gcps.csv")
    Traceback (most recent call last):
        ...
    resect.core.errors.ResectError: gcps.csv, line 2, point 1: y is not a number ('oops')
    """
    lines = [(k + 1, ln) for k, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ResectError(N_("{source}: the file is empty (no header, no points)").format(source=source),
                          path=source)
    header_line = lines[0][1]
    delimiter = max([",", ";", "\t"], key=header_line.count)
    rows = list(csv.reader(io.StringIO("\n".join(ln for _, ln in lines)), delimiter=delimiter))
    header = [h.strip() for h in rows[0]]
    index = _header_index(header, source)
    if "x" in index and "col" in index:
        raise ResectError(N_("{source}: give either x, y (mm) or col, row (pixels), not both").format(
            source=source), path=source, field="x")
    unit = "mm" if "x" in index else "px"
    img_cols = ("x", "y") if unit == "mm" else ("col", "row")
    for col in ("id",) + img_cols + _REQUIRED_GROUND:
        if col not in index:
            raise ResectError(N_("{source}: missing column {column!r} (header: {header})").format(
                source=source, column=col, header=", ".join(header)), path=source, field=col)
    has_isig = "sx" in index or "sy" in index
    has_gsig = any(c in index for c in ("sX", "sY", "sZ"))
    ids, image, ground, isig, gsig, roles = [], [], [], [], [], []
    for (lineno, _), row in zip(lines[1:], rows[1:]):
        if len(row) < len(header):
            raise ResectError(N_("{source}, line {line}: {n} fields, the header has {header}").format(
                source=source, line=lineno, n=len(row), header=len(header)), path=source)
        pid = row[index["id"]].strip()
        if not pid:
            raise ResectError(N_("{source}, line {line}: empty id").format(source=source, line=lineno),
                              path=source, field="id")

        def num(col, default=None, _row=row, _pid=pid, _ln=lineno):
            if col not in index:
                return default
            cell = _row[index[col]].strip()
            if cell == "" and default is not None:
                return default
            try:
                value = float(cell)
            except ValueError:
                raise ResectError(N_("{source}, line {line}, point {id}: {column} is not a number "
                                     "({cell!r})").format(source=source, line=_ln, id=_pid, column=col,
                                                          cell=cell),
                                  point=_pid, field=col, path=source) from None
            if not math.isfinite(value):
                raise ResectError(N_("{source}, line {line}, point {id}: {column} is not finite "
                                     "({cell!r})").format(source=source, line=_ln, id=_pid, column=col,
                                                          cell=cell),
                                  point=_pid, field=col, path=source)
            return value

        ids.append(pid)
        image.append([num(c) for c in img_cols])
        ground.append([num(c) for c in _REQUIRED_GROUND])
        if has_isig:
            sx = num("sx", num("sy", 1.0))
            isig.append([sx, num("sy", sx)])
        if has_gsig:
            gsig.append([num("sX", 0.0), num("sY", 0.0), num("sZ", 0.0)])
        roles.append(parse_use(row[index["use"]], f"{source}, line {lineno}, point {pid}, use")
                     if "use" in index else CONTROL)
    if not ids:
        raise ResectError(N_("{source}: no points after the header").format(source=source), path=source)
    return ControlPoints(ids=ids, image=np.array(image), ground=np.array(ground), unit=unit,
                         image_sigma=np.array(isig) if has_isig else None,
                         ground_sigma=np.array(gsig) if has_gsig else None, roles=roles)


def _header_index(header, source):
    """Map canonical column names to positions; x/y vs X/Y are told apart by case."""
    canonical = {"id": "id", "name": "id", "point": "id", "col": "col", "column": "col",
                 "row": "row", "use": "use", "role": "use", "sx": "sx", "sy": "sy"}
    index = {}
    for k, h in enumerate(header):
        low = h.lower()
        if h in ("x", "y", "X", "Y", "Z", "z", "sX", "sY", "sZ"):
            name = {"z": "Z"}.get(h, h)
        elif low in ("sx", "sy") and h not in ("sx", "sy"):
            name = "s" + h[1].upper()
        elif low in ("e", "east", "easting", "lon", "longitude"):
            name = "X"
        elif low in ("n", "north", "northing", "lat", "latitude"):
            name = "Y"
        elif low in ("h", "height", "elevation", "alt", "altitude"):
            name = "Z"
        else:
            name = canonical.get(low)
        if name is None:
            continue  # extra columns (labels, notes) are allowed
        if name in index:
            raise ResectError(N_("{source}: column {column!r} appears twice").format(source=source, column=h),
                              path=source, field=h)
        index[name] = k
    return index


def write_csv(points: ControlPoints, path_or_buffer) -> None:
    """Write a GCP CSV (the inverse of :func:`read_csv`)."""
    img = ("x", "y") if points.unit == "mm" else ("col", "row")
    header = ["id", *img, "X", "Y", "Z"]
    if points.image_sigma is not None:
        header += ["sx", "sy"]
    if points.ground_sigma is not None:
        header += ["sX", "sY", "sZ"]
    header.append("use")
    use_word = {CONTROL: "1", UNUSED: "0", CHECK: "check"}
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(header)
    for k, pid in enumerate(points.ids):
        row = [pid, *map(repr, points.image[k].tolist()), *map(repr, points.ground[k].tolist())]
        if points.image_sigma is not None:
            row += list(map(repr, points.image_sigma[k].tolist()))
        if points.ground_sigma is not None:
            row += list(map(repr, points.ground_sigma[k].tolist()))
        row.append(use_word[points.roles[k]])
        w.writerow(row)
    if hasattr(path_or_buffer, "write"):
        path_or_buffer.write(out.getvalue())
    else:
        from .atomic import write_text_atomic

        write_text_atomic(path_or_buffer, out.getvalue())
