"""The camera of the image shown: pre-filled, remembered, loaded from and saved to a camera JSON.

A new image gets the camera remembered for that file (:mod:`.persistence`), else what its
EXIF says (focal length, pixel size; :mod:`.exif`), else a request to enter it.  Whatever the
analyst types or loads is remembered for the image.  The camera's validation is the core's.
"""

from __future__ import annotations

import json
import os

from qgis.PyQt.QtWidgets import QFileDialog

from ..core import Camera, ResectError
from ..core.atomic import write_text_atomic
from . import persistence
from .compat import MSG_CRITICAL, MSG_SUCCESS, MSG_WARNING
from .exif import read_exif_camera
from .i18n import core_text, tr


class CameraActions:
    """The camera of ``inputs`` for the image ``image_path()`` of size ``image_size()``.

    ``notify(text, level)`` is the message bar, ``changed()`` re-solves and saves the project
    entry, ``parent`` is the file dialogs' parent.
    """

    def __init__(self, inputs, image_path, image_size, notify, changed, parent=None):
        self._inputs = inputs
        self._image_path = image_path
        self._image_size = image_size
        self._notify = notify
        self._changed = changed
        self._parent = parent

    def prefill(self, path):
        """The camera of a newly opened image: remembered for it, else from its EXIF."""
        remembered = persistence.remembered_camera(path)
        if remembered:
            self._inputs.set_camera(remembered, tr("Camera: remembered for this image"))
            return
        exif = read_exif_camera(path) or {}
        sources = exif.get("sources") or []
        if "focal_length" in exif or "pixel_size" in exif:
            current = self._inputs.camera_dict(None)
            current.update({k: exif[k] for k in ("focal_length", "pixel_size") if k in exif})
            self._inputs.set_camera(current, tr("Camera: from the image's EXIF ({0})").format(
                ", ".join(sources)))
            self.remember()
        else:
            self._inputs.camera_source.setText(tr("No camera EXIF in this image: enter the camera or load a "
                                                  "camera JSON"))

    def remember(self):
        path = self._image_path()
        if path:
            persistence.remember_camera(path, self._inputs.camera_dict(self._image_size()))

    def ask_load(self):
        path, _ = QFileDialog.getOpenFileName(self._parent, tr("Load a camera JSON"), "",
                                              tr("Camera JSON (*.json)"))
        if path:
            self.load(path)

    def load(self, path):
        try:
            camera = Camera.from_json(path)
        except ResectError as exc:
            text = core_text(exc)
            if os.path.basename(path) not in text:  # a value the camera refuses: say which file holds it
                text = f"{path}: {text}"
            self._notify(text, MSG_CRITICAL)
            return False
        size = self._image_size()
        if size and camera.width and (camera.width, camera.height) != tuple(size):
            self._notify(tr("The camera is for {0} × {1} px, the image is {2} × {3} px: the image's "
                            "size is used").format(camera.width, camera.height, size[0], size[1]),
                         MSG_WARNING)
        self._inputs.set_camera(camera.to_dict(), tr("Camera: {0}").format(os.path.basename(path)))
        self.remember()
        self._changed()
        return True

    def ask_save(self):
        path, _ = QFileDialog.getSaveFileName(self._parent, tr("Save the camera JSON"), "",
                                              tr("Camera JSON (*.json)"))
        if path:
            try:
                data = self._inputs.camera(self._image_size()).to_dict()
            except ResectError as exc:
                self._notify(core_text(exc), MSG_CRITICAL)
                return
            write_text_atomic(path, json.dumps(data, indent=2) + "\n")
            self._notify(tr("Camera written to {0}").format(path), MSG_SUCCESS)
