"""Speed of the live book in headless Chromium (not part of pytest).

For each explorer chapter, in a fresh browser profile: seconds from the click on "Run this
explorer live" to a working explorer (its figure shown, the page's own clock), once with an empty
browser cache (**cold**: a first visit, nothing starts before the click), then on a new page of
the same profile (**warm**: the runtime and wheels come from the browser cache, and the page
starts Python in the background as soon as the explorer is within a screen of the window),
clicking at once and again once that background start has finished (a reader who looks at the
explorer, or reads on, for as long as the background start takes; that time is reported too).
Also the median time from a slider key press to the new figure, the bytes a start downloads, where
a start's time goes (the worker's own clock: Pyodide booted, packages loaded, explorer built), and
the size of the built site. The pages are served from 127.0.0.1; the network is off in the
browser itself (no request routing, which would switch the HTTP cache off).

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
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import contextlib  # noqa: E402

from browser_helpers import (NETWORK_OFF_ARGS, OfflineBrowser, _QuietHandler, chromium_contexts,  # noqa: E402
                             serve as _serve)
from test_browser_live import (CHANGED_JS, DIGEST_JS, IDLE_JS, MESSAGE_JS, STATE_JS, error_outputs,  # noqa: E402
                               move_slider, start_explorer)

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
def offline_browser(profile=None):
    """Headless Chromium with its own profile (or ``profile``, a folder kept afterwards), the
    network off at browser level and the HTTP cache on (no request routing, which would switch the
    cache off: warm starts read from it)."""
    with chromium_contexts(extra_args=NETWORK_OFF_ARGS, profiles=None if profile is None else [profile]) as (context,):
        yield OfflineBrowser(context, intercept=False)


CHAPTERS = ["03_2_double_pendulum", "03_5_heavy_symmetric_top", "02_6_euler_equations"]
GOALS = {"cold_s": 10.0, "warm_s": 3.0, "warm_over_cold": 0.3, "move_ms": 200.0}


def site_size(html: pathlib.Path) -> dict:
    def size(p):
        return sum(f.stat().st_size for f in p.rglob("*") if f.is_file()) if p.exists() else 0
    return {"site_MB": size(html) / 1e6, "live_MB": size(html / "live") / 1e6,
            "pyodide_MB": size(html / "live" / "static" / "pyodide") / 1e6}


PREPARED_JS = "() => { const c = document.querySelector('.book-live-explorer');" \
              " return !!c && (c.dataset.bookLivePrepared === 'ready' || c.dataset.bookLivePrepared === 'failed'); }"


def one_start(browser, base: str, chapter: str, moves: int, prepared: bool = False) -> dict:
    """Open the chapter, bring the explorer into view, (``prepared``) wait until the page's
    background start has built the explorer, click, wait for the explorer; then ``moves`` slider moves."""
    with browser.page(width=1300, height=1000) as (page, errors):
        page.goto(f"{base}/book/{chapter}.html", wait_until="load")
        served0 = SERVED["bytes"]
        button = page.locator(".book-live-explorer-bar button").first
        button.scroll_into_view_if_needed()
        background = None
        if prepared:
            t_in_view = time.perf_counter()
            page.wait_for_function(PREPARED_JS, timeout=300_000, polling=100)
            background = time.perf_counter() - t_in_view
        t0 = time.perf_counter()
        start_explorer(page)
        wall = time.perf_counter() - t0
        st = page.evaluate(STATE_JS)
        bad = error_outputs(page)
        times = []
        key = "ArrowRight"
        for i in range(moves):
            if bad:
                break
            src = page.evaluate("() => document.querySelector('.book-live-lean .book-live-figure').src")
            t1 = time.perf_counter()
            move_slider(page, key)
            page.wait_for_function(CHANGED_JS, arg=src, timeout=60_000, polling="raf")
            times.append(time.perf_counter() - t1)
            page.wait_for_function(IDLE_JS, timeout=60_000, polling="raf")
            if "Not possible" in page.evaluate(MESSAGE_JS):
                key = "ArrowLeft" if key == "ArrowRight" else "ArrowRight"
        if not bad:
            page.evaluate(DIGEST_JS)
        nbytes = SERVED["bytes"] - served0
    return {"ready_s": st["seconds"] if st["seconds"] is not None else wall, "wall_s": wall,
            "moves_ms": [1000 * t for t in times], "errors": bad, "downloaded_MB": nbytes / 1e6,
            "timings": st["timings"], "background_s": background}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--html", type=pathlib.Path, default=ROOT / "_build" / "html")
    ap.add_argument("--chapters", nargs="*", default=CHAPTERS)
    ap.add_argument("--moves", type=int, default=7)
    ap.add_argument("--no-prepared", action="store_true",
                    help="leave out the warm start clicked after the background start")
    args = ap.parse_args(argv)
    results = {"size": site_size(args.html), "chapters": {}}
    with serve(args.html) as base:
        for chapter in args.chapters:
            with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
                with offline_browser(profile) as browser:          # a fresh profile: empty cache
                    cold = one_start(browser, base, chapter, args.moves)
                    warm = one_start(browser, base, chapter, args.moves)
                    read = None if args.no_prepared else one_start(browser, base, chapter, args.moves,
                                                                   prepared=True)
                    refused = list(browser.refused)
                with offline_browser(profile) as browser:          # the same profile, a new browser
                    visit = one_start(browser, base, chapter, args.moves)
                    refused += list(browser.refused)
            moves = cold["moves_ms"] + warm["moves_ms"] + (read["moves_ms"] if read else []) + visit["moves_ms"]
            results["chapters"][chapter] = {
                "cold_s": cold["ready_s"], "warm_s": warm["ready_s"],
                "warm_prepared_s": read["ready_s"] if read else None,
                "background_s": read["background_s"] if read else None,
                "new_visit_s": visit["ready_s"], "new_visit_timings": visit["timings"],
                "warm_over_cold": warm["ready_s"] / cold["ready_s"],
                "move_ms_median": statistics.median(moves) if moves else float("nan"),
                "move_ms": moves, "cold_downloaded_MB": cold["downloaded_MB"],
                "warm_downloaded_MB": warm["downloaded_MB"],
                "errors": cold["errors"] + warm["errors"] + (read["errors"] if read else []) + visit["errors"],
                "refused": refused, "cold_timings": cold["timings"], "warm_timings": warm["timings"]}
    out = ROOT / "benchmarks" / "results" / "live.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=1))
    s = results["size"]
    print(f"site {s['site_MB']:.1f} MB (live/ {s['live_MB']:.1f} MB, of which Pyodide and wheels {s['pyodide_MB']:.1f} MB)")
    print(f"{'chapter':28s} {'cold s':>7s} {'warm s':>7s} {'warm/cold':>9s} {'prepared s':>10s} "
          f"{'(bg s)':>7s} {'visit s':>7s} {'move ms':>8s} {'cold MB':>8s} {'warm MB':>8s}  problems")
    for chapter, r in results["chapters"].items():
        problems = r["errors"] + [f"refused {u}" for u in r["refused"]]
        read = (f"{r['warm_prepared_s']:10.2f} {r['background_s']:7.1f}" if r["warm_prepared_s"] is not None
                else f"{'-':>10s} {'-':>7s}")
        print(f"{chapter:28s} {r['cold_s']:7.2f} {r['warm_s']:7.2f} {r['warm_over_cold']:9.2f} {read} "
              f"{r['new_visit_s']:7.2f} {r['move_ms_median']:8.0f} {r['cold_downloaded_MB']:8.1f} "
              f"{r['warm_downloaded_MB']:8.1f}  {'; '.join(problems) or '-'}")
    print("warm: the next page of the book (the previous one closed), clicked at once; visit: a new browser on the "
          "same profile (files in the HTTP cache, no Python running)")
    print("where a start's time goes (the worker's clock, s since the page connected: Python booted, packages "
          "loaded, explorer built):")
    for chapter, r in results["chapters"].items():
        for kind in ("cold", "warm", "new_visit"):
            marks = ", ".join(f"{k} {v:.1f}" for k, v in r[f"{kind}_timings"])
            print(f"  {chapter:28s} {kind}: {marks}")
    print("prepared: a warm start clicked once the background start (begun when the explorer came within a "
          "screen of the window) had built the explorer; (bg s): how long that took")
    print(f"goals: cold <= {GOALS['cold_s']:.0f} s, warm <= {GOALS['warm_s']:.0f} s and <= "
          f"{GOALS['warm_over_cold']} of cold, median move <= {GOALS['move_ms']:.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
