"""Inputs: the camera from EXIF (through GDAL) and remembered per image; the w-test column;
translations (English and Simplified Chinese, from the QGIS locale)."""

import importlib.util
import re

import numpy as np
import pytest
from qgis.core import QgsSettings
from qgis.PyQt.QtCore import QCoreApplication, Qt, QTranslator
from resect.core.control import read_csv
from resect.core.rotation import matrix_from_angles
from resect.plugin import i18n
from resect.plugin.exif import camera_from_exif, exif_number, read_exif_camera
from resect.plugin.pair_model import COL
from resect.plugin.pairs import Pair

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


# ------------------------------------------------------------------------- EXIF
@pytest.mark.parametrize("text, value", [("(153.24)", 153.24), ("35/1", 35.0), ("(4000) (3000)", 4000.0),
                                         ("28", 28.0), ("", None), ("abc", None), (None, None)])
def test_exif_numbers_as_gdal_shows_them(text, value):
    assert exif_number(text) == value


def test_camera_from_exif_focal_plane_resolution_units():
    md = {"EXIF_FocalLength": "(24)", "EXIF_FocalPlaneXResolution": "(2000)",
          "EXIF_FocalPlaneYResolution": "(2500)", "EXIF_FocalPlaneResolutionUnit": "3"}  # per cm
    cam = camera_from_exif(md, 4000, 3000)
    assert cam["focal_length"] == 24.0
    np.testing.assert_allclose(cam["pixel_size"], [10 / 2000, 10 / 2500])
    assert (cam["width"], cam["height"]) == (4000, 3000)
    md["EXIF_FocalPlaneResolutionUnit"] = "2"  # per inch
    np.testing.assert_allclose(camera_from_exif(md, 4000, 3000)["pixel_size"], [25.4 / 2000, 25.4 / 2500])
    md["EXIF_FocalPlaneResolutionUnit"] = "1"  # no unit: no pixel size
    assert "pixel_size" not in camera_from_exif(md, 4000, 3000)


def test_camera_from_exif_scales_a_resized_copy_and_estimates_from_35mm():
    md = {"EXIF_FocalLength": "(8.8)", "EXIF_FocalPlaneXResolution": "(1000)",
          "EXIF_FocalPlaneResolutionUnit": "4", "EXIF_PixelXDimension": "5472",
          "EXIF_PixelYDimension": "3648"}
    cam = camera_from_exif(md, 2736, 1824)  # a half-size copy: pixels twice as big
    np.testing.assert_allclose(cam["pixel_size"], [0.002, 0.002])
    est = camera_from_exif({"EXIF_FocalLength": "(8.8)", "EXIF_FocalLengthIn35mmFilm": "24"}, 5472, 3648)
    np.testing.assert_allclose(est["pixel_size"][0], 36 * 8.8 / 24 / 5472)
    assert est["sources"] == ["EXIF_FocalLength", "EXIF_FocalLengthIn35mmFilm"]


def _jpeg_with_exif(path, md, size=(320, 240)):
    from osgeo import gdal

    mem = gdal.GetDriverByName("MEM").Create("", size[0], size[1], 1, gdal.GDT_Byte)
    mem.GetRasterBand(1).Fill(128)
    mem.SetMetadata(md)
    gdal.GetDriverByName("JPEG").CreateCopy(str(path), mem)
    return str(path)


def test_exif_pre_fills_the_camera_and_it_is_remembered_per_image(dock, tmp_path):
    path = _jpeg_with_exif(tmp_path / "drone.jpg", {
        "EXIF_FocalLength": "(8.8)", "EXIF_FocalPlaneXResolution": "(400)",
        "EXIF_FocalPlaneYResolution": "(400)", "EXIF_FocalPlaneResolutionUnit": "4"})
    assert read_exif_camera(path)["focal_length"] == 8.8
    dock.set_image(path)
    values = dock.inputs.camera_values()
    assert values["focal_length"] == 8.8 and values["px"] == pytest.approx(0.0025)
    assert "EXIF" in dock.inputs.camera_source.text()
    # the analyst corrects the focal length: remembered for this image
    edit = dock.inputs.camera_edits["focal_length"]
    edit.setText("8.6")
    edit.editingFinished.emit()
    other = _jpeg_with_exif(tmp_path / "other.jpg", {"EXIF_FocalLength": "(35)"})
    dock.set_image(other)
    assert dock.inputs.camera_values()["focal_length"] == 35.0
    dock.set_image(path)
    assert dock.inputs.camera_values()["focal_length"] == 8.6
    assert "remembered" in dock.inputs.camera_source.text()
    size = dock.inputs.size_label.text()
    assert "320" in size and "240" in size


# ------------------------------------------------------------------------- w-test
def _synthetic_pairs(n=9, blunder=(4, 6.0)):
    """n ground points seen by the textbook camera; one image point off by some pixels."""
    rng = np.random.default_rng(3)
    f, px, W = 153.24, 0.1, 2300
    C = np.array([39795.0, 27476.0, 7572.0])
    R = matrix_from_angles(np.radians([0.5, -0.3, 10.0]), "pok")
    ground = np.column_stack([rng.uniform(36000, 41000, n), rng.uniform(24500, 31500, n),
                              rng.uniform(500, 2500, n)])
    cam = (ground - C) @ R  # camera coordinates Rᵀ(P − C)
    xy = -f * cam[:, :2] / cam[:, 2:3]
    col = xy[:, 0] / px + W / 2
    row = W / 2 - xy[:, 1] / px
    k, d = blunder
    col[k] += d
    return [Pair(key=i + 1, pid=f"P{i + 1}", col=col[i], row=row[i], X=ground[i, 0], Y=ground[i, 1],
                 Z=ground[i, 2]) for i in range(n)]


def test_w_test_flags_the_blunder(dock, example):
    dock.set_image(str(example / "photo.png"))
    dock.load_camera(str(example / "photo.camera.json"))
    dock.model.set_pairs(_synthetic_pairs())
    dock.solve_now()
    model = dock.model
    report = dock.solver.last_outcome.report
    assert report["snooping"]["suspect"] == "P5"
    w = [model.data(model.index(r, COL["w"])) for r in range(model.rowCount())]
    assert "⚠" in w[4] and all("⚠" not in x for k, x in enumerate(w) if k != 4)
    row = report["snooping"]["points"][4]
    assert float(w[4].split()[0]) == pytest.approx(max(abs(row["wx"]), abs(row["wy"])), abs=0.006)
    assert model.data(model.index(4, COL["id"]), Qt.ItemDataRole.ForegroundRole) is not None
    assert "blunder" in dock.result.warnings.text()


# ------------------------------------------------------------------------- translations
def _extractor():
    script = ROOT / "resources" / "i18n" / "update_translations.py"
    spec = importlib.util.spec_from_file_location("update_translations", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _placeholders(text):
    return sorted(re.findall(r"\{[^{}]*\}", text))


def test_every_plugin_string_has_a_chinese_translation_in_the_shipped_qm():
    """Every string of the plugin's window (the Processing provider's are kept in the same .ts
    by resources/i18n/update_translations.py; until translated they fall back to English)."""
    mod = _extractor()
    messages = mod.extract(skip=("processing",))
    ts = mod.read_ts(ROOT / "resources" / "i18n" / "resect_zh_CN.ts")
    assert {t for t, _, _ in messages} <= set(ts)  # the .ts is up to date with the code
    for lang in ("zh_CN", "en"):
        translator = QTranslator()
        assert translator.load(str(ROOT / "resources" / "i18n" / f"resect_{lang}.qm"))
        QCoreApplication.installTranslator(translator)
        try:
            for text, where, _ in messages:
                got = i18n.tr(text)
                if lang == "en":
                    assert got == text
                    continue
                assert got != text or text in SAME_IN_CHINESE, \
                    f"{text!r} ({where}) is not in resect_zh_CN.qm: run resources/i18n/update_translations.py"
                assert _placeholders(got) == _placeholders(text), text
        finally:
            QCoreApplication.removeTranslator(translator)


SAME_IN_CHINESE = {"JSON (*.json)", "CSV (*.csv)", "x0 (mm)", "y0 (mm)", "φ-ω-κ (pok)", "ω-φ-κ (opk)", "σ",
                   "Resect", "σ0 (mm)"}


def test_the_qgis_locale_chooses_the_translation(full_iface, qgis_new_project, flush):
    import resect

    settings = QgsSettings()
    old = (settings.value("locale/overrideFlag", False, type=bool), settings.value("locale/userLocale", ""))
    try:
        settings.setValue("locale/overrideFlag", True)
        settings.setValue("locale/userLocale", "zh_CN")
        assert i18n.qgis_locale() == "zh_CN"
        plug = resect.classFactory(full_iface)
        plug.initGui()
        try:
            assert plug.action.text() == "Resect：空间后方交会"
            assert plug.dock.result.metadata_button.text() == "写入元数据"
            assert plug.dock.model.headerData(COL["v"], Qt.Orientation.Horizontal) == "|v| 像素"
        finally:
            plug.unload()
            flush()
        assert QCoreApplication.translate("Resect", "Write metadata") == "Write metadata"  # removed
        settings.setValue("locale/userLocale", "en_US")
        assert i18n.qm_path("de_DE") is None
    finally:
        settings.setValue("locale/overrideFlag", old[0])
        settings.setValue("locale/userLocale", old[1])


def test_textbook_fixture_is_what_the_example_says(example):
    pts = read_csv(example / "gcps.csv")
    assert list(pts.ids) == ["1", "2", "3", "4"]


def test_points_rows_matched_to_control_by_position():
    from resect.plugin.control_layer import ControlFeature
    from resect.plugin.exchange import pairs_from_points

    features = [ControlFeature(10, "A", 1000.0, 2000.0, 5.0), ControlFeature(11, "B", 1500.0, 2600.0, 7.0)]
    map_xy = [(1500.0, 2600.0), (1000.0, 2000.0), (1000.0, 2000.0), (3.0, 4.0)]
    pixel = [(1.0, 2.0), (3.0, 4.0), (5.0, 6.0), (7.0, 8.0)]
    pairs, unmatched = pairs_from_points(map_xy, pixel, [True, False, True, True], features, first_key=5)
    assert [p.pid for p in pairs] == ["B", "A", "gcp3", "gcp4"]  # a second row on A is not A again
    assert [p.key for p in pairs] == [5, 6, 7, 8]
    assert pairs[0].fid == 11 and pairs[0].Z == 7.0 and pairs[0].role == "control"
    assert pairs[1].role == "unused"  # enable = 0
    assert unmatched == 2 and not pairs[3].complete and pairs[3].role == "unused"
