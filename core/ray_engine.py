"""The compiled engine of :func:`~.monoplot.intersect` (numba, the optional ``fast`` extra).

The numpy path (:meth:`.terrain.Terrain.cast` and :func:`.monoplot._covariance`) works array
by array: cheap per operation, but a ray passes through a few hundred of them.  Here one
compiled loop per chunk of rays takes each ray from its direction to its hit — the part of it
inside the DEM's box, its chords in the DEM's grid space (Φ by the same fixed-point iteration
on the same map: affine, polynomial or lattice, stopped on its contraction bound:
:attr:`.terrain.Terrain.phi_stop`, and the knots of refined chords to 1 mm:
:attr:`.terrain.Terrain.knot_stop`), the march (:func:`.raycast._march_ray`, the very code of
the numba march), the Newton refinement on the exact curve — and each hit to its covariance
(the same first-order propagation).  Chunks run on worker threads (no GIL).  The answers are
the numpy path's to 1e-7 (Φ's tolerance; tests/core/test_ray_engine.py); ``engine="numpy"``
keeps the numpy path, the tested reference.  The kernels compile twice: for the cubic map
(:func:`scratch` None, its other branches pruned) and for every other map.
"""

from __future__ import annotations

import inspect
import math

import numpy as np

from . import raycast
from .raycast import _march_ray  # noqa: F401 - a global of the kernels: the compiled one replaces it

AFFINE, POLY, LATTICE = 0, 1, 2
_CHUNK = 32768  # rays a task: few enough tasks that handing them out costs nothing (8192 made the
# per-chunk numpy passes, the rays and the points in the control's CRS, cost 30 % more CPU)
_HELPERS = {}  # the per-ray passes' kernels (statuses, centroid), compiled with the others


def kernels(engine: str, n: int):
    """(cast, sigma) compiled kernels, or None for the numpy path (the rules of
    :func:`.raycast._kernel`: ``auto`` compiles for many rays, or once loaded)."""
    if raycast._kernel(engine, n) is None:
        return None
    return raycast.built("ray_engine", _build)


def _build():
    """The (cast, sigma) kernels compiled, and the per-ray passes' into :data:`_HELPERS`."""
    import numba

    raycast.compile_helpers(numba)
    # the small helpers inlined: a call that passes a dozen arrays costs more (reference
    # counting) than the helper's arithmetic
    inline = raycast.pose_use_jit(numba, inline="always")
    g = globals()
    # the march inlined too: a call per ray that passes seven arrays costs as much
    g["_march_ray"] = inline(raycast._march_ray.py_func)
    if inspect.isfunction(g["_prefetch"]):  # the compiled hint (an intrinsic), once
        g["_prefetch"] = _prefetch_intrinsic()
    for name in ("_k_psi3", "_k_psi", "_k_fix", "_k_phi", "_k_jac3", "_k_jac", "_k_dem", "_k_warm",
                 "_k_cp_row", "_k_turn"):
        if not hasattr(g[name], "py_func"):
            g[name] = inline(g[name])
    # the two kernels allocate nothing (their scratch comes in as arguments), so they compile
    # without numba's runtime: with it every array handed to an inlined helper is counted in and
    # out (an atomic add per array per call, a hundred a ray: a quarter of the cast's time, and
    # more when two threads bump the same shared arrays' counts)
    bare = raycast.pose_use_jit(numba, _nrt=False)
    _HELPERS.update(status=bare(_k_status), centroid=bare(_k_centroid), directions=bare(_k_directions))
    return bare(_k_cast), bare(_k_sigma)


def map_params(terrain):
    """Ψ's representation as plain arrays for the kernels (unused parts are small dummies)."""
    kind = AFFINE if terrain.affine else LATTICE
    coef, exps, na, nb = np.zeros((1, 3)), np.zeros((1, 2), np.int64), 0, 0
    centre, scale = np.zeros(2), np.ones(2)
    if not terrain.affine and terrain._poly is not None:
        p = terrain._poly
        kind, coef = POLY, np.ascontiguousarray(p.coef)
        exps = np.array([(t - k, k) for t in range(p.deg + 1) for k in range(t + 1)], dtype=np.int64)
        na, nb = p.na, p.deg * (p.deg + 1) // 2
        centre, scale = np.asarray(p.centre, float), np.asarray(p.scale, float)
    return (kind, np.ascontiguousarray(terrain._M), np.ascontiguousarray(terrain._Minv),
            np.asarray(terrain._g0, float), np.asarray(terrain._w0, float), coef, exps, na, nb, centre, scale,
            terrain._cells, float(terrain._su), float(terrain._sv), int(terrain._nu), int(terrain._nv),
            float(terrain.phi_stop))


def cast(terrain, kernel, C, d, lo, hi, lmax, max_chords, threads=None, refine=True, surface=False,
         gradient=False):
    """Run the compiled cast over chunks of rays: (t, node, code, rising) like Terrain.cast, and
    with ``surface`` (z, W) too: the DEM's height under each hit (the ray's where the DEM has
    none) and Ψ there, as :meth:`.dem.DEM.sample` and :meth:`.terrain.Terrain.to_work` give them
    (NaN without a hit) — in the same pass, while the hit's cells are in the cache; with
    ``gradient`` also (n, 2) (∂z/∂u, ∂z/∂v) there, as :meth:`.dem.DEM.sample_with_gradient`."""
    n = len(d)
    # the kernel writes every row of each (NaN where there is no hit), in the workers
    t = np.empty(n)
    node = np.empty((n, 3))
    code = np.empty(n, dtype=np.int8)
    rising = np.empty(n, dtype=np.bool_)
    zs = np.empty(n) if surface else np.full(1, np.nan)
    ws = np.empty((n, 3)) if surface else np.full((1, 3), np.nan)
    grad = np.empty((n, 2)) if surface else np.full((1, 2), np.nan)
    dem = terrain.dem
    pyr = dem.pyramid
    wid, hei = raycast._level_sizes(dem, pyr)
    mp = map_params(terrain)
    d = np.ascontiguousarray(d, dtype=np.float64)
    C = np.asarray(C, dtype=np.float64)
    lm = float(lmax) if math.isfinite(lmax) else 1e300
    # the knots only to a twentieth of the chords' sag when the hits are refined on the curve
    kstop = float(terrain.knot_stop if refine else terrain.phi_stop)

    def run(i, j):
        kernel(C, d[i:j], *mp, dem.heights, pyr.data, pyr.offsets, wid, hei, lo, hi, lm, int(max_chords),
               kstop, bool(terrain.affine or not refine), float(terrain.cell_size), t[i:j], node[i:j],
               code[i:j], rising[i:j], surface, zs[i:j] if surface else zs, ws[i:j] if surface else ws,
               grad[i:j] if surface else grad, scratch(mp), np.empty((int(max_chords) + 7, 3)),
               np.empty(int(max_chords) + 1))

    in_chunks(run, n, threads)
    if not surface:
        return t, node, code, rising
    return (t, node, code, rising, zs, ws, grad) if gradient else (t, node, code, rising, zs, ws)


def sigma(terrain, kernel, C, d, node, z, grad, X, S, sz, hit, E=None, out=None, threads=None, sd=None):
    """The compiled covariances (n, 3, 3) of the hits at ``node`` (u, v; the surface's height
    ``z`` and gradient ``grad`` there, :func:`cast`'s) and ``X`` (W): in W, or E·Σ·Eᵀ along the
    rows of the rotation ``E`` (3, 3) when given; NaN where ``hit`` is False; into ``out``; and
    into ``sd`` (n, 3) when given, their σ: √|diagonal|, chunk by chunk in the workers."""
    m = len(d)
    if out is None:
        out = np.empty((m, 3, 3))
    mp = map_params(terrain)
    d = np.ascontiguousarray(d, dtype=np.float64)
    node = np.ascontiguousarray(node, dtype=np.float64)
    z = np.ascontiguousarray(z, dtype=np.float64)
    grad = np.ascontiguousarray(grad, dtype=np.float64)
    X = np.ascontiguousarray(X, dtype=np.float64)
    S = np.ascontiguousarray(S, dtype=np.float64)
    hit = np.ascontiguousarray(hit, dtype=np.bool_)
    turn = E is not None
    E = np.eye(3) if E is None else np.ascontiguousarray(E, dtype=np.float64)

    no_sd = np.empty((1, 3))

    def run(i, j):
        kernel(np.asarray(C, dtype=np.float64), d[i:j], node[i:j], z[i:j], grad[i:j], X[i:j], hit[i:j], *mp,
               S, float(sz), turn, E, out[i:j], sd is not None, no_sd if sd is None else sd[i:j], scratch(mp),
               np.empty((3, 3)))

    in_chunks(run, m, threads)
    return out


def in_chunks(run, n, threads=None):
    """``run(i, j)`` over the kernels' chunks of ``n`` rays, on the worker threads (one a CPU,
    or ``threads``): :func:`.raycast.in_chunks` with these kernels' chunk."""
    raycast.in_chunks(run, n, _CHUNK, threads)


def statuses(code, rising, d, lut, invalid, names, threads=None):
    """Each ray's status as an index (int8) and as its name (the strings ``names``, one array
    of their dtype), chunk by chunk in the workers: ``lut[code, rising]`` for a finite
    direction, ``invalid`` for the others (what :func:`.monoplot.intersect_rays` gives the
    numpy path's rays, array by array)."""
    n = len(d)
    si = np.empty(n, dtype=np.int8)
    status = np.empty(n, dtype=names.dtype)
    width = names.dtype.itemsize // 4  # UCS-4: the strings as rows of code points
    table = np.ascontiguousarray(names).view(np.uint32).reshape(len(names), width)
    chars = status.view(np.uint32).reshape(n, width)
    d = np.ascontiguousarray(d, dtype=np.float64)
    lut = np.ascontiguousarray(lut, dtype=np.int8)
    kernel = _HELPERS["status"]

    def run(i, j):
        kernel(code[i:j], rising[i:j], d[i:j], lut, int(invalid), table, si[i:j], chars[i:j])

    in_chunks(run, n, threads)
    return si, status


def centroid(X, hit):
    """The mean of the rows of ``X`` (m, 3) where ``hit``: ``X[hit].mean(axis=0)`` bit for bit
    (numpy sums the rows in order along that axis), without the copy of the hits' rows — serial,
    for that order, and a few ms for a million rows."""
    s0, s1, s2, m = _HELPERS["centroid"](np.ascontiguousarray(X, dtype=np.float64),
                                         np.ascontiguousarray(hit, dtype=np.bool_))
    return np.array([s0, s1, s2]) / m


def scratch(mp):
    """The kernels' (2, 8) scratch for a chunk (one per thread), or None for the cubic fit (the
    usual map): typed None, it compiles a specialisation of the kernels in which every branch on
    it is pruned — the other maps' code out of the hot loops, which made them half as fast."""
    return None if mp[0] == POLY and mp[7] == 10 else np.empty((2, 8))


def _prefetch(a, i):
    """Hint that ``a.flat[i]`` is read soon.  Compiled it is LLVM's prefetch, which starts the
    load into the caches and does nothing else (an address off the array cannot fault); read
    as Python it does nothing."""


def _prefetch_intrinsic():
    """The compiled :func:`_prefetch`: ``llvm.prefetch`` (a read, kept in every cache level)."""
    from llvmlite import binding, ir
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    name = "llvm.prefetch.p0" if binding.llvm_version_info >= (15,) else "llvm.prefetch.p0i8"

    @intrinsic
    def prefetch(typingctx, a, i):
        if not (isinstance(a, types.Array) and isinstance(i, types.Integer)):
            return None

        def codegen(context, builder, sig, args):
            data = context.make_array(sig.args[0])(context, builder, args[0]).data
            size = context.get_abi_sizeof(context.get_data_type(sig.args[0].dtype))
            base = builder.bitcast(data, ir.IntType(8).as_pointer())
            ptr = builder.gep(base, [builder.mul(args[1], ir.Constant(args[1].type, size))])
            i32 = ir.IntType(32)
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(ir.VoidType(), [ptr.type, i32, i32, i32]), name)
            builder.call(fn, [ptr, i32(0), i32(3), i32(1)])  # read, every level, data
            return context.get_dummy_value()

        return types.void(a, i), codegen

    return prefetch


# ---------------------------------------------------------------------------- scalar kernels
def _k_psi(u, v, z, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su, sv, nu, nv, stop,
           out, sc):
    """Ψ(u, v, z) → out (3,): terrain.Terrain.to_work, one point (``sc``: (2, 8) scratch, or None
    for the cubic fit: see :func:`scratch`)."""
    if sc is None:
        out[0], out[1], out[2] = _k_psi3(u, v, z, coef, centre, scale)
    elif kind == 0:
        a, b, c = u - g0[0], v - g0[1], z - g0[2]
        for ax in range(3):
            out[ax] = w0[ax] + M[ax, 0] * a + M[ax, 1] * b + M[ax, 2] * c
    elif kind == 1 and na == 10:  # degree 3, written out (the usual fit)
        out[0], out[1], out[2] = _k_psi3(u, v, z, coef, centre, scale)
    elif kind == 1:
        a = (u - centre[0]) / scale[0]
        b = (v - centre[1]) / scale[1]
        pa, pb = sc[0], sc[1]
        pa[0] = pb[0] = 1.0
        for q in range(1, 8):  # powers by products (pow() would dominate the kernel)
            pa[q] = pa[q - 1] * a
            pb[q] = pb[q - 1] * b
        o0 = o1 = o2 = 0.0
        for k in range(na):
            m = pa[exps[k, 0]] * pb[exps[k, 1]]
            o0 += m * coef[k, 0]
            o1 += m * coef[k, 1]
            o2 += m * coef[k, 2]
            if k < nb:
                mz = z * m
                o0 += mz * coef[na + k, 0]
                o1 += mz * coef[na + k, 1]
                o2 += mz * coef[na + k, 2]
        out[0], out[1], out[2] = o0, o1, o2
    else:
        lu, lv = u / su, v / sv
        j = min(max(int(np.floor(lu)), 0), nu - 2) if np.isfinite(lu) else 0
        i = min(max(int(np.floor(lv)), 0), nv - 2) if np.isfinite(lv) else 0
        fx, fy = lu - j, lv - i
        c0 = i * (nu - 1) + j
        for ax in range(3):
            va = cells[c0, 0, ax] + cells[c0, 1, ax] * fx + (cells[c0, 2, ax] + cells[c0, 3, ax] * fx) * fy
            vb = (cells[c0, 0, 3 + ax] + cells[c0, 1, 3 + ax] * fx
                  + (cells[c0, 2, 3 + ax] + cells[c0, 3, 3 + ax] * fx) * fy)
            out[ax] = va + z * vb


def _k_psi3(u, v, z, c, centre, scale):
    """Ψ of the degree-3 polynomial map (the usual fit), written out, as a tuple: scalars in
    registers, no array between the steps of Φ."""
    a = (u - centre[0]) / scale[0]
    b = (v - centre[1]) / scale[1]
    a2, b2, ab = a * a, b * b, a * b
    a3, a2b, ab2, b3 = a2 * a, a2 * b, a * b2, b2 * b
    x0 = (c[0, 0] + a * c[1, 0] + b * c[2, 0] + a2 * c[3, 0] + ab * c[4, 0] + b2 * c[5, 0]
          + (a3 * c[6, 0] + a2b * c[7, 0] + ab2 * c[8, 0] + b3 * c[9, 0])
          + z * (c[10, 0] + a * c[11, 0] + b * c[12, 0] + a2 * c[13, 0] + ab * c[14, 0] + b2 * c[15, 0]))
    x1 = (c[0, 1] + a * c[1, 1] + b * c[2, 1] + a2 * c[3, 1] + ab * c[4, 1] + b2 * c[5, 1]
          + (a3 * c[6, 1] + a2b * c[7, 1] + ab2 * c[8, 1] + b3 * c[9, 1])
          + z * (c[10, 1] + a * c[11, 1] + b * c[12, 1] + a2 * c[13, 1] + ab * c[14, 1] + b2 * c[15, 1]))
    x2 = (c[0, 2] + a * c[1, 2] + b * c[2, 2] + a2 * c[3, 2] + ab * c[4, 2] + b2 * c[5, 2]
          + (a3 * c[6, 2] + a2b * c[7, 2] + ab2 * c[8, 2] + b3 * c[9, 2])
          + z * (c[10, 2] + a * c[11, 2] + b * c[12, 2] + a2 * c[13, 2] + ab * c[14, 2] + b2 * c[15, 2]))
    return x0, x1, x2


def _k_phi(w, warm, start, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su, sv, nu, nv,
           stop, out, tmp, sc):
    """Φ = Ψ⁻¹: W point ``w`` → out (u, v, z), fixed-point steps with the affine fit's inverse
    (the iterate in scalars: the kernel's costliest loop)."""
    p0, p1, p2 = w[0], w[1], w[2]
    if warm and kind != 0:
        u, v, z = start[0], start[1], start[2]
    else:
        u = g0[0] + Minv[0, 0] * (p0 - w0[0]) + Minv[0, 1] * (p1 - w0[1]) + Minv[0, 2] * (p2 - w0[2])
        v = g0[1] + Minv[1, 0] * (p0 - w0[0]) + Minv[1, 1] * (p1 - w0[1]) + Minv[1, 2] * (p2 - w0[2])
        z = g0[2] + Minv[2, 0] * (p0 - w0[0]) + Minv[2, 1] * (p1 - w0[1]) + Minv[2, 2] * (p2 - w0[2])
    if sc is None:  # the cubic fit: this loop alone in its compiled code
        for _ in range(8):
            q0, q1, q2 = _k_psi3(u, v, z, coef, centre, scale)
            u, v, z, done = _k_fix(p0 - q0, p1 - q1, p2 - q2, u, v, z, Minv, stop)
            if done:
                break
    elif kind != 0:
        for _ in range(8):
            _k_psi(u, v, z, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells,
                   su, sv, nu, nv, stop, tmp, sc)
            u, v, z, done = _k_fix(p0 - tmp[0], p1 - tmp[1], p2 - tmp[2], u, v, z, Minv, stop)
            if done:
                break
    out[0], out[1], out[2] = u, v, z


def _k_fix(r0, r1, r2, u, v, z, Minv, stop):
    """One fixed-point step of Φ from the residual r = w − Ψ(g): (u, v, z, whether it stops:
    the iterate is then within 1e-7, Terrain.phi_stop)."""
    s0 = Minv[0, 0] * r0 + Minv[0, 1] * r1 + Minv[0, 2] * r2
    s1 = Minv[1, 0] * r0 + Minv[1, 1] * r1 + Minv[1, 2] * r2
    s2 = Minv[2, 0] * r0 + Minv[2, 1] * r1 + Minv[2, 2] * r2
    big = max(max(max(0.0, abs(s0)), abs(s1)), abs(s2))
    return u + s0, v + s1, z + s2, not big > stop


def _k_jac(u, v, z, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su, sv, nu, nv, stop, J,
           sc):
    """∂W/∂(u, v, z) (3, 3), columns ∂/∂u, ∂/∂v, ∂/∂z: terrain.Terrain.jacobian, one point."""
    if sc is None:
        _k_jac3(u, v, z, coef, centre, scale, J)
    elif kind == 0:
        for r in range(3):
            for c in range(3):
                J[r, c] = M[r, c]
    elif kind == 1 and na == 10:
        _k_jac3(u, v, z, coef, centre, scale, J)
    elif kind == 1:
        a = (u - centre[0]) / scale[0]
        b = (v - centre[1]) / scale[1]
        pa, pb = sc[0], sc[1]
        pa[0] = pb[0] = 1.0
        for q in range(1, 8):
            pa[q] = pa[q - 1] * a
            pb[q] = pb[q - 1] * b
        for r in range(3):
            for c in range(3):
                J[r, c] = 0.0
        for k in range(na):
            i, j = exps[k, 0], exps[k, 1]
            m = pa[i] * pb[j]
            mu = i * pa[i - 1] * pb[j] / scale[0] if i > 0 else 0.0
            mv = j * pa[i] * pb[j - 1] / scale[1] if j > 0 else 0.0
            for ax in range(3):
                J[ax, 0] += mu * coef[k, ax]
                J[ax, 1] += mv * coef[k, ax]
                if k < nb:
                    cb = coef[na + k, ax]
                    J[ax, 0] += z * mu * cb
                    J[ax, 1] += z * mv * cb
                    J[ax, 2] += m * cb
    else:
        lu, lv = u / su, v / sv
        j = min(max(int(np.floor(lu)), 0), nu - 2)
        i = min(max(int(np.floor(lv)), 0), nv - 2)
        fx, fy = lu - j, lv - i
        c0 = i * (nu - 1) + j
        for ax in range(3):
            au = (cells[c0, 1, ax] + cells[c0, 3, ax] * fy) / su
            av = (cells[c0, 2, ax] + cells[c0, 3, ax] * fx) / sv
            bu = (cells[c0, 1, 3 + ax] + cells[c0, 3, 3 + ax] * fy) / su
            bv = (cells[c0, 2, 3 + ax] + cells[c0, 3, 3 + ax] * fx) / sv
            J[ax, 0] = au + z * bu
            J[ax, 1] = av + z * bv
            J[ax, 2] = (cells[c0, 0, 3 + ax] + cells[c0, 1, 3 + ax] * fx
                        + (cells[c0, 2, 3 + ax] + cells[c0, 3, 3 + ax] * fx) * fy)


def _k_jac3(u, v, z, c, centre, scale, J):
    """:func:`_k_jac` of the degree-3 map (:func:`_k_psi3`), written out."""
    a = (u - centre[0]) / scale[0]
    b = (v - centre[1]) / scale[1]
    for ax in range(3):
        pa = (c[1, ax] + 2.0 * a * c[3, ax] + b * c[4, ax] + 3.0 * a * a * c[6, ax]
              + 2.0 * a * b * c[7, ax] + b * b * c[8, ax])
        pb = (c[2, ax] + a * c[4, ax] + 2.0 * b * c[5, ax] + a * a * c[7, ax] + 2.0 * a * b * c[8, ax]
              + 3.0 * b * b * c[9, ax])
        J[ax, 0] = (pa + z * (c[11, ax] + 2.0 * a * c[13, ax] + b * c[14, ax])) / scale[0]
        J[ax, 1] = (pb + z * (c[12, ax] + a * c[14, ax] + 2.0 * b * c[15, ax])) / scale[1]
        J[ax, 2] = (c[10, ax] + a * c[11, ax] + b * c[12, ax] + a * a * c[13, ax] + a * b * c[14, ax]
                    + b * b * c[15, ax])


def _k_dem(Z, u, v):
    """(z, ∂z/∂u, ∂z/∂v) of the bilinear surface; NaN off the grid: dem.DEM.sample_with_gradient."""
    ny, nx = Z.shape
    if not (u >= 0.0 and u <= nx - 1.0 and v >= 0.0 and v <= ny - 1.0):
        return np.nan, np.nan, np.nan
    j = min(int(u), nx - 2)
    i = min(int(v), ny - 2)
    fx, fy = u - j, v - i
    # np.float64, not float(): numba's float() of a float32 post stays float32, and q, the
    # difference of four heights near 500 m, would lose its last 3e-5 m
    z00, z10 = np.float64(Z[i, j]), np.float64(Z[i, j + 1])
    z01, z11 = np.float64(Z[i + 1, j]), np.float64(Z[i + 1, j + 1])
    e, g, q = z10 - z00, z01 - z00, z00 - z10 - z01 + z11
    return z00 + e * fx + g * fy + q * fx * fy, e + q * fy, g + q * fx


def _k_warm(Z, pyr, offs, wid, u, v):
    """Start loading what a ray that hits near (u, v) reads last into the caches: the posts of
    four rows there and the mipmap's blocks of levels 1 to 3 — the cast's reads that miss every
    cache on a large DEM (a ray's cells are new to it: a million rays share no cell of a 10k²
    DEM's first levels), which otherwise wait for memory one after the other."""
    ny, nx = Z.shape
    if ny < 4 or nx < 2:
        return
    a = min(max(int(u), 0), nx - 2)
    b = min(max(int(v), 1), ny - 3)
    for r in range(-1, 3):
        _prefetch(Z, (b + r) * nx + a)
    for L in range(1, min(4, offs.shape[0])):
        _prefetch(pyr, offs[L] + (b >> L) * wid[L] + (a >> L))


def _k_cast(C, D, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su, sv, nu, nv, stop,  # noqa: C901
            Z, pyr, offs, wid, hei, lo, hi, lmax, max_chords, kstop, affine, cell_size, out_t, out_g,
            out_code, out_rising, surface, out_z, out_w, out_grad, sc, work, tk):
    """terrain.Terrain._cast_chunk for one chunk of rays, each in one pass (``affine``: no
    refinement, the chords are exact or their hits are enough; ``surface``: each hit's surface
    height, its gradient (for σ: read here, while the hit's cells are in the cache) and its
    point in W too; ``sc``: :func:`scratch`; ``work`` (max_chords + 7, 3) and ``tk``
    (max_chords + 1,): the chunk's scratch, the knots and their parameters)."""
    kn = work[:max_chords + 1]
    tmp = work[max_chords + 1]
    w = work[max_chords + 2]
    g = work[max_chords + 3]
    gs = work[max_chords + 4]
    gd = work[max_chords + 5]
    gC = work[max_chords + 6]
    for ax in range(3):
        gC[ax] = (g0[ax] + Minv[ax, 0] * (C[0] - w0[0]) + Minv[ax, 1] * (C[1] - w0[1])
                  + Minv[ax, 2] * (C[2] - w0[2]))
    # the hits so far, (u, v): the last two, and whether the last lay where they pointed
    hu1 = hv1 = hu2 = hv2 = 0.0
    steady = False
    for i in range(D.shape[0]):
        if steady:
            # rays in image order hit the DEM in steps: the next ray's cells are loaded while
            # this one is marched (the answers are the same whatever the caches hold)
            _k_warm(Z, pyr, offs, wid, hu1 + 2.0 * (hu1 - hu2), hv1 + 2.0 * (hv1 - hv2))
        out_code[i] = 1  # MISS
        out_t[i] = np.nan
        for ax in range(3):
            out_g[i, ax] = np.nan
        if surface:
            out_z[i] = np.nan
            out_grad[i, 0] = out_grad[i, 1] = np.nan
            for ax in range(3):
                out_w[i, ax] = np.nan
        d0, d1, d2 = D[i, 0], D[i, 1], D[i, 2]
        if not (np.isfinite(d0) and np.isfinite(d1) and np.isfinite(d2)):
            out_rising[i] = False
            continue
        for ax in range(3):
            gd[ax] = Minv[ax, 0] * d0 + Minv[ax, 1] * d1 + Minv[ax, 2] * d2
        out_rising[i] = gd[2] > 0
        t_in, t_out = 0.0, np.inf
        empty = False
        for ax in range(3):
            if gd[ax] == 0.0:
                if gC[ax] < lo[ax] or gC[ax] > hi[ax]:
                    empty = True
            else:
                t1, t2 = (lo[ax] - gC[ax]) / gd[ax], (hi[ax] - gC[ax]) / gd[ax]
                if t1 > t2:
                    t1, t2 = t2, t1
                t_in, t_out = max(t_in, t1), min(t_out, t2)
        if empty or not t_out > t_in:
            continue
        length = t_out - t_in
        K = min(max(int(np.ceil(length / lmax)), 1), max_chords)
        for k in range(K + 1):
            tk[k] = t_in + length * k / K
            w[0], w[1], w[2] = C[0] + tk[k] * d0, C[1] + tk[k] * d1, C[2] + tk[k] * d2
            if k == 0:
                _k_phi(w, False, gs, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su, sv,
                       nu, nv, kstop, g, tmp, sc)
            else:
                for ax in range(3):
                    gs[ax] = kn[k - 1, ax] + (tk[k] - tk[k - 1]) * gd[ax]
                _k_phi(w, True, gs, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su, sv,
                       nu, nv, kstop, g, tmp, sc)
            for ax in range(3):
                kn[k, ax] = g[ax]
        code, seg, s = _march_ray(kn, K, Z, pyr, offs, wid, hei)
        out_rising[i] = kn[K, 2] - kn[K - 1, 2] > 0
        out_code[i] = code
        if code != 0:  # not a HIT
            continue
        th = tk[seg] + s * (tk[seg + 1] - tk[seg])
        sampled = False
        z = zu = zv = np.nan
        for ax in range(3):
            g[ax] = kn[seg, ax] + s * (kn[seg + 1, ax] - kn[seg, ax])
        if not affine:
            # on the exact curve at the chord's hit, then Newton on h(t) = z(t) − Z(u(t), v(t))
            # along its tangent (straight to 1e-9 m over the steps: the curve bends by ~1e-7/m),
            # h' = (−Z_u, −Z_v, 1)·Φ'·d with Φ' ≈ the affine fit's inverse
            t0 = th
            for ax in range(3):
                gs[ax] = g[ax]
            w[0], w[1], w[2] = C[0] + th * d0, C[1] + th * d1, C[2] + th * d2
            _k_phi(w, True, gs, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su, sv,
                   nu, nv, stop, g, tmp, sc)
            for _ in range(4):
                z, zu, zv = _k_dem(Z, g[0], g[1])
                slope = gd[2] - zu * gd[0] - zv * gd[1]
                dt = -(g[2] - z) / slope if slope != 0.0 else 0.0
                if not (np.isfinite(dt) and abs(dt) < 4.0 * cell_size + 1.0):
                    dt = 0.0
                th += dt
                for ax in range(3):
                    g[ax] += dt * gd[ax]
                if not abs(dt) > 1e-7:
                    break
            z, zu, zv = _k_dem(Z, g[0], g[1])
            sampled = True  # the surface under g: its height and gradient, read once
            if not (np.isfinite(z) and abs(g[2] - z) < 1e-3):  # keep the chord's answer
                th = t0
                for ax in range(3):
                    g[ax] = kn[seg, ax] + s * (kn[seg + 1, ax] - kn[seg, ax])
                sampled = False
        out_t[i] = th
        for ax in range(3):
            out_g[i, ax] = g[ax]
        steady = abs(g[0] - (2.0 * hu1 - hu2)) < 8.0 and abs(g[1] - (2.0 * hv1 - hv2)) < 8.0
        hu2, hv2, hu1, hv1 = hu1, hv1, g[0], g[1]
        if surface:
            if not sampled:
                z, zu, zv = _k_dem(Z, g[0], g[1])
            if not np.isfinite(z):
                z = g[2]
            out_z[i] = z
            out_grad[i, 0], out_grad[i, 1] = zu, zv
            _k_psi(g[0], g[1], z, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su, sv, nu,
                   nv, stop, w, sc)
            for ax in range(3):
                out_w[i, ax] = w[ax]


def _k_directions(V, R, out):
    """out (n, 3) = R·v / |R·v| for each row v of V: :func:`.projection.ray`'s directions in one
    pass.  Not numpy's ``V @ R.T``: run in the workers, that product goes to the BLAS, whose
    own threads then spin on the cores the casts need (5–10 % of a million rays' time)."""
    for i in range(V.shape[0]):
        x, y, z = V[i, 0], V[i, 1], V[i, 2]
        a = R[0, 0] * x + R[0, 1] * y + R[0, 2] * z
        b = R[1, 0] * x + R[1, 1] * y + R[1, 2] * z
        c = R[2, 0] * x + R[2, 1] * y + R[2, 2] * z
        m = np.sqrt((a * a + b * b) + c * c)
        out[i, 0], out[i, 1], out[i, 2] = a / m, b / m, c / m


def directions(V, R, out):
    """:func:`_k_directions` (the kernels compiled: :func:`kernels` first)."""
    V = np.ascontiguousarray(V, dtype=np.float64)
    _HELPERS["directions"](V, np.ascontiguousarray(R, dtype=np.float64), out)


def _k_status(code, rising, D, lut, invalid, table, out_si, out_chars):
    """:func:`statuses` for one chunk of rays: the index, and its name's code points."""
    for i in range(D.shape[0]):
        if np.isfinite(D[i, 0]) and np.isfinite(D[i, 1]) and np.isfinite(D[i, 2]):
            s = lut[code[i], 1 if rising[i] else 0]
        else:
            s = invalid
        out_si[i] = s
        for k in range(table.shape[1]):
            out_chars[i, k] = table[s, k]


def _k_centroid(X, hit):
    """:func:`centroid`'s sums, the first row as their start (as numpy's reduction), and count."""
    s0 = s1 = s2 = 0.0
    m = 0
    for i in range(X.shape[0]):
        if hit[i]:
            if m == 0:
                s0, s1, s2 = X[i, 0], X[i, 1], X[i, 2]
            else:
                s0 += X[i, 0]
                s1 += X[i, 1]
                s2 += X[i, 2]
            m += 1
    return s0, s1, s2, m


def _k_cp_row(S, r, x, y, z, a0, a1, a2):
    """Row ``r`` of the moved ray's covariance Cp = T_C + T_θ·Aᵀ (:func:`_k_sigma`), T's row
    S[r] + (x, y, z)·S[3:6], (x, y, z) the row of A = −[X − C]×, (a0, a1, a2) = X − C."""
    t0 = S[r, 0] + x * S[3, 0] + y * S[4, 0] + z * S[5, 0]
    t1 = S[r, 1] + x * S[3, 1] + y * S[4, 1] + z * S[5, 1]
    t2 = S[r, 2] + x * S[3, 2] + y * S[4, 2] + z * S[5, 2]
    t3 = S[r, 3] + x * S[3, 3] + y * S[4, 3] + z * S[5, 3]
    t4 = S[r, 4] + x * S[3, 4] + y * S[4, 4] + z * S[5, 4]
    t5 = S[r, 5] + x * S[3, 5] + y * S[4, 5] + z * S[5, 5]
    # the columns of Aᵀ: A's rows (0, a2, −a1), (−a2, 0, a0), (a1, −a0, 0) — its zeros multiplied
    # too, as the scratch arrays' loops did: the same numbers, a NaN or an infinity in S included
    return (t0 + t3 * 0.0 + t4 * a2 + t5 * -a1, t1 + t3 * -a2 + t4 * 0.0 + t5 * a0,
            t2 + t3 * a1 + t4 * -a0 + t5 * 0.0)


def _k_sigma(C, D, G, ZS, GRAD, X, HIT, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su,
             sv, nu, nv, stop, S, sz, turn, E, out, with_sd, out_sd, sc, J):
    """monoplot._covariance for one chunk of rays, turned by ``E``: E·Σ·Eᵀ (E, N, U for a local
    pose, the identity otherwise); NaN for the rays without a hit; with ``with_sd`` their σ
    (√|diagonal|) into ``out_sd`` too.  ``J`` (3, 3): the chunk's scratch.  The algebra in
    scalars: through scratch arrays every step waited on a store and its load."""
    for i in range(D.shape[0]):
        if not HIT[i]:
            for r in range(3):
                for c in range(3):
                    out[i, r, c] = np.nan
                if with_sd:
                    out_sd[i, r] = np.nan
            continue
        u, v, z = G[i, 0], G[i, 1], ZS[i]
        zu, zv = GRAD[i, 0], GRAD[i, 1]
        _k_jac(u, v, z, kind, M, Minv, g0, w0, coef, exps, na, nb, centre, scale, cells, su, sv, nu, nv, stop,
               J, sc)
        # n = J⁻ᵀ·(−Z_u, −Z_v, 1): columns of J⁻ᵀ are (j2 × j3, j3 × j1, j1 × j2)/det J
        c23 = (J[1, 1] * J[2, 2] - J[2, 1] * J[1, 2], J[2, 1] * J[0, 2] - J[0, 1] * J[2, 2],
               J[0, 1] * J[1, 2] - J[1, 1] * J[0, 2])
        c31 = (J[1, 2] * J[2, 0] - J[2, 2] * J[1, 0], J[2, 2] * J[0, 0] - J[0, 2] * J[2, 0],
               J[0, 2] * J[1, 0] - J[1, 2] * J[0, 0])
        c12 = (J[1, 0] * J[2, 1] - J[2, 0] * J[1, 1], J[2, 0] * J[0, 1] - J[0, 0] * J[2, 1],
               J[0, 0] * J[1, 1] - J[1, 0] * J[0, 1])
        det = J[0, 0] * c23[0] + J[1, 0] * c23[1] + J[2, 0] * c23[2]
        n0 = (-zu * c23[0] - zv * c31[0] + c12[0]) / det
        n1 = (-zu * c23[1] - zv * c31[1] + c12[1]) / det
        n2 = (-zu * c23[2] - zv * c31[2] + c12[2]) / det
        d0, d1, d2 = D[i, 0], D[i, 1], D[i, 2]
        nd = n0 * d0 + n1 * d1 + n2 * d2
        m0, m1, m2 = n0 / nd, n1 / nd, n2 / nd
        a0, a1, a2 = X[i, 0] - C[0], X[i, 1] - C[1], X[i, 2] - C[2]
        # A = −[X − C]× (A·θ = θ × (X − C)); T = S_C· + A·S_θ· (3 × 6), then the moved ray's
        # Cp = T_C + T_θ·Aᵀ (monoplot._covariance, the same algebra), a row at a time
        p00, p01, p02 = _k_cp_row(S, 0, 0.0, a2, -a1, a0, a1, a2)
        p10, p11, p12 = _k_cp_row(S, 1, -a2, 0.0, a0, a0, a1, a2)
        p20, p21, p22 = _k_cp_row(S, 2, a1, -a0, 0.0, a0, a1, a2)
        # sliding onto the surface: (I − d·mᵀ)·Cp·(I − d·mᵀ)ᵀ = Cp − d·rᵀ − r·dᵀ + (mᵀ·r)·d·dᵀ,
        # r = Cp·m; the DEM's σ along the ray adds σ_Z²·d·dᵀ/(n·d)²
        r0 = p00 * m0 + p01 * m1 + p02 * m2
        r1 = p10 * m0 + p11 * m1 + p12 * m2
        r2 = p20 * m0 + p21 * m1 + p22 * m2
        sm = m0 * r0 + m1 * r1 + m2 * r2 + sz * sz / (nd * nd)
        q = (p00 - d0 * r0 - r0 * d0 + sm * d0 * d0, p01 - d0 * r1 - r0 * d1 + sm * d0 * d1,
             p02 - d0 * r2 - r0 * d2 + sm * d0 * d2,
             p10 - d1 * r0 - r1 * d0 + sm * d1 * d0, p11 - d1 * r1 - r1 * d1 + sm * d1 * d1,
             p12 - d1 * r2 - r1 * d2 + sm * d1 * d2,
             p20 - d2 * r0 - r2 * d0 + sm * d2 * d0, p21 - d2 * r1 - r2 * d1 + sm * d2 * d1,
             p22 - d2 * r2 - r2 * d2 + sm * d2 * d2)
        if turn:
            q = _k_turn(E, q)
        out[i, 0, 0], out[i, 0, 1], out[i, 0, 2] = q[0], q[1], q[2]
        out[i, 1, 0], out[i, 1, 1], out[i, 1, 2] = q[3], q[4], q[5]
        out[i, 2, 0], out[i, 2, 1], out[i, 2, 2] = q[6], q[7], q[8]
        if with_sd:
            out_sd[i, 0], out_sd[i, 1] = np.sqrt(abs(q[0])), np.sqrt(abs(q[4]))
            out_sd[i, 2] = np.sqrt(abs(q[8]))


def _k_turn(E, m):
    """E·M·Eᵀ of a 3 × 3 matrix M given by its entries ``m`` (rows), as a tuple of its entries."""
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = m
    x00 = E[0, 0] * m00 + E[0, 1] * m10 + E[0, 2] * m20
    x01 = E[0, 0] * m01 + E[0, 1] * m11 + E[0, 2] * m21
    x02 = E[0, 0] * m02 + E[0, 1] * m12 + E[0, 2] * m22
    x10 = E[1, 0] * m00 + E[1, 1] * m10 + E[1, 2] * m20
    x11 = E[1, 0] * m01 + E[1, 1] * m11 + E[1, 2] * m21
    x12 = E[1, 0] * m02 + E[1, 1] * m12 + E[1, 2] * m22
    x20 = E[2, 0] * m00 + E[2, 1] * m10 + E[2, 2] * m20
    x21 = E[2, 0] * m01 + E[2, 1] * m11 + E[2, 2] * m21
    x22 = E[2, 0] * m02 + E[2, 1] * m12 + E[2, 2] * m22
    return (x00 * E[0, 0] + x01 * E[0, 1] + x02 * E[0, 2], x00 * E[1, 0] + x01 * E[1, 1] + x02 * E[1, 2],
            x00 * E[2, 0] + x01 * E[2, 1] + x02 * E[2, 2], x10 * E[0, 0] + x11 * E[0, 1] + x12 * E[0, 2],
            x10 * E[1, 0] + x11 * E[1, 1] + x12 * E[1, 2], x10 * E[2, 0] + x11 * E[2, 1] + x12 * E[2, 2],
            x20 * E[0, 0] + x21 * E[0, 1] + x22 * E[0, 2], x20 * E[1, 0] + x21 * E[1, 1] + x22 * E[1, 2],
            x20 * E[2, 0] + x21 * E[2, 1] + x22 * E[2, 2])


__all__ = ["cast", "centroid", "directions", "in_chunks", "kernels", "map_params", "scratch", "sigma",
           "statuses"]
