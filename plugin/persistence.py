"""Nothing lost: the plugin's state in the QGIS project, the camera remembered per image.

The project holds one JSON entry (scope ``resect``, key ``state``) written on every change
through ``QgsProject.writeEntry`` (which marks the project dirty, so QGIS asks to save); the
image paths are stored relative to the project file when the project says so (its path
resolver).  ``pairs`` are the pairs of the image shown, ``image_pairs`` those of every other
image picked in the project, by image path (:mod:`.image_picks`).  :class:`ProjectSync`
builds that entry from the window and puts the window back from it when a project is read.
Cameras are remembered per image file in the user's QgsSettings, keyed by a hash of the
absolute path, so the next project that opens the same image gets the same camera.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
from typing import Optional

from qgis.core import QgsProject, QgsSettings

from .pairs import pairs_from_dicts

SCOPE = "resect"
KEY = "state"
VERSION = 1
_SETTINGS_PREFIX = "resect/cameras/"


def _finite_or_none(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    return value


def write_state(state: dict, project: Optional[QgsProject] = None) -> None:
    project = project or QgsProject.instance()
    state = dict(state)
    state["version"] = VERSION
    image = state.get("image") or ""
    if image:
        state["image"] = project.writePath(image)
    if state.get("image_pairs"):
        state["image_pairs"] = {project.writePath(k): v for k, v in state["image_pairs"].items()}
    text = json.dumps(_finite_or_none(state), ensure_ascii=False, sort_keys=True, allow_nan=False)
    old, _ = project.readEntry(SCOPE, KEY, "")
    if old != text:  # writing an unchanged entry would still mark the project dirty
        project.writeEntry(SCOPE, KEY, text)


def read_state(project: Optional[QgsProject] = None) -> Optional[dict]:
    project = project or QgsProject.instance()
    text, ok = project.readEntry(SCOPE, KEY, "")
    if not ok or not text:
        return None
    try:
        state = json.loads(text)
    except ValueError:
        return None
    if not isinstance(state, dict):
        return None
    if state.get("image"):
        state["image"] = project.readPath(state["image"])
    if isinstance(state.get("image_pairs"), dict):
        state["image_pairs"] = {project.readPath(k): v for k, v in state["image_pairs"].items()}
    return state


def clear_state(project: Optional[QgsProject] = None) -> None:
    project = project or QgsProject.instance()
    project.removeEntry(SCOPE, KEY)


def find_layer(layer_id, source, project: Optional[QgsProject] = None):
    """The project's layer with this id, else the first one reading ``source``, else None."""
    project = project or QgsProject.instance()
    layer = project.mapLayer(layer_id) if layer_id else None
    if layer is None and source:
        for candidate in project.mapLayers().values():
            if candidate.source() == source:
                return candidate
    return layer


class ProjectSync:
    """The window's state in the project entry: :meth:`save` on every change, :meth:`restore`
    when a project is read, :meth:`cleared` when it is closed.

    ``window`` is the dock: its ``inputs``, ``model``, ``picks``, ``undo_stack``, ``solver``,
    ``image_path()``, ``image_canvas``, ``set_image()``, ``refresh_control()``, ``dem_layer()``,
    ``set_dem_layer()``,
    ``cancel_pending()`` and ``reset()``.  While the window is being set from the project
    nothing is written back.
    """

    def __init__(self, window):
        self._window = window
        self._restoring = 0

    @contextlib.contextmanager
    def restoring(self):
        self._restoring += 1
        try:
            yield
        finally:
            self._restoring -= 1

    def state(self) -> dict:
        w = self._window
        layer, id_field, z_field = w.inputs.control()
        image_layer = w.inputs.image_layer.currentLayer()
        dem = w.dem_layer()
        return {
            "image": w.image_path(),
            "image_layer": image_layer.id() if image_layer is not None else None,
            "control": {"layer": layer.id() if layer is not None else None,
                        "source": layer.source() if layer is not None else None,
                        "id_field": id_field, "z_field": z_field},
            "dem": {"layer": dem.id(), "source": dem.source()} if dem is not None else None,
            "camera": w.inputs.camera_dict(w.image_canvas.image_size()),
            "camera_source": w.inputs.camera_source.text(),
            "options": w.inputs.options(),
            "pairs": [p.to_dict() for p in w.model.pairs()],
            "image_pairs": w.picks.to_dict(),
        }

    def save(self):
        if not self._restoring:
            write_state(self.state())

    def restore(self, *args) -> bool:
        """The window as the project's entry says (then solved); False when it has none."""
        state = read_state()
        if state is None:
            return False
        w = self._window
        with self.restoring():
            w.cancel_pending()
            control = state.get("control") or {}
            layer = find_layer(control.get("layer"), control.get("source"))
            w.inputs.set_control(layer, control.get("id_field"), control.get("z_field"))
            w.refresh_control()
            w.inputs.set_options(state.get("options") or {})
            dem = state.get("dem") or {}
            w.set_dem_layer(find_layer(dem.get("layer"), dem.get("source")) if dem else None)
            image_layer = QgsProject.instance().mapLayer(state.get("image_layer") or "")
            with w.inputs.quiet():
                w.inputs.image_layer.setLayer(image_layer)
            w.picks.load(state.get("image_pairs"))
            w.set_image(state.get("image") or "", camera=state.get("camera") or {},
                        camera_source=state.get("camera_source"), switch_pairs=False)
            w.model.set_pairs(pairs_from_dicts(state.get("pairs")))
            w.undo_stack.clear()
        w.solver.solve_now()
        return True

    def cleared(self):
        """The project was closed: an empty window, and nothing written."""
        with self.restoring():
            self._window.reset()


# ---------------------------------------------------------------- cameras per image
def _image_key(path: str) -> str:
    norm = os.path.normcase(os.path.abspath(path))
    return _SETTINGS_PREFIX + hashlib.sha1(norm.encode("utf-8")).hexdigest()


def remember_camera(path: str, camera: dict) -> None:
    if not path:
        return
    text = json.dumps(_finite_or_none(camera), sort_keys=True)
    QgsSettings().setValue(_image_key(path), text)  # noqa: QGS202 - QgsSettings returns nothing


def remembered_camera(path: str) -> Optional[dict]:
    if not path:
        return None
    text = QgsSettings().value(_image_key(path), "", type=str)
    if not text:
        return None
    try:
        data = json.loads(text)
    except ValueError:
        return None
    return data if isinstance(data, dict) else None


def forget_camera(path: str) -> None:
    QgsSettings().remove(_image_key(path))
