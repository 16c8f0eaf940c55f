"""What a solve returns: the :class:`Resection` and its report :class:`Note` s (a leaf module).

Kept apart from the solver so that the diagnostics, the CRS solve and the batch engine can build
notes and read results without importing the solver.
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


@dataclass(frozen=True)
class Resection:
    """A solved exterior orientation.

    ``position`` and ``rotation`` are in the solving frame (the control's own Cartesian
    coordinates unless a CRS frame says otherwise); ``covariance`` is over
    [Xs, Ys, Zs, θx, θy, θz], θ a small rotation of R on the ground side (R' = exp([θ]×)·R),
    so it does not depend on an angle convention; :meth:`angles_covariance` converts it.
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

    @property
    def position_std(self) -> np.ndarray:
        return np.sqrt(np.abs(np.diag(self.covariance)[:3]))

    def angles(self, convention: str = "pok", unit: str = "rad") -> np.ndarray:
        """Attitude angles in the order of :func:`rotation.angle_names` (φ, ω, κ for pok)."""
        return to_unit(angles_from_matrix(self.rotation, convention), unit)

    def elements_covariance(self, convention: str = "pok") -> np.ndarray:
        """6×6 covariance of [Xs, Ys, Zs, a1, a2, a3] with the angles of ``convention`` in rad."""
        return elements_covariance(self.covariance, self.rotation, convention)

    def angles_std(self, convention: str = "pok", unit: str = "rad") -> np.ndarray:
        return to_unit(np.sqrt(np.abs(np.diag(self.elements_covariance(convention))[3:])), unit)

    def correlation(self, convention: str = "pok") -> np.ndarray:
        cov = self.elements_covariance(convention)
        s = np.sqrt(np.abs(np.diag(cov)))
        with np.errstate(invalid="ignore", divide="ignore"):
            return cov / np.outer(s, s)

    def parameter_names(self, convention: str = "pok"):
        return ("Xs", "Ys", "Zs") + angle_names(convention)
