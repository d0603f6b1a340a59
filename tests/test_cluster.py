"""The dask engine: the same sweep on a 2-worker LocalCluster gives the same numbers."""

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from wingaero.cluster import flutter_sweep  # noqa: E402
from wingaero.engine import Engine, open_engine  # noqa: E402
from wingaero.paper import load_paper_case  # noqa: E402
from wingaero.studies.common import _flutter  # noqa: E402
from wingaero.studies.figures import fig03_warping  # noqa: E402


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with distributed.Client(c) as cl:
            yield cl


def test_xarray_dask_sweep_matches_the_process_pool(client):
    case = load_paper_case()
    angles, sweeps = np.array([-30.0, 0.0, 20.0]), np.array([0.0, 45.0])
    ds = flutter_sweep(case, angles, sweeps, chunk=2)
    assert ds.flutter_speed.chunks is not None  # lazy, on dask
    ds = ds.compute()
    pool = [row for row, _ in Engine(2).map(_flutter, [(case, p, s, "clean", True) for p in angles for s in sweeps])]
    np.testing.assert_array_equal(ds.flutter_speed.values, np.reshape([r["speed"] for r in pool], (3, 2)))
    np.testing.assert_array_equal(ds.flutter_mode.values, np.reshape([r["mode"] for r in pool], (3, 2)))


def test_study_on_the_dask_engine_is_identical(client):
    local = fig03_warping(fast=True, engine=Engine(2))
    remote = fig03_warping(fast=True, engine=Engine(client=client))
    np.testing.assert_array_equal(remote.angular_frequency.values, local.angular_frequency.values)


def test_open_engine_closes_the_cluster_it_opens():
    with open_engine(jobs=1, dask="local") as engine:
        client = engine.client
        assert engine.map(abs, [-1, 2, -3]) == [1, 2, 3]
    assert client.status == "closed"


def test_engine_refuses_a_bad_job_count():
    with pytest.raises(ValueError, match="jobs"):
        Engine(0)


def test_sweep_on_the_dask_engine_is_identical(client):
    from wingaero.cases import read_case_data
    from wingaero.sweep import parse_vary, sweep
    data = read_case_data("graphite-epoxy-plate")
    varies = [parse_vary("section.plies.0.angle=-30:30:15", data)]
    local, remote = sweep(data, varies, Engine(1)), sweep(data, varies, Engine(client=client))
    for name in ("flutter_speed", "flutter_mode", "natural_frequency", "divergence_speed"):
        np.testing.assert_array_equal(remote[name].values, local[name].values)
