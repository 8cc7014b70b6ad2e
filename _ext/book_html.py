"""Sphinx extension for the HTML book: alt text, launch buttons, offline pages, index, refs.

Loaded by ``_config.yml`` (``sphinx.local_extensions``). Besides the three things below it
lets ``{ref}`` point at a named admonition (:class:`AdmonitionLabels`), numbers the figure of a
code cell labelled ``(fig-name)=`` (:class:`LabelledCodeFigures`), indexes the key terms
listed in ``book_index_terms`` where each chapter first uses them (:class:`KeyTermIndex`), and
drops sphinx-thebe's duplicated script (:func:`tidy_scripts`).

1. **Alt text on every figure.** A chapter gives a code-generated figure meaningful alt
   text with the cell metadata MyST-NB reads (``mystnb: image: alt: "..."``; in a
   jupytext percent file ``# %% mystnb={"image": {"alt": "..."}}``). Where a cell gives
   none, the alt text is taken from, in this order: the figure caption
   (``mystnb: figure: caption:``), the strings the cell passes to ``suptitle``,
   ``set_title``, ``set_xlabel``/``set_ylabel`` (and their pyplot forms), the name
   of the explorer function the cell calls (``explore_xxx()``), and finally the
   section heading. Docutils would otherwise use the image's file name. Raw HTML
   images without an ``alt`` (the frame of a ``to_jshtml`` animation player) get
   one too, and that player's Font Awesome link to a CDN is removed (the book's players,
   ``mechanics.plotting.jshtml_animation``, draw their icons as inline SVG). Every image that relied on a fallback is listed in the build log
   (``book_html: alt text from code for ...``), so chapter authors can replace it
   with a real description.
2. **No broken source or launch links.** The theme's repository and launch buttons need
   the URL of the repository that hosts the book. ``_config.yml`` leaves
   ``repository.url`` empty (the book's public home is not fixed yet); whoever hosts the
   book sets it there or at build time in the environment variable ``BOOK_REPOSITORY_URL``
   (``BOOK_REPOSITORY_BRANCH`` for the branch). Without a URL those buttons are left out,
   rather than pointing at a repository that does not exist; the download buttons (.ipynb,
   .md, .pdf) are always there. The book configures no hosted launch service: it runs live
   in the reader's browser (``book_live.py``).
3. **Offline check.** After the build, every HTML page and stylesheet of the book is
   scanned for resources loaded from another host (``<script src>``, ``<link href>``,
   ``<img src>``, ``<iframe src>``, CSS ``@import``/``url()``). Each one is a build
   warning, so the strict build (``-W``) fails if a CDN sneaks back in.
"""

from __future__ import annotations

import ast
import base64
import io
import os
import pathlib
import re
from html.parser import HTMLParser

from docutils import nodes
from sphinx import addnodes
from sphinx.application import Sphinx
from sphinx.domains import Domain
from sphinx.transforms import SphinxTransform
from sphinx.util import logging

logger = logging.getLogger(__name__)

LAUNCH_KEYS = ("binderhub_url", "jupyterhub_url", "colab_url", "deepnote_url", "jupyterlite_url", "thebe")
TITLE_CALLS = ("suptitle", "set_title", "title")
LABEL_CALLS = ("set_xlabel", "set_ylabel", "xlabel", "ylabel", "set_zlabel")


# --------------------------------------------------------------------------- parallel build
def build_jobs(environ=os.environ) -> int:
    """Processes the build reads, executes and writes the pages with (``BOOK_BUILD_JOBS``, default: every core).

    ``jupyter-book build`` (1.x) has no ``-j`` option and always starts Sphinx serially; MyST-NB
    executes each notebook while Sphinx reads it, so reading in parallel executes the notebooks in
    parallel (each in its own kernel). ``BOOK_BUILD_JOBS=1`` builds serially.
    """
    value = environ.get("BOOK_BUILD_JOBS", "").strip()
    if not value:
        return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
    try:
        jobs = int(value)
    except ValueError:
        raise ValueError(f"BOOK_BUILD_JOBS must be a whole number of processes, not {value!r}") from None
    if jobs < 1:
        raise ValueError(f"BOOK_BUILD_JOBS must be at least 1, not {jobs}")
    return jobs


#: Extensions of Jupyter Book's stack that do not declare whether they may read in parallel, so that
#: Sphinx would read serially, with why each is safe: none of them stores anything in the build
#: environment while a page is read (the state a parallel read would have to merge back).
UNDECLARED_BUT_READ_SAFE = {
    # patches TocTreeCollector.assign_section_numbers, which runs once in the main process after reading
    "sphinx_multitoc_numbering": "numbers the chapters after reading, in the main process",
    # copies MathJax into _static at builder-inited / build-finished
    "sphinx-mathjax-offline": "copies files before and after the build",
    # transforms for the LaTeX builder; its config hook runs at config-inited
    "sphinx_jupyterbook_latex": "acts on LaTeX builds only",
}


def configure_parallel(app: Sphinx, config) -> None:
    """Build with :func:`build_jobs` processes. Runs at ``config-inited``, before Sphinx creates its
    builder (which decides then whether it may write in parallel)."""
    jobs = build_jobs()
    if jobs <= 1 or app.parallel > 1:
        return
    for name in UNDECLARED_BUT_READ_SAFE:
        ext = app.extensions.get(name)
        if ext is not None and getattr(ext, "parallel_read_safe", None) is None:
            ext.parallel_read_safe = True
    # sphinx-proof's domain keeps nothing in its domain data (its proofs live in env.proof_list, which
    # it merges itself on env-merge-info) but leaves Sphinx's merge_domaindata unimplemented, which
    # refuses every parallel read: merging its empty data is nothing to do.
    proof_domain = app.registry.domains.get("prf")
    if proof_domain is not None and proof_domain.merge_domaindata is Domain.merge_domaindata:
        proof_domain.merge_domaindata = lambda self, docnames, otherdata: None
    app.parallel = jobs
    logger.info("book_html: building with %d processes (BOOK_BUILD_JOBS)", jobs)


def create_execution_cache(app: Sphinx, env, docnames) -> None:
    """Create MyST-NB's jupyter-cache database before a parallel read: two processes that each find no
    database would both create its tables, and one of them fails ("table settings already exists")."""
    if app.parallel <= 1 or getattr(env.config, "nb_execution_mode", None) != "cache":
        return
    path = getattr(getattr(env, "mystnb_config", None), "execution_cache_path", "")
    if path:
        from jupyter_cache import get_cache

        pathlib.Path(path).mkdir(parents=True, exist_ok=True)
        get_cache(path).get_cache_limit()  # opening the database creates its tables


# --------------------------------------------------------------------------- launch buttons
def configure_repository(app: Sphinx, config) -> None:
    """Take the repository URL from the environment; drop launch buttons that would be broken."""
    opts = config.html_theme_options
    url = os.environ.get("BOOK_REPOSITORY_URL", "").strip() or (opts.get("repository_url") or "").strip()
    branch = os.environ.get("BOOK_REPOSITORY_BRANCH", "").strip()
    if branch:
        opts["repository_branch"] = branch
    if url:
        opts["repository_url"] = url
        opts["use_repository_button"] = True  # a link to the source next to the launch buttons
        return
    opts.pop("repository_url", None)
    launch = dict(opts.get("launch_buttons") or {})
    dropped = [k for k in LAUNCH_KEYS if launch.get(k)]
    for key in dropped:
        launch[key] = False if key == "thebe" else ""
    opts["launch_buttons"] = launch
    for key in ("use_repository_button", "use_edit_page_button", "use_issues_button"):
        opts[key] = False
    if dropped:
        logger.info("book_html: no repository URL (set repository.url in _config.yml or "
                    "BOOK_REPOSITORY_URL); launch buttons left out: %s", ", ".join(dropped))


def tidy_scripts(app: Sphinx, pagename, templatename, context, doctree) -> None:
    """Drop duplicated scripts, and sphinx-thebe's when thebe is off.

    sphinx-thebe (loaded by Jupyter Book) registers its configuration script twice with
    Sphinx 7.4, so every page throws "Identifier 'THEBE_JS_URL' has already been declared".
    The book has no live-code (thebe) button, so its scripts are not needed at all.
    """
    files = context.get("script_files")
    if not files:
        return
    launch = app.config.html_theme_options.get("launch_buttons") or {}
    thebe_on = bool(launch.get("thebe"))
    seen, kept = set(), []
    for js in files:
        filename = getattr(js, "filename", js)
        attributes = dict(getattr(js, "attributes", {}) or {})
        body = attributes.get("body", "") or ""
        if not thebe_on and ("THEBE_JS_URL" in body or str(filename or "").endswith("sphinx-thebe.js")):
            continue
        key = (str(filename), tuple(sorted((k, str(v)) for k, v in attributes.items())))
        if key in seen:
            continue
        seen.add(key)
        kept.append(js)
    context["script_files"] = kept


# --------------------------------------------------------------------------- admonition labels
class AdmonitionLabels(SphinxTransform):
    """Let ``{ref}`label``` name an admonition by its title (e.g. "Correction to the report").

    Sphinx gives a titled reference only to sections, figures, tables and code blocks; an
    admonition with ``:name: corr-x`` is an anonymous target, so ``{ref}`corr-x``` without an
    explicit text fails with "A title or caption not found". This registers the admonition's
    title as the reference text (runs after the std domain has collected the labels).
    """

    default_priority = 860  # after SphinxDomains (850)

    def apply(self, **kwargs) -> None:
        std = self.env.domains["std"]
        for node in self.document.findall(nodes.Admonition):
            titles = [c for c in node.children if isinstance(c, nodes.title)]
            if not titles or not node["ids"]:
                continue
            for name in node["names"]:
                if name not in std.labels:
                    std.labels[name] = (self.env.docname, node["ids"][0], titles[0].astext())


# --------------------------------------------------------------------------- numbered code figures
class LabelledCodeFigures(SphinxTransform):
    """Make the figure of a code cell labelled ``(fig-name)=`` a numbered figure.

    A MyST label in the markdown just before a code cell lands on the cell, which is neither a
    section nor a figure, so ``{numref}`` cannot number it and ``{ref}`` finds no title. Here
    the cell's image output is wrapped in a figure that carries the label, with the caption
    from ``mystnb: figure: caption:`` if the cell has one, otherwise from the cell's titles
    and axis labels (as the alt text). Runs before the std domain collects labels (850).
    """

    default_priority = 845

    def apply(self, **kwargs) -> None:
        for cell in list(self.document.findall(nodes.container)):
            if cell.get("nb_element") != "cell_code" or not any(i.startswith("fig-") for i in cell["ids"]):
                continue
            bundle = next((b for b in cell.findall(nodes.container) if b.get("nb_element") == "mime_bundle"
                           and any(str(c.get("mime_type", "")).startswith("image/") for c in b.children)), None)
            if bundle is None or isinstance(bundle.parent, nodes.figure):
                continue
            meta = (cell.get("cell_metadata") or {}).get("mystnb", {}) or {}
            caption = str((meta.get("figure") or {}).get("caption") or "").strip()
            if not caption:
                source = _SOURCES.cell(str(self.env.doc2path(self.env.docname)), cell.get("cell_index"))
                caption = describe_cell_source(source).removeprefix("Figure: ").removeprefix("Figure, ")
            figure = nodes.figure(ids=list(cell["ids"]), names=list(cell["names"]))
            for labelid in cell["ids"]:
                self.document.ids[labelid] = figure
            cell["ids"], cell["names"] = [], []
            bundle.replace_self(figure)
            figure += bundle
            figure += nodes.caption("", caption or _section_title(cell) or "Figure")


# --------------------------------------------------------------------------- index of key terms
_NO_INDEX_INSIDE = (nodes.title, nodes.caption, nodes.reference, nodes.literal, nodes.literal_block,
                    nodes.math, nodes.math_block, nodes.raw, nodes.target, nodes.term)


def _term_pattern(term: str) -> re.Pattern:
    def word(w: str) -> str:  # hyphen/en dash and straight/curly apostrophe are the same
        return "".join("[-–]" if c in "-–" else "['’]" if c in "'’" else re.escape(c) for c in w)

    body = r"\s+".join(word(w) for w in term.split())
    return re.compile(rf"(?<![\w-])({body})(?:s|es)?(?![\w-])", re.IGNORECASE)


class KeyTermIndex(SphinxTransform):
    """Index each key term of ``book_index_terms`` where a chapter first uses it in its prose.

    Chapters can add their own entries with MyST (```{index} term``` or {index}`term`); this
    makes the book's index of key terms complete without an entry in every chapter. Runs before
    the index domain collects the entries (SphinxDomains, 850).
    """

    default_priority = 840

    def apply(self, **kwargs) -> None:
        terms = list(self.config.book_index_terms or [])
        if not terms or self.env.docname in (self.config.book_index_skip or []):
            return
        patterns = [(term, _term_pattern(term)) for term in terms]
        done = set()
        for text in list(self.document.findall(nodes.Text)):
            parent = text.parent
            if parent is None or not any(isinstance(a, nodes.paragraph) for a in _ancestors(text)):
                continue
            if any(isinstance(a, _NO_INDEX_INSIDE) for a in _ancestors(text)):
                continue
            for term, pattern in patterns:
                if term in done:
                    continue
                match = pattern.search(str(text))
                if not match:
                    continue
                done.add(term)
                target_id = f"index-{self.env.new_serialno('index')}"
                index = addnodes.index(entries=[("single", term, target_id, "", None)], inline=True)
                target = nodes.target("", "", ids=[target_id])
                before, after = str(text)[:match.start()], str(text)[match.start():]
                pos = parent.index(text)
                parent.remove(text)
                new = [nodes.Text(before)] if before else []
                new += [index, target, nodes.Text(after)]
                for offset, node in enumerate(new):
                    parent.insert(pos + offset, node)
                break  # the rest of this text node is looked at no further for other terms


def _ancestors(node):
    parent = node.parent
    while parent is not None:
        yield parent
        parent = parent.parent


# --------------------------------------------------------------------------- alt text
def _string_of(node: ast.AST) -> str | None:
    """The text of a string literal or f-string (formatted parts shown as an ellipsis)."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        parts = []
        for v in node.values:
            if isinstance(v, ast.Constant) and isinstance(v.value, str):
                parts.append(v.value)
            else:
                parts.append("…")
        return "".join(parts)
    return None


def _clean(text: str) -> str:
    """Plain words from a matplotlib label: TeX commands to names, no $, braces or backslashes."""
    text = text.replace("$", "")
    text = re.sub(r"\\(d?dot)\s*\{?\s*\\?([a-zA-Z]+)\}?",
                  lambda m: f"{m.group(2)} {'double dot' if m.group(1) == 'ddot' else 'dot'}", text)
    text = re.sub(r"\\(mathrm|rm|text|mathbf|boldsymbol|bm|mathcal|mathit|operatorname|left|right)\b\s*", "", text)
    text = re.sub(r"\\[,;:! ]", " ", text)
    text = re.sub(r"\\([a-zA-Z]+)", r" \1", text)
    text = text.replace("{", "").replace("}", "").replace("\\", "")
    text = re.sub(r"\s+", " ", text).replace("( ", "(").replace(" )", ")")
    return text.strip(" ,;:")


def describe_cell_source(source: str) -> str:
    """Alt text made from the titles and axis labels a code cell sets, or ''."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        # IPython magics: drop lines starting with % or !
        cleaned = "\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!")))
        try:
            tree = ast.parse(cleaned)
        except SyntaxError:
            return ""
    titles, labels, explorers = [], [], []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        name = func.attr if isinstance(func, ast.Attribute) else func.id if isinstance(func, ast.Name) else ""
        if name.startswith("explore_"):
            explorers.append(name)
        texts = []
        if name in TITLE_CALLS + LABEL_CALLS and node.args:
            texts.append(_string_of(node.args[0]))
        for kw in node.keywords:
            if kw.arg in ("title", "xlabel", "ylabel", "label") and name in ("set", "subplots", "add_subplot"):
                texts.append(_string_of(kw.value))
        texts = [_clean(t) for t in texts if t]
        texts = [t for t in texts if t and t != "…"]
        if name in TITLE_CALLS or any(kw.arg == "title" for kw in node.keywords):
            titles.extend(t for t in texts if t not in titles)
        else:
            labels.extend(t for t in texts if t not in labels)
    text = ""
    if explorers:
        text = f"Default figure of the explorer {explorers[0]}() (run the notebook live to move the sliders)"
    if titles:
        text += (": " if text else "Figure: ") + "; ".join(titles[:4])
    if labels:
        text += (", " if text else "Figure, ") + "axes: " + ", ".join(labels[:6])
    return text


class _NotebookSources:
    """Cell sources of the notebooks of the build, read once."""

    def __init__(self):
        self._cache: dict[str, list[str]] = {}

    def cell(self, path: str, index) -> str:
        if path not in self._cache:
            sources: list[str] = []
            if path.endswith(".ipynb") and os.path.exists(path):
                import nbformat

                nb = nbformat.read(path, as_version=4)
                sources = [c.source for c in nb.cells]
            self._cache[path] = sources
        cells = self._cache[path]
        if isinstance(index, int) and 0 <= index < len(cells):
            return cells[index]
        return ""


def _section_title(node: nodes.Node) -> str:
    parent = node.parent
    while parent is not None:
        if isinstance(parent, nodes.section) and parent.children and isinstance(parent[0], nodes.title):
            return parent[0].astext()
        parent = parent.parent
    return ""


def _enclosing_cell(node: nodes.Node):
    parent = node.parent
    while parent is not None:
        if isinstance(parent, nodes.container) and parent.get("nb_element") == "cell_code":
            return parent
        parent = parent.parent
    return None


def _fallback_alt(app: Sphinx, node: nodes.Node, docname: str, kind: str) -> str:
    figure = node.parent if isinstance(node.parent, nodes.figure) else None
    if figure is not None:
        for child in figure.children:
            if isinstance(child, nodes.caption) and child.astext().strip():
                return child.astext().strip()
    cell = _enclosing_cell(node)
    text = ""
    if cell is not None:
        source = app.env.doc2path(docname)
        text = describe_cell_source(_SOURCES.cell(str(source), cell.get("cell_index")))
    if not text:
        section = _section_title(node)
        text = f"{kind} in the section “{section}”" if section else kind
    elif kind == "Animation":
        text = "Animation: " + text.removeprefix("Figure: ")
    return text


_SOURCES = _NotebookSources()
_IMG_NO_ALT = re.compile(r"<img\b(?![^>]*\balt\s*=)", re.IGNORECASE)
_JSHTML_FONT_AWESOME = re.compile(
    r"<link\b[^>]*href=[\"']https?://[^\"']*/font-awesome/[^\"']*[\"'][^>]*>\s*", re.IGNORECASE)


def keep_aspect_ratio(app: Sphinx, doctree: nodes.document, docname: str) -> None:
    """Size high-density figures by their width alone, so that they scale without distortion.

    A "retina" PNG from the kernel (``mechanics.plotting.use_book_style``) has twice the pixels
    of its displayed size and carries that size as ``width``/``height`` output metadata; MyST-NB
    writes both into the ``<img>`` style. The theme limits images to ``max-width: 100%``, so on
    a narrow screen a fixed height would squash the figure: the height is dropped and the
    browser keeps the PNG's aspect ratio (``height: auto``).
    """
    for img in doctree.findall(nodes.image):
        if img.get("width") and img.get("height") and not img.get("scale"):
            del img["height"]


def add_alt_text(app: Sphinx, doctree: nodes.document, docname: str) -> None:
    """Give every image of the page a non-empty alt attribute (see the module docstring)."""
    fallbacks = []
    for img in list(doctree.findall(nodes.image)):
        if (img.get("alt") or "").strip():
            continue
        img["alt"] = _fallback_alt(app, img, docname, "Figure")
        fallbacks.append(img["alt"])
    for raw in list(doctree.findall(nodes.raw)):
        if "html" not in raw.get("format", "").split():
            continue
        text = new = raw.astext()
        # matplotlib's to_jshtml player links Font Awesome 4 from a CDN for its button icons; the
        # book's players (mechanics.plotting.offline_player) carry inline SVG icons instead.
        new = _JSHTML_FONT_AWESOME.sub("", new)
        if _IMG_NO_ALT.search(new):
            alt = _fallback_alt(app, raw, docname, "Animation")
            escaped = alt.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
            new = _IMG_NO_ALT.sub(f'<img alt="{escaped}"', new)
            fallbacks.append(alt)
        if new != text:
            raw.replace_self(nodes.raw("", new, format=raw["format"]))
    if fallbacks:
        logger.info("book_html: alt text from code for %d image(s) in %s: %s", len(fallbacks), docname,
                    " | ".join(fallbacks))


# --------------------------------------------------------------------------- offline check
class _ExternalResources(HTMLParser):
    """Collects the URLs a page would fetch from another host."""

    ATTRS = {"script": ("src",), "img": ("src", "srcset"), "iframe": ("src",), "source": ("src", "srcset"),
             "audio": ("src",), "video": ("src", "poster"), "embed": ("src",), "object": ("data",)}
    LINK_RELS = {"stylesheet", "preload", "modulepreload", "icon", "shortcut", "apple-touch-icon",
                 "manifest", "prefetch", "preconnect", "dns-prefetch"}

    def __init__(self):
        super().__init__()
        self.found: list[str] = []
        self._in_style = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        for name in self.ATTRS.get(tag, ()):
            value = attrs.get(name) or ""
            if _is_external(value):
                self.found.append(f"<{tag} {name}={value}>")
        if tag == "link":
            rels = set((attrs.get("rel") or "").lower().split())
            if rels & self.LINK_RELS and _is_external(attrs.get("href") or ""):
                self.found.append(f"<link rel={attrs.get('rel')} href={attrs.get('href')}>")
        if tag == "style":
            self._in_style = True
        style = attrs.get("style") or ""
        self.found.extend(external_css_urls(style))

    def handle_endtag(self, tag):
        if tag == "style":
            self._in_style = False

    def handle_data(self, data):
        if self._in_style:
            self.found.extend(external_css_urls(data))


def _is_external(url: str) -> bool:
    url = url.strip().lower()
    return url.startswith(("http://", "https://", "//"))


_CSS_URL = re.compile(r"""(?:@import\s+(?:url\()?|url\()\s*['"]?([^'")\s;]+)""", re.IGNORECASE)


def external_css_urls(css: str) -> list[str]:
    """External URLs fetched by a stylesheet (``@import`` and ``url()``; data: URLs are fine)."""
    css = re.sub(r"/\*.*?\*/", "", css, flags=re.DOTALL)
    return [f"css {u}" for u in _CSS_URL.findall(css) if _is_external(u)]


def find_external_resources(outdir: pathlib.Path) -> dict[str, list[str]]:
    """Map each HTML/CSS file of ``outdir`` that loads something from another host to those URLs."""
    problems: dict[str, list[str]] = {}
    for path in sorted(outdir.rglob("*.html")):
        parser = _ExternalResources()
        parser.feed(path.read_text(encoding="utf-8", errors="replace"))
        if parser.found:
            problems[str(path.relative_to(outdir))] = sorted(set(parser.found))
    for path in sorted(outdir.rglob("*.css")):
        found = external_css_urls(path.read_text(encoding="utf-8", errors="replace"))
        if found:
            problems[str(path.relative_to(outdir))] = sorted(set(found))
    return problems


def check_offline(app: Sphinx, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    outdir = pathlib.Path(app.outdir)
    if not (outdir / "_static" / app.config.mathjax_path).exists():
        logger.warning("book_html: MathJax is not self-hosted: _static/%s is missing "
                       "(is sphinx-mathjax-offline installed and enabled?)", app.config.mathjax_path)
    for page, urls in find_external_resources(outdir).items():
        logger.warning("book_html: %s loads resources from the network (the book must work offline): %s",
                       page, ", ".join(urls[:5]))


#: MathJax's combined entry points. sphinx-mathjax-offline copies all of them; the book loads one
#: (``mathjax_path``), which fetches its fonts and autoloaded extensions from the folders beside it.
MATHJAX_BUNDLES = ("tex-chtml.js", "tex-chtml-full.js", "tex-chtml-full-speech.js", "tex-mml-chtml.js",
                   "mml-chtml.js", "tex-svg.js", "tex-svg-full.js", "tex-mml-svg.js", "mml-svg.js")


def prune_mathjax(outdir: pathlib.Path, keep: str) -> int:
    """Delete the MathJax entry points the book does not load (about 14 MB); return bytes freed.

    Only the combined bundles listed in :data:`MATHJAX_BUNDLES` go; the one named by ``keep``
    (the ``mathjax_path`` inside ``_static``) and every folder it loads from stay.
    """
    folder = outdir / "_static" / pathlib.PurePosixPath(keep).parent
    keep_name = pathlib.PurePosixPath(keep).name
    freed = 0
    for name in MATHJAX_BUNDLES:
        f = folder / name
        if name != keep_name and f.is_file():
            freed += f.stat().st_size
            f.unlink()
    return freed


#: The speech-rule locales of MathJax's accessibility engine the book keeps: it speaks English
#: (``en``, with ``base``), and ``nemeth`` is the English Braille code. The other ten locales
#: (about 3 MB) would only load if a reader switched MathJax's speech language.
SRE_LOCALES = ("base", "en", "nemeth")

#: MathJax files no reader's browser loads with the book's ``tex-chtml.js`` (about 1.4 MB): the
#: Node.js entry point and DOM adaptor (server-side rendering), the loader that fetches "the
#: latest" MathJax from a CDN, and the input processors other than the TeX one the bundle already
#: contains (AsciiMath, MathML, the separate TeX components); the TeX extensions that the bundle
#: autoloads (``input/tex/extensions``) stay, and so do both output renderers.
MATHJAX_UNLOADED = ("node-main.js", "adaptors", "latest.js", "input/asciimath.js", "input/tex-full.js",
                    "input/tex-base.js", "input/tex.js", "input/mml.js", "input/mml")


def prune_static(outdir: pathlib.Path) -> int:
    """Delete what no reader's browser loads from ``_static``; return bytes freed.

    * source maps (``*.map``, about 3.5 MB): a browser asks for them only with its developer tools open;
    * MathJax's speech-rule locales other than :data:`SRE_LOCALES`;
    * the MathJax files of :data:`MATHJAX_UNLOADED` (in every ``mathjax`` folder that has ``tex-chtml.js``).
    """
    static = outdir / "_static"
    doomed = list(static.rglob("*.map"))
    for folder in static.rglob("mathmaps"):
        doomed += [f for f in folder.glob("*.json") if f.stem not in SRE_LOCALES]
    for bundle in static.rglob("tex-chtml.js"):
        for name in MATHJAX_UNLOADED:
            target = bundle.parent / name
            doomed += sorted(p for p in target.rglob("*") if p.is_file()) if target.is_dir() else [target]
    freed = 0
    for f in doomed:
        if f.is_file():
            freed += f.stat().st_size
            f.unlink()
    return freed


def shrink_mathjax(app: Sphinx, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    if (pathlib.Path(app.outdir) / "_static" / app.config.mathjax_path).exists():
        prune_mathjax(pathlib.Path(app.outdir), app.config.mathjax_path)
    prune_static(pathlib.Path(app.outdir))


# -- images: a 256-colour palette instead of 32-bit pixels ------------------------------------------
#: The book's figures are line art on a plain background: a 256-colour palette keeps them visually
#: identical at about a quarter of the bytes (measured on the whole book: 17.3 MB of figures became
#: 4.4 MB). The frames of the animations, embedded as base64 PNG in the pages, get the same treatment.
_DATA_PNG = re.compile(r"data:image/png;base64,((?:[A-Za-z0-9+/=]|\\\n)+)")


def palette_png(raw: bytes, colours: int = 256) -> bytes:
    """A PNG re-encoded with a palette of at most ``colours`` colours; the original if that is not smaller.

    Opaque images are quantised by median cut; images with transparency by the octree method
    (which keeps the alpha channel). Text chunks (matplotlib's "Software" tag) are dropped.
    """
    from PIL import Image  # matplotlib's own dependency

    with Image.open(io.BytesIO(raw)) as im:
        if im.mode == "P":
            return raw
        rgba = im.convert("RGBA")
        if rgba.getextrema()[3][0] == 255:
            quantised = rgba.convert("RGB").quantize(colours, method=Image.Quantize.MEDIANCUT)
        else:
            quantised = rgba.quantize(colours, method=Image.Quantize.FASTOCTREE)
        out = io.BytesIO()
        quantised.save(out, "PNG", optimize=True)
    new = out.getvalue()
    return new if len(new) < len(raw) else raw


def _shrink_data_uri(match: re.Match) -> str:
    text = match.group(1)
    raw = base64.b64decode(text.replace("\\\n", ""))
    new = palette_png(raw)
    if new is raw:
        return match.group(0)
    encoded = base64.b64encode(new).decode("ascii")
    if "\\\n" in text:  # matplotlib's player splits the string in 76-character JavaScript lines
        encoded = "\\\n".join(encoded[i:i + 76] for i in range(0, len(encoded), 76))
    return "data:image/png;base64," + encoded


def _shrink_image_file(f: pathlib.Path) -> int:
    """Re-encode one figure file with a palette (in place); the bytes saved."""
    raw = f.read_bytes()
    new = palette_png(raw)
    if new is raw:
        return 0
    f.write_bytes(new)
    return len(raw) - len(new)


def _shrink_page(page: pathlib.Path) -> int:
    """Re-encode the PNG frames embedded in one page with a palette (in place); the bytes saved."""
    html = page.read_text(encoding="utf-8")
    if "data:image/png;base64," not in html:
        return 0
    new_html = _DATA_PNG.sub(_shrink_data_uri, html)
    if new_html == html:
        return 0
    page.write_text(new_html, encoding="utf-8")
    return len(html.encode()) - len(new_html.encode())


def _shrink_task(task: tuple[str, pathlib.Path]) -> int:
    kind, path = task
    return _shrink_image_file(path) if kind == "image" else _shrink_page(path)


def shrink_images(outdir: pathlib.Path, jobs: int = 1) -> int:
    """Re-encode the figures (``_images/*.png``) and the PNG frames embedded in the pages with a palette.

    The live part of the site (``live/``) is left alone. Returns the bytes saved. With ``jobs > 1``
    the files are shared out among that many processes, largest first (each file is re-encoded
    the same way whichever process does it, so the result is the same byte for byte).
    """
    tasks = [("image", f) for f in sorted((outdir / "_images").glob("*.png"))]
    tasks += [("page", page) for page in sorted(outdir.rglob("*.html"))
              if page.relative_to(outdir).parts[0] not in {"live", "_static"}]
    if jobs <= 1 or len(tasks) < 2:
        return sum(map(_shrink_task, tasks))
    import concurrent.futures
    import multiprocessing

    tasks.sort(key=lambda task: task[1].stat().st_size, reverse=True)    # the longest first
    with concurrent.futures.ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("fork")) as pool:
        return sum(pool.map(_shrink_task, tasks))


def on_shrink_images(app: Sphinx, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    saved = shrink_images(pathlib.Path(app.outdir), jobs=build_jobs())
    logger.info("book_html: figures re-encoded with a palette, %.1f MB saved", saved / 1e6)


def setup(app: Sphinx):
    app.connect("config-inited", configure_repository)
    app.connect("config-inited", configure_parallel)
    app.connect("env-before-read-docs", create_execution_cache)
    app.add_transform(AdmonitionLabels)
    app.add_config_value("book_index_terms", [], "env", list)
    app.add_config_value("book_index_skip", [], "env", list)
    app.add_transform(KeyTermIndex)
    app.add_transform(LabelledCodeFigures)
    app.connect("doctree-resolved", add_alt_text)
    app.connect("doctree-resolved", keep_aspect_ratio)
    app.connect("html-page-context", tidy_scripts, priority=900)
    # after sphinx-mathjax-offline (priority 500) has copied MathJax into _static
    app.connect("build-finished", check_offline, priority=900)
    app.connect("build-finished", shrink_mathjax, priority=600)
    app.connect("build-finished", on_shrink_images, priority=650)  # before the size check (800)
    # the book's stylesheet (wrapped outputs), shipped next to this extension
    static = pathlib.Path(__file__).parent / "static"
    app.connect("builder-inited", lambda a: a.config.html_static_path.append(str(static))
                if str(static) not in a.config.html_static_path else None)
    app.add_css_file("book.css")  # after the copy (500), before the size check (800)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
