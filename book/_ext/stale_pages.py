"""Never a stale page: re-read, and so re-execute, every chapter whose inputs changed since it was built.

Sphinx re-reads a page only when its own source changed, so ``execute_notebooks: force`` re-executes
nothing after an edit of the package. This extension gives every page a dependency key, the sha256 of

* the page's own source,
* every file of the ``wingaero`` package source (``__pycache__`` left out),
* the datasets the chapters read, every ``data/*.nc`` and ``data/cases/*``,
* the lock ``requirements.txt``,
* and the environment variables that change what a chapter computes (``WINGAERO_FAST``,
  ``WINGAERO_DATA``),

each file entering by its path and the sha256 of its content (the patterns are the config value
``stale_pages_inputs``, relative to the book's root). On ``env-get-outdated`` it returns every page
whose key differs from the one stored when the page was last built; a page with no stored key (a
new build directory) is read anyway. The keys are stored in ``stale-pages.json`` beside the
doctrees (``_build/.doctrees/``) at the end of a build that finished without an error or a warning,
so a page that failed or warned is executed again by the next build.

It also writes the build's log of the pages, one line a page: which were executed (in how long, and
why) and which were reused, in place of myst-nb's two lines per executed page; and it has the kernels
the build starts provisioned with CurveZMQ keys, so that their transport is encrypted (and they no
longer warn on starting that it is not).
"""
import hashlib
import json
import logging
import os
from pathlib import Path

from sphinx.environment import CONFIG_NEW, CONFIG_OK
from sphinx.util import logging as sphinx_logging

#: the files every page depends on besides its own source, as glob patterns relative to the book's root
INPUTS = ["wingaero/**/*", "data/*.nc", "data/cases/*", "requirements.txt"]
#: the environment variables that change what the chapters compute
VARIABLES = ("WINGAERO_FAST", "WINGAERO_DATA")
STORE = "stale-pages.json"

logger = sphinx_logging.getLogger(__name__)


def input_digests(root, patterns):
    """The sha256 of every input file, by its path relative to ``root``.

    Parameters
    ----------
    root : pathlib.Path
        The book's root.
    patterns : list of str
        Glob patterns relative to ``root`` (``**`` recursive); ``__pycache__`` folders are left out.

    Returns
    -------
    dict
        Relative POSIX path -> hex sha256 of the file's bytes, sorted by path.
    """
    files = {p for pattern in patterns for p in root.glob(pattern)
             if p.is_file() and "__pycache__" not in p.relative_to(root).parts}
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(files)}


def inputs(root, patterns, environment=os.environ):
    """What every page depends on besides its own source: :func:`input_digests` and the variables of
    :data:`VARIABLES` (as ``$NAME``, by value).

    Parameters
    ----------
    root : pathlib.Path
        The book's root.
    patterns : list of str
        Glob patterns relative to ``root``.
    environment : mapping, optional
        Where the variables are read; the process environment by default.

    Returns
    -------
    dict
        Input name -> its digest (a file) or value (a variable).
    """
    return {**input_digests(root, patterns), **{f"${v}": environment.get(v, "") for v in VARIABLES}}


def page_key(source, current):
    """A page's dependency key: the sha256 over the sha256 of its source and every input's name and digest.

    Parameters
    ----------
    source : bytes
        The page's source.
    current : dict
        :func:`inputs`.

    Returns
    -------
    str
        The hex sha256.
    """
    h = hashlib.sha256(hashlib.sha256(source).digest())
    for name, digest in current.items():
        h.update(f"{name}\0{digest}\0".encode())
    return h.hexdigest()


def _store(app):
    return Path(app.doctreedir) / STORE


def _stored(app):
    empty = {"pages": {}, "inputs": {}, "sources": {}}
    try:
        return {**empty, **json.loads(_store(app).read_text())}
    except (OSError, ValueError):
        return empty


def _why(env, doc, added, stored, source, moved):
    """Why a page is read: in words, for the log."""
    if env.config_status not in (CONFIG_OK, CONFIG_NEW):  # Sphinx reads every page again
        return "the book's configuration changed"
    if doc in added:
        return "new in this build directory"
    if not stored["pages"]:
        return "no key stored"
    parts = (["its source"] if stored["sources"].get(doc) != source else []) + moved
    return (", ".join(parts[:3]) + (f" and {len(parts) - 3} more" if len(parts) > 3 else "") + " changed"
            if parts else "Sphinx found it changed")


def outdated(app, env, added, changed, removed):
    """``env-get-outdated``: the pages whose key changed; they are read (and executed) again."""
    current = inputs(Path(app.srcdir), app.config.stale_pages_inputs)
    stored = _stored(app)
    sources = {doc: Path(env.doc2path(doc)).read_bytes() for doc in sorted(env.found_docs)}
    keys = {doc: page_key(source, current) for doc, source in sources.items()}
    digests = {doc: hashlib.sha256(source).hexdigest() for doc, source in sources.items()}
    moved = sorted(n for n in set(current) | set(stored["inputs"]) if current.get(n) != stored["inputs"].get(n))
    app.stale_pages = {"pages": keys, "inputs": current, "sources": digests,
                       "why": {doc: _why(env, doc, added, stored, digests[doc], moved) for doc in keys}}
    return [doc for doc, key in keys.items() if doc not in added | changed and stored["pages"].get(doc) != key]


def reused(app, env, docnames):
    """``env-before-read-docs``: one line for each page that is not read again."""
    for doc in sorted(env.found_docs - set(docnames)):
        logger.info(f"{doc}: reused (its source, the package, the datasets and the lock are unchanged)")


def read(app, doctree):
    """``doctree-read``: one line for the page just read: executed in how long, and why."""
    doc = app.env.docname
    data = getattr(app.env, "nb_metadata", {}).get(doc, {}).get("exec_data") or {}
    done = f"executed in {data['runtime']:.1f} s" if data.get("runtime") is not None else "read, not executed"
    logger.info(f"{doc}: {done} ({app.stale_pages['why'].get(doc, 'read')})")


def finished(app, exception):
    """``build-finished``: store the keys when the build finished without an error or a warning."""
    if exception is None and getattr(app, "_warncount", None) == 0 and hasattr(app, "stale_pages"):
        _store(app).write_text(json.dumps({k: app.stale_pages[k] for k in ("pages", "inputs", "sources")}, indent=1))


class _MystNbExecutionLines(logging.Filter):
    """Leaves out myst-nb's lines "Executing notebook using ...", "Executed notebook in ..." and "Excluded
    from execution by pattern ...", which :func:`read` replaces; its warnings and errors (a failed
    execution) pass."""

    def filter(self, record):
        return not (record.levelno == logging.INFO and record.name.startswith("sphinx.mystnb-")
                    and str(record.msg).startswith(("Executing notebook using", "Executed notebook in",
                                                    "Excluded from execution by pattern")))


def _encrypt_kernel_transport():
    """jupyter_client 8.10 provisions CurveZMQ keys for a kernel only when asked (``transport_encryption``),
    and ipykernel warns on every start without them; nbclient, which myst-nb runs the kernels with, reads no
    Jupyter configuration, hence the default is set here. Without CurveZMQ in libzmq nothing changes."""
    import zmq
    from jupyter_client.manager import KernelManager
    trait = KernelManager.class_traits().get("transport_encryption")
    if trait is not None and zmq.has("curve"):
        trait.default_value = "auto"


def setup(app):
    app.add_config_value("stale_pages_inputs", INPUTS, "env")
    app.connect("env-get-outdated", outdated)
    app.connect("env-before-read-docs", reused)
    app.connect("doctree-read", read)
    app.connect("build-finished", finished)
    for handler in logging.getLogger("sphinx").handlers:
        handler.addFilter(_MystNbExecutionLines())
    _encrypt_kernel_transport()
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
