"""What the window writes out of a solve: the report (file, clipboard) and the image's metadata.

The report is the core's report dict as the result panel holds it; the metadata are written
by the core's writer (:func:`resect.core.metadata.write_metadata`), which never touches the
pixels and says what it wrote where: :func:`written_html` turns that into the Result tab's
metadata panel (every part and where it went, what was skipped and why, the notes), and
:func:`describe_written` into the message bar's short line.  Before writing, the image's
metadata are read (:func:`resect.core.metadata.reader.read_metadata`): a write over an
orientation already there says so, and whether the values changed.
"""

from __future__ import annotations

import html
import json
import os

import numpy as np
from qgis.PyQt.QtWidgets import QFileDialog

from ..core import ResectError
from ..core.atomic import write_text_atomic
from .compat import MSG_CRITICAL, MSG_SUCCESS, MSG_WARNING
from .i18n import core_text, tr


class ReportOutputs:
    """The result panel's buttons: copy the report, save its JSON, write the image's metadata.

    ``result`` is the :class:`~.result_widget.ResultWidget`; ``image_path()`` the image shown;
    ``notify(text, level, duration=…)`` the message bar; ``parent`` the file dialogs' parent.
    """

    def __init__(self, result, image_path, notify, parent=None):
        self._result = result
        self._image_path = image_path
        self._notify = notify
        self._parent = parent

    def copy_report(self):
        self._result.copy_to_clipboard()
        if self._result.current_text():
            self._notify(tr("Report copied to the clipboard"), MSG_SUCCESS, duration=3)

    def ask_save_report(self):
        image = self._image_path()
        base = os.path.splitext(image)[0] + ".resect.json" if image else ""
        path, _ = QFileDialog.getSaveFileName(self._parent, tr("Save the report JSON"), base,
                                              tr("JSON (*.json)"))
        if path:
            self.save_report(path)

    def save_report(self, path):
        report = self._result.current_report()
        if report is None:
            self._notify(tr("Nothing solved yet"), MSG_WARNING)
            return False
        write_text_atomic(path, json.dumps(report, indent=2, ensure_ascii=False) + "\n")
        self._notify(tr("Report written to {0}").format(path), MSG_SUCCESS)
        return True

    def write_metadata(self):
        """The core's metadata writer; tells where it wrote what.  Never touches pixels."""
        report = self._result.current_report()
        path = self._image_path()
        if report is None or not path:
            self._notify(tr("Solve first: there is no orientation to write"), MSG_WARNING)
            return None
        try:
            write_metadata = metadata_writer()
        except ImportError as exc:
            self._notify(tr("The metadata writer is not available: {0}").format(exc), MSG_CRITICAL)
            return None
        before = previous_orientation(path)
        try:
            written = write_metadata(path, report)
        except ResectError as exc:
            self._notify(core_text(exc), MSG_CRITICAL)
            return None
        except OSError as exc:
            self._notify(tr("Cannot write the metadata of {0}: {1}").format(path, exc), MSG_CRITICAL)
            return None
        again = before is not None
        same = again and same_orientation(before, report)
        self._result.show_metadata(written_html(written, path, again, same))
        line = describe_written(written, path)
        if again:
            line = (tr("written again, the same values as before: {0}") if same
                    else tr("written again, replacing the orientation that was there: {0}")).format(line)
        self._notify(tr("Metadata written: {0}").format(line), MSG_SUCCESS, duration=10)
        return written


def metadata_writer():
    """``resect.core.metadata.write_metadata``, imported when first needed (GDAL, pyexiv2)."""
    from ..core.metadata import write_metadata

    return write_metadata


def previous_orientation(path):
    """The Resect orientation the image's metadata already hold, or None (none, or unreadable)."""
    try:
        from ..core.metadata.reader import read_metadata

        return read_metadata(path).get("resect")
    except (ImportError, ResectError, OSError, ValueError):
        return None


def same_orientation(before: dict, report: dict) -> bool:
    """The metadata's orientation is the report's (centre to 0.1 mm, rotation to 1e-9)."""
    try:
        return bool(np.allclose(before["position"], report["position"], rtol=0, atol=1e-4)
                    and np.allclose(before["rotation_matrix"], report["rotation_matrix"], rtol=0, atol=1e-9))
    except (KeyError, TypeError, ValueError):
        return False


def written_html(written, image_path, again=False, same=False) -> str:
    """The metadata panel: a line per part written (where), per part skipped (why), the notes."""
    esc = _esc
    name = os.path.basename(image_path)
    if again:
        head = (tr("Written again to {0}: the image already had this orientation (same values).") if same
                else tr("Written again to {0}: the orientation already in the image was replaced."))
    else:
        head = tr("Written to {0} (the pixels are untouched).")
    rows = [f"<p>{esc(head).format('<b>' + esc(name) + '</b>')}</p>"]
    if isinstance(written, dict) and "written" in written:
        items = [f"<li><b>{esc(w.get('part', ''))}</b> → {esc(w.get('where') or w.get('path') or '')}</li>"
                 for w in written.get("written", [])]
        rows.append("<ul style='margin:0'>" + "".join(items) + "</ul>" if items else
                    f"<p>{esc(tr('nothing written'))}</p>")
        skipped = [f"<li><b>{esc(s.get('part', ''))}</b>: {esc(core_text(s.get('why', '')))}</li>"
                   for s in written.get("skipped", [])]
        if skipped:
            rows.append(f"<p>{esc(tr('Skipped:'))}</p><ul style='margin:0'>" + "".join(skipped) + "</ul>")
        if written.get("backup"):
            rows.append(f"<p>{esc(tr('Original kept as {0}').format(written['backup']))}</p>")
        notes = [f"<li>{esc(core_text(n))}</li>" for n in written.get("notes", [])]
        if notes:
            rows.append(f"<p>{esc(tr('Notes:'))}</p><ul style='margin:0'>" + "".join(notes) + "</ul>")
    else:
        rows.append(f"<p>{esc(describe_written(written, image_path))}</p>")
    return "".join(rows)


def _esc(text):
    return html.escape(str(text), quote=False)


def describe_written(written, image_path):
    """A readable line from the core writer's summary ({"written": [{"part", "path", "where"}], ...})."""
    if written is None:
        return image_path
    if isinstance(written, (str, os.PathLike)):
        return os.fspath(written)
    if isinstance(written, dict) and "written" in written:
        parts = [f"{w.get('part', '')}: {w.get('where') or w.get('path')}"
                 for w in written.get("written", [])]
        text = "; ".join(parts) or tr("nothing")
        skipped = [f"{s.get('part')} ({core_text(s.get('why'))})" for s in written.get("skipped", [])]
        if skipped:
            text += " — " + tr("skipped: {0}").format("; ".join(skipped))
        if written.get("notes"):
            text += " — " + "; ".join(core_text(n) for n in written["notes"])
        return text
    if isinstance(written, dict):
        return "; ".join(f"{k}: {v}" for k, v in written.items())
    if isinstance(written, (list, tuple)):
        return "; ".join(str(v) for v in written)
    return str(written)
