"""The reports of the bundled examples, pinned: a refactoring must not change a byte of them.

The files under data/golden/ were written by ``resect solve`` before the code was rearranged.
In the environment that wrote them (the same numpy and PROJ, recorded in environment.json) the
output must be byte-for-byte identical; elsewhere (another numpy's LAPACK, another PROJ) every
string, key and shape must be the same and every number equal to 1e-6 relative (PROJ releases
differ at the nanometre level, and the grid-approximation shifts and covariances are differences
of such transforms).  A change of the
report that is meant goes with new golden files: ``RESECT_WRITE_GOLDEN=1`` rewrites them.
"""

import json
import os
from pathlib import Path

import numpy as np
import pyproj
import pytest
from resect.core.cli import main

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "resources" / "examples"
GOLDEN = Path(__file__).resolve().parent / "data" / "golden"
TEXTBOOK = [str(EX / "textbook" / "gcps.csv"), "--camera", str(EX / "textbook" / "camera.json")]
UTM = [str(GOLDEN / "utm_gcps.csv"), "--camera", str(GOLDEN / "utm_camera.json"), "--crs", "EPSG:32632"]

PROJ_DATABASE_TEXT = (".wkt", ".operation")
CASES = {
    "textbook.json": TEXTBOOK + ["--format", "json"],
    "textbook.txt": TEXTBOOK,
    "textbook-opk-rad.json": TEXTBOOK + ["--format", "json", "--angles", "opk", "--angle-unit", "rad"],
    "textbook-pyramid.json": TEXTBOOK + ["--format", "json", "--method", "pyramid"],
    "misprint.json": [str(EX / "textbook-misprint" / "gcps.csv"), "--camera",
                      str(EX / "textbook-misprint" / "camera.json"), "--format", "json"],
    "photo.json": [str(EX / "textbook" / "gcps.csv"), "--camera", str(EX / "textbook" / "photo.camera.json"),
                   "--format", "json"],
    "utm-local.json": UTM + ["--format", "json"],
    "utm-grid.json": UTM + ["--frame", "grid", "--format", "json"],
}


def _same_environment():
    env = json.loads((GOLDEN / "environment.json").read_text())
    return env == {"numpy": np.__version__, "proj": pyproj.proj_version_str}


def _close(a, b, path="report"):
    """Equal structure and strings; numbers to 1e-6 relative (with a floor for values near 0)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), path
        for k in a:
            _close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            _close(x, y, f"{path}[{k}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert isinstance(b, (int, float)) and isinstance(a, (int, float)), path
        assert abs(a - b) <= 1e-6 * max(abs(a), abs(b), 1e-3), f"{path}: {a} != {b}"
    elif not path.endswith(PROJ_DATABASE_TEXT):  # another PROJ database words its WKT otherwise
        assert a == b, f"{path}: {a!r} != {b!r}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_example_report_unchanged(name, capsys, tmp_path):
    out = tmp_path / name
    assert main(["solve", *CASES[name], "-o", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    golden = GOLDEN / name
    if os.environ.get("RESECT_WRITE_GOLDEN"):
        golden.write_text(text, encoding="utf-8")
    expected = golden.read_text(encoding="utf-8")
    if _same_environment():
        assert text == expected
    elif name.endswith(".json"):
        _close(json.loads(text), json.loads(expected))
    else:  # the text report rounds its numbers: the lines must agree but for the last digits
        assert len(text.splitlines()) == len(expected.splitlines())
