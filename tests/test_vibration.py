import numpy as np
import pytest

from wingaero.galerkin import Discretization
from wingaero.section import BeamSection
from wingaero.vibration import natural_frequencies, vibration_dataset
from wingaero.wing import Store, Wing

from conftest import GOLAND, plate

L, EI, GJ, M, I = 6.096, 9.77e6, 0.987e6, 35.71, 8.64
BETA_L = np.array([1.875104, 4.694091, 7.854757])


def uncoupled():
    return Wing(L, 1.8288, BeamSection(**{**GOLAND, "center_of_gravity": GOLAND["elastic_axis"]}))


def test_uniform_cantilever_bending_and_torsion_exact():
    """Reference README section 3: (beta l)^2 sqrt(EI/(m l^4)) and (2n-1) pi/(2l) sqrt(GJ/I)."""
    f = natural_frequencies(uncoupled(), Discretization(12)) * 2 * np.pi
    bending = BETA_L**2 * np.sqrt(EI / (M * L**4))
    torsion = (2 * np.arange(1, 5) - 1) * np.pi / (2 * L) * np.sqrt(GJ / I)
    expected = np.sort(np.concatenate([bending, torsion]))[:6]
    # beta l is given to 7 digits: 1e-6 relative is the accuracy of the reference itself
    np.testing.assert_allclose(f[:6], expected, rtol=2e-6)


@pytest.mark.parametrize("basis", ["legendre", "monomial"])
def test_ritz_frequencies_never_increase_with_terms(basis):
    previous = None
    for n in range(2, 11 if basis == "legendre" else 8):
        f = natural_frequencies(plate(30.0), Discretization(n, basis, "single"))[:4]
        if previous is not None:
            assert np.all(f <= previous * (1 + 1e-11))
        previous = f


def test_convergence_of_third_bending_mode():
    exact = BETA_L[2] ** 2 * np.sqrt(EI / (M * L**4))
    stiff = uncoupled()
    stiff = stiff.with_(section=BeamSection(**{**GOLAND, "center_of_gravity": 0.33, "torsional_stiffness": 1e4 * GJ}))
    errors = [abs(natural_frequencies(stiff, Discretization(n))[2] * 2 * np.pi / exact - 1) for n in (4, 6, 8)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-5


def test_goland_coupled_frequencies(goland):
    """Reference README section 1: 48.15, 95.70, 243.7 rad/s (given to 4 digits)."""
    omega = natural_frequencies(goland, Discretization(8))[:3] * 2 * np.pi
    np.testing.assert_allclose(omega, [48.15, 95.70, 243.7], atol=0.006, rtol=2e-4)


def test_zero_mass_store_changes_nothing(goland):
    base = natural_frequencies(goland)
    with_store = natural_frequencies(goland.with_(stores=(Store(0.7, 0.0, 0.3, 0.5),)))
    np.testing.assert_allclose(with_store, base, rtol=1e-12)


def test_store_near_root_changes_nothing_in_the_limit(goland):
    base = natural_frequencies(goland)[:5]
    changes = [np.max(np.abs(natural_frequencies(goland.with_(stores=(Store(eta, 50.0, 0.2, 0.4),)))[:5] / base - 1))
               for eta in (1e-2, 1e-4)]
    assert changes[1] < 1e-6 and changes[1] < changes[0]


def test_store_mass_lowers_every_frequency(goland):
    base = natural_frequencies(goland)[:5]
    heavy = natural_frequencies(goland.with_(stores=(Store(1.0, 0.1 * goland.mass, 0.0, 0.3),)))[:5]
    assert np.all(heavy < base)


@pytest.mark.parametrize("sweep", [0.0, 30.0])
def test_clean_plate_is_even_in_ply_angle_and_offset_store_is_not(sweep):
    """Mirroring the fibres mirrors a clean wing's structure: the same frequencies at any sweep. A store
    offset along the chord breaks the mirror."""
    for angle in (15.0, 40.0):
        plus = natural_frequencies(plate(angle, sweep=sweep))[:3]
        minus = natural_frequencies(plate(-angle, sweep=sweep))[:3]
        np.testing.assert_allclose(plus, minus, rtol=1e-10)
    store = (Store(1.0, 0.1 * plate().mass, -0.4, 0.1),)
    plus = natural_frequencies(plate(20.0, stores=store, sweep=sweep))[:3]
    minus = natural_frequencies(plate(-20.0, stores=store, sweep=sweep))[:3]
    assert np.max(np.abs(plus / minus - 1)) > 1e-3  # measured 0.058 unswept, 0.038 at 30 deg


@pytest.mark.parametrize("sweep", [-40.0, 30.0])
def test_sweep_leaves_a_clean_wing_in_vacuo_unchanged(sweep):
    """The wing is a beam along its own (swept) axis with its chord normal to it: in vacuo only a store,
    aligned with the flow, sees the sweep (measured: equal to the last bit)."""
    for wing in (plate(30.0), Wing(L, 1.8288, BeamSection(**GOLAND))):
        np.testing.assert_allclose(natural_frequencies(wing.with_(sweep=sweep))[:5],
                                   natural_frequencies(wing)[:5], rtol=1e-12)


def _tip_body_frequencies(mass, offset, inertia, count=2):
    """Bending frequencies [rad/s] of the uniform cantilever (EI, M, L) carrying a rigid body at its tip
    whose CG lies ``offset`` [m] outboard of the tip on the beam's axis, with pitch inertia ``inertia``
    [kg m^2] about its CG.

    W = A (cos - cosh) + B (sin - sinh) of beta x meets the root conditions; with
    T = 1/2 omega^2 [int M W^2 + mass (W + e W')^2 + J W'^2] and U = 1/2 int EI W''^2 the tip conditions are
    EI W'' = omega^2 [mass e (W + e W') + J W'] and -EI W''' = omega^2 mass (W + e W').
    """
    from scipy.optimize import brentq

    def det(bl):
        b = bl / L
        w2, e = b**4 * EI / M, offset
        c, s, ch, sh = np.cos(bl), np.sin(bl), np.cosh(bl), np.sinh(bl)
        W, W1 = np.array([c - ch, s - sh]), b * np.array([-s - sh, c - ch])
        W2, W3 = b**2 * np.array([-c - ch, -s - sh]), b**3 * np.array([s - sh, -c - ch])
        return np.linalg.det([EI * W2 - w2 * (mass * e * (W + e * W1) + inertia * W1),
                              -EI * W3 - w2 * mass * (W + e * W1)])
    grid = np.linspace(0.3, 12.0, 2000)
    d = np.array([det(x) for x in grid])
    roots = [brentq(det, grid[i], grid[i + 1], xtol=1e-14) for i in np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))]
    return np.array(roots[:count]) ** 2 * np.sqrt(EI / (M * L**4))


@pytest.mark.parametrize("sweep", [30.0, -30.0])
def test_store_on_a_swept_torsionally_rigid_wing_is_a_body_offset_along_the_span(sweep):
    """A store's CG E_p aft of the elastic axis, streamwise, lies E_p sin(Lambda) outboard along a swept-back
    axis (inboard when swept forward), and the store pitches with the bending slope, p = -h' sin(Lambda),
    when the wing cannot twist. So a tip store on a torsionally rigid, uncoupled beam is a rigid body
    e = E_p sin(Lambda) beyond the tip with pitch inertia m K_p^2 sin^2(Lambda): a closed-form problem.

    GJ is 1e8 times Goland's: the twist left changes the frequencies by O(1/GJ) (measured: 1.2e-6 at 1e6
    times, 1.2e-8 at 1e8); the sign of the sweep moves the body across the tip and the frequencies by 9-21 %.
    """
    rigid = BeamSection(**{**GOLAND, "center_of_gravity": GOLAND["elastic_axis"], "torsional_stiffness": 1e8 * GJ})
    wing = Wing(L, 1.8288, rigid, sweep=sweep)
    mass, eps, kp = 0.3 * wing.mass, 0.4, 0.5
    omega = natural_frequencies(wing.with_(stores=(Store(1.0, mass, eps, kp),)), Discretization(10))[:2] * 2 * np.pi
    s = np.sin(np.radians(sweep))
    np.testing.assert_allclose(omega, _tip_body_frequencies(mass, eps * wing.chord * s, mass * (kp * s) ** 2),
                               rtol=1e-7)


def test_tip_mass_frequency_equation():
    """Reference README section 3: 1 + cos cosh + (M/ml) bl (cos sinh - sin cosh) = 0."""
    from scipy.optimize import brentq
    ratio = 0.3
    wing = uncoupled().with_(stores=(Store(1.0, ratio * M * L),))
    f = natural_frequencies(wing, Discretization(14)) * 2 * np.pi

    def char(x):
        return 1 + np.cos(x) * np.cosh(x) + ratio * x * (np.cos(x) * np.sinh(x) - np.sin(x) * np.cosh(x))
    bl = brentq(char, 0.5, 2.0)
    assert f[0] == pytest.approx(bl**2 * np.sqrt(EI / (M * L**4)), rel=1e-8)


def test_vibration_dataset_has_units_and_shapes(goland):
    ds = vibration_dataset(goland, count=4)
    assert ds.sizes["mode"] == 4 and "eta" in ds.dims
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    assert float(np.abs(ds.h.isel(eta=0)).max()) < 1e-14
    assert np.all(np.isfinite(ds.to_array().values))


def test_monomial_basis_at_high_order_warns_then_refuses_naming_the_fix():
    with pytest.warns(RuntimeWarning, match="legendre"):
        with pytest.raises(ValueError, match="solution.terms.*legendre"):
            natural_frequencies(plate(30.0), Discretization(14, "monomial", "single"))
    with pytest.warns(RuntimeWarning, match="legendre"):  # 8 monomials, Kirchhoff: warned, still answered
        f = natural_frequencies(plate(30.0, shear=False), Discretization(8, "monomial", "single"))[:3]
    np.testing.assert_allclose(f, natural_frequencies(plate(30.0, shear=False), Discretization(8))[:3], rtol=1e-8)
    assert np.all(np.isfinite(natural_frequencies(plate(30.0), Discretization(14, "legendre"))))
