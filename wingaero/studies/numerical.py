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
from ..cases import assign, load_case, parse_case, read_case_data
from ..galerkin import Discretization, GalerkinModel, field_bases
from ..kmethod import k_branch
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


#: the store case of the convergence study, the paper wing, phi = 20 deg, straight, both stores (mid-span store)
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


#: the store of the plate wing in the speed benchmarks and the reduced search's check, 10 % of the wing's mass at
#: the tip, its centre of gravity 0.4 semichords ahead of the elastic axis
PLATE_TIP_STORE = {"position": 1.0, "mass_ratio": 0.1, "cg_offset": -0.4, "radius_of_gyration": 0.25}


def plate_with_tip_store(ply_angle=30.0):
    """The packaged graphite-epoxy plate wing's case data with :data:`PLATE_TIP_STORE` at ply angle [deg]."""
    data = assign(read_case_data("graphite-epoxy-plate"), "section.plies.0.angle", float(ply_angle))
    data["stores"] = [dict(PLATE_TIP_STORE)]
    return data


def _reduced_search_wings():
    paper = load_paper_case()
    wings = [(label, load_case(name)) for label, name in
             (("Goland", "goland"), ("plate", "graphite-epoxy-plate"), ("Hollowell plate", "hollowell-plate"))]
    wings = [(label, (c.wing, c.flow, c.max_speed)) for label, c in wings]
    wings += [(f"plate + tip store, {phi:g}°", (c.wing, c.flow, c.max_speed))
              for phi in (-60.0, -30.0, 0.0, 30.0, 60.0) for c in [parse_case(plate_with_tip_store(phi))]]
    wings += [(f"paper wing, {short}, {phi:g}°, Λ {sweep:g}°", (paper.wing(phi, sweep, conf), paper.flow, paper.max_speed))
              for phi, sweep, conf, short in ((30.0, 0.0, "clean", "clean"), (30.0, 30.0, "tip store", "tip store"),
                                              (-30.0, 0.0, "wing and tip stores", "both stores"))]
    return wings


#: MAC at which a full eigenvector stands for a reduced branch in :func:`reduced_search_check`
MATCHED = 0.9


def reduced_search_check(terms=8, modes=None):
    """The reduced global search's truncation estimate against the truncation's true effect, on a few wings.

    On each wing, at ``terms`` polynomial terms per field (the first level of the certification), the
    k-method grid of the reduced search (:meth:`wingaero.flutter.FlutterSystem.modal_sweep`, ``modes`` in-vacuo
    modes, its default by default) is compared point by point with the whole eigenproblem at the same k: for each
    branch, the eigenvalue of the full discretization whose shape best matches the branch's, where it matches
    by a MAC of at least :data:`MATCHED` (elsewhere the branch is not represented on the modes and the point is
    left out of the comparison, and counted).

    Returns
    -------
    xarray.Dataset
        Over ``sample`` (every grid point and branch below the search limit, ``wing`` its label): ``true_change``,
        the truncation's effect on g (uncorrected reduced g against the full one), ``estimate`` (the second-order
        estimate of it), ``remaining`` (the corrected g against the full one), ``below_flutter`` (the point's
        speed is below the full search's flutter speed) [-]. Over ``wing``: the flutter speed of the full and of the
        reduced search [m/s] (NaN: none), their branches, whether the guard accepted the reduced search, the
        modes and unknowns.
    """
    samples, rows = [], []
    for label, (wing, flow, max_speed) in _reduced_search_wings():
        system = FlutterSystem(wing, flow, Discretization(terms))
        grid = system.modal_sweep(system.k_grid(max_speed), modes)
        mu, vec = system.k_eigen(grid.k)
        mac = np.abs(np.swapaxes(vec, 1, 2).conj() @ grid.shapes) ** 2 / np.linalg.norm(grid.shapes, axis=1, keepdims=True) ** 2
        best = np.argmax(mac, axis=1)  # (point, branch)
        matched = np.take_along_axis(mac, best[:, None, :], axis=1)[:, 0] >= MATCHED
        omega, g_full = k_branch(np.take_along_axis(mu, best, axis=1))
        speed = omega * system.b / (grid.k[:, None] * system.cos)
        full = system.flutter(max_speed, pk_check=False, search="full")
        reduced = system.flutter(max_speed, pk_check=False)
        g_reduced = k_branch(grid.mu - grid.correction)[1]
        below = np.isfinite(speed) & (speed <= max_speed) & np.isfinite(grid.g)
        keep = below & matched
        limit = full.speed if full.found else max_speed
        for j, b in zip(*np.nonzero(keep)):
            samples.append((label, abs(g_reduced[j, b] - g_full[j, b]), grid.g_change[j, b], abs(grid.g[j, b] - g_full[j, b]),
                            speed[j, b] <= limit))
        rows.append((label, full.speed, reduced.speed, full.mode, reduced.mode, reduced.search == "reduced",
                     grid.modes, system.K.shape[0], int(np.sum(below & ~matched))))
    s = list(zip(*samples))
    r = list(zip(*rows))

    def number(x):
        return np.array([np.nan if v is None else v for v in x], float)
    return xr.Dataset(
        {"true_change": ("sample", np.array(s[1]), {"units": "1", "long_name": "truncation's effect on g (reduced against full)"}),
         "estimate": ("sample", np.array(s[2]), {"units": "1", "long_name": "second-order estimate of the truncation's effect on g"}),
         "remaining": ("sample", np.array(s[3]), {"units": "1", "long_name": "corrected reduced g against the full g"}),
         "below_flutter": ("sample", np.array(s[4], bool), {"long_name": "the point lies below the full search's flutter speed"}),
         "full_flutter_speed": ("wing", number(r[1]), {"units": "m s-1", "long_name": "flutter speed, full search"}),
         "reduced_flutter_speed": ("wing", number(r[2]), {"units": "m s-1", "long_name": "flutter speed, reduced search"}),
         "full_mode": ("wing", number(r[3]), {"units": "1", "long_name": "critical branch, full search"}),
         "reduced_mode": ("wing", number(r[4]), {"units": "1", "long_name": "critical branch, reduced search"}),
         "accepted": ("wing", np.array(r[5], bool), {"long_name": "the guard accepted the reduced search"}),
         "modes": ("wing", np.array(r[6]), {"units": "1", "long_name": "in-vacuo modes of the reduced search"}),
         "unknowns": ("wing", np.array(r[7]), {"units": "1", "long_name": "unknowns of the full discretization"}),
         "unmatched": ("wing", np.array(r[8]), {"units": "1", "long_name": "grid points below the search limit whose "
                                                f"branch no full eigenvector matches by MAC >= {MATCHED:g} (left out)"})},
        coords={"wing": ("wing", list(r[0])), "sample_wing": ("sample", list(s[0]))})
