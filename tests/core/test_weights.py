"""A-priori weights (image and ground σ), the χ² variance test, check points, fixed/a-priori elements."""

import json

import numpy as np
import pytest
from resect.core import Camera, ControlPoints, ResectError, parse_csv, solve
from resect.core.cli import main
from resect.core.collinearity import ground_jacobian
from resect.core.control import write_csv
from resect.core.priors import Prior
from resect.core.rotation import angles_from_matrix
from resect.core.synthetic import make_scene

CAM = Camera(focal_length=100.0)


def points(xy, ground, **kw):
    return ControlPoints(ids=[f"p{k}" for k in range(len(xy))], image=xy, ground=ground, **kw)


def test_equal_sigmas_give_the_unweighted_solution():
    rng = np.random.default_rng(1)
    for kind in ("vertical", "oblique", "terrestrial"):
        R, C, xy, G, noisy = make_scene(rng, kind, 9, noise=0.004)
        plain = solve(points(noisy, G), CAM)
        for s in (0.004, 0.0173):
            w = solve(points(noisy, G, image_sigma=np.full((9, 2), s)), CAM)
            assert np.allclose(w.position, plain.position, rtol=0, atol=1e-10)
            assert np.allclose(w.rotation, plain.rotation, rtol=0, atol=1e-13)
            assert w.sigma0 == pytest.approx(plain.sigma0, rel=1e-12)  # σ0 stays in mm
            np.testing.assert_allclose(w.covariance, plain.covariance, rtol=1e-9, atol=1e-18)
            vf = w.extras["variance_factor"]
            assert vf["variance_factor"] == pytest.approx((plain.sigma0 / s) ** 2, rel=1e-12)
            assert vf["source"] == "points"
    # and through the CSV columns
    text = "id,x,y,X,Y,Z,sx,sy\n" + "\n".join(
        f"p{k}," + ",".join(repr(float(v)) for v in (*noisy[k], *G[k])) + ",0.004,0.004"
        for k in range(9))
    w = solve(parse_csv(text), CAM)
    plain = solve(points(noisy, G), CAM)
    assert np.allclose(w.position, plain.position, atol=1e-10)


def test_unequal_sigmas_weight_the_solution():
    """A point given a huge σ carries no weight: the solution is the one without it."""
    rng = np.random.default_rng(2)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 8, noise=0.003)
    noisy = noisy.copy()
    noisy[2] += 0.05
    s = np.full((8, 2), 0.003)
    s[2] = 1e4
    w = solve(points(noisy, G, image_sigma=s), CAM)
    keep = np.arange(8) != 2
    ref = solve(points(noisy[keep], G[keep]), CAM)
    assert np.allclose(w.position, ref.position, atol=1e-6)
    plain = solve(points(noisy, G), CAM)
    assert np.linalg.norm(plain.position - ref.position) > 100 * np.linalg.norm(w.position - ref.position)
    # y of one point ten times less precise than x: its weight matrix says so
    s = np.full((8, 2), 0.003)
    s[5, 1] = 0.03
    w = solve(points(noisy, G, image_sigma=s), CAM)
    W = w.adjustment.weights
    sigma0 = w.extras["weighting"]["sigma0_apriori_mm"]
    assert W[5, 1, 1] == pytest.approx(sigma0**2 / 0.03**2)
    assert W[4, 0, 0] == pytest.approx(sigma0**2 / 0.003**2)


def test_ground_sigma_is_propagated_into_the_image_weights():
    rng = np.random.default_rng(3)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 8, noise=0.003)
    gs = np.tile([0.05, 0.05, 0.10], (8, 1))
    gs[6] = [2.0, 2.0, 5.0]  # a point digitised from a map
    pts = points(noisy, G, image_sigma=np.full((8, 2), 0.003), ground_sigma=gs)
    r = solve(pts, CAM)
    a = r.adjustment
    assert r.extras["weighting"]["ground_sigma_propagated"]
    # the weights at the solution are (Σ_img + J_P Σ_P J_Pᵀ)⁻¹ · σ0², in the solving frame
    origin = G.mean(0)
    Jg = ground_jacobian(a.rotation, a.position, G - origin, 100.0)
    s0 = r.extras["weighting"]["sigma0_apriori_mm"]
    Sg = np.eye(3) * gs[:, None, :] ** 2
    expect = np.linalg.inv(0.003**2 * np.eye(2) + Jg @ Sg @ Jg.transpose(0, 2, 1))
    np.testing.assert_allclose(a.weights, s0**2 * expect, rtol=1e-9)
    assert a.weights[6, 0, 0] < 0.05 * a.weights[0, 0, 0]  # the map point hardly counts
    # zero ground σ is the same as none
    z = solve(points(noisy, G, image_sigma=np.full((8, 2), 0.003), ground_sigma=np.zeros((8, 3))), CAM)
    assert np.allclose(z.position, solve(points(noisy, G), CAM).position, atol=1e-10)


def test_variance_factor_passes_the_chi2_test_at_its_level():
    rng = np.random.default_rng(4)
    passed = []
    for t in range(200):
        R, C, xy, G, noisy = make_scene(rng, ("vertical", "oblique", "terrestrial")[t % 3], 7, noise=0.004)
        r = solve(points(noisy, G, image_sigma=np.full((7, 2), 0.004)), CAM, snoop="off")
        vf = r.extras["variance_factor"]
        assert vf["redundancy"] == 8
        passed.append(vf["passed"])
    assert 0.90 <= np.mean(passed) <= 0.99  # α = 5 %
    # σ stated three times too small: rejected, and said so
    R, C, xy, G, noisy = make_scene(rng, "oblique", 12, noise=0.006)
    r = solve(points(noisy, G, image_sigma=np.full((12, 2), 0.002)), CAM, snoop="off")
    assert not r.extras["variance_factor"]["passed"]
    assert any(w.code == "variance_factor" for w in r.warnings)


def test_check_points_are_not_used_and_report_their_residuals():
    rng = np.random.default_rng(5)
    R, C, xy, G, noisy = make_scene(rng, "vertical", 10, noise=0.003)
    roles = ["control"] * 7 + ["check"] * 3
    a = solve(points(noisy, G, roles=roles), CAM)
    moved_xy, moved_G = noisy.copy(), G.copy()
    moved_xy[8] += 5.0
    moved_G[9] += 100.0
    b = solve(points(moved_xy, moved_G, roles=roles), CAM)
    ref = solve(points(noisy[:7], G[:7]), CAM)
    for r in (a, b):
        assert r.n_used == 7
        assert np.array_equal(r.position, ref.position) and np.array_equal(r.rotation, ref.rotation)
    # their residuals: observed − projected with the solved pose, and the honest accuracy figure
    q = (G[7:] - a.position) @ a.rotation
    np.testing.assert_allclose(a.residuals[7:], noisy[7:] + 100.0 * q[:, :2] / q[:, 2:], atol=1e-12)
    from resect.core.report import to_dict

    rep = to_dict(a)
    assert rep["rms"]["check_mm"] == pytest.approx(np.sqrt(np.mean(np.sum(a.residuals[7:] ** 2, 1))))
    assert [row["use"] for row in rep["residuals"]][7:] == ["check"] * 3
    assert abs(b.residuals[8, 0]) > 4.0  # a moved check point shows, without moving the pose


def test_fixed_and_a_priori_elements():
    rng = np.random.default_rng(6)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 6, noise=0.004)
    pts = points(noisy, G)
    free = solve(pts, CAM, image_sigma=0.004)
    # a known height, held fixed
    fixed = solve(pts, CAM, image_sigma=0.004, prior=Prior.from_mapping({"Zs": C[2]}))
    assert fixed.position[2] == pytest.approx(C[2], abs=1e-9)
    assert fixed.position_std[2] == 0.0 and fixed.adjustment.redundancy == free.adjustment.redundancy + 1
    assert fixed.position_std[0] < free.position_std[0] * 1.0001
    # a GNSS centre with σ: pulled toward it by the weights, more precise than without
    gnss = C + rng.normal(0, 0.05, 3)
    g = solve(pts, CAM, image_sigma=0.004, prior=Prior.from_mapping(
        {"Xs": (gnss[0], 0.05), "Ys": (gnss[1], 0.05), "Zs": (gnss[2], 0.05)}))
    assert g.adjustment.redundancy == free.adjustment.redundancy + 3
    assert np.all(g.position_std < free.position_std) and np.all(g.position_std < 0.05)
    # an enormous σ is no prior at all
    loose = solve(pts, CAM, image_sigma=0.004, prior=Prior.from_mapping({"Xs": (0.0, 1e9)}))
    assert np.allclose(loose.position, free.position, atol=1e-6)
    # a fixed angle stays exact (in its convention) while the rest adjusts
    kappa = angles_from_matrix(free.rotation, "opk")[2] + 0.001
    k = solve(pts, CAM, prior=Prior.from_mapping({"kappa": (np.degrees(kappa), 0.0)}, "opk", "deg"))
    assert angles_from_matrix(k.rotation, "opk")[2] == pytest.approx(kappa, abs=1e-12)
    assert k.angles_std("opk")[2] < 1e-6 * k.angles_std("opk")[0]
    with pytest.raises(ResectError, match="unknown element"):
        Prior.from_mapping({"height": 3.0})
    with pytest.raises(ResectError, match="σ ≥ 0"):
        Prior.from_mapping({"Zs": (3.0, -1.0)})


def test_three_points_and_a_fixed_centre_have_redundancy():
    rng = np.random.default_rng(7)
    R, C, xy, G, noisy = make_scene(rng, "vertical", 3, noise=0.003)
    r = solve(points(noisy, G), CAM, image_sigma=0.003,
              prior=Prior.from_mapping({"Xs": C[0], "Ys": C[1], "Zs": C[2]}))
    assert r.adjustment.redundancy == 3 and np.isfinite(r.sigma0)
    assert np.allclose(r.position, C, atol=1e-9)
    assert np.abs(r.rotation - R).max() < 1e-3


def test_command_line_weights_fix_and_prior(tmp_path):
    rng = np.random.default_rng(8)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 7, noise=0.003)
    csv = tmp_path / "gcps.csv"
    write_csv(points(noisy, G, image_sigma=np.full((7, 2), 0.003),
                     ground_sigma=np.full((7, 3), 0.02), roles=["control"] * 6 + ["check"]), csv)
    out = tmp_path / "r.json"
    base = ["solve", str(csv), "--focal-length", "100", "--format", "json", "-o", str(out)]
    assert main(base + ["--fix", f"Zs={float(C[2])!r}", "--prior", f"Xs={float(C[0])!r},0.1"]) == 0
    rep = json.loads(out.read_text())
    assert rep["position"][2] == pytest.approx(C[2], abs=1e-9)
    assert rep["position_std"][2] == 0.0
    assert rep["weighting"]["source"] == "points" and rep["weighting"]["ground_sigma_propagated"]
    assert rep["variance_factor"]["redundancy"] == 2 * 6 - 6 + 1 + 1
    assert rep["n_used"] == 6 and rep["rms"]["check_mm"] is not None
    assert main(base + ["--image-sigma", "0.002", "--snoop", "off"]) == 0
    assert "snooping" not in json.loads(out.read_text())
    assert main(base + ["--fix", "Zs"]) == 2
    assert main(base + ["--prior", "Zs=1,2,3"]) == 2


def test_which_test_runs_depends_on_whether_the_image_sigma_is_given():
    """A given image σ (the points' sx, sy, or image_sigma) is tested against: Baarda's w-test and
    the χ² variance test.  Without one (ground σ alone gives none) the τ-test uses σ̂0 and the
    variance factor is not tested."""
    rng = np.random.default_rng(9)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 8, noise=0.003)
    cases = {
        "points": points(noisy, G, image_sigma=np.full((8, 2), 0.003)),
        "option": points(noisy, G),
        "default": points(noisy, G, ground_sigma=np.full((8, 3), 0.02)),
    }
    for source, pts in cases.items():
        r = solve(pts, CAM, image_sigma=0.003 if source == "option" else None)
        wt, sn = r.extras["weighting"], r.extras["snooping"]
        assert wt["source"] == source and wt["given"] is (source != "default")
        if source == "default":
            assert sn["statistic"] == "tau" and sn["sigma_mm"] == pytest.approx(r.sigma0)
            assert "variance_factor" not in r.extras
        else:
            assert sn["statistic"] == "w" and sn["sigma_mm"] == 0.003 and sn["sigma_apriori_mm"] == 0.003
            assert r.extras["variance_factor"]["source"] == source
