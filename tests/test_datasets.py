import os
import shutil
import stat

import numpy as np
import pytest
import xarray as xr

from wingaero import datasets
from wingaero.studies import STUDIES


def small(source="wingaero 0.1.0 (git 0123456789ab)"):
    ds = xr.Dataset({"x": ("n", np.arange(3.0), {"units": "m", "long_name": "a length"})},
                    coords={"n": ("n", [1, 2, 3], {"units": "1", "long_name": "index"})})
    return datasets.finalize(ds, "test", {"a": 1}, "A test dataset.").assign_attrs(source=source)


def test_round_trip_with_cf_attributes(tmp_path):
    path = datasets.write(small(), "t", tmp_path)
    back = datasets.read("t", tmp_path)
    assert back.attrs["Conventions"] == "CF-1.11" and "wingaero" in back.attrs["source"]
    xr.testing.assert_identical(back.x, small().x)
    assert path.name == "t.nc"


def test_interrupted_write_leaves_the_old_file_whole(tmp_path, monkeypatch):
    datasets.write(small(), "t", tmp_path)
    before = (tmp_path / "t.nc").read_bytes()

    def boom(self, path, **kw):
        open(path, "wb").write(b"partial")
        raise KeyboardInterrupt
    monkeypatch.setattr(xr.Dataset, "to_netcdf", boom)
    with pytest.raises(KeyboardInterrupt):
        datasets.write(small(), "t", tmp_path)
    assert (tmp_path / "t.nc").read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["t.nc"]


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_written_files_honour_the_umask(tmp_path, umask, mode):
    """A dataset is created as any file of the user's: readable by a group that shares the data folder when the
    umask lets it (the temporary file it is renamed from is not mkstemp's 0600)."""
    old = os.umask(umask)
    try:
        path = datasets.write(small(), "t", tmp_path)
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == mode


def _stamp(path):
    st = path.stat()
    return path.read_bytes(), st.st_ino, st.st_mtime_ns


def test_update_leaves_a_file_that_agrees_within_the_gate_untouched(tmp_path):
    """Recomputed values within the gate, another commit and date: the file is not even rewritten."""
    datasets.write(small(), "t", tmp_path)
    before = _stamp(tmp_path / "t.nc")
    again = small()
    again["x"] = again.x * (1 + 1e-9)
    again.attrs.update(source="wingaero 9.9 (git 0123456789ab)", history="2099-01-01T00:00:00Z created")
    line = datasets.update(again, "t", tmp_path)
    assert _stamp(tmp_path / "t.nc") == before and "kept" in line and "1.0e-09" in line


@pytest.mark.parametrize("change, reason", [
    (lambda ds: ds.assign(x=ds.x * (1 + 1e-4)), "x changed by 1.0e-04"),
    (lambda ds: ds.assign(x=ds.x.assign_attrs(long_name="another length")), "x.long_name"),
    (lambda ds: ds.assign_attrs(summary="Another summary."), "summary"),
    (lambda ds: ds.assign_attrs(parameters='{"a": 2}'), "parameters"),
    (lambda ds: ds.assign_coords(n=("n", [1, 2, 4], ds.n.attrs)), "n grid"),
    (lambda ds: ds.assign(label=("n", ["a", "b", "c"], {"units": "1", "long_name": "label"})), "variables"),
])
def test_update_rewrites_a_file_that_changed(tmp_path, change, reason):
    """Values beyond the gate, a text, an attribute, the grid or the variables: rewritten, and the line says why."""
    datasets.write(small(), "t", tmp_path)
    new = change(small())
    line = datasets.update(new, "t", tmp_path)
    assert "rewritten" in line and reason in line, line
    assert datasets.difference(datasets.read("t", tmp_path), new)[0] is None


def test_a_kept_file_computed_from_uncommitted_changes_takes_the_clean_commit_that_confirms_it(tmp_path):
    datasets.write(small("wingaero 0.1.0 (git 0123456789ab-dirty)"), "t", tmp_path)
    again = small("wingaero 0.1.0 (git fedcba987654)")
    again["x"] = again.x * (1 + 1e-9)
    line = datasets.update(again, "t", tmp_path)
    back = datasets.read("t", tmp_path)
    assert "now citable" in line and back.attrs["source"] == again.attrs["source"]
    assert "first computed by wingaero 0.1.0 (git 0123456789ab-dirty)" in back.attrs["history"]
    np.testing.assert_array_equal(back.x, small().x)  # the stored values are the file's, not the recomputed ones
    assert "kept (" in datasets.update(again, "t", tmp_path)  # once citable, left alone


def test_a_file_written_from_uncommitted_changes_says_so(tmp_path):
    line = datasets.update(small("wingaero 0.1.0 (git 0123456789ab-dirty)"), "t", tmp_path)
    assert "written (new)" in line and "not citable" in line
    assert "not citable" not in datasets.update(small().assign(x=small().x * 2), "u", tmp_path)


@pytest.mark.parametrize("source, ok", [("wingaero 0.1.0 (git 0123456789ab)", True),
                                        ("wingaero 0.1.0 (git 0123456789ab-dirty)", False),
                                        ("wingaero 0.1.0 (git unknown)", False), ("unknown", False)])
def test_citable_sources(source, ok):
    assert datasets.citable(source) is ok


@pytest.mark.parametrize("name", sorted(p.stem for p in (datasets.ROOT / "data").glob("*.nc")))
def test_every_committed_dataset_names_a_clean_commit_of_the_history(name):
    """A dataset can be cited only when the commit it names computed it: never -dirty, and in the history."""
    import subprocess
    source = datasets.read(name, datasets.ROOT / "data").attrs["source"]
    assert datasets.citable(source), source
    commit = source.split("git ")[1].rstrip(")")
    found = subprocess.run(["git", "cat-file", "-e", f"{commit}^{{commit}}"], cwd=datasets.ROOT, capture_output=True)
    assert found.returncode == 0, f"{name}: {commit} is not a commit of this repository"


def test_a_recomputed_dataset_leaves_its_committed_file_byte_identical(tmp_path):
    """Goland's V-g diagram (a few seconds at full resolution) recomputed over a copy of the committed file:
    the values differ from it by round-off (BLAS), the file stays byte for byte what was committed."""
    from wingaero.engine import Engine
    from wingaero.reproduce import generate
    shutil.copy2(datasets.ROOT / "data" / "goland_vg.nc", tmp_path)
    before = _stamp(tmp_path / "goland_vg.nc")
    generate("goland_vg", fast=False, engine=Engine(1), directory=tmp_path)
    assert _stamp(tmp_path / "goland_vg.nc") == before


def test_finalize_rejects_a_variable_without_units():
    ds = xr.Dataset({"x": ("n", np.arange(3.0), {"long_name": "no units"})})
    with pytest.raises(ValueError, match="'x'"):
        datasets.finalize(ds, "bad", {}, "summary")


def test_finalize_rejects_an_empty_summary():
    ds = xr.Dataset({"x": ("n", np.arange(3.0), {"units": "m", "long_name": "a length"})})
    with pytest.raises(ValueError, match="summary"):
        datasets.finalize(ds, "bad", {}, "  ")


def test_largest_change_on_shared_coordinates():
    a = small()
    b = a.isel(n=[0, 2]).copy(deep=True)
    b["x"] = b.x * (1 + 1e-3)
    worst = datasets.largest_change(b, a)
    assert worst["x"] == pytest.approx(2e-3 / 2, rel=1e-6)
    c = b.copy(deep=True)
    c["x"][0] = np.nan
    assert datasets.largest_change(c, a)["x"] == np.inf


def _perturbable(var):
    """Index of the smallest element above the comparison floor (the hardest to notice), or None."""
    y = np.asarray(var.values, float)
    finite = np.isfinite(y)
    if not finite.any():
        return None
    scale = np.nanmax(np.abs(y))
    candidates = np.flatnonzero(finite.ravel() & (np.abs(y.ravel()) > datasets.FLOOR * scale))
    if candidates.size == 0:
        return None
    return np.unravel_index(candidates[np.argmin(np.abs(y.ravel()[candidates]))], y.shape)


@pytest.mark.parametrize("name", sorted(p.stem for p in (datasets.ROOT / "data").glob("*.nc")))
def test_regression_gate_catches_one_changed_element(name):
    """Raising one element by 1e-4 (relative) of each committed variable fails the regression gate (1e-6)."""
    committed = datasets.read(name, datasets.ROOT / "data")
    checked = 0
    for v, var in committed.data_vars.items():
        if not np.issubdtype(var.dtype, np.floating):
            continue
        index = _perturbable(var)
        if index is None:
            continue
        changed = committed.copy(deep=True)
        values = changed[v].values
        values[index] *= 1 + 1e-4
        changed[v].values = values
        worst = datasets.largest_change(changed, committed)
        assert worst[v] > datasets.GATE, f"{name}.{v}: a 1e-4 change of one element went unnoticed"
        checked += 1
    assert checked, f"{name}: no variable checked"


def cf_report(path, tmp_path):
    """The IOOS compliance checker's CF-1.11 findings for one file: {priority: [messages]}.

    The checker cannot order string-valued coordinates (theory, configuration, ...): it prints a
    warning that its monotonicity check raised on them ("possibly indicate compliance checker
    issues") and reports nothing for that check."""
    import json
    from compliance_checker.runner import CheckSuite, ComplianceChecker
    CheckSuite.load_all_available_checkers()
    out = tmp_path / "report.json"
    ComplianceChecker.run_checker(str(path), ["cf:1.11"], 0, "lenient", output_filename=str(out),
                                  output_format="json")
    report = json.loads(out.read_text())["cf:1.11"]
    return {level: [m for check in report[f"{level}_priorities"] for m in check["msgs"]]
            for level in ("high", "medium", "low")}


@pytest.mark.parametrize("name", sorted(STUDIES))
def test_every_committed_dataset_passes_the_cf_checker(name, tmp_path):
    """CF-1.11 as checked by an independent checker (IOOS compliance-checker), not only as declared."""
    report = cf_report(datasets.data_dir() / f"{name}.nc", tmp_path)
    assert report == {"high": [], "medium": [], "low": []}
    ds = datasets.read(name)
    assert ds.attrs["summary"].strip() and ds.attrs["title"].strip()
    for var in ds.data_vars.values():  # 0/1 indicators are CF flags
        if var.name.startswith("has_"):
            assert list(var.attrs["flag_values"]) == [0, 1] and len(var.attrs["flag_meanings"].split()) == 2


def test_a_sweep_dataset_with_its_string_labels_passes_the_cf_checker(tmp_path):
    """``wingaero sweep`` writes string variables (the mode names) and Mach numbers; CF-1.11 all the same."""
    from wingaero.cases import read_case_data
    from wingaero.engine import Engine
    from wingaero.sweep import parse_vary, sweep
    data = read_case_data("goland")
    ds = sweep(data, [parse_vary("flow.density=0.6,1.225", data)], Engine(1))
    assert ds.flutter_mode_label.dtype.kind == "U" and "flutter_mach" in ds
    assert cf_report(datasets.write(ds, "labels", tmp_path), tmp_path) == {"high": [], "medium": [], "low": []}


def test_the_cf_checker_catches_a_fill_value_on_a_coordinate(tmp_path):
    """The check above can fail: a coordinate with _FillValue (what xarray writes by default) is an error."""
    path = tmp_path / "bad.nc"
    small().to_netcdf(path, engine="h5netcdf", encoding={"n": {"_FillValue": -1}})
    assert any("_FillValue" in m for m in cf_report(path, tmp_path)["high"])


def test_a_grid_that_differs_in_its_last_bit_is_the_same_grid():
    """numpy.geomspace differs in its last bit between libm builds: such a grid is the same one (the values are
    then compared on it), a grid moved by more than round-off is another."""
    import xarray as xr
    from wingaero.datasets import GRID_RTOL, difference
    k = np.geomspace(1e-3, 10.0, 41)
    old = xr.Dataset({"c": ("k", np.cos(k))}, coords={"k": k})
    ulp = old.assign_coords(k=np.nextafter(k, np.inf))
    assert difference(ulp, old) == (None, 0.0)
    moved = old.assign_coords(k=k * (1 + 100 * GRID_RTOL))
    assert difference(moved, old)[0] == "its k grid changed"


def test_the_fast_mode_never_writes_over_the_committed_files(monkeypatch, tmp_path):
    from wingaero.reproduce import directory_of
    monkeypatch.delenv("WINGAERO_DATA", raising=False)
    monkeypatch.setenv("WINGAERO_FAST", "1")
    assert directory_of() == datasets.data_dir() / "fast"
    assert directory_of(fast=False) == datasets.data_dir()
    monkeypatch.setenv("WINGAERO_DATA", str(tmp_path))  # a folder named for the run holds whatever it computes
    assert directory_of() == tmp_path
    monkeypatch.setenv("WINGAERO_FAST", "0")
    assert directory_of() == tmp_path and directory_of(fast=True) == tmp_path


@pytest.fixture
def counted_study(monkeypatch, tmp_path):
    """Registered studies that count their runs (names of real ones, so that load_committed knows them: one of them
    read as committed), slow enough for a second caller to arrive while one runs; the data directory a temporary
    one, and the temporary folder too (where a build keeps its markers)."""
    from wingaero import reproduce
    runs = []

    def study(fast=False, engine=None):
        runs.append(fast)
        import time
        time.sleep(0.3)
        return small()
    for name in ("fig03_warping", "calibration"):
        monkeypatch.setitem(reproduce.STUDIES, name, study)
    monkeypatch.setenv("WINGAERO_DATA", str(tmp_path))
    monkeypatch.setenv("WINGAERO_FAST", "0")
    monkeypatch.delenv(reproduce.BUILD, raising=False)
    monkeypatch.delenv(reproduce.EVERY_PAGE, raising=False)
    (tmp_path / "tmp").mkdir()
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path / "tmp"))
    return runs


def test_a_book_build_computes_each_dataset_once_whoever_asks(counted_study, monkeypatch, tmp_path):
    """Pages read in parallel ask for a dataset in any order: under one build name it is computed once, a page
    asking while it is computed waits and reads the file; another build, or none, computes it again."""
    from concurrent.futures import ThreadPoolExecutor
    from wingaero import reproduce
    monkeypatch.setenv(reproduce.BUILD, "first")
    with ThreadPoolExecutor(3) as pool:  # each thread opens the lock file itself, as another process would
        for result in [pool.submit(reproduce.generate, "fig03_warping") for _ in range(3)]:
            result.result()
    assert len(counted_study) == 1
    reproduce.load("fig03_warping")
    assert len(counted_study) == 1
    monkeypatch.setenv(reproduce.BUILD, "second")
    reproduce.load("fig03_warping")  # a build of some pages reads the file
    assert len(counted_study) == 1
    monkeypatch.setenv(reproduce.EVERY_PAGE, "1")
    reproduce.load("fig03_warping")  # a build of every page shows the dataset as it computes it
    reproduce.load("fig03_warping")
    assert len(counted_study) == 2
    datasets.write(small(), "calibration", tmp_path)
    reproduce.load("calibration")  # but reads the slow ones as committed
    assert len(counted_study) == 2
    monkeypatch.delenv(reproduce.BUILD)
    monkeypatch.delenv(reproduce.EVERY_PAGE)
    reproduce.generate("fig03_warping")
    reproduce.generate("fig03_warping")
    assert len(counted_study) == 4
    assert not any(p.suffix in (".lock", ".done") for p in tmp_path.iterdir())  # no marker beside the datasets


def test_a_dataset_that_failed_in_a_build_is_computed_again(counted_study, monkeypatch):
    """A study that raised leaves no marker and releases its lock: the next page that asks computes it."""
    from wingaero import reproduce
    monkeypatch.setenv(reproduce.BUILD, "failing")
    good = reproduce.STUDIES["fig03_warping"]

    def broken(fast=False, engine=None):
        raise RuntimeError("a study that fails")
    monkeypatch.setitem(reproduce.STUDIES, "fig03_warping", broken)
    with pytest.raises(RuntimeError):
        reproduce.generate("fig03_warping")
    monkeypatch.setitem(reproduce.STUDIES, "fig03_warping", good)
    reproduce.generate("fig03_warping")
    assert len(counted_study) == 1
