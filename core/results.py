"""What a solve returns: the :class:`Resection` and its report :class:`Note` s (a leaf module).

Kept apart from the solver so that the diagnostics, the CRS solve and the batch engine can build
notes and read results without importing the solver.  :class:`PoseAccessors` holds the
read-outs a single result and a batch result share (standard deviations, angles, their
covariance), written once over an optional leading batch axis.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Optional, Tuple

import numpy as np

from .camera import Camera
from .rotation import angle_names, angles_from_matrix, elements_covariance, to_unit

if TYPE_CHECKING:  # annotations only: the solver's parts import this module
    from .collinearity import Adjustment
    from .pyramid import PyramidResult

PARAMETERS = ("Xs", "Ys", "Zs", "phi", "omega", "kappa")


@dataclass(frozen=True)
class Note:
    """A warning in the report: a machine-readable ``code``, a sentence, the point if any."""

    code: str
    message: str
    point: Optional[str] = None

    def to_dict(self):
        return {"code": self.code, "message": self.message, "point": self.point}


class PoseAccessors:
    """Angles and standard deviations from ``rotation`` and ``covariance`` (over [Xs, Ys, Zs,
    θx, θy, θz], θ a small rotation on the ground side), shared by :class:`Resection` and
    :class:`.batch.BatchResult`: one pose (3, 3) and (6, 6), or B of them (B, 3, 3) and (B, 6, 6),
    every result then with the leading batch axis."""

    __slots__ = ()

    @property
    def position_std(self) -> np.ndarray:
        """Standard deviations of Xs, Ys, Zs, (3,) or (B, 3)."""
        return np.sqrt(np.abs(np.diagonal(self.covariance, axis1=-2, axis2=-1)[..., :3]))

    def angles(self, convention: str = "pok", unit: str = "rad") -> np.ndarray:
        """Attitude angles in the order of :func:`rotation.angle_names` (φ, ω, κ for pok)."""
        return to_unit(angles_from_matrix(self.rotation, convention), unit)

    def elements_covariance(self, convention: str = "pok") -> np.ndarray:
        """6×6 covariance of [Xs, Ys, Zs, a1, a2, a3] with the angles of ``convention`` in rad.

        A batch's rows without a pose (NaN rotation) stay NaN: their rotation is replaced by the
        identity for the angle Jacobian only, so the inversion inside never sees a NaN."""
        R = self.rotation
        R = np.where(np.all(np.isfinite(R), (-2, -1))[..., None, None], R, np.eye(3))
        return elements_covariance(self.covariance, R, convention)

    def angles_std(self, convention: str = "pok", unit: str = "rad") -> np.ndarray:
        """Standard deviations of the angles of ``convention``, (3,) or (B, 3)."""
        cov = self.elements_covariance(convention)
        return to_unit(np.sqrt(np.abs(np.diagonal(cov, axis1=-2, axis2=-1)[..., 3:])), unit)


@dataclass(frozen=True)
class Resection(PoseAccessors):
    """A solved exterior orientation.

    ``position`` and ``rotation`` are in the solving frame (the control's own Cartesian
    coordinates unless a CRS frame says otherwise); ``covariance`` is over
    [Xs, Ys, Zs, θx, θy, θz], θ a small rotation of R on the ground side (R' = exp([θ]×)·R),
    so it does not depend on an angle convention; :meth:`elements_covariance` converts it.
    """

    method: str
    ids: Tuple[str, ...]
    roles: Tuple[str, ...]
    position: np.ndarray
    rotation: np.ndarray
    covariance: np.ndarray
    sigma0: float
    residuals: np.ndarray  # (n, 2) observed − computed, photo mm, every point (used or not)
    converged: bool
    iterations: int
    camera: Camera
    pyramid: Optional[PyramidResult] = None
    adjustment: Optional[Adjustment] = None
    warnings: Tuple[Note, ...] = ()
    alternatives: Tuple[Tuple[np.ndarray, np.ndarray], ...] = ()  # other (R, C) solutions, n = 3
    extras: dict = field(default_factory=dict)  # further report sections (CRS, attitude, snooping, …)

    @property
    def n_points(self) -> int:
        return len(self.ids)

    @property
    def used(self) -> np.ndarray:
        return np.array([r == "control" for r in self.roles], dtype=bool)

    @property
    def check_mask(self) -> np.ndarray:
        return np.array([r == "check" for r in self.roles], dtype=bool)

    @property
    def n_used(self) -> int:
        return int(self.used.sum())

    def correlation(self, convention: str = "pok") -> np.ndarray:
        cov = self.elements_covariance(convention)
        s = np.sqrt(np.abs(np.diag(cov)))
        with np.errstate(invalid="ignore", divide="ignore"):
            return cov / np.outer(s, s)

    def parameter_names(self, convention: str = "pok"):
        return ("Xs", "Ys", "Zs") + angle_names(convention)
