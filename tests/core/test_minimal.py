"""P3P (every real solution, the true one among them) and the DLT (f, principal point, pose)."""

import numpy as np
import pytest
from resect.core.errors import ResectError
from resect.core.minimal import dlt, p3p, p3p_batch
from resect.core.rotation import matrix_from_angles

KINDS = ("vertical", "oblique60", "terrestrial", "kappa180")


def make_scene(kind, n, rng, principal_point=(0.0, 0.0)):
    """A random exact scene: (R, C, f, photo xy (n, 2), ground (n, 3)), the README's conventions.

    vertical: aerial, φ, ω within ±3°, any κ; oblique60: 60° off nadir; terrestrial: the camera
    axis horizontal, points 10–60 m away; kappa180: vertical with κ within 0.1° of ±180°.
    """
    deg = np.radians
    x0, y0 = principal_point
    if kind in ("vertical", "kappa180"):
        f, half = 153.24, 110.0
        kappa = rng.uniform(-np.pi, np.pi) if kind == "vertical" else \
            rng.choice([-1, 1]) * (np.pi - deg(rng.uniform(0, 0.1)))
        R = matrix_from_angles([deg(rng.uniform(-3, 3)), deg(rng.uniform(-3, 3)), kappa], "pok")
        C = np.array([rng.uniform(-5e3, 5e3), rng.uniform(-5e3, 5e3), rng.uniform(1000, 3000)])
        terrain = (0.0, 0.15 * C[2])
    elif kind == "oblique60":
        f, half = 35.0, 12.0
        R = matrix_from_angles([deg(60 + rng.uniform(-2, 2)), deg(rng.uniform(-5, 5)),
                                rng.uniform(-np.pi, np.pi)], "pok")
        C = np.array([rng.uniform(-500, 500), rng.uniform(-500, 500), rng.uniform(200, 600)])
        terrain = (0.0, 0.1 * C[2])
    elif kind == "terrestrial":
        f, half = 24.0, 15.0
        # ω = 90° in φ-ω-κ looks along +Y, horizontal; then a random heading about Z
        heading = rng.uniform(-np.pi, np.pi)
        Rz = np.array([[np.cos(heading), -np.sin(heading), 0], [np.sin(heading), np.cos(heading), 0],
                       [0, 0, 1]])
        R = Rz @ matrix_from_angles([deg(rng.uniform(-3, 3)), deg(90 + rng.uniform(-3, 3)),
                                     deg(rng.uniform(-3, 3))], "pok")
        C = np.array([rng.uniform(-100, 100), rng.uniform(-100, 100), rng.uniform(0, 30)])
        terrain = None
    else:
        raise AssertionError(kind)
    xy = rng.uniform(-half, half, (n, 2))
    v = np.c_[xy[:, 0] - x0, xy[:, 1] - y0, np.full(n, -f)]
    d = v @ R.T  # ground directions
    if terrain is None:
        lam = rng.uniform(10, 60, n) / np.linalg.norm(d, axis=1)
    else:
        Z = rng.uniform(*terrain, n)
        lam = (Z - C[2]) / d[:, 2]
    assert np.all(lam > 0)
    ground = C + lam[:, None] * d
    return R, C, f, xy, ground


def image_vectors(xy, f, principal_point=(0.0, 0.0)):
    return np.c_[xy[:, 0] - principal_point[0], xy[:, 1] - principal_point[1], np.full(len(xy), -f)]


def pose_error(R, C, R_true, C_true, scale):
    return max(np.abs(R - R_true).max(), np.abs(C - C_true).max() / scale)


def seen_directions_error(R, C, v, ground):
    """Largest angle (rad) between the image rays R·v and the rays C → P; ∞ if a point is behind."""
    d = v @ R.T
    g = ground - C
    dot = np.sum(d * g, 1)
    angle = np.arctan2(np.linalg.norm(np.cross(d, g), axis=1), dot)  # accurate for tiny angles
    return np.inf if np.any(dot <= 0) else float(np.max(angle))


@pytest.mark.parametrize("kind", KINDS)
def test_p3p_true_pose_is_among_the_solutions(kind):
    rng = np.random.default_rng({"vertical": 1, "oblique60": 2, "terrestrial": 3, "kappa180": 4}[kind])
    worst = 0.0
    for _ in range(100):
        R, C, f, xy, ground = make_scene(kind, 3, rng)
        sols = p3p(image_vectors(xy, f), ground)
        assert 1 <= len(sols) <= 4
        scale = np.linalg.norm(ground - C, axis=1).max()
        worst = max(worst, min(pose_error(Rs, Cs, R, C, scale) for Rs, Cs in sols))
    assert worst < 1e-8, worst


def test_every_p3p_solution_is_a_proper_pose_in_front():
    rng = np.random.default_rng(11)
    for kind in KINDS:
        for _ in range(30):
            R, C, f, xy, ground = make_scene(kind, 3, rng)
            v = image_vectors(xy, f)
            for Rs, Cs in p3p(v, ground):
                assert np.allclose(Rs @ Rs.T, np.eye(3), atol=1e-12)
                assert np.linalg.det(Rs) == pytest.approx(1.0, abs=1e-12)
                assert seen_directions_error(Rs, Cs, v, ground) < 1e-9


def _all_positive_cosine_law_roots(v, ground, rng, starts=3000):
    """Independent reference: multi-start Newton on the three cosine-law equations."""
    y = v / np.linalg.norm(v, axis=1, keepdims=True)
    c = [y[0] @ y[1], y[0] @ y[2], y[1] @ y[2]]
    pairs = [(0, 1), (0, 2), (1, 2)]
    a = [np.sum((ground[i] - ground[j]) ** 2) for i, j in pairs]
    s = np.sqrt(max(a))
    L = rng.uniform(0, 5 * s, (starts, 3))
    for _ in range(60):
        F = np.stack([L[:, i] ** 2 + L[:, j] ** 2 - 2 * c[k] * L[:, i] * L[:, j] - a[k]
                      for k, (i, j) in enumerate(pairs)], -1)
        J = np.zeros((starts, 3, 3))
        for k, (i, j) in enumerate(pairs):
            J[:, k, i] = 2 * (L[:, i] - c[k] * L[:, j])
            J[:, k, j] = 2 * (L[:, j] - c[k] * L[:, i])
        ok = np.abs(np.linalg.det(J)) > 1e-12
        step = np.zeros_like(L)
        step[ok] = np.linalg.solve(J[ok], F[ok][..., None])[..., 0]
        L = L - step
    good = (np.abs(F).max(-1) < 1e-9 * max(a)) & (L > 0).all(-1)
    roots = []
    for root in L[good]:
        if not any(np.abs(root - other).max() < 1e-6 * s for other in roots):
            roots.append(root)
    return roots


def test_p3p_returns_every_real_solution():
    rng = np.random.default_rng(5)
    counts = []
    for t in range(120):
        R, C, f, xy, ground = make_scene(KINDS[t % 4], 3, rng)
        v = image_vectors(xy, f)
        expected = _all_positive_cosine_law_roots(v, ground, rng)
        assert len(p3p(v, ground)) == len(expected)
        counts.append(len(expected))
    assert max(counts) >= 2  # the sample holds ambiguous triples, not only unique ones


def test_p3p_batch_agrees_with_single_calls():
    rng = np.random.default_rng(6)
    scenes = [make_scene(KINDS[t % 4], 3, rng) for t in range(40)]
    v = np.stack([image_vectors(s[3], s[2]) for s in scenes])
    G = np.stack([s[4] for s in scenes])
    R, C, ok = p3p_batch(v, G)
    assert R.shape == (40, 4, 3, 3) and C.shape == (40, 4, 3) and ok.shape == (40, 4)
    for b, s in enumerate(scenes):
        single = p3p(v[b], G[b])
        for Rs, Cs in single:
            assert min(pose_error(Rs, Cs, R[b, k], C[b, k], 1.0) for k in np.flatnonzero(ok[b])) < 1e-12
        # and the true pose is found in the batch too
        scale = np.linalg.norm(s[4] - s[1], axis=1).max()
        assert min(pose_error(R[b, k], C[b, k], s[0], s[1], scale) for k in np.flatnonzero(ok[b])) < 1e-8


def test_p3p_refuses_collinear_ground_points():
    ground = np.array([[0.0, 0, 0], [10, 5, 1], [20, 10, 2]])
    v = np.array([[-1.0, 0, -10], [0, 0, -10], [1, 0, -10]])
    with pytest.raises(ResectError, match="collinear"):
        p3p(v, ground)
    _, _, ok = p3p_batch(v[None], ground[None])
    assert not ok.any()


def test_p3p_scale_invariance_of_the_image_vectors():
    rng = np.random.default_rng(8)
    R, C, f, xy, ground = make_scene("oblique60", 3, rng)
    v = image_vectors(xy, f)
    a = p3p(v, ground)
    b = p3p(v * np.array([[0.5], [3.0], [7.0]]), ground)
    assert len(a) == len(b)
    for (Ra, Ca), (Rb, Cb) in zip(a, b):
        assert pose_error(Ra, Ca, Rb, Cb, 1e3) < 1e-10


@pytest.mark.parametrize("kind", KINDS)
def test_dlt_recovers_focal_length_principal_point_and_pose(kind):
    rng = np.random.default_rng(20 + KINDS.index(kind))
    for n in (6, 7, 12):
        pp = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5))
        R, C, f, xy, ground = make_scene(kind, n, rng, principal_point=pp)
        res = dlt(xy, ground)
        scale = np.linalg.norm(ground - C, axis=1).max()
        assert res.focal_length == pytest.approx(f, rel=1e-8)
        assert np.allclose(res.principal_point, pp, atol=1e-8 * f)
        assert np.abs(res.rotation - R).max() < 1e-8
        assert np.abs(res.position - C).max() < 1e-8 * scale
        assert res.aspect == pytest.approx(1.0, abs=1e-8)
        assert abs(res.skew) < 1e-8 * f
        assert res.rms < 1e-9 * f


def test_dlt_with_noise_is_a_usable_estimate():
    rng = np.random.default_rng(30)
    R, C, f, xy, ground = make_scene("vertical", 40, rng, principal_point=(0.1, -0.2))
    noisy = xy + rng.normal(0, 0.003, xy.shape)
    res = dlt(noisy, ground)
    assert abs(res.focal_length - f) < 1.0  # mm, from 3 µm noise on a 220 mm frame
    assert res.rms == pytest.approx(0.003, rel=0.5)


def test_dlt_refuses_too_few_or_coplanar_points():
    rng = np.random.default_rng(31)
    R, C, f, xy, ground = make_scene("oblique60", 8, rng)
    with pytest.raises(ResectError, match="at least 6"):
        dlt(xy[:5], ground[:5])
    # flatten the ground onto a tilted plane, re-project: a coplanar set
    flat = ground.copy()
    flat[:, 2] = 0.1 * flat[:, 0] - 0.2 * flat[:, 1] + 5.0
    cam = (flat - C) @ R  # camera coordinates Rᵀ(P − C)
    xy_flat = -f * cam[:, :2] / cam[:, 2:]
    with pytest.raises(ResectError, match="coplanar"):
        dlt(xy_flat, flat)


# ------------------------------------------- 4 points: solve() against a brute-force reference
def _quat_to_matrix(q):
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                     np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                     np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


def _exp(w):
    """Rodrigues, batched (written here, independent of the package)."""
    t = np.linalg.norm(w, axis=-1)[..., None, None]
    K = np.zeros(w.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -w[..., 2], w[..., 1], -w[..., 0]
    K = K - np.swapaxes(K, -1, -2)
    ts = np.where(t > 1e-12, t, 1.0)
    a = np.where(t > 1e-12, np.sin(ts) / ts, 1.0)
    b = np.where(t > 1e-12, (1 - np.cos(ts)) / ts**2, 0.5)
    return np.eye(3) + a * K + b * (K @ K)


def _residuals(R, C, xy, G, f):
    q = np.einsum("kji,knj->kni", R, G[None] - C[:, None])
    with np.errstate(divide="ignore", invalid="ignore"):
        r = xy[None] + f * q[..., :2] / q[..., 2:]
    r = r.reshape(len(R), -1)
    return np.where(np.all(q[..., 2] < 0, axis=1)[:, None], r, np.inf)


def brute_force_minima(xy, G, f, truth, rng, rotations=3000, starts=30):
    """Every local minimum of the reprojection cost found from a dense random cover of SO(3):
    for each rotation the best centre is linear (rays through the points), the best starts are
    refined by batched Levenberg–Marquardt with numerical derivatives.  Sorted by cost."""
    Rs = np.concatenate([_quat_to_matrix(rng.normal(size=(rotations, 4))), truth[0][None]])
    d = np.einsum("kij,nj->kni", Rs, np.c_[xy, np.full(len(xy), -f)])
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    Pm = np.eye(3) - d[..., :, None] * d[..., None, :]  # projectors across each ray
    Cs = np.linalg.solve(Pm.sum(1), np.einsum("knij,nj->ki", Pm, G)[..., None])[..., 0]
    cost = np.sum(_residuals(Rs, Cs, xy, G, f) ** 2, axis=1)
    pick = np.argsort(cost)[:starts]
    R0, C, w = Rs[pick], Cs[pick], np.zeros((len(pick), 3))
    p = np.hstack([C, w])
    lam = np.full(len(p), 1e-3)

    def res(p):
        return _residuals(_exp(p[:, 3:]) @ R0, p[:, :3], xy, G, f)

    r = res(p)
    c = np.sum(r**2, 1)
    scale = np.linalg.norm(G - G.mean(0), axis=1).max()
    for _ in range(100):
        J = np.empty(r.shape + (6,))
        for k in range(6):
            h = 1e-6 * scale if k < 3 else 1e-7
            e = np.zeros(6)
            e[k] = h
            J[..., k] = (res(p + e) - res(p - e)) / (2 * h)
        J = np.nan_to_num(J, posinf=0.0, neginf=0.0)
        N = np.einsum("kni,knj->kij", J, J)
        g = np.einsum("kni,kn->ki", J, np.nan_to_num(r, posinf=0.0))
        D = N * np.eye(6)
        step = np.linalg.solve(N + lam[:, None, None] * D + 1e-300 * np.eye(6), -g[..., None])[..., 0]
        new = p + step
        rn = res(new)
        cn = np.sum(rn**2, 1)
        better = cn < c
        p, r, c = np.where(better[:, None], new, p), np.where(better[:, None], rn, r), np.where(better, cn, c)
        lam = np.where(better, lam / 10, lam * 10)
    R = _exp(p[:, 3:]) @ R0
    order = np.argsort(c)
    minima = []
    for k in order:
        if not np.isfinite(c[k]):
            continue
        if all(np.abs(R[k] - Rm).max() > 1e-5 for _, Rm, _ in minima):
            minima.append((c[k], R[k], p[k, :3]))
    return minima


@pytest.mark.parametrize("kind", ["vertical", "oblique", "terrestrial"])
def test_four_points_solve_to_the_maximum_likelihood_pose(kind):
    from resect.core import Camera, ControlPoints, solve
    from resect.core.synthetic import make_scene
    from resect.core.thresholds import AMBIGUOUS_COST_RATIO

    rng = np.random.default_rng({"vertical": 41, "oblique": 42, "terrestrial": 43}[kind])
    cam = Camera(focal_length=100.0)
    solved = ambiguous = 0
    for _ in range(30):
        R, C, xy, G, noisy = make_scene(rng, kind, 4, noise=0.005)
        minima = brute_force_minima(noisy, G, 100.0, (R, C), rng)
        best_cost, R_ml, C_ml = minima[0]
        rival = len(minima) > 1 and minima[1][0] <= AMBIGUOUS_COST_RATIO * best_cost
        r = solve(ControlPoints(ids=list("abcd"), image=noisy, ground=G), cam)
        ours = float(np.sum(r.residuals**2))
        dist = np.linalg.norm(G.mean(0) - C)
        at_ml = np.linalg.norm(r.position - C_ml) < 1e-6 * dist and np.abs(r.rotation - R_ml).max() < 1e-8
        assert ours <= best_cost * (1 + 1e-6) + 1e-20, (kind, ours, best_cost)
        if rival:
            # a second minimum nearly as good: the geometry cannot decide — and says so
            ambiguous += 1
            assert at_ml or any(w.code == "ambiguous" for w in r.warnings)
        else:
            solved += 1
            assert at_ml, (kind, np.linalg.norm(r.position - C_ml))
    assert solved >= 20  # most random 4-point sets are not ambiguous


def test_solve_reports_the_dlt_estimate_of_the_interior_orientation():
    """A camera file with the wrong focal length and principal point: the DLT (free interior
    orientation, ≥ 6 non-coplanar points) reports the true ones beside the pose."""
    from resect.core import Camera, ControlPoints, solve

    rng = np.random.default_rng(50)
    R, C, f, xy, ground = make_scene("oblique60", 10, rng, principal_point=(0.2, -0.1))
    given = Camera(focal_length=0.9 * f)
    r = solve(ControlPoints(ids=[str(k) for k in range(10)], image=xy, ground=ground), given)
    d = r.extras["dlt"]
    assert d["focal_length"] == pytest.approx(f, rel=1e-6)
    assert d["principal_point"] == pytest.approx([0.2, -0.1], abs=1e-6)
    assert d["focal_length_given"] == pytest.approx(0.9 * f)
    assert np.allclose(d["position"], C, atol=1e-6 * np.linalg.norm(ground - C, axis=1).max())
    # too few points or coplanar control: no estimate, and the reason
    flat = ground.copy()
    flat[:, 2] = 0.0
    cam = (flat - C) @ R
    xy_flat = -f * cam[:, :2] / cam[:, 2:]
    r = solve(ControlPoints(ids=[str(k) for k in range(10)], image=xy_flat, ground=flat), Camera(f))
    assert "coplanar" in r.extras["dlt"]["error"]
