"""The certificate on one discretization against the truth, on the audit sets of the flutter search.

For every wing of the three audit sets, the refinement's levels from ``START_TERMS`` terms are solved one
after the other, as the two-level rule does, until two successive ones agree within the tolerance; at each
level the estimated change of every result to ``STEP`` more terms (:mod:`wingaero.enrichment`, from that level
alone) is stored beside the true change, found by solving the finer level. The book measures from it how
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
#: the results compared, as keyed by :func:`wingaero.convergence.numbers`
QUANTITIES = ("flutter_speed", "flutter_frequency", "divergence_speed")


def audit_wings(kind, fast=False):
    """The wings of one audit set (a list of specs, see :func:`audit_wing`): ``paper``, the paper wing on a 5°
    ply-angle grid × 4 sweeps × 3 store combinations × 2 theories (888); ``plates``, the graphite-epoxy plate with
    a 10 % tip store on a 5° grid × 3 sweeps (111); ``calibration``, random wings of the calibration's space at
    random conditions (seed 2). ``fast``: every 45° (paper, plates) and 20 calibration wings.

    Parameters
    ----------
    kind : {"paper", "plates", "calibration"}
    fast : bool

    Returns
    -------
    list
        (kind, arguments) specs.
    """
    step = 45.0 if fast else 5.0
    angles = [float(a) for a in np.arange(-90.0, 90.1, step)]
    if kind == "paper":
        return [("paper", (None, p, s, c, t)) for p, s, c, t in itertools.product(
            angles, (0.0, 15.0, 30.0, 45.0), ("clean", "tip store", "wing and tip stores"), (True, False))]
    if kind == "plates":
        return [("plates", (p, s)) for p, s in itertools.product(angles, (-30.0, 0.0, 30.0))]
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
    """The levels of one wing: terms, estimated and true changes (0 where neither level finds the result)."""
    wing, flow, limit = audit_wing(spec)
    level, rows = analysis(wing, flow, Discretization(START_TERMS), limit, count=MODES), []
    while True:
        terms = level.system.model.discretization.terms
        finer = analysis(wing, flow, Discretization(terms + STEP), limit, count=MODES, near=level)
        estimate, true = estimated_errors(level, flow, terms + STEP, MODES), changes(level, finer)
        row = {"terms": terms}
        for key in ("natural_frequencies",) + QUANTITIES:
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


#: the levels a refinement can solve and compare: START_TERMS to MAX_TERMS - STEP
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
              for key in ("natural_frequencies",) + QUANTITIES for part in ("estimate", "change")}
    branch = np.full(shape, np.nan)
    for i, ladder in enumerate(ladders):
        for row in ladder:
            j = int(np.searchsorted(LEVELS, row["terms"]))
            branch[i, j] = row["flutter_mode"]
            for key in ("natural_frequencies",) + QUANTITIES:
                for part, v in zip(("estimate", "change"), row[key]):
                    values[f"{key}_{part}"][i, j] = v if key == "natural_frequencies" else v[0]
    data = {"audit_set": _var("wing", [s[0] for s in specs], "1", "audit set of the wing"),
            "flutter_mode_change": _var(("wing", "terms"), branch, "1",
                                        "0 where the finer level finds the same critical branch, else inf",
                                        comment=NOT_SOLVED)}
    for key, v in values.items():
        quantity, part = key.rsplit("_", 1)
        dims = ("wing", "terms", "mode") if quantity == "natural_frequencies" else ("wing", "terms")
        what = "estimated from the level alone" if part == "estimate" else "found by solving the finer level"
        data[key.replace("natural_frequencies", "frequency")] = _var(
            dims, v, "1", f"relative change of the {quantity.replace('_', ' ')} to {STEP} more terms per field, {what}",
            comment=NOT_SOLVED + "; 0 where neither level finds the result")
    coords = [_coord("wing", labels, "1", "the wing: its audit set, its place in it, the wing and its condition"),
              _coord("terms", LEVELS, "1", "polynomial terms per field of the level"),
              _coord("mode", np.arange(1, MODES + 1), "1", "in-vacuo mode")]
    ds = xr.Dataset(data, coords={name: (name, v, attrs) for name, v, attrs in coords})
    ds.attrs.update(tolerance=DEFAULT_TOLERANCE, step=STEP, start_terms=START_TERMS, max_terms=MAX_TERMS,
                    guard=ESTIMATE_GUARD)
    return finalize(ds, "The certificate on one discretization against the truth",
                    {"sets": {k: len(v) for k, v in sets.items()},
                     "calibration_seed": 2, "modes": MODES},
                    "For every wing of the flutter search's audit sets (the paper wing on a 5-degree ply-angle grid, "
                    "4 sweeps, 3 store combinations and both theories; the graphite-epoxy plate with a tip store; 1500 "
                    "random wings of the calibration's space), each refinement level's estimated relative change of "
                    "its natural frequencies, flutter speed and frequency and divergence speed to two more terms per "
                    "field (from the level alone, by the hierarchical enrichment) and the true change (by solving "
                    "the finer level), until two successive levels agree within the tolerance.")
