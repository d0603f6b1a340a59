"""wingaero tailor: the robust design across store configurations."""
import json
import subprocess
import sys

import numpy as np
import pytest

from wingaero.cases import example, read_case_data
from wingaero.engine import Engine
from wingaero.sweep import parse_vary
from wingaero.tailor import _constraints, design_map, evaluate, tailor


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


def test_the_reported_margin_is_what_analyze_reports(tailored):
    data, result, _ = tailored
    keys = list(result["design"])
    margin, critical, per = evaluate(data, keys, list(result["design"].values()))
    assert margin == result["margin_m_s"] and critical == result["critical_configuration"]
    for name, r in result["configurations"].items():
        assert r["flutter_speed_m_s"] == per[name]["flutter_speed_m_s"]
        own = min(r["flutter_speed_m_s"] or 1e300, r["divergence_speed_m_s"] or 1e300)
        assert own >= result["margin_m_s"]  # the robust margin never exceeds a configuration's own
    assert result["margin_m_s"] >= result["grid_margin_m_s"]


def test_the_map_holds_every_configuration_and_the_robust_margin(tailored):
    _, result, ds = tailored
    assert ds.configuration_margin.dims == ("section_plies_0_angle", "configuration")
    np.testing.assert_array_equal(ds.margin.values, ds.configuration_margin.min("configuration").values)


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
