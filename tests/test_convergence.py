"""Certification (wingaero.convergence): the relative change, the refinement loop, and the error estimate
of Goland's wing against the exact transfer-matrix solution."""
import numpy as np
import pytest

from wingaero.aerodynamics import Flow
from wingaero.convergence import MAX_JUMP, START_TERMS, STEP, Level, certified_analysis, certify, relative_change
from wingaero.exact import ExactWing
from wingaero.galerkin import Discretization
from wingaero.results import Divergence, FlutterPoint
from wingaero.section import BeamSection
from wingaero.wing import Wing

from conftest import GOLAND


# --- relative_change ---------------------------------------------------------------------------------

def test_results_that_do_not_exist_agree_with_each_other_and_with_nothing_else():
    assert relative_change(None, None) == 0.0
    assert relative_change(None, 136.9) == np.inf and relative_change(136.9, None) == np.inf


def test_branch_labels_are_equal_or_not():
    """Integers label flutter branches: 2 against 3 is another branch, not a 33 % change."""
    assert relative_change(2, 2) == 0.0 and relative_change(np.int64(3), 3) == 0.0
    assert relative_change(2, 3) == np.inf


def test_numbers_change_relative_to_the_finer_one():
    assert relative_change(1.1, 1.0) == pytest.approx(0.1, rel=1e-14)
    assert relative_change(1.0, 1.1) == pytest.approx(0.1 / 1.1, rel=1e-14)
    assert relative_change(0.0, 0.0) == 0.0
    assert isinstance(relative_change(1.0, 2.0), float)


def test_arrays_change_elementwise_and_a_missing_entry_is_infinite():
    np.testing.assert_allclose(relative_change(np.array([1.0, 2.2]), np.array([1.0, 2.0])), [0.0, 0.1], rtol=1e-14)
    np.testing.assert_array_equal(relative_change([1.0, 2.0, 3.0], [1.0, 2.0]), [0.0, 0.0, np.inf])
    np.testing.assert_array_equal(relative_change([1.0], [1.0, 5.0]), [0.0, np.inf])
    np.testing.assert_array_equal(relative_change([np.nan, np.nan, 1.0], [np.nan, 2.0, np.nan]), [0.0, np.inf, np.inf])


# --- certify, on a computation whose error is known -------------------------------------------------------

class TestCertify:
    """certify(compute, ...) with compute(discretization, coarser level) -> Level and x_n = 1 + 2^-n at n terms:
    the change from n to n + 2 terms is 0.75 2^-n / (1 + 2^-(n+2)), within 1e-6 first from 20 to 22 terms."""

    @staticmethod
    def compute(calls):
        def f(disc, coarser):
            calls.append((disc.terms, None if coarser is None else coarser.unknowns))
            return Level(natural_frequencies=np.array([1.0 + 2.0 ** -disc.terms]), divergence=Divergence(max_speed=1.0),
                         unknowns=10 * disc.terms)
        return f

    def test_stops_when_two_levels_agree_and_returns_the_finer(self):
        calls = []
        r = certify(self.compute(calls), tolerance=1e-6)
        assert [n for n, _ in calls] == list(range(8, 23, 2))
        assert [s for _, s in calls] == [None] + [10 * n for n in range(8, 21, 2)]  # each level passes on
        assert r.converged and r.discretization.terms == 22 and r.unknowns == 220
        x, e = r.natural_frequencies[0], r.error.natural_frequencies[0]
        assert x == 1.0 + 2.0**-22
        assert e == pytest.approx(0.75 * 2.0**-20 / (1 + 2.0**-22), rel=1e-12)
        assert r.error.divergence_speed == 0.0 and not r.divergence.found  # both levels: none below the limit
        assert abs(x - 1.0) <= e  # the estimate bounds the finer result's true error

    def test_flags_not_converged_at_the_most_terms(self):
        calls = []
        r = certify(self.compute(calls), tolerance=1e-6, max_terms=16)
        assert [n for n, _ in calls] == list(range(8, 17, 2))
        assert not r.converged and r.discretization.terms == 16
        assert r.error.natural_frequencies[0] == pytest.approx(0.75 * 2.0**-14 / (1 + 2.0**-16), rel=1e-12)

    def test_a_fixed_discretization_reports_its_own_values_against_two_more_terms(self):
        calls = []
        r = certify(self.compute(calls), Discretization(10), tolerance=1e-6, fixed=True)
        assert [n for n, _ in calls] == [10, 12]
        assert r.natural_frequencies[0] == 1.0 + 2.0**-10 and r.discretization.terms == 10 and not r.converged
        assert r.error.natural_frequencies[0] == pytest.approx(0.75 * 2.0**-10 / (1 + 2.0**-12), rel=1e-12)

    @pytest.mark.parametrize("change, asked", [(4e-6, []), (1e-5, [START_TERMS + 2 * STEP])])
    def test_the_rate_is_asked_only_of_a_level_far_from_the_target(self, change, asked):
        """A failed estimate within NEAR of the tolerance takes one step without the second estimate (to four
        more terms) that predicts more; farther, the second estimate is made."""
        calls, rates = [], []

        def compute(disc, coarser):  # converged: two levels agree exactly
            calls.append(disc.terms)
            return Level(natural_frequencies=np.array([1.0]), unknowns=disc.terms)

        def estimate(level, terms):
            if terms > level.unknowns + STEP:
                rates.append(terms)
            return {"natural_frequencies": np.array([change * (1 - 0.5 ** ((terms - level.unknowns) // STEP))])}
        r = certify(compute, tolerance=1e-6, estimate=estimate)
        assert rates == asked
        # near: one step; far: the rate (a halving a step) predicts the most steps one prediction skips
        assert r.converged and r.certificate == "two discretizations"
        # a halving a step asks for 4 steps
        assert calls == [START_TERMS, START_TERMS + STEP * (min(4, MAX_JUMP) if asked else 1)]

    def test_a_result_found_at_one_level_only_keeps_refining(self):
        def f(disc, coarser):
            point = (FlutterPoint(max_speed=1000.0, speed=130.0, angular_frequency=70.0, reduced_frequency=0.5, mode=2)
                     if disc.terms == 10 else FlutterPoint(max_speed=1000.0))
            return Level(natural_frequencies=np.array([1.0]), flutter=point, unknowns=0)
        r = certify(f, tolerance=1e-6)
        assert r.converged and r.discretization.terms == 14 and not r.flutter.found


# --- certified_analysis of Goland's wing against the exact solution -----------------------------------------

@pytest.fixture(scope="module")
def goland_exact():
    """Goland's wing, its four lowest frequencies [Hz] and flutter speed [m/s] and frequency [Hz] from the
    transfer-matrix solution (roots to 1e-14; the flutter root started from a certified Galerkin point)."""
    wing = Wing(6.096, 1.8288, BeamSection(**GOLAND))
    start = certified_analysis(wing, Flow(), 400.0, ("flutter",))
    frequencies = ExactWing(wing, Flow(density=0.0)).natural_frequencies(4, omega_max=400.0, points=20)
    speed, omega = ExactWing(wing).flutter(start.flutter.speed, start.flutter.angular_frequency)
    return wing, {"natural_frequencies": frequencies / (2 * np.pi), "flutter_speed": speed,
                  "flutter_frequency": omega / (2 * np.pi)}


def true_errors(result, exact):
    """Error-estimate field -> |certified / exact - 1|."""
    values = {"natural_frequencies": result.natural_frequencies, "flutter_speed": result.flutter.speed,
              "flutter_frequency": result.flutter.frequency}
    return {k: np.abs(np.asarray(values[k]) / v - 1) for k, v in exact.items()}


def test_the_certified_error_estimate_bounds_the_true_error(goland_exact):
    """Measured: true errors 3e-16 to 3e-10, estimates 2e-15 to 3e-7; 1e-13 is the exact roots' own floor."""
    wing, exact = goland_exact
    r = certified_analysis(wing, Flow(), 400.0, count=4)
    assert r.converged
    for key, error in true_errors(r, exact).items():
        assert np.all(error <= np.asarray(getattr(r.error, key)) + 1e-13), key
        assert np.all(error <= 1e-6), key


@pytest.mark.parametrize("terms", [3, 4])
def test_a_coarse_fixed_discretization_reports_its_own_error_sharply(goland_exact, terms):
    """The change to two more terms is the coarse result's error when the error falls fast: measured within
    3.6 % (the fourth frequency at 3 terms), 0.7 % for the rest."""
    wing, exact = goland_exact
    r = certified_analysis(wing, Flow(), 400.0, count=4, discretization=Discretization(terms), fixed=True, warn=False)
    assert not r.converged and r.discretization.terms == terms
    for key, error in true_errors(r, exact).items():
        np.testing.assert_allclose(error, getattr(r.error, key), rtol=0.1, err_msg=key)
        assert np.all(error > 1e-6), key  # a real error, far above the exact solution's floor
