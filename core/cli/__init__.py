"""The ``resect`` command line: a thin adapter over the core API.

One module per command group — :mod:`.solve_command` (``solve``), :mod:`.batch_command`
(``solve-batch``), :mod:`.exchange_commands` (``import …``, ``odm …``),
:mod:`.metadata_commands` (``write-metadata``, ``read-metadata``, ``export``) — over the
shared option builders of :mod:`.options`; :mod:`.app` builds the parser and runs it.
GDAL is loaded only by the metadata commands, when they run.
"""

from .app import main, run

__all__ = ["main", "run"]
