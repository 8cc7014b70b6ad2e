"""The live book in a real browser (headless Chromium), with every request off 127.0.0.1 refused.

The HTML book (``_build/html``, built by ``.ci/run`` just before pytest, live part included; or
``BOOK_HTML=/path/to/html``) is served from 127.0.0.1. For each chapter of :data:`EXPLORER_CHAPTERS`
the test clicks the explorer's "Run this explorer live" button, waits for the working explorer (the
lean runner: Pyodide in a Web Worker, HTML controls in the page), moves a slider and checks that
the figure changed, with no error message, no stderr and no request to another host; and that
Python outlives a page. The chapters in the full in-browser JupyterLab (``live/lab/``), each
opened from its "Run this chapter live" link, are run by ``tests/test_browser_live_chapters.py``.
Screenshots before and after the slider move go to ``test-artifacts/screenshots/``. Every wait is
on a condition, bounded by a timeout.

Without a live part in the build (``BOOK_LIVE=0``) the tests are skipped locally and fail in CI.
"""

from __future__ import annotations

import os
import pathlib

import pytest

from browser_helpers import (NETWORK_OFF_ARGS, ROOT, OfflineBrowser, chromium_contexts, screenshot_path, serve,
                             unavailable)

pytestmark = pytest.mark.browser

BUILD = pathlib.Path(os.environ.get("BOOK_HTML", ROOT / "_build" / "html"))
LIVE = BUILD / "live"

#: Bounded waits (ms) on a loaded 2-core machine: a cold start downloads and starts Python.
LIVE_READY_MS = 300_000
FIGURE_CHANGE_MS = 60_000

#: Stderr texts allowed in an explorer's output: none. (The site's matplotlib wheel carries its font
#: list, so matplotlib's notice "building the font cache" would mean the repacking went wrong.)
HARMLESS_STDERR: tuple[str, ...] = ()

#: Chapters whose explorer is started live (double pendulum, heavy top, one rigid-body explorer, the
#: explorers of the chapters beyond the report on orbits and on action-angle variables, the rolling
#: disc, and the how-to chapter's explorer built in the cell itself with ``Explorer``).
EXPLORER_CHAPTERS = ["03_2_double_pendulum", "03_5_heavy_symmetric_top", "02_6_euler_equations",
                     "03_0_central_forces", "03_2b_canonical_theory", "03_6_stability_of_motion",
                     "03_7_rolling_without_slipping", "02_3d_your_own_system"]


@pytest.fixture(scope="module")
def site():
    if not (LIVE / "index.html").exists() or not (LIVE / "static" / "pyodide" / "pyodide-lock.json").exists():
        unavailable(f"{LIVE} holds no live book (built with BOOK_LIVE=0, or not built: run `jupyter-book build .`)")
    with serve(BUILD) as base:
        yield base


@pytest.fixture(scope="module")
def browser():
    """A headless Chromium with a fresh profile, service workers blocked and every request off
    127.0.0.1 refused and recorded (:class:`OfflineBrowser`), the network also switched off in the
    browser itself (:data:`NETWORK_OFF_ARGS`). The in-browser JupyterLab, which needs its service
    worker, is run by ``tests/test_browser_live_chapters.py``.
    """
    with chromium_contexts(("block",), extra_args=NETWORK_OFF_ARGS) as (context,):
        yield OfflineBrowser(context)


# --------------------------------------------------------------------------- in-page helpers
# The lean runner's explorer (book_live.js, class View): HTML controls, a message, the figure (a blob:
# URL of the PNG the worker rendered) and the stderr lines of the explorer's Python, if any.
IMAGE_JS = "() => { const i = document.querySelector('.book-live-lean .book-live-figure'); " \
           "return i && i.src ? i.src : null; }"
DIGEST_JS = f"""async () => {{
  const src = ({IMAGE_JS})();
  const bytes = new Uint8Array(await (await fetch(src)).arrayBuffer());
  const hash = await crypto.subtle.digest('SHA-256', bytes);
  return Array.from(new Uint8Array(hash)).map(b => b.toString(16).padStart(2, '0')).join('');
}}"""
MESSAGE_JS = """() => Array.from(document.querySelectorAll('.book-live-lean .book-live-message'))
                      .map(e => e.textContent).join(' ').trim()"""
STATE_JS = """() => { const c = document.querySelector('.book-live-explorer');
  const stderr = document.querySelector('.book-live-lean .book-live-stderr');
  const note = document.querySelector('.book-live-explorer-bar .book-live-note');
  return {state: c ? c.dataset.bookLive || '' : '', note: note ? note.textContent : '',
          stderr: stderr && !stderr.hidden ? stderr.textContent : '',
          failed: !!document.querySelector('.book-live-lean[data-failed="1"]'),
          seconds: c && c.dataset.bookLiveSeconds ? Number(c.dataset.bookLiveSeconds) : null,
          timings: c && c.dataset.bookLiveTimings ? JSON.parse(c.dataset.bookLiveTimings) : []}; }"""
CHANGED_JS = f"(before) => ({IMAGE_JS})() !== before || ({MESSAGE_JS})().includes('Not possible')"
#: Idle: no control change waiting for its figure.
IDLE_JS = "() => !document.querySelector('.book-live-lean[data-busy]')"


def error_outputs(page) -> list[str]:
    """What went wrong in the live explorer of ``page``: a start that failed, an explorer that stopped
    (its message), stderr of its Python."""
    st = page.evaluate(STATE_JS)
    bad = []
    if st["state"] == "failed":
        bad.append(f"the explorer did not start: {st['note']}")
    if st["failed"]:
        bad.append(f"the explorer stopped: {page.evaluate(MESSAGE_JS)}")
    if "Traceback" in page.evaluate(MESSAGE_JS):
        bad.append(f"a traceback in the explorer's message: {page.evaluate(MESSAGE_JS)[:400]}")
    if st["stderr"] and not any(h in st["stderr"] for h in HARMLESS_STDERR):
        bad.append(f"stderr output: {st['stderr'][:400]}")
    return bad


def page_errors(errors: list[str], console: list[str]) -> list[str]:
    """Script errors, without the one the test harness causes.

    The browser of the tests blocks service workers (so that every request goes through the
    offline filter); JupyterLite's registration then rejects, seen as ``pageerror: undefined``
    after Playwright's warning "Service Worker registration blocked by Playwright". JupyterLite
    works without its service worker (it syncs the kernel's files through its contents API).
    """
    blocked = any("Service Worker registration blocked by Playwright" in m for m in console)
    return [e for e in errors if e.startswith(("pageerror", "console.error"))
            and not (blocked and e == "pageerror: undefined")]


def start_explorer(page):
    """Click the first "Run this explorer live" button; wait until the explorer runs (or failed).
    Returns the note beside the button as it was just after the click."""
    button = page.locator(".book-live-explorer-bar button").first
    button.scroll_into_view_if_needed()
    button.click()
    first_note = page.evaluate(STATE_JS)["note"]
    page.wait_for_function("() => { const c = document.querySelector('.book-live-explorer');"
                           " return c && (c.dataset.bookLive === 'ready' || c.dataset.bookLive === 'failed'); }",
                           timeout=LIVE_READY_MS, polling=100)
    return first_note


def move_slider(page, key: str = "ArrowRight", presses: int = 1) -> None:
    handle = page.locator(".book-live-lean input[type=range]").first
    handle.scroll_into_view_if_needed()
    handle.focus()
    for _ in range(presses):
        handle.press(key)


def check_live_explorer(browser, site: str, chapter: str) -> list[str]:
    """Open the chapter page, start its explorer live, move a slider; return the problems found."""
    refused_before = len(browser.refused)
    with browser.page(width=1300, height=1000) as (page, errors):
        console = []
        page.on("console", lambda m: console.append(m.text))
        page.goto(f"{site}/book/{chapter}.html", wait_until="load")
        static = page.locator(".book-live-explorer .cell_output").first
        if page.locator(".book-live-explorer-bar button").count() == 0:
            return [f"{chapter}: no 'Run this explorer live' button on the page"]
        first_note = start_explorer(page)
        problems = error_outputs(page)
        if not ("starting Python in your browser" in first_note or "running in your browser" in first_note):
            problems.append(f"the note does not say what happens after the click: {first_note!r}")
        if problems:
            return problems
        if static.count() and static.is_visible():
            problems.append("the static figure is still shown next to the live explorer")
        note = page.locator(".book-live-explorer-bar .book-live-note").first.inner_text()
        if "running in your browser" not in note:
            problems.append(f"the note beside the button does not say the explorer runs: {note!r}")
        if page.locator("iframe").count():
            problems.append("the explorer opened a frame (JupyterLite), not the lean runner")
        page.locator(".book-live-lean input[type=range]").first.wait_for(state="visible")
        page.locator(".book-live-lean").first.scroll_into_view_if_needed()
        page.screenshot(path=str(screenshot_path(f"live_{chapter}_before")))
        before = page.evaluate(DIGEST_JS)
        for key, presses in (("ArrowRight", 1), ("ArrowLeft", 2)):
            src = page.evaluate(IMAGE_JS)
            move_slider(page, key, presses)
            page.wait_for_function(CHANGED_JS, arg=src, timeout=FIGURE_CHANGE_MS, polling=100)
            page.wait_for_function(IDLE_JS, timeout=FIGURE_CHANGE_MS, polling=100)
            if "Not possible" not in page.evaluate(MESSAGE_JS):
                break
        page.screenshot(path=str(screenshot_path(f"live_{chapter}_after")))
        if page.evaluate(DIGEST_JS) == before:
            problems.append(f"moving the slider did not change the figure (message: {page.evaluate(MESSAGE_JS)!r})")
        problems += error_outputs(page)
        problems += page_errors(errors, console)
    problems += [f"network request refused: {u}" for u in browser.refused[refused_before:]]
    return problems


@pytest.mark.parametrize("chapter", EXPLORER_CHAPTERS)
def test_explorer_runs_live(browser, site, chapter):
    if not (BUILD / "book" / f"{chapter}.html").exists():
        pytest.fail(f"book/{chapter}.html was not built")
    problems = check_live_explorer(browser, site, chapter)
    assert not problems, f"{chapter}:\n  " + "\n  ".join(problems)


def test_python_outlives_a_page(browser, site):
    """One Python for the book's pages (a SharedWorker with an extended lifetime): after a page with
    a running explorer is closed, the next page's explorer starts in the Python already running (its
    start has no "python" boot phase), and two pages open at once each drive their own explorer."""
    first, second = "02_6_euler_equations", "03_2_double_pendulum"
    with browser.page(width=1300, height=1000) as (page, errors):
        page.goto(f"{site}/book/{first}.html", wait_until="load")
        start_explorer(page)
        assert page.evaluate(STATE_JS)["state"] == "ready", error_outputs(page)
    with browser.page(width=1300, height=1000) as (page, errors):
        page.goto(f"{site}/book/{second}.html", wait_until="load")
        start_explorer(page)
        st = page.evaluate(STATE_JS)
        assert st["state"] == "ready", error_outputs(page)
        phases = [name for name, _ in st["timings"]]
        assert "python already running" in phases and "python" not in phases, st["timings"]
        with browser.page(width=1300, height=1000) as (other, other_errors):
            other.goto(f"{site}/book/{first}.html", wait_until="load")
            start_explorer(other)
            assert other.evaluate(STATE_JS)["state"] == "ready", error_outputs(other)
            for p in (page, other):          # each page's slider changes its own figure only
                src, untouched = p.evaluate(IMAGE_JS), (other if p is page else page).evaluate(DIGEST_JS)
                move_slider(p, "ArrowRight")
                p.wait_for_function(CHANGED_JS, arg=src, timeout=FIGURE_CHANGE_MS, polling=100)
                p.wait_for_function(IDLE_JS, timeout=FIGURE_CHANGE_MS, polling=100)
                assert (other if p is page else page).evaluate(DIGEST_JS) == untouched
                assert not error_outputs(p)
            assert not page_errors(errors + other_errors, [])

