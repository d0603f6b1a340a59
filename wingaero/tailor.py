"""The library behind ``wingaero tailor`` (command line in :mod:`wingaero.cli`): the design that keeps the most margin whichever stores the wing carries.

The robust margin of a design x (numbers of the case file: ply angles, ...) is

    m(x) = min over configurations c of min(V_F,c(x), V_D,c(x)),

with "none below the search limit" counted as ``solution.max_speed``. It is maximised in two
stages: a map of m on a coarse grid over the design box (:func:`design_map`, in parallel), then, from the best grid point, a local refinement of the epigraph problem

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
import xarray as xr

from .analysis import analyze
from .cases import CaseError, assign, parse_case
from .convergence import DEFAULT_TOLERANCE, certified_analysis, continued
from .datasets import aerodynamics_attributes
from .derivatives import flutter_derivatives
from .engine import Engine
from .lattice import DEFAULT_PANELS
from .schema import NONE_BELOW_LIMIT, collect, variable
from .convergence import blocks, in_turn
from .sweep import UNITS, dimension, grid_cases, numeric_keys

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


def evaluate(data, keys, x):
    """The robust margin of one design: :func:`wingaero.analysis.analyze` at the design ``x``.

    The margin is the minimum over the case's configurations of min(V_F, V_D), where "none
    below the search limit" counts as ``solution.max_speed``.

    Parameters
    ----------
    data : dict
        The case file's dictionary.
    keys : sequence of str
        The design's dotted case-file keys (ply angles, say).
    x : sequence of float
        Their values, in the case file's units (degrees for angles).

    Returns
    -------
    margin : float
        The robust margin [m/s].
    critical : str
        The configuration that sets it (``"case"`` for a case without configurations).
    results : dict
        Configuration name to its :class:`wingaero.analysis.WingAnalysis`.

    Raises
    ------
    wingaero.cases.CaseError
        When the design is not a valid case.
    """
    per = analyze(parse_case(with_design(data, keys, x)), 3).per_configuration()
    own = {n: w.margin() for n, w in per.items()}
    return min(own.values()), list(own)[critical_index(list(own.values()))], per


def critical_index(margins):
    """Index (along the last axis of ``margins``) of the configuration that sets the robust margin: the first
    whose margin is within :data:`TIE` of the smallest. Margins certified to TIE cannot tell configurations
    apart, and they often tie (divergence, the same with any store, sets every configuration's): the last
    digits must not pick one."""
    margins = np.asarray(margins, float)
    low = margins.min(axis=-1, keepdims=True)
    return np.argmax(margins <= low + TIE * np.abs(low), axis=-1)


def _speeds(data, keys, x, quantities=("divergence", "flutter"), start=None):
    """Certified divergence and flutter of every configuration at design ``x``: {name: CertifiedAnalysis}; ``start``:
    a neighbouring design's, whose discretizations the refinements start from (:func:`wingaero.convergence.continued`)."""
    case = parse_case(with_design(data, keys, x))
    wings = list(case.configurations) or [(None, case.wing)]
    start = start or {}
    return case, {name: certified_analysis(wing, case.flow, case.max_speed, quantities,
                                           discretization=continued(None, start.get(name)),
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
        v, vd = r.flutter.speed, r.divergence.speed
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
                        sides[i, s] = _speeds(data, keys, xs, ("divergence",))[1]
                ends = [sides[i, s][name].divergence.speed or limit for s in (1, -1)]
                grad[i] = (ends[0] - ends[1]) / (2 * step[i])
        gradients.append(grad)
    return np.array(values), np.array(gradients)


def refine(data, keys, bounds, x0, radius, iterations=10, moves=4):
    """SLSQP on the epigraph problem in a box of half-width ``radius`` (a grid spacing) around ``x0``,
    repeated from each improvement (at most ``moves`` times). The linearised constraints are trusted
    only that far, because V_F bends and jumps where branches trade places: a step that does not
    improve the margin is halved until it does (or given up), and the next box is no larger than it."""
    lo, hi = np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds])
    step = 1e-4 * (hi - lo)
    cache = {}

    def at(x):
        key = tuple(np.round(x, 12))
        if key not in cache:
            cache[key] = _constraints(data, keys, x, step)
        return cache[key]

    x = np.array(x0, float)
    for _ in range(moves):
        box_lo, box_hi = np.maximum(lo, x - radius), np.minimum(hi, x + radius)
        t0 = float(np.min(at(x)[0]))
        scale = box_hi - box_lo

        def design(u):
            return box_lo + u[:-1] * scale

        cons = {"type": "ineq", "fun": lambda u: at(design(u))[0] / t0 - u[-1],
                "jac": lambda u: np.hstack([at(design(u))[1] * scale / t0, -np.ones((at(design(u))[0].size, 1))])}
        u0 = np.append((x - box_lo) / scale, 1.0)
        res = scipy.optimize.minimize(lambda u: -u[-1], u0, jac=lambda u: np.append(np.zeros(len(keys)), -1.0),
                                      bounds=[(0.0, 1.0)] * len(keys) + [(0.0, None)], constraints=[cons],
                                      method="SLSQP", options={"maxiter": iterations, "ftol": 1e-10})
        proposal = np.clip(design(res.x), box_lo, box_hi)
        # backtrack along the step: past a jump of V_F (a branch taking over) the linearisation is wrong
        for fraction in (1.0, 0.5, 0.25, 0.125, 0.0625):
            new = x + fraction * (proposal - x)
            if np.min(at(new)[0]) > np.min(at(x)[0]):
                break
        else:
            break
        on_edge = fraction == 1.0 and np.any((np.isclose(new, box_lo) & (box_lo > lo)) |
                                             (np.isclose(new, box_hi) & (box_hi < hi)))
        radius = radius if on_edge else np.maximum(np.abs(new - x), 1e-6 * (hi - lo))
        x = new
    return x


def _design_block(args):
    """Certified V_F, V_D and critical branch of every configuration of consecutive designs (for the process pool),
    each continued from the design before when ``continuation`` (as :func:`wingaero.sweep.sweep` does)."""
    cases, continuation = args
    designs = in_turn(lambda data, start: _speeds(data, [], [], start=start and start[1]), cases, continuation)
    return [{"case" if name is None else name: {
        "flutter_speed": r.flutter.speed, "divergence_speed": r.divergence.speed,
        "flutter_mode": r.flutter.mode or 0, "error": r.worst, "limit": case.max_speed, **_aerodynamics(case.flow)}
        for name, r in results.items()} for case, results in designs]


def _aerodynamics(flow):
    """A design's aerodynamic model and panel mesh, as :meth:`wingaero.analysis.WingAnalysis.to_json` gives them: the
    map's designs are certified on the flow's mesh (:data:`wingaero.lattice.DEFAULT_PANELS` when it fixes none),
    not refined: their errors hold the Galerkin estimate alone, not the panel mesh's."""
    if flow.aerodynamics == "strip":
        return {"aerodynamics": "strip", "panels": None}
    chordwise, spanwise = flow.panels or DEFAULT_PANELS
    return {"aerodynamics": flow.aerodynamics,
            "panels": {"chordwise": chordwise, "spanwise": spanwise, "tolerance": None, "converged": None,
                       "mesh_error_included": False}}


def design_map(data, varies, engine=None, continuation=True):
    """V_F, V_D, the critical branch and the margins of every configuration over a grid of designs; with
    ``continuation``, each design's refinement starts from its neighbour's in fixed blocks (:func:`wingaero.sweep.sweep`)."""
    cases = grid_cases(data, varies)
    points = [p for block in (engine or Engine()).map(_design_block, [(b, continuation) for b in blocks(cases)], "designs")
              for p in block]
    names = list(points[0])
    shape = tuple(v.size for _, v in varies) + (len(names),)
    dims = tuple(dimension(k) for k, _ in varies) + ("configuration",)

    flat = [p[n] for p in points for n in names]

    def values(key, dtype=float):
        return collect(flat, key, shape, dtype)
    limit = values("limit")
    vf, vd = values("flutter_speed"), values("divergence_speed")
    own = np.fmin(np.where(np.isnan(vf), limit, vf), np.where(np.isnan(vd), limit, vd))
    none = NONE_BELOW_LIMIT
    coords = {dimension(k): (dimension(k), v, {"units": UNITS.get(k.split(".")[-1], "1"), "long_name": k,
                                                "case_key": k}) for k, v in varies}
    coords["configuration"] = ("configuration", names, {"units": "1", "long_name": "store configuration"})
    ds = xr.Dataset({
        "flutter_speed": variable("flutter_speed", dims, vf, comment=none),
        "divergence_speed": variable("divergence_speed", dims, vd, comment=none),
        "flutter_mode": variable("flutter_mode", dims, values("flutter_mode", np.int16)),
        "configuration_margin": (dims, own, {"units": "m s-1", "long_name": "min(V_F, V_D) of each configuration, "
                                 "none counted as the search limit"}),
        "margin": (dims[:-1], own.min(axis=-1), {"units": "m s-1", "long_name": "robust margin: min over "
                   "configurations of min(V_F, V_D)"}),
        "critical_configuration": (dims[:-1], critical_index(own).astype(np.int16), {
            "units": "1", "long_name": "index along configuration of the configuration that sets the margin"}),
        "discretization_error": variable("discretization_error", dims, values("error")),
    }, coords=coords)
    ds.attrs.update(aerodynamics_attributes(flat))
    return ds


#: grid points the local refinement starts from (in parallel), the best, and the best ones that are not
#: its neighbours on the grid (another basin: the margin has several where branches trade places)
STARTS = 2
#: relative margin difference below which two designs count as the same optimum, the certification's
#: default tolerance, below which certified margins cannot tell designs apart
TIE = DEFAULT_TOLERANCE


def _ranked(margin):
    """Flat indices of the grid designs, best margin first; margins equal to :data:`TIE` (a laminate and its
    mirror image) in grid order, so that the ranking does not hang on the last digits."""
    quantized = np.round(margin.ravel() / (TIE * (np.nanmax(np.abs(margin)) or 1.0)))
    return np.lexsort((np.arange(margin.size), -quantized))


def _starts(margin, varies, count):
    """The ``count`` best grid designs, no two of them neighbours on the grid."""
    chosen = []
    for flat in _ranked(margin):
        index = np.array(np.unravel_index(flat, margin.shape))
        if all(np.max(np.abs(index - c)) > 1 for c in chosen):
            chosen.append(index)
        if len(chosen) == count:
            break
    return [np.array([varies[i][1][j] for i, j in enumerate(c)]) for c in chosen]


def _refine(args):
    return refine(*args)


def tailor(data, designs, engine=None, points=None):
    """The robust design over a box of designs, and the map it started from.

    A map of the robust margin (:func:`evaluate`) on a coarse grid, then a local refinement
    from the two best map points (SLSQP on the epigraph problem, with the flutter speeds'
    analytic gradients).

    Parameters
    ----------
    data : dict
        The case file's dictionary, usually with ``[[configurations]]``.
    designs : list of (str, float, float)
        (dotted key, lower bound, upper bound) per design variable, in the case file's units.
    engine : wingaero.engine.Engine, optional
        Where the map's points and the refinements run.
    points : int, optional
        Grid values per key of the map (default :data:`MAP_POINTS`: 37, 19 or 8 for one,
        two or three keys).

    Returns
    -------
    result : dict
        ``design`` (key to value), ``margin_m_s`` [m/s], ``critical_configuration``,
        ``configurations`` (name to ``flutter_speed_m_s``, ``divergence_speed_m_s``,
        ``flutter_mode``) and ``grid_margin_m_s`` (the map's best) [m/s].
    map : xarray.Dataset
        The map (``flutter_speed``, ``divergence_speed``, ``flutter_mode``,
        ``configuration_margin``, ``margin``, ``critical_configuration``).

    References
    ----------
    The book's chapter "Tailoring across store configurations", and "Robust tailoring" in its
    chapter "Derivation", section "Sensitivities".
    """
    keys = [k for k, _, _ in designs]
    n = points or MAP_POINTS.get(len(keys), 6)
    varies = [(k, np.round(np.linspace(lo, hi, n), 12)) for k, lo, hi in designs]
    ds = design_map(data, varies, engine)
    robust = ds.margin.values
    best = np.unravel_index(int(_ranked(robust)[0]), robust.shape)
    x_grid = np.array([varies[i][1][j] for i, j in enumerate(best)])
    bounds = [(lo, hi) for _, lo, hi in designs]
    spacing = np.array([(hi - lo) / (n - 1) for _, lo, hi in designs])
    starts = _starts(robust, varies, STARTS)
    refined = (engine or Engine()).map(_refine, [(data, keys, bounds, x0, spacing) for x0 in starts], "refine")
    scored = [(evaluate(data, keys, x), x) for x in [x_grid, *refined]]
    top = max(s[0][0] for s in scored)
    # designs whose margins agree to TIE (a laminate and its mirror image) are one optimum: the smallest
    # design vector is reported
    (margin, critical, per), x = min((s for s in scored if s[0][0] >= top - TIE * abs(top)), key=lambda s: tuple(s[1]))
    result = {"design": {k: float(v) for k, v in zip(keys, x)}, "margin_m_s": float(margin),
              "critical_configuration": critical,
              "configurations": {name: {"flutter_speed_m_s": w.flutter.speed, "divergence_speed_m_s": w.divergence.speed,
                                        "flutter_mode": w.flutter.mode} for name, w in per.items()},
              "grid_margin_m_s": float(robust[best]),
              "discretization_error": max(w.certified.error.largest("flutter_speed", "divergence_speed")
                                          for w in per.values())}
    ds.attrs.update(tailored_design=json.dumps(result["design"]), tailored_margin_m_s=result["margin_m_s"])
    return result, ds
