"""Shared machinery of the browser tests (marked ``browser``): headless Chromium, offline.

The tests drive Debian's ``chromium`` package through the Python ``playwright`` client
(``executable_path``; Playwright downloads no browser here). Every request to a host other
than this machine is refused, so a page that needs the network fails its test.

When Chromium or Playwright is missing the tests are skipped locally, but they FAIL when the
environment variable ``CI`` is set (``.ci/run`` installs Chromium), so CI cannot silently
not run them.
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import os
import pathlib
import re
import shutil
import tempfile
import threading
import urllib.parse

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "test-artifacts"

#: Bounded waits (milliseconds) for page conditions; generous for a loaded 2-core machine.
PAGE_TIMEOUT_MS = 60_000

CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
]

LOCAL_HOSTS = {"localhost", "127.0.0.1", "[::1]", "::1"}


def in_ci() -> bool:
    return bool(os.environ.get("CI"))


def unavailable(reason: str):
    """Skip locally; fail in CI (the browser tests must run there)."""
    if in_ci():
        pytest.fail(f"{reason} (CI is set: the browser tests must run; .ci/run installs chromium)")
    pytest.skip(reason)


def chromium_path() -> str | None:
    """The Chromium executable: $CHROMIUM, else Debian's /usr/bin/chromium, else PATH."""
    for candidate in (os.environ.get("CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium"),
                      shutil.which("chromium-browser")):
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    return None


def is_local_url(url: str) -> bool:
    """True for URLs that never leave this machine (file:, data:, blob:, about:, loopback hosts)."""
    parts = urllib.parse.urlsplit(url)
    if parts.scheme in ("file", "data", "blob", "about", "chrome-error", "devtools"):
        return True
    return parts.scheme in ("http", "https", "ws", "wss") and (parts.hostname or "") in LOCAL_HOSTS


class OfflineBrowser:
    """A headless Chromium context with a fresh profile; records refused requests and page errors.

    With ``intercept`` (the default) every request off this machine is aborted by a Playwright
    route. Routing switches the browser's HTTP cache off, so the live-book benchmark, which
    measures warm starts from that cache, passes ``intercept=False`` and relies on
    :data:`NETWORK_OFF_ARGS` instead; off-host requests that fail are then recorded as they fail.
    """

    def __init__(self, context, *, intercept: bool = True):
        self.context = context
        self.refused: list[str] = []
        self.intercept = intercept
        if intercept:
            context.route("**/*", self._route)

    def _route(self, route):
        url = route.request.url
        if is_local_url(url):
            route.continue_()
        else:
            self.refused.append(url)
            route.abort("internetdisconnected")

    @contextlib.contextmanager
    def page(self, *, width: int = 1280, height: int = 800):
        """A new page; yields ``(page, errors)`` where ``errors`` collects script errors."""
        page = self.context.new_page()
        page.set_viewport_size({"width": width, "height": height})
        page.set_default_timeout(PAGE_TIMEOUT_MS)
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(f"pageerror: {exc}"))
        page.on("console", lambda msg: errors.append(f"console.{msg.type}: {msg.text}")
                if msg.type == "error" else None)
        if not self.intercept:
            page.on("requestfailed", lambda r: None if is_local_url(r.url) else self.refused.append(r.url))
        try:
            yield page, errors
        finally:
            page.close()


#: Offline below the page too: every host name fails to resolve and every connection goes to a
#: closed proxy, except 127.0.0.1 (so requests a service worker makes cannot reach the network).
NETWORK_OFF_ARGS = ["--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1, EXCLUDE localhost",
                    "--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=127.0.0.1;localhost"]


@contextlib.contextmanager
def chromium_contexts(service_workers=("block",), *, extra_args=(), profiles=None):
    """Headless Chromium contexts from one Playwright, one per entry of ``service_workers``
    (``"block"`` or ``"allow"``), each with a fresh profile, or with the given ``profiles``
    (folders kept afterwards: a second browser on the same profile finds its HTTP cache); skip/fail
    as :func:`unavailable` says when Chromium or Playwright is missing."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:  # pragma: no cover
        unavailable("the Python playwright client is not installed")
    exe = chromium_path()
    if exe is None:
        unavailable("chromium not found (Debian: apt-get install chromium)")
    own = profiles is None
    if own:
        profiles = [tempfile.mkdtemp(prefix="chromium-profile-") for _ in service_workers]
    try:
        with sync_playwright() as pw:
            contexts = [pw.chromium.launch_persistent_context(
                profile, executable_path=exe, headless=True, args=CHROMIUM_ARGS + list(extra_args),
                timeout=PAGE_TIMEOUT_MS, service_workers=mode) for profile, mode in zip(profiles, service_workers)]
            try:
                yield contexts
            finally:
                for context in contexts:
                    context.close()
    finally:
        for profile in profiles if own else ():
            shutil.rmtree(profile, ignore_errors=True)


@contextlib.contextmanager
def offline_browser():
    """Start headless Chromium, every request off this machine refused (:class:`OfflineBrowser`)."""
    with chromium_contexts() as (context,):
        yield OfflineBrowser(context)


# --------------------------------------------------------------------------- driving JupyterLab
# In-page helpers shared by the desktop JupyterLab test and the in-browser (JupyterLite) one.
# The notebook panel of a chapter is found by path, not "current widget" (robust to restored tabs).
FIND_NB = """window.findTestNotebook = (path) => {
  const app = window.jupyterapp;
  if (!app || !app.shell) return null;
  for (const w of app.shell.widgets('main')) {
    if (w.context && w.context.path === path && w.content && w.sessionContext) return w;
  }
  return null;
};"""

RUN_ALL_JS = """async (path) => {
  const app = window.jupyterapp;
  const nb = window.findTestNotebook(path);
  app.shell.activateById(nb.id);
  await app.commands.execute('notebook:clear-all-cell-outputs');
  app.commands.execute('notebook:run-all-cells');  // not awaited: the test waits on the cells
  return true;
}"""

RUN_STATE_JS = """(path) => {
  const nb = window.findTestNotebook(path);
  const kernel = nb && nb.sessionContext.session && nb.sessionContext.session.kernel;
  if (!kernel) return {done: false, errors: [], pending: -1, status: 'no kernel'};
  const cells = nb.content.widgets.filter(c => c.model.type === 'code');
  const errors = [];
  // (called every few 100 ms during a run: only an error output is serialised, not the figures)
  cells.forEach((c, i) => { for (let j = 0; j < c.model.outputs.length; j++) {
    const item = c.model.outputs.get(j);
    if (item.type === 'error') { const o = item.toJSON(); errors.push(`cell ${i}: ${o.ename}: ${o.evalue}`); }
  } });
  // (cells outside the window may not be rendered: read the models, the prompt only if drawn)
  const pending = cells.filter(c => {
    const prompt = c.node && c.node.querySelector('.jp-InputPrompt');
    return c.model.executionCount === null || c.model.executionState === 'running' ||
           (!!prompt && prompt.textContent.includes('*'));
  });
  return {done: kernel.status === 'idle' && (pending.length === 0 || errors.length > 0),
          errors, pending: pending.length, cells: cells.length, status: kernel.status};
}"""


def screenshot_path(name: str) -> pathlib.Path:
    """Where a test saves a screenshot (``test-artifacts/screenshots/``, gitignored)."""
    path = ARTIFACTS / "screenshots" / f"{name}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    return path



class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    """Static files, no request log; WebAssembly and modules with their proper types (the live book)."""
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map,
                      ".wasm": "application/wasm", ".js": "text/javascript", ".mjs": "text/javascript"}

    def log_message(self, format, *args):  # noqa: A002 - the base class's name
        pass


@contextlib.contextmanager
def serve(directory: pathlib.Path, handler: type = None):
    """Serve ``directory`` over http on 127.0.0.1 (a free port), the way a reader's host serves it;
    yields the base URL. (From file:// Chromium forbids the fetches the search page makes.)
    ``handler``: a subclass of the static handler (the benchmark's counts the bytes served)."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0),
                                             functools.partial(handler or _QuietHandler, directory=str(directory)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


# ------------------------------------------------- the in-browser JupyterLab (tests/test_browser_live_chapters.py)
#: The text of the notebook's first markdown cell as drawn, once it is drawn. The cell is scrolled into
#: view first: JupyterLab may not draw cells outside the window, and an element that is not drawn has
#: no innerText of its own (the browser gives its textContent: the hidden editor's source too).
FIRST_MARKDOWN_JS = """(path) => {
  const nb = window.findTestNotebook(path);
  const i = nb.content.widgets.findIndex(c => c.model.type === 'markdown');
  if (i < 0) return '';
  nb.content.scrollToItem(i);
  return nb.content.widgets[i].node.innerText || '';
}"""

#: True once the first markdown cell is drawn as MyST: the objectives box, not its source.
MYST_DRAWN_JS = f"""(p) => {{ const t = ({FIRST_MARKDOWN_JS})(p);
  return t.includes('Learning objectives') && !t.includes(':class:') && !t.includes('```'); }}"""


def myst_drawn(text: str | None) -> bool:
    """The first markdown cell's drawn text (:data:`FIRST_MARKDOWN_JS`) shows MyST rendered."""
    return bool(text) and "Learning objectives" in text and ":class:" not in text and "```" not in text


#: The first numbered equation of a page of the HTML book: its id and its number, "(9.1)".
BOOK_EQUATION = re.compile(r'id="equation-([^"]+)">\s*<span class="eqno">(\([^<]*\))')


def book_equation(html: pathlib.Path) -> tuple[str, str] | None:
    """The label and number, ("eq-x", "(9.1)"), of the first numbered equation of a built page."""
    found = BOOK_EQUATION.search(html.read_text(encoding="utf-8")) if html.exists() else None
    return found.groups() if found else None

#: A labelled equation as jupyterlab-myst renders it (the element with the label's id, its number a
#: link to itself) and the first reference to it elsewhere in the chapter (an ``{eq}``): their texts.
#: The cell is scrolled into view first (JupyterLab may not draw cells outside the window).
EQUATION_JS = """([path, label]) => {
  const nb = window.findTestNotebook(path);
  const i = nb.content.widgets.findIndex(c => c.model.type === 'markdown' &&
      c.model.sharedModel.getSource().toLowerCase().includes('(' + label + ')'));
  if (i < 0) return {cell: -1};
  nb.content.scrollToItem(i);
  const eq = nb.node.querySelector(`.myst [id="${label}"]`);
  if (!eq) return {cell: i};
  const own = eq.querySelector(`a[href="#${label}"]`);
  const ref = Array.from(nb.node.querySelectorAll(`.myst a[href="#${label}"]`)).find(a => !eq.contains(a));
  return {cell: i, number: own ? own.textContent.trim() : eq.innerText, reference: ref ? ref.textContent.trim() : null};
}"""
