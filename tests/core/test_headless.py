"""The core is headless: importing it and solving loads no Qt and no qgis module."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = r"""
import sys
import resect.core
from resect.core import Camera, read_csv
from resect.core import solve
from resect.core.report import to_json, to_text
ex = sys.argv[1]
r = solve(read_csv(ex + "/gcps.csv"), Camera.from_json(ex + "/camera.json"))
to_json(r); to_text(r)
import resect.core.cli
gui = ("qgis", "PyQt5", "PyQt6", "PySide2", "PySide6", "sip")
bad = sorted(m for m in sys.modules if m.split(".")[0] in gui)
print("LOADED:" + ",".join(bad))
"""


def test_core_imports_and_solves_without_qt_or_qgis():
    p = subprocess.run([sys.executable, "-c", SCRIPT, str(ROOT / "resources" / "examples" / "textbook")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "LOADED:\n" in p.stdout, p.stdout


def test_no_core_module_imports_qt_or_qgis():
    offenders = []
    for path in (ROOT / "core").rglob("*.py"):
        for line in path.read_text(encoding="utf-8").splitlines():
            words = line.strip().split()
            if len(words) >= 2 and words[0] in ("import", "from") and \
                    words[1].split(".")[0] in ("qgis", "PyQt5", "PyQt6", "PySide2", "PySide6"):
                offenders.append(f"{path.relative_to(ROOT)}: {line.strip()}")
    assert not offenders, offenders


def test_package_version_matches_plugin_metadata():
    import configparser

    import tomllib

    meta = configparser.ConfigParser()
    meta.read(ROOT / "metadata.txt", encoding="utf-8")
    from resect.core.version import __version__

    assert __version__ == meta["general"]["version"]
    with open(ROOT / "pyproject.toml", "rb") as fh:
        assert tomllib.load(fh)["project"]["version"] == __version__
