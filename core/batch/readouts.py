"""Read-outs of many poses at once, for the writers of batch results.

:meth:`.results.PoseAccessors.angles_std` forms the full 6 × 6 covariance of the elements and
inverts one 3 × 3 matrix per image through LAPACK: about 10 µs an image, more than the solve.
:func:`batch_angles_std` returns the same numbers (to rounding) from the 3 × 3 angle block
only, the inverse in closed form.
"""

from __future__ import annotations

import numpy as np

from ..rotation import check_convention, to_unit


def batch_angles_std(rotation, covariance, convention: str = "pok", unit: str = "rad") -> np.ndarray:
    """σ of the angles of ``convention`` for B poses: √diag(J Σθθ Jᵀ), (B, 3) in ``unit``.

    J = M⁻¹ is :func:`.rotation.angle_jacobian` (M's columns: the rotation axes of the three
    angles in the ground frame — ``opk``: e_x, Rx(ω)e_y, R e_z; ``pok``: −e_y, Ry(−φ)e_x,
    R e_z), its inverse by cross products: the rows of M⁻¹ are (m1 × m2, m2 × m0, m0 × m1) / det M.
    Σθθ: the rotation block of the covariance over [Xs, Ys, Zs, θx, θy, θz].  Rows without a pose
    (NaN) give NaN; at gimbal lock too (as the angles are flagged there).

    Parameters
    ----------
    rotation : ndarray, shape (B, 3, 3)
    covariance : ndarray, shape (B, 6, 6)
    convention : {"pok", "opk"}
    unit : {"rad", "deg", "gon"}
    """
    check_convention(convention)
    R = np.asarray(rotation, dtype=float)
    R = np.where(np.all(np.isfinite(R), axis=(-2, -1))[..., None, None], R, np.eye(3))
    z = R[..., :, 2]  # R e_z: the κ axis in both conventions
    m0 = np.zeros(z.shape)
    m1 = np.zeros(z.shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        if convention == "opk":
            c = np.hypot(z[..., 1], z[..., 2])
            m0[..., 0] = 1.0
            m1[..., 1], m1[..., 2] = z[..., 2] / c, -z[..., 1] / c
        else:
            c = np.hypot(z[..., 0], z[..., 2])
            m0[..., 1] = -1.0
            m1[..., 0], m1[..., 2] = z[..., 2] / c, -z[..., 0] / c
        r0, r1, r2 = np.cross(m1, z), np.cross(z, m0), np.cross(m0, m1)
        det = np.einsum("...i,...i->...", m0, r0)
        J = np.stack([r0, r1, r2], axis=-2) / det[..., None, None]
        S = np.asarray(covariance, dtype=float)[..., 3:, 3:]
        var = ((J @ S) * J).sum(axis=-1)  # diag(J S Jᵀ); a third of einsum's time on (B, 3, 3)
    return to_unit(np.sqrt(np.abs(var)), unit)
