"""Property-based tests (hypothesis) of invariants of the structural and aeroelastic model."""
import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st

from wingaero.galerkin import Discretization, GalerkinModel
from wingaero.materials import GRAPHITE_EPOXY, Ply
from wingaero.section import BeamSection, LaminateSection
from wingaero.vibration import natural_frequencies
from wingaero.wing import Store, Wing

# derandomize: CI sees the same examples on every run (a failure is reproducible, never flaky)
SETTINGS = settings(max_examples=25, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])
# a light plate carrying a heavy store is ill-conditioned: 1e-7 allows its round-off,
# while a wrong store model would change frequencies at the 1e-2 level
STORE_RTOL = 1e-7


@st.composite
def beam_wings(draw):
    EI = draw(st.floats(1e4, 1e8))
    GJ = draw(st.floats(1e3, 1e7))
    ea = draw(st.floats(0.2, 0.5))
    cg = ea + draw(st.floats(-0.1, 0.2))
    m, chord = draw(st.floats(1.0, 100.0)), draw(st.floats(0.3, 3.0))
    # pitch inertia about the EA: parallel-axis part plus a radius of gyration about the CG
    inertia = m * chord**2 * ((cg - ea) ** 2 + draw(st.floats(0.05, 0.3)) ** 2)
    sec = BeamSection(EI, GJ, m, ea, cg, inertia, coupling_stiffness=draw(st.floats(-0.8, 0.8)) * np.sqrt(EI * GJ))
    return Wing(draw(st.floats(1.0, 20.0)), chord, sec, sweep=draw(st.floats(-50, 50)))


@st.composite
def plate_wings(draw):
    plies = tuple(Ply(GRAPHITE_EPOXY, draw(st.floats(-90, 90)), draw(st.floats(0.002, 0.01)))
                  for _ in range(draw(st.integers(1, 3))))
    sec = LaminateSection(plies, transverse_shear=draw(st.booleans()))
    stores = tuple(Store(draw(st.floats(0.05, 1.0)), draw(st.floats(0.0, 50.0)), draw(st.floats(-0.5, 0.5)),
                         draw(st.floats(0.0, 0.5))) for _ in range(draw(st.integers(0, 2))))
    return Wing(draw(st.floats(1.0, 6.0)), draw(st.floats(0.3, 1.5)), sec, sweep=draw(st.floats(-50, 50)),
                stores=stores, warping=draw(st.sampled_from(["free", "restrained"])))


@SETTINGS
@given(st.one_of(beam_wings(), plate_wings()))
def test_matrices_symmetric_and_stiffness_positive_definite(wing):
    """The energies are quadratic forms: the section's stiffness and mass and each store's mass matrix
    come out symmetric from their own formulas (the assembled K and M are symmetrised afterwards, so
    they are checked here, before that step), and K is positive definite on the admissible functions."""
    C = wing.section.strains(wing.chord)[1]
    Ms = wing.section.mass(wing.chord)
    assert np.allclose(C, C.T, rtol=0, atol=1e-12 * np.abs(C).max())
    assert np.allclose(Ms, Ms.T, rtol=0, atol=1e-12 * np.abs(Ms).max())
    for store in wing.stores:
        S = store.mass_matrix(wing.sweep, wing.chord)
        assert np.allclose(S, S.T, rtol=0, atol=1e-12 * max(np.abs(S).max(), 1e-300))
    model = GalerkinModel(wing, Discretization(5))
    np.linalg.cholesky(model.K)
    assert np.linalg.eigvalsh(model.M).min() > -1e-10 * np.abs(model.M).max()


@SETTINGS
@given(beam_wings(), st.floats(0.1, 10.0))
def test_frequencies_scale_with_the_square_root_of_stiffness(wing, factor):
    s = wing.section
    stiffer = BeamSection(s.bending_stiffness * factor, s.torsional_stiffness * factor, s.mass_per_length,
                          s.elastic_axis, s.center_of_gravity, s.pitch_inertia, s.coupling_stiffness * factor)
    f0 = natural_frequencies(wing, Discretization(5))[:4]
    f1 = natural_frequencies(wing.with_(section=stiffer), Discretization(5))[:4]
    np.testing.assert_allclose(f1, f0 * np.sqrt(factor), rtol=1e-8)


@SETTINGS
@given(beam_wings())
def test_unit_change_leaves_frequencies_unchanged(wing):
    """Lengths in decimetres: EI [N dm^2] x 1e2, m [kg/dm] x 1e-1, I [kg dm] x 10 (EA, CG are fractions)."""
    s, k = wing.section, 10.0
    mm = BeamSection(s.bending_stiffness * k**2, s.torsional_stiffness * k**2, s.mass_per_length / k,
                     s.elastic_axis, s.center_of_gravity, s.pitch_inertia * k, s.coupling_stiffness * k**2)
    scaled = Wing(wing.semispan * k, wing.chord * k, mm, sweep=wing.sweep)
    # N = kg m s^-2 = 10 kg dm s^-2: stiffness in kg dm^3 s^-2 is another factor 10
    mm = BeamSection(mm.bending_stiffness * k, mm.torsional_stiffness * k, mm.mass_per_length, mm.elastic_axis,
                     mm.center_of_gravity, mm.pitch_inertia, mm.coupling_stiffness * k)
    np.testing.assert_allclose(natural_frequencies(scaled.with_(section=mm), Discretization(5))[:4],
                               natural_frequencies(wing, Discretization(5))[:4], rtol=1e-8)


@SETTINGS
@given(plate_wings(), st.floats(0.05, 1.0), st.floats(-0.5, 0.5), st.floats(0.0, 0.5))
def test_zero_mass_store_is_a_no_op(wing, eta, eps, kp):
    base = natural_frequencies(wing, Discretization(4))[:5]
    np.testing.assert_allclose(natural_frequencies(wing.with_(stores=wing.stores + (Store(eta, 0.0, eps, kp),)),
                                                   Discretization(4))[:5], base, rtol=STORE_RTOL)


@SETTINGS
@given(plate_wings(), st.floats(0.05, 1.0), st.floats(1.0, 50.0), st.floats(-0.5, 0.5), st.floats(0.0, 0.5))
def test_splitting_a_store_in_halves_changes_nothing(wing, eta, mass, eps, kp):
    one = wing.with_(stores=(Store(eta, mass, eps, kp),))
    two = wing.with_(stores=(Store(eta, mass / 2, eps, kp), Store(eta, mass / 2, eps, kp)))
    np.testing.assert_allclose(natural_frequencies(two, Discretization(4))[:5],
                               natural_frequencies(one, Discretization(4))[:5], rtol=STORE_RTOL)


@SETTINGS
@given(plate_wings())
def test_ritz_frequencies_non_increasing_in_terms(wing):
    f = [natural_frequencies(wing, Discretization(n))[:3] for n in (3, 4, 6)]
    assert np.all(f[1] <= f[0] * (1 + 1e-9)) and np.all(f[2] <= f[1] * (1 + 1e-9))
