"""The compiled kernels' on-disk cache: compile once per machine and environment, load after.

numba compiles the batch kernel in about 30 s.  With ``cache=True`` it writes the machine code
to disk and a later process loads it in a fraction of a second — but numba's default place is
the ``__pycache__`` beside the source, which two virtual environments over one checkout share
(different numba or numpy builds, one cache: stale or refused entries), and its freshness test
looks only at the decorated function's own file, not at the kernel modules whose functions it
calls (an upgrade that changes only those would load stale machine code).  So the cache lives
in a folder of its own:

    <user cache>/resect/numba-<numba>-numpy-<numpy>-py<X.Y>-<hash of sys.prefix>/
        <kernel>-<hash of its sources>/

(``<user cache>`` is ``$RESECT_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME`` or ``~/.cache``;
``~/Library/Caches`` on macOS, ``%LOCALAPPDATA%`` on Windows); ``<kernel>`` is ``solver`` (the
batch kernel), ``csv`` (the CSV scanner and row writer) or ``pose_use`` (the DEM's kernels: the
march, the ray casts and σ, the orthophoto's).  The sources' hash covers every file the
kernel's compiled code is made of (:func:`kernel_files`): an edited kernel gets a new folder,
and the folders of its earlier sources in the same environment are removed.

A folder that cannot be written (a read-only home, a full disk) never fails a solve: the
kernels are compiled for the process only, with one line on stderr saying so.
"""

from __future__ import annotations

import gc
import hashlib
import os
import shutil
import sys
import tempfile
import threading
from pathlib import Path

from ..i18n import N_, translate_message

_HERE = Path(__file__).resolve().parent

_STATE = {"dirs": {}, "failed": {}, "noticed": set()}
_DECORATING = threading.Lock()  # numba.config.CACHE_DIR is the process's: see jit()

# solve_batch's refusal when numba is asked for and missing: here, not in compiled_engine, whose
# imports are the files that key the kernels' cache (a catalogue edit recompiles nothing)
NEEDS_NUMBA = N_("solve_batch: engine='numba' needs numba (pip install resect[fast])")


def user_cache_base() -> Path:
    """``$RESECT_CACHE_DIR``, else the platform's user cache folder / ``resect``."""
    override = os.environ.get("RESECT_CACHE_DIR")
    if override:
        return Path(override)
    if sys.platform == "win32":
        root = Path(os.environ.get("LOCALAPPDATA") or Path.home() / "AppData" / "Local")
    elif sys.platform == "darwin":
        root = Path.home() / "Library" / "Caches"
    else:
        root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return root / "resect"


def _version(name: str) -> str:
    """A distribution's version without importing it (numba takes ≈ 0.3 s to import)."""
    module = sys.modules.get(name)
    if module is not None and getattr(module, "__version__", None):
        return module.__version__
    try:
        from importlib.metadata import version

        return version(name)
    except Exception:  # not installed, or no metadata: the folder says so
        return "unknown"


# the files the compiled code of each kernel is made of: its modules and the package modules
# they import (jit_cache aside: it says where the code is kept, not what it is).  An edit in one
# of them gives that kernel a new cache folder (numba's own freshness test looks only at the
# decorated function's file); an edit in the batch's Python-side modules (api, the warnings, the
# frames, the robust fallback) compiles nothing.  A test keeps these lists equal to the imports.
_SOLVER_FILES = ("compiled_engine.py", "kernel_adjust.py", "kernel_linalg.py", "kernel_p3p.py",
                 "kernel_seeds.py", "cameras.py", "numpy_engine.py", "statuses.py")
_SOLVER_CORE_FILES = ("errors.py", "minimal.py", "starts.py", "thresholds.py")
_CSV_FILES = ("kernel_csv.py", "kernel_repr.py")
# the DEM's kernels (monoplotting, the orthophoto): one folder, since they share the march
_POSE_USE_FILES = ("raycast.py", "ray_engine.py", "ortho_engine.py", "errors.py", "i18n.py")


def kernel_files(kernel: str):
    """The sources the compiled code of ``kernel`` ("solver", "csv" or "pose_use") is made of."""
    if kernel == "csv":
        return [_HERE / name for name in _CSV_FILES]
    if kernel == "pose_use":
        return [_HERE.parent / name for name in _POSE_USE_FILES]
    return [_HERE / name for name in _SOLVER_FILES] + [_HERE.parent / name for name in _SOLVER_CORE_FILES]


def _sources_hash(kernel: str) -> str:
    h = hashlib.sha256()
    for path in kernel_files(kernel):
        h.update(path.name.encode())
        try:
            h.update(path.read_bytes())
        except OSError:
            h.update(b"-")
    return h.hexdigest()[:16]


def environment_dir() -> Path:
    """The folder of this environment (numba, numpy, Python, ``sys.prefix``): one per venv."""
    prefix = hashlib.sha256(os.path.realpath(sys.prefix).encode()).hexdigest()[:12]
    name = (f"numba-{_version('numba')}-numpy-{_version('numpy')}-py{sys.version_info[0]}."
            f"{sys.version_info[1]}-{prefix}")
    return user_cache_base() / name


def cache_dir(kernel: str = "solver") -> Path:
    """The cache folder of ``kernel`` in this environment, for its sources (not created here)."""
    if kernel not in _STATE["dirs"]:
        _STATE["dirs"][kernel] = environment_dir() / f"{kernel}-{_sources_hash(kernel)}"
    return _STATE["dirs"][kernel]


def is_warm(kernel: str, function_name: str) -> bool:
    """True when ``function_name`` (``module.qualname``, e.g. ``compiled_engine._kernel_impl``)
    has a cache index in ``kernel``'s folder: a process would load it instead of compiling it.
    No numba import."""
    folder = cache_dir(kernel)
    try:
        return any(folder.glob(f"*/{function_name}-*.nbi"))
    except OSError:
        return False


def kernels_are_warm() -> bool:
    """True when the batch kernel and the CSV kernels are in the disk cache (or compiled in this
    process): a run would load them, not compile them.  No numba import."""
    solver = sys.modules.get(f"{__package__}.compiled_engine")
    csv = sys.modules.get(f"{__package__}.kernel_csv")
    return ((bool(getattr(solver, "_KERNEL", None)) or is_warm("solver", "compiled_engine._kernel_impl"))
            and (getattr(csv, "_SCANNER", None) is not None
                 or (is_warm("csv", "kernel_csv._k_scan") and is_warm("csv", "kernel_csv._k_csv_rows"))))


def _writable(folder: Path):
    """None when ``folder`` can be created and written, else the reason."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as exc:
        return exc.strerror or str(exc)
    return None


def _prune(folder: Path, kernel: str) -> None:
    """Remove the folders of the kernel's earlier sources in this environment (best effort)."""
    try:
        for other in folder.parent.glob(f"{kernel}-*"):
            if other != folder and other.is_dir():
                shutil.rmtree(other, ignore_errors=True)
    except OSError:
        pass


def notice(message: str) -> None:
    """``resect: message`` on stderr, once per process."""
    if message not in _STATE["noticed"]:
        _STATE["noticed"].add(message)
        print(f"resect: {translate_message(message)}", file=sys.stderr, flush=True)


def jit(numba, kernel: str, **options):
    """A decorator like ``numba.njit(**options)`` that caches in :func:`cache_dir` (kernel).

    Where the folder cannot be written, it compiles without a cache (and says so once).
    numba reads its cache location when a function is decorated, so ``numba.config.CACHE_DIR``
    is set around each decoration only: other numba code in the process keeps its own.
    """
    folder = cache_dir(kernel)
    if kernel not in _STATE["failed"]:
        reason = _writable(folder)
        _STATE["failed"][kernel] = reason
        if reason is None:
            _prune(folder, kernel)
    reason = _STATE["failed"][kernel]
    if reason is not None:
        notice(N_("cannot write the compiled-kernel cache {folder} ({reason}); compiling for this "
                  "process only").format(folder=folder, reason=reason))
        return numba.njit(cache=False, **options)

    def decorate(fn):
        # one decoration at a time: numba reads CACHE_DIR twice while it decorates (whether to
        # use it, then the path), so a thread that restored it in between would send the other
        # thread's cache into the working folder (a stray core_<hash> folder there)
        with _DECORATING:
            saved = numba.config.CACHE_DIR
            numba.config.CACHE_DIR = str(folder)
            try:
                return numba.njit(cache=True, **options)(fn)
            finally:
                numba.config.CACHE_DIR = saved

    return decorate


# what numba imports of scipy, hidden by start_numba_without_scipy
_SCIPY_MODULES = ("scipy", "scipy.linalg.cython_blas", "scipy.linalg.cython_lapack")


def start_numba_without_scipy():
    """Import numba and ready its compiler (what its first compile or cache load would do),
    with scipy hidden from it meanwhile; return the numba module.

    numba imports scipy on import (a version check) and scipy's BLAS and LAPACK when its
    compiler starts (for ``np.dot`` and ``np.linalg``, which resect's kernels do not use): some
    0.2 s of a fresh process's CPU, as much as the rest of the set-up of a batch of 100,000
    images.  For a process that runs resect's kernels only — the ``resect solve-batch`` console
    script; not :func:`.cli.main` inside a test or QGIS, nor a library call: numba code compiled
    later in the same process has no linear algebra (an import of scipy itself works again once
    this returns).  The garbage collector is off
    meanwhile and what numba made is frozen out of it after (:func:`gc.freeze`: its later
    collections do not walk numba's registries again).
    """
    hidden = [name for name in _SCIPY_MODULES if name not in sys.modules]
    for name in hidden:
        sys.modules[name] = None  # an import of it raises ImportError, which numba expects
    collecting = gc.isenabled()
    gc.disable()  # numba's registries live as long as the process: no collections over them
    try:
        import numba
        from numba.core.registry import cpu_target

        cpu_target.target_context.refresh()
    finally:
        for name in hidden:
            if sys.modules.get(name, 0) is None:
                del sys.modules[name]
        if collecting:
            gc.freeze()
            gc.enable()
    return numba


def call_uncached_on_failure(dispatchers, call):
    """``call()``; if writing the cache fails there (a disk filling up meanwhile), switch the
    dispatchers to no cache, say so once, and call again: a cache problem never fails a solve
    (numba registers the compiled code before it saves it, so the second call compiles nothing)."""
    try:
        return call()
    except OSError as exc:
        from numba.core.caching import NullCache

        for d in dispatchers:
            d._cache = NullCache()
        notice(N_("cannot write the compiled-kernel cache ({reason}); compiling for this process "
                  "only").format(reason=exc.strerror or exc))
        return call()
