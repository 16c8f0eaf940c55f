"""Compile the core's message catalogue resources/i18n/core/resect_<lang>.po to its .mo.

The core (no Qt) reads its translations with Python's :mod:`gettext`; this script is its
msgfmt, so that Debian's gettext package is not needed.  It also lists what the catalogue
lacks: every literal the core passes to ``_("…")`` or ``N_("…")`` (core/, found with
:mod:`ast`) must be a msgid, and every msgid must have a translation.

Run: ``.venv/bin/python resources/i18n/compile_core_catalogue.py [--check | --update]``;
``--check`` writes nothing and exits 1 when a string of the core is missing from a .po, a
msgstr is empty or a .mo is not the compilation of its .po; ``--update`` first rewrites each
.po with the core's strings in file order (translations kept, new ones empty, unused ones
dropped).
"""

from __future__ import annotations

import ast
import struct
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CORE = ROOT / "core"
CATALOGUE = ROOT / "resources" / "i18n" / "core"
MARKERS = ("_", "N_")


def _unquote(text):
    return ast.literal_eval(text)


def parse_po(path: Path) -> dict:
    """{msgid: msgstr} of a .po file (the header under the empty msgid); no plural forms."""
    entries, msgid, msgstr, field = {}, None, None, None

    def flush():
        if msgid is not None:
            entries[msgid] = msgstr or ""

    for raw in Path(path).read_text(encoding="utf-8").splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("msgid "):
            flush()
            msgid, msgstr, field = _unquote(line[6:]), None, "id"
        elif line.startswith("msgstr "):
            msgstr, field = _unquote(line[7:]), "str"
        elif line.startswith('"'):
            if field == "id":
                msgid += _unquote(line)
            else:
                msgstr += _unquote(line)
    flush()
    return entries


def mo_bytes(entries: dict) -> bytes:
    """The GNU .mo file of ``entries`` (sorted msgids, no hash table), empty msgstrs left out."""
    items = sorted((k.encode("utf-8"), v.encode("utf-8")) for k, v in entries.items() if v)
    n = len(items)
    ids_start = 7 * 4
    strs_start = ids_start + 8 * n
    data_start = strs_start + 8 * n
    ids, strs, offsets_id, offsets_str = b"", b"", [], []
    for k, _v in items:
        offsets_id.append((len(k), data_start + len(ids)))
        ids += k + b"\0"
    for _k, v in items:
        offsets_str.append((len(v), data_start + len(ids) + len(strs)))
        strs += v + b"\0"
    out = struct.pack("<7I", 0x950412DE, 0, n, ids_start, strs_start, 0, data_start)
    out += b"".join(struct.pack("<2I", *o) for o in offsets_id)
    out += b"".join(struct.pack("<2I", *o) for o in offsets_str)
    return out + ids + strs


def extract(root: Path = CORE) -> dict:
    """{text: "path:line"} of every literal passed to ``_`` / ``N_`` under ``root``."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and getattr(node.func, "id", None) in MARKERS and node.args
                    and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
                out.setdefault(node.args[0].value, f"{path.relative_to(ROOT)}:{node.lineno}")
    return out


def _quote(text):
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def write_po(po: Path, entries: dict) -> None:
    """Rewrite ``po`` with the core's strings (file order), keeping its header and translations."""
    header = entries.get("", "Content-Type: text/plain; charset=UTF-8\n")
    out = ['msgid ""', "msgstr " + _quote(header), ""]
    for text, where in extract().items():
        out += [f"#: {where}", "msgid " + _quote(text), "msgstr " + _quote(entries.get(text, "")), ""]
    po.write_text("\n".join(out), encoding="utf-8")


def problems(po: Path) -> list:
    """What is wrong with one catalogue: missing strings, empty translations, a stale .mo."""
    entries = parse_po(po)
    out = [f"{po.name}: not in the catalogue ({where}): {text!r}"
           for text, where in extract().items() if text not in entries]
    out += [f"{po.name}: no translation: {k!r}" for k, v in entries.items() if k and not v]
    mo = po.with_suffix(".mo")
    if not mo.is_file() or mo.read_bytes() != mo_bytes(entries):
        out.append(f"{mo.name}: not the compilation of {po.name}")
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    check = "--check" in argv
    found = []
    for po in sorted(CATALOGUE.glob("*.po")):
        if "--update" in argv:
            write_po(po, parse_po(po))
        if not check:
            po.with_suffix(".mo").write_bytes(mo_bytes(parse_po(po)))
        found += problems(po)
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
