"""The dask engine: the same sweep on a 2-worker LocalCluster gives the same numbers."""

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from wingaero.cluster import flutter_sweep  # noqa: E402
from wingaero.paper import load_paper_case  # noqa: E402
from wingaero.studies import _flutter, fig03_warping, parallel_map  # noqa: E402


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
    pool = parallel_map(_flutter, [(case, p, s, "clean", True) for p in angles for s in sweeps], 2)
    np.testing.assert_array_equal(ds.flutter_speed.values, np.reshape([r["speed"] for r in pool], (3, 2)))
    np.testing.assert_array_equal(ds.flutter_mode.values, np.reshape([r["mode"] for r in pool], (3, 2)))


def test_study_on_the_dask_engine_is_identical(client, monkeypatch):
    local = fig03_warping(fast=True, jobs=2)
    monkeypatch.setenv("WINGAERO_ENGINE", "dask")
    remote = fig03_warping(fast=True)
    np.testing.assert_array_equal(remote.angular_frequency.values, local.angular_frequency.values)
