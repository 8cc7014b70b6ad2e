"""Live exploration in JupyterLab, in a real browser (headless Chromium).

JupyterLab is started on localhost (a free port, token authentication, a temporary copy of
``book/`` as its root, no browser of its own; stopped at the end). For a chapter with an
explorer the test opens the notebook, runs all cells, moves one slider of the first explorer
(the first code cell that calls an ``explore_...(...)`` function) and asserts that the
explorer's figure changed (the ``src`` of the explorer's ipywidgets ``Image``).

``BOOK_SOURCE=/path/to/book`` tests the notebooks of another folder.
"""

from __future__ import annotations

import contextlib
import json
import os
import pathlib
import secrets
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
import warnings

import pytest

from browser_helpers import FIND_NB, ROOT, RUN_ALL_JS, RUN_STATE_JS, in_ci, offline_browser, screenshot_path

pytestmark = pytest.mark.browser

BOOK_SOURCE = pathlib.Path(os.environ.get("BOOK_SOURCE", ROOT / "book"))
SERVER_START_S = 120
KERNEL_READY_MS = 180_000  # notebook open and its kernel idle
RUN_ALL_MS = 600_000  # a chapter executes in well under a minute; generous for a loaded machine
FIGURE_CHANGE_MS = 120_000

# One chapter of each part with an explorer: the double pendulum, and a rigid body.
EXPLORER_CHAPTERS = ["03_2_double_pendulum.ipynb", "02_6_euler_equations.ipynb"]

LAB_SETTINGS = {
    # Render every cell (no virtual scrolling), so the test sees the explorer's DOM.
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    # No news or update checks (the machine is offline, and the test should be quiet).
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {"fetchNews": "false",
                                                                        "checkForUpdates": False},
}


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_server(proc: subprocess.Popen, url: str, log: pathlib.Path) -> None:
    deadline = time.monotonic() + SERVER_START_S
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"JupyterLab exited ({proc.returncode}):\n{log.read_text()[-3000:]}")
        try:
            with urllib.request.urlopen(url, timeout=5) as response:
                if response.status == 200:
                    return
        except OSError:
            pass
        time.sleep(0.25)
    raise RuntimeError(f"JupyterLab did not answer within {SERVER_START_S} s:\n{log.read_text()[-3000:]}")


@contextlib.contextmanager
def jupyterlab(root_dir: pathlib.Path, work: pathlib.Path):
    """Run JupyterLab on 127.0.0.1 with token auth; yield its base URL and token."""
    port, token = _free_port(), secrets.token_hex(16)
    settings = work / "lab-settings"
    for rel, value in LAB_SETTINGS.items():
        (settings / rel).parent.mkdir(parents=True, exist_ok=True)
        (settings / rel).write_text(json.dumps(value))
    env = dict(os.environ,
               PATH=f"{pathlib.Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
               JUPYTER_CONFIG_DIR=str(work / "config"), JUPYTER_RUNTIME_DIR=str(work / "runtime"),
               JUPYTERLAB_SETTINGS_DIR=str(settings), JUPYTERLAB_WORKSPACES_DIR=str(work / "workspaces"),
               MPLBACKEND="module://matplotlib_inline.backend_inline")
    log = work / "jupyterlab.log"
    cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1", f"--port={port}",
           "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}",
           f"--ServerApp.root_dir={root_dir}", "--expose-app-in-browser",
           "--LabApp.news_url=None", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
           "--LabApp.extension_manager=readonly"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")  # CI runs as root
    with open(log, "w") as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=env, cwd=root_dir,
                                stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        base = f"http://127.0.0.1:{port}"
        _wait_for_server(proc, f"{base}/api/status?token={token}", log)
        yield base, token, log
    finally:
        proc.terminate()  # jupyter-server shuts its kernels down on SIGTERM
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


@pytest.fixture(scope="module")
def lab():
    """A headless browser and a JupyterLab serving a temporary copy of the book's notebooks."""
    with offline_browser() as browser, tempfile.TemporaryDirectory(prefix="lab-test-") as tmp:
        work = pathlib.Path(tmp)
        root = work / "root"
        shutil.copytree(BOOK_SOURCE, root / "book",
                        ignore=shutil.ignore_patterns(".ipynb_checkpoints", "_build", "__pycache__"))
        with jupyterlab(root, work) as (base, token, log):
            yield browser, base, token, log


# --------------------------------------------------------------------------- in-page helpers
NOTEBOOK_READY_JS = """(path) => {
  // A synchronous predicate (wait_for_function treats a Promise as true).
  const nb = window.findTestNotebook(path);
  if (!nb || !nb.context.isReady) return false;
  const kernel = nb.sessionContext.session && nb.sessionContext.session.kernel;
  return !!kernel && kernel.connectionStatus === 'connected' && kernel.status === 'idle' &&
         nb.content.widgets.length > 0;
}"""

MARK_EXPLORER_JS = r"""(path) => {
  const nb = window.findTestNotebook(path);
  const call = /(^|[^\w.])(\w+\.)?explore_\w+\s*\(/m;
  const cell = nb.content.widgets.find(c => c.model.type === 'code' &&
      c.model.sharedModel.getSource().split('\n').some(l => call.test(l) && !/^\s*def\s/.test(l)));
  if (!cell) return null;
  cell.node.setAttribute('data-test-explorer', '1');
  return cell.model.sharedModel.getSource().slice(0, 200);
}"""

SHUTDOWN_JS = """async (path) => {
  const nb = window.findTestNotebook(path);
  if (nb) { await nb.sessionContext.shutdown(); }
  return true;
}"""

EXPLORER = "[data-test-explorer='1']"
IMAGE_SRC_JS = f"""() => {{
  const img = document.querySelector("{EXPLORER} .jp-OutputArea img.widget-image, {EXPLORER} .jp-OutputArea .jupyter-widgets img");
  return img ? img.src : null;
}}"""
# A digest of the figure's PNG bytes (the src is a blob: URL, new for every update).
IMAGE_DIGEST_JS = f"""async () => {{
  const src = ({IMAGE_SRC_JS})();
  const bytes = new Uint8Array(await (await fetch(src)).arrayBuffer());
  const hash = await crypto.subtle.digest('SHA-256', bytes);
  return Array.from(new Uint8Array(hash)).map(b => b.toString(16).padStart(2, '0')).join('');
}}"""
MESSAGE_JS = f"""() => Array.from(document.querySelectorAll("{EXPLORER} .widget-html-content"))
                       .map(e => e.textContent).join(' ').trim()"""


CHANGED_OR_REFUSED_JS = f"""(before) => ({IMAGE_SRC_JS})() !== before || ({MESSAGE_JS})().includes('Not possible')"""


def _move_first_slider(page, key: str) -> None:
    handle = page.locator(f"{EXPLORER} .widget-slider .noUi-handle").first
    handle.scroll_into_view_if_needed()
    handle.focus()
    handle.press(key)


def check_explorer(browser, base: str, token: str, notebook: str) -> list[str]:
    """Open ``book/notebook`` in JupyterLab, run it, move a slider; return the problems found."""
    path = f"book/{notebook}"
    workspace = "test-" + pathlib.PurePosixPath(notebook).stem.replace("_", "-")
    with browser.page(width=1400, height=1000) as (page, errors):
        # A fresh workspace per chapter (?reset): no tabs restored from an earlier test.
        page.add_init_script(FIND_NB)
        page.goto(f"{base}/lab/workspaces/{workspace}/tree/{path}?token={token}&reset",
                  wait_until="domcontentloaded")
        try:
            return _run_and_move_slider(page, errors, path, notebook)
        finally:
            page.evaluate(SHUTDOWN_JS, path)  # the kernel is not needed any more


def _run_and_move_slider(page, errors, path, notebook) -> list[str]:
    page.wait_for_function(NOTEBOOK_READY_JS, arg=path, timeout=KERNEL_READY_MS, polling=500)
    page.evaluate(RUN_ALL_JS, path)
    page.wait_for_function(f"(p) => ({RUN_STATE_JS})(p).done", arg=path, timeout=RUN_ALL_MS, polling=500)
    state = page.evaluate(RUN_STATE_JS, path)
    if state["errors"]:
        return [f"{notebook}: run all stopped with {e}" for e in state["errors"]]
    if page.evaluate(MARK_EXPLORER_JS, path) is None:
        return [f"{notebook}: no code cell calls an explore_...() function"]
    page.wait_for_function(f"() => !!({IMAGE_SRC_JS})()")
    page.locator(f"{EXPLORER} .widget-slider").first.wait_for(state="visible")
    name = pathlib.PurePosixPath(notebook).stem
    page.locator(EXPLORER).scroll_into_view_if_needed()
    page.screenshot(path=str(screenshot_path(f"jupyterlab_{name}_before")))
    digest_before = page.evaluate(IMAGE_DIGEST_JS)
    # One step right; if the explorer says that value is not possible, two steps left instead.
    for key, presses in (("ArrowRight", 1), ("ArrowLeft", 2)):
        src = page.evaluate(IMAGE_SRC_JS)
        for _ in range(presses):
            _move_first_slider(page, key)
        page.wait_for_function(CHANGED_OR_REFUSED_JS, arg=src, timeout=FIGURE_CHANGE_MS, polling=200)
        if "Not possible" not in page.evaluate(MESSAGE_JS):
            break
    page.screenshot(path=str(screenshot_path(f"jupyterlab_{name}_after")))
    if page.evaluate(IMAGE_DIGEST_JS) == digest_before:
        return [f"{notebook}: moving the slider did not change the figure "
                f"(message: {page.evaluate(MESSAGE_JS)!r}; page errors: {errors[:5]})"]
    return []


@pytest.mark.parametrize("notebook", EXPLORER_CHAPTERS)
def test_explorer_responds_to_a_slider(lab, notebook):
    browser, base, token, log = lab
    if not (BOOK_SOURCE / notebook).exists():
        message = f"book/{notebook} does not exist yet"
        if in_ci():
            pytest.fail(message)
        pytest.skip(message)
    refused_before = len(browser.refused)
    problems = check_explorer(browser, base, token, notebook)
    refused = browser.refused[refused_before:]
    if refused:
        # Not a failure here: the offline requirement is the static book's (test_browser_book).
        # Known: matplotlib's to_jshtml player links Font Awesome from a CDN for its icons.
        warnings.warn(f"{notebook} in JupyterLab asked for the network: {sorted(set(refused))}")
    assert not problems, "\n".join(problems) + f"\n--- JupyterLab log (tail) ---\n{log.read_text()[-2000:]}"
