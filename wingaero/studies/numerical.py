"""Numerical checks: convergence and conditioning in the number of terms, the store case's layouts,
the swept apparent-mass variants and the rational Theodorsen function."""
import json
import warnings

import numpy as np
import xarray as xr

from ..aerodynamics import Flow, theodorsen
from ..convergence import analysis, certified_analysis
from ..datasets import finalize
from ..flutter import FlutterSystem
from ..galerkin import Discretization, GalerkinModel, field_bases
from ..paper import load_paper_case
from ..results import FLUTTER_ERRORS
from ..schema import collect
from ..vibration import modes
from .common import THEORIES, _coord, _paper_parameters, _var, engine_map

def _check_terms(args):
    case, n, basis, shear = args
    wing = case.wing(30.0, 0.0, "clean", shear=shear)
    disc = Discretization(int(n), basis, "single")
    gram = max(b.gram_condition for b in field_bases(wing, disc).values())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            model = GalerkinModel(wing, disc)
            omega = modes(model)[0][:3]
            r = FlutterSystem(wing, case.flow, disc).flutter(case.max_speed, pk_check=False)
        except ValueError:  # the basis is numerically singular (monomials at high order): recorded as NaN
            return {"gram": gram, "cond": np.nan, "omega": np.full(3, np.nan), "speed": np.nan,
                    "angular_frequency": np.nan}
    return {"gram": gram, "cond": np.linalg.cond(model.K), "omega": omega, "speed": r.speed or np.nan,
            "angular_frequency": r.angular_frequency or np.nan}


def _check_apparent_mass(args):
    case, phi, sweep, variant = args
    flow = Flow(density=case.air_density, swept_apparent_mass=variant)
    r = certified_analysis(case.wing(phi, sweep), flow, case.max_speed, ("flutter",), pk_check=False, warn=False)
    f = r.flutter
    return {"speed": f.speed or np.nan, "angular_frequency": 2 * np.pi * f.frequency if f.frequency else np.nan,
            "error": r.error.largest(*FLUTTER_ERRORS), "terms": r.discretization.terms, "converged": r.converged}


#: the store case of the convergence study: paper wing, phi = 20 deg, straight, both stores (mid-span store)
STORE_CHECK = {"phi": 20.0, "sweep": 0.0, "configuration": "wing and tip stores"}


def _store_convergence(args):
    case, elements, n = args
    wing = case.wing(STORE_CHECK["phi"], STORE_CHECK["sweep"], STORE_CHECK["configuration"])
    level = analysis(wing, case.flow, Discretization(int(n), elements=elements), case.max_speed,
                     ("frequencies", "flutter"), 3)
    return {"omega": 2 * np.pi * level.natural_frequencies, "speed": level.flutter.speed or np.nan,
            "unknowns": level.unknowns}


def numerical_checks(fast=False, engine=None, case=None):
    """The dataset ``numerical_checks``: convergence and conditioning in the number of terms.

    Also the store case's element layouts and the two readings of the swept apparent mass.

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
        The finalized CF-1.11 dataset (frequencies, flutter speed and the Gram condition number over ``terms`` and ``basis``, and the swept apparent-mass variants).
    """
    case = case or load_paper_case()
    terms = np.arange(2, 17, 2 if fast else 1)
    bases = ["legendre", "monomial"]
    grid = [(case, n, b, s) for n in terms for b in bases for s in (True, False)]
    out = engine_map(engine, _check_terms, grid, "checks")
    shape = (terms.size, 2, 2)
    gram, cond = collect(out, "gram", shape), collect(out, "cond", shape)
    omega = collect(out, "omega", shape + (3,))
    vf, wf = collect(out, "speed", shape), collect(out, "angular_frequency", shape)
    phis = np.arange(-60.0, 61.0, 30.0 if fast else 15.0)
    sweeps = np.array([0.0, 30.0, 45.0])
    variants = ["downwash", "substitution"]
    am_out = engine_map(engine, _check_apparent_mass, [(case, p, s, v) for p in phis for s in sweeps for v in variants], "apparent mass")
    am = np.stack([collect(am_out, k, (phis.size, sweeps.size, 2)) for k in ("speed", "angular_frequency")], -1)
    layouts = ["single", "stores"]
    store_terms = np.arange(2, 31, 4 if fast else 2)
    sc = engine_map(engine, _store_convergence, [(case, e, n) for e in layouts for n in store_terms] + [(case, "stores", 30)], "store convergence")
    reference = sc.pop()
    sc_shape = (2, store_terms.size)
    sc_omega = collect(sc, "omega", sc_shape + (3,))
    sc_speed = collect(sc, "speed", sc_shape)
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
         "store_case_unknowns": _var(("elements", "store_terms"), collect(sc, "unknowns", sc_shape), "1",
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
    return finalize(ds, "Numerical checks", _paper_parameters(case),
                    "Convergence and conditioning of the paper wing's Galerkin solution against the number of terms "
                    "(Legendre and monomial bases), the store case's two layouts, the swept apparent-mass variants "
                    "and the rational Theodorsen function against the exact one.")
