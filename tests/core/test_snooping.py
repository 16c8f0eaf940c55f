"""Data snooping: Baarda's w-test (σ given) and Pope's τ-test (σ̂0), redundancy numbers, one
suspect among the points above the critical value, the χ² global test, leave-one-out."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from resect.core import Camera, ControlPoints, read_csv, solve
from resect.core.cli import main
from resect.core.collinearity import adjust, jacobian
from resect.core.report import to_dict, to_text
from resect.core.snooping import (
    chi2_cdf,
    chi2_ppf,
    critical_value,
    leave_one_out,
    noncentrality,
    tau_critical_value,
    tau_noncentrality,
    tau_power,
    tau_statistics,
    tau_tests,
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

    What is detectable with n = 4 (redundancy 2): the w-test with a given σ0 = 10 µm names
    point 1 — narrowly, since x1 has a redundancy number of only 0.02 and x2's w is correlated
    with it (ρ ≈ 0.94).  The χ² test rejects the set.  Leave-one-out cannot tell the points
    apart by a normalised test (with 3 points left every one fits exactly), but its residual of
    point 1 moves by exactly the misprint.  The corrected table raises none of it.
    """
    good = solve(*textbook("textbook"), image_sigma=0.01)
    pts_bad, cam = textbook("textbook-misprint")
    bad = solve(pts_bad, cam, image_sigma=0.01)
    assert not codes(good, "blunder") and not codes(good, "variance_factor")
    blunder = codes(bad, "blunder")
    assert len(blunder) == 1 and blunder[0].point == "1"
    assert "x coordinate" in blunder[0].message
    sn = bad.extras["snooping"]
    assert sn["suspect"] == "1" and sn["critical_value"] == pytest.approx(3.29, abs=0.01)
    assert sn["test"] == "Baarda w-test" and sn["sigma_mm"] == 0.01
    # one suspect; the points above the critical value because of it are marked as such
    assert [p["flag"] for p in sn["points"]] == ["suspect", "affected", "affected", "affected"]
    assert "points 2, 3, 4 are above the critical value too, only because" in blunder[0].message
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
    r = solve(pts, cam, snoop="iterate", image_sigma=0.01)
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
    from resect.core.snooping import format_checks

    pts, cam = textbook("textbook-misprint")
    text = "\n".join(format_checks(to_dict(solve(pts, cam, image_sigma=0.01))))
    assert "Data snooping (Baarda's w-test against the a-priori σ0 = 0.01 mm" in text
    assert "suspect: 1; above the critical value only because of it: 2, 3, 4" in text
    assert "rejected — σ̂0 is above the a-priori σ0: gross errors" in text and "REJECTED" not in text
    assert "Leave-one-out" in text and "1.09979" in text
    rng = np.random.default_rng(13)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 12, noise=0.003)
    noisy = noisy.copy()
    noisy[3] += 0.5
    r = solve(points(noisy, G), CAM, robust=True, seed=1, image_sigma=0.003)
    text = "\n".join(format_checks(to_dict(r)))
    assert "outliers: p3" in text and "DLT (interior orientation free): f = " in text
    assert "Leave-one-out" not in text  # 11 points: redundancy enough, not reported


# ------------------------------------------------------------------ the τ-test per point
def test_tau_critical_values():
    """P(τ > c) = (1 − c²/r)^((r − 2)/2): τ²/r is Beta(1, (r − 2)/2); √χ²(2; 99.9 %) as r → ∞."""
    for r in (3, 4, 10, 14, 34, 500):
        c = tau_critical_value(r)
        assert (1 - c * c / r) ** ((r - 2) / 2) == pytest.approx(0.001, rel=1e-12)
        assert c < math.sqrt(r)
    assert tau_critical_value(10) == pytest.approx(2.867354, abs=1e-6)
    assert tau_critical_value(10**7) == pytest.approx(math.sqrt(chi2_ppf(0.999, 2)), abs=1e-5)
    assert math.isnan(tau_critical_value(2)) and math.isnan(tau_noncentrality(2))
    values = [tau_critical_value(r) for r in range(3, 80)]
    assert np.all(np.diff(values) > 0) and values[-1] < math.sqrt(chi2_ppf(0.999, 2))
    # the distribution itself, by Monte Carlo: χ²(2) over χ²(2) + χ²(r − 2)
    rng = np.random.default_rng(9)
    T, D = rng.chisquare(2, 1_000_000), rng.chisquare(8, 1_000_000)
    assert np.mean(10 * T / (T + D) > tau_critical_value(10) ** 2) == pytest.approx(0.001, abs=0.0001)


def test_tau_noncentrality_is_the_power_of_the_test():
    # large r: a known σ's χ²(2) test (λ0 from the non-central χ²(2) tables: 4.43²)
    assert tau_noncentrality(10**6) == pytest.approx(4.4326, abs=2e-3)
    assert tau_noncentrality(10) == pytest.approx(7.3275, abs=1e-3)
    assert tau_power(0.0, 10) == pytest.approx(0.001, rel=1e-12)  # no bias: the false-alarm rate
    # Monte Carlo of the non-central statistic: a bias of δ0 in one coordinate is found 80 % of the time
    rng = np.random.default_rng(11)
    for r in (4, 9, 30):
        d0, c = tau_noncentrality(r), tau_critical_value(r)
        T = (rng.standard_normal(400_000) + d0) ** 2 + rng.standard_normal(400_000) ** 2
        D = rng.chisquare(r - 2, 400_000)
        assert np.mean(r * T / (T + D) > c * c) == pytest.approx(0.80, abs=0.004)
    assert tau_noncentrality(4) > tau_noncentrality(9) > tau_noncentrality(30) > noncentrality()
    assert tau_noncentrality(3) == math.inf  # beyond 100 σ: not localisable at r = 3


def _linear_residuals(rng, A, W, draws):
    """Residuals of the linearised adjustment for ``draws`` noise vectors with covariance W⁻¹."""
    n = len(W)
    P = np.zeros((2 * n, 2 * n))
    for k in range(n):
        P[2 * k:2 * k + 2, 2 * k:2 * k + 2] = W[k]
    Q = np.linalg.inv(A.T @ P @ A)
    L = np.linalg.cholesky(np.linalg.inv(P))
    e = rng.standard_normal((draws, 2 * n)) @ L.T
    v = e - e @ (A @ Q @ A.T @ P).T  # (I − A Q Aᵀ P) e
    return v.reshape(draws, n, 2), Q


@pytest.mark.parametrize("n", [5, 8, 20])
def test_tau_false_alarm_rate_on_clean_data(n):
    """At α0 = 0.1 % per point the τ-test rejects about 0.1 % of the points of clean data (within
    a factor of 2; 300 000 points per n, so the count itself is known to ±6 %).  The residuals are
    the linearised adjustment's, (I − A·Q_xx·AᵀP)·e, of three geometries, one with unequal and
    correlated weights; the statistics and the critical value are the module's."""
    rng = np.random.default_rng(100 + n)
    tested = rejected = 0
    draws = 100_000 // n + 1
    r = 2 * n - 6
    for kind in ("vertical", "oblique", "terrestrial"):
        R, C, xy, G, _ = make_scene(rng, kind, n)
        A = jacobian(R, C, G, 100.0).reshape(-1, 6)
        W = np.tile(np.eye(2), (n, 1, 1))
        if kind == "oblique":  # unequal, correlated weights: the P-weighted statistic
            s = rng.uniform(0.5, 2.0, (n, 2))
            rho = rng.uniform(-0.5, 0.5, n)
            cov = np.empty((n, 2, 2))
            cov[:, 0, 0], cov[:, 1, 1] = s[:, 0] ** 2, s[:, 1] ** 2
            cov[:, 0, 1] = cov[:, 1, 0] = rho * s[:, 0] * s[:, 1]
            W = np.linalg.inv(cov)
        v, Q = _linear_residuals(rng, A, W, draws)
        per_coordinate, tau = tau_statistics(A, W, Q, 0.003 * v, r)
        assert np.all(tau <= math.sqrt(r) + 1e-9) and np.all(np.abs(per_coordinate) <= tau[..., None] + 1e-9)
        tested += tau.size
        rejected += int(np.sum(tau > tau_critical_value(r)))
    rate = rejected / tested
    assert 0.0005 < rate < 0.002, rate


def test_tau_of_a_solve_is_w_rescaled_by_the_posterior_sigma():
    rng = np.random.default_rng(21)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 9, noise=0.004)
    r = solve(points(noisy, G), CAM)
    s = r.extras["snooping"]
    assert s["test"] == "tau-test per point" and s["statistic"] == "tau" and s["tested"] == "point"
    assert s["sigma_source"] == "a posteriori" and s["sigma_apriori_mm"] is None
    assert s["sigma_mm"] == pytest.approx(r.sigma0, rel=1e-12)
    assert s["redundancy"] == 12 and s["critical_value"] == pytest.approx(tau_critical_value(12))
    a = r.adjustment
    w = w_tests(a, list(r.ids), 0.004)
    tau = np.array([[p["wx"], p["wy"]] for p in s["points"]])
    np.testing.assert_allclose(tau, w.w * 0.004 / r.sigma0, rtol=1e-10)  # Pope's τ per coordinate
    # the point's τ² is r × (the drop in vᵀPv when the point is left free) / vᵀPv: an independent
    # adjustment without the point gives the drop (small noise: the model is linear here)
    for k in (0, 4):
        keep = np.arange(9) != k
        b = adjust(noisy[keep], G[keep] - G.mean(0), 100.0, a.rotation, a.position)
        drop = a.cost - b.cost
        assert s["points"][k]["tau"] ** 2 == pytest.approx(12 * drop / a.cost, rel=2e-3)
    assert "variance_factor" not in r.extras  # no σ given: nothing to test σ̂0 against


# -------------------------------------------------------------- thresholds and the MDB pinned
def _design(a):
    """A, P, Q_vv of an adjustment as full matrices (rows x1, y1, x2, …), computed here."""
    n = len(a.residuals)
    A = np.asarray(a.jacobian)
    P = np.zeros((2 * n, 2 * n))
    for k in range(n):
        P[2 * k:2 * k + 2, 2 * k:2 * k + 2] = a.weights[k]
    Qvv = np.linalg.inv(P) - A @ np.linalg.inv(A.T @ P @ A) @ A.T
    return A, P, Qvv


@pytest.mark.parametrize("target, flagged", [(4.0, True), (3.0, False)])
def test_w_at_4_is_flagged_and_at_3_is_not(target, flagged):
    """The suspect threshold is the critical value 3.29 itself: a blunder that makes |w| ≈ 4
    is named, one at |w| ≈ 3 is not (noise-free scene: w = ∇·√(PQ_vvP)_ii/σ0 exactly)."""
    rng = np.random.default_rng(31)
    R, C, xy, G, _ = make_scene(rng, "oblique", 10)
    sigma = 0.003
    exact = adjust(xy, G, 100.0, R, C)
    _, P, Qvv = _design(exact)
    k = 2 * 6  # x of point 6
    obs = xy.copy()
    obs[6, 0] += target * sigma / math.sqrt((P @ Qvv @ P)[k, k])
    r = solve(points(obs, G), CAM, image_sigma=sigma)
    s = r.extras["snooping"]
    assert abs(s["points"][6]["wx"]) == pytest.approx(target, abs=0.02)
    assert (s["suspect"] == "p6") is flagged and (s["suspect"] is None) is not flagged
    assert [w.point for w in codes(r, "blunder")] == (["p6"] if flagged else [])


def test_minimal_detectable_bias_has_its_power_term():
    """∇_i = δ0·σ0/√(PQ_vvP)_ii with δ0 = 3.2905 + 0.8416 (α0 = 0.1 % two-sided, power 80 %),
    checked against Q_vv built here from full matrices; unequal weights."""
    rng = np.random.default_rng(32)
    R, C, xy, G, noisy = make_scene(rng, "terrestrial", 9, noise=0.003)
    W = np.tile(np.eye(2), (9, 1, 1)) * rng.uniform(0.3, 3.0, (9, 1, 1))
    a = adjust(noisy, G, 100.0, R, C, weights=W)
    _, P, Qvv = _design(a)
    root = np.sqrt(np.diag(P @ Qvv @ P)).reshape(9, 2)
    s = w_tests(a, [str(k) for k in range(9)], 0.003)
    np.testing.assert_allclose(s.mdb, (3.2905267 + 0.8416212) * 0.003 / root, rtol=1e-6)
    # and the τ-test's, with σ̂0 and its own δ0 for r = 12
    t = tau_tests(a, [str(k) for k in range(9)])
    np.testing.assert_allclose(t.mdb, tau_noncentrality(12) * a.sigma0 / root, rtol=1e-9)
    assert 6.0 < tau_noncentrality(12) < 7.0  # more than the w-test's 4.13: σ is estimated


# ------------------------------------------------------------------ one suspect, the others
def test_one_flag_not_six():
    """One mis-click among 8 points pushes most coordinates above the critical value; only the
    largest is the suspect, the others are marked affected, in the JSON, the text and the note."""
    rng = np.random.default_rng(41)
    R, C, xy, G, noisy = make_scene(rng, "vertical", 8, noise=0.003)
    noisy = noisy.copy()
    noisy[3] += [0.2, 0.0]  # 40 px of 5 µm
    r = solve(points(noisy, G), CAM, image_sigma=0.003)
    s = r.extras["snooping"]
    flags = [p["flag"] for p in s["points"]]
    above = [max(abs(p["wx"]), abs(p["wy"])) > s["critical_value"] for p in s["points"]]
    assert sum(above) >= 4  # the blunder spreads
    assert flags.count("suspect") == 1 and flags[3] == "suspect"
    assert [f == "affected" for f in flags] == [a and k != 3 for k, a in enumerate(above)]
    assert s["affected"] == [f"p{k}" for k, f in enumerate(flags) if f == "affected"]
    notes = codes(r, "blunder")
    assert len(notes) == 1 and notes[0].point == "p3"
    assert all(pid in notes[0].message for pid in s["affected"]) and "not flagged" in notes[0].message
    d = to_dict(r)
    assert [row["flag"] for row in d["residuals"]] == flags
    text = to_text(r)
    assert sum(line.rstrip().endswith("suspect") for line in text.splitlines()) == 2  # both tables
    assert f"suspect: p3; above the critical value only because of it: {', '.join(s['affected'])}" in text
    # iterate: removed, solved again; the round says what was above the value because of it
    it = solve(points(noisy, G), CAM, image_sigma=0.003, snoop="iterate")
    si = it.extras["snooping"]
    assert si["removed"] == ["p3"] and si["suspect"] is None
    assert [x["suspect"] for x in si["rounds"]] == ["p3"] and si["rounds"][0]["affected"] == s["affected"]
    assert [row["flag"] for row in to_dict(it)["residuals"]] == [None] * 3 + ["removed"] + [None] * 4
    assert "removed in round 1: p3 (|w| = " in to_text(it)


def _write_scene(tmp_path, noisy, G, pixel=None, name="gcps.csv"):
    path = tmp_path / name
    rows = ["id,col,row,X,Y,Z" if pixel else "id,x,y,X,Y,Z"]
    for k in range(len(G)):
        x, y = noisy[k]
        if pixel:
            x, y = x / pixel + 8000, 8000 - y / pixel
        rows.append(",".join([f"p{k}", repr(float(x)), repr(float(y)), *map(repr, map(float, G[k]))]))
    path.write_text("\n".join(rows) + "\n")
    return str(path)


@pytest.mark.parametrize("n, kind, blunder", [(8, "vertical", 1), (12, "oblique", 5),
                                              (20, "terrestrial", 13)])
def test_one_gross_error_is_exactly_the_suspect_without_a_given_sigma(tmp_path, n, kind, blunder):
    """No σ given: the τ-test names exactly the blundered point, in the JSON and the text;
    with pixel input the residual table and the warning give pixels beside mm."""
    rng = np.random.default_rng(50 + n)
    R, C, xy, G, noisy = make_scene(rng, kind, n, noise=0.005)
    noisy = noisy.copy()
    noisy[blunder] += [0.1, -0.1]  # 20 px each way
    cam = tmp_path / "cam.json"
    cam.write_text(json.dumps({"focal_length": 100.0, "pixel_size": [0.005, 0.005],
                               "width": 16000, "height": 16000}))
    csv = _write_scene(tmp_path, noisy, G, pixel=0.005)
    out = tmp_path / "r.json"
    assert main(["solve", csv, "--camera", str(cam), "--format", "json", "-o", str(out)]) == 0
    d = json.loads(out.read_text())
    s = d["snooping"]
    pid = f"p{blunder}"
    assert s["test"] == "tau-test per point" and s["sigma_mm"] == pytest.approx(d["sigma0"], rel=1e-12)
    assert s["suspect"] == pid
    assert [p["id"] for p in s["points"] if p["flag"] == "suspect"] == [pid]
    assert [w["point"] for w in d["warnings"] if w["code"] == "blunder"] == [pid]
    note = next(w["message"] for w in d["warnings"] if w["code"] == "blunder")
    assert "the τ-test per point with the a-posteriori σ̂0" in note and " px)" in note
    assert "variance_factor" not in d
    txt = tmp_path / "r.txt"
    assert main(["solve", csv, "--camera", str(cam), "-o", str(txt)]) == 0
    text = txt.read_text()
    assert f"suspect: {pid}" in text and "τ-test per point with the a-posteriori σ̂0 = " in text
    assert "vx px" in text and "|v| px" in text
    row = next(line for line in text.splitlines() if line.startswith(f"  {pid} ") and "control" in line)
    res = next(x for x in d["residuals"] if x["id"] == pid)
    assert f"{res['vx_px']:.3f}" in row and f"{res['v_px']:.3f}" in row and row.endswith("suspect")
    assert res["vx_px"] == pytest.approx(res["vx"] / 0.005) and res["flag"] == "suspect"


def test_the_textbook_without_a_sigma_names_the_tau_test_and_raises_nothing():
    """r = 2: without a given σ a gross error cannot be localised (leaving any point free absorbs
    all of vᵀPv); nothing is flagged, and the report says which test ran with which σ, and why
    it cannot decide here."""
    pts, cam = textbook("textbook")
    for name in ("textbook", "textbook-misprint"):
        r = solve(*textbook(name))
        assert not codes(r, "blunder") and not codes(r, "variance_factor")
        s = to_dict(r)["snooping"]
        assert s["test"] == "tau-test per point" and s["sigma_mm"] == pytest.approx(r.sigma0)
        assert s["suspect"] is None and all(p["flag"] is None for p in s["points"])
        assert s["critical_value"] is None and all(p["tau"] is None for p in s["points"])
        # Pope's τ per coordinate is still shown: |τ| ≤ √r
        assert all(abs(p["wx"]) <= math.sqrt(2) + 1e-12 for p in s["points"])
        text = to_text(r)
        head = f"τ-test per point with the a-posteriori σ̂0 = {r.sigma0:.4g} mm, no image σ given; r = 2"
        assert head in text
        assert "r = 2: no test — a gross error cannot be localised from the residuals alone" in text
        assert "Variance factor: not tested — no image σ was given" in text
    # the source's own σ: Baarda's w-test, and the variance factor tested and passed
    r = solve(pts, cam, image_sigma=0.015)
    assert r.extras["snooping"]["test"] == "Baarda w-test" and r.extras["variance_factor"]["passed"]
    assert not codes(r, "blunder") and not codes(r, "variance_factor")
    # a pessimistic σ: σ̂0 below it is explained, not a bare rejection
    r = solve(pts, cam, image_sigma=0.1)
    assert r.extras["variance_factor"]["verdict"] == "low"
    note = codes(r, "variance_factor")[0].message
    assert "below the interval" in note and "pessimistic" in note
    text = to_text(r)
    assert "rejected — σ̂0 is below the a-priori σ0: the given σ are pessimistic" in text
    assert "REJECTED" not in text


def test_tau_iterate_removes_the_blunder():
    rng = np.random.default_rng(61)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 14, noise=0.003)
    noisy = noisy.copy()
    noisy[9] += [-0.06, 0.05]
    it = solve(points(noisy, G), CAM, snoop="iterate")
    assert [w.point for w in codes(it, "blunder_removed")] == ["p9"]
    assert "(τ = " in codes(it, "blunder_removed")[0].message
    assert it.extras["snooping"]["removed"] == ["p9"] and not codes(it, "blunder")
    assert it.extras["snooping"]["redundancy"] == 2 * 13 - 6


def test_an_uncontrolled_coordinate_is_not_the_suspect():
    """NaN (redundancy number ~0: no test) never counts as a large statistic."""
    from resect.core.snooping import Snooping

    w = np.array([[np.nan, 1.0], [np.nan, np.nan], [-5.0, 2.0], [0.5, -3.5]])
    s = Snooping(("a", "b", "c", "d"), w, np.ones((4, 2)), np.ones((4, 2)), 3.29, 0.001, 0.01)
    assert s.largest == (2, 0, -5.0) and s.suspect == "c"
    assert s.flags == (None, None, "suspect", "affected") and s.n_rejected == 2
    quiet = Snooping(("a", "b"), np.array([[np.nan, 1.0], [np.nan, np.nan]]), np.ones((2, 2)),
                     np.ones((2, 2)), 3.29, 0.001, 0.01)
    assert quiet.suspect is None and quiet.flags == (None, None)
