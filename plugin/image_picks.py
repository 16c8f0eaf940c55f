"""The pairs of every image the window has shown, kept per image (no Qt here).

The pair table holds the pairs of the image on the canvas only: opening another image puts
the table's pairs away under the image they were picked on and brings out the ones picked on
the new image before (none for an image never picked), so one image's picks are never solved
against another.  Pairs made before any image was open (an imported GCP CSV) go to the first
image opened that has none of its own.  The project keeps all of them (:mod:`.persistence`).
"""

from __future__ import annotations

import os
from typing import Callable, Optional

from .pairs import pairs_from_dicts


def image_key(path: str) -> str:
    """The same key for every spelling of the same file."""
    return os.path.normcase(os.path.abspath(path)) if path else ""


class PicksByImage:
    """Pairs (as their JSON dicts) by image path; the current image's are the table's, not here."""

    def __init__(self):
        self._sets = {}  # image_key -> (path as given, [pair dicts])

    def clear(self):
        self._sets.clear()

    def put_away(self, path: str, pairs) -> None:
        """Keep ``pairs`` (Pair objects) as those of ``path`` (an empty list forgets the image)."""
        key = image_key(path)
        if pairs:
            self._sets[key] = (path, [p.to_dict() for p in pairs])
        else:
            self._sets.pop(key, None)

    def take(self, path: str) -> list:
        """The pairs picked on ``path`` before (removed from here: they go to the table); []."""
        _, items = self._sets.pop(image_key(path), (path, []))
        return pairs_from_dicts(items)

    def switch(self, old_path: str, old_pairs, new_path: str) -> list:
        """Put the table's pairs of ``old_path`` away and return those of ``new_path``; pairs made
        with no image go to the new one when it has none."""
        if image_key(old_path) == image_key(new_path):
            return list(old_pairs)
        mine = self.take(new_path)
        if not old_path and not mine:
            return list(old_pairs)
        self.put_away(old_path, old_pairs)
        return mine

    def images(self) -> list:
        """The paths of the images with pairs kept here."""
        return [path for path, _ in self._sets.values()]

    def count(self, path: str) -> int:
        return len(self._sets.get(image_key(path), ("", []))[1])

    # -- the project entry ------------------------------------------------------------------
    def to_dict(self, write_path: Optional[Callable[[str], str]] = None) -> dict:
        """{path (relative to the project when ``write_path`` makes it so): [pair dicts]}."""
        write_path = write_path or (lambda p: p)
        return {write_path(path): items for path, items in self._sets.values() if path}

    def load(self, data, read_path: Optional[Callable[[str], str]] = None) -> None:
        """Replace everything with the project entry's ``{path: [pair dicts]}``."""
        read_path = read_path or (lambda p: p)
        self._sets.clear()
        for path, items in (data or {}).items() if isinstance(data, dict) else ():
            if isinstance(items, list) and path:
                full = read_path(path)
                self._sets[image_key(full)] = (full, items)
