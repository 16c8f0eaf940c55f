"""Translations: one context ("Resect"), .qm files in resources/i18n, the QGIS user locale.

Every user-visible string goes through :func:`tr` with a literal first argument, so that
resources/i18n/update_translations.py finds them all and writes resources/i18n/resect_<locale>.ts.

The locale comes as QGIS or the system spells it, and Chinese is spelled many ways: QGIS ships
its own Simplified Chinese as ``zh-Hans`` (its language list, its ``locale/userLocale``), the
system says ``zh_CN`` (or ``zh_SG``, ``zh_CN.UTF-8``), others write ``zh-CN``, ``zh_Hans`` or
``zh-Hans-CN``.  :func:`translation_name` maps every one of them to the one Simplified Chinese
translation, ``zh_CN``; Traditional Chinese (``zh-Hant``, ``zh_TW``, ``zh_HK``, ``zh_MO``) has
no translation of its own and stays English rather than showing Simplified characters.
"""

from __future__ import annotations

import os
from typing import Optional

from qgis.core import QgsSettings
from qgis.PyQt.QtCore import QCoreApplication, QLocale, QTranslator

from ..core.i18n import set_language as set_core_language
from ..core.i18n import translate_message
from .resources import I18N_DIR

CONTEXT = "Resect"


def tr(text: str) -> str:
    """Translate ``text`` in the plugin's context (the installed translator, else unchanged)."""
    return QCoreApplication.translate(CONTEXT, text)


def core_text(message) -> str:
    """A core error's (or warning's, or note's) sentence in the language the core speaks, which
    :func:`install_translator` set with the plugin's: the core builds them in English (the report
    JSON keeps them so), its catalogue translates them with their values where they are shown."""
    return translate_message(str(message))


def qgis_locale() -> str:
    """The locale QGIS uses for its interface: the override in the settings, else the system's."""
    settings = QgsSettings()
    override = settings.value("locale/overrideFlag", False, type=bool)
    # the same rule as QgsApplication: the user locale only when the override flag is set
    name = settings.value("locale/userLocale", "", type=str) if override else ""
    return name or QLocale.system().name()


SIMPLIFIED_CHINESE = "zh_CN"
_TRADITIONAL = ("hant", "tw", "hk", "mo")


def translation_name(locale: str) -> str:
    """The translation a locale code asks for: ``zh_CN`` for every spelling of Simplified
    Chinese, '' for Traditional Chinese, else the code with ``_`` (``pt-BR`` → ``pt_BR``)."""
    code = (locale or "").split(".")[0].split("@")[0].strip().replace("-", "_")
    parts = [p for p in code.split("_") if p]
    if not parts:
        return ""
    language, rest = parts[0].lower(), [p.lower() for p in parts[1:]]
    if language == "zh":
        return "" if any(p in _TRADITIONAL for p in rest) else SIMPLIFIED_CHINESE
    return "_".join([language] + [p.upper() if len(p) == 2 else p.capitalize() for p in rest])


def qm_path(locale: str) -> Optional[str]:
    """The .qm file for ``locale`` (the whole name, then its language: pt_BR, then pt), or None."""
    name = translation_name(locale)
    for candidate in (name, name.split("_")[0]):
        path = os.path.join(I18N_DIR, f"resect_{candidate}.qm")
        if candidate and os.path.exists(path):
            return path
    return None


def install_translator(locale: Optional[str] = None) -> Optional[QTranslator]:
    """Load and install the translator for ``locale`` (default: QGIS's); None when not needed.

    The core's own catalogue (its text report and messages) follows the same locale."""
    locale = locale or qgis_locale()
    set_core_language(locale)
    path = qm_path(locale)
    if path is None:
        return None
    translator = QTranslator()
    if not translator.load(path):
        return None
    QCoreApplication.installTranslator(translator)
    return translator


def remove_translator(translator: Optional[QTranslator]) -> None:
    set_core_language(None)
    if translator is not None:
        QCoreApplication.removeTranslator(translator)
