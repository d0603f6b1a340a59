"""Where the grid points of a sweep run: local worker processes or a Dask cluster.

Nothing here knows the model: an :class:`Engine` maps a top-level function over a list of
items, in order, and the results are the same whichever engine runs them.

    with open_engine(jobs=2) as engine:               # a local process pool
        results = engine.map(func, items, "label")
    with open_engine(dask="local") as engine:         # a 2-worker LocalCluster, closed on exit
        ...
    with open_engine(dask="tcp://host:8786") as engine:  # an existing scheduler
        ...
"""
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
import atexit
import multiprocessing
import os
import signal
import sys

from tqdm import tqdm

#: the small matrices of a grid point run fastest on one BLAS thread per worker process
_SINGLE_THREAD = {v: "1" for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
_POOLS = {}


def default_jobs():
    return os.cpu_count() or 1


def _ignore_interrupts():
    """Worker initializer: an interrupt (Ctrl-C, a kernel shutting down) is the parent's to handle;
    workers ignore it and are shut down cleanly with the pool, without a traceback each."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _pool(jobs):
    """A spawned process pool of ``jobs`` workers, kept for the life of the process (later sweeps skip
    the start-up) and shut down at exit."""
    if jobs not in _POOLS:
        _POOLS[jobs] = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                           initializer=_ignore_interrupts)
        atexit.register(_POOLS[jobs].shutdown)
    return _POOLS[jobs]


@contextmanager
def _single_threaded_blas():
    """Workers spawned inside this block run single-threaded BLAS: several processes each spinning
    several BLAS threads on the same cores run five times slower than one thread each."""
    saved = {v: os.environ.get(v) for v in _SINGLE_THREAD}
    os.environ.update(_SINGLE_THREAD)
    try:
        yield
    finally:
        for v, old in saved.items():
            if old is None:
                os.environ.pop(v)
            else:
                os.environ[v] = old


class Engine:
    """Where grid points run: ``map(func, items)`` is ``[func(i) for i in items]``, in parallel.

    A progress bar shows on a terminal. The results are the same on every engine.

    Parameters
    ----------
    jobs : int, optional
        Local worker processes, ≥ 1; every core by default. Each runs one BLAS thread.
    client : dask.distributed.Client, optional
        Run on this Dask cluster instead.

    Raises
    ------
    ValueError
        When ``jobs`` is not an integer ≥ 1.
    """

    def __init__(self, jobs=None, client=None):
        if jobs is not None and (not isinstance(jobs, int) or jobs < 1):
            raise ValueError(f"jobs: must be an integer >= 1 (got {jobs!r})")
        self.jobs = default_jobs() if jobs is None else jobs
        self.client = client

    def __repr__(self):
        where = f"dask {self.client.scheduler.address}" if self.client else f"{self.jobs} local processes"
        return f"Engine({where})"

    def map(self, func, items, desc=None):
        """``[func(i) for i in items]``, in the order of ``items``.

        Parameters
        ----------
        func : callable
            A module-level function (it is pickled to the workers).
        items : iterable
            Its arguments, one per call.
        desc : str, optional
            The progress bar's label.

        Returns
        -------
        list
            The results, in the order of ``items``.
        """
        items = list(items)
        if self.client is not None:
            return self.client.gather(self.client.map(func, items, pure=False))
        bar = dict(total=len(items), desc=desc, disable=None, leave=False, file=sys.stderr)
        if self.jobs <= 1 or len(items) < 2:
            return [func(i) for i in tqdm(items, **bar)]
        chunk = max(1, len(items) // (8 * self.jobs))
        try:
            with _single_threaded_blas():
                return list(tqdm(_pool(self.jobs).map(func, items, chunksize=chunk), **bar))
        except KeyboardInterrupt:
            # the workers ignore the interrupt, and the pool would finish every queued point before the process
            # could exit: stop them now (the next map starts a new pool)
            pool = _POOLS.pop(self.jobs)
            for process in list(pool._processes.values()):
                process.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
            raise


@contextmanager
def open_engine(jobs=None, dask=None):
    """An :class:`Engine` for the duration of a ``with`` block.

    Parameters
    ----------
    jobs : int, optional
        Local processes (or LocalCluster workers).
    dask : str, optional
        None (local processes), ``"local"`` (a LocalCluster of ``jobs`` or 2 single-threaded
        workers) or a scheduler address.

    Yields
    ------
    Engine
        The engine; the client and any cluster opened here are closed on exit.
    """
    if dask is None:
        yield Engine(jobs)
        return
    from distributed import Client, LocalCluster  # the dask extra: pip install 'wingaero[dask]'
    if dask == "local":
        with LocalCluster(n_workers=jobs or 2, threads_per_worker=1, dashboard_address=":0") as cluster, \
                Client(cluster) as client:
            yield Engine(jobs, client)
    else:
        with Client(dask) as client:
            yield Engine(jobs, client)
