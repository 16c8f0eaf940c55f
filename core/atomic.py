"""Atomic file writes: write beside the target, fsync, rename over it.

A failure at any point leaves the target as it was (or absent): no half-written file, no
temporary file left behind.  A target that cannot be written (its folder missing, the target a
folder) is refused with one :class:`ResectError` line before anything is created; so is an
output that would replace one of the command's own inputs (:func:`refuse_overwrite`).
"""

from __future__ import annotations

import contextlib
import os
import tempfile

from .errors import ResectError
from .i18n import N_


def check_writable(path) -> None:
    """Refuse a target file whose folder does not exist or is not a folder, or that is a folder.

    Parameters
    ----------
    path : str or os.PathLike
        The file about to be written.

    Raises
    ------
    ResectError
        One line naming ``path`` and the cause; nothing is created.
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise ResectError(N_("{path}: cannot write: it is a folder (give a file name)").format(path=path),
                          path=path)
    if not os.path.exists(folder):
        raise ResectError(N_("{path}: cannot write: the folder {shown} does not exist").format(
                              path=path, shown=_shown(path, folder)),
                          path=path)
    if not os.path.isdir(folder):
        raise ResectError(N_("{path}: cannot write: {shown} is not a folder").format(
                              path=path, shown=_shown(path, folder)), path=path)


def _shown(path, folder) -> str:
    """The folder as the user wrote it where they gave one (``out/`` rather than an absolute path)."""
    given = os.path.dirname(os.fspath(path))
    return given if given else folder


def same_file(a, b) -> bool:
    """True when ``a`` and ``b`` name the same file: one resolved path (``./x`` and ``x``,
    symlinks) or, when both exist, one file on disk (hard links, case-insensitive file systems)."""
    a, b = os.fspath(a), os.fspath(b)
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist (or cannot be examined): not the same file
        return False


def refuse_overwrite(output, inputs) -> None:
    """Refuse an output file that would replace one of the inputs.

    Parameters
    ----------
    output : str or os.PathLike
        The file about to be written.
    inputs : iterable of (path, role)
        The files the command reads and what they are (``"the GCP CSV"``); a role may be "".

    Raises
    ------
    ResectError
        ``…: the output would overwrite the input …``; nothing is read or written.
    """
    output = os.fspath(output)
    for path, role in inputs:
        if path is not None and same_file(output, path):
            what = f"{os.fspath(path)} ({role})" if role else os.fspath(path)
            raise ResectError(N_("{output}: the output would overwrite the input {what}; give another "
                                 "output file").format(output=output, what=what), path=output, field="output")


def write_bytes_atomic(path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (a temporary file beside it, fsync, rename).

    Raises
    ------
    ResectError
        The target cannot be written (:func:`check_writable`, or the system refuses); the
        target is unchanged and no temporary file remains.
    """
    with open_atomic(path) as fh:
        fh.write(data)


@contextlib.contextmanager
def open_atomic(path):
    """A binary file to write ``path`` piece by piece, atomically: what :func:`write_bytes_atomic`
    does for one ``bytes``, for output streamed in chunks (a temporary file beside the target;
    fsync and rename when the block ends without an error; removed when it raises).

    Raises
    ------
    ResectError
        As :func:`write_bytes_atomic`; the target is unchanged and no temporary file remains.
    """
    path = os.fspath(path)
    check_writable(path)
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix=".resect-", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise ResectError(N_("{path}: cannot write ({strerror})").format(path=path, strerror=exc.strerror),
                          path=path) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        if os.path.exists(path):
            os.chmod(tmp, os.stat(path).st_mode & 0o7777)
        else:
            os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise ResectError(N_("{path}: cannot write ({value})").format(
                                  path=path, value=exc.strerror or exc), path=path) from None
        raise


def write_text_atomic(path, text: str) -> None:
    """:func:`write_bytes_atomic` of ``text`` in UTF-8."""
    write_bytes_atomic(path, text.encode("utf-8"))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
