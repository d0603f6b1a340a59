"""The library behind ``wingaero envelope`` (command line in :mod:`wingaero.cli`): the flutter and divergence boundaries of a case against altitude.

Each altitude is the case with ``flow.altitude`` set (the 1976 standard atmosphere's density and
speed of sound; a ``flow.density`` of the case file is dropped, a ``flow.speed_of_sound`` kept),
analysed like ``wingaero analyze`` (certified; Prandtl-Glauert matched at each point when the case
asks for ``flow.compressibility = "prandtl-glauert"``). The result is the dataset of
``wingaero sweep`` over ``flow.altitude``: true airspeed, equivalent airspeed and Mach number of
the flutter and divergence points at every altitude.
"""
import copy

from .cases import parse_case
from .datasets import finalize
from .sweep import sweep


def envelope(data, altitudes, engine=None):
    """The flutter and divergence boundaries of a case against altitude.

    A ``flow.density`` of the case is dropped: the standard atmosphere sets the density and
    the speed of sound at each altitude.

    Parameters
    ----------
    data : dict
        The case file's dictionary.
    altitudes : array_like
        Geopotential altitudes [m] of the 1976 standard atmosphere, in [−5000, 84852].
    engine : wingaero.engine.Engine, optional
        Where the points run.

    Returns
    -------
    xarray.Dataset
        CF-1.11, dimension ``flow_altitude``; the variables of :func:`wingaero.sweep.sweep`
        (true airspeed [m/s], ``flutter_equivalent_airspeed`` [m/s], ``flutter_mach`` [-], ...).

    Raises
    ------
    wingaero.cases.CaseError
        When an altitude or the case is invalid.
    """
    data = copy.deepcopy(data)
    data.setdefault("flow", {}).pop("density", None)
    ds = sweep(data, [("flow.altitude", altitudes)], engine)
    title = parse_case(data).title
    return finalize(ds, f"Flight envelope of {title!r}", {"case": data, "altitude": list(map(float, altitudes))},
                    f"Flutter and divergence boundaries of the case {title!r} as true airspeed, equivalent airspeed "
                    f"and Mach number against the altitude of the 1976 standard atmosphere (certified, wingaero "
                    f"envelope), {len(altitudes)} altitudes.")
