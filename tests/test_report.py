"""The pages' error arithmetic: a picked result's error is the error of the point(s) that make it."""
import numpy as np

from wingaero.report import pick_with_error, quotient_error


def test_median_of_an_even_count_takes_the_larger_central_error():
    values, errors = np.array([[4.0, 1.0], [3.0, 2.0]]), np.array([[0.4, 0.1], [0.3, 0.2]])
    assert pick_with_error(values, errors, np.median) == (2.5, 0.3)


def test_extremes_carry_their_own_error_and_nan_results_are_left_out():
    values, errors = np.array([np.nan, 5.0, 1.0, 3.0]), np.array([9.0, 0.5, 0.1, 0.3])
    assert pick_with_error(values, errors, np.min) == (1.0, 0.1)
    assert pick_with_error(values, errors, np.max) == (5.0, 0.5)
    assert pick_with_error(values, errors, np.median) == (3.0, 0.3)


def test_a_quotients_relative_errors_add():
    assert np.isclose(quotient_error(2.0, 0.01, 0.02), 0.06)
