"""``resect solve-batch``: many images' control in one CSV, solved by :func:`.batch.solve_batch`.

Input: the GCP CSV of ``resect solve`` (README, section Input files) plus an ``image`` column
(also ``photo``, ``img``, ``image_id``); the rows of an image form one block (contiguous).
Point ids need only be unique within an image.

Cameras: ``--camera`` (and the single-value options) for every image, and/or ``--cameras``:
a folder holding ``<image>.json`` (or ``<image stem>.json``) per image, or one JSON file
mapping image names to camera objects or to camera-file paths (relative to that file), with an
optional ``"*"`` entry for all other images.

Output (``-o``, written atomically; ``.csv``, ``.json`` or ``--format``; another extension is
refused): one row per image in input order — ``image, status, message, n_points, n_used, X, Y,
Z``, the three angles of ``--angles`` in its order, named with ``--angle-unit`` (``phi_deg``),
their σ and the position's, ``sigma0`` (mm), ``iterations``, then ``warnings`` (the image's
warning codes, ``;``-separated) and ``suspect`` (the blunder point's id).  JSON: a list of
per-image report-like objects, one per line (the report JSON's keys where they apply, its
``warnings`` among them, plus ``image``, ``status`` and ``message``).  ``--crs``, ``--frame``
and ``--robust`` as ``solve`` takes them (:mod:`.batch_pipeline`).

The file is read (:mod:`..batch_csv`, in bulk), solved and written in chunks of
``--chunk-size`` images: memory holds one chunk at a time, and the output grows in a temporary
file beside the target that replaces it at the end.  ``--engine``: the compiled engine (numba,
the ``fast`` extra; its kernels compiled once per environment into a disk cache) or numpy;
``auto`` picks by the input's size and whether the kernels are compiled already
(:func:`choose_engine`).
Exit 0 when the results are written (failed images are reported in them, and counted on
stderr); 2 on bad input.
"""

from __future__ import annotations

import json
import os
import sys
from importlib.util import find_spec
from pathlib import Path

import numpy as np

from ..atomic import open_atomic
from ..background import Behind, ahead
from ..batch import DEFAULT_CHUNK
from ..batch.jit_cache import environment_dir, kernels_are_warm, notice, start_numba_without_scipy
from ..batch.readouts import batch_angles_std
from ..batch.statuses import _MESSAGES, STATUSES
from ..batch_csv import read_chunks
from ..camera import Camera
from ..control import ROLES
from ..errors import ResectError
from ..i18n import N_, translate_message
from ..report import clean_json
from ..rotation import angle_names, to_unit
from ..version import __version__
from .batch_pipeline import (
    WARNING_COLUMNS,
    Pipeline,
    add_options,
    append_cells,
    csv_cell,
    output_format,
    warning_cells,
    warning_parts,
)
from .options import add_angle_options, add_camera_options, camera_from_options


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
    add_options(p)
    p.add_argument("-o", "--output", required=True, metavar="RESULTS.csv|json",
                   help="results, one row (CSV) or object (JSON) per image, written atomically")
    p.add_argument("--format", choices=("csv", "json"),
                   help="default: from the output's extension, .csv or .json (any other is refused)")
    p.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK, metavar="N",
                   help=f"images read and solved at a time (default {DEFAULT_CHUNK})")
    p.add_argument("--threads", type=int, metavar="N",
                   help="solver threads (default: the CPU count less two, at least one: the reader and "
                        "the writer run in threads of their own)")
    p.add_argument("--engine", choices=("auto", "numpy", "numba"), default="auto",
                   help="the compiled engine (numba) or numpy; the same results (default: auto, the "
                        "compiled one for inputs over 256 kB once it is compiled, over 24 MB before)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (shown on a terminal)")
    p.set_defaults(handler=_command)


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
            # listed once: a lookup per image without a file-system call for every image
            try:
                self._listing = set(os.listdir(p))
            except OSError as exc:
                raise ResectError(N_("--cameras: {spec}: cannot list the folder ({strerror})").format(
                                      spec=spec, strerror=exc.strerror),
                                  path=str(spec), field="cameras") from None
            self._lower = {n.lower() for n in self._listing}
        elif p.is_file():
            try:
                data = json.loads(p.read_text(encoding="utf-8-sig"))
            except (OSError, UnicodeDecodeError) as exc:
                raise ResectError(N_("{path}: cannot read cameras file ({reason})").format(
                                      path=p, reason=exc), path=str(p)) from None
            except json.JSONDecodeError as exc:
                raise ResectError(N_("{path}: not valid JSON (line {lineno}: {reason})").format(
                                      path=p, lineno=exc.lineno, reason=exc.msg), path=str(p)) from None
            if not isinstance(data, dict):
                raise ResectError(N_("{path}: must be a JSON object mapping image names to cameras").format(
                                      path=p), path=str(p))
            for image, entry in data.items():
                if isinstance(entry, str):
                    self.mapping[image] = self._load(p.parent / entry)
                else:
                    source = N_("{path}, camera of {image!r}").format(path=p, image=image)
                    self.mapping[image] = Camera.from_dict(entry, source=source)
            self.default = self.mapping.pop("*", self.default)
        else:
            raise ResectError(N_("--cameras: {spec}: no such folder or file").format(spec=spec),
                              path=str(spec), field="cameras")

    @property
    def single(self):
        """The camera of every image when nothing names per-image cameras, else None."""
        return self.default if self.folder is None and not self.mapping else None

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
                file = f"{name}.json"
                # an exact name in the listing, or one differing in case only (a file system that
                # ignores case finds it, one that does not refuses it)
                if file in self._listing or file.lower() in self._lower:
                    cand = self.folder / file
                    if cand.is_file():
                        return self._load(cand)
        if self.default is None:
            raise ResectError(N_("image {image}: no camera (not in --cameras, and no --camera or "
                                 "--focal-length)").format(image=image), field="camera")
        return self.default




# ----------------------------------------------------------------------------- output
def _csv_header(conv, unit="deg"):
    names = [f"{a}_{unit}" for a in angle_names(conv)]  # the convention's order, the unit named
    return (["image", "status", "message", "n_points", "n_used", "X", "Y", "Z", *names, "sX", "sY", "sZ",
             *(f"s_{a}" for a in names), "sigma0", "iterations", *WARNING_COLUMNS])


def _status_cells(status):
    """``status,message`` per image: one lookup per distinct status."""
    names, inverse = np.unique(status, return_inverse=True)
    cells = np.array([f"{s},{csv_cell(_MESSAGES[s])}" for s in names.tolist()], dtype=object)
    return cells[inverse]


def csv_rows(chunk, res, conv, unit, writer=None) -> bytes:
    """The CSV rows of one chunk (the columns of :func:`_csv_header`), built column-wise.

    Every number is written as ``repr`` writes it (the shortest text that reads back to the same
    float), non-finite ones as empty cells.  ``writer``: the compiled row writer
    (:func:`.batch.kernel_csv.writer`: Ryū's shortest digits, the same bytes as ``repr``), else
    the rows go through one ``repr`` of a nested list cut into lines (no Python loop per number).
    """
    B = len(chunk)
    if B == 0:
        return b""
    ang_s = batch_angles_std(res.rotation, res.covariance, conv, unit)
    numbers = np.concatenate([res.position, res.angles(conv, unit), res.position_std, ang_s,
                              res.sigma0[:, None]], axis=1)
    names = chunk.names
    if any(c in "".join(names) for c in ',"\r\n'):
        names = [csv_cell(n) for n in names]
    if writer is not None:
        return _compiled_rows(writer, numbers, chunk, res, names)
    table = np.empty((B, 16), dtype=object)
    table[:, 0] = chunk.n_points.tolist()
    table[:, 1] = res.n_used.tolist()
    table[:, 2:15] = numbers
    table[:, 15] = res.iterations.tolist()
    text = repr(table.tolist())[2:-2].replace(", ", ",")  # "[[8, 8, 1.5, …], [8, …]]" unbracketed
    if not np.isfinite(numbers).all():
        text = text.replace("-inf", "").replace("inf", "").replace("nan", "")
    rows = text.split("],[")
    lines = "\n".join(map(",".join, zip(names, _status_cells(res.status).tolist(), rows))) + "\n"
    return append_cells(lines.encode("utf-8"), warning_cells(chunk, res))  # the warnings, last


def _byte_table(cells):
    """Byte strings as one uint8 array and the (len + 1,) offsets of each in it."""
    blob = np.frombuffer(b"".join(cells), dtype=np.uint8)
    return blob, np.cumsum([0] + [len(c) for c in cells]).astype(np.int64)


_CELLS = None


def _compiled_rows(writer, numbers, chunk, res, names):
    global _CELLS
    if _CELLS is None:  # "status,message" per status, in STATUSES order
        cells = [f"{s},{csv_cell(_MESSAGES[s])}".encode() for s in STATUSES]
        _CELLS = (*_byte_table(cells), max(len(c) for c in cells))
    cells, cell_off, cell_max = _CELLS
    blob = "\n".join(names).encode("utf-8")  # names hold no line ends
    b = np.frombuffer(blob, dtype=np.uint8)
    nl = np.flatnonzero(b == 10)
    name_s = np.concatenate([[0], nl + 1]).astype(np.int64)
    name_e = np.concatenate([nl, [len(b)]]).astype(np.int64)
    num = np.ascontiguousarray(numbers)
    ints = np.stack([chunk.n_points, res.n_used, res.iterations], axis=1).astype(np.int64)
    code = np.argmax(res.status[:, None] == np.asarray(STATUSES), axis=1).astype(np.int64)
    codes, wcode, ids = warning_parts(chunk, res)
    wcells, wcell_off = _byte_table(codes)
    extra, extra_off = _byte_table(list(ids.values()))
    extra_s = np.zeros(len(num), dtype=np.int64)
    extra_e = np.zeros(len(num), dtype=np.int64)
    rows = np.fromiter(ids, dtype=np.int64, count=len(ids))
    extra_s[rows], extra_e[rows] = extra_off[:-1], extra_off[1:]
    longest = (cell_max + 3 * 20 + num.shape[1] * 25 + 16 + max(map(len, codes))
               + max(map(len, ids.values()), default=0))
    out = np.empty(len(b) + len(num) * longest, dtype=np.uint8)
    n = writer(num, num.view(np.uint64), ints, b, name_s, name_e, code, cells, cell_off,
               wcode.astype(np.int64), wcells, wcell_off, extra, extra_s, extra_e, out)
    return out[:n]


def json_items(chunk, cams, res, conv, unit, more=None) -> str:
    """The JSON objects of one chunk, one per line, each ``,``-separated (the report JSON's keys
    where they apply, plus ``image``, ``status`` and ``message``; non-finite numbers null)."""
    B = len(chunk)
    if B == 0:
        return ""
    names = angle_names(conv)
    ang = res.angles(conv, unit).tolist()
    ang_s = batch_angles_std(res.rotation, res.covariance, conv, unit).tolist()
    ok = res.ok
    scale = np.ones(6)
    scale[3:] = to_unit(1.0, unit)
    cov = (res.elements_covariance(conv) * np.outer(scale, scale)).tolist()
    pos, pos_s, rot = res.position.tolist(), res.position_std.tolist(), res.rotation.tolist()
    res_xy = res.residuals
    v = np.hypot(res_xy[..., 0], res_xy[..., 1]).tolist()
    vx, vy = res_xy[..., 0].tolist(), res_xy[..., 1].tolist()
    status, s0 = res.status.tolist(), res.sigma0.tolist()
    its, n_used = res.iterations.tolist(), res.n_used.tolist()
    roles = chunk.roles
    camera_json = {}
    parameters = ["Xs", "Ys", "Zs", *names]
    out = []
    for b in range(B):
        k = int(chunk.n_points[b])
        cam = cams[b]
        if id(cam) not in camera_json:
            camera_json[id(cam)] = cam.to_dict()
        ids = chunk.ids(b)
        item = {
            "image": chunk.names[b], "status": status[b], "message": _MESSAGES[status[b]],
            "resect_version": __version__, "method": "collinearity", "converged": bool(ok[b]),
            "iterations": its[b], "n_points": k, "n_used": n_used[b], "position": pos[b],
            "position_std": pos_s[b], "rotation_matrix": rot[b],
            "angles": {"convention": conv, "unit": unit, **dict(zip(names, ang[b]))},
            "angles_std": {"convention": conv, "unit": unit, **dict(zip(names, ang_s[b]))},
            "sigma0": s0[b], "parameters": parameters, "covariance": cov[b] if ok[b] else None,
            "residuals": [{"id": ids[j], "vx": vx[b][j], "vy": vy[b][j], "v": v[b][j],
                           "use": ROLES[roles[b, j]]} for j in range(k)],
            "camera": camera_json[id(cam)],
            "warnings": [n.to_dict() for n in res.notes(b, ids)],
        }
        if more is not None:
            item.update(more(b))
        out.append(item)
    strings = list(chunk.names) + [i for b in range(B) for i in chunk.ids(b)]
    if any(t in s for s in strings for t in ("NaN", "Infinity")):
        # a name holding the words json.dumps writes for non-finite numbers: clean them one by one
        return ",\n".join(json.dumps(clean_json(item), ensure_ascii=False) for item in out)
    text = ",\n".join(json.dumps(item, ensure_ascii=False) for item in out)
    # json.dumps writes non-finite floats as NaN / Infinity; the report JSON has null there
    return text.replace("-Infinity", "null").replace("Infinity", "null").replace("NaN", "null")


class _Output:
    """The results file, written as it grows (atomically: nothing replaces it until the end)."""

    def __init__(self, fh, fmt, conv, unit, writer=None):
        self.fh, self.fmt, self.conv, self.unit, self.writer = fh, fmt, conv, unit, writer
        self.first = True
        if fmt == "csv":
            fh.write((",".join(_csv_header(conv, unit)) + "\n").encode("utf-8"))
        else:
            fh.write(b"[\n")

    def add(self, chunk, cams, res, more=None):
        if self.fmt == "csv":
            self.fh.write(csv_rows(chunk, res, self.conv, self.unit, self.writer))
            return
        text = json_items(chunk, cams, res, self.conv, self.unit, more)
        if text:
            self.fh.write((("" if self.first else ",\n") + text).encode("utf-8"))
            self.first = False

    def close(self):
        if self.fmt == "json":
            self.fh.write(b"\n]\n" if not self.first else b"]\n")


# ---------------------------------------------------------------------------- command
def _command(args) -> int:
    fmt = output_format(args)
    pipeline = Pipeline(args)
    has_default = bool(args.camera or args.focal_length is not None)
    default = camera_from_options(args) if has_default else None
    if default is None and args.cameras is None:
        raise ResectError(N_("camera: give --camera CAMERA.json, --focal-length or --cameras"),
                          field="focal_length")
    cameras = CameraMap(args.cameras, default)
    if args.chunk_size < 1:
        raise ResectError(N_("--chunk-size: must be at least 1"), field="chunk_size")
    if args.threads is not None and args.threads < 1:
        raise ResectError(N_("--threads: must be at least 1"), field="threads")
    engine = choose_engine(args.engine, args.gcps)
    if engine == "numba" and not kernels_are_warm():
        notice(N_("compiling the batch kernels for this environment (once; about 30 s) into {folder}").format(
            folder=environment_dir()))
    if engine == "numba" and getattr(args, "own_process", False):
        start_numba_without_scipy()  # the console script's process runs resect's kernels only
    threads = args.threads or solver_threads()
    bar = _progress(args)
    counts, warned = {}, {}
    try:
        with open_atomic(args.output) as fh:
            writer = _row_writer() if engine == "numba" and fmt == "csv" else None
            out = _Output(fh, fmt, args.angles, args.angle_unit, writer)
            done = images = 0
            # the next chunk read and the last one written while this one is solved (the
            # compiled scanner, solver and row writer release the GIL)
            chunks = read_chunks(args.gcps, args.chunk_size, compiled=engine == "numba")

            def write(chunk, cams, res, more):  # and count, in the writer's thread: the solve waits less
                out.add(chunk, cams, res, more)
                for code in filter(None, ";".join(res.warning_codes.tolist()).split(";")):
                    warned[code] = warned.get(code, 0) + 1
                for s, c in zip(*np.unique(res.status, return_counts=True)):
                    counts[str(s)] = counts.get(str(s), 0) + int(c)

            with Behind(write) as behind:
                for chunk in ahead(chunks):
                    one = cameras.single
                    cams = [one] * len(chunk) if one is not None else [cameras(name) for name in chunk.names]
                    res, placed = pipeline.solve(chunk, cams, one, threads, engine)
                    behind.call(chunk, cams, res, pipeline.more(placed))
                    images += len(chunk)
                    if bar is not None:
                        bar.update(chunk.consumed - done)
                        bar.set_postfix(images=images, refresh=False)
                    done = chunk.consumed
            out.close()
    finally:
        if bar is not None:
            bar.close()
    total = sum(counts.values())
    failed = total - counts.get("converged", 0)
    summary = ", ".join(f"{k}: {v}" for k, v in sorted(counts.items()) if k != "converged")
    failures = N_("; failed — {summary}").format(summary=summary) if failed else ""
    solved = N_("{solved} of {total} images solved{failures}").format(solved=total - failed, total=total,
                                                                      failures=failures)
    print(f"resect: {translate_message(solved)}", file=sys.stderr)
    if warned:
        with_warnings = N_("images with warnings — {summary}").format(
            summary=", ".join(f"{k}: {v}" for k, v in sorted(warned.items())))
        print(f"resect: {translate_message(with_warnings)}", file=sys.stderr)
    if pipeline.robust:
        again = N_("{n} image(s) solved again robustly").format(n=pipeline.robust_count)
        print(f"resect: {translate_message(again)}", file=sys.stderr)
    return 0


def solver_threads() -> int:
    """The solver's threads by default: the CPU count less the reader's and the writer's (they
    run beside it), at least one.  On two cores a second solver thread gains no time and costs
    CPU (measured: whole runs 10 % slower with it when the machine is busy)."""
    return max(1, (os.cpu_count() or 1) - 2)


def _row_writer():
    import numba

    from ..batch import kernel_csv

    return kernel_csv.writer(numba)


def _progress(args):
    if args.no_progress or not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=os.path.getsize(args.gcps), unit="B", unit_scale=True, desc="solve-batch",
                file=sys.stderr)


# the compiled engine for inputs from this size when its kernels are in the disk cache (a fresh
# process pays ≈ 0.5 s to import numba and load them), and when they would compile first
# (≈ 30 s once per environment: the size of about 50,000 images of 8 points)
WARM_FROM_BYTES = 256 << 10
COLD_FROM_BYTES = 24 << 20


def choose_engine(engine, path) -> str:
    """``--engine``: ``auto`` is the compiled engine (numba) when it is installed and the input
    is at least :data:`WARM_FROM_BYTES` with the kernels in the disk cache, or
    :data:`COLD_FROM_BYTES` without (RESECT_BATCH_ENGINE=numpy forces numpy)."""
    if engine != "auto":
        return engine
    if os.environ.get("RESECT_BATCH_ENGINE") == "numpy" or find_spec("numba") is None:
        return "numpy"
    try:
        size = os.path.getsize(path)
    except OSError:
        return "numpy"  # the reader names the problem
    warm = kernels_are_warm()
    return "numba" if size >= (WARM_FROM_BYTES if warm else COLD_FROM_BYTES) else "numpy"
