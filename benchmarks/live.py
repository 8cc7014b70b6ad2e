"""Speed of the live book in headless Chromium (not part of pytest).

For each explorer chapter: seconds from the click on "Run this explorer live" to a working
explorer (its figure shown), once with an empty browser cache (cold) and once more in the same
browser profile (warm: the runtime and wheels come from the browser cache), and the median time
from a slider key press to the new figure. Also the bytes a cold start downloads and the size of
the built site. The pages are served from 127.0.0.1 and every other request is refused, as in the
browser tests.

    python benchmarks/live.py                       # the book in _build/html
    python benchmarks/live.py --html PATH --moves 9 --chapters 03_2_double_pendulum

Prints a table and writes ``benchmarks/results/live.json`` (git-ignored).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import contextlib  # noqa: E402

from browser_helpers import (NETWORK_OFF_ARGS, OfflineBrowser, _QuietHandler, chromium_contexts,  # noqa: E402
                             serve as _serve)
from test_browser_live import DIGEST_JS, IMAGE_JS, MESSAGE_JS, error_outputs, move_slider, start_explorer  # noqa: E402

SERVED = {"bytes": 0}


class _CountingHandler(_QuietHandler):
    def copyfile(self, source, outputfile):
        before = source.tell()
        super().copyfile(source, outputfile)
        SERVED["bytes"] += source.tell() - before


def serve(directory: pathlib.Path):
    """The book served as in the tests, counting the bytes sent (:data:`SERVED`)."""
    return _serve(directory, _CountingHandler)


@contextlib.contextmanager
def offline_browser():
    """Headless Chromium with its own profile, the network off at browser level and the HTTP
    cache on (no request routing, which would switch the cache off: warm starts read from it)."""
    with chromium_contexts(extra_args=NETWORK_OFF_ARGS) as (context,):
        yield OfflineBrowser(context, intercept=False)


CHAPTERS = ["03_2_double_pendulum", "03_5_heavy_symmetric_top", "02_6_euler_equations"]
GOALS = {"cold_s": 15.0, "warm_s": 5.0, "move_ms": 300.0}


def site_size(html: pathlib.Path) -> dict:
    def size(p):
        return sum(f.stat().st_size for f in p.rglob("*") if f.is_file()) if p.exists() else 0
    return {"site_MB": size(html) / 1e6, "live_MB": size(html / "live") / 1e6,
            "pyodide_MB": size(html / "live" / "static" / "pyodide") / 1e6}


def one_start(browser, base: str, chapter: str, moves: int) -> dict:
    """Open the chapter, click, wait for the explorer; then ``moves`` slider moves."""
    with browser.page(width=1300, height=1000) as (page, errors):
        page.goto(f"{base}/book/{chapter}.html", wait_until="load")
        served0 = SERVED["bytes"]
        t0 = time.perf_counter()
        _, frame = start_explorer(page)
        ready = time.perf_counter() - t0
        bad = error_outputs(frame)
        times = []
        key = "ArrowRight"
        for i in range(moves):
            src = frame.evaluate(IMAGE_JS)
            t1 = time.perf_counter()
            move_slider(frame, key)
            frame.wait_for_function(f"(b) => ({IMAGE_JS})() !== b || ({MESSAGE_JS})().includes('Not possible')",
                                    arg=src, timeout=60_000, polling="raf")
            times.append(time.perf_counter() - t1)
            if "Not possible" in frame.evaluate(MESSAGE_JS):
                key = "ArrowLeft" if key == "ArrowRight" else "ArrowRight"
        frame.evaluate(DIGEST_JS)
        nbytes = SERVED["bytes"] - served0
    return {"ready_s": ready, "moves_ms": [1000 * t for t in times], "errors": bad, "downloaded_MB": nbytes / 1e6}


def page_explorer_code(html: pathlib.Path, chapter: str) -> str:
    """The code the chapter's first "Run this explorer live" button runs (from the built page)."""
    import re
    text = (html / "book" / f"{chapter}.html").read_text(encoding="utf-8")
    match = re.search(r"window\.BOOK_LIVE = (\{.*?\});", text)
    if match is None or not json.loads(match.group(1))["explorers"]:
        raise SystemExit(f"book/{chapter}.html has no live explorer")
    return json.loads(match.group(1))["explorers"][0]


def phase_code(code: str) -> str:
    """``code`` (an explorer cell ending in the explorer call) with clock readings (s since the
    epoch, the browser's clock) when the kernel runs its first line, after ``import
    mechanics.widgets``, and after the explorer is built, printed on a line ``PHASES t0 t1 t2``."""
    import ast
    last = ast.parse(code).body[-1]
    lines = code.splitlines()
    head, call = "\n".join(lines[:last.lineno - 1]), "\n".join(lines[last.lineno - 1:])
    return (f"import time\n_t = [time.time()]\nimport mechanics.widgets\n_t.append(time.time())\n"
            f"{head}\n_w = {call}\n_t.append(time.time())\nprint('PHASES', *_t)\n_w")


def phases(browser, base: str, html: pathlib.Path, chapter: str) -> dict:
    """Where a start's time goes: page open to kernel ready, the imports, building the explorer."""
    import urllib.parse
    code = phase_code(page_explorer_code(html, chapter))
    query = urllib.parse.urlencode({"kernel": "python", "toolbar": "0", "showBanner": "0", "code": code})
    with browser.page(width=1300, height=1000) as (page, errors):
        t0 = time.time()
        page.goto(f"{base}/live/repl/index.html?{query}")
        page.wait_for_function("() => Array.from(document.querySelectorAll('.jp-OutputArea-output'))"
                               ".some(o => o.textContent.includes('PHASES'))", timeout=300_000, polling=100)
        text = page.evaluate("() => Array.from(document.querySelectorAll('.jp-OutputArea-output'))"
                             ".map(o => o.textContent).join(' ')")
    ready, imported, built = (float(x) for x in text.split("PHASES", 1)[1].split()[:3])
    return {"kernel_ready_s": ready - t0, "imports_s": imported - ready, "explorer_s": built - imported}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--html", type=pathlib.Path, default=ROOT / "_build" / "html")
    ap.add_argument("--chapters", nargs="*", default=CHAPTERS)
    ap.add_argument("--moves", type=int, default=7)
    ap.add_argument("--phases", action="store_true",
                    help="also split a warm start into kernel start, imports and explorer build")
    args = ap.parse_args(argv)
    results = {"size": site_size(args.html), "chapters": {}}
    with serve(args.html) as base:
        for chapter in args.chapters:
            with offline_browser() as browser:          # a fresh profile: empty cache
                cold = one_start(browser, base, chapter, args.moves)
                warm = one_start(browser, base, chapter, args.moves)
                split = phases(browser, base, args.html, chapter) if args.phases else None
                refused = list(browser.refused)
            moves = cold["moves_ms"] + warm["moves_ms"]
            results["chapters"][chapter] = {
                "cold_s": cold["ready_s"], "warm_s": warm["ready_s"], "move_ms_median": statistics.median(moves),
                "move_ms": moves, "cold_downloaded_MB": cold["downloaded_MB"],
                "warm_downloaded_MB": warm["downloaded_MB"], "errors": cold["errors"] + warm["errors"],
                "refused": refused, "warm_phases": split}
    out = ROOT / "benchmarks" / "results" / "live.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=1))
    s = results["size"]
    print(f"site {s['site_MB']:.1f} MB (live/ {s['live_MB']:.1f} MB, of which Pyodide and wheels {s['pyodide_MB']:.1f} MB)")
    print(f"{'chapter':32s} {'cold s':>7s} {'warm s':>7s} {'move ms (median)':>17s} {'cold MB':>8s} {'warm MB':>8s}  problems")
    for chapter, r in results["chapters"].items():
        problems = r["errors"] + [f"refused {u}" for u in r["refused"]]
        print(f"{chapter:32s} {r['cold_s']:7.1f} {r['warm_s']:7.1f} {r['move_ms_median']:17.0f} "
              f"{r['cold_downloaded_MB']:8.1f} {r['warm_downloaded_MB']:8.1f}  {'; '.join(problems) or '-'}")
    if args.phases:
        print("a warm start, split (the REPL opened directly, no chapter page):")
        for chapter, r in results["chapters"].items():
            if r["warm_phases"]:
                p = r["warm_phases"]
                print(f"  {chapter:32s} page open to kernel ready {p['kernel_ready_s']:5.1f} s, import mechanics.widgets "
                      f"{p['imports_s']:4.1f} s, build the explorer {p['explorer_s']:4.1f} s")
    print(f"goals: cold <= {GOALS['cold_s']:.0f} s, warm <= {GOALS['warm_s']:.0f} s, "
          f"median move <= {GOALS['move_ms']:.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
