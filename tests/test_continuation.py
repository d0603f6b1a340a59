"""Continuation along sweeps: each point's refinement starts from its neighbour's discretization, in fixed blocks,
so that results stay certified and do not depend on how the points are split between processes or workers."""
from dataclasses import replace
import os
import signal
import threading
import time

import numpy as np
import pytest

from wingaero.analysis import analyze
from wingaero.cases import parse_case
from wingaero.convergence import BLOCK, DEFAULT_TOLERANCE, START_TERMS, STEP, blocks, continued, in_blocks
from wingaero.engine import Engine
from wingaero.galerkin import Discretization
from wingaero.paper import load_paper_case
from wingaero.studies.common import _flutter, along_ply_angle, continued_map
from wingaero.studies.numerical import plate_with_tip_store
from wingaero.sweep import parse_vary, sweep
from wingaero.tailor import design_map

QUANTITIES = ("flutter_speed", "flutter_frequency", "divergence_speed", "natural_frequency")


@pytest.fixture(scope="module")
def plate():
    data = plate_with_tip_store()
    return data, [parse_vary("section.plies.0.angle=-90:90:10", data)]


@pytest.fixture(scope="module")
def continued_sweep(plate):
    return sweep(*plate, Engine(1))


def test_blocks_are_fixed_by_the_grid():
    items = list(range(2 * BLOCK + 3))
    assert [len(b) for b in blocks(items)] == [BLOCK, BLOCK, 3]
    assert sum(blocks(items), []) == items


def test_a_continued_refinement_starts_at_its_neighbours_level():
    case = parse_case(plate_with_tip_store(20.0))
    neighbour = analyze(case).wing.certified
    assert continued(None, None).terms == START_TERMS
    assert neighbour.certificate == "estimate"
    assert neighbour.discretization.terms - STEP >= START_TERMS  # so that a step down shows
    assert continued(None, neighbour).terms == max(START_TERMS, neighbour.discretization.terms)
    # a neighbour certified by two solved discretizations because the coarser one's estimate was too large: the
    # finer, which it reports, is where that estimate pointed
    two = replace(neighbour, certificate="two discretizations")
    assert continued(None, two).terms == neighbour.discretization.terms
    # but where only two solved discretizations certify (flutter absent, the single polynomial) the coarser of
    # the pair may do here, and without the step down a run of such wings would climb
    absent = replace(two, flutter=replace(neighbour.flutter, speed=None))
    assert not absent.flutter.found
    single = replace(two, discretization=replace(two.discretization, elements="single"))
    for pair_only in (absent, single):
        assert continued(None, pair_only).terms == max(START_TERMS, neighbour.discretization.terms - STEP)
    assert continued(Discretization(30), neighbour).terms == 30  # never below the case's own start
    # a neighbour that did not converge says nothing of the level this wing needs
    assert continued(None, replace(neighbour, converged=False)).terms == START_TERMS


def test_a_continued_sweep_is_certified_and_agrees_with_fresh_points(plate, continued_sweep):
    """Both are certified to the tolerance, so they may differ by about that (measured: 1.1e-8 at most on a
    37-point sweep of this wing); the branches and where there is no flutter are the same."""
    fresh = sweep(*plate, Engine(1), continuation=False)
    assert bool(continued_sweep.discretization_converged.all())
    np.testing.assert_array_equal(continued_sweep.flutter_mode.values, fresh.flutter_mode.values)
    for name in QUANTITIES:
        np.testing.assert_allclose(continued_sweep[name].values, fresh[name].values, rtol=2 * DEFAULT_TOLERANCE)
    # the continuation is taken: somewhere a point starts above START_TERMS and so reports a finer level
    assert np.any(continued_sweep.discretization_terms.values != fresh.discretization_terms.values)


def test_the_dataset_does_not_depend_on_the_number_of_processes(plate, continued_sweep):
    two = sweep(*plate, Engine(2))
    for name in (*QUANTITIES, "flutter_mode", "discretization_terms", "discretization_error"):
        np.testing.assert_array_equal(two[name].values, continued_sweep[name].values)


def test_a_tailoring_map_continues_alike():
    data = plate_with_tip_store()
    varies = [parse_vary("section.plies.0.angle=-60:60:20", data)]
    one, two = design_map(data, varies, Engine(1)), design_map(data, varies, Engine(2))
    fresh = design_map(data, varies, Engine(1), continuation=False)
    np.testing.assert_array_equal(one.margin.values, two.margin.values)
    np.testing.assert_allclose(one.margin.values, fresh.margin.values, rtol=2 * DEFAULT_TOLERANCE)
    np.testing.assert_array_equal(one.flutter_mode.values, fresh.flutter_mode.values)


def test_a_studys_curves_continue_alike():
    """The studies behind the datasets continue along each ply-angle curve (:func:`continued_map`): the rows agree
    with fresh points within twice the tolerance, with the same branches, in the items' order, on 1 and 2
    processes bitwise."""
    case = load_paper_case()
    grid = [(case, p, 0.0, c, True) for p in np.arange(0.0, 91.0, 10.0) for c in ("clean", "tip store")]
    one = continued_map(Engine(1), _flutter, grid, "test", along_ply_angle)
    two = continued_map(Engine(2), _flutter, grid, "test", along_ply_angle)
    fresh = [_flutter(item)[0] for item in grid]
    assert [r["mode"] for r in one] == [r["mode"] for r in fresh]
    for key in ("speed", "angular_frequency", "pk_speed"):
        np.testing.assert_array_equal([r[key] for r in one], [r[key] for r in two])
        np.testing.assert_allclose([r[key] for r in one], [r[key] for r in fresh], rtol=2 * DEFAULT_TOLERANCE)
    assert all(r["converged"] for r in one)
    assert [r["terms"] for r in one] != [r["terms"] for r in fresh]  # the continuation is taken


def test_a_curve_on_one_worker_restarts_every_block():
    starts = []
    in_blocks(lambda item, before: starts.append(before) or item, list(range(2 * BLOCK + 1)))
    assert [i for i, s in enumerate(starts) if s is None] == [0, BLOCK, 2 * BLOCK]


def test_a_dask_worker_killed_in_the_middle_of_a_sweep(plate, continued_sweep):
    """One of two workers is killed (SIGKILL) while it runs a block; the scheduler runs that block again on a
    worker that lives, and the dataset is the one-process dataset, bit for bit."""
    distributed = pytest.importorskip("distributed")
    data, varies = plate
    result, killed = {}, {}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        pids = client.run(os.getpid)
        run = threading.Thread(target=lambda: result.update(ds=sweep(data, varies, Engine(client=client))))
        run.start()
        deadline = time.time() + 120
        while not killed and time.time() < deadline and run.is_alive():
            busy = [w for w, tasks in client.processing().items() if tasks and w in pids]
            if busy:
                os.kill(pids[busy[0]], signal.SIGKILL)
                killed["worker"] = busy[0]
            time.sleep(0.01)
        still_running = run.is_alive()
        run.join(timeout=300)
    assert killed and still_running, "no worker was killed while the sweep ran"
    for name in (*QUANTITIES, "flutter_mode", "discretization_terms"):
        np.testing.assert_array_equal(result["ds"][name].values, continued_sweep[name].values)
