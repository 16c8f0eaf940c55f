"""The compiled per-pixel step of :func:`~.ortho.orthorectify` (numba, the optional ``fast`` extra).

For every map pixel of a block: the geolocation lattice interpolated as GDAL will interpolate
it (source pixel and distance to the camera), the DEM's height under it, and the visibility
test against the image's depth map — the same rules as :func:`.ortho._visible`, in one loop
instead of some fifty whole-array operations.  ``engine="numpy"`` (or no numba) keeps the
numpy path in :mod:`.ortho`; the classes are the same.
"""

from __future__ import annotations

import numpy as np

from . import raycast

AMBIGUOUS = 255
_KERNEL = None


def kernel(engine: str, n: int):
    """The compiled classification, or None for the numpy path (:func:`.raycast._kernel`'s rules)."""
    global _KERNEL
    if raycast._kernel(engine, n) is None:
        return None
    if _KERNEL is None:
        import numba

        _KERNEL = numba.njit(cache=True, nogil=True)(_k_classify)
    return _KERNEL


def _k_classify(S, D, F, step, U, V, Z, Dm, dm_step, tol0, width, height, out):  # noqa: C901
    """out (h, w): 0 nothing to show, 1 seen, 2 hidden, 255 undecided (its own ray decides).

    S (nh, nw, 2) source pixels and D (nh, nw) distances on the lattice of every ``step``-th
    map pixel, F (nh, nw) in front of the camera; U, V (h, w) the map pixels' DEM node
    coordinates; Dm the depth map (rows, cols) of every ``dm_step``-th image pixel.
    """
    h, w = out.shape
    nh, nw = D.shape
    zy, zx = Z.shape
    my, mx = Dm.shape
    for i in range(h):
        ia = min(i // step, nh - 2) if nh > 1 else 0
        fy = (i - ia * step) / step if nh > 1 else 0.0
        for j in range(w):
            ja = min(j // step, nw - 2) if nw > 1 else 0
            fx = (j - ja * step) / step if nw > 1 else 0.0
            out[i, j] = 0
            if nh > 1 and nw > 1:
                if not (F[ia, ja] and F[ia, ja + 1] and F[ia + 1, ja] and F[ia + 1, ja + 1]):
                    continue
                w00, w10 = (1 - fx) * (1 - fy), fx * (1 - fy)
                w01, w11 = (1 - fx) * fy, fx * fy
                c = (w00 * S[ia, ja, 0] + w10 * S[ia, ja + 1, 0]
                     + w01 * S[ia + 1, ja, 0] + w11 * S[ia + 1, ja + 1, 0])
                r = (w00 * S[ia, ja, 1] + w10 * S[ia, ja + 1, 1]
                     + w01 * S[ia + 1, ja, 1] + w11 * S[ia + 1, ja + 1, 1])
                dist = w00 * D[ia, ja] + w10 * D[ia, ja + 1] + w01 * D[ia + 1, ja] + w11 * D[ia + 1, ja + 1]
            else:  # a block one lattice node wide
                ib, jb = min(i // step, nh - 1), min(j // step, nw - 1)
                if not F[ib, jb]:
                    continue
                c, r, dist = S[ib, jb, 0], S[ib, jb, 1], D[ib, jb]
            if not (c > 0.5 and c < width - 0.5 and r > 0.5 and r < height - 0.5):
                continue
            u, v = U[i, j], V[i, j]
            if not (u >= 0.0 and u <= zx - 1.0 and v >= 0.0 and v <= zy - 1.0):
                continue
            q = min(int(u), zx - 2)
            p = min(int(v), zy - 2)
            if not (np.isfinite(Z[p, q]) and np.isfinite(Z[p, q + 1]) and np.isfinite(Z[p + 1, q])
                    and np.isfinite(Z[p + 1, q + 1])):
                continue
            # the depth map at (c, r)
            gx, gy = c / dm_step, r / dm_step
            b = min(max(int(gx), 0), mx - 2)
            a = min(max(int(gy), 0), my - 2)
            ex, ey = gx - b, gy - a
            d00, d10, d01, d11 = Dm[a, b], Dm[a, b + 1], Dm[a + 1, b], Dm[a + 1, b + 1]
            dmin = min(min(d00, d10), min(d01, d11))
            dmax = max(max(d00, d10), max(d01, d11))
            tol = tol0 + 1e-4 * dist
            cls = AMBIGUOUS
            if np.isfinite(dmax):
                dint = (d00 * (1 - ex) + d10 * ex) * (1 - ey) + (d01 * (1 - ex) + d11 * ex) * ey
                if abs(d00 + d11 - d10 - d01) <= 2 * tol and abs(dist - dint) <= tol:
                    cls = 1
                elif dist > dmax + tol:
                    cls = 2
            if dist < dmin - tol:
                cls = 1
            out[i, j] = cls
