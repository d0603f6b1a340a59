"""The doublet lattice (wingaero.lattice): lifting-surface values, mesh convergence, the strip-theory limit."""
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from wingaero.aerodynamics import Flow, StripTheory, operator, strip_coefficients, theodorsen
from wingaero.analysis import analyze
from wingaero.cases import CaseError, parse_case, read_case_data
from wingaero import lattice
from wingaero.galerkin import Discretization, FieldBasis, GalerkinModel, state_matrix_of
from wingaero.lattice import PANEL_LEVELS, DoubletLattice, lift_slope, steady_matrix
from wingaero.paper import load_paper_case
from wingaero.section import IDX
from wingaero.static import static_aero_matrix


def tuck(AR):
    """Tuck (1993): his fit, for large aspect ratio, to his accurate solutions of the lifting-surface equation for
    the flat rectangular wing (as transcribed in E. Branlard's welib, ``welib/airfoils/..`` CLalpha_models)."""
    return 2 * np.pi - np.pi / AR * (np.log(AR) + 2.5620) + 1.404 / AR**2 * (np.log(AR) + 3.645)


@pytest.mark.parametrize("AR,tol", [(4, 4e-3), (6, 5e-4), (8, 2e-4)])
def test_lift_slope_matches_lifting_surface(AR, tol):
    """The steady lattice's dC_L/dalpha against Tuck's fit; measured 3.4e-3, 3.6e-4 and 6e-5 at (8, 24) panels, the
    fit's own error growing as AR falls (it is an expansion in 1/AR; at AR 2 it gives 2.69, far from any
    lifting-surface value, so AR 2 is checked for convergence alone)."""
    assert lift_slope(AR, (8, 24)) == pytest.approx(tuck(AR), rel=tol)


@pytest.mark.parametrize("AR", [2, 4, 6, 8])
def test_lift_slope_converges_with_panels(AR):
    """Doubling both panel counts from (8, 12) moves the slope by less than 5e-4 (measured <= 2.6e-4), and it
    rises monotonically toward the limit."""
    coarse, fine = lift_slope(AR, (8, 12)), lift_slope(AR, (16, 24))
    assert abs(fine - coarse) <= 5e-4 * fine
    assert lift_slope(AR, (4, 12)) < coarse < fine


def _rigid_wing(semispan, x_ea=0.4):
    """A model whose two coordinates are the rigid plunge h = 1 and pitch theta = 1 along the whole span: one
    constant (degree-0) trial function of each field."""
    wing = SimpleNamespace(semispan=semispan, chord=1.0, semichord=0.5, sweep_rad=0.0,
                           section=SimpleNamespace(elastic_axis=x_ea, transverse_shear=True))
    constant = FieldBasis([0.0, 1.0], 0, np.ones((1, 1)))
    model = SimpleNamespace(wing=wing, ndof=2, bases={"h": constant, "theta": constant})
    N = state_matrix_of(tuple(model.bases.items()), semispan, True, np.linspace(0, 1, 5))
    assert np.array_equal(N[:, [IDX["h"], IDX["theta"]]], np.broadcast_to(np.eye(2), (5, 2, 2)))
    return model


def _strip(model, k):
    """Strip theory's A(k) of the rigid wing (2 pi, Theodorsen), rows and columns (h, theta), at density 1."""
    wing = model.wing
    a, b = 2 * wing.section.elastic_axis - 1, wing.semichord
    nc, circ = strip_coefficients(np.array(k), a, a + 0.5, 0.5 - a, 0.0, theodorsen(k))
    return wing.semispan * np.pi * np.array([[b**2, b**3], [b**3, b**4]]) * (nc + circ)[:, [0, 2]]


def test_high_aspect_ratio_approaches_strip_theory():
    """Plunge and pitch of a rigid wing: the lattice's A(k) tends to strip theory's as the aspect ratio grows
    (every entry, real and imaginary part: the coupling's signs and scaling). Measured largest entry
    difference over the largest entry, AR 4 -> 16 at (4, 24) panels: 0.36 -> 0.10 at k = 0.1, 0.23 -> 0.07 at k = 0.5."""
    flow = Flow(density=1.0, aerodynamics="doublet-lattice", panels=(4, 24))
    k = np.array([0.1, 0.5])
    gaps = []
    for semispan in (2.0, 8.0):
        model = _rigid_wing(semispan)
        A, S = DoubletLattice(model, flow).matrix(k), np.stack([_strip(model, kk) for kk in k])
        gaps.append(np.max(np.abs(A - S), axis=(1, 2)) / np.max(np.abs(S), axis=(1, 2)))
    assert np.all(gaps[1] < 0.12) and np.all(gaps[1] < gaps[0] / 3)


@pytest.fixture(scope="module")
def paper_model():
    case = load_paper_case()
    wing = case.wing(30.0, sweep=15.0)
    flow = replace(case.flow, aerodynamics="doublet-lattice", panels=(6, 12))
    return GalerkinModel(wing, Discretization(8)), flow


def test_table_interpolation_and_steady_limit(paper_model):
    """The spline through every other table point predicts the rest within 1e-3 of the largest entry, and the
    table's k = 0 point is the steady lattice's matrix (the divergence's): k^2 A(k) -> rho b^2 / 2 cos^2 A_s."""
    model, flow = paper_model
    op = operator(model, flow)
    assert op.interpolation_error < 1e-3
    wing = model.wing
    expected = flow.density * wing.semichord**2 / 2 * steady_matrix(model, flow)
    np.testing.assert_allclose(op.term_matrices[0], expected, atol=1e-12 * np.abs(expected).max())
    assert np.array_equal(static_aero_matrix(model, flow), steady_matrix(model, flow))
    with pytest.raises(ValueError, match="doublet-lattice table"):
        op.matrix(np.array(op.k_max * 1.01))


def test_loads_reduce_like_the_coordinates(paper_model):
    """A consistency check of the loads shared by a layout: the loads on q = T a are T^T A(k) T of those on q (the
    pressures meet the shapes once a layout, the reduction comes after), and a second operator reuses them."""
    model, flow = paper_model
    T = np.random.default_rng(1).standard_normal((model.ndof, 5))
    full, reduced = DoubletLattice(model, flow), DoubletLattice(model, flow, T)
    expected = T.T @ full.term_matrices @ T
    np.testing.assert_allclose(reduced.term_matrices, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    assert np.array_equal(DoubletLattice(model, flow).term_matrices, full.term_matrices)


def test_cached_loads_are_those_of_the_wing_asked():
    """The loads shared by a layout are keyed by everything they depend on: each wing below differs from the first
    in one thing, and its loads computed after the others (the caches warm) equal those computed afresh."""
    from conftest import GOLAND, plate
    from wingaero.section import BeamSection
    from wingaero.wing import Store, Wing
    goland = Wing(6.096, 1.8288, BeamSection(**GOLAND))
    flow = Flow(aerodynamics="doublet-lattice", panels=(3, 8))
    wings = [goland, goland.with_(section=BeamSection(**{**GOLAND, "elastic_axis": 0.4})), goland.with_(chord=2.0),
             goland.with_(semispan=5.0), goland.with_(sweep=20.0),
             goland.with_(stores=(Store(0.5, 10.0, 0.0, 0.3),)), plate(), plate(shear=False)]
    cases = [(w, f, d) for w in wings for f in (flow, replace(flow, panels=(4, 8)))
             for d in (Discretization(6), Discretization(6, elements="single"))]
    warm = [DoubletLattice(GalerkinModel(w, d), f).term_matrices for w, f, d in cases]
    for (w, f, d), H in zip(cases, warm):
        lattice._layout_loads.cache_clear()
        lattice._panel_shapes.cache_clear()
        assert np.array_equal(DoubletLattice(GalerkinModel(w, d), f).term_matrices, H), (w, f.panels, d)
    # each variant is seen: every wing's loads differ on the element layout (the single polynomial has no break at
    # the store, which adds no load, so there the store's wing shares the first one's loads, rightly)
    elementwise = [H.tobytes() for (_, _, d), H in zip(cases, warm) if d.elements != "single"]
    assert len(set(elementwise)) == len(elementwise)


def test_strip_theory_is_the_default(paper_model):
    model, flow = paper_model
    assert Flow().aerodynamics == "strip" and isinstance(operator(model, replace(flow, aerodynamics="strip")), StripTheory)


@pytest.mark.parametrize("panels", [(0, 4), (4,), (4, 2.5), (4, 500)])
def test_bad_panels_are_refused(panels):
    with pytest.raises(ValueError, match="flow.panels"):
        Flow(aerodynamics="doublet-lattice", panels=panels)


def test_bad_model_is_refused():
    with pytest.raises(ValueError, match="flow.aerodynamics"):
        Flow(aerodynamics="panel")


# --- case files ------------------------------------------------------------------------------------------------

def _case_data(**flow):
    """The paper wing at 30 deg ply, 15 deg sweep, clean, with ``flow`` keys added."""
    data = read_case_data("paper-wing")
    del data["configurations"]
    data["section"]["plies"][0]["angle"] = -30.0
    data["geometry"]["sweep"] = 15.0
    data["flow"].update(flow)
    return data


def _error(data):
    with pytest.raises(CaseError) as info:
        parse_case(data)
    assert "\n" not in str(info.value)
    return str(info.value)


@pytest.mark.parametrize("flow,key", [({"aerodynamics": "panel"}, "flow.aerodynamics"),
                                      ({"aerodynamics": "doublet-lattice", "panels": [4]}, "flow.panels"),
                                      ({"aerodynamics": "doublet-lattice", "panels": [4, 0]}, "flow.panels"),
                                      ({"aerodynamics": "doublet-lattice", "panels": [4, 8.5]}, "flow.panels"),
                                      ({"aerodynamics": "doublet-lattice", "panels": "4x8"}, "flow.panels"),
                                      ({"aerodynamics": "doublet-lattice", "panel_tolerance": 0.5}, "flow.panel_tolerance"),
                                      ({"panels": [4, 8]}, "flow.panels"), ({"panel_tolerance": 1e-2}, "flow.panel_tolerance")])
def test_bad_lattice_keys_are_named(flow, key):
    assert _error(_case_data(**flow)).startswith(key + ":")


def test_supersonic_lattice_names_the_speed_of_sound():
    """A normal Mach number below 1 is a free-stream Mach number above 1 on a wing swept by 45 deg."""
    wing = load_paper_case().wing(30.0, sweep=45.0)
    flow = Flow(aerodynamics="doublet-lattice", panels=(4, 8), prandtl_glauert_mach=0.8)
    with pytest.raises(ValueError, match=r"^flow.speed_of_sound: the point is at Mach 1.13 >= 1"):
        operator(GalerkinModel(wing, Discretization(8)), flow)


def test_json_names_the_model_and_the_mesh():
    strip = analyze(parse_case(_case_data())).to_json()
    assert strip["aerodynamics"] == "strip" and strip["panels"] is None
    fixed = analyze(parse_case(_case_data(aerodynamics="doublet-lattice", panels=[4, 8]))).to_json()
    assert fixed["aerodynamics"] == "doublet-lattice"
    assert fixed["panels"] == {"chordwise": 4, "spanwise": 8, "tolerance": None, "converged": None,
                               "mesh_error_included": False}
    assert fixed["flutter_speed_m_s"] > strip["flutter_speed_m_s"]  # the finite span unloads the tip


def test_refined_mesh_joins_the_error_estimate():
    """Without flow.panels every mesh of PANEL_LEVELS is computed and the finest reported; each number's estimate is
    then at least the change between the last two meshes over r^p - 1 (Eq. dlm-mesh-error, p = MESH_ORDER)."""
    data = _case_data(aerodynamics="doublet-lattice", panel_tolerance=2e-2)
    out = analyze(parse_case(data)).to_json()
    assert out["panels"] == {"chordwise": PANEL_LEVELS[-1][0], "spanwise": PANEL_LEVELS[-1][1], "tolerance": 2e-2,
                             "converged": True, "mesh_error_included": True}
    middle = analyze(parse_case({**data, "flow": {**data["flow"], "panels": list(PANEL_LEVELS[1])}})).to_json()
    change = abs(middle["flutter_speed_m_s"] / out["flutter_speed_m_s"] - 1)
    ratio = PANEL_LEVELS[-1][0] / PANEL_LEVELS[-2][0]
    assert out["discretization_error"]["flutter_speed_m_s"] >= change / (ratio ** lattice.MESH_ORDER - 1) > 0


COUNTS = (4, 6, 8)


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
def test_mesh_error_on_a_synthetic_sequence(p):
    """f(h) = 1 + 0.1 h^p on meshes of 4, 6, 8 panels (h = 1 / panels; Eq. dlm-mesh-error with MESH_ORDER = 1): at
    p = 1 both predictions are the true error of the finest mesh; faster, the first change's is the larger, the true
    error times ((h1/h3)^p - (h2/h3)^p) / (h1/h3 - h2/h3), an over-estimate that grows with p."""
    h = 1.0 / np.array(COUNTS)
    f = 1 + 0.1 * h**p
    true = abs(f[2] - 1) / f[2]
    factor = ((h[0] / h[2]) ** p - (h[1] / h[2]) ** p) / (h[0] / h[2] - h[1] / h[2])
    assert lattice.MESH_ORDER == 1.0
    assert lattice.mesh_error(f, COUNTS) == pytest.approx(true * factor, rel=1e-10)


@pytest.mark.parametrize("f", [(1.0, 1.02, 1.015), (1.0, 1.01, 1.02), (1.0, 1.0, 1.01)],
                         ids=["oscillating", "growing", "first still"])
def test_mesh_error_takes_the_larger_prediction(f):
    """Without a consistent order (the changes change sign, grow, or the first is 0): the larger of the last change
    over r - 1 = 8/6 - 1 and the first over h1/h3 - h2/h3 = 8/4 - 8/6."""
    f = np.array(f)
    expected = max(abs(f[2] - f[1]) / (8 / 6 - 1), abs(f[1] - f[0]) / (8 / 4 - 8 / 6)) / f[2]
    assert lattice.mesh_error(f, COUNTS) == pytest.approx(expected, rel=1e-12)
    assert lattice.mesh_error(np.stack([f, f]).T, COUNTS) == pytest.approx([expected] * 2, rel=1e-12)


def test_a_coarsest_mesh_on_another_branch_is_left_out():
    """Flutter on another branch on the coarsest mesh is another point: its numbers take the last change over r - 1
    alone, as does a number it lacks; the branch label's error is 0 where the two finer meshes agree."""
    from wingaero.analysis import _mesh_errors
    levels = [{"flutter_speed": v, "flutter_mode": m, "divergence_speed": d}
              for v, m, d in ((214.0, 3, None), (229.0, 2, 300.0), (229.1, 2, 301.0))]
    out = _mesh_errors(levels)
    assert out["flutter_speed"] == pytest.approx(0.1 / 229.1 / (8 / 6 - 1), rel=1e-12)
    assert out["divergence_speed"] == pytest.approx(1.0 / 301.0 / (8 / 6 - 1), rel=1e-12)
    assert out["flutter_mode"] == 0.0
    levels[0]["flutter_mode"] = 2  # the same branch: the first change's prediction, 1.5 * 15 / 229.1, is the larger
    assert _mesh_errors(levels)["flutter_speed"] == pytest.approx(15.0 / 229.1 / (8 / 4 - 8 / 6), rel=1e-12)
    levels[1]["flutter_mode"] = 3  # the two finer meshes on different branches: no estimate of any flutter number
    out = _mesh_errors(levels)
    assert all(out[k] == np.inf for k in ("flutter_speed", "flutter_mode")) and np.isfinite(out["divergence_speed"])


def test_mesh_error_covers_the_measured_error():
    """On every number of the committed panel audit that all its meshes find: the estimate of the finest level
    (PANEL_LEVELS) is at least its difference from the reference mesh plus the reference's own estimate (the same
    formula on the three finest meshes: the reference is itself a mesh). Measured: 1.15 to 5.3 times that sum."""
    from wingaero.datasets import ROOT, read
    audit = read("panel_audit", ROOT / "data")
    counts = audit.panels.sel(direction="chordwise").values
    checked = 0
    for name in ("flutter_speed", "flutter_angular_frequency", "divergence_speed"):
        for v in audit[name].transpose(..., "mesh").values.reshape(-1, counts.size):
            if np.isnan(v).any():
                continue
            true = abs(v[2] - v[3]) / abs(v[3]) + lattice.mesh_error(v[1:], counts[1:])
            assert lattice.mesh_error(v[:3], counts[:3]) >= true, (name, v)
            checked += 1
    assert checked >= 10


# --- the cache of the pressure tables ----------------------------------------------------------------------------

CACHED = (2.0, 1.0, 0.1, 0.0, (2, 3), (0.0, 0.4))


def test_cache_reuses_and_refuses_what_it_cannot_trust(tmp_path, monkeypatch):
    """The second call reads the file (nothing computed); a truncated file, bytes that are no file, another key in the
    file and non-finite tables are each recomputed and the file rewritten; no temporary file is left behind."""
    monkeypatch.setenv("WINGAERO_CACHE", str(tmp_path))
    fresh = lattice.stored_tables(*CACHED)
    [path] = tmp_path.glob("lattice-*.npz")
    computed = []
    real = lattice._computed_tables
    monkeypatch.setattr(lattice, "_computed_tables", lambda *a: computed.append(a) or real(*a))
    assert np.array_equal(lattice.stored_tables(*CACHED), fresh) and not computed
    good = path.read_bytes()
    with np.load(path) as stored:
        key = str(stored["key"])
    damaged = {"truncated": good[: len(good) // 2], "garbage": b"not a cache file"}
    for name, content in damaged.items():
        path.write_bytes(content)
        assert np.array_equal(lattice.stored_tables(*CACHED), fresh), name
    for name, tables, stored_key in (("other key", fresh, key.replace('"version": 1', '"version": 0')),
                                     ("not finite", fresh * np.nan, key)):
        np.savez(path, tables=tables, key=np.array(stored_key))
        assert np.array_equal(lattice.stored_tables(*CACHED), fresh), name
    assert len(computed) == 4
    with np.load(path) as stored:
        assert str(stored["key"]) == key and np.array_equal(stored["tables"], fresh)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_unwritable_cache_still_computes(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("a file where the folder would be")
    monkeypatch.setenv("WINGAERO_CACHE", str(blocked / "cache"))
    assert lattice.stored_tables(*CACHED).shape == (2, 6, 6)
