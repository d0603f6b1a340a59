"""The exact (Goland–Luke) solver, and Galerkin against it for tip weights."""
import numpy as np
import pytest
from scipy.optimize import brentq

from wingaero.aerodynamics import Flow
from wingaero.exact import ExactWing
from wingaero.flutter import flutter_point
from wingaero.galerkin import Discretization
from wingaero.section import BeamSection
from wingaero.vibration import natural_frequencies
from wingaero.wing import Store, Wing

from conftest import GOLAND, plate

L, C, EI, GJ, M, I = 6.096, 1.8288, 9.77e6, 0.987e6, 35.71, 8.64


def wing(**kw):
    return Wing(L, C, BeamSection(**{**GOLAND, **kw}))


def test_exact_uncoupled_frequencies():
    w = ExactWing(wing(center_of_gravity=0.33), Flow(density=0.0)).natural_frequencies(4)
    bending = np.array([1.875104, 4.694091]) ** 2 * np.sqrt(EI / (M * L**4))
    torsion = np.array([1, 3]) * np.pi / (2 * L) * np.sqrt(GJ / I)
    np.testing.assert_allclose(w, np.sort(np.concatenate([bending, torsion])), rtol=1e-6)


@pytest.mark.parametrize("ratio", [0.1, 0.5, 2.0])
def test_exact_tip_mass_frequency_equation(ratio):
    """1 + cos cosh + (M/ml) bl (cos sinh - sin cosh) = 0 (reference README section 3)."""
    w = wing(center_of_gravity=0.33).with_(stores=(Store(1.0, ratio * M * L),))
    omega = ExactWing(w, Flow(density=0.0)).natural_frequencies(1)[0]

    def char(x):
        return 1 + np.cos(x) * np.cosh(x) + ratio * x * (np.cos(x) * np.sinh(x) - np.sin(x) * np.cosh(x))
    bl = brentq(char, 0.1, 2.0, xtol=1e-15)
    assert omega == pytest.approx(bl**2 * np.sqrt(EI / (M * L**4)), rel=1e-9)


def test_exact_goland_flutter():
    r = flutter_point(wing(), max_speed=400.0)
    V, omega = ExactWing(wing()).flutter(1.05 * r.speed, 0.95 * r.angular_frequency)
    assert V == pytest.approx(136.98, rel=3e-4) and omega == pytest.approx(70.03, rel=3e-4)


def test_exact_coupled_frequencies_match_galerkin_and_literature():
    exact = ExactWing(wing(), Flow(density=0.0)).natural_frequencies(5)
    np.testing.assert_allclose(exact[:3], [48.15, 95.70, 243.7], atol=0.01, rtol=2e-4)
    np.testing.assert_allclose(natural_frequencies(wing(), Discretization(10))[:5] * 2 * np.pi, exact, rtol=1e-7)


def test_exact_with_coupling_stiffness_matches_galerkin():
    w = wing(coupling_stiffness=0.3 * np.sqrt(EI * GJ))
    exact = ExactWing(w, Flow(density=0.0)).natural_frequencies(4)
    np.testing.assert_allclose(natural_frequencies(w, Discretization(12))[:4] * 2 * np.pi, exact, rtol=1e-8)
    r = flutter_point(w, max_speed=600.0)
    V, omega = ExactWing(w).flutter(r.speed, r.angular_frequency)
    assert r.speed == pytest.approx(V, rel=1e-6) and r.angular_frequency == pytest.approx(omega, rel=1e-6)


@pytest.mark.parametrize("eps", [0.0, 0.1])
@pytest.mark.parametrize("mass_ratio", [0.1, 0.3])
def test_galerkin_tip_weight_flutter_matches_exact(eps, mass_ratio):
    """Issue target: within 0.5 % at the book's term count; we ask 1e-5."""
    w = wing().with_(stores=(Store(1.0, mass_ratio * M * L, eps, 0.2 * C),))
    r = flutter_point(w, Flow(), Discretization(8), max_speed=500.0)
    V, omega = ExactWing(w).flutter(r.speed, r.angular_frequency)
    assert r.speed == pytest.approx(V, rel=1e-5) and r.angular_frequency == pytest.approx(omega, rel=1e-5)


def test_exact_solver_refuses_what_it_cannot_do():
    with pytest.raises(ValueError, match="geometry.sweep"):
        ExactWing(wing().with_(sweep=10.0))
    with pytest.raises(ValueError, match="section.warping_stiffness"):
        ExactWing(wing(warping_stiffness=1e4))
    with pytest.raises(ValueError, match="section.transverse_shear"):
        ExactWing(plate(30.0, shear=False))


# --- stores anywhere: the certified Galerkin result against the exact transfer-matrix solution ----------
# The two share the strip-theory coefficients and the section matrices, nothing of the discretization.
# Measured agreement of the two at a fine discretization: 1e-12 (beam), 1e-9 (plate-beam; the shear model's
# boundary layers); the certified results must lie within their reported errors of the exact ones.


def _stored(base, stores):
    m = base.mass
    return base.with_(stores=tuple(Store(eta, mu * m, eps, kp) for eta, mu, eps, kp in stores))


STORE_CASES = {
    "beam K, mid-span": (wing(coupling_stiffness=0.3 * np.sqrt(EI * GJ)), [(0.5, 0.3, 0.1, 0.37)]),
    "beam K<0, inboard heavy": (wing(coupling_stiffness=-0.4 * np.sqrt(EI * GJ)), [(0.25, 0.6, -0.2, 0.3)]),
    "beam, three stores": (wing(coupling_stiffness=0.2 * np.sqrt(EI * GJ)),
                           [(0.3, 0.4, -0.2, 0.3), (0.75, 0.2, 0.15, 0.2), (1.0, 0.1, 0.1, 0.3)]),
    "beam, near the tip": (wing(), [(0.97, 0.3, 0.2, 0.4)]),
    "plate 0, interior": (plate(0.0), [(0.4, 0.3, -0.4, 0.25)]),
    "plate 90, free warping, two": (plate(90.0, warping="free"), [(0.5, 0.3, -0.4, 0.25), (1.0, 0.1, -0.4, 0.25)]),
    "plate 30, interior aft": (plate(30.0), [(0.6, 0.3, 0.2, 0.25)]),
    "plate -45, two interior": (plate(-45.0), [(0.2, 0.5, 0.1, 0.2), (0.7, 0.2, -0.3, 0.3)]),
}


@pytest.mark.parametrize("name", STORE_CASES)
def test_certified_galerkin_matches_exact_with_stores_anywhere(name):
    from wingaero.convergence import certified_analysis
    base, stores = STORE_CASES[name]
    w = _stored(base, stores)
    r = certified_analysis(w, Flow(), 1000.0, count=4)
    assert r.converged
    omega = 2 * np.pi * r.natural_frequencies
    exact = ExactWing(w, Flow(density=0.0)).natural_frequencies(4, omega_max=1.1 * omega[3], points=400)
    # each within the error the certificate reports (measured: a third of it, the guard's margin, at most) and the
    # exact solution's own agreement (1e-9 for the plates' boundary layers), and all within the tolerance
    within = r.error.natural_frequencies + 1e-9
    assert np.all(np.abs(omega / exact - 1) <= within) and np.all(within <= 1.1e-6)
    if r.flutter.found:
        V, w_f = ExactWing(w).flutter(r.flutter.speed, r.flutter.angular_frequency)
        assert abs(r.flutter.speed / V - 1) <= r.error.flutter_speed + 1e-9
        assert abs(r.flutter.angular_frequency / w_f - 1) <= r.error.flutter_frequency + 1e-9


def test_single_polynomial_converges_only_algebraically_with_an_interior_store():
    """The paper's method: a kink at the store that no polynomial represents (error ~ 1/n)."""
    w = _stored(wing(), [(0.5, 0.3, 0.0, 0.37)])
    exact = ExactWing(w, Flow(density=0.0)).natural_frequencies(4, points=800)
    err = {n: abs(natural_frequencies(w, Discretization(n, elements="single"))[3] * 2 * np.pi / exact[3] - 1)
           for n in (8, 16, 32)}
    assert 1e-4 < err[32] < err[16] < err[8]  # slow: still above 1e-4 at 32 terms
    assert err[8] / err[32] < 16  # algebraic: far less than the exponential gain of the element layout
    elements = abs(natural_frequencies(w, Discretization(8))[3] * 2 * np.pi / exact[3] - 1)
    assert elements < 1e-5
