"""Make the plugin's example: the textbook resection as a synthetic scanned photo + a GeoPackage.

The classic textbook example (resources/examples/textbook/gcps.csv: f = 153.24 mm, photo
coordinates in mm) is turned into what a GIS analyst would have in QGIS:

- ``photo.png``: a 230 mm film frame scanned at 0.1 mm per pixel (2300 × 2300, 8-bit grey),
  mostly uniform so it compresses to a few kB, with a cross (and the point's number) drawn at
  each control point so that its photo coordinates fall on the cross's centre pixel through
  x = (col − W/2)·px, y = (H/2 − row)·py (README, section Conventions); fiducial marks at the
  corners and sides.
- ``photo.camera.json``: the camera with the pixel geometry (pixel_size, width, height).
- ``control.gpkg``: the four control points as a PointZ layer ``control`` (fields ``pid``
  and ``Z``), without a CRS (the textbook's coordinates are a local cartesian system).

Run: ``.venv/bin/python resources/examples/make_example_image.py [output folder]``.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
TEXTBOOK = ROOT / "resources" / "examples" / "textbook" / "gcps.csv"
FRAME_MM = 230.0
PIXEL_MM = 0.1
SIZE = int(round(FRAME_MM / PIXEL_MM))  # 2300
BACKGROUND, INK, HALO = 196, 20, 250

# 5 × 7 bitmap digits (rows top to bottom), enough to label the points
_DIGITS = {
    "0": ["01110", "10001", "10011", "10101", "11001", "10001", "01110"],
    "1": ["00100", "01100", "00100", "00100", "00100", "00100", "01110"],
    "2": ["01110", "10001", "00001", "00010", "00100", "01000", "11111"],
    "3": ["11110", "00001", "00001", "01110", "00001", "00001", "11110"],
    "4": ["00010", "00110", "01010", "10010", "11111", "00010", "00010"],
    "5": ["11111", "10000", "11110", "00001", "00001", "10001", "01110"],
    "6": ["00110", "01000", "10000", "11110", "10001", "10001", "01110"],
    "7": ["11111", "00001", "00010", "00100", "01000", "01000", "01000"],
    "8": ["01110", "10001", "10001", "01110", "10001", "10001", "01110"],
    "9": ["01110", "10001", "10001", "01111", "00001", "00010", "01100"],
}


def read_textbook(path=TEXTBOOK):
    """(ids, photo xy mm (n, 2), ground XYZ (n, 3)) from the textbook GCP CSV."""
    from resect.core.control import read_csv

    pts = read_csv(path)
    return list(pts.ids), np.asarray(pts.image), np.asarray(pts.ground)


def photo_to_pixel(xy, width=SIZE, height=SIZE, px=PIXEL_MM, py=PIXEL_MM):
    """Photo mm → pixel (col, row), the inverse of x = (col − W/2)·px, y = (H/2 − row)·py."""
    xy = np.asarray(xy, dtype=float)
    return np.stack([xy[:, 0] / px + width / 2.0, height / 2.0 - xy[:, 1] / py], -1)


def _cross(img, col, row, arm=40, width=3):
    """A cross centred on the pixel that contains (col, row), with a light halo so it reads."""
    c, r = int(np.floor(col)), int(np.floor(row))
    h = width // 2
    img[r - h - 2:r + h + 3, c - arm - 2:c + arm + 3] = HALO
    img[r - arm - 2:r + arm + 3, c - h - 2:c + h + 3] = HALO
    img[r - h:r + h + 1, c - arm:c + arm + 1] = INK
    img[r - arm:r + arm + 1, c - h:c + h + 1] = INK
    img[r - 6:r + 7, c - 6:c + 7] = HALO  # an open centre so the exact pixel stays visible
    img[r, c] = INK


def _text(img, text, col, row, scale=6):
    for k, ch in enumerate(text):
        glyph = _DIGITS.get(ch)
        if glyph is None:
            continue
        for gy, line in enumerate(glyph):
            for gx, bit in enumerate(line):
                if bit == "1":
                    y0 = row + gy * scale
                    x0 = col + (k * 6 + gx) * scale
                    img[y0:y0 + scale, x0:x0 + scale] = INK


def make_image(ids, colrow, size=SIZE):
    img = np.full((size, size), BACKGROUND, dtype=np.uint8)
    img[:30, :] = img[-30:, :] = img[:, :30] = img[:, -30:] = 60  # the frame's edge
    for c, r in ((60, 60), (size - 61, 60), (60, size - 61), (size - 61, size - 61),
                 (size // 2, 45), (size // 2, size - 46), (45, size // 2), (size - 46, size // 2)):
        _cross(img, c + 0.5, r + 0.5, arm=14, width=1)  # fiducial marks
    for pid, (c, r) in zip(ids, colrow):
        _cross(img, c, r)
        _text(img, pid, int(c) + 30, int(r) + 30)
    return img


def write_png(path, img):
    from osgeo import gdal

    gdal.UseExceptions()
    mem = gdal.GetDriverByName("MEM").Create("", img.shape[1], img.shape[0], 1, gdal.GDT_Byte)
    mem.GetRasterBand(1).WriteArray(img)
    tmp = str(path) + ".tmp.png"
    gdal.GetDriverByName("PNG").CreateCopy(tmp, mem, options=["ZLEVEL=9"])
    mem = None
    for extra in (tmp + ".aux.xml",):
        if os.path.exists(extra):
            os.unlink(extra)
    os.replace(tmp, path)


def write_gpkg(path, ids, ground):
    from osgeo import ogr

    ogr.UseExceptions()
    if os.path.exists(path):
        os.unlink(path)
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(str(path))
    lyr = ds.CreateLayer("control", srs=None, geom_type=ogr.wkbPoint25D)
    lyr.CreateField(ogr.FieldDefn("pid", ogr.OFTString))
    lyr.CreateField(ogr.FieldDefn("Z", ogr.OFTReal))
    for pid, (X, Y, Z) in zip(ids, ground):
        feat = ogr.Feature(lyr.GetLayerDefn())
        feat.SetField("pid", pid)
        feat.SetField("Z", float(Z))
        geom = ogr.Geometry(ogr.wkbPoint25D)
        geom.AddPoint(float(X), float(Y), float(Z))
        feat.SetGeometry(geom)
        lyr.CreateFeature(feat)
    ds = None
    # GDAL tags a layer without SRS as "undefined geographic" (srs_id 0); these coordinates are
    # a local cartesian system: the GeoPackage's own "undefined cartesian" entry is srs_id -1
    import sqlite3

    con = sqlite3.connect(str(path))
    with con:
        con.execute("UPDATE gpkg_geometry_columns SET srs_id = -1 WHERE table_name = 'control'")
        con.execute("UPDATE gpkg_contents SET srs_id = -1 WHERE table_name = 'control'")
    con.close()


def camera_dict():
    return {"name": "textbook aerial camera, film scanned at 0.1 mm", "focal_length": 153.24,
            "principal_point": [0.0, 0.0], "pixel_size": [PIXEL_MM, PIXEL_MM],
            "width": SIZE, "height": SIZE}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else TEXTBOOK.parent
    out.mkdir(parents=True, exist_ok=True)
    ids, xy, ground = read_textbook()
    colrow = photo_to_pixel(xy)
    write_png(out / "photo.png", make_image(ids, colrow))
    (out / "photo.camera.json").write_text(json.dumps(camera_dict(), indent=2) + "\n", encoding="utf-8")
    write_gpkg(out / "control.gpkg", ids, ground)
    for pid, (c, r) in zip(ids, colrow):
        print(f"point {pid}: col {c:.1f}, row {r:.1f}")
    print(f"wrote {out / 'photo.png'}, {out / 'photo.camera.json'}, {out / 'control.gpkg'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
