"""Translations: one context ("Resect"), .qm files in resources/i18n, the QGIS user locale.

Every user-visible string goes through :func:`tr` with a literal first argument, so that
resources/i18n/update_translations.py finds them all and writes resources/i18n/resect_<locale>.ts.
"""

from __future__ import annotations

import os
from typing import Optional

from qgis.core import QgsSettings
from qgis.PyQt.QtCore import QCoreApplication, QLocale, QTranslator

from .resources import I18N_DIR

CONTEXT = "Resect"


def tr(text: str) -> str:
    """Translate ``text`` in the plugin's context (the installed translator, else unchanged)."""
    return QCoreApplication.translate(CONTEXT, text)


def qgis_locale() -> str:
    """The locale QGIS uses for its interface: the override in the settings, else the system's."""
    settings = QgsSettings()
    override = settings.value("locale/overrideFlag", False, type=bool)
    # the same rule as QgsApplication: the user locale only when the override flag is set
    name = settings.value("locale/userLocale", "", type=str) if override else ""
    return name or QLocale.system().name()


def qm_path(locale: str) -> Optional[str]:
    """The .qm file for ``locale`` (zh_CN, then zh), or None (English needs none)."""
    for name in (locale, locale.split("_")[0]):
        path = os.path.join(I18N_DIR, f"resect_{name}.qm")
        if name and os.path.exists(path):
            return path
    return None


def install_translator(locale: Optional[str] = None) -> Optional[QTranslator]:
    """Load and install the translator for ``locale`` (default: QGIS's); None when not needed."""
    path = qm_path(locale or qgis_locale())
    if path is None:
        return None
    translator = QTranslator()
    if not translator.load(path):
        return None
    QCoreApplication.installTranslator(translator)
    return translator


def remove_translator(translator: Optional[QTranslator]) -> None:
    if translator is not None:
        QCoreApplication.removeTranslator(translator)
