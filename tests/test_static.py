import numpy as np
import pytest

from wingaero.aerodynamics import Flow
from wingaero.galerkin import Discretization, GalerkinModel
from wingaero.section import BeamSection
from wingaero.static import divergence_pressure, divergence_speed, static_response
from wingaero.wing import STANDARD_GRAVITY, Store, Wing

from conftest import GOLAND, plate

L, C, EI, GJ = 6.096, 1.8288, 9.77e6, 0.987e6
E_ARM = (0.33 - 0.25) * C


def test_straight_wing_torsional_divergence_closed_form(goland):
    """q_D = (pi/2)^2 GJ / (e c a0 l^2), reference README section 1 (V_D ~ 252 m/s)."""
    qD = divergence_pressure(GalerkinModel(goland, Discretization(8)), Flow())
    exact = (np.pi / 2) ** 2 * GJ / (E_ARM * C * 2 * np.pi * L**2)
    assert qD == pytest.approx(exact, rel=1e-9)
    assert divergence_speed(qD, 1.225, 0.0) == pytest.approx(252.28, abs=0.01)


@pytest.mark.parametrize("sweep", [-15.0, -30.0, -45.0])
def test_forward_swept_torsionally_inert_wing_matches_diederich_budiansky(sweep):
    """EA at the aerodynamic centre: no aerodynamic torque, bending divergence at 6.3297."""
    wing = Wing(L, C, BeamSection(**GOLAND), sweep=sweep)
    flow = Flow(aerodynamic_center=0.33)
    qn = divergence_pressure(GalerkinModel(wing, Discretization(12)), flow)
    parameter = qn * C * 2 * np.pi * abs(np.tan(np.radians(sweep))) * L**3 / EI
    assert parameter == pytest.approx(6.3297, abs=1e-4)


def test_swept_back_wing_diverges_later_or_never(goland):
    straight = divergence_pressure(GalerkinModel(goland), Flow())
    for sweep in (10.0, 30.0, 60.0):
        q = divergence_pressure(GalerkinModel(goland.with_(sweep=sweep)), Flow())
        assert q is None or q > straight
    assert divergence_pressure(GalerkinModel(goland.with_(sweep=60.0)), Flow()) is None


def test_stores_do_not_change_divergence():
    clean = plate(20.0, sweep=-20.0)
    loaded = clean.with_(stores=(Store(0.5, 0.3 * clean.mass, -0.4, 0.2), Store(1.0, 0.1 * clean.mass, -0.4, 0.2)))
    # by construction (no store term in K or A_s); the element break at the store changes the trial
    # space, so the two agree to the discretization error: measured 1e-8 at 16 terms, 3e-11 (round-off)
    # at 24
    assert divergence_pressure(GalerkinModel(loaded, Discretization(24)), Flow()) == pytest.approx(
        divergence_pressure(GalerkinModel(clean, Discretization(24)), Flow()), rel=1e-9)


def test_rigid_incidence_twist_closed_form(goland):
    """GJ theta'' + q c e a0 (alpha + theta) = 0: theta = alpha (cos(lam (l - y)) / cos(lam l) - 1)."""
    flow = Flow()
    speed = 150.0
    q = 0.5 * 1.225 * speed**2
    ds = static_response(GalerkinModel(goland.with_(section=BeamSection(**{**GOLAND, "mass_per_length": 1e-9,
                                                                          "pitch_inertia": 1e-9})),
                                       Discretization(12)), flow, speed, angle_of_attack=0.01)
    lam = np.sqrt(q * C * E_ARM * 2 * np.pi / GJ)
    y = ds.eta.values * L
    np.testing.assert_allclose(ds.theta.values, 0.01 * (np.cos(lam * (L - y)) / np.cos(lam * L) - 1), atol=1e-9)


def test_weight_of_tip_store_and_wing_deflects_the_tip():
    """Cantilever tip deflection: -g (M l^3 / (3 EI) + m l^4 / (8 EI)), CG on the elastic axis."""
    sec = BeamSection(**{**GOLAND, "center_of_gravity": 0.33})
    mass = 100.0
    wing = Wing(L, C, sec, stores=(Store(1.0, mass),))
    ds = static_response(GalerkinModel(wing), Flow(), 0.0)
    expected = -STANDARD_GRAVITY * (mass * L**3 / (3 * EI) + 35.71 * L**4 / (8 * EI))
    assert float(ds.h.isel(eta=-1)) == pytest.approx(expected, rel=1e-10)


def test_static_response_beyond_divergence_is_an_error(goland):
    with pytest.raises(ValueError, match="speed"):
        static_response(GalerkinModel(goland), Flow(), 300.0, angle_of_attack=0.01)


def test_the_shear_wings_fig2_root_is_a_converged_boundary_layer_far_beyond_flight():
    """The straight shear-deformable paper wing at phi = 30 deg has a real divergence root that settles with the
    terms (measured: 24 vs 32 terms 2.1e-4; 16 vs 24 5.1 %) with 90-96 % of its strain energy within 5 % of the
    span of the root, at ~72 km/s: a property of the equations, reported as none below any flight search limit."""
    from wingaero.paper import load_paper_case
    from wingaero.studies.figures import divergence_root_study
    case = load_paper_case()
    coarse, fine, finest = divergence_root_study(case, 30.0, (16, 24, 32))
    assert abs(finest.dynamic_pressure / fine.dynamic_pressure - 1) < 1e-3 < abs(fine.dynamic_pressure / coarse.dynamic_pressure - 1)
    assert all(r.root_layer_share > 0.85 for r in (coarse, fine, finest))
    assert finest.speed > 50 * case.max_speed
