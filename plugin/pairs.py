"""A pair: one image measurement linked to one ground control point (no Qt here).

``col``/``row`` are pixel coordinates with the origin at the top-left corner of the top-left
pixel (the first pixel's centre is 0.5, 0.5); ``X``, ``Y``, ``Z`` are in the control layer's
CRS; ``role`` is the core's ``control`` / ``unused`` / ``check``.  ``key`` identifies the pair
inside the plugin (ids can be edited); ``fid`` is the control feature it came from, if any.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Optional

from ..core import ControlPoints
from ..core.control import CHECK, CONTROL, ROLES, UNUSED

__all__ = ["CHECK", "CONTROL", "Pair", "ROLES", "UNUSED", "pairs_from_dicts", "to_control_points"]


@dataclass(frozen=True)
class Pair:
    key: int
    pid: str
    col: float
    row: float
    X: float
    Y: float
    Z: float
    role: str = CONTROL
    fid: Optional[int] = None

    def moved(self, col: float, row: float) -> Pair:
        return replace(self, col=float(col), row=float(row))

    def with_(self, **changes) -> Pair:
        return replace(self, **changes)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> Pair:
        role = str(data.get("role", CONTROL))
        fid = data.get("fid")
        return cls(key=int(data["key"]), pid=str(data["pid"]), col=float(data["col"]),
                   row=float(data["row"]), X=float(data["X"]), Y=float(data["Y"]), Z=float(data["Z"]),
                   role=role if role in ROLES else CONTROL, fid=None if fid is None else int(fid))

    @property
    def complete(self) -> bool:
        """All six numbers finite: the core can use it."""
        return all(math.isfinite(v) for v in (self.col, self.row, self.X, self.Y, self.Z))


def pairs_from_dicts(items) -> list:
    """Pairs from the project's JSON; entries that cannot be read are skipped."""
    out = []
    for item in items or []:
        try:
            out.append(Pair.from_dict(item))
        except (KeyError, TypeError, ValueError):
            continue
    return out


def to_control_points(pairs) -> ControlPoints:
    """The core's control point set (pixel unit) from the complete pairs, in table order."""
    pairs = [p for p in pairs if p.complete]
    return ControlPoints(ids=[p.pid for p in pairs],
                         image=[(p.col, p.row) for p in pairs] or [],
                         ground=[(p.X, p.Y, p.Z) for p in pairs] or [],
                         unit="px", roles=[p.role for p in pairs])
