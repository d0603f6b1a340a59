"""``wingaero tailor``: the design that keeps the most margin whichever stores the wing carries.

The robust margin of a design x (numbers of the case file: ply angles, ...) is

    m(x) = min over configurations c of min(V_F,c(x), V_D,c(x)),

with "none below the search limit" counted as ``solution.max_speed``. It is maximised in two
stages: a map of m on a coarse grid over the design box (a :func:`wingaero.sweep.sweep`, in
parallel), then, from the best grid point, a local refinement of the epigraph problem

    maximise t  subject to  t <= V_F,c(x), t <= V_D,c(x) for every c,  x in the box,

by SLSQP with the flutter speeds' implicit-function gradients (:mod:`wingaero.derivatives`)
and the divergence speeds' central differences. m is not smooth where the critical
configuration or branch changes, or where a hump mode makes V_F jump; the refinement is
kept only when it improves on the grid's best, and the reported margin is always that of
``analyze`` at the reported design.
"""
import json
import math

import numpy as np
import scipy.optimize

from .cases import CaseError, analyze, parse_case
from .convergence import certified_analysis
from .datasets import finalize
from .derivatives import flutter_derivatives
from .sweep import assign, numeric_keys, sweep

#: grid points per design key of the coarse map, by the number of keys (about 400 designs at most)
MAP_POINTS = {1: 37, 2: 19, 3: 8}


def parse_design(text, data):
    """(key, lo, hi) of one ``--design KEY=LO:HI``."""
    key, sep, spec = text.partition("=")
    key = key.strip()
    allowed = numeric_keys(data)
    if not sep or key not in allowed:
        raise CaseError(f"--design {key if sep else text}: not a number of this case file "
                        f"(allowed keys: {', '.join(allowed)})")
    try:
        lo, hi = (float(x) for x in spec.split(":"))
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError
    except ValueError:
        raise CaseError(f"--design {key}: the range must be LO:HI with LO < HI (got {spec!r})") from None
    return key, lo, hi


def with_design(data, keys, x):
    for key, value in zip(keys, x):
        data = assign(data, key, float(value))
    return data


def margins(ds, limit):
    """Per configuration: min(V_F, V_D) with "none" counted as the search limit; and the robust margin."""
    own = np.fmin(ds.flutter_speed.fillna(limit), ds.divergence_speed.fillna(limit))
    if "configuration" in own.dims:
        return own, own.min("configuration")
    return own, own


def evaluate(data, keys, x):
    """analyze at design ``x``: (robust margin, critical configuration, {name: results})."""
    case = parse_case(with_design(data, keys, x))
    res = analyze(case, 3)
    per = res.get("configurations") or {"case": {k: v for k, v in res.items() if k != "title"}}
    limit = case.max_speed
    own = {n: min(r["flutter_speed_m_s"] or limit, r["divergence_speed_m_s"] or limit) for n, r in per.items()}
    critical = min(own, key=own.get)
    return own[critical], critical, per


def _speeds(data, keys, x):
    """Certified divergence and flutter of every configuration at design ``x``: {name: Certified}."""
    case = parse_case(with_design(data, keys, x))
    wings = list(case.configurations) or [(None, case.wing)]
    return case, {name: certified_analysis(wing, case.flow, case.max_speed, ("divergence", "flutter"),
                                           tolerance=case.tolerance, pk_check=False, warn=False)
                  for name, wing in wings}


def _constraints(data, keys, x, step):
    """V_F and V_D of every configuration at ``x`` (the limit where none) and their gradients: V_F's by the
    implicit-function theorem, V_D's by central differences (only where divergence occurs)."""
    case, results = _speeds(data, keys, x)
    limit, point = case.max_speed, with_design(data, keys, x)
    values, gradients = [], []
    sides = {}
    for name, r in results.items():
        v, vd = r.values["flutter_speed_m_s"], r.values["divergence_speed_m_s"]
        d = flutter_derivatives(point, keys, name, case.tolerance, result=r) if v is not None else None
        values.append(limit if v is None else v)
        gradients.append([0.0 if d is None else d[k]["flutter_speed"] for k in keys])
        values.append(limit if vd is None else vd)
        grad = np.zeros(len(keys))
        if vd is not None:
            for i in range(len(keys)):
                for s in (1, -1):
                    if (i, s) not in sides:
                        xs = np.array(x, float)
                        xs[i] += s * step[i]
                        sides[i, s] = _speeds(data, keys, xs)[1]
                ends = [sides[i, s][name].values["divergence_speed_m_s"] or limit for s in (1, -1)]
                grad[i] = (ends[0] - ends[1]) / (2 * step[i])
        gradients.append(grad)
    return np.array(values), np.array(gradients)


def refine(data, keys, bounds, x0, iterations=30):
    """SLSQP on the epigraph problem from ``x0``; returns the design (None if it does not improve)."""
    scale = np.array([hi - lo for lo, hi in bounds])
    step = 1e-4 * scale
    cache = {}

    def at(z):
        key = tuple(np.round(z, 12))
        if key not in cache:
            cache[key] = _constraints(data, keys, z[:-1], step)
        return cache[key]

    t0 = float(np.min(at(np.append(x0, 0.0))[0]))
    z0 = np.append(x0, t0)
    cons = {"type": "ineq", "fun": lambda z: at(z)[0] - z[-1],
            "jac": lambda z: np.hstack([at(z)[1], -np.ones((at(z)[1].shape[0], 1))])}
    res = scipy.optimize.minimize(lambda z: -z[-1] / t0, z0, jac=lambda z: np.append(np.zeros(len(keys)), -1 / t0),
                                  bounds=list(bounds) + [(0.0, None)], constraints=[cons], method="SLSQP",
                                  options={"maxiter": iterations, "ftol": 1e-9})
    return np.clip(res.x[:-1], [b[0] for b in bounds], [b[1] for b in bounds])


def tailor(data, designs, engine=None, points=None):
    """The robust design over the box ``designs`` = [(key, lo, hi)], and the map it started from.

    Returns (result, map): result has ``design`` (key -> value), ``margin_m_s``,
    ``critical_configuration`` and ``configurations`` (name -> flutter_speed_m_s,
    divergence_speed_m_s, flutter_mode); map is the sweep dataset of the coarse grid with
    ``margin`` (robust) and ``configuration_margin`` added.
    """
    keys = [k for k, _, _ in designs]
    n = points or MAP_POINTS.get(len(keys), 6)
    varies = [(k, np.round(np.linspace(lo, hi, n), 12)) for k, lo, hi in designs]
    ds = sweep(data, varies, engine, frequencies=1)
    limit = float(ds.search_limit.max())
    own, robust = margins(ds, limit)
    ds["margin"] = (robust.dims, robust.values, {"units": "m s-1", "long_name": "robust margin: min over "
                    "configurations of min(V_F, V_D), none counted as the search limit"})
    if "configuration" in own.dims:
        ds["configuration_margin"] = (own.dims, own.values, {"units": "m s-1",
                                      "long_name": "min(V_F, V_D) of each configuration, none counted as the limit"})
    best = np.unravel_index(int(np.argmax(robust.values)), robust.shape)
    x_grid = np.array([varies[i][1][j] for i, j in enumerate(best)])
    bounds = [(lo, hi) for _, lo, hi in designs]
    candidates = [x_grid]
    try:
        candidates.append(refine(data, keys, bounds, x_grid))
    except (ValueError, np.linalg.LinAlgError):  # the refinement is an improvement, not a requirement
        pass
    scored = [(evaluate(data, keys, x), x) for x in candidates]
    (margin, critical, per), x = max(scored, key=lambda s: s[0][0])
    result = {"design": {k: float(v) for k, v in zip(keys, x)}, "margin_m_s": float(margin),
              "critical_configuration": critical,
              "configurations": {name: {"flutter_speed_m_s": r["flutter_speed_m_s"],
                                        "divergence_speed_m_s": r["divergence_speed_m_s"],
                                        "flutter_mode": r["flutter_mode"]} for name, r in per.items()},
              "grid_margin_m_s": float(robust.values[best])}
    ds.attrs.update(tailored_design=json.dumps(result["design"]), tailored_margin_m_s=result["margin_m_s"])
    return result, ds


def run(args):
    """``wingaero tailor`` (see :func:`add_parser`)."""
    import sys
    from .cases import read_case_data
    from .engine import open_engine
    from . import datasets
    try:
        if args.output is not None and args.output.suffix != ".nc":
            raise CaseError(f"-o {args.output}: the output is a netCDF file (.nc)")
        data = read_case_data(args.case)
        parse_case(data)
        designs = [parse_design(d, data) for d in args.design]
        if len({k for k, _, _ in designs}) != len(designs):
            raise CaseError("--design: a key is given twice")
        for key, lo, hi in designs:  # both ends must be valid cases
            for v in (lo, hi):
                try:
                    parse_case(assign(data, key, v))
                except CaseError as err:
                    raise CaseError(f"--design {key}: at {v:g}: {err}") from None
        if args.jobs is not None and args.jobs < 1:
            raise CaseError("--jobs: must be >= 1")
    except CaseError as err:
        print(f"wingaero: {err}", file=sys.stderr)
        return 2
    with open_engine(args.jobs, args.dask) as engine:
        result, ds = tailor(data, designs, engine)
    if args.output is not None:
        title = parse_case(data).title
        finalize(ds, f"Tailoring of {title!r}: " + ", ".join(k for k, _, _ in designs), {"case": data, "design": designs},
                 f"Robust margin (min over store configurations of min(V_F, V_D)) of {title!r} over a grid of "
                 + ", ".join(k for k, _, _ in designs) + ", with the refined robust design in the attributes.")
        print(f"map written to {datasets.write(ds, args.output.stem, args.output.parent)}", file=sys.stderr)
    public = {k: result[k] for k in ("design", "margin_m_s", "critical_configuration", "configurations")}
    if args.json:
        print(json.dumps(public))
    else:
        print("design: " + ", ".join(f"{k} = {v:.4g}" for k, v in result["design"].items()))
        print(f"robust margin: {result['margin_m_s']:.5g} m/s, critical configuration {result['critical_configuration']!r}")
        for name, r in result["configurations"].items():
            vf, vd = r["flutter_speed_m_s"], r["divergence_speed_m_s"]
            print(f"  {name}: flutter {'none' if vf is None else f'{vf:.5g} m/s, branch ' + str(r['flutter_mode'])}; "
                  f"divergence {'none' if vd is None else f'{vd:.5g} m/s'}")
    return 0


def add_parser(sub):
    from pathlib import Path
    p = sub.add_parser("tailor", help="the design with the largest margin over every store configuration")
    p.add_argument("case", help="TOML case file (with [[configurations]]), or a packaged example's name")
    p.add_argument("--design", action="append", required=True, metavar="KEY=LO:HI",
                   help="a dotted key of the case file and its range (repeat for more design variables)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("-o", "--output", type=Path, help="write the evaluated designs (the map) to this netCDF file")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a dask scheduler ('local': a LocalCluster)")
    p.set_defaults(run=run)

