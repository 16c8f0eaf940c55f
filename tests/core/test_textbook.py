"""The seed paper's example (the classic textbook resection): adjustment and pyramid tables."""

from pathlib import Path

import numpy as np
import pytest
from resect.core import Camera, read_csv, solve
from resect.core.report import to_dict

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
    # Table 3: the centre; Table 2: the distances (both to within 1 m, see README)
    np.testing.assert_allclose(r.position, [39795.05, 27477.37, 7573.03], atol=1.0)
    np.testing.assert_allclose(p.distances, [6637.39, 8144.24, 7411.61, 5817.74], atol=1.0)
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
