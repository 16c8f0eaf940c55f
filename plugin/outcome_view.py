"""What the window shows of a solve, computed from the core's outcome (no Qt here).

The core gives residuals v = observed − computed in photo millimetres (x right, y up) and a
report dict; the window shows them per pair (by the plugin's pair keys, which the solve job
lists in the order of its points):

- residuals in image pixels, along the photo axes with the core's signs (vx right, vy up):
  v_px = v_mm / pixel size of that axis, and their length;
- each point's gross-error test as the core's data snooping reports it (the report's
  ``snooping`` section: the τ-test per point, or Baarda's w-test per coordinate, whose larger
  |w| stands for the point) and its flag, which follows the core: the one *suspect* (the
  largest statistic above the critical value: one test at a time), the others above it only
  *affected* (one blunder spreads over every residual), points *left out* by RANSAC (robust
  mode) or *removed* by iterated snooping; the report's own per-residual ``flag`` when it has
  one, else derived from its snooping section the same way;
- the flagged points sorted for the Result tab (the blunder first) and the warnings sorted
  the same way;
- the exaggeration of the residual vectors drawn on the image (a round factor within
  [1, :data:`MAX_EXAGGERATION`]) — none at all without redundancy, where the residuals are zero
  by construction and their direction is rounding noise — the vectors themselves (−v: from the
  measured point towards where the solution puts it) and what the scale bar stands for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

SUSPECT, AFFECTED, OUTLIER, REMOVED, PROPOSED = "suspect", "affected", "outlier", "removed", "proposed"
# flags that name a culprit (drawn as suspects on both canvases); "affected" is not one of them
CULPRIT_FLAGS = (SUSPECT, OUTLIER, REMOVED, PROPOSED)
# the order of the Result tab: the blunder first, then the points left out, then the affected
FLAG_ORDER = {SUSPECT: 0, REMOVED: 1, OUTLIER: 2, PROPOSED: 3, AFFECTED: 4}
# the core's point warnings that carry a flag
WARNING_FLAGS = {"blunder": SUSPECT, "blunder_removed": REMOVED, "outlier": OUTLIER}
# residual vectors are never drawn more than this many times longer than they are: beyond it a
# residual is below any measuring precision and its vector would draw noise as meaning
MAX_EXAGGERATION = 10000


@dataclass(frozen=True)
class PointTest:
    """A point's gross-error test as the table shows it."""

    w: Optional[float]  # the point's statistic: τ, or the larger |w| of its coordinates (None: not tested)
    critical: Optional[float]  # the test's critical value
    flag: Optional[str] = None  # SUSPECT, AFFECTED, OUTLIER, REMOVED, PROPOSED or None
    note: Optional[str] = None  # the message of the core's warning naming the point, if any
    symbol: str = "w"  # "w" or "τ"

    @property
    def flagged(self) -> bool:
        """A culprit: the suspect, or a point left out (not one merely affected by another's error)."""
        return self.flag in CULPRIT_FLAGS


@dataclass(frozen=True)
class OutcomeView:
    residuals: dict = field(default_factory=dict)  # pair key -> (vx, vy, |v|) in pixels
    tests: dict = field(default_factory=dict)  # pair key -> PointTest
    exaggeration: int = 1  # residual vectors are drawn this many times longer (0: none)
    redundancy: Optional[int] = None  # 2·n − 6 (None: unknown)

    @property
    def suspects(self) -> frozenset:
        return frozenset(k for k, t in self.tests.items() if t.flagged)

    @property
    def affected(self) -> frozenset:
        return frozenset(k for k, t in self.tests.items() if t.flag == AFFECTED)

    @property
    def no_redundancy(self) -> bool:
        return self.redundancy is not None and self.redundancy <= 0


def residuals_px(residuals_mm, pixel_size, keys) -> dict:
    """key -> (vx, vy, |v|) in pixels from the core's (n, 2) residuals in photo mm."""
    v = np.asarray(residuals_mm, dtype=float).reshape(-1, 2) / np.asarray(pixel_size, dtype=float)
    length = np.hypot(v[:, 0], v[:, 1])
    return {key: (float(v[k, 0]), float(v[k, 1]), float(length[k])) for k, key in enumerate(keys)}


def _finite(value) -> Optional[float]:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _statistic(row) -> Optional[float]:
    """A snooping row's statistic: its τ per point, else the larger |w| of its two coordinates."""
    tau = _finite(row.get("tau"))
    if tau is not None:
        return tau
    ws = [abs(w) for w in (_finite(row.get("wx")), _finite(row.get("wy"))) if w is not None]
    return max(ws) if ws else None


def _snooping_flags(report: dict, statistics: dict, critical) -> dict:
    """id -> flag from the snooping: the report's per-residual ``flag`` where it has that key,
    else the named blunder (the snooping's suspect, else a blunder warning's point, else the
    largest statistic above the critical value) and the others above the critical value."""
    residuals = report.get("residuals") or []
    if any("flag" in r for r in residuals):
        return {r.get("id"): r.get("flag") for r in residuals if r.get("flag")}
    snooping = report.get("snooping") or {}
    above = {pid: s for pid, s in statistics.items() if critical is not None and s > critical}
    suspect = snooping.get("suspect")
    if suspect is None:
        named = [n.get("point") for n in report.get("warnings") or [] if n.get("code") == "blunder"]
        suspect = named[0] if named else (max(above, key=above.get) if above else None)
    out = {pid: AFFECTED for pid in above if pid != suspect}
    if suspect is not None:
        out[suspect] = SUSPECT
    for pid in snooping.get("removed") or []:
        out[pid] = REMOVED
    return out


def point_tests(report: dict, ids, keys) -> dict:
    """key -> :class:`PointTest` from the report's data snooping, its flags and its point warnings."""
    by_id = dict(zip(ids, keys))
    snooping = report.get("snooping") or {}
    critical = _finite(snooping.get("critical_value"))
    symbol = "τ" if snooping.get("statistic") == "tau" else "w"
    statistics = {}
    for row in snooping.get("points") or []:
        stat = _statistic(row)
        if row.get("id") in by_id and stat is not None:
            statistics[row["id"]] = stat
    flags = _snooping_flags(report, statistics, critical)
    notes = {}
    for note in report.get("warnings") or []:
        pid, flag = note.get("point"), WARNING_FLAGS.get(note.get("code"))
        if pid in by_id and flag is not None:
            notes.setdefault(pid, note.get("message", ""))
            if flag != SUSPECT or pid not in flags:
                flags[pid] = flag
    for pid in (report.get("ransac") or {}).get("outliers") or []:
        flags.setdefault(pid, OUTLIER)
    out = {}
    for pid in set(statistics) | {p for p in flags if p in by_id}:
        out[by_id[pid]] = PointTest(statistics.get(pid), critical, flags.get(pid), notes.get(pid), symbol)
    return out


def flagged_points(report: dict) -> list:
    """The points the Result tab names, blunder first: [{"id", "flag", "statistic", "critical",
    "symbol", "note"}] sorted by flag (suspect, removed, left out, affected), then by statistic."""
    ids = [r.get("id") for r in report.get("residuals") or []]
    if not ids:
        ids = [p.get("id") for p in (report.get("snooping") or {}).get("points") or []]
    tests = point_tests(report, ids, ids)
    rows = [{"id": pid, "flag": t.flag, "statistic": t.w, "critical": t.critical, "symbol": t.symbol,
             "note": t.note} for pid, t in tests.items() if t.flag]
    return sorted(rows, key=lambda r: (FLAG_ORDER.get(r["flag"], 9), -(r["statistic"] or 0.0),
                                       ids.index(r["id"]) if r["id"] in ids else 0))


def sorted_warnings(report: dict) -> list:
    """The report's warnings with the ones naming a culprit first (in :func:`flagged_points`'s
    order), the others after them as the core gives them."""
    warnings = list(report.get("warnings") or [])
    order = {r["id"]: k for k, r in enumerate(flagged_points(report))}

    def rank(item):
        k, note = item
        if note.get("code") in WARNING_FLAGS and note.get("point") in order:
            return (0, order[note["point"]], k)
        return (1, 0, k)

    return [note for _, note in sorted(enumerate(warnings), key=rank)]


def redundancy_of(report: dict) -> Optional[int]:
    """The adjustment's redundancy: the snooping's, else 2·n − 6 of the used points; None unknown."""
    r = (report.get("snooping") or {}).get("redundancy")
    if isinstance(r, (int, float)) and math.isfinite(r):
        return int(r)
    n = report.get("n_used")
    return 2 * int(n) - 6 if isinstance(n, int) else None


def nice_exaggeration(longest_px, image_px):
    """A round factor (1, 2, 5 × 10^k) that draws the longest residual up to 10 % of the image,
    at most :data:`MAX_EXAGGERATION`."""
    if not (longest_px and math.isfinite(longest_px) and longest_px > 0 and image_px):
        return 1
    raw = min(0.1 * image_px / longest_px, MAX_EXAGGERATION)
    if raw <= 1:
        return 1
    exp = math.floor(math.log10(raw))
    for m in (5, 2, 1):
        if m * 10**exp <= raw:
            return int(m * 10**exp)
    return int(10**exp)


def clamp_exaggeration(factor) -> int:
    """The analyst's factor within [1, MAX_EXAGGERATION] (0: automatic)."""
    factor = int(factor or 0)
    return 0 if factor <= 0 else min(factor, MAX_EXAGGERATION)


def view_of(outcome, image_size=None, exaggeration: int = 0) -> OutcomeView:
    """The view of a solve outcome (``job.keys``, ``job.camera``, ``result``, ``report``).

    ``exaggeration`` 0 chooses the factor from the longest residual and the image's larger side;
    without redundancy there are no vectors (factor 0) whatever was asked.
    """
    residuals = residuals_px(outcome.result.residuals, outcome.job.camera.pixel_size, outcome.job.keys)
    tests = point_tests(outcome.report, outcome.result.ids, outcome.job.keys)
    redundancy = redundancy_of(outcome.report)
    exaggeration = clamp_exaggeration(exaggeration)
    if redundancy is not None and redundancy <= 0:
        exaggeration = 0
    elif not exaggeration:
        longest = max((r[2] for r in residuals.values()), default=0.0)
        exaggeration = nice_exaggeration(longest, max(image_size or (1, 1)))
    return OutcomeView(residuals, tests, exaggeration, redundancy)


def culprits_of(outcome) -> tuple:
    """(ids, keys, |v| in pixels) of the points a robust solve left out (RANSAC's outliers, the
    points iterated snooping removed), in the job's order; |v| is how far each one's image point
    is from where that pose puts its ground point."""
    tests = point_tests(outcome.report, outcome.result.ids, outcome.job.keys)
    residuals = residuals_px(outcome.result.residuals, outcome.job.camera.pixel_size, outcome.job.keys)
    picked = [(pid, key) for pid, key in zip(outcome.result.ids, outcome.job.keys)
              if key in tests and tests[key].flag in (OUTLIER, REMOVED)]
    return (tuple(p for p, _ in picked), tuple(k for _, k in picked),
            tuple(residuals[k][2] for _, k in picked))


def with_proposed(view: OutcomeView, keys) -> OutcomeView:
    """``view`` with the pairs ``keys`` flagged as the culprits a robust solve proposes to leave out."""
    tests = dict(view.tests)
    for key in keys:
        old = tests.get(key)
        if old is None or not old.flagged:
            tests[key] = PointTest(old.w if old else None, old.critical if old else None, PROPOSED,
                                   old.note if old else None, old.symbol if old else "w")
    return OutcomeView(view.residuals, tests, view.exaggeration, view.redundancy)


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
