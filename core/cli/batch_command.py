"""``resect solve-batch``: many images' control in one CSV, solved by :func:`.batch.solve_batch`.

Input: the GCP CSV of ``resect solve`` (README, section Input files) plus an ``image`` column
(also ``photo``, ``img``, ``image_id``); the rows of an image form one block (contiguous).
Point ids need only be unique within an image.

Cameras: ``--camera`` (and the single-value options) for every image, and/or ``--cameras``:
a folder holding ``<image>.json`` (or ``<image stem>.json``) per image, or one JSON file
mapping image names to camera objects or to camera-file paths (relative to that file), with an
optional ``"*"`` entry for all other images.

Output (``-o``, written atomically; ``.json`` or ``--format json`` for JSON): one row per
image in input order — ``image, status, message, n_points, n_used, X, Y, Z``, the three angles
of ``--angles`` in ``--angle-unit``, their σ and the position's, ``sigma0`` (mm),
``iterations``.  JSON: a list of per-image report-like objects (the report JSON's keys where
they apply, plus ``image``, ``status`` and ``message``).  The file is read and solved in chunks
of ``--chunk-size`` images, so memory holds one chunk of input at a time.
Exit 0 when the results are written (failed images are reported in them, and counted on
stderr); 2 on bad input.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import sys
from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic
from ..batch import DEFAULT_CHUNK, solve_batch
from ..camera import Camera
from ..control import parse_csv
from ..errors import ResectError
from ..report import clean_json, covariance_in_unit
from ..rotation import angle_names
from ..version import __version__
from .options import add_angle_options, add_camera_options, camera_from_options

IMAGE_COLUMNS = ("image", "photo", "img", "image_id")


def register(subparsers) -> None:
    """Add ``solve-batch`` to the ``resect`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The top parser's subcommands.
    """
    p = subparsers.add_parser("solve-batch", help="solve many images' exterior orientations from one CSV")
    p.add_argument("gcps", metavar="GCPS.csv",
                   help="GCP CSV with an image column, one block of rows per image")
    add_camera_options(p)
    p.add_argument("--cameras", metavar="DIR_OR_JSON",
                   help="per-image cameras: a folder of <image>.json files, or a JSON object mapping "
                        "image names to cameras or camera files ('*' for the rest)")
    add_angle_options(p)
    p.add_argument("-o", "--output", required=True, metavar="RESULTS.csv|json",
                   help="results, one row (CSV) or object (JSON) per image, written atomically")
    p.add_argument("--format", choices=("csv", "json"), help="default: from the output's extension")
    p.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK, metavar="N",
                   help=f"images read and solved at a time (default {DEFAULT_CHUNK})")
    p.add_argument("--threads", type=int, metavar="N", help="worker threads (default: the CPU count)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (shown on a terminal)")
    p.set_defaults(handler=_command)


# ------------------------------------------------------------------------------ input
def read_blocks(path, chunk_size):
    """Read a many-image GCP CSV in chunks of whole images.

    Parameters
    ----------
    path : str or os.PathLike
        The GCP CSV with an image column (``image``, ``photo``, ``img`` or ``image_id``); each
        image's rows form one contiguous block.
    chunk_size : int
        The most images per chunk.

    Yields
    ------
    chunk : list of (str, ControlPoints)
        Image names and their control points, in file order.
    consumed : int
        Bytes of the file read so far (for a progress bar).

    Raises
    ------
    ResectError
        An unreadable or empty file, no image column, an empty image name, an image's rows
        split into two blocks, or a bad row (the message keeps the file's line number).
    """
    try:
        fh = open(path, encoding="utf-8-sig", newline="")
    except OSError as exc:
        raise ResectError(f"{path}: cannot read control file ({exc.strerror})", path=str(path)) from None
    with fh:
        header, header_no, delimiter, col = None, 0, ",", None
        block, block_lines, name = [], [], None
        seen = set()
        chunk = []
        consumed = 0
        for lineno, line in enumerate(_lines(fh, path), 1):
            consumed += len(line.encode("utf-8")) + 1
            text = line.rstrip("\r\n")
            if not text.strip() or text.lstrip().startswith("#"):
                continue
            if header is None:
                header, header_no = text, lineno
                delimiter = max([",", ";", "\t"], key=text.count)
                cells = [h.strip().lower() for h in next(csv.reader([text], delimiter=delimiter))]
                col = next((cells.index(c) for c in IMAGE_COLUMNS if c in cells), None)
                if col is None:
                    raise ResectError(f"{path}: missing column 'image' (the image each point is measured "
                                      "in)", path=str(path), field="image")
                continue
            cells = next(csv.reader([text], delimiter=delimiter))
            image = cells[col].strip() if col < len(cells) else ""
            if not image:
                raise ResectError(f"{path}, line {lineno}: empty image name", path=str(path), field="image")
            if image != name:
                if block:
                    chunk.append((name, _parse_block(path, header, header_no, block, block_lines, name)))
                    if len(chunk) >= chunk_size:
                        yield chunk, consumed
                        chunk = []
                if image in seen:
                    raise ResectError(f"{path}, line {lineno}: image {image!r} appears again after other "
                                      "images; keep each image's rows in one block", path=str(path),
                                      field="image")
                seen.add(image)
                name, block, block_lines = image, [], []
            block.append(text)
            block_lines.append(lineno)
        if header is None:
            raise ResectError(f"{path}: the file is empty (no header, no points)", path=str(path))
        if block:
            chunk.append((name, _parse_block(path, header, header_no, block, block_lines, name)))
        if not chunk and not seen:
            raise ResectError(f"{path}: no points after the header", path=str(path))
        if chunk:
            yield chunk, consumed


def _lines(fh, path):
    try:
        yield from fh
    except UnicodeDecodeError:
        raise ResectError(f"{path}: not UTF-8 text", path=str(path)) from None


def _parse_block(path, header, header_no, rows, linenos, image):
    """One image's rows through :func:`.control.parse_csv`; messages keep the file's line numbers."""
    try:
        return parse_csv("\n".join([header] + rows), source=f"{path}, image {image}")
    except ResectError as exc:
        numbers = [header_no] + linenos

        def fix(m):
            k = int(m.group(1))
            return f", line {numbers[k - 1] if 0 < k <= len(numbers) else k}"

        raise ResectError(re.sub(r", line (\d+)", fix, str(exc)), point=exc.point, field=exc.field,
                          path=str(path), code=exc.code) from None


# ---------------------------------------------------------------------------- cameras
class CameraMap:
    """image name → Camera, from ``--cameras`` (folder or JSON mapping) and the default camera.

    Parameters
    ----------
    spec : str or None
        ``--cameras``: a folder of ``<image>.json`` / ``<image stem>.json`` files, or a JSON
        file mapping image names to camera objects or camera-file paths (relative to it), with
        an optional ``"*"`` entry for the other images.
    default : Camera or None
        The camera of images the folder or mapping does not name.

    Raises
    ------
    ResectError
        ``spec`` is neither a folder nor a readable JSON object, or a camera in it is bad.
        Calling the map with an image that has no camera raises too.
    """

    def __init__(self, spec, default):
        self.default = default
        self.folder = None
        self.mapping = {}
        self._cache = {}
        if spec is None:
            return
        p = Path(spec)
        if p.is_dir():
            self.folder = p
        elif p.is_file():
            try:
                data = json.loads(p.read_text(encoding="utf-8-sig"))
            except (OSError, UnicodeDecodeError) as exc:
                raise ResectError(f"{p}: cannot read cameras file ({exc})", path=str(p)) from None
            except json.JSONDecodeError as exc:
                raise ResectError(f"{p}: not valid JSON (line {exc.lineno}: {exc.msg})",
                                  path=str(p)) from None
            if not isinstance(data, dict):
                raise ResectError(f"{p}: must be a JSON object mapping image names to cameras", path=str(p))
            for image, entry in data.items():
                if isinstance(entry, str):
                    self.mapping[image] = self._load(p.parent / entry)
                else:
                    self.mapping[image] = Camera.from_dict(entry, source=f"{p}, camera of {image!r}")
            self.default = self.mapping.pop("*", self.default)
        else:
            raise ResectError(f"--cameras: {spec}: no such folder or file", path=str(spec), field="cameras")

    def _load(self, path):
        key = os.path.abspath(path)
        if key not in self._cache:
            self._cache[key] = Camera.from_json(path)
        return self._cache[key]

    def __call__(self, image):
        if image in self.mapping:
            return self.mapping[image]
        if self.folder is not None:
            for name in (image, Path(image).stem):
                cand = self.folder / f"{name}.json"
                if cand.is_file():
                    return self._load(cand)
        if self.default is None:
            raise ResectError(f"image {image}: no camera (not in --cameras, and no --camera or "
                              "--focal-length)", field="camera")
        return self.default


# ----------------------------------------------------------------------------- output
def _csv_header(conv, unit):
    names = angle_names(conv)
    return (["image", "status", "message", "n_points", "n_used", "X", "Y", "Z", *names, "sX", "sY", "sZ",
             *(f"s_{a}" for a in names), "sigma0", "iterations"])


def _num(x):
    x = float(x)
    return repr(x) if np.isfinite(x) else ""


def _csv_rows(images, points, res, conv, unit):
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    ang = res.angles(conv, unit)
    ang_s = res.angles_std(conv, unit)
    pos_s = res.position_std
    for b, image in enumerate(images):
        w.writerow([image, res.status[b], res.messages[b], len(points[b]), int(res.n_used[b]),
                    *map(_num, res.position[b]), *map(_num, ang[b]), *map(_num, pos_s[b]),
                    *map(_num, ang_s[b]), _num(res.sigma0[b]), int(res.iterations[b])])
    return out.getvalue()


def _json_items(images, points, cams, res, conv, unit):
    names = angle_names(conv)
    ang = res.angles(conv, unit)
    ang_s = res.angles_std(conv, unit)
    cov = res.elements_covariance(conv)
    items = []
    for b, image in enumerate(images):
        pts = points[b]
        ok = bool(res.ok[b])
        residuals = []
        for k, pid in enumerate(pts.ids):
            v = res.residuals[b, k]
            residuals.append({"id": pid, "vx": v[0], "vy": v[1], "v": float(np.hypot(*v)),
                              "use": pts.roles[k]})
        items.append(clean_json({
            "image": image, "status": str(res.status[b]), "message": res.messages[b],
            "resect_version": __version__, "method": "collinearity", "converged": ok,
            "iterations": int(res.iterations[b]), "n_points": len(pts), "n_used": int(res.n_used[b]),
            "position": res.position[b], "position_std": res.position_std[b],
            "rotation_matrix": res.rotation[b],
            "angles": {"convention": conv, "unit": unit, **dict(zip(names, ang[b]))},
            "angles_std": {"convention": conv, "unit": unit, **dict(zip(names, ang_s[b]))},
            "sigma0": res.sigma0[b], "parameters": ["Xs", "Ys", "Zs", *names],
            "covariance": covariance_in_unit(cov[b], unit) if ok else None,
            "residuals": residuals, "camera": cams[b].to_dict(),
        }))
    return items


# ---------------------------------------------------------------------------- command
def _command(args) -> int:
    fmt = args.format or ("json" if str(args.output).lower().endswith(".json") else "csv")
    has_default = bool(args.camera or args.focal_length is not None)
    default = camera_from_options(args) if has_default else None
    if default is None and args.cameras is None:
        raise ResectError("camera: give --camera CAMERA.json, --focal-length or --cameras",
                          field="focal_length")
    cameras = CameraMap(args.cameras, default)
    if args.chunk_size < 1:
        raise ResectError("--chunk-size: must be at least 1", field="chunk_size")
    bar = None
    if not args.no_progress and sys.stderr.isatty():
        try:
            from tqdm import tqdm

            bar = tqdm(total=os.path.getsize(args.gcps), unit="B", unit_scale=True, desc="solve-batch",
                       file=sys.stderr)
        except ImportError:
            bar = None
    parts = [",".join(_csv_header(args.angles, args.angle_unit)) + "\n"] if fmt == "csv" else []
    items = []
    counts = {}
    done_bytes = 0
    try:
        for chunk, consumed in read_blocks(args.gcps, args.chunk_size):
            images = [name for name, _ in chunk]
            points = [p for _, p in chunk]
            cams = [cameras(name) for name in images]
            res = _solve_chunk(points, cams, args.threads)
            for s in res.status:
                counts[s] = counts.get(s, 0) + 1
            if fmt == "csv":
                parts.append(_csv_rows(images, points, res, args.angles, args.angle_unit))
            else:
                items += _json_items(images, points, cams, res, args.angles, args.angle_unit)
            if bar is not None:
                bar.update(consumed - done_bytes)
                bar.set_postfix(images=sum(counts.values()), refresh=False)
            done_bytes = consumed
    finally:
        if bar is not None:
            bar.close()
    text = "".join(parts) if fmt == "csv" else json.dumps(items, indent=1, ensure_ascii=False) + "\n"
    write_text_atomic(args.output, text)
    total = sum(counts.values())
    failed = total - counts.get("converged", 0)
    summary = ", ".join(f"{k}: {v}" for k, v in sorted(counts.items()) if k != "converged")
    print(f"resect: {total - failed} of {total} images solved" + (f"; failed — {summary}" if failed else ""),
          file=sys.stderr)
    return 0


def _solve_chunk(points, cams, threads):
    """Pad one chunk's images to a common n (NaN, masked) and solve them together."""
    units = {p.unit for p in points}
    if len(units) > 1:
        raise ResectError("control points: mixed image units in one file", field="x")
    unit = units.pop()
    n = max(len(p) for p in points)
    B = len(points)
    xy = np.full((B, n, 2), np.nan)
    gr = np.full((B, n, 3), np.nan)
    mask = np.zeros((B, n), dtype=bool)
    for b, p in enumerate(points):
        k = len(p)
        xy[b, :k], gr[b, :k], mask[b, :k] = p.image, p.ground, p.used
    if unit == "px":
        for cam in set(cams):
            if not cam.has_pixel_geometry:
                raise ResectError("camera: pixel coordinates (col, row) need pixel_size, width and height",
                                  field="pixel_size")
    one = cams[0] if all(c is cams[0] for c in cams) else cams
    return solve_batch(xy, gr, one, mask=mask, unit=unit, threads=threads, chunk_size=max(1, min(B, 8192)))
