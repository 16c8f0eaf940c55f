"""The compiled kernels' disk cache: a second process loads them instead of compiling them, two
environments never share a folder, and a cache that cannot be written never fails a solve.

The cache folder comes from RESECT_CACHE_DIR; the CSV kernels (seconds to compile, not the
batch kernel's half minute) stand for the mechanism in a fresh folder, the batch kernel is
loaded from the session's folder.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("numba")

SCAN = r"""
import json, sys
from pathlib import Path
from resect.core.batch_csv import read_chunks
from resect.core.batch import kernel_csv, jit_cache
path = Path(sys.argv[1])
n = sum(len(c) for c in read_chunks(path, 100, compiled=True))
stats = kernel_csv._SCANNER.stats
print(json.dumps({"images": n, "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values()), "folder": str(jit_cache.cache_dir("csv"))}))
"""

SOLVE = r"""
import json
import numpy as np
from resect.core import Camera, solve_batch
from resect.core.synthetic import make_scene
from resect.core.batch import compiled_engine
rng = np.random.default_rng(3)
scenes = [make_scene(rng, "oblique", 8, noise=0.005) for _ in range(40)]
res = solve_batch(np.array([s[4] for s in scenes]), np.array([s[3] for s in scenes]),
                  Camera(focal_length=100.0), engine="numba")
stats = compiled_engine._KERNEL.stats
print(json.dumps({"ok": bool(res.ok.all()), "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
"""


def _run(code, *args, env=None):
    import json

    p = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True,
                       timeout=1800, env={**os.environ, **(env or {})})
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1]), p.stderr


def _csv(tmp_path):
    path = tmp_path / "g.csv"
    rows = [f"IMG_{b},p{k},{k}.5,{b}.25,{k * 10},{b * 7},1.{k}" for b in range(5) for k in range(4)]
    path.write_text("image,id,col,row,X,Y,Z\n" + "\n".join(rows) + "\n")
    return path


def test_second_process_loads_the_scanner_instead_of_compiling(tmp_path):
    env = {"RESECT_CACHE_DIR": str(tmp_path / "cache")}
    path = _csv(tmp_path)
    first, _ = _run(SCAN, path, env=env)
    assert first["images"] == 5 and first["misses"] == 1 and first["hits"] == 0
    folder = Path(first["folder"])
    assert folder.is_relative_to(tmp_path / "cache") and list(folder.glob("*/kernel_csv._k_scan-*.nbi"))
    second, _ = _run(SCAN, path, env=env)
    assert second["images"] == 5 and second["hits"] == 1 and second["misses"] == 0


def test_second_process_loads_the_batch_kernel():
    """In the session's cache (the tests of the compiled engine compile it there once)."""
    _run(SOLVE)
    second, _ = _run(SOLVE)
    assert second["ok"] and second["hits"] == 1 and second["misses"] == 0


def test_folder_per_environment_and_versions(tmp_path, monkeypatch):
    from resect.core.batch import jit_cache

    monkeypatch.setenv("RESECT_CACHE_DIR", str(tmp_path))
    here = jit_cache.environment_dir()
    assert here.parent == tmp_path
    name = here.name
    assert name.startswith("numba-") and f"-py{sys.version_info[0]}.{sys.version_info[1]}-" in name
    import numba
    import numpy

    assert f"numba-{numba.__version__}-numpy-{numpy.__version__}-" in name
    monkeypatch.setattr(sys, "prefix", str(tmp_path / "another-venv"))
    assert jit_cache.environment_dir() != here  # another venv, another folder
    assert jit_cache.kernel_files("csv") != jit_cache.kernel_files("solver")


def test_unwritable_cache_compiles_for_the_process_with_one_notice(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    env = {"RESECT_CACHE_DIR": str(blocker / "cache")}  # cannot be created, even by root
    out, err = _run(SCAN, _csv(tmp_path), env=env)
    assert out["images"] == 5 and out["hits"] == 0
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("resect: cannot write the compiled-kernel cache"), err


def _package_imports(path):
    """The package modules ``path`` imports (relative imports, at any level of the file)."""
    import ast

    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = path.parent
            for _ in range(node.level - 1):
                base = base.parent
            names = [node.module] if node.module else [a.name for a in node.names]
            out.update(base / (name.replace(".", "/") + ".py") for name in names)
    return out


def test_kernel_files_are_what_the_kernels_import():
    """Each kernel's cache folder follows the files its compiled code is made of — its modules
    and the package modules they import, jit_cache aside — and not the batch's Python side:
    editing api.py or the warnings compiles nothing again."""
    from resect.core.batch import jit_cache

    here = Path(jit_cache.__file__).resolve().parent
    own = {"solver": ["compiled_engine.py", *(p.name for p in here.glob("kernel_*.py")
                                              if p.name not in ("kernel_csv.py", "kernel_repr.py"))],
           "csv": ["kernel_csv.py", "kernel_repr.py"],
           "pose_use": ["../raycast.py", "../ray_engine.py", "../ortho_engine.py"]}
    for kernel, names in own.items():
        files = {(here / n).resolve() for n in names}
        expected = (files | set().union(*(_package_imports(f) for f in files))) - {here / "jit_cache.py"}
        listed = {p.resolve() for p in jit_cache.kernel_files(kernel)}
        assert listed == {p.resolve() for p in expected}, kernel
    solver = {p.name for p in jit_cache.kernel_files("solver")}
    assert {"api.py", "warnings.py", "jit_cache.py", "kernel_csv.py"}.isdisjoint(solver)


HIDDEN = r"""
import hashlib, importlib.util, json, sys
import numpy as np
from resect.core.batch import jit_cache
if sys.argv[1] == "hide":
    jit_cache.start_numba_without_scipy()
hidden_now = sorted(n for n in ("scipy", "scipy.linalg.cython_blas") if n in sys.modules)
from resect.core import Camera, solve_batch
from resect.core.synthetic import make_scene
from resect.core.batch import compiled_engine
rng = np.random.default_rng(5)
scenes = [make_scene(rng, "oblique", 8, noise=0.005) for _ in range(40)]
res = solve_batch(np.array([s[4] for s in scenes]), np.array([s[3] for s in scenes]),
                  Camera(focal_length=100.0), engine="numba")
digest = hashlib.sha256(np.concatenate([res.position.ravel(), res.rotation.ravel(),
                                        res.covariance.ravel()]).tobytes()).hexdigest()
has_scipy = importlib.util.find_spec("scipy") is not None
if has_scipy:
    import scipy.linalg  # visible again
print(json.dumps({"left": hidden_now, "digest": digest, "numba": "numba" in sys.modules,
                  "scipy_after": has_scipy and "scipy.linalg" in sys.modules,
                  "has_scipy": has_scipy,
                  "hits": sum(compiled_engine._KERNEL.stats.cache_hits.values())}))
"""


def test_numba_started_without_scipy_gives_the_same_answers_and_leaves_scipy_importable():
    """The command line's batch readies numba with scipy hidden (its kernels use no BLAS):
    nothing of scipy is imported or left blocked, and the cached kernel gives the same bits."""
    _run(SOLVE)  # the kernel in the session's cache
    hidden, _ = _run(HIDDEN, "hide")
    plain, _ = _run(HIDDEN, "plain")
    assert hidden["left"] == [] and hidden["numba"]
    assert hidden["digest"] == plain["digest"] and hidden["hits"] == 1
    assert hidden["scipy_after"] == hidden["has_scipy"]


def test_threads_decorating_at_once_each_cache_in_their_own_folder(tmp_path, monkeypatch):
    """numba reads CACHE_DIR twice while it decorates (whether to cache there, then the path); a
    second thread setting or restoring it in between sent a kernel's cache into the working
    folder.  Here a stand-in for numba reads it twice, a pause apart, in eight threads at once:
    each decoration sees its own folder both times, and the setting is restored after."""
    import threading
    import time
    import types

    from resect.core.batch import jit_cache

    monkeypatch.setenv("RESECT_CACHE_DIR", str(tmp_path / "cache"))
    seen = []
    config = types.SimpleNamespace(CACHE_DIR="")

    def njit(cache, **options):
        def decorate(fn):
            first = config.CACHE_DIR
            time.sleep(0.02)
            seen.append((first, config.CACHE_DIR))
            return fn
        return decorate

    fake = types.SimpleNamespace(config=config, njit=njit)
    start = threading.Barrier(8)

    def work(kernel):
        start.wait()
        jit_cache.jit(fake, kernel)(lambda: None)

    threads = [threading.Thread(target=work, args=(("solver", "csv", "pose_use")[i % 3],)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    folders = {str(jit_cache.cache_dir(k)) for k in ("solver", "csv", "pose_use")}
    assert len(seen) == 8 and all(a == b and a in folders for a, b in seen), seen
    assert config.CACHE_DIR == ""


BUILD_AT_ONCE = r"""
import json, os, threading
from resect.core import ortho_engine, ray_engine
start = threading.Barrier(8)
got = [None] * 8

def work(i):
    start.wait()
    got[i] = (ortho_engine.kernel("auto", 10**6), ortho_engine.resampler("auto", 10**6),
              ray_engine.kernels("auto", 10**6))

threads = [threading.Thread(target=work, args=(i,)) for i in range(8)]
for t in threads:
    t.start()
for t in threads:
    t.join()
print(json.dumps({"same": all(g[0] is got[0][0] and g[1] is got[0][1] and g[2] is got[0][2] for g in got),
                  "cwd": sorted(os.listdir("."))}))
"""


def test_threads_asking_for_the_pose_use_kernels_at_once_build_them_once(tmp_path):
    """The orthophoto's block threads ask for its kernels at once: each is built once (the same
    object for every thread), and nothing is written to the working folder."""
    p = subprocess.run([sys.executable, "-c", BUILD_AT_ONCE], capture_output=True, text=True, timeout=600,
                       cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    import json

    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out == {"same": True, "cwd": []}
