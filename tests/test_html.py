"""Build the book (`jupyter-book build . -W --keep-going`), check the datasets its chapters wrote, and open it in
headless Chromium.

The build executes every chapter with nbclient (myst-nb's executor), each in a fresh kernel (a failing cell
fails it), in the fast mode (WINGAERO_FAST=1: coarser grids, the same pages, equations, figures and links; the
datasets the full build reads as committed are read as committed), at full resolution when WINGAERO_FULL_BOOK=1
(the full build is `make book`'s); its datasets go to a temporary folder, never over the committed data/. Every
dataset the chapters wrote, and the fast grids of those read as committed, are compared with the committed
full-resolution files at the coordinates both share, by the regression gate of wingaero.datasets (GATE,
gated_change: the rule by which a build keeps or rewrites a file). In the browser: equations typeset by the bundled
MathJax (no CDN), every figure loaded, every internal link and anchor resolved.
"""
from html.parser import HTMLParser
import os
from pathlib import Path
import re
import shutil
import subprocess
import sys
import time
from urllib.parse import unquote, urlparse

import numpy as np
import pytest

from wingaero import datasets
from wingaero.reproduce import READ_AS_COMMITTED, generate
from wingaero.studies import STUDIES

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="session")
def html(tmp_path_factory):
    out = tmp_path_factory.mktemp("book")
    full = os.environ.get("WINGAERO_FULL_BOOK", "0") == "1"
    env = {**os.environ, "WINGAERO_DATA": str(out / "data"), "WINGAERO_FAST": "0" if full else "1"}
    if not full:  # read, as the full build does, the datasets it reads as committed (written_data computes their fast grids)
        (out / "data").mkdir()
        for name in READ_AS_COMMITTED:
            shutil.copy2(ROOT / "data" / f"{name}.nc", out / "data")
    start = time.perf_counter()
    res = subprocess.run([str(Path(sys.executable).parent / "jupyter-book"), "build", str(ROOT), "--path-output",
                          str(out), "-W", "--keep-going"], capture_output=True, text=True, env=env, timeout=3000)
    print(f"book build ({'full' if full else 'fast'}): {time.perf_counter() - start:.0f} s")
    assert res.returncode == 0, res.stdout[-4000:] + res.stderr[-4000:]
    return out / "_build" / "html"


class Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links, self.ids, self.images = [], set(), []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        if tag == "img" and a.get("src"):
            self.images.append(a["src"])


REQUIRED_ATTRS = ("Conventions", "title", "source", "history", "references", "parameters")


@pytest.fixture(scope="session")
def written_data(html, tmp_path_factory):
    """Where each dataset the chapters compute lies: the build's data folder, and for those the build reads as
    committed a folder of their fast grids, computed here."""
    fast = tmp_path_factory.mktemp("read-as-committed")
    for name in READ_AS_COMMITTED:
        generate(name, fast=True, directory=fast)
    return {name: fast if name in READ_AS_COMMITTED else html.parents[1] / "data" for name in STUDIES}


@pytest.mark.parametrize("name", list(STUDIES))
def test_fast_dataset_matches_committed(written_data, name):
    new = datasets.read(name, written_data[name])
    committed = datasets.read(name, ROOT / "data")
    worst = datasets.gated_change(new, committed)  # the gate that decides whether the build rewrites a file
    assert worst, f"{name}: no variables in common"
    bad = {k: v for k, v in worst.items() if not v <= datasets.GATE}
    assert not bad, f"{name}: fast run differs from data/{name}.nc: {bad}"


@pytest.mark.parametrize("name", list(STUDIES))
def test_dataset_metadata_complete(written_data, name):
    ds = datasets.read(name, written_data[name])
    for attr in REQUIRED_ATTRS:
        assert ds.attrs.get(attr), f"{name}: global attribute {attr} missing"
    assert ds.attrs["Conventions"] == "CF-1.11"
    for var_name, var in {**ds.data_vars, **ds.coords}.items():
        assert var.attrs.get("units") is not None and var.attrs.get("long_name"), f"{name}.{var_name}"
        if np.issubdtype(var.dtype, np.floating):
            has_nan = bool(np.isnan(var.values).any())
            # a NaN must be explained: a flag variable or a comment says what it means
            assert not has_nan or "NaN" in var.attrs.get("comment", ""), f"{name}.{var_name} has unexplained NaN"


def parse(path):
    p = Links()
    p.feed(path.read_text(encoding="utf-8"))
    return p


def test_every_chapter_page_exists(html):
    import yaml
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]] + [c["file"] for part in toc["parts"] for c in part["chapters"]]
    for f in files:
        assert (html / f"{f}.html").exists(), f


def test_internal_links_and_anchors_resolve(html):
    pages = {p: parse(p) for p in html.rglob("*.html")}
    broken = []
    for page, parsed in pages.items():
        for href in parsed.links:
            url = urlparse(href)
            if url.scheme or href.startswith("mailto:"):
                continue
            target = (page.parent / unquote(url.path)).resolve() if url.path else page
            if not target.exists():
                broken.append(f"{page.name}: {href}")
            elif url.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else parse(target).ids
                if url.fragment not in ids:
                    broken.append(f"{page.name}: {href} (no anchor)")
    assert not broken, broken[:20]


def test_no_external_scripts(html):
    """Everything the pages load comes from the book itself (it must read offline)."""
    for page in html.rglob("*.html"):
        scripts = re.findall(r'<script[^>]+src="(https?:[^"]+)"', page.read_text(encoding="utf-8"))
        assert not scripts, f"{page.name} loads {scripts}"


def dump_dom(page, tmp_path):
    """The DOM of ``page`` after Chromium ran its scripts, with each <img> marked loaded or not."""
    probe = page.with_name(f"probe-{page.name}")
    text = page.read_text(encoding="utf-8")
    mark = ("<script>window.addEventListener('load', () => document.querySelectorAll('img').forEach("
            "i => i.setAttribute('data-loaded', String(i.complete && i.naturalWidth > 0))));</script>")
    probe.write_text(text.replace("</body>", mark + "</body>"), encoding="utf-8")
    try:
        res = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}",
                              "--virtual-time-budget=20000", "--dump-dom", probe.as_uri()],
                             capture_output=True, text=True, timeout=120)
    finally:
        probe.unlink()
    return res.stdout


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (.ci/run installs it)")
@pytest.mark.parametrize("chapter", ["01-derivation", "02-validation-goland", "08-fig06-07-clean-flutter"])
def test_chromium_typesets_equations_and_loads_figures(html, tmp_path, chapter):
    dom = dump_dom(html / "book" / f"{chapter}.html", tmp_path)
    assert "mjx-container" in dom, "MathJax did not typeset"
    assert "<mjx-merror" not in dom, "MathJax reported a TeX error"
    loaded = re.findall(r'<img[^>]*data-loaded="(true|false)"', dom)
    assert loaded, "no figures on the page"
    assert all(x == "true" for x in loaded), f"{loaded.count('false')} figure(s) failed to load"


# --- what a reader must never see on a page -------------------------------------------------------------

#: text of these elements is not prose: code, TeX handed to MathJax, scripts
_SKIP_TAGS = {"script", "style", "textarea", "svg"}
_SKIP_CLASSES = {"math", "cell_input"}
#: code shown in the prose (shell commands, case files) is skipped too, but not what a code cell printed
_CODE_TAGS, _CODE_CLASSES = {"pre", "code"}, {"highlight"}
_VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
#: a text pattern never spans one of these (two table cells holding the same word are not a doubled word)
_BLOCKS = {"p", "div", "td", "th", "tr", "li", "dt", "dd", "h1", "h2", "h3", "h4", "h5", "h6", "button", "summary", "caption",
           "figcaption", "table", "section", "span"}
BREAK = "\x1e"

#: patterns of the text a reader sees, each with what it means
PROSE_DEFECTS = {
    r"\{(?:doc|ref|numref|eq|cite(?::[pt])?|term|download|glue(?::text)?|math)\}`?": "a raw MyST role",
    r"\$": "a dollar sign outside typeset math",
    r"\|\s*:?-{3,}:?\s*\||(?:\|[^|\n]{1,80}){3,}\|": "pipe-table syntax",
    r"\bdtype[:=]|\barray\(|<xarray\.|\bName: \w+, |\bLength: \d+": "a pandas, numpy or xarray repr",
    r"[\x07\x08\x0b\x0c]": "a control character (a LaTeX command that lost its backslash to a Python escape)",
    r"\b([A-Z][a-z]{1,4}s?\.)[ \t\n\xa0]+\1(?=\s|\xa0|\()": "a doubled abbreviation (such as 'Eq. Eq.')",
    r"\b([a-z]{2,})[ \t\n\xa0]+\1\b": "a doubled word",
    r"(?<![\w.])-?(?:inf|nan)(?![\w.:])": "an inf or nan cell",
    r"'[-+]?\d[\d.]*(?:e[-+]?\d+)?'": "a quoted number",
}
#: a number printed with this many significant digits or more (a speed to 9 digits) carries round-off, not information
TOO_MANY_DIGITS = 9
#: TeX that reaches MathJax without the backslash of its command
MATH_DEFECTS = r"(?<![\\A-Za-z])(?:rac\{|heta\b|imes\b|ext\{|ightarrow|abla\b|mathrm|qquad)|[\x07\x08\x0b\x0c\t]"


class Prose(HTMLParser):
    """Collects the text a reader sees (outside code and math) and the TeX inside math elements."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.text, self.math, self.outputs = [], [], [], []

    def handle_starttag(self, tag, attrs):
        if tag in _VOID:
            return
        if tag in _BLOCKS - {"span"} or (tag == "span" and "math" in (dict(attrs).get("class") or "")):
            self.text.append(BREAK)
        classes = set((dict(attrs).get("class") or "").split())
        self.stack.append((tag, classes))
        if "cell_output" in classes:
            self.outputs.append("")

    def handle_endtag(self, tag):
        if tag in _BLOCKS - {"span"}:
            self.text.append(BREAK)
        while self.stack:
            if self.stack.pop()[0] == tag:
                break

    def handle_data(self, data):
        classes = set().union(*(c for _, c in self.stack)) if self.stack else set()
        tags = {t for t, _ in self.stack}
        code = (tags & _CODE_TAGS or classes & _CODE_CLASSES) and "cell_output" not in classes
        if "math" in classes:
            self.math.append(data)
        elif not (tags & _SKIP_TAGS or classes & _SKIP_CLASSES or code):
            self.text.append(data)
            if "cell_output" in classes and self.outputs:
                self.outputs[-1] += data


def page_defects(path):
    """Every defect of kind PROSE_DEFECTS / MATH_DEFECTS on one built page, as readable strings."""
    p = Prose()
    p.feed(path.read_text(encoding="utf-8"))
    text = " ".join(p.text)
    found = []
    for pattern, what in PROSE_DEFECTS.items():
        for m in re.finditer(pattern, text):
            found.append(f"{path.name}: {what}: ...{text[max(m.start() - 40, 0):m.end() + 40]!r}...")
    for m in re.finditer(r"(?<![\w.])\d+\.\d+(?![\w.])", text):
        if len(m.group().replace(".", "").lstrip("0")) >= TOO_MANY_DIGITS:
            found.append(f"{path.name}: a number to {TOO_MANY_DIGITS} or more digits: {m.group()}")
    for m in re.finditer(MATH_DEFECTS, " ".join(p.math)):
        found.append(f"{path.name}: TeX without its backslash: {m.group()!r}")
    for out in p.outputs:
        if re.search(r"(?m)(^|:)[ \t]*(True|False|None)[ \t]*$", out) or re.fullmatch(r"\s*\[[-+0-9.e, \n]+\]\s*", out):
            found.append(f"{path.name}: a bare output {out.strip()[:60]!r}")
    return found


def book_pages(html):
    return sorted(p for p in (html / "book").glob("*.html"))


def test_pages_show_no_raw_markup_or_reprs(html):
    """No raw MyST roles, stray $, pipe tables, reprs, lost backslashes or doubled words on any chapter page."""
    defects = [d for page in book_pages(html) for d in page_defects(page)]
    assert not defects, "\n".join(defects[:40])


#: measures every table, display equation and figure against the article's content box
_WIDTH_PROBE = """<script>
window.addEventListener('load', () => {
  const done = () => {
    const article = document.querySelector('article.bd-article') || document.querySelector('main');
    const box = article.getBoundingClientRect();
    const right = box.right - parseFloat(getComputedStyle(article).paddingRight) + 2;
    const wide = [];
    const report = (e, excess) => wide.push(e.tagName.toLowerCase() + ' in #' + (e.closest('[id]') || {id: ''}).id
                                            + ': ' + Math.round(excess) + ' px');
    document.querySelectorAll('table, img').forEach(e => {
      const r = e.getBoundingClientRect();
      const room = Math.min(right, e.parentElement.getBoundingClientRect().left + e.parentElement.clientWidth + 1);
      if (r.width > 0 && r.left + Math.max(r.width, e.scrollWidth) > room) report(e, r.left + Math.max(r.width, e.scrollWidth) - room);
    });
    document.querySelectorAll('mjx-container[display="true"]').forEach(c => {  // MathJax clips a display that overflows
      if (c.scrollWidth > c.clientWidth + 1) report(c, c.scrollWidth - c.clientWidth);
    });
    const out = document.createElement('pre');
    out.id = 'width-probe';
    out.textContent = JSON.stringify(wide);
    document.body.appendChild(out);
  };
  (window.MathJax && MathJax.startup && MathJax.startup.promise ? MathJax.startup.promise : Promise.resolve())
    .then(() => setTimeout(done, 500));
});
</script>"""


def too_wide(page, tmp_path, retry=True):
    """Tables, display equations and images of ``page`` that reach past the content column at 1280 px."""
    probe = page.with_name(f"probe-{page.name}")
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", _WIDTH_PROBE + "</body>"), encoding="utf-8")
    try:
        res = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1280,900",
                              "--virtual-time-budget=30000", "--dump-dom", probe.as_uri()],
                             capture_output=True, text=True, timeout=180)
    finally:
        probe.unlink()
    # the theme may add attributes (tabindex) to a pre it finds after the page loaded
    m = re.search(r'<pre id="width-probe"[^>]*>(.*?)</pre>', res.stdout, re.S)
    if m is None and retry:  # the load event can miss Chromium's virtual-time budget on a slow machine
        return too_wide(page, tmp_path, retry=False)
    assert m, f"{page.name}: the width probe did not run"
    import html as html_lib
    import json
    return json.loads(html_lib.unescape(m.group(1)))


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (.ci/run installs it)")
def test_nothing_is_wider_than_the_content_column(html, tmp_path):
    wide = {page.name: w for page in book_pages(html) if (w := too_wide(page, tmp_path))}
    assert not wide, wide
