"""The pair files (exchange, no Qt): .points, GCP CSV and gcp_list.txt written and read back,
and a .points file in another CRS than the control layer's put into the layer's CRS by QGIS."""

import math

import numpy as np
import pytest
from qgis.core import QgsCoordinateReferenceSystem, QgsFeature, QgsGeometry, QgsPointXY, QgsVectorLayer
from resect.core import ResectError, read_csv
from resect.core.odm import read_gcp_list
from resect.core.points_file import read_points
from resect.plugin import exchange
from resect.plugin.control_layer import ControlFeature, ControlSource, crs_wkt
from resect.plugin.pairs import CHECK, UNUSED, Pair

FEATURES = [ControlFeature(10, "A", 1000.0, 2000.0, 5.0), ControlFeature(11, "B", 1500.0, 2600.0, 7.0)]


def _pairs():
    return [Pair(1, "A", 10.5, 20.25, 1000.0, 2000.0, 5.0, fid=10),
            Pair(2, "B", 30.0, 40.0, 1500.0, 2600.0, 7.0, role=CHECK, fid=11),
            Pair(3, "C", 50.0, 60.0, 1.0, 2.0, math.nan, role=UNUSED)]


def _keys(start):
    counter = iter(range(start, start + 1000))
    return lambda: next(counter)


def test_points_file_round_trip(tmp_path):
    path = tmp_path / "image.points"
    residuals = {1: (0.5, -0.25, 0.56)}
    assert exchange.export_points(path, _pairs(), residuals.get) == 3
    pf = read_points(path)
    np.testing.assert_array_equal(pf.pixel, [(10.5, 20.25), (30.0, 40.0), (50.0, 60.0)])
    assert pf.enabled.tolist() == [True, False, False]  # only control points are enabled
    np.testing.assert_array_equal(pf.residuals[:, :2], [(0.5, -0.25), (0.0, 0.0), (0.0, 0.0)])
    pairs, unmatched = exchange.import_points(path, FEATURES, _keys(5))
    assert [(p.key, p.pid, p.fid, p.Z) for p in pairs[:2]] == [(5, "A", 10, 5.0), (6, "B", 11, 7.0)]
    assert unmatched == 1 and pairs[2].pid == "gcp3" and not pairs[2].complete


def test_points_import_asks_for_the_crs_only_when_the_file_names_one(tmp_path):
    path = tmp_path / "image.points"
    calls = []

    def shift(wkt, xy):  # a stand-in for the transformation into the control's CRS
        calls.append(wkt)
        return xy + [500.0, 600.0]

    exchange.export_points(path, _pairs()[:1], lambda key: None, crs_wkt="")
    assert exchange.import_points(path, FEATURES, _keys(1), shift)[0][0].pid == "A" and calls == []
    exchange.export_points(path, _pairs()[:1], lambda key: None, crs_wkt='LOCAL_CS["here"]')
    pairs, _ = exchange.import_points(path, FEATURES, _keys(1), shift)
    assert calls == ['LOCAL_CS["here"]'] and pairs[0].pid == "B"  # matched in the control's coordinates


def test_unreadable_points_file_consumes_no_key(tmp_path):
    path = tmp_path / "bad.points"
    path.write_text("not a header\n", encoding="utf-8")
    keys = []
    with pytest.raises(ResectError, match="Georeferencer header"):
        exchange.import_points(path, FEATURES, lambda: keys.append(1) or 1)
    assert keys == []


def test_gcp_csv_round_trip_and_the_camera_only_for_photo_mm(tmp_path):
    path = tmp_path / "pairs.csv"
    assert exchange.export_gcp_csv(path, _pairs()) == 2  # the incomplete pair is left out
    back = read_csv(path)
    assert back.unit == "px" and list(back.ids) == ["A", "B"] and back.roles[1] == CHECK

    def no_camera():
        raise AssertionError("a pixel CSV needs no camera")

    pairs = exchange.import_gcp_csv(path, no_camera, {"A": FEATURES[0]}, _keys(1))
    assert [(p.pid, p.col, p.row, p.fid) for p in pairs] == [("A", 10.5, 20.25, 10), ("B", 30.0, 40.0, None)]


def test_gcp_list_needs_a_crs_and_the_image(tmp_path):
    path = tmp_path / "gcp_list.txt"
    with pytest.raises(ResectError, match="no CRS"):
        exchange.export_gcp_list(path, "/data/photo.jpg", _pairs(), None)
    with pytest.raises(ResectError, match="open the image first"):
        exchange.export_gcp_list(path, "", _pairs(), "EPSG:32650")
    assert not path.exists()
    assert exchange.export_gcp_list(path, "/data/photo.jpg", _pairs(), "EPSG:32650") == 2
    got = read_gcp_list(path)
    assert got.crs == "EPSG:32650" and list(got.images["photo.jpg"].ids) == ["A", "CHK-B"]


def test_the_gcp_list_crs_line_prefers_the_epsg_code():
    assert exchange.odm_crs_header("EPSG:32650", "PROJCRS[...]") == "EPSG:32650"
    assert exchange.odm_crs_header("ESRI:102100", "PROJCRS[...]") == "PROJCRS[...]"
    assert exchange.odm_crs_header("", "PROJCRS[...]") == "PROJCRS[...]"


def test_points_in_another_crs_go_to_the_control_layers(tmp_path, qgis_new_project):
    from pyproj import Transformer

    layer = QgsVectorLayer("Point?crs=EPSG:32632&field=name:string", "utm", "memory")
    utm = [("P1", 500000.0, 5000000.0), ("P2", 501000.0, 5001000.0)]
    feats = []
    for name, x, y in utm:
        f = QgsFeature(layer.fields())
        f.setAttributes([name])
        f.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(x, y)))
        feats.append(f)
    layer.dataProvider().addFeatures(feats)
    control = ControlSource(layer, "name")
    # the same points in geographic coordinates (lon, lat), as another project's file holds them
    to_lonlat = Transformer.from_crs("EPSG:32632", "EPSG:4326", always_xy=True)
    lonlat = [to_lonlat.transform(x, y) for _, x, y in utm]
    wkt = crs_wkt(QgsCoordinateReferenceSystem("EPSG:4326"))
    np.testing.assert_allclose(control.from_crs(wkt, np.array(lonlat)), [u[1:] for u in utm], atol=1e-4)
    assert control.from_crs(crs_wkt(layer.crs()), lonlat) is lonlat  # the same CRS: untouched
    assert control.from_crs("", lonlat) is lonlat  # no CRS in the file: untouched
    path = tmp_path / "geo.points"
    file_pairs = [Pair(k + 1, "?", 10.0 * k, 20.0 * k, lon, lat, 0.0) for k, (lon, lat) in enumerate(lonlat)]
    exchange.export_points(path, file_pairs[::-1], lambda key: None, crs_wkt=wkt)
    # matched to the layer's points within a millionth of its extent (1 mm) once in its CRS
    pairs, unmatched = exchange.import_points(path, control.features(), _keys(1), control.from_crs)
    assert unmatched == 0 and [p.pid for p in pairs] == ["P2", "P1"]
    assert [(p.X, p.Y) for p in pairs] == [u[1:] for u in utm[::-1]]  # the layer's coordinates
    without = exchange.import_points(path, control.features(), _keys(1))  # no transformation
    assert without[1] == 2
