"""Rotation matrices and the two angle conventions, exactly as the README defines them
(section Conventions)."""

import numpy as np
import pytest
from resect.core.errors import ResectError
from resect.core.rotation import (
    angle_jacobian,
    angles_from_matrix,
    from_unit,
    matrix_from_angles,
    near_gimbal_lock,
    nearest_rotation,
    small_rotation,
    to_unit,
)


def test_pok_is_the_papers_product():
    phi, omega, kappa = 0.3, -0.2, 2.5
    c, s = np.cos, np.sin
    Rphi = np.array([[c(phi), 0, -s(phi)], [0, 1, 0], [s(phi), 0, c(phi)]])
    Romega = np.array([[1, 0, 0], [0, c(omega), -s(omega)], [0, s(omega), c(omega)]])
    Rkappa = np.array([[c(kappa), -s(kappa), 0], [s(kappa), c(kappa), 0], [0, 0, 1]])
    R = matrix_from_angles([phi, omega, kappa], "pok")
    np.testing.assert_allclose(R, Rphi @ Romega @ Rkappa, atol=1e-15)
    # the paper's formulas: tan φ = −a3/c3, sin ω = −b3, tan κ = b1/b2
    assert np.arctan2(-R[0, 2], R[2, 2]) == pytest.approx(phi)
    assert np.arcsin(-R[1, 2]) == pytest.approx(omega)
    assert np.arctan2(R[1, 0], R[1, 1]) == pytest.approx(kappa)
    np.testing.assert_allclose(angles_from_matrix(R, "pok"), [phi, omega, kappa], atol=1e-14)


def test_opk_is_counter_clockwise_xyz():
    omega, phi, kappa = 0.1, 0.2, -3.0
    c, s = np.cos, np.sin
    Rx = np.array([[1, 0, 0], [0, c(omega), -s(omega)], [0, s(omega), c(omega)]])
    Ry = np.array([[c(phi), 0, s(phi)], [0, 1, 0], [-s(phi), 0, c(phi)]])
    Rz = np.array([[c(kappa), -s(kappa), 0], [s(kappa), c(kappa), 0], [0, 0, 1]])
    R = matrix_from_angles([omega, phi, kappa], "opk")
    np.testing.assert_allclose(R, Rx @ Ry @ Rz, atol=1e-15)
    np.testing.assert_allclose(angles_from_matrix(R, "opk"), [omega, phi, kappa], atol=1e-14)


def test_batched_round_trip_and_units():
    rng = np.random.default_rng(0)
    a = rng.uniform(-1.4, 1.4, (50, 3)) * np.array([1, 1, 2])
    for conv in ("pok", "opk"):
        np.testing.assert_allclose(angles_from_matrix(matrix_from_angles(a, conv), conv), a, atol=1e-12)
    assert to_unit(np.pi, "gon") == pytest.approx(200.0)
    assert to_unit(np.pi, "deg") == pytest.approx(180.0)
    assert from_unit(100.0, "gon") == pytest.approx(np.pi / 2)
    with pytest.raises(ResectError, match="angle unit"):
        to_unit(1.0, "grad")
    with pytest.raises(ResectError, match="angle convention"):
        matrix_from_angles([0, 0, 0], "kpo")


def test_gimbal_lock_is_flagged_and_the_matrix_stays_exact():
    R = matrix_from_angles([0.2, np.pi / 2 - 1e-5, 0.3], "pok")
    assert near_gimbal_lock(R, "pok") and not near_gimbal_lock(np.eye(3), "pok")
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)


def test_angle_jacobian_matches_finite_differences():
    R = matrix_from_angles([0.3, -0.4, 1.1], "opk")
    J = angle_jacobian(R, "opk")
    theta = np.array([1e-6, -2e-6, 0.5e-6])
    da = angles_from_matrix(small_rotation(theta) @ R, "opk") - angles_from_matrix(R, "opk")
    np.testing.assert_allclose(J @ theta, da, rtol=1e-4, atol=1e-12)


@pytest.mark.parametrize("convention", ["pok", "opk"])
def test_closed_form_angle_jacobian_equals_central_differences_batched(convention):
    from resect.core.rotation import rotation_jacobian

    rng = np.random.default_rng(7)
    angles = rng.uniform(-1.4, 1.4, (20, 3)) * [1, 1, 2.2]  # κ over ±177°, the middle angle < 81°
    R = matrix_from_angles(angles, convention)
    J = angle_jacobian(R, convention)
    assert J.shape == (20, 3, 3)
    for k in range(len(R)):
        numeric = rotation_jacobian(lambda M: angles_from_matrix(M, convention), R[k])
        np.testing.assert_allclose(J[k], numeric, rtol=1e-6, atol=1e-7)


def test_nearest_rotation_is_proper():
    M = np.diag([1.0, 1.0, -1.0]) + 0.01
    R = nearest_rotation(M)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)


def test_generic_rotation_jacobian_agrees_with_the_angle_jacobian():
    from resect.core.rotation import rotation_jacobian

    R = matrix_from_angles([0.3, -0.4, np.pi - 1e-4], "pok")  # κ next to the ±π wrap
    J = rotation_jacobian(lambda M: angles_from_matrix(M, "pok"), R)
    np.testing.assert_allclose(J, angle_jacobian(R, "pok"), atol=1e-7)
    Jdeg = rotation_jacobian(lambda M: np.degrees(angles_from_matrix(M, "pok")), R, period=360.0)
    np.testing.assert_allclose(Jdeg, np.degrees(J), atol=1e-5)


def test_angle_between_attitudes_is_accurate_for_tiny_and_large_angles():
    from resect.core.rotation import angle_between

    R = matrix_from_angles([0.3, -0.4, 1.1], "opk")
    for theta in (1e-12, 3e-9, 0.2, 3.0):
        axis = np.array([0.48, -0.6, 0.64])  # a unit vector
        assert angle_between(small_rotation(theta * axis) @ R, R) == pytest.approx(theta, rel=1e-9)
    assert angle_between(R, R) == 0.0
