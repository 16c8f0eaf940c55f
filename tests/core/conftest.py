"""Shared fixtures for the core tests."""

import os

import pytest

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
