"""The certificate on one discretization against the truth, on the audit sets of the flutter search.

For every wing of the three audit sets, the refinement's levels from ``START_TERMS`` terms are solved one
after the other, each with its own global flutter search, until two successive ones agree within the tolerance;
at each level the estimated change of every result to ``STEP`` more terms (:mod:`wingaero.enrichment`, from that
level alone) is stored beside the true change, found by solving the finer level. The book measures from it how
sharp the estimate is and whether it would ever have accepted a level whose true change exceeds the tolerance.
"""
import itertools
import random

import numpy as np
import xarray as xr

from ..cases import assign, parse_case
from ..convergence import DEFAULT_TOLERANCE, ESTIMATE_GUARD, MAX_TERMS, START_TERMS, STEP, analysis, changes
from ..datasets import finalize
from ..enrichment import estimated_errors
from ..galerkin import Discretization
from ..paper import load_paper_case
from .calibration import UNKNOWNS, paper_case
from .common import THEORIES, _coord, _var, engine_map
from .numerical import plate_with_tip_store

#: natural frequencies compared at each level (certified_analysis's default)
MODES = 8
#: random wings of the calibration's space (seed 2), and the conditions one of them is analysed at
CALIBRATION_WINGS = 1500
CONDITIONS = [(0.0, "clean", True), (0.0, "clean", False), (0.0, "tip store", True), (45.0, "tip store", True),
              (-30.0, "clean", True), (30.0, "wing and tip stores", True)]
#: the results compared, as keyed by :func:`wingaero.convergence.numbers` (the divergence pressure's change is
#: twice the speed's)
COMPARED = ("natural_frequencies", "flutter_speed", "flutter_frequency", "flutter_reduced_frequency", "divergence_speed")


#: the paper wing's and the plate's audit grids, ply angles every PLY_STEP degrees (FAST_PLY_STEP fast), the sweeps
PLY_STEP, FAST_PLY_STEP = 5.0, 45.0
PAPER_SWEEPS, PLATE_SWEEPS = (0.0, 15.0, 30.0, 45.0), (-30.0, 0.0, 30.0)
CONFIGURATIONS = ("clean", "tip store", "wing and tip stores")


def audit_wings(kind, fast=False):
    """The wings of one audit set (a list of specs, see :func:`audit_wing`): ``paper``, the paper wing on the
    :data:`PLY_STEP` ply-angle grid × :data:`PAPER_SWEEPS` × :data:`CONFIGURATIONS` × both theories; ``plates``,
    the graphite-epoxy plate with a 10 % tip store on that grid × :data:`PLATE_SWEEPS`; ``calibration``,
    :data:`CALIBRATION_WINGS` random wings of the calibration's space at random :data:`CONDITIONS` (seed 2).
    ``fast``: every :data:`FAST_PLY_STEP` degrees and the first 20 calibration wings.

    Parameters
    ----------
    kind : {"paper", "plates", "calibration"}
    fast : bool

    Returns
    -------
    list
        (kind, arguments) specs.
    """
    angles = [float(a) for a in np.arange(-90.0, 90.1, FAST_PLY_STEP if fast else PLY_STEP)]
    if kind == "paper":
        return [("paper", (None, p, s, c, t)) for p, s, c, t in itertools.product(
            angles, PAPER_SWEEPS, CONFIGURATIONS, (True, False))]
    if kind == "plates":
        return [("plates", (p, s)) for p, s in itertools.product(angles, PLATE_SWEEPS)]
    rng = random.Random(2)
    wings = [("calibration", ({k: rng.choice(list(u.grid)) for k, u in UNKNOWNS.items()},
                              float(rng.choice(np.arange(-90.0, 90.1, 5.0))), *rng.choice(CONDITIONS)))
             for _ in range(CALIBRATION_WINGS)]
    return wings[:20] if fast else wings


def audit_wing(spec):
    """The wing of one audit spec.

    Parameters
    ----------
    spec : tuple
        One item of :func:`audit_wings`.

    Returns
    -------
    tuple
        (wing, flow, search limit [m/s]).
    """
    kind, args = spec
    if kind == "plates":
        phi, sweep = args
        case = parse_case(assign(plate_with_tip_store(phi), "geometry.sweep", sweep))
        return case.wing, case.flow, case.max_speed
    point, phi, sweep, configuration, shear = args
    case = paper_case(point) if point else load_paper_case()
    return case.wing(phi, sweep, configuration, shear=shear), case.flow, case.max_speed


def _padded(values, size):
    """``values`` as a float array of ``size`` (NaN past its end: a mode the level does not have)."""
    values = np.atleast_1d(np.asarray(values, float))[:size]
    return np.concatenate([values, np.full(size - values.size, np.nan)])


def _ladder(spec):
    """The levels of one wing: terms, estimated and true changes."""
    wing, flow, limit = audit_wing(spec)
    level, rows = analysis(wing, flow, Discretization(START_TERMS), limit, count=MODES), []
    while True:
        terms = level.system.model.discretization.terms
        # the finer level searched afresh, not refined from this one's point: a crossing of another branch that
        # only the finer level has, or a flutter point only one of the two finds, shows in its true change
        finer = analysis(wing, flow, Discretization(terms + STEP), limit, count=MODES)
        estimate, true = estimated_errors(level, flow, terms + STEP, MODES), changes(level, finer)
        row = {"terms": terms}
        for key in COMPARED:
            size = MODES if key == "natural_frequencies" else 1
            row[key] = tuple(_padded(d[key], size) for d in (estimate, true))
        row["flutter_mode"] = float(true["flutter_mode"])
        rows.append(row)
        if all(np.all(np.asarray(t) <= DEFAULT_TOLERANCE) for t in true.values()) or terms + 2 * STEP > MAX_TERMS:
            return rows
        level = finer


def _label(spec, index):
    """A wing's name in the dataset: its set, its place in the set and what it is (unique, and the same in the fast
    subset as in the whole set)."""
    kind, args = spec
    if kind == "plates":
        return f"plates {index}: plate with a 10 % tip store, phi {args[0]:g} deg, sweep {args[1]:g} deg"
    point, phi, sweep, configuration, shear = args
    wing = "paper wing" if point is None else ", ".join(f"{k} {v}" for k, v in point.items())
    theory = THEORIES[0] if shear else THEORIES[1]
    return f"{kind} {index}: {wing}, phi {phi:g} deg, sweep {sweep:g} deg, {configuration}, {theory}"


#: the levels a refinement can solve and compare, START_TERMS to MAX_TERMS - STEP
LEVELS = np.arange(START_TERMS, MAX_TERMS, STEP)
NOT_SOLVED = "NaN where the refinement of this wing did not solve this level (it stopped before), or the mode does not exist"


def certificate_audit(fast=False, engine=None):
    """The dataset ``certificate_audit``: estimated against true changes of every result, level by level.

    Parameters
    ----------
    fast : bool
        A few wings of each set (:func:`audit_wings`).
    engine : wingaero.engine.Engine, optional
        Where the wings run.

    Returns
    -------
    xarray.Dataset
        Dims ``wing`` (named by its set, place and condition), ``terms`` (the level) and ``mode``: for each result
        (frequency, flutter speed, flutter frequency, divergence speed) its estimated relative change to STEP
        more terms of every level solved and its true change.
    """
    sets = {kind: audit_wings(kind, fast) for kind in ("paper", "plates", "calibration")}
    specs = [s for wings in sets.values() for s in wings]
    labels = [_label(s, i) for wings in sets.values() for i, s in enumerate(wings)]
    ladders = engine_map(engine, _ladder, specs, "certificate audit")
    shape = (len(specs), LEVELS.size)
    values = {f"{key}_{part}": np.full(shape + ((MODES,) if key == "natural_frequencies" else ()), np.nan)
              for key in COMPARED for part in ("estimate", "change")}
    branch = np.full(shape, np.nan)
    for i, ladder in enumerate(ladders):
        for row in ladder:
            j = int(np.searchsorted(LEVELS, row["terms"]))
            branch[i, j] = row["flutter_mode"]
            for key in COMPARED:
                for part, v in zip(("estimate", "change"), row[key]):
                    values[f"{key}_{part}"][i, j] = v if key == "natural_frequencies" else v[0]
    data = {"audit_set": _var("wing", [s[0] for s in specs], "1", "audit set of the wing"),
            "flutter_mode_change": _var(("wing", "terms"), branch, "1",
                                        "0 where the finer level finds the same critical branch, infinite otherwise",
                                        comment=NOT_SOLVED)}
    for key, v in values.items():
        quantity, part = key.rsplit("_", 1)
        dims = ("wing", "terms", "mode") if quantity == "natural_frequencies" else ("wing", "terms")
        what = "estimated from the level alone" if part == "estimate" else "found by solving the finer level"
        data[key.replace("natural_frequencies", "frequency")] = _var(
            dims, v, "1", f"relative change of the {quantity.replace('_', ' ')} to {STEP} more terms per field, {what}",
            comment=NOT_SOLVED + ("; a change is 0 where neither level finds the result, inf where one does; an "
                                  "estimate is inf where the level has no flutter below the limit or its flutter point "
                                  "is no neutral eigenpair, 0 where neither finds divergence"))
    coords = [_coord("wing", labels, "1", "the wing: its audit set, its place in it, the wing and its condition"),
              _coord("terms", LEVELS, "1", "polynomial terms per field of the level"),
              _coord("mode", np.arange(1, MODES + 1), "1", "in-vacuo mode")]
    ds = xr.Dataset(data, coords={name: (name, v, attrs) for name, v, attrs in coords})
    ds.attrs.update(tolerance=DEFAULT_TOLERANCE, step=STEP, start_terms=START_TERMS, max_terms=MAX_TERMS,
                    guard=ESTIMATE_GUARD)
    return finalize(ds, "The certificate on one discretization against the truth",
                    {"sets": {k: len(v) for k, v in sets.items()},
                     "calibration_seed": 2, "modes": MODES, "ply_step_deg": FAST_PLY_STEP if fast else PLY_STEP},
                    f"For every wing of the flutter search's audit sets ({len(sets['paper'])} of the paper wing over "
                    f"ply angle, sweep, stores and theory; {len(sets['plates'])} of the graphite-epoxy plate with a "
                    f"tip store; {len(sets['calibration'])} random wings of the calibration's space), each refinement "
                    "level's estimated relative change of its natural frequencies, flutter speed, frequency and "
                    f"reduced frequency and divergence speed to {STEP} more terms per field (from the level alone, by "
                    "the hierarchical enrichment) and the true change (by solving the finer level, its flutter point "
                    "searched afresh), until two successive levels agree within the tolerance.")
