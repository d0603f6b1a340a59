"""Read, and so execute, the book's pages on every core, each dataset computed once.

jupyter-book 1 passes Sphinx no ``-j``, so a build reads one page at a time and the other cores idle through each
page's kernel start, imports, serial steps and figures. This extension sets Sphinx's parallel reading to the config
value ``read_jobs`` ("auto", the default: every core) once the configuration is read. Sphinx reads in parallel
only when every extension declares that safe, forks a reader per chunk of pages and merges what they found.

An extension that declares nothing is taken for unsafe. The book's configuration leaves out jupyter-book's LaTeX
one (the book is HTML only); the two others that declare nothing keep nothing while pages are read and are declared
safe here (:data:`SAFE`).

Pages read in parallel may ask for a dataset in another order than the book's: the build is given a name
(:data:`wingaero.reproduce.BUILD`, in the environment its kernels inherit), under which each dataset is computed
once, by the first page that asks, the others waiting for it and reading its file
(:func:`wingaero.reproduce.generate`).
"""
import os
from pathlib import Path
import shutil
import tempfile
import uuid

from wingaero.reproduce import BUILD

#: extensions that declare no parallel safety, and why reading in parallel cannot touch them
SAFE = {"sphinx_multitoc_numbering": "replaces the section numbering, which runs on the merged environment after "
                                     "the pages are read (sphinx_external_toc loads it)",
        "sphinx-mathjax-offline": "copies MathJax into the output when the build has finished"}


def _jobs(app, config):
    jobs = (os.cpu_count() or 1) if config.read_jobs == "auto" else int(config.read_jobs)
    app.parallel = max(app.parallel, jobs)
    for name in SAFE:
        extension = app.extensions.get(name)
        if extension is not None and extension.parallel_read_safe is None:
            extension.parallel_read_safe = True
    os.environ[BUILD] = uuid.uuid4().hex


def _finished(app, exception):
    build = os.environ.pop(BUILD, None)
    if build:
        shutil.rmtree(Path(tempfile.gettempdir()) / f"wingaero-build-{build}", ignore_errors=True)


def setup(app):
    app.add_config_value("read_jobs", "auto", "")
    app.connect("config-inited", _jobs)
    app.connect("build-finished", _finished)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
