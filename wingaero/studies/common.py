"""What every study shares: the grid-point workers of the paper wing, variable and coordinate
helpers, and the certification attributes that say how well a dataset's numbers are converged."""
from dataclasses import asdict

import numpy as np

from ..engine import Engine

THEORIES = ("transverse shear (R = 81)", "Kirchhoff (R -> 0)")


def engine_map(engine, func, items, desc):
    """``[func(i) for i in items]`` on ``engine`` (default: a local process pool on every core)."""
    return (engine or Engine()).map(func, items, desc)


def ply_angles(fast, step=1.0, fast_step=10.0, lo=-90.0, hi=90.0):
    return np.arange(lo, hi + 0.5 * step, fast_step if fast else step)


def _coord(name, values, units, long_name):
    return (name, np.asarray(values), {"units": units, "long_name": long_name})


def _var(dims, values, units, long_name, **extra):
    return (dims, np.asarray(values), {"units": units, "long_name": long_name, **extra})


# --- grid-point workers (top level, so that a process pool can run them) ---------------------
# Each returns a dict of certified results and their estimated relative errors.

def _error(r, *names):
    return max(float(np.max(r.error[n], initial=0.0)) for n in names)


def _divergence(args):
    case, phi, sweep, shear = args
    r = case.analysis(case.wing(phi, sweep, shear=shear), ("divergence",))
    q = r.values["divergence_dynamic_pressure_pa"]
    return {"pressure": np.nan if q is None else q, "error": _error(r, "divergence_dynamic_pressure_pa"),
            "terms": r.discretization.terms, "converged": r.converged}


def _frequencies(args):
    case, phi, sweep, configuration, warping, count = args
    r = case.analysis(case.wing(phi, sweep, configuration, warping=warping), ("frequencies",), count)
    return {"omega": 2 * np.pi * r.values["natural_frequencies_hz"][:count],
            "error": _error(r, "natural_frequencies_hz"), "terms": r.discretization.terms, "converged": r.converged}


FLUTTER_KEYS = ("flutter_speed_m_s", "flutter_frequency_hz", "flutter_reduced_frequency", "flutter_mode")


def _flutter(args):
    case, phi, sweep, configuration, shear = args
    r = case.analysis(case.wing(phi, sweep, configuration, shear=shear), ("flutter",), pk_check=True)
    v = r.values
    none = v["flutter_speed_m_s"] is None
    return {"speed": np.nan if none else v["flutter_speed_m_s"],
            "angular_frequency": np.nan if none else 2 * np.pi * v["flutter_frequency_hz"],
            "reduced_frequency": np.nan if none else v["flutter_reduced_frequency"],
            "mode": 0 if none else int(v["flutter_mode"]),
            "pk_speed": np.nan if v["flutter_speed_pk_m_s"] is None else v["flutter_speed_pk_m_s"],
            "error": _error(r, *FLUTTER_KEYS), "terms": r.discretization.terms, "converged": r.converged}


def _collect(results, key, shape, dtype=float):
    return np.array([r[key] for r in results], dtype=dtype).reshape(shape)


def _certification(results, tolerance):
    """Global attributes saying how well a dataset's numbers are converged."""
    return {"discretization_tolerance": tolerance,
            "discretization_error_max": max(r["error"] for r in results),
            "discretization_converged": int(all(r["converged"] for r in results)),
            "discretization_terms_max": max(r["terms"] for r in results)}


def _flutter_variables(results, dims, shape, case):
    b, wh = case.semichord, case.omega_h
    err = max(r["error"] for r in results)
    speed, omega = _collect(results, "speed", shape), _collect(results, "angular_frequency", shape)
    mode = _collect(results, "mode", shape, np.int16)
    nan_note = "NaN where has_flutter = 0: no flutter below the search limit"
    cert = {"comment": nan_note, "discretization_error": err}
    return {
        "flutter_speed": _var(dims, speed, "m s-1", "flutter speed V_F (k-method)", **cert),
        "flutter_speed_pk": _var(dims, _collect(results, "pk_speed", shape), "m s-1",
                                 "flutter speed V_F (p-k, a consistency check on the same matrices)", **cert),
        "flutter_angular_frequency": _var(dims, omega, "rad s-1", "flutter circular frequency omega_F", **cert),
        "flutter_reduced_frequency": _var(dims, _collect(results, "reduced_frequency", shape), "1",
                                          "k_F = omega_F b / (V_F cos Lambda)", **cert),
        "flutter_speed_parameter": _var(dims, speed / (b * wh), "1", "lambda_F = V_F / (b omega_h)", **cert),
        "flutter_frequency_parameter": _var(dims, omega / wh, "1", "Omega_F = omega_F / omega_h", **cert),
        "flutter_mode": _var(dims, mode, "1", "critical branch, numbered by in-vacuo frequency (0: none)"),
        "has_flutter": _var(dims, (mode > 0).astype(np.int8), "1", "1 where a branch goes unstable below the limit",
                            flag_values=np.int8([0, 1]), flag_meanings="no_flutter_below_limit flutter_below_limit"),
    }


def _paper_parameters(case, **extra):
    return {"paper_case": asdict(case), "omega_h_rad_s": case.omega_h, "search_limit_m_s": case.max_speed, **extra}

