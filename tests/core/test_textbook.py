"""The seed paper's example (the classic textbook resection): adjustment and pyramid tables."""

from pathlib import Path

import numpy as np
import pytest
from resect.core import Camera, ControlPoints, read_csv, solve
from resect.core.report import to_dict, to_text
from resect.core.rotation import angles_from_matrix, matrix_from_angles

EXAMPLES = Path(__file__).resolve().parents[2] / "resources" / "examples"


@pytest.fixture(scope="module")
def textbook():
    folder = EXAMPLES / "textbook"
    return read_csv(folder / "gcps.csv"), Camera.from_json(folder / "camera.json")


def test_collinearity_matches_the_textbook(textbook):
    r = solve(*textbook, method="collinearity")
    np.testing.assert_allclose(r.position, [39795.45, 27476.46, 7572.69], atol=0.01)
    np.testing.assert_allclose(r.angles("pok", "rad"), [-0.003987, 0.002114, -0.067578], atol=2e-6)
    assert r.sigma0 == pytest.approx(0.0073, abs=0.00005)
    assert r.converged and r.method == "collinearity"
    # the matrix is a proper rotation and the residuals are observed − computed
    assert np.linalg.det(r.rotation) == pytest.approx(1.0, abs=1e-12)
    assert r.residuals.shape == (4, 2)


def test_pyramid_matches_tables_2_and_3(textbook):
    r = solve(*textbook, method="pyramid")
    p = r.pyramid
    assert p.start == "paper"
    # Table 3: the centre within 0.6 m; Table 2: the distances within 0.5 m (as the README says)
    np.testing.assert_allclose(r.position, [39795.05, 27477.37, 7573.03], atol=0.6)
    np.testing.assert_allclose(p.distances, [6637.39, 8144.24, 7411.61, 5817.74], atol=0.5)
    # Table 3's centre corrections, iterations 2 to 4, to about the printed digits
    hist = np.array(p.centre_history)
    np.testing.assert_allclose(hist[1], [-4.977, -43.940, -167.007], atol=0.005)
    np.testing.assert_allclose(hist[2], [-0.077, -0.657, -2.498], atol=0.001)
    np.testing.assert_allclose(hist[3], [-0.162e-4, -1.476e-4, -5.597e-4], atol=0.01e-4)
    # the attitude from the direction cosines is close to the adjustment's
    adj = solve(*textbook)
    assert np.abs(r.angles("pok") - adj.angles("pok")).max() < 2e-4


def test_auto_reports_both_and_their_difference(textbook):
    r = solve(*textbook)
    d = to_dict(r)
    assert d["method"] == "collinearity" and d["pyramid"] is not None
    diff = np.array(d["pyramid"]["difference"])
    np.testing.assert_allclose(diff, np.array(d["pyramid"]["position"]) - np.array(d["position"]))
    assert np.linalg.norm(diff) < 1.0
    assert len(d["pyramid"]["history"]["centre"]) >= 4
    assert solve(*textbook, method="collinearity").pyramid is None


def test_misprinted_table_fits_worse(textbook):
    points = read_csv(EXAMPLES / "textbook-misprint" / "gcps.csv")
    r = solve(points, textbook[1])
    # a 1 mm blunder on x1 with a redundancy of 2 inflates σ0 by well over an order of magnitude
    assert r.sigma0 > 10 * solve(*textbook).sigma0


def _projection(R, C, G, f):
    q = (G - C) @ R
    return -f * q[:, :2] / q[:, 2:3]


def test_pyramid_reports_sigma_for_all_six_elements(textbook):
    """``method="pyramid"``: the covariance of all six elements is σ0²·(AᵀA)⁻¹ of the collinearity
    equations at the pyramid pose, σ0 from that pose's own image residuals — rebuilt here from
    finite differences of the projection in (Xs, Ys, Zs, φ, ω, κ)."""
    pts, cam = textbook
    r = solve(pts, cam, method="pyramid")
    G, f = pts.ground, cam.focal_length
    v = pts.image - _projection(r.rotation, r.position, G, f)
    sigma0 = np.sqrt(np.sum(v * v) / (2 * 4 - 6))
    assert r.sigma0 == pytest.approx(sigma0, rel=1e-9)
    x0 = np.r_[r.position, angles_from_matrix(r.rotation, "pok")]

    def model(x):
        return _projection(matrix_from_angles(x[3:], "pok"), x[:3], G, f).ravel()

    A = np.empty((8, 6))
    for k, h in enumerate([1e-3] * 3 + [1e-8] * 3):
        d = np.zeros(6)
        d[k] = h
        A[:, k] = (model(x0 + d) - model(x0 - d)) / (2 * h)
    cov = sigma0**2 * np.linalg.inv(A.T @ A)
    np.testing.assert_allclose(r.position_std, np.sqrt(np.diag(cov)[:3]), rtol=1e-4)
    np.testing.assert_allclose(r.angles_std("pok", "rad"), np.sqrt(np.diag(cov)[3:]), rtol=1e-4)
    s = np.sqrt(np.diag(cov))
    np.testing.assert_allclose(r.correlation("pok"), cov / np.outer(s, s), atol=1e-4)
    # close to the adjustment's own precision (the poses differ by less than 1 m)
    adj = solve(pts, cam)
    np.testing.assert_allclose(r.angles_std("pok"), adj.angles_std("pok"), rtol=0.15)
    # the pyramid's own eq. 4 σ of the centre stays in its section, labelled
    d = to_dict(r)
    assert d["pyramid"]["position_std"] == pytest.approx(list(r.pyramid.position_std))
    assert "pyramid pose" in d["covariance_source"]
    text = to_text(r)
    table = text.split("Exterior orientation")[1].split("Rotation matrix")[0]
    corr = text.split("Correlation matrix")[1].split("Pyramid method")[0]
    assert "—" not in table and "—" not in corr and "σ (eq. 4): " in text
    assert "σ and correlations: the collinearity normal matrix at the pyramid pose" in text


def test_a_poor_fit_does_not_call_the_residuals_small(textbook):
    """3 mm off on x2: σ0 ≈ 1.4 mm (poor_fit); the correlated centre's σ is still quoted, but
    not "although the image residuals are small"."""
    pts, cam = textbook
    image = pts.image.copy()
    image[1, 0] += 3.0
    r = solve(ControlPoints(ids=pts.ids, image=image, ground=pts.ground), cam)
    codes = [w.code for w in r.warnings]
    assert "poor_fit" in codes and "high_correlation" in codes
    for w in r.warnings:
        if w.code == "high_correlation":
            assert "is uncertain by σ = " in w.message and "residuals are small" not in w.message
    good = solve(*textbook)
    assert any("although the image residuals are small" in w.message for w in good.warnings)
