"""First intersection of rays with a DEM's bilinear surface: a max-mipmap march on the DEM's grid.

Rays come in the DEM's own grid space (node-grid coordinates u, v and the DEM's heights z,
:mod:`.dem`) as chains of straight segments (:mod:`.terrain` makes them).  Along a segment the
march visits the cells of the DEM's maximum mipmap (:attr:`.dem.DEM.pyramid`) in the order the
ray crosses them: a block whose highest post lies below the ray's lowest point over the block
is skipped whole (and the march climbs to the next coarser level when it crosses that level's
boundary); any other block is descended into, two levels at a time, from where a falling ray
comes down to the block's highest post (nothing before that can be met); a cell of the DEM
itself (level 0) is tested exactly.  Over a cell the ray's height is linear and the bilinear
surface's height along the ray's straight track a quadratic in the parameter, so their
difference is a quadratic whose first root in the cell (or before the vertex, for a ray that
dips in and out of one cell) is the intersection — the limit of a bisection, in closed form.
Nothing is sampled, so no step can jump over a ridge, however steep the terrain or grazing the
ray.

Two engines give the same answers: ``numpy`` (every ray in lockstep, the tested reference) and
``numba`` (the optional ``fast`` extra: one compiled loop per chunk of rays, chunks on worker
threads).  ``auto`` takes numba when it is installed, for :data:`AUTO_NUMBA_FROM` rays or more
(or once it is loaded); ``RESECT_RAY_ENGINE=numpy`` keeps numpy.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .errors import ResectError
from .i18n import N_

HIT, MISS, BELOW, ENTERS_BELOW, NO_DATA = 0, 1, 2, 3, 4
ENGINES = ("auto", "numpy", "numba")
_CHUNK = 16384
AUTO_NUMBA_FROM = 20_000  # rays: fewer are marched by numpy unless the kernel is loaded already
# the pose-use kernels are built (decorated, their helpers swapped for compiled ones) by one
# thread at a time: the orthophoto's worker threads ask for them at once (re-entrant: a build
# may ask for another kernel)
BUILD_LOCK = threading.RLock()
_BUILT = {}  # name → what built() made of it (False: numba is missing)


def march(dem, knots, nseg=None, engine: str = "auto", threads=None):
    """The first intersection of each ray with the DEM.

    Parameters
    ----------
    dem : DEM
    knots : ndarray, shape (n, K + 1, 3)
        Each ray as K straight segments between knots (u, v, z) in the DEM's grid space.
    nseg : ndarray of int, shape (n,), optional
        Segments to march per ray (default K).
    engine : {"auto", "numpy", "numba"}

    Returns
    -------
    seg : ndarray of int64 (n,)
        The segment of the hit (or of the event), −1 for a miss.
    s : ndarray (n,)
        The parameter (0 … 1) on that segment.
    code : ndarray of int8 (n,)
        ``HIT``; ``MISS`` (left the DEM without meeting it); ``BELOW`` (the ray starts under
        the surface); ``ENTERS_BELOW`` (it enters the DEM's extent from a side below the
        surface there: the ground it meets lies off the DEM); ``NO_DATA`` (it goes into a no-data
        area lower than a post on the area's rim: what it meets there is unknown).
    """
    if engine not in ENGINES:
        raise ResectError(N_("intersect: unknown engine {engine!r} (use {values})").format(
                              engine=engine, values=', '.join(ENGINES)), field="engine")
    knots = np.ascontiguousarray(knots, dtype=np.float64)
    n, k1 = knots.shape[:2]
    nseg = np.full(n, k1 - 1, dtype=np.int64) if nseg is None else np.asarray(nseg, dtype=np.int64)
    pyr = dem.pyramid
    kernel = _kernel(engine, n)
    if kernel is None:
        return _march_numpy(dem.heights, pyr, knots, nseg)
    seg = np.full(n, -1, dtype=np.int64)
    s = np.full(n, np.nan)
    code = np.full(n, MISS, dtype=np.int8)
    wid, hei = _level_sizes(dem, pyr)
    args = (dem.heights, pyr.data, pyr.offsets, wid, hei)

    def run(i, j):
        kernel(knots[i:j], nseg[i:j], *args, seg[i:j], s[i:j], code[i:j])

    in_chunks(run, n, _CHUNK, threads)
    return seg, s, code


def in_chunks(run, n, chunk, threads=None):
    """``run(i, j)`` over the chunks of ``chunk`` rays of ``n``, on worker threads (one a CPU, or
    ``threads``): the compiled kernels let go of the GIL."""
    bounds = [(i, min(n, i + chunk)) for i in range(0, n, chunk)]
    workers = max(1, min(int(threads or os.cpu_count() or 1), len(bounds)))
    if workers == 1:
        for i, j in bounds:
            run(i, j)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            list(pool.map(lambda b: run(*b), bounds))


def _level_sizes(dem, pyr):
    """Cells a side per level, level 0 (the DEM's own cells) included."""
    nx, ny = dem.nodes
    wid, hei = pyr.widths.copy(), pyr.heights.copy()
    wid[0], hei[0] = nx - 1, ny - 1
    return wid, hei


def _kernel(engine, n=None):
    """The compiled march, or None for the numpy engine.  ``auto`` compiles it (a few seconds
    the first time, then from numba's cache) only for this many rays at once, or once loaded."""
    if numpy_only(engine):
        return None
    if engine == "auto" and "march" not in _BUILT and n is not None and n < AUTO_NUMBA_FROM:
        return None
    return built("march", lambda: _build_kernel(engine)) or None


def numpy_only(engine) -> bool:
    """Whether ``engine`` is the numpy engine: asked for, or ``auto`` under RESECT_RAY_ENGINE=numpy."""
    return engine == "numpy" or (engine == "auto" and os.environ.get("RESECT_RAY_ENGINE") == "numpy")


def built(name, build):
    """``build()``'s result for ``name``, made once in the process: the first thread to ask
    builds it, the others asking meanwhile wait for it (:data:`BUILD_LOCK`)."""
    k = _BUILT.get(name)
    if k is None:
        with BUILD_LOCK:
            k = _BUILT.get(name)
            if k is None:
                k = _BUILT[name] = build()
    return k


def _build_kernel(engine):
    """The compiled march, or False without numba (an error if ``engine="numba"`` asked for it)."""
    try:
        import numba
    except ImportError:
        if engine == "numba":
            raise ResectError(N_("intersect: engine='numba' needs numba (pip install resect[fast])"),
                              field="engine") from None
        return False
    return compile_helpers(numba)(_march_kernel)


_HELPERS = ("_first_root", "_cell_root", "_cell", "_descend", "_march_ray")


def pose_use_jit(numba, **options):
    """``numba.njit(nogil=True, **options)`` cached on disk in the pose-use kernels' own folder
    (:mod:`.batch.jit_cache`: per environment, keyed by these kernels' sources — numba's own
    cache would load a kernel compiled before an edit of a module it calls)."""
    from .batch.jit_cache import jit

    return jit(numba, "pose_use", nogil=True, **options)


def compile_helpers(numba):
    """Compile the scalar helpers in place (compiled code resolves the functions it calls as
    its module's globals, when it is compiled) and return the jit decorator used."""
    jit = pose_use_jit(numba)
    g = globals()
    for name in _HELPERS:
        if not hasattr(g[name], "py_func"):  # not compiled yet
            g[name] = jit(g[name])
    return jit


# ---------------------------------------------------------------------------- scalar kernel
def _march_kernel(knots, nseg, Z, pyr, offs, wid, hei, out_seg, out_s, out_code):
    """The compiled engine: plain loops over one chunk of rays (numba compiles this).

    ``wid``/``hei``: cells a side per level, level 0 (the DEM's own cells) included.
    """
    for i in range(knots.shape[0]):
        code, seg, s = _march_ray(knots[i], nseg[i], Z, pyr, offs, wid, hei)
        out_code[i] = code
        out_seg[i] = seg
        out_s[i] = s


def _march_ray(kn, nseg, Z, pyr, offs, wid, hei):  # noqa: C901
    """One ray, its knots ``kn`` (K + 1, 3), ``nseg`` segments: (code, segment, s)."""
    ny, nx = Z.shape
    top = offs.shape[0] - 1
    hit_s = np.nan
    for k in range(nseg):
        p0u, p0v, p0z = kn[k, 0], kn[k, 1], kn[k, 2]
        du, dv, dz = kn[k + 1, 0] - p0u, kn[k + 1, 1] - p0v, kn[k + 1, 2] - p0z
        if not (np.isfinite(p0u) and np.isfinite(du) and np.isfinite(p0v) and np.isfinite(dv)
                and np.isfinite(p0z) and np.isfinite(dz)):
            break
        # clip the segment to the posts' box
        sa, sb = 0.0, 1.0
        empty = False
        for ax in range(2):
            p = p0u if ax == 0 else p0v
            d = du if ax == 0 else dv
            hi = (nx - 1.0) if ax == 0 else (ny - 1.0)
            if d != 0.0:
                s1, s2 = (0.0 - p) / d, (hi - p) / d
                if s1 > s2:
                    s1, s2 = s2, s1
                sa, sb = max(sa, s1), min(sb, s2)
            elif p < 0.0 or p > hi:
                empty = True
        if empty or sa >= sb:
            continue
        clipped = sa > 0.0
        first = (k == 0) or clipped
        iu = 1.0 / du if du != 0.0 else np.inf
        iv = 1.0 / dv if dv != 0.0 else np.inf
        idz = 1.0 / dz if dz != 0.0 else 0.0
        # start at the finest level whose blocks are as long as the segment (it then spans two
        # blocks a side at most), not at the top: the levels above would only be descended
        # through, and the march climbs back when it crosses a block's boundary
        ext = max(abs(du), abs(dv)) * (sb - sa)
        L = 0
        while L < top and float(1 << L) < ext:
            L += 1
        s = sa
        inv = 1.0 / float(1 << L)
        a = _cell(p0u + s * du, du, inv, wid[L])
        b = _cell(p0v + s * dv, dv, inv, hei[L])
        result = MISS
        guard = 4 * (nx + ny) * (top + 2) + 64
        while guard > 0:
            guard -= 1
            size = float(1 << L)
            su = ((a + 1) * size - p0u) * iu if du > 0 else ((a * size - p0u) * iu if du < 0 else np.inf)
            sv = ((b + 1) * size - p0v) * iv if dv > 0 else ((b * size - p0v) * iv if dv < 0 else np.inf)
            se = min(su, sv)
            last = se >= sb
            if last:
                se = sb
            if se < s:
                se = s
            zlo = p0z + (se if dz < 0 else s) * dz
            skip = True
            if L > 0:
                top_post = pyr[offs[L] + b * wid[L] + a]
                if zlo <= top_post:
                    skip = False
                    # a falling ray is above every post of the block until it comes down to the
                    # highest: nothing before that point can be met, so the march goes on from it
                    if dz < 0.0:
                        s_top = (top_post - p0z) * idz
                        if s_top > s:
                            s = min(s_top, se)
                    # and into the block two levels down that holds the ray there: the level
                    # between would mostly be descended through (each level a visit), and a
                    # block of it the ray passes over is crossed in two steps instead of one
                    nl = L - 2 if L >= 2 else 0
                    a, b = _descend(a, b, L - nl, p0u + s * du, p0v + s * dv, du, dv,
                                    1.0 / float(1 << nl), wid[nl], hei[nl])
                    L = nl
            else:
                z00, z10 = Z[b, a], Z[b, a + 1]
                z01, z11 = Z[b + 1, a], Z[b + 1, a + 1]
                if np.isfinite(z00) and np.isfinite(z10) and np.isfinite(z01) and np.isfinite(z11):
                    r = _cell_root(p0u + s * du - a, p0v + s * dv - b, p0z + s * dz, du, dv, dz,
                                   np.float64(z00), np.float64(z10), np.float64(z01), np.float64(z11),
                                   se - s)  # float64: numba's float() keeps a float32 float32
                    if r == -2.0:  # under the surface where the cell begins
                        if first and s == sa:
                            result = ENTERS_BELOW if clipped else BELOW
                        else:
                            result = HIT
                        hit_s = s
                        skip = False
                        guard = -1
                    elif r >= 0.0:
                        result = HIT
                        hit_s = s + r
                        skip = False
                        guard = -1
                else:
                    # a no-data cell: transparent, unless the ray passes below a post of its rim
                    mx = -np.inf
                    for zc in (z00, z10, z01, z11):
                        if np.isfinite(zc) and zc > mx:
                            mx = zc
                    if zlo <= mx:
                        result = NO_DATA
                        hit_s = s
                        skip = False
                        guard = -1
            if skip:
                if last:
                    break
                if su <= sv:
                    na = a + (1 if du > 0 else -1)
                    if na < 0 or na >= wid[L]:
                        break
                    up = (na >> 1) != (a >> 1)
                    a = na
                else:
                    nb = b + (1 if dv > 0 else -1)
                    if nb < 0 or nb >= hei[L]:
                        break
                    up = (nb >> 1) != (b >> 1)
                    b = nb
                s = se
                if up and L < top:
                    L += 1
                    a >>= 1
                    b >>= 1
        if result != MISS:
            return result, k, hit_s
    return MISS, -1, np.nan


def _descend(a, b, sh, pu, pv, du, dv, inv, w, h):
    """The block, ``sh`` levels down (1/``inv`` base cells a side, ``w`` × ``h`` of them), inside
    block (a, b) that holds the point (pu, pv): the one ahead on a boundary, as :func:`_cell`."""
    span = (1 << sh) - 1
    a0, b0 = a << sh, b << sh
    na = min(max(_cell(pu, du, inv, w), a0), a0 + span)
    nb = min(max(_cell(pv, dv, inv, h), b0), b0 + span)
    return min(na, w - 1), min(nb, h - 1)


def _cell(p, d, inv, w):
    """The cell (of 1/``inv`` base cells, a power of two) holding coordinate p, the one ahead
    when p lies on a boundary and the ray goes down; clamped into 0 … w − 1.  A product, not a
    quotient: scaling by a power of two is exact either way, and a division is the slowest
    step on the march's path from one block to the next."""
    x = p * inv
    c = int(np.floor(x))
    if d < 0 and c == x:
        c -= 1
    return min(max(c, 0), w - 1)


def _cell_root(fu, fv, zr, du, dv, dz, z00, z10, z01, z11, T):
    """First τ in [0, T] where the ray (height zr + τ·dz at fractional cell position
    (fu + τ·du, fv + τ·dv)) meets the bilinear patch; −1 for none, −2 when it starts below.

    f(τ) = c0 + c1 τ + c2 τ² is the ray's height above the patch; the patch is
    h = z00 + e·fu + g·fv + q·fu·fv with e = z10 − z00, g = z01 − z00, q = z00 − z10 − z01 + z11.
    """
    e, g, q = z10 - z00, z01 - z00, z00 - z10 - z01 + z11
    c0 = zr - (z00 + e * fu + g * fv + q * fu * fv)
    if c0 <= 0.0:
        return -2.0
    c1 = dz - (e * du + g * dv + q * (fu * dv + fv * du))
    c2 = -q * du * dv
    hi = T
    if c0 + (c1 + c2 * T) * T > 0.0:
        # no sign change at the end: a dip below the patch needs the vertex inside the cell
        if c2 <= 0.0:
            return -1.0
        tv = -c1 / (2.0 * c2)
        if not (0.0 < tv < T) or c0 + (c1 + c2 * tv) * tv > 0.0:
            return -1.0
        hi = tv
    return _first_root(c0, c1, c2, hi)


def _first_root(c0, c1, c2, hi):
    """The root of c0 + c1 τ + c2 τ² in (0, hi] where f(0) > 0 ≥ f(hi) (stable closed form)."""
    if abs(c2) * hi <= 1e-12 * abs(c1):
        r = -c0 / c1
    else:
        disc = max(c1 * c1 - 4.0 * c2 * c0, 0.0)
        sq = np.sqrt(disc)
        qq = -0.5 * (c1 + sq) if c1 >= 0 else -0.5 * (c1 - sq)
        r1 = qq / c2
        r2 = c0 / qq if qq != 0.0 else np.inf
        r = np.inf
        if 0.0 <= r1 <= hi * (1.0 + 1e-12) + 1e-15:
            r = r1
        if 0.0 <= r2 <= hi * (1.0 + 1e-12) + 1e-15 and r2 < r:
            r = r2
        if r == np.inf:
            r = hi
    return min(max(r, 0.0), hi)


# ---------------------------------------------------------------------------- numpy engine
def _march_numpy(Z, pyr, knots, nseg):  # noqa: C901
    """The same march with every ray in lockstep (one numpy step per cell visit of all rays)."""
    n = knots.shape[0]
    ny, nx = Z.shape
    top = pyr.top
    widths = pyr.widths.copy()
    heights = pyr.heights.copy()
    widths[0], heights[0] = nx - 1, ny - 1
    out_seg = np.full(n, -1, dtype=np.int64)
    out_s = np.full(n, np.nan)
    out_code = np.full(n, MISS, dtype=np.int8)
    Zf = Z.ravel()

    # ---- state of the active rays (index ``idx`` into the output)
    idx = np.arange(n)
    k = np.zeros(n, dtype=np.int64)
    st = _load(knots, idx, k, nseg, nx, ny)
    keep = st["ok"]
    k = st["k"]  # the first non-empty segment: a ray may start outside the posts' box
    idx, k = idx[keep], k[keep]
    st = {key: val[keep] for key, val in st.items()}

    def start(st):
        L = np.full(len(st["sa"]), top, dtype=np.int64)
        s = st["sa"].copy()
        size = 2.0 ** L
        a = _cell_np(st["pu"] + s * st["du"], st["du"], size, widths[L])
        b = _cell_np(st["pv"] + s * st["dv"], st["dv"], size, heights[L])
        return L, s, a, b

    L, s, a, b = start(st)
    guard = 4 * (nx + ny) * (top + 2) + 64
    while len(idx) and guard > 0:
        guard -= 1
        pu, pv, pz, du, dv, dz, sa, sb = (st[x] for x in ("pu", "pv", "pz", "du", "dv", "dz", "sa", "sb"))
        size = 2.0 ** L
        wl, hl = widths[L], heights[L]
        iu, iv = st["iu"], st["iv"]
        su = np.where(du > 0, ((a + 1) * size - pu) * iu, np.where(du < 0, (a * size - pu) * iu, np.inf))
        sv = np.where(dv > 0, ((b + 1) * size - pv) * iv, np.where(dv < 0, (b * size - pv) * iv, np.inf))
        se = np.minimum(su, sv)
        last = se >= sb
        se = np.where(last, sb, se)
        se = np.maximum(se, s)
        zlo = pz + np.where(dz < 0, se, s) * dz
        coarse = L > 0
        skip = np.ones(len(idx), dtype=bool)
        # coarse blocks: skip or descend into the child block that holds the ray at s
        cz = np.flatnonzero(coarse)
        if cz.size:
            m = pyr.data[pyr.offsets[L[cz]] + b[cz] * widths[L[cz]] + a[cz]]
            low = zlo[cz] <= m
            dn = cz[low]
            skip[dn] = False
            if dn.size:
                # on from where a falling ray comes down to the block's highest post, into the
                # block two levels down that holds it (the scalar march's rules)
                sd, fall = s[dn], dz[dn] < 0.0
                with np.errstate(divide="ignore", invalid="ignore"):
                    s_top = (m[low] - pz[dn]) * (1.0 / dz[dn])  # as the scalar march: × 1/dz
                s[dn] = sd = np.where(fall & (s_top > sd), np.minimum(s_top, se[dn]), sd)
                nl = np.where(L[dn] >= 2, L[dn] - 2, 0)
                sh = L[dn] - nl
                for cell, p, d, lim in ((a, pu, du, widths), (b, pv, dv, heights)):
                    first_child = cell[dn] << sh
                    c = _cell_np(p[dn] + sd * d[dn], d[dn], 2.0 ** nl, lim[nl])
                    last_child = np.minimum(first_child + (1 << sh) - 1, lim[nl] - 1)
                    cell[dn] = np.minimum(np.maximum(c, first_child), last_child)
                L[dn] = nl
        # base cells: the exact test
        bz = np.flatnonzero(~coarse)
        done = np.zeros(len(idx), dtype=bool)
        if bz.size:
            ab, bb = a[bz], b[bz]
            base = bb * nx + ab
            z00, z10 = Zf[base].astype(float), Zf[base + 1].astype(float)
            z01, z11 = Zf[base + nx].astype(float), Zf[base + nx + 1].astype(float)
            fin = np.isfinite(z00) & np.isfinite(z10) & np.isfinite(z01) & np.isfinite(z11)
            r = np.full(bz.size, -1.0)
            f = np.flatnonzero(fin)
            sf = s[bz][f]
            g = bz[f]
            r[f] = _cell_root_np(pu[g] + sf * du[g] - ab[f], pv[g] + sf * dv[g] - bb[f], pz[g] + sf * dz[g],
                                 du[g], dv[g], dz[g], z00[f], z10[f], z01[f], z11[f], se[g] - sf)
            below = r == -2.0
            hit = r >= 0.0
            # no-data cells: transparent unless the ray passes below a post of their rim
            nd = np.flatnonzero(~fin)
            if nd.size:
                rim = np.fmax(np.fmax(z00[nd], z10[nd]), np.fmax(z01[nd], z11[nd]))
                g = bz[nd]
                low = zlo[g] <= rim
                stop = g[low]
                skip[stop] = False
                done[stop] = True
                out_seg[idx[stop]] = k[stop]
                out_s[idx[stop]] = s[stop]
                out_code[idx[stop]] = NO_DATA
            ev = bz[below | hit]
            skip[ev] = False
            done[ev] = True
            rows = idx[ev]
            out_seg[rows] = k[ev]
            out_s[rows] = np.where(below[below | hit], s[ev], s[ev] + r[below | hit])
            first_start = (k[ev] == 0) | st["clipped"][ev]
            first_start &= s[ev] == sa[ev]
            code = np.full(ev.size, HIT, dtype=np.int8)
            bel = below[below | hit] & first_start
            code[bel] = np.where(st["clipped"][ev][bel], ENTERS_BELOW, BELOW)
            out_code[rows] = code
        # skipping: the next block along the ray, or the end of the segment
        sk = np.flatnonzero(skip)
        seg_end = np.zeros(len(idx), dtype=bool)
        if sk.size:
            seg_end[sk[last[sk]]] = True
            mv = sk[~last[sk]]
            byu = su[mv] <= sv[mv]
            mu, mvv = mv[byu], mv[~byu]
            na = a[mu] + np.where(du[mu] > 0, 1, -1)
            nb = b[mvv] + np.where(dv[mvv] > 0, 1, -1)
            out_u = (na < 0) | (na >= wl[mu])
            out_v = (nb < 0) | (nb >= hl[mvv])
            seg_end[mu[out_u]] = True
            seg_end[mvv[out_v]] = True
            upu = (na >> 1) != (a[mu] >> 1)
            upv = (nb >> 1) != (b[mvv] >> 1)
            a[mu] = np.where(out_u, a[mu], na)
            b[mvv] = np.where(out_v, b[mvv], nb)
            s[mv] = se[mv]
            up = np.zeros(len(idx), dtype=bool)
            up[mu[~out_u & upu]] = True
            up[mvv[~out_v & upv]] = True
            up &= L < top
            L[up] += 1
            a[up] >>= 1
            b[up] >>= 1
        # rays whose segment ended: the next segment, or a miss
        nxt = np.flatnonzero(seg_end)
        if nxt.size:
            k[nxt] += 1
            new = _load(knots, idx[nxt], k[nxt], nseg, nx, ny)
            has = new["ok"]
            done[nxt[~has]] = True
            fill = nxt[has]
            for key in st:
                st[key][fill] = new[key][has]
            k[fill] = new["k"][has]
            L2, s2, a2, b2 = start({key: val[has] for key, val in new.items()})
            L[fill], s[fill], a[fill], b[fill] = L2, s2, a2, b2
        if done.any():
            keep = ~done
            idx, k, L, s, a, b = idx[keep], k[keep], L[keep], s[keep], a[keep], b[keep]
            st = {key: val[keep] for key, val in st.items()}
    return out_seg, out_s, out_code


def _load(knots, rows, k, nseg, nx, ny):
    """Segment k (or the next non-empty one) of each ray, clipped to the posts' box."""
    m = len(rows)
    out = {key: np.zeros(m) for key in ("pu", "pv", "pz", "du", "dv", "dz", "sa", "sb", "iu", "iv")}
    out["clipped"] = np.zeros(m, dtype=bool)
    out["ok"] = np.zeros(m, dtype=bool)
    out["k"] = k.copy()
    todo = np.arange(m)
    kk = k.copy()
    while todo.size:
        live = kk[todo] < nseg[rows[todo]]
        todo = todo[live]
        if not todo.size:
            break
        r, kt = rows[todo], kk[todo]
        p0 = knots[r, kt]
        d = knots[r, kt + 1] - p0
        fin = np.all(np.isfinite(p0), axis=1) & np.all(np.isfinite(d), axis=1)
        sa = np.zeros(todo.size)
        sb = np.ones(todo.size)
        empty = ~fin
        for ax, hi in ((0, nx - 1.0), (1, ny - 1.0)):
            p, dd = p0[:, ax], d[:, ax]
            with np.errstate(divide="ignore", invalid="ignore"):
                s1, s2 = (0.0 - p) / dd, (hi - p) / dd
            lo, up = np.minimum(s1, s2), np.maximum(s1, s2)
            zero = dd == 0
            empty |= zero & ((p < 0) | (p > hi))
            sa = np.where(zero, sa, np.maximum(sa, lo))
            sb = np.where(zero, sb, np.minimum(sb, up))
        good = ~empty & (sa < sb)
        g = todo[good]
        for key, val in (("pu", p0[:, 0]), ("pv", p0[:, 1]), ("pz", p0[:, 2]), ("du", d[:, 0]),
                         ("dv", d[:, 1]), ("dz", d[:, 2]), ("sa", sa), ("sb", sb)):
            out[key][g] = val[good]
        with np.errstate(divide="ignore"):
            out["iu"][g] = np.where(d[good, 0] != 0, 1.0 / d[good, 0], np.inf)
            out["iv"][g] = np.where(d[good, 1] != 0, 1.0 / d[good, 1], np.inf)
        out["clipped"][g] = sa[good] > 0
        out["ok"][g] = True
        out["k"][g] = kt[good]
        # a finite but empty segment: try the next; a NaN knot ends the ray
        retry = todo[~good & fin]
        kk[retry] += 1
        todo = retry
    return out


def _cell_np(p, d, size, w):
    x = p / size
    c = np.floor(x)
    c = np.where((d < 0) & (c == x), c - 1, c)
    return np.minimum(np.maximum(c.astype(np.int64), 0), w - 1)


def _cell_root_np(fu, fv, zr, du, dv, dz, z00, z10, z01, z11, T):
    """:func:`_cell_root`, vectorised."""
    e, g, q = z10 - z00, z01 - z00, z00 - z10 - z01 + z11
    c0 = zr - (z00 + e * fu + g * fv + q * fu * fv)
    c1 = dz - (e * du + g * dv + q * (fu * dv + fv * du))
    c2 = -q * du * dv
    out = np.full(c0.shape, -1.0)
    below = c0 <= 0.0
    out[below] = -2.0
    end_pos = c0 + (c1 + c2 * T) * T > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        tv = -c1 / (2.0 * c2)
        dip = (end_pos & (c2 > 0.0) & (tv > 0.0) & (tv < T) & (c0 + (c1 + c2 * tv) * tv <= 0.0))
    cross = ~below & (~end_pos | dip)
    hi = np.where(dip, tv, T)
    w = np.flatnonzero(cross)
    if w.size:
        out[w] = _first_root_np(c0[w], c1[w], c2[w], hi[w])
    return out


def _first_root_np(c0, c1, c2, hi):
    with np.errstate(divide="ignore", invalid="ignore"):
        lin = np.abs(c2) * hi <= 1e-12 * np.abs(c1)
        disc = np.maximum(c1 * c1 - 4.0 * c2 * c0, 0.0)
        sq = np.sqrt(disc)
        qq = np.where(c1 >= 0, -0.5 * (c1 + sq), -0.5 * (c1 - sq))
        r1 = qq / c2
        r2 = np.where(qq != 0.0, c0 / qq, np.inf)
        lim = hi * (1.0 + 1e-12) + 1e-15
        r = np.full(c0.shape, np.inf)
        r = np.where((r1 >= 0.0) & (r1 <= lim), r1, r)
        r = np.where((r2 >= 0.0) & (r2 <= lim) & (r2 < r), r2, r)
        r = np.where(np.isinf(r), hi, r)
        r = np.where(lin, -c0 / c1, r)
    return np.minimum(np.maximum(r, 0.0), hi)


__all__ = ["BELOW", "ENGINES", "ENTERS_BELOW", "HIT", "MISS", "NO_DATA", "march"]
