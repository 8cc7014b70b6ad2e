"""Every chapter runs live: "run all" in the in-browser JupyterLab (JupyterLite, Pyodide), one
chapter after the other, each in a fresh browser profile (the page its "Run this chapter live" link
opens), with no cell error, no script or ``console.error`` message (of the page or of its kernel's
worker), no response with status 404 and no request off 127.0.0.1.

This is the long browser test (on a 2-core machine every chapter together takes about half an
hour of both cores: about 25 s to start each chapter's kernel, then its cells, run by Python in
WebAssembly without numba). It is opt-in, so that ``.ci/run`` stays within its time budget:

    BOOK_LIVE_CHAPTERS=all pytest -m browser tests/test_browser_live_chapters.py -p no:xdist
    BOOK_LIVE_CHAPTERS=02_5,A2 pytest -m browser tests/test_browser_live_chapters.py

(chapters by the start of their file name). Without the variable every case is skipped, with that
reason; ``tests/test_browser_live.py`` runs one chapter live in every run. The times of each chapter
(kernel ready, run all, its heaviest cells) are written to ``test-artifacts/live_chapters.json``;
speed is measured there and in ``benchmarks/live_chapters.py``, never asserted.
"""

from __future__ import annotations

import json
import os
import pathlib
import sys

import pytest

from browser_helpers import ROOT, serve, unavailable

sys.path.insert(0, str(ROOT / "benchmarks"))
from live_chapters import chapters_of, measure, pick  # noqa: E402

pytestmark = [pytest.mark.browser, pytest.mark.slow]

BUILD = pathlib.Path(os.environ.get("BOOK_HTML", ROOT / "_build" / "html"))
SELECTED = os.environ.get("BOOK_LIVE_CHAPTERS", "").strip()
ARTIFACT = ROOT / "test-artifacts" / "live_chapters.json"


def _all_chapters() -> list[str]:
    # the book's chapters from _toc.yml (those with a notebook), whether or not the site is built
    return chapters_of(pathlib.Path("/nonexistent"))


def _selected() -> list[str]:
    chapters = _all_chapters()
    if SELECTED.lower() in ("", "all"):
        return chapters
    return pick(chapters, [s.strip() for s in SELECTED.split(",") if s.strip()])


@pytest.fixture(scope="module")
def site():
    if not SELECTED:
        pytest.skip("every chapter live is opt-in: set BOOK_LIVE_CHAPTERS=all (or a comma list of chapters)")
    if not (BUILD / "live" / "lab" / "index.html").exists():
        unavailable(f"{BUILD}/live holds no live book (built with BOOK_LIVE=0, or not built)")
    with serve(BUILD) as base:
        yield base


@pytest.mark.parametrize("chapter", _selected())
def test_chapter_runs_live(site, chapter):
    result = measure(site, chapter)
    ARTIFACT.parent.mkdir(parents=True, exist_ok=True)
    done = json.loads(ARTIFACT.read_text()) if ARTIFACT.exists() else {}
    done[chapter] = {k: result.get(k) for k in ("ready_s", "run_all_s", "load_before", "load_after", "cells",
                                                "failure", "cell_errors", "console_errors", "not_found")}
    done[chapter]["heaviest"] = sorted((c for c in result.get("cell_times") or [] if c.get("seconds")),
                                       key=lambda c: -c["seconds"])[:3]
    ARTIFACT.write_text(json.dumps(done, indent=1))
    problems = []
    if result.get("failure"):
        problems.append(f"did not finish: {result['failure']}")
    problems += [f"cell error: {e}" for e in result.get("cell_errors") or []]
    if result.get("pending"):
        problems.append(f"{result['pending']} cells still pending")
    problems += [f"console: {e}" for e in result.get("console_errors") or []]
    problems += [f"404: {u}" for u in result.get("not_found") or []]
    problems += [f"request off 127.0.0.1: {u}" for u in result.get("refused") or []]
    assert not problems, f"{chapter} live:\n  " + "\n  ".join(problems)
