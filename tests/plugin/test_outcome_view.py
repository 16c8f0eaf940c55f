"""The solve outcome as the window shows it (outcome_view, no Qt): residuals in pixels, w-test
flags, the exaggeration and the residual vectors, on hand-made outcomes."""

from types import SimpleNamespace

import numpy as np
import pytest
from resect.plugin.outcome_view import (
    PointTest,
    bar_residual_px,
    nice_exaggeration,
    point_tests,
    residual_vector,
    residuals_px,
    view_of,
)


def test_residuals_in_pixels_along_the_photo_axes():
    got = residuals_px([[0.01, -0.02], [0.0, 0.005]], (0.01, 0.005), keys=(7, 9))
    assert got[7] == pytest.approx((1.0, -4.0, np.hypot(1.0, 4.0)))
    assert got[9] == pytest.approx((0.0, 1.0, 1.0))


def test_w_tests_from_the_snooping_section_and_the_point_warnings():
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
    assert tests[2] == PointTest(4.0, 3.29, True)  # above the critical value
    assert tests[1] == PointTest(2.5, None, True, "a looks like a blunder")  # named by a warning
    assert 3 not in tests
    assert tests[4] == PointTest(None, None, True, "rejected by RANSAC")


def test_no_flag_without_a_critical_value():
    report = {"snooping": {"critical_value": None, "points": [{"id": "a", "wx": 8.0, "wy": 1.0}]}}
    assert point_tests(report, ("a",), (5,)) == {5: PointTest(8.0, None, False)}


@pytest.mark.parametrize("longest, image, factor", [
    (0.1, 2300, 2000), (1.0, 2300, 200), (3.0, 1000, 20), (500.0, 1000, 1), (0.0, 1000, 1),
    (float("nan"), 1000, 1)])
def test_the_exaggeration_is_a_round_factor_up_to_a_tenth_of_the_image(longest, image, factor):
    assert nice_exaggeration(longest, image) == factor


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
