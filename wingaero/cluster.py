"""Sweeps on a Dask cluster, for users who outgrow one machine (``pip install wingaero[dask]``).

Two ways, both giving results identical to the local process pool:

* every study and sweep takes an engine: ``wingaero.engine.open_engine(dask=ADDRESS)`` runs
  its grid points on a cluster (``wingaero reproduce --dask ADDRESS`` uses it);
* :func:`flutter_sweep` expresses a ply-angle x sweep-angle flutter sweep with xarray
  and dask arrays, evaluated lazily by whatever scheduler is active.

Example::

    from distributed import Client, LocalCluster
    from wingaero.cluster import flutter_sweep
    from wingaero.paper import load_paper_case
    import numpy as np

    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster):
        ds = flutter_sweep(load_paper_case(), np.arange(-90, 91, 1.0), [0.0, 45.0]).compute()
"""
import numpy as np
import xarray as xr

from .schema import QUANTITIES
from .studies.common import _flutter


def _flutter_cell(phi, sweep, case, configuration, shear):
    r = _flutter((case, float(phi), float(sweep), configuration, shear))[0]
    return np.array([r[k] for k in ("speed", "angular_frequency", "reduced_frequency", "mode", "pk_speed")], dtype=float)


def flutter_sweep(case, ply_angles, sweeps, configuration="clean", shear=True, chunk=16):
    """Flutter over a (ply_angle, sweep) grid as a lazy xarray Dataset backed by dask.

    Variables: flutter_speed [m/s], flutter_angular_frequency [rad/s], flutter_mode,
    flutter_speed_pk [m/s]; NaN (and mode 0) where no flutter is found below
    lambda = LAMBDA_MAX. Call ``.compute()`` to evaluate on the active scheduler.
    """
    import dask.array as da
    phi = xr.DataArray(np.asarray(ply_angles, float), dims="ply_angle")
    sw = xr.DataArray(np.asarray(sweeps, float), dims="sweep")
    phi, sw = xr.broadcast(phi, sw)
    phi = phi.copy(data=da.from_array(phi.values, chunks=(chunk, -1)))
    sw = sw.copy(data=da.from_array(sw.values, chunks=(chunk, -1)))
    out = xr.apply_ufunc(_flutter_cell, phi, sw, kwargs=dict(case=case, configuration=configuration, shear=shear),
                         output_core_dims=[["result"]], vectorize=True, dask="parallelized",
                         output_dtypes=[float], dask_gufunc_kwargs={"output_sizes": {"result": 5}})
    def quantity(name, index):
        units, long_name = QUANTITIES[name]
        return out.isel(result=index).assign_attrs(units=units, long_name=long_name)
    ds = xr.Dataset({
        "flutter_speed": quantity("flutter_speed", 0),
        "flutter_angular_frequency": quantity("flutter_angular_frequency", 1),
        "flutter_mode": quantity("flutter_mode", 3),
        "flutter_speed_pk": quantity("flutter_speed_pk", 4)},
        coords={"ply_angle": ("ply_angle", np.asarray(ply_angles, float), {"units": "degree", "long_name": "paper ply angle"}),
                "sweep": ("sweep", np.asarray(sweeps, float), {"units": "degree", "long_name": "sweep angle"})})
    return ds
