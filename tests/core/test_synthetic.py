"""Synthetic scenes of every geometry: exact recovery, the maximum-likelihood pose under noise,
and predicted precision against Monte Carlo scatter."""

import numpy as np
import pytest
from resect.core import Camera, ControlPoints, solve
from resect.core.rotation import angle_between, angles_from_matrix, matrix_from_angles
from resect.core.synthetic import make_scene

CAM = Camera(focal_length=100.0)
KINDS = ("vertical", "oblique", "terrestrial")


def points(xy, ground):
    return ControlPoints(ids=[f"p{k}" for k in range(len(xy))], image=xy, ground=ground)


# -------------------------------------------------------------- an independent reference solver
def _project(params, ground, f):
    R = matrix_from_angles(params[3:], "opk")
    q = (ground - params[:3]) @ R
    return -f * q[:, :2] / q[:, 2:3]


def reference_ml_pose(xy, ground, f, truth, rng, starts=30):
    """Brute-force maximum likelihood: Levenberg–Marquardt on ω-φ-κ angles with numerical
    derivatives (nothing shared with the code under test), from the true pose and from many
    random starts around it; the lowest cost wins."""

    def cost(p):
        q = (ground - p[:3]) @ matrix_from_angles(p[3:], "opk")
        if np.any(q[:, 2] >= 0):
            return np.inf
        return float(np.sum((xy - _project(p, ground, f)) ** 2))

    def lm(p):
        lam = 1e-3
        c = cost(p)
        for _ in range(200):
            r = (xy - _project(p, ground, f)).ravel()
            J = np.empty((r.size, 6))
            for k in range(6):
                h = 1e-6 * max(1.0, abs(p[k])) if k < 3 else 1e-8
                e = np.zeros(6)
                e[k] = h
                J[:, k] = ((_project(p + e, ground, f) - _project(p - e, ground, f)) / (2 * h)).ravel()
            N = J.T @ J
            g = J.T @ r
            while lam < 1e12:
                step = np.linalg.solve(N + lam * np.diag(np.diag(N)), g)
                c_new = cost(p + step)
                if c_new < c:
                    p, c, lam = p + step, c_new, lam / 10
                    break
                lam *= 10
            else:
                break
            if np.abs(step[3:]).max() < 1e-13 and np.abs(step[:3]).max() < 1e-10:
                break
        return p, c

    R, C = truth
    p0 = np.concatenate([C, angles_from_matrix(R, "opk")])
    dist = np.linalg.norm(ground.mean(0) - C)
    best = lm(p0)
    for _ in range(starts):
        p = p0 + np.concatenate([rng.normal(0, 0.2 * dist, 3), rng.normal(0, 0.3, 3)])
        cand = lm(p)
        if cand[1] < best[1]:
            best = cand
    return best


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("n", [3, 4, 6, 20, 200])
def test_exact_data_is_recovered(kind, n):
    rng = np.random.default_rng(1000 + n)
    for kappa in (None, np.pi - 1e-3, -np.pi + 1e-3):
        R, C, xy, G, _ = make_scene(rng, kind, n, kappa=kappa)
        r = solve(points(xy, G), CAM)
        cands = [(r.rotation, r.position)] + list(r.alternatives)
        k = int(np.argmin([np.linalg.norm(Ck - C) + 1e3 * angle_between(Rk, R) for Rk, Ck in cands]))
        Rk, Ck = cands[k]
        assert np.linalg.norm(Ck - C) < 1e-6, (kind, n, k)
        assert angle_between(Rk, R) < 1e-9
        if n == 3:
            # no redundancy: every valid solution is returned and the result is flagged
            assert any(w.code == "ambiguous" for w in r.warnings)
        else:
            assert k == 0, "the primary solution must be the true one for redundant exact data"


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("n", [4, 6, 20])
def test_noisy_data_gives_the_maximum_likelihood_pose(kind, n):
    rng = np.random.default_rng(2000 + n)
    for _ in range(4):
        R, C, xy, G, noisy = make_scene(rng, kind, n, noise=0.005)
        r = solve(points(noisy, G), CAM)
        ref, ref_cost = reference_ml_pose(noisy, G, CAM.focal_length, (R, C), rng)
        ours = float(np.sum(r.residuals**2))
        assert ours <= ref_cost * (1 + 1e-8) + 1e-18
        dist = np.linalg.norm(G.mean(0) - C)
        assert np.linalg.norm(r.position - ref[:3]) < 1e-6 * dist
        assert angle_between(r.rotation, matrix_from_angles(ref[3:], "opk")) < 1e-8


def test_n200_noise_close_to_truth():
    rng = np.random.default_rng(7)
    for kind in KINDS:
        R, C, xy, G, noisy = make_scene(rng, kind, 200, noise=0.005)
        r = solve(points(noisy, G), CAM)
        # the error is consistent with the predicted σ (a 5σ bound)
        assert np.all(np.abs(r.position - C) < 5 * r.position_std)
        assert r.sigma0 == pytest.approx(0.005, rel=0.15)


@pytest.mark.parametrize("kind", KINDS)
def test_predicted_sigma_matches_monte_carlo(kind):
    rng = np.random.default_rng(3)
    R, C, xy, G, _ = make_scene(rng, kind, 8)
    sigma = 0.005
    # the prediction for σ = 5 µm, from the exact geometry's cofactor matrix
    exact = solve(points(xy + rng.normal(0, sigma, xy.shape), G), CAM)
    predicted = sigma * np.sqrt(np.abs(np.diag(exact.adjustment.cofactor)))
    samples = []
    for _ in range(500):
        r = solve(points(xy + rng.normal(0, sigma, xy.shape), G), CAM)
        theta = _rotation_vector(r.rotation @ R.T)
        samples.append(np.concatenate([r.position - C, theta]))
    scatter = np.std(np.array(samples), axis=0, ddof=1)
    np.testing.assert_allclose(scatter, predicted, rtol=0.15)
    # and the σ each solve reports scatters around the same value
    assert r.position_std == pytest.approx(predicted[:3], rel=0.6)


def _rotation_vector(M):
    """log map of a near-identity rotation (the adjustment's global small-rotation increments)."""
    return 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])


def test_a_point_behind_the_camera_is_an_error_naming_it():
    from resect.core.errors import ResectError

    rng = np.random.default_rng(11)
    R, C, xy, G, _ = make_scene(rng, "oblique", 6)
    G = G.copy()
    G[2] = C - (G[2] - C)  # the same ray, behind the camera: it still projects onto xy[2]
    with pytest.raises(ResectError, match="point p2: behind the camera"):
        solve(points(xy, G), CAM)


def test_an_adjustment_that_does_not_converge_is_an_error():
    from resect.core.errors import ResectError

    rng = np.random.default_rng(12)
    R, C, xy, G, noisy = make_scene(rng, "oblique", 12, noise=0.005)
    with pytest.raises(ResectError, match="no convergence in 1 iterations"):
        solve(points(noisy, G), CAM, max_iter=1)
