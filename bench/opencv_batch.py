"""The peer of ``resect solve-batch`` (benchmark): a plain script over OpenCV's SQPNP.

``python bench/opencv_batch.py GCPS.csv CAMERA.json OUT.csv`` reads the same many-image GCP CSV
(``image,id,col,row,X,Y,Z``) with the ``csv`` module, groups its rows by image, runs
``cv2.solvePnP(..., flags=cv2.SOLVEPNP_SQPNP)`` per image and writes one row per image (image,
status, the centre X, Y, Z and the Rodrigues vector).  What a user would write in ten minutes:
no validation, no covariance, no refinement; the whole process is timed against resect's.
"""

import csv
import json
import sys

import cv2
import numpy as np


def main(gcps, camera, out):
    cam = json.load(open(camera, encoding="utf-8"))
    f_px = cam["focal_length"] / cam["pixel_size"][0]
    K = np.array([[f_px, 0, cam["width"] / 2], [0, f_px, cam["height"] / 2], [0, 0, 1.0]])
    images = {}
    with open(gcps, encoding="utf-8", newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        col = {name: k for k, name in enumerate(header)}
        ci, cc, cr, cx, cy, cz = (col[k] for k in ("image", "col", "row", "X", "Y", "Z"))
        for row in reader:
            images.setdefault(row[ci], []).append(
                (float(row[cc]), float(row[cr]), float(row[cx]), float(row[cy]), float(row[cz])))
    with open(out, "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["image", "status", "X", "Y", "Z", "r1", "r2", "r3"])
        for name, rows in images.items():
            a = np.array(rows)
            # OpenCV's pixel origin is the centre of the top-left pixel; resect's is its corner
            ok, rvec, tvec = cv2.solvePnP(np.ascontiguousarray(a[:, 2:5]), a[:, :2] - 0.5, K, None,
                                          flags=cv2.SOLVEPNP_SQPNP)
            if not ok:
                w.writerow([name, "failed", "", "", "", "", "", ""])
                continue
            R, _ = cv2.Rodrigues(rvec)
            C = (-R.T @ tvec).ravel()
            w.writerow([name, "ok", *C.tolist(), *rvec.ravel().tolist()])


if __name__ == "__main__":
    main(*sys.argv[1:4])
