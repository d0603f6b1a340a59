"""The claims' verdicts: computed from the datasets, and able to come out otherwise."""
import json
import subprocess
import sys

import numpy as np
import xarray as xr
import pytest

from wingaero import claims
from wingaero.claims import CLAIMS, KIRCHHOFF, PLY_RANGES, SHEAR, VERDICTS, Selection, evaluate, load_datasets


@pytest.fixture(scope="module")
def data():
    return load_datasets()


def decide(name, data):
    return next(c for c in CLAIMS if c.name == name).decide(Selection(data, PLY_RANGES))[1]


def with_(data, name, ds):
    return {**data, name: ds}


def test_every_claim_has_a_criterion_and_a_valid_verdict(data):
    rows = evaluate(data)
    assert len({r["name"] for r in rows}) == len(CLAIMS)
    for r in rows:
        assert r["verdict"] in VERDICTS and len(r["criterion"]) > 30 and r["number"]


def test_figure_ranges_are_one_per_figure():
    for c in CLAIMS:
        for fig in c.figure.replace("Conclusions", "").replace(" ", "").split(","):
            assert fig == "" or fig in claims.PLY_RANGES


def test_tip_store_band_verdict_follows_the_band(data):
    ds = data["fig08_09_store_flutter"].copy(deep=True)
    m = ds.flutter_mode
    tip = m.configuration == "tip store"
    ds["flutter_mode"] = m.where(~tip, 2)
    assert decide("tip_store_mode3_band", with_(data, "fig08_09_store_flutter", ds)) == "not"
    band = tip & (m.ply_angle >= 6) & (m.ply_angle <= 20)
    ds["flutter_mode"] = ds.flutter_mode.where(~band, 3)
    assert decide("tip_store_mode3_band", with_(data, "fig08_09_store_flutter", ds)) == "reproduced"
    low = tip & (m.ply_angle >= 0) & (m.ply_angle <= 2)  # a second band, far from the paper's lower edge
    ds["flutter_mode"] = ds.flutter_mode.where(~low, 3)
    assert decide("tip_store_mode3_band", with_(data, "fig08_09_store_flutter", ds)) == "partly"


def test_kirchhoff_verdict_turns_when_the_theories_swap(data):
    ds = data["fig06_07_clean_flutter"].copy(deep=True)
    swapped = ds.assign_coords(theory=[KIRCHHOFF, SHEAR])
    assert decide("kirchhoff_overestimates_flutter_speed", with_(data, "fig06_07_clean_flutter", swapped)) == "not"


def test_by_construction_claims_fail_when_the_code_breaks_them(data):
    warp = data["fig03_warping"].copy(deep=True)
    warp["angular_frequency"].loc[dict(warping="restrained")] *= 0.99
    assert decide("warping_restraint_raises_frequencies", with_(data, "fig03_warping", warp)) == "not"
    freq = data["fig04_05_store_frequencies"].copy(deep=True)
    freq["angular_frequency"].loc[dict(configuration="tip store")] *= 1.5
    assert decide("stores_lower_frequencies", with_(data, "fig04_05_store_frequencies", freq)) == "not"


def test_symmetry_is_decided_to_the_frequencies_certified_errors(data):
    """The clean wing's frequencies at +-phi lie on different discretizations: their difference is decided to twice
    the dataset's tolerance, the loaded wing's asymmetry must stand far above it."""
    freq = data["fig04_05_store_frequencies"]
    tolerance, largest = freq.attrs["discretization_tolerance"], freq.attrs["discretization_error_max"]
    assert claims.resolution(freq) == 2 * max(tolerance, largest)
    loose = freq.copy()
    loose.attrs["discretization_error_max"] = 10 * freq.attrs["discretization_tolerance"]  # not converged
    assert claims.resolution(loose) == 20 * freq.attrs["discretization_tolerance"]
    assert decide("offset_stores_break_ply_symmetry", data) == "reproduced"
    tilted = freq.copy(deep=True)  # the clean straight wing stiffer at positive ply angles by twice the resolution
    w = tilted["angular_frequency"]
    w.loc[dict(configuration="clean", sweep=0.0)] *= xr.where(w.ply_angle > 0, 1 + 2 * claims.resolution(freq), 1.0)
    assert decide("offset_stores_break_ply_symmetry", with_(data, "fig04_05_store_frequencies", tilted)) == "not"
    mirrored = freq.copy(deep=True)  # the loaded wing made symmetric
    w = mirrored["angular_frequency"]
    loaded = w.sel(configuration="wing and tip stores")
    w.loc[dict(configuration="wing and tip stores")] = (loaded + loaded.sel(ply_angle=-loaded.ply_angle).values) / 2
    assert decide("offset_stores_break_ply_symmetry", with_(data, "fig04_05_store_frequencies", mirrored)) == "not"


def test_hump_switch_verdict_reads_the_damping(data):
    ds = data["fig10_hump"].copy(deep=True)
    lam = ds.speed_parameter
    # mode 3 a hump unstable over 19.5 < lambda < 25 from phi = 6 deg on; mode 2 unstable only at 40
    hump = xr_where((lam > 19.4) & (lam < 25), 0.01, -0.01)
    d = ds.delta.copy()
    tip = d.sel(configuration="tip store")
    tip.loc[dict(mode=2)] = xr_where(lam > 40, 0.01, -0.01).values
    for phi in tip.ply_angle.values:
        tip.loc[dict(ply_angle=phi, mode=3)] = hump.values if phi >= 6 else -0.01
    d.loc[dict(configuration="tip store")] = tip
    ds["delta"] = d
    assert decide("hump_mode_switch", with_(data, "fig10_hump", ds)) == "reproduced"


def xr_where(cond, a, b):
    return cond.copy(data=np.where(cond, a, b))


def test_claims_json_command():
    res = subprocess.run([sys.executable, "-m", "wingaero", "claims", "--json"], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)
    assert {"claim", "figure", "criterion", "number", "verdict"} <= set(rows[0])
    assert {r["verdict"] for r in rows} <= set(VERDICTS)


def test_a_claim_decided_on_a_sub_range_names_it_and_shows_the_rest(data):
    """Kirchhoff below shear only at negative ply angles: the 0-90 deg verdict stands, the number says its
    range, and the same criterion over every computed angle sees the negative ones."""
    ds = data["fig06_07_clean_flutter"].copy(deep=True)
    v = ds.flutter_speed_parameter
    k, s = v.sel(theory=KIRCHHOFF), v.sel(theory=SHEAR)
    negative = v.ply_angle < 0
    ds["flutter_speed_parameter"].loc[dict(theory=KIRCHHOFF)] = xr.where(negative, 0.9 * s, 1.1 * s).transpose(*k.dims)
    ds["has_flutter"][:] = 1
    row = next(r for r in evaluate(with_(data, "fig06_07_clean_flutter", ds))
               if r["name"] == "kirchhoff_overestimates_flutter_speed")
    # the criterion holds on 0-90 deg, but a visible shear effect was a calibration target: fitted
    assert row["verdict"] == "fitted" and row["number"].startswith("phi = 0 to 90 deg:")
    assert row["ply_angles_all"] == "-90 to 90 deg" and row["verdict_all"] == "partly"
    assert "ratio 0.9000-1.1000" in row["number_all"] and "(100 %)" in row["number"]


def row_of(name, data):
    return next(r for r in evaluate(data) if r["name"] == name)


def test_a_calibration_target_never_reads_reproduced(data, monkeypatch):
    """Every claim whose landmarks include a calibration target turns "reproduced" into "fitted"; the rule reads
    wingaero.landmarks.CALIBRATION, so a claim is fitted because of the calibration, not by a label typed on it."""
    from wingaero import landmarks
    targets = [c for c in CLAIMS if c.calibration_targets]
    assert {c.name for c in targets} >= {"hump_mode_switch", "clean_flutter_speed_peaks_near_30",
                                         "kirchhoff_overestimates_flutter_speed"}
    for c in CLAIMS:
        assert set(c.landmarks) <= set(landmarks.BY_NAME), c.name
        assert c.verdict("reproduced") == ("fitted" if c.calibration_targets else "reproduced")
        assert c.verdict("partly") == "partly"
    monkeypatch.setattr(landmarks, "CALIBRATION", ())
    assert all(c.verdict("reproduced") == "reproduced" for c in CLAIMS)


def test_hump_switch_reads_fitted_where_its_criterion_holds(data):
    ds = data["fig10_hump"].copy(deep=True)
    lam = ds.speed_parameter
    d = ds.delta.copy()
    tip = d.sel(configuration="tip store")
    tip.loc[dict(mode=2)] = xr_where(lam > 40, 0.01, -0.01).values
    for phi in tip.ply_angle.values:
        tip.loc[dict(ply_angle=phi, mode=3)] = (xr_where((lam > 19.4) & (lam < 25), 0.01, -0.01).values
                                               if phi >= 6 else -0.01)
    d.loc[dict(configuration="tip store")] = tip
    ds["delta"] = d
    assert row_of("hump_mode_switch", with_(data, "fig10_hump", ds))["verdict"] == "fitted"


def test_shear_claims_ask_for_a_visible_excess(data):
    """The sign alone is partly; the same sign with a visible (2 %) median excess reproduces the frequency claim."""
    name = "kirchhoff_overestimates_flutter_frequency"
    assert row_of(name, data)["verdict"] in ("partly", "not")
    ds = data["fig06_07_clean_flutter"].copy(deep=True)
    v = ds.flutter_frequency_parameter
    ds["flutter_frequency_parameter"].loc[dict(theory=KIRCHHOFF)] = 1.03 * v.sel(theory=SHEAR)
    assert row_of(name, with_(data, "fig06_07_clean_flutter", ds))["verdict"] == "reproduced"
    ds["flutter_frequency_parameter"].loc[dict(theory=KIRCHHOFF)] = 1.01 * v.sel(theory=SHEAR)
    assert row_of(name, with_(data, "fig06_07_clean_flutter", ds))["verdict"] == "partly"


def test_peak_near_30_is_decided_at_every_sweep_angle(data):
    ds = data["fig06_07_clean_flutter"].copy(deep=True)
    straight = ds.flutter_speed_parameter.sel(sweep=0.0)
    row = row_of("clean_flutter_speed_peaks_near_30", data)
    assert all(f"Lambda = {s:g} deg" in row["number"] for s in ds.sweep.values)
    for s in ds.sweep.values:  # every sweep angle given the straight wing's curve: the criterion holds, fitted
        ds["flutter_speed_parameter"].loc[dict(sweep=s)] = straight
    assert row_of("clean_flutter_speed_peaks_near_30", with_(data, "fig06_07_clean_flutter", ds))["verdict"] == "fitted"


def test_frequency_jump_follows_the_mode3_frequencies(data):
    name = "flutter_frequency_jumps_to_mode3"
    ds = data["fig08_09_store_flutter"].copy(deep=True)
    jump = (ds.configuration == "tip store") & (ds.flutter_mode == 3)
    top = float(ds.flutter_frequency_parameter.where(ds.flutter_mode == 2).max())
    ds["flutter_frequency_parameter"] = ds.flutter_frequency_parameter.where(~jump, 1.5 * top)
    assert decide(name, with_(data, "fig08_09_store_flutter", ds)) == "reproduced"
    ds["flutter_mode"] = ds.flutter_mode.where(~jump, 2)
    assert decide(name, with_(data, "fig08_09_store_flutter", ds)) == "not"


def test_node_lines_verdict_follows_its_threshold(data, monkeypatch):
    name = "stores_and_ply_angle_shift_node_lines"
    assert decide(name, data) == "reproduced"
    monkeypatch.setattr(claims, "NODE_SHIFT", 1e3)
    assert decide(name, data) == "not"


def test_findings_lead_with_what_did_not_reproduce(data):
    from wingaero.report import LEAD, figure_box, findings_table
    rows = evaluate(data)
    table = findings_table(rows)
    positions = [table.index(f"**{r['verdict']}**", table.index(r["claim"])) for r in rows]
    ordered = [r["verdict"] for _, r in sorted(zip(positions, rows), key=lambda p: p[0])]
    assert ordered == sorted(ordered, key=LEAD.index)
    box = figure_box(rows, ("10",), "clockwise")
    assert "**fitted**" in box and "mirror image" in box and box.startswith(":::{admonition}")
    assert "mirror image" not in figure_box(rows, ("10",), "counter-clockwise")


@pytest.fixture(scope="module")
def lattice():
    from wingaero.reproduce import load
    return load(claims.AERODYNAMICS_DATASET)


def under(name, lattice):
    return next(r for r in claims.evaluate_aerodynamics(lattice) if r["name"] == name)


def test_the_lattice_dataset_decides_the_flutter_claims_and_says_why_not_the_rest(lattice):
    rows = claims.evaluate_aerodynamics(lattice)
    assert [r["name"] for r in rows] == [c.name for c in CLAIMS]
    for r in rows:
        assert r["decidable"] == (r["name"] not in claims.NOT_FROM_AERODYNAMICS_DATASET)
        assert (r["reason"] is None) == r["decidable"]
        for model in ("strip", "doublet-lattice"):
            assert (r[model] is None) != r["decidable"]
            assert r[model] is None or r[model]["verdict"] in VERDICTS
    assert {r["name"] for r in rows if r["decidable"]} >= {"tip_store_mode3_band", "no_jump_at_45_sweep"}


def test_the_lattice_datasets_strip_slice_decides_as_the_figure_datasets_on_its_grid(data, lattice):
    """The same criterion on the same numbers: the strip slice against the figure datasets at its ply angles."""
    phis = lattice.ply_angle.values
    thinned = {**data, **{name: data[name].sel(ply_angle=phis) for name in claims.FIGURE_SLICES}}
    for c, r in zip(CLAIMS, claims.evaluate_aerodynamics(lattice)):
        if r["decidable"]:
            assert r["strip"]["verdict"] == c.verdict(decide(c.name, thinned)), c.name


def test_a_lattice_verdict_follows_the_lattice_numbers(lattice):
    """Mode 3 made critical with the tip store at 45 deg sweep under the lattice alone: its verdict turns, strip's stays."""
    name = "no_jump_at_45_sweep"
    assert under(name, lattice)["doublet-lattice"]["verdict"] == "reproduced"
    ds = lattice.copy(deep=True)
    ds["flutter_mode"].loc[dict(aerodynamics="doublet-lattice", sweep=45.0, configuration="tip store")] = 3
    row = under(name, ds)
    assert row["doublet-lattice"]["verdict"] == "not" and row["strip"]["verdict"] == "reproduced"
    ds["flutter_mode"].loc[dict(aerodynamics="doublet-lattice", sweep=0.0, configuration="tip store")] = 2
    assert under("tip_store_mode3_band", ds)["doublet-lattice"]["verdict"] == "not"


def test_a_claim_needing_a_sweep_the_dataset_lacks_is_not_decided(lattice):
    row = under("mode2_critical_at_45_sweep", lattice.sel(sweep=[0.0, 30.0]))
    assert not row["decidable"] and "swept 45 deg" in row["reason"] and row["strip"] is None


def test_claims_command_adds_the_lattice_verdicts_under_a_new_key(capsys):
    from wingaero.cli import main
    assert main(["claims", "--json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert main(["claims", "--json", "--lattice"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [{k: v for k, v in r.items() if k != "aerodynamics"} for r in rows] == plain
    a = next(r for r in rows if r["name"] == "tip_store_mode3_band")["aerodynamics"]
    assert a["dataset"] == "doublet_lattice" and a["decidable"] and a["doublet-lattice"]["verdict"] in VERDICTS
