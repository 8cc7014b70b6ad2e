"""The HTML book in a real browser (headless Chromium), with all network access refused.

Every page of the table of contents is opened from ``_build/html`` and must show: no script
errors, every equation typeset by the self-hosted MathJax (no raw TeX left), every image
loaded and described by alt text, every animation's controls present and playing, every
explorer cell showing its default figure on a page that says how to get the live sliders. A
screenshot of each chapter's first screen goes to ``test-artifacts/screenshots/``.

The pages are served from 127.0.0.1 by a small HTTP server in the test (as a reader's host
would serve them). The book is the one ``.ci/run`` builds just before pytest (``_build/html``); when it is
missing or older than its sources the fixture builds it (several minutes: it executes every
notebook, cached). ``BOOK_HTML=/path/to/html`` tests another build.
"""

from __future__ import annotations

import os
import pathlib
import re
import subprocess
import sys

import pytest

from browser_helpers import ROOT, offline_browser, screenshot_path, serve
from test_book_structure import toc_files

pytestmark = pytest.mark.browser

BUILD = pathlib.Path(os.environ.get("BOOK_HTML", ROOT / "_build" / "html"))
EXTRA_PAGES = ["genindex", "search"]  # pages Sphinx makes that readers reach from every page
SKIP_DIRS = {"_static", "_sources", "_images", "_downloads", "live"}  # live/: JupyterLite (test_browser_live.py)
CONTROL_TITLES = {"Decrease speed", "First frame", "Previous frame", "Play backwards", "Pause", "Play",
                  "Next frame", "Last frame", "Increase speed"}


SOURCE_SUFFIXES = {".ipynb", ".md", ".bib", ".yml", ".py", ".html", ".png", ".svg", ".jpg"}


def _sources_mtime() -> float:
    """Newest modification time of the book's sources (config, extension, chapters, images)."""
    paths = [ROOT / "_config.yml", ROOT / "_toc.yml", *ROOT.glob("_ext/**/*"), *ROOT.glob("book/**/*")]
    return max((p.stat().st_mtime for p in paths if p.is_file() and p.suffix in SOURCE_SUFFIXES
                and ".ipynb_checkpoints" not in p.parts), default=0.0)


@pytest.fixture(scope="module")
def browser():
    with offline_browser() as b:
        yield b


@pytest.fixture(scope="module")
def book(browser) -> pathlib.Path:
    """The built HTML book; built here when missing or stale (only for the default location)."""
    index = BUILD / "index.html"
    if "BOOK_HTML" in os.environ:
        assert index.exists(), f"BOOK_HTML={BUILD} holds no built book"
        return BUILD
    if not index.exists() or index.stat().st_mtime < _sources_mtime():
        jb = pathlib.Path(sys.executable).with_name("jupyter-book")
        cmd = [str(jb) if jb.exists() else "jupyter-book", "build", str(ROOT)]
        out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=3600)
        assert out.returncode == 0 and index.exists(), f"book build failed:\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}"
    return BUILD


@pytest.fixture(scope="module")
def site(book):
    """The built book served on 127.0.0.1 (a free port), the way a reader's host serves it.

    (From file:// Chromium forbids the fetches the search page makes for its result summaries.)
    """
    with serve(book) as base:
        yield base


# --------------------------------------------------------------------------- page checks (in the page)
WAIT_MATH_JS = """() => {
  const maths = document.querySelectorAll('.math');
  if (maths.length === 0) return true;
  if (!(window.MathJax && MathJax.startup && MathJax.startup.promise)) return false;
  return Array.from(maths).every(m => m.querySelector('mjx-container') !== null);
}"""

PAGE_REPORT_JS = r"""() => {
  const skip = 'pre, code, script, style, textarea, mjx-container, .cell_input, .highlight, .MathJax';
  // Prose text only: drop code, already-typeset math and scripts.
  const clone = document.querySelector('main, article, body').cloneNode(true);
  clone.querySelectorAll(skip).forEach(e => e.remove());
  const text = clone.textContent;
  // Raw TeX left in the prose: one snippet per stretch of text (matches closer than 80 chars merge).
  const hits = [];
  for (const re of [/\$\$/g, /\\\(/g, /\\\)/g, /\\\[/g, /\\\]/g, /\\begin\{/g, /\\[a-zA-Z]{2,}/g]) {
    for (const m of text.matchAll(re)) hits.push(m.index);
  }
  hits.sort((a, b) => a - b);
  const rawTex = [];
  let last = -1e9;
  for (const i of hits) {
    if (i - last > 80) rawTex.push(text.slice(Math.max(0, i - 60), i + 60).replace(/\s+/g, ' '));
    last = i;
  }
  const images = Array.from(document.images).map(i => ({
    src: (i.getAttribute('src') || '').slice(0, 120), alt: i.getAttribute('alt'),
    complete: i.complete, width: i.naturalWidth,
  }));
  return {
    nMath: document.querySelectorAll('.math').length,
    nTypeset: document.querySelectorAll('.math mjx-container').length,
    mathErrors: Array.from(document.querySelectorAll('mjx-merror, [data-mjx-error]'))
      .map(e => (e.getAttribute('data-mjx-error') || e.textContent).slice(0, 120)),
    rawTex: rawTex.slice(0, 10),
    images,
    animations: Array.from(document.querySelectorAll('div.animation')).map(a => a.querySelector('img') && a.querySelector('img').id),
    // Explorer cells (the code calls explore_...()): each must leave a figure, and the page must
    // tell the reader how to get the live sliders.
    explorers: Array.from(document.querySelectorAll('div.cell')).filter(c => {
      const src = c.querySelector('.cell_input');
      return src && src.textContent.split('\n').some(l => /(^|[^\w.])explore_\w+\s*\(/.test(l) && !/^\s*def\s/.test(l));
    }).map(c => ({code: c.querySelector('.cell_input').textContent.trim().slice(0, 80),
                  hasFigure: c.querySelector('.cell_output img') !== null})),
    saysHowToGoLive: /\blive\b/i.test(text) && /slider/i.test(text),
  };
}"""


def _bad_images(images: list[dict]) -> list[str]:
    bad = []
    for img in images:
        alt = (img["alt"] or "").strip()
        if not img["complete"] or img["width"] == 0:
            bad.append(f"not loaded: {img['src']}")
        if not alt or alt.lower().endswith((".png", ".jpg", ".jpeg", ".svg", ".gif")) or "_images/" in alt:
            bad.append(f"no alt text: {img['src']} (alt={img['alt']!r})")
    return bad


def _check_animation(page, img_id: str) -> list[str]:
    """The jshtml player of ``img_id``: controls present; Play advances the frame."""
    anim_id = img_id.removeprefix("_anim_img")
    player = page.locator(f"div.animation:has(#{img_id})")
    titles = set(player.locator("button").evaluate_all("bs => bs.map(b => b.title)"))
    problems = [f"animation {anim_id}: missing controls {sorted(CONTROL_TITLES - titles)}"] \
        if not CONTROL_TITLES <= titles else []
    slider = page.locator(f"#_anim_slider{anim_id}")
    if slider.count() != 1:
        return problems + [f"animation {anim_id}: no frame slider"]
    page.wait_for_function(f"() => typeof window['anim{anim_id}'] !== 'undefined'")
    start = slider.input_value()
    src0 = page.eval_on_selector(f"#{img_id}", "i => i.src")
    play = player.locator("button[title='Play']")
    if play.is_visible():
        play.scroll_into_view_if_needed()
        play.click()
    else:  # a player inside a collapsed output: press the button without showing it
        play.dispatch_event("click")
    try:  # playing: the frame index moves and another picture is shown
        page.wait_for_function(
            "([s, v, i, src]) => document.getElementById(s).value !== v && document.getElementById(i).src !== src",
            arg=[f"_anim_slider{anim_id}", start, img_id, src0])
    except Exception:  # noqa: BLE001 - report, do not crash the page loop
        return problems + [f"animation {anim_id}: Play did not show another frame (frame index {start}, "
                           f"now {slider.input_value()})"]
    player.locator("button[title='Pause']").dispatch_event("click")
    return problems


def check_page(browser, url: str, shot: str | None = None) -> list[str]:
    """Open ``url`` offline and return every problem found (empty: the page is fine)."""
    refused_before = len(browser.refused)
    with browser.page() as (page, errors):
        page.goto(url, wait_until="load")
        page.wait_for_function(WAIT_MATH_JS)
        page.wait_for_function("() => Array.from(document.images).every(i => i.complete)")
        report = page.evaluate(PAGE_REPORT_JS)
        if shot:
            page.evaluate("() => window.scrollTo(0, 0)")
            page.screenshot(path=str(screenshot_path(shot)))
        problems = []
        if report["nTypeset"] < report["nMath"]:
            problems.append(f"{report['nMath'] - report['nTypeset']} of {report['nMath']} equations not typeset")
        problems += [f"MathJax error: {e}" for e in report["mathErrors"]]
        problems += [f"raw TeX in the text: …{t}…" for t in report["rawTex"]]
        problems += _bad_images(report["images"])
        problems += [f"explorer cell without its default figure: {e['code']!r}"
                     for e in report["explorers"] if not e["hasFigure"]]
        if report["explorers"] and not report["saysHowToGoLive"]:
            problems.append("the page has explorers but does not say how to get the live sliders "
                            "(the live book's 'Run this explorer live' button says it)")
        for img_id in report["animations"]:
            if not img_id:
                problems.append("an animation without its frame image")
                continue
            problems += _check_animation(page, img_id)
        problems += errors
    problems += [f"network request refused: {u}" for u in browser.refused[refused_before:]]
    return problems


# --------------------------------------------------------------------------- tests
@pytest.mark.parametrize("name", toc_files())
def test_chapter_page(browser, book, site, name):
    assert (book / f"{name}.html").exists(), f"{name}.html was not built"
    problems = check_page(browser, f"{site}/{name}.html", shot=pathlib.PurePosixPath(name).name)
    assert not problems, f"{name}:\n  " + "\n  ".join(problems)


@pytest.mark.parametrize("name", EXTRA_PAGES)
def test_generated_page(browser, site, name):
    problems = check_page(browser, f"{site}/{name}.html", shot=name)
    assert not problems, f"{name}:\n  " + "\n  ".join(problems)


def test_search_finds_a_key_term(browser, site):
    refused_before = len(browser.refused)
    with browser.page() as (page, errors):
        page.goto(f"{site}/search.html?q=Noether", wait_until="load")
        page.wait_for_function("() => document.querySelectorAll('#search-results li').length > 0")
        page.wait_for_function("() => !document.querySelector('#search-progress') || "
                               "document.querySelector('#search-progress').textContent.trim() !== ''")
        page.screenshot(path=str(screenshot_path("search_noether")))
        assert not errors, errors
    assert browser.refused[refused_before:] == []


def test_every_other_page(browser, book, site):
    """Pages not in the toc (index redirect, proof/exercise lists, ...) load cleanly too."""
    listed = {f"{n}.html" for n in toc_files() + EXTRA_PAGES}
    others = [p.relative_to(book).as_posix() for p in sorted(book.rglob("*.html"))]
    others = [p for p in others if p not in listed and not SKIP_DIRS & set(p.split("/"))]
    problems = {}
    for rel in others:
        html = (book / rel).read_text(encoding="utf-8", errors="replace")
        match = re.search(r'http-equiv="refresh"[^>]*url=([^"\s>]+)', html, re.IGNORECASE)
        if match:  # a redirect (the root index.html): its target must exist
            target = ((book / rel).parent / match.group(1)).resolve()
            problems[rel] = [] if target.exists() else [f"redirect to missing {target}"]
        else:
            problems[rel] = check_page(browser, f"{site}/{rel}")
    problems = {k: v for k, v in problems.items() if v}
    assert not problems, "\n".join(f"{k}: {v}" for k, v in problems.items())


ICON_REPORT_JS = """() => Array.from(document.querySelectorAll('div.animation .anim-buttons button')).map(b => {
  const svg = b.querySelector('svg');
  const r = svg ? svg.getBoundingClientRect() : null;
  const fill = svg ? getComputedStyle(svg).fill : '';
  return {title: b.title, svg: !!svg, w: r ? r.width : 0, h: r ? r.height : 0, fill: fill,
          shapes: svg ? svg.querySelectorAll('rect, polygon, path').length : 0,
          text: b.textContent.trim()};
})"""


def _inked_pixels(png: bytes) -> int:
    """Pixels of a button screenshot that differ clearly from its background (its most common colour)."""
    import io

    from PIL import Image

    im = Image.open(io.BytesIO(png)).convert("L")
    hist = im.histogram()
    background = max(range(256), key=hist.__getitem__)
    return sum(n for level, n in enumerate(hist) if abs(level - background) > 60)


def test_every_animation_button_draws_its_icon(browser, book, site):
    """Each of the nine player buttons of every animation shows an SVG icon that is really painted.

    A font-dependent glyph can be an empty box on a reader's system; the icons are inline SVG, and
    here each must have a non-zero box, a painted fill and visible ink in a screenshot of the button.
    """
    pages = [p for p in sorted(book.rglob("*.html")) if not SKIP_DIRS & set(p.relative_to(book).parts)
             and 'class="animation"' in p.read_text(encoding="utf-8", errors="replace")]
    if not pages:
        pytest.skip("the build has no animation")
    problems = []
    for path in pages:
        rel = path.relative_to(book).as_posix()
        with browser.page() as (page, errors):
            page.goto(f"{site}/{rel}", wait_until="load")
            buttons = page.evaluate(ICON_REPORT_JS)
            if len(buttons) % 9 or not buttons:
                problems.append(f"{rel}: {len(buttons)} player buttons (9 per animation expected)")
            for b in buttons:
                if not b["svg"] or b["w"] <= 0 or b["h"] <= 0 or not b["shapes"]:
                    problems.append(f"{rel}: button {b['title']!r} has no drawn SVG icon ({b})")
                elif b["fill"] in ("none", "rgba(0, 0, 0, 0)", "transparent"):
                    problems.append(f"{rel}: button {b['title']!r} icon is not painted (fill {b['fill']})")
            first = page.locator("div.animation").first
            first.scroll_into_view_if_needed()
            for k in range(min(9, first.locator(".anim-buttons button").count())):
                button = first.locator(".anim-buttons button").nth(k)
                ink = _inked_pixels(button.screenshot())
                if ink < 12:
                    problems.append(f"{rel}: the icon of {button.get_attribute('title')!r} shows no ink ({ink} px)")
            problems += [f"{rel}: {e}" for e in errors]
    assert not problems, "\n".join(problems)
