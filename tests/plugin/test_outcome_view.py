"""The solve outcome as the window shows it (outcome_view, no Qt): residuals in pixels, w-test
flags, the exaggeration and the residual vectors, on hand-made outcomes."""

from types import SimpleNamespace

import numpy as np
import pytest
from resect.plugin.outcome_view import (
    AFFECTED,
    MAX_EXAGGERATION,
    OUTLIER,
    PROPOSED,
    REMOVED,
    SUSPECT,
    PointTest,
    bar_residual_px,
    clamp_exaggeration,
    culprits_of,
    flagged_points,
    nice_exaggeration,
    point_tests,
    residual_vector,
    residuals_px,
    sorted_warnings,
    view_of,
    with_proposed,
)


def test_residuals_in_pixels_along_the_photo_axes():
    got = residuals_px([[0.01, -0.02], [0.0, 0.005]], (0.01, 0.005), keys=(7, 9))
    assert got[7] == pytest.approx((1.0, -4.0, np.hypot(1.0, 4.0)))
    assert got[9] == pytest.approx((0.0, 1.0, 1.0))


def test_w_tests_from_the_snooping_section_and_the_point_warnings():
    """Without per-residual flags: the named blunder is the suspect, the others above the critical
    value are only affected, RANSAC's outliers are left out."""
    report = {
        "snooping": {"critical_value": 3.29, "points": [
            {"id": "a", "wx": 1.0, "wy": -2.5},
            {"id": "b", "wx": -4.0, "wy": 0.5},
            {"id": "c", "wx": None, "wy": float("nan")},  # not tested: no entry
            {"id": "elsewhere", "wx": 9.0, "wy": 9.0},  # not one of the job's points
        ]},
        "warnings": [{"code": "outlier", "point": "d", "message": "rejected by RANSAC"},
                     {"code": "high_correlation", "point": "a", "message": "not about the point's blunder"},
                     {"code": "blunder", "point": "a", "message": "a looks like a blunder"}],
    }
    tests = point_tests(report, ids=("a", "b", "c", "d"), keys=(1, 2, 3, 4))
    assert tests[1] == PointTest(2.5, 3.29, SUSPECT, "a looks like a blunder")  # named by the warning
    assert tests[2] == PointTest(4.0, 3.29, AFFECTED)  # above the critical value, not the suspect
    assert tests[1].flagged and not tests[2].flagged
    assert 3 not in tests
    assert tests[4] == PointTest(None, 3.29, OUTLIER, "rejected by RANSAC")


def test_without_a_named_blunder_the_largest_statistic_is_the_suspect():
    report = {"snooping": {"critical_value": 3.0, "statistic": "tau", "points": [
        {"id": "a", "wx": 1.0, "wy": 1.0, "tau": 3.5}, {"id": "b", "wx": 2.0, "wy": 5.0, "tau": 6.0},
        {"id": "c", "wx": 0.1, "wy": 0.1, "tau": 0.2}]}}
    tests = point_tests(report, ("a", "b", "c"), (1, 2, 3))
    assert tests[2] == PointTest(6.0, 3.0, SUSPECT, None, "τ")  # the τ per point, not the larger τx, τy
    assert tests[1].flag == AFFECTED and tests[3].flag is None
    assert [r["id"] for r in flagged_points(report)] == ["b", "a"]


def test_the_reports_own_flags_win():
    """The core's per-residual flags, when the report has them, are shown as they are."""
    report = {"residuals": [{"id": "a", "flag": None}, {"id": "b", "flag": "affected"},
                            {"id": "c", "flag": "suspect"}, {"id": "d", "flag": "removed"}],
              "snooping": {"critical_value": 3.0, "suspect": "c", "points": [
                  {"id": "a", "wx": 9.0, "wy": 0.0}, {"id": "b", "wx": 4.0, "wy": 0.0},
                  {"id": "c", "wx": 5.0, "wy": 0.0}, {"id": "d", "wx": 0.0, "wy": 0.0}]},
              "warnings": [{"code": "poor_fit", "point": "a", "message": "check point a first"},
                           {"code": "ambiguous", "message": "3 points"},
                           {"code": "blunder_removed", "point": "d", "message": "removed"},
                           {"code": "blunder", "point": "c", "message": "c looks wrong"}]}
    flags = {k: t.flag for k, t in point_tests(report, "abcd", (1, 2, 3, 4)).items()}
    assert flags == {1: None, 2: AFFECTED, 3: SUSPECT, 4: REMOVED}  # a is not flagged, whatever its w
    # the Result tab: the blunder first, then the removed point, then the affected one
    assert [(r["id"], r["flag"]) for r in flagged_points(report)] == [("c", SUSPECT), ("d", REMOVED),
                                                                      ("b", AFFECTED)]
    # the warnings: those naming culprits first, in that order; the others as the core gave them
    assert [w["code"] for w in sorted_warnings(report)] == ["blunder", "blunder_removed", "poor_fit",
                                                            "ambiguous"]


def test_no_flag_without_a_critical_value():
    report = {"snooping": {"critical_value": None, "points": [{"id": "a", "wx": 8.0, "wy": 1.0}]}}
    assert point_tests(report, ("a",), (5,)) == {5: PointTest(8.0, None, None)}


def test_culprits_of_a_robust_solve_and_the_proposed_flag():
    camera = SimpleNamespace(pixel_size=(0.1, 0.1))
    residuals = np.array([[0.01, 0.0], [3.0, 4.0], [0.0, 0.0]])
    outcome = SimpleNamespace(job=SimpleNamespace(camera=camera, keys=(11, 12, 13)),
                              result=SimpleNamespace(residuals=residuals, ids=("p", "q", "r")),
                              report={"ransac": {"outliers": ["q"]},
                                      "warnings": [{"code": "outlier", "point": "q", "message": "RANSAC"}]})
    ids, keys, px = culprits_of(outcome)
    assert ids == ("q",) and keys == (12,) and px == pytest.approx((50.0,))
    view = with_proposed(view_of(outcome, (1000, 1000)), [11])
    assert view.tests[11].flag == PROPOSED and view.tests[12].flag == OUTLIER
    assert view.suspects == frozenset({11, 12})


@pytest.mark.parametrize("longest, image, factor", [
    (0.1, 2300, 2000), (1.0, 2300, 200), (3.0, 1000, 20), (500.0, 1000, 1), (0.0, 1000, 1),
    (float("nan"), 1000, 1), (1e-12, 2300, MAX_EXAGGERATION), (0.001, 4000, MAX_EXAGGERATION)])
def test_the_exaggeration_is_a_round_factor_up_to_a_tenth_of_the_image(longest, image, factor):
    assert nice_exaggeration(longest, image) == factor


def test_the_exaggeration_is_capped_to_a_sane_range():
    assert MAX_EXAGGERATION == 10000
    assert clamp_exaggeration(0) == 0 and clamp_exaggeration(-3) == 0  # automatic
    assert clamp_exaggeration(50) == 50 and clamp_exaggeration(10**9) == MAX_EXAGGERATION


def test_no_vectors_without_redundancy():
    """3 points: the residuals are rounding noise (1e-13 px); no factor, whatever was asked."""
    camera = SimpleNamespace(pixel_size=(0.1, 0.1))
    noise = np.array([[1e-14, -5e-14], [3e-14, 0.0], [0.0, 2e-14]])
    outcome = SimpleNamespace(job=SimpleNamespace(camera=camera, keys=(1, 2, 3)),
                              result=SimpleNamespace(residuals=noise, ids=("a", "b", "c")),
                              report={"n_used": 3, "snooping": {"redundancy": 0, "points": []}})
    for asked in (0, 100):
        view = view_of(outcome, (2300, 2300), asked)
        assert view.exaggeration == 0 and view.no_redundancy
        assert residual_vector(view.residuals[1], view.exaggeration) is None
    outcome.report = {"n_used": 4}  # redundancy 2: vectors, the factor capped
    view = view_of(outcome, (2300, 2300))
    assert view.redundancy == 2 and not view.no_redundancy and view.exaggeration == MAX_EXAGGERATION


def test_the_view_of_an_outcome():
    camera = SimpleNamespace(pixel_size=(0.1, 0.1))
    outcome = SimpleNamespace(job=SimpleNamespace(camera=camera, keys=(11, 12)),
                              result=SimpleNamespace(residuals=np.array([[0.01, 0.0], [0.0, -0.02]]),
                                                     ids=("p", "q")),
                              report={"snooping": {"critical_value": 3.0,
                                                   "points": [{"id": "q", "wx": 0.1, "wy": 5.0}]}})
    view = view_of(outcome, image_size=(2000, 1000))
    assert view.residuals[12] == pytest.approx((0.0, -0.2, 0.2))
    assert view.exaggeration == 1000  # 0.1 × 2000 px / 0.2 px
    assert view.suspects == frozenset({12})
    assert view_of(outcome, (2000, 1000), exaggeration=3).exaggeration == 3  # the analyst's choice


def test_the_vector_points_where_the_solution_puts_the_point():
    assert residual_vector((0.5, -0.25, 0.56), 10) == (-5.0, 2.5)  # −v, exaggerated
    assert residual_vector(None, 10) is None
    assert residual_vector((0.5, -0.25, 0.56), 0) is None


def test_the_scale_bar_stands_for_a_residual_in_image_pixels():
    # 60 screen px at 2 map units per screen px, 1 map unit per image px, vectors ×100: 1.2 px
    assert bar_residual_px(60, 2.0, 1.0, 100) == pytest.approx(1.2)
    assert bar_residual_px(60, 2.0, 1.0, 0) is None
