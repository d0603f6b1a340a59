"""The library behind ``wingaero reproduce`` (command line in :mod:`wingaero.cli`): regenerate the datasets in data/ without building the book.

Each dataset is computed by its function in :mod:`wingaero.studies` and compared with the file
there: a file whose values agree within the regression gate is kept as it was, another is
rewritten atomically; one line says which.
"""
import contextlib
import fcntl
import hashlib
import io
import os
from pathlib import Path
import sys
import tempfile
import time

from . import datasets
from .studies import STUDIES


#: datasets the book reads at full resolution from the committed ``data/`` instead of recomputing them, and why;
#: ``wingaero reproduce`` recomputes them like every other, and the tests recompute their fast grids
READ_AS_COMMITTED = {
    "calibration": "the search over 1728 wings takes longer than the rest of the book together",
    "shear_thickness": "the thickness study takes minutes and is read by chapters before the one that discusses it",
    "certificate_audit": "the audit solves every refinement level of some 2500 wings, minutes on two cores",
}


#: the environment variable that names a running book build, set by the build's ``cores`` extension; of its pages, read
#: in parallel, the first that asks for a dataset computes it, and any other that asks meanwhile waits, then reads its file
BUILD = "WINGAERO_BUILD"
#: the environment variable that is ``1`` when the running book build executes every page (the package, a dataset, the
#: lock, ``WINGAERO_FAST`` or ``WINGAERO_DATA`` changed, or the build folder is new); each page then loads every dataset
#: as this build computes it, never a file another page has yet to recompute. A build of some pages reads the files
EVERY_PAGE = "WINGAERO_BUILD_EVERY_PAGE"


def fast_mode():
    """Whether the fast mode is on: the environment variable ``WINGAERO_FAST`` is ``1``.

    Returns
    -------
    bool
        True for the coarser grids (tests and quick looks), False at full resolution.
    """
    return os.environ.get("WINGAERO_FAST", "0") == "1"


def directory_of(directory=None, fast=None):
    """Where this mode's datasets are read and written: ``directory`` when given; else the data directory
    (:func:`wingaero.datasets.data_dir`), and for the fast grids (``fast``, by default :func:`fast_mode`) its
    ``fast/`` folder unless ``WINGAERO_DATA`` names one: the committed files hold the full grids, and a fast
    build must never replace them."""
    if directory is not None:
        return Path(directory)
    base = datasets.data_dir()
    fast = fast_mode() if fast is None else fast
    return base / "fast" if fast and not os.environ.get("WINGAERO_DATA") else base


def _tell(line):
    """``line`` on the terminal. In a Jupyter kernel (a chapter of the book being built) ``sys.stderr`` goes
    into the page, but its ``fileno()`` is the kernel's own stderr, the build's log, as for a subprocess."""
    sys.stderr.flush()
    try:
        os.write(sys.stderr.fileno(), f"{line}\n".encode())
    except (AttributeError, OSError, io.UnsupportedOperation):  # a stream without a file (pytest's capsys)
        print(line, file=sys.stderr)


def generate(name, fast=None, engine=None, directory=None):
    """Compute a dataset, update its file in the data directory and return it.

    The file is rewritten only when the computed values changed beyond the regression gate
    (:func:`wingaero.datasets.update`); one line on the terminal says what became of it. Inside a book build
    (:data:`BUILD`) a dataset is computed once: a page asking for it again, or while another page computes it,
    gets the file that computation left.

    Parameters
    ----------
    name : str
        A dataset name of :data:`wingaero.studies.STUDIES` (``fig06_07_clean_flutter``, ...).
    fast : bool, optional
        The fast grid; :func:`fast_mode` by default.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.
    directory : path-like, optional
        Where the file goes; :func:`wingaero.datasets.data_dir` by default.

    Returns
    -------
    xarray.Dataset
        The dataset, as computed.

    Raises
    ------
    ValueError
        When ``name`` is not a dataset of the registry.
    """
    if name not in STUDIES:
        raise ValueError(f"dataset: must be one of {', '.join(STUDIES)} (got {name!r})")
    fast = fast_mode() if fast is None else fast
    folder = directory_of(directory, fast)
    with _once_a_build(name, folder, fast) as done:
        if done is not None and done.exists():  # another page of this build computed it
            return datasets.read(name, folder)
        start = time.perf_counter()
        ds = STUDIES[name](fast=fast, engine=engine)
        seconds = time.perf_counter() - start
        _tell(f"{datasets.update(ds, name, folder)}; computed in {seconds:.1f} s")
        if done is not None:
            done.touch()
    return ds


@contextlib.contextmanager
def _once_a_build(name, folder, fast):
    """Inside a book build (:data:`BUILD`): the marker of dataset ``name`` of ``folder`` (its ``fast`` grid or not)
    having been computed by this build, a lock on it held meanwhile, so that a page asking for it while another
    computes it waits. Outside: None. The markers live in a temporary folder of the build's own, never beside the
    datasets."""
    build = os.environ.get(BUILD)
    if not build:
        yield None
        return
    marks = Path(tempfile.gettempdir()) / f"wingaero-build-{build}"
    marks.mkdir(exist_ok=True)
    stem = f"{hashlib.sha256(str(folder.resolve()).encode()).hexdigest()[:16]}-{'fast' if fast else 'full'}-{name}"
    with open(marks / f"{stem}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        yield marks / f"{stem}.done"


def load(name, directory=None):
    """A dataset from the data directory, generated first if it is not there; inside a book build that reads every
    page (:data:`EVERY_PAGE`) generated once by the build whatever the file holds, except those of
    :data:`READ_AS_COMMITTED`.

    Parameters
    ----------
    name : str
        A dataset name of :data:`wingaero.studies.STUDIES`.
    directory : path-like, optional
        The data directory; :func:`wingaero.datasets.data_dir` by default.

    Returns
    -------
    xarray.Dataset
        The dataset.
    """
    directory = directory_of(directory)
    # a build of every page shows the datasets as it computes them, whichever page asks first: reading a file another
    # page has yet to recompute would show its old values (the slow ones are read as committed)
    computed_here = os.environ.get(EVERY_PAGE) == "1" and name not in READ_AS_COMMITTED
    if (directory / f"{name}.nc").exists() and not computed_here:
        return datasets.read(name, directory)
    return generate(name, directory=directory)


def load_committed(name, directory=None):
    """A dataset as :func:`load` gives it, or the committed file for the slow ones.

    At full resolution a dataset of :data:`READ_AS_COMMITTED` missing from the data directory
    is read from the checkout's committed ``data/`` before it is computed: the calibration
    search, the thickness study and the certificate's audit, which the book reads rather than recomputes.

    Parameters
    ----------
    name : str
        A dataset name of :data:`wingaero.studies.STUDIES`.
    directory : path-like, optional
        The data directory; :func:`wingaero.datasets.data_dir` by default.

    Returns
    -------
    xarray.Dataset
        The dataset.
    """
    directory = directory_of(directory)
    committed = datasets.ROOT / "data"
    if name in READ_AS_COMMITTED and not fast_mode() and not (directory / f"{name}.nc").exists() and (committed / f"{name}.nc").exists():
        return datasets.read(name, committed)
    return load(name, directory)
