"""Observation weights from a-priori σ, and the σ0 a priori the tests are made against.

The GCP CSV may give image σ (sx, sy) and ground σ (sX, sY, sZ) per point (README, section Input files).  The
weights are scaled to a unit-weight σ0 (:attr:`Weighting.sigma0`, mm, the median image σ
given): P_i = σ0²·Σ_i⁻¹, so the adjustment's σ0 stays an image-space value in mm and equals the
unweighted one when all σ are equal; the variance factor is (σ̂0/σ0)², tested against χ²(r).
Ground σ are propagated into the image weights through the collinearity Jacobian by
:func:`collinearity.adjust` (``ground_cov``, on the same scale: Σ_P/σ0²).

The image σ is *given* by the points' sx, sy or by the ``image_sigma`` option (the command
line's --image-sigma, the plugin's and Processing's image σ); the camera file has no σ field.
Only a given σ is tested against: Baarda's w-test and the χ² test of the variance factor.
Without one the adjustment is unweighted and data snooping uses the a-posteriori σ̂0 (Pope's
τ-test, :mod:`.snooping`); a default σ0 — :data:`DEFAULT_SIGMA_PX` pixel when the camera has a
pixel size, else :data:`DEFAULT_SIGMA_MM` — then only scales what must be compared with image
σ: ground σ, the σ of a-priori elements and RANSAC's default threshold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .errors import ResectError
from .i18n import N_

DEFAULT_SIGMA_PX = 1.0  # a manual click on a well-defined target
DEFAULT_SIGMA_MM = 0.01  # 10 µm: film measured on a comparator or a 10 µm scan


@dataclass(frozen=True)
class Weighting:
    """Weights of all n points (used or not) and the unit-weight σ0 they are scaled to."""

    sigma0: float  # σ0 a priori, mm
    source: str  # "points" (CSV σ), "option" (image_sigma given), "default"
    weights: Optional[np.ndarray]  # (n, 2, 2) or None (unweighted: identity)
    ground_cov: Optional[np.ndarray]  # (n, 3, 3) Σ_P/σ0², or None

    @property
    def given(self) -> bool:
        """The image σ was given (points or option), not assumed: the tests may use it."""
        return self.source != "default"

    @property
    def weighted(self) -> bool:
        return self.weights is not None or self.ground_cov is not None

    def subset(self, mask):
        return (None if self.weights is None else self.weights[mask],
                None if self.ground_cov is None else self.ground_cov[mask])

    def to_dict(self) -> dict:
        return {"sigma0_apriori_mm": self.sigma0, "source": self.source, "given": self.given,
                "weighted": self.weighted,
                "ground_sigma_propagated": self.ground_cov is not None}


def default_sigma(camera) -> float:
    px = camera.mm_per_pixel
    return DEFAULT_SIGMA_PX * px if px else DEFAULT_SIGMA_MM


def weighting(points, camera, image_sigma=None) -> Weighting:
    """Weights from the points' σ columns; ``image_sigma`` (mm) sets one image σ for every point
    that has none (and the σ0 a priori when the file gives none)."""
    if image_sigma is not None:
        if isinstance(image_sigma, bool) or not isinstance(image_sigma, (int, float)) \
                or not math.isfinite(image_sigma) or image_sigma <= 0:
            raise ResectError(N_("image sigma: must be a positive number of mm, got {image_sigma!r}").format(
                                  image_sigma=image_sigma),
                              field="image_sigma")
    s_img = points.photo_sigma(camera)  # (n, 2) mm or None
    n = len(points)
    if s_img is None:
        sigma0 = float(image_sigma) if image_sigma is not None else default_sigma(camera)
        source = "option" if image_sigma is not None else "default"
        weights = None
    else:
        used = points.used
        # the median: one point with a huge σ (weight ~0) must not make σ0 huge
        sigma0 = float(np.median(s_img[used] if used.any() else s_img))
        source = "points"
        ratio = (sigma0 / s_img) ** 2
        weights = np.zeros((n, 2, 2))
        weights[:, 0, 0], weights[:, 1, 1] = ratio[:, 0], ratio[:, 1]
        if np.allclose(ratio, 1.0, rtol=1e-12, atol=0):
            weights = None  # all σ equal: exactly the unweighted adjustment
    ground_cov = None
    if points.ground_sigma is not None and np.any(points.ground_sigma > 0):
        ground_cov = np.zeros((n, 3, 3))
        for k in range(3):
            ground_cov[:, k, k] = (points.ground_sigma[:, k] / sigma0) ** 2  # m² per mm²: Jacobian is mm/m
    return Weighting(sigma0=sigma0, source=source, weights=weights, ground_cov=ground_cov)
