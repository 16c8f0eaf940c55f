"""The core's message catalogue: English by default and unchanged, zh_CN complete.

The text report and the messages a person reads are translated; the report JSON (keys and
values, the warnings' sentences included) never is.
"""

import json
import re
import string
from pathlib import Path

import pytest
from resect.core import Camera, Note, ResectError, i18n, read_csv, solve, to_json, to_text
from resect.core.cli import main

ROOT = Path(__file__).resolve().parents[2]
TEXTBOOK = ROOT / "resources" / "examples" / "textbook"
GOLDEN = Path(__file__).resolve().parent / "data" / "golden"
PO = ROOT / "resources" / "i18n" / "core" / "resect_zh_CN.po"




@pytest.fixture(scope="module")
def textbook():
    return solve(read_csv(TEXTBOOK / "gcps.csv"), Camera.from_json(TEXTBOOK / "camera.json"))


@pytest.mark.parametrize("code", ["zh_CN", "zh-CN", "zh-Hans", "zh_Hans", "zh-Hans-CN", "zh_CN.UTF-8",
                                  "zh_SG", "ZH_cn", "zh_CN:en"])
def test_every_spelling_of_simplified_chinese_finds_the_catalogue(code):
    try:
        assert i18n.set_language(code) == "zh_CN"
        assert i18n._("Exterior orientation") == "外方位元素"
    finally:
        i18n.set_language(None)


@pytest.mark.parametrize("code", ["", None, "C", "C.UTF-8", "POSIX", "en_US.UTF-8", "zh_TW", "zh-Hant",
                                  "de_DE"])
def test_other_languages_are_english(code):
    assert i18n.set_language(code) == ""
    assert i18n._("Exterior orientation") == "Exterior orientation"
    assert i18n.translate_message("point 5: far off") == "point 5: far off"


def test_environment_order():
    env = {"LANG": "de_DE.UTF-8", "LC_ALL": "zh_CN.UTF-8", "RESECT_LANG": ""}
    assert i18n.language_from_environment(env) == "zh_CN.UTF-8"
    env["RESECT_LANG"] = "en"
    assert i18n.language_from_environment(env) == "en"
    assert i18n.language_from_environment({}) == ""


def test_english_report_is_byte_identical_to_the_golden_one(textbook):
    i18n.set_language("en")
    assert to_text(textbook) == (GOLDEN / "textbook.txt").read_text(encoding="utf-8")


def test_the_textbook_report_in_chinese_has_no_untranslated_label(textbook, chinese, catalogue_compiler):
    text = "\n".join(line for line in to_text(textbook).splitlines() if not line.startswith("Resect "))
    catalogue = catalogue_compiler.parse_po(PO)
    report_strings = {k for k, v in catalogue_compiler.extract(ROOT / "core").items()
                      if v.startswith(("core/report.py", "core/snooping.py", "core/diagnostics.py"))}
    left = []
    for msgid in report_strings:
        # the literal pieces of each label (placeholders aside) must not be left in English
        for literal, *_ in string.Formatter().parse(msgid):
            piece = literal.strip(" :;,()")
            if len(piece) >= 4 and re.search(r"[a-z]{3}", piece) and re.search(
                    r"(?<![\w-])" + re.escape(piece) + r"(?![\w-])", text):
                left.append(piece)
        assert catalogue[msgid], msgid
    assert not left, left
    assert "外方位元素" in text and "像点残差" in text and "相关系数矩阵" in text


def test_report_json_is_never_translated(textbook, chinese):
    d = json.loads(to_json(textbook))
    i18n.set_language(None)
    assert d == json.loads(to_json(textbook))


def test_catalogue_complete_and_compiled(catalogue_compiler):
    compiler = catalogue_compiler
    assert compiler.problems(PO) == []
    entries = compiler.parse_po(PO)
    assert len(entries) > 30
    assert all(v.strip() for v in entries.values()), [k for k, v in entries.items() if not v.strip()]
    # the placeholders of every translation are those of its English text
    for msgid, msgstr in entries.items():
        fields = sorted(f for _, f, _, _ in string.Formatter().parse(msgid) if f is not None)
        assert sorted(f for _, f, _, _ in string.Formatter().parse(msgstr) if f is not None) == fields, msgid


def test_a_stale_mo_is_found(tmp_path, catalogue_compiler):
    compiler = catalogue_compiler
    po = tmp_path / PO.name
    po.write_text(PO.read_text(encoding="utf-8").replace('msgstr "外方位元素"', 'msgstr "外方位"'),
                  encoding="utf-8")
    po.with_suffix(".mo").write_bytes(PO.with_suffix(".mo").read_bytes())
    assert any("not the compilation" in p for p in compiler.problems(po))


def test_warning_sentences_translated_in_the_text_only(textbook, chinese):
    english = [w.message for w in textbook.warnings]
    assert any(m.startswith("Xs and phi are highly correlated") for m in english)
    d = json.loads(to_json(textbook))
    assert [w["message"] for w in d["warnings"]] == english  # the JSON keeps the English sentence
    text = to_text(textbook)
    assert "Xs 与 phi 高度相关" in text and "摄站沿 X 方向的平移" in text and "1.11 m" in text
    for message in english:
        assert message not in text


def test_translate_message_fills_the_values_in():
    english = ("σ0 = 0.1234 mm is far above measuring precision (rays off by 0.8 mrad): the pose is "
               "doubtful; check point P7 first, the ids, the coordinates and the interior orientation")
    try:
        i18n.set_language("zh_CN")
        zh = i18n.translate_message(english)
        assert zh.startswith("σ0 = 0.1234 mm 远大于量测精度") and "请先检查点 P7" in zh
        assert i18n.translate_message("something no catalogue knows") == "something no catalogue knows"
        # a value that is itself a sentence of the catalogue is translated too
        nested = ("removed by data snooping (|w| = 5.20 on its x coordinate > 3.29) and the pose solved "
                  "again without it; its residual is the prediction from the others")
        assert i18n.translate_message(nested).startswith("被数据探测剔除（x 坐标上 |w| = 5.20 > 3.29）")
    finally:
        i18n.set_language(None)
    assert i18n.translate_message(english) == english
    assert Note("poor_fit", english).to_dict()["message"] == english


def test_cli_lang_option_and_environment(capsys, monkeypatch):
    args = [str(TEXTBOOK / "gcps.csv"), "--camera", str(TEXTBOOK / "camera.json")]
    assert main(["--lang", "zh-Hans", "solve", *args]) == 0
    assert "外方位元素" in capsys.readouterr().out
    assert i18n.language() == ""  # main() leaves the language as it found it
    monkeypatch.setenv("RESECT_LANG", "zh_CN.UTF-8")
    assert main(["solve", *args]) == 0
    assert "外方位元素" in capsys.readouterr().out
    assert main(["solve", *args, "--format", "json"]) == 0
    out = capsys.readouterr().out
    assert "外方位" not in out and json.loads(out)["method"] == "collinearity"
    monkeypatch.setenv("RESECT_LANG", "C")
    assert main(["solve", *args]) == 0
    assert capsys.readouterr().out == (GOLDEN / "textbook.txt").read_text(encoding="utf-8")


def test_cli_error_line_translated_the_exception_english(tmp_path, capsys, monkeypatch):
    bad = tmp_path / "gcps.csv"
    bad.write_text("id,x,y,X,Y\n1,0,0,1,2\n", encoding="utf-8")
    args = ["solve", str(bad), "--camera", str(TEXTBOOK / "camera.json")]
    assert main(args) == 2
    english = capsys.readouterr().err
    assert english == f"resect: error: {bad}: missing column 'Z' (header: id, x, y, X, Y)\n"
    monkeypatch.setenv("RESECT_LANG", "zh_CN")
    assert main(args) == 2
    assert capsys.readouterr().err == f"resect: error: {bad}：缺少列 'Z'（表头：id, x, y, X, Y）\n"
    with pytest.raises(ResectError, match="missing column 'Z'"):  # the exception itself stays English
        read_csv(bad)


def test_geometry_warnings_translated_with_their_nested_phrase():
    import numpy as np
    from resect.core.geometry import _combination

    what = _combination(np.array([1.0, 0, 0, 0.9, 0, 0]))
    english = ("the normal matrix is nearly singular (scaled condition number 3e+07 > 1e+06): the control "
               f"hardly determines {what}; the pose may be far off although the residuals are small — add "
               "control spread in all directions and in depth")
    try:
        i18n.set_language("zh_CN")
        zh = i18n.translate_message(english)
    finally:
        i18n.set_language(None)
    assert what == "the combination of Xs and θx"
    assert "控制点几乎无法确定Xs 与 θx 的组合" in zh and "3e+07 > 1e+06" in zh
