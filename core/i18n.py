"""The core's message catalogue: gettext, no Qt; English unless a language is chosen.

Two kinds of text go through it:

* the text report's labels, headings and sentences, translated when the report is formatted
  (:func:`_`);
* the sentences of the report's warnings (:class:`~.results.Note`) and of the errors
  (:class:`~.errors.ResectError`).  These are built in English, marked with :func:`N_` so the
  catalogue knows them, and stay English in the objects: the report JSON's
  ``warnings[].message`` is a contract other programs parse, and tests match the errors.
  They are translated where a person reads them (the text report, the command line's stderr)
  by :func:`translate_message`, which finds the template an English sentence was formatted
  from and formats its translation with the same values.

The language: :func:`set_language` (the QGIS plugin passes its locale; every spelling of
Simplified Chinese — ``zh-Hans``, ``zh_Hans``, ``zh-CN``, ``zh_CN.UTF-8`` — gives ``zh_CN``),
or, for the command line, :func:`language_from_environment` (``RESECT_LANG``, then
``LANGUAGE``, ``LC_ALL``, ``LANG``).  Without either the core speaks English, byte for byte
the text it had before the catalogue.

The catalogue: resources/i18n/core/resect_<lang>.po, compiled to the .mo next to it by
resources/i18n/compile_core_catalogue.py.
"""

from __future__ import annotations

import gettext
import os
import re
import string
import unicodedata
from functools import lru_cache
from pathlib import Path

CATALOGUE_DIR = Path(__file__).resolve().parents[1] / "resources" / "i18n" / "core"
DOMAIN = "resect"
SIMPLIFIED_CHINESE = "zh_CN"
_TRADITIONAL = ("hant", "tw", "hk", "mo")
ENVIRONMENT = ("RESECT_LANG", "LANGUAGE", "LC_ALL", "LANG")

_current = gettext.NullTranslations()
_language = ""


def translation_name(locale: str) -> str:
    """The catalogue a locale code asks for: ``zh_CN`` for every spelling of Simplified
    Chinese, '' for Traditional Chinese (no catalogue of its own: English rather than
    Simplified characters) and for C/POSIX, else the code with ``_`` (``pt-BR`` → ``pt_BR``)."""
    code = (locale or "").split(":")[0].split(".")[0].split("@")[0].strip().replace("-", "_")
    parts = [p for p in code.split("_") if p]
    if not parts or parts[0].upper() in ("C", "POSIX"):
        return ""
    language, rest = parts[0].lower(), [p.lower() for p in parts[1:]]
    if language == "zh":
        return "" if any(p in _TRADITIONAL for p in rest) else SIMPLIFIED_CHINESE
    return "_".join([language] + [p.upper() if len(p) == 2 else p.capitalize() for p in rest])


def catalogue_path(locale: str):
    """The compiled catalogue for ``locale`` (the whole name, then its language), or None."""
    name = translation_name(locale)
    for candidate in (name, name.split("_")[0]):
        path = CATALOGUE_DIR / f"{DOMAIN}_{candidate}.mo"
        if candidate and path.is_file():
            return path
    return None


def set_language(locale) -> str:
    """Speak ``locale`` from now on (None or '' or an unknown language: English).

    Returns the catalogue chosen (``zh_CN``), or '' for English.
    """
    global _current, _language
    path = catalogue_path(locale or "")
    if path is None:
        _current, _language = gettext.NullTranslations(), ""
    else:
        with open(path, "rb") as fh:
            _current = gettext.GNUTranslations(fh)
        _language = path.stem[len(DOMAIN) + 1:]
    _templates.cache_clear()
    return _language


def language() -> str:
    """The catalogue in use ('' for English)."""
    return _language


def language_from_environment(environ=None) -> str:
    """The first of ``RESECT_LANG``, ``LANGUAGE``, ``LC_ALL``, ``LANG`` that is set."""
    environ = os.environ if environ is None else environ
    for name in ENVIRONMENT:
        if environ.get(name):
            return environ[name]
    return ""


def _(text: str) -> str:
    """``text`` in the current language (unchanged in English or without a translation)."""
    return _current.gettext(text)


def N_(text: str) -> str:
    """Mark ``text`` for the catalogue without translating it (warnings and errors stay English
    where they are built; :func:`translate_message` translates them where they are read)."""
    return text


def pad(text: str, width: int, align: str = "<") -> str:
    """``format(text, align + str(width))`` counting wide (CJK) characters as two columns, so
    translated column headings stay over their columns; ASCII text: exactly ``format``."""
    extra = sum(1 for c in text if unicodedata.east_asian_width(c) in "WF")
    return format(text, f"{align}{max(width - extra, 0)}")


_FIELD = re.compile(r"\{([^{}:!]*)(![rsa])?(:[^{}]*)?\}")


@lru_cache(maxsize=1)
def _templates():
    """[(regex of an English template, its translation without format specs)] for every
    catalogue entry with ``{…}`` placeholders, the longest templates first."""
    catalog = getattr(_current, "_catalog", {})
    out = []
    for msgid, msgstr in catalog.items():
        if not isinstance(msgid, str) or "{" not in msgid or not msgstr or msgid == msgstr:
            continue
        pattern, names, k = [], [], 0
        try:
            fields = list(string.Formatter().parse(msgid))
        except ValueError:
            continue
        for literal, field, _spec, _conv in fields:
            pattern.append(re.escape(literal))
            if field is not None:
                name = field or str(k)
                k += 1
                if name in names:  # the same value twice: the same text twice
                    pattern.append(f"(?P=f{names.index(name)})")
                    continue
                # a value may be empty (an optional clause such as " (and 2 other points)")
                pattern.append(f"(?P<f{len(names)}>.*?)")
                names.append(name)
        out.append((re.compile("".join(pattern), re.S), names, _FIELD.sub(
            lambda m: "{" + (m.group(1) or "") + "}", msgstr), msgid))
    out.sort(key=lambda t: -len(t[3]))
    return out


def translate_message(message: str) -> str:
    """An English sentence built from a catalogue template (:func:`N_` ``.format(…)``) in the
    current language: the exact entry, else the first template it matches, formatted with the
    values found in the sentence; else the sentence unchanged."""
    if not _language or not message:
        return message
    direct = _current.gettext(message)
    if direct != message:
        return direct
    for regex, names, translated, _msgid in _templates():
        m = regex.fullmatch(message)
        if m is None:
            continue
        # a value may itself be a sentence of the catalogue (a reason, a kind of pattern)
        values = {name: translate_message(m.group(f"f{i}")) for i, name in enumerate(names)}
        positional = [values[n] for n in names if n.isdigit()]
        try:
            return translated.format(*positional, **{n: v for n, v in values.items() if not n.isdigit()})
        except (IndexError, KeyError, ValueError):
            continue
    return message
