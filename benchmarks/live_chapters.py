"""Every chapter's "run all" in the live JupyterLab, measured in headless Chromium (not part of pytest).

For each chapter (all of them, or those named on the command line), in a fresh browser profile
(a first visit: nothing cached, no JupyterLab state from another chapter), the chapter is opened
in the in-browser JupyterLab of the built site (``live/lab/``, the page the chapter's "Run this
chapter live" link opens), and all its cells are run, as in ``tests/test_browser_live_chapters.py``.
Recorded per chapter:

* seconds from opening the page to the notebook's kernel being ready (connected and idle),
* seconds for the run-all (from the command to the last cell done),
* the cells that raised (and the first error), script errors and ``console.error`` messages,
* responses with status 404 and requests to other hosts (refused: the network is off in the
  browser itself and every request off 127.0.0.1 is aborted),
* each code cell's time in the kernel (JupyterLab's ``execution`` timing metadata, switched on
  for the run: ``shell.execute_reply`` minus ``iopub.execute_input``), so the heavy cells show,
* the text of the first markdown cell as drawn (jupyterlab-myst: the objectives box, not its source),
* the load average of the machine before and after (the pages and Python share its cores).

    python benchmarks/live_chapters.py                             # every chapter, one at a time
    python benchmarks/live_chapters.py 02_5 03_2_double A2         # chapters by (the start of) their name
    python benchmarks/live_chapters.py --html /tmp/site/html --heavy 5
    python benchmarks/live_chapters.py --one-page                  # as the tests: one page, one kernel

With ``--one-page`` the chapters run as ``tests/test_browser_live_chapters.py`` runs them, one after
the other in one page and one kernel (:func:`measure_in_one_page`): "kernel ready" is then the
handover from the previous chapter, and no chapter pays for the imports of an earlier one.

Prints a table and writes ``benchmarks/results/live_chapters.json`` (git-ignored; with ``--out``
elsewhere). Chapters are measured one after the other, never in parallel.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import pathlib
import sys
import time
import urllib.parse

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from browser_helpers import (EQUATION_JS, FIND_NB, FIRST_MARKDOWN_JS, MYST_DRAWN_JS, NETWORK_OFF_ARGS,  # noqa: E402
                             RUN_ALL_JS, RUN_STATE_JS, OfflineBrowser, chromium_contexts, is_local_url, serve)
from test_browser_live import page_errors  # noqa: E402

READY_MS = 300_000
RUN_ALL_MS = 900_000

#: The chapter's kernel is ready: connected, started and idle (the cells would otherwise queue).
KERNEL_READY_JS = """(path) => {
  const nb = window.findTestNotebook && window.findTestNotebook(path);
  if (!nb || !nb.context.isReady || nb.content.widgets.length === 0) return false;
  const kernel = nb.sessionContext.session && nb.sessionContext.session.kernel;
  return !!kernel && kernel.connectionStatus === 'connected' && kernel.status === 'idle';
}"""

#: Switch JupyterLab's timing record on for this notebook (the cells' ``execution`` metadata).
RECORD_TIMING_JS = """(path) => {
  const nb = window.findTestNotebook(path);
  nb.content.notebookConfig = {...nb.content.notebookConfig, recordTiming: true};
  return nb.content.notebookConfig.recordTiming === true;
}"""

#: Per code cell: its index among the code cells, first source line and kernel time in seconds.
CELL_TIMES_JS = """(path) => {
  const nb = window.findTestNotebook(path);
  return nb.content.widgets.filter(c => c.model.type === 'code').map((c, i) => {
    const ex = c.model.getMetadata('execution') || {};
    const start = Date.parse(ex['iopub.execute_input'] || ex['shell.execute_reply.started'] || '');
    const end = Date.parse(ex['shell.execute_reply'] || '');
    const source = c.model.sharedModel.getSource();
    const line = source.split('\\n').find(l => l.trim() && !l.trim().startsWith('#')) || source.split('\\n')[0];
    return {cell: i, line: line.slice(0, 70), seconds: isFinite(start) && isFinite(end) ? (end - start) / 1000 : null};
  });
}"""


def chapters_of(html: pathlib.Path) -> list[str]:
    """The chapters of the live site, in the book's order (``_toc.yml``), that are in its contents."""
    import yaml

    toc = yaml.safe_load((ROOT / "_toc.yml").read_text(encoding="utf-8"))
    files = []

    def walk(entries):
        for entry in entries or []:
            if "file" in entry:
                files.append(entry["file"])
            walk(entry.get("sections"))
            walk(entry.get("chapters"))

    files.append(toc["root"])
    walk(toc.get("parts"))
    walk(toc.get("chapters"))
    contents = html / "live" / "files"
    live = {p.relative_to(contents).with_suffix("").as_posix() for p in contents.rglob("*.ipynb")} \
        if contents.exists() else set()
    return [f for f in files if (ROOT / f).with_suffix(".ipynb").exists() and (not live or f in live)]


def pick(all_chapters: list[str], names: list[str]) -> list[str]:
    """The chapters named (by the start of their file name, e.g. ``02_5`` or ``A2``), in the book's order."""
    if not names:
        return all_chapters
    out = []
    for name in names:
        found = [c for c in all_chapters if pathlib.PurePosixPath(c).name.startswith(name) or c == name]
        if not found:
            raise SystemExit(f"no chapter named {name!r} (chapters: {', '.join(all_chapters)})")
        out += [c for c in found if c not in out]
    return [c for c in all_chapters if c in out]


#: Hand the kernel of the notebook ``a`` (run, and now closed) over to the chapter ``b``, and open it:
#: the kernel's session is renamed to ``b``, so that ``b``'s notebook connects to the running kernel
#: (JupyterLab looks for a session by path) instead of starting one. Returns the kernel's id, or
#: ``null`` if there was none to hand over (``b`` is opened all the same, with a kernel of its own).
HANDOVER_JS = """async ([a, b]) => {
  const app = window.jupyterapp;
  const handed = await (async () => {
    const nb = window.findTestNotebook(a);
    const kernel = nb && nb.sessionContext.session && nb.sessionContext.session.kernel;
    if (!kernel) return null;
    await new Promise(r => {              // its rendering settled: no MyST render running (COUNT_RENDERS_JS)
      let last = Date.now();              // and no change to its page, for 0.5 s; closed mid-render,
      const seen = new MutationObserver(() => { last = Date.now(); });   // jupyterlab-myst logs "Failed to render"
      seen.observe(nb.node, {subtree: true, childList: true, attributes: true, characterData: true});
      const t0 = Date.now();
      const wait = () => {
        if (window.__mystRenders) last = Date.now();
        (Date.now() - last > 500 || Date.now() - t0 > 30000) ? (seen.disconnect(), r()) : setTimeout(wait, 100);
      };
      wait();
    });
    nb.context.model.dirty = false;       // closed without the "save your work?" dialog
    nb.close();                           // its session, and the kernel, keep running
    await new Promise(r => { const wait = () => nb.isDisposed ? r() : setTimeout(wait, 50); wait(); });
    const sessions = app.serviceManager.sessions;
    await sessions.refreshRunning();
    const model = Array.from(sessions.running()).find(m => m.path === a);
    if (!model) return null;
    const session = sessions.connectTo({model});
    await session.setPath(b);
    await session.setName(b);
    session.dispose();
    return kernel.id;
  })();
  await app.commands.execute('docmanager:open', {path: b});
  return handed;
}"""

#: Count the MyST renders in progress (``window.__mystRenders``): jupyterlab-myst renders a markdown cell
#: asynchronously (the whole notebook is parsed first), and a cell closed meanwhile logs an error.
COUNT_RENDERS_JS = """(path) => {
  const nb = window.findTestNotebook(path);
  const md = nb && nb.content.widgets.find(c => c.model.type === 'markdown');
  const proto = md && Object.getPrototypeOf(md);
  if (!proto || typeof proto.render !== 'function') return false;
  if (!proto.__countedRenders) {
    const render = proto.render;
    window.__mystRenders = window.__mystRenders || 0;
    proto.render = async function (...args) {
      window.__mystRenders += 1;
      try { return await render.apply(this, args); } finally { window.__mystRenders -= 1; }
    };
    proto.__countedRenders = true;
  }
  return true;
}"""

#: Empty the handed-over kernel's namespace (IPython's ``%reset -f``) and close its figures: the next
#: chapter starts with none of the previous one's names (only modules already imported stay). What is left
#: is what a fresh kernel holds (IPython's names, and ``open``, which the Pyodide kernel provides).
RESET_JS = """async (path) => {
  const kernel = window.findTestNotebook(path).sessionContext.session.kernel;
  const code = "get_ipython().run_line_magic('reset', '-f')\\n" +
               "import matplotlib.pyplot as _plt; _plt.close('all'); del _plt\\n" +
               "_left = [n for n in get_ipython().user_ns if not n.startswith('_') and n not in ('In', 'Out', 'exit', 'quit', 'get_ipython', 'open')]\\n" +
               "assert not _left, _left";
  const reply = await kernel.requestExecute({code, silent: true, store_history: false}).done;
  return reply.content.status === 'ok' ? kernel.id : `reset failed: ${reply.content.ename}: ${reply.content.evalue}`;
}"""

#: The id of the kernel a chapter's notebook is connected to.
KERNEL_ID_JS = """(path) => {
  const nb = window.findTestNotebook(path);
  return nb && nb.sessionContext.session && nb.sessionContext.session.kernel ? nb.sessionContext.session.kernel.id : null;
}"""


def _run_open_chapter(page, path: str, result: dict, equation: str | None, t0: float) -> None:
    """Wait for the kernel of the open notebook ``path``, run all its cells, record into ``result``."""
    page.wait_for_function(KERNEL_READY_JS, arg=path, timeout=READY_MS, polling=100)
    result["ready_s"] = time.perf_counter() - t0
    result["record_timing"] = page.evaluate(RECORD_TIMING_JS, path)
    t1 = time.perf_counter()
    page.evaluate(RUN_ALL_JS, path)
    page.wait_for_function(f"(p) => ({RUN_STATE_JS})(p).done", arg=path, timeout=RUN_ALL_MS, polling=200)
    result["run_all_s"] = time.perf_counter() - t1
    state = page.evaluate(RUN_STATE_JS, path)
    result.update(cells=state["cells"], pending=state["pending"], cell_errors=state["errors"])
    result["cell_times"] = page.evaluate(CELL_TIMES_JS, path)
    if equation:
        try:
            page.wait_for_function(f"(a) => !!({EQUATION_JS})(a).number", arg=[path, equation],
                                   timeout=60_000, polling=500)
        except Exception:
            pass                  # recorded as found (or not) just below
        result["equation"] = page.evaluate(EQUATION_JS, [path, equation])
    # jupyterlab-myst draws a markdown cell asynchronously, possibly after the run is done
    try:
        page.wait_for_function(MYST_DRAWN_JS, arg=path, timeout=60_000, polling=500)
    except Exception:
        pass                      # recorded as drawn (or not) just below
    result["first_markdown"] = page.evaluate(FIRST_MARKDOWN_JS, path)[:1000]


def _record_failure(page, path: str, result: dict, exc: Exception) -> None:
    result["failure"] = f"{type(exc).__name__}: {str(exc).splitlines()[0][:300]}"
    try:
        state = page.evaluate(RUN_STATE_JS, path)
        result.update(cells=state.get("cells"), pending=state["pending"], cell_errors=state["errors"])
    except Exception:
        pass


class _Recorder:
    """What a page (and its kernel's worker) reports: console errors, 404 responses, requests."""

    def __init__(self, context, page):
        self.not_found, self.worker_errors, self.console, self.responses = [], [], [], 0
        context.on("response", self._on_response)
        page.on("console", lambda m: self.console.append(m.text))
        page.on("worker", lambda w: w.on("console", lambda m: self.worker_errors.append(m.text)
                                             if m.type == "error" else None))

    def _on_response(self, response):
        self.responses += 1
        if response.status == 404:
            self.not_found.append(response.url)

    def mark(self, errors: list, refused: list) -> tuple:
        return (len(errors), len(self.console), len(self.worker_errors), len(self.not_found), self.responses,
                len(refused))

    def since(self, mark: tuple, errors: list, refused: list) -> dict:
        e, c, w, n, r, f = mark
        return {"console_errors": page_errors(errors[e:], self.console[c:])
                + [f"worker console.error: {m}" for m in self.worker_errors[w:]],
                "not_found": self.not_found[n:], "responses": self.responses - r,
                "refused": [u for u in refused[f:] if not is_local_url(u)]}


def measure(base: str, chapter: str, equation: str | None = None) -> dict:
    """Open ``chapter`` in the live JupyterLab of the site at ``base`` in a fresh profile, run all.

    With ``equation`` (a label of a numbered equation of the chapter), the number that equation
    carries there after the run, and that of the first reference to it, are recorded too
    (``equation``: ``{"number": "(9.1)", "reference": ...}``)."""
    path = f"{chapter}.ipynb"
    result = {"chapter": chapter, "load_before": round(os.getloadavg()[0], 2)}
    with chromium_contexts(("allow",), extra_args=NETWORK_OFF_ARGS) as (context,):
        browser = OfflineBrowser(context)
        with browser.page(width=1400, height=1000) as (page, errors):
            recorder = _Recorder(context, page)
            page.add_init_script(FIND_NB)
            t0 = time.perf_counter()
            page.goto(f"{base}/live/lab/index.html?path={path}", wait_until="load")
            try:
                _run_open_chapter(page, path, result, equation, t0)
            except Exception as exc:  # a timeout: record what happened, go on with the next chapter
                _record_failure(page, path, result, exc)
            result.update(recorder.since((0, 0, 0, 0, 0, 0), errors, browser.refused))
    result["load_after"] = round(os.getloadavg()[0], 2)
    return result


def measure_in_one_page(base: str, chapters: list[str], equations: dict | None = None, on_result=None) -> list[dict]:
    """Run ``chapters`` one after the other in one live JupyterLab page and one kernel.

    The first chapter opens as a reader opens it: its page, then the page its "Run this chapter
    live" link points to (``link`` in its result; a fresh profile, a new kernel); each next one is opened in the same page and handed the same kernel
    (:data:`HANDOVER_JS`), its namespace emptied first (:data:`RESET_JS`). That saves a kernel start
    (JupyterLab's page, Pyodide and its packages: about 15 s) and the imports per chapter: all 26
    chapters in two such pages take about 8.5 minutes on two cores, against 19.6 minutes of one
    core with a kernel each. A reader's chapter starts a
    kernel of its own: :func:`measure` times that. Returns one result per chapter, as :func:`measure`
    (plus ``kernel``, the kernel's id, and ``handed_over``); ``on_result(result)`` is called after each.
    """
    equations = equations or {}
    results = []
    with chromium_contexts(("allow",), extra_args=NETWORK_OFF_ARGS) as (context,):
        browser = OfflineBrowser(context)
        with browser.page(width=1400, height=1000) as (page, errors):
            recorder = _Recorder(context, page)
            page.add_init_script(FIND_NB)
            previous = None
            for chapter in chapters:
                path = f"{chapter}.ipynb"
                result = {"chapter": chapter, "load_before": round(os.getloadavg()[0], 2), "handed_over": False}
                mark = recorder.mark(errors, browser.refused)
                t0 = time.perf_counter()
                try:
                    if previous is None:
                        # as a reader: the chapter's page, then the page its "Run this chapter live" link opens
                        page.goto(f"{base}/{chapter}.html", wait_until="load")
                        result["link"] = page.locator("a.book-live-button").first.get_attribute("href")
                        t0 = time.perf_counter()
                        page.goto(urllib.parse.urljoin(page.url, result["link"]), wait_until="load")
                        page.wait_for_function(KERNEL_READY_JS, arg=path, timeout=READY_MS, polling=100)
                        result["renders_counted"] = page.evaluate(COUNT_RENDERS_JS, path)
                    else:
                        handed = page.evaluate(HANDOVER_JS, [previous, path])
                        page.wait_for_function(KERNEL_READY_JS, arg=path, timeout=READY_MS, polling=100)
                        result["handed_over"] = handed is not None and page.evaluate(KERNEL_ID_JS, path) == handed
                        reset = page.evaluate(RESET_JS, path)
                        if reset != page.evaluate(KERNEL_ID_JS, path):
                            raise RuntimeError(f"the kernel's namespace was not emptied: {reset}")
                    _run_open_chapter(page, path, result, equations.get(chapter), t0)
                except Exception as exc:
                    _record_failure(page, path, result, exc)
                result["kernel"] = page.evaluate(KERNEL_ID_JS, path)
                result.update(recorder.since(mark, errors, browser.refused))
                result["load_after"] = round(os.getloadavg()[0], 2)
                results.append(result)
                if on_result is not None:
                    on_result(result)
                if "failure" in result:   # the page may be stuck: the next chapter in a page of its own
                    break
                previous = path
    done = {r["chapter"] for r in results}
    rest = [c for c in chapters if c not in done]
    if rest:
        results += measure_in_one_page(base, rest, equations, on_result)
    return results


def heavy(result: dict, n: int) -> list[dict]:
    times = [c for c in result.get("cell_times", []) if c["seconds"] is not None]
    return sorted(times, key=lambda c: -c["seconds"])[:n]


def table(results: list[dict], n_heavy: int) -> str:
    rows = ["| chapter | kernel ready | run all | code cells | cell errors | console errors | 404 | off-host | "
            "load (before/after) | heaviest cells (code cell: kernel seconds) |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |"]
    for r in results:
        cells = "; ".join(f"{c['cell']}: {c['seconds']:.1f} s `{c['line'].strip()[:40]}`" for c in heavy(r, n_heavy))

        def secs(key):
            return f"{r[key]:.1f} s" if key in r else "-"

        rows.append(f"| {pathlib.PurePosixPath(r['chapter']).name} | {secs('ready_s')} | "
                    f"{secs('run_all_s') if 'failure' not in r else 'FAILED'} | {r.get('cells', '-')} | "
                    f"{len(r.get('cell_errors', []))} | {len(r['console_errors'])} | {len(r['not_found'])} | "
                    f"{len(r['refused'])} | {r['load_before']} / {r['load_after']} | {cells} |")
    return "\n".join(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("chapters", nargs="*", help="chapters by (the start of) their file name; default all")
    parser.add_argument("--html", type=pathlib.Path, default=ROOT / "_build" / "html",
                        help="the built HTML book with its live part (default _build/html)")
    parser.add_argument("--heavy", type=int, default=3, help="how many of the heaviest cells to list")
    parser.add_argument("--one-page", action="store_true",
                        help="one page and one kernel for all the chapters, as the tests run them")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "benchmarks" / "results" / "live_chapters.json")
    args = parser.parse_args(argv)
    if not (args.html / "live" / "lab" / "index.html").exists():
        raise SystemExit(f"{args.html} has no live book (live/lab/index.html): build the book first")
    chapters = pick(chapters_of(args.html), args.chapters)
    results = []
    args.out.parent.mkdir(parents=True, exist_ok=True)

    def write():
        args.out.write_text(json.dumps({"when": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                                        "html": str(args.html), "cpus": os.cpu_count(), "results": results}, indent=1))

    def report(r):
        results.append(r)
        write()                           # after every chapter: a long run can be followed, or stopped
        print(f"{r['chapter']}: ready {r.get('ready_s', float('nan')):.1f} s, run all "
              f"{r.get('run_all_s', float('nan')):.1f} s, {len(r.get('cell_errors', []))} cell errors, "
              f"{len(r['console_errors'])} console errors, {len(r['not_found'])} 404, "
              f"{len(r['refused'])} refused{', ' + r['failure'] if 'failure' in r else ''}", flush=True)

    with serve(args.html) as base:
        if args.one_page:
            measure_in_one_page(base, chapters, on_result=report)
        else:
            for chapter in chapters:
                report(measure(base, chapter))
    print()
    print(table(results, args.heavy))
    for r in results:
        for what in ("cell_errors", "console_errors", "not_found", "refused"):
            for item in r.get(what, [])[:5]:
                print(f"  {pathlib.PurePosixPath(r['chapter']).name} {what}: {str(item)[:300]}")
    print(f"\nwritten to {args.out}")
    return 0 if all("failure" not in r and not r.get("cell_errors") for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
