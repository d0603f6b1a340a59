"""``wingaero reproduce``: regenerate the datasets in data/ without building the book.

Each dataset is computed by its function in :mod:`wingaero.studies`, written
atomically, and compared with the file it replaces.
"""
import os
import sys
import time

from . import datasets
from .studies import STUDIES


def fast_mode():
    """True when $WINGAERO_FAST is set to 1 (coarser grids, for tests and quick looks)."""
    return os.environ.get("WINGAERO_FAST", "0") == "1"


def generate(name, fast=None, jobs=None, directory=None):
    """Compute dataset ``name``, write it to the data directory and return it."""
    if name not in STUDIES:
        raise ValueError(f"dataset: must be one of {', '.join(STUDIES)} (got {name!r})")
    ds = STUDIES[name](fast=fast_mode() if fast is None else fast, jobs=jobs)
    datasets.write(ds, name, directory)
    return ds


def load(name, directory=None):
    """Dataset ``name`` from the data directory, generating it first if it is not there."""
    directory = datasets.data_dir() if directory is None else directory
    if (directory / f"{name}.nc").exists():
        return datasets.read(name, directory)
    return generate(name, directory=directory)


def run(args):
    names = args.only or list(STUDIES)
    unknown = [n for n in names if n not in STUDIES]
    if unknown:
        print(f"wingaero: --only: unknown dataset {unknown[0]!r} (allowed: {', '.join(STUDIES)})", file=sys.stderr)
        return 2
    if args.jobs is not None and args.jobs < 1:
        print("wingaero: --jobs: must be >= 1", file=sys.stderr)
        return 2
    # coarse grids never replace the committed full-resolution files: they go to a folder of their own
    directory = datasets.data_dir() / "fast" if args.fast else datasets.data_dir()
    if args.dask:
        from distributed import Client, LocalCluster
        cluster = LocalCluster(n_workers=args.jobs or 2, threads_per_worker=1) if args.dask == "local" else args.dask
        client = Client(cluster)
        os.environ["WINGAERO_ENGINE"] = "dask"
        print(f"dask scheduler: {client.scheduler.address}", file=sys.stderr)
    rows = []
    for name in names:
        previous = datasets.read(name, directory) if (directory / f"{name}.nc").exists() else None
        start = time.perf_counter()
        ds = generate(name, fast=args.fast, jobs=args.jobs, directory=directory)
        seconds = time.perf_counter() - start
        if previous is None:
            change = "new"
        else:
            worst = datasets.largest_change(ds, previous)
            change = f"{max(worst.values(), default=0.0):.2e}"
        rows.append((name, f"{seconds:.1f}", change))
        print(f"{name}: {seconds:.1f} s", file=sys.stderr)
    print(f"datasets written to {directory}", file=sys.stderr)
    width = max(len(r[0]) for r in rows)
    print(f"{'dataset':<{width}}  seconds  largest relative change")
    for name, seconds, change in rows:
        print(f"{name:<{width}}  {seconds:>7}  {change}")
    return 0


def add_parser(sub):
    p = sub.add_parser("reproduce", help="regenerate every dataset in data/ (or $WINGAERO_DATA)")
    p.add_argument("--fast", action="store_true",
                   help="coarse grids (a subset of the full ones), written to the data directory's fast/ folder")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--only", action="append", metavar="NAME", help="only this dataset (repeatable)")
    p.add_argument("--dask", metavar="ADDRESS", help="run the sweeps on a dask scheduler ('local': a LocalCluster)")
    p.set_defaults(run=run)
