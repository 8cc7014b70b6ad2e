"""The book's Sphinx extension (_ext/book_html.py): alt text, launch buttons, offline check;
and a lint of the chapters' markdown for a MyST pitfall the browser test would see as raw TeX."""

import re
import sys
import types

import pytest

from browser_helpers import ROOT, is_local_url

sys.path.insert(0, str(ROOT / "_ext"))
import book_html  # noqa: E402


def test_alt_text_from_titles_and_labels():
    src = '''fig, (a, b) = plt.subplots(1, 2)
fig.suptitle("Energy drift")
a.set_title(f"step {h:.2f}")
a.set_xlabel(r"time $t$ (s)")
b.set(ylabel="energy error")
plt.show()'''
    assert book_html.describe_cell_source(src) == "Figure: Energy drift; step …, axes: time t (s), energy error"


def test_alt_text_for_an_explorer_and_magics():
    src = "%matplotlib inline\nfrom mechanics.widgets import explore_double_pendulum\nexplore_double_pendulum()"
    assert book_html.describe_cell_source(src).startswith("Default figure of the explorer explore_double_pendulum()")
    assert book_html.describe_cell_source("x = 1") == ""
    assert book_html.describe_cell_source("this is not python (") == ""


def test_external_resources_are_found(tmp_path):
    (tmp_path / "_static").mkdir()
    (tmp_path / "page.html").write_text(
        '<html><head><script src="https://cdn.example.org/x.js"></script>'
        '<script src="_static/local.js"></script>'
        '<link rel="stylesheet" href="//fonts.example.org/css">'
        '<a href="https://example.org/">a link is not a load</a>'
        '<style>@import url("https://fonts.example.org/f.css");</style></head>'
        '<body><img src="data:image/png;base64,AAAA" alt="x"></body></html>')
    (tmp_path / "_static" / "ok.css").write_text(
        "a{background:url(\"data:image/svg+xml;utf8,<svg xmlns='http://www.w3.org/2000/svg'/>\")}"
        "/* see https://example.org */ b{background:url(img/x.png)}")
    (tmp_path / "_static" / "bad.css").write_text("@font-face{src:url(https://fonts.example.org/a.woff2)}")
    found = book_html.find_external_resources(tmp_path)
    assert set(found) == {"page.html", "_static/bad.css"}
    assert len(found["page.html"]) == 3
    assert found["_static/bad.css"] == ["css https://fonts.example.org/a.woff2"]


def _config(**theme_options):
    return types.SimpleNamespace(html_theme_options=theme_options)


LAUNCH = {"binderhub_url": "https://mybinder.org", "colab_url": "https://colab.research.google.com"}


def test_no_repository_no_launch_buttons(monkeypatch):
    monkeypatch.delenv("BOOK_REPOSITORY_URL", raising=False)
    config = _config(repository_url="", launch_buttons=dict(LAUNCH), use_repository_button=True)
    book_html.configure_repository(None, config)
    opts = config.html_theme_options
    assert "repository_url" not in opts and not opts["use_repository_button"]
    assert not any(opts["launch_buttons"][k] for k in LAUNCH)


def test_repository_from_the_environment(monkeypatch):
    monkeypatch.setenv("BOOK_REPOSITORY_URL", "https://github.com/org/book")
    monkeypatch.setenv("BOOK_REPOSITORY_BRANCH", "gh-pages")
    config = _config(repository_url="", launch_buttons=dict(LAUNCH))
    book_html.configure_repository(None, config)
    opts = config.html_theme_options
    assert opts["repository_url"] == "https://github.com/org/book"
    assert opts["repository_branch"] == "gh-pages" and opts["use_repository_button"]
    assert opts["launch_buttons"] == LAUNCH


@pytest.mark.parametrize("url, local", [
    ("file:///tmp/x.html", True), ("data:image/png;base64,AA", True), ("blob:http://127.0.0.1/1", True),
    ("http://127.0.0.1:8888/lab", True), ("http://localhost:1/", True), ("https://cdn.jsdelivr.net/x", False),
    ("http://127.0.0.1.example.org/", False), ("wss://example.org/", False)])
def test_only_local_requests_are_allowed(url, local):
    assert is_local_url(url) is local


@pytest.mark.parametrize("term, text, found", [
    ("Noether's theorem", "by Noether’s theorem", "Noether’s theorem"),
    ("Euler-Lagrange equation", "the Euler–Lagrange equations", "Euler–Lagrange equations"),
    ("Poincaré section", "Poincaré  sections", "Poincaré  sections"),
    ("action", "a reaction, then the actions", "actions"),
    ("chaos", "chaotic motion", None),
])
def test_key_term_patterns(term, text, found):
    match = book_html._term_pattern(term).search(text)
    assert (match.group(0) if match else None) == found


def test_alt_text_reads_tex_labels_as_words():
    src = 'ax.set_xlabel(r"$\\dot\\varphi$ (rad/s)")\nax.set_ylabel(r"$V_{\\rm eff}$ (J)")'
    assert book_html.describe_cell_source(src) == "Figure, axes: varphi dot (rad/s), V_eff (J)"


# --------------------------------------------------------------------------- chapter markdown lint
LIST_MARKER = re.compile(r"^\s{0,3}([-+*]|\d{1,9}[.)])\s")
CODE_FENCE = re.compile(r"^\s*(`{3,}|~{3,})\s*(\S*)")


def broken_inline_math(markdown: str) -> list[str]:
    """Lines that cut an inline ``$...$`` with a line starting like a list item (``+ x``, ``- y``).

    Markdown reads such a line as a new list item, the formula falls apart and its TeX is shown
    raw. (The browser test sees the result; this says where it comes from.)
    """
    problems, dollars, fences = [], 0, []
    for number, line in enumerate(markdown.splitlines(), 1):
        fence = CODE_FENCE.match(line)
        if fence:
            if fences and fence.group(1)[0] == fences[-1][0][0] and len(fence.group(1)) >= len(fences[-1][0]) \
                    and not fence.group(2):
                fences.pop()
            else:
                fences.append((fence.group(1), fence.group(2)))
            dollars = 0
            continue
        if any(not info.startswith("{") or info.startswith(("{code", "{math")) for _, info in fences):
            continue  # code, not markdown
        if not line.strip():
            dollars = 0
            continue
        if dollars % 2 == 1 and LIST_MARKER.match(line):
            problems.append(f"line {number}: {line.strip()[:60]!r} continues an inline $...$ but reads as a list item")
        text = re.sub(r"`[^`]*`", "", line.replace("\\$", "").replace("$$", ""))
        dollars += text.count("$")
    return problems


def _book_markdown():
    import nbformat

    for path in sorted((ROOT / "book").rglob("*")):
        if ".ipynb_checkpoints" in path.parts:
            continue
        if path.suffix == ".md":
            yield path.relative_to(ROOT).as_posix(), path.read_text()
        elif path.suffix == ".ipynb":
            nb = nbformat.read(path, as_version=4)
            for i, cell in enumerate(nb.cells):
                if cell.cell_type == "markdown":
                    yield f"{path.relative_to(ROOT).as_posix()} cell {i}", cell.source


def test_no_inline_math_is_cut_by_a_list_marker():
    problems = [f"{where}, {p}" for where, text in _book_markdown() for p in broken_inline_math(text)]
    assert not problems, ("keep each inline formula on one line, or do not start a line inside it with "
                          "'+ ', '- ', '* ' or '1. ':\n" + "\n".join(problems))


def test_broken_inline_math_is_found():
    assert broken_inline_math("so $a = b\n+ c$ holds") == [
        "line 2: '+ c$ holds' continues an inline $...$ but reads as a list item"]
    assert broken_inline_math("- a list $x$\n- of $y$ items") == []
    assert broken_inline_math("```python\nx = '$'\n- 1\n```\n$$\na\n- b\n$$") == []


def test_prune_mathjax_keeps_the_loaded_bundle_and_its_folders(tmp_path):
    mj = tmp_path / "_static" / "mathjax"
    (mj / "output" / "chtml").mkdir(parents=True)
    for name in book_html.MATHJAX_BUNDLES:
        (mj / name).write_text("x" * 10)
    (mj / "output" / "chtml" / "fonts.js").write_text("f")
    freed = book_html.prune_mathjax(tmp_path, "mathjax/tex-chtml.js")
    assert freed == 10 * (len(book_html.MATHJAX_BUNDLES) - 1)
    assert sorted(p.name for p in mj.iterdir()) == ["output", "tex-chtml.js"]
    assert (mj / "output" / "chtml" / "fonts.js").exists()


def test_prune_static_drops_source_maps_and_foreign_speech_locales(tmp_path):
    static = tmp_path / "_static"
    maps = static / "mathjax" / "sre" / "mathmaps"
    maps.mkdir(parents=True)
    (static / "scripts").mkdir()
    for name in ("base", "en", "nemeth", "de", "fr", "hi"):
        (maps / f"{name}.json").write_text("{}")
    (static / "scripts" / "app.js").write_text("x" * 5)
    (static / "scripts" / "app.js.map").write_text("m" * 7)
    freed = book_html.prune_static(tmp_path)
    assert freed == 7 + 3 * 2
    assert sorted(p.stem for p in maps.iterdir()) == ["base", "en", "nemeth"]
    assert sorted(p.name for p in (static / "scripts").iterdir()) == ["app.js"]


def test_prune_static_drops_the_mathjax_files_the_chtml_bundle_never_loads(tmp_path):
    mj = tmp_path / "_static" / "mathjax"
    for rel in ("tex-chtml.js", "node-main.js", "latest.js", "adaptors/liteDOM.js", "input/asciimath.js",
                "input/tex-full.js", "input/tex-base.js", "input/tex.js", "input/mml.js",
                "input/mml/entities.js", "input/mml/extensions/mml3.js", "input/tex/extensions/mathtools.js",
                "output/chtml.js", "output/svg.js", "a11y/sre.js", "ui/menu.js"):
        (mj / rel).parent.mkdir(parents=True, exist_ok=True)
        (mj / rel).write_text("x")
    freed = book_html.prune_static(tmp_path)
    left = sorted(p.relative_to(mj).as_posix() for p in mj.rglob("*") if p.is_file())
    assert left == ["a11y/sre.js", "input/tex/extensions/mathtools.js", "output/chtml.js", "output/svg.js",
                    "tex-chtml.js", "ui/menu.js"]
    assert freed == 10


def _figure_png(transparent=False):
    import io

    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    fig = Figure(figsize=(3, 2), dpi=100)
    ax = fig.subplots()
    import numpy as np
    x = np.linspace(0, 6, 200)
    for k in range(5):
        ax.plot(x, np.sin(x + k), lw=0.8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", transparent=transparent)
    return buf.getvalue()


@pytest.mark.parametrize("transparent", [False, True])
def test_palette_png_is_smaller_and_looks_the_same(transparent):
    import io

    import numpy as np
    from PIL import Image
    raw = _figure_png(transparent)
    new = book_html.palette_png(raw)
    assert len(new) < 0.6 * len(raw)
    a = np.asarray(Image.open(io.BytesIO(raw)).convert("RGBA"), dtype=float)
    b = np.asarray(Image.open(io.BytesIO(new)).convert("RGBA"), dtype=float)
    assert a.shape == b.shape
    assert np.abs(a - b).mean() < 2.0               # of 255: the eye sees no difference
    assert np.abs(a[..., 3] - b[..., 3]).mean() < 2.0   # transparency kept
    assert book_html.palette_png(new) is new        # a palette image is left as it is


def test_shrink_images_rewrites_figures_and_embedded_frames_but_not_the_live_site(tmp_path):
    import base64
    raw = _figure_png()
    (tmp_path / "_images").mkdir()
    (tmp_path / "_images" / "f.png").write_bytes(raw)
    b64 = base64.b64encode(raw).decode()
    split = "\\\n".join(b64[i:i + 76] for i in range(0, len(b64), 76))
    page = f'<img src="data:image/png;base64,{b64}"><script>frames[0] = "data:image/png;base64,{split}";</script>'
    (tmp_path / "book").mkdir()
    (tmp_path / "book" / "p.html").write_text(page)
    (tmp_path / "live").mkdir()
    (tmp_path / "live" / "p.html").write_text(page)
    saved = book_html.shrink_images(tmp_path)
    assert saved > 0
    assert (tmp_path / "_images" / "f.png").stat().st_size < len(raw)
    assert (tmp_path / "live" / "p.html").read_text() == page
    html = (tmp_path / "book" / "p.html").read_text()
    uris = book_html._DATA_PNG.findall(html)
    assert len(uris) == 2
    for text in uris:
        png = base64.b64decode(text.replace("\\\n", ""))
        assert png.startswith(b"\x89PNG") and len(png) < len(raw)
    assert "\\\n" in uris[1] and "\\\n" not in uris[0]


def test_shrink_images_in_two_processes_gives_the_same_bytes_as_in_one(tmp_path):
    import base64
    import shutil
    raw = _figure_png()
    site = tmp_path / "one"
    (site / "_images").mkdir(parents=True)
    (site / "book").mkdir()
    b64 = base64.b64encode(raw).decode()
    for k in range(3):
        (site / "_images" / f"f{k}.png").write_bytes(raw)
        (site / "book" / f"p{k}.html").write_text(f'<img src="data:image/png;base64,{b64}">' * (k + 1))
    (site / "book" / "plain.html").write_text("<p>no figure</p>")
    shutil.copytree(site, tmp_path / "two")
    saved_one = book_html.shrink_images(site, jobs=1)
    saved_two = book_html.shrink_images(tmp_path / "two", jobs=2)
    assert saved_one == saved_two > 0
    for f in sorted(site.rglob("*.*")):
        assert (tmp_path / "two" / f.relative_to(site)).read_bytes() == f.read_bytes(), f


def test_build_jobs_from_the_environment():
    assert book_html.build_jobs({"BOOK_BUILD_JOBS": "3"}) == 3
    assert book_html.build_jobs({"BOOK_BUILD_JOBS": " 1 "}) == 1
    assert book_html.build_jobs({}) >= 1                     # default: the cores this process may use
    for bad in ("two", "0", "-1", "1.5"):
        with pytest.raises(ValueError, match="BOOK_BUILD_JOBS"):
            book_html.build_jobs({"BOOK_BUILD_JOBS": bad})
