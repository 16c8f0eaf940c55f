"""What the window writes out of a solve: the report (file, clipboard) and the image's metadata.

The report is the core's report dict as the result panel holds it; the metadata are written
by the core's writer (:func:`resect.core.metadata.write_metadata`), which never touches the
pixels and says what it wrote where, which :func:`describe_written` turns into one line for
the message bar.
"""

from __future__ import annotations

import json
import os

from qgis.PyQt.QtWidgets import QFileDialog

from ..core import ResectError
from ..core.atomic import write_text_atomic
from .compat import MSG_CRITICAL, MSG_SUCCESS, MSG_WARNING
from .i18n import tr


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
        try:
            written = write_metadata(path, report)
        except ResectError as exc:
            self._notify(str(exc), MSG_CRITICAL)
            return None
        except OSError as exc:
            self._notify(tr("Cannot write the metadata of {0}: {1}").format(path, exc), MSG_CRITICAL)
            return None
        self._notify(tr("Metadata written: {0}").format(describe_written(written, path)), MSG_SUCCESS,
                     duration=10)
        return written


def metadata_writer():
    """``resect.core.metadata.write_metadata``, imported when first needed (GDAL, pyexiv2)."""
    from ..core.metadata import write_metadata

    return write_metadata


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
        skipped = [f"{s.get('part')} ({s.get('why')})" for s in written.get("skipped", [])]
        if skipped:
            text += " — " + tr("skipped: {0}").format("; ".join(skipped))
        if written.get("notes"):
            text += " — " + "; ".join(str(n) for n in written["notes"])
        return text
    if isinstance(written, dict):
        return "; ".join(f"{k}: {v}" for k, v in written.items())
    if isinstance(written, (list, tuple)):
        return "; ".join(str(v) for v in written)
    return str(written)
