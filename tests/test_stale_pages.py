"""The book's rebuild (book/_ext/stale_pages.py): a page is executed again when a file it depends on
changed, and only then. A tiny Sphinx project with the same extension and myst-nb: one notebook page
printing a number from a module beside it. And ``make chapter`` (book/_ext/chapter.py) refuses a name
that is not a chapter, listing the chapters."""
import importlib.util
import os
from pathlib import Path
import subprocess
import sys

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
EXTENSION = ROOT / "book" / "_ext" / "stale_pages.py"
PAGE = """---
jupytext:
  text_representation:
    extension: .md
    format_name: myst
kernelspec:
  display_name: Python 3
  language: python
  name: python3
---

# A page

```{code-cell} ipython3
import model
print(f"value={model.VALUE}")
```
"""
CONF = f"""
import sys
sys.path.insert(0, {str(EXTENSION.parent)!r})
extensions = ["myst_nb", "stale_pages"]
nb_execution_mode = "force"
nb_execution_raise_on_error = True
stale_pages_inputs = ["model.py", "data/*.nc"]
exclude_patterns = ["_build"]
"""


def _extension():
    spec = importlib.util.spec_from_file_location("stale_pages", EXTENSION)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def project(tmp_path):
    (tmp_path / "conf.py").write_text(CONF)
    (tmp_path / "index.md").write_text(PAGE)
    (tmp_path / "model.py").write_text("VALUE = 1\n")
    return tmp_path


def build(project):
    res = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", str(project),
                          str(project / "_build" / "html")], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    return res.stdout + res.stderr, (project / "_build" / "html" / "index.html").read_text()


def test_a_page_is_executed_again_when_its_module_changed_and_only_then(project):
    log, html = build(project)
    assert "index: executed in" in log and "(new in this build directory)" in log and "value=1" in html
    log, html = build(project)  # nothing changed: the page is not read, its page is the one of the first build
    assert "index: reused" in log and "index: executed" not in log and "value=1" in html
    (project / "model.py").write_text("VALUE = 2\n")
    log, html = build(project)
    assert "index: executed in" in log and "(model.py changed)" in log and "value=2" in html
    assert "Executing notebook using" not in log and "without encryption" not in log


def test_a_failed_build_stores_no_key(project):
    build(project)
    (project / "model.py").write_text("VALUE = 1 / 0\n")
    res = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", str(project),
                          str(project / "_build" / "html")], capture_output=True, text=True, timeout=120)
    assert res.returncode != 0
    (project / "model.py").write_text("VALUE = 3\n")
    log, html = build(project)
    assert "index: executed in" in log and "value=3" in html


def test_the_key_covers_source_inputs_and_the_fast_mode(tmp_path):
    stale = _extension()
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "a.py").write_text("A = 1\n")
    (tmp_path / "pkg" / "__pycache__").mkdir()
    (tmp_path / "pkg" / "__pycache__" / "a.pyc").write_bytes(b"\0")
    assert list(stale.input_digests(tmp_path, ["pkg/**/*"])) == ["pkg/a.py"]

    def key(source=b"page", environment={}):
        return stale.page_key(source, stale.inputs(tmp_path, ["pkg/**/*"], environment))
    first = key()
    assert first == key() and first != key(b"page 2") and first != key(environment={"WINGAERO_FAST": "1"})
    (tmp_path / "pkg" / "a.py").write_text("A = 2\n")
    assert first != key()
    assert stale.INPUTS == ["wingaero/**/*", "data/*.nc", "data/cases/*", "requirements.txt"]


def test_make_chapter_lists_the_chapters_for_an_unknown_name():
    res = subprocess.run([sys.executable, str(ROOT / "book" / "_ext" / "chapter.py"), "99-nothing"],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and res.stdout == ""
    line, = res.stderr.splitlines()
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    chapters = [toc["root"], *(c["file"] for part in toc["parts"] for c in part["chapters"])]
    assert "99-nothing" in line and all(c.removeprefix("book/") in line for c in chapters)


def _cores():
    spec = importlib.util.spec_from_file_location("cores", ROOT / "book" / "_ext" / "cores.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_read_jobs_must_be_a_whole_number_of_pages_and_sets_sphinx_parallel():
    from types import SimpleNamespace
    from sphinx.errors import ConfigError
    cores = _cores()
    app = SimpleNamespace(parallel=1)
    cores._read_jobs(app, SimpleNamespace(read_jobs=2))
    assert app.parallel == 2
    for bad in (0, -1, 1.5, "2", True):
        with pytest.raises(ConfigError, match="read_jobs"):
            cores._read_jobs(app, SimpleNamespace(read_jobs=bad))


def test_a_build_of_every_page_says_so_and_a_build_of_some_does_not(monkeypatch):
    """Only a build that reads every page makes a page loading a dataset recompute it (wingaero.reproduce.load)."""
    from types import SimpleNamespace
    from wingaero.reproduce import BUILD, EVERY_PAGE
    cores = _cores()
    monkeypatch.setenv(BUILD, "before")  # restored, whatever happens below
    monkeypatch.setenv(EVERY_PAGE, "1")
    cores._name_build(None, None)
    assert os.environ[BUILD] != "before" and EVERY_PAGE not in os.environ
    assert os.environ[BUILD]
    env = SimpleNamespace(found_docs={"a", "b", "c"})
    book, chapter = (SimpleNamespace(config=SimpleNamespace(nb_execution_excludepatterns=p)) for p in ([], ["b.md"]))
    cores._every_page(book, env, ["a"])
    assert EVERY_PAGE not in os.environ
    cores._every_page(chapter, env, ["c", "b", "a"])  # make chapter: every page read, one executed
    assert EVERY_PAGE not in os.environ
    cores._every_page(book, env, ["c", "b", "a"])
    assert os.environ[EVERY_PAGE] == "1"
    cores._finished(None, None)
    assert BUILD not in os.environ and EVERY_PAGE not in os.environ


def test_an_interrupted_build_leaves_no_marker_folder(tmp_path):
    """Ctrl-C ends a build without build-finished; the markers' folder still goes when the process exits."""
    script = f"""
import importlib.util, os, pathlib, sys, tempfile
spec = importlib.util.spec_from_file_location("cores", {str(ROOT / "book" / "_ext" / "cores.py")!r})
cores = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cores)
from wingaero.reproduce import BUILD
cores._name_build(None, None)
marks = pathlib.Path(tempfile.gettempdir()) / ("wingaero-build-" + os.environ[BUILD])
marks.mkdir()
(marks / "x.done").touch()
print(marks, flush=True)
raise KeyboardInterrupt
"""
    env = dict(os.environ, TMPDIR=str(tmp_path), PYTHONPATH=str(ROOT))
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env)
    assert run.returncode != 0 and "KeyboardInterrupt" in run.stderr
    marks = Path(run.stdout.strip())
    assert marks.parent == tmp_path and not marks.exists()
