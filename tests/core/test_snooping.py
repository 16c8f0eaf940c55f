"""Data snooping: Baarda's w-test with redundancy numbers, the χ² global test, leave-one-out."""

from pathlib import Path

import numpy as np
import pytest
from resect.core import Camera, ControlPoints, read_csv, solve
from resect.core.collinearity import adjust, jacobian
from resect.core.snooping import (
    chi2_cdf,
    chi2_ppf,
    critical_value,
    leave_one_out,
    noncentrality,
    w_tests,
)
from resect.core.synthetic import make_scene

EXAMPLES = Path(__file__).resolve().parents[2] / "resources" / "examples"
CAM = Camera(focal_length=100.0)


def points(xy, ground, **kw):
    return ControlPoints(ids=[f"p{k}" for k in range(len(xy))], image=xy, ground=ground, **kw)


def codes(result, code):
    return [w for w in result.warnings if w.code == code]


def textbook(name):
    folder = EXAMPLES / name
    return read_csv(folder / "gcps.csv"), Camera.from_json(folder / "camera.json")


def test_distribution_quantiles():
    assert critical_value(0.001) == pytest.approx(3.2905, abs=1e-4)
    assert critical_value(0.05) == pytest.approx(1.95996, abs=1e-5)
    assert noncentrality(0.001, 0.80) == pytest.approx(4.13, abs=0.005)
    # χ² quantiles from the tables
    assert chi2_ppf(0.95, 1) == pytest.approx(3.8415, abs=1e-4)
    assert chi2_ppf(0.975, 2) == pytest.approx(7.3778, abs=1e-4)
    assert chi2_ppf(0.025, 10) == pytest.approx(3.2470, abs=1e-4)
    assert chi2_ppf(0.99, 30) == pytest.approx(50.8922, abs=1e-3)
    assert chi2_cdf(chi2_ppf(0.3, 7), 7) == pytest.approx(0.3, abs=1e-12)


def _scene(rng, n=10, kind="oblique", noise=0.004):
    R, C, xy, G, noisy = make_scene(rng, kind, n, noise=noise)
    return R, C, xy, G - G.mean(0), noisy


def test_redundancy_numbers_sum_to_the_redundancy_and_lie_in_0_1():
    rng = np.random.default_rng(1)
    for kind in ("vertical", "oblique", "terrestrial"):
        R, C, xy, G, noisy = make_scene(rng, kind, 9, noise=0.003)
        a = adjust(noisy, G, 100.0, R, C)
        s = w_tests(a, [str(k) for k in range(9)], 0.003)
        assert s.redundancy.sum() == pytest.approx(2 * 9 - 6, abs=1e-9)
        assert np.all((s.redundancy > -1e-12) & (s.redundancy < 1 + 1e-12))


def test_w_is_the_drop_in_cost_when_the_observation_is_left_out():
    """Baarda: w_i²·σ0² = vᵀPv − (vᵀPv without observation i) — checked by an independent
    adjustment that gives the observation zero weight (small noise: the model is linear here)."""
    rng = np.random.default_rng(2)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 8, noise=0.004)
    noisy[3, 0] += 0.05  # a moderate blunder so that the drop is large
    sigma = 0.004
    a = adjust(noisy, G, 100.0, R, C)
    s = w_tests(a, [str(k) for k in range(8)], sigma)
    for i, j in [(3, 0), (5, 1), (0, 0)]:
        W = np.tile(np.eye(2), (8, 1, 1))
        W[i, j, j] = 0.0
        b = adjust(noisy, G, 100.0, a.rotation, a.position, weights=W)
        assert s.w[i, j] ** 2 * sigma**2 == pytest.approx(a.cost - b.cost, rel=2e-3)
    assert s.suspect == "3" and s.largest[:2] == (3, 0)


def test_misprinted_table_names_point_1():
    """The seed paper's Table 1 as printed (x1 = −85.15 instead of −86.15).

    What is detectable with n = 4 (redundancy 2): the w-test with a-priori σ0 = 10 µm names
    point 1 — narrowly, since x1 has a redundancy number of only 0.02 and x2's w is correlated
    with it (ρ ≈ 0.94).  The χ² test rejects the set.  Leave-one-out cannot tell the points
    apart by a normalised test (with 3 points left every one fits exactly), but its residual of
    point 1 moves by exactly the misprint.  The corrected table raises none of it.
    """
    good = solve(*textbook("textbook"))
    pts_bad, cam = textbook("textbook-misprint")
    bad = solve(pts_bad, cam)
    assert not codes(good, "blunder") and not codes(good, "variance_factor")
    blunder = codes(bad, "blunder")
    assert len(blunder) == 1 and blunder[0].point == "1"
    assert "x coordinate" in blunder[0].message
    sn = bad.extras["snooping"]
    assert sn["suspect"] == "1" and sn["critical_value"] == pytest.approx(3.29, abs=0.01)
    w = {p["id"]: (abs(p["wx"]), abs(p["wy"])) for p in sn["points"]}
    second = max(max(v) for k, v in w.items() if k != "1")
    assert 1.0 < w["1"][0] / second < 1.2  # named, but the margin is thin at r = 2
    red = sn["points"][0]["rx"]
    assert 0.0 < red < 0.05
    assert not bad.extras["variance_factor"]["passed"]
    assert codes(bad, "variance_factor")
    loo_good = {p["id"]: p for p in good.extras["leave_one_out"]}
    loo_bad = {p["id"]: p for p in bad.extras["leave_one_out"]}
    assert loo_bad["1"]["vx"] - loo_good["1"]["vx"] == pytest.approx(1.00, abs=1e-6)
    # and normalised, every left-out point tells the same story at r = 2 (nothing to localise)
    obs = pts_bad.photo(cam)
    G = pts_bad.ground - pts_bad.ground.mean(0)
    full = adjust(obs, G, cam.focal_length, bad.rotation, bad.position - pts_bad.ground.mean(0))
    stats = []
    for k in range(4):
        keep = np.arange(4) != k
        a3 = adjust(obs[keep], G[keep], cam.focal_length, full.rotation, full.position)
        e = np.array([loo_bad[str(k + 1)]["vx"], loo_bad[str(k + 1)]["vy"]])
        Jk = jacobian(a3.rotation, a3.position, G[k:k + 1], cam.focal_length)[0]
        Qe = np.eye(2) + Jk @ a3.cofactor @ Jk.T
        stats.append(e @ np.linalg.solve(Qe, e))
    assert np.allclose(stats, full.cost, rtol=0.15)  # equal in the linear model; ~10 % nonlinearity


def test_iterate_does_not_remove_below_four_points():
    pts, cam = textbook("textbook-misprint")
    r = solve(pts, cam, snoop="iterate")
    assert r.n_used == 4 and not codes(r, "blunder_removed")
    note = codes(r, "blunder")[0]
    assert note.point == "1" and "not removed" in note.message


@pytest.mark.parametrize("kind", ["vertical", "oblique", "terrestrial"])
def test_snoop_iterate_removes_the_blunder_and_resolves(kind):
    rng = np.random.default_rng(10 + len(kind))
    R, C, xy, G, noisy = make_scene(rng, kind, 12, noise=0.003)
    noisy = noisy.copy()
    noisy[7] += [0.04, -0.03]  # 50 µm: ~17 σ
    pts = points(noisy, G)
    flag = solve(pts, CAM, image_sigma=0.003)
    assert [w.point for w in codes(flag, "blunder")] == ["p7"]
    it = solve(pts, CAM, image_sigma=0.003, snoop="iterate")
    assert [w.point for w in codes(it, "blunder_removed")] == ["p7"]
    assert not codes(it, "blunder")
    assert it.roles[7] == "unused" and it.n_used == 11
    assert it.extras["snooping"]["removed"] == ["p7"]
    # the same as solving without the point in the first place
    keep = np.arange(12) != 7
    ref = solve(points(noisy[keep], G[keep]), CAM, image_sigma=0.003)
    assert np.allclose(it.position, ref.position, atol=1e-9 * np.linalg.norm(C))
    assert np.allclose(it.rotation, ref.rotation, atol=1e-12)
    # the removed point's residual is its prediction from the others: the blunder shows whole
    assert np.allclose(it.residuals[7], [0.04, -0.03], atol=0.015)
    off = solve(pts, CAM, image_sigma=0.003, snoop="off")
    assert "snooping" not in off.extras and not codes(off, "blunder")


def test_a_height_from_another_datum_is_named():
    rng = np.random.default_rng(4)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 10, noise=0.003)
    G = G.copy()
    G[4, 2] += 45.0  # a geoid/ellipsoid mix-up on one point
    r = solve(points(noisy, G), CAM, image_sigma=0.003)
    assert [w.point for w in codes(r, "blunder")] == ["p4"]
    assert [w.point for w in codes(solve(points(noisy, G), CAM, image_sigma=0.003, snoop="iterate"),
                                   "blunder_removed")] == ["p4"]


def test_clean_data_raises_no_blunder():
    rng = np.random.default_rng(5)
    false_alarms = 0
    for t in range(40):
        R, C, xy, G, noisy = make_scene(rng, ("vertical", "oblique", "terrestrial")[t % 3], 10,
                                        noise=0.003)
        r = solve(points(noisy, G), CAM, image_sigma=0.003)
        false_alarms += bool(codes(r, "blunder"))
    # α0 = 0.1 % per coordinate, 20 coordinates: about 2 % of the sets
    assert false_alarms <= 3


def test_leave_one_out_matches_independent_adjustments():
    rng = np.random.default_rng(6)
    R, C, xy, G, noisy = make_scene(rng, "vertical", 5, noise=0.003)
    r = solve(points(noisy, G), CAM)
    loo = {p["id"]: p for p in r.extras["leave_one_out"]}
    assert set(loo) == {f"p{k}" for k in range(5)}
    for k in range(5):
        keep = np.arange(5) != k
        other = solve(points(noisy[keep], G[keep]), CAM)
        q = (G[k] - other.position) @ other.rotation
        predicted = -100.0 * q[:2] / q[2]
        assert [loo[f"p{k}"]["vx"], loo[f"p{k}"]["vy"]] == pytest.approx(noisy[k] - predicted, abs=1e-9)
        assert loo[f"p{k}"]["sigma0_without"] == pytest.approx(other.sigma0, rel=1e-6)


def test_leave_one_out_function_with_three_left():
    rng = np.random.default_rng(7)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 4, noise=0.002)
    a = adjust(noisy, G, 100.0, R, C)
    loo = leave_one_out(noisy, G, 100.0, a, ["a", "b", "c", "d"])
    assert np.all(loo.converged) and np.all(np.isnan(loo.sigma0_without))
    assert np.all(np.abs(loo.residuals) < 0.1)  # noise-level predictions, no wrong P3P root


def test_text_sections_of_the_checks():
    from resect.core.report import to_dict
    from resect.core.snooping import format_checks

    pts, cam = textbook("textbook-misprint")
    text = "\n".join(format_checks(to_dict(solve(pts, cam))))
    assert "Data snooping" in text and "suspect: 1" in text and "REJECTED" in text
    assert "Leave-one-out" in text and "1.09979" in text
    rng = np.random.default_rng(13)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 12, noise=0.003)
    noisy = noisy.copy()
    noisy[3] += 0.5
    r = solve(points(noisy, G), CAM, robust=True, seed=1, image_sigma=0.003)
    text = "\n".join(format_checks(to_dict(r)))
    assert "outliers: p3" in text and "DLT (interior orientation free): f = " in text
    assert "Leave-one-out" not in text  # 11 points: redundancy enough, not reported
