"""Benchmark (not a timed test): ``resect solve-batch`` against an OpenCV script, whole processes.

Run by ``make bench`` (``.venv/bin/python bench/bench_cli.py``); prints the figures and writes
bench/results_cli.json.  On the same generated many-image CSV (bench/make_batch_csv.py: n = 8,
pixels, 1 px noise) it times, as a user would run them:

- ``resect solve-batch GCPS.csv --camera CAMERA.json -o OUT.csv`` (reading, solving, writing,
  the interpreter's start and the imports included);
- ``python bench/opencv_batch.py GCPS.csv CAMERA.json OUT.csv``: the csv module and a loop
  over ``cv2.solvePnP(SQPNP)`` (bench/opencv_batch.py);

after one warm-up run of each (the CSV in the page cache), alternating (resect, OpenCV,
resect, OpenCV, …: a pair sees the same minute of this shared machine), and prints each pair's
ratio (OpenCV's time over resect's: how many times faster resect is) and the medians,
wall-clock and CPU seconds, each process's own peak RSS (``/usr/bin/time``) and the load average.
Also:

- the first compiled call in a fresh process with the kernels in the disk cache: the seconds
  from the script's start (interpreter started) to the first compiled scan and solve of 100
  images, numba's import and the cache loads included, and the whole process as timed from
  outside; unless ``--no-compile``, the same with an empty cache folder (``RESECT_CACHE_DIR``:
  the compile itself, once per environment);
- resect's results against the single solve (``resect.core.solve``) on about 300 images spread
  over each file: the largest difference of the centre (relative to the camera distance), of
  the angles (radians), of the standard deviations and σ0 (relative), and the images more than
  1e-9 off or with another status (``wrong``); OpenCV's centres against resect's (the median
  relative difference: both solve the same images);
- unless ``--no-memory``, ``resect solve-batch`` over 1,000,000 images: its peak RSS
  (``/usr/bin/time -v``, the process's own) and wall time.

Options: ``--images 10000,100000`` (the CSV sizes), ``--pairs 5``, ``--no-compile``,
``--no-memory``, ``--memory-images 1000000``, ``--keep DIR`` (keep the CSVs there; default a
temporary folder).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

import make_batch_csv  # noqa: E402

RESECT = str(Path(sys.executable).with_name("resect"))
PEER = [sys.executable, str(ROOT / "bench" / "opencv_batch.py")]
CHECK_TOL = 1e-9
POS, ANG = ("X", "Y", "Z"), ("phi_deg", "omega_deg", "kappa_deg")
STD = ("sX", "sY", "sZ", "s_phi_deg", "s_omega_deg", "s_kappa_deg")

# the first compiled call of a fresh process: the scan of a small CSV and one solve of its images
FIRST_CALL = r"""
import json, sys, time
t0 = time.perf_counter()
from resect.core import Camera, solve_batch
from resect.core.batch_csv import read_chunks
t1 = time.perf_counter()
chunk = next(read_chunks(sys.argv[1], 100, compiled=True))
cam = Camera.from_json(sys.argv[2])
res = solve_batch(chunk.image, chunk.ground, cam, mask=chunk.used, unit=chunk.unit, engine="numba")
t2 = time.perf_counter()
res = solve_batch(chunk.image, chunk.ground, cam, mask=chunk.used, unit=chunk.unit, engine="numba")
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_call_s": t2 - t1, "since_start_s": t2 - t0,
                  "second_call_s": t3 - t2, "images": len(chunk), "ok": bool(res.ok.all())}))
"""


def timed(cmd, env=None):
    """(wall s, CPU s, peak RSS MiB) of one whole process, as /usr/bin/time reports them (the
    process's own peak: a child forked from this benchmark would count the pages it shares)."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as report, open(os.devnull, "wb") as null:
        p = subprocess.run(["/usr/bin/time", "-o", report.name, "-f", "%e %U %S %M", *map(str, cmd)],
                           stdout=null, stderr=subprocess.PIPE, env=env)
        if p.returncode != 0:
            raise SystemExit(f"{' '.join(map(str, cmd))} failed: {p.stderr.decode(errors='replace').strip()}")
        wall, user, system, rss = report.read().split()[-4:]
    return float(wall), float(user) + float(system), int(rss) / 1024


def first_call(csv_path, cam, env=None):
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", FIRST_CALL, str(csv_path), str(cam)], capture_output=True,
                       text=True, env=env)
    if p.returncode != 0:
        raise SystemExit(p.stderr)
    out = json.loads(p.stdout.strip().splitlines()[-1])
    out["process_s"] = time.perf_counter() - t0
    return out


def _rows(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return {r["image"]: r for r in csv.DictReader(fh)}


def check_results(csv_path, cam_path, out_csv, peer_csv, sample=300):
    """resect's CSV rows against the single solve of the same images (every number the row
    holds but the iteration count), and OpenCV's centres against resect's."""
    from resect.core import Camera, ResectError, solve
    from resect.core.batch_csv import read_chunks

    cam = Camera.from_json(cam_path)
    rows = _rows(out_csv)
    step = max(1, len(rows) // sample)
    worst = {"position": 0.0, "angles": 0.0, "std": 0.0, "sigma0": 0.0}
    wrong = seen = 0
    k = 0
    for chunk in read_chunks(csv_path, 8192, compiled=False):
        for b in range(len(chunk)):
            k += 1
            if (k - 1) % step:
                continue
            seen += 1
            r = rows[chunk.names[b]]
            try:
                single = solve(chunk.control_points(b), cam)
            except ResectError:
                wrong += bool(r["status"] == "converged")
                continue
            if r["status"] != "converged" or not single.converged:  # a status to compare, no pose
                wrong += bool((r["status"] == "converged") != single.converged)
                continue
            pos, ang, std = (np.array([float(r[c]) for c in cols]) for cols in (POS, ANG, STD))
            ground = chunk.ground[b, :chunk.n_points[b]]
            dist = np.linalg.norm(single.position - ground.mean(0))
            s_std = np.concatenate([single.position_std, single.angles_std("pok", "deg")])
            d = {"position": np.abs(pos - single.position).max() / dist,
                 "angles": np.radians(np.abs(ang - single.angles("pok", "deg")).max()),
                 "std": (np.abs(std - s_std) / s_std).max(),
                 "sigma0": abs(float(r["sigma0"]) - single.sigma0) / single.sigma0}
            for key, v in d.items():
                worst[key] = max(worst[key], float(v))
            wrong += bool(max(d.values()) > CHECK_TOL)
    peer = _rows(peer_csv)
    rel = []
    for name, r in rows.items():
        o = peer.get(name)
        if r["status"] == "converged" and o is not None and o["status"] == "ok":
            a, c = (np.array([float(row[k]) for k in POS]) for row in (r, o))
            rel.append(np.linalg.norm(a - c) / np.linalg.norm(a))
    return {"images_checked": seen, "max_diff": worst, "wrong": int(wrong), "tolerance": CHECK_TOL,
            "opencv_centre_median_rel_diff": float(np.median(rel)) if rel else None,
            "opencv_compared": len(rel)}


def compare(csv_path, cam, pairs, workdir):
    out_r, out_o = workdir / "resect.csv", workdir / "opencv.csv"
    resect = [RESECT, "solve-batch", str(csv_path), "--camera", str(cam), "-o", str(out_r), "--no-progress"]
    peer = PEER + [str(csv_path), str(cam), str(out_o)]
    timed(resect)  # warm-up: the CSV in the page cache, the kernels loaded once
    timed(peer)
    runs = []
    for k in range(pairs):
        r, o = timed(resect), timed(peer)
        runs.append({"resect_wall_s": r[0], "resect_cpu_s": r[1], "resect_rss_mib": r[2],
                     "opencv_wall_s": o[0], "opencv_cpu_s": o[1], "opencv_rss_mib": o[2],
                     "ratio_wall": o[0] / r[0], "ratio_cpu": o[1] / r[1], "load_1min": os.getloadavg()[0]})
        print(f"    pair {k + 1}: resect {r[0]:.2f} s ({r[1]:.2f} s CPU, {r[2]:.0f} MiB), OpenCV script "
              f"{o[0]:.2f} s ({o[1]:.2f} s CPU, {o[2]:.0f} MiB): resect {o[0] / r[0]:.2f}x faster wall, "
              f"{o[1] / r[1]:.2f}x CPU; load {os.getloadavg()[0]:.1f}", flush=True)
    med = {key: statistics.median(run[key] for run in runs) for key in runs[0]}
    return {"pairs": runs, "median": med, "check": check_results(csv_path, cam, out_r, out_o)}


def memory_run(workdir, images):
    t0 = time.perf_counter()
    path, cam = make_batch_csv.write(workdir / f"b{images}.csv", images)
    made = time.perf_counter() - t0
    p = subprocess.run(["/usr/bin/time", "-v", RESECT, "solve-batch", str(path), "--camera", str(cam),
                        "-o", str(workdir / "mem.csv"), "--no-progress"], capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(p.stderr)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    wall = re.search(r"Elapsed \(wall clock\) time.*: (\S+)", p.stderr).group(1)
    user = float(re.search(r"User time \(seconds\): (\S+)", p.stderr).group(1))
    system = float(re.search(r"System time \(seconds\): (\S+)", p.stderr).group(1))
    solved = re.search(r"resect: (\d+) of (\d+) images solved", p.stderr)
    size = path.stat().st_size
    path.unlink()
    (workdir / "mem.csv").unlink()
    return {"images": images, "csv_mib": size / 2**20, "peak_rss_mib": rss / 1024, "wall": wall,
            "cpu_s": user + system, "solved": solved.group(0) if solved else None, "made_in_s": made,
            "load_1min": os.getloadavg()[0]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--images", default="10000,100000", help="the CSV sizes, comma-separated")
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--no-compile", action="store_true", help="skip the first call ever (a compile)")
    ap.add_argument("--no-memory", action="store_true", help="skip the 1,000,000 images through the CLI")
    ap.add_argument("--memory-images", type=int, default=1_000_000)
    ap.add_argument("--keep", metavar="DIR")
    args = ap.parse_args(argv)
    try:
        import cv2
    except ImportError:
        raise SystemExit("bench_cli.py needs OpenCV: .venv/bin/pip install -e '.[bench]'") from None
    import numba

    workdir = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="resect-bench-"))
    workdir.mkdir(parents=True, exist_ok=True)
    results = {"machine": {"cpus": os.cpu_count(), "load_average_start": os.getloadavg(),
                           "python": sys.version.split()[0], "numpy": np.__version__,
                           "numba": numba.__version__, "opencv": cv2.__version__},
               "sizes": {}}
    print(f"bench_cli: {os.cpu_count()} CPUs, load average {_load()} at the start", flush=True)
    try:
        small, cam = make_batch_csv.write(workdir / "b100.csv", 100)
        # the kernels in this environment's disk cache (compiled here if they are not yet)
        timed([RESECT, "solve-batch", str(small), "--camera", str(cam), "-o", str(workdir / "warm.csv"),
               "--engine", "numba", "--no-progress"])
        if not args.no_compile:
            env = {**os.environ, "RESECT_CACHE_DIR": str(workdir / "empty-cache")}
            results["first_call_ever"] = first_call(small, cam, env)
            shutil.rmtree(workdir / "empty-cache", ignore_errors=True)
        results["first_call_cached"] = [first_call(small, cam) for _ in range(5)]
        for n in (int(v) for v in args.images.split(",")):
            path, cam = make_batch_csv.write(workdir / f"b{n}.csv", n)
            print(f"  {n:,} images of 8 points ({path.stat().st_size / 2**20:.1f} MiB), load {_load()}:",
                  flush=True)
            results["sizes"][n] = compare(path, cam, args.pairs, workdir)
            path.unlink()
        if not args.no_memory:
            print(f"  {args.memory_images:,} images through the CLI, load {_load()} …", flush=True)
            results["memory"] = memory_run(workdir, args.memory_images)
    finally:
        if not args.keep:
            shutil.rmtree(workdir, ignore_errors=True)
    results["machine"]["load_average_end"] = os.getloadavg()
    _print(results)
    out = ROOT / "bench" / "results_cli.json"
    out.write_text(json.dumps(results, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out}")
    return 0


def _load():
    return ", ".join(f"{v:.2f}" for v in os.getloadavg())


def _print(results):
    print("\nresect solve-batch vs the OpenCV SQPNP script, whole processes, alternating runs (medians; "
          "ratio = OpenCV's time / resect's, the median of the pairs):")
    for n, r in results["sizes"].items():
        m, c = r["median"], r["check"]
        d = c["max_diff"]
        print(f"  {n:>9,} images: resect {m['resect_wall_s']:.2f} s wall ({m['resect_cpu_s']:.2f} s CPU, "
              f"{m['resect_rss_mib']:.0f} MiB), OpenCV {m['opencv_wall_s']:.2f} s "
              f"({m['opencv_cpu_s']:.2f} s CPU, {m['opencv_rss_mib']:.0f} MiB); "
              f"resect {m['ratio_wall']:.2f}x faster wall, {m['ratio_cpu']:.2f}x CPU")
        print(f"  {'':>9}  vs the single solve on {c['images_checked']} images: centre {d['position']:.1e} "
              f"(relative), angles {d['angles']:.1e} rad, σ {d['std']:.1e}, σ0 {d['sigma0']:.1e} (relative): "
              f"{c['wrong']} wrong (> {c['tolerance']:g}); OpenCV's centres "
              f"{c['opencv_centre_median_rel_diff']:.1e} from resect's (median, relative)")
    for key, label in (("first_call_ever", "first compiled call ever (empty cache: the compile)"),
                       ("first_call_cached", "first compiled call in a fresh process, kernels cached")):
        if key in results:
            runs = results[key] if isinstance(results[key], list) else [results[key]]
            med = {k: statistics.median(r[k] for r in runs) for k in ("first_call_s", "since_start_s",
                                                                         "process_s", "import_s")}
            print(f"  {label}: {med['first_call_s']:.2f} s (scan + solve of 100 images, numba's import and "
                  f"the kernels' load included); {med['since_start_s']:.2f} s with resect's import, "
                  f"{med['process_s']:.2f} s the whole process (median of {len(runs)})")
    if "memory" in results:
        m = results["memory"]
        print(f"  {m['images']:,} images through the CLI ({m['csv_mib']:.0f} MiB CSV): peak RSS "
              f"{m['peak_rss_mib']:.0f} MiB, {m['wall']} wall, {m['cpu_s']:.1f} s CPU ({m['solved']})")
    a, b = results["machine"]["load_average_start"], results["machine"]["load_average_end"]
    print(f"  load average (1, 5, 15 min): {', '.join(f'{v:.2f}' for v in a)} at the start, "
          f"{', '.join(f'{v:.2f}' for v in b)} at the end")


if __name__ == "__main__":
    sys.exit(main())
