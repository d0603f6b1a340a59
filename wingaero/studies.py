"""The parameter sweeps behind every dataset in ``data/``: one function per dataset.

Each function returns a finalized :class:`xarray.Dataset`; ``fast=True`` computes
a subset of the full grid (every coordinate of the fast grid is on the full grid,
so a fast run can be checked against the committed full-resolution file).
Grid points run in parallel on ``jobs`` local processes.
"""
from concurrent.futures import ProcessPoolExecutor
import atexit
from dataclasses import asdict
import json
import multiprocessing
import os
import signal

import numpy as np
import xarray as xr

from .aerodynamics import Flow
from .datasets import finalize
from .exact import ExactWing
from .flutter import FlutterSystem
from .convergence import DEFAULT_TOLERANCE, analysis, certified_analysis, certified_pk_sweep
from .galerkin import Discretization, GalerkinModel
from .paper import CONFIGURATIONS, load_paper_case
from .section import BeamSection
from .vibration import modes
from .wing import Store, Wing

THEORIES = ("transverse shear (R = 81)", "Kirchhoff (R -> 0)")
GOLAND = dict(bending_stiffness=9.77e6, torsional_stiffness=0.987e6, mass_per_length=35.71,
              elastic_axis=0.33, center_of_gravity=0.43, pitch_inertia=8.64)
GOLAND_GEOMETRY = dict(semispan=6.096, chord=1.8288)


def jobs_default():
    return int(os.environ.get("WINGAERO_JOBS", os.cpu_count() or 1))


def parallel_map(func, items, jobs=None, desc=None):
    """``[func(i) for i in items]`` on a process pool, with a progress bar on a terminal.

    With $WINGAERO_ENGINE=dask the work goes to the active dask.distributed client instead
    (:mod:`wingaero.cluster`); the results are the same either way.
    """
    from tqdm import tqdm
    items = list(items)
    if os.environ.get("WINGAERO_ENGINE", "processes") == "dask":
        from .cluster import dask_map
        return dask_map(func, items)
    jobs = jobs_default() if jobs is None else jobs
    bar = dict(total=len(items), desc=desc, disable=None, leave=False)
    if jobs <= 1 or len(items) < 8:
        return [func(i) for i in tqdm(items, **bar)]
    # Workers are spawned with single-threaded BLAS: the matrices are small, and several
    # processes each spinning several BLAS threads on the same cores run 5x slower. The
    # pool is kept for the life of the process, so that later sweeps skip the start-up.
    limits = {v: "1" for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    saved = {v: os.environ.get(v) for v in limits}
    os.environ.update(limits)
    try:
        pool = _pool(jobs)
        return list(tqdm(pool.map(func, items, chunksize=max(1, len(items) // (8 * jobs))), **bar))
    finally:
        for v, old in saved.items():
            if old is None:
                os.environ.pop(v)
            else:
                os.environ[v] = old


_POOLS = {}


def _ignore_interrupts():
    """Worker initializer: an interrupt (Ctrl-C, a kernel shutting down) is the parent's to handle;
    workers ignore it and are shut down cleanly with the pool, without a traceback each."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _pool(jobs):
    if jobs not in _POOLS:
        _POOLS[jobs] = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                           initializer=_ignore_interrupts)
        atexit.register(_POOLS[jobs].shutdown)
    return _POOLS[jobs]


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
        "has_flutter": _var(dims, (mode > 0).astype(np.int8), "1", "1 where a branch goes unstable below the limit"),
    }


def _paper_parameters(case, **extra):
    return {"paper_case": asdict(case), "omega_h_rad_s": case.omega_h, "search_limit_m_s": case.max_speed, **extra}


# --- the paper's figures --------------------------------------------------------------------

def fig02_divergence(fast=False, jobs=None, case=None):
    """Fig. 2: normalised divergence pressure vs ply angle, swept back / straight / swept forward.

    A root above the search limit (``case.max_speed``) is reported as none, like flutter.
    """
    case = case or load_paper_case()
    phis = ply_angles(fast)
    sweeps = np.array([-30.0, -15.0, 0.0, 15.0, 30.0])
    grid = [(case, p, s, sh) for p in phis for s in sweeps for sh in (True, False)]
    out = parallel_map(_divergence, grid, jobs, "Fig. 2")
    q = _collect(out, "pressure", (phis.size, sweeps.size, 2))
    q_ref = _divergence((case, 0.0, 0.0, True))["pressure"]
    dims = ("ply_angle", "sweep", "theory")
    speed = np.sqrt(2 * q / case.air_density) / np.cos(np.radians(sweeps))[None, :, None]
    cert = {"comment": "NaN where has_divergence = 0", "discretization_error": max(o["error"] for o in out)}
    ds = xr.Dataset(
        {"divergence_pressure": _var(dims, q, "Pa", "normal dynamic pressure at divergence (q_n)_D", **cert),
         "normalized_divergence_pressure": _var(dims, q / q_ref, "1", "(q_n)_D / (q_n)_D at Lambda = phi = 0 (shear)",
                                                **cert),
         "divergence_speed": _var(dims, speed, "m s-1", "free-stream divergence speed", **cert),
         "has_divergence": _var(dims, np.isfinite(q).astype(np.int8), "1",
                                "1 where a real positive root exists below the search limit")},
        coords={"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                "sweep": _coord("sweep", sweeps, "degree", "sweep angle Lambda, positive swept back"),
                "theory": _coord("theory", list(THEORIES), "1", "transverse shear model")})
    ds.attrs.update(_certification(out, case.tolerance))
    return finalize(ds, "Fig. 2: divergence vs ply angle", _paper_parameters(case, reference_pressure_pa=q_ref),
                    "Divergence of the paper wing (strip theory, Eqs. 12-14) for swept and straight wings.")


def _frequency_dataset(case, grid, shape, dims, coords, title, jobs):
    out = parallel_map(_frequencies, grid, jobs, title)
    w = _collect(out, "omega", shape + (3,))
    cert = {"discretization_error": max(o["error"] for o in out)}
    ds = xr.Dataset(
        {"angular_frequency": _var(dims, w, "rad s-1", "natural circular frequency", **cert),
         "frequency_parameter": _var(dims, w / case.omega_h, "1", "omega / omega_h", **cert)},
        coords={**coords, "mode": _coord("mode", [1, 2, 3], "1", "mode number, by frequency")})
    ds.attrs.update(_certification(out, case.tolerance))
    return finalize(ds, title, _paper_parameters(case))


def fig03_warping(fast=False, jobs=None, case=None):
    """Fig. 3: the three lowest frequencies with free and restrained warping, straight clean wing."""
    case = case or load_paper_case()
    phis = ply_angles(fast)
    warpings = ["free", "restrained"]
    grid = [(case, p, 0.0, "clean", w, 3) for p in phis for w in warpings]
    coords = {"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
              "warping": _coord("warping", warpings, "1", "root warping condition")}
    return _frequency_dataset(case, grid, (phis.size, 2), ("ply_angle", "warping", "mode"), coords,
                              "Fig. 3: warping restraint and frequencies", jobs)


def fig04_05_store_frequencies(fast=False, jobs=None, case=None):
    """Figs. 4-5: the three lowest frequencies for each store combination, Lambda = 0 and 45 deg."""
    case = case or load_paper_case()
    phis = ply_angles(fast)
    sweeps = np.array([0.0, 45.0])
    grid = [(case, p, s, c, "restrained", 3) for p in phis for s in sweeps for c in CONFIGURATIONS]
    coords = {"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
              "sweep": _coord("sweep", sweeps, "degree", "sweep angle Lambda"),
              "configuration": _coord("configuration", list(CONFIGURATIONS), "1", "external stores")}
    return _frequency_dataset(case, grid, (phis.size, 2, len(CONFIGURATIONS)),
                              ("ply_angle", "sweep", "configuration", "mode"), coords,
                              "Figs. 4-5: stores and frequencies", jobs)


def _flutter_sweep(case, phis, sweeps, configurations, theories, jobs, desc):
    grid = [(case, p, s, c, t == THEORIES[0]) for p in phis for s in sweeps for c in configurations for t in theories]
    return parallel_map(_flutter, grid, jobs, desc)


def fig06_07_clean_flutter(fast=False, jobs=None, case=None):
    """Figs. 6-7: clean-wing flutter speed and frequency vs ply angle for several sweep angles."""
    case = case or load_paper_case()
    phis = ply_angles(fast)
    sweeps = np.array([0.0, 15.0, 30.0, 45.0])
    res = _flutter_sweep(case, phis, sweeps, ["clean"], THEORIES, jobs, "Figs. 6-7")
    dims = ("ply_angle", "sweep", "theory")
    ds = xr.Dataset(_flutter_variables(res, dims, (phis.size, sweeps.size, 2), case),
                    coords={"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                            "sweep": _coord("sweep", sweeps, "degree", "sweep angle Lambda, positive swept back"),
                            "theory": _coord("theory", list(THEORIES), "1", "transverse shear model")})
    ds.attrs.update(_certification(res, case.tolerance))
    return finalize(ds, "Figs. 6-7: clean-wing flutter", _paper_parameters(case, max_speed_m_s=case.max_speed))


def _store_flutter(fast, jobs, case, sweep, title):
    case = case or load_paper_case()
    phis = ply_angles(fast)
    res = _flutter_sweep(case, phis, [sweep], CONFIGURATIONS, THEORIES[:1], jobs, title)
    dims = ("ply_angle", "configuration")
    ds = xr.Dataset(_flutter_variables(res, dims, (phis.size, len(CONFIGURATIONS)), case),
                    coords={"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                            "configuration": _coord("configuration", list(CONFIGURATIONS), "1", "external stores")})
    ds.attrs["sweep_deg"] = sweep
    ds.attrs.update(_certification(res, case.tolerance))
    return finalize(ds, title, _paper_parameters(case, max_speed_m_s=case.max_speed, sweep_deg=sweep))


def fig08_09_store_flutter(fast=False, jobs=None, case=None):
    """Figs. 8-9: flutter of the straight wing with each store combination."""
    return _store_flutter(fast, jobs, case, 0.0, "Figs. 8-9: store flutter, straight wing")


def fig11_12_store_flutter(fast=False, jobs=None, case=None):
    """Figs. 11-12: flutter of the 45-deg swept-back wing with each store combination."""
    return _store_flutter(fast, jobs, case, 45.0, "Figs. 11-12: store flutter, 45 deg swept back")


def _damping_curves(args):
    case, phi, configuration, speeds = args
    system, p, error, ok = certified_pk_sweep(case.wing(phi, 0.0, configuration), case.flow, speeds, case.tolerance)
    # the error is relative to the wing's own lowest frequency; the dataset's unit is omega_h
    error *= system.omega_vacuum[0] / case.omega_h
    return {"re": p.real, "im": p.imag, "error": error, "terms": system.model.discretization.terms,
            "converged": error <= case.tolerance}


def fig10_hump(fast=False, jobs=None, case=None):
    """Fig. 10: damping of the lowest branches vs lambda near the flutter-boundary jump (tip store)."""
    case = case or load_paper_case()
    phis = ply_angles(fast, 1.0, 5.0, 0.0, 20.0)
    lam = np.arange(0.5, 80.0 + 1e-9, 2.0 if fast else 0.5)
    speeds = lam * case.semichord * case.omega_h
    configurations = ["clean", "tip store"]
    grid = [(case, p, c, speeds) for p in phis for c in configurations]
    out = parallel_map(_damping_curves, grid, jobs, "Fig. 10")
    shape = (phis.size, 2, lam.size, 4)
    re, im = _collect(out, "re", shape), _collect(out, "im", shape)
    wh = case.omega_h
    dims = ("ply_angle", "configuration", "speed_parameter", "mode")
    err = {"discretization_error": max(o["error"] for o in out),
           "comment": "discretization_error: absolute, in units of omega_h"}
    ds = xr.Dataset(
        {"delta": _var(dims, re / wh, "1", "delta = Re(p) / omega_h, positive unstable (p-k)", **err),
         "frequency_parameter": _var(dims, im / wh, "1", "Omega = Im(p) / omega_h (p-k)", **err)},
        coords={"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                "configuration": _coord("configuration", configurations, "1", "external stores"),
                "speed_parameter": _coord("speed_parameter", lam, "1", "lambda = V / (b omega_h)"),
                "mode": _coord("mode", [1, 2, 3, 4], "1", "branch, numbered by in-vacuo frequency")})
    ds.attrs.update(_certification(out, case.tolerance))
    return finalize(ds, "Fig. 10: damping near the flutter-boundary jump", _paper_parameters(case))


# --- validation and numerical checks ----------------------------------------------------------

def goland_wing(**section):
    return Wing(**GOLAND_GEOMETRY, section=BeamSection(**{**GOLAND, **section}))


def goland_vg(fast=False, jobs=None):
    """V-g and V-f of Goland's wing (p-k, six branches, certified), 5 to 200 m/s."""
    speeds = np.arange(5.0, 200.0 + 1e-9, 5.0 if fast else 1.0)
    system, p, error, ok = certified_pk_sweep(goland_wing(), Flow(), speeds, branches=6)
    ds = system.vg_dataset(speeds, roots=p)
    r = certified_analysis(goland_wing(), Flow(), 400.0, ("flutter",))
    ds.attrs.pop("omega_h")
    for name in ("frequency", "angular_frequency", "damping", "growth_rate"):
        ds[name].attrs.update(discretization_error=error, comment="discretization_error: absolute, in units of "
                              "the lowest in-vacuo frequency")
    ds.attrs.update(discretization_error_max=max(error, r.worst), discretization_converged=int(ok and r.converged),
                    discretization_terms_max=system.model.discretization.terms)
    return finalize(ds, "Goland wing: V-g and V-f",
                    {"wing": "Goland", "terms": system.model.discretization.terms, "density": 1.225,
                     "flutter_speed_m_s": r.values["flutter_speed_m_s"],
                     "flutter_angular_frequency_rad_s": 2 * np.pi * r.values["flutter_frequency_hz"],
                     "flutter_discretization_error": r.worst})


def _goland_terms(args):
    n, kind = args
    wing = goland_wing()
    flow = Flow(theodorsen=kind)
    omega = modes(GalerkinModel(wing, Discretization(n)))[0]
    r = FlutterSystem(wing, flow, Discretization(n)).flutter(400.0)
    w5 = np.full(5, np.nan)
    w5[: min(5, omega.size)] = omega[:5]
    return w5, r.speed, r.angular_frequency, r.pk_speed, r.pk_angular_frequency


def goland_convergence(fast=False, jobs=None):
    """Goland's wing: frequencies and flutter vs Galerkin terms, exact and rational C(k), with the exact solution."""
    terms = np.arange(2, 13, 2 if fast else 1)
    kinds = ["exact", "rational"]
    out = parallel_map(_goland_terms, [(n, k) for n in terms for k in kinds], jobs, "Goland")
    shape = (terms.size, 2)
    w = np.array([o[0] for o in out]).reshape(shape + (5,))
    scal = np.array([o[1:] for o in out], dtype=float).reshape(shape + (4,))
    ex = ExactWing(goland_wing(), Flow(density=0.0)).natural_frequencies(5)
    flutter_exact = [ExactWing(goland_wing(), Flow(theodorsen=k)).flutter(scal[-1, i, 0], scal[-1, i, 1])
                     for i, k in enumerate(kinds)]
    note = "NaN where the basis has fewer modes than five"
    ds = xr.Dataset(
        {"angular_frequency": _var(("terms", "theodorsen", "mode"), w, "rad s-1", "natural circular frequency (Galerkin)",
                                   comment=note),
         "flutter_speed": _var(("terms", "theodorsen"), scal[..., 0], "m s-1", "flutter speed, k-method"),
         "flutter_angular_frequency": _var(("terms", "theodorsen"), scal[..., 1], "rad s-1", "flutter frequency, k-method"),
         "flutter_speed_pk": _var(("terms", "theodorsen"), scal[..., 2], "m s-1", "flutter speed, p-k"),
         "flutter_angular_frequency_pk": _var(("terms", "theodorsen"), scal[..., 3], "rad s-1", "flutter frequency, p-k"),
         "exact_angular_frequency": _var(("mode",), ex, "rad s-1", "natural circular frequency, exact solution"),
         "exact_flutter_speed": _var(("theodorsen",), [f[0] for f in flutter_exact], "m s-1",
                                     "flutter speed, exact solution"),
         "exact_flutter_angular_frequency": _var(("theodorsen",), [f[1] for f in flutter_exact], "rad s-1",
                                                 "flutter frequency, exact solution")},
        coords={"terms": _coord("terms", terms, "1", "Galerkin terms per field"),
                "theodorsen": _coord("theodorsen", kinds, "1", "Theodorsen function: exact or Eq. (18)"),
                "mode": _coord("mode", np.arange(1, 6), "1", "mode number")})
    return finalize(ds, "Goland wing: convergence and validation", {"wing": "Goland", "density": 1.225})


#: Tip weight of the Goland-wing tip-weight cases: K_p = 0.2 c (our choice, documented in the book).
TIP_GYRATION = 0.2


def _with_exact(wing, r):
    """Galerkin results ``r`` (a :class:`~wingaero.convergence.Certified`) of ``wing`` beside the exact ones."""
    v = r.values
    omega = 2 * np.pi * v["natural_frequencies_hz"]
    speed = v["flutter_speed_m_s"]
    flutter_omega = 2 * np.pi * v["flutter_frequency_hz"] if speed else np.nan
    ex_f = ExactWing(wing).flutter(speed, flutter_omega) if speed else (np.nan, np.nan)
    ex_w = ExactWing(wing, Flow(density=0.0)).natural_frequencies(omega.size, 1.2 * omega[-1], 600)
    return {"omega": omega, "exact_omega": ex_w, "speed": speed or np.nan, "flutter_omega": flutter_omega,
            "mode": v["flutter_mode"] or 0, "exact_speed": ex_f[0], "exact_flutter_omega": ex_f[1],
            "error": r.worst, "terms": r.discretization.terms, "converged": r.converged}


def _tip_point(args):
    """Galerkin (``n`` terms, or certified when ``n`` is None) and exact results of one tip weight."""
    ratio, eps, n = args
    wing = goland_wing()
    tip = (Store(1.0, ratio * wing.mass, eps, TIP_GYRATION * wing.chord),) if ratio > 0 else ()
    wing = wing.with_(stores=tip)
    disc = None if n is None else Discretization(n)
    return _with_exact(wing, certified_analysis(wing, Flow(), 500.0, ("frequencies", "flutter"), 3, disc,
                                                fixed=n is not None, pk_check=False, warn=False))


def tip_weight(fast=False, jobs=None):
    """Goland's wing with a tip weight: Galerkin vs the exact solution, mass sweep and convergence."""
    ratios = np.round(np.arange(0.0, 0.5 + 1e-9, 0.1 if fast else 0.05), 10)
    eps = np.array([0.0, 0.1])
    terms = np.arange(2, 11, 2 if fast else 1)
    grid = [(r, e, None) for r in ratios for e in eps] + [(0.1, e, n) for n in terms for e in eps]
    out = parallel_map(_tip_point, grid, jobs, "tip weights")
    mass_out, conv_out = out[: ratios.size * 2], out[ratios.size * 2:]

    def stack(rows, key, shape):
        return _collect(rows, key, shape)
    ms, cs = (ratios.size, 2), (terms.size, 2)
    ds = xr.Dataset(
        {"angular_frequency": _var(("mass_ratio", "cg_offset", "mode"), stack(mass_out, "omega", ms + (3,)), "rad s-1",
                                   "natural circular frequency, Galerkin (certified)"),
         "exact_angular_frequency": _var(("mass_ratio", "cg_offset", "mode"), stack(mass_out, "exact_omega", ms + (3,)),
                                         "rad s-1", "natural circular frequency, exact"),
         "flutter_speed": _var(("mass_ratio", "cg_offset"), stack(mass_out, "speed", ms), "m s-1", "flutter speed, Galerkin"),
         "flutter_angular_frequency": _var(("mass_ratio", "cg_offset"), stack(mass_out, "flutter_omega", ms), "rad s-1",
                                           "flutter frequency, Galerkin"),
         "flutter_mode": _var(("mass_ratio", "cg_offset"), stack(mass_out, "mode", ms).astype(np.int16), "1",
                              "critical branch, by in-vacuo frequency"),
         "exact_flutter_speed": _var(("mass_ratio", "cg_offset"), stack(mass_out, "exact_speed", ms), "m s-1", "flutter speed, exact", comment="NaN: no flutter below the search limit"),
         "exact_flutter_angular_frequency": _var(("mass_ratio", "cg_offset"), stack(mass_out, "exact_flutter_omega", ms), "rad s-1",
                                                 "flutter frequency, exact", comment="NaN: no flutter below the search limit"),
         "convergence_flutter_speed": _var(("terms", "cg_offset"), stack(conv_out, "speed", cs), "m s-1",
                                           "flutter speed vs terms, tip mass 10 % of the wing"),
         "convergence_flutter_angular_frequency": _var(("terms", "cg_offset"), stack(conv_out, "flutter_omega", cs), "rad s-1",
                                                       "flutter frequency vs terms, tip mass 10 % of the wing"),
         "convergence_angular_frequency": _var(("terms", "cg_offset", "mode"), stack(conv_out, "omega", cs + (3,)),
                                               "rad s-1", "natural frequency vs terms, tip mass 10 % of the wing")},
        coords={"mass_ratio": _coord("mass_ratio", ratios, "1", "tip-weight mass / wing mass"),
                "cg_offset": _coord("cg_offset", eps, "1", "tip-weight CG aft of the elastic axis / chord"),
                "terms": _coord("terms", terms, "1", "Galerkin terms per field"),
                "mode": _coord("mode", [1, 2, 3], "1", "mode number")})
    ds.attrs.update(_certification(mass_out, DEFAULT_TOLERANCE))
    return finalize(ds, "Goland wing with tip weights: Galerkin vs exact",
                    {"wing": "Goland", "tip_radius_of_gyration_chords": TIP_GYRATION, "density": 1.225})


#: interior-store validation: a coupled beam (Goland's with K = 0.3 sqrt(EI GJ)) and the shear-deformable
#: plate-beam (l = 3 m, c = 1 m, t = 3 cm, fibres at 30 deg), one store of 30 % of the wing mass
INTERIOR_SECTIONS = ("beam, K = 0.3 sqrt(EI GJ)", "plate-beam, 30 deg, R = 81")


def _interior_wing(section, position):
    from .materials import GRAPHITE_EPOXY, Ply
    from .section import LaminateSection
    if section == INTERIOR_SECTIONS[0]:
        wing = goland_wing(coupling_stiffness=0.3 * np.sqrt(GOLAND["bending_stiffness"] * GOLAND["torsional_stiffness"]))
        store = Store(position, 0.3 * wing.mass, 0.1, 0.2 * wing.chord)
    else:
        wing = Wing(3.0, 1.0, LaminateSection((Ply(GRAPHITE_EPOXY, 30.0, 0.03),)), warping="restrained")
        store = Store(position, 0.3 * wing.mass, -0.4, 0.25 * wing.chord)
    return wing.with_(stores=(store,))


def _interior_point(args):
    section, position = args
    wing = _interior_wing(section, position)
    limit = 500.0 if section == INTERIOR_SECTIONS[0] else 1000.0
    out = _with_exact(wing, certified_analysis(wing, Flow(), limit, ("frequencies", "flutter"), 4, pk_check=False,
                                               warn=False))
    paper, _, _ = analysis(wing, Flow(), Discretization(6, elements="single"), limit, ("frequencies", "flutter"), 4)
    return {**out, "paper_omega": 2 * np.pi * paper["natural_frequencies_hz"],
            "paper_speed": paper["flutter_speed_m_s"] or np.nan}


def interior_stores(fast=False, jobs=None):
    """Stores inside the span: certified Galerkin (elements) and the paper's single polynomial against the exact solution."""
    positions = np.array([0.25, 0.75] if fast else [0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9])
    grid = [(sec, x) for sec in INTERIOR_SECTIONS for x in positions]
    out = parallel_map(_interior_point, grid, jobs, "interior stores")
    shape = (len(INTERIOR_SECTIONS), positions.size)
    dims, dm = ("section", "position"), ("section", "position", "mode")
    ds = xr.Dataset(
        {"angular_frequency": _var(dm, _collect(out, "omega", shape + (4,)), "rad s-1",
                                   "natural circular frequency, Galerkin (elements, certified)"),
         "exact_angular_frequency": _var(dm, _collect(out, "exact_omega", shape + (4,)), "rad s-1",
                                         "natural circular frequency, exact"),
         "paper_method_angular_frequency": _var(dm, _collect(out, "paper_omega", shape + (4,)), "rad s-1",
                                                "natural circular frequency, single polynomial, 6 terms"),
         "flutter_speed": _var(dims, _collect(out, "speed", shape), "m s-1", "flutter speed, Galerkin (certified)", comment="NaN: no flutter below the search limit"),
         "exact_flutter_speed": _var(dims, _collect(out, "exact_speed", shape), "m s-1", "flutter speed, exact", comment="NaN: no flutter below the search limit"),
         "paper_method_flutter_speed": _var(dims, _collect(out, "paper_speed", shape), "m s-1",
                                            "flutter speed, single polynomial, 6 terms", comment="NaN: no flutter below the search limit"),
         "flutter_angular_frequency": _var(dims, _collect(out, "flutter_omega", shape), "rad s-1",
                                           "flutter frequency, Galerkin (certified)", comment="NaN: no flutter below the search limit"),
         "exact_flutter_angular_frequency": _var(dims, _collect(out, "exact_flutter_omega", shape), "rad s-1",
                                                 "flutter frequency, exact", comment="NaN: no flutter below the search limit"),
         "terms": _var(dims, _collect(out, "terms", shape, np.int16), "1", "terms per field per element used")},
        coords={"section": _coord("section", list(INTERIOR_SECTIONS), "1", "wing section"),
                "position": _coord("position", positions, "1", "store station eta = x2 / l"),
                "mode": _coord("mode", [1, 2, 3, 4], "1", "mode number")})
    ds.attrs.update(_certification(out, DEFAULT_TOLERANCE))
    return finalize(ds, "Stores inside the span: Galerkin against the exact solution",
                    {"store_mass_ratio": 0.3, "density": 1.225, "sections": list(INTERIOR_SECTIONS)})


STUDIES = {
    "goland_vg": goland_vg,
    "goland_convergence": goland_convergence,
    "tip_weight": tip_weight,
    "interior_stores": interior_stores,
    "fig02_divergence": fig02_divergence,
    "fig03_warping": fig03_warping,
    "fig04_05_store_frequencies": fig04_05_store_frequencies,
    "fig06_07_clean_flutter": fig06_07_clean_flutter,
    "fig08_09_store_flutter": fig08_09_store_flutter,
    "fig10_hump": fig10_hump,
    "fig11_12_store_flutter": fig11_12_store_flutter,
}


def _check_terms(args):
    from .galerkin import field_bases
    case, n, basis, shear = args
    wing = case.wing(30.0, 0.0, "clean", shear=shear)
    disc = Discretization(int(n), basis, "single")
    gram = max(b.gram_condition() for b in field_bases(wing, disc).values())
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            model = GalerkinModel(wing, disc)
            omega = modes(model)[0][:3]
            r = FlutterSystem(wing, case.flow, disc).flutter(case.max_speed, pk_check=False)
        except ValueError:  # the basis is numerically singular (monomials at high order): recorded as NaN
            return gram, np.nan, np.full(3, np.nan), np.nan, np.nan
    return gram, np.linalg.cond(model.K), omega, r.speed or np.nan, r.angular_frequency or np.nan


def _check_apparent_mass(args):
    case, phi, sweep, variant = args
    flow = Flow(density=case.air_density, swept_apparent_mass=variant)
    r = certified_analysis(case.wing(phi, sweep), flow, case.max_speed, ("flutter",), pk_check=False, warn=False)
    v = r.values
    return {"speed": v["flutter_speed_m_s"] or np.nan,
            "angular_frequency": 2 * np.pi * v["flutter_frequency_hz"] if v["flutter_frequency_hz"] else np.nan,
            "error": _error(r, *FLUTTER_KEYS), "terms": r.discretization.terms, "converged": r.converged}


#: the store case of the convergence study: paper wing, phi = 20 deg, straight, both stores (mid-span store)
STORE_CHECK = {"phi": 20.0, "sweep": 0.0, "configuration": "wing and tip stores"}


def _store_convergence(args):
    case, elements, n = args
    wing = case.wing(STORE_CHECK["phi"], STORE_CHECK["sweep"], STORE_CHECK["configuration"])
    out, unknowns, _ = analysis(wing, case.flow, Discretization(int(n), elements=elements), case.max_speed,
                             ("frequencies", "flutter"), 3)
    return {"omega": 2 * np.pi * out["natural_frequencies_hz"], "speed": out["flutter_speed_m_s"] or np.nan,
            "unknowns": unknowns}


def numerical_checks(fast=False, jobs=None, case=None):
    """Convergence and conditioning in the number of terms, and the swept apparent-mass variants."""
    from .aerodynamics import theodorsen
    case = case or load_paper_case()
    terms = np.arange(2, 17, 2 if fast else 1)
    bases = ["legendre", "monomial"]
    grid = [(case, n, b, s) for n in terms for b in bases for s in (True, False)]
    out = parallel_map(_check_terms, grid, jobs, "checks")
    shape = (terms.size, 2, 2)
    gram = np.array([o[0] for o in out]).reshape(shape)
    cond = np.array([o[1] for o in out]).reshape(shape)
    omega = np.array([o[2] for o in out]).reshape(shape + (3,))
    vf = np.array([o[3] for o in out]).reshape(shape)
    wf = np.array([o[4] for o in out]).reshape(shape)
    phis = np.arange(-60.0, 61.0, 30.0 if fast else 15.0)
    sweeps = np.array([0.0, 30.0, 45.0])
    variants = ["downwash", "substitution"]
    am_out = parallel_map(_check_apparent_mass, [(case, p, s, v) for p in phis for s in sweeps for v in variants],
                          jobs, "apparent mass")
    am = np.stack([_collect(am_out, k, (phis.size, sweeps.size, 2)) for k in ("speed", "angular_frequency")], -1)
    layouts = ["single", "stores"]
    store_terms = np.arange(2, 31, 4 if fast else 2)
    sc = parallel_map(_store_convergence, [(case, e, n) for e in layouts for n in store_terms] + [(case, "stores", 30)],
                      jobs, "store convergence")
    reference = sc.pop()
    sc_shape = (2, store_terms.size)
    sc_omega = _collect(sc, "omega", sc_shape + (3,))
    sc_speed = _collect(sc, "speed", sc_shape)
    k = np.geomspace(1e-3, 10.0, 41 if fast else 161)
    Ce, Cr = theodorsen(k), theodorsen(k, "rational")
    b, wh = case.semichord, case.omega_h
    nan_note = "NaN: no flutter below the search limit"
    ds = xr.Dataset(
        {"basis_condition": _var(("terms", "basis", "theory"), gram, "1",
                                 "condition number of the basis Gram matrix (largest over the fields)"),
         "stiffness_condition": _var(("terms", "basis", "theory"), cond, "1", "condition number of K",
                                     comment="NaN where the basis is refused as numerically singular"),
         "angular_frequency": _var(("terms", "basis", "theory", "mode"), omega, "rad s-1",
                                   "natural circular frequency, paper wing phi = 30 deg",
                                   comment="NaN where the basis is refused as numerically singular"),
         "flutter_speed_parameter": _var(("terms", "basis", "theory"), vf / (b * wh), "1",
                                         "lambda_F, paper wing phi = 30 deg, straight",
                                         comment=nan_note + ", or the basis refused as numerically singular"),
         "flutter_frequency_parameter": _var(("terms", "basis", "theory"), wf / wh, "1", "Omega_F",
                                             comment=nan_note + ", or the basis refused as numerically singular"),
         "apparent_mass_flutter_speed_parameter": _var(("ply_angle", "sweep", "variant"), am[..., 0] / (b * wh), "1",
                                                       "lambda_F with each swept apparent-mass variant", comment=nan_note),
         "apparent_mass_flutter_frequency_parameter": _var(("ply_angle", "sweep", "variant"), am[..., 1] / wh, "1",
                                                           "Omega_F with each swept apparent-mass variant",
                                                           comment=nan_note),
         "store_case_unknowns": _var(("elements", "store_terms"), _collect(sc, "unknowns", sc_shape), "1",
                                     "Galerkin unknowns (before condensation)"),
         "store_case_angular_frequency": _var(("elements", "store_terms", "mode"), sc_omega, "rad s-1",
                                              "natural circular frequency, paper wing with both stores"),
         "store_case_flutter_speed": _var(("elements", "store_terms"), sc_speed, "m s-1",
                                          "flutter speed, paper wing with both stores"),
         "store_case_reference_angular_frequency": _var(("mode",), reference["omega"], "rad s-1",
                                                        "natural circular frequency, elements at 30 terms"),
         "store_case_reference_flutter_speed": _var((), reference["speed"], "m s-1",
                                                    "flutter speed, elements at 30 terms"),
         "theodorsen_exact_real": _var(("k",), Ce.real, "1", "F(k), exact"),
         "theodorsen_exact_imag": _var(("k",), Ce.imag, "1", "G(k), exact"),
         "theodorsen_rational_real": _var(("k",), Cr.real, "1", "F(k), Eq. (18)"),
         "theodorsen_rational_imag": _var(("k",), Cr.imag, "1", "G(k), Eq. (18)")},
        coords={"terms": _coord("terms", terms, "1", "Galerkin terms per field"),
                "basis": _coord("basis", bases, "1", "polynomial basis"),
                "theory": _coord("theory", list(THEORIES), "1", "transverse shear model"),
                "mode": _coord("mode", [1, 2, 3], "1", "mode number"),
                "ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                "sweep": _coord("sweep", sweeps, "degree", "sweep angle Lambda"),
                "variant": _coord("variant", variants, "1", "swept apparent-mass model (M_theta theta')"),
                "elements": _coord("elements", layouts, "1", "trial functions: the paper's single polynomial, "
                                   "or elements split at the store stations"),
                "store_terms": _coord("store_terms", store_terms, "1", "polynomial terms per field (per element)"),
                "k": _coord("k", k, "1", "reduced frequency")})
    ds.attrs["store_case"] = json.dumps(STORE_CHECK)
    return finalize(ds, "Numerical checks", _paper_parameters(case))


STUDIES["numerical_checks"] = numerical_checks


#: One-at-a-time changes to the assumed paper wing (data/cases/paper-wing.toml).
SENSITIVITY = {
    "baseline": {},
    "thickness 0.02 m": {"thickness": 0.02},
    "thickness 0.04 m": {"thickness": 0.04},
    "semispan 2.5 m (AR 5)": {"semispan": 2.5},
    "semispan 4 m (AR 8)": {"semispan": 4.0},
    "air density 0.6 kg/m3": {"air_density": 0.6},
    "K_p 0.1 c": {"store_radius_of_gyration": 0.1},
    "K_p 0.4 c": {"store_radius_of_gyration": 0.4},
    "ply angle counter-clockwise": {"ply_angle_sense": "counter-clockwise"},
}
CONDITIONS = (("clean, R = 81", 0.0, "clean", True), ("clean, Kirchhoff", 0.0, "clean", False),
              ("tip store, straight", 0.0, "tip store", True), ("tip store, 45 deg", 45.0, "tip store", True))


def _sensitivity_point(args):
    case, phi, sweep, configuration, shear = args
    return _flutter((case, phi, sweep, configuration, shear))


def sensitivity(fast=False, jobs=None):
    """The paper's landmarks under one-at-a-time changes of the assumed geometry and flow."""
    from dataclasses import replace
    base = load_paper_case()
    phis = ply_angles(fast, 5.0, 15.0, 0.0, 90.0)
    variants = list(SENSITIVITY)
    cases = [replace(base, **SENSITIVITY[v]) for v in variants]
    grid = [(c, p, s, conf, sh) for c in cases for p in phis for (_, s, conf, sh) in CONDITIONS]
    out = parallel_map(_sensitivity_point, grid, jobs, "sensitivity")
    shape = (len(variants), phis.size, len(CONDITIONS))
    scale = np.array([c.semichord * c.omega_h for c in cases])[:, None, None]
    dims = ("variant", "ply_angle", "condition")
    ds = xr.Dataset(
        {"flutter_speed_parameter": _var(dims, _collect(out, "speed", shape) / scale, "1",
                                         "lambda_F = V_F / (b omega_h)", comment="NaN: no flutter below the search limit",
                                         discretization_error=max(o["error"] for o in out)),
         "flutter_mode": _var(dims, _collect(out, "mode", shape, np.int16), "1", "critical branch (0: none)"),
         "omega_h": _var(("variant",), [c.omega_h for c in cases], "rad s-1", "omega_h of each variant")},
        coords={"variant": _coord("variant", variants, "1", "change to the assumed paper wing"),
                "ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                "condition": _coord("condition", [c[0] for c in CONDITIONS], "1", "stores, sweep and theory")})
    ds.attrs.update(_certification(out, base.tolerance))
    return finalize(ds, "Sensitivity of the paper's landmarks to the assumed wing",
                    {"baseline": asdict(base), "variants": SENSITIVITY})


STUDIES["sensitivity"] = sensitivity
