"""Benchmark (not a timed test): a solved pose put to use — monoplotting and orthorectification.

Run by ``make bench`` (``.venv/bin/python bench/bench_pose_use.py [--quick] [--ortho-only]``); prints
the figures.  The world is synthetic and seeded, written to a temporary folder:

- a 4096 × 4096 DEM with 1 m posts in UTM zone 32 (a 300 m hill, an 80 m wave of ridges, 3 m
  of relief at 30–50 m wavelengths), as a tiled GeoTIFF;
- a 24 MP camera (6000 × 4000, 4 µm pixels, f = 16 mm) 1.7 km above the plain, 20° off nadir,
  the pose in the solve's default frame for a CRS (East-North-Up at the control, so the earth
  curves under the map grid) and, for comparison, in the map grid itself;
- a 24 MP JPEG (quality 90) to orthorectify.

Figures (wall-clock, this process's CPU time over all its threads and that divided by the CPU
count — the compiled kernels and the orthophoto's blocks run on one thread per CPU —, and the
load average at the end of each figure: on two shared cores the wall time of the same run
varies several-fold with it; the monoplot's figures are the median of ``--reps`` runs, their
rates also the best run's), and at the end the share of CPU time the hypervisor gave to other
guests (steal).  On this shared virtual machine the same code runs up to twice as slow in some
periods as in others; a high steal is one sign of such a period, though not the only one:

- the DEM read (GDAL, once) and its max mipmap, and the pose's terrain (PROJ on a lattice):
  "after load" excludes them;
- ``intersect`` of 1 M rays (a 1000 × 1000 grid of the image's pixels) with their σ, in
  both frames, and the same rays in random order; the numpy engine on 100 000 rays; the rays
  per second on a 10 000 × 10 000 DEM, with σ and without (skipped with ``--quick``);
- ``resect monoplot`` on the million pixels as a CSV (a whole process, CSV in and out) against
  a script doing the same over the API with numpy (its reader, a Python loop writing the rows);
- ``orthorectify`` of the 24 MP JPEG at its default resolution: the map's size, wall and CPU.

The targets: 1 M rays on the 4k DEM in 2 s or less; the 24 MP orthophoto in 10 s or less;
1 M rays per second on the 10k DEM.  The numba kernels are compiled (or loaded from numba's
cache) before anything is timed.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from osgeo import gdal, osr
from pyproj import CRS
from resect.core.camera import Camera
from resect.core.dem import DEM, read_dem
from resect.core.monoplot import intersect, terrain_for
from resect.core.ortho import orthorectify
from resect.core.rotation import angles_from_matrix, rot_x, rot_z

gdal.UseExceptions()
X0, Y0 = 690000.0, 5342000.0
CAM = Camera(16.0, pixel_size=(0.004, 0.004), width=6000, height=4000)


def heights(n, cell=1.0):
    """The terrain at n × n posts ``cell`` metres apart (x east, y south of the corner)."""
    j = np.arange(n, dtype=np.float32) * np.float32(cell)
    i = j[:, None]
    z = (400 + 300 * np.exp(-((j - 2500) ** 2 + (i - 1800) ** 2) / (2 * 600.0**2))
         + 80 * np.sin(j / 210.0) * np.cos(i / 170.0) + 3 * np.sin(j / 7.3) * np.cos(i / 5.1))
    return z.astype(np.float32)


def write_dem(path, n, cell):
    ds = gdal.GetDriverByName("GTiff").Create(str(path), n, n, 1, gdal.GDT_Float32,
                                              ["TILED=YES", "BIGTIFF=IF_SAFER"])
    ds.SetGeoTransform((X0, cell, 0, Y0, 0, -cell))
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32632)
    ds.SetProjection(srs.ExportToWkt())
    ds.GetRasterBand(1).WriteArray(heights(n, cell))
    ds = None


def write_photo(path):
    c = np.arange(CAM.width, dtype=np.float32)[None, :]
    r = np.arange(CAM.height, dtype=np.float32)[:, None]
    band = (127 + 60 * np.sin(c / 13.0) * np.cos(r / 17.0) + 40 * np.sin((c + r) / 41.0)).astype(np.uint8)
    mem = gdal.GetDriverByName("MEM").Create("", CAM.width, CAM.height, 3, gdal.GDT_Byte)
    for b in range(3):
        mem.GetRasterBand(b + 1).WriteArray(band if b != 1 else 255 - band)
    gdal.GetDriverByName("JPEG").CreateCopy(str(path), mem, options=["QUALITY=90"])


def report(frame):
    C = np.array([X0 + 2000, Y0 - 2600, 2100.0])
    R = rot_z(0.3) @ rot_x(np.radians(20))
    ang = np.degrees(angles_from_matrix(R, "pok"))
    rep = {"resect_version": "bench", "method": "collinearity", "converged": True, "iterations": 3,
           "n_points": 8, "n_used": 8, "position": C.tolist(), "rotation_matrix": R.tolist(),
           "angles": {"convention": "pok", "unit": "deg", "phi": ang[0], "omega": ang[1], "kappa": ang[2]},
           "camera": CAM.to_dict(),
           "crs": {"wkt": CRS("EPSG:32632").to_wkt(), "epsg": 32632, "name": "UTM 32N"},
           "frame": frame, "parameters": ["Xs", "Ys", "Zs", "phi", "omega", "kappa"],
           "covariance": (np.diag([0.05, 0.05, 0.05, 0.003, 0.003, 0.003]) ** 2).tolist()}
    if frame == "local":
        rep["enu_origin"] = {"lat": 48.2, "lon": 11.57, "h": 450.0}
    return rep


def timed(fn, reps=1):
    """(median wall s, median CPU s, last result) of ``reps`` runs."""
    wall, _, cpu, out = timed_best(fn, reps)
    return wall, cpu, out


def timed_best(fn, reps=1):
    """(median wall s, best wall s, median CPU s, last result) of ``reps`` runs: on this shared
    machine the same call swings by a third from one second to the next, so the best run shows
    what the code does when nothing else slows the host, the median what a user sees then."""
    walls, cpus, out = [], [], None
    for _ in range(reps):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return float(np.median(walls)), min(walls), float(np.median(cpus)), out


def rays_per_s(n, wall, best):
    """The rate of the median run, and of the best when there were several."""
    text = f"{n / wall / 1e6:.2f} M rays/s"
    return text if best == wall else f"{text} (best run {n / best / 1e6:.2f})"


def cpu_ticks():
    """(steal, all) of the machine's CPU ticks so far (Linux's /proc/stat), or None: the steal
    ticks are those the hypervisor gave to another guest while this one had work."""
    try:
        with open("/proc/stat") as f:
            fields = [int(x) for x in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    return fields[7], sum(fields)


def host_state(ticks0):
    """The share of CPU time the hypervisor gave to other guests since ``ticks0``
    (:func:`cpu_ticks`), as a line (nothing where /proc/stat is not there)."""
    ticks = cpu_ticks()
    if ticks0 is not None and ticks is not None and ticks[1] > ticks0[1]:
        steal = 100 * (ticks[0] - ticks0[0]) / (ticks[1] - ticks0[1])
        print(f"CPU time the host gave to its other guests (steal) during the run: {steal:.1f} %", flush=True)


def line(label, wall, cpu, extra=""):
    """One figure: wall, this process's CPU over all its threads, CPU / threads (the wall time
    the work needs on as many free cores) and the load average when it ended."""
    threads = os.cpu_count() or 1
    print(f"  {label:<46}{wall:>8.2f} s{cpu:>9.2f} s cpu{cpu / threads:>7.2f} s cpu/{threads}"
          f"   load {os.getloadavg()[0]:.1f}   {extra}")


# the peer of ``resect monoplot``: what a user would write with the API and numpy alone
_SCRIPT = """
import sys
import numpy as np
from resect.core.dem import read_dem
from resect.core.monoplot import intersect
from resect.core.pose import Pose
report, dem, points, out = sys.argv[1:]
ids = np.loadtxt(points, delimiter=",", skiprows=1, usecols=0, dtype=str)
px = np.loadtxt(points, delimiter=",", skiprows=1, usecols=(1, 2))
g = intersect(Pose.from_report(report), px, read_dem(dem))
with open(out, "w") as f:
    f.write("id,X,Y,Z,status,sX,sY,sZ\\n")
    for i, p, st, s in zip(ids.tolist(), g.xyz.tolist(), g.status.tolist(), g.sigma.tolist()):
        f.write(f"{i},{p[0]!r},{p[1]!r},{p[2]!r},{st},{s[0]!r},{s[1]!r},{s[2]!r}\\n")
"""


def command_figures(tmp, px):
    """``resect monoplot`` on 1 M points, CSV in and out, whole processes: against the same
    done by a script over the API (numpy's reader, a Python loop writing the rows)."""
    import json
    import subprocess

    print("the command line, 1 000 000 points, a CSV in and a CSV out, whole processes:")
    (tmp / "report.json").write_text(json.dumps(report("local")))
    ids = np.arange(len(px))
    with open(tmp / "points.csv", "w") as f:
        f.write("id,col,row\n")
        np.savetxt(f, np.column_stack([ids, px]), fmt=["P%d", "%.3f", "%.3f"], delimiter=",")
    runs = {"resect monoplot": [sys.executable, "-m", "resect", "monoplot", tmp / "report.json", "--dem",
                                tmp / "dem.tif", tmp / "points.csv", "-o", tmp / "ground.csv"],
            "a script over the API": [sys.executable, "-c", _SCRIPT, tmp / "report.json", tmp / "dem.tif",
                                      tmp / "points.csv", tmp / "script.csv"]}
    for label, cmd in runs.items():
        subprocess.run([str(c) for c in cmd], check=True, capture_output=True)  # caches warm
        w0 = time.perf_counter()
        before = os.times()
        subprocess.run([str(c) for c in cmd], check=True, capture_output=True)
        after = os.times()
        cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
        line(f"  {label}", time.perf_counter() - w0, cpu)


def orthophoto_figures(tmp, dem):
    """The 24 MP JPEG orthorectified on the DEM in both frames: wall, CPU, the map."""
    print("orthorectify a 24 MP JPEG on the 4096² DEM, default resolution:")
    write_photo(tmp / "photo.jpg")
    for frame in ("local", "grid"):
        ter = terrain_for(report(frame), dem)
        intersect(ter.pose, np.full((50_000, 2), 2000.0), ter)  # the ray kernels loaded first
        # and the orthophoto's (classification, resampling, halvings: a coarse map has them all),
        # so that a first run after an edit or in a fresh clone times the work, not the compiler
        w0 = time.perf_counter()
        orthorectify(tmp / "photo.jpg", ter.pose, ter, 3.0, tmp / f"warm_{frame}.tif")
        line(f"  numba compile / cache load, a 3 m map ({frame})", time.perf_counter() - w0, 0.0)
        wall, cpu, res = timed(lambda ter=ter, frame=frame: orthorectify(
            tmp / "photo.jpg", ter.pose, ter, None, tmp / f"ortho_{frame}.tif"))
        c = res.counts
        size = os.path.getsize(tmp / f"ortho_{frame}.tif") / 1e6
        line(f"  {frame} frame", wall, cpu,
             f"{res.size[0]} × {res.size[1]} px of {res.resolution_m:g} m, {c['seen'] / 1e6:.1f} M seen, "
             f"{c['hidden'] / 1e3:.0f} k hidden, {size:.0f} MB")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the 10k DEM; one run per figure")
    ap.add_argument("--reps", type=int, default=5,
                    help="runs per monoplot figure (the median, and the best run's rate), default 5")
    ap.add_argument("--no-ortho", action="store_true", help="skip the orthophoto figures")
    ap.add_argument("--ortho-only", action="store_true",
                    help="only the orthophoto figures (after the DEM's read; no monoplot, no 10k DEM)")
    args = ap.parse_args(argv)
    reps = 1 if args.quick else args.reps
    print(f"bench_pose_use: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} at the start")
    ticks0 = cpu_ticks()
    with tempfile.TemporaryDirectory(prefix="resect-bench-") as tmpdir:
        tmp = Path(tmpdir)
        write_dem(tmp / "dem.tif", 4096, 1.0)
        wall, cpu, dem = timed(lambda: read_dem(tmp / "dem.tif"))
        line("read the 4096² DEM (GDAL, once)", wall, cpu)
        wall, cpu, _ = timed(lambda: dem.pyramid)
        line("its max mipmap", wall, cpu)
        if args.ortho_only:
            orthophoto_figures(tmp, dem)
            print(f"load average {os.getloadavg()[0]:.1f} at the end; target: ortho 24 MP ≤ 10 s")
            host_state(ticks0)
            return 0
        cc, rr = np.meshgrid(np.linspace(0.5, CAM.width - 0.5, 1000),
                             np.linspace(0.5, CAM.height - 0.5, 1000))
        px = np.column_stack([cc.ravel(), rr.ravel()])
        shuffled = px[np.random.default_rng(0).permutation(len(px))]
        print("monoplot (intersect, σ included), 1 000 000 rays, 4096² DEM, after load:")
        for frame in ("local", "grid"):
            rep = report(frame)
            wall, cpu, ter = timed(lambda rep=rep: terrain_for(rep, dem))
            kind = ("affine" if ter.affine else
                    f"polynomial of degree {ter._poly.deg}" if ter._poly else "lattice")
            line(f"  the terrain for the {frame} pose", wall, cpu, kind)
            w0 = time.perf_counter()
            intersect(ter.pose, px[:50_000], ter)  # compile (or load from numba's cache)
            line("  numba compile / cache load", time.perf_counter() - w0, 0.0)
            wall, best, cpu, g = timed_best(lambda ter=ter: intersect(ter.pose, px, ter), reps)
            ok = int(np.sum(g.status == "ok"))
            line(f"  {frame} frame, pixels in rows", wall, cpu,
                 f"{ok / 1e6:.2f} M hits, {rays_per_s(1e6, wall, best)}")
            wall, best, cpu, _ = timed_best(lambda ter=ter: intersect(ter.pose, shuffled, ter), reps)
            line(f"  {frame} frame, pixels in random order", wall, cpu, rays_per_s(1e6, wall, best))
            if frame == "local":
                ter_np = terrain_for(rep, dem, engine="numpy")
                wall, cpu, _ = timed(lambda ter_np=ter_np: intersect(ter_np.pose, px[::10], ter_np))
                line("  numpy engine, 100 000 rays", wall, cpu, f"{1e5 / wall / 1e6:.3f} M rays/s")
                wall, best, cpu, _ = timed_best(
                    lambda ter=ter: intersect(ter.pose, px, ter, with_sigma=False), reps)
                line("  local frame, without σ", wall, cpu, rays_per_s(1e6, wall, best))
        command_figures(tmp, px)
        if not args.quick:
            big = DEM.from_array(heights(10_000, 0.4096), (X0, 0.4096, 0, Y0, 0, -0.4096), crs="EPSG:32632")
            wall, cpu, _ = timed(lambda: big.pyramid)
            line("10 000² DEM: its max mipmap", wall, cpu)
            ter = terrain_for(report("local"), big)
            intersect(ter.pose, px[:50_000], ter)
            wall, best, cpu, g = timed_best(lambda: intersect(ter.pose, px, ter), reps)
            line("  1 M rays, local frame, σ included", wall, cpu, rays_per_s(1e6, wall, best))
            wall, best, cpu, _ = timed_best(lambda: intersect(ter.pose, px, ter, with_sigma=False), reps)
            line("  the same without σ", wall, cpu, rays_per_s(1e6, wall, best))
            del big, ter
        if args.no_ortho:
            print(f"load average {os.getloadavg()[0]:.1f} at the end (orthophoto skipped)")
            host_state(ticks0)
            return 0
        orthophoto_figures(tmp, dem)
    print(f"load average {os.getloadavg()[0]:.1f} at the end; targets: 1 M rays ≤ 2 s, ortho 24 MP ≤ 10 s, "
          "≥ 1 M rays/s on the 10k DEM")
    host_state(ticks0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
