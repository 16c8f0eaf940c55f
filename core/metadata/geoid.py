"""Orthometric heights above the EGM96 geoid, for the metadata fields that mean "sea level".

EXIF ``GPSAltitude`` is defined against sea level, and DJI's ``drone-dji:AbsoluteAltitude`` and
Pix4D read heights above the EGM96 geoid; the report's ``position_wgs84.h`` is the WGS 84
ellipsoidal height.  H = h − N, N the EGM96 geoid undulation interpolated by PROJ in its
15′ grid (``egm96_15.gtx``, Debian's proj-data; ``us_nga_egm96_15.tif`` in PROJ-data).

The grid is looked up on disk only — PROJ's data folders, ``PROJ_DATA``/``PROJ_LIB``, the user
folder and /usr/share/proj — and given to PROJ by its absolute path, so nothing is ever
downloaded.  Without the grid :func:`egm96` returns None and the callers say so and leave the
sea-level fields as they were: an ellipsoidal height is never written there.
"""

from __future__ import annotations

import functools
import math
import os
from typing import Optional, Tuple

from ..i18n import N_

GRID_NAMES = ("egm96_15.gtx", "us_nga_egm96_15.tif")
MODEL = "EGM96"


def _folders():
    out = []
    try:
        from pyproj import datadir
        out.extend(datadir.get_data_dir().split(os.pathsep))
        try:
            out.append(datadir.get_user_data_dir())
        except Exception:  # noqa: BLE001 - older pyproj or an unwritable home
            pass
    except Exception:  # noqa: BLE001 - pyproj without its data folder
        pass
    for var in ("PROJ_DATA", "PROJ_LIB"):
        out.extend(p for p in os.environ.get(var, "").split(os.pathsep) if p)
    out.append("/usr/share/proj")
    return out


@functools.lru_cache(maxsize=1)
def grid_path() -> Optional[str]:
    """The absolute path of the EGM96 grid on this machine, or None."""
    for folder in _folders():
        for name in GRID_NAMES:
            path = os.path.join(folder, name)
            if os.path.isfile(path):
                return os.path.abspath(path)
    return None


@functools.lru_cache(maxsize=1)
def _transformer():
    path = grid_path()
    if path is None:
        return None
    from pyproj import Transformer
    # lat, lon (degrees), h → lat, lon, h + N: vgridshift adds multiplier × the grid's undulation
    return Transformer.from_pipeline(
        "+proj=pipeline +step +proj=axisswap +order=2,1 +step +proj=unitconvert +xy_in=deg +xy_out=rad "
        f"+step +proj=vgridshift +grids={path} +multiplier=1 "
        "+step +proj=unitconvert +xy_in=rad +xy_out=deg +step +proj=axisswap +order=2,1")


def undulation(lat: float, lon: float) -> Optional[float]:
    """N (metres) of EGM96 at (lat, lon) in degrees, or None without the grid."""
    t = _transformer()
    if t is None:
        return None
    try:
        _, _, n = t.transform(lat, lon, 0.0, errcheck=True)
    except Exception:  # noqa: BLE001 - PROJ cannot interpolate here: no height rather than a wrong one
        return None
    return float(n) if math.isfinite(n) else None


def egm96(lat: float, lon: float, h: float) -> Optional[Tuple[float, float, str]]:
    """(H = h − N, N, a description of the model) or None when the grid is missing."""
    n = undulation(lat, lon)
    if n is None:
        return None
    return h - n, n, f"{MODEL} geoid ({os.path.basename(grid_path())}, PROJ)"


def missing_note() -> str:
    return (N_("no {model} geoid grid ({grids}; Debian: apt install proj-data): the sea-level altitudes "
               "(EXIF GPSAltitude, drone-dji:AbsoluteAltitude) were left as they were").format(
                model=MODEL, grids=" or ".join(GRID_NAMES)))
