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
    """A headless Chromium with a fresh profile; records refused requests and page errors."""

    def __init__(self, context):
        self.context = context
        self.refused: list[str] = []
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
        try:
            yield page, errors
        finally:
            page.close()


@contextlib.contextmanager
def offline_browser():
    """Start headless Chromium (skip/fail as :func:`unavailable` says when it is missing)."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:  # pragma: no cover
        unavailable("the Python playwright client is not installed")
    exe = chromium_path()
    if exe is None:
        unavailable("chromium not found (Debian: apt-get install chromium)")
    profile = tempfile.mkdtemp(prefix="chromium-profile-")
    try:
        with sync_playwright() as pw:
            context = pw.chromium.launch_persistent_context(
                profile, executable_path=exe, headless=True, args=CHROMIUM_ARGS,
                timeout=PAGE_TIMEOUT_MS, service_workers="block")
            try:
                yield OfflineBrowser(context)
            finally:
                context.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)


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
def serve(directory: pathlib.Path):
    """Serve ``directory`` over http on 127.0.0.1 (a free port), the way a reader's host serves it;
    yields the base URL. (From file:// Chromium forbids the fetches the search page makes.)"""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_QuietHandler, directory=str(directory)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)
