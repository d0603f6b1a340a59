"""How thick must the paper's wing be for neglecting transverse shear to show?

The paper's headline is that the Kirchhoff limit visibly overestimates flutter and divergence
speeds. On the calibrated paper wing (t/c = 3 %) the excess is a fraction of a percent. This
study computes the Kirchhoff-over-shear excess (Kirchhoff / shear - 1) of the flutter speed,
the flutter frequency and the divergence speed on the calibrated wing against the thickness
ratio and the aspect ratio, at the ply angles of the landmark ``shear_effect``
(:data:`wingaero.landmarks.GRIDS`, the smallest excess over them, as the landmark takes it),
finds the thickness at which the flutter-speed excess reaches the landmark's
:data:`~wingaero.landmarks.VISIBLE`, and evaluates every landmark there: does a wing exist that
says what the paper says about shear and about everything else at once?
"""
from dataclasses import replace

import numpy as np
from scipy.optimize import brentq
import xarray as xr

from .. import landmarks as lm
from ..datasets import finalize
from ..convergence import in_blocks
from ..paper import load_paper_case
from .calibration import UNKNOWNS, case_point
from .common import _coord, _var, engine_map

THICKNESS = (0.02, 0.03, 0.045, 0.06, 0.08, 0.10, 0.12, 0.15, 0.20)
FAST_THICKNESS = (0.02, 0.06, 0.12, 0.20)
ASPECT = (3.5, 4.75, 6.0, 8.0)
#: the air densities of the calibration's grid, tried at the visible thickness
AIR = UNKNOWNS["air_density"].grid
#: the bracket [t/c] in which the visible thickness is sought (fixed, so that the root does not depend on the grid)
BRACKET = (0.02, 0.30)
#: absolute tolerance of the visible thickness ratio
XTOL = 1e-5


def wing_case(thickness_ratio, aspect_ratio, air_density=None, base=None):
    """The calibrated paper case with another thickness ratio, aspect ratio (and air density)."""
    base = base or load_paper_case()
    case = replace(base, thickness=thickness_ratio * base.chord, semispan=aspect_ratio * base.chord / 2)
    return case if air_density is None else replace(case, air_density=air_density)


def _curve(case, quantity, wings):
    """The certified ``quantity`` of each of ``wings`` (one ply-angle curve), each refinement continued from the wing
    before (:func:`wingaero.convergence.in_blocks`)."""
    return in_blocks(lambda wing, before: case.analysis(wing, (quantity,), start=before), wings)


def _ratio(kirchhoff, shear):
    return np.nan if kirchhoff is None or shear is None else kirchhoff / shear - 1


def _flutter_excess(case, modes=False):
    """Kirchhoff / shear - 1 of the flutter speed and frequency at each landmark ply angle, the largest error
    (and, with ``modes``, the critical branches of the shear model and of the Kirchhoff limit, 0: none)."""
    speed, freq, branch, error = [], [], [], 0.0
    for s, k in zip(*(_curve(case, "flutter", [case.wing(phi, shear=theory) for phi in lm.GRIDS["clean"]])
                      for theory in (True, False))):
        speed.append(_ratio(k.flutter.speed, s.flutter.speed))
        freq.append(_ratio(k.flutter.frequency, s.flutter.frequency))
        branch.append([r.flutter.mode or 0 for r in (s, k)])
        error = max(error, s.worst, k.worst)
    out = np.array(speed), np.array(freq), error
    return out + (np.array(branch, np.int16),) if modes else out


def smallest(excess):
    """The smallest excess over the ply angles where both theories have the result (NaN: at none)."""
    return float(np.nanmin(excess)) if np.isfinite(excess).any() else np.nan


def _grid_point(args):
    thickness_ratio, aspect_ratio = args
    case = wing_case(thickness_ratio, aspect_ratio)
    speed, freq, error, branch = _flutter_excess(case, modes=True)
    divergence = []
    for s, k in zip(*(_curve(case, "divergence", [case.wing(phi, shear=theory) for phi in lm.GRIDS["divergence"]])
                      for theory in (True, False))):
        divergence.append(_ratio(k.divergence.speed, s.divergence.speed))
        error = max([error, *(float(r.error.divergence_speed) for r in (s, k) if r.divergence.found)])
    return {"speed": speed, "frequency": freq, "divergence": np.array(divergence), "branch": branch, "error": error}


def _visible_point(aspect_ratio):
    """The smallest t/c in :data:`BRACKET` at which the flutter-speed excess reaches VISIBLE (NaN: none)."""
    errors = []

    def gap(t):
        speed, _, error = _flutter_excess(wing_case(t, aspect_ratio))
        errors.append(error)
        return smallest(speed) - lm.VISIBLE

    lo, hi = BRACKET
    if gap(lo) >= 0:
        return {"thickness": lo, "error": max(errors)}
    if gap(hi) < 0:
        return {"thickness": np.nan, "error": max(errors)}
    return {"thickness": brentq(gap, lo, hi, xtol=XTOL), "error": max(errors)}


def _landmark_point(case):
    clean, stores = lm.clean_curves(case), lm.store_curves(case)
    return {"landmarks": lm.evaluate(clean, stores), "error": max(clean["error"], stores["error"])}


def shear_thickness(fast=False, engine=None):
    """The dataset ``shear_thickness``: the Kirchhoff-over-shear excess against thickness and aspect ratio.

    Also the thickness ratio at which the excess becomes visible (:data:`wingaero.landmarks.VISIBLE`)
    and every landmark at it.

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
        The finalized CF-1.11 dataset (the relative excesses [-] of the Kirchhoff flutter and divergence speeds over ``thickness_ratio`` and ``aspect_ratio``, the visible thickness and its landmarks).
    """
    base = load_paper_case()
    calibrated = case_point(base)["aspect_ratio"]
    thickness = np.array(FAST_THICKNESS if fast else THICKNESS)
    aspect = np.array((calibrated,) if fast else ASPECT)
    air = np.array((base.air_density,) if fast else AIR)
    grid = [(t, a) for t in thickness for a in aspect]
    rows = engine_map(engine, _grid_point, grid, "shear thickness")
    visible = engine_map(engine, _visible_point, list(aspect), "visible thickness")
    cases = [(a, r, v["thickness"]) for a, v in zip(aspect, visible) for r in air if np.isfinite(v["thickness"])]
    marks = engine_map(engine, _landmark_point, [wing_case(t, a, r, base) for a, r, t in cases], "landmarks")

    shape = (thickness.size, aspect.size)
    names = [x.name for x in lm.LANDMARKS]
    value = np.full((aspect.size, air.size, len(names)), np.nan)
    mismatch = np.full_like(value, np.nan)
    for (a, r, _), m in zip(cases, marks):
        i, j = int(np.flatnonzero(aspect == a)[0]), int(np.flatnonzero(air == r)[0])
        value[i, j] = [m["landmarks"][n][0] for n in names]
        mismatch[i, j] = [m["landmarks"][n][1] for n in names]
    combined = {role: np.array([[lm.combined(dict(zip(names, mismatch[i, j])), role_names)
                                 if np.isfinite(mismatch[i, j]).all() else np.nan for j in range(air.size)]
                                for i in range(aspect.size)])
                for role, role_names in (("calibration", lm.CALIBRATION), ("held out", lm.HELD_OUT))}
    error = max(r["error"] for r in rows + visible + marks)
    cert = {"discretization_error": error, "comment": "NaN: at no landmark ply angle do both theories have the "
            "result below the search limit"}
    by = ("thickness_ratio", "aspect_ratio")

    def stack(key):
        return np.array([r[key] for r in rows]).reshape(shape + (-1,))

    excess = {key: stack(key) for key in ("speed", "frequency", "divergence")}
    at_visible = ("aspect_ratio", "air_density")
    no_wing = "NaN: no visible thickness at this aspect ratio in the bracket"
    data = {
        "flutter_speed_excess": _var(by, np.apply_along_axis(smallest, -1, excess["speed"]), "1",
                                     "Kirchhoff / shear - 1 of the flutter speed, smallest over the ply angles", **cert),
        "flutter_frequency_excess": _var(by, np.apply_along_axis(smallest, -1, excess["frequency"]), "1",
                                         "Kirchhoff / shear - 1 of the flutter frequency, smallest over the ply angles",
                                         **cert),
        "divergence_speed_excess": _var(by, np.apply_along_axis(smallest, -1, excess["divergence"]), "1",
                                        "Kirchhoff / shear - 1 of the divergence speed, smallest over the ply angles "
                                        "where both theories diverge", **cert),
        "flutter_speed_excess_by_ply_angle": _var(by + ("ply_angle",), excess["speed"], "1",
                                                  "Kirchhoff / shear - 1 of the flutter speed", **cert),
        "flutter_frequency_excess_by_ply_angle": _var(by + ("ply_angle",), excess["frequency"], "1",
                                                      "Kirchhoff / shear - 1 of the flutter frequency", **cert),
        "divergence_speed_excess_by_ply_angle": _var(by + ("divergence_ply_angle",), excess["divergence"], "1",
                                                     "Kirchhoff / shear - 1 of the divergence speed", **cert),
        "flutter_mode": _var(by + ("ply_angle", "theory"), np.array([r["branch"] for r in rows]).reshape(
            shape + (lm.GRIDS["clean"].size, 2)), "1", "critical branch, numbered by in-vacuo frequency (0: none)"),
        "visible_thickness": _var(("aspect_ratio",), [v["thickness"] for v in visible], "1",
                                  f"smallest t / c at which the flutter-speed excess reaches {lm.VISIBLE:g}",
                                  comment=no_wing, discretization_error=error, absolute_tolerance=XTOL),
        "landmark_value": _var(at_visible + ("landmark",), value, "1", "value of each landmark at the visible "
                               "thickness (units in wingaero.landmarks)", comment=f"{no_wing}, or the landmark's "
                               "event does not occur", discretization_error=error),
        "landmark_mismatch": _var(at_visible + ("landmark",), mismatch, "1", "mismatch of each landmark at the "
                                  "visible thickness (0: holds, 1: the edge of its words)", comment=no_wing,
                                  discretization_error=error),
        "calibration_mismatch": _var(at_visible, combined["calibration"], "1", "root mean square of the calibration "
                                     "landmarks' mismatches at the visible thickness", comment=no_wing),
        "held_out_mismatch": _var(at_visible, combined["held out"], "1", "root mean square of the held-out "
                                  "landmarks' mismatches at the visible thickness", comment=no_wing),
    }
    coords = {"thickness_ratio": _coord("thickness_ratio", thickness, "1", "ply thickness over chord t / c"),
              "aspect_ratio": _coord("aspect_ratio", aspect, "1", "aspect ratio 2 l / c"),
              "ply_angle": _coord("ply_angle", lm.GRIDS["clean"], "degree", "the paper's ply angle phi (landmark "
                                  "shear_effect's grid)"),
              "divergence_ply_angle": _coord("divergence_ply_angle", lm.GRIDS["divergence"], "degree",
                                             "the paper's ply angle phi (the divergence landmark's grid)"),
              "theory": _coord("theory", ["transverse shear", "Kirchhoff"], "1", "section theory"),
              "air_density": _coord("air_density", air, "kg m-3", "air density"),
              "landmark": _coord("landmark", names, "1", "the paper's statement (wingaero.landmarks)")}
    ds = xr.Dataset(data, coords=coords)
    i = int(np.flatnonzero(aspect == calibrated)[0])
    ds.attrs.update({"visible_thickness_ratio": float(visible[i]["thickness"]), "calibrated_aspect_ratio": calibrated,
                     "calibrated_thickness_ratio": case_point(base)["thickness_ratio"], "visible_excess": lm.VISIBLE,
                     "met_mismatch": lm.MET, "discretization_tolerance": base.tolerance,
                     "discretization_error_max": error, "discretization_converged": int(error <= base.tolerance)})
    params = {"paper_case": case_point(base), "bracket": BRACKET, "xtol": XTOL,
              "grids_deg": {k: lm.GRIDS[k].tolist() for k in ("clean", "divergence")}, "visible": lm.VISIBLE}
    return finalize(ds, "How thick must the paper's wing be? The Kirchhoff-over-shear excess", params,
                    "The excess of the Kirchhoff limit over the shear-deformable model (Kirchhoff / shear - 1) in "
                    "flutter speed, flutter frequency and divergence speed of the calibrated paper wing against its "
                    "thickness and aspect ratio, the thickness at which the flutter-speed excess becomes visible, "
                    "and the paper's landmarks evaluated there.")


def scaling_fit(ds, fit_range=(0.02, 0.06), ar_thickness=0.12):
    """The computed excess against the scaling law of the shear effect.

    The law is the book's (chapter "Derivation", section "How the shear effect scales with
    thickness").

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset ``shear_thickness``.
    fit_range : (float, float)
        The thickness ratios t/c [-] of the power-law fit.
    ar_thickness : float
        The thickness ratio [-] at which the aspect-ratio fit is made.

    Returns
    -------
    dict
        ``flutter_speed_excess``, ``flutter_frequency_excess``, ``divergence_speed_excess``: the
        exponent of t/c fitted (least squares in log–log) to each excess at the calibrated
        aspect ratio over ``fit_range``; ``flutter_speed_excess_whole``: that exponent over the
        whole range; ``epsilon_t_max``: ε_t = 12 D66 / (c² A44) of the thickest wing at φ = 0
        [-]; with three or more aspect ratios ``A``, ``B`` of the fit A + B / AR² of the
        flutter-speed excess at ``ar_thickness`` and ``ar_residual``, its largest residual over
        the largest excess [-].
    """
    cal = ds.sel(aspect_ratio=ds.attrs["calibrated_aspect_ratio"])
    t = cal.thickness_ratio.values
    inside = (t >= fit_range[0]) & (t <= fit_range[1])

    def exponent(y, mask):
        return float(np.polyfit(np.log(t[mask]), np.log(y[mask]), 1)[0])
    out = {name: exponent(cal[name].values, inside)
           for name in ("flutter_speed_excess", "flutter_frequency_excess", "divergence_speed_excess")}
    out["flutter_speed_excess_whole"] = exponent(cal.flutter_speed_excess.values, np.isfinite(t))
    out["fit_range"] = fit_range
    case = wing_case(float(t.max()), ds.attrs["calibrated_aspect_ratio"])
    D, A44, _ = case.wing(0.0).section.plate_stiffness()
    out["epsilon_t_max"] = float(12 * D[1, 1] / (case.chord**2 * A44))
    if ds.sizes["aspect_ratio"] >= 3:
        y = ds.flutter_speed_excess.sel(thickness_ratio=ar_thickness).values
        ar = ds.aspect_ratio.values
        (A, B), *_ = np.linalg.lstsq(np.column_stack([np.ones_like(ar), ar**-2.0]), y, rcond=None)
        out.update(A=float(A), B=float(B), ar_thickness=ar_thickness,
                   ar_residual=float(np.max(np.abs(A + B / ar**2 - y)) / np.max(np.abs(y))))
    return out
