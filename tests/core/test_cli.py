"""The command line: reports, the JSON contract, and bad input (one line, exit 2, no file)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from resect.core.cli import main

ROOT = Path(__file__).resolve().parents[2]
TEXTBOOK = ROOT / "resources" / "examples" / "textbook"
GCPS, CAMERA = str(TEXTBOOK / "gcps.csv"), str(TEXTBOOK / "camera.json")
CONTRACT = {"resect_version", "method", "converged", "iterations", "n_points", "n_used", "position",
            "position_std", "rotation_matrix", "angles", "angles_std", "sigma0", "parameters",
            "covariance", "correlation", "residuals", "pyramid", "camera", "crs", "warnings"}


def run(*args):
    return subprocess.run([sys.executable, "-m", "resect", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)


def test_json_report_keeps_the_contract(tmp_path):
    out = tmp_path / "r.json"
    assert main(["solve", GCPS, "--camera", CAMERA, "--format", "json", "-o", str(out),
                 "--angles", "opk", "--angle-unit", "gon"]) == 0
    d = json.loads(out.read_text())
    assert CONTRACT <= set(d)
    assert d["angles"]["convention"] == "opk" and d["angles"]["unit"] == "gon"
    assert set(d["angles"]) == {"convention", "unit", "omega", "phi", "kappa"}
    assert d["parameters"] == ["Xs", "Ys", "Zs", "omega", "phi", "kappa"]
    assert np.array(d["covariance"]).shape == (6, 6) and np.array(d["correlation"]).shape == (6, 6)
    assert {"id", "vx", "vy", "v", "use"} <= set(d["residuals"][0])
    pyramid_keys = {"position", "position_std", "sigma0", "rotation_matrix", "distances", "history"}
    assert pyramid_keys <= set(d["pyramid"])
    assert set(d["pyramid"]["history"]) == {"distances", "centre"}
    assert {"id", "S"} == set(d["pyramid"]["distances"][0])
    np.testing.assert_allclose(d["position"], [39795.45, 27476.46, 7572.69], atol=0.01)
    # gon: the angle σ scale with the unit, the covariance too
    cov = np.array(d["covariance"])
    assert np.sqrt(cov[5, 5]) == pytest.approx(d["angles_std"]["kappa"], rel=1e-9)


def test_python_m_and_text_report():
    p = run("solve", GCPS, "--camera", CAMERA)
    assert p.returncode == 0, p.stderr
    for word in ("Xs", "σ0", "Correlation matrix", "Image residuals", "Pyramid method", "centre corrections"):
        assert word in p.stdout


def test_camera_options_override_the_file(tmp_path):
    out = tmp_path / "r.json"
    assert main(["solve", GCPS, "--focal-length", "153.24", "--format", "json", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["camera"]["focal_length"] == 153.24


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


BASE = "id,x,y,X,Y,Z\n"
ROWS = ["1,-86.15,-68.99,36589.41,25273.32,2195.17", "2,-53.40,82.21,37631.08,31324.51,728.69",
        "3,10.46,64.43,40426.54,30319.81,757.31", "4,-14.78,-76.63,39100.97,24934.98,2386.50"]


@pytest.mark.parametrize("csv_text, extra, match", [
    (BASE + "\n".join(ROWS[:2]) + "\n", [], "2 usable point"),
    (BASE + "\n".join(ROWS + ["1,0,0,0,0,0"]) + "\n", [], "point 1: duplicate id"),
    (BASE + "1,nan,0,0,0,0\n", [], "point 1: x is not finite"),
    (BASE + "1,abc,0,0,0,0\n", [], "x is not a number"),
    ("id,x,y,X,Y\n1,0,0,0,0\n", [], "missing column 'Z'"),
    ("", [], "empty"),
    (BASE + "\n".join(ROWS) + "\n", ["--method", "dlt"], "invalid choice"),
    (BASE + "\n".join(ROWS) + "\n", ["--angle-unit", "grad"], "invalid choice"),
    (BASE + "\n".join(ROWS) + "\n", ["--focal-length", "-5"], "focal_length must be a positive"),
    (BASE + "1,0,0,0,0,0\n2,1,1,10,10,0\n3,2,2,20,20,0\n4,3,3.1,30,30,0\n", [], "lie on one line"),
    (BASE + "1,0,0,0,0,0\n2,1,1,0,0,0\n3,2,2.5,20,20,0\n4,3,3.1,30,35,0\n", [], "coincide"),
    (BASE + "1,0,0,0,0,0\n2,1,1,10,0,0\n3,2,2,0,10,0\n4,3,3,10,10,1\n", [], "lie on one line"),
    # a height 10 km off: no pose fits the rays (σ0 of tens of mm)
    (BASE + "\n".join(ROWS[:3] + [ROWS[3].replace("2386.50", "12386.50")]) + "\n", [], "no consistent pose"),
])
def test_bad_input_is_one_line_exit_2_and_no_file(tmp_path, csv_text, extra, match):
    gcps = write(tmp_path, "g.csv", csv_text)
    out = tmp_path / "out.json"
    args = ["solve", gcps, *extra, "-o", str(out)]
    if "--focal-length" not in extra:
        args += ["--camera", CAMERA]
    p = run(*args)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert __import__("re").search(match, p.stderr), p.stderr
    assert not out.exists()


def test_mirrored_image_is_flagged_not_trusted(tmp_path):
    # x mirrored: no proper rotation fits; the best pose is returned only with a poor-fit warning
    rows = [r.split(",") for r in ROWS]
    text = BASE + "\n".join(",".join([r[0], str(-float(r[1]))] + r[2:]) for r in rows) + "\n"
    out = tmp_path / "r.json"
    assert main(["solve", write(tmp_path, "g.csv", text), "--camera", CAMERA, "--format", "json",
                 "-o", str(out)]) == 0
    assert "poor_fit" in [w["code"] for w in json.loads(out.read_text())["warnings"]]
    assert main(["solve", GCPS, "--camera", CAMERA, "--format", "json", "-o", str(out)]) == 0
    assert "poor_fit" not in [w["code"] for w in json.loads(out.read_text())["warnings"]]


def test_missing_files_are_named(tmp_path):
    p = run("solve", str(tmp_path / "nope.csv"), "--camera", CAMERA)
    assert p.returncode == 2 and "nope.csv: cannot read control file" in p.stderr
    p = run("solve", GCPS, "--camera", str(tmp_path / "cam.json"))
    assert p.returncode == 2 and "cam.json: cannot read camera file" in p.stderr
    p = run("solve", GCPS)
    assert p.returncode == 2 and "--focal-length" in p.stderr


def test_pixel_input_needs_pixel_geometry(tmp_path):
    gcps = write(tmp_path, "g.csv", "id,col,row,X,Y,Z\n" + "\n".join(
        f"{k},{10 * k},{20 + k * k},{k},{k * k},{k % 2}" for k in range(1, 6)) + "\n")
    p = run("solve", gcps, "--focal-length", "50")
    assert p.returncode == 2 and "pixel_size, width and height" in p.stderr


def test_output_is_atomic_on_failure(tmp_path):
    out = tmp_path / "r.json"
    out.write_text("previous report")
    gcps = write(tmp_path, "g.csv", BASE + ROWS[0] + "\n")
    assert run("solve", gcps, "--camera", CAMERA, "-o", str(out)).returncode == 2
    assert out.read_text() == "previous report"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["g.csv", "r.json"]


def test_text_report_in_a_geographic_crs(tmp_path):
    import pyproj
    from resect.core import read_csv

    pts = read_csv(GCPS)
    to_geo = pyproj.Transformer.from_crs(32632, 4979, always_xy=True)
    lon, lat, h = to_geo.transform(*(pts.ground + [422000.0, 5372000.0, 0.0]).T)
    rows = [f"{i},{float(x)!r},{float(y)!r},{float(a)!r},{float(b)!r},{float(c)!r}"
            for i, (x, y), a, b, c in zip(pts.ids, pts.image, lon, lat, h)]
    gcps = write(tmp_path, "geo.csv", BASE + "\n".join(rows) + "\n")
    p = run("solve", gcps, "--camera", CAMERA, "--crs", "EPSG:4979")
    assert p.returncode == 0, p.stderr
    xs = next(line for line in p.stdout.splitlines() if line.strip().startswith("Xs"))
    assert xs.rstrip().endswith("°") and "σ (m, E/N/U)" in p.stdout
    assert "WGS 84: lat" in p.stdout and "yaw" in p.stdout
    d = json.loads(run("solve", gcps, "--camera", CAMERA, "--crs", "EPSG:4979", "--format", "json").stdout)
    assert d["frame"] == "local" and d["position_wgs84"]["lat"] == pytest.approx(d["position"][1])
    plain = json.loads(run("solve", GCPS, "--camera", CAMERA, "--format", "json").stdout)
    assert plain["position_wgs84"] is None and plain["attitude"] is None and plain["enu_origin"] is None


COMMANDS = (["solve"], ["solve-batch"], ["import", "photomodeler"], ["import", "dbat"], ["odm", "split"],
            ["odm", "write"], ["odm", "solve"], ["write-metadata"], ["read-metadata"], ["export"])


def help_text(capsys, *command):
    with pytest.raises(SystemExit) as exit_:
        main([*command, "--help"])
    assert exit_.value.code == 0
    return capsys.readouterr().out


def test_solve_help_states_the_input_formats(capsys):
    text = help_text(capsys, "solve")
    for words in ("GCP CSV", "id,x,y,X,Y,Z", "id,col,row,X,Y,Z", "sX, sY, sZ", "use (1/0",
                  '"focal_length": ', "principal_point_origin", "distortion", "README"):
        assert words in text, words


def test_read_metadata_help_states_its_default_format(capsys):
    text = " ".join(help_text(capsys, "read-metadata").split())
    assert "text (default)" in text and "json:" in text


@pytest.mark.parametrize("command", COMMANDS, ids=" ".join)
def test_help_names_no_internal_document(capsys, command):
    text = help_text(capsys, *command)
    assert "usage: resect " in text
    assert "DESIGN" not in text and "issue" not in text.lower()


def test_camera_from_options(tmp_path):
    from resect.core import Camera, ResectError

    cam = Camera.from_options(CAMERA, focal_length=150.0, pixel_size=[0.01], image_size=(1000, 800))
    assert (cam.focal_length, cam.pixel_size, cam.width, cam.height) == (150.0, (0.01, 0.01), 1000, 800)
    assert cam.name == "textbook aerial camera" and cam.distortion.is_zero
    cam = Camera.from_options(focal_length=100.0, principal_point=(0.1, -0.2), pixel_size=(0.004, 0.005))
    assert cam.principal_point == (0.1, -0.2) and cam.pixel_size == (0.004, 0.005)
    with pytest.raises(ResectError, match=r"^--pixel-size: give one or two values \(mm\)$") as err:
        Camera.from_options(focal_length=100.0, pixel_size=[0.1, 0.1, 0.1])
    assert err.value.field == "pixel_size"
    with pytest.raises(ResectError, match=r"^camera: give --camera CAMERA.json or --focal-length$") as err:
        Camera.from_options(pixel_size=[0.1])
    assert err.value.field == "focal_length"
    bad = write(tmp_path, "cam.json", '{"focal_length": 100, "lens": "50 mm"}')
    with pytest.raises(ResectError, match="cam.json: unknown camera field 'lens'"):
        Camera.from_options(bad, focal_length=120.0)


def test_solve_does_not_load_gdal(tmp_path):
    out = str(tmp_path / "r.txt")
    script = ("import sys; from resect.core.cli import main; "
              f"assert main(['solve', {GCPS!r}, '--camera', {CAMERA!r}, '-o', {out!r}]) == 0; "
              "print(sorted(m for m in sys.modules if m.split('.')[0] == 'osgeo'))")
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"
    assert (tmp_path / "r.txt").read_text(encoding="utf-8").startswith("Resect ")


def test_command_modules_import_no_other_command_module():
    """options is a leaf; each command module imports options only (and the helper modules it
    owns: batch_pipeline is solve-batch's); app imports the command modules."""
    import ast

    package = ROOT / "core" / "cli"
    modules = {p.stem for p in package.glob("*.py")} - {"__init__", "__main__"}
    imports = {}
    for name in modules:
        tree = ast.parse((package / f"{name}.py").read_text(encoding="utf-8"))
        found = set()
        for node in ast.walk(tree):  # function-level imports count too
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                found |= {node.module} if node.module else {a.name for a in node.names}
        imports[name] = found & modules
    owned = {"batch_pipeline": "batch_command"}  # helper module: its command's only
    for helper, command in owned.items():
        assert imports[command] - {"options"} == {helper}
        imports[command] -= {helper}
        assert all(helper not in found for other, found in imports.items() if other != command), helper
    assert imports.pop("options") == set()
    assert imports.pop("app") == {"options"}  # options for -o; the command modules by name:
    from resect.core.cli import app

    assert set(app.COMMAND_GROUPS) == modules - {"app", "options", *owned}
    assert imports and all(found <= {"options"} for found in imports.values()), imports


def test_each_command_registers_only_its_own_group():
    """app.COMMANDS names every command of every group, and running one imports only its own
    group's module (solve-batch: not the metadata readers, GDAL or the importers)."""
    import argparse

    from resect.core.cli import app

    def commands(parser):
        return set(next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices)

    assert commands(app.build_parser()) == set(app.COMMANDS)
    for group in app.COMMAND_GROUPS:
        own = {c for c, g in app.COMMANDS.items() if g == group}
        assert commands(app.build_parser((group,))) == own, group
    assert app._command_of(["--debug", "--lang", "zh_CN", "solve-batch", "x.csv"]) == "solve-batch"
    assert app._command_of(["--lang=en", "odm", "split"]) == "odm"
    assert app._command_of(["--help", "solve-batch"]) is None
    assert app._command_of(["--la", "en", "solve"]) is None  # an abbreviation: every group
    script = ("import sys; from resect.core.cli import main\n"
              "try:\n    main(['solve-batch', '--help'])\nexcept SystemExit:\n    pass\n"
              "print(sorted(m for m in sys.modules if m.startswith(('resect.core.metadata', "
              "'resect.core.importers', 'resect.core.odm', 'osgeo'))))")
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().splitlines()[-1] == "[]"


def test_console_script_exits_with_mains_code_after_freezing_the_collector(monkeypatch):
    """``resect`` (and ``python -m resect``) run :func:`run`: main's exit code; the garbage
    collector off during the start-up, on (the start-up's objects frozen) from the command's
    start, and everything frozen before the exit (the shutdown's collections are skipped)."""
    import gc
    from importlib.metadata import entry_points

    from resect.core.cli import app

    scripts = {e.name: e.value for e in entry_points(group="console_scripts") if e.name == "resect"}
    assert scripts == {"resect": "resect.core.cli:run"}
    calls = []
    for name in ("disable", "enable", "freeze"):
        monkeypatch.setattr(gc, name, lambda name=name: calls.append(name))

    def fake_main():
        calls.append("main")
        app._end_start_up()  # where main calls it: before the handler
        calls.append("handler")
        return 3

    monkeypatch.setattr(app, "main", fake_main)
    with pytest.raises(SystemExit) as done:
        app.run()
    assert done.value.code == 3
    assert calls == ["disable", "main", "freeze", "enable", "handler", "freeze"]


def test_main_turns_the_collector_on_before_the_command(tmp_path, monkeypatch):
    """Started by :func:`run` (collector off), main turns it on before the command's handler."""
    import gc

    from resect.core.cli import app, solve_command

    seen = []
    monkeypatch.setattr(solve_command, "_solve", lambda args: seen.append(gc.isenabled()) or 0)
    monkeypatch.setattr(gc, "freeze", lambda: None)  # the test process's objects stay collectable
    gc.disable()
    app._START_UP["gc_off"] = True
    try:
        assert app.main(["solve", str(tmp_path / "g.csv"), "--focal-length", "50"]) == 0
    finally:
        gc.enable()
        app._START_UP["gc_off"] = False
    assert seen == [True]


BATCH_ENDS = r"""
import atexit, gc, sys
from pathlib import Path
folder = Path(sys.argv[2])
rows = [f"IMG_{b},p{k},{100 + 37 * k + b}.5,{200 + 53 * (k * k % 7) + b}.25,{k * 10},{(k * k) % 7 * 9},"
        f"{k % 3}" for b in range(300) for k in range(6)]
(folder / "g.csv").write_text("image,id,col,row,X,Y,Z\n" + "\n".join(rows) + "\n")
args = ["solve-batch", str(folder / "g.csv"), "--focal-length", "50", "--pixel-size", "0.005",
        "--image-size", "4000", "3000", "-o", str(folder / "out.csv"), "--engine", "numba"]
atexit.register(lambda: print("END", "scipy" in sys.modules, gc.get_freeze_count() > 0, flush=True))
from resect.core.cli import app
if sys.argv[1] == "run":
    sys.argv = ["resect", *args]
    app.run()
code = app.main(args)
sys.exit(code)
"""


@pytest.mark.parametrize("how", ["run", "main"])
def test_batch_tunes_only_the_console_scripts_own_process(tmp_path, how):
    """The console script (run): numba started without scipy, the start-up frozen out of the
    collector; main() inside a host process (a test, Processing) leaves both as they were."""
    pytest.importorskip("numba")
    p = subprocess.run([sys.executable, "-c", BATCH_ENDS, how, str(tmp_path)], capture_output=True,
                       text=True, timeout=1200)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "out.csv").read_text().count("\n") == 301
    scipy_loaded, frozen = p.stdout.split()[-2:]
    if how == "run":
        assert scipy_loaded == "False" and frozen == "True"
    else:
        assert frozen == "False"
