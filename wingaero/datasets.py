"""Writing, reading and comparing the netCDF datasets in ``data/`` (CF-1.11 metadata)."""
from datetime import datetime, timezone
import json
import os
from pathlib import Path
import subprocess
import tempfile

import numpy as np
import xarray as xr

from . import __version__

ROOT = Path(__file__).resolve().parents[1]
REFERENCES = ("Gern, F. H. and Librescu, L., Aeroelastic Tailoring of Composite Wings Exhibiting "
              "Nonclassical Effects and Carrying External Stores, J. Aircraft 37(6), 2000; "
              "Goland, M., The Flutter of a Uniform Cantilever Wing, J. Appl. Mech. 12, 1945; "
              "Goland, M. and Luke, Y. L., The Flutter of a Uniform Wing with Tip Weights, J. Appl. Mech. 15, 1948")


def in_checkout():
    """True when the package runs from a source checkout (not from an installed wheel)."""
    return (ROOT / "pyproject.toml").is_file() and (ROOT / "wingaero" / "__init__.py").is_file()


def data_dir():
    """Where datasets are read and written.

    Returns
    -------
    pathlib.Path
        The environment variable ``WINGAERO_DATA`` when set; else, running from a checkout,
        its ``data/``; else ``./data`` of the working directory. Never inside an installed
        package.
    """
    if os.environ.get("WINGAERO_DATA"):
        return Path(os.environ["WINGAERO_DATA"])
    return ROOT / "data" if in_checkout() else Path.cwd() / "data"


def git_commit():
    """The checkout's commit (with -dirty when the package differs from it); "unknown" for an installed package."""
    if not in_checkout():
        return "unknown"
    try:
        out = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=ROOT, capture_output=True,
                             text=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "wingaero"], cwd=ROOT,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return out.stdout.strip() + ("-dirty" if dirty else "") if out.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def finalize(ds, title, parameters, summary):
    """Add CF-1.11 global attributes, a one-paragraph summary and the case parameters.

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset; every variable and coordinate must carry ``units`` and ``long_name``.
    title : str
        Its ``title`` attribute.
    parameters : dict
        The inputs, stored as a JSON string in the attribute ``parameters``.
    summary : str
        One paragraph on what the dataset holds.

    Returns
    -------
    xarray.Dataset
        ``ds`` with ``Conventions``, ``title``, ``source``, ``history``, ``references``,
        ``summary`` and ``parameters``.

    Raises
    ------
    ValueError
        When the summary is empty or a variable lacks ``units`` or ``long_name``.
    """
    if not summary.strip():
        raise ValueError(f"dataset {title!r}: the summary is empty")
    for name, var in {**ds.data_vars, **ds.coords}.items():
        if "units" not in var.attrs or "long_name" not in var.attrs:
            raise ValueError(f"dataset {title!r}: variable {name!r} lacks units or long_name")
    now = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    ds.attrs.update(
        Conventions="CF-1.11", title=title, summary=summary,
        source=f"wingaero {__version__} (git {git_commit()})",
        history=f"{now} created by wingaero {__version__}",
        references=REFERENCES, institution="wingaero project",
        parameters=json.dumps(parameters, sort_keys=True, default=str))
    return ds


def write(ds, name, directory=None):
    """Write a dataset to ``<directory>/<name>.nc`` atomically (a temporary file, then a rename).

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset (:func:`finalize` d), written compressed with h5netcdf.
    name : str
        The dataset's name, the file's stem.
    directory : path-like, optional
        The folder, created when missing; :func:`data_dir` by default.
    """
    directory = Path(directory) if directory is not None else data_dir()
    directory.mkdir(parents=True, exist_ok=True)
    target = directory / f"{name}.nc"
    encoding = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars
                if np.issubdtype(ds[v].dtype, np.number)}
    # CF 2.5.1: coordinate variables hold no missing values, so they carry no _FillValue
    encoding.update({c: {"_FillValue": None} for c in ds.coords if np.issubdtype(ds[c].dtype, np.number)})
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".nc.tmp", dir=directory)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="h5netcdf", encoding=encoding)
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return target


def read(name, directory=None):
    """Read dataset ``name`` into memory.

    Parameters
    ----------
    name : str
        The dataset's name.
    directory : path-like, optional
        The folder; :func:`data_dir` by default.

    Returns
    -------
    xarray.Dataset
        The loaded dataset (the file is closed).
    """
    directory = Path(directory) if directory is not None else data_dir()
    with xr.open_dataset(directory / f"{name}.nc", engine="h5netcdf") as ds:
        return ds.load()


#: below this fraction of a variable's largest magnitude an element is compared absolutely (at that
#: fraction of the scale): the near-zero values of a damping crossing zero carry no relative digits
FLOOR = 1e-3


def largest_change(new, reference):
    """Largest elementwise relative difference of every numeric variable at the coordinates both share.

    Each element is compared with its own magnitude, ``abs(x - y) / max(abs(y), FLOOR * max(abs(y)))``:
    relative everywhere except for elements below :data:`FLOOR` of the variable's largest
    magnitude (a damping crossing zero), where the floor takes over. A missing value must
    match a missing value.

    Parameters
    ----------
    new, reference : xarray.Dataset
        The datasets compared (a recomputed one and the committed file).

    Returns
    -------
    dict
        Variable name to its largest relative difference [-].
    """
    shared = {d: np.intersect1d(new[d].values, reference[d].values) for d in new.dims if d in reference.dims}
    a, b = new.sel(shared), reference.sel(shared)
    worst = {}
    for name in a.data_vars:
        if name not in b or not np.issubdtype(a[name].dtype, np.number):
            continue
        x, y = np.asarray(a[name].values, float), np.asarray(b[name].values, float)
        if x.shape != y.shape:
            worst[name] = np.inf
            continue
        nan_mismatch = np.isnan(x) != np.isnan(y)
        scale = np.nanmax(np.abs(y)) if np.any(np.isfinite(y)) else 1.0
        denominator = np.maximum(np.abs(y), FLOOR * (scale or 1.0))
        with np.errstate(invalid="ignore"):
            diff = np.where(np.isnan(x) | np.isnan(y), 0.0, np.abs(x - y) / np.where(denominator > 0, denominator, 1.0))
        worst[name] = np.inf if nan_mismatch.any() else float(np.max(diff, initial=0.0))
    return worst
