"""Resect's headless core: numpy + pyproj (GDAL only in ``metadata``), never Qt or qgis.

The public API is flat, in the manner of ``scipy.spatial.transform``::

    from resect.core import Camera, read_csv, solve, to_dict

:func:`solve` is the single-image entry point, :func:`solve_batch` its vectorised twin for
many images; both return results whose conventions the README states.
"""

from .batch import BatchResult, solve_batch
from .camera import Camera, Distortion
from .control import ControlPoints, parse_csv, read_csv
from .errors import ResectError
from .priors import Prior
from .report import to_dict, to_json, to_text
from .results import Note, Resection
from .solver import solve
from .version import __version__

__all__ = [
    "BatchResult",
    "Camera",
    "ControlPoints",
    "Distortion",
    "Note",
    "Prior",
    "Resection",
    "ResectError",
    "__version__",
    "parse_csv",
    "read_csv",
    "solve",
    "solve_batch",
    "to_dict",
    "to_json",
    "to_text",
]
