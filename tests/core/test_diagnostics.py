"""Report diagnostics: the F test of residual patterns and the high-correlation notes."""

import math

import numpy as np
import pytest
from resect.core import diagnostics, solve
from resect.core.camera import Camera
from resect.core.control import ControlPoints
from resect.core.synthetic import make_scene


@pytest.mark.parametrize("F, d2", [(0.3, 5), (4.1, 10), (25.0, 190)])
def test_f_survival_closed_form(F, d2):
    # for two numerator degrees of freedom P(F > f) = (1 + 2f/d2)^(−d2/2)
    assert diagnostics.f_survival(F, 2, d2) == pytest.approx((1 + 2 * F / d2) ** (-d2 / 2), rel=1e-10)


def test_f_survival_properties():
    assert diagnostics.f_survival(1.0, 7, 7) == pytest.approx(0.5, abs=1e-12)  # median of F(d, d)
    assert diagnostics.f_survival(0.0, 3, 9) == 1.0 and diagnostics.f_survival(math.inf, 3, 9) == 0.0
    a = diagnostics.f_survival(2.0, 4, 30)
    b = diagnostics.f_survival(3.0, 4, 30)
    assert 0 < b < a < 1
    # P(F(d1, d2) > f) = P(F(d2, d1) < 1/f)
    assert diagnostics.f_survival(2.5, 3, 12) == pytest.approx(1 - diagnostics.f_survival(0.4, 12, 3))


def _scene(rng, k1=0.0, noise=0.002, n=40):
    R, C, xy, ground, _ = make_scene(rng, "oblique", n=n, f=50.0, half_frame=18.0)
    r2 = np.sum(xy * xy, axis=1, keepdims=True)
    measured = xy * (1 + k1 * r2) + rng.normal(0.0, noise, xy.shape)
    return ControlPoints(ids=[f"p{k}" for k in range(n)], image=measured, ground=ground)


def test_radial_pattern_found_and_random_residuals_left_alone():
    cam = Camera(focal_length=50.0)
    rng = np.random.default_rng(9)
    for _ in range(5):
        flagged = solve(_scene(rng, k1=-2e-5), cam)
        pts = _scene(rng, k1=0.0)
        random = solve(pts, cam)
        note = [w for w in flagged.warnings if w.code == "systematic_residuals"]
        assert len(note) == 1 and "radial" in note[0].message
        assert "systematic_residuals" not in [w.code for w in random.warnings]
        t = diagnostics.residual_pattern(pts.image, random.residuals, random.adjustment.jacobian)
        assert t.dof == (2, 2 * 40 - 8) and not t.systematic and t.p_value > 1e-4


def test_pattern_orthogonal_to_the_pose():
    """A residual field the pose itself could absorb is no interior-orientation pattern."""
    rng = np.random.default_rng(3)
    cam = Camera(focal_length=50.0)
    pts = _scene(rng)
    res = solve(pts, cam)
    J = res.adjustment.jacobian
    xy = pts.image
    r2 = np.sum(xy * xy, axis=1)
    radial = (xy * r2[:, None]).reshape(-1)
    # the part of a radial field that the pose can take up, plus a little noise
    Q, _ = np.linalg.qr(J)
    absorbed = (Q @ (Q.T @ radial)).reshape(-1, 2) + rng.normal(0, 1e-3, xy.shape)
    with_j = diagnostics.residual_pattern(xy, absorbed, J)
    without = diagnostics.residual_pattern(xy, absorbed, None)
    assert not with_j.systematic
    assert without.share > with_j.share


def test_too_few_points_give_no_verdict():
    xy = np.random.default_rng(1).normal(0, 10, (6, 2))
    assert diagnostics.residual_pattern(xy, np.ones((6, 2)) * 1e-3) is None


def test_high_correlation_notes():
    sig = np.array([1.0, 2.0, 0.1, 1e-4, 2e-4, 1e-5])
    rho = np.eye(6)
    rho[1, 3] = rho[3, 1] = -0.99  # Ys with θx, which is ω for a vertical photo in both conventions
    cov = rho * np.outer(sig, sig)
    pairs = diagnostics.high_correlations(cov, np.eye(3))  # looking straight down
    names = {(a, b) for a, b, _ in pairs}
    assert names == {("Ys", "omega")}
    (_, _, values), = pairs
    assert set(values) == {"pok", "opk"} and all(abs(v) > 0.95 for v in values.values())
    notes = diagnostics.correlation_notes(cov, np.eye(3))
    assert len(notes) == 1 and "Ys and omega" in notes[0].message and "σ = 2" in notes[0].message
    assert diagnostics.high_correlations(np.full((6, 6), np.nan), np.eye(3)) == []
