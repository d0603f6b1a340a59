import numpy as np
import pytest

from wingaero import pk, refine
from wingaero.aerodynamics import Flow
from wingaero.flutter import FlutterSystem, flutter_point
from wingaero.galerkin import Discretization
from wingaero.wing import Store

from conftest import plate


@pytest.fixture(scope="module")
def goland_system():
    from conftest import GOLAND
    from wingaero.section import BeamSection
    from wingaero.wing import Wing
    return FlutterSystem(Wing(6.096, 1.8288, BeamSection(**GOLAND)), Flow(), Discretization(8))


def test_goland_flutter_matches_exact_solution(goland_system):
    """Reference README section 1: 136.98 m/s, 70.03 rad/s, k = 0.467 (exact C(k), continuous beam).

    Measured: 2.2e-4 and 1.7e-4 below them (our exact solution agrees with the Galerkin one to
    1e-10, so this is the rounding of the published inputs); k to the 3 digits given.
    """
    r = goland_system.flutter(max_speed=400.0)
    assert r.speed == pytest.approx(136.98, rel=3e-4)
    assert r.angular_frequency == pytest.approx(70.03, rel=3e-4)
    assert r.reduced_frequency == pytest.approx(0.467, rel=2e-3)
    assert r.mode == 2


def test_k_method_and_pk_agree(goland_system):
    r = goland_system.flutter(max_speed=400.0)
    assert r.pk_speed == pytest.approx(r.speed, rel=1e-6)
    assert r.pk_angular_frequency == pytest.approx(r.angular_frequency, rel=1e-6)


@pytest.mark.parametrize("off", [1e-3, -1e-2])
def test_pk_check_started_off_the_root_iterates_to_it(goland_system, off):
    """From the k-method's point the p-k root is one Newton step away; started off it, the check iterates and finds
    the same root."""
    r = goland_system.flutter(max_speed=400.0)
    shape = goland_system.neutral_shape(r)
    speed, omega = goland_system.pk_flutter(r.speed * (1 + off), r.angular_frequency, shape)
    assert speed == pytest.approx(r.pk_speed, rel=1e-9)
    assert omega == pytest.approx(r.pk_angular_frequency, rel=1e-9)


def _counted_tracks(monkeypatch):
    """The speeds of every p-k track from here on."""
    speeds, track = [], pk.pk_track
    monkeypatch.setattr(pk, "pk_track", lambda system, speed, *a, **k: (speeds.append(speed),
                                                                         track(system, speed, *a, **k))[1])
    return speeds


@pytest.mark.parametrize("aerodynamics", ["strip", "doublet-lattice"])
def test_root_derivative_matches_central_differences_of_tracks(aerodynamics):
    """dP/dV of the p-k root by perturbation against central differences of converged tracks 1e-6 V either side:
    measured 8e-10 (strip) and 1.1e-9 (lattice) apart here, at most 2e-9 on the 37-angle ply sweep of the
    benchmarks, the differences' own error; leaving out the consistency term moves it by 7 to 13 %."""
    panels = (4, 12) if aerodynamics == "doublet-lattice" else None
    system = FlutterSystem(plate(30.0), Flow(aerodynamics=aerodynamics, panels=panels), Discretization(6))
    r = system.flutter(1500.0, pk_check=False)
    ref = system.neutral_shape(r)[:, None]
    p, shape = system.pk_track(r.speed, [r.angular_frequency], ref)
    dp = pk.root_derivative(system, r.speed, p[0], shape[:, 0])
    above, below = (system.pk_track(r.speed * (1 + h), [r.angular_frequency], ref)[0][0] for h in (1e-6, -1e-6))
    assert abs(dp / ((above - below) / (2e-6 * r.speed)) - 1) < 1e-7


@pytest.mark.parametrize("off", [0.0, 3e-11, -8e-11])
def test_one_track_agrees_with_two(goland_system, monkeypatch, off):
    """Started ``off`` the k-method point, within the tolerance, one track and a Newton step decide the check; with
    that step refused the two tracks' secant gives the same point: measured 2e-15 apart (speed), 8e-15
    (frequency) at -8e-11, and at most 4e-14 on plates under strip theory and the lattice. A slope 12 % off (the
    consistency term left out) would move the speed by about 1e-11 here."""
    r = goland_system.flutter(400.0, pk_check=False)
    shape = goland_system.neutral_shape(r)
    speeds = _counted_tracks(monkeypatch)
    one = goland_system.pk_flutter(r.speed * (1 + off), r.angular_frequency, shape)
    assert len(speeds) == 1
    monkeypatch.setattr(pk, "newton_check", lambda *a, **k: None)
    two = goland_system.pk_flutter(r.speed * (1 + off), r.angular_frequency, shape)
    assert len(speeds) == 3
    assert one == pytest.approx(two, rel=1e-13)


def test_pk_check_off_the_k_method_branch_falls_back_to_two_tracks(goland_system, monkeypatch):
    """Started 1e-5 off the k-method's frequency the track still converges to its root, but the root is then farther
    from the frequency given than the on-branch guard allows (1e-6): two tracks decide, on the same root to the
    tracks' tolerance (1e-10 in the frequency; measured 3e-13 apart in the speed)."""
    r = goland_system.flutter(400.0, pk_check=False)
    shape = goland_system.neutral_shape(r)
    speeds = _counted_tracks(monkeypatch)
    one = goland_system.pk_flutter(r.speed, r.angular_frequency, shape)
    two = goland_system.pk_flutter(r.speed, r.angular_frequency * (1 + 1e-5), shape)
    assert len(speeds) == 3 and speeds[2] == pytest.approx(r.speed * (1 + pk.TRACK_STEP), rel=1e-15)
    assert one == pytest.approx(two, rel=1e-10)


def test_a_root_too_sensitive_for_the_linearisation_falls_back_to_two_tracks(goland_system, monkeypatch):
    """Where the root's derivative says it would move by more than ONE_BRANCH over TRACK_STEP (towards a
    coalescence) the Newton step is refused though the track landed on the k-method's root: two tracks decide."""
    r = goland_system.flutter(400.0, pk_check=False)
    shape = goland_system.neutral_shape(r)
    derivative = pk.root_derivative
    monkeypatch.setattr(pk, "root_derivative", lambda system, speed, p, a: derivative(system, speed, p, a) * 1e4)
    speeds = _counted_tracks(monkeypatch)
    goland_system.pk_flutter(r.speed, r.angular_frequency, shape)
    assert len(speeds) >= 2 and speeds[1] == pytest.approx(r.speed * (1 + pk.TRACK_STEP), rel=1e-15)


def test_pk_damping_changes_sign_at_the_flutter_speed(goland_system):
    r = goland_system.flutter(max_speed=400.0)
    ds = goland_system.vg_dataset([0.97 * r.speed, 1.03 * r.speed])
    g = ds.damping.sel(mode=r.mode).values
    assert g[0] < 0 < g[1]
    assert np.all(ds.damping.isel(speed=0).values < 0)


def test_no_flutter_below_the_search_limit_is_a_result(goland_system):
    r = goland_system.flutter(max_speed=100.0)
    assert r.speed is None and r.mode is None and r.max_speed == 100.0


def test_vacuum_has_no_flutter(goland_system):
    r = FlutterSystem(goland_system.wing, Flow(density=0.0)).flutter()
    assert r.speed is None


def test_flutter_converges_with_terms(goland_system):
    speeds = [flutter_point(goland_system.wing, Flow(), Discretization(n), 400.0).speed for n in (3, 5, 8)]
    assert abs(speeds[1] / speeds[2] - 1) < 1e-5 and abs(speeds[0] / speeds[2] - 1) < 1e-3


def test_rational_theodorsen_close_to_exact(goland_system):
    exact = goland_system.flutter(400.0).speed
    rational = flutter_point(goland_system.wing, Flow(theodorsen="rational"), Discretization(8), 400.0).speed
    assert rational == pytest.approx(exact, rel=1e-3) and rational != exact


def test_coarse_k_grid_is_refined_to_the_same_answer(goland_system):
    fine = goland_system.flutter(400.0, points=60).speed
    assert goland_system.flutter(400.0, points=6).speed == pytest.approx(fine, rel=1e-9)


@pytest.mark.parametrize("angle", [0.0, 30.0, 90.0])
def test_shear_and_kirchhoff_plates_both_checked_by_pk(angle):
    for shear in (True, False):
        r = flutter_point(plate(angle, shear=shear), Flow(), Discretization(6), 1500.0)
        assert r.speed is not None
        assert r.pk_speed == pytest.approx(r.speed, rel=1e-6)


def test_flutter_unchanged_by_splitting_a_store(goland_system):
    wing = goland_system.wing
    one = wing.with_(stores=(Store(0.6, 40.0, -0.1, 0.3),))
    two = wing.with_(stores=(Store(0.6, 20.0, -0.1, 0.3), Store(0.6, 20.0, -0.1, 0.3)))
    assert flutter_point(two, max_speed=400.0).speed == pytest.approx(flutter_point(one, max_speed=400.0).speed, rel=1e-9)


def test_vg_dataset_is_complete(goland_system):
    ds = goland_system.vg_dataset(np.linspace(10, 200, 12))
    assert set(ds.dims) == {"speed", "mode"}
    for name, var in ds.data_vars.items():
        assert {"units", "long_name"} <= set(var.attrs), name
        assert np.all(np.isfinite(var.values)), name
    # branches keep their identity: frequencies start at the in-vacuo values
    np.testing.assert_allclose(ds.frequency.isel(speed=0), ds.vacuum_frequency, rtol=0.05)


def test_hump_mode_is_caught_whatever_the_grid():
    """The paper wing as assumed before the calibration (AR 6), tip store, phi = 5 deg: branch 3 is unstable only
    over a band of speeds (Fig. 10)."""
    from wingaero.studies.calibration import FORMER, paper_case
    case = paper_case(FORMER)
    system = FlutterSystem(case.wing(5.0, 0.0, "tip store"), case.flow, Discretization(8))
    vmax = case.max_speed
    fine = system.flutter(vmax, points=60)
    assert fine.mode == 3 and fine.pk_speed == pytest.approx(fine.speed, rel=1e-8)
    for points in (4, 8, 24):
        assert system.flutter(vmax, points=points).speed == pytest.approx(fine.speed, rel=1e-9)
    speeds = np.linspace(0.05, 2.0, 80) * fine.speed
    g = system.vg_dataset(speeds).damping.sel(mode=3).values
    assert g[speeds < 0.97 * fine.speed].max() < 0 < g[(speeds > 1.03 * fine.speed) & (speeds < 1.2 * fine.speed)].min()
    assert g[-1] < 0  # stable again: a hump, not a hard flutter


@pytest.mark.parametrize("configuration, shear, phis", [
    ("clean", True, (-60.0, 6.0, 30.0)), ("tip store", True, (-60.0, 6.0, 30.0)),
    ("wing and tip stores", True, (-60.0, 6.0, 30.0)),
    ("clean", False, (-42.0,))])  # where accepting a followed pair at MAC 0.8 found a flutter point that is not there
def test_following_eigenpairs_finds_what_the_whole_eigenproblem_finds(configuration, shear, phis, monkeypatch):
    """Every local refinement (Brent, humps, the finer levels' secant, p-k) on followed eigenpairs against the same
    refinement with every eigenproblem solved whole (FOLLOW_MAC above 1 refuses every followed pair): a
    consistency check on the same matrices. Measured: flutter and p-k speeds agree to 5e-14 on 213 wings."""
    from wingaero import tracking
    from wingaero.convergence import certified_analysis
    from wingaero.paper import load_paper_case
    case = load_paper_case()
    wings = [case.wing(phi, sweep, configuration, shear=shear) for phi in phis for sweep in (0.0, 45.0)]

    def results():
        points = [certified_analysis(wing, case.flow, case.max_speed, warn=False).flutter for wing in wings]
        modes = [p.mode for p in points]
        speeds = np.array([[v or np.nan for v in (p.speed, p.pk_speed)] for p in points])
        return modes, speeds

    followed_modes, followed = results()
    monkeypatch.setattr(tracking, "FOLLOW_MAC", 1.01)
    whole_modes, whole = results()
    assert followed_modes == whole_modes
    assert np.array_equal(np.isnan(followed), np.isnan(whole))
    ok = ~np.isnan(whole)
    assert np.max(np.abs(followed[ok] / whole[ok] - 1), initial=0.0) < 1e-10


def _both_searches_give(system, max_speed, dense, pk=True):
    """The default k-grid's point, by the full and by the reduced search, is ``dense``'s (a denser grid's)."""
    for search in ("full", "reduced"):
        point = system.flutter(max_speed, search=search)
        assert point.mode == dense.mode, search
        assert point.speed == pytest.approx(dense.speed, rel=1e-8), search
        if pk:
            assert point.pk_speed == pytest.approx(point.speed, rel=1e-6), search


def test_a_sign_change_whose_branch_the_refinement_loses_is_tracked_across_the_step(monkeypatch):
    """A calibration wing where branch 2's sign change lies in a grid step too wide for its reference shape to
    pick the branch at both ends (k 0.0934-0.1026): the step is tracked on a finer grid and the root found there.
    Skipping the lost bracket reported branch 3 at 480 m/s; a grid ten times as dense, which loses nothing, gives
    branch 2 at 206.67 m/s (measured: the two agree to 3e-10, Brent's tolerance)."""
    from wingaero.studies.calibration import paper_case
    case = paper_case(dict(aspect_ratio=3.5, thickness_ratio=0.02, air_density=0.41, store_radius_of_gyration=0.1,
                           ply_angle_sense="counter-clockwise", store_offset_reading="aft", root_warping="free"))
    system = FlutterSystem(case.wing(20.0, 45.0, "tip store"), case.flow, Discretization(8))
    dense = system.flutter(case.max_speed, points=240, pk_check=False, search="full")
    calls = []
    retrack = refine.retracked_root
    monkeypatch.setattr(refine, "retracked_root", lambda *a, **kw: calls.append(a) or retrack(*a, **kw))
    assert dense.mode == 2
    _both_searches_give(system, case.max_speed, dense)
    assert calls, "the case no longer loses the bracket: it tests nothing"


def test_a_root_just_before_a_branch_loses_its_real_frequency_is_found():
    """The paper wing (Kirchhoff, 45 deg sweep, phi = -30 deg): branch 2 goes neutral at k = 0.146 and its Re mu
    reaches zero soon after, both inside one step of the k-grid (0.151 to 0.102), so g has the same sign at both
    ends and no sign change shows. Im mu does change sign across the step: that marks a "pole" crossing, which is
    tracked across the step. Missing it reported branch 4 at 650 m/s; a grid ten times as dense gives branch 2
    at 352 m/s (measured: the two agree to 1e-10)."""
    from wingaero.kmethod import crossings
    from wingaero.paper import load_paper_case
    case = load_paper_case()
    system = FlutterSystem(case.wing(-30.0, 45.0, "clean", shear=False), case.flow, Discretization(8))
    grid = system.k_sweep(system.k_grid(case.max_speed))
    assert any(c.kind == "pole" and c.branch == 1 for c in crossings(grid, case.max_speed)), "the case tests nothing"
    dense = system.flutter(case.max_speed, points=240, pk_check=False, search="full")
    assert dense.mode == 2
    _both_searches_give(system, case.max_speed, dense)


def test_a_sign_change_from_two_branches_swapped_in_one_step_is_tracked_again_with_more_points():
    """The paper wing (Kirchhoff, 15 deg sweep, phi = -45 deg): across the k-grid's step 0.082-0.068 branches 2 and
    3 coalesce and the tracking swaps them, so branch 2 shows a sign change that tracking branch 2 alone does not
    reproduce, and branch 3's own crossing (k = 0.0717) shows none. The grid is then tracked again with points
    inside that step. Before, no flutter was reported; grids two to sixteen times as dense give branch 3 at
    625.9 m/s (measured: all agree to 3e-13)."""
    from wingaero.paper import load_paper_case
    case = load_paper_case()
    system = FlutterSystem(case.wing(-45.0, 15.0, "clean", shear=False), case.flow, Discretization(8))
    dense = system.flutter(case.max_speed, points=400, pk_check=False, search="full")
    assert dense.mode == 3
    _both_searches_give(system, case.max_speed, dense, pk=False)


def test_the_whole_eigenproblem_kept_at_one_k_is_the_one_solved_there(goland_system):
    """k_eigen keeps the last single-k eigenproblem: read-only, bit for bit what solving it gives, and solved again at
    another k (a key that ignored k would return the flutter point's pairs everywhere)."""
    k = 0.467
    mu, vec = goland_system.k_eigen(np.array(k))
    fresh_mu, fresh_vec = np.linalg.eig(goland_system.k_matrix(k))
    assert np.array_equal(mu, fresh_mu) and np.array_equal(vec, fresh_vec)
    assert goland_system.k_eigen(k)[0] is mu  # asked again: not solved again
    assert not mu.flags.writeable and not vec.flags.writeable
    other = goland_system.k_eigen(np.array(0.5))[0]
    assert np.array_equal(other, np.linalg.eig(goland_system.k_matrix(0.5))[0])
    assert not np.allclose(np.sort_complex(other), np.sort_complex(mu))
