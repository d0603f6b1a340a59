"""What every study shares: the grid-point workers of the paper wing and the continued map that runs them, variable
and coordinate helpers, and the certification attributes that say how well a dataset's numbers are converged."""
from dataclasses import asdict

import numpy as np

from ..convergence import blocks, in_turn
from ..engine import Engine
from ..results import FLUTTER_ERRORS
from ..schema import collect, missing_as_nan, variable

THEORIES = ("transverse shear (R = 81)", "Kirchhoff (R -> 0)")


def engine_map(engine, func, items, desc):
    """``[func(i) for i in items]`` on ``engine`` (default: a local process pool on every core)."""
    return (engine or Engine()).map(func, items, desc)


def continued_map(engine, func, items, desc, along):
    """``[func(item, start)[0] for item in items]`` on ``engine``, each point's refinement continued from its neighbour's.

    The items of one curve (equal ``along(item)``, in the order of ``items``) run in fixed blocks of
    :data:`wingaero.convergence.BLOCK`, each in turn on one worker: ``start`` is the certified analysis
    ``func`` returned for the item before in the block (None for a block's first). The blocks depend on the
    items alone, so the results do not depend on the engine.

    Parameters
    ----------
    engine : wingaero.engine.Engine or None
    func : callable
        A module-level ``func(item, start) -> (row, certified)``.
    items : list
    desc : str
        The progress bar's label.
    along : callable
        item -> a hashable naming the curve it lies on.

    Returns
    -------
    list
        The rows, in the order of ``items``.
    """
    curves = {}
    for i, item in enumerate(items):
        curves.setdefault(along(item), []).append(i)
    chunks = [b for members in curves.values() for b in blocks(members)]
    done = engine_map(engine, _in_turn, [(func, [items[i] for i in b]) for b in chunks], desc)
    out = [None] * len(items)
    for members, rows in zip(chunks, done):
        for i, row in zip(members, rows):
            out[i] = row
    return out


def _in_turn(args):
    func, items = args
    return [row for row, _ in in_turn(lambda item, before: func(item, before and before[1]), items)]


def ply_angles(fast, step=1.0, fast_step=10.0, lo=-90.0, hi=90.0):
    return np.arange(lo, hi + 0.5 * step, fast_step if fast else step)


def _coord(name, values, units, long_name):
    return (name, np.asarray(values), {"units": units, "long_name": long_name})


def _var(dims, values, units, long_name, **extra):
    return (dims, np.asarray(values), {"units": units, "long_name": long_name, **extra})


# --- grid-point workers (top level, so that a process pool can run them) ---------------------
# Each returns a dict of certified results and their estimated relative errors, and the certified analysis (the
# next point's start, continued_map); ``start``: the neighbouring point's, or None. ``along_ply_angle`` names each
# worker's curve: every item but its ply angle.

def along_ply_angle(item):
    return tuple(x for i, x in enumerate(item) if i != 1)


def _divergence(args, start=None):
    case, phi, sweep, shear = args
    r = case.analysis(case.wing(phi, sweep, shear=shear), ("divergence",), start=start)
    q = r.divergence.dynamic_pressure
    return {"pressure": missing_as_nan(q), "error": r.error.largest("divergence_dynamic_pressure"),
            "terms": r.discretization.terms, "converged": r.converged}, r


def _frequencies(args, start=None):
    case, phi, sweep, configuration, warping, count = args
    r = case.analysis(case.wing(phi, sweep, configuration, warping=warping), ("frequencies",), count, start=start)
    return {"omega": 2 * np.pi * r.natural_frequencies[:count],
            "error": r.error.largest("natural_frequencies"), "terms": r.discretization.terms,
            "converged": r.converged}, r


def _flutter(args, start=None):
    case, phi, sweep, configuration, shear = args
    r = case.analysis(case.wing(phi, sweep, configuration, shear=shear), ("flutter",), pk_check=True, start=start)
    f = r.flutter
    return {"speed": missing_as_nan(f.speed),
            "angular_frequency": 2 * np.pi * f.frequency if f.found else np.nan,
            "reduced_frequency": missing_as_nan(f.reduced_frequency),
            "mode": int(f.mode) if f.found else 0,
            "pk_speed": missing_as_nan(f.pk_speed),
            "error": r.error.largest(*FLUTTER_ERRORS), "terms": r.discretization.terms, "converged": r.converged}, r


def _certification(results, tolerance):
    """Global attributes saying how well a dataset's numbers are converged."""
    return {"discretization_tolerance": tolerance,
            "discretization_error_max": max(r["error"] for r in results),
            "discretization_converged": int(all(r["converged"] for r in results)),
            "discretization_terms_max": max(r["terms"] for r in results)}


def _flutter_variables(results, dims, shape, case):
    b, wh = case.semichord, case.omega_h
    err = max(r["error"] for r in results)
    speed, omega = collect(results, "speed", shape), collect(results, "angular_frequency", shape)
    mode = collect(results, "mode", shape, np.int16)
    nan_note = "NaN where has_flutter = 0: no flutter below the search limit"
    cert = {"comment": nan_note, "discretization_error": err}
    return {
        "flutter_speed": variable("flutter_speed", dims, speed, **cert),
        "flutter_speed_pk": variable("flutter_speed_pk", dims, collect(results, "pk_speed", shape), **cert),
        "flutter_angular_frequency": variable("flutter_angular_frequency", dims, omega, **cert),
        "flutter_reduced_frequency": variable("flutter_reduced_frequency", dims,
                                              collect(results, "reduced_frequency", shape), **cert),
        "flutter_speed_parameter": _var(dims, speed / (b * wh), "1", "lambda_F = V_F / (b omega_h)", **cert),
        "flutter_frequency_parameter": _var(dims, omega / wh, "1", "Omega_F = omega_F / omega_h", **cert),
        "flutter_mode": variable("flutter_mode", dims, mode),
        "has_flutter": variable("has_flutter", dims, mode > 0),
    }


def _paper_parameters(case, **extra):
    return {"paper_case": asdict(case), "omega_h_rad_s": case.omega_h, "search_limit_m_s": case.max_speed, **extra}

