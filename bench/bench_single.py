"""Benchmark (not a timed test): the latency of one image's solve, and where it goes.

Run by ``make bench`` (``.venv/bin/python bench/bench_single.py [--scenes N] [--reps K]``); prints a table
and writes bench/results_single.json.  On the seeded scenes of ``bench_solve.py`` (vertical,
oblique, terrestrial; n = 4, 8, 50; 1 px noise, 5 µm pixels, f = 100 mm), the median over the
scenes of:

- ``solve``: :func:`resect.core.solve` with its whole default report (the safeguards,
  data snooping, the global test, leave-one-out for n ≤ 8, the DLT for n ≥ 6, the residual and
  geometry diagnostics);
- ``pyramid + collinearity``: the method alone, on the corrected, centred arrays —
  :func:`.pyramid.pyramid` (the paper's three steps with the trilateration candidates) and
  :func:`.collinearity.adjust` from its seed (the six elements, σ0, covariance, residuals);
- each further part of ``solve`` timed alone on the same data, so the table says what the
  full report costs on top of the method.

The scenes are cycled (every solve a different scene), as a user's images would be: timing one
scene over and over measures warm caches, not a solve.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import bench_solve  # first: it sets OPENBLAS_NUM_THREADS=1 before numpy is imported (see there)
import numpy as np
from resect.core import collinearity, diagnostics, geometry, pyramid, snooping, starts
from resect.core import solver as single
from resect.core.atomic import write_text_atomic
from resect.core.control import ControlPoints
from resect.core.minimal import dlt

OUT = Path(__file__).resolve().parent / "results_single.json"
TARGETS_MS = {8: 1.0, 50: 5.0}  # the latency aimed at for the method (pyramid + collinearity)


def prepared(xy, gr, f):
    """What solve() hands the method: photo coordinates, image vectors, centred ground."""
    out = []
    for o, g in zip(xy, gr):
        G = g - g.mean(axis=0)
        v = np.hstack([o, np.full((len(o), 1), -f)])
        out.append((o, v, G))
    return out


def timings(fn, items):
    """Seconds of fn(item) for each item."""
    out = []
    for it in items:
        t0 = time.perf_counter()
        fn(it)
        out.append(time.perf_counter() - t0)
    return out


def parts(kind, n, count):
    """The timed parts of one case: {name: (function, items)}."""
    cam = bench_solve.CAMERA
    f = cam.focal_length
    xy, gr = bench_solve.scenes(kind, n, count, seed=1)[:2]
    ids = [f"p{k}" for k in range(n)]
    points = [ControlPoints(ids=ids, image=a, ground=b) for a, b in zip(xy, gr)]
    data = prepared(xy, gr, f)
    seeds = [pyramid.pyramid(v, G) for _, v, G in data]
    adj = [collinearity.adjust(o, G, f, s.rotation, s.position) for (o, _, G), s in zip(data, seeds)]
    both = list(zip(data, seeds, adj))
    ids_used = tuple(ids)

    def method(d):
        o, v, G = d
        s = pyramid.pyramid(v, G)
        return collinearity.adjust(o, G, f, s.rotation, s.position)

    out = {
        "solve": (lambda p: single.solve(p, cam), points),
        "pyramid + collinearity": (method, data),
        "pyramid": (lambda d: pyramid.pyramid(d[1], d[2]), data),
        "collinearity": (lambda t: collinearity.adjust(t[0][0], t[0][2], f, t[1].rotation, t[1].position),
                         both),
        "geometry check": (lambda d: single.check_geometry(d[0], d[2], ids_used), data),
        "w-tests": (lambda t: snooping.w_tests(t[2], ids_used, bench_solve.NOISE), both),
        "diagnostics": (lambda t: diagnostics.notes(t[0][0], t[2].residuals, t[2].covariance, t[2].rotation,
                                                    t[2].jacobian), both),
        "geometry notes": (lambda t: geometry.notes(t[2], t[0][2], t[0][0], ids_used), both),
    }
    if n <= single.CHECK_ALWAYS_UP_TO:
        out["P3P check"] = (lambda d: starts.p3p_candidates(d[1], d[0], d[2], f), data)
    if 4 <= n <= single.LEAVE_ONE_OUT_UP_TO:
        out["leave-one-out"] = (lambda t: snooping.leave_one_out(t[0][0], t[0][2], f, t[2], ids_used), both)
    if n >= single.DLT_FROM:
        out["DLT"] = (lambda d: dlt(d[0], d[2]), data)
    return out


def measure(cases, reps):
    """Median µs of every part of every case.  The passes are interleaved — pass 1 of every case,
    then pass 2, … — so that a slow minute of the (shared) machine spreads over all the cases
    instead of falling on one."""
    times = {c: {p: [] for p in ps} for c, ps in cases.items()}
    for ps in cases.values():  # warm-up
        for fn, items in ps.values():
            timings(fn, items)
    for _ in range(reps):
        for c, ps in cases.items():
            for p, (fn, items) in ps.items():
                times[c][p] += timings(fn, items)
    return {c: {p: 1e6 * float(np.median(t)) for p, t in ps.items()} for c, ps in times.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", type=int, default=100, help="scenes per (geometry, n), cycled")
    ap.add_argument("--reps", type=int, default=5, help="passes over the scenes, interleaved")
    args = ap.parse_args(argv)
    cases = {f"{kind} n={n}": parts(kind, n, args.scenes)
             for n in bench_solve.NS for kind in bench_solve.KINDS}
    results = measure(cases, args.reps)
    names = list(dict.fromkeys(k for r in results.values() for k in r))
    width = max(len(k) for k in names)
    print(f"single-image latency, median µs over {args.scenes} scenes × {args.reps} (one thread)")
    print(f"{'':{width}}" + "".join(f"{k:>18}" for k in results))
    for part in names:
        print(f"{part:{width}}" + "".join(f"{r[part]:>18.0f}" if part in r else f"{'—':>18}"
                                           for r in results.values()))
    for n, target in TARGETS_MS.items():
        worst = max(r["pyramid + collinearity"] for k, r in results.items() if k.endswith(f"n={n}"))
        full = max(r["solve"] for k, r in results.items() if k.endswith(f"n={n}"))
        print(f"n = {n}: pyramid + collinearity ≤ {worst / 1e3:.2f} ms (target {target:g} ms: "
              f"{'met' if worst <= 1e3 * target else 'NOT met'}); the full solve ≤ {full / 1e3:.2f} ms")
    write_text_atomic(OUT, json.dumps({"median_us": results, "scenes": args.scenes, "reps": args.reps},
                                      indent=1) + "\n")
    print(f"written {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
