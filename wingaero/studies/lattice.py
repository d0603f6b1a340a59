"""How far strip theory moves the paper wing's numbers: flutter and divergence under strip theory and the doublet
lattice (:mod:`wingaero.lattice`), and Goland's wing with both at the density of the published 3-D results; and the
audit of the lattice's panel-mesh error estimate against a finer mesh."""
from dataclasses import replace
import warnings

import numpy as np
import xarray as xr

from ..aerodynamics import AERODYNAMICS
from ..analysis import analyze_wing
from ..cases import Air, Case
from ..galerkin import Discretization
from ..convergence import START_TERMS
from ..datasets import finalize
from ..lattice import MESH_ORDER, PANEL_LEVELS
from ..paper import CONFIGURATIONS, load_paper_case
from ..results import DIVERGENCE_ERRORS, FLUTTER_ERRORS
from ..schema import collect, missing_as_nan
from .common import _coord, _paper_parameters, _var, engine_map
from .validation import goland_wing

#: the sweep angles [deg] of the comparison, and the panel tolerance its lattice points' mesh errors are checked
#: against (the flag ``discretization_converged``; the finest mesh of :data:`wingaero.lattice.PANEL_LEVELS` is reported
#: whatever they are): the models differ by tens of percent, the swept wing's mesh errors reach a few percent
SWEEPS, PANEL_TOLERANCE = (0.0, 15.0, 30.0, 45.0), 2e-2
#: the density [kg/m^3] at which the 3-D results for Goland's wing are published (SHARPy's test case)
GOLAND_DENSITY = 1.02


def _case(wing, flow, max_speed, tolerance):
    """A :class:`~wingaero.cases.Case` of one wing: its panel mesh that of ``flow.panels`` when given, else every
    level of :data:`wingaero.lattice.PANEL_LEVELS` with its error estimated and checked against :data:`PANEL_TOLERANCE`."""
    return Case("doublet_lattice", wing, flow, Discretization(START_TERMS), max_speed, tolerance, False, (), Air(),
                PANEL_TOLERANCE, flow.panels is not None)


def lattice_point(args):
    """Flutter and divergence of one wing (``args``: wing, flow, search limit [m/s], Galerkin tolerance) in the flow's
    aerodynamic model, certified and, for the doublet lattice, on ``flow.panels`` or else on every mesh of
    :data:`wingaero.lattice.PANEL_LEVELS`, its mesh error estimated (a grid point of :func:`doublet_lattice`, of the
    Hollowell plates' lattice column and of :func:`panel_audit`)."""
    wing, flow, max_speed, tolerance = args
    with warnings.catch_warnings():  # a tolerance not reached is recorded in the point's error and converged flag
        warnings.simplefilter("ignore", RuntimeWarning)
        r = analyze_wing(_case(wing, flow, max_speed, tolerance), wing, frequencies=3)
    f, d = r.flutter, r.divergence
    panels = r.flow.panels or (0, 0)
    return {"speed": missing_as_nan(f.speed), "angular_frequency": 2 * np.pi * f.frequency if f.found else np.nan,
            "mode": int(f.mode) if f.found else 0, "divergence": missing_as_nan(d.speed),
            "flutter_error": r.certified.error.largest(*FLUTTER_ERRORS),
            "divergence_error": r.certified.error.largest(*DIVERGENCE_ERRORS), "converged": bool(r.certified.converged and r.panels_converged is not False),
            "chordwise": panels[0], "spanwise": panels[1]}


def _estimable(errors):
    """Error estimates with the infinite ones (two discretizations disagree whether a result exists) as NaN."""
    return np.where(np.isinf(errors), np.nan, errors)


def doublet_lattice(fast=False, engine=None, case=None):
    """The dataset ``doublet_lattice``: the paper wing's flutter and divergence under both aerodynamic models.

    Over the ply angle (every 10 deg from 0 to 90; 30 deg in the fast mode), the sweep angles :data:`SWEEPS` (0 and
    30 deg in the fast mode), the store configurations (clean and tip store in the fast mode) and the models
    (``strip``, ``doublet-lattice``): flutter speed, frequency and branch, divergence speed, and the lattice over strip
    theory's ratios. Each lattice point is computed on every mesh of :data:`wingaero.lattice.PANEL_LEVELS` and the
    finest reported, their estimated mesh error (:func:`wingaero.lattice.mesh_error`) joining the error estimate. Also Goland's wing at :data:`GOLAND_DENSITY` under both models.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates.
    engine : wingaero.engine.Engine, optional
        Where the grid points run; local processes on every core by default.
    case : wingaero.paper.PaperCase, optional
        The paper wing; ``paper-wing.toml``'s by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset.

    References
    ----------
    Gern and Librescu (2000); Albano and Rodden (1969); Goland (1945).
    """
    case = case or load_paper_case()
    phis = np.arange(0.0, 91.0, 30.0 if fast else 10.0)
    sweeps = np.array((0.0, 30.0) if fast else SWEEPS)
    configurations = ("clean", "tip store") if fast else CONFIGURATIONS
    models = AERODYNAMICS
    grid = [(case.wing(p, s, c), replace(case.flow, aerodynamics=m), case.max_speed, case.tolerance)
            for m in models for s in sweeps for c in configurations for p in phis]
    goland = goland_wing()
    grid += [(goland, replace(case.flow, density=GOLAND_DENSITY, aerodynamics=m), 400.0, case.tolerance) for m in models]
    out = engine_map(engine, lattice_point, grid, "doublet lattice")
    rows, golands = out[:-len(models)], out[-len(models):]
    shape = (len(models), sweeps.size, len(configurations), phis.size)
    dims = ("aerodynamics", "sweep", "configuration", "ply_angle")
    errors = {kind: max(o[f"{kind}_error"] for o in out) for kind in ("flutter", "divergence")}
    note = ("NaN where the wing does not flutter (diverge) below the search limit; the point's estimated error is "
            "in flutter_error (divergence_error)")
    cert, dcert = ({"comment": note, "discretization_error": errors[kind]} for kind in ("flutter", "divergence"))
    err = max(errors.values())
    speed, omega = collect(rows, "speed", shape), collect(rows, "angular_frequency", shape)
    divergence = collect(rows, "divergence", shape)
    ratio = "lattice over strip theory"
    ds = xr.Dataset(
        {"flutter_speed": _var(dims, speed, "m s-1", "free-stream flutter speed V_F", **cert),
         "flutter_angular_frequency": _var(dims, omega, "rad s-1", "flutter circular frequency", **cert),
         "flutter_mode": _var(dims, collect(rows, "mode", shape, np.int16), "1",
                              "critical branch (1-based, by in-vacuo frequency; 0: no flutter)"),
         "divergence_speed": _var(dims, divergence, "m s-1", "free-stream divergence speed V_D", **dcert),
         "flutter_speed_ratio": _var(dims[1:], speed[1] / speed[0], "1", f"V_F, {ratio}", **cert),
         "flutter_frequency_ratio": _var(dims[1:], omega[1] / omega[0], "1", f"omega_F, {ratio}", **cert),
         "divergence_speed_ratio": _var(dims[1:], divergence[1] / divergence[0], "1", f"V_D, {ratio}", **dcert),
         **{f"{kind}_error": _var(dims, _estimable(collect(rows, f"{kind}_error", shape)), "1",
                                  f"largest estimated relative error of the point's {kind} numbers (Galerkin and "
                                  "panel mesh)", comment="NaN where two discretizations disagree whether the "
                                  "point exists below the search limit, or on its branch: no estimate")
            for kind in ("flutter", "divergence")},
         "panels": _var(dims + ("direction",), np.stack([collect(rows, k, shape, np.int16)
                                                         for k in ("chordwise", "spanwise")], axis=-1),
                        "1", "panels of the lattice's half wing certified (0: strip theory)"),
         "goland_flutter_speed": _var(("aerodynamics",), [o["speed"] for o in golands], "m s-1",
                                      f"Goland's wing at {GOLAND_DENSITY} kg m-3: flutter speed", **cert),
         "goland_flutter_error": _var(("aerodynamics",), [o["flutter_error"] for o in golands], "1",
                                      f"Goland's wing at {GOLAND_DENSITY} kg m-3: largest estimated relative error of "
                                      "its flutter numbers (Galerkin and panel mesh)"),
         "goland_flutter_angular_frequency": _var(("aerodynamics",), [o["angular_frequency"] for o in golands],
                                                  "rad s-1", f"Goland's wing at {GOLAND_DENSITY} kg m-3: flutter "
                                                  "circular frequency", **cert)},
        coords={"aerodynamics": _coord("aerodynamics", list(models), "1", "aerodynamic model (flow.aerodynamics)"),
                "sweep": _coord("sweep", sweeps, "degree", "sweep angle Lambda, positive swept back"),
                "configuration": _coord("configuration", list(configurations), "1", "store configuration"),
                "ply_angle": _coord("ply_angle", phis, "degree", "paper ply angle phi"),
                "direction": _coord("direction", ["chordwise", "spanwise"], "1", "panel direction")})
    ds.attrs.update(discretization_tolerance=case.tolerance, panel_tolerance=PANEL_TOLERANCE,
                    discretization_error_max=err, discretization_converged=int(all(o["converged"] for o in out)))
    return finalize(ds, "How far is strip theory? The doublet lattice against strip theory",
                    _paper_parameters(case, panel_tolerance=PANEL_TOLERANCE, goland_density_kg_m3=GOLAND_DENSITY),
                    "Flutter and divergence of the paper wing (clean and with stores, four sweep angles) against "
                    "ply angle under strip theory and the doublet-lattice lifting surface, their ratio, and Goland's "
                    "wing under both at the density of the published 3-D results.")


#: the panel audit's reference mesh, the finest level of :data:`wingaero.lattice.PANEL_LEVELS` refined by 1.5 in both
#: directions (a finer one passes a gigabyte and minutes per planform)
REFERENCE_PANELS = (12, 36)
#: the panel audit's wings, sweep angles [deg], store configurations and ply angles [deg]; the sweeps are the extremes
#: of :data:`SWEEPS` (the pressure tables are per sweep, the costly part)
AUDIT_SWEEPS, AUDIT_CONFIGURATIONS, AUDIT_PLY_ANGLES = (0.0, 45.0), ("clean", "tip store"), (30.0, 90.0)


def audit_sweep(args):
    """Flutter and divergence of the panel audit's wings of one sweep (``args``: the paper case, sweep [deg], ply
    angles, configurations) on each mesh of :data:`wingaero.lattice.PANEL_LEVELS` and :data:`REFERENCE_PANELS`,
    each certified in its Galerkin terms: one task, the wings of one sweep sharing the pressure tables."""
    case, sweep, phis, configurations = args
    out = []
    for configuration in configurations:
        for phi in phis:
            wing = case.wing(phi, sweep, configuration)
            for panels in (*PANEL_LEVELS, REFERENCE_PANELS):
                flow = replace(case.flow, aerodynamics="doublet-lattice", panels=panels)
                out.append(lattice_point((wing, flow, case.max_speed, case.tolerance)))
    return out


def panel_audit(fast=False, engine=None, case=None):
    """The dataset ``panel_audit``: the doublet lattice's flutter and divergence of some paper wings on each panel
    mesh the analysis computes and on a finer reference mesh, to audit the panel-mesh error estimate
    (:func:`wingaero.lattice.mesh_error`) against the reference.

    Over :data:`AUDIT_SWEEPS`, :data:`AUDIT_CONFIGURATIONS` and :data:`AUDIT_PLY_ANGLES` (0 deg sweep, clean, 30 deg
    ply in the fast mode) and the meshes :data:`wingaero.lattice.PANEL_LEVELS` and :data:`REFERENCE_PANELS`:
    flutter speed, frequency and branch, divergence speed, and each mesh's Galerkin error estimate.

    Parameters
    ----------
    fast : bool
        The fast grid: a subset of the full grid's coordinates.
    engine : wingaero.engine.Engine, optional
        Where the sweeps run (one task each); local processes on every core by default.
    case : wingaero.paper.PaperCase, optional
        The paper wing; ``paper-wing.toml``'s by default.

    Returns
    -------
    xarray.Dataset
        The finalized CF-1.11 dataset.

    References
    ----------
    Gern and Librescu (2000); Albano and Rodden (1969).
    """
    case = case or load_paper_case()
    sweeps = (0.0,) if fast else AUDIT_SWEEPS
    configurations = ("clean",) if fast else AUDIT_CONFIGURATIONS
    phis = (30.0,) if fast else AUDIT_PLY_ANGLES
    meshes = (*PANEL_LEVELS, REFERENCE_PANELS)
    rows = [row for block in engine_map(engine, audit_sweep, [(case, s, phis, configurations) for s in sweeps],
                                        "panel audit") for row in block]
    shape = (len(sweeps), len(configurations), len(phis), len(meshes))
    dims = ("sweep", "configuration", "ply_angle", "mesh")
    note = "NaN where the wing does not flutter (diverge) below the search limit on that mesh"
    galerkin = ("estimated relative error of the Galerkin discretization alone (the mesh's own solution), largest of "
                "the point's {} numbers")
    ds = xr.Dataset(
        {"flutter_speed": _var(dims, collect(rows, "speed", shape), "m s-1", "free-stream flutter speed V_F",
                               comment=note),
         "flutter_angular_frequency": _var(dims, collect(rows, "angular_frequency", shape), "rad s-1",
                                           "flutter circular frequency", comment=note),
         "flutter_mode": _var(dims, collect(rows, "mode", shape, np.int16), "1",
                              "critical branch (1-based, by in-vacuo frequency; 0: no flutter)"),
         "divergence_speed": _var(dims, collect(rows, "divergence", shape), "m s-1", "free-stream divergence speed V_D",
                                  comment=note),
         **{f"{kind}_galerkin_error": _var(dims, collect(rows, f"{kind}_error", shape), "1", galerkin.format(kind))
            for kind in ("flutter", "divergence")},
         "panels": _var(("mesh", "direction"), np.array(meshes, np.int16), "1", "panels of the lattice's half wing")},
        coords={"sweep": _coord("sweep", np.array(sweeps), "degree", "sweep angle Lambda, positive swept back"),
                "configuration": _coord("configuration", list(configurations), "1", "store configuration"),
                "ply_angle": _coord("ply_angle", np.array(phis), "degree", "paper ply angle phi"),
                "mesh": _coord("mesh", [f"{a} x {b}" for a, b in meshes], "1",
                               "panel mesh, chordwise x spanwise (the last the reference)"),
                "direction": _coord("direction", ["chordwise", "spanwise"], "1", "panel direction")})
    ds.attrs.update(discretization_tolerance=case.tolerance, mesh_order=MESH_ORDER,
                    reference_mesh=f"{REFERENCE_PANELS[0]} x {REFERENCE_PANELS[1]}")
    return finalize(ds, "The doublet lattice's panel-mesh error estimate against a finer mesh",
                    _paper_parameters(case, mesh_order=MESH_ORDER),
                    "Flutter and divergence of the paper wing (clean and with a tip store, two ply angles, unswept and "
                    "swept 45 deg) under the doublet lattice on the three panel meshes the analysis computes and on a "
                    "finer reference mesh.")
