"""Reading the project's text inputs (GCP CSV, gcp_list.txt, .points, other packages' exports).

One place for the two failures every reader reports the same way: the file cannot be read, or
it is not UTF-8 (a byte-order mark is accepted).
"""

from __future__ import annotations

from .errors import ResectError
from .i18n import N_

# what the readers call their files (the messages' nested values, so in the catalogue)
_WHAT = (N_("camera file"), N_("control file"), N_(".points file"))


def read_text(path, what: str) -> str:
    """The file's text; a :class:`ResectError` naming the file and ``what`` it should have been."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise ResectError(N_("{path}: cannot read {what} ({strerror})").format(
                              path=path, what=what, strerror=exc.strerror), path=str(path)) from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ResectError(N_("{path}: not UTF-8 text").format(path=path), path=str(path)) from None
