"""Chapters run live: "run all" in the in-browser JupyterLab (JupyterLite, Pyodide), one chapter
after the other, each in a fresh browser profile (the page its "Run this chapter live" link
opens), with no cell error, no script or ``console.error`` message (of the page or of its kernel's
worker), no response with status 404, no request off 127.0.0.1, and the chapter's first labelled
equation (and a reference to it) carrying the book's number, (9.1), as in the HTML book.

Which chapters (``BOOK_LIVE_CHAPTERS``):

* unset or ``browser``: the chapters with code that runs only in the browser, those whose cells
  call ``mechanics.in_browser()`` for lighter settings there. Their live-book branch runs nowhere
  else, so ``.ci/run`` runs them live every time (about 5 minutes of one core on a 2-core machine:
  about 15 s to start each chapter's kernel, then its cells, run by Python in WebAssembly);
* ``all``: every chapter (about 20 minutes of one core: beyond ``.ci/run``'s time budget, so it is
  run by hand, ``BOOK_LIVE_CHAPTERS=all pytest -m browser tests/test_browser_live_chapters.py``,
  and by ``benchmarks/live_chapters.py``);
* a comma list, ``02_5,A2``: those chapters (by the start of their file name);
* ``none``: no chapter.

``tests/test_browser_live.py`` also runs one chapter live in every run, opened from its page's
link. The times of each chapter (kernel ready, run all, its heaviest cells) are written to
``test-artifacts/live_chapters.json``; speed is measured there and in
``benchmarks/live_chapters.py``, never asserted.
"""

from __future__ import annotations

import json
import os
import pathlib
import sys

import nbformat
import pytest

from browser_helpers import ROOT, serve, unavailable
from test_browser_live import book_equation

sys.path.insert(0, str(ROOT / "benchmarks"))
from live_chapters import chapters_of, measure, pick  # noqa: E402

BUILD = pathlib.Path(os.environ.get("BOOK_HTML", ROOT / "_build" / "html"))
SELECTED = os.environ.get("BOOK_LIVE_CHAPTERS", "").strip()
ARTIFACT = ROOT / "test-artifacts" / "live_chapters.json"


def _all_chapters() -> list[str]:
    # the book's chapters from _toc.yml (those with a notebook), whether or not the site is built
    return chapters_of(pathlib.Path("/nonexistent"))


def browser_only(chapter: str) -> bool:
    """True when a code cell of the chapter calls ``in_browser()`` (it runs differently live)."""
    nb = nbformat.read(ROOT / f"{chapter}.ipynb", as_version=4)
    return any("in_browser()" in c.source for c in nb.cells if c.cell_type == "code")


def selected(value: str = SELECTED) -> list[str]:
    chapters = _all_chapters()
    if value.lower() in ("", "browser"):
        return [c for c in chapters if browser_only(c)]
    if value.lower() == "all":
        return chapters
    if value.lower() == "none":
        return []
    return pick(chapters, [s.strip() for s in value.split(",") if s.strip()])


def test_the_default_selection_is_the_chapters_with_browser_only_code():
    chosen = selected("")
    assert chosen and set(chosen) < set(_all_chapters())
    assert "book/A2_long_time_integration" in chosen        # its long runs are shorter in the browser
    assert "book/02_5_inertia_tensor" not in chosen
    assert selected("all") == _all_chapters() and selected("none") == []
    assert selected("A2,02_5") == ["book/02_5_inertia_tensor", "book/A2_long_time_integration"]


@pytest.fixture(scope="module")
def site():
    if not (BUILD / "live" / "lab" / "index.html").exists():
        unavailable(f"{BUILD}/live holds no live book (built with BOOK_LIVE=0, or not built)")
    with serve(BUILD) as base:
        yield base


@pytest.mark.browser
@pytest.mark.slow
@pytest.mark.parametrize("chapter", selected() or [pytest.param(None, marks=pytest.mark.skip(
    reason="BOOK_LIVE_CHAPTERS=none"))])
def test_chapter_runs_live(site, chapter):
    html = BUILD / f"{chapter}.html"
    label, number = book_equation(html) or (None, None)
    result = measure(site, chapter, equation=label)
    ARTIFACT.parent.mkdir(parents=True, exist_ok=True)
    done = json.loads(ARTIFACT.read_text()) if ARTIFACT.exists() else {}
    done[chapter] = {k: result.get(k) for k in ("ready_s", "run_all_s", "load_before", "load_after", "cells",
                                                "failure", "cell_errors", "console_errors", "not_found",
                                                "equation")}
    done[chapter]["heaviest"] = sorted((c for c in result.get("cell_times") or [] if c.get("seconds")),
                                       key=lambda c: -c["seconds"])[:3]
    ARTIFACT.write_text(json.dumps(done, indent=1))
    problems = []
    if not html.exists():
        problems.append(f"{html} was not built")
    if result.get("failure"):
        problems.append(f"did not finish: {result['failure']}")
    problems += [f"cell error: {e}" for e in result.get("cell_errors") or []]
    if result.get("pending"):
        problems.append(f"{result['pending']} cells still pending")
    problems += [f"console: {e}" for e in result.get("console_errors") or []]
    problems += [f"404: {u}" for u in result.get("not_found") or []]
    problems += [f"request off 127.0.0.1: {u}" for u in result.get("refused") or []]
    if label and not result.get("failure"):
        equation = result.get("equation") or {}
        if equation.get("number") != number or equation.get("reference") not in (None, number):
            problems.append(f"equation {label} is {number} in the book but reads {equation} live")
    assert not problems, f"{chapter} live:\n  " + "\n  ".join(problems)
