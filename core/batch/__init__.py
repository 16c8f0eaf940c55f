"""Batch resection: :func:`solve_batch` runs :func:`.solver.solve`'s algorithm on B images at once.

The parts:

- :mod:`.api`: :func:`solve_batch` (input checks, chunks over worker threads) and :class:`BatchResult`;
- :mod:`.statuses`: the per-image statuses (one bad image never raises);
- :mod:`.cameras`: one shared camera or one per image, and the kernel's camera table;
- the numpy engine, the tested reference: :mod:`.numpy_engine` (one chunk: geometry checks, the
  fast path, the exact path with the P3P check), :mod:`.numpy_pyramid` (the pyramid seed,
  eq. 1–8), :mod:`.numpy_adjust` (the collinearity Gauss–Newton), :mod:`.numpy_linalg`
  (unrolled Cholesky, nearest rotation, over the batch axis);
- the compiled engine (numba, the optional ``fast`` extra, imported only when used):
  :mod:`.compiled_engine` (the kernel over one chunk and its per-image paths),
  :mod:`.kernel_seeds` (pyramid and P3P seeds), :mod:`.kernel_adjust` (Gauss–Newton,
  covariance), :mod:`.kernel_p3p` (scalar Lambda Twist), :mod:`.kernel_linalg` (Cholesky,
  eigen-solver, 3×3 inverse, nearest rotation, Rodrigues).
"""

from .api import DEFAULT_CHUNK, BatchResult, solve_batch
from .compiled_engine import AUTO_NUMBA_FROM
from .statuses import BEHIND, CONVERGED, DEGENERATE, NO_SOLUTION, NOT_CONVERGED, STATUSES, TOO_FEW

__all__ = [
    "AUTO_NUMBA_FROM",
    "BEHIND",
    "CONVERGED",
    "DEFAULT_CHUNK",
    "DEGENERATE",
    "NOT_CONVERGED",
    "NO_SOLUTION",
    "STATUSES",
    "TOO_FEW",
    "BatchResult",
    "solve_batch",
]
