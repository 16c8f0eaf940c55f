"""The collinearity equations' Jacobian, both copies, against finite differences of the projection."""

import numpy as np
import pytest
from resect.core.collinearity import _jacobian_q, jacobian, project
from resect.core.synthetic import make_scene


def _skew(t):
    return np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])


def _expm_so3(t):
    """exp([t]×) by Rodrigues, written out here (not the module's small_rotation)."""
    a = np.linalg.norm(t)
    K = _skew(t / a)
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def numerical_jacobian(R, C, G, f, h_centre, h_angle=1e-7):
    """Central differences of project() in C and in θ of R' = exp([θ]×)·R → (n, 2, 6)."""
    n = len(G)
    J = np.empty((n, 2, 6))
    for k in range(6):
        d = np.zeros(6)
        d[k] = h_centre if k < 3 else h_angle
        plus = project(_expm_so3(d[3:]) @ R if k >= 3 else R, C + d[:3], G, f)[0]
        minus = project(_expm_so3(-d[3:]) @ R if k >= 3 else R, C - d[:3], G, f)[0]
        J[:, :, k] = (plus - minus) / (2 * d[k])
    return J


@pytest.mark.parametrize("kind", ["vertical", "oblique", "terrestrial"])
def test_jacobian_matches_finite_differences(kind):
    rng = np.random.default_rng(3)
    for f in (100.0, 35.0):
        R, C, xy, G, _ = make_scene(rng, kind, 7, f=f)
        scale = np.linalg.norm(G - C, axis=1).max()
        J_num = numerical_jacobian(R, C, G, f, h_centre=1e-7 * scale)
        J = jacobian(R, C, G, f)  # (n, 2, 6), the general path's
        Jq = _jacobian_q((G - C) @ R, R, f).reshape(7, 2, 6)  # the unit-weight path's copy
        for name, got in (("jacobian", J), ("_jacobian_q", Jq)):
            for cols in (slice(0, 3), slice(3, 6)):  # centre (mm/m) and angle (mm/rad) columns
                ref = J_num[..., cols]
                err = np.abs(got[..., cols] - ref).max()
                assert err < 1e-6 * np.abs(ref).max(), (name, kind, f, cols, err)
        np.testing.assert_allclose(J, Jq, rtol=0, atol=1e-12 * np.abs(J).max())


def test_jacobian_is_batched():
    rng = np.random.default_rng(4)
    scenes = [make_scene(rng, kind, 5) for kind in ("vertical", "oblique")]
    R = np.stack([s[0] for s in scenes])
    C = np.stack([s[1] for s in scenes])
    G = np.stack([s[3] for s in scenes])
    J = jacobian(R, C, G, 100.0)
    assert J.shape == (2, 5, 2, 6)
    for b in range(2):
        np.testing.assert_allclose(J[b], jacobian(R[b], C[b], G[b], 100.0), rtol=1e-14, atol=0)
        np.testing.assert_allclose(_jacobian_q((G[b] - C[b]) @ R[b], R[b], 100.0),
                                   J[b].reshape(10, 6), rtol=0, atol=1e-12 * np.abs(J[b]).max())
