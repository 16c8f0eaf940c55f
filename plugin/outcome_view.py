"""What the window shows of a solve, computed from the core's outcome (no Qt here).

The core gives residuals v = observed − computed in photo millimetres (x right, y up) and a
report dict; the window shows them per pair (by the plugin's pair keys, which the solve job
lists in the order of its points):

- residuals in image pixels, along the photo axes with the core's signs (vx right, vy up):
  v_px = v_mm / pixel size of that axis, and their length;
- the w-test of each point (Baarda's data snooping, the report's ``snooping`` section): the
  larger |w| of its two image coordinates, flagged above the critical value, and flagged as
  well when a warning of the core names the point as a blunder or an outlier;
- the exaggeration of the residual vectors drawn on the image (a round factor), the vectors
  themselves (−v: from the measured point towards where the solution puts it) and what the
  scale bar stands for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

SUSPECT_CODES = ("blunder", "blunder_removed", "outlier", "suspect")  # the core's point warnings


@dataclass(frozen=True)
class PointTest:
    """A point's w-test as the table shows it."""

    w: Optional[float]  # the larger |w| of the point's two image coordinates (None: not tested)
    critical: Optional[float]  # the test's critical value
    flagged: bool
    note: Optional[str] = None  # the message of the core's warning naming the point, if any


@dataclass(frozen=True)
class OutcomeView:
    residuals: dict = field(default_factory=dict)  # pair key -> (vx, vy, |v|) in pixels
    tests: dict = field(default_factory=dict)  # pair key -> PointTest
    exaggeration: int = 1  # residual vectors are drawn this many times longer

    @property
    def suspects(self) -> frozenset:
        return frozenset(k for k, t in self.tests.items() if t.flagged)


def residuals_px(residuals_mm, pixel_size, keys) -> dict:
    """key -> (vx, vy, |v|) in pixels from the core's (n, 2) residuals in photo mm."""
    v = np.asarray(residuals_mm, dtype=float).reshape(-1, 2) / np.asarray(pixel_size, dtype=float)
    length = np.hypot(v[:, 0], v[:, 1])
    return {key: (float(v[k, 0]), float(v[k, 1]), float(length[k])) for k, key in enumerate(keys)}


def point_tests(report: dict, ids, keys) -> dict:
    """key -> :class:`PointTest` from the report's data snooping and its point warnings."""
    by_id = dict(zip(ids, keys))
    out = {}
    snooping = report.get("snooping") or {}
    critical = snooping.get("critical_value")
    for row in snooping.get("points") or []:
        key = by_id.get(row.get("id"))
        ws = [abs(w) for w in (row.get("wx"), row.get("wy")) if w is not None and math.isfinite(w)]
        if key is None or not ws:
            continue
        w = max(ws)
        out[key] = PointTest(w, critical, critical is not None and w > critical)
    for note in report.get("warnings", []):
        key = by_id.get(note.get("point"))
        if key is not None and note.get("code") in SUSPECT_CODES:
            previous = out.get(key)
            out[key] = PointTest(previous.w if previous else None, None, True, note.get("message", ""))
    return out


def nice_exaggeration(longest_px, image_px):
    """A round factor (1, 2, 5 × 10^k) that draws the longest residual up to 10 % of the image."""
    if not (longest_px and math.isfinite(longest_px) and longest_px > 0 and image_px):
        return 1
    raw = 0.1 * image_px / longest_px
    if raw <= 1:
        return 1
    exp = math.floor(math.log10(raw))
    for m in (5, 2, 1):
        if m * 10**exp <= raw:
            return int(m * 10**exp)
    return int(10**exp)


def view_of(outcome, image_size=None, exaggeration: int = 0) -> OutcomeView:
    """The view of a solve outcome (``job.keys``, ``job.camera``, ``result``, ``report``).

    ``exaggeration`` 0 chooses the factor from the longest residual and the image's larger side.
    """
    residuals = residuals_px(outcome.result.residuals, outcome.job.camera.pixel_size, outcome.job.keys)
    tests = point_tests(outcome.report, outcome.result.ids, outcome.job.keys)
    if not exaggeration:
        longest = max((r[2] for r in residuals.values()), default=0.0)
        exaggeration = nice_exaggeration(longest, max(image_size or (1, 1)))
    return OutcomeView(residuals, tests, exaggeration)


def residual_vector(residual, exaggeration) -> Optional[tuple]:
    """The vector drawn for a residual (vx, vy, …) in pixels: −v × exaggeration (right, up); or None."""
    if residual is None or not exaggeration:
        return None
    return -residual[0] * exaggeration, -residual[1] * exaggeration


def bar_residual_px(bar_screen_px, map_units_per_screen_px, map_units_per_image_px, exaggeration):
    """The residual in image pixels a bar ``bar_screen_px`` long stands for, or None (no vectors)."""
    if not (exaggeration and map_units_per_screen_px and map_units_per_image_px):
        return None
    return bar_screen_px * map_units_per_screen_px / map_units_per_image_px / exaggeration
