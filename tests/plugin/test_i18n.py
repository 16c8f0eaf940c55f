"""The Chinese translation found for every code QGIS and the systems use for Simplified Chinese
(QGIS's own ``zh-Hans`` first), none forced on Traditional Chinese, and the Processing
algorithms' help texts translated in the shipped .qm."""

import re

import pytest
from qgis.core import QgsSettings
from qgis.PyQt.QtCore import QCoreApplication, QTranslator
from resect.plugin import i18n

CJK = re.compile(r"[\u4e00-\u9fff]")


@pytest.mark.parametrize("code", ["zh-Hans", "zh_Hans", "zh-CN", "zh_CN", "zh", "zh_SG", "zh-Hans-CN",
                                  "zh_Hans_CN", "zh_CN.UTF-8", "ZH-hans"])
def test_every_spelling_of_simplified_chinese_finds_the_translation(code):
    assert i18n.translation_name(code) == "zh_CN"
    assert i18n.qm_path(code).endswith("resect_zh_CN.qm")


@pytest.mark.parametrize("code", ["zh-Hant", "zh_TW", "zh_HK", "zh_MO", "zh_Hant_TW"])
def test_traditional_chinese_is_not_given_simplified_characters(code):
    assert i18n.qm_path(code) is None


@pytest.mark.parametrize("code, name", [("en_US", "en_US"), ("pt-BR", "pt_BR"), ("de_DE", "de_DE"),
                                        ("sr@latin", "sr"), ("", "")])
def test_other_codes(code, name):
    assert i18n.translation_name(code) == name
    assert i18n.qm_path("de_DE") is None and i18n.qm_path("en_US").endswith("resect_en.qm")


@pytest.fixture()
def user_locale():
    settings = QgsSettings()
    old = (settings.value("locale/overrideFlag", False, type=bool), settings.value("locale/userLocale", ""))

    def choose(code):
        settings.setValue("locale/overrideFlag", True)
        settings.setValue("locale/userLocale", code)

    yield choose
    settings.setValue("locale/overrideFlag", old[0])
    settings.setValue("locale/userLocale", old[1])


@pytest.mark.parametrize("code", ["zh-Hans", "zh_CN", "zh-CN", "zh_Hans"])
def test_the_plugin_is_chinese_with_qgis_s_chinese(code, user_locale, full_iface, qgis_new_project, flush):
    import resect

    user_locale(code)
    assert i18n.qgis_locale() == code
    plug = resect.classFactory(full_iface)
    plug.initGui()
    try:
        assert plug.action.text() == "Resect：空间后方交会"
        assert plug.dock.pick_action.text() == "采集点对（先影像，后地图）"
        assert plug.dock.result.offer_button.text() == "剔除这些点"
    finally:
        plug.unload()
        flush()
    assert QCoreApplication.translate("Resect", "Write metadata") == "Write metadata"  # removed again


def test_the_processing_help_texts_are_translated():
    from resect.plugin.processing.base import conventions_help
    from resect.plugin.processing.export_algorithm import ExportOrientationsAlgorithm
    from resect.plugin.processing.metadata_algorithm import WriteMetadataAlgorithm
    from resect.plugin.processing.resection_algorithm import ResectionAlgorithm

    texts = {"conventions": conventions_help}
    for cls in (ResectionAlgorithm, WriteMetadataAlgorithm, ExportOrientationsAlgorithm):
        texts[cls.__name__] = cls().shortHelpString
    english = {name: f() for name, f in texts.items()}
    translator = QTranslator()
    assert translator.load(i18n.qm_path("zh-Hans"))
    QCoreApplication.installTranslator(translator)
    try:
        chinese = {name: f() for name, f in texts.items()}
    finally:
        QCoreApplication.removeTranslator(translator)
    def words(text):  # English words (formulas, units and names are short or kept as they are)
        return re.findall(r"[A-Za-z]{5,}", re.sub(r"<[^>]+>", "", text))

    for name in texts:
        assert chinese[name] != english[name], name
        # Chinese throughout, not one translated heading over English paragraphs
        assert len(CJK.findall(chinese[name])) > 100, name
        assert len(words(chinese[name])) < 0.25 * len(words(english[name])), (name, words(chinese[name]))


def test_the_core_catalogue_follows_the_plugin_locale():
    from resect.core import i18n as core_i18n
    from resect.plugin.i18n import install_translator, remove_translator

    translator = install_translator("zh-Hans")
    try:
        assert core_i18n.language() == "zh_CN"
        assert core_i18n._("Exterior orientation") == "外方位元素"
    finally:
        remove_translator(translator)
    assert core_i18n.language() == ""


def test_core_errors_and_notes_shown_in_the_plugin_s_language(qtbot):
    """The core's sentences (built in English, kept so in the report) are shown translated, with
    their values: a warning in the result panel, a metadata note, a Processing error."""
    from pathlib import Path

    from resect.core import Camera, ResectError, read_csv, solve, to_dict
    from resect.plugin.i18n import core_text, install_translator, remove_translator
    from resect.plugin.outputs import written_html
    from resect.plugin.processing.base import translate_message
    from resect.plugin.result_widget import ResultWidget

    textbook = Path(__file__).resolve().parents[2] / "resources" / "examples" / "textbook"
    outcome = solve(read_csv(textbook / "gcps.csv"), Camera.from_json(textbook / "camera.json"))
    report = to_dict(outcome)
    english = [w["message"] for w in report["warnings"]]
    written = {"written": [], "skipped": [{"part": "exif", "why": "the report has no position_wgs84"}],
               "notes": ["removed earlier Resect values from /data/IMG_7.tif.xmp"]}
    widget = ResultWidget()
    qtbot.addWidget(widget)
    translator = install_translator("zh-Hans")
    try:
        widget.set_report(report, "", 0.0)
        shown = widget.warnings.text()
        assert "Xs 与 phi 高度相关" in shown and not any(m in shown for m in english)
        page = written_html(written, "/data/IMG_7.tif")
        assert "报告中没有 position_wgs84" in page and "已从 /data/IMG_7.tif.xmp 删除先前的 Resect 值" in page
        error = ResectError("point P 12: X = 5e+12 is too large to be a coordinate (|X| > 1e+09): a typo, "
                            "or a value in another unit?")
        assert core_text(error) == translate_message(str(error)) == (
            "点 P 12：X = 5e+12 作为坐标过大（|X| > 1e+09）：输入错误，还是用了其他单位的值？")
    finally:
        remove_translator(translator)
    assert core_text(error) == str(error)  # English again
    assert report["warnings"][0]["message"] == english[0]  # the report itself never changes


def test_core_refusals_of_the_image_and_the_camera_form_in_the_plugin_s_language(tmp_path):
    """An image the core refuses (cut short) and a camera value the core refuses, shown in the
    plugin's language with their values; English again without the translator."""
    from pathlib import Path

    from resect.core import Camera, ResectError
    from resect.plugin.i18n import install_translator, remove_translator
    from resect.plugin.image_canvas import ImageOpenError, open_checked
    from resect.plugin.inputs_widget import _core_reason

    textbook = Path(__file__).resolve().parents[2] / "resources" / "examples" / "textbook"
    cut = tmp_path / "photo 2.png"
    data = (textbook / "photo.png").read_bytes()
    cut.write_bytes(data[: len(data) // 3])
    bad = {"focal_length": 35.0, "pixel_size": [0.005, 0.005], "width": 0, "height": 10}

    def refused(path):  # the text only: a kept traceback would hold GDAL's objects past its teardown
        try:
            open_checked(str(path))
        except ImageOpenError as exc:
            return str(exc)
        raise AssertionError(f"{path} opened")

    def refusals(source):
        with pytest.raises(ResectError) as camera:
            Camera.from_dict(bad, source=source)
        reason = _core_reason(str(camera.value), camera.value.field, source)
        return refused(cut), refused(tmp_path / "none.png"), reason

    english = refusals("camera")
    assert english[0].startswith("the image does not decode completely (") and english[0].endswith(
        "): truncated or damaged")
    assert english[1:] == ("no such file", "must be a positive whole number of pixels, got 0")
    translator = install_translator("zh_CN")
    try:
        zh = refusals(i18n.tr("camera"))
    finally:
        remove_translator(translator)
    assert zh[0].startswith("影像无法完整解码（") and zh[0].endswith("）：文件被截断或已损坏"), zh[0]
    byte = re.search(r"at byte (\d+) inside its chunks, before the IEND chunk", english[0]).group(1)
    assert zh[0] == (f"影像无法完整解码（文件在第 {byte} 字节处、IEND 块之前的数据块中结束）："
                     "文件被截断或已损坏")
    assert zh[1:] == ("文件不存在", "必须是正整数像素数，实际为 0")
    assert refusals("camera") == english


def test_the_dem_notes_in_processing_s_log_in_the_plugin_s_language(tmp_path):
    from osgeo import gdal
    from resect.core.dem import read_dem
    from resect.plugin.i18n import install_translator, remove_translator
    from resect.plugin.processing.pose_use import push_notes

    class Feedback:
        def __init__(self):
            self.lines = []

        def pushInfo(self, text):  # noqa: N802 - QgsProcessingFeedback's name
            self.lines.append(text)

    path = tmp_path / "dem 1.tif"
    ds = gdal.GetDriverByName("GTiff").Create(str(path), 3, 3, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((0.0, 1.0, 0.0, 3.0, 0.0, -1.0))
    ds.GetRasterBand(1).Fill(10.0)
    ds = None
    notes = read_dem(str(path)).notes
    assert [code for code, _ in notes] == ["dem_sigma_unknown"]
    english, chinese = Feedback(), Feedback()
    push_notes(english, notes)
    translator = install_translator("zh_CN")
    try:
        push_notes(chinese, notes)
    finally:
        remove_translator(translator)
    assert english.lines == [f"{path}: no vertical accuracy stated for the DEM; the σ of the intersections "
                             "come from the pose alone"]
    assert chinese.lines == [f"{path}：未说明 DEM 的高程精度；交会点的 σ 仅来自位姿"]
