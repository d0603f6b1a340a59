"""The paper's Figs. 2-12 as datasets, and the sensitivity of their landmarks to the assumed wing."""
from dataclasses import asdict, dataclass, replace

import numpy as np
import xarray as xr

from ..convergence import certified_pk_sweep
from ..datasets import finalize
from ..galerkin import Discretization, GalerkinModel
from ..paper import CONFIGURATIONS, load_paper_case
from ..schema import collect
from ..static import divergence_mode, strain_energy_density
from .calibration import FORMER, UNKNOWNS, paper_case
from .common import (THEORIES, _certification, _coord, _divergence, _flutter, _flutter_variables,
                     _frequencies, _paper_parameters, _var, along_ply_angle, continued_map, engine_map, ply_angles)

def fig02_divergence(fast=False, engine=None, case=None):
    """The dataset ``fig02_divergence``: the paper's Fig. 2, normalised divergence pressure against ply angle.

    Swept back, straight and swept forward. A root above the search limit (``case.max_speed``) is
    reported as none, like flutter.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates, so that a fast run can be
        checked against the committed file.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.
    case : wingaero.paper.PaperCase, optional
        The paper wing; ``paper-wing.toml``'s by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset (``normalized_divergence_pressure`` [-] over ``sweep`` [deg], ``theory`` and ``ply_angle`` [deg]).

    References
    ----------
    Gern and Librescu (2000), Fig. 2.
    """
    case = case or load_paper_case()
    phis = ply_angles(fast)
    sweeps = np.array([-30.0, -15.0, 0.0, 15.0, 30.0])
    grid = [(case, p, s, sh) for p in phis for s in sweeps for sh in (True, False)]
    out = continued_map(engine, _divergence, grid, "Fig. 2", along_ply_angle)
    q = collect(out, "pressure", (phis.size, sweeps.size, 2))
    q_ref = _divergence((case, 0.0, 0.0, True))[0]["pressure"]
    dims = ("ply_angle", "sweep", "theory")
    speed = np.sqrt(2 * q / case.air_density) / np.cos(np.radians(sweeps))[None, :, None]
    cert = {"comment": "NaN where has_divergence = 0", "discretization_error": max(o["error"] for o in out)}
    ds = xr.Dataset(
        {"divergence_pressure": _var(dims, q, "Pa", "normal dynamic pressure at divergence (q_n)_D", **cert),
         "normalized_divergence_pressure": _var(dims, q / q_ref, "1", "(q_n)_D / (q_n)_D at Lambda = phi = 0 (shear)",
                                                **cert),
         "divergence_speed": _var(dims, speed, "m s-1", "free-stream divergence speed", **cert),
         "has_divergence": _var(dims, np.isfinite(q).astype(np.int8), "1",
                                "1 where a real positive root exists below the search limit",
                                flag_values=np.int8([0, 1]),
                                flag_meanings="no_divergence_below_limit divergence_below_limit")},
        coords={"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                "sweep": _coord("sweep", sweeps, "degree", "sweep angle Lambda, positive swept back"),
                "theory": _coord("theory", list(THEORIES), "1", "transverse shear model")})
    ds.attrs.update(_certification(out, case.tolerance))
    return finalize(ds, "Fig. 2: divergence vs ply angle", _paper_parameters(case, reference_pressure_pa=q_ref),
                    "Divergence of the paper wing (strip theory, Eqs. 12-14) for swept and straight wings.")


def _frequency_dataset(case, grid, shape, dims, coords, title, summary, engine):
    out = continued_map(engine, _frequencies, grid, title, along_ply_angle)
    w = collect(out, "omega", shape + (3,))
    cert = {"discretization_error": max(o["error"] for o in out)}
    ds = xr.Dataset(
        {"angular_frequency": _var(dims, w, "rad s-1", "natural circular frequency", **cert),
         "frequency_parameter": _var(dims, w / case.omega_h, "1", "omega / omega_h", **cert)},
        coords={**coords, "mode": _coord("mode", [1, 2, 3], "1", "mode number, by frequency")})
    ds.attrs.update(_certification(out, case.tolerance))
    return finalize(ds, title, _paper_parameters(case), summary)


def fig03_warping(fast=False, engine=None, case=None):
    """The dataset ``fig03_warping``: the paper's Fig. 3, the three lowest frequencies with free and restrained warping.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates, so that a fast run can be
        checked against the committed file.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.
    case : wingaero.paper.PaperCase, optional
        The paper wing; ``paper-wing.toml``'s by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset (``frequency_parameter`` ω / ω_h [-] over ``warping``, ``mode`` and ``ply_angle`` [deg]).

    References
    ----------
    Gern and Librescu (2000), Fig. 3.
    """
    case = case or load_paper_case()
    phis = ply_angles(fast)
    warpings = ["free", "restrained"]
    grid = [(case, p, 0.0, "clean", w, 3) for p in phis for w in warpings]
    coords = {"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
              "warping": _coord("warping", warpings, "1", "root warping condition")}
    return _frequency_dataset(case, grid, (phis.size, 2), ("ply_angle", "warping", "mode"), coords,
                              "Fig. 3: warping restraint and frequencies",
                              "The three lowest natural frequencies of the clean straight paper wing against ply angle, "
                              "with the root's warping free and restrained.", engine)


def fig04_05_store_frequencies(fast=False, engine=None, case=None):
    """The dataset ``fig04_05_store_frequencies``: the paper's Figs. 4–5, frequencies with each store combination.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates, so that a fast run can be
        checked against the committed file.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.
    case : wingaero.paper.PaperCase, optional
        The paper wing; ``paper-wing.toml``'s by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset (``frequency_parameter`` [-] of the three lowest modes over ``configuration``, ``sweep`` 0 and 45° and ``ply_angle``).

    References
    ----------
    Gern and Librescu (2000), Figs. 4 and 5.
    """
    case = case or load_paper_case()
    phis = ply_angles(fast)
    sweeps = np.array([0.0, 45.0])
    grid = [(case, p, s, c, "restrained", 3) for p in phis for s in sweeps for c in CONFIGURATIONS]
    coords = {"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
              "sweep": _coord("sweep", sweeps, "degree", "sweep angle Lambda"),
              "configuration": _coord("configuration", list(CONFIGURATIONS), "1", "external stores")}
    return _frequency_dataset(case, grid, (phis.size, 2, len(CONFIGURATIONS)),
                              ("ply_angle", "sweep", "configuration", "mode"), coords,
                              "Figs. 4-5: stores and frequencies",
                              "The three lowest natural frequencies of the paper wing against ply angle for each store "
                              "combination of Table 1, straight and 45 deg swept back.", engine)


def _flutter_sweep(case, phis, sweeps, configurations, theories, engine, desc):
    grid = [(case, p, s, c, t == THEORIES[0]) for p in phis for s in sweeps for c in configurations for t in theories]
    return continued_map(engine, _flutter, grid, desc, along_ply_angle)


def fig06_07_clean_flutter(fast=False, engine=None, case=None):
    """The dataset ``fig06_07_clean_flutter``: the paper's Figs. 6–7, clean-wing flutter against ply angle.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates, so that a fast run can be
        checked against the committed file.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.
    case : wingaero.paper.PaperCase, optional
        The paper wing; ``paper-wing.toml``'s by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset (``flutter_speed_parameter`` λ_F and ``flutter_frequency_parameter`` Ω_F [-] over ``sweep`` and ``ply_angle``, both theories).

    References
    ----------
    Gern and Librescu (2000), Figs. 6 and 7.
    """
    case = case or load_paper_case()
    phis = ply_angles(fast)
    sweeps = np.array([0.0, 15.0, 30.0, 45.0])
    res = _flutter_sweep(case, phis, sweeps, ["clean"], THEORIES, engine, "Figs. 6-7")
    dims = ("ply_angle", "sweep", "theory")
    ds = xr.Dataset(_flutter_variables(res, dims, (phis.size, sweeps.size, 2), case),
                    coords={"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                            "sweep": _coord("sweep", sweeps, "degree", "sweep angle Lambda, positive swept back"),
                            "theory": _coord("theory", list(THEORIES), "1", "transverse shear model")})
    ds.attrs.update(_certification(res, case.tolerance))
    return finalize(ds, "Figs. 6-7: clean-wing flutter", _paper_parameters(case, max_speed_m_s=case.max_speed),
                    "Flutter speed, frequency and critical branch of the clean paper wing against ply angle for four "
                    "sweep angles, with transverse shear and in the Kirchhoff limit (k-method, p-k as a check).")


def _store_flutter(fast, engine, case, sweep, title, summary):
    case = case or load_paper_case()
    phis = ply_angles(fast)
    res = _flutter_sweep(case, phis, [sweep], CONFIGURATIONS, THEORIES[:1], engine, title)
    dims = ("ply_angle", "configuration")
    ds = xr.Dataset(_flutter_variables(res, dims, (phis.size, len(CONFIGURATIONS)), case),
                    coords={"ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                            "configuration": _coord("configuration", list(CONFIGURATIONS), "1", "external stores")})
    ds.attrs["sweep_deg"] = sweep
    ds.attrs.update(_certification(res, case.tolerance))
    return finalize(ds, title, _paper_parameters(case, max_speed_m_s=case.max_speed, sweep_deg=sweep), summary)


def fig08_09_store_flutter(fast=False, engine=None, case=None):
    """The dataset ``fig08_09_store_flutter``: the paper's Figs. 8–9, flutter of the straight wing with each store combination.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates, so that a fast run can be
        checked against the committed file.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.
    case : wingaero.paper.PaperCase, optional
        The paper wing; ``paper-wing.toml``'s by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset (λ_F, Ω_F [-] and the critical branch over ``configuration`` and ``ply_angle``).

    References
    ----------
    Gern and Librescu (2000), Figs. 8 and 9.
    """
    return _store_flutter(fast, engine, case, 0.0, "Figs. 8-9: store flutter, straight wing",
                          "Flutter speed, frequency and critical branch of the straight paper wing against ply angle "
                          "for each store combination of Table 1.")


def fig11_12_store_flutter(fast=False, engine=None, case=None):
    """The dataset ``fig11_12_store_flutter``: the paper's Figs. 11–12, flutter of the 45° swept-back wing with each store combination.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates, so that a fast run can be
        checked against the committed file.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.
    case : wingaero.paper.PaperCase, optional
        The paper wing; ``paper-wing.toml``'s by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset (λ_F, Ω_F [-] and the critical branch over ``configuration`` and ``ply_angle``).

    References
    ----------
    Gern and Librescu (2000), Figs. 11 and 12.
    """
    return _store_flutter(fast, engine, case, 45.0, "Figs. 11-12: store flutter, 45 deg swept back",
                          "Flutter speed, frequency and critical branch of the 45 deg swept-back paper wing against "
                          "ply angle for each store combination of Table 1.")


def _damping_curves(args):
    case, phi, configuration, speeds = args
    roots = certified_pk_sweep(case.wing(phi, 0.0, configuration), case.flow, speeds, case.tolerance)
    system, p = roots.system, roots.roots
    # the error is relative to the wing's own lowest frequency; the dataset's unit is omega_h
    error = roots.error * system.omega_vacuum[0] / case.omega_h
    return {"re": p.real, "im": p.imag, "error": error, "terms": system.model.discretization.terms,
            "converged": error <= case.tolerance}


def fig10_hump(fast=False, engine=None, case=None):
    """The dataset ``fig10_hump``: the paper's Fig. 10, damping of the lowest branches near the flutter-boundary jump.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates, so that a fast run can be
        checked against the committed file.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.
    case : wingaero.paper.PaperCase, optional
        The paper wing; ``paper-wing.toml``'s by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset (``delta`` = Re(p) / ω_h [-] over ``speed_parameter`` λ, ``ply_angle``, ``configuration`` and ``mode``).

    References
    ----------
    Gern and Librescu (2000), Fig. 10.
    """
    case = case or load_paper_case()
    phis = ply_angles(fast, 1.0, 5.0, 0.0, 20.0)
    lam = np.arange(0.5, 80.0 + 1e-9, 2.0 if fast else 0.5)
    speeds = lam * case.semichord * case.omega_h
    configurations = ["clean", "tip store"]
    grid = [(case, p, c, speeds) for p in phis for c in configurations]
    out = engine_map(engine, _damping_curves, grid, "Fig. 10")
    shape = (phis.size, 2, lam.size, 4)
    re, im = collect(out, "re", shape), collect(out, "im", shape)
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
    return finalize(ds, "Fig. 10: damping near the flutter-boundary jump", _paper_parameters(case),
                    "Damping and frequency of the four lowest branches (p-k) against the speed parameter, clean and "
                    "with the tip store, for ply angles 0-20 deg: the hump mode behind the jump of the flutter "
                    "boundary.")




def sensitivity_variants(base):
    """One-at-a-time changes to the paper wing ``base`` (paper-wing.toml): label -> overrides of its fields.

    Thickness moves by a third either way, the aspect ratio by -1 and +1.5, the air density halves, the stores'
    radius of gyration takes the calibration grid's other values, each two-valued unknown
    flips, and the wing assumed before the calibration is one more variant.
    """
    t_lo, t_hi = round(base.thickness * 2 / 3, 4), round(base.thickness * 4 / 3, 4)
    s_lo, s_hi = base.semispan - 0.5 * base.chord, base.semispan + 0.75 * base.chord
    sense = "counter-clockwise" if base.ply_angle_sense == "clockwise" else "clockwise"
    reading = "ahead" if base.store_offset_reading == "aft" else "aft"
    warping = "free" if base.warping == "restrained" else "restrained"
    variants = {"baseline": {},
                f"thickness {t_lo:g} m": {"thickness": t_lo}, f"thickness {t_hi:g} m": {"thickness": t_hi},
                f"semispan {s_lo:g} m (AR {2 * s_lo / base.chord:.3g})": {"semispan": s_lo},
                f"semispan {s_hi:g} m (AR {2 * s_hi / base.chord:.3g})": {"semispan": s_hi},
                f"air density {base.air_density / 2:g} kg/m3": {"air_density": base.air_density / 2}}
    for k in UNKNOWNS["store_radius_of_gyration"].grid:
        if k != base.store_radius_of_gyration:
            variants[f"K_p {k:g} c"] = {"store_radius_of_gyration": k}
    variants.update({f"ply angle {sense}": {"ply_angle_sense": sense},
                     f"store offset read {reading}": {"store_offset_reading": reading},
                     f"root warping {warping}": {"warping": warping}})
    former = asdict(paper_case(FORMER, base))
    changed = {k: v for k, v in former.items() if v != getattr(base, k)}
    if changed:
        variants["former assumption (AR 6, t/c 3 %, K_p 0.25 c)"] = changed
    return variants


CONDITIONS = (("clean, R = 81", 0.0, "clean", True), ("clean, Kirchhoff", 0.0, "clean", False),
              ("tip store, straight", 0.0, "tip store", True), ("tip store, 45 deg", 45.0, "tip store", True))


def sensitivity(fast=False, engine=None):
    """The dataset ``sensitivity``: the paper's figures under one-at-a-time changes of the assumed wing and flow.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates, so that a fast run can be
        checked against the committed file.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset (``flutter_speed_parameter`` [-], ``flutter_mode`` and ``omega_h`` [rad/s] over ``variant`` (:func:`sensitivity_variants`), ``condition`` and ``ply_angle`` [deg]).
    """
    base = load_paper_case()
    phis = ply_angles(fast, 5.0, 15.0, 0.0, 90.0)
    changes = sensitivity_variants(base)
    variants = list(changes)
    cases = [replace(base, **changes[v]) for v in variants]
    grid = [(c, p, s, conf, sh) for c in cases for p in phis for (_, s, conf, sh) in CONDITIONS]
    out = continued_map(engine, _flutter, grid, "sensitivity", along_ply_angle)
    shape = (len(variants), phis.size, len(CONDITIONS))
    scale = np.array([c.semichord * c.omega_h for c in cases])[:, None, None]
    dims = ("variant", "ply_angle", "condition")
    ds = xr.Dataset(
        {"flutter_speed_parameter": _var(dims, collect(out, "speed", shape) / scale, "1",
                                         "lambda_F = V_F / (b omega_h)", comment="NaN: no flutter below the search limit",
                                         discretization_error=max(o["error"] for o in out)),
         "flutter_mode": _var(dims, collect(out, "mode", shape, np.int16), "1", "critical branch (0: none)"),
         "omega_h": _var(("variant",), [c.omega_h for c in cases], "rad s-1", "omega_h of each variant")},
        coords={"variant": _coord("variant", variants, "1", "change to the assumed paper wing"),
                "ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                "condition": _coord("condition", [c[0] for c in CONDITIONS], "1", "stores, sweep and theory")})
    ds.attrs.update(_certification(out, base.tolerance))
    return finalize(ds, "Sensitivity of the paper's landmarks to the assumed wing",
                    {"baseline": asdict(base), "variants": changes},
                    "Flutter speed parameter and critical branch at four conditions against ply angle, under one-at-a-time changes of the assumed geometry, flow and ply-angle sense of the paper wing.")


@dataclass(frozen=True)
class DivergenceRoot:
    """The shear-deformable straight wing's divergence root on one discretization (:func:`divergence_root_study`).

    ``dynamic_pressure`` q_n [Pa] and ``speed`` V [m/s] of the root (None: no real positive root);
    ``root_layer_share``: fraction of its strain energy within ``ROOT_LAYER`` of the span from the root;
    ``shear_share``: fraction of it in transverse shear.
    """

    terms: int
    dynamic_pressure: object
    speed: object
    root_layer_share: float
    shear_share: float


#: the spanwise fraction next to the root whose share of the root's strain energy says whether it is a boundary layer
ROOT_LAYER = 0.05


def divergence_root_study(case, phi=30.0, terms=(8, 12, 16, 20, 24, 32)):
    """The paper's Fig. 2 root of the straight wing at ply angle ``phi`` [deg] against the polynomial terms: where
    its strain energy sits (the root's boundary layer, transverse shear), and whether it settles. A list of
    :class:`DivergenceRoot`, one per entry of ``terms``."""
    out = []
    for n in terms:
        model = GalerkinModel(case.wing(phi), Discretization(n))
        q, shape = divergence_mode(model, case.flow)
        if q is None:
            out.append(DivergenceRoot(n, None, None, np.nan, np.nan))
            continue
        density = strain_energy_density(model, shape) * model.weights[:, None]
        u = density.sum(axis=1)
        out.append(DivergenceRoot(n, q, float(np.sqrt(2 * q / case.air_density)),
                                  float(u[model.eta < ROOT_LAYER].sum() / u.sum()),
                                  float(density[:, 3:].sum() / u.sum())))
    return out


@dataclass(frozen=True)
class SensitivityLandmarks:
    """The landmarks the paper's claims rest on, re-derived for one variant of the ``sensitivity`` dataset.

    ``phi_of_max``: ply angle [deg] of the largest clean-wing lambda_F (NaN: no flutter at any); ``max_lambda``:
    that lambda_F; ``kirchhoff_over_shear_min``: the smallest Kirchhoff / shear lambda_F where both flutter;
    ``tip_mode3``, ``swept_mode3``: ply angles [deg] at which the tip store makes branch 3 critical, straight and
    swept back 45 deg.
    """

    phi_of_max: float
    max_lambda: float
    kirchhoff_over_shear_min: float
    tip_mode3: tuple
    swept_mode3: tuple


def sensitivity_landmarks(ds, variant):
    """:class:`SensitivityLandmarks` of ``variant`` in the ``sensitivity`` dataset ``ds``."""
    s = ds.sel(variant=variant)
    clean = s.flutter_speed_parameter.sel(condition="clean, R = 81")
    kirchhoff = s.flutter_speed_parameter.sel(condition="clean, Kirchhoff")
    ok = np.isfinite(clean) & np.isfinite(kirchhoff)

    def mode3(condition):
        return tuple(float(p) for p in s.ply_angle.where(s.flutter_mode.sel(condition=condition) == 3, drop=True).values)
    return SensitivityLandmarks(float(clean.idxmax("ply_angle")) if np.isfinite(clean).any() else np.nan,
                                float(clean.max()), float((kirchhoff / clean).where(ok).min()),
                                mode3("tip store, straight"), mode3("tip store, 45 deg"))
