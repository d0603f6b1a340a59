"""The pages' error arithmetic: a picked result's error is the error of the point(s) that make it."""
import numpy as np

from wingaero.report import pick_with_error, quotient_error


def test_a_pick_can_be_another_point_within_its_error():
    """The smallest of 1.0 ± 0.1 and 1.05 ± 0.3 can be 0.75: the second point's error, not the first's, bounds it."""
    values, errors = np.array([1.0, 1.05]), np.array([0.1, 0.3])
    assert np.allclose(pick_with_error(values, errors, np.min), (1.0, 0.25))
    assert np.allclose(pick_with_error(values, errors, np.max), (1.05, 0.3))


def test_the_median_moves_with_every_point_and_nan_results_are_left_out():
    values, errors = np.array([np.nan, 5.0, 1.0, 3.0]), np.array([9.0, 0.5, 0.1, 0.3])
    assert np.allclose(pick_with_error(values, errors, np.median), (3.0, 0.3))
    values, errors = np.array([1.0, 2.0, 2.1]), np.array([0.0, 0.0, 0.5])
    assert np.allclose(pick_with_error(values, errors, np.median), (2.0, 0.4))  # 2.1 - 0.5 = 1.6 becomes the median


def test_a_quotients_relative_errors_add():
    assert np.isclose(quotient_error(2.0, 0.01, 0.02), 0.06)
