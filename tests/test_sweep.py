"""wingaero sweep: any number of a case file over a grid, each point what analyze reports."""
import json
import subprocess
import sys

import numpy as np
import pytest

from wingaero.analysis import analyze
from wingaero.cases import CaseError, parse_case, read_case_data
from wingaero.engine import Engine
from wingaero.sweep import assign, numeric_keys, parse_values, parse_vary, sweep


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "wingaero", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=600)


def test_ranges_include_their_stop_and_refuse_nonsense():
    assert parse_values("-90:90:1", "k").size == 181
    np.testing.assert_allclose(parse_values("0:1:0.1", "k"), np.linspace(0, 1, 11))
    assert parse_values("5:-5:-5", "k").tolist() == [5.0, 0.0, -5.0]
    assert parse_values("1,2.5,4", "k").tolist() == [1.0, 2.5, 4.0]
    for bad in ("0:1:0", "0:1:-0.1", "5:-5:5", "a:b:c", "1,,2", "0:1", "1,nan", "1,1"):
        with pytest.raises(CaseError, match="--vary k"):
            parse_values(bad, "k")


def test_keys_are_the_numbers_of_the_case_file():
    data = read_case_data("paper-wing")
    keys = numeric_keys(data)
    assert {"section.plies.0.angle", "geometry.sweep", "flow.density", "configurations.1.stores.0.mass_ratio",
            "solution.max_speed"} <= set(keys)
    assert "section.model" not in keys and "title" not in keys
    assert assign(data, "section.plies.0.angle", 12.0)["section"]["plies"][0]["angle"] == 12.0
    assert data["section"]["plies"][0]["angle"] == 0.0  # a copy
    with pytest.raises(CaseError, match="allowed keys: .*section.plies.0.angle"):
        parse_vary("section.plies.7.angle=0:10:5", data)


def test_each_point_is_what_analyze_reports():
    """A two-key sweep of the Goland wing with a tip store: every point equals analyze of that case file."""
    data = read_case_data("goland")
    data["stores"] = [{"position": 1.0, "mass_ratio": 0.1, "cg_offset": 0.0}]
    varies = [parse_vary("stores.0.cg_offset=0,0.1", data), parse_vary("geometry.sweep=0:30:15", data)]
    ds = sweep(data, varies, Engine(1))
    assert ds.flutter_speed.dims == ("stores_0_cg_offset", "geometry_sweep")
    assert ds.geometry_sweep.attrs["case_key"] == "geometry.sweep" and ds.geometry_sweep.attrs["units"] == "degree"
    for eps in (0.0, 0.1):
        for lam in (0.0, 15.0, 30.0):
            point = assign(assign(data, "stores.0.cg_offset", eps), "geometry.sweep", lam)
            ref = analyze(parse_case(point), 3).to_json()
            got = ds.sel(stores_0_cg_offset=eps, geometry_sweep=lam)
            assert float(got.flutter_speed) == ref["flutter_speed_m_s"]
            assert int(got.flutter_mode) == ref["flutter_mode"]
            np.testing.assert_array_equal(got.natural_frequency.values, ref["natural_frequencies_hz"][:3])
            assert float(got.discretization_error) <= ref["discretization"]["tolerance"]


def test_command_writes_a_dataset_with_configurations(tmp_path):
    out = tmp_path / "ply.nc"
    res = run("sweep", "paper-wing", "--vary", "section.plies.0.angle=0:30:15", "-o", str(out), "--jobs", "1")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["dimensions"] == {"section_plies_0_angle": 3, "configuration": 4}
    import xarray as xr
    with xr.open_dataset(out) as ds:
        assert list(ds.configuration.values) == ["clean", "wing store", "tip store", "wing and tip stores"]
        assert ds.attrs["Conventions"] == "CF-1.11" and ds.summary.strip()
        assert int(ds.has_flutter.sum()) == int((ds.flutter_mode > 0).sum())


@pytest.mark.parametrize("args,words", [
    (["--vary", "geometry.span=1:2:1"], "allowed keys"),
    (["--vary", "geometry.sweep=0:10:0"], "START:STOP:STEP"),
    (["--vary", "geometry.sweep=80:100:10"], "geometry.sweep = 90"),
    (["--vary", "geometry.sweep=0,10", "--vary", "geometry.sweep=0,20"], "twice"),
    (["--vary", "flow.density=-1,1"], "flow.density"),
])
def test_bad_sweeps_exit_2_with_one_line(tmp_path, args, words):
    res = run("sweep", "goland", *args, "-o", str(tmp_path / "x.nc"))
    assert res.returncode == 2 and res.stdout == "", res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], res.stderr
    assert not (tmp_path / "x.nc").exists()


def test_output_must_be_netcdf(tmp_path):
    res = run("sweep", "goland", "--vary", "geometry.sweep=0,10", "-o", str(tmp_path / "x.csv"))
    assert res.returncode == 2 and "netCDF" in res.stderr


def test_sensitivities_travel_into_the_dataset():
    from wingaero.derivatives import flutter_derivatives
    data = read_case_data("goland")
    ds = sweep(data, [parse_vary("section.elastic_axis=0.3,0.33", data)], Engine(1), sensitivities=True)
    var = ds.flutter_speed_derivative_section_elastic_axis
    assert var.attrs["units"] == "m s-1" and "implicit function" in var.attrs["comment"]
    ref = flutter_derivatives(assign(data, "section.elastic_axis", 0.33), ["section.elastic_axis"], tolerance=1e-6)
    assert float(var.sel(section_elastic_axis=0.33)) == ref["section.elastic_axis"]["flutter_speed"]
    assert ds.flutter_speed_derivative_section_elastic_axis.attrs["long_name"] == "d(flutter speed) / d(section.elastic_axis)"


def test_sensitivity_landmarks_read_a_variant_as_the_assumptions_chapter_states_them():
    """A synthetic two-variant sensitivity dataset: the largest clean lambda_F, where it is, the smallest
    Kirchhoff / shear ratio where both flutter, and the ply angles at which branch 3 is critical."""
    import xarray as xr
    from wingaero.studies.figures import sensitivity_landmarks
    conditions = ["clean, R = 81", "clean, Kirchhoff", "tip store, straight", "tip store, 45 deg"]
    lam = np.array([[[10.0, 11.0, 12.0, 12.0], [12.0, 11.5, 12.5, 13.0], [9.0, 9.0, 9.0, 9.0]],
                    [[np.nan] * 4, [np.nan] * 4, [np.nan] * 4]])  # variant, ply angle, condition
    mode = np.array([[[2, 2, 3, 2], [2, 2, 3, 3], [2, 2, 2, 3]], [[0, 0, 0, 0]] * 3])
    ds = xr.Dataset({"flutter_speed_parameter": (("variant", "ply_angle", "condition"), lam),
                     "flutter_mode": (("variant", "ply_angle", "condition"), mode)},
                    coords={"variant": ["baseline", "none"], "ply_angle": [0.0, 10.0, 20.0], "condition": conditions})
    r = sensitivity_landmarks(ds, "baseline")
    assert (r.phi_of_max, r.max_lambda) == (10.0, 12.0)
    assert r.kirchhoff_over_shear_min == pytest.approx(11.5 / 12.0)  # at 10 deg (1.1 at 0, 1 at 20)
    assert (r.tip_mode3, r.swept_mode3) == ((0.0, 10.0), (10.0, 20.0))
    none = sensitivity_landmarks(ds, "none")
    assert np.isnan(none.phi_of_max) and none.tip_mode3 == ()


def _lattice_wing(**flow):
    """The paper wing, clean, under the flow keys ``flow``."""
    data = read_case_data("paper-wing")
    del data["configurations"]
    data["flow"].update(flow)
    return data


@pytest.mark.parametrize("flow,attrs", [({}, {"aerodynamics": "strip"}),
                                        ({"aerodynamics": "doublet-lattice", "panels": [4, 8]},
                                         {"aerodynamics": "doublet-lattice", "panel_meshes": "4 x 8",
                                          "panel_mesh_error": "not included in discretization_error (a fixed mesh)"})])
def test_a_sweep_names_its_aerodynamic_model_and_mesh(flow, attrs):
    data = _lattice_wing(**flow)
    ds = sweep(data, [parse_vary("section.plies.0.angle=0,30", data)], Engine(1))
    said = {k: ds.attrs[k] for k in ("aerodynamics", "panel_meshes", "panel_tolerance", "panels_converged",
                                     "panel_mesh_error")
            if k in ds.attrs}
    assert said == attrs  # a fixed mesh has no tolerance


def test_refined_meshes_are_named_with_their_tolerance():
    from wingaero.datasets import aerodynamics_attributes

    def point(mesh, converged):
        return {"aerodynamics": "doublet-lattice",
                "panels": {"chordwise": mesh[0], "spanwise": mesh[1], "tolerance": 2e-2, "converged": converged}}
    assert aerodynamics_attributes([point((8, 24), True), point((6, 18), True)]) == {
        "aerodynamics": "doublet-lattice", "panel_meshes": "6 x 18, 8 x 24", "panel_tolerance": 2e-2,
        "panels_converged": 1, "panel_mesh_error": "included in discretization_error"}
    assert aerodynamics_attributes([point((8, 24), False), point((6, 18), True)])["panels_converged"] == 0
    assert aerodynamics_attributes([{"aerodynamics": "strip", "panels": None}]) == {"aerodynamics": "strip"}
