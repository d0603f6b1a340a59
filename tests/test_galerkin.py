"""The Galerkin matrices (wingaero.galerkin) against closed-form integrals, statics and exact frequencies."""
import numpy as np
import pytest

from wingaero.aerodynamics import Flow
from wingaero.exact import ExactWing
from wingaero.galerkin import Discretization, GalerkinModel, element_breaks
from wingaero.section import IDX, BeamSection
from wingaero.vibration import natural_frequencies
from wingaero.wing import Store, Wing

from conftest import GOLAND, plate

L, C, EI, GJ = 6.096, 1.8288, 9.77e6, 0.987e6


def goland(**kw):
    return Wing(L, C, BeamSection(**{**GOLAND, **kw}))


def coefficients(model, eta, h, theta):
    """The coefficient vector whose plunge and twist are ``h`` and ``theta`` at ``eta`` (least squares),
    and the largest misfit relative to the fields' size."""
    N = model.state_matrix(eta)
    A = np.vstack([N[:, IDX["h"]], N[:, IDX["theta"]]])
    b = np.concatenate([h, theta])
    q = np.linalg.lstsq(A, b, rcond=None)[0]
    return q, np.max(np.abs(A @ q - b)) / np.max(np.abs(b))


@pytest.mark.parametrize("wing", [goland(), plate(30.0)], ids=["beam", "plate"])
def test_mass_matrix_is_the_kinetic_energy_of_a_known_motion(wing):
    """q^T M q for h = a eta^2, theta = b eta^2 (in every layout's space) is the closed-form integral
    l int (m h^2 - 2 S h theta + I theta^2) d eta of the section's m, S, I plus the store's
    m_s [(h - E_p theta)^2 + K_p^2 theta^2] at its station (unswept: the store pitches with theta).
    Measured agreement 1e-15; the store holds 10 % (beam) and 13 % (plate) of the energy."""
    store = Store(0.6, 0.3 * wing.mass, 0.2, 0.4)
    model = GalerkinModel(wing.with_(stores=(store,)), Discretization(4))
    a, b = 0.01, 0.02
    eta = np.linspace(0, 1, 31)
    q, misfit = coefficients(model, eta, a * eta**2, b * eta**2)
    assert misfit < 1e-12
    section = wing.section.mass(wing.chord)
    m, S, I = section[IDX["h"], IDX["h"]], -section[IDX["h"], IDX["theta"]], section[IDX["theta"], IDX["theta"]]
    own = wing.semispan * (m * a**2 - 2 * S * a * b + I * b**2) / 5
    e = store.cg_offset * wing.chord
    carried = store.mass * ((a - e * b) ** 2 + (store.radius_of_gyration * b) ** 2) * store.position**4
    assert q @ model.M @ q == pytest.approx(own + carried, rel=1e-12)


@pytest.mark.parametrize("wing", [goland(), goland(warping_stiffness=1e4).with_(warping="restrained"),
                                  plate(30.0), plate(-20.0, warping="free"), plate(45.0, shear=False)],
                         ids=["beam", "beam restrained", "plate", "plate free", "plate Kirchhoff"])
def test_stiffness_is_positive_definite_on_the_clamped_fields(wing):
    """The root conditions leave no rigid motion: K > 0 in every layout; M > 0 for a Kirchhoff section
    (every coordinate moves mass). Measured smallest/largest eigenvalue: 7e-8 or more."""
    for elements in ("stores", "single"):
        stored = wing.with_(stores=(Store(0.5, 0.2 * wing.mass, 0.1, 0.3),))
        model = GalerkinModel(stored, Discretization(6, elements=elements))
        k = np.linalg.eigvalsh(model.K)
        assert k.min() > 1e-10 * k.max()
        if not wing.section.transverse_shear:
            mu = np.linalg.eigvalsh(model.M)
            assert mu.min() > 1e-10 * mu.max()


@pytest.mark.parametrize("station", [0.4, 1.0])
def test_a_point_force_and_torque_at_a_store_give_the_exact_coupled_cantilever(station):
    """Static: a force P and a torque T at x = a on the uniform beam with bending-twist coupling K.
    Statics give the moment P (a - x) and the torque T inboard of a, nothing outboard; with
    EI h'' + K theta' = moment, K h'' + GJ theta' = torque the deflection is a piecewise cubic and the
    twist piecewise linear, which the element layout (a break at the store) holds exactly, at the tip
    PL^3/3EI* and TL/GJ*. The single polynomial cannot kink at an interior station (measured error
    0.45 % in h at 4 terms), but is exact for tip loads."""
    K = 0.3 * np.sqrt(EI * GJ)
    wing = goland(coupling_stiffness=K).with_(stores=(Store(station, 100.0),))
    a, P, T = station * L, 1000.0, 500.0
    eta = np.linspace(0, 1, 41)
    x = eta * L
    E = EI - K**2 / GJ
    A, B = P / E, -K / GJ * T / E  # h'' = A (a - x) + B inboard of a
    h = np.where(x < a, A * (a * x**2 / 2 - x**3 / 6) + B * x**2 / 2,
                 A * a**3 / 3 + B * a**2 / 2 + (A * a**2 / 2 + B * a) * (x - a))
    xi = np.minimum(x, a)
    theta = (T * xi - K * (A * (a * xi - xi**2 / 2) + B * xi)) / GJ
    if station == 1.0:
        assert h[-1] == pytest.approx(P * L**3 / (3 * E) - K * T * L**2 / (2 * GJ * E), rel=1e-14)
        assert theta[-1] == pytest.approx(T * L / (GJ - K**2 / EI) - K * P * L**2 / (2 * GJ * E), rel=1e-14)
    for elements in ("stores", "single"):
        model = GalerkinModel(wing, Discretization(4, elements=elements))
        N = model.state_matrix([station])[0]
        fields = model.fields_at(np.linalg.solve(model.K, P * N[IDX["h"]] + T * N[IDX["theta"]]), eta)
        error = max(np.max(np.abs(fields["h"] - h)) / np.max(np.abs(h)),
                    np.max(np.abs(fields["theta"] - theta)) / np.max(np.abs(theta)))
        if elements == "stores" or station == 1.0:
            assert error < 1e-12  # measured 2e-15
        else:
            assert error > 1e-3


@pytest.mark.parametrize("wing", [goland(), plate(30.0), plate(20.0, warping="free", shear=False)],
                         ids=["beam", "plate", "plate Kirchhoff free"])
def test_one_element_spans_the_single_polynomial(wing):
    """A clean wing is one element, whose space is the paper's single polynomial in either basis: the
    same frequencies (measured: 1e-13 Legendre, 1e-11 monomial at 5 terms, the monomials' conditioning)."""
    layouts = [Discretization(5), Discretization(5, elements="single"), Discretization(5, "monomial", "single")]
    element, legendre, monomial = (natural_frequencies(wing, d)[:6] for d in layouts)
    np.testing.assert_allclose(element, legendre, rtol=1e-11)
    np.testing.assert_allclose(monomial, legendre, rtol=1e-9)


def test_the_element_layout_converges_exponentially_with_an_interior_store():
    """Against the exact transfer-matrix frequencies: every two terms gain at least 100 times (measured
    1900-9100 times on the fourth mode from 3 to 8 terms); 8 terms reach 1e-12. (20 points bracket the
    four roots, 44-303 rad/s, one each.)"""
    base = goland()
    wing = base.with_(stores=(Store(0.5, 0.3 * base.mass, 0.1, 0.37),))
    exact = ExactWing(wing, Flow(density=0.0)).natural_frequencies(4, omega_max=320.0, points=20)
    errors = np.array([np.abs(natural_frequencies(wing, Discretization(n))[:4] * 2 * np.pi / exact - 1)
                       for n in range(3, 9)])
    assert np.all(errors[2:, 3] < 1e-2 * errors[:-2, 3])
    assert np.max(errors[-1]) < 1e-12


def test_element_breaks_are_the_stations_of_stores_with_mass():
    stores = (Store(0.7, 10.0), Store(0.3, 5.0), Store(0.3 + 1e-12, 1.0), Store(0.5, 0.0), Store(1.0, 3.0))
    np.testing.assert_array_equal(element_breaks(goland().with_(stores=stores)), [0.0, 0.3, 0.7, 1.0])


def test_the_layout_caches_hold_what_each_wing_would_compute():
    """The condensation's coordinate split, a store's state matrix and the span grid's are cached by layout: read-only,
    equal to the uncached computation, and another station or another layout is another entry."""
    from wingaero.galerkin import _coordinate_split, _split, state_matrix_of
    model = GalerkinModel(plate(30.0), Discretization(8))
    blocks = tuple((model.block(f).start, model.block(f).stop) for f in ("h", "theta"))
    cached = _coordinate_split(model.ndof, blocks)
    fresh = _split(np.hstack([np.eye(model.ndof)[:, a:b] for a, b in blocks]))
    for c, f in zip(cached, fresh):
        np.testing.assert_array_equal(c, f)
        assert not c.flags.writeable
    bases = tuple(model.bases.items())
    for eta in (0.3, 0.7):
        N = model.station_state(eta)
        np.testing.assert_array_equal(N, state_matrix_of(bases, model.wing.semispan, True, [eta])[0])
        assert not N.flags.writeable
    assert not np.array_equal(model.station_state(0.3), model.station_state(0.7))
    finer = GalerkinModel(plate(30.0), Discretization(10))
    assert finer.station_state(0.3).shape != model.station_state(0.3).shape
    q = np.random.default_rng(0).standard_normal(model.ndof)
    for name, field in model.fields_on_span(q, 11).items():
        np.testing.assert_array_equal(field, model.fields_at(q, np.linspace(0, 1, 11))[name])
