"""Real solves of the textbook example written into its photo and read back.

The textbook photo (resources/examples/textbook/photo.png, 2300 × 2300 px) is copied to tmp;
its report comes from ``solve`` + ``report.to_dict`` (the JSON contract), once in the control's
own Cartesian frame and once moved into UTM zone 32N and solved in a local ENU frame, where
the Pix4D angles written into XMP are compared with the report's own yaw/pitch/roll
(rotation.yaw_pitch_roll; two independent implementations of one convention).
"""

import hashlib
import json
import shutil
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

try:
    import pyexiv2  # noqa: F401 - PNG XMP goes through exiv2
    from osgeo import gdal
except ImportError:  # the headless-core venv (make test-core) has no GDAL: metadata needs it
    if Path(sys.prefix).name != ".venv-core":
        raise
    pytest.skip("GDAL/pyexiv2 are not part of the headless core venv", allow_module_level=True)

from resect.core import solve
from resect.core.camera import Camera
from resect.core.control import read_csv
from resect.core.metadata import export, read_metadata, write_metadata
from resect.core.metadata.xmp import CAMERA_NS, parse
from resect.core.report import to_dict

gdal.UseExceptions()
EXAMPLE = Path(__file__).resolve().parents[2] / "resources" / "examples" / "textbook"


def pixels(path):
    return hashlib.sha256(gdal.Open(str(path)).ReadAsArray().tobytes()).hexdigest()


@pytest.fixture
def photo(tmp_path):
    dst = tmp_path / "photo.png"
    shutil.copy(EXAMPLE / "photo.png", dst)
    # statistics as QGIS saves them in the PAM sidecar (*.aux.xml is not in the repository)
    Path(str(dst) + ".aux.xml").write_text(
        '<PAMDataset>\n  <PAMRasterBand band="1">\n    <Metadata>\n'
        '      <MDI key="STATISTICS_MEAN">189.73630878438</MDI>\n    </Metadata>\n'
        '  </PAMRasterBand>\n</PAMDataset>\n')
    return dst


def _solve(crs=None):
    points = read_csv(EXAMPLE / "gcps.csv")
    camera = Camera.from_json(EXAMPLE / "photo.camera.json")
    if crs is not None:  # the same block, moved into UTM 32N near 45° N, 9° E
        points = replace(points, ground=points.ground + np.array([463000.0, 4972000.0, 0.0]))
    report = to_dict(solve(points, camera, crs=crs))
    return json.loads(json.dumps(report))  # exactly what a report JSON file holds


def _same(got, report):
    for key in ("position", "position_std", "rotation_matrix", "angles", "angles_std", "sigma0", "method",
                "n_points", "n_used", "converged", "covariance", "correlation", "parameters", "crs", "frame",
                "position_wgs84", "position_std_enu"):
        if report.get(key) is not None:
            assert got[key] == report[key], key
    assert got["camera"] == report["camera"]


def test_textbook_cartesian_round_trip(photo, tmp_path):
    report = _solve()
    assert report["frame"] == "cartesian"
    rep_path = tmp_path / "photo.png.json"
    rep_path.write_text(json.dumps(report))
    p0 = pixels(photo)
    summary = write_metadata(photo, rep_path)
    assert pixels(photo) == p0
    assert {w["part"] for w in summary["written"]} == {"gdal", "xmp"}
    got = read_metadata(photo)
    assert got["consistent"]
    _same(got["resect"], report)
    ds = gdal.Open(str(photo))  # the statistics QGIS had saved are still in the sidecar
    assert ds.GetRasterBand(1).GetMetadataItem("STATISTICS_MEAN") == "189.73630878438"
    # no CRS: no Camera: namespace
    assert CAMERA_NS not in parse(ds.GetMetadata("xml:XMP")[0])


def test_textbook_in_utm_pix4d_angles_match_the_reports_yaw_pitch_roll(photo, tmp_path):
    report = _solve(crs=32632)
    assert report["frame"] == "local" and report["crs"]["epsg"] == 32632
    write_metadata(photo, report)
    got = read_metadata(photo)
    _same(got["resect"], report)
    assert got["resect"]["attitude"]["enu"]["rotation_matrix"] == report["attitude"]["enu"]["rotation_matrix"]
    cam = parse(gdal.Open(str(photo)).GetMetadata("xml:XMP")[0])[CAMERA_NS]
    ypr = report["attitude"]["enu"]["yaw_pitch_roll"]
    for name in ("yaw", "pitch", "roll"):
        assert float(cam[name.capitalize()]) == pytest.approx(ypr[name], abs=1e-9)
        assert float(cam[f"IMU{name.capitalize()}Accuracy"]) == pytest.approx(ypr["std"][name], rel=1e-6)
    se, sn, su = report["position_std_enu"]
    assert float(cam["GPSXYAccuracy"]) == pytest.approx(np.sqrt((se ** 2 + sn ** 2) / 2))
    # and the block exports carry the same angles
    line = export([report], "geotxt").splitlines()[1].split()
    assert [float(v) for v in line[4:7]] == pytest.approx([ypr["yaw"], ypr["pitch"], ypr["roll"]], abs=1e-9)
