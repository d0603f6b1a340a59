"""Read, and so execute, the book's pages two at a time, each dataset computed once a build.

jupyter-book 1 runs Sphinx with ``parallel=1``, so a build reads one page at a time and the cores idle through each
page's kernel start, imports, serial steps and figures while its datasets use them all. This extension sets Sphinx's
parallel jobs to the config value ``read_jobs`` (2 by default: a page's datasets already run on every core, and a
second page fills the cores during the first's serial steps) once the configuration is read; the pages are then
read, and written, by that many processes. Sphinx reads in parallel only when every extension declares that safe,
and at most five pages at a time serially (a build of one page is what it was).

An extension that declares nothing is taken for unsafe. The book's configuration leaves out jupyter-book's LaTeX
one (the book is HTML only); the two others that declare nothing keep nothing while pages are read and are declared
safe here (:data:`SAFE`).

Pages read in parallel may ask for a dataset in another order than the book's: the build is named in the
environment its kernels inherit (:data:`wingaero.reproduce.BUILD`), under which each dataset is computed once, by the
first page that asks, the others waiting for it and reading its file (:func:`wingaero.reproduce.generate`); a build
of every page says so (:data:`wingaero.reproduce.EVERY_PAGE`), so that a page only loading a dataset shows it as this
build computes it, not a file another page has yet to recompute.
"""
import atexit
import os
from pathlib import Path
import shutil
import tempfile
import uuid

from sphinx.errors import ConfigError

from wingaero.reproduce import BUILD, EVERY_PAGE

#: extensions that declare no parallel safety and keep nothing while pages are read: the numbering across toctrees
#: (sphinx_external_toc loads it; it renumbers on the merged environment after the reading) and the offline MathJax
#: (it copies MathJax into the output when the build has finished)
SAFE = ("sphinx_multitoc_numbering", "sphinx-mathjax-offline")


def _read_jobs(app, config):
    jobs = config.read_jobs
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ConfigError(f"read_jobs: the pages read at once, a whole number of at least 1 (got {jobs!r})")
    app.parallel = max(app.parallel, jobs)


def _declare_safe(app, config):
    for name in SAFE:
        extension = app.extensions.get(name)
        if extension is not None and extension.parallel_read_safe is None:
            extension.parallel_read_safe = True


def _name_build(app, config):
    build = os.environ[BUILD] = uuid.uuid4().hex
    os.environ.pop(EVERY_PAGE, None)
    atexit.register(_remove_marks, build)  # an interrupted build (Ctrl-C) emits no build-finished


def _every_page(app, env, docnames):
    # make chapter reads every page but executes one (the others excluded from execution)
    if set(docnames) >= set(env.found_docs) and not app.config.nb_execution_excludepatterns:
        os.environ[EVERY_PAGE] = "1"


def _finished(app, exception):
    os.environ.pop(EVERY_PAGE, None)
    build = os.environ.pop(BUILD, None)
    if build:
        _remove_marks(build)


def _remove_marks(build):
    shutil.rmtree(Path(tempfile.gettempdir()) / f"wingaero-build-{build}", ignore_errors=True)


def setup(app):
    app.add_config_value("read_jobs", 2, "", types=(int,))
    for handler in (_read_jobs, _declare_safe, _name_build):
        app.connect("config-inited", handler)
    app.connect("env-before-read-docs", _every_page)
    app.connect("build-finished", _finished)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
