"""Exterior-orientation elements known beforehand: fixed, or observed a priori with a σ.

A GNSS-measured centre, a known flying height, an IMU attitude: each element (Xs, Ys, Zs and
the three angles of a stated convention) may be *fixed* (σ = 0: it is not adjusted) or enter
the adjustment as a *pseudo-observation* with its σ.  :func:`collinearity.adjust` takes a
:class:`Prior` and uses three things from it: the pseudo-observation rows and weights, the
basis of the directions the fixed elements leave free, and the exact re-imposition of the
fixed values after every step (a fixed angle is exact, not merely linearised).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Mapping, Optional

import numpy as np

from .errors import ResectError
from .i18n import N_
from .rotation import (
    angle_jacobian,
    angle_names,
    angles_from_matrix,
    check_convention,
    from_unit,
    matrix_from_angles,
)

POSITION = ("Xs", "Ys", "Zs")


@dataclass(frozen=True)
class Prior:
    """Exterior-orientation elements known beforehand, for :func:`~.solver.solve`'s ``prior``.

    Build it with :meth:`from_mapping` (element names, degrees) or from arrays directly.

    Parameters
    ----------
    values : array_like, shape (6,)
        [Xs, Ys, Zs, a1, a2, a3]: the centre in the control's coordinates (m) and the three
        angles of ``convention`` in radians, in that convention's order; NaN where not known.
    sigmas : array_like, shape (6,)
        0 fixes the element (it is not adjusted, and stays exact), a positive σ makes it a
        pseudo-observation with that σ (m, rad); NaN leaves it free.
    convention : {"pok", "opk"}, optional
        The convention of the angles; default ``pok``.

    Raises
    ------
    ResectError
        An unknown convention (:meth:`from_mapping`: also an unknown element or a σ < 0).

    Examples
    --------
    A known flying height, fixed:

    >>> from pathlib import Path
    >>> import resect
    >>> from resect.core import Camera, Prior, read_csv, solve
    >>> textbook = Path(resect.__file__).parent / "resources" / "examples" / "textbook"
    >>> prior = Prior.from_mapping({"Zs": 7570.0})
    >>> prior.fixed.tolist()
    [False, False, True, False, False, False]
    >>> result = solve(read_csv(textbook / "gcps.csv"), Camera.from_json(textbook / "camera.json"),
    ...                prior=prior)
    >>> float(result.position[2]), float(result.position_std[2])
    (7570.0, 0.0)
    """

    values: np.ndarray
    sigmas: np.ndarray
    convention: str = "pok"

    def __post_init__(self):
        v = np.array(self.values, dtype=float).reshape(6)
        s = np.array(self.sigmas, dtype=float).reshape(6)
        s = np.where(np.isnan(v), np.nan, s)
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "sigmas", s)
        check_convention(self.convention)

    @classmethod
    def from_mapping(cls, items: Mapping, convention: str = "pok", unit: str = "deg") -> Optional[Prior]:
        """``{"Zs": (1500.0, 0.05), "Xs": 812.4, "kappa": (90.0, 0.0)}``: (value, σ) or a bare value
        (fixed).  Angles and their σ in ``unit`` of ``convention``.  None for an empty mapping."""
        if not items:
            return None
        names = POSITION + angle_names(convention)
        values = np.full(6, np.nan)
        sigmas = np.full(6, np.nan)
        for key, spec in items.items():
            if key not in names:
                raise ResectError(N_("prior: unknown element {key!r} (use {values})").format(
                                      key=key, values=', '.join(names)), field=key)
            value, sigma = (spec, 0.0) if np.isscalar(spec) else tuple(spec)
            value, sigma = float(value), float(sigma)
            if not (math.isfinite(value) and math.isfinite(sigma) and sigma >= 0):
                raise ResectError(N_("prior: {key} needs a finite value and a σ ≥ 0, got {spec!r}").format(
                                      key=key, spec=spec), field=key)
            k = names.index(key)
            if k >= 3:
                value, sigma = float(from_unit(value, unit)), float(from_unit(sigma, unit))
            values[k], sigmas[k] = value, sigma
        return cls(values, sigmas, convention)

    # ------------------------------------------------------------------ properties
    @property
    def fixed(self) -> np.ndarray:
        return self.sigmas == 0

    @property
    def soft(self) -> np.ndarray:
        return self.sigmas > 0

    @property
    def n_soft(self) -> int:
        return int(self.soft.sum())

    def shifted(self, origin) -> Prior:
        """The same prior for a solving frame whose origin is ``origin`` (centre values shifted)."""
        v = self.values.copy()
        v[:3] = v[:3] - np.asarray(origin, dtype=float)
        return replace(self, values=v)

    def scaled(self, sigma_unit: float) -> Prior:
        """σ expressed relative to the σ of unit weight (weights σ_unit²/σ², like the images')."""
        return replace(self, sigmas=self.sigmas / sigma_unit)

    # ------------------------------------------------------------------ adjustment hooks
    def impose(self, R, C):
        """(R, C) with every fixed element set to its value exactly."""
        C = np.array(C, dtype=float)
        fx = self.fixed
        C[fx[:3]] = self.values[:3][fx[:3]]
        if fx[3:].any():
            a = angles_from_matrix(R, self.convention)
            a[fx[3:]] = self.values[3:][fx[3:]]
            R = matrix_from_angles(a, self.convention)
        return np.asarray(R, dtype=float), C

    def _rows(self, R):
        """d(element)/d[C, θ] for all six elements (6, 6)."""
        A = np.zeros((6, 6))
        A[:3, :3] = np.eye(3)
        A[3:, 3:] = angle_jacobian(R, self.convention)
        return A

    def basis(self, R) -> Optional[np.ndarray]:
        """Orthonormal basis (6, k) of the parameter directions the fixed elements leave free."""
        fx = self.fixed
        if not fx.any():
            return None
        K = self._rows(R)[fx]
        _, s, Vt = np.linalg.svd(K)
        rank = int(np.sum(s > 1e-12 * max(s[0], 1e-300)))
        return Vt[rank:].T

    def pseudo(self, R, C):
        """Rows (m, 6), residuals (m,) value − current and weights (m,) of the soft elements."""
        soft = self.soft
        A = self._rows(R)[soft]
        current = np.concatenate([np.asarray(C, dtype=float), angles_from_matrix(R, self.convention)])
        d = (self.values - current)[soft]
        angle = np.arange(6)[soft] >= 3
        d = np.where(angle, (d + np.pi) % (2 * np.pi) - np.pi, d)  # wrap angle differences
        return A, d, 1.0 / self.sigmas[soft] ** 2
