"""Benchmark (not a timed test): resect single and batch against OpenCV solvePnP and PoseLib.

Run by ``make bench`` (``.venv/bin/python bench/bench_solve.py``); prints a table and writes
bench/results.json.  On the same seeded synthetic scenes (vertical, oblique, terrestrial;
n = 4, 8, 50; 1 px Gaussian noise, 5 µm pixels, f = 100 mm) every method's throughput
(solves/s) and accuracy: the distance of its centre to the maximum-likelihood pose (the
collinearity adjustment started from the true pose) and the share more than 0.1 % of the
camera distance away ("wrong"; a method that returns nothing counts as wrong too).
Throughputs of solve_batch and the OpenCV/PoseLib loops are the median of 3 runs (REPEATS).
Also: solve_batch over the SQPNP loop timed in pairs (the ratio measured within one minute of
the machine), the single solve's latency with its full report (bench_single.py has the detail),
and the peak memory of solve_batch on B = 1,000,000 images of 8 points (in a fresh
process).  OpenCV and PoseLib are optional (the
``bench`` extra); without them their rows are left out.

Options: ``--scenes N`` per (geometry, n) (default 200), ``--quick`` (50 scenes, B = 100,000
for the memory run), ``--no-memory``, ``--batch-only`` (solve_batch alone on 1 and 2 threads,
the median of 5 runs: the per-image cost without the other methods' runs in between).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

# One BLAS thread, set before numpy is imported (this process is ours; the library never sets it):
# the solves are many tiny LAPACK calls, and OpenBLAS's threads cost more on them than they give
# (about 20 ms against 13 ms per n = 8 solve here before the core was tuned); solve_batch runs
# its own worker threads over chunks.  An explicit OPENBLAS_NUM_THREADS in the environment wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

from resect.core import collinearity, solve  # noqa: E402
from resect.core.batch import solve_batch  # noqa: E402
from resect.core.camera import Camera  # noqa: E402
from resect.core.control import ControlPoints  # noqa: E402
from resect.core.errors import ResectError  # noqa: E402
from resect.core.synthetic import make_scene  # noqa: E402
from resect.core.thresholds import CHECK_ALWAYS_UP_TO  # noqa: E402

F, PIXEL, SIZE = 100.0, 0.005, 16000  # mm, mm, px: 80 mm frame, like a large-format aerial camera
NOISE = 1.0 * PIXEL
KINDS = ("vertical", "oblique", "terrestrial")
NS = (4, 8, 50)
WRONG = 1e-3  # of the camera distance
BATCH_IMAGES = {4: 8000, 8: 64000, 50: 8000}  # images per batch throughput run
CAMERA = Camera(focal_length=F, pixel_size=(PIXEL, PIXEL), width=SIZE, height=SIZE)


def scenes(kind, n, count, seed):
    rng = np.random.default_rng([seed, n, KINDS.index(kind)])
    xy, gr, ml = [], [], []
    while len(xy) < count:
        R, C, _, g, noisy = make_scene(rng, kind, n, f=F, noise=NOISE)
        origin = g.mean(0)
        a = collinearity.adjust(noisy, g - origin, F, R, C - origin)
        if not a.converged:
            continue
        xy.append(noisy)
        gr.append(g)
        ml.append(a.position + origin)
    xy, gr, ml = np.array(xy), np.array(gr), np.array(ml)
    dist = np.linalg.norm(ml - gr.mean(1), axis=1)
    return xy, gr, ml, dist


def accuracy(C, ml, dist):
    """Centre errors relative to the camera distance; NaN (no result) counts as wrong."""
    rel = np.linalg.norm(C - ml, axis=1) / dist
    wrong = ~(rel <= WRONG)
    ok = np.isfinite(rel)
    return {"wrong_share": float(wrong.mean()), "failed_share": float((~ok).mean()),
            "median_rel_error": float(np.median(rel[ok])) if ok.any() else None,
            "max_rel_error_of_returned": float(np.max(rel[ok])) if ok.any() else None}


def run_single(xy, gr, limit):
    m = min(limit, len(xy))
    C = np.full((len(xy), 3), np.nan)
    ids = [f"p{k}" for k in range(xy.shape[1])]
    times = np.empty(m)
    for b in range(m):
        t0 = time.perf_counter()
        try:
            C[b] = solve(ControlPoints(ids=ids, image=xy[b], ground=gr[b]), CAMERA).position
        except ResectError:
            pass
        times[b] = time.perf_counter() - t0
    # the latency is the median solve (robust to other load on a shared machine); the rate the mean
    return C[:m], m / times.sum(), float(np.median(times))


def batch_engine():
    """numba (the ``fast`` extra) when installed, compiled once before any timing; else numpy."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return "numpy"
    xy, gr, _, _ = scenes("oblique", 8, 2, seed=1)
    solve_batch(xy, gr, CAMERA, engine="numba")
    return "numba"


ENGINE = {"name": "numpy"}


# throughput runs are repeated and the median taken: one run of a fraction of a second on the
# shared 2-core machine varies by ±15 % (a busy core slows one of the two worker threads)
REPEATS = 3


def median_seconds(run):
    """The median wall time of REPEATS calls of ``run()`` and its last result."""
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        out = run()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def run_batch(xy, gr, reps, **kw):
    big_xy = np.tile(xy, (reps, 1, 1))
    big_gr = np.tile(gr, (reps, 1, 1))
    kw.setdefault("engine", ENGINE["name"])
    dt, res = median_seconds(lambda: solve_batch(big_xy, big_gr, CAMERA, **kw))
    C = np.where(res.ok[:, None], res.position, np.nan)[: len(xy)]
    return C, len(big_xy) / dt, res


def opencv_methods(n):
    import cv2

    out = {"opencv SQPNP": cv2.SOLVEPNP_SQPNP, "opencv EPNP": cv2.SOLVEPNP_EPNP}
    if n >= 6:
        out["opencv ITERATIVE"] = cv2.SOLVEPNP_ITERATIVE
    return out


def to_pixels(xy):
    return np.stack([xy[..., 0] / PIXEL + SIZE / 2, SIZE / 2 - xy[..., 1] / PIXEL], -1)


def opencv_loop(xy, gr, flag):
    """The Python loop over solvePnP that the bench times: the centre of every scene."""
    import cv2

    K = np.array([[F / PIXEL, 0, SIZE / 2], [0, F / PIXEL, SIZE / 2], [0, 0, 1.0]])
    px = to_pixels(xy)

    def loop():
        C = np.full((len(xy), 3), np.nan)
        for b in range(len(xy)):
            try:
                ok, rvec, tvec = cv2.solvePnP(gr[b], px[b], K, None, flags=flag)
            except cv2.error:
                continue
            if ok:
                Rcv, _ = cv2.Rodrigues(rvec)
                C[b] = (-Rcv.T @ tvec).ravel()  # x_cam = R X + t  →  centre −Rᵀt
        return C

    return loop


def run_opencv(xy, gr, flag):
    dt, C = median_seconds(opencv_loop(xy, gr, flag))
    return C, len(xy) / dt


PAIRS = 5  # paired batch / SQPNP timings per case


def paired_ratio(xy, gr, reps):
    """solve_batch's throughput over the SQPNP loop's, timed in pairs (one batch run, then one
    loop) and the median of the PAIRS ratios: the shared machine's speed drifts by up to 1.6×
    from minute to minute, and a pair sees the same minute, two separate medians do not."""
    import cv2

    big_xy, big_gr = np.tile(xy, (reps, 1, 1)), np.tile(gr, (reps, 1, 1))
    loop = opencv_loop(xy, gr, cv2.SOLVEPNP_SQPNP)
    ratios = []
    for _ in range(PAIRS):
        t0 = time.perf_counter()
        solve_batch(big_xy, big_gr, CAMERA, engine=ENGINE["name"])
        t1 = time.perf_counter()
        loop()
        t2 = time.perf_counter()
        ratios.append((len(big_xy) / (t1 - t0)) / (len(xy) / (t2 - t1)))
    return float(np.median(ratios)), float(min(ratios)), float(max(ratios))


def run_poselib(xy, gr):
    import poselib

    cam = {"model": "PINHOLE", "width": SIZE, "height": SIZE,
           "params": [F / PIXEL, F / PIXEL, SIZE / 2, SIZE / 2]}
    px = to_pixels(xy)

    def loop():
        C = np.full((len(xy), 3), np.nan)
        for b in range(len(xy)):
            pose, info = poselib.estimate_absolute_pose(px[b], gr[b], cam, {"max_reproj_error": 4.0}, {})
            if info.get("num_inliers", 0) >= 3:
                C[b] = pose.center()
        return C

    dt, C = median_seconds(loop)
    return C, len(xy) / dt


def memory_run(B, engine="numpy"):
    """Peak RSS of solve_batch on B images of 8 points, in a fresh process."""
    code = f"""
import resource, time, numpy as np, json
from resect.core.batch import solve_batch
from resect.core.camera import Camera
from resect.core.synthetic import make_scene
rng = np.random.default_rng(7)
xy, gr = [], []
for k in range(1000):
    _, _, _, g, noisy = make_scene(rng, ("vertical", "oblique", "terrestrial")[k % 3], 8, noise={NOISE})
    xy.append(noisy); gr.append(g)
reps = {B} // 1000
xy = np.tile(np.array(xy), (reps, 1, 1)); gr = np.tile(np.array(gr), (reps, 1, 1))
solve_batch(xy[:4], gr[:4], Camera({F}), check_up_to=0, engine="{engine}")  # compile outside the timing
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter()
res = solve_batch(xy, gr, Camera({F}), check_up_to=0, engine="{engine}")
dt = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({{"B": len(xy), "seconds": dt, "solves_per_s": len(xy) / dt, "peak_rss_mb": peak / 1024,
                  "inputs_mb": (xy.nbytes + gr.nbytes) / 2**20, "rss_before_solve_mb": base / 1024,
                  "converged_share": float(res.ok.mean())}}))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=200)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-memory", action="store_true")
    ap.add_argument("--single-limit", type=int, default=100, help="scenes timed with the single solve")
    ap.add_argument("--batch-only", action="store_true",
                    help="only solve_batch's throughput on 1 and 2 threads (median of 5 runs each)")
    args = ap.parse_args(argv)
    count = 50 if args.quick else args.scenes
    if args.batch_only:
        return batch_threads(count)
    try:
        import cv2  # noqa: F401

        have_cv = True
    except ImportError:
        have_cv = False
    try:
        import poselib  # noqa: F401

        have_pl = True
    except ImportError:
        have_pl = False
    results = {"machine": {"cpus": os.cpu_count(), "numpy": np.__version__,
                           "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
                           "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS"),
                           "load_average": os.getloadavg()},
               "setup": {"f_mm": F, "pixel_mm": PIXEL, "noise_px": NOISE / PIXEL, "wrong_threshold": WRONG,
                         "scenes_per_case": count, "check_always_up_to": CHECK_ALWAYS_UP_TO},
               "cases": []}
    ENGINE["name"] = batch_engine()
    results["machine"]["batch_engine"] = ENGINE["name"]
    rows = []
    for n in NS:
        for kind in KINDS:
            xy, gr, ml, dist = scenes(kind, n, count, seed=2024)
            case = {"kind": kind, "n": n, "methods": {}}
            C, rate, latency = run_single(xy, gr, args.single_limit)
            case["methods"]["resect single"] = {"solves_per_s": rate, "latency_ms": latency * 1e3,
                                                **accuracy(C, ml[: len(C)], dist[: len(C)])}
            reps = max(1, BATCH_IMAGES[n] // count)
            C, rate, res = run_batch(xy, gr, reps)
            agree = _agreement(res, xy, gr, args.single_limit)
            case["methods"]["resect batch"] = {"solves_per_s": rate, **accuracy(C, ml, dist),
                                               "max_rel_diff_to_single": agree}
            C, rate, _ = run_batch(xy, gr, reps, check_up_to=0)
            case["methods"]["resect batch, P3P check only when suspicious"] = {
                "solves_per_s": rate, **accuracy(C, ml, dist)}
            if have_cv:
                for name, flag in opencv_methods(n).items():
                    C, rate = run_opencv(xy, gr, flag)
                    case["methods"][name] = {"solves_per_s": rate, **accuracy(C, ml, dist)}
                case["batch_over_sqpnp_paired"] = dict(zip(("median", "min", "max"),
                                                           paired_ratio(xy, gr, reps)))
            if have_pl:
                C, rate = run_poselib(xy, gr)
                case["methods"]["poselib"] = {"solves_per_s": rate, **accuracy(C, ml, dist)}
            results["cases"].append(case)
            for name, m in case["methods"].items():
                rows.append((kind, n, name, m))
            print(f"  done {kind} n={n}", file=sys.stderr, flush=True)
    if not args.no_memory:
        results["memory"] = memory_run(100_000 if args.quick else 1_000_000, ENGINE["name"])
    _print_table(rows, results)
    out = ROOT / "bench" / "results.json"
    from resect.core.atomic import write_text_atomic

    write_text_atomic(out, json.dumps(results, indent=1) + "\n")
    print(f"wrote {out}")
    return 0


def batch_threads(count, repeats=5):
    """solve_batch alone, per case: solves/s on 1 and 2 worker threads and µs per image on one
    (the median of ``repeats`` runs; the bench's scenes tiled as in the main run)."""
    ENGINE["name"] = batch_engine()
    print(f"solve_batch, engine {ENGINE['name']}, median of {repeats} runs, load {os.getloadavg()[0]:.2f}")
    for n in NS:
        for kind in KINDS:
            xy, gr, _, _ = scenes(kind, n, count, seed=2024)
            reps = max(1, BATCH_IMAGES[n] // count)
            big_xy, big_gr = np.tile(xy, (reps, 1, 1)), np.tile(gr, (reps, 1, 1))
            rate = {}
            for threads in (1, 2):
                times = []
                for _ in range(repeats):
                    t0 = time.perf_counter()
                    solve_batch(big_xy, big_gr, CAMERA, engine=ENGINE["name"], threads=threads)
                    times.append(time.perf_counter() - t0)
                rate[threads] = len(big_xy) / float(np.median(times))
            print(f"{kind:<12}{n:>3}  1 thread {rate[1]:>9.0f}/s ({1e6 / rate[1]:6.2f} µs)   "
                  f"2 threads {rate[2]:>9.0f}/s", flush=True)
    print(f"load {os.getloadavg()[0]:.2f}")
    return 0


def _agreement(res, xy, gr, limit):
    """Largest relative difference between batch and single results (positions, σ0)."""
    worst = 0.0
    ids = [f"p{k}" for k in range(xy.shape[1])]
    for b in range(min(limit, len(xy))):
        try:
            s = solve(ControlPoints(ids=ids, image=xy[b], ground=gr[b]), CAMERA)
        except ResectError:
            if res.ok[b]:
                return float("inf")
            continue
        if not res.ok[b]:
            return float("inf")
        d = np.linalg.norm(s.position - gr[b].mean(0))
        worst = max(worst, np.abs(res.position[b] - s.position).max() / d,
                    abs(res.sigma0[b] - s.sigma0) / s.sigma0)
    return worst


def _print_table(rows, results):
    print(f"\n{'geometry':<12}{'n':>3}  {'method':<46}{'solves/s':>11}{'wrong %':>9}{'failed %':>9}"
          f"{'median err':>12}")
    for kind, n, name, m in rows:
        med = m["median_rel_error"]
        print(f"{kind:<12}{n:>3}  {name:<46}{m['solves_per_s']:>11.0f}{100 * m['wrong_share']:>9.1f}"
              f"{100 * m['failed_share']:>9.1f}{'—' if med is None else format(med, '.1e'):>12}")
    print("\nsingle solve latency (median ms, default report content): " + ", ".join(
        f"{c['kind']} n={c['n']}: {c['methods']['resect single']['latency_ms']:.2f}"
        for c in results["cases"]))
    print("batch vs single, max relative difference: " + ", ".join(
        f"{c['kind']} n={c['n']}: {c['methods']['resect batch']['max_rel_diff_to_single']:.1e}"
        for c in results["cases"]))
    paired = [c for c in results["cases"] if "batch_over_sqpnp_paired" in c]
    if paired:
        print(f"solve_batch / SQPNP loop, {PAIRS} paired runs, median (min–max): " + ", ".join(
            f"{c['kind']} n={c['n']}: {c['batch_over_sqpnp_paired']['median']:.1f}× "
            f"({c['batch_over_sqpnp_paired']['min']:.1f}–{c['batch_over_sqpnp_paired']['max']:.1f})"
            for c in paired))
    if "memory" in results:
        m = results["memory"]
        print(f"batch engine: {results['machine']['batch_engine']}")
        print(f"memory: B = {m['B']:,} images of 8 points: peak RSS {m['peak_rss_mb']:.0f} MB "
              f"(inputs {m['inputs_mb']:.0f} MB), {m['solves_per_s']:.0f} solves/s "
              "(P3P check when suspicious)")


if __name__ == "__main__":
    sys.exit(main())
