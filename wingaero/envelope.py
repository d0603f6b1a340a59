"""``wingaero envelope``: the flutter and divergence boundaries of a case against altitude.

Each altitude is the case with ``flow.altitude`` set (the 1976 standard atmosphere's density and
speed of sound; a ``flow.density`` of the case file is dropped, a ``flow.speed_of_sound`` kept),
analysed like ``wingaero analyze`` (certified; Prandtl-Glauert matched at each point when the case
asks for ``flow.compressibility = "prandtl-glauert"``). The result is the dataset of
``wingaero sweep`` over ``flow.altitude``: true airspeed, equivalent airspeed and Mach number of
the flutter and divergence points at every altitude.
"""
import copy
import json
import sys

from .cases import CaseError, output_folder, parse_case, read_case_data
from .datasets import finalize, write
from .engine import open_engine
from .sweep import grid_cases, parse_values, sweep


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


def run(args):
    """``wingaero envelope`` (see :func:`add_parser`)."""
    try:
        if args.output is not None and args.output.suffix != ".nc":
            raise CaseError(f"-o {args.output}: the output is a netCDF file (.nc)")
        if args.plot is not None and args.plot.suffix not in (".png", ".svg", ".pdf"):
            raise CaseError(f"--plot {args.plot}: the picture is a .png, .svg or .pdf file")
        if args.output is None and args.plot is None:
            raise CaseError("envelope: give -o OUT.nc, --plot OUT.png or both")
        for option, path in (("-o", args.output), ("--plot", args.plot)):
            if path is not None:
                output_folder(option, path)
        data = read_case_data(args.case)
        parse_case(data)
        altitudes = parse_values(args.altitude, "flow.altitude")
        probe = copy.deepcopy(data)
        probe.setdefault("flow", {}).pop("density", None)
        grid_cases(probe, [("flow.altitude", altitudes)])  # every altitude valid before anything is computed
        if args.jobs is not None and args.jobs < 1:
            raise CaseError("--jobs: must be >= 1")
    except CaseError as err:
        print(f"wingaero: {str(err).replace('--vary', '--altitude')}", file=sys.stderr)
        return 2
    with open_engine(args.jobs, args.dask) as engine:
        ds = envelope(data, altitudes, engine)
    if args.output is not None:
        print(f"{ds.flow_altitude.size} altitudes written to {write(ds, args.output.stem, args.output.parent)}",
              file=sys.stderr)
    if args.plot is not None:
        import matplotlib
        matplotlib.use("Agg")
        from .plotting import envelope_figure
        envelope_figure(ds).savefig(args.plot, dpi=120)
        print(f"picture written to {args.plot}", file=sys.stderr)
    print(json.dumps({"output": None if args.output is None else str(args.output),
                      "plot": None if args.plot is None else str(args.plot), "altitudes": int(ds.flow_altitude.size)}))
    return 0


def add_parser(sub):
    from pathlib import Path
    p = sub.add_parser("envelope", help="flutter and divergence boundaries (TAS, EAS, Mach) against altitude")
    p.add_argument("case", help="TOML case file, or the name of a packaged example")
    p.add_argument("--altitude", required=True, metavar="START:STOP:STEP",
                   help="altitudes [m] of the 1976 standard atmosphere (STOP included), or V1,V2,...")
    p.add_argument("-o", "--output", type=Path, help="the netCDF file to write (.nc)")
    p.add_argument("--plot", type=Path, help="the picture to draw (.png, .svg or .pdf)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a dask scheduler ('local': a LocalCluster)")
    p.set_defaults(run=run, outputs=lambda args: [args.output, args.plot])
