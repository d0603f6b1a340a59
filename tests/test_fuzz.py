"""Fuzzing the case-file loader and the command line with random and malformed TOML.

Every input must either succeed or fail with CaseError (exit status 2, one line);
never another exception, never a traceback, never a hang.
"""
import copy
import math
from pathlib import Path
import subprocess
import sys
import tomllib

from hypothesis import HealthCheck, given, settings, strategies as st

from wingaero.analysis import analyze
from wingaero.cases import CaseError, load_case, parse_case

ROOT = Path(__file__).resolve().parents[1]
CASES = [tomllib.loads((ROOT / "data/cases" / n).read_text()) for n in ("goland.toml", "graphite-epoxy-plate.toml")]


def dump(data, prefix=""):
    """A minimal TOML writer for the fuzzed documents (tables, arrays of tables, scalars)."""
    def scalar(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
        if isinstance(v, str):
            return '"' + v.encode("unicode_escape").decode("ascii").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(scalar(x) for x in v) + "]"
        return str(v)
    lines, tables = [], []
    for k, v in data.items():
        key = f'"{k}"'
        if isinstance(v, dict):
            tables.append((key, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for item in v:
                tables.append(("[" + key + "]", item))
        else:
            lines.append(f"{key} = {scalar(v)}")
    out = "\n".join(lines) + "\n"
    for key, table in tables:
        name = prefix + key if not key.startswith("[") else "[" + prefix + key[1:]
        header = f"[{name}]" if not key.startswith("[") else f"[{name}]"
        out += f"\n{header}\n" + dump(table, prefix=name.strip("[]") + ".")
    return out


values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30), st.booleans(),
    st.text(max_size=8), st.lists(st.floats(-10, 10), max_size=3), st.just({}),
    st.sampled_from([0, -1, 1e300, -1e300, 1e-300, 40, 41, 0.5, "2pi", "finite-span", "beam", "laminate"]))


def leaves(data, path=()):
    for k, v in data.items():
        if isinstance(v, dict):
            yield from leaves(v, path + (k,))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for i, item in enumerate(v):
                yield from leaves(item, path + (k, i))
        else:
            yield path + (k,)


@st.composite
def mutated(draw):
    doc = copy.deepcopy(draw(st.sampled_from(CASES)))
    for _ in range(draw(st.integers(1, 3))):
        paths = list(leaves(doc))
        path = draw(st.sampled_from(paths))
        parent = doc
        for p in path[:-1]:
            parent = parent[p]
        action = draw(st.sampled_from(["replace", "replace", "delete", "unknown", "drop-section"]))
        if action == "replace":
            parent[path[-1]] = draw(values)
        elif action == "delete":
            del parent[path[-1]]
        elif action == "unknown":
            parent[draw(st.text(min_size=1, max_size=6))] = draw(values)
        else:
            doc.pop(draw(st.sampled_from(sorted(doc))), None)
    return doc


FUZZ = settings(max_examples=300, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(mutated())
def test_parse_case_succeeds_or_names_a_key(doc):
    try:
        parse_case(doc)
    except CaseError as err:
        msg = str(err)
        assert "\n" not in msg and ":" in msg


@settings(max_examples=25, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_analyze_after_parse_never_raises_anything_else(doc):
    try:
        case = parse_case(doc)
    except CaseError:
        return
    try:
        res = analyze(case).to_json()
    except (FloatingPointError, ValueError) as err:  # the CLI turns these into exit status 2
        assert "\n" not in str(err)
        return
    assert all(math.isfinite(f) for f in res["natural_frequencies_hz"])


@FUZZ
@given(st.text(max_size=200))
def test_random_text_is_valid_toml_or_a_clear_error(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "case.toml"
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        load_case(path)
    except CaseError as err:
        assert "\n" not in str(err)


@settings(max_examples=12, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(mutated())
def test_cli_exits_0_or_2_with_one_line(tmp_path, doc):
    path = tmp_path / "case.toml"
    path.write_text(dump(doc))
    res = subprocess.run([sys.executable, "-m", "wingaero", "analyze", str(path), "--json"],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode in (0, 2), res.stderr
    assert "Traceback" not in res.stderr
    if res.returncode == 2:
        assert len(res.stderr.strip().splitlines()) == 1


def test_dump_round_trips_the_shipped_cases():
    for doc in CASES:
        assert tomllib.loads(dump(doc)) == doc
