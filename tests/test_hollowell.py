"""Hollowell & Dugundji's plates: the ply-angle mapping, the computed values against the committed
dataset, the orderings the measurements show, and the packaged example case."""
from dataclasses import replace
import json
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

from wingaero import datasets
from wingaero.analysis import analyze
from wingaero.cases import load_case
from wingaero.studies import hollowell as h

ROOT = Path(__file__).resolve().parents[1]
COMMITTED = datasets.read("hollowell", ROOT / "data")
# each committed value is certified to 1e-6 (two discretizations agree); a recomputation on another
# machine differs by round-off, far below this
RTOL = 5 * COMMITTED.attrs["discretization_tolerance"]


@pytest.fixture(scope="module")
def computed():
    """Every plate with both lift slopes, recomputed: {(plate, slope): results}."""
    return {(p, s): h._point((h.LAYUPS[p], s, {})) for p in h.LAYUPS for s in h.LIFT_SLOPES}


def test_fibre_angle_maps_hollowell_onto_our_axes():
    # theta = 0 is along the span (our 90 deg); +theta turns the fibres forward, towards -x1
    assert h.fibre_angle(0.0) == 90.0
    fibre = np.radians(h.fibre_angle(30.0))
    assert np.cos(fibre) < 0 < np.sin(fibre)


def test_coupling_sign_wash_in_for_negative_theta():
    plate = h.HollowellPlate()
    K = {p: h.bending_twist_coupling(plate.wing(h.LAYUPS[p])) for p in h.LAYUPS}
    assert abs(K["[0_2/90]s"]) < 1e-12 * abs(K["[+30_2/0]s"])
    for theta in (15, 30, 45):
        wash_out, wash_in = K[f"[+{theta}_2/0]s"], K[f"[-{theta}_2/0]s"]
        assert wash_out > 0 > wash_in and wash_out == pytest.approx(-wash_in, rel=1e-12)
    # the D26 of the condensed plate stiffness has the opposite sign of K (K = -2 c D26)
    D = plate.wing(h.LAYUPS["[-30_2/0]s"]).section.plate_stiffness()[0]
    assert D[0, 1] > 0


def test_computed_values_equal_the_committed_dataset(computed):
    for (p, s), r in computed.items():
        c = COMMITTED.sel(plate=p, lift_curve_slope=s)
        np.testing.assert_allclose(r["frequency"], c.natural_frequency.values, rtol=RTOL)
        for key, name in (("divergence", "divergence_speed"), ("flutter", "flutter_speed"),
                          ("flutter_frequency", "flutter_frequency")):
            np.testing.assert_allclose(r[key], float(c[name]), rtol=RTOL, err_msg=f"{p}, {s}: {name}")
        assert r["mode"] == int(c.flutter_mode)
        assert r["converged"]


def test_wash_in_diverges_and_wash_out_does_not_below_the_tunnel_speed(computed):
    top = h.TUNNEL_TOP_SPEED
    scale = max(abs(r["coupling"]) for r in computed.values())
    for (p, s), r in computed.items():
        if abs(r["coupling"]) < 1e-9 * scale:  # [0_2/90]s: no coupling
            continue
        if r["coupling"] < 0:  # wash-in: diverges below the tunnel's speed, before any flutter
            assert r["divergence"] < top, (p, s)
            assert np.isnan(r["flutter"]) or r["divergence"] < r["flutter"], (p, s)
        elif r["coupling"] > 0:  # wash-out: no divergence below the search limit, flutter instead
            assert np.isnan(r["divergence"]) and r["flutter"] < h.HollowellPlate().max_speed, (p, s)
    for p in h.MEASURED["divergence_speed"]:  # the plates that diverged in the tunnel are wash-in ones
        assert computed[p, "2pi"]["coupling"] < 0


def test_no_flutter_where_none_was_seen_and_flutter_where_it_was(computed):
    for s in h.LIFT_SLOPES:
        for p, top in h.MEASURED["no_flutter_up_to"].items():
            assert computed[p, s]["flutter"] > top
        for p in h.MEASURED["flutter_speed"]:
            assert computed[p, s]["flutter"] < h.HollowellPlate().max_speed


def test_measured_values_carry_their_source():
    for name in ("measured_flutter_speed", "measured_divergence_speed", "measured_no_flutter_up_to"):
        source = COMMITTED[name].attrs["source"]
        assert "Hollowell" in source and "thesis" in source and "transcribed" in source
    assert float(COMMITTED.measured_divergence_speed.sel(plate="[-30_2/0]s")) == 11.7
    assert np.isnan(float(COMMITTED.measured_flutter_speed.sel(plate="[+-45/0]s")))


def test_sensitivity_moves_the_results_the_way_the_physics_says():
    # more air: lower divergence and flutter speeds; a heavier plate: lower frequencies, divergence unchanged
    s = COMMITTED.sensitivity_divergence_speed.sel(plate="[-30_2/0]s", lift_curve_slope="2pi")
    assert s.sel(perturbation="air density +5 %") < s.sel(perturbation="air density -5 %")
    # divergence is static: the plate's density does not enter it
    assert float(s.sel(perturbation="plate density +5 %")) == pytest.approx(
        float(s.sel(perturbation="plate density -5 %")), rel=1e-6)
    f = COMMITTED.sensitivity_flutter_speed.sel(plate="[0_2/90]s", lift_curve_slope="2pi")
    assert f.sel(perturbation="air density +5 %") < f.sel(perturbation="air density -5 %")


def test_example_case_is_the_studys_plate():
    case = load_case("hollowell-plate")
    plate = h.HollowellPlate()
    assert case.wing == plate.wing(h.LAYUPS["[+30_2/0]s"])
    assert case.flow == plate.flow("2pi") and case.max_speed == plate.max_speed
    out = analyze(case, frequencies=h.MODES).to_json()
    c = COMMITTED.sel(plate="[+30_2/0]s", lift_curve_slope="2pi")
    assert out["flutter_speed_m_s"] == pytest.approx(float(c.flutter_speed), rel=RTOL)
    assert out["divergence_speed_m_s"] is None
    np.testing.assert_allclose(out["natural_frequencies_hz"], c.natural_frequency.values, rtol=RTOL)


def test_example_case_runs_from_the_command_line():
    res = subprocess.run([sys.executable, "-m", "wingaero", "analyze", "hollowell-plate", "--json"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["flutter_mode"] == 2


def test_a_perturbed_plate_differs():
    # the sensitivity's inputs reach the model: twice the transverse shear moduli is a stiffer plate
    base, stiff = h.HollowellPlate(), replace(h.HollowellPlate(), transverse_shear_modulus=11.2e9)
    a = base.wing(h.LAYUPS["[0_2/90]s"]).section.plate_stiffness()[1]
    b = stiff.wing(h.LAYUPS["[0_2/90]s"]).section.plate_stiffness()[1]
    assert b == pytest.approx(2 * a)
