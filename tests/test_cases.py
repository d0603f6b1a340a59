"""Case files (wingaero.cases): validation that names the field, dotted-key assignment, the examples."""
import copy
from pathlib import Path
import tomllib

import pytest

from wingaero.cases import EXAMPLES, CaseError, assign, load_case, parse_case, read_case_data
from wingaero.section import BeamSection
from wingaero.wing import Wing

from conftest import GOLAND

ROOT = Path(__file__).resolve().parents[1]


def goland():
    return read_case_data("goland")


def plate():
    return read_case_data("graphite-epoxy-plate")


def without(data, path):
    """A deep copy of ``data`` with the key at ``path`` (a tuple of keys and list indices) removed."""
    out = copy.deepcopy(data)
    node = out
    for part in path[:-1]:
        node = node[part]
    del node[path[-1]]
    return out


def error(data):
    """The one-line message with which ``parse_case`` refuses ``data``."""
    with pytest.raises(CaseError) as info:
        parse_case(data)
    message = str(info.value)
    assert "\n" not in message
    return message


def with_store(data, **store):
    return {**copy.deepcopy(data), "stores": [store]}


# --- a missing required key is named -----------------------------------------------------------------------

REQUIRED_BEAM = [("geometry",), ("section",), ("geometry", "semispan"), ("geometry", "chord"), ("section", "model"),
                 *[("section", k) for k in ("bending_stiffness", "torsional_stiffness", "mass_per_length",
                                             "elastic_axis", "center_of_gravity", "pitch_inertia")]]
REQUIRED_LAMINATE = [("section", "plies"), *[("section", "plies", 0, k) for k in ("material", "angle", "thickness")],
                     *[("materials", "graphite-epoxy", k) for k in ("E1", "E2", "G12", "G13", "nu12", "density")]]


def dotted(path):
    """The field's name as messages spell it: list entries numbered from 1 in brackets."""
    out = ""
    for part in path:
        out += f"[{part + 1}]" if isinstance(part, int) else ("." if out else "") + part
    return out


@pytest.mark.parametrize("path", REQUIRED_BEAM + REQUIRED_LAMINATE, ids=dotted)
def test_each_missing_required_key_is_named(path):
    data = goland() if path in REQUIRED_BEAM else plate()
    message = error(without(data, path))
    assert message.startswith(dotted(path) + ":"), message
    if path != ("section", "model"):  # a missing model is one of the allowed models not given
        assert "required key is missing" in message


def test_required_keys_of_stores_configurations_and_paper_are_named():
    assert error(with_store(goland(), mass=10.0)).startswith("stores[1].position:")
    assert error(with_store(goland(), position=0.5)).startswith("stores[1]: give exactly one of mass")
    assert error({**goland(), "configurations": [{"stores": []}]}).startswith("configurations[1].name:")
    assert error({**goland(), "paper": {"store_offset_reading": "aft"}}).startswith("paper.ply_angle_sense:")


# --- a value out of its range is named with the range -----------------------------------------------------

OUT_OF_RANGE = [  # (key, value, the documented range as the message writes it)
    ("geometry.sweep", 90.0, "(-90, 90)"),
    ("geometry.sweep", -90.0, "(-90, 90)"),
    ("geometry.semispan", 0.0, "[0.001, 10000]"),
    ("geometry.chord", 2e3, "[0.0001, 1000]"),
    ("section.elastic_axis", 1.5, "[0, 1]"),
    ("section.center_of_gravity", -0.1, "[0, 1]"),
    ("section.mass_per_length", 0.0, "(0, 1e+07]"),
    ("section.coupling_stiffness", 4e6, "(-3.10532e+06, 3.10532e+06)"),  # |K| < sqrt(EI GJ) = 3.105e6 N m^2
    ("solution.terms", 0, "[1, 40]"),
    ("solution.terms", 41, "[1, 40]"),
    ("solution.tolerance", 0.5, "[1e-12, 0.1]"),
    ("solution.tolerance", 0.0, "[1e-12, 0.1]"),
    ("solution.max_speed", 0.0, "(0, 1e5] m/s"),
    ("flow.density", -1.0, "[0, 10000]"),
    ("flow.speed_of_sound", 0.5, "[1, 10000]"),
]


@pytest.mark.parametrize("key, value, allowed", OUT_OF_RANGE, ids=[f"{k}={v:g}" for k, v, _ in OUT_OF_RANGE])
def test_a_value_out_of_range_names_the_field_and_the_range(key, value, allowed):
    message = error(assign(goland(), key, value))
    assert message.startswith(f"{key}: must be in {allowed}"), message


@pytest.mark.parametrize("store, field, allowed", [
    (dict(position=1.5, mass=1.0), "position", "[0, 1]"),
    (dict(position=0.0, mass=1.0), "position", "(0, 1]"),
    (dict(position=0.5, mass=-1.0), "mass", "[0, 1e+09]"),
    (dict(position=0.5, mass_ratio=2e3), "mass_ratio", "[0, 1e3]"),
    (dict(position=0.5, mass=1.0, cg_offset=9.0), "cg_offset", "[-5, 5]"),
], ids=lambda x: x if isinstance(x, str) else None)
def test_a_store_out_of_range_names_its_entry_and_the_range(store, field, allowed):
    message = error(with_store(goland(), **store))
    assert message.startswith(f"stores[1].{field}: must be in {allowed}"), message


def test_a_laminate_out_of_range_names_the_ply_and_the_material():
    assert error(assign(plate(), "section.plies.0.thickness", 0.0)).startswith("section.plies[1].thickness: must be in")
    assert error(assign(plate(), "materials.graphite-epoxy.E1", -1.0)).startswith(
        "materials.graphite-epoxy.E1: must be in")


def test_a_pitch_inertia_below_the_parallel_axis_bound_names_the_bound():
    """I_theta > m (x_cg - x_ea)^2 c^2 = 35.71 (0.1 x 1.8288)^2 = 1.194 kg m for Goland's section."""
    message = error(assign(goland(), "section.pitch_inertia", 1.0))
    assert message.startswith("section.pitch_inertia:") and "1.194" in message


# --- unknown keys are refused, at every level ---------------------------------------------------------------

UNKNOWN = [((), "mach"), (("geometry",), "span"), (("section",), "stiffness"), (("flow",), "mach"),
           (("solution",), "method")]


@pytest.mark.parametrize("where, key", UNKNOWN, ids=[".".join((*w, k)) for w, k in UNKNOWN])
def test_an_unknown_key_is_refused_naming_it_and_the_allowed_keys(where, key):
    data = goland()
    node = data
    for part in where:
        node = node[part]
    node[key] = 1.0
    message = error(data)
    assert message.startswith(".".join((*where, key)) + ": unknown key (allowed: "), message


def test_unknown_keys_in_plies_materials_stores_configurations_and_paper_are_refused():
    data = plate()
    data["section"]["plies"][0]["colour"] = "black"
    assert error(data).startswith("section.plies[1].colour: unknown key")
    data = plate()
    data["materials"]["graphite-epoxy"]["E3"] = 1e9
    assert error(data).startswith("materials.graphite-epoxy.E3: unknown key")
    assert error(with_store(goland(), position=0.5, mass=1.0, drag=0.1)).startswith("stores[1].drag: unknown key")
    assert error({**goland(), "configurations": [{"name": "a", "colour": 1}]}).startswith(
        "configurations[1].colour: unknown key")
    assert error({**goland(), "paper": {"ply_angle_sense": "clockwise", "year": 2000}}).startswith(
        "paper.year: unknown key")


# --- bad values written in a case file (the replacements of goland.toml's text) -----------------------------

GOLAND_TEXT = (ROOT / "data" / "cases" / "goland.toml").read_text()

TEXT_ERRORS = [  # (text in goland.toml, its replacement, the field the message names)
    ("bending_stiffness = 9.77e6", "bending_stiffness = -9.77e6", "section.bending_stiffness"),
    ("bending_stiffness = 9.77e6", "bending_stiffness = 0", "section.bending_stiffness"),
    ("mass_per_length = 35.71", "mass_per_length = 0.0", "section.mass_per_length"),
    ("chord = 1.8288", "chord = -1.0", "geometry.chord"),
    ("semispan = 6.096", "semispan = 0.0", "geometry.semispan"),
    ("sweep = 0.0", "sweep = 90.0", "geometry.sweep"),
    ("sweep = 0.0", "sweep = -120.0", "geometry.sweep"),
    ("[solution]", "[solution]\nterms = 0", "solution.terms"),
    ("[solution]", "[solution]\nterms = 2.5", "solution.terms"),
    ("tolerance = 1e-6", "tolerance = 0.5", "solution.tolerance"),
    ("tolerance = 1e-6", "tolerance = 0", "solution.tolerance"),
    ('elements = "stores"', 'elements = "many"', "solution.elements"),
    ('elements = "stores"', 'elements = "stores"\nbasis = "monomial"', "solution.basis"),
    ('theodorsen = "exact"', 'theodorsen = "approx"', "flow.theodorsen"),
    ('model = "beam"', 'model = "shell"', "section.model"),
    ('warping = "free"', 'warping = "partial"', "section.warping"),
    ("density = 1.225", "density = nan", "flow.density"),
    ("density = 1.225", "density = inf", "flow.density"),
    ('lift_curve_slope = "2pi"', 'lift_curve_slope = "3pi"', "flow.lift_curve_slope"),
    ("[flow]", "[flow]\nmach = 0.5", "flow.mach"),
    ("[geometry]", "[geometry]\nspan = 3", "geometry.span"),
    ("sweep = 0.0", 'sweep = "fast"', "geometry.sweep"),
    ("[solution]", "[[stores]]\nposition = 1.5\nmass = 10.0\n[solution]", "stores[1].position"),
    ("[solution]", "[[stores]]\nposition = 0.0\nmass = 10.0\n[solution]", "stores[1].position"),
    ("[solution]", "[[stores]]\nposition = 0.5\nmass = -1.0\n[solution]", "stores[1].mass"),
    ("[solution]", "[[stores]]\nmass = 1.0\n[solution]", "stores[1].position"),
    ("[solution]", "[[stores]]\nposition = 0.5\n[solution]", "stores[1]: give exactly one of mass"),
    ("[solution]", "[[stores]]\nposition = 0.5\nmass = 1.0\nmass_ratio = 0.1\n[solution]", "stores[1]: give exactly one"),
    ("[solution]", "[[stores]]\nposition = 0.5\nmass_ratio = -0.1\n[solution]", "stores[1].mass_ratio"),
    ("[solution]", "[[configurations]]\nstores = []\n[solution]", "configurations[1].name"),
    ("[solution]", '[[configurations]]\nname = "a"\n[[configurations]]\nname = "a"\n[solution]', "configurations[2].name"),
    ("[solution]", '[[configurations]]\nname = "a"\n[[configurations.stores]]\nposition = 2.0\nmass = 1.0\n[solution]',
     "configurations[1].stores[1].position"),
    ("[solution]", '[paper]\nply_angle_sense = "up"\n[solution]', "paper.ply_angle_sense"),
]



@pytest.mark.parametrize("old,new,key", TEXT_ERRORS, ids=[b[2] + ":" + b[1].split("\n")[-1][:20] for b in TEXT_ERRORS])
def test_a_bad_case_file_is_refused_in_one_line_naming_the_key(old, new, key):
    assert old in GOLAND_TEXT
    assert key in error(tomllib.loads(GOLAND_TEXT.replace(old, new, 1)))


# --- assign: the dotted keys of sweep and tailor -------------------------------------------------------------

def test_assign_sets_tables_list_entries_and_missing_tables_on_a_copy():
    data = plate()
    original = copy.deepcopy(data)
    changed = assign(data, "section.plies.0.angle", -15.0)
    assert changed["section"]["plies"][0]["angle"] == -15.0 and data == original
    assert parse_case(changed).wing.section.plies[0].angle == -15.0
    assert parse_case(assign(data, "geometry.sweep", 20.0)).wing.sweep == 20.0
    bare = without(data, ("solution",))
    assert assign(bare, "solution.terms", 6)["solution"] == {"terms": 6}
    stored = assign(with_store(data, position=1.0, mass=5.0), "stores.0.position", 0.5)
    assert parse_case(stored).wing.stores[0].position == 0.5


# --- the examples ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", EXAMPLES)
def test_every_example_loads_by_name_and_is_the_checkouts_case_file(name):
    assert load_case(name) == load_case(ROOT / "data" / "cases" / f"{name}.toml")


def test_goland_example_is_goland_s_wing():
    """Reference README section 1, in SI (conftest.GOLAND)."""
    case = load_case("goland")
    assert case.wing == Wing(6.096, 1.8288, BeamSection(**GOLAND))
    assert case.flow.density == 1.225 and case.max_speed == 400.0 and case.tolerance == 1e-6
    assert not case.fixed_terms and case.configurations == ()
