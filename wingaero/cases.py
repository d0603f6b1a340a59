"""Case files (TOML, SI units): loading with strict validation (the analysis is :mod:`wingaero.analysis`).

Every problem in a case file raises :class:`CaseError` whose message is one line
naming the key and what is allowed.
"""
from dataclasses import dataclass
from importlib import resources
import copy
import os
import tomllib

from .aerodynamics import Flow
from .atmosphere import SEA_LEVEL_SPEED_OF_SOUND, standard_atmosphere
from .checks import require_choice, require_folder, require_number, require_positive
from .convergence import DEFAULT_TOLERANCE, START_TERMS
from .galerkin import Discretization
from .materials import GRAPHITE_EPOXY, Material, Ply
from .section import BeamSection, LaminateSection
from .wing import Store, Wing

BUILTIN_MATERIALS = {"graphite-epoxy": GRAPHITE_EPOXY}


class CaseError(ValueError):
    """A case file that cannot be analysed; the message names the key."""


_TOP = {"title": False, "geometry": True, "section": True, "materials": False, "stores": False,
        "configurations": False, "flow": False, "solution": False, "paper": False}
_GEOMETRY = {"semispan": True, "chord": True, "sweep": False}
_BEAM = {"model": True, "bending_stiffness": True, "torsional_stiffness": True,
         "coupling_stiffness": False, "warping_stiffness": False, "mass_per_length": True,
         "elastic_axis": True, "center_of_gravity": True, "pitch_inertia": True, "warping": False}
_LAMINATE = {"model": True, "plies": True, "transverse_shear": False, "warping": False,
             "chordwise": False, "shear_correction": False}
_PLY = {"material": True, "angle": True, "thickness": True}
_MATERIAL = {"E1": True, "E2": True, "G12": True, "G13": True, "G23": False, "nu12": True, "density": True}
_STORE = {"position": True, "mass": False, "mass_ratio": False, "cg_offset": False, "radius_of_gyration": False}
_CONFIGURATION = {"name": True, "stores": False}
#: the paper's own conventions, for a case that reproduces it (read by wingaero.paper; analyze ignores them)
_PAPER = {"ply_angle_sense": True, "store_offset_reading": False}
_FLOW = {"density": False, "altitude": False, "speed_of_sound": False, "compressibility": False,
         "lift_curve_slope": False, "theodorsen": False, "aerodynamic_center": False, "swept_apparent_mass": False,
         "aerodynamics": False, "panels": False, "panel_tolerance": False}
#: the default ``flow.panel_tolerance``, the panel mesh's estimated relative error asked of every reported number
#: (three meshes, :data:`wingaero.lattice.PANEL_LEVELS`; the finest is reported, with a warning when its estimate
#: exceeds it)
DEFAULT_PANEL_TOLERANCE = 1e-3
#: the values of ``flow.compressibility``, none (default) or the Prandtl-Glauert lift-curve slope at each point's
#: own Mach number
COMPRESSIBILITY = ("none", "prandtl-glauert")
_SOLUTION = {"terms": False, "basis": False, "elements": False, "tolerance": False, "max_speed": False}


def _table(data, where, schema):
    if not isinstance(data, dict):
        raise CaseError(f"{where}: must be a table")
    for key in data:
        if key not in schema:
            shown = key if key.isprintable() and key else repr(key)  # keep the message on one line
            raise CaseError(f"{where + '.' if where else ''}{shown}: unknown key (allowed: {', '.join(schema)})")
    for key, required in schema.items():
        if required and key not in data:
            raise CaseError(f"{where + '.' if where else ''}{key}: required key is missing")
    return data


def _number(name, value):
    try:
        return require_number(name, value)
    except ValueError as err:
        raise CaseError(str(err)) from None


def _kwargs(data, where, schema, skip=()):
    return {k: _number(f"{where}.{k}", v) if not isinstance(v, str) else v
            for k, v in data.items() if k in schema and k not in skip}


def _material(name, materials):
    if name in materials:
        data = _table(materials[name], f"materials.{name}", _MATERIAL)
        kw = {k: _number(f"materials.{name}.{k}", v) for k, v in data.items()}
        kw.setdefault("G23", kw["G13"])
        try:
            return Material(**kw)
        except ValueError as err:
            raise CaseError(str(err).replace("material.", f"materials.{name}.")) from None
    if name in BUILTIN_MATERIALS:
        return BUILTIN_MATERIALS[name]
    known = sorted(set(materials) | set(BUILTIN_MATERIALS))
    raise CaseError(f"section.plies.material: unknown material {name!r} (defined: {', '.join(known)})")


def _section(data, materials):
    model = data.get("model")
    if model == "beam":
        _table(data, "section", _BEAM)
        kw = _kwargs(data, "section", _BEAM, skip=("model", "warping"))
        return BeamSection(**kw), data.get("warping", "free")
    if model == "laminate":
        _table(data, "section", _LAMINATE)
        plies = data["plies"]
        if not isinstance(plies, list) or not plies:
            raise CaseError("section.plies: must be a non-empty array of tables")
        stack = []
        for i, ply in enumerate(plies, 1):
            _table(ply, f"section.plies[{i}]", _PLY)
            if not isinstance(ply["material"], str):
                raise CaseError(f"section.plies[{i}].material: must be a material name")
            try:
                stack.append(Ply(_material(ply["material"], materials),
                                 _number(f"section.plies[{i}].angle", ply["angle"]),
                                 _number(f"section.plies[{i}].thickness", ply["thickness"])))
            except CaseError:
                raise
            except ValueError as err:
                raise CaseError(str(err).replace("ply.", f"section.plies[{i}].")) from None
        shear = data.get("transverse_shear", True)
        if not isinstance(shear, bool):
            raise CaseError(f"section.transverse_shear: must be true or false (got {shear!r})")
        extra = {k: data[k] for k in ("chordwise",) if k in data}
        if "shear_correction" in data:
            extra["shear_correction"] = _number("section.shear_correction", data["shear_correction"])
        return LaminateSection(tuple(stack), shear, **extra), data.get("warping", "free")
    raise CaseError(f"section.model: must be one of 'beam', 'laminate' (got {model!r})")


@dataclass(frozen=True)
class Air:
    """The free stream's state beyond its density (``flow.altitude``, ``flow.speed_of_sound``, ``flow.compressibility``).

    Parameters
    ----------
    altitude : float or None  geopotential altitude [m] of the 1976 standard atmosphere that gave the
        density, or None (``flow.density`` given, or its default)
    speed_of_sound : float  a [m/s]: ``flow.speed_of_sound``, else the standard's at ``altitude``, else at sea level
    compressibility : "none" | "prandtl-glauert"  see :data:`COMPRESSIBILITY`
    """

    altitude: object = None
    speed_of_sound: float = SEA_LEVEL_SPEED_OF_SOUND
    compressibility: str = "none"


def _flow(data):
    """The :class:`Flow`, the :class:`Air` and the panel tolerance of ``[flow]``."""
    kw = dict(_table(data, "flow", _FLOW))
    tolerance = _number("flow.panel_tolerance", kw.pop("panel_tolerance", DEFAULT_PANEL_TOLERANCE))
    if not 1e-6 <= tolerance <= 0.1:
        raise CaseError(f"flow.panel_tolerance: must be in [1e-6, 0.1] (got {tolerance:g})")
    if kw.get("aerodynamics", "strip") != "doublet-lattice":
        for key in ("panels", "panel_tolerance"):
            if key in data:
                raise CaseError(f"flow.{key}: only with flow.aerodynamics = 'doublet-lattice'")
    if "density" in kw and "altitude" in kw:
        raise CaseError("flow.density, flow.altitude: give one of them (the altitude sets the standard density)")
    for key in ("density", "aerodynamic_center", "altitude", "speed_of_sound"):
        if key in kw:
            kw[key] = _number(f"flow.{key}", kw[key])
    if "lift_curve_slope" in kw and not isinstance(kw["lift_curve_slope"], str):
        kw["lift_curve_slope"] = _number("flow.lift_curve_slope", kw["lift_curve_slope"])
    altitude = kw.pop("altitude", None)
    air = {}
    if altitude is not None:
        standard = standard_atmosphere(altitude)
        kw["density"] = standard["density"]
        air = {"altitude": altitude, "speed_of_sound": standard["speed_of_sound"]}
    if "speed_of_sound" in kw:
        air["speed_of_sound"] = require_positive("flow.speed_of_sound", kw.pop("speed_of_sound"), lo=1.0, hi=1e4)
    air["compressibility"] = require_choice("flow.compressibility", kw.pop("compressibility", "none"), COMPRESSIBILITY)
    return Flow(**kw), Air(**air), tolerance


def _stores(stores, where, wing):
    """The stores of ``[[<where>]]``; ``mass_ratio`` is a store's mass over the clean wing's."""
    if not isinstance(stores, list):
        raise CaseError(f"{where}: must be an array of tables ([[{where}]])")
    out = []
    for i, s in enumerate(stores, 1):
        name = f"{where}[{i}]"
        _table(s, name, _STORE)
        if ("mass" in s) == ("mass_ratio" in s):
            raise CaseError(f"{name}: give exactly one of mass [kg] and mass_ratio (store mass / wing mass)")
        kw = _kwargs(s, name, _STORE, skip=("mass_ratio",))
        if "mass_ratio" in s:
            ratio = _number(f"{name}.mass_ratio", s["mass_ratio"])
            if not 0 <= ratio <= 1e3:
                raise CaseError(f"{name}.mass_ratio: must be in [0, 1e3] (got {ratio:g})")
            kw["mass"] = ratio * wing.mass
        try:
            out.append(Store(**kw))
        except ValueError as err:
            raise CaseError(str(err).replace("stores.", f"{name}.")) from None
    return tuple(out)


def _configurations(data, wing, carried):
    """(name, wing) of each ``[[configurations]]``: its own stores and the top-level ones it carries."""
    if not isinstance(data, list):
        raise CaseError("configurations: must be an array of tables ([[configurations]])")
    out = {}
    for i, c in enumerate(data, 1):
        _table(c, f"configurations[{i}]", _CONFIGURATION)
        name = c["name"]
        if not isinstance(name, str) or not name.strip():
            raise CaseError(f"configurations[{i}].name: must be a non-empty string")
        if name in out:
            raise CaseError(f"configurations[{i}].name: {name!r} is already the name of another configuration")
        own = _stores(c.get("stores", []), f"configurations[{i}].stores", wing)
        out[name] = wing.with_(stores=carried + own)
    return tuple(out.items())


@dataclass(frozen=True)
class Case:
    """A parsed case file."""

    title: str
    wing: Wing
    flow: Flow
    discretization: Discretization
    max_speed: float = 1000.0
    tolerance: float = DEFAULT_TOLERANCE
    fixed_terms: bool = False  # solution.terms given: that discretization, with its error estimate
    configurations: tuple = ()  # (name, Wing) of each [[configurations]]
    air: Air = Air()
    panel_tolerance: float = DEFAULT_PANEL_TOLERANCE  # flow.panel_tolerance
    fixed_panels: bool = False  # flow.panels given: that lattice, not refined


def parse_case(data):
    """A :class:`Case` from the dictionary of a TOML document."""
    try:
        _table(data, "", _TOP)
        geometry = _table(data["geometry"], "geometry", _GEOMETRY)
        materials = data.get("materials", {})
        if not isinstance(materials, dict):
            raise CaseError("materials: must be a table of material tables")
        section, warping = _section(_table(data["section"], "section", dict.fromkeys({**_BEAM, **_LAMINATE}, False)),
                                    materials)
        clean = Wing(**_kwargs(geometry, "geometry", _GEOMETRY), section=section, warping=warping)
        wing = clean.with_(stores=_stores(data.get("stores", []), "stores", clean))
        configurations = _configurations(data.get("configurations", []), clean, wing.stores)
        paper = _table(data.get("paper", {"ply_angle_sense": "counter-clockwise"}), "paper", _PAPER)
        if paper["ply_angle_sense"] not in ("clockwise", "counter-clockwise"):
            raise CaseError(f"paper.ply_angle_sense: must be 'clockwise' or 'counter-clockwise' "
                            f"(got {paper['ply_angle_sense']!r})")
        if paper.get("store_offset_reading", "aft") not in ("aft", "ahead"):
            raise CaseError(f"paper.store_offset_reading: must be 'aft' or 'ahead' "
                            f"(got {paper['store_offset_reading']!r})")
        flow, air, panel_tolerance = _flow(data.get("flow", {}))
        solution = _table(data.get("solution", {}), "solution", _SOLUTION)
        fixed = "terms" in solution
        disc = Discretization(**{"terms": START_TERMS, **{k: v for k, v in solution.items()
                                                          if k in ("terms", "basis", "elements")}})
        max_speed = _number("solution.max_speed", solution.get("max_speed", 1000.0))
        if not 0 < max_speed <= 1e5:
            raise CaseError(f"solution.max_speed: must be in (0, 1e5] m/s (got {max_speed:g})")
        tolerance = _number("solution.tolerance", solution.get("tolerance", DEFAULT_TOLERANCE))
        if not 1e-12 <= tolerance <= 0.1:
            raise CaseError(f"solution.tolerance: must be in [1e-12, 0.1] (got {tolerance:g})")
        title = data.get("title", "untitled")
        if not isinstance(title, str):
            raise CaseError("title: must be a string")
        return Case(title, wing, flow, disc, max_speed, tolerance, fixed, configurations, air, panel_tolerance,
                    flow.panels is not None)
    except CaseError:
        raise
    except ValueError as err:
        raise CaseError(str(err)) from None
    except TypeError as err:  # a wrongly typed value reaching a constructor
        raise CaseError(f"case file: wrong value type ({err})") from None


#: largest case file read [bytes]; a case is a few kilobytes, anything near this is not one
MAX_CASE_BYTES = 1 << 20


#: the packaged example cases, by name (wingaero/examples/NAME.toml, also data/cases/ in a checkout);
#: paper-wing holds the assumed wing of the paper's figures, read by wingaero.paper; hollowell-plate a plate
#: tested in a wind tunnel (wingaero.studies.hollowell)
EXAMPLES = ("goland", "graphite-epoxy-plate", "hollowell-plate", "paper-wing")


def example(name):
    """The packaged example case file ``name`` (see :data:`EXAMPLES`)."""
    if name not in EXAMPLES:
        raise CaseError(f"{name}: no such case file or example (examples: {', '.join(EXAMPLES)})")
    return resources.files("wingaero") / "examples" / f"{name}.toml"


def load_case(path):
    """Read and validate a TOML case file, or a packaged example by name.

    Parameters
    ----------
    path : path-like or str
        The case file, or the name of a packaged example (:data:`EXAMPLES`: ``"goland"``, ...) when no
        file of that name exists.

    Returns
    -------
    Case
        The validated case: its wing with the stores, the flow, the solution settings and the store
        configurations.

    Raises
    ------
    CaseError
        A file that cannot be read or a key that is missing, unknown or out of range; its message is one
        line naming the path or the key.
    """
    return parse_case(read_case_data(path))


def assign(data, key, value):
    """A deep copy of the case dictionary ``data`` with the number at ``key`` set to ``value``."""
    out = copy.deepcopy(data)
    *path, last = key.split(".")
    node = out
    for part in path:
        node = node[int(part)] if isinstance(node, list) else node.setdefault(part, {})
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return out


def read_case_data(path):
    """The TOML document of a case file (or a packaged example by name) as a dictionary, not yet validated.

    Parameters
    ----------
    path : path-like or str
        The case file, or the name of a packaged example (:data:`EXAMPLES`) when no file of that name exists.

    Returns
    -------
    dict
        The TOML document (:func:`parse_case` validates it).

    Raises
    ------
    CaseError
        A missing, unreadable, empty, huge or non-UTF-8 file, a directory, or invalid TOML; one line naming the path.
    """
    if str(path) in EXAMPLES and not os.path.exists(path):
        path = example(str(path))
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_CASE_BYTES + 1)
    except FileNotFoundError:
        raise CaseError(f"{path}: no such file (examples by name: {', '.join(EXAMPLES)})") from None
    except IsADirectoryError:
        raise CaseError(f"{path}: is a directory, not a case file") from None
    except PermissionError:
        raise CaseError(f"{path}: not readable (permission denied)") from None
    except OSError as err:
        raise CaseError(f"{path}: cannot be read ({err.strerror or err})") from None
    if len(raw) > MAX_CASE_BYTES:
        raise CaseError(f"{path}: larger than {MAX_CASE_BYTES >> 20} MiB, not a case file")
    if not raw.strip():
        raise CaseError(f"{path}: empty file")
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise CaseError(f"{path}: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{path}: not valid TOML ({err})") from None
    return data


def output_folder(option, path):
    """``path`` of a file a command writes, its folder checked (:func:`wingaero.checks.require_folder`); else CaseError."""
    try:
        return require_folder(option, path)
    except ValueError as err:
        raise CaseError(str(err)) from None
