"""Validation datasets: Goland's wing, Goland-Luke tip weights and interior stores against the exact solutions."""
import numpy as np
import xarray as xr

from ..aerodynamics import Flow
from ..convergence import DEFAULT_TOLERANCE, analysis, certified_analysis, certified_pk_sweep
from ..datasets import finalize
from ..exact import ExactWing
from ..flutter import FlutterSystem
from ..galerkin import Discretization, GalerkinModel
from ..materials import GRAPHITE_EPOXY, Ply
from ..schema import collect
from ..section import BeamSection, LaminateSection
from ..vibration import modes
from ..wing import Store, Wing
from .common import _certification, _coord, _var, engine_map

GOLAND = dict(bending_stiffness=9.77e6, torsional_stiffness=0.987e6, mass_per_length=35.71,
              elastic_axis=0.33, center_of_gravity=0.43, pitch_inertia=8.64)
#: Goland's semispan and chord [m] (20 ft by 6 ft)
GOLAND_GEOMETRY = dict(semispan=6.096, chord=1.8288)

def goland_wing(**section):
    """Goland's uniform cantilever wing (a beam section, no stores).

    Parameters
    ----------
    **section
        Fields of :class:`~wingaero.section.BeamSection` to replace (``coupling_stiffness``, ...).

    Returns
    -------
    wingaero.wing.Wing
        Semispan 6.096 m, chord 1.8288 m, Goland's stiffnesses and inertia.

    References
    ----------
    Goland (1945).
    """
    return Wing(**GOLAND_GEOMETRY, section=BeamSection(**{**GOLAND, **section}))


def goland_vg(fast=False, engine=None):
    """The dataset ``goland_vg``: V–g and V–f of Goland's wing (p-k, six branches, certified), 5 to 200 m/s.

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
        The finalized CF-1.11 dataset (``damping`` [-] and ``frequency`` [Hz] over ``speed`` [m/s] and ``mode``).

    References
    ----------
    Goland (1945).
    """
    speeds = np.arange(5.0, 200.0 + 1e-9, 5.0 if fast else 1.0)
    roots = certified_pk_sweep(goland_wing(), Flow(), speeds, branches=6)
    system, error, ok = roots.system, roots.error, roots.converged
    ds = system.vg_dataset(speeds, roots=roots.roots)
    r = certified_analysis(goland_wing(), Flow(), 400.0, ("flutter",))
    ds.attrs.pop("omega_h")
    for name in ("frequency", "angular_frequency", "damping", "growth_rate"):
        ds[name].attrs.update(discretization_error=error, comment="discretization_error: absolute, in units of "
                              "the lowest in-vacuo frequency")
    ds.attrs.update(discretization_error_max=max(error, r.worst), discretization_converged=int(ok and r.converged),
                    discretization_terms_max=system.model.discretization.terms)
    return finalize(ds, "Goland wing: V-g and V-f",
                    {"wing": "Goland", "terms": system.model.discretization.terms, "density": 1.225,
                     "flutter_speed_m_s": r.flutter.speed,
                     "flutter_angular_frequency_rad_s": 2 * np.pi * r.flutter.frequency,
                     "flutter_discretization_error": r.worst},
                    "Damping and frequency of Goland's six lowest branches against speed (p-k, certified), with the "
                    "certified k-method flutter point.")


def _goland_terms(args):
    n, kind = args
    wing = goland_wing()
    flow = Flow(theodorsen=kind)
    omega = modes(GalerkinModel(wing, Discretization(n)))[0]
    r = FlutterSystem(wing, flow, Discretization(n)).flutter(400.0)
    w5 = np.full(5, np.nan)
    w5[: min(5, omega.size)] = omega[:5]
    return {"omega": w5, "speed": r.speed, "angular_frequency": r.angular_frequency, "pk_speed": r.pk_speed,
            "pk_angular_frequency": r.pk_angular_frequency}


def goland_convergence(fast=False, engine=None):
    """The dataset ``goland_convergence``: Goland's wing against the number of Galerkin terms.

    Frequencies and flutter with the exact and the rational Theodorsen function, beside the exact
    (transfer-matrix) solution.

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
        The finalized CF-1.11 dataset (``angular_frequency`` [rad/s], ``flutter_speed`` [m/s] and their p-k and exact counterparts over ``terms`` and ``theodorsen``).

    References
    ----------
    Goland (1945); Gern and Librescu (2000), Eq. (18) for the rational C(k).
    """
    terms = np.arange(2, 13, 2 if fast else 1)
    kinds = ["exact", "rational"]
    out = engine_map(engine, _goland_terms, [(n, k) for n in terms for k in kinds], "Goland")
    shape = (terms.size, 2)
    w = collect(out, "omega", shape + (5,))
    speed, omega = collect(out, "speed", shape), collect(out, "angular_frequency", shape)
    ex = ExactWing(goland_wing(), Flow(density=0.0)).natural_frequencies(5)
    flutter_exact = [ExactWing(goland_wing(), Flow(theodorsen=k)).flutter(speed[-1, i], omega[-1, i])
                     for i, k in enumerate(kinds)]
    note = "NaN where the basis has fewer modes than five"
    ds = xr.Dataset(
        {"angular_frequency": _var(("terms", "theodorsen", "mode"), w, "rad s-1", "natural circular frequency (Galerkin)",
                                   comment=note),
         "flutter_speed": _var(("terms", "theodorsen"), speed, "m s-1", "flutter speed, k-method"),
         "flutter_angular_frequency": _var(("terms", "theodorsen"), omega, "rad s-1", "flutter frequency, k-method"),
         "flutter_speed_pk": _var(("terms", "theodorsen"), collect(out, "pk_speed", shape), "m s-1", "flutter speed, p-k"),
         "flutter_angular_frequency_pk": _var(("terms", "theodorsen"), collect(out, "pk_angular_frequency", shape), "rad s-1", "flutter frequency, p-k"),
         "exact_angular_frequency": _var(("mode",), ex, "rad s-1", "natural circular frequency, exact solution"),
         "exact_flutter_speed": _var(("theodorsen",), [f[0] for f in flutter_exact], "m s-1",
                                     "flutter speed, exact solution"),
         "exact_flutter_angular_frequency": _var(("theodorsen",), [f[1] for f in flutter_exact], "rad s-1",
                                                 "flutter frequency, exact solution")},
        coords={"terms": _coord("terms", terms, "1", "Galerkin terms per field"),
                "theodorsen": _coord("theodorsen", kinds, "1", "Theodorsen function: exact or Eq. (18)"),
                "mode": _coord("mode", np.arange(1, 6), "1", "mode number")})
    return finalize(ds, "Goland wing: convergence and validation", {"wing": "Goland", "density": 1.225},
                    "Goland's wing: natural frequencies and flutter against the number of Galerkin terms, with the "
                    "exact and the rational Theodorsen function, beside the exact (transfer-matrix) solution.")


#: radius of gyration of the Goland-wing tip weights over the chord, K_p = 0.2 c (our choice, documented in the book)
TIP_GYRATION = 0.2


def _with_exact(wing, r):
    """Galerkin results ``r`` (a :class:`~wingaero.results.CertifiedAnalysis`) of ``wing`` beside the exact ones."""
    omega = 2 * np.pi * r.natural_frequencies
    speed = r.flutter.speed
    flutter_omega = 2 * np.pi * r.flutter.frequency if speed else np.nan
    ex_f = ExactWing(wing).flutter(speed, flutter_omega) if speed else (np.nan, np.nan)
    ex_w = ExactWing(wing, Flow(density=0.0)).natural_frequencies(omega.size, 1.2 * omega[-1], 600)
    return {"omega": omega, "exact_omega": ex_w, "speed": speed or np.nan, "flutter_omega": flutter_omega,
            "mode": r.flutter.mode or 0, "exact_speed": ex_f[0], "exact_flutter_omega": ex_f[1],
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


def tip_weight(fast=False, engine=None):
    """The dataset ``tip_weight``: Goland's wing with a tip weight, Galerkin against the exact solution.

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
        The finalized CF-1.11 dataset (angular frequencies [rad/s] and flutter speed [m/s] over the tip weight's ``mass_ratio`` and ``cg_offset``, and over ``terms``, beside the exact solution's).

    References
    ----------
    Goland and Luke (1948).
    """
    ratios = np.round(np.arange(0.0, 0.5 + 1e-9, 0.1 if fast else 0.05), 10)
    eps = np.array([0.0, 0.1])
    terms = np.arange(2, 11, 2 if fast else 1)
    grid = [(r, e, None) for r in ratios for e in eps] + [(0.1, e, n) for n in terms for e in eps]
    out = engine_map(engine, _tip_point, grid, "tip weights")
    mass_out, conv_out = out[: ratios.size * 2], out[ratios.size * 2:]

    def stack(rows, key, shape):
        return collect(rows, key, shape)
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
                    {"wing": "Goland", "tip_radius_of_gyration_chords": TIP_GYRATION, "density": 1.225},
                    "Goland's wing with a tip weight: certified Galerkin frequencies and flutter against the exact "
                    "solution over the weight's mass, and their convergence in the number of terms.")


#: interior-store validation, a coupled beam (Goland's with K = 0.3 sqrt(EI GJ)) and the shear-deformable
#: plate-beam (l = 3 m, c = 1 m, t = 3 cm, fibres at 30 deg), one store of 30 % of the wing mass
INTERIOR_SECTIONS = ("beam, K = 0.3 sqrt(EI GJ)", "plate-beam, 30 deg, R = 81")


def _interior_wing(section, position):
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
    paper = analysis(wing, Flow(), Discretization(6, elements="single"), limit, ("frequencies", "flutter"), 4)
    return {**out, "paper_omega": 2 * np.pi * paper.natural_frequencies, "paper_speed": paper.flutter.speed or np.nan}


def interior_stores(fast=False, engine=None):
    """The dataset ``interior_stores``: stores inside the span, against the exact solution.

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
        The finalized CF-1.11 dataset (angular frequencies [rad/s] and flutter speeds [m/s] over ``section`` and the store's ``position``: certified elements, the paper's single polynomial and the exact solution).

    References
    ----------
    Runyan and Watkins (1950) for a mass anywhere on the span.
    """
    positions = np.array([0.25, 0.75] if fast else [0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9])
    grid = [(sec, x) for sec in INTERIOR_SECTIONS for x in positions]
    out = engine_map(engine, _interior_point, grid, "interior stores")
    shape = (len(INTERIOR_SECTIONS), positions.size)
    dims, dm = ("section", "position"), ("section", "position", "mode")
    ds = xr.Dataset(
        {"angular_frequency": _var(dm, collect(out, "omega", shape + (4,)), "rad s-1",
                                   "natural circular frequency, Galerkin (elements, certified)"),
         "exact_angular_frequency": _var(dm, collect(out, "exact_omega", shape + (4,)), "rad s-1",
                                         "natural circular frequency, exact"),
         "paper_method_angular_frequency": _var(dm, collect(out, "paper_omega", shape + (4,)), "rad s-1",
                                                "natural circular frequency, single polynomial, 6 terms"),
         "flutter_speed": _var(dims, collect(out, "speed", shape), "m s-1", "flutter speed, Galerkin (certified)", comment="NaN: no flutter below the search limit"),
         "exact_flutter_speed": _var(dims, collect(out, "exact_speed", shape), "m s-1", "flutter speed, exact", comment="NaN: no flutter below the search limit"),
         "paper_method_flutter_speed": _var(dims, collect(out, "paper_speed", shape), "m s-1",
                                            "flutter speed, single polynomial, 6 terms", comment="NaN: no flutter below the search limit"),
         "flutter_angular_frequency": _var(dims, collect(out, "flutter_omega", shape), "rad s-1",
                                           "flutter frequency, Galerkin (certified)", comment="NaN: no flutter below the search limit"),
         "exact_flutter_angular_frequency": _var(dims, collect(out, "exact_flutter_omega", shape), "rad s-1",
                                                 "flutter frequency, exact", comment="NaN: no flutter below the search limit"),
         "terms": _var(dims, collect(out, "terms", shape, np.int16), "1", "terms per field per element used")},
        coords={"section": _coord("section", list(INTERIOR_SECTIONS), "1", "wing section"),
                "position": _coord("position", positions, "1", "store station eta = x2 / l"),
                "mode": _coord("mode", [1, 2, 3, 4], "1", "mode number")})
    ds.attrs.update(_certification(out, DEFAULT_TOLERANCE))
    return finalize(ds, "Stores inside the span: Galerkin against the exact solution",
                    {"store_mass_ratio": 0.3, "density": 1.225, "sections": list(INTERIOR_SECTIONS)},
                    "One store at stations along the span of a coupled beam and a shear-deformable plate-beam: "
                    "certified Galerkin (elements split at the store) and the paper's single polynomial against the "
                    "exact solution.")

