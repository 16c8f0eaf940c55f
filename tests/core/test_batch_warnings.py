"""solve_batch's per-image warnings: what the single solve says about each image, named alike.

The batch's blunder test is the single solve's τ-test per point, vectorised over the images
(core/batch/warnings.py); these tests hold both engines to the single solve's verdict and its
words, image by image, and the command line's CSV and JSON to what they carry.
"""

import csv
import json

import numpy as np
import pytest
from resect.core import Camera, ControlPoints, solve, solve_batch
from resect.core.batch.warnings import CODES
from resect.core.errors import ResectError
from resect.core.rotation import matrix_from_angles
from resect.core.synthetic import make_scene

KINDS = ("vertical", "oblique", "terrestrial")
PX = 0.005  # mm
CAMERA = Camera(focal_length=100.0, pixel_size=(PX, PX), width=16000, height=16000)
COMPARED = set(CODES) - {"grid_approximation", "outlier"}  # the codes the batch finds itself


def _engine(name):
    """numpy always; numba where it is installed (the optional ``fast`` extra)."""
    if name == "numba":
        pytest.importorskip("numba")
    return name


def _blunder_batch(seed=5, count=30, n=10, every=2, pixels=40.0, noise=0.004):
    """Images of ``n`` points, 1 px-ish noise; every ``every``-th one has a ``pixels`` blunder
    on one point (a random direction).  Returns xy, ground, {image: blundered column}."""
    rng = np.random.default_rng(seed)
    xy, gr = [], []
    for k in range(count):
        _, _, _, g, noisy = make_scene(rng, KINDS[k % 3], n, noise=noise)
        xy.append(noisy)
        gr.append(g)
    xy, gr = np.array(xy), np.array(gr)
    blundered = {}
    for b in range(0, count, every):
        j = int(rng.integers(n))
        a = rng.uniform(0, 2 * np.pi)
        xy[b, j] += pixels * PX * np.array([np.cos(a), np.sin(a)])
        blundered[b] = j
    return xy, gr, blundered


def _ids(n):
    return [f"P{k:02d}" for k in range(n)]


def _single(xy, ground, camera=CAMERA, **kw):
    pts = ControlPoints(_ids(len(xy)), xy, ground)
    try:
        return solve(pts, camera, **kw)
    except ResectError:
        return None


def _codes(notes):
    return sorted({n.code for n in notes} & COMPARED)


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_a_40_pixel_blunder_is_named_as_the_single_solve_names_it(engine):
    """One 40 px blunder among 10 points: the batch names the point the single solve names,
    in the single solve's words; the clean images get no blunder warning."""
    xy, gr, blundered = _blunder_batch()
    res = solve_batch(xy, gr, CAMERA, engine=_engine(engine))
    ids = _ids(xy.shape[1])
    assert res.ok.all()
    for b in range(len(xy)):
        single = _single(xy[b], gr[b])
        s_blunder = [n for n in single.warnings if n.code == "blunder"]
        b_blunder = [n for n in res.notes(b, ids) if n.code == "blunder"]
        if b in blundered:
            assert [n.point for n in s_blunder] == [ids[blundered[b]]], b  # the scene is what it says
            assert res.suspect[b] == blundered[b]
            assert "blunder" in res.warning_codes[b].split(";")
        else:
            assert not s_blunder and not b_blunder and res.suspect[b] == -1, b
        assert [(n.point, n.message) for n in b_blunder] == [(n.point, n.message) for n in s_blunder]
        assert _codes(res.notes(b, ids)) == _codes(single.warnings), b
    # the compiled engine screens the clean images in its kernel (their τ-test skipped), never a blundered one
    screened = res.checks.screened.astype(bool)
    assert not screened[list(blundered)].any()
    assert screened.sum() == (len(xy) - len(blundered) if engine == "numba" else 0)


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_the_verdict_equals_the_single_solve_on_clean_and_noisy_images(engine):
    """Every image of every geometry, 5 to 20 points, clean or with a blunder of 8 to 60 px: the
    same suspect (or none) as the single solve — the τ-test's false alarms included."""
    rng = np.random.default_rng(11)
    for n in (5, 8, 20):
        xy, gr = [], []
        for k in range(45):
            _, _, _, g, noisy = make_scene(rng, KINDS[k % 3], n, noise=0.004)
            if k % 3 == 0:
                noisy[int(rng.integers(n))] += rng.uniform(8, 60) * PX * np.array([0.8, -0.6])
            xy.append(noisy)
            gr.append(g)
        xy, gr = np.array(xy), np.array(gr)
        res = solve_batch(xy, gr, CAMERA, engine=_engine(engine))
        flagged = 0
        for b in range(len(xy)):
            single = _single(xy[b], gr[b])
            if single is None:
                assert not res.ok[b]
                continue
            suspect = next((w.point for w in single.warnings if w.code == "blunder"), None)
            mine = None if res.suspect[b] < 0 else _ids(n)[res.suspect[b]]
            assert mine == suspect, (n, b)
            flagged += suspect is not None
        # the blundered thirds are found (not a test that never fires); with 5 points (r = 4)
        # τ ≤ √r = 2 against a critical value of 1.999, so the single solve itself flags only
        # the blunders that take nearly all of vᵀPv (5 of these 15)
        assert flagged >= (4 if n == 5 else 15), (n, flagged)


def test_no_test_below_redundancy_three():
    """4 points (r = 2): no τ-test, so no blunder warning however large the error — as the
    single solve, which says the same."""
    xy, gr, _ = _blunder_batch(count=6, n=4, every=1, pixels=60.0)
    res = solve_batch(xy, gr, CAMERA, engine="numpy")
    assert np.all(res.suspect == -1)
    for b in range(len(xy)):
        single = _single(xy[b], gr[b])
        if single is not None:
            assert not [n for n in single.warnings if n.code == "blunder"]


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_ambiguous_images_as_the_single_solve_finds_them(engine):
    """Narrow-angle 4-point images with coarse measurements: some have another minimum within the
    ambiguity ratio (the engines' P3P check counts them); exactly those are ``ambiguous``, with
    the single solve's sentence.  3 points: always ambiguous (no redundancy)."""
    rng = np.random.default_rng(2)
    xy, gr = [], []
    for k in range(300):
        _, _, _, g, noisy = make_scene(rng, KINDS[k % 3], 4, noise=0.2, half_frame=5.0)
        xy.append(noisy)
        gr.append(g)
    xy, gr = np.array(xy), np.array(gr)
    res = solve_batch(xy, gr, CAMERA, engine=_engine(engine))
    found = 0
    for b in range(len(xy)):
        single = _single(xy[b], gr[b])
        if single is None:
            continue
        s = [n.message for n in single.warnings if n.code == "ambiguous"]
        assert [n.message for n in res.notes(b) if n.code == "ambiguous"] == s, b
        found += bool(s)
    assert found >= 5
    three = solve_batch(xy[:4, :3], gr[:4, :3], CAMERA, engine=_engine(engine))
    for b in np.flatnonzero(three.ok):
        assert three.warning_codes[b] == "ambiguous"
        single = _single(xy[b, :3], gr[b, :3])
        assert [n.message for n in three.notes(b)] == [n.message for n in single.warnings
                                                       if n.code == "ambiguous"]


def _posed_scene(rng, R, n=8, f=100.0, dist=1500.0, noise=0.003):
    C = np.array([0.0, 0.0, 0.0])
    xy = rng.uniform(-40, 40, (n, 2))
    v = np.hstack([xy, np.full((n, 1), -f)])
    ground = C + (v @ R.T) * (dist * rng.uniform(0.8, 1.2, n) / f)[:, None]
    return xy + rng.normal(0, noise, xy.shape), ground


def test_gimbal_lock_and_poor_fit_as_the_single_solve_says_them():
    rng = np.random.default_rng(4)
    xy, gr = [], []
    for omega in (89.97, -89.96, 30.0):  # pok's ω at ±90°: φ and κ trade off
        a, b = _posed_scene(rng, matrix_from_angles(np.radians([12.0, omega, 40.0]), "pok"))
        xy.append(a)
        gr.append(b)
    R_opk = matrix_from_angles(np.radians([10.0, 89.95, -20.0]), "opk")
    for noise in (0.003, 0.4):  # opk's φ at 90°; then measurements far too coarse: a poor fit
        a, b = _posed_scene(rng, R_opk if noise < 0.1 else np.eye(3), noise=noise)
        xy.append(a)
        gr.append(b)
    xy, gr = np.array(xy), np.array(gr)
    res = solve_batch(xy, gr, CAMERA, engine="numpy")
    ids = _ids(8)
    expected = ["gimbal_lock", "gimbal_lock", "", "gimbal_lock", "poor_fit"]
    assert [c for c in res.warning_codes.tolist()] == expected
    for b in range(len(xy)):
        single = _single(xy[b], gr[b])
        mine = [(n.code, n.message, n.point) for n in res.notes(b, ids)]
        theirs = [(n.code, n.message, n.point) for n in single.warnings if n.code in COMPARED]
        assert sorted(mine) == sorted(theirs), b


def test_failed_images_carry_no_warning_and_masked_points_are_never_suspects():
    xy, gr, _ = _blunder_batch(count=8)
    mask = np.ones(xy.shape[:2], dtype=bool)
    mask[1, 2:] = False  # 2 points: too few
    res = solve_batch(xy, gr, CAMERA, mask=mask, engine="numpy")
    assert res.status[1] == "too_few_points" and res.warning_codes[1] == "" and res.notes(1) == ()
    # a masked-out point is never the suspect: its column is outside the used ones
    b = 0
    single = _single(xy[b], gr[b])
    suspect = next(n.point for n in single.warnings if n.code == "blunder")
    mask2 = np.ones(xy.shape[:2], dtype=bool)
    mask2[b, _ids(10).index(suspect)] = False
    again = solve_batch(xy, gr, CAMERA, mask=mask2, engine="numpy")
    assert again.suspect[b] != _ids(10).index(suspect)


# ----------------------------------------------------------------------------- command line
def _write_csv(path, xy, gr, names, pixels=True):
    lines = ["image,id,col,row,X,Y,Z" if pixels else "image,id,x,y,X,Y,Z"]
    for b, name in enumerate(names):
        a = np.column_stack([xy[b][:, 0] / PX + 8000, 8000 - xy[b][:, 1] / PX]) if pixels else xy[b]
        for j, pid in enumerate(_ids(len(xy[b]))):
            # Python floats: numpy 2 writes np.float64(…) for the repr of its own
            cells = ",".join(map(repr, [*a[j].tolist(), *gr[b][j].tolist()]))
            lines.append(f"{name},{pid},{cells}")
    path.write_text("\n".join(lines) + "\n")


def test_cli_csv_and_json_carry_the_warnings(tmp_path, capsys):
    from resect.core.cli import main

    xy, gr, blundered = _blunder_batch(count=6)
    names = [f"IMG_{b}.jpg" for b in range(6)]
    _write_csv(tmp_path / "g.csv", xy, gr, names)
    (tmp_path / "cam.json").write_text(json.dumps(CAMERA.to_dict()))
    assert main(["solve-batch", str(tmp_path / "g.csv"), "--camera", str(tmp_path / "cam.json"), "-o",
                 str(tmp_path / "r.csv"), "--engine", "numpy"]) == 0
    err = capsys.readouterr().err
    assert f"images with warnings — blunder: {len(blundered)}" in err
    with (tmp_path / "r.csv").open(newline="") as fh:
        reader = csv.DictReader(fh)
        assert reader.fieldnames[8:11] == ["phi_deg", "omega_deg", "kappa_deg"]
        assert reader.fieldnames[-2:] == ["warnings", "suspect"]
        rows = list(reader)
    for b, row in enumerate(rows):
        if b in blundered:
            assert row["warnings"] == "blunder" and row["suspect"] == _ids(10)[blundered[b]]
        else:
            assert row["warnings"] == "" and row["suspect"] == ""
    assert main(["solve-batch", str(tmp_path / "g.csv"), "--camera", str(tmp_path / "cam.json"), "-o",
                 str(tmp_path / "r.json"), "--angles", "opk", "--angle-unit", "gon",
                 "--engine", "numpy"]) == 0
    items = json.loads((tmp_path / "r.json").read_text())
    for b, item in enumerate(items):
        single = _single(xy[b], gr[b])
        # the batch read pixels: the blunder message quotes the single solve's pixels too
        expected = [n.to_dict() for n in single.warnings if n.code in COMPARED]
        assert item["warnings"] == expected
        assert item["angles"]["convention"] == "opk" and item["angles"]["unit"] == "gon"


def test_cli_output_name_and_format(tmp_path, capsys):
    from resect.core.cli import main

    xy, gr, _ = _blunder_batch(count=2)
    _write_csv(tmp_path / "g.csv", xy, gr, ["a", "b"])
    args = ["solve-batch", str(tmp_path / "g.csv"), "--focal-length", "100", "--pixel-size", str(PX),
            "--image-size", "16000", "16000", "--engine", "numpy"]
    for name in ("b.txt", "results"):
        assert main(args + ["-o", str(tmp_path / name)]) == 2
        err = capsys.readouterr().err
        assert "name it .csv or .json, or give --format csv|json" in err and "\n" not in err.strip()
        assert str(tmp_path / name) in err
        assert not (tmp_path / name).exists()
    assert main(args + ["-o", str(tmp_path / "b.txt"), "--format", "json"]) == 0
    assert json.loads((tmp_path / "b.txt").read_text())[0]["image"] == "a"
    assert main(args + ["-o", str(tmp_path / "B.CSV")]) == 0
    assert (tmp_path / "B.CSV").read_text().startswith("image,status,message,")


def _cli_single(tmp_path, name, xy, ground, *options, unit="mm"):
    """`resect solve` on one image's points (written as a GCP CSV) → its JSON report."""
    from resect.core.cli import main
    from resect.core.control import write_csv

    path, out = tmp_path / f"{name}.gcps.csv", tmp_path / f"{name}.report.json"
    write_csv(ControlPoints(_ids(len(xy)), xy, ground, unit=unit), path)
    assert main(["solve", str(path), *options, "--format", "json", "-o", str(out)]) == 0
    return json.loads(out.read_text(encoding="utf-8"))


def _assert_same_report(item, single, scale):
    """A solve-batch JSON object against `resect solve`'s report of the same image."""
    assert item["status"] == "converged"
    assert np.abs(np.subtract(item["position"], single["position"])).max() <= 1e-9 * scale
    assert np.abs(np.subtract(item["rotation_matrix"], single["rotation_matrix"])).max() <= 1e-9
    assert np.allclose(item["position_std"], single["position_std"], rtol=1e-7, atol=0)
    assert item["angles"].keys() == single["angles"].keys()
    assert {k: v for k, v in item["angles"].items() if isinstance(v, str)} == \
        {k: v for k, v in single["angles"].items() if isinstance(v, str)}
    for key in ("angles", "angles_std"):
        for name, value in single[key].items():
            if not isinstance(value, str):
                assert np.isclose(item[key][name], value, rtol=1e-7, atol=1e-10), (key, name)
    assert np.isclose(item["sigma0"], single["sigma0"], rtol=1e-9)


@pytest.mark.parametrize("conv, unit", [("pok", "deg"), ("opk", "gon"), ("pok", "rad")])
def test_cli_angles_and_angle_unit_as_solve(tmp_path, conv, unit, capsys):
    """--angles/--angle-unit mean what they mean to solve: the same numbers in the JSON, the CSV
    columns named in the convention's order with the unit."""
    from resect.core.cli import main

    xy, gr, _ = _blunder_batch(count=3, every=100)
    _write_csv(tmp_path / "g.csv", xy, gr, ["a", "b", "c"], pixels=False)
    opts = ["--focal-length", "100", "--angles", conv, "--angle-unit", unit]
    assert main(["solve-batch", str(tmp_path / "g.csv"), *opts, "-o", str(tmp_path / "r.json")]) == 0
    assert main(["solve-batch", str(tmp_path / "g.csv"), *opts, "-o", str(tmp_path / "r.csv")]) == 0
    items = json.loads((tmp_path / "r.json").read_text())
    with (tmp_path / "r.csv").open(newline="") as fh:
        reader = csv.DictReader(fh)
        order = ("phi", "omega", "kappa") if conv == "pok" else ("omega", "phi", "kappa")
        assert reader.fieldnames[8:11] == [f"{a}_{unit}" for a in order]
        assert reader.fieldnames[14:17] == [f"s_{a}_{unit}" for a in order]
        rows = list(reader)
    for b, (item, row) in enumerate(zip(items, rows)):
        single = _cli_single(tmp_path, f"i{b}", xy[b], gr[b], *opts)
        _assert_same_report(item, single, np.linalg.norm(np.subtract(single["position"], gr[b].mean(0))))
        assert single["angles"]["convention"] == conv and single["angles"]["unit"] == unit
        for a in order:
            assert float(row[f"{a}_{unit}"]) == item["angles"][a]
            assert float(row[f"s_{a}_{unit}"]) == item["angles_std"][a]


def _crs_block(count=3, n=10, seed=6):
    """Images over Bavaria, each with its own control (10 km apart): ground in UTM 32N and in
    geographic 3D coordinates, image mm from the exact projection plus noise."""
    from pyproj import Transformer
    from resect.core import collinearity
    from resect.core.geodesy import Ellipsoid, ecef_to_geodetic, enu_matrix, geodetic_to_ecef

    wgs84 = Ellipsoid(6378137.0, 1 / 298.257223563)
    to_utm = Transformer.from_crs("EPSG:4978", "EPSG:32632", always_xy=True)
    rng = np.random.default_rng(seed)
    xy, utm, geo = [], [], []
    for k in range(count):
        lon0, lat0 = 11.0 + 0.13 * k, 48.0 + 0.09 * k
        E0, origin = enu_matrix(lon0, lat0), geodetic_to_ecef(lon0, lat0, 0.0, wgs84)
        flat = origin + np.c_[rng.uniform(-4000, 4000, (n, 2)), np.zeros(n)] @ E0
        lon, lat, _ = ecef_to_geodetic(flat, wgs84)
        g = np.c_[lon, lat, rng.uniform(350, 450, n)]
        P = geodetic_to_ecef(*g.T, wgs84)
        C = geodetic_to_ecef(lon0 + 0.002, lat0 - 0.001, 3400.0, wgs84)
        R_enu = matrix_from_angles(np.radians([1.0, -2.0, 30.0 * k]), "opk")
        R = enu_matrix(lon0 + 0.002, lat0 - 0.001).T @ R_enu
        photo, _ = collinearity.project(R, C, P, 100.0)
        xy.append(photo + rng.normal(0, 0.002, photo.shape))
        geo.append(g)
        utm.append(np.stack(to_utm.transform(*P.T), -1))
    return np.array(xy), np.array(utm), np.array(geo)


@pytest.mark.usefixtures("no_network")
@pytest.mark.parametrize("crs, frame", [("EPSG:32632", None), ("EPSG:32632", "grid"), ("EPSG:4979", "local")])
def test_cli_crs_and_frame_as_solve(tmp_path, crs, frame, capsys):
    """--crs/--frame: every image solved in the frame solve gives it and reported in the CRS of
    the input — the same position (1e-9 of the distance), attitude, σ and grid warning as
    `resect solve --crs` on that image alone."""
    from resect.core.cli import main

    xy, utm, geo = _crs_block()
    ground = geo if crs == "EPSG:4979" else utm
    names = [f"IMG_{b}" for b in range(len(xy))]
    _write_csv(tmp_path / "g.csv", xy, ground, names, pixels=False)
    opts = ["--focal-length", "100", "--crs", crs, *(["--frame", frame] if frame else [])]
    assert main(["solve-batch", str(tmp_path / "g.csv"), *opts, "-o", str(tmp_path / "r.json")]) == 0
    assert main(["solve-batch", str(tmp_path / "g.csv"), *opts, "-o", str(tmp_path / "r.csv")]) == 0
    items = json.loads((tmp_path / "r.json").read_text())
    with (tmp_path / "r.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    grid_warned = 0
    for b, (item, row) in enumerate(zip(items, rows)):
        single = _cli_single(tmp_path, names[b], xy[b], ground[b], *opts)
        assert item["frame"] == single["frame"] == (frame or "local")
        assert item["crs"]["name"] == single["crs"]["name"]
        centre = np.array(item["position"])
        if crs == "EPSG:4979":  # degrees: the distance in metres through the ellipsoid's radius
            scale = 3000.0 / 111e3
        else:
            scale = np.linalg.norm(centre - ground[b].mean(0))
        _assert_same_report(item, single, scale)
        assert np.abs(centre - [float(row[k]) for k in "XYZ"]).max() <= 1e-12 * np.abs(centre).max()
        compared = COMPARED | {"grid_approximation"}
        assert item["warnings"] == [w for w in single["warnings"] if w["code"] in compared]
        codes = [w["code"] for w in item["warnings"]]
        assert row["warnings"] == ";".join(codes)
        grid_warned += "grid_approximation" in codes
        if frame != "grid":
            enu, theirs = item["attitude"]["enu"], single["attitude"]["enu"]
            assert np.abs(np.subtract(enu["rotation_matrix"], theirs["rotation_matrix"])).max() <= 1e-9
    assert grid_warned == (len(items) if frame == "grid" else 0)


def test_cli_robust_solves_the_flagged_images_as_solve_robust(tmp_path, capsys):
    """--robust: the images with a blunder (and any beyond RANSAC's threshold) get `resect solve
    --robust`'s answer, seed for seed — the blunder left out and named as its outlier; the clean
    images keep the batch's pose, which is solve's."""
    from resect.core.cli import main

    xy, gr, blundered = _blunder_batch(count=6, every=3)
    names = [f"IMG_{b}.jpg" for b in range(6)]
    _write_csv(tmp_path / "g.csv", xy, gr, names)
    (tmp_path / "cam.json").write_text(json.dumps(CAMERA.to_dict()))
    cam = ["--camera", str(tmp_path / "cam.json")]
    base = ["solve-batch", str(tmp_path / "g.csv"), *cam, "--engine", "numpy"]
    assert main(base + ["-o", str(tmp_path / "plain.json")]) == 0
    assert main(base + ["-o", str(tmp_path / "r.json"), "--robust", "--seed", "3"]) == 0
    assert "2 image(s) solved again robustly" in capsys.readouterr().err
    plain = json.loads((tmp_path / "plain.json").read_text())
    items = json.loads((tmp_path / "r.json").read_text())
    ids = _ids(10)
    for b, item in enumerate(items):
        pixels = np.column_stack([xy[b][:, 0] / PX + 8000, 8000 - xy[b][:, 1] / PX])
        robust = ["--robust", "--seed", "3"] if b in blundered else []
        single = _cli_single(tmp_path, names[b], pixels, gr[b], *cam, *robust, unit="px")
        _assert_same_report(item, single, np.linalg.norm(np.subtract(single["position"], gr[b].mean(0))))
        if b in blundered:
            assert item["n_used"] == single["n_used"] == 9 and item["sigma0"] < plain[b]["sigma0"] / 5
            assert [w["point"] for w in item["warnings"] if w["code"] == "outlier"] == [ids[blundered[b]]]
            assert item["warnings"] == single["warnings"]
        else:
            assert item["position"] == plain[b]["position"] and item["warnings"] == []
