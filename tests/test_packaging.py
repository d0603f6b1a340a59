"""Every import is declared, and the lock and the conda environment agree with pyproject.toml."""
import ast
from importlib import metadata
from pathlib import Path
import re
import sys
import tomllib

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _name(requirement):
    return re.split(r"[\s\[<>=!~;]", requirement, maxsplit=1)[0].lower().replace("_", "-")


def _declared():
    project = PYPROJECT["project"]
    names = {_name(r) for r in project["dependencies"]}
    for extra in project["optional-dependencies"].values():
        names |= {_name(r) for r in extra}
    return names


def _imports(path):
    return _imports_of_source(path.read_text())


def _code_cells(md):
    return "\n".join(re.findall(r"```\{code-cell\}[^\n]*\n(.*?)```", md, flags=re.S))


def test_every_third_party_import_is_declared():
    """A module imported by the package, the tests, the benchmarks or a chapter belongs to a declared
    distribution (dependencies or an extra), not merely to whatever this environment happens to hold."""
    sources = [*ROOT.glob("wingaero/**/*.py"), *ROOT.glob("tests/*.py"), *ROOT.glob("benchmarks/*.py")]
    modules = {m for p in sources for m in _imports(p)}
    for chapter in ROOT.glob("book/*.md"):
        modules |= set(_imports_of_text(_code_cells(chapter.read_text())))
    owners = metadata.packages_distributions()
    declared = _declared() | {"wingaero"}
    undeclared = {}
    for module in modules - set(sys.stdlib_module_names) - {"wingaero", "conftest", "__future__"}:
        dists = {d.lower().replace("_", "-") for d in owners.get(module, [])}
        if not dists & declared:
            undeclared[module] = sorted(dists) or ["not installed"]
    assert not undeclared, f"imported but not declared in pyproject.toml: {undeclared}"


def _imports_of_text(text):
    """Modules of the import statements of a chapter's code cells (one-line statements)."""
    for line in text.splitlines():
        line = line.strip()
        if line.startswith(("import ", "from ")) and not line.endswith(("(", "\\")):
            yield from _imports_of_source(line)


def _imports_of_source(source):
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            yield from (a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module.split(".")[0]


def test_the_lock_pins_every_declared_requirement():
    """requirements.txt is compiled from pyproject.toml (command in its header): each declared
    distribution is pinned there with ==."""
    lock = (ROOT / "requirements.txt").read_text()
    assert "uv pip compile pyproject.toml" in lock.splitlines()[1]
    pinned = {_name(line) for line in lock.splitlines() if "==" in line and not line.startswith((" ", "#"))}
    assert _declared() - pinned == set()


def test_the_conda_environment_installs_the_lock():
    env = (ROOT / "environment.yml").read_text()
    assert "-r requirements.txt" in env and "python=3.11" in env
    assert PYPROJECT["project"]["license"] == "MIT"  # an SPDX expression


def test_no_import_cycle_inside_the_package():
    """The package's modules import one way: no module reaches itself through relative imports
    (those inside functions included), and the parallel engine imports nothing of the package."""
    modules = {}
    for path in (ROOT / "wingaero").rglob("*.py"):
        parts = path.relative_to(ROOT).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
                targets |= {t for t in [target, *(f"{target}.{a.name}" for a in node.names)] if t in modules} - {name}
        graph[name] = targets
    assert graph["wingaero.engine"] == set()

    def reaches(start, goal, seen):
        return any(t == goal or (t not in seen and not seen.add(t) and reaches(t, goal, seen)) for t in graph[start])
    cyclic = [name for name in graph if reaches(name, name, set())]
    assert not cyclic, f"import cycles through {cyclic}"
