"""Shared fixtures for the core tests."""

import importlib.util
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# pytest-qgis (installed in the full environment) starts a QgsApplication even for core tests
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")


@pytest.fixture(autouse=True)
def english_reports(monkeypatch):
    """The command line speaks the user's language (RESECT_LANG, LANG, ...): the tests pin
    English, whatever the machine's locale (and whatever language an earlier test chose)."""
    from resect.core.i18n import set_language

    monkeypatch.setenv("RESECT_LANG", "C")
    set_language(None)


@pytest.fixture()
def no_network():
    """PROJ must not fetch grids (there is no network, and the tests must not depend on one)."""
    import pyproj

    before = pyproj.network.is_network_enabled()
    pyproj.network.set_network_enabled(False)
    yield
    pyproj.network.set_network_enabled(before)


@pytest.fixture()
def chinese():
    """The core's catalogue in Simplified Chinese for one test, English again after it."""
    from resect.core import i18n

    assert i18n.set_language("zh_CN") == "zh_CN"
    yield
    i18n.set_language(None)


@pytest.fixture(scope="session")
def catalogue_compiler():
    """resources/i18n/compile_core_catalogue.py as a module (it is a script, not in the package)."""
    spec = importlib.util.spec_from_file_location(
        "compile_core_catalogue", ROOT / "resources" / "i18n" / "compile_core_catalogue.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
