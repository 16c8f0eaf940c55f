"""The core's errors and warnings in Chinese: each sentence found in the catalogue and its
values (point ids, file names, numbers) carried over unchanged; the objects stay English."""

import json
import re
import string
from pathlib import Path

import numpy as np
import pytest
from resect.core import ResectError, i18n
from resect.core.cli import main
from resect.core.crs import parse_crs
from resect.core.snooping import Snooping, blunder_note_text

ROOT = Path(__file__).resolve().parents[2]
TEXTBOOK = ROOT / "resources" / "examples" / "textbook"
PO = ROOT / "resources" / "i18n" / "core" / "resect_zh_CN.po"
_FIELD = re.compile(r"\{([^{}:!]*)(![rsa])?(:[^{}]*)?\}")




def test_every_template_round_trips_with_its_values(chinese, catalogue_compiler):
    """Each catalogue template formatted with distinct values comes back as its translation
    formatted with the same value texts (no value lost, swapped or left in English)."""
    checked = 0
    for msgid, msgstr in catalogue_compiler.parse_po(PO).items():
        parsed = [(f, spec, conv) for _, f, spec, conv in string.Formatter().parse(msgid) if f is not None]
        if not parsed or any(not f or f.isdigit() for f, _, _ in parsed):
            continue
        values, text = {}, {}
        for k, (name, spec, conv) in enumerate(parsed):
            if name not in values:
                values[name] = 1000.25 + k if spec else f"V{k}q"
                shown = repr(values[name]) if conv == "r" else values[name]
                text[name] = format(shown, spec or "")
        english = msgid.format(**values)
        protected = msgstr.replace("{{", "\0").replace("}}", "\1")  # literal braces
        expected = _FIELD.sub(lambda m, text=text: text[m.group(1)], protected)
        expected = expected.replace("\0", "{").replace("\1", "}")
        assert i18n.translate_message(english) == expected, msgid
        checked += 1
    assert checked > 100


def _solve_zh(tmp_path, capsys, monkeypatch, rows, *extra):
    csv = tmp_path / "gcps.csv"
    csv.write_text(rows, encoding="utf-8")
    args = ["solve", str(csv), "--camera", str(TEXTBOOK / "camera.json"), *extra]
    assert main(args) == 2
    english = capsys.readouterr().err
    monkeypatch.setenv("RESECT_LANG", "zh_CN")
    assert main(args) == 2
    chinese = capsys.readouterr().err
    monkeypatch.delenv("RESECT_LANG")
    return english, chinese


def _textbook_rows(change):
    lines = (TEXTBOOK / "gcps.csv").read_text(encoding="utf-8").splitlines()
    return "\n".join(change(lines)) + "\n"


def test_a_refused_implausible_point_in_chinese(tmp_path, capsys, monkeypatch):
    def far(lines):  # the last point's X a million kilometres off
        head = next(line for line in lines if line.startswith("id,")).split(",")
        cells = lines[-1].split(",")
        cells[head.index("X")] = "5e12"
        return lines[:-1] + [",".join(cells)]

    english, chinese = _solve_zh(tmp_path, capsys, monkeypatch, _textbook_rows(far))
    pid = _textbook_rows(far).splitlines()[-1].split(",")[0]
    assert english.startswith(f"resect: error: point {pid}: X = 5e+12 is too large to be a coordinate")
    assert chinese.startswith(f"resect: error: 点 {pid}：X = 5e+12 作为坐标过大（|X| > 1e+09）")
    assert "输入错误" in chinese and "too large" not in chinese


def test_a_crs_error_in_chinese(tmp_path, capsys, monkeypatch):
    english, chinese = _solve_zh(tmp_path, capsys, monkeypatch, _textbook_rows(lambda lines: lines),
                                 "--crs", "EPSG:999999")
    assert "crs: 'EPSG:999999' is not a valid CRS (" in english
    assert "crs：'EPSG:999999' 不是有效的坐标参考系（" in chinese
    with pytest.raises(ResectError, match="is not a valid CRS"):  # the exception stays English
        parse_crs("EPSG:999999")


def test_latitude_out_of_range_names_the_point_in_chinese(chinese):
    from resect.core.crs import check_ranges

    with pytest.raises(ResectError) as info:
        check_ranges(parse_crs("EPSG:4326"), np.array([[10.0, 95.5, 0.0], [10.0, 45.0, 0.0]]), ["A7", "B"])
    english = str(info.value)
    assert english.startswith("point A7: latitude Y = 95.5 is beyond ±90 degrees")
    zh = i18n.translate_message(english)
    assert zh.startswith("点 A7：纬度 Y = 95.5 超出 ±90 degree") and "为地理坐标参考系" in zh


@pytest.mark.parametrize("test,affected,removable", [("w", 0, True), ("tau", 1, True), ("w", 2, False),
                                                      ("tau", 0, False)])
def test_the_blunder_sentence_in_chinese(chinese, test, affected, removable):
    w = np.array([[0.5, -6.123], [1.0, 2.0], [0.3, 0.2]])
    w[1, 0] = 4.0 if affected >= 1 else 1.0
    w[2, 1] = -3.9 if affected >= 2 else 0.2
    point = np.max(np.abs(w), axis=1) if test == "tau" else None
    s = Snooping(("P1", "P2", "Q 3"), w, np.full((3, 2), 0.31), np.full((3, 2), 1.234), 3.29, 0.001, 0.0123,
                 test, 10, 4.13, point)
    english = blunder_note_text(s, removable, 0.005)
    zh = i18n.translate_message(english)
    assert english.startswith("suspected gross error") and zh.startswith("疑似粗差")
    assert "6.12" in zh and "3.29" in zh and "1.23 mm (247 px)" in zh and "y 坐标" in zh
    assert ("P2" in zh) == (affected >= 1) and ("P2, Q 3" in zh) == (affected == 2)
    assert ("少于 4 个" in zh) == (not removable)
    left = zh.replace("iterate", "").replace("snoop", "").replace("Baarda", "")
    assert not re.search(r"[a-z]{4}", left), zh


def test_metadata_errors_in_chinese_name_the_file(tmp_path, chinese):
    from resect.core.metadata.image import inspect
    from resect.core.metadata.orientation import from_report

    report = tmp_path / "IMG 7 report.json"
    report.write_text(json.dumps({"method": "collinearity", "camera": {}}), encoding="utf-8")
    with pytest.raises(ResectError) as info:
        from_report(str(report))
    english = str(info.value)
    assert english == f"{report}: missing field 'position'"
    assert i18n.translate_message(english) == f"{report}：缺少字段 'position'"
    missing = tmp_path / "no such" / "IMG_1.jpg"
    with pytest.raises(ResectError) as info:  # before GDAL is needed (the headless venv has none)
        inspect(str(missing))
    assert str(info.value) == f"{missing}: no such file"
    assert i18n.translate_message(str(info.value)) == f"{missing}：文件不存在"


def test_the_read_metadata_summary_labels_in_chinese(chinese):
    from resect.core.metadata.reader import to_text

    result = {"image": "a.jpg", "format": "JPEG", "resect": None, "copies": {}, "approximate": [],
              "problems": ["XMP sidecar a.jpg.xmp ignored: not a complete XMP packet (no x:xmpmeta or "
                           "rdf:RDF element)"]}
    text = to_text(result)
    assert text.splitlines() == ["a.jpg (JPEG)", "  没有 Resect 外方位元素",
                                 "  警告：已忽略 XMP sidecar a.jpg.xmp：不是完整的 XMP 包（没有 x:xmpmeta 或 "
                                 "rdf:RDF 元素）"]
    i18n.set_language(None)
    assert to_text(result).splitlines()[1] == "  no Resect exterior orientation"


def test_a_camera_json_error_in_chinese_names_the_file(tmp_path, capsys, monkeypatch):
    camera = tmp_path / "cam 1.json"
    camera.write_text(json.dumps({"focal_length": 35.0, "pixel_size": [0.006, -1], "width": 10,
                                  "height": 10}), encoding="utf-8")
    csv = tmp_path / "gcps.csv"
    csv.write_text((TEXTBOOK / "gcps.csv").read_text(encoding="utf-8"), encoding="utf-8")
    args = ["solve", str(csv), "--camera", str(camera)]
    assert main(args) == 2
    assert capsys.readouterr().err.startswith(
        f"resect: error: {camera}: pixel_size must be two positive numbers [px, py] in mm")
    monkeypatch.setenv("RESECT_LANG", "zh_CN")
    assert main(args) == 2
    zh = capsys.readouterr().err
    assert zh.startswith(f"resect: error: {camera}：pixel_size（像元尺寸）必须是两个正数 [px, py]，"
                         "单位 mm"), zh
    camera.write_text("[35.0]", encoding="utf-8")
    assert main(args) == 2
    assert capsys.readouterr().err.startswith(f"resect: error: {camera}：相机必须是一个 JSON 对象")
    camera.write_text('{"focal_length": 35.0, "distortion": {"k4": 1}}', encoding="utf-8")
    assert main(args) == 2
    assert capsys.readouterr().err.startswith(f"resect: error: {camera}：未知的畸变系数 'k4'")


def test_a_dem_error_in_chinese_names_the_file(chinese):
    from resect.core.dem import DEM

    with pytest.raises(ResectError) as info:
        DEM(np.full((3, 3), np.nan), (0.0, 1.0, 0.0, 3.0, 0.0, -1.0), source="dem 7.tif")
    assert str(info.value) == "dem 7.tif: the DEM holds no data"  # the exception stays English
    assert i18n.translate_message(str(info.value)) == "dem 7.tif：DEM 不含任何数据"
    with pytest.raises(ResectError) as info:
        DEM(np.zeros((3, 3)), (0.0, 1.0, 0.0, 3.0, 0.0, -1.0), sigma=-0.5, source="dem 7.tif")
    assert i18n.translate_message(str(info.value)) == "dem 7.tif：DEM 的精度必须是 ≥ 0 的数，实际为 -0.5"


def test_an_orthophoto_error_in_chinese_names_the_image(chinese):
    from resect.core.metadata.image import gdal_messages
    from resect.core.ortho import _reading

    with pytest.raises(ResectError) as info:  # what the pixel reading refuses (no GDAL needed)
        with _reading(gdal_messages, "photo 3.jpg"):
            raise RuntimeError("libjpeg: Premature end of JPEG file")
    english = str(info.value)
    assert english == ("photo 3.jpg: the image does not decode completely (libjpeg: Premature end of JPEG "
                       "file): truncated or damaged")
    assert i18n.translate_message(english) == ("photo 3.jpg：影像无法完整解码（libjpeg: Premature end of "
                                               "JPEG file）：文件被截断或已损坏")


def test_the_export_summary_line_in_chinese(tmp_path, capsys, monkeypatch):
    report = tmp_path / "r.json"
    assert main(["solve", str(TEXTBOOK / "gcps.csv"), "--camera", str(TEXTBOOK / "camera.json"),
                 "--crs", "EPSG:32632", "--format", "json", "-o", str(report)]) == 0
    out = tmp_path / "geo 1.txt"
    args = ["export", str(report), "--to", "geotxt", "-o", str(out)]
    capsys.readouterr()
    assert main(args) == 0
    assert capsys.readouterr().out == f"wrote geotxt: {out} (1 image)\n"
    monkeypatch.setenv("RESECT_LANG", "zh_CN")
    assert main(args) == 0
    assert capsys.readouterr().out == f"已写入 geotxt：{out}（1 张影像）\n"


def _blundered_batch_csv(path, count=4):
    """``count`` images of 10 points in mm, image 0's point P03 off by 0.2 mm (40 px), image 3
    measured far too coarsely (a poor fit)."""
    from resect.core.synthetic import make_scene

    rng = np.random.default_rng(5)
    lines = ["image,id,x,y,X,Y,Z"]
    scenes = []
    for b in range(count):
        _, _, _, ground, noisy = make_scene(rng, "vertical", 10, noise=0.4 if b == 3 else 0.004)
        if b == 0:
            noisy[3] += [0.2, 0.0]
        scenes.append((noisy, ground))
        for j in range(10):
            cells = ",".join(map(repr, [*noisy[j].tolist(), *ground[j].tolist()]))
            lines.append(f"IMG {b}.jpg,P{j:02d},{cells}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return scenes


def test_a_solve_batch_error_in_chinese_names_the_image(tmp_path, capsys, monkeypatch):
    gcps = tmp_path / "batch 1.csv"
    _blundered_batch_csv(gcps, count=2)
    folder = tmp_path / "cams"
    folder.mkdir()
    args = ["solve-batch", str(gcps), "--cameras", str(folder), "-o", str(tmp_path / "r.csv")]
    assert main(args) == 2
    assert capsys.readouterr().err == ("resect: error: image IMG 0.jpg: no camera (not in --cameras, and no "
                                       "--camera or --focal-length)\n")
    monkeypatch.setenv("RESECT_LANG", "zh_CN")
    assert main(args) == 2
    assert capsys.readouterr().err == ("resect: error: 影像 IMG 0.jpg：没有相机（不在 --cameras 中，也没有 "
                                       "--camera 或 --focal-length）\n")
    missing = tmp_path / "nowhere"
    assert main(["solve-batch", str(gcps), "--cameras", str(missing), "-o", str(tmp_path / "r.csv")]) == 2
    assert capsys.readouterr().err == f"resect: error: --cameras：{missing}：没有这个文件夹或文件\n"
    with pytest.raises(ResectError) as info:  # the API's errors: English objects, Chinese when read
        from resect.core import Camera, solve_batch
        solve_batch(np.zeros((2, 4, 2)), np.zeros((2, 4, 3)), Camera(focal_length=100.0), engine="fast")
    assert str(info.value) == "solve_batch: unknown engine 'fast' (use auto, numpy or numba)"
    i18n.set_language("zh_CN")
    try:
        assert i18n.translate_message(str(info.value)) == ("solve_batch：未知的计算引擎 'fast'（请使用 auto、"
                                                           "numpy 或 numba）")
    finally:
        i18n.set_language(None)


def test_a_batch_warning_in_chinese_names_the_point(tmp_path, capsys, monkeypatch, chinese):
    from resect.core import Camera, ControlPoints, solve, solve_batch

    gcps = tmp_path / "batch 2.csv"
    scenes = _blundered_batch_csv(gcps)
    camera = Camera(focal_length=100.0)
    ids = [f"P{j:02d}" for j in range(10)]
    res = solve_batch(np.array([s[0] for s in scenes]), np.array([s[1] for s in scenes]), camera,
                      engine="numpy")
    batch = [n for n in res.notes(0, ids) if n.code == "blunder"]
    single = [n for n in solve(ControlPoints(ids, *scenes[0]), camera).warnings if n.code == "blunder"]
    assert [n.message for n in batch] == [n.message for n in single] and batch[0].point == "P03"
    zh = i18n.translate_message(batch[0].message)
    assert zh.startswith("疑似粗差：其两坐标的标准化残差为 τ = "), zh
    assert zh == i18n.translate_message(single[0].message)
    poor = [n for n in res.notes(3, ids) if n.code == "poor_fit"]  # a sentence naming its point
    assert len(poor) == 1 and poor[0].point in ids
    assert poor[0].message == next(n.message for n in solve(ControlPoints(ids, *scenes[3]), camera).warnings
                                   if n.code == "poor_fit")
    zh = i18n.translate_message(poor[0].message)
    assert zh.startswith("σ0 = ") and f"位姿可疑；请先检查点 {poor[0].point}，" in zh, zh
    # the command line's summary of the warnings, in Chinese
    i18n.set_language(None)
    monkeypatch.setenv("RESECT_LANG", "zh_CN")
    assert main(["solve-batch", str(gcps), "--focal-length", "100", "-o", str(tmp_path / "r.csv"),
                 "--engine", "numpy"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[-2:] == ["resect: 4 张影像中已解算 4 张",
                        "resect: 有警告的影像 — blunder: 1, poor_fit: 1"], err


def test_the_export_label_note_in_chinese(tmp_path, capsys, monkeypatch):
    report = tmp_path / "pose_9.json"
    assert main(["solve", str(TEXTBOOK / "gcps.csv"), "--camera", str(TEXTBOOK / "camera.json"),
                 "--crs", "EPSG:32632", "--format", "json", "-o", str(report)]) == 0
    args = ["export", str(report), "--to", "geotxt", "-o", str(tmp_path / "geo.txt")]
    capsys.readouterr()
    assert main(args) == 0
    english = capsys.readouterr().err
    assert english == ("resect: note: image names taken from the report file names, the reports having no "
                       "'image' key: pose_9 (from pose_9.json); the export names the images so — check that "
                       "they are the images' file names, or give the reports an 'image'\n"), english
    monkeypatch.setenv("RESECT_LANG", "zh_CN")
    assert main(args) == 0
    assert capsys.readouterr().err == ("resect: note: 影像名取自报告文件名，因为报告中没有 'image' 键："
                                       "pose_9 (from pose_9.json)；导出文件按此命名影像 — 请检查它们"
                                       "是否为影像的文件名，或在报告中给出 'image'\n")
    spaced = tmp_path / "pose 9.json"  # a label geo.txt cannot hold: refused, naming it
    spaced.write_text(report.read_text(encoding="utf-8"), encoding="utf-8")
    assert main(["export", str(spaced), "--to", "geotxt", "-o", str(tmp_path / "geo.txt")]) == 2
    assert capsys.readouterr().err == ("resect: error: export geotxt：影像名 'pose 9' 含有空格（geo.txt "
                                       "以空格分隔）\n")


def test_a_dem_note_in_chinese_with_its_height_system(chinese):
    from resect.core.terrain import _heights_of

    english = ("dem 7.tif: the DEM's CRS (EPSG:32632) is 2-D; its heights are taken to be in the "
               f"control's height system ({_heights_of(parse_crs('EPSG:4979'))})")
    assert english.endswith("(ellipsoidal heights)")
    assert i18n.translate_message(english) == ("dem 7.tif：DEM 的坐标参考系（EPSG:32632）是二维的；"
                                               "其高程被视为采用控制点的高程系统（椭球高）")


def test_an_odm_image_failure_and_the_dem_crs_notes_in_chinese(chinese):
    failed = ("image bad.jpg: control points: 2 usable point(s), at least 3 are needed (2 given, the others "
              "unused or check points)")
    assert i18n.translate_message(failed) == ("影像 bad.jpg：控制点：2 个可用点，至少需要 3 个（共给出 2 个，"
                                              "其余为不用的点或检查点）")
    assert i18n.translate_message("dem 7.tif: the DEM has no CRS; taken to be the control's, EPSG:32632") == (
        "dem 7.tif：DEM 没有坐标参考系；视为与控制点相同，即 EPSG:32632")
