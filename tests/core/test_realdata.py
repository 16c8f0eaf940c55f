"""Validation on real data: the DBAT Strasbourg block and PhotoModeler's calibration sheet.

Each image is solved on its own, through ``solve(points, camera)``, and compared with the
published bundle adjustment (DBAT's for Strasbourg, PhotoModeler's for the sheet).
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from resect.core import importers, solve
from resect.core.camera import Distortion
from resect.core.report import to_dict
from resect.core.rotation import angle_between

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "realdata" / "dbat"
SXB = DATA / "sxb"
CAMCAL = DATA / "camcal"


def attitude_difference_deg(R1, R2) -> float:
    """The angle of the rotation between two attitudes in degrees (bounds every angle difference)."""
    return float(np.degrees(angle_between(R1, R2)))


def rms_px(result, mask) -> float:
    v = result.residuals[mask] / result.camera.mm_per_pixel
    return float(np.sqrt(np.mean(np.sum(v * v, axis=1))))


def codes(result):
    return [w.code for w in result.warnings]


# ------------------------------------------------------------------------------- Strasbourg
@pytest.fixture(scope="module")
def strasbourg():
    marks = importers.read_dbat_markpts(SXB / "markpts.txt")
    control = importers.read_dbat_control(SXB / "sxb-control.txt")
    project = importers.read_dbat_project(SXB / "sxb.xml")
    ref = importers.read_reference_eo(SXB / "reference_eo.csv")
    out = {}
    for image in marks.image_keys():
        pts = importers.dbat_control_points(marks, control, image, project.check_ids)
        out[image] = (pts, solve(pts, project.camera), ref[image])
    return out


@pytest.mark.parametrize("image", ["1", "2", "3", "4", "5"])
def test_strasbourg_against_dbat_bundle(strasbourg, image):
    pts, result, ref = strasbourg[image]
    assert result.converged and result.n_used == pts.used.sum() and 6 <= result.n_used <= 11
    assert np.linalg.norm(result.position - ref.position) < 2.5
    assert attitude_difference_deg(result.rotation, ref.rotation) < 0.1
    # each opk angle too, against DBAT's table
    opk = result.angles("opk", "deg")
    assert np.all(np.abs((opk - ref.angles + 180) % 360 - 180) < 0.1)
    assert rms_px(result, result.used) < 1.5


@pytest.mark.parametrize("image, seen", [("1", {"410"}), ("2", {"351"}), ("3", {"351"}),
                                         ("4", {"351", "410"}), ("5", {"351", "410"})])
def test_strasbourg_check_points_reported(strasbourg, image, seen):
    pts, result, _ = strasbourg[image]
    report = to_dict(result, "opk")
    rows = {r["id"]: r for r in report["residuals"]}
    assert {pid for pid, r in rows.items() if r["use"] == "check"} == seen
    assert report["n_used"] == len(pts) - len(seen)
    assert report["rms"]["check_mm"] is not None
    # a check point is an independent test: it fits within a few pixels, not exactly
    for pid in seen:
        assert 0.0 < rows[pid]["v_px"] < 5.0


@pytest.mark.parametrize("image", ["1", "2", "3", "4", "5"])
def test_strasbourg_reports_the_omega_y_correlation(strasbourg, image):
    """The along-Y difference from the bundle goes with a near −100 % ω–Y correlation, and the
    report says so."""
    pts, result, ref = strasbourg[image]
    assert abs(result.correlation("opk")[1, 3]) > 0.99  # Ys – omega
    notes = [w for w in result.warnings if w.code == "high_correlation"]
    assert any("Ys" in w.message and "omega" in w.message for w in notes), codes(result)
    assert "high_correlation" in [w["code"] for w in to_dict(result, "opk")["warnings"]]
    # the centre's difference lies mostly along the correlated direction, not along Z
    d = result.position - ref.position
    assert abs(d[2]) < 0.3 < np.hypot(d[0], d[1])


# ------------------------------------------------------------------------------- camcal
@pytest.fixture(scope="module")
def camcal():
    return importers.read_photomodeler(CAMCAL / "camcal-pmexport.txt")


@pytest.fixture(scope="module")
def camcal_all(camcal):
    return [(st, solve(camcal.control_points(st.index), camcal.camera)) for st in camcal.stations]


def test_camcal_all_targets(camcal_all):
    assert len(camcal_all) == 21
    rms = []
    kappas = [st.angles[2] for st, _ in camcal_all]
    assert max(np.abs(kappas)) > 175  # κ near ±180° among them
    for st, result in camcal_all:
        assert result.converged and 93 <= result.n_used <= 100
        assert np.linalg.norm(result.position - st.position) < 0.003, st.stem
        assert attitude_difference_deg(result.rotation, st.rotation) < 0.05, st.stem
        rms.append(rms_px(result, result.used))
        assert "systematic_residuals" not in codes(result), st.stem
    assert 0.15 < np.mean(rms) < 0.25 and max(rms) < 0.3  # "about 0.2 px"


def test_camcal_four_fixed_points(camcal):
    """n = 4, coplanar, oblique: the four fixed control points alone (EPNP's worst case)."""
    fixed = importers.read_dbat_control(CAMCAL / "camcal-fixed.txt")
    for st in camcal.stations:
        pts = camcal.control_points(st.index, fixed=fixed, others="drop")
        assert len(pts) == 4 and np.ptp(pts.ground[:, 2]) == 0.0
        result = solve(pts, camcal.camera)
        assert result.converged and result.n_used == 4
        assert np.linalg.norm(result.position - st.position) < 0.006, st.stem


def test_camcal_without_distortion_is_flagged(camcal, camcal_all):
    """Ignoring the lens distortion: the RMS rises more than tenfold and the report says the
    residuals are systematic (radial), pointing at the interior orientation."""
    plain = replace(camcal.camera, distortion=Distortion())
    for st, good in camcal_all:
        result = solve(camcal.control_points(st.index), plain)
        assert rms_px(result, result.used) > 10 * rms_px(good, good.used) and rms_px(result, result.used) > 2
        notes = [w for w in result.warnings if w.code == "systematic_residuals"]
        assert len(notes) == 1, (st.stem, codes(result))
        assert "radial" in notes[0].message and "interior orientation" in notes[0].message
        assert "systematic_residuals" in [w["code"] for w in to_dict(result)["warnings"]]
