"""Robust mode: RANSAC with P3P on sets with many blunders, then the adjustment on the inliers."""

import json

import numpy as np
import pytest
from resect.core import Camera, ControlPoints, ResectError, solve
from resect.core.cli import main
from resect.core.control import write_csv
from resect.core.robust import needed_iterations, parse_threshold, ransac
from resect.core.synthetic import make_scene

PX = 0.005  # mm
CAM = Camera(focal_length=100.0, pixel_size=(PX, PX), width=16000, height=16000)
NOISE = 0.5 * PX  # σ of the image noise: half a pixel
KINDS = ("vertical", "oblique", "terrestrial")


def points(xy, ground, **kw):
    return ControlPoints(ids=[f"p{k}" for k in range(len(xy))], image=xy, ground=ground, **kw)


def project(R, C, ground, f=100.0):
    q = (ground - C) @ R
    return -f * q[:, :2] / q[:, 2:3]


def rotation_vector(M):
    return 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])


def blundered_scene(rng, kind, n=20, share=0.3, min_effect=20 * PX):
    """A scene with ``share`` of its points wrong: misclicks, heights from another datum and
    swapped ids, each moving its image point by at least ``min_effect`` under the true pose
    (a blunder smaller than that is not a blunder the image can show)."""
    R, C, xy, G, noisy = make_scene(rng, kind, n, noise=NOISE)
    G = G.copy()
    noisy = noisy.copy()
    bad = rng.choice(n, int(round(share * n)), replace=False)
    depth = np.linalg.norm(G.mean(0) - C)
    swap = bad[:2]
    G[swap] = G[swap[::-1]]  # a wrong id: two points exchange their ground coordinates
    for k in bad[2:]:
        if rng.random() < 0.5:  # a misclick
            ang = rng.uniform(0, 2 * np.pi)
            noisy[k] += rng.uniform(20, 200) * PX * np.array([np.cos(ang), np.sin(ang)])
        else:  # a height from another datum, or a wrong ground coordinate
            axis = rng.integers(0, 3)
            G[k, axis] += rng.choice([-1, 1]) * rng.uniform(0.05, 0.3) * depth
    effect = np.hypot(*(noisy - project(R, C, G)).T)
    if np.any(effect[bad] < min_effect):
        return blundered_scene(rng, kind, n, share, min_effect)
    return R, C, noisy, G, np.sort(bad)


def test_100_scenes_with_30_percent_blunders():
    rng = np.random.default_rng(2024)
    worst_sigma_ratio = 0.0
    false_alarms = 0
    for t in range(100):
        kind = KINDS[t % 3]
        R, C, xy, G, bad = blundered_scene(rng, kind)
        r = solve(points(xy, G), CAM, robust=True, seed=t)
        named = sorted(int(w.point[1:]) for w in r.warnings if w.code == "outlier")
        assert named == list(bad), (t, kind, named, list(bad))
        assert r.extras["ransac"]["outliers"] == [f"p{k}" for k in bad]
        assert [r.roles[k] for k in bad] == ["unused"] * len(bad)
        # the pose is the maximum-likelihood pose of the true inliers…
        good = np.setdiff1d(np.arange(20), bad)
        oracle = solve(points(xy[good], G[good]), CAM)
        scale = np.linalg.norm(G.mean(0) - C)
        assert np.linalg.norm(r.position - oracle.position) < 1e-9 * scale
        assert np.abs(r.rotation - oracle.rotation).max() < 1e-11
        # …and within its own σ of the truth (the noise level)
        dpos = np.abs(r.position - C) / r.position_std
        dang = np.abs(rotation_vector(r.rotation @ R.T)) / np.sqrt(np.diag(r.covariance)[3:])
        worst_sigma_ratio = max(worst_sigma_ratio, dpos.max(), dang.max())
        # the inliers pass data snooping but for its false alarms (the τ-test with σ̂0, 0.1 % of the
        # 14 inliers of each of 100 scenes: about 1.4 expected)
        false_alarms += sum(w.code == "blunder" for w in r.warnings)
    assert worst_sigma_ratio < 5.0
    assert false_alarms <= 5


def test_seed_makes_runs_reproducible():
    rng = np.random.default_rng(5)
    R, C, xy, G, bad = blundered_scene(rng, "oblique", n=30, share=0.4)
    a = solve(points(xy, G), CAM, robust=True, seed=123)
    b = solve(points(xy, G), CAM, robust=True, seed=123)
    c = solve(points(xy, G), CAM, robust=True, seed=7)
    assert a.extras["ransac"] == b.extras["ransac"]
    assert np.array_equal(a.position, b.position)
    assert a.extras["ransac"]["outliers"] == c.extras["ransac"]["outliers"] == [f"p{k}" for k in bad]


def test_adaptive_iterations_and_their_cap():
    assert needed_iterations(0.7, 0.999) == pytest.approx(np.log(0.001) / np.log(1 - 0.343))
    assert needed_iterations(1.0, 0.99) == 1.0
    rng = np.random.default_rng(8)
    R, C, xy, G, bad = blundered_scene(rng, "vertical")
    obs, Gc = xy, G - G.mean(0)
    v = np.c_[obs, np.full(20, -100.0)]
    res = ransac(v, obs, Gc, 100.0, 4 * PX, confidence=0.999, max_iterations=10000, seed=1)
    assert res.iterations <= 512  # 70 % inliers: ~17 draws are needed, taken in batches of 256
    capped = ransac(v, obs, Gc, 100.0, 4 * PX, max_iterations=5, seed=1)
    assert capped.iterations == 5


def test_threshold_in_pixels_or_mm():
    assert parse_threshold("2px", "mm", PX) == pytest.approx(2 * PX)
    assert parse_threshold("0.01mm", "px", PX) == pytest.approx(0.01)
    assert parse_threshold(3, "px", PX) == pytest.approx(3 * PX)
    assert parse_threshold("0.02", "mm", None) == pytest.approx(0.02)
    assert parse_threshold(None, "mm", PX) is None
    for bad in ("fast", "-1px", "2 pixels", 0):
        with pytest.raises(ResectError, match="threshold"):
            parse_threshold(bad, "mm", PX)
    with pytest.raises(ResectError, match="pixel_size"):
        parse_threshold("2px", "mm", None)
    rng = np.random.default_rng(9)
    R, C, xy, G, bad = blundered_scene(rng, "terrestrial")
    a = solve(points(xy, G), CAM, robust=True, seed=1, ransac_threshold="4px")
    b = solve(points(xy, G), CAM, robust=True, seed=1, ransac_threshold=4 * PX)
    assert a.extras["ransac"]["threshold_mm"] == pytest.approx(4 * PX)
    assert a.extras["ransac"] == b.extras["ransac"]


def test_bad_options_and_no_consensus_are_named_errors():
    rng = np.random.default_rng(10)
    R, C, xy, G, _ = make_scene(rng, "oblique", 12, noise=NOISE)
    pts = points(xy, G)
    for kw, word in (({"ransac_confidence": 1.0}, "confidence"), ({"ransac_iterations": 0}, "iterations"),
                     ({"snoop": "maybe"}, "snoop")):
        with pytest.raises(ResectError, match=word):
            solve(pts, CAM, robust=True, **kw)
    scrambled = points(xy, rng.permutation(G))  # ids all wrong: no pose fits 4 points
    with pytest.raises(ResectError, match="robust mode"):
        solve(scrambled, CAM, robust=True, seed=0, ransac_threshold="2px")
    with pytest.raises(ResectError, match="at least 4"):
        solve(points(xy[:3], G[:3]), CAM, robust=True)


def test_check_points_are_not_candidates_for_ransac():
    rng = np.random.default_rng(11)
    R, C, xy, G, bad = blundered_scene(rng, "oblique")
    roles = ["check" if k in (bad[-1], 0) else "control" for k in range(20)]
    r = solve(points(xy, G, roles=roles), CAM, robust=True, seed=2)
    named = {w.point for w in r.warnings if w.code == "outlier"}
    assert named == {f"p{k}" for k in bad if roles[k] == "control"}
    assert r.roles[0] == "check" and r.roles[bad[-1]] == "check"


def test_command_line_robust(tmp_path, capsys):
    rng = np.random.default_rng(12)
    R, C, xy, G, bad = blundered_scene(rng, "vertical")
    csv = tmp_path / "gcps.csv"
    write_csv(points(xy, G), csv)
    cam = tmp_path / "camera.json"
    cam.write_text(json.dumps(CAM.to_dict()))
    out = tmp_path / "report.json"
    args = ["solve", str(csv), "--camera", str(cam), "--robust", "--seed", "4",
            "--ransac-threshold", "4px", "--ransac-confidence", "0.9999", "--ransac-iterations", "2000",
            "--format", "json", "-o", str(out)]
    assert main(args) == 0
    report = json.loads(out.read_text())
    assert report["ransac"]["outliers"] == [f"p{k}" for k in bad]
    assert report["ransac"]["seed"] == 4 and report["ransac"]["threshold_mm"] == pytest.approx(4 * PX)
    assert {w["point"] for w in report["warnings"] if w["code"] == "outlier"} == {f"p{k}" for k in bad}
    assert report["n_used"] == 20 - len(bad)
    assert main(args[:-2] + ["--ransac-threshold", "lots"]) == 2
    assert "threshold" in capsys.readouterr().err
