"""A wrong link names its culprit: the robust solve's offer after a failed or poor solve, flags
that follow the core's data snooping (one suspect, the others only affected), the robust toggle
and the snooping mode of the Inputs tab.

Eight control points seen by the textbook camera (0.1 mm pixels on the example photo), picked
with a few tenths of a pixel of noise; then two ground links swapped, or one image point
mis-clicked by 31 px.
"""

import numpy as np
import pytest
from qgis.PyQt.QtCore import Qt
from resect.core.rotation import matrix_from_angles
from resect.plugin.canvas_items import NORMAL, SUSPECT
from resect.plugin.pair_model import COL
from resect.plugin.pairs import CONTROL, UNUSED, Pair

CENTRE = np.array([39795.0, 27476.0, 7572.0])


def eight_pairs(swap=None, misclick=None):
    """8 pairs (ids "1".."8"); ``swap``: two ids whose ground links are exchanged; ``misclick``:
    (id, pixels) added to that image point's column."""
    rng = np.random.default_rng(3)
    n, f, px, size = 8, 153.24, 0.1, 2300
    R = matrix_from_angles(np.radians([0.5, -0.3, 10.0]), "pok")
    ground = np.column_stack([rng.uniform(36000, 41000, n), rng.uniform(24500, 31500, n),
                              rng.uniform(500, 2500, n)])
    cam = (ground - CENTRE) @ R
    xy = -f * cam[:, :2] / cam[:, 2:3]
    col = xy[:, 0] / px + size / 2 + rng.normal(0, 0.3, n)
    row = size / 2 - xy[:, 1] / px + rng.normal(0, 0.3, n)
    if swap:
        a, b = (int(i) - 1 for i in swap)
        ground[[a, b]] = ground[[b, a]]
    if misclick:
        col[int(misclick[0]) - 1] += misclick[1]
    return [Pair(key=k + 1, pid=str(k + 1), col=col[k], row=row[k], X=ground[k, 0], Y=ground[k, 1],
                 Z=ground[k, 2]) for k in range(n)]


@pytest.fixture()
def eight(dock, example):
    dock.set_image(str(example / "photo.png"))
    assert dock.load_camera(str(example / "photo.camera.json"))

    def load(**kw):
        dock.model.set_pairs(eight_pairs(**kw))
        dock.undo_stack.clear()
        dock.solve_now()
        return dock

    return load


def w_column(dock):
    model = dock.model
    return {model.pairs()[r].pid: model.data(model.index(r, COL["w"])) or "" for r in range(model.rowCount())}


def marker_styles(dock):
    return {dock.model.pair(k).pid: ms[0].style() for k, ms in dock.markers().items()}


def test_a_swapped_link_among_eight_ends_with_a_pose_and_both_points_named(eight, qtbot):
    dock = eight(swap=("2", "7"))
    solver, result = dock.solver, dock.result
    assert solver.last_outcome is None  # no consistent pose with every point …
    offer = solver.last_offer
    assert offer is not None and offer.ids == ("2", "7")  # … but one without 2 and 7
    assert all(v > 100 for v in offer.disagreement_px)
    # the offer as a question, with its button; the failure stays visible
    assert result.offer_shown()
    text = result.offer_text.text()
    assert text.startswith("Pose found with points 2 and 7 left out (they disagree by ")
    assert text.endswith(" px); keep them out?")
    assert result.offer_button.text() == "Keep them out"
    assert result.is_error() and "no consistent pose" in result.status.text()
    # the robust pose is shown (elements, residuals), but nothing can be saved from it yet
    assert result.elements.item(0, 0).text() != "—"
    assert float(result.elements.item(2, 0).text()) == pytest.approx(CENTRE[2], abs=5)
    assert not result.metadata_button.isEnabled() and result.current_report() is None
    # the culprits marked in the table and on the image, nobody else
    w = w_column(dock)
    assert "left out" in w["2"] and "left out" in w["7"]
    assert not any("⚠" in w[p] for p in "134568")
    styles = marker_styles(dock)
    assert styles["2"] == SUSPECT and styles["7"] == SUSPECT
    assert all(styles[p] == NORMAL for p in "134568")
    # one click keeps them out: one undo step, then the pairs solve on their own
    qtbot.mouseClick(result.offer_button, Qt.MouseButton.LeftButton)
    assert [p.role for p in dock.model.pairs()] == [CONTROL, UNUSED] + [CONTROL] * 4 + [UNUSED, CONTROL]
    dock.solve_now()
    outcome = solver.last_outcome
    assert outcome is not None and solver.last_offer is None and not result.offer_shown()
    np.testing.assert_allclose(outcome.result.position, CENTRE, atol=15)  # σ of the centre: 4 m
    assert not result.is_error() and result.metadata_button.isEnabled()
    dock.undo_stack.undo()
    assert all(p.role == CONTROL for p in dock.model.pairs())


def test_one_misclick_flags_one_point_and_the_poor_fit_offers_the_robust_pose(eight):
    dock = eight(misclick=("5", 31.0))
    outcome = dock.solver.last_outcome
    assert outcome is not None
    report = outcome.report
    assert any(w["code"] == "poor_fit" for w in report["warnings"])
    # the flags follow the core's snooping: its suspect only, with ⚠
    flags = {r["id"]: r.get("flag") for r in report["residuals"]}
    suspects = [p for p, f in flags.items() if f == "suspect"]
    assert suspects == ["5"]
    w = w_column(dock)
    assert "⚠" in w["5"] and [p for p in w if "⚠" in w[p]] == ["5"]
    for pid, flag in flags.items():
        if flag == "affected":
            assert "affected" in w[pid]
    styles = marker_styles(dock)
    assert [p for p, s in styles.items() if s == SUSPECT] == ["5"]
    # the Result tab names the blunder first, in its summary and in the sorted warnings
    assert dock.result.flagged.text().startswith("Point <b>5</b> is the suspected gross error")
    first = dock.result.warnings.text().split("<li>")[1]
    assert "blunder" in first and "point 5" in first
    # and offers the robust solve's pose without it
    assert outcome.offer is not None and outcome.offer.ids == ("5",)
    assert outcome.offer.disagreement_px[0] == pytest.approx(31.0, abs=1.5)
    text = dock.result.offer_text.text()
    assert text.startswith("Pose found with point 5 left out (it disagrees by 3")
    assert text.endswith("keep it out?")
    assert dock.result.offer_button.text() == "Keep it out"
    dock.accept_offer()
    assert dock.model.pairs()[4].role == UNUSED and dock.solver.last_offer is None
    assert not any(w["code"] == "poor_fit" for w in dock.solver.last_outcome.report["warnings"])


def test_the_robust_toggle_and_the_snooping_mode(eight):
    dock = eight(misclick=("5", 31.0))
    inputs = dock.inputs
    inputs.robust.setChecked(True)
    dock.solve_now()
    outcome = dock.solver.last_outcome
    assert outcome.job.options["robust"] and outcome.offer is None  # nothing to offer: it is robust
    assert outcome.report["ransac"]["outliers"] == ["5"]
    assert "left out" in w_column(dock)["5"]
    assert dock.result.flagged.text().startswith("Left out by the robust solve: <b>5</b>")
    inputs.robust.setChecked(False)
    inputs.snoop.setCurrentIndex(inputs.snoop.findData("iterate"))
    dock.solve_now()
    outcome = dock.solver.last_outcome
    assert outcome.job.options["snoop"] == "iterate"
    assert outcome.report["snooping"]["removed"] == ["5"]
    assert "removed" in w_column(dock)["5"]
    inputs.snoop.setCurrentIndex(inputs.snoop.findData("off"))
    dock.solve_now()
    assert "snooping" not in dock.solver.last_outcome.report
    # the choices are kept in the project entry with the rest of the options
    assert dock.project.state()["options"]["snoop"] == "off"
    assert dock.project.state()["options"]["robust"] is False


def test_no_offer_when_everything_fits(eight):
    dock = eight()
    assert dock.solver.last_outcome is not None and dock.solver.last_offer is None
    assert not dock.result.offer_shown() and not dock.result.flagged.isVisible()
    assert not any("⚠" in v for v in w_column(dock).values())
