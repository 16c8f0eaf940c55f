"""What ``solve-batch`` adds around :func:`.batch.solve_batch` for each chunk, as ``solve`` does
for one image: the CRS's solving frame (``--crs``, ``--frame``), robust mode (``--robust``), and
the per-image warnings in the output (CSV cells, JSON keys).

* ``--crs``: each image solved in the frame ``solve --crs`` gives it (:mod:`..batch.frames`:
  East-North-Up at the image's own control centroid, or the map grid), and carried back to the
  CRS — X, Y, Z in the CRS, the angles relative to its axes at the centre, as ``solve --crs``
  reports them; ``--frame grid`` warns per image where the map grid shifts the pose by more
  than its σ (``grid_approximation``).  The frame's own notes (heights taken as ellipsoidal, a
  datum shift) concern the CRS, not an image: they are printed once on stderr.
* ``--robust``: the images that need it solved again by ``solve --robust``'s own code
  (:mod:`..batch.fallback`, which says why not a vectorised RANSAC).
* Warnings: the codes of each image (``;``-separated) and the blunder suspect's point id, two
  CSV cells at the end of each row; in JSON the report's ``warnings`` list.
"""

from __future__ import annotations

import csv
import io
import os
import sys
from dataclasses import replace

import numpy as np

from ..batch import solve_batch
from ..batch.fallback import needs_robust, robust_rows, thresholds
from ..errors import ResectError
from ..i18n import N_, translate_message
from .options import add_crs_options, add_robust_options

FORMATS = {".csv": "csv", ".json": "json"}
WARNING_COLUMNS = ("warnings", "suspect")


def add_options(p) -> None:
    """Add ``--crs``/``--frame`` and ``--robust`` with RANSAC's options to ``solve-batch``."""
    add_crs_options(p)
    g = p.add_argument_group("gross errors")
    add_robust_options(g, "images with a failure, a blunder, a poor fit or a point beyond RANSAC's "
                          "threshold are solved again as solve --robust solves them (RANSAC with "
                          "P3P; outliers named and left out); the others keep the batch's pose")


def output_format(args) -> str:
    """``--format``, else the output's extension (.csv, .json); any other extension is refused
    rather than written as CSV under a name that says otherwise."""
    if args.format:
        return args.format
    ext = os.path.splitext(str(args.output))[1].lower()
    if ext not in FORMATS:
        shown = N_("extension {ext!r}").format(ext=ext) if ext else N_("no extension")
        raise ResectError(N_("-o {output}: {shown}; name it .csv or .json, or give --format csv|json").format(
                              output=args.output, shown=shown), field="format", path=str(args.output))
    return FORMATS[ext]


class Pipeline:
    """One chunk at a time: the ground into the solving frames, the batch solve, robust mode,
    the poses back to the CRS.  ``more(chunk, res)`` gives the JSON keys of each image."""

    def __init__(self, args):
        self.crs, self.frame = getattr(args, "crs", None), getattr(args, "frame", None)
        if self.crs is None and self.frame not in (None, "cartesian"):
            raise ResectError(N_("--frame {frame}: needs the control's CRS (--crs)").format(frame=self.frame),
                              field="frame")
        self.robust = bool(getattr(args, "robust", False))
        self.options = {key: getattr(args, key) for key in ("ransac_threshold", "ransac_confidence",
                                                            "ransac_iterations", "seed")}
        self.gf = None
        self.robust_count = 0

    def solve(self, chunk, cams, one, threads, engine):
        """The chunk's :class:`.batch.BatchResult` (in the CRS when ``--crs`` is given) and what
        :meth:`more` needs (None without a CRS)."""
        ground, frames = chunk.ground, None
        if self.crs is not None:
            from ..batch.frames import BatchFrames, point_names  # pyproj only with a CRS

            starts = np.concatenate([[0], np.cumsum(chunk.n_points)])
            names = point_names(chunk.names, starts, lambda b, k: chunk.ids(b)[k])
            if self.gf is None:
                self.gf = self._frame(BatchFrames, chunk)
            frames, ground = BatchFrames.place(self.gf, chunk.ground, names)
        res = solve_batch(chunk.image, ground, one if one is not None else cams, mask=chunk.used,
                          unit=chunk.unit, threads=threads, engine=engine)
        if self.robust:
            rows = needs_robust(res, chunk.image, ground, chunk.used,
                                thresholds(res.checks, chunk.unit, self.options["ransac_threshold"]))
            self.robust_count += robust_rows(res, chunk.image, ground, chunk.used, lambda b: cams[b],
                                             chunk.unit, rows, ids=chunk.ids, **self.options)
        if frames is None:
            return res, None
        return self._express(frames, chunk, ground, res)

    def _frame(self, BatchFrames, chunk):
        k = next((b for b in range(len(chunk)) if chunk.n_points[b]), 0)
        of_image = N_("{point} of image {image}")
        ids = [of_image.format(point=i, image=chunk.names[k]) for i in chunk.ids(k)] if len(chunk) else None
        gf = BatchFrames.frame_for(self.crs, self.frame or "local", chunk.ground[k, :chunk.n_points[k]], ids)
        for _, message in gf.notes:  # about the CRS, not an image: once
            print(f"resect: note: {translate_message(message)}", file=sys.stderr)
        return gf

    @staticmethod
    def _express(frames, chunk, ground, res):
        grid_rows, grid_notes = frames.grid_approximation(ground, chunk.used & np.isfinite(ground).all(-1),
                                                          res.position, res.rotation, res.covariance)
        for b, note in zip(grid_rows.tolist(), grid_notes):
            res.checks.add(b, [note])
        C, R, cov, R_enu = frames.express(res.position, res.rotation, res.covariance)
        return replace(res, position=C, rotation=R, covariance=cov), (frames, R_enu)

    @staticmethod
    def more(placed):
        """``more(b)``: the JSON keys of image ``b`` beyond the batch's (the CRS, the frame,
        the ENU origin and attitude) from :meth:`solve`'s second value, or None without a CRS."""
        if placed is None:
            return None
        from ..crs import describe

        frames, R_enu = placed
        gf = frames.gf
        common = {"crs": describe(gf.crs), "frame": gf.frame, "crs_frame": gf.to_dict()}

        def keys(b):
            item = dict(common)
            item["enu_origin"] = frames.describe_origin(b)
            if R_enu is not None and np.all(np.isfinite(R_enu[b])):
                item["attitude"] = {"enu": {"frame": "East-North-Up at the projection centre",
                                            "rotation_matrix": R_enu[b].tolist()}}
            return item

        return keys


def csv_cell(text):
    """A cell as csv.writer writes it (quoted where it holds a comma, a quote or a line end)."""
    if any(c in text for c in ',"\r\n'):
        out = io.StringIO()
        csv.writer(out, lineterminator="").writerow([text])
        return out.getvalue()
    return text


def warning_parts(chunk, res):
    """The two warning cells of each image as CSV-quoted bytes: the distinct ``;``-joined code
    strings, each image's index into them, and {image: its blunder suspect's id} (images with
    one only)."""
    values, inverse = np.unique(res.warning_codes.astype(str), return_inverse=True)
    codes = [csv_cell(v).encode() for v in values.tolist()]
    suspect = res.suspect
    ids = {b: csv_cell(chunk.ids(b)[suspect[b]]).encode("utf-8")
           for b in np.flatnonzero(suspect >= 0).tolist()}
    return codes, inverse, ids


def warning_cells(chunk, res) -> list:
    """``,codes,suspect`` per image (bytes, CSV-quoted where needed), appended to each row."""
    codes, inverse, ids = warning_parts(chunk, res)
    cells = np.array([b"," + c + b"," for c in codes], dtype=object)[inverse]
    for b, pid in ids.items():
        cells[b] = cells[b] + pid
    return cells.tolist()


def append_cells(data: bytes, cells) -> bytes:
    """``data``'s lines (one per image, each ending in ``\\n``) with ``cells[i]`` appended to
    line i: one vectorised insertion before every line end."""
    if not cells:
        return data
    buf = np.frombuffer(data, dtype=np.uint8)
    ends = np.flatnonzero(buf == 10)
    if len(ends) != len(cells):
        raise ValueError("one cell per line")
    lengths = np.fromiter((len(c) for c in cells), dtype=np.int64, count=len(cells))
    extra = np.frombuffer(b"".join(cells), dtype=np.uint8)
    return np.insert(buf, np.repeat(ends, lengths), extra).tobytes()


__all__ = ["FORMATS", "WARNING_COLUMNS", "Pipeline", "add_options", "append_cells", "output_format",
           "warning_cells", "warning_parts"]
