"""core.background: an iterator read ahead and calls run behind, in order, errors where they belong."""

import json
import threading
import time

import numpy as np
import pytest
from resect.core.background import Behind, ahead


def _threads():
    return {t for t in threading.enumerate() if t.name.startswith(("resect-ahead", "resect-behind"))}


def test_ahead_keeps_order_and_reads_at_most_depth_ahead():
    read = []

    def source():
        for k in range(20):
            read.append(k)
            yield k

    got = []
    for item in ahead(source(), depth=3):
        time.sleep(0.002)  # the reader runs meanwhile, but never more than 3 items ahead
        assert len(read) <= item + 1 + 3
        got.append(item)
    assert got == list(range(20)) and not _threads()


def test_ahead_raises_the_sources_error_after_the_items_before_it():
    def source():
        yield 1
        yield 2
        raise ValueError("line 7: bad cell")

    got = []
    with pytest.raises(ValueError, match="line 7: bad cell"):
        for item in ahead(source()):
            got.append(item)
    assert got == [1, 2] and not _threads()


def test_ahead_stopped_early_reads_no_further_and_leaves_no_thread():
    read = []

    def source():
        for k in range(1000):
            read.append(k)
            yield k

    it = ahead(source(), depth=2)
    assert next(it) == 0
    it.close()
    assert len(read) <= 4 and not _threads()


def test_behind_runs_in_order_and_raises_the_first_error_at_the_next_call_or_close():
    done = []

    def work(k):
        if k == 3:
            raise OSError("No space left on device")
        time.sleep(0.001)
        done.append(k)

    with pytest.raises(OSError, match="No space left"):
        with Behind(work, depth=2) as behind:
            for k in range(10):
                behind.call(k)
    assert done == [0, 1, 2] and not _threads()
    behind = Behind(done.append)
    for k in range(5):
        behind.call(k)
    behind.close()
    assert done == [0, 1, 2, 0, 1, 2, 3, 4] and not _threads()


def test_behind_exited_by_an_exception_waits_for_the_running_call_without_masking_it():
    started, finished = threading.Event(), []

    def slow(k):
        started.set()
        time.sleep(0.05)
        finished.append(k)

    with pytest.raises(KeyError):
        with Behind(slow) as behind:
            behind.call(1)
            started.wait(5)
            raise KeyError("the caller's own error")
    assert finished == [1] and not _threads()  # the file it wrote to is whole before it goes


def test_solve_batch_stopping_mid_file_on_a_missing_camera_leaves_nothing(tmp_path, capsys):
    """The reader runs ahead of the solve: an image without a camera met in a later chunk stops
    the command with exit 2 and one line, no output and no temporary file, no thread left."""
    from resect.core.cli import main
    from resect.core.synthetic import make_scene

    rng = np.random.default_rng(3)
    lines = ["image,id,x,y,X,Y,Z"]
    for b in range(40):
        _, _, _, ground, photo = make_scene(rng, "vertical", 6, noise=0.002)
        lines += [f"img{b},p{k},{x!r},{y!r},{X!r},{Y!r},{Z!r}"
                  for k, ((x, y), (X, Y, Z)) in enumerate(zip(photo.tolist(), ground.tolist()))]
    gcps = tmp_path / "g.csv"
    gcps.write_text("\n".join(lines) + "\n")
    cams = {f"img{b}": {"focal_length": 100.0} for b in range(40) if b != 33}
    (tmp_path / "cams.json").write_text(json.dumps(cams))
    out = tmp_path / "res.csv"
    code = main(["solve-batch", str(gcps), "--cameras", str(tmp_path / "cams.json"), "--chunk-size", "4",
                 "--engine", "numpy", "-o", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "image img33: no camera" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cams.json", "g.csv"] and not _threads()
