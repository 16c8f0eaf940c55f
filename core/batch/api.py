"""The batch entry point: :func:`solve_batch` and its :class:`BatchResult`.

:func:`solve_batch` checks the input, splits the batch into chunks over worker threads and
hands each chunk to an engine: the numpy engine (:mod:`.numpy_engine`, the reference) or the
compiled one (:mod:`.compiled_engine`, numba), which leaves the images it does not decide to
the numpy engine's exact path.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Union

import numpy as np

from ..camera import Camera
from ..errors import ResectError
from ..results import PoseAccessors
from ..thresholds import CHECK_ALWAYS_UP_TO
from .cameras import _camera_groups
from .compiled_engine import _Compiled, _engine_kernel
from .numpy_engine import _solve_chunk
from .statuses import _MESSAGES, CONVERGED

# the images of one chunk share the temporary arrays; 8192 images of 8 points keep them in cache
DEFAULT_CHUNK = 8192
# the smallest chunk a batch is split into so that every worker thread has one
_MIN_SHARE = 256


@dataclass(frozen=True)
class BatchResult(PoseAccessors):
    """B solved images.  Rows whose ``status`` is not ``converged`` hold NaN.

    ``position`` (B, 3), ``rotation`` (B, 3, 3) in the control's frame; ``covariance`` (B, 6, 6)
    over [Xs, Ys, Zs, θx, θy, θz] exactly as :class:`.results.Resection` (θ a small rotation on the
    ground side); ``sigma0`` (B,) mm; ``residuals`` (B, n, 2) observed − computed, photo mm, for
    every point with finite coordinates (NaN elsewhere); ``status`` (B,) strings of
    :data:`STATUSES`; ``iterations`` and ``n_used`` (B,).
    """

    position: np.ndarray
    rotation: np.ndarray
    covariance: np.ndarray
    sigma0: np.ndarray
    residuals: np.ndarray
    status: np.ndarray
    iterations: np.ndarray
    n_used: np.ndarray

    def __len__(self):
        return len(self.status)

    @property
    def ok(self) -> np.ndarray:
        return self.status == CONVERGED

    @property
    def messages(self):
        return tuple(_MESSAGES[s] for s in self.status)


def solve_batch(image_xy, ground_xyz, camera: Union[Camera, Sequence[Camera]], mask=None, *,
                unit: str = "mm", max_iter: int = 50, chunk_size: int = DEFAULT_CHUNK,
                threads: Optional[int] = None, check_up_to: Optional[int] = None,
                progress: Optional[Callable[[int], None]] = None, engine: str = "auto") -> BatchResult:
    """Exterior orientation of B images: the answer of :func:`.solver.solve` for each.

    ``image_xy`` (B, n, 2): photo mm (``unit="mm"``) or pixels (``unit="px"``, the camera needs
    pixel geometry), measured (the camera's distortion is corrected here); ``ground_xyz``
    (B, n, 3) in a Cartesian frame; ``camera``: one :class:`Camera` or a sequence of B;
    ``mask`` (B, n) bool, True where a point is used (default: every point with finite
    coordinates; non-finite points are always left out).
    ``check_up_to``: the independent P3P starts are tried for every image with at most this many
    points (default :data:`.thresholds.CHECK_ALWAYS_UP_TO`, which makes the answer equal the single
    solve's; lower it for speed — suspicious results are always checked).
    ``threads``: worker threads over chunks (numpy releases the GIL; default the CPU count).
    ``progress``: called with the number of images finished after each chunk.
    ``engine``: ``auto`` (the compiled fast path when numba is installed — the ``fast`` extra —
    and B ≥ :data:`AUTO_NUMBA_FROM` or it is compiled already, unless RESECT_BATCH_ENGINE=numpy),
    ``numpy`` or ``numba``; the answers are the same.
    """
    xy = np.ascontiguousarray(image_xy, dtype=float)
    P = np.ascontiguousarray(ground_xyz, dtype=float)
    if xy.ndim != 3 or xy.shape[2] != 2 or P.shape != xy.shape[:2] + (3,):
        raise ResectError(f"solve_batch: image_xy must be (B, n, 2) and ground_xyz (B, n, 3), got "
                          f"{xy.shape} and {P.shape}", field="image_xy")
    B, n = xy.shape[:2]
    if unit not in ("mm", "px"):
        raise ResectError(f"solve_batch: unknown image unit {unit!r} (use mm or px)", field="unit")
    cameras = _camera_groups(camera, B, unit)
    if mask is None:
        mask = np.ones((B, n), dtype=bool)
    mask = np.ascontiguousarray(mask, dtype=bool)
    if mask.shape != (B, n):
        raise ResectError(f"solve_batch: mask must be (B, n) = {(B, n)}, got {mask.shape}", field="mask")
    if check_up_to is None:
        check_up_to = CHECK_ALWAYS_UP_TO
    if engine not in ("auto", "numpy", "numba"):
        raise ResectError(f"solve_batch: unknown engine {engine!r} (use auto, numpy or numba)",
                          field="engine")
    kernel = _engine_kernel(engine, B)
    # every chunk writes all its rows of these (NaN where not converged): no fill here, the
    # pages are first touched by the worker threads
    out = BatchResult(position=np.empty((B, 3)), rotation=np.empty((B, 3, 3)),
                      covariance=np.empty((B, 6, 6)), sigma0=np.empty(B),
                      residuals=np.empty((B, n, 2)), status=np.empty(B, dtype="<U14"),
                      iterations=np.zeros(B, dtype=np.int64), n_used=np.zeros(B, dtype=np.int64))
    chunk_size = max(1, int(chunk_size))
    nthreads = max(1, int(threads or os.cpu_count() or 1))
    if B < nthreads * chunk_size:
        # fewer images than full chunks for every thread: share them out (not below
        # _MIN_SHARE images a chunk, where the per-chunk overhead would dominate)
        chunk_size = min(chunk_size, max(_MIN_SHARE, -(-B // nthreads)))
    bounds = [(s, min(B, s + chunk_size)) for s in range(0, B, chunk_size)]

    pending = []
    if kernel is not None:
        compiled = _Compiled(kernel, xy, P, mask, cameras, unit, max_iter, check_up_to, out)

    def run(bound):
        s, e = bound
        if kernel is not None:
            left = compiled.chunk(s, e)
        else:
            left = ()
            _solve_chunk(xy[s:e], P[s:e], mask[s:e], cameras[s:e], unit, max_iter, check_up_to, out,
                         np.arange(s, e))
        if len(left):
            pending.append(left)
        return e - s

    workers = max(1, min(nthreads, len(bounds)))
    if workers == 1:
        for b in bounds:
            done = run(b)
            if progress:
                progress(done)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            for done in pool.map(run, bounds):
                if progress:
                    progress(done)
    if pending:
        # the images the compiled path left to the exact numpy path, solved together: its
        # per-call overhead is paid once for all of them, not once per chunk
        rows = np.sort(np.concatenate(pending))
        step = min(chunk_size, -(-rows.size // workers))
        parts = [rows[s:s + step] for s in range(0, rows.size, step)]

        def exact(r):
            _solve_chunk(xy[r], P[r], mask[r], cameras[r], unit, max_iter, check_up_to, out, r, exact=True)

        if workers == 1 or len(parts) == 1:
            for r in parts:
                exact(r)
        else:
            with ThreadPoolExecutor(max_workers=workers) as pool:
                list(pool.map(exact, parts))
    return out
