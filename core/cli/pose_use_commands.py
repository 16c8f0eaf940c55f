"""``resect project``, ``monoplot``, ``footprint`` and ``ortho``: a solved pose put to use.

Each reads a report JSON (``resect solve --format json``); coordinates are in the report's
CRS (easting/longitude first), heights in its height system.  Outputs are written atomically;
bad input exits 2 with one line and leaves nothing behind.
"""

from __future__ import annotations

import csv
import io
import math
import sys

from ..atomic import write_bytes_atomic
from ..errors import ResectError
from ..i18n import N_, translate_message
from ..textfile import read_text

TABLE_FORMATS = """\
GROUND.csv (project): id,X,Y,Z in the report's CRS (also E/N/H, easting/northing/height).
IMAGE_POINTS.csv (monoplot): id,col,row (pixels of the raw image) or id,x,y (photo mm).
UTF-8; comma, semicolon or tab; '#' starts a comment; extra columns are ignored.
"""


def register(subparsers) -> None:
    """Add ``project``, ``monoplot``, ``footprint`` and ``ortho`` to the ``resect`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The top parser's subcommands.
    """
    import argparse
    import textwrap

    fmt = argparse.RawDescriptionHelpFormatter

    def para(text):
        return textwrap.fill(" ".join(text.split()), 88)
    p = subparsers.add_parser("project", help="ground points to pixels of the raw image through a pose",
                              description=para("Project ground points into the raw image (lens distortion "
                              "applied): id,X,Y,Z -> id,col,row,status (ok, behind_camera, outside_image)."),
                              epilog=TABLE_FORMATS, formatter_class=fmt)
    p.add_argument("report", metavar="REPORT.json", help="the pose: resect solve --format json")
    p.add_argument("ground", metavar="GROUND.csv", help="id,X,Y,Z in the report's CRS")
    p.add_argument("-o", "--output", metavar="FILE", help="CSV to write (atomically); default stdout")
    p.set_defaults(handler=_project_command)

    p = subparsers.add_parser("monoplot", help="image points to ground points on a DEM",
                              description=para("Intersect the rays of image points with a DEM: "
                              "id,col,row (or id,x,y in mm) -> id,X,Y,Z,status,sX,sY,sZ.  X, Y, Z in the "
                              "report's CRS; "
                              "sX, sY, sZ the 1σ (m, along east, north, up) from the pose's covariance and "
                              "--dem-sigma.  status: ok, above_horizon, off_dem, no_data, below_dem, "
                              "invalid."), epilog=TABLE_FORMATS, formatter_class=fmt)
    p.add_argument("report", metavar="REPORT.json", help="the pose: resect solve --format json")
    p.add_argument("points", metavar="IMAGE_POINTS.csv", help="id,col,row (pixels) or id,x,y (mm)")
    _dem_options(p, required=True)
    p.add_argument("-o", "--output", metavar="FILE", help="CSV to write (atomically); default stdout")
    p.set_defaults(handler=_monoplot_command)

    p = subparsers.add_parser("footprint", help="the image's footprint on a DEM or a level surface (GeoJSON)",
                              description=para("The polygon where the image border's rays meet the DEM (or, "
                              "without --dem, the surface of the control's mean height or --height), and "
                              "the camera point: a GeoJSON FeatureCollection in the report's CRS."),
                              formatter_class=fmt)
    p.add_argument("report", metavar="REPORT.json", help="the pose: resect solve --format json")
    _dem_options(p, required=False)
    p.add_argument("--height", type=float, metavar="Z", help="without --dem: the ground's height (report's "
                   "CRS); default the control's mean height, from the report")
    p.add_argument("--samples", type=int, default=16, metavar="N", help="border points per side (default 16)")
    p.add_argument("--max-distance", type=float, metavar="M", help="without --dem: cut rays that do not come "
                   "down to the surface at this distance (default 50 × the camera's height above it)")
    p.add_argument("-o", "--output", metavar="FILE", help="GeoJSON to write (atomically); default standard "
                   "output")
    p.set_defaults(handler=_footprint_command)

    p = subparsers.add_parser("ortho", help="orthorectify the image onto a DEM (Cloud-Optimised GeoTIFF)",
                              description=para("Resample the raw image onto a map grid of the report's CRS "
                              "through the DEM: the image's bands plus a last band, 1 = ground seen, 2 = "
                              "ground hidden behind terrain, no data elsewhere.  Tiled, compressed, with "
                              "overviews."), formatter_class=fmt)
    p.add_argument("image", metavar="IMAGE", help="the raw image the report's pose belongs to")
    p.add_argument("report", metavar="REPORT.json", help="the pose: resect solve --format json")
    _dem_options(p, required=True)
    p.add_argument("--resolution", type=float, metavar="M", help="ground pixel in metres (default: the "
                   "image's median ground sampling distance, coarser if the footprint would take more "
                   "map pixels than the image has)")
    p.add_argument("--compress", default="DEFLATE", metavar="NAME",
                   help="GeoTIFF compression: DEFLATE (default), ZSTD, LZW, …")
    p.add_argument("-o", "--output", metavar="ortho.tif", required=True, help="the GeoTIFF to write")
    p.set_defaults(handler=_ortho_command)


def _dem_options(p, required):
    p.add_argument("--dem", metavar="DEM.tif", required=required,
                   help="the DEM: a GeoTIFF or any raster GDAL reads, in any CRS (heights converted to the "
                        "report's height system through PROJ when its CRS says which they are)")
    p.add_argument("--dem-sigma", type=float, metavar="M", help="the DEM's vertical accuracy (1σ, m), "
                   "propagated into sX, sY, sZ (default 0: not stated)")
    p.add_argument("--dem-crs", metavar="CRS", help="the DEM's CRS, overriding the file's (a compound "
                   "CRS such as EPSG:32632+5773 states that its heights are above the EGM96 geoid)")


# ---------------------------------------------------------------------------- handlers
_GROUPS = {"project": (("X", "Y", "Z"),), "monoplot": (("col", "row"), ("x", "y"))}  # the tables' columns


def _project_command(args) -> int:
    from ..pose import Pose
    from ..projection import project

    pose = Pose.from_report(args.report)
    ids, values = _read_table(args.ground, _GROUPS["project"], "ground points")
    pr = project(pose, values[0])
    _emit(args.output, _table(["id", "col", "row", "status"], ids, pr.pixels, pr.status))
    return 0


def _monoplot_command(args) -> int:
    from ..monoplot import intersect
    from ..pose import Pose

    pose = Pose.from_report(args.report)
    ids, (kind, xy) = _read_image_points(args.points)
    dem = _read_dem(args)
    _compile_notice(len(xy))
    g = intersect(pose, xy if kind == "px" else None, dem, photo=xy if kind == "mm" else None)
    _emit(args.output, _table(["id", "X", "Y", "Z", "status", "sX", "sY", "sZ"], ids, g.xyz, g.status,
                              g.sigma))
    return 0


def _footprint_command(args) -> int:
    from ..footprint import footprint, geojson_text
    from ..pose import Pose

    if args.samples < 1:
        raise ResectError(N_("--samples: must be at least 1, got {samples}").format(samples=args.samples),
                          field="samples")
    if args.dem is not None and args.height is not None:
        raise ResectError(N_("footprint: give --dem or --height, not both"), field="height")
    pose = Pose.from_report(args.report)
    dem = _read_dem(args) if args.dem is not None else None
    fp = footprint(pose, dem, height=args.height, samples=args.samples, max_distance=args.max_distance)
    _emit(args.output, geojson_text(fp))
    return 0


def _ortho_command(args) -> int:
    from ..ortho import orthorectify
    from ..ortho_plan import depth_rays
    from ..pose import Pose

    pose = Pose.from_report(args.report)
    dem = _read_dem(args)
    _compile_notice(depth_rays(pose.camera.width or 0, pose.camera.height or 0), ortho=True)
    res = orthorectify(args.image, pose, dem, args.resolution, args.output, compress=args.compress)
    c = res.counts
    wrote = N_("wrote {path}: {width} × {height} pixels of {resolution:g} m, {seen} seen, {hidden} hidden "
               "behind terrain").format(path=res.path, width=res.size[0], height=res.size[1],
                                        resolution=res.resolution_m, seen=c["seen"], hidden=c["hidden"])
    print(f"resect: {translate_message(wrote)}", file=sys.stderr)
    return 0


# ---------------------------------------------------------------------------- helpers
def _compile_notice(rays, ortho=False):
    """One line on a terminal's stderr when the command is about to compile the ray kernels
    (numba: the first large monoplot or orthophoto in an environment waits a minute or two for
    the compiler, then they load from the disk cache) — not a silent wait.  Only on a terminal,
    as the batch's progress bar: a script's stderr keeps its one line (an error the run meets
    later, a damaged image, would follow the notice).  ``rays`` the number of rays cast at once
    (for an orthophoto its depth map's, which decides it)."""
    from importlib.util import find_spec

    from ..raycast import AUTO_NUMBA_FROM, numpy_only

    if not _on_terminal() or find_spec("numba") is None or numpy_only("auto") or rays < AUTO_NUMBA_FROM:
        return
    from ..batch.jit_cache import cache_dir, is_warm, notice

    names = ["ray_engine._k_cast"]
    if ortho:
        names += ["ortho_engine._k_classify", "ortho_engine._k_resample"]
    if all(is_warm("pose_use", n) for n in names):
        return
    notice(N_("compiling the ray kernels for this environment (once; a minute or two) into {folder}").format(
        folder=cache_dir("pose_use")))


def _on_terminal() -> bool:
    return sys.stderr.isatty()


def _read_dem(args):
    from ..dem import read_dem

    sigma = args.dem_sigma
    if sigma is not None and not (math.isfinite(sigma) and sigma >= 0):
        raise ResectError(N_("--dem-sigma: must be a number ≥ 0, got {sigma!r}").format(sigma=sigma),
                          field="dem_sigma")
    return read_dem(args.dem, sigma=sigma, crs=args.dem_crs)


def _read_image_points(path):
    ids, values = _read_table(path, _GROUPS["monoplot"], "image points")
    kind = "px" if values[0] is not None else "mm"
    return ids, (kind, values[0] if kind == "px" else values[1])


_ALIASES = {"e": "X", "east": "X", "easting": "X", "n": "Y", "north": "Y", "northing": "Y",
            "h": "Z", "height": "Z", "elevation": "Z", "column": "col", "name": "id", "point": "id"}


def _read_table(path, groups, what):
    """(ids, [array (n, k) or None per column group]) from a CSV with an ``id`` column; one of
    the groups must be complete.  x, y (photo mm) and X, Y (ground) are told apart by case.

    A plain file (ASCII, no quotes, comments or blanks, every row as long as the header) is read
    by numpy's C reader, the same values as :func:`float` gives; any other file, and any file
    with something wrong in it, row by row here, which names the line and the point."""
    text = read_text(path, f"the {what}")
    fast = _read_plain_table(path, text, groups)
    return fast if fast is not None else _read_rows(path, text, groups)


def _read_rows(path, text, groups):
    """:func:`_read_table` row by row (the csv module's rules), naming what is wrong."""
    lines = [(k + 1, ln) for k, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ResectError(N_("{path}: the file is empty (no header, no points)").format(path=path),
                          path=str(path))
    delimiter = max([",", ";", "\t"], key=lines[0][1].count)
    rows = list(csv.reader(io.StringIO("\n".join(ln for _, ln in lines)), delimiter=delimiter))
    return _table_values(path, lines[1:], rows[1:], _columns(path, [h.strip() for h in rows[0]], groups),
                         groups)


def _columns(path, header, groups):
    """(header, {column name: field index}, the complete groups) of a table's header row."""
    wanted = {c for g in groups for c in g}
    index = {}
    for k, h in enumerate(header):
        low = h.lower()
        name = h if h in wanted else _ALIASES.get(low, low if low in ("id", "col", "row") else None)
        if name is None and h in ("x", "y", "z") and "x" not in wanted:
            name = h.upper()  # a ground file with lower-case x, y, z
        if name is None:
            continue
        if name in index:
            raise ResectError(N_("{path}: column {h!r} appears twice").format(path=path, h=h), path=str(path),
                              field=h)
        index[name] = k
    complete = [g for g in groups if all(c in index for c in g)]
    if "id" not in index or not complete:
        need = " or ".join("id," + ",".join(g) for g in groups)
        raise ResectError(N_("{path}: the header must name {need} (header: {values})").format(
                              path=path, need=need, values=', '.join(header)),
                          path=str(path), field="id")
    return header, index, complete


def _table_values(path, lines, rows, columns, groups):
    """:func:`_read_table`'s answer from the data rows, checked one by one."""
    import numpy as np

    header, index, complete = columns
    ids, seen, cols = [], set(), {c: [] for g in complete for c in g}
    for (lineno, _), row in zip(lines, rows):
        if len(row) < len(header):
            raise ResectError(N_("{path}, line {lineno}: {n_row} fields, the header has {n_header}").format(
                                  path=path, lineno=lineno, n_row=len(row), n_header=len(header)),
                              path=str(path))
        pid = row[index["id"]].strip()
        if not pid:
            raise ResectError(N_("{path}, line {lineno}: empty id").format(path=path, lineno=lineno),
                              path=str(path), field="id")
        if pid in seen:
            raise ResectError(N_("{path}, line {lineno}: point {pid} appears twice").format(
                                  path=path, lineno=lineno, pid=pid), path=str(path), point=pid)
        seen.add(pid)
        ids.append(pid)
        for c in cols:
            cell = row[index[c]].strip()
            try:
                v = float(cell)
            except ValueError:
                raise ResectError(N_("{path}, line {lineno}, point {pid}: {c} is not a number "
                                     "({cell!r})").format(path=path, lineno=lineno, pid=pid, c=c, cell=cell),
                                  path=str(path), point=pid, field=c) from None
            if not math.isfinite(v):
                raise ResectError(N_("{path}, line {lineno}, point {pid}: {c} is not finite "
                                     "({cell!r})").format(path=path, lineno=lineno, pid=pid, c=c, cell=cell),
                                  path=str(path), point=pid, field=c)
            cols[c].append(v)
    if not ids:
        raise ResectError(N_("{path}: no points after the header").format(path=path), path=str(path))
    out = [np.column_stack([cols[c] for c in g]) if g in complete else None for g in groups]
    return ids, out


def _read_plain_table(path, text, groups):
    """:func:`_read_table`'s answer for a plain file, or None for :func:`_read_table` to read it
    row by row: not plain, or something in it to report."""
    import numpy as np

    if "\r" in text:
        text = text.replace("\r\n", "\n")
    if not text.isascii() or any(c in text for c in '"#\r\x00\x0b\x0c '):
        return None  # quotes, comments, blanks around cells: the csv module's and str.strip's rules
    body = text.lstrip("\n")
    end = body.find("\n")
    head = body if end < 0 else body[:end]
    delimiter = max([",", ";", "\t"], key=head.count)
    if (delimiter != "\t" and "\t" in text) or (delimiter != "," and "," in text):
        return None  # so that no id holds a comma: the csv module writes such ids quoted
    try:
        header, index, complete = _columns(path, head.split(delimiter), groups)
    except ResectError:
        return None
    # every row at least as long as the header (the rows' delimiters counted between line breaks)
    b = np.frombuffer(body.encode("ascii"), dtype=np.uint8)
    ends = np.r_[np.flatnonzero(b == 10), b.size]
    full = np.diff(np.r_[-1, ends]) > 1  # empty lines are skipped
    fields = np.diff(np.r_[0, np.searchsorted(np.flatnonzero(b == ord(delimiter)), ends)])
    if full.sum() < 2 or np.any(fields[1:][full[1:]] < len(header) - 1):
        return None
    data = body[end + 1:].lstrip("\n")
    while "\n\n" in data:  # blank lines are skipped (numpy's reader would warn of each)
        data = data.replace("\n\n", "\n")
    number_cols = [index[c] for g in complete for c in g]
    try:
        ids = np.loadtxt(io.StringIO(data), delimiter=delimiter, usecols=(index["id"],), dtype=str,
                         comments=None, ndmin=1)
        values = np.loadtxt(io.StringIO(data), delimiter=delimiter, usecols=number_cols, dtype=float,
                            comments=None, ndmin=2)
    except ValueError:
        return None
    if (len(ids) != len(values) or not ids.size or not np.all(np.isfinite(values)) or np.any(ids == "")
            or np.unique(ids.astype("S")).size != ids.size):  # ASCII: the bytes sort faster
        return None
    out, k = [], 0
    for g in groups:
        if g in complete:
            out.append(np.ascontiguousarray(values[:, k:k + len(g)]))
            k += len(g)
        else:
            out.append(None)
    return ids, out


def _num(v) -> str:
    return "" if not math.isfinite(float(v)) else repr(float(v))


_COMPILED_FROM = 50_000  # rows: fewer are written in Python, unless the writer is compiled already


def _table(header, ids, before, status, after=None) -> bytes:
    """The output CSV: ``header``, then per point its id, the numbers ``before`` (n, k), its
    status, the numbers ``after`` (n, m) — each number as ``repr`` writes it, empty where not
    finite; the compiled writer for many points (in chunks, on a thread per CPU), the same bytes
    as the csv module's."""
    import numpy as np

    before = np.asarray(before, dtype=float)
    after = np.zeros((len(before), 0)) if after is None else np.asarray(after, dtype=float)
    head = _csv(header, []).encode()
    writer = _compiled_writer(len(before))
    raw = _plain_ids(ids) if writer is not None else None
    if raw is None:
        rows = [[pid, *(_num(v) for v in p), st, *(_num(v) for v in q)]
                for pid, p, st, q in zip(ids, before, status, after)]
        return head + _csv(None, rows).encode()
    from ..ray_engine import in_chunks

    num = np.ascontiguousarray(np.hstack([before, after]))
    id_bytes = np.frombuffer(raw.tobytes(), dtype=np.uint8).reshape(len(raw), raw.dtype.itemsize)
    id_len = (id_bytes != 0).sum(axis=1)  # no id holds a NUL (_plain_ids)
    status = np.asarray(status, dtype=str)
    code = np.zeros(len(status), dtype=np.int64)
    cells = []  # the few distinct statuses, each found by one comparison over all the points
    rest = status
    while rest.size:
        cells.append(str(rest[0]).encode())
        code[status == rest[0]] = len(cells) - 1
        rest = rest[rest != rest[0]]
    cell_off = np.r_[0, np.cumsum([len(c) for c in cells])].astype(np.int64)
    cell_bytes = np.frombuffer(b"".join(cells), dtype=np.uint8)
    row_max = raw.dtype.itemsize + 26 * num.shape[1] + max(map(len, cells)) + 3
    parts = {}

    def run(i, j):
        out = np.empty((j - i) * row_max, dtype=np.uint8)
        n = writer(id_bytes[i:j], id_len[i:j], num[i:j], num[i:j].view(np.uint64), before.shape[1], code[i:j],
                   cell_bytes, cell_off, out)
        parts[i] = out[:n].tobytes()

    in_chunks(run, len(num))
    return head + b"".join(parts[i] for i in sorted(parts))


def _plain_ids(ids):
    """The ids as UTF-8 bytes (a numpy bytes array) when the csv module writes each as it is (no
    comma, quote or line break to quote; no NUL, which numpy's strings drop), else None."""
    import numpy as np

    if len(ids) == 0:
        return None
    if isinstance(ids, np.ndarray):  # _read_plain_table's: ASCII, no comma, quote, line break or NUL
        return ids.astype("S")
    if any(c in i for i in ids for c in ',"\n\r\x00'):
        return None
    return np.array([i.encode() for i in ids])


def _compiled_writer(n):
    """The compiled table writer, when numba is installed and the table is large (or the
    writer is in the disk cache): None otherwise."""
    from importlib.util import find_spec

    if find_spec("numba") is None:
        return None
    from ..batch import kernel_csv

    if n < _COMPILED_FROM and not kernel_csv.scanner_is_warm():
        return None
    import numba

    return kernel_csv.table_writer(numba)


def _csv(header, rows) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    if header is not None:
        w.writerow(header)
    w.writerows(rows)
    return out.getvalue()


def _emit(output, data) -> None:
    if isinstance(data, str):
        data = data.encode()
    if output:
        write_bytes_atomic(output, data)
        return
    buffer = getattr(sys.stdout, "buffer", None)
    if buffer is None:  # a text stream put in its place (a caller's redirect)
        sys.stdout.write(data.decode())
        return
    sys.stdout.flush()
    buffer.write(data)
    buffer.flush()


__all__ = ["register"]
