"""Print the README's "Accuracy on real data" tables (markdown) from fresh runs of ``solve``.

Every image is solved on its own from its control points and compared with the published
bundle adjustment: DBAT's for the Strasbourg block, PhotoModeler's for the calibration sheet.
ΔC is the distance between the centres, Δ attitude the angle of the rotation between the two
attitudes (it bounds each angle's difference).

    .venv/bin/python bench/accuracy_table.py [--data ../shared/realdata/dbat]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
from resect.core import importers, solve
from resect.core.camera import Distortion
from resect.core.rotation import angle_between

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_DATA = ROOT.parent / "shared" / "realdata" / "dbat"


def attitude_difference_deg(R1, R2) -> float:
    """The angle of the rotation between two attitudes in degrees (bounds every angle difference)."""
    return float(np.degrees(angle_between(R1, R2)))


def rms_px(result, mask) -> float:
    v = result.residuals[mask] / result.camera.mm_per_pixel
    return float(np.sqrt(np.mean(np.sum(v * v, axis=1))))


def compare(result, reference):
    return (result.n_used, rms_px(result, result.used),
            float(np.linalg.norm(result.position - reference.position)),
            attitude_difference_deg(result.rotation, reference.rotation))


def strasbourg(data: Path):
    sxb = data / "sxb"
    marks = importers.read_dbat_markpts(sxb / "markpts.txt")
    control = importers.read_dbat_control(sxb / "sxb-control.txt")
    project = importers.read_dbat_project(sxb / "sxb.xml")
    ref = importers.read_reference_eo(sxb / "reference_eo.csv")
    rows = []
    for image in marks.image_keys():
        pts = importers.dbat_control_points(marks, control, image, project.check_ids)
        result = solve(pts, project.camera)
        n, rms, dc, da = compare(result, ref[image])
        check = rms_px(result, result.check_mask) if result.check_mask.any() else None
        dy = abs(result.position[1] - ref[image].position[1])
        rows.append((ref[image].name, n, rms, dc, dy, da, check))
    return rows


def camcal(data: Path):
    pm = importers.read_photomodeler(data / "camcal" / "camcal-pmexport.txt")
    fixed = importers.read_dbat_control(data / "camcal" / "camcal-fixed.txt")
    plain = replace(pm.camera, distortion=Distortion())
    rows, no_distortion = [], []
    for st in pm.stations:
        full = compare(solve(pm.control_points(st.index), pm.camera), st)
        four = compare(solve(pm.control_points(st.index, fixed=fixed, others="drop"), pm.camera), st)
        bare = solve(pm.control_points(st.index), plain)
        no_distortion.append((rms_px(bare, bare.used),
                              any(w.code == "systematic_residuals" for w in bare.warnings)))
        rows.append((st.stem, full, four))
    return rows, no_distortion


def markdown(data: Path) -> str:
    out = ["### Strasbourg aerial block (DBAT; 124 mm camera, 6 µm pixels, ~1 780 m above ground)",
           "",
           "Each photo from its own control points alone, against DBAT's bundle adjustment.",
           "",
           "| image | n | RMS px | ΔC m | of which along Y m | Δ attitude ° | check points RMS px |",
           "|---|---:|---:|---:|---:|---:|---:|"]
    for name, n, rms, dc, dy, da, check in strasbourg(data):
        chk = "—" if check is None else f"{check:.2f}"
        out.append(f"| {name} | {n} | {rms:.2f} | {dc:.2f} | {dy:.2f} | {da:.3f} | {chk} |")
    out += ["", "The centres differ mostly along Y, which correlates with ω at −100 % in a "
            "narrow-angle vertical photo; the report warns of it (`high_correlation`).", ""]
    rows, bare = camcal(data)
    out += ["### Calibration sheet (PhotoModeler; 21 oblique convergent images, Brown distortion)",
            "",
            "Each image against PhotoModeler's station: with all its targets, and with the four "
            "fixed control points alone (n = 4, coplanar, oblique).",
            "",
            "| image | n | RMS px | ΔC mm | Δ attitude ° | n | RMS px | ΔC mm | Δ attitude ° |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for stem, (n, rms, dc, da), (n4, rms4, dc4, da4) in rows:
        out.append(f"| {stem} | {n} | {rms:.2f} | {1000 * dc:.2f} | {da:.3f} "
                   f"| {n4} | {rms4:.2f} | {1000 * dc4:.2f} | {da4:.3f} |")
    full = np.array([r[1] for r in rows])
    four = np.array([r[2] for r in rows])
    out.append(f"| **max** | | {full[:, 1].max():.2f} | {1000 * full[:, 2].max():.2f} | "
               f"{full[:, 3].max():.3f} | | {four[:, 1].max():.2f} | {1000 * four[:, 2].max():.2f} | "
               f"{four[:, 3].max():.3f} |")
    rms_bare = [b[0] for b in bare]
    flagged = sum(b[1] for b in bare)
    out += ["", f"Without the distortion model the RMS rises to {min(rms_bare):.1f}–{max(rms_bare):.1f} px "
            f"(the pose absorbs part of the 17.7 px the distortion displaces the marks by), and the "
            f"report flags the residuals as systematic (`systematic_residuals`, a radial pattern) for "
            f"{flagged} of {len(bare)} images.", ""]
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", type=Path, default=DEFAULT_DATA, help=f"default {DEFAULT_DATA}")
    args = p.parse_args(argv)
    sys.stdout.write(markdown(args.data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
