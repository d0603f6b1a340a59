"""The certificate on one discretization: the nested spaces, the estimate against the finer solution, the ladder."""
import numpy as np
import pytest

from wingaero.convergence import (DEFAULT_TOLERANCE, ESTIMATE_GUARD, analysis, certified_analysis, certify, changes,
                                  predicted_steps, significant)
from wingaero.enrichment import Enrichment, embedding, estimated_errors
from wingaero.flutter import FlutterSystem
from wingaero.galerkin import Discretization, GalerkinModel
from wingaero.paper import load_paper_case
from wingaero.studies.certificate import audit_wing, audit_wings


@pytest.fixture(scope="module")
def case():
    return load_paper_case()


@pytest.mark.parametrize("disc", [Discretization(8), Discretization(6, elements="single"),
                                  Discretization(5, "monomial", "single")])
def test_the_coarser_space_nests_in_the_finer(case, disc):
    wing = case.wing(20.0, 15.0, "wing and tip stores")
    coarse, fine = GalerkinModel(wing, disc), GalerkinModel(wing, disc.with_terms(disc.terms + 2))
    E = embedding(coarse, fine)
    for a, b in ((coarse.K, fine.K), (coarse.M, fine.M)):
        np.testing.assert_allclose(E.T @ b @ E, a, rtol=0, atol=1e-10 * np.abs(a).max())


def test_spaces_of_other_wings_do_not_nest(case):
    a = GalerkinModel(case.wing(0.0, 0.0, "clean"), Discretization(8))
    b = GalerkinModel(case.wing(0.0, 0.0, "wing and tip stores"), Discretization(10))  # a break at the store
    with pytest.raises(ValueError, match="solution.terms"):
        embedding(a, b)


def test_the_complement_is_stiffness_orthogonal(case):
    system = FlutterSystem(case.wing(30.0, 0.0, "tip store"), case.flow, Discretization(8))
    e = Enrichment(system, 10)
    assert np.abs(e.F.T @ e.fine.K @ e.E).max() <= 1e-10 * np.abs(e.fine.K).max()


@pytest.mark.parametrize("phi, sweep, configuration", [(30.0, 0.0, "clean"), (-20.0, 15.0, "tip store"),
                                                       (20.0, -30.0, "clean")])
def test_the_estimate_is_the_change_to_the_finer_solution(case, phi, sweep, configuration):
    """Measured at 10 terms: the estimated over the true change 0.996-1.010 (frequencies), 1.001-1.010 (flutter
    speed and frequency), 1.000 (divergence); the true changes are 2e-8 to 6e-5, far above round-off."""
    wing = case.wing(phi, sweep, configuration)
    level = analysis(wing, case.flow, Discretization(10), case.max_speed, count=3)
    finer = analysis(wing, case.flow, Discretization(12), case.max_speed, count=3, near=level)
    estimate, true = estimated_errors(level, case.flow, 12, 3), changes(level, finer)
    for key in ("natural_frequencies", "flutter_speed", "flutter_frequency", "divergence_speed"):
        if np.all(np.asarray(true[key]) > 1e-9):
            np.testing.assert_allclose(estimate[key], true[key], rtol=0.03, err_msg=key)


def test_a_result_that_does_not_exist_is_confirmed_on_the_finer_discretization(case):
    """No divergence: the finer matrices are searched (error 0, none there either); no flutter: only a search of the
    finer discretization can tell, so the estimate is infinite and the certificate solves it."""
    wing = case.wing(20.0, 30.0, "clean")  # swept back: no divergence
    level = analysis(wing, case.flow, Discretization(10), case.max_speed, ("divergence",))
    assert not level.divergence.found
    assert estimated_errors(level, case.flow, 12, 3)["divergence_speed"] == 0.0
    level = analysis(wing, case.flow, Discretization(10), 1.0, ("flutter",))  # a limit below any flutter
    assert not level.flutter.found
    assert estimated_errors(level, case.flow, 12, 3)["flutter_speed"] == np.inf


def test_no_flutter_at_the_first_level_is_not_accepted_on_its_own():
    """An audit wing whose flutter (branch 6, 559.6 m/s) the first level's search misses: found by the finer levels
    (measured: none below the limit at 8 terms, 560.36 m/s at 10, 559.62 m/s at 12)."""
    spec = audit_wings("calibration")[1106]
    wing, flow, limit = audit_wing(spec)
    assert not analysis(wing, flow, Discretization(8), limit, ("flutter",)).flutter.found
    r = certified_analysis(wing, flow, limit, ("flutter",))
    assert r.converged and r.flutter.mode == 6
    assert r.flutter.speed == pytest.approx(559.617, rel=1e-5)


def test_a_level_is_accepted_on_its_estimate_with_the_guarded_error(case):
    wing = case.wing(-20.0, 15.0, "tip store")
    solved = []

    def compute(disc, near):
        solved.append(disc.terms)
        return analysis(wing, case.flow, disc, case.max_speed, ("frequencies", "flutter"), 3, near)

    def estimate(level, terms):
        return estimated_errors(level, case.flow, terms, 3)

    r = certify(compute, Discretization(14), estimate=estimate)
    assert solved == [14] and r.converged and r.discretization.terms == 14
    raw = estimated_errors(r, case.flow, 16, 3)
    assert ESTIMATE_GUARD * raw["flutter_speed"] <= r.error.flutter_speed <= 1.1 * ESTIMATE_GUARD * raw["flutter_speed"]
    assert r.worst <= DEFAULT_TOLERANCE
    # without an estimate, the two-level rule: two solves and the finer reported
    solved.clear()
    r2 = certify(compute, Discretization(14))
    assert solved == [14, 16] and r2.discretization.terms == 16
    assert abs(r2.flutter.speed / r.flutter.speed - 1) <= DEFAULT_TOLERANCE


def test_the_estimate_certifies_what_the_two_level_rule_does(case):
    """Both certify to the tolerance, so they agree within it."""
    wing = case.wing(40.0, 30.0, "wing and tip stores")
    r = certified_analysis(wing, case.flow, case.max_speed)
    assert r.converged and r.worst <= DEFAULT_TOLERANCE
    fine = analysis(wing, case.flow, Discretization(r.discretization.terms + 6), case.max_speed)
    assert abs(r.flutter.speed / fine.flutter.speed - 1) <= DEFAULT_TOLERANCE
    np.testing.assert_allclose(r.natural_frequencies, fine.natural_frequencies, rtol=DEFAULT_TOLERANCE)


def test_the_prediction_follows_a_geometric_fall():
    # change e (1 - rho) to one step, e (1 - rho^2) to two: rho = 0.1, so 1e-3 falls below 1e-7 after 4 steps
    error = {"x": 1e-3 * 0.9, "y": np.array([1e-9, 1e-9])}
    further = {"x": 1e-3 * 0.99, "y": np.array([1.1e-9, 1.1e-9])}
    assert predicted_steps(error, further, 1e-7) == 4
    assert predicted_steps(error, None, 1e-7) == 1
    assert predicted_steps({"x": 1e-3}, {"x": 3e-3}, 1e-7) == 1  # not falling: one step


def test_an_error_is_rounded_up_to_two_digits():
    assert significant(4.7534837618e-07) == pytest.approx(4.8e-07)
    assert significant(3.0e-10) == pytest.approx(3.0e-10)
    np.testing.assert_array_equal(significant(np.array([0.0, np.inf])), [0.0, np.inf])
