"""The reduced global flutter search (on the lowest in-vacuo modes) against the full one, and its guard."""
from dataclasses import replace

import numpy as np
import pytest

from wingaero.cases import parse_case
from wingaero.flutter import FlutterSystem
from wingaero.galerkin import Discretization
from wingaero.kmethod import GUARD, decided
from wingaero.paper import load_paper_case
from wingaero.refine import lowest_point
from wingaero.studies.numerical import plate_with_tip_store, reduced_search_check


def _wings():
    paper = load_paper_case()
    plate = [parse_case(plate_with_tip_store(phi)) for phi in np.arange(-90.0, 91.0, 15.0)]
    yield from ((f"plate + tip store {c.wing.section.plies[0].angle:g}", c.wing, c.flow, c.max_speed) for c in plate)
    for conf in ("clean", "tip store", "wing and tip stores"):
        for phi, sweep in ((-30.0, 0.0), (30.0, 30.0)):
            yield f"paper {conf} {phi:g} {sweep:g}", paper.wing(phi, sweep, conf), paper.flow, paper.max_speed


@pytest.fixture(scope="module")
def both():
    """Each wing's flutter point by the reduced and by the full search, at the first level and a finer one."""
    out = []
    for label, wing, flow, max_speed in _wings():
        for terms in (8, 12):
            system = FlutterSystem(wing, flow, Discretization(terms))
            out.append((f"{label}, {terms} terms", system.flutter(max_speed, pk_check=False),
                        system.flutter(max_speed, pk_check=False, search="full")))
    return out


def test_the_reduced_search_gives_the_full_searchs_point(both):
    """Same branch and speed (1e-8; measured 1.3e-12 at most) at every wing, whichever search decided."""
    for label, reduced, full in both:
        assert reduced.found == full.found, label
        if full.found:
            assert reduced.mode == full.mode, label
            assert reduced.speed == pytest.approx(full.speed, rel=1e-8), label
            assert reduced.reduced_frequency == pytest.approx(full.reduced_frequency, rel=1e-8), label


def test_both_paths_are_taken(both):
    """The set holds wings the guard accepts and wings where it falls back to the full search (measured: the
    paper wing with both stores, whose 32 unknowns at 8 terms leave the modes' truncation too coarse for it)."""
    searches = [reduced.search for _, reduced, _ in both]
    assert searches.count("reduced") >= len(both) // 2
    assert "full" in searches
    assert all(full.search == "full" for _, _, full in both)


def _plate(phi=30.0):
    c = parse_case(plate_with_tip_store(phi))
    return FlutterSystem(c.wing, c.flow, Discretization(8)), c.max_speed


def test_the_guard_refuses_a_grid_whose_signs_the_estimate_could_flip():
    system, max_speed = _plate()
    grid = system.modal_sweep(system.k_grid(max_speed))
    full = system.flutter(max_speed, pk_check=False, search="full")
    assert decided(grid, full.speed)
    # the same grid with the truncation's estimate as large as the smallest |g| below the flutter speed
    low = grid.speed <= full.speed
    inflated = replace(grid, g_change=np.where(low, np.nanmin(np.abs(grid.g[low])) / GUARD * 1.01, grid.g_change))
    assert not decided(inflated, full.speed)
    # a point far above the flutter speed with an uncertain sign does not matter
    high = np.nanargmax(np.where(np.isfinite(grid.speed), grid.speed, -np.inf))
    j, b = np.unravel_index(high, grid.g.shape)
    far = replace(grid, g_change=grid.g_change.copy())
    far.g_change[j, b] = 10 * abs(grid.g[j, b])
    assert grid.speed[j, b] > 3 * full.speed and decided(far, full.speed)


def test_a_crossing_the_modes_put_in_the_wrong_bracket_sends_it_to_the_full_search(monkeypatch):
    """Planted truncation error: the critical branch's g on the reduced grid shifted so that its sign change moves
    one grid interval away. Its refinement on the full discretization finds no root there, so the full search
    decides, and the point is the full search's."""
    system, max_speed = _plate()
    full = system.flutter(max_speed, pk_check=False, search="full")
    honest = system.modal_sweep

    def shifted(k, *args, **kwargs):
        grid = honest(k, *args, **kwargs)
        b = full.mode - 1
        g = grid.g.copy()
        j = np.flatnonzero((g[:-1, b] < 0) & (g[1:, b] >= 0))[0]  # the first root of the critical branch
        g[j + 1, b] = g[j, b]  # its sign now changes one interval later
        return replace(grid, g=g)
    monkeypatch.setattr(system, "modal_sweep", shifted)
    point = system.flutter(max_speed, pk_check=False)
    assert point.search == "full"
    assert point.speed == full.speed and point.mode == full.mode


def test_the_truncation_estimate_matches_the_true_truncation_below_flutter():
    """The second-order estimate against the whole eigenproblem at the same k, below each wing's flutter speed:
    measured within 0.78-1.14 of the true effect on g, and the corrected g within 0.29 of the estimate of the
    full one, so that GUARD = 3 times the estimate covers the truncation with room."""
    ds = reduced_search_check()
    below = ds.where(ds.below_flutter, drop=True)
    counted = below.true_change > 1e-12
    ratio = (below.estimate / below.true_change).where(counted)
    assert counted.sum() > 500
    assert 0.6 <= float(ratio.min()) and float(ratio.max()) <= 1.5
    assert float((below.remaining - 0.4 * below.estimate).max()) <= 1e-12
    assert np.all(ds.full_mode == ds.reduced_mode)
    assert np.allclose(ds.reduced_flutter_speed, ds.full_flutter_speed, rtol=1e-8, equal_nan=True)


def test_a_bad_search_name_or_too_few_modes_is_refused():
    system, max_speed = _plate()
    with pytest.raises(ValueError, match="search"):
        system.flutter(max_speed, search="modal")
    with pytest.raises(ValueError, match="modes: at least the 6 tracked branches"):
        system.modal_sweep(system.k_grid(max_speed), modes=3)


def test_a_branch_swap_at_a_coalescence_sends_it_to_the_full_search():
    """The two-ply paper-wing laminate (-70°, 10°) with the tip store: branches 2 and 3 coalesce at flutter, and
    the step across the coalescence assigns them by MAC margins of 3e-3 (full) and 3e-4 (on the modes), with
    opposite outcomes: the same flutter speed would be labelled branch 3 on the modes and 2 on the full
    discretization. The guard sees the toss-up and the full search labels it."""
    from wingaero.cases import read_case_data
    from wingaero.studies.tailoring import CASE_FILE, laminate
    from wingaero.tailor import with_design
    sign = -1.0 if load_paper_case().ply_angle_sense == "clockwise" else 1.0
    data = with_design(laminate(read_case_data(CASE_FILE), 2), ["section.plies.0.angle", "section.plies.1.angle"],
                       [sign * -70.0, sign * 10.0])
    case = parse_case(data)
    system = FlutterSystem(dict(case.configurations)["tip store"], case.flow, Discretization(8))
    full = system.flutter(case.max_speed, pk_check=False, search="full")
    grid = system.modal_sweep(system.k_grid(case.max_speed))
    unguarded, _, _, _ = lowest_point(system, grid, case.max_speed, None)
    assert unguarded.speed == pytest.approx(full.speed, rel=1e-10) and unguarded.mode != full.mode
    assert not decided(grid, full.speed)
    point = system.flutter(case.max_speed, pk_check=False)
    assert point.search == "full" and point.mode == full.mode == 2


@pytest.mark.parametrize("phi", [-8.0, -6.0])
def test_a_hump_below_the_flutter_speed_is_refined_alike(phi):
    """The paper wing near its flutter-boundary jump: the critical branch humps below its crossing, and the hump is
    maximised on the full discretization whichever grid found it."""
    from wingaero.kmethod import crossings
    paper = load_paper_case()
    system = FlutterSystem(paper.wing(phi, 0.0, "clean"), paper.flow, Discretization(8))
    full = system.flutter(paper.max_speed, pk_check=False, search="full")
    reduced = system.flutter(paper.max_speed, pk_check=False)
    grid = system.modal_sweep(system.k_grid(paper.max_speed))
    humps = [c for c in crossings(grid, paper.max_speed) if c.kind == "hump" and c.branch == full.mode - 1
             and c.speed <= full.speed]
    assert humps
    assert reduced.mode == full.mode and reduced.speed == pytest.approx(full.speed, rel=1e-10)


def test_a_root_refined_on_the_modes_first_is_the_full_discretizations():
    """Every sign change of the reduced grid of the wings above, at 8 and 12 terms: refined on the modes first, then
    by the secant on the full discretization from there, against Brent's method on the full discretization from the
    grid's bracket. Found wherever Brent's method finds it (95 roots; 18 that neither finds are tracked across), the
    same k to 1e-10 (Brent's tolerance; measured 2.5e-11) and the same shape, with fewer full eigenproblems."""
    from wingaero.kmethod import crossings
    from wingaero.refine import k_root, modal_root
    from wingaero.tracking import mac
    found = 0
    for label, wing, flow, max_speed in _wings():
        for terms in (8, 12):
            system = FlutterSystem(wing, flow, Discretization(terms))
            grid = system.modal_sweep(system.k_grid(max_speed))
            for c in (c for c in crossings(grid, max_speed) if c.kind == "root"):
                modal, full = modal_root(system, c, grid), k_root(system, *c.bracket, c.shape)
                assert modal.found == full.found, label
                if full.found:
                    found += 1
                    assert modal.k == pytest.approx(full.k, rel=1e-10), label
                    assert mac(modal.shape[:, None], full.shape[:, None])[0, 0] > 1 - 1e-9, label
    assert found >= 90


def test_a_root_the_modes_place_wrongly_is_refined_on_the_full_discretization(monkeypatch):
    """Planted truncation error: the modes' g between the grid's points shifted by 1e-3, so that their root lies
    outside the window the truncation estimate allows the full one. The secant from there is refused, every root is
    refined as on the full grid, and the point is the same."""
    import wingaero.refine as refine
    system, max_speed = _plate()
    honest = system.flutter(max_speed, pk_check=False)
    assert honest.search == "reduced"
    modal_branch, modal_root, outcomes = refine.modal_branch, refine.modal_root, []

    def shifted(*args):
        mu, delta, shape = modal_branch(*args)
        return mu + 1e-3j * mu.real, delta, shape

    def spied(*args):
        root = modal_root(*args)
        outcomes.append(root.found)
        return root
    monkeypatch.setattr(refine, "modal_root", spied)
    assert system.flutter(max_speed, pk_check=False) == honest and all(outcomes)
    outcomes.clear()
    monkeypatch.setattr(refine, "modal_branch", shifted)
    point = system.flutter(max_speed, pk_check=False)
    assert outcomes and not any(outcomes)
    assert point.search == "reduced" and point.mode == honest.mode
    assert point.speed == pytest.approx(honest.speed, rel=1e-10)
