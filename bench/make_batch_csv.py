"""Write a many-image GCP CSV for ``resect solve-batch`` and the OpenCV peer script (benchmark input).

``.venv/bin/python bench/make_batch_csv.py IMAGES OUT.csv [--points 8] [--seed 1]`` writes
``image,id,col,row,X,Y,Z`` rows (pixels, 3 decimals; ground in metres, 3 decimals), one block of
``--points`` rows per image, and the camera beside it (``OUT.camera.json``: f = 100 mm, 5 µm
pixels, 16000 × 16000, no distortion).  The images are 1,000 seeded scenes of
:func:`resect.core.synthetic.make_scene` (vertical, oblique, terrestrial in turn, 1 px noise),
repeated with a fresh 1 px noise and a ground shift per image (a shifted scene is another valid
image with the same geometry), so a million images take seconds to generate, not minutes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

F, PIXEL, SIZE = 100.0, 0.005, 16000  # mm, mm, px (bench_solve.py's camera)
BASE = 1000  # distinct scenes
KINDS = ("vertical", "oblique", "terrestrial")
ROWS_PER_WRITE = 200_000


def camera_dict():
    return {"focal_length": F, "principal_point": [0.0, 0.0], "pixel_size": [PIXEL, PIXEL],
            "width": SIZE, "height": SIZE}


def _project_all(rng, images, n, seed):
    """(photo mm (B, n, 2) with 1 px noise, ground (B, n, 3)): BASE scenes, repeated and shifted."""
    from resect.core.synthetic import make_scene

    base_xy, base_gr = [], []
    srng = np.random.default_rng(seed)
    for k in range(min(BASE, images)):
        _, _, exact, g, _ = make_scene(srng, KINDS[k % 3], n, f=F)
        base_xy.append(exact)
        base_gr.append(g)
    base_xy, base_gr = np.array(base_xy), np.array(base_gr)
    pick = np.arange(images) % len(base_xy)
    xy = base_xy[pick] + rng.normal(0.0, PIXEL, (images, n, 2))
    shift = rng.uniform(-5000.0, 5000.0, (images, 1, 3)) * np.array([1.0, 1.0, 0.02])
    shift[: len(base_xy)] = 0.0
    return xy, base_gr[pick] + shift


def to_pixels(xy):
    """Photo mm → (col, row) with the origin at the top-left corner (Camera.photo_to_pixel)."""
    return np.stack([xy[..., 0] / PIXEL + SIZE / 2, SIZE / 2 - xy[..., 1] / PIXEL], -1)


def write(path, images, n=8, seed=1):
    """Write ``images`` images of ``n`` points to ``path`` and the camera JSON beside it."""
    rng = np.random.default_rng([seed, 99])
    xy, gr = _project_all(rng, images, n, seed)
    px = to_pixels(xy)
    names = np.char.add("IMG_", np.char.zfill(np.arange(images).astype(str), 7))
    ids = np.char.add("p", np.arange(n).astype(str))
    path = Path(path)
    with open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write("image,id,col,row,X,Y,Z\n")
        B = images
        step = max(1, ROWS_PER_WRITE // n)
        for s in range(0, B, step):
            e = min(B, s + step)
            cells = np.concatenate([px[s:e].reshape(-1, 2), gr[s:e].reshape(-1, 3)], 1)
            lines = [f"{im},{pid},{c:.3f},{r:.3f},{x:.3f},{y:.3f},{z:.3f}"
                     for im, pid, (c, r, x, y, z) in zip(np.repeat(names[s:e], n), np.tile(ids, e - s),
                                                          cells.tolist())]
            fh.write("\n".join(lines) + "\n")
    cam = path.with_suffix(".camera.json")
    cam.write_text(json.dumps(camera_dict(), indent=1) + "\n", encoding="utf-8")
    return path, cam


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("images", type=int)
    ap.add_argument("out")
    ap.add_argument("--points", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    path, cam = write(args.out, args.images, args.points, args.seed)
    print(f"wrote {path} ({path.stat().st_size / 2**20:.1f} MB) and {cam}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
