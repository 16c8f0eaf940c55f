"""Session-wide test settings for both suites (core and plugin)."""

import gc
import importlib.util
import os
import sys

import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

_STATUS = {"exit": 0}

if importlib.util.find_spec("pytest_qgis") is not None:

    @pytest.fixture(autouse=True, scope="session")
    def _garbage_collected_before_qgis_exits(qgis_app):
        """Collect the session's garbage while QGIS (and the GDAL it set up) still lives.

        Objects left in reference cycles — a GDAL dataset held by an exception's traceback
        frames, say — were otherwise freed by a later collection, after pytest-qgis's
        ``exitQgis()``, where GDAL's destructors segfault.  Depending on ``qgis_app``, this
        fixture is torn down just before it."""
        yield
        gc.collect()


def pytest_sessionfinish(session, exitstatus):
    _STATUS["exit"] = int(exitstatus)


@pytest.hookimpl(tryfirst=True)
def pytest_unconfigure(config):
    """Leave before QGIS tears its application down.

    With pytest-qgis installed a QgsApplication lives for the whole session; QGIS 3.22 can
    crash (segfault) while it is destroyed at interpreter exit, after every test has passed and
    the summary is printed, which would turn a green run red.  The exit status is pytest's own.
    """
    if "qgis.core" in sys.modules:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_STATUS["exit"])
