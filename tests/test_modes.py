"""Names of mode shapes (wingaero.modes): on shapes whose character is known."""
import numpy as np
import pytest

from wingaero.analysis import analyze
from wingaero.cases import load_case
from wingaero.galerkin import Discretization, GalerkinModel
from wingaero.materials import GRAPHITE_EPOXY, Ply
from wingaero.modes import DOMINANT, bending_share, mode_labels, nodes, ordinal
from wingaero.section import BeamSection, LaminateSection
from wingaero.vibration import modes
from wingaero.wing import Wing


def _labels(wing, count=6):
    model = GalerkinModel(wing, Discretization(14))
    omega, q = modes(model)
    return omega[:count], mode_labels(model, q[:, :count]), bending_share(model, q[:, :count])


def test_ordinals_and_nodes():
    assert [ordinal(n) for n in (1, 2, 3, 4, 11, 12, 13, 21, 22, 101)] == \
        ["1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "101st"]
    eta = np.linspace(0, 1, 401)
    assert nodes(eta**2) == 0 and nodes(np.sin(2 * np.pi * eta)) == 1  # the clamped root's zero is not a node
    assert nodes(np.sin(3 * np.pi * eta + 0.1)) == 3


def test_a_decoupled_beam_has_pure_modes_in_the_order_of_its_exact_frequencies():
    """K = 0 and the centre of gravity on the elastic axis: every mode is pure bending (share 1) or pure
    torsion (share 0), and the n-th of each kind comes where the exact cantilever frequencies put it."""
    EI, GJ, m, I, l = 2.0e5, 3.0e4, 10.0, 0.6, 4.0
    section = BeamSection(EI, GJ, m, 0.4, 0.4, I)
    omega, labels, share = _labels(Wing(l, 0.5, section), 7)
    bending = np.array([1.8751041, 4.6940911, 7.8547574, 10.9955407, 14.1371684]) ** 2 * np.sqrt(EI / (m * l**4))
    torsion = (2 * np.arange(1, 6) - 1) * np.pi / 2 * np.sqrt(GJ / (I * l**2))
    exact = sorted([(w, f"{ordinal(n + 1)} bending") for n, w in enumerate(bending)]
                   + [(w, f"{ordinal(n + 1)} torsion") for n, w in enumerate(torsion)])[:7]
    assert np.allclose(omega, [w for w, _ in exact], rtol=1e-6)
    assert labels == [name for _, name in exact]
    assert set(labels) >= {"1st torsion", "2nd torsion", "3rd bending"}  # the order by nodes is exercised
    assert np.allclose(share, [1.0 if "bending" in n else 0.0 for n in labels], atol=1e-12)


def test_a_strongly_coupled_laminate_is_named_coupled_and_an_orthotropic_one_is_not():
    """A single 30 deg ply couples bending and twist through D26 (its first three modes hold 61 % of their
    uncoupled strain energy in bending, measured); the same ply at 0 deg (D26 = 0) has a pure 1st bending."""
    def plate(angle):
        return Wing(3.0, 1.0, LaminateSection((Ply(GRAPHITE_EPOXY, angle, 0.03),)), warping="restrained")
    _, labels, share = _labels(plate(30.0), 3)
    assert labels == ["coupled bending–torsion"] * 3
    assert np.all((share > 1 - DOMINANT) & (share < DOMINANT))
    _, labels, share = _labels(plate(0.0), 2)
    assert labels[0] == "1st bending" and share[0] == pytest.approx(1.0, abs=1e-12)
    assert labels[1] == "2nd bending"  # below its 1st torsion (measured)


def test_goland_flutters_in_its_first_torsion_branch():
    res = analyze(load_case("goland")).to_json()
    assert res["mode_labels"][:2] == ["1st bending", "1st torsion"]
    assert len(res["mode_labels"]) == len(res["natural_frequencies_hz"])
    assert res["flutter_mode"] == 2 and res["flutter_mode_label"] == "1st torsion"


def test_no_flutter_has_no_flutter_label():
    case = load_case("goland")
    from dataclasses import replace
    res = analyze(replace(case, max_speed=100.0)).to_json()
    assert res["flutter_speed_m_s"] is None and res["flutter_mode_label"] is None


def test_labels_do_not_move_with_the_discretization():
    """A name is read from a converged shape: 12 and 18 terms per field name the same eight modes."""
    for name in ("goland", "graphite-epoxy-plate", "paper-wing"):
        wing = load_case(name).wing
        names = [mode_labels(m, modes(m)[1][:, :8]) for m in (GalerkinModel(wing, Discretization(n)) for n in (12, 18))]
        assert names[0] == names[1], name


def test_certified_labels_and_the_sweep_dataset_carry_the_same_names():
    from wingaero.cases import read_case_data
    from wingaero.engine import Engine
    from wingaero.modes import certified_mode_labels
    from wingaero.sweep import parse_vary, sweep
    assert certified_mode_labels(load_case("goland").wing, 3) == analyze(load_case("goland")).to_json()["mode_labels"][:3]
    data = read_case_data("goland")
    ds = sweep(data, [parse_vary("flow.density=0.6,1.225", data)], Engine(1))
    assert list(ds.flutter_mode_label.values) == ["1st torsion", "1st torsion"]
    assert list(ds.mode_label.values[0]) == ["1st bending", "1st torsion", "coupled bending–torsion"]
