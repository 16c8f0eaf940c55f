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
from functools import cached_property
from typing import Callable, Optional, Sequence, Union

import numpy as np

from ..camera import Camera
from ..errors import ResectError
from ..i18n import N_
from ..results import PoseAccessors
from ..thresholds import CHECK_ALWAYS_UP_TO
from .cameras import _camera_groups
from .compiled_engine import _Compiled, _engine_kernel
from .numpy_engine import _solve_chunk
from .statuses import _MESSAGES, CONVERGED
from .warnings import BatchWarnings, camera_values, screen_table
from .warnings import fill as fill_warnings

# the images of one chunk share the temporary arrays; 8192 images of 8 points keep them in cache
DEFAULT_CHUNK = 8192
# the smallest chunk a batch is split into so that every worker thread has one
_MIN_SHARE = 256


@dataclass(frozen=True)
class BatchResult(PoseAccessors):
    """B solved images, one row each: what :func:`solve_batch` returns.

    Rows whose ``status`` is not ``converged`` hold NaN.  The read-outs of a single
    :class:`.results.Resection` work row by row, with the leading batch axis:
    ``position_std`` (B, 3), ``angles(convention, unit)`` and ``angles_std(convention, unit)``
    (B, 3), ``elements_covariance(convention)`` (B, 6, 6).

    Parameters
    ----------
    position : ndarray, shape (B, 3)
        The projection centres, in the control's frame.
    rotation : ndarray, shape (B, 3, 3)
        The rotations R (camera to control frame, as :class:`.results.Resection`'s).
    covariance : ndarray, shape (B, 6, 6)
        Over [Xs, Ys, Zs, θx, θy, θz] exactly as :class:`.results.Resection`'s (θ a small
        rotation on the ground side).
    sigma0 : ndarray, shape (B,)
        The a-posteriori σ0, photo mm.
    residuals : ndarray, shape (B, n, 2)
        Observed − computed, photo mm, for every point with finite coordinates (used or not;
        NaN elsewhere).
    status : ndarray of str, shape (B,)
        One of :data:`STATUSES` per image.
    iterations : ndarray of int, shape (B,)
        The Gauss–Newton iterations of the adjustment that gave the pose.
    n_used : ndarray of int, shape (B,)
        The points used (masked in and finite).
    checks : BatchWarnings
        The per-image warnings (:mod:`.warnings`): what the single solve would warn about —
        ``blunder`` (the τ-test's suspect point), ``poor_fit``, ``ambiguous``, ``gimbal_lock``;
        read them with :attr:`warning_codes`, :attr:`suspect` and :meth:`notes`.

    Examples
    --------
    >>> import numpy as np
    >>> from resect.core import Camera, solve_batch
    >>> from resect.core.synthetic import make_scene
    >>> rng = np.random.default_rng(1)
    >>> scenes = [make_scene(rng, "vertical", 6) for _ in range(2)]
    >>> res = solve_batch([s[2] for s in scenes], [s[3] for s in scenes], Camera(focal_length=100.0),
    ...                   mask=[[True] * 6, [True] * 2 + [False] * 4], engine="numpy")
    >>> len(res), res.ok.tolist(), res.n_used.tolist()
    (2, [True, False], [6, 2])
    >>> res.messages[1]
    'fewer than 3 usable control points'
    >>> res.angles("opk", "deg").shape, bool(np.isnan(res.position_std[1]).all())
    ((2, 3), True)
    """

    position: np.ndarray
    rotation: np.ndarray
    covariance: np.ndarray
    sigma0: np.ndarray
    residuals: np.ndarray
    status: np.ndarray
    iterations: np.ndarray
    n_used: np.ndarray
    checks: Optional[BatchWarnings] = None

    def __len__(self):
        return len(self.status)

    @property
    def warning_codes(self) -> np.ndarray:
        """(B,) str: each image's warning codes, ``;``-separated (``"blunder;poor_fit"``; "" none)."""
        if self.checks is None:
            return np.full(len(self), "", dtype=object)
        return self.checks.codes()

    @property
    def suspect(self) -> np.ndarray:
        """(B,) int: the column (point index in the input) of each image's blunder suspect, −1 none."""
        return self.checks.suspect if self.checks is not None else np.full(len(self), -1)

    def notes(self, b: int, ids: Optional[Sequence[str]] = None):
        """Image ``b``'s warnings as :class:`.results.Note` s, worded as the single solve words
        them; ``ids``: its point ids in input column order (default the column numbers)."""
        if self.checks is None:
            return ()
        return self.checks.notes(b, float(self.sigma0[b]), int(self.n_used[b]), ids)

    @property
    def ok(self) -> np.ndarray:
        """(B,) bool: True where the image converged to an accepted pose."""
        return self.status == CONVERGED

    @cached_property
    def messages(self):
        """One sentence per image saying why it failed ("" where it converged): a tuple made
        once, one comparison per status over the batch (reading ``messages[b]`` for every b
        stays linear in the batch)."""
        out = np.full(len(self.status), "", dtype=object)
        for status, message in _MESSAGES.items():
            out[self.status == status] = message
        return tuple(out.tolist())


def solve_batch(image_xy, ground_xyz, camera: Union[Camera, Sequence[Camera]], mask=None, *,
                unit: str = "mm", max_iter: int = 50, chunk_size: int = DEFAULT_CHUNK,
                threads: Optional[int] = None, check_up_to: Optional[int] = None,
                progress: Optional[Callable[[int], None]] = None, engine: str = "auto") -> BatchResult:
    """Exterior orientation of B images: the answer of :func:`.solver.solve` for each.

    The single solve's steps (geometry checks, the pyramid seed, the collinearity adjustment,
    the independent P3P starts where it runs them) vectorised over the images, in chunks on
    worker threads.  One bad image never raises: it gets a status and NaN rows.

    Parameters
    ----------
    image_xy : array_like, shape (B, n, 2)
        Measured image coordinates, photo mm (``unit="mm"``) or pixels (``unit="px"``); the
        camera's distortion is corrected here.
    ground_xyz : array_like, shape (B, n, 3)
        The control, in a Cartesian frame.
    camera : Camera or sequence of Camera
        One camera for every image, or a sequence of B (one per image).
    mask : array_like of bool, shape (B, n), optional
        True where a point is used (default: every point).  Points with a non-finite
        coordinate are always left out, so images of fewer points can be padded with NaN.
    unit : {"mm", "px"}, optional
        The unit of ``image_xy``; pixels need the camera's pixel geometry.
    max_iter : int, optional
        The most iterations of each iterative stage, as in :func:`.solver.solve`.
    chunk_size : int, optional
        Images solved together (default :data:`DEFAULT_CHUNK`); smaller when the batch would
        otherwise leave a worker thread without a chunk.
    threads : int, optional
        Worker threads over the chunks (numpy and the compiled engine release the GIL);
        default the CPU count.
    check_up_to : int, optional
        The independent P3P starts are tried for every image with at most this many used points
        (default :data:`.thresholds.CHECK_ALWAYS_UP_TO`, which makes the answer equal the single
        solve's); lower it for speed — suspicious results are always checked.
    progress : callable, optional
        Called with the number of images finished after each chunk.
    engine : {"auto", "numpy", "numba"}, optional
        ``numpy``: the numpy engine (the reference); ``numba``: the compiled one (the ``fast``
        extra; it compiles in about 30 s once per process); ``auto`` (default): the compiled
        engine when numba is installed and B ≥ :data:`AUTO_NUMBA_FROM` or it is compiled
        already, unless the environment sets RESECT_BATCH_ENGINE=numpy.  The answers are the
        same.

    Returns
    -------
    BatchResult
        One row per image (``position``, ``rotation``, ``covariance``, ``sigma0``,
        ``residuals``, ``status``, …); rows whose status is not ``converged`` hold NaN.

    Raises
    ------
    ResectError
        Malformed input only: array shapes, the unit, the mask's shape, neither one camera nor
        B of them, pixels without the camera's pixel geometry, an unknown engine, or
        ``engine="numba"`` without numba installed.

    Examples
    --------
    Three synthetic images of 6 points; the third keeps only 2 of them:

    >>> import numpy as np
    >>> from resect.core import Camera, solve_batch
    >>> from resect.core.synthetic import make_scene
    >>> rng = np.random.default_rng(0)
    >>> scenes = [make_scene(rng, "vertical", 6, noise=0.002) for _ in range(3)]
    >>> xy = np.array([s[4] for s in scenes])  # noisy photo coordinates, mm
    >>> ground = np.array([s[3] for s in scenes])
    >>> mask = np.ones((3, 6), dtype=bool)
    >>> mask[2, 2:] = False
    >>> res = solve_batch(xy, ground, Camera(focal_length=100.0), mask=mask, engine="numpy")
    >>> res.status.tolist()
    ['converged', 'converged', 'too_few_points']
    >>> bool(np.all(np.abs(res.position[:2] - [s[1] for s in scenes[:2]]) < 1.0))  # metres
    True
    """
    xy = np.ascontiguousarray(image_xy, dtype=float)
    P = np.ascontiguousarray(ground_xyz, dtype=float)
    if xy.ndim != 3 or xy.shape[2] != 2 or P.shape != xy.shape[:2] + (3,):
        raise ResectError(N_("solve_batch: image_xy must be (B, n, 2) and ground_xyz (B, n, 3), got "
                             "{xy} and {ground}").format(xy=xy.shape, ground=P.shape), field="image_xy")
    B, n = xy.shape[:2]
    if unit not in ("mm", "px"):
        raise ResectError(N_("solve_batch: unknown image unit {unit!r} (use mm or px)").format(unit=unit),
                          field="unit")
    cameras = _camera_groups(camera, B, unit)
    if mask is None:
        mask = np.ones((B, n), dtype=bool)
    mask = np.ascontiguousarray(mask, dtype=bool)
    if mask.shape != (B, n):
        raise ResectError(N_("solve_batch: mask must be (B, n) = {expected}, got {shape}").format(
            expected=(B, n), shape=mask.shape), field="mask")
    if check_up_to is None:
        check_up_to = CHECK_ALWAYS_UP_TO
    if engine not in ("auto", "numpy", "numba"):
        raise ResectError(N_("solve_batch: unknown engine {engine!r} (use auto, numpy or numba)").format(
            engine=engine), field="engine")
    kernel = _engine_kernel(engine, B)
    # every chunk writes all its rows of these (NaN where not converged): no fill here, the
    # pages are first touched by the worker threads
    out = BatchResult(position=np.empty((B, 3)), rotation=np.empty((B, 3, 3)),
                      covariance=np.empty((B, 6, 6)), sigma0=np.empty(B),
                      residuals=np.empty((B, n, 2)), status=np.empty(B, dtype="<U14"),
                      iterations=np.zeros(B, dtype=np.int64), n_used=np.zeros(B, dtype=np.int64),
                      checks=BatchWarnings.empty(B))
    out.checks.focal_length[:], out.checks.mm_per_pixel[:] = camera_values(cameras, B)
    chunk_size = max(1, int(chunk_size))
    nthreads = max(1, int(threads or os.cpu_count() or 1))
    if B < nthreads * chunk_size:
        # fewer images than full chunks for every thread: share them out (not below
        # _MIN_SHARE images a chunk, where the per-chunk overhead would dominate)
        chunk_size = min(chunk_size, max(_MIN_SHARE, -(-B // nthreads)))
    bounds = [(s, min(B, s + chunk_size)) for s in range(0, B, chunk_size)]

    pending = []
    if kernel is not None:
        compiled = _Compiled(kernel, xy, P, mask, cameras, unit, max_iter, check_up_to, out, screen_table(n))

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
    # the single solve's warnings, from the poses found (vectorised; a few µs per image)
    if workers == 1:
        fill_warnings(out, xy, P, mask)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            list(pool.map(lambda b: fill_warnings(out, xy, P, mask, *b), bounds))
    return out
