"""Writing, reading and comparing the netCDF datasets in ``data/`` (CF-1.11 metadata)."""
from datetime import datetime, timezone
import json
import os
from pathlib import Path
import re
import secrets
import subprocess

import numpy as np
import xarray as xr

from . import __version__
from .galerkin import WARN_CONDITION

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
    """The commit of the checkout the package runs from.

    Returns
    -------
    str
        The short hash, with ``-dirty`` when the package's files differ from it; ``"unknown"`` for an
        installed package or when git does not answer.
    """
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


def aerodynamics_attributes(points):
    """The global attributes that say which aerodynamic model made a dataset's points.

    Parameters
    ----------
    points : iterable of dict
        Each point's ``aerodynamics`` (``flow.aerodynamics``) and ``panels``: None under strip theory, else
        ``chordwise`` and ``spanwise`` (the half wing's panels), ``tolerance`` (None: the mesh was fixed, not
        refined) and ``converged``, as :meth:`wingaero.analysis.WingAnalysis.to_json` gives them.

    Returns
    -------
    dict
        ``aerodynamics``: the model (the models, joined by ", ", if the points differ); with the doublet lattice
        also ``panel_meshes``, the meshes used ("8 x 24": chordwise x spanwise, joined by ", "), and where the
        meshes were refined ``panel_tolerance`` and ``panels_converged`` (1: every refined mesh met it, else 0), and
        ``panel_mesh_error``, whether ``discretization_error`` holds the panel mesh's estimated error (only where the
        mesh was refined, not fixed).
    """
    points = list(points)
    out = {"aerodynamics": ", ".join(sorted({p["aerodynamics"] for p in points}))}
    lattice = [p["panels"] for p in points if p["panels"] is not None]
    if lattice:
        out["panel_meshes"] = ", ".join(f"{a} x {b}" for a, b in sorted({(p["chordwise"], p["spanwise"])
                                                                           for p in lattice}))
        refined = [p for p in lattice if p["tolerance"] is not None]
        out["panel_mesh_error"] = ("included in discretization_error" if len(refined) == len(lattice) else
                                   "not included in discretization_error (a fixed mesh)" if not refined else
                                   "included in discretization_error where the mesh was refined, not where it was fixed")
        if refined:
            out["panel_tolerance"] = max(p["tolerance"] for p in refined)
            out["panels_converged"] = int(all(p["converged"] for p in refined))
    return out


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

    Returns
    -------
    pathlib.Path
        The file written.
    """
    directory = Path(directory) if directory is not None else data_dir()
    directory.mkdir(parents=True, exist_ok=True)
    target = directory / f"{name}.nc"
    encoding = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars
                if np.issubdtype(ds[v].dtype, np.number)}
    # CF 2.5.1: coordinate variables hold no missing values, so they carry no _FillValue
    encoding.update({c: {"_FillValue": None} for c in ds.coords if np.issubdtype(ds[c].dtype, np.number)})
    # created like any file of the user's (mode 0666 less the umask, so a group sharing the folder can read it),
    # not 0600 as tempfile.mkstemp would; O_EXCL keeps two writers of one name apart
    tmp = directory / f".{name}.{secrets.token_hex(6)}.nc.tmp"
    os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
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
        finite = np.isfinite(y)
        scale = np.max(np.abs(y[finite])) if np.any(finite) else 1.0
        denominator = np.maximum(np.abs(y), FLOOR * (scale or 1.0))
        with np.errstate(invalid="ignore"):  # equal elements (an infinite error against the same) differ by 0
            diff = np.where(np.isnan(x) | np.isnan(y) | (x == y), 0.0,
                            np.abs(x - y) / np.where(denominator > 0, denominator, 1.0))
        worst[name] = np.inf if nan_mismatch.any() else float(np.max(diff, initial=0.0))
    return worst


# Every fast-grid coordinate lies on the full grid and each point is computed the same way (certified, roots
# converged to 1e-10), so a recomputed dataset reproduces the committed values up to round-off and BLAS
# differences between machines (1e-11 measured). The gate compares element by element (largest_change); 1e-6
# leaves room for round-off and still catches a change of one element by 1e-4 (tests/test_datasets.py).
#: the regression gate, the largest relative change of any element that still counts as the same value
GATE = 1e-6
#: attributes that say which commit computed a file and when; a new commit or date alone is not a new dataset
PROVENANCE = ("source", "history")


def within_precision(ds, reference):
    """``ds`` without the elements past double precision: numerical_checks runs the monomial basis on purpose
    beyond wingaero's warning level of the Gram matrix's condition number, where values keep fewer digits than
    the gate asks and differ between BLAS builds (a Gram condition of 1e17 is itself noise). The mask is the
    reference's, so both sides lose the same elements.

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset to mask.
    reference : xarray.Dataset
        The dataset whose ``basis_condition`` (if any) decides which elements are past double precision.

    Returns
    -------
    xarray.Dataset
        ``ds`` with its floating-point elements NaN where the reference's ``basis_condition`` reaches
        :data:`wingaero.galerkin.WARN_CONDITION`; ``ds`` itself when the reference has no ``basis_condition``.
    """
    if "basis_condition" not in reference:
        return ds
    ok = reference.basis_condition < WARN_CONDITION
    return ds.map(lambda v: v.where(ok) if set(ok.dims) <= set(v.dims) and np.issubdtype(v.dtype, np.floating) else v)


def gated_change(new, reference):
    """The regression gate's measure: :func:`largest_change` of every numeric variable (at the coordinates both
    share) over the elements within double precision (:func:`within_precision`). Compare with :data:`GATE`.

    Parameters
    ----------
    new : xarray.Dataset
        The dataset computed.
    reference : xarray.Dataset
        The dataset it is compared with (the committed file).

    Returns
    -------
    dict
        Variable name to its largest relative difference [-] (:func:`largest_change`).
    """
    return largest_change(within_precision(new, reference), within_precision(reference, reference))


def _same(a, b):
    """Two attribute values are the same: texts equal (JSON texts read as their values), numbers within the gate,
    relatively or, below 1, absolutely (an error estimate is a difference of two solutions: few relative digits)."""
    if isinstance(a, str) and isinstance(b, str):
        try:
            a, b = json.loads(a), json.loads(b)
        except ValueError:
            return a == b
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    x, y = np.asarray(a), np.asarray(b)
    if np.issubdtype(x.dtype, np.number) and np.issubdtype(y.dtype, np.number):
        return x.shape == y.shape and bool(np.allclose(x, y, rtol=GATE, atol=GATE, equal_nan=True))
    return x.shape == y.shape and bool(np.all(x == y))


#: relative agreement of two floating-point grids that count as one (a grid computed by libm, e.g. geomspace,
#: differs in its last bit between machines)
GRID_RTOL = 1e-12


def difference(new, old):
    """What makes ``new`` another dataset than ``old`` (None: the same within the gate), and the largest
    :func:`gated_change` of their values (NaN when their grids differ).

    The same: the same variables on the same grid (coordinates equal; floating-point ones to
    :data:`GRID_RTOL`, as ``numpy.geomspace`` differs in its last bit between libm builds), texts and flags equal, attributes
    the same except :data:`PROVENANCE`, and every numeric element within :data:`GATE`.

    Parameters
    ----------
    new : xarray.Dataset
        The dataset computed.
    old : xarray.Dataset
        The dataset of the file.

    Returns
    -------
    why : str or None
        What differs, in words (``"its ply_angle grid changed"``, ``"flutter_speed changed by ..."``);
        None when the two are the same within the gate.
    change : float
        The largest :func:`gated_change` of their values [-]; NaN when their grids or variables differ.
    """
    if set(new.variables) != set(old.variables):
        return "its variables changed", np.nan
    for name in new.coords:
        x, y = new[name].values, old[name].values
        if x.shape == y.shape and np.issubdtype(x.dtype, np.floating) and np.allclose(x, y, rtol=GRID_RTOL, atol=0):
            new = new.assign_coords({name: (new[name].dims, y, new[name].attrs)})  # a grid made by libm: its last bit
        elif not np.array_equal(x, y):
            return f"its {name} grid changed", np.nan
    for name, var in new.variables.items():
        if var.dims != old[name].dims or var.shape != old[name].shape:
            return f"the dimensions of {name} changed", np.nan
    for name, var in new.data_vars.items():
        if not np.issubdtype(var.dtype, np.number) and not np.array_equal(var.values, old[name].values):
            return f"{name} changed", np.nan
    for name, attrs, previous in [(None, new.attrs, old.attrs), *((v, new[v].attrs, old[v].attrs) for v in new.variables)]:
        keys = (set(attrs) | set(previous)) - (set(PROVENANCE) if name is None else set())
        for key in sorted(keys):
            if key not in attrs or key not in previous or not _same(attrs[key], previous[key]):
                return f"its attribute {key if name is None else f'{name}.{key}'} changed", np.nan
    worst = gated_change(new, old)
    name, change = max(worst.items(), key=lambda kv: kv[1], default=(None, 0.0))
    return (None if change <= GATE else f"{name} changed by {change:.1e} > the gate {GATE:.0e}"), change


def citable(source):
    """Whether a ``source`` attribute names a commit (``wingaero V (git HASH)``), not ``-dirty`` nor ``unknown``.

    Parameters
    ----------
    source : str
        A dataset's ``source`` attribute.

    Returns
    -------
    bool
        True when it names a commit whose tree computed the file.
    """
    return re.fullmatch(r"wingaero \S+ \(git [0-9a-f]{7,40}\)", source) is not None


def update(ds, name, directory=None):
    """Write ``ds`` to ``<directory>/<name>.nc`` unless that file already holds it (:func:`difference` finds
    none): then the file is left as it was, byte for byte, so rebuilding an unchanged checkout changes no file.

    A kept file whose ``source`` names no commit (computed from uncommitted changes, ``-dirty``) takes the
    provenance of ``ds`` when ``ds`` was computed at a commit: its values stay as they were and its history says
    what computed them first. A file written from uncommitted changes is said to be so: it cannot be cited until
    it is recomputed at a commit.

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset computed (:func:`finalize` d).
    name : str
        The dataset's name, the file's stem.
    directory : path-like, optional
        The folder; :func:`data_dir` by default.

    Returns
    -------
    str
        One line: the file and whether it was written (new), kept (with the largest change) or rewritten
        (and why).
    """
    directory = Path(directory) if directory is not None else data_dir()
    target = directory / f"{name}.nc"
    dirty = "" if citable(ds.attrs["source"]) else (f"; computed from uncommitted changes ({ds.attrs['source']}): "
                                                    "not citable until recomputed at a commit")
    if not target.exists():
        return f"{write(ds, name, directory)}: written (new){dirty}"
    old = read(name, directory)
    why, change = difference(ds, old)
    if why is None and not dirty and not citable(old.attrs["source"]):
        first = f"{old.attrs['source']}, {old.attrs['history'][:10]}"
        old.attrs.update(source=ds.attrs["source"], history=f"{ds.attrs['history']}; values recomputed and confirmed "
                         f"within the gate {GATE:.0e} (largest change {change:.1e}), first computed by {first}")
        write(old, name, directory)
        return f"{target}: kept its values, now citable: recomputed at {ds.attrs['source']} (was {first})"
    if why is None:
        return f"{target}: kept (its values agree within the gate: largest change {change:.1e} <= {GATE:.0e})"
    return f"{write(ds, name, directory)}: rewritten ({why}){dirty}"
