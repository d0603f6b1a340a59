"""The landmarks of the paper's statements, and the search for the wing it computed."""
from dataclasses import replace

import numpy as np
import pytest

from wingaero import datasets, landmarks as lm
from wingaero.engine import Engine
from wingaero.paper import PaperCase, load_paper_case
from wingaero.studies import calibration as cal

COMMITTED = datasets.ROOT / "data"


@pytest.fixture(scope="module")
def committed():
    return datasets.read("calibration", COMMITTED)


def test_the_split_is_fixed_and_recorded(committed):
    assert set(lm.CALIBRATION).isdisjoint(lm.HELD_OUT)
    assert set(lm.CALIBRATION) | set(lm.HELD_OUT) == set(lm.BY_NAME)
    assert committed.attrs["calibration_landmarks"].split(",") == list(lm.CALIBRATION)
    assert committed.attrs["held_out_landmarks"].split(",") == list(lm.HELD_OUT)
    assert list(committed.mismatch.dims) == list(cal.UNKNOWNS)


def curves(**change):
    """Curves on which every landmark holds exactly (a clean peak at 30 deg, mode 3 from 6 to 20 deg, ...)."""
    phis, tips = lm.GRIDS["clean"], lm.GRIDS["tip"]
    clean = {"clean_speed": 10 - ((phis - 30) / 30) ** 2 * 5, "kirchhoff_speed": 1.05 * (10 - ((phis - 30) / 30) ** 2 * 5),
             "clean_mode2_onset": 15.0, "divergence_free": np.array([20, 15, 10]), "error": 0.0}
    stores = {"tip_speed": np.full(tips.size, 19.5), "tip_mode": np.where((tips >= 6) & (tips <= 20), 3, 2),
              "swept_mode": np.full(lm.GRIDS["swept"].size, 2), "tip_mode2_onset": 16.0, "error": 0.0}
    for key, value in change.items():
        (clean if key in clean else stores)[key] = value
    return clean, stores


def test_every_landmark_holds_on_curves_that_say_what_the_paper_says():
    out = lm.evaluate(*curves())
    assert out["switch_angle"][0] == 5.5 and out["tip_mode3_band"][0] == 20.0
    assert out["clean_peak_angle"][0] == pytest.approx(30.0, abs=1e-9)
    # the grid's switch lies half-way between 5 and 6; its mismatch is exactly 0
    assert all(m == 0 for _, m in out.values()), out


@pytest.mark.parametrize("change, name, expected", [
    ({"tip_mode": np.full(lm.GRIDS["tip"].size, 2)}, "switch_angle", lm.CAP),      # mode 3 never critical
    ({"tip_speed": np.full(lm.GRIDS["tip"].size, 21.45)}, "switch_speed", 1.0),   # 10 % above 19.5
    ({"kirchhoff_speed": 1.01 * (10 - ((lm.GRIDS["clean"] - 30) / 30) ** 2 * 5)}, "shear_effect", 0.5),
    ({"clean_mode2_onset": 16.8}, "clean_mode2_first_at_6", 1.0),                  # 5 % above the tip store's
    ({"divergence_free": np.array([20, 22, 10])}, "forward_sweep_narrows", 2.0),  # 2 angles too many at -15
    ({"swept_mode": np.array([3] + [2] * 9)}, "swept_mode2", 1.0),
])
def test_a_landmark_moves_by_the_unit_its_target_names(change, name, expected):
    assert lm.evaluate(*curves(**change))[name][1] == pytest.approx(expected, rel=1e-9)


def test_the_tip_band_counts_a_second_band():
    tips = lm.GRIDS["tip"]
    mode = np.where(((tips >= 6) & (tips <= 20)) | (tips >= 60), 3, 2)
    assert lm.evaluate(*curves(tip_mode=mode))["tip_mode3_band"][1] == pytest.approx(min(lm.CAP, 1 + 8.0))


def test_the_store_offset_reading_mirrors_the_store():
    aft, ahead = PaperCase(), PaperCase(store_offset_reading="ahead")
    s1, s2 = aft.wing(10.0, configuration="tip store").stores[0], ahead.wing(10.0, configuration="tip store").stores[0]
    assert s1.cg_offset == -s2.cg_offset == aft.tip_store_offset
    with pytest.raises(ValueError, match="paper.store_offset_reading"):
        PaperCase(store_offset_reading="sideways")


def test_a_fast_grid_point_recomputes_the_committed_dataset(committed):
    """Two wings of the committed grid, recomputed: every landmark's value and mismatch agree."""
    points = [dict(cal.FORMER), {**cal.FORMER, "aspect_ratio": 4.0, "ply_angle_sense": "counter-clockwise"}]
    rows = cal._evaluate(points, load_paper_case(), Engine(1), "test")
    for point, (ev, _) in zip(points, rows):
        at = committed.sel(point)
        for name, (value, mismatch) in ev.items():
            stored = float(at.landmark_value.sel(landmark=name))
            assert np.isnan(value) == np.isnan(stored), name
            assert np.isnan(value) or value == pytest.approx(stored, rel=1e-6, abs=1e-9), name
            assert mismatch == pytest.approx(float(at.landmark_mismatch.sel(landmark=name)), rel=1e-6, abs=1e-9), name


def test_the_baseline_follows_the_decision(committed):
    """When the search's best fits clearly better, paper-wing.toml is that wing; otherwise the former one."""
    replace_it, _ = cal.baseline_decision(committed)
    expected = {n: committed[f"set_{n}"].values[0 if replace_it else 1] for n in cal.UNKNOWNS}
    point = cal.case_point(load_paper_case())
    for name, value in expected.items():
        assert point[name] == (pytest.approx(float(value)) if name in cal.CONTINUOUS else str(value)), name


def test_the_decision_rule_can_come_out_either_way(committed):
    ds = committed.copy(deep=True)
    ds["set_mismatch"][0] = ds["set_mismatch"][1]  # no better than the former assumption
    assert not cal.baseline_decision(ds)[0]
    ds["set_mismatch"][0] = 0.5 * ds["set_mismatch"][1]
    ds["set_held_out_mismatch"][0] = ds["set_held_out_mismatch"][1]
    assert cal.baseline_decision(ds)[0]


def test_paper_case_sets_each_unknown():
    case = cal.paper_case({"aspect_ratio": 4.0, "thickness_ratio": 0.045, "root_warping": "free"})
    assert case.semispan == pytest.approx(2.0 * case.chord) and case.thickness == pytest.approx(0.045 * case.chord)
    assert case.wing(0.0).warping == "free"
    assert cal.case_point(replace(case, warping="restrained"))["root_warping"] == "restrained"


def test_the_book_reads_the_committed_search_rather_than_repeating_it(tmp_path, monkeypatch, committed):
    """At full resolution a data directory without the file gets the checkout's committed one (not a 22-minute run)."""
    from wingaero.reproduce import load_committed
    monkeypatch.setenv("WINGAERO_DATA", str(tmp_path))
    monkeypatch.setenv("WINGAERO_FAST", "0")
    ds = load_committed("calibration")
    assert ds.attrs["history"] == committed.attrs["history"] and not (tmp_path / "calibration.nc").exists()


def test_identification_reads_the_profiles_against_the_rule_fixed_beforehand():
    """A synthetic mismatch over two unknowns (the others fixed): aspect ratio identified (one value within
    IDENTIFIED_WITHIN of the best), thickness only partly (two of three)."""
    import xarray as xr
    names = list(cal.UNKNOWNS)
    coords = {n: [cal.UNKNOWNS[n].grid[0]] for n in names}
    coords["aspect_ratio"], coords["thickness_ratio"] = [4.0, 6.0], [0.02, 0.03, 0.045]
    mismatch = np.array([[1.0, 1.05, 2.0], [1.5, 1.6, 3.0]])
    shape = [len(coords[n]) for n in names]
    order = [names.index("aspect_ratio"), names.index("thickness_ratio")]
    full = np.moveaxis(mismatch.reshape(2, 3, *([1] * (len(names) - 2))), [0, 1], order).reshape(shape)
    ds = xr.Dataset({"mismatch": (names, full)}, coords=coords)
    out = cal.identification(ds)
    assert cal.IDENTIFIED_WITHIN == 0.10
    assert out["aspect_ratio"] == ([4.0], 2, "yes")
    assert out["thickness_ratio"] == ([0.02, 0.03], 3, "partly")
    assert out["root_warping"][2] == "not varied"
