"""Altitude, Mach number, equivalent airspeed, the Prandtl-Glauert matched point and the envelope command."""
from dataclasses import replace
import json
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from wingaero.atmosphere import standard_atmosphere
from wingaero.analysis import analyze
from wingaero.cases import CaseError, load_case, parse_case, read_case_data
from wingaero.convergence import certified_analysis

ROOT = Path(__file__).resolve().parents[1]
GOLAND = (ROOT / "data" / "cases" / "goland.toml").read_text()
SEA_LEVEL = "density = 1.225             # [kg/m^3], sea level"


def run(*args):
    return subprocess.run([sys.executable, "-m", "wingaero", *args], capture_output=True, text=True, timeout=300)


def goland(flow_lines):
    assert SEA_LEVEL in GOLAND
    data = read_case_data("goland")
    data["flow"].pop("density")
    data["flow"].update(flow_lines)
    return parse_case(data)


def test_altitude_gives_the_standard_density_and_mach_and_eas():
    res = analyze(goland({"altitude": 11000.0})).to_json()
    assert res["density_kg_m3"] == pytest.approx(0.3639, abs=5e-5) and res["altitude_m"] == 11000.0
    assert res["speed_of_sound_m_s"] == pytest.approx(295.07, abs=5e-3)
    v = res["flutter_speed_m_s"]
    assert res["flutter_mach"] == pytest.approx(v / 295.0696, rel=1e-6)
    assert res["flutter_equivalent_airspeed_m_s"] == pytest.approx(v * np.sqrt(0.363918 / 1.225), rel=1e-5)
    # the same as the density given by hand
    by_hand = analyze(goland({"density": standard_atmosphere(11000.0)["density"]})).to_json()
    assert by_hand["flutter_speed_m_s"] == v and by_hand["altitude_m"] is None
    assert by_hand["speed_of_sound_m_s"] == pytest.approx(340.294, abs=1e-3)  # sea level unless told


def test_speed_of_sound_can_be_given():
    res = analyze(goland({"density": 1.225, "speed_of_sound": 300.0})).to_json()
    assert res["flutter_mach"] == pytest.approx(res["flutter_speed_m_s"] / 300.0, rel=1e-15)


@pytest.mark.parametrize("flow, key", [({"density": 1.0, "altitude": 0.0}, "flow.density, flow.altitude"),
                                       ({"altitude": 1e5}, "flow.altitude"),
                                       ({"speed_of_sound": 0.0}, "flow.speed_of_sound"),
                                       ({"compressibility": "karman-tsien"}, "flow.compressibility")])
def test_bad_air_names_the_keys(flow, key):
    with pytest.raises(CaseError, match=key.replace(".", r"\.")) as err:
        goland(flow)
    assert "\n" not in str(err.value)


def test_both_density_and_altitude_exit_2_naming_both(tmp_path):
    case = tmp_path / "both.toml"
    case.write_text(GOLAND.replace(SEA_LEVEL, SEA_LEVEL + "\naltitude = 1000.0"))
    res = run("analyze", str(case))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert "flow.density" in res.stderr and "flow.altitude" in res.stderr


def test_the_correction_changes_nothing_unless_asked():
    plain, none = analyze(load_case("goland")).to_json(), analyze(goland({"density": 1.225, "compressibility": "none"})).to_json()
    assert plain == none


def test_prandtl_glauert_divergence_is_the_matched_closed_form():
    """Divergence pressure scales as 1/a0 (steady strip theory), so on an unswept wing the matched point
    solves V = V_0 (1 - (V/a)^2)^(1/4), V_0 the incompressible speed: Goland's 252.3 m/s -> 220.3 m/s."""
    v0 = analyze(load_case("goland")).to_json()["divergence_speed_m_s"]
    res = analyze(goland({"density": 1.225, "compressibility": "prandtl-glauert"})).to_json()
    v, a = res["divergence_speed_m_s"], res["speed_of_sound_m_s"]
    assert v == pytest.approx(v0 * (1 - (v / a) ** 2) ** 0.25, rel=1e-5)
    assert v < 0.9 * v0


def test_prandtl_glauert_flutter_is_at_its_own_mach_number():
    """The reported flutter point, recomputed with the slope corrected at its own reported Mach number,
    is itself (within the certification tolerance)."""
    case = goland({"density": 1.225, "compressibility": "prandtl-glauert"})
    res = analyze(case).to_json()
    again = certified_analysis(case.wing, replace(case.flow, prandtl_glauert_mach=res["flutter_mach"]), case.max_speed,
                               ("flutter",))
    assert again.flutter.speed == pytest.approx(res["flutter_speed_m_s"], rel=3e-6)
    assert res["flutter_speed_m_s"] < analyze(load_case("goland")).to_json()["flutter_speed_m_s"]


def test_mach_above_one_is_an_error():
    case = goland({"density": 1.225, "compressibility": "prandtl-glauert", "speed_of_sound": 100.0})
    with pytest.raises(ValueError, match="flow.compressibility: the .* point reaches normal Mach"):
        analyze(case)


def test_a_point_above_mach_half_is_warned_in_one_line():
    res = run("analyze", "goland")  # divergence at Mach 0.74
    assert res.returncode == 0
    warned = [line for line in res.stderr.splitlines() if "Mach" in line]
    assert len(warned) == 1 and "divergence at 252.3 m/s is Mach 0.741" in warned[0]


def test_envelope_writes_its_dataset_and_figure(tmp_path):
    out, picture = tmp_path / "env.nc", tmp_path / "env.png"
    res = run("envelope", "goland", "--altitude", "0:12000:6000", "-o", str(out), "--plot", str(picture), "--jobs", "1")
    assert res.returncode == 0, res.stderr
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ds = xr.open_dataset(out, engine="h5netcdf")
    assert list(ds.flow_altitude.values) == [0.0, 6000.0, 12000.0]
    np.testing.assert_allclose(ds.air_density, standard_atmosphere(ds.flow_altitude.values)["density"], rtol=1e-12)
    np.testing.assert_allclose(ds.flutter_mach, ds.flutter_speed / ds.speed_of_sound, rtol=1e-12)
    # the flutter speed at 12 km is that of analyze with flow.altitude = 12000
    # (to round-off: the command runs one BLAS thread)
    assert float(ds.flutter_speed[-1]) == pytest.approx(analyze(goland({"altitude": 12000.0})).to_json()["flutter_speed_m_s"],
                                                        rel=1e-12)
    # divergence is static: its dynamic pressure, hence its equivalent airspeed, does not depend on the altitude
    eas = ds.divergence_equivalent_airspeed.values
    assert np.all(np.isfinite(eas[:2])) and eas[1] == pytest.approx(eas[0], rel=1e-6)
    assert float(ds.flutter_equivalent_airspeed[-1]) < float(ds.flutter_equivalent_airspeed[0])
    assert ds.attrs["Conventions"] == "CF-1.11" and ds.attrs["aerodynamics"] == "strip"
    assert "panel_meshes" not in ds.attrs


def test_envelope_needs_an_output_and_valid_altitudes(tmp_path):
    for args in (["--altitude", "0:1000:500"], ["--altitude", "0:90000:10000", "-o", str(tmp_path / "x.nc")],
                 ["--altitude", "a:b", "-o", str(tmp_path / "x.nc")]):
        res = run("envelope", "goland", *args)
        assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert not (tmp_path / "x.nc").exists()


def test_the_picture_and_the_animation_use_the_corrected_flow():
    """With the correction, the V-g diagram of --plot crosses zero at the matched flutter point."""
    from wingaero.analysis import figure_datasets, flutter_shape_dataset
    case = goland({"density": 1.225, "compressibility": "prandtl-glauert"})
    res = analyze(case, 3).wing
    vg, _ = figure_datasets(case, res)
    g, v = vg.damping.sel(mode=res.flutter.mode), res.flutter.speed
    assert float(g.sel(speed=slice(None, 0.99 * v)).max()) < 0 < float(g.sel(speed=slice(1.01 * v, None)).min())
    assert flutter_shape_dataset(case, res).attrs["flutter_speed_m_s"] == v


def test_tailor_refuses_the_correction(tmp_path):
    case = tmp_path / "pg.toml"
    case.write_text((ROOT / "data/cases/paper-wing.toml").read_text().replace("[flow]", '[flow]\ncompressibility = "prandtl-glauert"'))
    res = run("tailor", str(case), "--design", "section.plies.0.angle=-90:90")
    assert res.returncode == 2 and "flow.compressibility" in res.stderr and res.stderr.count("\n") == 1


def test_sweep_sensitivities_refuse_the_correction(tmp_path):
    case = tmp_path / "pg.toml"
    case.write_text(GOLAND.replace(SEA_LEVEL, 'compressibility = "prandtl-glauert"'))
    res = run("sweep", str(case), "--vary", "flow.speed_of_sound=300,340", "--sensitivities", "-o", str(tmp_path / "x.nc"))
    assert res.returncode == 2 and "--sensitivities" in res.stderr and res.stderr.count("\n") == 1
