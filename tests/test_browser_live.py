"""The live book in a real browser (headless Chromium), with every request off 127.0.0.1 refused.

The HTML book (``_build/html``, built by ``.ci/run`` just before pytest, live part included; or
``BOOK_HTML=/path/to/html``) is served from 127.0.0.1. For three chapters the test clicks the
explorer's "Run this explorer live" button, waits for the working explorer (Python in the page:
JupyterLite, Pyodide kernel), moves a slider and checks that the figure changed, with no error
output and no request to another host. A fourth test opens a chapter in the full in-browser
JupyterLab (``live/lab/``) and runs all its cells. Screenshots before and after the slider move go
to ``test-artifacts/screenshots/``. Every wait is on a condition, bounded by a timeout.

Without a live part in the build (``BOOK_LIVE=0``) the tests are skipped locally and fail in CI.
"""

from __future__ import annotations

import contextlib
import os
import pathlib
import urllib.parse

import pytest

from browser_helpers import (FIND_NB, NETWORK_OFF_ARGS, ROOT, RUN_ALL_JS, RUN_STATE_JS, OfflineBrowser,
                             chromium_contexts, screenshot_path, serve, unavailable)

pytestmark = pytest.mark.browser

BUILD = pathlib.Path(os.environ.get("BOOK_HTML", ROOT / "_build" / "html"))
LIVE = BUILD / "live"

#: Bounded waits (ms) on a loaded 2-core machine: a cold start downloads and starts Python.
LIVE_READY_MS = 300_000
FIGURE_CHANGE_MS = 60_000
RUN_ALL_MS = 600_000

#: Stderr texts allowed in an explorer's output: none. (The site's matplotlib wheel carries its font
#: list, so matplotlib's notice "building the font cache" would mean the repacking went wrong.)
HARMLESS_STDERR: tuple[str, ...] = ()

#: Chapters whose explorer is started live (double pendulum, heavy top, one rigid-body explorer, and the
#: explorers of the chapters beyond the report on orbits and on action-angle variables).
EXPLORER_CHAPTERS = ["03_2_double_pendulum", "03_5_heavy_symmetric_top", "02_6_euler_equations",
                     "03_0_central_forces", "03_2b_canonical_theory", "03_6_stability_of_motion",
                     "03_7_rolling_without_slipping"]
#: The chapter run cell by cell in the in-browser JupyterLab.
LAB_CHAPTER = "02_5_inertia_tensor"


@pytest.fixture(scope="module")
def site():
    if not (LIVE / "index.html").exists() or not (LIVE / "static" / "pyodide" / "pyodide-lock.json").exists():
        unavailable(f"{LIVE} holds no live book (built with BOOK_LIVE=0, or not built: run `jupyter-book build .`)")
    with serve(BUILD) as base:
        yield base


@contextlib.contextmanager
def offline_browsers():
    """Two headless Chromiums from one Playwright (one per thread is allowed), each with a fresh
    profile and every request off 127.0.0.1 refused and recorded (:class:`OfflineBrowser`):

    * ``blocked``: service workers blocked, as in ``browser_helpers.offline_browser`` (the explorers);
    * ``with_sw``: JupyterLite may register its service worker (the in-browser JupyterLab gives the
      kernel its files through it); since a service worker's own requests may bypass the request
      filter, the network is also switched off in the browser itself (:data:`NETWORK_OFF_ARGS`).
    """
    with chromium_contexts(("block", "allow"), extra_args=NETWORK_OFF_ARGS) as (blocked, with_sw):
        yield {"blocked": OfflineBrowser(blocked), "with_sw": OfflineBrowser(with_sw)}


@pytest.fixture(scope="module")
def browsers():
    with offline_browsers() as b:
        yield b


# --------------------------------------------------------------------------- in-frame helpers
IMAGE_JS = "() => { const i = document.querySelector('.jp-OutputArea-output .widget-image, " \
           ".jp-OutputArea-output .jupyter-widgets img'); return i && i.src ? i.src : null; }"
DIGEST_JS = f"""async () => {{
  const src = ({IMAGE_JS})();
  const bytes = new Uint8Array(await (await fetch(src)).arrayBuffer());
  const hash = await crypto.subtle.digest('SHA-256', bytes);
  return Array.from(new Uint8Array(hash)).map(b => b.toString(16).padStart(2, '0')).join('');
}}"""
OUTPUTS_JS = """() => Array.from(document.querySelectorAll('.jp-OutputArea-output')).map(
    o => ({mime: o.getAttribute('data-mime-type') || '', text: (o.textContent || '').slice(0, 400)}))"""
MESSAGE_JS = """() => Array.from(document.querySelectorAll('.widget-html-content'))
                      .map(e => e.textContent).join(' ').trim()"""
CHANGED_JS = f"(before) => ({IMAGE_JS})() !== before || ({MESSAGE_JS})().includes('Not possible')"


def error_outputs(frame) -> list[str]:
    """Tracebacks and unexpected stderr in the JupyterLite output areas of ``frame``."""
    bad = []
    for out in frame.evaluate(OUTPUTS_JS):
        if out["mime"] == "application/vnd.jupyter.error" or "Traceback" in out["text"]:
            bad.append(f"error output: {out['text']}")
        elif out["mime"] == "application/vnd.jupyter.stderr" and not any(h in out["text"] for h in HARMLESS_STDERR):
            bad.append(f"stderr output: {out['text']}")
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
    """Click the first "Run this explorer live" button; return the explorer's frame."""
    button = page.locator(".book-live-explorer-bar button").first
    button.scroll_into_view_if_needed()
    button.click()
    handle = page.wait_for_selector("iframe.book-live-frame")
    frame = handle.content_frame()
    frame.wait_for_function(f"() => !!({IMAGE_JS})() || document.querySelector('.jp-OutputArea-output"
                            "[data-mime-type=\"application/vnd.jupyter.error\"]')",
                            timeout=LIVE_READY_MS, polling=250)
    return handle, frame


def move_slider(frame, key: str = "ArrowRight", presses: int = 1) -> None:
    handle = frame.locator(".widget-slider .noUi-handle").first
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
        handle, frame = start_explorer(page)
        problems = error_outputs(frame)
        if problems:
            return problems
        if static.count() and static.is_visible():
            problems.append("the static figure is still shown next to the live explorer")
        # the note beside the button follows the frame: it says the explorer is running
        page.wait_for_function("() => { const c = document.querySelector('.book-live-explorer');"
                               " return c && c.dataset.bookLive !== 'started'; }", timeout=FIGURE_CHANGE_MS,
                               polling=250)
        note = page.locator(".book-live-explorer-bar .book-live-note").first.inner_text()
        if "running in your browser" not in note:
            problems.append(f"the note beside the button does not say the explorer runs: {note!r}")
        frame.locator(".widget-slider").first.wait_for(state="visible")
        handle.scroll_into_view_if_needed()
        page.screenshot(path=str(screenshot_path(f"live_{chapter}_before")))
        before = frame.evaluate(DIGEST_JS)
        for key, presses in (("ArrowRight", 1), ("ArrowLeft", 2)):
            src = frame.evaluate(IMAGE_JS)
            move_slider(frame, key, presses)
            frame.wait_for_function(CHANGED_JS, arg=src, timeout=FIGURE_CHANGE_MS, polling=100)
            if "Not possible" not in frame.evaluate(MESSAGE_JS):
                break
        page.screenshot(path=str(screenshot_path(f"live_{chapter}_after")))
        if frame.evaluate(DIGEST_JS) == before:
            problems.append(f"moving the slider did not change the figure (message: {frame.evaluate(MESSAGE_JS)!r})")
        problems += error_outputs(frame)
        problems += page_errors(errors, console)
    problems += [f"network request refused: {u}" for u in browser.refused[refused_before:]]
    return problems


@pytest.mark.parametrize("chapter", EXPLORER_CHAPTERS)
def test_explorer_runs_live(browsers, site, chapter):
    if not (BUILD / "book" / f"{chapter}.html").exists():
        pytest.fail(f"book/{chapter}.html was not built")
    problems = check_live_explorer(browsers["blocked"], site, chapter)
    assert not problems, f"{chapter}:\n  " + "\n  ".join(problems)


# --------------------------------------------------------------------------- the full JupyterLab
NOTEBOOK_READY_JS = """(path) => {
  const nb = window.findTestNotebook && window.findTestNotebook(path);
  if (!nb || !nb.context.isReady) return false;
  const kernel = nb.sessionContext.session && nb.sessionContext.session.kernel;
  // A JupyterLite kernel reports its status only once it has started: connected is enough here,
  // the cells queue until it is ready.
  return !!kernel && kernel.connectionStatus === 'connected' && nb.content.widgets.length > 0;
}"""


FIRST_MARKDOWN_JS = """(path) => {
  const nb = window.findTestNotebook(path);
  const cell = nb.content.widgets.find(c => c.model.type === 'markdown');
  return cell ? (cell.node.innerText || '') : '';
}"""


def test_chapter_runs_in_jupyterlite(browsers, site):
    """The chapter's "Run this chapter live" link opens it in JupyterLab in the browser; all cells run."""
    path = f"book/{LAB_CHAPTER}.ipynb"
    browser = browsers["with_sw"]
    refused_before = len(browser.refused)
    with browser.page(width=1400, height=1000) as (page, errors):
        page.add_init_script(FIND_NB)
        page.goto(f"{site}/book/{LAB_CHAPTER}.html", wait_until="load")
        link = page.locator("a.book-live-button").first
        href = link.get_attribute("href")
        assert href and urllib.parse.parse_qs(urllib.parse.urlsplit(href).query).get("path") == [path], href
        with page.context.expect_page() as new_page:
            link.click()
        lab = new_page.value
        lab.add_init_script(FIND_NB)
        lab.set_default_timeout(LIVE_READY_MS)
        lab_errors, console = [], []
        lab.on("pageerror", lambda exc: lab_errors.append(f"pageerror: {exc}"))
        lab.on("console", lambda m: console.append(m.text))
        lab.on("console", lambda m: lab_errors.append(f"console.error: {m.text}") if m.type == "error" else None)
        try:
            lab.wait_for_load_state("load")
            if not lab.evaluate("() => typeof window.findTestNotebook === 'function'"):
                lab.evaluate(FIND_NB)
            lab.wait_for_function(NOTEBOOK_READY_JS, arg=path, timeout=LIVE_READY_MS, polling=500)
            lab.evaluate(RUN_ALL_JS, path)
            lab.wait_for_function(f"(p) => ({RUN_STATE_JS})(p).done", arg=path, timeout=RUN_ALL_MS, polling=500)
            state = lab.evaluate(RUN_STATE_JS, path)
            first_markdown = lab.evaluate(FIRST_MARKDOWN_JS, path)
            lab.screenshot(path=str(screenshot_path(f"live_lab_{LAB_CHAPTER}")))
        finally:
            lab.close()
        refused = browser.refused[refused_before:]
    assert state["errors"] == [], f"{path} in JupyterLite: {state['errors']}"
    assert state["pending"] == 0 and state["cells"] > 0, state
    assert refused == [], f"requests off 127.0.0.1: {refused}"
    assert not page_errors(errors + lab_errors, console), errors + lab_errors
    # MyST is rendered (jupyterlab-myst), as in the book: the objectives box, not its source
    assert "Learning objectives" in first_markdown, first_markdown[:400]
    assert ":class:" not in first_markdown and "```" not in first_markdown, first_markdown[:400]
