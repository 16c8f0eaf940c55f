"""The compiled per-pixel steps of :func:`~.ortho.orthorectify` (numba, the optional ``fast`` extra).

For every map pixel of a block: the geolocation lattice interpolated (source pixel and
distance to the camera), the DEM's height under it, and the visibility test against the
image's depth map — the same rules as :func:`.ortho._visible`, in one loop instead of some
fifty whole-array operations (:func:`_k_classify`); the image interpolated bilinearly at the
seen pixels' source points, as GDAL's bilinear warp kernel does (:func:`_k_resample`); the
overviews' 2 × 2 means, as GDAL's AVERAGE (:func:`_k_halve`); and, for the lattice's nodes and
check points, the DEM's height and the exact projection into the raw image (:func:`_k_heights`,
:func:`_k_project`: the numpy passes of :func:`.ortho._exact_sources`, one loop each, the same
numbers bit for bit — some 8 M points for a 24 MP image, in two fifths of the time), with Ψ's
polynomial between them (:func:`_k_psi_poly`, :meth:`.terrain._Poly.value`'s numbers).
Each getter compiles its kernel once (:func:`_compiled`, the pose-use disk cache).
``engine="numpy"`` (or no numba) takes the numpy paths (:mod:`.ortho`, :func:`resample_numpy`,
:func:`halve_numpy`), which give the same classes and values.
"""

from __future__ import annotations

import numpy as np

from . import raycast

AMBIGUOUS = 255


def _compiled(name, engine, n, build):
    """The compiled kernel ``name`` — ``build(jit)`` the first time, ``jit`` being
    :func:`.raycast.pose_use_jit` — or None for the numpy path (:func:`.raycast._kernel`'s rules:
    ``engine="numpy"``, no numba, or ``auto`` for a few points before anything is compiled)."""
    if raycast._kernel(engine, n) is None:
        return None

    def make():
        import numba

        return build(raycast.pose_use_jit(numba))

    return raycast.built("ortho." + name, make)  # the orthophoto's block threads ask at once


def kernel(engine: str, n: int):
    """The compiled classification, or None for the numpy path."""
    return _compiled("classify", engine, n, lambda jit: jit(_k_classify))


def _k_classify(S, D, F, step, U, V, Z, Dm, dm_step, tol0, width, height, out):  # noqa: C901
    """out (h, w): 0 nothing to show, 1 seen, 2 hidden, 255 undecided (its own ray decides).

    S (nh, nw, 2) source pixels and D (nh, nw) distances on the lattice of every ``step``-th
    map pixel (a power of two), F (nh, nw) in front of the camera; U, V (h, w) the map pixels'
    DEM node coordinates; Dm the depth map (rows, cols) of every ``dm_step``-th image pixel.
    """
    h, w = out.shape
    nh, nw = D.shape
    zy, zx = Z.shape
    my, mx = Dm.shape
    inv = 1.0 / step  # step, a power of two: × its inverse is ÷ it exactly, without a division a pixel
    for i in range(h):
        ia = min(i // step, nh - 2) if nh > 1 else 0
        fy = (i - ia * step) * inv if nh > 1 else 0.0
        jc, jn = 0, step  # j // step, kept by counting: no integer division a pixel (a tenth of it)
        for j in range(w):
            if j == jn:
                jc += 1
                jn += step
            ja = min(jc, nw - 2) if nw > 1 else 0
            fx = (j - ja * step) * inv if nw > 1 else 0.0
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
                ib, jb = min(i // step, nh - 1), min(jc, nw - 1)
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


# ---------------------------------------------------------------------------- resampling
def resampler(engine: str, n: int):
    """The compiled bilinear resampling, or None for the numpy path (:func:`resample_numpy`)."""
    return _compiled("resample", engine, n, lambda jit: jit(_k_resample))


def _k_resample(img, x0, y0, col, row, step, seen, integer, lo, hi, nodata, bump, out):
    """out[i, j, :] for every seen map pixel (i, j) of a block: the image window ``img`` (rows,
    cols, bands: pixel-interleaved, the bands of a pixel side by side in memory; its pixel
    (0, 0) is the image's (x0, y0)) interpolated bilinearly at the source point the lattice
    ``col``, ``row`` (nh, nw, every ``step``-th map pixel, a power of two) gives it.

    The lattice is interpolated as :func:`_k_classify` does; the image as GDAL's bilinear warp
    kernel does (pixel centres at +0.5, the four neighbours clamped to the window, integer types
    rounded half up and clamped to ``lo`` … ``hi``); an integer value equal to ``nodata`` is
    moved by ``bump`` (a seen pixel must not read as no data).  Other pixels are left as they are.
    """
    wh, ww, nb = img.shape
    h, w = seen.shape
    nh, nw = col.shape
    inv = 1.0 / step  # as in _k_classify: step is a power of two
    for i in range(h):
        ia = min(i // step, nh - 2)
        fy = (i - ia * step) * inv
        jc, jn = 0, step  # j // step, kept by counting (no division per pixel), and its next start
        for j in range(w):
            if j == jn:
                jc += 1
                jn += step
            if not seen[i, j]:
                continue
            ja = min(jc, nw - 2)
            fx = (j - ja * step) * inv
            w00, w10 = (1 - fx) * (1 - fy), fx * (1 - fy)
            w01, w11 = (1 - fx) * fy, fx * fy
            c = w00 * col[ia, ja] + w10 * col[ia, ja + 1] + w01 * col[ia + 1, ja] + w11 * col[ia + 1, ja + 1]
            r = w00 * row[ia, ja] + w10 * row[ia, ja + 1] + w01 * row[ia + 1, ja] + w11 * row[ia + 1, ja + 1]
            x = c - x0 - 0.5
            y = r - y0 - 0.5
            fpx, fpy = np.floor(x), np.floor(y)
            px, py = int(fpx), int(fpy)
            dx, dy = x - fpx, y - fpy
            p0, p1 = min(max(px, 0), ww - 1), min(max(px + 1, 0), ww - 1)
            q0, q1 = min(max(py, 0), wh - 1), min(max(py + 1, 0), wh - 1)
            for b in range(nb):
                v = ((img[q0, p0, b] * (1 - dx) + img[q0, p1, b] * dx) * (1 - dy)
                     + (img[q1, p0, b] * (1 - dx) + img[q1, p1, b] * dx) * dy)
                if integer:
                    v = min(max(np.floor(v + 0.5), lo), hi)
                    if v == nodata:
                        v += bump
                out[i, j, b] = v


def resample_numpy(img, x0, y0, c, r, integer, lo, hi):
    """:func:`_k_resample`'s interpolation at source points c, r (n,): (n, bands) values."""
    wh, ww, nb = img.shape
    x, y = c - x0 - 0.5, r - y0 - 0.5
    px, py = np.floor(x), np.floor(y)
    dx, dy = (x - px)[:, None], (y - py)[:, None]
    px, py = px.astype(np.int64), py.astype(np.int64)
    p0, p1 = np.clip(px, 0, ww - 1), np.clip(px + 1, 0, ww - 1)
    q0, q1 = np.clip(py, 0, wh - 1), np.clip(py + 1, 0, wh - 1)
    v = ((img[q0, p0] * (1 - dx) + img[q0, p1] * dx) * (1 - dy)
         + (img[q1, p0] * (1 - dx) + img[q1, p1] * dx) * dy)
    if integer:
        if np.iscomplexobj(v):
            return np.clip(np.floor(v.real + 0.5), lo, hi) + 1j * np.clip(np.floor(v.imag + 0.5), lo, hi)
        return np.clip(np.floor(v + 0.5), lo, hi)
    return v


# ---------------------------------------------------------------------------- overviews
def halver(engine: str, n: int):
    """The compiled 2 × 2 averaging, or None for the numpy path (:func:`halve_numpy`)."""
    return _compiled("halve", engine, n, lambda jit: jit(_k_halve))


def _k_halve(data, nodata, floats, out):
    """out (⌈rows/2⌉, ⌈cols/2⌉, bands): the mean of each 2 × 2 cell's pixels of ``data`` (rows,
    cols, bands) that are not no-data (NaN for floats), no-data where none is; integers rounded
    half up — in integers, (2·sum + n) // 2n: ⌊sum/n + ½⌋ exactly (for n = 3 the mean is never
    halfway).  An odd last row or column averages what it has."""
    h, w, nb = data.shape
    nd = data.dtype.type(0) if floats else data.dtype.type(nodata)
    for i2 in range(out.shape[0]):
        i = 2 * i2
        i1 = min(i + 1, h - 1)
        two_i = i + 1 < h
        for j2 in range(out.shape[1]):
            j = 2 * j2
            j1 = min(j + 1, w - 1)
            two_j = j + 1 < w
            for b in range(nb):
                v00, v01, v10, v11 = data[i, j, b], data[i, j1, b], data[i1, j, b], data[i1, j1, b]
                if floats:
                    k00, k01, k10, k11 = v00 == v00, v01 == v01, v10 == v10, v11 == v11
                else:
                    k00, k01, k10, k11 = v00 != nd, v01 != nd, v10 != nd, v11 != nd
                k01 = k01 and two_j
                k10 = k10 and two_i
                k11 = k11 and two_i and two_j
                n = np.int64(k00) + np.int64(k01) + np.int64(k10) + np.int64(k11)
                if floats:  # summed in the pixels' order, in float64
                    s = 0.0
                    if k00:
                        s += v00
                    if k01:
                        s += v01
                    if k10:
                        s += v10
                    if k11:
                        s += v11
                    out[i2, j2, b] = s / n if n else nodata
                else:
                    si = np.int64(0)
                    if k00:
                        si += np.int64(v00)
                    if k01:
                        si += np.int64(v01)
                    if k10:
                        si += np.int64(v10)
                    if k11:
                        si += np.int64(v11)
                    out[i2, j2, b] = (2 * si + n) // (2 * n) if n else nd


def halve_numpy(data, nodata, floats):
    """:func:`_k_halve` with whole-array operations."""
    h, w, nb = data.shape
    valid = ~np.isnan(data) if floats else data != nodata
    v = np.zeros((h + h % 2, w + w % 2, nb))
    v[:h, :w] = np.where(valid, data, 0)
    c = np.zeros(v.shape, dtype=np.uint8)
    c[:h, :w] = valid
    s = v[::2, ::2] + v[1::2, ::2] + v[::2, 1::2] + v[1::2, 1::2]
    k = c[::2, ::2] + c[1::2, ::2] + c[::2, 1::2] + c[1::2, 1::2]
    with np.errstate(invalid="ignore", divide="ignore"):
        m = s / k
    if not floats:
        m = np.floor(m + 0.5)
    return np.where(k > 0, m, nodata).astype(data.dtype)


# ---------------------------------------------------------------------------- exact sources
def exact(engine: str, n: int):
    """The compiled heights and projections of :func:`.ortho._exact_sources` — (heights,
    projection) kernels — or None for its numpy path (the same numbers, bit for bit)."""
    def build(jit):
        import numba

        g = globals()
        if not hasattr(g["_k_correction"], "py_func"):  # compiled code calls the compiled helper
            g["_k_correction"] = raycast.pose_use_jit(numba, inline="always")(g["_k_correction"])
        return jit(_k_heights), jit(_k_project)

    return _compiled("exact", engine, n, build)


def psi(engine: str, n: int):
    """The compiled polynomial Ψ (:meth:`.terrain._Poly.value`), or None for its numpy path."""
    return _compiled("psi", engine, n, lambda jit: jit(_k_psi_poly))


def _k_heights(Z, u, v, fill, out):
    """out (n,): the DEM's bilinear height at node coordinates u, v (n,) — the operations of
    :meth:`.dem.DEM.sample`, in its order — and ``fill`` where it has none (off the grid, no data)."""
    ny, nx = Z.shape
    for k in range(u.shape[0]):
        a, b = u[k], v[k]
        z = np.nan
        if a >= 0 and a <= nx - 1 and b >= 0 and b <= ny - 1:
            j = min(int(a), nx - 2)
            i = min(int(b), ny - 2)
            fx, fy = a - j, b - i
            # np.float64, not float(): numba's float() of a float32 post stays float32
            z00, z10 = np.float64(Z[i, j]), np.float64(Z[i, j + 1])
            z01, z11 = np.float64(Z[i + 1, j]), np.float64(Z[i + 1, j + 1])
            e, g, q = z10 - z00, z01 - z00, z00 - z10 - z01 + z11
            z = z00 + e * fx + g * fy + q * fx * fy
        out[k] = z if np.isfinite(z) else fill


def _k_project(Wp, q, C, f, x0, y0, dist_coef, newton_steps, pxs, pys, width, height, src, dist,
               front):
    """src (n, 2) the raw-image pixels of the working-frame points Wp (n, 3), q (n, 3) their
    camera coordinates Rᵀ·(Wp − C) (numpy's product: its rounding, not a loop's) — the collinearity
    equations (the paper's eq. 1) and the inverse of the Brown correction, in the operations and
    order of :func:`.projection.project_work` and :func:`.projection.distort` (Newton's method
    over all points at once, until no point moves) — where finite, else the distortion-free
    pixels, clamped to the image's size on each side; dist (n,) |Wp − C|; front (n,) q_z < 0.
    ``dist_coef`` (k1, k2, k3, p1, p2), all zero: no distortion."""
    n = Wp.shape[0]
    k1, k2, k3, p1, p2 = dist_coef[0], dist_coef[1], dist_coef[2], dist_coef[3], dist_coef[4]
    zero = k1 == 0 and k2 == 0 and k3 == 0 and p1 == 0 and p2 == 0
    xc = np.empty(n)
    yc = np.empty(n)
    for k in range(n):
        d0, d1, d2 = Wp[k, 0] - C[0], Wp[k, 1] - C[1], Wp[k, 2] - C[2]
        q0, q1, qz = q[k, 0], q[k, 1], q[k, 2]
        front[k] = qz < 0
        dist[k] = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if qz < 0:
            xc[k] = x0 - f * q0 / qz
            yc[k] = y0 - f * q1 / qz
        else:
            xc[k] = np.nan
            yc[k] = np.nan
    x = xc.copy()
    y = yc.copy()
    if not zero:
        for _ in range(newton_steps):
            moved = False
            for k in range(n):
                fx, fy, a, b, c = _k_correction(k1, k2, k3, p1, p2, x[k] - x0, y[k] - y0)
                rx, ry = x[k] + fx - xc[k], y[k] + fy - yc[k]
                det = a * c - b * b
                dx = (c * rx - b * ry) / det
                dy = (a * ry - b * rx) / det
                x[k] -= dx
                y[k] -= dy
                if np.abs(dx) + np.abs(dy) > 1e-13:
                    moved = True
            if not moved:
                break
    w2, h2 = width / 2.0, height / 2.0
    for k in range(n):
        c0, r0 = x[k] / pxs + w2, h2 - y[k] / pys
        if not np.isfinite(c0):
            c0 = xc[k] / pxs + w2
        if not np.isfinite(r0):
            r0 = h2 - yc[k] / pys
        if c0 == c0:  # np.clip's NaN stays NaN
            c0 = min(max(c0, -width), 2.0 * width)
        if r0 == r0:
            r0 = min(max(r0, -height), 2.0 * height)
        src[k, 0] = c0
        src[k, 1] = r0


def _k_psi_poly(u, v, z, centre, scale, coef, deg, out):
    """out (n, 3): Ψ(u, v, z) = A(u, v) + z·B(u, v), the polynomial of :class:`.terrain._Poly`
    (``coef`` its (terms, 3) coefficients) at the points u, v, z (n,) — its operations in its
    order (the powers by repeated products, each axis's terms summed from the first on), so the
    same numbers bit for bit as the numpy pass.  Term by term over a chunk of points, as numpy
    does over all of them: the points' sums are independent, so the loop over them vectorises
    (a loop over the terms per point would wait on each sum's previous term)."""
    na = (deg + 1) * (deg + 2) // 2
    nb = deg * (deg + 1) // 2
    n = u.shape[0]
    chunk = 256
    pa = np.empty((deg + 1, chunk))
    pb = np.empty((deg + 1, chunk))
    m = np.empty(chunk)
    acc = np.zeros((6, chunk))  # B stays zero for a polynomial of degree 0
    for p0 in range(0, n, chunk):
        c = min(chunk, n - p0)
        for p in range(c):
            pa[0, p] = 1.0
            pb[0, p] = 1.0
        if deg:  # numpy's 1·a is a
            for p in range(c):
                pa[1, p] = (u[p0 + p] - centre[0]) / scale[0]
                pb[1, p] = (v[p0 + p] - centre[1]) / scale[1]
        for t in range(2, deg + 1):
            for p in range(c):
                pa[t, p] = pa[t - 1, p] * pa[1, p]
                pb[t, p] = pb[t - 1, p] * pb[1, p]
        k = 0
        for t in range(deg + 1):
            for q in range(t + 1):
                i, j = t - q, q
                if i and j:
                    for p in range(c):
                        m[p] = pa[i, p] * pb[j, p]
                elif j == 0:
                    m[:c] = pa[i, :c]
                else:
                    m[:c] = pb[j, :c]
                for ax in range(3):
                    ca = coef[k, ax]
                    if k == 0:
                        for p in range(c):
                            acc[ax, p] = m[p] * ca
                    else:
                        for p in range(c):
                            acc[ax, p] = acc[ax, p] + m[p] * ca
                    if k < nb:
                        cb = coef[na + k, ax]
                        if k == 0:
                            for p in range(c):
                                acc[3 + ax, p] = m[p] * cb
                        else:
                            for p in range(c):
                                acc[3 + ax, p] = acc[3 + ax, p] + m[p] * cb
                k += 1
        for p in range(c):
            for ax in range(3):
                out[p0 + p, ax] = acc[ax, p] + z[p0 + p] * acc[3 + ax, p]


def _k_correction(k1, k2, k3, p1, p2, xb, yb):
    """:func:`.projection._correction_and_jacobian`, one point."""
    r2 = xb * xb + yb * yb
    radial = k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2
    dr = k1 + 2.0 * k2 * r2 + 3.0 * k3 * r2 * r2
    fx = xb * radial + p1 * (r2 + 2.0 * xb * xb) + 2.0 * p2 * xb * yb
    fy = yb * radial + 2.0 * p1 * xb * yb + p2 * (r2 + 2.0 * yb * yb)
    a = 1.0 + radial + 2.0 * xb * xb * dr + 6.0 * p1 * xb + 2.0 * p2 * yb
    b = 2.0 * xb * yb * dr + 2.0 * p1 * yb + 2.0 * p2 * xb
    c = 1.0 + radial + 2.0 * yb * yb * dr + 2.0 * p1 * xb + 6.0 * p2 * yb
    return fx, fy, a, b, c
