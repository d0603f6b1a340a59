"""The library behind ``wingaero sweep`` (its command line is in :mod:`wingaero.cli`): the results of ``analyze`` over a grid of any numbers of a case file.

Each ``--vary KEY=SPEC`` names a number of the case file by its dotted path (list
entries by index: ``section.plies.0.angle``, ``stores.1.position``) and the values it
takes (``START:STOP:STEP`` with STOP included, or ``V1,V2,...``); the grid is their
product, one dimension each. Every grid point is a case file of its own, validated before
anything is computed, and analysed like ``wingaero analyze`` (certified to
``solution.tolerance``); a case with ``[[configurations]]`` adds a ``configuration``
dimension. The points run on a :class:`wingaero.engine.Engine`.
"""
import math
import re

import numpy as np
import xarray as xr

from .analysis import analyze
from .cases import CaseError, assign, parse_case
from .convergence import blocks, in_turn
from .datasets import aerodynamics_attributes, finalize
from .derivatives import flutter_derivatives
from .engine import Engine
from .schema import NONE_BELOW_LIMIT, collect, variable

#: units of the numbers a case file holds, by their key's last component ("1" for dimensionless)
UNITS = {"semispan": "m", "chord": "m", "sweep": "degree", "angle": "degree", "thickness": "m",
         "position": "1", "mass": "kg", "mass_ratio": "1", "cg_offset": "1", "radius_of_gyration": "m",
         "density": "kg m-3", "aerodynamic_center": "1", "lift_curve_slope": "rad-1",
         "bending_stiffness": "N m2", "torsional_stiffness": "N m2", "coupling_stiffness": "N m2",
         "warping_stiffness": "N m4", "mass_per_length": "kg m-1", "pitch_inertia": "kg m",
         "elastic_axis": "1", "center_of_gravity": "1", "shear_correction": "1", "E1": "Pa", "E2": "Pa",
         "G12": "Pa", "G13": "Pa", "G23": "Pa", "nu12": "1", "max_speed": "m s-1", "tolerance": "1",
         "altitude": "m", "speed_of_sound": "m s-1"}
#: optional numbers a sweep may set although the case file leaves them at their default
OPTIONAL = {"geometry": ("sweep",), "flow": ("density", "altitude", "speed_of_sound", "aerodynamic_center"),
            "solution": ("max_speed",)}
#: most grid points of one sweep
MAX_POINTS = 1_000_000


def numeric_keys(data):
    """Every number of a case file by its dotted path, with the optional ones of :data:`OPTIONAL`."""
    keys = []

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, path + [str(k)])
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, path + [str(i)])
        elif isinstance(node, (int, float)) and not isinstance(node, bool):
            keys.append(".".join(path))
    walk(data, [])
    for table, names in OPTIONAL.items():
        keys += [f"{table}.{n}" for n in names if f"{table}.{n}" not in keys]
    return keys


def parse_values(spec, key):
    """The values of ``START:STOP:STEP`` (STOP included when the steps reach it) or ``V1,V2,...``."""
    try:
        if ":" in spec:
            start, stop, step = (float(x) for x in spec.split(":"))
            if not all(math.isfinite(x) for x in (start, stop, step)) or step == 0 or (stop - start) / step < 0:
                raise ValueError
            count = math.floor((stop - start) / step * (1 + 1e-12) + 1e-9) + 1
            if count > MAX_POINTS:
                raise CaseError(f"--vary {key}: {count} values, more than {MAX_POINTS}")
            values = start + step * np.arange(count)
        else:
            values = np.array([float(x) for x in spec.split(",")])
            if not np.all(np.isfinite(values)):
                raise ValueError
    except ValueError:
        raise CaseError(f"--vary {key}: values must be START:STOP:STEP (a non-zero STEP towards STOP) or "
                        f"V1,V2,... of finite numbers (got {spec!r})") from None
    if np.unique(values).size != values.size:
        raise CaseError(f"--vary {key}: a value is repeated")
    return np.round(values, 12)


def parse_vary(text, data):
    """(key, values) of one ``--vary KEY=SPEC``, the key checked against the case file's numbers."""
    key, sep, spec = text.partition("=")
    key = key.strip()
    allowed = numeric_keys(data)
    if not sep or key not in allowed:
        shown = key if sep else text
        raise CaseError(f"--vary {shown}: not a number of this case file (allowed keys: {', '.join(allowed)})")
    return key, parse_values(spec.strip(), key)


def dimension(key):
    """The dataset dimension of a varied key: its path with dots (and anything else) as underscores."""
    return re.sub(r"\W", "_", key)


def _block(args):
    """``analyze`` of consecutive grid points (a top-level function, for the process pool), each continued from the one
    before when ``continuation``, and with ``keys`` the flutter point's derivatives with respect to them
    (:func:`wingaero.derivatives.flutter_derivatives`)."""
    cases, frequencies, keys, continuation = args
    results = in_turn(lambda data, start: analyze(parse_case(data), frequencies, start=start), cases, continuation)
    out = []
    for data, result in zip(cases, results):
        point = result.to_json()  # what `wingaero analyze --json` prints: light to send between processes
        if keys:
            case = parse_case(data)
            names = [n for n, _ in case.configurations] or [None]
            point["derivatives"] = {n: flutter_derivatives(data, keys, n, case.tolerance) for n in names}
        out.append(point)
    return out


def grid_cases(data, varies):
    """Every grid point's case dictionary, in C order, each validated (a bad one raises CaseError)."""
    shape = tuple(v.size for _, v in varies)
    if math.prod(shape) > MAX_POINTS:
        raise CaseError(f"--vary: {math.prod(shape)} grid points, more than {MAX_POINTS}")
    cases = []
    for index in np.ndindex(*shape):
        point = data
        for (key, values), i in zip(varies, index):
            point = assign(point, key, float(values[i]))
        try:
            parse_case(point)
        except CaseError as err:
            where = ", ".join(f"{k} = {v[i]:g}" for (k, v), i in zip(varies, index))
            raise CaseError(f"--vary: at {where}: {err}") from None
        cases.append(point)
    return cases


def sweep(data, varies, engine=None, frequencies=3, sensitivities=False, continuation=True):
    """The results of :func:`wingaero.cases.analyze` over a grid of case-file numbers.

    Parameters
    ----------
    data : dict
        The case file's dictionary (:func:`wingaero.cases.read_case_data`).
    varies : list of (str, numpy.ndarray)
        (dotted key, values) per grid dimension, as :func:`parse_vary` returns them
        (``("section.plies.0.angle", numpy.arange(-90, 91))``); a key's values in its unit in
        the case file (degrees for angles).
    engine : wingaero.engine.Engine, optional
        Where the points run; local processes on every core by default.
    frequencies : int
        Natural frequencies kept per point.
    sensitivities : bool
        Add the flutter speed's and frequency's derivatives with respect to every varied key
        at every point (:func:`wingaero.derivatives.flutter_derivatives`).
    continuation : bool
        Start each point's refinement from the discretization certified at the point before, within
        fixed blocks of :data:`wingaero.convergence.BLOCK` points (False: every point from ``START_TERMS``). Either way every
        number is certified to ``solution.tolerance``; the two differ by about that at most.

    Returns
    -------
    xarray.Dataset
        CF-1.11, one dimension per varied key (the key with dots as underscores), plus
        ``configuration`` and ``mode``; the variables the README lists (``flutter_speed``
        [m/s], ``natural_frequency`` [Hz], ...) and, with ``sensitivities``,
        ``flutter_speed_derivative_<dimension>`` [m/s per unit of the key] and
        ``flutter_frequency_derivative_<dimension>`` [Hz per unit].

    Raises
    ------
    wingaero.cases.CaseError
        When a grid point is not a valid case (the message names the key and the point) or
        the grid is too large.
    """
    cases = grid_cases(data, varies)
    keys = [k for k, _ in varies] if sensitivities else None
    results = [r for block in (engine or Engine()).map(_block, [(b, frequencies, keys, continuation) for b in blocks(cases)],
                                                        "sweep") for r in block]
    shape = tuple(v.size for _, v in varies)
    dims = tuple(dimension(k) for k, _ in varies)
    names = list(results[0].get("configurations", {}))
    rows = [[r["configurations"][n] for n in names] for r in results] if names else [[r] for r in results]
    if sensitivities:
        for r, row in zip(results, rows):
            for name, res in zip(names or [None], row):
                res["derivatives"] = r["derivatives"][name]
    ds = _dataset(rows, shape, dims, frequencies, names)
    for (key, values), dim in zip(varies, dims):
        unit = UNITS.get(key.split(".")[-1], "1")
        ds.coords[dim] = (dim, values, {"units": unit, "long_name": key, "case_key": key})
        if sensitivities:
            per = "" if unit == "1" else f" ({unit})-1"
            for name, result_unit, long_name in (("flutter_speed", "m s-1", "flutter speed"),
                                                 ("flutter_frequency", "Hz", "flutter frequency")):
                values_ = np.array([[np.nan if r["derivatives"] is None else r["derivatives"][key][name]
                                     for r in row] for row in rows], float).reshape(ds.flutter_speed.shape)
                methods = {r["derivatives"][key]["method"] for row in rows for r in row if r["derivatives"]}
                ds[f"{name}_derivative_{dim}"] = (ds.flutter_speed.dims, values_, {
                    "units": f"{result_unit}{per}", "long_name": f"d({long_name}) / d({key})",
                    "comment": "by " + " and ".join(sorted(methods)) + " (wingaero.derivatives); NaN without flutter"})
    ds.attrs.update(aerodynamics_attributes(r for row in rows for r in row))
    title = results[0]["title"]
    return finalize(ds, f"Sweep of {title!r}: " + ", ".join(k for k, _ in varies),
                    {"case": data, "vary": {k: v.tolist() for k, v in varies}},
                    f"Natural frequencies, divergence and flutter of the case {title!r} (certified, "
                    f"wingaero sweep) over " + " x ".join(f"{v.size} values of {k}" for k, v in varies) + ".")


def _dataset(rows, shape, dims, frequencies, names):
    """Variables from the per-point (per-configuration) result dicts."""
    tail = ("configuration",) if names else ()
    full = shape + ((len(names),) if names else ())

    flat = [r for row in rows for r in row]

    def values(key, dtype=float):
        return collect(flat, key, full, dtype)

    def var(values, units, long_name, **extra):
        return (dims + tail, values, {"units": units, "long_name": long_name, **extra})

    def quantity(name, values, **extra):
        return variable(name, dims + tail, values, **extra)

    speed = values("flutter_speed_m_s")
    divergence = values("divergence_speed_m_s")
    mode = values(lambda r: r["flutter_mode"] or 0, np.int16)
    freq = np.array([[(r["natural_frequencies_hz"] + [np.nan] * frequencies)[:frequencies] for r in row]
                     for row in rows], float).reshape(full + (frequencies,))
    worst = values(lambda r: max((x if x is not None else np.inf)
                                  for e in r["discretization_error"].values()
                                  for x in (e if isinstance(e, list) else [e])))
    none = NONE_BELOW_LIMIT
    flags = dict(flag_values=np.int8([0, 1]))
    variables = {
        "natural_frequency": variable("natural_frequency", dims + tail + ("mode",), freq),
        "divergence_speed": quantity("divergence_speed", divergence, comment=none),
        "divergence_dynamic_pressure": quantity("divergence_dynamic_pressure",
                                                values("divergence_dynamic_pressure_pa"), comment=none),
        "flutter_speed": quantity("flutter_speed", speed, comment=none),
        "flutter_frequency": quantity("flutter_frequency", values("flutter_frequency_hz"), comment=none),
        "flutter_reduced_frequency": quantity("flutter_reduced_frequency",
                                              values("flutter_reduced_frequency"), comment=none),
        "flutter_speed_pk": quantity("flutter_speed_pk", values("flutter_speed_pk_m_s"), comment=none),
        "flutter_mode": quantity("flutter_mode", mode),
        "flutter_mode_label": var(values(lambda r: r["flutter_mode_label"] or "", str), "1",
                                  "name of the critical branch's in-vacuo mode (wingaero.modes; empty: none)"),
        "mode_label": (dims + tail + ("mode",), np.array([[(r["mode_labels"] + [""] * frequencies)[:frequencies]
                                                          for r in row] for row in rows], str).reshape(full + (frequencies,)),
                       {"units": "1", "long_name": "name of the in-vacuo mode (wingaero.modes)"}),
        "has_flutter": quantity("has_flutter", mode > 0),
        "has_divergence": quantity("has_divergence", np.isfinite(divergence)),
        "flutter_mach": var(values("flutter_mach"), "1", "flutter Mach number V_F / a",
                            comment=none),
        "flutter_equivalent_airspeed": var(values("flutter_equivalent_airspeed_m_s"), "m s-1",
                                           "flutter equivalent airspeed V_F sqrt(rho / 1.225 kg m-3)", comment=none),
        "divergence_mach": var(values("divergence_mach"), "1", "divergence Mach number V_D / a",
                               comment=none),
        "divergence_equivalent_airspeed": var(values("divergence_equivalent_airspeed_m_s"), "m s-1",
                                              "divergence equivalent airspeed V_D sqrt(rho / 1.225 kg m-3)", comment=none),
        "air_density": var(values(lambda r: r["density_kg_m3"]), "kg m-3", "air density of the point"),
        "speed_of_sound": var(values(lambda r: r["speed_of_sound_m_s"]), "m s-1", "speed of sound of the point"),
        "search_limit": var(values(lambda r: r["flutter_search_limit_m_s"]), "m s-1",
                            "flutter and divergence search limit (solution.max_speed)"),
        "discretization_error": var(worst, "1", "largest estimated relative discretization error of the point's "
                                    "results (inf: a result found by one discretization only)"),
        "discretization_terms": var(values(lambda r: r["discretization"]["terms"], np.int16), "1",
                                    "polynomial terms per field (per element) of the results"),
        "discretization_converged": var(values(lambda r: r["discretization"]["converged"], np.int8), "1",
                                        "1 where every result met solution.tolerance",
                                        flag_meanings="tolerance_not_met tolerance_met", **flags),
    }
    coords = {"mode": ("mode", np.arange(1, frequencies + 1), {"units": "1", "long_name": "mode number, by frequency"})}
    if names:
        coords["configuration"] = ("configuration", names, {"units": "1", "long_name": "store configuration"})
    return xr.Dataset(variables, coords=coords)
