"""solve_batch: the single solve's answer for every image, failing images reported, chunking."""

import numpy as np
import pytest
from resect.core import solve
from resect.core.batch import STATUSES, solve_batch
from resect.core.batch.warnings import BIT
from resect.core.camera import Camera, Distortion
from resect.core.control import ControlPoints
from resect.core.errors import ResectError
from resect.core.synthetic import make_scene

KINDS = ("vertical", "oblique", "terrestrial")
CODES = {"degenerate": "degenerate", "not_converged": "not_converged", "behind_camera": "behind_camera",
         "no_solution": "no_solution"}


def _scenes(seed, count, n, noise=0.005):
    rng = np.random.default_rng(seed)
    xy, gr = [], []
    for k in range(count):
        _, _, _, g, noisy = make_scene(rng, KINDS[k % 3], n, noise=noise)
        xy.append(noisy)
        gr.append(g)
    return np.array(xy), np.array(gr)


def _single(xy, ground, used, camera, unit="mm"):
    """solve() on one image's used points; (result, None) or (None, status code)."""
    keep = used & np.all(np.isfinite(xy), 1) & np.all(np.isfinite(ground), 1)
    pts = ControlPoints(ids=[f"p{i}" for i in np.flatnonzero(keep)], image=xy[keep], ground=ground[keep],
                        unit=unit)
    try:
        return solve(pts, camera), None
    except ResectError as exc:
        if exc.code in CODES:
            return None, CODES[exc.code]
        assert "usable point" in str(exc), str(exc)
        return None, "too_few_points"


def _assert_same(batch, b, single, xy_ground_scale):
    assert batch.status[b] == "converged"
    assert np.abs(batch.position[b] - single.position).max() <= 1e-9 * xy_ground_scale
    assert np.abs(batch.rotation[b] - single.rotation).max() <= 1e-9
    assert abs(batch.sigma0[b] - single.sigma0) <= 1e-9 * single.sigma0
    cov = single.covariance
    assert np.abs(batch.covariance[b] - cov).max() <= 1e-9 * np.abs(cov).max()
    assert np.allclose(batch.position_std[b], single.position_std, rtol=1e-9, atol=0)
    assert np.allclose(batch.angles_std("opk", "deg")[b], single.angles_std("opk", "deg"), rtol=1e-7)


def _mixed_batch():
    """Scenes of every geometry with 4…12 points, masked points, and failing images."""
    xy, gr = _scenes(11, 36, 12)
    B, n = xy.shape[:2]
    mask = np.ones((B, n), dtype=bool)
    rng = np.random.default_rng(3)
    for b in range(B):  # 4 … 12 used points per image, the others masked or NaN
        drop = rng.choice(n, int(rng.integers(0, 9)), replace=False)
        mask[b, drop[: len(drop) // 2]] = False
        xy[b, drop[len(drop) // 2:]] = np.nan
    fails = {}
    mask[0, 2:] = False  # two points left
    fails[0] = "too_few_points"
    gr[1, :, :] = gr[1, 0] + np.outer(np.linspace(0, 1, n), [10.0, 5.0, 1.0])  # collinear ground
    fails[1] = "degenerate"
    xy[2, 3] = xy[2, 4]  # two image points coincide
    gr[2, 3] = gr[2, 4]
    fails[2] = "degenerate"
    return xy, gr, mask, fails


def _behind_camera_image(seed=0, n=8):
    """A point moved through the centre: the same ray, but behind the camera."""
    rng = np.random.default_rng(seed)
    R, C, xy, g, _ = make_scene(rng, "vertical", n)
    g = g.copy()
    g[0] = C - 0.5 * (g[0] - C)
    return xy, g


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_batch_equals_single_on_mixed_scenes(engine):
    xy, gr, mask, fails = _mixed_batch()
    cam = Camera(focal_length=100.0)
    res = solve_batch(xy, gr, cam, mask=mask, engine=_engine(engine))
    assert set(res.status) <= set(STATUSES)
    n_ok = 0
    for b in range(len(xy)):
        single, code = _single(xy[b], gr[b], mask[b], cam)
        if b in fails:
            assert code == fails[b] == res.status[b]
        if single is None:
            assert res.status[b] == code
            assert np.all(np.isnan(res.position[b])) and np.isnan(res.sigma0[b])
            continue
        scale = np.linalg.norm(single.position - np.nanmean(gr[b], 0))
        _assert_same(res, b, single, scale)
        n_ok += 1
        # residuals of every finite point, as the single solve reports them for its points
        keep = mask[b] & np.all(np.isfinite(xy[b]), 1)
        assert np.allclose(res.residuals[b][keep], single.residuals, atol=1e-9)
        assert np.all(np.isnan(res.residuals[b][~np.all(np.isfinite(xy[b]), 1)]))
    assert n_ok >= 30


def _engine(name):
    """numpy always; numba where it is installed (the optional ``fast`` extra)."""
    if name == "numba":
        pytest.importorskip("numba")
    return name


@pytest.mark.parametrize("engine", ["numpy", "numba"])
@pytest.mark.parametrize("n", [4, 6, 8, 20])
def test_batch_equals_single_every_geometry(n, engine):
    xy, gr = _scenes(100 + n, 12, n)
    cam = Camera(focal_length=100.0, principal_point=(0.02, -0.01),
                 distortion=Distortion(k1=1e-6, p1=2e-7))
    res = solve_batch(xy, gr, cam, engine=_engine(engine))
    for b in range(len(xy)):
        single, code = _single(xy[b], gr[b], np.ones(n, bool), cam)
        assert code is None, code
        _assert_same(res, b, single, np.linalg.norm(single.position - gr[b].mean(0)))


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_failing_image_does_not_spoil_others(engine):
    engine = _engine(engine)
    xy, gr = _scenes(21, 9, 8)
    bx, bg = _behind_camera_image()
    cam = Camera(focal_length=100.0)
    alone = solve_batch(xy, gr, cam, engine=engine)
    bad_xy = xy.copy()
    bad_gr = gr.copy()
    bad_xy[4], bad_gr[4] = bx, bg  # behind the camera
    bad_xy[6, :, :] = np.nan  # no usable point at all
    mixed = solve_batch(bad_xy, bad_gr, cam, engine=engine)
    single, code = _single(bx, bg, np.ones(8, bool), cam)
    assert code == "behind_camera" == mixed.status[4]
    assert mixed.status[6] == "too_few_points" and mixed.n_used[6] == 0
    others = [b for b in range(9) if b not in (4, 6)]
    assert np.all(mixed.ok[others])
    assert np.allclose(mixed.position[others], alone.position[others], rtol=1e-12, atol=0)
    cov_a, cov_b = mixed.covariance[others], alone.covariance[others]
    assert np.abs(cov_a - cov_b).max() <= 1e-10 * np.abs(cov_b).max()


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_chunking_and_threads_do_not_change_results(engine):
    engine = _engine(engine)
    xy, gr, mask, _ = _mixed_batch()
    cam = Camera(focal_length=100.0)
    one = solve_batch(xy, gr, cam, mask=mask, chunk_size=10_000, threads=1, engine=engine)
    seen = []
    many = solve_batch(xy, gr, cam, mask=mask, chunk_size=5, threads=2, progress=seen.append, engine=engine)
    assert sum(seen) == len(xy) and len(seen) == -(-len(xy) // 5)
    assert np.array_equal(one.status, many.status)
    ok = one.ok
    for name in ("position", "rotation", "covariance", "sigma0"):
        a, b = getattr(one, name)[ok], getattr(many, name)[ok]
        size = np.abs(a).reshape(len(a), -1).max(1)
        assert np.all(np.abs(a - b).reshape(len(a), -1).max(1) <= 1e-10 * size), name


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_cameras_per_image_and_pixels(engine):
    rng = np.random.default_rng(8)
    dist = Distortion(k1=2e-6, k2=-1e-10, k3=1e-14, p1=1e-7, p2=-2e-7)
    kinds = ((100.0, (0.0, 0.0), Distortion()), (80.0, (0.01, -0.02), dist), (120.0, (-0.03, 0.01), dist))
    cams = [Camera(focal_length=f, principal_point=pp, pixel_size=(0.005, 0.0051), width=16000, height=15000,
                   distortion=d) for f, pp, d in kinds]
    xy, gr = [], []
    for k, cam in enumerate(cams * 2):
        _, _, _, g, noisy = make_scene(rng, KINDS[k % 3], 7, f=cam.focal_length, noise=0.005)
        xy.append(cam.photo_to_pixel(noisy))
        gr.append(g)
    xy, gr = np.array(xy), np.array(gr)
    res = solve_batch(xy, gr, cams * 2, unit="px", engine=_engine(engine))
    for b, cam in enumerate(cams * 2):
        single, code = _single(xy[b], gr[b], np.ones(7, bool), cam, unit="px")
        assert code is None
        _assert_same(res, b, single, np.linalg.norm(single.position - gr[b].mean(0)))


def test_bad_arguments_raise_one_line_errors():
    cam = Camera(focal_length=100.0)
    with pytest.raises(ResectError, match="image_xy must be"):
        solve_batch(np.zeros((2, 5, 3)), np.zeros((2, 5, 3)), cam)
    with pytest.raises(ResectError, match="mask must be"):
        solve_batch(np.zeros((2, 5, 2)), np.zeros((2, 5, 3)), cam, mask=np.ones((2, 4), bool))
    with pytest.raises(ResectError, match="one Camera or a sequence of 2"):
        solve_batch(np.zeros((2, 5, 2)), np.zeros((2, 5, 3)), [cam])
    with pytest.raises(ResectError, match="pixel"):
        solve_batch(np.zeros((2, 5, 2)), np.zeros((2, 5, 3)), cam, unit="px")
    empty = solve_batch(np.zeros((0, 5, 2)), np.zeros((0, 5, 3)), cam)
    assert len(empty) == 0


# ------------------------------------------------------------------------------ CLI
def _write_block_csv(path, images):
    """images: list of (name, xy, ground, roles) → GCP CSV with an image column."""
    lines = ["image,id,x,y,X,Y,Z,use"]
    for name, xy, gr, roles in images:
        for k in range(len(xy)):
            use = {"control": "1", "unused": "0", "check": "check"}[roles[k]]
            cells = [name, f"p{k}", *map(repr, xy[k].tolist()), *map(repr, gr[k].tolist()), use]
            lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _cli_images():
    xy, gr = _scenes(31, 6, 7)
    images = []
    for b in range(6):
        roles = ["control"] * 7
        if b == 1:
            roles[2] = "check"
        if b == 2:
            roles[3] = "unused"
        images.append((f"IMG_{b:03d}.tif", xy[b], gr[b], roles))
    bx, bg = _behind_camera_image()
    images.append(("behind.tif", bx, bg, ["control"] * len(bx)))
    images.append(("few.tif", xy[0][:2], gr[0][:2], ["control"] * 2))
    return images


def test_cli_solve_batch_csv_and_json_round_trip(tmp_path, capsys):
    import csv
    import json

    from resect.core.cli import main

    images = _cli_images()
    gcps = tmp_path / "gcps.csv"
    _write_block_csv(gcps, images)
    cam_main = Camera(focal_length=100.0)
    (tmp_path / "cams").mkdir()
    other = Camera(focal_length=100.0, principal_point=(0.003, -0.002))  # IMG_004 has its own camera
    (tmp_path / "cams" / "IMG_004.json").write_text(json.dumps(other.to_dict()))
    (tmp_path / "cam.json").write_text(json.dumps(cam_main.to_dict()))
    out_csv = tmp_path / "res.csv"
    rc = main(["solve-batch", str(gcps), "--camera", str(tmp_path / "cam.json"), "--cameras",
               str(tmp_path / "cams"), "--angles", "opk", "--angle-unit", "gon", "-o", str(out_csv),
               "--chunk-size", "3"])
    assert rc == 0
    err = capsys.readouterr().err
    assert "6 of 8 images solved" in err and "behind_camera: 1" in err and "too_few_points: 1" in err
    rows = list(csv.DictReader(out_csv.open()))
    assert [r["image"] for r in rows] == [name for name, *_ in images]
    for row, (name, xy, gr, roles) in zip(rows, images):
        cam = other if name == "IMG_004.tif" else cam_main
        used = np.array([r == "control" for r in roles])
        single, code = _single(xy, gr, used, cam)
        if single is None:
            assert row["status"] == code and row["X"] == ""
            continue
        assert row["status"] == "converged" and int(row["n_used"]) == used.sum()
        scale = np.linalg.norm(single.position - gr.mean(0))
        pos = np.array([float(row[k]) for k in ("X", "Y", "Z")])
        assert np.abs(pos - single.position).max() <= 1e-9 * scale
        ang = np.array([float(row[k]) for k in ("omega_gon", "phi_gon", "kappa_gon")])
        assert np.allclose(ang, single.angles("opk", "gon"), rtol=0, atol=1e-7)
        assert np.isclose(float(row["sigma0"]), single.sigma0, rtol=1e-9)
        assert np.isclose(float(row["s_kappa_gon"]), single.angles_std("opk", "gon")[2], rtol=1e-7)

    out_json = tmp_path / "res.json"
    mapping = tmp_path / "map.json"
    mapping.write_text(json.dumps({"IMG_004.tif": other.to_dict(), "*": "cam.json"}))
    assert main(["solve-batch", str(gcps), "--cameras", str(mapping), "-o", str(out_json)]) == 0
    items = json.loads(out_json.read_text())
    assert [it["image"] for it in items] == [row["image"] for row in rows]
    for it, row in zip(items, rows):
        assert it["status"] == row["status"]
        if it["status"] == "converged":
            assert np.allclose(it["position"], [float(row[k]) for k in ("X", "Y", "Z")], rtol=1e-12)
            assert it["angles"]["convention"] == "pok" and it["angles"]["unit"] == "deg"
            assert len(it["residuals"]) == it["n_points"] and np.array(it["covariance"]).shape == (6, 6)
        else:
            assert it["position"] == [None, None, None] and it["message"]
    check = [r for r in items[1]["residuals"] if r["use"] == "check"]
    assert len(check) == 1 and check[0]["v"] is not None


def test_cli_solve_batch_bad_input(tmp_path, capsys):
    from resect.core.cli import main

    images = _cli_images()[:2]
    gcps = tmp_path / "gcps.csv"
    _write_block_csv(gcps, images)
    text = gcps.read_text().splitlines()
    # image IMG_000 comes back after IMG_001: not one block
    (tmp_path / "split.csv").write_text("\n".join(text + [text[1]]) + "\n")
    out = tmp_path / "res.csv"
    assert main(["solve-batch", str(tmp_path / "split.csv"), "--focal-length", "100", "-o", str(out)]) == 2
    assert "IMG_000.tif" in capsys.readouterr().err and not out.exists()
    bad = text[:3] + [text[3].replace(text[3].split(",")[2], "abc", 1)]
    (tmp_path / "bad.csv").write_text("\n".join(bad) + "\n")
    assert main(["solve-batch", str(tmp_path / "bad.csv"), "--focal-length", "100", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "line 4" in err and "x is not a number" in err and "\n" not in err.strip()
    (tmp_path / "noimg.csv").write_text("id,x,y,X,Y,Z\np,1,2,3,4,5\n")
    assert main(["solve-batch", str(tmp_path / "noimg.csv"), "--focal-length", "100", "-o", str(out)]) == 2
    assert "missing column 'image'" in capsys.readouterr().err
    assert main(["solve-batch", str(gcps), "-o", str(out)]) == 2
    assert "--camera" in capsys.readouterr().err


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_many_images_of_eight_points_equal_single(engine):
    """The fast path (cheap seed, no P3P check) must land on solve()'s minimum: 150 images."""
    xy, gr = _scenes(77, 150, 8, noise=0.005)
    cam = Camera(focal_length=100.0)
    res = solve_batch(xy, gr, cam, engine=_engine(engine), threads=2, chunk_size=64)
    assert res.ok.all()
    for b in range(len(xy)):
        single, code = _single(xy[b], gr[b], np.ones(8, bool), cam)
        if single is None:
            assert res.status[b] == code
            continue
        _assert_same(res, b, single, np.linalg.norm(single.position - gr[b].mean(0)))


def test_unknown_engine_raises():
    xy, gr = _scenes(1, 2, 6)
    with pytest.raises(ResectError, match="engine"):
        solve_batch(xy, gr, Camera(focal_length=100.0), engine="fortran")


NUMBA_LAZY = r"""
import pkgutil, sys
import numpy as np
import resect.core
import resect.core.batch as batch
for info in pkgutil.iter_modules(batch.__path__):
    __import__("resect.core.batch." + info.name)
from resect.core import Camera, solve_batch
from resect.core.synthetic import make_scene
rng = np.random.default_rng(2)
scenes = [make_scene(rng, "vertical", 6, noise=0.005) for _ in range(4)]
res = solve_batch(np.array([s[4] for s in scenes]), np.array([s[3] for s in scenes]),
                  Camera(focal_length=100.0))
print("OK:" + str(bool(res.ok.all())) + " NUMBA:" + str("numba" in sys.modules))
"""


def test_numba_is_imported_only_by_the_compiled_engine():
    """Importing the core and every module of the batch package, and a small batch (engine
    "auto" takes numpy below AUTO_NUMBA_FROM), load no numba: it is optional and slow to import."""
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-c", NUMBA_LAZY], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "OK:True NUMBA:False" in p.stdout, p.stdout

def _numpy_rows(monkeypatch):
    """Record the rows the numba engine leaves to the numpy exact path."""
    from resect.core.batch import api

    seen = []
    numpy_chunk = api._solve_chunk

    def spy(*args, **kw):
        seen.extend(args[8].tolist())
        return numpy_chunk(*args, **kw)

    monkeypatch.setattr(api, "_solve_chunk", spy)
    return seen


@pytest.mark.parametrize("n, noise", [(4, 0.005), (5, 0.005), (8, 0.005), (8, 0.03)])
def test_compiled_kernel_decides_checked_images(n, noise, monkeypatch):
    """The compiled kernel runs the exact path itself (paper's pyramid, adjustment, P3P check):
    few points always, and images whose fast answer it rejects (noise 0.03 mm: σ0 above
    PRECISION_RATIO·f, every fit suspicious); every image is decided there and equals solve()."""
    pytest.importorskip("numba")
    from resect.core.thresholds import PRECISION_RATIO

    xy, gr = _scenes(500 + n, 30, n, noise=noise)
    left = _numpy_rows(monkeypatch)
    cam = Camera(focal_length=100.0)
    res = solve_batch(xy, gr, cam, engine="numba")
    assert left == []
    if noise > 0.01:
        assert np.all(res.sigma0 > PRECISION_RATIO * 100.0)  # the fast path accepted none of them
    for b in range(len(xy)):
        single, code = _single(xy[b], gr[b], np.ones(n, bool), cam)
        assert code is None, code
        _assert_same(res, b, single, np.linalg.norm(single.position - gr[b].mean(0)))


@pytest.mark.parametrize("kind", KINDS)
def test_compiled_fast_path_takes_every_image_of_eight_points(kind, monkeypatch):
    """The P3P seed lands every clean 8-point image of each geometry in solve()'s basin within
    the fast path's iterations (the two-iteration pyramid seed lost 1.5–6.5 % of them): no image
    is left to the numpy path, and the iterations stay few."""
    pytest.importorskip("numba")
    from resect.core.batch.numpy_engine import _FAST_MAX_ITER

    rng = np.random.default_rng(900 + KINDS.index(kind))
    xy, gr = [], []
    for _ in range(60):
        _, _, _, g, noisy = make_scene(rng, kind, 8, noise=0.005)
        xy.append(noisy)
        gr.append(g)
    xy, gr = np.array(xy), np.array(gr)
    left = _numpy_rows(monkeypatch)
    cam = Camera(focal_length=100.0)
    res = solve_batch(xy, gr, cam, engine="numba")
    assert left == [] and res.ok.all()
    assert np.all(res.iterations <= _FAST_MAX_ITER) and np.median(res.iterations) <= 5
    for b in range(0, len(xy), 6):
        single, _ = _single(xy[b], gr[b], np.ones(8, bool), cam)
        _assert_same(res, b, single, np.linalg.norm(single.position - gr[b].mean(0)))


def _compile_kernel():
    """Compile the kernel and its helpers (their module attributes become numba dispatchers)."""
    pytest.importorskip("numba")
    from resect.core.batch import compiled_engine

    compiled_engine._engine_kernel("numba")


def test_compiled_p3p_equals_minimal():
    """The kernel's scalar Lambda Twist (closed-form eigen-problems, Shepperd rotation) gives
    the poses of minimal.p3p_batch: the same valid roots, each within rounding."""
    from resect.core.batch import kernel_p3p
    from resect.core.minimal import p3p_batch

    _compile_kernel()
    rng = np.random.default_rng(12)
    vs, gs = [], []
    for k in range(90):
        _, _, _, g, noisy = make_scene(rng, KINDS[k % 3], 3 + k % 4, noise=0.005 * (k % 2))
        pick = rng.choice(len(g), 3, replace=False)
        vs.append(np.hstack([noisy[pick], np.full((3, 1), -100.0)]))
        gs.append(g[pick])
    v, G = np.array(vs), np.array(gs)
    R, C, valid = p3p_batch(v, G)
    wk = np.empty((11, 3, 3))
    for b in range(len(v)):
        y = v[b] / np.linalg.norm(v[b], axis=1, keepdims=True)
        Rk, Ck, vk = np.empty((4, 3, 3)), np.empty((4, 3)), np.empty(4, dtype=bool)
        kernel_p3p._k_p3p(y, G[b], Rk, Ck, vk, np.empty((4, 4)), np.empty(4), np.empty((4, 4)), wk)
        ours = [(Rk[k], Ck[k]) for k in range(4) if vk[k]]
        theirs = [(R[b, k], C[b, k]) for k in range(4) if valid[b, k]]
        assert len(ours) == len(theirs), b
        size = np.abs(G[b]).max() + np.linalg.norm(C[b][valid[b]], axis=1).max(initial=1.0)
        for Rt, Ct in theirs:
            assert min(max(np.abs(Ro - Rt).max(), np.abs(Co - Ct).max() / size) for Ro, Co in ours) < 1e-8
        for Ro, _ in ours:
            assert np.abs(Ro.T @ Ro - np.eye(3)).max() < 1e-14 and np.linalg.det(Ro) > 0


def test_compiled_normal_equations_and_rotation_step():
    """The kernel's moment form of the normal equations equals _normal_equations' J products,
    and its Rodrigues series equals rotation.small_rotation on both sides of 0.01 rad."""
    from resect.core.batch import kernel_adjust, kernel_linalg, numpy_adjust
    from resect.core.rotation import small_rotation

    _compile_kernel()
    xy, gr = _scenes(5, 9, 8)
    rng = np.random.default_rng(4)
    for b in range(len(xy)):
        G = gr[b] - gr[b].mean(0)
        single, _ = _single(xy[b], gr[b], np.ones(8, bool), Camera(focal_length=100.0))
        R = small_rotation(rng.normal(0, 0.01, 3)) @ single.rotation
        C = single.position - gr[b].mean(0) + rng.normal(0, 1.0, 3)
        sc = numpy_adjust._Scene(xy[b][None], G[None], np.array([100.0]))
        N_ref, g_ref, cost_ref, _ = numpy_adjust._normal_equations(sc, R[..., None], C[:, None])
        N, g = np.empty((6, 6)), np.empty(6)
        o, X = np.ascontiguousarray(xy[b].T), np.ascontiguousarray(G.T)
        cost = kernel_adjust._k_gn_normal(o, X, 100.0, R, C, 8, N, g, True)
        assert np.abs(N - N_ref[..., 0]).max() <= 1e-12 * np.abs(N_ref).max()
        assert np.abs(g - g_ref[:, 0]).max() <= 1e-12 * np.abs(g_ref).max()
        assert abs(cost - cost_ref[0]) <= 1e-12 * cost_ref[0]
    for angle in (0.0, 1e-13, 1e-7, 3e-3, 0.0099, 0.0101, 0.3, 2.0):
        w = angle * np.array([0.36, -0.48, 0.8])
        E = kernel_linalg._k_rodrigues(w[0], w[1], w[2], np.empty((3, 3)))
        assert np.abs(E - small_rotation(w)).max() <= 2e-16


def _gn_problems(B=24, n=8):
    """B noisy scenes (ground centred) and starts 2 % of the distance and 0.02 rad off."""
    from resect.core.rotation import small_rotation

    rng = np.random.default_rng(21)
    scenes = [make_scene(rng, KINDS[k % 3], n, noise=0.005) for k in range(B)]
    xy, gr = np.array([s[4] for s in scenes]), np.array([s[3] for s in scenes])
    origin = gr.mean(1)
    C_true = np.array([s[1] for s in scenes]) - origin
    dist = np.linalg.norm(C_true, axis=1)
    R0 = small_rotation(rng.normal(0, 0.02, (B, 3))) @ np.array([s[0] for s in scenes])
    C0 = C_true + rng.normal(0, 0.02, (B, 3)) * dist[:, None]
    return xy, gr - origin[:, None], R0, C0, dist


def test_numpy_engine_gauss_newton_takes_adjust_many_steps():
    """The numpy engine's Gauss–Newton (camera-side normal equations, batch axis last) and
    collinearity.adjust_many (the single solve's ground-side Jacobian) are one method in two
    formulations: from the same starts the same iterations and flags, the same poses to rounding."""
    from resect.core.batch import numpy_adjust
    from resect.core.collinearity import adjust_many

    xy, G, R0, C0, dist = _gn_problems()
    B = len(xy)
    sc = numpy_adjust._Scene(xy, G, np.full(B, 100.0))
    R1, C1, cost1, conv1, it1 = numpy_adjust._gauss_newton(sc, np.moveaxis(R0, 0, -1).copy(), C0.T.copy(), 50)
    R2, C2, cost2, conv2, it2 = adjust_many(xy, G, 100.0, R0, C0, max_iter=50)
    assert conv1.all() and conv2.all()
    assert np.array_equal(it1, it2) and it1.min() >= 3
    assert np.abs(np.moveaxis(R1, -1, 0) - R2).max() <= 1e-12
    assert np.all(np.abs(C1.T - C2).max(1) <= 1e-12 * dist)
    assert np.all(np.abs(cost1 - cost2) <= 1e-9 * cost2)


def test_compiled_gauss_newton_equals_numpy_engine():
    """The kernel's scalar Gauss–Newton (_k_gn, moment-form normal equations) takes the numpy
    engine's steps: from the same starts the same iterations and flags, the same poses to rounding."""
    from resect.core.batch import kernel_adjust, numpy_adjust

    _compile_kernel()
    xy, G, R0, C0, dist = _gn_problems()
    B, n = xy.shape[:2]
    sc = numpy_adjust._Scene(xy, G, np.full(B, 100.0))
    R1, C1, cost1, conv1, it1 = numpy_adjust._gauss_newton(sc, np.moveaxis(R0, 0, -1).copy(), C0.T.copy(), 50)
    assert conv1.all()
    e = np.empty
    for b in range(B):
        R, C = R0[b].copy(), C0[b].copy()
        o, X = np.ascontiguousarray(xy[b].T), np.ascontiguousarray(G[b].T)
        cost, conv, its, _ = kernel_adjust._k_gn(o, X, 100.0, R, C, n, 50, e((6, 6)), e(6), e((6, 6)), e(6),
                                                 e((3, 3)), e((3, 3)), e(3))
        assert conv and its == it1[b], b
        assert np.abs(R - R1[..., b]).max() <= 1e-12
        assert np.abs(C - C1[:, b]).max() <= 1e-12 * dist[b]
        assert abs(cost - cost1[b]) <= 1e-9 * cost1[b]


def test_cli_compiled_row_writer_writes_the_numpy_paths_bytes():
    """solve-batch's CSV rows through the compiled writer (``_row_writer``, the numba engine's) and
    through the numpy path: the same bytes, on random numbers with NaN, ±inf, subnormals and huge
    values in every column, every status, and image names that need quoting."""
    numba = pytest.importorskip("numba")
    from resect.core.batch import kernel_csv
    from resect.core.cli.batch_command import csv_rows

    xy, gr = _scenes(5, 60, 6)
    res = solve_batch(xy, gr, Camera(focal_length=100.0), engine="numpy")
    rng = np.random.default_rng(9)
    B = len(res)
    special = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 5e-324, 1e300, -1e-300, 1e16, 123.456])

    def scramble(a):
        a[...] = rng.standard_normal(a.shape) * 10.0 ** rng.integers(-20, 20, a.shape)
        pick = rng.random(a.shape) < 0.15
        a[pick] = rng.choice(special, int(pick.sum()))

    scramble(res.position)
    scramble(res.sigma0)
    res.rotation[rng.random(B) < 0.2] = np.nan
    res.covariance[:] *= rng.uniform(0.5, 2.0, (B, 1, 1))
    res.covariance[rng.random(B) < 0.1] = np.inf
    res.covariance[rng.random(B) < 0.1] = np.nan
    res.status[:] = rng.choice(STATUSES, B)
    res.iterations[:] = rng.integers(0, 10**6, B)
    res.n_used[:] = rng.integers(0, 50, B)
    quoted = ["a,b", 'say "x"', "plain", "ü é 图像", " space ", "semi;colon", "comma,and\"quote", "x"]
    names = tuple(f"{quoted[b % len(quoted)]}_{b}" for b in range(B))
    counts = rng.integers(0, 50, B)
    ids = [f"p{k}" if k % 3 else f'q,"{k}"' for k in range(res.residuals.shape[1])]
    chunk = type("Chunk", (), {"names": names, "n_points": counts, "__len__": lambda self: B,
                               "ids": lambda self, b: ids})()
    res.checks.suspect[:] = np.where(rng.random(B) < 0.3, rng.integers(0, len(ids), B), -1)
    res.checks.flags[3] |= BIT["poor_fit"]
    for conv, unit in (("pok", "deg"), ("opk", "gon"), ("opk", "rad")):
        plain = csv_rows(chunk, res, conv, unit)
        compiled = csv_rows(chunk, res, conv, unit, kernel_csv.writer(numba))
        assert bytes(compiled) == bytes(plain)
        assert plain.count(b"\n") == B and b",," in plain and b'"a,b_0"' in plain
        assert b',"q,""0"""\n' in plain and b",p1\n" in plain and b"poor_fit" in plain
    from resect.core.cli.batch_command import _row_writer

    assert _row_writer() is kernel_csv.writer(numba)
