"""The window's keyboard shortcuts: registered with QGIS's shortcut manager, and routed to the
plugin from its canvases whatever QGIS binds the same keys to.

:func:`register` hands each action to ``QgsGui.shortcutsManager()`` with its default key, so
the analyst finds and changes them in *Settings → Keyboard Shortcuts* like QGIS's own (the
manager keys them by the action's text, which is therefore unique to the plugin).

A shortcut of the plugin and one of QGIS's main window on the same key (Ctrl+Z: QGIS undoes
layer edits) are ambiguous to Qt, which then fires neither.  :class:`ShortcutRouter` settles
that for the widgets it watches — the image canvas, the pair table and, while picking, the
QGIS map canvas: a key that is one of the plugin's shortcuts is claimed there (the
ShortcutOverride event accepted, so no application shortcut sees it) and its action
triggered on the key press.  The keys always come from the actions themselves, so a shortcut
changed in the manager is the one routed.
"""

from __future__ import annotations

from qgis.PyQt.QtCore import QEvent, QObject, Qt
from qgis.PyQt.QtGui import QKeySequence

# objectName → default key (portable text); undo and redo on the keys QGIS uses for its own
DEFAULT_KEYS = {
    "ResectUndo": "Ctrl+Z",
    "ResectRedo": "Ctrl+Shift+Z",
    "ResectDelete": "Del",
    "ResectPickAction": "P",
    "ResectLinkAction": "L",
    "ResectZoomFull": "Ctrl+Shift+F",
    "ResectZoomPrevious": "Alt+Left",
    "ResectZoomNext": "Alt+Right",
    "ResectMagnifierAction": "M",
}


def register(actions, manager) -> list:
    """Register ``actions`` (those named in :data:`DEFAULT_KEYS`) with QGIS's shortcut manager;
    the ones registered (to unregister on unload)."""
    done = []
    for action in actions:
        default = DEFAULT_KEYS.get(action.objectName())
        if default is None:
            continue
        if manager is not None and manager.registerAction(action, default):
            done.append(action)
        elif action.shortcut().isEmpty():
            action.setShortcut(QKeySequence(default))
    return done


def unregister(actions, manager) -> None:
    if manager is None:
        return
    for action in actions:
        try:
            manager.unregisterAction(action)
        except RuntimeError:  # already deleted
            pass


def event_sequence(event) -> QKeySequence:
    """The key sequence of a key event (the keypad's modifier ignored: Del on the keypad is Del)."""
    combination = getattr(event, "keyCombination", None)
    if combination is not None:  # Qt 6
        mods = event.modifiers() & ~Qt.KeyboardModifier.KeypadModifier
        return QKeySequence(event.key() | mods.value)
    mods = int(event.modifiers()) & ~int(Qt.KeyboardModifier.KeypadModifier)
    return QKeySequence(mods | event.key())


class ShortcutRouter(QObject):
    """Claims the keys of ``actions`` on the widgets it watches and triggers the action."""

    def __init__(self, actions, parent=None):
        super().__init__(parent)
        self._actions = list(actions)
        self._watched = []

    def action_for(self, event):
        if event.key() in (0, Qt.Key.Key_unknown, Qt.Key.Key_Shift, Qt.Key.Key_Control, Qt.Key.Key_Alt,
                           Qt.Key.Key_Meta):
            return None
        seq = event_sequence(event)
        for action in self._actions:
            if not action.isEnabled():
                continue
            for shortcut in action.shortcuts():
                if not shortcut.isEmpty() and shortcut.matches(seq) == QKeySequence.SequenceMatch.ExactMatch:
                    return action
        return None

    def eventFilter(self, obj, event):  # noqa: N802 - Qt's name
        kind = event.type()
        if kind == QEvent.Type.ShortcutOverride and self.action_for(event) is not None:
            event.accept()  # ours: no application shortcut fires for it here
            return True
        if kind == QEvent.Type.KeyPress:
            action = self.action_for(event)
            if action is not None:
                action.trigger()
                return True
        return False

    def watch(self, *widgets):
        for widget in widgets:
            if widget is not None and widget not in self._watched:
                widget.installEventFilter(self)
                self._watched.append(widget)

    def unwatch(self, *widgets):
        for widget in widgets:
            if widget in self._watched:
                self._watched.remove(widget)
                try:
                    widget.removeEventFilter(self)
                except RuntimeError:  # deleted meanwhile
                    pass

    def watching(self, widget) -> bool:
        return widget in self._watched

    def shutdown(self):
        self.unwatch(*list(self._watched))
