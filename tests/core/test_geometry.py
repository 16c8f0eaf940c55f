"""Geometry diagnostics: collinear control, the danger cylinder, conditioning, weak precision."""

import numpy as np
import pytest
from resect.core import Camera, ControlPoints, ResectError, solve
from resect.core.geometry import cylinder_distance, scaled_condition, spread_ratio
from resect.core.minimal import p3p
from resect.core.synthetic import make_scene

CAM = Camera(focal_length=100.0)
GEOMETRY_CODES = {"ill_conditioned", "danger_cylinder", "near_collinear", "imprecise"}


def points(xy, ground):
    return ControlPoints(ids=[f"p{k}" for k in range(len(xy))], image=xy, ground=ground)


def codes(result):
    return {w.code for w in result.warnings}


def look_at(C, target):
    """R whose camera looks from C at target (−z axis), x horizontal."""
    z = C - target
    z = z / np.linalg.norm(z)
    x = np.cross([0.0, 0.0, 1.0] if abs(z[2]) < 0.99 else [0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], 1)


def photograph(R, C, ground, rng=None, noise=0.0):
    q = (ground - C) @ R
    assert np.all(q[:, 2] < 0)
    xy = -CAM.focal_length * q[:, :2] / q[:, 2:]
    return xy if rng is None else xy + rng.normal(0, noise, xy.shape)


def critical_curve(n, offset=0.0):
    """n points on the twisted cubic through the centre on a vertical circular cylinder.

    A camera motion with velocity t and rotation ω (here ω = e_z) leaves the ray to a point
    d = P − C unchanged to first order when (ω × d + t) ∥ d: the cylinder
    d_x² + d_y² = t_x d_y through C, at the heights d_z = t_z d_y / d_x (t = (2ρ, 0, t_z)).
    Control on this curve (Thompson's critical configuration) does not determine the pose.
    The camera is then moved ``offset`` metres off the cylinder.
    """
    rho, tz = 2000.0, -3000.0
    th = np.linspace(0.3, 1.3, n)
    d = np.c_[rho * np.sin(th), rho * (1 - np.cos(th)), tz * np.tan(th / 2)]
    C = np.array([100.0, 200.0, 1800.0])
    G = C + d
    C = C + np.array([offset, -offset, 0.0]) / np.sqrt(2)
    return look_at(C, G.mean(0)), C, G


def test_collinear_control_is_an_error():
    C = np.array([0.0, 0.0, 1000.0])
    G = np.c_[np.linspace(-300, 300, 6), np.linspace(-100, 100, 6), np.zeros(6)]
    R = look_at(C, G.mean(0))
    with pytest.raises(ResectError, match="one line"):
        solve(points(photograph(R, C, G), G), CAM)


def test_near_collinear_control_is_named():
    rng = np.random.default_rng(1)
    C = np.array([0.0, 0.0, 1000.0])
    s = np.linspace(-300, 300, 7)
    G = np.c_[s, 0.3 * s + rng.uniform(-8, 8, 7), rng.uniform(-5, 5, 7)]  # a road: 16 m wide, 630 m long
    R = look_at(C, G.mean(0) + [0, 0, -1e-3])
    r = solve(points(photograph(R, C, G, rng, 0.003), G), CAM)
    assert "near_collinear" in codes(r)


def test_three_points_on_the_danger_cylinder():
    """The classic case: three points on a circle, the centre above that circle."""
    ang = np.radians([10.0, 130.0, 250.0])
    G = np.c_[500 * np.cos(ang), 500 * np.sin(ang), np.zeros(3)]
    on = np.array([500 * np.cos(np.radians(70.0)), 500 * np.sin(np.radians(70.0)), 1500.0])
    for C, expected in ((on, True), (np.array([0.0, 0.0, 1500.0]), False)):
        R = look_at(C, G.mean(0))
        r = solve(points(photograph(R, C, G), G), CAM)
        assert ("danger_cylinder" in codes(r)) == expected
        assert "ambiguous" in codes(r)
    assert cylinder_distance(G, on, [0, 0, 1]) < 1e-12


@pytest.mark.parametrize("n", [6, 10])
def test_control_on_the_critical_curve_is_never_a_silent_answer(n):
    rng = np.random.default_rng(n)
    R, C, G = critical_curve(n)
    for _ in range(4):
        # the image σ is given (as the noise it was made with), so a misfit is tested against it
        r = solve(points(photograph(R, C, G, rng, 0.003), G), CAM, image_sigma=0.003)
        # tens to thousands of metres off: always said, by the cylinder note and the condition
        # number, or — when the noise pushed the adjustment to another minimum — by the misfit
        assert "imprecise" in codes(r)
        assert codes(r) & {"danger_cylinder", "ill_conditioned", "poor_fit", "variance_factor"}
    # well off the curve the same control is fine, and the σ it reports are honest
    for offset in (200.0, 20.0):
        R, C, G = critical_curve(n, offset)
        r = solve(points(photograph(R, C, G, rng, 0.003), G), CAM)
        assert not (codes(r) & GEOMETRY_CODES)
        assert np.all(np.abs(r.position - C) < 4 * r.position_std)


def test_well_spread_control_raises_no_geometry_warning():
    rng = np.random.default_rng(3)
    for kind in ("vertical", "oblique", "terrestrial"):
        for n in (6, 12):
            for _ in range(15):
                R, C, xy, G, noisy = make_scene(rng, kind, n, noise=0.003)
                r = solve(points(noisy, G), CAM)
                if min(spread_ratio(G), spread_ratio(noisy)) < 0.1:
                    # six random image points can fall nearly on a line: that is weak geometry
                    assert "near_collinear" in codes(r) or min(spread_ratio(G), spread_ratio(noisy)) > 0.05
                    continue
                assert not (codes(r) & GEOMETRY_CODES), (kind, n, codes(r))


def test_a_narrow_field_with_four_points_is_imprecise():
    rng = np.random.default_rng(2)
    R, C, xy, G, noisy = make_scene(rng, "vertical", 4, half_frame=0.2, noise=0.003)  # a 0.2° field
    r = solve(points(noisy, G), CAM)
    assert "imprecise" in codes(r)
    note = next(w for w in r.warnings if w.code == "imprecise")
    assert "flying height" in note.message


def test_condition_number_does_not_depend_on_units():
    rng = np.random.default_rng(5)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 8, noise=0.003)
    a = solve(points(noisy, G), CAM).adjustment
    b = solve(points(noisy, 1000.0 * G), CAM).adjustment  # metres → millimetres
    ca, cb = scaled_condition(a.normal)[0], scaled_condition(b.normal)[0]
    assert ca == pytest.approx(cb, rel=1e-6)
    assert 1.0 < ca < 1e5


def test_three_points_report_every_p3p_solution_as_ambiguous():
    rng = np.random.default_rng(6)
    for kind in ("vertical", "oblique", "terrestrial"):
        R, C, xy, G, _ = make_scene(rng, kind, 3)
        r = solve(points(xy, G), CAM)
        assert "ambiguous" in codes(r)
        found = [(r.rotation, r.position)] + list(r.alternatives)
        exact = p3p(np.c_[xy, np.full(3, -100.0)], G)
        assert len(found) == len(exact)
        for Rs, Cs in exact:
            assert min(np.abs(Rs - Rf).max() + np.abs(Cs - Cf).max() / 1e3 for Rf, Cf in found) < 1e-7
