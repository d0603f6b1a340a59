"""wingaero tailor: the robust design across store configurations."""
import json
import subprocess
import sys

import numpy as np
import pytest

from wingaero.analysis import analyze
from wingaero.cases import assign, example, parse_case, read_case_data
from wingaero.engine import Engine
from wingaero.sweep import parse_vary
from wingaero.tailor import _constraints, design_map, tailor


def plate_with_configurations():
    """The plate wing clean and with a tip store: two configurations a design must serve."""
    data = read_case_data("graphite-epoxy-plate")
    data["configurations"] = [{"name": "clean"},
                              {"name": "tip store", "stores": [{"position": 1.0, "mass_ratio": 0.1, "cg_offset": -0.4,
                                                                "radius_of_gyration": 0.25}]}]
    return data


@pytest.fixture(scope="module")
def tailored():
    data = plate_with_configurations()
    return data, *tailor(data, [("section.plies.0.angle", -45.0, 45.0)], Engine(2), points=10)


def test_the_robust_design_beats_a_fine_scan(tailored):
    """A scan at 1 deg knows the answer to within its resolution: the refined design is at least as good."""
    data, result, _ = tailored
    scan = design_map(data, [parse_vary("section.plies.0.angle=-45:45:1", data)], Engine(2))
    robust = scan.margin
    best = float(robust.max())
    assert result["margin_m_s"] >= best * (1 - 1e-9)
    assert abs(result["design"]["section.plies.0.angle"] - float(robust.idxmax())) <= 1.0


def separately(data, design):
    """(V_F, V_D, search limit) of each configuration at ``design`` (key -> value), each analysed by
    ``analyze`` as a case of its own: the configuration's stores as the case's stores, no configurations."""
    out = {}
    for c in data["configurations"]:
        own = {k: v for k, v in data.items() if k != "configurations"}
        own["stores"] = data.get("stores", []) + c.get("stores", [])
        for key, value in design.items():
            own = assign(own, key, value)
        case = parse_case(own)
        r = analyze(case, 3).wing
        out[c["name"]] = (r.flutter.speed, r.divergence.speed, case.max_speed)
    return out


def least_speed(vf, vd, limit):
    """min(V_F, V_D), a speed that does not exist below the search limit counted as the limit."""
    return min(limit if vf is None else vf, limit if vd is None else vd)


# two certified analyses of one wing that report different sets of quantities may stop refining at
# different levels: they agree within twice the default tolerance (1e-6), not to the last bit
CERTIFIED = 2e-6


def test_the_reported_margin_is_the_least_speed_of_separately_analysed_configurations(tailored):
    data, result, _ = tailored
    alone = separately(data, result["design"])
    own = {name: least_speed(*speeds) for name, speeds in alone.items()}
    assert result["margin_m_s"] == pytest.approx(min(own.values()), rel=CERTIFIED)
    assert result["critical_configuration"] == min(own, key=own.get)
    for name, (vf, vd, _) in alone.items():
        reported = result["configurations"][name]
        for key, value in (("flutter_speed_m_s", vf), ("divergence_speed_m_s", vd)):
            assert reported[key] is None if value is None else reported[key] == pytest.approx(value, rel=CERTIFIED)
    assert result["margin_m_s"] >= result["grid_margin_m_s"]  # the refinement is kept only when it improves


@pytest.mark.parametrize("angle", [5.0, 45.0])
def test_the_map_holds_each_configurations_own_analysis_and_their_least_speed(tailored, angle):
    """At 5 deg the clean wing diverges below its flutter speed and the tip-store wing flutters below both;
    at 45 deg the clean wing does not flutter below the limit: every branch of the margin's rule is met."""
    data, _, ds = tailored
    assert ds.configuration_margin.dims == ("section_plies_0_angle", "configuration")
    at = ds.sel(section_plies_0_angle=angle)
    alone = separately(data, {"section.plies.0.angle": angle})
    own = {name: least_speed(*speeds) for name, speeds in alone.items()}
    for name, (vf, vd, _) in alone.items():
        c = at.sel(configuration=name)
        assert float(c.configuration_margin) == pytest.approx(own[name], rel=CERTIFIED)
        for var, value in ((c.flutter_speed, vf), (c.divergence_speed, vd)):
            assert np.isnan(float(var)) if value is None else float(var) == pytest.approx(value, rel=CERTIFIED)
    assert float(at.margin) == pytest.approx(min(own.values()), rel=CERTIFIED)
    assert at.configuration.values[int(at.critical_configuration)] == min(own, key=own.get)


def test_constraint_gradients_match_central_differences():
    data = plate_with_configurations()
    keys, x, h = ["section.plies.0.angle"], np.array([12.0]), 1e-3
    values, grad = _constraints(data, keys, x, np.array([1e-4]))
    plus, _ = _constraints(data, keys, x + h, np.array([1e-4]))
    minus, _ = _constraints(data, keys, x - h, np.array([1e-4]))
    np.testing.assert_allclose(grad[:, 0], (plus - minus) / (2 * h), rtol=1e-4, atol=1e-6 * values.max())


def test_command_prints_the_documented_keys(tmp_path):
    case = tmp_path / "plate.toml"
    text = example("graphite-epoxy-plate").read_text()
    text += ('\n[[configurations]]\nname = "clean"\n[[configurations]]\nname = "tip store"\n'
             '  [[configurations.stores]]\n  position = 1.0\n  mass_ratio = 0.1\n  cg_offset = -0.4\n')
    case.write_text(text)
    res = subprocess.run([sys.executable, "-m", "wingaero", "tailor", str(case), "--design",
                          "section.plies.0.angle=0:30", "--json", "--jobs", "1", "-o", str(tmp_path / "map.nc")],
                         capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert set(out) == {"design", "margin_m_s", "critical_configuration", "configurations"}
    assert set(out["configurations"]) == {"clean", "tip store"}
    assert set(out["configurations"]["clean"]) == {"flutter_speed_m_s", "divergence_speed_m_s", "flutter_mode"}
    assert (tmp_path / "map.nc").exists()
    bad = subprocess.run([sys.executable, "-m", "wingaero", "tailor", str(case), "--design",
                          "section.plies.0.angle=30:0"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "LO < HI" in bad.stderr


def test_designs_tied_to_the_tolerance_rank_in_grid_order():
    """A laminate and its mirror image have the same margin to round-off: the ranking must not hang on it."""
    from wingaero.tailor import TIE, _ranked
    margin = np.array([[100.0, 250.0], [250.0 * (1 + 1e-3 * TIE), 90.0]])
    assert list(_ranked(margin)[:2]) == [1, 2]
    margin[1, 0] = 250.0 * (1 + 10 * TIE)  # a real difference decides
    assert list(_ranked(margin)[:2]) == [2, 1]


def test_margin_changes_finds_each_change_of_limiter_and_flags_only_the_large_jumps():
    """A synthetic one-ply map: configuration 0 limits by flutter (branch 2) up to the third angle, then
    configuration 1 by divergence (a 10 % drop: a jump), then configuration 1 by flutter branch 3 at a
    margin 1 % lower (a change, not a jump)."""
    import xarray as xr
    from wingaero.studies.tailoring import JUMP, margin_changes
    margin = np.array([100.0, 100.0, 100.0, 90.0, 90.0, 89.1])
    critical = np.array([0, 0, 0, 1, 1, 1])
    mode = np.array([[2, 1], [2, 1], [2, 1], [2, 1], [2, 1], [2, 3]])
    divergence = np.array([[150.0, 200.0]] * 3 + [[150.0, 90.0]] * 2 + [[150.0, 95.0]])
    d = ("ply_angle", "configuration")
    ds = xr.Dataset({"single_margin": ("ply_angle", margin), "single_critical_configuration": ("ply_angle", critical),
                     "single_flutter_mode": (d, mode), "single_divergence_speed": (d, divergence)})
    assert JUMP == 0.05
    assert margin_changes(ds) == [(2, True), (4, False)]


def test_configurations_tied_to_the_tolerance_name_the_first():
    """Configurations whose margins agree to TIE (divergence sets them all) are one critical set: the first of them
    is reported, whichever the last digits make smallest; a real difference decides."""
    from wingaero.tailor import TIE, critical_index
    margins = np.array([[150.0, 150.0 * (1 - 1e-3 * TIE), 150.0 * (1 + 1e-3 * TIE), 300.0],
                        [150.0, 150.0 * (1 - 10 * TIE), 150.0 * (1 - 1e-3 * TIE), 300.0]])
    assert list(critical_index(margins)) == [0, 1]


def test_the_committed_critical_configurations_follow_the_tie_rule():
    """data/tailoring.nc names each map point's and optimum's critical configuration by that rule, from its own
    margins: a recomputation (whose margins differ from it by round-off) names the same ones."""
    from wingaero import datasets
    from wingaero.tailor import critical_index
    ds = datasets.read("tailoring", datasets.ROOT / "data")
    for prefix in ("single", "two_ply", "optimum"):
        np.testing.assert_array_equal(ds[f"{prefix}_critical_configuration"].values,
                                      critical_index(ds[f"{prefix}_configuration_margin"].values), err_msg=prefix)


def test_the_map_names_its_aerodynamic_model_and_its_fixed_mesh():
    """The map's designs are certified on the flow's mesh, the finest level when the case fixes none: no tolerance."""
    from wingaero.lattice import DEFAULT_PANELS
    data = plate_with_configurations()
    assert design_map(data, [parse_vary("section.plies.0.angle=0,30", data)], Engine(1)).attrs == {"aerodynamics": "strip"}
    data["flow"]["aerodynamics"] = "doublet-lattice"
    ds = design_map(data, [parse_vary("section.plies.0.angle=30", data)], Engine(1))
    assert ds.attrs == {"aerodynamics": "doublet-lattice", "panel_meshes": "{} x {}".format(*DEFAULT_PANELS),
                        "panel_mesh_error": "not included in discretization_error (a fixed mesh)"}
