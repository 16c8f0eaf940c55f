"""resect:writemetadata and resect:exportorientations under processing.run, against the core's own
write_metadata / export on the textbook example (photo.png is the synthetic 2300 × 2300 scan)."""

import json
import shutil
from pathlib import Path

import pytest
from qgis.core import QgsProcessingException
from resect.core.cli import main as cli_main
from resect.core.metadata import export, read_metadata, write_metadata

ROOT = Path(__file__).resolve().parents[2]
TEXTBOOK = ROOT / "resources" / "examples" / "textbook"
GCPS = TEXTBOOK / "gcps.csv"
CAMERA = TEXTBOOK / "photo.camera.json"
PHOTO = TEXTBOOK / "photo.png"


def cli_report(path, *extra):
    assert cli_main(["solve", str(GCPS), "--camera", str(CAMERA), "--format", "json", "-o", str(path),
                     *extra]) == 0
    return path


def photo_copy(folder, name="photo.png"):
    folder.mkdir(parents=True, exist_ok=True)
    return Path(shutil.copyfile(PHOTO, folder / name))


def stored(image):
    """The exact result read back from the image, without the time of writing."""
    found = read_metadata(str(image))["resect"]
    assert found is not None
    found.pop("timestamp", None)
    return found


def test_write_metadata_equals_core(processing, tmp_path):
    report = cli_report(tmp_path / "photo.json", "--crs", "EPSG:32650")
    ours, theirs = photo_copy(tmp_path / "ours"), photo_copy(tmp_path / "core")
    res = processing.run("resect:writemetadata", {"REPORT": str(report), "IMAGE": str(ours)})
    write_metadata(str(theirs), str(report))
    assert res["OUTPUT"] == str(ours)
    summary = json.loads(res["SUMMARY"])
    assert sorted(w["part"] for w in summary["written"]) == ["gdal", "xmp"]  # PNG: no EXIF GPS
    assert stored(ours) == stored(theirs)
    assert stored(ours)["position"] == json.loads(report.read_text())["position"]
    assert Path(str(ours) + ".aux.xml").exists()


def test_write_metadata_parts_and_backup(processing, tmp_path):
    report = cli_report(tmp_path / "photo.json")
    image = photo_copy(tmp_path)
    before = image.read_bytes()
    res = processing.run("resect:writemetadata", {"REPORT": str(report), "IMAGE": str(image),
                                                  "PARTS": ["gdal"], "BACKUP": True})
    summary = json.loads(res["SUMMARY"])
    assert [w["part"] for w in summary["written"]] == ["gdal"]
    assert image.read_bytes() == before  # the GDAL domain of a PNG lives in the sidecar
    assert Path(summary["backup"]).read_bytes() == before
    assert stored(image)["frame"] == "cartesian"


def test_resection_writes_into_image(processing, tmp_path):
    image = photo_copy(tmp_path)
    out = tmp_path / "r.json"
    processing.run("resect:resection", {"CONTROL_FILE": str(GCPS), "CAMERA": str(CAMERA), "IMAGE": str(image),
                                        "REPORT": str(out)})
    report = json.loads(out.read_text())
    assert stored(image)["position"] == report["position"]
    assert stored(image)["rotation_matrix"] == report["rotation_matrix"]


@pytest.mark.parametrize("change, message", [
    ({"PARTS": ["gdal", "foo"]}, "PARTS: unknown value 'foo' (use one or more of gdal, xmp, exif)"),
    ({"IMAGE": "/nonexistent/photo.png"}, "IMAGE: /nonexistent/photo.png: no such file"),
    ({"REPORT": str(CAMERA)}, "not a Resect report (no 'position')"),
], ids=["parts", "image", "report"])
def test_write_metadata_bad_parameters(processing, tmp_path, change, message):
    params = {"REPORT": str(cli_report(tmp_path / "photo.json")), "IMAGE": str(photo_copy(tmp_path)),
              **change}
    with pytest.raises(QgsProcessingException) as info:
        processing.run("resect:writemetadata", params)
    assert message in str(info.value)


def test_write_metadata_core_refusal_is_a_message(processing, tmp_path):
    """The core refuses an image whose size is not the camera's: its message, nothing changed."""
    small = tmp_path / "small.png"
    from osgeo import gdal

    gdal.Translate(str(small), str(PHOTO), width=100, height=100)
    before = small.read_bytes()
    with pytest.raises(QgsProcessingException) as info:
        processing.run("resect:writemetadata", {"REPORT": str(cli_report(tmp_path / "photo.json")),
                                                "IMAGE": str(small)})
    assert "Traceback" not in str(info.value) and "100" in str(info.value)
    assert small.read_bytes() == before


def block(tmp_path):
    """Two images' reports in EPSG:32650 (the second with another focal length)."""
    a = cli_report(tmp_path / "IMG_1.json", "--crs", "EPSG:32650")
    b = cli_report(tmp_path / "IMG_2.json", "--crs", "EPSG:32650", "--focal-length", "152")
    return [str(a), str(b)]


@pytest.mark.parametrize("fmt, angles", [("geotxt", None), ("metashape", None), ("metashape", "ypr"),
                                         ("geopose", None), ("stac", None)])
def test_export_equals_core(processing, tmp_path, fmt, angles):
    reports = block(tmp_path)
    out = tmp_path / f"out.{fmt}"
    params = {"REPORTS": reports, "FORMAT": fmt, "OUTPUT": str(out)}
    if angles:
        params["ANGLES"] = angles
    res = processing.run("resect:exportorientations", params)
    assert res["OUTPUT"] == str(out)
    expected = export(reports, fmt, None, angles=angles)
    got = out.read_text(encoding="utf-8")
    if fmt == "stac":  # the time of export is in the items
        got, expected = json.loads(got), json.loads(expected)
        for item in got["features"] + expected["features"]:
            for key in ("created", "datetime"):
                item["properties"].pop(key, None)
    assert got == expected
    if fmt == "geotxt":
        lines = out.read_text().splitlines()
        assert lines[0] == "EPSG:32650" and [ln.split()[0] for ln in lines[1:]] == ["IMG_1", "IMG_2"]


@pytest.mark.parametrize("change, message", [
    ({"ANGLES": "ypr"}, "ANGLES: applies to the metashape format only (FORMAT is geotxt)"),
    ({"FORMAT": "kml"}, "FORMAT: unknown value 'kml' (use one of geotxt, metashape, geopose, stac)"),
    ({"REPORTS": [str(CAMERA)]}, "not a Resect report (no 'position')"),
], ids=["angles", "format", "report"])
def test_export_bad_parameters(processing, tmp_path, change, message):
    params = {"REPORTS": block(tmp_path), "FORMAT": "geotxt", "OUTPUT": str(tmp_path / "geo.txt"), **change}
    with pytest.raises(QgsProcessingException) as info:
        processing.run("resect:exportorientations", params)
    assert message in str(info.value)
    assert not (tmp_path / "geo.txt").exists()


def test_export_core_refusal_is_a_message(processing, tmp_path):
    """geo.txt needs a CRS: a cartesian report is refused by the core with its message."""
    reports = [str(cli_report(tmp_path / "plain.json"))]
    with pytest.raises(QgsProcessingException) as info:
        processing.run("resect:exportorientations", {"REPORTS": reports, "FORMAT": "geotxt",
                                                     "OUTPUT": str(tmp_path / "geo.txt")})
    assert "CRS" in str(info.value) and "Traceback" not in str(info.value)
    assert not (tmp_path / "geo.txt").exists()


def test_model_chains_resection_into_metadata(processing, tmp_path):
    """The model designer's use: resect:resection's REPORT feeds resect:writemetadata's REPORT."""
    from qgis.core import (
        QgsProcessingModelAlgorithm,
        QgsProcessingModelChildAlgorithm,
        QgsProcessingModelChildParameterSource,
        QgsProcessingModelOutput,
    )

    image = photo_copy(tmp_path)
    model = QgsProcessingModelAlgorithm("resect_chain", "tests")
    solve_step = QgsProcessingModelChildAlgorithm("resect:resection")
    solve_step.setChildId("solve")
    for name, value in (("CONTROL_FILE", str(GCPS)), ("CAMERA", str(CAMERA)), ("CRS", "EPSG:32650")):
        solve_step.addParameterSources(name, [QgsProcessingModelChildParameterSource.fromStaticValue(value)])
    output = QgsProcessingModelOutput("report", "report")
    output.setChildId("solve")
    output.setChildOutputName("REPORT")
    solve_step.setModelOutputs({"report": output})
    model.addChildAlgorithm(solve_step)
    write_step = QgsProcessingModelChildAlgorithm("resect:writemetadata")
    write_step.setChildId("write")
    write_step.addParameterSources("REPORT", [QgsProcessingModelChildParameterSource.fromChildOutput(
        "solve", "REPORT")])
    write_step.addParameterSources("IMAGE", [QgsProcessingModelChildParameterSource.fromStaticValue(
        str(image))])  # runs after "solve": it takes that step's output
    model.addChildAlgorithm(write_step)
    report = tmp_path / "model.json"
    processing.run(model, {"solve:report": str(report)})
    data = json.loads(report.read_text())
    assert data["frame"] == "local" and data["crs"]["epsg"] == 32650
    assert stored(image)["position"] == data["position"]


def test_export_warns_when_labels_come_from_report_file_names(processing, tmp_path):
    """The reports of `resect solve` have no 'image' key: the export names the images after the
    report files, and the feedback says so as a warning (the other package matches the names)."""
    from qgis.core import QgsProcessingFeedback

    class Feedback(QgsProcessingFeedback):
        def __init__(self):
            super().__init__()
            self.warnings = []

        def pushWarning(self, text):
            self.warnings.append(text)
            super().pushWarning(text)

    reports = block(tmp_path)
    fb = Feedback()
    processing.run("resect:exportorientations", {"REPORTS": reports, "FORMAT": "geotxt",
                                                 "OUTPUT": str(tmp_path / "geo.txt")}, feedback=fb)
    assert len(fb.warnings) == 1
    assert "report file names" in fb.warnings[0] and "IMG_1 (from IMG_1.json)" in fb.warnings[0]
    named = []
    for k, path in enumerate(reports):
        data = json.loads(Path(path).read_text())
        data["image"] = f"photo_{k}.png"
        named.append(tmp_path / f"named_{k}.json")
        named[-1].write_text(json.dumps(data))
    fb = Feedback()
    processing.run("resect:exportorientations", {"REPORTS": [str(p) for p in named], "FORMAT": "geotxt",
                                                 "OUTPUT": str(tmp_path / "geo2.txt")}, feedback=fb)
    assert fb.warnings == []
