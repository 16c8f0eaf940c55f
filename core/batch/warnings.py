"""The per-image warnings of a batch: what the single solve says about each image, vectorised.

:func:`.api.solve_batch` fills a :class:`BatchWarnings` after the engines have solved the
batch, from what they return (pose, covariance, σ0, residuals) and the ground points, in a
handful of numpy calls over whole chunks of images (no loop over images or points):

``blunder``
    :func:`.snooping.tau_tests`' τ-test per point with the a-posteriori σ̂0 (the batch takes
    no image σ): with the Jacobian A_i of point i at the pose, the cofactor matrix
    Q_xx = Σ/σ̂0² of the engines' covariance Σ and unit weights, Q_vv,i = I − A_i·Q_xx·A_iᵀ
    (2 × 2, the redundancy numbers on its diagonal), T_i = v_iᵀ·Q_vv,i⁻¹·v_i and
    τ_i = √T_i/σ̂0 against the critical value √(r(1 − α0^(2/(r − 2)))) of the redundancy
    r = 2m − 6 (:func:`.snooping.tau_critical_value`; no test below r = 3).  The point with the
    largest τ above it is the suspect, as in the single solve; the others above it are
    "affected".
``poor_fit``
    σ0 above :data:`.thresholds.POOR_FIT_RATIO`·f; the point with the largest |v| named.
``ambiguous``
    3 points (no redundancy), or another minimum within :data:`.thresholds.AMBIGUOUS_COST_RATIO`
    of the best cost among the starts the engines tried (their P3P check counts them).
``gimbal_lock``
    the middle angle of pok or opk within 0.1° of ±90° (:func:`.rotation.near_gimbal_lock`).
``grid_approximation``, ``outlier``
    added by the callers that know them: solving a CRS's control in its map grid
    (:mod:`.frames`), and RANSAC's outliers of the images re-solved robustly (:mod:`.fallback`).

The messages are the single solve's sentences (:meth:`BatchWarnings.notes`), built only when
asked for; the arrays cost a few bytes per image.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from ..collinearity import _camera_side
from ..i18n import N_
from ..results import Note
from ..rotation import angle_names, near_gimbal_lock
from ..snooping import (
    ALPHA0,
    MIN_POINTS_AFTER_REMOVAL,
    MIN_REDUNDANCY_NUMBER,
    Snooping,
    blunder_note_text,
    tau_critical_value,
    tau_noncentrality,
)
from ..thresholds import AMBIGUOUS_COST_RATIO, POOR_FIT_RATIO
from .statuses import CONVERGED

# the warnings a batch row can carry, in the order the notes and the codes are listed
CODES = ("blunder", "poor_fit", "ambiguous", "gimbal_lock", "grid_approximation", "outlier")
BIT = {code: np.uint8(1 << k) for k, code in enumerate(CODES)}
_GIMBAL = (("pok", 1), ("opk", 2))
# images checked together (the temporaries of 4096 images of 20 points stay below 10 MB)
_CHUNK = 4096


@dataclass(frozen=True)
class BatchWarnings:
    """The warnings of B images, one row each (written in place by :func:`fill`).

    ``flags`` (B,) bits of :data:`CODES`; ``suspect`` (B,) the blunder point's column in the
    input (−1: none); ``worst`` (B,) the column of the largest |v| of a poor fit (−1);
    ``rivals`` (B,) other minima within the ambiguity ratio (the engines count them);
    ``gimbal`` (B,) 1 for pok, 2 for opk near gimbal lock; ``focal_length`` and
    ``mm_per_pixel`` (B,) the images' cameras (NaN: no pixel size); ``screened`` (B,) 1 where
    the compiled engine's τ screen found no blunder (the test is skipped there); ``snooping``: the τ-tests
    of the rows with a suspect
    (the numbers of its test, :func:`_snooping` makes the test of them); ``extra``: further
    notes per row (the CRS frame's, RANSAC's), keyed by row; ``replaced``: the rows whose notes
    are all in ``extra`` (solved again by the single solve, :mod:`.fallback`).
    """

    flags: np.ndarray
    suspect: np.ndarray
    worst: np.ndarray
    rivals: np.ndarray
    gimbal: np.ndarray
    focal_length: np.ndarray
    mm_per_pixel: np.ndarray
    screened: np.ndarray
    snooping: Dict[int, tuple] = field(default_factory=dict)
    extra: Dict[int, Tuple[Note, ...]] = field(default_factory=dict)
    replaced: set = field(default_factory=set)

    @classmethod
    def empty(cls, B: int) -> BatchWarnings:
        return cls(flags=np.zeros(B, dtype=np.uint8), suspect=np.full(B, -1, dtype=np.int64),
                   worst=np.full(B, -1, dtype=np.int64), rivals=np.zeros(B, dtype=np.int8),
                   gimbal=np.zeros(B, dtype=np.uint8), focal_length=np.full(B, np.nan),
                   mm_per_pixel=np.full(B, np.nan), screened=np.zeros(B, dtype=np.uint8))

    def __len__(self):
        return len(self.flags)

    def take(self, rows) -> BatchWarnings:
        """The rows ``rows`` (an index array or slice) as a :class:`BatchWarnings` of their own."""
        idx = np.arange(len(self))[rows]
        where = {int(r): k for k, r in enumerate(idx.tolist())}
        return BatchWarnings(self.flags[idx], self.suspect[idx], self.worst[idx], self.rivals[idx],
                             self.gimbal[idx], self.focal_length[idx], self.mm_per_pixel[idx],
                             self.screened[idx],
                             {where[r]: v for r, v in self.snooping.items() if r in where},
                             {where[r]: v for r, v in self.extra.items() if r in where},
                             {where[r] for r in self.replaced if r in where})

    def add(self, row: int, notes: Sequence[Note]) -> None:
        """Append ``notes`` to row ``row`` (their codes set in ``flags``, unknown codes listed too)."""
        if not notes:
            return
        self.extra[row] = self.extra.get(row, ()) + tuple(notes)
        for n in notes:
            if n.code in BIT:
                self.flags[row] |= BIT[n.code]

    def reset(self, row: int) -> None:
        """Forget row ``row``'s warnings: it was solved again, :meth:`add` gives its notes."""
        self.replaced.add(row)
        self.flags[row] = 0
        self.suspect[row] = self.worst[row] = -1
        self.rivals[row] = 0
        self.gimbal[row] = 0
        self.snooping.pop(row, None)
        self.extra.pop(row, None)

    def codes(self) -> np.ndarray:
        """(B,) str: each row's warning codes, ``;``-separated in :data:`CODES` order ("" none).

        One string per distinct combination (np.unique), so linear in B; rows with notes of
        other codes (``extra``) add them after."""
        values, inverse = np.unique(self.flags, return_inverse=True)
        table = np.array([";".join(c for c in CODES if v & BIT[c]) for v in values.tolist()], dtype=object)
        out = table[inverse.reshape(-1)]
        for row, notes in self.extra.items():
            more = [n.code for n in notes if n.code not in BIT]
            if more:
                out[row] = ";".join(dict.fromkeys([*filter(None, out[row].split(";")), *more]))
        return out

    def notes(self, b: int, sigma0: float, n_used: int, ids: Optional[Sequence[str]] = None
              ) -> Tuple[Note, ...]:
        """Row ``b``'s warnings as the single solve words them; ``ids`` the image's point ids in
        input column order (default: the column numbers)."""
        if b in self.replaced:
            return self.extra.get(b, ())
        flags = int(self.flags[b])
        if not flags and b not in self.extra:
            return ()  # most images: nothing to say
        name = (lambda k: str(k)) if ids is None else (lambda k: ids[k])
        out = []
        # in the single solve's order: its checks of the pose, then data snooping
        ambiguous = flags & BIT["ambiguous"]
        if ambiguous and n_used > 3:
            out.append(Note("ambiguous", N_("{n} other pose(s) fit the points almost as well (residual cost "
                                            "within {ratio}×); the geometry does not decide between them: "
                                            "add well-spread control points").format(
                n=int(self.rivals[b]), ratio=f"{AMBIGUOUS_COST_RATIO:g}")))
        if flags & BIT["poor_fit"]:
            worst = name(int(self.worst[b]))
            text = poor_fit_text(sigma0, float(self.focal_length[b]), worst)
            out.append(Note("poor_fit", text, point=worst))
        if ambiguous and n_used == 3:
            out.append(Note("ambiguous", N_("3 control points: no redundancy, the pose is not checked and "
                                            "P3P may have other solutions; add points")))
        for conv, bit in _GIMBAL:
            if self.gimbal[b] & bit:
                names = angle_names(conv)
                out.append(Note("gimbal_lock", N_("{conv}: {second} is within 0.1° of ±90°; {first} and "
                                                  "{third} are poorly defined (the rotation matrix is "
                                                  "exact)").format(
                    conv=conv, first=names[0], second=names[1], third=names[2])))
        if b in self.snooping:
            px = float(self.mm_per_pixel[b])
            s, columns = _snooping(*self.snooping[b])
            s = replace(s, ids=tuple(name(k) for k in columns.tolist()))
            removable = len(columns) - 1 >= MIN_POINTS_AFTER_REMOVAL
            text = blunder_note_text(s, removable, px if np.isfinite(px) else None)
            out.append(Note("blunder", text, point=s.suspect))
        out.extend(self.extra.get(b, ()))
        return tuple(out)


def poor_fit_text(sigma0: float, f: float, worst: str) -> str:
    """The single solve's ``poor_fit`` sentence."""
    return N_("σ0 = {sigma0} mm is far above measuring precision (rays off by {mrad} mrad): the pose is "
              "doubtful; check point {worst} first, the ids, the coordinates and the interior "
              "orientation").format(sigma0=f"{sigma0:.4g}", mrad=f"{1e3 * sigma0 / f:.1f}", worst=worst)


def camera_values(cams, B: int) -> Tuple[np.ndarray, np.ndarray]:
    """(focal length, mm per pixel or NaN) of each image, one lookup per distinct camera."""
    from .cameras import _OneCamera

    def values(c):
        return c.focal_length, (c.mm_per_pixel or np.nan)

    if isinstance(cams, _OneCamera):
        f, px = values(cams.camera)
        return np.full(B, f), np.full(B, px)
    table, index = [], {}
    of = np.array([index.setdefault(id(c), len(index)) for c in cams], dtype=np.int64)
    seen = {}
    for c in cams:
        seen.setdefault(id(c), c)
    table = np.array([values(c) for c in seen.values()], dtype=float).reshape(-1, 2)
    return table[of, 0], table[of, 1]


def screen_table(n: int) -> Tuple[np.ndarray, float]:
    """What the compiled engine's τ screen needs for images of at most ``n`` points: the
    critical value per number of used points m (r = 2m − 6; NaN below 5 points, no test) and
    the least redundancy number tested."""
    return (np.array([_critical(np.array([2 * m - 6]))[0] if m >= 5 else np.nan for m in range(n + 1)]),
            MIN_REDUNDANCY_NUMBER)


def fill(out, xy, P, mask, start: int = 0, stop: Optional[int] = None) -> None:
    """Compute the warnings of ``out``'s rows start … stop − 1 into ``out.checks``.

    ``xy`` (B, n, 2), ``P`` (B, n, 3) and ``mask`` (B, n) as :func:`.api.solve_batch` took them
    (the used points: masked in, finite); ``out.checks.rivals``, ``focal_length`` and
    ``mm_per_pixel`` must be set.  Rows that did not converge get no warning (their status says
    why).
    """
    stop = len(out) if stop is None else stop
    for s in range(start, stop, _CHUNK):
        e = min(stop, s + _CHUNK)
        used = mask[s:e] & np.isfinite(xy[s:e]).all(-1) & np.isfinite(P[s:e]).all(-1)
        _fill_chunk(out, P, used, s, e)


def _fill_chunk(out, P, use, s, e):
    w = out.checks
    ok = out.status[s:e] == CONVERGED
    m = use.sum(1)
    s0 = out.sigma0[s:e]
    f = w.focal_length[s:e]
    flags = np.zeros(e - s, dtype=np.uint8)
    with np.errstate(invalid="ignore"):
        poor = ok & (s0 > POOR_FIT_RATIO * f)
    if poor.any():
        r = np.flatnonzero(poor)
        v = out.residuals[s + r]
        d = np.where(use[r], np.hypot(v[..., 0], v[..., 1]), -1.0)
        w.worst[s + r] = np.argmax(d, 1)
        flags[r] |= BIT["poor_fit"]
    flags[ok & ((m == 3) | ((w.rivals[s:e] > 0) & (m > 3)))] |= BIT["ambiguous"]
    R = out.rotation[s:e]
    for conv, bit in _GIMBAL:
        near = ok & near_gimbal_lock(R, conv)  # NaN rows compare False
        w.gimbal[s:e][near] |= bit
        flags[near] |= BIT["gimbal_lock"]
    # the τ-test per point: from 5 points (r = 4; no test below r = 3)
    # (screened: the compiled engine's τ screen found no blunder there)
    test = ok & (m >= 5) & (s0 > 0) & (w.screened[s:e] == 0)
    if test.all():  # the common case: views, no gathering
        flags[_tau(out, P, use, m, s, slice(s, e))] |= BIT["blunder"]
    elif test.any():
        rows = np.flatnonzero(test)
        flags[rows[_tau(out, P, use[rows], m[rows], s, s + rows)]] |= BIT["blunder"]
    w.flags[s:e] |= flags


def _tau(out, P, u, m, s, sel):
    """τ per point of ``out``'s rows ``sel`` (a slice or rows), ``u`` their used points and ``m``
    their counts → the indices (into ``sel``) of the rows with a suspect.

    The Jacobian of every point at once (:func:`.collinearity.jacobian`'s rows, from the camera
    coordinates by one product with Rᵀ per image), then one stacked (2n × 6)·(6 × 6) product per
    image for A·Q_xx; the 2 × 2 blocks A_i·Q_xx·A_iᵀ are contractions over one axis (einsum is
    fast there, slow when it contracts small axes against a matrix).  The rows with a suspect
    keep their points' numbers for the message (:meth:`BatchWarnings.notes`)."""
    k, n = u.shape
    r = 2 * m - 6
    s0 = out.sigma0[sel]
    v = out.residuals[sel]
    f = out.checks.focal_length[sel][:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        R = out.rotation[sel]
        Rt = np.ascontiguousarray(np.swapaxes(R, 1, 2))  # a view would make the product 3× slower
        # (k, 2n, 6), as collinearity.jacobian; NaN where unused
        A = (_camera_side((P[sel] - out.position[sel][:, None]) @ R, f) @ Rt).reshape(k, 2 * n, 6)
        AQ = A @ out.covariance[sel]  # A·Σ = σ̂0²·A·Q_xx
        scale = 1.0 / (s0 * s0)[:, None]
        diag = np.einsum("bmi,bmi->bm", AQ, A) * scale
        qa, qd = 1.0 - diag[:, 0::2], 1.0 - diag[:, 1::2]  # Q_vv = I − A·Q_xx·Aᵀ (P = I)
        qb = -np.einsum("bni,bni->bn", AQ[:, 0::2], A[:, 1::2]) * scale
        vx, vy = v[..., 0], v[..., 1]
        T = (qd * vx * vx - 2.0 * qb * vx * vy + qa * vy * vy) / (qa * qd - qb * qb)
        ok = u & (qa > MIN_REDUNDANCY_NUMBER) & (qd > MIN_REDUNDANCY_NUMBER)
        tau = np.where(ok, np.sqrt(np.maximum(T, 0.0)), -1.0) / s0[:, None]
    crit = _critical(r)
    j = np.argmax(tau, 1)  # untested points hold a negative τ
    hit = np.flatnonzero(tau[np.arange(k), j] > crit)
    if hit.size:
        rows = np.arange(len(out))[sel][hit]
        w = out.checks
        w.suspect[rows] = j[hit]
        block = (np.where(ok[hit], tau[hit], np.nan), v[hit], qa[hit], qb[hit], qd[hit], u[hit], s0[hit],
                 r[hit], crit[hit])
        w.snooping.update((row, (block, t)) for t, row in enumerate(rows.tolist()))
    return hit


_CRITICAL: Dict[int, float] = {}


def _critical(r):
    """The τ-test's critical value per redundancy (one computation per distinct r)."""
    values = np.unique(r)
    for x in values.tolist():
        if x not in _CRITICAL:
            _CRITICAL[x] = tau_critical_value(x)
    table = np.array([_CRITICAL[x] for x in values.tolist()])
    return table[np.searchsorted(values, r)]


def _snooping(block, t):
    """Row ``t`` of a block of :func:`_tau` as :func:`.snooping.tau_tests` builds its
    :class:`.snooping.Snooping` (points named by their column) → (Snooping, the columns)."""
    tau, v, qa, qb, qd, u, s0, r, crit = (x[t] for x in block)
    cols = np.flatnonzero(u)
    s0, r = float(s0), int(r)
    red = np.stack([qa[cols], qd[cols]], -1)  # the redundancy numbers: diag(Q_vv·P), P = I
    with np.errstate(invalid="ignore", divide="ignore"):
        denom = np.sqrt(np.where(red > MIN_REDUNDANCY_NUMBER, red, np.nan))
        delta0 = tau_noncentrality(r, ALPHA0)
        test = Snooping(tuple(str(c) for c in cols.tolist()), v[cols] / (s0 * denom), red,
                        delta0 * s0 / denom, float(crit), ALPHA0, s0, "tau", r, delta0, tau[cols])
    return test, cols


__all__ = ["BIT", "CODES", "BatchWarnings", "camera_values", "fill", "screen_table"]
